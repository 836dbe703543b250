//! Closing the loop: the [`Controller`] interface, the loop closure units (ILCU, FLCU), the
//! feedback-linearized state feedback, the simple open-loop and proportional controllers, and
//! the triplex sensing they read through.

pub mod controller;
pub mod flp;
pub mod lcu;
pub mod sensing;
pub mod simple;

use crate::kinds::ControllerKind;
use crate::params::Params;
use controller::Controller;

/// Build a controller of this kind for a parameter set at engine step `dt`.
#[must_use]
pub fn build(kind: ControllerKind, params: &Params, dt: f64) -> Box<dyn Controller> {
    match kind {
        ControllerKind::OpenLoop => Box::new(simple::OpenLoop),
        ControllerKind::Proportional => Box::new(simple::Proportional { gain: params.lcu.proportional_gain }),
        ControllerKind::Ilcu => Box::new(lcu::Ilcu::new(params, dt)),
        ControllerKind::Flcu => Box::new(lcu::Flcu::new(params, dt)),
        ControllerKind::FeedbackLinearized => Box::new(flp::FeedbackLinearized::new(params, dt)),
    }
}
