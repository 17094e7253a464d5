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

/// When the probes are sampled: at the end of the first step that reaches each multiple of
/// the probe interval, with that step's own time in `time_s`. The steps are not shortened for
/// the probes (only for the outputs, the snapshot times and the end): at the paper's 2 mm a
/// 2 ms interval would otherwise cut every sixth step short, 13 % more steps. `next` counts
/// the multiples; true when the probes are due at `t`, and `next` then moves past `t` (one
/// sample for a step that passes several multiples).
pub fn probes_due(next: &mut usize, t: f64, every: f64, eps: f64) -> bool {
    if every.is_nan() || every <= 0.0 || t + eps < *next as f64 * every {
        return false;
    }
    *next = ((t + eps) / every).floor() as usize + 1;
    true
}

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

#[cfg(test)]
mod tests {
    use super::probes_due;

    #[test]
    fn probes_are_due_once_per_interval_at_the_first_step_reaching_it() {
        let (every, eps) = (0.002, 1e-9);
        let mut next = 0;
        let mut times = vec![];
        let mut t = 0.0;
        while t < 0.011 {
            if probes_due(&mut next, t, every, eps) {
                times.push(t);
            }
            t += 0.00075;
        }
        // steps of 0.75 ms: the first at or after 0, 2, 4, 6, 8 and 10 ms
        let want = [0.0, 2.25e-3, 4.5e-3, 6.0e-3, 8.25e-3, 10.5e-3];
        assert_eq!(times.len(), want.len(), "{times:?}");
        for (a, b) in times.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{times:?}");
        }
        // a step passing two multiples gives one sample, and the count moves past both
        let mut next = 1;
        assert!(probes_due(&mut next, 0.0051, every, eps));
        assert_eq!(next, 3);
        assert!(!probes_due(&mut next, 0.0059, every, eps));
    }
}
