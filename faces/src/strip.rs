//! The strip chart as plotters draws it into a PNG, for every picture of strips over time (the
//! debrief's charts, `tvc compare`'s overlay): one y range rule, one frame, one legend box, one
//! buffer-to-file path, so that the pictures look alike and a change to one changes all.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// What drawing a picture can fail with.
pub(crate) type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// A strip's chart: time against value, on a bitmap.
pub(crate) type StripChart<'a, 'b> = ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The extent of the finite values, or −1…1 when there is none (a strip with nothing in its
/// window is drawn empty, not failed).
pub(crate) fn extent(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if lo.is_finite() { (lo, hi) } else { (-1.0, 1.0) }
}

/// A y range padded by 8 % of its span, and by at least `floor` of its top's magnitude (or of
/// 1), so that a flat trace sits inside the frame rather than on its edge.
pub(crate) fn padded((lo, hi): (f64, f64), floor: f64) -> (f64, f64) {
    let pad = ((hi - lo) * 0.08).max(floor * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// The frame of one strip: its caption, the time axis described on the last strip only, light
/// grid lines, five value labels and twelve time labels.
pub(crate) fn frame<'a, 'b>(
    area: &'a DrawingArea<BitMapBackend<'b>, Shift>,
    (caption, caption_px): (&str, u32),
    y_label_px: u32,
    last: bool,
    (t0, t1): (f64, f64),
    (lo, hi): (f64, f64),
) -> Result<StripChart<'a, 'b>, Box<dyn std::error::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", caption_px))
        .margin(8)
        .margin_right(24)
        .x_label_area_size(if last { 34 } else { 18 })
        .y_label_area_size(y_label_px)
        .build_cartesian_2d(t0..t1, lo..hi)?;
    let mut mesh = chart.configure_mesh();
    mesh.light_line_style(RGBColor(235, 235, 235)).y_labels(5).x_labels(12);
    if last {
        mesh.x_desc("simulated time (s)");
    }
    mesh.draw()?;
    Ok(chart)
}

/// The strip's legend box at `position`.
pub(crate) fn legend<'a, 'b: 'a>(chart: &mut StripChart<'a, 'b>, position: SeriesLabelPosition) -> DrawResult {
    chart
        .configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(200, 200, 200))
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// A picture of `size` drawn by `draw` on a white RGB buffer (with the workspace's font), then
/// written to `path` as a PNG, whole or not at all; a drawing error names the file.
pub(crate) fn png(path: &Path, size: (u32, u32), draw: impl FnOnce(&mut [u8]) -> DrawResult) -> std::io::Result<()> {
    crate::debrief::register_font();
    let (w, h) = size;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw(&mut buf).map_err(|e| std::io::Error::other(format!("drawing {}: {e}", path.display())))?;
    crate::debrief::write_rgb_png(path, size, &buf)
}
