//! Alarms and the event log as tables: sorted by time, filtered by a text, alarms
//! acknowledged from the table.

use egui::{Color32, RichText};
use tvc_core::board::AlarmLine;
use tvc_core::log::{LogFilter, LogLine, collapsed};
use tvc_core::{Board, Command};
use tvc_faces::Driven;

use crate::console::{Console, Pane};

/// What the tables show.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TableView {
    /// Only rows containing this text (case-insensitive).
    pub filter: String,
    /// Newest first instead of oldest first.
    pub newest_first: bool,
    /// Alarms: only those not yet acknowledged.
    pub unacknowledged_only: bool,
    /// Event log: which kind of line (all, operator actions, faults, alarms).
    pub log_filter: LogFilter,
}

/// The alarms pane: the table, newest first until the operator sorts it otherwise.
#[derive(Debug)]
pub struct AlarmsTable {
    /// Its sort and filters.
    pub view: TableView,
}

impl Default for AlarmsTable {
    fn default() -> Self {
        Self { view: TableView { newest_first: true, ..TableView::default() } }
    }
}

impl Pane for AlarmsTable {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        show_alarms(ui, c.session, c.board, &mut self.view);
    }
}

/// The event log pane.
#[derive(Debug, Default)]
pub struct LogTable {
    /// Its sort and filters.
    pub view: TableView,
}

impl Pane for LogTable {
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, c: &mut Console<'_, S>) {
        show_log(ui, c.session, c.board, &mut self.view);
    }
}

/// An alarm's state in words.
#[must_use]
pub fn alarm_state(a: &AlarmLine) -> &'static str {
    match (a.active, a.acknowledged) {
        (true, false) => "active, unacknowledged",
        (true, true) => "active, acknowledged",
        (false, false) => "cleared, unacknowledged",
        (false, true) => "cleared",
    }
}

fn matches(filter: &str, text: &str) -> bool {
    filter.is_empty() || text.to_lowercase().contains(&filter.to_lowercase())
}

/// The alarm rows shown: (raised s, text, state), sorted by time and filtered.
#[must_use]
pub fn alarm_rows(b: &Board, view: &TableView) -> Vec<(f64, String, &'static str)> {
    let mut rows: Vec<(f64, String, &'static str)> = b
        .alarms
        .iter()
        .filter(|a| !(view.unacknowledged_only && a.acknowledged))
        .map(|a| (a.raised, a.kind.clone(), alarm_state(a)))
        .filter(|(_, text, state)| matches(&view.filter, text) || matches(&view.filter, state))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    if view.newest_first {
        rows.reverse();
    }
    rows
}

/// Event-log lines looked at for the table (the newest; the whole log goes with a recording).
pub const LOG_TABLE_LINES: usize = 20_000;

/// The event-log rows shown: repeats collapsed into one line with a count and a time span
/// (the core's [`collapsed`], as the terminal console shows them), of the chosen kind,
/// containing the filter text.
#[must_use]
pub fn log_rows<S: Driven>(session: &S, b: &Board, view: &TableView) -> Vec<LogLine> {
    let mut rows: Vec<LogLine> =
        collapsed(session.event_log(), view.log_filter, LOG_TABLE_LINES, b.course.sees_schedule)
            .into_iter()
            .filter(|l| matches(&view.filter, &l.text))
            .collect();
    if view.newest_first {
        rows.reverse();
    }
    rows
}

fn header(ui: &mut egui::Ui, view: &mut TableView, alarms: bool) {
    ui.horizontal(|ui| {
        let label = ui.label("filter");
        ui.add(egui::TextEdit::singleline(&mut view.filter).desired_width(180.0)).labelled_by(label.id);
        ui.checkbox(&mut view.newest_first, "newest first");
        if alarms {
            ui.checkbox(&mut view.unacknowledged_only, "unacknowledged only");
        }
    });
}

/// The alarm table.
pub fn show_alarms<S: Driven>(ui: &mut egui::Ui, session: &mut S, b: &Board, view: &mut TableView) {
    header(ui, view, true);
    let unack = b.unacknowledged;
    ui.horizontal(|ui| {
        ui.label(format!("{unack} unacknowledged of {}", b.alarms.len()));
        if ui.add_enabled(unack > 0, egui::Button::new("acknowledge all")).clicked() {
            let _reply = session.execute(Command::Acknowledge); // answered on the message line
        }
    });
    ui.separator();
    let rows = alarm_rows(b, view);
    let mut ack = false;
    egui::ScrollArea::vertical().id_salt("alarm-table").show(ui, |ui| {
        egui::Grid::new("alarms").striped(true).num_columns(4).show(ui, |ui| {
            ui.strong("raised (s)");
            ui.strong("alarm");
            ui.strong("state");
            ui.strong("");
            ui.end_row();
            for (t, text, state) in &rows {
                let color = match *state {
                    "active, unacknowledged" => Color32::from_rgb(240, 90, 80),
                    "cleared, unacknowledged" => Color32::from_rgb(240, 180, 40),
                    "active, acknowledged" => Color32::from_rgb(230, 150, 60),
                    _ => ui.visuals().weak_text_color(),
                };
                ui.label(format!("{t:.3}"));
                ui.label(RichText::new(text).color(color));
                ui.label(RichText::new(*state).color(color));
                if state.ends_with("unacknowledged") && ui.button(format!("acknowledge {text}")).clicked() {
                    ack = true;
                } else if !state.ends_with("unacknowledged") {
                    ui.label("");
                }
                ui.end_row();
            }
        });
    });
    if ack {
        let _reply = session.execute(Command::Acknowledge); // answered on the message line
    }
}

/// The event-log table.
pub fn show_log<S: Driven>(ui: &mut egui::Ui, session: &S, b: &Board, view: &mut TableView) {
    header(ui, view, false);
    ui.horizontal(|ui| {
        ui.label("show");
        for f in LogFilter::ALL {
            ui.selectable_value(&mut view.log_filter, f, f.name());
        }
    });
    ui.separator();
    let rows = log_rows(session, b, view);
    egui::ScrollArea::vertical().id_salt("log-table").stick_to_bottom(!view.newest_first).show_rows(
        ui,
        ui.text_style_height(&egui::TextStyle::Body),
        rows.len(),
        |ui, range| {
            egui::Grid::new("log").striped(true).num_columns(2).min_col_width(70.0).show(ui, |ui| {
                for line in &rows[range] {
                    if line.count > 1 {
                        ui.label(format!("{:.3}–{:.3}", line.first, line.last));
                    } else {
                        ui.label(format!("{:.3}", line.first));
                    }
                    let color = if line.text.starts_with("ALARM") {
                        Color32::from_rgb(240, 90, 80)
                    } else {
                        ui.visuals().text_color()
                    };
                    let text =
                        if line.count > 1 { format!("{} (×{})", line.text, line.count) } else { line.text.clone() };
                    ui.label(RichText::new(text).color(color));
                    ui.end_row();
                }
            });
        },
    );
}
