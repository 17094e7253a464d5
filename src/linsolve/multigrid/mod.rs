//! Smoothed-aggregation algebraic multigrid on our own sparse matrices, built in parallel,
//! applied as one symmetric V-cycle that preconditions CG (`cg-sa`); the hierarchy may be
//! carried over later systems (`carry.rs`), the matrix it was built for kept with it.
//!
//! Set-up per level: strength of connection, greedy aggregation (serial, O(nnz)), smoothed
//! prolongator, Galerkin product R A P (row-parallel), Chebyshev smoother bounds; until a level
//! has at most `coarse_size` unknowns, which a dense Cholesky solves exactly. Every per-row
//! pass runs in parallel and no sum's order depends on the thread count: the results are the
//! same bits for any number of threads. The buffers are kept and refilled by the next build.

mod aggregate;
mod assemble;
mod carried;
mod coarse;
mod cycle;
mod galerkin;
mod prolongation;
mod smoother;
mod strength;

use super::carry::{Carry, Reuse};
use super::cg::Preconditioner;
use super::csr::Row;
use super::reduce::blocks_dot;
use super::{SlicedMatrix, SolverError, SparseRows};
use crate::method::SolverParams;
use assemble::Pieces;
use carried::CarriedFine;
use coarse::DenseCholesky;
use cycle::{CoarseSolve, Level, cycle, vcycle};
use smoother::Chebyshev;
use std::time::Instant;

/// Most levels (a safeguard: the coarsening ratio is ~5-10 per level).
const MAX_LEVELS: usize = 20;
/// Largest coarsest level held as a dense matrix (when coarsening stalls above `coarse_size`).
const DENSE_MAX: usize = 4000;
/// Coarsening has stalled when a level keeps more than this share of its unknowns.
const STALL: f64 = 0.9;

/// The settings of the hierarchy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SaSettings {
    /// Strength threshold: |a_ij| >= theta sqrt(a_ii a_jj).
    pub theta: f64,
    /// Degree of the Chebyshev smoother.
    pub degree: usize,
    /// Coarsen until at most this many unknowns.
    pub coarse_size: usize,
}

impl Default for SaSettings {
    fn default() -> Self {
        (&SolverParams::default()).into()
    }
}

impl From<&SolverParams> for SaSettings {
    fn from(p: &SolverParams) -> Self {
        Self {
            theta: p.sa_theta,
            degree: p.sa_smoother_degree,
            coarse_size: p.sa_coarse_size,
        }
    }
}

/// Wall time spent in each part of the multigrid work, summed over the solves (seconds).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SaTiming {
    /// Diagonals, strength and aggregation, smoother bounds.
    pub aggregate_s: f64,
    /// Smoothed prolongators and their transposes.
    pub prolongate_s: f64,
    /// Galerkin products R A P.
    pub galerkin_s: f64,
    /// Dense Cholesky of the coarsest level.
    pub coarse_s: f64,
    /// The V-cycles.
    pub cycle_s: f64,
}

/// The hierarchy and the buffers of its set-up.
#[derive(Clone, Default)]
pub struct SmoothedAggregation {
    levels: Vec<Level>,
    /// Levels of `levels` in use (above the coarsest).
    used: usize,
    coarse: CoarseSolve,
    /// Unknowns of each level, the finest first, the coarsest last.
    sizes: Vec<usize>,
    diag: Vec<f64>,
    agg: Vec<u32>,
    seed: Vec<u32>,
    filtered: Vec<f64>,
    ap: SlicedMatrix,
    pieces: Pieces,
    /// The finest level refreshed for the current matrix, when the hierarchy is carried.
    fine: CarriedFine,
    pub carry: Carry,
    /// The order a build's aggregation visits the finest unknowns in, as `prepare`'s caller
    /// writes it (kept as a buffer).
    visit: Vec<u32>,
    /// Hierarchies built so far.
    pub builds: usize,
    pub timing: SaTiming,
}

impl std::fmt::Debug for SmoothedAggregation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SmoothedAggregation")
            .field("builds", &self.builds)
            .field("sizes", &self.sizes)
            .finish()
    }
}

/// A level's matrix in the set-up: the finest as the solve gives it, or a coarse one.
enum LevelMatrix<'a, M> {
    Finest(&'a M),
    Coarse(&'a SlicedMatrix),
}

impl<M: SparseRows> SparseRows for LevelMatrix<'_, M> {
    fn n(&self) -> usize {
        match self {
            Self::Finest(a) => a.n(),
            Self::Coarse(a) => a.n(),
        }
    }

    #[inline]
    fn row(&self, i: usize) -> Row<'_> {
        match self {
            Self::Finest(a) => a.row(i),
            Self::Coarse(a) => a.row(i),
        }
    }

    fn diagonal(&self, d: &mut Vec<f64>) {
        match self {
            Self::Finest(a) => a.diagonal(d),
            Self::Coarse(a) => a.diagonal(d),
        }
    }

    fn abs_row_sums(&self, s: &mut Vec<f64>) {
        match self {
            Self::Finest(a) => a.abs_row_sums(s),
            Self::Coarse(a) => a.abs_row_sums(s),
        }
    }
}

/// Is `v` a permutation of 0..v.len()? (`seen` is scratch.)
fn is_permutation(v: &[u32], seen: &mut Vec<u32>) -> bool {
    seen.clear();
    seen.resize(v.len(), 0);
    v.iter().all(|&k| {
        seen.get_mut(k as usize)
            .is_some_and(|s| std::mem::replace(s, 1) == 0)
    })
}

/// The diagonal of `a` into `d`; an error unless every entry is positive and finite.
fn positive_diagonal(a: &impl SparseRows, d: &mut Vec<f64>) -> Result<(), SolverError> {
    a.diagonal(d);
    match d.iter().position(|v| !(*v > 0.0 && v.is_finite())) {
        None => Ok(()),
        Some(i) => Err(SolverError::NotPositiveDefinite(format!(
            "multigrid: diagonal entry {} of row {i} ({} unknowns)",
            d[i],
            a.n()
        ))),
    }
}

impl SmoothedAggregation {
    /// Unknowns of each level, the finest first, the coarsest (solved exactly) last.
    pub fn level_sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Whether the next [`SmoothedAggregation::prepare`] builds a hierarchy (a single-level one,
    /// the dense solve of a small system, is never carried).
    pub fn builds_next(&self, reuse: Reuse) -> bool {
        self.used == 0 || self.carry.stale(reuse)
    }

    /// Build a hierarchy for `a` (unknown u is particle `ids[u]`) or carry the held one over
    /// to it, as `reuse` says; true if it built one. A build first asks `order` for the order
    /// its aggregation visits the unknowns in (see [`SmoothedAggregation::build_in_order`]);
    /// an `order` that leaves the vector empty keeps the index order.
    pub fn prepare(
        &mut self,
        a: &impl SparseRows,
        ids: &[u32],
        s: &SaSettings,
        reuse: Reuse,
        order: &mut dyn FnMut(&mut Vec<u32>),
    ) -> Result<bool, SolverError> {
        // without the particles' identities (`ids` not one per unknown) nothing is carried
        if ids.len() == a.n() && !self.builds_next(reuse) {
            let clock = Instant::now();
            self.carry.carry(ids);
            positive_diagonal(a, &mut self.diag)?;
            // carried only with a level above the coarsest (`builds_next`)
            let p = &self.levels[0].p;
            self.fine
                .setup(a, &self.diag, s.degree, self.carry.map(), p);
            self.timing.aggregate_s += clock.elapsed().as_secs_f64();
            return Ok(false);
        }
        self.carry.invalidate();
        let mut visit = std::mem::take(&mut self.visit);
        visit.clear();
        order(&mut visit);
        let built = self.build_in_order(a, s, &visit);
        self.visit = visit;
        built?;
        self.carry.built(ids);
        Ok(true)
    }

    /// Build the hierarchy of `a` (symmetric positive definite), aggregating in index order.
    pub fn build<M: SparseRows>(&mut self, a: &M, s: &SaSettings) -> Result<(), SolverError> {
        self.build_in_order(a, s, &[])
    }

    /// Build the hierarchy of `a` (symmetric positive definite), the finest level's
    /// aggregation visiting its unknowns in the order of `visit`: a permutation of
    /// 0..a.n() (anything else, empty included: index order). Each coarser level is numbered
    /// in the order its aggregates were rooted, and aggregated in index order.
    pub fn build_in_order<M: SparseRows>(
        &mut self,
        a: &M,
        s: &SaSettings,
        visit: &[u32],
    ) -> Result<(), SolverError> {
        let visit = if visit.len() == a.n() && is_permutation(visit, &mut self.seed) {
            visit
        } else {
            &[]
        };
        self.sizes.clear();
        self.sizes.push(a.n());
        self.used = 0;
        let mut clock = Instant::now();
        let mut lap = |t: &mut f64| {
            let now = Instant::now();
            *t += (now - clock).as_secs_f64();
            clock = now;
        };
        loop {
            if self.levels.len() == self.used {
                self.levels.push(Level::default());
            }
            let (done, rest) = self.levels.split_at_mut(self.used);
            let cur = done
                .last()
                .map_or(LevelMatrix::Finest(a), |l| LevelMatrix::Coarse(&l.ac));
            let cur = &cur;
            positive_diagonal(cur, &mut self.diag)?;
            if cur.n() <= s.coarse_size.max(1) || self.used >= MAX_LEVELS {
                break;
            }
            let order = if self.used == 0 { visit } else { &[] };
            let nc = aggregate::aggregate(
                cur,
                &self.diag,
                s.theta,
                order,
                &mut self.agg,
                &mut self.seed,
            );
            if nc == 0 || nc as f64 > STALL * cur.n() as f64 {
                break;
            }
            let lv = &mut rest[0];
            lv.smoother.setup(cur, &self.diag, s.degree);
            lap(&mut self.timing.aggregate_s);
            prolongation::smoothed_prolongator(
                cur,
                &self.diag,
                s.theta,
                &self.agg,
                nc,
                &mut self.filtered,
                &mut self.pieces,
                &mut lv.p,
                &mut lv.r,
            );
            lap(&mut self.timing.prolongate_s);
            galerkin::galerkin(
                cur,
                &lv.p,
                &lv.r,
                nc,
                &mut self.pieces,
                &mut self.ap,
                &mut lv.ac,
            );
            lv.size_vectors(cur.n(), nc);
            lap(&mut self.timing.galerkin_s);
            self.used += 1;
            self.sizes.push(nc);
        }
        lap(&mut self.timing.aggregate_s);
        // the coarsest level: `self.diag` is its diagonal
        let cur = self.levels[..self.used]
            .last()
            .map_or(LevelMatrix::Finest(a), |l| LevelMatrix::Coarse(&l.ac));
        setup_coarsest(&cur, &self.diag, &mut self.coarse)?;
        lap(&mut self.timing.coarse_s);
        self.builds += 1;
        Ok(())
    }

    /// `z = M r`, one V-cycle, `a` the matrix the hierarchy was built for.
    pub fn apply(&mut self, a: &SlicedMatrix, r: &[f64], z: &mut [f64]) {
        let clock = Instant::now();
        vcycle(a, r, z, &mut self.levels[..self.used], &mut self.coarse);
        self.timing.cycle_s += clock.elapsed().as_secs_f64();
    }
}

/// The solve of the coarsest level `a` (diagonal `diag`): an exact dense Cholesky, or a
/// Chebyshev polynomial where coarsening stalled above `DENSE_MAX` unknowns.
fn setup_coarsest(
    a: &impl SparseRows,
    diag: &[f64],
    coarse: &mut CoarseSolve,
) -> Result<(), SolverError> {
    if a.n() <= DENSE_MAX {
        if !matches!(coarse, CoarseSolve::Dense(_)) {
            *coarse = CoarseSolve::Dense(DenseCholesky::default());
        }
        if let CoarseSolve::Dense(c) = coarse {
            c.factor(a)?;
        }
    } else {
        let mut c = Chebyshev::default();
        c.setup(a, diag, 8);
        *coarse = CoarseSolve::Smooth(c);
    }
    Ok(())
}

/// The V-cycle of a hierarchy as CG's preconditioner for `a`: the matrix it was built for, or
/// a later one (the finest level refreshed).
pub struct SaCycle<'a> {
    /// The matrix in slices.
    pub a: &'a SlicedMatrix,
    pub sa: &'a mut SmoothedAggregation,
}

impl SaCycle<'_> {
    /// z = M r; with `partial`, r.z as [`blocks_dot`] forms it, summed by the cycle's last
    /// pass. `smoothed`: z already holds the finest smoothing from zero
    /// ([`Preconditioner::pointwise_start`]).
    fn run(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        smoothed: bool,
        partial: Option<&mut Vec<f64>>,
    ) -> Option<f64> {
        let sa = &mut *self.sa;
        let (levels, coarse) = (&mut sa.levels[..sa.used], &mut sa.coarse);
        let clock = Instant::now();
        let dot = if sa.carry.is_carried() {
            sa.fine
                .vcycle(self.a, r, z, levels, coarse, smoothed, partial)
        } else {
            cycle(self.a, r, z, levels, coarse, smoothed, partial)
        };
        sa.timing.cycle_s += clock.elapsed().as_secs_f64();
        dot
    }

    /// [`SaCycle::run`] with the dot product (every cycle given `partial` sums it; the
    /// fallback only keeps this total).
    fn run_dot(&mut self, r: &[f64], z: &mut [f64], smoothed: bool, partial: &mut Vec<f64>) -> f64 {
        let dot = self.run(r, z, smoothed, Some(&mut *partial));
        dot.unwrap_or_else(|| blocks_dot(r, z, partial))
    }
}

impl Preconditioner for SaCycle<'_> {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) -> Result<(), SolverError> {
        self.run(r, z, false, None);
        Ok(())
    }

    fn apply_dot(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        partial: &mut Vec<f64>,
    ) -> Result<f64, SolverError> {
        Ok(self.run_dot(r, z, false, partial))
    }

    fn pointwise_start(&self) -> Option<(&[f64], f64)> {
        let sa = &*self.sa;
        if sa.used == 0 {
            return None;
        }
        let finest = if sa.carry.is_carried() {
            sa.fine.smoother()
        } else {
            &sa.levels[0].smoother
        };
        finest
            .pointwise_from_zero()
            .map(|t| (&finest.inv_diag[..], t))
    }

    fn apply_dot_from(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        partial: &mut Vec<f64>,
    ) -> Result<f64, SolverError> {
        let smoothed = self.pointwise_start().is_some();
        Ok(self.run_dot(r, z, smoothed, partial))
    }
}

#[cfg(test)]
mod tests;
