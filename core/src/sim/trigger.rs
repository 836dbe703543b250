//! Triggers: events that fire when a condition holds rather than at a time. A signal (any
//! telemetry column) passing a value, an alarm rising or being acknowledged, or the operator
//! doing something; with a delay, once or every time. The engine evaluates signal conditions
//! on every logged sample, so a trigger fires at the first sample where its condition holds;
//! the event it schedules is applied at the step after (plus the delay). Triggers are part of
//! the engine's state: a snapshot holds them armed as they were.

use std::fmt;

use crate::diag::Num;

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

/// The largest threshold a signal condition takes, in the column's unit: far beyond any
/// signal (pressures are thousands of psi), and short enough to read.
pub(crate) const MAX_THRESHOLD: f64 = 1e7;

/// The longest delay from a condition to its event, s (a day, the longest run).
pub(crate) const MAX_DELAY: f64 = 86_400.0;

/// A signal condition's threshold as a file and a console both check it.
///
/// # Errors
/// Not finite, or beyond ±[`MAX_THRESHOLD`]; the message gives the range.
pub(crate) fn check_threshold(v: f64) -> Result<f64, String> {
    if v.is_finite() && v.abs() <= MAX_THRESHOLD { Ok(v) } else { Err(format!("{} is outside [-1e7, 1e7]", Num(v))) }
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
            Condition::Above { column, value } => write!(f, "{} above {}", COLUMNS[*column], Num(*value)),
            Condition::Below { column, value } => write!(f, "{} below {}", COLUMNS[*column], Num(*value)),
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
    /// Stopped by the engine for firing without end at one instant.
    stopped: bool,
}

impl Trigger {
    /// A trigger armed from `after`.
    #[must_use]
    pub fn new(condition: Condition, event: Event, delay: f64, repeat: Repeat, after: f64) -> Self {
        Self { condition, delay, repeat, event, after, fired: 0, id: 0, holding: false, stopped: false }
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
        self.stopped = false;
    }

    /// Whether it can fire no more.
    #[must_use]
    pub fn spent(&self) -> bool {
        self.stopped || (self.repeat == Repeat::Once && self.fired > 0)
    }

    /// Whether the engine stopped it for firing without end at one instant.
    #[must_use]
    pub fn stopped(&self) -> bool {
        self.stopped
    }

    /// Fire no more (the engine's bound on a cycle).
    pub(crate) fn stop(&mut self) {
        self.stopped = true;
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
        self.matches(what)
    }

    /// Whether its condition is this occurrence (armed or not).
    #[must_use]
    pub(crate) fn matches(&self, what: &Occurrence) -> bool {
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
            write!(f, " + {} s", Num(self.delay))?;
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
pub(crate) enum Occurrence {
    /// An alarm rose.
    Raised(AlarmKind),
    /// The alarms were acknowledged.
    Acknowledged,
    /// The operator did this.
    Operator(OperatorAction),
}

/// What applying `event` sets off at once, every time (before the next step): an
/// acknowledgement and the operator's actions occur each time they are applied. A fault
/// raises its alarm only when the part changes, so a circle through faults ends unless it
/// also repairs the part; that one the engine bounds at run time (`MAX_FIRINGS_AT_ONCE` in
/// the engine's schedule) with an alarm.
fn may_set_off(event: &Event) -> Vec<Occurrence> {
    let mut out = Vec::new();
    match event {
        Event::Acknowledge => out.push(Occurrence::Acknowledged),
        Event::Operator(inner) => {
            out.extend(may_set_off(inner));
            if let Some(a) = OperatorAction::of(inner) {
                out.push(Occurrence::Operator(a));
            }
        }
        Event::Instructor(inner) => out.extend(may_set_off(inner)),
        _ => {}
    }
    out
}

/// Triggers that set each other (or themselves) off with no delay, in a circle: the first
/// such circle found, as indices into `triggers` in firing order. Armed together they
/// would fire for ever at one instant, so a file or a console refuses them.
#[must_use]
pub(crate) fn zero_delay_cycle(triggers: &[Trigger]) -> Option<Vec<usize>> {
    let n = triggers.len();
    // Only what can fire again and again at one instant: a trigger repeating every time,
    // on an occurrence (a signal's fires at a logged sample, never twice within one), with
    // no delay. A trigger that fires once cannot go round a circle for ever.
    let looping = |t: &Trigger| {
        t.repeat == Repeat::Every
            && t.delay == 0.0
            && !matches!(t.condition, Condition::Above { .. } | Condition::Below { .. })
    };
    let next: Vec<Vec<usize>> = (0..n)
        .map(|i| {
            if !looping(&triggers[i]) {
                return Vec::new();
            }
            let set_off = may_set_off(&triggers[i].event);
            (0..n).filter(|&j| looping(&triggers[j]) && set_off.iter().any(|o| triggers[j].matches(o))).collect()
        })
        .collect();
    // Depth-first, iterative: 0 unseen, 1 on the path, 2 done.
    let mut state = vec![0u8; n];
    for start in 0..n {
        if state[start] != 0 {
            continue;
        }
        let mut path: Vec<(usize, usize)> = vec![(start, 0)];
        state[start] = 1;
        while let Some(&mut (node, ref mut k)) = path.last_mut() {
            if let Some(&succ) = next[node].get(*k) {
                *k += 1;
                match state[succ] {
                    0 => {
                        state[succ] = 1;
                        path.push((succ, 0));
                    }
                    1 => {
                        let from = path.iter().position(|(v, _)| *v == succ).unwrap_or(0);
                        return Some(path[from..].iter().map(|(v, _)| *v).collect());
                    }
                    _ => {}
                }
            } else {
                state[node] = 2;
                path.pop();
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ack_trigger(on: Condition, repeat: Repeat, delay: f64) -> Trigger {
        Trigger::new(on, Event::Operator(Box::new(Event::Acknowledge)), delay, repeat, 0.0)
    }

    #[test]
    fn a_trigger_that_sets_off_its_own_condition_is_a_cycle() {
        let t = ack_trigger(Condition::Operator(OperatorAction::Acknowledge), Repeat::Every, 0.0);
        assert_eq!(zero_delay_cycle(std::slice::from_ref(&t)), Some(vec![0]));
        let t = ack_trigger(Condition::AlarmAcknowledged, Repeat::Every, 0.0);
        assert_eq!(zero_delay_cycle(&[t]), Some(vec![0]));
        // With a delay it fires once a delay, not for ever at one instant.
        let t = ack_trigger(Condition::Operator(OperatorAction::Acknowledge), Repeat::Every, 0.5);
        assert_eq!(zero_delay_cycle(&[t]), None);
    }

    #[test]
    fn two_triggers_that_set_each_other_off_are_a_cycle() {
        let command = Event::Operator(Box::new(Event::Command {
            channel: crate::sim::event::Channel::Pitch,
            waveform: crate::sim::waveform::Waveform::hold(0.1),
        }));
        let a = Trigger::new(Condition::Operator(OperatorAction::Acknowledge), command, 0.0, Repeat::Every, 0.0);
        let b = ack_trigger(Condition::Operator(OperatorAction::Command), Repeat::Every, 0.0);
        let quiet = ack_trigger(Condition::AlarmRaised(Some("supply_low".into())), Repeat::Every, 0.0);
        assert_eq!(zero_delay_cycle(&[quiet.clone(), a.clone(), b]), Some(vec![1, 2]));
        assert_eq!(zero_delay_cycle(&[quiet, a.clone()]), None);
        // Once is once: a circle through a trigger that fires once ends.
        let b_once = ack_trigger(Condition::Operator(OperatorAction::Command), Repeat::Once, 0.0);
        assert_eq!(zero_delay_cycle(&[a, b_once]), None);
    }
}
