//! Pressure probe: mean pressure of the fluid and wall particles within a radius of a point.

use super::{Probe, ProbeContext};
use crate::dim;

#[derive(Debug, Clone)]
pub struct PressureProbe<const D: usize> {
    pub name: String,
    pub position: [f64; D],
    pub radius: f64,
}

impl<const D: usize> Probe<D> for PressureProbe<D> {
    fn name(&self) -> &str {
        &self.name
    }
    fn columns(&self) -> Vec<String> {
        vec!["p_Pa".into()]
    }
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64> {
        let p = ctx.particles;
        let r2 = self.radius * self.radius;
        let (mut sum, mut count) = (0.0, 0usize);
        for i in 0..p.len() {
            if p.carrier[i] && dim::norm2(&dim::sub(&p.pos[i], &self.position)) <= r2 {
                sum += p.pressure[i];
                count += 1;
            }
        }
        vec![if count > 0 { sum / count as f64 } else { 0.0 }]
    }
}
