//! Controllers: what turns commands and measurements into servovalve currents.
//!
//! The engine calls one controller per step through the [`Controller`] trait, with the
//! commands already rotated to tilt/rock. This module holds only the interface: what a
//! controller sees, what it returns, and the names of the designs; the designs live beside it
//! and [`super::build`] picks one.

use crate::kinds::ControllerKind;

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

/// A copy of a boxed controller with all its state (filters, observers): what lets a
/// snapshot of the engine hold the controller exactly as it was. Every `Clone` controller has
/// it.
pub trait ControllerClone {
    /// The controller, state and all, in a new box.
    fn clone_box(&self) -> Box<dyn Controller>;
}

impl<T: Controller + Clone + 'static> ControllerClone for T {
    fn clone_box(&self) -> Box<dyn Controller> {
        Box::new(self.clone())
    }
}

/// A controller of the two actuators.
pub trait Controller: Send + ControllerClone {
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
