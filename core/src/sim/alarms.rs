//! Alarms: limits watched at every engine step, latched until the operator acknowledges them.
//!
//! Checked on the state of each step, not on what a chart happens to draw, so a spike
//! narrower than a pixel still raises its alarm. An alarm stays listed after its condition
//! clears until acknowledged; an acknowledged alarm whose condition persists stays, marked.

use std::fmt;

use crate::control::sensing::Transducer;
use crate::model::axes::Axis;
use crate::sim::chunked::Chunked;

/// Position error beyond which (held for [`POSITION_ERROR_TIME`]) an alarm is raised, deg
/// (Sec 2.8's accuracy).
pub const POSITION_ERROR_LIMIT: f64 = 0.23;
/// How long the position error must persist: transients of a commanded step are not faults
/// (assumption), s.
pub const POSITION_ERROR_TIME: f64 = 0.5;

/// What is wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum AlarmKind {
    /// |command − angle| beyond ±0.23° for longer than 0.5 s.
    PositionError(Axis),
    /// Servovalve spool on its stop.
    SpoolAtStop(Axis),
    /// Piston on a stroke stop.
    StrokeAtStop(Axis),
    /// Supply pressure below `supply.alarm_pressure`.
    SupplyLow(Axis),
    /// A transducer channel disagrees with the mid value.
    TransducerDisagree(Axis, Transducer, u8),
    /// The engine halted: a state became non-finite.
    Diverged,
    /// The recording failed and stopped.
    RecordingFailed,
    /// The engine halted: a state left its physical bounds.
    OutOfBounds,
    /// A pump has failed (latched like every alarm; a state in the faults panel too).
    PumpFailed(Axis),
    /// A servovalve works on fewer torque motors than it has: this many are left.
    TorqueMotorsLost(Axis, u8),
    /// A transducer channel has a fault injected (failed to zero, hard-over, stuck).
    TransducerFailed(Axis, Transducer, u8),
    /// A trigger fired without end at one instant (its event sets off its own condition)
    /// and was stopped.
    TriggerCycle,
}

impl AlarmKind {
    /// Every kind's name, as triggers and lessons name them.
    pub const NAMES: [&'static str; 12] = [
        "position_error",
        "spool_at_stop",
        "stroke_at_stop",
        "supply_low",
        "transducer_disagree",
        "diverged",
        "recording_failed",
        "out_of_bounds",
        "pump_failed",
        "torque_motors_lost",
        "transducer_failed",
        "trigger_cycle",
    ];

    /// The kind's name, without its axis or channel.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            AlarmKind::PositionError(_) => "position_error",
            AlarmKind::SpoolAtStop(_) => "spool_at_stop",
            AlarmKind::StrokeAtStop(_) => "stroke_at_stop",
            AlarmKind::SupplyLow(_) => "supply_low",
            AlarmKind::TransducerDisagree(..) => "transducer_disagree",
            AlarmKind::Diverged => "diverged",
            AlarmKind::RecordingFailed => "recording_failed",
            AlarmKind::OutOfBounds => "out_of_bounds",
            AlarmKind::PumpFailed(_) => "pump_failed",
            AlarmKind::TorqueMotorsLost(..) => "torque_motors_lost",
            AlarmKind::TransducerFailed(..) => "transducer_failed",
            AlarmKind::TriggerCycle => "trigger_cycle",
        }
    }

    /// Whether this alarm says the run cannot be trusted (halted, or its recording lost).
    #[must_use]
    pub fn untrustworthy(&self) -> bool {
        matches!(self, AlarmKind::Diverged | AlarmKind::OutOfBounds | AlarmKind::RecordingFailed)
    }

    /// Whether this alarm reports an injected fault (a failure of the hardware) rather than
    /// a limit the state passed.
    #[must_use]
    pub fn is_fault(&self) -> bool {
        matches!(self, AlarmKind::PumpFailed(_) | AlarmKind::TorqueMotorsLost(..) | AlarmKind::TransducerFailed(..))
    }
}

impl fmt::Display for AlarmKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AlarmKind::PositionError(a) => write!(f, "{} position error > ±{POSITION_ERROR_LIMIT}°", a.name()),
            AlarmKind::SpoolAtStop(a) => write!(f, "{} spool at stop", a.name()),
            AlarmKind::StrokeAtStop(a) => write!(f, "{} piston at stroke stop", a.name()),
            AlarmKind::SupplyLow(a) => write!(f, "{} supply pressure low", a.name()),
            AlarmKind::TransducerDisagree(a, k, c) => write!(f, "{} {} {} disagrees", a.name(), short(*k), c + 1),
            AlarmKind::PumpFailed(a) => write!(f, "pump {} failed", ["A", "B"][a.index()]),
            AlarmKind::TorqueMotorsLost(a, n) => write!(f, "{} servovalve on {n} of 3 torque motors", a.name()),
            AlarmKind::TransducerFailed(a, k, c) => write!(f, "{} {} {} failed", a.name(), short(*k), c + 1),
            AlarmKind::TriggerCycle => write!(f, "trigger stopped: it fired without end at one instant"),
            AlarmKind::Diverged => write!(f, "engine halted: state diverged"),
            AlarmKind::RecordingFailed => write!(f, "recording failed"),
            AlarmKind::OutOfBounds => write!(f, "engine halted: a state left its physical bounds"),
        }
    }
}

fn short(k: Transducer) -> &'static str {
    match k {
        Transducer::Position => "LVDT",
        Transducer::Pressure => "ΔP xducer",
    }
}

/// One rising of an alarm, kept for the debrief: when it rose, was acknowledged and cleared.
#[derive(Debug, Clone, PartialEq)]
pub struct AlarmRecord {
    /// What.
    pub kind: AlarmKind,
    /// When it rose, s.
    pub raised: f64,
    /// When the operator acknowledged it, s.
    pub acknowledged: Option<f64>,
    /// When its condition cleared, s.
    pub cleared: Option<f64>,
}

/// Risings kept in the alarm history (a chunk more at most); older ones are counted, not kept (a square wave
/// raises "spool at stop" on every edge for hours).
pub const ALARM_HISTORY: usize = 20_000;

/// One alarm in the list.
#[derive(Debug, Clone, PartialEq)]
pub struct Alarm {
    /// What.
    pub kind: AlarmKind,
    /// When it was raised, s.
    pub raised: f64,
    /// Whether its condition holds now.
    pub active: bool,
    /// Whether the operator has acknowledged it.
    pub acknowledged: bool,
}

/// The latched alarm list.
#[derive(Debug, Clone, Default)]
pub struct Alarms {
    list: Vec<Alarm>,
    history: Chunked<AlarmRecord>,
    dropped: usize,
    error_since: [Option<f64>; 2],
    error_state: [bool; 2],
}

impl Alarms {
    /// Report that `kind`'s condition holds (`true`) or not at time `t`; returns true when
    /// this raises a new alarm.
    pub fn set(&mut self, kind: AlarmKind, active: bool, t: f64) -> bool {
        let (rising, clearing) = match self.list.iter_mut().find(|a| a.kind == kind) {
            Some(a) => {
                let (rising, clearing) = (active && !a.active, !active && a.active);
                a.active = active;
                if rising {
                    a.raised = t;
                    a.acknowledged = false;
                }
                (rising, clearing)
            }
            None if active => {
                self.list.push(Alarm { kind, raised: t, active: true, acknowledged: false });
                (true, false)
            }
            None => (false, false),
        };
        if rising {
            self.history.push(AlarmRecord { kind, raised: t, acknowledged: None, cleared: None });
            if self.history.len() > ALARM_HISTORY {
                self.dropped += self.history.drop_oldest_chunk();
            }
        } else if clearing && let Some(r) = self.history.last_matching_mut(|r| r.kind == kind) {
            r.cleared.get_or_insert(t);
        }
        rising
    }

    /// Track the position error of an axis; raises after it persists.
    pub fn position_error(&mut self, axis: Axis, error: f64, t: f64) -> bool {
        let i = axis.index();
        let beyond = error.abs() > POSITION_ERROR_LIMIT;
        let since = if beyond {
            *self.error_since[i].get_or_insert(t)
        } else {
            self.error_since[i] = None;
            t
        };
        let on = beyond && t - since >= POSITION_ERROR_TIME;
        if on == self.error_state[i] {
            return false;
        }
        self.error_state[i] = on;
        self.set(AlarmKind::PositionError(axis), on, t)
    }

    /// Acknowledge every alarm at `t`; those whose condition has cleared leave the list.
    pub fn acknowledge(&mut self, t: f64) {
        // Every acknowledgement takes all risings before it, so the unacknowledged are a suffix.
        self.history.update_newest_while(|r| r.acknowledged.is_none(), |r| r.acknowledged = Some(t));
        self.list.retain(|a| a.active);
        for a in &mut self.list {
            a.acknowledged = true;
        }
    }

    /// The alarms, oldest first.
    #[must_use]
    pub fn list(&self) -> &[Alarm] {
        &self.list
    }

    /// Every rising since the start or the last reset, oldest first (at most
    /// [`ALARM_HISTORY`]; [`Alarms::dropped`] counts the older ones let go).
    #[must_use]
    pub fn history(&self) -> &Chunked<AlarmRecord> {
        &self.history
    }

    /// Risings let go from the front of the history.
    #[must_use]
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    /// Alarms not yet acknowledged.
    #[must_use]
    pub fn unacknowledged(&self) -> usize {
        self.list.iter().filter(|a| !a.acknowledged).count()
    }

    /// Clear everything (reset).
    pub fn clear(&mut self) {
        self.list.clear();
        self.history.clear();
        self.dropped = 0;
        self.error_since = [None; 2];
        self.error_state = [false; 2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alarms_latch_until_acknowledged() {
        let mut a = Alarms::default();
        assert!(a.set(AlarmKind::SpoolAtStop(Axis::Tilt), true, 1.0));
        assert!(!a.set(AlarmKind::SpoolAtStop(Axis::Tilt), true, 1.1), "raised once");
        a.set(AlarmKind::SpoolAtStop(Axis::Tilt), false, 1.2);
        assert_eq!(a.list().len(), 1, "latched after the condition clears");
        a.acknowledge(1.3);
        assert!(a.list().is_empty());
        let r = a.history().get(0).expect("one rising");
        assert_eq!((r.raised, r.cleared, r.acknowledged), (1.0, Some(1.2), Some(1.3)));
    }

    #[test]
    fn position_error_must_persist() {
        let mut a = Alarms::default();
        assert!(!a.position_error(Axis::Rock, 0.5, 0.0));
        assert!(!a.position_error(Axis::Rock, 0.5, 0.4));
        assert!(a.position_error(Axis::Rock, 0.5, 0.5));
        a.position_error(Axis::Rock, 0.0, 0.6);
        a.acknowledge(0.6);
        assert!(!a.position_error(Axis::Rock, 0.5, 0.7), "the timer restarts");
    }
}
