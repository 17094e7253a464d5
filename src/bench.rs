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
    pub us_per_particle_step: f64,
    pub ppe_iterations_mean: f64,
    pub ppe_iterations_max: usize,
    /// Multigrid hierarchies built (`cg-amg`).
    pub hierarchy_builds: usize,
    /// Wall time per stage.
    pub stages: StageTimes,
}

fn time_loop<const D: usize>(case: &Case, threads: usize) -> Result<BenchResult, crate::RunError> {
    let mut sim = Simulation::<D>::new(case);
    let started = Instant::now();
    while sim.time < case.end_time - 1e-12 {
        let dt = sim.courant_dt().min(case.end_time - sim.time);
        sim.advance(dt)?;
    }
    let wall_s = started.elapsed().as_secs_f64();
    let particles = sim.particles.len();
    Ok(BenchResult {
        threads,
        particles,
        steps: sim.step,
        wall_s,
        us_per_particle_step: 1e6 * wall_s / (particles as f64 * sim.step.max(1) as f64),
        ppe_iterations_mean: sim.stats.ppe_iterations_mean(),
        ppe_iterations_max: sim.stats.ppe_iterations_max,
        stages: sim.timing,
        hierarchy_builds: sim.pressure.solver.amg.builds,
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
