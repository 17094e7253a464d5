//! Wave gauge (method.md section 8): the free-surface elevation above still water at a station,
//! as the height of the water column connected to the bed there. The column is the volume of
//! the fluid particles near the station, weighted by a hat function of half-width 3 l0 in x
//! (and y), counting upward from the lowest particle and stopping at the first vertical gap wider
//! than the case's number-density radius (2.1 l0 by default): a particle that far above the one
//! below it does not interact with the water (spray, droplets), one nearer does (at l0 = 2 mm the
//! top layer of a crest rode 1.6 l0 above the next, and a 1.5 l0 rule dropped it for 36 ms).

use super::{Probe, ProbeContext};
use crate::particles::{Kind, Particles};

/// Half-width of the gauge's hat window, in l0.
const HALF_WIDTH: f64 = 3.0;

/// A wave gauge writing `eta_m`.
#[derive(Debug, Clone)]
pub struct WaveGauge<const D: usize> {
    pub name: String,
    /// Station (x) in 2D, (x, y) in 3D; only the first D - 1 entries are used.
    pub station: [f64; 2],
    /// Still-water depth (m).
    pub depth: f64,
    /// Widest vertical gap inside the connected column, in l0: the number-density radius.
    pub connected_gap: f64,
    column: Vec<(f64, f64)>,
}

impl<const D: usize> WaveGauge<D> {
    /// `connected_gap`: the case's `method.re_number_density` (in l0).
    pub fn new(name: impl Into<String>, station: [f64; 2], depth: f64, connected_gap: f64) -> Self {
        Self {
            name: name.into(),
            station,
            depth,
            connected_gap,
            column: vec![],
        }
    }

    /// Height of the connected water column at the station (m).
    pub fn column_height(&mut self, p: &Particles<D>, l0: f64) -> f64 {
        let h = HALF_WIDTH * l0;
        self.column.clear();
        for i in 0..p.len() {
            if p.kind[i] != Kind::Fluid {
                continue;
            }
            // product of hat functions, each integrating to 1 over its axis
            let mut w = 1.0;
            for k in 0..D - 1 {
                let s = (p.pos[i][k] - self.station[k]).abs() / h;
                w *= (1.0 - s).max(0.0) / h;
            }
            if w > 0.0 {
                self.column.push((p.pos[i][D - 1], w * l0.powi(D as i32)));
            }
        }
        self.column.sort_by(|a, b| a.0.total_cmp(&b.0));
        let gap = self.connected_gap * l0;
        let mut height = 0.0;
        let mut last = f64::NEG_INFINITY;
        for &(z, v) in &self.column {
            if last.is_finite() && z - last > gap {
                break;
            }
            height += v;
            last = z;
        }
        height
    }
}

impl<const D: usize> Probe<D> for WaveGauge<D> {
    fn name(&self) -> &str {
        &self.name
    }
    fn columns(&self) -> Vec<String> {
        vec!["eta_m".into()]
    }
    fn sample(&mut self, ctx: &ProbeContext<'_, D>) -> Vec<f64> {
        vec![self.column_height(ctx.particles, ctx.l0) - self.depth]
    }
}

/// Half-width (s) of the running median a record passes before its crest is read.
pub const CREST_MEDIAN_HALF_WIDTH: f64 = 0.02;

/// The record through a running median over +-`half` seconds: a dropout shorter than `half`
/// (a void in the column under the gauge, splitting it for a few samples) or a spike is
/// removed, while a crest much longer than the window is kept (a sech^2 crest lasting 0.36 s
/// loses 0.3 % of its height in a 0.04 s window).
pub fn running_median(samples: &[(f64, f64)], half: f64) -> Vec<(f64, f64)> {
    let mut window = vec![];
    let (mut lo, mut hi) = (0usize, 0usize);
    samples
        .iter()
        .map(|&(t, _)| {
            while samples[lo].0 < t - half - 1e-12 {
                lo += 1;
            }
            while hi < samples.len() && samples[hi].0 <= t + half + 1e-12 {
                hi += 1;
            }
            window.clear();
            window.extend(samples[lo..hi].iter().map(|s| s.1));
            window.sort_by(f64::total_cmp);
            (t, window[window.len() / 2])
        })
        .collect()
}

/// The crest of a gauge record: (time, elevation) of the vertex of a least-squares parabola
/// through the samples around the highest one that lie above 80 % of it (robust to the
/// particle noise of a single sample), read on the record's running median
/// ([`running_median`], +-[`CREST_MEDIAN_HALF_WIDTH`]); the highest sample where no such
/// parabola opens down.
pub fn crest(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    crest_of(&running_median(samples, CREST_MEDIAN_HALF_WIDTH))
}

fn crest_of(samples: &[(f64, f64)]) -> Option<(f64, f64)> {
    let k = (0..samples.len()).max_by(|&a, &b| samples[a].1.total_cmp(&samples[b].1))?;
    let top = samples[k].1;
    if top <= 0.0 {
        return Some(samples[k]);
    }
    let level = 0.8 * top;
    let lo = (0..=k)
        .rev()
        .take_while(|&i| samples[i].1 >= level)
        .last()?;
    let hi = (k..samples.len())
        .take_while(|&i| samples[i].1 >= level)
        .last()?;
    if hi - lo < 2 {
        return Some(samples[k]);
    }
    // normal equations of y = c0 + c1 s + c2 s^2, s = (t - t_k)/tau scaled to [-1, 1]
    let t0 = samples[k].0;
    let tau = (samples[hi].0 - t0).max(t0 - samples[lo].0);
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for &(t, y) in &samples[lo..=hi] {
        let s = (t - t0) / tau;
        let b = [1.0, s, s * s];
        for a in 0..3 {
            for c in 0..3 {
                m[a][c] += b[a] * b[c];
            }
            r[a] += b[a] * y;
        }
    }
    let Some(inv) = crate::dim::invert::<3>(&m, m[0][0]) else {
        return Some(samples[k]);
    };
    let c: [f64; 3] = std::array::from_fn(|a| (0..3).map(|b| inv[a][b] * r[b]).sum());
    if c[2].is_nan() || c[2] >= 0.0 {
        return Some(samples[k]);
    }
    let s = -c[1] / (2.0 * c[2]);
    let (s_lo, s_hi) = ((samples[lo].0 - t0) / tau, (samples[hi].0 - t0) / tau);
    if !(s_lo..=s_hi).contains(&s) {
        return Some(samples[k]);
    }
    Some((t0 + s * tau, c[0] + c[1] * s + c[2] * s * s))
}

/// Duration of the crest's passage above half its height (s), from the crossings around the
/// crest interpolated linearly; None if the record does not fall below half on both sides.
/// Read on the record's running median, as the crest.
pub fn half_height_duration(samples: &[(f64, f64)]) -> Option<f64> {
    let samples = &running_median(samples, CREST_MEDIAN_HALF_WIDTH);
    let (_, top) = crest_of(samples)?;
    let k = (0..samples.len()).max_by(|&a, &b| samples[a].1.total_cmp(&samples[b].1))?;
    let half = 0.5 * top;
    let cross = |a: (f64, f64), b: (f64, f64)| a.0 + (half - a.1) * (b.0 - a.0) / (b.1 - a.1);
    let up = (1..=k).rev().find(|&i| samples[i - 1].1 < half)?;
    let down = (k..samples.len() - 1).find(|&i| samples[i + 1].1 < half)?;
    Some(cross(samples[down], samples[down + 1]) - cross(samples[up - 1], samples[up]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn water(l0: f64, depth: f64, shift: f64) -> Particles<2> {
        let mut p = Particles::<2>::default();
        let layers = (depth / l0).round() as usize;
        for i in 0..100 {
            for k in 0..layers {
                let x = (i as f64 + 0.5) * l0 + shift;
                p.push([x, (k as f64 + 0.5) * l0], Kind::Fluid, -1, [0.0; 2]);
            }
        }
        p
    }

    #[test]
    fn still_water_reads_zero_wherever_the_lattice_sits() {
        let l0 = 0.004;
        for shift in [0.0, 0.3 * l0, 0.77 * l0] {
            let p = water(l0, 0.112, shift);
            let mut g = WaveGauge::<2>::new("g", [0.2013, 0.0], 0.112, 2.1);
            let eta = g.column_height(&p, l0) - 0.112;
            assert!(eta.abs() < 1e-12, "shift {shift}: eta {eta}");
        }
    }

    #[test]
    fn crest_and_width_of_a_sampled_sech2() {
        let (h, k, t0) = (0.0343, 5.0, 1.2345);
        let samples: Vec<(f64, f64)> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.005;
                (t, h / (k * (t - t0)).cosh().powi(2))
            })
            .collect();
        let (t, y) = crest(&samples).unwrap();
        // the parabola through the top fifth of a sech^2 sits 0.3 % below its peak
        assert!((t - t0).abs() < 1e-4 && (y - h).abs() < 4e-3 * h, "{t} {y}");
        // particle noise of 5 % of H on every sample moves the crest much less
        let noisy: Vec<(f64, f64)> = samples
            .iter()
            .enumerate()
            .map(|(i, &(t, y))| (t, y + 0.05 * h * ((i * 7919 % 13) as f64 / 6.0 - 1.0)))
            .collect();
        let (tn, yn) = crest(&noisy).unwrap();
        assert!(
            (tn - t0).abs() < 5e-3 && (yn - h).abs() < 0.02 * h,
            "{tn} {yn}"
        );
        let w = half_height_duration(&samples).unwrap();
        let exact = 2.0 * 2f64.sqrt().acosh() / k;
        assert!((w - exact).abs() < 5e-3 * exact, "{w} vs {exact}");
    }

    /// A dropout of 18 ms at the crest (seen at l0 = 4 mm: a void in the column under the
    /// gauge cut 5.5 mm off the column for 9 samples of 2 ms) moves the crest by less than
    /// 1.5 % of H (measured 0.85 %); read on the raw record, the parabola sits 5 % low.
    #[test]
    fn a_short_dropout_at_the_crest_does_not_lower_it() {
        let (h, k, t0) = (0.0343, 4.2 * 1.2, 1.4801);
        let clean: Vec<(f64, f64)> = (0..1000)
            .map(|i| {
                let t = i as f64 * 0.002;
                (t, h / (k * (t - t0)).cosh().powi(2))
            })
            .collect();
        let mut dropped = clean.clone();
        for s in dropped.iter_mut().filter(|s| s.0 > 1.483 && s.0 < 1.501) {
            s.1 -= 0.0055;
        }
        let (_, y_clean) = crest(&clean).unwrap();
        let (_, y) = crest(&dropped).unwrap();
        assert!((y - y_clean).abs() < 0.015 * h, "{y} vs {y_clean}");
        assert!((y_clean - h).abs() < 5e-3 * h, "{y_clean} vs {h}");
        let raw = crest_of(&dropped).unwrap().1;
        assert!(raw < 0.97 * h, "the raw parabola is pulled down: {raw}");
        let (w0, w) = (
            half_height_duration(&clean).unwrap(),
            half_height_duration(&dropped).unwrap(),
        );
        assert!((w - w0).abs() < 0.01 * w0, "{w} vs {w0}");
    }

    #[test]
    fn a_droplet_above_the_gauge_is_not_the_surface() {
        let l0 = 0.004;
        let mut p = water(l0, 0.112, 0.0);
        let mut g = WaveGauge::<2>::new("g", [0.2, 0.0], 0.112, 2.1);
        let base = g.column_height(&p, l0);
        p.push([0.2, 0.112 + 3.0 * l0], Kind::Fluid, -1, [0.0; 2]);
        assert_eq!(g.column_height(&p, l0), base);
        // a particle just on top of the surface is water
        p.push([0.2, 0.112 + 0.5 * l0], Kind::Fluid, -1, [0.0; 2]);
        assert!(g.column_height(&p, l0) > base);
        // so is a layer riding 2 l0 above the top particles' centres (within the
        // number-density radius), and the droplet stays out
        let mut p = water(l0, 0.112, 0.0);
        for i in 0..100 {
            let x = (i as f64 + 0.5) * l0;
            p.push([x, 0.112 + 1.5 * l0], Kind::Fluid, -1, [0.0; 2]);
        }
        let lifted = g.column_height(&p, l0);
        assert!(
            (lifted - base - l0).abs() < 1e-12,
            "{lifted} vs {base} + l0"
        );
        p.push([0.2, 0.112 + 4.0 * l0], Kind::Fluid, -1, [0.0; 2]);
        assert_eq!(g.column_height(&p, l0), lifted);
    }
}
