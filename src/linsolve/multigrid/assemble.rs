//! Row-parallel assembly of a CSR matrix: every row is computed on its own, its entries summed
//! in the row's own fixed order, so the result does not depend on the number of threads.

use crate::linsolve::{CsrMatrix, SparseRows};
use crate::rows::RowBuilder;

const NONE: u32 = u32::MAX;

/// Sparse accumulator of one row: entries added in any column order, duplicates summed in the
/// order they were added.
#[derive(Debug, Clone, Default)]
pub struct RowAccumulator {
    /// Index in `entries` of each column, `NONE` where absent (all `NONE` between rows).
    pos: Vec<u32>,
    entries: Vec<(u32, f64)>,
}

impl RowAccumulator {
    fn ensure(&mut self, ncols: usize) {
        if self.pos.len() < ncols {
            self.pos.resize(ncols, NONE);
        }
    }

    /// Add `v` to column `j`.
    #[inline(always)]
    pub fn add(&mut self, j: u32, v: f64) {
        let slot = &mut self.pos[j as usize];
        if *slot == NONE {
            *slot = self.entries.len() as u32;
            self.entries.push((j, v));
        } else {
            self.entries[*slot as usize].1 += v;
        }
    }

    /// Append the row, ascending columns, to `col`/`val`.
    fn flush(&mut self, col: &mut Vec<u32>, val: &mut Vec<f64>) {
        self.entries.sort_unstable_by_key(|e| e.0);
        for &(j, v) in &self.entries {
            self.pos[j as usize] = NONE;
            col.push(j);
            val.push(v);
        }
        self.entries.clear();
    }
}

/// The buffers of [`assemble`], kept between builds: each task's accumulator and rows.
pub type Pieces = RowBuilder<RowAccumulator>;

/// Build `out` (`n` rows, columns below `ncols`): `row(i, acc)` adds the entries of row i.
/// The rows are built in parallel runs (each row's entries do not depend on the split).
pub fn assemble<F>(n: usize, ncols: usize, pieces: &mut Pieces, out: &mut CsrMatrix, row: F)
where
    F: Fn(usize, &mut RowAccumulator) + Sync,
{
    out.n = n;
    pieces.build_with(
        n,
        |acc, i, col, val| {
            acc.ensure(ncols);
            row(i, acc);
            acc.flush(col, val);
        },
        &mut out.row_start,
        &mut out.col,
        &mut out.val,
    );
}

/// `out = a^T`, `a` having `ncols` columns (serial, O(nnz); rows of `out` ascending).
pub fn transpose(a: &CsrMatrix, ncols: usize, out: &mut CsrMatrix) {
    out.n = ncols;
    out.row_start.clear();
    out.row_start.resize(ncols + 1, 0);
    for &j in &a.col {
        out.row_start[j as usize + 1] += 1;
    }
    for j in 0..ncols {
        out.row_start[j + 1] += out.row_start[j];
    }
    let nnz = a.nnz();
    out.col.clear();
    out.col.resize(nnz, 0);
    out.val.clear();
    out.val.resize(nnz, 0.0);
    // next free slot of each row of `out`, kept in row_start[j] and restored after
    for i in 0..a.n {
        for p in a.row_start[i]..a.row_start[i + 1] {
            let j = a.col[p] as usize;
            let q = out.row_start[j];
            out.col[q] = i as u32;
            out.val[q] = a.val[p];
            out.row_start[j] += 1;
        }
    }
    for j in (1..=ncols).rev() {
        out.row_start[j] = out.row_start[j - 1];
    }
    out.row_start[0] = 0;
}

/// `out = a b` (`b` has `ncols` columns), row-parallel.
pub fn multiply(
    a: &impl SparseRows,
    b: &CsrMatrix,
    ncols: usize,
    pieces: &mut Pieces,
    out: &mut CsrMatrix,
) {
    assemble(a.n(), ncols, pieces, out, |i, acc| {
        for (k, v) in a.row(i) {
            let k = k as usize;
            for q in b.row_start[k]..b.row_start[k + 1] {
                acc.add(b.col[q], v * b.val[q]);
            }
        }
    });
}
