//! Particle reordering along the cells (Morton order of the neighbour-search cells), so that
//! neighbours lie close in memory. Only the fluid slots are permuted among themselves: solid
//! particles keep their indices, so body member lists and solid probes stay valid.

use crate::dim::Vector;
use crate::particles::{Kind, Particles};

/// Interleave the bits of the D cell coordinates (each below 2^(64/D)).
fn morton<const D: usize>(c: [u64; D]) -> u64 {
    let bits = 64 / D as u32;
    let mut code = 0u64;
    for b in 0..bits {
        for (k, &ck) in c.iter().enumerate() {
            code |= ((ck >> b) & 1) << (b as usize * D + k);
        }
    }
    code
}

/// Reusable buffers of the reordering.
#[derive(Debug, Clone, Default)]
pub struct Reorder {
    keys: Vec<(u64, u32)>,
    /// Old index of the particle now at each index.
    pub old_of_new: Vec<u32>,
    /// New index of each old particle.
    pub new_of_old: Vec<u32>,
    slots: Vec<u32>,
}

impl Reorder {
    /// Sort the fluid particles by the Morton code of their cell (cells `cell` wide); returns
    /// whether any particle moved. The order is a pure function of the positions.
    pub fn apply<const D: usize>(&mut self, p: &mut Particles<D>, cell: f64) -> bool {
        let n = p.len();
        let mut lo = [f64::INFINITY; D];
        for (x, k) in p.pos.iter().zip(&p.kind) {
            if *k == Kind::Fluid {
                for d in 0..D {
                    if x[d].is_finite() {
                        lo[d] = lo[d].min(x[d]);
                    }
                }
            }
        }
        self.slots.clear();
        self.keys.clear();
        for i in 0..n {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            self.slots.push(i as u32);
            self.keys.push((cell_key(&p.pos[i], &lo, cell), i as u32));
        }
        // stable in the old index: deterministic
        self.keys.sort_unstable();
        self.old_of_new.clear();
        self.old_of_new.extend(0..n as u32);
        let mut moved = false;
        for (&slot, &(_, old)) in self.slots.iter().zip(&self.keys) {
            self.old_of_new[slot as usize] = old;
            moved |= slot != old;
        }
        if !moved {
            return false;
        }
        self.new_of_old.clear();
        self.new_of_old.resize(n, 0);
        for (new, &old) in self.old_of_new.iter().enumerate() {
            self.new_of_old[old as usize] = new as u32;
        }
        let order = &self.old_of_new;
        permute(&mut p.pos, order);
        permute(&mut p.vel, order);
        permute(&mut p.kind, order);
        permute(&mut p.body, order);
        permute(&mut p.normal, order);
        permute(&mut p.pressure, order);
        permute(&mut p.n, order);
        permute(&mut p.surface, order);
        permute(&mut p.carrier, order);
        true
    }
}

/// `v[new] = v_old[order[new]]`
fn permute<T: Copy>(v: &mut Vec<T>, order: &[u32]) {
    let old = std::mem::take(v);
    v.extend(order.iter().map(|&o| old[o as usize]));
}

/// The Morton key of the cell (`cell` wide, counted from `lo`) holding `x`.
pub fn cell_key<const D: usize>(x: &Vector<D>, lo: &Vector<D>, cell: f64) -> u64 {
    let max_coord = (1u64 << (64 / D as u32)) - 1;
    let mut c = [0u64; D];
    for d in 0..D {
        let v = ((x[d] - lo[d]) / cell).floor();
        // NaN and negative to 0, huge values to the top
        c[d] = if v > 0.0 {
            (v as u64).min(max_coord)
        } else {
            0
        };
    }
    morton(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves_bits() {
        assert_eq!(morton::<2>([0b11, 0b00]), 0b0101);
        assert_eq!(morton::<2>([0b00, 0b11]), 0b1010);
        assert_eq!(morton::<3>([1, 1, 1]), 0b111);
        assert_eq!(morton::<3>([2, 0, 0]), 0b1000);
    }

    #[test]
    fn fluid_is_sorted_and_solids_stay() {
        let mut p = Particles::<2>::default();
        // solids at 0 and 3, fluid in reverse spatial order elsewhere
        p.push([5.0, 0.0], Kind::Wall, 0, [0.0, 1.0]);
        p.push([3.0, 3.0], Kind::Fluid, -1, [0.0; 2]);
        p.push([2.0, 2.0], Kind::Fluid, -1, [0.0; 2]);
        p.push([6.0, 0.0], Kind::Dummy, 0, [0.0, 1.0]);
        p.push([0.0, 0.0], Kind::Fluid, -1, [0.0; 2]);
        for (i, pr) in p.pressure.iter_mut().enumerate() {
            *pr = i as f64;
        }
        let before = p.clone();
        let mut r = Reorder::default();
        assert!(r.apply(&mut p, 1.0));
        assert_eq!(p.pos[0], [5.0, 0.0]);
        assert_eq!(p.pos[3], [6.0, 0.0]);
        let lo = [0.0, 0.0];
        let keys: Vec<u64> = [1, 2, 4]
            .iter()
            .map(|&i| cell_key(&p.pos[i], &lo, 1.0))
            .collect();
        assert!(keys.windows(2).all(|w| w[0] <= w[1]), "{keys:?}");
        // every field moved together, and the maps are inverse
        for new in 0..p.len() {
            let old = r.old_of_new[new] as usize;
            assert_eq!(p.pos[new], before.pos[old]);
            assert_eq!(p.pressure[new], before.pressure[old]);
            assert_eq!(r.new_of_old[old] as usize, new);
        }
        // a sorted set does not move again
        assert!(!r.apply(&mut p, 1.0));
    }
}
