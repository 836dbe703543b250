//! Image snapshots of the main views, rendered on the CPU through wgpu (Mesa's lavapipe or
//! llvmpipe). The session runs a fixed script on a manual clock and is frozen before the
//! picture, so the app stops asking for repaints and the image is the same run to run;
//! `UPDATE_SNAPSHOTS=1` rewrites an image that no longer matches.

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable};
use tvc_faces::clock::ManualClock;
use tvc_gui::{ConsoleApp, Prefs, Tab};

fn scripted(lines: &[&str], seconds: f64, tab: Tab) -> Harness<'static, ConsoleApp> {
    let clock = ManualClock::default();
    let mut app = ConsoleApp::on_config("flight", Box::new(clock.clone()), Prefs::default()).expect("flight");
    app.set_show_timing(false);
    app.set_tab(tab);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    for line in lines {
        h.state_mut().session_mut().run_line(line).expect(line);
    }
    let frames = (seconds * 60.0).round() as usize;
    for _ in 0..frames {
        clock.advance(1.0 / 60.0);
        h.step();
    }
    h.state_mut().session_mut().run_line("freeze").expect("freeze");
    h.run();
    h
}

#[test]
fn main_view_with_live_charts() {
    let mut h = scripted(&["sine pitch 1 1", "step yaw 0.5"], 3.0, Tab::Charts);
    h.snapshot("main_view");
}

#[test]
fn circuit_with_a_failed_pump_and_a_lost_torque_motor() {
    let mut h =
        scripted(&["pump a fail", "tm rock 2", "xducer tilt position 2 hard_over", "step pitch 1"], 1.0, Tab::Circuit);
    h.get_by_label("pump A");
    h.snapshot("circuit_failed_pump_lost_torque_motor");
}

#[test]
fn attitude_view_with_its_trail() {
    let mut h = scripted(&["sine pitch 2 0.5", "sine yaw 1.5 1"], 2.0, Tab::Attitude);
    h.snapshot("attitude_view");
}

#[test]
fn analysis_view_of_the_flcu() {
    let mut h = scripted(&[], 0.1, Tab::Analysis);
    h.state_mut().start_analysis();
    h.state_mut().analysis_mut().expect("job").wait();
    h.run();
    h.snapshot("analysis_flcu");
}

/// A console on a lesson as the trainee's console opens it (without the model answer).
fn on_lesson(name: &str) -> (Harness<'static, ConsoleApp>, ManualClock) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../assets/scenarios/{name}.toml"));
    let lesson = tvc_core::Scenario::load(&path).expect("lesson").for_trainee();
    let mut session = tvc_core::Session::from_scenario(&lesson);
    session.set_auto_debrief(false);
    let clock = ManualClock::default();
    let mut app = ConsoleApp::new(session, Box::new(clock.clone()), Prefs::default());
    app.set_show_timing(false);
    let h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    (h, clock)
}

#[test]
fn a_lessons_briefing() {
    let (mut h, _clock) = on_lesson("lesson-both-pumps-fail");
    h.run();
    h.get_by_label("start the lesson (Enter)");
    h.get_by_label("· supply_low rises: supply to ghu within 8 s of each rising");
    h.get_by_label_contains("this console has the trainee's authority");
    assert_eq!(h.query_all_by_label_contains("Pump A fails at 7 s").count(), 0, "no failure schedule");
    h.snapshot("lesson_briefing");
    // The button starts it.
    h.get_by_label("start the lesson (Enter)").click();
    h.step();
    h.step();
    assert_eq!(h.state().session().run_state(), tvc_core::RunState::Running);
}

#[test]
fn the_trainees_view_shows_no_armed_malfunction() {
    let (mut h, clock) = on_lesson("lesson-lvdt-hard-over");
    let s = h.state_mut().session_mut();
    s.execute_as(tvc_core::Role::Instructor, "arm pump b fail when rock_deg above 3".parse().expect("arm"))
        .expect("the instructor arms");
    s.run_line("start").expect("start");
    for _ in 0..150 {
        clock.advance(1.0 / 60.0);
        h.step();
    }
    h.state_mut()
        .session_mut()
        .execute_as(tvc_core::Role::Instructor, tvc_core::Command::Freeze(true))
        .expect("freeze");
    h.run();
    assert_eq!(h.query_all_by_label_contains("armed malfunctions").count(), 0);
    let leaks: Vec<String> = h
        .query_all_by_label_contains("rock_deg above 3")
        .map(|n| format!("{:?}", n.accesskit_node().label()))
        .collect();
    assert!(leaks.is_empty(), "{leaks:?}");
    assert_eq!(h.query_all_by_label_contains("instructor's notes").count(), 0);
    h.get_by_label_contains("[waiting] position_error rises");
    h.snapshot("trainee_view");
    // The same console with the instructor's authority shows the schedule.
    h.state_mut().session_mut().set_role(tvc_core::Role::Instructor);
    h.run();
    h.get_by_label_contains("rock_deg above 3");
    h.get_by_label("instructor's notes");
}

#[test]
fn a_reviewed_run_with_its_timeline() {
    // A lesson with its model answer is what a trainee's saved run looks like.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let saved = tvc_core::Scenario::load(&path).expect("lesson");
    let session = tvc_core::Session::review(&saved).expect("review");
    let clock = ManualClock::default();
    let mut app = ConsoleApp::new(session, Box::new(clock.clone()), Prefs::default());
    app.set_show_timing(false);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    h.run();
    h.get_by_label_contains("review t = 21.000 / 21.000 s");
    h.get_by_label("review timeline");
    h.snapshot("review_timeline");
    // A click in the middle of the strip puts the run at half its length; the next-mark
    // button then goes to the next mark after it (pump B's failure at 10.5 s, or the alarm
    // it raises just after).
    h.get_by_label("review timeline").click();
    h.run();
    let t = h.state().session().engine().time();
    assert!((t - 10.5).abs() < 0.05, "seeked to the middle: {t}");
    h.get_by_label("next mark (.) ▶").click();
    h.run();
    let e = h.state().session().engine();
    assert!(e.supply().pump_failed[1] && e.time() > t && e.time() < 10.7, "pump B failed at the mark, {} s", e.time());
}

/// A small campaign's result as `tvc campaign --out DIR` writes it.
fn campaign_dir() -> std::path::PathBuf {
    use tvc_core::analysis::campaign;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml");
    let faults = ["tm rock 1", "tm rock 2", "pump a fail"].map(|w| campaign::parse_fault(w).expect("fault"));
    let plan = campaign::Plan {
        scenario: tvc_core::Scenario::load(&path).expect("scenario"),
        faults: campaign::with_pairs(&faults, false),
        times: vec![0.3, 0.6, 0.9],
        controllers: vec![tvc_core::ControllerKind::Flcu, tvc_core::ControllerKind::Ilcu],
    };
    let rows: Vec<Vec<String>> =
        campaign::run(&plan, None, 2, &|| {}).expect("runs").into_iter().map(|r| r.cells).collect();
    let dir = std::env::temp_dir().join(format!("tvc-gui-campaign-{}", std::process::id()));
    campaign::save(&dir, &rows, Some(&campaign::plan_toml(&path, &plan).expect("plan"))).expect("save");
    dir
}

#[test]
fn the_campaign_tab_shows_the_heatmap_and_opens_a_case_beside_its_twin() {
    let dir = campaign_dir();
    let view = tvc_faces::campaign::CampaignView::open(&dir).expect("opens");
    let app = ConsoleApp::on_config("flight", Box::new(ManualClock::default()), Prefs::default()).expect("flight");
    let mut app = app.with_campaign(view).expect("the worst case runs");
    app.set_show_timing(false);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    h.run();
    h.get_by_label("campaign of flight 5 Hz pitch sine");
    h.get_by_label("flcu: tm rock 1");
    h.get_by_label("ilcu: pump a fail");
    h.get_by_label("severity ▼");
    h.snapshot("campaign");
    // Sorting by the failure mode: a click on its heading.
    h.get_by_label("failure mode").click();
    h.run();
    assert_eq!(h.state().campaign().map(|v| v.sort), Some((2, false)));
    // A click on a case's row selects it; "open case N" runs it, on the workbench, with its
    // healthy twin as the ghost.
    let target = h.state().campaign().map(|v| v.order[3]).expect("a row");
    let mode = h.state().campaign().map(|v| v.cells(target)[2].to_string()).expect("cell");
    h.get_by_label(&target.to_string()).click();
    h.run();
    h.get_by_label(&format!("open case {target}")).click();
    h.run();
    let app = h.state();
    assert_eq!(app.prefs().tab, Tab::Workbench);
    assert_eq!(app.campaign().and_then(|v| v.opened), Some(target));
    assert_eq!(app.workbench().ghost.as_ref().map(|g| g.label.as_str()), Some("healthy twin"));
    assert!(app.workbench().message.starts_with(&format!("case {target}: {mode} at ")), "{}", app.workbench().message);
    let _ = std::fs::remove_dir_all(&dir);
}

/// A store of ada's four runs of "Both pumps fail", each acknowledged and switched sooner
/// than the last (real runs: her actions at those times; the first acknowledgement too late,
/// a fail), and grace's one, late again.
fn records_store(dir: &std::path::Path) -> String {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let lesson = tvc_core::Scenario::load(&path).expect("lesson").without_operator();
    let target = dir.join("records.sqlite").display().to_string();
    let store = tvc_records::Store::open(&target).expect("store");
    let runs: [(&str, f64, f64); 5] =
        [("ada", 3.5, 6.0), ("ada", 2.1, 4.5), ("ada", 1.6, 3.6), ("ada", 1.2, 2.9), ("grace", 3.4, 7.0)];
    for (k, (trainee, ack, supply)) in runs.into_iter().enumerate() {
        let mut s = tvc_core::Session::from_scenario(&lesson);
        s.set_trainee(trainee);
        s.set_auto_debrief(false);
        s.run_line("start").expect("the briefing ends");
        // The pumps fail at 7 s and 10.5 s; supply-low rises 0.12 s after the second.
        for (t, line) in [(7.0 + ack, "ack"), (10.5 + ack.min(2.9), "ack"), (10.62 + supply, "supply ghu")] {
            s.run_headless(t).expect("runs");
            s.run_line(line).expect(line);
        }
        s.run_headless(lesson.duration).expect("runs");
        let mut head = tvc_records::RunHead::new(tvc_records::Route::Console, trainee, Some(&path));
        head.started = format!("2026-12-{:02}T09:00:00Z", 14 + 2 * k);
        head.id = format!("2026121{k}T090000Z-{trainee}-0000000{k}");
        // Saved as a console saves a graded run, so that its review opens from the records.
        let saved = dir.join(format!("run-{k}-session.toml"));
        s.write_saved(&saved, false).expect("saved run");
        let files = [("saved", saved)];
        let r = tvc_records::RunRecord::of(&s, &head, 30.0, tvc_records::Status::Finished, &files).expect("a lesson");
        store.save(&r).expect("saved");
    }
    target
}

#[test]
fn records_view_of_a_trainees_trend_and_a_lessons_statistics() {
    let dir = std::env::temp_dir().join(format!("tvc-gui-records-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let target = records_store(&dir);
    let clock = ManualClock::default();
    let view = tvc_gui::records::RecordsView::open(&target).expect("opens");
    let mut app =
        ConsoleApp::on_config("flight", Box::new(clock.clone()), Prefs::default()).expect("flight").with_records(view);
    app.set_show_timing(false);
    app.set_tab(Tab::Records);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    h.state_mut().session_mut().run_line("freeze").expect("freeze");
    h.run();
    // ada's runs, oldest first: the slowest reaction in time falls run by run (6.0, 4.5, 3.6,
    // 2.9 s: the supply switches; her first run's late acknowledgement has none).
    let slowest: Vec<f64> = h
        .state_mut()
        .records_view()
        .expect("the tab")
        .runs()
        .iter()
        .map(|r| r.graded().expect("graded").cues.iter().filter_map(|c| c.reaction_s).fold(0.0, f64::max))
        .collect();
    assert_eq!(slowest.len(), 4);
    for (got, want) in slowest.iter().zip([6.0, 4.5, 3.6, 2.9]) {
        assert!((got - want).abs() < 1e-3, "{slowest:?}");
    }
    h.get_by_label("Both pumps fail: 3 of 4 passed");
    h.snapshot("records_trainee");
    h.get_by_label("Both pumps fail").click();
    h.run();
    h.get_by_label("5 run(s) recorded, 5 graded and finished: 3 passed (60 %)");
    h.snapshot("records_lesson");
    // Back on ada, her first run's "review" opens it in review on the charts.
    h.get_by_label("ada").click();
    h.run();
    h.get_all_by_label("review").next().expect("a review button").click();
    h.run();
    assert_eq!(h.state().prefs().tab, Tab::Charts);
    let timeline = h.state().session().timeline().expect("the run is in review");
    assert!(!timeline.marks.is_empty(), "its marks to step through");
    assert_eq!(h.state().session().trainee(), Some("ada"));
    let _ = std::fs::remove_dir_all(&dir);
}
