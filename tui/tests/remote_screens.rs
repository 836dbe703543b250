//! The terminal console on a served session, drawn headless: a server in this process on
//! 127.0.0.1 (its sessions on a manual clock that never moves), an instructor's and a
//! trainee's `App<Remote>` on `TestBackend`. The same drawing code as a local session's.

use std::sync::Arc;
use std::time::{Duration, Instant};

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use tvc_core::{Opening, Scenario, Session};
use tvc_faces::Driven;
use tvc_faces::clock::ManualClock;
use tvc_net::{Remote, Running, ServeConfig, Tokens};
use tvc_tui::console::App;

fn serve_lesson() -> (Running, Tokens) {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-torque-motors-lost.toml");
    let lesson = Scenario::load(&path).expect("a shipped lesson");
    let free = Opening::resolve(Some("flight"), None, "flight").expect("flight").session(false);
    let sessions: Vec<(String, Session)> = vec![("ada".into(), Session::from_scenario(&lesson)), ("bo".into(), free)];
    let tokens = Tokens::generate(&["ada".into(), "bo".into()]).expect("random");
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
    (tvc_net::serve(sessions, Arc::new(ManualClock::default()), config).expect("binds"), tokens)
}

fn attach(server: &Running, tokens: &Tokens, seat: &str) -> App<Remote> {
    let token = tokens.listing().into_iter().find(|(l, _)| l == seat).map(|(_, t)| t).expect("seat");
    App::new(Remote::connect(&server.addr.to_string(), &token).expect("attaches"))
}

fn text(app: &App<Remote>) -> String {
    let mut t = Terminal::new(TestBackend::new(140, 45)).expect("terminal");
    t.draw(|f| app.draw(f)).expect("draw");
    format!("{}", t.backend())
}

/// Poll until the drawn screen holds `needle` (five seconds at most).
fn until(app: &mut App<Remote>, needle: &str) -> String {
    let clock = ManualClock::default();
    let end = Instant::now() + Duration::from_secs(5);
    loop {
        let _ = app.session.advance(&clock, 0.0);
        let s = text(app);
        if s.contains(needle) {
            return s;
        }
        assert!(Instant::now() < end, "`{needle}` never drawn:\n{s}");
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_remote_console_draws_the_served_session_for_its_seat() {
    let (server, tokens) = serve_lesson();
    let mut trainee = attach(&server, &tokens, "trainee ada");
    let s = until(&mut trainee, "BRIEFING");
    assert!(s.contains("trainee 127.0.0.1"), "the status bar says where and as whom:\n{s}");
    assert!(s.contains("trainee commands"), "{s}");
    assert!(!s.contains("instructor's notes"), "a trainee's briefing has no instructor's notes:\n{s}");
    let mut instructor = attach(&server, &tokens, "instructor");
    let s = until(&mut instructor, "instructor's notes");
    assert!(s.contains("instructor 127.0.0.1"), "{s}");
    // The class view and its malfunction menu; Enter puts the entry on the command line.
    instructor.on_key(KeyEvent::new(KeyCode::Char('k'), KeyModifiers::NONE));
    let s = until(&mut instructor, "▶ ada");
    assert!(s.contains("  bo ") && s.contains("servovalves and torque motors"), "{s}");
    instructor.on_key(KeyEvent::new(KeyCode::Down, KeyModifiers::NONE));
    instructor.on_key(KeyEvent::new(KeyCode::Enter, KeyModifiers::NONE));
    assert_eq!(instructor.input.as_deref(), Some("arm pump b fail "));
    // Esc leaves the command line (the class view stays); n follows the next trainee.
    instructor.on_key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    assert_eq!(instructor.input, None);
    instructor.on_key(KeyEvent::new(KeyCode::Char('n'), KeyModifiers::NONE));
    let s = until(&mut instructor, "following bo");
    assert!(s.contains("▶ bo"), "{s}");
    // The instructor takes control of bo's session: K, shown on the board.
    instructor.on_key(KeyEvent::new(KeyCode::Char('K'), KeyModifiers::SHIFT));
    until(&mut instructor, "instructor commands");
    drop(server.shutdown());
}

#[test]
fn the_class_view_shows_the_followed_trainees_records() {
    // ada's run of the torque-motor lesson, recorded by `tvc run`'s path into a store of
    // the test's own: the instructor's class view reads it with h.
    let dir = std::env::temp_dir().join(format!("tvc-class-records-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let store = dir.join("records.sqlite").display().to_string();
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-torque-motors-lost.toml");
    let writer = tvc_records::Writer::open(&store).expect("store");
    let lesson = Scenario::load(&path).expect("lesson");
    let record = tvc_tui::batch::RecordTo { writer: &writer, file: &path, trainee: "ada", recording: None };
    let run = tvc_tui::batch::run_scenario_recorded(&lesson, None, Some(record));
    assert_eq!(run.grade, tvc_tui::batch::Grade::Passed);
    writer.flush();
    let (server, tokens) = serve_lesson();
    let mut instructor = attach(&server, &tokens, "instructor").with_records(store);
    instructor.on_key(KeyEvent::new(KeyCode::Char('k'), KeyModifiers::NONE));
    let s = until(&mut instructor, "▶ ada");
    assert!(s.contains("h records"), "the class view says the key:\n{s}");
    instructor.on_key(KeyEvent::new(KeyCode::Char('h'), KeyModifiers::NONE));
    let s = until(&mut instructor, "training records");
    assert!(s.contains("# ada: 1 run(s)"), "{s}");
    assert!(s.contains(": 1 of 1 passed"), "{s}");
    assert!(s.contains("1 run(s) recorded, 1 graded and finished: 1 passed (100 %)"), "{s}");
    // Esc (or h) closes the records; the class view is there again.
    instructor.on_key(KeyEvent::new(KeyCode::Esc, KeyModifiers::NONE));
    until(&mut instructor, "▶ ada");
    let _ = std::fs::remove_dir_all(&dir);
}
