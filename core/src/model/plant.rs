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
use crate::model::nozzle::Geometry;
use crate::model::orifice::Orifice;
use crate::model::servovalve::Servovalve;
use crate::model::supply::{self, Demand, SupplyState};
use crate::model::torques::{TorqueProfiles, TorqueSet};
use crate::params::{MomentArm, Params, Supply as SupplyParams};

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
    /// Flexseal.
    pub flexseal: Flexseal,
    /// Piston and chambers.
    pub actuator: Actuator,
    /// Metering orifices.
    pub orifice: Orifice,
    /// Servovalve.
    pub servovalve: Servovalve,
    /// External torques.
    pub torques: TorqueProfiles,
    /// Supply parameters.
    pub supply: SupplyParams,
    /// Number of axes integrated (1: tilt only, for characterization; 2: both).
    pub active_axes: usize,
    /// The nozzle's structural mode, when modelled.
    pub bend: Option<Bend>,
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
        Self {
            inertia: n.inertia,
            inv_inertia: 1.0 / n.inertia,
            arm: match n.moment_arm {
                MomentArm::Constant => Arm::Constant(n.arm_length),
                MomentArm::Geometric => Arm::Geometric(geometry),
            },
            ke: p.compliance.ke(),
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
            let p = self.actuator.pr + (ps - self.actuator.pr) / 2.0;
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
        if self.torques.active() { self.torques.at(motor_time0 + t) } else { TorqueSet::default() }
    }

    /// Evaluate `dx = f(t, x, u)` and return what the supply does at this state.
    #[inline]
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
        if self.bend.is_some() {
            self.derivatives_of::<true>(t, x, u, supply_state, torques, dx)
        } else {
            self.derivatives_of::<false>(t, x, u, supply_state, torques, dx)
        }
    }

    /// [`Plant::derivatives`] compiled for the structural mode on (`BEND`) or off: off, it is
    /// the thesis' plant and touches none of the mode's states.
    #[inline]
    #[allow(clippy::too_many_arguments)] // time, state, input, supply, torques, output
    pub fn derivatives_of<const BEND: bool>(
        &self,
        t: f64,
        x: &State,
        u: &PlantInput,
        supply_state: &SupplyState,
        torques: &TorqueSet,
        dx: &mut State,
    ) -> SupplyReading {
        let pr = self.actuator.pr;
        let mut demands = [Demand::default(); 2];
        for (i, d) in demands.iter_mut().enumerate().take(self.active_axes) {
            let s = &x[i * AXIS_STATES..(i + 1) * AXIS_STATES];
            let xs = s[XSV];
            d.opening = self.orifice.k(xs) * xs.abs();
            d.downstream = if xs >= 0.0 { s[P1] } else { s[P2] };
        }
        let (ps, flows) = supply::pressures_and_flows(supply_state, &self.supply, &demands, t, pr, self.orifice.delta);
        let mut reading = SupplyReading { pressure: ps, flow: [0.0; 2] };
        let (core, bend) = dx.split_at_mut(CORE_STATES);
        for i in 0..self.active_axes {
            let b = i * AXIS_STATES;
            let s: &[f64; AXIS_STATES] = x[b..b + AXIS_STATES].try_into().unwrap_or(&[0.0; AXIS_STATES]);
            let d: &mut [f64] = &mut core[b..b + AXIS_STATES];
            let kx = demands[i].opening.copysign(s[XSV]);
            let edge = flows.map(|q| q[i]);
            let phi = [x[bend_index(i)], x[bend_index(i) + 1]];
            let d_phi: &mut [f64] = &mut bend[2 * i..2 * i + 2];
            reading.flow[i] = self.axis::<BEND>(
                i,
                s,
                kx,
                edge,
                (u.currents[i], u.commanded_deg[i]),
                u.torque_motors[i],
                ps[i],
                torques,
                d,
                (phi, d_phi),
            );
        }
        for v in core.iter_mut().skip(self.active_axes * AXIS_STATES) {
            *v = 0.0;
        }
        if BEND {
            for v in bend.iter_mut().skip(self.active_axes * 2) {
                *v = 0.0;
            }
        }
        reading
    }

    /// One axis' derivatives; returns the supply-side flow it draws.
    #[inline]
    #[allow(clippy::too_many_arguments)] // the axis equations' inputs, named as in the thesis
    fn axis<const BEND: bool>(
        &self,
        i: usize,
        s: &[f64; AXIS_STATES],
        kx: f64,
        supply_edge: Option<f64>,
        (ic, commanded): (f64, f64),
        ntm: f64,
        ps: f64,
        torques: &TorqueSet,
        d: &mut [f64],
        ([phi, phi_rate], d_phi): ([f64; 2], &mut [f64]),
    ) -> f64 {
        let [theta, rate, th, xp, v, p1, p2, qa, xs] = *s;
        // Nozzle (Eq 2.1) with the actuator torque through the compliance (Eq 2.10).
        let l = self.arm(theta);
        let spring = self.ke * (xp - l * theta);
        let external = torques.on_axis(i, theta) + self.flexseal.torque(theta, rate, th, commanded);
        d[THETA] = rate;
        match &self.bend {
            Some(b) if BEND => {
                // The attachment turns under the actuator, the flexseal and the exit cone's
                // reaction; the cone follows through its spring: Jm·(θ'' + φ'') = −Tb.
                let tb = b.km * phi + b.cm * phi_rate;
                let acc = (l * spring - external + tb) * b.inv_jr;
                d[RATE] = acc;
                d_phi[0] = phi_rate;
                d_phi[1] = -tb * b.inv_jm - acc;
            }
            _ => d[RATE] = (l * spring - external) * self.inv_inertia,
        }
        d[TH] = self.flexseal.dahl_rate(th, rate);
        // Piston (Eq 2.15) on its stops.
        let force = self.actuator.force(p1, p2, spring, v);
        (d[XP], d[XPDOT]) = self.actuator.motion(xp, v, force);
        // Orifices (Eq 2.28) and chambers (Eqs 2.16-2.17).
        // The supply edge's flow may already be known from the supply solve.
        let pr = self.actuator.pr;
        let (q1, q2) = match supply_edge {
            Some(q) if xs >= 0.0 => (q, self.orifice.flow(kx, p2, pr)),
            Some(q) => (self.orifice.flow(kx, p1, pr), -q),
            None => self.orifice.chamber_flows_kx(kx, ps, pr, p1, p2),
        };
        (d[P1], d[P2]) = self.actuator.pressure_rates(xp, v, p1, p2, q1, q2);
        // Servovalve (Eqs 2.35-2.37).
        (d[QA], d[XSV]) = self.servovalve.derivatives(qa, xs, ic, ntm);
        if xs >= 0.0 { q1 } else { -q2 }
    }

    /// Enforce the hard limits after a step: spool and jet-flow limits, inelastic stroke
    /// stops, chambers at or above the reservoir pressure.
    #[inline]
    pub fn project(&self, x: &mut State) {
        let sv = &self.servovalve;
        let hs = self.actuator.half_stroke;
        let pr = self.actuator.pr;
        for i in 0..self.active_axes {
            let s = &mut x[i * AXIS_STATES..(i + 1) * AXIS_STATES];
            s[QA] = s[QA].clamp(-sv.qs1, sv.qs1);
            s[XSV] = s[XSV].clamp(-sv.xsl, sv.xsl);
            if s[XP] > hs {
                s[XP] = hs;
                s[XPDOT] = s[XPDOT].min(0.0);
            } else if s[XP] < -hs {
                s[XP] = -hs;
                s[XPDOT] = s[XPDOT].max(0.0);
            }
            s[P1] = s[P1].max(pr);
            s[P2] = s[P2].max(pr);
        }
    }

    /// Supply pressure at rest for a supply state (no flow drawn), psi.
    #[must_use]
    pub fn rest_supply(&self, supply_state: &SupplyState) -> [f64; 2] {
        supply::pressures(
            supply_state,
            &self.supply,
            &[Demand::default(); 2],
            0.0,
            self.actuator.pr,
            self.orifice.delta,
        )
    }

    /// Largest nozzle angle the stroke allows, deg: the stroke stop seen through the moment arm.
    #[must_use]
    pub fn gimbal_limit_deg(&self) -> f64 {
        (self.actuator.half_stroke / self.arm(0.0)).to_degrees()
    }

    /// Natural frequency of the nozzle assembly by Eq 3.30, Hz:
    /// `fn = (1/2π)·sqrt((L²/(1/K2 + 1/Ke) + Ks)/J)`, Ks per radian.
    #[must_use]
    pub fn nozzle_frequency_eq_3_30(&self) -> f64 {
        let l = self.arm(0.0);
        let k2 = self.actuator.oil_stiffness();
        ((l * l / (1.0 / k2 + 1.0 / self.ke) + self.flexseal.ks) / self.inertia).sqrt() / std::f64::consts::TAU
    }
}
