//! A session's files as it runs (issue 34): the events log written beside the recording as
//! lines are logged, a completion mark only on a whole recording, the saved session kept on
//! disk while it changes, and a replay that tells an unfinished recording from a whole one.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use tvc_core::pacing::WallClock;
use tvc_core::{Command, ControllerKind, EngineConfig, Params, Scenario, Session};

/// A wall clock a test moves by hand (shared with the recorder, which reads it too).
#[derive(Default)]
struct Manual(std::sync::Mutex<f64>);

impl Manual {
    fn advance(&self, dt: f64) {
        *self.0.lock().expect("clock") += dt;
    }
}

impl WallClock for Manual {
    fn now(&self) -> f64 {
        *self.0.lock().expect("clock")
    }
}

fn folder(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-station-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("temp folder");
    dir
}

fn recording_session(dir: &Path, clock: &Arc<Manual>) -> (Session, PathBuf) {
    let cfg = EngineConfig::new(Params::embedded("flight").expect("flight")).controller(ControllerKind::Flcu);
    let mut s = Session::new(cfg);
    s.set_wall_clock(Arc::clone(clock) as Arc<dyn WallClock + Send + Sync>);
    s.set_record_dir(dir);
    s.execute(Command::Record(None)).expect("records");
    let csv = s.last_recording().expect("recording").to_path_buf();
    (s, csv)
}

/// `seconds` of wall time in 20 ms ticks, the clock moved before each.
fn run_for(s: &mut Session, clock: &Manual, seconds: f64) {
    let ticks = (seconds / 0.02).round() as usize;
    for _ in 0..ticks {
        clock.advance(0.02);
        s.tick(clock, 0.05);
    }
}

#[test]
fn the_events_log_is_written_as_the_run_goes_and_marked_complete_only_at_the_end() {
    let dir = folder("events");
    let clock = Arc::new(Manual::default());
    let (mut s, csv) = recording_session(&dir, &clock);
    s.run_line("step pitch 1").expect("a command");
    run_for(&mut s, &clock, 0.5);
    // Before the recording stops, the log is on disk already, its last line the command's.
    let log = tvc_core::log::events_path(&csv);
    let text = std::fs::read_to_string(&log).expect("the events log exists while recording");
    assert!(text.contains("recording to") && text.contains("pitch command (deg): step"), "{text}");
    assert_eq!(tvc_core::log::recording_complete(&csv), Some(false), "not complete while recording");
    s.run_line("step yaw 0.5").expect("another");
    assert!(std::fs::read_to_string(&log).expect("log").contains("yaw command"), "a command reaches the file at once");
    let out = s.execute(Command::StopRecording).expect("stops");
    assert!(out.message.contains("events in"), "{}", out.message);
    let text = std::fs::read_to_string(&log).expect("log");
    let last = text.lines().last().expect("lines");
    assert!(last.contains("recording complete: ") && last.ends_with(" rows"), "{last}");
    assert_eq!(tvc_core::log::recording_complete(&csv), Some(true));
    assert!(s.take_file_failures().is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_saved_session_is_kept_on_disk_while_it_changes_and_replays() {
    let dir = folder("checkpoint");
    let clock = Arc::new(Manual::default());
    let (mut s, csv) = recording_session(&dir, &clock);
    let saved = dir.join("trainee-session.toml");
    s.set_checkpoint(&saved, true);
    s.run_line("step pitch 1").expect("a command");
    run_for(&mut s, &clock, 2.5);
    // Written within a second of wall time: it holds the command and about two seconds.
    let kept = Scenario::load(&saved).expect("the checkpoint loads");
    assert!(kept.duration >= 1.5 && kept.duration <= 2.5, "{}", kept.duration);
    assert!(kept.events.iter().any(|(_, e)| e.to_string().contains("pitch")), "{:?}", kept.events);
    // What a program killed now leaves: the recording goes on past the checkpoint and was
    // never closed; the replay says so, and every row it has agrees.
    let t = s.engine().time();
    s.engine_mut().hand_over_recording(t, true);
    let c = tvc_core::replay::compare(&kept, &csv).expect("compares");
    assert!(matches!(c, tvc_core::replay::Comparison::Unfinished { .. }), "{c}");
    assert!(c.to_string().starts_with("unfinished: the recording's"), "{c}");
    // Closed whole, the recording replays identical against the session saved then.
    s.execute(Command::StopRecording).expect("stops");
    s.write_saved(&saved, true).expect("saved");
    let whole = Scenario::load(&saved).expect("loads");
    let c = tvc_core::replay::compare(&whole, &csv).expect("compares");
    assert!(matches!(c, tvc_core::replay::Comparison::Identical { .. }), "{c}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_checkpoint_that_cannot_be_written_is_told_once() {
    let dir = folder("unwritable");
    let clock = Arc::new(Manual::default());
    let (mut s, _) = recording_session(&dir, &clock);
    // A folder where the file should be: every write fails the same way.
    let saved = dir.join("blocked.toml");
    std::fs::create_dir_all(saved.with_extension("toml.partial")).expect("a folder in the way");
    s.set_checkpoint(&saved, true);
    for _ in 0..3 {
        s.run_line("step pitch 0.5").expect("a change each second");
        run_for(&mut s, &clock, 1.1);
    }
    let failures = s.take_file_failures();
    assert_eq!(failures.len(), 1, "{failures:?}");
    assert!(failures[0].starts_with("saved session ") && failures[0].contains("not written"), "{failures:?}");
    assert!(s.messages().iter().any(|m| m.starts_with("ALARM saved session")), "said on the console too");
    let _ = std::fs::remove_dir_all(&dir);
}
