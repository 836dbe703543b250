//! The long fuzz run: `cargo run --release -p tvc-core --example fuzz -- [N] [SEED]` feeds N
//! hostile inputs of each kind (mutated scenario files, mutated parameter files, command
//! lines, random trigger chains) through the parsers, the command language and the engine,
//! and prints what was accepted and refused and how long it took. Any panic, a refusal without a line, or a session that does
//! not replay from its save stops it with the seed and the input.

#[path = "../tests/common/fuzz.rs"]
#[allow(dead_code)]
mod fuzz;

use fuzz::{Gen, Tally, parameters, scenarios, sessions, shipped_scenarios, trigger_chains};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(1_000_000);
    let seed: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let seeds = shipped_scenarios();
    let flight = tvc_core::params::EMBEDDED.iter().find(|(n, _)| *n == "flight").map_or("", |(_, t)| *t);
    let report = |what: &str, t: Tally, wall: f64| {
        println!(
            "{what:28} {:>9} inputs  {:>9} accepted  {:>9} refused  {wall:7.1} s  ({:.0} per s)",
            t.inputs,
            t.accepted,
            t.refused,
            t.inputs as f64 / wall.max(1e-9)
        );
    };
    let mut g = Gen::new(seed);
    let start = std::time::Instant::now();
    let t = scenarios(&mut g, &seeds, n, false).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    report("scenario files", t, start.elapsed().as_secs_f64());
    let start = std::time::Instant::now();
    let t = parameters(&mut g, flight, n).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    report("parameter files", t, start.elapsed().as_secs_f64());
    // Command lines in sessions of up to eight; a thousandth of them stepped, saved and
    // replayed (each replay simulates its session again).
    let start = std::time::Instant::now();
    let mut t = Tally::default();
    while t.inputs < n as u64 {
        t.add(sessions(&mut g, 1_000, &std::env::temp_dir(), false).unwrap_or_else(|e| panic!("seed {seed}: {e}")));
        t.add(sessions(&mut g, 2, &std::env::temp_dir(), true).unwrap_or_else(|e| panic!("seed {seed}: {e}")));
    }
    report("command lines", t, start.elapsed().as_secs_f64());
    let start = std::time::Instant::now();
    let (t, slowest) = trigger_chains(&mut g, n).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    report("trigger chains", t, start.elapsed().as_secs_f64());
    println!("slowest trigger chain: {:.3} s (bound {} s)", slowest, fuzz::CHAIN_BOUND);
}
