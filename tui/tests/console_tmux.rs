//! The real `tvc` binary in a real terminal (tmux), driven by keys as a person would: the
//! console opens on the flight configuration, shows help, takes a typed step command and a
//! controller switch, reacts to a resize, and restores the terminal on quit.

use std::process::Command;
use std::thread::sleep;
use std::time::Duration;

fn tmux(args: &[&str]) -> String {
    let out = Command::new("tmux")
        .args(args)
        .env("TERM", "xterm-256color")
        .output()
        .expect("tmux must be installed (.ci/run installs it)");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn screen(session: &str) -> String {
    tmux(&["capture-pane", "-t", session, "-p"])
}

fn wait_for(session: &str, needle: &str) -> String {
    for _ in 0..100 {
        let s = screen(session);
        if s.contains(needle) {
            return s;
        }
        sleep(Duration::from_millis(100));
    }
    panic!("`{needle}` never appeared:\n{}", screen(session));
}

#[test]
fn console_in_tmux_takes_keys_and_restores_the_terminal() {
    let session = format!("tvc-test-{}", std::process::id());
    let bin = env!("CARGO_BIN_EXE_tvc");
    let stats = std::env::temp_dir().join(format!("{session}.stats"));
    let cmd = format!("{bin} --stats {}; echo CONSOLE-EXITED; sleep 30", stats.display());
    tmux(&["-L", &session, "kill-server"]);
    let _ = Command::new("tmux")
        .args(["new-session", "-d", "-s", &session, "-x", "140", "-y", "45", &cmd])
        .status()
        .expect("tmux");
    let first = wait_for(&session, "pitch / yaw (deg)");
    assert!(first.contains("flight") && first.contains("flcu"), "opens on flight with the FLCU:\n{first}");
    // Help overlay, then any key closes it.
    tmux(&["send-keys", "-t", &session, "?"]);
    wait_for(&session, "this help (any key closes it)");
    tmux(&["send-keys", "-t", &session, "Escape"]);
    // A typed command.
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "step pitch 2", "Enter"]);
    let s = wait_for(&session, "pitch command: step +2.000");
    assert!(s.contains("pitch step +2.000"), "{s}");
    // A controller switch by key.
    tmux(&["send-keys", "-t", &session, "c"]);
    wait_for(&session, "controller: feedback_linearized");
    // Resizing to a too-small window says so; back to full size draws the console again.
    tmux(&["resize-window", "-t", &session, "-x", "70", "-y", "20"]);
    wait_for(&session, "Terminal too small");
    tmux(&["resize-window", "-t", &session, "-x", "140", "-y", "45"]);
    wait_for(&session, "pitch / yaw (deg)");
    // Quit: the shell's echo runs on the restored main screen.
    tmux(&["send-keys", "-t", &session, "q"]);
    let end = wait_for(&session, "CONSOLE-EXITED");
    assert!(!end.contains("pitch / yaw (deg)"), "the alternate screen must be gone:\n{end}");
    tmux(&["kill-session", "-t", &session]);
    let figures = std::fs::read_to_string(&stats).expect("stats file");
    assert!(figures.contains("fps"), "{figures}");
    let _ = std::fs::remove_file(stats);
}
