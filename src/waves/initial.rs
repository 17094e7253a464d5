//! Solitary-wave initial condition: the velocity of the theory (depth-averaged
//! u = c eta/(d + eta), w = -z du/dx) given to the fluid particles; the builder fills the
//! lattice up to the wave's surface d + eta(x).

use super::solitary::SolitaryWave;
use crate::particles::{Kind, Particles};

/// Give every fluid particle the velocity of `wave` with its crest at x = `crest`.
pub fn apply_solitary<const D: usize>(p: &mut Particles<D>, wave: &SolitaryWave, crest: f64) {
    for i in 0..p.len() {
        if p.kind[i] != Kind::Fluid {
            continue;
        }
        let (u, w) = wave.velocity(p.pos[i][0] - crest, p.pos[i][D - 1]);
        p.vel[i] = [0.0; D];
        p.vel[i][0] = u;
        p.vel[i][D - 1] = w;
    }
}
