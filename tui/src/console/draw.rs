//! Drawing the console: status bar, four strip charts, the side panel (controller, supply,
//! commands, faults, alarms), the event log and the command line; the help overlay; the
//! too-small notice. Drawing reads the app and never changes it.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style, Stylize};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis as ChartAxis, Block, Cell, Chart, Clear, Dataset, GraphType, Paragraph, Row, Table, Wrap};
use tvc_core::{Board, Channel, RunState, Session, Shape, Verdict, Waveform};
use tvc_faces::Driven;

use super::{App, ChannelSet};

/// Smallest terminal the console draws in.
pub(super) const MIN_SIZE: (u16, u16) = (80, 24);
/// Below this the console draws its compact layout: two charts, a narrower side panel.
pub(super) const COMPACT_BELOW: (u16, u16) = (120, 40);

struct Trace {
    name: &'static str,
    /// Column of the telemetry row (`Sample::values`).
    column: usize,
    color: Color,
    /// A commanded trace: drawn last, on top of the measured one it should hide.
    command: bool,
}

/// The paused charts' traces as drawn when paused: the same window, width and channels give
/// the same picture, however the history coarsens behind it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Frozen {
    key: (u64, u64, usize),
    traces: std::collections::HashMap<usize, Vec<(f64, f64)>>,
    /// Legend values at the cursor (column, cursor time's bits).
    values: std::collections::HashMap<(usize, u64), Option<(f64, f64)>>,
}

fn col(name: &str) -> usize {
    tvc_core::telemetry::column(name).unwrap_or(0)
}

/// A trace of the chart history over `[t0, t1]` in `buckets`; while paused, as first drawn.
fn trace<S: Driven>(app: &App<S>, column: usize, t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    let fresh = || app.session.history().trace(column, t0, t1, buckets).into_iter().map(|[t, v]| (t, v)).collect();
    if !app.charts.paused() {
        return fresh();
    }
    let key = (t0.to_bits(), t1.to_bits(), buckets);
    let mut frozen = app.frozen.borrow_mut();
    let empty = || Frozen { key, traces: std::collections::HashMap::new(), values: std::collections::HashMap::new() };
    let f = frozen.get_or_insert_with(empty);
    if f.key != key {
        *f = empty();
    }
    f.traces.entry(column).or_insert_with(fresh).clone()
}

/// A column's value at `t` for a legend; while paused, as first read (the history may
/// coarsen the row under the cursor into a min/max span later).
fn value_at<S: Driven>(app: &App<S>, column: usize, t: f64) -> Option<(f64, f64)> {
    let read = || app.session.history().value_at(column, t);
    if !app.charts.paused() {
        return read();
    }
    let mut frozen = app.frozen.borrow_mut();
    match frozen.as_mut() {
        Some(f) => *f.values.entry((column, t.to_bits())).or_insert_with(read),
        None => read(),
    }
}

/// A value in a legend or on an axis, with enough digits for `span` (the range shown).
fn value_label(v: f64, span: f64) -> String {
    let digits = (2.0 - span.abs().max(1e-9).log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{v:.digits$}")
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
    fields: [&'static str; 2],
    range: (f64, f64),
    limits: Vec<(f64, &'static str)>,
) -> Panel {
    let traces = vec![
        Trace { name: names[0], column: col(fields[0]), color: Color::Cyan, command: false },
        Trace { name: names[1], column: col(fields[1]), color: Color::Yellow, command: false },
    ];
    Panel { title, traces, range, limits }
}

fn panels<S: Driven>(app: &App<S>, b: &Board) -> [Panel; 4] {
    let p = app.session.params();
    let gimbal = b.gimbal_limit_deg;
    let limit = p.lcu.current_limit;
    // Commanded and measured angles: pitch/yaw, or tilt/rock in the expert view.
    let (title, names, fields): (&str, [&'static str; 4], [&'static str; 4]) = if app.expert {
        (
            "tilt / rock (deg)",
            ["tilt cmd", "tilt", "rock cmd", "rock"],
            ["tilt_cmd_deg", "tilt_deg", "rock_cmd_deg", "rock_deg"],
        )
    } else {
        (
            "pitch / yaw (deg)",
            ["pitch cmd", "pitch", "yaw cmd", "yaw"],
            ["pitch_cmd_deg", "pitch_deg", "yaw_cmd_deg", "yaw_deg"],
        )
    };
    // Commands white and light grey, drawn on top of the cyan and yellow measurements.
    let colors = [Color::White, Color::Cyan, Color::Gray, Color::Yellow];
    let angles = Panel {
        title,
        traces: (0..4)
            .map(|k| Trace { name: names[k], column: col(fields[k]), color: colors[k], command: k % 2 == 0 })
            .collect(),
        range: (-gimbal, gimbal),
        limits: vec![(gimbal, "gimbal"), (-gimbal, "")],
    };
    let xsl = p.servovalve.spool_limit;
    let dp = tilt_rock(
        "pressure difference P1−P2 (psi)",
        ["tilt ΔP", "rock ΔP"],
        ["tilt_dp_psi", "rock_dp_psi"],
        (-4000.0, 4000.0),
        vec![],
    );
    let (third, fourth) = match app.channels {
        ChannelSet::CurrentsAndSupply => (
            tilt_rock(
                "servovalve current (mA)",
                ["tilt Ic", "rock Ic"],
                ["tilt_ic_ma", "rock_ic_ma"],
                (-limit * 1.1, limit * 1.1),
                vec![(limit, "limit"), (-limit, "")],
            ),
            tilt_rock(
                "supply pressure (psi)",
                ["tilt Ps", "rock Ps"],
                ["tilt_ps_psi", "rock_ps_psi"],
                (0.0, 4000.0),
                vec![(p.supply.alarm_pressure, "alarm")],
            ),
        ),
        ChannelSet::SpoolsAndFlows => (
            tilt_rock(
                "spool position (in)",
                ["tilt xsv", "rock xsv"],
                ["tilt_xsv_in", "rock_xsv_in"],
                (-0.07, 0.07),
                vec![(xsl, "stop"), (-xsl, "")],
            ),
            tilt_rock(
                "supply flow (cis)",
                ["tilt Qs", "rock Qs"],
                ["tilt_qs_cis", "rock_qs_cis"],
                (-100.0, 500.0),
                vec![],
            ),
        ),
    };
    [angles, dp, third, fourth]
}

/// Draw the whole console.
pub(super) fn draw<S: Driven>(app: &App<S>, f: &mut Frame) {
    let area = f.area();
    let b = app.session.board();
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
    // From 120×40 the full layout; below it (down to 80×24) two charts, a narrower side
    // panel and a shorter log.
    let compact = area.width < COMPACT_BELOW.0 || area.height < COMPACT_BELOW.1;
    let (log_rows, side_cols, count) = if compact { (4, 32, 2) } else { (7, 40, 4) };
    let review_rows = if app.session.timeline().is_some() { 3 } else { 0 };
    let [status, main, timeline, log, cmdline] = Layout::vertical([
        Constraint::Length(1),
        Constraint::Min(10),
        Constraint::Length(review_rows),
        Constraint::Length(log_rows),
        Constraint::Length(1),
    ])
    .areas(area);
    draw_timeline(app, &b, f, timeline);
    let [charts, side] = Layout::horizontal([Constraint::Min(40), Constraint::Length(side_cols)]).areas(main);
    draw_status(app, &b, f, status);
    draw_charts(app, &b, f, charts, count);
    draw_side(app, &b, f, side);
    draw_log(app, &b, f, log);
    draw_cmdline(app, &b, f, cmdline);
    if app.class_view {
        draw_class(app, f, charts);
    } else if b.run_state == RunState::Briefing {
        draw_briefing(&b, f, charts);
    } else if let (true, Some(view)) = (app.campaign_shown, &app.campaign) {
        draw_campaign(view, f, charts);
    } else if let Some(bench) = &app.bench {
        super::bench::draw(app, bench, f, charts);
    } else if app.lesson_view {
        draw_lesson(&b, f, charts);
    }
    if app.help {
        draw_help(f, area);
    }
}

/// The campaign's worksheet over the charts: a row per case, the selection highlighted
/// and kept in view, the sorted column marked, the severity coloured as the heatmap is.
fn draw_campaign(view: &tvc_faces::campaign::CampaignView, f: &mut Frame, area: Rect) {
    use tvc_faces::campaign::SHOWN;
    f.render_widget(Clear, area);
    let header = Row::new(SHOWN.iter().enumerate().map(|(k, (_, h))| {
        let mark = if view.sort.0 == k { if view.sort.1 { " ▼" } else { " ▲" } } else { "" };
        Cell::from(format!("{h}{mark}"))
    }))
    .style(Style::new().bold());
    let visible = usize::from(area.height.saturating_sub(4)).max(1);
    let first = view.selected.saturating_sub(visible.saturating_sub(1));
    let rows = view.order.iter().enumerate().skip(first).take(visible).map(|(k, &r)| {
        let colour = match view.worksheet.severity(r) {
            4 => Color::Red,
            3 => Color::LightRed,
            2 => Color::Yellow,
            _ => Color::Green,
        };
        let cells = view.cells(r).into_iter().enumerate().map(|(c, text)| {
            let cell = Cell::from(text.to_string());
            if c == 4 { cell.style(Style::new().fg(colour)) } else { cell }
        });
        let row = Row::new(cells);
        if k == view.selected { row.style(Style::new().reversed()) } else { row }
    });
    let widths = [
        Constraint::Length(4),
        Constraint::Length(10),
        Constraint::Fill(1),
        Constraint::Length(9),
        Constraint::Length(18),
        Constraint::Length(10),
        Constraint::Fill(2),
    ];
    let title = format!(
        " campaign {}: case {} of {} · ↑ ↓ · s sort · Enter opens · Esc ",
        view.worksheet.plan.scenario.name,
        view.selected + 1,
        view.order.len()
    );
    f.render_widget(Table::new(rows, widths).header(header).block(Block::bordered().title(title)), area);
}

/// A review's timeline: the whole run as a bar, each mark a letter where it falls (F a fault,
/// A an action, ! an alarm, C a criterion's verdict changing), the moment shown under a ▲,
/// and the nearest marks in words.
fn draw_timeline<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect) {
    let Some(tl) = app.session.timeline() else { return };
    if area.height == 0 {
        return;
    }
    let now = b.time;
    let w = usize::from(area.width.saturating_sub(2)).max(10);
    let col = |t: f64| ((t / tl.end.max(1e-9)) * (w - 1) as f64).round().clamp(0.0, (w - 1) as f64) as usize;
    let mut bar: Vec<(char, Style)> = vec![('─', Style::new().dark_gray()); w];
    for m in &tl.marks {
        let (c, style) = match m.kind {
            tvc_core::review::MarkKind::Fault => ('F', Style::new().red().bold()),
            tvc_core::review::MarkKind::Action => ('A', Style::new().green().bold()),
            tvc_core::review::MarkKind::Alarm => ('!', Style::new().yellow()),
            tvc_core::review::MarkKind::Criterion => ('C', Style::new().cyan()),
        };
        let i = col(m.t);
        // A fault or an action outranks an alarm or a verdict in the same cell.
        if !matches!(bar[i].0, 'F' | 'A') {
            bar[i] = (c, style);
        }
    }
    let mut cursor = vec![' '; w];
    cursor[col(now)] = '▲';
    let near = |m: Option<&tvc_core::review::TimelineMark>| {
        m.map_or_else(|| "—".to_string(), |m| format!("{:.3} s {}", m.t, m.text.chars().take(48).collect::<String>()))
    };
    let lines = vec![
        Line::from(bar.into_iter().map(|(c, st)| Span::styled(c.to_string(), st)).collect::<Vec<_>>()),
        Line::from(cursor.into_iter().collect::<String>()).cyan(),
    ];
    let title = format!(
        " review t = {now:.3} / {:.3} s · , {} · . {} · seek T ",
        tl.end,
        near(tl.last_before(now)),
        near(tl.next_after(now))
    );
    let block = Block::new().borders(ratatui::widgets::Borders::TOP).title(title);
    f.render_widget(Paragraph::new(lines).block(block), area);
}

/// A lesson's briefing over the charts, until it is started: the title, the objectives,
/// what will be graded with every tolerance, and what this console may do.
fn draw_briefing(b: &Board, f: &mut Frame, area: Rect) {
    let Some(lesson) = &b.course.lesson else { return };
    let mut lines = vec![
        Line::from(format!("BRIEFING · {}", lesson.title)).bold(),
        Line::from(""),
        Line::styled("objectives", Style::new().bold()),
    ];
    lines.extend(lesson.objectives.iter().map(|o| Line::from(format!("· {o}"))));
    lines.push(Line::from(""));
    lines.push(Line::styled("graded on", Style::new().bold()));
    lines.extend(lesson.goals.iter().map(|(goal, optional)| {
        Line::from(format!("· {goal}{}", if *optional { " (optional: only if it happens)" } else { "" }))
    }));
    lines.push(Line::from("· every action counts: acknowledging blind and guessing switches are flagged"));
    if b.course.sees_schedule && !lesson.instructor_notes.is_empty() {
        lines.push(Line::from(""));
        lines.push(Line::styled("instructor's notes", Style::new().bold()));
        lines.extend(lesson.instructor_notes.iter().map(|n| Line::from(format!("· {n}")).yellow()));
    }
    lines.push(Line::from(""));
    lines.push(Line::from(format!(
        "this console has the {}'s authority{}",
        b.role,
        if b.course.sees_schedule { "" } else { ": faults, freeze, rate and rewind are the instructor's" }
    )));
    lines.push(Line::from("Enter (or :start) begins the lesson").cyan().bold());
    overlay(f, area, lines, " briefing ");
}

/// The instructor's class view: a line per trainee (the followed one marked), and the
/// malfunction menu by category, its cursor's entry ready to go on the command line.
fn draw_class<S: Driven>(app: &App<S>, f: &mut Frame, area: Rect) {
    let Some(r) = app.session.remote() else { return };
    if let Some(text) = &app.records_shown {
        let mut lines = vec![Line::from("the followed trainee's training records · h or Esc closes").dark_gray()];
        lines.extend(text.lines().map(|l| Line::from(l.to_string())));
        overlay(f, area, lines, " training records ");
        return;
    }
    let mut lines = vec![
        Line::from(
            "n N follow next / previous · K take / give back control · ↑ ↓ Enter a malfunction · h records · k closes",
        )
        .dark_gray(),
    ];
    for (i, row) in r.class().iter().enumerate() {
        let mark = if i == r.selected() { "▶" } else { " " };
        let line = Line::from(format!(
            "{mark} {:8} {:22} {:6.1} s {:8} {:16} alarms {} · {} commands · {} on{}",
            row.trainee.chars().take(8).collect::<String>(),
            row.lesson.chars().take(22).collect::<String>(),
            row.time,
            row.state,
            row.grade.chars().take(16).collect::<String>(),
            row.alarms,
            row.control,
            row.clients,
            if row.progress.is_empty() { String::new() } else { format!(" · {}", row.progress) },
        ));
        lines.push(if row.alarms > 0 {
            line.red()
        } else if i == r.selected() {
            line.bold()
        } else {
            line
        });
    }
    if r.class().is_empty() {
        lines.push(Line::from("(the class arrives twice a second)").dark_gray());
    }
    lines.push(Line::from(""));
    lines.push(Line::styled(
        "malfunctions (Enter puts it on the command line to fire now, or to arm)",
        Style::new().bold(),
    ));
    let menu = tvc_core::malfunctions();
    // As many entries as fit, around the cursor.
    let room = usize::from(area.height.saturating_sub(4)).saturating_sub(lines.len() + 2).max(3);
    let first = app.menu.saturating_sub(room / 2).min(menu.len().saturating_sub(room));
    let mut category = "";
    for (i, (cat, fault)) in menu.iter().enumerate().skip(first).take(room) {
        if *cat != category {
            category = cat;
            lines.push(Line::from(format!("  {cat}")).dark_gray());
        }
        let line = Line::from(format!("  {} {fault}", if i == app.menu { "›" } else { " " }));
        lines.push(if i == app.menu { line.yellow().bold() } else { line });
    }
    let title = format!(" class · following {} ", r.sessions().get(r.selected()).map_or("—", String::as_str));
    overlay(f, area, lines, &title);
}

/// A bordered box over the top of `area`, as tall as its wrapped lines (within the area).
fn overlay(f: &mut Frame, area: Rect, lines: Vec<Line<'_>>, title: &str) {
    let w = area.width.saturating_sub(4).max(20);
    let inner = usize::from(w.saturating_sub(2)).max(1);
    let rows: usize = lines.iter().map(|l| l.width().div_ceil(inner).max(1)).sum();
    let h = u16::try_from(rows + 2).unwrap_or(u16::MAX).min(area.height.saturating_sub(2));
    let rect = Rect { x: area.x + (area.width - w) / 2, y: area.y + 1, width: w, height: h };
    f.render_widget(Clear, rect);
    f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title(title)), rect);
}

/// The lesson over the charts: what it is, how far it has run, its objectives, each
/// criterion with its state and figure, the last note and (for the instructor) the armed
/// malfunctions and the instructor's notes.
fn draw_lesson(b: &Board, f: &mut Frame, area: Rect) {
    let Some(info) = &b.course.scenario else { return };
    let Some(lesson) = &b.course.lesson else { return };
    let mut lines = vec![
        Line::from(lesson.title.clone()).bold(),
        Line::from(if b.course.sees_schedule {
            format!("{}: {}", info.name, info.description)
        } else {
            info.name.clone()
        })
        .dark_gray(),
        Line::from(format!("t {:.1} / {:.1} s{}", b.time, info.duration, if info.ended { " · ended" } else { "" })),
        Line::from(""),
        Line::styled("objectives", Style::new().bold()),
    ];
    lines.extend(lesson.objectives.iter().map(|o| Line::from(format!("· {o}"))));
    lines.push(Line::from(""));
    lines.push(Line::styled("criteria", Style::new().bold()));
    lines.extend(criteria_lines(b));
    if let Some((t, note)) = &b.note {
        lines.push(Line::from(""));
        lines.push(Line::from(format!("note at {t:.1} s: {note}")).cyan());
    }
    if b.course.sees_schedule {
        let armed = &b.course.armed;
        if !armed.is_empty() {
            lines.push(Line::from(""));
            lines.push(Line::styled("armed malfunctions (disarm ID)", Style::new().bold()));
            lines.extend(armed.iter().map(|(n, tr)| Line::from(format!("#{n}: {tr}")).yellow()));
        }
        if !lesson.instructor_notes.is_empty() {
            lines.push(Line::from(""));
            lines.push(Line::styled("instructor's notes", Style::new().bold()));
            lines.extend(lesson.instructor_notes.iter().map(|n| Line::from(format!("· {n}")).yellow()));
        }
    }
    overlay(f, area, lines, " lesson (l closes) ");
}

/// The criteria with their state, and the grade when the lesson is over.
fn criteria_lines(b: &Board) -> Vec<Line<'static>> {
    let Some(criteria) = &b.course.criteria else {
        return vec![Line::from("no criteria: this lesson is not graded").dark_gray()];
    };
    let mut lines: Vec<Line<'static>> = criteria
        .iter()
        .map(|(summary, verdict)| {
            let style = match verdict {
                Verdict::Passed => Style::new().green(),
                Verdict::Failed => Style::new().red().add_modifier(Modifier::BOLD),
                Verdict::Watching => Style::new().yellow(),
                Verdict::Waiting | Verdict::NotApplicable => Style::new().dark_gray(),
            };
            Line::styled(summary.clone(), style)
        })
        .collect();
    if let Some((passed, line)) = b.course.outcome.clone() {
        let style = if passed { Style::new().green() } else { Style::new().red() };
        lines.push(Line::styled(line, style.add_modifier(Modifier::BOLD)));
    }
    lines
}

fn draw_status<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect) {
    let state = match b.run_state {
        RunState::Halted => Span::styled(" HALTED ", Style::new().black().on_red()),
        RunState::Briefing => Span::styled(" BRIEFING ", Style::new().black().on_cyan()),
        RunState::Frozen => Span::styled(" FROZEN ", Style::new().black().on_yellow()),
        RunState::Running => Span::styled(" RUN ", Style::new().black().on_green()),
    };
    let rec = match &b.recording {
        Some(path) => Span::styled(format!(" ● REC {path} "), Style::new().white().on_red()),
        None => Span::raw(""),
    };
    let alarm = if b.unacknowledged > 0 {
        Span::styled(format!(" {} ALARM ", b.unacknowledged), Style::new().black().on_red().bold())
    } else {
        Span::raw("")
    };
    let scenario = match &b.course.scenario {
        Some(sc) => Span::styled(
            format!(
                " {} {:.1}/{:.1} s{} ",
                sc.name,
                b.time.min(sc.duration.max(b.time)),
                sc.duration,
                if sc.ended { " END" } else { "" }
            ),
            Style::new().black().on_white(),
        ),
        None => Span::raw(""),
    };
    // On a server's session: where, who commands it, and the link's round trip (or trouble).
    let link = match app.session.remote() {
        Some(r) => {
            let control = b.control.as_deref().map_or(String::new(), |c| format!(" · {c} commands"));
            let style = match r.link() {
                tvc_net::Link::Connected { .. } => Style::new().black().on_blue(),
                _ => Style::new().white().on_red().bold(),
            };
            Span::styled(format!(" {}{control} ", r.link_line()), style)
        }
        None => Span::raw(""),
    };
    let line = Line::from(vec![
        Span::styled(" TVC ", Style::new().black().on_cyan().bold()),
        state,
        scenario,
        link,
        Span::raw(format!(
            " t {:9.3} s │ rate {} │ lag {:5.1} ms │ {} │ {} │ {:4.0} fps ",
            b.time,
            b.rate,
            b.lag_ms,
            b.params_name,
            b.controller.name(),
            app.fps
        )),
        alarm,
        rec,
        Span::styled("  ? help", Style::new().dark_gray()),
    ]);
    f.render_widget(Paragraph::new(line), area);
}

fn draw_charts<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect, count: usize) {
    let h = app.session.history();
    let latest = h.latest().map_or(b.time, |r| r[0]);
    let (t0, t_end) = app.charts.range(latest);
    let paused = app.charts.paused();
    let all = panels(app, b);
    // The compact layout keeps the angles and the third chart (currents, or spools).
    let shown: Vec<&Panel> = if count >= 4 { all.iter().collect() } else { vec![&all[0], &all[2]] };
    let areas = Layout::vertical(vec![Constraint::Ratio(1, shown.len() as u32); shown.len()]).split(area);
    for (panel, rect) in shown.into_iter().zip(areas.iter()) {
        let buckets = usize::from(rect.width.saturating_sub(10)) * 2;
        let data: Vec<Vec<(f64, f64)>> =
            panel.traces.iter().map(|t| trace(app, t.column, t0, t_end, buckets)).collect();
        let (lo, hi) = if app.autoscale { autoscaled(&data, panel.range) } else { panel.range };
        // The legend's values: at the cursor while paused, the latest while running.
        let at = if paused { app.charts.cursor().unwrap_or(t_end) } else { latest };
        let value = |c: usize| -> String {
            match value_at(app, c, at) {
                // A digit more than the axis: a legend is read for the value itself.
                Some((a, b)) if (a - b).abs() > 1e-12 => {
                    format!("{}…{}", value_label(a, (hi - lo) / 10.0), value_label(b, (hi - lo) / 10.0))
                }
                Some((a, _)) => value_label(a, (hi - lo) / 10.0),
                None => "—".into(),
            }
        };
        let names: Vec<String> = panel.traces.iter().map(|t| format!("{} {}", t.name, value(t.column))).collect();
        let limit_lines: Vec<[(f64, f64); 2]> =
            panel.limits.iter().filter(|(v, _)| *v >= lo && *v <= hi).map(|(v, _)| [(t0, *v), (t_end, *v)]).collect();
        let cursor_line: Vec<(f64, f64)> =
            if paused { (0..=8).map(|k| (at, lo + (hi - lo) * f64::from(k) / 8.0)).collect() } else { Vec::new() };
        let datasets = datasets(panel, &data, &limit_lines, paused.then_some(cursor_line.as_slice()));
        let mut block = Block::bordered().title(legend_title(panel, &names));
        if paused {
            block = block.title_bottom(Line::styled(
                format!(" PAUSED · cursor {at:.3} s · ← → cursor, Shift+← → scroll, Home start, End live "),
                Style::new().magenta(),
            ));
        }
        let chart = Chart::new(datasets)
            .block(block)
            .x_axis(
                ChartAxis::default()
                    .bounds([t0, t_end])
                    .labels([
                        value_label(t0, app.charts.window()),
                        format!("{} s", value_label(t_end, app.charts.window())),
                    ])
                    .style(Style::new().gray()),
            )
            .y_axis(
                ChartAxis::default()
                    .bounds([lo, hi])
                    .labels([value_label(lo, hi - lo), value_label(hi, hi - lo)])
                    .style(Style::new().gray()),
            )
            .legend_position(None);
        f.render_widget(chart, *rect);
    }
}

/// A chart's lines: its limits in red, the traces (measured first, commands last, so that a
/// command tracked well stays visible on top) and, while paused, the cursor.
fn datasets<'a>(
    panel: &Panel,
    data: &'a [Vec<(f64, f64)>],
    limits: &'a [[(f64, f64); 2]],
    cursor: Option<&'a [(f64, f64)]>,
) -> Vec<Dataset<'a>> {
    let line = |style: Style, points: &'a [(f64, f64)]| {
        Dataset::default().marker(Marker::Braille).graph_type(GraphType::Line).style(style).data(points)
    };
    let mut sets: Vec<Dataset> = limits
        .iter()
        .map(|l| Dataset::default().marker(Marker::Dot).graph_type(GraphType::Line).style(Style::new().red()).data(l))
        .collect();
    let mut order: Vec<usize> = (0..panel.traces.len()).collect();
    order.sort_by_key(|k| panel.traces[*k].command);
    sets.extend(order.into_iter().map(|k| line(Style::new().fg(panel.traces[k].color), &data[k])));
    if let Some(c) = cursor {
        sets.push(line(Style::new().magenta(), c));
    }
    sets
}

/// The range a chart autoscales to: its data's, padded by a tenth (the panel's fixed range
/// when there is no data yet).
fn autoscaled(data: &[Vec<(f64, f64)>], range: (f64, f64)) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in data.iter().flatten() {
        lo = lo.min(p.1);
        hi = hi.max(p.1);
    }
    if !lo.is_finite() {
        return range;
    }
    let pad = ((hi - lo) * 0.1).max(1e-3 * (range.1 - range.0));
    (lo - pad, hi + pad)
}

/// The legend is the title line: each trace's name in its colour with its value, so it never
/// hides a trace and always fits a short chart.
fn legend_title(panel: &Panel, names: &[String]) -> Line<'static> {
    let mut title = vec![Span::raw(format!(" {} ", panel.title))];
    for (t, name) in panel.traces.iter().zip(names) {
        let mark = if t.command { "┄ " } else { "━ " };
        title.push(Span::styled(format!("{mark}{name}  "), Style::new().fg(t.color)));
    }
    Line::from(title)
}

/// A command as short as the commands panel needs it, unit included.
fn short_waveform(w: &Waveform, unit: &str) -> String {
    let off = if w.offset == 0.0 { String::new() } else { format!(" on {:+.3}", w.offset) };
    match w.shape {
        Shape::Hold => format!("hold {:+.3} {unit}", w.offset),
        Shape::Step => format!("step {:+.3} {unit} at {:.2} s{off}", w.amplitude, w.start),
        Shape::Sine => format!("sine ±{:.3} {unit} {:.2} Hz{off}", w.amplitude, w.frequency),
        Shape::Square => format!("square ±{:.3} {unit} {:.2} Hz{off}", w.amplitude, w.frequency),
        Shape::Pulse => format!("pulse {:+.3} {unit} {:.3} s{off}", w.amplitude, w.width),
    }
}

fn draw_side<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect) {
    let [sys, cmds, faults, alarms] =
        Layout::vertical([Constraint::Length(8), Constraint::Length(6), Constraint::Length(8), Constraint::Min(3)])
            .areas(area);
    let latest = app.session.history().latest().copied();
    let last = |name: &str| latest.map_or(0.0, |r| r[col(name)]);
    f.render_widget(Paragraph::new(system_lines(b, &last)).block(Block::bordered().title(" system ")), sys);
    f.render_widget(
        Paragraph::new(command_lines(b, app.expert, &last)).block(Block::bordered().title(" commands ")),
        cmds,
    );
    f.render_widget(Paragraph::new(fault_lines(b)).block(Block::bordered().title(" faults ")), faults);
    let lesson = lesson_lines(b);
    let alarms = if lesson.is_empty() {
        alarms
    } else {
        // A row a line, cut at the edge: every criterion stays in view under the title (the
        // lesson view, `l`, has them in full).
        let h = u16::try_from(lesson.len() + 2).unwrap_or(u16::MAX).min(alarms.height.saturating_sub(3));
        let [top, rest] = Layout::vertical([Constraint::Length(h), Constraint::Min(3)]).areas(alarms);
        let title = if b.course.sees_schedule { " lesson · armed " } else { " lesson " };
        f.render_widget(Paragraph::new(lesson).block(Block::bordered().title(title)), top);
        rest
    };
    f.render_widget(Paragraph::new(alarm_lines(b)).block(Block::bordered().title(" alarms (a: acknowledge) ")), alarms);
}

/// The system box: controller, supply and selector valve, supply pressures, the motor.
fn system_lines(b: &Board, last: &dyn Fn(&str) -> f64) -> Vec<Line<'static>> {
    let motor =
        if b.motor_firing { format!("motor time {:.1} s", b.motor_time) } else { "idle motor (test stand)".into() };
    let describe = &b.supply.route;
    let route = describe.split_once(" rock").unwrap_or((describe.as_str(), ""));
    vec![
        Line::from(vec![Span::raw("controller "), Span::styled(b.controller.name(), Style::new().bold())]),
        Line::from(format!("supply {}", b.supply.kind.name())),
        // The selector valve's routing on two lines: "rock←none (decaying)" fits either way.
        Line::from(format!("selector {}", route.0)),
        Line::from(format!("         rock{}", route.1)),
        Line::from(format!("Ps {:.0} / {:.0} psi", last("tilt_ps_psi"), last("rock_ps_psi"))),
        Line::from(motor),
    ]
}

/// The commands box: pitch and yaw, and tilt or rock whenever they carry a command (a
/// scenario stepping rock shows it, not "pitch hold 0" alone), or always for an expert.
fn command_lines(b: &Board, expert: bool, last: &dyn Fn(&str) -> f64) -> Vec<Line<'static>> {
    let ch = |x: Channel| Line::from(format!("{:5} {}", x.name(), short_waveform(b.command(x), x.unit())));
    let in_use = |x: Channel| *b.command(x) != Waveform::hold(0.0);
    let mut lines: Vec<Line> = vec![ch(Channel::Pitch), ch(Channel::Yaw)];
    for x in [Channel::Tilt, Channel::Rock] {
        if expert || in_use(x) {
            lines.push(ch(x));
        }
    }
    if lines.len() < 4 {
        lines.push(Line::from(format!("meas pitch {:+.3}° yaw {:+.3}°", last("pitch_deg"), last("yaw_deg"))));
    }
    lines
}

/// The faults box: torque motors and pumps (red when any is lost), the failed transducers.
fn fault_lines(b: &Board) -> Vec<Line<'static>> {
    let tm = b.torque_motors;
    let pump = |i: usize| if b.supply.pump_failed[i] { "FAILED" } else { "ok" };
    let mut lines = vec![
        {
            let line = Line::from(format!("torque motors tilt {}/3 rock {}/3", tm[0], tm[1]));
            if tm.iter().any(|n| *n < 3) { line.red() } else { line }
        },
        {
            let line = Line::from(format!("pump A {}  pump B {}", pump(0), pump(1)));
            if b.supply.pump_failed.iter().any(|f| *f) { line.red() } else { line }
        },
    ];
    lines.extend(b.sensing.transducer_faults.iter().map(|l| Line::from(l.clone()).yellow()));
    if lines.len() == 2 {
        lines.push(Line::from("transducers all healthy"));
    }
    lines
}

/// The lesson box (title, criteria, the last note, the armed malfunctions for a role that
/// sees them, the objectives): empty when there is nothing to show.
fn lesson_lines(b: &Board) -> Vec<Line<'static>> {
    let mut lines: Vec<Line> = Vec::new();
    let objectives = b.course.lesson.as_ref();
    if let Some(l) = objectives {
        lines.push(Line::from(l.title.clone()).bold());
    }
    if b.course.criteria.is_some() {
        lines.extend(criteria_lines(b));
    }
    if let Some((t, note)) = &b.note {
        lines.push(Line::from(format!("{t:.1} s: {note}")).cyan());
    }
    if b.course.sees_schedule {
        for (n, tr) in &b.course.armed {
            lines.push(Line::from(format!("armed #{n}: {tr}")).yellow());
        }
    }
    // The objectives last: the criteria say the same in figures, and must stay in view.
    if let Some(l) = objectives {
        lines.extend(l.objectives.iter().map(|o| Line::from(format!("· {o}")).dark_gray()));
    }
    lines
}

/// The alarms, newest first by the time each rose, with its state in words.
fn alarm_lines(b: &Board) -> Vec<Line<'static>> {
    if b.alarms.is_empty() {
        return vec![Line::from("none").dark_gray()];
    }
    let mut list: Vec<_> = b.alarms.iter().collect();
    list.sort_by(|a, b| b.raised.total_cmp(&a.raised));
    list.into_iter()
        .map(|a| {
            let (style, state) = match (a.active, a.acknowledged) {
                (true, false) => (Style::new().white().on_red().add_modifier(Modifier::BOLD), "ACTIVE"),
                (false, false) => (Style::new().black().on_yellow(), "cleared, unack"),
                (true, true) => (Style::new().red(), "active, ack"),
                (false, true) => (Style::new().dark_gray(), "cleared"),
            };
            Line::styled(format!("{:8.3} {state}: {}", a.raised, a.kind), style)
        })
        .collect()
}

fn draw_log<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect) {
    let rows = usize::from(area.height.saturating_sub(2));
    // Repeats collapsed, filtered, scrolled back `log_scroll` lines from the newest.
    let all = tvc_core::log::collapsed(app.session.event_log(), app.log_filter, 5_000, b.course.sees_schedule);
    let end = all.len().saturating_sub(app.log_scroll.min(all.len().saturating_sub(1)));
    let mut lines: Vec<Line> = all[end.saturating_sub(rows)..end]
        .iter()
        .map(|l| {
            let style = if l.text.starts_with("ALARM") {
                Style::new().red()
            } else if l.text.starts_with("operator:") {
                Style::new().green()
            } else {
                Style::new()
            };
            Line::styled(l.to_string(), style)
        })
        .collect();
    if lines.is_empty() {
        lines.push(Line::from("no events yet").dark_gray());
    }
    let back = all.len() - end;
    let title = format!(
        " event log: {}{} (g filter, {{ }} scroll) ",
        app.log_filter.name(),
        if back > 0 { format!(", {back} newer below") } else { String::new() }
    );
    f.render_widget(Paragraph::new(lines).block(Block::bordered().title(title)), area);
}

fn draw_cmdline<S: Driven>(app: &App<S>, b: &Board, f: &mut Frame, area: Rect) {
    let line = match &app.input {
        Some(s) => Line::from(vec![
            Span::styled(":", Style::new().cyan().bold()),
            Span::raw(s.clone()),
            Span::styled("█", Style::new().cyan()),
        ]),
        None => match &b.message {
            Some(m) if m.starts_with("refused") => Line::styled(m.clone(), Style::new().yellow()),
            Some(m) => Line::from(m.clone()),
            None => Line::styled("press : to type a command, ? for help", Style::new().dark_gray()),
        },
    };
    f.render_widget(Paragraph::new(line), area);
}

fn draw_help(f: &mut Frame, area: Rect) {
    let w = 110.min(area.width.saturating_sub(4));
    // The keys, a blank line, a heading, the command language wrapped (with slack for word
    // breaks), the border.
    let wrapped = Session::help().chars().count() / usize::from(w.saturating_sub(2).max(1)) + 2;
    let keys = tvc_core::bindings::help(true);
    let h = (keys.len() as u16 + 4 + u16::try_from(wrapped).unwrap_or(u16::MAX)).min(area.height.saturating_sub(2));
    let rect = Rect { x: area.x + (area.width - w) / 2, y: area.y + (area.height - h) / 2, width: w, height: h };
    let mut lines: Vec<Line> = keys
        .iter()
        .map(|(k, d)| Line::from(vec![Span::styled(format!("{k:>11}  "), Style::new().cyan().bold()), Span::raw(*d)]))
        .collect();
    lines.push(Line::from(""));
    lines.push(Line::styled("commands:", Style::new().bold()));
    lines.push(Line::from(Session::help()));
    f.render_widget(Clear, rect);
    f.render_widget(Paragraph::new(lines).wrap(Wrap { trim: false }).block(Block::bordered().title(" help ")), rect);
}

impl<S: Driven> App<S> {
    /// Draw the console into a frame.
    pub fn draw(&self, f: &mut Frame) {
        draw(self, f);
    }
}
