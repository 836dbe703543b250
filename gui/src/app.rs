//! The desktop console's state and its frame: the session stepped from wall time, the panels
//! drawn from what the session exposes, keys and clicks turned into the session's calls.

use std::time::Instant;

use tvc_core::ControllerKind;
use tvc_core::Opening;
use tvc_core::RunState;
use tvc_core::bindings::{self, Bound, ViewChange};
use tvc_core::pacing::WallClock;
use tvc_core::{Board, Command, CommandError, Outcome, Session};
use tvc_faces::Driven;
use tvc_faces::chart_window::{ChartWindow, ResetConfirmation, ResetPress};

use crate::analysis::AnalysisJob;
use crate::charts::{self, ChartView, ChartsPane, LowerChannels};

/// The views, borrowed beside the [`Console`] they draw from.
struct ViewsMut<'a> {
    status: &'a mut StatusBar,
    commands: &'a mut CommandsPanel,
    chart_controls: &'a mut ChartControls,
    faults: &'a mut FaultsPanel,
    charts: &'a mut ChartsPane,
    circuit: &'a mut CircuitPane,
    attitude: &'a mut AttitudePane,
    alarms: &'a mut AlarmsTable,
    log: &'a mut LogTable,
    workbench: &'a mut crate::workbench::Workbench,
}
use crate::attitude::AttitudePane;

use crate::circuit::{self, CircuitPane, Part};
use crate::console::{Console, FrameTiming, PREFS_KEY, Pane as _, Prefs, Tab};
use crate::keys::console_key;
use crate::panels::{self, ChartControls, CommandForm, CommandsPanel, FaultsPanel, StatusBar};
use crate::tables::{AlarmsTable, LogTable};

/// The desktop console: the session, its wall clock, and the views around it. Its state is
/// its own: the views draw from a [`Console`] it hands them, and tests read it through the
/// accessors.
pub struct ConsoleApp<S: Driven = Session> {
    session: S,
    /// The session's board, filled once a frame after it moved on.
    board: Board,
    clock: Box<dyn WallClock>,
    prefs: Prefs,
    chart_view: ChartView,
    status: StatusBar,
    commands: CommandsPanel,
    chart_controls: ChartControls,
    faults: FaultsPanel,
    charts: ChartsPane,
    circuit: CircuitPane,
    attitude: AttitudePane,
    alarms: AlarmsTable,
    log: LogTable,
    /// The instructor's class view is open (a console on a server).
    class_view: bool,
    /// The malfunction menu's chosen entry.
    menu: usize,
    help: bool,
    reset: ResetConfirmation,
    analysis: Option<AnalysisJob>,
    workbench: crate::workbench::Workbench,
    /// A campaign's result, when opened with one.
    campaign: Option<tvc_faces::campaign::CampaignView>,
    /// The training records, when the console keeps them (a local one).
    records: Option<crate::records::RecordsView>,
    timing: FrameTiming,
    show_timing: bool,
    soak: Soak,
}

/// A measured run's bookkeeping (`--quit-after`, `--stats`): when it began in wall, CPU and
/// simulated time, its worst lag, when it ends and where its figures go.
#[derive(Debug)]
struct Soak {
    quit_after: Option<f64>,
    stats_path: Option<std::path::PathBuf>,
    started: Instant,
    sim_start: f64,
    cpu_start: f64,
    worst_lag: f64,
}

impl<S: Driven + std::fmt::Debug> std::fmt::Debug for ConsoleApp<S> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConsoleApp").field("session", &self.session).field("prefs", &self.prefs).finish_non_exhaustive()
    }
}

/// Wall time the simulation may take per frame, s: leaves most of a 60 Hz frame for drawing.
pub const STEP_BUDGET: f64 = 0.008;

impl ConsoleApp {
    /// A console on a configuration (an embedded name or a parameter file) with its default
    /// controller (the ILCU on the PQM-1 Pathfinder stand, the FLCU elsewhere).
    ///
    /// # Errors
    /// No configuration has that name, or its file is invalid.
    pub fn on_config(name: &str, clock: Box<dyn WallClock>, prefs: Prefs) -> Result<Self, String> {
        let opening = Opening::resolve(Some(name), None, name).map_err(|e| e.to_string())?;
        let mut session = opening.session(false);
        tvc_faces::install(&mut session);
        let mut prefs = prefs;
        prefs.config = opening.config_name();
        Ok(Self::new(session, clock, prefs))
    }
}

impl<S: Driven> ConsoleApp<S> {
    /// A console on a session (here, or on a server), paced by `clock`.
    #[must_use]
    pub fn new(session: S, clock: Box<dyn WallClock>, prefs: Prefs) -> Self {
        let prefs = prefs.sanitized();
        let chart_view = ChartView { time: ChartWindow::new(prefs.window), ..ChartView::default() };
        let sim_start = session.time();
        let board = session.board();
        Self {
            session,
            board,
            clock,
            prefs,
            chart_view,
            status: StatusBar,
            commands: CommandsPanel::default(),
            chart_controls: ChartControls,
            faults: FaultsPanel,
            charts: ChartsPane,
            circuit: CircuitPane::default(),
            attitude: AttitudePane,
            alarms: AlarmsTable::default(),
            log: LogTable::default(),
            class_view: false,
            menu: 0,
            help: false,
            reset: ResetConfirmation::default(),
            analysis: None,
            workbench: crate::workbench::Workbench::default(),
            campaign: None,
            records: None,
            timing: FrameTiming::default(),
            show_timing: true,
            soak: Soak {
                quit_after: None,
                stats_path: None,
                started: Instant::now(),
                sim_start,
                cpu_start: tvc_core::pacing::process_cpu_seconds(),
                worst_lag: 0.0,
            },
        }
    }

    /// A console on a campaign's result: on its tab, the worst case's run the session.
    ///
    /// # Errors
    /// The seat cannot take a case's session (a seat on a server), or the case does not run.
    pub fn with_campaign(mut self, view: tvc_faces::campaign::CampaignView) -> Result<Self, String> {
        self.campaign = Some(view);
        self.open_case()?;
        self.prefs.tab = Tab::Campaign;
        Ok(self)
    }

    /// A console with the records tab on the store `view` reads.
    #[must_use]
    pub fn with_records(mut self, view: crate::records::RecordsView) -> Self {
        self.records = Some(view);
        self
    }

    /// The records tab's view, when there is one.
    #[must_use]
    pub fn records_view(&mut self) -> Option<&mut crate::records::RecordsView> {
        self.records.as_mut()
    }

    /// Open a recorded run in review: its saved run replayed to its end, its marks to step
    /// through, on the charts.
    ///
    /// # Errors
    /// The file does not load, the review halts, or the seat cannot take a session.
    pub fn review_run(&mut self, run: &crate::records::Review) -> Result<(), String> {
        let file = &run.file;
        let scenario = tvc_core::Scenario::load(file).map_err(|e| e.to_string())?;
        let mut session =
            Session::review(&scenario).map_err(|h| format!("{}: the review halted: {h}", file.display()))?;
        tvc_faces::install(&mut session);
        session.set_trainee(&run.trainee);
        self.session.take_session(session)?;
        self.board = self.session.board();
        self.prefs.tab = Tab::Charts;
        Ok(())
    }

    /// The campaign's result, when opened with one.
    #[must_use]
    pub fn campaign(&self) -> Option<&tvc_faces::campaign::CampaignView> {
        self.campaign.as_ref()
    }

    /// Open the campaign's selected case: its run the session, its healthy twin the
    /// workbench's ghost.
    fn open_case(&mut self) -> Result<(), String> {
        let Some(view) = &mut self.campaign else { return Err("no campaign: open one with --campaign DIR".into()) };
        let opened = view.open_selected()?;
        self.session.take_session(opened.session)?;
        self.board = self.session.board();
        self.workbench.ghost = Some(crate::workbench::Ghost {
            label: "healthy twin".into(),
            rows: opened.twin,
            first_fault: None,
            marks: Vec::new(),
            offset: 0.0,
        });
        self.workbench.message = format!("{}: the ghost is its healthy twin", opened.label);
        Ok(())
    }

    /// Start the analysis of the present configuration and controller.
    pub fn start_analysis(&mut self) {
        let kind = match self.board.controller {
            k if ControllerKind::LOOP_CLOSURE.contains(&k) => k,
            _ => ControllerKind::Flcu,
        };
        self.analysis = Some(AnalysisJob::start(self.session.params(), kind));
    }

    /// The workbench.
    #[must_use]
    pub fn workbench(&self) -> &crate::workbench::Workbench {
        &self.workbench
    }

    /// Keep the session's run as the workbench's ghost (its button).
    pub fn keep_run_as_ghost(&mut self) {
        self.workbench.keep_run(&self.session);
    }

    /// The workbench, to arrange (tests, a layout from the command line).
    pub fn workbench_mut(&mut self) -> &mut crate::workbench::Workbench {
        &mut self.workbench
    }

    /// The board as the last frame filled it.
    #[must_use]
    pub fn board(&self) -> &Board {
        &self.board
    }

    /// The views' shared state, for one view's frame.
    fn console(&mut self) -> (Console<'_, S>, ViewsMut<'_>) {
        let timing = self.show_timing.then_some(&self.timing);
        (
            Console {
                session: &mut self.session,
                board: &self.board,
                prefs: &mut self.prefs,
                chart_view: &mut self.chart_view,
                timing,
            },
            ViewsMut {
                status: &mut self.status,
                commands: &mut self.commands,
                chart_controls: &mut self.chart_controls,
                faults: &mut self.faults,
                charts: &mut self.charts,
                circuit: &mut self.circuit,
                attitude: &mut self.attitude,
                alarms: &mut self.alarms,
                log: &mut self.log,
                workbench: &mut self.workbench,
            },
        )
    }

    /// Carry out a command as a key, a button or a menu does (see [`Console::command`]).
    ///
    /// `None` when it went to a server, whose answer lands on the message line.
    pub fn command(&mut self, c: Command) -> Option<Result<Outcome, CommandError>> {
        let reply = self.console().0.command(c);
        self.board = self.session.board();
        reply
    }

    /// Run a command line as the command line's Enter does.
    pub fn submit_line(&mut self, line: &str) {
        self.commands.line = line.to_string();
        self.commands.submit_line(&mut self.session);
    }

    /// Recall an older (`-1`) or newer (`+1`) command line into the command line.
    pub fn recall_line(&mut self, dir: i32) {
        self.commands.recall_line(&self.session, dir);
    }

    /// The session it drives.
    #[must_use]
    pub fn session(&self) -> &S {
        &self.session
    }

    /// The session, to act on it as a test or a script would.
    pub fn session_mut(&mut self) -> &mut S {
        &mut self.session
    }

    /// The preferences.
    #[must_use]
    pub fn prefs(&self) -> &Prefs {
        &self.prefs
    }

    /// Show a tab of the main area.
    pub fn set_tab(&mut self, tab: Tab) {
        self.prefs.tab = tab;
    }

    /// The chart window.
    #[must_use]
    pub fn chart_view(&self) -> &ChartView {
        &self.chart_view
    }

    /// The chart window, to move it.
    pub fn chart_view_mut(&mut self) -> &mut ChartView {
        &mut self.chart_view
    }

    /// The command line as typed.
    #[must_use]
    pub fn command_line(&self) -> &str {
        &self.commands.line
    }

    /// The command form.
    #[must_use]
    pub fn form(&self) -> &CommandForm {
        &self.commands.form
    }

    /// The part whose fault menu is open.
    #[must_use]
    pub fn part_menu(&self) -> Option<Part> {
        self.circuit.part_menu
    }

    /// The analysis job, if one was started.
    #[must_use]
    pub fn analysis(&self) -> Option<&AnalysisJob> {
        self.analysis.as_ref()
    }

    /// The analysis job, to wait for it.
    pub fn analysis_mut(&mut self) -> Option<&mut AnalysisJob> {
        self.analysis.as_mut()
    }

    /// The frame timing.
    #[must_use]
    pub fn timing(&self) -> &FrameTiming {
        &self.timing
    }

    /// Close after this much wall time, s (measured runs).
    pub fn set_quit_after(&mut self, seconds: Option<f64>) {
        self.soak.quit_after = seconds;
    }

    /// Write the run's figures to this file on exit.
    pub fn set_stats_path(&mut self, path: Option<std::path::PathBuf>) {
        self.soak.stats_path = path;
    }

    /// Show the measured frame rate and UI time in the status bar (image snapshots turn it
    /// off: it varies from run to run).
    pub fn set_show_timing(&mut self, on: bool) {
        self.show_timing = on;
    }

    /// The consoles' keys (the one table both faces dispatch from), where no text field has
    /// the keyboard.
    fn keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        for ev in ctx.input(|i| i.events.clone()) {
            let (key, shift) = match ev {
                egui::Event::Key { key, pressed: true, modifiers, .. } => match console_key(key, modifiers.shift) {
                    Some(k) => (k, modifiers.shift),
                    None => continue,
                },
                _ => continue,
            };
            let Some(bound) = bindings::lookup(key, shift, false) else { continue };
            if let Some(said) = self.reset.other_key(bound == Bound::View(ViewChange::Reset)) {
                self.session.tell(said);
            }
            match bound.command(self.prefs.expert) {
                Some(c) => {
                    let _reply = self.command(c); // answered on the message line
                }
                None => {
                    if let Bound::View(v) = bound {
                        self.view(ctx, v);
                    }
                }
            }
        }
    }

    /// A key that changes only the view.
    fn view(&mut self, ctx: &egui::Context, v: ViewChange) {
        let span = (self.session.history().start().unwrap_or(0.0), self.session.time());
        let v = match self.chart_view.time.key(v, span) {
            Ok(said) => {
                if let Some(said) = said {
                    self.session.tell(said);
                }
                return;
            }
            Err(v) => v,
        };
        match v {
            ViewChange::DefaultWindow => self.chart_view.time.set_window(charts::DEFAULT_WINDOW),
            ViewChange::ToggleExpert => self.prefs.expert = !self.prefs.expert,
            ViewChange::NextChannels => {
                self.prefs.lower = match self.prefs.lower {
                    LowerChannels::CurrentsAndPressures => LowerChannels::SpoolsAndFlows,
                    LowerChannels::SpoolsAndFlows => LowerChannels::CurrentsAndPressures,
                }
            }
            ViewChange::ToggleHelp => self.help = !self.help,
            ViewChange::OpenCommandLine => ctx.memory_mut(|m| m.request_focus(egui::Id::unique(panels::COMMAND_LINE))),
            ViewChange::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
            ViewChange::Reset => {
                if self.reset.press() == ResetPress::Reset {
                    let _reply = self.command(Command::Reset);
                } else {
                    let prompt = self.session.reset_prompt();
                    self.session.tell(prompt);
                }
            }
            // The chart window's, carried out above.
            ViewChange::ToggleChartPause
            | ViewChange::Scroll(_)
            | ViewChange::Cursor(_)
            | ViewChange::ChartsToStart
            | ViewChange::ChartsToLive
            | ViewChange::Zoom(_) => {}
            // The terminal's: the desktop lists the log in a table and scales its plots itself
            // (the table never binds them here).
            ViewChange::ToggleAutoscale
            | ViewChange::NextLogFilter
            | ViewChange::ScrollLog(_)
            | ViewChange::ToggleLesson
            | ViewChange::ToggleWorkbench
            | ViewChange::ToggleCampaign => {}
            // A server's: this desktop console drives a session here.
            ViewChange::ToggleClass => {
                tvc_faces::driven::toggle_class(&mut self.session, &mut self.class_view, "tvc-gui")
            }
            ViewChange::NextTrainee(step) => {
                if tvc_faces::driven::follow_next(&mut self.session, step, "tvc-gui") {
                    self.chart_view.time.live();
                }
            }
            ViewChange::ToggleControl => tvc_faces::driven::toggle_control(&mut self.session, "tvc-gui"),
        }
    }

    /// One frame: step the session from wall time (or take in what the server sent), then draw.
    pub fn frame(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let stepping = self.step();
        let t_ui = Instant::now();
        let cpu_ui = cpu_time::ThreadTime::try_now().ok();
        self.keys(&ctx);
        if let Some(job) = &mut self.analysis
            && !job.poll()
        {
            ctx.request_repaint_after(std::time::Duration::from_millis(100));
        }
        self.panes(ui);
        self.part_menu_window(&ctx);
        if self.help {
            egui::Window::new("keys").open(&mut self.help).show(&ctx, panels::key_help);
        }
        self.class_window(&ctx);
        self.briefing_window(&ctx);
        self.ask_for_frames(&ctx);
        // The UI thread's CPU time when the platform has it, else wall time.
        let ui_time = cpu_ui.map_or_else(|| t_ui.elapsed().as_secs_f64(), |c| c.elapsed().as_secs_f64());
        self.timing.record(ui_time, stepping);
    }

    /// The session stepped to the wall clock (or the server's frames taken in), and the board
    /// read from it; the wall time it took, s.
    fn step(&mut self) -> f64 {
        let t_step = Instant::now();
        if self.session.moves() {
            let r = self.session.advance(self.clock.as_ref(), STEP_BUDGET);
            self.soak.worst_lag = self.soak.worst_lag.max(r.lag);
        }
        // A server's reply that time jumped takes paused charts back to live, as a local one.
        if self.session.take_effects().contains(&tvc_core::Effect::Jump) {
            self.chart_view.time.live();
        }
        self.board = self.session.board();
        t_step.elapsed().as_secs_f64()
    }

    /// The window's panes: status above, the timeline below, commands left, faults right,
    /// and the tabs in the middle.
    fn panes(&mut self, ui: &mut egui::Ui) {
        let (mut console, views) = self.console();
        egui::Panel::top("status").show(ui, |ui| views.status.ui(ui, &mut console));
        if console.session.timeline().is_some() {
            egui::Panel::bottom("timeline").show(ui, |ui| {
                if let Some(c) = panels::timeline(ui, console.session) {
                    let _reply = console.command(c);
                }
            });
        }
        egui::Panel::left("commands").resizable(true).default_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("commands-scroll").show(ui, |ui| views.commands.ui(ui, &mut console));
        });
        egui::Panel::right("faults").resizable(true).default_size(270.0).show(ui, |ui| {
            egui::ScrollArea::vertical().id_salt("faults-scroll").show(ui, |ui| views.faults.ui(ui, &mut console));
        });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                // The campaign's tab is there when one is open.
                let shown = |t: &Tab| match t {
                    Tab::Campaign => self.campaign.is_some(),
                    Tab::Records => self.records.is_some(),
                    _ => true,
                };
                for tab in Tab::ALL.into_iter().filter(shown) {
                    let title = if tab == Tab::Alarms {
                        format!("alarms ({})", self.board.unacknowledged)
                    } else {
                        tab.title().to_string()
                    };
                    ui.selectable_value(&mut self.prefs.tab, tab, title);
                }
            });
            ui.separator();
            self.main_area(ui);
        });
    }

    /// The faults of the circuit part clicked on, as a menu.
    fn part_menu_window(&mut self, ctx: &egui::Context) {
        if let Some(part) = self.circuit.part_menu {
            let mut open = true;
            let mut chosen = None;
            egui::Window::new(format!("{} faults", part.label())).open(&mut open).collapsible(false).show(ctx, |ui| {
                for (label, command) in circuit::faults_of(&self.board, part) {
                    if ui.button(&label).clicked() {
                        chosen = Some(command);
                    }
                }
            });
            if let Some(c) = chosen {
                let _reply = self.command(c);
                open = false;
            }
            if !open {
                self.circuit.part_menu = None;
            }
        }
    }

    /// The class view, on a server's console: the trainees to follow, control to take.
    fn class_window(&mut self, ctx: &egui::Context) {
        if self.class_view {
            let mut open = true;
            let mut picked = None;
            if let Some(r) = self.session.remote() {
                egui::Window::new("class").open(&mut open).default_width(720.0).show(ctx, |ui| {
                    picked = panels::class(ui, r, &mut self.menu);
                });
            }
            match picked {
                Some(panels::ClassPick::Follow(i)) => {
                    if let Some(r) = self.session.remote_mut() {
                        r.select(i);
                    }
                    self.chart_view.time.live();
                }
                Some(panels::ClassPick::Control(take)) => {
                    if let Some(r) = self.session.remote_mut() {
                        r.control(take);
                    }
                }
                Some(panels::ClassPick::Line(line)) => {
                    self.commands.line = line;
                    ctx.memory_mut(|m| m.request_focus(egui::Id::unique(panels::COMMAND_LINE)));
                }
                Some(panels::ClassPick::Fire(line)) => {
                    let _reply = self.session.run_line(&line);
                }
                None => {}
            }
            self.class_view = open;
        }
    }

    /// A lesson's briefing, until the trainee starts it.
    fn briefing_window(&mut self, ctx: &egui::Context) {
        if self.board.run_state == RunState::Briefing {
            let mut start = false;
            egui::Window::new("briefing").collapsible(false).resizable(false).default_width(560.0).show(ctx, |ui| {
                start = panels::briefing(ui, &self.board);
            });
            if start {
                let _reply = self.command(Command::Start);
            }
        }
    }

    /// The next frame asked for: at the display rate while running, soon for a server's
    /// session, at a soak's end, else none.
    fn ask_for_frames(&self, ctx: &egui::Context) {
        // Real time is independent of the frame rate: the pacer follows the wall clock; while
        // running the app repaints at the display rate, frozen it asks for nothing.
        if self.board.run_state == RunState::Running {
            ctx.request_repaint();
        } else if self.session.remote().is_some() {
            // A server's session moves on its own: look for its frames.
            ctx.request_repaint_after(std::time::Duration::from_millis(30));
        }
        if let Some(q) = self.soak.quit_after {
            let left = q - self.soak.started.elapsed().as_secs_f64();
            if left <= 0.0 {
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            } else {
                // A frozen console asks for no frames: wake up for the measured run's end.
                ctx.request_repaint_after(std::time::Duration::from_secs_f64(left));
            }
        }
    }

    fn main_area(&mut self, ui: &mut egui::Ui) {
        let tab = self.prefs.tab;
        let (mut c, views) = self.console();
        match tab {
            Tab::Charts => {
                views.chart_controls.ui(ui, &mut c);
                views.charts.ui(ui, &mut c);
            }
            Tab::Circuit => views.circuit.ui(ui, &mut c),
            Tab::Attitude => views.attitude.ui(ui, &mut c),
            Tab::Alarms => views.alarms.ui(ui, &mut c),
            Tab::Log => views.log.ui(ui, &mut c),
            Tab::Workbench => views.workbench.ui(ui, &mut c),
            // Views that act on the console itself (open a case, a run, start an analysis).
            Tab::Campaign => self.campaign_tab(ui),
            Tab::Records => self.records_tab(ui),
            Tab::Analysis => self.analysis_tab(ui),
        }
    }

    /// The campaign's heat map and table; a chosen case opens in the workbench.
    fn campaign_tab(&mut self, ui: &mut egui::Ui) {
        let Some(view) = &mut self.campaign else {
            ui.label("No campaign is open: tvc campaign SCENARIO --times … --out DIR writes one, tvc-gui --campaign DIR opens it here.");
            return;
        };
        if crate::campaign::show(ui, view) {
            match self.open_case() {
                Ok(()) => self.prefs.tab = Tab::Workbench,
                Err(e) => self.session.tell(format!("the case did not open: {e}")),
            }
        }
    }

    /// The training records; a chosen run opens in review.
    fn records_tab(&mut self, ui: &mut egui::Ui) {
        let Some(view) = &mut self.records else {
            ui.label(
                "No training records on this console: a console attached to a station reads them there (tvc records).",
            );
            return;
        };
        if let Some(run) = crate::records::show(ui, view)
            && let Err(e) = self.review_run(&run)
        {
            self.session.tell(format!("the run did not open in review: {e}"));
        }
    }

    /// The linear analysis of the present configuration and controller, run on demand.
    fn analysis_tab(&mut self, ui: &mut egui::Ui) {
        let stale = self
            .analysis
            .as_ref()
            .is_none_or(|j| j.config != self.session.params().name || j.controller != self.board.controller);
        ui.horizontal(|ui| {
            let label = if self.analysis.is_some() { "re-run analysis" } else { "run analysis" };
            if ui.button(label).clicked() {
                self.start_analysis();
            }
            if stale && self.analysis.is_some() {
                ui.label("(the controller or configuration changed since)");
            }
        });
        match &self.analysis {
            Some(job) => crate::analysis::show(ui, job),
            None => {
                ui.label("Bode plots and margins of the present configuration and controller's loops, and the Section 2.8 step check: press run analysis.");
            }
        }
    }
}

/// Give the proportional font the symbols the console draws (status dots, arrows, ∠): the
/// default Ubuntu face lacks them and the bundled Hack face has them.
pub fn install_fonts(ctx: &egui::Context) {
    let mut fonts = egui::FontDefinitions::default();
    if fonts.font_data.contains_key("Hack") {
        fonts.families.entry(egui::FontFamily::Proportional).or_default().push("Hack".to_owned());
    }
    ctx.set_fonts(fonts);
}

impl<S: Driven> ConsoleApp<S> {
    /// The run's figures: frames and frame rate, UI time per frame, simulated against wall
    /// time, worst lag, overruns, CPU.
    #[must_use]
    pub fn run_figures(&self) -> String {
        let wall = self.soak.started.elapsed().as_secs_f64().max(1e-9);
        let t = &self.timing;
        let simulated = self.session.time() - self.soak.sim_start;
        let cpu = tvc_core::pacing::process_cpu_seconds() - self.soak.cpu_start;
        format!(
            "frames {} in {wall:.1} s ({:.1} fps); ui {:.2} ms mean, {:.2} ms worst per frame ({:.2} ms after warm-up); simulated {simulated:.2} s ({:.4}× real time); worst lag {:.1} ms; overruns {}; cpu {cpu:.2} s ({:.1} % of one core)",
            t.total_frames,
            t.total_frames as f64 / wall,
            1e3 * t.total_ui / (t.total_frames.max(1) as f64),
            1e3 * t.worst_ui,
            1e3 * t.worst_ui_steady,
            simulated / wall,
            1e3 * self.soak.worst_lag,
            self.session.overruns(),
            100.0 * cpu / wall,
        )
    }
}

impl<S: Driven> eframe::App for ConsoleApp<S> {
    fn on_exit(&mut self, _gl: Option<&eframe::glow::Context>) {
        if let Some(path) = &self.soak.stats_path
            && let Err(e) = std::fs::write(path, format!("{}\n", self.run_figures()))
        {
            eprintln!("error: writing {}: {e}", path.display());
        }
        if let Err(e) = self.session.close() {
            eprintln!("error: the recording was not closed: {e}");
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.prefs.window = self.chart_view.time.window();
        eframe::set_value(storage, PREFS_KEY, &self.prefs);
    }
}
