//! Linear solvers of the pressure equation: a report, a typed error, interchangeable backends.

mod amg;
mod carry;
mod cg;
mod csr;
mod direct;
mod multigrid;
mod reduce;
mod sliced;

pub use amg::AmgPreconditioner;
pub use carry::{Carry, Reuse};
pub use cg::{CgWork, Jacobi, Preconditioner, conjugate_gradient};
pub use csr::{CsrMatrix, Entry, Row, RowIter, SparseRows};
pub use direct::cholesky_solve;
pub use multigrid::{SaCycle, SaSettings, SaTiming, SmoothedAggregation};
pub use reduce::{det_dot, det_sum};
pub use sliced::{RowProducts, SlicedMatrix};

use crate::method::{SolverKind, SolverParams};

/// What a solve did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveReport {
    pub iterations: usize,
    /// Final relative residual |b - Ax| / |b|.
    pub residual: f64,
}

/// Why a solve failed.
#[derive(Debug, Clone, thiserror::Error, PartialEq)]
pub enum SolverError {
    #[error(
        "the pressure solver did not converge: relative residual {residual:.3e} after {iterations} iterations (tolerance {tolerance:.1e})"
    )]
    NotConverged {
        iterations: usize,
        residual: f64,
        tolerance: f64,
    },
    #[error("the pressure matrix is not positive definite ({0})")]
    NotPositiveDefinite(String),
    #[error("the pressure solve produced a non-finite value")]
    NonFinite,
}

/// Reusable buffers and the chosen backend.
#[derive(Debug, Clone, Default)]
pub struct Solver {
    /// The carried multigrid hierarchy of `cg-amg` (its counters are read by the benchmark).
    pub amg: AmgPreconditioner,
    /// The smoothed-aggregation hierarchy of `cg-sa`.
    pub sa: SmoothedAggregation,
    work: cg::CgWork,
    jacobi: Jacobi,
    /// The matrix of the solve in CSR, for the backends that take it (`cg-amg`, `direct`).
    csr: CsrMatrix,
    /// The initial guess of a solve with a carried hierarchy (for its retry).
    x0: Vec<f64>,
}

impl Solver {
    /// The particles were renumbered (`new_of_old[old] = new`): a carried hierarchy follows.
    pub fn renumbered(&mut self, new_of_old: &[u32]) {
        self.amg.carry.renumber(new_of_old);
        self.sa.carry.renumber(new_of_old);
    }

    /// Whether the next solve builds its multigrid hierarchy afresh (a point from which a
    /// restart, whose solver starts with none, repeats the run to the last bit).
    pub fn builds_next(&self, params: &SolverParams) -> bool {
        match params.kind {
            SolverKind::CgAmg => self.amg.builds_next(params.amg_reuse()),
            SolverKind::CgSa | SolverKind::Auto => self.sa.builds_next(params.sa_reuse()),
            SolverKind::CgJacobi | SolverKind::Direct => true,
        }
    }

    /// Solve `a x = b`, `x` holding the initial guess; unknown u is particle `ids[u]` (which
    /// lets a multigrid hierarchy be carried over steps).
    pub fn solve(
        &mut self,
        params: &SolverParams,
        a: &SlicedMatrix,
        b: &[f64],
        x: &mut [f64],
        ids: &[u32],
    ) -> Result<SolveReport, SolverError> {
        self.solve_visiting(params, a, b, x, ids, &mut |_| {})
    }

    /// [`Solver::solve`], where a `cg-sa` hierarchy built for it aggregates the unknowns in
    /// the order `order` writes (a permutation of them; left empty: index order). It is
    /// called only when a hierarchy is built.
    pub fn solve_visiting(
        &mut self,
        params: &SolverParams,
        a: &SlicedMatrix,
        b: &[f64],
        x: &mut [f64],
        ids: &[u32],
        order: &mut dyn FnMut(&mut Vec<u32>),
    ) -> Result<SolveReport, SolverError> {
        match params.kind {
            SolverKind::CgJacobi => {
                self.jacobi.setup(a)?;
                conjugate_gradient(a, b, x, params, &mut self.jacobi, &mut self.work)
            }
            SolverKind::CgAmg | SolverKind::CgSa | SolverKind::Auto => {
                if self.builds_next(params) {
                    return self.multigrid(params, a, b, x, ids, order);
                }
                // a carried hierarchy that fails is rebuilt for this system, and the solve
                // repeated from the same initial guess
                self.x0.clear();
                self.x0.extend_from_slice(x);
                self.multigrid(params, a, b, x, ids, order).or_else(|_| {
                    self.amg.carry.invalidate();
                    self.sa.carry.invalidate();
                    x.copy_from_slice(&self.x0);
                    self.multigrid(params, a, b, x, ids, order)
                })
            }
            SolverKind::Direct => {
                a.to_csr(&mut self.csr);
                cholesky_solve(&self.csr, b, x)
            }
        }
    }

    /// One multigrid-preconditioned CG solve (`cg-amg`, or `cg-sa` for `auto`), the hierarchy
    /// built or carried as the settings say (`order`: that of a `cg-sa` build's aggregation).
    fn multigrid(
        &mut self,
        params: &SolverParams,
        a: &SlicedMatrix,
        b: &[f64],
        x: &mut [f64],
        ids: &[u32],
        order: &mut dyn FnMut(&mut Vec<u32>),
    ) -> Result<SolveReport, SolverError> {
        if params.kind == SolverKind::CgAmg {
            let reuse = params.amg_reuse();
            a.to_csr(&mut self.csr);
            let built = self
                .amg
                .prepare(&self.csr, ids, params.amg_coarsening, reuse)?;
            let report = conjugate_gradient(a, b, x, params, &mut self.amg, &mut self.work)?;
            self.amg.carry.solved(&report, built, reuse);
            return Ok(report);
        }
        let reuse = params.sa_reuse();
        let built = self.sa.prepare(a, ids, &params.into(), reuse, order)?;
        let mut cycle = SaCycle {
            a,
            sa: &mut self.sa,
        };
        let report = conjugate_gradient(a, b, x, params, &mut cycle, &mut self.work)?;
        self.sa.carry.solved(&report, built, reuse);
        Ok(report)
    }
}
