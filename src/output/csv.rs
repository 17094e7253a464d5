//! Probe time series as CSV: optional comment lines starting with `# `, a header line
//! `time_s,<columns>`, then one row per sample (read them with e.g.
//! `pandas.read_csv(f, comment="#")` or `numpy.genfromtxt(f, delimiter=",", names=True,
//! comments="#", skip_header=<comment lines>)`).

use std::io::{BufWriter, Write};
use std::path::Path;

pub struct CsvWriter {
    w: BufWriter<std::fs::File>,
}

impl CsvWriter {
    pub fn create(path: &Path, comment: &[String], columns: &[String]) -> std::io::Result<Self> {
        let mut w = BufWriter::new(std::fs::File::create(path)?);
        for line in comment {
            writeln!(w, "# {line}")?;
        }
        writeln!(w, "time_s,{}", columns.join(","))?;
        Ok(Self { w })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> std::io::Result<()> {
        write!(self.w, "{t:.6}")?;
        for v in values {
            write!(self.w, ",{v:.9e}")?;
        }
        writeln!(self.w)
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.w.flush()
    }
}
