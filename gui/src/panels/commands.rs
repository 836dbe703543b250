//! The commands panel: the waveform form, nudges, the command line with its recall, the
//! controller, the supply and the run controls, drawn top to bottom.

use egui::RichText;
use tvc_core::RunState;
use tvc_core::pacing::Rate;
use tvc_core::{Board, Channel, Command, CommandError, ControllerKind, Outcome, Shape, SupplyKind, Waveform};
use tvc_faces::Driven;

use super::{BAD, COMMAND_LINE, OK};
use crate::console::{Console, Pane};

/// The command form: one channel's waveform being composed.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandForm {
    /// Channel.
    pub channel: Channel,
    /// Shape.
    pub shape: Shape,
    /// Amplitude (deg or mA).
    pub amplitude: f64,
    /// Frequency, Hz (sine, square).
    pub frequency: f64,
    /// Offset.
    pub offset: f64,
    /// Width, s (pulse).
    pub width: f64,
    /// The session's answer to the last apply: Ok(confirmation) or Err(refusal).
    pub feedback: Option<Result<Outcome, CommandError>>,
}

impl Default for CommandForm {
    fn default() -> Self {
        Self {
            channel: Channel::Pitch,
            shape: Shape::Step,
            amplitude: 1.0,
            frequency: 1.0,
            offset: 0.0,
            width: 0.2,
            feedback: None,
        }
    }
}

impl CommandForm {
    /// The waveform the form describes (its start is taken as now by the session).
    #[must_use]
    pub fn waveform(&self) -> Waveform {
        Waveform::from_fields(self.shape, self.amplitude, self.frequency, self.offset, self.width)
    }

    /// Apply it through the session; the answer shows beside the form.
    /// On a server's session the answer comes later, on the message line.
    pub fn apply<S: Driven>(&mut self, session: &mut S) {
        self.feedback = session.execute(Command::Set { channel: self.channel, waveform: self.waveform() });
    }
}

fn channel_choices(expert: bool) -> Vec<Channel> {
    if expert { Channel::ALL.to_vec() } else { vec![Channel::Pitch, Channel::Yaw] }
}

/// A labelled number field: the label names it for a screen reader and for tests.
fn number(ui: &mut egui::Ui, label: &str, value: &mut f64, speed: f64, unit: &str) {
    ui.horizontal(|ui| {
        let l = ui.label(label);
        ui.add(egui::DragValue::new(value).speed(speed).max_decimals(4).suffix(unit)).labelled_by(l.id);
    });
}

/// The commands panel: the waveform form, nudges, the command line with its recall, the
/// controller, the supply and the run controls.
#[derive(Debug, Default)]
pub struct CommandsPanel {
    /// The waveform being composed.
    pub form: CommandForm,
    /// The command line being typed.
    pub line: String,
    /// Position in the command-line history while recalling (index into it).
    pub recall: Option<usize>,
}

impl CommandsPanel {
    /// Run the command line (the terminal's language); the session keeps it for recall.
    pub fn submit_line<S: Driven>(&mut self, session: &mut S) {
        let line = std::mem::take(&mut self.line);
        if !line.trim().is_empty() {
            let _reply = session.run_line(&line); // answered on the message line
        }
        self.recall = None;
    }

    /// Recall an older (`-1`) or newer (`+1`) command line.
    pub fn recall_line<S: Driven>(&mut self, session: &S, dir: i32) {
        let h = session.line_history();
        if h.is_empty() {
            return;
        }
        let i = match (self.recall, dir < 0) {
            (None, true) => Some(h.len() - 1),
            (None, false) => None,
            (Some(i), true) => Some(i.saturating_sub(1)),
            (Some(i), false) => (i + 1 < h.len()).then_some(i + 1),
        };
        self.recall = i;
        self.line = i.map_or_else(String::new, |i| h[i].clone());
    }
}

impl Pane for CommandsPanel {
    #[allow(clippy::too_many_lines)] // one panel, read top to bottom as it is drawn
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        commands(self, ui, c);
    }
}

/// The commands panel, top to bottom as it is drawn.
fn commands<S: Driven>(panel: &mut CommandsPanel, ui: &mut egui::Ui, app: &mut Console<'_, S>) {
    let expert = app.prefs.expert;
    ui.heading("commands");
    ui.checkbox(&mut app.prefs.expert, "expert view (tilt/rock, open loop)");
    command_form(&mut panel.form, ui, app, expert);
    ui.separator();
    nudges(ui, app, expert);
    ui.separator();
    command_line(panel, ui, app);
    ui.separator();
    switches(ui, app, expert);
    ui.separator();
    run_controls(ui, app);
}

/// The command form: a channel, a shape and its numbers, applied as one command.
fn command_form<S: Driven>(form: &mut CommandForm, ui: &mut egui::Ui, app: &mut Console<'_, S>, expert: bool) {
    if !channel_choices(expert).contains(&form.channel) {
        form.channel = Channel::Pitch;
    }
    ui.horizontal(|ui| {
        let l = ui.label("channel");
        egui::ComboBox::from_id_salt("channel")
            .selected_text(form.channel.name())
            .show_ui(ui, |ui| {
                for c in channel_choices(expert) {
                    ui.selectable_value(&mut form.channel, c, c.name());
                }
            })
            .response
            .labelled_by(l.id);
    });
    ui.horizontal_wrapped(|ui| {
        for shape in Shape::ALL {
            ui.selectable_value(&mut form.shape, shape, shape.name());
        }
    });
    let unit = format!(" {}", form.channel.unit());
    number(ui, "amplitude", &mut form.amplitude, 0.01, &unit);
    if matches!(form.shape, Shape::Sine | Shape::Square) {
        number(ui, "frequency", &mut form.frequency, 0.05, " Hz");
    }
    if form.shape == Shape::Pulse {
        number(ui, "width", &mut form.width, 0.01, " s");
    }
    if form.shape != Shape::Hold {
        number(ui, "offset", &mut form.offset, 0.01, &unit);
    }
    if ui.button(format!("apply to {}", form.channel.name())).clicked() {
        form.apply(app.session);
    }
    match &form.feedback {
        Some(Ok(m)) => {
            ui.colored_label(OK, &m.message);
        }
        Some(Err(m)) => {
            ui.colored_label(BAD, format!("refused: {m}"));
        }
        None => {}
    }
}

/// The two channels' commands as they stand, and buttons that nudge each.
fn nudges<S: Driven>(ui: &mut egui::Ui, app: &mut Console<'_, S>, expert: bool) {
    let (a, b) = if expert { (Channel::Tilt, Channel::Rock) } else { (Channel::Pitch, Channel::Yaw) };
    for c in [a, b] {
        ui.horizontal(|ui| {
            let w = app.board.command(c);
            ui.label(format!("{}: {w}", c.name()));
        });
        ui.horizontal(|ui| {
            for d in [-0.5, -0.1, 0.1, 0.5] {
                if ui.button(format!("{} {d:+}°", c.name())).clicked() {
                    let _reply = app.command(Command::Nudge(c, d));
                }
            }
        });
    }
}

/// The command line (its history on the arrows) and the newest messages.
fn command_line<S: Driven>(panel: &mut CommandsPanel, ui: &mut egui::Ui, app: &mut Console<'_, S>) {
    let line_label = ui.label(RichText::new("command line").strong());
    let resp = ui.add(
        egui::TextEdit::singleline(&mut panel.line)
            .id(egui::Id::unique(COMMAND_LINE))
            .hint_text("step pitch 2 · sine yaw 0.5 2 · help: ?")
            .char_limit(tvc_core::MAX_LINE)
            .desired_width(f32::INFINITY),
    );
    let resp = resp.labelled_by(line_label.id);
    if resp.has_focus() {
        if ui.input(|i| i.key_pressed(egui::Key::ArrowUp)) {
            panel.recall_line(app.session, -1);
        } else if ui.input(|i| i.key_pressed(egui::Key::ArrowDown)) {
            panel.recall_line(app.session, 1);
        }
    }
    if resp.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
        panel.submit_line(app.session);
        resp.request_focus();
    }
    for m in app.session.messages().iter().rev().take(4) {
        let color =
            if m.starts_with("refused") || m.starts_with("ALARM") { BAD } else { ui.visuals().weak_text_color() };
        ui.label(RichText::new(m).color(color).small());
    }
}

/// The loop closure design and the supply, one click each.
fn switches<S: Driven>(ui: &mut egui::Ui, app: &mut Console<'_, S>, expert: bool) {
    ui.label(RichText::new("controller").strong());
    let now = app.board.controller;
    let mut kinds = ControllerKind::LOOP_CLOSURE.to_vec();
    if expert {
        kinds.push(ControllerKind::OpenLoop);
    }
    ui.horizontal_wrapped(|ui| {
        for k in kinds {
            if ui.selectable_label(now == k, k.name()).clicked() && now != k {
                let _reply = app.command(Command::Controller(k));
            }
        }
    });
    ui.label(RichText::new("supply").strong());
    let now = app.board.supply.kind;
    ui.horizontal_wrapped(|ui| {
        for k in SupplyKind::ALL {
            if ui.selectable_label(now == k, k.name()).clicked() && now != k {
                let _reply = app.command(Command::Supply(k));
            }
        }
    });
}

/// Freeze, reset, record and the rate: greyed where this seat may not, the reason on hover.
fn run_controls<S: Driven>(ui: &mut egui::Ui, app: &mut Console<'_, S>) {
    ui.label(RichText::new("run").strong());
    // A command this seat may not give is greyed, its reason on hover.
    let may = |b: &Board, c: &Command| c.privilege().is_none_or(|p| !b.withheld.contains(&p));
    let why = |c: &Command| c.privilege().map_or("", tvc_core::Privilege::reason);
    ui.horizontal_wrapped(|ui| {
        let frozen = app.board.run_state == RunState::Frozen;
        let freeze = ui
            .add_enabled(
                may(app.board, &Command::ToggleFreeze),
                egui::Button::new(if frozen { "resume" } else { "freeze" }),
            )
            .on_disabled_hover_text(why(&Command::ToggleFreeze));
        if freeze.clicked() {
            let _reply = app.command(Command::ToggleFreeze);
        }
        let reset = ui
            .add_enabled(may(app.board, &Command::Reset), egui::Button::new("reset"))
            .on_hover_text("back to the initial conditions, controller and supply")
            .on_disabled_hover_text(why(&Command::Reset));
        if reset.clicked() {
            let _reply = app.command(Command::Reset);
        }
        let rec = app.board.recording.is_some();
        if ui.button(if rec { "stop recording" } else { "record" }).clicked() {
            let _reply = app.command(Command::ToggleRecording);
        }
    });
    ui.horizontal_wrapped(|ui| {
        let rate = app.board.rate.clone();
        for (label, r) in [
            ("0.1×", Rate::Factor(0.1)),
            ("0.5×", Rate::Factor(0.5)),
            ("1×", Rate::Factor(1.0)),
            ("max", Rate::Unlimited),
        ] {
            let c = Command::Rate(r);
            let button = ui
                .add_enabled(
                    may(app.board, &c),
                    egui::Button::selectable(rate == r.to_string(), format!("rate {label}")),
                )
                .on_disabled_hover_text(why(&c));
            if button.clicked() {
                let _reply = app.command(c);
            }
        }
    });
}
