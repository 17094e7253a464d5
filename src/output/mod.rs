//! Run-folder output (interface.md): VTU/PVD snapshots, probe CSV files, the summary, plots.

mod csv;
pub mod plot;
pub mod summary;
mod vtu;

pub use csv::CsvWriter;
pub use summary::{Summary, write_summary};
pub use vtu::{SnapshotSeries, write_vtu};
