//! Prints the step-size study of `docs/accuracy.md` for every shipped scenario:
//! `cargo run --release -p tvc-core --example accuracy_study`.

use std::path::Path;

use tvc_core::Scenario;
use tvc_core::analysis::accuracy::compare_steps;

fn main() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut paths: Vec<_> = std::fs::read_dir(dir).expect("scenarios").map(|e| e.expect("entry").path()).collect();
    paths.sort();
    println!("| scenario | step | reference | samples | max Δangle (deg) | max Δ(P1−P2) (psi) | max Δspool (in) |");
    println!("|---|---|---|---|---|---|---|");
    for p in paths {
        let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
        for dt in [50e-6, 100e-6] {
            let mut s = s.clone();
            s.dt = dt;
            match compare_steps(&s, 10) {
                Ok(c) => println!(
                    "| {} | {:.0} µs | {:.0} µs | {} | {:.2e} | {:.3} | {:.2e} |",
                    p.file_name().and_then(|n| n.to_str()).unwrap_or("?"),
                    c.dt * 1e6,
                    c.fine_dt * 1e6,
                    c.samples,
                    c.angle_deg,
                    c.dp_psi,
                    c.spool_in
                ),
                Err(h) => println!("| {} | {:.0} µs | — | — | diverged: {h} | | |", p.display(), dt * 1e6),
            }
        }
    }
}
