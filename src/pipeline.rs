//! The simulation state and the order of the stages of one time step (method.md section 5).

use crate::bodies::{Bodies, MotionLaw};
use crate::case::{Case, build};
use crate::checkpoint::SavedSim;
use crate::dim::{self, Vector};
use crate::error::CaseError;
use crate::error::RunError;
use crate::guard::{Guard, diagnose};
use crate::linsolve::SolveReport;
use crate::method::{MethodParams, WallPressure};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::step::pressure::{PressureInputs, PressureSystem};
use crate::step::reorder::{Reorder, SortKeys};
use crate::step::{clearance, collision, correct, predict, shifting, smoothing, surface, timestep};
use crate::timing::{Laps, Stage, StageTimes};

/// Running totals of a simulation.
#[derive(Debug, Clone, Copy, Default)]
pub struct RunStats {
    pub solves: usize,
    pub ppe_iterations_sum: usize,
    pub ppe_iterations_max: usize,
    pub collisions: usize,
    pub isolated_marked: usize,
    /// Fluid particles put back off a wall face (src/step/clearance.rs).
    pub wall_clearances: usize,
}

impl RunStats {
    pub fn ppe_iterations_mean(&self) -> f64 {
        if self.solves == 0 {
            0.0
        } else {
            self.ppe_iterations_sum as f64 / self.solves as f64
        }
    }
}

/// One simulation in D dimensions: particles, operators, buffers and the clock.
pub struct Simulation<const D: usize> {
    pub method: MethodParams,
    pub ops: Operators<D>,
    pub particles: Particles<D>,
    pub bodies: Bodies<D>,
    pub nb: NeighbourList,
    pub pressure: PressureSystem,
    pub time: f64,
    pub step: usize,
    pub stats: RunStats,
    /// Wall time per stage of the steps so far.
    pub timing: StageTimes,
    pub l0: f64,
    pub rho: f64,
    pub nu: f64,
    pub gravity: Vector<D>,
    pub dt_max: f64,
    /// The blow-up guard checked after every step (its `speed_limit` in m/s).
    pub guard: Guard<D>,
    /// The report of the last pressure solve.
    pub last_solve: SolveReport,
    /// By body id: a fixed block (not the tank), clear of the still water and struck by the
    /// waves: its negative pressures are clamped (`method.clamp_wall_pressure`) and its edges
    /// and corners see the water's gap outside their faces (src/step/pressure.rs).
    fixed_blocks: Vec<bool>,
    reorder: Reorder,
    buf_a: Vec<Vector<D>>,
    /// Velocity gradients of the filter and of the shifting's velocity correction.
    vel_grad: Vec<dim::Matrix<D>>,
    buf_b: Vec<Vector<D>>,
    /// The particles the collision model moved this step.
    moved: Vec<bool>,
    /// Spilled particles at the last warning (the log warns at the first spill and each time
    /// the count doubles).
    spill_warned: usize,
}

impl<const D: usize> Simulation<D> {
    /// Build the particles of a validated case and prepare the first step. Panics where
    /// [`Self::try_new`] fails (a motion file that went missing after validation).
    pub fn new(case: &Case) -> Self {
        Self::try_new(case).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Build the particles of a validated case and prepare the first step.
    pub fn try_new(case: &Case) -> Result<Self, CaseError> {
        let built = build::<D>(case);
        let mut motions = vec![MotionLaw::Fixed];
        for (n, b) in case.solid.iter().enumerate() {
            motions.push(MotionLaw::from_spec(&b.motion, case).map_err(|message| {
                CaseError::Invalid {
                    file: case.name.clone(),
                    key: format!("solid.{n}.motion"),
                    message,
                }
            })?);
        }
        // fixed blocks lie clear of the still water (validation); the tank and the moving
        // blocks (pistons) are walls at the waterline and keep its suction
        let fixed_blocks = motions
            .iter()
            .enumerate()
            .map(|(b, m)| b > 0 && matches!(m, MotionLaw::Fixed))
            .collect();
        let bodies = Bodies::new(&built.particles, &built.bodies, motions);
        let guard = Guard::new(case, &built.particles, &bodies);
        let mut method = case.method.clone();
        method.solver = method.solver.for_dimension(D);
        let re_lap = if D == 2 {
            method.re_laplacian_2d
        } else {
            method.re_laplacian_3d
        };
        let ops = Operators::<D>::new(method.kernel, case.l0, method.re_number_density, re_lap);
        let g = case.fluid.gravity;
        let depth = case.depth().max(case.l0);
        let dt_max = if method.dt_max > 0.0 {
            method.dt_max
        } else if g > 0.0 {
            method.courant * case.l0 / (g * depth).sqrt()
        } else {
            method.courant * case.l0 / 1.0
        };
        let mut sim = Self {
            ops,
            particles: built.particles,
            bodies,
            nb: NeighbourList::new(ops.search_radius()),
            pressure: PressureSystem::default(),
            time: case.start_time,
            step: 0,
            stats: RunStats::default(),
            timing: StageTimes::default(),
            l0: case.l0,
            rho: case.fluid.density,
            nu: case.fluid.viscosity,
            gravity: dim::gravity::<D>(g),
            dt_max,
            guard,
            last_solve: SolveReport::default(),
            spill_warned: 0,
            method,
            fixed_blocks,
            reorder: Reorder::default(),
            buf_a: vec![],
            vel_grad: vec![],
            buf_b: vec![],
            moved: vec![],
        };
        rebuild_neighbours(&mut sim.nb, &sim.particles, sim.method.wall_pressure);
        sim.nb.weigh(&sim.ops.small, &sim.ops.lap);
        surface::detect(&sim.ops, &sim.nb, &mut sim.particles, &sim.method.surface);
        Ok(sim)
    }

    /// Put back a saved state (a checkpoint of this case): particles, neighbour list, clock and
    /// totals.
    pub fn restore(&mut self, saved: SavedSim<D>) -> Result<(), String> {
        let (built, p) = (&self.particles, &saved.particles);
        if p.len() != built.len() || p.kind != built.kind || p.body != built.body {
            return Err(format!(
                "the checkpoint holds {} particles of other kinds or bodies than the {} this case builds",
                p.len(),
                built.len()
            ));
        }
        let lens = [
            p.vel.len(),
            p.normal.len(),
            p.pressure.len(),
            p.n.len(),
            p.surface.len(),
            p.carrier.len(),
        ];
        let pairs = saved.nb_j.len();
        if lens.iter().any(|&l| l != p.len())
            || saved.nb_start.len() != p.len() + 1
            || saved.nb_r.len() != pairs
            || saved.nb_start.first() != Some(&0)
            || saved.nb_start.last() != Some(&pairs)
            || saved.nb_start.windows(2).any(|w| w[0] > w[1])
            || saved.nb_j.iter().any(|&j| j as usize >= p.len())
        {
            return Err("inconsistent particle or neighbour arrays".into());
        }
        self.particles = saved.particles;
        self.nb.start = saved.nb_start;
        self.nb.j = saved.nb_j;
        self.nb.r = saved.nb_r;
        self.nb.weigh(&self.ops.small, &self.ops.lap);
        self.time = saved.time;
        self.step = saved.step;
        self.stats = saved.stats;
        self.last_solve = saved.last_solve;
        Ok(())
    }

    /// The diagnosis of a failure of the current step, as a run error.
    fn failure(&self, reason: &str, detail: &str, culprits: &[usize]) -> RunError {
        RunError::BlowUp(Box::new(diagnose(
            reason,
            detail,
            self.step,
            self.time,
            culprits,
            &self.particles,
            self.last_solve,
        )))
    }

    /// Largest fluid speed.
    pub fn max_speed(&self) -> f64 {
        self.particles.max_fluid_speed()
    }

    /// The Courant-limited step for the current state.
    pub fn courant_dt(&self) -> f64 {
        timestep::courant_step(
            self.method.courant,
            self.l0,
            self.max_speed(),
            self.dt_max,
            self.nu,
        )
    }

    /// Advance by `dt` through the stages of method.md section 5.
    pub fn advance(&mut self, dt: f64) -> Result<(), RunError> {
        // the number-density source scales as 1/dt^2: a sliver step would kick the particles
        let floor = 1e-3 * self.courant_dt();
        if dt.is_nan() || dt < floor {
            return Err(self.failure(
                "time step",
                &format!(
                    "time step {dt:.3e} s below the floor {floor:.3e} s (1e-3 of the Courant step)"
                ),
                &[],
            ));
        }
        let m = &self.method;
        let mut laps = Laps::start();
        // 1. explicit part: viscosity and gravity, r*
        predict::predict(
            &self.ops,
            &self.nb,
            &mut self.particles,
            self.nu,
            &self.gravity,
            dt,
            &mut self.buf_a,
        );
        // 2. prescribed solids move to their position and velocity at t + dt
        self.bodies.move_to(self.time + dt, &mut self.particles);
        laps.lap(&mut self.timing, Stage::Explicit);
        // the neighbour list of the last step is used up: renumber the fluid along the cells
        if m.reorder_interval > 0
            && self.step.is_multiple_of(m.reorder_interval)
            && self.reorder.apply(
                &mut self.particles,
                SortKeys {
                    order: m.reorder_order,
                    l0: self.l0,
                    search_cell: self.nb.radius,
                },
            )
        {
            self.pressure.solver.renumbered(&self.reorder.new_of_old);
        }
        laps.lap(&mut self.timing, Stage::Reorder);
        // 4. neighbour search at r* (before the collision, which only nudges particles)
        rebuild_neighbours(&mut self.nb, &self.particles, m.wall_pressure);
        laps.lap(&mut self.timing, Stage::Neighbours);
        // 3. collision model
        if m.collision.enabled {
            let hits = collision::collide(
                &self.nb,
                &mut self.particles,
                &m.collision,
                self.l0,
                dt,
                &mut self.buf_a,
                &mut self.moved,
            );
            self.stats.collisions += hits;
            // without a collision no particle moved: the distances stand
            if hits > 0 {
                self.nb.refresh_distances(&self.particles.pos, &self.moved);
            }
            laps.lap(&mut self.timing, Stage::Explicit);
        }
        // the pairs' kernel weights, read by the stages below and the next step's predictor
        self.nb.weigh(&self.ops.small, &self.ops.lap);
        laps.lap(&mut self.timing, Stage::Neighbours);
        // 5. number density n* and free surface
        surface::detect(&self.ops, &self.nb, &mut self.particles, &m.surface);
        laps.lap(&mut self.timing, Stage::FreeSurface);
        // 6-7. pressure equation, negative-pressure clamp
        let isolated = self.pressure.assemble_system(
            &self.ops,
            &self.nb,
            &mut self.particles,
            m,
            PressureInputs {
                rho: self.rho,
                dt,
                gravity: self.gravity,
                fixed_blocks: &self.fixed_blocks,
            },
        );
        laps.lap(&mut self.timing, Stage::Assembly);
        let solved = self
            .pressure
            .solve_system(&mut self.particles, m, &self.fixed_blocks);
        laps.lap(&mut self.timing, Stage::Solve);
        let report = match solved {
            Ok(r) => r,
            Err(source) => {
                if let crate::linsolve::SolverError::NotConverged {
                    iterations,
                    residual,
                    ..
                } = source
                {
                    self.last_solve = SolveReport {
                        iterations,
                        residual,
                    };
                }
                return Err(self.failure("pressure solve", &source.to_string(), &[]));
            }
        };
        self.last_solve = report;
        self.stats.solves += 1;
        self.stats.ppe_iterations_sum += report.iterations;
        self.stats.ppe_iterations_max = self.stats.ppe_iterations_max.max(report.iterations);
        self.stats.isolated_marked += isolated;
        // 8. correction
        correct::correct(
            &self.ops,
            &self.nb,
            &mut self.particles,
            m.gradient,
            m.gradient_reference,
            self.rho,
            dt,
            &mut self.buf_b,
        );
        if m.velocity_filter > 0.0 {
            smoothing::smooth(
                &self.ops,
                &self.nb,
                &mut self.particles,
                m.velocity_filter,
                m.velocity_filter_form,
                &mut self.vel_grad,
                &mut self.buf_a,
            );
        }
        // particle shifting
        if m.shifting.enabled {
            shifting::shift(
                &self.ops,
                &self.nb,
                &mut self.particles,
                &m.shifting,
                dt,
                &mut self.vel_grad,
                &mut self.buf_a,
            );
        }
        if m.collision.wall_clearance > 0.0 {
            self.stats.wall_clearances += clearance::keep_clear(
                &self.nb,
                &mut self.particles,
                m.collision.wall_clearance,
                m.collision.restitution,
                self.l0,
                &mut self.buf_a,
                &mut self.buf_b,
            );
        }
        laps.lap(&mut self.timing, Stage::Correction);
        self.time += dt;
        self.step += 1;
        if self.guard.spill(&mut self.particles) > 0 {
            let total = self.particles.count(Kind::Spilled);
            if total >= 2 * self.spill_warned.max(1) || self.spill_warned == 0 {
                tracing::warn!(
                    "t = {:.4} s: {total} fluid particles have gone over the tank's walls (out of the flow, kind 3 in the snapshots)",
                    self.time
                );
                self.spill_warned = total;
            }
        }
        self.check_finite()
    }

    fn check_finite(&self) -> Result<(), RunError> {
        self.guard
            .inspect(&self.particles, &self.bodies, self.time)
            .map_err(|trip| self.failure(trip.reason, &trip.detail, &trip.particles))
    }
}

/// Rebuild the neighbour list at the current positions. A solid particle that takes part in
/// the pressure equation only through fluid near it (every dummy particle; a wall particle too
/// when the wall pressure is extrapolated) gets an empty row where no fluid is within the
/// search radius: it carries no pressure and no stage reads its neighbours (its number density
/// reads 0 in the output).
fn rebuild_neighbours<const D: usize>(
    nb: &mut NeighbourList,
    p: &Particles<D>,
    wall: WallPressure,
) {
    let kind = &p.kind;
    let walls_too = wall == WallPressure::Extrapolated;
    nb.rebuild_near(
        &p.pos,
        |i| match kind[i] {
            Kind::Fluid | Kind::Spilled => false,
            Kind::Wall => walls_too,
            Kind::Dummy => true,
        },
        |j| kind[j] == Kind::Fluid,
        |i| kind[i] == Kind::Spilled,
    );
}
