//! `mps validate`: the validation cases (still water against hydrostatics, the dam break against
//! Martin & Moyce, the solitary wave against theory, the plate against the paper's timeline; the
//! 3D still tank in `--full`), each run into a run folder and measured as the acceptance tests
//! measure, with a report (`report.md`, `report.html`, the plots).

mod check;
pub mod dam_break;
pub mod plate;
mod report;
pub mod solitary_wave;
pub mod still_water;

pub use check::Check;
pub use report::{CaseResult, Report, write_report};

use crate::case::{Case, resolve};
use crate::output::plot::{self, Panel};
use crate::output::{Summary, readable};
use crate::run::{Observer, RunOptions, run_case_observed};
use std::path::Path;
use std::time::Instant;

/// Resolutions and lengths of the validation runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Coarse resolutions and short runs (about a minute on 2 cores).
    Quick,
    /// The paper's resolutions (hours), and the 3D case.
    Full,
}

impl Level {
    pub fn name(self) -> &'static str {
        match self {
            Level::Quick => "quick",
            Level::Full => "full",
        }
    }
}

/// Call `$self.see(sim)` with the simulation behind a `&dyn Any` (2D or 3D).
macro_rules! observe_any {
    ($self:ident, $sim:ident) => {
        if let Some(s) = $sim.downcast_ref::<crate::pipeline::Simulation<2>>() {
            $self.see(s);
        } else if let Some(s) = $sim.downcast_ref::<crate::pipeline::Simulation<3>>() {
            $self.see(s);
        }
    };
}
pub(crate) use observe_any;

/// The runner a validation case gets: runs its case with an observer, returns the summary.
pub type Runner<'a> = dyn FnMut(&mut (dyn Observer + Send)) -> Result<Summary, String> + 'a;

/// Plots of a case: (file stem, panels).
pub type Plots = Vec<(String, Vec<Panel>)>;

/// A validation case: its configuration at a level, and its measurement.
pub trait ValidationCase: Sync {
    /// Name in the report and of its run folder.
    fn name(&self) -> String;
    /// The case to run (validated by the caller with the scheme's defaults).
    fn case(&self, level: Level) -> Case;
    /// Run (through `run`, which writes the run folder `run_dir`) and measure: the checks and
    /// plots of the case.
    fn measure(&self, case: &Case, run_dir: &Path, run: &mut Runner<'_>) -> (Vec<Check>, Plots);
}

/// The validation cases of a level.
pub fn cases(level: Level) -> Vec<Box<dyn ValidationCase>> {
    let mut v: Vec<Box<dyn ValidationCase>> = vec![
        Box::new(still_water::StillWater { dim: 2 }),
        Box::new(dam_break::DamBreak),
        Box::new(solitary_wave::InitialWave),
        Box::new(solitary_wave::PistonWave),
        Box::new(plate::Plate),
    ];
    if level == Level::Full {
        v.push(Box::new(still_water::StillWater { dim: 3 }));
    }
    v
}

/// Resolve a case as a user's run gets it (scheme defaults, validation).
fn resolved(case: &Case, name: &str) -> Result<Case, String> {
    let table = match toml::Value::try_from(case) {
        Ok(toml::Value::Table(t)) => t,
        _ => return Err("the case does not serialise".into()),
    };
    resolve(table, &format!("validation case {name}")).map_err(|e| e.to_string())
}

/// The work of a case, roughly: fluid particles (its water's volume / l0^D) times steps
/// (end time / l0, the Courant step being proportional to l0).
fn work(case: &Case) -> f64 {
    let d = case.dim as usize;
    let volume: f64 = case
        .water
        .iter()
        .map(|b| {
            (0..d)
                .map(|k| (b.max[k] - b.min[k]).max(0.0))
                .product::<f64>()
        })
        .sum();
    volume / case.l0.powi(d as i32) * case.end_time / case.l0
}

/// Run one validation case (on one thread) into `out/runs/<name>`: its checks and plots.
fn run_one(
    vc: &dyn ValidationCase,
    level: Level,
    out: &Path,
    log: &(dyn Fn(&str) + Sync),
) -> std::io::Result<CaseResult> {
    let name = vc.name();
    let t0 = Instant::now();
    let run_dir = out.join("runs").join(&name);
    let mut plots_written = vec![];
    let (checks, case_desc) = match resolved(&vc.case(level), &name) {
        Err(e) => (vec![Check::missing(&name, "case", e)], String::new()),
        Ok(case) => {
            // the case run, where it is not the validation case's name (the near variant of
            // the plate at the quick level, the wave cases built on `solitary-wave`)
            let built = if case.name == name {
                String::new()
            } else {
                format!("the case `{}`, ", case.name)
            };
            log(&format!(
                "{name}: {built}{}D, l0 = {} m, to {} s",
                case.dim,
                readable(case.l0),
                readable(case.end_time)
            ));
            let opts = RunOptions {
                out_dir: run_dir.clone(),
                threads: 1,
                force: true,
                ..Default::default()
            };
            let mut runner = |obs: &mut (dyn Observer + Send)| {
                run_case_observed(&case, &opts, &mut |_| {}, obs).map_err(|e| e.to_string())
            };
            let (checks, plots) = vc.measure(&case, &run_dir, &mut runner);
            for (stem, panels) in plots {
                let rel = format!("plots/{name}_{stem}.png");
                match plot::time_series(&out.join(&rel), &panels) {
                    Ok(()) => plots_written.push(rel),
                    Err(e) => log(&format!("warning: plot {rel}: {e}")),
                }
            }
            // the run's own plots
            let mut own: Vec<_> = std::fs::read_dir(run_dir.join("plots"))
                .into_iter()
                .flatten()
                .flatten()
                .map(|e| e.path())
                .filter(|p| p.extension().is_some_and(|e| e == "png"))
                .collect();
            own.sort();
            for p in own {
                let rel = format!(
                    "plots/{name}_{}",
                    p.file_name().unwrap_or_default().to_string_lossy()
                );
                crate::output::atomic::write_bytes(&out.join(&rel), &std::fs::read(&p)?, false)?;
                plots_written.push(rel);
            }
            let desc = format!(
                "{built}{}D, l0 = {} m, to {} s (run folder `runs/{name}`)",
                case.dim,
                readable(case.l0),
                readable(case.end_time)
            );
            (checks, desc)
        }
    };
    let wall_s = t0.elapsed().as_secs_f64();
    let failed = checks.iter().filter(|c| !c.pass).count();
    log(&format!(
        "{name}: {} checks, {failed} failed, {wall_s:.0} s",
        checks.len()
    ));
    Ok(CaseResult {
        case: name,
        description: case_desc,
        checks,
        plots: plots_written,
        wall_s,
    })
}

/// Run the validation cases into `out` (`runs/<case>/`, `plots/`) and write the report.
///
/// The cases run side by side, `threads` at a time, each on one thread (the solver gains little
/// from a second thread, a second case gains all of it), the longest first; the report keeps
/// the order of `cases`.
pub fn validate(
    cases: &[Box<dyn ValidationCase>],
    level: Level,
    out: &Path,
    threads: usize,
    log: impl FnMut(&str) + Send,
) -> Result<Report, std::io::Error> {
    let started = Instant::now();
    std::fs::create_dir_all(out.join("plots"))?;
    let log = std::sync::Mutex::new(log);
    let say = |m: &str| (log.lock().unwrap_or_else(|e| e.into_inner()))(m);
    // the longest first, by the estimate particles x steps
    let cost: Vec<f64> = cases
        .iter()
        .map(|vc| resolved(&vc.case(level), &vc.name()).map_or(0.0, |c| work(&c)))
        .collect();
    let mut order: Vec<usize> = (0..cases.len()).collect();
    order.sort_by(|&a, &b| cost[b].total_cmp(&cost[a]));
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::<(usize, std::io::Result<CaseResult>)>::new());
    std::thread::scope(|scope| {
        for _ in 0..threads.clamp(1, cases.len().max(1)) {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(&index) = order.get(k) else { break };
                    let result = run_one(cases[index].as_ref(), level, out, &say);
                    results
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push((index, result));
                }
            });
        }
    });
    let mut results = results.into_inner().unwrap_or_else(|e| e.into_inner());
    results.sort_by_key(|r| r.0);
    let results = results
        .into_iter()
        .map(|(_, r)| r)
        .collect::<std::io::Result<Vec<_>>>()?;
    let report = Report {
        level: level.name().into(),
        cases: results,
        wall_s: started.elapsed().as_secs_f64(),
        threads,
    };
    write_report(out, &report)?;
    Ok(report)
}
