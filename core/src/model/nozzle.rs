//! Nozzle geometry and the actuator torque (Sec 2.1.5, Eqs 2.10-2.14).
//!
//! The actuator acts on the nozzle through the combined compliance `Ke` at the moment arm
//! `L`: `Ta = L·Ke·(Xp − L·θ)`. `L` is constant by default; the geometric option takes it
//! as the pivot's distance from the actuator line through the attach points, which at zero
//! angle is the thesis' 53.883 in (Eq 2.11 with the Eq 2.14 erratum).

/// Attach-point geometry (Fig 2-16): nozzle point (ARX, ARY), aft-skirt point (ATX, ATY).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// Nozzle attach point, axial, in.
    pub arx: f64,
    /// Nozzle attach point, radial, in.
    pub ary: f64,
    /// Aft-skirt attach point, axial, in.
    pub atx: f64,
    /// Aft-skirt attach point, radial, in.
    pub aty: f64,
}

impl Geometry {
    /// Moment arm by Eqs 2.11-2.14 at zero angle: `L = Zm1·cos(αm2 + αm1 − π/2)`.
    #[must_use]
    pub fn thesis_arm(&self) -> f64 {
        let zm1 = self.arx.hypot(self.ary);
        let am1 = (self.arx / self.ary).atan();
        let am2 = ((self.arx - self.atx) / (self.aty - self.ary)).atan();
        zm1 * (am2 + am1 - std::f64::consts::FRAC_PI_2).cos()
    }

    /// Moment arm at nozzle angle `theta` (rad): the distance from the pivot to the line
    /// through the aft-skirt point and the nozzle point, the latter turned by the nozzle.
    /// The nozzle point turns by −θ, the sense in which actuator extension raises θ.
    #[inline]
    #[must_use]
    pub fn arm(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let rx = c * self.arx + s * self.ary;
        let ry = -s * self.arx + c * self.ary;
        let (dx, dy) = (self.atx - rx, self.aty - ry);
        (rx * dy - ry * dx).abs() / dx.hypot(dy)
    }

    /// Actuator length between the attach points at angle `theta`, in.
    #[must_use]
    pub fn actuator_length(&self, theta: f64) -> f64 {
        let (s, c) = theta.sin_cos();
        let rx = c * self.arx + s * self.ary;
        let ry = -s * self.arx + c * self.ary;
        (self.atx - rx).hypot(self.aty - ry)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    const G: Geometry = Geometry { arx: 51.38, ary: 46.11, atx: 0.7, aty: 54.5 };

    #[test]
    fn zero_angle_arm_is_53_883_in() {
        assert_relative_eq!(G.thesis_arm(), 53.883, epsilon = 5e-3);
        assert_relative_eq!(G.arm(0.0), G.thesis_arm(), max_relative = 1e-12);
    }

    #[test]
    fn arm_is_the_rate_of_actuator_length_with_angle() {
        // dℓ/dθ equals the moment arm, with positive extension for positive angle.
        let h = 1e-6;
        for th in [-0.1, 0.0, 0.05, 0.1] {
            let d = (G.actuator_length(th + h) - G.actuator_length(th - h)) / (2.0 * h);
            assert_relative_eq!(d, G.arm(th), max_relative = 1e-6);
        }
    }

    #[test]
    fn arm_stays_in_the_thesis_range_over_the_gimbal() {
        // [13] gives 52.910 to 54.435 in over the operating conditions.
        for deg in [-6.0f64, -3.0, 3.0, 6.0] {
            let l = G.arm(deg.to_radians());
            assert!((52.5..=54.6).contains(&l), "L({deg}°) = {l}");
        }
    }
}
