//! The two-axis plant: state layout and the right-hand side of the nonlinear model.
//!
//! Each actuator axis (tilt, rock) carries nine states, the thesis' eighth-order hydraulics
//! plus the Dahl friction torque (model decisions, "Plant, one axis"):
//!
//! | index | state | unit |
//! |---|---|---|
//! | 0 | θ, nozzle angle | rad |
//! | 1 | θ', nozzle rate | rad/s |
//! | 2 | Th, Dahl friction torque | in·lbf |
//! | 3 | Xp, piston position | in |
//! | 4 | Xp', piston velocity | in/s |
//! | 5 | P1, chamber 1 pressure | psi |
//! | 6 | P2, chamber 2 pressure | psi |
//! | 7 | Qa, first-stage jet flow | cis |
//! | 8 | xsv, spool position | in |
//!
//! The axes couple through the shared supply and the external torques. The supply pressure is
//! algebraic and solved inside every evaluation ([`crate::model::supply`]).

use crate::model::actuator::Actuator;
use crate::model::flexseal::Flexseal;
use crate::model::lanes::{Lanes, Pair};
use crate::model::nozzle::Geometry;
use crate::model::orifice::Orifice;
use crate::model::orifice::ssqrt_with;
use crate::model::servovalve::Servovalve;
use crate::model::supply::{self, Demand, Routing, SupplyState};
use crate::model::torques::{Cursor, TorqueProfiles, TorqueSet};
use crate::params::{MomentArm, Params, Supply as SupplyParams};

/// How the plant sees the servovalve currents within a step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum CurrentHold {
    /// The step's current throughout.
    #[default]
    Zero,
    /// The step's current plus `rate`·(τ − `from`), within ±`limit` mA.
    First {
        /// Slope, mA/s, from the last two steps' currents.
        rate: [f64; 2],
        /// The step's start, s.
        from: f64,
        /// The current limit, mA.
        limit: f64,
    },
}

/// States per axis (the thesis' nine).
pub const AXIS_STATES: usize = 9;
/// The thesis' states of both axes (tilt then rock): what is integrated when the structural
/// mode is off.
pub const CORE_STATES: usize = 2 * AXIS_STATES;
/// States of the whole plant: the core, then the structural mode's `φ, φ'` of tilt and of
/// rock (zero, and not integrated, when the mode is off).
pub const STATES: usize = CORE_STATES + 4;
/// The plant state vector.
pub type State = [f64; STATES];

/// Index of θ within an axis.
pub const THETA: usize = 0;
/// Index of θ'.
pub const RATE: usize = 1;
/// Index of the Dahl torque Th.
pub const TH: usize = 2;
/// Index of Xp.
pub const XP: usize = 3;
/// Index of Xp'.
pub const XPDOT: usize = 4;
/// Index of P1.
pub const P1: usize = 5;
/// Index of P2.
pub const P2: usize = 6;
/// Index of Qa.
pub const QA: usize = 7;
/// Index of xsv.
pub const XSV: usize = 8;
/// Index in the whole state of axis `axis`'s exit-cone bending angle φ relative to the
/// attachment (its rate φ' follows it); zero with the structural mode off.
#[must_use]
pub const fn bend_index(axis: usize) -> usize {
    CORE_STATES + 2 * axis
}

/// State names for alarms, in index order.
pub const STATE_NAMES: [&str; AXIS_STATES] = [
    "nozzle angle θ",
    "nozzle rate θ'",
    "Dahl torque Th",
    "piston position Xp",
    "piston velocity Xp'",
    "chamber pressure P1",
    "chamber pressure P2",
    "first-stage flow Qa",
    "spool position xsv",
];

/// The axis and the name of state `k` of the whole state, for alarms.
#[must_use]
pub fn state_name(k: usize) -> (&'static str, &'static str) {
    if k < CORE_STATES {
        (AXIS_NAMES[k / AXIS_STATES], STATE_NAMES[k % AXIS_STATES])
    } else {
        let b = k - CORE_STATES;
        (AXIS_NAMES[(b / 2).min(1)], ["bending angle φ", "bending rate φ'"][b % 2])
    }
}

/// Axis names in state order.
pub const AXIS_NAMES: [&str; 2] = ["tilt", "rock"];

/// What the engine feeds the plant over one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantInput {
    /// Servovalve currents, mA.
    pub currents: [f64; 2],
    /// Working torque motors per servovalve.
    pub torque_motors: [f64; 2],
    /// Motor action time at t = 0, s.
    pub motor_time0: f64,
    /// Peak of the commanded tilt/rock deflection, deg (the variable-damping flexseal's
    /// regime); 0 without angle commands.
    pub commanded_deg: [f64; 2],
    /// How `currents` extend across the step.
    pub hold: CurrentHold,
}

/// Lanes of the state: an axis' nine states (tilt in lane 0, rock in lane 1 of a pair),
/// then the structural mode's `φ, φ'`.
pub const LANE_STATES: usize = AXIS_STATES + 2;
/// Lane of φ in a [`LaneState`].
pub const BEND_ANGLE: usize = AXIS_STATES;
/// Lane of φ' in a [`LaneState`].
pub const BEND_RATE: usize = AXIS_STATES + 1;
/// The plant state as lanes of `T` (a scalar holds tilt's).
pub type LaneState<T> = [T; LANE_STATES];

/// Where lane `k` of a [`LaneState`] stands in the state: its tilt and its rock index.
#[inline(always)]
#[must_use]
pub const fn lane_indices(k: usize) -> [usize; 2] {
    if k < AXIS_STATES {
        [k, AXIS_STATES + k]
    } else {
        [bend_index(0) + k - AXIS_STATES, bend_index(1) + k - AXIS_STATES]
    }
}

/// The state as lanes.
#[inline(always)]
#[must_use]
pub fn to_lanes<T: Lanes>(x: &State) -> LaneState<T> {
    std::array::from_fn(|k| {
        let [tilt, rock] = lane_indices(k);
        T::from_axes([x[tilt], x[rock]])
    })
}

/// Write the first `n` lanes back into the state (a scalar writes tilt's only).
#[inline(always)]
pub fn from_lanes<T: Lanes>(xl: &LaneState<T>, n: usize, x: &mut State) {
    for (k, v) in xl.iter().enumerate().take(n) {
        let (at, [tilt, rock]) = (lane_indices(k), v.to_axes());
        x[at[0]] = tilt;
        if T::WIDTH == 2 {
            x[at[1]] = rock;
        }
    }
}

/// Algebraic outputs of an evaluation: what the supply is doing.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SupplyReading {
    /// Supply pressure seen by tilt and rock, psi.
    pub pressure: [f64; 2],
    /// Supply flow drawn by tilt and rock, cis.
    pub flow: [f64; 2],
}

/// How the moment arm is computed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Arm {
    /// Fixed L, in.
    Constant(f64),
    /// L(θ) from the attach points.
    Geometric(Geometry),
}

/// The model's constants, converted once from a parameter set to the radian state.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// Nozzle inertia J, in·lbf·s².
    pub inertia: f64,
    /// 1/J (precomputed).
    inv_inertia: f64,
    /// Moment arm.
    pub arm: Arm,
    /// Combined compliance Ke, lbf/in.
    pub ke: f64,
    /// The parts: flexseal, piston and chambers, metering orifices, servovalve.
    pub parts: Parts<f64>,
    /// External torques.
    pub torques: TorqueProfiles,
    /// Supply parameters.
    pub supply: SupplyParams,
    /// Number of axes integrated (1: tilt only, for characterization; 2: both).
    pub active_axes: usize,
    /// The nozzle's structural mode, when modelled.
    pub bend: Option<Bend>,
    /// The parts' constants in both lanes, for the evaluation of both axes at once.
    pair: Parts<Pair>,
}

/// The parts' constants at one lane width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parts<T> {
    /// Piston and chambers.
    pub actuator: Actuator<T>,
    /// Metering orifices.
    pub orifice: Orifice<T>,
    /// Servovalve.
    pub servovalve: Servovalve<T>,
    /// Flexseal.
    pub flexseal: Flexseal<T>,
}

/// A lane width the plant evaluates at, and where its constants are kept for it.
pub trait Width: Lanes {
    /// The plant's parts at this width.
    fn parts(plant: &Plant) -> &Parts<Self>;
}

impl Width for f64 {
    #[inline(always)]
    fn parts(plant: &Plant) -> &Parts<f64> {
        &plant.parts
    }
}

impl Width for Pair {
    #[inline(always)]
    fn parts(plant: &Plant) -> &Parts<Pair> {
        &plant.pair
    }
}

impl Parts<f64> {
    /// The same constants in every lane of `L`.
    #[must_use]
    pub fn lanes<L: Lanes>(&self) -> Parts<L> {
        Parts {
            actuator: self.actuator.lanes(),
            orifice: self.orifice.lanes(),
            servovalve: self.servovalve.lanes(),
            flexseal: self.flexseal.lanes(),
        }
    }
}

/// The structural mode's constants (see [`crate::params::Structure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bend {
    /// Modal stiffness `Km = Jm·ω²`, in·lbf/rad.
    pub km: f64,
    /// Modal damping `Cm = 2·ζ·ω·Jm`, in·lbf·s/rad.
    pub cm: f64,
    /// `1/Jm`.
    pub inv_jm: f64,
    /// `1/(J − Jm)`: the part the actuator turns.
    pub inv_jr: f64,
}

impl Bend {
    /// From the parameters, if the mode is on.
    #[must_use]
    pub fn new(p: &Params) -> Option<Self> {
        let s = &p.structure;
        s.enabled.then(|| {
            let w = std::f64::consts::TAU * s.frequency;
            let jm = s.modal_inertia;
            Self {
                km: jm * w * w,
                cm: 2.0 * s.damping * w * jm,
                inv_jm: 1.0 / jm,
                inv_jr: 1.0 / (p.nozzle.inertia - jm),
            }
        })
    }
}

const DEG: f64 = 180.0 / std::f64::consts::PI;

impl Plant {
    /// Constants from a validated parameter set.
    #[must_use]
    pub fn new(p: &Params) -> Self {
        let n = &p.nozzle;
        let geometry = Geometry { arx: n.arx, ary: n.ary, atx: n.atx, aty: n.aty };
        let f = &p.flexseal;
        let pi = &p.piston;
        let fl = &p.fluid;
        let sv = &p.servovalve;
        let parts = Parts {
            flexseal: Flexseal {
                model: f.model,
                ks: f.spring_rate * DEG,
                sigma_deg: f.dahl_sigma,
                tc: f.dahl_max_torque,
                bv1: f.bv1,
                bv2: f.bv2,
                bv3: f.bv3,
                tcf: f.coulomb_torque,
                switch: f.damping_switch / DEG,
                tcf_band_dps: f.coulomb_rate_band,
            },
            actuator: Actuator {
                ap: pi.area,
                inv_mp: 1.0 / pi.mass,
                bfa: pi.viscous_damping,
                fca: pi.coulomb_friction,
                fca_band: pi.coulomb_velocity_band,
                half_stroke: pi.total_stroke / 2.0,
                half_length: pi.line_volume_factor * pi.total_stroke / 2.0,
                beta: fl.air_entrainment * fl.bulk_modulus,
                cem: fl.external_leakage,
                cim: fl.internal_leakage,
                pr: fl.reservoir_pressure,
            },
            orifice: Orifice::new(
                fl.orifice_coefficient,
                fl.area_gradient,
                fl.line_loss,
                fl.valve_loss_ratio,
                sv.spool_limit,
                fl.orifice_band,
            ),
            servovalve: Servovalve::new(
                sv.time_constant,
                sv.drive_area,
                sv.feedback_gain,
                sv.first_stage_gain,
                sv.flow_limit,
                sv.flow_threshold,
                sv.pressure_coefficient,
                sv.spool_limit,
            ),
        };
        Self {
            inertia: n.inertia,
            inv_inertia: 1.0 / n.inertia,
            arm: match n.moment_arm {
                MomentArm::Constant => Arm::Constant(n.arm_length),
                MomentArm::Geometric => Arm::Geometric(geometry),
            },
            ke: p.compliance.ke(),
            parts,
            pair: parts.lanes(),
            torques: TorqueProfiles::new(&p.torques),
            supply: p.supply.clone(),
            active_axes: 2,
            bend: Bend::new(p),
        }
    }

    /// Moment arm at angle `theta`, in.
    #[inline]
    #[must_use]
    pub fn arm(&self, theta: f64) -> f64 {
        match self.arm {
            Arm::Constant(l) => l,
            Arm::Geometric(g) => g.arm(theta),
        }
    }

    /// Rest state (model decisions, "Initial state"): everything zero, `P1 = P2 = Ps/2`.
    #[must_use]
    pub fn rest_state(&self, supply: &[f64; 2]) -> State {
        let mut x = [0.0; STATES];
        for (i, ps) in supply.iter().enumerate() {
            let p = self.parts.actuator.pr + (ps - self.parts.actuator.pr) / 2.0;
            x[i * AXIS_STATES + P1] = p;
            x[i * AXIS_STATES + P2] = p;
        }
        x
    }

    /// A state at angles `theta` (rad) with the piston where the compliance is unloaded
    /// (`Xp = L·θ`), at rest otherwise.
    #[must_use]
    pub fn state_at_angles(&self, supply: &[f64; 2], theta: [f64; 2]) -> State {
        let mut x = self.rest_state(supply);
        for (i, th) in theta.iter().enumerate() {
            x[i * AXIS_STATES + THETA] = *th;
            x[i * AXIS_STATES + XP] = self.arm(*th) * th;
        }
        x
    }

    /// Torques at time `t` of the run.
    #[inline]
    #[must_use]
    pub fn torques_at(&self, t: f64, motor_time0: f64) -> TorqueSet {
        self.torques_from(t, motor_time0, &mut Cursor::default())
    }

    /// [`Plant::torques_at`], the profiles' tables searched from `cursor`.
    #[inline(always)]
    #[must_use]
    pub fn torques_from(&self, t: f64, motor_time0: f64, cursor: &mut Cursor) -> TorqueSet {
        if self.torques.active() { self.torques.at_from(motor_time0 + t, cursor) } else { TorqueSet::default() }
    }

    /// Evaluate `dx = f(t, x, u)` and return what the supply does at this state.
    ///
    /// `torques` are the external torques at `t` ([`Plant::torques_at`]); the engine
    /// evaluates them once per stage time and reuses them, since they depend on time alone.
    #[allow(clippy::too_many_arguments)] // time, state, input, supply, torques, output
    pub fn derivatives(
        &self,
        t: f64,
        x: &State,
        u: &PlantInput,
        supply_state: &SupplyState,
        torques: &TorqueSet,
        dx: &mut State,
    ) -> SupplyReading {
        let routing = self.routing(supply_state);
        match (self.active_axes, self.bend.is_some()) {
            (1, false) => self.derivatives_of::<f64, false>(t, x, u, &routing, torques, dx),
            (1, true) => self.derivatives_of::<f64, true>(t, x, u, &routing, torques, dx),
            (_, false) => self.derivatives_of::<Pair, false>(t, x, u, &routing, torques, dx),
            (_, true) => self.derivatives_of::<Pair, true>(t, x, u, &routing, torques, dx),
        }
    }

    /// The supply's routing for a supply state (what [`Plant::derivatives_of`] takes; the
    /// engine settles it once per step).
    #[inline]
    #[must_use]
    pub fn routing(&self, supply_state: &SupplyState) -> Routing {
        Routing::new(supply_state, &self.supply, self.parts.actuator.pr, self.parts.orifice.delta)
    }

    /// [`Plant::derivatives`] compiled for one axis (`T = f64`, tilt only) or both side by
    /// side (`T = Pair`, tilt in lane 0 and rock in lane 1), and for the structural mode on
    /// (`BEND`) or off: off, it is the thesis' plant and touches none of the mode's states.
    /// The widths give the same results bit for bit ([`crate::model::lanes`]).
    #[inline]
    #[allow(clippy::too_many_arguments)] // time, state, input, supply, torques, output
    pub fn derivatives_of<T: Width, const BEND: bool>(
        &self,
        t: f64,
        x: &State,
        u: &PlantInput,
        routing: &Routing,
        torques: &TorqueSet,
        dx: &mut State,
    ) -> SupplyReading {
        let (reading, d) = self.lane_derivatives::<T, BEND>(t, &to_lanes(x), u, routing, torques);
        let n = if BEND { LANE_STATES } else { AXIS_STATES };
        for (k, v) in d.iter().enumerate().take(n) {
            let ([tilt_at, rock_at], [tilt, rock]) = (lane_indices(k), v.to_axes());
            // One lane: tilt's, rock's set to zero, so a tilt-only run leaves rock at rest.
            (dx[tilt_at], dx[rock_at]) = (tilt, rock);
        }
        reading
    }

    /// The right-hand side on the state as lanes ([`LaneState`]): what the engine's
    /// integration runs on, so that a step gathers and scatters the state once, not at each
    /// of its evaluations. With `BEND` off the mode's lanes are neither read nor written.
    #[inline(always)]
    pub fn lane_derivatives<T: Width, const BEND: bool>(
        &self,
        t: f64,
        x: &LaneState<T>,
        u: &PlantInput,
        routing: &Routing,
        torques: &TorqueSet,
    ) -> (SupplyReading, LaneState<T>) {
        let (c, zero, parts) = (T::splat, T::splat(0.0), T::parts(self));
        let [theta, rate, th, xp, v, p1, p2, qa, xs, phi, phi_rate] = *x;
        // The supply (Eqs 2.29-2.34) first: what the open metering edges ask of it.
        let forward = xs.ge(zero);
        let opening = parts.orifice.k(xs) * xs.abs();
        let downstream = T::when(forward, || p1, || p2);
        let [o, d] = [opening.to_axes(), downstream.to_axes()];
        let demands = [0, 1].map(|i| Demand { opening: o[i], downstream: d[i] });
        let q_line = routing.line_pressure().map_or([0.0; 2], |p0| {
            let o = &parts.orifice;
            (opening * ssqrt_with(c(2.0) * (c(p0) - downstream), o.delta, o.sqrt_delta)).to_axes()
        });
        let (pressure, flows) = routing.resolve(&demands, q_line, t);
        let ps = T::from_axes(pressure);

        // Nozzle (Eq 2.1) with the actuator torque through the compliance (Eq 2.10).
        let l = match self.arm {
            Arm::Constant(l) => c(l),
            Arm::Geometric(g) => theta.map(|th| g.arm(th)),
        };
        let spring = c(self.ke) * (xp - l * theta);
        let on_axes = c(torques.rate_per_rad) * theta + c(torques.bias) + T::from_axes(torques.pulse);
        let external = on_axes + parts.flexseal.torque(theta, rate, th, T::from_axes(u.commanded_deg));
        let mut bend = [zero; 2];
        let d_rate = match &self.bend {
            Some(b) if BEND => {
                // The attachment turns under the actuator, the flexseal and the exit cone's
                // reaction; the cone follows through its spring: Jm·(θ'' + φ'') = −Tb.
                let tb = c(b.km) * phi + c(b.cm) * phi_rate;
                let acc = (l * spring - external + tb) * c(b.inv_jr);
                bend = [phi_rate, -tb * c(b.inv_jm) - acc];
                acc
            }
            _ => (l * spring - external) * c(self.inv_inertia),
        };
        let d_th = parts.flexseal.dahl_rate(th, rate);
        // Piston (Eq 2.15) on its stops.
        let force = parts.actuator.force(p1, p2, spring, v);
        let (d_xp, d_v) = parts.actuator.motion(xp, v, force);
        // Orifices (Eq 2.28) and chambers (Eqs 2.16-2.17). The supply edge's flow is known
        // from the supply solve below the knee.
        let pr = parts.actuator.pr;
        let kx = opening.copysign(xs);
        let (q1, q2) = match flows {
            Some(q) => {
                let q = T::from_axes(q);
                let other = parts.orifice.flow(kx, T::when(forward, || p2, || p1), pr);
                (T::when(forward, || q, || other), T::when(forward, || other, || -q))
            }
            None => parts.orifice.chamber_flows_kx(kx, ps, pr, p1, p2),
        };
        let (d_p1, d_p2) = parts.actuator.pressure_rates(xp, v, p1, p2, q1, q2);
        // Servovalve (Eqs 2.35-2.37).
        let ic = match u.hold {
            CurrentHold::Zero => T::from_axes(u.currents),
            CurrentHold::First { rate, from, limit } => {
                (T::from_axes(u.currents) + T::from_axes(rate) * c(t - from)).clamp(c(-limit), c(limit))
            }
        };
        let (d_qa, d_xs) = parts.servovalve.derivatives(qa, xs, ic, T::from_axes(u.torque_motors));
        let dx = [rate, d_rate, d_th, d_xp, d_v, d_p1, d_p2, d_qa, d_xs, bend[0], bend[1]];
        let flow = T::when(forward, || q1, || -q2);
        (SupplyReading { pressure, flow: flow.to_axes() }, dx)
    }

    /// Enforce the hard limits after a step, on the state as lanes: spool and jet-flow
    /// limits, inelastic stroke stops, chambers at or above the reservoir pressure. Each lane
    /// gets what `f64::clamp`, `f64::min` and `f64::max` give its scalar, NaN included.
    #[inline(always)]
    pub fn project<T: Width>(&self, x: &mut LaneState<T>) {
        let (parts, zero) = (T::parts(self), T::splat(0.0));
        let (sv, hs, pr) = (&parts.servovalve, parts.actuator.half_stroke, parts.actuator.pr);
        x[QA] = x[QA].clamp(-sv.qs1, sv.qs1);
        x[XSV] = x[XSV].clamp(-sv.xsl, sv.xsl);
        let (xp, v) = (x[XP], x[XPDOT]);
        let (above, below) = (xp.gt(hs), xp.lt(-hs));
        x[XP] = T::when(above, || hs, || T::when(below, || -hs, || xp));
        x[XPDOT] = T::when(above, || v.min(zero), || T::when(below, || v.max(zero), || v));
        x[P1] = x[P1].max(pr);
        x[P2] = x[P2].max(pr);
    }

    /// Supply pressure at rest for a supply state (no flow drawn), psi.
    #[must_use]
    pub fn rest_supply(&self, supply_state: &SupplyState) -> [f64; 2] {
        supply::pressures(
            supply_state,
            &self.supply,
            &[Demand::default(); 2],
            0.0,
            self.parts.actuator.pr,
            self.parts.orifice.delta,
        )
    }

    /// Largest nozzle angle the stroke allows, deg: the stroke stop seen through the moment arm.
    #[must_use]
    pub fn gimbal_limit_deg(&self) -> f64 {
        (self.parts.actuator.half_stroke / self.arm(0.0)).to_degrees()
    }

    /// Natural frequency of the nozzle assembly by Eq 3.30, Hz:
    /// `fn = (1/2π)·sqrt((L²/(1/K2 + 1/Ke) + Ks)/J)`, Ks per radian.
    #[must_use]
    pub fn nozzle_frequency_eq_3_30(&self) -> f64 {
        let l = self.arm(0.0);
        let k2 = self.parts.actuator.oil_stiffness();
        ((l * l / (1.0 / k2 + 1.0 / self.ke) + self.parts.flexseal.ks) / self.inertia).sqrt() / std::f64::consts::TAU
    }
}
