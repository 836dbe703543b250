//! The debrief a lesson's end writes: the criteria, the alarms, the log and two PNG strip
//! charts, beside the recording.

use std::path::Path;

use tvc_core::Scenario;
use tvc_core::Session;

#[test]
fn the_debrief_holds_criteria_alarms_log_and_charts() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let s = Scenario::load(&path).expect("lesson");
    let dir = std::env::temp_dir().join(format!("tvc-debrief-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut session = Session::from_scenario(&s);
    tvc_faces::install(&mut session);
    session.set_record_dir(&dir);
    session.run_line(&format!("record {}", dir.join("run.csv").display())).expect_err("no folder yet");
    std::fs::create_dir_all(&dir).expect("dir");
    session.run_line(&format!("record {}", dir.join("run.csv").display())).expect("record");
    session.run_headless(s.duration).expect("run");
    let md_path = session.debrief().expect("written at the end of the lesson").to_path_buf();
    assert_eq!(md_path, dir.join("run-debrief.md"), "beside the recording, named after it");
    let md = std::fs::read_to_string(&md_path).expect("debrief");
    for needle in [
        "# Debrief: Both pumps fail",
        "grade: **PASSED** (2 of 2 criteria passed)",
        "| pump_failed rises: acknowledge within 3 s of each rising | PASS | acknowledged 2 of 2 in time, the slowest after 1.50 s |",
        "## Flagged actions",
        "| pump A failed | 7.000 | 8.500 | 1.50 |",
        "![run-angles.png](run-angles.png)",
        "operator: supply: ghu",
    ] {
        assert!(md.contains(needle), "`{needle}` in:\n{md}");
    }
    for png in ["run-angles.png", "run-hydraulics.png"] {
        let bytes = std::fs::read(dir.join(png)).expect("png");
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png} is a PNG");
        assert!(bytes.len() > 20_000, "{png} has charts drawn in it ({} bytes)", bytes.len());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_a_writer_the_core_writes_nothing_and_says_so() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let s = Scenario::load(&path).expect("lesson");
    let mut session = Session::from_scenario(&s);
    let e = session.write_debrief().expect_err("no writer installed");
    assert!(e.to_string().contains("no debrief writer"), "{e}");
}

#[test]
fn the_default_folder_is_per_user_never_the_current_one() {
    let d = tvc_faces::debrief::default_dir();
    assert!(d.is_absolute() || d.starts_with(std::env::temp_dir()), "{}", d.display());
    assert!(d.ends_with("tvc/debriefs"), "{}", d.display());
}

#[test]
fn a_trainees_debrief_holds_only_what_the_board_shows_and_names_never_collide() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pump-failure-at-40s.toml");
    let s = Scenario::load(&path).expect("lesson").for_trainee();
    let dir = std::env::temp_dir().join(format!("tvc-debrief-leak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let open = || {
        let mut session = Session::from_scenario(&s);
        tvc_faces::install(&mut session);
        session.set_debrief_dir(&dir);
        session.set_trainee("ada");
        session
    };
    let mut session = open();
    // The instructor arms a malfunction; the trainee asks for a debrief on the briefing.
    session
        .execute_as(tvc_core::Role::Instructor, "arm pump b fail at 12".parse().expect("arm"))
        .expect("the instructor arms");
    let md = std::fs::read_to_string(session.write_debrief().expect("debrief")).expect("read");
    assert!(!md.contains("pump A fails at 40 s motor time"), "no description: {md}");
    assert!(!md.contains("armed #"), "no line of what is armed: {md}");
    assert!(md.contains("console authority: trainee"), "{md}");
    // Another run of the same lesson by the same trainee in the same second: its own name.
    let mut other = open();
    let first = session.debrief().expect("written").to_path_buf();
    let second = other.write_debrief().expect("debrief");
    assert_ne!(first, second, "two runs' debriefs never overwrite each other");
    // The same session writing again (at its end, say) writes its own again.
    assert_eq!(session.write_debrief().expect("again"), first);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_demonstration_says_so_and_grades_no_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pqm1-prime-rock-step.toml");
    let s = Scenario::load(&path).expect("lesson");
    let dir = std::env::temp_dir().join(format!("tvc-debrief-demo-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut session = Session::from_scenario(&s);
    tvc_faces::install(&mut session);
    session.set_debrief_dir(&dir);
    session.set_trainee("ada");
    session.set_demonstration(true);
    session.run_line("start").expect("start");
    session.run_headless(s.duration).expect("run");
    let (_, line) = session.lesson_outcome().expect("judged");
    assert!(line.contains("demonstration of the model answer: PASSED") && line.contains("grades no one"), "{line}");
    let md = std::fs::read_to_string(session.debrief().expect("written at the end")).expect("read");
    assert!(md.contains("**demonstration**") && md.contains("grades no one (not ada)"), "{md}");
    assert!(!md.contains("trainee: **ada**"), "{md}");
    assert!(md.contains("model answer: rock") && !md.contains("operator: rock"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn after_a_rewind_the_debrief_shows_each_attempt_and_names_the_graded_one() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let s = Scenario::load(&path).expect("lesson");
    let dir = std::env::temp_dir().join(format!("tvc-debrief-attempts-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let mut session = Session::from_scenario(&s);
    tvc_faces::install(&mut session);
    session.set_role(tvc_core::Role::Instructor);
    session.run_line(&format!("record {}", dir.join("run.csv").display())).expect("record");
    session.run_line("start").expect("start");
    session.run_headless(12.0).expect("run");
    session.run_line("rewind 10").expect("rewind");
    session.run_headless(s.duration).expect("run");
    let md = std::fs::read_to_string(session.debrief().expect("written at the end")).expect("read");
    for needle in [
        "2 attempts; the lesson grades the first.",
        "### Attempt 1 (0.000–12.000 s)",
        "**the graded attempt**",
        "- ended: rewound to 10.000 s at 12.000 s by the instructor",
        "- alarms: 7.000 s pump A failed",
        "![run-attempt-1-angles.png](run-attempt-1-angles.png)",
        "### Attempt 2 (10.000–21.000 s)",
        "12.00 s: rewind from 12.00 s to 10.00 s (by the instructor)",
    ] {
        assert!(md.contains(needle), "`{needle}` in:\n{md}");
    }
    let png = std::fs::read(dir.join("run-attempt-1-angles.png")).expect("the first attempt's chart");
    assert_eq!(&png[..4], b"\x89PNG");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_deferred_debrief_is_taken_at_the_end_and_drawn_by_the_job() {
    // A server's session: the tick that ends the lesson only takes the debrief; the drawing
    // and the files are the job's, run with the session's lock let go.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pqm1-prime-rock-step.toml");
    let s = Scenario::load(&path).expect("lesson");
    let dir = std::env::temp_dir().join(format!("tvc-debrief-deferred-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut session = Session::from_scenario(&s);
    tvc_faces::install(&mut session);
    session.set_debrief_dir(&dir);
    session.set_defer_debrief(true);
    session.run_line("start").expect("start");
    session.run_headless(s.duration).expect("run");
    let named = session.debrief().expect("named at the end").to_path_buf();
    assert!(!named.exists(), "nothing drawn in the tick that ended the lesson");
    let job = session.take_debrief_job().expect("the job");
    assert!(session.take_debrief_job().is_none(), "taken once");
    assert_eq!(job().expect("written"), named);
    let md = std::fs::read_to_string(&named).expect("read");
    assert!(md.contains("grade: **PASSED**"), "{md}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_picture_at_a_time_draws_its_rows_to_that_time() {
    // `tvc render --at 8` says "t 8.000 s": the charts' last row is the one of 8 s, not 7.999.
    let scenario =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-torque-motors-lost.toml");
    let session = tvc_faces::render::session_at(&scenario, 8.0, false, 0, &[]).expect("session");
    let last = session.history().latest().expect("rows")[0];
    assert!((last - 8.0).abs() < 1e-9, "the last row is at {last} s");
}
