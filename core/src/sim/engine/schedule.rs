//! The schedule: events waiting for their time, triggers waiting for their condition, and
//! the instructor's note on show.

use super::log::EventLog;
use crate::sim::event::EventQueue;
use crate::sim::telemetry::Sample;
use crate::sim::trigger::{Occurrence, Trigger};

/// What is due: timed events, armed triggers, the last note shown.
#[derive(Debug, Clone, Default)]
pub(super) struct Schedule {
    pub(super) events: EventQueue,
    /// Armed or spent, in the order armed.
    pub(super) triggers: Vec<Trigger>,
    pub(super) note_shown: Option<(f64, String)>,
    /// The identifier the next trigger armed gets.
    pub(super) next_id: usize,
}

impl Schedule {
    /// Back to t = 0: nothing pending, no note, every trigger armed again.
    pub(super) fn reset(&mut self) {
        self.events.clear();
        self.note_shown = None;
        for trigger in &mut self.triggers {
            trigger.rearm();
        }
    }

    /// Something happened at `t` that a trigger may wait for.
    pub(super) fn occurred(&mut self, t: f64, what: &Occurrence, log: &mut EventLog) {
        if self.triggers.is_empty() {
            return;
        }
        // Fired in order; a trigger's own event goes to the queue, so firing one
        // changes no other's condition within this call.
        for i in 0..self.triggers.len() {
            if self.triggers[i].on_occurrence(t, what) {
                self.fire(i, t, log);
            }
        }
    }

    /// A sample was logged at `t`: the triggers waiting on a signal look at it.
    #[inline(always)]
    pub(super) fn sampled(&mut self, t: f64, sample: &Sample, log: &mut EventLog) {
        if !self.triggers.is_empty() {
            let row = sample.values();
            // Fired in order, as in `occurred`.
            for i in 0..self.triggers.len() {
                if self.triggers[i].on_sample(t, &row) {
                    self.fire(i, t, log);
                }
            }
        }
    }

    fn fire(&mut self, i: usize, t: f64, log: &mut EventLog) {
        let trigger = &mut self.triggers[i];
        trigger.fired += 1;
        let (at, event) = trigger.event_at(t);
        log.push((t, format!("trigger fired ({}): {event} at {at:.3} s", trigger.condition)));
        self.events.push(at, event);
    }
}
