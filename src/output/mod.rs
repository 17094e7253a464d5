//! Run-folder output (interface.md): VTU/PVD snapshots, probe CSV files, the summary.

mod csv;
pub mod summary;
mod vtu;

pub use csv::CsvWriter;
pub use summary::{Summary, write_summary};
pub use vtu::{SnapshotSeries, write_vtu};
