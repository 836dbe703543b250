//! The store: a graded run's record written and read back with its figures, the migrations
//! from the first schema, eight writers at once, a lesson's statistics, forgetting a
//! trainee, the same on PostgreSQL when one is given, and a curriculum's rules.

use std::path::{Path, PathBuf};

use tvc_records::curriculum::{Curriculum, LessonStanding, QualStanding};
use tvc_records::{Filter, Journal, Outcome, Override, Route, RunHead, RunRecord, Status, Store, Writer};

fn scenarios() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-records-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

/// "Both pumps fail" run to its end by its model answer as the trainee's actions: the pump
/// alarms acknowledged 1.5 s after each rises, the ground unit chosen 3 s after supply-low.
fn both_pumps(trainee: &str) -> (tvc_core::Session, RunHead) {
    let file = scenarios().join("lesson-both-pumps-fail.toml");
    let scenario = tvc_core::Scenario::load(&file).expect("lesson");
    let mut s = tvc_core::Session::from_scenario(&scenario);
    s.set_trainee(trainee);
    s.set_auto_debrief(false);
    s.run_headless(scenario.duration).expect("runs");
    (s, RunHead::new(Route::Run, trainee, Some(&file)))
}

#[test]
fn a_graded_run_is_recorded_with_its_figures_and_read_back_whole() {
    let dir = temp("roundtrip");
    let store = Store::open(dir.join("r.sqlite").to_str().expect("utf-8")).expect("opens");
    let (s, head) = both_pumps("ada");
    let r = RunRecord::of(&s, &head, 2.5, Status::Finished, &[]).expect("a lesson");
    assert_eq!((r.trainee.as_str(), r.lesson.as_str(), r.passed), ("ada", "Both pumps fail", Some(true)));
    assert_eq!(
        r.lesson_hash,
        tvc_records::sha256_file(&scenarios().join("lesson-both-pumps-fail.toml")).expect("hash")
    );
    let a = r.graded().expect("one attempt");
    // The lesson's file: acknowledge within 3 s, answered 1.5 s after each rising (its
    // model answer's delay, to a step of 200 µs); the supply within 8 s, answered at 3 s.
    let ack = &a.criteria[0];
    assert_eq!((ack.verdict.as_str(), ack.tolerance, ack.unit.as_str()), ("PASS", Some(3.0), "s"));
    approx::assert_abs_diff_eq!(ack.figure.expect("a figure"), 1.5, epsilon = 1e-3);
    let ack_cues: Vec<f64> = a.cues.iter().filter(|c| c.criterion == ack.goal).filter_map(|c| c.reaction_s).collect();
    assert_eq!(ack_cues.len(), 2, "both pumps' alarms: {:?}", a.cues);
    for t in &ack_cues {
        approx::assert_abs_diff_eq!(*t, 1.5, epsilon = 1e-3);
    }
    let supply = &a.criteria[1];
    assert_eq!((supply.verdict.as_str(), supply.tolerance), ("PASS", Some(8.0)));
    approx::assert_abs_diff_eq!(supply.figure.expect("a figure"), 3.0, epsilon = 1e-3);
    // Both pumps lost, the nozzle sags until the ground unit is on: a peak error of degrees.
    assert!(a.peak_error_deg.is_some_and(|p| p > 0.23 && p.is_finite()), "{:?}", a.peak_error_deg);
    store.save(&r).expect("written");
    let back = store.load(&r.id).expect("read");
    assert_eq!(back, r, "the record reads back as written");
    assert_eq!(back.digest(), r.digest());
    // A prefix of the id is enough when it names one run.
    assert_eq!(store.load(&r.id[..r.id.len() - 4]).expect("by prefix").id, r.id);
    assert_eq!(store.integrity().expect("checks"), "ok");
}

#[test]
fn a_demonstration_is_recorded_as_one_and_grades_no_one() {
    let dir = temp("demonstration");
    let store = Store::open(dir.join("d.sqlite").to_str().expect("utf-8")).expect("opens");
    let (mut s, head) = both_pumps("ada");
    s.set_demonstration(true);
    let r = RunRecord::of(&s, &head, 1.0, Status::Finished, &[]).expect("a lesson");
    assert_eq!((r.kind, r.grade_word()), (tvc_records::Kind::Demonstration, "demonstration"));
    store.save(&r).expect("written");
    // In the records, never a grade: not in the lesson's pass rate, not in a curriculum.
    let stats = store.lesson_stats("Both pumps fail").expect("stats");
    assert_eq!((stats.runs, stats.graded, stats.passed), (1, 0, 0));
    assert!(store.outcomes(Some("ada")).expect("outcomes").is_empty());
    let statements = tvc_records::xapi::statements(&store.load(&r.id).expect("loads"), "https://example.invalid");
    assert_eq!(statements[1]["verb"]["id"], "http://adlnet.gov/expapi/verbs/experienced");
}

#[test]
fn the_first_schema_migrates_and_keeps_its_runs() {
    let dir = temp("migrate");
    let path = dir.join("old.sqlite");
    let target = path.to_str().expect("utf-8");
    let (s, head) = both_pumps("grace");
    let r = RunRecord::of(&s, &head, 1.0, Status::Finished, &[]).expect("a lesson");
    {
        let v1 = Store::open_at(target, 1).expect("the first schema");
        assert_eq!(v1.version().expect("version"), 1);
        v1.save(&r).expect("written by a version-1 station");
        assert!(v1.add_override(&override_of("grace", "Both pumps fail")).is_err(), "no overrides table yet");
    }
    let now = Store::open(target).expect("migrated");
    assert_eq!(now.version().expect("version"), tvc_records::latest());
    assert_eq!(now.load(&r.id).expect("kept"), r);
    now.add_override(&override_of("grace", "Both pumps fail")).expect("the new table");
    assert_eq!(now.overrides(Some("grace")).expect("read").len(), 1);
    // Opening again applies nothing twice.
    drop(now);
    assert_eq!(Store::open(target).expect("again").version().expect("version"), tvc_records::latest());
}

fn override_of(trainee: &str, lesson: &str) -> Override {
    Override {
        trainee: trainee.into(),
        lesson: lesson.into(),
        instructor: "instructor".into(),
        reason: "transferred from another course".into(),
        at: tvc_records::now(),
    }
}

#[test]
fn eight_stations_write_at_once_and_lose_nothing() {
    let dir = temp("eight");
    let path = dir.join("class.sqlite");
    let target = path.to_str().expect("utf-8").to_string();
    Store::open(&target).expect("made");
    let (s, _) = both_pumps("template");
    let template =
        RunRecord::of(&s, &RunHead::new(Route::Served, "t", None), 1.0, Status::Finished, &[]).expect("a lesson");
    let threads: Vec<_> = (0..8)
        .map(|k| {
            let target = target.clone();
            let template = template.clone();
            std::thread::spawn(move || {
                // Each its own connection, as eight station processes would be.
                let store = Store::open(&target).expect("opens");
                for n in 0..25 {
                    let mut r = template.clone();
                    r.id = format!("t{k}-{n:03}");
                    r.trainee = format!("trainee-{k}");
                    store.save(&r).expect("each write succeeds");
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("a writer");
    }
    let store = Store::open(&target).expect("opens");
    assert_eq!(store.list(&Filter::default()).expect("lists").len(), 200);
    assert_eq!(
        store.list(&Filter { trainee: Some("trainee-3".into()), ..Filter::default() }).expect("lists").len(),
        25
    );
    assert_eq!(store.integrity().expect("checks"), "ok");
    let stats = store.lesson_stats("Both pumps fail").expect("stats");
    assert_eq!((stats.runs, stats.graded, stats.passed), (200, 200, 200));
    let answered: usize = stats.reactions.iter().map(|(_, t, _)| t.len()).sum();
    assert_eq!(answered, 200 * template.graded().expect("graded").cues.len());
    // Both pumps' alarms acknowledged 1.5 s after each, the supply switched 3 s after: by criterion.
    assert_eq!(stats.reactions.len(), 2);
    assert_eq!(stats.reactions.iter().map(|(_, t, _)| t.len()).collect::<Vec<_>>(), vec![400, 200]);
}

#[test]
fn the_journal_begins_unfinished_and_finishes_graded_off_the_callers_thread() {
    let dir = temp("journal");
    let target = dir.join("j.sqlite").to_str().expect("utf-8").to_string();
    let writer = Writer::open(&target).expect("opens");
    let file = scenarios().join("lesson-both-pumps-fail.toml");
    let scenario = tvc_core::Scenario::load(&file).expect("lesson");
    let mut s = tvc_core::Session::from_scenario(&scenario);
    s.set_trainee("ada");
    s.set_auto_debrief(false);
    let mut j = Journal::new(writer.clone(), Route::Console, &s, Some(&file)).expect("a lesson");
    j.watch(&s);
    writer.flush();
    let store = Store::open(&target).expect("reads");
    assert_eq!(store.load(j.id()).expect("begun").status, Status::Unfinished);
    s.run_headless(scenario.duration).expect("runs");
    j.watch(&s);
    writer.flush();
    let r = store.load(j.id()).expect("finished");
    assert_eq!((r.status, r.passed, r.grade_word()), (Status::Finished, Some(true), "PASSED"));
    assert!(writer.take_failures().is_empty());
}

#[test]
fn forgetting_a_trainee_removes_their_runs_and_names_their_files() {
    let dir = temp("forget");
    let store = Store::open(dir.join("f.sqlite").to_str().expect("utf-8")).expect("opens");
    let (s, head) = both_pumps("ada");
    let debrief = dir.join("ada-debrief.md");
    std::fs::write(&debrief, "# debrief").expect("a file");
    let r = RunRecord::of(&s, &head, 1.0, Status::Finished, &[("debrief", debrief.clone())]).expect("a lesson");
    assert!(r.files[0].sha256.is_some());
    store.save(&r).expect("written");
    let (s2, head2) = both_pumps("grace");
    store.save(&RunRecord::of(&s2, &head2, 1.0, Status::Finished, &[]).expect("a lesson")).expect("written");
    let (runs, files) = store.forget("ada").expect("forgets");
    assert_eq!((runs, files), (1, vec![debrief]));
    assert_eq!(store.trainees().expect("lists"), vec!["grace".to_string()]);
    assert_eq!(store.execute_raw("DELETE FROM criteria WHERE run_id LIKE '%-ada-%'").expect("runs"), 0);
}

/// PostgreSQL at `TVC_TEST_POSTGRES` (`.ci/run` starts one on 127.0.0.1); without it the
/// test says it was skipped and why.
#[test]
fn the_same_schema_on_postgresql() {
    let Ok(url) = std::env::var("TVC_TEST_POSTGRES") else {
        eprintln!("skipped: TVC_TEST_POSTGRES is not set (.ci/run starts PostgreSQL on 127.0.0.1 and sets it)");
        return;
    };
    let store = Store::open(&url).expect("connects and migrates");
    store.execute_raw("DELETE FROM runs WHERE trainee LIKE 'pg-%'").expect("clean");
    let (s, head) = both_pumps("pg-ada");
    let r = RunRecord::of(&s, &head, 1.0, Status::Finished, &[]).expect("a lesson");
    store.save(&r).expect("written");
    assert_eq!(store.load(&r.id).expect("read"), r, "the same record on PostgreSQL");
    let threads: Vec<_> = (0..8)
        .map(|k| {
            let (url, r) = (url.clone(), r.clone());
            std::thread::spawn(move || {
                let store = Store::open(&url).expect("opens");
                for n in 0..5 {
                    let mut r = r.clone();
                    r.id = format!("pg-{k}-{n}");
                    r.trainee = "pg-class".into();
                    store.save(&r).expect("written");
                }
            })
        })
        .collect();
    for t in threads {
        t.join().expect("a writer");
    }
    assert_eq!(store.list(&Filter { trainee: Some("pg-class".into()), ..Filter::default() }).expect("lists").len(), 40);
    let stats = store.lesson_stats("Both pumps fail").expect("stats");
    assert!(
        stats.passed >= 41 && stats.reactions.iter().map(|(_, t, _)| t.len()).sum::<usize>() >= 41 * 3,
        "{stats:?}"
    );
    assert_eq!(store.forget("pg-class").expect("forgets").0, 40);
    store.forget("pg-ada").expect("forgets");
}

fn outcome(trainee: &str, lesson: &str, started: &str, passed: bool, first_attempt: bool) -> Outcome {
    Outcome {
        trainee: trainee.into(),
        lesson: lesson.into(),
        started: started.into(),
        passed,
        first_attempt,
        official: true,
    }
}

#[test]
fn a_curriculums_rules_met_not_met_expired_and_overridden() {
    let dir = temp("curriculum");
    let file = dir.join("course.toml");
    let lessons = scenarios();
    std::fs::write(
        &file,
        format!(
            r#"title = "TVC operator course"

[[lessons]]
id = "ignition"
file = "{0}/lesson-flight-ignition.toml"

[[lessons]]
id = "both-pumps"
file = "{0}/lesson-both-pumps-fail.toml"
requires = ["ignition"]

[[lessons]]
id = "pump-40"
file = "{0}/lesson-pump-failure-at-40s.toml"
requires = ["ignition"]

[[qualifications]]
name = "supply failures"
lessons = ["both-pumps", "pump-40"]
first_attempt = true
within_days = 90
"#,
            lessons.display()
        ),
    )
    .expect("written");
    let c = Curriculum::load(&file).expect("reads");
    let (ign, both, p40) = (c.lessons[0].title.clone(), c.lessons[1].title.clone(), c.lessons[2].title.clone());
    let now = "2026-12-24T12:00:00Z";
    // Not met: nothing passed; the later lessons locked behind ignition.
    let none: Vec<Outcome> = Vec::new();
    assert_eq!(
        c.qualifications_for("ada", &none, now),
        vec![QualStanding::NotMet(vec!["both-pumps".into(), "pump-40".into()])]
    );
    assert_eq!(c.lessons_for("ada", &none, &[])[1], LessonStanding::Locked(vec!["ignition".into()]));
    assert_eq!(c.next_for("ada", &none, &[]).map(|l| l.id.as_str()), Some("ignition"));
    assert_eq!(c.unmet("ada", &both, &none, &[]), vec!["ignition".to_string()]);
    // Overridden: the instructor lets ada take both pumps without ignition.
    let o = [override_of("ada", &both)];
    assert!(c.unmet("ada", &both, &none, &o).is_empty());
    assert_eq!(c.lessons_for("ada", &none, &o)[1], LessonStanding::Open);
    // Met: both passed on a first attempt within 90 days; valid until 90 days after the older.
    let met = vec![
        outcome("ada", &ign, "2026-11-01T09:00:00Z", true, true),
        outcome("ada", &both, "2026-11-02T09:00:00Z", true, true),
        outcome("ada", &p40, "2026-11-20T09:00:00Z", true, true),
    ];
    assert_eq!(
        c.qualifications_for("ada", &met, now),
        vec![QualStanding::Qualified(Some("2027-01-31T09:00:00Z".into()))]
    );
    assert_eq!(c.next_for("ada", &met, &[]), None, "nothing left");
    // A pass after a rewind is not a first attempt: it does not count.
    let rewound = vec![met[0].clone(), met[1].clone(), outcome("ada", &p40, "2026-11-20T09:00:00Z", true, false)];
    assert_eq!(c.qualifications_for("ada", &rewound, now), vec![QualStanding::NotMet(vec!["pump-40".into()])]);
    // Expired: the same passes read in March are older than 90 days.
    assert_eq!(
        c.qualifications_for("ada", &met, "2027-03-01T00:00:00Z"),
        vec![QualStanding::Expired(vec!["both-pumps".into(), "pump-40".into()])]
    );
    // Someone else's passes are not ada's.
    assert!(matches!(c.qualifications_for("grace", &met, now)[0], QualStanding::NotMet(_)));
}

#[test]
fn a_bad_curriculum_names_its_file_line_and_field() {
    let dir = temp("bad-curriculum");
    let file = dir.join("course.toml");
    std::fs::write(&file, "title = \"c\"\n\n[[lessons]]\nid = \"a\"\nfile = \"x.toml\"\nrequires = [\"b\"]\n")
        .expect("w");
    let e = Curriculum::load(&file).expect_err("b is unknown").to_string();
    assert!(e.contains("course.toml") && e.contains("course.toml:6:") && e.contains("lessons[0].requires"), "{e}");
}
