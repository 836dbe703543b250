//! Carrying out the operator's commands: the one entry every face calls, the relative
//! commands resolved against the present state, and each command's refusal or outcome.

use std::path::{Path, PathBuf};

use crate::control::sensing::SensorFault;
use crate::kinds::{ControllerKind, SupplyKind};
use crate::operation::authority::{Privilege, Role};
use crate::operation::command::{Command, CommandError, Effect, Fault, Outcome, When};
use crate::operation::scenario::{Lesson, Scenario};
use crate::operation::session::{Attempt, Kept, LOAD_AT_ONCE, LOAD_SLICE, Loading, Session};
use crate::sim::event::{Channel, Event};
use crate::sim::pacing::Rate;
use crate::sim::trigger::{Condition, Repeat, Trigger};
use crate::sim::waveform::{Shape, Waveform};

impl Session {
    /// Read and execute a line of the command language; the line is kept for recall and the
    /// outcome on the message line, as with [`Session::execute`].
    ///
    /// # Errors
    /// The line is not a command, or the command was refused.
    pub fn run_line(&mut self, line: &str) -> Result<Outcome, CommandError> {
        let line = line.trim();
        self.lines.keep(line);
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
        self.execute_as(self.role, c)
    }

    /// Execute a command with an author's authority: in a lesson a trainee's attempt at what
    /// is the instructor's is refused with the reason, and kept in the event log; what is
    /// done lands in the log with its author. The reply is on this console's message line
    /// only when `role` is this console's own.
    ///
    /// # Errors
    /// The command was refused, with why.
    pub fn execute_as(&mut self, role: Role, c: Command) -> Result<Outcome, CommandError> {
        let r = self.permitted(role, &c).and_then(|()| self.apply(c, role));
        self.sync_history();
        let now = self.wall_clock.as_ref().map(|c| c.now());
        self.keep_files(now);
        // The answer goes on this console's message line when the command is its own; one
        // given with another authority (the instructor's, from elsewhere) is answered to
        // its caller only: its reply may tell what is armed.
        if role == self.role {
            match &r {
                Ok(o) => self.say(o.message.clone()),
                Err(e) => self.say(format!("refused: {e}")),
            }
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
    pub(super) fn resolve(&self, c: Command) -> Command {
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

    /// Replay the load under way for at most `budget` seconds of `clock` (to its end without
    /// a clock); once at the saved time, this session becomes the loaded one.
    ///
    /// # Errors
    /// The replay halted (the load is dropped).
    pub(crate) fn continue_loading(
        &mut self,
        clock: Option<&dyn crate::sim::clock::WallClock>,
        budget: f64,
    ) -> Result<Option<Outcome>, CommandError> {
        let Some(l) = self.loading.as_mut() else { return Ok(None) };
        let start = clock.map(|c| c.now());
        loop {
            let t = l.next.engine.time();
            if t >= l.end - 0.5 * l.next.engine.dt() {
                break;
            }
            let until = match clock {
                Some(_) => (t + LOAD_SLICE).min(l.end),
                None => l.end,
            };
            if let Err(h) = l.next.run_headless(until) {
                let path = self.loading.take().map(|l| l.path).unwrap_or_default();
                return Err(CommandError::Failed(format!("replaying {}: {h}", path.display())));
            }
            if let (Some(c), Some(s0)) = (clock, start)
                && c.now() - s0 >= budget
            {
                return Ok(None);
            }
        }
        let Some(l) = self.loading.take() else { return Ok(None) };
        let (path, mut next) = (l.path, l.next);
        next.pacer.set_paused(true);
        next.recordings.dir = std::mem::take(&mut self.recordings.dir);
        next.debriefs.writer = self.debriefs.writer.take();
        next.debriefs.dir = self.debriefs.dir.take();
        next.wall_clock = self.wall_clock.take();
        next.lines = std::mem::take(&mut self.lines);
        next.messages = std::mem::take(&mut self.messages);
        if next.messages.back().is_some_and(|m| m.starts_with("loading ")) {
            next.messages.pop_back();
        }
        next.recordings.count = self.recordings.count;
        *self = *next;
        Ok(Some(Outcome::new(
            Effect::Jump,
            format!("loaded {} at t = {:.3} s: frozen", path.display(), self.engine.time()),
        )))
    }

    /// Whether `role` may do what needs `p` here: the instructor always; the trainee
    /// outside a lesson (unless the session is served), and in one what the lesson lends.
    #[must_use]
    pub fn may(&self, role: Role, p: Privilege) -> bool {
        if role != Role::Trainee {
            return true;
        }
        match self.lesson() {
            Some(lesson) => lesson.trainee_may.contains(&p),
            None => !self.authority_everywhere,
        }
    }

    /// Whether `role` may give `c` here: anything outside a lesson; in a lesson, the
    /// trainee what needs no privilege or what the lesson lends. A refusal is logged.
    fn permitted(&mut self, role: Role, c: &Command) -> Result<(), CommandError> {
        if role != Role::Trainee || (self.lesson().is_none() && !self.authority_everywhere) {
            return Ok(());
        }
        let needed = c.privilege().or_else(|| self.resolve(c.clone()).privilege());
        match needed {
            Some(p) if !self.may(role, p) => {
                let e = CommandError::NotAllowed { command: c.to_string(), role, reason: p.reason() };
                self.engine.note(&format!("refused ({role}): {c} — {}", p.reason()));
                Err(e)
            }
            _ => Ok(()),
        }
    }

    /// An operator's action as the event the engine applies, marked with its author: the
    /// trainee's (or a console's outside a lesson) count as the operator's; the instructor's
    /// in a lesson (or a served session, where the two are at different consoles) never
    /// count as the trainee's response.
    fn by(&self, role: Role, e: Event) -> Event {
        if (self.lesson().is_some() || self.authority_everywhere) && role == Role::Instructor {
            Event::Instructor(Box::new(e))
        } else {
            Event::Operator(Box::new(e))
        }
    }

    /// The lesson's grade takes note of something the session did (a freeze, a rate, a
    /// rewind), in the log too.
    fn note_for_grade(&mut self, what: String, fails: bool) {
        let t = self.engine.time();
        self.note_for_grade_at(t, what, fails);
    }

    /// [`Session::note_for_grade`] flagged at `t` (a rewind's at the moment it was asked
    /// for, not at the time it went back to).
    fn note_for_grade_at(&mut self, t: f64, what: String, fails: bool) {
        self.engine.note(&what);
        if let Some(g) = &mut self.grader {
            g.flag(t, what, fails);
        }
    }

    /// A rewind, restore or reset in a lesson ends the attempt under way: its grade as it
    /// stood is kept.
    fn end_attempt(&mut self, ended_by: String) {
        let Some(g) = &self.grader else { return };
        let t = self.engine.time();
        self.attempts.push(Attempt {
            number: u32::try_from(self.attempts.len()).unwrap_or(u32::MAX).saturating_add(1),
            from: self.attempt_from,
            to: t,
            ended_by,
            passed: g.passed() == Some(true),
            criteria: g.criteria().iter().map(crate::operation::grading::Graded::summary).collect(),
            flags: g.flags().iter().map(crate::operation::grading::Flag::summary).collect(),
            grader: Some(g.clone()),
            events: self.engine.applied_events().iter().cloned().collect(),
            alarms: self.engine.alarms().history().iter().map(|r| (r.raised, r.kind.to_string())).collect(),
            history: (self.attempts.len() < crate::operation::attempt::CHARTED_ATTEMPTS)
                .then(|| std::sync::Arc::new(self.history.clone())),
            wall: self.wall_clock.as_ref().map(|c| c.now()),
            resumed_from: 0.0,
        });
    }

    /// Where the attempt under way started: the point a rewind or restore went back to.
    fn resume_attempt(&mut self, from: f64) {
        self.attempt_from = from;
        if let Some(a) = self.attempts.last_mut() {
            a.resumed_from = from;
        }
    }

    pub(super) fn apply(&mut self, c: Command, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Model;
        let c = self.resolve(c);
        if self.briefing && c.moves_the_plant() {
            // Nothing runs before the lesson does: a command typed on the briefing would be
            // in force at its start, before the trainee has seen anything.
            return Err(CommandError::NotNow(
                "the lesson has not started: nothing runs on the briefing; `start` (Enter) begins it".into(),
            ));
        }
        match c {
            Command::Set { channel, waveform } => self.set_command(channel, waveform, role),
            Command::Controller(k) => self.switch_controller(k, role),
            Command::Supply(k) => {
                self.engine.apply(self.by(role, Event::Supply(k)));
                Ok(Outcome::new(Model, format!("supply {} ({})", k.name(), self.engine.supply().describe())))
            }
            Command::Fault(fault) => {
                // Made at a console: the instructor's (or the free-play operator's, who
                // holds that authority), never the lesson's schedule.
                self.engine.apply(Event::Instructor(Box::new(fault.event())));
                Ok(Outcome::new(Model, self.fault_message(fault)))
            }
            Command::Freeze(f) => self.freeze(f, role),
            Command::Start => self.start_lesson(role),
            Command::Seek(to) => self.seek_review(to),
            Command::Mark(forward) => self.seek_mark(forward),
            Command::Note(text) => {
                self.engine.apply(Event::Instructor(Box::new(Event::Note(text.clone()))));
                Ok(Outcome::new(Model, format!("note: {text}")))
            }
            Command::Reset => Ok(self.reset_to_initial(role)),
            Command::Rate(r) => self.rate(r, role),
            Command::MotorTime(tm) => self.motor_time(tm),
            Command::Record(name) => self.record(name),
            Command::StopRecording => self.stop_recording(),
            Command::Acknowledge => {
                self.engine.apply(self.by(role, Event::Acknowledge));
                Ok(Outcome::new(Model, "alarms acknowledged"))
            }
            Command::Arm { fault, when: When::Now, .. } => {
                let event = Event::Instructor(Box::new(fault.event()));
                self.engine.apply(event.clone());
                Ok(Outcome::new(Model, format!("malfunction now: {event}")))
            }
            Command::Arm { fault, when, delay, repeat } => self.arm_malfunction(fault, when, delay, repeat),
            Command::Disarm(id) => self.disarm(id),
            Command::Armed => Ok(self.armed_report()),
            Command::Snapshot(name) => Ok(self.take_snapshot(name)),
            Command::Restore(name) => self.restore(&name, role),
            Command::Rewind(target) => self.rewind_to(target, role),
            Command::Load(path) => self.load(path),
            Command::CancelLoad => self.cancel_load(),
            Command::Debrief => self.debrief_now(),
            Command::Save(path) => self.save(&path),
            c @ (Command::Nudge(..)
            | Command::NextController(_)
            | Command::NextSupply
            | Command::NextTorqueMotors(_)
            | Command::TogglePump(_)
            | Command::ToggleFreeze
            | Command::ToggleRecording) => unreachable!("resolve() made `{c}` absolute"),
        }
    }

    /// Go to a time of the review (a review only).
    fn seek_review(&mut self, to: f64) -> Result<Outcome, CommandError> {
        if self.timeline().is_none() {
            return Err(CommandError::NotNow("not a review: open a saved run with --review".into()));
        }
        let at = self.seek(to).map_err(CommandError::Failed)?;
        Ok(Outcome::new(Effect::Jump, format!("review at t = {at:.3} s")))
    }

    /// Close the recording and its event log (kept only for a recording that ended whole).
    fn stop_recording(&mut self) -> Result<Outcome, CommandError> {
        let (path, rows) = self.engine.stop_recording().ok_or_else(|| CommandError::NotNow("not recording".into()))?;
        let whole = self.engine.record_error().is_none();
        let log = self.close_events_log(whole.then_some(rows)).map_or_else(
            || " (no event log: it could not be written)".to_string(),
            |p| format!(", events in {}", p.display()),
        );
        Ok(Outcome::new(Effect::Recording, format!("recorded {rows} rows to {}{log}", path.display())))
    }

    /// Take back armed malfunction `id`.
    fn disarm(&mut self, id: usize) -> Result<Outcome, CommandError> {
        if !self.engine.triggers().iter().any(|t| t.id() == id && !t.spent()) {
            return Err(CommandError::NotNow(format!("nothing armed as #{id} (see `armed`)")));
        }
        let gone = self.engine.disarm(id).unwrap_or_else(|| unreachable!("checked above"));
        Ok(Outcome::new(Effect::Model, format!("disarmed #{id}: {gone}")))
    }

    /// The armed malfunctions on one line.
    fn armed_report(&self) -> Outcome {
        let list = self.armed();
        Outcome::new(
            Effect::Report,
            if list.is_empty() {
                "nothing armed".into()
            } else {
                list.iter().map(|(n, t)| format!("#{n}: {t}")).collect::<Vec<_>>().join(" · ")
            },
        )
    }

    /// Keep the state now under `name` (replacing one of that name).
    fn take_snapshot(&mut self, name: String) -> Outcome {
        let snap = self.keep();
        let t = snap.time();
        self.snapshots.retain(|(n, _)| *n != name);
        let told = format!("snapshot {name} at t = {t:.3} s");
        self.snapshots.push((name, snap));
        Outcome::new(Effect::Report, told)
    }

    fn cancel_load(&mut self) -> Result<Outcome, CommandError> {
        let l = self.loading.take().ok_or_else(|| CommandError::NotNow("no load under way".into()))?;
        Ok(Outcome::new(
            Effect::Report,
            format!("load of {} cancelled at {:.1} of {:.1} s", l.path.display(), l.next.engine.time(), l.end),
        ))
    }

    fn debrief_now(&mut self) -> Result<Outcome, CommandError> {
        let path = self.write_debrief().map_err(|e| CommandError::Failed(format!("debrief not written: {e}")))?;
        Ok(Outcome::new(Effect::Report, format!("debrief written to {}", path.display())))
    }

    /// The session so far as a scenario file (its applied events).
    fn save(&mut self, path: &Path) -> Result<Outcome, CommandError> {
        self.save_scenario(path).map_err(|e| CommandError::Failed(format!("saving {}: {e}", path.display())))?;
        Ok(Outcome::new(
            Effect::Report,
            format!("session saved as scenario {} ({} events)", path.display(), self.engine.applied_events().len()),
        ))
    }

    /// A channel's command, by the rules a scenario file's is held to.
    fn set_command(&mut self, channel: Channel, mut waveform: Waveform, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Model;
        let t = self.engine.time();
        let p = self.engine.params();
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
        self.engine.apply(self.by(role, Event::Command { channel, waveform }));
        Ok(Outcome::new(Model, format!("{} ← {waveform}", channel.name())))
    }

    /// Another loop closure design, at a step it is supported at.
    fn switch_controller(&mut self, k: ControllerKind, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Model;
        // The step this session runs must be one the controller is supported at, as a
        // scenario's is: the saved session then runs under `tvc run`.
        let dt = self.engine.dt();
        crate::operation::scenario::check_timing(
            dt,
            dt,
            self.engine.scheme(),
            dt,
            false,
            &[k],
            self.engine.params().flp.sample_time,
        )
        .map_err(|e| CommandError::NotNow(format!("controller {}: step {}", k.name(), e.message)))?;
        self.engine.apply(self.by(role, Event::Controller(k)));
        Ok(Outcome::new(Model, format!("controller {}", k.name())))
    }

    /// Freeze or run on; in a lesson, the time held frozen goes on the grade's notes.
    fn freeze(&mut self, f: bool, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Pacing;
        let t = self.engine.time();
        let in_lesson = self.lesson().is_some();
        if self.briefing {
            return Err(CommandError::NotNow("the lesson has not started: `start` begins it".into()));
        }
        if in_lesson {
            let wall = self.wall_clock.as_ref().map(|c| c.now());
            match (f, self.frozen_since.take()) {
                (true, None) => self.frozen_since = Some((t, wall, role)),
                (true, since @ Some(_)) => self.frozen_since = since,
                (false, Some((at, w0, by))) => {
                    let held = match (w0, wall) {
                        (Some(a), Some(b)) => format!(" for {:.1} s of wall time", b - a),
                        _ => String::new(),
                    };
                    self.note_for_grade(format!("frozen at {at:.2} s{held} (by the {by})"), false);
                }
                (false, None) => {}
            }
        }
        self.pacer.set_paused(f);
        Ok(Outcome::new(Pacing, if f { "frozen" } else { "running" }))
    }

    /// The lesson begins, off its briefing.
    fn start_lesson(&mut self, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Pacing;
        let in_lesson = self.lesson().is_some();
        if !self.briefing {
            return Err(CommandError::NotNow(if in_lesson {
                "the lesson is under way".into()
            } else {
                "no lesson to start: this session is not a lesson".into()
            }));
        }
        self.briefing = false;
        self.pacer.set_paused(false);
        self.engine.note(&format!("lesson started (by the {role})"));
        Ok(Outcome::new(Pacing, "lesson started"))
    }

    /// A review to its next (or previous) mark.
    fn seek_mark(&mut self, forward: bool) -> Result<Outcome, CommandError> {
        use Effect::Jump;
        let t = self.engine.time();
        let Some(tl) = self.timeline() else {
            return Err(CommandError::NotNow("not a review: open a saved run with --review".into()));
        };
        let mark = if forward { tl.next_after(t) } else { tl.last_before(t) };
        let Some(mark) = mark.cloned() else {
            return Err(CommandError::NotNow(format!("no mark {} {t:.3} s", if forward { "after" } else { "before" })));
        };
        // One step past the mark: an event at t is applied by the step from t, so the
        // state shows it from then on.
        self.seek(mark.t + self.engine.dt()).map_err(CommandError::Failed)?;
        Ok(Outcome::new(Jump, format!("review at t = {:.3} s: {} {}", mark.t, mark.kind.name(), mark.text)))
    }

    /// Back to the initial conditions; in a lesson, the attempt ends and another begins.
    fn reset_to_initial(&mut self, role: Role) -> Outcome {
        use Effect::Jump;
        let t = self.engine.time();
        let in_lesson = self.lesson().is_some();
        if in_lesson {
            self.end_attempt(format!("reset at {t:.3} s by the {role}"));
            self.resume_attempt(0.0);
        }
        self.engine.reset();
        self.history.clear();
        self.history_seen = 0;
        self.rewind.clear();
        if let Some(info) = &mut self.scenario {
            info.ended = false;
            self.pacer.set_stop_time(Some(info.duration));
            self.grader = info.lesson.as_ref().and_then(Lesson::grader);
        }
        self.debriefs.written = None;
        self.keep_rewind_point();
        self.pacer.reanchor();
        Outcome::new(Jump, "reset to initial conditions")
    }

    /// How fast simulated time runs against the wall.
    fn rate(&mut self, r: Rate, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Pacing;
        let in_lesson = self.lesson().is_some();
        if let Rate::Factor(x) = r
            && !(0.01..=10.0).contains(&x)
        {
            return Err(CommandError::OutOfRange { what: "rate", value: x, limit: "choose 0.01 to 10, or max" });
        }
        self.pacer.set_rate(r);
        if in_lesson {
            self.note_for_grade(format!("rate {r} (by the {role})"), false);
        }
        Ok(Outcome::new(Pacing, format!("rate {r}")))
    }

    /// The motor's action time, where the motor fires.
    fn motor_time(&mut self, tm: f64) -> Result<Outcome, CommandError> {
        use Effect::Model;
        let p = self.engine.params();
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

    /// Start a recording (and its event log beside it).
    fn record(&mut self, name: Option<PathBuf>) -> Result<Outcome, CommandError> {
        use Effect::Recording;
        if self.engine.recording().is_some() {
            return Err(CommandError::NotNow("already recording".into()));
        }
        let Some(clock) = self.wall_clock.clone() else {
            return Err(CommandError::NotNow(
                "this face gave the session no wall clock to bound a recording's flush".into(),
            ));
        };
        let path = name.unwrap_or_else(|| {
            self.recordings.count += 1;
            self.recordings.dir.join(format!("tvc-recording-{:03}.csv", self.recordings.count))
        });
        self.engine.start_recording(&path, clock).map_err(|e| CommandError::Failed(e.to_string()))?;
        self.recordings.last = Some(path.clone());
        // The event log goes beside the CSV as it is logged (the console shows it
        // collapsed), so a program killed mid-run leaves both.
        self.open_events_log(&path);
        Ok(Outcome::new(Recording, format!("recording to {}", path.display())))
    }

    /// Arm a malfunction for a time or a condition.
    fn arm_malfunction(
        &mut self,
        fault: Fault,
        when: When,
        delay: f64,
        repeat: Repeat,
    ) -> Result<Outcome, CommandError> {
        use Effect::Model;
        let t = self.engine.time();
        let condition = match when {
            When::At(at) => {
                if at < t {
                    return Err(CommandError::NotNow(format!("at {at} s: that time has passed (now {t:.3} s)")));
                }
                // At a time: when simulated time reaches it (half a step early, so the
                // sample of that instant fires it).
                Condition::Above { column: 0, value: at - 0.5 * self.engine.dt() }
            }
            When::On(c) => c,
            When::Now => unreachable!("matched above"),
        };
        // An armed malfunction is the instructor's when it fires, as one fired now is:
        // the saved session says who, and it never counts as the trainee's action.
        let trigger = Trigger::new(condition, Event::Instructor(Box::new(fault.event())), delay, repeat, t);
        let m = format!("{trigger}");
        let id = self.engine.arm(trigger);
        Ok(Outcome::new(Model, format!("armed #{id}: {m}")))
    }

    /// Back to a named snapshot; in a lesson, the attempt ends and another begins from it.
    fn restore(&mut self, name: &str, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Jump;
        let t = self.engine.time();
        let in_lesson = self.lesson().is_some();
        let i = self.snapshots.iter().position(|(n, _)| n == name).ok_or_else(|| {
            let names: Vec<&str> = self.snapshots.iter().map(|(n, _)| n.as_str()).collect();
            CommandError::NotNow(format!(
                "no snapshot named {name} (have: {})",
                if names.is_empty() { "none".into() } else { names.join(", ") }
            ))
        })?;
        let snap = self.snapshots.remove(i);
        let at = snap.1.time();
        if in_lesson {
            self.end_attempt(format!("restored to {at:.3} s at {t:.3} s by the {role}"));
            self.resume_attempt(at);
        }
        self.restore_snapshot(&snap.1);
        if in_lesson {
            self.note_for_grade_at(t, format!("restore from {t:.2} s to {at:.2} s (by the {role})"), false);
        }
        let t = snap.1.time();
        self.snapshots.insert(i, snap);
        Ok(Outcome::new(Jump, format!("restored snapshot {name}: t = {t:.3} s")))
    }

    /// Back to the newest rewind point at or before `target`.
    fn rewind_to(&mut self, target: f64, role: Role) -> Result<Outcome, CommandError> {
        use Effect::Jump;
        let t = self.engine.time();
        let in_lesson = self.lesson().is_some();
        let i = self.rewind.iter().rposition(|s| s.time() <= target + 1e-9).ok_or_else(|| {
            let oldest = self.rewind.front().map_or(t, Kept::time);
            CommandError::NotNow(format!("no rewind point at or before {target} s (the oldest kept is {oldest:.3} s)"))
        })?;
        let snap = self.rewind.remove(i).unwrap_or_else(|| unreachable!("index from rposition"));
        let at = snap.time();
        if in_lesson {
            self.end_attempt(format!("rewound to {at:.3} s at {t:.3} s by the {role}"));
            self.resume_attempt(at);
        }
        self.restore_snapshot(&snap);
        if in_lesson {
            self.note_for_grade_at(t, format!("rewind from {t:.2} s to {at:.2} s (by the {role})"), false);
        }
        self.rewind.push_back(snap);
        Ok(Outcome::new(Jump, format!("rewound to t = {at:.3} s")))
    }

    /// Replay a saved session to its end and take its place (a long one a slice a frame).
    fn load(&mut self, path: PathBuf) -> Result<Outcome, CommandError> {
        use Effect::Report;
        let scenario = Scenario::load(&path).map_err(|e| CommandError::Failed(e.to_string()))?;
        let mut next = Session::from_scenario(&scenario);
        next.scenario = None;
        next.pacer.set_stop_time(None);
        self.loading = Some(Box::new(Loading { path, next: Box::new(next), end: scenario.duration }));
        // A short replay finishes now; a long one goes on a slice a frame, the
        // console answering (and `cancel load` stopping it) meanwhile.
        let clock = self.wall_clock.clone();
        let clock = clock.as_deref().map(|c| c as &dyn crate::sim::clock::WallClock);
        match self.continue_loading(clock, LOAD_AT_ONCE)? {
            Some(done) => Ok(done),
            None => {
                let (p, done, end) = self.loading().unwrap_or_else(|| unreachable!("under way"));
                Ok(Outcome::new(
                    Report,
                    format!("loading {}: {done:.1} of {end:.1} s replayed · `cancel load` stops it", p.display()),
                ))
            }
        }
    }

    pub(super) fn fault_message(&self, fault: Fault) -> String {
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
