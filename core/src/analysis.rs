//! Engineering analysis: linear models and margins, the Section 2.8 requirement checks, the
//! step-size accuracy study, and the workbench's reading of a run (signals, cursor
//! statistics, window metrics, spectra, XY loops).

pub mod accuracy;
pub mod campaign;
pub mod checks;
pub mod dispersion;
pub mod report;
pub mod signals;
pub mod spectrum;
pub mod sweep;
pub mod window;
