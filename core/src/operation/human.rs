//! The human a lesson is timed for: how long a trainee takes to see a cue, choose and type.
//!
//! Every timed criterion of a lesson measures from a cue the trainee can perceive (the
//! lesson's start after the briefing, an alarm, a fault shown), and its window must hold a
//! person's answer: the reaction to the cue, a choice where the action is one of several,
//! and the keys of the answer at a typing rate. The lesson lint (`tvc lint`) times a
//! human-paced answer by these figures and a shipped lesson must pass it; the grader flags
//! an answer quicker than anyone reacts. The figures and their sources are rows of
//! `docs/assumptions.md`.

use crate::operation::bindings::{Bound, bindings};
use crate::operation::command::Command;

/// From a cue to the first key, s: seeing an alarm or a note and knowing that it asks
/// something of you (a simple visual reaction is about 0.25 s; reading what rose takes the
/// rest).
pub const REACTION: f64 = 1.0;

/// Added where the answer is one of several (which supply, which controller), s: a choice
/// reaction grows with the alternatives (Hick's law), about a second for a few of them.
pub const CHOICE: f64 = 1.0;

/// Keys a trainee types per second on the command line: 40 words a minute of five
/// characters and a space, an ordinary typist's pace, slower than the practised 10 keys a
/// second a tester measured.
pub const KEYS_PER_SECOND: f64 = 3.0;

/// Quicker than this after its cue, an answer was not a reaction to it, s (the fastest
/// simple visual reactions are about 0.15 s): anticipation, or a script.
pub const REACTION_FLOOR: f64 = 0.15;

/// The same action again within this long is a key pressed twice, not a new decision, s.
pub const REPEAT: f64 = 1.0;

/// The keys that give `c`: one where a key of the bindings table gives exactly that command,
/// else the command line's `:`, the command's text and Enter.
#[must_use]
pub fn keys_for(c: &Command) -> usize {
    let bound = bindings().iter().any(|b| matches!(&b.bound, Bound::Command(k) if k == c));
    if bound { 1 } else { c.to_string().chars().count() + 2 }
}

/// How long a person takes from the cue to the answer `c` in force: the reaction, the
/// choice where `choice`, and its keys typed, s.
#[must_use]
pub fn answer_time(c: &Command, choice: bool) -> f64 {
    REACTION + if choice { CHOICE } else { 0.0 } + keys_for(c) as f64 / KEYS_PER_SECOND
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_bound_key_is_one_key_and_a_typed_command_its_text_with_colon_and_enter() {
        // `a` acknowledges: a reaction and one key.
        assert_eq!(keys_for(&Command::Acknowledge), 1);
        assert!((answer_time(&Command::Acknowledge, false) - (1.0 + 1.0 / 3.0)).abs() < 1e-12);
        // `:step rock 0.3⏎`: 13 characters, the colon and Enter.
        let step: Command = "step rock 0.3".parse().unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(keys_for(&step), 15);
        assert!((answer_time(&step, false) - 6.0).abs() < 1e-12);
        let ghu: Command = "supply ghu".parse().unwrap_or_else(|e| panic!("{e}"));
        assert!((answer_time(&ghu, true) - (2.0 + 12.0 / 3.0)).abs() < 1e-12);
    }
}
