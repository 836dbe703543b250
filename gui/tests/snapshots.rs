//! Image snapshots of the main views, rendered on the CPU through wgpu (Mesa's lavapipe or
//! llvmpipe). The session runs a fixed script on a manual clock and is frozen before the
//! picture, so the app stops asking for repaints and the image is the same run to run;
//! `UPDATE_SNAPSHOTS=1` rewrites an image that no longer matches.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use tvc_faces::clock::ManualClock;
use tvc_gui::{ConsoleApp, Prefs, Tab};

fn scripted(lines: &[&str], seconds: f64, tab: Tab) -> Harness<'static, ConsoleApp> {
    let clock = ManualClock::default();
    let mut app = ConsoleApp::on_config("flight", Box::new(clock.clone()), Prefs::default()).expect("flight");
    app.set_show_timing(false);
    app.set_tab(tab);
    let mut h = Harness::builder().with_size([1500.0, 950.0]).build_eframe(move |cc| {
        tvc_gui::app::install_fonts(&cc.egui_ctx);
        app
    });
    for line in lines {
        h.state_mut().session_mut().run_line(line).expect(line);
    }
    let frames = (seconds * 60.0).round() as usize;
    for _ in 0..frames {
        clock.advance(1.0 / 60.0);
        h.step();
    }
    h.state_mut().session_mut().run_line("freeze").expect("freeze");
    h.run();
    h
}

#[test]
fn main_view_with_live_charts() {
    let mut h = scripted(&["sine pitch 1 1", "step yaw 0.5"], 3.0, Tab::Charts);
    h.snapshot("main_view");
}

#[test]
fn circuit_with_a_failed_pump_and_a_lost_torque_motor() {
    let mut h =
        scripted(&["pump a fail", "tm rock 2", "xducer tilt position 2 hard_over", "step pitch 1"], 1.0, Tab::Circuit);
    h.get_by_label("pump A");
    h.snapshot("circuit_failed_pump_lost_torque_motor");
}

#[test]
fn attitude_view_with_its_trail() {
    let mut h = scripted(&["sine pitch 2 0.5", "sine yaw 1.5 1"], 2.0, Tab::Attitude);
    h.snapshot("attitude_view");
}

#[test]
fn analysis_view_of_the_flcu() {
    let mut h = scripted(&[], 0.1, Tab::Analysis);
    h.state_mut().start_analysis();
    h.state_mut().analysis_mut().expect("job").wait();
    h.run();
    h.snapshot("analysis_flcu");
}
