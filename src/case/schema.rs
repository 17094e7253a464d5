//! The case file schema (serde): every key is named here, unknown keys are rejected.

use crate::method::{MethodParams, Scheme};
use crate::waves::{GoringPiston, Theory};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// A complete case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Case name (the run folder is named after it).
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// 2 (x-z plane) or 3.
    pub dim: u8,
    /// Particle spacing (m).
    pub l0: f64,
    /// Simulated time (s): the run ends at this time.
    pub end_time: f64,
    /// Time at the start of the run (s), 0 by default: the time a solitary initial condition
    /// stands for (its crest where a piston's wave would be then). Not with a moving solid (a
    /// motion law starts from the block's rest position at t = 0).
    #[serde(default)]
    pub start_time: f64,
    /// Named method configuration that supplies the defaults of `[method]`.
    #[serde(default)]
    pub scheme: Scheme,
    #[serde(default)]
    pub fluid: FluidProps,
    pub tank: Tank,
    /// Rectangular blocks of water at rest.
    #[serde(default)]
    pub water: Vec<Block>,
    /// Solid blocks (a plate, an obstacle): wall particles on every face, dummies inside.
    #[serde(default)]
    pub solid: Vec<SolidBlock>,
    /// Initial conditions other than still water.
    #[serde(default)]
    pub initial: InitialConditions,
    #[serde(default)]
    pub method: MethodParams,
    #[serde(default)]
    pub output: OutputParams,
    #[serde(default)]
    pub probes: Probes,
}

/// Physical properties (water by default).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FluidProps {
    /// kg/m3
    pub density: f64,
    /// Kinematic viscosity (m2/s).
    pub viscosity: f64,
    /// Gravity (m/s2), pointing down (-z).
    pub gravity: f64,
}

impl Default for FluidProps {
    fn default() -> Self {
        Self {
            density: 1000.0,
            viscosity: 1.0e-6,
            gravity: 9.81,
        }
    }
}

/// A tank open at the top; its inner faces are x = 0, x = length, z = 0 (and y = 0, y = width).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tank {
    /// Inner length along x (m).
    pub length: f64,
    /// Inner height of the walls (m).
    pub height: f64,
    /// Inner width along y (m), 3D only.
    #[serde(default)]
    pub width: f64,
    /// Solid layers (1 wall + dummies); 0 means enough for the number-density radius.
    #[serde(default)]
    pub wall_layers: u32,
}

/// An axis-aligned box; coordinates (x, z) in 2D, (x, y, z) in 3D.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

/// A solid block: a wall layer on every exposed face, dummies inside. A face resting on the tank
/// floor is not exposed; tank wall particles the block covers are left out (the block replaces
/// them, as a piston replaces the end wall).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidBlock {
    pub name: String,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
    /// Where the block's particles sit: on the water's lattice (the default) or exactly at `min`.
    #[serde(default)]
    pub placement: Placement,
    /// Prescribed motion along x.
    #[serde(default)]
    pub motion: Motion,
}

/// Where a solid block's particles sit, `placement = "..."`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Placement {
    /// On the water's lattice: every face on the lattice line nearest it, so a face moves by up
    /// to l0/2 from where the case puts it.
    #[default]
    Lattice,
    /// On the block's own lattice, counted from `min`: the faces at `min` exactly, the block's
    /// size rounded to whole layers (so a face at `max` moves by up to l0/2). For a fixed block
    /// clear of the water and the other solids (a plate at a clearance above the water), whose
    /// particles need not line up with the water's.
    Exact,
}

/// The cells of one axis of a solid block as built: particle centres at
/// `origin + (i + 1/2) l0` for `lo <= i < hi`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisCells {
    pub origin: f64,
    pub lo: i64,
    pub hi: i64,
}

impl AxisCells {
    /// Particle layers across the axis.
    pub fn layers(&self) -> i64 {
        self.hi - self.lo
    }
    /// The block's faces as built along the axis (m).
    pub fn faces(&self, l0: f64) -> (f64, f64) {
        (
            self.origin + self.lo as f64 * l0,
            self.origin + self.hi as f64 * l0,
        )
    }
}

impl SolidBlock {
    /// The cells of axis `k` at spacing `l0`, by the block's [`Placement`].
    pub fn axis_cells(&self, k: usize, l0: f64) -> AxisCells {
        let (min, max) = (self.min[k], self.max[k]);
        match self.placement {
            Placement::Lattice => AxisCells {
                origin: 0.0,
                lo: (min / l0).round() as i64,
                hi: (max / l0).round() as i64,
            },
            Placement::Exact => AxisCells {
                origin: min,
                lo: 0,
                hi: ((max - min) / l0).round() as i64,
            },
        }
    }

    /// The faces as built along axis `k` (m).
    pub fn built_faces(&self, k: usize, l0: f64) -> (f64, f64) {
        self.axis_cells(k, l0).faces(l0)
    }
}

/// A prescribed motion of a solid along x (the wave direction), `law = "..."`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "law", rename_all = "lowercase", deny_unknown_fields)]
pub enum Motion {
    /// At rest.
    #[default]
    Fixed,
    /// Goring (1979) piston for a solitary wave of `height` (m) on still water `depth` (m; 0: the
    /// case's still-water depth), starting at `start` (s) (method.md section 7). `theory`:
    /// the profile the piston follows, "first" (Goring's, the paper's) or "third" (the
    /// third-order profile and celerity: the stroke that displaces the third-order wave's water).
    Goring {
        height: f64,
        #[serde(default)]
        depth: f64,
        #[serde(default)]
        start: f64,
        #[serde(default)]
        theory: Theory,
    },
    /// Regular waves: X = (stroke/2) sin(2 pi (t - start)/period), ramped in over `ramp` seconds
    /// (0: one period).
    Sinusoidal {
        stroke: f64,
        period: f64,
        #[serde(default)]
        start: f64,
        #[serde(default)]
        ramp: f64,
    },
    /// Displacement from a CSV file with the header `time_s,x_m` (a relative path is taken from
    /// the case file's folder).
    Table { file: PathBuf },
}

/// Initial conditions on top of the still water of the `[[water]]` blocks.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialConditions {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solitary: Option<SolitaryInit>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perturbation: Option<Perturbation>,
}

/// One member of an ensemble of runs: every fluid particle's initial position moved by a
/// pseudo-random offset of at most `amplitude` l0 along each axis, the same for the same
/// member and particle on any machine and thread count. A violent flow (an impact) turns such
/// a difference into a different run; the spread over members is the uncertainty of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Perturbation {
    /// Which member: each has its own offsets; 0 moves nothing (the unperturbed run).
    pub member: u32,
    /// Largest offset along an axis, a fraction of l0 (at most 0.01).
    #[serde(default = "default_perturbation_amplitude")]
    pub amplitude: f64,
}

fn default_perturbation_amplitude() -> f64 {
    1e-6
}

/// A solitary wave already in the tank: surface and velocity from the theory, crest at `crest`
/// (x, m), moving towards +x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolitaryInit {
    pub height: f64,
    pub crest: f64,
    #[serde(default)]
    pub theory: Theory,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputParams {
    /// Interval of particle snapshots (s); 0 writes none.
    pub interval: f64,
    /// Interval of probe samples (s).
    pub probe_interval: f64,
    /// Times (s) of the particle plots `plots/snapshot_<t>.png` (particles coloured by
    /// pressure); the time step lands on them exactly. They are marked on `plots/force.png`.
    pub snapshot_times: Vec<f64>,
    /// A checkpoint every this many steps (0: none by step count).
    pub checkpoint_steps: usize,
    /// A checkpoint every this many seconds of wall time (0: none by wall time).
    pub checkpoint_wall_s: f64,
}

impl Default for OutputParams {
    fn default() -> Self {
        Self {
            interval: 0.05,
            probe_interval: 0.005,
            snapshot_times: vec![],
            checkpoint_steps: 0,
            checkpoint_wall_s: 600.0,
        }
    }
}

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Probes {
    pub pressure: Vec<PressureProbe>,
    /// Wave gauges: free-surface elevation above still water.
    pub gauge: Vec<GaugeSpec>,
    /// Dam-break surge front and residual column height.
    pub front: bool,
}

/// A wave gauge at station `x` (and `y` in 3D; default the tank's centre line).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaugeSpec {
    pub name: String,
    pub x: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<f64>,
}

/// Mean pressure of the fluid and wall particles within a radius of a point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureProbe {
    pub name: String,
    pub position: Vec<f64>,
    /// Radius (m); 0 means 2 l0.
    #[serde(default)]
    pub radius: f64,
}

impl Case {
    /// Deepest still water as built: the highest top of the water blocks, on the lattice (a
    /// block's top is rounded to a whole number of particle layers).
    pub fn depth(&self) -> f64 {
        let d = self.dim as usize;
        let top = self
            .water
            .iter()
            .map(|b| b.max.get(d.saturating_sub(1)).copied().unwrap_or(0.0))
            .fold(0.0, f64::max);
        if self.l0 > 0.0 && top.is_finite() {
            (top / self.l0).round() * self.l0
        } else {
            top
        }
    }

    /// The moving body's Goring piston, if any.
    pub fn goring(&self) -> Option<GoringPiston> {
        self.solid.iter().find_map(|b| match b.motion {
            Motion::Goring {
                height,
                depth,
                start,
                theory,
            } => Some(GoringPiston::with_theory(
                height,
                self.depth_or(depth),
                self.fluid.gravity,
                start,
                theory,
            )),
            _ => None,
        })
    }

    /// A depth key of a wave law: its value, or the still water as built where it is 0.
    pub fn depth_or(&self, depth: f64) -> f64 {
        if depth > 0.0 { depth } else { self.depth() }
    }

    /// Number of solid layers of the tank walls.
    pub fn wall_layers(&self) -> u32 {
        if self.tank.wall_layers > 0 {
            self.tank.wall_layers
        } else {
            self.method.re_number_density.floor().max(1.0) as u32 + 1
        }
    }
}
