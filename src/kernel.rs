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
}

impl Kernel {
    pub fn new(kind: KernelKind, re: f64) -> Self {
        Self { kind, re }
    }

    /// W(r); zero for r >= re.
    #[inline(always)]
    pub fn w(&self, r: f64) -> f64 {
        if r >= self.re {
            return 0.0;
        }
        match self.kind {
            KernelKind::Modified => self.re / (0.85 * r + 0.15 * self.re) - 1.0,
            KernelKind::Standard => {
                // clamp at a tiny distance to keep W finite for coincident particles
                let r = r.max(1e-3 * self.re);
                self.re / r - 1.0
            }
        }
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
}
