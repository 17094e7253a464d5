//! A carried hierarchy's finest level refreshed for the current matrix: the V-cycle smooths
//! with the current matrix (a Chebyshev smoother on its own diagonal and Gershgorin bound),
//! restricts the residual through the prolongator of the system the hierarchy was built for,
//! cycles on the old coarse levels, and prolongs back the same way. The unknowns are matched
//! by particle identity; a new unknown (a particle that was not one: it was on the free
//! surface) takes the prolongator row of its most strongly coupled neighbour that has one, so
//! it keeps a coarse correction (without one, a line of new unknowns takes the unit test's
//! carried solve from 14 to 24 iterations).
//!
//! A symmetric V-cycle whose smoother converges in the A norm is symmetric positive definite
//! for any symmetric positive definite coarse solve, Galerkin or not: B^-1 = M^-T (M + M^T - A)
//! M^-1 + (I - M^-T A) P B_c P^T (I - A M^-1). So CG stays valid however far the coarse levels
//! have drifted from the current matrix; only its convergence slows.

use super::cycle::{CoarseSolve, Level, add_prolongation, cycle, restrict};
use super::smoother::Chebyshev;
use crate::linsolve::{RowProducts, SlicedMatrix, SparseRows};
use crate::pieces;
use rayon::prelude::*;

const CHUNK: usize = 512;
/// A current unknown that the hierarchy's system does not have.
const NONE: u32 = u32::MAX;

/// The finest level of a carried hierarchy, set up for the current matrix.
#[derive(Debug, Clone, Default)]
pub struct CarriedFine {
    smoother: Chebyshev,
    /// The hierarchy's prolongator row of each current unknown (`NONE`: none); empty when
    /// the unknowns are the hierarchy's own.
    rows: Vec<u32>,
    /// Residual of the current system, and the same on the hierarchy's unknowns.
    res: Vec<f64>,
    res_old: Vec<f64>,
    /// The prolongator's rows in the current unknowns' order (row u: the hierarchy's row
    /// `rows[u]`, empty for `NONE`), so that the prolongation is one sliced product; unused
    /// when `rows` is empty.
    p_now: SlicedMatrix,
    /// By the hierarchy's unknown: the current unknown matched to it by identity (`NONE`:
    /// none); with `extra`, what the restriction gathers from.
    from: Vec<u32>,
    /// (hierarchy's row, current unknown) of every new unknown given a row, in that order.
    extra: Vec<(u32, u32)>,
}

impl CarriedFine {
    /// Set up for `a` (its diagonal `diag`, positive); `map[u]` is the hierarchy's unknown of
    /// current unknown u (`NONE` if none; an empty map: the same unknowns); `p` the
    /// hierarchy's finest prolongator.
    pub fn setup(
        &mut self,
        a: &impl SparseRows,
        diag: &[f64],
        degree: usize,
        map: &[u32],
        p: &SlicedMatrix,
    ) {
        self.smoother.setup(a, diag, degree);
        self.rows.clear();
        if !map.is_empty() {
            (0..a.n())
                .into_par_iter()
                .with_min_len(CHUNK)
                .map(|u| {
                    if map[u] != NONE {
                        return map[u];
                    }
                    // the strongest coupling, the first in column order among equals
                    let mut best = (0.0, NONE);
                    for (j, v) in a.row(u) {
                        let o = map[j as usize];
                        if o != NONE && v.abs() > best.0 {
                            best = (v.abs(), o);
                        }
                    }
                    best.1
                })
                .collect_into_vec(&mut self.rows);
            let rows = &self.rows;
            self.p_now.gather_rows(p, rows);
            plan_gather(map, rows, p.n(), &mut self.from, &mut self.extra);
        }
        self.res.clear();
        self.res.resize(a.n(), 0.0);
    }

    /// The smoother of the finest level (the current matrix's).
    pub fn smoother(&self) -> &Chebyshev {
        &self.smoother
    }

    /// `x = M b` for the current matrix `a`, `levels` the hierarchy; `smoothed`: x already
    /// holds the smoothing from zero. With `partial`, returns
    /// b.x as [`blocks_dot`](crate::linsolve::reduce::blocks_dot) forms it (its per-block
    /// sums in `partial`), summed by the last smoothing.
    #[allow(clippy::too_many_arguments)]
    pub fn vcycle(
        &mut self,
        a: &SlicedMatrix,
        b: &[f64],
        x: &mut [f64],
        levels: &mut [Level],
        coarse: &mut CoarseSolve,
        smoothed: bool,
        partial: Option<&mut Vec<f64>>,
    ) -> Option<f64> {
        let Some((lv, rest)) = levels.split_first_mut() else {
            unreachable!("a carried hierarchy has a level above the coarsest");
        };
        if !smoothed {
            self.smoother.smooth(a, b, x, true);
        }
        a.residual(b, x, &mut self.res);
        let rows = &self.rows;
        let smoothed = if rows.is_empty() {
            restrict(&lv.r, &self.res, &mut lv.bc, &mut lv.xc, rest)
        } else {
            // the transpose of the prolongation below: a row shared by several unknowns sums
            // them in unknown order
            self.res_old.resize(lv.p.n(), 0.0);
            gather(&self.from, &self.extra, &self.res, &mut self.res_old);
            restrict(&lv.r, &self.res_old, &mut lv.bc, &mut lv.xc, rest)
        };
        cycle(&lv.ac, &lv.bc, &mut lv.xc, rest, coarse, smoothed, None);
        if rows.is_empty() {
            add_prolongation(&lv.p, &lv.xc, x, &mut self.res);
        } else {
            add_prolongation(&self.p_now, &lv.xc, x, &mut self.res);
        }
        self.smoother.smooth_summing(a, b, x, partial)
    }
}

/// The plan of [`gather`] for the prolongator rows `rows` of the current unknowns, `map` their
/// identity matches (injective; `NONE`: a new unknown) among the hierarchy's `n_old`:
/// `from[o]` the unknown matched to row o (`NONE`: none), `extra` the (row, unknown) pairs of
/// the new unknowns given a row, sorted.
fn plan_gather(
    map: &[u32],
    rows: &[u32],
    n_old: usize,
    from: &mut Vec<u32>,
    extra: &mut Vec<(u32, u32)>,
) {
    from.clear();
    from.resize(n_old, NONE);
    for (u, &o) in map.iter().enumerate() {
        if o != NONE {
            from[o as usize] = u as u32;
        }
    }
    extra.clear();
    extra.extend(
        (0..map.len())
            .filter(|&u| map[u] == NONE && rows[u] != NONE)
            .map(|u| (rows[u], u as u32)),
    );
    extra.sort_unstable();
}

/// `out[o]` = the sum of `res[u]` over the current unknowns u whose prolongator row is o, in
/// ascending u from zero (the transpose of the prolongation's row map, as a serial scatter in
/// unknown order would add them), row by row in parallel.
fn gather(from: &[u32], extra: &[(u32, u32)], res: &[f64], out: &mut [f64]) {
    out.par_chunks_mut(CHUNK)
        .enumerate()
        .with_max_len(pieces::chunks(CHUNK))
        .for_each(|(blk, out)| {
            let lo = blk * CHUNK;
            let mut e = extra.partition_point(|&(o, _)| (o as usize) < lo);
            for (k, r) in out.iter_mut().enumerate() {
                let o = (lo + k) as u32;
                let mut own = from[o as usize];
                let mut s = 0.0;
                while e < extra.len() && extra[e].0 == o {
                    let u = extra[e].1;
                    if own != NONE && own < u {
                        s += res[own as usize];
                        own = NONE;
                    }
                    s += res[u as usize];
                    e += 1;
                }
                if own != NONE {
                    s += res[own as usize];
                }
                *r = s;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The parallel gather adds what a serial scatter in unknown order adds, to the bit,
        /// on one thread and two: rows matched by identity, rows shared by new unknowns,
        /// rows of none.
        #[test]
        fn the_gather_adds_as_the_scatter_in_unknown_order(
            n_old in 1usize..3000,
            picks in proptest::collection::vec((0u32..4, 0u32..u32::MAX, -1e3f64..1e3), 1..3000),
        ) {
            // current unknown u: matched (kind 0, 1) to a distinct row, new (2) with a random
            // row, or new without one (3)
            let mut free: Vec<u32> = (0..n_old as u32).collect();
            let (mut map, mut rows, mut res) = (Vec::new(), Vec::new(), Vec::new());
            for &(kind, r, v) in &picks {
                let (m, row) = match kind {
                    0 | 1 if !free.is_empty() => {
                        let o = free.swap_remove(r as usize % free.len());
                        (o, o)
                    }
                    3 => (NONE, NONE),
                    _ => (NONE, r % n_old as u32),
                };
                map.push(m);
                rows.push(row);
                res.push(v);
            }
            let mut want = vec![0.0; n_old];
            for (u, &o) in rows.iter().enumerate() {
                if o != NONE {
                    want[o as usize] += res[u];
                }
            }
            let (mut from, mut extra) = (Vec::new(), Vec::new());
            plan_gather(&map, &rows, n_old, &mut from, &mut extra);
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let mut got = vec![f64::NAN; n_old];
                pool.install(|| gather(&from, &extra, &res, &mut got));
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                prop_assert_eq!(bits(&got), bits(&want));
            }
        }
    }
}
