//! The blow-up guard: after every step, the state is checked for what makes a result worthless
//! (a non-finite value, a fluid particle faster than free fall from 20 tank heights, a fluid
//! particle outside the tank or inside a solid); before a step, the time step against its
//! floor; the pressure solver reports its own failure. The diagnosis names the step, the
//! time, the particles at fault, the largest speed and the last pressure solve.

use crate::bodies::Bodies;
use crate::case::Case;
use crate::dim;
use crate::linsolve::SolveReport;
use crate::output::Failure;
use crate::output::summary::FailedParticle;
use crate::particles::{Kind, Particles};

/// At most this many particles are named in a diagnosis.
const NAMED: usize = 10;

/// Where fluid may be: the tank's inside and the bodies' insides, as particle-centre boxes.
#[derive(Debug, Clone)]
pub struct Guard<const D: usize> {
    /// Fluid particle centres must lie in lo..hi: the tank's inner faces widened to the centre
    /// planes of the second wall layer (1.5 l0 out: a particle beyond has passed the first
    /// layer); the top at three tank heights.
    lo: [f64; D],
    hi: [f64; D],
    /// By body (the tank excluded): the box of the body's particle centres at rest, shrunk by
    /// l0 / 2; a fluid particle strictly inside it (more than l0 / 2 beyond the centre planes of
    /// the wall layer) has passed into the solid.
    boxes: Vec<(usize, [f64; D], [f64; D])>,
    /// A fluid speed above this is a blow-up (m/s).
    pub speed_limit: f64,
}

/// What the guard found.
#[derive(Debug, Clone)]
pub struct Trip {
    pub reason: &'static str,
    pub detail: String,
    pub particles: Vec<usize>,
}

impl<const D: usize> Guard<D> {
    pub fn new(case: &Case, p: &Particles<D>, bodies: &Bodies<D>) -> Self {
        let (half, margin) = (0.5 * case.l0, 1.5 * case.l0);
        let mut lo = [-margin; D];
        let mut hi = [0.0; D];
        hi[0] = case.tank.length + margin;
        if D == 3 {
            hi[1] = case.tank.width + margin;
        }
        hi[D - 1] = 3.0 * case.tank.height;
        // a moving solid (a piston) may take the fluid beyond the tank's faces along x: widen
        // by its extreme displacements over the run
        for body in bodies.list.iter().skip(1).filter(|b| !b.motion.is_fixed()) {
            let (xlo, xhi) = body
                .members
                .iter()
                .map(|&i| p.pos[i][0])
                .fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
            let n = 2000;
            for k in 0..=n {
                let x = body
                    .motion
                    .displacement(case.end_time * k as f64 / n as f64);
                lo[0] = lo[0].min(xlo + x);
                hi[0] = hi[0].max(xhi + x);
            }
        }
        let boxes = bodies
            .list
            .iter()
            .enumerate()
            .skip(1)
            .filter_map(|(b, body)| {
                let mut blo = [f64::MAX; D];
                let mut bhi = [f64::MIN; D];
                for &i in &body.members {
                    for k in 0..D {
                        blo[k] = blo[k].min(p.pos[i][k]);
                        bhi[k] = bhi[k].max(p.pos[i][k]);
                    }
                }
                for k in 0..D {
                    blo[k] += half;
                    bhi[k] -= half;
                }
                (0..D).all(|k| bhi[k] > blo[k]).then_some((b, blo, bhi))
            })
            .collect();
        Self {
            lo,
            hi,
            boxes,
            speed_limit: (2.0 * case.fluid.gravity.max(1.0) * 20.0 * case.tank.height).sqrt(),
        }
    }

    /// Check the state after a step at time `t`.
    pub fn inspect(&self, p: &Particles<D>, bodies: &Bodies<D>, t: f64) -> Result<(), Trip> {
        let fluid = || (0..p.len()).filter(|&i| p.kind[i] == Kind::Fluid);
        let bad: Vec<usize> = fluid()
            .filter(|&i| {
                !(p.pos[i].iter().all(|v| v.is_finite())
                    && p.vel[i].iter().all(|v| v.is_finite())
                    && p.pressure[i].is_finite())
            })
            .collect();
        if !bad.is_empty() {
            return Err(Trip {
                reason: "non-finite",
                detail: format!(
                    "{} fluid particles have a non-finite position, velocity or pressure",
                    bad.len()
                ),
                particles: bad,
            });
        }
        let mut fast: Vec<(usize, f64)> = fluid()
            .map(|i| (i, dim::norm(&p.vel[i])))
            .filter(|&(_, v)| v > self.speed_limit)
            .collect();
        if !fast.is_empty() {
            fast.sort_by(|a, b| b.1.total_cmp(&a.1));
            return Err(Trip {
                reason: "speed",
                detail: format!(
                    "{} fluid particles move faster than the limit {:.1} m/s (free fall from 20 tank heights), the fastest at {:.3e} m/s",
                    fast.len(),
                    self.speed_limit,
                    fast[0].1
                ),
                particles: fast.into_iter().map(|f| f.0).collect(),
            });
        }
        let out: Vec<usize> = fluid()
            .filter(|&i| (0..D).any(|k| p.pos[i][k] < self.lo[k] || p.pos[i][k] > self.hi[k]))
            .collect();
        if !out.is_empty() {
            return Err(Trip {
                reason: "left the domain",
                detail: format!(
                    "{} fluid particles left the domain (through a tank wall or the floor, past its first particle layer, or above three tank heights), the first at {:?}",
                    out.len(),
                    p.pos[out[0]]
                ),
                particles: out,
            });
        }
        for (b, blo, bhi) in &self.boxes {
            let shift = bodies.list[*b].motion.displacement(t);
            let inside: Vec<usize> = fluid()
                .filter(|&i| {
                    (0..D).all(|k| {
                        let s = if k == 0 { shift } else { 0.0 };
                        p.pos[i][k] > blo[k] + s && p.pos[i][k] < bhi[k] + s
                    })
                })
                .collect();
            if !inside.is_empty() {
                return Err(Trip {
                    reason: "inside a solid",
                    detail: format!(
                        "{} fluid particles passed into solid `{}` (more than l0/2 beyond its wall layer), the first at {:?}",
                        inside.len(),
                        bodies.list[*b].name,
                        p.pos[inside[0]]
                    ),
                    particles: inside,
                });
            }
        }
        Ok(())
    }
}

/// The diagnosis of a failed step: the summary's `failure` and its one-line message.
pub fn diagnose<const D: usize>(
    reason: &str,
    detail: &str,
    step: usize,
    time: f64,
    culprits: &[usize],
    p: &Particles<D>,
    last_solve: SolveReport,
) -> Failure {
    let max_speed = (0..p.len())
        .filter(|&i| p.kind[i] == Kind::Fluid)
        .map(|i| dim::norm(&p.vel[i]))
        .fold(
            0.0,
            |a: f64, v| if v.is_nan() { f64::NAN } else { a.max(v) },
        );
    let particles: Vec<FailedParticle> = culprits
        .iter()
        .take(NAMED)
        .filter(|&&i| i < p.len())
        .map(|&i| FailedParticle {
            index: i,
            position: p.pos[i].to_vec(),
            velocity: p.vel[i].to_vec(),
        })
        .collect();
    let names: Vec<String> = particles.iter().map(|q| q.index.to_string()).collect();
    let more = culprits.len().saturating_sub(NAMED);
    let mut message = format!("{reason}: {detail}");
    if !names.is_empty() {
        message.push_str(&format!("; particles {}", names.join(", ")));
        if more > 0 {
            message.push_str(&format!(" and {more} more"));
        }
    }
    message.push_str(&format!(
        "; largest fluid speed {max_speed:.3e} m/s; last pressure solve: {} iterations, relative residual {:.2e}",
        last_solve.iterations, last_solve.residual
    ));
    Failure {
        reason: reason.to_string(),
        step,
        time_s: time,
        particles,
        max_speed_m_per_s: max_speed.is_finite().then_some(max_speed),
        solver_iterations: last_solve.iterations,
        solver_residual: last_solve.residual,
        message,
    }
}
