//! Collision model (step 3): approaching pairs closer than a distance lose part of their normal
//! relative velocity (restitution e); fluid pairs share the change, a solid partner does not move.

use crate::dim::{self, Vector};
use crate::method::CollisionParams;
use crate::neighbours::NeighbourList;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Apply the collision model; returns the number of colliding pairs seen from fluid particles,
/// and marks in `moved` the particles it moved.
pub fn collide<const D: usize>(
    nb: &NeighbourList,
    p: &mut Particles<D>,
    params: &CollisionParams,
    l0: f64,
    dt: f64,
    buf: &mut Vec<Vector<D>>,
    moved: &mut Vec<bool>,
) -> usize {
    let dist = params.distance * l0;
    let e = params.restitution;
    buf.resize(p.len(), [0.0; D]);
    let (pos, vel, kind) = (&p.pos, &p.vel, &p.kind);
    let hits: usize = buf
        .par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .with_max_len(pieces::PIECE)
        .map(|(i, out)| {
            let vi = vel[i];
            *out = vi;
            if kind[i] != Kind::Fluid {
                return 0;
            }
            let mut hits = 0;
            for (j, r) in nb.of(i) {
                if r >= dist || r <= 0.0 {
                    continue;
                }
                let n = dim::scale(&dim::sub(&pos[j], &pos[i]), 1.0 / r);
                let vn = dim::dot(&dim::sub(&vi, &vel[j]), &n);
                if vn > 0.0 {
                    let share = if kind[j] == Kind::Fluid { 0.5 } else { 1.0 };
                    dim::axpy(out, -(1.0 + e) * vn * share, &n);
                    hits += 1;
                }
            }
            hits
        })
        .sum();
    let (pos, kind) = (&mut p.pos, &p.kind);
    moved.resize(pos.len(), false);
    pos.par_iter_mut()
        .zip(buf.par_iter().zip(p.vel.par_iter()))
        .zip(kind.par_iter().zip(moved.par_iter_mut()))
        .for_each(|((x, (vn, vo)), (k, m))| {
            // a particle whose velocity did not change stays where it is (x + dt 0)
            *m = *k == Kind::Fluid && vn != vo;
            if *m {
                dim::axpy(x, dt, &dim::sub(vn, vo));
            }
        });
    std::mem::swap(&mut p.vel, buf);
    hits
}
