//! The default scheme and step the scheme study chose (RK4 with the current on a first-order
//! hold, 200 µs) and the thesis' engine it replaced (RK4, the current held, 50 µs) keep the
//! nozzle angle within 0.005° of RK4 at 5 µs on every shipped scenario (the bar).
//! docs/accuracy.md has the figures for every controller
//! (`cargo run --release -p tvc-core --example scheme_study`).

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use tvc_core::DEFAULT_DT;
use tvc_core::Scenario;
use tvc_core::Scheme;
use tvc_core::analysis::accuracy::{compare, telemetry};
use tvc_core::telemetry::Sample;

/// Every shipped scenario with its reference: run with RK4 at 5 µs, the slowest run of the
/// suite (about 90 s of simulated time in all), so computed once for both tests.
fn references() -> &'static [(PathBuf, Scenario, Vec<Sample>)] {
    static REFERENCES: OnceLock<Vec<(PathBuf, Scenario, Vec<Sample>)>> = OnceLock::new();
    REFERENCES.get_or_init(|| {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
        let mut paths: Vec<PathBuf> =
            std::fs::read_dir(dir).expect("scenarios").map(|e| e.expect("entry").path()).collect();
        paths.sort();
        paths
            .into_iter()
            .map(|p| {
                let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
                let mut reference = s.clone();
                (reference.scheme, reference.dt) = (Scheme::Rk4, 5e-6);
                let b = telemetry(&reference).unwrap_or_else(|h| panic!("{}: {h}", s.name));
                (p, s, b)
            })
            .collect()
    })
}

/// Worst angle difference, deg, of `s` run at `scheme` and `dt` against its `reference`.
fn worst_angle(s: &Scenario, reference: &[Sample], scheme: Scheme, dt: f64) -> f64 {
    let mut run = s.clone();
    (run.scheme, run.dt) = (scheme, dt);
    let name = &s.name;
    let a = telemetry(&run).unwrap_or_else(|h| panic!("{name}: {h}"));
    let c = compare(&a, reference, dt, 5e-6);
    assert!(c.samples > 100, "{name}: {} samples compared", c.samples);
    eprintln!("{name} ({scheme}, {} µs): {:.2e} deg, {:.1} psi", dt * 1e6, c.angle_deg, c.dp_psi);
    c.angle_deg
}

#[test]
fn default_scheme_and_step_are_within_0_005_deg_of_rk4_at_5_us() {
    for (path, s, reference) in references() {
        assert_eq!(
            (s.scheme, s.dt),
            (Scheme::default(), DEFAULT_DT),
            "{}: shipped scenarios use the default",
            path.display()
        );
        let worst = worst_angle(s, reference, s.scheme, s.dt);
        assert!(worst < 0.005, "{}: angle differs by {worst} deg", path.display());
    }
}

#[test]
fn the_thesis_engine_rk4_at_50_us_stays_within_the_bar() {
    for (path, s, reference) in references() {
        let worst = worst_angle(s, reference, Scheme::Rk4, 50e-6);
        assert!(worst < 0.005, "{}: angle differs by {worst} deg", path.display());
    }
}
