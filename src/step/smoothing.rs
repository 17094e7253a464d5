//! Velocity filter (XSPH-like): V_i += eps / n0 sum_j W(r_ij) (V_j - V_i - L_ij) over fluid
//! neighbours, with L_ij = 0 (`plain`) or L_ij = (G_i + G_j)/2 r_ij, G the corrected velocity
//! gradient (`linear-exact`: a linear velocity field is left unchanged on any support).
//!
//! Pairwise antisymmetric either way, so it conserves the fluid's momentum; it damps
//! particle-scale velocity noise that the approximate projection amplifies slowly, step by step.

use crate::dim::{self, Matrix, Vector};
use crate::method::FilterForm;
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Filter the fluid velocities with strength `eps` (per step).
#[allow(clippy::too_many_arguments)]
pub fn smooth<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    eps: f64,
    form: FilterForm,
    grad: &mut Vec<Matrix<D>>,
    buf: &mut Vec<Vector<D>>,
) {
    let s = eps / ops.n0();
    buf.resize(p.len(), [0.0; D]);
    if form == FilterForm::LinearExact {
        ops.velocity_gradients(nb, &p.kind, &p.pos, &p.vel, grad);
    }
    let (vel, kind, pos, grad) = (&p.vel, &p.kind, &p.pos, &*grad);
    buf.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .with_max_len(pieces::PIECE)
        .for_each(|(i, out)| {
            let mut v = vel[i];
            if kind[i] == Kind::Fluid {
                for (j, _, w) in nb.of_w(i, &ops.small) {
                    if kind[j] != Kind::Fluid || w <= 0.0 {
                        continue;
                    }
                    let mut d = dim::sub(&vel[j], &vel[i]);
                    if form == FilterForm::LinearExact {
                        let rij = dim::sub(&pos[j], &pos[i]);
                        for a in 0..D {
                            let lin: f64 = (0..D)
                                .map(|b| 0.5 * (grad[i][a][b] + grad[j][a][b]) * rij[b])
                                .sum();
                            d[a] -= lin;
                        }
                    }
                    dim::axpy(&mut v, s * w, &d);
                }
            }
            *out = v;
        });
    std::mem::swap(&mut p.vel, buf);
}
