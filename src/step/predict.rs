//! Explicit part (step 1): V* = V + dt (nu <lap V> + g), r* = r + dt V* for fluid particles.

use crate::dim::{self, Vector};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Viscosity and gravity, then the move to r*. `buf` is scratch space.
#[allow(clippy::too_many_arguments)]
pub fn predict<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    nu: f64,
    g: &Vector<D>,
    dt: f64,
    buf: &mut Vec<Vector<D>>,
) {
    buf.resize(p.len(), [0.0; D]);
    let (vel, kind) = (&p.vel, &p.kind);
    let have_list = nb.start.len() == p.len() + 1;
    buf.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .with_max_len(pieces::PIECE)
        .for_each(|(i, out)| {
            let v = vel[i];
            if kind[i] != Kind::Fluid {
                *out = v;
                return;
            }
            let mut acc = *g;
            if nu > 0.0 && have_list {
                dim::axpy(&mut acc, nu, &ops.laplacian_vector(nb, vel, i));
            }
            *out = dim::add(&v, &dim::scale(&acc, dt));
        });
    std::mem::swap(&mut p.vel, buf);
    let (pos, vel, kind) = (&mut p.pos, &p.vel, &p.kind);
    pos.par_iter_mut()
        .zip(vel.par_iter().zip(kind.par_iter()))
        .for_each(|(x, (v, k))| {
            if *k == Kind::Fluid {
                dim::axpy(x, dt, v);
            }
        });
}
