//! Flow-limited slews (model-decisions, "Values the model must reproduce").
//!
//! A full-current step opens the spool to its stop and the nozzle slews as fast as the valve
//! and the supply let it. Quasi-statically (acceleration small, chambers incompressible, the
//! two metering edges passing equal flow) the load pressure holds the flexseal:
//! `PL = (Ks·θ + Th(θ))/(Ap·L)` with the Dahl torque of steady travel from rest,
//! `Th = Tc·σθ/(Tc + σθ)` (Eq 2.2 integrated, θ in degrees); each edge sees `(Ps − PL)/2`,
//! so `Q = a·sqrt(Ps − PL)` with `a = k(XSL)·XSL`, and the nozzle rate is `Q/(Ap·L)`.
//! Above the knee the supply droops, `Ps = P0 + SPQ·(n·Q − QG)` for `n` actuators on one
//! unit, and `Q` is the positive root of `Q² − n·a²·SPQ·Q − a²·(P0 − SPQ·QG − PL) = 0`
//! (Eq 2.32's quadratic). Integrating `dθ/rate(θ)` from 1° to 4.5° gives the expected
//! time, hence the mean slew, which the nonlinear engine must match. The window starts at 1°
//! because the start of the slew rings the nozzle mode (~9 Hz), which the quasi-static
//! picture leaves out; over the window the ringing averages out to within 2 %.

use crate::common;
use common::*;
use tvc_core::model::orifice::Orifice;
use tvc_core::model::plant::{THETA, XSV};
use tvc_core::{Axis, Channel, Event, Params, Waveform};

const FROM: f64 = 1.0;
const TO: f64 = 4.5;

/// Quasi-static mean slew (deg/s) between FROM and TO with `n` actuators on one unit.
///
/// Beyond the rigid picture of the module docs, three small flows are kept because together
/// they are worth about 2 %: as the load pressure rises with θ the structure stretches
/// (`Xp' = L·θ' + Ap/Ke·dPL/dt`), the oil in chamber 1 compresses (`V1/β·dP1/dt` with
/// `dP1 = dPL/2`), and oil leaks across the piston (`Cim·PL`); the piston's viscous drag
/// `Bfa·Xp'` adds to the load. Solved per angle by fixed-point iteration on the rate.
fn expected_mean_slew(p: &Params, unit: tvc_core::params::PumpUnit, n: f64) -> f64 {
    let o = Orifice::new(
        p.fluid.orifice_coefficient,
        p.fluid.area_gradient,
        p.fluid.line_loss,
        p.fluid.valve_loss_ratio,
        p.servovalve.spool_limit,
        p.fluid.orifice_band,
    );
    let xsl = p.servovalve.spool_limit;
    let a = o.k(xsl) * xsl;
    let (ap, l, ke) = (p.piston.area, p.nozzle.arm_length, p.compliance.ke());
    let beta = p.fluid.air_entrainment * p.fluid.bulk_modulus;
    let (sigma, tc, ks) = (p.flexseal.dahl_sigma, p.flexseal.dahl_max_torque, p.flexseal.spring_rate);
    let valve_flow = |pl: f64| {
        let q = a * (unit.pressure - pl).sqrt();
        if n * q <= unit.flow {
            return q;
        }
        let b = -n * a * a * unit.droop;
        let c = -a * a * (unit.pressure - unit.droop * unit.flow - pl);
        (-b + (b * b - 4.0 * c).sqrt()) / 2.0
    };
    let rate = |deg: f64| {
        let th = tc * sigma * deg / (tc + sigma * deg);
        let dpl_ddeg = (ks + sigma * (1.0 - th / tc).powi(2)) / (ap * l); // psi per degree
        let v1 = ap * (p.piston.line_volume_factor * p.piston.total_stroke / 2.0 + l * deg / DEG);
        let mut w = 10.0; // deg/s, first guess
        for _ in 0..20 {
            let pl = (ks * deg + th) / (ap * l) + p.piston.viscous_damping * l * w / DEG / ap;
            let q = valve_flow(pl) - p.fluid.internal_leakage * pl;
            // q = w·[Ap·L/DEG + (Ap²/Ke + V1/(2β))·dPL/dθ]
            w = q / (ap * l / DEG + (ap * ap / ke + v1 / (2.0 * beta)) * dpl_ddeg);
        }
        w
    };
    let steps = 4000;
    let h = (TO - FROM) / f64::from(steps);
    let time: f64 = (0..steps).map(|i| h / rate(FROM + (f64::from(i) + 0.5) * h)).sum();
    (TO - FROM) / time
}

/// Simulated mean slew of tilt (and rock) between FROM and TO after a 60 mA step.
fn simulated_mean_slew(p: Params, both: bool, failed_pump: Option<Axis>) -> [f64; 2] {
    let mut e = open_loop(p, both);
    if let Some(pump) = failed_pump {
        e.apply(Event::Pump { pump, failed: true });
    }
    let step = Waveform::step(60.0, 0.01);
    e.apply(Event::Command { channel: Channel::TiltCurrent, waveform: step });
    e.apply(Event::Command { channel: Channel::RockCurrent, waveform: if both { step } else { Waveform::hold(0.0) } });
    let mut series = [Vec::new(), Vec::new()];
    while e.time() < 1.2 {
        for (axis, s) in series.iter_mut().enumerate() {
            s.push((e.time(), state(&e, axis, THETA) * DEG));
        }
        e.step().expect("step");
    }
    // Least-squares slope of θ(t) between the crossings of FROM and TO: the nozzle mode's
    // ringing averages out of a fit far better than out of two end points.
    series.map(|s| {
        let (a, b) = (crossings(&s, FROM), crossings(&s, TO));
        if a.is_empty() || b.is_empty() {
            return 0.0;
        }
        let window: Vec<(f64, f64)> = s.into_iter().filter(|(t, _)| *t >= a[0] && *t <= b[0]).collect();
        let n = window.len() as f64;
        let (mt, mv) = (window.iter().map(|w| w.0).sum::<f64>() / n, window.iter().map(|w| w.1).sum::<f64>() / n);
        let cov: f64 = window.iter().map(|(t, v)| (t - mt) * (v - mv)).sum();
        let var: f64 = window.iter().map(|(t, _)| (t - mt).powi(2)).sum();
        cov / var
    })
}

fn test_stand(mut p: Params) -> Params {
    p.torques.motor_firing = false;
    p
}

#[test]
fn ghu_slew_is_about_7_deg_per_s_below_the_requirement() {
    let p = params("pqm1");
    let expected = expected_mean_slew(&p, p.supply.ghu, 1.0);
    let [measured, _] = simulated_mean_slew(p, false, None);
    eprintln!("GHU 135 cis: simulated {measured:.3} deg/s, quasi-static {expected:.3} deg/s");
    assert!((measured - expected).abs() / expected < 0.02, "{measured} vs {expected}");
    assert!((6.0..7.5).contains(&measured), "about 7 deg/s and below the 7.5 deg/s requirement: {measured}");
}

#[test]
fn hpu_slew_follows_the_unloaded_valve() {
    let p = test_stand(params("flight"));
    let expected = expected_mean_slew(&p, p.supply.hpu, 1.0);
    let [measured, _] = simulated_mean_slew(p, false, None);
    eprintln!("HPU 396 cis: simulated {measured:.3} deg/s, quasi-static {expected:.3} deg/s");
    assert!((measured - expected).abs() / expected < 0.02, "{measured} vs {expected}");
    // Below 15.7 deg/s, the no-load rate of 363 cis, by the flexseal load.
    assert!(measured > 12.0 && measured < 15.7, "{measured}");
}

#[test]
fn a_failed_pump_slows_both_actuators_on_the_shared_hpu() {
    let p = test_stand(params("flight"));
    let healthy = expected_mean_slew(&p, p.supply.hpu, 1.0);
    let expected = expected_mean_slew(&p, p.supply.hpu, 2.0);
    let [tilt, rock] = simulated_mean_slew(p.clone(), true, Some(Axis::Tilt));
    eprintln!(
        "pump A failed, both on HPU B: tilt {tilt:.3}, rock {rock:.3} deg/s, quasi-static {expected:.3} (healthy {healthy:.3})"
    );
    for m in [tilt, rock] {
        assert!((m - expected).abs() / expected < 0.02, "{m} vs {expected}");
        assert!(m < 0.8 * healthy, "sharing one HPU must be slower: {m} vs {healthy}");
    }
    // With both pumps healthy each actuator keeps its own HPU and its full rate.
    let [tilt, rock] = simulated_mean_slew(p, true, None);
    assert!(
        (tilt - healthy).abs() / healthy < 0.02 && (rock - healthy).abs() / healthy < 0.02,
        "{tilt} {rock} vs {healthy}"
    );
}

#[test]
fn a_lost_torque_motor_slows_the_spool() {
    // With the jet flow at its limit Qs1 (it is from 0.6 ms after a 60 mA step: Kq·60 mA =
    // 2.4 cis ≫ 0.475 cis), Eq 2.36 gives the spool rate exactly:
    // dx/dt = (NTM·(Qs1 − Qs2) − Qx0·x)/A1, read at x = XSL/2.
    let rate_at_half = |ntm: u8| {
        let p = params("pqm1-prime");
        let sv = p.servovalve.clone();
        let mut e = open_loop(p, false);
        e.apply(Event::TorqueMotors { axis: Axis::Tilt, working: ntm });
        tilt_current(&mut e, Waveform::step(60.0, 0.0));
        let half = sv.spool_limit / 2.0;
        let mut prev = (0.0, 0.0);
        loop {
            let now = (e.time(), state(&e, 0, XSV));
            if now.1 >= half {
                let measured = (now.1 - prev.1) / (now.0 - prev.0);
                let x_mid = 0.5 * (now.1 + prev.1);
                let n = f64::from(ntm);
                let expected =
                    (n * (sv.flow_limit - sv.flow_threshold) - sv.pressure_coefficient * x_mid) / sv.drive_area;
                return (measured, expected, now.0);
            }
            prev = now;
            e.step().expect("step");
        }
    };
    let (m3, e3, t3) = rate_at_half(3);
    let (m2, e2, t2) = rate_at_half(2);
    eprintln!(
        "spool rate at XSL/2: 3 TM {m3:.3} in/s (Eq 2.36 {e3:.3}, at {t3:.4} s), 2 TM {m2:.3} in/s ({e2:.3}, at {t2:.4} s)"
    );
    assert!((m3 - e3).abs() / e3 < 0.01);
    assert!((m2 - e2).abs() / e2 < 0.01);
    assert!(m2 < 0.7 * m3 && t2 > t3, "a lost torque motor slows the spool");
}
