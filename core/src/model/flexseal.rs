//! Flexseal torque T4 (Sec 2.1.4): a spring plus solid friction.
//!
//! The Dahl model (Eq 2.2) gives the friction torque `Th` a state of its own: it rises at
//! `σ` per degree of travel and saturates at `Tc`, so small motions see an extra stiffness
//! (the `Kfdg` of Eq 3.1) and large ones a constant drag. The older variable-damping model
//! (Eqs 2.4-2.6) is kept for the comparison of Figs 2-13/2-14.

use crate::model::lanes::Lanes;
use crate::params::FlexsealModel;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Flexseal constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Flexseal<T = f64> {
    /// Friction model.
    pub model: FlexsealModel,
    /// Spring rate Ks, in·lbf/rad.
    pub ks: T,
    /// Dahl sigma, in·lbf/deg.
    pub sigma_deg: T,
    /// Dahl maximum torque Tc, in·lbf.
    pub tc: T,
    /// BV1, in·lbf.
    pub bv1: T,
    /// BV2, deg²/s².
    pub bv2: T,
    /// BV3, in·lbf·s/deg.
    pub bv3: T,
    /// Coulomb torque Tcf, in·lbf.
    pub tcf: T,
    /// Deflection above which BV3 applies, rad.
    pub switch: T,
    /// Smoothing band of Tcf·sgn(rate), deg/s.
    pub tcf_band_dps: T,
}

impl<T: Lanes> Flexseal<T> {
    /// Dahl friction rate `dTh/dt` (Eq 2.2) at nozzle rate `rate` (rad/s).
    ///
    /// `dTh/dt = σ·θ'·α1·(1 − α2·Th/Tc)²` with `α2 = sgn θ'`, `α1 = sgn(1 − α2·Th/Tc)`, the
    /// rate in deg/s and σ per degree (model-decisions, Units).
    #[inline]
    #[must_use]
    pub fn dahl_rate(&self, th: T, rate: T) -> T {
        let (c, zero) = (T::splat, T::splat(0.0));
        if self.model != FlexsealModel::Dahl {
            return zero;
        }
        let (forward, backward) = (rate.gt(zero), rate.lt(zero));
        T::when(
            forward | backward,
            || {
                let a2 = T::when(forward, || c(1.0), || c(-1.0));
                let s = c(1.0) - a2 * th / self.tc;
                self.sigma_deg * rate * c(DEG) * c(1.0).copysign(s) * s * s
            },
            || zero,
        )
    }

    /// Total flexseal torque T4, in·lbf, opposing positive angle (Eq 2.3 or Eq 2.6).
    ///
    /// `commanded_deg` is the commanded deflection (the peak of the present command, deg) by
    /// which the variable-damping model picks its regime (Sec 2.4: BV3 above 1.2°); with no
    /// angle command (open loop) the present deflection stands in for it.
    #[inline]
    #[must_use]
    pub fn torque(&self, theta: T, rate: T, th: T, commanded_deg: T) -> T {
        let c = T::splat;
        match self.model {
            FlexsealModel::Dahl => th + self.ks * theta,
            FlexsealModel::VariableDamping => {
                let w = rate * c(DEG); // deg/s
                let deflection = commanded_deg.max(theta.abs() * c(DEG));
                let damping = T::when(
                    deflection.gt(self.switch * c(DEG)),
                    || self.bv3,
                    || self.bv1 * w.abs() / (w * w + self.bv2),
                );
                let coulomb = self.tcf * (w / self.tcf_band_dps).clamp(c(-1.0), c(1.0));
                damping * w + coulomb + self.ks * theta
            }
        }
    }
}

impl Flexseal {
    /// The same constants in every lane of `L` (the engine evaluates both axes at once).
    #[must_use]
    pub fn lanes<L: Lanes>(&self) -> Flexseal<L> {
        Flexseal {
            ks: L::splat(self.ks),
            sigma_deg: L::splat(self.sigma_deg),
            tc: L::splat(self.tc),
            bv1: L::splat(self.bv1),
            bv2: L::splat(self.bv2),
            bv3: L::splat(self.bv3),
            tcf: L::splat(self.tcf),
            switch: L::splat(self.switch),
            tcf_band_dps: L::splat(self.tcf_band_dps),
            model: self.model,
        }
    }
}

impl Flexseal {
    /// Flexseal torque (in·lbf) against angle (deg) for a prescribed sine `θ = A·sin(2πft)`,
    /// the comparison of Figs 2-11 and 2-13: `cycles` periods from rest, sampled `n` times a
    /// period; the Dahl state is integrated with RK4 at the sample step. The sine's amplitude
    /// is the commanded deflection the variable-damping model selects its regime by.
    #[must_use]
    pub fn sine_loop(&self, amplitude_deg: f64, frequency: f64, cycles: u32, n: u32) -> Vec<(f64, f64)> {
        let w = std::f64::consts::TAU * frequency;
        let a = amplitude_deg / DEG;
        let h = 1.0 / (frequency * f64::from(n));
        let rate = |t: f64| a * w * (w * t).cos();
        let mut th = 0.0;
        let mut out = Vec::with_capacity((cycles * n) as usize + 1);
        for k in 0..=cycles * n {
            let t = f64::from(k) * h;
            let theta = a * (w * t).sin();
            out.push((theta * DEG, self.torque(theta, rate(t), th, amplitude_deg)));
            let k1 = self.dahl_rate(th, rate(t));
            let k2 = self.dahl_rate(th + 0.5 * h * k1, rate(t + 0.5 * h));
            let k3 = self.dahl_rate(th + 0.5 * h * k2, rate(t + 0.5 * h));
            let k4 = self.dahl_rate(th + h * k3, rate(t + h));
            th += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn dahl() -> Flexseal {
        Flexseal {
            model: FlexsealModel::Dahl,
            ks: 195_000.0 * DEG,
            sigma_deg: 198_000.0,
            tc: 202_000.0,
            bv1: 28_000.0,
            bv2: 1.2,
            bv3: 12_000.0,
            tcf: 4000.0,
            switch: 1.2 / DEG,
            tcf_band_dps: 0.01,
        }
    }

    #[test]
    fn dahl_starts_at_sigma_per_degree_and_saturates_at_tc() {
        let f = dahl();
        // From rest, one degree per second of motion raises Th at sigma in·lbf/s.
        assert_relative_eq!(f.dahl_rate(0.0, 1.0 / DEG), 198_000.0, max_relative = 1e-12);
        // At Th = Tc forward motion adds nothing; reversing motion releases at 4·sigma.
        assert_eq!(f.dahl_rate(f.tc, 1.0 / DEG), 0.0);
        assert_relative_eq!(f.dahl_rate(f.tc, -1.0 / DEG), -4.0 * 198_000.0, max_relative = 1e-12);
    }

    #[test]
    fn dahl_integrated_over_a_long_travel_approaches_tc() {
        // Th(φ) for steady forward travel φ (deg): dTh/dφ = σ(1 − Th/Tc)², so
        // Th = Tc·σφ/(Tc + σφ). Integrate with small steps and compare.
        let f = dahl();
        let (mut th, dphi) = (0.0, 1e-4);
        let n = 20_000; // 2 degrees of travel
        for _ in 0..n {
            th += f.dahl_rate(th, 1.0 / DEG) * dphi;
        }
        let phi = f64::from(n) * dphi;
        let exact = f.tc * f.sigma_deg * phi / (f.tc + f.sigma_deg * phi);
        assert_relative_eq!(th, exact, max_relative = 1e-3);
    }

    #[test]
    fn dahl_loop_is_a_hysteresis_bounded_by_tc() {
        // Eq 2.2 in travel φ (deg): d(1/(1 − Th/Tc))/dφ = σ/Tc, so from Th0 after φ degrees
        // 1/(1 − Th/Tc) = 1/(1 − Th0/Tc) + σφ/Tc. On the steady loop of amplitude A the
        // torque swings between ±Ts with 1/(1 − Ts/Tc) = 1/(1 + Ts/Tc) + 2σA/Tc, and at the
        // zero crossing (A degrees past the reversal) the two branches sit at ±Th0.
        let f = dahl();
        let (a, sigma, tc) = (6.14, f.sigma_deg, f.tc);
        let (mut lo, mut hi) = (0.0, tc);
        for _ in 0..100 {
            let ts = 0.5 * (lo + hi);
            if 1.0 / (1.0 - ts / tc) < 1.0 / (1.0 + ts / tc) + 2.0 * sigma * a / tc { lo = ts } else { hi = ts }
        }
        let ts = 0.5 * (lo + hi);
        let th0 = tc * (1.0 - 1.0 / (1.0 / (1.0 + ts / tc) + sigma * a / tc));
        let pts = f.sine_loop(a, 1.64, 3, 4000);
        let last_cycle = &pts[pts.len() - 4001..];
        // The friction part, T4 − Ks·θ, at the samples just past each zero crossing.
        let at_zero: Vec<f64> = last_cycle
            .windows(2)
            .filter(|w| w[0].0.signum() != w[1].0.signum())
            .map(|w| w[1].1 - f.ks * w[1].0 / DEG)
            .collect();
        assert_eq!(at_zero.len(), 2);
        let width = (at_zero[0] - at_zero[1]).abs();
        assert!((width - 2.0 * th0).abs() / (2.0 * th0) < 0.002, "{width} vs {}", 2.0 * th0);
    }

    #[test]
    fn variable_damping_switches_above_1_2_degrees_commanded() {
        let mut f = dahl();
        f.model = FlexsealModel::VariableDamping;
        let rate = 2.0 / DEG;
        let small = f.torque(1.0 / DEG, rate, 0.0, 1.0) - f.ks / DEG - f.tcf;
        assert_relative_eq!(small, 28_000.0 * 2.0 * 2.0 / (4.0 + 1.2), max_relative = 1e-12);
        let large = f.torque(1.0 / DEG, rate, 0.0, 1.5) - f.ks / DEG - f.tcf;
        assert_relative_eq!(large, 12_000.0 * 2.0, max_relative = 1e-12);
    }
}
