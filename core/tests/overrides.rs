//! `--set` and a scenario's `set`: the configuration changed for one run, checked as the
//! file is, and carried by a saved run so that it replays on the same parameters.

use std::path::{Path, PathBuf};

use tvc_core::{Opening, Override, Scenario, Session};

fn dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tvc-overrides-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("dir");
    d
}

const SCENARIO: &str = "name = \"pitch step\"\nparams = \"flight\"\ncontroller = \"flcu\"\nduration = 1.0\n\n\
                        [[events]]\nt = 0.1\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 1.0\n";

#[test]
fn a_scenario_sets_its_configuration_and_a_saved_run_carries_it() {
    let d = dir("saved");
    let path = d.join("step.toml");
    std::fs::write(&path, format!("set = [\"params.supply.hpu.flow=300\"]\n{SCENARIO}")).expect("write");
    let s = Scenario::load(&path).expect("loads");
    assert_eq!(s.params.supply.hpu.flow, 300.0);
    assert_eq!(s.params.set, ["supply.hpu.flow=300"]);
    // The command line's come after the file's, and win.
    let cli: Override = "params.supply.hpu.flow=250".parse().expect("override");
    let both = Scenario::load_with(&path, &[cli]).expect("loads");
    assert_eq!(both.params.supply.hpu.flow, 250.0);
    // A session on it, saved, names the same overrides and replays on the same parameters.
    let mut session = Session::from_scenario(&both);
    session.run_headless(0.5).expect("runs");
    let saved = d.join("saved.toml");
    session.save_scenario(&saved).expect("save");
    let text = std::fs::read_to_string(&saved).expect("read");
    assert!(text.contains("set = [\"params.supply.hpu.flow=300\", \"params.supply.hpu.flow=250\"]"), "{text}");
    let again = Scenario::load(&saved).expect("the saved run loads");
    assert_eq!(again.params, both.params);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_configuration_opened_with_set_saves_it_too() {
    let d = dir("config");
    let set: Override = "params.supply.hpu.pressure=3000".parse().expect("override");
    let opening = Opening::resolve_with(Some("flight"), None, "flight", &[set]).expect("opens");
    let mut session = opening.session(false);
    session.run_headless(0.2).expect("runs");
    let saved = d.join("saved.toml");
    session.save_scenario(&saved).expect("save");
    let again = Scenario::load(&saved).expect("loads");
    assert_eq!(again.params.supply.hpu.pressure, 3000.0);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_set_is_refused_with_its_file_line_and_field() {
    let d = dir("bad");
    for (set, says) in [
        ("set = [\"duration=3\"]", "set[0]"),
        ("set = [\"params.supply.hpu.flow=-1\"]", "supply.hpu.flow"),
        ("set = [\"params.supply.hpu.no_such=1\"]", "no_such"),
        ("set = [\"flow\"]", "set[0]"),
    ] {
        let path = d.join("bad.toml");
        std::fs::write(&path, format!("{set}\n{SCENARIO}")).expect("write");
        let e = Scenario::load(&path).expect_err(set).to_string();
        assert!(e.contains("bad.toml") && e.contains(says), "{set}: {e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn every_shipped_scenario_loads_as_before_without_set() {
    let assets = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    for entry in std::fs::read_dir(assets).expect("assets") {
        let path = entry.expect("entry").path();
        if path.extension().is_some_and(|e| e == "toml") {
            let s = Scenario::load(&path).expect("loads");
            assert!(s.params.set.is_empty(), "{}", path.display());
        }
    }
}
