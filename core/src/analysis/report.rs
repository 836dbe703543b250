//! The analysis of one configuration: loop margins on the linear model, linear and nonlinear
//! closed-loop bandwidths, and the Section 2.8 step checks on the nonlinear engine. Computed
//! here for every face: `tvc analyze` prints and plots it, the desktop console draws it.

use crate::analysis::checks::{self, Criterion, Stand, StepResponse};
use crate::control::lcu::{self, NamedLoop};
use crate::kinds::ControllerKind;
use crate::kinds::SupplyKind;
use crate::linear::StateSpace;
use crate::linear::frequency::{self, Margins, bandwidth, is_stable, log_grid};
use crate::model::axes::Axis;
use crate::params::Params;
use crate::sim::engine::Halt;
use crate::sim::event::Event;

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

/// Faults in force through an analysis: the plant is degraded, the loop closure units stay
/// as designed on the healthy configuration (a fault is not told to the controller).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Faults {
    /// The actuator analysed: its servovalve's torque motors, and the one the nonlinear
    /// runs command and measure (the linear model is of one actuator; both are alike).
    pub axis: Axis,
    /// Working torque motors on its servovalve (`None`: as configured, all working).
    pub torque_motors: Option<u8>,
    /// The supply, when not the configuration's own.
    pub supply: Option<SupplyKind>,
    /// A failed pump, by the actuator it normally feeds (the selector valve puts that
    /// actuator on the other pump).
    pub failed_pump: Option<Axis>,
}

impl Default for Faults {
    fn default() -> Self {
        Self { axis: Axis::Rock, torque_motors: None, supply: None, failed_pump: None }
    }
}

impl Faults {
    /// No fault in force.
    #[must_use]
    pub fn is_healthy(&self) -> bool {
        self.torque_motors.is_none() && self.supply.is_none() && self.failed_pump.is_none()
    }

    /// What is in force, for a title: `tilt servovalve on 1 torque motor, ghu supply`.
    #[must_use]
    pub fn describe(&self) -> String {
        let mut parts = Vec::new();
        if let Some(n) = self.torque_motors {
            parts.push(format!("{} servovalve on {n} torque motor{}", self.axis.name(), if n == 1 { "" } else { "s" }));
        }
        if let Some(k) = self.supply {
            parts.push(format!("{} supply", k.name()));
        }
        if let Some(p) = self.failed_pump {
            parts.push(format!("pump {} failed", ["A", "B"][p.index()]));
        }
        if parts.is_empty() { "healthy".into() } else { parts.join(", ") }
    }

    /// The configuration the linear plant is built on: the servovalve's torque motors
    /// (Eq 3.22's `Ntm`) and the supply's rest pressure. A single failed pump changes
    /// nothing at rest: the selector valve gives the actuator the other pump's pressure.
    #[must_use]
    pub fn linear_params(&self, p: &Params) -> Params {
        let mut q = p.clone();
        if let Some(n) = self.torque_motors {
            q.servovalve.torque_motors = n;
        }
        if let Some(k) = self.supply {
            q.supply.kind = k;
        }
        q
    }

    /// The stand the nonlinear runs use: the analysed actuator and the faults applied at
    /// the start; the controllers are designed on the configuration, as in flight.
    #[must_use]
    pub fn stand(&self) -> Stand<'static> {
        let mut faults = Vec::new();
        if let Some(working) = self.torque_motors {
            faults.push(Event::TorqueMotors { axis: self.axis, working });
        }
        if let Some(pump) = self.failed_pump {
            faults.push(Event::Pump { pump, failed: true });
        }
        Stand { design: None, axis: self.axis, supply: self.supply, faults, both: self.failed_pump.is_some() }
    }
}

/// Everything one analysis measured, for printing, plotting and tests.
#[derive(Debug, Clone)]
pub struct Analysis {
    /// Configuration.
    pub params: Params,
    /// The faults in force (healthy for the thesis' analysis).
    pub faults: Faults,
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
    /// The lowest supply pressure any of its runs met, psi, and which run.
    pub lowest_supply: (f64, String),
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
    analyze_degraded(params, only, &Faults::default(), progress)
}

/// [`analyze_with_progress`] with `faults` in force: the linear plant degraded (the loop
/// closure units' gains as designed), the nonlinear runs on the faulted stand. The
/// feedback-linearized controller's linear closed loop is that of its own design model, so
/// under a fault it is left out (its nonlinear figures stand).
///
/// # Errors
/// A simulation diverged.
pub fn analyze_degraded(
    params: &Params,
    only: Option<ControllerKind>,
    faults: &Faults,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Analysis, AnalysisError> {
    let never = || false;
    Ok(analyze_unless(params, only, faults, progress, &never)?.unwrap_or_else(|| unreachable!("never cancelled")))
}

/// [`analyze_degraded`] that stops between two simulations once `cancel` says so (Ctrl-C
/// in a notebook): `None` then.
///
/// # Errors
/// A simulation diverged.
pub fn analyze_unless(
    params: &Params,
    only: Option<ControllerKind>,
    faults: &Faults,
    progress: &mut dyn FnMut(usize, usize, &str),
    cancel: &dyn Fn() -> bool,
) -> Result<Option<Analysis>, AnalysisError> {
    let plant = faults.linear_params(params);
    let stand = faults.stand();
    let loops = lcu::analysed_loops(&plant)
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
        let designed_on_the_plant = faults.is_healthy() || kind != ControllerKind::FeedbackLinearized;
        let linear = lcu::linear_closed_loop(&plant, kind).filter(|_| designed_on_the_plant).map(|cl| {
            let bw = bandwidth(&cl, 1000.0);
            let stable = is_stable(&cl);
            (cl, bw, stable)
        });
        let mut nonlinear = Vec::new();
        let mut lowest_supply = (f64::INFINITY, String::new());
        let mut met = |psi: f64, run: String| {
            if psi < lowest_supply.0 {
                lowest_supply = (psi, run);
            }
        };
        for a in SINE_AMPLITUDES {
            if cancel() {
                return Ok(None);
            }
            let (bw, pts, low) = checks::nonlinear_bandwidth_on(params, &stand, kind, a, &grid)
                .map_err(|halt| AnalysisError { what: format!("{} {a}° sine tests", kind.name()), halt })?;
            met(low, format!("the {a}° sine tests"));
            nonlinear.push((a, bw, pts));
            done += 1;
            progress(done, total, &format!("{} {a}° sine sweep", kind.name()));
        }
        let mut steps = Vec::new();
        for a in STEPS {
            if cancel() {
                return Ok(None);
            }
            let (r, low) = checks::simulate_step_on(params, &stand, kind, a)
                .map_err(|halt| AnalysisError { what: format!("{} {a}° step", kind.name()), halt })?;
            met(low, format!("the {a}° step"));
            let c = checks::check_step(&r);
            steps.push((r, c));
            done += 1;
            progress(done, total, &format!("{} {a}° step", kind.name()));
        }
        controllers.push(ControllerResult { kind, linear, nonlinear, steps, lowest_supply });
    }
    Ok(Some(Analysis { params: params.clone(), faults: faults.clone(), loops, controllers }))
}
