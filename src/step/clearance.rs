//! Wall clearance (method.md section 9, no fluid particle passes through a solid): after the
//! step's last move, a fluid particle nearer than `wall_clearance` l0 to the face of its
//! nearest wall particle (measured along that particle's face normal) is put back at that
//! distance, and its velocity towards the wall, relative to the wall, is reversed with the
//! collision model's restitution.
//!
//! The wall is one particle layer: a particle over the gap between two wall particles is half a
//! spacing from each, so the collision model (pairs nearer than 0.5 l0) does not see it, and at
//! a free surface the pressure, near zero, does not hold it off either. At rest a fluid
//! particle is l0 from the wall layer, so the clearance only acts on a particle already
//! pressed into the wall (the water draining down a piston's face at the end of its stroke
//! took one particle through the wall layer at l0 = 2 mm).

use crate::dim::{self, Vector};
use crate::neighbours::NeighbourList;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Keep every fluid particle at least `clearance` l0 off the wall faces; returns how many were
/// put back. `dx` and `dv` are scratch buffers (the moves and velocity changes).
pub fn keep_clear<const D: usize>(
    nb: &NeighbourList,
    p: &mut Particles<D>,
    clearance: f64,
    restitution: f64,
    l0: f64,
    dx: &mut Vec<Vector<D>>,
    dv: &mut Vec<Vector<D>>,
) -> usize {
    let min = clearance * l0;
    dx.resize(p.len(), [0.0; D]);
    dv.resize(p.len(), [0.0; D]);
    let pr: &Particles<D> = p;
    let moved: usize = dx
        .par_iter_mut()
        .zip(dv.par_iter_mut())
        .enumerate()
        .with_min_len(512)
        .with_max_len(pieces::PIECE)
        .map(|(i, (dxi, dvi))| {
            *dxi = [0.0; D];
            *dvi = [0.0; D];
            if pr.kind[i] != Kind::Fluid {
                return 0;
            }
            // the nearest wall particle (the first of equals, in the list's order)
            let mut nearest: Option<(usize, f64)> = None;
            for (j, _) in nb.of(i) {
                if pr.kind[j] != Kind::Wall {
                    continue;
                }
                let r2 = dim::norm2(&dim::sub(&pr.pos[i], &pr.pos[j]));
                if nearest.is_none_or(|(_, best)| r2 < best) {
                    nearest = Some((j, r2));
                }
            }
            let Some((mut j, r2)) = nearest else { return 0 };
            let Some((mut out, mut gap)) = face_gap(pr, i, j) else {
                return 0;
            };
            // beyond the wall layer by more than a spacing is not a particle over the layer's
            // gap: left to the guard
            if gap < -l0 {
                return 0;
            }
            // where two faces meet (a block standing on the floor: its lowest row half a
            // spacing above the floor's wall row), the nearest wall particle may belong to
            // the face the particle slides along while it is already behind the other: the
            // wall particles within a spacing whose face it is deeper behind decide (a
            // particle a spacing or more from every wall particle is in front of all faces)
            let reach = l0 * l0;
            if r2 < reach {
                for q in nb.range(i) {
                    let k = nb.j[q] as usize;
                    if k == j
                        || pr.kind[k] != Kind::Wall
                        || dim::norm2(&dim::sub(&pr.pos[i], &pr.pos[k])) >= reach
                    {
                        continue;
                    }
                    if let Some((o, g)) = face_gap(pr, i, k)
                        && g < gap - 1e-9 * l0
                    {
                        (j, out, gap) = (k, o, g);
                    }
                }
            }
            if gap >= min {
                return 0;
            }
            *dxi = dim::scale(&out, min - gap);
            let vn = dim::dot(&dim::sub(&pr.vel[i], &pr.vel[j]), &out);
            if vn < 0.0 {
                *dvi = dim::scale(&out, -(1.0 + restitution) * vn);
            }
            1
        })
        .sum();
    if moved > 0 {
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter_mut())
            .zip(dx.par_iter().zip(dv.par_iter()))
            .with_min_len(512)
            .with_max_len(pieces::PIECE)
            .for_each(|((x, v), (dxi, dvi))| {
                // only the particles put back: the others keep their bits
                if *dxi != [0.0; D] {
                    dim::axpy(x, 1.0, dxi);
                    dim::axpy(v, 1.0, dvi);
                }
            });
    }
    moved
}

/// The wall particle `j`'s outward face normal (out of the wall, into the fluid) and the
/// distance of fluid particle `i` in front of its face along it (negative behind it); `None`
/// for a wall particle without a normal.
fn face_gap<const D: usize>(p: &Particles<D>, i: usize, j: usize) -> Option<(Vector<D>, f64)> {
    let len = dim::norm(&p.normal[j]);
    if len == 0.0 {
        return None;
    }
    let out = dim::scale(&p.normal[j], -1.0 / len);
    Some((out, dim::dot(&dim::sub(&p.pos[i], &p.pos[j]), &out)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A floor: a wall row at z = -l0/2 (normal down, into the wall) over a dummy row, and one
    /// fluid particle above the gap between two wall particles at `gap`, moving with `vel`.
    fn floor(gap: f64, vel: [f64; 2], wall_vel: [f64; 2]) -> (Particles<2>, NeighbourList) {
        let l0 = 1.0;
        let mut p = Particles::<2>::default();
        for k in -5..=5 {
            let x = k as f64 * l0;
            p.push([x, -0.5 * l0], Kind::Wall, 0, [0.0, 1.0]);
            p.push([x, -1.5 * l0], Kind::Dummy, 0, [0.0, 1.0]);
        }
        for v in p.vel.iter_mut() {
            *v = wall_vel;
        }
        // normals point into the wall: down
        for n in p.normal.iter_mut() {
            *n = [0.0, -1.0];
        }
        p.push([0.5 * l0, -0.5 * l0 + gap], Kind::Fluid, -1, [0.0; 2]);
        let last = p.len() - 1;
        p.vel[last] = vel;
        let mut nb = NeighbourList::new(2.1 * l0);
        nb.rebuild(&p.pos);
        (p, nb)
    }

    #[test]
    fn a_particle_pressed_into_the_gap_is_put_back_and_bounces() {
        let (mut p, nb) = floor(0.1, [0.3, -1.0], [0.0, 0.0]);
        assert_eq!(
            keep_clear(&nb, &mut p, 0.5, 0.2, 1.0, &mut vec![], &mut vec![]),
            1
        );
        let i = p.len() - 1;
        // half a spacing above the wall layer's centres, straight up from where it was
        assert!((p.pos[i][1] - 0.0).abs() < 1e-12, "{:?}", p.pos[i]);
        assert!((p.pos[i][0] - 0.5).abs() < 1e-12);
        // the approach reversed with restitution 0.2, the tangential velocity kept
        assert!((p.vel[i][1] - 0.2).abs() < 1e-12, "{:?}", p.vel[i]);
        assert!((p.vel[i][0] - 0.3).abs() < 1e-12);
        // a particle inside the clearance but leaving the wall keeps its velocity
        let (mut p, nb) = floor(0.3, [0.0, 0.4], [0.0, 0.0]);
        keep_clear(&nb, &mut p, 0.5, 0.2, 1.0, &mut vec![], &mut vec![]);
        assert_eq!(p.vel[p.len() - 1], [0.0, 0.4]);
    }

    #[test]
    fn the_approach_is_relative_to_a_moving_wall() {
        // the wall rises at 1 m/s, the particle at 0.5 m/s: it approaches at 0.5 m/s
        let (mut p, nb) = floor(0.2, [0.0, 0.5], [0.0, 1.0]);
        keep_clear(&nb, &mut p, 0.5, 0.0, 1.0, &mut vec![], &mut vec![]);
        assert!((p.vel[p.len() - 1][1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_particle_at_rest_on_the_wall_or_deep_inside_is_left_alone() {
        for gap in [1.0, 0.6, -1.2] {
            let (mut p, nb) = floor(gap, [0.0, -1.0], [0.0, 0.0]);
            let before = (p.pos.clone(), p.vel.clone());
            assert_eq!(
                keep_clear(&nb, &mut p, 0.5, 0.2, 1.0, &mut vec![], &mut vec![]),
                0,
                "gap {gap}"
            );
            assert_eq!((p.pos, p.vel), before);
        }
    }

    /// A block standing on the floor (l0 = 1): the floor's wall row at z = -l0/2 (normals
    /// down, into it) and the block's lowest row at z = +l0/2 from x = 0 on (its left face's
    /// normal +x, into it; the floor under it is not a face), and a fluid particle at `at`
    /// moving with `vel`.
    fn block_on_the_floor(at: [f64; 2], vel: [f64; 2]) -> (Particles<2>, NeighbourList) {
        let mut p = Particles::<2>::default();
        for k in -6..=6 {
            let x = k as f64 + 0.5;
            p.push([x, -0.5], Kind::Wall, 0, [0.0, -1.0]);
            p.push([x, -1.5], Kind::Dummy, 0, [0.0, -1.0]);
        }
        for k in 0..4 {
            let z = k as f64 + 0.5;
            p.push([0.5, z], Kind::Wall, 1, [1.0, 0.0]);
            p.push([1.5, z], Kind::Dummy, 1, [1.0, 0.0]);
        }
        p.push(at, Kind::Fluid, -1, [0.0; 2]);
        let last = p.len() - 1;
        p.vel[last] = vel;
        let mut nb = NeighbourList::new(2.1);
        nb.rebuild(&p.pos);
        (p, nb)
    }

    #[test]
    fn water_sliding_along_the_floor_does_not_slip_under_a_block_standing_on_it() {
        // on the floor's clearance line (z = 0), half way into the block's face (x = 0) and as
        // near to the floor's wall particle under the face as to the block's lowest one: the
        // floor alone would leave it there, and it would slide in under the block
        let (mut p, nb) = block_on_the_floor([0.1, 0.0], [2.0, 0.0]);
        assert_eq!(
            keep_clear(&nb, &mut p, 0.5, 0.2, 1.0, &mut vec![], &mut vec![]),
            1
        );
        let i = p.len() - 1;
        // put back half a spacing in front of the block's face, its approach reversed
        assert!((p.pos[i][0] - 0.0).abs() < 1e-12, "{:?}", p.pos[i]);
        assert!((p.vel[i][0] + 0.4).abs() < 1e-12, "{:?}", p.vel[i]);
        // in front of the face and on the floor's line it is left alone
        let (mut p, nb) = block_on_the_floor([-0.2, 0.0], [2.0, 0.0]);
        assert_eq!(
            keep_clear(&nb, &mut p, 0.5, 0.2, 1.0, &mut vec![], &mut vec![]),
            0
        );
    }
}
