//! Pitch/yaw ↔ tilt/rock (model decisions, "Two axes").
//!
//! The tilt and rock actuators sit 90° apart, turned by φ from the vehicle's pitch and yaw
//! axes: `pitch = cos φ·tilt − sin φ·rock`, `yaw = sin φ·tilt + cos φ·rock`.

/// The rotation between the vehicle and actuator frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisRotation {
    cos: f64,
    sin: f64,
}

impl AxisRotation {
    /// Rotation by `phi_deg` degrees.
    #[must_use]
    pub fn new(phi_deg: f64) -> Self {
        let (sin, cos) = phi_deg.to_radians().sin_cos();
        Self { cos, sin }
    }

    /// `[pitch, yaw]` from `[tilt, rock]`.
    #[inline]
    #[must_use]
    pub fn to_vehicle(&self, [tilt, rock]: [f64; 2]) -> [f64; 2] {
        [self.cos * tilt - self.sin * rock, self.sin * tilt + self.cos * rock]
    }

    /// `[tilt, rock]` from `[pitch, yaw]` (the inverse rotation).
    #[inline]
    #[must_use]
    pub fn to_actuators(&self, [pitch, yaw]: [f64; 2]) -> [f64; 2] {
        [self.cos * pitch + self.sin * yaw, -self.sin * pitch + self.cos * yaw]
    }
}

/// An actuator axis: tilt (0) or rock (1); also names its pump and servovalve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// Tilt actuator (pump A).
    Tilt,
    /// Rock actuator (pump B).
    Rock,
}

impl Axis {
    /// Index in state and telemetry order.
    #[must_use]
    pub fn index(self) -> usize {
        match self {
            Axis::Tilt => 0,
            Axis::Rock => 1,
        }
    }

    /// Name.
    #[must_use]
    pub fn name(self) -> &'static str {
        ["tilt", "rock"][self.index()]
    }

    /// Parse a name.
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        match s {
            "tilt" | "a" | "A" => Some(Axis::Tilt),
            "rock" | "b" | "B" => Some(Axis::Rock),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn round_trip_and_45_degree_split() {
        let r = AxisRotation::new(45.0);
        let [t, k] = r.to_actuators([1.0, 0.0]);
        assert_relative_eq!(t, std::f64::consts::FRAC_1_SQRT_2, max_relative = 1e-12);
        assert_relative_eq!(k, -std::f64::consts::FRAC_1_SQRT_2, max_relative = 1e-12);
        let [p, y] = r.to_vehicle(r.to_actuators([0.3, -1.2]));
        assert_relative_eq!(p, 0.3, max_relative = 1e-12);
        assert_relative_eq!(y, -1.2, max_relative = 1e-12);
    }
}
