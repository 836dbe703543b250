//! The schedule: events waiting for their time, triggers waiting for their condition, and
//! the instructor's note on show.

use super::log::EventLog;
use crate::kinds::ControllerKind;
use crate::params::Params;
use crate::sim::engine::Commands;
use crate::sim::event::{Event, EventQueue};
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
    /// The instant of the newest firing and how many fired at it: the bound on a trigger
    /// that sets off its own condition ([`MAX_FIRINGS_AT_ONCE`]).
    instant: (f64, u32),
}

/// Firings at one instant beyond which the trigger firing is stopped, with an alarm: a chain
/// with no delay that satisfies its own condition (acknowledge on acknowledge) would
/// otherwise fire for ever inside one step. A real lesson fires a handful at once.
pub(super) const MAX_FIRINGS_AT_ONCE: u32 = 1000;

/// What a trigger's event must meet when it fires: the rule every command meets, with the
/// controller and the commands in force then.
pub(super) struct FireRule<'a> {
    pub(super) params: &'a Params,
    pub(super) controller: ControllerKind,
    pub(super) commands: &'a Commands,
}

impl FireRule<'_> {
    fn check(&self, event: &Event) -> Result<(), String> {
        let Event::Command { channel, waveform } = event.inner() else { return Ok(()) };
        let others = crate::sim::command_rule::other_peaks(self.params, *channel, |ch| *self.commands.get(ch));
        crate::sim::command_rule::check_command(self.params, self.controller, *channel, waveform, false, others)
            .map_err(|e| format!("{}: {}", e.field, e.message))
    }
}

/// What a round of firings asks of the engine.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
#[must_use]
pub(super) struct Fired {
    /// A trigger was stopped for firing without end at one instant.
    pub(super) cycle_stopped: bool,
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
    pub(super) fn occurred(&mut self, t: f64, what: &Occurrence, log: &mut EventLog, rule: &FireRule<'_>) -> Fired {
        let mut fired = Fired::default();
        if self.triggers.is_empty() {
            return fired;
        }
        // Fired in order; a trigger's own event goes to the queue, so firing one
        // changes no other's condition within this call.
        for i in 0..self.triggers.len() {
            if self.triggers[i].on_occurrence(t, what) {
                fired.cycle_stopped |= self.fire(i, t, log, rule);
            }
        }
        fired
    }

    /// A sample was logged at `t`: the triggers waiting on a signal look at it.
    #[inline(always)]
    pub(super) fn sampled(&mut self, t: f64, sample: &Sample, log: &mut EventLog, rule: &FireRule<'_>) -> Fired {
        let mut fired = Fired::default();
        if !self.triggers.is_empty() {
            let row = sample.values();
            // Fired in order, as in `occurred`.
            for i in 0..self.triggers.len() {
                if self.triggers[i].on_sample(t, &row) {
                    fired.cycle_stopped |= self.fire(i, t, log, rule);
                }
            }
        }
        fired
    }

    /// Fire trigger `i` at `t`: its event queued if it meets the rule now, refused (and
    /// logged) if not; stopped if it has fired without end at this instant (returns true).
    fn fire(&mut self, i: usize, t: f64, log: &mut EventLog, rule: &FireRule<'_>) -> bool {
        self.instant = if self.instant.0 == t { (t, self.instant.1 + 1) } else { (t, 1) };
        let trigger = &mut self.triggers[i];
        if self.instant.1 > MAX_FIRINGS_AT_ONCE {
            trigger.stop();
            log.push((
                t,
                format!(
                    "trigger #{} stopped: more than {MAX_FIRINGS_AT_ONCE} firings at {t:.3} s, its event sets off \
                     its own condition ({})",
                    trigger.id(),
                    trigger.condition
                ),
            ));
            return true;
        }
        trigger.fired += 1;
        let (at, event) = trigger.event_at(t);
        if let Err(why) = rule.check(&event) {
            log.push((t, format!("refused (trigger #{}): {event} — {why}", trigger.id())));
            return false;
        }
        log.push((t, format!("trigger fired ({}): {event} at {at:.3} s", trigger.condition)));
        self.events.push(at, event);
        false
    }
}
