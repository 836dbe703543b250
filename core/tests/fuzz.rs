//! Seeded property run over the scenario and parameter parsers and the command language
//! (the long run is `cargo run --release -p tvc-core --example fuzz -- 1000000`): no panic,
//! every refused file names its line, every refused command says why in words, and every
//! session the console accepted saves and replays to the same state bit for bit.

use crate::common;

use common::fuzz::{Gen, parameters, scenarios, sessions, shipped_scenarios, trigger_chains};

#[test]
fn mutated_scenario_files_are_refused_with_a_line_or_run() {
    let seeds = shipped_scenarios();
    assert!(seeds.len() >= 10);
    let t = scenarios(&mut Gen::new(8), &seeds, 3_000, true).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.accepted > 100 && t.refused > 100, "both sides exercised: {t:?}");
}

#[test]
fn mutated_parameter_files_are_refused_with_a_line() {
    let seed = tvc_core::params::EMBEDDED.iter().find(|(n, _)| *n == "flight").map(|(_, t)| *t).expect("flight");
    let t = parameters(&mut Gen::new(10), seed, 3_000).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.accepted > 50 && t.refused > 500, "both sides exercised: {t:?}");
}

#[test]
fn hostile_command_sessions_never_panic_and_replay_from_their_save() {
    let t = sessions(&mut Gen::new(12), 300, &std::env::temp_dir(), true).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.accepted > 100 && t.refused > 300, "both sides exercised: {t:?}");
}

#[test]
fn random_trigger_chains_end_within_their_bound() {
    let (t, slowest) = trigger_chains(&mut Gen::new(14), 300).unwrap_or_else(|e| panic!("{e}"));
    assert!(t.accepted > 30 && t.refused > 30, "both sides exercised: {t:?}");
    assert!(slowest < common::fuzz::CHAIN_BOUND);
}
