//! Building compressed-row arrays (a neighbour list, a sparse matrix) in parallel and in a fixed order.

use rayon::prelude::*;

const CHUNK: usize = 512;

/// Reusable per-chunk buffers for [`RowBuilder::build`].
#[derive(Debug, Clone, Default)]
pub struct RowBuilder {
    chunks: Vec<Chunk>,
    offsets: Vec<usize>,
}

#[derive(Debug, Clone, Default)]
struct Chunk {
    count: Vec<usize>,
    a: Vec<u32>,
    b: Vec<f64>,
}

impl RowBuilder {
    /// Fill rows `0..n`: `fill(i, a, b)` appends row i's entries to `a` and `b` (same length).
    /// The result is `start` (n + 1 offsets) and the concatenated entries, identical for any
    /// number of threads.
    pub fn build(
        &mut self,
        n: usize,
        fill: impl Fn(usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
        start: &mut Vec<usize>,
        a: &mut Vec<u32>,
        b: &mut Vec<f64>,
    ) {
        let nchunks = n.div_ceil(CHUNK);
        if self.chunks.len() < nchunks {
            self.chunks.resize_with(nchunks, Chunk::default);
        }
        self.chunks[..nchunks]
            .par_iter_mut()
            .enumerate()
            .for_each(|(ci, chunk)| {
                chunk.count.clear();
                chunk.a.clear();
                chunk.b.clear();
                for i in ci * CHUNK..((ci + 1) * CHUNK).min(n) {
                    let before = chunk.a.len();
                    fill(i, &mut chunk.a, &mut chunk.b);
                    debug_assert_eq!(chunk.a.len(), chunk.b.len());
                    chunk.count.push(chunk.a.len() - before);
                }
            });
        // each chunk's first entry, then the chunks copied into place in parallel
        self.offsets.clear();
        self.offsets.push(0);
        for chunk in &self.chunks[..nchunks] {
            self.offsets
                .push(self.offsets.last().unwrap() + chunk.a.len());
        }
        let total = self.offsets[nchunks];
        start.resize(n + 1, 0);
        a.resize(total, 0);
        b.resize(total, 0.0);
        start[0] = 0;
        scatter(
            &self.chunks[..nchunks],
            &self.offsets,
            &mut start[1..],
            a,
            b,
        );
    }
}

/// Copy the chunks (their first entries at `offsets`, one more for the end) into `a` and `b`
/// and their rows' end offsets into `ends`, splitting the work in halves.
fn scatter(chunks: &[Chunk], offsets: &[usize], ends: &mut [usize], a: &mut [u32], b: &mut [f64]) {
    if chunks.len() <= 2 {
        let (mut ends, mut a, mut b) = (ends, a, b);
        for (chunk, &first) in chunks.iter().zip(offsets) {
            let (e, er) = ends.split_at_mut(chunk.count.len());
            let (x, ar) = a.split_at_mut(chunk.a.len());
            let (y, br) = b.split_at_mut(chunk.b.len());
            let mut last = first;
            for (ei, &c) in e.iter_mut().zip(&chunk.count) {
                last += c;
                *ei = last;
            }
            x.copy_from_slice(&chunk.a);
            y.copy_from_slice(&chunk.b);
            (ends, a, b) = (er, ar, br);
        }
        return;
    }
    let mid = chunks.len() / 2;
    let split = offsets[mid] - offsets[0];
    // every chunk but the last holds CHUNK rows
    let (e0, e1) = ends.split_at_mut(mid * CHUNK);
    let (a0, a1) = a.split_at_mut(split);
    let (b0, b1) = b.split_at_mut(split);
    rayon::join(
        || scatter(&chunks[..mid], &offsets[..=mid], e0, a0, b0),
        || scatter(&chunks[mid..], &offsets[mid..], e1, a1, b1),
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Row i holds (i * 7) % 13 entries: rows of 0 to 12 entries over several chunks, the
    /// last one short.
    fn fill(i: usize, a: &mut Vec<u32>, b: &mut Vec<f64>) {
        for k in 0..(i * 7) % 13 {
            a.push((i + k) as u32);
            b.push(i as f64 + 0.5 * k as f64);
        }
    }

    fn built(threads: usize, n: usize) -> (Vec<usize>, Vec<u32>, Vec<f64>) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let (mut start, mut a, mut b) = (vec![7; 3], vec![9; 5], vec![1.0; 2]);
        let mut rows = RowBuilder::default();
        pool.install(|| {
            // a larger build first: the buffers shrink correctly
            rows.build(n + 3 * CHUNK, fill, &mut start, &mut a, &mut b);
            rows.build(n, fill, &mut start, &mut a, &mut b);
        });
        (start, a, b)
    }

    #[test]
    fn rows_are_concatenated_in_order_for_any_thread_count() {
        let n = 5 * CHUNK + 77;
        let (mut start, mut a, mut b) = (vec![0], vec![], vec![]);
        for i in 0..n {
            fill(i, &mut a, &mut b);
            start.push(a.len());
        }
        assert_eq!(built(1, n), (start.clone(), a.clone(), b.clone()));
        assert_eq!(built(2, n), (start, a, b));
        let (start, a, b) = built(2, 0);
        assert_eq!((start, a.len(), b.len()), (vec![0], 0, 0));
    }
}
