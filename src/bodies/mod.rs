//! Solid bodies and their prescribed motions (method.md section 5, step 2): every particle of a
//! moving body (wall and dummy) moves with the body's displacement and velocity.

mod motion;

pub use motion::{MotionLaw, MotionTable};

use crate::dim::Vector;
use crate::particles::Particles;

/// A solid body: its name, motion and particles.
#[derive(Debug, Clone)]
pub struct Body<const D: usize> {
    pub name: String,
    pub motion: MotionLaw,
    /// Indices of the body's particles.
    pub members: Vec<usize>,
    /// Their positions at zero displacement.
    pub rest: Vec<Vector<D>>,
}

/// All bodies of a simulation; body 0 is the tank.
#[derive(Debug, Clone, Default)]
pub struct Bodies<const D: usize> {
    pub list: Vec<Body<D>>,
}

impl<const D: usize> Bodies<D> {
    /// Group the particles by body id; `names[b]` and `motions[b]` describe body b.
    pub fn new(p: &Particles<D>, names: &[String], motions: Vec<MotionLaw>) -> Self {
        let mut list: Vec<Body<D>> = names
            .iter()
            .zip(motions)
            .map(|(name, motion)| Body {
                name: name.clone(),
                motion,
                members: vec![],
                rest: vec![],
            })
            .collect();
        for i in 0..p.len() {
            if let Some(b) = usize::try_from(p.body[i])
                .ok()
                .and_then(|b| list.get_mut(b))
            {
                b.members.push(i);
                b.rest.push(p.pos[i]);
            }
        }
        Self { list }
    }

    /// Put every moving body at its position and velocity at time `t` (motion along x).
    pub fn move_to(&self, t: f64, p: &mut Particles<D>) {
        for b in self.list.iter().filter(|b| !b.motion.is_fixed()) {
            let (x, u) = b.motion.state(t);
            for (&i, rest) in b.members.iter().zip(&b.rest) {
                p.pos[i] = *rest;
                p.pos[i][0] += x;
                p.vel[i] = [0.0; D];
                p.vel[i][0] = u;
            }
        }
    }
}
