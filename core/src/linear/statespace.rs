//! Continuous state-space models `x' = A·x + B·u`, `y = C·x + D·u`.

use nalgebra::{Complex, DMatrix};

/// A continuous linear time-invariant model.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix A (n×n).
    pub a: DMatrix<f64>,
    /// Input matrix B (n×m).
    pub b: DMatrix<f64>,
    /// Output matrix C (p×n).
    pub c: DMatrix<f64>,
    /// Feedthrough D (p×m).
    pub d: DMatrix<f64>,
}

impl StateSpace {
    /// From the four matrices (dimensions must agree).
    ///
    /// # Panics
    /// When the dimensions do not agree: a programming error, not an input error.
    #[must_use]
    pub fn new(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>, d: DMatrix<f64>) -> Self {
        assert!(
            a.is_square()
                && a.nrows() == b.nrows()
                && c.ncols() == a.ncols()
                && d.nrows() == c.nrows()
                && d.ncols() == b.ncols()
        );
        Self { a, b, c, d }
    }

    /// A static gain `k` (no states).
    #[must_use]
    pub fn gain(k: f64) -> Self {
        Self::new(DMatrix::zeros(0, 0), DMatrix::zeros(0, 1), DMatrix::zeros(1, 0), DMatrix::from_element(1, 1, k))
    }

    /// Number of states.
    #[must_use]
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// The single-input single-output model from input `i` to output `o`.
    #[must_use]
    pub fn siso(&self, o: usize, i: usize) -> Self {
        Self::new(
            self.a.clone(),
            self.b.columns(i, 1).into_owned(),
            self.c.rows(o, 1).into_owned(),
            self.d.view((o, i), (1, 1)).into_owned(),
        )
    }

    /// Transfer value `C(sI − A)⁻¹B + D` of a SISO model at complex `s`.
    #[must_use]
    pub fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let n = self.order();
        let d = Complex::new(self.d[(0, 0)], 0.0);
        if n == 0 {
            return d;
        }
        let m = DMatrix::<Complex<f64>>::from_fn(
            n,
            n,
            |r, c| if r == c { s } else { Complex::new(0.0, 0.0) } - Complex::new(self.a[(r, c)], 0.0),
        );
        let b = DMatrix::<Complex<f64>>::from_fn(n, 1, |r, _| Complex::new(self.b[(r, 0)], 0.0));
        match m.lu().solve(&b) {
            Some(x) => (0..n).map(|k| x[(k, 0)] * self.c[(0, k)]).sum::<Complex<f64>>() + d,
            None => Complex::new(f64::INFINITY, 0.0),
        }
    }

    /// Frequency response of a SISO model at `f` Hz.
    #[must_use]
    pub fn at_hz(&self, f: f64) -> Complex<f64> {
        self.eval(Complex::new(0.0, std::f64::consts::TAU * f))
    }

    /// `self` followed by `next` (`y = next(self(u))`), SISO or matching dimensions.
    #[must_use]
    pub fn series(&self, next: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.order(), next.order());
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&next.a);
        a.view_mut((n1, 0), (n2, n1)).copy_from(&(&next.b * &self.c));
        let mut b = DMatrix::zeros(n1 + n2, self.b.ncols());
        b.view_mut((0, 0), (n1, self.b.ncols())).copy_from(&self.b);
        b.view_mut((n1, 0), (n2, self.b.ncols())).copy_from(&(&next.b * &self.d));
        let mut c = DMatrix::zeros(next.c.nrows(), n1 + n2);
        c.view_mut((0, 0), (next.c.nrows(), n1)).copy_from(&(&next.d * &self.c));
        c.view_mut((0, n1), (next.c.nrows(), n2)).copy_from(&next.c);
        StateSpace::new(a, b, c, &next.d * &self.d)
    }

    /// Scale the output by `k`.
    #[must_use]
    pub fn scale(&self, k: f64) -> StateSpace {
        StateSpace::new(self.a.clone(), self.b.clone(), &self.c * k, &self.d * k)
    }

    /// Negative feedback of a SISO model: `y = G·(u − H·y)` with `H = h`.
    #[must_use]
    pub fn feedback(&self, h: &StateSpace) -> StateSpace {
        let (n1, n2) = (self.order(), h.order());
        let (d1, d2) = (self.d[(0, 0)], h.d[(0, 0)]);
        let s = 1.0 / (1.0 + d1 * d2);
        // y = s·(C1 x1 − D1 C2 x2 + D1 u);  e = u − C2 x2 − D2 y.
        let mut cy = DMatrix::zeros(1, n1 + n2);
        cy.view_mut((0, 0), (1, n1)).copy_from(&(&self.c * s));
        cy.view_mut((0, n1), (1, n2)).copy_from(&(&h.c * (-d1 * s)));
        let dy = d1 * s;
        let mut ce = &cy * (-d2);
        for k in 0..n2 {
            ce[(0, n1 + k)] -= h.c[(0, k)];
        }
        let de = 1.0 - d2 * dy;
        let mut a = DMatrix::zeros(n1 + n2, n1 + n2);
        a.view_mut((0, 0), (n1, n1)).copy_from(&self.a);
        a.view_mut((n1, n1), (n2, n2)).copy_from(&h.a);
        let top = &self.b * &ce;
        let bottom = &h.b * &cy;
        a.view_mut((0, 0), (n1, n1 + n2)).zip_apply(&top, |x, y| *x += y);
        a.view_mut((n1, 0), (n2, n1 + n2)).zip_apply(&bottom, |x, y| *x += y);
        let mut b = DMatrix::zeros(n1 + n2, 1);
        b.view_mut((0, 0), (n1, 1)).copy_from(&(&self.b * de));
        b.view_mut((n1, 0), (n2, 1)).copy_from(&(&h.b * dy));
        StateSpace::new(a, b, cy, DMatrix::from_element(1, 1, dy))
    }

    /// Eigenvalues of A, rad/s.
    #[must_use]
    pub fn poles(&self) -> Vec<Complex<f64>> {
        if self.order() == 0 {
            return Vec::new();
        }
        self.a.complex_eigenvalues().iter().copied().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::Tf;

    #[test]
    fn series_and_feedback_agree_with_transfer_algebra() {
        let g = Tf::new(vec![2.0], vec![1.0, 3.0, 2.0]).to_ss(); // 2/((s+1)(s+2))
        let h = Tf::new(vec![1.0, 0.5], vec![1.0, 4.0]).to_ss(); // (s+0.5)/(s+4)
        for w in [0.1, 1.0, 7.0] {
            let s = Complex::new(0.0, w);
            let (gv, hv) = (g.eval(s), h.eval(s));
            assert!((g.series(&h).eval(s) - gv * hv).norm() < 1e-12);
            assert!((g.feedback(&h).eval(s) - gv / (1.0 + gv * hv)).norm() < 1e-12);
            assert!((h.feedback(&g).eval(s) - hv / (1.0 + hv * gv)).norm() < 1e-12);
            assert!((g.feedback(&StateSpace::gain(3.0)).eval(s) - gv / (1.0 + 3.0 * gv)).norm() < 1e-12);
        }
    }
}
