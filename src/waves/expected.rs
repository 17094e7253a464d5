//! The wave a case should make, from the theory: the Goring piston's solitary wave or the
//! solitary initial condition, as eta(x, t) and the crest's arrival time at a station.

use super::goring::GoringPiston;
use super::solitary::SolitaryWave;
use crate::case::Case;

/// The theoretical solitary wave of a case.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExpectedWave {
    /// Made by a Goring piston.
    Piston(GoringPiston),
    /// Placed in the tank at the case's start time `start` with its crest at `crest`.
    Initial {
        wave: SolitaryWave,
        crest: f64,
        start: f64,
    },
}

impl ExpectedWave {
    /// The wave of `case`, if it makes one (a solitary initial condition wins over a piston).
    pub fn of(case: &Case) -> Option<Self> {
        if let Some(init) = case.initial.solitary {
            let wave =
                SolitaryWave::new(init.height, case.depth(), case.fluid.gravity, init.theory);
            return Some(Self::Initial {
                wave,
                crest: init.crest,
                start: case.start_time,
            });
        }
        case.goring().map(Self::Piston)
    }

    pub fn wave(&self) -> &SolitaryWave {
        match self {
            Self::Piston(p) => &p.wave,
            Self::Initial { wave, .. } => wave,
        }
    }

    /// Time the crest passes station x (s).
    pub fn crest_time(&self, x: f64) -> f64 {
        match self {
            Self::Piston(p) => p.crest_time(x),
            Self::Initial { wave, crest, start } => start + (x - crest) / wave.celerity(),
        }
    }

    /// Elevation at station x and time t (m).
    pub fn eta(&self, x: f64, t: f64) -> f64 {
        let w = self.wave();
        w.eta(w.celerity() * (t - self.crest_time(x)))
    }
}
