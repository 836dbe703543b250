//! Requirement checks (Sec 2.8) and the nonlinear frequency response, both on the engine.
//!
//! Steps larger than 1.5° must reach 10 % of the command within 100 ms, slew from 10 to
//! 90 % at no less than 7.5 deg/s on average, go from 90 to 99 % within 150 ms, settle within
//! ±2 % of the final angle 0.2 s after reaching 90 %, and hold the angle to ±0.23°. The
//! overshoot bounds of Fig 2-37 and the small-step frequency bounds of Fig 2-36 are lost:
//! we check overshoot against 10 % of the step for every step and apply the timing criteria
//! to small steps too, except the slew rate, which the thesis sets for large steps only.

use serde::Serialize;

use crate::control::controller::ControllerKind;
use crate::params::Params;
use crate::sim::engine::{Engine, EngineConfig, Halt};
use crate::sim::event::{Channel, Event};
use crate::sim::waveform::Waveform;

/// Overshoot bound used (the thesis' Fig 2-37 is lost), fraction of the step.
pub const OVERSHOOT_BOUND: f64 = 0.10;
/// Steps above this get the slew-rate criterion, deg.
pub const LARGE_STEP: f64 = 1.5;

/// One criterion's outcome.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Criterion {
    /// What is checked.
    pub name: &'static str,
    /// Measured value (None: the response never got there).
    pub measured: Option<f64>,
    /// The bound, in words with its unit.
    pub bound: String,
    /// Unit of the measured value.
    pub unit: &'static str,
    /// Whether the criterion applies to this step.
    pub applies: bool,
    /// Whether it passed (true when it does not apply).
    pub pass: bool,
}

/// A step response: times from the step, angles, and the command.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResponse {
    /// Time since the step, s.
    pub t: Vec<f64>,
    /// Angle, deg.
    pub y: Vec<f64>,
    /// Commanded step, deg.
    pub command: f64,
}

impl StepResponse {
    /// First time the response reaches `fraction` of the command.
    #[must_use]
    pub fn time_to(&self, fraction: f64) -> Option<f64> {
        let level = fraction * self.command;
        let s = self.command.signum();
        self.t.iter().zip(&self.y).find(|(_, y)| s * **y >= s * level).map(|(t, _)| *t)
    }

    /// Final angle: the mean over the last 50 ms.
    #[must_use]
    pub fn final_value(&self) -> f64 {
        let end = self.t.last().copied().unwrap_or(0.0);
        let tail: Vec<f64> = self.t.iter().zip(&self.y).filter(|(t, _)| **t >= end - 0.05).map(|(_, y)| *y).collect();
        tail.iter().sum::<f64>() / tail.len().max(1) as f64
    }
}

fn criterion(
    name: &'static str,
    measured: Option<f64>,
    unit: &'static str,
    bound: String,
    applies: bool,
    ok: impl Fn(f64) -> bool,
) -> Criterion {
    let pass = !applies || measured.is_some_and(ok);
    Criterion { name, measured, bound, unit, applies, pass }
}

/// Check a step response against Sec 2.8.
#[must_use]
pub fn check_step(r: &StepResponse) -> Vec<Criterion> {
    let a = r.command.abs();
    let large = a > LARGE_STEP;
    let (t10, t90, t99) = (r.time_to(0.1), r.time_to(0.9), r.time_to(0.99));
    let yf = r.final_value();
    let settle = t90.map(|t90| {
        let band = 0.02 * yf.abs();
        let last_out =
            r.t.iter().zip(&r.y).filter(|(_, y)| (**y - yf).abs() > band).map(|(t, _)| *t).fold(t90, f64::max);
        (last_out - t90).max(0.0)
    });
    let s = r.command.signum();
    let peak = r.y.iter().map(|y| s * y).fold(f64::NEG_INFINITY, f64::max);
    let overshoot = ((peak - a) / a * 100.0).max(0.0);
    vec![
        criterion("10 % of command", t10.map(|t| t * 1e3), "ms", "≤ 100 ms".into(), true, |v| v <= 100.0),
        criterion(
            "10→90 % mean rate",
            t10.zip(t90).map(|(a10, a90)| 0.8 * a / (a90 - a10).max(1e-9)),
            "deg/s",
            "≥ 7.5 deg/s (steps > 1.5°)".into(),
            large,
            |v| v >= 7.5,
        ),
        criterion("90→99 %", t90.zip(t99).map(|(a, b)| (b - a) * 1e3), "ms", "≤ 150 ms".into(), true, |v| {
            v <= 150.0
        }),
        criterion("settle ±2 % after 90 %", settle.map(|v| v * 1e3), "ms", "≤ 200 ms".into(), true, |v| v <= 200.0),
        criterion("accuracy", Some((yf - r.command).abs()), "deg", "≤ 0.23°".into(), true, |v| v <= 0.23),
        criterion(
            "overshoot",
            Some(overshoot),
            "%",
            format!("≤ {:.0} % (assumed; Fig 2-37 lost)", OVERSHOOT_BOUND * 100.0),
            true,
            |v| v <= OVERSHOOT_BOUND * 100.0,
        ),
    ]
}

/// Parameters for a requirement or frequency-response run: the configuration with external
/// torques other than the flexseal off, as Sec 3.8 states the requirements.
#[must_use]
pub fn test_stand(params: &Params) -> Params {
    let mut p = params.clone();
    p.torques.motor_firing = false;
    p
}

/// Simulate a rock step of `amplitude` deg with `controller` and return the response (1 ms
/// samples, 1.2 s after the step).
///
/// # Errors
/// The engine diverged.
pub fn simulate_step(params: &Params, controller: ControllerKind, amplitude: f64) -> Result<StepResponse, Halt> {
    let mut e = Engine::new(EngineConfig::new(test_stand(params)).controller(controller));
    let t0 = 0.05;
    e.schedule(t0, Event::Command { channel: Channel::Rock, waveform: Waveform::step(amplitude, t0) });
    e.run_until(t0 + 1.2)?;
    let (t, y) = e.telemetry().iter().filter(|s| s.t_s >= t0).map(|s| (s.t_s - t0, s.rock_deg)).unzip();
    Ok(StepResponse { t, y, command: amplitude })
}

/// Closed-loop response (gain, phase deg) of rock angle to a rock sine command of
/// `amplitude` deg at `f` Hz on the nonlinear engine: settle, then correlate over whole periods.
///
/// # Errors
/// The engine diverged.
pub fn sine_test(params: &Params, controller: ControllerKind, amplitude: f64, f: f64) -> Result<(f64, f64), Halt> {
    let mut e = Engine::new(EngineConfig::new(test_stand(params)).controller(controller));
    e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::sine(amplitude, f, 0.0) });
    let periods = (3.0 * f).ceil().clamp(3.0, 20.0);
    e.run_until(0.3 + 2.0 / f)?;
    let w = std::f64::consts::TAU * f;
    let n = (periods / f / e.dt()).round() as u64;
    let (mut si, mut co) = (0.0, 0.0);
    for _ in 0..n {
        let t = e.time();
        let y = e.state()[crate::model::plant::AXIS_STATES + crate::model::plant::THETA].to_degrees();
        si += y * (w * t).sin();
        co += y * (w * t).cos();
        e.step()?;
    }
    Ok((2.0 * si.hypot(co) / (n as f64 * amplitude), co.atan2(si).to_degrees()))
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
    let mut points: Vec<SinePoint> = Vec::new();
    let target = 1.0 / 2f64.sqrt();
    let mut bw = f64::INFINITY;
    for &f in grid {
        let (g, ph) = sine_test(params, controller, amplitude, f)?;
        if bw.is_infinite()
            && g < target
            && let Some(&(f0, g0, _)) = points.last()
        {
            let x = (target - g0) / (g - g0);
            bw = (f0.ln() + x * (f.ln() - f0.ln())).exp();
        }
        points.push((f, g, ph));
    }
    Ok((bw, points))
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
