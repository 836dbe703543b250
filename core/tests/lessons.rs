//! The shipped lessons graded as a trainee would be: each passes with its model answer (the
//! events marked `by = "operator"`) and, where it asks the trainee to act, fails without it.
//! The grading follows snapshots and restores, judges late answers as failures (the debrief
//! is the tvc-faces crate's, tested there).

use std::path::{Path, PathBuf};

use tvc_core::Scenario;
use tvc_core::Session;
use tvc_core::Verdict;

fn lessons() -> Vec<(PathBuf, Scenario)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios");
    let mut out: Vec<(PathBuf, Scenario)> = std::fs::read_dir(dir)
        .expect("scenarios")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let s = Scenario::load(&p).unwrap_or_else(|e| panic!("{e}"));
            (p, s)
        })
        .filter(|(_, s)| s.lesson.is_some())
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn graded(s: &Scenario) -> Session {
    let mut session = Session::from_scenario(s);
    session.set_auto_debrief(false);
    session.run_headless(s.duration).unwrap_or_else(|h| panic!("{}: {h}", s.name));
    session
}

fn verdicts(s: &Session) -> Vec<(Verdict, String)> {
    s.grader().expect("graded").criteria().iter().map(|c| (c.verdict, c.measured.clone())).collect()
}

#[test]
fn shipped_lessons_pass_with_their_answer_and_fail_without() {
    let lessons = lessons();
    assert!(lessons.len() >= 8, "at least eight lessons ship: {}", lessons.len());
    for (path, s) in &lessons {
        let lesson = s.lesson.as_ref().expect("lesson");
        assert!(!lesson.criteria.is_empty(), "{}: a lesson has criteria", path.display());
        assert!(s.has_operator_events(), "{}: a lesson has a model answer", path.display());
        let with = graded(s);
        let g = with.grader().expect("grader");
        assert!(g.finished(), "{}: judged at the end", path.display());
        assert_eq!(
            g.passed(),
            Some(true),
            "{}: the model answer passes: {:?}, flags {:?}",
            path.display(),
            verdicts(&with),
            g.flags()
        );
        let without = graded(&s.without_operator());
        let passed = without.grader().expect("grader").passed();
        if lesson.asks_for_action() {
            assert_eq!(passed, Some(false), "{}: without actions it fails: {:?}", path.display(), verdicts(&without));
        } else {
            assert_eq!(passed, Some(true), "{}", path.display());
        }
    }
}

#[test]
fn grading_returns_with_a_restored_snapshot() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let s = Scenario::load(&path).expect("lesson");
    let mut session = Session::from_scenario(&s);
    session.set_auto_debrief(false);
    // Snapshots are the instructor's.
    session.set_role(tvc_core::Role::Instructor);
    // Mid-lesson: pump A failed and acknowledged, pump B not yet.
    session.run_headless(4.0).expect("run");
    session.run_line("snapshot mid").expect("snapshot");
    let at_snapshot = verdicts(&session);
    assert_eq!(at_snapshot[0].0, Verdict::Passed, "pump A acknowledged by 4 s: {at_snapshot:?}");
    assert_eq!(at_snapshot[1].0, Verdict::Waiting);
    session.run_headless(s.duration).expect("run");
    let straight = verdicts(&session);
    session.run_line("restore mid").expect("restore");
    assert_eq!(verdicts(&session), at_snapshot, "the grading goes back with the simulation");
    session.run_headless(s.duration).expect("run");
    assert_eq!(verdicts(&session), straight, "and judges the same on the way forward again");
    assert_eq!(session.grader().and_then(tvc_core::Grader::passed), Some(true));
}

#[test]
fn a_late_or_wrong_answer_fails_with_the_figure() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let text = std::fs::read_to_string(&path).expect("lesson");
    // Acknowledged 1.5 s after the alarm, against 1.0 s allowed.
    let late = Scenario::from_toml_str(&path, &text.replace("within = 5.0", "within = 1.0")).expect("late");
    let v = verdicts(&graded(&late));
    assert_eq!(
        v[0],
        (Verdict::Failed, "occurrence 1 at 2.00 s: no response within 1 s (0 of 1 answered in time)".to_string()),
        "judged at the deadline"
    );
    // Switching to the wrong supply does not count: the criterion names the GHU.
    let wrong = Scenario::from_toml_str(&path, &text.replace("supply = \"ghu\"\n", "supply = \"ghu_accumulator\"\n"))
        .expect("wrong");
    let v = verdicts(&graded(&wrong));
    assert_eq!(v[1].0, Verdict::Failed, "{v:?}");
    assert!(v[1].1.contains("no response within 1 s"), "{v:?}");
}

#[test]
fn the_steps_criterion_judges_the_trainees_own_steps_by_sec_2_8() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pqm1-prime-rock-step.toml");
    let text = std::fs::read_to_string(&path).expect("lesson");
    let s = Scenario::from_toml_str(&path, &text).expect("lesson");
    let v = verdicts(&graded(&s));
    assert_eq!(v[1], (Verdict::Passed, "1 of 1 steps pass (at least 1 asked)".to_string()));
    // Two steps asked, one given.
    let two = Scenario::from_toml_str(&path, &text.replace("min_steps = 1", "min_steps = 2")).expect("two");
    let v = verdicts(&graded(&two));
    assert_eq!(v[1], (Verdict::Failed, "1 of 1 steps pass (at least 2 asked)".to_string()));
    // A step by the instructor (not marked as the operator's) is not the trainee's.
    let scripted = Scenario::from_toml_str(&path, &text.replace("by = \"operator\"\n", "")).expect("scripted");
    let v = verdicts(&graded(&scripted));
    assert_eq!(v[1].0, Verdict::Failed, "{v:?}");
}
