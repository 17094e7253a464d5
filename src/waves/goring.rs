//! The Goring (1979) piston trajectory that generates a solitary wave (Eq. 15-18): the piston
//! moves with the depth-averaged velocity under the wave, U = c eta/(d + eta), i.e.
//! X = S/2 + (H/(k d)) tanh[k(c (t - T/2) - (X - S/2))], solved for X by Newton's method.

use super::solitary::{SolitaryWave, Theory};

/// The piston stroke of a first-order solitary wave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoringPiston {
    pub wave: SolitaryWave,
    /// Time the piston starts (s).
    pub start: f64,
}

impl GoringPiston {
    /// The piston for a wave of `height` on `depth` (first-order theory, as in Goring 1979).
    pub fn new(height: f64, depth: f64, gravity: f64, start: f64) -> Self {
        Self {
            wave: SolitaryWave::new(height, depth, gravity, Theory::First),
            start,
        }
    }

    /// Stroke S = sqrt(16 H d / 3) (Eq. 17).
    pub fn stroke(&self) -> f64 {
        (16.0 * self.wave.height * self.wave.depth / 3.0).sqrt()
    }

    /// Duration T = (2/(k c)) (3.8 + H/d) (Eq. 18).
    pub fn duration(&self) -> f64 {
        2.0 / (self.wave.k() * self.wave.celerity()) * (3.8 + self.wave.epsilon())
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
        // f(X) = X - S/2 - S/2 tanh(phase(X)), f' = 1 + (S/2) k sech^2 >= 1: Newton converges
        let mut x = half + self.wave.celerity() * (tau - 0.5 * big_t);
        x = x.clamp(0.0, s);
        for _ in 0..100 {
            let th = self.phase(tau, x).tanh();
            let f = x - half - half * th;
            let df = 1.0 + half * k * (1.0 - th * th);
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
        let sech = 1.0 / self.phase(tau, x).cosh();
        let eta = self.wave.height * sech * sech;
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
        let p = paper();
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

    #[test]
    fn velocity_is_the_time_derivative_of_the_position() {
        let p = paper();
        for i in 1..40 {
            let t = i as f64 * p.duration() / 40.0;
            let h = 1e-4;
            // fourth-order central difference
            let d = (-p.position(t + 2.0 * h) + 8.0 * p.position(t + h) - 8.0 * p.position(t - h)
                + p.position(t - 2.0 * h))
                / (12.0 * h);
            assert!(
                (d - p.velocity(t)).abs() < 1e-9,
                "t = {t}: {d} vs {}",
                p.velocity(t)
            );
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
