//! Probe time series as CSV: optional comment lines starting with `# `, a header line
//! `time_s,<columns>`, then one row per sample (read them with e.g.
//! `pandas.read_csv(f, comment="#")` or `numpy.genfromtxt(f, delimiter=",", names=True,
//! comments="#", skip_header=<comment lines>)`).
//!
//! A file is always written whole, atomically ([`super::atomic`]): the run keeps every probe's
//! rows in memory and rewrites the file at each output time, checkpoint and at the end, so a
//! killed run leaves the rows up to the last output time, never a truncated line.

use super::atomic;
use std::io::Write;
use std::path::Path;

/// The resolution of the time column (s): times are written with six decimals, so a time read
/// back may differ from the one computed by up to half of this.
pub const TIME_RESOLUTION_S: f64 = 1e-6;

/// Write a probe's whole series to `path` (atomically).
pub fn write_csv(
    path: &Path,
    comment: &[String],
    columns: &[String],
    rows: &[(f64, Vec<f64>)],
) -> std::io::Result<()> {
    atomic::write_with(path, false, |w| {
        for line in comment {
            writeln!(w, "# {line}")?;
        }
        writeln!(w, "time_s,{}", columns.join(","))?;
        for (t, values) in rows {
            // six decimals: TIME_RESOLUTION_S
            write!(w, "{t:.6}")?;
            for v in values {
                write!(w, ",{v:.9e}")?;
            }
            writeln!(w)?;
        }
        Ok(())
    })
}

/// A probe's rows: (time, values).
pub type Rows = Vec<(f64, Vec<f64>)>;

/// Read a CSV written by [`write_csv`]: the column names after `time_s` and the rows.
pub fn read_csv(path: &Path) -> std::io::Result<(Vec<String>, Rows)> {
    let text = std::fs::read_to_string(path)?;
    let bad = |m: String| std::io::Error::new(std::io::ErrorKind::InvalidData, m);
    let mut lines = text.lines().filter(|l| !l.starts_with('#'));
    let header = lines
        .next()
        .ok_or_else(|| bad(format!("{}: no header line", path.display())))?;
    let columns: Vec<String> = header.split(',').skip(1).map(str::to_string).collect();
    let mut rows = vec![];
    for (k, line) in lines.enumerate() {
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        let values = values.map_err(|e| bad(format!("{}: row {}: {e}", path.display(), k + 1)))?;
        if values.len() != columns.len() + 1 {
            return Err(bad(format!(
                "{}: row {} has {} values, expected {}",
                path.display(),
                k + 1,
                values.len(),
                columns.len() + 1
            )));
        }
        rows.push((values[0], values[1..].to_vec()));
    }
    Ok((columns, rows))
}
