//! The optional structural mode of the nozzle (docs/structural-mode.md): off, every result
//! stands to the last bit; on, the exit cone rings at its tuned frequency and damping.

use crate::common;
use common::*;
use std::f64::consts::TAU;
use tvc_core::Scheme;
use tvc_core::model::plant::{AXIS_STATES, bend_index};
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Waveform};

/// A fingerprint of every bit of the state along a run: FNV-1a over the states' bits each
/// millisecond.
fn fingerprint(config: &str, controller: ControllerKind, channel: Channel, waveform: Waveform) -> u64 {
    // The thesis' engine, RK4 with the current held at 50 µs: the scheme these fingerprints were taken on.
    let config = EngineConfig::new(params(config)).controller(controller).scheme(Scheme::Rk4).dt(50e-6);
    let mut e = Engine::new(config);
    e.schedule(0.05, Event::Command { channel, waveform });
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for k in 1..=600 {
        e.run_until(f64::from(k) * 1e-3).expect("run");
        for axis in 0..2 {
            for s in 0..9 {
                h = (h ^ e.state()[axis * AXIS_STATES + s].to_bits()).wrapping_mul(0x0100_0000_01b3);
            }
        }
    }
    h
}

#[test]
fn off_leaves_every_result_bit_identical() {
    // Recorded before the structural mode existed (commit b95225c's plant).
    let flcu = fingerprint("flight", ControllerKind::Flcu, Channel::Pitch, Waveform::step(1.0, 0.05));
    let open =
        fingerprint("pqm1-prime", ControllerKind::OpenLoop, Channel::TiltCurrent, Waveform::sine(10.0, 5.0, 0.05));
    eprintln!("fingerprints: FLCU flight {flcu:#018x}, open loop pqm1-prime {open:#018x}");
    assert_eq!(flcu, 0x2200_99b5_2e50_32b2);
    assert_eq!(open, 0x65de_e63f_0940_8d3f);
}

fn with_mode(config: &str, frequency: f64, damping: f64) -> tvc_core::Params {
    let mut p = params(config);
    p.structure.enabled = true;
    p.structure.frequency = frequency;
    p.structure.damping = damping;
    p
}

/// Zero crossings (upward, interpolated) of the bending angle after releasing it from 1e-4
/// rad, open loop with the valve closed, over `seconds`; and the ratio of successive peaks.
fn free_response(p: tvc_core::Params, seconds: f64) -> (Vec<f64>, Vec<f64>) {
    let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::OpenLoop));
    let mut x = *e.state();
    x[bend_index(1)] = 1e-4;
    e.set_state(x);
    let (mut ups, mut peaks) = (Vec::new(), Vec::new());
    let (mut prev, mut prev2) = (1e-4, 1e-4);
    while e.time() < seconds {
        e.step().expect("step");
        let phi = e.state()[bend_index(1)];
        if prev < 0.0 && phi >= 0.0 {
            ups.push(e.time() - e.dt() * phi / (phi - prev));
        }
        if prev > prev2 && prev > phi && prev > 0.0 {
            peaks.push(prev);
        }
        (prev2, prev) = (prev, phi);
    }
    (ups, peaks)
}

#[test]
fn on_with_the_attachment_held_the_cone_rings_at_its_tuned_frequency_and_damping() {
    // With J → ∞ the attachment stays put and φ'' = −ω²φ − 2ζωφ': the free response rings at
    // f·√(1 − ζ²) and successive peaks fall by exp(−2πζ/√(1 − ζ²)).
    let (f, zeta) = (27.0, 0.02);
    let mut p = with_mode("pqm1-prime", f, zeta);
    p.nozzle.inertia = 1e12;
    let (ups, peaks) = free_response(p, 0.5);
    let measured = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    let want = f * (1.0 - zeta * zeta).sqrt();
    let decay = peaks[1] / peaks[0];
    let want_decay = (-std::f64::consts::TAU * zeta / (1.0 - zeta * zeta).sqrt()).exp();
    eprintln!("held: {measured:.4} Hz (want {want:.4}), peak ratio {decay:.5} (want {want_decay:.5})");
    assert!((measured - want).abs() < 1e-3 * want, "{measured} Hz");
    assert!((decay - want_decay).abs() < 1e-3, "{decay}");
}

#[test]
fn on_the_coupled_free_response_agrees_with_the_linear_model() {
    // On the real nozzle the cone and the attachment share the motion: the ringing is the
    // linear model's lightly damped pair near the tuned frequency.
    let p = with_mode("pqm1-prime", 27.0, 0.02);
    let ps = tvc_core::linear::thesis::rest_supply_pressure(&p, p.supply.kind);
    let linear = tvc_core::linear::thesis::plant_model(&p, p.flexseal.dahl_sigma, ps);
    let pole = linear
        .poles()
        .into_iter()
        .filter(|s| s.im > 0.0)
        .min_by(|a, b| (a.norm() / TAU - 27.0).abs().total_cmp(&(b.norm() / TAU - 27.0).abs()))
        .expect("a pair near 27 Hz");
    let (ups, _) = free_response(p, 1.0);
    let measured = (ups.len() - 1) as f64 / (ups[ups.len() - 1] - ups[0]);
    eprintln!("coupled: nonlinear free response {measured:.3} Hz, linear pole {:.3} Hz", pole.im / TAU);
    assert!((measured - pole.im / TAU).abs() < 0.01 * measured, "{measured} vs {}", pole.im / TAU);
}

#[test]
fn on_the_linear_model_is_the_linearization_of_the_nonlinear_plant() {
    use tvc_core::linear::thesis::{OUT_PL, OUT_THETA, linearize, plant_model, rest_supply_pressure};
    let p = with_mode("pqm1-prime", 27.0, 0.05);
    let model = plant_model(&p, p.flexseal.dahl_sigma, rest_supply_pressure(&p, p.supply.kind));
    let numeric = linearize(&p, p.supply.kind);
    for out in [OUT_THETA, OUT_PL] {
        for f in tvc_core::linear::frequency::log_grid(0.5, 200.0, 50) {
            let (a, b) = (model.siso(out, 0).at_hz(f), numeric.siso(out, 0).at_hz(f));
            assert!((a - b).norm() < 0.01 * a.norm(), "output {out} at {f} Hz: {a} vs {b}");
        }
    }
}

/// Every state's bits each millisecond over 0.4 s, for an engine made by `make`, stepped by
/// the copy of the step compiled for AVX (where the CPU has it) or by the baseline copy.
fn run_bits(make: &dyn Fn() -> Engine, baseline: bool) -> Vec<u64> {
    let mut e = make();
    if baseline {
        e.use_baseline_code();
    }
    let mut bits = Vec::new();
    for k in 1..=400 {
        e.run_until(f64::from(k) * 1e-3).expect("run");
        bits.extend(e.state().iter().map(|v| v.to_bits()));
    }
    bits
}

#[test]
fn the_avx_and_the_baseline_step_agree_to_the_bit() {
    // On a CPU with AVX (CI's has it) the engine steps with the AVX copy of the step; the
    // baseline copy is what a CPU without it runs. Both are the same operations; every
    // controller, both axes and one, the droop's solve and the structural mode.
    type Make = Box<dyn Fn() -> Engine>;
    let cases: Vec<(&str, Make)> = vec![
        (
            "flight, FLCU, pitch step, default scheme",
            Box::new(|| {
                let mut e = Engine::new(EngineConfig::new(params("flight")).controller(ControllerKind::Flcu));
                e.schedule(0.05, Event::Command { channel: Channel::Pitch, waveform: Waveform::step(1.0, 0.05) });
                e
            }),
        ),
        (
            "PQM-1', ILCU, rock sine, RK4 50 µs",
            Box::new(|| {
                let config = EngineConfig::new(params("pqm1-prime"))
                    .controller(ControllerKind::Ilcu)
                    .scheme(Scheme::Rk4)
                    .dt(50e-6);
                let mut e = Engine::new(config);
                e.schedule(0.0, Event::Command { channel: Channel::Rock, waveform: Waveform::sine(0.5, 10.0, 0.0) });
                e
            }),
        ),
        (
            "PQM-1, feedback linearized, tilt step",
            Box::new(|| {
                let config = EngineConfig::new(params("pqm1")).controller(ControllerKind::FeedbackLinearized);
                let mut e = Engine::new(config);
                e.schedule(0.02, Event::Command { channel: Channel::Tilt, waveform: Waveform::step(1.0, 0.02) });
                e
            }),
        ),
        (
            "PQM-1, open loop, full-open current step (the GHU droops), tilt only",
            Box::new(|| {
                let mut config = EngineConfig::new(params("pqm1")).controller(ControllerKind::OpenLoop);
                config.tilt_only = true;
                let mut e = Engine::new(config);
                e.schedule(
                    0.01,
                    Event::Command { channel: Channel::TiltCurrent, waveform: Waveform::step(60.0, 0.01) },
                );
                e
            }),
        ),
        (
            "flight, FLCU, structural mode on",
            Box::new(|| {
                let mut e =
                    Engine::new(EngineConfig::new(with_mode("flight", 27.0, 0.02)).controller(ControllerKind::Flcu));
                e.schedule(0.05, Event::Command { channel: Channel::Pitch, waveform: Waveform::step(0.5, 0.05) });
                e
            }),
        ),
    ];
    for (name, make) in &cases {
        let (avx, baseline) = (run_bits(make.as_ref(), false), run_bits(make.as_ref(), true));
        assert!(avx == baseline, "{name}: the two copies of the step differ");
    }
}
