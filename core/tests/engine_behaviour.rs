//! The engine's contract: signs, faults as events, determinism, divergence alarms, recording
//! that survives, pacing against a clock, and the geometric moment-arm option.

use crate::common;
use std::cell::Cell;

use common::*;
use tvc_core::model::plant::{P1, P2, QA, THETA, XP, XSV};
use tvc_core::pacing::{Pacer, Rate, WallClock};
use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Halt, Scenario, SupplyKind, Waveform};

#[test]
fn positive_current_drives_every_state_of_the_chain_positive() {
    // Positive current → positive spool → flow into chamber 1 → positive P1 − P2 → positive
    // piston extension → positive angle (model-decisions, signs).
    let mut e = open_loop(params("pqm1-prime"), false);
    let p0 = state(&e, 0, P1);
    tilt_current(&mut e, Waveform::step(5.0, 0.0));
    e.run_until(0.01).expect("run");
    assert!(state(&e, 0, QA) > 0.0 && state(&e, 0, XSV) > 0.0);
    assert!(state(&e, 0, P1) > p0 && state(&e, 0, P2) < p0, "P1 {} P2 {}", state(&e, 0, P1), state(&e, 0, P2));
    e.run_until(0.1).expect("run");
    assert!(state(&e, 0, XP) > 0.0 && state(&e, 0, THETA) > 0.0);
    e.log_final_sample();
    let s = e.telemetry().latest().copied().expect("sample");
    assert_eq!(s.t_s, 0.1);
    assert!(s.tilt_dp_psi > 0.0 && s.tilt_qs_cis > 0.0 && s.tilt_rate_dps > 0.0);
}

#[test]
fn pitch_command_reaches_both_actuators_through_the_rotation() {
    let mut e = Engine::new(EngineConfig::new(params("pqm1-prime")).controller(ControllerKind::Ilcu));
    e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::step(1.0, 0.0) });
    e.run_until(1.5).expect("run");
    let s = e.telemetry().latest().copied().expect("sample");
    // φ = 45°: tilt = cos φ·pitch, rock = −sin φ·pitch; yaw stays near zero.
    let h = std::f64::consts::FRAC_1_SQRT_2;
    assert!((s.tilt_cmd_deg - h).abs() < 1e-9 && (s.rock_cmd_deg + h).abs() < 1e-9);
    assert!(s.pitch_deg > 0.8 && s.yaw_deg.abs() < 0.05, "pitch {} yaw {}", s.pitch_deg, s.yaw_deg);
}

#[test]
fn lost_torque_motors_are_injected_and_cleared_as_events() {
    let mut e = open_loop(params("pqm1-prime"), false);
    tilt_current(&mut e, Waveform::hold(20.0));
    e.schedule(0.1, Event::TorqueMotors { axis: Axis::Tilt, working: 0 });
    e.schedule(0.2, Event::TorqueMotors { axis: Axis::Tilt, working: 3 });
    e.run_until(0.09).expect("run");
    let open = state(&e, 0, XSV);
    assert!(open > 0.02);
    e.run_until(0.19).expect("run");
    // No jet flow: Eq 2.36 leaves dx/dt = −Qx0·x/A1, a decay with A1/Qx0 = 28.7 ms.
    let sv = &e.params().servovalve;
    let expected = open * (-(0.19 - 0.1) * sv.pressure_coefficient / sv.drive_area).exp();
    assert!((state(&e, 0, XSV) - expected).abs() < 0.1 * expected, "spool {} vs {expected}", state(&e, 0, XSV));
    e.run_until(0.3).expect("run");
    assert!((state(&e, 0, XSV) - open).abs() < 1e-4, "restored motors reopen the spool");
    let log: Vec<&str> = e.event_log().iter().map(|(_, m)| m.as_str()).collect();
    assert!(log.iter().any(|m| m.contains("0 of 3 torque motors")), "{log:?}");
}

#[test]
fn both_pumps_failed_decays_the_supply_and_restoring_one_recovers() {
    let mut e = Engine::new(EngineConfig::new(params("flight")).supply(SupplyKind::Hpu));
    e.schedule(0.1, Event::Pump { pump: Axis::Tilt, failed: true });
    e.schedule(0.1, Event::Pump { pump: Axis::Rock, failed: true });
    e.run_until(0.15).expect("run");
    assert!(e.supply().describe().contains("decaying"));
    let ps = e.supply_reading().pressure[0];
    assert!((ps - (3200.0 - 10_000.0 * 0.05)).abs() < 5.0, "decay at 10,000 psi/s: {ps}");
    e.apply(Event::Pump { pump: Axis::Rock, failed: false });
    e.run_until(0.16).expect("run");
    assert_eq!(e.supply().describe(), "tilt←HPU B rock←HPU B");
    assert_eq!(e.supply_reading().pressure[0], 3200.0);
}

#[test]
fn same_scenario_gives_bit_identical_telemetry() {
    let s = Scenario::load(std::path::Path::new("../assets/scenarios/pump-failure.toml")).expect("scenario");
    let run = || {
        let mut e = s.engine();
        e.run_until(1.0).expect("run");
        e.telemetry()
            .iter()
            .flat_map(|x| [x.tilt_deg.to_bits(), x.rock_p1_psi.to_bits(), x.tilt_ps_psi.to_bits()])
            .collect::<Vec<u64>>()
    };
    assert_eq!(run(), run());
}

#[test]
fn divergence_halts_with_the_state_named_and_no_nan_logged() {
    // A 5 ms step is far beyond RK4's stability limit for the ~235 Hz piston mode.
    let mut e = Engine::new(EngineConfig::new(params("flight")).dt(5e-3));
    e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::step(2.0, 0.0) });
    let err = e.run_until(5.0).expect_err("must diverge");
    // The physical bounds catch the runaway before a state turns non-finite.
    let Halt::OutOfBounds { axis, state, t, value, bound } = &err else { panic!("out of bounds first: {err}") };
    assert!(["tilt", "rock"].contains(axis) && !state.is_empty() && *t < 5.0, "{err}");
    assert!(value.abs() > *bound && value.is_finite());
    assert!(e.step().is_err(), "a halted engine stays halted");
    assert!(e.state().iter().all(|v| v.is_finite()));
    assert!(
        e.telemetry()
            .iter()
            .all(|s| { [s.tilt_deg, s.rock_deg, s.tilt_p1_psi, s.rock_xsv_in].iter().all(|v| v.is_finite()) })
    );
    assert!(e.event_log().iter().any(|(_, m)| m.contains("ALARM") && m.contains(state)));
}

#[test]
fn a_step_too_large_for_the_flcu_stops_at_the_physical_bounds() {
    // 2 ms with the FLCU: the discrete loop goes unstable; without the bounds the run went on
    // to 1.56 million psi and −13.5° with exit status 0. Every state the run logs stays
    // physical, and the halt names the state that left its bounds.
    let mut e = Engine::new(EngineConfig::new(params("flight")).controller(ControllerKind::Flcu).dt(2e-3));
    e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::step(1.0, 0.1) });
    let err = e.run_until(2.0).expect_err("must stop");
    assert!(matches!(err, Halt::OutOfBounds { .. }), "{err}");
    let gimbal = e.plant().gimbal_limit_deg();
    for s in e.telemetry().iter() {
        assert!(s.tilt_deg.abs() <= 1.5 * gimbal && s.rock_deg.abs() <= 1.5 * gimbal, "{s:?}");
        assert!(s.tilt_p1_psi.abs() <= 19_000.0 && s.rock_p2_psi.abs() <= 19_000.0, "{s:?}");
    }
    assert!(e.alarms().list().iter().any(|a| a.kind == tvc_core::alarms::AlarmKind::OutOfBounds));
}

#[test]
fn recording_is_on_disk_within_its_hand_over_time_and_on_every_way_out() {
    let dir = std::env::temp_dir().join(format!("tvc-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join("rec.csv");
    let mut e = Engine::new(EngineConfig::new(params("pqm1")));
    e.start_recording(&path, std::sync::Arc::new(Monotonic(std::time::Instant::now()))).expect("record");
    e.run_until(0.1).expect("run");
    let rows_on_disk = || std::fs::read_to_string(&path).expect("read").lines().count() - 1;
    let made = e.recording().expect("recording").rows();
    assert_eq!(made as usize, e.telemetry().len());
    assert!(rows_on_disk() as u64 <= made);
    // What the consoles do every frame (here every millisecond): within the hand-over time
    // every row made is in the file while the recorder is still open.
    let bound = tvc_core::telemetry::HAND_OVER_EVERY;
    let made_at = std::time::Instant::now();
    while (rows_on_disk() as u64) < made && made_at.elapsed() < 4 * bound {
        e.hand_over_recording(e.time(), false);
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let took = made_at.elapsed();
    assert_eq!(rows_on_disk() as u64, made);
    assert!(took <= bound, "the rows reached the file after {took:?}");
    // What every way out does (stop, end, halt, signal): at once.
    e.run_until(0.2).expect("run");
    e.hand_over_recording(e.time(), true);
    assert_eq!(rows_on_disk() as u64, e.recording().expect("recording").rows());
    let text = std::fs::read_to_string(&path).expect("read");
    assert!(text.starts_with("t_s,pitch_cmd_deg,yaw_cmd_deg,pitch_deg,yaw_deg,"));
    let _ = std::fs::remove_dir_all(dir);
}

/// The test's own wall clock for the recorder (the engine reads none).
struct Monotonic(std::time::Instant);

impl WallClock for Monotonic {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

struct FakeClock(Cell<f64>);
impl WallClock for FakeClock {
    fn now(&self) -> f64 {
        self.0.get()
    }
}

#[test]
fn pacer_follows_the_clock_and_reports_overruns() {
    let mut e = Engine::new(EngineConfig::new(params("pqm1")).controller(ControllerKind::OpenLoop));
    let clock = FakeClock(Cell::new(10.0));
    let mut pacer = Pacer::new(Rate::Factor(1.0));
    pacer.advance(&mut e, &clock, 1.0).expect("advance");
    clock.0.set(10.05);
    let r = pacer.advance(&mut e, &clock, 1.0).expect("advance");
    assert!((e.time() - 0.05).abs() <= e.dt(), "t = {}", e.time());
    assert!(!r.overrun && r.lag < e.dt());
    // Half speed.
    pacer.set_rate(Rate::Factor(0.5));
    pacer.advance(&mut e, &clock, 1.0).expect("advance");
    clock.0.set(10.25);
    pacer.advance(&mut e, &clock, 1.0).expect("advance");
    assert!((e.time() - 0.15).abs() <= e.dt(), "t = {}", e.time());
    // Paused: no steps.
    pacer.set_paused(true);
    clock.0.set(11.0);
    assert_eq!(pacer.advance(&mut e, &clock, 1.0).expect("advance").steps, 0);
    // A zero budget cannot keep up with a second of wall time: overrun, then re-anchored.
    pacer.set_paused(false);
    pacer.set_rate(Rate::Factor(1.0));
    pacer.advance(&mut e, &clock, 0.0).expect("advance");
    clock.0.set(12.0);
    let r = pacer.advance(&mut e, &clock, 0.0).expect("advance");
    assert!(r.overrun && r.lag > 0.9 && pacer.overruns() == 1, "{r:?}");
}

#[test]
fn geometric_moment_arm_matches_constant_arm_near_zero() {
    let run = |geometric: bool| {
        let mut p = params("pqm1-prime");
        if geometric {
            p.nozzle.moment_arm = tvc_core::params::MomentArm::Geometric;
        }
        let mut e = open_loop(p, false);
        tilt_current(&mut e, Waveform::step(10.0, 0.0));
        e.run_until(0.3).expect("run");
        state(&e, 0, THETA) * DEG
    };
    let (c, g) = (run(false), run(true));
    // L(0) = 53.883 in against 53.82 in: the angle differs by about their ratio.
    assert!((g / c - 53.82 / 53.883).abs() < 0.01, "constant {c}, geometric {g}");
}
