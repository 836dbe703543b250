//! Every combination of faults the engine knows, under every controller and supply: torque
//! motors 0–3 on each servovalve × the four pump states × each loop controller (and the
//! proportional loop) × each supply, with a transducer fault rotating through healthy, one
//! LVDT hard-over, a stuck LVDT with a failed ΔP transducer, and two LVDTs hard-over. Each
//! runs 1.5 s of a pitch step and a yaw sine with the faults in from the start.
//!
//! Asserted on every logged sample: no NaN, the angle within 1.5 × the gimbal limit, the
//! chamber pressures within 5 × the highest supply. Where the physics runs away the engine
//! must have stopped with the halt alarm naming the state, and kept the last good state.

use tvc_core::alarms::AlarmKind;
use tvc_core::control::sensing::{SensorFault, Transducer};
use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Halt, Params, SupplyKind, Waveform};

const CONTROLLERS: [ControllerKind; 4] =
    [ControllerKind::Ilcu, ControllerKind::Flcu, ControllerKind::FeedbackLinearized, ControllerKind::Proportional];

type TransducerFaults = &'static [(Axis, Transducer, u8, SensorFault)];

const TRANSDUCER_FAULTS: [TransducerFaults; 4] = [
    &[],
    &[(Axis::Tilt, Transducer::Position, 0, SensorFault::HardOver)],
    &[
        (Axis::Rock, Transducer::Position, 1, SensorFault::Stuck),
        (Axis::Tilt, Transducer::Pressure, 2, SensorFault::FailZero),
    ],
    &[
        (Axis::Rock, Transducer::Position, 0, SensorFault::HardOver),
        (Axis::Rock, Transducer::Position, 2, SensorFault::HardOver),
    ],
];

struct Case {
    controller: ControllerKind,
    supply: SupplyKind,
    torque_motors: [u8; 2],
    pumps: [bool; 2],
    transducers: TransducerFaults,
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for controller in CONTROLLERS {
        for supply in SupplyKind::ALL {
            for tm in 0..16u8 {
                for p in 0..4u8 {
                    let transducers = TRANSDUCER_FAULTS[out.len() % TRANSDUCER_FAULTS.len()];
                    out.push(Case {
                        controller,
                        supply,
                        torque_motors: [tm / 4, tm % 4],
                        pumps: [p & 1 != 0, p & 2 != 0],
                        transducers,
                    });
                }
            }
        }
    }
    out
}

/// Run one case; `Err` names what broke.
fn run(case: &Case, params: &Params) -> Result<bool, String> {
    let config = EngineConfig::new(params.clone()).controller(case.controller).supply(case.supply);
    let mut e = Engine::new(config);
    for (axis, n) in [Axis::Tilt, Axis::Rock].into_iter().zip(case.torque_motors) {
        e.apply(Event::TorqueMotors { axis, working: n });
    }
    for (pump, failed) in [Axis::Tilt, Axis::Rock].into_iter().zip(case.pumps) {
        if failed {
            e.apply(Event::Pump { pump, failed });
        }
    }
    for &(axis, kind, channel, fault) in case.transducers {
        e.apply(Event::Transducer { axis, kind, channel, fault: Some(fault) });
    }
    e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::step(2.0, 0.05) });
    e.apply(Event::Command { channel: Channel::Yaw, waveform: Waveform::sine(0.5, 2.0, 0.0) });
    let result = e.run_until(1.5);
    let gimbal = e.plant().gimbal_limit_deg();
    let p_bound = 5.0 * 3800.0;
    for s in e.telemetry().iter() {
        if !s.values().iter().all(|v| v.is_finite()) {
            return Err(format!("a non-finite value logged at {} s", s.t_s));
        }
        if s.tilt_deg.abs().max(s.rock_deg.abs()) > 1.5 * gimbal {
            return Err(format!("angle {} / {} at {} s", s.tilt_deg, s.rock_deg, s.t_s));
        }
        let p = [s.tilt_p1_psi, s.tilt_p2_psi, s.rock_p1_psi, s.rock_p2_psi];
        if p.iter().any(|v| v.abs() > p_bound) {
            return Err(format!("chamber pressure {p:?} at {} s", s.t_s));
        }
    }
    match result {
        Ok(()) => Ok(false),
        Err(h) => {
            let state = match &h {
                Halt::Diverged { state, .. } | Halt::OutOfBounds { state, .. } => *state,
            };
            let alarmed =
                e.alarms().list().iter().any(|a| matches!(a.kind, AlarmKind::Diverged | AlarmKind::OutOfBounds));
            let logged = e.event_log().iter().any(|(_, m)| m.starts_with("ALARM engine halted") && m.contains(state));
            if !(alarmed && logged && e.state().iter().all(|v| v.is_finite())) {
                return Err(format!("halted ({h}) without its alarm or with a non-finite state"));
            }
            Ok(true)
        }
    }
}

#[test]
fn every_fault_combination_runs_without_nan_or_unphysical_states() {
    let params = Params::embedded("flight").expect("flight");
    let cases = cases();
    assert_eq!(cases.len(), 4 * 3 * 16 * 4);
    let halted = std::sync::atomic::AtomicUsize::new(0);
    let failures = std::sync::Mutex::new(Vec::new());
    std::thread::scope(|scope| {
        let (halted, failures, params) = (&halted, &failures, &params);
        for part in cases.chunks(cases.len().div_ceil(2)) {
            scope.spawn(move || {
                for case in part {
                    match run(case, params) {
                        Ok(true) => {
                            halted.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                        Ok(false) => {}
                        Err(why) => failures.lock().expect("lock").push(format!(
                            "{} on {} with {:?} torque motors, pumps failed {:?}, transducers {:?}: {why}",
                            case.controller.name(),
                            case.supply.name(),
                            case.torque_motors,
                            case.pumps,
                            case.transducers
                        )),
                    }
                }
            });
        }
    });
    let failures = failures.into_inner().expect("lock");
    assert!(failures.is_empty(), "{} cases broke:\n{}", failures.len(), failures.join("\n"));
    eprintln!("{} cases, {} halted with the alarm", cases.len(), halted.into_inner());
}
