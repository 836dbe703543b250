//! Feedback-linearized pole placement (Chapter 4), with a reduced-order observer.
//!
//! With the servovalve taken as fast (Eq 4.8, a lead before it compensating its lag), the
//! load pressure's rate is the control: `dPL/dt = G(P1, P2, Xp') + (E1·F1 + E2·F2)·x`
//! (Eq 4.7) is linear in the spool position `x`, so any wanted `v = dPL/dt` is reached by
//! `x = (v − G)/(E1·F1 + E2·F2)`. Between `PL` and the nozzle the model is linear:
//! eliminating the piston from `J·θ'' = L·Ke·(Xp − Lθ) − Ko·θ` and
//! `Mp·Xp'' = Ap·PL − Ke·(Xp − Lθ) − Bfa·Xp'` gives
//! `θ⁗ = a0·θ + a1·θ' + a2·θ'' + a3·θ''' + b·PL` with `Ko = Ks + Kfdg` (Eq 3.1), so
//! `θ⁽⁵⁾ = a0·θ' + a1·θ'' + a2·θ''' + a3·θ⁗ + b·v`, and `v` places all five poles (10 Hz pair
//! at ζ 0.707, 100, 200, 500 Hz, Sec 4.5). Bfa is kept (the thesis drops it; our plant has it).
//!
//! `θ` and `PL` are measured; `w = [θ', θ'', θ''']` comes from a reduced-order observer
//! `V = w − E·θ` with poles at 200, 250 and 300 Hz (Eqs 4.18-4.22), discretized exactly
//! (zero-order hold) at the engine step; `θ⁗` follows from the model (Eq 4.23) and `Xp`,
//! `Xp'` from Eqs 4.28-4.29 for the linearization's volumes and velocity term. `P1`, `P2` are
//! taken as measured and `Ps` as constant (Secs 4.2-4.3).
//!
//! Large steps leave a small error because `Kfdg` models the Dahl friction as a stiffness
//! that is right only for small motions (Sec 4.6). Our option `lcu.flp_adaptive` adapts the
//! stiffness the model uses, as Sec 4.6 suggests, instead of hand-tuning `Kfdg`: whenever the
//! nozzle rests (estimated rate under 1 deg/s) away from zero (|θ| > 0.5°) with nothing at a
//! limit, the static torque balance `L·Ap·PL = Ko·θ` gives the stiffness the plant really
//! shows at that angle, and `Ko` follows it with time constant `lcu.flp_adaptation_time`;
//! the model coefficients and the observer are rebuilt as it moves. With the model's
//! equilibrium consistent, the observer sees no phantom acceleration and the error vanishes.

use nalgebra::{DMatrix, Matrix3, Vector3};

use crate::analysis::linear::Tf;
use crate::analysis::linear::discrete::Discrete;
use crate::control::controller::{ControlInput, Controller, ControllerKind};
use crate::model::orifice::ssqrt;
use crate::model::plant::Plant;
use crate::params::Params;

const DEG: f64 = 180.0 / std::f64::consts::PI;
const TAU: f64 = std::f64::consts::TAU;

/// Closed-loop poles of the pole placement, (Hz, ζ) pairs or real poles (Sec 4.5).
pub const PLACEMENT_POLE_PAIR: (f64, f64) = (10.0, 0.707);
/// The three real closed-loop poles, Hz.
pub const PLACEMENT_REAL_POLES: [f64; 3] = [100.0, 200.0, 500.0];
/// Observer poles, Hz (Sec 4.5).
pub const OBSERVER_POLES: [f64; 3] = [200.0, 250.0, 300.0];
/// Adaptation runs only while the estimated nozzle rate is below this, rad/s (1 deg/s).
pub const ADAPT_BELOW_RATE: f64 = 1.0 / DEG;
/// …and the angle beyond this, rad (0.5°): near zero the torque balance says nothing.
pub const ADAPT_ABOVE_ANGLE: f64 = 0.5 / DEG;
/// Lead before the servovalve: zero, pole, rad/s (Sec 4.4).
pub const SERVOVALVE_LEAD: (f64, f64) = (500.0, 5000.0);

/// Monic polynomial with the given roots (descending powers).
fn poly_from_roots(roots: &[nalgebra::Complex<f64>]) -> Vec<f64> {
    let mut p = vec![nalgebra::Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![nalgebra::Complex::new(0.0, 0.0); p.len() + 1];
        for (i, c) in p.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * r;
        }
        p = next;
    }
    p.iter().map(|c| c.re).collect()
}

/// The design: model coefficients, placement and observer gains.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// `θ⁗ = a[0]·θ + a[1]·θ' + a[2]·θ'' + a[3]·θ''' + b·PL` (θ in rad, PL in psi).
    pub a: [f64; 4],
    /// `b`, rad/s⁴ per psi.
    pub b: f64,
    /// Desired characteristic polynomial, ascending: `s⁵ + Σ d[k]·s^k`.
    pub d: Vec<f64>,
    /// Observer gain E.
    pub e: [f64; 3],
    /// `Ko + L²·Ke`, in·lbf/rad, and `J`, `L·Ke`, for Eqs 4.28-4.29.
    pub stiffness: f64,
    /// Nozzle inertia J.
    pub inertia: f64,
    /// `L·Ke`.
    pub lke: f64,
    /// The flexseal stiffness in the model `Ko`, in·lbf/rad.
    pub ko: f64,
    /// `L·Ap`, in³: load pressure to torque.
    pub lap: f64,
}

impl Design {
    /// The design for a parameter set: `Ko = Ks + Kfdg`.
    #[must_use]
    pub fn new(p: &Params) -> Self {
        Self::with_stiffness(p, (p.flexseal.spring_rate + p.lcu.kfdg) * DEG)
    }

    /// The design with the flexseal stiffness `ko` (in·lbf/rad) in the model.
    #[must_use]
    pub fn with_stiffness(p: &Params, ko: f64) -> Self {
        let plant = Plant::new(p);
        let (j, l, ke) = (plant.inertia, plant.arm(0.0), plant.ke);
        let (mp, bfa, ap) = (1.0 / plant.actuator.inv_mp, plant.actuator.bfa, plant.actuator.ap);
        let k = ko + l * l * ke;
        let a = [-ke * ko / (mp * j), -bfa * k / (mp * j), -(ke / mp + k / j), -bfa / mp];
        let b = l * ke * ap / (mp * j);
        let (f, z) = PLACEMENT_POLE_PAIR;
        let wn = TAU * f;
        let wd = wn * (1.0 - z * z).sqrt();
        let mut roots = vec![nalgebra::Complex::new(-z * wn, wd), nalgebra::Complex::new(-z * wn, -wd)];
        roots.extend(PLACEMENT_REAL_POLES.iter().map(|f| nalgebra::Complex::new(-TAU * f, 0.0)));
        let mut desc = poly_from_roots(&roots);
        desc.remove(0);
        let d: Vec<f64> = desc.into_iter().rev().collect();
        // Observer: det(sI − (A_w − E·C_w)) = s³ + (e1 − a3)s² + (e2 − a2 − e1·a3)s
        //           + (e3 − a1 − e1·a2 − e2·a3), matched to the wanted poles.
        let obs = poly_from_roots(&OBSERVER_POLES.map(|f| nalgebra::Complex::new(-TAU * f, 0.0)));
        let (d2, d1, d0) = (obs[1], obs[2], obs[3]);
        let e1 = d2 + a[3];
        let e2 = d1 + a[2] + e1 * a[3];
        let e3 = d0 + a[1] + e1 * a[2] + e2 * a[3];
        Self { a, b, d, e: [e1, e2, e3], stiffness: k, inertia: j, lke: l * ke, ko, lap: l * ap }
    }

    /// The observer discretized exactly (zero-order hold) at step `dt`:
    /// `exp([[F, G], [0, 0]]·dt)` gives `Z[k+1] = Ad·Z[k] + Bd·[θ, PL]`.
    #[must_use]
    pub fn discrete_observer(&self, dt: f64) -> (Matrix3<f64>, nalgebra::Matrix3x2<f64>) {
        let (f, g) = self.observer();
        let mut m = DMatrix::zeros(5, 5);
        m.view_mut((0, 0), (3, 3)).copy_from(&f);
        m.view_mut((0, 3), (3, 2)).copy_from(&g);
        let e = (m * dt).exp();
        (e.fixed_view::<3, 3>(0, 0).into_owned(), e.fixed_view::<3, 2>(0, 3).into_owned())
    }

    /// Observer matrices: `Z' = F·Z + G·[θ, PL]`.
    #[must_use]
    pub fn observer(&self) -> (Matrix3<f64>, nalgebra::Matrix3x2<f64>) {
        let [a0, a1, a2, a3] = self.a;
        let aw = Matrix3::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, a1, a2, a3);
        let e = Vector3::from(self.e);
        let f = aw - e * nalgebra::RowVector3::new(1.0, 0.0, 0.0);
        let g_theta = f * e + Vector3::new(0.0, 0.0, a0);
        let g = nalgebra::Matrix3x2::from_columns(&[g_theta, Vector3::new(0.0, 0.0, self.b)]);
        (f, g)
    }
}

/// Per-axis controller state.
#[derive(Debug, Clone)]
struct AxisState {
    design: Design,
    ad: Matrix3<f64>,
    bd: nalgebra::Matrix3x2<f64>,
    z: Vector3<f64>,
    lead: Discrete,
    last_spool: f64,
    /// Adapted stiffness estimate, in·lbf/rad.
    ko: f64,
}

/// The feedback-linearized pole placement controller of both actuators.
#[derive(Debug, Clone)]
pub struct FeedbackLinearized {
    params: Params,
    axes: [AxisState; 2],
    dt: f64,
    adaptive: bool,
    plant: Plant,
    valve_gain: f64,
    limit: f64,
    supply: f64,
}

impl FeedbackLinearized {
    /// For a parameter set at engine step `dt`.
    #[must_use]
    pub fn new(p: &Params, dt: f64) -> Self {
        let design = Design::new(p);
        let (ad, bd) = design.discrete_observer(dt);
        let plant = Plant::new(p);
        let (_, _, valve_gain) = plant.servovalve.linear_characteristics(f64::from(p.servovalve.torque_motors));
        let supply = plant.rest_supply(&crate::model::supply::SupplyState::new(p.supply.kind))[0];
        let lead =
            Discrete::tustin(&Tf::lead1(SERVOVALVE_LEAD.0, SERVOVALVE_LEAD.1), dt, Some(SERVOVALVE_LEAD.1 / TAU));
        let ko = design.ko;
        let axis = AxisState { design, ad, bd, z: Vector3::zeros(), lead, last_spool: 0.0, ko };
        Self {
            params: p.clone(),
            axes: [axis.clone(), axis],
            dt,
            adaptive: p.lcu.flp_adaptive,
            plant,
            valve_gain,
            limit: p.lcu.current_limit,
            supply,
        }
    }

    /// The design in use on axis `i`.
    #[must_use]
    pub fn design(&self, i: usize) -> &Design {
        &self.axes[i].design
    }

    /// Adapt axis `i`'s model stiffness toward what the plant shows at rest (see module docs).
    fn adapt(&mut self, i: usize, theta: f64, pl: f64) {
        let target = self.axes[i].design.lap * pl / theta;
        let ks = self.params.flexseal.spring_rate * DEG;
        let target = target.clamp(0.5 * ks, ks + 4.0 * self.params.lcu.kfdg.max(self.params.flexseal.dahl_sigma) * DEG);
        let a = (self.dt / self.params.lcu.flp_adaptation_time).min(1.0);
        let ax = &mut self.axes[i];
        ax.ko += a * (target - ax.ko);
        if (ax.ko - ax.design.ko).abs() > 0.01 * ax.design.ko {
            ax.design = Design::with_stiffness(&self.params, ax.ko);
            (ax.ad, ax.bd) = ax.design.discrete_observer(self.dt);
        }
    }

    fn axis(&mut self, i: usize, u: &ControlInput) -> f64 {
        let d = &self.axes[i].design;
        let theta = u.angle[i] / DEG;
        let pl = u.pressure[i];
        let r = u.angle_command[i] / DEG;
        let w = self.axes[i].z + Vector3::from(d.e) * theta;
        let x4 = d.a[0] * theta + d.a[1] * w[0] + d.a[2] * w[1] + d.a[3] * w[2] + d.b * pl;
        let states = [theta - r, w[0], w[1], w[2], x4];
        // Pole placement on the flat output: θ⁽⁵⁾ = −Σ d_k·state_k.
        let acc: f64 = states.iter().zip(&d.d).map(|(s, dk)| s * dk).sum();
        let v = (-acc - (d.a[0] * w[0] + d.a[1] * w[1] + d.a[2] * w[2] + d.a[3] * x4)) / d.b;
        // Feedback linearization (Eq 4.7): solve for the spool.
        let act = &self.plant.actuator;
        let xp = (d.inertia * w[1] + d.stiffness * theta) / d.lke; // Eq 4.28
        let xpdot = (d.inertia * w[2] + d.stiffness * w[0]) / d.lke; // Eq 4.29
        let [p1, p2] = u.chambers[i];
        let v1 = (act.ap * (act.half_length + xp)).max(0.05 * act.ap * act.half_length);
        let v2 = (act.ap * (act.half_length - xp)).max(0.05 * act.ap * act.half_length);
        let (e1, e2) = (act.beta / v1, act.beta / v2);
        let leak = act.cim * (p1 - p2);
        let g = -e1 * (act.cem * (p1 - act.pr) + leak + act.ap * xpdot)
            + e2 * (act.cem * (p2 - act.pr) - leak - act.ap * xpdot);
        let o = &self.plant.orifice;
        let k = o.k(self.axes[i].last_spool);
        let (ps, pr) = (self.supply, act.pr);
        let need = v - g;
        let gain = if need >= 0.0 {
            e1 * k * ssqrt(2.0 * (ps - p1), o.delta) + e2 * k * ssqrt(2.0 * (p2 - pr), o.delta)
        } else {
            e1 * k * ssqrt(2.0 * (p1 - pr), o.delta) + e2 * k * ssqrt(2.0 * (ps - p2), o.delta)
        };
        let xsl = self.plant.servovalve.xsl;
        let wanted = if gain > 1e-9 { need / gain } else { 0.0 };
        let spool = wanted.clamp(-xsl, xsl);
        self.axes[i].last_spool = spool;
        // Eq 4.8 and the lead before the servovalve.
        let current = self.axes[i].lead.step(spool / self.valve_gain);
        let saturated = wanted.abs() > xsl || current.abs() >= self.limit;
        // The observer advances to the next step.
        let ax = &mut self.axes[i];
        ax.z = ax.ad * ax.z + ax.bd * nalgebra::Vector2::new(theta, pl);
        if self.adaptive && !saturated && w[0].abs() < ADAPT_BELOW_RATE && theta.abs() > ADAPT_ABOVE_ANGLE {
            self.adapt(i, theta, pl);
        }
        current
    }
}

impl Controller for FeedbackLinearized {
    fn kind(&self) -> ControllerKind {
        ControllerKind::FeedbackLinearized
    }

    fn update(&mut self, u: &ControlInput) -> [f64; 2] {
        [self.axis(0, u), self.axis(1, u)]
    }

    fn init(&mut self, u: &ControlInput) {
        // At rest at the present angle: w = 0, so Z = −E·θ; the lead settles at its input.
        for (i, a) in self.axes.iter_mut().enumerate() {
            a.z = -Vector3::from(a.design.e) * (u.angle[i] / DEG);
            a.lead.settle(0.0);
        }
    }

    fn reset(&mut self) {
        let design = Design::new(&self.params);
        let (ad, bd) = design.discrete_observer(self.dt);
        for a in &mut self.axes {
            a.z = Vector3::zeros();
            a.lead.reset();
            a.last_spool = 0.0;
            a.ko = design.ko;
            a.design = design.clone();
            (a.ad, a.bd) = (ad, bd);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn observer_poles_are_200_250_300_hz() {
        let p = Params::embedded("flight").expect("flight");
        let (f, _) = Design::new(&p).observer();
        let mut poles: Vec<f64> = f.complex_eigenvalues().iter().map(|z| -z.re / TAU).collect();
        poles.sort_by(f64::total_cmp);
        for (got, want) in poles.iter().zip(OBSERVER_POLES) {
            assert!((got - want).abs() < 0.01 * want, "{poles:?}");
        }
    }

    #[test]
    fn placement_gives_the_thesis_poles_on_the_model() {
        // Closed loop on the flat output: s⁵ + Σ d_k s^k; its roots must be the placed poles.
        let p = Params::embedded("flight").expect("flight");
        let d = Design::new(&p);
        let n = d.d.len();
        let mut companion = DMatrix::zeros(n, n);
        for i in 0..n - 1 {
            companion[(i, i + 1)] = 1.0;
        }
        for k in 0..n {
            companion[(n - 1, k)] = -d.d[k];
        }
        let mut mags: Vec<f64> = companion.complex_eigenvalues().iter().map(|z| z.norm() / TAU).collect();
        mags.sort_by(f64::total_cmp);
        let want = [10.0, 10.0, 100.0, 200.0, 500.0];
        for (g, w) in mags.iter().zip(want) {
            assert!((g - w).abs() < 1e-3 * w, "{mags:?}");
        }
    }
}
