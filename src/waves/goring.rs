//! The Goring (1979) piston trajectory that generates a solitary wave (Eq. 15-18): the piston
//! moves with the depth-averaged velocity under the wave, U = c eta/(d + eta). With xi the
//! distance from the wave's crest back to the piston this integrates, for any permanent profile,
//! to X - S/2 = (1/d) int_0^xi eta, xi = c (t - T/2) - (X - S/2): for the first-order profile
//! X = S/2 + (H/(k d)) tanh[k(c (t - T/2) - (X - S/2))] (Eq. 16), solved for X by Newton's
//! method. The third-order profile (a sum of sech^2, sech^4 and sech^6) has a closed-form
//! integral too, so the same Newton solve drives a piston for it (S and T from the same integral;
//! an option beyond the paper: the first-order stroke displaces 7 % less water than the
//! third-order wave of the same height at H/d = 0.3).

use super::solitary::{SolitaryWave, Theory};

/// The piston stroke of a solitary wave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoringPiston {
    pub wave: SolitaryWave,
    /// Time the piston starts (s).
    pub start: f64,
}

/// Goring's half-length of the stroke's wave in units of 1/k (Eq. 18).
const HALF_LENGTH: f64 = 3.8;

impl GoringPiston {
    /// The piston for a wave of `height` on `depth` (first-order theory, as in Goring 1979).
    pub fn new(height: f64, depth: f64, gravity: f64, start: f64) -> Self {
        Self::with_theory(height, depth, gravity, start, Theory::First)
    }

    /// The piston for a wave of the given theory's profile and celerity.
    pub fn with_theory(height: f64, depth: f64, gravity: f64, start: f64, theory: Theory) -> Self {
        Self {
            wave: SolitaryWave::new(height, depth, gravity, theory),
            start,
        }
    }

    /// Coefficients (a, b, c) of eta/d = a s^2 + b s^4 + c s^6, s = sech(k xi).
    fn sech_powers(&self) -> [f64; 3] {
        let e = self.wave.epsilon();
        match self.wave.theory {
            Theory::First => [e, 0.0, 0.0],
            // s^2 q^2 = s^2 - s^4, s^4 q^2 = s^4 - s^6 in the third-order profile
            Theory::Third => {
                let (e2, e3) = (e * e, e * e * e);
                let c6 = 101.0 / 80.0 * e3;
                [e - 0.75 * e2 + 0.625 * e3, 0.75 * e2 - 0.625 * e3 - c6, c6]
            }
        }
    }

    /// (1/d) int_0^xi eta as a function of q = tanh(k xi), times k: the piston's displacement
    /// from mid-stroke, and its derivative in k xi (= eta/d).
    fn displacement_k(&self, q: f64) -> (f64, f64) {
        let [a, b, c] = self.sech_powers();
        let (q2, s2) = (q * q, 1.0 - q * q);
        // int s^2 = q, int s^4 = q - q^3/3, int s^6 = q - 2 q^3/3 + q^5/5
        let w = a * q + b * (q - q * q2 / 3.0) + c * (q - 2.0 * q * q2 / 3.0 + q * q2 * q2 / 5.0);
        (w, s2 * (a + s2 * (b + s2 * c)))
    }

    /// Stroke S = (2/d) int_0^inf eta: sqrt(16 H d / 3) for the first order (Eq. 17).
    pub fn stroke(&self) -> f64 {
        match self.wave.theory {
            Theory::First => (16.0 * self.wave.height * self.wave.depth / 3.0).sqrt(),
            Theory::Third => 2.0 * self.displacement_k(1.0).0 / self.wave.k(),
        }
    }

    /// Duration T = (2/(k c)) (3.8 + H/d) (Eq. 18): the wave from k xi = -3.8 to 3.8 passes the
    /// piston; for the third order the same span, (2/c) (3.8/k + S/2).
    pub fn duration(&self) -> f64 {
        let (k, c) = (self.wave.k(), self.wave.celerity());
        match self.wave.theory {
            Theory::First => 2.0 / (k * c) * (HALF_LENGTH + self.wave.epsilon()),
            Theory::Third => 2.0 / c * (HALF_LENGTH / k + 0.5 * self.stroke()),
        }
    }

    /// Phase k(c(t - t_start - T/2) - (X - S/2)) of the wave at the piston.
    fn phase(&self, tau: f64, x: f64) -> f64 {
        let w = &self.wave;
        w.k() * (w.celerity() * (tau - 0.5 * self.duration()) - (x - 0.5 * self.stroke()))
    }

    /// Piston position X(t) (m): X(0) before the start, the Newton solution of Eq. 16 during the
    /// stroke, S after it.
    pub fn position(&self, t: f64) -> f64 {
        let tau = (t - self.start).max(0.0);
        let (s, big_t) = (self.stroke(), self.duration());
        if tau > big_t {
            return s;
        }
        let half = 0.5 * s;
        let k = self.wave.k();
        // f(X) = X - S/2 - W(phase(X)), f' = 1 + eta/d >= 1: Newton converges
        let mut x = half + self.wave.celerity() * (tau - 0.5 * big_t);
        x = x.clamp(0.0, s);
        for _ in 0..100 {
            let th = self.phase(tau, x).tanh();
            let (f, df) = match self.wave.theory {
                // the paper's closed form, W = (S/2) tanh
                Theory::First => (x - half - half * th, 1.0 + half * k * (1.0 - th * th)),
                Theory::Third => {
                    let (w, dw) = self.displacement_k(th);
                    (x - half - w / k, 1.0 + dw)
                }
            };
            let dx = f / df;
            x -= dx;
            if dx.abs() <= 1e-15 * s {
                break;
            }
        }
        x
    }

    /// Piston velocity U(t) = c eta(X, t)/(d + eta(X, t)) (Eq. 15); zero outside the stroke.
    pub fn velocity(&self, t: f64) -> f64 {
        let tau = t - self.start;
        if !(0.0..=self.duration()).contains(&tau) {
            return 0.0;
        }
        let x = self.position(t);
        let phase = self.phase(tau, x);
        let eta = match self.wave.theory {
            Theory::First => {
                let sech = 1.0 / phase.cosh();
                self.wave.height * sech * sech
            }
            Theory::Third => self.wave.eta(phase / self.wave.k()),
        };
        self.wave.celerity() * eta / (self.wave.depth + eta)
    }

    /// Time the crest of the generated wave passes station `x`: t_start + T/2 + (x - S/2)/c.
    pub fn crest_time(&self, x: f64) -> f64 {
        self.start + 0.5 * self.duration() + (x - 0.5 * self.stroke()) / self.wave.celerity()
    }

    /// The theoretical elevation of the generated wave at station `x` and time `t`.
    pub fn eta(&self, x: f64, t: f64) -> f64 {
        let c = self.wave.celerity();
        self.wave.eta(c * (t - self.crest_time(x)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper() -> GoringPiston {
        GoringPiston::new(0.0343, 0.114, 9.81, 0.0)
    }

    #[test]
    fn stroke_and_duration_of_the_paper() {
        let p = paper();
        assert!((p.stroke() - 0.14441).abs() < 5e-6, "S = {}", p.stroke());
        assert!(
            (p.duration() - 1.63185).abs() < 5e-6,
            "T = {}",
            p.duration()
        );
    }

    #[test]
    fn starts_at_rest_and_ends_at_the_stroke() {
        for p in [paper(), third()] {
            let s = p.stroke();
            assert!(p.position(0.0) < 1e-3 * s, "X(0) = {}", p.position(0.0));
            assert!(p.velocity(0.0) < 1e-2 * p.velocity(0.5 * p.duration()));
            assert_eq!(p.position(p.duration() + 1e-9), s);
            assert_eq!(p.velocity(p.duration() + 1e-9), 0.0);
            assert!((p.position(p.duration()) - s).abs() < 1e-3 * s);
            // monotone
            let mut last = p.position(0.0);
            for i in 1..=1000 {
                let x = p.position(i as f64 * p.duration() / 1000.0);
                assert!(x >= last);
                last = x;
            }
        }
    }

    #[test]
    fn the_stroke_is_the_wave_volume_over_the_depth() {
        // S d = int eta over the whole wave (trapezoidal rule on a fine grid), both theories
        for p in [paper(), third()] {
            let w = p.wave;
            let (n, l) = (200_000, 12.0 / w.k());
            let h = 2.0 * l / n as f64;
            let vol: f64 = (0..=n)
                .map(|i| {
                    let f = if i == 0 || i == n { 0.5 } else { 1.0 };
                    f * w.eta(-l + i as f64 * h)
                })
                .sum::<f64>()
                * h;
            let s = p.stroke();
            assert!(
                (vol / w.depth / s - 1.0).abs() < 1e-9,
                "{:?}: S {s}, V/d {}",
                w.theory,
                vol / w.depth
            );
        }
        // the third-order wave of H/d = 0.3 holds 7.7 % more water than the first-order one
        let r = third().stroke() / paper().stroke();
        assert!((r - 1.0768).abs() < 5e-4, "S3/S1 = {r}");
    }

    #[test]
    fn the_piston_moves_with_the_depth_averaged_velocity_of_its_wave() {
        // U(t) = c eta/(d + eta) of the wave whose crest passes the piston at T/2
        let p = third();
        let w = p.wave;
        for i in 1..40 {
            let t = i as f64 * p.duration() / 40.0;
            let xi = w.celerity() * (t - 0.5 * p.duration()) - (p.position(t) - 0.5 * p.stroke());
            let u = w.depth_averaged_velocity(xi);
            assert!(
                (p.velocity(t) - u).abs() < 1e-12,
                "t = {t}: {} vs {u}",
                p.velocity(t)
            );
        }
    }

    fn third() -> GoringPiston {
        GoringPiston::with_theory(0.0343, 0.114, 9.81, 0.0, Theory::Third)
    }

    #[test]
    fn velocity_is_the_time_derivative_of_the_position() {
        for p in [paper(), third()] {
            for i in 1..40 {
                let t = i as f64 * p.duration() / 40.0;
                let h = 1e-4;
                // fourth-order central difference
                let d = (-p.position(t + 2.0 * h) + 8.0 * p.position(t + h)
                    - 8.0 * p.position(t - h)
                    + p.position(t - 2.0 * h))
                    / (12.0 * h);
                assert!(
                    (d - p.velocity(t)).abs() < 1e-9,
                    "t = {t}: {d} vs {}",
                    p.velocity(t)
                );
            }
        }
    }

    #[test]
    fn started_later_is_the_same_motion_shifted() {
        let a = paper();
        let b = GoringPiston::new(0.0343, 0.114, 9.81, 0.3);
        for t in [0.1, 0.5, 1.0, 1.6] {
            assert_eq!(a.position(t), b.position(t + 0.3));
        }
        assert_eq!(b.position(0.1), b.position(0.3));
    }
}
