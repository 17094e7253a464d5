//! Force on a solid body (method.md section 8), in N per metre of width in 2D and N in 3D, on the
//! body, +x along the wave and + up (the last coordinate).
//!
//! Two forms, written side by side to `probes/force_<body>.csv`:
//!
//! - **Pressure integration** ([`pressure_force`]): F = sum over the body's wall particles and
//!   over the faces each lies on of P_f dS n_f, n_f the unit inward normal of the face (into the
//!   body: positive pressure pushes the body) and dS = l0^(D-1). A corner particle (two faces in
//!   2D; an edge or vertex particle in 3D) counts once for each of its faces, so each face of a
//!   block is covered by exactly as many particles as it is long in l0: a closed body under a
//!   uniform pressure feels exactly zero. The face lies between the wall particle (half a layer
//!   inside the body) and the fluid in front of it (about half a layer outside); P_f is the
//!   linear interpolation there, the mean of two extrapolations to the face by the hydrostatic
//!   gradient: the wall particle's own, P_i - (l0 / 2) rho g.n_f, and the fluid's, the kernel-
//!   weighted mean of P_j + rho g.(r_f - r_j) over the fluid neighbours in front of the face
//!   (not below zero: the solver holds no tension). A block held in still water feels exactly its
//!   buoyancy rho g V (V the block as built). A face with no fluid in front of it is dry and
//!   contributes nothing. Why both sides: the wall particle's pressure is the solver's
//!   extrapolation of the wall condition (src/step/pressure.rs), and under an impact it lags the
//!   water touching the plate (at l0 = 4 mm, water at 150 Pa under the plate beside wall
//!   particles at 10 Pa: the wall condition's (rho/dt) U.n term for water moving off the wall at
//!   5 mm/s); alone it read the impulse of case 4's impact 20 % below the reaction form at
//!   l0 = 4 mm and 11 % below at 2 mm; the interpolated face pressure is within 3 % of it at 4 mm.
//! - **Reaction** ([`reaction_force`]): the momentum the fluid exchanges with the body's
//!   particles in the pressure-gradient sum of the correction step: for every fluid particle i
//!   with body neighbours, the body part of its gradient times the particle volume l0^D, summed:
//!   F = l0^D sum_i C_i sum_(j in body) (P_i + P_j) w_ij r_ij / |r_ij|^2, with C_i the corrective
//!   matrix of i over all its pressure carriers (as in `step::correct::pressure_gradient`;
//!   D / n0 where the gradient is not the corrected one or the support is degenerate). The pair
//!   term is taken in its conservative form P_i + P_j: the solver's own pair term P_j - P_i
//!   (the difference form, [`ReactionForm::Difference`]) is not an exchange between i and j (a
//!   constant pressure added everywhere changes the force on a wetted body but not P_j - P_i);
//!   its body part only carries the pressure *difference* across the first layers and misses
//!   P x area (the P_i term is balanced in the difference form by the fluid neighbours, which
//!   fill the rest of the support). The two differ by 2 P_i C_i sum_(j in body) w_ij r_ij/r^2,
//!   which the fluid part of the difference form cancels in a full support.
//!   The reaction is evaluated at the sample time on the step's neighbour list, distances and
//!   weights recomputed from the current positions.

use super::{Probe, ProbeContext};
use crate::dim::{self, Vector};
use crate::method::GradientKind;
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
pub use crate::particles::faces;
use crate::particles::{Kind, Particles};

/// Which pair term of the pressure gradient the reaction form sums over the body neighbours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReactionForm {
    /// P_i + P_j: the pairwise-antisymmetric (momentum-exchanging) form; what the CSV holds.
    Conservative,
    /// P_j - P_i: the solver's own pair term (kept for comparison; not a force on the body).
    Difference,
}

/// The fluid beside a wall particle, for the face pressure: the neighbour list and the kernel of
/// the gradient (its radius), both of the step the sample follows.
#[derive(Clone, Copy)]
pub struct FluidSide<'a, const D: usize> {
    pub ops: &'a Operators<D>,
    pub nb: &'a NeighbourList,
}

/// Pressure at the face of wall particle `i` with unit inward normal `n`, extrapolated from the
/// fluid in front of it: the kernel-weighted mean of P_j + rho g.(r_f - r_j) over the fluid
/// neighbours j with (r_j - r_i).n < 0, r_f = r_i - (l0 / 2) n the face point; None where no
/// fluid is in front of the face (a dry face).
fn fluid_face_pressure<const D: usize>(
    p: &Particles<D>,
    side: &FluidSide<'_, D>,
    i: usize,
    n: &Vector<D>,
    rho_g: &Vector<D>,
) -> Option<f64> {
    let face = dim::sub(&p.pos[i], &dim::scale(n, 0.5 * side.ops.l0));
    let (mut sw, mut sp) = (0.0, 0.0);
    for q in side.nb.range(i) {
        let j = side.nb.j[q] as usize;
        if p.kind[j] != Kind::Fluid {
            continue;
        }
        let rij = dim::sub(&p.pos[j], &p.pos[i]);
        if dim::dot(&rij, n) >= 0.0 {
            continue;
        }
        let w = side.ops.small.w(dim::norm(&rij));
        if w > 0.0 {
            sw += w;
            sp += w * (p.pressure[j] + dim::dot(rho_g, &dim::sub(&face, &p.pos[j])));
        }
    }
    (sw > 0.0).then(|| sp / sw)
}

/// Pressure-integration force on body `body` (its wall particles), with `rho_g` = rho times the
/// gravity vector (for the extrapolations to the face; zero for none). With `fluid` the face
/// pressure is the linear interpolation at the face between the wall particle (half a layer
/// inside) and the fluid in front of it (about half a layer outside), the mean of the two
/// extrapolations to the face, not below zero (the solver holds no tension), and a face with no
/// fluid in front of it is dry; without it, the wall particle's own extrapolation (see the module
/// doc).
pub fn pressure_force<const D: usize>(
    p: &Particles<D>,
    body: i32,
    l0: f64,
    rho_g: &Vector<D>,
    fluid: Option<FluidSide<'_, D>>,
) -> Vector<D> {
    let ds = l0.powi(D as i32 - 1);
    let mut f = [0.0; D];
    for i in 0..p.len() {
        if p.body[i] != body || p.kind[i] != Kind::Wall || !p.carrier[i] {
            continue;
        }
        if fluid.is_none() && p.pressure[i] == 0.0 {
            continue;
        }
        for n in faces(&p.normal[i]) {
            let own = p.pressure[i] - 0.5 * l0 * dim::dot(rho_g, &n);
            let pf = match &fluid {
                None => own,
                Some(side) => match fluid_face_pressure(p, side, i, &n, rho_g) {
                    Some(outside) => (0.5 * (own + outside)).max(0.0),
                    None => continue,
                },
            };
            dim::axpy(&mut f, pf * ds, &n);
        }
    }
    f
}

/// Fluid particles with a pressure-carrying neighbour of body `body`, ascending.
fn wetting_fluid<const D: usize>(
    p: &Particles<D>,
    nb: &NeighbourList,
    body: i32,
    out: &mut Vec<usize>,
) {
    out.clear();
    for j in 0..p.len() {
        if p.body[j] != body || !p.carrier[j] {
            continue;
        }
        for q in nb.range(j) {
            let i = nb.j[q] as usize;
            if p.kind[i] == Kind::Fluid {
                out.push(i);
            }
        }
    }
    out.sort_unstable();
    out.dedup();
}

/// Reaction-form force on body `body` from the pressure-gradient sum (see the module doc).
pub fn reaction_force<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &Particles<D>,
    gradient: GradientKind,
    form: ReactionForm,
    body: i32,
    scratch: &mut Vec<usize>,
) -> Vector<D> {
    wetting_fluid(p, nb, body, scratch);
    let vol = ops.l0.powi(D as i32);
    let mut f = [0.0; D];
    for &i in scratch.iter() {
        let pi = p.pressure[i];
        let mut g = [0.0; D];
        let mut mat = [[0.0; D]; D];
        for q in nb.range(i) {
            let j = nb.j[q] as usize;
            if !p.carrier[j] {
                continue;
            }
            let rij = dim::sub(&p.pos[j], &p.pos[i]);
            let r = dim::norm(&rij);
            let w = ops.small.w(r);
            if w == 0.0 || r == 0.0 {
                continue;
            }
            if gradient == GradientKind::Corrected {
                for a in 0..D {
                    for b in 0..D {
                        mat[a][b] += w * rij[a] * rij[b] / (r * r);
                    }
                }
            }
            if p.body[j] == body {
                let dp = match form {
                    ReactionForm::Conservative => p.pressure[j] + pi,
                    ReactionForm::Difference => p.pressure[j] - pi,
                };
                dim::axpy(&mut g, dp * w / (r * r), &rij);
            }
        }
        // the same corrective matrix and conditioning test as the correction step
        let mut gi = dim::scale(&g, D as f64 / ops.n0());
        if gradient == GradientKind::Corrected
            && let Some(inv) = dim::invert(&mat, ops.n0() / D as f64)
        {
            let trace: f64 = (0..D).map(|a| mat[a][a]).sum();
            if trace > 0.2 * ops.n0() {
                gi = dim::mat_vec(&inv, &g);
            }
        }
        dim::axpy(&mut f, vol, &gi);
    }
    f
}

/// Centred moving average of a uniformly sampled series over `window` seconds: each sample is
/// the mean of the samples within window/2 on both sides, the half-width shrinking
/// symmetrically near the ends of the series (no lag, no padding).
pub fn centred_moving_average(t: &[f64], v: &[f64], window: f64) -> Vec<f64> {
    let n = t.len().min(v.len());
    let eps = 1e-9 * window.max(1e-12);
    (0..n)
        .map(|k| {
            let half = (0.5 * window).min(t[k] - t[0]).min(t[n - 1] - t[k]) + eps;
            let lo = (0..k)
                .rev()
                .take_while(|&j| t[k] - t[j] <= half)
                .last()
                .unwrap_or(k);
            let hi = (k + 1..n)
                .take_while(|&j| t[j] - t[k] <= half)
                .last()
                .unwrap_or(k);
            v[lo..=hi].iter().sum::<f64>() / (hi + 1 - lo) as f64
        })
        .collect()
}

/// Window of the filtered force columns (s): a centred moving average.
pub const FILTER_WINDOW: f64 = 0.02;

/// Contact distance (in l0) between the centres of a fluid particle and a wall particle: the
/// particles' surfaces touch at 1 l0; the margin absorbs the particle disorder.
pub const CONTACT_DISTANCE: f64 = 1.1;

/// Unit suffix of force columns and events: `N_per_m` in 2D (per metre of width), `N` in 3D.
pub fn force_unit(d: usize) -> &'static str {
    if d == 2 { "N_per_m" } else { "N" }
}

/// The force probe of one body: `probes/force_<body>.csv` with the columns of interface.md,
/// and (where `events` is set) the contact events and force extrema of the summary.
#[derive(Debug, Clone)]
pub struct BodyForce<const D: usize> {
    name: String,
    body_name: String,
    body: i32,
    rho_g: Vector<D>,
    probe_interval: f64,
    /// Prefix of the summary events ("" for the only fixed body); None: no events.
    events: Option<String>,
    first_contact: Option<f64>,
    top_wet: Option<f64>,
    /// 3D: the body's width along y as built (m), for the forces per metre of width.
    width: Option<f64>,
    scratch: Vec<usize>,
}

impl<const D: usize> BodyForce<D> {
    /// Probe of body `body` (id > 0) named `body_name`; `rho_g` is rho times gravity.
    pub fn new(
        body_name: &str,
        body: i32,
        rho_g: Vector<D>,
        probe_interval: f64,
        events: Option<String>,
    ) -> Self {
        Self {
            name: format!("force_{body_name}"),
            body_name: body_name.to_string(),
            body,
            rho_g,
            probe_interval,
            events,
            first_contact: None,
            top_wet: None,
            width: None,
            scratch: vec![],
        }
    }

    /// Width of the body along y (3D) as built: the span of its wall particles plus l0.
    fn body_width(&self, p: &Particles<D>, l0: f64) -> Option<f64> {
        if D < 3 {
            return None;
        }
        let ys = (0..p.len())
            .filter(|&j| p.body[j] == self.body && p.kind[j] == Kind::Wall)
            .map(|j| p.pos[j][1]);
        let (lo, hi) = ys.fold((f64::MAX, f64::MIN), |(a, b), y| (a.min(y), b.max(y)));
        (hi >= lo).then_some(hi - lo + l0)
    }

    /// Is fluid touching the body (any face), and fluid on its top face? Fluid on the top
    /// face: within the contact distance of a wall particle of the top face (inward normal
    /// down), more than l0/2 above it and over the face's horizontal extent.
    fn wetting(&self, p: &Particles<D>, nb: &NeighbourList, l0: f64) -> (bool, bool) {
        let reach2 = (CONTACT_DISTANCE * l0).powi(2);
        let mut lo = [f64::MAX; D];
        let mut hi = [f64::MIN; D];
        for j in 0..p.len() {
            if p.body[j] == self.body && p.kind[j] == Kind::Wall && p.normal[j][D - 1] < 0.0 {
                for k in 0..D {
                    lo[k] = lo[k].min(p.pos[j][k]);
                    hi[k] = hi[k].max(p.pos[j][k]);
                }
            }
        }
        let (mut contact, mut top) = (false, false);
        for j in 0..p.len() {
            if p.body[j] != self.body || p.kind[j] != Kind::Wall {
                continue;
            }
            let top_face = p.normal[j][D - 1] < 0.0;
            for q in nb.range(j) {
                let i = nb.j[q] as usize;
                if p.kind[i] != Kind::Fluid {
                    continue;
                }
                if dim::norm2(&dim::sub(&p.pos[i], &p.pos[j])) > reach2 {
                    continue;
                }
                contact = true;
                if top_face
                    && p.pos[i][D - 1] > p.pos[j][D - 1] + 0.5 * l0
                    && (0..D - 1).all(|k| p.pos[i][k] >= lo[k] && p.pos[i][k] <= hi[k])
                {
                    top = true;
                    return (contact, top);
                }
            }
        }
        (contact, top)
    }
}

impl<const D: usize> Probe<D> for BodyForce<D> {
    fn name(&self) -> &str {
        &self.name
    }
    fn columns(&self) -> Vec<String> {
        let u = force_unit(D);
        let mut c: Vec<String> = ["", "_filtered", "_reaction"]
            .iter()
            .flat_map(|s| [format!("fx_{u}{s}"), format!("fz_{u}{s}")])
            .collect();
        if D == 3 {
            // per metre of the body's width, to compare with 2D (the 2D filtered columns' names)
            c.extend(["fx_N_per_m_filtered".into(), "fz_N_per_m_filtered".into()]);
        }
        c
    }
    fn comment(&self) -> Vec<String> {
        let per = (FILTER_WINDOW / self.probe_interval).round() as usize + 1;
        let mut lines = vec![
            format!(
                "force on body `{}` ({}): +x along the wave, +z up; pressure integration, _filtered, _reaction (momentum exchange in the pressure gradient)",
                self.body_name,
                if D == 2 { "N per metre of width" } else { "N" }
            ),
            format!(
                "filtered: centred moving average of the pressure integration over {FILTER_WINDOW} s ({per} samples at {} s), the window shrinking symmetrically at the ends of the series; filled in at the end of the run (NaN while it runs)",
                self.probe_interval
            ),
        ];
        if D == 3 {
            lines.push(match self.width {
                Some(w) => format!(
                    "_N_per_m_filtered: the filtered force divided by the body's width along y as built, {w:.4} m"
                ),
                None => "_N_per_m_filtered: the filtered force divided by the body's width along y as built".into(),
            });
        }
        lines
    }
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64> {
        let p = ctx.particles;
        if D == 3 && self.width.is_none() {
            self.width = self.body_width(p, ctx.l0);
        }
        let side = ctx.sim.map(|sim| FluidSide {
            ops: &sim.ops,
            nb: &sim.nb,
        });
        let f = pressure_force(p, self.body, ctx.l0, &self.rho_g, side);
        let mut r = [f64::NAN; D];
        if let Some(sim) = ctx.sim {
            r = reaction_force(
                &sim.ops,
                &sim.nb,
                p,
                sim.method.gradient,
                ReactionForm::Conservative,
                self.body,
                &mut self.scratch,
            );
            if self.events.is_some() && self.top_wet.is_none() {
                let (contact, top) = self.wetting(p, &sim.nb, ctx.l0);
                if contact && self.first_contact.is_none() {
                    self.first_contact = Some(ctx.time);
                }
                if top {
                    self.top_wet = Some(ctx.time);
                }
            }
        }
        let mut row = vec![f[0], f[D - 1], f64::NAN, f64::NAN, r[0], r[D - 1]];
        if D == 3 {
            row.extend([f64::NAN, f64::NAN]);
        }
        row
    }
    fn finish(&mut self, rows: &mut [(f64, Vec<f64>)]) -> bool {
        let t: Vec<f64> = rows.iter().map(|r| r.0).collect();
        for c in 0..2 {
            let v: Vec<f64> = rows.iter().map(|r| r.1[c]).collect();
            for (row, x) in rows
                .iter_mut()
                .zip(centred_moving_average(&t, &v, FILTER_WINDOW))
            {
                row.1[2 + c] = x;
                if let (Some(w), Some(v)) = (self.width, row.1.get_mut(6 + c)) {
                    *v = x / w;
                }
            }
        }
        true
    }
    fn state(&self) -> Vec<f64> {
        vec![
            self.first_contact.unwrap_or(f64::NAN),
            self.top_wet.unwrap_or(f64::NAN),
        ]
    }
    fn restore(&mut self, state: &[f64]) {
        let at = |k: usize| state.get(k).copied().filter(|t| !t.is_nan());
        self.first_contact = at(0);
        self.top_wet = at(1);
    }
    fn events(&self, rows: &[(f64, Vec<f64>)]) -> Vec<(String, f64)> {
        let Some(prefix) = &self.events else {
            return vec![];
        };
        let u = force_unit(D);
        let mut ev = vec![];
        let key = |s: &str| format!("{prefix}{s}");
        if let Some(t) = self.first_contact {
            ev.push((key("first_contact_s"), t));
        }
        if let Some(t) = self.top_wet {
            ev.push((key("top_wet_s"), t));
        }
        let best = |col: usize, max: bool| {
            rows.iter()
                .filter(|r| r.1[col].is_finite())
                .max_by(|a, b| {
                    let o = a.1[col].total_cmp(&b.1[col]);
                    if max { o } else { o.reverse() }
                })
                .map(|r| (r.0, r.1[col]))
        };
        // extrema of the filtered series (columns 2 and 3)
        if let Some((t, v)) = best(3, true) {
            ev.push((key(&format!("fz_max_{u}")), v));
            ev.push((key("fz_max_time_s"), t));
            // the reaction form at the same time, filtered the same way
            let times: Vec<f64> = rows.iter().map(|r| r.0).collect();
            let rz: Vec<f64> = rows.iter().map(|r| r.1[5]).collect();
            if rz.iter().all(|x| x.is_finite()) {
                let rz = centred_moving_average(&times, &rz, FILTER_WINDOW);
                if let Some(k) = rows.iter().position(|r| r.0 == t) {
                    ev.push((key(&format!("fz_reaction_at_fz_max_{u}")), rz[k]));
                }
            }
        }
        if let Some((t, v)) = best(3, false) {
            ev.push((key(&format!("fz_min_{u}")), v));
            ev.push((key("fz_min_time_s"), t));
        }
        if let Some((t, v)) = best(2, true) {
            ev.push((key(&format!("fx_max_{u}")), v));
            ev.push((key("fx_max_time_s"), t));
        }
        // 3D: the same extrema per metre of the body's width
        if let Some(w) = self.width {
            ev.push((key("width_m"), w));
            let per_m: Vec<(String, f64)> = ev
                .iter()
                .filter(|(k, _)| k.ends_with("_N"))
                .map(|(k, v)| (format!("{k}_per_m"), v / w))
                .collect();
            ev.extend(per_m);
        }
        ev
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::test_block as block;

    fn check_uniform_and_buoyancy<const D: usize>(lo: [i64; D], hi: [i64; D]) {
        let l0 = 0.004;
        let mut p = Particles::<D>::default();
        block(&mut p, lo, hi, l0);
        // uniform pressure, no gravity: zero net force
        for i in 0..p.len() {
            p.pressure[i] = 1234.5;
        }
        let f = pressure_force(&p, 1, l0, &[0.0; D], None);
        let area = l0.powi(D as i32 - 1);
        assert!(dim::norm(&f) < 1e-9 * 1234.5 * area, "{f:?}");
        // still water, surface at h above the block: P = rho g (h - z) at the particles
        let (rho, g, h) = (1000.0, 9.81, 0.3);
        for i in 0..p.len() {
            p.pressure[i] = rho * g * (h - p.pos[i][D - 1]);
        }
        let f = pressure_force(&p, 1, l0, &dim::scale(&dim::gravity::<D>(g), rho), None);
        let volume: f64 = (0..D).map(|k| (hi[k] - lo[k]) as f64 * l0).product();
        let buoyancy = rho * g * volume;
        assert!(
            (f[D - 1] - buoyancy).abs() < 1e-9 * buoyancy,
            "Fz {} vs rho g V {buoyancy}",
            f[D - 1]
        );
        for k in 0..D - 1 {
            assert!(f[k].abs() < 1e-9 * buoyancy, "F{k} = {}", f[k]);
        }
        // without the face extrapolation the force would miss one layer of the volume
        let raw = pressure_force(&p, 1, l0, &[0.0; D], None);
        assert!(raw[D - 1] < 0.9 * buoyancy);
    }

    #[test]
    fn uniform_pressure_gives_zero_and_still_water_gives_buoyancy_2d() {
        // the plate of case 4 at l0 = 4 mm: 76 x 3 cells, and a thicker block
        check_uniform_and_buoyancy::<2>([275, 35], [351, 38]);
        check_uniform_and_buoyancy::<2>([10, 5], [17, 11]);
    }

    #[test]
    fn uniform_pressure_gives_zero_and_still_water_gives_buoyancy_3d() {
        check_uniform_and_buoyancy::<3>([10, 12, 5], [30, 37, 8]);
    }

    /// A 2D block of cells lo..hi under water: fluid on the lattice around it within `margin`
    /// cells, every particle a pressure carrier; the neighbour list and operators at 2.1 l0.
    fn submerged(
        lo: [i64; 2],
        hi: [i64; 2],
        margin: i64,
        l0: f64,
    ) -> (Particles<2>, NeighbourList, Operators<2>) {
        let mut p = Particles::<2>::default();
        block(&mut p, lo, hi, l0);
        let (a, b) = (
            [lo[0] - margin, lo[1] - margin],
            [hi[0] + margin, hi[1] + margin],
        );
        crate::case::for_each_point(a, b, |idx| {
            if (0..2).any(|k| idx[k] < lo[k] || idx[k] >= hi[k]) {
                let pos = [(idx[0] as f64 + 0.5) * l0, (idx[1] as f64 + 0.5) * l0];
                p.push(pos, Kind::Fluid, -1, [0.0; 2]);
            }
        });
        for c in p.carrier.iter_mut() {
            *c = true;
        }
        let mut nb = NeighbourList::new(2.1 * l0);
        nb.rebuild(&p.pos);
        let ops = Operators::new(crate::kernel::KernelKind::Modified, l0, 2.1, 2.1);
        (p, nb, ops)
    }

    #[test]
    fn face_pressure_from_both_sides_gives_buoyancy_and_interpolates() {
        let l0 = 0.004;
        let (lo, hi) = ([275, 35], [351, 38]);
        let (mut p, nb, ops) = submerged(lo, hi, 4, l0);
        let side = Some(FluidSide { ops: &ops, nb: &nb });
        // still water, surface at h: P = rho g (h - z) on fluid and wall alike
        let (rho, g, h) = (1000.0, 9.81, 0.3);
        for i in 0..p.len() {
            p.pressure[i] = rho * g * (h - p.pos[i][1]);
        }
        let rho_g = dim::scale(&dim::gravity::<2>(g), rho);
        let f = pressure_force(&p, 1, l0, &rho_g, side);
        let buoyancy = rho * g * ((hi[0] - lo[0]) * (hi[1] - lo[1])) as f64 * l0 * l0;
        assert!(
            (f[1] - buoyancy).abs() < 1e-9 * buoyancy,
            "{f:?} vs {buoyancy}"
        );
        assert!(f[0].abs() < 1e-9 * buoyancy, "{f:?}");
        // no gravity, the fluid at P0 and the wall particles at 0 (a wall lagging the fluid):
        // every face at P0 / 2, so the underside alone feels P0 / 2 over its length
        let p0 = 200.0;
        for i in 0..p.len() {
            p.pressure[i] = if p.kind[i] == Kind::Fluid { p0 } else { 0.0 };
        }
        let mid = 0.5 * (lo[1] + hi[1]) as f64 * l0;
        let upper: Vec<usize> = (0..p.len())
            .filter(|&i| p.kind[i] == Kind::Fluid && p.pos[i][1] > mid)
            .collect();
        for &i in &upper {
            p.pressure[i] = 0.0; // dry above half the block's height: only the underside loaded
        }
        let f = pressure_force(&p, 1, l0, &[0.0; 2], side);
        let length = (hi[0] - lo[0]) as f64 * l0;
        // the underside and the lower halves of the ends: the ends cancel
        assert!(
            (f[1] - 0.5 * p0 * length).abs() < 1e-9 * p0 * length,
            "{f:?}"
        );
        // a face with no fluid in front of it feels nothing, whatever its wall particle holds
        let fluid: Vec<usize> = (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid).collect();
        for &i in &fluid {
            p.pos[i][1] += 10.0; // the water far away
        }
        for i in 0..p.len() {
            if p.kind[i] == Kind::Wall {
                p.pressure[i] = p0;
            }
        }
        let mut far = NeighbourList::new(2.1 * l0);
        far.rebuild(&p.pos);
        let dry = pressure_force(
            &p,
            1,
            l0,
            &[0.0; 2],
            Some(FluidSide {
                ops: &ops,
                nb: &far,
            }),
        );
        assert_eq!(dry, [0.0, 0.0]);
    }

    #[test]
    fn dry_walls_feel_nothing() {
        let mut p = Particles::<2>::default();
        block(&mut p, [0, 0], [5, 4], 0.01);
        for i in 0..p.len() {
            p.carrier[i] = false;
        }
        let f = pressure_force(&p, 1, 0.01, &[0.0, -9810.0], None);
        assert_eq!(f, [0.0, 0.0]);
    }

    #[test]
    fn moving_average_is_centred_and_exact_for_lines() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 0.002).collect();
        let v: Vec<f64> = t.iter().map(|&t| 3.0 * t - 1.0).collect();
        let f = centred_moving_average(&t, &v, 0.02);
        for (a, b) in f.iter().zip(&v) {
            assert!((a - b).abs() < 1e-12, "{a} {b}");
        }
        // a spike is spread over the 11 samples of the window, symmetrically
        let mut s = vec![0.0; 101];
        s[50] = 11.0;
        let f = centred_moving_average(&t[..101], &s, 0.02);
        for (k, x) in f.iter().enumerate() {
            let want = if (45..=55).contains(&k) { 1.0 } else { 0.0 };
            assert!((x - want).abs() < 1e-12, "{k}: {x}");
        }
    }
}
