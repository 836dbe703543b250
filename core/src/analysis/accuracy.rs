//! Step-size study: run a scenario at two steps and compare the logged telemetry.
//!
//! The accuracy claim of `docs/accuracy.md` (the default step keeps the angle within 0.005°
//! of a step ten times smaller) is this comparison, run by a test on every shipped scenario.

use crate::operation::scenario::Scenario;
use crate::sim::engine::Halt;
use crate::sim::telemetry::Sample;

/// Largest differences between two runs of one scenario, over samples at equal times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepComparison {
    /// The coarse step, s.
    pub dt: f64,
    /// The fine step, s.
    pub fine_dt: f64,
    /// Samples compared.
    pub samples: usize,
    /// Largest |Δ| of tilt or rock angle, deg.
    pub angle_deg: f64,
    /// Largest |Δ| of tilt or rock P1 − P2, psi.
    pub dp_psi: f64,
    /// Largest |Δ| of tilt or rock spool position, in.
    pub spool_in: f64,
}

/// Run `scenario` at its own step and at `1/factor` of it; compare at the logging interval.
///
/// # Errors
/// Either run diverged.
pub fn compare_steps(scenario: &Scenario, factor: u32) -> Result<StepComparison, Halt> {
    let mut fine = scenario.clone();
    fine.dt = scenario.dt / f64::from(factor);
    Ok(compare(&telemetry(scenario)?, &telemetry(&fine)?, scenario.dt, fine.dt))
}

/// The logged telemetry of a whole run of `scenario`.
///
/// # Errors
/// The run diverged.
pub fn telemetry(scenario: &Scenario) -> Result<Vec<Sample>, Halt> {
    let mut e = scenario.engine();
    e.run_until(scenario.duration)?;
    Ok(e.telemetry().iter().copied().collect())
}

/// The largest differences between a run at step `dt` and a reference at `reference_dt`,
/// over the samples logged at equal times.
#[must_use]
pub fn compare(run: &[Sample], reference: &[Sample], dt: f64, reference_dt: f64) -> StepComparison {
    let mut c = StepComparison { dt, fine_dt: reference_dt, samples: 0, angle_deg: 0.0, dp_psi: 0.0, spool_in: 0.0 };
    for (a, b) in run.iter().zip(reference) {
        if (a.t_s - b.t_s).abs() > 1e-9 {
            continue;
        }
        c.samples += 1;
        c.angle_deg = c.angle_deg.max((a.tilt_deg - b.tilt_deg).abs()).max((a.rock_deg - b.rock_deg).abs());
        c.dp_psi = c.dp_psi.max((a.tilt_dp_psi - b.tilt_dp_psi).abs()).max((a.rock_dp_psi - b.rock_dp_psi).abs());
        c.spool_in = c.spool_in.max((a.tilt_xsv_in - b.tilt_xsv_in).abs()).max((a.rock_xsv_in - b.rock_xsv_in).abs());
    }
    c
}
