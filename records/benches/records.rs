//! The records' two costs a station pays: writing one run's record (the bound: 5 ms,
//! on the store's own thread) and `tvc records lesson` over 100,000 runs (bound: 1 s).
//!
//! The record written is a real one: "Both pumps fail" run to its end by its model answer
//! (two criteria, three cues). The 100,000 runs are that record copied in SQL, each with
//! its own grade and reaction times, so the query reads 100,000 runs, 200,000 criteria and
//! 300,000 cues through the lesson's index.
//!
//! `cargo bench -p tvc-records --bench records`

use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use tvc_records::{Route, RunHead, RunRecord, Status, Store};

fn record() -> RunRecord {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let scenario = tvc_core::Scenario::load(&file).expect("lesson");
    let mut s = tvc_core::Session::from_scenario(&scenario);
    s.set_trainee("ada");
    s.set_auto_debrief(false);
    s.run_headless(scenario.duration).expect("runs");
    RunRecord::of(&s, &RunHead::new(Route::Served, "ada", Some(&file)), 21.0, Status::Finished, &[]).expect("a lesson")
}

fn fresh(name: &str) -> Store {
    let dir = std::env::temp_dir().join(format!("tvc-records-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let path = dir.join(name);
    for suffix in ["", "-wal", "-shm"] {
        let _ = std::fs::remove_file(format!("{}{suffix}", path.display()));
    }
    Store::open(path.to_str().expect("utf-8")).expect("opens")
}

fn write_one_record(c: &mut Criterion) {
    let store = fresh("write.sqlite");
    let template = record();
    let mut n = 0u64;
    c.bench_function("write one run's record (SQLite, WAL)", |b| {
        b.iter(|| {
            let mut r = template.clone();
            n += 1;
            r.id = format!("bench-{n}");
            store.save(&r).expect("written");
        });
    });
}

/// 100,000 copies of the template, made in SQL: every third failed, reaction times spread.
fn hundred_thousand(store: &Store, template: &RunRecord) {
    store.save(template).expect("the template");
    let id = &template.id;
    let numbers = "WITH RECURSIVE n(i) AS (SELECT 1 UNION ALL SELECT i + 1 FROM n WHERE i < 100000)";
    for sql in [
        format!(
            "{numbers} INSERT INTO runs SELECT 'run-' || i, 'trainee-' || (i % 200), lesson, lesson_hash, route, kind,
             started, status, wall_s, sim_s, CASE WHEN i % 3 = 0 THEN 0 ELSE 1 END, graded_attempt, official,
             signature_key, signature FROM runs, n WHERE id = '{id}'"
        ),
        format!(
            "{numbers} INSERT INTO attempts SELECT 'run-' || i, number, from_s, to_s, ended_by, passed, graded, peak_error_deg FROM attempts, n WHERE run_id = '{id}'"
        ),
        format!(
            "{numbers} INSERT INTO criteria SELECT 'run-' || i, attempt, idx, goal,
             CASE WHEN i % 3 = 0 AND idx = 0 THEN 'FAIL' ELSE verdict END, measured, figure, tolerance, unit
             FROM criteria, n WHERE run_id = '{id}'"
        ),
        format!(
            "{numbers} INSERT INTO cues SELECT 'run-' || i, attempt, idx, criterion, at_s,
             CASE WHEN i % 7 = 0 THEN NULL ELSE reaction_s + (i % 1000) / 1000.0 END FROM cues, n WHERE run_id = '{id}'"
        ),
    ] {
        store.execute_raw(&sql).expect("copies");
    }
}

fn lesson_over_a_hundred_thousand_runs(c: &mut Criterion) {
    let store = fresh("lesson.sqlite");
    let template = record();
    hundred_thousand(&store, &template);
    let stats = store.lesson_stats(&template.lesson).expect("stats");
    assert_eq!(stats.runs, 100_001);
    eprintln!(
        "{} runs, {} graded, {} passed; {} criteria; {} cue groups",
        stats.runs,
        stats.graded,
        stats.passed,
        stats.failing.len(),
        stats.reactions.len()
    );
    let mut group = c.benchmark_group("records lesson");
    group.sample_size(10);
    group.bench_function("over 100,001 runs (SQLite)", |b| {
        b.iter(|| store.lesson_stats(&template.lesson).expect("stats"))
    });
    group.finish();
}

criterion_group!(benches, write_one_record, lesson_over_a_hundred_thousand_runs);
criterion_main!(benches);
