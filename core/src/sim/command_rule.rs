//! The one rule a command must meet, whichever way it comes in: a scenario's timed event,
//! a typed console line or a button, and a trigger's command when it fires. Finite fields
//! within range, currents only in open loop, and the nozzle angle asked for, with the other
//! channels' commands in force, inside the gimbal limit.

use crate::diag::{FieldError, in_range, short};
use crate::kinds::ControllerKind;
use crate::params::Params;
use crate::sim::event::Channel;
use crate::sim::waveform::{Shape, Waveform};

/// Highest command frequency accepted, Hz: well past the servovalve's 52 Hz bandwidth.
pub const MAX_COMMAND_FREQUENCY: f64 = 200.0;

/// Longest run, s (a day).
pub const MAX_DURATION: f64 = 86_400.0;

/// Check a command the way every way in checks it (a scenario event, a typed console line,
/// a button): finite fields within range, a frequency for a sine or a square, a width for a
/// pulse, no amplitude on a hold, currents only in open loop, and the nozzle angle the command
/// asks for, with the other channels' commands in force (`others`: the peak tilt/rock
/// command they add, deg), inside the gimbal limit.
///
/// # Errors
/// The field at fault (`amplitude`, `frequency`, `offset`, `width`, `start`, `channel`).
pub fn check_command(
    params: &Params,
    controller: ControllerKind,
    channel: Channel,
    w: &Waveform,
    amplitude_given: bool,
    others: [f64; 2],
) -> Result<(), FieldError> {
    let range = |field: &str, x: f64, lo: f64, hi: f64| in_range(field, x, lo, hi).map(|_| ());
    range("offset", w.offset, -1e6, 1e6)?;
    range("start", w.start, 0.0, MAX_DURATION)?;
    if w.shape == Shape::Hold {
        if amplitude_given && w.amplitude != 0.0 {
            return Err(FieldError::new("amplitude", "a hold has no amplitude: the value it holds is its `offset`"));
        }
    } else {
        range("amplitude", w.amplitude, -1e6, 1e6)?;
    }
    if matches!(w.shape, Shape::Sine | Shape::Square) {
        range("frequency", w.frequency, 1e-3, MAX_COMMAND_FREQUENCY)?;
    }
    if w.shape == Shape::Pulse {
        range("width", w.width, 1e-6, MAX_DURATION)?;
    }
    let current = channel.unit() == "mA";
    if current && controller != ControllerKind::OpenLoop {
        return Err(FieldError::new(
            "channel",
            format!(
                "{} is a servovalve current, for open loop only (the controller is {})",
                channel.name(),
                controller.name()
            ),
        ));
    }
    let (limit, what) =
        if current { (params.lcu.current_limit, "current limit") } else { (gimbal_limit(params), "gimbal limit") };
    if w.peak() > limit {
        let field = if w.offset.abs() > limit { "offset" } else { "amplitude" };
        return Err(FieldError::new(
            field,
            format!(
                "{} peaks at {} {}, beyond the {what} of {}",
                channel.name(),
                short(w.peak()),
                channel.unit(),
                short(limit)
            ),
        ));
    }
    if !current {
        // Pitch/yaw turn onto tilt/rock: what the actuators are asked for is the sum.
        let phi = params.axes.rotation.to_radians();
        let (c, s) = (phi.cos().abs(), phi.sin().abs());
        let p = w.peak();
        let own = match channel {
            Channel::Pitch => [c * p, s * p],
            Channel::Yaw => [s * p, c * p],
            Channel::Tilt => [p, 0.0],
            _ => [0.0, p],
        };
        for (axis, (a, o)) in ["tilt", "rock"].iter().zip(own.iter().zip(others)) {
            if a + o > limit * (1.0 + 1e-9) && *a > 0.0 {
                return Err(FieldError::new(
                    "amplitude",
                    format!(
                        "with the commands in force the {axis} actuator would be asked for {}°, beyond the gimbal limit of {}°",
                        short(a + o),
                        short(limit)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The peak tilt/rock command the channels other than `except` add, deg, for commands in
/// force `get(channel)`.
#[must_use]
pub fn other_peaks(params: &Params, except: Channel, get: impl Fn(Channel) -> Waveform) -> [f64; 2] {
    let phi = params.axes.rotation.to_radians();
    let (c, s) = (phi.cos().abs(), phi.sin().abs());
    let peak = |ch: Channel| if ch == except { 0.0 } else { get(ch).peak() };
    let (pitch, yaw, tilt, rock) = (peak(Channel::Pitch), peak(Channel::Yaw), peak(Channel::Tilt), peak(Channel::Rock));
    [c * pitch + s * yaw + tilt, s * pitch + c * yaw + rock]
}

/// Largest commandable nozzle angle, deg: the stroke stop seen through the moment arm.
#[must_use]
pub fn gimbal_limit(params: &Params) -> f64 {
    crate::model::plant::Plant::new(params).gimbal_limit_deg()
}
