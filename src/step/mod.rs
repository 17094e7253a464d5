//! The stages of one semi-implicit time step (method.md section 5), one file each.

pub mod clearance;
pub mod collision;
pub mod correct;
pub mod predict;
pub mod pressure;
pub mod reorder;
pub mod shifting;
pub mod smoothing;
pub mod surface;
pub mod timestep;
