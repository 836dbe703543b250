//! The workbench in the desktop console, headless: the signal browser, the flexseal's
//! hysteresis as an XY plot beside a spectrum, the A/B cursors with their read-out, and a
//! run overlaid on a ghost of another; and the read-out's figures against the rows.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use tvc_core::SessionView as _;
use tvc_faces::clock::ManualClock;
use tvc_gui::workbench::{Graph, built_in_layouts};
use tvc_gui::{ConsoleApp, Prefs, Tab};

/// A console on the PQM-1' stand (FLCU, ground unit with accumulator) running `lines` for
/// `seconds` of a 60 Hz manual clock, on the workbench with a window of `window` s.
fn workbench(lines: &[&str], seconds: f64, window: f64) -> (Harness<'static, ConsoleApp>, ManualClock) {
    let clock = ManualClock::default();
    let mut app = ConsoleApp::on_config("pqm1-prime", Box::new(clock.clone()), Prefs::default()).expect("pqm1-prime");
    app.set_show_timing(false);
    app.set_tab(Tab::Workbench);
    app.chart_view_mut().time.set_window(window);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    for line in lines {
        h.state_mut().session_mut().run_line(line).expect(line);
    }
    advance(&mut h, &clock, seconds);
    (h, clock)
}

fn advance(h: &mut Harness<'static, ConsoleApp>, clock: &ManualClock, seconds: f64) {
    for _ in 0..(seconds * 60.0).round() as usize {
        clock.advance(1.0 / 60.0);
        h.step();
    }
}

fn freeze(h: &mut Harness<'static, ConsoleApp>) {
    h.state_mut().session_mut().run_line("freeze").expect("freeze");
    h.run();
}

#[test]
fn the_signal_browser_searches_every_signal_with_its_unit_and_adds_one() {
    let (mut h, _clock) = workbench(&["sine rock 0.5 2"], 1.0, 1.0);
    freeze(&mut h);
    h.get_by_label("tilt_qs_cis (in³/s)");
    h.get_by_label("tilt_t4_inlbf (in·lbf)");
    h.state_mut().workbench_mut().search = "rock pressure".into();
    h.run();
    h.get_by_label("rock_p1_psi (psi)");
    assert_eq!(h.query_all_by_label("tilt_p1_psi (psi)").count(), 0, "filtered");
    h.snapshot("workbench_browser");
    // The + of a signal found alone puts it on the first time chart.
    h.state_mut().workbench_mut().search = "rock_p1".into();
    h.run();
    h.get_by_label("+").click();
    h.run();
    assert!(h.state().workbench().charted().contains(&"rock_p1_psi".to_string()));
}

#[test]
fn the_flexseal_hysteresis_as_xy_beside_the_spectrum_of_the_error() {
    let layout = built_in_layouts().into_iter().find(|l| l.name == "flexseal hysteresis").expect("layout");
    let clock = ManualClock::default();
    let mut app = ConsoleApp::on_config("pqm1-prime", Box::new(clock.clone()), Prefs::default()).expect("config");
    app.set_show_timing(false);
    app.set_tab(Tab::Workbench);
    app.chart_view_mut().time.set_window(2.0);
    app.workbench_mut().load_layout(&layout);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    h.state_mut().session_mut().run_line("sine tilt 1 1").expect("sine");
    advance(&mut h, &clock, 4.0);
    freeze(&mut h);
    assert!(matches!(h.state().workbench().panes()[1], Graph::Xy { .. }));
    h.get_by_label_contains("colour: time, blue");
    h.get_by_label_contains("area per cycle");
    h.get_by_label_contains("over the window");
    h.get_by_label_contains("peak 1.000 Hz");
    h.snapshot("workbench_flexseal_xy_spectrum");
}

#[test]
fn the_cursors_read_both_values_the_deltas_and_the_statistics_between() {
    let (mut h, _clock) = workbench(&["sine pitch 1 1"], 3.0, 2.0);
    freeze(&mut h);
    let wb = h.state_mut().workbench_mut();
    wb.set_cursor(true, 1.25);
    wb.set_cursor(false, 2.0);
    h.run();
    h.get_by_label("A 1.250 s, B 2.000 s, Δt 0.7500 s");
    // The read-out's figures are the window module's over the session's rows.
    let rows: Vec<[f64; 33]> = h.state().session().history().recent_between(0.0, 3.0).copied().collect();
    let ks = h.state().session().params().flexseal.spring_rate;
    let readout = h.state().workbench().readout(&rows, ks);
    let pitch = readout.iter().find(|r| r.trace == "pitch_deg").expect("pitch");
    let col = tvc_core::telemetry::column("pitch_deg").expect("column");
    let inside: Vec<f64> = rows.iter().filter(|r| (1.25..=2.0).contains(&r[0])).map(|r| r[col]).collect();
    let mean = inside.iter().sum::<f64>() / inside.len() as f64;
    assert!((pitch.between.mean - mean).abs() < 1e-12);
    assert_eq!(pitch.between.samples, inside.len());
    h.get_by_label(&tvc_gui::charts::fmt_value(pitch.between.rms));
    h.snapshot("workbench_cursors");
}

#[test]
fn a_run_over_the_ghost_of_the_last_one() {
    let (mut h, clock) = workbench(&["step pitch 1"], 1.5, 2.0);
    h.state_mut().keep_run_as_ghost();
    h.state_mut().session_mut().run_line("reset").expect("reset");
    h.state_mut().session_mut().run_line("tm tilt 1").expect("torque motors");
    h.state_mut().session_mut().run_line("step pitch 1").expect("step");
    advance(&mut h, &clock, 1.5);
    freeze(&mut h);
    assert!(h.state().session().engine().time() > 1.4, "the second run ran");
    h.get_by_label_contains("ghost: last run");
    assert!(h.query_all_by_label("dashed: last run").count() > 0, "the ghost's key above each time pane");
    h.snapshot("workbench_overlay");
}

#[test]
fn a_layout_goes_to_a_file_and_back_and_a_bad_one_is_named() {
    let dir = std::env::temp_dir().join(format!("tvc-layout-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let l = built_in_layouts().pop().expect("dense");
    let path = dir.join("dense.json");
    tvc_gui::workbench::export_layout(&l, &path).expect("export");
    assert_eq!(tvc_gui::workbench::import_layout(&path).expect("import"), l);
    std::fs::write(&path, std::fs::read_to_string(&path).expect("read").replace("pitch_deg", "pitch_flux")).expect("w");
    let e = tvc_gui::workbench::import_layout(&path).expect_err("unknown signal");
    assert!(e.contains("pitch_flux"), "{e}");
    std::fs::write(&path, "{ not json").expect("w");
    let e = tvc_gui::workbench::import_layout(&path).expect_err("bad");
    assert!(e.contains("dense.json:1:"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_ghost_aligns_on_a_chosen_event_and_the_view_exports_as_csv_and_png() {
    // A run whose pump fails at 0.5 s, kept; a second whose pump fails at 0.8 s.
    let (mut h, clock) = workbench(&["step pitch 1"], 0.5, 2.0);
    h.state_mut().session_mut().run_line("pump a fail").expect("fail");
    advance(&mut h, &clock, 1.0);
    h.state_mut().keep_run_as_ghost();
    for line in ["reset", "step pitch 1"] {
        h.state_mut().session_mut().run_line(line).expect(line);
    }
    advance(&mut h, &clock, 0.8);
    h.state_mut().session_mut().run_line("pump a fail").expect("fail");
    advance(&mut h, &clock, 0.7);
    freeze(&mut h);
    let live: Vec<(f64, String)> = tvc_core::SessionView::marks_between(h.state().session(), 0.0, 2.0)
        .into_iter()
        .map(|m| (m.t, m.label))
        .collect();
    let label = live.iter().find(|m| m.1.contains("pump A")).map(|m| m.1.clone()).expect("the live failure's mark");
    let offset = h.state_mut().workbench_mut().align_on(&label, &live).expect("aligned");
    assert!((offset - 0.3).abs() < 0.02, "shifted by {offset}: {live:?}");
    assert!(h.state_mut().workbench_mut().align_on("no such event", &live).is_err());
    // Export: the visible data as CSV and the window as a PNG, from the buttons.
    let dir = std::env::temp_dir().join(format!("tvc-wb-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("visible.csv");
    h.state_mut().workbench_mut().file = csv.display().to_string();
    h.run();
    h.get_by_label("export visible CSV").click();
    h.run();
    let text = std::fs::read_to_string(&csv).expect("the CSV");
    assert!(text.starts_with("t_s,pitch_cmd_deg,pitch_deg,yaw_cmd_deg,yaw_deg,pitch_error_deg"), "{text}");
    assert!(text.lines().count() > 1000, "the window's rows");
    let png = dir.join("view.png");
    h.state_mut().workbench_mut().file = png.display().to_string();
    h.run();
    h.get_by_label("export PNG").click();
    h.run();
    let picture = image::open(&png).expect("the PNG").to_rgba8();
    assert_eq!(picture.dimensions(), (1500, 950));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_time_panes_mark_the_faults_and_start_at_the_first_row() {
    // At 2.5 s with a 5 s window the panes show 0 to 5 s (no empty −2.5 to 0 s), the lost
    // torque motor at 1 s marked, and no legend over the traces (the names above are the key).
    let (mut h, clock) = workbench(&["sine rock 0.5 2"], 1.0, 5.0);
    h.state_mut().session_mut().run_line("tm rock 1").expect("fault");
    advance(&mut h, &clock, 1.5);
    freeze(&mut h);
    assert!(h.query_all_by_label("red lines: faults").count() > 0, "each time pane keys its fault lines");
    h.get_by_label_contains("t = 2.5");
    h.snapshot("workbench_fault_marks_from_the_start");
}
