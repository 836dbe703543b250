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
    interpolate_from(points, t, &mut Segment::default())
}

/// The interior segment of a table found last, `[t_a, v_a, t_b, t_b − t_a, v_b − v_a]` (the
/// differences of every interpolation in it, kept): a hint only (NaN before the first
/// search, which no time is inside).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment([f64; 5]);

impl Default for Segment {
    fn default() -> Self {
        Self([f64::NAN; 5])
    }
}

impl Segment {
    /// The segment from table point `a` to `b` (`[t, value]`).
    #[must_use]
    pub fn between(a: [f64; 2], b: [f64; 2]) -> Self {
        Self([a[0], a[1], b[0], b[0] - a[0], b[1] - a[1]])
    }

    /// The interpolation at `t` (inside the segment).
    #[inline(always)]
    fn at(&self, t: f64) -> f64 {
        let [ta, va, _, span, rise] = self.0;
        va + rise * (t - ta) / span
    }
}

/// [`interpolate`], trying first the segment `last` and leaving there the segment found:
/// time moves by a step, so the segment is almost always the one found last, and two
/// comparisons on values at hand replace a bisection.
#[inline(always)]
#[must_use]
pub fn interpolate_from(points: &[[f64; 2]], t: f64, last: &mut Segment) -> f64 {
    // Strictly inside the last segment, `partition_point` would find the same one and the
    // ends' special cases do not apply: the same expression on the same numbers.
    let [ta, _, tb, ..] = last.0;
    if ta < t && t < tb {
        return last.at(t);
    }
    search(points, t, last)
}

/// [`interpolate_from`] when `t` is not inside the last segment.
#[inline(never)]
fn search(points: &[[f64; 2]], t: f64, last: &mut Segment) -> f64 {
    match points {
        [] => 0.0,
        [first, ..] if t <= first[0] => first[1],
        [.., last_point] if t >= last_point[0] => last_point[1],
        _ => {
            let i = points.partition_point(|p| p[0] <= t);
            *last = Segment::between(points[i - 1], points[i]);
            last.at(t)
        }
    }
}

/// The segments where the last evaluation found each table (internal aerotorque, heat
/// shield, external aerotorque): hints only, so any value gives the same torques.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Cursor([Segment; 3]);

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
        self.at_from(tm, &mut Cursor::default())
    }

    /// [`TorqueProfiles::at`], the tables searched from `cursor` (see [`Cursor`]).
    #[inline(always)]
    #[must_use]
    pub fn at_from(&self, tm: f64, cursor: &mut Cursor) -> TorqueSet {
        if !self.params.motor_firing || tm < 0.0 {
            return TorqueSet::default();
        }
        let p = &self.params;
        let [internal, shield, external] = &mut cursor.0;
        let rate_deg =
            interpolate_from(&p.internal_aero_rate, tm, internal) + interpolate_from(&p.heat_shield_rate, tm, shield);
        let s = (tm - p.separation_start) / p.separation_duration;
        let tri = if (0.0..=1.0).contains(&s) { p.separation_peak * (1.0 - (2.0 * s - 1.0).abs()) } else { 0.0 };
        TorqueSet {
            rate_per_rad: rate_deg * DEG,
            bias: interpolate_from(&p.external_aero, tm, external),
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

    proptest::proptest! {
        /// The segment search from any hint finds what a bisection finds, bit for bit.
        #[test]
        fn a_hinted_search_is_a_bisection(t in -1.0f64..130.0, hint in 0usize..8, dup in 0usize..3) {
            let mut points = vec![[0.0, 183_300.0], [10.0, 5.0], [56.0, -38_000.0], [90.0, 7.0], [126.0, 0.0]];
            points.insert(dup + 1, points[dup + 1]); // a repeated abscissa: a step in the table
            let i = points.partition_point(|p| p[0] <= t);
            let expected = if t <= points[0][0] {
                points[0][1]
            } else if t >= points[points.len() - 1][0] {
                points[points.len() - 1][1]
            } else {
                let (a, b) = (points[i - 1], points[i]);
                a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])
            };
            // Any segment of the table as the hint, or none.
            let mut last = match points.get(hint..=hint + 1) {
                Some([a, b]) => Segment::between(*a, *b),
                _ => Segment::default(),
            };
            proptest::prop_assert_eq!(interpolate_from(&points, t, &mut last).to_bits(), expected.to_bits());
        }
    }

    #[test]
    fn test_stand_has_no_torques() {
        let p = Params::embedded("pqm1").expect("embedded pqm1");
        assert_eq!(TorqueProfiles::new(&p.torques).at(56.0), TorqueSet::default());
    }
}
