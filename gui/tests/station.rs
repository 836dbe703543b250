//! The desktop console at a server, as the instructor: the class view and the malfunction
//! menu, rendered on the CPU. The server runs in this process on 127.0.0.1, its sessions
//! paced by a manual clock that never moves, so the picture is the same run to run.

use std::sync::Arc;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use tvc_core::Opening;
use tvc_faces::clock::ManualClock;
use tvc_gui::{ConsoleApp, Prefs};
use tvc_net::{Remote, Running, ServeConfig, Tokens};

fn class_server() -> (Running, Tokens) {
    let names = vec!["ada".to_string(), "bo".to_string()];
    let tokens = Tokens::generate(&names).expect("random");
    let sessions = names
        .iter()
        .map(|n| {
            let opening = Opening::resolve(Some("flight"), None, "flight").expect("flight");
            (n.clone(), opening.session(false))
        })
        .collect();
    let mut config = ServeConfig::new(tokens.clone());
    config.listen = std::net::SocketAddr::from(([127, 0, 0, 1], 0));
    let server = tvc_net::serve(sessions, Arc::new(ManualClock::default()), config).expect("binds loopback");
    (server, tokens)
}

fn instructor_console(server: &Running, tokens: &Tokens) -> Harness<'static, ConsoleApp<Remote>> {
    let token = tokens.listing().into_iter().find(|(l, _)| l == "instructor").map(|(_, t)| t).expect("seat");
    let remote = Remote::connect(&server.addr.to_string(), &token).expect("attaches");
    let mut app = ConsoleApp::new(remote, Box::new(ManualClock::default()), Prefs::default());
    app.set_show_timing(false);
    let mut h = tvc_gui::render::console_harness(Harness::builder().with_size([1500.0, 950.0]), app);
    // The class arrives twice a second.
    let end = Instant::now() + Duration::from_secs(5);
    while h.state().session().class().len() < 2 {
        assert!(Instant::now() < end, "no class view from the server within 5 s");
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    h
}

/// A few frames, for the windows to take their size.
fn settle(h: &mut Harness<'static, ConsoleApp<Remote>>) {
    for _ in 0..6 {
        h.step();
    }
}

#[test]
fn the_instructors_class_view_and_malfunction_menu() {
    let (server, tokens) = class_server();
    let mut h = instructor_console(&server, &tokens);
    h.key_press(egui::Key::K);
    settle(&mut h);
    h.get_by_label("take control");
    h.get_by_label("xducer rock pressure 1 stuck");
    h.snapshot("instructor_class");
    // An entry chosen offers to fire it now or to arm it.
    h.get_by_label("pump b fail").click();
    settle(&mut h);
    h.get_by_label("fire now");
    h.get_by_label("arm…");
    h.snapshot("malfunction_menu");
    // Fired now, it reaches the followed session on the server.
    h.get_by_label("fire now").click();
    let end = Instant::now() + Duration::from_secs(5);
    while !h.state().board().supply.pump_failed[1] {
        assert!(Instant::now() < end, "the pump never failed on the server");
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(server.hosts()[0].with(|s| s.session.engine().supply().pump_failed[1]));
    drop(h);
    drop(server.shutdown());
}
