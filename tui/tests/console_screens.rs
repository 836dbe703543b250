//! The console drawn headless on ratatui's `TestBackend`: snapshots of the main screens, and
//! key sequences driving the real `App` with their effect on the session asserted.
//!
//! The simulation is stepped directly (no wall clock), so every screen is deterministic.

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use tvc_core::Session;
use tvc_core::{Channel, ControllerKind, EngineConfig, Params, Shape};
use tvc_tui::console::App;

fn app() -> App {
    let p = Params::embedded("flight").expect("flight");
    let mut session = Session::new(EngineConfig::new(p).controller(ControllerKind::Flcu));
    // The wall clock a face gives (the recorder's flush bound); no debrief writer, so a
    // test writes no debrief anywhere.
    session.set_wall_clock(std::sync::Arc::new(tvc_faces::clock::SystemClock::default()));
    App::new(session)
}

fn run(app: &mut App, t: f64) {
    app.session.engine_mut().run_until(t).expect("run");
    app.session.sync_history();
}

fn screen(app: &App, w: u16, h: u16) -> Terminal<TestBackend> {
    let mut t = Terminal::new(TestBackend::new(w, h)).expect("terminal");
    t.draw(|f| app.draw(f)).expect("draw");
    t
}

fn key(app: &mut App, code: KeyCode) {
    app.on_key(KeyEvent::new(code, KeyModifiers::NONE));
}

fn type_line(app: &mut App, line: &str) {
    key(app, KeyCode::Char(':'));
    for c in line.chars() {
        key(app, KeyCode::Char(c));
    }
    key(app, KeyCode::Enter);
}

#[test]
fn normal_run_screen() {
    let mut a = app();
    run(&mut a, 0.3);
    type_line(&mut a, "step pitch 1");
    run(&mut a, 1.5);
    insta::assert_snapshot!("normal_run", screen(&a, 140, 45).backend());
}

#[test]
fn fault_with_its_alarm_screen() {
    let mut a = app();
    run(&mut a, 0.3);
    key(&mut a, KeyCode::Char('f')); // pump A fails: the selector valve moves tilt to HPU B
    type_line(&mut a, "xducer rock position 2 hard_over");
    type_line(&mut a, "step yaw 3");
    run(&mut a, 1.2);
    let s = screen(&a, 140, 45);
    let text = format!("{}", s.backend());
    assert!(text.contains("ALARM") && text.contains("rock LVDT 2 disagrees"), "{text}");
    assert!(text.contains("selector tilt←HPU B") && text.contains("         rock←HPU B"), "{text}");
    insta::assert_snapshot!("fault_with_alarm", s.backend());
}

#[test]
fn help_overlay_screen() {
    let mut a = app();
    run(&mut a, 0.2);
    key(&mut a, KeyCode::Char('?'));
    assert!(a.help);
    insta::assert_snapshot!("help_overlay", screen(&a, 140, 45).backend());
    key(&mut a, KeyCode::Char('x'));
    assert!(!a.help, "any key closes help");
}

#[test]
fn small_terminal_says_so() {
    let a = app();
    let s = screen(&a, 60, 20);
    assert!(format!("{}", s.backend()).contains("Terminal too small"));
    insta::assert_snapshot!("small_terminal", s.backend());
}

#[test]
fn keys_command_a_step_switch_the_controller_inject_faults_and_record() {
    let mut a = app();
    let dir = std::env::temp_dir().join(format!("tvc-keys-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    a.session.set_record_dir(&dir);
    run(&mut a, 0.1);
    // A step typed on the command line.
    type_line(&mut a, "step pitch 1.5");
    let w = *a.session.engine().commands().get(Channel::Pitch);
    assert_eq!((w.shape, w.amplitude), (Shape::Step, 1.5));
    // Arrow keys nudge the pitch command.
    key(&mut a, KeyCode::Up);
    assert!((a.session.engine().commands().get(Channel::Pitch).value(0.2) - 2.0).abs() < 1e-9);
    // c cycles the controller FLCU → feedback-linearized.
    key(&mut a, KeyCode::Char('c'));
    assert_eq!(a.session.engine().controller_kind(), ControllerKind::FeedbackLinearized);
    // t loses a tilt torque motor; F fails pump B.
    key(&mut a, KeyCode::Char('t'));
    key(&mut a, KeyCode::Char('F'));
    assert_eq!(a.session.engine().faults().torque_motors, [2, 3]);
    assert!(a.session.engine().supply().pump_failed[1]);
    // w starts recording to a named file, shown in the status bar.
    key(&mut a, KeyCode::Char('w'));
    let path = a.session.engine().recording().expect("recording").path().to_path_buf();
    run(&mut a, 0.3);
    assert!(format!("{}", screen(&a, 140, 45).backend()).contains("REC"));
    key(&mut a, KeyCode::Char('w'));
    assert!(a.session.engine().recording().is_none());
    let rows = std::fs::read_to_string(&path).expect("csv").lines().count();
    assert!(rows > 150, "{rows} rows");
    // An out-of-range command is refused on screen, and nothing changes.
    type_line(&mut a, "step pitch 20");
    assert!(a.session.messages().back().expect("message").contains("gimbal limit"));
    assert!(format!("{}", screen(&a, 140, 45).backend()).contains("refused"));
    // Space freezes; charts pause and scroll back while the simulation goes on.
    key(&mut a, KeyCode::Char(' '));
    assert!(a.session.pacer().paused());
    key(&mut a, KeyCode::Char(' '));
    for _ in 0..3 {
        key(&mut a, KeyCode::Char('['));
    }
    run(&mut a, 1.6);
    assert!(a.session.messages().back().is_some_and(|m| m.starts_with("chart window 0.625 s")), "[ says what it set");
    key(&mut a, KeyCode::Char('p'));
    let paused_at = a.charts.end().expect("paused");
    let view = format!("{}", screen(&a, 140, 45).backend());
    run(&mut a, 2.0);
    assert_eq!(a.charts.end(), Some(paused_at), "the view holds while the engine runs");
    let charts =
        |s: &str| s.lines().skip(1).take(30).map(|l| l.chars().take(100).collect::<String>()).collect::<Vec<_>>();
    assert_eq!(charts(&format!("{}", screen(&a, 140, 45).backend())), charts(&view), "and looks the same");
    key(&mut a, KeyCode::Left);
    assert!(a.charts.cursor().expect("cursor") < paused_at, "← moves the readout cursor back");
    a.on_key(KeyEvent::new(KeyCode::Left, KeyModifiers::SHIFT));
    assert!(a.charts.end().expect("scrolled") < paused_at, "Shift+← scrolls");
    key(&mut a, KeyCode::Home);
    assert!(a.charts.end().expect("start") <= a.charts.window() + 1e-9, "Home: the session's start");
    key(&mut a, KeyCode::End);
    assert_eq!(a.charts.end(), None, "End: live");
    // a acknowledges alarms; q quits.
    key(&mut a, KeyCode::Char('a'));
    assert_eq!(a.session.engine().alarms().unacknowledged(), 0);
    key(&mut a, KeyCode::Char('q'));
    assert!(a.quit);
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_lesson_opens_on_its_briefing_as_the_trainees_console() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-lvdt-hard-over.toml");
    let lesson = tvc_core::Scenario::load(&path).expect("lesson").for_trainee();
    let mut a = App::new(Session::from_scenario(&lesson));
    a.session.set_auto_debrief(false);
    let s = screen(&a, 140, 45);
    let text = format!("{}", s.backend());
    assert!(text.contains("BRIEFING · Position transducers failing hard-over"), "{text}");
    assert!(text.contains("graded on"), "{text}");
    assert!(text.contains("trainee's authority: faults, freeze, rate and rewind are the instructor's"), "{text}");
    assert!(!text.contains("at 7 s") && !text.contains("instructor's notes"), "no failure schedule: {text}");
    insta::assert_snapshot!("lesson_briefing", s.backend());
    // The trainee may not arm a malfunction (the refusal is on the message line), nor freeze.
    type_line(&mut a, "arm pump b fail when rock_deg above 3");
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("armed malfunctions are the instructor's"), "{text}");
    // Enter starts the lesson.
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.session.run_state(), tvc_core::RunState::Running);
    key(&mut a, KeyCode::Char(' '));
    assert_eq!(a.session.run_state(), tvc_core::RunState::Running, "freeze is the instructor's");
}

#[test]
fn lesson_view_shows_objectives_criteria_and_armed_malfunctions() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-lvdt-hard-over.toml");
    // The trainee's console (the lesson without its model answer) with the instructor at it.
    let lesson = tvc_core::Scenario::load(&path).expect("lesson").for_trainee();
    let mut a = App::new(Session::from_scenario(&lesson));
    a.session.set_auto_debrief(false);
    a.session.set_role(tvc_core::Role::Instructor);
    type_line(&mut a, "start");
    type_line(&mut a, "arm pump b fail when rock_deg above 3");
    a.session.run_headless(7.5).expect("run");
    // The trainee acknowledges (the instructor's acknowledgement would not be theirs).
    a.session.execute_as(tvc_core::Role::Trainee, tvc_core::Command::Acknowledge).expect("ack");
    a.session.run_headless(8.0).expect("run");
    let s = screen(&a, 140, 45);
    let text = format!("{}", s.backend());
    assert!(text.contains("Position transducers failing hard-over"), "{text}");
    assert!(text.contains("[PASS] transducer_failed rises:"), "{text}");
    assert!(text.contains("[waiting] position_error"), "{text}");
    assert!(text.contains("when rock_deg above 3:"), "the instructor sees what is armed: {text}");
    insta::assert_snapshot!("lesson_side_block", s.backend());
    // `l` opens the lesson view over the charts: the objectives and criteria in full, and
    // for the instructor the armed list and the instructor's notes.
    key(&mut a, KeyCode::Char('l'));
    let s = screen(&a, 140, 45);
    let text = format!("{}", s.backend());
    assert!(text.contains("· Hold 0.5° rock on the FLCU"), "{text}");
    assert!(text.contains("[PASS] transducer_failed rises: acknowledge within 3 s of each rising:"), "{text}");
    assert!(text.contains("[waiting] position_error rises: controller to open_loop within 12 s"), "{text}");
    assert!(text.contains("when rock_deg above 3: instructor: pump B: FAILED"), "{text}");
    assert!(text.contains("· The first rock LVDT goes hard-over at 7 s"), "the instructor's notes: {text}");
    insta::assert_snapshot!("lesson_view", s.backend());
    // The same moment on the trainee's console: no armed list, no instructor's notes.
    a.session.set_role(tvc_core::Role::Trainee);
    // (The message line held the instructor's own last reply: the trainee's next command
    // replaces it.)
    type_line(&mut a, "pump a fail");
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("faults and their repair are the instructor's"), "{text}");
    assert!(!text.contains("rock_deg above 3") && !text.contains("hard-over at 2 s"), "{text}");
    assert!(text.contains("[PASS] transducer_failed rises:"), "the criteria stay: {text}");
    key(&mut a, KeyCode::Char('l'));
    assert!(!a.lesson_view);
}

#[test]
fn a_paste_is_text_for_the_command_line_never_keys() {
    let mut a = app();
    run(&mut a, 0.2);
    // What a careless paste would do as keys: switch the supply, acknowledge, record, freeze.
    a.on_paste("s a w \nsupply ghu\r\nack");
    assert_eq!(a.input.as_deref(), Some("s a w  supply ghu  ack"), "taken as one line of text");
    assert_eq!(a.session.engine().supply().kind, tvc_core::SupplyKind::Hpu);
    assert!(a.session.engine().recording().is_none());
    assert!(!a.session.pacer().paused());
    // A paste longer than the line keeps what fits, and says so.
    key(&mut a, KeyCode::Esc);
    a.on_paste(&"x".repeat(10_000));
    assert_eq!(a.input.as_ref().map(String::len), Some(tvc_tui::console::MAX_LINE));
    assert!(a.session.messages().back().is_some_and(|m| m.contains("cut at")));
}

#[test]
fn ctrl_letters_type_in_the_command_line_and_fire_no_hotkey_outside_it() {
    let mut a = app();
    run(&mut a, 0.2);
    let ctrl = |c| KeyEvent::new(KeyCode::Char(c), KeyModifiers::CONTROL);
    a.on_key(ctrl('f'));
    a.on_key(KeyEvent::new(KeyCode::Char('s'), KeyModifiers::ALT));
    assert!(!a.session.engine().supply().pump_failed[0], "Ctrl-F is not `f`");
    assert_eq!(a.session.engine().supply().kind, tvc_core::SupplyKind::Hpu, "Alt-S is not `s`");
    key(&mut a, KeyCode::Char(':'));
    a.on_key(ctrl('f'));
    assert_eq!(a.input.as_deref(), Some("f"));
}

#[test]
fn charts_have_legends_with_values_and_a_readout_cursor_when_paused() {
    let mut a = app();
    run(&mut a, 0.3);
    type_line(&mut a, "step pitch 1");
    run(&mut a, 1.5);
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("pitch / yaw (deg) ┄ pitch cmd 1.000"), "legend with the latest value and unit:\n{text}");
    assert!(text.contains("servovalve current (mA) ━ tilt Ic"), "{text}");
    key(&mut a, KeyCode::Char('p'));
    for _ in 0..5 {
        key(&mut a, KeyCode::Left);
    }
    let cursor = a.charts.cursor().expect("cursor");
    assert!((cursor - 1.0).abs() < 0.01, "5 steps of 2 % of 5 s back from 1.5 s: {cursor}");
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains(&format!("PAUSED · cursor {cursor:.3} s")), "{text}");
    insta::assert_snapshot!("paused_with_cursor", screen(&a, 140, 45).backend());
}

#[test]
fn the_console_is_usable_at_80_by_24() {
    let mut a = app();
    run(&mut a, 0.3);
    type_line(&mut a, "step pitch 1");
    run(&mut a, 1.0);
    let text = format!("{}", screen(&a, 80, 24).backend());
    assert!(!text.contains("Terminal too small"), "{text}");
    assert!(text.contains("pitch / yaw (deg)") && text.contains("servovalve current"), "{text}");
    insta::assert_snapshot!("compact_80x24", screen(&a, 80, 24).backend());
}

#[test]
fn reset_asks_first_and_says_what_it_restores() {
    let mut a = app();
    run(&mut a, 0.3);
    key(&mut a, KeyCode::Char('r'));
    assert!((a.session.engine().time() - 0.3).abs() < 1e-9, "not yet");
    let m = a.session.messages().back().expect("asked").clone();
    assert!(m.contains("reset?") && m.contains("controller flcu") && m.contains("supply hpu"), "{m}");
    key(&mut a, KeyCode::Char('x'));
    assert!(a.session.messages().back().is_some_and(|m| m == "reset cancelled"));
    key(&mut a, KeyCode::Char('r'));
    key(&mut a, KeyCode::Char('r'));
    assert_eq!(a.session.engine().time(), 0.0, "confirmed");
}

#[test]
fn a_flooding_condition_is_one_line_with_a_count_and_the_log_filters_and_scrolls() {
    let p = Params::embedded("pqm1").expect("pqm1");
    let mut a = App::new(Session::new(EngineConfig::new(p).controller(ControllerKind::Ilcu)));
    type_line(&mut a, "supply ghu");
    type_line(&mut a, "square tilt 2 2");
    run(&mut a, 0.2);
    type_line(&mut a, "controller flcu");
    run(&mut a, 4.0);
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("(×"), "repeats counted:\n{text}");
    assert!(text.contains("operator: controller: flcu"), "the switch stays in view:\n{text}");
    insta::assert_snapshot!("collapsed_log", screen(&a, 140, 45).backend());
    key(&mut a, KeyCode::Char('g'));
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("event log: operator actions") && !text.contains("spool at stop (×"), "{text}");
    key(&mut a, KeyCode::Char('g'));
    key(&mut a, KeyCode::Char('g'));
    key(&mut a, KeyCode::Char('{'));
    assert_eq!(a.log_scroll, 3);
}

#[test]
fn a_reviewed_run_shows_its_timeline_and_steps_from_mark_to_mark() {
    // A lesson with its model answer is what a trainee's saved run looks like.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let saved = tvc_core::Scenario::load(&path).expect("lesson");
    let mut a = App::new(Session::review(&saved).expect("review"));
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("review t = 21.000 / 21.000 s"), "{text}");
    assert!(text.contains('F') && text.contains('A') && text.contains('▲'), "marks and the cursor: {text}");
    // `,` steps back to the last mark, `.` forward; `seek` goes anywhere.
    key(&mut a, KeyCode::Char(','));
    let back = a.session.engine().time();
    assert!(back < 21.0, "{back}");
    type_line(&mut a, "seek 7.1");
    assert!((a.session.engine().time() - 7.1).abs() < 1e-9);
    key(&mut a, KeyCode::Char('.'));
    assert!(a.session.engine().time() > 7.1);
    let s = screen(&a, 140, 45);
    insta::assert_snapshot!("review_timeline", s.backend());
}

#[test]
fn the_workbench_picks_signals_plots_xy_and_spectrum_and_reads_the_cursors() {
    let mut a = app();
    type_line(&mut a, "sine pitch 1 1");
    run(&mut a, 4.0);
    key(&mut a, KeyCode::Char('b'));
    assert!(a.bench.is_some());
    // Tab to the y slot, Enter, search, take: the picker sets it.
    key(&mut a, KeyCode::Tab);
    key(&mut a, KeyCode::Enter);
    for c in "rock_p1".chars() {
        key(&mut a, KeyCode::Char(c));
    }
    let t = screen(&a, 140, 45);
    let text = format!("{}", t.backend());
    assert!(text.contains("pick the y signal: 1 found") && text.contains("rock_p1_psi (psi)"), "{text}");
    key(&mut a, KeyCode::Enter);
    assert_eq!(a.bench.as_ref().map(|b| b.y.as_str()), Some("rock_p1_psi"));
    // Keys that are hotkeys elsewhere type into the picker ('f' would fail pump A).
    key(&mut a, KeyCode::Enter);
    key(&mut a, KeyCode::Char('f'));
    key(&mut a, KeyCode::Esc);
    assert!(!a.session.engine().supply().pump_failed[0], "typed, not a hotkey");
    // Cursors at the paused charts' cursor: ( at the end, ← moves it, ) there.
    key(&mut a, KeyCode::Char('p'));
    key(&mut a, KeyCode::Char('('));
    for _ in 0..10 {
        key(&mut a, KeyCode::Left);
    }
    key(&mut a, KeyCode::Char(')'));
    let (ta, tb) = a.bench.as_ref().map(|b| (b.a.expect("A"), b.b.expect("B"))).expect("bench");
    // The charts paused at the newest row; ten steps of 2 % of the 5 s window back is 1 s.
    let end = a.session.history().latest().map(|r| r[0]).expect("rows");
    assert!((ta - end).abs() < 1e-9 && (tb - (end - 1.0)).abs() < 1e-6, "A {ta}, B {tb}");
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains(&format!("A {ta:.3} s  B {tb:.3} s  Δt -1.0000 s")), "{text}");
    // At 140 columns the pane's title drops the units (the footing's area carries them).
    assert!(text.contains("y rock_p1_psi · x tilt_deg"), "{text}");
    assert!(text.contains("psi·deg"), "{text}");
    let wide = format!("{}", screen(&a, 220, 45).backend());
    assert!(wide.contains("XY y rock_p1_psi (psi) against x tilt_deg (deg)"), "{wide}");
    assert!(text.contains("peak 1.00"), "{text}");
    insta::assert_snapshot!("workbench", screen(&a, 140, 45).backend());
    // Esc closes it, and the charts are back.
    key(&mut a, KeyCode::Esc);
    assert!(a.bench.is_none());
}

/// A small campaign's result as `tvc campaign --out DIR` writes it.
fn campaign_dir(tag: &str) -> std::path::PathBuf {
    use tvc_core::analysis::campaign;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/flight-sine-5hz.toml");
    let faults = ["tm rock 1", "tm rock 2", "pump a fail"].map(|w| campaign::parse_fault(w).expect("fault"));
    let plan = campaign::Plan {
        scenario: tvc_core::Scenario::load(&path).expect("scenario"),
        faults: campaign::with_pairs(&faults, false),
        times: vec![0.3, 0.9],
        controllers: vec![ControllerKind::Flcu],
    };
    let rows: Vec<Vec<String>> =
        campaign::run(&plan, None, 2, &|| {}).expect("runs").into_iter().map(|r| r.cells).collect();
    let dir = std::env::temp_dir().join(format!("tvc-console-campaign-{tag}-{}", std::process::id()));
    campaign::save(&dir, &rows, Some(&campaign::plan_toml(&path, &plan).expect("plan"))).expect("save");
    dir
}

#[test]
fn the_campaign_view_sorts_selects_and_opens_a_case() {
    let dir = campaign_dir("tui");
    let view = tvc_faces::campaign::CampaignView::open(&dir).expect("opens");
    // It opens on the worst case's run, played to its end, with the worksheet shown.
    let mut a = app().with_campaign(view).expect("the worst case runs");
    assert!(a.campaign_shown);
    let worst = a.campaign.as_ref().and_then(|v| v.opened).expect("a case opened");
    let end = a.session.engine().time();
    assert!(end > 1.0, "played to its end: {end} s");
    let text = format!("{}", screen(&a, 140, 45).backend());
    assert!(text.contains("campaign flight 5 Hz pitch sine: case 1 of 6"), "{text}");
    assert!(text.contains("severity ▼"), "sorted worst first: {text}");
    insta::assert_snapshot!("campaign", screen(&a, 140, 45).backend());
    // ↓ and Enter open the next case: its message names it, the view gives way to the charts.
    key(&mut a, KeyCode::Down);
    let next = a.campaign.as_ref().and_then(tvc_faces::campaign::CampaignView::selected_row).expect("row");
    key(&mut a, KeyCode::Enter);
    assert!(!a.campaign_shown);
    assert_eq!(a.campaign.as_ref().and_then(|v| v.opened), Some(next));
    assert_ne!(next, worst);
    let said = a.session.messages().back().cloned().unwrap_or_default();
    assert!(said.starts_with(&format!("case {next}: ")) && said.contains("its healthy twin is the ghost"), "{said}");
    // `o` brings the table back; `s` sorts on the next column (the failure mode's, then
    // reversed on a second press of the same column is `s` cycling on).
    key(&mut a, KeyCode::Char('o'));
    assert!(a.campaign_shown);
    key(&mut a, KeyCode::Char('s'));
    let v = a.campaign.as_ref().expect("view");
    assert_eq!(v.sort.0, 5, "peak error next");
    let peaks: Vec<f64> = v.order.iter().map(|&r| v.cells(r)[5].parse().unwrap_or(f64::INFINITY)).collect();
    assert!(peaks.windows(2).all(|p| p[0] >= p[1]), "peak error, largest first: {peaks:?}");
    // Without a campaign, `o` says how to open one.
    let mut plain = app();
    key(&mut plain, KeyCode::Char('o'));
    assert!(plain.session.messages().back().is_some_and(|m| m.contains("tvc --campaign DIR")));
    let _ = std::fs::remove_dir_all(&dir);
}
