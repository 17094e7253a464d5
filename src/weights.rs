//! The kernel weights of the listed pairs (Eq. 3): W(r_ij) and W(r_ij) / r_ij^2 of the small
//! kernel and W(r_ij) of the Laplacian's, computed once after each neighbour search, so that
//! the stages that read them (number density and surface vector, the matrix and the source of
//! the pressure equation, the gradient, the velocity filter, the shifting, the next step's
//! viscosity) do not each divide again. The values are the kernel's own ([`Kernel::w`],
//! [`Kernel::w_over_r2`]) on the listed distances: the same bits whether cached or not.

use crate::kernel::Kernel;
use crate::neighbours::Distance;
use rayon::prelude::*;

/// The most memory the cached weights may take: 64 MiB, 4 Mi pairs of the small kernel (8
/// bytes each of W and W / r^2), or 2.8 Mi with the Laplacian's own. A 2D run of 10^5
/// particles lists about 10^6 pairs at the radius 2.1 l0 (the paper's full case: 17 MB); a 3D
/// run of 10^6 particles lists more than the bound holds (at 15 pairs a particle, the 3D dam
/// break's at 81,201 particles, the weights would add 0.23 KiB a particle to its 0.87:
/// BENCHMARKS.md, stop 39; issue 6's bound is 1 KiB), so such a run computes each weight
/// where it is read.
pub const MAX_CACHED_BYTES: usize = 64 << 20;

/// Pairs a parallel task weighs.
const CHUNK: usize = 4096;

/// The cached weights of a neighbour list's pairs, in the list's pair order.
#[derive(Debug, Clone, Default)]
pub struct PairWeights {
    /// The kernels the arrays were computed with; `None`: none cached (stale or too many).
    small: Option<Kernel>,
    lap: Option<Kernel>,
    w: Vec<f64>,
    w_over_r2: Vec<f64>,
    /// Empty when the Laplacian's kernel is the small one (its weights are `w`).
    lap_w: Vec<f64>,
}

impl PairWeights {
    /// Forget the weights (the distances changed).
    pub fn invalidate(&mut self) {
        self.small = None;
        self.lap = None;
    }

    /// Weigh the listed distances `r` with `small` and `lap` (none where that would take more
    /// than `max_bytes`, [`MAX_CACHED_BYTES`] in a run).
    pub fn weigh(&mut self, r: &[Distance], small: &Kernel, lap: &Kernel, max_bytes: usize) {
        self.invalidate();
        let bytes_per_pair = if lap == small { 16 } else { 24 };
        if r.len() * bytes_per_pair > max_bytes {
            for v in [&mut self.w, &mut self.w_over_r2, &mut self.lap_w] {
                *v = Vec::new();
            }
            return;
        }
        let simd = simd_available();
        self.w.resize(r.len(), 0.0);
        self.w_over_r2.resize(r.len(), 0.0);
        self.w
            .par_chunks_mut(CHUNK)
            .zip(self.w_over_r2.par_chunks_mut(CHUNK))
            .zip(r.par_chunks(CHUNK))
            .for_each(|((w, wr2), r)| weigh_chunk(small, r, w, Some(wr2), simd));
        if lap == small {
            self.lap_w.clear();
        } else {
            self.lap_w.resize(r.len(), 0.0);
            self.lap_w
                .par_chunks_mut(CHUNK)
                .zip(r.par_chunks(CHUNK))
                .for_each(|(w, r)| weigh_chunk(lap, r, w, None, simd));
        }
        self.small = Some(*small);
        self.lap = Some(*lap);
    }

    /// Whether weights are cached (for the kernels of the last [`PairWeights::weigh`]).
    pub fn is_cached(&self) -> bool {
        self.small.is_some()
    }

    /// The cached W of kernel `k`, if any.
    #[inline]
    pub fn w_of(&self, k: &Kernel) -> Option<&[f64]> {
        if self.small.as_ref() == Some(k) {
            Some(&self.w)
        } else if self.lap.as_ref() == Some(k) {
            Some(&self.lap_w)
        } else {
            None
        }
    }

    /// The cached W / r^2 of kernel `k`, if any.
    #[inline]
    pub fn w_over_r2_of(&self, k: &Kernel) -> Option<&[f64]> {
        (self.small.as_ref() == Some(k)).then_some(&self.w_over_r2[..])
    }
}

/// Whether [`weigh_chunk`] may run four pairs at a time (AVX2).
fn simd_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// W (and W / r^2 into `wr2`) of kernel `k` at the distances `r`; with `simd` the same loop
/// compiled for AVX2 (four divisions an instruction; the same rounded operations, so the same
/// bits).
fn weigh_chunk(k: &Kernel, r: &[Distance], w: &mut [f64], wr2: Option<&mut [f64]>, simd: bool) {
    #[cfg(target_arch = "x86_64")]
    if simd {
        // SAFETY: the CPU has AVX2 (`simd`)
        unsafe { weigh_chunk_avx2(k, r, w, wr2) };
        return;
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    weigh_loop(k, r, w, wr2);
}

/// # Safety
/// The CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn weigh_chunk_avx2(k: &Kernel, r: &[Distance], w: &mut [f64], wr2: Option<&mut [f64]>) {
    weigh_loop(k, r, w, wr2);
}

#[inline(always)]
fn weigh_loop(k: &Kernel, r: &[Distance], w: &mut [f64], wr2: Option<&mut [f64]>) {
    match wr2 {
        Some(wr2) => {
            for ((w, wr2), &r) in w.iter_mut().zip(wr2.iter_mut()).zip(r) {
                let r = f64::from(r);
                *w = k.w(r);
                *wr2 = k.w_over_r2(r);
            }
        }
        None => {
            for (w, &r) in w.iter_mut().zip(r) {
                *w = k.w(f64::from(r));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::kernel::{Kernel, KernelKind};
    use crate::neighbours::NeighbourList;

    /// A jittered 2D lattice of spacing 1 (the jitter a fixed pseudo-random sequence).
    fn lattice(n: usize) -> Vec<[f64; 2]> {
        let mut state = 12345u64;
        let mut jitter = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3
        };
        (0..n * n)
            .map(|k| [(k % n) as f64 + jitter(), (k / n) as f64 + jitter()])
            .collect()
    }

    /// Every (j, r, w) of both iterators, particle by particle.
    fn read(nb: &NeighbourList, small: &Kernel, lap: &Kernel) -> Vec<(usize, f64, f64, f64, f64)> {
        let n = nb.start.len() - 1;
        (0..n)
            .flat_map(|i| {
                nb.of_w(i, small)
                    .zip(nb.of_w_over_r2(i, small))
                    .zip(nb.of_w(i, lap))
                    .map(|(((j, r, w), (_, _, wr2)), (_, _, wl))| (j, r, w, wr2, wl))
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    #[test]
    fn cached_weights_are_the_kernels_own_to_the_bit() {
        for kind in [KernelKind::Modified, KernelKind::Standard] {
            let (small, lap) = (Kernel::new(kind, 1.5), Kernel::new(kind, 1.45));
            for lap in [small, lap] {
                let mut nb = NeighbourList::new(1.5);
                nb.rebuild(&lattice(12));
                let computed = read(&nb, &small, &lap);
                nb.weigh(&small, &lap);
                assert!(nb.weights().is_cached());
                let cached = read(&nb, &small, &lap);
                assert_eq!(computed.len(), nb.pairs());
                // the iterators read the cache (the pairs in the list's order)
                let wt = nb.weights();
                let (w, wr2, wl) = (
                    wt.w_of(&small).unwrap(),
                    wt.w_over_r2_of(&small).unwrap(),
                    wt.w_of(&lap).unwrap(),
                );
                for (q, b) in cached.iter().enumerate() {
                    assert_eq!((b.2, b.3, b.4), (w[q], wr2[q], wl[q]));
                }
                for (a, b) in computed.iter().zip(&cached) {
                    assert_eq!(a.0, b.0);
                    assert_eq!(a.1.to_bits(), b.1.to_bits());
                    assert_eq!(a.2.to_bits(), small.w(a.1).to_bits());
                    assert_eq!(b.2.to_bits(), small.w(b.1).to_bits());
                    assert_eq!(b.3.to_bits(), small.w_over_r2(b.1).to_bits());
                    assert_eq!(b.4.to_bits(), lap.w(b.1).to_bits());
                }
            }
        }
    }

    #[test]
    fn moved_distances_are_weighed_anew() {
        let small = Kernel::new(KernelKind::Modified, 2.1);
        let mut pos = lattice(8);
        let mut nb = NeighbourList::new(2.1);
        nb.rebuild(&pos);
        nb.weigh(&small, &small);
        // a collision nudges particle 27: its pairs' distances are refreshed, the cache dropped
        pos[27][0] += 0.05;
        let mut moved = vec![false; pos.len()];
        moved[27] = true;
        nb.refresh_distances(&pos, &moved);
        assert!(!nb.weights().is_cached());
        for (j, r, w) in nb.of_w(27, &small) {
            let d = ((pos[j][0] - pos[27][0]).powi(2) + (pos[j][1] - pos[27][1]).powi(2)).sqrt();
            assert_eq!(r, f64::from(d as f32));
            assert_eq!(w.to_bits(), small.w(r).to_bits());
        }
        // and a new search forgets them too
        nb.weigh(&small, &small);
        nb.rebuild(&pos);
        assert!(!nb.weights().is_cached());
    }

    #[test]
    fn a_list_beyond_the_memory_bound_is_not_cached_and_reads_the_same() {
        let small = Kernel::new(KernelKind::Modified, 2.1);
        let mut nb = NeighbourList::new(2.1);
        nb.rebuild(&lattice(12));
        let before = read(&nb, &small, &small);
        // a bound one pair short of the list's 16 bytes a pair
        nb.weigh_within(&small, &small, 16 * nb.pairs() - 1);
        assert!(!nb.weights().is_cached());
        assert_eq!(before, read(&nb, &small, &small));
        // and one that holds them
        nb.weigh_within(&small, &small, 16 * nb.pairs());
        assert!(nb.weights().is_cached());
        assert_eq!(before, read(&nb, &small, &small));
    }
}
