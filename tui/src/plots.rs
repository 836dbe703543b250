//! SVG plots with plotters: Bode plots, step responses, frequency responses.

use std::path::Path;

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use tvc_core::linear::frequency::BodePoint;

const COLORS: [RGBColor; 5] = [BLUE, RED, RGBColor(0, 140, 0), RGBColor(200, 120, 0), MAGENTA];

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("plot: {e}")
}

/// The data's range with `pad` on each side plus 5 % of the span, so nothing is drawn on the
/// frame (a flexseal loop in the millions of in·lbf gets room too).
fn range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let pad = pad + 0.05 * (hi - lo);
    if lo.is_finite() { (lo - pad, hi + pad) } else { (-1.0, 1.0) }
}

/// A tick label: `1000`, `2.5`, `0.05`, and `1.2e6` for big numbers.
fn tick(v: &f64) -> String {
    let a = v.abs();
    if a >= 1e4 {
        format!("{v:.1e}")
    } else if a >= 10.0 || a == 0.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.1}")
    } else {
        tvc_core::diag::short(*v)
    }
}

/// Decades and their 2 and 5 between `f0` and `f1`: one tick each, none twice.
fn log_ticks(f0: f64, f1: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut decade = 10f64.powf(f0.log10().floor());
    while decade <= f1 {
        for m in [1.0, 2.0, 5.0] {
            let v = decade * m;
            if v >= f0 * (1.0 - 1e-9) && v <= f1 * (1.0 + 1e-9) {
                out.push(v);
            }
        }
        decade *= 10.0;
    }
    out
}

type Area<'b> = DrawingArea<SVGBackend<'b>, Shift>;
type LogFrequencyChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<WithKeyPoints<LogCoord<f64>>, RangedCoordf64>>;

/// A white SVG canvas of `size` px for `file`, with the workspace's font for its text.
fn canvas(file: &Path, size: (u32, u32)) -> Result<Area<'_>> {
    tvc_faces::debrief::register_font();
    let root = SVGBackend::new(file, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    Ok(root)
}

/// A value against log frequency on `area` (its decades and their 2 and 5 as ticks), framed
/// and labelled alike on every frequency plot.
fn log_frequency<'a, 'b>(
    area: &'a Area<'b>,
    caption: Option<&str>,
    x_label_px: u32,
    (f0, f1): (f64, f64),
    (v0, v1): (f64, f64),
    y_desc: &str,
) -> Result<LogFrequencyChart<'a, 'b>> {
    let mut builder = ChartBuilder::on(area);
    if let Some(title) = caption {
        builder.caption(title, ("sans-serif", 18));
    }
    let mut c = builder
        .margin(10)
        .margin_right(30)
        .x_label_area_size(x_label_px)
        .y_label_area_size(60)
        .build_cartesian_2d((f0..f1).log_scale().with_key_points(log_ticks(f0, f1)), v0..v1)
        .map_err(err)?;
    c.configure_mesh()
        .x_desc("frequency (Hz)")
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(err)?;
    Ok(c)
}

/// The legend box of a plot with several series, at `position`.
fn legend_box<'a, 'b: 'a, CT: CoordTranslate>(
    c: &mut ChartContext<'a, SVGBackend<'b>, CT>,
    position: SeriesLabelPosition,
) -> Result<()> {
    c.configure_series_labels()
        .position(position)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .draw()
        .map_err(err)
}

/// Magnitude and phase against log frequency, with the 0 dB and −180° lines.
///
/// # Errors
/// The file cannot be written.
pub fn bode(file: &Path, title: &str, pts: &[BodePoint]) -> Result<()> {
    let root = canvas(file, (900, 640))?;
    let root = root.titled(title, ("sans-serif", 18)).map_err(err)?;
    let (upper, lower) = root.split_vertically(300);
    let (f0, f1) = (pts.first().map_or(0.1, |p| p.hz), pts.last().map_or(1000.0, |p| p.hz));
    let (m0, m1) = range(pts.iter().map(|p| p.db), 5.0);
    let mut c = log_frequency(&upper, None, 30, (f0, f1), (m0, m1), "magnitude (dB)")?;
    c.draw_series(LineSeries::new(pts.iter().map(|p| (p.hz, p.db)), &BLUE)).map_err(err)?;
    c.draw_series(LineSeries::new([(f0, 0.0), (f1, 0.0)], BLACK.mix(0.5))).map_err(err)?;
    let (p0, p1) = range(pts.iter().map(|p| p.deg), 20.0);
    let mut c = log_frequency(&lower, None, 35, (f0, f1), (p0, p1), "phase (deg)")?;
    c.draw_series(LineSeries::new(pts.iter().map(|p| (p.hz, p.deg)), &RED)).map_err(err)?;
    for k in -3..=1 {
        let level = -180.0 + 360.0 * f64::from(k);
        if level > p0 && level < p1 {
            c.draw_series(LineSeries::new([(f0, level), (f1, level)], BLACK.mix(0.5))).map_err(err)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Several open loops' Bode plots on one picture (magnitude above, phase below), with a
/// legend: a healthy loop against its degraded self.
///
/// # Errors
/// The file cannot be written.
pub fn bodes(file: &Path, title: &str, series: &[(String, Vec<BodePoint>)]) -> Result<()> {
    let root = canvas(file, (900, 680))?;
    let root = root.titled(title, ("sans-serif", 18)).map_err(err)?;
    let (upper, lower) = root.split_vertically(320);
    let all = || series.iter().flat_map(|(_, p)| p.iter());
    let f0 = all().map(|p| p.hz).fold(f64::INFINITY, f64::min);
    let f1 = all().map(|p| p.hz).fold(0.0, f64::max);
    let (f0, f1) = if f0 < f1 { (f0, f1) } else { (0.1, 1000.0) };
    for (area, db) in [(&upper, true), (&lower, false)] {
        let value = |p: &BodePoint| if db { p.db } else { p.deg };
        let (v0, v1) = range(all().map(value), if db { 5.0 } else { 20.0 });
        let y_desc = if db { "magnitude (dB)" } else { "phase (deg)" };
        let mut c = log_frequency(area, None, 32, (f0, f1), (v0, v1), y_desc)?;
        for (i, (name, pts)) in series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            c.draw_series(LineSeries::new(pts.iter().map(|p| (p.hz, value(p))), color.stroke_width(2)))
                .map_err(err)?
                .label(name.as_str())
                .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], color));
        }
        let guides: Vec<f64> = if db { vec![0.0] } else { (-3..=1).map(|k| -180.0 + 360.0 * f64::from(k)).collect() };
        for g in guides.into_iter().filter(|g| *g > v0 && *g < v1) {
            c.draw_series(LineSeries::new([(f0, g), (f1, g)], BLACK.mix(0.5))).map_err(err)?;
        }
        legend_box(&mut c, SeriesLabelPosition::LowerLeft)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

fn lines(
    file: &Path,
    title: &str,
    series: &[(String, Vec<(f64, f64)>)],
    x: (&str, bool),
    y: &str,
    guide: Option<f64>,
    legend: SeriesLabelPosition,
) -> Result<()> {
    let root = canvas(file, (900, 520))?;
    // Time and frequency run edge to edge; only values get room.
    let (x0, x1) = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.0))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (x0, x1) = if x0 < x1 { (x0, x1) } else { (0.0, 1.0) };
    // An angle axis (the flexseal loops) gets room too: the loop's ends are on its edges.
    let (x0, x1) = if x.0.contains("angle") { (x0 - 0.04 * (x1 - x0), x1 + 0.04 * (x1 - x0)) } else { (x0, x1) };
    let (y0, y1) = range(series.iter().flat_map(|(_, p)| p.iter().map(|q| q.1)).chain(guide), 0.1);
    let mut builder = ChartBuilder::on(&root);
    builder.caption(title, ("sans-serif", 18)).margin(10).margin_right(30).x_label_area_size(35).y_label_area_size(70);
    macro_rules! draw {
        ($c:expr) => {{
            let mut c = $c;
            c.configure_mesh()
                .x_desc(x.0)
                .y_desc(y)
                .x_label_formatter(&tick)
                .y_label_formatter(&tick)
                .draw()
                .map_err(err)?;
            for (i, (name, pts)) in series.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                c.draw_series(LineSeries::new(pts.iter().copied(), &color))
                    .map_err(err)?
                    .label(name.as_str())
                    .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], color));
            }
            if let Some(g) = guide {
                c.draw_series(LineSeries::new([(x0, g), (x1, g)], BLACK.mix(0.4))).map_err(err)?;
            }
            legend_box(&mut c, legend.clone())?;
        }};
    }
    if x.1 {
        let x0 = x0.max(1e-3);
        draw!(
            builder.build_cartesian_2d((x0..x1).log_scale().with_key_points(log_ticks(x0, x1)), y0..y1).map_err(err)?
        );
    } else {
        draw!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(err)?);
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Normalized step responses against time, with the final-value line.
///
/// # Errors
/// The file cannot be written.
pub fn steps(file: &Path, title: &str, series: &[(String, Vec<(f64, f64)>)]) -> Result<()> {
    // Steps rise from the lower left and settle at 1: the lower right is free.
    lines(
        file,
        title,
        series,
        ("time after the step (s)", false),
        "angle / command",
        Some(1.0),
        SeriesLabelPosition::LowerRight,
    )
}

/// Flexseal torque against nozzle angle: hysteresis loops (Figs 2-11, 2-13).
///
/// # Errors
/// The file cannot be written.
pub fn flexseal_loops(file: &Path, title: &str, series: &[(String, Vec<(f64, f64)>)]) -> Result<()> {
    // The loops run from lower left to upper right: the upper left is free.
    lines(
        file,
        title,
        series,
        ("nozzle angle (deg)", false),
        "flexseal torque (in·lbf)",
        None,
        SeriesLabelPosition::UpperLeft,
    )
}

/// Closed-loop gain (dB) against log frequency, with the −3 dB line.
///
/// # Errors
/// The file cannot be written.
pub fn frequency_response(file: &Path, title: &str, series: &[(String, Vec<(f64, f64)>)]) -> Result<()> {
    // Gains start at 0 dB on the left and fall to the right: the lower left is free.
    lines(file, title, series, ("frequency (Hz)", true), "gain (dB)", Some(-3.0), SeriesLabelPosition::LowerLeft)
}

/// Histograms of one quantity, a panel per series, `bins` bins over each panel's range,
/// with the nominal value marked (infinite values, a margin without a crossover, are left
/// out).
///
/// # Errors
/// The file cannot be written.
pub fn histograms(
    file: &Path,
    title: &str,
    x_desc: &str,
    series: &[(String, Vec<f64>, f64)],
    bins: usize,
) -> Result<()> {
    let panels = series.len().max(1);
    let root = canvas(file, (900, 40 + 220 * panels as u32))?;
    let root = root.titled(title, ("sans-serif", 18)).map_err(err)?;
    for ((name, values, nominal), area) in series.iter().zip(root.split_evenly((panels, 1))) {
        // Each panel on its own range: the controllers' spreads differ by an order.
        let (lo, hi) = range(values.iter().copied().chain(std::iter::once(*nominal)), 0.0);
        let (lo, hi) = if hi - lo > 1e-9 { (lo, hi) } else { (lo - 0.5, hi + 0.5) };
        let width = (hi - lo) / bins as f64;
        let mut counts = vec![0u32; bins];
        for v in values.iter().filter(|v| v.is_finite() && (lo..=hi).contains(*v)) {
            counts[(((v - lo) / width) as usize).min(bins - 1)] += 1;
        }
        let top = f64::from(counts.iter().copied().max().unwrap_or(1).max(1)) * 1.15;
        let mut c = ChartBuilder::on(&area)
            .caption(name.as_str(), ("sans-serif", 15))
            .margin(8)
            .margin_right(30)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(err)?;
        // Labels fine enough for the panel's span, whole numbers of samples.
        let digits = if hi - lo >= 20.0 {
            0
        } else if hi - lo >= 2.0 {
            1
        } else {
            2
        };
        c.configure_mesh()
            .x_desc(x_desc)
            .y_desc("samples")
            .x_label_formatter(&|v| format!("{v:.digits$}"))
            .y_label_formatter(&|v| format!("{v:.0}"))
            .draw()
            .map_err(err)?;
        c.draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let x0 = lo + i as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, f64::from(n))], BLUE.mix(0.5).filled())
        }))
        .map_err(err)?;
        c.draw_series(LineSeries::new([(*nominal, 0.0), (*nominal, top)], RED.stroke_width(2)))
            .map_err(err)?
            .label("nominal")
            .legend(|(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], RED.stroke_width(2)));
        c.configure_series_labels().background_style(WHITE.mix(0.9)).border_style(BLACK).draw().map_err(err)?;
    }
    root.present().map_err(err)?;
    Ok(())
}

/// One controller's closed-loop magnitude over a dispersion, dB on a frequency grid.
pub struct Envelope {
    /// The controller.
    pub name: String,
    /// The nominal configuration's curve.
    pub nominal: Vec<f64>,
    /// The smallest sample at each frequency.
    pub low: Vec<f64>,
    /// The largest.
    pub high: Vec<f64>,
}

/// Closed-loop magnitude envelopes against log frequency: per series the nominal curve and
/// the band between the smallest and the largest sample, with the −3 dB line.
///
/// # Errors
/// The file cannot be written.
pub fn envelopes(file: &Path, title: &str, grid: &[f64], series: &[Envelope]) -> Result<()> {
    let root = canvas(file, (900, 560))?;
    let (f0, f1) = (grid.first().copied().unwrap_or(0.5), grid.last().copied().unwrap_or(100.0));
    let (y0, y1) = range(series.iter().flat_map(|e| e.nominal.iter().chain(&e.low).chain(&e.high).copied()), 1.0);
    let mut c = log_frequency(&root, Some(title), 35, (f0, f1), (y0, y1), "|θ/θcmd| (dB)")?;
    for (i, Envelope { name, nominal, low: lo, high: hi }) in series.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        let band: Vec<(f64, f64)> = grid
            .iter()
            .zip(hi)
            .map(|(f, v)| (*f, *v))
            .chain(grid.iter().zip(lo).rev().map(|(f, v)| (*f, *v)))
            .collect();
        c.draw_series(std::iter::once(Polygon::new(band, color.mix(0.18).filled()))).map_err(err)?;
        c.draw_series(LineSeries::new(grid.iter().zip(nominal).map(|(f, v)| (*f, *v)), color.stroke_width(2)))
            .map_err(err)?
            .label(name.as_str())
            .legend(move |(px, py)| PathElement::new(vec![(px, py), (px + 20, py)], color.stroke_width(2)));
    }
    c.draw_series(LineSeries::new([(f0, -3.0), (f1, -3.0)], BLACK.mix(0.4))).map_err(err)?;
    legend_box(&mut c, SeriesLabelPosition::LowerLeft)?;
    root.present().map_err(err)?;
    Ok(())
}
