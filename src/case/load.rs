//! Reading a case: a TOML file or a preset, `--set KEY=VALUE` overrides, scheme defaults.

use super::presets::preset_at;
use super::schema::Case;
use super::validate::validate;
use crate::error::CaseError;
use crate::method::Scheme;
use std::path::Path;
use toml::{Table, Value};

/// A preset name or a case file (a name ending in `.toml` or an existing path), with `--set`
/// overrides, resolved and validated. An error found in a file after parsing names its line.
pub fn load_spec(spec: &str, sets: &[String]) -> Result<Case, CaseError> {
    let path = Path::new(spec);
    let is_file = spec.ends_with(".toml") || path.exists();
    let (mut table, source) = if is_file {
        (load_file(path)?, spec.to_string())
    } else {
        (
            load_preset_at(spec, spacing_set(sets))?,
            format!("preset {spec}"),
        )
    };
    for s in sets {
        apply_set(&mut table, s)?;
    }
    match resolve(table, &source) {
        Err(CaseError::Invalid { file, key, message }) if is_file => {
            let text = std::fs::read_to_string(path).unwrap_or_default();
            match super::key_line(&text, &key) {
                Some(line) => Err(CaseError::InvalidAt {
                    file,
                    line,
                    key,
                    message,
                }),
                None => Err(CaseError::Invalid { file, key, message }),
            }
        }
        other => other,
    }
}

/// Read and parse a case file; returns its table (for overrides) after a first full parse that
/// reports unknown keys and wrong types with their line.
pub fn load_file(path: &Path) -> Result<Table, CaseError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| CaseError::Read {
        file: path.to_path_buf(),
        source,
    })?;
    let de = toml::de::Deserializer::parse(&text).map_err(|e| CaseError::Parse {
        file: file.clone(),
        message: e.to_string(),
    })?;
    let parsed: Result<Case, _> = serde_path_to_error::deserialize(de);
    if let Err(e) = parsed {
        let key = e.path().to_string();
        return Err(CaseError::Parse {
            file,
            message: format!("key `{key}`: {}", e.into_inner()),
        });
    }
    let mut table = toml::from_str::<Table>(&text).map_err(|e| CaseError::Parse {
        file,
        message: e.to_string(),
    })?;
    anchor_motion_files(&mut table, path.parent().unwrap_or(Path::new(".")));
    Ok(table)
}

/// Motion tables named by a relative path are read from the case file's folder: make the
/// path absolute, so the resolved case in a run folder still finds them.
fn anchor_motion_files(table: &mut Table, dir: &Path) {
    let Some(Value::Array(solids)) = table.get_mut("solid") else {
        return;
    };
    for solid in solids {
        let Some(Value::Table(motion)) = solid.get_mut("motion") else {
            continue;
        };
        if let Some(Value::String(file)) = motion.get_mut("file") {
            let p = Path::new(file.as_str());
            if p.is_relative() {
                let abs = std::path::absolute(dir.join(p)).unwrap_or_else(|_| dir.join(p));
                *file = abs.display().to_string();
            }
        }
    }
}

/// The table of a built-in preset. A preset's `[method]` is left out where it is its scheme's,
/// so that `--set scheme=...` supplies the method of that scheme.
pub fn load_preset(name: &str) -> Result<Table, CaseError> {
    load_preset_at(name, None)
}

/// The table of a preset built at spacing `l0` (its own where `None`; `presets::preset_at`).
pub fn load_preset_at(name: &str, l0: Option<f64>) -> Result<Table, CaseError> {
    let case = preset_at(name, l0).ok_or_else(|| CaseError::UnknownPreset(name.to_string()))?;
    let mut table = to_table(&case);
    if case.method == case.scheme.params() {
        table.remove("method");
    }
    Ok(table)
}

fn to_table(case: &Case) -> Table {
    match Value::try_from(case) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!("a case serialises to a table"),
    }
}

/// The spacing of the last `--set l0=VALUE` whose value is a positive finite number: a preset
/// is built at it. Any other value is left to the override and the validation to report.
fn spacing_set(sets: &[String]) -> Option<f64> {
    sets.iter().rev().find_map(|s| {
        let (key, value) = s.split_once('=')?;
        let l0: f64 = value.trim().parse().ok()?;
        (key.trim() == "l0" && l0.is_finite() && l0 > 0.0).then_some(l0)
    })
}

/// Apply one `KEY=VALUE` override; KEY is a dotted path (`method.gamma`, `water.0.max`).
/// VALUE is read as TOML (number, bool, array, string) and else taken as a plain string.
pub fn apply_set(table: &mut Table, arg: &str) -> Result<(), CaseError> {
    let err = |m: &str| CaseError::Set {
        arg: arg.to_string(),
        message: m.to_string(),
    };
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| err("expected KEY=VALUE, e.g. --set l0=0.004"))?;
    let key = key.trim();
    let value = parse_value(raw.trim());
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(err("empty key"));
    }
    let mut root = Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &parts, value).map_err(|m| err(&m));
    if let Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(cur: &mut Value, parts: &[&str], value: Value) -> Result<(), String> {
    let (part, rest) = (parts[0], &parts[1..]);
    let slot = match cur {
        Value::Table(t) => {
            if rest.is_empty() {
                t.insert(part.to_string(), value);
                return Ok(());
            }
            t.entry(part.to_string())
                .or_insert_with(|| Value::Table(Table::new()))
        }
        Value::Array(a) => {
            let idx: usize = part
                .parse()
                .map_err(|_| format!("`{part}` is not an index into an array"))?;
            let len = a.len();
            let slot = a
                .get_mut(idx)
                .ok_or_else(|| format!("index {idx} out of range (the array has {len} entries)"))?;
            if rest.is_empty() {
                *slot = value;
                return Ok(());
            }
            slot
        }
        _ => return Err(format!("`{part}` is inside a value that is not a table")),
    };
    set_path(slot, rest, value)
}

fn parse_value(raw: &str) -> Value {
    let doc = format!("v = {raw}");
    match toml::from_str::<Table>(&doc) {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

/// Fill the method defaults of the chosen scheme, deserialize and validate. `source` names the
/// file or preset in messages.
pub fn resolve(mut table: Table, source: &str) -> Result<Case, CaseError> {
    let scheme: Scheme = match table.get("scheme") {
        None => Scheme::default(),
        Some(v) => v.clone().try_into().map_err(|_| CaseError::Invalid {
            file: source.to_string(),
            key: "scheme".into(),
            message: format!(
                "expected one of {}",
                Scheme::ALL.map(|s| format!("\"{}\"", s.name())).join(", ")
            ),
        })?,
    };
    let base = match Value::try_from(scheme.params()) {
        Ok(Value::Table(t)) => t,
        _ => unreachable!(),
    };
    let user = match table.remove("method") {
        Some(Value::Table(t)) => t,
        Some(_) => {
            return Err(CaseError::Invalid {
                file: source.to_string(),
                key: "method".into(),
                message: "expected a table".into(),
            });
        }
        None => Table::new(),
    };
    table.insert("method".into(), Value::Table(merge(base, user)));
    let case: Case =
        serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| CaseError::Invalid {
            file: source.to_string(),
            key: e.path().to_string(),
            message: e.into_inner().to_string(),
        })?;
    validate(&case, source)?;
    Ok(case)
}

/// Deep merge: keys of `over` replace those of `base`, tables merge recursively.
fn merge(mut base: Table, over: Table) -> Table {
    for (k, v) in over {
        match (base.remove(&k), v) {
            (Some(Value::Table(b)), Value::Table(o)) => {
                base.insert(k, Value::Table(merge(b, o)));
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
    base
}
