//! Flows beyond the specification's cases, as users set them up: a block of water falling
//! into a pool (a splash that runs up the walls and falls back along them), a piston paddle
//! making regular waves from the tank's end (it swings back past the end), and a dam break that
//! goes over the far wall of a low tank.

use crate::common::{gauge_records, run_to};
use mps::particles::Kind;
use mps::pipeline::Simulation;

/// A 2D case of a tank `length` x `height` with water blocks `[x0, z0, x1, z1]` and `extra`
/// TOML (solids), resolved as `mps run` resolves a case file.
fn tank_case(
    name: &str,
    l0: f64,
    end_time: f64,
    [length, height]: [f64; 2],
    water: &[[f64; 4]],
    extra: &str,
) -> mps::case::Case {
    let mut text = format!(
        "name = \"{name}\"\ndim = 2\nl0 = {l0}\nend_time = {end_time}\n\
         [tank]\nlength = {length}\nheight = {height}\n"
    );
    for [x0, z0, x1, z1] in water {
        text += &format!("[[water]]\nmin = [{x0}, {z0}]\nmax = [{x1}, {z1}]\n");
    }
    text += extra;
    let table: toml::Table = toml::from_str(&text).expect("TOML");
    mps::case::resolve(table, "test").expect("a valid case")
}

/// Kinetic plus potential energy of the fluid per unit mass and width (m^4/s^2 in 2D: per
/// particle l0^2 times 1/2 |V|^2 + g z). Water that went over the walls counts too, at rest
/// where it left (its potential energy stays in the sum: a spill does not hide energy made).
fn energy(sim: &Simulation<2>) -> f64 {
    let p = &sim.particles;
    let g = -sim.gravity[1];
    (0..p.len())
        .filter(|&i| matches!(p.kind[i], Kind::Fluid | Kind::Spilled))
        .map(|i| {
            let v = p.vel[i];
            sim.l0 * sim.l0 * (0.5 * (v[0] * v[0] + v[1] * v[1]) + g * p.pos[i][1])
        })
        .sum()
}

/// A 0.2 m square of water falls 0.3 m into a pool 0.2 m deep (l0 = 1 cm). The splash runs up
/// the side walls and falls back along them as a thin film (a few particles of its run-up may
/// go over the 1 m walls: at most 0.5 % of the water). The energy the fall releases
/// (m g 0.3 m) is dissipated, never created: the fluid's energy stays within 2 % of that
/// release above its start, and no particle outruns twice the fall's free-fall speed.
/// (Before the wall condition let a separating surface particle go, `method.surface_separation`,
/// the film drew -4.7e5 Pa from the wall and the run blew up at 1.0 s.)
#[test]
fn a_falling_block_splashes_without_making_energy() {
    crate::common::on_one_thread(|| {
        let case = tank_case(
            "falling-block",
            0.01,
            1.5,
            [1.0, 1.0],
            &[[0.0, 0.0, 1.0, 0.2], [0.4, 0.5, 0.6, 0.7]],
            "",
        );
        let mut sim = Simulation::<2>::new(&case);
        let fluid = sim.particles.count(Kind::Fluid);
        let e0 = energy(&sim);
        let release = 0.2 * 0.2 * 9.81 * 0.3;
        let v_fall = (2.0 * 9.81 * 0.7f64).sqrt();
        let (mut gain, mut fastest) = (f64::MIN, 0.0f64);
        run_to(&mut sim, 1.5, |s| {
            gain = gain.max(energy(s) - e0);
            fastest = fastest.max(s.max_speed());
        });
        let end = energy(&sim) - e0;
        eprintln!(
            "falling block: largest energy gain {:.3} % of the release, {:.1} % at the end; fastest {fastest:.2} m/s (free fall {v_fall:.2})",
            100.0 * gain / release,
            100.0 * end / release
        );
        // Nothing is lost through a wall: every particle is in the tank or went over the top of
        // its 1 m walls with the splash's run-up (`Kind::Spilled`). Whether a few do is chance:
        // stop 33's build spilled none, and 2 with its time steps shortened by 1e-6; stop 34's
        // (steps landing evenly on the output times) 3, and none with them shortened by 1e-6.
        let spilled = sim.particles.count(Kind::Spilled);
        eprintln!("falling block: {spilled} particles over the walls");
        assert_eq!(
            sim.particles.count(Kind::Fluid) + spilled,
            fluid,
            "fluid conserved"
        );
        assert!(
            spilled * 200 <= fluid,
            "{spilled} of {fluid} over the walls"
        );
        assert!(
            gain < 0.02 * release,
            "energy made: {gain:.3e} of {release:.3e}"
        );
        assert!(fastest < 2.0 * v_fall, "fastest {fastest} m/s");
        assert!(end < -0.3 * release, "the splash dissipates: {end:.3e}");
    });
}

/// A piston paddle at the tank's end, X = (S/2) sin(w t) after a one-period ramp, S = 4 cm,
/// T = 1 s, on 0.2 m of water (l0 = 1 cm, 20 layers): the water follows the paddle back past
/// the tank's end (the floor runs under the paddle's sweep) and the waves at 1 m, before the
/// reflection from the far wall returns, have the height of linear wavemaker theory (Biesel:
/// H/S = 2 (cosh 2kh - 1) / (sinh 2kh + 2kh) = 1.01) within 10 %.
#[test]
fn a_piston_paddle_makes_the_linear_theory_wave() {
    crate::common::on_one_thread(|| {
        let (h, stroke, period) = (0.2f64, 0.04f64, 1.0f64);
        let paddle = format!(
            "[[solid]]\nname = \"paddle\"\nmin = [-0.04, 0.0]\nmax = [0.0, 0.4]\n\
             [solid.motion]\nlaw = \"sinusoidal\"\nstroke = {stroke}\nperiod = {period}\n"
        );
        let case = tank_case(
            "regular-waves",
            0.01,
            4.0,
            [2.5, 0.4],
            &[[0.0, 0.0, 2.5, h]],
            &paddle,
        );
        let mut sim = Simulation::<2>::new(&case);
        let fluid = sim.particles.count(Kind::Fluid);
        // dispersion relation w^2 = g k tanh(kh) by Newton's method
        let (g, w) = (9.81, 2.0 * std::f64::consts::PI / period);
        let mut k = w * w / g;
        for _ in 0..50 {
            let f = g * k * (k * h).tanh() - w * w;
            let df = g * (k * h).tanh() + g * k * h / (k * h).cosh().powi(2);
            k -= f / df;
        }
        let kh2 = 2.0 * k * h;
        let height = stroke * 2.0 * (kh2.cosh() - 1.0) / (kh2.sinh() + kh2);
        let mut behind = f64::MAX;
        let recs = gauge_records(&mut sim, h, 4.0, 0.01, &[[0.5, 0.0], [1.0, 0.0]], |s| {
            let p = &s.particles;
            for i in 0..p.len() {
                if p.kind[i] == Kind::Fluid {
                    behind = behind.min(p.pos[i][0]);
                }
            }
        });
        let wave = |rec: &[(f64, f64)], from: f64| {
            let window: Vec<f64> = rec
                .iter()
                .filter(|r| r.0 >= from && r.0 <= 4.0)
                .map(|r| r.1)
                .collect();
            let top = window.iter().copied().fold(f64::MIN, f64::max);
            let trough = window.iter().copied().fold(f64::MAX, f64::min);
            (top - trough, top, trough)
        };
        for (rec, x, from) in [(&recs[0], 0.5, 2.0), (&recs[1], 1.0, 2.5)] {
            let (hm, top, trough) = wave(rec, from);
            eprintln!(
                "regular waves at {x} m: height {hm:.4} m (crest {top:.4}, trough {trough:.4}), Biesel {height:.4} m ({:+.1} %)",
                100.0 * (hm / height - 1.0)
            );
        }
        eprintln!("water followed the paddle to x = {behind:.4} m");
        let measured = wave(&recs[0], 2.0).0;
        assert_eq!(sim.particles.count(Kind::Fluid), fluid, "fluid conserved");
        assert!(
            behind < -0.25 * stroke,
            "the water follows the paddle back: {behind}"
        );
        assert!(
            (measured / height - 1.0).abs() < 0.10,
            "height {measured} against {height}"
        );
    });
}

/// A dam break in a tank lower than the run-up on its far wall: the water that goes over the
/// wall leaves the flow (`Kind::Spilled`, at rest where it crossed: above the wall's top,
/// outside the tank), the run goes on, and the fluid left is all in the tank. At l0 = 5 mm
/// (stop 32): 10-18 of 1,120 particles go over in three perturbed runs (stop 31's build:
/// 13-16). At 1 cm the run-up's tip was one or two particles (0-4 of 280 went over, in either
/// build), too thin to test on.
#[test]
fn water_over_a_wall_leaves_the_flow() {
    crate::common::on_one_thread(|| {
        let case = tank_case(
            "overtopping",
            0.005,
            1.2,
            [0.5, 0.15],
            &[[0.0, 0.0, 0.2, 0.14]],
            "",
        );
        let mut sim = Simulation::<2>::new(&case);
        let fluid = sim.particles.count(Kind::Fluid);
        run_to(&mut sim, 1.2, |_| {});
        let p = &sim.particles;
        let spilled: Vec<usize> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Spilled)
            .collect();
        eprintln!(
            "overtopping: {} of {fluid} particles spilled",
            spilled.len()
        );
        assert!(!spilled.is_empty(), "the water goes over the far wall");
        assert_eq!(p.count(Kind::Fluid) + spilled.len(), fluid, "accounted for");
        for &i in &spilled {
            let [x, z] = p.pos[i];
            assert!(z > 0.15 && !(0.0..=0.5).contains(&x), "spilled at {x}, {z}");
            assert_eq!(p.vel[i], [0.0, 0.0]);
            assert!(
                sim.nb.range(i).is_empty(),
                "a spilled particle has no neighbours"
            );
        }
        for i in 0..p.len() {
            if p.kind[i] == Kind::Fluid {
                assert!(
                    sim.nb
                        .range(i)
                        .all(|q| p.kind[sim.nb.j[q] as usize] != Kind::Spilled)
                );
                let [x, z] = p.pos[i];
                assert!(
                    (-0.005..=0.505).contains(&x) && z > -0.005,
                    "in the tank: {x}, {z}"
                );
            }
        }
    });
}
