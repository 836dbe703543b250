//! The training layer's classes of failure (issue 24), each closed with a test: triggers
//! that fire themselves for ever, triggered commands that skipped the rules, console
//! commands a file would refuse, and validation that grew with the square of the events.

use std::path::Path;

use tvc_core::alarms::AlarmKind;
use tvc_core::{
    Condition, ControllerKind, Engine, EngineConfig, Event, OperatorAction, Params, Repeat, Scenario, Session, Trigger,
};

fn flight() -> EngineConfig {
    EngineConfig::new(Params::embedded("flight").expect("flight")).controller(ControllerKind::Flcu)
}

fn log_has(e: &Engine, fragment: &str) -> bool {
    e.event_log().iter().any(|(_, l)| l.contains(fragment))
}

#[test]
fn a_cycle_armed_past_the_validator_is_stopped_within_the_step_with_an_alarm() {
    // What a file or a console now refuses, armed on the engine directly: acknowledge on
    // acknowledge, every time, no delay. It used to loop inside one step for ever.
    let mut e = Engine::new(flight());
    let ack = Event::Operator(Box::new(Event::Acknowledge));
    e.arm(Trigger::new(Condition::Operator(OperatorAction::Acknowledge), ack.clone(), 0.0, Repeat::Every, 0.0));
    e.run_until(0.1).expect("run");
    e.apply(ack);
    e.run_until(0.2).expect("the run goes on");
    assert!(e.alarms().list().iter().any(|a| a.kind == AlarmKind::TriggerCycle), "no cycle alarm");
    assert!(log_has(&e, "trigger #1 stopped: more than 1000 firings"), "no log line");
    assert!(e.triggers()[0].stopped());
    let fired = e.triggers()[0].fired;
    assert!(fired <= 1000, "fired {fired} times");
    // Stopped stays stopped: acknowledging again fires nothing more.
    e.apply(Event::Operator(Box::new(Event::Acknowledge)));
    e.run_until(0.3).expect("run");
    assert_eq!(e.triggers()[0].fired, fired);
}

#[test]
fn a_triggered_command_meets_the_gimbal_rule_when_it_fires() {
    // A timed pitch 6° in force, then a triggered yaw 6°: together past the 7.11° gimbal
    // limit. Refused when it fires, with the rule's message; the nozzle is never asked more.
    let text = r#"
name = "timed pitch, triggered yaw"
params = "flight"
controller = "flcu"
duration = 1.0

[[events]]
t = 0.1
action = "command"
channel = "pitch"
shape = "step"
amplitude = 6.0

[[events]]
when = { signal = "t_s", above = 0.5 }
action = "command"
channel = "yaw"
shape = "step"
amplitude = 6.0
"#;
    let s = Scenario::from_toml_str(Path::new("pitch-and-yaw.toml"), text).expect("loads: each alone is in range");
    let mut session = Session::from_scenario(&s);
    session.run_headless(1.0).expect("run");
    let e = session.engine();
    assert!(log_has(e, "refused (trigger #1)"), "the refusal is logged");
    assert!(log_has(e, "beyond the gimbal limit"), "with the rule's message");
    assert_eq!(e.commands().get(tvc_core::Channel::Yaw).amplitude, 0.0, "the yaw step was not applied");
    assert!(!e.alarms().list().iter().any(|a| matches!(a.kind, AlarmKind::StrokeAtStop(_))));
}

#[test]
fn the_console_refuses_what_a_file_would_refuse() {
    let mut s = Session::new(flight());
    for line in
        ["arm pump a fail when pitch_deg above 1e9", "arm pump a fail at 1e308", "arm pump a fail at -1", "rate 1e308"]
    {
        let e = s.run_line(line).expect_err(line);
        let m = e.to_string();
        assert!(m.len() < 120 && !m.contains("000000000"), "{line}: a long number in {m}");
    }
    // The accepted ones save to a file that loads.
    s.run_line("arm pump a fail when pitch_deg above 1e7").expect("in range");
    s.run_line("arm tm tilt 1 at 86400 delay 5").expect("in range");
    let dir = std::env::temp_dir().join(format!("tvc-validator-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let saved = dir.join("saved.toml");
    s.save_scenario(&saved).expect("saves");
    Scenario::load(&saved).expect("what the console accepted loads");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn validation_is_linear_in_the_events() {
    // 130,000 commands at one instant (an 11 MB scenario) took over a minute: the commands
    // in force were searched back through every event before. Now each event is one look.
    let mut text = String::from("name = \"many\"\nparams = \"flight\"\ncontroller = \"flcu\"\nduration = 2.0\n");
    for _ in 0..130_000 {
        text.push_str(
            "\n[[events]]\nt = 1.0\naction = \"command\"\nchannel = \"pitch\"\nshape = \"step\"\namplitude = 0.5\n",
        );
    }
    let s = Scenario::from_toml_str(Path::new("many.toml"), &text).expect("loads");
    assert_eq!(s.events.len(), 130_000);
}

#[test]
fn a_rewind_while_recording_marks_the_jump_in_the_event_log() {
    struct Still;
    impl tvc_core::pacing::WallClock for Still {
        fn now(&self) -> f64 {
            0.0
        }
    }
    let mut s = Session::new(flight());
    s.set_wall_clock(std::sync::Arc::new(Still));
    let dir = std::env::temp_dir().join(format!("tvc-rewind-mark-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    s.run_line(&format!("record {}", dir.join("r.csv").display())).expect("record");
    s.run_headless(0.5).expect("run");
    s.run_line("snapshot here").expect("snapshot");
    s.run_headless(1.0).expect("run");
    s.run_line("restore here").expect("restore");
    assert!(log_has(s.engine(), "recording: time goes back from 1.000 s to 0.500 s"), "no mark of the jump");
    s.run_line("stop").expect("stop");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_long_load_goes_on_a_slice_a_frame_and_can_be_cancelled() {
    // A clock that moves 50 ms at every look: each frame's budget is spent in a slice or two.
    struct Ticking(std::sync::atomic::AtomicU64);
    impl tvc_core::pacing::WallClock for Ticking {
        fn now(&self) -> f64 {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed) as f64 * 0.05
        }
    }
    let dir = std::env::temp_dir().join(format!("tvc-long-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let saved = dir.join("long.toml");
    let mut long = Session::new(flight());
    long.run_line("sine pitch 1 0.5").expect("sine");
    long.run_headless(30.0).expect("run");
    long.save_scenario(&saved).expect("save");

    let clock = std::sync::Arc::new(Ticking(std::sync::atomic::AtomicU64::new(0)));
    let mut s = Session::new(flight());
    s.set_wall_clock(clock.clone());
    let m = s.run_line(&format!("load {}", saved.display())).expect("load starts");
    assert!(m.message.contains("cancel load"), "{m}");
    let (_, done, end) = s.loading().expect("under way");
    assert!(done < end && (end - 30.0).abs() < 1e-9, "{done} of {end}");
    // The console answers meanwhile: a frame, a command, a cancel.
    let _ = s.tick(clock.as_ref(), 0.03);
    assert!(s.loading().is_some_and(|(_, d, _)| d > done), "the load went on");
    s.run_line("cancel load").expect("cancelled");
    assert!(s.loading().is_none());
    assert!(s.engine().time() < 1e-9, "the session before the load is kept");
    // Loaded again and left to the frames, it arrives where it was saved.
    s.run_line(&format!("load {}", saved.display())).expect("load starts");
    for _ in 0..10_000 {
        if s.loading().is_none() {
            break;
        }
        let _ = s.tick(clock.as_ref(), 0.03);
    }
    assert!(s.loading().is_none(), "the load never finished");
    assert!((s.engine().time() - 30.0).abs() < 1e-9, "at the saved time");
    assert!(s.messages().back().is_some_and(|m| m.starts_with("loaded ")), "{:?}", s.messages());
    let _ = std::fs::remove_dir_all(&dir);
}
