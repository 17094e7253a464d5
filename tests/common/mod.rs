//! Helpers shared by the case-level tests.
#![allow(dead_code)]

use mps::case::Case;
use mps::particles::Kind;
use mps::pipeline::Simulation;
use mps::probes::{WaveGauge, probes_due};
use mps::step::timestep::land_on;

/// Martin & Moyce (1952) surge front, shared with `mps validate`.
#[allow(unused_imports)]
pub use mps::validate::dam_break::MARTIN_MOYCE_FRONT;

/// Advance a simulation to `end`, calling `each` after every step.
pub fn run_to<const D: usize>(
    sim: &mut Simulation<D>,
    end: f64,
    mut each: impl FnMut(&Simulation<D>),
) {
    // the last steps before `end` are evened out as in a run: no sliver step
    while sim.time < end - 1e-9 {
        let dt = land_on(sim.time, sim.courant_dt(), end);
        sim.advance(dt).expect("the step succeeds");
        if (sim.time - end).abs() < 1e-9 {
            sim.time = end;
        }
        each(sim);
    }
}

pub fn fluid_count<const D: usize>(sim: &Simulation<D>) -> usize {
    sim.particles.count(Kind::Fluid)
}

/// Build a simulation of a case after the same resolution a user's run gets (scheme defaults,
/// validation).
pub fn simulation<const D: usize>(case: &Case) -> Simulation<D> {
    let table = match toml::Value::try_from(case).unwrap() {
        toml::Value::Table(t) => t,
        _ => unreachable!(),
    };
    let resolved = mps::case::resolve(table, "test").expect("a valid case");
    Simulation::<D>::new(&resolved)
}

/// Run to `end`, sampling the gauges at `stations` ((x, y); y is unused in 2D) every `every`
/// seconds (elevation above the still water as built, `depth`).
pub fn gauge_records<const D: usize>(
    sim: &mut Simulation<D>,
    depth: f64,
    end: f64,
    every: f64,
    stations: &[[f64; 2]],
    mut check: impl FnMut(&Simulation<D>),
) -> Vec<Vec<(f64, f64)>> {
    let mut gauges: Vec<WaveGauge<D>> = stations
        .iter()
        .map(|&s| WaveGauge::new("g", s, depth, sim.method.re_number_density))
        .collect();
    let mut records = vec![vec![]; stations.len()];
    // sampled as a run samples its probes: at the first step reaching each multiple of `every`
    let mut next = 0usize;
    loop {
        if probes_due(&mut next, sim.time, every, 1e-9) {
            for (g, r) in gauges.iter_mut().zip(records.iter_mut()) {
                r.push((sim.time, g.column_height(&sim.particles, sim.l0) - depth));
            }
            check(sim);
        }
        if sim.time >= end - 1e-9 {
            return records;
        }
        let dt = land_on(sim.time, sim.courant_dt(), end);
        sim.advance(dt).expect("the step succeeds");
        if (sim.time - end).abs() < 1e-9 {
            sim.time = end;
        }
    }
}

/// Every file under `dir` (relative paths, sorted), the checkpoints left out.
pub fn run_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    fn walk(root: &std::path::Path, d: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(d).unwrap().flatten() {
            let p = e.path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if rel.starts_with("checkpoints") {
                continue;
            }
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(rel);
            }
        }
    }
    let mut out = vec![];
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Two run folders hold the same files with the same bytes; `summary.json` is compared
/// without its wall time, checkpoint and the keys named in `skip`.
pub fn compare_runs(a: &std::path::Path, b: &std::path::Path, skip: &[&str]) {
    let (fa, fb) = (run_files(a), run_files(b));
    assert_eq!(fa, fb, "the same files");
    for f in &fa {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        if f.as_os_str() == "summary.json" {
            let strip = |v: &[u8]| {
                let mut j: serde_json::Value = serde_json::from_slice(v).unwrap();
                let o = j.as_object_mut().unwrap();
                for k in ["wall_time_s", "checkpoint"].iter().chain(skip) {
                    o.remove(*k);
                }
                j
            };
            assert_eq!(strip(&x), strip(&y), "summary.json");
        } else {
            assert!(x == y, "{} differs", f.display());
        }
    }
}

/// Copy a folder tree.
pub fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        let p = e.path();
        let q = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &q);
        } else {
            std::fs::copy(&p, &q).unwrap();
        }
    }
}

/// Run a test's body on a thread pool of its own with one worker. The test harness runs as many
/// tests side by side as the machine has cores; on the shared global pool their parallel loops
/// would hand work back and forth between the cores (and spin), on pools of their own each test
/// keeps one core busy with no hand-off. Results do not depend on the thread count
/// (`tests/determinism.rs`).
/// Its wall time goes to stderr (seen with `cargo test -- --nocapture`).
pub fn on_one_thread<R: Send>(body: impl FnOnce() -> R + Send) -> R {
    let name = std::thread::current().name().unwrap_or("test").to_string();
    let started = std::time::Instant::now();
    let result = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool")
        .install(body);
    eprintln!("{name}: {:.0} s", started.elapsed().as_secs_f64());
    result
}
