//! The panels around the main area: the status bar, the commands (waveform form, nudges,
//! command line, controller, supply, run controls) and the faults. Every action is the same
//! session call the terminal console makes.

use egui::{Color32, RichText};
use tvc_core::Axis;
use tvc_core::RunState;
use tvc_core::Verdict;
use tvc_core::bindings::ViewChange;
use tvc_core::control::sensing::{SensorFault, Transducer};
use tvc_core::{Board, Command, Fault};
use tvc_faces::Driven;

use crate::console::{Console, Pane, Tab};

mod commands;

pub use commands::{CommandForm, CommandsPanel};

/// The command line's widget id (focused by `:`).
pub const COMMAND_LINE: &str = "command-line";

/// The key help: the consoles' one table, as this face has it, and the charts' mouse.
pub fn key_help(ui: &mut egui::Ui) {
    egui::Grid::new("key-help").num_columns(2).striped(true).show(ui, |ui| {
        for (keys, what) in tvc_core::bindings::help(false) {
            ui.monospace(keys);
            ui.label(what);
            ui.end_row();
        }
    });
    ui.label("Charts: right-drag to box-zoom (pauses), double-click for live; click a legend entry to hide a trace.");
}

pub(crate) const OK: Color32 = Color32::from_rgb(90, 200, 110);
pub(crate) const BAD: Color32 = Color32::from_rgb(240, 90, 80);
const WARN: Color32 = Color32::from_rgb(240, 180, 40);

/// The status bar: run state, time, scenario, rate and lag, frame timing, configuration,
/// controller, supply, selector valve, motor time, the alarm badge, recording.
#[derive(Debug, Default)]
pub struct StatusBar;

impl Pane for StatusBar {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        let b = c.board;
        ui.horizontal_wrapped(|ui| {
            let (word, color) = match b.run_state {
                RunState::Running => ("● RUNNING", OK),
                RunState::Frozen => ("■ FROZEN", WARN),
                RunState::Halted => ("■ HALTED", BAD),
                RunState::Briefing => ("◆ BRIEFING", WARN),
            };
            ui.label(RichText::new(word).color(color).strong());
            ui.separator();
            // On a server's session: where, who commands it, the round trip (or the trouble).
            if let Some(r) = c.session.remote() {
                let connected = matches!(r.link(), tvc_net::Link::Connected { .. });
                let colour = if connected { OK } else { BAD };
                // Without the frame timing (an image snapshot) no address or round trip
                // either: they change from run to run.
                let text = match c.timing {
                    Some(_) => r.link_line(),
                    None if connected => format!("{} · connected", r.seat().name()),
                    None => r.link_line(),
                };
                ui.label(RichText::new(text).color(colour).strong());
                if let Some(control) = &b.control {
                    ui.label(format!("{control} commands"));
                }
                ui.separator();
            }
            ui.label(format!("t = {:.3} s", b.time));
            ui.separator();
            if let Some(sc) = &b.course.scenario {
                let text = format!(
                    "scenario {}: {:.1} / {:.1} s{}",
                    sc.name,
                    b.time,
                    sc.duration,
                    if sc.ended { " (ended)" } else { "" }
                );
                ui.label(RichText::new(text).strong()).on_hover_text(&sc.description);
                ui.separator();
            }
            ui.label(format!("rate {}  lag {:.1} ms", b.rate, b.lag_ms));
            ui.separator();
            if let Some(timing) = c.timing {
                ui.label(format!("{:.0} fps  ui {:.2} ms", timing.fps, timing.ui_mean * 1e3));
                ui.separator();
            }
            ui.label(format!("config {}", b.params_name));
            ui.separator();
            ui.label(format!("controller {}", b.controller.name()));
            ui.separator();
            ui.label(format!("supply {}", b.supply.kind.name()));
            ui.separator();
            ui.label(format!("selector valve {}", b.supply.route));
            ui.separator();
            if b.motor_firing {
                ui.label(format!("motor time {:.2} s", b.motor_time));
                ui.separator();
            }
            let unack = b.unacknowledged;
            let badge = if unack > 0 {
                RichText::new(format!("{unack} alarm{}", if unack == 1 { "" } else { "s" }))
                    .color(Color32::BLACK)
                    .background_color(BAD)
            } else {
                RichText::new("no alarms").color(OK)
            };
            if ui.button(badge).on_hover_text("show the alarm table").clicked() {
                c.prefs.tab = Tab::Alarms;
            }
            ui.separator();
            match &b.recording {
                Some(path) => ui.label(RichText::new(format!("● REC {path} ({} rows)", b.recorded_rows)).color(BAD)),
                None => ui.label("not recording"),
            };
        });
        if let Some(h) = &b.halt {
            ui.colored_label(BAD, format!("ALARM {h}: reset to go on"));
        }
    }
}

/// The chart controls above the charts: pause, scroll, zoom, the lower charts' channels and
/// the scroll-back slider.
#[derive(Debug, Default)]
pub struct ChartControls;

impl Pane for ChartControls {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, app: &mut Console<'_, S>) {
        let now = app.session.time();
        let span = (app.session.history().start().unwrap_or(0.0), now);
        // The buttons are the keys' own moves (`p`, Home, Shift+← →, the wheel).
        let mut key = None;
        ui.horizontal_wrapped(|ui| {
            let paused = app.chart_view.time.paused();
            if ui.button(if paused { "follow live" } else { "pause charts" }).clicked() {
                key = Some(ViewChange::ToggleChartPause);
            }
            if ui.button("|◀ start").clicked() {
                key = Some(ViewChange::ChartsToStart);
            }
            if ui.button("◀ back").clicked() {
                key = Some(ViewChange::Scroll(-0.25));
            }
            if ui.button("forward ▶").clicked() {
                key = Some(ViewChange::Scroll(0.25));
            }
            if ui.button("narrower").clicked() {
                key = Some(ViewChange::Zoom(0.5));
            }
            if ui.button("wider").clicked() {
                key = Some(ViewChange::Zoom(2.0));
            }
            if ui.button("reset zoom").clicked() {
                app.chart_view.reset();
            }
            ui.label(format!("window {} s", crate::charts::fmt_value(app.chart_view.time.window())));
            let lower = &mut app.prefs.lower;
            ui.selectable_value(lower, crate::charts::LowerChannels::CurrentsAndPressures, "currents, pressures");
            ui.selectable_value(lower, crate::charts::LowerChannels::SpoolsAndFlows, "spools, flows");
        });
        if let Some(k) = key
            && let Ok(Some(said)) = app.chart_view.time.key(k, span)
        {
            app.session.tell(said);
        }
        // Scroll-back over the whole session: the end of the window, from the start to now.
        let time = &mut app.chart_view.time;
        let lo = (span.0 + time.window()).min(now);
        if now > lo {
            let mut end = time.end().unwrap_or(now);
            let l = ui.label("chart end");
            let r = ui
                .add(
                    egui::Slider::new(&mut end, lo..=now)
                        .suffix(" s")
                        .show_value(true)
                        .custom_formatter(|x, _| format!("{x:.2}")),
                )
                .labelled_by(l.id);
            if r.changed() {
                time.pause_at(end, span);
            }
        }
    }
}

/// The faults panel: the lesson and its last note, the armed malfunctions, then the faults.
#[derive(Debug, Default)]
pub struct FaultsPanel;

impl Pane for FaultsPanel {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        let expert = c.prefs.expert;
        faults(ui, c.session, c.board, expert);
    }
}

/// The colour of a debrief mark on a live chart: red a fault, green an action, orange an
/// alarm (the debrief's own colours).
#[must_use]
pub fn mark_colour(kind: tvc_faces::debrief::MarkKind) -> Color32 {
    match kind {
        tvc_faces::debrief::MarkKind::Fault => Color32::from_rgb(210, 30, 30),
        tvc_faces::debrief::MarkKind::Operator => Color32::from_rgb(20, 150, 50),
        tvc_faces::debrief::MarkKind::Alarm => Color32::from_rgb(230, 140, 0),
    }
}

/// A review's timeline: the whole run as a strip with every mark (red a fault, green an
/// action, orange an alarm, blue a criterion's verdict), the moment shown as a cursor; a
/// click or a drag on the strip seeks there, the buttons step from mark to mark. The
/// command to run, if one was asked for.
pub fn timeline<S: Driven>(ui: &mut egui::Ui, session: &S) -> Option<Command> {
    let tl = session.timeline()?;
    let now = session.time();
    let mut command = None;
    ui.horizontal(|ui| {
        ui.label(RichText::new(format!("review t = {now:.3} / {:.3} s", tl.end)).strong());
        if ui.button("◀ previous mark (,)").clicked() {
            command = Some(Command::Mark(false));
        }
        if ui.button("next mark (.) ▶").clicked() {
            command = Some(Command::Mark(true));
        }
        let near = tl.last_before(now + 1e-6).map_or(String::new(), |m| format!("{:.3} s {}", m.t, m.text));
        ui.label(near);
    });
    let width = ui.available_width();
    let (rect, response) = ui.allocate_exact_size(egui::vec2(width, 34.0), egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, ui.visuals().extreme_bg_color);
    let x = |t: f64| rect.left() + (t / tl.end.max(1e-9)).clamp(0.0, 1.0) as f32 * rect.width();
    // Alarms and verdicts first, faults and actions over them (what caused them stays seen).
    let under = |m: &&tvc_core::review::TimelineMark| {
        matches!(m.kind, tvc_core::review::MarkKind::Alarm | tvc_core::review::MarkKind::Criterion)
    };
    let ordered = tl.marks.iter().filter(under).chain(tl.marks.iter().filter(|m| !under(m)));
    for m in ordered {
        let colour = match m.kind {
            tvc_core::review::MarkKind::Fault => BAD,
            tvc_core::review::MarkKind::Action => OK,
            tvc_core::review::MarkKind::Alarm => WARN,
            tvc_core::review::MarkKind::Criterion => Color32::from_rgb(120, 200, 240),
        };
        let xm = x(m.t);
        painter.line_segment([egui::pos2(xm, rect.top() + 4.0), egui::pos2(xm, rect.bottom() - 4.0)], (2.0, colour));
    }
    let xc = x(now);
    painter.line_segment([egui::pos2(xc, rect.top()), egui::pos2(xc, rect.bottom())], (2.0, Color32::WHITE));
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, "review timeline"));
    if (response.clicked() || response.drag_stopped())
        && let Some(p) = response.interact_pointer_pos()
    {
        let t = f64::from((p.x - rect.left()) / rect.width().max(1.0)) * tl.end;
        command = Some(Command::Seek((t * 1000.0).round() / 1000.0));
    }
    command
}

/// A lesson's briefing: the title, the objectives, what is graded with every tolerance,
/// this console's authority; true when the start button was pressed.
pub fn briefing(ui: &mut egui::Ui, b: &Board) -> bool {
    let Some(lesson) = &b.course.lesson else { return false };
    ui.heading(&lesson.title);
    ui.label(RichText::new("objectives").strong());
    for o in &lesson.objectives {
        ui.label(format!("· {o}"));
    }
    ui.label(RichText::new("graded on").strong());
    for (goal, optional) in &lesson.goals {
        ui.label(format!("· {goal}{}", if *optional { " (optional: only if it happens)" } else { "" }));
    }
    ui.label("· every action counts: acknowledging blind and guessing switches are flagged");
    if b.course.sees_schedule && !lesson.instructor_notes.is_empty() {
        ui.label(RichText::new("instructor's notes").strong());
        for n in &lesson.instructor_notes {
            ui.colored_label(WARN, format!("· {n}"));
        }
    }
    ui.separator();
    ui.label(format!(
        "this console has the {}'s authority{}",
        b.role,
        if b.course.sees_schedule { "" } else { ": faults, freeze, rate and rewind are the instructor's" }
    ));
    ui.button("start the lesson (Enter)").clicked()
}

fn faults<S: Driven>(ui: &mut egui::Ui, session: &mut S, b: &Board, expert: bool) {
    lesson_status(ui, b);
    let mut command = schedule(ui, b);
    ui.heading("faults");
    // What this seat may not do is shown, greyed, not offered to be refused.
    let may = !b.withheld.contains(&tvc_core::Privilege::Faults);
    if !may {
        ui.label(RichText::new(tvc_core::Privilege::Faults.reason()).weak().italics());
    }
    ui.add_enabled_ui(may, |ui| {
        for axis in [Axis::Tilt, Axis::Rock] {
            command = torque_motors(ui, b, axis).or(command.take());
        }
        ui.separator();
        command = pumps(ui, b).or(command.take());
        ui.separator();
        command = transducers(ui, b).or(command.take());
    });
    if expert {
        ui.separator();
        ui.label("Open-loop currents: choose the open_loop controller and the tilt_current / rock_current channels.");
    }
    if let Some(c) = command {
        let _reply = session.execute(c); // answered on the message line
    }
}

/// The lesson's title and objectives, its criteria coloured by verdict, and the last note.
fn lesson_status(ui: &mut egui::Ui, b: &Board) {
    if let Some(l) = &b.course.lesson {
        ui.heading(format!("lesson: {}", l.title));
        for o in &l.objectives {
            ui.label(format!("· {o}"));
        }
    }
    if let Some(criteria) = &b.course.criteria {
        ui.label(RichText::new("criteria").strong());
        for (summary, verdict) in criteria {
            let colour = match verdict {
                Verdict::Passed => OK,
                Verdict::Failed => BAD,
                Verdict::Watching => WARN,
                Verdict::Waiting | Verdict::NotApplicable => ui.visuals().weak_text_color(),
            };
            ui.colored_label(colour, summary);
        }
        if let Some((passed, line)) = &b.course.outcome {
            ui.colored_label(if *passed { OK } else { BAD }, RichText::new(line).strong());
        }
        ui.separator();
    }
    if let Some((t, note)) = &b.note {
        ui.colored_label(Color32::from_rgb(120, 200, 240), format!("{t:.1} s: {note}"));
    }
}

/// The instructor's notes and the armed malfunctions, each with its disarm button. The
/// schedule is the instructor's: a trainee's console shows neither.
fn schedule(ui: &mut egui::Ui, b: &Board) -> Option<Command> {
    let mut command = None;
    let armed: Vec<(usize, String)> = if b.course.sees_schedule { b.course.armed.clone() } else { Vec::new() };
    if let Some(l) = b.course.lesson.as_ref().filter(|_| b.course.sees_schedule)
        && !l.instructor_notes.is_empty()
    {
        ui.label(RichText::new("instructor's notes").strong());
        for n in &l.instructor_notes {
            ui.colored_label(WARN, format!("· {n}"));
        }
    }
    if !armed.is_empty() {
        ui.label(RichText::new("armed malfunctions").strong());
        for (n, text) in armed {
            ui.horizontal_wrapped(|ui| {
                if ui.button(format!("disarm #{n}")).clicked() {
                    command = Some(Command::Disarm(n));
                }
                ui.colored_label(WARN, text);
            });
        }
        ui.separator();
    }
    command
}

/// An axis's servovalve: how many of its three torque motors work, one button per count.
fn torque_motors(ui: &mut egui::Ui, b: &Board, axis: Axis) -> Option<Command> {
    let mut command = None;
    ui.label(RichText::new(format!("{} servovalve", axis.name())).strong());
    let working = b.torque_motors[axis.index()];
    ui.horizontal(|ui| {
        ui.label("torque motors");
        for n in 0..=3u8 {
            let text = RichText::new(format!("{n}")).color(if n < 3 && n == working {
                BAD
            } else {
                ui.visuals().text_color()
            });
            let r = ui.selectable_label(working == n, text).on_hover_text(format!("{n} of 3 working"));
            r.widget_info(|| {
                egui::WidgetInfo::selected(
                    egui::Role::Button,
                    true,
                    working == n,
                    format!("{} torque motors {n}", axis.name()),
                )
            });
            if r.clicked() && working != n {
                command = Some(Command::Fault(Fault::TorqueMotors(axis, n)));
            }
        }
    });
    command
}

/// The two pumps, each failed or restored by its button, and the supply's route.
fn pumps(ui: &mut egui::Ui, b: &Board) -> Option<Command> {
    let mut command = None;
    ui.label(RichText::new("pumps").strong());
    ui.horizontal(|ui| {
        for pump in [Axis::Tilt, Axis::Rock] {
            let failed = b.supply.pump_failed[pump.index()];
            let letter = ["A", "B"][pump.index()];
            let text = if failed {
                RichText::new(format!("restore pump {letter}")).color(BAD)
            } else {
                RichText::new(format!("fail pump {letter}"))
            };
            if ui.button(text).clicked() {
                command = Some(Command::Fault(Fault::Pump(pump, !failed)));
            }
        }
    });
    ui.label(RichText::new(&b.supply.route).small());
    command
}

/// The twelve transducer channels (position and pressure, three of each per axis), each
/// with its fault chosen from a list.
fn transducers(ui: &mut egui::Ui, b: &Board) -> Option<Command> {
    let mut command = None;
    ui.label(RichText::new("transducers").strong());
    let choices = [None, Some(SensorFault::FailZero), Some(SensorFault::HardOver), Some(SensorFault::Stuck)];
    let name = |f: Option<SensorFault>| f.map_or("healthy", SensorFault::name);
    for axis in [Axis::Tilt, Axis::Rock] {
        for (k, kind) in [Transducer::Position, Transducer::Pressure].into_iter().enumerate() {
            let faults = b.sensing.channel_faults[axis.index()][k];
            for ch in 0..3u8 {
                let now = faults[usize::from(ch)];
                ui.horizontal(|ui| {
                    let label = format!("{} {} {}", axis.name(), kind.name(), ch + 1);
                    let l = ui.label(RichText::new(&label).color(if now.is_some() {
                        BAD
                    } else {
                        ui.visuals().text_color()
                    }));
                    egui::ComboBox::from_id_salt(("xducer", i32::from(ch), axis.index(), kind.name()))
                        .selected_text(name(now))
                        .width(90.0)
                        .show_ui(ui, |ui| {
                            for f in choices {
                                if ui.selectable_label(now == f, format!("{label}: {}", name(f))).clicked() && now != f
                                {
                                    command = Some(Command::Fault(Fault::Transducer(axis, kind, ch, f)));
                                }
                            }
                        })
                        .response
                        .labelled_by(l.id);
                });
            }
        }
    }
    command
}

/// What the instructor chose in the class view.
#[derive(Debug, Clone, PartialEq)]
pub enum ClassPick {
    /// Follow this session.
    Follow(usize),
    /// Take (true) or give back control of the followed session.
    Control(bool),
    /// Put this line on the command line, to complete (a time, a condition).
    Line(String),
    /// Run this line now.
    Fire(String),
}

/// The instructor's class view: a row per trainee (the followed one marked, a click follows
/// another), control of the followed session, and the malfunction menu by category, each to
/// fire now or to arm at a time or on a condition.
pub fn class(ui: &mut egui::Ui, r: &tvc_net::Remote, menu: &mut usize) -> Option<ClassPick> {
    let mut pick = None;
    egui::Grid::new("class").num_columns(9).striped(true).show(ui, |ui| {
        for h in ["trainee", "lesson", "t (s)", "state", "grade so far", "alarms", "commands", "consoles", "curriculum"]
        {
            ui.label(RichText::new(h).strong());
        }
        ui.end_row();
        for (i, row) in r.class().iter().enumerate() {
            let followed = i == r.selected();
            if ui.selectable_label(followed, &row.trainee).on_hover_text("follow this trainee").clicked() && !followed {
                pick = Some(ClassPick::Follow(i));
            }
            ui.label(&row.lesson);
            ui.label(format!("{:.1}", row.time));
            ui.label(&row.state);
            ui.label(&row.grade);
            if row.alarms > 0 {
                ui.colored_label(BAD, format!("{}", row.alarms));
            } else {
                ui.label("0");
            }
            ui.label(&row.control);
            ui.label(format!("{}", row.clients));
            ui.label(if row.progress.is_empty() { "—" } else { &row.progress });
            ui.end_row();
        }
    });
    if r.class().is_empty() {
        ui.label(RichText::new("the class arrives twice a second").weak());
    }
    let followed = r.sessions().get(r.selected()).map_or("—", String::as_str);
    ui.horizontal(|ui| {
        ui.label(format!("following {followed}"));
        let has = r.class().get(r.selected()).is_some_and(|row| row.control == "instructor");
        if ui.button(if has { "give control back" } else { "take control" }).clicked() {
            pick = Some(ClassPick::Control(!has));
        }
    });
    ui.separator();
    ui.label(RichText::new("malfunctions").strong());
    let all = tvc_core::malfunctions();
    *menu = (*menu).min(all.len().saturating_sub(1));
    let mut category = "";
    egui::ScrollArea::vertical().id_salt("malfunctions").max_height(300.0).show(ui, |ui| {
        for (i, (cat, fault)) in all.iter().enumerate() {
            if *cat != category {
                category = cat;
                ui.label(RichText::new(*cat).weak());
            }
            ui.horizontal(|ui| {
                if ui.selectable_label(*menu == i, fault.to_string()).clicked() {
                    *menu = i;
                }
                if *menu == i {
                    if ui.button("fire now").clicked() {
                        pick = Some(ClassPick::Fire(format!("arm {fault}")));
                    }
                    if ui
                        .button("arm…")
                        .on_hover_text("on the command line: add at T, when SIGNAL above V, on alarm NAME")
                        .clicked()
                    {
                        pick = Some(ClassPick::Line(format!("arm {fault} ")));
                    }
                }
            });
        }
    });
    pick
}
