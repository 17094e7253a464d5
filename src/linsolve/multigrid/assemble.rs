//! Row-parallel assembly of a CSR matrix: every row is computed on its own, its entries summed
//! in the row's own fixed order, so the result does not depend on the number of threads.

use crate::linsolve::CsrMatrix;
use crate::rows::{Chunk, concat};
use rayon::prelude::*;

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

    /// Append the row, ascending columns, to `col`/`val`; returns its length.
    fn flush(&mut self, col: &mut Vec<u32>, val: &mut Vec<f64>) -> usize {
        self.entries.sort_unstable_by_key(|e| e.0);
        for &(j, v) in &self.entries {
            self.pos[j as usize] = NONE;
            col.push(j);
            val.push(v);
        }
        let len = self.entries.len();
        self.entries.clear();
        len
    }
}

/// The rows of one contiguous range, built by one task.
#[derive(Debug, Clone, Default)]
pub struct Piece {
    acc: RowAccumulator,
    rows: Chunk,
}

/// The buffers of [`assemble`], kept between builds.
#[derive(Debug, Clone, Default)]
pub struct Pieces {
    list: Vec<Piece>,
    offsets: Vec<usize>,
}

/// Build `out` (`n` rows, columns below `ncols`): `row(i, acc)` adds the entries of row i.
/// The rows are split into ranges built in parallel (the split may follow the thread count:
/// each row's entries do not depend on it).
pub fn assemble<F>(n: usize, ncols: usize, pieces: &mut Pieces, out: &mut CsrMatrix, row: F)
where
    F: Fn(usize, &mut RowAccumulator) + Sync,
{
    let k = (n / 512).clamp(1, 4 * rayon::current_num_threads());
    if pieces.list.len() < k {
        pieces.list.resize_with(k, Piece::default);
    }
    let per = n.div_ceil(k);
    pieces.list[..k]
        .par_iter_mut()
        .enumerate()
        .for_each(|(t, pc)| {
            pc.acc.ensure(ncols);
            let rows = &mut pc.rows;
            rows.count.clear();
            rows.a.clear();
            rows.b.clear();
            for i in (t * per)..((t + 1) * per).min(n) {
                row(i, &mut pc.acc);
                let len = pc.acc.flush(&mut rows.a, &mut rows.b);
                rows.count.push(len);
            }
        });
    out.n = n;
    concat(
        &pieces.list[..k],
        &|pc: &Piece| &pc.rows,
        &mut pieces.offsets,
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
    a: &CsrMatrix,
    b: &CsrMatrix,
    ncols: usize,
    pieces: &mut Pieces,
    out: &mut CsrMatrix,
) {
    assemble(a.n, ncols, pieces, out, |i, acc| {
        for p in a.row_start[i]..a.row_start[i + 1] {
            let (k, v) = (a.col[p] as usize, a.val[p]);
            for q in b.row_start[k]..b.row_start[k + 1] {
                acc.add(b.col[q], v * b.val[q]);
            }
        }
    });
}
