//! Review: a saved run opened to be debriefed. The run is replayed headless to its end once,
//! and its timeline kept: the whole chart history, and a mark for every event, alarm, action
//! and change of a criterion's verdict. Seeking to a moment puts the simulation there
//! exactly (the latest rewind point at or before it, then stepped on), so that the charts,
//! the circuit and the criteria show that moment, while the timeline still shows the whole.

use crate::operation::grading::Verdict;
use crate::operation::scenario::Scenario;
use crate::operation::session::Session;
use crate::sim::event::Event;
use crate::sim::history::History;

/// Simulated time between looks at the criteria while the run is replayed, s: a verdict's
/// change is marked to within this.
pub const VERDICT_LOOK: f64 = 0.05;

/// What a timeline mark is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkKind {
    /// A fault injected or repaired.
    Fault,
    /// An operator's (the trainee's) or the instructor's action.
    Action,
    /// An alarm rising.
    Alarm,
    /// A criterion's verdict changing.
    Criterion,
}

impl MarkKind {
    /// The word a console shows.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            MarkKind::Fault => "fault",
            MarkKind::Action => "action",
            MarkKind::Alarm => "alarm",
            MarkKind::Criterion => "criterion",
        }
    }
}

/// One mark on the timeline.
#[derive(Debug, Clone, PartialEq)]
pub struct TimelineMark {
    /// When, s.
    pub t: f64,
    /// What kind.
    pub kind: MarkKind,
    /// What, in words.
    pub text: String,
}

/// The whole run, as review shows it.
#[derive(Debug, Clone)]
pub struct Timeline {
    /// The run's end, s.
    pub end: f64,
    /// Every mark, in time order.
    pub marks: Vec<TimelineMark>,
    /// The whole run's chart history.
    pub history: History,
}

impl Timeline {
    /// The first mark after `t`.
    #[must_use]
    pub fn next_after(&self, t: f64) -> Option<&TimelineMark> {
        self.marks.iter().find(|m| m.t > t + 1e-9)
    }

    /// The last mark before `t`.
    #[must_use]
    pub fn last_before(&self, t: f64) -> Option<&TimelineMark> {
        self.marks.iter().rev().find(|m| m.t < t - 1e-9)
    }
}

impl Session {
    /// A saved run opened for review: replayed headless to its end with the instructor's
    /// authority, its timeline kept, frozen at the end.
    ///
    /// # Errors
    /// The engine halted on the way (the timeline up to the halt is not reviewable here).
    pub fn review(s: &Scenario) -> Result<Self, crate::sim::engine::Halt> {
        let mut session = Session::from_scenario(s);
        session.set_role(crate::operation::authority::Role::Instructor);
        session.briefing = false;
        session.set_auto_debrief(false);
        let mut marks = Vec::new();
        let mut verdicts: Vec<Verdict> = session.verdicts();
        while session.engine.time() < s.duration - 0.5 * session.engine.dt() {
            let until = (session.engine.time() + VERDICT_LOOK).min(s.duration);
            session.run_headless(until)?;
            let now = session.verdicts();
            if let Some(g) = session.grader() {
                for (i, (was, is)) in verdicts.iter().zip(&now).enumerate() {
                    if was != is {
                        let c = &g.criteria()[i];
                        let text = format!("criterion {}: {} — {}", i + 1, is.name(), c.goal);
                        marks.push(TimelineMark { t: session.engine.time(), kind: MarkKind::Criterion, text });
                    }
                }
            }
            verdicts = now;
        }
        let e = &session.engine;
        for (t, ev) in e.applied_events() {
            let kind = match ev.inner() {
                Event::Pump { .. } | Event::TorqueMotors { .. } | Event::Transducer { .. } => MarkKind::Fault,
                _ if matches!(ev, Event::Operator(_) | Event::Instructor(_)) => MarkKind::Action,
                _ => continue,
            };
            marks.push(TimelineMark { t: *t, kind, text: ev.to_string() });
        }
        for r in e.alarms().history() {
            marks.push(TimelineMark { t: r.raised, kind: MarkKind::Alarm, text: format!("ALARM {}", r.kind) });
        }
        marks.sort_by(|a, b| a.t.total_cmp(&b.t));
        session.timeline =
            Some(Box::new(Timeline { end: session.engine.time(), marks, history: session.history.clone() }));
        session.pacer.set_paused(true);
        session.say(format!("review of {}: seek T, `.` and `,` step from mark to mark", s.name));
        Ok(session)
    }

    /// The timeline, when the session is a review.
    #[must_use]
    pub fn timeline(&self) -> Option<&Timeline> {
        self.timeline.as_deref()
    }

    fn verdicts(&self) -> Vec<Verdict> {
        self.grader().map_or_else(Vec::new, |g| g.criteria().iter().map(|c| c.verdict).collect())
    }

    /// Put the reviewed run at `t` exactly: from the latest rewind point at or before it,
    /// stepped on to `t`; frozen there. Returns the time reached.
    pub(super) fn seek(&mut self, t: f64) -> Result<f64, String> {
        let end = self.timeline.as_ref().map_or(0.0, |tl| tl.end);
        let t = t.clamp(0.0, end);
        let back = t < self.engine.time() - 0.5 * self.engine.dt();
        if let Some(i) = self.rewind.iter().rposition(|k| k.time() <= t + 1e-9).filter(|_| back) {
            let point = self.rewind.remove(i).unwrap_or_else(|| unreachable!("index from rposition"));
            self.restore_snapshot(&point);
            self.rewind.push_back(point);
        }
        if self.engine.time() < t - 0.5 * self.engine.dt() {
            self.run_headless(t).map_err(|h| h.to_string())?;
        }
        self.pacer.set_paused(true);
        Ok(self.engine.time())
    }
}
