//! What a command from a remote console may do: the station's rules, beside the lesson's
//! (which [`Command::privilege`] and the session's authority apply to every console). One
//! exhaustive match says what each command reaches; the rules read only that, so a command
//! added to the language must be placed here before it compiles.

use std::fmt;

use crate::operation::authority::Role;
use crate::operation::command::{Command, When};
use crate::sim::pacing::Rate;

/// What a command reaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// The plant now: a command, a switch, a fault, an acknowledgement, the motor's time, a
    /// malfunction fired now. It needs the control of the session, and a lesson's briefing
    /// refuses it ([`Command::moves_the_plant`]).
    Plant,
    /// The run's course: a reset, a restore, a rewind, a load cancelled, what is armed, the
    /// lesson's start. It needs the control of the session.
    Course,
    /// How time runs (freeze, rate): the control of the session, and a served rate's cap.
    Pacing,
    /// Only what the console shows or annotates: the armed list, a snapshot's name, a mark, a
    /// chart's time, a note. Anyone commanding may.
    Look,
    /// A file named on the disk of the machine the session runs on.
    NamedFile,
    /// The session's recording (a station records every session itself).
    Recording,
    /// The run's debrief (a station writes it, over the whole run).
    Debrief,
}

impl Command {
    /// Whether it acts on the plant or its alarms now (a command, a switch, a fault, an
    /// acknowledgement, motor time): what a lesson's briefing refuses. Relative commands
    /// are resolved first.
    #[must_use]
    pub fn moves_the_plant(&self) -> bool {
        self.reach() == Reach::Plant
    }

    /// What the command reaches (see [`Reach`]).
    #[must_use]
    pub fn reach(&self) -> Reach {
        match self {
            Command::Set { .. }
            | Command::Nudge(..)
            | Command::Controller(_)
            | Command::NextController(_)
            | Command::Supply(_)
            | Command::NextSupply
            | Command::Fault(_)
            | Command::NextTorqueMotors(_)
            | Command::TogglePump(_)
            | Command::MotorTime(_)
            | Command::Acknowledge
            | Command::Arm { when: When::Now, .. } => Reach::Plant,
            Command::Reset
            | Command::Restore(_)
            | Command::Rewind(_)
            | Command::CancelLoad
            | Command::Arm { .. }
            | Command::Disarm(_)
            | Command::Start => Reach::Course,
            Command::Freeze(_) | Command::ToggleFreeze | Command::Rate(_) => Reach::Pacing,
            Command::Armed | Command::Snapshot(_) | Command::Mark(_) | Command::Seek(_) | Command::Note(_) => {
                Reach::Look
            }
            Command::Save(_) | Command::Load(_) | Command::Record(Some(_)) => Reach::NamedFile,
            Command::Record(None) | Command::StopRecording | Command::ToggleRecording => Reach::Recording,
            Command::Debrief => Reach::Debrief,
        }
    }
}

/// Why a station refuses a remote console's command.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Refusal {
    /// An observer's console commands nothing.
    Observer,
    /// The instructor has taken control of the session.
    InstructorHasControl,
    /// The trainee has control: the instructor takes it first.
    TraineeHasControl,
    /// It names a file on the station's disk.
    NamesAFile,
    /// The station records every session itself.
    StationRecords,
    /// The station writes the run's debrief.
    StationDebriefs,
    /// A served session's rate is capped (the cap, ×).
    RateCap(f64),
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::Observer => f.write_str("an observer only watches"),
            Refusal::InstructorHasControl => f.write_str("the instructor has control of this session"),
            Refusal::TraineeHasControl => {
                f.write_str("the trainee has control; take it first (the control key, c, or the take control button)")
            }
            Refusal::NamesAFile => f.write_str("names a file on the server; not from a remote console"),
            Refusal::StationRecords => f.write_str("the server records every session itself"),
            Refusal::StationDebriefs => f.write_str("the station writes the run's debrief at its end"),
            Refusal::RateCap(cap) => write!(f, "a served session runs at most at {cap}×"),
        }
    }
}

/// A station's rule for a command from a remote console: `role` is the seat's authority
/// (`None` for an observer), `instructor_has_control` who holds the session now, `max_rate`
/// the fastest rate a served session may run at. The lesson's own rules (what is the
/// instructor's) are the session's, applied after this.
///
/// # Errors
/// Why the station refuses it.
pub fn remote_rule(
    c: &Command,
    role: Option<Role>,
    instructor_has_control: bool,
    max_rate: f64,
) -> Result<(), Refusal> {
    let Some(role) = role else { return Err(Refusal::Observer) };
    let needs_control = match c.reach() {
        Reach::NamedFile => return Err(Refusal::NamesAFile),
        Reach::Recording => return Err(Refusal::StationRecords),
        Reach::Debrief => return Err(Refusal::StationDebriefs),
        Reach::Look => false,
        Reach::Pacing => {
            let too_fast = match c {
                Command::Rate(Rate::Unlimited) => true,
                Command::Rate(Rate::Factor(x)) => *x > max_rate,
                _ => false,
            };
            if too_fast {
                return Err(Refusal::RateCap(max_rate));
            }
            true
        }
        Reach::Plant | Reach::Course => true,
    };
    // The lesson's privileges (faults, the clock) are the instructor's whoever has control;
    // control decides who drives the plant among the commands a trainee may give.
    let operator_command = c.privilege().is_none();
    match role {
        Role::Trainee if operator_command && instructor_has_control && needs_control => {
            Err(Refusal::InstructorHasControl)
        }
        Role::Instructor if operator_command && !instructor_has_control && needs_control => {
            Err(Refusal::TraineeHasControl)
        }
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rule(line: &str, role: Option<Role>, instructor: bool) -> Result<(), Refusal> {
        remote_rule(&line.parse().expect(line), role, instructor, 10.0)
    }

    #[test]
    fn the_station_keeps_its_files_and_its_rate() {
        for role in [Some(Role::Trainee), Some(Role::Instructor)] {
            assert_eq!(rule("save x.toml", role, false), Err(Refusal::NamesAFile));
            assert_eq!(rule("record x.csv", role, true), Err(Refusal::NamesAFile));
            assert_eq!(rule("record", role, false), Err(Refusal::StationRecords));
            assert_eq!(rule("debrief", role, false), Err(Refusal::StationDebriefs));
        }
        assert_eq!(rule("rate max", Some(Role::Instructor), true), Err(Refusal::RateCap(10.0)));
        assert_eq!(rule("rate 20", Some(Role::Instructor), true), Err(Refusal::RateCap(10.0)));
        assert_eq!(rule("rate 2", Some(Role::Instructor), true), Ok(()));
        assert_eq!(rule("step pitch 1", None, false), Err(Refusal::Observer));
        assert_eq!(rule("armed", None, true), Err(Refusal::Observer));
    }

    #[test]
    fn control_decides_who_drives_the_plant() {
        assert_eq!(rule("step pitch 1", Some(Role::Trainee), false), Ok(()));
        assert_eq!(rule("step pitch 1", Some(Role::Trainee), true), Err(Refusal::InstructorHasControl));
        assert_eq!(rule("step pitch 1", Some(Role::Instructor), false), Err(Refusal::TraineeHasControl));
        assert_eq!(rule("step pitch 1", Some(Role::Instructor), true), Ok(()));
        // The instructor's own privileges need no control; looking needs none.
        assert_eq!(rule("pump a fail", Some(Role::Instructor), false), Ok(()));
        assert_eq!(rule("mark next", Some(Role::Instructor), false), Ok(()));
        assert_eq!(rule("armed", Some(Role::Trainee), true), Ok(()));
        // The refusal names a way to take control that exists.
        assert!(!Refusal::TraineeHasControl.to_string().contains(":take"));
    }
}
