//! Plots of a run (plotters, PNG), drawn with the DejaVu Sans font shipped in `assets/fonts`
//! (no system fonts): gauge elevation against the solitary-wave theory.

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};
use std::path::Path;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register() {
    REGISTER.call_once(|| {
        // the font is compiled in and valid; a failure here would be a build defect
        let _ = register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One panel of a time-series plot: measured points and an optional theory curve.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    pub title: String,
    pub y_label: String,
    pub measured: Vec<(f64, f64)>,
    pub theory: Vec<(f64, f64)>,
    pub theory_label: String,
}

/// Stacked panels sharing the time axis, written to `path` as PNG.
pub fn time_series(path: &Path, panels: &[Panel]) -> Result<(), String> {
    register();
    if panels.is_empty() {
        return Ok(());
    }
    let height = 320 * panels.len() as u32;
    let root = BitMapBackend::new(path, (1000, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((panels.len(), 1));
    for (area, panel) in areas.iter().zip(panels) {
        let all = || panel.measured.iter().chain(&panel.theory);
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
            .x_desc("time (s)")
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
        let blue = RGBColor(20, 90, 200);
        chart
            .draw_series(LineSeries::new(
                panel.measured.iter().copied(),
                blue.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label("mps")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2))
            });
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}
