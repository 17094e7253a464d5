//! Algebraic-multigrid preconditioner: one symmetric V-cycle of a classical Ruge-Stueben
//! hierarchy (crate `algebra_linear`, a Rust port of AMGCL), Gauss-Seidel forward before and
//! backward after the coarse correction, so the cycle is symmetric and CG may use it.
//!
//! The hierarchy may be carried over later systems (`carry.rs`).

use super::carry::{Carry, Reuse};
use super::cg::Preconditioner;
use super::{CsrMatrix, SolverError};
use crate::method::AmgCoarsening;
use algebra_linear::sparse::amgcl::{Amg, AmgParams, Coarsening, CoarseningParams, Smoother};

/// An AMG hierarchy and the map from the current unknowns to the ones it was built for.
#[derive(Default)]
pub struct AmgPreconditioner {
    amg: Option<Amg>,
    /// The matrix's columns and values as the crate takes them.
    cols: Vec<usize>,
    vals: Vec<f64>,
    pub carry: Carry,
    /// Hierarchies built so far, and levels of the last one.
    pub builds: usize,
    pub levels: usize,
}

impl std::fmt::Debug for AmgPreconditioner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AmgPreconditioner")
            .field("builds", &self.builds)
            .field("levels", &self.levels)
            .finish()
    }
}

impl Clone for AmgPreconditioner {
    /// The hierarchy is not cloned: the clone builds its own at its first solve.
    fn clone(&self) -> Self {
        Self::default()
    }
}

fn amg_error(e: algebra_linear::sparse::amgcl::Error) -> SolverError {
    SolverError::NotPositiveDefinite(format!("algebraic multigrid setup: {e}"))
}

impl AmgPreconditioner {
    /// Whether the next [`AmgPreconditioner::prepare`] builds a hierarchy.
    pub fn builds_next(&self, reuse: Reuse) -> bool {
        self.amg.is_none() || self.carry.stale(reuse)
    }

    /// Build a hierarchy for `a` (unknown u is particle `ids[u]`) or carry the held one over
    /// to it, as `reuse` says; true if it built one.
    pub fn prepare(
        &mut self,
        a: &CsrMatrix,
        ids: &[u32],
        coarsening: AmgCoarsening,
        reuse: Reuse,
    ) -> Result<bool, SolverError> {
        // without the particles' identities (`ids` not one per unknown) nothing is carried
        if ids.len() == a.n && !self.builds_next(reuse) {
            self.carry.carry(ids);
            self.carry.with_jacobi(a);
            return Ok(false);
        }
        self.build(a, coarsening)?;
        self.carry.built(ids);
        Ok(true)
    }

    fn build(&mut self, a: &CsrMatrix, coarsening: AmgCoarsening) -> Result<(), SolverError> {
        self.cols.clear();
        self.cols.extend(a.col.iter().map(|&c| c as usize));
        self.vals.clear();
        self.vals.extend(a.val.iter().map(|&v| f64::from(v)));
        let params = AmgParams {
            coarsening: match coarsening {
                AmgCoarsening::RugeStueben => Coarsening::RugeStuben(CoarseningParams::default()),
                AmgCoarsening::Aggregation => Coarsening::Aggregation(Default::default()),
                AmgCoarsening::SmoothedAggregation => {
                    Coarsening::SmoothedAggregation(Default::default())
                }
            },
            smoother: Smoother::GaussSeidel,
            ..AmgParams::default()
        };
        self.amg = None;
        let amg = algebra_linear::sparse::amgcl::amg_setup(
            &a.row_start,
            &self.cols,
            &self.vals,
            Some(params),
        )
        .map_err(amg_error)?;
        self.levels = amg.levels().len();
        self.amg = Some(amg);
        self.builds += 1;
        Ok(())
    }
}

impl Preconditioner for AmgPreconditioner {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) -> Result<(), SolverError> {
        let Some(amg) = &mut self.amg else {
            z.copy_from_slice(r);
            return Ok(());
        };
        self.carry.apply(r, z, |r, z| {
            amg.apply(r, z).map_err(|_| SolverError::NonFinite)
        })
    }
}
