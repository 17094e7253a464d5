//! Building compressed-row arrays (a neighbour list, a sparse matrix) in parallel and in a fixed order.
//!
//! The rows are computed in rounds: a round hands a few consecutive runs of rows to parallel
//! tasks, each filling a small buffer of its own, then copies the buffers, in row order, onto
//! the end of the result. The buffers hold one round, not the whole result, so a build needs
//! little memory beyond the result itself; and as every row is computed on its own, the result
//! is the same for any number of threads.

use rayon::prelude::*;

/// Rows per task.
const CHUNK: usize = 256;
/// Tasks per round, per thread.
const TASKS_PER_THREAD: usize = 16;

/// Reusable per-task buffers for [`RowBuilder::build`]; `S` is a scratch state each task
/// keeps between rows and builds (e.g. a sparse accumulator).
#[derive(Debug, Clone, Default)]
pub struct RowBuilder<S = ()> {
    tasks: Vec<Task<S>>,
    offsets: Vec<usize>,
}

/// The rows of one contiguous run: each row's entry count and the entries.
#[derive(Debug, Clone, Default)]
struct Task<S> {
    state: S,
    count: Vec<usize>,
    a: Vec<u32>,
    b: Vec<f64>,
}

impl RowBuilder<()> {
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
        self.build_with(n, |_, i, a, b| fill(i, a, b), start, a, b);
    }
}

impl<S: Default + Send + Sync> RowBuilder<S> {
    /// As [`RowBuilder::build`], `fill(state, i, a, b)` also given its task's scratch state.
    pub fn build_with(
        &mut self,
        n: usize,
        fill: impl Fn(&mut S, usize, &mut Vec<u32>, &mut Vec<f64>) + Sync,
        start: &mut Vec<usize>,
        a: &mut Vec<u32>,
        b: &mut Vec<f64>,
    ) {
        let per_round = TASKS_PER_THREAD * rayon::current_num_threads().max(1);
        let ntasks = n.div_ceil(CHUNK).min(per_round);
        if self.tasks.len() < ntasks {
            self.tasks.resize_with(ntasks, Task::default);
        }
        start.resize(n + 1, 0);
        start[0] = 0;
        // `a` and `b` keep their length between builds (no refill with zeros); written by
        // index up to `len`, cut to it at the end
        let mut len = 0;
        let mut first = 0;
        while first < n {
            let m = (n - first).div_ceil(CHUNK).min(per_round);
            self.tasks[..m]
                .par_iter_mut()
                .enumerate()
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
            let tasks = &self.tasks[..m];
            self.offsets.clear();
            self.offsets.push(len);
            for t in tasks {
                self.offsets.push(self.offsets.last().unwrap() + t.a.len());
            }
            let end = *self.offsets.last().unwrap();
            if end > a.len() {
                let done = (first + m * CHUNK).min(n);
                grow(a, end, done, n, 0);
                grow(b, end, done, n, 0.0);
            }
            let rows = (first + m * CHUNK).min(n) - first;
            scatter(
                tasks,
                &self.offsets,
                &mut start[first + 1..first + 1 + rows],
                &mut a[len..end],
                &mut b[len..end],
            );
            len = end;
            first += rows;
        }
        a.truncate(len);
        b.truncate(len);
    }
}

/// Lengthen `v` to `end` entries; where its capacity is short, reserve what the whole build
/// (`n` rows) would take at the density of the `done` rows built so far, 5 % over.
fn grow<T: Copy>(v: &mut Vec<T>, end: usize, done: usize, n: usize, zero: T) {
    if end > v.capacity() {
        let projected = (end as f64 * n as f64 / done.max(1) as f64 * 1.05) as usize;
        v.reserve_exact(projected.max(end) - v.len());
    }
    v.resize(end, zero);
}

/// Copy the tasks' entries (their first entries at `offsets`, one more for the end) into `a`
/// and `b` (which start at `offsets[0]`) and their rows' end offsets into `ends`, splitting
/// the work in halves.
fn scatter<S: Sync>(
    tasks: &[Task<S>],
    offsets: &[usize],
    ends: &mut [usize],
    a: &mut [u32],
    b: &mut [f64],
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
