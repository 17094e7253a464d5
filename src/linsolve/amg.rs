//! Algebraic-multigrid preconditioner: one symmetric V-cycle of a classical Ruge-Stueben
//! hierarchy (crate `algebra_linear`, a Rust port of AMGCL), Gauss-Seidel forward before and
//! backward after the coarse correction, so the cycle is symmetric and CG may use it.
//!
//! The hierarchy may be carried over later systems whose unknowns are other sets of the same
//! particles: with S the selection of the new unknowns that the hierarchy knows (by particle
//! identity) and D the diagonal of the others, z = S^T M_old^-1 S r + D^-1 r is symmetric
//! positive definite, so CG stays valid; it only converges slower as the systems drift apart,
//! and the hierarchy is rebuilt when the iteration count grows.

use super::cg::Preconditioner;
use super::{CsrMatrix, SolverError};
use crate::method::AmgCoarsening;
use algebra_linear::sparse::amgcl::{Amg, AmgParams, Coarsening, CoarseningParams, Smoother};
use rayon::prelude::*;

const NONE: u32 = u32::MAX;

/// An AMG hierarchy and the map from the current unknowns to the ones it was built for.
#[derive(Default)]
pub struct AmgPreconditioner {
    amg: Option<Amg>,
    cols: Vec<usize>,
    /// Particle of each unknown of the hierarchy's system.
    built_ids: Vec<u32>,
    /// Unknown of the hierarchy's system of each particle (`NONE` if none).
    built_unknown: Vec<u32>,
    /// Hierarchy unknown of each current unknown (`NONE`: new, Jacobi there); empty when the
    /// current system is the hierarchy's own.
    map: Vec<u32>,
    inv_diag: Vec<f64>,
    r_old: Vec<f64>,
    z_old: Vec<f64>,
    /// Iterations of the solve that built the hierarchy, and solves since.
    pub base_iterations: usize,
    pub solves_since_build: usize,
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
    /// Forget the hierarchy (the particles were renumbered).
    pub fn invalidate(&mut self) {
        self.amg = None;
    }

    /// The particles were renumbered (`new_of_old[old] = new`): follow them.
    pub fn renumber(&mut self, new_of_old: &[u32]) {
        for i in self.built_ids.iter_mut() {
            *i = new_of_old[*i as usize];
        }
        self.built_unknown.clear();
        self.built_unknown.resize(new_of_old.len(), NONE);
        for (u, &i) in self.built_ids.iter().enumerate() {
            self.built_unknown[i as usize] = u as u32;
        }
    }

    pub fn has_hierarchy(&self) -> bool {
        self.amg.is_some()
    }

    /// Build the hierarchy of `a`, whose unknown u is particle `ids[u]`.
    pub fn build(
        &mut self,
        a: &CsrMatrix,
        ids: &[u32],
        coarsening: AmgCoarsening,
    ) -> Result<(), SolverError> {
        self.cols.clear();
        self.cols.extend(a.col.iter().map(|&c| c as usize));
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
        let amg = algebra_linear::sparse::amgcl::amg_setup(
            &a.row_start,
            &self.cols,
            &a.val,
            Some(params),
        )
        .map_err(amg_error)?;
        self.levels = amg.levels().len();
        self.amg = Some(amg);
        self.builds += 1;
        self.solves_since_build = 0;
        self.built_ids.clear();
        self.built_ids.extend_from_slice(ids);
        let particles = ids.iter().map(|&i| i as usize + 1).max().unwrap_or(0);
        self.built_unknown.clear();
        self.built_unknown.resize(particles, NONE);
        for (u, &i) in ids.iter().enumerate() {
            self.built_unknown[i as usize] = u as u32;
        }
        self.map.clear();
        Ok(())
    }

    /// Prepare to precondition `a` (unknown u is particle `ids[u]`) with the carried
    /// hierarchy.
    pub fn carry(&mut self, a: &CsrMatrix, ids: &[u32]) {
        if ids == self.built_ids.as_slice() {
            self.map.clear();
            return;
        }
        let built = &self.built_unknown;
        self.map.clear();
        self.map.extend(
            ids.iter()
                .map(|&i| built.get(i as usize).copied().unwrap_or(NONE)),
        );
        a.diagonal(&mut self.inv_diag);
        for d in self.inv_diag.iter_mut() {
            *d = if *d > 0.0 { 1.0 / *d } else { 0.0 };
        }
        self.r_old.clear();
        self.r_old.resize(self.built_ids.len(), 0.0);
        self.z_old.clear();
        self.z_old.resize(self.built_ids.len(), 0.0);
    }
}

impl Preconditioner for AmgPreconditioner {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) -> Result<(), SolverError> {
        let Some(amg) = &mut self.amg else {
            z.copy_from_slice(r);
            return Ok(());
        };
        if self.map.is_empty() {
            return amg.apply(r, z).map_err(|_| SolverError::NonFinite);
        }
        self.r_old.iter_mut().for_each(|v| *v = 0.0);
        for (u, &o) in self.map.iter().enumerate() {
            if o != NONE {
                self.r_old[o as usize] = r[u];
            }
        }
        amg.apply(&self.r_old, &mut self.z_old)
            .map_err(|_| SolverError::NonFinite)?;
        let (map, z_old, inv) = (&self.map, &self.z_old, &self.inv_diag);
        z.par_iter_mut()
            .enumerate()
            .with_min_len(1024)
            .for_each(|(u, zu)| {
                let o = map[u];
                *zu = if o != NONE {
                    z_old[o as usize]
                } else {
                    r[u] * inv[u]
                };
            });
        Ok(())
    }
}
