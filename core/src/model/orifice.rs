//! Orifice flow through the servovalve's four metering edges (Sec 2.3, Eq 2.28).
//!
//! `Q = k·x·ssqrt(2·Δp)` with `k = CO·WS/sqrt(1 + RCW·x²)`, where `RCW` folds the line
//! loss RF and the valve loss RV into one coefficient (Eqs 2.26-2.27).
//!
//! The square root has infinite slope at zero pressure difference, which a fixed-step
//! integrator turns into chatter. [`ssqrt`] therefore replaces `sign(u)·sqrt(|u|)` inside a
//! band `|u| < δ` by the odd cubic `(u/√δ)·(1.25 − 0.25·(u/δ)²)`, which matches the root's
//! value and slope at `|u| = δ` (C¹) and has the finite slope `1.25/√δ` at zero. With the
//! default band of 10 psi (δ = 20 in the units of `2Δp`) the change in flow is nil above
//! 10 psi of pressure difference and bounded by 0.1·k·x·√δ inside it.

use crate::model::lanes::Lanes;

/// Signed, regularized square root: `sign(u)·sqrt(|u|)` outside `|u| < delta`, a C¹ cubic inside.
#[inline]
#[must_use]
pub fn ssqrt<T: Lanes>(u: T, delta: f64) -> T {
    ssqrt_with(u, T::splat(delta), T::splat(delta.sqrt()))
}

/// [`ssqrt`] with `√delta` known (the orifice keeps it).
#[inline]
#[must_use]
pub fn ssqrt_with<T: Lanes>(u: T, delta: T, sqrt_delta: T) -> T {
    let a = u.abs();
    T::when_costly(
        a.ge(delta),
        || a.sqrt().copysign(u),
        || {
            let r = u / delta;
            (u / sqrt_delta) * (T::splat(1.25) - T::splat(0.25) * r * r)
        },
    )
}

/// Derivative of [`ssqrt`] with respect to `u`.
#[inline]
#[must_use]
pub fn ssqrt_slope(u: f64, delta: f64) -> f64 {
    let a = u.abs();
    if a >= delta { 0.5 / a.sqrt() } else { (1.25 - 0.75 * (a / delta).powi(2)) / delta.sqrt() }
}

/// The valve's orifice constants, precomputed from App. A.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Orifice<T = f64> {
    /// `CO·WS`, in²/s/sqrt(psi).
    pub k0: T,
    /// Combined loss coefficient RCW, 1/in² (Eq 2.27).
    pub rcw: T,
    /// Regularization band δ in units of `2Δp`, psi.
    pub delta: T,
    /// `√δ`.
    pub sqrt_delta: T,
}

impl<T: Lanes> Orifice<T> {
    /// Flow coefficient `k(x) = CO·WS/sqrt(1 + RCW·x²)`, in²/s/sqrt(psi).
    #[inline]
    #[must_use]
    pub fn k(&self, x: T) -> T {
        self.k0 / (T::splat(1.0) + self.rcw * x * x).sqrt()
    }

    /// Flow through an opening `kx = k(x)·x` from a pressure `high` to `low`, cis; negative
    /// when the pressure difference reverses.
    #[inline]
    #[must_use]
    pub fn flow(&self, kx: T, high: T, low: T) -> T {
        kx * ssqrt_with(T::splat(2.0) * (high - low), self.delta, self.sqrt_delta)
    }

    /// [`Orifice::chamber_flows`] with `kx = k(x)·x` already known (the plant computes it
    /// once per evaluation for the supply and the chambers both).
    #[inline]
    #[must_use]
    pub fn chamber_flows_kx(&self, kx: T, ps: T, pr: T, p1: T, p2: T) -> (T, T) {
        let forward = kx.ge(T::splat(0.0));
        let pick = |a: T, b: T| T::when(forward, || a, || b);
        (self.flow(kx, pick(ps, p1), pick(p1, pr)), self.flow(kx, pick(p2, ps), pick(pr, p2)))
    }
}

impl Orifice {
    /// From CO, WS, line loss RF, valve loss ratio FQ, full spool XSL and the band (psi of Δp).
    #[must_use]
    pub fn new(co: f64, ws: f64, rf: f64, fq: f64, xsl: f64, band_psi: f64) -> Self {
        let k0 = co * ws;
        let rv = (1.0 / (fq * fq) - 1.0) / (k0 * xsl).powi(2); // Eq 2.26
        let delta = 2.0 * band_psi;
        Self { k0, rcw: 2.0 * (rf + rv) * k0 * k0, delta, sqrt_delta: delta.sqrt() }
    }

    /// The four forms of Eq 2.28: `(Q1, Q2)`, flow into chamber 1 and out of chamber 2.
    ///
    /// `x ≥ 0` connects supply → chamber 1 and chamber 2 → reservoir; `x < 0` connects
    /// chamber 1 → reservoir and supply → chamber 2 (both flows then negative).
    #[inline]
    #[must_use]
    pub fn chamber_flows(&self, x: f64, ps: f64, pr: f64, p1: f64, p2: f64) -> (f64, f64) {
        self.chamber_flows_kx(self.k(x) * x, ps, pr, p1, p2)
    }

    /// The same constants in every lane of `L` (the engine evaluates both axes at once).
    #[must_use]
    pub fn lanes<L: Lanes>(&self) -> Orifice<L> {
        Orifice {
            k0: L::splat(self.k0),
            rcw: L::splat(self.rcw),
            delta: L::splat(self.delta),
            sqrt_delta: L::splat(self.sqrt_delta),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn appendix() -> Orifice {
        Orifice::new(73.9, 1.569, 0.0028, 1.0, 0.063, 10.0)
    }

    #[test]
    fn no_load_flow_at_full_spool_is_363_cis() {
        // model-decisions: no-load valve flow at full spool, 3200 psi: 363 cis.
        // No load: P1 = P2 = Ps/2, so each edge sees Ps/2 and 2Δp = Ps.
        let o = appendix();
        let (q1, q2) = o.chamber_flows(0.063, 3200.0, 0.0, 1600.0, 1600.0);
        assert_relative_eq!(q1, 362.6, max_relative = 2e-3);
        assert_relative_eq!(q1, q2, max_relative = 1e-12);
    }

    #[test]
    fn flow_gain_at_null_is_6559_cis_per_in() {
        // Eq 3.16: Kq = CO·WS·sqrt(Ps) at x -> 0 where the loss term vanishes.
        let o = appendix();
        let x = 1e-7;
        let (q1, _) = o.chamber_flows(x, 3200.0, 0.0, 1600.0, 1600.0);
        assert_relative_eq!(q1 / x, 6559.0, max_relative = 1e-3);
    }

    #[test]
    fn negative_spool_reverses_both_flows() {
        let o = appendix();
        let (q1, q2) = o.chamber_flows(-0.03, 3200.0, 0.0, 1600.0, 1600.0);
        assert!(q1 < 0.0 && q2 < 0.0);
        let (p1, p2) = o.chamber_flows(0.03, 3200.0, 0.0, 1600.0, 1600.0);
        assert_relative_eq!(q1, -p1, max_relative = 1e-12);
        assert_relative_eq!(q2, -p2, max_relative = 1e-12);
    }

    #[test]
    fn reverse_pressure_gives_reverse_flow() {
        // A chamber above supply pressure pushes oil back into the supply line.
        let o = appendix();
        let (q1, _) = o.chamber_flows(0.03, 1000.0, 0.0, 1500.0, 500.0);
        assert!(q1 < 0.0);
    }

    proptest! {
        #[test]
        fn ssqrt_is_exact_outside_band_and_close_inside(u in -1e4f64..1e4) {
            let d = 20.0;
            let exact = u.signum() * u.abs().sqrt();
            let r = ssqrt(u, d);
            if u.abs() >= d {
                prop_assert!((r - exact).abs() <= 1e-12 * exact.abs().max(1.0));
            } else {
                prop_assert!((r - exact).abs() <= 0.26 * d.sqrt());
            }
            // odd and monotonic
            prop_assert_eq!(ssqrt(-u, d), -r);
            prop_assert!(ssqrt(u + 0.01, d) >= r);
        }

        #[test]
        fn ssqrt_slope_matches_finite_difference(u in -100f64..100.0) {
            let d = 20.0;
            let h = 1e-6;
            let fd = (ssqrt(u + h, d) - ssqrt(u - h, d)) / (2.0 * h);
            prop_assert!((fd - ssqrt_slope(u, d)).abs() < 1e-4);
        }
    }

    #[test]
    fn ssqrt_is_c1_at_band_edge() {
        let d = 20.0;
        let below = ssqrt_slope(d * (1.0 - 1e-12), d);
        let above = ssqrt_slope(d * (1.0 + 1e-12), d);
        assert_relative_eq!(below, above, max_relative = 1e-9);
        assert_relative_eq!(ssqrt(d, d), d.sqrt(), max_relative = 1e-15);
    }
}
