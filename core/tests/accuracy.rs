//! The default 50 µs step keeps the nozzle angle within 0.005° of a 5 µs step on every
//! shipped scenario (the accuracy bar; docs/accuracy.md has the figures).

use std::path::Path;

use tvc_core::Scenario;
use tvc_core::analysis::accuracy::compare_steps;
use tvc_core::sim::engine::DEFAULT_DT;

#[test]
fn default_step_is_within_0_005_deg_of_a_ten_times_smaller_step() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    for entry in std::fs::read_dir(dir).expect("scenarios") {
        let path = entry.expect("entry").path();
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(s.dt, DEFAULT_DT, "{}: shipped scenarios use the default step", path.display());
        let c = compare_steps(&s, 10).unwrap_or_else(|h| panic!("{}: {h}", path.display()));
        eprintln!("{}: {c:?}", path.display());
        assert!(c.samples > 100);
        assert!(c.angle_deg < 0.005, "{}: angle differs by {} deg", path.display(), c.angle_deg);
    }
}
