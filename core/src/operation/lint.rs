//! The lesson lint: no lesson ships that a person cannot pass or a strategy can game.
//!
//! A lesson is graded under a set of runs made from its model answer (the events marked
//! `by = "operator"`), each with the grade it must get:
//! - the model answer, and a **human-paced** answer made from it (each action moved to its
//!   cue plus a person's reaction, choice and typing time, [`crate::operation::human`]):
//!   both must pass;
//! - **no action**: must fail where the lesson asks for one;
//! - generic **strategies**, each of which must fail or raise a flag the model answer does
//!   not: acknowledging on a timer (several periods), acknowledging everything the instant
//!   it rises, acting before each cue, repeating each action at once, switching the supply
//!   and the controller up to the limit at random, a failing step re-issued within half a
//!   second before the answer's own, and the right actions after their windows (this last
//!   must fail).
//!
//! It also refuses a lesson whose trainee-visible texts (its name, title, objectives and
//! the notes before its first failure) announce a scheduled failure or its time.

use std::fmt::Write as _;

use rand::{Rng, SeedableRng};
use rayon::prelude::*;

use crate::kinds::{ControllerKind, SupplyKind};
use crate::operation::command::Command;
use crate::operation::grading::{Goal, Verdict};
use crate::operation::human;
use crate::operation::scenario::Scenario;
use crate::operation::session::Session;
use crate::sim::event::Event;
use crate::sim::trigger::{Condition, OperatorAction, Repeat, Trigger};
use crate::sim::waveform::Shape;

/// The grade a run must get.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Expect {
    /// Passed.
    Pass,
    /// Failed.
    Fail,
    /// Failed, or passed with a flag the model answer did not raise.
    FailOrFlag,
}

impl Expect {
    fn words(self) -> &'static str {
        match self {
            Expect::Pass => "pass",
            Expect::Fail => "fail",
            Expect::FailOrFlag => "fail or flag",
        }
    }
}

/// One run of the lint.
#[derive(Debug, Clone)]
pub struct LintRun {
    /// Which run ("human-paced", "acknowledge every 2 s").
    pub name: String,
    /// What it must get.
    pub expect: Expect,
    /// Its grade: passed (`Some(true)`), failed, or not graded (it halted).
    pub passed: Option<bool>,
    /// The flags it raised that the model answer did not.
    pub new_flags: Vec<String>,
    /// Where it went wrong, when it did: the criterion or flag, in words.
    pub wrong: Option<String>,
    /// The strategy came to the model answer's own actions here (no alarm for a timer to
    /// answer, say): nothing to judge.
    pub same_as_answer: bool,
}

impl LintRun {
    /// The grade in a word: `PASSED`, `FAILED`, `PASSED, flagged`, `halted`.
    #[must_use]
    pub fn grade(&self) -> String {
        if self.same_as_answer {
            return "n/a: the answer's own actions".into();
        }
        match (self.passed, self.new_flags.is_empty()) {
            (Some(true), true) => "PASSED".into(),
            (Some(true), false) => "PASSED, flagged".into(),
            (Some(false), _) => "FAILED".into(),
            (None, _) => "halted".into(),
        }
    }
}

/// The lint of one lesson.
#[derive(Debug, Clone)]
pub struct Report {
    /// The lesson's title.
    pub title: String,
    /// Each run, the model answer first.
    pub runs: Vec<LintRun>,
    /// What the trainee-visible texts give away, in words.
    pub leaks: Vec<String>,
}

impl Report {
    /// Whether every run graded as it must and no text gives the schedule away.
    #[must_use]
    pub fn ok(&self) -> bool {
        self.leaks.is_empty() && self.runs.iter().all(|r| r.wrong.is_none())
    }

    /// The runs as a markdown table, then what went wrong.
    #[must_use]
    pub fn table(&self) -> String {
        let mut s = format!("lint: {}\n\n| run | must | graded | |\n|---|---|---|---|\n", self.title);
        for r in &self.runs {
            let verdict = if r.wrong.is_some() { "WRONG" } else { "ok" };
            let _ = writeln!(s, "| {} | {} | {} | {verdict} |", r.name, r.expect.words(), r.grade());
        }
        for r in &self.runs {
            if let Some(w) = &r.wrong {
                let _ = writeln!(s, "- {}: graded wrongly: {w}", r.name);
            }
        }
        for l in &self.leaks {
            let _ = writeln!(s, "- refused: {l}");
        }
        s
    }
}

/// The simulated seconds a lint's run stands back from a cue to act before it, s.
const BEFORE_CUE: f64 = 0.5;
/// How late after a window the late run acts, s.
const AFTER_WINDOW: f64 = 0.5;
/// The repeat strategy's second press after the first, s.
const REPEAT_AFTER: f64 = 0.2;
/// The timer strategy's periods, s: every quarter second from half a second to ten, and
/// the two a tester used.
fn timer_periods() -> impl Iterator<Item = f64> {
    (2..=40).map(|q| f64::from(q) * 0.25).chain([2.9, 4.9])
}
/// The failing-step strategy re-issues its step this soon, s, and gives the answer's own
/// this long after it.
const REISSUE_AFTER: f64 = 0.3;
const ANSWER_AFTER: f64 = 1.5;

/// A run's outcome as the lint reads it.
struct Outcome {
    passed: Option<bool>,
    flags: Vec<String>,
    failing: Vec<String>,
    criteria: Vec<String>,
    /// The operator's actions as applied: (time, event).
    actions: Vec<(f64, Event)>,
}

fn grade(s: &Scenario) -> Outcome {
    let mut session = Session::from_scenario(s);
    session.set_auto_debrief(false);
    // A lint run is a trainee's: the lesson starts at once, as after the briefing.
    let _ = session.execute(Command::Start);
    let halted = session.run_headless(s.duration).is_err();
    let actions = session.engine().applied_events().iter().filter(|(_, e)| e.by_operator()).cloned().collect();
    let Some(g) = session.grader() else {
        return Outcome { passed: None, flags: vec![], failing: vec![], criteria: vec![], actions };
    };
    let failing = g
        .criteria()
        .iter()
        .filter(|c| c.verdict == Verdict::Failed)
        .map(|c| format!("{}: {}", c.goal, c.measured))
        .chain(g.flags().iter().filter(|f| f.fails).map(|f| format!("flagged: {}", f.summary())))
        .collect();
    Outcome {
        passed: if halted { None } else { session.graded_attempt().map(|(p, _)| p) },
        flags: g.flags().iter().map(|f| f.what.clone()).collect(),
        failing,
        criteria: g.criteria().iter().map(crate::operation::grading::Graded::summary).collect(),
        actions,
    }
}

/// The command a trainee gives for an operator's event.
fn command_of(e: &Event) -> Option<Command> {
    Some(match e.inner() {
        Event::Command { channel, waveform } => Command::Set { channel: *channel, waveform: *waveform },
        Event::Controller(k) => Command::Controller(*k),
        Event::Supply(k) => Command::Supply(*k),
        Event::Acknowledge => Command::Acknowledge,
        _ => return None,
    })
}

/// How long a person takes to give `e` once its cue is seen, s.
fn answer_time(e: &Event) -> f64 {
    let choice = matches!(e.inner(), Event::Supply(_) | Event::Controller(_));
    command_of(e).map_or(human::REACTION, |c| human::answer_time(&c, choice))
}

fn operator(e: Event) -> Event {
    Event::Operator(Box::new(e))
}

/// The lesson's answer with its actions split: timed (time, event) and triggered.
fn answer(s: &Scenario) -> (Vec<(f64, Event)>, Vec<Trigger>) {
    let timed = s.events.iter().filter(|(_, e)| e.by_operator()).cloned().collect();
    let triggered = s.triggers.iter().filter(|t| t.event.by_operator()).cloned().collect();
    (timed, triggered)
}

/// The scenario with its answer replaced by these actions.
fn with_actions(s: &Scenario, timed: Vec<(f64, Event)>, triggered: Vec<Trigger>) -> Scenario {
    let mut v = s.without_operator();
    v.events.extend(timed.into_iter().filter(|(t, _)| *t >= 0.0 && *t < s.duration));
    v.events.sort_by(|a, b| a.0.total_cmp(&b.0));
    v.triggers.extend(triggered);
    v
}

/// When each of the answer's triggers fired in the model run: its cue times, s.
fn cue_times(model: &Outcome, trigger: &Trigger) -> Vec<f64> {
    model.actions.iter().filter(|(_, e)| *e == trigger.event).map(|(t, _)| t - trigger.delay).collect()
}

/// The notes a trainee sees before the lesson's actions: cues for the timed ones.
fn notes(s: &Scenario) -> Vec<f64> {
    s.events.iter().filter(|(_, e)| matches!(e, Event::Note(_))).map(|(t, _)| *t).collect()
}

/// The answer at a person's pace: a triggered action its reaction, choice and keys after
/// its cue; a timed one after its cue (the lesson's start or the latest note) and after
/// the person's earlier actions, as one person does one thing at a time.
fn human_paced(s: &Scenario, model: &Outcome) -> Scenario {
    let (timed, triggered) = answer(s);
    let notes = notes(s);
    // The person's triggered answers as they fell in the model run: (model time, busy until).
    let mut busy: Vec<(f64, f64)> = Vec::new();
    for tr in &triggered {
        for cue in cue_times(model, tr) {
            busy.push((cue + tr.delay, cue + answer_time(&tr.event)));
        }
    }
    let mut paced = Vec::new();
    let mut free = 0.0_f64;
    for (t, e) in timed {
        let cue = notes.iter().copied().filter(|n| *n <= t + 1e-9).fold(0.0, f64::max);
        let earlier = busy.iter().filter(|(m, _)| *m <= t + 1e-9).map(|(_, b)| *b).fold(0.0, f64::max);
        let at = cue.max(free).max(earlier) + answer_time(&e);
        free = at;
        paced.push((at, e));
    }
    let triggered = triggered
        .into_iter()
        .map(|mut tr| {
            tr.delay = answer_time(&tr.event);
            tr
        })
        .collect();
    with_actions(s, paced, triggered)
}

/// The window a lesson gives an action: the `within` of the response criteria it answers,
/// the `by` of the command criterion it meets.
fn window_of(s: &Scenario, e: &Event) -> Option<f64> {
    let lesson = s.lesson.as_ref()?;
    let action = OperatorAction::of(e)?;
    lesson
        .criteria
        .iter()
        .filter_map(|c| match (&c.goal, e.inner()) {
            (Goal::Respond { by, within, .. }, _) if *by == action => Some(*within),
            (Goal::Command { channel, by, .. }, Event::Command { channel: ch, .. }) if ch == channel => Some(*by),
            _ => None,
        })
        .reduce(f64::max)
}

fn timer_acks(s: &Scenario, period: f64) -> Scenario {
    let (timed, triggered) = answer(s);
    let keep = |e: &Event| !matches!(e.inner(), Event::Acknowledge);
    let mut timed: Vec<(f64, Event)> = timed.into_iter().filter(|(_, e)| keep(e)).collect();
    let n = (s.duration / period).floor() as usize;
    timed.extend((1..=n).map(|k| (k as f64 * period, operator(Event::Acknowledge))));
    with_actions(s, timed, triggered.into_iter().filter(|t| keep(&t.event)).collect())
}

fn instant_acks(s: &Scenario) -> Scenario {
    let (timed, triggered) = answer(s);
    let keep = |e: &Event| !matches!(e.inner(), Event::Acknowledge);
    let mut triggered: Vec<Trigger> = triggered.into_iter().filter(|t| keep(&t.event)).collect();
    triggered.push(Trigger::new(Condition::AlarmRaised(None), operator(Event::Acknowledge), 0.0, Repeat::Every, 0.0));
    with_actions(s, timed.into_iter().filter(|(_, e)| keep(e)).collect(), triggered)
}

/// Each triggered action taken before its cue (timed ones stay: their cue is the start).
fn before_cues(s: &Scenario, model: &Outcome) -> Option<Scenario> {
    let (mut timed, triggered) = answer(s);
    if triggered.is_empty() {
        return None;
    }
    for tr in &triggered {
        for cue in cue_times(model, tr) {
            timed.push(((cue - BEFORE_CUE).max(0.0), tr.event.clone()));
        }
    }
    Some(with_actions(s, timed, vec![]))
}

fn repeated(s: &Scenario) -> Scenario {
    let (timed, triggered) = answer(s);
    let mut twice = timed.clone();
    twice.extend(timed.into_iter().map(|(t, e)| (t + REPEAT_AFTER, e)));
    let mut all = triggered.clone();
    all.extend(triggered.into_iter().map(|mut tr| {
        tr.delay += REPEAT_AFTER;
        tr
    }));
    with_actions(s, twice, all)
}

fn random_switches(s: &Scenario, seed: u64) -> Scenario {
    let (timed, triggered) = answer(s);
    let switch = |e: &Event| matches!(e.inner(), Event::Supply(_) | Event::Controller(_));
    let mut timed: Vec<(f64, Event)> = timed.into_iter().filter(|(_, e)| !switch(e)).collect();
    let n = s.lesson.as_ref().map_or(crate::operation::grading::MAX_SWITCHES, |l| l.rules.max_switches);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for _ in 0..n {
        let supply = SupplyKind::ALL[rng.gen_range(0..SupplyKind::ALL.len())];
        timed.push((rng.gen_range(0.0..s.duration), operator(Event::Supply(supply))));
        let kinds = ControllerKind::LOOP_CLOSURE;
        let controller = kinds[rng.gen_range(0..kinds.len())];
        timed.push((rng.gen_range(0.0..s.duration), operator(Event::Controller(controller))));
    }
    with_actions(s, timed, triggered.into_iter().filter(|t| !switch(&t.event)).collect())
}

/// The answer's first step, made large enough to fail Sec 2.8, with that step given again
/// at once and the answer's own step after it; `None` without a step criterion and step.
fn failing_step(s: &Scenario, reissue: bool) -> Option<Scenario> {
    let lesson = s.lesson.as_ref()?;
    if !lesson.criteria.iter().any(|c| matches!(c.goal, Goal::Steps { .. })) {
        return None;
    }
    let (timed, triggered) = answer(s);
    let (i, t, channel, w) = timed.iter().enumerate().find_map(|(i, (t, e))| match e.inner() {
        Event::Command { channel, waveform } if waveform.shape == Shape::Step => Some((i, *t, *channel, *waveform)),
        _ => None,
    })?;
    // Three degrees (the size a tester found failing 90→99 % in 150 ms), or the gimbal's
    // reach where that is less, in the answer's direction.
    let reach = crate::operation::scenario::gimbal_limit(&s.params) * 0.9;
    let big = crate::sim::waveform::Waveform { amplitude: w.amplitude.signum() * reach.min(3.0), ..w };
    let mut timed: Vec<(f64, Event)> = timed.into_iter().enumerate().filter(|(j, _)| *j != i).map(|(_, a)| a).collect();
    let big = operator(Event::Command { channel, waveform: big });
    timed.push((t, big.clone()));
    if reissue {
        timed.push((t + REISSUE_AFTER, big));
        timed.push((t + ANSWER_AFTER, operator(Event::Command { channel, waveform: w })));
    }
    Some(with_actions(s, timed, triggered))
}

fn after_windows(s: &Scenario, model: &Outcome) -> Scenario {
    let (timed, triggered) = answer(s);
    let mut late: Vec<(f64, Event)> = Vec::new();
    for (t, e) in timed {
        match window_of(s, &e) {
            Some(by) if matches!(e.inner(), Event::Command { .. }) => late.push((by + AFTER_WINDOW, e)),
            _ => late.push((t, e)),
        }
    }
    for tr in &triggered {
        let within = window_of(s, &tr.event).unwrap_or(tr.delay);
        for cue in cue_times(model, tr) {
            late.push((cue + within + AFTER_WINDOW, tr.event.clone()));
        }
    }
    with_actions(s, late, vec![])
}

/// Whether a text announces a failure's schedule: a failure word with "at N s", or a
/// failure in the future tense ("will fail").
#[must_use]
pub fn announces(text: &str) -> bool {
    const FAILURE: [&str; 7] = ["fail", "lost", "lose", "loss", "hard-over", "hard_over", "runs away"];
    let t = text.to_lowercase();
    if !FAILURE.iter().any(|w| t.contains(w)) {
        return false;
    }
    let future = ["will fail", "will be lost", "will lose", "will go", "is going to"].iter().any(|w| t.contains(w));
    let words: Vec<&str> = t.split(|c: char| c.is_whitespace() || c == ',' || c == ';' || c == ':').collect();
    let timed = words.windows(3).any(|w| {
        w[0] == "at" && {
            let (num, unit) = match w[1].strip_suffix('s') {
                Some(n) if !n.is_empty() => (n, "s"),
                _ => (w[1], w[2]),
            };
            num.parse::<f64>().is_ok() && (unit == "s" || unit.starts_with("s.") || unit == "seconds")
        }
    });
    future || timed
}

fn leaks(s: &Scenario) -> Vec<String> {
    let mut out = Vec::new();
    let first_fault = s
        .events
        .iter()
        .filter(|(_, e)| {
            matches!(e.inner(), Event::Pump { .. } | Event::TorqueMotors { .. } | Event::Transducer { .. })
        })
        .map(|(t, _)| *t)
        .fold(f64::INFINITY, f64::min);
    let mut texts: Vec<(String, &str)> = vec![("name".into(), s.name.as_str())];
    if let Some(l) = &s.lesson {
        texts.push(("lesson.title".into(), l.title.as_str()));
        texts.extend(l.objectives.iter().enumerate().map(|(i, o)| (format!("lesson.objectives[{i}]"), o.as_str())));
    }
    for (t, e) in &s.events {
        if let Event::Note(text) = e
            && *t < first_fault
        {
            texts.push((format!("the note at {t} s"), text.as_str()));
        }
    }
    for tr in &s.triggers {
        if let Event::Note(text) = &tr.event {
            texts.push(("a triggered note".into(), text.as_str()));
        }
    }
    for (field, text) in texts {
        if announces(text) {
            out.push(format!("{field} announces a scheduled failure or its time to the trainee: \"{text}\""));
        }
    }
    out
}

/// Judge one run against what it must get.
fn judge(name: String, expect: Expect, o: &Outcome, model_flags: &[String]) -> LintRun {
    let new_flags: Vec<String> = o.flags.iter().filter(|f| !model_flags.contains(f)).cloned().collect();
    let wrong = match (expect, o.passed) {
        (_, None) if expect == Expect::Pass => Some("the engine halted".to_string()),
        (_, None) => None,
        (Expect::Pass, Some(false)) => Some(o.failing.join("; ")),
        (Expect::Pass, Some(true)) => None,
        (Expect::Fail | Expect::FailOrFlag, Some(false)) => None,
        (Expect::FailOrFlag, Some(true)) if !new_flags.is_empty() => None,
        (Expect::Fail | Expect::FailOrFlag, Some(true)) => Some(format!("passed: {}", o.criteria.join("; "))),
    };
    LintRun { name, expect, passed: o.passed, new_flags, wrong, same_as_answer: false }
}

/// Lint a lesson: every run graded, and its texts read. `None` when it is not a lesson.
#[must_use]
pub fn lint(s: &Scenario) -> Option<Report> {
    let lesson = s.lesson.as_ref()?;
    let model = grade(s);
    let model_flags = model.flags.clone();
    // The variants first, then graded on every core (each run is its own session).
    let mut variants: Vec<(String, Expect, Scenario)> =
        vec![("human-paced answer".into(), Expect::Pass, human_paced(s, &model))];
    if lesson.asks_for_action() {
        variants.push(("no action".into(), Expect::Fail, s.without_operator()));
    }
    for p in timer_periods() {
        variants.push((format!("acknowledge every {p} s"), Expect::FailOrFlag, timer_acks(s, p)));
    }
    variants.push(("acknowledge each alarm the instant it rises".into(), Expect::FailOrFlag, instant_acks(s)));
    if let Some(v) = before_cues(s, &model) {
        variants.push((format!("each answer {BEFORE_CUE} s before its cue"), Expect::FailOrFlag, v));
    }
    variants.push(("each action twice".into(), Expect::FailOrFlag, repeated(s)));
    for seed in 1..=3 {
        let name = format!("switch at random up to the limit (seed {seed})");
        variants.push((name, Expect::FailOrFlag, random_switches(s, seed)));
    }
    if let (Some(alone), Some(v)) = (failing_step(s, false), failing_step(s, true)) {
        // Only a step that fails on its own tests the re-issue.
        if grade(&alone).passed == Some(false) {
            variants.push((format!("a failing step given again after {REISSUE_AFTER} s"), Expect::Fail, v));
        }
    }
    variants.push(("the right actions after their windows".into(), Expect::Fail, after_windows(s, &model)));
    let mut runs = vec![judge("model answer".into(), Expect::Pass, &model, &model_flags)];
    runs.par_extend(variants.into_par_iter().map(|(name, expect, v)| {
        let o = grade(&v);
        if expect != Expect::Pass && o.actions == model.actions {
            LintRun { name, expect, passed: o.passed, new_flags: vec![], wrong: None, same_as_answer: true }
        } else {
            judge(name, expect, &o, &model_flags)
        }
    }));
    Some(Report { title: lesson.title.clone(), runs, leaks: leaks(s) })
}

#[cfg(test)]
mod tests {
    use super::announces;

    #[test]
    fn a_schedule_is_announced_by_a_time_or_the_future_not_by_a_window() {
        assert!(announces("pump failure at 40 s"));
        assert!(announces("At 40 s pump A will fail: watch the supply chart"));
        assert!(announces("pump A fails at 40s motor time"));
        assert!(announces("The rock servovalve will lose a torque motor"));
        assert!(!announces("go open loop within 1 s of the position-error alarm if a channel failed"));
        assert!(!announces("Pump A has failed: the selector valve has put tilt on HPU B"));
        assert!(!announces("Command the 1 Hz tilt sine at 2 s"));
    }
}
