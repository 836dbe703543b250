//! The linear TVC model of one axis: the thesis' 7-state form (Eqs 3.20-3.26) and a numerical
//! linearization of the nonlinear plant, which must agree with it.
//!
//! Both take the current `Ic` (mA) as input and give `θ` (deg) and `PL = P1 − P2` (psi) as
//! outputs. Linearized about rest (`x = 0`, `PL = 0`, Eq 3.16-3.17): flow gain
//! `Kq = CO·WS·sqrt(Ps)`, flow-pressure coefficient 0, constant supply. The flexseal is the
//! spring `Ko = Ks + Kfdg` (Eq 3.1) with `Bo = 0` (Eq 3.2).
//!
//! Two departures from Eq 3.23 as printed, so that the linear model is the linearization of
//! *this* nonlinear model: the piston's viscous damping acts on its absolute velocity (Eq
//! 2.15 as model-decisions pins it), so no `Bfa·L` terms couple into the nozzle rows; and the
//! load-pressure row keeps Eq 3.4's leakage `−(K2/Ap²)·(Cim + Cem/2)·PL`, which Eq 3.23 drops.

use nalgebra::DMatrix;

use super::StateSpace;
use crate::kinds::SupplyKind;
use crate::model::plant::CurrentHold;
use crate::model::plant::{AXIS_STATES, P1, P2, Plant, PlantInput, STATES, THETA, bend_index};
use crate::model::supply::SupplyState;
use crate::model::torques::TorqueSet;
use crate::params::Params;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Output index of θ (deg).
pub const OUT_THETA: usize = 0;
/// Output index of PL (psi).
pub const OUT_PL: usize = 1;

/// The supply pressure at rest for a configuration and supply kind, psi.
#[must_use]
pub fn rest_supply_pressure(p: &Params, kind: SupplyKind) -> f64 {
    Plant::new(p).rest_supply(&SupplyState::new(kind))[0]
}

/// The thesis' 7-state model, states `[PL, Xp', Xp, θ', θ, Qa, xsv]`, with `Kfdg` in
/// in·lbf/deg and the supply pressure `ps` (psi).
#[must_use]
pub fn thesis_model(p: &Params, kfdg: f64, ps: f64) -> StateSpace {
    let plant = Plant::new(p);
    let act = &plant.parts.actuator;
    let sv = &plant.parts.servovalve;
    let (ap, mp, bfa, ke, j, l) = (act.ap, 1.0 / act.inv_mp, act.bfa, plant.ke, plant.inertia, plant.arm(0.0));
    let k2 = act.oil_stiffness();
    let kq = plant.parts.orifice.k0 * ps.sqrt();
    let ko = plant.parts.flexseal.ks + kfdg * DEG;
    let ntm = f64::from(p.servovalve.torque_motors);
    #[rustfmt::skip]
    let a = DMatrix::from_row_slice(7, 7, &[
        -k2 / (ap * ap) * (act.cim + act.cem / 2.0), -k2 / ap, 0.0, 0.0, 0.0, 0.0, k2 * kq / (ap * ap),
        ap / mp, -bfa / mp, -ke / mp, 0.0, ke * l / mp, 0.0, 0.0,
        0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, ke * l / j, 0.0, -(ke * l * l + ko) / j, 0.0, 0.0,
        0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, -1.0 / sv.tau, -sv.kv1 * sv.kq / sv.tau,
        0.0, 0.0, 0.0, 0.0, 0.0, ntm / sv.a1, -sv.qx0 / sv.a1,
    ]);
    let mut b = DMatrix::zeros(7, 1);
    b[(5, 0)] = sv.kq / sv.tau;
    let mut c = DMatrix::zeros(2, 7);
    c[(OUT_THETA, 4)] = DEG;
    c[(OUT_PL, 0)] = 1.0;
    StateSpace::new(a, b, c, DMatrix::zeros(2, 1))
}

/// The thesis model with the nozzle's structural mode appended when the parameters turn it
/// on (states `[…, φ', φ]`; see [`crate::params::Structure`]): the attachment's row turns
/// with `J − Jm` and feels the cone's reaction `Km·φ + Cm·φ'`; the cone follows,
/// `φ'' = −(Km·φ + Cm·φ')/Jm − θ''`. Without the mode, exactly [`thesis_model`].
#[must_use]
pub fn plant_model(p: &Params, kfdg: f64, ps: f64) -> StateSpace {
    let rigid = thesis_model(p, kfdg, ps);
    let Some(bend) = crate::model::plant::Bend::new(p) else { return rigid };
    let (n, theta_acc, bend_rate, bend_angle) = (9, 3, 7, 8);
    let mut a = DMatrix::zeros(n, n);
    a.view_mut((0, 0), (7, 7)).copy_from(&rigid.a);
    let jr_over_j = p.nozzle.inertia * bend.inv_jr;
    for j in 0..7 {
        a[(theta_acc, j)] *= jr_over_j;
    }
    a[(theta_acc, bend_angle)] = bend.km * bend.inv_jr;
    a[(theta_acc, bend_rate)] = bend.cm * bend.inv_jr;
    for j in 0..n {
        a[(bend_rate, j)] = -a[(theta_acc, j)];
    }
    a[(bend_rate, bend_angle)] -= bend.km * bend.inv_jm;
    a[(bend_rate, bend_rate)] -= bend.cm * bend.inv_jm;
    a[(bend_angle, bend_rate)] = 1.0;
    let mut b = DMatrix::zeros(n, 1);
    b.view_mut((0, 0), (7, 1)).copy_from(&rigid.b);
    let mut c = DMatrix::zeros(2, n);
    c.view_mut((0, 0), (2, 7)).copy_from(&rigid.c);
    StateSpace::new(a, b, c, DMatrix::zeros(2, 1))
}

/// Numerical linearization of the nonlinear tilt axis about rest on `supply`, by central
/// differences of [`Plant::derivatives`]. The first-stage threshold and the Coulomb friction
/// are removed first (their slope at rest is zero or the smoothing band's, and the thesis
/// neglects both, Secs 3.2 and 3.5); the Dahl friction linearizes to the extra stiffness σ.
#[must_use]
pub fn linearize(p: &Params, supply: SupplyKind) -> StateSpace {
    let mut q = p.clone();
    q.servovalve.flow_threshold = 0.0;
    q.piston.coulomb_friction = 0.0;
    q.torques.motor_firing = false;
    let mut plant = Plant::new(&q);
    plant.active_axes = 1;
    let state = SupplyState::new(supply);
    let x0 = plant.rest_state(&plant.rest_supply(&state));
    let ntm = f64::from(q.servovalve.torque_motors);
    let f = |x: &[f64; STATES], ic: f64| {
        let u = PlantInput {
            currents: [ic, 0.0],
            torque_motors: [ntm; 2],
            motor_time0: 0.0,
            commanded_deg: [0.0; 2],
            hold: CurrentHold::Zero,
        };
        let mut dx = [0.0; STATES];
        plant.derivatives(0.0, x, &u, &state, &TorqueSet::default(), &mut dx);
        dx
    };
    // The tilt axis' states and their perturbations: the thesis' nine, then the structural
    // mode's φ, φ' when it is modelled.
    let mut states: Vec<(usize, f64)> =
        (0..AXIS_STATES).zip([1e-4, 1e-3, 10.0, 1e-4, 1e-3, 1.0, 1.0, 1e-5, 1e-7]).collect();
    if plant.bend.is_some() {
        states.extend([(bend_index(0), 1e-5), (bend_index(0) + 1, 1e-3)]);
    }
    let n = states.len();
    let mut a = DMatrix::zeros(n, n);
    for (col, &(k, scale)) in states.iter().enumerate() {
        let (mut xp, mut xm) = (x0, x0);
        xp[k] += scale;
        xm[k] -= scale;
        let (fp, fm) = (f(&xp, 0.0), f(&xm, 0.0));
        for (row, &(r, _)) in states.iter().enumerate() {
            a[(row, col)] = (fp[r] - fm[r]) / (2.0 * scale);
        }
    }
    let (fp, fm) = (f(&x0, 1e-3), f(&x0, -1e-3));
    let b = DMatrix::from_fn(n, 1, |row, _| (fp[states[row].0] - fm[states[row].0]) / 2e-3);
    let mut c = DMatrix::zeros(2, n);
    c[(OUT_THETA, THETA)] = DEG;
    c[(OUT_PL, P1)] = 1.0;
    c[(OUT_PL, P2)] = -1.0;
    StateSpace::new(a, b, c, DMatrix::zeros(2, 1))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::frequency::log_grid;

    #[test]
    fn numerical_linearization_agrees_with_the_thesis_model() {
        // Dahl linearizes to σ per degree: the thesis model with Kfdg = σ is the same system.
        for name in ["flight", "pqm1", "pqm1-prime"] {
            let p = Params::embedded(name).expect("params");
            let kind = p.supply.kind;
            let ps = rest_supply_pressure(&p, kind);
            let thesis = thesis_model(&p, p.flexseal.dahl_sigma, ps);
            let numeric = linearize(&p, kind);
            for out in [OUT_THETA, OUT_PL] {
                let (t, n) = (thesis.siso(out, 0), numeric.siso(out, 0));
                for f in log_grid(0.1, 300.0, 60) {
                    let (a, b) = (t.at_hz(f), n.at_hz(f));
                    assert!(
                        (a - b).norm() < 0.01 * a.norm(),
                        "{name} output {out} at {f} Hz: thesis {a}, numerical {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn dc_gain_of_position_is_an_integrator_and_servovalve_poles_are_51_9_hz() {
        let p = Params::embedded("pqm1-prime").expect("params");
        let m = thesis_model(&p, 0.0, 3800.0);
        let poles = m.poles();
        // The servovalve pair: |s| = 2π·51.9.
        assert!(poles.iter().any(|z| (z.norm() / std::f64::consts::TAU - 51.87).abs() < 0.05), "{poles:?}");
        // A pure integrator from flow to position: one pole at the origin (leakage shifts it
        // only slightly off zero).
        assert!(poles.iter().any(|z| z.norm() < 1.0), "{poles:?}");
    }
}
