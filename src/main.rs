//! `mps`: the command line (interface.md): run (and restart) a case, list and show presets,
//! validate, convergence studies, benchmarks.

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use mps::case::{self, PRESETS};
use mps::output::readable;
use mps::run::{Progress, RunOptions, run_case};
use mps::validate::Level;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize};
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "mps",
    version,
    about = "Moving Particle Semi-implicit solver for free-surface flows (2D and 3D)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a preset or a case file into a run folder (or continue one: --restart DIR).
    Run {
        /// A preset name (see `mps presets`) or a case file (.toml); with --restart, the
        /// run folder's case.toml by default.
        #[arg(required_unless_present = "restart")]
        case: Option<String>,
        /// Run folder (default: runs/<case name>-<timestamp>).
        #[arg(long, conflicts_with = "restart")]
        out: Option<PathBuf>,
        /// Continue the run in this folder from its newest intact checkpoint (the case must be
        /// the checkpoint's).
        #[arg(long, value_name = "DIR")]
        restart: Option<PathBuf>,
        /// Override a key of the case by its dotted path, e.g. --set l0=0.004.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Overwrite a non-empty run folder.
        #[arg(long)]
        force: bool,
    },
    /// Time a case's time loop (no output) for the given thread counts.
    Bench {
        /// A preset name or a case file; with --from, the run folder's case.toml.
        #[arg(required_unless_present = "from", conflicts_with = "from")]
        case: Option<String>,
        /// Time from this run folder's newest intact checkpoint (a later phase of the flow)
        /// to the case's end_time; --set may change the method, not the particles.
        #[arg(long, value_name = "DIR")]
        from: Option<PathBuf>,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Thread counts, comma separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
        /// Rounds of the thread counts (their order alternates from round to round); more than
        /// one adds each count's median, its range and the median of the rounds' speed-ups.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: u32,
    },
    /// Run the validation cases and write a report (report.md, report.html, plots); the exit
    /// code is non-zero when a check fails.
    Validate {
        /// Coarse resolutions and short runs (the default; about a minute on 2 cores).
        #[arg(long, conflicts_with = "full")]
        quick: bool,
        /// The paper's resolutions and the 3D case (hours).
        #[arg(long)]
        full: bool,
        /// Report folder (default: validation-<quick|full>-<timestamp>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Only these validation cases (comma separated names, as in the report).
        #[arg(long, value_delimiter = ',')]
        only: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Run a case at several particle spacings; tabulate and plot its key figures against l0
    /// with the observed order of convergence.
    Convergence {
        /// A preset name or a case file.
        case: String,
        /// Spacings (m), comma separated.
        #[arg(long, value_delimiter = ',', required = true)]
        l0: Vec<f64>,
        /// Runs a spacing: each member's fluid starts moved by up to
        /// `initial.perturbation.amplitude` l0 (1e-6 unless set; member 0 not at all), and each
        /// figure is given as its median over the members with their range.
        #[arg(long, default_value_t = 1)]
        members: usize,
        /// Study folder (default: convergence-<case>-<timestamp>).
        #[arg(long)]
        out: Option<PathBuf>,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Continue a stopped run from its newest intact checkpoint (the same as
    /// `mps run --restart DIR`).
    Restart {
        /// The run folder.
        dir: PathBuf,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// List the built-in cases.
    Presets,
    /// Print a preset as a complete case file (all defaults written out).
    Show {
        preset: String,
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// Load a preset or file, apply overrides, resolve and validate.
fn load(spec: &str, sets: &[String]) -> Result<mps::case::Case, mps::CaseError> {
    case::load_spec(spec, sets)
}

/// The case of a command given a case (a preset or a file) or a run folder (`--restart`,
/// `--from`; its case.toml unless a case is given too), with the `--set`s on top. A folder
/// that is not a run's, or a refused case, is said in words and gives exit code 2.
fn case_or_run(
    case: Option<&str>,
    run_dir: Option<&Path>,
    verb: &str,
    sets: &[String],
) -> Result<mps::case::Case, ExitCode> {
    if let Some(dir) = run_dir
        && !dir.join("case.toml").is_file()
    {
        eprintln!(
            "error: cannot {verb} from {}: not a run folder (no case.toml)",
            dir.display()
        );
        return Err(ExitCode::from(2));
    }
    let spec = match (case, run_dir) {
        (Some(c), _) => c.to_string(),
        (None, Some(dir)) => dir.join("case.toml").display().to_string(),
        (None, None) => unreachable!("clap requires a case or a run folder"),
    };
    load(&spec, sets).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}

/// SIGINT and SIGTERM set the returned flag to their number (the run checkpoints and stops);
/// a second one ends the process at once.
fn stop_on_signals() -> Option<Arc<AtomicUsize>> {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let stop = Arc::new(AtomicUsize::new(0));
    let seen = Arc::new(AtomicBool::new(false));
    for sig in [SIGINT, SIGTERM] {
        let ok = signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, seen.clone())
            .and_then(|_| signal_hook::flag::register(sig, seen.clone()))
            .and_then(|_| signal_hook::flag::register_usize(sig, stop.clone(), sig as usize));
        if let Err(e) = ok {
            eprintln!("warning: cannot handle signal {sig}: {e}");
            return None;
        }
    }
    Some(stop)
}

fn timestamp() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs())
        .unwrap_or(0);
    let (days, rem) = (secs / 86400, secs % 86400);
    // civil date from days since 1970-01-01 (Howard Hinnant's algorithm)
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}{m:02}{d:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Keep glibc's threshold for serving large blocks by `mmap` fixed at its initial 128 KiB. By
/// default glibc raises it to the size of each large block freed (up to 32 MiB), after which
/// such blocks come from the heap and their memory stays with the process when they are freed:
/// in a 3D run of 158,000 particles that left the peak RSS 17 % above the working set
/// (552,140 against 459,124 KiB; the time per step did not change). The solver's buffers are reused
/// between steps, so the fixed threshold costs no time.
fn fix_mmap_threshold() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only changes the allocator's parameters; called before any thread starts.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 128 * 1024);
    }
}

/// Output piped into a reader that stops early (`mps bench ... | head`) ends the process
/// quietly, as it ends other Unix tools, instead of a panic at the next print. Files are
/// written whole or not at all (`output::atomic`), so no file is left half written.
fn quiet_on_closed_pipe() {
    // SAFETY: restores the default disposition of one signal before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    fix_mmap_threshold();
    quiet_on_closed_pipe();
    tracing_subscriber::fmt()
        .with_writer(std::io::stderr)
        .with_target(false)
        .init();
    let cli = Cli::parse();
    match cli.command {
        Command::Validate {
            quick: _,
            full,
            out,
            only,
            threads,
        } => {
            let level = if full { Level::Full } else { Level::Quick };
            let out = out.unwrap_or_else(|| {
                PathBuf::from(format!("validation-{}-{}", level.name(), timestamp()))
            });
            let mut cases = mps::validate::cases(level);
            let names: Vec<String> = cases.iter().map(|c| c.name()).collect();
            if let Some(bad) = only.iter().find(|o| !names.contains(o)) {
                eprintln!(
                    "error: --only {bad}: no such validation case (the cases: {})",
                    names.join(", ")
                );
                return ExitCode::from(2);
            }
            if !only.is_empty() {
                cases.retain(|c| only.contains(&c.name()));
            }
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            match mps::validate::validate(&cases, level, &out, threads, |m| tracing::info!("{m}")) {
                Ok(r) => {
                    let total = r.checks().count();
                    println!(
                        "validation --{}: {} of {total} checks pass, {:.0} s wall; report in {}",
                        level.name(),
                        total - r.failed(),
                        r.wall_s,
                        out.join("report.md").display()
                    );
                    for c in r.checks().filter(|c| !c.pass) {
                        println!(
                            "FAIL {}: {}: {} ({})",
                            c.case, c.name, c.measured, c.tolerance
                        );
                    }
                    if r.passed() {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::FAILURE
                    }
                }
                Err(e) => {
                    eprintln!("error: writing the report in {}: {e}", out.display());
                    ExitCode::FAILURE
                }
            }
        }
        Command::Convergence {
            case,
            l0,
            members,
            out,
            set,
            threads,
        } => {
            if l0.iter().any(|h| !(h.is_finite() && *h > 0.0)) {
                eprintln!("error: --l0: expected positive spacings, e.g. --l0 0.008,0.004,0.002");
                return ExitCode::from(2);
            }
            if members == 0 {
                eprintln!("error: --members: expected at least 1 run a spacing");
                return ExitCode::from(2);
            }
            if let Err(e) = load(&case, &set) {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
            let out = out.unwrap_or_else(|| {
                PathBuf::from(format!(
                    "convergence-{}-{}",
                    case.trim_end_matches(".toml").replace('/', "_"),
                    timestamp()
                ))
            });
            let threads = threads
                .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
            match mps::convergence::convergence(&case, &set, &l0, members, &out, threads, |m| {
                tracing::info!("{m}")
            }) {
                Ok(s) => {
                    println!(
                        "convergence of {} over l0 = {:?}: {} figures; table in {}",
                        s.case,
                        s.l0,
                        s.figures.len(),
                        out.join("convergence.md").display()
                    );
                    for f in &s.figures {
                        println!(
                            "{:<40} {}  order {}",
                            f.name,
                            f.values
                                .iter()
                                .map(|v| format!("{v:>12.6}"))
                                .collect::<Vec<_>>()
                                .join(" "),
                            f.order.map_or("-".into(), |p| format!("{p:.2}"))
                        );
                    }
                    if s.status.iter().all(|st| st == "completed") {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::FAILURE
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Presets => {
            for (name, desc) in PRESETS {
                println!("{name:<22} {desc}");
            }
            ExitCode::SUCCESS
        }
        Command::Bench {
            case,
            from,
            set,
            threads,
            repeat,
        } => {
            let c = match case_or_run(case.as_deref(), from.as_deref(), "bench", &set) {
                Ok(c) => c,
                Err(code) => return code,
            };
            println!(
                "case {} ({}D, l0 = {} m, to {} s)",
                c.name,
                c.dim,
                readable(c.l0),
                readable(c.end_time)
            );
            println!("host: {}", mps::bench::host());
            let mut header = true;
            let row = |r: &mps::bench::BenchResult| {
                if header {
                    if let Some(dir) = &from {
                        println!(
                            "from the checkpoint at t = {} s in {} (the steps after it)",
                            readable(r.start_time),
                            dir.display()
                        );
                    }
                    println!(
                        "threads  particles  steps  wall_s  us/particle-step  PPE iter mean  max  cpu_s  cpu us/particle-step"
                    );
                    header = false;
                }
                println!(
                    "{:>7}  {:>9}  {:>5}  {:>6.2}  {:>16.3}  {:>13.1}  {:>3}  {:>5.2}  {:>20.3}",
                    r.threads,
                    r.particles,
                    r.steps,
                    r.wall_s,
                    r.us_per_particle_step,
                    r.ppe_iterations_mean,
                    r.ppe_iterations_max,
                    r.cpu_s,
                    r.cpu_us_per_particle_step()
                );
            };
            match mps::bench::bench(&c, from.as_deref(), &threads, repeat as usize, row) {
                Ok(rows) => {
                    let summary = mps::bench::summarise(&rows);
                    let split_of: Vec<&mps::bench::BenchResult> = if repeat > 1 {
                        println!(
                            "median of {repeat} rounds (min-max), us per particle-step; speed-up: each round's time on {} thread(s) over its time on the count",
                            rows.iter().map(|r| r.threads).min().unwrap_or(1)
                        );
                        println!(
                            "threads  us/particle-step         cpu us/particle-step  speed-up"
                        );
                        let range = |s: mps::bench::Spread, d: usize| {
                            format!("{:.d$} ({:.d$}-{:.d$})", s.median, s.min, s.max)
                        };
                        for s in &summary {
                            println!(
                                "{:>7}  {:<23}  {:<20.3}  {}",
                                s.threads,
                                range(s.us_per_particle_step, 3),
                                s.cpu_us_per_particle_step.median,
                                s.speedup.map_or("-".to_string(), |u| range(u, 2))
                            );
                        }
                        println!(
                            "time by stage, us per particle-step (share of the wall time), each count's median run:"
                        );
                        summary.iter().map(|s| &rows[s.median_run]).collect()
                    } else {
                        println!("time by stage, us per particle-step (share of the wall time):");
                        rows.iter().collect()
                    };
                    for r in split_of {
                        let per = 1e6 / (r.particles as f64 * r.steps.max(1) as f64);
                        let split: Vec<String> = mps::timing::Stage::ALL
                            .iter()
                            .filter(|&&s| r.stages.get(s) > 0.0)
                            .map(|&s| {
                                format!(
                                    "{} {:.3} ({:.0} %)",
                                    s.name(),
                                    r.stages.get(s) * per,
                                    100.0 * r.stages.get(s) / r.wall_s
                                )
                            })
                            .collect();
                        println!("{:>7}  {}", r.threads, split.join(", "));
                        if r.hierarchy_builds > 0 {
                            println!(
                                "         multigrid hierarchy built {} times in {} steps",
                                r.hierarchy_builds, r.steps
                            );
                        }
                        let m = r.multigrid;
                        if m.cycle_s > 0.0 {
                            let per =
                                |t: f64| 1e6 * t / (r.particles as f64 * r.steps.max(1) as f64);
                            println!(
                                "         cg-sa, us per particle-step: aggregation {:.3}, prolongators {:.3}, Galerkin {:.3}, coarse Cholesky {:.3}, V-cycles {:.3}",
                                per(m.aggregate_s),
                                per(m.prolongate_s),
                                per(m.galerkin_s),
                                per(m.coarse_s),
                                per(m.cycle_s)
                            );
                        }
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Command::Show { preset, set } => match load(&preset, &set) {
            Ok(c) => {
                print!("{}", toml::to_string(&c).expect("a case serialises"));
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Run {
            case,
            out,
            restart,
            set,
            threads,
            force,
        } => run_command(case, out, restart, set, threads, force),
        Command::Restart { dir, threads } => {
            run_command(None, None, Some(dir), vec![], threads, false)
        }
    }
}

/// `mps run` (and `mps restart DIR`, the same as `mps run --restart DIR`).
fn run_command(
    case: Option<String>,
    out: Option<PathBuf>,
    restart: Option<PathBuf>,
    set: Vec<String>,
    threads: Option<usize>,
    force: bool,
) -> ExitCode {
    let c = match case_or_run(case.as_deref(), restart.as_deref(), "restart", &set) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let out = restart
        .clone()
        .or(out)
        .unwrap_or_else(|| PathBuf::from("runs").join(format!("{}-{}", c.name, timestamp())));
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let opts = RunOptions {
        out_dir: out.clone(),
        threads,
        force,
        restart: restart.is_some(),
        stop: stop_on_signals(),
    };
    let bar = std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template("{bar:40} t = {msg} [{elapsed_precise} < {eta_precise}]")
                .expect("valid template"),
        );
        b
    });
    let mut last_log = Instant::now();
    let mut on_progress = |p: &Progress| {
        let sps = (p.steps - p.start_step) as f64 / p.wall_s.max(1e-9);
        let msg = format!(
            "{:.4} / {} s, step {}, {:.0} steps/s, |V|max {:.3} m/s, PPE iter {:.0}",
            p.time, p.end_time, p.steps, sps, p.max_speed, p.ppe_iterations
        );
        if let Some(b) = &bar {
            b.set_position((1000.0 * p.time / p.end_time) as u64);
            b.set_message(msg);
        } else if last_log.elapsed().as_secs_f64() > 5.0 || p.time >= p.end_time {
            tracing::info!("{msg}");
            last_log = Instant::now();
        }
    };
    tracing::info!(
        "running {} ({}D, l0 = {} m) into {}",
        c.name,
        c.dim,
        readable(c.l0),
        out.display()
    );
    let result = run_case(&c, &opts, &mut on_progress);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    match result {
        Ok(s) => {
            println!(
                "completed {}: {} particles, {} steps, {:.1} s wall, PPE iterations mean {:.1} max {}; output in {}",
                s.case,
                s.particles.total,
                s.steps,
                s.wall_time_s,
                s.ppe_iterations_mean,
                s.ppe_iterations_max,
                out.display()
            );
            ExitCode::SUCCESS
        }
        Err(mps::RunError::Interrupted { signal, .. }) => {
            eprintln!(
                "stopped: {}",
                result
                    .as_ref()
                    .err()
                    .map(|e| e.to_string())
                    .unwrap_or_default()
            );
            ExitCode::from((128 + signal.clamp(0, 127)) as u8)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
