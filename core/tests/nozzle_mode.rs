//! A free nozzle rings at Eq 3.30's frequency: with the spool closed the oil in both chambers
//! is a spring `K2` (Eq 3.6) in series with the structure `Ke`, seen through the moment arm,
//! in parallel with the flexseal `Ks`: `fn = (1/2π)·sqrt((L²/(1/K2 + 1/Ke) + Ks)/J)`.
//! model-decisions: 9.96 Hz for J 193,000, Ks 309,000, Ke 388,000; 9.18 Hz for J 227,233.
//!
//! The nozzle starts 0.2° off with the piston where the compliance is unloaded, the spool
//! at null; the period is read from successive maxima of the angle. Dahl friction is set to
//! zero for the comparison (Eq 3.30 has only springs); with it, the apparent extra stiffness
//! of small motions (Kfdg, Eq 3.1) raises the frequency, as Sec 3.1 says.

use crate::common;
use common::*;
use tvc_core::model::plant::{RATE, THETA};
use tvc_core::{ControllerKind, Engine, EngineConfig, Params};

fn ring_frequency(p: Params) -> (f64, f64) {
    let mut c = EngineConfig::new(p).controller(ControllerKind::OpenLoop);
    c.initial_angles = [0.2, 0.0];
    c.tilt_only = true;
    let mut e = Engine::new(c);
    let mut peaks = Vec::new();
    let mut prev_rate = state(&e, 0, RATE);
    while e.time() < 0.6 {
        e.step().expect("step");
        let rate = state(&e, 0, RATE);
        if prev_rate > 0.0 && rate <= 0.0 {
            peaks.push((e.time(), state(&e, 0, THETA)));
        }
        prev_rate = rate;
    }
    assert!(peaks.len() >= 4, "needs several cycles, got {peaks:?}");
    let period = (peaks[peaks.len() - 1].0 - peaks[0].0) / (peaks.len() - 1) as f64;
    let eq330 = e.plant().nozzle_frequency_eq_3_30();
    (1.0 / period, eq330)
}

fn no_dahl(name: &str) -> Params {
    let mut p = params(name);
    p.flexseal.dahl_sigma = 0.0;
    p
}

#[test]
fn pqm1_prime_nozzle_rings_at_9_96_hz() {
    let (f, eq) = ring_frequency(no_dahl("pqm1-prime"));
    eprintln!("J 193,000: measured {f:.3} Hz, Eq 3.30 {eq:.3} Hz");
    assert!((eq - 9.96).abs() < 0.01, "Eq 3.30 gives {eq}");
    assert!((f - eq).abs() / eq < 0.01, "free response {f} Hz vs Eq 3.30 {eq} Hz");
}

#[test]
fn pqm1_nozzle_rings_at_9_18_hz() {
    let (f, eq) = ring_frequency(no_dahl("pqm1"));
    eprintln!("J 227,233: measured {f:.3} Hz, Eq 3.30 {eq:.3} Hz");
    assert!((eq - 9.18).abs() < 0.01, "Eq 3.30 gives {eq}");
    assert!((f - eq).abs() / eq < 0.01, "free response {f} Hz vs Eq 3.30 {eq} Hz");
}

#[test]
fn dahl_friction_stiffens_small_motions() {
    // Dahl's initial slope is σ per degree; added to the assembly's stiffness (2π·fn)²·J it
    // bounds the rise: f ≤ fn·sqrt(1 + σ·180/π/((2π·fn)²·J)). The slope falls as Th grows,
    // so the measured frequency lies between fn and that bound.
    let p = params("pqm1-prime");
    let bound_factor = {
        let (_, eq) = ring_frequency(no_dahl("pqm1-prime"));
        let k_total = (std::f64::consts::TAU * eq).powi(2) * p.nozzle.inertia;
        (1.0 + p.flexseal.dahl_sigma * DEG / k_total).sqrt()
    };
    let (with, eq) = ring_frequency(p);
    eprintln!("with Dahl: {with:.3} Hz (springs only: {eq:.3} Hz, bound {:.3} Hz)", eq * bound_factor);
    assert!(with > eq * 1.003, "Dahl friction should raise the frequency: {with} vs {eq}");
    assert!(with <= eq * bound_factor * 1.001, "above the Dahl-slope bound: {with}");
}
