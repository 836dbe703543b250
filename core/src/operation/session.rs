//! The operator session: one engine with its pacing, the command language, validation with
//! visible refusals, alarms and recording. Both consoles drive a `Session` and only
//! translate input and draw, so they behave alike and a test can drive either without a
//! screen.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use crate::control::sensing::SensorFault;
use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::operation::command::{Command, CommandError, Effect, Fault, Outcome, When};
use crate::operation::grading::Grader;
use crate::operation::scenario::Scenario;
use crate::sim::engine::{Engine, EngineConfig, Snapshot};
use crate::sim::event::Event;
use crate::sim::history::History;
use crate::sim::pacing::{PaceReport, Pacer, Rate, WallClock};
use crate::sim::trigger::{Condition, Trigger};

use crate::sim::waveform::{Shape, Waveform};

/// Writes a session's debrief (its page and charts) into `dir` under names that start with
/// `stem`, and returns the page's path. The core draws nothing: a face installs one (the
/// `tvc-debrief` crate's), and without one a lesson's end says that no debrief was written.
pub trait DebriefWriter: Send + Sync {
    /// Write the debrief of `session`.
    ///
    /// # Errors
    /// A file cannot be written.
    fn write(&self, session: &Session, dir: &Path, stem: &str) -> std::io::Result<PathBuf>;

    /// Where a debrief goes when the session recorded nothing (never the current folder).
    fn default_dir(&self) -> PathBuf;
}

/// Simulated time between automatic rewind points, s.
pub const REWIND_INTERVAL: f64 = 5.0;
/// Automatic rewind points kept (ten minutes of simulated time at the interval).
pub const REWIND_POINTS: usize = 120;

/// Whether simulated time is moving.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RunState {
    /// Following the wall clock at the chosen rate.
    Running,
    /// Frozen by the operator.
    Frozen,
    /// Stopped by the engine (a state diverged); only a reset goes on.
    Halted,
}

impl RunState {
    /// The word a status bar shows.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RunState::Running => "running",
            RunState::Frozen => "frozen",
            RunState::Halted => "halted",
        }
    }
}

/// The scenario a session runs: what the console says it is running, and where it ends.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioInfo {
    /// Its name.
    pub name: String,
    /// Its description.
    pub description: String,
    /// Its duration, s: at the end the session freezes with a message.
    pub duration: f64,
    /// Whether the end has been reached (and the operator told).
    pub ended: bool,
    /// The lesson it teaches, if it is one.
    pub lesson: Option<crate::operation::scenario::Lesson>,
}

/// A snapshot the session keeps: the engine's, with the lesson's grading at the same instant.
#[derive(Debug)]
pub struct Kept {
    snapshot: Snapshot,
    grader: Option<Grader>,
}

impl Kept {
    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.snapshot.time()
    }
}

/// Typed command lines kept for recall.
pub const LINE_HISTORY: usize = 200;

/// The operator session.
pub struct Session {
    engine: Engine,
    history: History,
    history_seen: u64,
    lines: VecDeque<String>,
    snapshots: Vec<(String, Kept)>,
    rewind: VecDeque<Kept>,
    scenario: Option<ScenarioInfo>,
    grader: Option<Grader>,
    debrief: Option<PathBuf>,
    debrief_writer: Option<std::sync::Arc<dyn DebriefWriter>>,
    debrief_dir: Option<PathBuf>,
    last_recording: Option<PathBuf>,
    auto_debrief: bool,
    pacer: Pacer,
    messages: VecDeque<String>,
    record_dir: PathBuf,
    records: u32,
    last_report: PaceReport,
    params_source: String,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session").field("engine", &self.engine).finish_non_exhaustive()
    }
}

impl Session {
    /// A session on an engine configuration, at 1× real time.
    #[must_use]
    pub fn new(config: EngineConfig) -> Self {
        Self::with_engine(Engine::new(config))
    }

    /// A session running a scenario's events.
    #[must_use]
    pub fn from_scenario(s: &Scenario) -> Self {
        let mut session = Self::with_engine(s.engine());
        session.params_source.clone_from(&s.params_source);
        session.scenario = Some(ScenarioInfo {
            name: s.name.clone(),
            description: s.description.clone(),
            duration: s.duration,
            ended: false,
            lesson: s.lesson.clone(),
        });
        session.grader = s.lesson.as_ref().filter(|l| !l.criteria.is_empty()).map(|l| Grader::new(&l.criteria));
        session.rewind.clear();
        session.keep_rewind_point();
        session.pacer.set_stop_time(Some(s.duration));
        // What is running, on the message line from the start.
        let what = if s.description.is_empty() { String::new() } else { format!(": {}", s.description) };
        session.say(format!("scenario {}{what} ({:.1} s)", s.name, s.duration));
        session
    }

    fn with_engine(engine: Engine) -> Self {
        let mut s = Self {
            params_source: engine.params().name.clone(),
            engine,
            history: History::default(),
            history_seen: 0,
            lines: VecDeque::new(),
            snapshots: Vec::new(),
            rewind: VecDeque::new(),
            scenario: None,
            grader: None,
            debrief: None,
            debrief_writer: None,
            debrief_dir: None,
            last_recording: None,
            auto_debrief: true,
            pacer: Pacer::new(Rate::Factor(1.0)),
            messages: VecDeque::new(),
            record_dir: PathBuf::from("."),
            records: 0,
            last_report: PaceReport::default(),
        };
        s.keep_rewind_point();
        s
    }

    /// How the configuration is named in a saved session: an embedded name or a file path.
    pub fn set_params_source(&mut self, source: &str) {
        self.params_source = source.to_string();
    }

    /// Write the session so far as a scenario file that replays it exactly.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save_scenario(&self, path: &Path) -> std::io::Result<()> {
        let name = path.file_stem().map_or("session".into(), |s| s.to_string_lossy().into_owned());
        std::fs::write(
            path,
            // At least one step: a session saved at t = 0 (after a reset) still replays.
            crate::operation::scenario::write_toml(
                &name,
                &self.params_source,
                &self.engine,
                self.engine.time().max(self.engine.dt()),
            ),
        )
    }

    /// Where recordings without a name go.
    pub fn set_record_dir(&mut self, dir: &Path) {
        self.record_dir = dir.to_path_buf();
    }

    /// The engine.
    #[must_use]
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine, to step it directly (tests, headless runs).
    pub fn engine_mut(&mut self) -> &mut Engine {
        &mut self.engine
    }

    /// The whole session's telemetry for charts (brought up to date by [`Session::tick`],
    /// [`Session::execute`] and [`Session::sync_history`]).
    #[must_use]
    pub fn history(&self) -> &History {
        &self.history
    }

    /// Take into the chart history the samples the engine logged since the last call (after
    /// stepping the engine directly).
    pub fn sync_history(&mut self) {
        let ring = self.engine.telemetry();
        for s in ring.since(self.history_seen) {
            self.history.push(s);
        }
        if let Some(g) = &mut self.grader {
            g.observe(&self.engine, ring.since(self.history_seen));
        }
        self.history_seen = ring.total();
        self.keep_rewind_point();
    }

    /// Take an automatic rewind point when [`REWIND_INTERVAL`] has passed since the last.
    fn keep_rewind_point(&mut self) {
        let t = self.engine.time();
        let due = self.rewind.back().is_none_or(|s| t >= s.time() + REWIND_INTERVAL - 1e-9);
        if due && self.engine.halt().is_none() {
            if self.rewind.len() == REWIND_POINTS {
                self.rewind.pop_front();
            }
            self.rewind.push_back(self.keep());
        }
    }

    fn keep(&self) -> Kept {
        Kept { snapshot: self.engine.snapshot(), grader: self.grader.clone() }
    }

    /// The lesson's grading, when the scenario is a lesson with criteria.
    #[must_use]
    pub fn grader(&self) -> Option<&Grader> {
        self.grader.as_ref()
    }

    /// Once the lesson is judged: whether it passed, and the line a console shows
    /// (`lesson PASSED · debrief PATH`).
    #[must_use]
    pub fn lesson_outcome(&self) -> Option<(bool, String)> {
        let g = self.grader.as_ref().filter(|g| g.finished())?;
        let passed = g.passed()?;
        let debrief = self.debrief.as_ref().map_or(String::new(), |p| format!(" · debrief {}", p.display()));
        Some((passed, format!("lesson {}{debrief}", if passed { "PASSED" } else { "FAILED" })))
    }

    /// The debrief written at the end of the lesson, if one was.
    #[must_use]
    pub fn debrief(&self) -> Option<&Path> {
        self.debrief.as_deref()
    }

    /// Named snapshots, in the order taken.
    #[must_use]
    pub fn snapshots(&self) -> &[(String, Kept)] {
        &self.snapshots
    }

    /// Times of the automatic rewind points held, s.
    pub fn rewind_points(&self) -> impl Iterator<Item = f64> + '_ {
        self.rewind.iter().map(Kept::time)
    }

    fn restore_snapshot(&mut self, k: &Kept) {
        self.engine.restore(&k.snapshot);
        self.grader.clone_from(&k.grader);
        if let Some(info) = &mut self.scenario {
            info.ended = false;
        }
        let t = self.engine.time();
        self.history.truncate_after(self.engine.telemetry().latest().map_or(f64::NEG_INFINITY, |r| r.t_s));
        self.history_seen = self.engine.telemetry().total();
        while self.rewind.back().is_some_and(|r| r.time() > t + 1e-9) {
            self.rewind.pop_back();
        }
        self.pacer.reanchor();
    }

    /// Command lines typed so far, oldest first (at most [`LINE_HISTORY`]).
    #[must_use]
    pub fn line_history(&self) -> &VecDeque<String> {
        &self.lines
    }

    /// The scenario being run, if the session was opened on one.
    #[must_use]
    pub fn scenario(&self) -> Option<&ScenarioInfo> {
        self.scenario.as_ref()
    }

    /// At the scenario's end: freeze and say so, once (resuming runs on past it).
    fn check_scenario_end(&mut self) {
        let t = self.engine.time();
        let Some(info) = &mut self.scenario else { return };
        if info.ended || t < info.duration - 0.5 * self.engine.dt() {
            return;
        }
        info.ended = true;
        let m = format!(
            "end of scenario {} at {:.3} s: frozen (resume runs on, reset starts again)",
            info.name, info.duration
        );
        let lesson = info.lesson.is_some();
        self.pacer.set_stop_time(None);
        self.pacer.set_paused(true);
        self.engine.note(&m);
        self.say(m);
        if let Some(g) = &mut self.grader {
            g.finish(t);
            let word = match g.passed() {
                Some(true) => "PASSED",
                Some(false) => "FAILED",
                None => "not graded",
            };
            let m = format!("lesson {word}");
            self.engine.note(&m);
            self.say(m);
        }
        if lesson && self.auto_debrief {
            match self.write_debrief() {
                Ok(path) => self.say(format!("debrief written to {}", path.display())),
                Err(e) => self.say(format!("debrief not written: {e}")),
            }
        }
    }

    /// Whether the end of a lesson writes its debrief (on by default; a headless run without
    /// a recording turns it off).
    pub fn set_auto_debrief(&mut self, on: bool) {
        self.auto_debrief = on;
    }

    /// Run headless (no wall clock) until `t_end`, keeping the chart history, the rewind
    /// points and the grading up to date, and ending the scenario there if it ends there.
    ///
    /// # Errors
    /// The engine halted.
    pub fn run_headless(&mut self, t_end: f64) -> Result<(), crate::sim::engine::Halt> {
        while self.engine.time() < t_end - 0.5 * self.engine.dt() {
            let until = (self.engine.time() + 1.0).min(t_end);
            let r = self.engine.run_until(until);
            self.sync_history();
            r?;
        }
        if self.scenario.as_ref().is_some_and(|i| !i.ended && t_end >= i.duration - 0.5 * self.engine.dt()) {
            // The state at the end is logged, as a headless run's recording ends on it.
            self.engine.log_final_sample();
            self.sync_history();
        }
        self.check_scenario_end();
        Ok(())
    }

    /// Install what writes the debrief (a face's: the core draws nothing).
    pub fn set_debrief_writer(&mut self, writer: std::sync::Arc<dyn DebriefWriter>) {
        self.debrief_writer = Some(writer);
    }

    /// Where a debrief goes when nothing was recorded (else the writer's default folder).
    pub fn set_debrief_dir(&mut self, dir: &Path) {
        self.debrief_dir = Some(dir.to_path_buf());
    }

    /// Write the debrief beside the recording (the one running, or the last one made), or in
    /// the debrief folder when nothing was recorded.
    ///
    /// # Errors
    /// No writer is installed, or a file cannot be written.
    pub fn write_debrief(&mut self) -> std::io::Result<PathBuf> {
        let Some(writer) = self.debrief_writer.clone() else {
            return Err(std::io::Error::other("no debrief writer in this face"));
        };
        let recording = self.engine.recording().map(|r| r.path().to_path_buf()).or_else(|| self.last_recording.clone());
        let (dir, stem) = match &recording {
            Some(p) => (
                p.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf),
                p.file_stem().map_or_else(|| "session".into(), |s| s.to_string_lossy().into_owned()),
            ),
            None => {
                let name = self.scenario.as_ref().map_or("session", |i| i.name.as_str());
                let slug: String = name
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' })
                    .collect();
                let dir = self.debrief_dir.clone().unwrap_or_else(|| writer.default_dir());
                (dir, format!("tvc-{}", slug.trim_matches('-')))
            }
        };
        let path = writer.write(self, &dir, &stem)?;
        self.debrief = Some(path.clone());
        Ok(path)
    }

    /// Running, frozen or halted.
    #[must_use]
    pub fn run_state(&self) -> RunState {
        if self.engine.halt().is_some() {
            RunState::Halted
        } else if self.pacer.paused() {
            RunState::Frozen
        } else {
            RunState::Running
        }
    }

    /// The pacer (rate, paused, overruns).
    #[must_use]
    pub fn pacer(&self) -> &Pacer {
        &self.pacer
    }

    /// What the last tick did.
    #[must_use]
    pub fn last_report(&self) -> &PaceReport {
        &self.last_report
    }

    /// Operator messages (confirmations and refusals), newest last.
    #[must_use]
    pub fn messages(&self) -> &VecDeque<String> {
        &self.messages
    }

    /// Put a message on the operator's message line (what a console tells the operator of
    /// its own view: a refusal of a key, say).
    pub fn tell(&mut self, m: impl Into<String>) {
        self.say(m.into());
    }

    fn say(&mut self, m: String) {
        if self.messages.len() == 50 {
            self.messages.pop_front();
        }
        self.messages.push_back(m);
    }

    /// Advance with the wall clock, spending at most `budget` seconds.
    pub fn tick(&mut self, clock: &dyn WallClock, budget: f64) -> PaceReport {
        if self.engine.halt().is_some() {
            return PaceReport::default();
        }
        let advanced = self.pacer.advance(&mut self.engine, clock, budget);
        self.engine.hand_over_recording(self.engine.time(), false);
        self.sync_history();
        self.check_scenario_end();
        match advanced {
            Ok(r) => {
                if r.overrun {
                    // In the log, not on the message line: the reply to the operator's last
                    // command stays in view.
                    self.engine
                        .note(&format!("overrun: simulation {:.0} ms behind the wall clock, re-anchored", r.lag * 1e3));
                }
                self.last_report = r;
            }
            Err(h) => {
                self.say(format!("ALARM {h}"));
                self.last_report = PaceReport::default();
            }
        }
        self.last_report
    }

    /// What is armed, numbered as `disarm` takes them.
    #[must_use]
    pub fn armed(&self) -> Vec<(usize, &Trigger)> {
        self.engine.triggers().iter().enumerate().filter(|(_, t)| !t.spent()).map(|(i, t)| (i + 1, t)).collect()
    }

    /// The command language, for help screens.
    pub const HELP: &'static str = crate::operation::command::HELP;

    /// Read and execute a line of the command language; the line is kept for recall and the
    /// outcome on the message line, as with [`Session::execute`].
    ///
    /// # Errors
    /// The line is not a command, or the command was refused.
    pub fn run_line(&mut self, line: &str) -> Result<Outcome, CommandError> {
        let line = line.trim();
        if !line.is_empty() && self.lines.back().is_none_or(|l| l != line) {
            if self.lines.len() == LINE_HISTORY {
                self.lines.pop_front();
            }
            self.lines.push_back(line.to_string());
        }
        match line.parse::<Command>() {
            Ok(c) => self.execute(c),
            Err(e) => {
                self.say(format!("refused: {e}"));
                Err(e)
            }
        }
    }

    /// Execute a command: refuse what is out of range or not possible now, else carry it out.
    /// The one entry of every face: keys, buttons, the command line and scripts all build a
    /// [`Command`]. The outcome, or the refusal with its reason, is also put on the message
    /// line, so that nothing an operator asked for goes unanswered.
    ///
    /// # Errors
    /// The command was refused, with why.
    pub fn execute(&mut self, c: Command) -> Result<Outcome, CommandError> {
        let r = self.apply(c);
        self.sync_history();
        match &r {
            Ok(o) => self.say(o.message.clone()),
            Err(e) => self.say(format!("refused: {e}")),
        }
        r
    }

    /// What the reset key asks before it resets: what a reset restores.
    #[must_use]
    pub fn reset_prompt(&self) -> String {
        let e = &self.engine;
        let [tilt, rock] = e.initial_angles();
        format!(
            "reset? back to t = 0: tilt {tilt}°, rock {rock}°, controller {}, supply {}, no faults, alarms cleared, charts emptied; press r again to reset, any other key cancels",
            e.initial_controller().name(),
            e.initial_supply().name()
        )
    }

    /// A relative command (a nudge, a cycle, a toggle) as the absolute one it stands for now.
    fn resolve(&self, c: Command) -> Command {
        let e = &self.engine;
        match c {
            Command::Nudge(channel, delta) => {
                let present = e.commands().get(channel).value(e.time());
                let target = ((present + delta) * 100.0).round() / 100.0;
                Command::Set { channel, waveform: Waveform::hold(target) }
            }
            Command::NextController(with_open_loop) => {
                let mut list = ControllerKind::LOOP_CLOSURE.to_vec();
                if with_open_loop {
                    list.push(ControllerKind::OpenLoop);
                }
                let now = e.controller_kind();
                let i = list.iter().position(|k| *k == now).map_or(0, |i| (i + 1) % list.len());
                Command::Controller(list[i])
            }
            Command::NextSupply => {
                let all = SupplyKind::ALL;
                let i = all.iter().position(|k| *k == e.supply().kind).map_or(0, |i| (i + 1) % all.len());
                Command::Supply(all[i])
            }
            Command::NextTorqueMotors(axis) => {
                let n = e.faults().torque_motors[axis.index()];
                Command::Fault(Fault::TorqueMotors(axis, if n == 0 { 3 } else { n - 1 }))
            }
            Command::TogglePump(pump) => Command::Fault(Fault::Pump(pump, !e.supply().pump_failed[pump.index()])),
            Command::ToggleFreeze => Command::Freeze(!self.pacer.paused()),
            Command::ToggleRecording => {
                if e.recording().is_some() {
                    Command::StopRecording
                } else {
                    Command::Record(None)
                }
            }
            c => c,
        }
    }

    fn apply(&mut self, c: Command) -> Result<Outcome, CommandError> {
        use Effect::{Jump, Model, Pacing, Recording, Report};
        let t = self.engine.time();
        let p = self.engine.params();
        match self.resolve(c) {
            Command::Set { channel, mut waveform } => {
                // The same rules as a scenario file's, so that whatever is accepted here
                // replays from a saved session.
                let commands = self.engine.commands();
                let others = crate::operation::scenario::other_peaks(p, channel, |ch| *commands.get(ch));
                waveform.start = t;
                crate::operation::scenario::check_command(
                    p,
                    self.engine.controller_kind(),
                    channel,
                    &waveform,
                    waveform.shape == Shape::Hold && waveform.amplitude != 0.0,
                    others,
                )
                .map_err(|e| CommandError::Rule { field: e.field, reason: e.message })?;
                self.engine.apply(Event::Operator(Box::new(Event::Command { channel, waveform })));
                Ok(Outcome::new(Model, format!("{} ← {waveform}", channel.name())))
            }
            Command::Controller(k) => {
                self.engine.apply(Event::Operator(Box::new(Event::Controller(k))));
                Ok(Outcome::new(Model, format!("controller {}", k.name())))
            }
            Command::Supply(k) => {
                self.engine.apply(Event::Operator(Box::new(Event::Supply(k))));
                Ok(Outcome::new(Model, format!("supply {} ({})", k.name(), self.engine.supply().describe())))
            }
            Command::Fault(fault) => {
                self.engine.apply(fault.event());
                Ok(Outcome::new(Model, self.fault_message(fault)))
            }
            Command::Freeze(f) => {
                self.pacer.set_paused(f);
                Ok(Outcome::new(Pacing, if f { "frozen" } else { "running" }))
            }
            Command::Reset => {
                self.engine.reset();
                self.history.clear();
                self.history_seen = 0;
                self.rewind.clear();
                if let Some(info) = &mut self.scenario {
                    info.ended = false;
                    self.pacer.set_stop_time(Some(info.duration));
                    self.grader =
                        info.lesson.as_ref().filter(|l| !l.criteria.is_empty()).map(|l| Grader::new(&l.criteria));
                }
                self.debrief = None;
                self.keep_rewind_point();
                self.pacer.reanchor();
                Ok(Outcome::new(Jump, "reset to initial conditions"))
            }
            Command::Rate(r) => {
                if let Rate::Factor(x) = r
                    && !(0.01..=10.0).contains(&x)
                {
                    return Err(CommandError::OutOfRange {
                        what: "rate",
                        value: x,
                        limit: "choose 0.01 to 10, or max",
                    });
                }
                self.pacer.set_rate(r);
                Ok(Outcome::new(Pacing, format!("rate {r}")))
            }
            Command::MotorTime(tm) => {
                if !p.torques.motor_firing {
                    return Err(CommandError::NotNow(format!(
                        "{} is a test-stand configuration: the motor does not fire",
                        p.name
                    )));
                }
                if !(0.0..=200.0).contains(&tm) {
                    return Err(CommandError::OutOfRange { what: "motor time", value: tm, limit: "choose 0 to 200 s" });
                }
                self.engine.apply(Event::MotorTime(tm));
                Ok(Outcome::new(Model, format!("motor action time {tm:.1} s")))
            }
            Command::Record(name) => {
                if self.engine.recording().is_some() {
                    return Err(CommandError::NotNow("already recording".into()));
                }
                let path = name.unwrap_or_else(|| {
                    self.records += 1;
                    self.record_dir.join(format!("tvc-recording-{:03}.csv", self.records))
                });
                self.engine.start_recording(&path).map_err(|e| CommandError::Failed(e.to_string()))?;
                self.last_recording = Some(path.clone());
                Ok(Outcome::new(Recording, format!("recording to {}", path.display())))
            }
            Command::StopRecording => match self.engine.stop_recording() {
                Some((path, rows)) => {
                    // The event log goes with the CSV, whole (the console shows it collapsed).
                    let log =
                        crate::operation::log::write_beside(&path, self.engine.event_log(), self.engine.log_dropped())
                            .map_or_else(
                                |e| format!(" (event log not written: {e})"),
                                |p| format!(", events in {}", p.display()),
                            );
                    Ok(Outcome::new(Recording, format!("recorded {rows} rows to {}{log}", path.display())))
                }
                None => Err(CommandError::NotNow("not recording".into())),
            },
            Command::Acknowledge => {
                self.engine.apply(Event::Operator(Box::new(Event::Acknowledge)));
                Ok(Outcome::new(Model, "alarms acknowledged"))
            }
            Command::Arm { fault, when: When::Now, .. } => {
                let event = fault.event();
                self.engine.apply(event.clone());
                Ok(Outcome::new(Model, format!("malfunction now: {event}")))
            }
            Command::Arm { fault, when, delay, repeat } => {
                let condition = match when {
                    When::At(at) => {
                        if at < t {
                            return Err(CommandError::NotNow(format!(
                                "at {at} s: that time has passed (now {t:.3} s)"
                            )));
                        }
                        // At a time: when simulated time reaches it (half a step early, so the
                        // sample of that instant fires it).
                        Condition::Above { column: 0, value: at - 0.5 * self.engine.dt() }
                    }
                    When::On(c) => c,
                    When::Now => unreachable!("matched above"),
                };
                let trigger = Trigger::new(condition, fault.event(), delay, repeat, t);
                let m = format!("armed: {trigger}");
                self.engine.arm(trigger);
                Ok(Outcome::new(Model, m))
            }
            Command::Disarm(n) => {
                let i = n - 1;
                if self.engine.triggers().get(i).is_none_or(Trigger::spent) {
                    return Err(CommandError::NotNow(format!("nothing armed as number {n} (see `armed`)")));
                }
                let gone = self.engine.disarm(i).unwrap_or_else(|| unreachable!("checked above"));
                Ok(Outcome::new(Model, format!("disarmed: {gone}")))
            }
            Command::Armed => {
                let list = self.armed();
                Ok(Outcome::new(
                    Report,
                    if list.is_empty() {
                        "nothing armed".into()
                    } else {
                        list.iter().map(|(n, t)| format!("{n}: {t}")).collect::<Vec<_>>().join(" · ")
                    },
                ))
            }
            Command::Snapshot(name) => {
                let snap = self.keep();
                let t = snap.time();
                self.snapshots.retain(|(n, _)| *n != name);
                self.snapshots.push((name.clone(), snap));
                Ok(Outcome::new(Report, format!("snapshot {name} at t = {t:.3} s")))
            }
            Command::Restore(name) => {
                let i = self.snapshots.iter().position(|(n, _)| *n == name).ok_or_else(|| {
                    let names: Vec<&str> = self.snapshots.iter().map(|(n, _)| n.as_str()).collect();
                    CommandError::NotNow(format!(
                        "no snapshot named {name} (have: {})",
                        if names.is_empty() { "none".into() } else { names.join(", ") }
                    ))
                })?;
                let snap = self.snapshots.remove(i);
                self.restore_snapshot(&snap.1);
                let t = snap.1.time();
                self.snapshots.insert(i, snap);
                Ok(Outcome::new(Jump, format!("restored snapshot {name}: t = {t:.3} s")))
            }
            Command::Rewind(target) => {
                let i = self.rewind.iter().rposition(|s| s.time() <= target + 1e-9).ok_or_else(|| {
                    let oldest = self.rewind.front().map_or(t, Kept::time);
                    CommandError::NotNow(format!(
                        "no rewind point at or before {target} s (the oldest kept is {oldest:.3} s)"
                    ))
                })?;
                let snap = self.rewind.remove(i).unwrap_or_else(|| unreachable!("index from rposition"));
                self.restore_snapshot(&snap);
                let at = snap.time();
                self.rewind.push_back(snap);
                Ok(Outcome::new(Jump, format!("rewound to t = {at:.3} s")))
            }
            Command::Load(path) => {
                let scenario = Scenario::load(&path).map_err(|e| CommandError::Failed(e.to_string()))?;
                let mut next = Session::from_scenario(&scenario);
                next.scenario = None;
                next.pacer.set_stop_time(None);
                next.run_headless(scenario.duration)
                    .map_err(|h| CommandError::Failed(format!("replaying {}: {h}", path.display())))?;
                next.pacer.set_paused(true);
                next.record_dir = std::mem::take(&mut self.record_dir);
                next.debrief_writer = self.debrief_writer.take();
                next.debrief_dir = self.debrief_dir.take();
                next.lines = std::mem::take(&mut self.lines);
                next.messages = std::mem::take(&mut self.messages);
                next.records = self.records;
                *self = next;
                Ok(Outcome::new(Jump, format!("loaded {} at t = {:.3} s: frozen", path.display(), self.engine.time())))
            }
            Command::Debrief => {
                let path =
                    self.write_debrief().map_err(|e| CommandError::Failed(format!("debrief not written: {e}")))?;
                Ok(Outcome::new(Report, format!("debrief written to {}", path.display())))
            }
            Command::Save(path) => {
                self.save_scenario(&path)
                    .map_err(|e| CommandError::Failed(format!("saving {}: {e}", path.display())))?;
                Ok(Outcome::new(
                    Report,
                    format!(
                        "session saved as scenario {} ({} events)",
                        path.display(),
                        self.engine.applied_events().len()
                    ),
                ))
            }
            c @ (Command::Nudge(..)
            | Command::NextController(_)
            | Command::NextSupply
            | Command::NextTorqueMotors(_)
            | Command::TogglePump(_)
            | Command::ToggleFreeze
            | Command::ToggleRecording) => unreachable!("resolve() made `{c}` absolute"),
        }
    }

    fn fault_message(&self, fault: Fault) -> String {
        match fault {
            Fault::TorqueMotors(axis, n) => format!("{} servovalve: {n} of 3 torque motors", axis.name()),
            Fault::Pump(pump, failed) => format!(
                "pump {} {}: {}",
                ["A", "B"][pump.index()],
                if failed { "failed" } else { "restored" },
                self.engine.supply().describe()
            ),
            Fault::Transducer(axis, kind, channel, fault) => format!(
                "{} {} transducer {}: {}",
                axis.name(),
                kind.name(),
                channel + 1,
                fault.map_or("healthy", SensorFault::name)
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::sim::event::Channel;

    fn session() -> Session {
        Session::new(EngineConfig::new(Params::embedded("flight").expect("flight")).controller(ControllerKind::Flcu))
    }

    #[test]
    fn commands_are_parsed_and_applied_now() {
        let mut s = session();
        s.engine_mut().run_until(0.1).expect("run");
        s.run_line("step pitch 2").expect("step");
        let w = *s.engine().commands().get(Channel::Pitch);
        assert_eq!((w.shape, w.amplitude), (Shape::Step, 2.0));
        assert!((w.start - 0.1).abs() < 1e-9, "starts now");
        s.run_line("controller ilcu").expect("switch");
        assert_eq!(s.engine().controller_kind(), ControllerKind::Ilcu);
        s.run_line("pump a fail").expect("pump");
        assert!(s.engine().supply().pump_failed[0]);
    }

    #[test]
    fn a_saved_session_replays_bit_identically() {
        // Everything an operator does is an event with a time: saved as a scenario, the
        // session's events replay to the same telemetry (telemetry.md).
        let mut s = session();
        let steps = [
            (0.05, "step pitch 1.5"),
            (0.2, "sine yaw 0.4 3 0.1"),
            (0.3, "xducer rock position 2 stuck"),
            (0.35, "tm tilt 2"),
            (0.4, "pump a fail"),
            (0.5, "controller ilcu"),
            (0.6, "square pitch 0.8 2"),
            (0.7, "supply ghu"),
            (0.8, "pulse yaw 0.5 0.05"),
        ];
        for (t, line) in steps {
            s.engine_mut().run_until(t).expect("run");
            s.run_line(line).expect(line);
        }
        s.engine_mut().run_until(1.0).expect("run");
        let dir = std::env::temp_dir().join(format!("tvc-save-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let file = dir.join("session.toml");
        s.run_line(&format!("save {}", file.display())).expect("save");
        let replay = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
        let mut e = replay.engine();
        e.run_until(replay.duration).expect("replay");
        let bits = |eng: &Engine| {
            eng.telemetry()
                .iter()
                .flat_map(|x| [x.t_s, x.pitch_deg, x.yaw_deg, x.tilt_dp_psi, x.rock_ic_ma])
                .map(f64::to_bits)
                .collect::<Vec<u64>>()
        };
        assert_eq!(bits(&e), bits(s.engine()));
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn out_of_range_commands_are_refused_with_a_message() {
        let mut s = session();
        let e = s.run_line("step pitch 12").expect_err("beyond gimbal");
        assert!(matches!(&e, CommandError::Rule { reason, .. } if reason.contains("gimbal limit")), "{e}");
        assert!(s.run_line("sine yaw 0.5 400").expect_err("too fast").to_string().contains("frequency"));
        assert!(s.run_line("step tilt_current 10").expect_err("closed loop").to_string().contains("open loop"));
        assert!(matches!(s.run_line("rate 20"), Err(CommandError::OutOfRange { what: "rate", .. })));
        assert!(s.run_line("tm tilt 5").is_err());
        assert!(s.run_line("fly me to the moon").is_err());
        assert!(s.messages().iter().filter(|m| m.starts_with("refused")).count() >= 6);
        assert_eq!(s.engine().commands().get(Channel::Pitch).shape, Shape::Hold, "nothing refused was applied");
    }
}
