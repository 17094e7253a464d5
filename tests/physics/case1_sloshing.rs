//! The first sloshing mode of the still-water tank (case 1: 0.5 m x 0.114 m, l0 = 5 mm): started
//! from the potential-flow velocity of the mode, the surface must oscillate with the period of the
//! linear dispersion relation w^2 = g k tanh(k d), k = pi / L (1.018 s; the non-dispersive
//! shallow-water period would be 0.94 s), and keep its amplitude (a small wave is hardly damped).

use crate::common::{gauge_records, simulation};
use mps::case::presets::still_water;
use mps::particles::Kind;
use std::f64::consts::PI;

#[test]
fn first_sloshing_mode_has_the_linear_period() {
    crate::common::on_one_thread(|| {
        let case = still_water(2, 0.005);
        let mut sim = simulation::<2>(&case);
        let (length, d, g) = (case.tank.length, case.depth(), case.fluid.gravity);
        let k = PI / length;
        let omega = (g * k * (k * d).tanh()).sqrt();
        let period = 2.0 * PI / omega;
        // velocity potential phi = (u0/k) cos(kx) cosh(kz)/cosh(kd): 2 mm of surface amplitude
        let u0 = 0.02;
        for i in 0..sim.particles.len() {
            if sim.particles.kind[i] == Kind::Fluid {
                let [x, z] = sim.particles.pos[i];
                let (c, s) = (
                    (k * z).cosh() / (k * d).cosh(),
                    (k * z).sinh() / (k * d).cosh(),
                );
                sim.particles.vel[i] = [u0 * (k * x).sin() * c, -u0 * (k * x).cos() * s];
            }
        }
        let rec = gauge_records(&mut sim, d, 4.0, 0.002, &[[0.04, 0.0]], |_| {}).remove(0);
        // zero crossings of eta; a period spans three of them
        let mut cross = vec![];
        for w in rec.windows(2) {
            let ((t0, a), (t1, b)) = (w[0], w[1]);
            if (a > 0.0) != (b > 0.0) {
                cross.push(t0 + (0.0 - a) * (t1 - t0) / (b - a));
            }
        }
        assert!(
            cross.len() >= 7,
            "at least three periods: crossings {cross:?}"
        );
        let measured = (cross[cross.len() - 1] - cross[0]) / ((cross.len() - 1) as f64 / 2.0);
        let peak = |from: f64, to: f64| {
            rec.iter()
                .filter(|r| r.0 >= from && r.0 < to)
                .map(|r| r.1.abs())
                .fold(0.0, f64::max)
        };
        let (first, last) = (peak(0.0, 1.0), peak(3.0, 4.0));
        eprintln!(
            "sloshing period {measured:.4} s (linear {period:.4} s, shallow water {:.4} s); \
         amplitude {first:.5} m in the first second, {last:.5} m in the last",
            2.0 * PI / (k * (g * d).sqrt())
        );
        // measured: 1.013 s (-0.4 %), amplitude -10 % (1.95 mm in the first second, 1.75 in the last)
        assert!(
            (measured / period - 1.0).abs() < 0.02,
            "period {measured} vs linear theory {period}"
        );
        assert!(
            (last / first - 1.0).abs() < 0.2,
            "amplitude {first} -> {last} kept within 20 %"
        );
    })
}
