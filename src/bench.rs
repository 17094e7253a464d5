//! `mps bench`: time a case's time loop (no output written) for several thread counts.

use crate::case::Case;
use crate::pipeline::Simulation;
use crate::timing::StageTimes;
use std::time::Instant;

/// What one timed run measured.
#[derive(Debug, Clone, Copy)]
pub struct BenchResult {
    pub threads: usize,
    pub particles: usize,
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

fn time_loop<const D: usize>(case: &Case, threads: usize) -> Result<BenchResult, crate::RunError> {
    let mut sim = Simulation::<D>::new(case);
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
    Ok(BenchResult {
        threads,
        particles,
        steps: sim.step,
        wall_s,
        cpu_s,
        us_per_particle_step: 1e6 * wall_s / (particles as f64 * sim.step.max(1) as f64),
        ppe_iterations_mean: sim.stats.ppe_iterations_mean(),
        ppe_iterations_max: sim.stats.ppe_iterations_max,
        stages: sim.timing,
        multigrid: sim.pressure.solver.sa.timing,
        hierarchy_builds: sim.pressure.solver.amg.builds + sim.pressure.solver.sa.builds,
    })
}

/// Run the case once per thread count.
pub fn bench(case: &Case, threads: &[usize]) -> Result<Vec<BenchResult>, crate::RunError> {
    threads
        .iter()
        .map(|&t| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t.max(1))
                .build()
                .expect("a thread pool");
            pool.install(|| match case.dim {
                2 => time_loop::<2>(case, t),
                _ => time_loop::<3>(case, t),
            })
        })
        .collect()
}
