//! `tvc-gui --render` as a lesson author's CI calls it: the desktop console's window at
//! chosen times of two lessons, the same pixels every run, and `tvc render --check` over PNG
//! snapshots catching a one-parameter change.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use egui_kittest::kittest::Queryable;
use tvc_gui::Tab;
use tvc_gui::render::{PixelSize, Shot};

fn lesson(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(format!("{name}.toml"))
}

fn gui() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tvc-gui"))
}

fn render(scenario: &Path, at: &str, out: &Path, extra: &[&str]) -> Output {
    gui().arg("--render").arg(scenario).args(["--at", at, "--out"]).arg(out).args(extra).output().expect("tvc-gui")
}

fn shot(scenario: &Path, at: f64, tab: Tab) -> Shot<'_> {
    Shot {
        scenario,
        at,
        size: PixelSize { width: 1600, height: 1000 },
        tab,
        answer: false,
        seed: 1,
        set: &[],
        layout: None,
    }
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-gui-render-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

#[test]
fn the_window_at_several_times_of_two_lessons_shows_what_happened_then() {
    let pumps = lesson("lesson-both-pumps-fail");
    // Before the first failure, between the two, after the second.
    let before = tvc_gui::render::harness(&shot(&pumps, 5.0, Tab::Circuit)).expect("5 s");
    before.get_by_label("t = 5.000 s");
    before.get_by_label("fail pump A");
    before.get_by_label("no alarms");
    let between = tvc_gui::render::harness(&shot(&pumps, 8.5, Tab::Circuit)).expect("8.5 s");
    between.get_by_label("restore pump A");
    between.get_by_label("fail pump B");
    let after = tvc_gui::render::harness(&shot(&pumps, 10.6, Tab::Circuit)).expect("10.6 s");
    after.get_by_label("t = 10.600 s");
    after.get_by_label("restore pump B");
    after.get_by_label("2 alarms");
    assert_eq!(after.query_all_by_label_contains("fps").count(), 0, "no wall-clock figures");
    // The other lesson: the rock servovalve on one torque motor after its losses.
    let motors = lesson("lesson-torque-motors-lost");
    let h = tvc_gui::render::harness(&shot(&motors, 11.0, Tab::Charts)).expect("11 s");
    h.get_by_label("t = 11.000 s");
    h.get_by_label_contains("One torque motor left on the rock servovalve");
    // And the pictures differ as the moments do.
    let pictures: Vec<_> = [5.0, 8.5, 10.6]
        .iter()
        .map(|&t| tvc_gui::render::picture(&shot(&pumps, t, Tab::Circuit)).expect("picture"))
        .collect();
    assert_eq!(pictures[0].dimensions(), (1600, 1000));
    assert!(pictures[0] != pictures[1] && pictures[1] != pictures[2]);
}

#[test]
fn a_render_is_byte_identical_run_after_run_and_a_time_past_the_end_is_refused() {
    let dir = temp_dir("identity");
    let pumps = lesson("lesson-both-pumps-fail");
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    for out in [&a, &b] {
        let o = render(&pumps, "10.6", out, &["--tab", "circuit", "--size", "1200x800"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let (a, b) = (std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    assert!(a.starts_with(b"\x89PNG"), "a PNG");
    assert_eq!(a, b, "two renders of the same moment differ");
    let decoded = image::load_from_memory(&a).expect("decodes");
    assert_eq!((decoded.width(), decoded.height()), (1200, 800));
    // Past the end: refused with the end, and nothing written.
    let late = dir.join("late.png");
    let o = render(&pumps, "22", &late, &[]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("--at 22") && e.contains("0 to 21 s"), "{e}");
    assert!(!late.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn check_over_png_snapshots_passes_an_unchanged_lesson_and_catches_a_loss_moved_by_half_a_second() {
    let dir = temp_dir("check");
    let text = std::fs::read_to_string(lesson("lesson-torque-motors-lost")).expect("lesson");
    let scenario = dir.join("motors.toml");
    std::fs::write(&scenario, &text).expect("copy");
    // Expected pictures just after the second loss: the charts and the circuit, and a text
    // snapshot beside them (one folder holds both faces').
    for tab in ["charts", "circuit"] {
        let name = format!("motors@10.7s.{tab}.1200x800.png");
        let o = render(&scenario, "10.7", &dir.join(name), &["--tab", tab, "--size", "1200x800"]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let screen = tvc_tui::render::screen(&tvc_tui::render::Shot {
        scenario: &scenario,
        at: 10.7,
        size: "120x40".parse().expect("size"),
        view: tvc_tui::render::Screen::Charts,
        answer: false,
        seed: 1,
        set: &[],
        bench: None,
    })
    .expect("screen");
    let text_snapshot = tvc_tui::render::write(&screen, tvc_tui::render::Format::Text);
    std::fs::write(dir.join("motors@10.7s.charts.120x40.txt"), text_snapshot).expect("text snapshot");
    let check = |update: bool| {
        let c = tvc_tui::render::Check {
            dir: dir.clone(),
            scenarios: dir.clone(),
            update,
            gui: PathBuf::from(env!("CARGO_BIN_EXE_tvc-gui")),
            tolerance: 0,
            allow: 0,
        };
        let mut out = Vec::new();
        let differ = tvc_tui::render::check(&c, &mut out).expect("check runs");
        (differ, String::from_utf8(out).expect("utf-8"))
    };
    let (differ, report) = check(false);
    assert_eq!(differ, 0, "{report}");
    assert!(report.contains("3 snapshot(s), 0 differ"), "{report}");
    assert!(!dir.join("motors@10.7s.charts.1200x800.new.png").exists(), "nothing left beside a passing one");
    // The second loss half a second later.
    assert!(text.contains("t = 10.5\naction = \"torque_motors\""), "the lesson's second loss moved");
    std::fs::write(
        &scenario,
        text.replace("t = 10.5\naction = \"torque_motors\"", "t = 11.0\naction = \"torque_motors\""),
    )
    .expect("write");
    let (differ, report) = check(false);
    assert_eq!(differ, 3, "{report}");
    let line = report.lines().find(|l| l.starts_with("DIFFERS  motors@10.7s.charts.1200x800.png")).expect(&report);
    let pixels: u64 = line.split(": ").nth(1).and_then(|s| s.split(' ').next()?.parse().ok()).expect(line);
    assert!(pixels > 100, "{line}");
    let diff = image::open(dir.join("motors@10.7s.charts.1200x800.diff.png")).expect("diff picture").to_rgba8();
    let red = diff.pixels().filter(|p| p.0 == [255, 0, 0, 255]).count() as u64;
    assert_eq!(red, pixels, "the diff picture marks exactly the differing pixels");
    // The diff and fresh pictures are not taken for snapshots; --update takes the new ones.
    assert_eq!(check(true).0, 0);
    let (differ, report) = check(false);
    assert_eq!(differ, 0, "{report}");
    assert!(!dir.join("motors@10.7s.charts.1200x800.diff.png").exists(), "{report}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_render_of_the_workbench_draws_the_layout_named() {
    // `tvc-gui --render … --workbench "flexseal hysteresis"`: the XY pane of that layout,
    // with its area per cycle, and the default layout (tracking) has none.
    let s = lesson("lesson-pqm1-tilt-sine-1hz");
    let flexseal = tvc_gui::workbench::built_in_layouts().into_iter().find(|l| l.name == "flexseal hysteresis");
    let named = Shot { layout: flexseal, answer: true, ..shot(&s, 8.0, Tab::Workbench) };
    let h = tvc_gui::render::harness(&named).expect("8 s");
    h.get_by_label_contains("area per cycle");
    h.get_by_label_contains("over the window");
    let plain = tvc_gui::render::harness(&shot(&s, 8.0, Tab::Workbench)).expect("8 s");
    assert_eq!(plain.query_all_by_label_contains("area per cycle").count(), 0, "tracking has no XY pane");
}
