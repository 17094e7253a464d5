//! Building compressed-row arrays (a neighbour list, a sparse matrix) in parallel and in a fixed order.
//!
//! The rows are computed in rounds: a round hands a few consecutive runs of rows to parallel
//! tasks, each filling a small buffer of its own, then copies the buffers, in row order, onto
//! the end of the result. The buffers hold one round, not the whole result, so a build needs
//! little memory beyond the result itself; and as every row is computed on its own, the result
//! is the same for any number of threads.

use rayon::prelude::*;

/// Tasks per round, per thread.
const TASKS_PER_THREAD: usize = 16;

/// Reusable per-task buffers for [`RowBuilder::build`]; `S` is a scratch state each task
/// keeps between rows and builds (e.g. a sparse accumulator), `B` the type of an entry's
/// second value.
#[derive(Debug, Clone)]
pub struct RowBuilder<S = (), B = f64> {
    tasks: Vec<Task<S, B>>,
    offsets: Vec<usize>,
}

impl<S, B> Default for RowBuilder<S, B> {
    fn default() -> Self {
        Self {
            tasks: Vec::new(),
            offsets: Vec::new(),
        }
    }
}

/// The rows of one contiguous run, built by one task: each row's entry count and the entries.
#[derive(Debug, Clone, Default)]
pub struct Task<S, B> {
    state: S,
    count: Vec<usize>,
    a: Vec<u32>,
    b: Vec<B>,
}

impl<S, B> Task<S, B> {
    /// The entry count of each row.
    pub fn count(&self) -> &[usize] {
        &self.count
    }

    /// The rows' first values, concatenated.
    pub fn a(&self) -> &[u32] {
        &self.a
    }

    /// The rows' second values, concatenated.
    pub fn b(&self) -> &[B] {
        &self.b
    }
}

/// Where a [`RowBuilder`] puts the rows it builds, a round at a time.
pub trait RowSink<B> {
    /// Before the first round of a build of `n` rows.
    fn begin(&mut self, n: usize);

    /// The rows `first..` of one round, in the runs `runs` (consecutive, in order; every run
    /// but the build's last holds [`CHUNK`] rows).
    fn append<S: Sync>(&mut self, first: usize, runs: &[Task<S, B>]);

    /// After the last round.
    fn finish(&mut self);
}

/// Rows per task (a whole number of the sliced matrix's slices).
pub const CHUNK: usize = 256;

impl<B: Copy + Default + Send + Sync> RowBuilder<(), B> {
    /// Fill rows `0..n`: `fill(i, a, b)` appends row i's entries to `a` and `b` (same length).
    /// The result is `start` (n + 1 offsets) and the concatenated entries, identical for any
    /// number of threads.
    pub fn build(
        &mut self,
        n: usize,
        fill: impl Fn(usize, &mut Vec<u32>, &mut Vec<B>) + Sync,
        start: &mut Vec<usize>,
        a: &mut Vec<u32>,
        b: &mut Vec<B>,
    ) {
        self.build_with(n, |_, i, a, b| fill(i, a, b), start, a, b);
    }
}

impl<S: Default + Send + Sync, B: Copy + Default + Send + Sync> RowBuilder<S, B> {
    /// As [`RowBuilder::build`], `fill(state, i, a, b)` also given its task's scratch state.
    pub fn build_with(
        &mut self,
        n: usize,
        fill: impl Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<B>) + Sync,
        start: &mut Vec<usize>,
        a: &mut Vec<u32>,
        b: &mut Vec<B>,
    ) {
        let mut sink = Compressed {
            start,
            a,
            b,
            n: 0,
            len: 0,
            offsets: std::mem::take(&mut self.offsets),
        };
        self.build_into(n, fill, &mut sink);
        self.offsets = sink.offsets;
    }

    /// Fill rows `0..n` as [`RowBuilder::build_with`] does, handing each round to `sink`.
    pub fn build_into(
        &mut self,
        n: usize,
        fill: impl Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<B>) + Sync,
        sink: &mut impl RowSink<B>,
    ) {
        let per_round = TASKS_PER_THREAD * rayon::current_num_threads().max(1);
        let ntasks = n.div_ceil(CHUNK).min(per_round);
        if self.tasks.len() < ntasks {
            self.tasks.resize_with(ntasks, Task::default);
        }
        sink.begin(n);
        let mut first = 0;
        while first < n {
            let m = (n - first).div_ceil(CHUNK).min(per_round);
            self.tasks[..m]
                .par_iter_mut()
                .enumerate()
                // one task a piece: a round on two threads is only 32 tasks of CHUNK rows
                .with_max_len(1)
                .for_each(|(t, task)| {
                    task.count.clear();
                    task.a.clear();
                    task.b.clear();
                    let lo = first + t * CHUNK;
                    for i in lo..(lo + CHUNK).min(n) {
                        let before = task.a.len();
                        fill(&mut task.state, i, &mut task.a, &mut task.b);
                        debug_assert_eq!(task.a.len(), task.b.len());
                        task.count.push(task.a.len() - before);
                    }
                });
            sink.append(first, &self.tasks[..m]);
            first = (first + m * CHUNK).min(n);
        }
        sink.finish();
    }
}

/// Lengthen `v` to `end` entries; where its capacity is short, reserve what the whole build
/// (`n` rows) would take at the density of the `done` rows built so far, 5 % over.
pub fn grow<T: Copy>(v: &mut Vec<T>, end: usize, done: usize, n: usize, zero: T) {
    if end > v.capacity() {
        let projected = (end as f64 * n as f64 / done.max(1) as f64 * 1.05) as usize;
        v.reserve_exact(projected.max(end) - v.len());
    }
    v.resize(end, zero);
}

/// The compressed-row result: `start` (n + 1 offsets) and the concatenated entries. `a` and
/// `b` keep their length between builds (no refill with zeros), are written by index up to
/// `len` and cut to it at the end.
struct Compressed<'a, B> {
    start: &'a mut Vec<usize>,
    a: &'a mut Vec<u32>,
    b: &'a mut Vec<B>,
    n: usize,
    len: usize,
    offsets: Vec<usize>,
}

impl<B: Copy + Default + Send + Sync> RowSink<B> for Compressed<'_, B> {
    fn begin(&mut self, n: usize) {
        self.n = n;
        self.len = 0;
        self.start.resize(n + 1, 0);
        self.start[0] = 0;
    }

    fn append<S: Sync>(&mut self, first: usize, runs: &[Task<S, B>]) {
        self.offsets.clear();
        self.offsets.push(self.len);
        for t in runs {
            self.offsets.push(self.offsets.last().unwrap() + t.a.len());
        }
        let end = *self.offsets.last().unwrap();
        let rows: usize = runs.iter().map(|t| t.count.len()).sum();
        if end > self.a.len() {
            grow(self.a, end, first + rows, self.n, 0);
            grow(self.b, end, first + rows, self.n, B::default());
        }
        scatter(
            runs,
            &self.offsets,
            &mut self.start[first + 1..first + 1 + rows],
            &mut self.a[self.len..end],
            &mut self.b[self.len..end],
        );
        self.len = end;
    }

    fn finish(&mut self) {
        self.a.truncate(self.len);
        self.b.truncate(self.len);
    }
}

/// Copy the tasks' entries (their first entries at `offsets`, one more for the end) into `a`
/// and `b` (which start at `offsets[0]`) and their rows' end offsets into `ends`, splitting
/// the work in halves.
fn scatter<S: Sync, B: Copy + Send + Sync>(
    tasks: &[Task<S, B>],
    offsets: &[usize],
    ends: &mut [usize],
    a: &mut [u32],
    b: &mut [B],
) {
    if tasks.len() <= 2 {
        let (mut ends, mut a, mut b) = (ends, a, b);
        for (task, &first) in tasks.iter().zip(offsets) {
            let (e, er) = ends.split_at_mut(task.count.len());
            let (x, ar) = a.split_at_mut(task.a.len());
            let (y, br) = b.split_at_mut(task.b.len());
            let mut last = first;
            for (ei, &c) in e.iter_mut().zip(&task.count) {
                last += c;
                *ei = last;
            }
            x.copy_from_slice(&task.a);
            y.copy_from_slice(&task.b);
            (ends, a, b) = (er, ar, br);
        }
        return;
    }
    let mid = tasks.len() / 2;
    let split = offsets[mid] - offsets[0];
    let rows: usize = tasks[..mid].iter().map(|t| t.count.len()).sum();
    let (e0, e1) = ends.split_at_mut(rows);
    let (a0, a1) = a.split_at_mut(split);
    let (b0, b1) = b.split_at_mut(split);
    rayon::join(
        || scatter(&tasks[..mid], &offsets[..=mid], e0, a0, b0),
        || scatter(&tasks[mid..], &offsets[mid..], e1, a1, b1),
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
        // several rounds on one thread and on two
        let n = 40 * CHUNK + 77;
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
