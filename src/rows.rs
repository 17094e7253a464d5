//! Building compressed-row arrays (a neighbour list, a sparse matrix) in parallel and in a fixed order.

use rayon::prelude::*;

const CHUNK: usize = 512;

/// Reusable per-chunk buffers for [`RowBuilder::build`].
#[derive(Debug, Clone, Default)]
pub struct RowBuilder {
    chunks: Vec<Chunk>,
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
        start.clear();
        start.reserve(n + 1);
        start.push(0);
        a.clear();
        b.clear();
        for chunk in &self.chunks[..nchunks] {
            let mut last = *start.last().unwrap();
            for &c in &chunk.count {
                last += c;
                start.push(last);
            }
            a.extend_from_slice(&chunk.a);
            b.extend_from_slice(&chunk.b);
        }
    }
}
