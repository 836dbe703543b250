//! Snapshots and rewind: a run continued from a restored snapshot gives the telemetry of the
//! uninterrupted run, bit for bit, whatever happened between the snapshot and the restore.
//! Snapshot times are chosen where hidden state matters most: mid-slew (filters and the
//! Dahl state moving), during the current blend of a controller switch, with the supply
//! decaying after both pumps failed, and with events still pending.

use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Params, Waveform};
use tvc_core::{Command, Session};

fn scripted() -> Engine {
    let p = Params::embedded("flight").expect("flight");
    let mut e = Engine::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    let pitch = |a: f64, t: f64| Event::Command { channel: Channel::Pitch, waveform: Waveform::step(a, t) };
    e.schedule(0.05, pitch(4.5, 0.05));
    e.schedule(0.30, Event::Controller(ControllerKind::Ilcu));
    e.schedule(0.45, Event::Command { channel: Channel::Yaw, waveform: Waveform::sine(0.5, 3.0, 0.45) });
    e.schedule(0.50, Event::Pump { pump: Axis::Tilt, failed: true });
    e.schedule(0.60, Event::Pump { pump: Axis::Rock, failed: true });
    e.schedule(0.70, Event::Controller(ControllerKind::FeedbackLinearized));
    e
}

fn bits(e: &Engine) -> Vec<u64> {
    e.telemetry().iter().flat_map(|s| s.values()).map(f64::to_bits).collect()
}

/// The first (time, column) where two runs' telemetry differ, if any.
fn first_difference(a: &[u64], b: &[u64]) -> Option<String> {
    let cols = tvc_core::telemetry::COLUMNS;
    if let Some(i) = a.iter().zip(b).position(|(x, y)| x != y) {
        let row = i / cols.len();
        let t = f64::from_bits(a[row * cols.len()]);
        return Some(format!(
            "row {row} (t = {t}), column {}: {} vs {}",
            cols[i % cols.len()],
            f64::from_bits(a[i]),
            f64::from_bits(b[i])
        ));
    }
    (a.len() != b.len()).then(|| format!("{} vs {} values", a.len(), b.len()))
}

#[test]
fn a_restored_snapshot_continues_bit_for_bit() {
    let mut reference = scripted();
    reference.run_until(0.8).expect("reference run");
    let expected = bits(&reference);
    // 0.12: mid-slew of the 4.5° step; 0.31: inside the 50 ms FLCU→ILCU blend; 0.65: both
    // pumps failed, supply decaying; each with later events still pending.
    for t_snap in [0.12, 0.31, 0.65] {
        let mut e = scripted();
        e.run_until(t_snap).expect("to the snapshot");
        let snap = e.snapshot();
        assert!(e.pending_events() > 0, "events pending at {t_snap}");
        // Wander off: other commands, faults and a controller change, then come back.
        e.apply(Event::Command { channel: Channel::Yaw, waveform: Waveform::step(-3.0, e.time()) });
        e.apply(Event::TorqueMotors { axis: Axis::Rock, working: 1 });
        e.apply(Event::Controller(ControllerKind::Proportional));
        e.run_until(t_snap + 0.1).expect("the detour");
        e.restore(&snap);
        assert!((e.time() - snap.time()).abs() < 1e-12);
        e.run_until(0.8).expect("continued");
        assert_eq!(first_difference(&bits(&e), &expected), None, "snapshot at {t_snap} s");
        assert_eq!(e.state(), reference.state());
    }
}

#[test]
fn the_session_snapshots_restores_and_rewinds() {
    let p = Params::embedded("flight").expect("flight");
    let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    for k in 1..=13 {
        s.engine_mut().run_until(f64::from(k)).expect("run");
        s.sync_history();
        if k == 3 {
            s.run_line("step pitch 1").expect("step");
            s.run_line("snapshot before-fault").expect("snapshot");
        }
        if k == 4 {
            s.run_line("pump a fail").expect("fault");
        }
    }
    let points: Vec<f64> = s.rewind_points().collect();
    assert_eq!(points, vec![0.0, 5.0, 10.0], "a rewind point every 5 s");
    s.run_line("rewind 7").expect("rewind");
    assert_eq!(s.engine().time(), 5.0, "back to the latest point at or before 7 s");
    assert!(s.engine().supply().pump_failed[0], "the pump failed at 4 s, before the point");
    assert!(s.history().latest().is_some_and(|r| r[0] <= 5.0), "the charts go back with it");
    s.run_line("restore before-fault").expect("restore");
    assert_eq!(s.engine().time(), 3.0);
    assert!(!s.engine().supply().pump_failed[0]);
    assert_eq!(s.engine().commands().get(Channel::Pitch).amplitude, 1.0);
    let e = s.execute(Command::Restore("nothing".into())).expect_err("unknown");
    assert!(e.to_string().contains("before-fault"), "the refusal lists the snapshots: {e}");
    assert!(s.run_line("rewind -1").is_err());
}

#[test]
fn a_scenario_freezes_at_its_end_with_a_message() {
    struct Clock(std::cell::Cell<f64>);
    impl tvc_core::pacing::WallClock for Clock {
        fn now(&self) -> f64 {
            self.0.get()
        }
    }
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-pitch-step.toml");
    let scenario = tvc_core::Scenario::load(&path).expect("scenario");
    let mut s = Session::from_scenario(&scenario);
    s.execute(Command::Rate(tvc_core::pacing::Rate::Unlimited)).expect("rate");
    let clock = Clock(std::cell::Cell::new(0.0));
    for _ in 0..200 {
        clock.0.set(clock.0.get() + 0.05);
        s.tick(&clock, 0.05);
    }
    let info = s.scenario().expect("info");
    assert!(info.ended);
    assert_eq!(s.run_state(), tvc_core::RunState::Frozen, "frozen at the end, not running on");
    assert!((s.engine().time() - scenario.duration).abs() < 1e-9, "stopped at {} s", s.engine().time());
    assert!(s.messages().back().is_some_and(|m| m.starts_with("end of scenario flight pitch step")));
    assert!(s.engine().event_log().iter().any(|(_, m)| m.starts_with("end of scenario")));
}

#[test]
fn a_condition_trigger_fires_at_the_first_sample_where_it_holds() {
    let p = Params::embedded("flight").expect("flight");
    let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    s.run_line("arm pump a fail when pitch_deg above 0.5").expect("arm");
    s.run_line("arm tm rock 2 on alarm supply_low").expect("arm");
    s.run_line("arm tm tilt 1 on operator supply delay 0.1").expect("arm");
    assert_eq!(s.armed().len(), 3);
    s.engine_mut().run_until(0.02).expect("run");
    s.run_line("step pitch 1").expect("step");
    s.engine_mut().run_until(0.5).expect("run");
    let first = s.engine().telemetry().iter().find(|x| x.pitch_deg > 0.5).map(|x| x.t_s).expect("pitch passes 0.5°");
    let fired = s
        .engine()
        .event_log()
        .iter()
        .find(|(_, m)| m.starts_with("trigger fired (pitch_deg above 0.5)"))
        .expect("fired");
    assert_eq!(fired.0, first, "fires at the first sample where the condition holds");
    assert!(s.engine().supply().pump_failed[0]);
    assert_eq!(s.engine().faults().torque_motors, [3, 3], "no supply alarm, no operator switch yet");
    s.run_line("supply ghu").expect("switch");
    let t_switch = s.engine().time();
    s.engine_mut().run_until(t_switch + 0.2).expect("run");
    assert_eq!(s.engine().faults().torque_motors[0], 1, "0.1 s after the operator switched the supply");
    assert_eq!(s.armed().len(), 1, "the two that fired once are spent");
    s.run_line("disarm 2").expect("disarm the alarm trigger");
    assert!(s.armed().is_empty());
    assert!(s.run_line("disarm 1").is_err(), "spent: nothing to disarm");
    assert!(s.run_line("arm step pitch 1 at 3").is_err(), "a malfunction is a fault");
    assert!(
        s.run_line("arm pump b fail when nonsense above 1")
            .expect_err("bad signal")
            .to_string()
            .contains("unknown signal")
    );
}

#[test]
fn triggers_survive_a_saved_session_and_replay_identically() {
    let dir = std::env::temp_dir().join(format!("tvc-trig-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = Params::embedded("flight").expect("flight");
    let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    s.run_line("arm pump a fail when tilt_deg above 0.3").expect("arm");
    s.run_line("arm xducer rock position 2 hard_over at 0.4").expect("arm");
    s.run_line("arm tm rock 1 when tilt_deg below -5").expect("never fires");
    s.engine_mut().run_until(0.05).expect("run");
    s.run_line("sine pitch 1 2").expect("sine");
    s.engine_mut().run_until(0.6).expect("run");
    let file = dir.join("session.toml");
    s.run_line(&format!("save {}", file.display())).expect("save");
    let replay = tvc_core::Scenario::load(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(replay.triggers.len(), 1, "the unfired trigger is saved armed; the fired ones as the events they made");
    let mut e = replay.engine();
    e.run_until(replay.duration).expect("replay");
    assert_eq!(bits(&e), bits(s.engine()));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_lesson_shows_its_objectives_and_notes_at_their_time_and_trigger() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pump-failure-at-40s.toml");
    let scenario = tvc_core::Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let mut s = Session::from_scenario(&scenario);
    s.run_line("start").expect("the lesson starts from its briefing");
    let lesson = s.scenario().and_then(|i| i.lesson.clone()).expect("a lesson");
    assert_eq!(lesson.objectives.len(), 4);
    assert_eq!(lesson.criteria.len(), 2);
    s.engine_mut().run_until(5.3).expect("run");
    let note = s.engine().note_shown().expect("a note").clone();
    assert!(note.1.starts_with("Pump A has failed"), "{note:?}");
    assert!(s.engine().supply().pump_failed[0]);
    s.run_line("step yaw 0.5").expect("the trainee's command");
    s.engine_mut().run_until(5.4).expect("run");
    let note = s.engine().note_shown().expect("a note");
    assert!(note.1.starts_with("You commanded the nozzle on one pump"), "the operator trigger: {note:?}");
}

#[test]
fn a_session_saved_to_a_file_loads_back_to_the_same_state_bit_for_bit() {
    let dir = std::env::temp_dir().join(format!("tvc-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let file = dir.join("mid.toml");
    let p = Params::embedded("flight").expect("flight");
    let mut s = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    let run = |s: &mut Session, t: f64| {
        s.engine_mut().run_until(t).expect("run");
        s.sync_history();
    };
    run(&mut s, 0.3);
    s.run_line("step pitch 2").expect("step");
    s.run_line("arm pump b fail on operator supply delay 0.1").expect("arm");
    run(&mut s, 0.6);
    s.run_line("sine yaw 0.5 3").expect("sine");
    s.run_line("pump a fail").expect("fault");
    run(&mut s, 0.95);
    // Saved inside the blend of a controller switch, with a trigger armed.
    s.run_line("controller ilcu").expect("switch");
    run(&mut s, 0.97);
    s.run_line(&format!("save {}", file.display())).expect("save");
    let t_save = s.engine().time();
    run(&mut s, 1.2);
    s.run_line("supply ghu").expect("switch");
    run(&mut s, 1.5);
    let after = |s: &Session| -> Vec<u64> {
        s.engine()
            .telemetry()
            .iter()
            .filter(|r| r.t_s >= t_save - 1e-9)
            .flat_map(|r| r.values())
            .map(f64::to_bits)
            .collect()
    };
    let expected = after(&s);
    assert!(s.engine().supply().pump_failed[1], "the armed trigger fired after the save");
    assert_eq!(s.engine().supply().kind, tvc_core::SupplyKind::Ghu);

    let p = Params::embedded("pqm1").expect("pqm1");
    let mut loaded = Session::new(EngineConfig::new(p));
    let m = loaded.run_line(&format!("load {}", file.display())).expect("load");
    assert!(m.message.contains("frozen"), "{m}");
    assert!((loaded.engine().time() - t_save).abs() < 1e-12, "at the saved time");
    assert_eq!(loaded.armed().len(), 1, "the armed trigger comes back armed");
    run(&mut loaded, 1.2);
    loaded.run_line("supply ghu").expect("switch");
    run(&mut loaded, 1.5);
    assert_eq!(first_difference(&after(&loaded), &expected), None, "continued from the file");
    assert_eq!(loaded.engine().state(), s.engine().state());
    let _ = std::fs::remove_dir_all(&dir);
}
