//! Particle shifting (Lind et al. 2012, free-surface aware; strength growing with the distance
//! travelled in the step, Xu et al. 2009): dr_i = -A l0^2 grad C_i with
//! grad C_i = (D/n0) sum_j r_ij / |r_ij|^2 W(r_ij); at the free surface and (by default,
//! `tangential_band`) next to it only the tangential part is applied, so the surface does not
//! diffuse outward. With
//! `velocity_correction` the velocity is carried to the new position to first order,
//! V_i += G_i dr_i (G the corrected velocity gradient; Lind et al. 2012), so the shift moves the
//! particles, not the flow.

use crate::dim::{self, Matrix, Vector};
use crate::method::{ShiftingParams, TangentialBand};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use rayon::prelude::*;

/// Shift fluid particles towards a uniform distribution.
#[allow(clippy::too_many_arguments)]
pub fn shift<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    params: &ShiftingParams,
    dt: f64,
    grad: &mut Vec<Matrix<D>>,
    buf: &mut Vec<Vector<D>>,
) {
    let l0 = ops.l0;
    let n0 = ops.n0();
    let max = params.max_shift * l0;
    buf.resize(p.len(), [0.0; D]);
    let band_includes_neighbours = params.tangential_band == TangentialBand::SurfaceAndNeighbours;
    let pr: &Particles<D> = p;
    buf.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .for_each(|(i, out)| {
            *out = [0.0; D];
            if pr.kind[i] != Kind::Fluid {
                return;
            }
            let mut grad_c = [0.0; D];
            let mut near_surface = pr.surface[i];
            for q in nb.range(i) {
                let w = ops.small.w(nb.dist(q));
                if w == 0.0 {
                    continue;
                }
                let j = nb.j[q] as usize;
                let r = nb.dist(q);
                let rij = dim::sub(&pr.pos[j], &pr.pos[i]);
                dim::axpy(&mut grad_c, w / (r * r), &rij);
                near_surface |=
                    band_includes_neighbours && pr.surface[j] && pr.kind[j] == Kind::Fluid;
            }
            let grad_c = dim::scale(&grad_c, D as f64 / n0);
            let travel = dim::norm(&pr.vel[i]) * dt / l0;
            let a = (params.flow_coefficient * travel)
                .min(params.max_coefficient)
                .max(params.coefficient);
            let mut dr = dim::scale(&grad_c, -a * l0 * l0);
            if near_surface {
                // remove the part along the outward normal (-grad C)
                let gn = dim::norm(&grad_c);
                if gn > 0.0 {
                    let n = dim::scale(&grad_c, 1.0 / gn);
                    let along = dim::dot(&dr, &n);
                    dim::axpy(&mut dr, -along, &n);
                }
            }
            let len = dim::norm(&dr);
            if len > max {
                dr = dim::scale(&dr, max / len);
            }
            *out = dr;
        });
    if params.velocity_correction {
        ops.velocity_gradients(nb, &p.kind, &p.pos, &p.vel, grad);
        p.vel
            .par_iter_mut()
            .zip(grad.par_iter().zip(buf.par_iter()))
            .for_each(|(v, (g, d))| dim::axpy(v, 1.0, &dim::mat_vec(g, d)));
    }
    p.pos
        .par_iter_mut()
        .zip(buf.par_iter())
        .for_each(|(x, d)| dim::axpy(x, 1.0, d));
}
