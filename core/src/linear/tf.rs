//! Transfer functions as polynomial ratios, for the loop closure units' filters.
//!
//! Coefficients are in descending powers of `s`. The constructors take frequencies in Hz
//! and damping ratios, as the thesis writes its filters, and all have unit DC gain (the
//! high-pass filters unit high-frequency gain).

use nalgebra::{Complex, DMatrix};

use super::StateSpace;

/// `num(s)/den(s)`, coefficients in descending powers.
#[derive(Debug, Clone, PartialEq)]
pub struct Tf {
    /// Numerator coefficients.
    pub num: Vec<f64>,
    /// Denominator coefficients.
    pub den: Vec<f64>,
}

fn w(f: f64) -> f64 {
    std::f64::consts::TAU * f
}

/// `s²/ω² + 2ζ·s/ω + 1`.
fn quadratic(f: f64, zeta: f64) -> Vec<f64> {
    let wn = w(f);
    vec![1.0 / (wn * wn), 2.0 * zeta / wn, 1.0]
}

impl Tf {
    /// From coefficients.
    #[must_use]
    pub fn new(num: Vec<f64>, den: Vec<f64>) -> Self {
        Self { num, den }
    }

    /// Second-order ratio `(s²/ωz² + 2ζz·s/ωz + 1)/(s²/ωp² + 2ζp·s/ωp + 1)`: the ILCU notch and
    /// lead, the FLCU lead.
    #[must_use]
    pub fn biquad(fz: f64, zeta_z: f64, fp: f64, zeta_p: f64) -> Self {
        Self::new(quadratic(fz, zeta_z), quadratic(fp, zeta_p))
    }

    /// Second-order low-pass `1/(s²/ω² + 2ζ·s/ω + 1)`: demodulation filter, valve driver.
    #[must_use]
    pub fn lowpass2(f: f64, zeta: f64) -> Self {
        Self::new(vec![1.0], quadratic(f, zeta))
    }

    /// Real-pole low-pass `1/((s/ω1 + 1)(s/ω2 + 1))`: the pressure transducer.
    #[must_use]
    pub fn lowpass_poles(f1: f64, f2: f64) -> Self {
        Self::new(vec![1.0], poly_mul(&[1.0 / w(f1), 1.0], &[1.0 / w(f2), 1.0]))
    }

    /// First-order high-pass `(s/ω)/(s/ω + 1)`: a differentiator with a pole at `f` (the FLCU
    /// dynamic pressure feedback).
    #[must_use]
    pub fn highpass1(f: f64) -> Self {
        Self::new(vec![1.0 / w(f), 0.0], vec![1.0 / w(f), 1.0])
    }

    /// First-order lead `(s/ωz + 1)/(s/ωp + 1)`, frequencies in rad/s.
    #[must_use]
    pub fn lead1(wz: f64, wp: f64) -> Self {
        Self::new(vec![1.0 / wz, 1.0], vec![1.0 / wp, 1.0])
    }

    /// Product of two transfer functions.
    #[must_use]
    pub fn times(&self, other: &Tf) -> Tf {
        Tf::new(poly_mul(&self.num, &other.num), poly_mul(&self.den, &other.den))
    }

    /// Value at complex `s`.
    #[must_use]
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        poly_eval(&self.num, s) / poly_eval(&self.den, s)
    }

    /// Value at `f` Hz.
    #[must_use]
    pub fn at_hz(&self, f: f64) -> Complex<f64> {
        self.eval(Complex::new(0.0, w(f)))
    }

    /// Controllable canonical state-space realization of a proper transfer function.
    ///
    /// # Panics
    /// If the numerator's degree exceeds the denominator's or the leading coefficient is
    /// zero: constructors here never build such a filter.
    #[must_use]
    pub fn to_ss(&self) -> StateSpace {
        let den = trim(&self.den);
        let num = trim(&self.num);
        let n = den.len() - 1;
        assert!(num.len() <= den.len() && den[0] != 0.0, "improper transfer function");
        let a0 = den[0];
        let a: Vec<f64> = den.iter().map(|x| x / a0).collect();
        let mut b = vec![0.0; n + 1 - num.len()];
        b.extend(num.iter().map(|x| x / a0));
        let d = b[0];
        let mut am = DMatrix::zeros(n, n);
        for i in 0..n.saturating_sub(1) {
            am[(i, i + 1)] = 1.0;
        }
        for j in 0..n {
            am[(n - 1, j)] = -a[n - j];
        }
        let mut bm = DMatrix::zeros(n, 1);
        if n > 0 {
            bm[(n - 1, 0)] = 1.0;
        }
        let cm = DMatrix::from_fn(1, n, |_, j| b[n - j] - a[n - j] * d);
        StateSpace::new(am, bm, cm, DMatrix::from_element(1, 1, d))
    }
}

fn trim(p: &[f64]) -> Vec<f64> {
    let first = p.iter().position(|x| *x != 0.0).unwrap_or(p.len().saturating_sub(1));
    p[first..].to_vec()
}

/// Product of two polynomials (descending powers).
#[must_use]
pub(super) fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

fn poly_eval(p: &[f64], s: Complex<f64>) -> Complex<f64> {
    p.iter().fold(Complex::new(0.0, 0.0), |acc, c| acc * s + c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn state_space_realization_matches_the_polynomials() {
        let filters = [
            Tf::biquad(8.64, 0.05, 8.64, 0.6),
            Tf::biquad(10.46, 0.759, 29.77, 0.866),
            Tf::lowpass2(395.0, 1.581),
            Tf::lowpass_poles(167.0, 169.0),
            Tf::highpass1(3.0),
            Tf::lead1(500.0, 5000.0),
        ];
        for tf in &filters {
            let ss = tf.to_ss();
            for f in [0.1, 3.0, 8.64, 50.0, 400.0] {
                assert!((ss.at_hz(f) - tf.at_hz(f)).norm() < 1e-9 * tf.at_hz(f).norm().max(1.0), "{tf:?} at {f}");
            }
        }
    }

    #[test]
    fn filters_have_unit_dc_gain_and_the_notch_digs_at_its_centre() {
        for tf in [Tf::biquad(8.64, 0.05, 8.64, 0.6), Tf::lowpass2(120.0, 0.6), Tf::lowpass_poles(167.0, 169.0)] {
            assert!((tf.at_hz(1e-6).norm() - 1.0).abs() < 1e-9);
        }
        assert!((Tf::biquad(8.64, 0.05, 8.64, 0.6).at_hz(8.64).norm() - 0.05 / 0.6).abs() < 1e-9);
        assert!((Tf::highpass1(3.0).at_hz(1e5).norm() - 1.0).abs() < 1e-6);
    }
}
