//! A grade an instructor can trust: each way a trainee was found to game a lesson now fails
//! (or is flagged), correct actions spelled differently pass, and the trainee's console
//! refuses what is the instructor's. The lessons are the shipped ones, opened as a trainee's
//! console opens them (without the model answer), and driven headless at chosen times.

use std::path::Path;

use proptest::prelude::*;
use tvc_core::{CommandError, Role, Scenario, Session, Verdict};

fn lesson(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../assets/scenarios/{name}.toml"));
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}")).for_trainee()
}

/// A trainee's session on a lesson, started from its briefing.
fn trainee(s: &Scenario) -> Session {
    let mut session = Session::from_scenario(s);
    session.set_auto_debrief(false);
    assert_eq!(session.role(), Role::Trainee, "a lesson opens as the trainee's console");
    session.run_line("start").expect("start");
    session
}

/// Run to each time and type its line (refusals allowed), then to the lesson's end.
fn drive(session: &mut Session, s: &Scenario, script: &[(f64, &str)]) {
    for (t, line) in script {
        session.run_headless(*t).expect("run");
        let _ = session.run_line(line);
    }
    session.run_headless(s.duration).expect("run to the end");
}

fn verdicts(s: &Session) -> Vec<(Verdict, String)> {
    s.grader().expect("graded").criteria().iter().map(|c| (c.verdict, c.measured.clone())).collect()
}

fn passed(s: &Session) -> Option<bool> {
    s.graded_attempt().map(|(p, _)| p)
}

#[test]
fn the_trainee_cannot_repair_the_fault() {
    let s = lesson("lesson-both-pumps-fail");
    let mut session = trainee(&s);
    session.run_headless(7.5).expect("run");
    // The key `a` and the desktop's "restore pump A" button both build this command.
    let e = session.run_line("toggle pump a").expect_err("refused");
    assert!(
        matches!(&e, CommandError::NotAllowed { role: Role::Trainee, reason, .. } if reason.contains("instructor")),
        "{e}"
    );
    assert!(session.engine().supply().pump_failed[0], "pump A stays failed");
    // And the board says so before anything is tried: a console greys out what is withheld.
    let withheld = session.board_for(Role::Trainee).withheld;
    assert!(withheld.contains(&tvc_core::Privilege::Faults), "{withheld:?}");
    assert!(session.board_for(Role::Instructor).withheld.is_empty());
    for p in tvc_core::Privilege::ALL {
        let refused =
            tvc_core::Command::Fault(tvc_core::Fault::Pump(tvc_core::Axis::Tilt, false)).privilege() == Some(p);
        assert!(!refused || withheld.contains(&p), "{p:?} refused but not withheld");
    }
    assert!(session.messages().back().is_some_and(|m| m.contains("refused") && m.contains("instructor's")));
    let log: Vec<&str> = session.engine().event_log().iter().map(|(_, l)| l.as_str()).collect();
    assert!(log.iter().any(|l| l.starts_with("refused (trainee): toggle pump a")), "logged: {log:?}");
    drive(&mut session, &s, &[(7.6, "ack"), (10.7, "ack"), (11.2, "supply ghu")]);
    assert_eq!(passed(&session), Some(true), "the honest answer still passes: {:?}", verdicts(&session));
}

#[test]
fn every_instructor_privilege_is_refused_to_the_trainee_and_allowed_to_the_instructor() {
    let s = lesson("lesson-both-pumps-fail");
    let lines = [
        "pump a fail",
        "tm tilt 2",
        "xducer rock position 1 hard_over",
        "arm pump b fail at 6",
        "armed",
        "disarm 1",
        "freeze",
        "rate 0.5",
        "snapshot here",
        "rewind 0",
        "reset",
        "note watch the supply",
        "motor 40",
    ];
    let mut session = trainee(&s);
    session.run_headless(1.0).expect("run");
    for line in lines {
        let e = session.run_line(line).expect_err(line);
        assert!(matches!(e, CommandError::NotAllowed { .. }), "{line}: {e}");
    }
    let mut instructor = trainee(&s);
    instructor.set_role(Role::Instructor);
    instructor.run_headless(1.0).expect("run");
    for line in ["pump a fail", "arm pump b fail at 6", "armed", "freeze", "resume", "snapshot here", "note hi"] {
        instructor.run_line(line).unwrap_or_else(|e| panic!("{line}: {e}"));
    }
    let log: Vec<&str> = instructor.engine().event_log().iter().map(|(_, l)| l.as_str()).collect();
    assert!(log.iter().any(|l| l.starts_with("instructor: pump A: FAILED")), "the author is in the log: {log:?}");
}

#[test]
fn a_lesson_may_lend_the_trainee_a_privilege_and_the_freeze_is_flagged() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let text =
        std::fs::read_to_string(&path).expect("lesson").replace("[lesson]\n", "[lesson]\ntrainee_may = [\"freeze\"]\n");
    let s = Scenario::from_toml_str(&path, &text).expect("practice").for_trainee();
    let mut session = trainee(&s);
    drive(&mut session, &s, &[(7.5, "ack"), (10.9, "freeze"), (10.9, "resume"), (11.0, "ack"), (11.2, "supply ghu")]);
    let flags = session.grader().expect("graded").flags();
    assert!(flags.iter().any(|f| f.what.starts_with("frozen at 10.90 s") && !f.fails), "{flags:?}");
    assert!(session.engine().event_log().iter().any(|(_, l)| l.starts_with("frozen at 10.90 s")));
}

#[test]
fn a_rewind_past_a_failure_starts_a_new_attempt_and_the_first_is_graded() {
    let s = lesson("lesson-both-pumps-fail");
    let mut session = trainee(&s);
    session.set_role(Role::Instructor);
    // The first attempt misses the supply-low deadline; the instructor rewinds to 10 s.
    session.run_line("start").expect_err("already started");
    let script_first = [(7.5, "ack"), (10.7, "ack")];
    for (t, line) in script_first {
        session.run_headless(t).expect("run");
        session.execute_as(Role::Trainee, line.parse().expect(line)).expect(line);
    }
    session.run_headless(18.7).expect("run");
    assert!(verdicts(&session)[1].0 == Verdict::Failed, "{:?}", verdicts(&session));
    let out = session.run_line("rewind 10").expect("rewind");
    assert_eq!(out.message, "rewound to t = 10.000 s", "rewind points sit on exact multiples");
    session.run_headless(10.7).expect("run");
    session.execute_as(Role::Trainee, "ack".parse().expect("cmd")).expect("ack");
    session.run_headless(11.2).expect("run");
    session.execute_as(Role::Trainee, "supply ghu".parse().expect("cmd")).expect("switch");
    session.run_headless(s.duration).expect("run");
    assert_eq!(session.attempts().len(), 1, "the cut attempt is kept");
    assert!(!session.attempts()[0].passed);
    assert!(session.attempts()[0].ended_by.contains("rewound to 10.000 s"), "{:?}", session.attempts());
    assert_eq!(session.grader().and_then(tvc_core::Grader::passed), Some(true), "the second attempt passes");
    let (graded, which) = session.graded_attempt().expect("graded");
    assert!(!graded && which.contains("attempt 1 of 2"), "the first attempt is graded: {which}");
    let rewind_flag =
        session.grader().expect("graded").flags().iter().find(|f| f.what.starts_with("rewind from 18.70 s"));
    assert!(
        rewind_flag.is_some_and(|f| (f.t - 18.7).abs() < 1e-6),
        "flagged when it was asked for, not at 0: {rewind_flag:?}"
    );
    // Saved, and graded again: every attempt is kept and the graded one is the first, as it
    // was live (gamed pass 3: the replay graded the last).
    let dir = std::env::temp_dir().join(format!("tvc-rewound-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("rewound.toml");
    std::fs::write(&file, session.saved_scenario(&file, true)).expect("save");
    let saved = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(saved.attempts.len(), 1, "the cut attempt is in the saved run");
    let r = tvc_core::regrade::regrade(&saved).expect("a lesson run");
    assert_eq!(r.attempts.len(), 2);
    assert_eq!(r.graded, 0);
    assert!(!r.passed && !r.attempts[0].passed && r.attempts[1].passed, "{r:?}");
    assert!(r.headline().starts_with("FAILED (attempt 1 of 2 graded"), "{}", r.headline());
    assert!((r.attempts[1].from - 10.0).abs() < 1e-9, "the second attempt starts at the rewind point");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn acting_before_the_cue_is_early_and_fails() {
    // The GHU at 10.4 s, before pump B fails: the supply never runs low.
    let s = lesson("lesson-both-pumps-fail");
    let mut session = trainee(&s);
    drive(&mut session, &s, &[(7.5, "ack"), (10.4, "supply ghu"), (11.0, "ack")]);
    let v = verdicts(&session);
    assert_eq!(v[1], (Verdict::Failed, "early: done at 10.40 s, before its cue".into()), "{v:?}");
    assert_eq!(passed(&session), Some(false));
    // Open loop before the hard-over has driven the nozzle away.
    let s = lesson("lesson-lvdt-hard-over");
    let mut session = trainee(&s);
    drive(&mut session, &s, &[(7.5, "ack"), (9.0, "controller open_loop"), (11.0, "ack")]);
    let v = verdicts(&session);
    assert!(v[1].0 == Verdict::Failed && v[1].1.starts_with("early: done at 9.00 s"), "{v:?}");
}

#[test]
fn each_occurrence_is_judged() {
    let s = lesson("lesson-torque-motors-lost");
    let mut only_first = trainee(&s);
    drive(&mut only_first, &s, &[(8.0, "ack")]);
    let v = verdicts(&only_first);
    assert!(v[0].0 == Verdict::Failed && v[0].1.contains("occurrence 2 at 10.50 s"), "{v:?}");
    let mut both = trainee(&s);
    drive(&mut both, &s, &[(8.0, "ack"), (11.5, "ack")]);
    let v = verdicts(&both);
    assert_eq!(v[0].0, Verdict::Passed, "{v:?}");
    assert!(v[0].1.starts_with("acknowledged 2 of 2 in time"), "the count is shown: {v:?}");
}

#[test]
fn blind_actions_are_flagged_and_fail() {
    let s = lesson("lesson-both-pumps-fail");
    let mut blind = trainee(&s);
    let acks: Vec<(f64, String)> = (1..80).map(|i| (f64::from(i) * 0.1, "ack".to_string())).collect();
    let mut script: Vec<(f64, &str)> = acks.iter().map(|(t, l)| (*t, l.as_str())).collect();
    script.push((11.2, "supply ghu"));
    script.sort_by(|a, b| a.0.total_cmp(&b.0));
    drive(&mut blind, &s, &script);
    let flags = blind.grader().expect("graded").flags();
    assert!(flags.iter().any(|f| f.what.contains("nothing to acknowledge") && f.fails && f.count > 10), "{flags:?}");
    assert_eq!(passed(&blind), Some(false));
    // Switching the controller 19 times.
    let mut guessing = trainee(&s);
    let switches: Vec<(f64, &str)> = (0..19)
        .map(|i| (7.7 + f64::from(i) * 0.1, if i % 2 == 0 { "controller ilcu" } else { "controller flcu" }))
        .collect();
    let mut script = vec![(7.5, "ack")];
    script.extend(switches);
    script.extend([(10.7, "ack"), (11.2, "supply ghu")]);
    drive(&mut guessing, &s, &script);
    let flags = guessing.grader().expect("graded").flags();
    assert!(flags.iter().any(|f| f.what.contains("controller switches") && f.fails), "{flags:?}");
    assert_eq!(passed(&guessing), Some(false));
}

#[test]
fn the_commanded_target_counts_not_the_spelling() {
    // The 1° pitch step with the arrow keys: ten nudges, a hold at 1°.
    let s = lesson("lesson-flight-ignition");
    let mut keys = trainee(&s);
    let nudges: Vec<(f64, &str)> = (0..10).map(|i| (1.0 + f64::from(i) * 0.02, "nudge pitch 0.1")).collect();
    drive(&mut keys, &s, &nudges);
    let v = verdicts(&keys);
    assert_eq!(v[1].0, Verdict::Passed, "a hold at 1° is the 1° step: {v:?}");
    // `hold rock 0.3` is the rock step, judged by Sec 2.8.
    let s = lesson("lesson-pqm1-prime-rock-step");
    let mut hold = trainee(&s);
    drive(&mut hold, &s, &[(0.5, "hold rock 0.3")]);
    let v = verdicts(&hold);
    assert_eq!((v[0].0, v[1].0), (Verdict::Passed, Verdict::Passed), "{v:?}");
    // The same sine again at 3 s: still commanded since 1.0 s.
    let s = lesson("lesson-pqm1-tilt-sine-1hz");
    let mut again = trainee(&s);
    drive(&mut again, &s, &[(1.0, "sine tilt 1 1"), (3.0, "sine tilt 1 1")]);
    let v = verdicts(&again);
    assert_eq!(v[0], (Verdict::Passed, "commanded at 1.00 s, kept 6 s".into()), "{v:?}");
}

#[test]
fn every_tolerance_and_grace_is_printed_with_its_criterion() {
    let s = lesson("lesson-pqm1-tilt-sine-1hz");
    let session = trainee(&s);
    let lines: Vec<String> = session.grader().expect("graded").criteria().iter().map(|c| c.goal.to_string()).collect();
    assert!(lines[0].contains("(within 10 %)"), "{lines:?}");
    assert!(lines[1].contains("±0.23°") && lines[1].contains("an excursion may last 0.5 s"), "{lines:?}");
}

#[test]
fn a_criterion_never_judged_is_not_a_pass() {
    // Without the pump failures there is no cue: nothing the trainee did is judged.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let text = std::fs::read_to_string(&path).expect("lesson").replace("failed = true", "failed = false");
    let s = Scenario::from_toml_str(&path, &text).expect("no failures").for_trainee();
    let mut session = trainee(&s);
    drive(&mut session, &s, &[]);
    let v = verdicts(&session);
    assert!(v.iter().all(|(v, _)| *v == Verdict::NotApplicable), "{v:?}");
    assert_eq!(passed(&session), Some(false), "n/a is not a pass");
}

/// What a trainee may type in the both-pumps lesson, at a time.
fn trainee_action() -> impl Strategy<Value = (f64, String)> {
    let line = prop_oneof![
        Just("ack".to_string()),
        Just("controller ilcu".to_string()),
        Just("controller flcu".to_string()),
        Just("controller open_loop".to_string()),
        Just("supply hpu".to_string()),
        Just("supply ghu_accumulator".to_string()),
        (-2.0..2.0f64).prop_map(|a| format!("step pitch {a:.2}")),
        (-2.0..2.0f64).prop_map(|a| format!("hold yaw {a:.2}")),
        (-0.5..0.5f64).prop_map(|d| format!("nudge pitch {d:.2}")),
        Just("toggle pump a".to_string()),
        Just("pump b ok".to_string()),
        Just("freeze".to_string()),
        Just("rewind 0".to_string()),
        Just("rate 0.1".to_string()),
    ];
    (0.0..20.9f64, line)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// The class, not the instances: no sequence of the trainee's actions passes the lesson
    /// when its required response (the switch to the GHU after the supply runs low) never
    /// happened, whatever else they do and even with the GHU selected early.
    #[test]
    fn no_trainee_actions_pass_without_the_required_response(
        mut actions in proptest::collection::vec(trainee_action(), 0..25),
        early_ghu in proptest::option::of(0.0..10.4f64),
    ) {
        let s = lesson("lesson-both-pumps-fail");
        if let Some(t) = early_ghu {
            actions.push((t, "supply ghu".to_string()));
        }
        actions.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut session = trainee(&s);
        let script: Vec<(f64, &str)> = actions.iter().map(|(t, l)| (*t, l.as_str())).collect();
        drive(&mut session, &s, &script);
        prop_assert_ne!(passed(&session), Some(true), "{:?} {:?}", script, verdicts(&session));
    }
}

#[test]
fn a_saved_lesson_run_keeps_its_lesson_and_grades_the_same_again() {
    let s = lesson("lesson-both-pumps-fail");
    let mut live = trainee(&s);
    drive(&mut live, &s, &[(7.5, "ack"), (9.0, "controller ilcu"), (10.7, "ack"), (11.2, "supply ghu")]);
    let dir = std::env::temp_dir().join(format!("tvc-saved-lesson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("ada.toml");
    live.run_line(&format!("save {}", file.display())).expect("save");
    let saved = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let kept = saved.lesson.as_ref().expect("the lesson is kept");
    let lesson = s.lesson.as_ref().expect("lesson");
    assert_eq!(kept, &lesson.for_trainee(), "objectives, criteria and rules as they were");
    // A trainee's seat writes what its board shows: not the instructor's notes.
    assert!(!lesson.instructor_notes.is_empty() && kept.instructor_notes.is_empty());
    let text = std::fs::read_to_string(&file).expect("file");
    assert!(!text.contains("Pump B fails at"), "{text}");
    // Graded again from the saved run: the trainee's recorded actions, the same verdicts.
    let mut again = Session::from_scenario(&saved);
    again.set_auto_debrief(false);
    again.run_headless(saved.duration).expect("replay");
    assert_eq!(verdicts(&again), verdicts(&live));
    assert_eq!(passed(&again), passed(&live));
    let text = std::fs::read_to_string(&file).expect("file");
    assert!(text.contains("by = \"operator\""), "the trainee's actions keep their author:\n{text}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn failure_times_may_be_drawn_from_a_range_with_a_seed_the_saved_run_keeps() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let text = std::fs::read_to_string(&path).expect("lesson");
    let text = text.replacen("t = 10.5\naction = \"pump\"", "t_range = [10.0, 11.5]\naction = \"pump\"", 1);
    let s = Scenario::from_toml_str(&path, &text).expect("randomised");
    assert!(s.is_randomised());
    let pump_b = |s: &Scenario| {
        s.events
            .iter()
            .find(|(_, e)| matches!(e, tvc_core::Event::Pump { pump: tvc_core::Axis::Rock, failed: true }))
            .map(|(t, _)| *t)
            .expect("pump B fails")
    };
    let times: Vec<f64> = (1..=8).map(|seed| pump_b(&s.with_seed(seed))).collect();
    assert!(times.iter().all(|t| (10.0..11.5).contains(t)), "within the range: {times:?}");
    assert!(times.windows(2).any(|w| w[0] != w[1]), "seeds draw different times: {times:?}");
    assert_eq!(pump_b(&s.with_seed(3)), pump_b(&s.with_seed(3)), "the same seed, the same time");
    // A trainee's run on seed 3, saved: the seed and the drawn time are in the file, and the
    // run graded again is the same run.
    let seeded = s.with_seed(3).for_trainee();
    let mut live = trainee(&seeded);
    let t_b = pump_b(&seeded);
    drive(&mut live, &seeded, &[(7.5, "ack"), (t_b + 1.2, "ack")]);
    let dir = std::env::temp_dir().join(format!("tvc-seeded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("run.toml");
    live.run_line(&format!("save {}", file.display())).expect("save");
    let saved = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    // The trainee's seat keeps no seed (with it, a run predicts the failure to the
    // millisecond); the instructor's save keeps it.
    assert_eq!(saved.seed, None);
    let as_instructor = live.saved_scenario(&file, true);
    assert!(as_instructor.contains("seed = 3"), "{as_instructor}");
    assert!(!saved.is_randomised(), "the saved run carries the times drawn");
    assert!((pump_b(&saved) - t_b).abs() < 1e-9, "{} against {t_b}", pump_b(&saved));
    let mut again = Session::from_scenario(&saved);
    again.set_auto_debrief(false);
    again.run_headless(saved.duration).expect("replay");
    assert_eq!(verdicts(&again), verdicts(&live));
    // A range must be a range, on a failure.
    let bad = text.replacen("t_range = [10.0, 11.5]", "t_range = [11.5, 10.0]", 1);
    let e = Scenario::from_toml_str(&path, &bad).expect_err("reversed");
    assert!(e.to_string().contains("t_range") && e.to_string().contains("earliest time first"), "{e}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_saved_run_reviewed_shows_each_moment_and_steps_from_mark_to_mark() {
    let s = lesson("lesson-both-pumps-fail");
    let mut live = trainee(&s);
    drive(&mut live, &s, &[(7.5, "ack"), (10.7, "ack"), (11.2, "supply ghu")]);
    let dir = std::env::temp_dir().join(format!("tvc-review-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("run.toml");
    live.run_line(&format!("save {}", file.display())).expect("save");
    let saved = Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    let mut review = Session::review(&saved).expect("review");
    let tl = review.timeline().expect("a timeline").clone();
    assert!((tl.end - s.duration).abs() < 1e-9);
    let kinds = |k: tvc_core::review::MarkKind| tl.marks.iter().filter(|m| m.kind == k).count();
    assert_eq!(kinds(tvc_core::review::MarkKind::Fault), 2, "{:?}", tl.marks);
    assert_eq!(kinds(tvc_core::review::MarkKind::Action), 3, "the trainee's three actions: {:?}", tl.marks);
    assert!(kinds(tvc_core::review::MarkKind::Alarm) >= 3);
    assert!(tl.marks.iter().any(|m| m.text.starts_with("criterion 2: PASS")), "{:?}", tl.marks);
    // To 1.0 s: before the first failure, nothing judged yet; the timeline keeps the whole run.
    review.run_line("seek 1").expect("seek");
    assert!((review.engine().time() - 1.0).abs() < 1e-9);
    assert!(verdicts(&review).iter().all(|(v, _)| *v == Verdict::Waiting), "{:?}", verdicts(&review));
    assert!(!review.engine().supply().pump_failed[0]);
    assert!(review.timeline().expect("timeline").history.latest().is_some_and(|r| r[0] > 20.9));
    // The next mark is pump A's failure at 7 s; the state there has it failed.
    let out = review.run_line("mark next").expect("next");
    assert!(out.message.contains("t = 7.000 s") && out.message.contains("pump A"), "{}", out.message);
    assert!(review.engine().supply().pump_failed[0]);
    // Back and forth is the same moment, exactly.
    review.run_line("seek 10.8").expect("seek");
    let there = review.engine().sample(review.engine().time());
    review.run_line("seek 0.5").expect("seek");
    review.run_line("seek 10.8").expect("seek");
    assert_eq!(review.engine().sample(review.engine().time()), there, "a moment is the same however reached");
    let v = verdicts(&review);
    assert_eq!((v[0].0, v[1].0), (Verdict::Passed, Verdict::Watching), "the supply-low cue open at 10.8 s: {v:?}");
    // Outside a review there is no timeline to seek in.
    assert!(live.run_line("seek 1").is_err());
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn armed_malfunctions_keep_their_identifiers() {
    // The lesson's own armed note is listed too; disarming by identifier never removes the
    // wrong one, however the list changed.
    let s = lesson("lesson-both-pumps-fail");
    let mut session = trainee(&s);
    session.set_role(Role::Instructor);
    let a = session.run_line("arm pump b fail at 6").expect("arm");
    let b = session.run_line("arm tm rock 2 on alarm supply_low").expect("arm");
    let id = |m: &str| m.split_once('#').and_then(|(_, r)| r.split(':').next()).map(str::to_string).expect("id");
    let (ia, ib) = (id(&a.message), id(&b.message));
    assert_ne!(ia, ib);
    session.run_line(&format!("disarm {ia}")).expect("disarm the first");
    let left: Vec<String> = session.armed().iter().map(|(n, t)| format!("#{n}: {t}")).collect();
    assert!(left.iter().any(|l| l.starts_with(&format!("#{ib}:")) && l.contains("rock")), "{left:?}");
    assert!(!left.iter().any(|l| l.starts_with(&format!("#{ia}:"))), "{left:?}");
    // The identifier of the one left is still its own.
    session.run_line(&format!("disarm {ib}")).expect("disarm the second by its own id");
    assert!(session.run_line(&format!("disarm {ia}")).is_err(), "an identifier is never reused");
}
