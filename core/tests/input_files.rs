//! Bad input gets an error naming the file, the line and the field, never a panic; the
//! shipped files load and carry the values of App. A and the model-decisions errata.
//!
//! Each broken file in `tests/invalid_params/` and `tests/invalid_scenarios/` states on its
//! first line (`# expect: …`) a fragment the error message must contain.

use std::path::{Path, PathBuf};

use tvc_core::model::plant::Plant;
use tvc_core::params::EMBEDDED;
use tvc_core::{Params, Scenario};

fn fixtures(dir: &str) -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(dir);
    let mut out: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .expect("fixture dir")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("read");
            let expect =
                text.lines().next().and_then(|l| l.strip_prefix("# expect: ")).expect("# expect: line").to_string();
            (p, expect)
        })
        .collect();
    out.sort();
    out
}

fn check<T: std::fmt::Debug, E: std::fmt::Display>(path: &Path, expect: &str, result: Result<T, E>) {
    let name = path.file_name().and_then(|n| n.to_str()).expect("name");
    let message = match result {
        Ok(v) => panic!("{name} should not load: {v:?}"),
        Err(e) => e.to_string(),
    };
    assert!(message.contains(name), "{name}: the message must name the file: {message}");
    assert!(message.contains(expect), "{name}: expected `{expect}` in: {message}");
    let after = message.split_once(&format!("{name}:")).map(|(_, rest)| rest).unwrap_or("");
    assert!(after.starts_with(|c: char| c.is_ascii_digit()), "{name}: the message must give a line: {message}");
    eprintln!("{message}");
}

#[test]
fn broken_parameter_files_are_reported_with_file_line_and_field() {
    let cases = fixtures("tests/invalid_params");
    assert!(cases.len() >= 5);
    for (path, expect) in cases {
        check(&path, &expect, Params::load(&path));
    }
}

#[test]
fn broken_scenarios_are_reported_with_file_line_and_field() {
    let cases = fixtures("tests/invalid_scenarios");
    assert!(cases.len() >= 5);
    for (path, expect) in cases {
        check(&path, &expect, Scenario::load(&path));
    }
}

#[test]
fn every_shipped_configuration_and_scenario_loads() {
    for (name, _) in EMBEDDED {
        Params::embedded(name).unwrap_or_else(|e| panic!("{e}"));
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/params").join(format!("{name}.toml"));
        Params::load(&path).unwrap_or_else(|e| panic!("{e}"));
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut n = 0;
    for entry in std::fs::read_dir(dir).expect("scenarios") {
        let p = entry.expect("entry").path();
        Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
        n += 1;
    }
    assert!(n >= 4);
}

#[test]
fn derived_values_match_the_model_decisions_table() {
    let flight = Params::embedded("flight").expect("flight");
    // Errata: series compliance 1/(1/K1 + 1/K3 + 1/K4) = 370,934 lbf/in.
    assert!((flight.compliance.ke() - 370_934.0).abs() < 1.0, "Ke {}", flight.compliance.ke());
    let plant = Plant::new(&flight);
    // Eq 3.6: K2 = 742,810 lbf/in.
    assert!((plant.parts.actuator.oil_stiffness() - 742_810.0).abs() < 50.0);
    // Eq 3.16: Kq = CO·WS·sqrt(3200) = 6,559 cis/in.
    assert!((plant.parts.orifice.k0 * 3200f64.sqrt() - 6559.0).abs() < 1.0);
    // Eqs 2.11-2.14 (with the 2.14 erratum): L = 53.883 in.
    let g = tvc_core::model::nozzle::Geometry {
        arx: flight.nozzle.arx,
        ary: flight.nozzle.ary,
        atx: flight.nozzle.atx,
        aty: flight.nozzle.aty,
    };
    assert!((g.thesis_arm() - 53.883).abs() < 0.005, "L {}", g.thesis_arm());
    // GHU 135 cis as a nozzle rate: 5.84 deg/s.
    let ghu = Params::embedded("pqm1").expect("pqm1");
    let rate = ghu.supply.ghu.flow / (ghu.piston.area * ghu.nozzle.arm_length) * 180.0 / std::f64::consts::PI;
    assert!((rate - 5.84).abs() < 0.01, "{rate}");
    // The droop lines fall to zero at 1.2·QG.
    for u in [flight.supply.hpu, flight.supply.ghu] {
        assert!((u.pressure + u.droop * 0.2 * u.flow).abs() < 5.0);
    }
}
