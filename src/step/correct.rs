//! Pressure gradient (Eq. 4 and alternatives) over the pressure carriers, and the correction (step 8):
//! V^{k+1} = V* - (dt / rho) <grad P>, r^{k+1} = r* + dt (V^{k+1} - V*), fluid particles.

use crate::dim::{self, Vector};
use crate::method::{GradientKind, GradientReference};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Pressure gradient at particle i over its fluid and wall neighbours (dummies excluded).
#[inline]
pub fn pressure_gradient<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &Particles<D>,
    kind: GradientKind,
    reference: GradientReference,
    i: usize,
) -> Vector<D> {
    let pi = p.pressure[i];
    let p_ref = match (kind, reference) {
        (GradientKind::Symmetric, _) => 0.0,
        (GradientKind::Koshizuka, _) | (GradientKind::Corrected, GradientReference::Minimum) => {
            let mut m = pi;
            for (j, r) in nb.of(i) {
                if ops.small.reaches(r) && p.carrier[j] {
                    m = m.min(p.pressure[j]);
                }
            }
            m
        }
        (GradientKind::Corrected, GradientReference::Own) => pi,
    };
    let mut g = [0.0; D];
    let mut mat = [[0.0; D]; D];
    for (j, r, wr2) in nb.of_w_over_r2(i, &ops.small) {
        if !ops.small.reaches(r) || !p.carrier[j] {
            continue;
        }
        let rij = dim::sub(&p.pos[j], &p.pos[i]);
        let dp = match kind {
            GradientKind::Symmetric => p.pressure[j] + pi,
            _ => p.pressure[j] - p_ref,
        };
        dim::axpy(&mut g, dp * wr2, &rij);
        if kind == GradientKind::Corrected {
            for a in 0..D {
                for b in 0..D {
                    mat[a][b] += wr2 * rij[a] * rij[b];
                }
            }
        }
    }
    if kind == GradientKind::Corrected {
        // well-conditioned supports use the corrective matrix; degenerate ones the plain form
        let scale = ops.n0() / D as f64;
        if let Some(inv) = dim::invert(&mat, scale) {
            let trace: f64 = (0..D).map(|a| mat[a][a]).sum();
            if trace > 0.2 * ops.n0() {
                return dim::mat_vec(&inv, &g);
            }
        }
    }
    dim::scale(&g, D as f64 / ops.n0())
}

/// Correct velocity and position of the fluid particles by the pressure gradient.
#[allow(clippy::too_many_arguments)]
pub fn correct<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    kind: GradientKind,
    reference: GradientReference,
    rho: f64,
    dt: f64,
    grad: &mut Vec<Vector<D>>,
) {
    grad.resize(p.len(), [0.0; D]);
    {
        let pr: &Particles<D> = p;
        grad.par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .with_max_len(pieces::PIECE)
            .for_each(|(i, g)| {
                *g = if pr.kind[i] == Kind::Fluid {
                    pressure_gradient(ops, nb, pr, kind, reference, i)
                } else {
                    [0.0; D]
                };
            });
    }
    let s = dt / rho;
    p.vel
        .par_iter_mut()
        .zip(p.pos.par_iter_mut())
        .zip(grad.par_iter())
        .for_each(|((v, x), g)| {
            // zero gradient for solids: they keep their prescribed state
            let dv = dim::scale(g, -s);
            dim::axpy(v, 1.0, &dv);
            dim::axpy(x, dt, &dv);
        });
}
