//! The two controllers that are not loop closure designs: open loop (the current is the
//! commanded waveform, for plant characterization) and a plain proportional position loop
//! for smoke tests.

use super::controller::{ControlInput, Controller};
use crate::kinds::ControllerKind;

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
