//! The line of a dotted key (`water.0.max`, `method.gamma`) in a case file's TOML text, so that
//! a semantic error (found after parsing) names its line like a syntax error does.

use std::collections::HashMap;

fn clean(part: &str) -> String {
    part.trim().trim_matches('"').trim_matches('\'').to_string()
}

/// Resolve a header's dotted parts: an array of tables seen so far stands for its last element.
fn resolve(parts: &[String], arrays: &HashMap<String, usize>) -> Vec<String> {
    let mut path: Vec<String> = vec![];
    for part in parts {
        path.push(part.clone());
        if let Some(&n) = arrays.get(&path.join(".")) {
            path.push(n.saturating_sub(1).to_string());
        }
    }
    path
}

/// 1-based line of `key` in `text`: the line that sets it, else the line of its nearest
/// enclosing table or key found; None when nothing of it is in the text.
pub fn key_line(text: &str, key: &str) -> Option<usize> {
    let want: Vec<String> = key.split('.').map(clean).collect();
    let mut arrays: HashMap<String, usize> = HashMap::new();
    let mut table: Vec<String> = vec![];
    let mut best: Option<(usize, usize)> = None; // (matched parts, line)
    for (n, raw) in text.lines().enumerate() {
        let line = raw.trim();
        let path = if let Some(h) = line.strip_prefix("[[") {
            let h = h.split("]]").next().unwrap_or("");
            let parts: Vec<String> = h.split('.').map(clean).collect();
            let (last, parent) = parts.split_last()?;
            let mut path = resolve(parent, &arrays);
            path.push(last.clone());
            let count = arrays.entry(path.join(".")).or_insert(0);
            *count += 1;
            path.push((*count - 1).to_string());
            table = path.clone();
            path
        } else if let Some(h) = line.strip_prefix('[') {
            let h = h.split(']').next().unwrap_or("");
            let parts: Vec<String> = h.split('.').map(clean).collect();
            table = resolve(&parts, &arrays);
            table.clone()
        } else if let Some((k, _)) = line.split_once('=') {
            if line.starts_with('#') {
                continue;
            }
            let mut path = table.clone();
            path.extend(k.split('.').map(clean));
            path
        } else {
            continue;
        };
        let matched = path.iter().zip(&want).take_while(|(a, b)| a == b).count();
        if matched == want.len() && path.len() == want.len() {
            return Some(n + 1);
        }
        // a prefix of the key (the table or key that holds it)
        if matched == path.len() && matched > 0 && best.is_none_or(|b| matched > b.0) {
            best = Some((matched, n + 1));
        }
    }
    best.map(|b| b.1)
}

#[cfg(test)]
mod tests {
    use super::key_line;

    const TEXT: &str = "name = \"x\"\nl0 = 0.01\n\n[tank]\nlength = 1.0\n\n[[water]]\nmin = [0.0, 0.0]\nmax = [1.0, 0.2]\n\n[[water]]\nmin = [0.0, 0.0]\nmax = [0.5, 0.1]\n\n[method]\ngamma = 0.01\n\n[method.shifting]\ncoefficient = 2.0\n";

    #[test]
    fn keys_tables_and_array_elements_are_found() {
        assert_eq!(key_line(TEXT, "l0"), Some(2));
        assert_eq!(key_line(TEXT, "tank.length"), Some(5));
        assert_eq!(key_line(TEXT, "water.0.max"), Some(9));
        assert_eq!(key_line(TEXT, "water.1.max"), Some(13));
        assert_eq!(key_line(TEXT, "method.gamma"), Some(16));
        assert_eq!(key_line(TEXT, "method.shifting.coefficient"), Some(19));
        // a missing key: the table that should hold it
        assert_eq!(key_line(TEXT, "tank.height"), Some(4));
        assert_eq!(key_line(TEXT, "end_time"), None);
    }
}
