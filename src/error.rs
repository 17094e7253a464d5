//! Typed errors of the library, worded for the user (which file, which key, what was expected).

use crate::linsolve::SolverError;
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
    #[error("step {step} (t = {time:.6} s): {source}")]
    Solver {
        step: usize,
        time: f64,
        source: SolverError,
    },
    #[error("step {step} (t = {time:.6} s): {message}")]
    BlowUp {
        step: usize,
        time: f64,
        message: String,
    },
}

impl RunError {
    pub fn write(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RunError::Write {
            path: path.into(),
            source,
        }
    }
}
