//! Frequency response on a log grid, stability margins with their crossovers, closed-loop
//! bandwidth.
//!
//! Margins for a loop `L` broken at one point: at each phase crossover (∠L = ±180°) the gain
//! margin `−20·log10|L|`; at each gain crossover (|L| = 1) the phase margin, the angle between
//! `L` and the critical point −1, `180° − |∠L|` with the phase wrapped to (−180°, 180°].
//! A lightly damped mode adds crossovers, and a lightly damped zero pair (the nozzle ringing
//! on the flexseal alone, ~1.7 Hz, in the pressure loop) can swing the phase positive, so
//! every crossover is found (on a dense log grid, each refined by bisection) and the
//! smallest margins are reported: the gain margin over the phase crossovers where |L| < 1
//! (how far the gain may rise), the phase margin over all gain crossovers. Margins alone do
//! not prove stability for such loops; [`is_stable`] checks the closed loop's poles.

use nalgebra::Complex;
use serde::Serialize;

use super::StateSpace;

/// One point of a Bode plot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BodePoint {
    /// Frequency, Hz.
    pub hz: f64,
    /// Magnitude, dB.
    pub db: f64,
    /// Phase, deg, unwrapped from low frequency.
    pub deg: f64,
}

/// Log-spaced frequencies from `lo` to `hi` Hz.
#[must_use]
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.log10(), hi.log10());
    (0..n).map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1) as f64)).collect()
}

/// Bode data of a SISO model over `grid` (Hz), with the phase unwrapped.
#[must_use]
pub fn bode(sys: &StateSpace, grid: &[f64]) -> Vec<BodePoint> {
    let mut out: Vec<BodePoint> = Vec::with_capacity(grid.len());
    for &hz in grid {
        let h = sys.at_hz(hz);
        let mut deg = h.arg().to_degrees();
        if let Some(prev) = out.last() {
            deg -= 360.0 * ((deg - prev.deg) / 360.0).round();
        }
        out.push(BodePoint { hz, db: 20.0 * h.norm().log10(), deg });
    }
    out
}

/// A crossover with its margin.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Crossover {
    /// Frequency, Hz.
    pub hz: f64,
    /// Margin there: dB for a phase crossover, deg for a gain crossover.
    pub margin: f64,
}

/// Stability margins of a loop.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Margins {
    /// Smallest gain margin, dB (∞ when the phase never reaches −180°).
    pub gain_margin_db: f64,
    /// Its phase-crossover frequency, Hz.
    pub phase_crossover_hz: f64,
    /// Smallest phase margin, deg (∞ when |L| never crosses 1).
    pub phase_margin_deg: f64,
    /// Its gain-crossover frequency, Hz.
    pub gain_crossover_hz: f64,
    /// Every phase crossover.
    pub phase_crossovers: Vec<Crossover>,
    /// Every gain crossover.
    pub gain_crossovers: Vec<Crossover>,
}

fn wrap180(deg: f64) -> f64 {
    let x = (deg + 180.0).rem_euclid(360.0) - 180.0;
    if x <= -180.0 { x + 360.0 } else { x }
}

/// Margins of `l` searched between `lo` and `hi` Hz.
#[must_use]
pub fn margins(l: &StateSpace, lo: f64, hi: f64) -> Margins {
    margins_on(l, lo, hi, 4000)
}

/// [`margins`] on a grid of `n` points (fewer is faster, for gain searches).
#[must_use]
pub fn margins_on(l: &StateSpace, lo: f64, hi: f64, n: usize) -> Margins {
    let grid = log_grid(lo, hi, n);
    let pts = bode(l, &grid);
    let mut gain_crossovers = Vec::new();
    let mut phase_crossovers = Vec::new();
    for w in pts.windows(2) {
        let (p, q) = (w[0], w[1]);
        if (p.db > 0.0) != (q.db > 0.0) {
            let hz = bisect(p.hz, q.hz, |f| 20.0 * l.at_hz(f).norm().log10(), p.db > 0.0);
            let phase = unwrap_near(l.at_hz(hz), p.deg);
            gain_crossovers.push(Crossover { hz, margin: 180.0 - wrap180(phase).abs() });
        }
        // Phase crossing an odd multiple of 180°.
        let k = ((p.deg + 180.0) / 360.0).floor();
        let level = 360.0 * k - 180.0;
        let crosses = |a: f64, b: f64, lv: f64| (a - lv) * (b - lv) <= 0.0 && a != b;
        for lv in [level, level + 360.0] {
            if crosses(p.deg, q.deg, lv) {
                let hz = bisect(p.hz, q.hz, |f| unwrap_near(l.at_hz(f), p.deg) - lv, p.deg > lv);
                phase_crossovers.push(Crossover { hz, margin: -20.0 * l.at_hz(hz).norm().log10() });
            }
        }
    }
    let min = |v: &[Crossover]| v.iter().copied().min_by(|a, b| a.margin.total_cmp(&b.margin));
    let rising: Vec<Crossover> = phase_crossovers.iter().copied().filter(|c| c.margin > 0.0).collect();
    let gm = min(&rising);
    let pm = min(&gain_crossovers);
    Margins {
        gain_margin_db: gm.map_or(f64::INFINITY, |c| c.margin),
        phase_crossover_hz: gm.map_or(f64::NAN, |c| c.hz),
        phase_margin_deg: pm.map_or(f64::INFINITY, |c| c.margin),
        gain_crossover_hz: pm.map_or(f64::NAN, |c| c.hz),
        phase_crossovers,
        gain_crossovers,
    }
}

fn unwrap_near(h: Complex<f64>, reference: f64) -> f64 {
    let d = h.arg().to_degrees();
    d - 360.0 * ((d - reference) / 360.0).round()
}

/// Root of `g` between `a` and `b` where `g(a)` has sign `positive_at_a`.
fn bisect(mut a: f64, mut b: f64, g: impl Fn(f64) -> f64, positive_at_a: bool) -> f64 {
    for _ in 0..60 {
        let m = (a * b).sqrt();
        if (g(m) > 0.0) == positive_at_a {
            a = m;
        } else {
            b = m;
        }
    }
    (a * b).sqrt()
}

/// The loop gain `k` (searched on a log scale between `lo` and `hi`) that brings the smallest
/// margins of `k·l` closest to `target_gm_db` and `target_pm_deg`, each error counted
/// relative to its target. Returns the gain and the margins it gives.
#[must_use]
pub fn tune_gain(l: &StateSpace, lo: f64, hi: f64, target_gm_db: f64, target_pm_deg: f64) -> (f64, Margins) {
    let cost = |k: f64| {
        let m = margins_on(&l.scale(k), 0.01, 2000.0, 1200);
        let (gm, pm) = (m.gain_margin_db.min(3.0 * target_gm_db), m.phase_margin_deg.min(3.0 * target_pm_deg));
        ((gm - target_gm_db) / target_gm_db).powi(2) + ((pm - target_pm_deg) / target_pm_deg).powi(2)
    };
    let (a, b) = (lo.ln(), hi.ln());
    let n = 120;
    let mut best = (f64::INFINITY, lo);
    for i in 0..=n {
        let k = (a + (b - a) * f64::from(i) / f64::from(n)).exp();
        let c = cost(k);
        if c < best.0 {
            best = (c, k);
        }
    }
    // Golden-section refinement around the best grid point.
    let step = (b - a) / f64::from(n);
    let (mut x0, mut x1) = (best.1.ln() - step, best.1.ln() + step);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..40 {
        let (m1, m2) = (x1 - g * (x1 - x0), x0 + g * (x1 - x0));
        if cost(m1.exp()) < cost(m2.exp()) {
            x1 = m2;
        } else {
            x0 = m1;
        }
    }
    let k = (0.5 * (x0 + x1)).exp();
    let k = if cost(k) <= best.0 { k } else { best.1 };
    (k, margins(&l.scale(k), 0.01, 2000.0))
}

/// Whether every pole of `sys` lies in the open left half-plane.
#[must_use]
pub fn is_stable(sys: &StateSpace) -> bool {
    sys.poles().iter().all(|p| p.re < 0.0)
}

/// Closed-loop −3 dB bandwidth, Hz: the first frequency where `|T(jω)|` falls 3 dB below
/// `|T(0)|` (searched up to `hi`).
#[must_use]
pub fn bandwidth(t: &StateSpace, hi: f64) -> f64 {
    let dc = t.at_hz(1e-4).norm();
    let target = dc / 2f64.sqrt();
    let grid = log_grid(1e-3, hi, 3000);
    for w in grid.windows(2) {
        if t.at_hz(w[1]).norm() < target {
            return bisect(w[0], w[1], |f| t.at_hz(f).norm() - target, true);
        }
    }
    f64::INFINITY
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::Tf;

    #[test]
    fn second_order_bandwidth_and_poles_are_textbook() {
        // ωn = 2π·10, ζ = 0.707: −3 dB at ωn exactly; poles at ωn·(−ζ ± j·sqrt(1 − ζ²)).
        let t = Tf::lowpass2(10.0, std::f64::consts::FRAC_1_SQRT_2).to_ss();
        assert!((bandwidth(&t, 1000.0) - 10.0).abs() < 1e-6);
        let p = t.poles();
        let wn = std::f64::consts::TAU * 10.0;
        assert!(
            p.iter()
                .all(|z| (z.norm() - wn).abs() < 1e-6 && (z.re + wn * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6)
        );
    }

    #[test]
    fn integrator_with_lag_has_the_closed_form_margins() {
        // L = K/(s·(τs + 1)), K = 10, τ = 0.01: |L| = 1 at ω with ω²(1 + τ²ω²) = K²;
        // PM = 90° − atan(τω); the phase never reaches −180°, so GM = ∞.
        let (k, tau) = (10.0, 0.01);
        let l = Tf::new(vec![k], vec![tau, 1.0, 0.0]).to_ss();
        let m = margins(&l, 0.01, 1000.0);
        let w2 = (-1.0 + (1.0 + 4.0 * tau * tau * k * k).sqrt()) / (2.0 * tau * tau);
        let wc = w2.sqrt();
        assert!((m.gain_crossover_hz - wc / std::f64::consts::TAU).abs() < 1e-6);
        assert!((m.phase_margin_deg - (90.0 - (tau * wc).atan().to_degrees())).abs() < 1e-6);
        assert!(m.gain_margin_db.is_infinite());
    }

    #[test]
    fn tuning_finds_the_gain_for_a_gain_margin() {
        // L = K/(s(s+1)(s+10)) has GM = 20·log10(110/K): a 10 dB target with a PM target
        // that the same K meets is reached at K = 110/10^(10/20) = 34.8.
        let l = Tf::new(vec![1.0], vec![1.0, 11.0, 10.0, 0.0]).to_ss();
        let k_true = 110.0 / 10f64.powf(0.5);
        let pm = margins(&l.scale(k_true), 0.001, 100.0).phase_margin_deg;
        let (k, m) = tune_gain(&l, 1.0, 1000.0, 10.0, pm);
        assert!((k / k_true - 1.0).abs() < 1e-3, "{k} vs {k_true}");
        assert!((m.gain_margin_db - 10.0).abs() < 0.01);
    }

    #[test]
    fn integrator_with_two_lags_has_the_closed_form_gain_margin() {
        // L = K/(s(s+1)(s+10)): phase −180° at ω = sqrt(10); GM = 20·log10(110/K).
        let k = 20.0;
        let l = Tf::new(vec![k], vec![1.0, 11.0, 10.0, 0.0]).to_ss();
        let m = margins(&l, 0.001, 100.0);
        assert!((m.phase_crossover_hz - 10f64.sqrt() / std::f64::consts::TAU).abs() < 1e-6);
        assert!((m.gain_margin_db - 20.0 * (110.0 / k).log10()).abs() < 1e-6);
    }
}
