//! Greedy aggregation on the strong connections (serial, O(nnz), deterministic): a point whose
//! strong neighbours are all free roots an aggregate of itself and them; a leftover joins the
//! aggregate of its strongest aggregated neighbour; a point with no strong connection joins
//! none (its row of the tentative prolongator is zero).

use super::strength::is_strong;
use crate::linsolve::SparseRows;

pub const NONE: u32 = u32::MAX;

/// Aggregate of each point of `a` (or `NONE`) into `agg`; returns the number of aggregates.
/// `seed` is scratch.
pub fn aggregate(
    a: &impl SparseRows,
    diag: &[f64],
    theta: f64,
    agg: &mut Vec<u32>,
    seed: &mut Vec<u32>,
) -> usize {
    let n = a.n();
    let theta2 = theta * theta;
    agg.clear();
    agg.resize(n, NONE);
    let mut count = 0u32;
    // pass 1: roots whose strong neighbourhood is entirely free
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let row = a.row(i);
        let mut strong = 0;
        let mut free = true;
        for e in row {
            if is_strong(diag, theta2, i, e) {
                strong += 1;
                if agg[e.0 as usize] != NONE {
                    free = false;
                    break;
                }
            }
        }
        if !free || strong == 0 {
            continue;
        }
        agg[i] = count;
        for e in row {
            if is_strong(diag, theta2, i, e) {
                agg[e.0 as usize] = count;
            }
        }
        count += 1;
    }
    // pass 2: leftovers join the aggregate (of pass 1) of their strongest neighbour
    seed.clear();
    seed.extend_from_slice(agg);
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let mut best = (0.0, NONE);
        for e in a.row(i) {
            let g = seed[e.0 as usize];
            if g != NONE && is_strong(diag, theta2, i, e) && e.1.abs() > best.0 {
                best = (e.1.abs(), g);
            }
        }
        agg[i] = best.1;
    }
    // pass 3: anything still free with strong neighbours (only where rounding made the
    // strength test asymmetric) roots an aggregate of its free strong neighbours
    for i in 0..n {
        if agg[i] != NONE {
            continue;
        }
        let row = a.row(i);
        if !row.into_iter().any(|e| is_strong(diag, theta2, i, e)) {
            continue;
        }
        agg[i] = count;
        for e in row {
            let j = e.0 as usize;
            if agg[j] == NONE && is_strong(diag, theta2, i, e) {
                agg[j] = count;
            }
        }
        count += 1;
    }
    count as usize
}
