//! The default scheme and step the scheme study chose (RK4 with the current on a first-order
//! hold, 200 µs) and the thesis' engine it replaced (RK4, the current held, 50 µs) keep the
//! nozzle angle within 0.005° of RK4 at 5 µs on every shipped scenario (the bar).
//! docs/accuracy.md has the figures for every controller
//! (`cargo run --release -p tvc-core --example scheme_study`).

use std::path::{Path, PathBuf};

use tvc_core::DEFAULT_DT;
use tvc_core::Scenario;
use tvc_core::Scheme;
use tvc_core::analysis::accuracy::{compare, telemetry};

fn scenarios() -> Vec<(PathBuf, Scenario)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut paths: Vec<PathBuf> =
        std::fs::read_dir(dir).expect("scenarios").map(|e| e.expect("entry").path()).collect();
    paths.sort();
    paths.into_iter().map(|p| (p.clone(), Scenario::load(&p).unwrap_or_else(|e| panic!("{e}")))).collect()
}

/// Worst angle difference, deg, of `s` run at `scheme` and `dt` against RK4 at 5 µs.
fn worst_angle(s: &Scenario, scheme: Scheme, dt: f64) -> f64 {
    let (mut run, mut reference) = (s.clone(), s.clone());
    (run.scheme, run.dt) = (scheme, dt);
    (reference.scheme, reference.dt) = (Scheme::Rk4, 5e-6);
    let name = &s.name;
    let a = telemetry(&run).unwrap_or_else(|h| panic!("{name}: {h}"));
    let b = telemetry(&reference).unwrap_or_else(|h| panic!("{name}: {h}"));
    let c = compare(&a, &b, dt, 5e-6);
    assert!(c.samples > 100, "{name}: {} samples compared", c.samples);
    eprintln!("{name} ({scheme}, {} µs): {:.2e} deg, {:.1} psi", dt * 1e6, c.angle_deg, c.dp_psi);
    c.angle_deg
}

#[test]
fn default_scheme_and_step_are_within_0_005_deg_of_rk4_at_5_us() {
    for (path, s) in scenarios() {
        assert_eq!(
            (s.scheme, s.dt),
            (Scheme::default(), DEFAULT_DT),
            "{}: shipped scenarios use the default",
            path.display()
        );
        let worst = worst_angle(&s, s.scheme, s.dt);
        assert!(worst < 0.005, "{}: angle differs by {worst} deg", path.display());
    }
}

#[test]
fn the_thesis_engine_rk4_at_50_us_stays_within_the_bar() {
    for (path, s) in scenarios() {
        let worst = worst_angle(&s, Scheme::Rk4, 50e-6);
        assert!(worst < 0.005, "{}: angle differs by {worst} deg", path.display());
    }
}
