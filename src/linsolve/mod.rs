//! Linear solvers of the pressure equation: a report, a typed error, interchangeable backends.

mod cg;
mod csr;
mod direct;
mod reduce;

pub use cg::{CgWork, conjugate_gradient};
pub use csr::CsrMatrix;
pub use direct::cholesky_solve;
pub use reduce::{det_dot, det_sum};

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
    work: cg::CgWork,
}

impl Solver {
    /// Solve `a x = b`, `x` holding the initial guess.
    pub fn solve(
        &mut self,
        params: &SolverParams,
        a: &CsrMatrix,
        b: &[f64],
        x: &mut [f64],
    ) -> Result<SolveReport, SolverError> {
        match params.kind {
            SolverKind::CgJacobi => conjugate_gradient(a, b, x, params, &mut self.work),
            SolverKind::Direct => cholesky_solve(a, b, x),
        }
    }
}
