//! The debrief written at the end of a lesson, beside its recording: a markdown page with
//! the criteria (pass or fail with the figure measured), the alarms with their time to
//! acknowledge, the key figures and the event log, and PNG strip charts with the events
//! marked on them, drawn from the session's chart history.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::prelude::*;

use tvc_core::Event;
use tvc_core::Session;
use tvc_core::Verdict;
use tvc_core::history::{Decimator, History};
use tvc_core::telemetry::column;

use crate::strip::{self, DrawResult};

/// Width and height of a strip-chart image, px.
pub const CHART_SIZE: (u32, u32) = (1200, 900);
/// Event-log lines written in full; a longer log is cut with a count.
pub const LOG_LINES: usize = 400;
/// Rows the marks' numbers are staggered over at the top of the first strip, so that marks
/// close in time do not overprint.
const MARK_ROWS: usize = 4;
/// The smallest y span of an angle strip, deg: a quiet trace is drawn at a readable scale,
/// never as a flat line filling the panel at ±0.001°.
const MIN_ANGLE_SPAN: f64 = 0.2;

pub use tvc_core::marks::{Mark, MarkKind};

/// The marks of a session: faults and operator actions from the applied events, alarm risings
/// (fault alarms are the fault's own mark already).
#[must_use]
pub fn marks(session: &Session) -> Vec<Mark> {
    session.marks_between(f64::NEG_INFINITY, f64::INFINITY)
}

/// Write the debrief of `session` into `dir`: `STEM-debrief.md`, `STEM-angles.png` and
/// `STEM-hydraulics.png`. Returns the markdown's path.
///
/// # Errors
/// A file cannot be written, or a chart cannot be drawn.
pub fn write(session: &Session, dir: &Path, stem: &str) -> std::io::Result<PathBuf> {
    prepare(session, dir, stem)()
}

/// The debrief of `session` as it stands now, to be drawn and written later: what it says
/// is taken now (cheap: the page's text, the chart histories, the marks); the drawing and
/// the files are the job's, which a server runs after letting go of the session's lock.
#[must_use]
pub fn prepare(session: &Session, dir: &Path, stem: &str) -> tvc_core::DebriefJob {
    let charts = [format!("{stem}-angles.png"), format!("{stem}-hydraulics.png")];
    let (t0, t1) = span(session);
    let marks = marks(session);
    let h = session.history().clone();
    // A lesson flown in pitch and yaw is charted in pitch and yaw; one on an actuator (a
    // tilt or rock test point) in tilt and rock.
    let vehicle = session.engine().applied_events().iter().any(|(_, e)| {
        matches!(e.inner(), Event::Command { channel: tvc_core::Channel::Pitch | tvc_core::Channel::Yaw, .. })
    });
    let [a, b] = if vehicle { ["pitch", "yaw"] } else { ["tilt", "rock"] };
    let limit = tvc_core::alarms::POSITION_ERROR_LIMIT;
    let angles = [
        Panel::angle(if vehicle { "pitch angle (deg)" } else { "tilt angle (deg)" }, a),
        Panel::angle(if vehicle { "yaw angle (deg)" } else { "rock angle (deg)" }, b),
        Panel::error([a, b]).with_limits(vec![(limit, "±0.23° position-error limit"), (-limit, "")]),
    ];
    let alarm = session.engine().params().supply.alarm_pressure;
    let hydraulics = [
        Panel::new("supply pressure (psi)", &[("tilt_ps_psi", "tilt"), ("rock_ps_psi", "rock")])
            .with_limits(vec![(alarm, "supply-low alarm")]),
        Panel::new("load pressure P1 − P2 (psi)", &[("tilt_dp_psi", "tilt"), ("rock_dp_psi", "rock")]),
        Panel::new("servovalve current (mA)", &[("tilt_ic_ma", "tilt"), ("rock_ic_ma", "rock")]),
    ];
    // Each attempt a rewind cut short, charted as it was when it was cut.
    let attempts: Vec<(String, std::sync::Arc<History>, Vec<Mark>, f64)> = session
        .attempts()
        .iter()
        .filter_map(|a| {
            Some((attempt_chart(stem, a.number), std::sync::Arc::clone(a.history.as_ref()?), attempt_marks(a), a.to))
        })
        .collect();
    let page = markdown(session, &charts);
    let dir = dir.to_path_buf();
    let stem = stem.to_string();
    Box::new(move || {
        std::fs::create_dir_all(&dir).map_err(|e| named(&dir, &e))?;
        chart_png(&dir.join(&charts[0]), &h, &angles, &marks, t0, t1)?;
        for (name, history, marks, to) in &attempts {
            chart_png(&dir.join(name), history, &angles, marks, history.start().unwrap_or(0.0), to.max(t0 + 1e-3))?;
        }
        chart_png(&dir.join(&charts[1]), &h, &hydraulics, &marks, t0, t1)?;
        let path = dir.join(format!("{stem}-debrief.md"));
        atomically(&path, |f| std::io::Write::write_all(f, page.as_bytes()))?;
        Ok(path)
    })
}

/// An I/O error that names the path it happened on.
fn named(path: &Path, e: &std::io::Error) -> std::io::Error {
    std::io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Write `path` whole or not at all: into a temporary name beside it, synced, then renamed
/// over it. A full disk or a failed write leaves no truncated file behind, and the error
/// names the path.
fn atomically(
    path: &Path,
    body: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    use std::io::Write as _;
    let name = path.file_name().map_or_else(|| "debrief".into(), |n| n.to_string_lossy().into_owned());
    let partial = path.with_file_name(format!(".{name}.partial-{}", std::process::id()));
    let result = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&partial)?);
        body(&mut f)?;
        f.flush()?;
        f.get_ref().sync_all()?;
        std::fs::rename(&partial, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result.map_err(|e| named(path, &e))
}

fn span(session: &Session) -> (f64, f64) {
    let h = session.history();
    let t0 = h.start().unwrap_or(0.0);
    let t1 = h.latest().map_or(t0 + 1.0, |r| r[0]);
    (t0, if t1 > t0 { t1 } else { t0 + 1.0 })
}

/// The debrief page; `charts` are the image files beside it.
#[must_use]
pub fn markdown(session: &Session, charts: &[String]) -> String {
    let mut s = String::new();
    heading(&mut s, session);
    grading(&mut s, session, charts);
    figures_and_alarms(&mut s, session);
    strip_charts(&mut s, session, charts);
    event_log(&mut s, session);
    s
}

/// The title and who, what and how long: the trainee (or a demonstration), the scenario, the
/// configuration and controllers, the grade.
fn heading(s: &mut String, session: &Session) {
    let e = session.engine();
    let info = session.scenario();
    let title = info.and_then(|i| i.lesson.as_ref()).map_or("session", |l| l.title.as_str());
    let _ = writeln!(s, "# Debrief: {title}\n");
    let demonstration = session.is_demonstration();
    if demonstration {
        let _ = writeln!(
            s,
            "- **demonstration**: the lesson played its own model answer; it grades no one{} · written {} (UTC)",
            session.trainee().map_or(String::new(), |t| format!(" (not {t})")),
            stamp()
        );
    } else {
        let _ = writeln!(
            s,
            "- trainee: **{}** · written {} (UTC) · console authority: {}",
            session.trainee().unwrap_or("not named (--trainee)"),
            stamp(),
            session.role()
        );
    }
    // What the console's board may show, and no more: a trainee's debrief has no
    // description (it may tell the schedule) and no line of what was armed.
    let schedule = session.sees_schedule();
    if let Some(i) = info {
        if schedule && !i.description.is_empty() {
            let _ = writeln!(s, "- scenario: **{}**, {}", i.name, i.description);
        } else {
            let _ = writeln!(s, "- scenario: **{}**", i.name);
        }
    }
    let _ = writeln!(
        s,
        "- configuration {}, controller {} at start, {} at the end; supply {}",
        e.params().name,
        e.initial_controller().name(),
        e.controller_kind().name(),
        e.supply().kind.name()
    );
    let _ = writeln!(s, "- simulated {:.3} s", e.time());
    if let Some(g) = session.grader() {
        let n = g.criteria().len();
        let passed = g.criteria().iter().filter(|c| c.verdict == Verdict::Passed).count();
        let (word, which) = match session.graded_attempt() {
            Some((true, which)) => ("PASSED", which),
            Some((false, which)) => ("FAILED", which),
            None => ("not finished", String::new()),
        };
        let what = if demonstration { "the model answer's grade, no one's" } else { "grade" };
        let _ = writeln!(s, "- {what}: **{word}** ({passed} of {n} criteria passed{which})");
    }
}

/// The lesson's objectives, its criteria with their verdicts, the flagged actions and the
/// attempts.
fn grading(s: &mut String, session: &Session, charts: &[String]) {
    let info = session.scenario();
    if let Some(l) = info.and_then(|i| i.lesson.as_ref())
        && !l.objectives.is_empty()
    {
        let _ = writeln!(s, "\n## Objectives\n");
        for o in &l.objectives {
            let _ = writeln!(s, "- {o}");
        }
    }
    if let Some(g) = session.grader() {
        let _ = writeln!(s, "\n## Criteria\n\n| criterion | result | measured |\n|---|---|---|");
        for c in g.criteria() {
            let _ = writeln!(s, "| {} | {} | {} |", c.goal, c.verdict.name(), cell(&c.measured));
        }
    }
    if let Some(g) = session.grader() {
        let _ = writeln!(s, "\n## Flagged actions\n");
        if g.flags().is_empty() {
            let _ = writeln!(s, "None: no blind acknowledgement, no guessing, no freeze, rate change or rewind.");
        }
        for f in g.flags() {
            let _ = writeln!(s, "- {}", f.summary());
        }
        if !session.attempts().is_empty() {
            attempts(s, session, charts);
        }
    }
}

/// The run's key figures and every alarm that rose, with its time to acknowledge.
fn figures_and_alarms(s: &mut String, session: &Session) {
    let e = session.engine();
    let stats = e.stats();
    let peak_error = peak_error(session.history());
    let _ = writeln!(s, "\n## Key figures\n\n| figure | value |\n|---|---|");
    if let Some(p) = peak_error {
        let _ = writeln!(s, "| peak position error | {p:.3}° |");
    }
    let _ = writeln!(s, "| peak nozzle rate | {:.2} deg/s |", stats.peak_rate_dps);
    let _ = writeln!(s, "| peak load pressure | {:.0} psi |", stats.peak_dp_psi);
    let _ = writeln!(s, "| lowest supply pressure | {:.0} psi |", stats.min_supply_psi);

    let alarms = e.alarms();
    let _ = writeln!(s, "\n## Alarms\n");
    if alarms.history().is_empty() {
        let _ = writeln!(s, "No alarm rose.");
    } else {
        let _ = writeln!(
            s,
            "| alarm | raised (s) | acknowledged (s) | time to acknowledge (s) | cleared (s) |\n|---|---|---|---|---|"
        );
        for r in alarms.history() {
            let ack = r.acknowledged.map_or("—".to_string(), |a| format!("{a:.3}"));
            let took = r.acknowledged.map_or("not acknowledged".to_string(), |a| format!("{:.2}", a - r.raised));
            let cleared = r.cleared.map_or("active".to_string(), |c| format!("{c:.3}"));
            let _ = writeln!(s, "| {} | {:.3} | {ack} | {took} | {cleared} |", r.kind, r.raised);
        }
        if alarms.dropped() > 0 {
            let _ = writeln!(s, "\n{} earlier risings not kept.", alarms.dropped());
        }
    }
}

/// The strip charts and the table of the marks numbered on them.
fn strip_charts(s: &mut String, session: &Session, charts: &[String]) {
    let demonstration = session.is_demonstration();
    if !charts.is_empty() {
        let _ = writeln!(
            s,
            "\n## Strip charts\n\nMarks, numbered on the charts: red a fault injected, green an operator's action, orange an alarm rising.\n"
        );
        let marks = marks(session);
        if !marks.is_empty() {
            let _ = writeln!(s, "| mark | t (s) | what |\n|---|---|---|");
            for (n, m) in marks.iter().enumerate() {
                let kind = match m.kind {
                    MarkKind::Fault => "fault",
                    MarkKind::Operator if demonstration => "model answer",
                    MarkKind::Operator => "operator",
                    MarkKind::Alarm => "alarm",
                };
                let _ = writeln!(s, "| {} | {:.3} | {kind}: {} |", n + 1, m.t, cell(&m.label));
            }
            let _ = writeln!(s);
        }
        for c in charts {
            let _ = writeln!(s, "![{c}]({c})\n");
        }
    }
}

/// The event log as the console's role may see it, cut at [`LOG_LINES`].
fn event_log(s: &mut String, session: &Session) {
    let e = session.engine();
    let (schedule, demonstration) = (session.sees_schedule(), session.is_demonstration());
    let log = e.event_log();
    let _ = writeln!(s, "## Event log\n\n```");
    if e.log_dropped() > 0 {
        let _ = writeln!(s, "({} earlier lines not kept)", e.log_dropped());
    }
    let shown: Vec<&(f64, String)> =
        log.iter().filter(|(_, m)| schedule || !tvc_core::log::tells_the_schedule(m)).collect();
    for (t, line) in shown.iter().take(LOG_LINES) {
        // A demonstration's actions are the answer's, not an operator's.
        let line = match line.strip_prefix("operator: ") {
            Some(rest) if demonstration => format!("model answer: {rest}"),
            _ => line.clone(),
        };
        let _ = writeln!(s, "{t:>10.3}  {line}");
    }
    if shown.len() > LOG_LINES {
        let _ = writeln!(s, "… and {} more lines", shown.len() - LOG_LINES);
    }
    let _ = writeln!(s, "```");
}

/// The chart of a cut attempt: `STEM-attempt-N-angles.png`.
fn attempt_chart(stem: &str, number: u32) -> String {
    format!("{stem}-attempt-{number}-angles.png")
}

/// A cut attempt's marks: its faults and the trainee's actions, and the alarms that rose.
fn attempt_marks(a: &tvc_core::Attempt) -> Vec<Mark> {
    let mut m: Vec<Mark> = a
        .events
        .iter()
        .filter_map(|(t, e)| {
            let kind = match e.inner() {
                _ if e.by_operator() => MarkKind::Operator,
                Event::Pump { .. } | Event::TorqueMotors { .. } | Event::Transducer { .. } => MarkKind::Fault,
                _ => return None,
            };
            Some(Mark { t: *t, label: e.to_string(), kind })
        })
        .collect();
    m.extend(a.alarms.iter().map(|(t, k)| Mark { t: *t, label: k.clone(), kind: MarkKind::Alarm }));
    m.sort_by(|x, y| x.t.total_cmp(&y.t));
    m
}

/// Each attempt a rewind, restore or reset cut short, and the present one: its span, what
/// ended it, its criteria and flags, the trainee's actions and the alarms in it; the one the
/// lesson grades named.
fn attempts(s: &mut String, session: &Session, charts: &[String]) {
    let cut = session.attempts();
    let n = cut.len() + 1;
    let graded = match session.grader().map(|g| g.rules().graded) {
        Some(tvc_core::grading::GradedAttempt::Last) => n,
        _ => 1,
    };
    let mark = |k: usize| if k == graded { " — **the graded attempt**" } else { "" };
    let _ = writeln!(
        s,
        "\n## Attempts\n\n{n} attempts; the lesson grades the {}.\n",
        if graded == 1 { "first" } else { "last" }
    );
    for a in cut {
        let word = if a.passed { "passed" } else { "not passed" };
        let k = a.number as usize;
        let _ = writeln!(s, "### Attempt {} ({:.3}–{:.3} s): {word}{}\n", a.number, a.from, a.to, mark(k));
        let _ = writeln!(s, "- ended: {}", a.ended_by);
        for c in &a.criteria {
            let _ = writeln!(s, "- {c}");
        }
        for f in &a.flags {
            let _ = writeln!(s, "- flag: {f}");
        }
        let actions: Vec<String> = a
            .events
            .iter()
            .filter(|(t, e)| e.by_operator() && *t >= a.from - 1e-9)
            .map(|(t, e)| format!("{t:.3} s {e}"))
            .collect();
        let _ = writeln!(
            s,
            "- the trainee's actions: {}",
            if actions.is_empty() { "none".into() } else { actions.join(" · ") }
        );
        let alarms: Vec<String> =
            a.alarms.iter().filter(|(t, _)| *t >= a.from - 1e-9).map(|(t, k)| format!("{t:.3} s {k}")).collect();
        let _ = writeln!(s, "- alarms: {}\n", if alarms.is_empty() { "none".into() } else { alarms.join(" · ") });
        if a.history.is_some()
            && let Some(stem) = charts.first().and_then(|c| c.strip_suffix("-angles.png"))
        {
            let c = attempt_chart(stem, a.number);
            let _ = writeln!(s, "![{c}]({c})\n");
        }
    }
    let from = cut.last().map_or(0.0, |a| a.resumed_from);
    let word = match session.grader().and_then(tvc_core::Grader::passed) {
        Some(true) => "passed",
        Some(false) => "not passed",
        None => "open",
    };
    let _ = writeln!(
        s,
        "### Attempt {n} ({from:.3}–{:.3} s): {word}{}\n\nIts criteria, flags, alarms, log and charts are those above.",
        session.engine().time(),
        mark(n)
    );
}

fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

/// Largest |commanded − measured| tilt or rock angle over the full-resolution history, deg.
#[must_use]
pub fn peak_error(h: &History) -> Option<f64> {
    h.peak_position_error()
}

/// One strip of a chart: traces of telemetry columns, or the position error, with the limit
/// lines that belong on it (always in view: the y axis is scaled to the data and them).
struct Panel {
    title: &'static str,
    traces: Vec<(usize, &'static str)>,
    /// The two axes whose command − angle is drawn, for the error strip.
    error: Option<[&'static str; 2]>,
    limits: Vec<(f64, &'static str)>,
    min_span: f64,
}

impl Panel {
    fn new(title: &'static str, traces: &[(&'static str, &'static str)]) -> Self {
        let traces = traces.iter().filter_map(|(c, l)| column(c).map(|i| (i, *l))).collect();
        Self { title, traces, error: None, limits: Vec::new(), min_span: 0.0 }
    }

    /// An axis' commanded and measured angle.
    fn angle(title: &'static str, axis: &'static str) -> Self {
        let (cmd, angle) = match axis {
            "pitch" => ("pitch_cmd_deg", "pitch_deg"),
            "yaw" => ("yaw_cmd_deg", "yaw_deg"),
            "tilt" => ("tilt_cmd_deg", "tilt_deg"),
            _ => ("rock_cmd_deg", "rock_deg"),
        };
        Self { min_span: MIN_ANGLE_SPAN, ..Self::new(title, &[(cmd, "commanded"), (angle, axis)]) }
    }

    fn error(axes: [&'static str; 2]) -> Self {
        Self {
            title: "position error, commanded − angle (deg)",
            min_span: MIN_ANGLE_SPAN,
            error: Some(axes),
            ..Self::new("", &[])
        }
    }

    fn with_limits(mut self, limits: Vec<(f64, &'static str)>) -> Self {
        self.limits = limits;
        self
    }

    fn series(&self, h: &History, t0: f64, t1: f64, buckets: usize) -> Vec<(&'static str, Vec<[f64; 2]>)> {
        let Some(axes) = self.error else {
            return self.traces.iter().map(|(c, l)| (*l, h.trace(*c, t0, t1, buckets))).collect();
        };
        axes.into_iter()
            .map(|l| {
                let (c, a) = (column(&format!("{l}_cmd_deg")).unwrap_or(0), column(&format!("{l}_deg")).unwrap_or(0));
                (l, c, a)
            })
            .map(|(l, c, a)| {
                let mut d = Decimator::new(t0, t1, buckets);
                for r in h.recent_between(t0, t1) {
                    d.add(r[0], r[c] - r[a]);
                }
                (l, d.finish())
            })
            .collect()
    }
}

/// Give plotters its font (the embedded Hack face as "sans-serif"): every chart this
/// workspace draws with plotters, PNG or SVG, measures its text with it. Idempotent.
pub fn register_font() {
    static FONT: Once = Once::new();
    FONT.call_once(|| {
        // The embedded font parses; should it not, text is left out rather than the chart.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::HACK_REGULAR);
    });
}

const TRACE_COLOURS: [RGBColor; 2] = [RGBColor(20, 90, 200), RGBColor(200, 120, 0)];
const COMMAND_COLOUR: RGBColor = RGBColor(120, 120, 120);

fn mark_colour(k: MarkKind) -> RGBColor {
    match k {
        MarkKind::Fault => RGBColor(210, 30, 30),
        MarkKind::Operator => RGBColor(20, 150, 50),
        MarkKind::Alarm => RGBColor(230, 140, 0),
    }
}

fn chart_png(path: &Path, h: &History, panels: &[Panel], marks: &[Mark], t0: f64, t1: f64) -> std::io::Result<()> {
    strip::png(path, CHART_SIZE, |buf| draw(buf, h, panels, marks, t0, t1))
}

/// An 8-bit RGB buffer of `size` pixels as a PNG at `path`, written whole or not at all.
pub(crate) fn write_rgb_png(path: &Path, (w, h): (u32, u32), rgb: &[u8]) -> std::io::Result<()> {
    atomically(path, |file| {
        let mut enc = png::Encoder::new(file, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header().map_err(std::io::Error::other)?;
        writer.write_image_data(rgb).map_err(std::io::Error::other)?;
        writer.finish().map_err(std::io::Error::other)
    })
}

fn draw(buf: &mut [u8], h: &History, panels: &[Panel], marks: &[Mark], t0: f64, t1: f64) -> DrawResult {
    let root = BitMapBackend::with_buffer(buf, CHART_SIZE).into_drawing_area();
    root.fill(&WHITE)?;
    let strips = root.split_evenly((panels.len(), 1));
    let buckets = CHART_SIZE.0 as usize;
    let last = panels.len() - 1;
    for (k, (panel, area)) in panels.iter().zip(&strips).enumerate() {
        let series = panel.series(h, t0, t1, buckets);
        let (mut lo, mut hi) = strip::extent(series.iter().flat_map(|(_, s)| s.iter().map(|p| p[1])));
        for (v, _) in &panel.limits {
            (lo, hi) = (lo.min(*v), hi.max(*v));
        }
        if hi - lo < panel.min_span {
            let mid = 0.5 * (hi + lo);
            (lo, hi) = (mid - 0.5 * panel.min_span, mid + 0.5 * panel.min_span);
        }
        let (lo, hi) = strip::padded((lo, hi), 1e-3);
        let mut chart = strip::frame(area, (panel.title, 18), 70, k == last, (t0, t1), (lo, hi))?;
        let mut traces = 0;
        for (label, pts) in &series {
            // The command drawn wide and light underneath, so that a trace tracking it well
            // still shows on top of it; tilt is blue and rock orange on every strip.
            let colour = if *label == "commanded" {
                COMMAND_COLOUR
            } else {
                let second = matches!(*label, "rock" | "yaw");
                let c = if second { TRACE_COLOURS[1] } else { TRACE_COLOURS[traces.min(1)] };
                traces += 1;
                c
            };
            let style = if *label == "commanded" { colour.mix(0.45).stroke_width(4) } else { colour.stroke_width(1) };
            chart
                .draw_series(LineSeries::new(pts.iter().map(|p| (p[0], p[1])), style))?
                .label(*label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2)));
        }
        for (v, label) in &panel.limits {
            let style = RGBColor(200, 40, 40).mix(0.7).stroke_width(1);
            let dashes = DashedLineSeries::new([(t0, *v), (t1, *v)], 6, 4, style);
            let drawn = chart.draw_series(dashes)?;
            if !label.is_empty() {
                drawn.label(*label).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
            }
        }
        // Each mark a line on every strip, numbered on the first (the numbers staggered over
        // a few rows, so that marks close in time never overprint); the page's table of
        // marks says what each number is.
        for (n, m) in marks.iter().enumerate() {
            let colour = mark_colour(m.kind);
            chart.draw_series(std::iter::once(PathElement::new(vec![(m.t, lo), (m.t, hi)], colour.stroke_width(1))))?;
            if k == 0 {
                let y = hi - (hi - lo) * (0.03 + 0.09 * (n % MARK_ROWS) as f64);
                chart.draw_series(std::iter::once(Text::new(
                    format!("{}", n + 1),
                    (m.t, y),
                    ("sans-serif", 13).into_font().color(&colour),
                )))?;
            }
        }
        strip::legend(&mut chart, SeriesLabelPosition::LowerRight)?;
    }
    root.present()?;
    Ok(())
}

/// The debrief writer a face installs in its sessions: [`write()`], into [`default_dir`] when
/// nothing was recorded.
#[derive(Debug, Clone, Copy, Default)]
pub struct Writer;

impl tvc_core::DebriefWriter for Writer {
    fn write(&self, session: &Session, dir: &Path, stem: &str) -> std::io::Result<PathBuf> {
        write(session, dir, stem)
    }

    fn prepare(&self, session: &Session, dir: &Path, stem: &str) -> tvc_core::DebriefJob {
        prepare(session, dir, stem)
    }

    fn default_dir(&self) -> PathBuf {
        default_dir()
    }

    fn stamp(&self) -> String {
        stamp()
    }
}

/// Now, UTC, as a debrief's name carries it: `20261217T143005Z`.
#[must_use]
pub fn stamp() -> String {
    let t = time::OffsetDateTime::now_utc();
    format!(
        "{:04}{:02}{:02}T{:02}{:02}{:02}Z",
        t.year(),
        u8::from(t.month()),
        t.day(),
        t.hour(),
        t.minute(),
        t.second()
    )
}

/// The per-user folder for debriefs: `$XDG_DATA_HOME/tvc/debriefs`, else
/// `~/.local/share/tvc/debriefs`, else the system's temporary folder; never the current one.
#[must_use]
pub fn default_dir() -> PathBuf {
    let data = std::env::var_os("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").filter(|v| !v.is_empty()).map(|h| PathBuf::from(h).join(".local/share")));
    data.unwrap_or_else(std::env::temp_dir).join("tvc").join("debriefs")
}
