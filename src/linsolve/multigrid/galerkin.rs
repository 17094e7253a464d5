//! Galerkin coarse matrix A_c = R A P (R = P^T): A P, then R (A P), each coarse row built on
//! its own in parallel, its sums in the fixed order of the rows of R and A P.

use super::assemble::{Pieces, multiply};
use crate::linsolve::{SlicedMatrix, SparseRows};

/// `ac = r a p`, `ap` scratch; `p` has `ncoarse` columns.
pub fn galerkin(
    a: &impl SparseRows,
    p: &SlicedMatrix,
    r: &SlicedMatrix,
    ncoarse: usize,
    pieces: &mut Pieces,
    ap: &mut SlicedMatrix,
    ac: &mut SlicedMatrix,
) {
    multiply(a, p, ncoarse, pieces, ap);
    multiply(r, ap, ncoarse, pieces, ac);
}
