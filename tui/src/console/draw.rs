//! Drawing the console: status bar, four strip charts, the side panel (controller, supply,
//! commands, faults, alarms), the event log and the command line; the help overlay; the
//! too-small notice. Drawing reads the app and never changes it.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis as ChartAxis, Block, Chart, Clear, Dataset, GraphType, Paragraph, Wrap};
use tvc_core::control::sensing::Transducer;
use tvc_core::operation::grading::Verdict;
use tvc_core::operation::session::Session;
use tvc_core::sim::pacing::Rate;
use tvc_core::sim::telemetry::Sample;
use tvc_core::{Axis, Channel};

use super::charts::decimate;
use super::{App, ChannelSet};

/// Smallest terminal the console draws in.
pub const MIN_SIZE: (u16, u16) = (100, 30);

struct Trace {
    name: &'static str,
    field: fn(&Sample) -> f64,
    color: Color,
}

struct Panel {
    title: &'static str,
    traces: Vec<Trace>,
    /// Fixed range when not autoscaling.
    range: (f64, f64),
    /// Limit lines (value, label).
    limits: Vec<(f64, &'static str)>,
}

/// A panel of one quantity on both actuators: tilt in cyan, rock in yellow.
fn tilt_rock(
    title: &'static str,
    names: [&'static str; 2],
    fields: [fn(&Sample) -> f64; 2],
    range: (f64, f64),
    limits: Vec<(f64, &'static str)>,
) -> Panel {
    let traces = vec![
        Trace { name: names[0], field: fields[0], color: Color::Cyan },
        Trace { name: names[1], field: fields[1], color: Color::Yellow },
    ];
    Panel { title, traces, range, limits }
}

fn panels(app: &App) -> [Panel; 4] {
    let p = app.session.engine().params();
    let gimbal = app.session.engine().plant().gimbal_limit_deg();
    let limit = p.lcu.current_limit;
    // Commanded and measured angles: pitch/yaw, or tilt/rock in the expert view.
    type Field = fn(&Sample) -> f64;
    let (title, names, fields): (&str, [&'static str; 4], [Field; 4]) = if app.expert {
        (
            "tilt / rock (deg)",
            ["tilt cmd", "tilt", "rock cmd", "rock"],
            [|s| s.tilt_cmd_deg, |s| s.tilt_deg, |s| s.rock_cmd_deg, |s| s.rock_deg],
        )
    } else {
        (
            "pitch / yaw (deg)",
            ["pitch cmd", "pitch", "yaw cmd", "yaw"],
            [|s| s.pitch_cmd_deg, |s| s.pitch_deg, |s| s.yaw_cmd_deg, |s| s.yaw_deg],
        )
    };
    let colors = [Color::DarkGray, Color::Cyan, Color::Gray, Color::Yellow];
    let angles = Panel {
        title,
        traces: (0..4).map(|k| Trace { name: names[k], field: fields[k], color: colors[k] }).collect(),
        range: (-gimbal, gimbal),
        limits: vec![(gimbal, "gimbal"), (-gimbal, "")],
    };
    let xsl = p.servovalve.spool_limit;
    let dp = tilt_rock(
        "pressure difference P1−P2 (psi)",
        ["tilt ΔP", "rock ΔP"],
        [|s| s.tilt_dp_psi, |s| s.rock_dp_psi],
        (-4000.0, 4000.0),
        vec![],
    );
    let (third, fourth) = match app.channels {
        ChannelSet::CurrentsAndSupply => (
            tilt_rock(
                "servovalve current (mA)",
                ["tilt Ic", "rock Ic"],
                [|s| s.tilt_ic_ma, |s| s.rock_ic_ma],
                (-limit * 1.1, limit * 1.1),
                vec![(limit, "limit"), (-limit, "")],
            ),
            tilt_rock(
                "supply pressure (psi)",
                ["tilt Ps", "rock Ps"],
                [|s| s.tilt_ps_psi, |s| s.rock_ps_psi],
                (0.0, 4000.0),
                vec![(p.supply.alarm_pressure, "alarm")],
            ),
        ),
        ChannelSet::SpoolsAndFlows => (
            tilt_rock(
                "spool position (in)",
                ["tilt xsv", "rock xsv"],
                [|s| s.tilt_xsv_in, |s| s.rock_xsv_in],
                (-0.07, 0.07),
                vec![(xsl, "stop"), (-xsl, "")],
            ),
            tilt_rock(
                "supply flow (cis)",
                ["tilt Qs", "rock Qs"],
                [|s| s.tilt_qs_cis, |s| s.rock_qs_cis],
                (-100.0, 500.0),
                vec![],
            ),
        ),
    };
    [angles, dp, third, fourth]
}

fn fmt_rate(r: Rate) -> String {
    match r {
        Rate::Factor(x) => format!("{x}×"),
        Rate::Unlimited => "max".into(),
    }
}

/// Draw the whole console.
pub fn draw(app: &App, f: &mut Frame) {
    let area = f.area();
    if area.width < MIN_SIZE.0 || area.height < MIN_SIZE.1 {
        let msg = format!(
            "Terminal too small: the console needs {}×{}, this one is {}×{}.\nEnlarge the window, or press q to quit.",
            MIN_SIZE.0, MIN_SIZE.1, area.width, area.height
        );
        f.render_widget(
            Paragraph::new(msg).wrap(Wrap { trim: true }).block(Block::bordered().title(" TVC console ")),
            area,
        );
        return;
    }
    let [status, main, log, cmdline] =
        Layout::vertical([Constraint::Length(1), Constraint::Min(10), Constraint::Length(7), Constraint::Length(1)])
            .areas(area);
    let [charts, side] = Layout::horizontal([Constraint::Min(60), Constraint::Length(40)]).areas(main);
    draw_status(app, f, status);
    draw_charts(app, f, charts);
    draw_side(app, f, side);
    draw_log(app, f, log);
    draw_cmdline(app, f, cmdline);
    if app.lesson_view {
        draw_lesson(app, f, charts);
    }
    if app.help {
        draw_help(f, area);
    }
}

/// The lesson over the charts: what it is, how far it has run, its objectives, each
/// criterion with its state and figure, the last note and the armed malfunctions.
fn draw_lesson(app: &App, f: &mut Frame, area: Rect) {
    let s = &app.session;
    let Some(info) = s.scenario() else { return };
    let Some(lesson) = &info.lesson else { return };
    let mut lines = vec![
        Line::from(lesson.title.clone()).bold(),
        Line::from(format!("{}: {}", info.name, info.description)).dark_gray(),
        Line::from(format!(
            "t {:.1} / {:.1} s{}",
            s.engine().time(),
            info.duration,
            if info.ended { " · ended" } else { "" }
        )),
        Line::from(""),
        Line::styled("objectives", Style::new().bold()),
    ];
    lines.extend(lesson.objectives.iter().map(|o| Line::from(format!("· {o}"))));
    lines.push(Line::from(""));
    lines.push(Line::styled("criteria", Style::new().bold()));
    lines.extend(criteria_lines(s));
    if let Some((t, note)) = s.engine().note_shown() {
        lines.push(Line::from(""));
        lines.push(Line::from(format!("note at {t:.1} s: {note}")).cyan());
    }
    let armed = s.armed();
    if !armed.is_empty() {
        lines.push(Line::from(""));
        lines.push(Line::styled("armed malfunctions (disarm N)", Style::new().bold()));
        lines.extend(armed.iter().map(|(n, tr)| Line::from(format!("{n}: {tr}")).yellow()));
    }
    let w = area.width.saturating_sub(4).max(20);
    let inner = usize::from(w.saturating_sub(2)).max(1);
    let rows: usize = lines.iter().map(|l| l.width().div_ceil(inner).max(1)).sum();
    let h = u16::try_from(rows + 2).unwrap_or(u16::MAX).min(area.height.saturating_sub(2));
    let rect = Rect { x: area.x + (area.width - w) / 2, y: area.y + 1, width: w, height: h };
    f.render_widget(Clear, rect);
    f.render_widget(
        Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title(" lesson (l closes) ")),
        rect,
    );
}

/// The criteria with their state, and the grade when the lesson is over.
fn criteria_lines(s: &Session) -> Vec<Line<'static>> {
    let Some(g) = s.grader() else { return vec![Line::from("no criteria: this lesson is not graded").dark_gray()] };
    let mut lines: Vec<Line<'static>> = g
        .criteria()
        .iter()
        .map(|c| {
            let style = match c.verdict {
                Verdict::Passed => Style::new().green(),
                Verdict::Failed => Style::new().red().add_modifier(Modifier::BOLD),
                Verdict::Watching => Style::new().yellow(),
                Verdict::Waiting | Verdict::NotApplicable => Style::new().dark_gray(),
            };
            let measured = if c.measured.is_empty() { String::new() } else { format!(": {}", c.measured) };
            Line::styled(format!("[{}] {}{measured}", c.verdict.name(), c.goal), style)
        })
        .collect();
    if let Some(passed) = g.passed().filter(|_| g.finished()) {
        let (word, style) =
            if passed { ("lesson PASSED", Style::new().green()) } else { ("lesson FAILED", Style::new().red()) };
        let debrief = s.debrief().map_or(String::new(), |p| format!(" · debrief {}", p.display()));
        lines.push(Line::styled(format!("{word}{debrief}"), style.add_modifier(Modifier::BOLD)));
    }
    lines
}

fn draw_status(app: &App, f: &mut Frame, area: Rect) {
    let s = &app.session;
    let e = s.engine();
    let state = if e.halt().is_some() {
        Span::styled(" HALTED ", Style::new().black().on_red())
    } else if s.pacer().paused() {
        Span::styled(" FROZEN ", Style::new().black().on_yellow())
    } else {
        Span::styled(" RUN ", Style::new().black().on_green())
    };
    let rec = match e.recording() {
        Some(r) => Span::styled(format!(" ● REC {} ", r.path().display()), Style::new().white().on_red()),
        None => Span::raw(""),
    };
    let alarms = e.alarms().unacknowledged();
    let alarm = if alarms > 0 {
        Span::styled(format!(" {alarms} ALARM "), Style::new().black().on_red().bold())
    } else {
        Span::raw("")
    };
    let scenario = match s.scenario() {
        Some(sc) => Span::styled(
            format!(
                " {} {:.1}/{:.1} s{} ",
                sc.name,
                e.time().min(sc.duration.max(e.time())),
                sc.duration,
                if sc.ended { " END" } else { "" }
            ),
            Style::new().black().on_white(),
        ),
        None => Span::raw(""),
    };
    let line = Line::from(vec![
        Span::styled(" TVC ", Style::new().black().on_cyan().bold()),
        state,
        scenario,
        Span::raw(format!(
            " t {:9.3} s │ rate {} │ lag {:5.1} ms │ {} │ {} │ {:4.0} fps ",
            e.time(),
            fmt_rate(s.pacer().rate()),
            s.last_report().lag * 1e3,
            e.params().name,
            e.controller_kind().name(),
            app.fps
        )),
        alarm,
        rec,
        Span::styled("  ? help", Style::new().dark_gray()),
    ]);
    f.render_widget(Paragraph::new(line), area);
}

fn draw_charts(app: &App, f: &mut Frame, area: Rect) {
    let e = app.session.engine();
    let t_end = app.chart_end.unwrap_or(e.time());
    let t0 = t_end - app.window;
    let areas = Layout::vertical([Constraint::Ratio(1, 4); 4]).split(area);
    let paused = app.chart_end.is_some();
    for (panel, rect) in panels(app).iter().zip(areas.iter()) {
        let buckets = usize::from(rect.width.saturating_sub(10)) * 2;
        let data: Vec<Vec<(f64, f64)>> =
            panel.traces.iter().map(|t| decimate(e.telemetry(), t.field, t0, t_end, buckets)).collect();
        let (lo, hi) = if app.autoscale {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in data.iter().flatten() {
                lo = lo.min(p.1);
                hi = hi.max(p.1);
            }
            if !lo.is_finite() {
                panel.range
            } else {
                let pad = ((hi - lo) * 0.1).max(1e-3 * (panel.range.1 - panel.range.0));
                (lo - pad, hi + pad)
            }
        } else {
            panel.range
        };
        let limit_lines: Vec<[(f64, f64); 2]> =
            panel.limits.iter().filter(|(v, _)| *v >= lo && *v <= hi).map(|(v, _)| [(t0, *v), (t_end, *v)]).collect();
        let mut datasets: Vec<Dataset> = limit_lines
            .iter()
            .map(|l| {
                Dataset::default().marker(Marker::Dot).graph_type(GraphType::Line).style(Style::new().red()).data(l)
            })
            .collect();
        for (t, d) in panel.traces.iter().zip(&data) {
            datasets.push(
                Dataset::default()
                    .name(t.name)
                    .marker(Marker::Braille)
                    .graph_type(GraphType::Line)
                    .style(Style::new().fg(t.color))
                    .data(d),
            );
        }
        let title = format!(" {} {}", panel.title, if paused { "[PAUSED — ←/→ scroll, p follow] " } else { "" });
        let chart = Chart::new(datasets)
            .block(Block::bordered().title(title))
            .x_axis(
                ChartAxis::default()
                    .bounds([t0, t_end])
                    .labels([format!("{t0:.1}"), format!("{t_end:.1} s")])
                    .style(Style::new().gray()),
            )
            .y_axis(
                ChartAxis::default()
                    .bounds([lo, hi])
                    .labels([format!("{lo:.2}"), format!("{hi:.2}")])
                    .style(Style::new().gray()),
            )
            .legend_position(Some(ratatui::widgets::LegendPosition::TopLeft));
        f.render_widget(chart, *rect);
    }
}

fn draw_side(app: &App, f: &mut Frame, area: Rect) {
    let s: &Session = &app.session;
    let e = s.engine();
    let [sys, cmds, faults, alarms] =
        Layout::vertical([Constraint::Length(7), Constraint::Length(6), Constraint::Length(8), Constraint::Min(3)])
            .areas(area);
    let last = e.telemetry().latest().copied().unwrap_or_default();
    let motor = if e.params().torques.motor_firing {
        format!("motor time {:.1} s", e.motor_time())
    } else {
        "idle motor (test stand)".into()
    };
    let sys_text = vec![
        Line::from(vec![Span::raw("controller "), Span::styled(e.controller_kind().name(), Style::new().bold())]),
        Line::from(format!("supply {}", e.supply().kind.name())),
        Line::from(format!("selector {}", e.supply().describe())),
        Line::from(format!("Ps {:.0} / {:.0} psi", last.tilt_ps_psi, last.rock_ps_psi)),
        Line::from(motor),
    ];
    f.render_widget(Paragraph::new(sys_text).block(Block::bordered().title(" system ")), sys);
    let c = e.commands();
    let ch = |x: Channel| format!("{:5} {}", x.name(), c.get(x));
    let mut cmd_text: Vec<Line> = vec![Line::from(ch(Channel::Pitch)), Line::from(ch(Channel::Yaw))];
    if app.expert {
        cmd_text.push(Line::from(ch(Channel::Tilt)));
        cmd_text.push(Line::from(ch(Channel::Rock)));
    } else {
        cmd_text.push(Line::from(format!("meas pitch {:+.3}° yaw {:+.3}°", last.pitch_deg, last.yaw_deg)));
    }
    f.render_widget(Paragraph::new(cmd_text).block(Block::bordered().title(" commands ")), cmds);
    let tm = e.faults().torque_motors;
    let pump = |a: Axis| if e.supply().pump_failed[a.index()] { "FAILED" } else { "ok" };
    let mut fault_text = vec![
        Line::from(format!("torque motors tilt {}/3 rock {}/3", tm[0], tm[1])),
        Line::from(format!("pump A {}  pump B {}", pump(Axis::Tilt), pump(Axis::Rock))),
    ];
    for axis in [Axis::Tilt, Axis::Rock] {
        for kind in [Transducer::Position, Transducer::Pressure] {
            let t = e.sensors().triplex(axis.index(), kind);
            let list: Vec<String> =
                t.faults().iter().map(|f| f.map_or("ok".to_string(), |x| x.name().to_string())).collect();
            if t.faults().iter().any(Option::is_some) {
                fault_text.push(Line::from(format!("{} {} {}", axis.name(), kind.name(), list.join("/"))).yellow());
            }
        }
    }
    if fault_text.len() == 2 {
        fault_text.push(Line::from("transducers all healthy"));
    }
    f.render_widget(Paragraph::new(fault_text).block(Block::bordered().title(" faults ")), faults);
    // The lesson (title, objectives, the last note) and the armed malfunctions, when there are any.
    let mut lesson: Vec<Line> = Vec::new();
    let objectives = s.scenario().and_then(|sc| sc.lesson.as_ref());
    if let Some(l) = objectives {
        lesson.push(Line::from(l.title.clone()).bold());
    }
    if s.grader().is_some() {
        lesson.extend(criteria_lines(s));
    }
    if let Some((t, note)) = e.note_shown() {
        lesson.push(Line::from(format!("{t:.1} s: {note}")).cyan());
    }
    for (n, tr) in s.armed() {
        lesson.push(Line::from(format!("armed {n}: {tr}")).yellow());
    }
    // The objectives last: the criteria say the same in figures, and must stay in view.
    if let Some(l) = objectives {
        lesson.extend(l.objectives.iter().map(|o| Line::from(format!("· {o}")).dark_gray()));
    }
    let alarms = if lesson.is_empty() {
        alarms
    } else {
        // Rows after wrapping, so that the criteria are not cut off below the title.
        let inner = usize::from(alarms.width.saturating_sub(2)).max(1);
        let rows: usize = lesson.iter().map(|l| l.width().div_ceil(inner).max(1)).sum();
        let h = u16::try_from(rows + 2).unwrap_or(u16::MAX).min(alarms.height.saturating_sub(3));
        let [top, rest] = Layout::vertical([Constraint::Length(h), Constraint::Min(3)]).areas(alarms);
        f.render_widget(
            Paragraph::new(lesson).wrap(Wrap { trim: true }).block(Block::bordered().title(" lesson · armed ")),
            top,
        );
        rest
    };
    let alarm_lines: Vec<Line> = if e.alarms().list().is_empty() {
        vec![Line::from("none").dark_gray()]
    } else {
        e.alarms()
            .list()
            .iter()
            .rev()
            .map(|a| {
                let style = match (a.active, a.acknowledged) {
                    (_, false) => Style::new().white().on_red().add_modifier(Modifier::BOLD),
                    (true, true) => Style::new().red(),
                    (false, true) => Style::new().dark_gray(),
                };
                Line::styled(format!("{:8.3} {}", a.raised, a.kind), style)
            })
            .collect()
    };
    f.render_widget(Paragraph::new(alarm_lines).block(Block::bordered().title(" alarms (a: acknowledge) ")), alarms);
}

fn draw_log(app: &App, f: &mut Frame, area: Rect) {
    let e = app.session.engine();
    let rows = usize::from(area.height.saturating_sub(2));
    let log = e.event_log();
    let mut lines: Vec<Line> = log
        .iter_from(log.len().saturating_sub(rows))
        .map(|(t, m)| {
            let style = if m.starts_with("ALARM") { Style::new().red() } else { Style::new() };
            Line::styled(format!("{t:9.3}  {m}"), style)
        })
        .collect();
    if lines.is_empty() {
        lines.push(Line::from("no events yet").dark_gray());
    }
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(" event log ")), area);
}

fn draw_cmdline(app: &App, f: &mut Frame, area: Rect) {
    let line = match &app.input {
        Some(s) => Line::from(vec![
            Span::styled(":", Style::new().cyan().bold()),
            Span::raw(s.clone()),
            Span::styled("█", Style::new().cyan()),
        ]),
        None => match app.session.messages().back() {
            Some(m) if m.starts_with("refused") => Line::styled(m.clone(), Style::new().yellow()),
            Some(m) => Line::from(m.clone()),
            None => Line::styled("press : to type a command, ? for help", Style::new().dark_gray()),
        },
    };
    f.render_widget(Paragraph::new(line), area);
}

/// Every key of the console, for the help overlay.
pub const KEYS: &[(&str, &str)] = &[
    ("?  F1", "this help (any key closes it)"),
    (":", "command line (Enter runs, Esc cancels)"),
    ("space", "freeze / resume the simulation"),
    ("r", "reset to initial conditions"),
    ("1 2 3 4", "rate 0.1×, 0.5×, 1×, as fast as possible"),
    ("↑ ↓", "pitch command ±0.5° (tilt in expert view)"),
    ("PgUp PgDn", "yaw command ±0.5° (rock in expert view)"),
    ("c", "next controller: ILCU, FLCU, feedback-linearized (+ open loop, expert)"),
    ("s", "next supply: HPU, GHU, GHU with accumulator"),
    ("t  T", "lose a torque motor on the tilt / rock servovalve (0 → 3 restores)"),
    ("f  F", "fail / restore pump A / B"),
    ("a", "acknowledge alarms"),
    ("l", "lesson view: objectives, criteria as judged, notes, armed malfunctions"),
    ("w", "start / stop recording to CSV"),
    ("p", "pause / follow the charts (the simulation runs on)"),
    ("← →", "scroll the paused charts"),
    ("[ ]  wheel", "narrower / wider time window"),
    ("z", "autoscale / fixed ranges"),
    ("v", "lower charts: currents & supply / spools & flows"),
    ("x", "expert view: tilt/rock commands, open loop"),
    ("q  Ctrl-C", "quit"),
];

fn draw_help(f: &mut Frame, area: Rect) {
    let w = 110.min(area.width.saturating_sub(4));
    // The keys, a blank line, a heading, the command language wrapped (with slack for word
    // breaks), the border.
    let wrapped = Session::HELP.chars().count() / usize::from(w.saturating_sub(2).max(1)) + 2;
    let h = (KEYS.len() as u16 + 4 + u16::try_from(wrapped).unwrap_or(u16::MAX)).min(area.height.saturating_sub(2));
    let rect = Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h };
    let mut lines: Vec<Line> = KEYS
        .iter()
        .map(|(k, d)| Line::from(vec![Span::styled(format!("{k:>11}  "), Style::new().cyan().bold()), Span::raw(*d)]))
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::styled("commands:", Style::new().bold()));
    lines.push(Line::from(Session::HELP));
    f.render_widget(Clear, rect);
    f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title(" help ")), rect);
}

impl App {
    /// Draw the console into a frame.
    pub fn draw(&self, f: &mut Frame) {
        draw(self, f);
    }
}
