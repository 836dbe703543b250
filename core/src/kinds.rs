//! The kinds that parameter files, events and commands name: which controller runs and
//! which supply feeds the actuators. They sit on the ground floor so that every layer above
//! (the parameters, the engine's events, the operator's commands) can name them.

use serde::{Deserialize, Serialize};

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
    /// Feedback-linearized state feedback with a disturbance observer (Chapter 4, redesigned).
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

    /// Whether the controller is a sampled-data one whose output is held between its samples
    /// (the feedback-linearized controller's DAC at its fixed 200 µs): the engine then holds
    /// its current whatever the scheme. The others stand for analog units, whose current a
    /// first-order hold follows better than a held one.
    #[must_use]
    pub fn holds_its_output(self) -> bool {
        matches!(self, ControllerKind::FeedbackLinearized)
    }

    /// Parse a name (as in files; `flp` is accepted for the feedback-linearized controller).
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "flp" | "fl" => Some(ControllerKind::FeedbackLinearized),
            _ => Self::ALL.into_iter().find(|k| k.name() == s),
        }
    }
}

/// Which hydraulic supply feeds the actuators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SupplyKind {
    /// Two flight HPUs, one per actuator, with the pressure selector valve.
    Hpu,
    /// Two ground hydraulic units without accumulator, one per actuator.
    Ghu,
    /// One ground unit with accumulator: a single source, unlimited flow.
    GhuAccumulator,
}

impl SupplyKind {
    /// Every supply, in operator order.
    pub const ALL: [SupplyKind; 3] = [SupplyKind::Hpu, SupplyKind::Ghu, SupplyKind::GhuAccumulator];

    /// Name as written in files and commands.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SupplyKind::Hpu => "hpu",
            SupplyKind::Ghu => "ghu",
            SupplyKind::GhuAccumulator => "ghu_accumulator",
        }
    }
}
