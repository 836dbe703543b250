//! The optional structural mode of the nozzle (docs/structural-mode.md): off, every result
//! stands to the last bit; on, the exit cone rings at its tuned frequency and damping.

mod common;
use common::*;
use tvc_core::model::plant::AXIS_STATES;
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Waveform};

/// A fingerprint of every bit of the state along a run: FNV-1a over the states' bits each
/// millisecond.
fn fingerprint(config: &str, controller: ControllerKind, channel: Channel, waveform: Waveform) -> u64 {
    let mut e = Engine::new(EngineConfig::new(params(config)).controller(controller));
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
