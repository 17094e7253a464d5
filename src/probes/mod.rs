//! Measurements sampled during a run (method.md section 8), each written to `probes/<name>.csv`.

mod front;
mod gauge;
mod pressure_probe;

pub use front::{DamBreakFront, front_and_column};
pub use gauge::{WaveGauge, crest, half_height_duration};
pub use pressure_probe::PressureProbe;

use crate::particles::Particles;

/// What a probe sees at a sample time.
pub struct ProbeContext<'a, const D: usize> {
    pub particles: &'a Particles<D>,
    pub l0: f64,
    pub time: f64,
}

/// A measurement with named columns (units in the names).
pub trait Probe<const D: usize>: Send {
    /// File stem: `probes/<name>.csv`.
    fn name(&self) -> &str;
    /// Column names after `time_s`.
    fn columns(&self) -> Vec<String>;
    /// One row of values, in column order.
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64>;
}
