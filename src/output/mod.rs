//! Run-folder output (interface.md): VTU/PVD snapshots, probe CSV files, the summary, plots,
//! particle renders and the wetted-top images; every file written atomically.

pub mod atomic;
mod csv;
pub mod plot;
pub mod render;
pub mod summary;
mod vtu;
pub mod wet_map;

pub use csv::{read_csv, write_csv};
pub use summary::{Failure, Summary, write_summary};
pub use vtu::{SnapshotSeries, write_vtu};
