//! What the desktop console's views share: the preferences, the frame timing, and the
//! [`Pane`] trait each panel implements, drawn with a [`Console`] (the session and the
//! state the views have in common). The app owns the views; the views never reach into the
//! app.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use tvc_core::{Board, Command, CommandError, Effect, Outcome, Session};
use tvc_faces::Driven;

use crate::charts::{self, ChartView, LowerChannels};

/// The main area's views.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
pub enum Tab {
    /// Strip charts.
    Charts,
    /// Hydraulic circuit.
    Circuit,
    /// Nozzle attitude.
    Attitude,
    /// Alarm table.
    Alarms,
    /// Event log.
    Log,
    /// Bode plots, margins, step check.
    Analysis,
    /// The fault exploration workbench: any signal, XY, spectrum, cursors, overlays.
    Workbench,
    /// A campaign's heatmap and worksheet (`--campaign DIR`).
    Campaign,
    /// The training records: a trainee's history, a lesson's statistics.
    Records,
}

impl Tab {
    /// Every tab, in order.
    pub const ALL: [Tab; 9] = [
        Tab::Charts,
        Tab::Circuit,
        Tab::Attitude,
        Tab::Alarms,
        Tab::Log,
        Tab::Analysis,
        Tab::Workbench,
        Tab::Campaign,
        Tab::Records,
    ];

    /// Its title.
    #[must_use]
    pub fn title(self) -> &'static str {
        match self {
            Tab::Charts => "charts",
            Tab::Circuit => "hydraulic circuit",
            Tab::Attitude => "nozzle attitude",
            Tab::Alarms => "alarms",
            Tab::Log => "event log",
            Tab::Analysis => "analysis",
            Tab::Workbench => "workbench",
            Tab::Campaign => "campaign",
            Tab::Records => "records",
        }
    }
}

/// What is remembered between runs (eframe persistence), beside egui's own layout memory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Prefs {
    /// The configuration last opened.
    pub config: String,
    /// The tab shown.
    pub tab: Tab,
    /// Chart window, s.
    pub window: f64,
    /// Expert view (tilt/rock, open loop).
    pub expert: bool,
    /// Lower chart channels.
    pub lower: LowerChannels,
    /// The workbench's layouts the operator saved.
    pub layouts: Vec<crate::workbench::Layout>,
}

impl Default for Prefs {
    fn default() -> Self {
        Self {
            config: "flight".into(),
            tab: Tab::Charts,
            window: charts::DEFAULT_WINDOW,
            expert: false,
            lower: LowerChannels::CurrentsAndPressures,
            layouts: Vec::new(),
        }
    }
}

impl Prefs {
    /// Remembered preferences made safe to open with: a chart window that is not a number,
    /// not positive or beyond an hour (a stored 1e308 opened empty charts labelled with 309
    /// digits) is brought within [`charts::MIN_WINDOW`], [`charts::MAX_WINDOW`]; not a
    /// number, the default.
    #[must_use]
    pub fn sanitized(mut self) -> Self {
        self.window = tvc_faces::chart_window::sanitized(self.window);
        self
    }
}

/// The storage key of [`Prefs`].
pub const PREFS_KEY: &str = "tvc-console";

/// Frames counted as warm-up in the steady worst UI time (about a second).
pub const WARM_UP_FRAMES: u64 = 60;

/// Frame timing, measured by the app itself.
#[derive(Debug, Clone, Copy, Default)]
pub struct FrameTiming {
    /// CPU time of the last frame's UI code on the UI thread (stepping excluded), s.
    pub ui: f64,
    /// Mean UI time over the last second, s.
    pub ui_mean: f64,
    /// Frames per second over the last second.
    pub fps: f64,
    /// Time stepping the simulation in the last frame, s.
    pub stepping: f64,
    /// Frames since the start.
    pub total_frames: u64,
    /// UI time since the start, s.
    pub total_ui: f64,
    /// Longest UI time of a frame, s.
    pub worst_ui: f64,
    /// Longest UI time of a frame after the first second's warm-up frames (font atlas, first
    /// layouts), s.
    pub worst_ui_steady: f64,
    frames: u32,
    ui_sum: f64,
    since: Option<Instant>,
}

impl FrameTiming {
    pub(crate) fn record(&mut self, ui: f64, stepping: f64) {
        self.ui = ui;
        self.stepping = stepping;
        self.frames += 1;
        self.ui_sum += ui;
        self.total_frames += 1;
        self.total_ui += ui;
        self.worst_ui = self.worst_ui.max(ui);
        if self.total_frames > WARM_UP_FRAMES {
            self.worst_ui_steady = self.worst_ui_steady.max(ui);
        }
        let since = *self.since.get_or_insert_with(Instant::now);
        let dt = since.elapsed().as_secs_f64();
        if dt >= 1.0 {
            self.fps = f64::from(self.frames) / dt;
            self.ui_mean = self.ui_sum / f64::from(self.frames);
            (self.frames, self.ui_sum, self.since) = (0, 0.0, Some(Instant::now()));
        }
    }
}

/// What a view draws from and acts on: the session (here, or on a server), its board as
/// this frame shows it, and the state every view shares.
pub struct Console<'a, S: Driven = Session> {
    /// The session.
    pub session: &'a mut S,
    /// Its board, filled once a frame.
    pub board: &'a Board,
    /// The preferences (tab, expert view, lower charts).
    pub prefs: &'a mut Prefs,
    /// The chart window.
    pub chart_view: &'a mut ChartView,
    /// The frame timing, when the status bar shows it (image snapshots do not: it varies).
    pub timing: Option<&'a FrameTiming>,
}

impl<S: Driven> Console<'_, S> {
    /// Carry out a command from a key, a button or a menu: the session answers on its
    /// message line (a refusal with its reason); a jump in simulated time (reset, restore,
    /// rewind, load) takes paused charts back to live.
    ///
    /// # Errors
    /// The session refused the command (`None`: it went to the server, whose answer lands
    /// on the message line).
    pub fn command(&mut self, c: Command) -> Option<Result<Outcome, CommandError>> {
        let reply = self.session.execute(c);
        if let Some(Ok(Outcome { effect: Effect::Jump, .. })) = &reply {
            self.chart_view.time.live();
        }
        reply
    }
}

/// A panel of the console: it owns its own state and draws itself from a [`Console`].
pub trait Pane {
    /// Draw and handle input for one frame.
    fn ui<S: Driven>(&mut self, ui: &mut egui::Ui, console: &mut Console<'_, S>);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn remembered_windows_are_brought_within_range_both_ends() {
        let window = |w: f64| Prefs { window: w, ..Prefs::default() }.sanitized().window;
        assert_eq!(window(1e308), charts::MAX_WINDOW);
        assert_eq!(window(f64::INFINITY), charts::MAX_WINDOW);
        assert_eq!(window(-5.0), charts::MIN_WINDOW);
        assert_eq!(window(0.0), charts::MIN_WINDOW);
        assert_eq!(window(f64::NAN), charts::DEFAULT_WINDOW);
        assert_eq!(window(12.0), 12.0);
    }
}
