//! Reductions in a fixed order, so that results are identical for any number of threads.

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

/// Dot product in a fixed order.
pub fn det_dot(a: &[f64], b: &[f64]) -> f64 {
    det_sum(a.len(), |i| a[i] * b[i])
}
