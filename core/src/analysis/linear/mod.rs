//! Linear analysis: state-space models, transfer functions, frequency response, margins.
//!
//! The thesis' Chapter 3 tools, written for this model: [`StateSpace`] with series and
//! feedback connection, [`Tf`] for the loop closure units' filters, [`analysis`] for Bode
//! data, margins, bandwidth and poles, and [`model`] for the 7-state linear TVC model of
//! Eqs 3.20-3.26 beside a numerical linearization of the nonlinear engine.

pub mod analysis;
pub mod discrete;
pub mod model;
mod statespace;
mod tf;

pub use statespace::StateSpace;
pub use tf::Tf;
