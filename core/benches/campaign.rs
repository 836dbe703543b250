//! Fault-campaign throughput: runs per second on one core and on two, and what one run costs.
//!
//! Each iteration runs a campaign of every malfunction the engine knows, struck at four
//! moments of the 1.5 s flight sine under the FLCU (20 × 4 = 80 runs, and the four healthy
//! twins), so criterion's `thrpt` reads in runs per second; the one-core and two-core groups
//! give the parallel efficiency. The default campaign (20 times × three controllers, 1,200
//! runs) is timed with the command in docs/performance.md.
//!
//! `cargo bench -p tvc-core --bench campaign`

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tvc_core::ControllerKind;
use tvc_core::Scenario;
use tvc_core::analysis::campaign::{self, Plan};
use tvc_core::analysis::sweep;

fn plan() -> Plan {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml");
    let scenario = Scenario::load(&path).expect("the study scenario");
    Plan {
        scenario,
        faults: campaign::every_fault(false),
        times: vec![0.2, 0.5, 0.8, 1.1],
        controllers: vec![ControllerKind::Flcu],
    }
}

fn runs_per_second(c: &mut Criterion) {
    let plan = plan();
    let runs = plan.cases().len() as u64;
    let mut group = c.benchmark_group("campaign");
    group.sample_size(10);
    group.throughput(Throughput::Elements(runs));
    for jobs in [1, 2] {
        group.bench_function(format!("{runs} runs, flcu, {jobs} core(s)"), |b| {
            b.iter(|| campaign::run(&plan, None, jobs, &|| ()).expect("the campaign runs"));
        });
    }
    group.finish();
}

fn one_run(c: &mut Criterion) {
    let plan = plan();
    let s = plan.scenario_for(ControllerKind::Flcu, &plan.faults[0], 0.5).expect("a case");
    let mut group = c.benchmark_group("campaign");
    group.throughput(Throughput::Elements(1));
    group.bench_function("one run of 1.5 s, measured", |b| b.iter(|| sweep::figures_from(&s, 0.5).expect("runs")));
    group.finish();
}

criterion_group!(benches, runs_per_second, one_run);
criterion_main!(benches);
