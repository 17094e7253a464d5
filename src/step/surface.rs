//! Free-surface detection (Eq. 10-11): n* < beta n0, optionally |F| > alpha |F|0, or a
//! candidate n* < beta n0 confirmed by its surface vector.

use crate::dim;
use crate::method::SurfaceParams;
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Number density n* of every particle (Eq. 8) and the surface flags of fluid and wall particles.
pub fn detect<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    params: &SurfaceParams,
) {
    let n0 = ops.n0();
    let f_limit = params.alpha * ops.small_c.flat_surface_f;
    let confirm_limit = params.confirm_alpha * ops.small_c.flat_surface_f;
    let (pos, kind) = (&p.pos, &p.kind);
    p.n.par_iter_mut()
        .zip(p.surface.par_iter_mut())
        .enumerate()
        .with_min_len(256)
        .with_max_len(pieces::PIECE)
        .for_each(|(i, (n, s))| {
            *n = ops.number_density(nb, i);
            *s = matches!(kind[i], Kind::Fluid | Kind::Wall) && {
                let candidate = *n < params.beta * n0;
                let f = || dim::norm(&ops.surface_vector(nb, pos, i));
                if params.confirm {
                    candidate && (*n < params.confirm_beta * n0 || f() > confirm_limit)
                } else {
                    candidate || (params.f_test && f() > f_limit)
                }
            };
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;
    use crate::method::Scheme;

    /// A lattice with one quadrant empty around the origin particle (a convex corner of water).
    fn corner_lattice() -> Particles<2> {
        let mut p = Particles::<2>::default();
        for a in -5i32..=5 {
            for b in -5i32..=5 {
                if a > 0 && b > 0 {
                    continue;
                }
                let pos = [a as f64, b as f64];
                if a == 0 && b == 0 {
                    p.pos.insert(0, pos);
                    p.vel.insert(0, [0.0; 2]);
                    p.kind.insert(0, Kind::Fluid);
                    p.body.insert(0, -1);
                    p.normal.insert(0, [0.0; 2]);
                    p.pressure.insert(0, 0.0);
                    p.n.insert(0, 0.0);
                    p.surface.insert(0, false);
                } else {
                    p.push(pos, Kind::Fluid, -1, [0.0; 2]);
                }
            }
        }
        p
    }

    fn corner_is_surface(params: &SurfaceParams) -> (bool, f64, f64) {
        let ops = Operators::<2>::new(KernelKind::Modified, 1.0, 2.1, 2.1);
        let mut p = corner_lattice();
        let mut nb = NeighbourList::new(ops.search_radius());
        nb.rebuild(&p.pos);
        detect(&ops, &nb, &mut p, params);
        let f = dim::norm(&ops.surface_vector(&nb, &p.pos, 0));
        (p.surface[0], p.n[0] / ops.n0(), f)
    }

    #[test]
    fn convex_corner_is_surface_with_the_default() {
        let (surface, ratio, f) = corner_is_surface(&SurfaceParams::default());
        assert!((ratio - 0.922).abs() < 1e-3, "n/n0 = {ratio}");
        assert!((f - 0.156).abs() < 1e-3, "|F| = {f}");
        assert!(surface);
    }

    #[test]
    fn the_papers_thresholds_miss_the_convex_corner() {
        let (surface, _, _) = corner_is_surface(&Scheme::Paper.params().surface);
        assert!(!surface);
    }
}
