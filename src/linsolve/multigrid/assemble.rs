//! Row-parallel assembly of a sparse matrix: every row is computed on its own, its entries summed
//! in the row's own fixed order, so the result does not depend on the number of threads.

use crate::linsolve::{SlicedMatrix, SparseRows};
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

/// Build `out` (`n` rows, columns below `ncols`, in slices): `row(i, acc)` adds the entries of
/// row i. The rows are built in parallel runs (each row's entries do not depend on the split).
pub fn assemble<F>(n: usize, ncols: usize, pieces: &mut Pieces, out: &mut SlicedMatrix, row: F)
where
    F: Fn(usize, &mut RowAccumulator) + Sync,
{
    out.build_rows(pieces, n, |acc, i, col, val| {
        acc.ensure(ncols);
        row(i, acc);
        acc.flush(col, val);
    });
}

/// `out = a b` (`b` has `ncols` columns), row-parallel.
pub fn multiply(
    a: &impl SparseRows,
    b: &impl SparseRows,
    ncols: usize,
    pieces: &mut Pieces,
    out: &mut SlicedMatrix,
) {
    assemble(a.n(), ncols, pieces, out, |i, acc| {
        for (k, v) in a.row(i) {
            for (j, w) in b.row(k as usize) {
                acc.add(j, v * w);
            }
        }
    });
}
