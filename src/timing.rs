//! Wall time spent in each stage of the time step, for `mps bench` and the run summary.

use std::time::Instant;

/// The stages of one time step (method.md section 5) and the run's output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Cell lists and neighbour pairs.
    Neighbours,
    /// Viscosity and gravity, prescribed motions, collisions.
    Explicit,
    /// Number density and free-surface detection.
    FreeSurface,
    /// Numbering the unknowns and assembling the pressure equation.
    Assembly,
    /// The linear solve of the pressure equation.
    Solve,
    /// Pressure-gradient correction, velocity filter, particle shifting.
    Correction,
    /// Particle reordering along the cells.
    Reorder,
    /// Probes, snapshots and files.
    Output,
}

impl Stage {
    pub const ALL: [Stage; 8] = [
        Stage::Neighbours,
        Stage::Explicit,
        Stage::FreeSurface,
        Stage::Assembly,
        Stage::Solve,
        Stage::Correction,
        Stage::Reorder,
        Stage::Output,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Neighbours => "neighbour search",
            Stage::Explicit => "explicit step",
            Stage::FreeSurface => "free surface",
            Stage::Assembly => "assembly",
            Stage::Solve => "solve",
            Stage::Correction => "correction",
            Stage::Reorder => "reorder",
            Stage::Output => "output",
        }
    }
}

/// Accumulated seconds per stage.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimes {
    seconds: [f64; 8],
}

impl StageTimes {
    /// Run `f`, adding its wall time to `stage`.
    #[inline]
    pub fn time<R>(&mut self, stage: Stage, f: impl FnOnce() -> R) -> R {
        let t = Instant::now();
        let r = f();
        self.add(stage, t.elapsed().as_secs_f64());
        r
    }

    pub fn add(&mut self, stage: Stage, seconds: f64) {
        self.seconds[stage as usize] += seconds;
    }

    pub fn get(&self, stage: Stage) -> f64 {
        self.seconds[stage as usize]
    }

    pub fn total(&self) -> f64 {
        self.seconds.iter().sum()
    }
}

/// A stopwatch that charges the time since its last lap to a stage.
#[derive(Debug, Clone, Copy)]
pub struct Laps(Instant);

impl Laps {
    pub fn start() -> Self {
        Self(Instant::now())
    }

    /// Charge the time since the last lap (or the start) to `stage`.
    #[inline]
    pub fn lap(&mut self, times: &mut StageTimes, stage: Stage) {
        let now = Instant::now();
        times.add(stage, (now - self.0).as_secs_f64());
        self.0 = now;
    }
}
