//! The terminal console: an operator's view of one [`Session`].
//!
//! State, update, draw: [`App`] holds the session and what the screen shows (chart window,
//! paused view, help, command line); keys become [`Action`]s in [`App::on_key`]; [`App::draw`]
//! only reads. The simulation runs in the session's pacer; drawing never steps it.

pub mod bench;
mod draw;
pub mod terminal;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseEvent, MouseEventKind};
use tvc_core::bindings::{self, Bound, Key, ViewChange};
use tvc_core::{Command, CommandError, Effect, Outcome, Session};
use tvc_faces::Driven;
use tvc_faces::chart_window::{ChartWindow, DEFAULT_WINDOW, ResetConfirmation, ResetPress};

/// What a key or the mouse asks for: a key typed into the command line, a session command,
/// or a change of this face's view (the one key table's [`ViewChange`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// A key of the workbench (while it is open).
    Bench(bench::BenchAction),
    /// A key typed into the command line.
    Type(char),
    /// Delete the last character of the command line.
    Backspace,
    /// Run the command line.
    Submit,
    /// Close the command line.
    Cancel,
    /// A session command.
    Session(Command),
    /// A change of the console's view.
    View(ViewChange),
    /// Move the malfunction menu's cursor (the class view is open).
    Menu(i32),
    /// Put the malfunction under the menu's cursor on the command line, to fire or arm.
    MenuPick,
    /// A key of the campaign view (while it is shown).
    Campaign(CampaignKey),
    /// Show (or hide) the followed trainee's training records (the class view is open).
    Records,
}

/// What a key does in the campaign view.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CampaignKey {
    /// Move the selection by rows.
    Move(isize),
    /// Sort on the next column (again on the same: reversed).
    NextSort,
    /// Open the selected case: its run to the end, its twin's rows for the workbench.
    Open,
}

/// Which lower chart channels are shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelSet {
    /// Currents and supply pressure.
    CurrentsAndSupply,
    /// Spool positions and supply flows.
    SpoolsAndFlows,
}

/// Longest command line kept, characters (a paste beyond it is cut, with a message): the
/// core's, the same on every face and over the network.
pub const MAX_LINE: usize = tvc_core::MAX_LINE;

/// The console's state, on a session here ([`Session`]) or on a server
/// ([`tvc_net::Remote`]): it draws from the seat's view and sends through it.
pub struct App<S: Driven = Session> {
    /// The session it drives.
    pub session: S,
    /// Help overlay shown.
    pub help: bool,
    /// The lesson view is over the charts (other keys still act).
    pub lesson_view: bool,
    /// The instructor's class view and malfunction menu are over the charts.
    pub(crate) class_view: bool,
    /// The workbench over the charts, while open.
    pub bench: Option<bench::Bench>,
    /// The malfunction menu's cursor.
    pub(crate) menu: usize,
    /// The command line, while typing.
    pub input: Option<String>,
    /// The charts' time window: following the simulation or paused, the read-out cursor.
    pub charts: ChartWindow,
    /// `r` was pressed once: the next `r` resets, any other key cancels.
    pub(crate) reset: ResetConfirmation,
    /// What the event log shows.
    pub(crate) log_filter: tvc_core::log::LogFilter,
    /// Lines the event log is scrolled back from its newest.
    pub log_scroll: usize,
    /// The paused charts' traces, drawn once and kept, so a paused view never changes.
    pub(crate) frozen: std::cell::RefCell<Option<draw::Frozen>>,
    /// Charts autoscale to their data (else fixed physical ranges).
    pub(crate) autoscale: bool,
    /// Lower chart channels.
    pub(crate) channels: ChannelSet,
    /// Expert view.
    pub(crate) expert: bool,
    /// Frames drawn per second (measured by the terminal loop; 0 in tests).
    pub(crate) fps: f64,
    /// Quit requested.
    pub quit: bool,
    /// A campaign's result (`--campaign DIR`), and whether its view is over the charts.
    pub campaign: Option<tvc_faces::campaign::CampaignView>,
    /// The campaign view is shown.
    pub campaign_shown: bool,
    /// The training records the class view reads (`--records`), and their tables for the
    /// followed trainee while shown.
    pub(crate) records: Option<String>,
    /// The followed trainee's records as shown, while they are.
    pub(crate) records_shown: Option<String>,
}

impl<S: Driven> App<S> {
    /// The followed trainee's history and their lesson's statistics, as `tvc records`
    /// prints them (the store's error, when it cannot be read).
    fn followed_records(&self) -> String {
        let Some(target) = &self.records else {
            return "no training records on this console: give --records FILE|URL (the station's store)".into();
        };
        let Some(row) = self.session.remote().and_then(|r| r.class().get(r.selected()).cloned()) else {
            return "no trainee followed yet (the class arrives twice a second)".into();
        };
        let mut out = String::new();
        let read = tvc_records::Store::open(target).map_err(anyhow::Error::from).and_then(|store| {
            crate::records::trainee_table(&store, &row.trainee, &mut out)?;
            out.push('\n');
            crate::records::lesson_table(&store, &row.lesson, &mut out)
        });
        match read {
            Ok(()) => out,
            Err(e) => format!("{e:#}"),
        }
    }

    /// A console on a session.
    #[must_use]
    pub fn new(session: S) -> Self {
        Self {
            session,
            help: false,
            lesson_view: false,
            class_view: false,
            bench: None,
            menu: 0,
            input: None,
            charts: ChartWindow::default(),
            reset: ResetConfirmation::default(),
            log_filter: tvc_core::log::LogFilter::All,
            log_scroll: 0,
            frozen: std::cell::RefCell::new(None),
            autoscale: true,
            channels: ChannelSet::CurrentsAndSupply,
            expert: false,
            fps: 0.0,
            quit: false,
            campaign: None,
            campaign_shown: false,
            records: None,
            records_shown: None,
        }
    }

    /// A console whose class view reads the training records at `target` (a station's
    /// shared store: a path or a PostgreSQL URL).
    #[must_use]
    pub fn with_records(mut self, target: String) -> Self {
        self.records = Some(target);
        self
    }

    /// A console on a campaign's result: its view shown, on the worst case's run.
    ///
    /// # Errors
    /// The seat cannot take the case's session (a seat on a server), or the case does not run.
    pub fn with_campaign(mut self, view: tvc_faces::campaign::CampaignView) -> Result<Self, String> {
        self.campaign = Some(view);
        self.open_case()?;
        self.campaign_shown = true;
        Ok(self)
    }

    /// Open the campaign's selected case as the session.
    fn open_case(&mut self) -> Result<(), String> {
        let Some(view) = &mut self.campaign else { return Err("no campaign: open one with tvc --campaign DIR".into()) };
        let opened = view.open_selected()?;
        self.session.take_session(opened.session)?;
        self.charts.live();
        Ok(())
    }

    /// Map a key to an action (the command line takes keys while open).
    #[must_use]
    pub fn key_action(&self, key: KeyEvent) -> Option<Action> {
        if key.modifiers.contains(KeyModifiers::CONTROL) && key.code == KeyCode::Char('c') {
            return Some(Action::View(ViewChange::Quit));
        }
        if self.input.is_some() {
            return match key.code {
                KeyCode::Enter => Some(Action::Submit),
                KeyCode::Esc => Some(Action::Cancel),
                KeyCode::Backspace => Some(Action::Backspace),
                KeyCode::Char(c) => Some(Action::Type(c)),
                _ => None,
            };
        }
        if self.help {
            return Some(Action::View(ViewChange::ToggleHelp));
        }
        // The class view's menu takes the arrows and Enter; every other key acts as ever.
        if self.class_view {
            match key.code {
                KeyCode::Up => return Some(Action::Menu(-1)),
                KeyCode::Down => return Some(Action::Menu(1)),
                KeyCode::Enter => return Some(Action::MenuPick),
                KeyCode::Esc if self.records_shown.is_some() => return Some(Action::Records),
                KeyCode::Esc => return Some(Action::View(ViewChange::ToggleClass)),
                KeyCode::Char('h') => return Some(Action::Records),
                _ => {}
            }
        }
        // The campaign view takes the arrows, s, Enter and Esc; other keys act as ever.
        if self.campaign_shown && self.campaign.is_some() {
            match key.code {
                KeyCode::Up => return Some(Action::Campaign(CampaignKey::Move(-1))),
                KeyCode::Down => return Some(Action::Campaign(CampaignKey::Move(1))),
                KeyCode::PageUp => return Some(Action::Campaign(CampaignKey::Move(-10))),
                KeyCode::PageDown => return Some(Action::Campaign(CampaignKey::Move(10))),
                KeyCode::Char('s') => return Some(Action::Campaign(CampaignKey::NextSort)),
                KeyCode::Enter => return Some(Action::Campaign(CampaignKey::Open)),
                KeyCode::Esc => return Some(Action::View(ViewChange::ToggleCampaign)),
                _ => {}
            }
        }
        // The workbench's picker takes every key; the workbench itself Tab, Enter, ( ) and Esc.
        if let Some(b) = &self.bench {
            use bench::BenchAction as B;
            if b.picking.is_some() {
                return match key.code {
                    KeyCode::Char(c) => Some(Action::Bench(B::Type(c))),
                    KeyCode::Backspace => Some(Action::Bench(B::Backspace)),
                    KeyCode::Up => Some(Action::Bench(B::Move(-1))),
                    KeyCode::Down => Some(Action::Bench(B::Move(1))),
                    KeyCode::Enter => Some(Action::Bench(B::Take)),
                    KeyCode::Esc => Some(Action::Bench(B::Close)),
                    _ => None,
                };
            }
            match key.code {
                KeyCode::Tab => return Some(Action::Bench(B::NextSlot)),
                KeyCode::Enter => return Some(Action::Bench(B::Pick)),
                KeyCode::Char('(') => return Some(Action::Bench(B::Cursor(true))),
                KeyCode::Char(')') => return Some(Action::Bench(B::Cursor(false))),
                KeyCode::Esc => return Some(Action::Bench(B::Close)),
                _ => {}
            }
        }
        // A hotkey is a plain key: Ctrl or Alt with a letter (a terminal's own shortcuts,
        // a slip of the finger) must not fail a pump or switch the supply.
        if key.modifiers.intersects(KeyModifiers::CONTROL | KeyModifiers::ALT) {
            return None;
        }
        let shift = key.modifiers.contains(KeyModifiers::SHIFT);
        let key = match key.code {
            KeyCode::Char(c) => Key::Char(c),
            KeyCode::Up => Key::Up,
            KeyCode::Down => Key::Down,
            KeyCode::Left => Key::Left,
            KeyCode::Right => Key::Right,
            KeyCode::PageUp => Key::PageUp,
            KeyCode::PageDown => Key::PageDown,
            KeyCode::Home => Key::Home,
            KeyCode::End => Key::End,
            KeyCode::F(1) => Key::F1,
            KeyCode::Enter => Key::Enter,
            _ => return None,
        };
        let bound = bindings::lookup(key, shift, true)?;
        if let Some(c) = bound.command(self.expert) {
            return Some(Action::Session(c));
        }
        let Bound::View(v) = bound else { return None };
        Some(Action::View(v))
    }

    /// Map a mouse event: the wheel zooms the chart window.
    #[must_use]
    pub fn mouse_action(&self, m: MouseEvent) -> Option<Action> {
        match m.kind {
            MouseEventKind::ScrollUp => Some(Action::View(ViewChange::Zoom(0.5))),
            MouseEventKind::ScrollDown => Some(Action::View(ViewChange::Zoom(2.0))),
            _ => None,
        }
    }

    /// Handle a key.
    pub fn on_key(&mut self, key: KeyEvent) {
        let action = self.key_action(key);
        if let Some(said) = self.reset.other_key(matches!(action, Some(Action::View(ViewChange::Reset)))) {
            self.session.tell(said);
        }
        if let Some(a) = action {
            self.apply(a);
        }
    }

    /// The oldest and newest chart times held.
    fn chart_span(&self) -> (f64, f64) {
        let h = self.session.history();
        let latest = h.latest().map_or(0.0, |r| r[0]);
        (h.start().unwrap_or(0.0).min(latest), latest)
    }

    /// Pasted text (bracketed paste): always text for the command line, never keys, so a
    /// paste cannot switch the supply or acknowledge alarms. Line breaks become spaces; the
    /// line is left for the operator to check and run with Enter.
    pub fn on_paste(&mut self, text: &str) {
        let line = self.input.get_or_insert_with(String::new);
        let room = MAX_LINE.saturating_sub(line.chars().count());
        line.extend(text.chars().map(|c| if c.is_control() { ' ' } else { c }).take(room));
        if text.chars().count() > room {
            self.session.tell(format!("pasted text cut at {MAX_LINE} characters"));
        }
    }

    /// Follow the session's reply to a command: the message line already shows it (a
    /// refusal in red); a jump in simulated time takes paused charts back to live.
    fn follow(&mut self, reply: Option<Result<Outcome, CommandError>>) {
        if let Some(Ok(Outcome { effect, .. })) = reply {
            self.follow_effect(effect);
        }
    }

    fn follow_effect(&mut self, effect: Effect) {
        self.charts.follow(effect);
    }

    /// Follow what the server's replies say this console's commands changed, as a local
    /// session's outcome is followed.
    pub fn follow_replies(&mut self) {
        for effect in self.session.take_effects() {
            self.follow_effect(effect);
        }
    }

    /// Apply an action.
    pub fn apply(&mut self, a: Action) {
        match a {
            Action::Bench(b) => {
                let latest = self.session.history().latest().map_or(0.0, |r| r[0]);
                let at = self.charts.cursor().filter(|_| self.charts.paused()).unwrap_or(self.charts.range(latest).1);
                if let Some(bench) = &mut self.bench
                    && !bench.apply(b, at)
                {
                    self.bench = None;
                }
            }
            Action::Campaign(k) => {
                if let Some(view) = &mut self.campaign {
                    match k {
                        CampaignKey::Move(d) => view.step(d),
                        CampaignKey::NextSort => view.next_sort(),
                        CampaignKey::Open => match self.open_case() {
                            Ok(()) => self.campaign_shown = false,
                            Err(e) => self.session.tell(format!("the case did not open: {e}")),
                        },
                    }
                }
            }
            Action::Type(c) => {
                if let Some(s) = &mut self.input
                    && s.chars().count() < MAX_LINE
                {
                    s.push(c);
                }
            }
            Action::Backspace => {
                if let Some(s) = &mut self.input {
                    s.pop();
                }
            }
            Action::Submit => {
                if let Some(line) = self.input.take() {
                    let reply = self.session.run_line(&line);
                    self.follow(reply);
                }
            }
            Action::Cancel => self.input = None,
            Action::Session(c) => {
                let reply = self.session.execute(c);
                self.follow(reply);
            }
            Action::Menu(step) => {
                let n = tvc_core::malfunctions().len();
                self.menu = (self.menu as i64 + i64::from(step)).rem_euclid(n as i64) as usize;
            }
            Action::Records => {
                self.records_shown = match self.records_shown.take() {
                    Some(_) => None,
                    None => Some(self.followed_records()),
                };
            }
            Action::MenuPick => {
                if let Some((_, fault)) = tvc_core::malfunctions().get(self.menu) {
                    self.input = Some(format!("arm {fault} "));
                    self.session.tell(
                        "Enter fires it now; or add: at T · when SIGNAL above|below V · on alarm NAME · on ack · delay D · every",
                    );
                }
            }
            Action::View(v) => self.view(v),
        }
    }

    /// A key that changes what this console shows (the chart window's keys by its rule).
    fn view(&mut self, v: ViewChange) {
        match v {
            ViewChange::ToggleCampaign => {
                if self.campaign.is_some() {
                    self.campaign_shown = !self.campaign_shown;
                } else {
                    self.campaign_shown = false;
                    self.session
                        .tell("no campaign: open one with tvc --campaign DIR (written by tvc campaign --out DIR)");
                }
            }
            ViewChange::ToggleWorkbench => {
                self.bench = if self.bench.is_some() { None } else { Some(bench::Bench::default()) };
            }
            ViewChange::Quit => self.quit = true,
            ViewChange::ToggleHelp => self.help = !self.help,
            ViewChange::ToggleLesson => {
                if self.session.board().course.lesson.is_some() {
                    self.lesson_view = !self.lesson_view;
                } else {
                    self.lesson_view = false;
                    self.session.tell("no lesson loaded: open a lesson file (tvc LESSON.toml)");
                }
            }
            ViewChange::OpenCommandLine => self.input = Some(String::new()),
            v @ (ViewChange::ToggleChartPause
            | ViewChange::Scroll(_)
            | ViewChange::Cursor(_)
            | ViewChange::ChartsToStart
            | ViewChange::ChartsToLive
            | ViewChange::Zoom(_)) => {
                if let Ok(Some(said)) = self.charts.key(v, self.chart_span()) {
                    self.session.tell(said);
                }
            }
            ViewChange::ToggleAutoscale => {
                self.autoscale = !self.autoscale;
                self.session.tell(if self.autoscale {
                    "charts autoscale to their data"
                } else {
                    "charts on fixed physical ranges"
                });
            }
            ViewChange::NextLogFilter => {
                self.log_filter = self.log_filter.next();
                self.log_scroll = 0;
                self.session.tell(format!("event log: {}", self.log_filter.name()));
            }
            ViewChange::ScrollLog(n) => {
                self.log_scroll = self.log_scroll.saturating_add_signed(n as isize);
            }
            ViewChange::DefaultWindow => {
                self.charts.set_window(DEFAULT_WINDOW);
                self.autoscale = true;
                self.session.tell(format!("chart window {DEFAULT_WINDOW} s, autoscale (the default)"));
            }
            ViewChange::Reset => match self.reset.press() {
                ResetPress::Reset => {
                    let reply = self.session.execute(Command::Reset);
                    self.follow(reply);
                }
                ResetPress::Ask => {
                    let prompt = self.session.reset_prompt();
                    self.session.tell(prompt);
                }
            },
            ViewChange::NextChannels => {
                self.channels = match self.channels {
                    ChannelSet::CurrentsAndSupply => ChannelSet::SpoolsAndFlows,
                    ChannelSet::SpoolsAndFlows => ChannelSet::CurrentsAndSupply,
                }
            }
            ViewChange::ToggleExpert => self.expert = !self.expert,
            ViewChange::ToggleClass => {
                tvc_faces::driven::toggle_class(&mut self.session, &mut self.class_view, "tvc");
            }
            ViewChange::NextTrainee(step) => {
                if tvc_faces::driven::follow_next(&mut self.session, step, "tvc") {
                    self.charts.live();
                }
            }
            ViewChange::ToggleControl => tvc_faces::driven::toggle_control(&mut self.session, "tvc"),
        }
    }
}
