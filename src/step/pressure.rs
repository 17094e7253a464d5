//! Pressure Poisson equation (Eq. 9) with the mixed source term and quasi-compressibility,
//! assembled as a symmetric positive definite sparse matrix and solved (steps 6-7).
//!
//! Row of unknown i (fluid or wall, not on the surface), sign flipped so the matrix is SPD:
//! sum_j a_ij (P_i - P_j) + (rho kappa / dt^2) P_i
//!     = -(1 - gamma) (rho / dt) <div V*>_i + gamma (rho / dt^2) (n*_i - n0) / n0,
//! a_ij = 2D / (n0 lambda) W_lap(r_ij) over the pressure carriers; surface neighbours hold
//! a known pressure (Dirichlet; its a_ij P_j moved to the right-hand side): the pressure half a
//! spacing inside the water's surface (`surface_head`, `PressureSystem::surface_heads`), or
//! P = 0 as in the paper. Which solid particles carry pressure depends on the wall treatment:
//! `solved` (the paper's): wall particles get the row above and dummies take no part;
//! `extrapolated`: every solid particle within the Laplacian radius of fluid gets the row
//! sum_j a_sj (P_s - P_j) = sum_j a_sj [rho g.(r_s - r_j) + (rho/dt) (U_j.n)((r_s - r_j).n)],
//! the wall condition dP/dn = rho g.n + (rho/dt) U.n averaged with the Laplacian weights
//! (U_j = V^k_j - V_s the velocity of a fluid neighbour relative to the wall, n the wall's unit
//! normal into the body, less the approach min(U.n, (d_n - l0)/dt) that the neighbour's gap
//! beyond one lattice spacing absorbs within the step; a free-surface neighbour moving away
//! from a side wall (normal within 30 degrees of horizontal) counts 0, `surface_separation`:
//! the wall lets it go; solid neighbours contribute the
//! hydrostatic offset only; at an edge or corner particle of a fixed block, lying on more than
//! one face, d_n is the length of the neighbour's offset outside the particle's faces, the sum
//! over the faces f of max((r_s - r_j).n_f, 0) n_f, and n its direction). The fluid rows'
//! divergence then sums over fluid only.

use crate::dim;
use crate::linsolve::{Entry, SlicedMatrix, SolveReport, Solver, SolverError, SparseRows};
use crate::method::{GradientKind, GradientReference, MethodParams, ParticleOrder, WallPressure};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles, faces};
use crate::pieces;
use crate::rows::RowBuilder;
use crate::step::correct::pressure_gradient;
use crate::step::reorder::LatticeRows;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

const NONE: u32 = u32::MAX;

/// Buffers of the pressure equation, reused every step.
#[derive(Debug, Clone, Default)]
pub struct PressureSystem {
    /// Unknown index of each particle, `u32::MAX` if it is not an unknown.
    pub unknown: Vec<u32>,
    /// Particle of each unknown.
    pub particle: Vec<u32>,
    /// The matrix, assembled straight into the sliced form the solver multiplies by.
    pub matrix: SlicedMatrix,
    pub rhs: Vec<f64>,
    pub x: Vec<f64>,
    rows: RowBuilder,
    queue: Vec<u32>,
    /// By unknown: one of its Laplacian neighbours is a Dirichlet (surface) particle. Marked by
    /// the assembly, which visits the neighbours anyway.
    anchored: Flags,
    /// By unknown: reached through the matrix from an anchored unknown (the isolated-cluster
    /// search, run beside the right-hand side's pass).
    reached: Vec<bool>,
    /// The least pressure of a solid particle outside the fixed blocks with
    /// `bound_wall_suction` (-rho |g| r_lap, Pa, zero without gravity; set by the assembly).
    suction_floor: f64,
    /// By particle: the Dirichlet pressure of a free-surface fluid particle (`surface_head`),
    /// zero for every other particle.
    head: Vec<f64>,
    /// The lattice spacing of the last assembly.
    l0: f64,
    /// The lattice order of the unknowns, for the aggregation of a multigrid hierarchy built
    /// while the particles are stored in another order.
    lattice_rows: LatticeRows,
    pub solver: Solver,
}

/// Flags set from parallel tasks (one writer each).
#[derive(Debug, Default)]
struct Flags(Vec<AtomicBool>);

impl Clone for Flags {
    fn clone(&self) -> Self {
        Flags(
            self.0
                .iter()
                .map(|f| AtomicBool::new(f.load(Ordering::Relaxed)))
                .collect(),
        )
    }
}

/// Physical inputs of one assembly.
#[derive(Debug, Clone, Copy)]
pub struct PressureInputs<'a, const D: usize> {
    pub rho: f64,
    pub dt: f64,
    pub gravity: [f64; D],
    /// By body id: the fixed blocks (not the tank, not a wavemaker): their negative pressures
    /// are clamped with `clamp_wall_pressure`, and their edges and corners see a neighbour's gap
    /// outside their faces.
    pub fixed_blocks: &'a [bool],
}

/// The least stored [`Entry`] not below `x` (x positive): a diagonal rounded up keeps the
/// stored matrix as diagonally dominant as the exact one, so it stays positive definite.
fn stored_at_least(x: f64) -> f64 {
    let e = x as Entry;
    if f64::from(e) < x {
        f64::from(e.next_up())
    } else {
        f64::from(e)
    }
}

/// Is `body` (a particle's body id; -1 for fluid, 0 the tank) one of the fixed blocks?
fn is_fixed_block(fixed_blocks: &[bool], body: i32) -> bool {
    usize::try_from(body).is_ok_and(|b| fixed_blocks.get(b) == Some(&true))
}

impl PressureSystem {
    /// Assemble the pressure equation of the current state: number the unknowns, build the
    /// matrix and the source, and set isolated clusters to the surface. Returns how many
    /// particles of isolated clusters were set to the surface.
    #[allow(clippy::too_many_arguments)]
    pub fn assemble_system<const D: usize>(
        &mut self,
        ops: &Operators<D>,
        nb: &NeighbourList,
        p: &mut Particles<D>,
        method: &MethodParams,
        inp: PressureInputs<'_, D>,
    ) -> usize {
        self.l0 = ops.l0;
        self.suction_floor = -inp.rho * dim::norm(&inp.gravity) * ops.lap.re;
        let mut isolated = 0;
        // with compressibility (validated >= 0) no group is singular: nothing to search for
        let search = method.compressibility <= 0.0;
        loop {
            self.number_unknowns(ops, nb, p, method.wall_pressure);
            self.assemble(ops, nb, p, method, inp, search);
            if !search {
                break;
            }
            let found = self.isolate_unanchored(p);
            if found == 0 {
                break;
            }
            isolated += found;
        }
        isolated
    }

    /// Solve the assembled system, warm-started from the particles' last pressure, and write
    /// the pressure of every particle (zero for surface and dummy) with the negative-pressure
    /// clamp. With the particles stored in an order other than the lattice's, a multigrid
    /// hierarchy built for the solve aggregates the unknowns in the lattice order: on the
    /// plate's impact phase stored in the columns order, 24.2 iterations a solve against 25.0
    /// aggregating in their index order (24.1 stored in the lattice order).
    pub fn solve_system<const D: usize>(
        &mut self,
        p: &mut Particles<D>,
        method: &MethodParams,
        fixed_blocks: &[bool],
    ) -> Result<SolveReport, SolverError> {
        self.x.clear();
        self.x
            .extend(self.particle.iter().map(|&i| p.pressure[i as usize]));
        let (rows, l0, particle) = (&mut self.lattice_rows, self.l0, &self.particle);
        let in_lattice_order = method.reorder_order == ParticleOrder::Lattice;
        let report = self.solver.solve_visiting(
            &method.solver,
            &self.matrix,
            &self.rhs,
            &mut self.x,
            particle,
            &mut |visit| {
                if !in_lattice_order {
                    rows.order(&p.pos, particle, l0, visit);
                }
            },
        )?;
        let clamp = method.clamp_negative_pressure;
        let clamp_solids = method.clamp_wall_pressure;
        let floor = if clamp && method.bound_wall_suction {
            self.suction_floor
        } else {
            f64::NEG_INFINITY
        };
        let (unknown, x, kind, body) = (&self.unknown, &self.x, &p.kind, &p.body);
        let head = &self.head;
        p.pressure.par_iter_mut().enumerate().for_each(|(i, pr)| {
            let u = unknown[i];
            *pr = if u == NONE {
                head[i]
            } else if clamp
                && (kind[i] == Kind::Fluid
                    || (clamp_solids && is_fixed_block(fixed_blocks, body[i])))
            {
                x[u as usize].max(0.0)
            } else if kind[i] == Kind::Fluid {
                x[u as usize]
            } else {
                x[u as usize].max(floor)
            };
        });
        Ok(report)
    }

    /// Mark the pressure carriers and number the unknowns.
    fn number_unknowns<const D: usize>(
        &mut self,
        ops: &Operators<D>,
        nb: &NeighbourList,
        p: &mut Particles<D>,
        wall: WallPressure,
    ) {
        let kind = &p.kind;
        p.carrier.par_iter_mut().enumerate().for_each(|(i, c)| {
            *c = match (kind[i], wall) {
                (Kind::Fluid, _) => true,
                (k, WallPressure::Solved) => k == Kind::Wall,
                (_, WallPressure::Extrapolated) => nb
                    .of(i)
                    .any(|(j, r)| ops.lap.reaches(r) && kind[j] == Kind::Fluid),
            };
        });
        if wall == WallPressure::Extrapolated {
            // extrapolated solids are never Dirichlet
            p.surface
                .par_iter_mut()
                .zip(kind.par_iter())
                .with_min_len(4096)
                .for_each(|(s, k)| *s &= !k.is_solid());
        }
        self.unknown.clear();
        self.particle.clear();
        for i in 0..p.len() {
            if p.carrier[i] && !p.surface[i] {
                self.unknown.push(self.particle.len() as u32);
                self.particle.push(i as u32);
            } else {
                self.unknown.push(NONE);
            }
        }
    }

    /// Build the matrix and the right-hand side; with `search`, the isolated-cluster search
    /// runs on one thread beside the right-hand side's parallel pass (it reads the matrix and
    /// the anchors alone).
    #[allow(clippy::too_many_arguments)]
    fn assemble<const D: usize>(
        &mut self,
        ops: &Operators<D>,
        nb: &NeighbourList,
        p: &Particles<D>,
        method: &MethodParams,
        inp: PressureInputs<'_, D>,
        search: bool,
    ) {
        self.surface_heads(
            ops,
            nb,
            p,
            method.surface_head,
            inp.rho * dim::norm(&inp.gravity),
        );
        let coef = ops.lap_coefficient();
        let diag_extra = inp.rho * method.compressibility / (inp.dt * inp.dt);
        let (unknown, particle) = (&self.unknown, &self.particle);
        self.anchored.0.truncate(particle.len());
        self.anchored
            .0
            .resize_with(particle.len(), AtomicBool::default);
        let anchored = &self.anchored.0;
        self.matrix
            .build_rows(&mut self.rows, particle.len(), |_, u, cols, vals| {
                let i = particle[u] as usize;
                let mut diag = if p.kind[i].is_solid() {
                    0.0
                } else {
                    diag_extra
                };
                let mut diag_slot = None;
                let mut anchor = false;
                for (j, _, w) in nb.of_w(i, &ops.lap) {
                    if w == 0.0 || !p.carrier[j] {
                        continue;
                    }
                    let uj = unknown[j];
                    anchor |= uj == NONE && w > 0.0;
                    // an entry as the matrix stores it; the diagonal sums the stored entries,
                    // so a row's sum is its anchors' and its compressibility's alone
                    let a = if uj == NONE {
                        coef * w
                    } else {
                        f64::from((coef * w) as Entry)
                    };
                    diag += a;
                    if uj != NONE {
                        if diag_slot.is_none() && uj > u as u32 {
                            diag_slot = Some(cols.len());
                            cols.push(u as u32);
                            vals.push(0.0);
                        }
                        cols.push(uj);
                        vals.push(-a);
                    }
                }
                let slot = match diag_slot {
                    Some(s) => s,
                    None => {
                        cols.push(u as u32);
                        vals.push(0.0);
                        cols.len() - 1
                    }
                };
                vals[slot] = stored_at_least(diag);
                anchored[u].store(anchor, Ordering::Relaxed);
            });
        let (rho, dt, gamma) = (inp.rho, inp.dt, method.gamma);
        let relax = method.pnd_relaxation;
        let n0 = ops.n0();
        let extrapolated = method.wall_pressure == WallPressure::Extrapolated;
        let separate = method.surface_separation;
        let g_dt = dim::scale(&inp.gravity, dt);
        let l0 = ops.l0;
        let head = &self.head;
        let with_heads = method.surface_head != 0.0;
        self.rhs.clear();
        self.rhs.resize(particle.len(), 0.0);
        let (matrix, queue, reached) = (&self.matrix, &mut self.queue, &mut self.reached);
        let mut right_hand_side = || {
            self.rhs
                .par_iter_mut()
                .enumerate()
                .with_min_len(256)
                .with_max_len(pieces::PIECE)
                .for_each(|(u, b)| {
                    let i = particle[u] as usize;
                    if p.kind[i] == Kind::Fluid {
                        let div = if extrapolated {
                            // the walls act through their rows
                            ops.divergence_over(nb, &p.pos, &p.vel, i, |j| p.kind[j] == Kind::Fluid)
                        } else {
                            ops.divergence(nb, &p.pos, &p.vel, i)
                        };
                        let compress = (p.n[i] - n0) / n0;
                        *b = -(1.0 - gamma) * rho / dt * div
                            + relax * gamma * rho / (dt * dt) * compress;
                    } else if extrapolated {
                        // wall condition averaged over the neighbours with the Laplacian weights:
                        // the hydrostatic offset, plus the impulse that cancels the normal relative
                        // velocity of a fluid neighbour
                        let nrm = dim::norm(&p.normal[i]);
                        let n_hat = if nrm > 0.0 {
                            dim::scale(&p.normal[i], 1.0 / nrm)
                        } else {
                            [0.0; D]
                        };
                        // an edge or corner particle (more than one face) of a fixed block: along
                        // the sum of its faces' normals the water it is struck by seems nearer than
                        // it is (1.46 l0 under a plate's leading corner is 0.96 l0 along the
                        // diagonal), so the gap is the neighbour's offset outside the particle's
                        // faces and the approach is along that offset. The tank's corners (concave:
                        // their water lies along the diagonal) and a wavemaker's edges keep the
                        // diagonal (on the 3D piston's edges the offset lowered the wave by 5 %)
                        let corner = is_fixed_block(inp.fixed_blocks, p.body[i])
                            && faces(&p.normal[i]).nth(1).is_some();
                        // a side wall (its normal within 30 degrees of horizontal) lets a
                        // separating surface particle go; a floor or a ceiling, along gravity,
                        // still holds it (a dam-break front's tip would hop off the floor)
                        let gn = dim::dot(&n_hat, &inp.gravity);
                        let lets_go =
                            separate && gn * gn < 0.25 * dim::dot(&inp.gravity, &inp.gravity);
                        let mut s = 0.0;
                        for (j, _, w) in nb.of_w(i, &ops.lap) {
                            if w == 0.0 || !p.carrier[j] {
                                continue;
                            }
                            let d = dim::sub(&p.pos[i], &p.pos[j]);
                            let mut term = dim::dot(&g_dt, &d);
                            if p.kind[j] == Kind::Fluid {
                                // V^k of the fluid neighbour (V* - g dt) relative to the wall,
                                // less the approach its gap beyond the lattice spacing absorbs
                                // within the step: water still rising towards a plate is not
                                // stopped before it touches
                                let rel = dim::sub(&dim::sub(&p.vel[j], &g_dt), &p.vel[i]);
                                let (u_n, d_n) = if corner {
                                    let mut gap = [0.0; D];
                                    for n in faces(&p.normal[i]) {
                                        let e = dim::dot(&d, &n);
                                        if e > 0.0 {
                                            dim::axpy(&mut gap, e, &n);
                                        }
                                    }
                                    let g = dim::norm(&gap);
                                    if g > 0.0 {
                                        (dim::dot(&rel, &gap) / g, g)
                                    } else {
                                        (0.0, 0.0)
                                    }
                                } else {
                                    (dim::dot(&rel, &n_hat), dim::dot(&d, &n_hat))
                                };
                                let absorbed = u_n.clamp(0.0, (d_n - l0).max(0.0) / dt);
                                let push = u_n - absorbed;
                                let push = if lets_go && p.surface[j] {
                                    push.max(0.0)
                                } else {
                                    push
                                };
                                term += push * d_n;
                            }
                            s += coef * w * term;
                        }
                        *b = rho / dt * s;
                    } else {
                        let div = ops.divergence(nb, &p.pos, &p.vel, i);
                        let compress = (p.n[i] - n0) / n0;
                        *b = -(1.0 - gamma) * rho / dt * div
                            + relax * gamma * rho / (dt * dt) * compress;
                    }
                    // the known pressures of the surface neighbours (a_ij P_j moved to the right)
                    if with_heads && anchored[u].load(Ordering::Relaxed) {
                        for (j, r, w) in nb.of_w(i, &ops.lap) {
                            if ops.lap.reaches(r) && p.carrier[j] && unknown[j] == NONE {
                                *b += coef * w * head[j];
                            }
                        }
                    }
                });
        };
        if search {
            rayon::join(
                || reach_from_anchors(matrix, anchored, queue, reached),
                right_hand_side,
            );
        } else {
            right_hand_side();
        }
    }

    /// The Dirichlet pressure of every free-surface fluid particle (`surface_head` h), zero for
    /// the others: the pressure h l0 inside the water's surface, -h l0 G.F/|F| with G the
    /// corrected gradient of the last step's pressure at the particle's new position and F the
    /// surface vector (out of the water), bounded to [0, rho |g| h l0]. At rest that is the
    /// hydrostatic head of the water above the particle's centre; in free fall G is zero and so
    /// is the head; the bound keeps an impact's gradient from being extrapolated (without it a
    /// block of water falling into a pool shot a surface particle out at 25 m/s).
    fn surface_heads<const D: usize>(
        &mut self,
        ops: &Operators<D>,
        nb: &NeighbourList,
        p: &Particles<D>,
        h: f64,
        rho_g: f64,
    ) {
        self.head.clear();
        self.head.resize(p.len(), 0.0);
        if h == 0.0 {
            return;
        }
        let depth = h * ops.l0;
        let cap = rho_g * depth;
        self.head
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .with_max_len(pieces::PIECE)
            .for_each(|(i, hd)| {
                if p.kind[i] == Kind::Fluid && p.surface[i] {
                    let f = ops.surface_vector(nb, &p.pos, i);
                    let nf = dim::norm(&f);
                    if nf > 0.0 {
                        // the consistent form whatever the step's gradient: the extrapolation
                        // needs the gradient itself, not a repulsive or conservative variant
                        let g = pressure_gradient(
                            ops,
                            nb,
                            p,
                            GradientKind::Corrected,
                            GradientReference::Own,
                            i,
                        );
                        *hd = (-depth * dim::dot(&g, &f) / nf).clamp(0.0, cap);
                    }
                }
            });
    }

    /// Mark as surface every unknown whose connected group touches no Dirichlet particle
    /// (the matrix would be singular there), as the search of the assembly found them.
    /// Returns how many were marked.
    fn isolate_unanchored<const D: usize>(&mut self, p: &mut Particles<D>) -> usize {
        let mut marked = 0;
        for (u, _) in self.reached.iter().enumerate().filter(|(_, r)| !**r) {
            p.surface[self.particle[u] as usize] = true;
            marked += 1;
        }
        marked
    }
}

/// Sweeps of [`reach_from_anchors`] before its breadth-first search.
const REACH_SWEEPS: usize = 2;

/// Mark in `reached` every unknown of `m` (structurally symmetric) connected through its
/// entries to an `anchored` one (serial). Sweeps first, down the unknowns' order and back up,
/// each marking an unknown that has a marked neighbour, marks of the sweep counted at once:
/// in the lattice order the first, from the surface down, reaches the water below it. They
/// read the rows in their stored order and a reached row only up to its first marked entry. A
/// breadth-first search from the unknowns they leave next to marked ones reaches the rest:
/// the set is the same whatever the sweeps did.
fn reach_from_anchors(
    m: &SlicedMatrix,
    anchored: &[AtomicBool],
    queue: &mut Vec<u32>,
    reached: &mut Vec<bool>,
) {
    reached.clear();
    reached.extend(anchored.iter().map(|a| a.load(Ordering::Relaxed)));
    let n = reached.len();
    let touches =
        |reached: &[bool], u: usize| m.row(u).into_iter().any(|(v, _)| reached[v as usize]);
    for sweep in 0..REACH_SWEEPS {
        let mut marked = false;
        let mut visit = |u: usize| {
            if !reached[u] && touches(reached, u) {
                reached[u] = true;
                marked = true;
            }
        };
        if sweep % 2 == 0 {
            (0..n).rev().for_each(&mut visit);
        } else {
            (0..n).for_each(&mut visit);
        }
        if !marked {
            return;
        }
    }
    queue.clear();
    for u in 0..n {
        if !reached[u] && touches(reached, u) {
            queue.push(u as u32);
        }
    }
    for &u in queue.iter() {
        reached[u as usize] = true;
    }
    let mut head = 0;
    while head < queue.len() {
        let u = queue[head] as usize;
        head += 1;
        for (v, _) in m.row(u) {
            let seen = &mut reached[v as usize];
            if !*seen {
                *seen = true;
                queue.push(v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::KernelKind;

    /// The wall row's right-hand side of the solid particle at `at` beside a block's corner:
    /// a fixed 2D block (body 1) of cells 0..6 x 0..3 (l0 = 1), its particles at rest, and one
    /// fluid particle at `fluid` moving with `vel`; no gravity, so the row holds only the wall
    /// impulse.
    fn wall_rhs(at: [f64; 2], fluid: [f64; 2], vel: [f64; 2], dt: f64) -> f64 {
        let l0 = 1.0;
        let mut p = Particles::<2>::default();
        crate::particles::test_block(&mut p, [0, 0], [6, 3], l0);
        p.push(fluid, Kind::Fluid, -1, [0.0; 2]);
        let last = p.len() - 1;
        p.vel[last] = vel;
        p.surface[last] = true;
        let ops = Operators::<2>::new(KernelKind::Modified, l0, 2.1, 2.1);
        let mut nb = NeighbourList::new(ops.search_radius());
        nb.rebuild(&p.pos);
        let mut sys = PressureSystem::default();
        let method = MethodParams::default();
        let inp = PressureInputs {
            rho: 1000.0,
            dt,
            gravity: [0.0; 2],
            fixed_blocks: &[false, true],
        };
        sys.assemble_system(&ops, &nb, &mut p, &method, inp);
        let i = (0..p.len())
            .find(|&i| (p.pos[i][0] - at[0]).abs() < 1e-9 && (p.pos[i][1] - at[1]).abs() < 1e-9)
            .expect("a particle there");
        sys.rhs[sys.unknown[i] as usize]
    }

    /// A column `width` wide and `height` high with its top row at the surface, whose deep
    /// unknowns reach the surface only through others (the search), and a 3 x 3 drop far off
    /// with no particle at the surface (singular: all 9 become surface), assembled on `threads`
    /// threads.
    fn isolation(width: usize, height: usize, threads: usize) {
        let mut p = Particles::<2>::default();
        for ix in 0..width {
            for iz in 0..height {
                p.push([ix as f64, iz as f64], Kind::Fluid, -1, [0.0; 2]);
            }
        }
        for ix in 0..3 {
            for iz in 0..3 {
                p.push(
                    [width as f64 + 20.0 + ix as f64, iz as f64],
                    Kind::Fluid,
                    -1,
                    [0.0; 2],
                );
            }
        }
        let top = (height - 1) as f64;
        for i in 0..p.len() {
            p.surface[i] = p.pos[i][1] == top && p.pos[i][0] < width as f64;
        }
        let ops = Operators::<2>::new(KernelKind::Modified, 1.0, 2.1, 2.1);
        let mut nb = NeighbourList::new(ops.search_radius());
        nb.rebuild(&p.pos);
        let mut sys = PressureSystem::default();
        let inp = PressureInputs {
            rho: 1000.0,
            dt: 0.01,
            gravity: [0.0, -9.81],
            fixed_blocks: &[false],
        };
        let method = MethodParams::default();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let isolated = pool.install(|| sys.assemble_system(&ops, &nb, &mut p, &method, inp));
        assert_eq!(isolated, 9);
        for i in 0..p.len() {
            let drop = p.pos[i][0] >= width as f64 + 20.0;
            assert_eq!(p.surface[i], drop || p.pos[i][1] == top, "particle {i}");
        }
        // the column's unknowns remain (only the two rows under the surface have a surface
        // neighbour: without the search the others would be set to the surface)
        assert_eq!(sys.matrix.n(), width * (height - 1));
    }

    /// Every unknown of `m` connected to an anchored one, by a plain breadth-first search.
    fn reached_by_search(m: &SlicedMatrix, anchored: &[bool]) -> Vec<bool> {
        let mut reached = anchored.to_vec();
        let mut queue: Vec<usize> = (0..reached.len()).filter(|&u| reached[u]).collect();
        while let Some(u) = queue.pop() {
            for (v, _) in m.row(u) {
                if !reached[v as usize] {
                    reached[v as usize] = true;
                    queue.push(v as usize);
                }
            }
        }
        reached
    }

    #[test]
    fn the_sweeps_and_the_search_reach_what_a_search_alone_reaches() {
        // chains whose links zigzag through the numbering (0, n-1, 1, n-2, ...: every link
        // turns the sweep's direction), or run up it and down, anchored at one end, at both or
        // nowhere, and a few loose unknowns
        let n = 41;
        let zigzag: Vec<usize> = (0..n / 2)
            .flat_map(|k| [k, n - 1 - k])
            .chain([n / 2])
            .collect();
        let up: Vec<usize> = (0..n - 3).collect();
        let down: Vec<usize> = (0..n - 3).rev().collect();
        for chain in [&zigzag, &up, &down] {
            let mut a = crate::linsolve::CsrMatrix {
                n,
                row_start: vec![0],
                ..Default::default()
            };
            let mut rows = vec![vec![]; n];
            for (k, &u) in chain.iter().enumerate() {
                rows[u].push(u as u32);
                for l in [k.wrapping_sub(1), k + 1] {
                    if let Some(&v) = chain.get(l) {
                        rows[u].push(v as u32);
                    }
                }
            }
            for (u, r) in rows.iter_mut().enumerate() {
                if r.is_empty() {
                    r.push(u as u32);
                }
                r.sort_unstable();
                a.col.extend(r.iter());
                a.val
                    .extend(r.iter().map(|&v| if v as usize == u { 2.0 } else { -1.0 }));
                a.row_start.push(a.col.len());
            }
            let m = SlicedMatrix::from(&a);
            let ends = [chain[0], chain[chain.len() - 1], n - 1];
            for anchors in [&ends[..1], &ends[1..2], &ends[..2], &ends[2..], &[]] {
                let flags: Vec<bool> = (0..n).map(|u| anchors.contains(&u)).collect();
                let atomic: Vec<AtomicBool> = flags.iter().map(|&f| AtomicBool::new(f)).collect();
                let (mut queue, mut reached) = (Vec::new(), Vec::new());
                reach_from_anchors(&m, &atomic, &mut queue, &mut reached);
                assert_eq!(
                    reached,
                    reached_by_search(&m, &flags),
                    "anchors {anchors:?}"
                );
            }
        }
    }

    #[test]
    fn only_groups_without_a_surface_particle_are_set_to_the_surface() {
        isolation(4, 10, 1);
        // a search of many levels (a deep column) and a wide one, each assembled in several
        // parallel tasks (the anchors marked from them), on one thread and two
        isolation(40, 300, 1);
        isolation(40, 300, 2);
        isolation(600, 30, 2);
    }

    #[test]
    fn a_corner_sees_the_gap_outside_its_faces() {
        let dt = 0.01;
        // water 1.46 l0 below the leading corner (0.46 l0 of gap), rising at 5 l0/s: it closes
        // 0.05 l0 in the step, so the corner feels no impulse (along the corner's diagonal
        // normal it would seem 0.96 l0 away, inside the lattice spacing)
        let below = [0.5 + 0.1, 0.5 - 1.46];
        assert_eq!(wall_rhs([0.5, 0.5], below, [0.0, 5.0], dt), 0.0);
        // the same water touching (1.0 l0 below) is stopped: an impulse
        let touching = [0.5 + 0.1, 0.5 - 1.0];
        assert!(wall_rhs([0.5, 0.5], touching, [0.0, 5.0], dt) > 0.0);
        // a face particle keeps its face normal: water 1.46 l0 below, rising fast enough to
        // cross its 0.46 l0 gap within the step, is stopped
        let under_face = [2.5, 0.5 - 1.46];
        assert_eq!(wall_rhs([2.5, 0.5], under_face, [0.0, 5.0], dt), 0.0);
        assert!(wall_rhs([2.5, 0.5], under_face, [0.0, 60.0], dt) > 0.0);
    }

    /// Water on a floor (a block of cells 0..width x 0..3, body 1, not a fixed block: as the
    /// tank's floor; l0 = 1 m), `rows` deep, every particle's V* = (0, `rise`) m/s, its top row
    /// and end columns at the surface; the fluid pushed column by column.
    fn water_on_a_floor(width: i64, rows: i64, rise: f64) -> Particles<2> {
        let mut p = Particles::<2>::default();
        crate::particles::test_block(&mut p, [0, 0], [width, 3], 1.0);
        for ix in 0..width {
            for iz in 3..3 + rows {
                p.push(
                    [ix as f64 + 0.5, iz as f64 + 0.5],
                    Kind::Fluid,
                    -1,
                    [0.0; 2],
                );
                let last = p.len() - 1;
                p.vel[last] = [0.0, rise];
                p.surface[last] = iz == 2 + rows || ix == 0 || ix == width - 1;
            }
        }
        p
    }

    /// The pressure system of [`water_on_a_floor`] `p` (radii 2.1 l0, dt = 0.01 s, gravity)
    /// after `solves` solves with `method`, and the report of the last.
    fn solved_on_a_floor(
        p: &mut Particles<2>,
        method: &MethodParams,
        solves: usize,
    ) -> (PressureSystem, SolveReport) {
        let ops = Operators::<2>::new(KernelKind::Modified, 1.0, 2.1, 2.1);
        let mut nb = NeighbourList::new(ops.search_radius());
        nb.rebuild(&p.pos);
        let mut sys = PressureSystem::default();
        let inp = PressureInputs {
            rho: 1000.0,
            dt: DT,
            gravity: [0.0, -9.81],
            fixed_blocks: &[false, false],
        };
        let mut report = SolveReport::default();
        for _ in 0..solves {
            sys.assemble_system(&ops, &nb, p, method, inp);
            report = sys
                .solve_system(p, method, inp.fixed_blocks)
                .expect("the solve converges");
        }
        (sys, report)
    }

    /// [`water_on_a_floor`]'s pressures after `solves` solves.
    fn solved_water_on_a_floor(
        width: i64,
        rows: i64,
        rise: f64,
        method: &MethodParams,
        solves: usize,
    ) -> Particles<2> {
        let mut p = water_on_a_floor(width, rows, rise);
        solved_on_a_floor(&mut p, method, solves);
        p
    }

    /// The multigrid hierarchy's level sizes and the iterations of the solve of a pool 300
    /// wide (nine columns and a part) and 16 rows deep on a floor, its fluid stored in the
    /// order `stored` and solved with the method's `reorder_order` = `said`.
    fn pool_hierarchy(stored: ParticleOrder, said: ParticleOrder) -> (Vec<usize>, usize) {
        let mut p = water_on_a_floor(300, 16, 0.0);
        let how = crate::step::reorder::SortKeys {
            order: stored,
            l0: 1.0,
            search_cell: 2.1,
        };
        assert!(crate::step::reorder::Reorder::default().apply(&mut p, how));
        let method = MethodParams {
            reorder_order: said,
            ..MethodParams::default()
        };
        let (sys, report) = solved_on_a_floor(&mut p, &method, 1);
        (sys.solver.sa.level_sizes().to_vec(), report.iterations)
    }

    #[test]
    fn water_stored_in_columns_is_aggregated_in_the_lattice_order() {
        let (lattice, it) = pool_hierarchy(ParticleOrder::Lattice, ParticleOrder::Lattice);
        assert!(lattice.len() >= 3, "a hierarchy of levels: {lattice:?}");
        let (columns, it_columns) = pool_hierarchy(ParticleOrder::Columns, ParticleOrder::Columns);
        assert_eq!(columns, lattice);
        assert_eq!(it_columns, it);
        // aggregated in the index order of the columns the levels differ (5070, 821, 108
        // unknowns against 5070, 800, 104)
        let (index, _) = pool_hierarchy(ParticleOrder::Columns, ParticleOrder::Lattice);
        assert_ne!(index, lattice);
    }

    const DT: f64 = 0.01;

    /// Pressures after the solve over a floor 10 wide under three rows of water leaving it
    /// upwards at `rise` m/s; returns the least solid pressure, the least fluid pressure and the
    /// suction bound -rho |g| r_lap.
    fn over_a_floor(rise: f64, bound: bool) -> (f64, f64, f64) {
        // without the number-density term: the short rows of water have no neighbours past
        // their ends, which that term would read as expansion
        let method = MethodParams {
            bound_wall_suction: bound,
            gamma: 0.0,
            ..MethodParams::default()
        };
        let p = solved_water_on_a_floor(10, 3, rise, &method, 1);
        let least = |fluid: bool| {
            (0..p.len())
                .filter(|&i| (p.kind[i] == Kind::Fluid) == fluid)
                .map(|i| p.pressure[i])
                .fold(f64::MAX, f64::min)
        };
        (least(false), least(true), -1000.0 * 9.81 * 2.1)
    }

    /// Pressures of water at rest on a floor 120 wide, eight rows deep (its volume's top at
    /// z = 11), with `surface_head` h: the heights and pressures of the middle column, top down.
    fn layer_at_rest(h: f64) -> Vec<(f64, f64)> {
        // without the number-density term (the rows under the surface miss neighbours above);
        // the head extrapolates the last solve's gradient: three solves reach its fixed point
        let method = MethodParams {
            surface_head: h,
            gamma: 0.0,
            ..MethodParams::default()
        };
        let p = solved_water_on_a_floor(120, 8, -9.81 * DT, &method, 3);
        let mut column: Vec<(f64, f64)> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid && p.pos[i][0] == 60.5)
            .map(|i| (p.pos[i][1], p.pressure[i]))
            .collect();
        column.sort_by(|a, b| b.0.total_cmp(&a.0));
        column
    }

    #[test]
    fn surface_particles_carry_the_head_of_the_half_spacing_above_them() {
        let rho_g = 1000.0 * 9.81;
        let (zero, head) = (layer_at_rest(0.0), layer_at_rest(0.5));
        // the top particle's Dirichlet pressure: the half spacing of water above its centre
        // (the gradient it extrapolates, the discrete one just under the surface, which the
        // Laplacian's support cut by the surface steepens by about 5 %, is bounded by rho g)
        assert_eq!(zero[0].1, 0.0);
        let top = head[0].1;
        assert!((top / (0.5 * rho_g) - 1.0).abs() < 1e-12, "{top} Pa");
        // every pressure below is raised by it (the end columns, at the surface with
        // horizontal surface vectors, hold nothing; 60 spacings away they do not reach)
        for (a, b) in zero.iter().zip(&head) {
            let raised = (b.1 - a.1) / top;
            assert!((raised - 1.0).abs() < 0.01, "z = {}: raised {raised}", a.0);
        }
        // and the deepest particle reads the depth of its centre below the water's volume
        // surface (z = 11) within a tenth of a spacing, not the depth below the top
        // particles' centres (z = 10.5, half a spacing less), which P = 0 there gives
        let depth = |col: &[(f64, f64)]| {
            let (z, pr) = *col.last().expect("a column");
            (pr / rho_g, 11.0 - z)
        };
        let (d, want) = depth(&head);
        assert!(
            (d - want).abs() < 0.1,
            "{d} m of water over the deepest, {want} m"
        );
        let (d, want) = depth(&zero);
        assert!((want - 0.5 - d).abs() < 0.1, "{d} m with P = 0, {want} m");
    }

    #[test]
    fn a_wall_does_not_pull_on_water_leaving_it_beyond_its_resting_suction() {
        // water leaving the floor at 1 m/s: the wall condition's impulse would hold it back
        // with a suction far beyond the hydrostatic one
        let (solid, fluid, floor) = over_a_floor(1.0, false);
        assert!(solid < 2.0 * floor, "unbounded: {solid} Pa");
        let (solid, fluid_b, _) = over_a_floor(1.0, true);
        assert_eq!(solid, floor, "bounded at -rho g r_lap");
        assert!(fluid >= 0.0 && fluid_b >= 0.0, "the fluid keeps its clamp");
        // water at rest: the bound does not bind (the rows' hydrostatic suction is within it)
        assert_eq!(over_a_floor(0.0, true), over_a_floor(0.0, false));
        let (solid, _, floor) = over_a_floor(0.0, true);
        assert!(solid > floor, "{solid} Pa at rest");
    }
}
