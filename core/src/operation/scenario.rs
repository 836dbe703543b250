//! Scenario files (telemetry.md, "Scenario files"): a configuration, initial conditions, a
//! duration, the logging interval and a time-ordered list of events.
//!
//! ```toml
//! name = "pitch step"
//! params = "flight"            # an embedded configuration, or a path relative to this file
//! controller = "proportional"  # or "open_loop"
//! supply = "hpu"               # optional: the configuration's supply otherwise
//! duration = 2.0               # s
//! dt = 2e-4                    # optional, s (the default)
//! scheme = "rk4-foh"           # optional: the default; "rk4" (with dt = 5e-5: the thesis'
//!                              # engine), "heun", "heun-foh" (docs/accuracy.md)
//! log_interval = 1e-3          # optional, s
//! set = ["params.supply.hpu.flow=300"]  # optional: the configuration's fields changed
//!                              # (as `--set`; a saved run opened with `--set params.…` has it)
//!
//! [initial]                    # optional
//! tilt = 0.0                   # deg
//! rock = 0.0
//!
//! [[events]]
//! t = 0.1
//! action = "command"           # command, torque_motors, pump, controller, supply, motor_time,
//!                              # transducer (axis, transducer = position|pressure, value = channel 1-3,
//!                              # fault = fail_zero|hard_over|stuck|none)
//! channel = "pitch"            # pitch, yaw, tilt, rock (deg); tilt_current, rock_current (mA)
//! shape = "step"               # hold, step, sine, square, pulse
//! amplitude = 1.0
//!
//! [[events]]                   # a trigger: `when` instead of `t`
//! when = { signal = "tilt_ps_psi", below = 2500.0 }   # any telemetry column, above or below
//! # when = { alarm = "supply_low" }        # an alarm rises (or "any"); on = "acknowledged"
//! # when = { operator = "supply" }         # supply, controller, acknowledge, command
//! delay = 0.5                  # optional, s from the condition to the event
//! repeat = "once"              # or "every"
//! after = 10.0                 # optional: not before this time, s
//! action = "pump"
//! pump = "b"
//! failed = true
//!
//! [[events]]                   # a failure at a time drawn in a range: `t_range` instead of `t`
//! t_range = [4.0, 7.0]         # s; drawn uniformly, to the millisecond, from the seed
//! action = "torque_motors"     # pump, torque_motors or transducer
//! axis = "rock"
//! working = 2
//! ```
//!
//! `seed = 7` (top level) fixes the draw; without it a console draws a new seed each run
//! (`--seed` chooses one) and `tvc run` uses 0. A saved run writes its seed and the times
//! drawn, so it replays exactly.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::control::sensing::{SensorFault, Transducer};
use crate::diag::overrides::Override;
use crate::diag::{FieldError, FileError, from_toml, in_range, short};
use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::model::axes::Axis;
use crate::operation::authority::Privilege;
use crate::operation::grading::{Criterion, Early, GradedAttempt, Grader, RawGoal, Rules};
use crate::params::Params;
use crate::sim::alarms::AlarmKind;
use crate::sim::engine::{DEFAULT_DT, DEFAULT_LOG_INTERVAL, DEFAULT_RING, Engine, EngineConfig};
use crate::sim::event::{Channel, Event};
use crate::sim::scheme::Scheme;
use crate::sim::telemetry::{COLUMNS, column};
use crate::sim::trigger::{Condition, OperatorAction, Repeat, Trigger};
use crate::sim::waveform::{Shape, Waveform};

pub(crate) use crate::sim::command_rule::{MAX_DURATION, check_command, gimbal_limit, other_peaks};

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: String,
    params: String,
    controller: ControllerKind,
    #[serde(skip_serializing_if = "Option::is_none")]
    supply: Option<SupplyKind>,
    duration: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    dt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    scheme: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    log_interval: Option<f64>,
    #[serde(default)]
    tilt_only: bool,
    // The configuration's fields this scenario changes, as `--set` writes them.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    set: Vec<String>,
    // The seed a lesson's randomised failure times were drawn with (written with a saved
    // run; its events carry the times drawn, so a replay is exact whatever the seed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seed: Option<u64>,
    #[serde(default)]
    initial: RawInitial,
    #[serde(default)]
    events: Vec<RawEvent>,
    // A saved lesson run keeps its lesson, so that it can be graded again and reviewed.
    #[serde(skip_serializing_if = "Option::is_none")]
    lesson: Option<RawLesson>,
    // A saved lesson run keeps every attempt a rewind, restore or reset cut short, with the
    // events it ran, so that a replay grades the attempt the lesson grades.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    attempts: Vec<RawAttempt>,
}

/// An attempt cut short, as a saved run writes it.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawAttempt {
    number: u32,
    from: f64,
    to: f64,
    ended_by: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wall_s: Option<f64>,
    #[serde(default)]
    resumed_from: f64,
    passed: bool,
    #[serde(default)]
    events: Vec<RawEvent>,
}

/// An attempt a rewind, restore or reset cut short, from a saved run: the run it was, to
/// be graded again to where it was cut.
#[derive(Debug, Clone)]
pub struct SavedAttempt {
    /// 1 for the first.
    pub number: u32,
    /// Simulated time it started from and was cut at, s.
    pub from: f64,
    /// Simulated time it was cut at, s.
    pub to: f64,
    /// What ended it, with its author and when.
    pub ended_by: String,
    /// The wall clock when it was cut, s since the epoch (where the face gave a clock).
    pub wall: Option<f64>,
    /// Whether it had passed when it was cut, as the live session judged it.
    pub passed_live: bool,
    /// Where the next attempt started from, s.
    pub resumed_from: f64,
    /// Its run from the start: the events it applied (its lesson, no triggers).
    pub scenario: Box<Scenario>,
}

#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLesson {
    title: String,
    #[serde(default)]
    objectives: Vec<String>,
    #[serde(default)]
    criteria: Vec<RawGoal>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    trainee_may: Vec<String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    instructor_notes: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    early: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    max_switches: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    graded_attempt: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    #[serde(default)]
    tilt: f64,
    #[serde(default)]
    rock: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
enum Action {
    #[default]
    Command,
    TorqueMotors,
    Pump,
    Controller,
    Supply,
    MotorTime,
    Transducer,
    Note,
    Acknowledge,
}

/// A trigger's condition as written: exactly one of `signal` (with `above` or `below`),
/// `alarm` (with `on = "raised"` or `"acknowledged"`), or `operator`.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawWhen {
    #[serde(skip_serializing_if = "Option::is_none")]
    signal: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    above: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    below: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    alarm: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    on: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    operator: Option<String>,
}

#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    #[serde(skip_serializing_if = "Option::is_none")]
    t: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    t_range: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    when: Option<RawWhen>,
    #[serde(skip_serializing_if = "Option::is_none")]
    delay: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    repeat: Option<Repeat>,
    #[serde(skip_serializing_if = "Option::is_none")]
    after: Option<f64>,
    action: Action,
    #[serde(skip_serializing_if = "Option::is_none")]
    channel: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    shape: Option<Shape>,
    #[serde(skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    frequency: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    offset: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    width: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    axis: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    working: Option<u8>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pump: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    failed: Option<bool>,
    #[serde(skip_serializing_if = "Option::is_none")]
    controller: Option<ControllerKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    supply: Option<SupplyKind>,
    #[serde(skip_serializing_if = "Option::is_none")]
    value: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    transducer: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fault: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    text: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    by: Option<String>,
}

/// What a lesson is for: its title and objectives, shown by the consoles, and the criteria
/// it is graded on ([`crate::operation::grading`]). Cues to the trainee are note events
/// (`action = "note"`), at a time or on a trigger; the model answer is the events marked
/// `by = "operator"`; the failure schedule and the instructor's notes are never shown to
/// the trainee.
#[derive(Debug, Clone, PartialEq)]
pub struct Lesson {
    /// Title.
    pub title: String,
    /// What the trainee is to learn or show: the task, not the failure schedule.
    pub objectives: Vec<String>,
    /// What the trainee must achieve.
    pub criteria: Vec<Criterion>,
    /// How it is graded beyond the criteria.
    pub rules: Rules,
    /// The instructor's privileges this lesson lends the trainee (a practice lesson may
    /// allow `freeze`, say).
    pub trainee_may: Vec<Privilege>,
    /// For the instructor's eyes only: the failure schedule, what to watch for.
    pub instructor_notes: Vec<String>,
    /// As written, for a saved run to carry.
    raw: RawLesson,
}

impl Lesson {
    /// Whether a criterion asks the trainee to act (so that a run without the operator's
    /// actions must fail).
    #[must_use]
    pub fn asks_for_action(&self) -> bool {
        self.criteria.iter().any(|c| c.goal.asks_for_action())
    }

    /// A grader for its criteria under its rules (none when it has no criteria).
    #[must_use]
    pub fn grader(&self) -> Option<Grader> {
        (!self.criteria.is_empty()).then(|| Grader::new(&self.criteria, self.rules))
    }

    /// Whether the trainee may use this privilege in this lesson.
    #[must_use]
    pub fn allows(&self, p: Privilege) -> bool {
        self.trainee_may.contains(&p)
    }

    /// The lesson as a trainee may hold it: without the instructor's notes (what a
    /// trainee's seat saves carries no more than its board shows).
    #[must_use]
    pub fn for_trainee(&self) -> Self {
        let mut l = self.clone();
        l.instructor_notes.clear();
        l.raw.instructor_notes.clear();
        l
    }

    /// A lesson from its file form; errors name `lesson.…` fields.
    fn from_raw(l: RawLesson) -> Result<Self, FieldError> {
        let raw = l.clone();
        let mut criteria = Vec::with_capacity(l.criteria.len());
        for (i, c) in l.criteria.into_iter().enumerate() {
            criteria.push(c.validate(&|name: &str| format!("lesson.criteria[{i}].{name}"))?);
        }
        let mut trainee_may = Vec::new();
        for (i, name) in l.trainee_may.iter().enumerate() {
            let p = Privilege::from_name(name).ok_or_else(|| {
                let all: Vec<&str> = Privilege::ALL.iter().map(|p| p.name()).collect();
                FieldError::new(format!("lesson.trainee_may[{i}]"), format!("unknown `{name}`: {}", all.join(", ")))
            })?;
            trainee_may.push(p);
        }
        let mut rules = Rules::default();
        match l.early.as_deref() {
            None | Some("fail") => {}
            Some("allow") => rules.early = Early::Allow,
            Some(o) => return Err(FieldError::new("lesson.early", format!("`{o}`: fail or allow"))),
        }
        if let Some(n) = l.max_switches {
            if n > 1000 {
                return Err(FieldError::new("lesson.max_switches", format!("{n} is outside [0, 1000]")));
            }
            rules.max_switches = n;
        }
        match l.graded_attempt.as_deref() {
            None | Some("first") => {}
            Some("last") => rules.graded = GradedAttempt::Last,
            Some(o) => return Err(FieldError::new("lesson.graded_attempt", format!("`{o}`: first or last"))),
        }
        Ok(Self {
            title: l.title,
            objectives: l.objectives,
            criteria,
            rules,
            trainee_may,
            instructor_notes: l.instructor_notes,
            raw,
        })
    }
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Parameters.
    pub params: Params,
    /// Controller at start.
    pub controller: ControllerKind,
    /// Supply at start.
    pub supply: Option<SupplyKind>,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// Integration scheme.
    pub scheme: Scheme,
    /// Logging interval, s.
    pub log_interval: f64,
    /// Integrate tilt only.
    pub tilt_only: bool,
    /// Initial tilt/rock angles, deg.
    pub initial: [f64; 2],
    /// Events with their times, in file order.
    pub events: Vec<(f64, Event)>,
    /// Events that wait for a condition, in file order.
    pub triggers: Vec<Trigger>,
    /// The lesson this scenario teaches, if it is one.
    pub lesson: Option<Lesson>,
    /// The configuration as named: an embedded name, or the parameter file's path.
    pub params_source: String,
    /// The seed its randomised failure times were drawn with, when one was given.
    pub seed: Option<u64>,
    /// The events whose time is drawn: (index in `events`, earliest, latest), s.
    ranges: Vec<(usize, f64, f64)>,
    /// A saved lesson run's attempts cut short before its last, oldest first.
    pub attempts: Vec<SavedAttempt>,
}

/// A condition from its fields; errors name the field (`name` maps a key to its path).
fn parse_condition(w: &RawWhen, name: &dyn Fn(&str) -> String) -> Result<Condition, FieldError> {
    let kinds = [w.signal.is_some(), w.alarm.is_some(), w.operator.is_some()];
    if kinds.iter().filter(|k| **k).count() != 1 {
        return Err(FieldError::new(
            name("signal"),
            "a condition names exactly one of `signal` (with `above` or `below`), `alarm` or `operator`",
        ));
    }
    if let Some(sig) = &w.signal {
        let col = column(sig).ok_or_else(|| {
            FieldError::new(
                name("signal"),
                format!("unknown signal `{sig}`: a telemetry column ({} …)", COLUMNS[1..6].join(", ")),
            )
        })?;
        let finite =
            |key: &str, v: f64| crate::sim::trigger::check_threshold(v).map_err(|m| FieldError::new(name(key), m));
        return match (w.above, w.below) {
            (Some(v), None) => Ok(Condition::Above { column: col, value: finite("above", v)? }),
            (None, Some(v)) => Ok(Condition::Below { column: col, value: finite("below", v)? }),
            _ => Err(FieldError::new(name("above"), "a signal condition has exactly one of `above` or `below`")),
        };
    }
    for (key, set) in [("above", w.above.is_some()), ("below", w.below.is_some())] {
        if set {
            return Err(FieldError::new(name(key), "only a signal condition has it"));
        }
    }
    if let Some(alarm) = &w.alarm {
        let filter = match alarm.as_str() {
            "any" => None,
            a if AlarmKind::NAMES.contains(&a) => Some(a.to_string()),
            a => {
                return Err(FieldError::new(
                    name("alarm"),
                    format!("unknown alarm `{a}`: any, {}", AlarmKind::NAMES.join(", ")),
                ));
            }
        };
        return match w.on.as_deref() {
            None | Some("raised") => Ok(Condition::AlarmRaised(filter)),
            Some("acknowledged") if filter.is_none() => Ok(Condition::AlarmAcknowledged),
            Some("acknowledged") => {
                Err(FieldError::new(name("alarm"), "acknowledging takes every alarm at once: use alarm = \"any\""))
            }
            Some(o) => Err(FieldError::new(name("on"), format!("`{o}`: raised or acknowledged"))),
        };
    }
    if w.on.is_some() {
        return Err(FieldError::new(name("on"), "only an alarm condition has it"));
    }
    let op = w.operator.as_deref().unwrap_or_default();
    let action = OperatorAction::from_name(op).ok_or_else(|| {
        let all: Vec<&str> = OperatorAction::ALL.iter().map(|a| a.name()).collect();
        FieldError::new(name("operator"), format!("unknown operator action `{op}`: {}", all.join(", ")))
    })?;
    Ok(Condition::Operator(action))
}

/// Largest step the scheme study supports for a controller and scheme, s (docs/accuracy.md,
/// "Schemes"): every shipped scenario within 0.005° of RK4 at 5 µs with that controller.
///
/// - RK4 with the first-order hold: 200 µs for every controller (worst 3.5e-3°).
/// - RK4 with the held current: 100 µs for the loop closure units and open loop (worst
///   2.0e-3°); the proportional smoke-test loop 50 µs, where three lessons already pass the
///   bar (8.1e-3° at worst): its high gain makes it the most sensitive to the held current.
/// - Heun: 50 µs (the study measured no larger step with every case within the bar).
#[must_use]
pub fn max_supported_dt(kind: ControllerKind, scheme: Scheme) -> f64 {
    match (scheme, kind) {
        (Scheme::Rk4Foh, _) => 200e-6,
        (Scheme::Rk4, ControllerKind::Proportional) | (Scheme::Heun | Scheme::HeunFoh, _) => 50e-6,
        (Scheme::Rk4, _) => 100e-6,
    }
}

/// The timing rules every way in shares (a scenario file, `tvc run --duration/--dt`): the
/// duration from one step to a day, the step within what the accuracy study supports for
/// every controller the run uses, the logging interval a whole number of steps.
///
/// # Errors
/// The field that breaks a rule (`log_interval` only when it was given: otherwise `dt`).
pub fn check_timing(
    duration: f64,
    dt: f64,
    scheme: Scheme,
    log_interval: f64,
    log_given: bool,
    controllers: &[ControllerKind],
    flp_sample_time: f64,
) -> Result<(), FieldError> {
    let (max_dt, strictest) = controllers
        .iter()
        .map(|k| (max_supported_dt(*k, scheme), *k))
        .fold((1e-2, ControllerKind::OpenLoop), |a, b| if b.0 < a.0 { b } else { a });
    if !(dt.is_finite() && (1e-7..=max_dt).contains(&dt)) {
        return Err(FieldError::new(
            "dt",
            format!(
                "{} s is outside [1e-7, {}] s: the accuracy study supports steps up to {} s with the {} controller (docs/accuracy.md)",
                short(dt),
                short(max_dt),
                short(max_dt),
                strictest.name()
            ),
        ));
    }
    if !(duration.is_finite() && duration >= dt && duration <= MAX_DURATION) {
        return Err(FieldError::new(
            "duration",
            format!("{} s is outside [{} s (one step), {} s]", short(duration), short(dt), short(MAX_DURATION)),
        ));
    }
    // The feedback-linearized controller samples at a fixed period: a step that does not
    // divide it would make it a controller sampled at another period (redesigned there).
    if controllers.contains(&ControllerKind::FeedbackLinearized) {
        let per_sample = flp_sample_time / dt;
        if (per_sample - per_sample.round()).abs() > 1e-6 {
            return Err(FieldError::new(
                "dt",
                format!(
                    "{} s does not divide the feedback-linearized controller's {} s sampling period",
                    short(dt),
                    short(flp_sample_time)
                ),
            ));
        }
    }
    let field = if log_given { "log_interval" } else { "dt" };
    if !(log_interval.is_finite() && log_interval >= dt && log_interval <= 10.0) {
        return Err(FieldError::new(
            field,
            format!("logging interval {} s is outside [dt = {} s, 10 s]", short(log_interval), short(dt)),
        ));
    }
    let steps = log_interval / dt;
    if (steps - steps.round()).abs() > 1e-6 * steps {
        return Err(FieldError::new(
            field,
            format!(
                "the logging interval {} s{} is not a whole number of steps of {} s",
                short(log_interval),
                if log_given { "" } else { " (the default)" },
                short(dt)
            ),
        ));
    }
    Ok(())
}

/// What a scenario's triggers can never do, refused at load (`index`: each trigger's
/// `events[i]`): set each other off with no delay in a circle (they would fire for ever at
/// one instant), or command a servovalve current where nothing ever switches to open loop.
/// What depends on the moment (the gimbal limit with the commands then in force) is checked
/// when the trigger fires, with the same rule as a timed command.
fn check_triggers(
    triggers: &[Trigger],
    index: &[usize],
    controller: ControllerKind,
    events: &[(f64, Event)],
) -> Result<(), FieldError> {
    if let Some(circle) = crate::sim::trigger::zero_delay_cycle(triggers) {
        let names: Vec<String> = circle.iter().map(|&k| format!("events[{}]", index[k])).collect();
        let what = if circle.len() == 1 {
            format!("{} sets off its own condition", names[0])
        } else {
            format!("{} set each other off", names.join(" → "))
        };
        return Err(FieldError::new(
            format!("events[{}].when", index[circle[0]]),
            format!(
                "{what} with no delay, every time: it would fire for ever at one instant (give a delay, or repeat once)"
            ),
        ));
    }
    let open_loop = controller == ControllerKind::OpenLoop
        || events
            .iter()
            .map(|(_, e)| e)
            .chain(triggers.iter().map(|t| &t.event))
            .any(|e| matches!(e.inner(), Event::Controller(ControllerKind::OpenLoop)));
    for (k, t) in triggers.iter().enumerate() {
        if let Event::Command { channel, .. } = t.event.inner()
            && channel.unit() == "mA"
            && !open_loop
        {
            return Err(FieldError::new(
                format!("events[{}].channel", index[k]),
                format!(
                    "{} is a servovalve current, for open loop only, and nothing in this scenario switches to open loop",
                    channel.name()
                ),
            ));
        }
    }
    Ok(())
}

/// What a lesson asks that its own file makes impossible, refused at load: an empty title,
/// a command criterion whose amplitude the gimbal cannot reach, whose deadline or hold
/// falls after the lesson's end, or a frequency on a shape that has none; a trigger whose
/// delay alone takes it past the end (it can never fire within the lesson).
fn lesson_can_be_met(
    lesson: &Lesson,
    duration: f64,
    gimbal: f64,
    triggers: &[Trigger],
    index: &[usize],
) -> Result<(), FieldError> {
    use crate::diag::Num;
    use crate::operation::grading::Goal;
    if lesson.title.trim().is_empty() {
        return Err(FieldError::new("lesson.title", "a lesson has a title (what the trainee is briefed on)"));
    }
    let end = |field: String, what: &str, v: f64| {
        FieldError::new(
            field,
            format!("{what} {} s goes past the lesson's end at {} s: it can never be met", Num(v), Num(duration)),
        )
    };
    for (i, c) in lesson.criteria.iter().enumerate() {
        let f = |name: &str| format!("lesson.criteria[{i}].{name}");
        if let Goal::Command { shape, amplitude, frequency, by, hold_for, .. } = &c.goal {
            if let Some(a) = amplitude
                && *a > gimbal
            {
                return Err(FieldError::new(
                    f("amplitude"),
                    format!("{}° is beyond the gimbal limit of {}°: no command can match it", Num(*a), Num(gimbal)),
                ));
            }
            if frequency.is_some() && !matches!(shape, Shape::Sine | Shape::Square) {
                return Err(FieldError::new(
                    f("frequency"),
                    format!("a {} has no frequency: only a sine or a square does", shape.name()),
                ));
            }
            if *by > duration {
                return Err(end(f("by"), "the deadline", *by));
            }
            if *hold_for > duration {
                return Err(end(f("hold_for"), "a hold of", *hold_for));
            }
        }
    }
    for (k, t) in triggers.iter().enumerate() {
        if t.delay > duration {
            return Err(FieldError::new(
                format!("events[{}].delay", index[k]),
                format!(
                    "{} s after its condition is past the lesson's end at {} s: it can never fire in the lesson",
                    Num(t.delay),
                    Num(duration)
                ),
            ));
        }
    }
    Ok(())
}

impl Scenario {
    /// Load and validate a scenario file.
    ///
    /// # Errors
    /// The file cannot be read; its TOML, a field or the parameter file it names is wrong.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        Self::from_toml_str(path, &crate::diag::read_file(path)?)
    }

    /// Parse and validate scenario text; `file` names it in errors and anchors relative paths.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_toml_str(file: &Path, text: &str) -> Result<Self, FileError> {
        Self::from_toml_str_with(file, text, &[])
    }

    /// Load a scenario file with `--set` overrides: the file checked as it is, then with the
    /// overrides written in (`params.…` ones into its configuration's), through the same
    /// rules; an error names the file, the field and the limit, and the overrides.
    ///
    /// # Errors
    /// As [`Scenario::load`], and an override that does not fit or breaks a rule.
    pub fn load_with(path: &Path, overrides: &[Override]) -> Result<Self, FileError> {
        let text = crate::diag::read_file(path)?;
        let as_written = Self::from_toml_str(path, &text)?;
        if overrides.is_empty() {
            return Ok(as_written);
        }
        let (params, own): (Vec<&Override>, Vec<&Override>) =
            overrides.iter().partition(|o| o.under("params").is_some());
        let own: Vec<Override> = own.into_iter().cloned().collect();
        let params: Vec<Override> = params.iter().filter_map(|o| o.under("params")).collect();
        let given = overrides.iter().map(ToString::to_string).collect::<Vec<_>>().join(" ");
        let text = crate::diag::overrides::apply_all(&text, &own).map_err(|(field, message)| FileError {
            file: path.to_path_buf(),
            line: None,
            field,
            message,
        })?;
        Self::from_toml_str_with(path, &text, &params).map_err(|e| {
            // The configuration's own errors already say which overrides were given.
            let message = if e.message.contains("(with --set ") {
                e.message
            } else {
                format!("{} (with --set {given})", e.message)
            };
            FileError { line: None, message, ..e }
        })
    }

    fn from_toml_str_with(file: &Path, text: &str, params: &[Override]) -> Result<Self, FileError> {
        let mut raw: RawScenario = from_toml(file, text)?;
        let raw_attempts = std::mem::take(&mut raw.attempts);
        let header = RawScenario { events: Vec::new(), ..raw.clone() };
        let mut s = Self::from_raw(file, text, raw, params)?;
        for (i, a) in raw_attempts.into_iter().enumerate() {
            // Each attempt is the run it was: the saved header with its own events, over the
            // lesson's duration (it is graded to where it was cut, not ended).
            let run = RawScenario { events: a.events, ..header.clone() };
            let text = toml::to_string(&run).map_err(|e| FileError {
                file: file.to_path_buf(),
                line: None,
                field: format!("attempts[{i}]"),
                message: e.to_string(),
            })?;
            let scenario = Self::from_toml_str(file, &text).map_err(|e| FileError {
                field: format!("attempts[{i}].{}", e.field),
                line: None,
                ..e
            })?;
            if !(a.from.is_finite() && a.to.is_finite() && a.from <= a.to && a.to <= s.duration) {
                return Err(FileError {
                    file: file.to_path_buf(),
                    line: None,
                    field: format!("attempts[{i}].to"),
                    message: format!("{}..{}: an attempt lies within the run, from before to", a.from, a.to),
                });
            }
            s.attempts.push(SavedAttempt {
                number: a.number,
                from: a.from,
                to: a.to,
                ended_by: a.ended_by,
                wall: a.wall_s,
                passed_live: a.passed,
                resumed_from: a.resumed_from,
                scenario: Box::new(scenario),
            });
        }
        Ok(s)
    }

    fn from_raw(file: &Path, text: &str, raw: RawScenario, overrides: &[Override]) -> Result<Self, FileError> {
        // The file's own `set` first, then the command line's: the later wins.
        let mut all = Vec::with_capacity(raw.set.len() + overrides.len());
        for (i, words) in raw.set.iter().enumerate() {
            let field = format!("set[{i}]");
            let o: Override = words.parse().map_err(|m: String| FieldError::new(&field, m).in_file(file, text))?;
            let of_params = o.under("params").ok_or_else(|| {
                FieldError::new(&field, format!("`{words}`: a scenario sets its configuration's fields, `params.…`"))
                    .in_file(file, text)
            })?;
            all.push(of_params);
        }
        all.extend_from_slice(overrides);
        let overrides = &all[..];
        let params = Params::resolve_with(&raw.params, file.parent(), overrides).map_err(|e| {
            // An error inside the parameter file names that file and its line (or, set by
            // an override, its field); one about the file itself (missing, unreadable, not a
            // file) names the scenario's field.
            if !raw.set.is_empty() && e.line.is_none() && !e.field.is_empty() {
                // The file's own `set` is among the causes: the error is the file's, at it.
                FieldError::new("set", format!("{}: {}", e.field, e.message)).in_file(file, text)
            } else if e.line.is_some() || (!overrides.is_empty() && !e.field.is_empty()) {
                e
            } else {
                FieldError::new("params", format!("{}: {}", e.file.display(), e.message)).in_file(file, text)
            }
        })?;
        let source = if crate::params::EMBEDDED.iter().any(|(n, _)| *n == raw.params) {
            raw.params.clone()
        } else {
            file.parent().map_or_else(|| raw.params.clone(), |d| d.join(&raw.params).display().to_string())
        };
        let mut s = Self::validate(raw, params).map_err(|e| e.in_file(file, text))?;
        s.params_source = source;
        Ok(s)
    }

    fn validate(raw: RawScenario, params: Params) -> Result<Self, FieldError> {
        let dt = raw.dt.unwrap_or(DEFAULT_DT);
        let scheme = match &raw.scheme {
            None => Scheme::default(),
            Some(name) => Scheme::from_name(name).ok_or_else(|| {
                let names: Vec<&str> = Scheme::ALL.iter().map(|s| s.name()).collect();
                FieldError::new("scheme", format!("unknown `{name}`: one of {}", names.join(", ")))
            })?,
        };
        let log_interval = raw.log_interval.unwrap_or(DEFAULT_LOG_INTERVAL);
        let mut controllers = vec![raw.controller];
        controllers.extend(raw.events.iter().filter_map(|e| e.controller));
        check_timing(
            raw.duration,
            dt,
            scheme,
            log_interval,
            raw.log_interval.is_some(),
            &controllers,
            params.flp.sample_time,
        )?;
        let duration = raw.duration;
        let gimbal = gimbal_limit(&params);
        in_range("initial.tilt", raw.initial.tilt.abs(), 0.0, gimbal)?;
        in_range("initial.rock", raw.initial.rock.abs(), 0.0, gimbal)?;
        let mut events = Vec::with_capacity(raw.events.len());
        let mut ranges: Vec<(usize, f64, f64)> = Vec::new();
        let mut event_index = Vec::with_capacity(raw.events.len());
        let mut triggers = Vec::new();
        let mut trigger_index = Vec::new();
        for (i, e) in raw.events.iter().enumerate() {
            match check_event(i, e, duration, &params)? {
                CheckedEvent::Timed { t, event, range } => {
                    if let Some((lo, hi)) = range {
                        ranges.push((events.len(), lo, hi));
                    }
                    events.push((t, event));
                    event_index.push(i);
                }
                CheckedEvent::Triggered(trigger) => {
                    triggers.push(trigger);
                    trigger_index.push(i);
                }
            }
        }
        check_triggers(&triggers, &trigger_index, raw.controller, &events)?;
        check_in_force(&events, &event_index, raw.controller, &params)?;
        let lesson = match raw.lesson {
            None => None,
            Some(l) => {
                let lesson = Lesson::from_raw(l)?;
                lesson_can_be_met(&lesson, duration, gimbal, &triggers, &trigger_index)?;
                Some(lesson)
            }
        };
        let mut s = Self {
            name: raw.name,
            description: raw.description,
            params,
            controller: raw.controller,
            supply: raw.supply,
            duration,
            dt,
            scheme,
            log_interval,
            tilt_only: raw.tilt_only,
            initial: [raw.initial.tilt, raw.initial.rock],
            events,
            triggers,
            lesson,
            params_source: String::new(),
            seed: raw.seed,
            ranges,
            attempts: Vec::new(),
        };
        s.draw_times(raw.seed.unwrap_or(0));
        Ok(s)
    }

    /// Whether some failure times are drawn at random (`t_range`).
    #[must_use]
    pub fn is_randomised(&self) -> bool {
        !self.ranges.is_empty()
    }

    /// The scenario with its randomised failure times drawn with `seed` (the same seed, the
    /// same times); the seed is kept, and a saved run writes it.
    #[must_use]
    pub fn with_seed(&self, seed: u64) -> Self {
        let mut s = self.clone();
        s.seed = Some(seed);
        s.draw_times(seed);
        s
    }

    /// Each `t_range` event's time, uniform over its range, drawn in file order, to the
    /// millisecond (a time on the step grid, as a log and a debrief show it).
    fn draw_times(&mut self, seed: u64) {
        use rand::{Rng as _, SeedableRng as _};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        for &(i, lo, hi) in &self.ranges {
            let t = if hi > lo { rng.gen_range(lo..hi) } else { lo };
            self.events[i].0 = ((t * 1e3).round() / 1e3).clamp(lo, hi);
        }
    }

    /// Every controller the run uses: the starting one and those its events switch to.
    #[must_use]
    pub fn controllers(&self) -> Vec<ControllerKind> {
        let mut kinds = vec![self.controller];
        let events = self.events.iter().map(|(_, e)| e).chain(self.triggers.iter().map(|t| &t.event));
        kinds.extend(events.filter_map(|e| match e.inner() {
            Event::Controller(k) => Some(*k),
            _ => None,
        }));
        kinds
    }

    /// The scenario with another duration or step (`tvc run --duration --dt`), under the
    /// same rules as the file's; the error names the option.
    ///
    /// # Errors
    /// The option that breaks one of the timing rules a scenario file is held to.
    pub fn with_timing(
        &self,
        duration: Option<f64>,
        dt: Option<f64>,
        scheme: Option<Scheme>,
    ) -> Result<Self, FieldError> {
        let mut s = self.clone();
        s.duration = duration.unwrap_or(s.duration);
        s.dt = dt.unwrap_or(s.dt);
        s.scheme = scheme.unwrap_or(s.scheme);
        let flp_sample = s.params.flp.sample_time;
        check_timing(s.duration, s.dt, s.scheme, s.log_interval, true, &s.controllers(), flp_sample).map_err(|e| {
            let option = match e.field.as_str() {
                "duration" => "--duration".to_string(),
                "dt" => "--dt".to_string(),
                _ => format!("--dt (against the scenario's log_interval = {} s)", short(s.log_interval)),
            };
            FieldError::new(option, e.message)
        })?;
        Ok(s)
    }

    /// The same scenario without the operator's events (the model answer left out): what a
    /// trainee who does nothing would see.
    #[must_use]
    pub fn without_operator(&self) -> Self {
        let mut s = self.clone();
        s.events.retain(|(_, e)| !e.by_operator());
        s.triggers.retain(|t| !t.event.by_operator());
        s
    }

    /// What a console opens for a trainee: a lesson without its model answer (the trainee
    /// is to act), any other scenario (a saved session, a test) as written.
    #[must_use]
    pub fn for_trainee(&self) -> Self {
        if self.lesson.is_some() { self.without_operator() } else { self.clone() }
    }

    /// Whether the scenario scripts any of the operator's actions (a model answer).
    #[must_use]
    pub fn has_operator_events(&self) -> bool {
        self.events.iter().any(|(_, e)| e.by_operator()) || self.triggers.iter().any(|t| t.event.by_operator())
    }

    /// The engine this scenario describes, with its events scheduled.
    #[must_use]
    pub fn engine(&self) -> Engine {
        self.engine_keeping(DEFAULT_RING)
    }

    /// [`Scenario::engine`] whose telemetry ring keeps the newest `rows` samples: a caller
    /// that takes the rows as they come (a script's run) needs only a slice's worth, and a
    /// smaller ring is memory never touched. The steps are the same.
    #[must_use]
    pub fn engine_keeping(&self, rows: usize) -> Engine {
        let config = EngineConfig {
            params: self.params.clone(),
            controller: self.controller,
            supply: self.supply,
            dt: self.dt,
            scheme: self.scheme,
            log_interval: self.log_interval,
            ring_capacity: rows,
            initial_angles: self.initial,
            tilt_only: self.tilt_only,
            design: None,
        };
        let mut engine = Engine::new(config);
        for (t, e) in &self.events {
            engine.schedule(*t, e.clone());
        }
        for trigger in &self.triggers {
            engine.arm(trigger.clone());
        }
        engine
    }
}

fn parse_axis(name: Option<&str>, field: &str) -> Result<Axis, FieldError> {
    let name = name.ok_or_else(|| FieldError::new(field, "required: tilt (A) or rock (B)"))?;
    Axis::from_name(name).ok_or_else(|| FieldError::new(field, format!("unknown `{name}`: tilt (A) or rock (B)")))
}

/// What a saved run writes beside the engine's events and state.
#[derive(Debug, Clone, Copy)]
pub struct SavedRun<'a> {
    /// The scenario's name.
    pub name: &'a str,
    /// The configuration as named (an embedded name or a parameter file's path).
    pub params: &'a str,
    /// Its duration, s.
    pub duration: f64,
    /// The lesson it ran, if any.
    pub lesson: Option<&'a Lesson>,
    /// The seed of its randomised failure times.
    pub seed: Option<u64>,
    /// Whether the writer may see the schedule (what is still armed is written then only).
    pub schedule: bool,
    /// The attempts a rewind, restore or reset cut short.
    pub attempts: &'a [crate::operation::attempt::Attempt],
}

/// The scenario file of a session so far: its configuration and start, every event it
/// applied at its time (with its author), the triggers still armed, and the lesson it ran,
/// if any (so that a trainee's saved run is graded again by `tvc replay`). Written through
/// serde with the types a scenario is read with, so that a saved session always loads, and
/// replays bit for bit. Without `schedule` (a trainee's seat) the triggers still armed are
/// left out but the operator's own: what is yet to come is the instructor's to know.
#[must_use]
pub fn write_toml(engine: &Engine, run: &SavedRun<'_>) -> String {
    let SavedRun { name, params, duration, lesson, seed, schedule, attempts } = *run;
    let [tilt, rock] = engine.initial_angles();
    let mut events: Vec<RawEvent> =
        engine.applied_events().iter().map(|(t, e)| RawEvent { t: Some(*t), ..raw_action(e) }).collect();
    // Triggers still armed. Those that fire every time start after the session's end: their
    // firings so far are among the events above, and a replay must not fire them twice.
    for tr in engine.triggers().iter().filter(|tr| !tr.spent() && (schedule || tr.event.by_operator())) {
        let when = match &tr.condition {
            Condition::Above { column, value } => {
                RawWhen { signal: Some(COLUMNS[*column].into()), above: Some(*value), ..RawWhen::default() }
            }
            Condition::Below { column, value } => {
                RawWhen { signal: Some(COLUMNS[*column].into()), below: Some(*value), ..RawWhen::default() }
            }
            Condition::AlarmRaised(k) => RawWhen {
                alarm: Some(k.clone().unwrap_or_else(|| "any".into())),
                on: Some("raised".into()),
                ..RawWhen::default()
            },
            Condition::AlarmAcknowledged => {
                RawWhen { alarm: Some("any".into()), on: Some("acknowledged".into()), ..RawWhen::default() }
            }
            Condition::Operator(a) => RawWhen { operator: Some(a.name().into()), ..RawWhen::default() },
        };
        let after = if tr.repeat == Repeat::Every { tr.after.max(duration) } else { tr.after };
        events.push(RawEvent {
            when: Some(when),
            delay: Some(tr.delay),
            repeat: Some(tr.repeat),
            after: Some(after),
            ..raw_action(&tr.event)
        });
    }
    let raw = RawScenario {
        name: name.to_string(),
        description: "recorded session".into(),
        params: params.to_string(),
        controller: engine.initial_controller(),
        supply: Some(engine.initial_supply()),
        duration,
        dt: Some(engine.dt()),
        scheme: Some(engine.scheme().name().to_string()),
        log_interval: Some(engine.log_interval()),
        tilt_only: engine.plant().active_axes == 1,
        set: engine.params().set.iter().map(|o| format!("params.{o}")).collect(),
        seed,
        initial: RawInitial { tilt, rock },
        events,
        lesson: lesson.map(|l| l.raw.clone()),
        attempts: attempts
            .iter()
            .map(|a| RawAttempt {
                number: a.number,
                from: a.from,
                to: a.to,
                ended_by: a.ended_by.clone(),
                wall_s: a.wall,
                resumed_from: a.resumed_from,
                passed: a.passed,
                events: a.events.iter().map(|(t, e)| RawEvent { t: Some(*t), ..raw_action(e) }).collect(),
            })
            .collect(),
    };
    toml::to_string(&raw).unwrap_or_else(|e| unreachable!("a scenario of finite numbers serializes: {e}"))
}

/// An event's `action` and its fields, as a scenario file has them.
fn raw_action(e: &Event) -> RawEvent {
    let base = RawEvent::default();
    match e {
        Event::Command { channel, waveform: w } => RawEvent {
            action: Action::Command,
            channel: Some(channel.name().into()),
            shape: Some(w.shape),
            amplitude: Some(w.amplitude),
            offset: Some(w.offset),
            start: Some(w.start),
            frequency: matches!(w.shape, Shape::Sine | Shape::Square).then_some(w.frequency),
            width: (w.shape == Shape::Pulse).then_some(w.width),
            ..base
        },
        Event::TorqueMotors { axis, working } => {
            RawEvent { action: Action::TorqueMotors, axis: Some(axis.name().into()), working: Some(*working), ..base }
        }
        // Pumps by their letters, as the console names them (A feeds tilt, B rock).
        Event::Pump { pump, failed } => RawEvent {
            action: Action::Pump,
            pump: Some(["a", "b"][pump.index()].into()),
            failed: Some(*failed),
            ..base
        },
        Event::Controller(k) => RawEvent { action: Action::Controller, controller: Some(*k), ..base },
        Event::Supply(k) => RawEvent { action: Action::Supply, supply: Some(*k), ..base },
        Event::MotorTime(tm) => RawEvent { action: Action::MotorTime, value: Some(*tm), ..base },
        Event::Note(text) => RawEvent { action: Action::Note, text: Some(text.clone()), ..base },
        Event::Acknowledge => RawEvent { action: Action::Acknowledge, ..base },
        Event::Operator(inner) => RawEvent { by: Some("operator".into()), ..raw_action(inner) },
        Event::Instructor(inner) => RawEvent { by: Some("instructor".into()), ..raw_action(inner) },
        Event::Transducer { axis, kind, channel, fault } => RawEvent {
            action: Action::Transducer,
            axis: Some(axis.name().into()),
            transducer: Some(kind.name().into()),
            value: Some(f64::from(*channel) + 1.0),
            fault: Some(fault.map_or("none", SensorFault::name).into()),
            ..base
        },
    }
}

/// One `[[events]]` entry, checked: an event at a time (with the range its time is drawn
/// from, if randomised) or a trigger waiting for its condition.
enum CheckedEvent {
    Timed { t: f64, event: Event, range: Option<(f64, f64)> },
    Triggered(Trigger),
}

/// The scenario's `events[i]` checked against its action's fields, the run's duration and
/// the parameters: its time or range, its author (`by`) and its condition.
fn check_event(i: usize, e: &RawEvent, duration: f64, params: &Params) -> Result<CheckedEvent, FieldError> {
    let f = |name: &str| format!("events[{i}].{name}");
    let allowed: &[&str] = match e.action {
        Action::Command => &["channel", "shape", "amplitude", "frequency", "offset", "width", "start"],
        Action::TorqueMotors => &["axis", "working"],
        Action::Pump => &["pump", "failed"],
        Action::Controller => &["controller"],
        Action::Supply => &["supply"],
        Action::MotorTime => &["value"],
        Action::Transducer => &["axis", "transducer", "value", "fault"],
        Action::Note => &["text"],
        Action::Acknowledge => &[],
    };
    let given = crate::diag::given!(e; channel, shape, amplitude, frequency, offset, width, start, axis, working,
        pump, failed, controller, supply, value, transducer, fault, text);
    if let Some(field) = crate::diag::first_not_allowed(&given, allowed) {
        return Err(FieldError::new(f(field), format!("an event of action {:?} has no `{field}`", e.action)));
    }
    let mut range = None;
    if let Some([lo, hi]) = e.t_range {
        if e.t.is_some() || e.when.is_some() {
            return Err(FieldError::new(
                f("t_range"),
                "an event has a time `t`, a range `t_range` or a condition `when`: one of them",
            ));
        }
        if !matches!(e.action, Action::Pump | Action::TorqueMotors | Action::Transducer) {
            return Err(FieldError::new(
                f("t_range"),
                "only a failure (pump, torque_motors, transducer) has a randomised time",
            ));
        }
        let within = |field: &str, v: f64| in_range(field, v, 0.0, duration);
        within(&f("t_range[0]"), lo)?;
        within(&f("t_range[1]"), hi)?;
        if hi < lo {
            return Err(FieldError::new(f("t_range"), format!("[{lo}, {hi}]: the earliest time first")));
        }
        range = Some((lo, hi));
    }
    let t = match (e.t.or(e.t_range.map(|r| r[0])), &e.when) {
        (Some(t), None) => in_range(f("t"), t, 0.0, duration)
            .map_err(|err| FieldError::new(err.field, format!("{}: events come within the duration", err.message)))?,
        (None, Some(_)) => 0.0,
        (Some(_), Some(_)) => {
            return Err(FieldError::new(f("when"), "an event has a time `t` or a condition `when`, not both"));
        }
        (None, None) => {
            return Err(FieldError::new(f("t"), "required: the event's time in s (or a condition `when` instead)"));
        }
    };
    if e.when.is_none() {
        for (name, set) in [("delay", e.delay.is_some()), ("repeat", e.repeat.is_some()), ("after", e.after.is_some())]
        {
            if set {
                return Err(FieldError::new(f(name), "only a triggered event (one with `when`) has it"));
            }
        }
    }
    let event = event_of(e, i, t, params)?;
    let event = match e.by.as_deref() {
        None => event,
        Some("instructor") => Event::Instructor(Box::new(event)),
        Some("operator") if OperatorAction::of(&event).is_some() => Event::Operator(Box::new(event)),
        Some("operator") => {
            return Err(FieldError::new(
                f("by"),
                "the operator commands, switches the supply or the controller, or acknowledges; faults, notes and motor time are the instructor's",
            ));
        }
        Some(o) => return Err(FieldError::new(f("by"), format!("`{o}`: operator or instructor"))),
    };
    Ok(match &e.when {
        None => CheckedEvent::Timed { t, event, range },
        Some(w) => {
            let condition = parse_condition(w, &|name: &str| f(&format!("when.{name}")))?;
            let delay = in_range(f("delay"), e.delay.unwrap_or(0.0), 0.0, crate::sim::trigger::MAX_DELAY)?;
            // A trigger may wait past the end: a saved session loaded and continued
            // still has it armed.
            let after = in_range(f("after"), e.after.unwrap_or(0.0), 0.0, MAX_DURATION)?;
            CheckedEvent::Triggered(Trigger::new(condition, event, delay, e.repeat.unwrap_or(Repeat::Once), after))
        }
    })
}

/// The event a scenario's `events[i]` names, each field checked (a command alone here: with
/// the commands and the controller in force later, in time order).
fn event_of(e: &RawEvent, i: usize, t: f64, params: &Params) -> Result<Event, FieldError> {
    let f = |name: &str| format!("events[{i}].{name}");
    let need = |name: &str, v: Option<f64>| {
        v.ok_or_else(|| FieldError::new(f(name), format!("required for action {:?}", e.action)))
    };
    let event = match e.action {
        Action::Command => {
            let name = e.channel.as_deref().ok_or_else(|| FieldError::new(f("channel"), "required for a command"))?;
            let channel = Channel::from_name(name).ok_or_else(|| {
                FieldError::new(
                    f("channel"),
                    format!("unknown channel `{name}` (pitch, yaw, tilt, rock, tilt_current, rock_current)"),
                )
            })?;
            let shape = e.shape.ok_or_else(|| FieldError::new(f("shape"), "required for a command"))?;
            let amplitude =
                if shape == Shape::Hold { e.amplitude.unwrap_or(0.0) } else { need("amplitude", e.amplitude)? };
            let frequency =
                if matches!(shape, Shape::Sine | Shape::Square) { need("frequency", e.frequency)? } else { 0.0 };
            let width = if shape == Shape::Pulse { need("width", e.width)? } else { 0.0 };
            let w = Waveform {
                shape,
                amplitude,
                frequency,
                start: e.start.unwrap_or(t),
                offset: e.offset.unwrap_or(0.0),
                width,
            };
            // Checked alone here; with the commands and controller in force below.
            check_command(params, ControllerKind::OpenLoop, channel, &w, e.amplitude.is_some(), [0.0; 2])
                .map_err(|err| FieldError::new(f(&err.field), err.message))?;
            Event::Command { channel, waveform: w }
        }
        Action::TorqueMotors => {
            let axis = parse_axis(e.axis.as_deref(), &f("axis"))?;
            let working =
                e.working.ok_or_else(|| FieldError::new(f("working"), "required: 0 to 3 working torque motors"))?;
            if working > 3 {
                return Err(FieldError::new(f("working"), format!("{working} torque motors: a servovalve has 3")));
            }
            Event::TorqueMotors { axis, working }
        }
        Action::Pump => Event::Pump {
            pump: parse_axis(e.pump.as_deref(), &f("pump"))?,
            failed: e.failed.ok_or_else(|| FieldError::new(f("failed"), "required: true to fail, false to restore"))?,
        },
        Action::Controller => {
            Event::Controller(e.controller.ok_or_else(|| FieldError::new(f("controller"), "required"))?)
        }
        Action::Supply => Event::Supply(e.supply.ok_or_else(|| FieldError::new(f("supply"), "required"))?),
        Action::Note => {
            let text = e.text.clone().ok_or_else(|| FieldError::new(f("text"), "required for a note"))?;
            if text.trim().is_empty() || text.len() > 2_000 {
                return Err(FieldError::new(f("text"), "a note has 1 to 2000 characters"));
            }
            Event::Note(text)
        }
        Action::Acknowledge => Event::Acknowledge,
        Action::MotorTime => Event::MotorTime(in_range(f("value"), need("value", e.value)?, 0.0, 1000.0)?),
        Action::Transducer => {
            let axis = parse_axis(e.axis.as_deref(), &f("axis"))?;
            let name = e
                .transducer
                .as_deref()
                .ok_or_else(|| FieldError::new(f("transducer"), "required: position or pressure"))?;
            let kind = Transducer::from_name(name)
                .ok_or_else(|| FieldError::new(f("transducer"), format!("unknown `{name}`: position or pressure")))?;
            let channel = e.value.ok_or_else(|| FieldError::new(f("value"), "required: the channel, 1 to 3"))?;
            if !(channel == 1.0 || channel == 2.0 || channel == 3.0) {
                return Err(FieldError::new(
                    f("value"),
                    format!("channel {channel}: a triplex has channels 1, 2 and 3"),
                ));
            }
            let fault = match e.fault.as_deref() {
                None | Some("none") => None,
                Some(n) => Some(SensorFault::from_name(n).ok_or_else(|| {
                    FieldError::new(f("fault"), format!("unknown `{n}`: fail_zero, hard_over, stuck or none"))
                })?),
            };
            Event::Transducer { axis, kind, channel: channel as u8 - 1, fault }
        }
    };
    Ok(event)
}

/// Every command checked in time order with the controller and the other channels' commands in
/// force when it comes (`event_index`: each event's place in the file, for the error).
fn check_in_force(
    events: &[(f64, Event)],
    event_index: &[usize],
    initial: ControllerKind,
    params: &Params,
) -> Result<(), FieldError> {
    // In time order, with the controller and the commands in force at each event.
    let mut order: Vec<usize> = (0..events.len()).collect();
    order.sort_by(|a, b| events[*a].0.total_cmp(&events[*b].0));
    let mut controller = initial;
    // The newest command on each channel: one look per event, so validation is linear
    // in the events however many there are.
    let mut in_force = [Waveform::hold(0.0); Channel::ALL.len()];
    for k in order {
        let (_, e) = &events[k];
        match e.inner() {
            Event::Controller(c) => controller = *c,
            Event::Command { channel, waveform } => {
                let others = other_peaks(params, *channel, |ch| in_force[ch as usize]);
                check_command(params, controller, *channel, waveform, false, others).map_err(|err| {
                    let i = event_index[k];
                    FieldError::new(format!("events[{i}].{}", err.field), err.message)
                })?;
                in_force[*channel as usize] = *waveform;
            }
            _ => {}
        }
    }
    Ok(())
}
