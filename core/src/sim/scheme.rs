//! Integration schemes: how the engine advances the plant over a step, and how it holds the
//! controller's current across it (docs/accuracy.md, "Schemes").
//!
//! At the thesis' 50 µs the error against a much finer step is first order and comes from the
//! current held over each step, not from RK4's truncation: a held current lags the loop by
//! half a step. A first-order hold extrapolates the last two currents across the step
//! instead (`i(τ) = i_n + (i_n − i_{n−1})·(τ − t_n)/h`, within the current limit), which
//! removes that lag to first order and lets a larger step keep the same accuracy. In open
//! loop the current is the command, known ahead, so the hold runs to the next step's command
//! instead (`i_{n+1}` for `i_n − i_{n−1}`). A
//! sampled-data controller (the feedback-linearized one, [`ControllerKind::holds_its_output`])
//! keeps its own zero-order hold under either: its DAC holds, so that is its true current.
//!
//! [`ControllerKind::holds_its_output`]: crate::kinds::ControllerKind::holds_its_output

use std::fmt;

/// An integration scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// Classical fourth-order Runge-Kutta, the current held over the step: the engine of
    /// the thesis' 50 µs, bit for bit.
    Rk4,
    /// RK4 with the current on a first-order hold: the default (at 200 µs), chosen by the
    /// study of docs/accuracy.md (within the bar on every shipped scenario and controller,
    /// four times fewer steps).
    #[default]
    Rk4Foh,
    /// Heun's second-order method (two evaluations a step), the current held.
    Heun,
    /// Heun's method with the current on a first-order hold.
    HeunFoh,
}

impl Scheme {
    /// Every scheme, in the order the study lists them.
    pub const ALL: [Scheme; 4] = [Scheme::Rk4, Scheme::Rk4Foh, Scheme::Heun, Scheme::HeunFoh];

    /// The name scenario files and the command line use.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Scheme::Rk4 => "rk4",
            Scheme::Rk4Foh => "rk4-foh",
            Scheme::Heun => "heun",
            Scheme::HeunFoh => "heun-foh",
        }
    }

    /// The scheme of a name.
    #[must_use]
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Whether the current is extrapolated across the step.
    #[must_use]
    pub fn first_order_hold(self) -> bool {
        matches!(self, Scheme::Rk4Foh | Scheme::HeunFoh)
    }

    /// Whether the supply's drooped solve starts from the last step's pressures. The
    /// held-current schemes are the thesis' engine and keep its cold start, to reproduce its
    /// results bit for bit; the first-order-hold schemes start warm: the same root to the
    /// solve's 1e-9 psi (angles within 1e-12° on every shipped scenario and controller), in
    /// about half the iterations.
    #[must_use]
    pub fn warm_starts_the_supply(self) -> bool {
        self.first_order_hold()
    }

    /// Right-hand-side evaluations per step.
    #[must_use]
    pub fn evaluations(self) -> u32 {
        match self {
            Scheme::Rk4 | Scheme::Rk4Foh => 4,
            Scheme::Heun | Scheme::HeunFoh => 2,
        }
    }
}

impl fmt::Display for Scheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for s in Scheme::ALL {
            assert_eq!(Scheme::from_name(s.name()), Some(s));
        }
        assert_eq!(Scheme::from_name("euler"), None);
        assert_eq!(Scheme::default(), Scheme::Rk4Foh);
    }
}
