//! A simple orthographic particle renderer to PNG (plotters, the shipped font): particles as
//! discs of their size, drawn far to near (painter's algorithm), for the side and oblique views
//! of a 3D run (the paper's Fig. 7). ParaView remains the tool for anything more.

use super::plot::register;
use plotters::prelude::*;
use std::path::Path;

/// A camera looking along a direction given by its azimuth (degrees from +x towards +y, in the
/// horizontal plane) and its elevation (degrees below the horizontal).
#[derive(Debug, Clone, Copy)]
pub struct View {
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl View {
    /// From the side (y < 0), looking along +y: x to the right, z up.
    pub const SIDE: View = View {
        azimuth_deg: 90.0,
        elevation_deg: 0.0,
    };
    /// From upstream, the y = 0 side and above.
    pub const OBLIQUE: View = View {
        azimuth_deg: 50.0,
        elevation_deg: 35.0,
    };

    /// Viewing direction, screen right and screen up (unit vectors).
    pub fn axes(&self) -> [[f64; 3]; 3] {
        let (a, e) = (
            self.azimuth_deg.to_radians(),
            self.elevation_deg.to_radians(),
        );
        let d = [e.cos() * a.cos(), e.cos() * a.sin(), -e.sin()];
        // right = d x up, normalised; up' = right x d
        let r = [d[1], -d[0], 0.0];
        let rn = (r[0] * r[0] + r[1] * r[1]).sqrt().max(1e-12);
        let r = [r[0] / rn, r[1] / rn, 0.0];
        let u = [
            r[1] * d[2] - r[2] * d[1],
            r[2] * d[0] - r[0] * d[2],
            r[0] * d[1] - r[1] * d[0],
        ];
        [d, r, u]
    }
}

/// What to draw: particles (x, y, z) with their colour, all of one size (m).
#[derive(Debug, Clone, Default)]
pub struct Scene {
    pub title: String,
    /// A second line under the title (the colour scale).
    pub legend: String,
    pub size: f64,
    pub particles: Vec<([f64; 3], RGBColor)>,
}

fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Render `scene` seen along `view` to `path`, `width` pixels wide (height to scale).
pub fn render(path: &Path, scene: &Scene, view: View, width: u32) -> Result<(), String> {
    register();
    if scene.particles.is_empty() {
        return Err("nothing to render".into());
    }
    let [d, r, u] = view.axes();
    let mut pts: Vec<(f64, f64, f64, RGBColor)> = scene
        .particles
        .iter()
        .map(|(p, c)| (dot(p, &r), dot(p, &u), dot(p, &d), *c))
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in &pts {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    let pad = scene.size;
    let (x0, x1, y0, y1) = (x0 - pad, x1 + pad, y0 - pad, y1 + pad);
    let margin = 20.0;
    let top = 70.0;
    let scale = (width as f64 - 2.0 * margin) / (x1 - x0).max(1e-9);
    let height = ((y1 - y0) * scale + top + margin).clamp(100.0, 4000.0) as u32;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    let e = |e: DrawingAreaErrorKind<_>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    // far to near
    pts.sort_by(|a, b| b.2.total_cmp(&a.2));
    let radius = ((0.6 * scene.size * scale).round() as i32).max(1);
    for &(sx, sy, _, c) in &pts {
        let px = (margin + (sx - x0) * scale).round() as i32;
        let py = (top + (y1 - sy) * scale).round() as i32;
        root.draw(&Circle::new((px, py), radius, c.filled()))
            .map_err(e)?;
    }
    root.draw(&Text::new(
        scene.title.clone(),
        (margin as i32, 10),
        ("sans-serif", 20),
    ))
    .map_err(e)?;
    root.draw(&Text::new(
        scene.legend.clone(),
        (margin as i32, 38),
        ("sans-serif", 15),
    ))
    .map_err(e)?;
    root.present().map_err(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_have_orthonormal_axes() {
        for v in [View::SIDE, View::OBLIQUE] {
            let [d, r, u] = v.axes();
            for (a, b) in [(&d, &r), (&d, &u), (&r, &u)] {
                assert!(dot(a, b).abs() < 1e-12);
            }
            for a in [&d, &r, &u] {
                assert!((dot(a, a) - 1.0).abs() < 1e-12);
            }
            assert!(u[2] >= 0.0, "screen up points up");
        }
        // the side view: x to the right, z up
        let [_, r, u] = View::SIDE.axes();
        assert!(
            (r[0] - 1.0).abs() < 1e-12 && (u[2] - 1.0).abs() < 1e-12,
            "{r:?} {u:?}"
        );
    }
}
