//! One V-cycle: smooth from zero, restrict the residual, cycle on the coarser level (exact solve
//! on the coarsest), prolong and add the correction, smooth again with the same polynomial.
//! The result is a symmetric positive definite operator z = M r, as CG needs.

use super::coarse::DenseCholesky;
use super::smoother::Chebyshev;
use crate::linsolve::{RowProducts, SlicedMatrix};
use crate::pieces;
use rayon::prelude::*;

const CHUNK: usize = 512;

/// The solve on the coarsest level.
#[derive(Debug, Clone)]
pub enum CoarseSolve {
    /// Exact: dense Cholesky.
    Dense(DenseCholesky),
    /// Coarsening stalled on a level too large for a dense matrix: a high-degree Chebyshev
    /// polynomial (symmetric positive definite too).
    Smooth(Chebyshev),
}

impl Default for CoarseSolve {
    fn default() -> Self {
        CoarseSolve::Dense(DenseCholesky::default())
    }
}

/// A level above the coarsest: its smoother, the transfers to the next level, the next
/// level's matrix, and the vectors of the cycle.
#[derive(Debug, Clone, Default)]
pub struct Level {
    pub smoother: Chebyshev,
    /// Prolongation (this level's unknowns x the next level's) and restriction R = P^T, in
    /// slices (their only form: the set-up reads their rows, the cycle multiplies by them).
    pub p: SlicedMatrix,
    pub r: SlicedMatrix,
    /// The Galerkin matrix of the next level.
    pub ac: SlicedMatrix,
    /// Residual on this level; right-hand side and solution on the next.
    pub res: Vec<f64>,
    pub bc: Vec<f64>,
    pub xc: Vec<f64>,
}

impl Level {
    pub fn size_vectors(&mut self, n: usize, ncoarse: usize) {
        self.res.clear();
        self.res.resize(n, 0.0);
        for v in [&mut self.bc, &mut self.xc] {
            v.clear();
            v.resize(ncoarse, 0.0);
        }
    }
}

/// `x = M b` on the level of matrix `a`, `levels` the ones from it down.
pub fn vcycle(
    a: &SlicedMatrix,
    b: &[f64],
    x: &mut [f64],
    levels: &mut [Level],
    coarse: &mut CoarseSolve,
) {
    cycle(a, b, x, levels, coarse, false, None);
}

/// The V-cycle; `smoothed`: x already holds the smoothing from zero (made by the restriction
/// that made b). With `partial`, the last smoothing also sums b.x (returned; `None` where
/// the level is the coarsest).
pub fn cycle(
    a: &SlicedMatrix,
    b: &[f64],
    x: &mut [f64],
    levels: &mut [Level],
    coarse: &mut CoarseSolve,
    smoothed: bool,
    partial: Option<&mut Vec<f64>>,
) -> Option<f64> {
    let Some((lv, rest)) = levels.split_first_mut() else {
        match coarse {
            CoarseSolve::Dense(c) => c.solve(b, x),
            CoarseSolve::Smooth(s) => s.smooth(a, b, x, true),
        }
        return None;
    };
    if !smoothed {
        lv.smoother.smooth(a, b, x, true);
    }
    a.residual(b, x, &mut lv.res);
    let next_smoothed = restrict(&lv.r, &lv.res, &mut lv.bc, &mut lv.xc, rest);
    cycle(
        &lv.ac,
        &lv.bc,
        &mut lv.xc,
        rest,
        coarse,
        next_smoothed,
        None,
    );
    // the product in the residual's place (no longer needed)
    add_prolongation(&lv.p, &lv.xc, x, &mut lv.res);
    lv.smoother.smooth_summing(a, b, x, partial)
}

/// `bc = R res`, the next level's right-hand side; where the next level (the first of `next`)
/// smooths from zero pointwise, its smoothing `xc` too, in the same pass. Returns whether it
/// made `xc`.
pub fn restrict(
    r: &SlicedMatrix,
    res: &[f64],
    bc: &mut [f64],
    xc: &mut [f64],
    next: &[Level],
) -> bool {
    let pre = next
        .first()
        .and_then(|n| n.smoother.pointwise_from_zero().map(|t| (&n.smoother, t)));
    match pre {
        None => r.mul(res, bc),
        Some((sm, inv_theta)) => bc
            .par_chunks_mut(CHUNK)
            .zip(xc.par_chunks_mut(CHUNK))
            .enumerate()
            .with_max_len(pieces::chunks(CHUNK))
            .for_each(|(blk, (bcc, xcc))| {
                let lo = blk * CHUNK;
                r.rows_dot(lo, res, bcc);
                sm.smoothed_from_zero(lo, bcc, xcc, inv_theta);
            }),
    }
    pre.is_some()
}

/// `x += P xc`, the product P xc written to `scratch` (as long as x) on the way.
pub fn add_prolongation(p: &SlicedMatrix, xc: &[f64], x: &mut [f64], scratch: &mut [f64]) {
    x.par_chunks_mut(CHUNK)
        .zip(scratch.par_chunks_mut(CHUNK))
        .enumerate()
        .with_max_len(pieces::chunks(CHUNK))
        .for_each(|(blk, (c, pc))| {
            p.rows_dot(blk * CHUNK, xc, pc);
            for (xk, pk) in c.iter_mut().zip(pc.iter()) {
                *xk += pk;
            }
        });
}
