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

use super::cycle::{CoarseSolve, Level, add_prolongation, vcycle};
use super::smoother::Chebyshev;
use crate::linsolve::{RowProducts, SlicedMatrix, SparseRows};
use crate::rows::RowBuilder;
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
    p_rows: RowBuilder,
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
            self.p_now
                .build_rows(&mut self.p_rows, rows.len(), |_, u, cols, vals| {
                    if rows[u] != NONE {
                        for (c, v) in p.row(rows[u] as usize) {
                            cols.push(c);
                            vals.push(v);
                        }
                    }
                });
        }
        self.res.clear();
        self.res.resize(a.n(), 0.0);
    }

    /// `x = M b` for the current matrix `a`, `levels` the hierarchy.
    pub fn vcycle(
        &mut self,
        a: &SlicedMatrix,
        b: &[f64],
        x: &mut [f64],
        levels: &mut [Level],
        coarse: &mut CoarseSolve,
    ) {
        let Some((lv, rest)) = levels.split_first_mut() else {
            unreachable!("a carried hierarchy has a level above the coarsest");
        };
        self.smoother.smooth(a, b, x, true);
        a.residual(b, x, &mut self.res);
        let rows = &self.rows;
        if rows.is_empty() {
            lv.r.mul(&self.res, &mut lv.bc);
        } else {
            // the transpose of the prolongation below (a row shared by several unknowns sums)
            self.res_old.clear();
            self.res_old.resize(lv.p.n(), 0.0);
            for (u, &o) in rows.iter().enumerate() {
                if o != NONE {
                    self.res_old[o as usize] += self.res[u];
                }
            }
            lv.r.mul(&self.res_old, &mut lv.bc);
        }
        vcycle(&lv.ac, &lv.bc, &mut lv.xc, rest, coarse);
        if rows.is_empty() {
            add_prolongation(&lv.p, &lv.xc, x, &mut self.res);
        } else {
            add_prolongation(&self.p_now, &lv.xc, x, &mut self.res);
        }
        self.smoother.smooth(a, b, x, false);
    }
}
