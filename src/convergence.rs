//! `mps convergence`: a case run at several particle spacings, its key figures tabulated and
//! plotted against l0 with the observed order of convergence.
//!
//! The key figures of a run are the numeric events of its summary (crests, contact times,
//! force extrema), the largest fluid speed at the end, and the last sample of every probe
//! column (the dam-break front, a pressure probe). For three consecutive spacings
//! h1 > h2 > h3 with values f1, f2, f3 the observed order is
//! p = ln(|f1 - f2| / |f2 - f3|) / ln(r), r = sqrt(h1 / h3) (the mean refinement ratio), and the
//! Richardson estimate of the limit f3 + (f3 - f2) / (r^p - 1); a sign change of the differences
//! (oscillating values) or a zero difference gives no order.
//!
//! With several members (`--members N`) each spacing is run N times, member m with its fluid's
//! initial positions moved by up to `initial.perturbation.amplitude` l0 (1e-6 unless set;
//! member 0 unperturbed): a
//! violent flow turns that into a different run, so a figure is given as its median over the
//! members with their range, and the order is that of the medians.

use crate::case::{Case, load_spec};
use crate::error::RunError;
use crate::output::atomic;
use crate::output::plot::{self, Panel};
use crate::output::{Summary, read_csv};
use crate::run::{RunOptions, run_case};
use std::collections::BTreeMap;
use std::path::Path;

/// One key figure over the spacings.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Figure {
    pub name: String,
    /// By spacing (the order of `Study::l0`): the median over the members that have it (an
    /// event such as `top_wet_s` may happen in some members only), NaN where none has.
    pub values: Vec<f64>,
    /// By spacing: the least and the largest over the members.
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// By spacing: how many members have it.
    pub count: Vec<usize>,
    /// Observed order from the three finest spacings.
    pub order: Option<f64>,
    /// Richardson estimate of the limit l0 -> 0.
    pub limit: Option<f64>,
}

/// A convergence study.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Study {
    pub case: String,
    /// Spacings, coarse to fine.
    pub l0: Vec<f64>,
    /// Runs per spacing.
    pub members: usize,
    /// The members' largest initial offset, a fraction of l0 (`initial.perturbation.amplitude`
    /// of their case); None with one member.
    pub amplitude: Option<f64>,
    /// By spacing: the wall time of all its members.
    pub wall_s: Vec<f64>,
    pub status: Vec<String>,
    pub figures: Vec<Figure>,
}

/// The key figures of a finished run folder.
pub fn key_figures(summary: &Summary, run_dir: &Path) -> BTreeMap<String, f64> {
    let mut f: BTreeMap<String, f64> = summary
        .events
        .iter()
        .filter(|(_, v)| v.is_finite())
        .map(|(k, v)| (k.clone(), *v))
        .collect();
    f.insert(
        "max_speed_end_m_per_s".into(),
        summary.max_speed_end_m_per_s,
    );
    let mut files: Vec<_> = std::fs::read_dir(run_dir.join("probes"))
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    for path in files {
        let stem = path
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        if let Ok((cols, rows)) = read_csv(&path)
            && let Some((_, last)) = rows.last()
        {
            for (c, v) in cols.iter().zip(last) {
                if v.is_finite() {
                    f.insert(format!("{stem}.{c}_at_end"), *v);
                }
            }
        }
    }
    f
}

/// Observed order and Richardson limit from the last three values at spacings `h`.
pub fn observed_order(h: &[f64], v: &[f64]) -> (Option<f64>, Option<f64>) {
    let n = v.len();
    if n < 3 || h.len() != n {
        return (None, None);
    }
    let (h1, h3) = (h[n - 3], h[n - 1]);
    let (f1, f2, f3) = (v[n - 3], v[n - 2], v[n - 1]);
    let (d12, d23) = (f1 - f2, f2 - f3);
    let r = (h1 / h3).sqrt();
    if !(d12.is_finite() && d23.is_finite() && r > 1.0) || d12 == 0.0 || d23 == 0.0 {
        return (None, None);
    }
    if d12.signum() != d23.signum() {
        return (None, None);
    }
    let p = (d12 / d23).abs().ln() / r.ln();
    let limit = (p > 0.0).then(|| f3 - d23 / (r.powf(p) - 1.0));
    (Some(p), limit)
}

/// The median, least and largest of the finite `v` (NaN for none).
fn spread(v: &[f64]) -> (f64, f64, f64) {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
    if v.is_empty() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    (median, v[0], v[n - 1])
}

/// Run `spec` (a preset or case file, with `sets`) at each spacing, `members` times (member m
/// perturbed as `[initial.perturbation] member = m`; 1: the case as given), into
/// `out/l0_<l0>/` (`out/l0_<l0>/member_<m>/` with several members), and write
/// `convergence.md`, `convergence.csv`, `convergence.json` and `plots/<figure>.png`.
pub fn convergence(
    spec: &str,
    sets: &[String],
    l0s: &[f64],
    members: usize,
    out: &Path,
    threads: usize,
    mut log: impl FnMut(&str),
) -> Result<Study, RunError> {
    let mut l0: Vec<f64> = l0s.to_vec();
    l0.sort_by(|a, b| b.total_cmp(a));
    l0.dedup();
    let members = members.max(1);
    // by spacing, by member
    let mut runs: Vec<Vec<BTreeMap<String, f64>>> = vec![];
    let (mut wall_s, mut status) = (vec![], vec![]);
    let mut name = String::new();
    let mut amplitude = None;
    for &h in &l0 {
        let (mut at_h, mut wall, mut states) = (vec![], 0.0, vec![]);
        for m in 0..members {
            let mut s = sets.to_vec();
            s.push(format!("l0={h}"));
            let mut dir = out.join(format!("l0_{h}"));
            if members > 1 {
                s.push(format!("initial.perturbation.member={m}"));
                dir = dir.join(format!("member_{m}"));
            }
            let case: Case = load_spec(spec, &s)?;
            name = case.name.clone();
            if members > 1 {
                amplitude = case.initial.perturbation.map(|p| p.amplitude);
            }
            log(&format!("{}: l0 = {h} m into {}", case.name, dir.display()));
            let opts = RunOptions {
                out_dir: dir.clone(),
                threads,
                force: true,
                ..Default::default()
            };
            match run_case(&case, &opts, &mut |_| {}) {
                Ok(summary) => {
                    wall += summary.wall_time_s;
                    states.push(summary.status.clone());
                    at_h.push(key_figures(&summary, &dir));
                }
                Err(e) => {
                    log(&format!("l0 = {h}, member {m}: {e}"));
                    wall = f64::NAN;
                    states.push(format!("failed: {e}"));
                }
            }
        }
        states.dedup();
        wall_s.push(wall);
        status.push(states.join(", "));
        runs.push(at_h);
    }
    let mut names: Vec<String> = runs
        .iter()
        .flatten()
        .flat_map(|r| r.keys().cloned())
        .collect();
    names.sort();
    names.dedup();
    let figures: Vec<Figure> = names
        .into_iter()
        .map(|n| {
            let (mut values, mut min, mut max, mut count) = (vec![], vec![], vec![], vec![]);
            for at_h in &runs {
                let v: Vec<f64> = at_h.iter().filter_map(|r| r.get(&n).copied()).collect();
                let (med, lo, hi) = spread(&v);
                values.push(med);
                min.push(lo);
                max.push(hi);
                count.push(v.len());
            }
            let (order, limit) = observed_order(&l0, &values);
            Figure {
                name: n,
                values,
                min,
                max,
                count,
                order,
                limit,
            }
        })
        .collect();
    let study = Study {
        case: name,
        l0,
        members,
        amplitude,
        wall_s,
        status,
        figures,
    };
    write_study(out, &study).map_err(|e| RunError::write(out, e))?;
    Ok(study)
}

fn fmt(v: f64) -> String {
    if v.is_nan() {
        "—".into()
    } else {
        format!("{v:.6}")
    }
}

fn write_study(out: &Path, s: &Study) -> std::io::Result<()> {
    std::fs::create_dir_all(out.join("plots"))?;
    let mut md = format!("# Convergence: {}\n\n", s.case);
    if s.members > 1 {
        md.push_str(&format!(
            "{} runs a spacing, each with its fluid's initial positions moved by up to {:e} l0 \
             (member 0 unperturbed): the median of each figure, its range in brackets (and how \
             many members have it, where not all do: an event may happen in some only); the \
             order and the limit are those of the medians.\n\n",
            s.members,
            s.amplitude.unwrap_or(f64::NAN)
        ));
    }
    md.push_str("| figure |");
    for h in &s.l0 {
        md.push_str(&format!(" l0 = {h} m |"));
    }
    md.push_str(" observed order | Richardson limit |\n|---|");
    md.push_str(&"---|".repeat(s.l0.len() + 2));
    md.push('\n');
    let mut csv = String::from("figure");
    for h in &s.l0 {
        csv.push_str(&format!(",l0_{h}"));
        if s.members > 1 {
            csv.push_str(&format!(",l0_{h}_min,l0_{h}_max"));
        }
    }
    csv.push_str(",observed_order,richardson_limit\n");
    for f in &s.figures {
        md.push_str(&format!("| {} |", f.name));
        csv.push_str(&f.name);
        for (k, v) in f.values.iter().enumerate() {
            if s.members > 1 {
                let (lo, hi) = (f.min[k], f.max[k]);
                let some = if f.count[k] < s.members {
                    format!(" ({} of {})", f.count[k], s.members)
                } else {
                    String::new()
                };
                md.push_str(&format!(" {} [{}, {}]{some} |", fmt(*v), fmt(lo), fmt(hi)));
                csv.push_str(&format!(",{v:e},{lo:e},{hi:e}"));
            } else {
                md.push_str(&format!(" {} |", fmt(*v)));
                csv.push_str(&format!(",{v:e}"));
            }
        }
        let o = f.order.map_or("—".into(), |p| format!("{p:.2}"));
        let l = f.limit.map_or("—".into(), fmt);
        md.push_str(&format!(" {o} | {l} |\n"));
        csv.push_str(&format!(
            ",{},{}\n",
            f.order.map_or(String::new(), |p| format!("{p:e}")),
            f.limit.map_or(String::new(), |p| format!("{p:e}"))
        ));
    }
    md.push_str("\n| l0 (m) | wall time (s) | status |\n|---|---|---|\n");
    for ((h, w), st) in s.l0.iter().zip(&s.wall_s).zip(&s.status) {
        md.push_str(&format!("| {h} | {w:.1} | {st} |\n"));
    }
    md.push_str("\nObserved order from the three finest spacings, p = ln(|f1 - f2| / |f2 - f3|) / ln(r), r = sqrt(h1 / h3); — where the differences change sign or vanish.\n\n");
    for f in &s.figures {
        let rel = format!("plots/{}.png", f.name.replace(['/', ' '], "_"));
        let panel = Panel {
            title: format!("{}: {} against l0", s.case, f.name),
            y_label: f.name.clone(),
            x_label: "l0 (m)".into(),
            measured: s.l0.iter().copied().zip(f.values.iter().copied()).collect(),
            measured_points: true,
            ..Default::default()
        };
        if plot::time_series(&out.join(&rel), &[panel]).is_ok() {
            md.push_str(&format!("![{rel}]({rel})\n\n"));
        }
    }
    atomic::write_bytes(&out.join("convergence.md"), md.as_bytes(), false)?;
    atomic::write_bytes(&out.join("convergence.csv"), csv.as_bytes(), false)?;
    let json = serde_json::to_string_pretty(s).map_err(std::io::Error::other)?;
    atomic::write_bytes(&out.join("convergence.json"), json.as_bytes(), false)
}

#[cfg(test)]
mod tests {
    use super::{observed_order, spread};

    #[test]
    fn a_second_order_sequence_has_order_two_and_its_limit() {
        let h = [0.008, 0.004, 0.002];
        let v: Vec<f64> = h.iter().map(|x| 1.0 + 3.0 * x * x).collect();
        let (p, lim) = observed_order(&h, &v);
        assert!((p.unwrap() - 2.0).abs() < 1e-9);
        assert!((lim.unwrap() - 1.0).abs() < 1e-12);
        // oscillating: no order
        assert_eq!(observed_order(&h, &[1.0, 2.0, 1.5]), (None, None));
    }

    #[test]
    fn the_spread_of_members_is_their_median_and_range() {
        assert_eq!(spread(&[3.0, 1.0, 2.0]), (2.0, 1.0, 3.0));
        assert_eq!(spread(&[4.0, f64::NAN, 1.0, 2.0, 3.0]), (2.5, 1.0, 4.0));
        assert!(spread(&[f64::NAN]).0.is_nan());
    }
}
