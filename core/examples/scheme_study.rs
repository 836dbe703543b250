//! The integration-scheme study of `docs/accuracy.md` ("Schemes"): every shipped scenario,
//! run with every controller it can take (open-loop scenarios open loop, the others with each
//! closed loop), at each candidate scheme and step, against a 5 µs RK4 reference; then the
//! largest step at which each scheme still runs every scenario without a halt.
//!
//! `cargo run --release -p tvc-core --example scheme_study [-- --quick]`
//!
//! `--quick` takes the five non-lesson scenarios only.

use std::path::Path;
use std::time::Instant;

use rayon::prelude::*;
use tvc_core::Scheme;
use tvc_core::analysis::accuracy::{compare, telemetry};
use tvc_core::{ControllerKind, Scenario};

const REFERENCE_DT: f64 = 5e-6;
const CANDIDATES: [(Scheme, f64); 10] = [
    (Scheme::Rk4, 50e-6),
    (Scheme::Rk4, 100e-6),
    (Scheme::Rk4, 200e-6),
    (Scheme::Rk4Foh, 50e-6),
    (Scheme::Rk4Foh, 100e-6),
    (Scheme::Rk4Foh, 125e-6),
    (Scheme::Rk4Foh, 200e-6),
    (Scheme::Heun, 50e-6),
    (Scheme::HeunFoh, 50e-6),
    (Scheme::HeunFoh, 100e-6),
];
const STABILITY_STEPS: [f64; 8] = [100e-6, 125e-6, 200e-6, 250e-6, 500e-6, 1e-3, 2e-3, 5e-3];

/// A case's name, controller, and per candidate its worst angle error (deg), worst
/// pressure-difference error (psi) and speed (simulated s per wall s), or `None` if it halted.
type Row = (String, ControllerKind, Vec<Option<(f64, f64, f64)>>);

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut paths: Vec<_> = std::fs::read_dir(dir).expect("scenarios").map(|e| e.expect("entry").path()).collect();
    paths.sort();
    let mut cases = Vec::new();
    for p in &paths {
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("?").trim_end_matches(".toml").to_string();
        if quick && name.starts_with("lesson") {
            continue;
        }
        let s = Scenario::load(p).unwrap_or_else(|e| panic!("{e}"));
        let controllers: Vec<ControllerKind> = if s.controller == ControllerKind::OpenLoop {
            vec![ControllerKind::OpenLoop]
        } else {
            ControllerKind::ALL.into_iter().filter(|k| *k != ControllerKind::OpenLoop).collect()
        };
        for k in controllers {
            let mut s = s.clone();
            s.controller = k;
            cases.push((name.clone(), s));
        }
    }
    eprintln!("{} cases × {} candidates, reference RK4 at 5 µs", cases.len(), CANDIDATES.len());
    // Per case: the worst angle and pressure error of each candidate (None: it halted).
    let rows: Vec<Row> = cases
        .par_iter()
        .map(|(name, s)| {
            let run = |scheme: Scheme, dt: f64| {
                let mut c = s.clone();
                c.scheme = scheme;
                c.dt = dt;
                let start = Instant::now();
                telemetry(&c).ok().map(|t| (t, c.duration / start.elapsed().as_secs_f64()))
            };
            let (reference, _) = run(Scheme::Rk4, REFERENCE_DT).expect("the reference runs");
            let errors = CANDIDATES
                .iter()
                .map(|&(scheme, dt)| {
                    run(scheme, dt).map(|(t, speed)| {
                        let c = compare(&t, &reference, dt, REFERENCE_DT);
                        (c.angle_deg, c.dp_psi, speed)
                    })
                })
                .collect();
            eprintln!("done: {name} {:?}", s.controller);
            (name.clone(), s.controller, errors)
        })
        .collect();

    println!("## Worst error against RK4 at 5 µs, per scenario and controller (angle deg / ΔP psi)\n");
    let head: Vec<String> = CANDIDATES.iter().map(|(s, dt)| format!("{s} {:.0} µs", dt * 1e6)).collect();
    println!("| scenario | controller | {} |", head.join(" | "));
    println!("|---|---|{}", "---|".repeat(CANDIDATES.len()));
    for (name, k, errors) in &rows {
        let cells: Vec<String> =
            errors.iter().map(|e| e.map_or("halted".to_string(), |(a, p, _)| format!("{a:.1e} / {p:.1}"))).collect();
        println!("| {name} | {} | {} |", k.name(), cells.join(" | "));
    }
    println!("\n## Worst over every case, and the run speed (median simulated s per wall s)\n");
    println!("| scheme | step | worst angle (deg) | worst ΔP (psi) | within 0.005° | halted | median speed |");
    println!("|---|---|---|---|---|---|---|");
    for (j, (scheme, dt)) in CANDIDATES.iter().enumerate() {
        let done: Vec<(f64, f64, f64)> = rows.iter().filter_map(|r| r.2[j]).collect();
        let worst_a = done.iter().map(|e| e.0).fold(0.0, f64::max);
        let worst_p = done.iter().map(|e| e.1).fold(0.0, f64::max);
        let mut speeds: Vec<f64> = done.iter().map(|e| e.2).collect();
        speeds.sort_by(f64::total_cmp);
        let median = speeds.get(speeds.len() / 2).copied().unwrap_or(f64::NAN);
        let within = rows.iter().filter(|r| r.2[j].is_some_and(|e| e.0 <= 0.005)).count();
        println!(
            "| {scheme} | {:.0} µs | {worst_a:.2e} | {worst_p:.1} | {within} of {} | {} | {median:.0}× |",
            dt * 1e6,
            rows.len(),
            rows.len() - done.len()
        );
    }
    println!("\n## Stability: the steps at which some case halts\n");
    println!("| scheme | runs every case at | first step with a halt |");
    println!("|---|---|---|");
    for scheme in Scheme::ALL {
        let mut last_ok = None;
        let mut first_bad = None;
        for dt in STABILITY_STEPS {
            let halts = cases.par_iter().filter(|(_, s)| {
                let mut c = s.clone();
                c.scheme = scheme;
                c.dt = dt;
                telemetry(&c).is_err()
            });
            let n = halts.count();
            if n == 0 {
                last_ok = Some(dt);
            } else {
                first_bad = Some((dt, n));
                break;
            }
        }
        println!(
            "| {scheme} | {} | {} |",
            last_ok.map_or("—".to_string(), |d| format!("{:.0} µs", d * 1e6)),
            first_bad.map_or("none up to 5 ms".to_string(), |(d, n)| format!("{:.0} µs ({n} cases)", d * 1e6))
        );
    }
}
