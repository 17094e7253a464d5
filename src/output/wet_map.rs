//! Top-view images of a body's wet/dry top face (case 5): one PNG per output time during the
//! impact and an animated GIF of them (`gif` crate), drawn with plotters and the shipped font.

use super::plot::register;
use crate::probes::{WetFrame, WetMaps};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const WIDTH: u32 = 1000;
/// Delay between the GIF's frames (1/100 s).
const GIF_DELAY: u16 = 40;

/// Pixel height of the image of a face `face` = [x0, x1, y0, y1] drawn `WIDTH` wide.
fn height(face: &[f64; 4]) -> u32 {
    let (w, h) = (face[1] - face[0], face[3] - face[2]);
    let plot_w = (WIDTH - 110) as f64;
    ((plot_w * h / w.max(1e-9)).round() as u32).clamp(120, 900) + 150
}

/// The frames "during the impact": from one output time before the top is first wet to one
/// after it is last wet (none if it never is).
pub fn impact_frames(maps: &WetMaps) -> &[WetFrame] {
    let wet = |f: &WetFrame| f.wet.iter().any(|&w| w);
    let (Some(first), Some(last)) = (
        maps.frames.iter().position(wet),
        maps.frames.iter().rposition(wet),
    ) else {
        return &[];
    };
    let lo = first.saturating_sub(1);
    let hi = (last + 2).min(maps.frames.len());
    &maps.frames[lo..hi]
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    maps: &WetMaps,
    frame: &WetFrame,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let [x0, x1, y0, y1] = maps.face;
    let f = frame.fractions;
    let caption = format!(
        "top of `{}`, seen from above: t = {:.3} s; wet: top {:.0} %, strips y0 {:.0} % / centre {:.0} % / y1 {:.0} %",
        maps.body_name,
        frame.time,
        100.0 * f[0],
        100.0 * f[1],
        100.0 * f[2],
        100.0 * f[3]
    );
    let pad = 0.5 * maps.l0;
    let mut chart = ChartBuilder::on(root)
        .caption(caption, ("sans-serif", 17))
        .margin(14)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d((x0 - pad)..(x1 + pad), (y0 - pad)..(y1 + pad))
        .map_err(e)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m), wave from the left")
        .y_desc("y (m)")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(e)?;
    let h = 0.5 * maps.l0;
    let wet = RGBColor(30, 100, 210);
    let dry = RGBColor(225, 215, 190);
    chart
        .draw_series(maps.cells.iter().zip(&frame.wet).map(|(c, &w)| {
            let colour = if w { wet } else { dry };
            Rectangle::new(
                [
                    (c[0] - 0.95 * h, c[1] - 0.95 * h),
                    (c[0] + 0.95 * h, c[1] + 0.95 * h),
                ],
                colour.filled(),
            )
        }))
        .map_err(e)?;
    // the strip boundaries
    let grey = RGBColor(80, 80, 80);
    chart
        .draw_series(
            maps.strips
                .iter()
                .map(|&y| PathElement::new(vec![(x0, y), (x1, y)], grey.stroke_width(2))),
        )
        .map_err(e)?;
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x0, y0), (x1, y1)],
            BLACK.stroke_width(2),
        )))
        .map_err(e)?;
    root.present().map_err(e)
}

/// One top view per frame as `<stem>_<t>.png` in `dir`, and all of them as `<stem>.gif`.
/// Returns the files written.
pub fn write_wet_maps(
    dir: &Path,
    stem: &str,
    maps: &WetMaps,
    frames: &[WetFrame],
) -> Result<Vec<String>, String> {
    register();
    if frames.is_empty() || maps.cells.is_empty() {
        return Ok(vec![]);
    }
    let (w, h) = (WIDTH, height(&maps.face));
    let mut written = vec![];
    let gif_path = dir.join(format!("{stem}.gif"));
    let file = std::fs::File::create(&gif_path).map_err(|e| e.to_string())?;
    let mut gif = gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &[])
        .map_err(|e| e.to_string())?;
    gif.set_repeat(gif::Repeat::Infinite)
        .map_err(|e| e.to_string())?;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    for frame in frames {
        let name = format!("{stem}_{:.3}.png", frame.time);
        let path = dir.join(&name);
        draw(
            &BitMapBackend::new(&path, (w, h)).into_drawing_area(),
            maps,
            frame,
        )?;
        written.push(name);
        draw(
            &BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
            maps,
            frame,
        )?;
        let mut g = gif::Frame::from_rgb_speed(w as u16, h as u16, &buf, 10);
        g.delay = GIF_DELAY;
        gif.write_frame(&g).map_err(|e| e.to_string())?;
    }
    gif.into_inner()
        .map_err(|e| e.to_string())?
        .into_inner()
        .map_err(|e| e.to_string())?;
    written.push(format!("{stem}.gif"));
    Ok(written)
}
