//! Run-folder output (interface.md): VTU/PVD snapshots, probe CSV files, the summary, plots,
//! particle renders and the wetted-top images.

mod csv;
pub mod plot;
pub mod render;
pub mod summary;
mod vtu;
pub mod wet_map;

pub use csv::CsvWriter;
pub use summary::{Summary, write_summary};
pub use vtu::{SnapshotSeries, write_vtu};
