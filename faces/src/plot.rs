//! A figure against a swept value, as a PNG: what `tvc sweep --plot` draws (one line per
//! figure, markers on the cases), with the debrief's font and PNG writer.

use std::path::Path;

use plotters::prelude::*;

/// The plot's size, pixels.
pub const PLOT_SIZE: (u32, u32) = (900, 520);

const COLOURS: [RGBColor; 4] =
    [RGBColor(20, 90, 200), RGBColor(200, 120, 0), RGBColor(30, 150, 60), RGBColor(190, 40, 40)];

/// Draw `series` (each a name and its (x, y) points) against `x_label` into `path`.
///
/// # Errors
/// The file cannot be written, or nothing to draw.
pub fn xy_png(path: &Path, title: &str, x_label: &str, series: &[(String, Vec<(f64, f64)>)]) -> std::io::Result<()> {
    crate::debrief::register_font();
    let points = series.iter().flat_map(|(_, s)| s.iter().copied()).filter(|(x, y)| x.is_finite() && y.is_finite());
    let (x0, x1, y0, y1) = points
        .fold((f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY), |a, (x, y)| {
            (a.0.min(x), a.1.max(x), a.2.min(y), a.3.max(y))
        });
    if !x0.is_finite() {
        return Err(std::io::Error::other(format!("{}: no finite point to draw", path.display())));
    }
    let pad = |lo: f64, hi: f64| {
        let p = ((hi - lo) * 0.06).max(1e-9 + 1e-3 * hi.abs().max(lo.abs()));
        (lo - p, hi + p)
    };
    let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    draw(&mut buf, title, x_label, series, (x0..x1, y0..y1))
        .map_err(|e| std::io::Error::other(format!("drawing {}: {e}", path.display())))?;
    crate::debrief::write_rgb_png(path, PLOT_SIZE, &buf)
}

type Ranges = (std::ops::Range<f64>, std::ops::Range<f64>);

fn draw(
    buf: &mut [u8],
    title: &str,
    x_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
    (xs, ys): Ranges,
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, PLOT_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(xs, ys)?;
    chart.configure_mesh().x_desc(x_label).label_style(("sans-serif", 14)).draw()?;
    for (k, (name, s)) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        chart
            .draw_series(LineSeries::new(s.iter().copied(), c.stroke_width(2)))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
        chart.draw_series(s.iter().map(|p| Circle::new(*p, 3, c.filled())))?;
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()?;
    root.present()?;
    Ok(())
}

/// The colours of severities 1 to 4 (none, minor, major, loss of control).
const SEVERITY: [RGBColor; 4] = {
    let c = crate::campaign::SEVERITY_RGB;
    [
        RGBColor(c[0].0, c[0].1, c[0].2),
        RGBColor(c[1].0, c[1].1, c[1].2),
        RGBColor(c[2].0, c[2].1, c[2].2),
        RGBColor(c[3].0, c[3].1, c[3].2),
    ]
};

/// A campaign's heatmap: a row per failure mode, a column per time, each cell coloured by
/// its severity (1 to 4; 0 for a case not run), into `path`.
///
/// # Errors
/// The file cannot be written, or nothing to draw.
pub fn heatmap_png(
    path: &Path,
    title: &str,
    rows: &[String],
    cols: &[String],
    cells: &[Vec<u8>],
) -> std::io::Result<()> {
    crate::debrief::register_font();
    if rows.is_empty() || cols.is_empty() {
        return Err(std::io::Error::other(format!("{}: no case to draw", path.display())));
    }
    let label_w = 12 + 8 * rows.iter().map(|r| r.chars().count()).max().unwrap_or(0) as u32;
    // Wide enough for the longest time's label (8 px a character at 14 px), so none overlap.
    let longest = cols.iter().map(|c| c.chars().count()).max().unwrap_or(0) as u32;
    let cell = ((8 * longest + 8).max(34), 22u32);
    let size = (label_w + cell.0 * cols.len() as u32 + 180, 70 + cell.1 * rows.len() as u32 + 40);
    let mut buf = vec![255u8; (size.0 * size.1 * 3) as usize];
    draw_heatmap(&mut buf, size, title, (label_w, cell), rows, cols, cells)
        .map_err(|e| std::io::Error::other(format!("drawing {}: {e}", path.display())))?;
    crate::debrief::write_rgb_png(path, size, &buf)
}

fn draw_heatmap(
    buf: &mut [u8],
    size: (u32, u32),
    title: &str,
    (label_w, cell): (u32, (u32, u32)),
    rows: &[String],
    cols: &[String],
    cells: &[Vec<u8>],
) -> Result<(), Box<dyn std::error::Error>> {
    let root = BitMapBackend::with_buffer(buf, size).into_drawing_area();
    root.fill(&WHITE)?;
    let font = ("sans-serif", 14).into_font();
    root.draw(&Text::new(title.to_string(), (12, 10), ("sans-serif", 18).into_font()))?;
    let top = 60i32;
    for (j, c) in cols.iter().enumerate() {
        let x = label_w as i32 + j as i32 * cell.0 as i32;
        root.draw(&Text::new(c.clone(), (x + 2, top - 18), font.clone()))?;
    }
    for (i, r) in rows.iter().enumerate() {
        let y = top + i as i32 * cell.1 as i32;
        root.draw(&Text::new(r.clone(), (8, y + 4), font.clone()))?;
        for (j, s) in cells[i].iter().enumerate() {
            let x = label_w as i32 + j as i32 * cell.0 as i32;
            let colour = match s {
                1..=4 => SEVERITY[usize::from(*s) - 1].filled(),
                _ => RGBColor(220, 220, 220).filled(),
            };
            root.draw(&Rectangle::new([(x, y), (x + cell.0 as i32 - 2, y + cell.1 as i32 - 2)], colour))?;
        }
    }
    let lx = label_w as i32 + cols.len() as i32 * cell.0 as i32 + 16;
    for (k, word) in ["none", "minor", "major", "loss of control"].iter().enumerate() {
        let y = top + k as i32 * 22;
        root.draw(&Rectangle::new([(lx, y), (lx + 16, y + 16)], SEVERITY[k].filled()))?;
        root.draw(&Text::new(format!("{} {word}", k + 1), (lx + 22, y + 2), font.clone()))?;
    }
    root.draw(&Text::new(
        "time of the fault, s →".to_string(),
        (label_w as i32, top + rows.len() as i32 * cell.1 as i32 + 8),
        font,
    ))?;
    root.present()?;
    Ok(())
}
