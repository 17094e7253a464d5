//! `summary.json`: what a run was and how it went (interface.md).

use super::atomic;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, Serialize, Default)]
pub struct ParticleCounts {
    pub fluid: usize,
    pub wall: usize,
    pub dummy: usize,
    pub total: usize,
    /// Fluid particles that went over the tank's walls during the run (out of the flow since;
    /// `kind` 3 in the snapshots). The counts above are the case as built.
    pub spilled: usize,
}

#[derive(Debug, Clone, Serialize, Default)]
pub struct Summary {
    pub case: String,
    pub dim: u8,
    pub l0: f64,
    pub end_time: f64,
    pub particles: ParticleCounts,
    pub steps: usize,
    pub simulated_time_s: f64,
    pub wall_time_s: f64,
    pub threads: usize,
    pub ppe_iterations_mean: f64,
    pub ppe_iterations_max: usize,
    pub max_speed_end_m_per_s: f64,
    /// Fluid particles put back off a wall face over the run (method `collision.wall_clearance`).
    pub wall_clearances: usize,
    pub status: String,
    pub events: BTreeMap<String, f64>,
    /// What went wrong without failing the run (a plot that could not be drawn).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    /// The diagnosis of a run stopped by the blow-up guard or the pressure solver.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure: Option<Failure>,
    /// The checkpoint a stopped run can continue from (`mps run --restart <run folder>`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<String>,
}

/// Why and where a run stopped (the blow-up guard's diagnosis, `summary.json` `failure`).
#[derive(Debug, Clone, Serialize, Default, PartialEq)]
pub struct Failure {
    /// What tripped: `non-finite`, `speed`, `left the domain`, `inside a solid`,
    /// `time step`, `pressure solve`.
    pub reason: String,
    /// Steps completed before the failing one.
    pub step: usize,
    /// Simulated time (s) at the failure.
    pub time_s: f64,
    /// The particles at fault (at most 10): index, position, velocity.
    pub particles: Vec<FailedParticle>,
    /// Largest fluid speed (m/s) at the failure (NaN is written as null).
    pub max_speed_m_per_s: Option<f64>,
    /// The last pressure solve: iterations and relative residual.
    pub solver_iterations: usize,
    pub solver_residual: f64,
    /// The full message.
    pub message: String,
}

/// A particle named in a failure.
#[derive(Debug, Clone, Serialize, Default, PartialEq)]
pub struct FailedParticle {
    pub index: usize,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
}

pub fn write_summary(path: &Path, s: &Summary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(s).map_err(std::io::Error::other)?;
    atomic::write_bytes(path, (text + "\n").as_bytes(), true)
}
