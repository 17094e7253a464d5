//! Compressed sparse row matrix and its product with a vector (the parallel products are
//! [`RowProducts`](super::RowProducts)'s). Rows are multiplied two
//! at a time, each summed in column order: two independent chains of additions keep the
//! floating-point unit busy (25-30 % faster than one row at a time on this machine) and give
//! the bits of one row at a time.

/// The stored precision of a matrix entry. Entries are held in single precision (4 bytes an
/// entry fewer: the pressure matrix and the multigrid's are the largest arrays of a run after
/// the neighbour list) and every product is computed in double precision.
pub type Entry = f32;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct CsrMatrix {
    pub n: usize,
    /// `row_start[i]..row_start[i + 1]` indexes row i.
    pub row_start: Vec<usize>,
    /// Column of each entry, ascending within a row.
    pub col: Vec<u32>,
    /// Value of each entry (stored as [`Entry`]).
    pub val: Vec<Entry>,
}

impl CsrMatrix {
    pub fn nnz(&self) -> usize {
        self.val.len()
    }

    /// Number of entries in row i.
    #[inline(always)]
    pub fn row_len(&self, i: usize) -> usize {
        self.row_start[i + 1] - self.row_start[i]
    }

    /// Row i times x.
    #[inline(always)]
    pub fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        let (lo, hi) = (self.row_start[i], self.row_start[i + 1]);
        let mut s = 0.0;
        // in column order, as before; slices spare the bounds checks of col and val
        for (&c, &v) in self.col[lo..hi].iter().zip(&self.val[lo..hi]) {
            s += f64::from(v) * x[c as usize];
        }
        s
    }

    /// Rows i and i + 1 times x, each as `row_dot` sums it.
    #[inline(always)]
    fn row_pair_dot(&self, i: usize, x: &[f64]) -> (f64, f64) {
        let (lo0, lo1, hi1) = (
            self.row_start[i],
            self.row_start[i + 1],
            self.row_start[i + 2],
        );
        let (c0, v0) = (&self.col[lo0..lo1], &self.val[lo0..lo1]);
        let (c1, v1) = (&self.col[lo1..hi1], &self.val[lo1..hi1]);
        let m = c0.len().min(c1.len());
        let (mut s0, mut s1) = (0.0, 0.0);
        for k in 0..m {
            s0 += f64::from(v0[k]) * x[c0[k] as usize];
            s1 += f64::from(v1[k]) * x[c1[k] as usize];
        }
        for k in m..c0.len() {
            s0 += f64::from(v0[k]) * x[c0[k] as usize];
        }
        for k in m..c1.len() {
            s1 += f64::from(v1[k]) * x[c1[k] as usize];
        }
        (s0, s1)
    }

    /// `out[k]` = row `first + k` times x, for the rows `out` covers (serial: a task's block).
    #[inline]
    pub fn rows_dot(&self, first: usize, x: &[f64], out: &mut [f64]) {
        let mut pairs = out.chunks_exact_mut(2);
        let mut i = first;
        for o in &mut pairs {
            (o[0], o[1]) = self.row_pair_dot(i, x);
            i += 2;
        }
        if let [last] = pairs.into_remainder() {
            *last = self.row_dot(i, x);
        }
    }

    /// Largest |A_ij - A_ji| relative to the largest |A_ij|.
    pub fn asymmetry(&self) -> f64 {
        let mut max_entry: f64 = 0.0;
        let mut max_diff: f64 = 0.0;
        for i in 0..self.n {
            for p in self.row_start[i]..self.row_start[i + 1] {
                let j = self.col[p] as usize;
                max_entry = max_entry.max(f64::from(self.val[p]).abs());
                let row = &self.col[self.row_start[j]..self.row_start[j + 1]];
                let aji = match row.binary_search(&(i as u32)) {
                    Ok(q) => f64::from(self.val[self.row_start[j] + q]),
                    Err(_) => 0.0,
                };
                max_diff = max_diff.max((f64::from(self.val[p]) - aji).abs());
            }
        }
        if max_entry == 0.0 {
            0.0
        } else {
            max_diff / max_entry
        }
    }
}

/// The entries of one row of a matrix, in ascending column order, as (column, value).
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    col: &'a [u32],
    val: &'a [Entry],
    /// Distance between a row's consecutive entries in `col` and `val` (1 in CSR, the slice
    /// height in a sliced matrix).
    stride: usize,
    len: usize,
}

impl<'a> Row<'a> {
    /// The row whose k-th entry is `col[k * stride]`, `val[k * stride]`, for k below `len`.
    #[inline(always)]
    pub fn new(col: &'a [u32], val: &'a [Entry], stride: usize, len: usize) -> Self {
        assert!(
            len == 0 || (len - 1) * stride < col.len().min(val.len()),
            "a row within its arrays"
        );
        Self {
            col,
            val,
            stride,
            len,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The k-th entry, k below the length.
    #[inline(always)]
    pub fn get(&self, k: usize) -> (u32, f64) {
        assert!(k < self.len, "an entry of the row");
        let q = k * self.stride;
        // SAFETY: q = k stride <= (len - 1) stride, within both arrays (asserted in `new`)
        unsafe {
            (
                *self.col.get_unchecked(q),
                f64::from(*self.val.get_unchecked(q)),
            )
        }
    }

    /// The last entry, if any.
    pub fn last(&self) -> Option<(u32, f64)> {
        self.len.checked_sub(1).map(|k| self.get(k))
    }
}

impl<'a> IntoIterator for Row<'a> {
    type Item = (u32, f64);
    type IntoIter = RowIter<'a>;

    #[inline(always)]
    fn into_iter(self) -> RowIter<'a> {
        RowIter { row: self, k: 0 }
    }
}

/// Iterator over a [`Row`].
#[derive(Debug, Clone)]
pub struct RowIter<'a> {
    row: Row<'a>,
    k: usize,
}

impl Iterator for RowIter<'_> {
    type Item = (u32, f64);

    #[inline(always)]
    fn next(&mut self) -> Option<(u32, f64)> {
        (self.k < self.row.len).then(|| {
            let e = self.row.get(self.k);
            self.k += 1;
            e
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let left = self.row.len - self.k;
        (left, Some(left))
    }
}

/// A sparse matrix read row by row (the multigrid set-up, the direct solve): CSR, or the
/// sliced form the pressure equation is assembled in.
pub trait SparseRows: Sync {
    /// Number of rows.
    fn n(&self) -> usize;

    /// Row i, ascending columns.
    fn row(&self, i: usize) -> Row<'_>;

    /// The diagonal entry of row i (zero where absent).
    #[inline]
    fn diagonal_entry(&self, i: usize) -> f64 {
        self.row(i)
            .into_iter()
            .find(|&(j, _)| j as usize == i)
            .map_or(0.0, |(_, v)| v)
    }

    /// The diagonal entries into `d` (zero where absent).
    fn diagonal(&self, d: &mut Vec<f64>) {
        d.clear();
        d.extend((0..self.n()).map(|i| self.diagonal_entry(i)));
    }

    /// Each row's sum of |a_ij| (in its entries' order) into `s`.
    fn abs_row_sums(&self, s: &mut Vec<f64>) {
        s.clear();
        s.extend((0..self.n()).map(|i| self.row(i).into_iter().map(|(_, v)| v.abs()).sum::<f64>()));
    }

    /// A copy in CSR form, into `out` (its buffers reused).
    fn to_csr(&self, out: &mut CsrMatrix) {
        let n = self.n();
        out.n = n;
        out.row_start.clear();
        out.col.clear();
        out.val.clear();
        out.row_start.push(0);
        for i in 0..n {
            for (j, v) in self.row(i) {
                out.col.push(j);
                // an entry read back is exact in the stored precision
                out.val.push(v as Entry);
            }
            out.row_start.push(out.col.len());
        }
    }
}

impl SparseRows for CsrMatrix {
    fn n(&self) -> usize {
        self.n
    }

    #[inline(always)]
    fn row(&self, i: usize) -> Row<'_> {
        let (lo, hi) = (self.row_start[i], self.row_start[i + 1]);
        Row::new(&self.col[lo..hi], &self.val[lo..hi], 1, hi - lo)
    }
}
