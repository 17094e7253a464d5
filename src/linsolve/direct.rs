//! Direct sparse solve by Cholesky factorisation (faer): exact, for tests and small cases.

use super::{CsrMatrix, RowProducts, SolveReport, SolverError, det_dot};
use faer::Side;
use faer::prelude::*;
use faer::sparse::{SparseColMat, Triplet};

/// Solve `a x = b` exactly; `a` must be symmetric positive definite.
pub fn cholesky_solve(a: &CsrMatrix, b: &[f64], x: &mut [f64]) -> Result<SolveReport, SolverError> {
    let n = a.n;
    if n == 0 {
        return Ok(SolveReport::default());
    }
    let mut triplets = Vec::with_capacity(a.nnz());
    for i in 0..n {
        for p in a.row_start[i]..a.row_start[i + 1] {
            let j = a.col[p] as usize;
            if j <= i {
                // lower triangle of a symmetric matrix stored by rows = its upper by columns
                triplets.push(Triplet::new(i, j, f64::from(a.val[p])));
            }
        }
    }
    let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
        .map_err(|e| SolverError::NotPositiveDefinite(format!("{e:?}")))?;
    let llt = m
        .sp_cholesky(Side::Lower)
        .map_err(|e| SolverError::NotPositiveDefinite(format!("{e:?}")))?;
    let rhs = Col::<f64>::from_fn(n, |i| b[i]);
    let sol = llt.solve(&rhs);
    for i in 0..n {
        x[i] = sol[i];
        if !x[i].is_finite() {
            return Err(SolverError::NonFinite);
        }
    }
    // report the true residual
    let mut ax = vec![0.0; n];
    a.mul(x, &mut ax);
    let r: Vec<f64> = (0..n).map(|i| b[i] - ax[i]).collect();
    let b_norm = det_dot(b, b).sqrt();
    Ok(SolveReport {
        iterations: 1,
        residual: if b_norm > 0.0 {
            det_dot(&r, &r).sqrt() / b_norm
        } else {
            0.0
        },
    })
}
