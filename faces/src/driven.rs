//! The session a console drives: one on this machine, or one on a server (where the console
//! sits at one of the station's seats, [`tvc_net::Seat`]).
//!
//! A console draws from the [`SessionView`] and sends what the operator asks through
//! [`Driven`]; it never asks which it has, except to show the link (the status bar's
//! connection and round trip) and the instructor's class, which only a server has.

use std::collections::VecDeque;

use tvc_core::pacing::{PaceReport, WallClock};
use tvc_core::{Command, CommandError, Outcome, Session, SessionView};
use tvc_net::Remote;

/// What a console drives.
pub trait Driven: SessionView {
    /// Carry out a command: the outcome now (a local session), or `None` when it was sent
    /// and its reply will land on the message line (a remote one).
    fn execute(&mut self, c: Command) -> Option<Result<Outcome, CommandError>>;
    /// Carry out a command line, as [`Driven::execute`].
    fn run_line(&mut self, line: &str) -> Option<Result<Outcome, CommandError>>;
    /// Put a message on this console's message line.
    fn tell<M: Into<String>>(&mut self, m: M);
    /// What commands sent to a server changed, as their replies came (a local session's
    /// outcome comes back from [`Driven::execute`] itself): the console follows each as it
    /// follows a local one.
    fn take_effects(&mut self) -> Vec<tvc_core::Effect> {
        Vec::new()
    }
    /// What the reset key asks before it resets.
    fn reset_prompt(&self) -> String;
    /// Move on with the wall clock: step a local session within `budget` seconds, or fold
    /// in what a server sent.
    fn advance(&mut self, clock: &dyn WallClock, budget: f64) -> PaceReport;
    /// Whether [`Driven::advance`] has anything to do now: a local session that runs (not
    /// frozen, halted or on its briefing); a remote one always (its frames arrive).
    fn moves(&self) -> bool {
        true
    }
    /// Simulated time.
    fn time(&self) -> f64;
    /// The state now in the operator's units: a local engine's sample at this instant, a
    /// remote session's newest row.
    fn sample_now(&self) -> tvc_core::telemetry::Sample {
        self.history().latest().map(tvc_core::telemetry::Sample::from_values).unwrap_or_default()
    }
    /// Times the pacer fell too far behind and re-anchored (a local session's).
    fn overruns(&self) -> u64 {
        0
    }
    /// Leave the seat: close a local session's recording.
    ///
    /// # Errors
    /// The recording could not be closed (the reason).
    fn close(&mut self) -> Result<(), String> {
        Ok(())
    }
    /// Messages for the message line, newest last.
    fn messages(&self) -> &VecDeque<String>;
    /// Command lines typed, oldest first, for recall.
    fn line_history(&self) -> &VecDeque<String>;
    /// The session on a server, when it is one.
    fn remote(&self) -> Option<&Remote> {
        None
    }
    /// The same, to send to.
    fn remote_mut(&mut self) -> Option<&mut Remote> {
        None
    }
    /// Sit at `session` instead (a campaign's case opened): a local seat takes it, closing
    /// its own recording first; a seat on a server refuses, its session being the server's.
    ///
    /// # Errors
    /// A seat on a server, or the recording could not be closed.
    fn take_session(&mut self, session: Session) -> Result<(), String>;
}

impl Driven for Session {
    fn take_session(&mut self, session: Session) -> Result<(), String> {
        Driven::close(self)?;
        *self = session;
        Ok(())
    }

    fn execute(&mut self, c: Command) -> Option<Result<Outcome, CommandError>> {
        Some(Session::execute(self, c))
    }

    fn run_line(&mut self, line: &str) -> Option<Result<Outcome, CommandError>> {
        Some(Session::run_line(self, line))
    }

    fn tell<M: Into<String>>(&mut self, m: M) {
        Session::tell(self, m);
    }

    fn reset_prompt(&self) -> String {
        Session::reset_prompt(self)
    }

    fn advance(&mut self, clock: &dyn WallClock, budget: f64) -> PaceReport {
        self.tick(clock, budget)
    }

    fn time(&self) -> f64 {
        self.engine().time()
    }

    fn overruns(&self) -> u64 {
        self.pacer().overruns()
    }

    fn moves(&self) -> bool {
        // A load under way goes on a slice a frame, whatever the state shown.
        self.run_state() == tvc_core::RunState::Running || self.loading().is_some()
    }

    fn sample_now(&self) -> tvc_core::telemetry::Sample {
        let e = self.engine();
        e.sample(e.time())
    }

    fn messages(&self) -> &VecDeque<String> {
        Session::messages(self)
    }

    fn line_history(&self) -> &VecDeque<String> {
        Session::line_history(self)
    }

    fn close(&mut self) -> Result<(), String> {
        if self.engine().recording().is_some() {
            Session::execute(self, Command::StopRecording).map_err(|e| e.to_string())?;
        }
        Ok(())
    }
}

impl Driven for Remote {
    fn take_session(&mut self, _: Session) -> Result<(), String> {
        Err("a console on a server runs the server's session: open the campaign on a console of your own".into())
    }

    fn execute(&mut self, c: Command) -> Option<Result<Outcome, CommandError>> {
        Remote::execute(self, &c);
        None
    }

    fn run_line(&mut self, line: &str) -> Option<Result<Outcome, CommandError>> {
        Remote::run_line(self, line);
        None
    }

    fn tell<M: Into<String>>(&mut self, m: M) {
        Remote::tell(self, m);
    }

    fn take_effects(&mut self) -> Vec<tvc_core::Effect> {
        Remote::take_effects(self)
    }

    fn reset_prompt(&self) -> String {
        "reset? the session on the server back to t = 0, its charts emptied; press r again to reset, any other key cancels"
            .into()
    }

    fn advance(&mut self, _clock: &dyn WallClock, _budget: f64) -> PaceReport {
        self.poll();
        PaceReport { lag: self.board_lag(), ..PaceReport::default() }
    }

    fn time(&self) -> f64 {
        self.board_time()
    }

    fn messages(&self) -> &VecDeque<String> {
        Remote::messages(self)
    }

    fn line_history(&self) -> &VecDeque<String> {
        Remote::line_history(self)
    }

    fn remote(&self) -> Option<&Remote> {
        Some(self)
    }

    fn remote_mut(&mut self) -> Option<&mut Remote> {
        Some(self)
    }
}

/// The class view's key on any console (`face`: the binary, for the hint): open or close it
/// for an instructor at a server, else say whose it is.
pub fn toggle_class<S: Driven>(seat: &mut S, open: &mut bool, face: &str) {
    match seat.remote().map(Remote::seat) {
        Some(tvc_net::Seat::Instructor) => *open = !*open,
        Some(_) => seat.tell("the class view is the instructor's"),
        None => seat.tell(format!(
            "the class view is an instructor's at a server: tvc serve, then {face} --connect ADDR with the instructor's token"
        )),
    }
}

/// The control key on any console: the instructor takes or gives back control.
pub fn toggle_control<S: Driven>(seat: &mut S, face: &str) {
    match seat.remote_mut() {
        Some(r) => r.toggle_control(),
        None => seat.tell(format!("control is shared on a server's session only ({face} --connect)")),
    }
}

/// The next-trainee key on any console; whether another session is now followed.
pub fn follow_next<S: Driven>(seat: &mut S, step: i32, face: &str) -> bool {
    match seat.remote_mut() {
        Some(r) => {
            r.follow_next(step);
            true
        }
        None => {
            seat.tell(format!("one session here: other trainees' are on a server ({face} --connect)"));
            false
        }
    }
}
