//! Wetted area of a body's top face (case 5): which top-face wall particles are wet, and the
//! wetted fractions of the whole top, of its two lateral strips and of its central strip.
//!
//! A top-face wall particle (a wall particle of the body whose inward normal points down) is
//! wet when a fluid particle lies within the number-density radius re of it and above the
//! face (its centre more than l0/2 above the wall particle's, which sits half a layer below the
//! face). The lateral strips are the outer [`STRIP_FRACTION`] of the face's width (along y) on
//! each side, the central strip its middle [`STRIP_FRACTION`]; a particle's cell (l0 wide)
//! counts in a strip by the part of it the strip covers, so the fractions do not depend on
//! where the strip boundaries fall on the lattice. The probe needs a width: it exists in 3D
//! only ([`WettedTop::new`] gives None in 2D).
//!
//! Columns of `probes/wetted_top.csv`: `top_fraction`, `lateral_y0_fraction` (the strip at the
//! low-y edge), `central_fraction`, `lateral_y1_fraction`. The wet/dry map is kept at every
//! output time (the first sample at or after it) (for the top-view images, [`WettedTop::maps`]). Summary events: `u_shape_s`, the
//! first output time at which both lateral strips are wetter than the central strip while the
//! top is partly wet (0 < top < 1: the U-shaped wetting of the paper's Fig. 7), and
//! `top_wet_fraction_max` with its time.

use super::{Probe, ProbeContext};
use crate::dim;
use crate::particles::{Kind, Particles};

/// Width of each lateral strip and of the central strip, as a fraction of the top's width.
pub const STRIP_FRACTION: f64 = 0.3;

/// One wet/dry map of the top face at an output time, cell by cell (the order of
/// [`WetMaps::cells`]).
#[derive(Debug, Clone)]
pub struct WetFrame {
    pub time: f64,
    pub wet: Vec<bool>,
    /// top, lateral y0, central, lateral y1 (fractions).
    pub fractions: [f64; 4],
}

/// The top face's cells and their wet/dry maps at the output times.
#[derive(Debug, Clone, Default)]
pub struct WetMaps {
    pub body_name: String,
    /// Centres (x, y) of the top-face wall particles, sorted by x then y.
    pub cells: Vec<[f64; 2]>,
    pub l0: f64,
    /// The face as built: x0, x1, y0, y1.
    pub face: [f64; 4],
    /// Strip boundaries along y: lateral y0 strip up to `strips[0]`, central strip
    /// `strips[1]..strips[2]`, lateral y1 strip from `strips[3]`.
    pub strips: [f64; 4],
    pub frames: Vec<WetFrame>,
}

/// The wetted-top probe of one body (3D).
#[derive(Debug, Clone)]
pub struct WettedTop<const D: usize> {
    name: String,
    body: i32,
    /// Number-density radius (m).
    radius: f64,
    output_interval: f64,
    /// Index of the next output time whose map is still to be kept (None before the first
    /// sample).
    next_map: Option<usize>,
    /// Prefix of the summary events; None: no events.
    events: Option<String>,
    /// Top-face particle indices, in the order of `maps.cells`; empty until the first sample.
    top: Vec<usize>,
    /// Weight of each cell in the lateral y0, central and lateral y1 strips.
    weights: Vec<[f64; 3]>,
    maps: WetMaps,
}

/// Length of the overlap of the intervals [a0, a1] and [b0, b1].
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

impl<const D: usize> WettedTop<D> {
    /// The probe of body `body` named `body_name` (file `probes/<name>.csv`), `radius` the
    /// number-density radius (m), maps kept every `output_interval` s; None in 2D.
    pub fn new(
        name: &str,
        body_name: &str,
        body: i32,
        radius: f64,
        output_interval: f64,
        events: Option<String>,
    ) -> Option<Self> {
        if D < 3 {
            return None;
        }
        Some(Self {
            name: name.to_string(),
            body,
            radius,
            output_interval,
            next_map: None,
            events,
            top: vec![],
            weights: vec![],
            maps: WetMaps {
                body_name: body_name.to_string(),
                ..Default::default()
            },
        })
    }

    /// The top face and its wet/dry maps at the output times sampled so far.
    pub fn maps(&self) -> &WetMaps {
        &self.maps
    }

    /// Find the top face's particles (once: the body is fixed and particles keep their index).
    fn locate(&mut self, p: &Particles<D>, l0: f64) {
        let mut top: Vec<usize> = (0..p.len())
            .filter(|&j| p.body[j] == self.body && p.kind[j] == Kind::Wall)
            .filter(|&j| p.normal[j][D - 1] < 0.0)
            .collect();
        top.sort_by(|&a, &b| {
            p.pos[a][0]
                .total_cmp(&p.pos[b][0])
                .then(p.pos[a][1].total_cmp(&p.pos[b][1]))
        });
        if top.is_empty() {
            return;
        }
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &j in &top {
            x0 = x0.min(p.pos[j][0] - 0.5 * l0);
            x1 = x1.max(p.pos[j][0] + 0.5 * l0);
            y0 = y0.min(p.pos[j][1] - 0.5 * l0);
            y1 = y1.max(p.pos[j][1] + 0.5 * l0);
        }
        let w = y1 - y0;
        let yc = 0.5 * (y0 + y1);
        let s = STRIP_FRACTION * w;
        let strips = [y0 + s, yc - 0.5 * s, yc + 0.5 * s, y1 - s];
        self.weights = top
            .iter()
            .map(|&j| {
                let (a, b) = (p.pos[j][1] - 0.5 * l0, p.pos[j][1] + 0.5 * l0);
                [
                    overlap(a, b, y0, strips[0]) / l0,
                    overlap(a, b, strips[1], strips[2]) / l0,
                    overlap(a, b, strips[3], y1) / l0,
                ]
            })
            .collect();
        self.maps.cells = top.iter().map(|&j| [p.pos[j][0], p.pos[j][1]]).collect();
        self.maps.l0 = l0;
        self.maps.face = [x0, x1, y0, y1];
        self.maps.strips = strips;
        self.top = top;
    }

    /// Wet flags of the top-face particles (in `self.top` order).
    fn wet_flags(&self, ctx: &ProbeContext<'_, D>) -> Vec<bool> {
        let p = ctx.particles;
        let r2 = self.radius * self.radius;
        let above = 0.5 * ctx.l0;
        let near = |i: usize, j: usize| {
            p.kind[i] == Kind::Fluid
                && p.pos[i][D - 1] > p.pos[j][D - 1] + above
                && dim::norm2(&dim::sub(&p.pos[i], &p.pos[j])) < r2
        };
        match ctx.sim {
            Some(sim) if sim.nb.radius >= self.radius => self
                .top
                .iter()
                .map(|&j| sim.nb.range(j).any(|q| near(sim.nb.j[q] as usize, j)))
                .collect(),
            // no neighbour list: every fluid particle (tests, small cases)
            _ => self
                .top
                .iter()
                .map(|&j| (0..p.len()).any(|i| near(i, j)))
                .collect(),
        }
    }

    /// Fractions (top, lateral y0, central, lateral y1) of a wet map.
    fn fractions(&self, wet: &[bool]) -> [f64; 4] {
        let n = wet.len().max(1) as f64;
        let mut f = [wet.iter().filter(|&&w| w).count() as f64 / n, 0.0, 0.0, 0.0];
        for s in 0..3 {
            let total = self.weights.iter().fold(0.0, |a, w| a + w[s]);
            let on = self
                .weights
                .iter()
                .zip(wet)
                .filter(|(_, w)| **w)
                .fold(0.0, |a, (w, _)| a + w[s]);
            f[1 + s] = if total > 0.0 { on / total } else { f64::NAN };
        }
        f
    }

    /// Is `t` the first sample at or after the next output time? (Then the map is kept.)
    fn at_output_time(&mut self, t: f64) -> bool {
        let every = self.output_interval;
        if every <= 0.0 {
            return false;
        }
        let eps = 1e-9 * t.abs().max(1.0);
        let k = *self
            .next_map
            .get_or_insert(((t - eps) / every).ceil().max(0.0) as usize);
        if t + eps >= k as f64 * every {
            self.next_map = Some(((t + eps) / every).floor() as usize + 1);
            true
        } else {
            false
        }
    }
}

/// The first time at which both lateral strips are wetter than the central strip while the
/// top is partly wet (the U-shaped wetting), from (time, [top, lateral y0, central, lateral y1]).
pub fn u_shape_time(frames: &[(f64, [f64; 4])]) -> Option<f64> {
    frames
        .iter()
        .find(|(_, f)| f[0] > 0.0 && f[0] < 1.0 && f[1] > f[2] && f[3] > f[2])
        .map(|(t, _)| *t)
}

impl<const D: usize> Probe<D> for WettedTop<D> {
    fn name(&self) -> &str {
        &self.name
    }
    fn columns(&self) -> Vec<String> {
        [
            "top_fraction",
            "lateral_y0_fraction",
            "central_fraction",
            "lateral_y1_fraction",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    }
    fn comment(&self) -> Vec<String> {
        vec![format!(
            "wetted fraction of the top face of body `{}`: a top-face wall particle is wet when fluid lies within the number-density radius ({:.4} m) of it and above the face; lateral strips: the outer {:.0} % of the width at each side (y0: low y), central: the middle {:.0} %",
            self.maps.body_name,
            self.radius,
            100.0 * STRIP_FRACTION,
            100.0 * STRIP_FRACTION
        )]
    }
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64> {
        if self.top.is_empty() {
            self.locate(ctx.particles, ctx.l0);
        }
        if self.top.is_empty() {
            return vec![f64::NAN; 4];
        }
        let wet = self.wet_flags(ctx);
        let f = self.fractions(&wet);
        if self.at_output_time(ctx.time) {
            self.maps.frames.push(WetFrame {
                time: ctx.time,
                wet,
                fractions: f,
            });
        }
        f.to_vec()
    }
    fn events(&self, rows: &[(f64, Vec<f64>)]) -> Vec<(String, f64)> {
        let Some(prefix) = &self.events else {
            return vec![];
        };
        let mut ev = vec![];
        let frames: Vec<(f64, [f64; 4])> = self
            .maps
            .frames
            .iter()
            .map(|f| (f.time, f.fractions))
            .collect();
        if let Some(t) = u_shape_time(&frames) {
            ev.push((format!("{prefix}u_shape_s"), t));
        }
        if let Some((t, v)) = rows
            .iter()
            .filter(|r| r.1.first().is_some_and(|v| v.is_finite()))
            .max_by(|a, b| a.1[0].total_cmp(&b.1[0]))
            .map(|r| (r.0, r.1[0]))
        {
            ev.push((format!("{prefix}top_wet_fraction_max"), v));
            ev.push((format!("{prefix}top_wet_fraction_max_time_s"), t));
        }
        ev
    }
    fn wet_maps(&self) -> Option<&WetMaps> {
        Some(&self.maps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A plate of 10 x 10 cells (top layer only matters) with fluid above some of its cells.
    fn plate_with_fluid(wet_y_cells: &[i64]) -> (Particles<3>, f64) {
        let l0 = 0.01;
        let mut p = Particles::<3>::default();
        for i in 0..10 {
            for j in 0..10 {
                let pos = [(i as f64 + 0.5) * l0, (j as f64 + 0.5) * l0, 0.5 * l0];
                p.push(pos, Kind::Wall, 1, [0.0, 0.0, -1.0]);
                p.push([pos[0], pos[1], -0.5 * l0], Kind::Wall, 1, [0.0, 0.0, 1.0]);
            }
        }
        for i in 0..10 {
            for &j in wet_y_cells {
                let pos = [(i as f64 + 0.5) * l0, (j as f64 + 0.5) * l0, 1.5 * l0];
                p.push(pos, Kind::Fluid, -1, [0.0; 3]);
            }
        }
        (p, l0)
    }

    fn sample(wet_y_cells: &[i64]) -> Vec<f64> {
        let (p, l0) = plate_with_fluid(wet_y_cells);
        // radius below one spacing diagonal: a fluid particle wets only the cell below it
        let mut probe =
            WettedTop::<3>::new("wetted_top", "plate", 1, 1.1 * l0, 0.05, None).expect("3D");
        probe.sample(&ProbeContext {
            particles: &p,
            l0,
            time: 0.0,
            sim: None,
        })
    }

    #[test]
    fn fractions_of_strips_weigh_the_cells_they_cover() {
        // 10 cells across: lateral strips 3 cells each, the central strip cells 3.5 - 6.5
        let f = sample(&[0, 1, 2, 7, 8, 9]);
        assert!((f[0] - 0.6).abs() < 1e-12, "{f:?}");
        assert!(
            (f[1] - 1.0).abs() < 1e-12 && (f[3] - 1.0).abs() < 1e-12,
            "{f:?}"
        );
        assert!(f[2].abs() < 1e-12, "{f:?}");
        // the central strip covers cells 4 and 5 whole and half of 3 and 6
        let f = sample(&[3]);
        assert!((f[2] - 0.5 / 3.0).abs() < 1e-12, "{f:?}");
        assert_eq!(f[1], 0.0);
        let f = sample(&[]);
        assert_eq!(f, vec![0.0; 4]);
    }

    #[test]
    fn u_shape_needs_both_strips_wetter_and_a_partly_wet_top() {
        let frames = [
            (1.0, [0.0, 0.0, 0.0, 0.0]),
            (1.1, [0.3, 0.5, 0.1, 0.0]),
            (1.2, [0.4, 0.5, 0.1, 0.3]),
            (1.3, [1.0, 1.0, 1.0, 1.0]),
        ];
        assert_eq!(u_shape_time(&frames), Some(1.2));
        assert_eq!(u_shape_time(&frames[..2]), None);
    }

    #[test]
    fn no_probe_in_2d() {
        assert!(WettedTop::<2>::new("w", "plate", 1, 0.02, 0.05, None).is_none());
    }
}
