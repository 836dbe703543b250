//! The structural-mode study of `docs/structural-mode.md`: does a flexible nozzle mode near
//! 27 Hz make the FLCU, with the thesis' gains, show the 27 Hz current oscillation measured
//! on the PQM-1' 10 Hz, 0.36° rock sine (Fig 3-13), and how do the margins change?
//! `cargo run --release -p tvc-core --example structural_mode`.

use std::f64::consts::TAU;

use tvc_core::control::lcu::{analysed_loops, linear_closed_loop};
use tvc_core::linear::frequency::{is_stable, margins};
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Params, Waveform};

/// Amplitude of the `f` Hz component of `x` sampled every `dt` (whole periods assumed).
fn amplitude(x: &[f64], dt: f64, f: f64) -> f64 {
    let (mut s, mut c) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let w = TAU * f * k as f64 * dt;
        s += v * w.sin();
        c += v * w.cos();
    }
    2.0 * s.hypot(c) / x.len() as f64
}

/// The rock current over 2 s of the 10 Hz, 0.36° rock sine after 3 s (time for an unstable
/// mode to grow to what bounds it), every step.
fn rock_current(p: &Params) -> (Vec<f64>, f64) {
    let mut e = Engine::new(EngineConfig::new(p.clone()).controller(ControllerKind::Flcu));
    e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::sine(0.36, 10.0, 0.0) });
    e.run_until(3.0).expect("settle");
    let mut i = Vec::new();
    while e.time() < 5.0 - 1e-9 {
        e.step().expect("step");
        i.push(e.currents()[1]);
    }
    (i, e.dt())
}

/// The FLCU closed loop's structural pair (the one between 15 and 45 Hz nearest the
/// structure's own frequency), as (Hz, ζ).
fn structural_pair(p: &Params) -> (f64, f64) {
    let cl = linear_closed_loop(p, ControllerKind::Flcu).expect("closed loop");
    let s = cl
        .poles()
        .into_iter()
        .filter(|s| s.im > 0.0 && (15.0..45.0).contains(&(s.norm() / TAU)))
        .min_by(|a, b| (-a.re / a.norm()).total_cmp(&(-b.re / b.norm())))
        .expect("a structural pair");
    (s.norm() / TAU, -s.re / s.norm())
}

/// The fixed-base frequency that puts the closed-loop structural pair at `target` Hz
/// (secant on the frequency).
fn tune(p: &mut Params, target: f64) {
    let (mut f0, mut f1) = (target, 0.9 * target);
    p.structure.frequency = f0;
    let mut g0 = structural_pair(p).0 - target;
    for _ in 0..30 {
        p.structure.frequency = f1;
        let g1 = structural_pair(p).0 - target;
        if g1.abs() < 1e-4 {
            break;
        }
        let f2 = f1 - g1 * (f1 - f0) / (g1 - g0);
        (f0, g0, f1) = (f1, g1, f2);
    }
}

fn main() {
    let base = Params::embedded("pqm1-prime").expect("pqm1-prime");
    println!(
        "| modal inertia Jm (in·lbf·s²) | ζ | held frequency (Hz) | FLCU inner GM / PM | FLCU outer GM / PM | linear closed loop | structural pair in closed loop | current at 10 Hz (mA) | at 27 Hz (mA) | largest non-harmonic 15–45 Hz (mA at Hz) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut cases = vec![(false, 0.0, 0.0)];
    for jm in [5_000.0, 20_000.0, 50_000.0] {
        for zeta in [0.005, 0.01, 0.02, 0.05] {
            cases.push((true, jm, zeta));
        }
    }
    for (on, jm, zeta) in cases {
        let mut p = base.clone();
        p.structure.enabled = on;
        if on {
            p.structure.modal_inertia = jm;
            p.structure.damping = zeta;
            tune(&mut p, 27.0);
        }
        let loops = analysed_loops(&p);
        let m = |name: &str| {
            let l = loops.iter().find(|l| l.name == name).expect("loop");
            let m = margins(&l.open_loop, 0.01, 2000.0);
            format!("{:.2} dB / {:.1}°", m.gain_margin_db, m.phase_margin_deg)
        };
        let cl = linear_closed_loop(&p, ControllerKind::Flcu).expect("closed loop");
        let pair = if on {
            let (f, z) = structural_pair(&p);
            format!("{f:.2} Hz, ζ {z:.4}")
        } else {
            "—".into()
        };
        let (i, dt) = rock_current(&p);
        let (f_best, a_best) = (30..=90)
            .map(|k| f64::from(k) * 0.5)
            .filter(|f| (f % 10.0).abs() > 0.25 && (f % 10.0 - 10.0).abs() > 0.25)
            .map(|f| (f, amplitude(&i, dt, f)))
            .fold((0.0, 0.0), |b, x| if x.1 > b.1 { x } else { b });
        println!(
            "| {} | {} | {} | {} | {} | {} | {} | {:.2} | {:.3} | {:.3} at {:.1} |",
            if on { format!("{jm:.0}") } else { "mode off".into() },
            if on { format!("{zeta}") } else { "—".into() },
            if on { format!("{:.2}", p.structure.frequency) } else { "—".into() },
            m("FLCU inner pressure loop"),
            m("FLCU outer position loop"),
            if is_stable(&cl) { "stable" } else { "UNSTABLE" },
            pair,
            amplitude(&i, dt, 10.0),
            amplitude(&i, dt, 27.0),
            a_best,
            f_best
        );
    }
}
