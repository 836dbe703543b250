//! Runs overlaid on strip charts, as a PNG: `tvc compare`'s picture of two recordings (the
//! first solid, the second dashed over it), drawn with the debrief's font and colours.

use std::path::Path;

use plotters::prelude::*;

use crate::strip::{self, DrawResult};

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
    let size = size(strips.len());
    strip::png(path, size, |buf| draw(buf, size, title, strips, t0, t1))
}

/// A trace's points over `t0..=t1`.
fn in_window(s: &Series, t0: f64, t1: f64) -> impl Iterator<Item = &[f64; 2]> + Clone {
    s.points.iter().filter(move |p| p[0] >= t0 && p[0] <= t1)
}

fn draw(buf: &mut [u8], size: (u32, u32), title: &str, strips: &[Strip], t0: f64, t1: f64) -> DrawResult {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let root = root.titled(title, ("sans-serif", 22))?;
    let last = strips.len().saturating_sub(1);
    for (k, (one, area)) in strips.iter().zip(root.split_evenly((strips.len().max(1), 1))).enumerate() {
        let range =
            strip::padded(strip::extent(one.series.iter().flat_map(|s| in_window(s, t0, t1)).map(|p| p[1])), 1e-6);
        let mut chart = strip::frame(&area, (&one.title, 17), 80, k == last, (t0, t1), range)?;
        for s in &one.series {
            let colour = RUN_COLOURS[s.run.min(1)];
            let pts = in_window(s, t0, t1).map(|p| (p[0], p[1]));
            let drawn = if s.run == 0 {
                chart.draw_series(LineSeries::new(pts, colour.stroke_width(2)))?
            } else {
                chart.draw_series(DashedLineSeries::new(pts, 7, 4, colour.stroke_width(2)))?
            };
            drawn
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
        strip::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
    }
    root.present()?;
    Ok(())
}
