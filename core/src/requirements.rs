//! The Sec 2.8 step requirements as pure functions of a step response, used by the
//! analysis (steps on the engine) and by lesson grading (the trainee's own steps).
//!
//! Steps larger than 1.5° must reach 10 % of the command within 100 ms, slew from 10 to
//! 90 % at no less than 7.5 deg/s on average, go from 90 to 99 % within 150 ms, settle within
//! ±2 % of the final angle 0.2 s after reaching 90 %, and hold the angle to ±0.23°. The
//! overshoot bounds of Fig 2-37 and the small-step frequency bounds of Fig 2-36 are lost:
//! we check overshoot against 10 % of the step for every step and apply the timing criteria
//! to small steps too, except the slew rate, which the thesis sets for large steps only.

use serde::Serialize;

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
