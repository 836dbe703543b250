//! Triggers: events that fire when a condition holds rather than at a time. A signal (any
//! telemetry column) passing a value, an alarm rising or being acknowledged, or the operator
//! doing something; with a delay, once or every time. The engine evaluates signal conditions
//! on every logged sample, so a trigger fires at the first sample where its condition holds;
//! the event it schedules is applied at the step after (plus the delay). Triggers are part of
//! the engine's state: a snapshot holds them armed as they were.

use std::fmt;

use crate::sim::alarms::AlarmKind;
use crate::sim::event::Event;
use crate::sim::telemetry::COLUMNS;

/// Something the operator does that a trigger can wait for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OperatorAction {
    /// Switches the supply.
    Supply,
    /// Switches the controller.
    Controller,
    /// Acknowledges the alarms.
    Acknowledge,
    /// Commands a waveform (a step, a sine, a nudge …).
    Command,
}

impl OperatorAction {
    /// The operator's action an event is, when the operator may do it: a command, a
    /// controller or supply switch, an acknowledgement. Faults and notes are the instructor's.
    #[must_use]
    pub fn of(event: &Event) -> Option<Self> {
        match event {
            Event::Command { .. } => Some(OperatorAction::Command),
            Event::Controller(_) => Some(OperatorAction::Controller),
            Event::Supply(_) => Some(OperatorAction::Supply),
            Event::Acknowledge => Some(OperatorAction::Acknowledge),
            Event::Operator(e) => Self::of(e),
            _ => None,
        }
    }

    /// Every action, as named in files.
    pub const ALL: [OperatorAction; 4] =
        [OperatorAction::Supply, OperatorAction::Controller, OperatorAction::Acknowledge, OperatorAction::Command];

    /// Name in files and commands.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            OperatorAction::Supply => "supply",
            OperatorAction::Controller => "controller",
            OperatorAction::Acknowledge => "acknowledge",
            OperatorAction::Command => "command",
        }
    }

    /// Parse a name.
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == s)
    }
}

/// What a trigger waits for.
#[derive(Debug, Clone, PartialEq)]
pub enum Condition {
    /// A telemetry column above a value.
    Above {
        /// Column index in [`COLUMNS`].
        column: usize,
        /// Threshold, in the column's unit.
        value: f64,
    },
    /// A telemetry column below a value.
    Below {
        /// Column index in [`COLUMNS`].
        column: usize,
        /// Threshold, in the column's unit.
        value: f64,
    },
    /// An alarm rises: of this kind (see [`AlarmKind::name`]), or any.
    AlarmRaised(Option<String>),
    /// The operator acknowledges the alarms.
    AlarmAcknowledged,
    /// The operator does this.
    Operator(OperatorAction),
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Condition::Above { column, value } => write!(f, "{} above {value}", COLUMNS[*column]),
            Condition::Below { column, value } => write!(f, "{} below {value}", COLUMNS[*column]),
            Condition::AlarmRaised(None) => write!(f, "any alarm rises"),
            Condition::AlarmRaised(Some(k)) => write!(f, "alarm {k} rises"),
            Condition::AlarmAcknowledged => write!(f, "alarms acknowledged"),
            Condition::Operator(a) => write!(f, "operator: {}", a.name()),
        }
    }
}

/// Fire once, or every time the condition comes to hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Repeat {
    /// The first time only.
    Once,
    /// Each time (a signal: each time it passes the value again).
    Every,
}

/// An armed trigger.
#[derive(Debug, Clone, PartialEq)]
pub struct Trigger {
    /// What it waits for.
    pub condition: Condition,
    /// Seconds from the condition to the event.
    pub delay: f64,
    /// Once or every time.
    pub repeat: Repeat,
    /// What it does.
    pub event: Event,
    /// Not evaluated before this time, s (when it was armed).
    pub after: f64,
    /// Times it has fired.
    pub fired: u32,
    /// Its identifier, given when armed (from 1, never reused in a run): what `disarm`
    /// names, stable however the list changes.
    id: usize,
    /// Whether a signal condition held at the last sample (fires on the change to holding).
    holding: bool,
}

impl Trigger {
    /// A trigger armed from `after`.
    #[must_use]
    pub fn new(condition: Condition, event: Event, delay: f64, repeat: Repeat, after: f64) -> Self {
        Self { condition, delay, repeat, event, after, fired: 0, id: 0, holding: false }
    }

    /// Its identifier (0 until armed).
    #[must_use]
    pub fn id(&self) -> usize {
        self.id
    }

    /// Given its identifier by the engine that arms it.
    pub(crate) fn set_id(&mut self, id: usize) {
        self.id = id;
    }

    /// Armed again as new (a reset starts the session over).
    pub fn rearm(&mut self) {
        self.fired = 0;
        self.holding = false;
    }

    /// Whether it can fire no more.
    #[must_use]
    pub fn spent(&self) -> bool {
        self.repeat == Repeat::Once && self.fired > 0
    }

    /// For a signal condition: whether it fires on this sample's row (it holds now and did
    /// not at the last sample, or this is the first sample evaluated).
    pub(crate) fn on_sample(&mut self, t: f64, row: &[f64; 33]) -> bool {
        let holds = match self.condition {
            Condition::Above { column, value } => row[column] > value,
            Condition::Below { column, value } => row[column] < value,
            _ => return false,
        };
        if t + 1e-12 < self.after || self.spent() {
            return false;
        }
        let fire = holds && !self.holding;
        self.holding = holds;
        fire
    }

    /// For an alarm or operator condition: whether this occurrence fires it.
    pub(crate) fn on_occurrence(&self, t: f64, what: &Occurrence) -> bool {
        if t + 1e-12 < self.after || self.spent() {
            return false;
        }
        match (&self.condition, what) {
            (Condition::AlarmRaised(filter), Occurrence::Raised(kind)) => {
                filter.as_deref().is_none_or(|name| name == kind.name())
            }
            (Condition::AlarmAcknowledged, Occurrence::Acknowledged) => true,
            (Condition::Operator(a), Occurrence::Operator(b)) => a == b,
            _ => false,
        }
    }

    /// The event to schedule when it fires at `t`: a command's waveform starts when applied.
    pub(crate) fn event_at(&self, t: f64) -> (f64, Event) {
        let at = t + self.delay;
        let event = match &self.event {
            Event::Command { channel, waveform } => {
                let mut w = *waveform;
                w.start = at;
                Event::Command { channel: *channel, waveform: w }
            }
            e => e.clone(),
        };
        (at, event)
    }
}

impl fmt::Display for Trigger {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "when {}", self.condition)?;
        if self.delay > 0.0 {
            write!(f, " + {} s", self.delay)?;
        }
        write!(f, ": {}", self.event)?;
        if self.repeat == Repeat::Every {
            write!(f, " (every time)")?;
        }
        if self.after > 0.0 {
            write!(f, " (from {:.3} s)", self.after)?;
        }
        Ok(())
    }
}

/// Something that happened which alarm and operator triggers wait for.
#[derive(Debug, Clone, PartialEq)]
pub enum Occurrence {
    /// An alarm rose.
    Raised(AlarmKind),
    /// The alarms were acknowledged.
    Acknowledged,
    /// The operator did this.
    Operator(OperatorAction),
}
