//! Solitary-wave theory: the first-order (Boussinesq) profile eta = H sech^2[k(x - c t)] with
//! k = sqrt(3H/(4d^3)), c = sqrt(g(H + d)) (Eq. 12-14), and the third-order profile and celerity
//! of Grimshaw (1971) as written by Fenton (1972).

use serde::{Deserialize, Serialize};

/// Order of the solitary-wave theory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Theory {
    /// Boussinesq: H sech^2(k x), c = sqrt(g (H + d)) (the paper's Eq. 12-14).
    #[default]
    First,
    /// Grimshaw (1971): eta/d = e s^2 - 3/4 e^2 s^2 q^2 + e^3 (5/8 s^2 q^2 - 101/80 s^4 q^2),
    /// s = sech(a x/d), q = tanh(a x/d), a = sqrt(3e/4) (1 - 5e/8 + 71e^2/128),
    /// c^2 = g d (1 + e - e^2/20 - 3e^3/70), e = H/d.
    Third,
}

impl Theory {
    /// The name used in case files.
    pub fn name(self) -> &'static str {
        match self {
            Theory::First => "first",
            Theory::Third => "third",
        }
    }
}

/// A solitary wave of height `height` on still water of depth `depth`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolitaryWave {
    pub height: f64,
    pub depth: f64,
    pub gravity: f64,
    pub theory: Theory,
}

impl SolitaryWave {
    pub fn new(height: f64, depth: f64, gravity: f64, theory: Theory) -> Self {
        Self {
            height,
            depth,
            gravity,
            theory,
        }
    }

    /// Relative height H/d.
    pub fn epsilon(&self) -> f64 {
        self.height / self.depth
    }

    /// Decay rate of the profile (1/m): k of Eq. 13, or a/d of the third-order theory.
    pub fn k(&self) -> f64 {
        let (h, d) = (self.height, self.depth);
        match self.theory {
            Theory::First => (3.0 * h / (4.0 * d * d * d)).sqrt(),
            Theory::Third => {
                let e = self.epsilon();
                (0.75 * e).sqrt() * (1.0 - 0.625 * e + 71.0 / 128.0 * e * e) / d
            }
        }
    }

    /// Celerity (m/s).
    pub fn celerity(&self) -> f64 {
        let (g, h, d) = (self.gravity, self.height, self.depth);
        match self.theory {
            Theory::First => (g * (h + d)).sqrt(),
            Theory::Third => {
                let e = self.epsilon();
                (g * d * (1.0 + e - e * e / 20.0 - 3.0 * e * e * e / 70.0)).sqrt()
            }
        }
    }

    /// Elevation at a distance `xi` from the crest (m).
    pub fn eta(&self, xi: f64) -> f64 {
        let s = 1.0 / (self.k() * xi).cosh();
        let s2 = s * s;
        match self.theory {
            Theory::First => self.height * s2,
            Theory::Third => {
                let e = self.epsilon();
                let q2 = 1.0 - s2; // tanh^2 = 1 - sech^2
                self.depth
                    * (e * s2 - 0.75 * e * e * s2 * q2
                        + e * e * e * (0.625 * s2 * q2 - 101.0 / 80.0 * s2 * s2 * q2))
            }
        }
    }

    /// d eta / d xi, by a central difference fine enough for double precision.
    pub fn eta_slope(&self, xi: f64) -> f64 {
        let h = 1e-5 / self.k();
        (self.eta(xi + h) - self.eta(xi - h)) / (2.0 * h)
    }

    /// Depth-averaged horizontal velocity u = c eta / (d + eta) (Eq. 15).
    pub fn depth_averaged_velocity(&self, xi: f64) -> f64 {
        let eta = self.eta(xi);
        self.celerity() * eta / (self.depth + eta)
    }

    /// Velocity (u, w) at height `z` above the bed that satisfies continuity with the
    /// depth-averaged u: w = -z du/dx (zero at the bed, the kinematic condition at the surface).
    pub fn velocity(&self, xi: f64, z: f64) -> (f64, f64) {
        let eta = self.eta(xi);
        let c = self.celerity();
        let d = self.depth;
        let u = c * eta / (d + eta);
        let du = c * d / ((d + eta) * (d + eta)) * self.eta_slope(xi);
        (u, -z * du)
    }

    /// Distance from the crest where the elevation falls to half the height.
    pub fn half_height_distance(&self) -> f64 {
        // bisection on eta(xi) = H/2 (monotone for xi > 0)
        let (mut lo, mut hi) = (0.0, 10.0 / self.k());
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.eta(mid) > 0.5 * self.height {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_numbers() {
        let w = SolitaryWave::new(0.0343, 0.114, 9.81, Theory::First);
        assert!((w.k() - 4.16697).abs() < 5e-5, "k = {}", w.k());
        assert!(
            (w.celerity() - 1.20616).abs() < 5e-5,
            "c = {}",
            w.celerity()
        );
        assert_eq!(w.eta(0.0), 0.0343);
        // sech^2 = 1/2 at k xi = acosh(sqrt 2)
        let x = w.half_height_distance();
        assert!((w.k() * x - 2f64.sqrt().acosh()).abs() < 1e-9);
    }

    #[test]
    fn third_order_is_close_to_first_for_small_waves() {
        // the theories differ at O(e) in k (the factor 1 - 5e/8) and at O(e^2) in c
        for h in [0.001, 0.0343] {
            let a = SolitaryWave::new(h, 0.114, 9.81, Theory::First);
            let b = SolitaryWave::new(h, 0.114, 9.81, Theory::Third);
            let e = a.epsilon();
            assert!((b.eta(0.0) - h).abs() < 1e-12, "crest is H");
            assert!((a.celerity() / b.celerity() - 1.0).abs() < e * e);
            assert!((a.k() / b.k() - 1.0).abs() < e);
            assert!((b.k() / a.k() - (1.0 - 0.625 * e)).abs() < e * e);
        }
    }

    #[test]
    fn velocity_field_satisfies_the_surface_kinematics() {
        // eta_t + u eta_x = w at z = d + eta, with eta_t = -c eta_x for a wave of permanent form
        for theory in [Theory::First, Theory::Third] {
            let w = SolitaryWave::new(0.0343, 0.114, 9.81, theory);
            for xi in [-0.3, -0.1, 0.05, 0.2] {
                let eta = w.eta(xi);
                let (u, wz) = w.velocity(xi, w.depth + eta);
                let lhs = (u - w.celerity()) * w.eta_slope(xi);
                assert!((lhs - wz).abs() < 1e-9, "{theory:?} xi {xi}: {lhs} vs {wz}");
            }
        }
    }
}
