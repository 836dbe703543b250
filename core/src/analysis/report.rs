//! The analysis of one configuration: loop margins on the linear model, linear and nonlinear
//! closed-loop bandwidths, and the Section 2.8 step checks on the nonlinear engine. Computed
//! here for every face: `tvc analyze` prints and plots it, the desktop console draws it.

use crate::analysis::checks::{self, Criterion, StepResponse};
use crate::control::lcu::{self, NamedLoop};
use crate::kinds::ControllerKind;
use crate::linear::StateSpace;
use crate::linear::frequency::{self, Margins, bandwidth, is_stable, log_grid};
use crate::params::Params;
use crate::sim::engine::Halt;

/// A simulation of the analysis diverged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{what}: {halt}")]
pub struct AnalysisError {
    /// Which run.
    pub what: String,
    /// How it stopped.
    pub halt: Halt,
}

/// Step sizes of the requirement check, deg (Figs 3-19 to 3-22, 4-2 to 4-5).
pub const STEPS: [f64; 4] = [0.3, 1.0, 4.5, 6.0];
/// Sine amplitudes of the nonlinear frequency response, deg (Figs 3-23, 3-24).
pub const SINE_AMPLITUDES: [f64; 2] = [0.25, 0.5];

/// Everything one analysis measured, for printing, plotting and tests.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Configuration.
    pub params: Params,
    /// The open loops with their margins.
    pub loops: Vec<(NamedLoop, Margins)>,
    /// Per controller: linear bandwidth, nonlinear bandwidths with their points, steps.
    pub controllers: Vec<ControllerResult>,
}

/// One controller's results.
#[derive(Debug, Clone)]
pub struct ControllerResult {
    /// The controller.
    pub kind: ControllerKind,
    /// Linear closed loop, its −3 dB bandwidth (Hz) and whether it is stable.
    pub linear: Option<(StateSpace, f64, bool)>,
    /// Nonlinear −3 dB bandwidth per sine amplitude, with (Hz, gain, phase) points.
    pub nonlinear: Vec<(f64, f64, Vec<checks::SinePoint>)>,
    /// Step responses with their checks.
    pub steps: Vec<(StepResponse, Vec<Criterion>)>,
}

fn loops_for(kind: Option<ControllerKind>, name: &str) -> bool {
    match kind {
        None => true,
        Some(ControllerKind::Ilcu) => name.starts_with("ILCU"),
        Some(ControllerKind::Flcu) => name.starts_with("FLCU"),
        Some(_) => false,
    }
}

/// Run the analysis of a configuration, for one controller or all three.
///
/// # Errors
/// A simulation diverged.
pub fn analyze(params: &Params, only: Option<ControllerKind>) -> Result<Analysis, AnalysisError> {
    analyze_with_progress(params, only, &mut |_, _, _| {})
}

/// Units of work [`analyze_with_progress`] reports for this many controllers.
#[must_use]
pub fn work_units(controllers: usize) -> usize {
    1 + controllers * (SINE_AMPLITUDES.len() + STEPS.len())
}

/// [`analyze`], telling `progress(done, total, what)` after each unit of work (the loops,
/// each sine sweep, each step), so a console can show how far it is.
///
/// # Errors
/// A simulation diverged.
pub fn analyze_with_progress(
    params: &Params,
    only: Option<ControllerKind>,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Analysis, AnalysisError> {
    let loops = lcu::analysed_loops(params)
        .into_iter()
        .filter(|l| loops_for(only, l.name))
        .map(|l| {
            let m = frequency::margins(&l.open_loop, 0.01, 2000.0);
            (l, m)
        })
        .collect();
    let kinds: Vec<ControllerKind> = match only {
        Some(k) => vec![k],
        None => ControllerKind::LOOP_CLOSURE.to_vec(),
    };
    let total = work_units(kinds.len());
    let mut done = 1;
    progress(done, total, "loop margins");
    let grid = log_grid(1.0, 40.0, 14);
    let mut controllers = Vec::new();
    for kind in kinds {
        let linear = lcu::linear_closed_loop(params, kind).map(|cl| {
            let bw = bandwidth(&cl, 1000.0);
            let stable = is_stable(&cl);
            (cl, bw, stable)
        });
        let mut nonlinear = Vec::new();
        for a in SINE_AMPLITUDES {
            let (bw, pts) = checks::nonlinear_bandwidth(params, kind, a, &grid)
                .map_err(|halt| AnalysisError { what: format!("{} {a}° sine tests", kind.name()), halt })?;
            nonlinear.push((a, bw, pts));
            done += 1;
            progress(done, total, &format!("{} {a}° sine sweep", kind.name()));
        }
        let mut steps = Vec::new();
        for a in STEPS {
            let r = checks::simulate_step(params, kind, a)
                .map_err(|halt| AnalysisError { what: format!("{} {a}° step", kind.name()), halt })?;
            let c = checks::check_step(&r);
            steps.push((r, c));
            done += 1;
            progress(done, total, &format!("{} {a}° step", kind.name()));
        }
        controllers.push(ControllerResult { kind, linear, nonlinear, steps });
    }
    Ok(Analysis { params: params.clone(), loops, controllers })
}
