//! Events: everything an operator or a scenario can do, with the time it happens.
//!
//! The queue is ordered by time and, for equal times, by the order of scheduling, so a
//! scenario replays identically. An event at `t` applies at the first step that starts at
//! or after `t`.

use std::fmt;

use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::model::axes::Axis;
use crate::sim::waveform::Waveform;

/// A command channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Pitch angle, deg.
    Pitch,
    /// Yaw angle, deg.
    Yaw,
    /// Tilt angle (added to what pitch/yaw give tilt), deg.
    Tilt,
    /// Rock angle (added to what pitch/yaw give rock), deg.
    Rock,
    /// Tilt servovalve current in open loop, mA.
    TiltCurrent,
    /// Rock servovalve current in open loop, mA.
    RockCurrent,
}

impl Channel {
    /// Every channel.
    pub const ALL: [Channel; 6] =
        [Channel::Pitch, Channel::Yaw, Channel::Tilt, Channel::Rock, Channel::TiltCurrent, Channel::RockCurrent];

    /// Name as written in scenario files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Channel::Pitch => "pitch",
            Channel::Yaw => "yaw",
            Channel::Tilt => "tilt",
            Channel::Rock => "rock",
            Channel::TiltCurrent => "tilt_current",
            Channel::RockCurrent => "rock_current",
        }
    }

    /// The channel's unit.
    #[must_use]
    pub fn unit(self) -> &'static str {
        match self {
            Channel::TiltCurrent | Channel::RockCurrent => "mA",
            _ => "deg",
        }
    }

    /// Parse a scenario name.
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == s)
    }
}

/// Something that happens to the engine.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// Set a channel's command waveform (its start time is absolute).
    Command {
        /// The channel.
        channel: Channel,
        /// The waveform.
        waveform: Waveform,
    },
    /// Set the number of working torque motors on a servovalve (3 healthy, 0 all lost).
    TorqueMotors {
        /// Which servovalve.
        axis: Axis,
        /// Working motors, 0 to 3.
        working: u8,
    },
    /// Fail or restore a pump (A feeds tilt, B rock).
    Pump {
        /// Which pump, by the actuator it normally feeds.
        pump: Axis,
        /// True to fail, false to restore.
        failed: bool,
    },
    /// Switch the controller.
    Controller(ControllerKind),
    /// Switch the supply.
    Supply(SupplyKind),
    /// Set the motor action time now, s.
    MotorTime(f64),
    /// Fail (or heal, with `None`) one channel of a transducer triplex.
    Transducer {
        /// Which actuator's transducer.
        axis: Axis,
        /// Position (LVDT) or differential pressure.
        kind: crate::control::sensing::Transducer,
        /// Channel 0, 1 or 2.
        channel: u8,
        /// The fault, or `None` to heal.
        fault: Option<crate::control::sensing::SensorFault>,
    },
    /// An instructor's note, shown to the trainee and kept in the log (changes no physics).
    Note(String),
    /// Acknowledge every alarm.
    Acknowledge,
    /// The operator (the trainee) did this: it also counts as their action for triggers and
    /// grading. Scenario files write it `by = "operator"`; a lesson's model answer is made of
    /// these.
    Operator(Box<Event>),
    /// The instructor did this at a console (not the lesson's schedule): a fault, its
    /// repair, or an operator's action taken for the trainee. Scenario files write it
    /// `by = "instructor"`; it is never the trainee's response.
    Instructor(Box<Event>),
}

impl Event {
    /// The event itself, without the operator's mark.
    #[must_use]
    pub fn inner(&self) -> &Event {
        match self {
            Event::Operator(e) | Event::Instructor(e) => e.inner(),
            e => e,
        }
    }

    /// Whether the operator did it.
    #[must_use]
    pub fn by_operator(&self) -> bool {
        matches!(self, Event::Operator(_))
    }
}

impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Event::Command { channel, waveform } => {
                write!(f, "{} command ({}): {waveform}", channel.name(), channel.unit())
            }
            Event::TorqueMotors { axis, working } => {
                write!(f, "{} servovalve: {working} of 3 torque motors working", axis.name())
            }
            Event::Pump { pump, failed } => {
                write!(f, "pump {}: {}", ["A", "B"][pump.index()], if *failed { "FAILED" } else { "restored" })
            }
            Event::Controller(k) => write!(f, "controller: {}", k.name()),
            Event::Supply(k) => write!(f, "supply: {}", k.name()),
            Event::MotorTime(t) => write!(f, "motor action time set to {t:.2} s"),
            Event::Note(text) => write!(f, "note: {text}"),
            Event::Acknowledge => write!(f, "alarms acknowledged"),
            Event::Operator(e) => write!(f, "operator: {e}"),
            Event::Instructor(e) => write!(f, "instructor: {e}"),
            Event::Transducer { axis, kind, channel, fault } => write!(
                f,
                "{} {} transducer {}: {}",
                axis.name(),
                kind.name(),
                channel + 1,
                fault.map_or("healthy", crate::control::sensing::SensorFault::name)
            ),
        }
    }
}

/// Pending events ordered by (time, scheduling order): a binary heap, so that scheduling and
/// popping cost O(log n) however many events wait (a scenario may hold a hundred thousand).
#[derive(Debug, Clone, Default)]
pub(crate) struct EventQueue {
    items: std::collections::BinaryHeap<Pending>,
    next_seq: u64,
}

/// One pending event; the heap's greatest is the earliest time, then the first scheduled.
#[derive(Debug, Clone)]
struct Pending {
    t: f64,
    seq: u64,
    event: Event,
}

impl PartialEq for Pending {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == std::cmp::Ordering::Equal
    }
}

impl Eq for Pending {}

impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Pending {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        // Reversed: BinaryHeap is a max-heap and the earliest must come out first.
        other.t.total_cmp(&self.t).then(other.seq.cmp(&self.seq))
    }
}

impl EventQueue {
    /// Schedule `event` at `t`.
    pub(crate) fn push(&mut self, t: f64, event: Event) {
        let seq = self.next_seq;
        self.next_seq += 1;
        self.items.push(Pending { t, seq, event });
    }

    /// Time of the next event.
    #[must_use]
    pub(crate) fn next_time(&self) -> Option<f64> {
        self.items.peek().map(|p| p.t)
    }

    /// Remove and return the next event if it is due at or before `t`.
    pub(crate) fn pop_due(&mut self, t: f64) -> Option<(f64, Event)> {
        if self.next_time().is_some_and(|te| te <= t) { self.items.pop().map(|p| (p.t, p.event)) } else { None }
    }

    /// Number of pending events.
    #[must_use]
    pub(crate) fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether nothing is pending.
    #[cfg(test)]
    #[must_use]
    pub(crate) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Drop every pending event.
    pub(crate) fn clear(&mut self) {
        self.items.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_pop_in_time_then_insertion_order() {
        let mut q = EventQueue::default();
        q.push(0.2, Event::MotorTime(2.0));
        q.push(0.1, Event::MotorTime(1.0));
        q.push(0.2, Event::MotorTime(3.0));
        assert_eq!(q.pop_due(0.05), None);
        assert_eq!(q.pop_due(0.1), Some((0.1, Event::MotorTime(1.0))));
        assert_eq!(q.pop_due(0.3), Some((0.2, Event::MotorTime(2.0))));
        assert_eq!(q.pop_due(0.3), Some((0.2, Event::MotorTime(3.0))));
        assert!(q.is_empty());
    }

    #[test]
    fn many_same_time_events_keep_their_order_and_cost_little() {
        let mut q = EventQueue::default();
        let n = 130_000;
        for i in 0..n {
            q.push(0.1, Event::MotorTime(f64::from(i)));
        }
        q.push(0.05, Event::MotorTime(-1.0));
        assert_eq!(q.pop_due(0.2), Some((0.05, Event::MotorTime(-1.0))));
        for i in 0..n {
            assert_eq!(q.pop_due(0.2), Some((0.1, Event::MotorTime(f64::from(i)))), "insertion order at equal times");
        }
        assert!(q.is_empty());
    }
}
