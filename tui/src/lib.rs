//! The faces of the TVC simulator in a terminal: the `tvc` binary's console, its headless
//! analysis and plots. Everything physical and every operator command lives in `tvc-core`;
//! this crate translates keys and draws.

pub mod analyze;
pub mod batch;
pub mod campaign;
pub mod compare;
pub mod console;
pub mod dispersion;
pub mod plots;
pub mod records;
pub mod render;
pub mod serve;
pub mod signals;
pub mod sweep;
