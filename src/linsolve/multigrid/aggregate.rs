//! Greedy aggregation on the strong connections (O(nnz), deterministic): a point whose strong
//! neighbours are all free roots an aggregate of itself and them (serial, in the visit order);
//! a leftover joins the aggregate of its strongest aggregated neighbour (in parallel: it reads
//! only the roots' aggregates); a point with no strong connection joins none (its row of the
//! tentative prolongator is zero). The points are visited in index order or in an order given
//! (the aggregates numbered in the order their roots are visited): the greedy aggregates depend
//! on the order, and the caller may know a better one than the unknowns' numbering (the lattice
//! order of particles stored in another).

use super::strength::is_strong;
use crate::linsolve::SparseRows;
use rayon::prelude::*;

pub const NONE: u32 = u32::MAX;
/// Points per parallel task of the second pass.
const CHUNK: usize = 1024;

/// Aggregate of each point of `a` (or `NONE`) into `agg`; returns the number of aggregates.
/// The points are visited in the order of `visit` (a permutation of them; empty: index order).
/// `seed` is scratch.
pub fn aggregate(
    a: &impl SparseRows,
    diag: &[f64],
    theta: f64,
    visit: &[u32],
    agg: &mut Vec<u32>,
    seed: &mut Vec<u32>,
) -> usize {
    let n = a.n();
    debug_assert!(visit.is_empty() || visit.len() == n);
    let point = |k: usize| {
        if visit.is_empty() {
            k
        } else {
            visit[k] as usize
        }
    };
    let theta2 = theta * theta;
    agg.clear();
    agg.resize(n, NONE);
    let mut count = 0u32;
    // pass 1: roots whose strong neighbourhood is entirely free
    for i in (0..n).map(point) {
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
    // pass 2: leftovers join the aggregate (of pass 1) of their strongest neighbour; each
    // reads only pass 1's result, so in any order, in parallel
    seed.clear();
    seed.extend_from_slice(agg);
    let seed = &*seed;
    agg.par_iter_mut()
        .enumerate()
        .with_min_len(CHUNK)
        .filter(|(_, g)| **g == NONE)
        .for_each(|(i, g)| {
            let mut best = (0.0, NONE);
            for e in a.row(i) {
                let s = seed[e.0 as usize];
                if s != NONE && is_strong(diag, theta2, i, e) && e.1.abs() > best.0 {
                    best = (e.1.abs(), s);
                }
            }
            *g = best.1;
        });
    // pass 3: anything still free with strong neighbours (only where rounding made the
    // strength test asymmetric) roots an aggregate of its free strong neighbours
    for i in (0..n).map(point) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linsolve::{CsrMatrix, Entry};

    /// An m x m grid's 5-point matrix with distinct weights (each edge its own: no tie for the
    /// strongest neighbour) and its unknowns numbered by `number` (of x, y); the diagonal a
    /// little above the sum of the row, so positive definite.
    fn grid(m: usize, number: impl Fn(usize, usize) -> usize) -> CsrMatrix {
        // the edge from lattice point a to b (b > a): its lower end and its direction
        let weight = |a: usize, b: usize| {
            let vertical = usize::from(a.max(b) - a.min(b) > 1);
            1.0 + (2 * a.min(b) + vertical) as f64 * 1e-4
        };
        let mut rows: Vec<Vec<(u32, f64)>> = vec![Vec::new(); m * m];
        for y in 0..m {
            for x in 0..m {
                let (i, l) = (number(x, y), y * m + x);
                let mut sum = 0.0;
                for (dx, dy) in [(-1i64, 0i64), (1, 0), (0, -1), (0, 1)] {
                    let (xn, yn) = (x as i64 + dx, y as i64 + dy);
                    if xn < 0 || yn < 0 || xn >= m as i64 || yn >= m as i64 {
                        continue;
                    }
                    let (xn, yn) = (xn as usize, yn as usize);
                    let w = weight(l, yn * m + xn);
                    rows[i].push((number(xn, yn) as u32, -w));
                    sum += w;
                }
                rows[i].push((i as u32, sum + 0.05));
            }
        }
        let mut a = CsrMatrix {
            n: m * m,
            row_start: vec![0],
            ..Default::default()
        };
        for mut r in rows {
            r.sort_by_key(|e| e.0);
            for (j, v) in r {
                a.col.push(j);
                a.val.push(v as Entry);
            }
            a.row_start.push(a.col.len());
        }
        a
    }

    fn aggregates(a: &CsrMatrix, visit: &[u32]) -> (usize, Vec<u32>) {
        let mut diag = Vec::new();
        a.diagonal(&mut diag);
        let (mut agg, mut seed) = (Vec::new(), Vec::new());
        let count = aggregate(a, &diag, 0.08, visit, &mut agg, &mut seed);
        (count, agg)
    }

    #[test]
    fn aggregates_follow_the_visit_order_not_the_numbering() {
        let m = 14;
        // the lattice numbering, and one by columns 4 wide (rows within a column)
        let lattice = |x: usize, y: usize| y * m + x;
        let width = 4;
        let columns = |x: usize, y: usize| {
            let c = x / width;
            let w = width.min(m - c * width);
            c * width * m + y * w + x % width
        };
        let a = grid(m, lattice);
        let b = grid(m, columns);
        let (count, agg) = aggregates(&a, &[]);
        // b visited in the lattice order: the same aggregates, numbered alike
        let visit: Vec<u32> = (0..m * m).map(|l| columns(l % m, l / m) as u32).collect();
        let (count_b, agg_b) = aggregates(&b, &visit);
        assert_eq!(count_b, count);
        for l in 0..m * m {
            assert_eq!(agg_b[columns(l % m, l / m)], agg[l], "point {l}");
        }
        // b in its own index order aggregates otherwise
        let (_, own) = aggregates(&b, &[]);
        assert!((0..m * m).any(|l| own[columns(l % m, l / m)] != agg[l]));
        // every point has an aggregate, and each aggregate a point
        assert!(agg.iter().all(|&g| (g as usize) < count));
        assert!((0..count as u32).all(|g| agg.contains(&g)));
    }
}
