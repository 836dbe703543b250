//! Diagnostic: the feedback-linearized controller's current at hold, at three engine steps and
//! with a 20× faster servovalve (docs/controllers.md):
//! `cargo run --release -p tvc-core --example flp_dither`.
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Params, Waveform};
fn dither(p: Params, label: &str, dt: f64) {
    let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::FeedbackLinearized).dt(dt));
    e.apply(Event::Command { channel: Channel::Rock, waveform: Waveform::hold(1.0) });
    e.run_until(1.0).expect("run");
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for _ in 0..(0.1 / dt) as usize {
        e.step().expect("s");
        let s = e.sample(e.time());
        lo = lo.min(s.rock_ic_ma);
        hi = hi.max(s.rock_ic_ma);
    }
    let s = e.sample(e.time());
    println!("{label}: current range [{lo:.1}, {hi:.1}] mA, rock {:.4}", s.rock_deg);
}
fn main() {
    let mut p = Params::embedded("flight").expect("p");
    p.torques.motor_firing = false;
    dither(p.clone(), "thesis 50 us", 50e-6);
    dither(p.clone(), "thesis 20 us", 20e-6);
    dither(p.clone(), "thesis 5 us", 5e-6);
    let mut q = p.clone();
    q.servovalve.time_constant = 0.00005;
    q.servovalve.drive_area = 0.3068 / 20.0;
    dither(q, "fast servovalve", 50e-6);
    let mut q = p.clone();
    q.servovalve.flow_threshold = 0.0;
    dither(q, "no threshold", 50e-6);
}
