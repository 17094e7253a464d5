//! Case 1, still water (the measurements of `tests/physics/case1_still_water.rs`): the tank stays still
//! (largest fluid speed at the end below 0.01 m/s), the pressure is hydrostatic (least-squares
//! fits p = a z + b over the interior fluid every 0.05 s over the last second: their median's
//! slope and every single fit's within 2 % of rho g, the median zero within one l0 of the top
//! particles), no particle is lost or leaves the tank.

use super::{Check, Level, Plots, Runner, ValidationCase, observe_any};
use crate::case::{Case, presets};
use crate::output::plot::Panel;
use crate::particles::Kind;
use crate::pipeline::Simulation;
use crate::run::Observer;
use std::any::Any;
use std::path::Path;

/// Least-squares line p = a z + b over the interior fluid (two spacings off the walls and the
/// surface), and the height of the top fluid particle: (a, b, top).
pub fn hydrostatic_fit<const D: usize>(sim: &Simulation<D>, size: &[f64]) -> (f64, f64, f64) {
    let p = &sim.particles;
    let l0 = sim.l0;
    let top = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| p.pos[i][D - 1])
        .fold(f64::MIN, f64::max);
    let (mut n, mut sz, mut sp, mut szz, mut szp) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for i in 0..p.len() {
        let x = &p.pos[i];
        let inside = (0..D - 1).all(|k| x[k] > 2.0 * l0 && x[k] < size[k] - 2.0 * l0);
        if p.kind[i] == Kind::Fluid
            && !p.surface[i]
            && inside
            && x[D - 1] > 2.0 * l0
            && x[D - 1] < top - 2.0 * l0
        {
            let (z, pr) = (x[D - 1], p.pressure[i]);
            n += 1.0;
            sz += z;
            sp += pr;
            szz += z * z;
            szp += z * pr;
        }
    }
    let a = (n * szp - sz * sp) / (n * szz - sz * sz);
    let b = (sp - a * sz) / n;
    (a, b, top)
}

/// Median of a sample (mean of the middle two for an even count); NaN when empty.
pub fn median(v: &[f64]) -> f64 {
    let mut v: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// What the run shows: fits over the last second, speeds, the final state.
#[derive(Debug, Default)]
struct Watch {
    end: f64,
    size: Vec<f64>,
    rho_g: f64,
    next_fit: usize,
    slopes: Vec<f64>,
    zeros: Vec<f64>,
    l0: f64,
    speed: Vec<(f64, f64)>,
    fluid: (usize, usize),
    outside: usize,
    max_speed_end: f64,
    profile: Vec<(f64, f64)>,
    top: f64,
}

impl Watch {
    fn see<const D: usize>(&mut self, sim: &Simulation<D>) {
        let t = sim.time;
        let vmax = sim.max_speed();
        self.speed.push((t, vmax));
        let fluid = sim.particles.count(Kind::Fluid);
        if self.speed.len() == 1 {
            self.fluid.0 = fluid;
        }
        self.fluid.1 = fluid;
        // fits at end - 1 + 0.05 k, k = 1..=20 (the run lands on multiples of 0.05 s)
        let due = self.end - 1.0 + 0.05 * (self.next_fit + 1) as f64;
        if self.next_fit < 20 && (t - due).abs() < 1e-9 {
            let (a, b, top) = hydrostatic_fit(sim, &self.size);
            self.slopes.push(-a / self.rho_g);
            self.zeros.push(-b / a - top);
            self.next_fit += 1;
        } else if self.next_fit < 20 && t > due + 1e-9 {
            self.next_fit += 1; // not landed on (an output interval not dividing 0.05 s)
        }
        if t >= self.end - 1e-9 {
            let p = &sim.particles;
            self.max_speed_end = vmax;
            self.outside = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid)
                .filter(|&i| {
                    (0..D).any(|k| p.pos[i][k] <= 0.0 || (k < D - 1 && p.pos[i][k] >= self.size[k]))
                })
                .count();
            let top = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid)
                .map(|i| p.pos[i][D - 1])
                .fold(f64::MIN, f64::max);
            self.top = top;
            self.profile = (0..p.len())
                .filter(|&i| p.kind[i] == Kind::Fluid && !p.surface[i])
                .map(|i| (top - p.pos[i][D - 1], p.pressure[i]))
                .collect();
        }
    }
}

impl Observer for Watch {
    fn observe(&mut self, sim: &dyn Any) {
        observe_any!(self, sim);
    }
}

/// The validation case: 2D (quick: l0 = 10 mm, 2 s; full: l0 = 5 mm, 10 s) or the 3D box of
/// the test (full only: 0.1 x 0.05 x 0.05 m of water, l0 = 5 mm, 2 s).
pub struct StillWater {
    pub dim: u8,
}

impl ValidationCase for StillWater {
    fn name(&self) -> String {
        if self.dim == 2 {
            "still-water".into()
        } else {
            "still-water-3d".into()
        }
    }

    fn case(&self, level: Level) -> Case {
        let mut c = if self.dim == 3 {
            let mut c = presets::still_water(3, 0.005);
            c.tank.length = 0.1;
            c.tank.width = 0.05;
            c.tank.height = 0.07;
            c.water[0].max = vec![0.1, 0.05, 0.05];
            c.probes.pressure.clear();
            c.end_time = 2.0;
            c
        } else {
            match level {
                Level::Quick => {
                    let mut c = presets::still_water(2, 0.01);
                    c.end_time = 2.0;
                    c
                }
                Level::Full => presets::still_water(2, 0.005),
            }
        };
        c.output.interval = 0.05;
        c
    }

    fn measure(&self, case: &Case, _run_dir: &Path, run: &mut Runner<'_>) -> (Vec<Check>, Plots) {
        let name = self.name();
        let d = case.dim as usize;
        let size = if d == 2 {
            vec![case.tank.length, case.tank.height]
        } else {
            vec![case.tank.length, case.tank.width, case.tank.height]
        };
        let mut w = Watch {
            end: case.end_time,
            size,
            rho_g: case.fluid.density * case.fluid.gravity,
            l0: case.l0,
            ..Default::default()
        };
        if let Err(e) = run(&mut w) {
            return (vec![Check::missing(&name, "run", e)], vec![]);
        }
        let (slope, zero) = (median(&w.slopes), median(&w.zeros));
        // the single fit farthest from rho g (a still tank is hydrostatic at every step, not
        // only on the median)
        let worst = w
            .slopes
            .iter()
            .copied()
            .max_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()))
            .unwrap_or(f64::NAN);
        let checks = vec![
            Check::at_target(
                &name,
                "largest fluid speed at the end",
                w.max_speed_end,
                format!("{:.2e} m/s", w.max_speed_end),
                "0 (still water)".into(),
                "below 0.01 m/s".into(),
                w.max_speed_end < 0.01,
            ),
            Check::relative(
                &name,
                "hydrostatic slope (median of 20 fits over the last second)",
                slope,
                1.0,
                "rho g",
                0.02,
                0.02,
            ),
            Check::relative(
                &name,
                "hydrostatic slope (the fit of the 20 farthest from rho g)",
                worst,
                1.0,
                "rho g",
                0.02,
                0.02,
            ),
            Check::at_target(
                &name,
                "pressure zero from the top particles (median)",
                zero / w.l0,
                format!("{:+.3} l0", zero / w.l0),
                "+0.5 l0 (the water's surface, half a spacing above the top particles)".into(),
                "within 1 l0 of the top particles".into(),
                zero.abs() < w.l0,
            ),
            Check::particles_conserved(&name, w.fluid.0, w.fluid.1),
            Check::at_target(
                &name,
                "fluid particles outside the tank at the end",
                w.outside as f64,
                w.outside.to_string(),
                "0".into(),
                "none".into(),
                w.outside == 0,
            ),
        ];
        let rho_g = w.rho_g;
        let mut line: Vec<(f64, f64)> = w.profile.iter().map(|&(h, _)| (h, rho_g * h)).collect();
        line.sort_by(|a, b| a.0.total_cmp(&b.0));
        let plots = vec![
            (
                "speed".into(),
                vec![Panel {
                    title: format!("{name}: largest fluid speed"),
                    y_label: "max |V| (m/s)".into(),
                    measured: w.speed,
                    ..Default::default()
                }],
            ),
            (
                "pressure".into(),
                vec![Panel {
                    title: format!(
                        "{name}: pressure of the interior fluid at t = {} s against depth",
                        case.end_time
                    ),
                    y_label: "p (Pa)".into(),
                    x_label: "depth below the top particles (m)".into(),
                    measured: {
                        let mut m = w.profile;
                        m.sort_by(|a, b| a.0.total_cmp(&b.0));
                        m
                    },
                    measured_label: "particles".into(),
                    measured_points: true,
                    theory: line,
                    theory_label: "rho g depth".into(),
                    ..Default::default()
                }],
            ),
        ];
        (checks, plots)
    }
}
