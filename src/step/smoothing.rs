//! Velocity filter (XSPH-like): V_i += eps / n0 sum_j W(r_ij) (V_j - V_i) over fluid neighbours.
//!
//! Pairwise antisymmetric, so it conserves the fluid's momentum; it damps particle-scale
//! velocity noise that the approximate projection amplifies slowly, step by step.

use crate::dim::{self, Vector};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// Filter the fluid velocities with strength `eps` (per step).
pub fn smooth<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    w_small: &[f64],
    p: &mut Particles<D>,
    eps: f64,
    buf: &mut Vec<Vector<D>>,
) {
    let s = eps / ops.n0();
    buf.resize(p.len(), [0.0; D]);
    let (vel, kind) = (&p.vel, &p.kind);
    buf.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, out)| {
            let mut v = vel[i];
            if kind[i] == Kind::Fluid {
                for q in nb.range(i) {
                    let j = nb.j[q] as usize;
                    if kind[j] == Kind::Fluid && w_small[q] > 0.0 {
                        dim::axpy(&mut v, s * w_small[q], &dim::sub(&vel[j], &vel[i]));
                    }
                }
            }
            *out = v;
        });
    std::mem::swap(&mut p.vel, buf);
}
