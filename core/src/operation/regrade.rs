//! A saved lesson run graded again: every attempt it kept (each cut short by a rewind, a
//! restore or a reset, and the last), each re-run from its own events, and the grade of the
//! attempt the lesson's rule names. A rewound run re-grades as it was graded live: the
//! first attempt's fail stands, whatever the last one did.

use crate::operation::grading::GradedAttempt;
use crate::operation::scenario::Scenario;
use crate::operation::session::Session;

/// One attempt graded again.
#[derive(Debug, Clone, PartialEq)]
pub struct AttemptGrade {
    /// 1 for the first.
    pub number: u32,
    /// Simulated time it started from and ended at, s.
    pub from: f64,
    /// Simulated time it ended at, s.
    pub to: f64,
    /// What ended it (empty for the last: the lesson's end or the save).
    pub ended_by: String,
    /// Whether it passed: every criterion met and no failing flag (a cut attempt with a
    /// criterion still open did not).
    pub passed: bool,
    /// Its criteria as judged, in words.
    pub criteria: Vec<String>,
    /// Its flags, in words.
    pub flags: Vec<String>,
}

/// A saved run's grade.
#[derive(Debug, Clone, PartialEq)]
pub struct Regrade {
    /// Every attempt, oldest first.
    pub attempts: Vec<AttemptGrade>,
    /// Which of them the lesson grades (an index into `attempts`).
    pub graded: usize,
    /// Whether the graded one passed.
    pub passed: bool,
    /// The lesson's rule.
    pub rule: GradedAttempt,
    /// The run halted (a state diverged) before its end: not graded.
    pub halted: Option<String>,
}

impl Regrade {
    /// `PASSED` or `FAILED`, and which attempt: ` (attempt 1 of 2 graded: the lesson grades the first)`.
    #[must_use]
    pub fn headline(&self) -> String {
        let word = if self.passed { "PASSED" } else { "FAILED" };
        let n = self.attempts.len();
        if n == 1 {
            return word.to_string();
        }
        format!("{word} (attempt {} of {n} graded: the lesson grades the {})", self.graded + 1, self.rule.name())
    }
}

fn grade_of(session: &Session, number: u32, from: f64, ended_by: String) -> AttemptGrade {
    let t = session.engine().time();
    let (criteria, flags, passed) = session.grader().map_or((vec![], vec![], false), |g| {
        (
            g.criteria().iter().map(crate::operation::grading::Graded::summary).collect(),
            g.flags().iter().map(crate::operation::grading::Flag::summary).collect(),
            g.passed() == Some(true),
        )
    });
    AttemptGrade { number, from, to: t, ended_by, passed, criteria, flags }
}

/// Grade a saved lesson run again; `None` when it is not a lesson run.
#[must_use]
pub fn regrade(s: &Scenario) -> Option<Regrade> {
    let lesson = s.lesson.as_ref()?;
    let mut attempts = Vec::new();
    let mut halted = None;
    for a in &s.attempts {
        // Re-run to where it was cut, as the live session judged it then (not ended).
        let mut session = Session::from_scenario(&a.scenario);
        session.set_auto_debrief(false);
        let _ = session.execute(crate::operation::command::Command::Start);
        if let Err(h) = session.run_headless(a.to) {
            halted.get_or_insert_with(|| format!("attempt {}: {h}", a.number));
        }
        attempts.push(grade_of(&session, a.number, a.from, a.ended_by.clone()));
    }
    let mut last = Session::from_scenario(s);
    last.set_auto_debrief(false);
    let _ = last.execute(crate::operation::command::Command::Start);
    if let Err(h) = last.run_headless(s.duration) {
        halted.get_or_insert_with(|| format!("the last attempt: {h}"));
    }
    let number = u32::try_from(attempts.len()).unwrap_or(u32::MAX).saturating_add(1);
    let from = s.attempts.last().map_or(0.0, |a| a.resumed_from);
    attempts.push(grade_of(&last, number, from, String::new()));
    let rule = lesson.rules.graded;
    let graded = match rule {
        GradedAttempt::First => 0,
        GradedAttempt::Last => attempts.len() - 1,
    };
    let passed = attempts[graded].passed && halted.is_none();
    Some(Regrade { attempts, graded, passed, rule, halted })
}
