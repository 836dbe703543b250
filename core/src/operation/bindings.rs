//! The consoles' keys: one table of (key, what it does, help text) that the terminal and the
//! desktop console both dispatch from and both show for `?`. A key either builds a session
//! [`Command`] (the same one the command line would) or asks the face for a change of its own
//! view (charts, help, the command line), which each face carries out in its own way.

use crate::model::axes::Axis;
use crate::operation::command::Command;
use crate::sim::event::Channel;
use crate::sim::pacing::Rate;

/// A key, as both faces name it (each translates its toolkit's key into this).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Key {
    /// A printable character (its case is the shift).
    Char(char),
    /// Arrow up.
    Up,
    /// Arrow down.
    Down,
    /// Arrow left.
    Left,
    /// Arrow right.
    Right,
    /// Page up.
    PageUp,
    /// Page down.
    PageDown,
    /// Home.
    Home,
    /// End.
    End,
    /// F1.
    F1,
    /// Enter (outside the command line).
    Enter,
}

/// A change of a face's own view.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewChange {
    /// Leave the console.
    Quit,
    /// Show or hide the key help.
    ToggleHelp,
    /// Show or hide the lesson view.
    ToggleLesson,
    /// Open the command line.
    OpenCommandLine,
    /// Reset, once confirmed (a second press).
    Reset,
    /// Pause or follow the charts (the simulation runs on).
    ToggleChartPause,
    /// Scroll the paused charts by this fraction of the window (negative: back in time).
    Scroll(f64),
    /// Move the paused charts' read-out cursor by this fraction of the window.
    Cursor(f64),
    /// Charts to the start of the session.
    ChartsToStart,
    /// Charts back to live.
    ChartsToLive,
    /// The default chart window.
    DefaultWindow,
    /// Multiply the chart window.
    Zoom(f64),
    /// Autoscale or fixed ranges.
    ToggleAutoscale,
    /// Cycle the lower charts' channels.
    NextChannels,
    /// Expert view: tilt/rock commands and open loop.
    ToggleExpert,
    /// Next event-log filter.
    NextLogFilter,
    /// Scroll the event log by this many lines (positive: back to older lines).
    ScrollLog(i32),
    /// The instructor's class view and malfunction menu (a console on a server).
    ToggleClass,
    /// Follow the next (+1) or previous (−1) trainee's session (instructor, observer).
    NextTrainee(i32),
    /// The instructor takes control of the followed session, or gives it back.
    ToggleControl,
    /// The terminal's workbench: XY, spectrum and A/B cursors over the charts' window.
    ToggleWorkbench,
    /// The terminal's campaign view (a console opened with `--campaign DIR`): the FMEA
    /// worksheet, sorted and selected, the case under the selection opened by Enter.
    ToggleCampaign,
}

/// What a key does.
#[derive(Debug, Clone, PartialEq)]
pub enum Bound {
    /// A session command, as it stands.
    Command(Command),
    /// Nudge the first (pitch, or tilt in the expert view) or second (yaw, or rock) channel.
    Nudge {
        /// The second channel (yaw/rock) rather than the first.
        second: bool,
        /// Degrees.
        delta: f64,
    },
    /// The next controller (with open loop in the expert view).
    NextController,
    /// A change of the face's view.
    View(ViewChange),
}

impl Bound {
    /// The session command it stands for in a view (`expert`: tilt/rock and open loop), if
    /// it is one.
    #[must_use]
    pub fn command(&self, expert: bool) -> Option<Command> {
        match self {
            Bound::Command(c) => Some(c.clone()),
            Bound::Nudge { second, delta } => {
                let channel = match (expert, second) {
                    (false, false) => Channel::Pitch,
                    (false, true) => Channel::Yaw,
                    (true, false) => Channel::Tilt,
                    (true, true) => Channel::Rock,
                };
                Some(Command::Nudge(channel, *delta))
            }
            Bound::NextController => Some(Command::NextController(expert)),
            Bound::View(_) => None,
        }
    }
}

/// Which faces have a binding (the desktop has no read-out cursor or event-log scrolling of
/// the terminal's kind: its charts read out under the mouse and its log is a table).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Faces {
    /// Both consoles.
    Both,
    /// The terminal console only.
    Terminal,
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    /// The key.
    pub key: Key,
    /// With Shift (for keys that have no shifted character).
    pub shift: bool,
    /// What it does.
    pub bound: Bound,
    /// How the help names the key (one row may stand for a group: `1 2 3 4`).
    pub label: &'static str,
    /// What the help says, on the group's first row; empty on the others.
    pub help: &'static str,
    /// Which faces have it.
    pub faces: Faces,
}

const fn row(key: Key, bound: Bound, label: &'static str, help: &'static str) -> Binding {
    Binding { key, shift: false, bound, label, help, faces: Faces::Both }
}

const fn terminal(key: Key, bound: Bound, label: &'static str, help: &'static str) -> Binding {
    Binding { key, shift: false, bound, label, help, faces: Faces::Terminal }
}

use Bound::View as V;
use Key::Char as C;

/// Every key of the consoles, in the order the help lists them.
#[must_use]
pub fn bindings() -> Vec<Binding> {
    vec![
        row(C('?'), V(ViewChange::ToggleHelp), "?  F1", "this help (any key closes it)"),
        row(Key::F1, V(ViewChange::ToggleHelp), "", ""),
        row(Key::Enter, Bound::Command(Command::Start), "Enter", "start the lesson from its briefing"),
        row(C(':'), V(ViewChange::OpenCommandLine), ":", "command line (Enter runs, Esc cancels, ↑ ↓ recall)"),
        row(C(' '), Bound::Command(Command::ToggleFreeze), "space", "freeze / resume the simulation"),
        row(C('r'), V(ViewChange::Reset), "r", "reset to initial conditions (asks first: r again confirms)"),
        row(
            C('1'),
            Bound::Command(Command::Rate(Rate::Factor(0.1))),
            "1 2 3 4",
            "rate 0.1×, 0.5×, 1×, as fast as possible",
        ),
        row(C('2'), Bound::Command(Command::Rate(Rate::Factor(0.5))), "", ""),
        row(C('3'), Bound::Command(Command::Rate(Rate::Factor(1.0))), "", ""),
        row(C('4'), Bound::Command(Command::Rate(Rate::Unlimited)), "", ""),
        row(Key::Up, Bound::Nudge { second: false, delta: 0.5 }, "↑ ↓", "pitch command ±0.5° (tilt in expert view)"),
        row(Key::Down, Bound::Nudge { second: false, delta: -0.5 }, "", ""),
        row(
            Key::PageUp,
            Bound::Nudge { second: true, delta: 0.5 },
            "PgUp PgDn",
            "yaw command ±0.5° (rock in expert view)",
        ),
        row(Key::PageDown, Bound::Nudge { second: true, delta: -0.5 }, "", ""),
        row(
            C('c'),
            Bound::NextController,
            "c",
            "next controller: ILCU, FLCU, feedback-linearized (+ open loop, expert)",
        ),
        row(C('s'), Bound::Command(Command::NextSupply), "s", "next supply: HPU, GHU, GHU with accumulator"),
        row(
            C('t'),
            Bound::Command(Command::NextTorqueMotors(Axis::Tilt)),
            "t  T",
            "lose a torque motor on the tilt / rock servovalve (0 → 3 restores)",
        ),
        row(C('T'), Bound::Command(Command::NextTorqueMotors(Axis::Rock)), "", ""),
        row(C('f'), Bound::Command(Command::TogglePump(Axis::Tilt)), "f  F", "fail / restore pump A / B"),
        row(C('F'), Bound::Command(Command::TogglePump(Axis::Rock)), "", ""),
        row(
            C('a'),
            Bound::Command(Command::Acknowledge),
            "a",
            "acknowledge alarms (list: white on red active, black on yellow cleared but not acknowledged, red active and acknowledged)",
        ),
        terminal(
            C('l'),
            V(ViewChange::ToggleLesson),
            "l",
            "lesson view: objectives, criteria as judged, notes, armed malfunctions",
        ),
        terminal(
            C('b'),
            V(ViewChange::ToggleWorkbench),
            "b",
            "workbench: XY and spectrum of any signals, A/B cursors ( ), over the charts' window",
        ),
        terminal(
            C('o'),
            V(ViewChange::ToggleCampaign),
            "o",
            "campaign view (tvc --campaign DIR): ↑ ↓ select, s sort, Enter opens the case, its twin beside",
        ),
        row(C('w'), Bound::Command(Command::ToggleRecording), "w", "start / stop recording to CSV"),
        row(C('p'), V(ViewChange::ToggleChartPause), "p", "pause / follow the charts (the simulation runs on)"),
        terminal(
            Key::Left,
            V(ViewChange::Cursor(-0.02)),
            "← →",
            "pause the charts / move their cursor (values at it in the legends)",
        ),
        terminal(Key::Right, V(ViewChange::Cursor(0.02)), "", ""),
        Binding {
            shift: true,
            ..row(Key::Left, V(ViewChange::Scroll(-0.25)), "Shift+← →", "scroll the paused charts a quarter window")
        },
        Binding { shift: true, ..row(Key::Right, V(ViewChange::Scroll(0.25)), "", "") },
        row(Key::Home, V(ViewChange::ChartsToStart), "Home End", "charts to the session's start / back to live"),
        row(Key::End, V(ViewChange::ChartsToLive), "", ""),
        row(C('0'), V(ViewChange::DefaultWindow), "0", "default chart window (5 s, autoscale)"),
        terminal(C('g'), V(ViewChange::NextLogFilter), "g", "event log filter: all, operator actions, faults, alarms"),
        terminal(
            C('{'),
            V(ViewChange::ScrollLog(3)),
            "{ }",
            "scroll the event log back / forward (repeats are one line with a count)",
        ),
        terminal(C('}'), V(ViewChange::ScrollLog(-3)), "", ""),
        row(C('['), V(ViewChange::Zoom(0.5)), "[ ]", "narrower / wider time window (the mouse wheel too)"),
        row(C(']'), V(ViewChange::Zoom(2.0)), "", ""),
        terminal(C('z'), V(ViewChange::ToggleAutoscale), "z", "autoscale / fixed ranges"),
        row(C('v'), V(ViewChange::NextChannels), "v", "lower charts: currents & supply / spools & flows"),
        row(C('x'), V(ViewChange::ToggleExpert), "x", "expert view: tilt/rock commands, open loop"),
        row(C('.'), Bound::Command(Command::Mark(true)), ".  ,", "review: to the next / previous mark of the timeline"),
        row(C(','), Bound::Command(Command::Mark(false)), "", ""),
        row(C('k'), V(ViewChange::ToggleClass), "k", "on a server, the instructor's class and malfunction menu"),
        row(C('n'), V(ViewChange::NextTrainee(1)), "n  N", "on a server, follow the next / previous trainee"),
        row(C('N'), V(ViewChange::NextTrainee(-1)), "", ""),
        row(C('K'), V(ViewChange::ToggleControl), "K", "on a server, the instructor takes / gives back control"),
        row(C('q'), V(ViewChange::Quit), "q", "quit"),
    ]
}

/// What a key does in a face, if anything.
#[must_use]
pub fn lookup(key: Key, shift: bool, terminal_face: bool) -> Option<Bound> {
    // A character carries its own shift ('T' is Shift+t); other keys match it exactly.
    let shift = if matches!(key, Key::Char(_)) { None } else { Some(shift) };
    bindings()
        .into_iter()
        .filter(|b| terminal_face || b.faces == Faces::Both)
        .find(|b| b.key == key && shift.is_none_or(|s| s == b.shift))
        .map(|b| b.bound)
}

/// The help's rows for a face: (keys, what they do), one row per group.
#[must_use]
pub fn help(terminal_face: bool) -> Vec<(&'static str, &'static str)> {
    bindings()
        .into_iter()
        .filter(|b| !b.help.is_empty() && (terminal_face || b.faces == Faces::Both))
        .map(|b| (b.label, b.help))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_key_is_bound_twice_in_a_face() {
        let all = bindings();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert!(!(a.key == b.key && a.shift == b.shift), "{:?} bound twice", a.key);
            }
        }
    }

    #[test]
    fn every_binding_is_in_its_faces_help() {
        for terminal_face in [true, false] {
            let labels: Vec<&str> = help(terminal_face).iter().map(|(k, _)| *k).collect();
            assert!(labels.contains(&"space") && labels.contains(&"PgUp PgDn"), "{labels:?}");
            assert_eq!(labels.contains(&"g"), terminal_face, "the log filter is the terminal's");
        }
        assert_eq!(lookup(Key::Char('T'), false, false), Some(Bound::Command(Command::NextTorqueMotors(Axis::Rock))));
        assert_eq!(lookup(Key::Left, true, false), Some(Bound::View(ViewChange::Scroll(-0.25))));
        assert_eq!(lookup(Key::Left, false, false), None, "the desktop has no key cursor");
        assert_eq!(
            lookup(Key::Up, false, true).and_then(|b| b.command(true)),
            Some(Command::Nudge(Channel::Tilt, 0.5)),
            "the expert view nudges tilt"
        );
    }
}
