//! Engineering analysis: linear models and margins, the Section 2.8 requirement checks, and
//! the step-size accuracy study.

pub mod accuracy;
pub mod checks;
pub mod dispersion;
pub mod report;
