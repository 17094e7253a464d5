//! Case 3, solitary waves against theory (the measurements of `tests/physics/case3_solitary_wave.rs`), from the
//! wave gauges of the run (`probes/<gauge>.csv`, sampled every 0.002 s):
//!
//! - the initial solitary wave (third order, H = 0.0343 m, crest at 0.6 m) at gauges 0.8 m and
//!   1.3 m: crest heights within 5 % of H, speed between the gauges within 3 % of the
//!   third-order celerity (issue 3's targets);
//! - the Goring piston's wave at the 0.61 m gauge (a 1.3 m tank, the piston starting at 0.2 s):
//!   crest arrival within 0.03 s of the theory, duration above half height within 10 % (the
//!   targets), crest height within 6 % of H (issue 3's target at l0 = 4 mm: -5.1 % there; at
//!   2 mm the target is 3 %), the tank still before the piston moves.

use super::{Check, Level, Plots, Runner, ValidationCase, observe_any};
use crate::case::presets::{SOLITARY_HEIGHT, solitary_wave};
use crate::case::{Case, GaugeSpec, Motion, SolitaryInit};
use crate::output::read_csv;
use crate::particles::Kind;
use crate::pipeline::Simulation;
use crate::probes::{crest, half_height_duration};
use crate::run::Observer;
use crate::waves::{ExpectedWave, Theory};
use std::any::Any;
use std::path::Path;

/// A gauge's record (time, eta) from a run folder.
pub fn gauge_record(run_dir: &Path, gauge: &str) -> Result<Vec<(f64, f64)>, String> {
    let path = run_dir.join("probes").join(format!("{gauge}.csv"));
    let (_, rows) = read_csv(&path).map_err(|e| e.to_string())?;
    Ok(rows
        .into_iter()
        .filter_map(|(t, v)| v.first().map(|&e| (t, e)))
        .collect())
}

/// Fluid count at the start and the end, the largest speed before `still_until`, and whether
/// every fluid particle stayed in the tank.
#[derive(Debug, Default)]
struct Watch {
    still_until: f64,
    still_speed: f64,
    fluid: (usize, usize),
    seen: bool,
    length: f64,
    inside: bool,
}

impl Watch {
    fn see<const D: usize>(&mut self, sim: &Simulation<D>) {
        let p = &sim.particles;
        let n = p.count(Kind::Fluid);
        if !self.seen {
            self.fluid.0 = n;
            self.seen = true;
        }
        self.fluid.1 = n;
        if sim.time <= self.still_until + 1e-9 {
            self.still_speed = self.still_speed.max(sim.max_speed());
        }
        self.inside = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid)
            .all(|i| p.pos[i][0] > 0.0 && p.pos[i][0] < self.length && p.pos[i][D - 1] > 0.0);
    }
}

impl Observer for Watch {
    fn observe(&mut self, sim: &dyn Any) {
        observe_any!(self, sim);
    }
}

/// Case 3 in a 1.8 m tank without the piston, a third-order solitary wave starting with its
/// crest at 0.6 m (no gauges, end time of the preset).
pub fn initial_wave_case(l0: f64) -> Case {
    let mut c = solitary_wave(2, l0);
    let length = 1.8;
    c.tank.length = length;
    c.water[0].max[0] = length;
    c.solid.clear();
    c.initial.solitary = Some(SolitaryInit {
        height: SOLITARY_HEIGHT,
        crest: 0.6,
        theory: Theory::Third,
    });
    c
}

/// Case 3 in a 1.3 m tank (the end wall's reflection reaches the gauge at 0.61 m only after
/// 2.2 s), the piston starting at 0.2 s, to 1.85 s (the wave's back has then fallen below half
/// height at the gauge).
pub fn piston_case(l0: f64) -> Case {
    let mut c = solitary_wave(2, l0);
    let length = 1.3;
    c.tank.length = length;
    c.water[0].max[0] = length;
    c.solid[0].motion = Motion::Goring {
        height: SOLITARY_HEIGHT,
        depth: 0.0,
        start: 0.2,
        theory: Theory::First,
    };
    c.end_time = 1.85;
    c
}

fn gauges(c: &mut Case, stations: &[f64]) {
    c.probes.gauge = stations
        .iter()
        .map(|&x| GaugeSpec {
            name: format!("gauge_{x:.2}"),
            x,
            y: None,
        })
        .collect();
    c.output.probe_interval = 0.002;
}

/// The initial solitary wave: l0 = 5 mm (quick) or 2 mm (full, the paper's).
pub struct InitialWave;

const X1: f64 = 0.8;
const X2: f64 = 1.3;

impl ValidationCase for InitialWave {
    fn name(&self) -> String {
        "solitary-initial".into()
    }

    fn case(&self, level: Level) -> Case {
        let l0 = if level == Level::Quick { 0.005 } else { 0.002 };
        let mut c = initial_wave_case(l0);
        gauges(&mut c, &[X1, X2]);
        c.end_time = ExpectedWave::of(&c).map_or(1.0, |w| w.crest_time(X2) + 0.15);
        c
    }

    fn measure(&self, case: &Case, run_dir: &Path, run: &mut Runner<'_>) -> (Vec<Check>, Plots) {
        let name = self.name();
        let mut w = Watch {
            length: case.tank.length,
            ..Default::default()
        };
        if let Err(e) = run(&mut w) {
            return (vec![Check::missing(&name, "run", e)], vec![]);
        }
        let Some(expected) = ExpectedWave::of(case) else {
            return (
                vec![Check::missing(&name, "theory", "no wave".into())],
                vec![],
            );
        };
        let c = expected.wave().celerity();
        let mut checks = vec![];
        let mut crests = vec![];
        for x in [X1, X2] {
            let g = format!("gauge_{x:.2}");
            match gauge_record(run_dir, &g).map(|r| crest(&r)) {
                Ok(Some((t, h))) => {
                    crests.push((t, h));
                    checks.push(Check::relative(
                        &name,
                        &format!("crest height at {x} m"),
                        h,
                        SOLITARY_HEIGHT,
                        "m",
                        0.05,
                        0.05,
                    ));
                }
                Ok(None) => checks.push(Check::missing(&name, &g, "no crest".into())),
                Err(e) => checks.push(Check::missing(&name, &g, e)),
            }
        }
        if let [(t1, _), (t2, _)] = crests[..] {
            let speed = (X2 - X1) / (t2 - t1);
            checks.push(Check::relative(
                &name,
                &format!("crest speed between {X1} and {X2} m"),
                speed,
                c,
                "m/s",
                0.03,
                0.03,
            ));
        }
        checks.push(Check::particles_conserved(&name, w.fluid.0, w.fluid.1));
        checks.push(Check::at_target(
            &name,
            "fluid inside the tank at the end",
            f64::from(u8::from(w.inside)),
            if w.inside { "yes" } else { "no" }.into(),
            "yes".into(),
            "every particle".into(),
            w.inside,
        ));
        (checks, vec![])
    }
}

/// The Goring piston's wave: l0 = 4 mm (quick) or 2 mm (full, the paper's), in a 1.3 m tank,
/// the piston starting at 0.2 s, to 1.85 s (the test runs l0 = 4 mm).
pub struct PistonWave;

const X_PISTON: f64 = 0.61;

impl ValidationCase for PistonWave {
    fn name(&self) -> String {
        "solitary-piston".into()
    }

    fn case(&self, level: Level) -> Case {
        let l0 = if level == Level::Quick { 0.004 } else { 0.002 };
        let mut c = piston_case(l0);
        gauges(&mut c, &[X_PISTON]);
        c
    }

    fn measure(&self, case: &Case, run_dir: &Path, run: &mut Runner<'_>) -> (Vec<Check>, Plots) {
        let name = self.name();
        let mut w = Watch {
            still_until: 0.2,
            length: case.tank.length,
            ..Default::default()
        };
        if let Err(e) = run(&mut w) {
            return (vec![Check::missing(&name, "run", e)], vec![]);
        }
        let Some(expected) = ExpectedWave::of(case) else {
            return (
                vec![Check::missing(&name, "theory", "no wave".into())],
                vec![],
            );
        };
        let mut checks = vec![Check::at_target(
            &name,
            "largest fluid speed before the piston moves (0.2 s)",
            w.still_speed,
            format!("{:.2e} m/s", w.still_speed),
            "0 (still water)".into(),
            "below 0.01 m/s".into(),
            w.still_speed < 0.01,
        )];
        let g = format!("gauge_{X_PISTON:.2}");
        match gauge_record(run_dir, &g) {
            Ok(rec) => match (crest(&rec), half_height_duration(&rec)) {
                (Some((t, h)), Some(width)) => {
                    let t_theory = expected.crest_time(X_PISTON);
                    let wave = expected.wave();
                    let width_theory = 2.0 * wave.half_height_distance() / wave.celerity();
                    // issue 3: 6 % at l0 = 4 mm, 3 % at the paper's 2 mm
                    let target = if case.l0 < 0.003 { 0.03 } else { 0.06 };
                    checks.push(Check::relative(
                        &name,
                        &format!("crest height at {X_PISTON} m"),
                        h,
                        SOLITARY_HEIGHT,
                        "m",
                        0.06,
                        target,
                    ));
                    checks.push(Check::at_target(
                        &name,
                        &format!("crest arrival at {X_PISTON} m"),
                        t - t_theory,
                        format!("{t:.4} s ({:+.3} s)", t - t_theory),
                        format!("{t_theory:.4} s (theory)"),
                        "within 0.03 s".into(),
                        (t - t_theory).abs() < 0.03,
                    ));
                    checks.push(Check::relative(
                        &name,
                        "duration above half height",
                        width,
                        width_theory,
                        "s",
                        0.10,
                        0.10,
                    ));
                }
                _ => checks.push(Check::missing(&name, &g, "no crest".into())),
            },
            Err(e) => checks.push(Check::missing(&name, &g, e)),
        }
        checks.push(Check::particles_conserved(&name, w.fluid.0, w.fluid.1));
        checks.push(Check::at_target(
            &name,
            "fluid inside the tank at the end",
            f64::from(u8::from(w.inside)),
            if w.inside { "yes" } else { "no" }.into(),
            "yes".into(),
            "every particle".into(),
            w.inside,
        ));
        (checks, vec![])
    }
}
