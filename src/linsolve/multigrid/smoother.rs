//! Chebyshev polynomial smoother on D^-1 A: x <- x + p(D^-1 A) D^-1 (b - A x), with p the
//! Chebyshev polynomial of the chosen degree for the interval [lambda_max / RATIO, lambda_max],
//! lambda_max the Gershgorin bound of D^-1 A (an upper bound: the smoother converges in the A
//! norm). The operator p(D^-1 A) D^-1 is symmetric positive definite, so the same smoothing
//! before and after the coarse correction makes the V-cycle symmetric; every pass is per row.

use crate::linsolve::{RowProducts, SparseRows};
use rayon::prelude::*;

/// Rows per task.
const CHUNK: usize = 512;
/// The smoother damps the part of the spectrum of D^-1 A above lambda_max / RATIO.
const RATIO: f64 = 30.0;

/// The smoother of one level.
#[derive(Debug, Clone, Default)]
pub struct Chebyshev {
    pub inv_diag: Vec<f64>,
    pub lambda_max: f64,
    pub degree: usize,
    res: Vec<f64>,
    d: Vec<f64>,
    d2: Vec<f64>,
}

impl Chebyshev {
    /// Set up for `a` with diagonal `diag` (checked positive by the caller).
    pub fn setup(&mut self, a: &impl SparseRows, diag: &[f64], degree: usize) {
        self.degree = degree.max(1);
        self.inv_diag.clear();
        self.inv_diag.extend(diag.iter().map(|d| 1.0 / d));
        let inv = &self.inv_diag;
        self.lambda_max = (0..a.n())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| {
                let s: f64 = a.row(i).into_iter().map(|(_, v)| v.abs()).sum();
                s * inv[i]
            })
            .reduce(|| 0.0, f64::max);
        for v in [&mut self.res, &mut self.d, &mut self.d2] {
            v.clear();
            v.resize(a.n(), 0.0);
        }
    }

    /// `x <- x + p(D^-1 A) D^-1 (b - A x)`; with `zero` the incoming x is taken as zero (and
    /// need not be initialised).
    pub fn smooth(&mut self, a: &impl RowProducts, b: &[f64], x: &mut [f64], zero: bool) {
        let hi = self.lambda_max;
        let lo = hi / RATIO;
        let theta = 0.5 * (hi + lo);
        let delta = 0.5 * (hi - lo);
        let sigma = theta / delta;
        let mut rho = 1.0 / sigma;
        let inv = &self.inv_diag;
        if self.degree == 1 {
            self.step(a, b, x, zero, 1.0 / theta);
            return;
        }
        // res = D^-1 (b - A x), d = res / theta (times the reciprocal: no division a row)
        let inv_theta = 1.0 / theta;
        {
            let xr = &*x;
            self.res
                .par_chunks_mut(CHUNK)
                .zip(self.d.par_chunks_mut(CHUNK))
                .zip(b.par_chunks(CHUNK).zip(inv.par_chunks(CHUNK)))
                .enumerate()
                .for_each(|(blk, ((rc, dc), (bc, ic)))| {
                    if !zero {
                        a.rows_dot(blk * CHUNK, xr, rc);
                    }
                    for (((r, d), &bi), &ii) in rc.iter_mut().zip(dc).zip(bc).zip(ic) {
                        let ri = if zero { bi } else { bi - *r };
                        *r = ii * ri;
                        *d = *r * inv_theta;
                    }
                });
        }
        let mut set = zero;
        for _ in 1..self.degree {
            let rho_new = 1.0 / (2.0 * sigma - rho);
            let c1 = rho_new * rho;
            let c2 = 2.0 * rho_new / delta;
            rho = rho_new;
            let d = &self.d;
            x.par_chunks_mut(CHUNK)
                .zip(self.res.par_chunks_mut(CHUNK))
                .zip(self.d2.par_chunks_mut(CHUNK))
                .enumerate()
                .for_each(|(blk, ((xc, rc), d2c))| {
                    // A d into d2 first, then d2 is overwritten row by row
                    a.rows_dot(blk * CHUNK, d, d2c);
                    for k in 0..xc.len() {
                        let i = blk * CHUNK + k;
                        let ad = d2c[k];
                        xc[k] = if set { d[i] } else { xc[k] + d[i] };
                        rc[k] -= inv[i] * ad;
                        d2c[k] = c1 * d[i] + c2 * rc[k];
                    }
                });
            std::mem::swap(&mut self.d, &mut self.d2);
            set = false;
        }
        x.par_chunks_mut(CHUNK)
            .zip(self.d.par_chunks(CHUNK))
            .for_each(|(xc, dc)| {
                for (xk, &dk) in xc.iter_mut().zip(dc) {
                    *xk = if set { dk } else { *xk + dk };
                }
            });
    }

    /// The smoothing of degree 1, one damped Jacobi step: `x <- x + D^-1 (b - A x) / theta`,
    /// `inv_theta` = 1 / theta (the general recurrence's first step and last update in one
    /// pass, the same bits).
    fn step(&mut self, a: &impl RowProducts, b: &[f64], x: &mut [f64], zero: bool, inv_theta: f64) {
        let inv = &self.inv_diag;
        if zero {
            x.par_chunks_mut(CHUNK)
                .zip(b.par_chunks(CHUNK).zip(inv.par_chunks(CHUNK)))
                .for_each(|(xc, (bc, ic))| {
                    for ((xk, &bi), &ii) in xc.iter_mut().zip(bc).zip(ic) {
                        *xk = ii * bi * inv_theta;
                    }
                });
            return;
        }
        // A x first (every task reads x beyond its rows), then the update
        {
            let xr = &*x;
            self.res
                .par_chunks_mut(CHUNK)
                .enumerate()
                .for_each(|(blk, rc)| a.rows_dot(blk * CHUNK, xr, rc));
        }
        x.par_chunks_mut(CHUNK)
            .zip(self.res.par_chunks(CHUNK))
            .zip(b.par_chunks(CHUNK).zip(inv.par_chunks(CHUNK)))
            .for_each(|((xc, rc), (bc, ic))| {
                for (((xk, &ax), &bi), &ii) in xc.iter_mut().zip(rc).zip(bc).zip(ic) {
                    *xk += ii * (bi - ax) * inv_theta;
                }
            });
    }
}
