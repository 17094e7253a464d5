//! Solitary waves (case 3) against the theory: the Goring piston's wave at the first gauge, and
//! a solitary initial condition propagating 0.5 m. Coarse resolution (l0 = 4 mm, 29 particle
//! layers over the depth).
//!
//! The exact checks (still tank before the piston moves, fluid volume, no particle lost) are
//! those of issue 3. The wave's crest, arrival and width are checked against the theory with
//! the targets (piston wave: crest 6 %, arrival 0.03 s, width 10 %; initial wave: crest
//! 5 %, speed 3 %). The piston wave's crest met its target once the shifting's cap was raised
//! from A = 0.1 to 0.3 (stop 15: -5.1 %, was -7.6 %; README, "Solitary waves").

use crate::common::{fluid_count, gauge_records, simulation};
use mps::case::Case;
use mps::case::presets::{SOLITARY_HEIGHT, solitary_wave};
use mps::method::SolverParams;
use mps::particles::Kind;
use mps::pipeline::Simulation;
use mps::probes::{crest, half_height_duration};
use mps::validate::solitary_wave::{initial_wave_case, piston_case};
use mps::waves::ExpectedWave;

const L0: f64 = 0.004;

fn inside_tank(sim: &Simulation<2>, length: f64) -> bool {
    let p = &sim.particles;
    (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .all(|i| p.pos[i][0] > 0.0 && p.pos[i][0] < length && p.pos[i][1] > 0.0)
}

/// Case 3 with a shorter tank and the piston starting at 0.2 s, as the validation runs it.
fn paddle_case() -> Case {
    piston_case(L0)
}

#[test]
fn piston_wave_at_the_first_gauge_matches_the_theory() {
    crate::common::on_one_thread(|| {
        let case = paddle_case();
        let expected = ExpectedWave::of(&case).unwrap();
        let mut sim = simulation::<2>(&case);
        let fluid0 = fluid_count(&sim);
        let mut still_speed = 0.0f64;
        let x = 0.61;
        let records = gauge_records(
            &mut sim,
            case.depth(),
            case.end_time,
            0.002,
            &[[x, 0.0]],
            |s| {
                if s.time <= 0.2 + 1e-9 {
                    still_speed = still_speed.max(s.max_speed());
                }
            },
        );
        assert!(
            still_speed < 0.01,
            "before the piston moves the tank is still: max speed {still_speed} m/s"
        );
        assert_eq!(
            fluid_count(&sim),
            fluid0,
            "fluid volume (particle count) is exact"
        );
        assert!(
            inside_tank(&sim, case.tank.length),
            "no fluid particle left the tank"
        );
        let rec = &records[0];
        let (t, eta) = crest(rec).unwrap();
        let t_theory = expected.crest_time(x);
        let width = half_height_duration(rec).unwrap();
        let w = expected.wave();
        let width_theory = 2.0 * w.half_height_distance() / w.celerity();
        eprintln!(
            "gauge {x}: crest {eta:.5} m (H {SOLITARY_HEIGHT}) at {t:.4} s (theory {t_theory:.4}), \
         half-height duration {width:.4} s (theory {width_theory:.4})"
        );
        // measured (stop 16, gauge gap 2.1 l0): crest -4.9 %, arrival +0.006 s, half-height
        // duration +4.2 % (stop 15, gap 1.5 l0: -5.1 %, +0.006 s, +4.3 %)
        assert!(
            (eta - SOLITARY_HEIGHT).abs() < 0.06 * SOLITARY_HEIGHT,
            "crest {eta} within 6 % of H"
        );
        assert!(
            (t - t_theory).abs() < 0.03,
            "crest arrival {t} vs {t_theory} within 0.03 s"
        );
        assert!(
            (width / width_theory - 1.0).abs() < 0.10,
            "half-height duration {width} vs {width_theory} within 10 %"
        );
    })
}

#[test]
fn solitary_initial_condition_propagates_with_its_height_and_speed() {
    crate::common::on_one_thread(|| {
        let case = initial_wave_case(L0);
        let length = case.tank.length;
        let expected = ExpectedWave::of(&case).unwrap();
        let c = expected.wave().celerity();
        // stations 0.2 m and 0.7 m ahead of the initial crest: the first one past the initial
        // adjustment of the particles to the theory's surface
        let (x1, x2) = (0.8, 1.3);
        let end = expected.crest_time(x2) + 0.15;
        let mut sim = simulation::<2>(&case);
        let fluid0 = fluid_count(&sim);
        let records = gauge_records(
            &mut sim,
            case.depth(),
            end,
            0.002,
            &[[x1, 0.0], [x2, 0.0]],
            |_| {},
        );
        assert_eq!(fluid_count(&sim), fluid0);
        assert!(inside_tank(&sim, length));
        let (t1, h1) = crest(&records[0]).unwrap();
        let (t2, h2) = crest(&records[1]).unwrap();
        let speed = (x2 - x1) / (t2 - t1);
        eprintln!(
            "crest {h1:.5} m at {x1} m ({t1:.4} s), {h2:.5} m at {x2} m ({t2:.4} s); \
         speed {speed:.4} m/s (theory {c:.4})"
        );
        // measured (stop 15): crest -0.8 % at 0.8 m and -1.8 % at 1.3 m, speed +0.65 %
        for h in [h1, h2] {
            assert!(
                (h - SOLITARY_HEIGHT).abs() < 0.05 * SOLITARY_HEIGHT,
                "crest {h} within 5 % of H"
            );
        }
        assert!(
            (speed / c - 1.0).abs() < 0.03,
            "speed {speed} vs {c} within 3 %"
        );
    })
}

/// Case 3 in a 1 m tank at l0 = 0.0114 m (10 layers over the depth), 2D and 3D (0.2 m wide),
/// to 1.4 s.
fn coarse_case(dim: u8) -> Case {
    let l0 = 0.0114;
    let mut c = solitary_wave(dim, l0);
    let length = 1.0;
    c.tank.length = length;
    c.water[0].max[0] = length;
    // four solid layers in the piston
    c.solid[0].min[0] = -4.0 * l0;
    // walls and piston 0.18 m high (the crest reaches 0.148 m): 11 % fewer particles in 3D
    c.tank.height = 0.18;
    let top = c.solid[0].max.len() - 1;
    c.solid[0].max[top] = c.tank.height;
    c.probes.gauge.truncate(1);
    // the crest passes 0.61 m at ~1.26-1.27 s and falls below 80 % of its height 0.1 s later
    c.end_time = 1.4;
    c
}

/// The gauge records at `stations` of the coarse case in `dim` dimensions, its pressure solved
/// to the relative residual `tolerance`.
fn coarse_records(dim: u8, stations: &[[f64; 2]], tolerance: f64) -> Vec<Vec<(f64, f64)>> {
    let mut case = coarse_case(dim);
    case.method.solver.tolerance = tolerance;
    let depth = case.depth();
    let end = case.end_time;
    if dim == 2 {
        let mut sim = simulation::<2>(&case);
        let n0 = fluid_count(&sim);
        let r = gauge_records(&mut sim, depth, end, 0.002, stations, |_| {});
        assert_eq!(fluid_count(&sim), n0);
        r
    } else {
        let mut sim = simulation::<3>(&case);
        let n0 = fluid_count(&sim);
        let r = gauge_records(&mut sim, depth, end, 0.002, stations, |_| {});
        assert_eq!(fluid_count(&sim), n0, "3D: particles conserved");
        r
    }
}

/// At 10 particle layers over the depth the crest of one run moves with the round-off of the
/// solve. Stop 40 ran the case with solver tolerances from 3e-9 to 2e-8 (two builds, 25 runs
/// each way): the 2D crest at 0.61 m spread with a standard deviation of 1.7 % (0.03268-0.03470
/// m), the 3D one on the centre line 1.2 % (0.03272-0.03445 m), both means within 0.3 % of
/// 0.0335 m. A high or low run is so across the whole width, but less so on the mean of five
/// gauges across its middle 40 % (1.2 % against 1.9 % on the centre line over six runs).
/// So the 2D crest compared with is the mean of nine 2D runs (tolerances 5e-9 to 2e-8, 1.3 s
/// each) and the 3D one the crest of the five gauges' mean elevation in the default's run: the
/// difference then has a standard deviation of about 1.4 %, and the 5 % bound is more than
/// three of them from the ensembles' 0.3 %. Each gauge's crest is the mean's to 3 % (the wave
/// is uniform across the tank; at most 1.4 % off in the six runs above, 0.7 % in the
/// default's).
#[test]
fn three_d_tank_gauges_across_the_width_match_2d() {
    crate::common::on_one_thread(|| {
        let x = 0.61;
        let runs: Vec<(f64, f64)> = (0..9)
            .map(|k| {
                let tolerance = 5e-9 * 4f64.powf(k as f64 / 8.0);
                crest(&coarse_records(2, &[[x, 0.0]], tolerance)[0]).unwrap()
            })
            .collect();
        let n = runs.len() as f64;
        let t2 = runs.iter().map(|r| r.0).sum::<f64>() / n;
        let h2 = runs.iter().map(|r| r.1).sum::<f64>() / n;
        let width = coarse_case(3).tank.width;
        let stations: Vec<[f64; 2]> = [0.3, 0.4, 0.5, 0.6, 0.7]
            .iter()
            .map(|f| [x, f * width])
            .collect();
        let records = coarse_records(3, &stations, SolverParams::default().tolerance);
        let mean: Vec<(f64, f64)> = (0..records[0].len())
            .map(|k| {
                let eta = records.iter().map(|r| r[k].1).sum::<f64>() / records.len() as f64;
                (records[0][k].0, eta)
            })
            .collect();
        let (t3, h3) = crest(&mean).unwrap();
        let each: Vec<f64> = records.iter().map(|r| crest(r).unwrap().1).collect();
        eprintln!(
            "crest at {x} m: 2D {h2:.5} m at {t2:.4} s (mean of {runs:?}), 3D {h3:.5} m at \
             {t3:.4} s (gauges across the width {each:?})"
        );
        // measured (stop 40, the coarsest solve by its inverse): 2D 0.03329 m (nine runs),
        // 3D 0.03423 m (+2.8 %); stop 16, one run each on the centre line: 2D 0.03304 m at
        // 1.2574 s, 3D 0.03331 m (+0.8 %) at 1.2698 s
        assert!(
            (h3 / h2 - 1.0).abs() < 0.05,
            "3D crest {h3} vs 2D {h2} within 5 %"
        );
        assert!((t3 - t2).abs() < 0.05, "3D crest time {t3} vs 2D {t2}");
        for (s, h) in stations.iter().zip(&each) {
            assert!(
                (h / h3 - 1.0).abs() < 0.03,
                "the crest {h} m at y = {} m within 3 % of the width's {h3} m",
                s[1]
            );
        }
    })
}
