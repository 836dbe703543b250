//! Actuator piston and its two chambers (Sec 2.2, Eqs 2.15-2.19).
//!
//! The piston is driven by the load pressure `P1 − P2` and held by the compliance to the
//! nozzle; its stroke ends at `±XTS/2` on inelastic stops. The chambers are oil springs whose
//! stiffness grows as their volume shrinks; they leak across the piston (`Cim`) and out
//! (`Cem`), and never fall below the reservoir pressure.

use crate::model::lanes::Lanes;

/// Piston and chamber constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator<T = f64> {
    /// Piston area Ap, in².
    pub ap: T,
    /// Reciprocal of the piston mass Mp, in/(lbf·s²) (multiplying is cheaper than dividing).
    pub inv_mp: T,
    /// Viscous damping Bfa, lbf·s/in.
    pub bfa: T,
    /// Coulomb friction Fca, lbf.
    pub fca: T,
    /// Velocity band of the smoothed Coulomb friction, in/s.
    pub fca_band: T,
    /// Half stroke XTS/2, in: the stops.
    pub half_stroke: T,
    /// Chamber length at centre, `1.1·XTS/2`, in.
    pub half_length: T,
    /// Effective bulk modulus AE·beta_e, psi.
    pub beta: T,
    /// External leakage Cem, cis/psi.
    pub cem: T,
    /// Internal leakage Cim, cis/psi.
    pub cim: T,
    /// Reservoir pressure Pr, psi.
    pub pr: T,
}

impl<T: Lanes> Actuator<T> {
    /// Net force on the piston, lbf (Eq 2.15, right side), with `spring` the compliance
    /// force `Ke·(Xp − L·θ)`. Coulomb friction is `Fca·sgn(v)` smoothed linearly in `|v| <
    /// band` so that a fixed step does not chatter at rest.
    #[inline]
    #[must_use]
    pub fn force(&self, p1: T, p2: T, spring: T, v: T) -> T {
        let c = T::splat;
        self.ap * (p1 - p2) - spring - self.bfa * v - self.fca * (v / self.fca_band).clamp(c(-1.0), c(1.0))
    }

    /// `(dXp/dt, dXp'/dt)`: free motion, or held on a stop while the force presses into it.
    #[inline]
    #[must_use]
    pub fn motion(&self, xp: T, v: T, force: T) -> (T, T) {
        let zero = T::splat(0.0);
        let a = force * self.inv_mp;
        let held = (xp.ge(self.half_stroke) & v.ge(zero) & force.ge(zero))
            | (xp.le(-self.half_stroke) & v.le(zero) & force.le(zero));
        (T::when(held, || zero, || v), T::when(held, || zero, || a))
    }

    /// `(dP1/dt, dP2/dt)` for flows `q1` into chamber 1 and `q2` out of chamber 2
    /// (Eqs 2.16-2.19); a chamber at the reservoir pressure does not fall further.
    #[inline]
    #[must_use]
    pub fn pressure_rates(&self, xp: T, v: T, p1: T, p2: T, q1: T, q2: T) -> (T, T) {
        let (zero, pr) = (T::splat(0.0), self.pr);
        let v1 = self.ap * (self.half_length + xp);
        let v2 = self.ap * (self.half_length - xp);
        let leak = self.cim * (p1 - p2);
        let sweep = self.ap * v;
        // One division serves both chambers: β/V1 = β·V2/(V1·V2).
        let b = self.beta / (v1 * v2);
        let d1 = b * v2 * (q1 - self.cem * (p1 - pr) - leak - sweep);
        let d2 = b * v1 * (-q2 - self.cem * (p2 - pr) + leak + sweep);
        (T::when(p1.le(pr) & d1.lt(zero), || zero, || d1), T::when(p2.le(pr) & d2.lt(zero), || zero, || d2))
    }
}

impl Actuator {
    /// Oil stiffness of both chambers at centre, lbf/in (Eq 3.6: `4·AE·βe·Ap/(1.1·XTS)`).
    #[must_use]
    pub fn oil_stiffness(&self) -> f64 {
        2.0 * self.beta * self.ap / self.half_length
    }

    /// The same constants in every lane of `L` (the engine evaluates both axes at once).
    #[must_use]
    pub fn lanes<L: Lanes>(&self) -> Actuator<L> {
        Actuator {
            ap: L::splat(self.ap),
            inv_mp: L::splat(self.inv_mp),
            bfa: L::splat(self.bfa),
            fca: L::splat(self.fca),
            fca_band: L::splat(self.fca_band),
            half_stroke: L::splat(self.half_stroke),
            half_length: L::splat(self.half_length),
            beta: L::splat(self.beta),
            cem: L::splat(self.cem),
            cim: L::splat(self.cim),
            pr: L::splat(self.pr),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn appendix() -> Actuator {
        Actuator {
            ap: 24.6,
            inv_mp: 1.0 / 0.5208,
            bfa: 60.0,
            fca: 4.0,
            fca_band: 0.01,
            half_stroke: 13.358 / 2.0,
            half_length: 1.1 * 13.358 / 2.0,
            beta: 0.983 * 112_840.0,
            cem: 0.0,
            cim: 0.000_695,
            pr: 0.0,
        }
    }

    #[test]
    fn oil_stiffness_is_742_810_lbf_per_in() {
        assert_relative_eq!(appendix().oil_stiffness(), 742_810.0, max_relative = 1e-4);
    }

    #[test]
    fn flow_into_chamber_1_raises_p1() {
        let (d1, d2) = appendix().pressure_rates(0.0, 0.0, 1600.0, 1600.0, 10.0, 10.0);
        assert!(d1 > 0.0 && d2 < 0.0);
        // Eq 2.16 at centre: dP1/dt = AE·βe·Q/(Ap·1.1·XTS/2).
        assert_relative_eq!(d1, 0.983 * 112_840.0 * 10.0 / (24.6 * 1.1 * 13.358 / 2.0), max_relative = 1e-12);
    }

    #[test]
    fn stop_holds_while_pressed_and_releases_inward() {
        let a = appendix();
        assert_eq!(a.motion(a.half_stroke, 0.0, 100.0), (0.0, 0.0));
        let (_, acc) = a.motion(a.half_stroke, 0.0, -100.0);
        assert!(acc < 0.0);
    }

    #[test]
    fn chamber_at_reservoir_does_not_cavitate() {
        let a = appendix();
        let (d1, _) = a.pressure_rates(0.0, 1.0, 0.0, 3000.0, 0.0, 0.0);
        assert_eq!(d1, 0.0);
    }
}
