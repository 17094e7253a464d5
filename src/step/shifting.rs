//! Particle shifting (Lind et al. 2012, free-surface aware; strength growing with the distance
//! travelled in the step, Xu et al. 2009; its floor growing with the flow's Courant number):
//! dr_i = -A l0^2 grad C_i with
//! grad C_i = (D/n0) sum_j r_ij / |r_ij|^2 W(r_ij); at the free surface and (by default,
//! `tangential_band`) next to it only the tangential part is applied, so the surface does not
//! diffuse outward. With
//! `velocity_correction` the velocity is carried to the new position to first order,
//! V_i += G_i dr_i (G the corrected velocity gradient; Lind et al. 2012), so the shift moves the
//! particles, not the flow.

use crate::dim::{self, Matrix, Vector};
use crate::method::{ShiftingParams, TangentialBand};
use crate::neighbours::NeighbourList;
use crate::operators::Operators;
use crate::particles::{Kind, Particles};
use crate::pieces;
use rayon::prelude::*;

/// Shift fluid particles towards a uniform distribution.
#[allow(clippy::too_many_arguments)]
pub fn shift<const D: usize>(
    ops: &Operators<D>,
    nb: &NeighbourList,
    p: &mut Particles<D>,
    params: &ShiftingParams,
    dt: f64,
    grad: &mut Vec<Matrix<D>>,
    buf: &mut Vec<Vector<D>>,
) {
    let l0 = ops.l0;
    let n0 = ops.n0();
    let max = params.max_shift * l0;
    buf.resize(p.len(), [0.0; D]);
    let band_includes_neighbours = params.tangential_band == TangentialBand::SurfaceAndNeighbours;
    let floor = rest_floor(p, params, dt, l0);
    let pr: &Particles<D> = p;
    buf.par_iter_mut()
        .enumerate()
        .with_min_len(256)
        .with_max_len(pieces::PIECE)
        .for_each(|(i, out)| {
            *out = [0.0; D];
            if pr.kind[i] != Kind::Fluid {
                return;
            }
            let mut grad_c = [0.0; D];
            let mut near_surface = pr.surface[i];
            let xi = pr.pos[i];
            for (j, r, wr2) in nb.of_w_over_r2(i, &ops.small) {
                if !ops.small.reaches(r) {
                    continue;
                }
                let rij = dim::sub(&pr.pos[j], &xi);
                dim::axpy(&mut grad_c, wr2, &rij);
                // every term read (no short circuit): a surface neighbour is no branch
                near_surface |=
                    band_includes_neighbours & pr.surface[j] & (pr.kind[j] == Kind::Fluid);
            }
            let grad_c = dim::scale(&grad_c, D as f64 / n0);
            let travel = dim::norm(&pr.vel[i]) * dt / l0;
            let a = (params.flow_coefficient * travel)
                .min(params.max_coefficient)
                .max(floor);
            let mut dr = dim::scale(&grad_c, -a * l0 * l0);
            if near_surface {
                // remove the part along the outward normal (-grad C)
                let gn = dim::norm(&grad_c);
                if gn > 0.0 {
                    let n = dim::scale(&grad_c, 1.0 / gn);
                    let along = dim::dot(&dr, &n);
                    dim::axpy(&mut dr, -along, &n);
                }
            }
            let len = dim::norm(&dr);
            if len > max {
                dr = dim::scale(&dr, max / len);
            }
            *out = dr;
        });
    if params.velocity_correction {
        ops.velocity_gradients(nb, &p.kind, &p.pos, &p.vel, grad);
        p.vel
            .par_iter_mut()
            .zip(grad.par_iter().zip(buf.par_iter()))
            .for_each(|(v, (g, d))| dim::axpy(v, 1.0, &dim::mat_vec(g, d)));
    }
    p.pos
        .par_iter_mut()
        .zip(buf.par_iter())
        .for_each(|(x, d)| dim::axpy(x, 1.0, d));
}

/// The floor of the shift's strength in this step: `coefficient` in a calm flow, growing with
/// the flow's Courant number C = max |V| dt / l0 to `agitated_coefficient` at
/// `agitated_courant` (a maximum over the fluid: the same in any order and thread count).
pub fn rest_floor<const D: usize>(
    p: &Particles<D>,
    params: &ShiftingParams,
    dt: f64,
    l0: f64,
) -> f64 {
    if params.agitated_coefficient <= params.coefficient || params.agitated_courant <= 0.0 {
        return params.coefficient;
    }
    let courant = p.max_fluid_speed() * dt / l0;
    (params.agitated_coefficient * courant / params.agitated_courant)
        .clamp(params.coefficient, params.agitated_coefficient)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two fluid particles, the faster at `speed`, and a wall particle moving fast (not fluid:
    /// it does not count).
    fn particles(speed: f64) -> Particles<2> {
        let mut p = Particles::<2>::default();
        p.push([0.0, 0.0], Kind::Fluid, -1, [0.0; 2]);
        p.push([1.0, 0.0], Kind::Fluid, -1, [0.0; 2]);
        p.push([2.0, 0.0], Kind::Wall, 0, [0.0, 1.0]);
        p.vel[0] = [0.6 * speed, 0.8 * speed];
        p.vel[1] = [0.1 * speed, 0.0];
        p.vel[2] = [100.0, 0.0];
        p
    }

    #[test]
    fn the_floor_follows_the_flows_courant_number_unless_turned_off() {
        let (dt, l0) = (1e-3, 0.01);
        // off (the floor of stops 15-31): the coefficient whatever the flow
        let off = ShiftingParams {
            coefficient: 0.01,
            agitated_coefficient: 0.0,
            ..Default::default()
        };
        assert_eq!(rest_floor(&particles(5.0), &off, dt, l0), 0.01);
        // the default: 0.001 calm, 0.01 from a Courant number of 0.1 on
        let on = ShiftingParams::default();
        assert_eq!(
            (on.coefficient, on.agitated_coefficient, on.agitated_courant),
            (0.001, 0.01, 0.1)
        );
        // calm (Courant 1e-4): the calm floor
        assert_eq!(rest_floor(&particles(1e-3), &on, dt, l0), 0.001);
        // Courant 0.05 (the fastest fluid particle at 0.5 m/s): half way to the agitated floor
        let half = rest_floor(&particles(0.5), &on, dt, l0);
        assert!((half - 0.005).abs() < 1e-12, "{half}");
        // beyond 0.1: the agitated floor
        assert_eq!(rest_floor(&particles(5.0), &on, dt, l0), 0.01);
        // an agitated floor below the calm one: the calm one (a case file of stops 15-30)
        let below = ShiftingParams {
            coefficient: 0.01,
            agitated_coefficient: 0.005,
            ..Default::default()
        };
        assert_eq!(
            rest_floor(&particles(5.0), &below, dt, l0),
            below.coefficient
        );
    }
}
