//! The loop closure units and the feedback-linearized controller, as docs/controllers.md
//! reports them: tuned margins on the linear model, stability, the nonlinear bandwidth gap,
//! the Sec 2.8 requirement outcomes, the large-step error the disturbance observer removes, bumpless
//! switching, and transducer faults voted out.

use crate::common;
use common::*;
use tvc_core::analysis::checks::{check_step, nonlinear_bandwidth, simulate_step};
use tvc_core::control::lcu::{analysed_loops, linear_closed_loop};
use tvc_core::control::sensing::{SensorFault, Transducer};
use tvc_core::linear::frequency::{bandwidth, is_stable, margins};
use tvc_core::model::plant::{AXIS_STATES, THETA};
use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Waveform};

/// Reported in docs/controllers.md: (config, loop, GM dB, PM deg).
const REPORTED: [(&str, &str, f64, f64); 9] = [
    ("flight", "ILCU position loop", 6.97, 61.2),
    ("flight", "FLCU inner pressure loop", 8.85, 51.2),
    ("flight", "FLCU outer position loop", 7.05, 47.2),
    ("pqm1", "ILCU position loop", 7.02, 59.0),
    ("pqm1", "FLCU inner pressure loop", 8.73, 52.1),
    ("pqm1", "FLCU outer position loop", 7.41, 39.7),
    ("pqm1-prime", "ILCU position loop", 6.96, 61.9),
    ("pqm1-prime", "FLCU inner pressure loop", 8.87, 51.0),
    ("pqm1-prime", "FLCU outer position loop", 6.88, 49.7),
];

#[test]
fn tuned_loops_show_the_reported_margins() {
    for (config, name, gm, pm) in REPORTED {
        let p = params(config);
        let l = analysed_loops(&p).into_iter().find(|l| l.name == name).expect("loop");
        let m = margins(&l.open_loop, 0.01, 2000.0);
        assert!((m.gain_margin_db - gm).abs() <= 1.5, "{config} {name}: GM {} vs reported {gm}", m.gain_margin_db);
        assert!((m.phase_margin_deg - pm).abs() <= 5.0, "{config} {name}: PM {} vs reported {pm}", m.phase_margin_deg);
    }
}

#[test]
fn every_linear_closed_loop_is_stable() {
    for config in ["flight", "pqm1", "pqm1-prime"] {
        let p = params(config);
        for kind in ControllerKind::LOOP_CLOSURE {
            let cl = linear_closed_loop(&p, kind).expect("closed loop");
            assert!(is_stable(&cl), "{config} {}", kind.name());
        }
    }
}

#[test]
fn nonlinear_flcu_has_about_7_hz_less_bandwidth_than_linear() {
    // Sec 3.8 / Ch 5: the linearized loop shows ~7 Hz more bandwidth than the nonlinear one.
    let p = params("flight");
    let linear = bandwidth(&linear_closed_loop(&p, ControllerKind::Flcu).expect("cl"), 1000.0);
    let grid = tvc_core::linear::frequency::log_grid(1.0, 40.0, 14);
    let (nonlinear, _) = nonlinear_bandwidth(&p, ControllerKind::Flcu, 0.25, &grid).expect("sine tests");
    let gap = linear - nonlinear;
    eprintln!("FLCU bandwidth: linear {linear:.2} Hz, nonlinear (0.25°) {nonlinear:.2} Hz, gap {gap:.2} Hz");
    assert!((4.0..9.0).contains(&gap), "gap {gap} Hz");
}

/// Reported: the criteria each controller fails on the flight configuration (step, criterion).
fn reported_failures(kind: ControllerKind) -> Vec<(f64, &'static str)> {
    match kind {
        ControllerKind::Ilcu => vec![
            (0.3, "settle ±2 % after 90 %"),
            (0.3, "overshoot"),
            (1.0, "settle ±2 % after 90 %"),
            (1.0, "overshoot"),
        ],
        _ => vec![],
    }
}

#[test]
fn requirement_outcomes_on_flight_are_as_reported() {
    let p = params("flight");
    for kind in ControllerKind::LOOP_CLOSURE {
        let mut failures = Vec::new();
        for a in [0.3, 1.0, 4.5, 6.0] {
            let r = simulate_step(&p, kind, a).expect("step");
            for c in check_step(&r) {
                if !c.pass {
                    failures.push((a, c.name));
                }
            }
        }
        assert_eq!(failures, reported_failures(kind), "{}", kind.name());
    }
}

#[test]
fn feedback_linearized_leaves_no_large_step_error() {
    // Sec 4.6: with Kfdg fitted to small motions, the thesis' design settled large steps a
    // little short. The disturbance observer takes the stiffness error for a torque and
    // holds against it, so no hand-tuned Kfdg is needed.
    let p = params("flight");
    for a in [4.5, 6.0] {
        let e = (simulate_step(&p, ControllerKind::FeedbackLinearized, a).expect("step").final_value() - a).abs();
        eprintln!("{a}° step: error {e:.4}°");
        assert!(e < 0.01, "{a}°: {e}°");
    }
}

fn rock(e: &Engine) -> f64 {
    e.state()[AXIS_STATES + THETA] * DEG
}

#[test]
fn switching_controllers_while_holding_does_not_kick_the_nozzle() {
    let mut p = params("flight");
    p.torques.motor_firing = false;
    let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::hold(2.0) });
    e.run_until(1.5).expect("settle");
    for (at, kind) in
        [(1.5, ControllerKind::Ilcu), (2.5, ControllerKind::FeedbackLinearized), (3.5, ControllerKind::Flcu)]
    {
        e.run_until(at).expect("run");
        let before = rock(&e);
        e.apply(Event::Controller(kind));
        let mut worst: f64 = 0.0;
        while e.time() < at + 0.8 {
            e.step().expect("step");
            worst = worst.max((rock(&e) - before).abs());
        }
        // The new controller may hold a slightly different angle: it must move there
        // without a kick.
        let shift = (rock(&e) - before).abs();
        eprintln!("switch to {}: settles {shift:.4}° away, largest excursion {worst:.4}°", kind.name());
        assert!(shift < 0.23, "switch to {} shifted the hold by {shift}°", kind.name());
        assert!(worst < shift + 0.02, "switch to {} kicked the nozzle: {worst}° (settles {shift}° away)", kind.name());
    }
}

fn step_with_faults(faults: &[(Transducer, u8, SensorFault)]) -> f64 {
    let mut p = params("flight");
    p.torques.motor_firing = false;
    let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    for (kind, ch, f) in faults {
        e.apply(Event::Transducer { axis: Axis::Rock, kind: *kind, channel: *ch, fault: Some(*f) });
    }
    e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::step(1.0, 0.05) });
    e.run_until(1.0).expect("run");
    rock(&e)
}

#[test]
fn one_failed_transducer_is_voted_out_a_second_degrades_the_loop() {
    let healthy = step_with_faults(&[]);
    for f in [SensorFault::HardOver, SensorFault::FailZero, SensorFault::Stuck] {
        for kind in [Transducer::Position, Transducer::Pressure] {
            let one = step_with_faults(&[(kind, 1, f)]);
            assert_eq!(one.to_bits(), healthy.to_bits(), "one {} {} fault must not show", kind.name(), f.name());
        }
    }
    // Two position channels stuck at zero outvote the good one: the loop never sees the
    // nozzle move, and drives it on toward the stop.
    let two = step_with_faults(&[
        (Transducer::Position, 0, SensorFault::Stuck),
        (Transducer::Position, 2, SensorFault::Stuck),
    ]);
    eprintln!("1° step: healthy {healthy:.3}°, two stuck position channels {two:.3}°");
    assert!((healthy - 1.0).abs() < 0.05 && two > 3.0, "healthy {healthy}, degraded {two}");
}

/// The proportional smoke-test loop `Kp·G_θ` on the linear plant, stable with margin on every
/// configuration. A plain gain sees the nozzle mode near 10 Hz undamped by any filter: its
/// peak stands some 26 dB above the low-frequency line at 10 mA/deg, and the phase passes
/// −180° there, so the margin that counts is at that phase crossover (every crossover, the
/// ones already below 0 dB included: the loop at 10 mA/deg was unstable, 1.4× in 4 s).
#[test]
fn the_proportional_loop_has_margin_on_every_configuration() {
    use tvc_core::control::lcu::{linear_plant, proportional_open_loop};
    for config in ["flight", "pqm1", "pqm1-prime"] {
        let p = params(config);
        let l = proportional_open_loop(&linear_plant(&p), p.lcu.proportional_gain);
        let m = margins(&l, 0.01, 2000.0);
        let worst_gm = m.phase_crossovers.iter().map(|c| c.margin).fold(f64::INFINITY, f64::min);
        let pm = m.gain_crossovers.iter().map(|c| c.margin).fold(f64::INFINITY, f64::min);
        eprintln!("{config}: gain margin {worst_gm:.2} dB at the nozzle mode, phase margin {pm:.1}°");
        assert!(worst_gm >= 6.0 && pm >= 45.0, "{config}: gain margin {worst_gm} dB, phase margin {pm}°");
        assert!(is_stable(&linear_closed_loop(&p, ControllerKind::Proportional).expect("closed")), "{config}");
    }
}

/// The nonlinear model under the proportional loop agrees with the linear margin: a 1° pitch
/// step held 8 s on every configuration climbs toward its command while whatever the step
/// set ringing at the nozzle mode dies away (at 10 mA/deg the PQM-1' stand held a 1.1°
/// peak-to-peak 10 Hz oscillation and flight grew one 1.41× in 4 s).
#[test]
fn the_proportional_loop_holds_a_step_without_oscillating() {
    let pitch = tvc_core::telemetry::column("pitch_deg").expect("column");
    for config in ["flight", "pqm1", "pqm1-prime"] {
        let p = params(config);
        let gain = p.lcu.proportional_gain;
        let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::Proportional));
        e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::hold(1.0) });
        let mut series = Vec::new();
        while e.time() < 8.0 - 1e-9 {
            e.run_until(e.time() + 0.005).expect("runs");
            series.push(e.sample(e.time()).values()[pitch]);
        }
        // The ringing in each second: each 5 ms sample against the mean of the 105 ms about
        // it (a 10 Hz period), the slow climb taken out.
        let ringing = |from: f64| {
            let k = (from / 0.005) as usize;
            series[k..k + 200].windows(21).map(|w| (w[10] - w.iter().sum::<f64>() / 21.0).abs()).fold(0.0, f64::max)
        };
        let (early, late) = (ringing(2.0), ringing(7.0));
        assert!(late < 0.5 * early || late < 1e-3, "{config}: ringing {early}° at 2–3 s, {late}° at 7–8 s");
        assert!(late < 0.05, "{config}: {late}° of ringing after 7 s");
        // Climbing toward the command, as the loop's 0.026 Hz crossover says (a 6 s lag).
        let last = *series.last().expect("samples");
        assert!(last > 0.1 && last < 1.05, "{config}: pitch {last}° after 8 s at {gain} mA/deg");
    }
}
