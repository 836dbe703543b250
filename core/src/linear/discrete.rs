//! Discrete filters: continuous transfer functions turned into difference equations at the
//! engine's step by the bilinear (Tustin) transform, prewarped at a chosen frequency.
//!
//! `s = K·(z − 1)/(z + 1)` with `K = ω0/tan(ω0·dt/2)` makes the discrete response equal the
//! continuous one exactly at ω0 (the notch centre, a filter's corner); elsewhere below the
//! Nyquist frequency the frequency warps by `tan`, a fraction of a percent at a tenth of it.

use nalgebra::Complex;

use super::Tf;
use super::tf::poly_mul;
use crate::model::lanes::{Lanes, Pair};

/// Highest filter order held (the loop closure units' filters are of order one and two).
pub const MAX_ORDER: usize = 8;

/// A discrete SISO filter in transposed direct form II, its coefficients and state kept in
/// place (no heap: the controllers step ten of them every engine step).
#[derive(Debug, Clone, PartialEq)]
pub struct Discrete {
    /// Order n: `b` and `a` hold n + 1 coefficients, `z` n states.
    n: usize,
    b: [f64; MAX_ORDER + 1],
    a: [f64; MAX_ORDER + 1],
    z: [f64; MAX_ORDER],
    dt: f64,
}

fn binomial_power(p: &[f64], k: usize) -> Vec<f64> {
    (0..k).fold(vec![1.0], |acc, _| poly_mul(&acc, p))
}

impl Discrete {
    /// Tustin transform of `tf` at step `dt`, prewarped at `prewarp_hz` (`None`: plain Tustin).
    #[must_use]
    pub fn tustin(tf: &Tf, dt: f64, prewarp_hz: Option<f64>) -> Self {
        let k = match prewarp_hz {
            Some(f) => {
                let w0 = std::f64::consts::TAU * f;
                w0 / (w0 * dt / 2.0).tan()
            }
            None => 2.0 / dt,
        };
        let n = tf.den.len().max(tf.num.len()) - 1;
        // Σ c_i s^(n−i) → Σ c_i K^(n−i) (z−1)^(n−i) (z+1)^i, polynomials in z (descending).
        let map = |c: &[f64]| {
            let pad = n + 1 - c.len();
            let mut out = vec![0.0; n + 1];
            for (j, coef) in c.iter().enumerate() {
                let power = n - (j + pad);
                let term = poly_mul(&binomial_power(&[1.0, -1.0], power), &binomial_power(&[1.0, 1.0], n - power));
                for (o, t) in out.iter_mut().zip(term) {
                    *o += coef * k.powi(i32::try_from(power).unwrap_or(0)) * t;
                }
            }
            out
        };
        let (b, a) = (map(&tf.num), map(&tf.den));
        let a0 = a[0];
        // A transfer function of higher order than any design here keeps its first terms
        // (the designs are the code's own: order one or two).
        debug_assert!(n <= MAX_ORDER, "a filter of order {n}");
        let n = n.min(MAX_ORDER);
        let mut d = Self { n, b: [0.0; MAX_ORDER + 1], a: [0.0; MAX_ORDER + 1], z: [0.0; MAX_ORDER], dt };
        for (i, (bi, ai)) in b.iter().zip(&a).take(n + 1).enumerate() {
            (d.b[i], d.a[i]) = (bi / a0, ai / a0);
        }
        d
    }

    /// Filter one sample.
    #[inline]
    pub fn step(&mut self, x: f64) -> f64 {
        recursion(self.n, &self.b, &self.a, &mut self.z, x)
    }

    /// Set the internal state to the steady state for a constant input `x` (bumpless start).
    pub fn settle(&mut self, x: f64) {
        self.z = self.steady_state(x);
    }

    /// The internal state in steady state for a constant input `x`.
    fn steady_state(&self, x: f64) -> [f64; MAX_ORDER] {
        let n = self.n;
        let sum_b: f64 = self.b[..=n].iter().sum();
        let sum_a: f64 = self.a[..=n].iter().sum();
        let y = if sum_a.abs() > 1e-300 { x * sum_b / sum_a } else { 0.0 };
        // In steady state z_i = Σ_{k>i} (b_k x − a_k y).
        let mut z = [0.0; MAX_ORDER];
        for (i, zi) in z.iter_mut().enumerate().take(n) {
            *zi = (i + 1..=n).map(|k| self.b[k] * x - self.a[k] * y).sum();
        }
        z
    }

    /// Clear the state.
    pub fn reset(&mut self) {
        self.z = [0.0; MAX_ORDER];
    }

    /// Frequency response `H(e^{jω·dt})` at `f` Hz.
    #[must_use]
    pub fn at_hz(&self, f: f64) -> Complex<f64> {
        let z = Complex::from_polar(1.0, std::f64::consts::TAU * f * self.dt);
        let ev = |p: &[f64]| p.iter().fold(Complex::new(0.0, 0.0), |acc, c| acc * z + c);
        ev(&self.b[..=self.n]) / ev(&self.a[..=self.n])
    }
}

/// One sample through the transposed direct form II of order `n` (coefficients `b`, `a`,
/// state `z`), on one axis (`f64`) or both (`Pair`, the same operations in each lane). The
/// order as a constant: each filter's recursion unrolled, no loop or bounds tests (the
/// controllers step ten filters every engine step).
#[inline(always)]
fn recursion<T: Lanes>(
    n: usize,
    b: &[f64; MAX_ORDER + 1],
    a: &[f64; MAX_ORDER + 1],
    z: &mut [T; MAX_ORDER],
    x: T,
) -> T {
    #[inline(always)]
    fn order<T: Lanes, const N: usize>(
        b: &[f64; MAX_ORDER + 1],
        a: &[f64; MAX_ORDER + 1],
        z: &mut [T; MAX_ORDER],
        x: T,
    ) -> T {
        let y = T::splat(b[0]) * x + z[0];
        for i in 0..N {
            let next = if i + 1 < N { z[i + 1] } else { T::splat(0.0) };
            z[i] = next + T::splat(b[i + 1]) * x - T::splat(a[i + 1]) * y;
        }
        y
    }
    match n {
        0 => T::splat(b[0]) * x + T::splat(0.0),
        1 => order::<T, 1>(b, a, z, x),
        2 => order::<T, 2>(b, a, z, x),
        3 => order::<T, 3>(b, a, z, x),
        4 => order::<T, 4>(b, a, z, x),
        5 => order::<T, 5>(b, a, z, x),
        6 => order::<T, 6>(b, a, z, x),
        7 => order::<T, 7>(b, a, z, x),
        _ => order::<T, MAX_ORDER>(b, a, z, x),
    }
}

/// One filter on both axes: its coefficients once, each axis's state in its own lane of a
/// [`Pair`]. A step is [`Discrete::step`]'s operations on both lanes at once, so each axis
/// gets its own scalar filter's output to the last bit (`tests::a_pair_steps_as_two_filters`).
#[derive(Debug, Clone, PartialEq)]
pub struct DiscretePair {
    /// The coefficients (its own state is not used).
    filter: Discrete,
    z: [Pair; MAX_ORDER],
}

impl DiscretePair {
    /// `filter` on both axes, both at rest.
    #[must_use]
    pub fn new(filter: Discrete) -> Self {
        Self { filter, z: [Pair::splat(0.0); MAX_ORDER] }
    }

    /// Filter one sample of each axis.
    #[inline(always)]
    pub fn step(&mut self, x: Pair) -> Pair {
        recursion(self.filter.n, &self.filter.b, &self.filter.a, &mut self.z, x)
    }

    /// Each axis at the steady state of its constant input ([`Discrete::settle`]).
    pub fn settle(&mut self, x: [f64; 2]) {
        let [tilt, rock] = x.map(|x| self.filter.steady_state(x));
        self.z = std::array::from_fn(|i| Pair::new([tilt[i], rock[i]]));
    }

    /// Clear both states.
    pub fn reset(&mut self) {
        self.z = [Pair::splat(0.0); MAX_ORDER];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 50e-6;

    proptest::proptest! {
        #[test]
        fn a_pair_steps_as_two_filters(
            num in proptest::collection::vec(-10.0..10.0f64, 1..4),
            den in proptest::collection::vec(0.1..10.0f64, 4),
            inputs in proptest::collection::vec((-1.0..1.0f64, -1.0..1.0f64), 1..40),
            start in (-1.0..1.0f64, -1.0..1.0f64),
        ) {
            // A stable enough filter of order up to 3, settled at different values on each
            // axis, then driven by different inputs.
            let tf = Tf { num, den };
            let f = Discrete::tustin(&tf, 1e-3, None);
            let mut pair = DiscretePair::new(f.clone());
            let mut each = [f.clone(), f];
            pair.settle([start.0, start.1]);
            each[0].settle(start.0);
            each[1].settle(start.1);
            for (a, b) in inputs {
                let y = pair.step(Pair::new([a, b])).to_array();
                let expect = [each[0].step(a), each[1].step(b)];
                proptest::prop_assert_eq!(y.map(f64::to_bits), expect.map(f64::to_bits));
            }
        }
    }

    fn check(tf: &Tf, prewarp: f64, limit_hz: f64, tol: f64) {
        let d = Discrete::tustin(tf, DT, Some(prewarp));
        // Exact at the prewarp frequency.
        assert!((d.at_hz(prewarp) - tf.at_hz(prewarp)).norm() < 1e-9 * tf.at_hz(prewarp).norm().max(1e-3));
        for f in crate::linear::frequency::log_grid(0.1, limit_hz, 200) {
            let (c, z) = (tf.at_hz(f), d.at_hz(f));
            assert!((c - z).norm() <= tol * c.norm().max(1e-3), "{tf:?} at {f} Hz: {c} vs {z}");
        }
    }

    #[test]
    fn discrete_filters_match_continuous_ones_to_a_tenth_of_nyquist() {
        // Nyquist at 50 µs is 10 kHz. The tan warping shifts frequency by (π·f·dt)²/3: under
        // 0.2 % at 500 Hz and 0.8 % at 1 kHz, doubled in a second-order roll-off.
        let filters = [
            (Tf::biquad(8.64, 0.05, 8.64, 0.6), 8.64),
            (Tf::biquad(10.46, 0.759, 29.77, 0.866), 29.77),
            (Tf::lowpass2(120.0, 0.6), 120.0),
            (Tf::lowpass2(395.0, 1.581), 395.0),
            (Tf::lowpass_poles(167.0, 169.0), 168.0),
            (Tf::highpass1(3.0), 3.0),
            (Tf::lead1(500.0, 5000.0), 5000.0 / std::f64::consts::TAU),
        ];
        for (tf, f0) in &filters {
            check(tf, *f0, 500.0, 0.005);
            check(tf, *f0, 1000.0, 0.02);
        }
    }

    #[test]
    fn step_response_settles_at_dc_gain_and_settle_starts_there() {
        let mut d = Discrete::tustin(&Tf::lowpass2(120.0, 0.6), DT, Some(120.0));
        let mut y = 0.0;
        for _ in 0..4000 {
            y = d.step(2.0);
        }
        assert!((y - 2.0).abs() < 1e-9);
        let mut e = Discrete::tustin(&Tf::biquad(10.46, 0.759, 29.77, 0.866), DT, Some(29.77));
        e.settle(1.5);
        assert!((e.step(1.5) - 1.5).abs() < 1e-6, "settled filter starts at its output");
    }
}
