//! Reductions in a fixed order, so that results are identical for any number of threads.

use crate::pieces;
use rayon::prelude::*;

/// Block length of the fixed-order reductions.
pub const BLOCK: usize = 1024;

/// Sum of `f(i)` for i in 0..n: fixed blocks summed in parallel, then the block sums in order.
pub fn det_sum(n: usize, f: impl Fn(usize) -> f64 + Sync) -> f64 {
    let blocks = n.div_ceil(BLOCK);
    if blocks <= 1 {
        return (0..n).map(&f).sum();
    }
    let partial: Vec<f64> = (0..blocks)
        .into_par_iter()
        .map(|b| {
            let lo = b * BLOCK;
            let hi = (lo + BLOCK).min(n);
            (lo..hi).map(&f).sum::<f64>()
        })
        .collect();
    partial.iter().sum()
}

/// Sum of the per-block partial sums, in block order.
pub fn total(partial: &[f64]) -> f64 {
    partial.iter().sum()
}

/// Dot product of equal-length vectors: the sum of each [`BLOCK`] in parallel (its terms in
/// order), into `partial`, then the block sums in order ([`total`]). A pass that computes the
/// same per-block sums ([`block_dot`]) on its way gives the same bits.
pub fn blocks_dot(a: &[f64], b: &[f64], partial: &mut Vec<f64>) -> f64 {
    a.par_chunks(BLOCK)
        .zip(b.par_chunks(BLOCK))
        .with_max_len(pieces::chunks(BLOCK))
        .map(|(x, y)| block_dot(x, y))
        .collect_into_vec(partial);
    total(partial)
}

/// One block's terms of [`blocks_dot`], summed in order.
#[inline]
pub fn block_dot(x: &[f64], y: &[f64]) -> f64 {
    x.iter().zip(y).map(|(u, v)| u * v).sum::<f64>()
}

/// Dot product in a fixed order.
pub fn det_dot(a: &[f64], b: &[f64]) -> f64 {
    det_sum(a.len(), |i| a[i] * b[i])
}
