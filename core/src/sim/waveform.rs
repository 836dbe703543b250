//! Command waveforms: hold, step, sine, square and pulse (telemetry.md, "Open-loop mode").
//!
//! The same shapes drive angle commands (deg) and, in open loop, servovalve currents (mA).
//! Edges are right-continuous: at `t = start` the new value already applies, and a square
//! wave begins with `+amplitude` for the first half-period.

use serde::{Deserialize, Serialize};

/// A waveform's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Shape {
    /// Constant `offset`.
    Hold,
    /// `offset`, then `offset + amplitude` from `start`.
    Step,
    /// `offset + amplitude·sin(2πf(t − start))` from `start`.
    Sine,
    /// `offset ± amplitude` at frequency `f` from `start`, `+` first.
    Square,
    /// `offset + amplitude` for `width` seconds from `start`.
    Pulse,
}

impl Shape {
    /// Every shape, in operator order.
    pub const ALL: [Shape; 5] = [Shape::Hold, Shape::Step, Shape::Sine, Shape::Square, Shape::Pulse];

    /// Name as written in scenario files.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Shape::Hold => "hold",
            Shape::Step => "step",
            Shape::Sine => "sine",
            Shape::Square => "square",
            Shape::Pulse => "pulse",
        }
    }
}

/// A command waveform, in the unit of the channel it drives.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Waveform {
    /// Shape.
    pub shape: Shape,
    /// Amplitude (deg or mA).
    pub amplitude: f64,
    /// Frequency for sine and square, Hz.
    pub frequency: f64,
    /// Time the waveform starts, s.
    pub start: f64,
    /// Offset added at all times (deg or mA).
    pub offset: f64,
    /// Pulse width, s.
    pub width: f64,
}

impl Waveform {
    /// A constant value.
    #[must_use]
    pub fn hold(value: f64) -> Self {
        Self { shape: Shape::Hold, amplitude: 0.0, frequency: 0.0, start: 0.0, offset: value, width: 0.0 }
    }

    /// A step of `amplitude` at `start` from zero.
    #[must_use]
    pub fn step(amplitude: f64, start: f64) -> Self {
        Self { shape: Shape::Step, amplitude, start, ..Self::hold(0.0) }
    }

    /// A sine of `amplitude` at `frequency` Hz from `start`.
    #[must_use]
    pub fn sine(amplitude: f64, frequency: f64, start: f64) -> Self {
        Self { shape: Shape::Sine, amplitude, frequency, start, ..Self::hold(0.0) }
    }

    /// A square wave of `amplitude` at `frequency` Hz from `start`.
    #[must_use]
    pub fn square(amplitude: f64, frequency: f64, start: f64) -> Self {
        Self { shape: Shape::Square, amplitude, frequency, start, ..Self::hold(0.0) }
    }

    /// A pulse of `amplitude` lasting `width` s from `start`.
    #[must_use]
    pub fn pulse(amplitude: f64, start: f64, width: f64) -> Self {
        Self { shape: Shape::Pulse, amplitude, start, width, ..Self::hold(0.0) }
    }

    /// The waveform an operator describes by its fields (the command language's words, the
    /// desktop's form): a hold is the amplitude's value; the others start at 0 (a session
    /// sets the start when it applies the command), each with the fields its shape uses.
    #[must_use]
    pub fn from_fields(shape: Shape, amplitude: f64, frequency: f64, offset: f64, width: f64) -> Self {
        match shape {
            Shape::Hold => Self::hold(amplitude),
            Shape::Step => Self::step(amplitude, 0.0).with_offset(offset),
            Shape::Sine => Self::sine(amplitude, frequency, 0.0).with_offset(offset),
            Shape::Square => Self::square(amplitude, frequency, 0.0).with_offset(offset),
            Shape::Pulse => Self::pulse(amplitude, 0.0, width).with_offset(offset),
        }
    }

    /// The same waveform with an offset.
    #[must_use]
    pub fn with_offset(self, offset: f64) -> Self {
        Self { offset, ..self }
    }

    /// Value at time `t`.
    #[inline]
    #[must_use]
    pub fn value(&self, t: f64) -> f64 {
        if self.shape == Shape::Hold {
            return self.offset;
        }
        let tau = t - self.start;
        let varying = match self.shape {
            Shape::Hold => 0.0,
            _ if tau < 0.0 => 0.0,
            Shape::Step => self.amplitude,
            Shape::Sine => self.amplitude * (std::f64::consts::TAU * self.frequency * tau).sin(),
            Shape::Square => {
                if (tau * self.frequency).fract() < 0.5 {
                    self.amplitude
                } else {
                    -self.amplitude
                }
            }
            Shape::Pulse => {
                if tau < self.width {
                    self.amplitude
                } else {
                    0.0
                }
            }
        };
        self.offset + varying
    }

    /// The largest |value| the waveform can take.
    #[must_use]
    pub fn peak(&self) -> f64 {
        match self.shape {
            Shape::Hold => self.offset.abs(),
            _ => self.offset.abs().max((self.offset + self.amplitude).abs()).max((self.offset - self.amplitude).abs()),
        }
    }
}

impl std::fmt::Display for Waveform {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.shape {
            Shape::Hold => write!(f, "hold {:.3}", self.offset),
            Shape::Step => write!(f, "step {:+.3} at {:.3} s", self.amplitude, self.start),
            Shape::Sine | Shape::Square => {
                write!(
                    f,
                    "{} {:.3} at {:.2} Hz from {:.3} s",
                    self.shape.name(),
                    self.amplitude,
                    self.frequency,
                    self.start
                )
            }
            Shape::Pulse => write!(f, "pulse {:+.3} for {:.3} s at {:.3} s", self.amplitude, self.width, self.start),
        }?;
        if self.shape != Shape::Hold && self.offset != 0.0 {
            write!(f, " offset {:+.3}", self.offset)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_right_continuous() {
        let s = Waveform::step(2.0, 0.1);
        assert_eq!(s.value(0.099_999), 0.0);
        assert_eq!(s.value(0.1), 2.0);
        let p = Waveform::pulse(1.0, 0.5, 0.25);
        assert_eq!(p.value(0.5), 1.0);
        assert_eq!(p.value(0.75), 0.0);
    }

    #[test]
    fn square_starts_high_for_half_a_period() {
        let q = Waveform::square(1.5, 2.0, 1.0).with_offset(0.5);
        assert_eq!(q.value(0.9), 0.5);
        assert_eq!(q.value(1.0), 2.0);
        assert_eq!(q.value(1.249), 2.0);
        assert_eq!(q.value(1.25), -1.0);
        assert_eq!(q.value(1.5), 2.0);
        assert_eq!(q.peak(), 2.0);
    }

    #[test]
    fn sine_starts_at_its_offset_rising() {
        let s = Waveform::sine(1.0, 1.0, 0.0).with_offset(-0.5);
        assert_eq!(s.value(0.0), -0.5);
        assert!((s.value(0.25) - 0.5).abs() < 1e-12);
    }
}
