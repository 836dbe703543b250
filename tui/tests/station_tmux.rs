//! The instructor station for real: `tvc serve` and two `tvc --connect` consoles, an
//! instructor's and a trainee's, each in its own tmux window, on 127.0.0.1. The instructor
//! arms a pump failure on a condition; the trainee never sees the armed list, and sees the
//! alarm when it fires; the debrief the server writes names both.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::thread::sleep;
use std::time::Duration;

struct Tmux {
    socket: String,
}

impl Tmux {
    fn run(&self, args: &[&str]) -> String {
        let out = Command::new("tmux")
            .arg("-L")
            .arg(&self.socket)
            .args(args)
            .env("TERM", "xterm-256color")
            .output()
            .expect("tmux must be installed (.ci/run installs it)");
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn screen(&self, window: &str) -> String {
        self.run(&["capture-pane", "-t", window, "-p"])
    }

    /// The window's screen once it shows `needle` (ten seconds at most).
    fn wait_for(&self, window: &str, needle: &str) -> String {
        for _ in 0..100 {
            let s = self.screen(window);
            if s.contains(needle) {
                return s;
            }
            sleep(Duration::from_millis(100));
        }
        panic!("`{needle}` never appeared in {window}:\n{}", self.screen(window));
    }

    fn keys(&self, window: &str, keys: &[&str]) {
        let mut args = vec!["send-keys", "-t", window];
        args.extend_from_slice(keys);
        self.run(&args);
    }

    fn text(&self, window: &str, text: &str) {
        self.run(&["send-keys", "-t", window, "-l", text]);
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        self.run(&["kill-server"]);
    }
}

fn files_named(dir: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(files_named(&p, suffix));
        } else if p.to_string_lossy().ends_with(suffix) {
            out.push(p);
        }
    }
    out
}

#[test]
fn an_instructor_arms_a_failure_the_trainee_sees_only_when_it_fires() {
    let tag = format!("tvc-station-{}", std::process::id());
    let dir = std::env::temp_dir().join(&tag);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temporary folder");
    let tokens = dir.join("tokens.toml");
    let (instructor, trainee) = ("instructor-token-0123456789", "trainee-ada-token-0123456789");
    std::fs::write(&tokens, format!("instructor = \"{instructor}\"\n[trainees]\nada = \"{trainee}\"\n"))
        .expect("tokens");
    let port = std::net::TcpListener::bind("127.0.0.1:0").expect("loopback").local_addr().expect("addr").port();
    let addr = format!("127.0.0.1:{port}");
    let bin = env!("CARGO_BIN_EXE_tvc");
    let lesson = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-pump-failure-at-40s.toml");
    let t = Tmux { socket: tag.clone() };
    t.run(&["kill-server"]);
    let serve = format!(
        "cd {} && {bin} serve {} --trainee ada --tokens {} --listen {addr} --record-dir served --debrief-dir debriefs; echo SERVER-EXITED; sleep 30",
        dir.display(),
        lesson.display(),
        tokens.display()
    );
    t.run(&["new-session", "-d", "-s", "station", "-n", "server", "-x", "150", "-y", "45", &serve]);
    t.wait_for("server", "session(s) on ws://");
    let console = |token: &str| format!("TVC_TOKEN={token} {bin} --connect {addr}; echo CONSOLE-EXITED; sleep 30");
    t.run(&["new-window", "-d", "-n", "trainee", &console(trainee)]);
    t.run(&["new-window", "-d", "-n", "instructor", &console(instructor)]);
    t.run(&["resize-window", "-t", "trainee", "-x", "150", "-y", "45"]);
    t.run(&["resize-window", "-t", "instructor", "-x", "150", "-y", "45"]);
    let s = t.wait_for("trainee", "BRIEFING");
    assert!(s.contains("trainee 127.0.0.1"), "the status bar says where and as whom:\n{s}");
    t.wait_for("instructor", "instructor 127.0.0.1");
    // The trainee starts the lesson; the instructor arms a failure three seconds after a
    // condition the lesson's 1° pitch hold soon meets.
    t.keys("trainee", &["Enter"]);
    t.wait_for("trainee", " RUN ");
    t.keys("instructor", &[":"]);
    t.wait_for("instructor", ":█");
    t.text("instructor", "arm pump b fail when pitch_deg above 0.5 delay 3");
    t.wait_for("instructor", "delay 3█");
    t.keys("instructor", &["Enter"]);
    let armed = t.wait_for("instructor", "armed #2");
    assert!(armed.contains("pump B: FAILED"), "{armed}");
    // The instructor's class view and malfunction menu.
    t.keys("instructor", &["k"]);
    let class = t.wait_for("instructor", "class · following ada");
    assert!(class.contains("supply and pumps") && class.contains("xducer tilt position 1 hard_over"), "{class}");
    t.keys("instructor", &["k"]);
    // Until it fires the trainee sees no armed list and no schedule in the log.
    let before = t.screen("trainee");
    assert!(!before.contains("armed"), "the trainee saw the schedule:\n{before}");
    let fired = t.wait_for("trainee", "pump B failed");
    assert!(fired.contains("ALARM"), "{fired}");
    assert!(!fired.contains("armed #"), "{fired}");
    t.keys("trainee", &["a"]);
    sleep(Duration::from_millis(500));
    t.keys("trainee", &["q"]);
    t.keys("instructor", &["q"]);
    t.wait_for("trainee", "CONSOLE-EXITED");
    t.wait_for("instructor", "CONSOLE-EXITED");
    // The server ends on Ctrl-C with the session saved and the debrief written.
    t.keys("server", &["C-c"]);
    t.wait_for("server", "SERVER-EXITED");
    let debriefs = files_named(&dir, "-debrief.md");
    assert_eq!(debriefs.len(), 1, "one debrief: {debriefs:?}");
    let text = std::fs::read_to_string(&debriefs[0]).expect("debrief");
    assert!(text.contains("trainee: **ada**"), "{text}");
    assert!(text.contains("instructor: pump B: FAILED"), "{text}");
    // In the run's own folder under the record folder.
    let runs: Vec<_> = std::fs::read_dir(dir.join("served"))
        .expect("record folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    assert_eq!(runs.len(), 1, "{runs:?}");
    assert!(runs[0].join("ada/ada-session.toml").is_file(), "the session is saved");
    let _ = std::fs::remove_dir_all(&dir);
}
