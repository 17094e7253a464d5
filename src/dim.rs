//! Small vector helpers on `[f64; D]`: the one code path for 2D (x, z) and 3D (x, y, z).
//!
//! The last component is always the vertical (gravity points along `-e_{D-1}`).

/// A point or vector in D dimensions.
pub type Vector<const D: usize> = [f64; D];

#[inline(always)]
pub fn zero<const D: usize>() -> Vector<D> {
    [0.0; D]
}

#[inline(always)]
pub fn sub<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] - b[k];
    }
    r
}

#[inline(always)]
pub fn add<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] + b[k];
    }
    r
}

#[inline(always)]
pub fn scale<const D: usize>(a: &Vector<D>, s: f64) -> Vector<D> {
    let mut r = [0.0; D];
    for k in 0..D {
        r[k] = a[k] * s;
    }
    r
}

/// `a += s * b`
#[inline(always)]
pub fn axpy<const D: usize>(a: &mut Vector<D>, s: f64, b: &Vector<D>) {
    for k in 0..D {
        a[k] += s * b[k];
    }
}

#[inline(always)]
pub fn dot<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

#[inline(always)]
pub fn norm2<const D: usize>(a: &Vector<D>) -> f64 {
    dot(a, a)
}

#[inline(always)]
pub fn norm<const D: usize>(a: &Vector<D>) -> f64 {
    norm2(a).sqrt()
}

/// Gravity vector of magnitude `g` pointing down (along `-e_{D-1}`).
pub fn gravity<const D: usize>(g: f64) -> Vector<D> {
    let mut v = [0.0; D];
    v[D - 1] = -g;
    v
}

/// A symmetric D x D matrix stored densely.
pub type Matrix<const D: usize> = [[f64; D]; D];

/// Inverse of a small symmetric positive matrix; `None` when (nearly) singular.
///
/// `scale` is the typical size of the diagonal; the determinant is compared to `scale^D`.
pub fn invert<const D: usize>(m: &Matrix<D>, scale: f64) -> Option<Matrix<D>> {
    let mut out = [[0.0; D]; D];
    match D {
        2 => {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det.abs() <= 1e-6 * scale * scale {
                return None;
            }
            out[0][0] = m[1][1] / det;
            out[1][1] = m[0][0] / det;
            out[0][1] = -m[0][1] / det;
            out[1][0] = -m[1][0] / det;
        }
        3 => {
            let c00 = m[1][1] * m[2][2] - m[1][2] * m[2][1];
            let c01 = m[1][2] * m[2][0] - m[1][0] * m[2][2];
            let c02 = m[1][0] * m[2][1] - m[1][1] * m[2][0];
            let det = m[0][0] * c00 + m[0][1] * c01 + m[0][2] * c02;
            if det.abs() <= 1e-6 * scale * scale * scale {
                return None;
            }
            out[0][0] = c00 / det;
            out[1][0] = c01 / det;
            out[2][0] = c02 / det;
            out[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
            out[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
            out[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
            out[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
            out[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
            out[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
        }
        _ => {
            if D == 1 && m[0][0].abs() > 1e-12 * scale {
                out[0][0] = 1.0 / m[0][0];
            } else {
                return None;
            }
        }
    }
    Some(out)
}

/// `m * v`
#[inline(always)]
pub fn mat_vec<const D: usize>(m: &Matrix<D>, v: &Vector<D>) -> Vector<D> {
    let mut r = [0.0; D];
    for a in 0..D {
        for b in 0..D {
            r[a] += m[a][b] * v[b];
        }
    }
    r
}

/// Embed a D-vector in 3D for output: 2D (x, z) becomes (x, 0, z).
pub fn to_3d<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    if D == 2 {
        [v[0], 0.0, v[1]]
    } else {
        [v[0], v[1], v[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_of_3x3() {
        let m = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let inv = invert::<3>(&m, 4.0).unwrap();
        for a in 0..3 {
            for b in 0..3 {
                let mut s = 0.0;
                for k in 0..3 {
                    s += m[a][k] * inv[k][b];
                }
                let expect = if a == b { 1.0 } else { 0.0 };
                assert!((s - expect).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn singular_matrix_is_refused() {
        let m = [[1.0, 1.0], [1.0, 1.0]];
        assert!(invert::<2>(&m, 1.0).is_none());
    }
}
