//! Run-folder output (interface.md): VTU/PVD snapshots, probe CSV files, the summary, plots,
//! particle renders and the wetted-top images; every file written atomically.

pub mod atomic;
mod csv;
pub mod plot;
pub mod render;
pub mod summary;
mod vtu;
pub mod wet_map;

pub use csv::{TIME_RESOLUTION_S, read_csv, write_csv};
pub use summary::{Failure, Summary, write_summary};
pub use vtu::{SnapshotSeries, write_vtu};

/// A number for people to read: six significant digits, trailing zeros dropped (0.0073, not
/// the 0.007299999999999999 that a / 20 prints in full).
pub fn readable(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return x.to_string();
    }
    let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::readable;

    #[test]
    fn numbers_read_with_six_significant_digits() {
        assert_eq!(readable(0.146 / 20.0), "0.0073");
        assert_eq!(readable(0.2932957996559456), "0.293296");
        assert_eq!(readable(2.5), "2.5");
        assert_eq!(readable(12.0), "12");
        assert_eq!(readable(1234567.0), "1234567");
        assert_eq!(readable(-0.000125), "-0.000125");
        assert_eq!(readable(0.0), "0");
    }
}
