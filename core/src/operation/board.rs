//! The board: everything a console draws of a session except its charts, as one value.
//!
//! Both consoles draw from a [`SessionView`]: the chart history, the event log, the parameters and
//! the [`Board`]. A session on this machine is a view ([`Session::board_for`] fills the board
//! for a role); a session on a server is another (the network client keeps the board, history
//! and log the server sends). So a console attached to a remote session looks and behaves as
//! on a local one, and the board is what crosses the network: plain data, serde, no engine.
//! What a role may not see never enters its board (a trainee's has no armed list, no
//! instructor's notes, no scenario description).

use serde::{Deserialize, Serialize};

use crate::kinds::{ControllerKind, SupplyKind};
use crate::operation::authority::Role;
use crate::operation::grading::Verdict;
use crate::operation::session::{RunState, Session, Timeline};
use crate::params::Params;
use crate::sim::chunked::Chunked;
use crate::sim::event::Channel;
use crate::sim::history::History;
use crate::sim::waveform::Waveform;

/// One alarm as a list shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlarmLine {
    /// When it rose, s.
    pub raised: f64,
    /// What, in words.
    pub kind: String,
    /// Its condition holds now.
    pub active: bool,
    /// Acknowledged.
    pub acknowledged: bool,
}

/// The scenario a session runs, as its status shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioLine {
    /// Its name.
    pub name: String,
    /// Its description (empty on a trainee's board in a lesson: it may tell the schedule).
    pub description: String,
    /// Its duration, s.
    pub duration: f64,
    /// The end has been reached.
    pub ended: bool,
}

/// A lesson as its briefing and lesson view show it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LessonLine {
    /// Title.
    pub title: String,
    /// Objectives, in the trainee's words.
    pub objectives: Vec<String>,
    /// What is graded: each goal in words and whether it is optional.
    pub goals: Vec<(String, bool)>,
    /// The instructor's notes (empty on a trainee's board).
    pub instructor_notes: Vec<String>,
}

/// Everything a console shows of a session but the charts and the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Board {
    /// Simulated time, s.
    pub time: f64,
    /// Running, frozen, halted or on the briefing.
    pub run_state: RunState,
    /// Why the engine halted, when it has.
    pub halt: Option<String>,
    /// The pacing rate in words (`1×`, `max`).
    pub rate: String,
    /// The last tick's lag behind the wall clock, ms.
    pub lag_ms: f64,
    /// The parameter set's name.
    pub params_name: String,
    /// The gimbal limit, deg (the piston's half stroke over the arm at centre).
    pub gimbal_limit_deg: f64,
    /// The controller in the loop.
    pub controller: ControllerKind,
    /// The hydraulic supply: its kind, routing, pumps and what it delivers.
    pub supply: SupplyBoard,
    /// The transducers: their faults and the last votes.
    pub sensing: SensingBoard,
    /// Rows recorded so far, while recording.
    pub recorded_rows: u64,
    /// Working torque motors per servovalve.
    pub torque_motors: [u8; 2],
    /// The motor is firing (else a test stand's idle motor).
    pub motor_firing: bool,
    /// Motor time, s.
    pub motor_time: f64,
    /// The command on each channel, in [`Channel::ALL`] order.
    pub commands: [Waveform; 6],
    /// The latched alarms, in the order they rose.
    pub alarms: Vec<AlarmLine>,
    /// Alarms not yet acknowledged.
    pub unacknowledged: usize,
    /// The recording's path, while recording.
    pub recording: Option<String>,
    /// The note on show, with its time.
    pub note: Option<(f64, String)>,
    /// The authority this board was filled for.
    pub role: Role,
    /// The training around the run: trainee, scenario, lesson and its grading, the schedule.
    pub course: CourseBoard,
    /// The session's newest message line.
    pub message: Option<String>,
    /// Who commands the session now, on a shared one (`trainee`, `instructor (taken)`).
    pub control: Option<String>,
    /// What this role may not do here (a trainee in a lesson, or at a served session): a
    /// console greys those controls out rather than offer what will be refused.
    pub withheld: Vec<crate::Privilege>,
}

/// The hydraulic supply as a board shows it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupplyBoard {
    /// The supply feeding the actuators.
    pub kind: SupplyKind,
    /// The selector valve's routing in words.
    pub route: String,
    /// Failed pumps (tilt's A, rock's B).
    pub pump_failed: [bool; 2],
    /// What feeds each actuator (the selector valve's routing).
    pub routing: [crate::model::supply::Feed; 2],
    /// Each actuator's supply pressure at the last step, psi.
    pub psi: [f64; 2],
    /// Each actuator's supply flow at the last step, cis.
    pub cis: [f64; 2],
}

/// The transducer triplexes as a board shows them: per axis (tilt, rock) and transducer
/// (position, pressure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensingBoard {
    /// Each channel's fault.
    pub channel_faults: [[[Option<crate::control::sensing::SensorFault>; 3]; 2]; 2],
    /// Each channel disagreeing with the mid value at the last vote.
    pub disagreeing: [[[bool; 3]; 2]; 2],
    /// The mid value the last vote selected (deg, psi).
    pub voted: [[f64; 2]; 2],
    /// Failed transducers, a line per triplex with a fault (`tilt position ok/stuck/ok`).
    pub transducer_faults: Vec<String>,
}

impl SensingBoard {
    /// The engine's triplexes: faults and last votes, and a line per triplex with a fault.
    fn of(e: &crate::sim::engine::Engine) -> Self {
        use crate::control::sensing::Transducer::{Position, Pressure};
        use crate::model::axes::Axis;
        let axes = [Axis::Tilt, Axis::Rock];
        let channel_faults = axes.map(|a| [Position, Pressure].map(|k| e.sensors().triplex(a.index(), k).faults()));
        let mut transducer_faults = Vec::new();
        for (axis, faults) in axes.iter().zip(&channel_faults) {
            for (kind, f) in [Position, Pressure].iter().zip(faults) {
                if f.iter().any(Option::is_some) {
                    let list: Vec<&str> = f.iter().map(|f| f.map_or("ok", |x| x.name())).collect();
                    transducer_faults.push(format!("{} {} {}", axis.name(), kind.name(), list.join("/")));
                }
            }
        }
        Self {
            channel_faults,
            disagreeing: axes.map(|a| [Position, Pressure].map(|k| e.vote(a, k).disagreeing)),
            voted: axes.map(|a| [Position, Pressure].map(|k| e.vote(a, k).selected)),
            transducer_faults,
        }
    }
}

/// The training around a run as a board shows it: who, what scenario and lesson, how it is
/// graded so far, and (for a role that sees it) the schedule.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CourseBoard {
    /// Whether it shows the schedule (armed malfunctions, the instructor's notes).
    pub sees_schedule: bool,
    /// The trainee's name.
    pub trainee: Option<String>,
    /// The scenario.
    pub scenario: Option<ScenarioLine>,
    /// The lesson.
    pub lesson: Option<LessonLine>,
    /// The lesson's criteria as they stand: the summary line and the verdict.
    pub criteria: Option<Vec<(String, Verdict)>>,
    /// The lesson's outcome, when it is over.
    pub outcome: Option<(bool, String)>,
    /// The armed malfunctions with their identifiers (empty unless the schedule is seen).
    pub armed: Vec<(usize, String)>,
}

impl Board {
    /// The command on a channel.
    #[must_use]
    pub fn command(&self, c: Channel) -> &Waveform {
        &self.commands[c as usize]
    }
}

/// What a console draws from: a session here, or one on a server.
pub trait SessionView {
    /// The board, filled now.
    fn board(&self) -> Board;
    /// The chart history.
    fn history(&self) -> &History;
    /// The event log, as this view may see it.
    fn event_log(&self) -> &Chunked<(f64, String)>;
    /// The parameters the session runs on.
    fn params(&self) -> &Params;
    /// A review's whole run, when this is one.
    fn timeline(&self) -> Option<&Timeline> {
        None
    }
    /// The charts' marks (faults, operator actions, alarm risings) from `t0` to `t1`.
    fn marks_between(&self, t0: f64, t1: f64) -> Vec<crate::marks::Mark>;
}

impl Session {
    /// The board as a console with `role`'s authority sees it.
    #[must_use]
    pub fn board_for(&self, role: Role) -> Board {
        let e = self.engine();
        let sees_schedule = self.sees_schedule_as(role);
        let mut alarms: Vec<AlarmLine> = e
            .alarms()
            .list()
            .iter()
            .map(|a| AlarmLine {
                raised: a.raised,
                kind: a.kind.to_string(),
                active: a.active,
                acknowledged: a.acknowledged,
            })
            .collect();
        alarms.sort_by(|a, b| a.raised.total_cmp(&b.raised));
        let lesson = self.lesson();
        Board {
            time: e.time(),
            run_state: self.run_state(),
            halt: e.halt().map(ToString::to_string),
            rate: self.pacer().rate().to_string(),
            lag_ms: self.last_report().lag * 1e3,
            params_name: e.params().name.clone(),
            gimbal_limit_deg: e.plant().gimbal_limit_deg(),
            controller: e.controller_kind(),
            supply: SupplyBoard {
                kind: e.supply().kind,
                route: e.supply().describe(),
                pump_failed: e.supply().pump_failed,
                routing: e.supply().routing(),
                psi: e.supply_reading().pressure,
                cis: e.supply_reading().flow,
            },
            sensing: SensingBoard::of(e),
            recorded_rows: e.recording().map_or(0, |r| r.rows()),
            torque_motors: e.faults().torque_motors,
            motor_firing: e.params().torques.motor_firing,
            motor_time: e.motor_time(),
            commands: e.commands().waveforms,
            unacknowledged: e.alarms().unacknowledged(),
            alarms,
            recording: e.recording().map(|r| r.path().display().to_string()),
            note: e.note_shown().cloned(),
            role,
            course: CourseBoard {
                sees_schedule,
                trainee: self.trainee().map(str::to_string),
                scenario: self.scenario().map(|s| ScenarioLine {
                    name: s.name.clone(),
                    description: if sees_schedule { s.description.clone() } else { String::new() },
                    duration: s.duration,
                    ended: s.ended,
                }),
                lesson: lesson.map(|l| LessonLine {
                    title: l.title.clone(),
                    objectives: l.objectives.clone(),
                    goals: l.criteria.iter().map(|c| (c.goal.to_string(), c.optional)).collect(),
                    instructor_notes: if sees_schedule { l.instructor_notes.clone() } else { Vec::new() },
                }),
                criteria: self.grader().map(|g| g.criteria().iter().map(|c| (c.summary(), c.verdict)).collect()),
                outcome: self.lesson_outcome(),
                armed: if sees_schedule {
                    self.armed().into_iter().map(|(n, t)| (n, t.to_string())).collect()
                } else {
                    Vec::new()
                },
            },
            message: self.messages().back().cloned(),
            control: None,
            withheld: crate::Privilege::ALL.into_iter().filter(|p| !self.may(role, *p)).collect(),
        }
    }
}

impl SessionView for Session {
    fn board(&self) -> Board {
        self.board_for(self.role())
    }

    fn history(&self) -> &History {
        Session::history(self)
    }

    fn event_log(&self) -> &Chunked<(f64, String)> {
        self.engine().event_log()
    }

    fn params(&self) -> &Params {
        self.engine().params()
    }

    fn timeline(&self) -> Option<&Timeline> {
        Session::timeline(self)
    }

    fn marks_between(&self, t0: f64, t1: f64) -> Vec<crate::marks::Mark> {
        Session::marks_between(self, t0, t1)
    }
}
