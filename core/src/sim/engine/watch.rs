//! The watch: the run's figures, the alarm limits and the physical bounds, checked on every
//! step's state.

use super::{ANGLE_BOUND_FACTOR, DEG, Halt, PRESSURE_BOUND_FACTOR, RATE_BOUND_DPS, RunStats, Sensing};
use crate::control::sensing::Transducer;
use crate::model::axes::Axis;
use crate::model::lanes::{Lanes, Pair};
use crate::model::plant::{
    AXIS_NAMES, AXIS_STATES, P1, P2, Plant, RATE, STATE_NAMES, STATES, State, SupplyReading, THETA, XP, XSV,
};
use crate::params::Params;
use crate::sim::alarms::{AlarmKind, Alarms};

/// The states of an axis watched against a physical bound every step.
const BOUNDED: [usize; 4] = [THETA, RATE, P1, P2];

/// What the watch keeps: the latched alarms, the alarm conditions of the last step, the
/// physical bounds and the run's figures.
#[derive(Debug, Clone)]
pub(super) struct Watch {
    pub(super) alarms: Alarms,
    /// The alarm conditions at the last step, 16 bits per axis (see [`Watch::limits`]).
    conditions: u32,
    /// The largest |value| of each of [`BOUNDED`] (per axis).
    bounds: [f64; 4],
    pub(super) stats: RunStats,
}

/// What the alarm limits are checked on at a step.
pub(super) struct Looked<'a> {
    pub(super) x: &'a State,
    /// The commanded tilt/rock angles, deg.
    pub(super) command: [f64; 2],
    pub(super) reading: &'a SupplyReading,
    pub(super) sensing: &'a Sensing,
    /// A loop is closed (open loop has no position error).
    pub(super) closed_loop: bool,
}

impl Watch {
    pub(super) fn new(params: &Params, plant: &Plant) -> Self {
        let s = &params.supply;
        let highest = s.hpu.pressure.max(s.ghu.pressure).max(s.accumulator.pressure);
        let p = PRESSURE_BOUND_FACTOR * highest;
        let bounds = [ANGLE_BOUND_FACTOR * plant.gimbal_limit_deg() / DEG, RATE_BOUND_DPS / DEG, p, p];
        Self { alarms: Alarms::default(), conditions: 0, bounds, stats: RunStats::default() }
    }

    /// Back to t = 0: no alarm, no condition, fresh figures.
    pub(super) fn reset(&mut self) {
        self.alarms.clear();
        self.conditions = 0;
        self.stats = RunStats::default();
    }

    /// The run's figures with the state `x` and the supply reading `r` of a step.
    #[inline(always)]
    pub(super) fn update_stats(&mut self, plant: &Plant, x: &State, r: &SupplyReading) {
        let s = &mut self.stats;
        for i in 0..plant.active_axes {
            let b = i * AXIS_STATES;
            s.peak_rate_dps = s.peak_rate_dps.max(x[b + RATE].abs() * DEG);
            s.peak_dp_psi = s.peak_dp_psi.max((x[b + P1] - x[b + P2]).abs());
            s.min_supply_psi = s.min_supply_psi.min(r.pressure[i]);
        }
        s.steps += 1;
    }

    /// Check every alarm limit at `t` (every step); returns the alarms raised. The limits are
    /// evaluated each step; the latched list is only touched when a condition changes.
    #[inline(always)]
    pub(super) fn limits(&mut self, t: f64, params: &Params, plant: &Plant, at: &Looked<'_>) -> Vec<AlarmKind> {
        let (xsl, stroke) = (params.servovalve.spool_limit, plant.parts.actuator.half_stroke);
        let low = params.supply.alarm_pressure;
        let mut position_errors = [None; 2];
        let mut conditions = 0u32;
        for i in 0..plant.active_axes {
            let b = i * AXIS_STATES;
            let x = at.x;
            let axis = [Axis::Tilt, Axis::Rock][i];
            let error = if at.closed_loop { at.command[i] - x[b + THETA] * DEG } else { 0.0 };
            if self.alarms.position_error(axis, error, t) {
                position_errors[i] = Some(AlarmKind::PositionError(axis));
            }
            let mut bits = u32::from(x[b + XSV].abs() >= xsl * (1.0 - 1e-9))
                | u32::from(x[b + XP].abs() >= stroke * (1.0 - 1e-9)) << 1
                | u32::from(at.reading.pressure[i] < low) << 2;
            // Healthy triplexes (the usual case) have no channel disagreeing.
            let sensing = at.sensing;
            if !(sensing.sensors.position[i].is_healthy() && sensing.sensors.pressure[i].is_healthy()) {
                bits |= sensing.votes[i].iter().enumerate().fold(0, |acc, (k, v)| {
                    acc | v.disagreeing.iter().enumerate().fold(0, |a, (c, d)| a | u32::from(*d) << (3 + 3 * k + c))
                });
            }
            conditions |= bits << (16 * i);
        }
        if position_errors != [None; 2] || conditions != self.conditions {
            self.raise(t, position_errors, conditions)
        } else {
            Vec::new()
        }
    }

    /// [`Watch::limits`] when something changed: the position errors raised, and the alarms
    /// whose condition bits (`conditions` against the last) changed set or cleared.
    #[cold]
    fn raise(&mut self, t: f64, position_errors: [Option<AlarmKind>; 2], conditions: u32) -> Vec<AlarmKind> {
        let mut raised: Vec<AlarmKind> = position_errors.into_iter().flatten().collect();
        if conditions != self.conditions {
            let changed = conditions ^ self.conditions;
            self.conditions = conditions;
            for i in 0..2 {
                let axis = [Axis::Tilt, Axis::Rock][i];
                let mut kinds =
                    vec![AlarmKind::SpoolAtStop(axis), AlarmKind::StrokeAtStop(axis), AlarmKind::SupplyLow(axis)];
                for kind in [Transducer::Position, Transducer::Pressure] {
                    kinds.extend((0..3u8).map(|c| AlarmKind::TransducerDisagree(axis, kind, c)));
                }
                for (bit, kind) in kinds.into_iter().enumerate() {
                    let mask = 1u32 << (16 * i + bit);
                    if changed & mask != 0 && self.alarms.set(kind, conditions & mask != 0, t) {
                        raised.push(kind);
                    }
                }
            }
        }
        raised
    }

    /// The one test for the usual case: every state of `next` finite and in bounds (`v·0` is
    /// NaN only for NaN and ±∞).
    #[inline(always)]
    pub(super) fn finite_and_bounded(&self, next: &State) -> bool {
        let mut nan = Pair::splat(0.0);
        for i in (0..STATES).step_by(2) {
            nan += Pair::new([next[i], next[i + 1]]) * Pair::splat(0.0);
        }
        let mut outside = Pair::splat(0.0).gt(Pair::splat(1.0));
        for (k, bound) in BOUNDED.into_iter().zip(self.bounds) {
            outside |= Pair::new([next[k], next[AXIS_STATES + k]]).abs().gt(Pair::splat(bound));
        }
        !(nan.is_nan().any() || outside.any())
    }

    /// The first state of `next` beyond its physical bound on an integrated axis, as a halt.
    pub(super) fn out_of_bounds(&self, t: f64, plant: &Plant, next: &State) -> Option<Halt> {
        for axis in 0..plant.active_axes {
            for (k, bound) in BOUNDED.into_iter().zip(self.bounds) {
                let v = next[axis * AXIS_STATES + k];
                if v.abs() > bound {
                    return Some(Halt::OutOfBounds {
                        t,
                        axis: AXIS_NAMES[axis],
                        state: STATE_NAMES[k],
                        value: v,
                        bound,
                    });
                }
            }
        }
        None
    }
}
