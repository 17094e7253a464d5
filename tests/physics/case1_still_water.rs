//! Case 1: still water stays still, hydrostatic, sealed (cases.md; issue acceptance).
#![allow(clippy::needless_range_loop)]

use crate::common::*;
use mps::case::presets;
use mps::dim;
use mps::particles::Kind;
use mps::pipeline::Simulation;

/// The measurements of `mps validate` (src/validate/still_water.rs).
use mps::validate::still_water::{hydrostatic_fit, median};

fn check_still<const D: usize>(mut sim: Simulation<D>, end: f64, size: Vec<f64>) {
    let fluid0 = fluid_count(&sim);
    let total0 = sim.particles.len();
    let l0 = sim.l0;
    // the hydrostatic fit every 0.05 s over the last second: every fit, not only their median,
    // within 0.5 % since stop 34 (the issue asks 2 %). Each fit is taken at a step that lands
    // on its time; until stop 33 the last one or two steps before it were cut short, and the
    // number-density source's 1/dt^2 lifted the pressure there: 0.9922-0.9924 rho g at every
    // fit, 1.0000 since the steps are made equal (2D and 3D). With the floor 0.01 of stops
    // 15-31 the shift stirred the tank after ~4 s, single fits 0.883-1.261. And the speed
    // below the bound at each
    run_to(&mut sim, end - 1.0, |_| {});
    let (mut slopes, mut zeros, mut speeds) = (vec![], vec![], vec![]);
    for k in 1..=20 {
        run_to(&mut sim, end - 1.0 + 0.05 * k as f64, |_| {});
        let (a, b, top) = hydrostatic_fit(&sim, &size);
        slopes.push(-a / (sim.rho * 9.81));
        zeros.push(-b / a - top);
        speeds.push(sim.max_speed());
    }
    let (slope, zero) = (median(&slopes), median(&zeros));
    let vmax = sim.max_speed();
    eprintln!(
        "{D}D still water at {end} s: max speed {vmax:.3e} m/s ({:.3e} at most over the last second); over the last second: median slope/rho g {slope:.4} (range {:.4}..{:.4}), median zero - top {:.3} l0",
        speeds.iter().copied().fold(0.0, f64::max),
        slopes.iter().copied().fold(f64::MAX, f64::min),
        slopes.iter().copied().fold(f64::MIN, f64::max),
        zero / l0
    );
    assert!((slope - 1.0).abs() < 0.005, "slope {slope} of rho g");
    for (k, (s, v)) in slopes.iter().zip(&speeds).enumerate() {
        assert!(
            (s - 1.0).abs() < 0.005 && *v < 0.01,
            "fit {k} of the last second: slope {s} of rho g, max speed {v} m/s"
        );
    }
    assert!(
        zero.abs() < l0,
        "pressure zero {zero} m from the top particles"
    );
    // and at the water's surface, half a spacing above the top particles' centres, within a
    // tenth of a spacing (`method.surface_head`; with P = 0 at the top particles it sat on
    // them: -0.000 l0; stop 33 0.425 l0 in 2D and 0.400 l0 in 3D with the fit's slope 0.992
    // rho g; stop 34 0.485 and 0.471 l0 with 1.0000). A tenth, because the fit's zero moves
    // with its slope: 1 % of slope over the ten layers of the 3D box is 0.1 l0, and the slope
    // may drift by the 0.5 % above
    assert!(
        (zero / l0 - 0.5).abs() < 0.1,
        "pressure zero {} l0 above the top particles, not at the surface (0.5 l0)",
        zero / l0
    );
    assert_eq!(sim.particles.len(), total0);
    assert_eq!(fluid_count(&sim), fluid0);
    assert!(vmax < 0.01, "max speed {vmax} m/s");
    // no particle outside the tank
    let p = &sim.particles;
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            for k in 0..D {
                assert!(
                    p.pos[i][k] > 0.0,
                    "particle {i} left the tank: {:?}",
                    p.pos[i]
                );
                if k < D - 1 {
                    assert!(
                        p.pos[i][k] < size[k],
                        "particle {i} left the tank: {:?}",
                        p.pos[i]
                    );
                }
            }
            assert!(dim::norm(&p.vel[i]).is_finite());
        }
    }
}

#[test]
fn still_water_2d_stays_still_for_10_s() {
    crate::common::on_one_thread(|| {
        let case = presets::still_water(2, 0.005);
        check_still(
            simulation::<2>(&case),
            10.0,
            vec![case.tank.length, case.tank.height],
        );
    })
}

#[test]
fn still_water_3d_small_box_stays_still_for_2_s() {
    crate::common::on_one_thread(|| {
        let l0 = 0.005;
        let mut case = presets::still_water(3, l0);
        case.tank.length = 0.1;
        case.tank.width = 0.05;
        case.tank.height = 0.07;
        case.water[0].max = vec![0.1, 0.05, 0.05];
        case.probes.pressure.clear();
        check_still(
            simulation::<3>(&case),
            2.0,
            vec![case.tank.length, case.tank.width, case.tank.height],
        );
    })
}
