//! `summary.json`: what a run was and how it went (interface.md).

use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Clone, Serialize, Default)]
pub struct ParticleCounts {
    pub fluid: usize,
    pub wall: usize,
    pub dummy: usize,
    pub total: usize,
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
    pub status: String,
    pub events: BTreeMap<String, f64>,
    /// What went wrong without failing the run (a plot that could not be drawn).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

pub fn write_summary(path: &Path, s: &Summary) -> std::io::Result<()> {
    let text = serde_json::to_string_pretty(s).map_err(std::io::Error::other)?;
    std::fs::write(path, text + "\n")
}
