//! Helpers shared by the case-level tests.
#![allow(dead_code)]

use mps::case::Case;
use mps::particles::Kind;
use mps::pipeline::Simulation;
use mps::probes::WaveGauge;
use mps::step::timestep::land_on;

/// Martin & Moyce (1952), n^2 = 2, surge front: T = t sqrt(2 g / a), Z = x_front / a.
/// Source: Phil. Trans. R. Soc. A 244:312-324, tabulated values for a = 2.25 in (project
/// reference table martin-moyce-1952.csv, copied here).
pub const MARTIN_MOYCE_FRONT: [(f64, f64); 15] = [
    (0.41, 1.11),
    (0.84, 1.22),
    (1.19, 1.44),
    (1.43, 1.67),
    (1.63, 1.89),
    (1.83, 2.11),
    (1.98, 2.33),
    (2.20, 2.56),
    (2.32, 2.78),
    (2.51, 3.00),
    (2.65, 3.22),
    (2.83, 3.44),
    (2.98, 3.67),
    (3.11, 3.89),
    (3.33, 4.11),
];

/// Advance a simulation to `end`, calling `each` after every step.
pub fn run_to<const D: usize>(
    sim: &mut Simulation<D>,
    end: f64,
    mut each: impl FnMut(&Simulation<D>),
) {
    // the last steps before `end` are evened out as in a run: no sliver step
    while sim.time < end - 1e-9 {
        let dt = land_on(sim.time, sim.courant_dt(), end);
        sim.advance(dt).expect("the step succeeds");
        if (sim.time - end).abs() < 1e-9 {
            sim.time = end;
        }
        each(sim);
    }
}

pub fn fluid_count<const D: usize>(sim: &Simulation<D>) -> usize {
    sim.particles.count(Kind::Fluid)
}

/// Build a simulation of a case after the same resolution a user's run gets (scheme defaults,
/// validation).
pub fn simulation<const D: usize>(case: &Case) -> Simulation<D> {
    let table = match toml::Value::try_from(case).unwrap() {
        toml::Value::Table(t) => t,
        _ => unreachable!(),
    };
    let resolved = mps::case::resolve(table, "test").expect("a valid case");
    Simulation::<D>::new(&resolved)
}

/// Run to `end`, sampling the gauges at `stations` ((x, y); y is unused in 2D) every `every`
/// seconds (elevation above the still water as built, `depth`).
pub fn gauge_records<const D: usize>(
    sim: &mut Simulation<D>,
    depth: f64,
    end: f64,
    every: f64,
    stations: &[[f64; 2]],
    mut check: impl FnMut(&Simulation<D>),
) -> Vec<Vec<(f64, f64)>> {
    let mut gauges: Vec<WaveGauge<D>> = stations
        .iter()
        .map(|&s| WaveGauge::new("g", s, depth))
        .collect();
    let mut records = vec![vec![]; stations.len()];
    let mut k = 0usize;
    loop {
        if sim.time + 1e-9 >= k as f64 * every {
            for (g, r) in gauges.iter_mut().zip(records.iter_mut()) {
                r.push((sim.time, g.column_height(&sim.particles, sim.l0) - depth));
            }
            check(sim);
            k += 1;
        }
        if sim.time >= end - 1e-9 {
            return records;
        }
        let target = k as f64 * every;
        let dt = land_on(sim.time, sim.courant_dt(), target);
        sim.advance(dt).expect("the step succeeds");
        if (sim.time - target).abs() < 1e-9 {
            sim.time = target;
        }
    }
}
