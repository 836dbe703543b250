//! The desktop console driven headless by accessible label, as an operator would: every test
//! asserts the session's state, not the pixels. The session runs on a manual clock that the
//! test moves frame by frame, so each run is the same.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use tvc_core::RunState;
use tvc_core::bindings::ViewChange;
use tvc_core::control::sensing::{SensorFault, Transducer};
use tvc_core::{ControllerKind, Shape, SupplyKind};
use tvc_faces::clock::ManualClock;
use tvc_gui::{ConsoleApp, Prefs, Tab};

const FRAME: f64 = 1.0 / 60.0;

fn console(config: &str) -> (Harness<'static, ConsoleApp>, ManualClock) {
    let clock = ManualClock::default();
    let app = ConsoleApp::on_config(config, Box::new(clock.clone()), Prefs::default()).expect("embedded config");
    let h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    (h, clock)
}

/// Run `frames` frames, the wall clock moving one display frame each.
fn frames(h: &mut Harness<'static, ConsoleApp>, clock: &ManualClock, frames: usize) {
    for _ in 0..frames {
        clock.advance(FRAME);
        h.step();
    }
}

#[test]
fn the_session_follows_the_wall_clock_not_the_frame_count() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 30);
    let t = h.state().session().engine().time();
    assert!((t - 0.5).abs() < 2e-3, "30 frames of 1/60 s at 1× are 0.5 s simulated, got {t}");
    // Ten frames that take no wall time move nothing.
    for _ in 0..10 {
        h.step();
    }
    assert!((h.state().session().engine().time() - t).abs() < 1e-9);
}

#[test]
fn commands_a_step_and_a_sine_by_label() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 3);
    h.get_by_label("sine").click();
    frames(&mut h, &clock, 1);
    h.get_by_label("amplitude").set_value_accesskit(0.5);
    frames(&mut h, &clock, 1);
    h.get_by_label("frequency").set_value_accesskit(2.0);
    frames(&mut h, &clock, 1);
    h.get_by_label("apply to pitch").click();
    frames(&mut h, &clock, 2);
    let w = *h.state().session().engine().commands().get(tvc_core::Channel::Pitch);
    assert_eq!((w.shape, w.amplitude, w.frequency), (Shape::Sine, 0.5, 2.0));

    h.get_by_label("step").click();
    frames(&mut h, &clock, 1);
    h.get_by_label("amplitude").set_value_accesskit(1.5);
    frames(&mut h, &clock, 1);
    h.get_by_label("apply to pitch").click();
    frames(&mut h, &clock, 60);
    let w = *h.state().session().engine().commands().get(tvc_core::Channel::Pitch);
    assert_eq!((w.shape, w.amplitude), (Shape::Step, 1.5));
    let pitch = h.state().session().engine().sample(0.0).pitch_deg;
    assert!(pitch > 1.0, "the nozzle follows the step: {pitch}");
    // Nudge buttons are the terminal's arrow keys.
    h.get_by_label("yaw +0.5°").click();
    frames(&mut h, &clock, 1);
    let w = *h.state().session().engine().commands().get(tvc_core::Channel::Yaw);
    assert_eq!((w.shape, w.offset), (Shape::Hold, 0.5), "a hold's value is its offset");
}

#[test]
fn an_out_of_range_command_is_refused_with_its_message_beside_the_form() {
    let (mut h, clock) = console("flight");
    h.get_by_label("amplitude").set_value_accesskit(12.0);
    frames(&mut h, &clock, 1);
    h.get_by_label("apply to pitch").click();
    frames(&mut h, &clock, 2);
    let shown = h.query_all_by_label_contains("refused: amplitude: pitch peaks at 12 deg").count();
    assert_eq!(shown, 2, "beside the form and in the message list");
    let feedback = h.state().form().feedback.clone().expect("an answer");
    assert!(feedback.is_err_and(|e| e.to_string().contains("beyond the gimbal limit")));
    assert_eq!(h.state().session().engine().commands().get(tvc_core::Channel::Pitch).shape, Shape::Hold);
}

#[test]
fn switches_controller_and_supply() {
    let (mut h, clock) = console("flight");
    h.get_by_label("ilcu").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().controller_kind(), ControllerKind::Ilcu);
    h.get_by_label("feedback_linearized").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().controller_kind(), ControllerKind::FeedbackLinearized);
    h.get_by_label("ghu").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().supply().kind, SupplyKind::Ghu);
}

#[test]
fn injects_and_clears_each_fault_kind_from_the_faults_panel() {
    let (mut h, clock) = console("flight");
    h.get_by_label("tilt torque motors 1").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().faults().torque_motors, [1, 3]);
    h.get_by_label("tilt torque motors 3").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().faults().torque_motors, [3, 3]);

    h.get_by_label("fail pump A").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().supply().pump_failed, [true, false]);
    h.get_by_label("restore pump A").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().supply().pump_failed, [false, false]);

    h.get_by_label("rock pressure 2").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("rock pressure 2: hard_over").click();
    frames(&mut h, &clock, 2);
    let faults = |h: &Harness<'static, ConsoleApp>| {
        h.state().session().engine().sensors().triplex(1, Transducer::Pressure).faults()
    };
    assert_eq!(faults(&h), [None, Some(SensorFault::HardOver), None]);
    h.get_by_label("rock pressure 2").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("rock pressure 2: healthy").click();
    frames(&mut h, &clock, 2);
    assert_eq!(faults(&h), [None; 3]);
    h.get_by_label("tilt position 1").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("tilt position 1: fail_zero").click();
    frames(&mut h, &clock, 2);
    let f = h.state().session().engine().sensors().triplex(0, Transducer::Position).faults();
    assert_eq!(f, [Some(SensorFault::FailZero), None, None]);
}

#[test]
fn each_configuration_opens_on_its_own_controller() {
    // Sec 2.6: the PQM-1 Pathfinder tests ran on the ILCU; the FLCU came later.
    for (config, kind) in
        [("pqm1", ControllerKind::Ilcu), ("pqm1-prime", ControllerKind::Flcu), ("flight", ControllerKind::Flcu)]
    {
        let (h, _) = console(config);
        assert_eq!(h.state().session().engine().controller_kind(), kind, "{config}");
    }
}

#[test]
fn preferences_survive_a_restart() {
    // eframe hands the app a key-value storage; what `save` writes is what the next start reads.
    #[derive(Default)]
    struct Memory(std::collections::HashMap<String, String>);
    impl eframe::Storage for Memory {
        fn get_string(&self, key: &str) -> Option<String> {
            self.0.get(key).cloned()
        }
        fn set_string(&mut self, key: &str, value: String) {
            self.0.insert(key.to_string(), value);
        }
        fn remove_string(&mut self, key: &str) {
            self.0.remove(key);
        }
        fn flush(&mut self) {}
    }
    let (mut h, clock) = console("pqm1");
    h.get_by_label("nozzle attitude").click();
    frames(&mut h, &clock, 2);
    h.state_mut().chart_view_mut().time.set_window(10.0);
    frames(&mut h, &clock, 1);
    let mut storage = Memory::default();
    eframe::App::save(h.state_mut(), &mut storage);
    let prefs: Prefs = eframe::get_value(&storage, tvc_gui::console::PREFS_KEY).expect("saved");
    assert_eq!((prefs.config.as_str(), prefs.tab, prefs.window), ("pqm1", Tab::Attitude, 10.0));
}

#[test]
fn injects_faults_from_the_hydraulic_circuit() {
    let (mut h, clock) = console("flight");
    h.get_by_label("hydraulic circuit").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().prefs().tab, Tab::Circuit);
    h.get_by_role_and_label(egui::Role::Button, "pump B").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("pump B faults").get_by_label("fail pump B").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().supply().pump_failed, [false, true]);
    assert_eq!(h.state().part_menu(), None, "the menu closes once a fault is chosen");

    h.get_by_role_and_label(egui::Role::Button, "rock servovalve").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("rock servovalve faults").get_by_label("rock servovalve: 2 of 3 torque motors").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().faults().torque_motors, [3, 2]);

    h.get_by_role_and_label(egui::Role::Button, "tilt position transducer 1").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("tilt position 1: stuck").click();
    frames(&mut h, &clock, 2);
    let f = h.state().session().engine().sensors().triplex(0, Transducer::Position).faults();
    assert_eq!(f, [Some(SensorFault::Stuck), None, None]);
}

#[test]
fn acknowledges_an_alarm_from_the_table() {
    let (mut h, clock) = console("flight");
    // A hard-over LVDT disagrees with the other two at once.
    let _ = h.state_mut().session_mut().run_line("xducer tilt position 3 hard_over");
    frames(&mut h, &clock, 6);
    assert!(h.state().session().engine().alarms().unacknowledged() > 0);
    h.get_by_label_contains("alarms (").click();
    frames(&mut h, &clock, 2);
    h.get_by_label("acknowledge tilt LVDT 3 disagrees").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.state().session().engine().alarms().unacknowledged(), 0);
    // The disagreement and the fault's own alarm (transducer failed), both still active.
    assert_eq!(h.get_all_by_label_contains("active, acknowledged").count(), 2);
}

#[test]
fn starts_and_stops_a_recording() {
    let dir = std::env::temp_dir().join(format!("tvc-gui-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let (mut h, clock) = console("flight");
    h.state_mut().session_mut().set_record_dir(&dir);
    h.get_by_label("record").click();
    frames(&mut h, &clock, 12);
    let path = h.state().session().engine().recording().map(|r| r.path().to_path_buf()).expect("recording");
    h.get_by_label("stop recording").click();
    frames(&mut h, &clock, 1);
    assert!(h.state().session().engine().recording().is_none());
    let rows = std::fs::read_to_string(&path).expect("csv").lines().count();
    assert!(rows > 150, "about 0.18 s at 1 ms: {rows} lines");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn freezes_and_resumes() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 3);
    h.get_by_label("freeze").click();
    frames(&mut h, &clock, 1);
    assert_eq!(h.state().session().run_state(), RunState::Frozen);
    let t = h.state().session().engine().time();
    frames(&mut h, &clock, 30);
    assert_eq!(h.state().session().engine().time(), t, "frozen: time stands still");
    h.get_by_label("resume").click();
    frames(&mut h, &clock, 30);
    assert_eq!(h.state().session().run_state(), RunState::Running);
    assert!(h.state().session().engine().time() > t + 0.4);
}

#[test]
fn keys_match_the_terminal_console() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 2);
    h.key_press(egui::Key::C);
    frames(&mut h, &clock, 1);
    assert_eq!(h.state().session().engine().controller_kind(), ControllerKind::FeedbackLinearized, "FLCU → next");
    h.key_press(egui::Key::ArrowUp);
    frames(&mut h, &clock, 1);
    assert_eq!(h.state().session().engine().commands().get(tvc_core::Channel::Pitch).offset, 0.5);
    h.key_press(egui::Key::F);
    frames(&mut h, &clock, 1);
    assert!(h.state().session().engine().supply().pump_failed[0]);
    h.key_press(egui::Key::Space);
    frames(&mut h, &clock, 1);
    assert_eq!(h.state().session().run_state(), RunState::Frozen);
}

#[test]
fn the_command_line_runs_the_terminal_parser_with_history() {
    let (mut h, clock) = console("flight");
    let line = h.get_by_label("command line");
    line.focus();
    line.type_text("step yaw 1.25");
    frames(&mut h, &clock, 1);
    h.key_press(egui::Key::Enter);
    frames(&mut h, &clock, 2);
    let w = *h.state().session().engine().commands().get(tvc_core::Channel::Yaw);
    assert_eq!((w.shape, w.amplitude), (Shape::Step, 1.25));
    assert_eq!(h.state().session().line_history().back().map(String::as_str), Some("step yaw 1.25"));
    assert!(h.state().command_line().is_empty());
    h.state_mut().recall_line(-1);
    assert_eq!(h.state().command_line(), "step yaw 1.25", "↑ recalls the last line");
    // A refusal reaches the same message list as the terminal's.
    h.state_mut().submit_line("tm tilt 7");
    frames(&mut h, &clock, 1);
    assert!(h.state().session().messages().back().is_some_and(|m| m.starts_with("refused")));
}

#[test]
fn box_zoom_pauses_the_charts_and_reset_follows_live_again() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 120);
    let v = &mut h.state_mut().chart_view_mut();
    v.time.key(ViewChange::Scroll(-0.5), (0.0, 2.0)).expect("a chart key");
    assert!(v.time.paused());
    frames(&mut h, &clock, 30);
    let end = h.state().chart_view().time.end().expect("paused");
    assert!(end < h.state().session().engine().time(), "a paused view stays where it is while the simulation runs on");
    h.get_by_label("reset zoom").click();
    frames(&mut h, &clock, 1);
    assert_eq!(h.state().chart_view().time.end(), None);
}

#[test]
fn the_analysis_runs_off_the_ui_thread_with_progress() {
    let (mut h, clock) = console("flight");
    h.get_by_label("analysis").click();
    frames(&mut h, &clock, 1);
    h.state_mut().session_mut().execute(tvc_core::Command::Controller(ControllerKind::Ilcu)).expect("ilcu");
    h.get_by_label("run analysis").click();
    frames(&mut h, &clock, 2);
    // The UI keeps stepping while the worker computes.
    let t = h.state().session().engine().time();
    frames(&mut h, &clock, 5);
    assert!(h.state().session().engine().time() > t);
    h.state_mut().analysis_mut().expect("job").wait();
    frames(&mut h, &clock, 2);
    let a = h.state().analysis().and_then(|j| j.result()).expect("done").as_ref().expect("ok");
    assert_eq!(a.loops.len(), 1, "the ILCU position loop");
    assert!(h.query_all_by_label("ILCU position loop").count() >= 1, "the margins table names the loop");
    assert_eq!(a.controllers[0].steps.len(), 4, "0.3°, 1°, 4.5°, 6° steps");
}

#[test]
fn frozen_the_app_idles_and_running_it_repaints() {
    let (mut h, clock) = console("flight");
    frames(&mut h, &clock, 2);
    assert!(h.try_run().is_err(), "running, every frame asks for the next");
    h.get_by_label("freeze").click();
    frames(&mut h, &clock, 1);
    let steps = h.try_run().expect("frozen, the app settles and asks for no repaint");
    assert!(steps <= 5, "{steps} frames to settle");
}

#[test]
fn the_alarm_table_sorts_by_time_and_filters() {
    let (mut h, clock) = console("flight");
    let _ = h.state_mut().session_mut().run_line("xducer tilt position 3 hard_over");
    frames(&mut h, &clock, 30);
    let _ = h.state_mut().session_mut().run_line("xducer rock pressure 1 hard_over");
    frames(&mut h, &clock, 30);
    let s = h.state().board();
    let all = tvc_gui::tables::alarm_rows(s, &tvc_gui::tables::TableView::default());
    assert!(all.len() >= 2 && all.windows(2).all(|w| w[0].0 <= w[1].0), "oldest first: {all:?}");
    let newest =
        tvc_gui::tables::alarm_rows(s, &tvc_gui::tables::TableView { newest_first: true, ..Default::default() });
    assert_eq!(newest.first(), all.last());
    let rock =
        tvc_gui::tables::alarm_rows(s, &tvc_gui::tables::TableView { filter: "ROCK".into(), ..Default::default() });
    assert!(!rock.is_empty() && rock.iter().all(|r| r.1.contains("rock")), "{rock:?}");
    assert!(rock.iter().all(|r| r.2 == "active, unacknowledged"));
}

#[test]
fn a_lesson_shows_its_criteria_as_they_are_judged() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let lesson = tvc_core::Scenario::load(&path).expect("lesson").for_trainee();
    let mut session = tvc_core::Session::from_scenario(&lesson);
    session.set_auto_debrief(false);
    session.run_line("start").expect("start");
    session.run_headless(7.5).expect("run");
    let clock = ManualClock::default();
    let app = ConsoleApp::new(session, Box::new(clock.clone()), Prefs::default());
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    frames(&mut h, &clock, 2);
    h.get_by_label_contains(
        "[watching] pump_failed rises: acknowledge within 3 s of each rising: occurrence 1 since 7.00 s",
    );
    h.get_by_label_contains("[waiting] supply_low rises: supply to ghu within 8 s of each rising");
    // The trainee acknowledges from the alarm bar: the criterion passes on screen.
    h.state_mut().session_mut().run_line("ack").expect("ack");
    frames(&mut h, &clock, 2);
    h.get_by_label_contains(
        "[PASS] pump_failed rises: acknowledge within 3 s of each rising: acknowledged 1 of 1 in time, the slowest after 0.5",
    );
}

#[test]
fn the_event_log_collapses_repeats_and_filters_by_kind() {
    let (mut h, clock) = console("pqm1");
    let _ = h.state_mut().session_mut().run_line("square tilt 2 2");
    frames(&mut h, &clock, 150);
    let _ = h.state_mut().session_mut().run_line("controller flcu");
    frames(&mut h, &clock, 60);
    h.get_by_label("event log").click();
    frames(&mut h, &clock, 2);
    // The repeats are one row with their count; the controller switch is in view.
    assert!(h.query_all_by_label_contains("spool at stop (×").count() >= 1);
    h.get_by_label_contains("operator: controller: flcu");
    h.get_by_label("operator actions").click();
    frames(&mut h, &clock, 2);
    assert_eq!(h.query_all_by_label_contains("spool at stop").count(), 0, "only the operator's lines");
    h.get_by_label_contains("operator: controller: flcu");
}
