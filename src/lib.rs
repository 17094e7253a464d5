//! # mps: a Moving Particle Semi-implicit solver for violent free-surface flows, 2D and 3D
//!
//! The method follows Zhang, Tang & Wan (2016) and the MPS literature (see `method.md` of the
//! project's specification): a semi-implicit step with an explicit viscosity/gravity predictor,
//! a pressure Poisson equation with a mixed source term solved by preconditioned conjugate
//! gradient, and a pressure-gradient correction, with the stabilising remedies (corrected
//! gradient, particle shifting, quasi-compressibility, collision model) as settings.
//!
//! One code path serves 2D and 3D: every stage is generic over the dimension `D`.
//!
//! Layout: [`case`] (schema, presets, builder) -> [`pipeline::Simulation`] (the stages of
//! [`step`] in order, on [`neighbours`] and [`operators`], with the prescribed motions of
//! [`bodies`]) -> [`probes`] and [`output`]; [`waves`] holds the solitary-wave theory and the
//! Goring trajectory; [`run`] drives a case into a run folder.

// Loops over the D components of fixed-size vectors read best with an index.
#![allow(clippy::needless_range_loop)]

pub mod bench;
pub mod bodies;
pub mod case;
pub mod checkpoint;
pub mod convergence;
pub mod dim;
pub mod error;
pub mod guard;
pub mod kernel;
pub mod linsolve;
pub mod method;
pub mod neighbours;
pub mod operators;
pub mod output;
pub mod particles;
pub mod pieces;
pub mod pipeline;
pub mod probes;
pub mod rows;
pub mod run;
pub mod step;
pub mod timing;
pub mod validate;
pub mod waves;
pub mod weights;

pub use error::{CaseError, RunError};
