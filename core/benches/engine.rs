//! Engine speed in simulated seconds per wall second.
//!
//! Each iteration advances a long-running engine by 0.1 s of simulated time, and the
//! throughput is declared as the simulated microseconds of that iteration, so criterion's
//! `thrpt` in Melem/s reads directly as simulated seconds per wall second (× real time).
//!
//! `cargo bench -p tvc-core --bench engine`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tvc_core::Scheme;
use tvc_core::{Channel, ControllerKind, Engine, EngineConfig, Event, Params, Waveform};

const SLICE: f64 = 0.1;

fn bench_slice(c: &mut Criterion, name: &str, mut engine: Engine) {
    let mut group = c.benchmark_group("engine");
    group.throughput(Throughput::Elements((SLICE * 1e6) as u64));
    group.bench_function(name, |b| {
        b.iter(|| {
            let t = engine.time() + SLICE;
            engine.run_until(t).expect("no divergence");
        });
    });
    group.finish();
}

/// The thesis' engine (RK4, current held, 50 µs) and the default (RK4, first-order hold,
/// 200 µs): the benchmarks run both.
const SCHEMES: [(Scheme, f64, &str); 2] =
    [(Scheme::Rk4, 50e-6, "rk4 50 us"), (Scheme::Rk4Foh, 200e-6, "rk4-foh 200 us")];

fn one_axis_open_loop(c: &mut Criterion) {
    for (scheme, dt, label) in SCHEMES {
        let params = Params::embedded("pqm1-prime").expect("params");
        let mut config = EngineConfig::new(params).controller(ControllerKind::OpenLoop).scheme(scheme).dt(dt);
        config.tilt_only = true;
        let mut e = Engine::new(config);
        e.apply(Event::Command { channel: Channel::TiltCurrent, waveform: Waveform::sine(4.0, 2.0, 0.0) });
        bench_slice(c, &format!("one axis, open loop, {label}"), e);
    }
}

fn two_axes_flight_proportional(c: &mut Criterion) {
    for (scheme, dt, label) in SCHEMES {
        let params = Params::embedded("flight").expect("params");
        let config = EngineConfig::new(params).controller(ControllerKind::Proportional).scheme(scheme).dt(dt);
        let mut e = Engine::new(config);
        e.apply(Event::MotorTime(20.0));
        e.apply(Event::Command { channel: Channel::Pitch, waveform: Waveform::sine(1.0, 1.0, 0.0) });
        e.apply(Event::Command { channel: Channel::Yaw, waveform: Waveform::square(0.5, 0.5, 0.0) });
        bench_slice(c, &format!("two axes, flight, proportional, {label}"), e);
    }
}

criterion_group!(benches, one_axis_open_loop, two_axes_flight_proportional);
criterion_main!(benches);
