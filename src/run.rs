//! Running a case into a run folder: the time loop with output times, probes and the summary.

use crate::case::Case;
use crate::error::RunError;
use crate::output::plot::{self, Panel};
use crate::output::summary::ParticleCounts;
use crate::output::{CsvWriter, SnapshotSeries, Summary, write_summary};
use crate::particles::Kind;
use crate::pipeline::Simulation;
use crate::probes::{
    DamBreakFront, PressureProbe, Probe, ProbeContext, WaveGauge, crest, half_height_duration,
};
use crate::step::timestep::land_on;
use crate::waves::ExpectedWave;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub threads: usize,
    /// Overwrite a non-empty run folder.
    pub force: bool,
}

/// Progress of a running case, for a progress bar or log lines.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub time: f64,
    pub end_time: f64,
    pub steps: usize,
    pub wall_s: f64,
    pub max_speed: f64,
    pub ppe_iterations: f64,
}

/// Refuse a non-empty existing folder unless forced, then create it.
pub fn prepare_run_dir(dir: &Path, force: bool) -> Result<(), RunError> {
    if dir.exists() {
        let non_empty = std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true);
        if non_empty && !force {
            return Err(RunError::OutputExists(dir.to_path_buf()));
        }
    }
    std::fs::create_dir_all(dir.join("probes")).map_err(|e| RunError::write(dir, e))
}

/// Run a validated case; writes the run folder and returns the summary.
pub fn run_case(
    case: &Case,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<Summary, RunError> {
    prepare_run_dir(&opts.out_dir, opts.force)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(|e| RunError::write(&opts.out_dir, std::io::Error::other(e)))?;
    pool.install(|| match case.dim {
        2 => run_dim::<2>(case, opts, progress),
        _ => run_dim::<3>(case, opts, progress),
    })
}

fn to_array<const D: usize>(v: &[f64]) -> [f64; D] {
    let mut a = [0.0; D];
    a.copy_from_slice(&v[..D]);
    a
}

/// The probes a case asks for.
pub fn case_probes<const D: usize>(case: &Case) -> Vec<Box<dyn Probe<D>>> {
    let mut probes: Vec<Box<dyn Probe<D>>> = vec![];
    if case.probes.front {
        probes.push(Box::new(DamBreakFront::default()));
    }
    for g in &case.probes.gauge {
        let y = g.y.unwrap_or(0.5 * case.tank.width);
        probes.push(Box::new(WaveGauge::<D>::new(
            g.name.clone(),
            [g.x, y],
            case.depth(),
        )));
    }
    for p in &case.probes.pressure {
        probes.push(Box::new(PressureProbe::<D> {
            name: p.name.clone(),
            position: to_array(&p.position),
            radius: if p.radius > 0.0 {
                p.radius
            } else {
                2.0 * case.l0
            },
        }));
    }
    probes
}

fn run_dim<const D: usize>(
    case: &Case,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
) -> Result<Summary, RunError> {
    let dir = &opts.out_dir;
    let started = Instant::now();
    let toml_text = toml::to_string(case).expect("a case serialises");
    std::fs::write(dir.join("case.toml"), toml_text)
        .map_err(|e| RunError::write(dir.join("case.toml"), e))?;

    let mut sim = Simulation::<D>::try_new(case)?;
    let p = &sim.particles;
    let counts = ParticleCounts {
        fluid: p.count(Kind::Fluid),
        wall: p.count(Kind::Wall),
        dummy: p.count(Kind::Dummy),
        total: p.len(),
    };
    let mut summary = Summary {
        case: case.name.clone(),
        dim: case.dim,
        l0: case.l0,
        end_time: case.end_time,
        particles: counts,
        threads: opts.threads.max(1),
        status: "running".into(),
        ..Default::default()
    };
    let mut probes = case_probes::<D>(case);
    let mut writers = Vec::new();
    for pr in &probes {
        let path = dir.join("probes").join(format!("{}.csv", pr.name()));
        writers
            .push(CsvWriter::create(&path, &pr.columns()).map_err(|e| RunError::write(&path, e))?);
    }
    let mut snaps = SnapshotSeries::new(dir).map_err(|e| RunError::write(dir, e))?;
    // first column of every probe, kept for the plots and the summary's events
    let mut history: Vec<Vec<(f64, f64)>> = vec![vec![]; probes.len()];

    let out_every = case.output.interval;
    let probe_every = case.output.probe_interval;
    let (mut n_out, mut n_probe) = (0usize, 0usize);
    let end = case.end_time;
    let eps = 1e-9 * end.max(1.0);

    let result = (|| -> Result<(), RunError> {
        loop {
            let t = sim.time;
            // outputs due now
            if t + eps >= n_probe as f64 * probe_every {
                let ctx = ProbeContext {
                    particles: &sim.particles,
                    l0: sim.l0,
                    time: t,
                };
                for ((pr, w), h) in probes
                    .iter_mut()
                    .zip(writers.iter_mut())
                    .zip(history.iter_mut())
                {
                    let row = pr.sample(&ctx);
                    if let Some(&v) = row.first() {
                        h.push((t, v));
                    }
                    w.row(t, &row)
                        .map_err(|e| RunError::write(dir.join("probes"), e))?;
                }
                n_probe += 1;
            }
            if out_every > 0.0 && t + eps >= n_out as f64 * out_every {
                snaps
                    .write(t, &sim.particles)
                    .map_err(|e| RunError::write(dir.join("particles"), e))?;
                for w in writers.iter_mut() {
                    w.flush()
                        .map_err(|e| RunError::write(dir.join("probes"), e))?;
                }
                n_out += 1;
            }
            if t >= end - eps {
                break;
            }
            let mut target = (n_probe as f64 * probe_every).min(end);
            if out_every > 0.0 {
                target = target.min(n_out as f64 * out_every);
            }
            let dt = land_on(t, sim.courant_dt(), target);
            sim.advance(dt)?;
            if (sim.time - target).abs() <= eps {
                sim.time = target;
            }
            if sim.step.is_multiple_of(20) || sim.time >= end - eps {
                progress(&Progress {
                    time: sim.time,
                    end_time: end,
                    steps: sim.step,
                    wall_s: started.elapsed().as_secs_f64(),
                    max_speed: sim.max_speed(),
                    ppe_iterations: sim.stats.ppe_iterations_mean(),
                });
            }
        }
        Ok(())
    })();

    for w in writers.iter_mut() {
        let _ = w.flush();
    }
    summary.steps = sim.step;
    summary.simulated_time_s = sim.time;
    summary.wall_time_s = started.elapsed().as_secs_f64();
    summary.ppe_iterations_mean = sim.stats.ppe_iterations_mean();
    summary.ppe_iterations_max = sim.stats.ppe_iterations_max;
    summary.max_speed_end_m_per_s = sim.max_speed();
    gauge_results(case, &probes, &history, dir, &mut summary)?;
    summary.status = match &result {
        Ok(()) => "completed".into(),
        Err(e) => format!("failed: {e}"),
    };
    write_summary(&dir.join("summary.json"), &summary)
        .map_err(|e| RunError::write(dir.join("summary.json"), e))?;
    result.map(|_| summary)
}

/// Crest events of the wave gauges in the summary, and `plots/gauges.png` against the theory.
fn gauge_results<const D: usize>(
    case: &Case,
    probes: &[Box<dyn Probe<D>>],
    history: &[Vec<(f64, f64)>],
    dir: &Path,
    summary: &mut Summary,
) -> Result<(), RunError> {
    let expected = ExpectedWave::of(case);
    let mut panels = vec![];
    for g in &case.probes.gauge {
        let Some(k) = probes.iter().position(|p| p.name() == g.name) else {
            continue;
        };
        let samples = &history[k];
        if let Some((t, eta)) = crest(samples) {
            summary.events.insert(format!("{}_crest_m", g.name), eta);
            summary.events.insert(format!("{}_crest_time_s", g.name), t);
        }
        if let Some(w) = half_height_duration(samples) {
            summary
                .events
                .insert(format!("{}_half_height_duration_s", g.name), w);
        }
        let mut panel = Panel {
            title: format!("{}: x = {} m", g.name, g.x),
            y_label: "eta (m)".into(),
            measured: samples.clone(),
            ..Default::default()
        };
        if let Some(w) = &expected {
            summary
                .events
                .insert(format!("{}_crest_time_theory_s", g.name), w.crest_time(g.x));
            panel.theory = samples.iter().map(|&(t, _)| (t, w.eta(g.x, t))).collect();
            panel.theory_label = format!(
                "solitary-wave theory ({} order), H = {} m",
                w.wave().theory.name(),
                w.wave().height
            );
        }
        panels.push(panel);
    }
    if !panels.is_empty() && panels.iter().any(|p| p.measured.len() > 1) {
        let plots = dir.join("plots");
        std::fs::create_dir_all(&plots).map_err(|e| RunError::write(&plots, e))?;
        let path = plots.join("gauges.png");
        plot::time_series(&path, &panels)
            .map_err(|e| RunError::write(&path, std::io::Error::other(e)))?;
    }
    Ok(())
}
