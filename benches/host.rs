//! What two threads can gain on this host, by working set: each thread updates its own arrays
//! (`a = 0.999 a + b`, 24 bytes a pass over an element) from the L2 cache, from the L3 cache or
//! from memory, alone and then beside a second thread doing the same, and runs a loop of
//! arithmetic that touches no memory. The two-thread figure is the threads' summed bandwidth
//! over one thread's alone: a solver's step, most of it passes over arrays larger than the L2,
//! cannot scale better than the line of its working set (BENCHMARKS.md, stop 42).
//!
//! Then what a parallel pass costs beyond its work: a rayon pass over the dam break's
//! unknowns (8,904), alone and on two threads, back to back and after a serial stretch of the
//! calling thread. Past rayon's spin (some tens of microseconds) the idle thread sleeps, and the
//! next pass waits for it to be woken (BENCHMARKS.md, stop 44).
//!
//! `cargo bench --bench host`

use mps::bench::median;
use rayon::prelude::*;
use std::hint::black_box;
use std::sync::Barrier;
use std::time::Instant;

/// Bytes each pass moves per element (a read of a and b, a write of a).
const BYTES: f64 = 24.0;
/// Bytes each thread streams in a run (so every size runs about as long).
const VOLUME: f64 = 2.4e10;
/// Runs of each probe; the median is printed.
const RUNS: usize = 3;

/// One thread's passes over its own arrays of `n` elements, timed from when every thread of
/// `start` is ready; returns GB/s.
fn stream(n: usize, start: &Barrier) -> f64 {
    let mut a: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let b = vec![1.0f64; n];
    let passes = (VOLUME / (BYTES * n as f64)).ceil().max(1.0) as usize;
    // one pass first: the pages touched, the caches warm
    for (x, y) in a.iter_mut().zip(&b) {
        *x = 0.999 * *x + y;
    }
    start.wait();
    let t = Instant::now();
    for _ in 0..passes {
        for (x, y) in a.iter_mut().zip(&b) {
            *x = 0.999 * *x + y;
        }
        black_box(&mut a);
    }
    BYTES * (n * passes) as f64 / t.elapsed().as_secs_f64() / 1e9
}

/// A chain of multiply-adds in registers, timed from when every thread of `start` is ready;
/// returns seconds.
fn compute(start: &Barrier) -> f64 {
    start.wait();
    let t = Instant::now();
    let mut x = [1.0f64, 1.0, 1.0, 1.0];
    for _ in 0..400_000_000u64 {
        for (k, v) in x.iter_mut().enumerate() {
            *v = *v * (1.0 + 1e-9 * k as f64) + 1e-12;
        }
        black_box(&mut x);
    }
    t.elapsed().as_secs_f64()
}

/// `f` on one thread, then on two at once, each `RUNS` times: the medians of (one alone, the
/// two summed, the slower of the two).
fn alone_and_beside(f: impl Fn(&Barrier) -> f64 + Sync) -> (f64, f64, f64) {
    let (mut one, mut sum, mut slow) = (vec![], vec![], vec![]);
    for _ in 0..RUNS {
        one.push(f(&Barrier::new(1)));
        let start = Barrier::new(2);
        let two = std::thread::scope(|s| {
            let h = [s.spawn(|| f(&start)), s.spawn(|| f(&start))];
            h.map(|h| h.join().expect("a probe thread"))
        });
        sum.push(two[0] + two[1]);
        slow.push(two[0].max(two[1]));
    }
    (median(&one), median(&sum), median(&slow))
}

/// Passes timed in each run of [`pass_cost`].
const PASSES: usize = 4000;

/// The mean time of one parallel pass (`a = 0.999 a + b` over `n` elements, in the chunks the
/// step's passes use) on `threads` threads, each pass after the calling thread has spun for
/// `gap_us` alone (not counted); microseconds.
fn pass_cost(n: usize, threads: usize, gap_us: f64) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool");
    let mut a: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let b = vec![1.0f64; n];
    pool.install(|| {
        let pass = |a: &mut Vec<f64>| {
            a.par_chunks_mut(512)
                .zip(b.par_chunks(512))
                .with_max_len(mps::pieces::chunks(512))
                .for_each(|(x, y)| {
                    for (x, y) in x.iter_mut().zip(y) {
                        *x = 0.999 * *x + y;
                    }
                });
            black_box(&mut *a);
        };
        pass(&mut a);
        let mut busy = 0.0;
        let t = Instant::now();
        for _ in 0..PASSES {
            let g = Instant::now();
            while g.elapsed().as_secs_f64() * 1e6 < gap_us {
                std::hint::spin_loop();
            }
            busy += g.elapsed().as_secs_f64();
            pass(&mut a);
        }
        (t.elapsed().as_secs_f64() - busy) / PASSES as f64 * 1e6
    })
}

fn main() {
    // cargo bench passes `--bench`; a filter, if any, is ignored
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    println!("host probe: {cpus} logical CPUs; each thread its own arrays; medians of {RUNS}");
    println!(
        "{:>14}  {:>12}  {:>14}  {:>6}",
        "per thread", "1 thread", "2 threads", "ratio"
    );
    for mib in [0.5, 4.0, 8.0, 16.0, 256.0] {
        let n = (mib * 1024.0 * 1024.0 / 16.0) as usize;
        let (one, two, _) = alone_and_beside(|b| stream(n, b));
        println!(
            "{mib:>10.1} MiB  {one:>7.1} GB/s  {two:>9.1} GB/s  {:>6.2}",
            two / one
        );
    }
    let (one, _, slower) = alone_and_beside(compute);
    println!(
        "{:>14}  {one:>9.2} s     {slower:>9.2} s     {:>6.2}",
        "arithmetic",
        2.0 * one / slower
    );
    println!(
        "a parallel pass over 8,904 elements (its work 2-3 us on one thread), medians of {RUNS}:"
    );
    println!("{:>14}  {:>12}  {:>14}", "after", "1 thread", "2 threads");
    for (label, gap) in [
        ("back to back", 0.0),
        ("10 us alone", 10.0),
        ("60 us alone", 60.0),
    ] {
        let cost = |threads| {
            median(
                &(0..RUNS)
                    .map(|_| pass_cost(8904, threads, gap))
                    .collect::<Vec<_>>(),
            )
        };
        println!("{label:>14}  {:>9.2} us  {:>11.2} us", cost(1), cost(2));
    }
}
