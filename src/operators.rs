//! Particle interaction models (Eq. 4-8) and the surface vector (Eq. 10) on a neighbour list.
//!
//! Every operator sums over the neighbours listed for particle i, the weight of each pair computed
//! from its listed distance with the operator's kernel (zero beyond its radius).

use crate::dim::{self, Matrix, Vector};
use crate::kernel::{Kernel, KernelKind, LatticeConstants, lattice_constants};
use crate::neighbours::NeighbourList;
use crate::particles::Kind;

/// Kernels and lattice constants of a simulation, computed once from l0.
#[derive(Debug, Clone, Copy)]
pub struct Operators<const D: usize> {
    pub l0: f64,
    /// Kernel of number density, gradient, divergence and surface vector.
    pub small: Kernel,
    /// Kernel of the Laplacian.
    pub lap: Kernel,
    pub small_c: LatticeConstants,
    pub lap_c: LatticeConstants,
}

impl<const D: usize> Operators<D> {
    pub fn new(kind: KernelKind, l0: f64, re_small: f64, re_lap: f64) -> Self {
        let small = Kernel::new(kind, re_small * l0);
        let lap = Kernel::new(kind, re_lap * l0);
        Self {
            l0,
            small,
            lap,
            small_c: lattice_constants::<D>(&small, l0),
            lap_c: lattice_constants::<D>(&lap, l0),
        }
    }

    /// The largest radius: the neighbour search radius.
    pub fn search_radius(&self) -> f64 {
        self.small.re.max(self.lap.re)
    }

    pub fn n0(&self) -> f64 {
        self.small_c.n0
    }

    /// 2D / (n0 lambda) of the Laplacian (Eq. 6).
    pub fn lap_coefficient(&self) -> f64 {
        2.0 * D as f64 / (self.lap_c.n0 * self.lap_c.lambda)
    }

    /// Number density n_i (Eq. 8).
    #[inline]
    pub fn number_density(&self, nb: &NeighbourList, i: usize) -> f64 {
        nb.of_w(i, &self.small).fold(0.0, |s, (_, _, w)| s + w)
    }

    /// Divergence of a vector field (Eq. 5).
    #[inline]
    pub fn divergence(
        &self,
        nb: &NeighbourList,
        pos: &[Vector<D>],
        v: &[Vector<D>],
        i: usize,
    ) -> f64 {
        self.divergence_over(nb, pos, v, i, |_| true)
    }

    /// Divergence (Eq. 5) summed over the neighbours j for which `include(j)` holds.
    #[inline]
    pub fn divergence_over(
        &self,
        nb: &NeighbourList,
        pos: &[Vector<D>],
        v: &[Vector<D>],
        i: usize,
        include: impl Fn(usize) -> bool,
    ) -> f64 {
        let mut s = 0.0;
        for (j, r, wr2) in nb.of_w_over_r2(i, &self.small) {
            if !self.small.reaches(r) || !include(j) {
                continue;
            }
            let rij = dim::sub(&pos[j], &pos[i]);
            let dv = dim::sub(&v[j], &v[i]);
            s += dim::dot(&dv, &rij) * wr2;
        }
        s * D as f64 / self.n0()
    }

    /// Laplacian of a vector field (Eq. 6).
    #[inline]
    pub fn laplacian_vector(&self, nb: &NeighbourList, v: &[Vector<D>], i: usize) -> Vector<D> {
        let mut s = [0.0; D];
        for (j, _, w) in nb.of_w(i, &self.lap) {
            if w == 0.0 {
                continue;
            }
            dim::axpy(&mut s, w, &dim::sub(&v[j], &v[i]));
        }
        dim::scale(&s, self.lap_coefficient())
    }

    /// Laplacian of a scalar field (Eq. 6).
    #[inline]
    pub fn laplacian_scalar(&self, nb: &NeighbourList, f: &[f64], i: usize) -> f64 {
        let mut s = 0.0;
        for (j, _, w) in nb.of_w(i, &self.lap) {
            s += w * (f[j] - f[i]);
        }
        s * self.lap_coefficient()
    }

    /// Surface vector F_i (Eq. 10).
    #[inline]
    pub fn surface_vector(&self, nb: &NeighbourList, pos: &[Vector<D>], i: usize) -> Vector<D> {
        let mut f = [0.0; D];
        for (j, r, w) in nb.of_w(i, &self.small) {
            if w == 0.0 {
                continue;
            }
            let d = dim::sub(&pos[i], &pos[j]);
            dim::axpy(&mut f, w / r, &d);
        }
        dim::scale(&f, D as f64 / self.n0())
    }

    /// Corrected velocity gradient (Khayyer & Gotoh 2011) at fluid particle i over its fluid
    /// neighbours, G[a][b] = dV_a/dx_b: exact for linear fields on any support; zero where the
    /// support is degenerate (too few or collinear neighbours).
    pub fn velocity_gradient(
        &self,
        nb: &NeighbourList,
        kind: &[Kind],
        pos: &[Vector<D>],
        vel: &[Vector<D>],
        i: usize,
    ) -> Matrix<D> {
        let mut g = [[0.0; D]; D];
        let mut mat = [[0.0; D]; D];
        for (j, r, wr2) in nb.of_w_over_r2(i, &self.small) {
            if !self.small.reaches(r) || kind[j] != Kind::Fluid {
                continue;
            }
            let rij = dim::sub(&pos[j], &pos[i]);
            let dv = dim::sub(&vel[j], &vel[i]);
            for a in 0..D {
                for b in 0..D {
                    g[a][b] += wr2 * dv[a] * rij[b];
                    mat[a][b] += wr2 * rij[a] * rij[b];
                }
            }
        }
        let trace: f64 = (0..D).map(|a| mat[a][a]).sum();
        match dim::invert(&mat, self.n0() / D as f64) {
            // G = g M^-1 (M symmetric)
            Some(inv) if trace > 0.2 * self.n0() => {
                let mut out = [[0.0; D]; D];
                for a in 0..D {
                    for b in 0..D {
                        out[a][b] = (0..D).map(|c| g[a][c] * inv[c][b]).sum();
                    }
                }
                out
            }
            _ => [[0.0; D]; D],
        }
    }

    /// The corrected velocity gradient of every fluid particle (zero for the others) into `out`.
    pub fn velocity_gradients(
        &self,
        nb: &NeighbourList,
        kind: &[Kind],
        pos: &[Vector<D>],
        vel: &[Vector<D>],
        out: &mut Vec<Matrix<D>>,
    ) {
        use crate::pieces;
        use rayon::prelude::*;
        out.resize(kind.len(), [[0.0; D]; D]);
        out.par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .with_max_len(pieces::PIECE)
            .for_each(|(i, g)| {
                *g = if kind[i] == Kind::Fluid {
                    self.velocity_gradient(nb, kind, pos, vel, i)
                } else {
                    [[0.0; D]; D]
                };
            });
    }
}
