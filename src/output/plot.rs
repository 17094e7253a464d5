//! Plots of a run (plotters, PNG), drawn with the DejaVu Sans font shipped in `assets/fonts`
//! (no system fonts): time series (gauge elevation against the solitary-wave theory, forces on a
//! body) and particle snapshots coloured by pressure.

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register() {
    REGISTER.call_once(|| {
        // the font is compiled in and valid; a failure here would be a build defect
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// A labelled curve of a panel: label, colour (r, g, b), points.
pub type Curve = (String, (u8, u8, u8), Vec<(f64, f64)>);

/// One panel of a time-series plot: measured points, an optional theory curve, further curves
/// and vertical marker lines.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub measured: Vec<(f64, f64)>,
    /// Legend of `measured` ("mps" when empty).
    pub measured_label: String,
    pub theory: Vec<(f64, f64)>,
    pub theory_label: String,
    /// Further curves, drawn behind `measured`: label, colour (r, g, b), points.
    pub others: Vec<Curve>,
    /// Times marked by dashed vertical lines (with their value as a label).
    pub markers: Vec<f64>,
    /// Label of the horizontal axis ("time (s)" when empty).
    pub x_label: String,
    /// Draw `measured` as points (a few values: a convergence study) instead of a line.
    pub measured_points: bool,
}

/// Stacked panels sharing the time axis, written to `path` as PNG (atomically).
pub fn time_series(path: &Path, panels: &[Panel]) -> Result<(), String> {
    if panels.is_empty() {
        return Ok(());
    }
    super::atomic::write_via(path, |tmp| draw_time_series(tmp, panels)).map_err(|e: PlotError| e.0)
}

/// A plot failure, worded.
struct PlotError(String);

impl From<std::io::Error> for PlotError {
    fn from(e: std::io::Error) -> Self {
        PlotError(e.to_string())
    }
}

impl From<String> for PlotError {
    fn from(e: String) -> Self {
        PlotError(e)
    }
}

fn draw_time_series(path: &Path, panels: &[Panel]) -> Result<(), PlotError> {
    register();
    let height = 320 * panels.len() as u32;
    let root = BitMapBackend::new(path, (1000, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let all = || {
            panel
                .measured
                .iter()
                .chain(&panel.theory)
                .chain(panel.others.iter().flat_map(|o| &o.2))
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let (t0, t1) = all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = all().fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        if !(t0.is_finite() && t1 > t0 && y0.is_finite() && y1.is_finite()) {
            continue;
        }
        let pad = 0.08 * (y1 - y0).max(1e-6);
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(t0..t1, (y0 - pad)..(y1 + pad))
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(if panel.x_label.is_empty() {
                "time (s)"
            } else {
                panel.x_label.as_str()
            })
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
        if !panel.theory.is_empty() {
            chart
                .draw_series(LineSeries::new(
                    panel.theory.iter().copied(),
                    BLACK.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(&panel.theory_label)
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2))
                });
        }
        for (label, (r, g, b), points) in &panel.others {
            let c = RGBColor(*r, *g, *b);
            chart
                .draw_series(LineSeries::new(
                    points.iter().copied().filter(|p| p.1.is_finite()),
                    c.stroke_width(1),
                ))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
        }
        let (ylo, yhi) = (y0 - pad, y1 + pad);
        for &tm in panel.markers.iter().filter(|&&tm| tm >= t0 && tm <= t1) {
            let grey = RGBColor(110, 110, 110);
            // dashed: short segments along the line
            let n = 40;
            let segs = (0..n).step_by(2).map(|k| {
                let a = ylo + (yhi - ylo) * k as f64 / n as f64;
                let b = ylo + (yhi - ylo) * (k + 1) as f64 / n as f64;
                PathElement::new(vec![(tm, a), (tm, b)], grey.stroke_width(1))
            });
            chart.draw_series(segs).map_err(|e| e.to_string())?;
            chart
                .draw_series(std::iter::once(Text::new(
                    format!("{tm}"),
                    (tm, yhi),
                    ("sans-serif", 13).into_font().color(&grey),
                )))
                .map_err(|e| e.to_string())?;
        }
        let blue = RGBColor(20, 90, 200);
        let label = if panel.measured_label.is_empty() {
            "mps"
        } else {
            panel.measured_label.as_str()
        };
        if panel.measured_points {
            chart
                .draw_series(
                    panel
                        .measured
                        .iter()
                        .filter(|p| p.1.is_finite())
                        .map(|&p| Circle::new(p, 3, blue.filled())),
                )
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| Circle::new((x + 10, y), 3, blue.filled()));
        } else {
            chart
                .draw_series(LineSeries::new(
                    panel.measured.iter().copied().filter(|p| p.1.is_finite()),
                    blue.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    Ok(root.present().map_err(|e| e.to_string())?)
}

/// What a particle snapshot shows: the x-z window (m), the particles (x, z, pressure, kind:
/// 0 fluid, 1 wall or dummy of the tank, 2 of another body) and the outlines of bodies.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    pub title: String,
    pub x: (f64, f64),
    pub z: (f64, f64),
    /// Particle size (m): each particle is a square of this side.
    pub size: f64,
    pub particles: Vec<(f64, f64, f64, u8)>,
    /// Rectangles (x0, z0, x1, z1) drawn as black outlines.
    pub outlines: Vec<(f64, f64, f64, f64)>,
}

/// Blue - cyan - green - yellow - red for s in [0, 1].
pub(crate) fn jet(s: f64) -> RGBColor {
    let s = s.clamp(0.0, 1.0);
    let f = |a: f64| (255.0 * (1.5 - (4.0 * s - a).abs()).clamp(0.0, 1.0)) as u8;
    RGBColor(f(3.0), f(2.0), f(1.0))
}

/// Particles coloured by pressure (fluid: 0 blue to the 99.5th percentile red; solids grey),
/// written to `path` as PNG (atomically), the window drawn to scale.
pub fn particle_snapshot(path: &Path, snap: &Snapshot) -> Result<(), String> {
    super::atomic::write_via(path, |tmp| draw_snapshot(tmp, snap)).map_err(|e: PlotError| e.0)
}

fn draw_snapshot(path: &Path, snap: &Snapshot) -> Result<(), PlotError> {
    register();
    let (w, h) = (snap.x.1 - snap.x.0, snap.z.1 - snap.z.0);
    if !(w > 0.0 && h > 0.0) {
        return Err(PlotError("empty snapshot window".into()));
    }
    let width = 1600u32;
    let plot_h = ((width - 90) as f64 * h / w).round().clamp(80.0, 1600.0) as u32;
    let root = BitMapBackend::new(path, (width, plot_h + 110)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut pf: Vec<f64> = snap
        .particles
        .iter()
        .filter(|p| p.3 == 0)
        .map(|p| p.2)
        .collect();
    pf.sort_by(f64::total_cmp);
    let pmax = pf
        .get(((pf.len() as f64 * 0.995) as usize).min(pf.len().saturating_sub(1)))
        .copied()
        .unwrap_or(0.0)
        .max(1e-9);
    let caption = format!("{}; pressure 0 (blue) to {pmax:.0} Pa (red)", snap.title);
    let mut chart = ChartBuilder::on(&root)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(snap.x.0..snap.x.1, snap.z.0..snap.z.1)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("z (m)")
        .label_style(("sans-serif", 14))
        .disable_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    // a little over half a spacing, so that a lattice shows no gaps between the squares
    let half = 0.6 * snap.size;
    let inside = |x: f64, z: f64| {
        x + half >= snap.x.0 && x - half <= snap.x.1 && z + half >= snap.z.0 && z - half <= snap.z.1
    };
    chart
        .draw_series(
            snap.particles
                .iter()
                .filter(|p| inside(p.0, p.1))
                .map(|&(x, z, pr, kind)| {
                    let c = match kind {
                        0 => jet(pr / pmax),
                        1 => RGBColor(170, 170, 170),
                        _ => RGBColor(90, 90, 90),
                    };
                    Rectangle::new([(x - half, z - half), (x + half, z + half)], c.filled())
                }),
        )
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            snap.outlines.iter().map(|&(x0, z0, x1, z1)| {
                Rectangle::new([(x0, z0), (x1, z1)], BLACK.stroke_width(2))
            }),
        )
        .map_err(|e| e.to_string())?;
    Ok(root.present().map_err(|e| e.to_string())?)
}
