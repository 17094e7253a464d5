//! The matrix of a solve in sliced ELLPACK form (SELL-4) for its products with vectors: the
//! rows in slices of four, each slice padded to its longest row and stored entry by entry
//! across its four rows, so one pass multiplies four rows at once (four independent sums, and
//! with AVX2 one gather of the four x entries). Each row is summed in column order from zero,
//! its padding (zeros) last: the sums of the CSR product, to the last bit.
//!
//! Built once for each matrix (O(nnz)); a solve multiplies by it some 80 times.

use super::CsrMatrix;
use rayon::prelude::*;

/// Rows per slice.
const SLICE: usize = 4;
/// Rows per parallel task of the products (a whole number of slices).
const BLOCK: usize = 1024;

/// A matrix's rows as products: `out[k]` = row `first + k` times x.
pub trait RowProducts: Sync {
    /// Number of rows.
    fn rows(&self) -> usize;

    /// `out[k]` = row `first + k` times x for the rows `out` covers; `first` a multiple of
    /// [`SLICE`] (a task's block, serial).
    fn rows_dot(&self, first: usize, x: &[f64], out: &mut [f64]);

    /// `y = A x`
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        y.par_chunks_mut(BLOCK)
            .enumerate()
            .for_each(|(blk, yc)| self.rows_dot(blk * BLOCK, x, yc));
    }

    /// `r = b - A x`
    fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        r.par_chunks_mut(BLOCK).enumerate().for_each(|(blk, rc)| {
            self.rows_dot(blk * BLOCK, x, rc);
            for (ri, bi) in rc.iter_mut().zip(&b[blk * BLOCK..]) {
                *ri = bi - *ri;
            }
        });
    }
}

impl RowProducts for CsrMatrix {
    fn rows(&self) -> usize {
        self.n
    }

    fn rows_dot(&self, first: usize, x: &[f64], out: &mut [f64]) {
        CsrMatrix::rows_dot(self, first, x, out);
    }
}

/// A CSR matrix in slices of [`SLICE`] rows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlicedMatrix {
    n: usize,
    /// Slice s holds entries `slice_start[s]..slice_start[s + 1]`, `SLICE` per pass.
    slice_start: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
    /// One more than the largest column (0 if none): the least length of x.
    ncols: usize,
}

impl From<&CsrMatrix> for SlicedMatrix {
    fn from(a: &CsrMatrix) -> Self {
        let mut s = SlicedMatrix::default();
        s.assign(a);
        s
    }
}

impl SlicedMatrix {
    /// Become `a` in slices (the buffers reused). A padding entry is a zero in a column the
    /// slice already reads (the row's last, or the slice's first), so it adds only zero.
    pub fn assign(&mut self, a: &CsrMatrix) {
        self.n = a.n;
        let slices = a.n.div_ceil(SLICE);
        // each slice's entries (its longest row, SLICE times), then their offsets
        self.slice_start.resize(slices + 1, 0);
        self.slice_start[0] = 0;
        self.slice_start[1..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(s, w)| {
                let (first, last) = (s * SLICE, (s * SLICE + SLICE).min(a.n));
                *w = SLICE * (first..last).map(|i| a.row_len(i)).max().unwrap_or(0);
            });
        for s in 0..slices {
            self.slice_start[s + 1] += self.slice_start[s];
        }
        let total = self.slice_start[slices];
        self.col.resize(total, 0);
        self.val.resize(total, 0.0);
        fill_slices(a, &self.slice_start, 0, &mut self.col, &mut self.val);
        self.ncols = a.col.par_iter().max().map_or(0, |&c| c as usize + 1);
    }
}

/// Write the slices `first..` that `bounds` delimits (`bounds[0]` where `col` and `val`
/// begin) of `a`, halving the work down to blocks of [`BLOCK`] rows.
fn fill_slices(a: &CsrMatrix, bounds: &[usize], first: usize, col: &mut [u32], val: &mut [f64]) {
    let slices = bounds.len() - 1;
    if slices > BLOCK / SLICE {
        let mid = slices / 2;
        let split = bounds[mid] - bounds[0];
        let (c0, c1) = col.split_at_mut(split);
        let (v0, v1) = val.split_at_mut(split);
        rayon::join(
            || fill_slices(a, &bounds[..=mid], first, c0, v0),
            || fill_slices(a, &bounds[mid..], first + mid, c1, v1),
        );
        return;
    }
    let mut q = 0;
    for (s, w) in bounds.windows(2).enumerate() {
        let top = (first + s) * SLICE;
        let end = (top + SLICE).min(a.n);
        let width = (w[1] - w[0]) / SLICE;
        let len = |i: usize| a.row_len(i);
        let any = (top..end)
            .find(|&i| len(i) > 0)
            .map_or(0, |i| a.col[a.row_start[i]]);
        for k in 0..width {
            for i in top..top + SLICE {
                let (c, v) = if i < end && k < len(i) {
                    let e = a.row_start[i] + k;
                    (a.col[e], a.val[e])
                } else if i < end && len(i) > 0 {
                    (a.col[a.row_start[i + 1] - 1], 0.0)
                } else {
                    (any, 0.0)
                };
                col[q] = c;
                val[q] = v;
                q += 1;
            }
        }
    }
}

impl RowProducts for SlicedMatrix {
    fn rows(&self) -> usize {
        self.n
    }

    #[inline]
    fn rows_dot(&self, first: usize, x: &[f64], out: &mut [f64]) {
        assert!(
            first.is_multiple_of(SLICE) && x.len() >= self.ncols,
            "a product starts at a slice, with an x as long as the columns"
        );
        let s0 = first / SLICE;
        let s1 = (first + out.len()).div_ceil(SLICE);
        slices_dot(&self.slice_start[s0..=s1], &self.col, &self.val, x, out);
    }
}

/// The slices whose entries `bounds` delimit, times x, into `out` (the rows of those slices,
/// the last perhaps cut short). Every column is below `x.len()` (checked by the caller).
fn slices_dot(bounds: &[usize], col: &[u32], val: &[f64], x: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") && x.len() <= i32::MAX as usize {
        // SAFETY: AVX2 is present; every column indexes x (the caller checked x against
        // the largest column) and fits an i32; slices hold whole passes of SLICE entries.
        unsafe { slices_dot_avx2(bounds, col, val, x, out) };
        return;
    }
    slices_dot_scalar(bounds, col, val, x, out);
}

/// [`slices_dot`] without SIMD (four independent sums a pass).
fn slices_dot_scalar(bounds: &[usize], col: &[u32], val: &[f64], x: &[f64], out: &mut [f64]) {
    for (s, o) in bounds.windows(2).zip(out.chunks_mut(SLICE)) {
        let mut sum = [0.0f64; SLICE];
        for (c, v) in col[s[0]..s[1]]
            .chunks_exact(SLICE)
            .zip(val[s[0]..s[1]].chunks_exact(SLICE))
        {
            for r in 0..SLICE {
                sum[r] += v[r] * x[c[r] as usize];
            }
        }
        if let Ok(o) = <&mut [f64; SLICE]>::try_from(&mut *o) {
            // a fixed-size copy (a variable one calls memmove)
            *o = sum;
        } else {
            o.copy_from_slice(&sum[..o.len()]);
        }
    }
}

/// [`slices_dot`] with AVX2: one gather of the four x entries a pass, then a product and a
/// sum per lane (not fused: the bits of the scalar loop).
///
/// # Safety
/// The CPU has AVX2; every `col` entry of the slices is below `x.len()` <= `i32::MAX`; each
/// slice's entries are a whole number of passes of [`SLICE`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn slices_dot_avx2(bounds: &[usize], col: &[u32], val: &[f64], x: &[f64], out: &mut [f64]) {
    use std::arch::x86_64::*;
    for (s, o) in bounds.windows(2).zip(out.chunks_mut(SLICE)) {
        let (lo, hi) = (s[0], s[1]);
        assert!(hi <= col.len() && hi <= val.len() && (hi - lo).is_multiple_of(SLICE));
        let mut acc = _mm256_setzero_pd();
        let mut q = lo;
        while q < hi {
            // SAFETY: q..q + 4 lies within col and val (asserted); the columns index x
            let (v, xv) = unsafe {
                let idx = _mm_loadu_si128(col.as_ptr().add(q) as *const __m128i);
                let v = _mm256_loadu_pd(val.as_ptr().add(q));
                (v, _mm256_i32gather_pd::<8>(x.as_ptr(), idx))
            };
            acc = _mm256_add_pd(acc, _mm256_mul_pd(v, xv));
            q += SLICE;
        }
        if o.len() == SLICE {
            // SAFETY: o holds four f64
            unsafe { _mm256_storeu_pd(o.as_mut_ptr(), acc) };
        } else {
            let mut sum = [0.0f64; SLICE];
            // SAFETY: sum holds four f64
            unsafe { _mm256_storeu_pd(sum.as_mut_ptr(), acc) };
            o.copy_from_slice(&sum[..o.len()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A random matrix of `n` rows of 0 to 20 entries in `ncols` columns.
    fn random(n: usize, ncols: usize, seed: u64) -> CsrMatrix {
        let mut a = CsrMatrix {
            n,
            row_start: vec![0],
            ..Default::default()
        };
        let mut seed = seed;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 33) as usize
        };
        for _ in 0..n {
            let len = next() % 21;
            let mut cols: Vec<u32> = (0..len).map(|_| (next() % ncols) as u32).collect();
            cols.sort_unstable();
            cols.dedup();
            for c in cols {
                a.col.push(c);
                a.val.push((next() % 1000) as f64 / 7.0 - 70.0);
            }
            a.row_start.push(a.col.len());
        }
        a
    }

    #[test]
    fn slices_and_csr_row_pairs_give_the_bits_of_one_row_at_a_time() {
        // square and rectangular, row counts not a multiple of the slice nor of the block,
        // pairs of rows of unequal length
        for (n, ncols) in [
            (2 * BLOCK + 37, 2 * BLOCK + 37),
            (3001, 700),
            (3, 5),
            (0, 4),
        ] {
            let a = random(n, ncols, 12345 + n as u64);
            let s = SlicedMatrix::from(&a);
            let x: Vec<f64> = (0..ncols).map(|i| (i as f64 * 0.37).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
            let (mut y, mut r) = (vec![0.0; n], vec![0.0; n]);
            let (mut yc, mut rc) = (vec![0.0; n], vec![0.0; n]);
            s.mul(&x, &mut y);
            s.residual(&b, &x, &mut r);
            a.mul(&x, &mut yc);
            a.residual(&b, &x, &mut rc);
            for i in 0..n {
                let d = a.row_dot(i, &x);
                // CSR's rows in pairs: exactly one row at a time
                assert_eq!(yc[i].to_bits(), d.to_bits(), "csr row {i}");
                assert_eq!(rc[i].to_bits(), (b[i] - d).to_bits(), "csr row {i}");
                // equal (a padding zero may only turn a -0 sum into +0)
                assert!(
                    y[i] == d && (y[i].to_bits() == d.to_bits() || d == 0.0),
                    "row {i}"
                );
                assert_eq!(r[i].to_bits(), (b[i] - d).to_bits(), "row {i}");
            }
            // the portable loop too (the products above take AVX2 where the CPU has it)
            let mut ys = vec![0.0; n];
            slices_dot_scalar(&s.slice_start, &s.col, &s.val, &x, &mut ys);
            assert!(ys.iter().zip(&y).all(|(u, v)| u.to_bits() == v.to_bits()));
        }
    }
}
