//! External torques on the nozzle as functions of motor action time (Secs 2.1.1-2.1.3).
//!
//! The thesis' profiles (Figs 2-6 to 2-9) are lost; the parameter files carry them as
//! piecewise-linear `[time, value]` tables through the points the text gives. Every torque
//! is zero on a test stand (`motor_firing = false`).

use crate::params::Torques;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Linear interpolation in a `[t, value]` table, held constant beyond its ends.
#[must_use]
pub fn interpolate(points: &[[f64; 2]], t: f64) -> f64 {
    match points {
        [] => 0.0,
        [first, ..] if t <= first[0] => first[1],
        [.., last] if t >= last[0] => last[1],
        _ => {
            let i = points.partition_point(|p| p[0] <= t);
            let (a, b) = (points[i - 1], points[i]);
            a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])
        }
    }
}

/// The external torques acting at one instant, ready for the axis equations.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TorqueSet {
    /// Internal aerotorque + heat-shield rate, in·lbf/rad (positive is centering).
    pub rate_per_rad: f64,
    /// External aerotorque bias, in·lbf (positive pushes toward negative angle: centering for
    /// positive angle, outward for negative, Sec 2.1.2).
    pub bias: f64,
    /// Flow-separation pulse on tilt and rock, in·lbf.
    pub pulse: [f64; 2],
}

impl TorqueSet {
    /// T1 + T2 + T3 on axis `i` at angle `theta` (rad).
    #[inline]
    #[must_use]
    pub fn on_axis(&self, i: usize, theta: f64) -> f64 {
        self.rate_per_rad * theta + self.bias + self.pulse[i]
    }
}

/// Torque profiles of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct TorqueProfiles {
    params: Torques,
    /// Direction of the flow-separation pulse in the tilt/rock plane: (cos ψ, sin ψ).
    direction: [f64; 2],
}

impl TorqueProfiles {
    /// Build from parameters; the pulse direction comes from the seed (deterministic).
    #[must_use]
    pub fn new(params: &Torques) -> Self {
        let psi = unit_interval(params.separation_seed) * std::f64::consts::TAU;
        Self { params: params.clone(), direction: [psi.cos(), psi.sin()] }
    }

    /// The pulse direction (cos ψ, sin ψ) on tilt and rock.
    #[must_use]
    pub fn pulse_direction(&self) -> [f64; 2] {
        self.direction
    }

    /// Whether any torque acts at all.
    #[must_use]
    pub fn active(&self) -> bool {
        self.params.motor_firing
    }

    /// Torques at motor action time `tm` (s since ignition).
    #[must_use]
    pub fn at(&self, tm: f64) -> TorqueSet {
        if !self.params.motor_firing || tm < 0.0 {
            return TorqueSet::default();
        }
        let p = &self.params;
        let rate_deg = interpolate(&p.internal_aero_rate, tm) + interpolate(&p.heat_shield_rate, tm);
        let s = (tm - p.separation_start) / p.separation_duration;
        let tri = if (0.0..=1.0).contains(&s) { p.separation_peak * (1.0 - (2.0 * s - 1.0).abs()) } else { 0.0 };
        TorqueSet {
            rate_per_rad: rate_deg * DEG,
            bias: interpolate(&p.external_aero, tm),
            pulse: [tri * self.direction[0], tri * self.direction[1]],
        }
    }
}

/// A seeded number in [0, 1): one round of `SplitMix64`, enough to pick a direction.
fn unit_interval(seed: u64) -> f64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use approx::assert_relative_eq;

    #[test]
    fn profiles_pass_through_the_thesis_points() {
        let p = Params::embedded("flight").expect("embedded flight");
        let t = &p.torques;
        assert_relative_eq!(interpolate(&t.internal_aero_rate, 0.0), 183_300.0);
        assert_relative_eq!(interpolate(&t.internal_aero_rate, 56.0), -38_000.0);
        assert_relative_eq!(interpolate(&t.internal_aero_rate, 200.0), 0.0);
        assert_relative_eq!(interpolate(&t.external_aero, 56.0), 2.3e6);
        assert_relative_eq!(interpolate(&t.external_aero, 126.0), 52_000.0);
        assert_relative_eq!(interpolate(&t.heat_shield_rate, 56.0), 119_600.0);
        assert_relative_eq!(interpolate(&t.external_aero, 28.0), (52_000.0 + 2.3e6) / 2.0);
    }

    #[test]
    fn separation_pulse_is_a_100ms_triangle_after_100ms() {
        let p = Params::embedded("flight").expect("embedded flight");
        let prof = TorqueProfiles::new(&p.torques);
        let mag = |tm: f64| {
            let s = prof.at(tm);
            s.pulse[0].hypot(s.pulse[1])
        };
        assert_eq!(mag(0.09), 0.0);
        assert_relative_eq!(mag(0.15), 3.6e6, max_relative = 1e-12);
        assert_relative_eq!(mag(0.125), 1.8e6, max_relative = 1e-9);
        assert_eq!(mag(0.21), 0.0);
    }

    #[test]
    fn test_stand_has_no_torques() {
        let p = Params::embedded("pqm1").expect("embedded pqm1");
        assert_eq!(TorqueProfiles::new(&p.torques).at(56.0), TorqueSet::default());
    }
}
