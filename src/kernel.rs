//! The weight function (Eq. 3) and the lattice constants n0 and lambda (Eq. 7-8) and |F|0 (Eq. 10).

use crate::neighbours::Distance;
use serde::{Deserialize, Serialize};

/// Which weight function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum KernelKind {
    /// Zhang & Wan: W = re / (0.85 r + 0.15 re) - 1, finite at r = 0 (Eq. 3, the paper's).
    #[default]
    Modified,
    /// Koshizuka & Oka: W = re / r - 1 (singular at 0).
    Standard,
}

/// A weight function with its radius.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Kernel {
    pub kind: KernelKind,
    /// Effective radius re (m).
    pub re: f64,
    /// The least listed distance (a [`Distance`] value) whose weight is not positive: see
    /// [`Kernel::reaches`].
    cut: f64,
}

impl Kernel {
    pub fn new(kind: KernelKind, re: f64) -> Self {
        let mut k = Self {
            kind,
            re,
            cut: f64::INFINITY,
        };
        k.cut = k.least_unreached_distance();
        k
    }

    /// Whether a listed distance r has a positive weight, `w(r) > 0`, by one comparison. Exact
    /// for every distance a [`Distance`] holds: W as computed is non-increasing in r (each of
    /// its rounded operations is monotonic), so the listed distances of positive weight are
    /// those below the least one of weight zero.
    #[inline(always)]
    pub fn reaches(&self, r: f64) -> bool {
        r < self.cut
    }

    /// W(r) / r^2 with one division (the gradient's, divergence's and shift's weight); zero for
    /// r >= re, infinite at r = 0 for the modified kernel (as W / r^2 is).
    #[inline(always)]
    pub fn w_over_r2(&self, r: f64) -> f64 {
        if r >= self.re {
            return 0.0;
        }
        match self.kind {
            // W = (re - d) / d with d = 0.85 r + 0.15 re
            KernelKind::Modified => {
                let d = 0.85 * r + 0.15 * self.re;
                (self.re - d) / (d * r * r)
            }
            KernelKind::Standard => {
                let c = self.clamped(r);
                (self.re - c) / (c * r * r)
            }
        }
    }

    /// The least [`Distance`] value whose weight is not positive: from the least one not below
    /// re (weight zero), down while the weight stays zero.
    fn least_unreached_distance(&self) -> f64 {
        if !(self.re.is_finite() && self.re > 0.0) {
            return self.re;
        }
        // the least Distance value not below re: its weight is zero
        let mut c = self.re as Distance;
        if f64::from(c) < self.re {
            c = c.next_up();
        }
        loop {
            let below = c.next_down();
            if below > 0.0 && self.w(f64::from(below)) <= 0.0 {
                c = below;
            } else {
                return f64::from(c);
            }
        }
    }

    /// W(r); zero for r >= re.
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        if r >= self.re {
            return 0.0;
        }
        match self.kind {
            KernelKind::Modified => self.re / (0.85 * r + 0.15 * self.re) - 1.0,
            KernelKind::Standard => self.re / self.clamped(r) - 1.0,
        }
    }

    /// The standard kernel's distance, clamped at a tiny one to keep W finite for coincident
    /// particles.
    #[inline(always)]
    fn clamped(&self, r: f64) -> f64 {
        r.max(1e-3 * self.re)
    }
}

/// Constants of a fully surrounded particle on the square/cubic lattice of spacing l0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeConstants {
    /// Number density of a full support (Eq. 8).
    pub n0: f64,
    /// lambda of the Laplacian (Eq. 7), in m^2.
    pub lambda: f64,
    /// |F| of a particle on a flat free surface of the lattice (Eq. 10).
    pub flat_surface_f: f64,
    /// n / n0 of that flat-surface particle.
    pub flat_surface_n_ratio: f64,
}

/// Integer offsets of the lattice within `reach` cells of the origin, origin excluded.
fn lattice_offsets<const D: usize>(reach: i64) -> Vec<[i64; D]> {
    let mut out = Vec::new();
    let side = 2 * reach + 1;
    let total = side.pow(D as u32);
    for code in 0..total {
        let mut c = code;
        let mut off = [0i64; D];
        for o in off.iter_mut() {
            *o = c % side - reach;
            c /= side;
        }
        if off.iter().any(|&v| v != 0) {
            out.push(off);
        }
    }
    out
}

/// Compute n0, lambda and the flat-surface |F| for a kernel on a lattice of spacing `l0`.
pub fn lattice_constants<const D: usize>(kernel: &Kernel, l0: f64) -> LatticeConstants {
    let reach = (kernel.re / l0).ceil() as i64 + 1;
    let (mut n0, mut sum_wr2) = (0.0, 0.0);
    let (mut n_surf, mut f_surf) = (0.0, [0.0f64; D]);
    for off in lattice_offsets::<D>(reach) {
        let mut r2 = 0.0;
        for &o in &off {
            r2 += (o as f64 * l0).powi(2);
        }
        // the distance as the neighbour list stores it, so that n0 is the number density the
        // solver computes on this lattice
        let r = f64::from(r2.sqrt() as Distance);
        let w = kernel.w(r);
        if w <= 0.0 {
            continue;
        }
        n0 += w;
        sum_wr2 += w * r2;
        // flat free surface: only neighbours at or below the particle (vertical offset <= 0)
        if off[D - 1] <= 0 {
            n_surf += w;
            for k in 0..D {
                // r_i - r_j = -offset
                f_surf[k] += -(off[k] as f64 * l0) / r * w;
            }
        }
    }
    let f_mag = f_surf.iter().map(|v| v * v).sum::<f64>().sqrt() * D as f64 / n0;
    LatticeConstants {
        n0,
        lambda: sum_wr2 / n0,
        flat_surface_f: f_mag,
        flat_surface_n_ratio: n_surf / n0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_vanishes_at_radius_and_is_finite_at_zero() {
        let k = Kernel::new(KernelKind::Modified, 2.1);
        assert_eq!(k.w(2.1), 0.0);
        assert!((k.w(0.0) - (1.0 / 0.15 - 1.0)).abs() < 1e-12);
        assert!(k.w(1.0) > k.w(2.0));
    }

    /// `reaches` is `w > 0` for every listed distance around the radius, both kernels, radii
    /// that are and are not Distance values, and far inside the support.
    #[test]
    fn reaches_is_a_positive_weight_for_every_listed_distance() {
        for kind in [KernelKind::Modified, KernelKind::Standard] {
            for re in [2.1, 0.0105, 3.1 * 0.002, 1.0 / 3.0, 4.0, 1e-7] {
                let k = Kernel::new(kind, re);
                let mut r = (re as Distance).next_down().next_down();
                for _ in 0..64 {
                    r = r.next_down();
                }
                for _ in 0..160 {
                    let x = f64::from(r);
                    assert_eq!(k.reaches(x), k.w(x) > 0.0, "{kind:?} re {re} r {x}");
                    r = r.next_up();
                }
                for x in [0.0, 0.3 * re, 0.9 * re] {
                    let x = f64::from(x as Distance);
                    assert!(k.reaches(x) && k.w(x) > 0.0);
                }
            }
        }
    }

    /// W / r^2 by one division equals W(r) / r^2 to round-off, zero beyond the radius.
    #[test]
    fn the_weight_over_r2_is_the_weight_divided() {
        for kind in [KernelKind::Modified, KernelKind::Standard] {
            let k = Kernel::new(kind, 2.1);
            for i in 1..400 {
                let r = i as f64 * 0.006;
                let (a, b) = (k.w_over_r2(r), k.w(r) / (r * r));
                assert!(
                    (a - b).abs() <= 1e-13 * (1.0 + b.abs()),
                    "{kind:?} {r}: {a} {b}"
                );
            }
            assert_eq!(k.w_over_r2(2.1), 0.0);
            assert_eq!(k.w_over_r2(3.0), 0.0);
        }
    }
}
