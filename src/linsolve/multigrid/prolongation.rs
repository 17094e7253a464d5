//! Smoothed prolongator P = (I - omega D_F^-1 A_F) T: T the piecewise-constant tentative
//! prolongator of the aggregates, A_F the matrix filtered to its strong connections (the weak
//! ones lumped onto the diagonal D_F), omega = 4/3 / rho(D_F^-1 A_F) with rho bounded by
//! Gershgorin. Row-parallel; the restriction is R = P^T.

use super::aggregate::NONE;
use super::assemble::{Pieces, assemble};
use super::strength::is_strong;
use crate::linsolve::{SlicedMatrix, SparseRows};
use crate::pieces;
use rayon::prelude::*;

/// Rows per task of the parallel per-row passes.
const CHUNK: usize = 512;

/// Build `p` (`a.n` x `ncoarse`) from the aggregates `agg` and `r` = P^T. `filtered` is
/// scratch (the filtered diagonal D_F).
#[allow(clippy::too_many_arguments)]
pub fn smoothed_prolongator(
    a: &impl SparseRows,
    diag: &[f64],
    theta: f64,
    agg: &[u32],
    ncoarse: usize,
    filtered: &mut Vec<f64>,
    pieces: &mut Pieces,
    p: &mut SlicedMatrix,
    r: &mut SlicedMatrix,
) {
    let theta2 = theta * theta;
    let n = a.n();
    filtered.clear();
    filtered.resize(n, 0.0);
    // D_F (weak connections lumped; the unfiltered diagonal where that is not positive) and
    // the Gershgorin bound of D_F^-1 A_F: a maximum, exact in any order
    let rho = filtered
        .par_chunks_mut(CHUNK)
        .enumerate()
        .with_max_len(pieces::chunks(CHUNK))
        .map(|(blk, fc)| {
            let mut rho: f64 = 0.0;
            for (k, f) in fc.iter_mut().enumerate() {
                let i = blk * CHUNK + k;
                let mut d = diag[i];
                let mut strong = 0.0;
                for e in a.row(i) {
                    if e.0 as usize == i {
                        continue;
                    }
                    if is_strong(diag, theta2, i, e) {
                        strong += e.1.abs();
                    } else {
                        d += e.1;
                    }
                }
                if d <= 0.0 {
                    d = diag[i];
                }
                *f = d;
                rho = rho.max((d.abs() + strong) / d);
            }
            rho
        })
        .reduce(|| 0.0, f64::max);
    let omega = if rho > 0.0 { 4.0 / 3.0 / rho } else { 0.0 };
    let filtered = &*filtered;
    assemble(n, ncoarse, pieces, p, |i, acc| {
        let w = omega / filtered[i];
        for e in a.row(i) {
            let j = e.0 as usize;
            let g = agg[j];
            if g == NONE {
                continue;
            }
            if j == i {
                acc.add(g, 1.0 - omega);
            } else if is_strong(diag, theta2, i, e) {
                acc.add(g, -w * e.1);
            }
        }
    });
    r.transpose_of(p, ncoarse);
}
