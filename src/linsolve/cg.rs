//! Preconditioned conjugate gradient, warm-started (method.md section 5, step 6).
//!
//! Every vector pass runs over fixed blocks and each block's partial sums are added in block
//! order, so the result is the same for any number of threads. The preconditioner is a
//! [`Preconditioner`]: Jacobi (the diagonal) or an algebraic-multigrid cycle.

use super::reduce::{BLOCK, block_dot, blocks_dot, total};
use super::{RowProducts, SolveReport, SolverError, SparseRows};
use crate::method::SolverParams;
use crate::pieces;
use rayon::prelude::*;

/// z = M^-1 r for a symmetric positive definite M close to the matrix.
pub trait Preconditioner {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) -> Result<(), SolverError>;

    /// [`Preconditioner::apply`], returning r.z as [`blocks_dot`] forms it (its per-block sums
    /// in `partial`): a preconditioner whose last pass can sum it on the way overrides this.
    fn apply_dot(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        partial: &mut Vec<f64>,
    ) -> Result<f64, SolverError> {
        self.apply(r, z)?;
        Ok(blocks_dot(r, z, partial))
    }

    /// Where the preconditioner's first pass is pointwise, z_i = (d_i r_i) t: `Some((d, t))`,
    /// so that the pass that makes r can make z too and [`Preconditioner::apply_dot_from`] go
    /// on from there (the same bits).
    fn pointwise_start(&self) -> Option<(&[f64], f64)> {
        None
    }

    /// [`Preconditioner::apply_dot`] with z holding the pointwise start already (where there
    /// is one; otherwise z is made from r as by `apply_dot`).
    fn apply_dot_from(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        partial: &mut Vec<f64>,
    ) -> Result<f64, SolverError> {
        self.apply_dot(r, z, partial)
    }
}

/// The inverse of the matrix diagonal.
#[derive(Debug, Clone, Default)]
pub struct Jacobi {
    inv_diag: Vec<f64>,
}

impl Jacobi {
    /// Set up for matrix `a`; fails where a diagonal entry is not positive.
    pub fn setup(&mut self, a: &impl SparseRows) -> Result<(), SolverError> {
        a.diagonal(&mut self.inv_diag);
        for d in self.inv_diag.iter_mut() {
            if *d <= 0.0 || !d.is_finite() {
                return Err(SolverError::NotPositiveDefinite(format!(
                    "diagonal entry {d}"
                )));
            }
            *d = 1.0 / *d;
        }
        Ok(())
    }

    /// z = D^-1 r over one block starting at row `lo`.
    fn block(&self, r: &[f64], zc: &mut [f64], lo: usize) {
        for (k, zk) in zc.iter_mut().enumerate() {
            *zk = r[lo + k] * self.inv_diag[lo + k];
        }
    }
}

impl Preconditioner for Jacobi {
    fn apply(&mut self, r: &[f64], z: &mut [f64]) -> Result<(), SolverError> {
        z.par_chunks_mut(BLOCK)
            .enumerate()
            .with_max_len(pieces::chunks(BLOCK))
            .for_each(|(blk, zc)| self.block(r, zc, blk * BLOCK));
        Ok(())
    }

    fn apply_dot(
        &mut self,
        r: &[f64],
        z: &mut [f64],
        partial: &mut Vec<f64>,
    ) -> Result<f64, SolverError> {
        let this = &*self;
        z.par_chunks_mut(BLOCK)
            .enumerate()
            .with_max_len(pieces::chunks(BLOCK))
            .map(|(blk, zc)| {
                let lo = blk * BLOCK;
                this.block(r, zc, lo);
                block_dot(&r[lo..lo + zc.len()], zc)
            })
            .collect_into_vec(partial);
        Ok(total(partial))
    }
}

/// Reusable vectors of the iteration.
#[derive(Debug, Clone, Default)]
pub struct CgWork {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    partial: Vec<f64>,
}

/// Solve the symmetric positive definite system `a x = b` with preconditioner `m`; `x` is
/// the initial guess.
pub fn conjugate_gradient<A: RowProducts + ?Sized>(
    a: &A,
    b: &[f64],
    x: &mut [f64],
    params: &SolverParams,
    m: &mut dyn Preconditioner,
    w: &mut CgWork,
) -> Result<SolveReport, SolverError> {
    let n = a.rows();
    if n == 0 {
        return Ok(SolveReport::default());
    }
    for v in [&mut w.r, &mut w.z, &mut w.p, &mut w.q] {
        v.clear();
        v.resize(n, 0.0);
    }
    // r = b - A x; partial sums (b.b, r.r)
    a.residual(b, x, &mut w.r);
    let bb = blocks_dot(b, b, &mut w.partial);
    let b_norm = bb.sqrt();
    if b_norm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return Ok(SolveReport::default());
    }
    let tol = params.tolerance * b_norm;
    let mut r_norm = blocks_dot(&w.r, &w.r, &mut w.partial).sqrt();
    if !r_norm.is_finite() {
        return Err(SolverError::NonFinite);
    }
    if r_norm <= tol {
        return Ok(SolveReport {
            iterations: 0,
            residual: r_norm / b_norm,
        });
    }
    let mut rz = m.apply_dot(&w.r, &mut w.z, &mut w.partial)?;
    w.p.copy_from_slice(&w.z);
    for it in 1..=params.max_iterations {
        // q = A p, p.q
        {
            let p = &w.p;
            w.q.par_chunks_mut(BLOCK)
                .enumerate()
                .with_max_len(pieces::chunks(BLOCK))
                .map(|(blk, qc)| {
                    let lo = blk * BLOCK;
                    a.rows_dot(lo, p, qc);
                    let mut pq = 0.0;
                    for (qk, pk) in qc.iter().zip(&p[lo..]) {
                        pq += pk * qk;
                    }
                    pq
                })
                .collect_into_vec(&mut w.partial);
        }
        let pq = total(&w.partial);
        if pq <= 0.0 || !pq.is_finite() {
            return Err(SolverError::NotPositiveDefinite(format!("p.Ap = {pq:e}")));
        }
        let alpha = rz / pq;
        // x += alpha p, r -= alpha q; r.r; and the preconditioner's pointwise start from r
        let start = m.pointwise_start();
        let started = start.is_some();
        {
            let (p, q) = (&w.p, &w.q);
            x.par_chunks_mut(BLOCK)
                .zip(w.r.par_chunks_mut(BLOCK))
                .zip(p.par_chunks(BLOCK).zip(q.par_chunks(BLOCK)))
                .zip(w.z.par_chunks_mut(BLOCK))
                .enumerate()
                .with_max_len(pieces::chunks(BLOCK))
                .map(|(blk, (((xc, rc), (pc, qc)), zc))| {
                    let mut rr = 0.0;
                    for (((xk, rk), &pk), &qk) in xc.iter_mut().zip(rc.iter_mut()).zip(pc).zip(qc) {
                        *xk += alpha * pk;
                        *rk -= alpha * qk;
                        rr += *rk * *rk;
                    }
                    if let Some((d, t)) = start {
                        for ((zk, &rk), &dk) in zc.iter_mut().zip(rc.iter()).zip(&d[blk * BLOCK..])
                        {
                            *zk = dk * rk * t;
                        }
                    }
                    rr
                })
                .collect_into_vec(&mut w.partial);
        }
        r_norm = total(&w.partial).sqrt();
        if !r_norm.is_finite() {
            return Err(SolverError::NonFinite);
        }
        if r_norm <= tol {
            return Ok(SolveReport {
                iterations: it,
                residual: r_norm / b_norm,
            });
        }
        let rz_new = if started {
            m.apply_dot_from(&w.r, &mut w.z, &mut w.partial)?
        } else {
            m.apply_dot(&w.r, &mut w.z, &mut w.partial)?
        };
        let beta = rz_new / rz;
        rz = rz_new;
        {
            w.p.par_chunks_mut(BLOCK)
                .zip(w.z.par_chunks(BLOCK))
                .with_max_len(pieces::chunks(BLOCK))
                .for_each(|(pc, zc)| {
                    for (pk, &zk) in pc.iter_mut().zip(zc) {
                        *pk = zk + beta * *pk;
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
