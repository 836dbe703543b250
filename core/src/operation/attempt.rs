//! An attempt at a lesson that a rewind, a restore or a reset cut short: what a session, a
//! saved run and its debrief keep of it.

/// Cut attempts whose chart history is kept for the debrief (a history is bounded, but a
/// class rewound all day need not keep every one).
pub(crate) const CHARTED_ATTEMPTS: usize = 8;

/// One attempt at a lesson that a rewind, a restore or a reset cut short: what its grade
/// was when it ended. The debrief keeps every attempt; the lesson's rule says which counts.
#[derive(Debug, Clone)]
pub struct Attempt {
    /// 1 for the first.
    pub number: u32,
    /// Simulated time it started and was cut at, s.
    pub from: f64,
    /// Simulated time it was cut at, s.
    pub to: f64,
    /// What ended it, with its author (`rewound to 5.000 s by the instructor`).
    pub ended_by: String,
    /// Whether it had passed when it ended (a criterion still open is not a pass).
    pub passed: bool,
    /// Its criteria as they stood.
    pub criteria: Vec<String>,
    /// Its flagged actions.
    pub flags: Vec<String>,
    /// Its grading as it stood, figures and cues with it (a training record keeps them).
    pub grader: Option<crate::operation::grading::Grader>,
    /// The events it applied from the start, with their times: a saved run keeps the
    /// attempt, so that a replay grades the one the lesson grades.
    pub events: Vec<(f64, crate::sim::event::Event)>,
    /// The alarms that rose in it: when, and what.
    pub alarms: Vec<(f64, String)>,
    /// Its chart history as it stood when it was cut (the debrief charts each attempt);
    /// only the first `CHARTED_ATTEMPTS` (8) keep one.
    pub history: Option<std::sync::Arc<crate::sim::history::History>>,
    /// The wall clock when it was cut, s (where the face gave the session a clock).
    pub wall: Option<f64>,
    /// Where the next attempt started from, s (the rewind's or restore's point; 0 after a
    /// reset).
    pub resumed_from: f64,
}
