//! Jacobi-preconditioned conjugate gradient, warm-started (method.md section 5, step 6).

use super::reduce::det_dot;
use super::{CsrMatrix, SolveReport, SolverError};
use crate::method::SolverParams;
use rayon::prelude::*;

#[derive(Debug, Clone, Default)]
pub struct CgWork {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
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
    for v in [&mut w.r, &mut w.z, &mut w.p, &mut w.q] {
        v.clear();
        v.resize(n, 0.0);
    }
    let b_norm = det_dot(b, b).sqrt();
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(SolveReport::default());
    }
    // r = b - A x
    a.mul(x, &mut w.q);
    w.r.par_iter_mut()
        .zip(b.par_iter().zip(w.q.par_iter()))
        .for_each(|(r, (b, q))| *r = b - q);
    let tol = params.tolerance * b_norm;
    let mut r_norm = det_dot(&w.r, &w.r).sqrt();
    if r_norm <= tol {
        return Ok(SolveReport {
            iterations: 0,
            residual: r_norm / b_norm,
        });
    }
    precondition(&w.inv_diag, &w.r, &mut w.z);
    w.p.copy_from_slice(&w.z);
    let mut rz = det_dot(&w.r, &w.z);
    for it in 1..=params.max_iterations {
        a.mul(&w.p, &mut w.q);
        let pq = det_dot(&w.p, &w.q);
        if pq <= 0.0 || !pq.is_finite() {
            return Err(SolverError::NotPositiveDefinite(format!("p.Ap = {pq:e}")));
        }
        let alpha = rz / pq;
        x.par_iter_mut()
            .zip(w.p.par_iter())
            .for_each(|(x, p)| *x += alpha * p);
        w.r.par_iter_mut()
            .zip(w.q.par_iter())
            .for_each(|(r, q)| *r -= alpha * q);
        r_norm = det_dot(&w.r, &w.r).sqrt();
        if !r_norm.is_finite() {
            return Err(SolverError::NonFinite);
        }
        if r_norm <= tol {
            return Ok(SolveReport {
                iterations: it,
                residual: r_norm / b_norm,
            });
        }
        precondition(&w.inv_diag, &w.r, &mut w.z);
        let rz_new = det_dot(&w.r, &w.z);
        let beta = rz_new / rz;
        rz = rz_new;
        w.p.par_iter_mut()
            .zip(w.z.par_iter())
            .for_each(|(p, z)| *p = z + beta * *p);
    }
    Err(SolverError::NotConverged {
        iterations: params.max_iterations,
        residual: r_norm / b_norm,
        tolerance: params.tolerance,
    })
}

fn precondition(inv_diag: &[f64], r: &[f64], z: &mut [f64]) {
    z.par_iter_mut()
        .zip(r.par_iter().zip(inv_diag.par_iter()))
        .for_each(|(z, (r, d))| *z = r * d);
}
