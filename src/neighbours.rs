//! Exact cell-list neighbour search: every pair closer than the search radius, in flat CSR arrays.
//!
//! Cells are at least the search radius wide, so the 3^D cells around a particle's own cell hold
//! all its neighbours. Coordinates outside the grid are clamped to the border cells; clamping
//! never separates two points by more than one cell, so the search stays exact for stray
//! particles too. The candidates of a run of cells are tested four at a time where the CPU has
//! AVX2 (the same pairs and bits as one at a time).

use crate::dim::Vector;
use crate::kernel::Kernel;
use crate::pieces;
use crate::rows::RowBuilder;
use crate::weights::PairWeights;
use rayon::prelude::*;

/// The precision a listed distance is stored in (each computed in double precision and
/// rounded once).
pub type Distance = f32;

/// Neighbours of every particle within `radius`, both directions (i sees j and j sees i).
#[derive(Debug, Clone, Default)]
pub struct NeighbourList {
    /// Search radius (m): pairs with distance strictly below it are listed.
    pub radius: f64,
    /// `start[i]..start[i + 1]` indexes the neighbours of particle i.
    pub start: Vec<usize>,
    /// Neighbour index j.
    pub j: Vec<u32>,
    /// Distance |r_j - r_i|, computed in double precision and stored in single (4 bytes a
    /// pair fewer: the list is the largest array of a run); read through
    /// [`NeighbourList::dist`].
    pub r: Vec<Distance>,
    /// The kernel weights of the pairs, once [`NeighbourList::weigh`] made them (forgotten
    /// when the list or its distances change).
    weights: PairWeights,
    // reusable buffers
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    sorted: Vec<u32>,
    /// The counting sort's counts (parts x cells).
    counts: Vec<u32>,
    /// The positions in cell order, axis by axis: `sorted_pos[k * n + s]` is axis k of
    /// particle `sorted[s]` (a run of cells is D contiguous slices, read four at a time).
    sorted_pos: Vec<f64>,
    /// Per cell: whether it holds a source particle of [`NeighbourList::rebuild_near`].
    cell_has_source: Vec<bool>,
    /// The row builds; each task's scratch holds its row's squared distances.
    rows: RowBuilder<Vec<f64>, Distance>,
}

impl NeighbourList {
    pub fn new(radius: f64) -> Self {
        Self {
            radius,
            ..Default::default()
        }
    }

    /// Neighbour range of particle i.
    #[inline(always)]
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i]..self.start[i + 1]
    }

    /// The neighbours of particle i with their distances, `(j, r_ij)`, in the listed order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let q = self.range(i);
        self.j[q.clone()]
            .iter()
            .zip(&self.r[q])
            .map(|(&j, &r)| (j as usize, f64::from(r)))
    }

    /// The neighbours of particle i with their distances and weights, `(j, r_ij, W(r_ij))`,
    /// of kernel `k`: cached by [`NeighbourList::weigh`], else computed here.
    #[inline(always)]
    pub fn of_w<'a>(
        &'a self,
        i: usize,
        k: &'a Kernel,
    ) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
        self.weighted(i, self.weights.w_of(k), move |r| k.w(r))
    }

    /// The neighbours of particle i with `(j, r_ij, W(r_ij) / r_ij^2)` of kernel `k`.
    #[inline(always)]
    pub fn of_w_over_r2<'a>(
        &'a self,
        i: usize,
        k: &'a Kernel,
    ) -> impl Iterator<Item = (usize, f64, f64)> + 'a {
        self.weighted(i, self.weights.w_over_r2_of(k), move |r| k.w_over_r2(r))
    }

    /// The pairs of particle i with the weights of `cache` (all the list's pairs), or of
    /// `weight` where there is none.
    #[inline(always)]
    fn weighted<'a, F: Fn(f64) -> f64 + 'a>(
        &'a self,
        i: usize,
        cache: Option<&'a [f64]>,
        weight: F,
    ) -> WeightedPairs<'a, F> {
        let q = self.range(i);
        WeightedPairs {
            j: self.j[q.clone()].iter(),
            w: cache.map_or(&[][..], |c| &c[q.clone()]).iter(),
            r: self.r[q].iter(),
            weight,
        }
    }

    /// Cache the weights of every listed pair for the kernels `small` and `lap`
    /// ([`PairWeights::weigh`]); until the list or its distances change, [`NeighbourList::of_w`]
    /// and [`NeighbourList::of_w_over_r2`] read them.
    pub fn weigh(&mut self, small: &Kernel, lap: &Kernel) {
        self.weigh_within(small, lap, crate::weights::MAX_CACHED_BYTES);
    }

    /// [`NeighbourList::weigh`] with the memory bound `max_bytes` in place of
    /// [`crate::weights::MAX_CACHED_BYTES`].
    pub fn weigh_within(&mut self, small: &Kernel, lap: &Kernel, max_bytes: usize) {
        self.weights.weigh(&self.r, small, lap, max_bytes);
    }

    /// The cached weights ([`NeighbourList::weigh`]).
    pub fn weights(&self) -> &PairWeights {
        &self.weights
    }

    /// The distance of listed pair `q` (an index of `range`).
    #[inline(always)]
    pub fn dist(&self, q: usize) -> f64 {
        f64::from(self.r[q])
    }

    pub fn pairs(&self) -> usize {
        self.j.len()
    }

    /// Rebuild the list for the given positions.
    pub fn rebuild<const D: usize>(&mut self, pos: &[Vector<D>]) {
        self.build(pos, None::<(fn(usize) -> bool, fn(usize) -> bool)>, |_| {
            false
        });
    }

    /// Rebuild the list, leaving empty the row of every particle with `optional(i)` that has no
    /// particle with `source(j)` within the radius (e.g. a dummy particle far from any fluid,
    /// whose neighbours nothing reads). Every other row is the exact one; the rows kept still
    /// list the particles whose rows are empty. A particle with `absent(i)` is in no row and
    /// has an empty one (fluid taken out of the flow).
    pub fn rebuild_near<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        optional: impl Fn(usize) -> bool + Sync,
        source: impl Fn(usize) -> bool + Sync,
        absent: impl Fn(usize) -> bool + Sync,
    ) {
        self.build(pos, Some((optional, source)), absent);
    }

    fn build<const D: usize, O, S, A>(
        &mut self,
        pos: &[Vector<D>],
        prune: Option<(O, S)>,
        absent: A,
    ) where
        O: Fn(usize) -> bool + Sync,
        S: Fn(usize) -> bool + Sync,
        A: Fn(usize) -> bool + Sync,
    {
        self.weights.invalidate();
        let n = pos.len();
        let grid = Grid::<D>::fit(pos, self.radius);
        // counting sort of particles by cell; the absent ones go to a last bucket, which no
        // cell's adjacent runs reach
        self.cell_of.resize(n, 0);
        self.cell_of
            .par_iter_mut()
            .zip(pos.par_iter())
            .enumerate()
            .with_min_len(4096)
            .for_each(|(i, (c, p))| {
                *c = if absent(i) {
                    grid.total as u32
                } else {
                    grid.cell(p) as u32
                }
            });
        sort_by_bucket(
            &self.cell_of,
            grid.total + 1,
            &mut self.cell_start,
            &mut self.sorted,
            &mut self.counts,
        );
        // the cells holding a source particle
        self.cell_has_source.clear();
        if let Some((_, source)) = &prune {
            let (cell_start, sorted) = (&self.cell_start, &self.sorted);
            (0..grid.total + 1)
                .into_par_iter()
                .with_min_len(1024)
                .map(|c| {
                    let run = cell_start[c] as usize..cell_start[c + 1] as usize;
                    sorted[run].iter().any(|&i| source(i as usize))
                })
                .collect_into_vec(&mut self.cell_has_source);
        }
        // the positions in cell order: each run of cells below is one contiguous slice
        let sorted = &self.sorted;
        self.sorted_pos.resize(n * D, 0.0);
        if n > 0 {
            self.sorted_pos
                .par_chunks_exact_mut(n)
                .enumerate()
                .for_each(|(k, axis)| {
                    axis.par_chunks_mut(pieces::PIECE)
                        .zip(sorted.par_chunks(pieces::PIECE))
                        .for_each(|(xs, is)| {
                            for (x, &i) in xs.iter_mut().zip(is) {
                                *x = pos[i as usize][k];
                            }
                        });
                });
        }
        // search, row by row in parallel, each particle's neighbours in ascending index order
        let r2max = self.radius * self.radius;
        let (cell_of, cell_start, sorted) = (&self.cell_of, &self.cell_start, &self.sorted);
        let sorted_pos = &self.sorted_pos;
        let has_source = &self.cell_has_source;
        let simd = simd_available();
        self.rows.build_with(
            n,
            |d2, i, js, rs| {
                if cell_of[i] as usize == grid.total {
                    return;
                }
                let before = js.len();
                let pruned = prune.as_ref().filter(|(optional, _)| optional(i));
                if pruned.is_some() {
                    let mut near = false;
                    grid.for_each_adjacent_run(cell_of[i] as usize, |lo, hi| {
                        near |= has_source[lo..=hi].iter().any(|&h| h);
                    });
                    if !near {
                        return;
                    }
                }
                let pi = &pos[i];
                d2.clear();
                grid.for_each_adjacent_run(cell_of[i] as usize, |lo, hi| {
                    let (a, b) = (cell_start[lo] as usize, cell_start[hi + 1] as usize);
                    let near = std::array::from_fn(|k| &sorted_pos[k * n + a..k * n + b]);
                    keep_within(r2max, i as u32, pi, &sorted[a..b], near, js, d2, simd);
                });
                // the squared distances kept become distances, rounded once
                rs.extend(d2.iter().map(|&r2| r2.sqrt() as Distance));
                if let Some((_, source)) = pruned
                    && !js[before..].iter().any(|&j| source(j as usize))
                {
                    js.truncate(before);
                    rs.truncate(before);
                    return;
                }
                sort_pairs(&mut js[before..], &mut rs[before..]);
            },
            &mut self.start,
            &mut self.j,
            &mut self.r,
        );
    }

    /// Recompute the distances of the listed pairs after small moves of the particles: those
    /// of the pairs with a particle that `moved` (the others are the distances as listed).
    pub fn refresh_distances<const D: usize>(&mut self, pos: &[Vector<D>], moved: &[bool]) {
        self.weights.invalidate();
        let start = &self.start;
        let j = &self.j;
        self.r.par_chunks_mut(4096).enumerate().for_each(|(c, rs)| {
            let lo = c * 4096;
            // find the particle owning entry lo
            let mut i = start.partition_point(|&s| s <= lo) - 1;
            for (k, r) in rs.iter_mut().enumerate() {
                let p = lo + k;
                while start[i + 1] <= p {
                    i += 1;
                }
                let jp = j[p] as usize;
                if moved[i] || moved[jp] {
                    *r = crate::dim::norm(&crate::dim::sub(&pos[jp], &pos[i])) as Distance;
                }
            }
        });
    }
}

/// The pairs of one particle with their weights: read from the cache where it holds them
/// (`w` as long as the pairs), else computed by `weight` (`w` empty).
pub struct WeightedPairs<'a, F> {
    j: std::slice::Iter<'a, u32>,
    r: std::slice::Iter<'a, Distance>,
    w: std::slice::Iter<'a, f64>,
    weight: F,
}

impl<F: Fn(f64) -> f64> Iterator for WeightedPairs<'_, F> {
    type Item = (usize, f64, f64);

    #[inline(always)]
    fn next(&mut self) -> Option<(usize, f64, f64)> {
        let j = *self.j.next()?;
        let r = f64::from(*self.r.next()?);
        let w = match self.w.next() {
            Some(&w) => w,
            None => (self.weight)(r),
        };
        Some((j as usize, r, w))
    }
}

/// Stable counting sort of the items 0..n (particles by cell; unknowns by lattice row in
/// [`LatticeRows`](crate::step::reorder::LatticeRows)) by their bucket `bucket_of[i]` (<
/// `buckets`): `start` the `buckets + 1` offsets, `sorted` the items, bucket by bucket in
/// ascending order. The items are counted and placed in contiguous parts in parallel, each part's
/// run of a bucket after the runs of the parts before it, so the result is the same for any
/// number of parts (threads). `counts` is scratch (parts x buckets).
pub(crate) fn sort_by_bucket(
    bucket_of: &[u32],
    buckets: usize,
    start: &mut Vec<u32>,
    sorted: &mut Vec<u32>,
    counts: &mut Vec<u32>,
) {
    let n = bucket_of.len();
    let parts = rayon::current_num_threads().clamp(1, n.div_ceil(4096).max(1));
    let per = n.div_ceil(parts).max(1);
    counts.clear();
    counts.resize(parts * buckets, 0);
    counts
        .par_chunks_mut(buckets)
        .zip(bucket_of.par_chunks(per))
        .for_each(|(count, part)| {
            for &b in part {
                count[b as usize] += 1;
            }
        });
    // each part's first slot in each bucket, and the buckets' offsets
    start.clear();
    start.resize(buckets + 1, 0);
    let mut next = 0u32;
    for (b, s) in start[..buckets].iter_mut().enumerate() {
        *s = next;
        for k in 0..parts {
            let c = &mut counts[k * buckets + b];
            let here = *c;
            *c = next;
            next += here;
        }
    }
    start[buckets] = next;
    sorted.clear();
    sorted.resize(n, 0);
    let out = SharedSlots(sorted.as_mut_ptr());
    counts
        .par_chunks_mut(buckets)
        .zip(bucket_of.par_chunks(per))
        .enumerate()
        .for_each(|(k, (slot, part))| {
            let out = &out;
            for (q, &b) in part.iter().enumerate() {
                let s = &mut slot[b as usize];
                // SAFETY: part k's particles of bucket b go to the slots from its first one
                // (set above) on, up to the next part's first one: every slot below n is
                // written by exactly one particle of one part.
                unsafe { out.0.add(*s as usize).write((k * per + q) as u32) };
                *s += 1;
            }
        });
}

/// The result of [`sort_by_bucket`], written from parallel parts at disjoint slots.
struct SharedSlots(*mut u32);
// SAFETY: the parts write disjoint slots (see `sort_by_bucket`).
unsafe impl Sync for SharedSlots {}

/// Whether [`keep_within`] may take four candidates at a time (AVX2, and POPCNT for the count
/// kept).
fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("popcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// Append to `js` the candidates closer than `sqrt(r2max)` to `pi` (other than `i` itself) and
/// to `rs` their squared distances; `near[k][s]` is axis k of candidate s. Branch-free: every
/// candidate is written at the end and kept by advancing the lengths, so an unpredictable hit
/// costs no misprediction; with `simd` ([`simd_available`]) four candidates a turn, kept ones packed
/// by a permutation. Either way the same pairs and the same bits (no fused multiply-add).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn keep_within<const D: usize>(
    r2max: f64,
    i: u32,
    pi: &Vector<D>,
    candidates: &[u32],
    near: [&[f64]; D],
    js: &mut Vec<u32>,
    rs: &mut Vec<f64>,
    simd: bool,
) {
    let len = candidates.len();
    assert!(near.iter().all(|x| x.len() == len));
    js.reserve(len);
    rs.reserve(len);
    let (j0, r0) = (js.len(), rs.len());
    // SAFETY: both vectors hold at least `len` slots past their lengths (reserved above)
    let (jp, rp) = unsafe { (js.as_mut_ptr().add(j0), rs.as_mut_ptr().add(r0)) };
    let (mut from, mut kept) = (0, 0);
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: AVX2 and POPCNT are present (`simd`); `near` holds `len` coordinates an
        // axis; `len` slots past `jp` and `rp`
        (from, kept) = unsafe { keep_within_avx2(r2max, i, pi, candidates, &near, jp, rp) };
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    for s in from..len {
        let mut d2 = 0.0;
        for k in 0..D {
            let d = near[k][s] - pi[k];
            d2 += d * d;
        }
        let jj = candidates[s];
        // SAFETY: `kept <= s < len`, within the slots reserved
        unsafe {
            jp.add(kept).write(jj);
            rp.add(kept).write(d2);
        }
        kept += usize::from(d2 < r2max && jj != i);
    }
    // SAFETY: the `kept` slots past each length were written above.
    unsafe {
        js.set_len(j0 + kept);
        rs.set_len(r0 + kept);
    }
}

/// The lanes a 4-bit mask keeps, packed to the front: as 32-bit lanes of four u32 (`pairs`
/// false) or of four f64 (`pairs` true, two lanes each). The lanes past the kept ones are
/// written and overwritten by the next turn.
const fn packing(pairs: bool) -> [[i32; 8]; 16] {
    let mut t = [[0i32; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let (mut slot, mut lane) = (0usize, 0i32);
        while lane < 4 {
            if (m >> lane) & 1 == 1 {
                if pairs {
                    t[m][2 * slot] = 2 * lane;
                    t[m][2 * slot + 1] = 2 * lane + 1;
                } else {
                    t[m][slot] = lane;
                }
                slot += 1;
            }
            lane += 1;
        }
        m += 1;
    }
    t
}

static PACK_U32: [[i32; 8]; 16] = packing(false);
static PACK_F64: [[i32; 8]; 16] = packing(true);

/// [`keep_within`] four candidates a turn: the squared distances as the scalar loop computes
/// them (multiply, then add, axis by axis), the kept pairs packed by a permutation and
/// stored four at a time. Returns the candidates taken (a multiple of four) and the pairs kept.
///
/// # Safety
/// The CPU has AVX2 and POPCNT; every `near[k]` holds `candidates.len()` values; `jp` and
/// `rp` have `candidates.len()` writable slots.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,popcnt")]
unsafe fn keep_within_avx2<const D: usize>(
    r2max: f64,
    i: u32,
    pi: &Vector<D>,
    candidates: &[u32],
    near: &[&[f64]; D],
    jp: *mut u32,
    rp: *mut f64,
) -> (usize, usize) {
    use std::arch::x86_64::*;
    let len = candidates.len();
    let r2 = _mm256_set1_pd(r2max);
    let me = _mm_set1_epi32(i as i32);
    let centre: [__m256d; D] = std::array::from_fn(|k| _mm256_set1_pd(pi[k]));
    let (mut s, mut kept) = (0, 0);
    while s + 4 <= len {
        // SAFETY (this block): `s + 4 <= len` values are read from each slice; the stores
        // write four slots from `kept <= s`, so below `len`
        unsafe {
            let mut d2 = _mm256_setzero_pd();
            for k in 0..D {
                let d = _mm256_sub_pd(_mm256_loadu_pd(near[k].as_ptr().add(s)), centre[k]);
                d2 = _mm256_add_pd(d2, _mm256_mul_pd(d, d));
            }
            let j4 = _mm_loadu_si128(candidates.as_ptr().add(s).cast());
            let within = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(d2, r2));
            let own = _mm_movemask_ps(_mm_castsi128_ps(_mm_cmpeq_epi32(j4, me)));
            let m = (within & !own & 0xF) as usize;
            let dj = _mm256_loadu_si256(PACK_U32[m].as_ptr().cast());
            let dr = _mm256_loadu_si256(PACK_F64[m].as_ptr().cast());
            let js = _mm256_permutevar8x32_epi32(_mm256_castsi128_si256(j4), dj);
            let rs = _mm256_permutevar8x32_ps(_mm256_castpd_ps(d2), dr);
            _mm_storeu_si128(jp.add(kept).cast(), _mm256_castsi256_si128(js));
            _mm256_storeu_pd(rp.add(kept), _mm256_castps_pd(rs));
            kept += m.count_ones() as usize;
        }
        s += 4;
    }
    (s, kept)
}

/// Insertion sort of a short neighbour segment by index, keeping distances aligned.
fn sort_pairs(j: &mut [u32], r: &mut [Distance]) {
    for a in 1..j.len() {
        let (kj, kr) = (j[a], r[a]);
        let mut b = a;
        while b > 0 && j[b - 1] > kj {
            j[b] = j[b - 1];
            r[b] = r[b - 1];
            b -= 1;
        }
        j[b] = kj;
        r[b] = kr;
    }
}

/// A uniform grid of cells at least `radius` wide covering the particles.
#[derive(Debug, Clone, Copy)]
pub struct Grid<const D: usize> {
    origin: Vector<D>,
    cell: f64,
    dims: [usize; D],
    total: usize,
}

impl<const D: usize> Grid<D> {
    /// Fit a grid to the finite positions; cells grow if there would be too many of them.
    pub fn fit(pos: &[Vector<D>], radius: f64) -> Self {
        // the box of the finite coordinates, in parallel (a minimum and a maximum are the
        // same in any order)
        let (mut lo, mut hi) = pos
            .par_iter()
            .with_min_len(4096)
            .fold(
                || ([f64::INFINITY; D], [f64::NEG_INFINITY; D]),
                |(mut lo, mut hi), p| {
                    for k in 0..D {
                        if p[k].is_finite() {
                            lo[k] = lo[k].min(p[k]);
                            hi[k] = hi[k].max(p[k]);
                        }
                    }
                    (lo, hi)
                },
            )
            .reduce(
                || ([f64::INFINITY; D], [f64::NEG_INFINITY; D]),
                |(mut lo, mut hi), (l, h)| {
                    for k in 0..D {
                        lo[k] = lo[k].min(l[k]);
                        hi[k] = hi[k].max(h[k]);
                    }
                    (lo, hi)
                },
            );
        for k in 0..D {
            if lo[k] > hi[k] {
                lo[k] = 0.0;
                hi[k] = 0.0;
            }
        }
        let cap = (4 * pos.len() + 64) as f64;
        let mut cell = radius;
        loop {
            let mut total = 1.0;
            for k in 0..D {
                total *= ((hi[k] - lo[k]) / cell).floor() + 1.0;
            }
            if total <= cap {
                break;
            }
            cell *= (total / cap).powf(1.0 / D as f64).max(1.01);
        }
        let mut dims = [1usize; D];
        let mut total = 1;
        for k in 0..D {
            dims[k] = ((hi[k] - lo[k]) / cell).floor() as usize + 1;
            total *= dims[k];
        }
        Self {
            origin: lo,
            cell,
            dims,
            total,
        }
    }

    #[inline(always)]
    fn coord(&self, p: &Vector<D>, k: usize) -> usize {
        let c = ((p[k] - self.origin[k]) / self.cell).floor();
        // NaN casts to 0; out-of-range values clamp to the border cells
        (c.max(0.0) as usize).min(self.dims[k] - 1)
    }

    /// Linear cell index of a point.
    #[inline(always)]
    pub fn cell(&self, p: &Vector<D>) -> usize {
        let mut idx = 0;
        for k in (0..D).rev() {
            idx = idx * self.dims[k] + self.coord(p, k);
        }
        idx
    }

    /// Call `f(lo, hi)` for every run of adjacent cells (or cell `c` itself) along x: cells
    /// `lo..=hi` are consecutive in the linear index, so their particles are one slice of the
    /// cell-sorted list. 3^(D-1) runs, x fastest as the linear index.
    #[inline(always)]
    fn for_each_adjacent_run(&self, c: usize, mut f: impl FnMut(usize, usize)) {
        let mut coords = [0usize; D];
        let mut rest = c;
        for k in 0..D {
            coords[k] = rest % self.dims[k];
            rest /= self.dims[k];
        }
        let x = coords[0];
        let (xlo, xhi) = (x.saturating_sub(1), (x + 1).min(self.dims[0] - 1));
        let combos = 3usize.pow(D as u32 - 1);
        'outer: for code in 0..combos {
            let mut idx = 0;
            let mut cc = code;
            let mut digits = [0i64; D];
            for d in digits.iter_mut().skip(1) {
                *d = (cc % 3) as i64 - 1;
                cc /= 3;
            }
            for k in (1..D).rev() {
                let v = coords[k] as i64 + digits[k];
                if v < 0 || v >= self.dims[k] as i64 {
                    continue 'outer;
                }
                idx = idx * self.dims[k] + v as usize;
            }
            let row = idx * self.dims[0];
            f(row + xlo, row + xhi);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Four candidates a turn keep the pairs the scalar loop keeps, in its order, with its bits:
    /// every length 0..40 (whole turns and tails), candidates at, inside and beyond the radius,
    /// the particle itself among them, and a NaN coordinate (never kept).
    #[test]
    fn four_at_a_time_keep_what_one_at_a_time_keeps() {
        if !simd_available() {
            return;
        }
        let r2max = 0.25f64;
        let pi = [0.1, -0.2, 0.3];
        for len in 0..40usize {
            let cand: Vec<u32> = (0..len as u32).map(|c| (c * 7919) % 97).collect();
            let near: [Vec<f64>; 3] = std::array::from_fn(|k| {
                (0..len)
                    .map(|s| match (s + k) % 9 {
                        0 => pi[k] + 0.5,
                        4 if k == 1 => f64::NAN,
                        _ => pi[k] + ((s * 31 + k * 17) % 23) as f64 * 0.04 - 0.44,
                    })
                    .collect()
            });
            let near = [&near[0][..], &near[1][..], &near[2][..]];
            let me = cand.get(len / 2).copied().unwrap_or(0);
            let (mut j1, mut r1, mut j4, mut r4) = (vec![5], vec![0.5], vec![5], vec![0.5]);
            keep_within(r2max, me, &pi, &cand, near, &mut j1, &mut r1, false);
            keep_within(r2max, me, &pi, &cand, near, &mut j4, &mut r4, true);
            assert_eq!(j1, j4, "{len} candidates");
            let bits = |r: &[f64]| r.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&r1), bits(&r4), "{len} candidates");
            assert!(r1.iter().skip(1).all(|&d2| d2 < r2max));
            if len > 8 {
                assert!(
                    j1.len() > 1 && j1.len() < len,
                    "{len}: a mix kept and dropped"
                );
            }
        }
    }

    fn brute<const D: usize>(pos: &[Vector<D>], radius: f64) -> Vec<Vec<u32>> {
        (0..pos.len())
            .map(|i| {
                (0..pos.len())
                    .filter(|&j| {
                        j != i
                            && crate::dim::norm2(&crate::dim::sub(&pos[j], &pos[i]))
                                < radius * radius
                    })
                    .map(|j| j as u32)
                    .collect()
            })
            .collect()
    }

    fn check<const D: usize>(pos: Vec<Vector<D>>, radius: f64) {
        let mut list = NeighbourList::new(radius);
        list.rebuild(&pos);
        let expect = brute(&pos, radius);
        for (i, e) in expect.iter().enumerate() {
            let got: Vec<u32> = list.j[list.range(i)].to_vec();
            assert_eq!(&got, e, "particle {i}");
        }
    }

    /// `rebuild_near` with particles `k % 3 == 0` optional, `k % 5 == 0` sources and
    /// `k % 7 == 0` absent: an absent particle has an empty row and is in none, an optional row
    /// is empty exactly where no source is within the radius, and every other row is the
    /// brute-force one without the absent particles.
    fn check_near<const D: usize>(pos: Vec<Vector<D>>, radius: f64) {
        let (optional, source, absent) = (
            |i: usize| i.is_multiple_of(3),
            |j: usize| j.is_multiple_of(5) && !j.is_multiple_of(7),
            |k: usize| k.is_multiple_of(7),
        );
        let mut list = NeighbourList::new(radius);
        list.rebuild_near(&pos, optional, source, absent);
        let mut expect = brute(&pos, radius);
        for e in expect.iter_mut() {
            e.retain(|&j| !absent(j as usize));
        }
        for (i, e) in expect.iter().enumerate() {
            let got: Vec<u32> = list.j[list.range(i)].to_vec();
            let near_source = e.iter().any(|&j| source(j as usize));
            if absent(i) {
                assert!(
                    got.is_empty(),
                    "particle {i}: absent, an empty row expected"
                );
            } else if optional(i) && !near_source {
                assert!(got.is_empty(), "particle {i}: an empty row expected");
            } else {
                assert_eq!(&got, e, "particle {i}");
            }
            for q in list.range(i) {
                let d = crate::dim::norm(&crate::dim::sub(&pos[list.j[q] as usize], &pos[i]));
                assert_eq!(list.r[q], d as Distance, "distance {i}-{}", list.j[q]);
            }
        }
    }

    /// After every third particle moves a little, refreshing the pairs of the moved ones gives
    /// every listed pair its distance at the new positions, to the bit.
    fn check_refresh<const D: usize>(pos: Vec<Vector<D>>, radius: f64) {
        let mut list = NeighbourList::new(radius);
        list.rebuild(&pos);
        let moved: Vec<bool> = (0..pos.len()).map(|i| i.is_multiple_of(3)).collect();
        let mut new = pos.clone();
        for (i, x) in new.iter_mut().enumerate() {
            if moved[i] {
                x[0] += 1e-3 * radius * (i as f64).sin();
            }
        }
        list.refresh_distances(&new, &moved);
        for i in 0..new.len() {
            for q in list.range(i) {
                let d = crate::dim::norm(&crate::dim::sub(&new[list.j[q] as usize], &new[i]));
                assert_eq!(list.r[q], d as Distance, "distance {i}-{}", list.j[q]);
            }
        }
    }

    proptest! {
        #[test]
        fn a_refresh_of_the_moved_pairs_gives_every_distance(pts in proptest::collection::vec((-1.0f64..1.0, 0.0f64..0.3, -0.5f64..2.0), 0..300), radius in 0.02f64..0.6) {
            check_refresh::<3>(pts.iter().map(|&(x, y, z)| [x, y, z]).collect(), radius);
            check_refresh::<2>(pts.into_iter().map(|(x, _, z)| [x, z]).collect(), radius);
        }

        #[test]
        fn rows_near_a_source_equal_brute_force_and_the_rest_are_empty(pts in proptest::collection::vec((-1.0f64..1.0, 0.0f64..0.3, -0.5f64..2.0), 0..300), radius in 0.02f64..0.6) {
            check_near::<3>(pts.iter().map(|&(x, y, z)| [x, y, z]).collect(), radius);
            check_near::<2>(pts.into_iter().map(|(x, _, z)| [x, z]).collect(), radius);
        }

        #[test]
        fn equals_brute_force_2d(pts in proptest::collection::vec((-1.0f64..1.0, -0.5f64..2.0), 0..300), radius in 0.01f64..0.5) {
            check::<2>(pts.into_iter().map(|(x, z)| [x, z]).collect(), radius);
        }

        #[test]
        fn equals_brute_force_3d(pts in proptest::collection::vec((-1.0f64..1.0, 0.0f64..0.3, -0.5f64..2.0), 0..300), radius in 0.02f64..0.6) {
            check::<3>(pts.into_iter().map(|(x, y, z)| [x, y, z]).collect(), radius);
        }

        /// The parallel counting sort is the serial stable one, on 1, 2 and 3 threads (a part
        /// per thread, each of 4,096 particles at least: up to 3 parts here).
        #[test]
        fn the_sort_by_bucket_is_the_stable_one_for_any_number_of_parts(
            buckets in 1usize..5000,
            keys in proptest::collection::vec(0u32..u32::MAX, 0..20000),
        ) {
            let keys: Vec<u32> = keys.iter().map(|k| k % buckets as u32).collect();
            let mut want: Vec<u32> = (0..keys.len() as u32).collect();
            want.sort_by_key(|&i| keys[i as usize]);
            let mut want_start = vec![0u32; buckets + 1];
            for &k in &keys {
                want_start[k as usize + 1] += 1;
            }
            for b in 0..buckets {
                want_start[b + 1] += want_start[b];
            }
            for threads in [1, 2, 3] {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                let (mut start, mut sorted, mut counts) = (Vec::new(), Vec::new(), Vec::new());
                pool.install(|| sort_by_bucket(&keys, buckets, &mut start, &mut sorted, &mut counts));
                prop_assert_eq!(&sorted, &want);
                prop_assert_eq!(&start, &want_start);
            }
        }

        #[test]
        fn stray_particles_far_away_are_still_exact(pts in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0), 1..100), far in 1.0e3f64..1.0e6) {
            let mut pos: Vec<[f64; 2]> = pts.into_iter().map(|(x, z)| [x * 0.1, z * 0.1]).collect();
            pos.push([far, far]);
            pos.push([far + 0.01, far]);
            check::<2>(pos, 0.02);
        }
    }
}
