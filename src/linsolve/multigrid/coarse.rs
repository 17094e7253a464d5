//! Exact solve on the coarsest level: the level's matrix as a dense lower triangle, factored
//! by faer's Cholesky, and its inverse formed from the factor once per build, so that each
//! solve is one dense product (at 122 unknowns, the dam break's, 1-2 us against 8-11 for the
//! two triangular solves). Sequential: the same bits for any thread count.

use crate::linsolve::{SolverError, SparseRows};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt;
use faer::{MatMut, MatRef, Par};

/// The inverse of the coarsest matrix, column-major, and the buffer of its factor.
#[derive(Debug, Clone, Default)]
pub struct DenseCholesky {
    n: usize,
    /// The Cholesky factor L (its lower triangle) of the last build.
    l: Vec<f64>,
    /// A^-1 = L^-T L^-1, made exactly symmetric.
    inv: Vec<f64>,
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
        // the inverse: the factor's solve of the identity, then the mean of it and its
        // transpose (the two triangles agree to round-off)
        self.inv.clear();
        self.inv.resize(n * n, 0.0);
        for i in 0..n {
            self.inv[i * n + i] = 1.0;
        }
        let req = llt::solve::solve_in_place_scratch::<f64>(n, n, Par::Seq);
        let mut buf = MemBuffer::new(req);
        llt::solve::solve_in_place(
            MatRef::from_column_major_slice(&self.l, n, n),
            MatMut::from_column_major_slice_mut(&mut self.inv, n, n),
            Par::Seq,
            MemStack::new(&mut buf),
        );
        for j in 0..n {
            for i in j + 1..n {
                let m = 0.5 * (self.inv[j * n + i] + self.inv[i * n + j]);
                self.inv[j * n + i] = m;
                self.inv[i * n + j] = m;
            }
        }
        Ok(())
    }

    /// `x = A^-1 b`: the columns of the inverse scaled by b and summed in column order.
    pub fn solve(&self, b: &[f64], x: &mut [f64]) {
        let n = self.n;
        x.fill(0.0);
        for (col, &bj) in self.inv.chunks_exact(n.max(1)).zip(b) {
            for (xi, &c) in x.iter_mut().zip(col) {
                *xi += c * bj;
            }
        }
    }
}
