//! The terminal console's workbench (key `b`): one signal against another as a braille XY
//! plot (the window in quarters, blue to red), a signal's spectrum with its peak, and the A/B
//! cursors with both values, the deltas and the statistics between them. The numbers are
//! `tvc_core::analysis`'s, as on the desktop console and the command line.
//!
//! Keys while it is open: Tab picks the slot (x, y, spectrum), Enter opens the signal picker
//! for it (type to search, ↑ ↓, Enter takes, Esc leaves), `(` and `)` put cursors A and B at
//! the charts' cursor (or their end while following), Esc closes the workbench.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis as ChartAxis, Block, Chart, Clear, Dataset, GraphType, Paragraph};
use tvc_core::analysis::signals::{self, Row, Signal};
use tvc_core::analysis::spectrum::{self, Spectrum};
use tvc_core::analysis::window;
use tvc_core::history::History;
use tvc_faces::Driven;

use super::App;

/// Which signal the picker sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Slot {
    /// The XY plot's horizontal signal.
    X,
    /// Its vertical signal.
    Y,
    /// The spectrum's signal.
    Spectrum,
}

impl Slot {
    fn next(self) -> Self {
        match self {
            Slot::X => Slot::Y,
            Slot::Y => Slot::Spectrum,
            Slot::Spectrum => Slot::X,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Slot::X => "x",
            Slot::Y => "y",
            Slot::Spectrum => "spectrum",
        }
    }
}

/// The workbench's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Bench {
    /// XY: horizontal.
    pub x: String,
    /// XY: vertical.
    pub y: String,
    /// The spectrum's signal.
    pub spectrum: String,
    /// The slot Enter picks for.
    pub slot: Slot,
    /// The picker, while open: its search text and the highlighted match.
    pub picking: Option<(String, usize)>,
    /// Cursor A, s.
    pub a: Option<f64>,
    /// Cursor B, s.
    pub b: Option<f64>,
}

impl Default for Bench {
    /// The flexseal's hysteresis and the tilt error's spectrum.
    fn default() -> Self {
        Self {
            x: "tilt_deg".into(),
            y: "tilt_t4_inlbf".into(),
            spectrum: "tilt_error_deg".into(),
            slot: Slot::X,
            picking: None,
            a: None,
            b: None,
        }
    }
}

/// What a key does in the workbench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BenchAction {
    /// Next slot.
    NextSlot,
    /// Open the picker for the slot.
    Pick,
    /// A character of the search.
    Type(char),
    /// Delete the search's last character.
    Backspace,
    /// Move the highlight.
    Move(i32),
    /// Take the highlighted signal.
    Take,
    /// Leave the picker, or the workbench.
    Close,
    /// Put cursor A (true) or B at the charts' cursor.
    Cursor(bool),
}

impl Bench {
    fn slot_mut(&mut self) -> &mut String {
        match self.slot {
            Slot::X => &mut self.x,
            Slot::Y => &mut self.y,
            Slot::Spectrum => &mut self.spectrum,
        }
    }

    /// The signals the picker offers for its search.
    #[must_use]
    pub fn matches(&self) -> Vec<&'static Signal> {
        self.picking.as_ref().map(|(q, _)| signals::search(q)).unwrap_or_default()
    }

    /// Apply a key; `cursor_at` is where `(` and `)` put a cursor. Returns false when the
    /// workbench closes.
    pub fn apply(&mut self, a: BenchAction, cursor_at: f64) -> bool {
        match (a, &mut self.picking) {
            (BenchAction::Type(c), Some((q, i))) => {
                q.push(c);
                *i = 0;
            }
            (BenchAction::Backspace, Some((q, i))) => {
                q.pop();
                *i = 0;
            }
            (BenchAction::Move(d), Some((q, i))) => {
                let n = signals::search(q).len();
                if n > 0 {
                    *i = (i64::try_from(*i).unwrap_or(0) + i64::from(d)).rem_euclid(n as i64) as usize;
                }
            }
            (BenchAction::Take, Some(_)) => {
                let picked = self.matches().into_iter().nth(self.picking.as_ref().map_or(0, |p| p.1));
                if let Some(s) = picked {
                    *self.slot_mut() = s.name.clone();
                }
                self.picking = None;
            }
            (BenchAction::Close, Some(_)) => self.picking = None,
            (BenchAction::Close, None) => return false,
            (BenchAction::NextSlot, None) => self.slot = self.slot.next(),
            (BenchAction::Pick, None) => self.picking = Some((String::new(), 0)),
            (BenchAction::Cursor(true), None) => self.a = Some(cursor_at),
            (BenchAction::Cursor(false), None) => self.b = Some(cursor_at),
            _ => {}
        }
        true
    }
}

const QUARTERS: [Color; 4] =
    [Color::Rgb(80, 140, 255), Color::Rgb(150, 120, 230), Color::Rgb(220, 100, 170), Color::Rgb(255, 80, 80)];

fn bounds(values: impl Iterator<Item = f64>) -> [f64; 2] {
    let (lo, hi) =
        values.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    if !lo.is_finite() {
        return [-1.0, 1.0];
    }
    let pad = ((hi - lo) * 0.05).max(1e-9 * hi.abs().max(1.0));
    [lo - pad, hi + pad]
}

fn num(v: f64) -> String {
    let a = v.abs();
    if a >= 1e4 {
        format!("{v:.0}")
    } else if a >= 100.0 {
        format!("{v:.1}")
    } else if a >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.4}")
    }
}

/// Draw the workbench over `area` (the charts'), from the rows of the charts' window.
pub fn draw<S: Driven>(app: &App<S>, bench: &Bench, f: &mut Frame, area: Rect) {
    f.render_widget(Clear, area);
    let h = app.session.history();
    let latest = h.latest().map_or(0.0, |r| r[0]);
    let (t0, t1) = app.charts.range(latest);
    let rows: Vec<Row> = h.recent_between(t0, t1).copied().collect();
    let ks = app.session.params().flexseal.spring_rate;
    let [plots, table] = Layout::vertical([Constraint::Min(8), Constraint::Length(7)]).areas(area);
    let [xy, spec] = Layout::horizontal([Constraint::Percentage(50), Constraint::Percentage(50)]).areas(plots);
    draw_xy(bench, &rows, ks, f, xy);
    draw_spectrum(bench, &rows, ks, f, spec);
    draw_cursors(h, bench, ks, f, table);
    draw_picker(bench, f, area);
}

/// The title style of a slot: the one the picker fills is lit.
fn focus(bench: &Bench, slot: Slot) -> Style {
    if bench.slot == slot { Style::new().yellow().bold() } else { Style::new() }
}

/// y against x over the window, in four quarters coloured from blue to red, with the loop's
/// area (per cycle: the energy a hysteresis loop dissipates).
fn draw_xy(bench: &Bench, rows: &[Row], ks: f64, f: &mut Frame, xy: Rect) {
    let focus = |slot| focus(bench, slot);
    // XY, in four quarters of the window.
    let (sx, sy) = (signals::find(&bench.x), signals::find(&bench.y));
    if let (Some(sx), Some(sy)) = (&sx, &sy) {
        let pts: Vec<(f64, f64)> = rows.iter().map(|r| (sx.value(r, ks), sy.value(r, ks))).collect();
        let curve: Vec<[f64; 2]> = pts.iter().map(|p| [p.0, p.1]).collect();
        let (over_window, per_cycle) = (window::loop_area(&curve), window::loop_area_per_cycle(&curve));
        let n = pts.len().max(1);
        let quarters: Vec<&[(f64, f64)]> =
            (0..4).map(|k| &pts[(k * n / 4).min(pts.len())..((k + 1) * n / 4).min(pts.len())]).collect();
        let datasets: Vec<Dataset> = quarters
            .iter()
            .zip(QUARTERS)
            .map(|(q, c)| {
                Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(Style::new().fg(c)).data(q)
            })
            .collect();
        let bx = bounds(pts.iter().map(|p| p.0));
        let by = bounds(pts.iter().map(|p| p.1));
        // The longest title and footing that fit the pane's border (units and the colour
        // key go first); the area per cycle is the energy a hysteresis loop dissipates.
        let room = usize::from(xy.width.saturating_sub(2));
        let long = format!(" XY y {} against x {} ", sy.label(), sx.label()).chars().count() <= room;
        let (y_name, x_name) = if long { (sy.label(), sx.label()) } else { (sy.name.clone(), sx.name.clone()) };
        let title = Line::from(vec![
            Span::raw(if long { " XY " } else { " " }),
            Span::styled(format!("y {y_name}"), focus(Slot::Y)),
            Span::raw(if long { " against " } else { " · " }),
            Span::styled(format!("x {x_name}"), focus(Slot::X)),
            Span::raw(" "),
        ]);
        let unit = format!("{}·{}", sy.unit, sx.unit);
        let footing = match per_cycle {
            Some((a, n)) => [
                format!(
                    " time: blue → red · area per cycle {} {unit} ({n} cycle{}) · window {} ",
                    num(a.abs()),
                    if n == 1 { "" } else { "s" },
                    num(over_window.abs())
                ),
                format!(" area per cycle {} {unit} ({n}) ", num(a.abs())),
                format!(" area/cycle {} {unit} ", num(a.abs())),
            ],
            None => [
                format!(" time: blue → red · area over the window {} {unit} (no whole cycle) ", num(over_window.abs())),
                format!(" window area {} {unit} (no whole cycle) ", num(over_window.abs())),
                format!(" window area {} {unit} ", num(over_window.abs())),
            ],
        };
        let footing = footing.iter().find(|f| f.chars().count() <= room).unwrap_or(&footing[2]).clone();
        let chart = Chart::new(datasets)
            .block(Block::bordered().title(title).title_bottom(Line::from(footing)))
            .x_axis(ChartAxis::default().bounds(bx).labels([num(bx[0]), num(bx[1])]).style(Style::new().gray()))
            .y_axis(ChartAxis::default().bounds(by).labels([num(by[0]), num(by[1])]).style(Style::new().gray()))
            .legend_position(None);
        f.render_widget(chart, xy);
    }
}

/// The amplitude spectrum of a signal over the window, with its peak.
fn draw_spectrum(bench: &Bench, rows: &[Row], ks: f64, f: &mut Frame, spec: Rect) {
    let focus = |slot| focus(bench, slot);
    // The spectrum.
    if let Some(s) = signals::find(&bench.spectrum) {
        let values: Vec<f64> = rows.iter().map(|r| s.value(r, ks)).collect();
        let dt = if rows.len() > 1 { (rows[rows.len() - 1][0] - rows[0][0]) / (rows.len() - 1) as f64 } else { 0.0 };
        let title =
            Line::from(vec![Span::raw(" spectrum "), Span::styled(s.label(), focus(Slot::Spectrum)), Span::raw(" ")]);
        match spectrum::spectrum(&values, dt) {
            Some(sp) => {
                let shown = sp.frequency.last().copied().unwrap_or(1.0).min(40.0);
                let pts: Vec<(f64, f64)> = sp
                    .frequency
                    .iter()
                    .zip(&sp.amplitude)
                    .filter(|(f, _)| **f <= shown)
                    .map(|(f, a)| (*f, *a))
                    .collect();
                let peak = sp.peak().map_or_else(String::new, |p| {
                    format!(
                        " peak {:.3} Hz: {} {} ({:.1} dB) ",
                        p.frequency,
                        num(p.amplitude),
                        s.unit,
                        Spectrum::db(p.amplitude)
                    )
                });
                let top = pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-12) * 1.05;
                let data = [Dataset::default()
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().cyan())
                    .data(&pts)];
                let chart = Chart::new(data.to_vec())
                    .block(Block::bordered().title(title).title_bottom(Line::from(peak)))
                    .x_axis(
                        ChartAxis::default()
                            .bounds([0.0, shown])
                            .labels(["0".to_string(), format!("{shown:.0} Hz")])
                            .style(Style::new().gray()),
                    )
                    .y_axis(
                        ChartAxis::default()
                            .bounds([0.0, top])
                            .labels(["0".to_string(), num(top)])
                            .style(Style::new().gray()),
                    )
                    .legend_position(None);
                f.render_widget(chart, spec);
            }
            None => f.render_widget(
                Paragraph::new("too few samples in the window").block(Block::bordered().title(title)),
                spec,
            ),
        }
    }
}

/// The A and B cursors, and each signal's figures between them.
fn draw_cursors(h: &History, bench: &Bench, ks: f64, f: &mut Frame, table: Rect) {
    // The cursors.
    let mut lines = vec![Line::from(match (bench.a, bench.b) {
        (Some(a), Some(b)) => format!("A {a:.3} s  B {b:.3} s  Δt {:.4} s", b - a),
        _ => "( and ) put cursors A and B at the charts' cursor (p pauses, ← → moves it)".to_string(),
    })];
    if let (Some(a), Some(b)) = (bench.a, bench.b) {
        lines.push(
            Line::from(format!(
                "{:<17}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}",
                "signal", "A", "B", "Δ", "slope/s", "mean", "RMS", "min", "max"
            ))
            .bold(),
        );
        // A row either side, so that a cursor between two rows reads between them.
        let all: Vec<Row> = h.recent_between(a.min(b) - 0.01, a.max(b) + 0.01).copied().collect();
        for name in [&bench.x, &bench.y, &bench.spectrum] {
            let Some(s) = signals::find(name) else { continue };
            let trace: Vec<[f64; 2]> = all.iter().map(|r| [r[0], s.value(r, ks)]).collect();
            if let Some(v) = window::between(&trace, a, b) {
                lines.push(Line::from(format!(
                    "{:<17}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}{:>10}",
                    s.name,
                    num(v.a),
                    num(v.b),
                    num(v.dv),
                    num(v.slope),
                    num(v.mean),
                    num(v.rms),
                    num(v.min),
                    num(v.max)
                )));
            }
        }
    }
    let hint = format!(" workbench · Tab slot ({}) · Enter pick · ( ) cursors A B · Esc close ", bench.slot.name());
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(" cursors ").title_bottom(hint)), table);
}

/// The signal picker over the workbench, while a slot is being filled.
fn draw_picker(bench: &Bench, f: &mut Frame, area: Rect) {
    if let Some((q, i)) = &bench.picking {
        let found = signals::search(q);
        let height = u16::try_from(found.len().min(14) + 3).unwrap_or(17).min(area.height);
        let width = 52.min(area.width);
        let popup = Rect { x: area.x + (area.width - width) / 2, y: area.y + 1, width, height };
        f.render_widget(Clear, popup);
        let skip = i.saturating_sub(13);
        let mut lines = vec![Line::from(format!("search: {q}▏")).yellow()];
        lines.extend(found.iter().enumerate().skip(skip).take(14).map(|(k, s)| {
            let text = format!("{} ({})", s.name, s.unit);
            if k == *i { Line::from(text).reversed() } else { Line::from(text) }
        }));
        let title = format!(" pick the {} signal: {} found ", bench.slot.name(), found.len());
        f.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), popup);
    }
}
