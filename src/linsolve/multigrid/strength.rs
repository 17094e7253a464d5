//! Strength of connection: a_ij (j != i) is strong if |a_ij| >= theta sqrt(a_ii a_jj).

/// Is entry (j, v) of row `i` a strong connection? `diag` is the diagonal of the matrix,
/// `theta2` = theta^2 (compared squared: no root, the same test).
#[inline(always)]
pub fn is_strong(diag: &[f64], theta2: f64, i: usize, (j, v): (u32, f64)) -> bool {
    let j = j as usize;
    j != i && v * v >= theta2 * (diag[i] * diag[j]).abs()
}
