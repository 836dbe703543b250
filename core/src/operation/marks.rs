//! The marks on a session's charts: faults and operator actions from the applied events,
//! alarm risings. One list for a live chart, the debrief's charts and a remote console
//! (which is sent the new ones as they happen).

use serde::{Deserialize, Serialize};

use crate::Session;
use crate::sim::event::Event;

/// What is marked on the charts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mark {
    /// Time, s.
    pub t: f64,
    /// Short label.
    pub label: String,
    /// What kind of event.
    pub kind: MarkKind,
}

/// A mark's kind, which sets its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MarkKind {
    /// A fault injected (red).
    Fault,
    /// An operator's action (green).
    Operator,
    /// An alarm rising (orange).
    Alarm,
}

/// How far a reader has read a session's marks: the applied events and the alarm risings
/// (counted from the start, the risings let go from the history's front included).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MarkCursor {
    events: usize,
    risings: usize,
}

fn event_mark(t: f64, ev: &Event) -> Option<Mark> {
    let kind = match (ev, ev.inner()) {
        (Event::Operator(_), _) => MarkKind::Operator,
        (_, Event::Pump { .. } | Event::TorqueMotors { .. } | Event::Transducer { .. }) => MarkKind::Fault,
        _ => return None,
    };
    // An instructor's fault from a console says so; a scripted one is the lesson's.
    let label = if matches!(ev, Event::Instructor(_)) { ev.to_string() } else { ev.inner().to_string() };
    Some(Mark { t, label, kind })
}

/// An alarm's rising as a mark (fault alarms are not marked: the fault is).
fn alarm_mark(r: &crate::sim::alarms::AlarmRecord) -> Option<Mark> {
    (!r.kind.is_fault()).then(|| Mark { t: r.raised, label: r.kind.to_string(), kind: MarkKind::Alarm })
}

impl Session {
    /// The marks from `t0` to `t1`, oldest first (fault alarms are the fault's own mark
    /// already, so only the other alarms' risings are marked).
    #[must_use]
    pub fn marks_between(&self, t0: f64, t1: f64) -> Vec<Mark> {
        let e = self.engine();
        let inside = |t: f64| (t0..=t1).contains(&t);
        let mut m: Vec<Mark> =
            e.applied_events().iter().filter(|(t, _)| inside(*t)).filter_map(|(t, ev)| event_mark(*t, ev)).collect();
        m.extend(e.alarms().history().iter().filter(|r| inside(r.raised)).filter_map(alarm_mark));
        m.sort_by(|a, b| a.t.total_cmp(&b.t));
        m
    }

    /// The marks made since `cursor`, oldest first, and the cursor moved past them: what a
    /// server sends a console in each frame, without reading the whole session again.
    pub fn marks_since(&self, cursor: &mut MarkCursor) -> Vec<Mark> {
        let e = self.engine();
        let events = e.applied_events();
        let mut m: Vec<Mark> = events.iter_from(cursor.events).filter_map(|(t, ev)| event_mark(*t, ev)).collect();
        cursor.events = events.len();
        let alarms = e.alarms();
        let from = cursor.risings.saturating_sub(alarms.dropped());
        m.extend(alarms.history().iter_from(from).filter_map(alarm_mark));
        cursor.risings = alarms.dropped() + alarms.history().len();
        m.sort_by(|a, b| a.t.total_cmp(&b.t));
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_since_reads_each_mark_once_and_agrees_with_the_window() {
        use crate::kinds::ControllerKind;
        use crate::{EngineConfig, Params};
        let mut s = Session::new(
            EngineConfig::new(Params::embedded("flight").expect("flight")).controller(ControllerKind::Flcu),
        );
        let mut cursor = MarkCursor::default();
        let mut seen = Vec::new();
        for (t, line) in [(0.1, "step pitch 5"), (0.3, "pump a fail"), (0.5, "tm tilt 0")] {
            s.engine_mut().run_until(t).expect("run");
            s.run_line(line).expect(line);
            s.engine_mut().run_until(t + 0.05).expect("run");
            seen.extend(s.marks_since(&mut cursor));
        }
        // A 5° step drives the spools to their stops: an alarm rising, a mark of its own.
        s.engine_mut().run_until(3.0).expect("run");
        seen.extend(s.marks_since(&mut cursor));
        assert!(s.marks_since(&mut cursor).is_empty(), "a mark read twice");
        seen.sort_by(|a, b| a.t.total_cmp(&b.t));
        assert_eq!(seen, s.marks_between(f64::NEG_INFINITY, f64::INFINITY));
        assert!(seen.iter().any(|m| m.kind == MarkKind::Fault), "{seen:?}");
        assert!(seen.iter().any(|m| m.kind == MarkKind::Alarm), "{seen:?}");
    }
}
