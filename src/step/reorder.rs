//! Particle reordering along the cells, so that neighbours lie close in memory: the cell index
//! order of cells one l0 wide on the lattice (the builder's own order, rows then layers), that
//! order within columns a few cells wide (for long tanks), or the Morton order of the
//! neighbour-search cells. Only the fluid slots are permuted among
//! themselves: solid particles keep their indices, so body member lists and solid probes stay
//! valid. The lattice order of particles stored in another order is recovered by a counting
//! sort of their rows (the order the pressure solver's aggregation visits its unknowns in).

use crate::dim::Vector;
use crate::method::{COLUMN, ParticleOrder};
use crate::neighbours::sort_by_bucket;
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

/// The cell index of coordinates `c` (each below 2^(64/D)): x fastest, the last axis slowest.
fn cell_index<const D: usize>(c: [u64; D]) -> u64 {
    let bits = 64 / D as u32;
    c.iter().rev().fold(0u64, |key, &ck| (key << bits) | ck)
}

/// The key of [`ParticleOrder::Columns`] for the cell `c` (each coordinate below 2^(64/D)):
/// the column of the horizontal coordinates (x fastest), then the vertical coordinate, then
/// the horizontal ones within the column (x fastest).
fn column_index<const D: usize>(c: [u64; D]) -> u64 {
    // the coordinate within a column is its low bits
    const { assert!(COLUMN.is_power_of_two() && COLUMN > 1) };
    let bits = 64 / D as u32;
    let inner = COLUMN.trailing_zeros();
    let mut key = 0u64;
    for &ck in c[..D - 1].iter().rev() {
        key = (key << (bits - inner)) | (ck >> inner);
    }
    key = (key << bits) | c[D - 1];
    for &ck in c[..D - 1].iter().rev() {
        key = (key << inner) | (ck & (COLUMN - 1));
    }
    key
}

/// What the sort keys are made from: the order and the two cell widths it may use.
#[derive(Debug, Clone, Copy)]
pub struct SortKeys {
    pub order: ParticleOrder,
    /// The lattice spacing (m).
    pub l0: f64,
    /// The neighbour-search cell width (m).
    pub search_cell: f64,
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
    /// The permutation's cycles, one after another (each index followed by the one it takes
    /// its particle from), and where each cycle starts: every field is permuted in place along
    /// them, with no buffer allocated in the time-step loop.
    cycles: Vec<u32>,
    cycle_start: Vec<usize>,
}

impl Reorder {
    /// Sort the fluid particles in the order `how` says, ties in their present order; returns
    /// whether any particle moved. The order is a pure function of the positions and the
    /// present order.
    pub fn apply<const D: usize>(&mut self, p: &mut Particles<D>, how: SortKeys) -> bool {
        let n = p.len();
        let fluid = p
            .pos
            .iter()
            .zip(&p.kind)
            .filter(|(_, k)| **k == Kind::Fluid);
        let lo = lowest_corner(fluid.map(|(x, _)| x));
        // lattice and columns: cells l0 wide whose centres are the builder's lattice points
        // (k + 1/2) l0, counted from the one holding `lo`; Morton: search cells counted from
        // `lo`
        let (origin, cell) = match how.order {
            ParticleOrder::Lattice | ParticleOrder::Columns => {
                (lo.map(|v| (v / how.l0).floor() * how.l0), how.l0)
            }
            ParticleOrder::Morton => (lo, how.search_cell),
        };
        self.slots.clear();
        self.keys.clear();
        for i in 0..n {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            self.slots.push(i as u32);
            let c = cell_coords(&p.pos[i], &origin, cell);
            let key = match how.order {
                ParticleOrder::Lattice => cell_index(c),
                ParticleOrder::Morton => morton(c),
                ParticleOrder::Columns => column_index(c),
            };
            self.keys.push((key, i as u32));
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
        // the cycles of the permutation; `new_of_old` marks the indices already in one (the
        // map is rebuilt below)
        self.cycles.clear();
        self.cycle_start.clear();
        self.new_of_old.clear();
        self.new_of_old.resize(n, u32::MAX);
        for i in 0..n {
            if self.new_of_old[i] != u32::MAX || self.old_of_new[i] as usize == i {
                continue;
            }
            self.cycle_start.push(self.cycles.len());
            let mut j = i;
            loop {
                self.new_of_old[j] = 0;
                self.cycles.push(j as u32);
                j = self.old_of_new[j] as usize;
                if j == i {
                    break;
                }
            }
        }
        self.cycle_start.push(self.cycles.len());
        for (new, &old) in self.old_of_new.iter().enumerate() {
            self.new_of_old[old as usize] = new as u32;
        }
        let cycles = Cycles {
            order: &self.cycles,
            start: &self.cycle_start,
        };
        cycles.permute(&mut p.pos);
        cycles.permute(&mut p.vel);
        cycles.permute(&mut p.kind);
        cycles.permute(&mut p.body);
        cycles.permute(&mut p.normal);
        cycles.permute(&mut p.pressure);
        cycles.permute(&mut p.n);
        cycles.permute(&mut p.surface);
        cycles.permute(&mut p.carrier);
        true
    }
}

/// The least finite coordinate of the positions `xs` along each axis (infinite where none is).
fn lowest_corner<'a, const D: usize>(xs: impl Iterator<Item = &'a Vector<D>>) -> Vector<D> {
    let mut lo = [f64::INFINITY; D];
    for x in xs {
        for (l, &v) in lo.iter_mut().zip(x) {
            if v.is_finite() {
                *l = l.min(v);
            }
        }
    }
    lo
}

/// The lattice order of items stored in another order (the order the `cg-sa` pressure
/// solver's aggregation visits the unknowns in): the items sorted by their lattice row, the
/// cells l0 wide of [`ParticleOrder::Lattice`] with every coordinate but x (the vertical one
/// slowest), ties in their present order. Of the fluid stored in the columns order that is
/// the lattice order itself: a row's cells follow each other column by column, in x within
/// each. A counting sort, O(n) (a comparison sort where the rows would outnumber the items).
#[derive(Debug, Clone, Default)]
pub struct LatticeRows {
    /// The counting sort's: each item's row, the rows' offsets, its scratch.
    bucket_of: Vec<u32>,
    start: Vec<u32>,
    counts: Vec<u32>,
    keys: Vec<(u64, u32)>,
}

/// Most row buckets of the counting sort per item (beyond them a comparison sort).
const ROWS_PER_ITEM: usize = 4;

impl LatticeRows {
    /// Write into `out` the indices 0..items.len() of `items` (particles, positions `pos`) in
    /// the lattice order of their rows, cells `l0` wide.
    pub fn order<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        items: &[u32],
        l0: f64,
        out: &mut Vec<u32>,
    ) {
        self.order_with_limit(pos, items, l0, ROWS_PER_ITEM * items.len() + 1024, out);
    }

    /// [`LatticeRows::order`], by a counting sort when the rows number at most `max_rows`.
    fn order_with_limit<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        items: &[u32],
        l0: f64,
        max_rows: usize,
        out: &mut Vec<u32>,
    ) {
        out.clear();
        let lo = lowest_corner(items.iter().map(|&i| &pos[i as usize]));
        let origin = lo.map(|v| {
            if v.is_finite() {
                (v / l0).floor() * l0
            } else {
                0.0
            }
        });
        let row_of = |i: u32| {
            let mut c = cell_coords(&pos[i as usize], &origin, l0);
            c[0] = 0;
            c
        };
        // the extent of the rows along each axis but x, and their number
        let mut extent = [1u64; D];
        for &i in items {
            for (e, &c) in extent.iter_mut().zip(&row_of(i)) {
                *e = (*e).max(c + 1);
            }
        }
        let rows = extent[1..]
            .iter()
            .try_fold(1usize, |r, &e| r.checked_mul(usize::try_from(e).ok()?));
        let bucket = |c: [u64; D]| {
            let mut b = 0u64;
            for d in (1..D).rev() {
                b = b * extent[d] + c[d];
            }
            b as usize
        };
        match rows {
            Some(rows) if rows <= max_rows => {
                self.bucket_of.clear();
                self.bucket_of
                    .extend(items.iter().map(|&i| bucket(row_of(i)) as u32));
                sort_by_bucket(
                    &self.bucket_of,
                    rows,
                    &mut self.start,
                    out,
                    &mut self.counts,
                );
            }
            _ => {
                self.keys.clear();
                self.keys.extend(
                    items
                        .iter()
                        .enumerate()
                        .map(|(k, &i)| (cell_index(row_of(i)), k as u32)),
                );
                // the ties in k: stable
                self.keys.sort_unstable();
                out.extend(self.keys.iter().map(|&(_, k)| k));
            }
        }
    }
}

/// A permutation as its cycles: in each, index `order[k]` takes the value of `order[k + 1]`,
/// and the last the value of the first.
struct Cycles<'a> {
    order: &'a [u32],
    start: &'a [usize],
}

impl Cycles<'_> {
    /// `v[new] = v_old[old_of_new[new]]`, in place.
    fn permute<T: Copy>(&self, v: &mut [T]) {
        for w in self.start.windows(2) {
            let c = &self.order[w[0]..w[1]];
            let first = v[c[0] as usize];
            for k in 1..c.len() {
                v[c[k - 1] as usize] = v[c[k] as usize];
            }
            v[c[c.len() - 1] as usize] = first;
        }
    }
}

/// The coordinates of the cell (`cell` wide, counted from `lo`) holding `x`.
fn cell_coords<const D: usize>(x: &Vector<D>, lo: &Vector<D>, cell: f64) -> [u64; D] {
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
    c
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
    fn cell_index_runs_x_fastest() {
        assert_eq!(cell_index::<2>([3, 0]), 3);
        assert_eq!(cell_index::<2>([0, 1]), 1 << 32);
        assert!(cell_index::<3>([5, 0, 0]) < cell_index::<3>([0, 1, 0]));
        assert!(cell_index::<3>([0, 7, 0]) < cell_index::<3>([0, 0, 1]));
    }

    #[test]
    fn column_index_runs_x_fastest_within_a_column_then_up_then_to_the_next_column() {
        let w = COLUMN;
        // 2D: along a row within the column, then up, then the next column
        assert!(column_index::<2>([w - 2, 0]) < column_index::<2>([w - 1, 0]));
        assert!(column_index::<2>([w - 1, 0]) < column_index::<2>([0, 1]));
        assert!(column_index::<2>([w - 1, 1000]) < column_index::<2>([w, 0]));
        assert!(column_index::<2>([3 * w + 5, 7]) < column_index::<2>([3 * w + 6, 7]));
        // a row's neighbour one up is w places on in a full column
        assert_eq!(
            column_index::<2>([5, 1]) - column_index::<2>([5, 0]),
            1 << COLUMN.trailing_zeros()
        );
        // 3D: x, then y within the column, then up, then the next column along x, then y
        assert!(column_index::<3>([w - 1, 0, 0]) < column_index::<3>([0, 1, 0]));
        assert!(column_index::<3>([w - 1, w - 1, 0]) < column_index::<3>([0, 0, 1]));
        assert!(column_index::<3>([w - 1, w - 1, 500]) < column_index::<3>([w, 0, 0]));
        assert!(column_index::<3>([50 * w, w - 1, 500]) < column_index::<3>([0, w, 0]));
        // the largest coordinates keep their order (no bits lost)
        let top2 = (1u64 << 32) - 1;
        assert!(column_index::<2>([top2 - 1, top2]) < column_index::<2>([top2, top2]));
        let top3 = (1u64 << 21) - 1;
        assert!(column_index::<3>([top3, top3, top3 - 1]) < column_index::<3>([top3, top3, top3]));
        assert!(column_index::<3>([top3 - w, top3, top3]) < column_index::<3>([top3, top3, 0]));
    }

    fn how(order: ParticleOrder) -> SortKeys {
        SortKeys {
            order,
            l0: 1.0,
            search_cell: 1.0,
        }
    }

    #[test]
    fn fluid_is_sorted_and_solids_stay() {
        for order in [
            ParticleOrder::Lattice,
            ParticleOrder::Morton,
            ParticleOrder::Columns,
        ] {
            let mut p = Particles::<2>::default();
            // solids at 0 and 3, fluid in reverse spatial order elsewhere
            p.push([5.0, 0.0], Kind::Wall, 0, [0.0, 1.0]);
            p.push([3.5, 3.5], Kind::Fluid, -1, [0.0; 2]);
            p.push([2.5, 2.5], Kind::Fluid, -1, [0.0; 2]);
            p.push([6.0, 0.0], Kind::Dummy, 0, [0.0, 1.0]);
            p.push([0.5, 0.5], Kind::Fluid, -1, [0.0; 2]);
            for (i, pr) in p.pressure.iter_mut().enumerate() {
                *pr = i as f64;
            }
            let before = p.clone();
            let mut r = Reorder::default();
            assert!(r.apply(&mut p, how(order)));
            assert_eq!(p.pos[0], [5.0, 0.0]);
            assert_eq!(p.pos[3], [6.0, 0.0]);
            let fluid: Vec<[f64; 2]> = [1, 2, 4].iter().map(|&i| p.pos[i]).collect();
            assert_eq!(fluid, [[0.5, 0.5], [2.5, 2.5], [3.5, 3.5]], "{order:?}");
            // every field moved together, and the maps are inverse
            for new in 0..p.len() {
                let old = r.old_of_new[new] as usize;
                assert_eq!(p.pos[new], before.pos[old]);
                assert_eq!(p.pressure[new], before.pressure[old]);
                assert_eq!(r.new_of_old[old] as usize, new);
            }
            // a sorted set does not move again
            assert!(!r.apply(&mut p, how(order)));
        }
    }

    #[test]
    fn the_lattice_order_is_the_builders_and_takes_back_a_drifted_particle() {
        // a 5 x 3 block filled x fastest, as the builder does, away from the origin
        let l0 = 0.01;
        let mut p = Particles::<2>::default();
        for k in 0..3 {
            for i in 0..5 {
                let x = [(i as f64 + 30.5) * l0, (k as f64 + 7.5) * l0];
                p.push(x, Kind::Fluid, -1, [0.0; 2]);
            }
        }
        let how = SortKeys {
            order: ParticleOrder::Lattice,
            l0,
            search_cell: 2.1 * l0,
        };
        let mut r = Reorder::default();
        assert!(
            !r.apply(&mut p, how),
            "the builder's lattice is already in order"
        );
        // jiggled by up to 0.4 l0 it stays in order
        for (i, x) in p.pos.iter_mut().enumerate() {
            x[0] += 0.4 * l0 * ((i * 7 % 5) as f64 / 2.0 - 1.0);
            x[1] -= 0.4 * l0 * ((i * 3 % 5) as f64 / 2.0 - 1.0);
        }
        assert!(!r.apply(&mut p, how));
        // particle 2 (row 0) drifts up into row 1, between its particles 6 and 7
        p.pos[2] = [32.6 * l0, 8.4 * l0];
        assert!(r.apply(&mut p, how));
        assert_eq!(r.new_of_old[2], 6);
        assert_eq!(&r.old_of_new[4..7], &[5, 6, 2]);
    }

    /// Fluid on a jiggled nx x ny (x nz) lattice, l0 = 0.01, away from the origin, stored in
    /// the columns order by the reorder; its lattice order by the full cell key.
    fn columns_stored<const D: usize>(extent: [usize; D]) -> (Particles<D>, Vec<u32>) {
        let l0 = 0.01;
        let mut p = Particles::<D>::default();
        let total: usize = extent.iter().product();
        let noise = |k: usize, d: usize| ((k * 7 + d * 13) % 9) as f64 / 9.0 * 0.8 - 0.4;
        for k in 0..total {
            let mut c = [0usize; D];
            let mut r = k;
            for d in 0..D {
                c[d] = r % extent[d];
                r /= extent[d];
            }
            let x = std::array::from_fn(|d| (c[d] as f64 + 12.5 + noise(k, d)) * l0);
            p.push(x, Kind::Fluid, -1, [0.0; D]);
        }
        let how = SortKeys {
            order: ParticleOrder::Columns,
            l0,
            search_cell: 2.1 * l0,
        };
        assert!(Reorder::default().apply(&mut p, how));
        let origin = [12.0 * l0; D];
        let mut lattice: Vec<(u64, u32)> = (0..total)
            .map(|i| (cell_index(cell_coords(&p.pos[i], &origin, l0)), i as u32))
            .collect();
        lattice.sort_unstable();
        (p, lattice.into_iter().map(|(_, i)| i).collect())
    }

    #[test]
    fn lattice_rows_give_back_the_lattice_order_of_the_columns_order() {
        let mut rows = LatticeRows::default();
        let mut out = Vec::new();
        // 2D: three columns and a part; 3D: two by two columns and parts, three layers
        let (p2, lattice2) = columns_stored::<2>([3 * COLUMN as usize + 5, 6]);
        let items: Vec<u32> = (0..p2.len() as u32).collect();
        assert_ne!(items, lattice2, "stored in another order");
        rows.order(&p2.pos, &items, 0.01, &mut out);
        assert_eq!(out, lattice2);
        let (p3, lattice3) = columns_stored::<3>([COLUMN as usize + 3, COLUMN as usize + 2, 3]);
        let items: Vec<u32> = (0..p3.len() as u32).collect();
        assert_ne!(items, lattice3, "stored in another order");
        rows.order(&p3.pos, &items, 0.01, &mut out);
        assert_eq!(out, lattice3);
        // the items' indices (not the particles'): every other particle, backwards
        let some: Vec<u32> = (0..p3.len() as u32).rev().step_by(2).collect();
        rows.order(&p3.pos, &some, 0.01, &mut out);
        let keys: Vec<u32> = out.iter().map(|&k| some[k as usize]).collect();
        // within a row the items keep their present order (here x descending)
        let row = |i: u32| {
            let x = p3.pos[i as usize];
            [2, 1].map(|d| (x[d] / 0.01).floor() as i64)
        };
        assert!(keys.windows(2).all(|w| row(w[0]) <= row(w[1])));
        let mut sorted = keys.clone();
        sorted.sort_by_key(|&i| (row(i), std::cmp::Reverse(i)));
        assert_eq!(keys, sorted);
    }

    #[test]
    fn lattice_rows_sort_the_same_without_buckets_and_bear_a_far_particle() {
        let (mut p, _) = columns_stored::<3>([40, 5, 4]);
        let items: Vec<u32> = (0..p.len() as u32).collect();
        let mut rows = LatticeRows::default();
        let (mut counted, mut compared) = (Vec::new(), Vec::new());
        rows.order_with_limit(&p.pos, &items, 0.01, usize::MAX, &mut counted);
        rows.order_with_limit(&p.pos, &items, 0.01, 0, &mut compared);
        assert_eq!(counted, compared);
        // a particle a kilometre up and one not a number: too many rows for buckets, and no
        // panic; the far one comes last
        let far = 17;
        p.pos[far][2] = 1000.0;
        p.pos[3] = [f64::NAN; 3];
        rows.order(&p.pos, &items, 0.01, &mut counted);
        assert_eq!(*counted.last().unwrap(), far as u32);
        let mut seen = counted.clone();
        seen.sort_unstable();
        assert_eq!(seen, items, "a permutation of the items");
    }
}
