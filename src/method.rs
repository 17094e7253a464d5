//! Every choice of the method (method.md sections 3-6 and 10) as a setting, with named schemes.

use crate::kernel::KernelKind;
use crate::linsolve::Reuse;
use serde::{Deserialize, Serialize};

/// Form of the pressure gradient (Eq. 4 and its alternatives).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GradientKind {
    /// The paper's (P_j + P_i) form: pairwise momentum conserving.
    Symmetric,
    /// Koshizuka's (P_j - P_min) form.
    Koshizuka,
    /// Corrective matrix (Khayyer & Gotoh 2011): exact for linear fields on any support.
    Corrected,
}

/// What the velocity filter smooths.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FilterForm {
    /// V_j - V_i: also pulls a linear velocity field towards its neighbours' mean where the
    /// support is one-sided (free surface, walls), a first-order damping of the flow there.
    Plain,
    /// V_j - V_i - (G_i + G_j)/2 r_ij with G the corrected velocity gradient: zero for every
    /// linear field on any support, so only the particle-scale part is damped.
    LinearExact,
}

/// The order the fluid particles are sorted into every `reorder_interval` steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ParticleOrder {
    /// Cell index order of cells one l0 wide centred on the lattice, x fastest (rows, then
    /// layers): the order the builder fills the lattice in, so a sort of the initial lattice
    /// moves nothing and a later one puts back the particles that drifted into other cells.
    Lattice,
    /// Morton (Z) order of the neighbour-search cells, each cell's particles in their
    /// previous order.
    Morton,
    /// The lattice cells in columns [`COLUMN`] cells wide along every horizontal axis, the
    /// lattice order within a column (x fastest, then y, then up), the columns one after
    /// another, x fastest: a neighbour one row up is at most `COLUMN` places away in 2D
    /// (`COLUMN`^2 in 3D), however long the tank.
    Columns,
}

/// The width of a column of [`ParticleOrder::Columns`], in lattice cells.
pub const COLUMN: u64 = 32;

/// Reference pressure subtracted in the difference forms of the gradient.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GradientReference {
    /// P_j - P_i: consistent; no built-in repulsion.
    Own,
    /// P_j - min(P) over the support: repulsive, stabilising, first-order inconsistent.
    Minimum,
}

/// Free-surface detection (Eq. 10-11).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SurfaceParams {
    /// Surface if n* < beta n0.
    pub beta: f64,
    /// Also test |F| > alpha |F|0 (Eq. 11).
    pub f_test: bool,
    /// alpha of the |F| test, relative to |F|0 of a flat surface.
    pub alpha: f64,
    /// Confirm a candidate (n* < beta n0) by its surface vector: it is surface only if
    /// |F| > confirm_alpha |F|0 or n* < confirm_beta n0. Keeps a slightly thinned interior
    /// particle (a symmetric deficit, small |F|) from becoming a P = 0 hole.
    pub confirm: bool,
    /// |F| threshold of the confirmation, relative to |F|0.
    pub confirm_alpha: f64,
    /// n* / n0 below which a candidate is surface without the |F| check.
    pub confirm_beta: f64,
}

impl Default for SurfaceParams {
    fn default() -> Self {
        Self {
            beta: 0.97,
            f_test: false,
            alpha: 0.9,
            confirm: false,
            confirm_alpha: 0.2,
            confirm_beta: 0.9,
        }
    }
}

/// Collision model (method.md section 5, step 3).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollisionParams {
    pub enabled: bool,
    /// Distance below which approaching particles collide, in l0.
    pub distance: f64,
    /// Restitution of the normal relative velocity.
    pub restitution: f64,
    /// After the step, a fluid particle nearer than this (in l0) to the face of its nearest
    /// wall particle is put back (src/step/clearance.rs); 0 turns it off.
    pub wall_clearance: f64,
}

impl Default for CollisionParams {
    fn default() -> Self {
        Self {
            enabled: true,
            distance: 0.5,
            restitution: 0.2,
            wall_clearance: 0.5,
        }
    }
}

/// Particle shifting (Lind et al. 2012 form, free-surface aware).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShiftingParams {
    pub enabled: bool,
    /// Dimensionless strength at rest: shift = -A l0^2 grad C each step, with
    /// A = clamp(flow_coefficient |V_i| dt / l0, floor, max_coefficient); the floor is this
    /// coefficient, or with `agitated_coefficient` above it
    /// clamp(agitated_coefficient C / agitated_courant, coefficient, agitated_coefficient),
    /// C = max_i |V_i| dt / l0 the flow's own Courant number in the step. The default (since
    /// stop 32) ties the floor to the flow: 0.001 where the water is still, 0.01 from C = 0.1
    /// on. A floor of 0.01 everywhere (stops 15-31) stirs the still tank of case 1 (l0 = 5 mm,
    /// 10 s): single snapshots after 1 s read 0.59-1.35 rho g and up to 0.02 m/s (0.001:
    /// 0.994 rho g, 7e-4 m/s); 0.001 everywhere leaves the violent dam break against an
    /// obstacle of `examples/` with too little order (README, "Scheme comparison").
    pub coefficient: f64,
    /// The floor of A in an agitated flow, reached when the flow's Courant number is
    /// `agitated_courant` or more (default 0.01); at or below `coefficient` the floor is
    /// `coefficient` always (0: the floor of stops 15-31 with `coefficient = 0.01`).
    pub agitated_coefficient: f64,
    /// The flow's Courant number max |V| dt / l0 at which the floor reaches
    /// `agitated_coefficient` (linearly from 0).
    pub agitated_courant: f64,
    /// Part of A that grows with the distance a particle travels in the step (Xu et al. 2009):
    /// a flowing region is kept ordered, a still one is left alone.
    pub flow_coefficient: f64,
    /// Upper bound of A, reached where a particle travels 3 % of l0 or more in a step (the
    /// crest of a wave, a surge). 0.3 against 0.1 (stop 15, l0 = 4 mm): the piston wave's crest
    /// at 0.61 m -5.1 % of H against -7.6 % (0.05: -13 %; 0.5: -5.3 %), the dam-break front's
    /// mean error 12.85 % against 13.9 % (l0 = a/40), and the plate of case 4 wetted on its top
    /// at 4 mm; a still tank is unchanged (its particles travel far less).
    pub max_coefficient: f64,
    /// Largest shift in one step, in l0.
    pub max_shift: f64,
    /// Carry the velocity with the shift to first order: V_i += (grad V)_i dr_i.
    pub velocity_correction: bool,
    /// Which particles get only the tangential part of the shift (the part along the local
    /// surface normal removed; the normal is the particle's own grad C, so none is left).
    pub tangential_band: TangentialBand,
}

/// The particles near the free surface whose shift is made tangential (`method.shifting`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TangentialBand {
    /// The free-surface particles and every fluid particle within the shifting radius of one
    /// (the default; Lind et al. 2012): the top two layers or so are not shifted at all.
    SurfaceAndNeighbours,
    /// The free-surface particles only: the layer under the surface is shifted in full and
    /// closes up on the surface layer. Measured (stop 16, l0 = 4 mm): the piston wave's crest at
    /// 0.61 m -1.7 % of H against -5.1 %, but it arrives 0.022 s late (0.006 s) and 6 % wide, and
    /// the first sloshing mode of case 1 (l0 = 5 mm) *grows* 28 % in 3 s (the default: -10 %),
    /// its period -2.2 % (-0.4 %): the outward shift under the surface feeds energy into a
    /// wave (with `velocity_correction` as well it still grows 25 %). Not the default.
    Surface,
}

impl Default for ShiftingParams {
    fn default() -> Self {
        Self {
            enabled: true,
            coefficient: 0.001,
            agitated_coefficient: 0.01,
            agitated_courant: 0.1,
            flow_coefficient: 10.0,
            max_coefficient: 0.3,
            max_shift: 0.2,
            velocity_correction: false,
            tangential_band: TangentialBand::SurfaceAndNeighbours,
        }
    }
}

/// Linear solver of the pressure equation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SolverKind {
    /// Jacobi-preconditioned conjugate gradient.
    CgJacobi,
    /// Conjugate gradient preconditioned by one algebraic-multigrid V-cycle (Ruge-Stueben
    /// coarsening, symmetric Gauss-Seidel); the hierarchy is carried over later steps through
    /// the particles' identities and rebuilt when the iterations grow (`amg_rebuild_growth`,
    /// `amg_max_reuse`).
    CgAmg,
    /// The default: `cg-sa`, in 2D and 3D (the faster: BENCHMARKS.md, stop 22; in 3D with its
    /// own strength threshold `sa_theta_3d`, the solve 4 times faster than `cg-amg`'s).
    Auto,
    /// Conjugate gradient preconditioned by one V-cycle of our own smoothed-aggregation
    /// hierarchy (src/linsolve/multigrid), built in parallel on the matrix every solve, with a
    /// Chebyshev smoother and a dense Cholesky solve on the coarsest level (`sa_theta`,
    /// `sa_theta_3d`, `sa_smoother_degree`, `sa_coarse_size`).
    CgSa,
    /// Sparse Cholesky (faer): exact, for tests and small cases.
    Direct,
}

/// Coarsening of the multigrid hierarchy (`cg-amg`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AmgCoarsening {
    /// Classical Ruge-Stueben C/F splitting with direct interpolation.
    RugeStueben,
    /// Plain aggregation (piecewise-constant prolongation, over-interpolation 1.5).
    Aggregation,
    /// Smoothed aggregation (Jacobi-smoothed prolongation).
    SmoothedAggregation,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverParams {
    pub kind: SolverKind,
    /// Relative residual |b - Ax| / |b|.
    pub tolerance: f64,
    pub max_iterations: usize,
    /// `cg-amg`: rebuild the hierarchy once a solve takes more than this many times the
    /// iterations of the solve that built it.
    pub amg_rebuild_growth: f64,
    /// `cg-amg`: rebuild the hierarchy at the latest after this many solves (1: every step).
    pub amg_max_reuse: usize,
    /// `cg-amg`: how the hierarchy coarsens.
    pub amg_coarsening: AmgCoarsening,
    /// `cg-sa` in 2D: a_ij is a strong connection if |a_ij| >= sa_theta sqrt(a_ii a_jj). On a
    /// lattice with the radius 2.1 l0 the nearest neighbours sit at 0.17 and the diagonal ones
    /// at 0.074 of that bound.
    pub sa_theta: f64,
    /// `cg-sa` in 3D, the same test: on the lattice the face neighbours sit at 0.076, the edge
    /// ones at 0.034, the corner ones at 0.015 (a threshold at 0.08, the 2D one, leaves the
    /// interior almost without strong connections: 55 iterations a solve against 11).
    pub sa_theta_3d: f64,
    /// `cg-sa`: degree of the Chebyshev smoother (products with the matrix per smoothing).
    pub sa_smoother_degree: usize,
    /// `cg-sa`: coarsen until a level has at most this many unknowns; it is solved exactly
    /// (dense Cholesky).
    pub sa_coarse_size: usize,
    /// `cg-sa`: rebuild the hierarchy at the latest after this many solves (1: every step).
    pub sa_max_reuse: usize,
    /// `cg-sa`: rebuild the hierarchy once a solve takes more than this many times the
    /// iterations of the solve that built it.
    pub sa_rebuild_growth: f64,
    /// `cg-sa`: the cost of building a hierarchy, in iterations of the solve; the hierarchy is
    /// rebuilt once a solve takes at least the mean cost per solve since the last build, the
    /// build included (the renewal rule; 0: only `sa_rebuild_growth` and `sa_max_reuse`).
    pub sa_build_cost: f64,
}

impl SolverParams {
    /// The settings a run in `dim` dimensions solves with: `auto` resolved (to `cg-sa`), and
    /// `sa_theta` the strength threshold of that dimension (`sa_theta_3d` in 3D).
    pub fn for_dimension(&self, dim: usize) -> Self {
        let mut p = *self;
        if p.kind == SolverKind::Auto {
            p.kind = SolverKind::CgSa;
        }
        if dim == 3 {
            p.sa_theta = p.sa_theta_3d;
        }
        p
    }

    /// When `cg-amg` rebuilds its hierarchy.
    pub fn amg_reuse(&self) -> Reuse {
        Reuse {
            max: self.amg_max_reuse,
            growth: self.amg_rebuild_growth,
            build_cost: 0.0,
        }
    }

    /// When `cg-sa` rebuilds its hierarchy.
    pub fn sa_reuse(&self) -> Reuse {
        Reuse {
            max: self.sa_max_reuse,
            growth: self.sa_rebuild_growth,
            build_cost: self.sa_build_cost,
        }
    }
}

impl Default for SolverParams {
    fn default() -> Self {
        Self {
            kind: SolverKind::Auto,
            tolerance: 1e-8,
            max_iterations: 5000,
            amg_rebuild_growth: 1.5,
            amg_max_reuse: 1,
            amg_coarsening: AmgCoarsening::RugeStueben,
            sa_theta: 0.08,
            sa_theta_3d: 0.025,
            sa_smoother_degree: 1,
            sa_coarse_size: 500,
            sa_max_reuse: 10,
            sa_rebuild_growth: 3.0,
            sa_build_cost: 15.0,
        }
    }
}

/// How wall particles get their pressure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum WallPressure {
    /// Wall particles are unknowns of the pressure equation (Eq. 9), the paper's; dummies
    /// take no part.
    Solved,
    /// Every solid particle within the Laplacian radius of fluid carries the pressure of the
    /// fluid extrapolated by the wall condition dP/dn = (rho/dt) (V* - V_wall).n (hydrostatic
    /// at rest), as a symmetric row of the same matrix; the divergence source then sums over
    /// fluid only. Makes a still tank an exact discrete equilibrium near walls and corners.
    Extrapolated,
}

/// All method settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MethodParams {
    pub kernel: KernelKind,
    /// Radius of number density, gradient, divergence and surface vector, in l0.
    pub re_number_density: f64,
    /// Radius of the Laplacian in 2D, in l0.
    pub re_laplacian_2d: f64,
    /// Radius of the Laplacian in 3D, in l0.
    pub re_laplacian_3d: f64,
    pub gradient: GradientKind,
    pub gradient_reference: GradientReference,
    pub surface: SurfaceParams,
    /// Weight of the number-density term in the mixed source (Eq. 9).
    pub gamma: f64,
    /// Quasi-compressibility kappa (1/Pa); 0 turns it off.
    pub compressibility: f64,
    /// Set negative pressure to zero after the solve.
    pub clamp_negative_pressure: bool,
    /// With the clamp, also set the negative pressures of the fixed solid blocks (plates; not
    /// the tank, not a moving piston: walls at the waterline) to zero: a plate above the water, its pressure extrapolated
    /// hydrostatically from the surface below, does not suck the water onto it (with the
    /// suction, green water on the plate of case 4 blew the run up near 2 s). The tank's walls
    /// keep their waterline suction, which the still tank's equilibrium needs (clamping it too
    /// raised the still tank's rms speed at 10 s from 5.7e-4 to 1.3e-3 m/s).
    pub clamp_wall_pressure: bool,
    /// With the clamp, bound the pressure of the other solid particles (the tank's walls, a
    /// wavemaker) below by the deepest suction their rows carry at rest, -rho |g| r_lap (a wall
    /// particle's extrapolated pressure is its fluid neighbours' plus rho g over their height
    /// difference, at most the Laplacian radius r_lap, and the water's own pressure is at least
    /// zero). What is beyond it is the wall pulling on water that leaves it: in the violent
    /// dam break of `examples/dam-break-obstacle-2d.toml` water rebounding from the floor in
    /// the obstacle's lee gave the floor's rows -5.3e5 Pa, which sucked a fluid particle at
    /// zero pressure through the floor at 47 m/s in one step (stop 32). The water cannot be in
    /// tension (the clamp), and neither can a wall pull it.
    pub bound_wall_suction: bool,
    pub collision: CollisionParams,
    pub shifting: ShiftingParams,
    /// Strength of the velocity filter per step (0 turns it off).
    pub velocity_filter: f64,
    /// What the velocity filter smooths.
    pub velocity_filter_form: FilterForm,
    /// Factor on the number-density term of the source (the textbook code's relaxation).
    pub pnd_relaxation: f64,
    /// Courant number C of dt = C l0 / max|V|.
    pub courant: f64,
    /// Largest time step (s); 0 means C l0 / sqrt(g d) with d the deepest still water.
    pub dt_max: f64,
    pub wall_pressure: WallPressure,
    /// With the extrapolated wall pressure: a free-surface fluid particle moving away from a
    /// side wall (a wall particle whose normal is within 30 degrees of horizontal) is let go,
    /// its impulse term in the wall condition counting approach only; the water below the
    /// surface, and any water on a floor or under a ceiling, is still held both ways. Off, the
    /// wall pulls a separating film back with rho U.n d_n / dt, a suction that grows as the
    /// step shrinks: a film falling down a wall after a splash drew -4.7e5 Pa and blew up a
    /// falling-block case at 1.0 s. (Let go from the floor too, a dam-break front's tip hopped
    /// off it.)
    pub surface_separation: bool,
    /// Depth of a free-surface fluid particle's centre below the water's surface, in l0, whose
    /// pressure its Dirichlet condition takes instead of P = 0 (0: the paper's P = 0). A
    /// particle stands for the volume l0^D around it, so the surface lies half a spacing beyond
    /// the centres of the top layer; with P = 0 at those centres every pressure below is short
    /// of the hydrostatic by rho g l0 / 2, a load of rho g l0 / 2 on each wetted face of a body
    /// that the water does not close over (at l0 = 4 mm 20 Pa, 6 N/m on case 4's wetted plate),
    /// a first-order error in l0. The surface particle's pressure is the last step's pressure
    /// gradient extrapolated h l0 along the surface's normal (out of the water), bounded to
    /// [0, rho |g| h l0]: the hydrostatic head at rest, nothing in free fall, and no more than
    /// the hydrostatic head in an impact.
    pub surface_head: f64,
    pub solver: SolverParams,
    /// Sort the fluid particles along the cells every this many steps (0: never). Changes
    /// only the order of sums, not the method.
    pub reorder_interval: usize,
    /// The order of that sort.
    pub reorder_order: ParticleOrder,
}

impl Default for MethodParams {
    fn default() -> Self {
        Self {
            kernel: KernelKind::Modified,
            re_number_density: 2.1,
            re_laplacian_2d: 2.1,
            re_laplacian_3d: 2.1,
            gradient: GradientKind::Corrected,
            gradient_reference: GradientReference::Own,
            surface: SurfaceParams::default(),
            gamma: 0.01,
            compressibility: 0.0,
            clamp_negative_pressure: true,
            clamp_wall_pressure: true,
            bound_wall_suction: true,
            collision: CollisionParams::default(),
            shifting: ShiftingParams::default(),
            velocity_filter: 0.05,
            velocity_filter_form: FilterForm::Plain,
            pnd_relaxation: 1.0,
            courant: 0.2,
            dt_max: 0.0,
            wall_pressure: WallPressure::Extrapolated,
            surface_separation: true,
            surface_head: 0.5,
            solver: SolverParams::default(),
            reorder_interval: 20,
            reorder_order: ParticleOrder::Lattice,
        }
    }
}

/// A named configuration of the method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// The project's default: the combination that passed the still tank and dam break best.
    #[default]
    Default,
    /// Exactly the paper's choices (found unstable: method.md section 10).
    Paper,
    /// Koshizuka's textbook code's configuration.
    Textbook,
}

impl Scheme {
    pub const ALL: [Scheme; 3] = [Scheme::Default, Scheme::Paper, Scheme::Textbook];

    pub fn name(self) -> &'static str {
        match self {
            Scheme::Default => "default",
            Scheme::Paper => "paper",
            Scheme::Textbook => "textbook",
        }
    }

    pub fn params(self) -> MethodParams {
        let base = MethodParams::default();
        match self {
            Scheme::Default => base,
            Scheme::Paper => MethodParams {
                re_laplacian_2d: 4.0,
                gradient: GradientKind::Symmetric,
                gradient_reference: GradientReference::Own,
                surface: SurfaceParams {
                    beta: 0.8,
                    f_test: true,
                    alpha: 0.9,
                    confirm: false,
                    ..SurfaceParams::default()
                },
                gamma: 0.01,
                compressibility: 0.0,
                shifting: ShiftingParams {
                    enabled: false,
                    ..ShiftingParams::default()
                },
                wall_pressure: WallPressure::Solved,
                bound_wall_suction: false,
                surface_head: 0.0,
                velocity_filter: 0.0,
                collision: CollisionParams {
                    wall_clearance: 0.0,
                    ..CollisionParams::default()
                },
                ..base
            },
            Scheme::Textbook => MethodParams {
                kernel: KernelKind::Standard,
                re_number_density: 2.1,
                re_laplacian_2d: 3.1,
                re_laplacian_3d: 3.1,
                gradient: GradientKind::Koshizuka,
                gradient_reference: GradientReference::Minimum,
                surface: SurfaceParams {
                    beta: 0.97,
                    f_test: false,
                    alpha: 0.9,
                    confirm: false,
                    ..SurfaceParams::default()
                },
                gamma: 1.0,
                pnd_relaxation: 0.2,
                compressibility: 0.45e-9,
                shifting: ShiftingParams {
                    enabled: false,
                    ..ShiftingParams::default()
                },
                wall_pressure: WallPressure::Solved,
                bound_wall_suction: false,
                surface_head: 0.0,
                velocity_filter: 0.0,
                collision: CollisionParams {
                    wall_clearance: 0.0,
                    ..CollisionParams::default()
                },
                ..base
            },
        }
    }
}
