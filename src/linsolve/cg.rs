//! Jacobi-preconditioned conjugate gradient, warm-started (method.md section 5, step 6).
//!
//! Each iteration is three fused passes over fixed blocks (product and p.Ap; updates of x and r
//! with r.r and r.z; the new direction), each block's partial sums added in block order, so the
//! result is the same for any number of threads.

use super::reduce::BLOCK;
use super::{CsrMatrix, SolveReport, SolverError};
use crate::method::SolverParams;
use rayon::prelude::*;

#[derive(Debug, Clone, Default)]
pub struct CgWork {
    r: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
    partial: Vec<(f64, f64)>,
}

/// Sum per-block pairs in block order.
fn total(partial: &[(f64, f64)]) -> (f64, f64) {
    partial
        .iter()
        .fold((0.0, 0.0), |(a, b), &(x, y)| (a + x, b + y))
}

/// Solve the symmetric positive definite system `a x = b`; `x` is the initial guess.
pub fn conjugate_gradient(
    a: &CsrMatrix,
    b: &[f64],
    x: &mut [f64],
    params: &SolverParams,
    w: &mut CgWork,
) -> Result<SolveReport, SolverError> {
    let n = a.n;
    if n == 0 {
        return Ok(SolveReport::default());
    }
    a.diagonal(&mut w.inv_diag);
    for d in w.inv_diag.iter_mut() {
        if *d <= 0.0 || !d.is_finite() {
            return Err(SolverError::NotPositiveDefinite(format!(
                "diagonal entry {d}"
            )));
        }
        *d = 1.0 / *d;
    }
    for v in [&mut w.r, &mut w.p, &mut w.q] {
        v.clear();
        v.resize(n, 0.0);
    }
    // r = b - A x, z = M^-1 r, p = z; partial sums (b.b, r.z) and then r.r
    {
        let (r, p, inv) = (&mut w.r, &mut w.p, &w.inv_diag);
        r.par_chunks_mut(BLOCK)
            .zip(p.par_chunks_mut(BLOCK))
            .enumerate()
            .map(|(blk, (rc, pc))| {
                let lo = blk * BLOCK;
                let (mut bb, mut rz) = (0.0, 0.0);
                for k in 0..rc.len() {
                    let i = lo + k;
                    let ri = b[i] - a.row_dot(i, x);
                    rc[k] = ri;
                    pc[k] = ri * inv[i];
                    bb += b[i] * b[i];
                    rz += ri * pc[k];
                }
                (bb, rz)
            })
            .collect_into_vec(&mut w.partial);
    }
    let (bb, mut rz) = total(&w.partial);
    let b_norm = bb.sqrt();
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(SolveReport::default());
    }
    let tol = params.tolerance * b_norm;
    let mut r_norm = w.r.iter().map(|v| v * v).sum::<f64>().sqrt();
    if r_norm <= tol {
        return Ok(SolveReport {
            iterations: 0,
            residual: r_norm / b_norm,
        });
    }
    for it in 1..=params.max_iterations {
        // q = A p, p.q
        {
            let p = &w.p;
            w.q.par_chunks_mut(BLOCK)
                .enumerate()
                .map(|(blk, qc)| {
                    let lo = blk * BLOCK;
                    let mut pq = 0.0;
                    for (k, qk) in qc.iter_mut().enumerate() {
                        let i = lo + k;
                        *qk = a.row_dot(i, p);
                        pq += p[i] * *qk;
                    }
                    (pq, 0.0)
                })
                .collect_into_vec(&mut w.partial);
        }
        let pq = total(&w.partial).0;
        if pq <= 0.0 || !pq.is_finite() {
            return Err(SolverError::NotPositiveDefinite(format!("p.Ap = {pq:e}")));
        }
        let alpha = rz / pq;
        // x += alpha p, r -= alpha q; r.r and r.z with z = M^-1 r
        {
            let (p, q, inv) = (&w.p, &w.q, &w.inv_diag);
            x.par_chunks_mut(BLOCK)
                .zip(w.r.par_chunks_mut(BLOCK))
                .enumerate()
                .map(|(blk, (xc, rc))| {
                    let lo = blk * BLOCK;
                    let (mut rr, mut rz) = (0.0, 0.0);
                    for k in 0..xc.len() {
                        let i = lo + k;
                        xc[k] += alpha * p[i];
                        rc[k] -= alpha * q[i];
                        rr += rc[k] * rc[k];
                        rz += rc[k] * rc[k] * inv[i];
                    }
                    (rr, rz)
                })
                .collect_into_vec(&mut w.partial);
        }
        let (rr, rz_new) = total(&w.partial);
        r_norm = rr.sqrt();
        if !r_norm.is_finite() {
            return Err(SolverError::NonFinite);
        }
        if r_norm <= tol {
            return Ok(SolveReport {
                iterations: it,
                residual: r_norm / b_norm,
            });
        }
        let beta = rz_new / rz;
        rz = rz_new;
        {
            let (r, inv) = (&w.r, &w.inv_diag);
            w.p.par_chunks_mut(BLOCK).enumerate().for_each(|(blk, pc)| {
                let lo = blk * BLOCK;
                for (k, pk) in pc.iter_mut().enumerate() {
                    let i = lo + k;
                    *pk = r[i] * inv[i] + beta * *pk;
                }
            });
        }
    }
    Err(SolverError::NotConverged {
        iterations: params.max_iterations,
        residual: r_norm / b_norm,
        tolerance: params.tolerance,
    })
}
