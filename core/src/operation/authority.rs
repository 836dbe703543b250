//! Who may do what in a lesson: the trainee flies the vehicle and answers the failures; the
//! instructor makes the failures, runs the clock and the lesson. Every command a session
//! executes carries its author, and a lesson says which of the instructor's privileges it
//! lends the trainee (a practice lesson may allow freeze, say).

use std::fmt;

/// Who issued a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The trainee at the console: commands, switches, acknowledgements.
    Trainee,
    /// The instructor: everything, and what the trainee does is judged, not what the
    /// instructor does.
    Instructor,
}

impl Role {
    /// The word the event log and the screens use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Role::Trainee => "trainee",
            Role::Instructor => "instructor",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What is the instructor's in a lesson, as a lesson file names it in `trainee_may`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Privilege {
    /// Inject a fault or repair one (pumps, torque motors, transducers), or move motor time.
    Faults,
    /// Arm, disarm and list malfunctions.
    Arming,
    /// Freeze and resume the simulation.
    Freeze,
    /// Change the simulation rate.
    Rate,
    /// Take snapshots, restore them, rewind.
    Rewind,
    /// Reset the lesson or load another session.
    LessonControl,
    /// Write a note in the log.
    Notes,
}

impl Privilege {
    /// Every privilege, in the order the help lists them.
    pub const ALL: [Privilege; 7] = [
        Privilege::Faults,
        Privilege::Arming,
        Privilege::Freeze,
        Privilege::Rate,
        Privilege::Rewind,
        Privilege::LessonControl,
        Privilege::Notes,
    ];

    /// Its name in a lesson file.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Privilege::Faults => "faults",
            Privilege::Arming => "arming",
            Privilege::Freeze => "freeze",
            Privilege::Rate => "rate",
            Privilege::Rewind => "rewind",
            Privilege::LessonControl => "lesson_control",
            Privilege::Notes => "notes",
        }
    }

    /// The privilege of this name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// Why a trainee may not, in words for the refusal.
    #[must_use]
    pub fn reason(self) -> &'static str {
        match self {
            Privilege::Faults => "faults and their repair are the instructor's",
            Privilege::Arming => "armed malfunctions are the instructor's",
            Privilege::Freeze => "freezing the simulation is the instructor's",
            Privilege::Rate => "the simulation rate is the instructor's",
            Privilege::Rewind => "snapshots, restores and rewinds are the instructor's",
            Privilege::LessonControl => "resetting or loading is the instructor's",
            Privilege::Notes => "notes are the instructor's",
        }
    }
}

impl fmt::Display for Privilege {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::operation::command::Command;

    #[test]
    fn every_privilege_reads_back_from_its_name() {
        for p in Privilege::ALL {
            assert_eq!(Privilege::from_name(p.name()), Some(p));
        }
        assert_eq!(Privilege::from_name("everything"), None);
    }

    #[test]
    fn the_trainees_own_commands_need_no_privilege() {
        for line in ["step pitch 1", "controller ilcu", "supply ghu", "ack", "nudge pitch 0.1"] {
            let c: Command = line.parse().expect(line);
            assert_eq!(c.privilege(), None, "{line}");
        }
        for (line, p) in [
            ("pump a fail", Privilege::Faults),
            ("pump a ok", Privilege::Faults),
            ("freeze", Privilege::Freeze),
            ("rate 0.5", Privilege::Rate),
            ("rewind 5", Privilege::Rewind),
            ("reset", Privilege::LessonControl),
            ("disarm 1", Privilege::Arming),
        ] {
            let c: Command = line.parse().expect(line);
            assert_eq!(c.privilege(), Some(p), "{line}");
        }
    }
}
