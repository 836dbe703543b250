//! Two-stage jet-deflector servovalve (Sec 2.5, Eqs 2.35-2.37).
//!
//! The first stage is a lag from effective current to jet flow `Qa`, limited to `Qs1`; the
//! jet flow beyond a threshold `Qs2` drives the spool through the drive area `A1`, opposed
//! by the pressure coefficient `Qx0`. Each working torque motor adds its jet's flow, so a
//! lost motor (NTM 3 → 2) lowers the spool's gain, speed and bandwidth.

use crate::model::lanes::Lanes;

/// Servovalve constants (App. A.3, with the A1 erratum).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Servovalve<T = f64> {
    /// First-stage time constant tau, s.
    pub tau: T,
    /// Spool drive area A1, in².
    pub a1: T,
    /// Feedback spring gain Kv1, mA/in.
    pub kv1: T,
    /// First-stage flow gain Kq, cis/mA.
    pub kq: T,
    /// First-stage flow limit Qs1, cis.
    pub qs1: T,
    /// First-stage flow threshold Qs2, cis.
    pub qs2: T,
    /// Pressure coefficient Qx0, cis/in.
    pub qx0: T,
    /// Spool stop XSL, in.
    pub xsl: T,
    /// 1/tau, 1/s (precomputed).
    pub inv_tau: T,
    /// 1/A1, 1/in² (precomputed).
    pub inv_a1: T,
}

impl<T: Lanes> Servovalve<T> {
    /// Time derivatives `(dQa/dt, dx/dt)` for current `ic` (mA) and `ntm` working torque
    /// motors. At a limit (|Qa| = Qs1, |x| = XSL) the outward derivative is zero; the
    /// engine clamps the state after each step.
    #[inline]
    #[must_use]
    pub fn derivatives(&self, qa: T, x: T, ic: T, ntm: T) -> (T, T) {
        let zero = T::splat(0.0);
        // Eq 2.37: the feedback spring offsets current; Eq 2.35: first-stage lag.
        let dqa = (self.kq * (ic - self.kv1 * x) - qa) * self.inv_tau;
        let dqa_held = (qa.ge(self.qs1) & dqa.gt(zero)) | (qa.le(-self.qs1) & dqa.lt(zero));
        // Threshold: Qa' = sign(Qa)·max(|Qa| − Qs2, 0) (the max is never −0, so its sign
        // copied is the product with sign(Qa), bit for bit).
        let qa_thr = (qa.abs() - self.qs2).max(zero).copysign(qa);
        // Eq 2.36.
        let dx = (ntm * qa_thr - self.qx0 * x) * self.inv_a1;
        let dx_held = (x.ge(self.xsl) & dx.gt(zero)) | (x.le(-self.xsl) & dx.lt(zero));
        (T::when(dqa_held, || zero, || dqa), T::when(dx_held, || zero, || dx))
    }
}

impl Servovalve {
    /// From App. A.3 values: tau s, A1 in², Kv1 mA/in, Kq cis/mA, Qs1, Qs2 cis, Qx0 cis/in, XSL in.
    #[must_use]
    #[allow(clippy::too_many_arguments)] // the appendix' list, in its order
    pub fn new(tau: f64, a1: f64, kv1: f64, kq: f64, qs1: f64, qs2: f64, qx0: f64, xsl: f64) -> Self {
        Self { tau, a1, kv1, kq, qs1, qs2, qx0, xsl, inv_tau: 1.0 / tau, inv_a1: 1.0 / a1 }
    }

    /// Linearized natural frequency (rad/s), damping ratio and DC gain (in/mA) with `ntm`
    /// motors, neglecting the limits and the threshold (Sec 3.5).
    #[must_use]
    pub fn linear_characteristics(&self, ntm: f64) -> (f64, f64, f64) {
        let trace = 1.0 / self.tau + self.qx0 / self.a1;
        let det = (self.qx0 + ntm * self.kq * self.kv1) / (self.tau * self.a1);
        let wn = det.sqrt();
        (wn, trace / (2.0 * wn), ntm * self.kq / (self.qx0 + ntm * self.kq * self.kv1))
    }

    /// The same constants in every lane of `L` (the engine evaluates both axes at once).
    #[must_use]
    pub fn lanes<L: Lanes>(&self) -> Servovalve<L> {
        Servovalve {
            tau: L::splat(self.tau),
            a1: L::splat(self.a1),
            kv1: L::splat(self.kv1),
            kq: L::splat(self.kq),
            qs1: L::splat(self.qs1),
            qs2: L::splat(self.qs2),
            qx0: L::splat(self.qx0),
            xsl: L::splat(self.xsl),
            inv_tau: L::splat(self.inv_tau),
            inv_a1: L::splat(self.inv_a1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn appendix() -> Servovalve {
        Servovalve::new(0.0025, 0.3068, 590.0, 0.04, 0.475, 0.004, 10.68, 0.063)
    }

    #[test]
    fn linearization_matches_model_decisions_table() {
        let sv = appendix();
        let (wn, z, k) = sv.linear_characteristics(3.0);
        assert_relative_eq!(wn / std::f64::consts::TAU, 51.9, max_relative = 2e-3);
        assert_relative_eq!(z, 0.667, max_relative = 2e-3);
        assert_relative_eq!(k, 0.00147, max_relative = 3e-3);
        let (wn, z, k) = sv.linear_characteristics(2.0);
        assert_relative_eq!(wn / std::f64::consts::TAU, 43.7, max_relative = 2e-3);
        assert_relative_eq!(z, 0.791, max_relative = 2e-3);
        assert_relative_eq!(k, 0.00138, max_relative = 3e-3);
    }

    #[test]
    fn positive_current_opens_spool_positively() {
        let (dqa, _) = appendix().derivatives(0.0, 0.0, 5.0, 3.0);
        assert!(dqa > 0.0);
        let (_, dx) = appendix().derivatives(0.1, 0.0, 5.0, 3.0);
        assert!(dx > 0.0);
    }

    #[test]
    fn threshold_blocks_tiny_jet_flow_and_stops_hold() {
        let sv = appendix();
        let (_, dx) = sv.derivatives(0.003, 0.0, 0.0, 3.0);
        assert_eq!(dx, 0.0);
        let (_, dx) = sv.derivatives(0.4, sv.xsl, 60.0, 3.0);
        assert_eq!(dx, 0.0);
        let (dqa, _) = sv.derivatives(sv.qs1, 0.0, 60.0, 3.0);
        assert_eq!(dqa, 0.0);
    }

    #[test]
    fn no_torque_motors_lets_the_spool_recentre() {
        let (_, dx) = appendix().derivatives(0.4, 0.03, 60.0, 0.0);
        assert!(dx < 0.0);
    }
}
