//! Requirement checks (Sec 2.8) and the nonlinear frequency response, both on the engine.
//! The criteria themselves are [`crate::requirements`], shared with lesson grading.

use crate::kinds::{ControllerKind, SupplyKind};
use crate::model::axes::Axis;
use crate::params::Params;
pub use crate::requirements::{Criterion, LARGE_STEP, OVERSHOOT_BOUND, StepResponse, check_step};
use crate::sim::engine::{Engine, EngineConfig, Halt};
use crate::sim::event::{Channel, Event};
use crate::sim::waveform::Waveform;

/// Parameters for a requirement or frequency-response run: the configuration with external
/// torques other than the flexseal off, as Sec 3.8 states the requirements.
#[must_use]
pub fn test_stand(params: &Params) -> Params {
    let mut p = params.clone();
    p.torques.motor_firing = false;
    p
}

/// What a check runs on beyond the configuration: the parameters the controller was
/// designed on (a dispersion sample's nominal; the configuration's own when `None`), the
/// actuator driven, and the faults in force from the start (torque motors lost, a pump
/// failed, another supply), which degrade the plant and leave the controller as designed.
#[derive(Debug, Clone, PartialEq)]
pub struct Stand<'a> {
    /// The design the controller was made on.
    pub design: Option<&'a Params>,
    /// The actuator commanded and measured.
    pub axis: Axis,
    /// The supply, when not the configuration's own.
    pub supply: Option<SupplyKind>,
    /// Applied to the engine at t = 0, before any command (the selector valve reroutes a
    /// failed pump's actuator at once, Sec 2.4).
    pub faults: Vec<Event>,
    /// Command the other actuator the same way too: with a pump failed, one pump feeds both
    /// actuators, and its flow limit is met only when both move.
    pub both: bool,
}

impl Default for Stand<'_> {
    /// The rock actuator, healthy, designed on its own configuration (the thesis' figures).
    fn default() -> Self {
        Self { design: None, axis: Axis::Rock, supply: None, faults: Vec::new(), both: false }
    }
}

impl Stand<'_> {
    fn engine(&self, params: &Params, controller: ControllerKind) -> Engine {
        let mut config = EngineConfig::new(test_stand(params)).controller(controller);
        if let Some(d) = self.design {
            config = config.designed_on(test_stand(d));
        }
        if let Some(kind) = self.supply {
            config = config.supply(kind);
        }
        let mut e = Engine::new(config);
        for f in &self.faults {
            e.apply(f.clone());
        }
        e
    }

    fn channel(&self) -> Channel {
        match self.axis {
            Axis::Tilt => Channel::Tilt,
            Axis::Rock => Channel::Rock,
        }
    }

    /// The commands of a run: the analysed actuator's, and the other's when both move.
    fn commands(&self, waveform: Waveform) -> Vec<Event> {
        let other = match self.axis {
            Axis::Tilt => Channel::Rock,
            Axis::Rock => Channel::Tilt,
        };
        let mut out = vec![Event::Command { channel: self.channel(), waveform }];
        if self.both {
            out.push(Event::Command { channel: other, waveform });
        }
        out
    }
}

/// Simulate a rock step of `amplitude` deg with `controller` and return the response (1 ms
/// samples, 1.2 s after the step).
///
/// # Errors
/// The engine diverged.
pub fn simulate_step(params: &Params, controller: ControllerKind, amplitude: f64) -> Result<StepResponse, Halt> {
    simulate_step_on(params, &Stand::default(), controller, amplitude).map(|(r, _)| r)
}

/// [`simulate_step`] on the plant `params` with the controller designed on `design` (the
/// nominal configuration of a dispersion sample), or on `params` when `None`.
///
/// # Errors
/// The engine diverged.
pub fn simulate_step_designed(
    params: &Params,
    design: Option<&Params>,
    controller: ControllerKind,
    amplitude: f64,
) -> Result<StepResponse, Halt> {
    simulate_step_on(params, &Stand { design, ..Stand::default() }, controller, amplitude).map(|(r, _)| r)
}

/// A step of `amplitude` deg on the stand's actuator (1 ms samples, 1.2 s after the step),
/// and the lowest supply pressure either actuator met, psi.
///
/// # Errors
/// The engine diverged.
pub fn simulate_step_on(
    params: &Params,
    stand: &Stand<'_>,
    controller: ControllerKind,
    amplitude: f64,
) -> Result<(StepResponse, f64), Halt> {
    let mut e = stand.engine(params, controller);
    let t0 = 0.05;
    for c in stand.commands(Waveform::step(amplitude, t0)) {
        e.schedule(t0, c);
    }
    e.run_until(t0 + 1.2)?;
    let angle = |s: &crate::sim::telemetry::Sample| match stand.axis {
        Axis::Tilt => s.tilt_deg,
        Axis::Rock => s.rock_deg,
    };
    let (t, y) = e.telemetry().iter().filter(|s| s.t_s >= t0).map(|s| (s.t_s - t0, angle(s))).unzip();
    Ok((StepResponse { t, y, command: amplitude }, e.stats().min_supply_psi))
}

/// Closed-loop response (gain, phase deg) of rock angle to a rock sine command of
/// `amplitude` deg at `f` Hz on the nonlinear engine: settle, then correlate over whole periods.
///
/// # Errors
/// The engine diverged.
pub fn sine_test(params: &Params, controller: ControllerKind, amplitude: f64, f: f64) -> Result<(f64, f64), Halt> {
    sine_test_on(params, &Stand::default(), controller, amplitude, f).map(|(g, ph, _)| (g, ph))
}

/// [`sine_test`] on the stand's actuator, with its faults and design: gain, phase (deg) and
/// the lowest supply pressure either actuator met, psi.
///
/// # Errors
/// The engine diverged.
pub fn sine_test_on(
    params: &Params,
    stand: &Stand<'_>,
    controller: ControllerKind,
    amplitude: f64,
    f: f64,
) -> Result<(f64, f64, f64), Halt> {
    let mut e = stand.engine(params, controller);
    for c in stand.commands(Waveform::sine(amplitude, f, 0.0)) {
        e.apply(c);
    }
    let periods = (3.0 * f).ceil().clamp(3.0, 20.0);
    e.run_until(0.3 + 2.0 / f)?;
    let w = std::f64::consts::TAU * f;
    let n = (periods / f / e.dt()).round() as u64;
    let theta = stand.axis.index() * crate::model::plant::AXIS_STATES + crate::model::plant::THETA;
    let (mut si, mut co) = (0.0, 0.0);
    for _ in 0..n {
        let t = e.time();
        let y = e.state()[theta].to_degrees();
        si += y * (w * t).sin();
        co += y * (w * t).cos();
        e.step()?;
    }
    Ok((2.0 * si.hypot(co) / (n as f64 * amplitude), co.atan2(si).to_degrees(), e.stats().min_supply_psi))
}

/// One sine test: frequency (Hz), gain, phase (deg).
pub type SinePoint = (f64, f64, f64);

/// The nonlinear closed-loop −3 dB bandwidth at `amplitude` deg: sine tests on `grid` (Hz,
/// rising), interpolated in log frequency; with the measured points.
///
/// # Errors
/// The engine diverged.
pub fn nonlinear_bandwidth(
    params: &Params,
    controller: ControllerKind,
    amplitude: f64,
    grid: &[f64],
) -> Result<(f64, Vec<SinePoint>), Halt> {
    nonlinear_bandwidth_on(params, &Stand::default(), controller, amplitude, grid).map(|(bw, pts, _)| (bw, pts))
}

/// [`nonlinear_bandwidth`] on the stand's actuator, with its faults and design; and the
/// lowest supply pressure any of its sine tests met, psi.
///
/// # Errors
/// The engine diverged.
pub fn nonlinear_bandwidth_on(
    params: &Params,
    stand: &Stand<'_>,
    controller: ControllerKind,
    amplitude: f64,
    grid: &[f64],
) -> Result<(f64, Vec<SinePoint>, f64), Halt> {
    let mut points: Vec<SinePoint> = Vec::new();
    let target = 1.0 / 2f64.sqrt();
    let mut bw = f64::INFINITY;
    let mut lowest = f64::INFINITY;
    for &f in grid {
        let (g, ph, low) = sine_test_on(params, stand, controller, amplitude, f)?;
        lowest = lowest.min(low);
        if bw.is_infinite()
            && g < target
            && let Some(&(f0, g0, _)) = points.last()
        {
            let x = (target - g0) / (g - g0);
            bw = (f0.ln() + x * (f.ln() - f0.ln())).exp();
        }
        points.push((f, g, ph));
    }
    Ok((bw, points, lowest))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order(command: f64, tau: f64) -> StepResponse {
        let t: Vec<f64> = (0..=1500).map(|i| f64::from(i) * 1e-3).collect();
        let y = t.iter().map(|t| command * (1.0 - (-t / tau).exp())).collect();
        StepResponse { t, y, command }
    }

    #[test]
    fn first_order_response_has_the_closed_form_times() {
        // y = A(1 − e^(−t/τ)): t10 = τ·ln(10/9), t90 = τ·ln 10, t99 = τ·ln 100.
        let tau = 0.04;
        let c = check_step(&first_order(4.5, tau));
        let m = |i: usize| c[i].measured.expect("measured");
        assert!((m(0) - tau * (10.0f64 / 9.0).ln() * 1e3).abs() <= 1.0);
        let rate = 0.8 * 4.5 / (tau * 10f64.ln() - tau * (10.0f64 / 9.0).ln());
        assert!((m(1) - rate).abs() / rate < 0.02, "{} vs {rate}", m(1));
        assert!((m(2) - tau * 10f64.ln() * 1e3).abs() <= 1.5);
        assert!(c.iter().all(|k| k.pass), "{c:?}");
    }

    #[test]
    fn slow_overshooting_and_inaccurate_responses_fail_their_criteria() {
        // Too slow: τ = 0.2 s reaches 10 % at 21 ms but slews at 4.5·0.8/(0.44 s) = 8 deg/s
        // for a 4.5° step… and 90→99 % takes τ·ln 10 = 460 ms.
        let slow = check_step(&first_order(4.5, 0.2));
        assert!(!slow[2].pass && !slow[3].pass);
        // Second order at ζ = 0.456: overshoot exp(−πζ/sqrt(1 − ζ²)) = 20 %.
        let t: Vec<f64> = (0..=1500).map(|i| f64::from(i) * 1e-3).collect();
        let (z, wn) = (0.456f64, 60.0);
        let wd = wn * (1.0 - z * z).sqrt();
        let y: Vec<f64> = t
            .iter()
            .map(|t| 1.0 - (-z * wn * t).exp() * ((wd * t).cos() + z / (1.0 - z * z).sqrt() * (wd * t).sin()))
            .collect();
        let over = check_step(&StepResponse { t: t.clone(), y, command: 1.0 });
        let expected = 100.0 * (-std::f64::consts::PI * z / (1.0 - z * z).sqrt()).exp();
        assert!((over[5].measured.expect("m") - expected).abs() < 0.2 && !over[5].pass, "{over:?}");
        // Settling 0.3° short of a 6° command.
        let y: Vec<f64> = t.iter().map(|t| 5.7 * (1.0 - (-t / 0.03).exp())).collect();
        let short = check_step(&StepResponse { t, y, command: 6.0 });
        assert!(!short[4].pass && (short[4].measured.expect("m") - 0.3).abs() < 1e-3);
        // The slew criterion does not apply to a 1° step.
        assert!(!check_step(&first_order(1.0, 0.5))[1].applies);
    }
}
