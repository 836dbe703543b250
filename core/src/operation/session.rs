//! The operator session: one engine with its pacing, the command language, validation with
//! visible refusals, alarms and recording. Both consoles drive a `Session` and only
//! translate input and draw, so they behave alike and a test can drive either without a
//! screen.

mod debrief;
mod execute;
mod files;
mod review;
mod rewind;

pub use debrief::{DebriefJob, DebriefWriter};
pub use review::{MarkKind, Timeline, TimelineMark, VERDICT_LOOK};
pub use rewind::{Kept, REWIND_INTERVAL, REWIND_POINTS};

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use crate::operation::authority::Role;
use crate::operation::grading::Grader;
use crate::operation::scenario::Scenario;
use crate::sim::clock::{SharedClock, WallClock};
use crate::sim::engine::{Engine, EngineConfig};
use crate::sim::history::History;
use crate::sim::pacing::{PaceReport, Pacer, Rate};
use crate::sim::trigger::Trigger;

/// Whether simulated time is moving.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunState {
    /// Following the wall clock at the chosen rate.
    Running,
    /// Frozen by the operator.
    Frozen,
    /// Stopped by the engine (a state diverged); only a reset goes on.
    Halted,
    /// A lesson's briefing is up: `start` begins the lesson.
    Briefing,
}

impl RunState {
    /// The word a status bar shows.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RunState::Running => "running",
            RunState::Frozen => "frozen",
            RunState::Halted => "halted",
            RunState::Briefing => "briefing",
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
    /// The seed its randomised failure times were drawn with, if any.
    pub seed: Option<u64>,
}

pub use crate::operation::attempt::Attempt;

pub use crate::operation::recall::LINE_HISTORY;
use crate::operation::recall::Recall;

/// What follows a session's run as it goes, after every tick and headless run: a face's
/// training record (the core keeps none).
pub trait RunWatcher: Send {
    /// Look at the session as it stands now.
    fn watch(&mut self, session: &Session);
}

/// The operator session.
pub struct Session {
    engine: Engine,
    history: History,
    history_seen: u64,
    lines: Recall,
    snapshots: Vec<(String, Kept)>,
    rewind: VecDeque<Kept>,
    scenario: Option<ScenarioInfo>,
    grader: Option<Grader>,
    watcher: Option<Box<dyn RunWatcher>>,
    wall_clock: Option<SharedClock>,
    pacer: Pacer,
    messages: VecDeque<String>,
    last_report: PaceReport,
    params_source: String,
    /// The authority of this console's commands (a lesson opens as the trainee's).
    role: Role,
    /// A lesson's briefing is up.
    briefing: bool,
    /// The attempts cut short so far, and when the present one started.
    attempts: Vec<Attempt>,
    attempt_from: f64,
    /// The trainee's name, as the debrief gives it.
    trainee: Option<String>,
    /// A review's whole run (`Session::review`).
    timeline: Option<Box<Timeline>>,
    /// A freeze in a lesson: since when (simulated and wall time), by whom.
    frozen_since: Option<(f64, Option<f64>, Role)>,
    /// The instructor's privileges are the instructor's outside a lesson too (a served
    /// session: its trainee is at another console than its instructor).
    authority_everywhere: bool,
    /// A saved session being replayed to where it was saved, a slice a frame.
    loading: Option<Box<Loading>>,
    /// The lesson runs its own model answer: a demonstration, which grades no one.
    demonstration: bool,
    /// The events log and the checkpoint written as it goes, and the writes that failed.
    files: files::Files,
    /// Where the debrief goes, who writes it, and the one written.
    debriefs: Debriefs,
    /// Where recordings go, how many were made, and the last one.
    recordings: Recordings,
}

/// A session's debriefs: the face's writer and the folder it writes to, whether a lesson's end
/// writes one (or leaves it as a job, on a server), and the one written.
struct Debriefs {
    writer: Option<std::sync::Arc<dyn DebriefWriter>>,
    dir: Option<PathBuf>,
    auto: bool,
    deferred: bool,
    job: Option<DebriefJob>,
    written: Option<PathBuf>,
}

impl Default for Debriefs {
    fn default() -> Self {
        Self { writer: None, dir: None, auto: true, deferred: false, job: None, written: None }
    }
}

/// A session's recordings: the folder an unnamed one goes to, how many were numbered, the
/// last one (which the debrief names).
struct Recordings {
    dir: PathBuf,
    count: u32,
    last: Option<PathBuf>,
}

impl Default for Recordings {
    fn default() -> Self {
        Self { dir: PathBuf::from("."), count: 0, last: None }
    }
}

pub use files::CHECKPOINT_EVERY;

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session").field("engine", &self.engine).finish_non_exhaustive()
    }
}

/// A load under way: the saved session replaying to where it was saved.
pub(crate) struct Loading {
    pub(crate) path: PathBuf,
    pub(crate) next: Box<Session>,
    pub(crate) end: f64,
}

impl std::fmt::Debug for Loading {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Loading").field("path", &self.path).field("end", &self.end).finish_non_exhaustive()
    }
}

/// Wall time a `load` replays before it answers, s: a short saved session loads at once.
pub(crate) const LOAD_AT_ONCE: f64 = 0.2;

/// Simulated time replayed between two looks at the clock while loading, s.
pub(crate) const LOAD_SLICE: f64 = 0.5;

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
            seed: s.seed,
        });
        session.grader = s.lesson.as_ref().and_then(crate::operation::scenario::Lesson::grader);
        session.rewind.clear();
        session.keep_rewind_point();
        session.pacer.set_stop_time(Some(s.duration));
        // What is running, on the message line from the start (a lesson's description may
        // tell its failure schedule: the briefing says what the trainee is to know).
        let what =
            if s.description.is_empty() || s.lesson.is_some() { String::new() } else { format!(": {}", s.description) };
        session.say(format!("scenario {}{what} ({:.1} s)", s.name, s.duration));
        if let Some(l) = &s.lesson {
            // A lesson opens on its briefing, as the trainee's console, and starts when asked.
            session.role = Role::Trainee;
            session.briefing = true;
            session.say(format!("briefing: {} — `start` (Enter) begins the lesson", l.title));
        }
        session
    }

    fn with_engine(engine: Engine) -> Self {
        let mut s = Self {
            params_source: engine.params().name.clone(),
            engine,
            history: History::default(),
            history_seen: 0,
            lines: Recall::default(),
            snapshots: Vec::new(),
            rewind: VecDeque::new(),
            scenario: None,
            grader: None,
            watcher: None,
            wall_clock: None,
            pacer: Pacer::new(Rate::Factor(1.0)),
            messages: VecDeque::new(),
            last_report: PaceReport::default(),
            role: Role::Instructor,
            briefing: false,
            attempts: Vec::new(),
            attempt_from: 0.0,
            frozen_since: None,
            authority_everywhere: false,
            loading: None,
            trainee: None,
            timeline: None,
            demonstration: false,
            files: files::Files::default(),
            debriefs: Debriefs::default(),
            recordings: Recordings::default(),
        };
        s.keep_rewind_point();
        s
    }

    /// How the configuration is named in a saved session: an embedded name or a file path.
    pub fn set_params_source(&mut self, source: &str) {
        self.params_source = source.to_string();
    }

    /// Write the session so far as a scenario file that replays it exactly. A console
    /// that may not see the lesson's schedule writes no more than its board shows: no
    /// instructor's notes, no seed of the randomised failure times, nothing still armed.
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save_scenario(&self, path: &Path) -> std::io::Result<()> {
        self.write_saved(path, self.sees_schedule())
    }

    /// The saved scenario's text (see [`Session::save_scenario`]), as a console that sees
    /// the schedule (`schedule`) or not would write it.
    #[must_use]
    pub fn saved_scenario(&self, path: &Path, schedule: bool) -> String {
        let name = path.file_stem().map_or("session".into(), |s| s.to_string_lossy().into_owned());
        let trainee_lesson = self.lesson().map(crate::operation::scenario::Lesson::for_trainee);
        let lesson = if schedule { self.lesson().cloned() } else { trainee_lesson };
        // At least one step: a session saved at t = 0 (after a reset) still replays.
        let run = crate::operation::scenario::SavedRun {
            name: &name,
            params: &self.params_source,
            duration: self.engine.time().max(self.engine.dt()),
            lesson: lesson.as_ref(),
            seed: if schedule { self.scenario.as_ref().and_then(|i| i.seed) } else { None },
            schedule,
            attempts: &self.attempts,
        };
        crate::operation::scenario::write_toml(&self.engine, &run)
    }

    /// The recording under way, or else the last one made (the one a failure stopped, say).
    #[must_use]
    pub fn last_recording(&self) -> Option<&Path> {
        self.recordings.last.as_deref()
    }

    /// Where recordings without a name go.
    pub fn set_record_dir(&mut self, dir: &Path) {
        self.recordings.dir = dir.to_path_buf();
    }

    /// The engine.
    #[must_use]
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The engine, to step it directly past the session (a test hook of the `test-hooks`
    /// feature: a face steps through [`Session::tick`] and [`Session::run_headless`]).
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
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

    /// The lesson's grading, when the scenario is a lesson with criteria.
    #[must_use]
    pub fn grader(&self) -> Option<&Grader> {
        self.grader.as_ref()
    }

    /// Command lines typed so far, oldest first (at most [`LINE_HISTORY`]).
    #[must_use]
    pub fn line_history(&self) -> &VecDeque<String> {
        self.lines.lines()
    }

    /// The scenario being run, if the session was opened on one.
    #[must_use]
    pub fn scenario(&self) -> Option<&ScenarioInfo> {
        self.scenario.as_ref()
    }

    /// Run headless (no wall clock) until `t_end`, keeping the chart history, the rewind
    /// points and the grading up to date, and ending the scenario there if it ends there.
    ///
    /// # Errors
    /// The engine halted.
    pub fn run_headless(&mut self, t_end: f64) -> Result<(), crate::sim::engine::Halt> {
        let r = self.run_headless_to(t_end);
        self.notify_watcher();
        r
    }

    fn run_headless_to(&mut self, t_end: f64) -> Result<(), crate::sim::engine::Halt> {
        while self.engine.time() < t_end - 0.5 * self.engine.dt() {
            // In chunks that end on every rewind point, so each sits on its exact time.
            let until = (self.engine.time() + 1.0).min(t_end).min(self.next_rewind_time());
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

    /// Log the state at the present time when it falls on the logging grid, as the end of a
    /// run does, so a picture taken at `t` draws its rows to `t` (the step from `t` would log
    /// it, and is never taken). For a session that stops here: a render.
    pub fn log_present_state(&mut self) {
        self.engine.log_final_sample();
        self.sync_history();
    }

    /// Give the session the wall clock that bounds a recording's flush (a face's: the core
    /// reads no clock). Without one, `record` is refused.
    pub fn set_wall_clock(&mut self, clock: SharedClock) {
        self.wall_clock = Some(clock);
    }

    /// The authority this console's commands carry.
    #[must_use]
    pub fn role(&self) -> Role {
        self.role
    }

    /// Give this console's commands another authority (`--instructor` on a lesson).
    pub fn set_role(&mut self, role: Role) {
        self.role = role;
    }

    /// Name the trainee (the debrief's name and page carry it).
    pub fn set_trainee(&mut self, name: &str) {
        self.trainee = Some(name.to_string());
    }

    /// Keep the instructor's privileges the instructor's outside a lesson too: what a server
    /// sets on the sessions it serves, where trainee and instructor sit at different consoles.
    pub fn set_authority_everywhere(&mut self, on: bool) {
        self.authority_everywhere = on;
    }

    /// The trainee's name, if given.
    #[must_use]
    pub fn trainee(&self) -> Option<&str> {
        self.trainee.as_deref()
    }

    /// Mark the run as a demonstration: the lesson plays its own model answer, so its
    /// grade is the answer's, never a trainee's (`--answer`).
    pub fn set_demonstration(&mut self, on: bool) {
        self.demonstration = on;
    }

    /// Whether the run is a demonstration of the model answer (it grades no one).
    #[must_use]
    pub fn is_demonstration(&self) -> bool {
        self.demonstration
    }

    /// The lesson being run, if the session is on one.
    #[must_use]
    pub fn lesson(&self) -> Option<&crate::operation::scenario::Lesson> {
        self.scenario.as_ref().and_then(|i| i.lesson.as_ref())
    }

    /// Whether this console may see the lesson's schedule: what is armed, the instructor's
    /// notes, the failure times. Outside a lesson there is nothing to hide.
    #[must_use]
    pub fn sees_schedule(&self) -> bool {
        self.sees_schedule_as(self.role)
    }

    /// Whether a console with `role`'s authority sees the schedule: the instructor always,
    /// anyone outside a lesson unless the session keeps the instructor's authority apart
    /// ([`Session::set_authority_everywhere`]).
    #[must_use]
    pub fn sees_schedule_as(&self, role: Role) -> bool {
        role == Role::Instructor || (self.lesson().is_none() && !self.authority_everywhere)
    }

    /// The attempts a rewind, restore or reset cut short, oldest first.
    #[must_use]
    pub fn attempts(&self) -> &[Attempt] {
        &self.attempts
    }

    /// Running, frozen, halted, or on a lesson's briefing.
    #[must_use]
    pub fn run_state(&self) -> RunState {
        if self.engine.halt().is_some() {
            RunState::Halted
        } else if self.briefing {
            RunState::Briefing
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

    /// Put a line in the event log (what the face that hosts the session saw happen: a
    /// console taking over a seat, say).
    pub fn log_line(&mut self, text: &str) {
        self.engine.note(text);
    }

    /// Put a message on the operator's message line (what a console tells the operator of
    /// its own view: a refusal of a key, say).
    pub fn tell(&mut self, m: impl Into<String>) {
        self.say(m.into());
    }

    /// The load's progress on the message line, in place of the last progress line.
    fn say_progress(&mut self) {
        let Some((path, done, end)) = self.loading() else { return };
        let line = format!(
            "loading {}: {:.0} % ({done:.1} of {end:.1} s replayed) · `cancel load` stops it",
            path.display(),
            100.0 * done / end.max(1e-9)
        );
        if self.messages.back().is_some_and(|m| m.starts_with("loading ")) {
            self.messages.pop_back();
        }
        self.say(line);
    }

    /// The load under way: the file, the simulated time replayed and the time it goes to.
    #[must_use]
    pub fn loading(&self) -> Option<(&Path, f64, f64)> {
        self.loading.as_ref().map(|l| (l.path.as_path(), l.next.engine.time(), l.end))
    }

    fn say(&mut self, m: String) {
        if self.messages.len() == 50 {
            self.messages.pop_front();
        }
        self.messages.push_back(m);
    }

    /// Advance with the wall clock, spending at most `budget` seconds.
    pub fn tick(&mut self, clock: &dyn WallClock, budget: f64) -> PaceReport {
        let r = self.tick_once(clock, budget);
        self.notify_watcher();
        r
    }

    /// Install what follows the run (a face's training record), called after every tick
    /// and headless run.
    pub fn set_run_watcher(&mut self, watcher: Box<dyn RunWatcher>) {
        self.watcher = Some(watcher);
        self.notify_watcher();
    }

    /// Take the watcher out (to finish it, or to drop it and so flush what it wrote).
    pub fn take_run_watcher(&mut self) -> Option<Box<dyn RunWatcher>> {
        self.watcher.take()
    }

    fn notify_watcher(&mut self) {
        if let Some(mut w) = self.watcher.take() {
            w.watch(self);
            self.watcher = Some(w);
        }
    }

    fn tick_once(&mut self, clock: &dyn WallClock, budget: f64) -> PaceReport {
        if self.loading.is_some() {
            // A load under way takes the frame's budget; this session stays as it is.
            match self.continue_loading(Some(clock), budget) {
                Ok(Some(done)) => self.say(done.message),
                Ok(None) => self.say_progress(),
                Err(e) => self.say(e.to_string()),
            }
            return PaceReport::default();
        }
        if self.engine.halt().is_some() || self.briefing {
            return PaceReport::default();
        }
        let start = clock.now();
        let mut steps = 0;
        let advanced = loop {
            // Stop on each rewind point's exact time on the way (it is taken there), then go on.
            let hold = self.next_rewind_time();
            self.pacer.set_hold_at(Some(hold));
            let left = (budget - (clock.now() - start)).max(0.0);
            let r = self.pacer.advance(&mut self.engine, clock, left);
            self.pacer.set_hold_at(None);
            self.sync_history();
            match r {
                Ok(r) if self.engine.time() >= hold - 0.5 * self.engine.dt() && clock.now() - start < budget => {
                    steps += r.steps;
                }
                Ok(mut r) => {
                    r.steps += steps;
                    break Ok(r);
                }
                Err(h) => break Err(h),
            }
        };
        self.engine.hand_over_recording(self.engine.time(), false);
        self.sync_history();
        self.check_scenario_end();
        match advanced {
            Ok(r) => {
                if r.overrun {
                    // In the log, not on the message line: the reply to the operator's last
                    // command stays in view.
                    self.engine.note(&format!(
                        "overrun: the simulation fell {:.3} s behind the wall clock at t = {:.3} s; that wall time was not simulated (re-anchored)",
                        r.lag,
                        self.engine.time()
                    ));
                    // A lesson's grade says that its time did not follow the trainee's: the
                    // station fell behind (a stalled or overloaded server).
                    let t = self.engine.time();
                    if let Some(g) = &mut self.grader {
                        g.flag(t, "the simulation fell behind real time (the station stalled); its timing there was not the trainee's", false);
                    }
                }
                self.last_report = r;
            }
            Err(h) => {
                self.say(format!("ALARM {h}"));
                self.last_report = PaceReport::default();
            }
        }
        self.keep_files(Some(clock.now()));
        self.last_report
    }

    /// What is armed, with the identifiers `disarm` takes (stable: disarming one renumbers
    /// none of the others).
    #[must_use]
    pub fn armed(&self) -> Vec<(usize, &Trigger)> {
        self.engine.triggers().iter().filter(|t| !t.spent()).map(|t| (t.id(), t)).collect()
    }

    /// The command language on one line, for help screens ([`crate::operation::command::FORMS`]).
    #[must_use]
    pub fn help() -> &'static str {
        crate::operation::command::help()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinds::ControllerKind;
    use crate::operation::command::CommandError;
    use crate::params::Params;
    use crate::sim::event::Channel;
    use crate::sim::waveform::Shape;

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
