//! The integrator: the external torques at the stages' times, the supply's routing, and one
//! RK4 or Heun step of the plant on the state as lanes.

use crate::model::lanes::Pair;
use crate::model::plant::{
    AXIS_STATES, CORE_STATES, LANE_STATES, LaneState, Plant, PlantInput, STATES, State, SupplyReading, Width,
    from_lanes, to_lanes,
};
use crate::model::supply::{Routing, SupplyState};
use crate::model::torques::{Cursor, TorqueSet};
use crate::sim::scheme::Scheme;

/// What the integrator keeps from step to step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Integrator {
    pub(super) scheme: Scheme,
    /// Scratch for the next state (a step builds it here, then the engine copies it into the
    /// state; not part of what a snapshot means).
    pub(super) next: State,
    /// The torques at the end of the last step (its number), the next step's start.
    torque_cache: Option<(u64, TorqueSet)>,
    /// Where the torque tables' segments were found last (a search hint).
    torque_cursor: Cursor,
    /// What the supply did at the last step's start: logged with its sample, watched by the
    /// alarms, and the next supply solve's warm start.
    pub(super) last_reading: SupplyReading,
}

impl Integrator {
    pub(super) fn new(scheme: Scheme, reading: SupplyReading) -> Self {
        Self {
            scheme,
            next: [0.0; STATES],
            torque_cache: None,
            torque_cursor: Cursor::default(),
            last_reading: reading,
        }
    }

    /// The torques' time moved (a motor-time event, a reset): the cached end-of-step torques
    /// no longer hold.
    pub(super) fn forget_torques(&mut self) {
        self.torque_cache = None;
    }

    /// One step of length `h` from `x` at `t` (step number `n`) into [`Integrator::next`];
    /// returns the supply at `t`.
    #[inline(always)]
    pub(super) fn step(
        &mut self,
        plant: &Plant,
        input: &PlantInput,
        supply: &SupplyState,
        x: &State,
        (n, t, h): (u64, f64, f64),
    ) -> SupplyReading {
        // External torques depend on time alone: evaluate them at t, t + h/2 and t + h, and
        // carry the last into the next step.
        let tq0 = match self.torque_cache {
            Some((m, tq)) if m == n => tq,
            _ => plant.torques_from(t, input.motor_time0, &mut self.torque_cursor),
        };
        let four_stage = self.scheme.evaluations() == 4;
        let tq_half = if four_stage {
            plant.torques_from(t + 0.5 * h, input.motor_time0, &mut self.torque_cursor)
        } else {
            TorqueSet::default()
        };
        let tq1 = plant.torques_from(t + h, input.motor_time0, &mut self.torque_cursor);
        self.torque_cache = Some((n + 1, tq1));
        // The structural mode's states are integrated only when it is modelled: off, the step
        // is the thesis' 18 states, operation for operation. Direct calls, not a function
        // pointer: each is inlined into the step (a pointer costs about 250 instructions).
        let mut routing = plant.routing(supply);
        if self.scheme.warm_starts_the_supply() {
            routing = routing.starting_from(self.last_reading.pressure);
        }
        let (supply, tq) = (&routing, [&tq0, &tq_half, &tq1]);
        let (th, k) = ((t, h), &mut self.next);
        match (four_stage, plant.active_axes, plant.bend.is_some()) {
            (true, 1, false) => rk4::<f64, false>(plant, input, supply, th, x, tq, k),
            (true, 1, true) => rk4::<f64, true>(plant, input, supply, th, x, tq, k),
            (true, _, false) => rk4::<Pair, false>(plant, input, supply, th, x, tq, k),
            (true, _, true) => rk4::<Pair, true>(plant, input, supply, th, x, tq, k),
            (false, 1, false) => heun::<f64, false>(plant, input, supply, th, x, tq, k),
            (false, 1, true) => heun::<f64, true>(plant, input, supply, th, x, tq, k),
            (false, _, false) => heun::<Pair, false>(plant, input, supply, th, x, tq, k),
            (false, _, true) => heun::<Pair, true>(plant, input, supply, th, x, tq, k),
        }
    }
}

/// An integration stage's lanes `x + a·k` over the first `n` lanes (the others: x's).
#[inline(always)]
fn stage<T: Width>(x: &LaneState<T>, a: f64, k: &LaneState<T>, n: usize) -> LaneState<T> {
    let a = T::splat(a);
    std::array::from_fn(|i| if i < n { x[i] + a * k[i] } else { x[i] })
}

/// The step's lanes `xs` onto the hard limits ([`Plant::project`]) and into `next`, the
/// states no lane holds (rock's with one lane, the mode's when it is off) taken from `x`.
#[inline(always)]
fn finish<T: Width, const BEND: bool>(plant: &Plant, x: &State, mut xs: LaneState<T>, next: &mut State) {
    plant.project(&mut xs);
    if T::WIDTH == 1 || BEND {
        *next = *x;
    } else {
        next[CORE_STATES..].copy_from_slice(&x[CORE_STATES..]);
    }
    from_lanes(&xs, if BEND { LANE_STATES } else { AXIS_STATES }, next);
}

/// One RK4 step from `x` into `next`, on the state as lanes (gathered and scattered once),
/// with one axis or both (`T`) and the structural mode on or off (`BEND`: off, the thesis'
/// 18 states only, operation for operation); returns what the supply does at the step's
/// start.
#[inline(always)]
fn rk4<T: Width, const BEND: bool>(
    plant: &Plant,
    input: &PlantInput,
    supply: &Routing,
    (t, h): (f64, f64),
    x: &State,
    [tq0, tq_half, tq1]: [&TorqueSet; 3],
    next: &mut State,
) -> SupplyReading {
    let n = if BEND { LANE_STATES } else { AXIS_STATES };
    let x0: LaneState<T> = to_lanes(x);
    let (reading, k1) = plant.lane_derivatives::<T, BEND>(t, &x0, input, supply, tq0);
    let (_, k2) = plant.lane_derivatives::<T, BEND>(t + 0.5 * h, &stage(&x0, 0.5 * h, &k1, n), input, supply, tq_half);
    let (_, k3) = plant.lane_derivatives::<T, BEND>(t + 0.5 * h, &stage(&x0, 0.5 * h, &k2, n), input, supply, tq_half);
    let (_, k4) = plant.lane_derivatives::<T, BEND>(t + h, &stage(&x0, h, &k3, n), input, supply, tq1);
    let (sixth, two) = (T::splat(h / 6.0), T::splat(2.0));
    let xs =
        std::array::from_fn(|i| if i < n { x0[i] + sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]) } else { x0[i] });
    finish::<T, BEND>(plant, x, xs, next);
    reading
}

/// One step of Heun's method (explicit trapezoid): the same arguments as [`rk4`], of which
/// it uses the torques at t and t + h.
#[inline(always)]
fn heun<T: Width, const BEND: bool>(
    plant: &Plant,
    input: &PlantInput,
    supply: &Routing,
    (t, h): (f64, f64),
    x: &State,
    [tq0, _, tq1]: [&TorqueSet; 3],
    next: &mut State,
) -> SupplyReading {
    let n = if BEND { LANE_STATES } else { AXIS_STATES };
    let x0: LaneState<T> = to_lanes(x);
    let (reading, k1) = plant.lane_derivatives::<T, BEND>(t, &x0, input, supply, tq0);
    let (_, k2) = plant.lane_derivatives::<T, BEND>(t + h, &stage(&x0, h, &k1, n), input, supply, tq1);
    let half = T::splat(0.5 * h);
    let xs = std::array::from_fn(|i| if i < n { x0[i] + half * (k1[i] + k2[i]) } else { x0[i] });
    finish::<T, BEND>(plant, x, xs, next);
    reading
}
