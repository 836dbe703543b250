//! # tvc-core: the Titan IV SRMU thrust vector control model and engine
//!
//! The nonlinear two-axis model of Jung (MIT, 1993), Chapter 2, as pinned by
//! `model-decisions.md`, stepped in real time or as fast as possible, with no user interface.
//! The terminal and desktop consoles are faces on this crate; they translate input and draw.
//!
//! ## Conventions (one place for all of them)
//!
//! - **Units**: inches, pounds-force, seconds and **radians** inside; degrees at the operator
//!   and in telemetry. Coefficients the thesis gives per degree (Ks, σ, aerotorque and
//!   heat-shield rates) are stored per degree in parameter files and converted with 180/π.
//!   Pressures psi (gauge), flows in³/s (cis), currents mA, spool and piston in inches.
//! - **Signs**: positive current → positive spool → flow into chamber 1 → positive
//!   `P1 − P2` → positive piston extension → positive nozzle angle. All feedback subtracts.
//! - **Axes**: tilt (index 0) and rock (index 1) actuators, turned by φ from pitch and yaw.
//! - **Time**: the engine's time is a step count times `dt`; the core never reads the wall
//!   clock or a global random source, so a run is bit-for-bit repeatable.
//!
//! ## Layout
//!
//! Floors, bottom first; a module uses its own floor and those below (ARCHITECTURE.md;
//! `tests/layers.rs` enforces it):
//!
//! - [`diag`] and [`kinds`]: file/line/field errors; the controller and supply kinds.
//! - [`params`] and [`requirements`]: the parameter files; the Sec 2.8 step criteria.
//! - [`model`]: the physical parts, one module each (servovalve, orifice, actuator, nozzle,
//!   flexseal, torques, supply, axes), assembled in [`model::plant`].
//! - [`linear`]: state space, transfer functions, filters, frequency response, the thesis'
//!   linear model.
//! - [`control`]: the [`Controller`] interface, the loop closure units, the
//!   feedback-linearized controller and the triplex sensing they read through.
//! - `sim` (private; its face re-exported here): the fixed-step [`Engine`] with its
//!   [`Event`]s, command [`Waveform`]s, [`telemetry`], [`alarms`], [`history`] and [`pacing`]
//!   against a wall clock the face hands in.
//! - `operation` (private; its face re-exported here): the command language ([`Command`]),
//!   the operator [`Session`] both consoles drive through [`bindings`], [`Scenario`] files,
//!   [`grading`], the event [`log`] and [`replay`].
//! - [`analysis`]: requirement checks on the engine, the analysis report, dispersion, the
//!   accuracy study.

// Every type the public API hands out can be named by its user.
#![warn(unnameable_types)]

pub mod analysis;
pub mod control;
pub mod diag;
pub mod kinds;
pub mod linear;
pub mod model;
mod operation;
pub mod params;
pub mod requirements;
mod sim;

// The public surface: the toolbox floors above are public modules; the engine and the
// session floors are private, and what a face, an example or a script needs of them is
// re-exported here, so their internals stay inside the crate.
pub use control::controller::Controller;
pub use diag::overrides::Override;
pub use kinds::{ControllerKind, SupplyKind};
pub use model::axes::Axis;
pub use operation::authority::{Privilege, Role};
pub use operation::board::{Board, SessionView};
pub use operation::command::{
    Command, CommandError, Effect, FORMS, Fault, Form, MAX_LINE, Outcome, When, malfunctions,
};
pub use operation::grading::{Figure, Graded, Grader, Verdict};
pub use operation::open::Opening;
pub use operation::recall::Recall;
pub use operation::remote::{Reach, Refusal, remote_rule};
pub use operation::scenario::{
    Lesson, SavedAttempt, SavedRun, Scenario, check_timing, max_supported_dt, write_toml as write_scenario,
};
pub use operation::session::{
    Attempt, CHECKPOINT_EVERY, DebriefJob, DebriefWriter, Kept, LINE_HISTORY, REWIND_INTERVAL, REWIND_POINTS, RunState,
    RunWatcher, ScenarioInfo, Session,
};
pub use operation::{bindings, board, grading, human, lint, log, marks, regrade, replay};
pub use params::Params;

/// Review of a saved run: its timeline of marks and the whole chart history
/// ([`Session::review`]).
pub mod review {
    pub use crate::operation::session::{MarkKind, Timeline, TimelineMark, VERDICT_LOOK};
}
pub use sim::alarms::{self, Alarm, AlarmKind, Alarms};
pub use sim::chunked::Chunked;
pub use sim::command_rule;
pub use sim::engine::{
    Commands, DEFAULT_DT, DEFAULT_LOG_INTERVAL, DEFAULT_RING, Engine, EngineConfig, Faults, Halt, LOG_KEPT, RunStats,
    Snapshot,
};
pub use sim::event::{Channel, Event};
pub use sim::scheme::Scheme;
pub use sim::trigger::{Condition, OperatorAction, Repeat, Trigger};
pub use sim::waveform::{Shape, Waveform};
pub use sim::{history, pacing, telemetry};
