//! `mps bench`: time a case's time loop (no output written) for several thread counts, in
//! rounds whose order alternates, with the medians and the speed-up of each round; from the
//! case's initial state, or from a run folder's newest checkpoint (`--from`: a later phase of
//! the flow, such as an impact).

use crate::RunError;
use crate::case::Case;
use crate::checkpoint;
use crate::pipeline::{RunStats, Simulation};
use crate::timing::StageTimes;
use std::path::Path;
use std::time::Instant;

/// What one timed run measured.
#[derive(Debug, Clone, Copy)]
pub struct BenchResult {
    pub threads: usize,
    /// The round it ran in (0-based; `bench`'s `rounds`).
    pub round: usize,
    pub particles: usize,
    /// The simulated time the timed steps start from (0, or the checkpoint's).
    pub start_time: f64,
    /// The timed steps (after the checkpoint's, with `--from`).
    pub steps: usize,
    pub wall_s: f64,
    /// CPU time of the process over the loop, all threads (on a shared machine the wall time
    /// of a 1-thread run can be far above it).
    pub cpu_s: f64,
    pub us_per_particle_step: f64,
    pub ppe_iterations_mean: f64,
    pub ppe_iterations_max: usize,
    /// Multigrid hierarchies built (`cg-amg`, `cg-sa`).
    pub hierarchy_builds: usize,
    /// Wall time per stage.
    pub stages: StageTimes,
    /// Wall time of the parts of the `cg-sa` multigrid (zero for the other solvers).
    pub multigrid: crate::linsolve::SaTiming,
}

impl BenchResult {
    /// CPU microseconds per particle-step (all threads).
    pub fn cpu_us_per_particle_step(&self) -> f64 {
        1e6 * self.cpu_s / (self.particles as f64 * self.steps.max(1) as f64)
    }
}

/// The machine a bench runs on, in one line: the CPU's name, family and model (from
/// `/proc/cpuinfo` where there is one), the logical CPUs this process may use, and the widest
/// SIMD the CPU offers against the widest the code's kernels use (AVX2), so that a figure
/// copied from a bench's output carries its host.
pub fn host() -> String {
    let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
    let info = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
    host_line(&info, cpus, simd())
}

/// The widest SIMD of the CPU among those the kernels know (AVX-512F, AVX2), or "none".
fn simd() -> &'static str {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return "AVX-512";
        }
        if std::arch::is_x86_feature_detected!("avx2") {
            return "AVX2";
        }
    }
    "none"
}

/// [`host`]'s line from the text of `/proc/cpuinfo` (its first processor; empty where there is
/// none), the CPU count and the SIMD found.
fn host_line(cpuinfo: &str, cpus: usize, simd: &str) -> String {
    let field = |key: &str| {
        cpuinfo
            .lines()
            .take_while(|l| !l.trim().is_empty())
            .find_map(|l| {
                let (k, v) = l.split_once(':')?;
                (k.trim() == key).then(|| v.trim().to_string())
            })
    };
    let name = field("model name").unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let family = match (field("cpu family"), field("model")) {
        (Some(f), Some(m)) => format!(" (family {f}, model {m})"),
        _ => String::new(),
    };
    let used = if simd == "none" {
        "portable loops"
    } else {
        "AVX2 kernels"
    };
    let plural = if cpus == 1 { "" } else { "s" };
    format!("{name}{family}, {cpus} logical CPU{plural}, {simd} ({used})")
}

/// CPU time (user + system) of the whole process so far, in seconds.
pub fn process_cpu_seconds() -> f64 {
    // SAFETY: getrusage only writes the struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } != 0 {
        return f64::NAN;
    }
    let tv = |t: libc::timeval| t.tv_sec as f64 + 1e-6 * t.tv_usec as f64;
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// Put the newest intact checkpoint of run folder `dir` into `sim` (a fresh simulation of the
/// same case: the same particles; its method may differ), with its totals cleared so that what
/// follows counts only the timed steps.
fn start_from<const D: usize>(sim: &mut Simulation<D>, dir: &Path) -> Result<(), RunError> {
    let refuse = |message: String| RunError::BenchFrom {
        dir: dir.to_path_buf(),
        message,
    };
    let (path, ck, _) = checkpoint::load_latest(dir, checkpoint::decode::<D>)
        .map_err(|skipped| refuse(checkpoint::none_found(dir, &skipped)))?;
    sim.restore(ck.sim)
        .map_err(|m| refuse(format!("{}: {m}", path.display())))?;
    sim.stats = RunStats::default();
    Ok(())
}

fn time_loop<const D: usize>(
    case: &Case,
    from: Option<&Path>,
    threads: usize,
    round: usize,
) -> Result<BenchResult, RunError> {
    let mut sim = Simulation::<D>::try_new(case)?;
    if let Some(dir) = from {
        start_from(&mut sim, dir)?;
        if sim.time >= case.end_time - 1e-12 {
            return Err(RunError::BenchFrom {
                dir: dir.to_path_buf(),
                message: format!(
                    "its newest checkpoint is at t = {} s, not before the case's end_time {} s (give a later one: --set end_time=...)",
                    sim.time, case.end_time
                ),
            });
        }
    }
    let (start_time, first_step) = (sim.time, sim.step);
    let started = Instant::now();
    let cpu0 = process_cpu_seconds();
    while sim.time < case.end_time - 1e-12 {
        // as `mps run` steps: no sliver of a step at the end (its 1/dt^2 source would kick)
        let dt = crate::step::timestep::land_on(sim.time, sim.courant_dt(), case.end_time);
        sim.advance(dt)?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let cpu_s = process_cpu_seconds() - cpu0;
    let particles = sim.particles.len();
    let steps = sim.step - first_step;
    Ok(BenchResult {
        threads,
        round,
        particles,
        start_time,
        steps,
        wall_s,
        cpu_s,
        us_per_particle_step: 1e6 * wall_s / (particles as f64 * steps.max(1) as f64),
        ppe_iterations_mean: sim.stats.ppe_iterations_mean(),
        ppe_iterations_max: sim.stats.ppe_iterations_max,
        stages: sim.timing,
        multigrid: sim.pressure.solver.sa.timing,
        hierarchy_builds: sim.pressure.solver.amg.builds + sim.pressure.solver.sa.builds,
    })
}

/// Run the case once per thread count in each of `rounds` rounds (at least one). The thread
/// counts run in the given order in even rounds and in reverse in odd ones, so that a machine
/// whose speed drifts over minutes does not favour one count. Each run starts from the case's
/// initial state, or with `from` (a run folder of the same case) from its newest intact
/// checkpoint. `done` sees each result as its run ends; the results are returned in the order
/// run.
pub fn bench(
    case: &Case,
    from: Option<&Path>,
    threads: &[usize],
    rounds: usize,
    mut done: impl FnMut(&BenchResult),
) -> Result<Vec<BenchResult>, RunError> {
    let mut runs = Vec::with_capacity(rounds.max(1) * threads.len());
    for round in 0..rounds.max(1) {
        for t in round_order(threads, round) {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t.max(1))
                .build()
                .expect("a thread pool");
            let r = pool.install(|| match case.dim {
                2 => time_loop::<2>(case, from, t, round),
                _ => time_loop::<3>(case, from, t, round),
            })?;
            done(&r);
            runs.push(r);
        }
    }
    Ok(runs)
}

/// The thread counts of one round: as given in even rounds, reversed in odd ones.
pub fn round_order(threads: &[usize], round: usize) -> impl Iterator<Item = usize> + '_ {
    let n = threads.len();
    (0..n).map(move |k| {
        threads[if round.is_multiple_of(2) {
            k
        } else {
            n - 1 - k
        }]
    })
}

/// The median of some values (the mean of the middle two for an even count); NaN for none.
pub fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    match v.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => v[n / 2],
        n => 0.5 * (v[n / 2 - 1] + v[n / 2]),
    }
}

/// A median with the smallest and largest value it was taken over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    pub median: f64,
    pub min: f64,
    pub max: f64,
}

impl Spread {
    pub fn of(values: &[f64]) -> Self {
        Self {
            median: median(values),
            min: values.iter().copied().fold(f64::INFINITY, f64::min),
            max: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// The runs of one thread count over the rounds.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreadSummary {
    pub threads: usize,
    /// Wall microseconds per particle-step.
    pub us_per_particle_step: Spread,
    /// CPU microseconds per particle-step (all threads).
    pub cpu_us_per_particle_step: Spread,
    /// Each round's time of the fewest threads over this count's time in the same round; `None`
    /// for the fewest threads themselves.
    pub speedup: Option<Spread>,
    /// Index (into the runs) of the run at the median: the lower middle one for an even count.
    pub median_run: usize,
}

/// Medians and speed-ups of `bench`'s runs, one summary per thread count (in the order given).
pub fn summarise(runs: &[BenchResult]) -> Vec<ThreadSummary> {
    let Some(fewest) = runs.iter().map(|r| r.threads).min() else {
        return Vec::new();
    };
    let mut counts: Vec<usize> = Vec::new();
    for r in runs {
        if !counts.contains(&r.threads) {
            counts.push(r.threads);
        }
    }
    counts
        .into_iter()
        .map(|threads| {
            let mine: Vec<usize> = (0..runs.len())
                .filter(|&k| runs[k].threads == threads)
                .collect();
            let us: Vec<f64> = mine.iter().map(|&k| runs[k].us_per_particle_step).collect();
            let cpu: Vec<f64> = mine
                .iter()
                .map(|&k| runs[k].cpu_us_per_particle_step())
                .collect();
            let ratios: Vec<f64> = mine
                .iter()
                .filter_map(|&k| {
                    let base = runs
                        .iter()
                        .find(|b| b.round == runs[k].round && b.threads == fewest)?;
                    Some(base.us_per_particle_step / runs[k].us_per_particle_step)
                })
                .collect();
            let mut by_time = mine.clone();
            by_time.sort_by(|&a, &b| {
                runs[a]
                    .us_per_particle_step
                    .total_cmp(&runs[b].us_per_particle_step)
            });
            ThreadSummary {
                threads,
                us_per_particle_step: Spread::of(&us),
                cpu_us_per_particle_step: Spread::of(&cpu),
                speedup: (threads != fewest && !ratios.is_empty()).then(|| Spread::of(&ratios)),
                median_run: by_time[(by_time.len() - 1) / 2],
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(threads: usize, round: usize, us: f64) -> BenchResult {
        BenchResult {
            threads,
            round,
            particles: 1000,
            start_time: 0.0,
            steps: 10,
            wall_s: us * 1e-6 * 1e4,
            cpu_s: us * 1e-6 * 1e4 * threads as f64,
            us_per_particle_step: us,
            ppe_iterations_mean: 5.0,
            ppe_iterations_max: 7,
            hierarchy_builds: 0,
            stages: StageTimes::default(),
            multigrid: Default::default(),
        }
    }

    /// The host line names the first processor's CPU, family and model, and says which
    /// kernels run; without a `/proc/cpuinfo` it still names the architecture.
    #[test]
    fn the_host_line_names_the_cpu_and_the_kernels() {
        let info = "processor\t: 0\nvendor_id\t: AuthenticAMD\ncpu family\t: 26\nmodel\t\t: 2\n\
                    model name\t: AMD EPYC\n\nprocessor\t: 1\nmodel name\t: Other\n";
        assert_eq!(
            host_line(info, 2, "AVX-512"),
            "AMD EPYC (family 26, model 2), 2 logical CPUs, AVX-512 (AVX2 kernels)"
        );
        assert_eq!(
            host_line("", 1, "none"),
            format!(
                "{}, 1 logical CPU, none (portable loops)",
                std::env::consts::ARCH
            )
        );
    }

    #[test]
    fn rounds_alternate_the_order_of_the_thread_counts() {
        let t = [1, 2, 4];
        assert_eq!(round_order(&t, 0).collect::<Vec<_>>(), [1, 2, 4]);
        assert_eq!(round_order(&t, 1).collect::<Vec<_>>(), [4, 2, 1]);
        assert_eq!(round_order(&t, 2).collect::<Vec<_>>(), [1, 2, 4]);
    }

    #[test]
    fn the_median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
        let s = Spread::of(&[0.9, 1.2, 1.0]);
        assert_eq!((s.median, s.min, s.max), (1.0, 0.9, 1.2));
    }

    #[test]
    fn the_speed_up_is_each_rounds_own_ratio() {
        // round 1 ran while the machine was twice as slow for both counts: each round's own
        // ratio is 2 (2.2 in round 2), whatever the phase of the machine
        let runs = [
            run(1, 0, 1.0),
            run(2, 0, 0.5),
            run(2, 1, 1.0),
            run(1, 1, 2.0),
            run(1, 2, 1.1),
            run(2, 2, 0.5),
        ];
        let s = summarise(&runs);
        assert_eq!(s.len(), 2);
        assert_eq!(s[0].threads, 1);
        assert_eq!(s[0].speedup, None);
        assert_eq!(s[0].us_per_particle_step.median, 1.1);
        assert_eq!(runs[s[0].median_run].round, 2);
        let up = s[1].speedup.expect("a speed-up for 2 threads");
        assert_eq!((up.median, up.min, up.max), (2.0, 2.0, 2.2));
        assert_eq!(s[1].us_per_particle_step.median, 0.5);
        assert_eq!(s[1].cpu_us_per_particle_step.median, 1.0);
        // the lower middle of the three 2-thread runs' times (0.5, 0.5, 1.0): round 0's or 2's
        assert_eq!(runs[s[1].median_run].us_per_particle_step, 0.5);
    }
}
