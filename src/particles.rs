//! Particle storage as a structure of arrays: kinds fluid / wall / dummy, body ids (method.md section 2).

use crate::dim::Vector;

/// What a particle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Moves by the momentum equation.
    Fluid = 0,
    /// First solid layer: pressure is solved, velocity prescribed.
    Wall = 1,
    /// Solid layers behind the wall: only fill the number-density support.
    Dummy = 2,
    /// Fluid that left the tank over the top of its walls: held where it left, at rest, out of
    /// the flow (no neighbours, no forces); counted in `summary.json` as `spilled`.
    Spilled = 3,
}

impl Kind {
    pub fn is_solid(self) -> bool {
        matches!(self, Kind::Wall | Kind::Dummy)
    }
    /// Takes part in the pressure equation and the pressure gradient.
    pub fn has_pressure(self) -> bool {
        matches!(self, Kind::Fluid | Kind::Wall)
    }
}

/// All particles of a simulation, structure of arrays.
#[derive(Debug, Clone, Default)]
pub struct Particles<const D: usize> {
    pub pos: Vec<Vector<D>>,
    pub vel: Vec<Vector<D>>,
    pub kind: Vec<Kind>,
    /// Body id of solid particles (index into the body list); -1 for fluid.
    pub body: Vec<i32>,
    /// Inward normal (pointing into the body) of the solid face a solid particle lies on or
    /// behind; for a corner the sum of its faces' unit normals. Zero for fluid.
    pub normal: Vec<Vector<D>>,
    pub pressure: Vec<f64>,
    /// Number density at the last neighbour search.
    pub n: Vec<f64>,
    /// Free-surface flag from the last detection.
    pub surface: Vec<bool>,
    /// Carries a pressure in this step: takes part in the pressure equation and the gradient.
    pub carrier: Vec<bool>,
}

impl<const D: usize> Particles<D> {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Append one particle at rest.
    pub fn push(&mut self, pos: Vector<D>, kind: Kind, body: i32, normal: Vector<D>) {
        self.pos.push(pos);
        self.vel.push([0.0; D]);
        self.kind.push(kind);
        self.body.push(body);
        self.normal.push(normal);
        self.pressure.push(0.0);
        self.n.push(0.0);
        self.surface.push(false);
        self.carrier.push(kind.has_pressure());
    }

    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }

    /// Largest speed of the fluid particles (0 without fluid); a maximum, so the same for any
    /// thread count.
    pub fn max_fluid_speed(&self) -> f64 {
        use rayon::prelude::*;
        self.vel
            .par_iter()
            .zip(self.kind.par_iter())
            .filter(|(_, k)| **k == Kind::Fluid)
            .map(|(v, _)| crate::dim::norm(v))
            .reduce(|| 0.0, f64::max)
    }
}

/// Unit inward normals of the faces a solid particle lies on: one per nonzero component of its
/// stored normal (the builder stores the sum of the faces' unit normals).
pub fn faces<const D: usize>(normal: &Vector<D>) -> impl Iterator<Item = Vector<D>> + '_ {
    (0..D).filter(|&k| normal[k] != 0.0).map(move |k| {
        let mut n = [0.0; D];
        n[k] = normal[k].signum();
        n
    })
}

/// Test helper: a block of solid cells lo..hi (body 1) with the builder's layout, wall particles
/// on its boundary layer and dummies inside, each with the sum of its nearest faces' inward
/// normals.
#[cfg(test)]
pub(crate) fn test_block<const D: usize>(
    p: &mut Particles<D>,
    lo: [i64; D],
    hi: [i64; D],
    l0: f64,
) {
    crate::case::for_each_point(lo, hi, |idx| {
        let mut depth = i64::MAX;
        for k in 0..D {
            depth = depth.min(idx[k] - lo[k]).min(hi[k] - 1 - idx[k]);
        }
        let mut normal = [0.0; D];
        for k in 0..D {
            if idx[k] - lo[k] == depth {
                normal[k] += 1.0;
            }
            if hi[k] - 1 - idx[k] == depth {
                normal[k] -= 1.0;
            }
        }
        let pos: [f64; D] = std::array::from_fn(|k| (idx[k] as f64 + 0.5) * l0);
        let kind = if depth == 0 { Kind::Wall } else { Kind::Dummy };
        p.push(pos, kind, 1, normal);
    });
}
