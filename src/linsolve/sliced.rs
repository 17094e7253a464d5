//! The matrix of a solve in sliced ELLPACK form (SELL-4) for its products with vectors: the
//! rows in slices of four, each slice padded to its longest row and stored entry by entry
//! across its four rows, so one pass multiplies four rows at once (four independent sums, with
//! AVX2 in one vector). Each row is summed in column order from zero, its padding (zeros)
//! last: the sums of the CSR product, to the last bit, on every path.
//!
//! The pressure matrix is assembled straight into this form (its only form); each row's length
//! is kept, so the multigrid set-up reads its rows too ([`SparseRows`]). The multigrid's P, R
//! and coarse matrices are built into it as well.
//!
//! The entries are stored in single precision ([`Entry`]) and widened to double precision for
//! every product: the matrices are the largest arrays of a solve and their products are bound
//! by memory traffic, so 8 bytes an entry instead of 12 take a fifth off the 3D step.

use super::CsrMatrix;
use super::csr::{Entry, Row, SparseRows};
use crate::pieces;
use crate::rows::{CHUNK, RowBuilder, RowSink, Task, grow};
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
            .with_max_len(pieces::chunks(BLOCK))
            .for_each(|(blk, yc)| self.rows_dot(blk * BLOCK, x, yc));
    }

    /// `r = b - A x`
    fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        r.par_chunks_mut(BLOCK)
            .enumerate()
            .with_max_len(pieces::chunks(BLOCK))
            .for_each(|(blk, rc)| {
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

/// A sparse matrix in slices of [`SLICE`] rows.
#[derive(Debug, Clone, Default)]
pub struct SlicedMatrix {
    n: usize,
    /// Slice s holds entries `slice_start[s]..slice_start[s + 1]`, `SLICE` per pass.
    slice_start: Vec<usize>,
    /// Entries of each row (its padding not counted).
    row_len: Vec<u32>,
    col: Vec<u32>,
    val: Vec<Entry>,
    /// One more than the largest column (0 if none): the least length of x.
    ncols: usize,
    /// Scratch of [`SlicedMatrix::build_rows`]: each task's first entry in a round.
    offsets: Vec<usize>,
}

/// [`SlicedMatrix::build_rows`]'s sink: each round's tasks laid out in slices (a task's rows
/// are whole slices: [`CHUNK`] is a multiple of [`SLICE`]), written in parallel.
struct SliceSink<'a> {
    m: &'a mut SlicedMatrix,
    /// Entries (padding included) written so far.
    len: usize,
    offsets: Vec<usize>,
}

/// The padded size of a task's slices (each slice its longest row, `SLICE` times).
fn task_entries<S>(t: &Task<S, f64>) -> usize {
    t.count()
        .chunks(SLICE)
        .map(|c| SLICE * c.iter().max().copied().unwrap_or(0))
        .sum()
}

impl RowSink<f64> for SliceSink<'_> {
    fn begin(&mut self, n: usize) {
        let m = &mut *self.m;
        m.n = n;
        m.slice_start.resize(n.div_ceil(SLICE) + 1, 0);
        m.slice_start[0] = 0;
        m.row_len.resize(n, 0);
        m.ncols = 0;
        self.len = 0;
    }

    fn append<S: Sync>(&mut self, first: usize, runs: &[Task<S, f64>]) {
        const { assert!(CHUNK.is_multiple_of(SLICE)) };
        let m = &mut *self.m;
        self.offsets.clear();
        self.offsets.push(self.len);
        for t in runs {
            self.offsets
                .push(self.offsets.last().unwrap() + task_entries(t));
        }
        let end = *self.offsets.last().unwrap();
        let rows: usize = runs.iter().map(|t| t.count().len()).sum();
        if end > m.col.len() {
            grow(&mut m.col, end, first + rows, m.n, 0);
            grow(&mut m.val, end, first + rows, m.n, 0.0);
        }
        let s0 = first / SLICE;
        let slices = rows.div_ceil(SLICE);
        let ncols = lay_out(
            runs,
            &self.offsets,
            &mut m.slice_start[s0 + 1..s0 + 1 + slices],
            &mut m.row_len[first..first + rows],
            &mut m.col[self.len..end],
            &mut m.val[self.len..end],
        );
        m.ncols = m.ncols.max(ncols);
        self.len = end;
    }

    fn finish(&mut self) {
        self.m.col.truncate(self.len);
        self.m.val.truncate(self.len);
    }
}

/// Write the tasks' rows in slices (their first entries at `offsets`, one more for the end)
/// into `col` and `val`, the slices' end offsets into `ends` and the rows' lengths into
/// `row_len`, splitting the work in halves; returns one more than the largest column.
fn lay_out<S: Sync>(
    tasks: &[Task<S, f64>],
    offsets: &[usize],
    ends: &mut [usize],
    row_len: &mut [u32],
    col: &mut [u32],
    val: &mut [Entry],
) -> usize {
    if tasks.len() > 2 {
        let mid = tasks.len() / 2;
        let split = offsets[mid] - offsets[0];
        let rows: usize = tasks[..mid].iter().map(|t| t.count().len()).sum();
        let (e0, e1) = ends.split_at_mut(rows / SLICE);
        let (l0, l1) = row_len.split_at_mut(rows);
        let (c0, c1) = col.split_at_mut(split);
        let (v0, v1) = val.split_at_mut(split);
        let (a, b) = rayon::join(
            || lay_out(&tasks[..mid], &offsets[..=mid], e0, l0, c0, v0),
            || lay_out(&tasks[mid..], &offsets[mid..], e1, l1, c1, v1),
        );
        return a.max(b);
    }
    let mut ncols = 0;
    let (mut ends, mut row_len) = (ends, row_len);
    let mut q = 0;
    for (t, &first) in tasks.iter().zip(offsets) {
        let count = t.count();
        let (a, b) = (t.a(), t.b());
        ncols = ncols.max(a.iter().max().map_or(0, |&c| c as usize + 1));
        let (e, er) = ends.split_at_mut(count.len().div_ceil(SLICE));
        let (l, lr) = row_len.split_at_mut(count.len());
        let mut row_start = 0;
        let mut end = first;
        for (s, lens) in count.chunks(SLICE).enumerate() {
            let width = lens.iter().max().copied().unwrap_or(0);
            // each lane's entries in the task's buffers
            let mut lanes: [(&[u32], &[f64]); SLICE] = [(&[], &[]); SLICE];
            for (r, &len) in lens.iter().enumerate() {
                let e = row_start..row_start + len;
                lanes[r] = (&a[e.clone()], &b[e]);
                row_start += len;
                l[s * SLICE + r] = len as u32;
            }
            let n = SLICE * width;
            write_slice(
                &lanes[..lens.len()],
                width,
                |v| v as Entry,
                &mut col[q..q + n],
                &mut val[q..q + n],
            );
            q += n;
            end += n;
            e[s] = end;
        }
        (ends, row_len) = (er, lr);
    }
    ncols
}

impl From<&CsrMatrix> for SlicedMatrix {
    fn from(a: &CsrMatrix) -> Self {
        let mut s = SlicedMatrix::default();
        s.assign(a);
        s
    }
}

impl PartialEq for SlicedMatrix {
    /// The same matrix in the same layout (scratch not compared).
    fn eq(&self, o: &Self) -> bool {
        (
            self.n,
            &self.slice_start,
            &self.row_len,
            &self.col,
            &self.val,
            self.ncols,
        ) == (o.n, &o.slice_start, &o.row_len, &o.col, &o.val, o.ncols)
    }
}

impl SparseRows for SlicedMatrix {
    fn n(&self) -> usize {
        self.n
    }

    #[inline(always)]
    fn row(&self, i: usize) -> Row<'_> {
        let len = self.row_len[i] as usize;
        if len == 0 {
            // an empty row may sit in an empty slice past the last entry
            return Row::new(&[], &[], SLICE, 0);
        }
        let base = self.slice_start[i / SLICE] + i % SLICE;
        Row::new(&self.col[base..], &self.val[base..], SLICE, len)
    }

    /// The diagonal entries (a row's first entry in its own column, zero where none), the
    /// rows in parallel. A row's columns ascend, so its diagonal is its entry after those in
    /// lower columns: each slice's passes are counted four lanes at a time, with no branch (a
    /// search that stops at the diagonal mispredicts its exit in every row; on the plate's
    /// 72,500 unknowns, one thread, 540 against 676-767 us a call, BENCHMARKS.md stop 44). A
    /// row whose count does not land on its own column (none there) is searched.
    fn diagonal(&self, d: &mut Vec<f64>) {
        self.per_row_block(d, |first, dc| {
            for (k, out) in dc.chunks_mut(SLICE).enumerate() {
                let s = first / SLICE + k;
                let (lo, hi) = (self.slice_start[s], self.slice_start[s + 1]);
                let top = s * SLICE;
                let own: [u32; SLICE] = std::array::from_fn(|r| (top + r) as u32);
                let mut below = [0u32; SLICE];
                for pass in self.col[lo..hi].chunks_exact(SLICE) {
                    for r in 0..SLICE {
                        below[r] += u32::from(pass[r] < own[r]);
                    }
                }
                for (r, dk) in out.iter_mut().enumerate() {
                    let (e, i) = (below[r] as usize, top + r);
                    let q = lo + e * SLICE + r;
                    *dk = if e < self.row_len[i] as usize && self.col[q] as usize == i {
                        f64::from(self.val[q])
                    } else {
                        self.diagonal_entry(i)
                    };
                }
            }
        });
    }

    /// The sums of |a_ij|, a slice's rows together: a padding zero adds nothing to a sum that
    /// is not -0, so the sums have the bits of the rows' own.
    fn abs_row_sums(&self, s: &mut Vec<f64>) {
        self.per_row_block(s, |first, sc| {
            for (k, out) in sc.chunks_mut(SLICE).enumerate() {
                let s = first / SLICE + k;
                let (lo, hi) = (self.slice_start[s], self.slice_start[s + 1]);
                let mut sum = [0.0f64; SLICE];
                for pass in self.val[lo..hi].chunks_exact(SLICE) {
                    for (t, &v) in sum.iter_mut().zip(pass) {
                        *t += f64::from(v).abs();
                    }
                }
                out.copy_from_slice(&sum[..out.len()]);
            }
        });
    }
}

impl SlicedMatrix {
    /// One value a row into `out`: `rows(first, values)` fills the values of the rows from
    /// `first` on, blocks of [`BLOCK`] rows in parallel.
    fn per_row_block(&self, out: &mut Vec<f64>, rows: impl Fn(usize, &mut [f64]) + Sync) {
        out.clear();
        out.resize(self.n, 0.0);
        out.par_chunks_mut(BLOCK)
            .enumerate()
            .with_max_len(pieces::chunks(BLOCK))
            .for_each(|(blk, oc)| rows(blk * BLOCK, oc));
    }

    /// The slices' offsets for the rows' lengths `row_len` (`n` rows): each slice holds its
    /// longest row SLICE times; `col` and `val` sized to match (every slot is written by the
    /// caller: the entries, then [`pad_slice`]).
    fn size_slices(&mut self) {
        let slices = self.n.div_ceil(SLICE);
        let (n, row_len) = (self.n, &self.row_len);
        self.slice_start.clear();
        self.slice_start.resize(slices + 1, 0);
        self.slice_start[1..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(s, w)| {
                let lens = &row_len[s * SLICE..(s * SLICE + SLICE).min(n)];
                *w = SLICE * lens.iter().max().copied().unwrap_or(0) as usize;
            });
        for s in 0..slices {
            self.slice_start[s + 1] += self.slice_start[s];
        }
        let total = self.slice_start[slices];
        self.col.resize(total, 0);
        self.val.resize(total, 0.0);
    }
}

impl SlicedMatrix {
    /// Number of entries (padding not counted).
    pub fn nnz(&self) -> usize {
        self.row_len.iter().map(|&l| l as usize).sum()
    }

    /// Build rows `0..n` straight into slices: `fill(state, i, cols, vals)` appends row i's
    /// entries (ascending columns), as [`RowBuilder::build_with`] takes them. The same
    /// matrix, to the bit, as building it in CSR and [`SlicedMatrix::assign`]ing that.
    pub fn build_rows<S: Default + Send + Sync>(
        &mut self,
        builder: &mut RowBuilder<S, f64>,
        n: usize,
        fill: impl Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
    ) {
        let offsets = std::mem::take(&mut self.offsets);
        let mut sink = SliceSink {
            m: self,
            len: 0,
            offsets,
        };
        builder.build_into(n, fill, &mut sink);
        self.offsets = sink.offsets;
    }

    /// Become the transpose of `a` (`ncols` columns): the same matrix, to the bit, as
    /// [`SlicedMatrix::assign`] of its CSR transpose (each row's entries in the order of `a`'s
    /// rows). Serial, O(nnz).
    pub fn transpose_of(&mut self, a: &impl SparseRows, ncols: usize) {
        let n = ncols;
        self.n = n;
        self.row_len.clear();
        self.row_len.resize(n, 0);
        let mut max_col = None;
        for i in 0..a.n() {
            for (j, _) in a.row(i) {
                self.row_len[j as usize] += 1;
                max_col = Some(i);
            }
        }
        self.size_slices();
        // the entries, each row's in the order of a's rows
        let next = &mut self.offsets;
        next.clear();
        next.resize(n, 0);
        for i in 0..a.n() {
            for (j, v) in a.row(i) {
                let j = j as usize;
                let q = self.slice_start[j / SLICE] + next[j] * SLICE + j % SLICE;
                next[j] += 1;
                self.col[q] = i as u32;
                self.val[q] = v as Entry;
            }
        }
        // the padding (the entries are in place already)
        for sl in 0..n.div_ceil(SLICE) {
            let (lo, hi) = (self.slice_start[sl], self.slice_start[sl + 1]);
            let lens = &self.row_len[sl * SLICE..(sl * SLICE + SLICE).min(n)];
            pad_slice(lens, &mut self.col[lo..hi], &mut self.val[lo..hi]);
        }
        self.ncols = max_col.map_or(0, |i| i + 1);
    }

    /// Become `a` in slices (the buffers reused). A padding entry is a zero in a column the
    /// slice already reads (the row's last, or the slice's first), so it adds only zero.
    pub fn assign(&mut self, a: &CsrMatrix) {
        self.n = a.n;
        self.row_len.clear();
        self.row_len.extend((0..a.n).map(|i| a.row_len(i) as u32));
        self.size_slices();
        let write = |s: usize, col: &mut [u32], val: &mut [Entry]| {
            let top = s * SLICE;
            let rows = (top + SLICE).min(a.n) - top;
            let mut lanes: [(&[u32], &[Entry]); SLICE] = [(&[], &[]); SLICE];
            for (r, l) in lanes[..rows].iter_mut().enumerate() {
                let e = a.row_start[top + r]..a.row_start[top + r + 1];
                *l = (&a.col[e.clone()], &a.val[e]);
            }
            write_slice(&lanes[..rows], col.len() / SLICE, |v| v, col, val);
        };
        fill_slices(&self.slice_start, 0, &mut self.col, &mut self.val, &write);
        self.ncols = a.col.par_iter().max().map_or(0, |&c| c as usize + 1);
    }

    /// Become the matrix whose row u is row `rows[u]` of `src`, empty where `rows[u]` is
    /// `u32::MAX`: the same, to the bit, as building those rows ([`SlicedMatrix::build_rows`]),
    /// without copying them out and back. The slices are written in parallel.
    pub fn gather_rows(&mut self, src: &SlicedMatrix, rows: &[u32]) {
        let n = rows.len();
        let source = |u: usize| match rows[u] {
            u32::MAX => Row::new(&[], &[], SLICE, 0),
            r => src.row(r as usize),
        };
        self.n = n;
        (0..n)
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|u| source(u).len() as u32)
            .collect_into_vec(&mut self.row_len);
        self.size_slices();
        let row_len = &self.row_len;
        let write = |s: usize, col: &mut [u32], val: &mut [Entry]| {
            let lens = &row_len[s * SLICE..(s * SLICE + SLICE).min(n)];
            for r in 0..lens.len() {
                for (k, (c, v)) in source(s * SLICE + r).into_iter().enumerate() {
                    // an entry read back is exact in the stored precision
                    (col[k * SLICE + r], val[k * SLICE + r]) = (c, v as Entry);
                }
            }
            pad_slice(lens, col, val);
        };
        fill_slices(&self.slice_start, 0, &mut self.col, &mut self.val, &write);
        // the rows' columns ascend: the largest is a last entry
        self.ncols = (0..n)
            .into_par_iter()
            .with_min_len(BLOCK)
            .map(|u| source(u).last().map_or(0, |(c, _)| c as usize + 1))
            .max()
            .unwrap_or(0);
    }
}

/// Write the slices `first..` that `bounds` delimits (`bounds[0]` where `col` and `val`
/// begin), slice s by `write(s, its col, its val)`, halving the work down to blocks of
/// [`BLOCK`] rows.
fn fill_slices<W: Fn(usize, &mut [u32], &mut [Entry]) + Sync>(
    bounds: &[usize],
    first: usize,
    col: &mut [u32],
    val: &mut [Entry],
    write: &W,
) {
    let slices = bounds.len() - 1;
    if slices > BLOCK / SLICE {
        let mid = slices / 2;
        let split = bounds[mid] - bounds[0];
        let (c0, c1) = col.split_at_mut(split);
        let (v0, v1) = val.split_at_mut(split);
        rayon::join(
            || fill_slices(&bounds[..=mid], first, c0, v0, write),
            || fill_slices(&bounds[mid..], first + mid, c1, v1, write),
        );
        return;
    }
    let mut q = 0;
    for (s, w) in bounds.windows(2).enumerate() {
        let n = w[1] - w[0];
        write(first + s, &mut col[q..q + n], &mut val[q..q + n]);
        q += n;
    }
}

/// Lay out one slice of `rows.len()` (at most [`SLICE`]) rows, each its columns and values,
/// `width` passes, into `col` and `val`: lane r's k-th entry is row r's k-th, then the padding
/// of [`pad_slice`].
fn write_slice<V: Copy>(
    rows: &[(&[u32], &[V])],
    width: usize,
    to_entry: impl Fn(V) -> Entry,
    col: &mut [u32],
    val: &mut [Entry],
) {
    let n = SLICE * width;
    if n == 0 {
        return;
    }
    let (col, val) = (&mut col[..n], &mut val[..n]);
    let mut lens = [0u32; SLICE];
    for (r, (rc, rv)) in rows.iter().enumerate() {
        lens[r] = rc.len() as u32;
        let lane = col[r..]
            .iter_mut()
            .step_by(SLICE)
            .zip(val[r..].iter_mut().step_by(SLICE));
        for ((&ec, &ev), (c, v)) in rc.iter().zip(rv.iter()).zip(lane) {
            (*c, *v) = (ec, to_entry(ev));
        }
    }
    pad_slice(&lens[..rows.len()], col, val);
}

/// The padding of one slice whose lanes hold their rows' entries already (`lens` their
/// lengths, at most [`SLICE`]): past a row's end a zero in its last column; in an empty (or
/// absent) lane a zero in the first column of the slice's first non-empty row. So a padding
/// entry only adds zero to a column the slice already reads.
fn pad_slice(lens: &[u32], col: &mut [u32], val: &mut [Entry]) {
    let width = col.len() / SLICE;
    // a lane's first entry sits at its own offset
    let any = (0..lens.len()).find(|&r| lens[r] > 0).map_or(0, |r| col[r]);
    for r in 0..SLICE {
        let len = lens.get(r).copied().unwrap_or(0) as usize;
        let pad = if len > 0 {
            col[(len - 1) * SLICE + r]
        } else {
            any
        };
        for k in len..width {
            (col[k * SLICE + r], val[k * SLICE + r]) = (pad, 0.0);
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
fn slices_dot(bounds: &[usize], col: &[u32], val: &[Entry], x: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: AVX2 is present; every column indexes x (checked by the caller); slices
        // hold whole passes of SLICE entries.
        unsafe { slices_dot_avx2(bounds, col, val, x, out) };
        return;
    }
    slices_dot_scalar(bounds, col, val, x, out);
}

/// [`slices_dot`] without SIMD (four independent sums a pass).
fn slices_dot_scalar(bounds: &[usize], col: &[u32], val: &[Entry], x: &[f64], out: &mut [f64]) {
    for (s, o) in bounds.windows(2).zip(out.chunks_mut(SLICE)) {
        let mut sum = [0.0f64; SLICE];
        for (c, v) in col[s[0]..s[1]]
            .chunks_exact(SLICE)
            .zip(val[s[0]..s[1]].chunks_exact(SLICE))
        {
            for r in 0..SLICE {
                sum[r] += f64::from(v[r]) * x[c[r] as usize];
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

/// [`slices_dot`] with AVX2: a pass's four x entries read by four scalar loads (their columns
/// two at a time) into one vector, the four entries widened to double precision, then a
/// product and a sum per lane (not fused: the bits of the scalar loop); two passes a turn.
///
/// Not a gather: on this machine's CPU (AMD EPYC, Zen 3) `vgatherdpd` made the dam-break
/// product 1.6-1.8 times slower (45.4 against 25.6-29.1 us, BENCHMARKS.md, stop 38), and
/// Intel's microcode against Gather Data Sampling slows it on those CPUs too.
///
/// # Safety
/// The CPU has AVX2; every `col` entry of the slices is below `x.len()`; each slice's
/// entries are a whole number of passes of [`SLICE`].
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn slices_dot_avx2(
    bounds: &[usize],
    col: &[u32],
    val: &[Entry],
    x: &[f64],
    out: &mut [f64],
) {
    use std::arch::x86_64::*;
    let (cp, vp, xp) = (col.as_ptr(), val.as_ptr(), x.as_ptr());
    // x at the four columns from `c` on
    // SAFETY (of the callers): c..c + 4 lies within col, and its columns index x
    let x4 = |c: *const u32| unsafe {
        let lo = (c as *const u64).read_unaligned();
        let hi = (c.add(2) as *const u64).read_unaligned();
        let x01 = _mm_loadh_pd(
            _mm_load_sd(xp.add(lo as u32 as usize)),
            xp.add((lo >> 32) as usize),
        );
        let x23 = _mm_loadh_pd(
            _mm_load_sd(xp.add(hi as u32 as usize)),
            xp.add((hi >> 32) as usize),
        );
        _mm256_set_m128d(x23, x01)
    };
    // the four entries from `q` on, widened
    // SAFETY (of the callers): q..q + 4 lies within val
    let v4 = |q: usize| unsafe { _mm256_cvtps_pd(_mm_loadu_ps(vp.add(q))) };
    for (s, o) in bounds.windows(2).zip(out.chunks_mut(SLICE)) {
        let (lo, hi) = (s[0], s[1]);
        assert!(hi <= col.len() && hi <= val.len() && (hi - lo).is_multiple_of(SLICE));
        let mut acc = _mm256_setzero_pd();
        let mut q = lo;
        // SAFETY: q + 8 <= hi, within col and val (asserted); the columns index x
        while q + 2 * SLICE <= hi {
            let m0 = _mm256_mul_pd(v4(q), x4(unsafe { cp.add(q) }));
            let m1 = _mm256_mul_pd(v4(q + SLICE), x4(unsafe { cp.add(q + SLICE) }));
            acc = _mm256_add_pd(_mm256_add_pd(acc, m0), m1);
            q += 2 * SLICE;
        }
        if q < hi {
            // SAFETY: q + 4 == hi
            acc = _mm256_add_pd(acc, _mm256_mul_pd(v4(q), x4(unsafe { cp.add(q) })));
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

    /// `f(threads)` on a pool of one thread, then of two.
    fn on_one_and_two_threads(f: impl Fn(usize) + Sync) {
        for threads in [1, 2] {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("a thread pool")
                .install(|| f(threads));
        }
    }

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
                a.val.push(((next() % 1000) as f64 / 7.0 - 70.0) as Entry);
            }
            a.row_start.push(a.col.len());
        }
        a
    }

    /// `a` (square) with a diagonal entry put into each row i where `put(i)` and it has none.
    fn with_diagonal(a: &CsrMatrix, put: impl Fn(usize) -> bool) -> CsrMatrix {
        let mut out = CsrMatrix {
            n: a.n,
            row_start: vec![0],
            ..Default::default()
        };
        for i in 0..a.n {
            let e = a.row_start[i]..a.row_start[i + 1];
            let mut row: Vec<(u32, Entry)> = a.col[e.clone()]
                .iter()
                .copied()
                .zip(a.val[e].iter().copied())
                .collect();
            if put(i) && !row.iter().any(|&(j, _)| j as usize == i) {
                row.push((i as u32, 3.5 + i as Entry));
                row.sort_by_key(|&(j, _)| j);
            }
            for (j, v) in row {
                out.col.push(j);
                out.val.push(v);
            }
            out.row_start.push(out.col.len());
        }
        out
    }

    /// Rows gathered from a sliced matrix (repeated, missing, empty) are the slices of the
    /// same rows built one by one: lengths, padding, largest column; over reused buffers, on
    /// one thread and two. The diagonal and the sums of |a_ij| read by slices are those read
    /// row by row.
    #[test]
    fn gathered_rows_are_the_rows_built_and_slice_reads_are_row_reads() {
        on_one_and_two_threads(|threads| {
            let (mut got, mut want) = (SlicedMatrix::default(), SlicedMatrix::default());
            let mut builder = RowBuilder::<()>::default();
            for (n, m, seed) in [(3001, 2 * BLOCK + 37, 7), (5, 3, 8), (0, 4, 9), (9, 0, 10)] {
                let src = SlicedMatrix::from(&random(m, 2 * m + 1, seed));
                let rows: Vec<u32> = (0..n)
                    .map(|u| match (m, u % 5) {
                        (0, _) | (_, 4) => u32::MAX,
                        _ => ((u * 7919 + seed as usize) % m) as u32,
                    })
                    .collect();
                want.build_rows(&mut builder, n, |_, u, c, v| {
                    if rows[u] != u32::MAX {
                        for (j, x) in src.row(rows[u] as usize) {
                            c.push(j);
                            v.push(x);
                        }
                    }
                });
                got.gather_rows(&src, &rows);
                assert!(got == want, "{n} rows of {m}, {threads} threads");
            }
            // square: random rows (most without their diagonal), and the same with the
            // diagonal put into two rows of three (first, last or between in its row)
            let square = [3001, 7, 0].into_iter().flat_map(|n| {
                let a = random(n, n, 99 + n as u64);
                let d = with_diagonal(&a, |i| i % 3 != 0);
                [(n, a), (n, d)]
            });
            for (n, a) in square {
                let s = SlicedMatrix::from(&a);
                let (mut d, mut d_rows) = (Vec::new(), Vec::new());
                s.diagonal(&mut d);
                a.diagonal(&mut d_rows);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&d), bits(&d_rows), "diagonal, {n} rows");
                s.abs_row_sums(&mut d);
                a.abs_row_sums(&mut d_rows);
                for (i, (x, y)) in d.iter().zip(&d_rows).enumerate() {
                    // an empty row's sum may be -0 read row by row
                    assert!(x.to_bits() == y.to_bits() || x == y, "row {i} of {n}");
                }
                assert_eq!(d.len(), n);
            }
        });
    }

    /// Rows built straight into slices are the slices of the same rows built in CSR, for one
    /// and two threads, over several rounds, after a larger build (buffers reused); and the
    /// rows read back from the slices are the CSR rows.
    #[test]
    fn rows_built_into_slices_equal_the_slices_of_the_csr_rows() {
        let fill = |i: usize, c: &mut Vec<u32>, v: &mut Vec<f64>| {
            for k in 0..(i * 7) % 13 {
                c.push((i + 3 * k) as u32);
                v.push(i as f64 - 0.25 * k as f64);
            }
        };
        on_one_and_two_threads(|threads| {
            let (mut builder, mut sliced) = (RowBuilder::<()>::default(), SlicedMatrix::default());
            for n in [70 * CHUNK + 5, 37 * CHUNK + 3, 2, 0] {
                let mut a = CsrMatrix {
                    n,
                    ..Default::default()
                };
                let fill_stored = |i: usize, c: &mut Vec<u32>, v: &mut Vec<Entry>| {
                    let mut w = Vec::new();
                    fill(i, c, &mut w);
                    v.extend(w.iter().map(|&x| x as Entry));
                };
                RowBuilder::<(), Entry>::default().build(
                    n,
                    fill_stored,
                    &mut a.row_start,
                    &mut a.col,
                    &mut a.val,
                );
                sliced.build_rows(&mut builder, n, |_, i, c, v| fill(i, c, v));
                assert!(
                    sliced == SlicedMatrix::from(&a),
                    "{n} rows, {threads} threads"
                );
                let mut back = CsrMatrix::default();
                sliced.to_csr(&mut back);
                assert_eq!(back, a);
                assert_eq!(sliced.nnz(), a.nnz());
            }
        });
    }

    /// Empty rows read back empty, also in an empty last slice past every entry.
    #[test]
    fn empty_rows_in_an_empty_last_slice_read_back_empty() {
        let a = CsrMatrix {
            n: 9,
            row_start: vec![0, 1, 1, 2, 2, 2, 2, 2, 2, 2],
            col: vec![0, 3],
            val: vec![1.5, -2.0],
        };
        let s = SlicedMatrix::from(&a);
        for i in 0..a.n {
            let got: Vec<(u32, f64)> = s.row(i).into_iter().collect();
            let want: Vec<(u32, f64)> = a.row(i).into_iter().collect();
            assert_eq!(got, want, "row {i}");
        }
        let mut t = SlicedMatrix::default();
        t.transpose_of(&a, 8);
        assert!((0..8).all(|j| t.row(j).len() == usize::from(j == 0 || j == 3)));
    }

    /// The sliced transpose is the slices of the CSR transpose, padding included.
    #[test]
    fn transpose_in_slices_equals_the_slices_of_the_csr_transpose() {
        for (n, ncols) in [(3001, 700), (700, 3001), (3, 5), (0, 4), (9, 1)] {
            let a = random(n, ncols, 777 + n as u64);
            let mut t = CsrMatrix {
                n: ncols,
                row_start: vec![0],
                ..Default::default()
            };
            for j in 0..ncols as u32 {
                for i in 0..n {
                    for (c, v) in a.row(i) {
                        if c == j {
                            t.col.push(i as u32);
                            t.val.push(v as Entry);
                        }
                    }
                }
                t.row_start.push(t.col.len());
            }
            let mut s = SlicedMatrix::default();
            s.transpose_of(&a, ncols);
            assert!(s == SlicedMatrix::from(&t), "{n} x {ncols}");
        }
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
            // every other path too (the products above take the widest the CPU has)
            let same = |ys: &[f64]| ys.iter().zip(&y).all(|(u, v)| u.to_bits() == v.to_bits());
            let mut ys = vec![0.0; n];
            slices_dot_scalar(&s.slice_start, &s.col, &s.val, &x, &mut ys);
            assert!(same(&ys), "scalar, {n} rows");
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx2") {
                    ys.fill(f64::NAN);
                    // SAFETY: AVX2 is present; the columns index x; whole passes
                    unsafe { slices_dot_avx2(&s.slice_start, &s.col, &s.val, &x, &mut ys) };
                    assert!(same(&ys), "AVX2, {n} rows");
                }
            }
        }
    }
}
