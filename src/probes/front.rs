//! Dam-break surge front (largest x + l0/2 of fluid near the floor connected to the bulk) and
//! residual column height at the left wall (cases.md, case 2).

use super::{Probe, ProbeContext};
use crate::particles::{Kind, Particles};

/// The dam-break front and column height.
#[derive(Debug, Clone, Default)]
pub struct DamBreakFront {
    xs: Vec<f64>,
}

impl<const D: usize> Probe<D> for DamBreakFront {
    fn name(&self) -> &str {
        "front"
    }
    fn columns(&self) -> Vec<String> {
        vec!["front_m".into(), "column_height_m".into()]
    }
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64> {
        let (f, h) = front_and_column(ctx.particles, ctx.l0, &mut self.xs);
        vec![f, h]
    }
}

/// Walk up a sorted coordinate list from its start; stop at the first gap wider than `gap`.
fn connected_extent(sorted: &[f64], gap: f64) -> Option<f64> {
    let mut last = *sorted.first()?;
    for &x in &sorted[1..] {
        if x - last > gap {
            break;
        }
        last = x;
    }
    Some(last)
}

/// (front x, column height) of the fluid; droplets separated by more than 3 l0 from the
/// connected water are ignored.
pub fn front_and_column<const D: usize>(
    p: &Particles<D>,
    l0: f64,
    xs: &mut Vec<f64>,
) -> (f64, f64) {
    let gap = 3.0 * l0;
    xs.clear();
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid && p.pos[i][D - 1] < 1.5 * l0 {
            xs.push(p.pos[i][0]);
        }
    }
    xs.sort_by(f64::total_cmp);
    let front = connected_extent(xs, gap).map_or(0.0, |x| x + 0.5 * l0);
    xs.clear();
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid && p.pos[i][0] < 1.5 * l0 {
            xs.push(p.pos[i][D - 1]);
        }
    }
    xs.sort_by(f64::total_cmp);
    let height = connected_extent(xs, gap).map_or(0.0, |z| z + 0.5 * l0);
    (front, height)
}
