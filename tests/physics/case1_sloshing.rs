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
        // zero crossings of eta (particle noise near zero can cross twice within a few
        // samples: crossings closer than a tenth of the period are one, at their mean)
        let mut cross: Vec<f64> = vec![];
        let mut group: Vec<f64> = vec![];
        for w in rec.windows(2) {
            let ((t0, a), (t1, b)) = (w[0], w[1]);
            if (a > 0.0) != (b > 0.0) {
                let t = t0 + (0.0 - a) * (t1 - t0) / (b - a);
                if group.last().is_some_and(|&g| t - g > 0.1 * period) {
                    cross.push(group.iter().sum::<f64>() / group.len() as f64);
                    group.clear();
                }
                group.push(t);
            }
        }
        if !group.is_empty() {
            cross.push(group.iter().sum::<f64>() / group.len() as f64);
        }
        assert!(
            cross.len() >= 7,
            "at least three periods: crossings {cross:?}"
        );
        // the half period is the least-squares slope of the crossing times against their count:
        // every crossing counts, so one crossing's timing noise (the surface is read on 5 mm
        // particles: +-25 ms at a crossing) moves the period by well under 1 %
        let n = cross.len() as f64;
        let kbar = (n - 1.0) / 2.0;
        let tbar = cross.iter().sum::<f64>() / n;
        let (sxy, sxx) = cross
            .iter()
            .enumerate()
            .fold((0.0, 0.0), |(sxy, sxx), (k, &t)| {
                let dk = k as f64 - kbar;
                (sxy + dk * (t - tbar), sxx + dk * dk)
            });
        let measured = 2.0 * sxy / sxx;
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
        // measured (stop 25): 1.0027 s (-1.5 %), amplitude +3.5 % (1.97 mm in the first second,
        // 2.04 in the last); with `method.dt_max` from 0.47 to 0.90 ms 1.005-1.012 s and -9 % to
        // +3 %: the period is 1 % short and the mode hardly damped. (The first and last crossings
        // alone, the reading before stop 25, scatter over 0.994-1.022 s with the time step.)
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
