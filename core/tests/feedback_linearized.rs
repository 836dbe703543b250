//! The feedback-linearized controller's required figures (docs/controllers.md): no limit
//! cycle at hold, a trajectory that does not depend on the engine's step, the Sec 2.8 step
//! requirements on every configuration with the thesis' comparison against the FLCU (Figs
//! 4-2..4-5: faster, less overshoot on small steps), and a hold within ±0.23° through the
//! whole flight timeline, with both pumps and after a pump failure.

use crate::common;
use common::*;
use tvc_core::analysis::checks::{check_step, simulate_step, test_stand};
use tvc_core::model::plant::{AXIS_STATES, THETA};
use tvc_core::requirements::StepResponse;
use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Waveform};

const FLP: ControllerKind = ControllerKind::FeedbackLinearized;

/// Rise 10→90 % (s) and overshoot (fraction) of a step response.
fn rise_and_overshoot(r: &StepResponse) -> (f64, f64) {
    let at = |frac: f64| r.t[r.y.iter().position(|&y| y >= frac * r.command).expect("reaches")];
    let peak = r.y.iter().copied().fold(f64::MIN, f64::max);
    (at(0.9) - at(0.1), (peak - r.command).max(0.0) / r.command)
}

#[test]
fn holds_without_a_limit_cycle() {
    // Settled at 1° on every configuration's test stand, the current ripple must stay below
    // 1 mA peak to peak (the thesis' design dithered between the ±60 mA limits).
    for config in ["flight", "pqm1", "pqm1-prime"] {
        let mut e = Engine::new(EngineConfig::new(test_stand(&params(config))).controller(FLP));
        e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::hold(1.0) });
        e.run_until(1.5).expect("settle");
        let (mut lo, mut hi) = (f64::MAX, f64::MIN);
        while e.time() < 2.5 {
            e.step().expect("step");
            let i = e.currents()[1];
            lo = lo.min(i);
            hi = hi.max(i);
        }
        eprintln!("{config}: rock current at hold {lo:.4}..{hi:.4} mA, ripple {:.4} mA p-p", hi - lo);
        assert!(hi - lo < 1.0, "{config}: ripple {} mA", hi - lo);
    }
}

/// Rock angle every millisecond of a 1° and a 4.5° step at step `dt`.
fn trajectory(dt: f64) -> Vec<f64> {
    let mut e = Engine::new(EngineConfig::new(test_stand(&params("flight"))).controller(FLP).dt(dt));
    e.schedule(0.05, Event::Command { channel: Channel::Rock, waveform: Waveform::step(1.0, 0.05) });
    e.schedule(0.6, Event::Command { channel: Channel::Rock, waveform: Waveform::step(4.5, 0.6) });
    let mut out = Vec::new();
    for k in 1..=1200 {
        e.run_until(f64::from(k) * 1e-3).expect("run");
        out.push(e.state()[tvc_core::model::plant::AXIS_STATES + tvc_core::model::plant::THETA] * DEG);
    }
    out
}

#[test]
fn trajectory_does_not_depend_on_the_step() {
    let (coarse, fine) = (trajectory(50e-6), trajectory(5e-6));
    let worst = coarse.iter().zip(&fine).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("1° then 4.5° step: largest difference 50 µs vs 5 µs {worst:.6}°");
    assert!(worst < 0.005, "{worst}°");
}

#[test]
fn meets_the_step_requirements_and_beats_the_flcu_on_small_steps() {
    for config in ["flight", "pqm1", "pqm1-prime"] {
        let p = params(config);
        for a in [0.3, 1.0, 4.5, 6.0] {
            let flp = simulate_step(&p, FLP, a).expect("step");
            let flcu = simulate_step(&p, ControllerKind::Flcu, a).expect("step");
            for c in check_step(&flp) {
                // On the PQM-1 stand the GHU's 135 cis cannot slew the nozzle at 7.5 deg/s
                // (model-decisions: about 7 deg/s at best); every controller reaches the
                // same flow-limited rate there, so that one criterion is the supply's.
                let flow_limited = config == "pqm1" && c.name == "10→90 % mean rate";
                if flow_limited {
                    let f = check_step(&flcu).into_iter().find(|f| f.name == c.name).expect("criterion");
                    let (m, fm) = (c.measured.expect("rate"), f.measured.expect("rate"));
                    assert!(m >= 0.99 * fm, "{config} {a}°: {m} deg/s, FLCU {fm}");
                    continue;
                }
                assert!(c.pass, "{config} {a}°: {} {:?} against {}", c.name, c.measured, c.bound);
            }
            let ((rise, over), (frise, fover)) = (rise_and_overshoot(&flp), rise_and_overshoot(&flcu));
            eprintln!(
                "{config} {a}°: rise {:.1} ms (FLCU {:.1}), overshoot {:.2} % (FLCU {:.2})",
                rise * 1e3,
                frise * 1e3,
                over * 100.0,
                fover * 100.0
            );
            if a <= 1.0 {
                assert!(rise <= frise, "{config} {a}°: rise {rise} s, FLCU {frise} s");
                assert!(over <= fover + 1e-3, "{config} {a}°: overshoot {over}, FLCU {fover}");
            }
        }
    }
}

/// Worst |pitch − 1°| and |yaw| (deg) with `kind` holding pitch at 1° through the flight
/// timeline: settled for 1 s before ignition, then from ignition (flow separation at 0.1 to
/// 0.2 s, aero and heat-shield torques) to 126 s, with pump A failing at `pump_failure` s
/// after ignition if given.
fn flight_hold(kind: ControllerKind, pump_failure: Option<f64>) -> (f64, f64) {
    let mut p = params("flight");
    p.torques.motor_time = -1.0;
    let mut e = Engine::new(EngineConfig::new(p).controller(kind));
    e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::hold(1.0) });
    if let Some(t) = pump_failure {
        e.schedule(1.0 + t, Event::Pump { pump: Axis::Tilt, failed: true });
    }
    e.run_until(0.9).expect("settle");
    // Worst errors per phase of the timeline (s after ignition): before it, the
    // flow-separation pulse and its recovery, the climb to 40 s (the pump failure's time),
    // on to max-q at 56 s, the rest.
    let phases = [(-0.1, 0.0), (0.0, 0.5), (0.5, 40.0), (40.0, 56.0), (56.0, 126.0)];
    let mut worst = [(0.0_f64, 0.0_f64); 5];
    while e.time() < 127.0 {
        e.step().expect("flight");
        let s = e.state();
        let (tilt, rock) = (s[THETA] * DEG, s[AXIS_STATES + THETA] * DEG);
        let [p, y] = e.rotation().to_vehicle([tilt, rock]);
        let tm = e.time() - 1.0;
        if let Some(k) = phases.iter().position(|(a, b)| (*a..*b).contains(&tm)) {
            worst[k] = (worst[k].0.max((p - 1.0).abs()), worst[k].1.max(y.abs()));
        }
    }
    assert_eq!(e.supply().pump_failed[0], pump_failure.is_some(), "the pump failure applied");
    let name = kind.name();
    for ((a, b), (p, y)) in phases.iter().zip(worst) {
        eprintln!("  {name}: {a:>5.1} to {b:>5.1} s after ignition: pitch error {p:.4}°, yaw {y:.4}°");
    }
    worst.iter().fold((0.0, 0.0), |(p, y), w| (w.0.max(p), w.1.max(y)))
}

#[test]
fn holds_through_the_flight_timeline_with_both_pumps() {
    let (pitch, yaw) = flight_hold(FLP, None);
    let (fp, fy) = flight_hold(ControllerKind::Flcu, None);
    eprintln!("FLCU: worst pitch error {fp:.4}°, worst yaw {fy:.4}°");
    eprintln!("flight hold, both pumps: worst pitch error {pitch:.4}°, worst yaw {yaw:.4}°");
    assert!(pitch < 0.23 && yaw < 0.23, "pitch {pitch}°, yaw {yaw}°");
}

#[test]
fn holds_through_the_flight_timeline_after_a_pump_failure() {
    let (pitch, yaw) = flight_hold(FLP, Some(40.0));
    let (fp, fy) = flight_hold(ControllerKind::Flcu, Some(40.0));
    eprintln!("FLCU: worst pitch error {fp:.4}°, worst yaw {fy:.4}°");
    eprintln!("flight hold, pump A fails at 40 s: worst pitch error {pitch:.4}°, worst yaw {yaw:.4}°");
    assert!(pitch < 0.23 && yaw < 0.23, "pitch {pitch}°, yaw {yaw}°");
}
