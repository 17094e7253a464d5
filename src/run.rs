//! Running a case into a run folder: the time loop with output times, probes, checkpoints
//! (and the restart from one), the stop on a signal, the blow-up diagnosis and the summary.

use crate::case::Case;
use crate::case::Motion;
use crate::checkpoint::{self, RunProgress};
use crate::error::RunError;
use crate::output::plot::{self, Panel, Snapshot};
use crate::output::summary::ParticleCounts;
use crate::output::{SnapshotSeries, Summary, write_csv, write_summary, write_vtu};
use crate::particles::Kind;
use crate::pipeline::Simulation;
use crate::probes::{
    BodyForce, DamBreakFront, FILTER_WINDOW, PressureProbe, Probe, ProbeContext, WaveGauge,
    WettedTop, centred_moving_average, crest, force_unit, half_height_duration, probes_due,
};
use crate::step::timestep::land_on;
use crate::waves::ExpectedWave;
use std::any::Any;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Where and how to run.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub threads: usize,
    /// Overwrite a non-empty run folder.
    pub force: bool,
    /// Continue the run in `out_dir` from its newest intact checkpoint (`mps run --restart`).
    pub restart: bool,
    /// Set to a signal number (SIGINT, SIGTERM) to stop: the run writes a checkpoint at the end
    /// of the current step and returns [`RunError::Interrupted`].
    pub stop: Option<Arc<AtomicUsize>>,
}

/// Progress of a running case, for a progress bar or log lines.
#[derive(Debug, Clone, Copy)]
pub struct Progress {
    pub time: f64,
    pub end_time: f64,
    pub steps: usize,
    /// The step this process started from (the checkpoint's on a restart, else 0).
    pub start_step: usize,
    /// Wall time since this process started the run (s).
    pub wall_s: f64,
    pub max_speed: f64,
    pub ppe_iterations: f64,
}

/// Sees the simulation after every step (and at the start): the validation cases measure
/// through it. `sim` is a `Simulation<2>` or a `Simulation<3>`.
pub trait Observer {
    fn observe(&mut self, sim: &dyn Any);
}

/// An observer that does nothing.
pub struct NoObserver;

impl Observer for NoObserver {
    fn observe(&mut self, _sim: &dyn Any) {}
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
    run_case_observed(case, opts, progress, &mut NoObserver)
}

/// [`run_case`] with an observer called after every step.
pub fn run_case_observed(
    case: &Case,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
    observer: &mut (dyn Observer + Send),
) -> Result<Summary, RunError> {
    if opts.restart {
        if !opts.out_dir.join("case.toml").is_file() {
            return Err(RunError::Restart {
                dir: opts.out_dir.clone(),
                message: "not a run folder (no case.toml)".into(),
            });
        }
        std::fs::create_dir_all(opts.out_dir.join("probes"))
            .map_err(|e| RunError::write(&opts.out_dir, e))?;
    } else {
        prepare_run_dir(&opts.out_dir, opts.force)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(|e| RunError::write(&opts.out_dir, std::io::Error::other(e)))?;
    pool.install(|| match case.dim {
        2 => run_dim::<2>(case, opts, progress, observer),
        _ => run_dim::<3>(case, opts, progress, observer),
    })
}

fn to_array<const D: usize>(v: &[f64]) -> [f64; D] {
    let mut a = [0.0; D];
    a.copy_from_slice(&v[..D]);
    a
}

/// Summary-event prefix of solid `n`'s force probe: fixed solids (the structures under study)
/// have events, unprefixed where the case has exactly one fixed solid, `<name>_` otherwise;
/// moving solids (wavemakers) have none.
fn force_events_prefix(case: &Case, n: usize) -> Option<String> {
    let fixed = |b: &crate::case::SolidBlock| b.motion == Motion::Fixed;
    let block = &case.solid[n];
    if !fixed(block) {
        None
    } else if case.solid.iter().filter(|b| fixed(b)).count() == 1 {
        Some(String::new())
    } else {
        Some(format!("{}_", block.name))
    }
}

/// A probe's rows: (time, values).
pub type ProbeRows = Vec<(f64, Vec<f64>)>;

/// Advance `sim` to `case.end_time` sampling `probes` as a run samples them, without writing
/// anything (the tests' runs); each probe's rows, completed ([`Probe::finish`]).
pub fn record_probes<const D: usize>(
    case: &Case,
    sim: &mut Simulation<D>,
    probes: &mut [Box<dyn Probe<D>>],
) -> Result<Vec<ProbeRows>, RunError> {
    let (every, end) = (case.output.probe_interval, case.end_time);
    let eps = 1e-9 * end.max(1.0);
    let mut next = ((sim.time + eps) / every).floor().max(0.0) as usize;
    let mut rows = vec![vec![]; probes.len()];
    loop {
        if probes_due(&mut next, sim.time, every, eps) {
            let ctx = ProbeContext {
                particles: &sim.particles,
                l0: sim.l0,
                time: sim.time,
                sim: Some(sim),
            };
            for (p, r) in probes.iter_mut().zip(rows.iter_mut()) {
                r.push((sim.time, p.sample(&ctx)));
            }
        }
        if sim.time >= end - eps {
            break;
        }
        sim.advance(land_on(sim.time, sim.courant_dt(), end))?;
        if (sim.time - end).abs() <= eps {
            sim.time = end;
        }
    }
    for (p, r) in probes.iter_mut().zip(rows.iter_mut()) {
        p.finish(r);
    }
    Ok(rows)
}

/// The probes a case asks for, a force probe on every solid (body id > 0) and, in 3D, the
/// wetted top of every fixed solid (`probes/wetted_top.csv`; `wetted_top_<body>.csv` where the
/// case has several fixed solids).
pub fn case_probes<const D: usize>(case: &Case) -> Vec<Box<dyn Probe<D>>> {
    let mut probes: Vec<Box<dyn Probe<D>>> = vec![];
    let rho_g = crate::dim::scale(
        &crate::dim::gravity::<D>(case.fluid.gravity),
        case.fluid.density,
    );
    for (n, b) in case.solid.iter().enumerate() {
        probes.push(Box::new(BodyForce::<D>::new(
            &b.name,
            (n + 1) as i32,
            rho_g,
            case.output.probe_interval,
            force_events_prefix(case, n),
        )));
    }
    for (n, b) in case.solid.iter().enumerate() {
        let Some(prefix) = force_events_prefix(case, n) else {
            continue;
        };
        let name = if prefix.is_empty() {
            "wetted_top".to_string()
        } else {
            format!("wetted_top_{}", b.name)
        };
        if let Some(w) = WettedTop::<D>::new(
            &name,
            &b.name,
            (n + 1) as i32,
            case.method.re_number_density * case.l0,
            case.output.interval,
            Some(prefix),
        ) {
            probes.push(Box::new(w));
        }
    }
    if case.probes.front {
        probes.push(Box::new(DamBreakFront::default()));
    }
    for g in &case.probes.gauge {
        let y = g.y.unwrap_or(0.5 * case.tank.width);
        probes.push(Box::new(WaveGauge::<D>::new(
            g.name.clone(),
            [g.x, y],
            case.depth(),
            case.method.re_number_density,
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

/// The first dotted key at which two TOML values differ.
fn first_difference(a: &toml::Value, b: &toml::Value, path: &str) -> Option<String> {
    use toml::Value;
    let join = |k: &str| {
        if path.is_empty() {
            k.to_string()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Table(x), Value::Table(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, &join(k)),
                _ => Some(join(k)),
            })
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(k, (u, v))| first_difference(u, v, &join(&k.to_string()))),
        _ if a == b => None,
        _ => Some(if path.is_empty() {
            "(the whole case)".into()
        } else {
            path.to_string()
        }),
    }
}

/// Whether a checkpoint's case, read by this version (its settings added since at their
/// defaults, which keep the earlier behaviour), is the case `case_toml`.
fn same_case_by_defaults(saved_case: &str, case_toml: &str) -> bool {
    toml::from_str::<toml::Table>(saved_case)
        .ok()
        .and_then(|t| crate::case::resolve(t, "checkpoint").ok())
        .and_then(|c| toml::to_string(&c).ok())
        .is_some_and(|text| text == case_toml)
}

/// The newest intact checkpoint of `dir` for this case (the state, the progress, the path and
/// why newer files were skipped); refuses a checkpoint of another case.
fn load_checkpoint<const D: usize>(
    dir: &Path,
    case_toml: &str,
) -> Result<(checkpoint::Checkpoint<D>, PathBuf, Vec<String>), RunError> {
    let refuse = |message: String| RunError::Restart {
        dir: dir.to_path_buf(),
        message,
    };
    let mut mismatch = None;
    let loaded = checkpoint::load_latest(dir, |payload| {
        let (_, saved_case) = checkpoint::peek(payload)?;
        if saved_case != case_toml && !same_case_by_defaults(&saved_case, case_toml) {
            let key = match (
                toml::from_str::<toml::Value>(&saved_case),
                toml::from_str::<toml::Value>(case_toml),
            ) {
                (Ok(a), Ok(b)) => first_difference(&a, &b, ""),
                _ => None,
            };
            mismatch = Some(key.unwrap_or_else(|| "(unreadable)".into()));
            return Err(checkpoint::DecodeError("another case".into()));
        }
        checkpoint::decode::<D>(payload)
    });
    match loaded {
        Ok((path, ck, skipped)) => Ok((ck, path, skipped)),
        Err(_) if mismatch.is_some() => Err(refuse(format!(
            "the case differs from the checkpoint's at key `{}` (a restart continues the same case; start a new run for a changed one)",
            mismatch.unwrap_or_default()
        ))),
        Err(skipped) => Err(refuse(checkpoint::none_found(dir, &skipped))),
    }
}

/// Rewrite every probe's CSV from its rows (atomically).
fn write_probe_files<const D: usize>(
    dir: &Path,
    probes: &[Box<dyn Probe<D>>],
    history: &[Vec<(f64, Vec<f64>)>],
) -> Result<(), RunError> {
    for (pr, rows) in probes.iter().zip(history) {
        let path = dir.join("probes").join(format!("{}.csv", pr.name()));
        write_csv(&path, &pr.comment(), &pr.columns(), rows)
            .map_err(|e| RunError::write(&path, e))?;
    }
    Ok(())
}

fn run_dim<const D: usize>(
    case: &Case,
    opts: &RunOptions,
    progress: &mut (dyn FnMut(&Progress) + Send),
    observer: &mut (dyn Observer + Send),
) -> Result<Summary, RunError> {
    let dir = &opts.out_dir;
    let started = Instant::now();
    let toml_text = toml::to_string(case).expect("a case serialises");
    let mut sim = Simulation::<D>::try_new(case)?;
    let mut probes = case_probes::<D>(case);
    let mut warnings: Vec<String> = vec![];
    let (mut prog, mut snaps) = if opts.restart {
        let (ck, path, skipped) = load_checkpoint::<D>(dir, &toml_text)?;
        for s in skipped {
            warn(&mut warnings, format!("skipped checkpoint {s}"));
        }
        sim.restore(ck.sim).map_err(|message| RunError::Restart {
            dir: dir.clone(),
            message: format!("{}: {message}", path.display()),
        })?;
        let prog = ck.progress;
        if prog.history.len() != probes.len() || prog.probe_states.len() != probes.len() {
            return Err(RunError::Restart {
                dir: dir.clone(),
                message: format!("{}: probe records do not match the case", path.display()),
            });
        }
        for (pr, st) in probes.iter_mut().zip(&prog.probe_states) {
            pr.restore(st);
        }
        tracing::info!(
            "restarting from {} (step {}, t = {} s)",
            path.display(),
            sim.step,
            sim.time
        );
        let snaps = SnapshotSeries::resume(dir, prog.snapshots.clone())
            .map_err(|e| RunError::write(dir.join("particles.pvd"), e))?;
        (prog, snaps)
    } else {
        crate::output::atomic::write_bytes(&dir.join("case.toml"), toml_text.as_bytes(), false)
            .map_err(|e| RunError::write(dir.join("case.toml"), e))?;
        let snaps = SnapshotSeries::new(dir).map_err(|e| RunError::write(dir, e))?;
        // the output and probe counters at the start: sampled at the start time itself, then
        // on the multiples of their intervals after it
        let eps = 1e-9 * case.end_time.max(1.0);
        let first = |every: f64| {
            if every > 0.0 {
                ((case.start_time + eps) / every).floor().max(0.0) as usize
            } else {
                0
            }
        };
        let prog = RunProgress {
            history: vec![vec![]; probes.len()],
            n_out: first(case.output.interval),
            n_probe: first(case.output.probe_interval),
            ..Default::default()
        };
        (prog, snaps)
    };
    warnings.extend(prog.warnings.iter().cloned());
    let p = &sim.particles;
    // a restarted run may hold spilled particles already: the fluid as built counts them
    let counts = ParticleCounts {
        fluid: p.count(Kind::Fluid) + p.count(Kind::Spilled),
        wall: p.count(Kind::Wall),
        dummy: p.count(Kind::Dummy),
        total: p.len(),
        spilled: p.count(Kind::Spilled),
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
    // the files of the records so far: headers on a new run, the checkpoint's rows on a restart
    write_probe_files(dir, &probes, &prog.history)?;
    let mut shots: Vec<f64> = case.output.snapshot_times.clone();
    shots.sort_by(f64::total_cmp);
    shots.dedup();

    let out_every = case.output.interval;
    let probe_every = case.output.probe_interval;
    let end = case.end_time;
    let eps = 1e-9 * end.max(1.0);
    let elapsed_before = prog.elapsed_s;
    let wall = |started: &Instant| elapsed_before + started.elapsed().as_secs_f64();
    let mut last_checkpoint: Option<PathBuf> = checkpoint::list(dir).into_iter().next();
    let (mut ck_step, mut ck_wall) = (sim.step, Instant::now());
    observer.observe(&sim);

    let start_step = sim.step;
    let result = (|| -> Result<(), RunError> {
        loop {
            let t = sim.time;
            // outputs due now
            if probes_due(&mut prog.n_probe, t, probe_every, eps) {
                let ctx = ProbeContext {
                    particles: &sim.particles,
                    l0: sim.l0,
                    time: t,
                    sim: Some(&sim),
                };
                for (pr, h) in probes.iter_mut().zip(prog.history.iter_mut()) {
                    let row = pr.sample(&ctx);
                    h.push((t, row));
                }
            }
            while prog.n_shot < shots.len() && shots[prog.n_shot] < t - eps {
                prog.n_shot += 1; // before the start
            }
            if prog.n_shot < shots.len() && (shots[prog.n_shot] - t).abs() <= eps {
                if let Err(e) = snapshot_plot(case, &sim, dir) {
                    warn(&mut warnings, format!("snapshot plot at t = {t}: {e}"));
                }
                if D == 3
                    && let Err(e) = view_plots(case, &sim, dir)
                {
                    warn(&mut warnings, format!("3D views at t = {t}: {e}"));
                }
                prog.n_shot += 1;
            }
            if out_every > 0.0 && t + eps >= prog.n_out as f64 * out_every {
                snaps
                    .write(t, &sim.particles)
                    .map_err(|e| RunError::write(dir.join("particles"), e))?;
                write_probe_files(dir, &probes, &prog.history)?;
                prog.n_out += 1;
            }
            if t >= end - eps {
                break;
            }
            // a consistent point: the outputs of time t are done, the step to t + dt not begun
            let signal = opts.stop.as_ref().map_or(0, |s| s.load(Ordering::SeqCst));
            let every = case.output.checkpoint_steps;
            let wall_every = case.output.checkpoint_wall_s;
            let due = sim.step > ck_step
                && ((every > 0 && sim.step >= ck_step + every)
                    || (wall_every > 0.0 && ck_wall.elapsed().as_secs_f64() >= wall_every));
            // a checkpoint waits (a few steps at most) for a step that builds its multigrid
            // hierarchy afresh, as the restart does: so the restart repeats the run to the bit
            let fresh = sim.pressure.solver.builds_next(&sim.method.solver);
            if (signal != 0 || due) && fresh {
                prog.elapsed_s = wall(&started);
                prog.snapshots = snaps.entries().to_vec();
                prog.warnings = warnings.clone();
                prog.probe_states = probes.iter().map(|p| p.state()).collect();
                let payload = checkpoint::encode(&toml_text, &sim, &prog);
                let path = checkpoint::store(dir, sim.step, &payload)
                    .map_err(|e| RunError::write(checkpoint::folder(dir), e))?;
                write_probe_files(dir, &probes, &prog.history)?;
                last_checkpoint = Some(path.clone());
                ck_step = sim.step;
                ck_wall = Instant::now();
                if signal != 0 {
                    return Err(RunError::Interrupted {
                        signal: signal as i32,
                        step: sim.step,
                        time: sim.time,
                        checkpoint: path.display().to_string(),
                        run_dir: dir.display().to_string(),
                    });
                }
            }
            let mut target = end;
            if out_every > 0.0 {
                target = target.min(prog.n_out as f64 * out_every);
            }
            if let Some(&ts) = shots.get(prog.n_shot) {
                target = target.min(ts);
            }
            let dt = land_on(t, sim.courant_dt(), target);
            sim.advance(dt)?;
            if (sim.time - target).abs() <= eps {
                sim.time = target;
            }
            observer.observe(&sim);
            if sim.step.is_multiple_of(20) || sim.time >= end - eps {
                progress(&Progress {
                    time: sim.time,
                    end_time: end,
                    steps: sim.step,
                    start_step,
                    wall_s: started.elapsed().as_secs_f64(),
                    max_speed: sim.max_speed(),
                    ppe_iterations: sim.stats.ppe_iterations_mean(),
                });
            }
        }
        Ok(())
    })();

    let interrupted = matches!(result, Err(RunError::Interrupted { .. }));
    if let Err(RunError::BlowUp(f)) = &result {
        // the blown-up state, for diagnosis; the snapshots and checkpoints before it are kept
        let path = dir.join("failure.vtu");
        match write_vtu(&path, &sim.particles) {
            Ok(()) => tracing::error!(
                "run stopped: the state at the failure is in {}",
                path.display()
            ),
            Err(e) => warn(&mut warnings, format!("writing {}: {e}", path.display())),
        }
        summary.failure = Some((**f).clone());
    }
    // complete the probes' series (filtered columns), collect events; an interrupted run keeps
    // its raw rows, which the restart continues
    if !interrupted {
        for (pr, rows) in probes.iter_mut().zip(prog.history.iter_mut()) {
            pr.finish(rows);
        }
    }
    if let Err(e) = write_probe_files(dir, &probes, &prog.history) {
        warn(&mut warnings, e.to_string());
    }
    for (pr, rows) in probes.iter().zip(prog.history.iter()) {
        for (k, v) in pr.events(rows) {
            summary.events.insert(k, v);
        }
    }
    summary.steps = sim.step;
    summary.simulated_time_s = sim.time;
    summary.wall_time_s = wall(&started);
    summary.ppe_iterations_mean = sim.stats.ppe_iterations_mean();
    summary.ppe_iterations_max = sim.stats.ppe_iterations_max;
    summary.wall_clearances = sim.stats.wall_clearances;
    summary.particles.spilled = sim.particles.count(Kind::Spilled);
    summary.max_speed_end_m_per_s = sim.max_speed();
    if !interrupted {
        gauge_results(
            case,
            &probes,
            &prog.history,
            dir,
            &mut summary,
            &mut warnings,
        );
        force_plot::<D>(case, &probes, &prog.history, dir, &mut warnings);
        wet_map_plots::<D>(&probes, dir, &mut warnings);
    }
    summary.warnings = warnings;
    summary.checkpoint = match (&result, &last_checkpoint) {
        (Err(_), Some(p)) => Some(p.display().to_string()),
        _ => None,
    };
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
    history: &[Vec<(f64, Vec<f64>)>],
    dir: &Path,
    summary: &mut Summary,
    warnings: &mut Vec<String>,
) {
    let expected = ExpectedWave::of(case);
    let mut panels = vec![];
    for g in &case.probes.gauge {
        let Some(k) = probes.iter().position(|p| p.name() == g.name) else {
            continue;
        };
        let samples = &column(&history[k], 0);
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
        let path = dir.join("plots").join("gauges.png");
        if let Err(e) = std::fs::create_dir_all(dir.join("plots"))
            .map_err(|e| e.to_string())
            .and_then(|_| plot::time_series(&path, &panels))
        {
            warn(warnings, format!("plot {}: {e}", path.display()));
        }
    }
}

/// A warning of the run: on stderr and in the summary (a failed plot never fails a run).
fn warn(warnings: &mut Vec<String>, message: String) {
    eprintln!("warning: {message}");
    warnings.push(message);
}

/// Column `c` of a probe's rows as (time, value).
fn column(rows: &[(f64, Vec<f64>)], c: usize) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|(t, r)| r.get(c).map(|&v| (*t, v)))
        .collect()
}

/// `plots/force.png`: Fz and Fx on every fixed solid against time (raw, filtered, reaction
/// form filtered the same way), the snapshot times marked.
fn force_plot<const D: usize>(
    case: &Case,
    probes: &[Box<dyn Probe<D>>],
    history: &[Vec<(f64, Vec<f64>)>],
    dir: &Path,
    warnings: &mut Vec<String>,
) {
    let u = force_unit(D).replace("_per_", "/");
    let mut panels = vec![];
    for b in case.solid.iter().filter(|b| b.motion == Motion::Fixed) {
        let name = format!("force_{}", b.name);
        let Some(k) = probes.iter().position(|p| p.name() == name) else {
            continue;
        };
        let rows = &history[k];
        if rows.len() < 2 {
            continue;
        }
        for (axis, c) in [("Fz (up)", 1), ("Fx (along the wave)", 0)] {
            let reaction = column(rows, 4 + c);
            let (t, v): (Vec<f64>, Vec<f64>) = reaction.iter().copied().unzip();
            let reaction_f: Vec<(f64, f64)> = t
                .iter()
                .copied()
                .zip(centred_moving_average(&t, &v, FILTER_WINDOW))
                .collect();
            panels.push(Panel {
                title: format!("{axis} on `{}`", b.name),
                y_label: format!("{} ({u})", &axis[..2]),
                measured: column(rows, 2 + c),
                measured_label: format!("pressure integration, moving average {FILTER_WINDOW} s"),
                others: vec![
                    (
                        "pressure integration, raw".into(),
                        (190, 190, 190),
                        column(rows, c),
                    ),
                    (
                        format!("reaction form, moving average {FILTER_WINDOW} s"),
                        (220, 120, 20),
                        reaction_f,
                    ),
                ],
                markers: case.output.snapshot_times.clone(),
                ..Default::default()
            });
        }
    }
    if panels.is_empty() {
        return;
    }
    let path = dir.join("plots").join("force.png");
    if let Err(e) = std::fs::create_dir_all(dir.join("plots"))
        .map_err(|e| e.to_string())
        .and_then(|_| plot::time_series(&path, &panels))
    {
        warn(warnings, format!("plot {}: {e}", path.display()));
    }
}

/// `plots/snapshot_<t>.png`: the particles coloured by pressure, the fixed solids outlined, in
/// a window around them (the whole tank where there are none); in 3D the slab of particles
/// within l0 of the tank's centre plane y = width / 2.
fn snapshot_plot<const D: usize>(
    case: &Case,
    sim: &Simulation<D>,
    dir: &Path,
) -> Result<(), String> {
    let l0 = case.l0;
    let fixed: Vec<_> = case
        .solid
        .iter()
        .filter(|b| b.motion == Motion::Fixed)
        .collect();
    let outlines: Vec<(f64, f64, f64, f64)> = fixed
        .iter()
        .map(|b| {
            let ((x0, x1), (z0, z1)) = (b.built_faces(0, l0), b.built_faces(D - 1, l0));
            (x0, z0, x1, z1)
        })
        .collect();
    let (mut x0, mut x1) = (-3.0 * l0, case.tank.length + 3.0 * l0);
    if !outlines.is_empty() {
        let lo = outlines.iter().map(|o| o.0).fold(f64::MAX, f64::min);
        let hi = outlines.iter().map(|o| o.2).fold(f64::MIN, f64::max);
        x0 = (lo - 0.3).max(x0);
        x1 = (hi + 0.3).min(x1);
    }
    let p = &sim.particles;
    let yc = 0.5 * case.tank.width;
    let particles = (0..p.len())
        .filter(|&i| p.kind[i] != Kind::Spilled && (D == 2 || (p.pos[i][1] - yc).abs() < l0))
        .map(|i| {
            let kind = match (p.kind[i], p.body[i]) {
                (Kind::Fluid, _) => 0,
                (_, 0) => 1,
                _ => 2,
            };
            (p.pos[i][0], p.pos[i][D - 1], p.pressure[i], kind)
        })
        .collect();
    let snap = Snapshot {
        title: format!("{}: t = {:.3} s", case.name, sim.time),
        x: (x0, x1),
        z: (-3.0 * l0, case.tank.height),
        size: l0,
        particles,
        outlines,
    };
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| e.to_string())?;
    plot::particle_snapshot(&plots.join(format!("snapshot_{:.3}.png", sim.time)), &snap)
}

/// `plots/<probe>_<t>.png` (top view of the wet/dry map at each output time during the impact)
/// and `plots/<probe>.gif` for every wetted-top probe (3D).
fn wet_map_plots<const D: usize>(
    probes: &[Box<dyn Probe<D>>],
    dir: &Path,
    warnings: &mut Vec<String>,
) {
    for pr in probes {
        let Some(maps) = pr.wet_maps() else {
            continue;
        };
        let frames = crate::output::wet_map::impact_frames(maps);
        if frames.is_empty() {
            continue;
        }
        let plots = dir.join("plots");
        if let Err(e) = std::fs::create_dir_all(&plots)
            .map_err(|e| e.to_string())
            .and_then(|_| crate::output::wet_map::write_wet_maps(&plots, pr.name(), maps, frames))
        {
            warn(warnings, format!("wetted-top images of {}: {e}", pr.name()));
        }
    }
}

/// 3D: `plots/view_side_<t>.png` and `plots/view_oblique_<t>.png`, the particles near the fixed
/// solids (0.25 m upstream to 0.15 m downstream, above half the still-water depth) seen from
/// the side (the fluid on the far side of the solids' near face y0, so the face shows) and
/// obliquely from upstream and above; fluid coloured by elevation, solids dark grey.
fn view_plots<const D: usize>(case: &Case, sim: &Simulation<D>, dir: &Path) -> Result<(), String> {
    use crate::output::render::{Scene, View, render};
    let fixed: Vec<usize> = (0..case.solid.len())
        .filter(|&n| case.solid[n].motion == Motion::Fixed)
        .collect();
    if fixed.is_empty() {
        return Ok(());
    }
    let l0 = case.l0;
    let lo = |k: usize| {
        fixed
            .iter()
            .map(|&n| case.solid[n].built_faces(k, case.l0).0)
            .fold(f64::MAX, f64::min)
    };
    let hi = |k: usize| {
        fixed
            .iter()
            .map(|&n| case.solid[n].built_faces(k, case.l0).1)
            .fold(f64::MIN, f64::max)
    };
    let (x0, x1) = (lo(0) - 0.25, hi(0) + 0.15);
    let y_near = lo(1);
    let z_min = 0.5 * case.depth();
    let (zc0, zc1) = (case.depth() - 0.02, hi(D - 1) + 0.04);
    let p = &sim.particles;
    let is_fixed = |b: i32| b > 0 && fixed.contains(&((b - 1) as usize));
    let pick = |side: bool| -> Vec<([f64; 3], plotters::style::RGBColor)> {
        (0..p.len())
            .filter(|&i| {
                let x = crate::dim::to_3d(&p.pos[i]);
                let keep = match p.kind[i] {
                    Kind::Fluid => !side || x[1] >= y_near,
                    Kind::Spilled => false,
                    _ => is_fixed(p.body[i]),
                };
                keep && x[0] >= x0 && x[0] <= x1 && x[2] >= z_min
            })
            .map(|i| {
                let x = crate::dim::to_3d(&p.pos[i]);
                let c = if p.kind[i] == Kind::Fluid {
                    plot::jet((x[2] - zc0) / (zc1 - zc0))
                } else {
                    plotters::style::RGBColor(70, 70, 70)
                };
                (x, c)
            })
            .collect()
    };
    let plots = dir.join("plots");
    std::fs::create_dir_all(&plots).map_err(|e| e.to_string())?;
    let legend = format!(
        "fluid coloured by elevation z: {zc0:.3} m (blue) to {zc1:.3} m (red); solids dark grey; x {x0:.2} - {x1:.2} m"
    );
    for (name, view, side) in [
        ("side", View::SIDE, true),
        ("oblique", View::OBLIQUE, false),
    ] {
        let scene = Scene {
            title: format!(
                "{}: t = {:.3} s, {} view{}",
                case.name,
                sim.time,
                name,
                if side {
                    format!(" (fluid at y >= {y_near:.3} m)")
                } else {
                    String::new()
                }
            ),
            legend: legend.clone(),
            size: l0,
            particles: pick(side),
        };
        let path = plots.join(format!("view_{name}_{:.3}.png", sim.time));
        render(&path, &scene, view, 1600)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_without_a_newer_setting_is_the_same_case_at_its_default() {
        let case = crate::case::preset("dam-break").unwrap();
        let full = toml::to_string(&case).unwrap();
        let mut table: toml::Table = full.parse().unwrap();
        let collision = table["method"]["collision"].as_table().unwrap().clone();
        let mut older = collision.clone();
        older.remove("wall_clearance").unwrap();
        let mut put = |c: toml::Table| {
            table["method"]
                .as_table_mut()
                .unwrap()
                .insert("collision".into(), toml::Value::Table(c));
            toml::to_string(&table).unwrap()
        };
        // written before the setting existed: the same case
        assert!(same_case_by_defaults(&put(older), &full));
        // the setting away from its default: another case
        let mut changed = collision;
        changed.insert("wall_clearance".into(), toml::Value::Float(0.3));
        assert!(!same_case_by_defaults(&put(changed), &full));
        assert!(!same_case_by_defaults("not toml [", &full));
    }
}
