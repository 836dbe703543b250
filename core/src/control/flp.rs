//! Feedback-linearized state feedback with the servovalve in the model and a disturbance
//! observer (Chapter 4, redesigned).
//!
//! The thesis' design (Secs 4.4-4.5) treats the servovalve as fast and places a pressure loop
//! near 800 Hz behind it; behind a 52 Hz valve that loop limit-cycles between the current
//! limits, and with only the linear flexseal in its model the observer mistakes every other
//! torque (Dahl friction at large angles, aero, flow separation) for motion. This design keeps
//! the thesis' idea — invert the nonlinearity that the control enters through, Eq 4.7, and
//! place the poles of what is left — and changes what the thesis left open:
//!
//! - **Feedback linearization of the flow gain.** `dPL/dt` is linear in the spool with the
//!   coefficient `E1·F1 + E2·F2` (Eq 4.7), which varies with the chamber pressures, the
//!   piston's position and the spool's direction. The controller divides its current by that
//!   coefficient over its value at rest, so that the plant from the controller's linear
//!   command to the flow is the rest linearization at every operating point.
//! - **The servovalve in the model** (the route Sec 4.4 calls "slow"): the design model is the
//!   thesis' own 7-state linearization (Eqs 3.20-3.26: PL, Xp', Xp, θ', θ, Qa, xsv) with the
//!   servovalve's two states, so the gains never ask the valve for more than it can give.
//! - **A disturbance observer.** An eighth state, the external torque on the nozzle (a random
//!   walk), is estimated with the rest by a steady-state Kalman filter from the measured θ and
//!   PL. The feedback drives the state to the equilibrium that holds the command against the
//!   estimated torque, so a constant torque leaves no error, whatever the stiffness error in
//!   the model: no hand-tuned Kfdg, no adaptation.
//! - **Discrete, at a fixed sample time** (`flp.sample_time`, 200 µs): the gains are
//!   designed for the sampled plant (zero-order hold) by discrete LQR, and the controller
//!   samples at the same instants whatever the engine's step, so its trajectory does not
//!   depend on the step.
//!
//! The weights (`flp.*`, docs/assumptions.md) put the dominant closed-loop pair near the
//! thesis' 10 Hz ζ 0.7.

use nalgebra::{DMatrix, SMatrix, SVector};

use crate::control::controller::{ControlInput, Controller};
use crate::kinds::ControllerKind;
use crate::linear::StateSpace;
use crate::linear::thesis::{rest_supply_pressure, thesis_model};
use crate::model::orifice::ssqrt;
use crate::model::plant::Plant;
use crate::params::Params;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Observer states: the seven of the linear model in the thesis' order (Eq 3.20: PL, Xp',
/// Xp, θ', θ, Qa, xsv) and the external torque.
const N: usize = 8;
/// Plant states the feedback acts on.
const NP: usize = 7;
const PL: usize = 0;
const XP: usize = 2;
const THETA: usize = 4;
const QA: usize = 5;
const SPOOL: usize = 6;
const TORQUE: usize = 7;

/// Typical size of each state (psi, in/s, in, rad/s, rad, cis, in, in·lbf): the design works
/// in these units so that the Riccati iterations see numbers near one.
const SCALE: [f64; N] = [1000.0, 1.0, 0.1, 0.1, 0.01, 0.1, 0.01, 1e5];

type Vn = SVector<f64, N>;
type Mn = SMatrix<f64, N, N>;

/// The design of one axis: the sampled model, the gains and the equilibria.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    /// Sample time, s.
    pub ts: f64,
    /// Sampled model: `x[k+1] = Φ·x[k] + Γ·u[k]` (u in mA of the linear command).
    pub phi: Mn,
    /// Input column Γ.
    pub gamma: Vn,
    /// State feedback on the seven plant states (the torque row is zero), mA per unit.
    pub k: Vn,
    /// Measurement update gain of the Kalman filter, columns for θ (rad) and PL (psi).
    pub m: SMatrix<f64, N, 2>,
    /// Equilibrium per radian of command: states and current.
    pub x_per_angle: Vn,
    /// …and per in·lbf of external torque.
    pub x_per_torque: Vn,
    /// Equilibrium current per radian of command, mA.
    pub u_per_angle: f64,
    /// …and per in·lbf of external torque.
    pub u_per_torque: f64,
    /// The continuous design model (7 plant states, input mA, outputs θ deg and PL psi).
    pub model: StateSpace,
}

/// Solve the discrete Riccati equation of the LQR by iteration; returns the gain `K` with
/// `u = −K·x`. The iteration is monotone and converges for a stabilizable pair.
fn lqr(phi: &DMatrix<f64>, gamma: &DMatrix<f64>, q: &DMatrix<f64>, r: f64) -> DMatrix<f64> {
    let mut p = q.clone();
    let mut k = DMatrix::zeros(1, phi.nrows());
    for _ in 0..200_000 {
        let pg = &p * gamma;
        let s = r + (gamma.transpose() * &pg)[(0, 0)];
        k = (pg.transpose() * phi) / s;
        let next = q + phi.transpose() * &p * (phi - gamma * &k);
        let change = relative_change(&p, &next);
        p = next;
        if change < 1e-12 {
            break;
        }
    }
    k
}

/// The largest change between two symmetric positive matrices, each entry measured against
/// the geometric mean of its diagonal entries (so that small states count as much as large).
fn relative_change(old: &DMatrix<f64>, new: &DMatrix<f64>) -> f64 {
    let n = new.nrows();
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let size = (new[(i, i)] * new[(j, j)]).abs().sqrt().max(f64::MIN_POSITIVE);
            worst = worst.max((new[(i, j)] - old[(i, j)]).abs() / size);
        }
    }
    worst
}

/// The steady-state Kalman (measurement update) gain for `x[k+1] = Φx + w`, `y = Cx + v`.
fn kalman(phi: &DMatrix<f64>, c: &DMatrix<f64>, qn: &DMatrix<f64>, rn: &DMatrix<f64>) -> DMatrix<f64> {
    let mut p = qn.clone();
    let mut m = DMatrix::zeros(phi.nrows(), c.nrows());
    for _ in 0..200_000 {
        let s = c * &p * c.transpose() + rn;
        m = &p * c.transpose() * s.try_inverse().expect("innovation covariance is positive definite");
        let posterior = &p - &m * c * &p;
        let next = phi * &posterior * phi.transpose() + qn;
        let change = relative_change(&p, &next);
        p = next;
        if change < 1e-12 {
            break;
        }
    }
    m
}

impl Design {
    /// The design for a parameter set.
    ///
    /// # Panics
    /// Never for a validated parameter set (the equilibrium system is regular).
    #[must_use]
    pub fn new(p: &Params) -> Self {
        let (lcu, flp) = (&p.lcu, &p.flp);
        let ps = rest_supply_pressure(p, p.supply.kind);
        let model = thesis_model(p, lcu.kfdg, ps);
        let plant = Plant::new(p);
        let ts = flp.sample_time;
        let t = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&SCALE));
        let t_inv = t.clone().try_inverse().expect("scales are positive");
        // Augmented continuous model, in scaled units: the torque acts on θ'' as d/J.
        let mut a = DMatrix::zeros(N, N);
        a.view_mut((0, 0), (NP, NP)).copy_from(&model.a);
        a[(3, TORQUE)] = 1.0 / plant.inertia;
        let mut b = DMatrix::zeros(N, 1);
        b.view_mut((0, 0), (NP, 1)).copy_from(&model.b);
        let (az, bz) = (&t_inv * &a * &t, &t_inv * &b);
        // Zero-order hold: exp([[A, B], [0, 0]]·ts).
        let mut aug = DMatrix::zeros(N + 1, N + 1);
        aug.view_mut((0, 0), (N, N)).copy_from(&az);
        aug.view_mut((0, N), (N, 1)).copy_from(&bz);
        let e = (aug * ts).exp();
        let phi_z = e.view((0, 0), (N, N)).into_owned();
        let gamma_z = e.view((0, N), (N, 1)).into_owned();

        // LQR on the plant states: angle error, angle rate and current (Bryson's rule).
        let mut q = DMatrix::zeros(NP, NP);
        q[(THETA, THETA)] = (SCALE[THETA] * DEG / flp.angle_weight).powi(2);
        q[(3, 3)] = (SCALE[3] * DEG / flp.rate_weight).powi(2);
        let r = (1.0 / flp.current_weight).powi(2);
        let kp = lqr(&phi_z.view((0, 0), (NP, NP)).into_owned(), &gamma_z.view((0, 0), (NP, 1)).into_owned(), &q, r);
        let mut k = Vn::zeros();
        for i in 0..NP {
            k[i] = kp[(0, i)] / SCALE[i];
        }

        // Kalman filter on all eight: current noise through Γ, the torque as a random walk.
        let mut qn = &gamma_z * gamma_z.transpose() * flp.current_noise.powi(2);
        qn[(TORQUE, TORQUE)] += (flp.torque_noise / SCALE[TORQUE]).powi(2) * ts;
        // Measurements in their scales too: then θ and PL select their scaled states.
        let mut cz = DMatrix::zeros(2, N);
        cz[(0, THETA)] = 1.0;
        cz[(1, PL)] = 1.0;
        let rn = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(vec![
            (flp.angle_noise / DEG / SCALE[THETA]).powi(2),
            (flp.pressure_noise / SCALE[PL]).powi(2),
        ]));
        let mz = kalman(&phi_z, &cz, &qn, &rn);
        let mut m = SMatrix::<f64, N, 2>::zeros();
        for i in 0..N {
            for j in 0..2 {
                m[(i, j)] = mz[(i, j)] * SCALE[i] / if j == 0 { SCALE[THETA] } else { SCALE[PL] };
            }
        }

        // Back to physical units.
        let phi_d = &t * &phi_z * &t_inv;
        let gamma_d = &t * &gamma_z;
        let phi = Mn::from_fn(|i, j| phi_d[(i, j)]);
        let gamma = Vn::from_fn(|i, _| gamma_d[(i, 0)]);

        // Equilibria: (Φ − I)·x + Γ·u + Φ_d·d = 0 on the plant rows, θ = r.
        let mut eq = DMatrix::zeros(NP + 1, NP + 1);
        for i in 0..NP {
            for j in 0..NP {
                eq[(i, j)] = phi[(i, j)] - if i == j { 1.0 } else { 0.0 };
            }
            eq[(i, NP)] = gamma[i];
        }
        eq[(NP, THETA)] = 1.0;
        let inv = eq.try_inverse().expect("the equilibrium of the sampled plant is regular");
        let solve = |rhs: &nalgebra::DVector<f64>| {
            let s = &inv * rhs;
            let mut x = Vn::zeros();
            x.fixed_rows_mut::<NP>(0).copy_from(&s.rows(0, NP));
            (x, s[NP])
        };
        let mut rhs = nalgebra::DVector::zeros(NP + 1);
        rhs[NP] = 1.0;
        let (x_per_angle, u_per_angle) = solve(&rhs);
        let mut rhs = nalgebra::DVector::zeros(NP + 1);
        for i in 0..NP {
            rhs[i] = -phi[(i, TORQUE)];
        }
        let (mut x_per_torque, u_per_torque) = solve(&rhs);
        x_per_torque[TORQUE] = 1.0;
        Self { ts, phi, gamma, k, m, x_per_angle, x_per_torque, u_per_angle, u_per_torque, model }
    }

    /// The continuous closed position loop `θ/θcmd` (deg/deg) as designed: the state feedback
    /// on the design model with the states known, the sampling neglected.
    #[must_use]
    pub fn closed_loop(&self) -> StateSpace {
        self.on_plant(&self.model).1
    }

    /// The loop broken at the current (`K·(sI − A)⁻¹·B`, mA/mA: its margins are the state
    /// feedback's robustness at the servovalve) and the closed position loop, on a plant
    /// model of the design model's seven states (a dispersion sample's, or the design model
    /// itself), the states known: the gains stay the design's.
    #[must_use]
    pub fn on_plant(&self, plant: &StateSpace) -> (StateSpace, StateSpace) {
        let k = DMatrix::from_fn(1, NP, |_, j| self.k[j]);
        let open = StateSpace::new(plant.a.clone(), plant.b.clone(), k.clone(), DMatrix::zeros(1, 1));
        let a = &plant.a - &plant.b * &k;
        let ff = (&k * DMatrix::from_fn(NP, 1, |i, _| self.x_per_angle[i]))[(0, 0)] + self.u_per_angle;
        let c = plant.c.rows(crate::linear::thesis::OUT_THETA, 1).into_owned();
        (open, StateSpace::new(a, &plant.b * (ff / DEG), c, DMatrix::zeros(1, 1)))
    }

    /// Poles of the sampled closed loop (state feedback with the states known), as
    /// continuous-time equivalents `ln(z)/ts`, rad/s.
    #[must_use]
    pub fn closed_loop_poles(&self) -> Vec<nalgebra::Complex<f64>> {
        let phi = self.phi.fixed_view::<NP, NP>(0, 0).into_owned();
        let g = self.gamma.fixed_rows::<NP>(0).into_owned();
        let k = self.k.fixed_rows::<NP>(0).transpose();
        (phi - g * k).complex_eigenvalues().iter().map(|z| z.ln() / self.ts).collect()
    }
}

/// One axis's controller state.
#[derive(Debug, Clone, PartialEq)]
struct AxisState {
    /// Predicted state for the coming sample.
    x: Vn,
    /// The current held until the next sample, mA.
    current: f64,
}

/// The feedback-linearized controller of both actuators.
#[derive(Debug, Clone)]
pub struct FeedbackLinearized {
    design: Design,
    axes: [AxisState; 2],
    /// Engine steps per sample, and the step within the present sample.
    steps_per_sample: u64,
    phase: u64,
    plant: Plant,
    supply: f64,
    limit: f64,
    /// The linear model's flow gain, psi/s of PL rate per inch of spool.
    rest_flow_gain: f64,
    /// Working torque motors the design assumes (NTM).
    torque_motors: f64,
}

impl FeedbackLinearized {
    /// For a parameter set at engine step `dt`: the sample time is the nearest whole number of
    /// steps to `flp.sample_time`.
    #[must_use]
    pub fn new(p: &Params, dt: f64) -> Self {
        let steps_per_sample = (p.flp.sample_time / dt).round().max(1.0) as u64;
        let mut q = p.clone();
        q.flp.sample_time = steps_per_sample as f64 * dt;
        let design = Design::new(&q);
        let plant = Plant::new(p);
        let supply = rest_supply_pressure(p, p.supply.kind);
        let act = &plant.parts.actuator;
        let rest_flow_gain = act.oil_stiffness() / (act.ap * act.ap) * plant.parts.orifice.k0 * supply.sqrt();
        let axis = AxisState { x: Vn::zeros(), current: 0.0 };
        Self {
            design,
            axes: [axis.clone(), axis],
            steps_per_sample,
            phase: 0,
            plant,
            supply,
            limit: p.lcu.current_limit,
            rest_flow_gain,
            torque_motors: f64::from(p.servovalve.torque_motors),
        }
    }

    /// `E1·F1 + E2·F2` of Eq 4.7 at the measured chamber pressures and the estimated piston
    /// position and spool, blended smoothly between the two flow directions near a closed
    /// spool: psi/s of PL rate per inch of spool.
    fn flow_gain(&self, p1: f64, p2: f64, xp: f64, spool: f64) -> f64 {
        let act = &self.plant.parts.actuator;
        let o = &self.plant.parts.orifice;
        let floor = 0.05 * act.half_length;
        let e1 = act.beta / (act.ap * (act.half_length + xp).max(floor));
        let e2 = act.beta / (act.ap * (act.half_length - xp).max(floor));
        let (ps, pr) = (self.supply, act.pr);
        let k = o.k(spool);
        let opening = e1 * k * ssqrt(2.0 * (ps - p1), o.delta) + e2 * k * ssqrt(2.0 * (p2 - pr), o.delta);
        let closing = e1 * k * ssqrt(2.0 * (p1 - pr), o.delta) + e2 * k * ssqrt(2.0 * (ps - p2), o.delta);
        let band = 0.02 * self.plant.parts.servovalve.xsl;
        let s = spool / (spool.abs() + band);
        0.5 * (opening + closing) + 0.5 * s * (opening - closing)
    }

    /// One sample of axis `i`: measurement update, control, prediction.
    fn sample(&mut self, i: usize, u: &ControlInput) -> f64 {
        let d = &self.design;
        let theta = u.angle[i] / DEG;
        let pl = u.pressure[i];
        let mut x = self.axes[i].x;
        let innovation = nalgebra::Vector2::new(theta - x[THETA], pl - x[PL]);
        x += d.m * innovation;
        // Drive the state to the equilibrium that holds the command against the torque.
        let r = u.angle_command[i] / DEG;
        let target = d.x_per_angle * r + d.x_per_torque * x[TORQUE];
        let linear = d.u_per_angle * r + d.u_per_torque * x[TORQUE] - d.k.dot(&(x - target));
        // Feedback linearization: the current that gives the linear command's flow here.
        let [p1, p2] = u.chambers[i];
        // At most ×5: near a chamber at supply pressure the coefficient falls toward zero.
        let gain = self.flow_gain(p1, p2, x[XP], x[SPOOL]).max(0.2 * self.rest_flow_gain);
        let scale = self.rest_flow_gain / gain;
        let current = (linear * scale).clamp(-self.limit, self.limit);
        // Predict with what the plant is given, the spool and first stage held at their stops.
        let applied = current / scale;
        let sv = &self.plant.parts.servovalve;
        // The first stage's flow below the threshold Qs2 does not move the spool (Eq 2.36):
        // take out of the linear prediction what that part of Qa would have moved.
        let below = x[QA] - x[QA].signum() * (x[QA].abs() - sv.qs2).max(0.0);
        x = d.phi * x + d.gamma * applied;
        x[SPOOL] -= d.ts * self.torque_motors * below * sv.inv_a1;
        x[SPOOL] = x[SPOOL].clamp(-sv.xsl, sv.xsl);
        x[QA] = x[QA].clamp(-sv.qs1, sv.qs1);
        self.axes[i].x = x;
        self.axes[i].current = current;
        current
    }
}

impl Controller for FeedbackLinearized {
    fn kind(&self) -> ControllerKind {
        ControllerKind::FeedbackLinearized
    }

    fn update(&mut self, u: &ControlInput) -> [f64; 2] {
        if self.phase == 0 {
            for i in 0..2 {
                self.sample(i, u);
            }
        }
        self.phase = (self.phase + 1) % self.steps_per_sample;
        [self.axes[0].current, self.axes[1].current]
    }

    fn init(&mut self, u: &ControlInput) {
        // At rest at the present angle and pressure: the torque that balances them.
        let d = &self.design;
        for (i, a) in self.axes.iter_mut().enumerate() {
            let theta = u.angle[i] / DEG;
            let torque = (u.pressure[i] - d.x_per_angle[PL] * theta) / d.x_per_torque[PL];
            a.x = d.x_per_angle * theta + d.x_per_torque * torque;
            a.current = d.u_per_angle * theta + d.u_per_torque * torque;
        }
        self.phase = 0;
    }

    fn reset(&mut self) {
        for a in &mut self.axes {
            a.x = Vn::zeros();
            a.current = 0.0;
        }
        self.phase = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equilibrium_holds_the_command_against_a_torque() {
        // The sampled model at its equilibrium for a command and a torque stays there.
        let p = Params::embedded("flight").expect("flight");
        let d = Design::new(&p);
        let (r, torque) = (2.0 / DEG, 3e5);
        let x = d.x_per_angle * r + d.x_per_torque * torque;
        let u = d.u_per_angle * r + d.u_per_torque * torque;
        let next = d.phi * x + d.gamma * u;
        assert!((next - x).norm() < 1e-9 * x.norm(), "{next} vs {x}");
        assert!((x[THETA] - r).abs() < 1e-15);
        // The load pressure balances the spring and the torque: L·Ap·PL = Ko·θ − d.
        let plant = Plant::new(&p);
        let ko = (p.flexseal.spring_rate + p.lcu.kfdg) * DEG;
        let want = (ko * r - torque) / (plant.arm(0.0) * plant.parts.actuator.ap);
        assert!((x[PL] - want).abs() < 1e-6 * want.abs(), "PL {} vs {want}", x[PL]);
    }

    #[test]
    fn sampled_closed_loop_is_stable_with_the_dominant_pair_near_10_hz() {
        for name in ["flight", "pqm1", "pqm1-prime"] {
            let p = Params::embedded(name).expect("params");
            let d = Design::new(&p);
            let poles = d.closed_loop_poles();
            assert!(poles.iter().all(|s| s.re < 0.0), "{name}: {poles:?}");
            let slowest = poles.iter().map(|s| s.norm()).fold(f64::INFINITY, f64::min) / std::f64::consts::TAU;
            eprintln!("{name}: slowest closed-loop pole {slowest:.2} Hz; {poles:?}");
            assert!((5.0..20.0).contains(&slowest), "{name}: {slowest} Hz");
        }
    }

    #[test]
    fn observer_error_decays() {
        // The filter's error dynamics (I − M·C)·Φ are stable.
        let p = Params::embedded("flight").expect("flight");
        let d = Design::new(&p);
        let mut c = SMatrix::<f64, 2, N>::zeros();
        c[(0, THETA)] = 1.0;
        c[(1, PL)] = 1.0;
        let e = (Mn::identity() - d.m * c) * d.phi;
        let worst = e.complex_eigenvalues().iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!(worst < 1.0, "spectral radius {worst}");
    }
}
