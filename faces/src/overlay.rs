//! Runs overlaid on strip charts, as a PNG: `tvc compare`'s picture of two recordings (the
//! first solid, the second dashed over it), drawn with the debrief's font and colours.

use std::path::Path;

use plotters::prelude::*;

/// One trace of a strip.
#[derive(Debug, Clone)]
pub struct Series {
    /// Its legend.
    pub label: String,
    /// (t, value) points.
    pub points: Vec<[f64; 2]>,
    /// Which run it is: 0 drawn solid, 1 dashed.
    pub run: usize,
}

/// One strip: a title and its traces.
#[derive(Debug, Clone)]
pub struct Strip {
    /// Its caption.
    pub title: String,
    /// Its traces.
    pub series: Vec<Series>,
}

/// Size of the picture, px: a strip 220 px high.
fn size(strips: usize) -> (u32, u32) {
    (1400, 80 + 220 * u32::try_from(strips.max(1)).unwrap_or(1))
}

const RUN_COLOURS: [RGBColor; 2] = [RGBColor(20, 90, 200), RGBColor(210, 60, 30)];

/// Draw the strips over `t0..t1` into a PNG at `path` (written whole or not at all).
///
/// # Errors
/// The picture cannot be drawn or written.
pub fn write_png(path: &Path, title: &str, strips: &[Strip], t0: f64, t1: f64) -> std::io::Result<()> {
    crate::debrief::register_font();
    let (w, h) = size(strips.len());
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw(&mut buf, (w, h), title, strips, t0, t1)
        .map_err(|e| std::io::Error::other(format!("drawing {}: {e}", path.display())))?;
    crate::debrief::write_rgb_png(path, (w, h), &buf)
}

fn draw(
    buf: &mut [u8],
    size: (u32, u32),
    title: &str,
    strips: &[Strip],
    t0: f64,
    t1: f64,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let last = strips.len().saturating_sub(1);
    for (k, (strip, area)) in strips.iter().zip(root.split_evenly((strips.len().max(1), 1))).enumerate() {
        let (mut lo, mut hi) = strip
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| p[0] >= t0 && p[0] <= t1).map(|p| p[1]))
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
        if !lo.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        let pad = ((hi - lo) * 0.08).max(1e-6 * hi.abs().max(1.0));
        let (lo, hi) = (lo - pad, hi + pad);
        let mut chart = ChartBuilder::on(&area)
            .caption(&strip.title, ("sans-serif", 17))
            .margin(8)
            .margin_right(24)
            .x_label_area_size(if k == last { 34 } else { 18 })
            .y_label_area_size(80)
            .build_cartesian_2d(t0..t1, lo..hi)?;
        let mut mesh = chart.configure_mesh();
        mesh.light_line_style(RGBColor(235, 235, 235)).y_labels(5).x_labels(12);
        if k == last {
            mesh.x_desc("simulated time (s)");
        }
        mesh.draw()?;
        for s in &strip.series {
            let colour = RUN_COLOURS[s.run.min(1)];
            let pts = s.points.iter().filter(|p| p[0] >= t0 && p[0] <= t1).map(|p| (p[0], p[1]));
            let drawn = if s.run == 0 {
                chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 7, 4, colour.stroke_width(2)))?
            };
            drawn
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 13))
            .draw()?;
    }
    root.present()?;
    Ok(())
}
