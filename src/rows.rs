//! Building compressed-row arrays (a neighbour list, a sparse matrix) in parallel and in a fixed order.

use rayon::prelude::*;

const CHUNK: usize = 512;

/// Reusable per-chunk buffers for [`RowBuilder::build`].
#[derive(Debug, Clone, Default)]
pub struct RowBuilder {
    chunks: Vec<Chunk>,
    offsets: Vec<usize>,
}

/// The rows of one contiguous range: each row's entry count and the entries.
#[derive(Debug, Clone, Default)]
pub struct Chunk {
    pub count: Vec<usize>,
    pub a: Vec<u32>,
    pub b: Vec<f64>,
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
        concat(
            &self.chunks[..nchunks],
            &|c| c,
            &mut self.offsets,
            start,
            a,
            b,
        );
    }
}

/// Concatenate the chunks (`part` finds each one's rows) into `start` (offsets) and `a`, `b` (entries), copying in parallel.
/// `offsets` is scratch.
pub fn concat<C: Sync>(
    chunks: &[C],
    part: &(impl Fn(&C) -> &Chunk + Sync),
    offsets: &mut Vec<usize>,
    start: &mut Vec<usize>,
    a: &mut Vec<u32>,
    b: &mut Vec<f64>,
) {
    // each chunk's first entry, then the chunks copied into place
    offsets.clear();
    offsets.push(0);
    let mut rows = 0;
    for c in chunks {
        let c = part(c);
        offsets.push(offsets.last().unwrap() + c.a.len());
        rows += c.count.len();
    }
    let total = *offsets.last().unwrap();
    start.resize(rows + 1, 0);
    a.resize(total, 0);
    b.resize(total, 0.0);
    start[0] = 0;
    scatter(chunks, part, offsets, &mut start[1..], a, b);
}

/// Copy the chunks (their first entries at `offsets`, one more for the end) into `a` and `b`
/// and their rows' end offsets into `ends`, splitting the work in halves.
fn scatter<C: Sync>(
    chunks: &[C],
    part: &(impl Fn(&C) -> &Chunk + Sync),
    offsets: &[usize],
    ends: &mut [usize],
    a: &mut [u32],
    b: &mut [f64],
) {
    if chunks.len() <= 2 {
        let (mut ends, mut a, mut b) = (ends, a, b);
        for (chunk, &first) in chunks.iter().zip(offsets) {
            let chunk = part(chunk);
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
    let rows: usize = chunks[..mid].iter().map(|c| part(c).count.len()).sum();
    let (e0, e1) = ends.split_at_mut(rows);
    let (a0, a1) = a.split_at_mut(split);
    let (b0, b1) = b.split_at_mut(split);
    rayon::join(
        || scatter(&chunks[..mid], part, &offsets[..=mid], e0, a0, b0),
        || scatter(&chunks[mid..], part, &offsets[mid..], e1, a1, b1),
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
