//! `tvc render` as a lesson author's CI calls it: the console's screen at chosen times of
//! two lessons, the same bytes every time, and `--check` catching a one-parameter change.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tvc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tvc"))
}

fn lesson(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(format!("{name}.toml"))
}

fn render(scenario: &Path, at: &str, extra: &[&str]) -> Output {
    tvc().arg("render").arg(scenario).args(["--at", at]).args(extra).output().expect("tvc render")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn the_screen_at_several_times_of_two_lessons_says_what_happened_then() {
    let pumps = lesson("lesson-both-pumps-fail");
    // Before the first failure, between the two, after the second (the alarm standing).
    let before = stdout(&render(&pumps, "5", &[]));
    assert!(!before.contains("pump A FAILED") && before.contains(" 5.0/21.0 s"), "{before}");
    let between = stdout(&render(&pumps, "8.5", &[]));
    assert!(between.contains("pump A FAILED") && !between.contains("pump B FAILED"), "{between}");
    let after = stdout(&render(&pumps, "10.6", &[]));
    assert!(after.contains("pump A FAILED  pump B FAILED") && after.contains("ACTIVE: pump B failed"), "{after}");
    assert!(after.contains(" 10.6/21.0 s") && after.contains("0 fps"), "fixed figures, the time: {after}");
    assert_eq!(after.lines().count(), 40, "120x40 by default");
    // The other lesson, in its lesson view and at another size.
    let motors = lesson("lesson-torque-motors-lost");
    let o = render(&motors, "11", &["--view", "lesson", "--size", "100x30"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let view = stdout(&o);
    assert_eq!(view.lines().count(), 30);
    assert!(view.lines().all(|l| l.chars().count() <= 100));
    assert!(view.contains("criteria") || view.contains("objectives"), "{view}");
    // The chart variants: spools and flows below, the actuators' own coordinates.
    let spools = stdout(&render(&pumps, "10.6", &["--view", "spools"]));
    assert!(spools.contains("spool position (in)") && !spools.contains("servovalve current"), "{spools}");
    let expert = stdout(&render(&pumps, "10.6", &["--view", "expert"]));
    assert!(expert.contains("tilt / rock (deg)") && !expert.contains("pitch / yaw (deg)"), "{expert}");
}

#[test]
fn a_render_is_byte_identical_run_after_run_in_every_format() {
    let pumps = lesson("lesson-both-pumps-fail");
    for format in ["text", "ansi", "svg"] {
        let a = render(&pumps, "10.6", &["--format", format]);
        let b = render(&pumps, "10.6", &["--format", format]);
        assert!(a.status.success(), "{}", String::from_utf8_lossy(&a.stderr));
        assert_eq!(a.stdout, b.stdout, "{format} differs between two runs");
    }
    let ansi = stdout(&render(&pumps, "10.6", &["--format", "ansi"]));
    assert!(ansi.contains("\x1b[0;") && ansi.contains('m'), "colours as SGR escapes");
    let svg = stdout(&render(&pumps, "10.6", &["--format", "svg"]));
    assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"), "{svg}");
    // Every glyph of the screen is in the picture, each at its own cell.
    let text = stdout(&render(&pumps, "10.6", &[]));
    let glyphs = text.chars().filter(|c| !c.is_whitespace()).count();
    assert_eq!(svg.matches("<text ").count(), glyphs, "one element a glyph");
    assert!(svg.contains(">&lt;</text>") || !text.contains('<'), "escaped");
}

#[test]
fn a_time_past_the_end_is_refused_with_the_end() {
    let o = render(&lesson("lesson-both-pumps-fail"), "22", &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--at 22") && e.contains("to 21 s"), "{e}");
}

#[test]
fn check_passes_an_unchanged_lesson_and_catches_a_loss_moved_by_half_a_second() {
    let dir = std::env::temp_dir().join(format!("tvc-render-check-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let text = std::fs::read_to_string(lesson("lesson-torque-motors-lost")).expect("lesson");
    let scenario = dir.join("motors.toml");
    std::fs::write(&scenario, &text).expect("copy");
    // The expected screens: just after the second loss, as text and as SVG.
    for (format, name) in [("text", "motors@10.7s.charts.120x40.txt"), ("svg", "motors@10.7s.charts.120x40.svg")] {
        let o = render(&scenario, "10.7", &["--format", format, "--out", dir.join(name).to_str().expect("utf-8")]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let check = |extra: &[&str]| tvc().arg("render").arg("--check").arg(&dir).args(extra).output().expect("check");
    let same = check(&[]);
    assert!(same.status.success(), "{}{}", stdout(&same), String::from_utf8_lossy(&same.stderr));
    assert!(stdout(&same).contains("2 snapshot(s), 0 differ"), "{}", stdout(&same));
    // The second loss half a second later: the screen at 10.7 s differs, and the diff shows it.
    assert!(text.contains("t = 10.5\naction = \"torque_motors\""), "the lesson's second loss moved");
    std::fs::write(
        &scenario,
        text.replace("t = 10.5\naction = \"torque_motors\"", "t = 11.0\naction = \"torque_motors\""),
    )
    .expect("write");
    let moved = check(&[]);
    assert_eq!(moved.status.code(), Some(1), "{}", stdout(&moved));
    let report = stdout(&moved);
    assert!(report.contains("DIFFERS  motors@10.7s.charts.120x40.txt") && report.contains("@@"), "{report}");
    assert!(report.contains("2 snapshot(s), 2 differ"), "{report}");
    // --update takes the new screens; the next check passes.
    assert!(check(&["--update"]).status.success());
    assert!(check(&[]).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn set_changes_a_render_and_the_workbench_takes_its_signals() {
    // The flight pitch step on a ground unit's regulated pressure of 2500 psi: the system
    // panel's supply reads the pressure set, not the HPU's 3200.
    let step = lesson("flight-pitch-step");
    let plain = stdout(&render(&step, "1", &[]));
    let set = render(&step, "1", &["--set", "params.supply.hpu.pressure=2500"]);
    assert!(set.status.success(), "{}", String::from_utf8_lossy(&set.stderr));
    assert!(plain.contains("/ 3200 psi") && stdout(&set).contains("/ 2500 psi"), "{}", stdout(&set));
    let bad = render(&step, "1", &["--set", "params.supply.hpu.pressure=-5"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("supply.hpu.pressure"));
    // The workbench's XY and spectrum signals, named; an unknown one is refused by name.
    let sine = lesson("lesson-pqm1-tilt-sine-1hz");
    let args = ["--view", "workbench", "--answer", "--xy", "tilt_p1_psi,tilt_p2_psi", "--spectrum", "tilt_ic_ma"];
    let bench = stdout(&render(&sine, "8", &args));
    assert!(bench.contains("y tilt_p2_psi · x tilt_p1_psi") && bench.contains("spectrum tilt_ic_ma"), "{bench}");
    let unknown = render(&sine, "8", &["--view", "workbench", "--xy", "tilt_deg,flux"]);
    assert_eq!(unknown.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&unknown.stderr).contains("no signal `flux`"));
    let wrong_view = render(&sine, "8", &["--xy", "tilt_deg,tilt_t4_inlbf"]);
    assert!(String::from_utf8_lossy(&wrong_view.stderr).contains("add --view workbench"));
}

#[test]
fn the_console_takes_set_but_not_on_a_lesson() {
    // A lesson is graded as written: `--set` would let a trainee make it easy.
    let o = tvc()
        .arg(lesson("lesson-both-pumps-fail"))
        .args(["--set", "params.supply.alarm_pressure=100", "--quit-after", "0.1"])
        .output()
        .expect("tvc");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a lesson is graded as written"), "{o:?}");
    // A bad one is refused before any screen opens, with the field and the limit.
    let o = tvc().args(["--set", "params.supply.hpu.flow=0", "--quit-after", "0.1"]).output().expect("tvc");
    assert_eq!(o.status.code(), Some(2));
    let says = String::from_utf8_lossy(&o.stderr);
    assert!(says.contains("supply.hpu.flow") && says.contains("outside"), "{says}");
}

/// The manual's pictures, generated pages and links (a module of this test binary).
#[path = "cli/book.rs"]
mod book;
