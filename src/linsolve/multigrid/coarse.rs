//! Exact solve on the coarsest level: the level's matrix as a dense lower triangle, factored
//! by faer's Cholesky (sequential: the same bits for any thread count).

use crate::linsolve::{SolverError, SparseRows};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{MatMut, MatRef, Par};

/// The Cholesky factor L of the coarsest matrix, column-major.
#[derive(Debug, Clone, Default)]
pub struct DenseCholesky {
    n: usize,
    l: Vec<f64>,
}

impl DenseCholesky {
    /// Factor `a` (symmetric positive definite).
    pub fn factor(&mut self, a: &impl SparseRows) -> Result<(), SolverError> {
        let n = a.n();
        self.n = n;
        self.l.clear();
        self.l.resize(n * n, 0.0);
        for i in 0..n {
            for (j, v) in a.row(i) {
                let j = j as usize;
                if j <= i {
                    // row i, column j of the lower triangle
                    self.l[j * n + i] = v;
                }
            }
        }
        if n == 0 {
            return Ok(());
        }
        let req = llt::factor::cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default());
        let mut buf = MemBuffer::new(req);
        let m = MatMut::from_column_major_slice_mut(&mut self.l, n, n);
        llt::factor::cholesky_in_place(
            m,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|e| {
            SolverError::NotPositiveDefinite(format!(
                "the coarsest multigrid matrix ({n} unknowns) has no Cholesky factor: {e:?}"
            ))
        })?;
        Ok(())
    }

    /// `x = A^-1 b`.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let n = self.n;
        x.copy_from_slice(b);
        if n == 0 {
            return;
        }
        let l = MatRef::from_column_major_slice(&self.l, n, n);
        let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
        let req = llt::solve::solve_in_place_scratch::<f64>(n, 1, Par::Seq);
        let mut buf = MemBuffer::new(req);
        llt::solve::solve_in_place(l, rhs, Par::Seq, MemStack::new(&mut buf));
    }
}
