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
    /// Chamber pressures `[P1, P2]` of tilt and rock, psi (the feedback-linearized controller
    /// takes them as measured, Sec 4.5).
    pub chambers: [[f64; 2]; 2],
}

/// A controller of the two actuators.
pub trait Controller: Send {
    /// Which controller this is.
    fn kind(&self) -> ControllerKind;
    /// Servovalve currents (mA) for this step; the engine limits them to ±`lcu.current_limit`.
    fn update(&mut self, input: &ControlInput) -> [f64; 2];
    /// Forget internal state (filters, integrators).
    fn reset(&mut self) {}
    /// Start from the present measurements as if they had been held for long: every filter at
    /// its steady state for them. Called when the controller takes over while running, so
    /// that its first output comes from settled filters rather than from zero (bumpless
    /// transfer; the engine also blends the current over `lcu.transfer_time`).
    fn init(&mut self, _input: &ControlInput) {}
}

/// The controllers the engine can run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Currents commanded directly (mA waveforms on the tilt/rock current channels).
    OpenLoop,
    /// `I = Kp·(θcmd − θ)`, for smoke tests.
    Proportional,
    /// Interim loop closure unit: notch and feedback lead (Sec 2.6).
    Ilcu,
    /// Flight loop closure unit: dynamic pressure feedback and outer lead (Sec 3.6).
    Flcu,
    /// Feedback-linearized pole placement with a reduced-order observer (Chapter 4).
    FeedbackLinearized,
}

impl ControllerKind {
    /// Every controller, in operator order.
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::OpenLoop,
        ControllerKind::Proportional,
        ControllerKind::Ilcu,
        ControllerKind::Flcu,
        ControllerKind::FeedbackLinearized,
    ];

    /// The three loop closure designs of the thesis.
    pub const LOOP_CLOSURE: [ControllerKind; 3] =
        [ControllerKind::Ilcu, ControllerKind::Flcu, ControllerKind::FeedbackLinearized];

    /// Name as written in scenario files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::OpenLoop => "open_loop",
            ControllerKind::Proportional => "proportional",
            ControllerKind::Ilcu => "ilcu",
            ControllerKind::Flcu => "flcu",
            ControllerKind::FeedbackLinearized => "feedback_linearized",
        }
    }

    /// Parse a name (as in files; `flp` is accepted for the feedback-linearized controller).
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "flp" | "fl" => Some(ControllerKind::FeedbackLinearized),
            _ => Self::ALL.into_iter().find(|k| k.name() == s),
        }
    }

    /// Build this controller for a parameter set at engine step `dt`.
    #[must_use]
    pub fn build(self, params: &Params, dt: f64) -> Box<dyn Controller> {
        match self {
            ControllerKind::OpenLoop => Box::new(OpenLoop),
            ControllerKind::Proportional => Box::new(Proportional { gain: params.lcu.proportional_gain }),
            ControllerKind::Ilcu => Box::new(crate::lcu::Ilcu::new(params, dt)),
            ControllerKind::Flcu => Box::new(crate::lcu::Flcu::new(params, dt)),
            ControllerKind::FeedbackLinearized => Box::new(crate::flp::FeedbackLinearized::new(params, dt)),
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
