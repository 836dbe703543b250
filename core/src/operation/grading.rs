//! Lesson grading: what a trainee must achieve, judged live from the run as it happens.
//!
//! A lesson lists its criteria (`[[lesson.criteria]]`). The grader follows the engine from
//! outside: the events it applied (the trainee's are marked as the operator's), the alarms
//! it raised and the telemetry it logged, in time order. Each criterion is waiting, being
//! watched, passed, failed or not applicable (its stimulus never came), with the figure it
//! was judged on, so a console can show the state as the lesson runs and the debrief can say
//! why. The grader is plain data: a session keeps a copy with every snapshot, so a restore or
//! a rewind puts the grading back to the same instant as the simulation (and the session
//! keeps the attempt it cut short).
//!
//! Honest by construction:
//! - a criterion that was never judged is never a pass (`optional = true` marks one that may
//!   not apply);
//! - a response criterion judges every occurrence of its cue, and a response taken before
//!   the cue is "early", a fail with its time (the lesson's `early = "allow"` lets it be);
//! - only the trainee's own actions count: the instructor's, and the lesson's scripted
//!   events, are never the trainee's response;
//! - blind actions are flagged: an acknowledgement with nothing to acknowledge (a fail,
//!   but for a key pressed twice), an answer quicker than a person reacts to its cue (a
//!   fail: [`crate::operation::human::REACTION_FLOOR`]), a switch no cue asked for, the same
//!   command again at once, more switches of the supply or the controller than the lesson's
//!   `max_switches` (a fail); a flag that fails fails the lesson;
//! - every timed criterion measures from a cue the trainee perceives: a command criterion's
//!   `by` from the lesson's start (after the briefing, where no plant command runs), a
//!   response's `within` from its alarm or fault; an occurrence still open when the lesson
//!   ends fails (a lesson is timed so that a person's answer fits: the lint checks it);
//! - a step is judged on what it did: the same command again does not restart it, and a
//!   step cut short by the trainee's next command before it can be judged fails;
//! - a command criterion judges the commanded target and its timing, not the command's
//!   spelling: a hold at 1° (the arrow keys) is the 1° step, and the same command given again
//!   does not restart the clock.
//!
//! ```toml
//! [[lesson.criteria]]
//! kind = "respond"          # an alarm rises: acknowledge it (or take an action) in time
//! alarm = "pump_failed"     # an alarm name, or "any"
//! by = "acknowledge"        # acknowledge, supply, controller or command
//! within = 5.0              # s
//!
//! [[lesson.criteria]]
//! kind = "switch"           # after a failure, switch the supply or the controller in time
//! after = "pump"            # pump, torque_motors, transducer or fault (any of them)
//! to = "supply"             # supply or controller
//! target = "ghu"            # optional: the supply or controller to switch to
//! within = 3.0
//!
//! [[lesson.criteria]]
//! kind = "hold"             # keep |command − angle| inside ±limit
//! limit = 0.23              # deg (default: Sec 2.8's 0.23°)
//! during = "fault"          # while a fault is in force (default), or "always"
//! grace = 0.5               # s an excursion may last (default: the position-error alarm's)
//!
//! [[lesson.criteria]]
//! kind = "steps"            # Sec 2.8 on the trainee's own steps (steps and square edges)
//! min_steps = 1
//!
//! [[lesson.criteria]]
//! kind = "command"          # command this test point by a time, and keep it going
//! channel = "tilt"
//! shape = "sine"
//! amplitude = 1.0           # optional, matched within `tolerance` (a fraction, default 0.1)
//! frequency = 0.5           # optional, likewise
//! by = 2.0                  # s
//! hold_for = 8.0            # s the command must stay in force
//! ```

use std::fmt;

use serde::Deserialize;

use crate::diag::{FieldError, in_range};
use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::operation::human;
use crate::requirements::{Criterion as StepCriterion, StepResponse, check_step};
use crate::sim::alarms::{AlarmKind, POSITION_ERROR_LIMIT, POSITION_ERROR_TIME};
use crate::sim::engine::Engine;
use crate::sim::event::{Channel, Event};
use crate::sim::telemetry::Sample;
use crate::sim::trigger::OperatorAction;
use crate::sim::waveform::Shape;

/// How long a trainee's step is watched before the Sec 2.8 criteria judge it, s (the
/// analysis' step runs take 1.2 s; settling must be over 0.35 s after the step).
pub const STEP_WINDOW: f64 = 1.0;
/// A step cut short by the next command before this long is not judged, s.
pub const STEP_MIN_WINDOW: f64 = 0.5;
/// Smallest commanded jump judged as a step, deg.
pub const STEP_MIN_SIZE: f64 = 0.05;

/// A failure a `switch` criterion follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultClass {
    /// A pump fails.
    Pump,
    /// A servovalve loses a torque motor.
    TorqueMotors,
    /// A transducer channel fails.
    Transducer,
    /// Any of them.
    Any,
}

impl FaultClass {
    const NAMES: [(&'static str, FaultClass); 4] = [
        ("pump", FaultClass::Pump),
        ("torque_motors", FaultClass::TorqueMotors),
        ("transducer", FaultClass::Transducer),
        ("fault", FaultClass::Any),
    ];

    fn name(self) -> &'static str {
        Self::NAMES.iter().find(|(_, c)| *c == self).map_or("fault", |(n, _)| n)
    }

    /// Whether this event injects a failure of the class (healing one does not count).
    fn matches(self, e: &Event) -> bool {
        let class = match e.inner() {
            Event::Pump { failed: true, .. } => FaultClass::Pump,
            Event::TorqueMotors { working, .. } if *working < 3 => FaultClass::TorqueMotors,
            Event::Transducer { fault: Some(_), .. } => FaultClass::Transducer,
            _ => return false,
        };
        self == FaultClass::Any || self == class
    }
}

/// What a response criterion waits for.
#[derive(Debug, Clone, PartialEq)]
pub enum Stimulus {
    /// An alarm of this name rises (None: any alarm).
    Alarm(Option<&'static str>),
    /// A failure is injected.
    Fault(FaultClass),
}

/// The supply or controller a switch must reach.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    /// This supply.
    Supply(SupplyKind),
    /// This controller.
    Controller(ControllerKind),
}

/// When a hold criterion watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum During {
    /// While any fault is in force.
    Fault,
    /// From start to end.
    Always,
}

/// One thing a lesson asks of the trainee.
#[derive(Debug, Clone, PartialEq)]
pub enum Goal {
    /// After the stimulus, take the action (reaching the target, if one is named) in time.
    Respond {
        /// What starts the clock.
        to: Stimulus,
        /// What the trainee must do.
        by: OperatorAction,
        /// Where a switch must go.
        target: Option<Target>,
        /// Time allowed, s.
        within: f64,
    },
    /// Keep the position error inside ±limit.
    Hold {
        /// deg.
        limit: f64,
        /// When it is watched.
        during: During,
        /// How long an excursion may last, s.
        grace: f64,
    },
    /// The trainee's steps meet Sec 2.8.
    Steps {
        /// Steps that must be judged.
        min_steps: u32,
    },
    /// The trainee commands a test point by a time and keeps it going.
    Command {
        /// Channel.
        channel: Channel,
        /// Shape.
        shape: Shape,
        /// Amplitude to match, if any.
        amplitude: Option<f64>,
        /// Frequency to match, if any, Hz.
        frequency: Option<f64>,
        /// Relative tolerance of the match.
        tolerance: f64,
        /// Deadline, s.
        by: f64,
        /// How long the command must stay in force, s.
        hold_for: f64,
    },
}

/// A criterion of a lesson: what is asked, and whether it may not apply.
#[derive(Debug, Clone, PartialEq)]
pub struct Criterion {
    /// What is asked.
    pub goal: Goal,
    /// Whether a lesson may pass with it never judged (its cue never came). Not optional,
    /// a criterion never judged fails.
    pub optional: bool,
}

/// What a trainee's response before its cue counts as.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Early {
    /// A fail, with the time it was taken.
    Fail,
    /// Nothing: the criterion waits for its cue.
    Allow,
}

/// Which attempt the lesson's grade is, when the run was rewound or restored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradedAttempt {
    /// The first: what happened before a rewind stands (the default, an exam's rule).
    First,
    /// The last: practice, where rewinding to try again is the point.
    Last,
}

impl GradedAttempt {
    /// Its name in a lesson file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            GradedAttempt::First => "first",
            GradedAttempt::Last => "last",
        }
    }
}

/// The lesson's grading rules, beyond its criteria.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rules {
    /// A response before its cue.
    pub early: Early,
    /// Trainee's switches of the supply, and of the controller, allowed in the lesson;
    /// more is flagged as guessing and fails.
    pub max_switches: u32,
    /// Which attempt is graded.
    pub graded: GradedAttempt,
}

/// Switches of the supply or of the controller a lesson allows unless it says otherwise:
/// the one a failure asks for, one to go back, and one to spare.
pub const MAX_SWITCHES: u32 = 3;

/// What an acknowledgement with nothing to acknowledge is flagged as: a fail, acknowledging
/// without looking (on a timer, say); within [`human::REPEAT`] of one that acknowledged
/// something it is a key pressed twice, noted and forgiven.
pub const BLIND_ACK: &str = "acknowledged with nothing to acknowledge";

impl Default for Rules {
    fn default() -> Self {
        Self { early: Early::Fail, max_switches: MAX_SWITCHES, graded: GradedAttempt::First }
    }
}

/// Something the trainee (or the instructor) did that the grade must know of: a blind
/// action, a freeze, a rate change, a rewind.
#[derive(Debug, Clone, PartialEq)]
pub struct Flag {
    /// When it first happened, s.
    pub t: f64,
    /// What, in words ("acknowledged with nothing to acknowledge").
    pub what: String,
    /// How many times (repeats of the same flag are counted, not listed).
    pub count: u32,
    /// Whether it fails the lesson.
    pub fails: bool,
}

impl Flag {
    /// The line a debrief shows.
    #[must_use]
    pub fn summary(&self) -> String {
        let n = if self.count > 1 { format!(" (×{})", self.count) } else { String::new() };
        let fails = if self.fails { " — fails the lesson" } else { "" };
        format!("{:.2} s: {}{n}{fails}", self.t, self.what)
    }
}

impl Goal {
    /// Whether the criterion asks the trainee to do something (without actions it fails).
    #[must_use]
    pub fn asks_for_action(&self) -> bool {
        !matches!(self, Goal::Hold { .. })
    }
}

impl fmt::Display for Goal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Goal::Respond { to, by, target, within } => {
                match to {
                    Stimulus::Alarm(None) => write!(f, "an alarm rises: ")?,
                    Stimulus::Alarm(Some(n)) => write!(f, "{n} rises: ")?,
                    Stimulus::Fault(c) => write!(f, "{} failure shown: ", c.name())?,
                }
                match (by, target) {
                    (_, Some(Target::Supply(k))) => write!(f, "supply to {}", k.name())?,
                    (_, Some(Target::Controller(k))) => write!(f, "controller to {}", k.name())?,
                    (OperatorAction::Acknowledge, None) => write!(f, "acknowledge")?,
                    (a, None) => write!(f, "{} action", a.name())?,
                }
                let cue = if matches!(to, Stimulus::Alarm(_)) { "rising" } else { "failure" };
                write!(f, " within {within} s of each {cue}")
            }
            Goal::Hold { limit, during, grace } => {
                write!(f, "error within ±{limit}°")?;
                match during {
                    During::Fault => write!(f, " while a fault is in force")?,
                    During::Always => write!(f, " throughout")?,
                }
                write!(f, " (an excursion may last {grace} s)")
            }
            Goal::Steps { min_steps } => write!(
                f,
                "Sec 2.8 on every step of yours (at least {min_steps}; a step is a jump of {STEP_MIN_SIZE}° or more, judged over {STEP_WINDOW} s)"
            ),
            Goal::Command { channel, shape, amplitude, frequency, tolerance, by, hold_for } => {
                let what = if *shape == Shape::Step { "to" } else { shape.name() };
                write!(f, "command {} {what}", channel.name())?;
                if let Some(a) = amplitude {
                    write!(f, " {}{a}°", if *shape == Shape::Step { "" } else { "±" })?;
                }
                if let Some(fr) = frequency {
                    write!(f, " at {fr} Hz")?;
                }
                if amplitude.is_some() || frequency.is_some() {
                    write!(f, " (within {:.0} %)", tolerance * 100.0)?;
                }
                write!(f, " within {by} s of the lesson's start, for {hold_for} s")
            }
        }
    }
}

/// A criterion as written in a lesson (and written back with a saved run).
#[derive(Debug, Clone, PartialEq, Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGoal {
    kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    alarm: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    by: Option<toml::Value>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    within: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    after: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    to: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    target: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    limit: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    during: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    grace: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    min_steps: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    channel: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shape: Option<Shape>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    amplitude: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    frequency: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    hold_for: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    optional: Option<bool>,
}

fn bounded(field: String, v: Option<f64>, default: Option<f64>, lo: f64, hi: f64) -> Result<f64, FieldError> {
    let v = v.or(default).ok_or_else(|| FieldError::new(field.clone(), "required"))?;
    in_range(field, v, lo, hi)
}

fn target(name: &str, to: OperatorAction, field: String) -> Result<Target, FieldError> {
    match to {
        OperatorAction::Supply => SupplyKind::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .map(Target::Supply)
            .ok_or_else(|| FieldError::new(field, format!("unknown supply `{name}`: hpu, ghu or ghu_accumulator"))),
        OperatorAction::Controller => ControllerKind::from_name(name).map(Target::Controller).ok_or_else(|| {
            FieldError::new(field, format!("unknown controller `{name}`: open_loop, proportional, ilcu, flcu, flp"))
        }),
        _ => Err(FieldError::new(field, "only a supply or controller switch has a target")),
    }
}

impl RawGoal {
    /// Validate; errors name `lesson.criteria[i].field` through `name`.
    pub(crate) fn validate(mut self, name: &dyn Fn(&str) -> String) -> Result<Criterion, FieldError> {
        let optional = self.optional.take().unwrap_or(false);
        Ok(Criterion { goal: self.goal(name)?, optional })
    }

    fn goal(self, name: &dyn Fn(&str) -> String) -> Result<Goal, FieldError> {
        let allowed: &[&str] = match self.kind.as_str() {
            "respond" => &["alarm", "by", "within", "target"],
            "switch" => &["after", "to", "target", "within"],
            "hold" => &["limit", "during", "grace"],
            "steps" => &["min_steps"],
            "command" => &["channel", "shape", "amplitude", "frequency", "tolerance", "by", "hold_for"],
            k => {
                return Err(FieldError::new(
                    name("kind"),
                    format!("unknown criterion `{k}`: respond, switch, hold, steps or command"),
                ));
            }
        };
        let set = crate::diag::given!(self; alarm, by, within, after, to, target, limit, during, grace, min_steps,
            channel, shape, amplitude, frequency, tolerance, hold_for);
        if let Some(field) = crate::diag::first_not_allowed(&set, allowed) {
            return Err(FieldError::new(name(field), format!("a `{}` criterion has no `{field}`", self.kind)));
        }
        let within = || bounded(name("within"), self.within, None, 0.0, 86_400.0);
        match self.kind.as_str() {
            "respond" => {
                let alarm = match self.alarm.as_deref() {
                    None => return Err(FieldError::new(name("alarm"), "required: an alarm name or \"any\"")),
                    Some("any") => None,
                    Some(a) => Some(*AlarmKind::NAMES.iter().find(|n| **n == a).ok_or_else(|| {
                        FieldError::new(
                            name("alarm"),
                            format!("unknown alarm `{a}`: any, {}", AlarmKind::NAMES.join(", ")),
                        )
                    })?),
                };
                let by = match &self.by {
                    None => OperatorAction::Acknowledge,
                    Some(toml::Value::String(s)) => OperatorAction::from_name(s).ok_or_else(|| {
                        FieldError::new(
                            name("by"),
                            format!("unknown action `{s}`: acknowledge, supply, controller or command"),
                        )
                    })?,
                    Some(v) => return Err(FieldError::new(name("by"), format!("{v}: an action name"))),
                };
                let target = self.target.as_deref().map(|t| target(t, by, name("target"))).transpose()?;
                Ok(Goal::Respond { to: Stimulus::Alarm(alarm), by, target, within: within()? })
            }
            "switch" => {
                let after = self.after.as_deref().unwrap_or("fault");
                let class = FaultClass::NAMES.iter().find(|(n, _)| *n == after).map(|(_, c)| *c).ok_or_else(|| {
                    FieldError::new(
                        name("after"),
                        format!("unknown failure `{after}`: pump, torque_motors, transducer or fault"),
                    )
                })?;
                let to = match self.to.as_deref() {
                    Some("supply") => OperatorAction::Supply,
                    Some("controller") => OperatorAction::Controller,
                    Some(o) => return Err(FieldError::new(name("to"), format!("`{o}`: supply or controller"))),
                    None => return Err(FieldError::new(name("to"), "required: supply or controller")),
                };
                let target = self.target.as_deref().map(|t| target(t, to, name("target"))).transpose()?;
                Ok(Goal::Respond { to: Stimulus::Fault(class), by: to, target, within: within()? })
            }
            "hold" => Ok(Goal::Hold {
                limit: bounded(name("limit"), self.limit, Some(POSITION_ERROR_LIMIT), 1e-3, 30.0)?,
                during: match self.during.as_deref() {
                    None | Some("fault") => During::Fault,
                    Some("always") => During::Always,
                    Some(o) => return Err(FieldError::new(name("during"), format!("`{o}`: fault or always"))),
                },
                grace: bounded(name("grace"), self.grace, Some(POSITION_ERROR_TIME), 0.0, 60.0)?,
            }),
            "steps" => {
                let n = self.min_steps.unwrap_or(1);
                if !(1..=10_000).contains(&n) {
                    return Err(FieldError::new(name("min_steps"), format!("{n} is outside [1, 10000]")));
                }
                Ok(Goal::Steps { min_steps: n })
            }
            _ => {
                let ch = self.channel.as_deref().ok_or_else(|| FieldError::new(name("channel"), "required"))?;
                let channel = Channel::from_name(ch)
                    .filter(|c| c.unit() == "deg")
                    .ok_or_else(|| FieldError::new(name("channel"), format!("`{ch}`: pitch, yaw, tilt or rock")))?;
                let shape = self.shape.ok_or_else(|| FieldError::new(name("shape"), "required"))?;
                let by = match &self.by {
                    Some(toml::Value::Float(v)) => Some(*v),
                    Some(toml::Value::Integer(v)) => Some(*v as f64),
                    Some(v) => return Err(FieldError::new(name("by"), format!("{v}: the deadline in s"))),
                    None => None,
                };
                let positive =
                    |field: &str, v: Option<f64>| v.map(|v| bounded(name(field), Some(v), None, 1e-6, 1e6)).transpose();
                Ok(Goal::Command {
                    channel,
                    shape,
                    amplitude: positive("amplitude", self.amplitude)?,
                    frequency: positive("frequency", self.frequency)?,
                    tolerance: bounded(name("tolerance"), self.tolerance, Some(0.1), 0.0, 1.0)?,
                    by: bounded(name("by"), by, None, 0.0, 86_400.0)?,
                    hold_for: bounded(name("hold_for"), self.hold_for, Some(0.0), 0.0, 86_400.0)?,
                })
            }
        }
    }
}

/// Where a criterion stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Its cue has not come yet.
    Waiting,
    /// Being judged now.
    Watching,
    /// Met (so far, for a criterion judged on every occurrence).
    Passed,
    /// Not met.
    Failed,
    /// The lesson ended without its cue (the alarm never rose, no fault came): a pass only
    /// for an optional criterion.
    NotApplicable,
}

impl Verdict {
    /// The word a console shows.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Waiting => "waiting",
            Verdict::Watching => "watching",
            Verdict::Passed => "PASS",
            Verdict::Failed => "FAIL",
            Verdict::NotApplicable => "n/a",
        }
    }

    /// Whether it is settled.
    #[must_use]
    pub fn done(self) -> bool {
        matches!(self, Verdict::Passed | Verdict::Failed | Verdict::NotApplicable)
    }
}

/// A trainee's step being watched.
#[derive(Debug, Clone, PartialEq)]
struct StepWatch {
    channel: Channel,
    t0: f64,
    from: f64,
    size: f64,
    t: Vec<f64>,
    y: Vec<f64>,
}

/// What a criterion has seen so far.
#[derive(Debug, Clone, PartialEq, Default)]
struct Progress {
    /// Respond: when the open occurrence's cue came. Command: when the matching command was
    /// given.
    since: Option<f64>,
    /// Respond: cues seen, cues answered in time, the slowest answer, s.
    occurrences: u32,
    answered: u32,
    slowest: f64,
    /// Respond: each cue's time and how long its answer took (None: not answered).
    cues: Vec<(f64, Option<f64>)>,
    /// Hold: peak error seen while watching, deg; excursion start; longest excursion, s.
    peak: f64,
    over_since: Option<f64>,
    longest: f64,
    watched: bool,
    /// Steps: judged, passed, the worst failure in words; the steps being watched.
    judged: u32,
    passed: u32,
    watches: Vec<StepWatch>,
    /// Channels under the trainee's step, hold or square command, with the last commanded
    /// value.
    stepping: Vec<(Channel, f64)>,
    /// The waveform last commanded on each channel (the same again is no new step).
    commanded: Vec<(Channel, crate::sim::waveform::Waveform)>,
}

/// One criterion with its state.
#[derive(Debug, Clone, PartialEq)]
pub struct Graded {
    /// What is asked.
    pub goal: Goal,
    /// Whether it may not apply.
    pub optional: bool,
    /// Where it stands.
    pub verdict: Verdict,
    /// The figure it is judged on, in words ("acknowledged after 1.20 s", "peak 0.04°").
    pub measured: String,
    progress: Progress,
}

impl Graded {
    /// The line a console shows: `[PASS] pump_failed rises: acknowledge within 5 s: acknowledged after 1.50 s`.
    #[must_use]
    pub fn summary(&self) -> String {
        let optional = if self.optional { " (optional)" } else { "" };
        if self.measured.is_empty() {
            format!("[{}] {}{optional}", self.verdict.name(), self.goal)
        } else {
            format!("[{}] {}{optional}: {}", self.verdict.name(), self.goal, self.measured)
        }
    }

    /// The figure it is judged on as a number, with the bound it is judged against: a
    /// response's slowest answer against its time allowed (s), a hold's peak error against
    /// its limit (deg), the steps that passed against the steps asked, a command's time
    /// against its deadline (s). `None` before there is a figure.
    #[must_use]
    pub fn figure(&self) -> Option<Figure> {
        let p = &self.progress;
        let (value, tolerance, unit) = match &self.goal {
            Goal::Respond { within, .. } if p.answered > 0 => (p.slowest, *within, "s"),
            Goal::Hold { limit, .. } if p.watched => (p.peak, *limit, "deg"),
            Goal::Steps { min_steps } if p.judged > 0 => (f64::from(p.passed), f64::from(*min_steps), "steps"),
            Goal::Command { by, .. } => (p.since?, *by, "s"),
            _ => return None,
        };
        Some(Figure { value, tolerance, unit })
    }

    /// A response criterion's cues: when each came and how long its answer took (`None`:
    /// not answered in time). Empty for the other goals.
    #[must_use]
    pub fn cues(&self) -> &[(f64, Option<f64>)] {
        &self.progress.cues
    }

    /// Whether nothing more can change it: failed, not applicable, or passed on a criterion
    /// judged once. A response or a step criterion that passed so far is judged again on
    /// its next occurrence.
    fn settled(&self) -> bool {
        match self.verdict {
            Verdict::Failed | Verdict::NotApplicable => true,
            Verdict::Passed => !matches!(self.goal, Goal::Respond { .. } | Goal::Steps { .. }),
            Verdict::Waiting | Verdict::Watching => false,
        }
    }

    /// Whether it counts as met in the grade.
    fn met(&self) -> bool {
        self.verdict == Verdict::Passed || (self.optional && self.verdict == Verdict::NotApplicable)
    }
}

/// A criterion's figure as a number: what was measured, the bound it is judged against,
/// and their unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Figure {
    /// What was measured.
    pub value: f64,
    /// The bound it is judged against.
    pub tolerance: f64,
    /// Their unit (`s`, `deg`, `steps`).
    pub unit: &'static str,
}

/// The lesson's grading as it runs.
#[derive(Debug, Clone, PartialEq)]
pub struct Grader {
    criteria: Vec<Graded>,
    rules: Rules,
    flags: Vec<Flag>,
    applied_seen: usize,
    alarms_seen: usize,
    faults: Faults,
    /// Alarm risings since the last acknowledgement, and when the oldest of them rose.
    unacknowledged: u32,
    oldest_unacknowledged: Option<f64>,
    /// When the trainee last acknowledged something (a second press soon after is a key
    /// pressed twice, not a blind acknowledgement).
    acknowledged_at: Option<f64>,
    /// The trainee's last action and when (the same again at once is flagged).
    last_action: Option<(f64, Event)>,
    /// The trainee's supply and controller switches.
    switches: [u32; 2],
    /// The supply and controller in force, as far as the events said.
    supply: Option<SupplyKind>,
    controller: Option<ControllerKind>,
    last: Option<Sample>,
    finished: bool,
}

/// The faults in force, followed from the events.
#[derive(Debug, Clone, PartialEq, Default)]
struct Faults {
    pumps: [bool; 2],
    torque_motors: [bool; 2],
    transducers: Vec<(usize, crate::control::sensing::Transducer, u8)>,
}

impl Faults {
    fn any(&self) -> bool {
        self.pumps.iter().chain(&self.torque_motors).any(|f| *f) || !self.transducers.is_empty()
    }

    fn apply(&mut self, e: &Event) {
        match e.inner() {
            Event::Pump { pump, failed } => self.pumps[pump.index()] = *failed,
            Event::TorqueMotors { axis, working } => self.torque_motors[axis.index()] = *working < 3,
            Event::Transducer { axis, kind, channel, fault } => {
                let key = (axis.index(), *kind, *channel);
                self.transducers.retain(|k| *k != key);
                if fault.is_some() {
                    self.transducers.push(key);
                }
            }
            _ => {}
        }
    }
}

/// What a criterion is judged against when something happens: the time, the happening, the
/// last sample, the lesson's rule for early answers, the supply and controller in force.
struct Moment<'a> {
    t: f64,
    h: &'a Happening<'a>,
    last: Option<Sample>,
    early: Early,
    supply: Option<SupplyKind>,
    controller: Option<ControllerKind>,
}

/// A `respond` criterion: a cue opens an occurrence, the asked-for action in time answers it
/// (one quicker than a person reacts raises a flag). Whether it answered a cue.
fn respond(c: &mut Graded, now: &Moment<'_>, raised: &mut Vec<(String, bool)>) -> bool {
    let Goal::Respond { to, by, target, within } = &c.goal else { return false };
    let Moment { t, h, early, supply, controller, .. } = *now;
    let p = &mut c.progress;
    let mut answered_a_cue = false;
    let cue = match (to, h) {
        (Stimulus::Alarm(name), Happening::Alarm(k)) => name.is_none_or(|n| n == k.name()),
        (Stimulus::Fault(class), Happening::Event(e)) => class.matches(e),
        _ => false,
    };
    let response = matches!(h, Happening::Event(e)
    if e.by_operator()
    && OperatorAction::of(e) == Some(*by)
    && target.is_none_or(|want| match (want, e.inner()) {
        (Target::Supply(k), Event::Supply(s)) => k == *s,
        (Target::Controller(k), Event::Controller(s)) => k == *s,
        _ => false,
    }));
    // A switch the trainee made for an earlier cue still in force answers a
    // later one (the supply-low alarm of the second actuator, after the
    // switch the first one's asked for).
    let in_force = p.answered > 0
        && match (by, target) {
            (_, Some(Target::Supply(k))) => supply == Some(*k),
            (_, Some(Target::Controller(k))) => controller == Some(*k),
            (OperatorAction::Supply | OperatorAction::Controller, None) => true,
            _ => false,
        };
    if cue {
        // A cue while one is open is the same occurrence (an alarm that
        // rises on both axes at once, say).
        if p.since.is_none() && !in_force {
            p.since = Some(t);
            p.occurrences += 1;
            p.cues.push((t, None));
            c.verdict = Verdict::Watching;
            c.measured = format!("occurrence {} since {t:.2} s", p.occurrences);
        }
    } else if response {
        if let Some(t0) = p.since {
            let took = t - t0;
            if took <= within + 1e-9 {
                answered_a_cue = true;
                if took < human::REACTION_FLOOR && *by != OperatorAction::Acknowledge {
                    raised.push((
                        format!(
                            "{} {took:.2} s after its cue: quicker than a person reacts ({} s)",
                            by.name(),
                            human::REACTION_FLOOR
                        ),
                        true,
                    ));
                }
                p.since = None;
                p.answered += 1;
                p.slowest = p.slowest.max(took);
                if let Some(cue) = p.cues.last_mut() {
                    cue.1 = Some(took);
                }
                c.verdict = Verdict::Passed;
                let what = if *by == OperatorAction::Acknowledge { "acknowledged" } else { "done" };
                c.measured =
                    format!("{what} {} of {} in time, the slowest after {:.2} s", p.answered, p.occurrences, p.slowest);
            }
        } else if p.occurrences == 0 && early == Early::Fail && *by != OperatorAction::Acknowledge {
            // Acknowledging before an alarm is judged as a blind action
            // (a flag) instead: another alarm may have been up.
            c.verdict = Verdict::Failed;
            c.measured = format!("early: done at {t:.2} s, before its cue");
        }
    }
    answered_a_cue
}

/// A `command` criterion: the trainee's command on its channel that achieves the target by
/// the deadline starts its watch; another command replaces it.
fn command(c: &mut Graded, t: f64, e: &Event) {
    let Goal::Command { channel, shape, amplitude, frequency, tolerance, by, .. } = &c.goal else { return };
    let p = &mut c.progress;
    let Event::Command { channel: ch, waveform: w } = e.inner() else { return };
    if ch != channel {
        return;
    }
    let achieved = achieves(w, *shape, *amplitude, *frequency, *tolerance);
    match (achieved, p.since) {
        // The same target again: still in force since it was first given.
        (true, Some(_)) => {}
        (true, None) if t <= *by + 1e-9 => {
            p.since = Some(t);
            c.verdict = Verdict::Watching;
            c.measured = format!("commanded at {t:.2} s");
        }
        (true, None) => c.measured = format!("commanded at {t:.2} s, after the deadline"),
        (false, Some(_)) => {
            // Replaced before it had run long enough: start again (or fail at
            // the deadline).
            p.since = None;
            c.verdict = Verdict::Waiting;
            c.measured = format!("replaced at {t:.2} s");
        }
        (false, None) => {}
    }
}

/// A `steps` criterion: a new command on a channel ends the watch of its last step (the
/// trainee's own, too soon, fails it) and, a step of the trainee's, starts the next.
fn steps(c: &mut Graded, now: &Moment<'_>, e: &Event) {
    let last = now.last;
    let p = &mut c.progress;
    let Event::Command { channel, waveform } = e.inner() else { return };
    // The same step or hold again changes no commanded value: the step
    // under way goes on being watched (given again, it proves nothing).
    let same = matches!(waveform.shape, Shape::Step | Shape::Hold)
        && p.commanded
            .iter()
            .any(|(ch, w)| ch == channel && crate::sim::waveform::Waveform { start: w.start, ..*waveform } == *w);
    p.commanded.retain(|(ch, _)| ch != channel);
    p.commanded.push((*channel, *waveform));
    if same {
        return;
    }
    p.stepping.retain(|(ch, _)| ch != channel);
    // A new command on a channel ends the watch of its last step; the
    // trainee's own, before the step can be judged, fails it.
    let cut: Vec<StepWatch> = p.watches.iter().filter(|w| w.channel == *channel).cloned().collect();
    p.watches.retain(|w| w.channel != *channel);
    for w in cut {
        let span = w.t.last().copied().unwrap_or(0.0);
        if e.by_operator() && span + 1e-9 < STEP_MIN_WINDOW && c.verdict != Verdict::Failed {
            c.progress.judged += 1;
            c.verdict = Verdict::Failed;
            c.measured = format!(
                "step {} ({:+.2}° at {:.2} s) cut short by your next command after {span:.2} s: a step must run {STEP_MIN_WINDOW} s to be judged",
                c.progress.judged, w.size, w.t0
            );
        } else {
            Grader::judge(c, &w);
        }
    }
    let p = &mut c.progress;
    if e.by_operator() && matches!(waveform.shape, Shape::Step | Shape::Square | Shape::Hold) && channel.unit() == "deg"
    {
        // Steps are found in the commanded angle: from its value before this
        // command (a square's later edges follow the same way; a hold is a
        // step to its level).
        p.stepping.push((*channel, last.map_or(0.0, |l| columns(*channel, &l).0)));
    }
}

/// Something that happened, in time order with the samples.
enum Happening<'a> {
    Event(&'a Event),
    Alarm(AlarmKind),
}

fn columns(channel: Channel, s: &Sample) -> (f64, f64) {
    match channel {
        Channel::Pitch => (s.pitch_cmd_deg, s.pitch_deg),
        Channel::Yaw => (s.yaw_cmd_deg, s.yaw_deg),
        Channel::Tilt => (s.tilt_cmd_deg, s.tilt_deg),
        _ => (s.rock_cmd_deg, s.rock_deg),
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-9)
}

/// Whether a commanded waveform achieves what a command criterion asks: the same target,
/// however it was spelled. A step is judged by the level it commands (a step, or a hold
/// from the arrow keys, reaching it); a sine, square or pulse by its shape, amplitude and
/// frequency.
fn achieves(
    w: &crate::sim::waveform::Waveform,
    shape: Shape,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    tolerance: f64,
) -> bool {
    if shape == Shape::Step {
        let level = match w.shape {
            Shape::Step => w.offset + w.amplitude,
            Shape::Hold => w.offset,
            _ => return false,
        };
        return amplitude.is_none_or(|a| close(level, a, tolerance)) && level != 0.0;
    }
    w.shape == shape
        && amplitude.is_none_or(|a| close(w.amplitude.abs(), a, tolerance))
        && frequency.is_none_or(|f| close(w.frequency, f, tolerance))
}

impl Grader {
    /// A grader for a lesson's criteria under its rules, at the start of the lesson.
    #[must_use]
    pub fn new(criteria: &[Criterion], rules: Rules) -> Self {
        Self {
            criteria: criteria
                .iter()
                .map(|c| Graded {
                    goal: c.goal.clone(),
                    optional: c.optional,
                    verdict: Verdict::Waiting,
                    measured: String::new(),
                    progress: Progress::default(),
                })
                .collect(),
            rules,
            flags: Vec::new(),
            applied_seen: 0,
            alarms_seen: 0,
            faults: Faults::default(),
            unacknowledged: 0,
            oldest_unacknowledged: None,
            acknowledged_at: None,
            last_action: None,
            switches: [0; 2],
            supply: None,
            controller: None,
            last: None,
            finished: false,
        }
    }

    /// The criteria with their state.
    #[must_use]
    pub fn criteria(&self) -> &[Graded] {
        &self.criteria
    }

    /// The flagged actions, in the order first seen.
    #[must_use]
    pub fn flags(&self) -> &[Flag] {
        &self.flags
    }

    /// The rules graded by.
    #[must_use]
    pub fn rules(&self) -> Rules {
        self.rules
    }

    /// Whether [`Grader::finish`] has judged the lesson.
    #[must_use]
    pub fn finished(&self) -> bool {
        self.finished
    }

    /// Passed: every criterion met (passed, or optional and never applicable) and no flag
    /// that fails. `None` while a criterion is still open.
    #[must_use]
    pub fn passed(&self) -> Option<bool> {
        if self.criteria.iter().any(|c| c.verdict == Verdict::Failed) || self.flags.iter().any(|f| f.fails) {
            return Some(false);
        }
        if !self.criteria.iter().all(|c| c.verdict.done()) {
            return None;
        }
        Some(self.criteria.iter().all(Graded::met) && self.criteria.iter().any(|c| c.verdict == Verdict::Passed))
    }

    /// Flag an action at `t` (the session's: freezes, rate changes, rewinds); the same
    /// words again count as a repeat.
    pub fn flag(&mut self, t: f64, what: impl Into<String>, fails: bool) {
        let what = what.into();
        if let Some(f) = self.flags.iter_mut().find(|f| f.what == what) {
            f.count += 1;
            f.fails |= fails;
        } else {
            self.flags.push(Flag { t, what, count: 1, fails });
        }
    }

    /// Take in what the engine did since the last call: `samples` are the telemetry rows
    /// logged since then, oldest first.
    pub fn observe<'a>(&mut self, engine: &Engine, samples: impl IntoIterator<Item = &'a Sample>) {
        if self.finished {
            return;
        }
        let applied = engine.applied_events();
        let alarms = engine.alarms();
        let total = alarms.dropped() + alarms.history().len();
        let mut happenings: Vec<(f64, Happening<'_>)> =
            applied.iter_from(self.applied_seen).map(|(t, e)| (*t, Happening::Event(e))).collect();
        let new_alarms = total.saturating_sub(self.alarms_seen).min(alarms.history().len());
        let first = alarms.history().len() - new_alarms;
        happenings.extend(alarms.history().iter_from(first).map(|r| (r.raised, Happening::Alarm(r.kind))));
        // In time order; at one instant an alarm before an event, as a trigger on an alarm
        // fires after it rises.
        happenings.sort_by(|a, b| {
            a.0.total_cmp(&b.0).then_with(|| {
                let rank = |h: &Happening<'_>| u8::from(matches!(h, Happening::Event(_)));
                rank(&a.1).cmp(&rank(&b.1))
            })
        });
        self.applied_seen = applied.len();
        self.alarms_seen = total;
        let mut next = happenings.into_iter().peekable();
        for s in samples {
            while let Some((t, h)) = next.next_if(|(t, _)| *t <= s.t_s + 1e-12) {
                self.happen(t, &h);
            }
            self.sample(s);
        }
        for (t, h) in next {
            self.happen(t, &h);
        }
    }

    /// What is in force and the blind actions: the supply and the controller switched to,
    /// an acknowledgement with nothing to acknowledge or quicker than a person reacts, the
    /// same action again at once, a switch beyond the lesson's allowance.
    fn watch_actions(&mut self, t: f64, h: &Happening<'_>) {
        if let Happening::Event(e) = h {
            match e.inner() {
                Event::Supply(k) => self.supply = Some(*k),
                Event::Controller(k) => self.controller = Some(*k),
                _ => {}
            }
        }
        match h {
            Happening::Alarm(_) => {
                self.unacknowledged += 1;
                self.oldest_unacknowledged.get_or_insert(t);
            }
            Happening::Event(e) => {
                if e.by_operator() {
                    self.watch_repeat(t, e);
                }
                match e.inner() {
                    Event::Acknowledge => {
                        if e.by_operator() {
                            self.watch_acknowledgement(t);
                        }
                        self.unacknowledged = 0;
                        self.oldest_unacknowledged = None;
                    }
                    Event::Supply(_) | Event::Controller(_) if e.by_operator() => {
                        let (i, what) =
                            if matches!(e.inner(), Event::Supply(_)) { (0, "supply") } else { (1, "controller") };
                        self.switches[i] += 1;
                        if self.switches[i] > self.rules.max_switches {
                            let allowed = self.rules.max_switches;
                            self.flag(t, format!("more than {allowed} {what} switches: guessing"), true);
                        }
                    }
                    _ => {}
                }
            }
        }
    }

    /// The trainee's acknowledgement: blind (nothing to acknowledge) fails unless it is a
    /// key pressed twice; one quicker than a person reacts to the oldest alarm fails.
    fn watch_acknowledgement(&mut self, t: f64) {
        if self.unacknowledged == 0 {
            let twice = self.acknowledged_at.is_some_and(|at| t - at <= human::REPEAT + 1e-9);
            if twice {
                self.flag(t, "acknowledged again at once (a key pressed twice)", false);
            } else {
                self.flag(t, BLIND_ACK, true);
            }
            return;
        }
        if let Some(t0) = self.oldest_unacknowledged
            && t - t0 < human::REACTION_FLOOR
        {
            self.flag(
                t,
                format!(
                    "acknowledged {:.2} s after the alarm rose: quicker than a person reacts ({} s)",
                    t - t0,
                    human::REACTION_FLOOR
                ),
                true,
            );
        }
        self.acknowledged_at = Some(t);
    }

    /// The same action as the trainee's last, again within [`human::REPEAT`]: noted (a
    /// command given twice restarts nothing and proves nothing).
    fn watch_repeat(&mut self, t: f64, e: &Event) {
        let normal = |e: &Event| match e.inner() {
            Event::Command { channel, waveform } => Event::Command {
                channel: *channel,
                waveform: crate::sim::waveform::Waveform { start: 0.0, ..*waveform },
            },
            other => other.clone(),
        };
        let this = normal(e);
        if !matches!(this, Event::Acknowledge)
            && let Some((t0, last)) = &self.last_action
            && *last == this
            && t - t0 <= human::REPEAT + 1e-9
        {
            self.flag(t, format!("the same action again at once: {this}"), false);
        }
        self.last_action = Some((t, this));
    }

    fn happen(&mut self, t: f64, h: &Happening<'_>) {
        if let Happening::Event(e) = h {
            self.faults.apply(e);
        }
        self.watch_actions(t, h);
        let now =
            Moment { t, h, last: self.last, early: self.rules.early, supply: self.supply, controller: self.controller };
        // Flags the criteria raise (an answer quicker than a reaction), and whether a
        // switch of the trainee's answered a cue.
        let mut raised: Vec<(String, bool)> = Vec::new();
        let mut answered_a_cue = false;
        for c in &mut self.criteria {
            if c.settled() {
                continue;
            }
            match (&c.goal, h) {
                (Goal::Respond { .. }, _) => answered_a_cue |= respond(c, &now, &mut raised),
                (Goal::Command { .. }, Happening::Event(e)) if e.by_operator() => command(c, t, e),
                (Goal::Steps { .. }, Happening::Event(e)) if matches!(e.inner(), Event::Command { .. }) => {
                    steps(c, &now, e);
                }
                _ => {}
            }
        }
        for (what, fails) in raised {
            self.flag(t, what, fails);
        }
        if let Happening::Event(e) = h
            && e.by_operator()
            && !answered_a_cue
            && matches!(e.inner(), Event::Supply(_) | Event::Controller(_))
        {
            let what = if matches!(e.inner(), Event::Supply(_)) { "supply" } else { "controller" };
            self.flag(t, format!("switched the {what} with no cue of this lesson's to answer"), false);
        }
    }

    fn judge(c: &mut Graded, w: &StepWatch) {
        let span = w.t.last().copied().unwrap_or(0.0);
        if span + 1e-9 < STEP_MIN_WINDOW || c.verdict == Verdict::Failed {
            return;
        }
        let checks = check_step(&StepResponse { t: w.t.clone(), y: w.y.clone(), command: w.size });
        let p = &mut c.progress;
        p.judged += 1;
        let failed: Vec<&StepCriterion> = checks.iter().filter(|k| !k.pass).collect();
        let Goal::Steps { min_steps } = c.goal else { return };
        if let Some(k) = failed.first() {
            c.verdict = Verdict::Failed;
            let m = k.measured.map_or_else(|| "never reached".to_string(), |v| format!("{v:.1} {}", k.unit));
            c.measured =
                format!("step {} ({:+.2}° at {:.2} s): {} {m}, bound {}", p.judged, w.size, w.t0, k.name, k.bound);
        } else {
            p.passed += 1;
            c.measured = format!("{} of {} steps pass", p.passed, p.judged);
            if p.passed >= min_steps {
                c.verdict = Verdict::Passed;
            } else {
                c.verdict = Verdict::Watching;
            }
        }
    }

    fn sample(&mut self, s: &Sample) {
        self.last = Some(*s);
        let t = s.t_s;
        let fault = self.faults.any();
        for c in &mut self.criteria {
            if c.settled() {
                continue;
            }
            match &c.goal {
                Goal::Respond { within, .. } => {
                    let p = &c.progress;
                    if let Some(t0) = p.since
                        && t > t0 + within + 1e-9
                    {
                        c.verdict = Verdict::Failed;
                        c.measured = format!(
                            "occurrence {} at {t0:.2} s: no response within {within} s ({} of {} answered in time)",
                            p.occurrences, p.answered, p.occurrences
                        );
                    }
                }
                Goal::Command { by, hold_for, .. } => {
                    let p = &mut c.progress;
                    match p.since {
                        Some(t0) if c.verdict == Verdict::Watching && t >= t0 + hold_for - 1e-9 => {
                            c.verdict = Verdict::Passed;
                            c.measured = format!("commanded at {t0:.2} s, kept {hold_for} s");
                        }
                        None if t > *by + 1e-9 => {
                            c.verdict = Verdict::Failed;
                            c.measured = format!("not commanded by {by} s");
                        }
                        _ => {}
                    }
                }
                Goal::Hold { limit, during, grace } => {
                    let watch = *during == During::Always || fault;
                    let p = &mut c.progress;
                    if !watch {
                        p.over_since = None;
                        continue;
                    }
                    p.watched = true;
                    let error = (s.tilt_cmd_deg - s.tilt_deg).abs().max((s.rock_cmd_deg - s.rock_deg).abs());
                    p.peak = p.peak.max(error);
                    if error > *limit {
                        let t0 = *p.over_since.get_or_insert(t);
                        p.longest = p.longest.max(t - t0);
                    } else {
                        p.over_since = None;
                    }
                    c.measured = format!(
                        "peak {:.3}° (limit ±{limit}°), longest excursion {:.2} s (allowed {grace} s)",
                        p.peak, p.longest
                    );
                    c.verdict = if p.longest > *grace + 1e-9 { Verdict::Failed } else { Verdict::Watching };
                }
                Goal::Steps { .. } => {
                    let p = &mut c.progress;
                    let mut started = Vec::new();
                    for (ch, last) in &mut p.stepping {
                        let (cmd, _) = columns(*ch, s);
                        if (cmd - *last).abs() >= STEP_MIN_SIZE {
                            started.push(StepWatch {
                                channel: *ch,
                                t0: t,
                                from: *last,
                                size: cmd - *last,
                                t: vec![],
                                y: vec![],
                            });
                        }
                        *last = cmd;
                    }
                    let mut done = Vec::new();
                    for w in &mut p.watches {
                        let (_, y) = columns(w.channel, s);
                        if t - w.t0 > STEP_WINDOW + 1e-9 || started.iter().any(|n| n.channel == w.channel) {
                            done.push(w.t0);
                            continue;
                        }
                        w.t.push(t - w.t0);
                        w.y.push(y - w.from);
                    }
                    let finished: Vec<StepWatch> = p.watches.iter().filter(|w| done.contains(&w.t0)).cloned().collect();
                    p.watches.retain(|w| !done.contains(&w.t0));
                    for mut w in started {
                        let (_, y) = columns(w.channel, s);
                        w.t.push(0.0);
                        w.y.push(y - w.from);
                        c.progress.watches.push(w);
                    }
                    for w in finished {
                        Self::judge(c, &w);
                    }
                    if c.verdict == Verdict::Waiting && !c.progress.watches.is_empty() {
                        c.verdict = Verdict::Watching;
                        c.measured = format!("{} of {} steps pass", c.progress.passed, c.progress.judged);
                    }
                }
            }
        }
    }

    /// Judge what is still open at the end of the lesson.
    pub fn finish(&mut self, t_end: f64) {
        if self.finished {
            return;
        }
        for c in &mut self.criteria {
            let cut: Vec<StepWatch> = std::mem::take(&mut c.progress.watches);
            for w in cut {
                Self::judge(c, &w);
            }
            if c.settled() {
                continue;
            }
            // An occurrence still open at the end fails: a cue the lesson raised is judged,
            // whenever it came (a lesson leaves a person time to answer: the lint checks it).
            let p = &c.progress;
            match &c.goal {
                Goal::Respond { .. } if p.occurrences == 0 => {
                    c.verdict = Verdict::NotApplicable;
                    c.measured = "its cue never came".into();
                }
                Goal::Respond { .. } if p.since.is_some() => {
                    c.verdict = Verdict::Failed;
                    c.measured = format!(
                        "occurrence {}: no response by the end ({t_end:.2} s); {} of {} answered in time",
                        p.occurrences, p.answered, p.occurrences
                    );
                }
                Goal::Respond { .. } => {}
                Goal::Hold { .. } if !p.watched => {
                    c.verdict = Verdict::NotApplicable;
                    c.measured = "no fault was in force".into();
                }
                Goal::Hold { .. } => c.verdict = Verdict::Passed,
                Goal::Steps { min_steps } => {
                    c.verdict =
                        if p.judged >= *min_steps && p.passed == p.judged { Verdict::Passed } else { Verdict::Failed };
                    c.measured = format!("{} of {} steps pass (at least {min_steps} asked)", p.passed, p.judged);
                }
                Goal::Command { .. } => {
                    c.verdict = Verdict::Failed;
                    if p.since.is_none() {
                        c.measured = "not commanded".into();
                    } else {
                        c.measured = format!("{}: the lesson ended first", c.measured);
                    }
                }
            }
        }
        self.finished = true;
    }
}
