//! The servovalve of the nonlinear model rings at the frequency, damping and gain that the
//! linearization of App. A.3 predicts (model-decisions, "Values the model must reproduce"):
//! 51.9 Hz, ζ 0.667, 0.00147 in/mA with three torque motors; 43.7 Hz, 0.791, 0.00138 with two.
//!
//! Measured on the full engine in open loop, from sine responses of the spool to the current:
//! the natural frequency is where the phase passes −90°, the damping follows from the gain
//! there (|G(ωn)| = K/2ζ for a second-order lag), and the gain from two held currents (their
//! difference cancels the first-stage threshold's offset).

use crate::common;
use common::*;
use tvc_core::model::plant::XSV;
use tvc_core::{Axis, Event, Waveform};

struct Measured {
    fn_hz: f64,
    zeta: f64,
    gain: f64,
}

fn measure(torque_motors: u8, threshold: bool, amp: f64) -> Measured {
    let mut p = params("pqm1-prime");
    p.servovalve.torque_motors = torque_motors;
    if !threshold {
        p.servovalve.flow_threshold = 0.0;
    }
    // DC gain from two held currents.
    let hold = |ma: f64| {
        let mut e = open_loop(p.clone(), false);
        e.apply(Event::TorqueMotors { axis: Axis::Tilt, working: torque_motors });
        tilt_current(&mut e, Waveform::hold(ma));
        e.run_until(0.15).expect("run");
        state(&e, 0, XSV)
    };
    let gain = (hold(10.0) - hold(5.0)) / 5.0;
    // Phase −90° by bisection; 6 mA keeps the jet flow below its 0.475 cis limit.
    let phase = |f: f64| sine_response(&p, XSV, amp, f, 0.05, 8).1;
    let (mut lo, mut hi) = (25.0, 90.0);
    for _ in 0..12 {
        let mid = 0.5 * (lo + hi);
        if phase(mid) > -std::f64::consts::FRAC_PI_2 { lo = mid } else { hi = mid }
    }
    let fn_hz = 0.5 * (lo + hi);
    let (g_n, _) = sine_response(&p, XSV, amp, fn_hz, 0.05, 8);
    Measured { fn_hz, zeta: gain / (2.0 * g_n), gain }
}

fn check(m: &Measured, fn_hz: f64, zeta: f64, gain: f64, tol_hz: f64, tol_zeta: f64) {
    assert!((m.fn_hz - fn_hz).abs() < tol_hz, "natural frequency {} Hz, expected {fn_hz}", m.fn_hz);
    assert!((m.zeta - zeta).abs() < tol_zeta, "damping {}, expected {zeta}", m.zeta);
    assert!((m.gain - gain).abs() < 0.000_01, "gain {} in/mA, expected {gain}", m.gain);
}

#[test]
fn three_torque_motors_51_9_hz_0_667_and_0_00147_in_per_ma() {
    // Without the 0.004 cis threshold the model is linear below its limits: tight agreement.
    let m = measure(3, false, 6.0);
    eprintln!("3 TM, no threshold: {:.2} Hz, zeta {:.3}, {:.6} in/mA", m.fn_hz, m.zeta, m.gain);
    check(&m, 51.87, 0.667, 0.001_473, 0.15, 0.005);
    // With it, the dead zone eats a little of the jet flow: 9 mA sits within 1 %.
    let m = measure(3, true, 9.0);
    eprintln!("3 TM, threshold, 9 mA: {:.2} Hz, zeta {:.3}, {:.6} in/mA", m.fn_hz, m.zeta, m.gain);
    check(&m, 51.9, 0.667, 0.001_47, 0.55, 0.01);
}

#[test]
fn two_torque_motors_43_7_hz_0_791_and_0_00138_in_per_ma() {
    let m = measure(2, false, 6.0);
    eprintln!("2 TM, no threshold: {:.2} Hz, zeta {:.3}, {:.6} in/mA", m.fn_hz, m.zeta, m.gain);
    check(&m, 43.72, 0.791, 0.001_382, 0.15, 0.005);
    let m = measure(2, true, 9.0);
    eprintln!("2 TM, threshold, 9 mA: {:.2} Hz, zeta {:.3}, {:.6} in/mA", m.fn_hz, m.zeta, m.gain);
    check(&m, 43.7, 0.791, 0.001_38, 0.55, 0.01);
}
