//! Typed errors of the library, worded for the user (which file, which key, what was expected).

use crate::output::Failure;
use std::path::PathBuf;

/// A problem with a case description.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error("cannot read case file {file}: {source}")]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}: key `{key}`: {message}")]
    Invalid {
        file: String,
        key: String,
        message: String,
    },
    #[error("{file}, line {line}: key `{key}`: {message}")]
    InvalidAt {
        file: String,
        line: usize,
        key: String,
        message: String,
    },
    #[error("unknown preset `{0}` (run `mps presets` for the list)")]
    UnknownPreset(String),
    #[error("--set {arg}: {message}")]
    Set { arg: String, message: String },
}

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Case(#[from] CaseError),
    #[error(
        "run folder {0} exists and is not empty (use --force to overwrite, or --out for another)"
    )]
    OutputExists(PathBuf),
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    /// The blow-up guard or the pressure solver stopped the run; the diagnosis.
    #[error("step {} (t = {:.6} s): {}", .0.step, .0.time_s, .0.message)]
    BlowUp(Box<Failure>),
    /// SIGINT or SIGTERM (its number) stopped the run after writing a checkpoint.
    #[error(
        "interrupted by signal {signal} at step {step} (t = {time:.6} s); checkpoint {checkpoint}: continue with `mps run --restart {run_dir}`"
    )]
    Interrupted {
        signal: i32,
        step: usize,
        time: f64,
        checkpoint: String,
        run_dir: String,
    },
    /// `--restart`: no usable checkpoint, or one that belongs to another case.
    #[error("cannot restart from {dir}: {message}")]
    Restart { dir: PathBuf, message: String },
    /// `mps bench --from`: no usable checkpoint, or one this case cannot start from.
    #[error("cannot bench from {dir}: {message}")]
    BenchFrom { dir: PathBuf, message: String },
}

impl RunError {
    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RunError::Write {
            path: path.into(),
            source,
        }
    }
}
