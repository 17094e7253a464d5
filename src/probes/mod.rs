//! Measurements sampled during a run (method.md section 8), each written to `probes/<name>.csv`.

mod force;
mod front;
mod gauge;
mod pressure_probe;
mod wetted;

pub use force::{
    BodyForce, CONTACT_DISTANCE, FILTER_WINDOW, ReactionForm, centred_moving_average, faces,
    force_unit, pressure_force, reaction_force,
};
pub use front::{DamBreakFront, front_and_column};
pub use gauge::{WaveGauge, crest, half_height_duration};
pub use pressure_probe::PressureProbe;
pub use wetted::{STRIP_FRACTION, WetFrame, WetMaps, WettedTop, u_shape_time};

use crate::particles::Particles;
use crate::pipeline::Simulation;

/// What a probe sees at a sample time.
pub struct ProbeContext<'a, const D: usize> {
    pub particles: &'a Particles<D>,
    pub l0: f64,
    pub time: f64,
    /// The simulation being sampled, for probes that need its neighbour list and operators
    /// (the body forces' reaction form and contact events); None outside a run.
    pub sim: Option<&'a Simulation<D>>,
}

/// A measurement with named columns (units in the names).
pub trait Probe<const D: usize>: Send {
    /// File stem: `probes/<name>.csv`.
    fn name(&self) -> &str;
    /// Column names after `time_s`.
    fn columns(&self) -> Vec<String>;
    /// Comment lines written before the header line, each prefixed `# ` (none by default).
    fn comment(&self) -> Vec<String> {
        vec![]
    }
    /// One row of values, in column order.
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64>;
    /// At the end of the run: complete the rows (e.g. filtered columns over the whole series);
    /// true when they changed and the file is to be rewritten.
    fn finish(&mut self, _rows: &mut [(f64, Vec<f64>)]) -> bool {
        false
    }
    /// Events for the summary, from the completed rows.
    fn events(&self, _rows: &[(f64, Vec<f64>)]) -> Vec<(String, f64)> {
        vec![]
    }
    /// The wet/dry maps of a body's top face (the wetted-top probe), for the run's images.
    fn wet_maps(&self) -> Option<&WetMaps> {
        None
    }
    /// What the probe remembers between samples (beyond scratch buffers), for a checkpoint.
    fn state(&self) -> Vec<f64> {
        vec![]
    }
    /// Put back what [`Probe::state`] returned.
    fn restore(&mut self, _state: &[f64]) {}
}
