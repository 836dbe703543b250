//! Shared helpers for the physics tests: engines in open loop and sine-response measurement.
#![allow(dead_code)] // each test file uses a subset

pub(crate) mod fuzz;

use tvc_core::model::plant::AXIS_STATES;
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Params, Waveform};

/// Degrees per radian.
pub(crate) const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Embedded parameters by name.
pub(crate) fn params(name: &str) -> Params {
    Params::embedded(name).expect("embedded configuration")
}

/// An open-loop engine on `params`, tilt only unless `both`.
pub(crate) fn open_loop(params: Params, both: bool) -> Engine {
    let mut c = EngineConfig::new(params).controller(ControllerKind::OpenLoop);
    c.tilt_only = !both;
    Engine::new(c)
}

/// Command a current waveform on tilt now.
pub(crate) fn tilt_current(e: &mut Engine, w: Waveform) {
    e.apply(Event::Command { channel: Channel::TiltCurrent, waveform: w });
}

/// State `k` of axis `axis`.
pub(crate) fn state(e: &Engine, axis: usize, k: usize) -> f64 {
    e.state()[axis * AXIS_STATES + k]
}

/// Complex response (gain, phase rad) of tilt state `k` to a tilt current sine of `amp` mA at
/// `f` Hz: settle `settle` s, then correlate over `periods` whole periods, sampling every step.
///
/// An engine that holds the current over each step (zero-order hold) delays the input's
/// fundamental by half a step; the reference sine is delayed alike, so the phase is the
/// plant's own. The first-order hold follows the command through the step: no delay.
pub(crate) fn sine_response(params: &Params, k: usize, amp: f64, f: f64, settle: f64, periods: u32) -> (f64, f64) {
    let mut e = open_loop(params.clone(), false);
    tilt_current(&mut e, Waveform::sine(amp, f, 0.0));
    e.run_until(settle).expect("settle");
    let w = std::f64::consts::TAU * f;
    let n = (f64::from(periods) / f / e.dt()).round() as u64;
    let (mut si, mut co) = (0.0, 0.0);
    for _ in 0..n {
        let t = e.time();
        let x = state(&e, 0, k);
        let tr = if e.scheme().first_order_hold() { t } else { t - 0.5 * e.dt() };
        si += x * (w * tr).sin();
        co += x * (w * tr).cos();
        e.step().expect("step");
    }
    let gain = 2.0 * si.hypot(co) / (n as f64 * amp);
    (gain, co.atan2(si))
}

/// Times at which `series` (t, value) crosses `level` upward, linearly interpolated.
pub(crate) fn crossings(series: &[(f64, f64)], level: f64) -> Vec<f64> {
    series
        .windows(2)
        .filter(|w| w[0].1 < level && w[1].1 >= level)
        .map(|w| w[0].0 + (level - w[0].1) / (w[1].1 - w[0].1) * (w[1].0 - w[0].0))
        .collect()
}
