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
    session.run_headless(9.0).expect("run");
    session.run_line("snapshot mid").expect("snapshot");
    let at_snapshot = verdicts(&session);
    assert_eq!(at_snapshot[0].0, Verdict::Passed, "pump A acknowledged by 9 s: {at_snapshot:?}");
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
    let late = Scenario::from_toml_str(&path, &text.replace("within = 3.0", "within = 1.0")).expect("late");
    let v = verdicts(&graded(&late));
    assert_eq!(
        v[0],
        (Verdict::Failed, "occurrence 1 at 7.00 s: no response within 1 s (0 of 1 answered in time)".to_string()),
        "judged at the deadline"
    );
    // Switching to the wrong supply does not count: the criterion names the GHU.
    let wrong = Scenario::from_toml_str(&path, &text.replace("supply = \"ghu\"\n", "supply = \"ghu_accumulator\"\n"))
        .expect("wrong");
    let v = verdicts(&graded(&wrong));
    assert_eq!(v[1].0, Verdict::Failed, "{v:?}");
    assert!(v[1].1.contains("no response within 8 s"), "{v:?}");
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

/// A shipped lesson's file, with `edit` applied to its text.
fn lesson(name: &str, edit: &dyn Fn(String) -> String) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(name);
    let text = std::fs::read_to_string(&path).expect("lesson");
    Scenario::from_toml_str(&path, &edit(text)).unwrap_or_else(|e| panic!("{e}"))
}

fn flags(s: &Session) -> Vec<String> {
    s.grader().expect("graded").flags().iter().map(tvc_core::grading::Flag::summary).collect()
}

#[test]
fn every_shipped_lesson_passes_its_lint() {
    // With its answer and at a person's pace it passes; without action it fails; every
    // gaming strategy fails or is flagged; no trainee-visible text tells the schedule.
    for (path, s) in &lessons() {
        let report = tvc_core::lint::lint(s).expect("a lesson");
        assert!(report.ok(), "{}:\n{}", path.display(), report.table());
        assert!(report.runs.len() >= 10, "{}: {} runs", path.display(), report.runs.len());
    }
}

#[test]
fn the_lint_names_the_run_and_the_criterion_that_graded_wrongly() {
    // The old rock step: by 1 s, which a person typing `step rock 0.3` after Enter misses.
    let tight = lesson("lesson-pqm1-prime-rock-step.toml", &|t| t.replace("by = 8.0", "by = 1.0"));
    let report = tvc_core::lint::lint(&tight).expect("a lesson");
    assert!(!report.ok());
    let human = report.runs.iter().find(|r| r.name == "human-paced answer").expect("run");
    let wrong = human.wrong.as_deref().expect("graded wrongly");
    assert!(wrong.contains("not commanded by 1 s"), "{wrong}");
    assert!(report.table().contains("human-paced answer: graded wrongly"), "{}", report.table());
    // The old both-pumps timing: a timer every 2.9 s passed it.
    let old = lesson("lesson-both-pumps-fail.toml", &|t| {
        t.replace("t = 7.0\naction = \"pump\"", "t = 2.0\naction = \"pump\"")
            .replace("t = 10.5\naction = \"pump\"", "t = 5.0\naction = \"pump\"")
            .replace("duration = 21.0", "duration = 8.0")
            .replace("within = 8.0", "within = 1.0")
            .replace("delay = 3.0", "delay = 0.4")
    });
    let report = tvc_core::lint::lint(&old).expect("a lesson");
    let timer = report.runs.iter().find(|r| r.name == "acknowledge every 2.9 s").expect("run");
    assert!(timer.wrong.as_deref().is_some_and(|w| w.starts_with("passed:")), "{timer:?}");
}

#[test]
fn the_lint_refuses_texts_that_announce_the_schedule() {
    let leaky = lesson("lesson-pump-failure-at-40s.toml", &|t| {
        t.replace("name = \"pump failure in flight\"", "name = \"pump failure at 40 s\"")
            .replace("holding 1° pitch: watch", "holding 1° pitch. At 40 s pump A will fail: watch")
    });
    let report = tvc_core::lint::lint(&leaky).expect("a lesson");
    assert_eq!(report.leaks.len(), 2, "{:?}", report.leaks);
    assert!(report.leaks[0].starts_with("name announces"), "{:?}", report.leaks);
    assert!(report.leaks[1].starts_with("the note at 0 s announces"), "{:?}", report.leaks);
}

#[test]
fn acknowledging_on_a_timer_fails_the_fault_lessons() {
    // The tester's timers: every 2.9 s on the torque-motor lesson, every 4.9 s on the
    // pump failure; each leaves an acknowledgement with nothing to acknowledge, a fail.
    for (name, period) in [("lesson-torque-motors-lost.toml", 2.9), ("lesson-pump-failure-at-40s.toml", 4.9)] {
        let timer = lesson(name, &|t| {
            let answer = t.find("# The model answer").expect("answer");
            let mut t = t[..answer].to_string();
            for k in (1..20).filter(|k| period * f64::from(*k) < 15.0) {
                t.push_str(&format!(
                    "\n[[events]]\nt = {:.1}\nby = \"operator\"\naction = \"acknowledge\"\n",
                    period * f64::from(k)
                ));
            }
            t
        });
        let session = graded(&timer);
        let g = session.grader().expect("graded");
        assert_eq!(g.passed(), Some(false), "{name}: {:?} {:?}", verdicts(&session), flags(&session));
        assert!(
            flags(&session)
                .iter()
                .any(|f| f.contains("acknowledged with nothing to acknowledge") && f.contains("fails")),
            "{name}: {:?}",
            flags(&session)
        );
    }
}

#[test]
fn an_acknowledgement_quicker_than_a_person_fails_and_a_double_press_is_forgiven() {
    let instant = lesson("lesson-pump-failure-at-40s.toml", &|t| t.replace("delay = 1.5", "delay = 0.0"));
    let session = graded(&instant);
    assert_eq!(session.grader().and_then(tvc_core::Grader::passed), Some(false));
    assert!(flags(&session).iter().any(|f| f.contains("quicker than a person reacts")), "{:?}", flags(&session));
    // The answer's acknowledgement pressed twice, 0.2 s apart: noted, forgiven.
    let twice = lesson("lesson-pump-failure-at-40s.toml", &|t| {
        t + "\n[[events]]\nwhen = { alarm = \"pump_failed\" }\ndelay = 1.7\nby = \"operator\"\naction = \"acknowledge\"\n"
    });
    let session = graded(&twice);
    assert_eq!(session.grader().and_then(tvc_core::Grader::passed), Some(true), "{:?}", flags(&session));
    assert!(flags(&session).iter().any(|f| f.contains("a key pressed twice")), "{:?}", flags(&session));
}

#[test]
fn a_failing_step_given_again_at_once_is_still_judged() {
    // Gamed pass 4: a 3° step that fails Sec 2.8, given again within 0.5 s, then a good one.
    let gamed = lesson("lesson-flight-ignition.toml", &|t| {
        t.replace("t = 2.0\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 1.0",
            "t = 1.0\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 3.0\n\n[[events]]\nt = 1.3\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 3.0\n\n[[events]]\nt = 3.0\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 1.0")
    });
    let session = graded(&gamed);
    let v = verdicts(&session);
    assert_eq!(v[2].0, Verdict::Failed, "{v:?}");
    assert!(v[2].1.contains("+3.00° at 1.00 s"), "the 3° step is judged: {v:?}");
    assert!(flags(&session).iter().any(|f| f.contains("the same action again at once")), "{:?}", flags(&session));
    // A different command before the step can be judged cuts it short: a fail, said so.
    let cut = lesson("lesson-flight-ignition.toml", &|t| {
        t.replace("t = 2.0\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 1.0",
            "t = 1.0\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 3.0\n\n[[events]]\nt = 1.3\nby = \"operator\"\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 1.0")
    });
    let v = verdicts(&graded(&cut));
    assert_eq!(v[2].0, Verdict::Failed, "{v:?}");
    assert!(v[2].1.contains("cut short by your next command after 0.30 s"), "{v:?}");
}

#[test]
fn a_cue_whose_window_runs_past_the_end_is_judged() {
    // Gamed pass 5: the lesson ends 1 s after pump B fails, its alarm never acknowledged.
    let short = lesson("lesson-both-pumps-fail.toml", &|t| t.replace("duration = 21.0", "duration = 11.5"));
    let session = graded(&short);
    let v = verdicts(&session);
    assert_eq!(v[0].0, Verdict::Failed, "{v:?}");
    assert!(v[0].1.contains("no response by the end (11.50 s)"), "{v:?}");
}

#[test]
fn the_briefing_runs_no_plant_command() {
    // Gamed pass 7: a command typed on the briefing counted at 0.000 s.
    let s = lesson("lesson-pqm1-prime-rock-step.toml", &|t| t);
    let mut session = Session::from_scenario(&s.for_trainee());
    session.set_auto_debrief(false);
    assert_eq!(session.run_state(), tvc_core::RunState::Briefing);
    for line in ["step rock 0.3", "controller ilcu", "supply ghu", "ack", "nudge rock 0.5"] {
        let e = session.run_line(line).expect_err(line);
        assert!(e.to_string().contains("the lesson has not started"), "{line}: {e}");
    }
    assert!(session.engine().applied_events().is_empty(), "nothing ran");
    session.run_line("start").expect("start");
    session.run_line("step rock 0.3").expect("after the start");
}

#[test]
fn a_switch_no_cue_asked_for_is_flagged() {
    let s = lesson("lesson-pqm1-tilt-sine-1hz.toml", &|t| {
        t + "\n[[events]]\nt = 9.0\nby = \"operator\"\naction = \"controller\"\ncontroller = \"flcu\"\n"
    });
    let session = graded(&s);
    assert!(flags(&session).iter().any(|f| f.contains("switched the controller with no cue")), "{:?}", flags(&session));
}

/// A wall clock that moves a millisecond each time it is read (so a tick's budget runs out).
struct Stepping(std::cell::Cell<f64>);

impl tvc_core::pacing::WallClock for Stepping {
    fn now(&self) -> f64 {
        let t = self.0.get() + 1e-3;
        self.0.set(t);
        t
    }
}

#[test]
fn a_session_that_falls_behind_real_time_says_so_in_its_log_and_grade() {
    let s = lesson("lesson-pump-failure-at-40s.toml", &|t| t).for_trainee();
    let mut session = Session::from_scenario(&s);
    session.set_auto_debrief(false);
    session.run_line("start").expect("start");
    let clock = Stepping(std::cell::Cell::new(0.0));
    for _ in 0..20 {
        session.tick(&clock, 0.010);
    }
    assert!(flags(&session).iter().all(|f| !f.contains("fell behind")), "kept pace: {:?}", flags(&session));
    // The station stalls for five seconds (SIGSTOP, an overloaded core).
    clock.0.set(clock.0.get() + 5.0);
    session.tick(&clock, 0.010);
    assert!(
        flags(&session).iter().any(|f| f.contains("the simulation fell behind real time")),
        "{:?}",
        flags(&session)
    );
    // The log says how much wall time went unsimulated, and when.
    let gap = session.engine().event_log().iter().find(|(_, l)| l.starts_with("overrun:")).cloned();
    let (_, line) = gap.expect("the gap is logged");
    let lag: f64 = line
        .split("fell ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|x| x.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!(lag > 4.0 && lag < 5.01 && line.contains("not simulated"), "{line}");
}
