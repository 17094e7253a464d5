//! Chebyshev polynomial smoother on D^-1 A: x <- x + p(D^-1 A) D^-1 (b - A x), with p the
//! Chebyshev polynomial of the chosen degree for the interval [lambda_max / RATIO, lambda_max],
//! lambda_max the Gershgorin bound of D^-1 A (an upper bound: the smoother converges in the A
//! norm). The operator p(D^-1 A) D^-1 is symmetric positive definite, so the same smoothing
//! before and after the coarse correction makes the V-cycle symmetric; every pass is per row.

use crate::linsolve::reduce::{BLOCK, block_dot, total};
use crate::linsolve::{RowProducts, SparseRows};
use crate::pieces;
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
        diag.par_iter()
            .with_min_len(CHUNK)
            .map(|d| 1.0 / d)
            .collect_into_vec(&mut self.inv_diag);
        // the Gershgorin bound: the rows' sums of |a_ij| (in `res` until the vectors are
        // sized) over their diagonals
        a.abs_row_sums(&mut self.res);
        self.lambda_max = self
            .res
            .par_iter()
            .zip(&self.inv_diag)
            .with_min_len(CHUNK)
            .map(|(s, inv)| s * inv)
            .reduce(|| 0.0, f64::max);
        for v in [&mut self.res, &mut self.d, &mut self.d2] {
            v.clear();
            v.resize(a.n(), 0.0);
        }
    }

    /// The centre and half-width of the damped interval.
    fn interval(&self) -> (f64, f64) {
        let hi = self.lambda_max;
        let lo = hi / RATIO;
        (0.5 * (hi + lo), 0.5 * (hi - lo))
    }

    /// Where the smoothing from zero is one pointwise step, x = D^-1 b / theta (degree 1):
    /// `Some(1 / theta)`, so that the pass that makes b can make x too
    /// ([`Chebyshev::smoothed_from_zero`], the same bits as [`Chebyshev::smooth`] from zero).
    pub fn pointwise_from_zero(&self) -> Option<f64> {
        (self.degree == 1).then(|| 1.0 / self.interval().0)
    }

    /// The rows `lo..` of the pointwise smoothing from zero that `xc` holds, of the right-hand
    /// side's rows `bc`, with `inv_theta` from [`Chebyshev::pointwise_from_zero`].
    #[inline(always)]
    pub fn smoothed_from_zero(&self, lo: usize, bc: &[f64], xc: &mut [f64], inv_theta: f64) {
        for ((xk, &bi), &ii) in xc.iter_mut().zip(bc).zip(&self.inv_diag[lo..]) {
            *xk = ii * bi * inv_theta;
        }
    }

    /// `x <- x + p(D^-1 A) D^-1 (b - A x)`; with `zero` the incoming x is taken as zero (and
    /// need not be initialised).
    pub fn smooth(&mut self, a: &impl RowProducts, b: &[f64], x: &mut [f64], zero: bool) {
        self.smooth_with(a, b, x, zero, None);
    }

    /// [`Chebyshev::smooth`] from the incoming x; with `partial`, returns b.x (the new x) as
    /// [`blocks_dot`](crate::linsolve::reduce::blocks_dot) forms it, its per-block sums in
    /// `partial`: the last pass sums it.
    pub fn smooth_summing(
        &mut self,
        a: &impl RowProducts,
        b: &[f64],
        x: &mut [f64],
        mut partial: Option<&mut Vec<f64>>,
    ) -> Option<f64> {
        self.smooth_with(a, b, x, false, partial.as_deref_mut());
        partial.map(|p| total(p))
    }

    fn smooth_with(
        &mut self,
        a: &impl RowProducts,
        b: &[f64],
        x: &mut [f64],
        zero: bool,
        partial: Option<&mut Vec<f64>>,
    ) {
        let (theta, delta) = self.interval();
        let sigma = theta / delta;
        let mut rho = 1.0 / sigma;
        let inv = &self.inv_diag;
        if self.degree == 1 {
            self.step(a, b, x, zero, 1.0 / theta, partial);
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
                .with_max_len(pieces::chunks(CHUNK))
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
                .with_max_len(pieces::chunks(CHUNK))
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
        let d = &self.d;
        last_pass(x, b, partial, |lo, xc| {
            for (xk, &dk) in xc.iter_mut().zip(&d[lo..]) {
                *xk = if set { dk } else { *xk + dk };
            }
        });
    }

    /// The smoothing of degree 1, one damped Jacobi step: `x <- x + D^-1 (b - A x) / theta`,
    /// `inv_theta` = 1 / theta (the general recurrence's first step and last update in one
    /// pass, the same bits).
    fn step(
        &mut self,
        a: &impl RowProducts,
        b: &[f64],
        x: &mut [f64],
        zero: bool,
        inv_theta: f64,
        partial: Option<&mut Vec<f64>>,
    ) {
        let inv = &self.inv_diag;
        if zero {
            let this = &*self;
            last_pass(x, b, partial, |lo, xc| {
                this.smoothed_from_zero(lo, &b[lo..], xc, inv_theta)
            });
            return;
        }
        // A x first (every task reads x beyond its rows), then the update
        {
            let xr = &*x;
            self.res
                .par_chunks_mut(CHUNK)
                .enumerate()
                .with_max_len(pieces::chunks(CHUNK))
                .for_each(|(blk, rc)| a.rows_dot(blk * CHUNK, xr, rc));
        }
        let ax = &self.res;
        last_pass(x, b, partial, |lo, xc| {
            for (((xk, &ax), &bi), &ii) in
                xc.iter_mut().zip(&ax[lo..]).zip(&b[lo..]).zip(&inv[lo..])
            {
                *xk += ii * (bi - ax) * inv_theta;
            }
        });
    }
}

/// `rows(lo, xc)` updates the rows `lo..` of x that `xc` holds, for every chunk in parallel;
/// with `partial`, also the per-block sums of b.x (the new x) as
/// [`blocks_dot`](crate::linsolve::reduce::blocks_dot) forms them.
fn last_pass(
    x: &mut [f64],
    b: &[f64],
    partial: Option<&mut Vec<f64>>,
    rows: impl Fn(usize, &mut [f64]) + Sync,
) {
    match partial {
        None => x
            .par_chunks_mut(CHUNK)
            .enumerate()
            .with_max_len(pieces::chunks(CHUNK))
            .for_each(|(blk, xc)| rows(blk * CHUNK, xc)),
        Some(partial) => x
            .par_chunks_mut(BLOCK)
            .enumerate()
            .with_max_len(pieces::chunks(BLOCK))
            .map(|(blk, xc)| {
                let lo = blk * BLOCK;
                rows(lo, xc);
                block_dot(&b[lo..lo + xc.len()], xc)
            })
            .collect_into_vec(partial),
    }
}
