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
//! One module per physical part ([`servovalve`], [`orifice`], [`actuator`], [`nozzle`],
//! [`flexseal`], [`torques`], [`supply`], [`axes`]) assembled in [`plant`]; then the
//! concerns that run it: [`engine`], [`controller`], [`event`], [`waveform`], [`telemetry`],
//! [`pacing`], [`scenario`], and [`params`] with [`diag`] for input files.

pub mod accuracy;
pub mod actuator;
pub mod alarms;
pub mod axes;
pub mod checks;
pub mod controller;
pub mod diag;
pub mod engine;
pub mod event;
pub mod flexseal;
pub mod flp;
pub mod lcu;
pub mod linear;
pub mod nozzle;
pub mod orifice;
pub mod pacing;
pub mod params;
pub mod plant;
pub mod scenario;
pub mod sensing;
pub mod servovalve;
pub mod session;
pub mod supply;
pub mod telemetry;
pub mod torques;
pub mod waveform;

pub use controller::{Controller, ControllerKind};
pub use engine::{Engine, EngineConfig, Halt};
pub use event::{Axis, Channel, Event};
pub use params::{Params, SupplyKind};
pub use scenario::Scenario;
pub use waveform::{Shape, Waveform};
