//! One axis or both at once: the parts' equations are written once over [`Lanes`], a number
//! type that is either a plain `f64` (one axis) or a pair of them in one SIMD register
//! (`wide::f64x2`: tilt in lane 0, rock in lane 1).
//!
//! Tilt and rock obey the same equations with different states, so the engine evaluates them
//! side by side: each `+ − × ÷ √` is then one instruction for both axes. Every lane operation
//! is the IEEE operation of the scalar code, in the same order, so a two-lane evaluation gives
//! the scalar one's results to the last bit (`tests::lanes_agree_with_scalars_bit_for_bit`,
//! and the engine's fingerprints in `core/tests/structural_mode.rs`).
//!
//! Branches become selects: on lanes both sides are evaluated and each lane keeps its own
//! ([`Lanes::when`]); a scalar still takes only its branch.

use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Sub};

use wide::f64x2;

/// A number of one or two lanes with the operations the parts' equations use.
pub trait Lanes:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// A per-lane truth value.
    type Mask: Copy + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask>;
    /// Lanes: 1 or 2.
    const WIDTH: usize;

    /// The same value in every lane.
    fn splat(v: f64) -> Self;
    /// Lanes from the tilt and rock values (a scalar takes tilt's).
    fn from_axes(v: [f64; 2]) -> Self;
    /// The lanes as tilt and rock values (a scalar gives tilt's, rock's left 0).
    fn to_axes(self) -> [f64; 2];
    /// Square root.
    #[must_use]
    fn sqrt(self) -> Self;
    /// Absolute value.
    #[must_use]
    fn abs(self) -> Self;
    /// `self`'s magnitude with `sign`'s sign.
    #[must_use]
    fn copysign(self, sign: Self) -> Self;
    /// The larger, as `f64::max` for numbers.
    #[must_use]
    fn max(self, other: Self) -> Self;
    /// The smaller, as `f64::min` for numbers.
    #[must_use]
    fn min(self, other: Self) -> Self;
    /// `self ≥ other`.
    fn ge(self, other: Self) -> Self::Mask;
    /// `self > other`.
    fn gt(self, other: Self) -> Self::Mask;
    /// `self ≤ other`.
    fn le(self, other: Self) -> Self::Mask;
    /// `self < other`.
    fn lt(self, other: Self) -> Self::Mask;
    /// `self == other`.
    fn eq(self, other: Self) -> Self::Mask;
    /// Per lane: `yes()` where `mask` holds, `no()` elsewhere. A scalar evaluates one side;
    /// lanes evaluate both (they are pure) and pick per lane.
    fn when(mask: Self::Mask, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self;
    /// [`Lanes::when`] for sides worth skipping: lanes evaluate only the side every lane
    /// takes when they agree (a test and a branch, against a side's divisions).
    fn when_costly(mask: Self::Mask, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self;
    /// Apply a scalar function to each lane (for what has no lane instruction, e.g. `sin`).
    #[must_use]
    fn map(self, f: impl Fn(f64) -> f64) -> Self;

    /// As `f64::clamp` (`lo` where below, `hi` where above, else itself).
    #[inline]
    #[must_use]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        let x = Self::when(self.lt(lo), || lo, || self);
        Self::when(x.gt(hi), || hi, || x)
    }
}

impl Lanes for f64 {
    type Mask = bool;
    const WIDTH: usize = 1;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn from_axes(v: [f64; 2]) -> Self {
        v[0]
    }
    #[inline(always)]
    fn to_axes(self) -> [f64; 2] {
        [self, 0.0]
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        f64::copysign(self, sign)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> bool {
        self >= other
    }
    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }
    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }
    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }
    #[inline(always)]
    #[allow(clippy::float_cmp)] // exact comparison is the point (a rate of exactly zero)
    fn eq(self, other: Self) -> bool {
        self == other
    }
    #[inline(always)]
    fn when(mask: bool, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        if mask { yes() } else { no() }
    }
    #[inline(always)]
    fn when_costly(mask: bool, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        if mask { yes() } else { no() }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        f64::clamp(self, lo, hi)
    }
}

/// Tilt and rock in one register.
pub type Pair = f64x2;

impl Lanes for f64x2 {
    type Mask = f64x2;
    const WIDTH: usize = 2;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x2::splat(v)
    }
    #[inline(always)]
    fn from_axes(v: [f64; 2]) -> Self {
        f64x2::new(v)
    }
    #[inline(always)]
    fn to_axes(self) -> [f64; 2] {
        self.to_array()
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64x2::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64x2::abs(self)
    }
    #[inline(always)]
    fn copysign(self, sign: Self) -> Self {
        let bit = f64x2::splat(-0.0);
        f64x2::abs(self) | (sign & bit)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        // The operands' order makes SSE's `maxpd` agree with `f64::max` on numbers.
        f64x2::fast_max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64x2::fast_min(self, other)
    }
    #[inline(always)]
    fn ge(self, other: Self) -> Self {
        self.simd_ge(other)
    }
    #[inline(always)]
    fn gt(self, other: Self) -> Self {
        self.simd_gt(other)
    }
    #[inline(always)]
    fn le(self, other: Self) -> Self {
        self.simd_le(other)
    }
    #[inline(always)]
    fn lt(self, other: Self) -> Self {
        self.simd_lt(other)
    }
    #[inline(always)]
    fn eq(self, other: Self) -> Self {
        self.simd_eq(other)
    }
    #[inline(always)]
    fn when(mask: Self, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        mask.select(yes(), no())
    }
    #[inline(always)]
    fn when_costly(mask: Self, yes: impl FnOnce() -> Self, no: impl FnOnce() -> Self) -> Self {
        match mask.to_bitmask() {
            0b11 => yes(),
            0b00 => no(),
            _ => mask.select(yes(), no()),
        }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let [a, b] = self.to_array();
        f64x2::new([f(a), f(b)])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn same(a: f64, b: f64) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    proptest! {
        /// Every lane operation is its scalar operation, bit for bit (NaN as NaN).
        #[test]
        fn lanes_agree_with_scalars_bit_for_bit(
            a in prop::num::f64::ANY, b in prop::num::f64::ANY,
            c in prop::num::f64::NORMAL | prop::num::f64::ZERO, d in prop::num::f64::NORMAL | prop::num::f64::ZERO,
        ) {
            let (x, y) = (Pair::from_axes([a, c]), Pair::from_axes([b, d]));
            let check = |v: Pair, s: [f64; 2]| v.to_axes().iter().zip(s).all(|(l, s)| same(*l, s));
            prop_assert!(check(x + y, [a + b, c + d]));
            prop_assert!(check(x - y, [a - b, c - d]));
            prop_assert!(check(x * y, [a * b, c * d]));
            prop_assert!(check(x / y, [a / b, c / d]));
            prop_assert!(check(-x, [-a, -c]));
            prop_assert!(check(Lanes::sqrt(x), [a.sqrt(), c.sqrt()]));
            prop_assert!(check(Lanes::abs(x), [a.abs(), c.abs()]));
            prop_assert!(check(Lanes::copysign(x, y), [a.copysign(b), c.copysign(d)]));
            let sel = |m: Pair| Pair::when(m, || x, || y);
            let pick = |m: bool, p: f64, q: f64| if m { p } else { q };
            prop_assert!(check(sel(x.ge(y)), [pick(a >= b, a, b), pick(c >= d, c, d)]));
            prop_assert!(check(sel(x.gt(y)), [pick(a > b, a, b), pick(c > d, c, d)]));
            prop_assert!(check(sel(x.le(y)), [pick(a <= b, a, b), pick(c <= d, c, d)]));
            prop_assert!(check(sel(x.lt(y)), [pick(a < b, a, b), pick(c < d, c, d)]));
            #[allow(clippy::float_cmp)]
            let eq = [pick(a == b, a, b), pick(c == d, c, d)];
            prop_assert!(check(sel(x.eq(y)), eq));
            let costly = |m: Pair| Pair::when_costly(m, || x, || y);
            prop_assert!(check(costly(x.ge(y)), [pick(a >= b, a, b), pick(c >= d, c, d)]));
            prop_assert!(check(costly(x.lt(y)), [pick(a < b, a, b), pick(c < d, c, d)]));
            // max, min and clamp on numbers (NaN and a ±0 tie are the operands' business).
            if !(a.is_nan() || b.is_nan() || a == b) {
                prop_assert!(same(Lanes::max(x, y).to_axes()[0], a.max(b)));
                prop_assert!(same(Lanes::min(x, y).to_axes()[0], a.min(b)));
            }
            if c != d {
                prop_assert!(same(Lanes::max(x, y).to_axes()[1], c.max(d)));
                prop_assert!(same(Lanes::min(x, y).to_axes()[1], c.min(d)));
            }
            let (lo, hi) = (Pair::splat(-1.0), Pair::splat(1.0));
            if !a.is_nan() {
                prop_assert!(same(Lanes::clamp(x, lo, hi).to_axes()[0], a.clamp(-1.0, 1.0)));
            }
        }
    }
}
