//! Controllers: what turns commands and measurements into servovalve currents.
//!
//! The engine calls one controller per step through the [`Controller`] trait, with the
//! commands already rotated to tilt/rock. This module ships the open-loop controller (the
//! current is the commanded waveform, for plant characterization) and a plain proportional
//! position loop for smoke tests; the loop closure units plug in beside them.

use serde::{Deserialize, Serialize};

use crate::params::Params;

/// What a controller sees at one step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControlInput {
    /// Time, s.
    pub t: f64,
    /// Step, s.
    pub dt: f64,
    /// Commanded tilt/rock angle, deg.
    pub angle_command: [f64; 2],
    /// Commanded tilt/rock current (open loop), mA.
    pub current_command: [f64; 2],
    /// Measured tilt/rock angle, deg.
    pub angle: [f64; 2],
    /// Measured tilt/rock differential pressure P1 − P2, psi.
    pub pressure: [f64; 2],
}

/// A controller of the two actuators.
pub trait Controller: Send {
    /// Which controller this is.
    fn kind(&self) -> ControllerKind;
    /// Servovalve currents (mA) for this step; the engine limits them to ±`lcu.current_limit`.
    fn update(&mut self, input: &ControlInput) -> [f64; 2];
    /// Forget internal state (filters, integrators).
    fn reset(&mut self) {}
}

/// The controllers the engine can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Currents commanded directly (mA waveforms on the tilt/rock current channels).
    OpenLoop,
    /// `I = Kp·(θcmd − θ)`, for smoke tests.
    Proportional,
}

impl ControllerKind {
    /// Every controller, in operator order.
    pub const ALL: [ControllerKind; 2] = [ControllerKind::OpenLoop, ControllerKind::Proportional];

    /// Name as written in scenario files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::OpenLoop => "open_loop",
            ControllerKind::Proportional => "proportional",
        }
    }

    /// Build this controller for a parameter set.
    #[must_use]
    pub fn build(self, params: &Params) -> Box<dyn Controller> {
        match self {
            ControllerKind::OpenLoop => Box::new(OpenLoop),
            ControllerKind::Proportional => Box::new(Proportional { gain: params.lcu.proportional_gain }),
        }
    }
}

/// Open loop: the servovalve current is the commanded current.
#[derive(Debug, Clone, Copy, Default)]
pub struct OpenLoop;

impl Controller for OpenLoop {
    fn kind(&self) -> ControllerKind {
        ControllerKind::OpenLoop
    }
    fn update(&mut self, input: &ControlInput) -> [f64; 2] {
        input.current_command
    }
}

/// Proportional position loop, gain in mA/deg.
#[derive(Debug, Clone, Copy)]
pub struct Proportional {
    /// Gain Kp, mA/deg.
    pub gain: f64,
}

impl Controller for Proportional {
    fn kind(&self) -> ControllerKind {
        ControllerKind::Proportional
    }
    fn update(&mut self, input: &ControlInput) -> [f64; 2] {
        [0, 1].map(|i| self.gain * (input.angle_command[i] - input.angle[i]))
    }
}
