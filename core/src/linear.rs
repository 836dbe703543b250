//! The linear toolbox under the controllers and the analysis: state-space models, transfer functions, frequency response, margins.
//!
//! The thesis' Chapter 3 tools, written for this model: [`StateSpace`] with series and
//! feedback connection, [`Tf`] for the loop closure units' filters, [`frequency`] for Bode
//! data, margins, bandwidth and poles, and [`thesis`] for the 7-state linear TVC model of
//! Eqs 3.20-3.26 beside a numerical linearization of the nonlinear engine.

pub mod discrete;
pub mod frequency;
mod statespace;
mod tf;
pub mod thesis;

pub use statespace::StateSpace;
pub use tf::Tf;
