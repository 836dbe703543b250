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
    wait_within(session, needle, 10.0)
}

/// Wait up to `seconds` for `needle` on the screen.
fn wait_within(session: &str, needle: &str, seconds: f64) -> String {
    wait_for_any(session, &[needle], seconds)
}

/// Wait up to `seconds` for any of `needles` on the screen, looking every 25 ms: a message
/// line can be replaced within a tenth of a second of wall time at twice real time.
fn wait_for_any(session: &str, needles: &[&str], seconds: f64) -> String {
    let until = std::time::Instant::now() + Duration::from_secs_f64(seconds);
    while std::time::Instant::now() < until {
        let s = screen(session);
        if needles.iter().any(|n| s.contains(n)) {
            return s;
        }
        sleep(Duration::from_millis(25));
    }
    panic!("none of {needles:?} appeared:\n{}", screen(session));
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
    // The next key waits: an Escape read with the ':' after it is Alt+':' to a terminal.
    sleep(Duration::from_millis(150));
    // A typed command.
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "step pitch 2", "Enter"]);
    let s = wait_for(&session, "pitch command (deg): step +2.000");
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

/// Whether a process is still there.
fn alive(pid: &str) -> bool {
    Command::new("kill").args(["-0", pid]).status().is_ok_and(|s| s.success())
}

/// The both-pumps lesson's console in a tmux session of its own, `tag`ged, in a fresh folder
/// whose `data` is its per-user data folder, with `args`; `lesson` replaces the shipped
/// file's text when given. The pid file names the console itself (`exec` keeps the shell's
/// pid). Returns the tmux session's name, the folder and the pid file.
fn lesson_in_tmux(tag: &str, lesson: Option<String>, args: &str) -> (String, std::path::PathBuf, std::path::PathBuf) {
    lesson_file_in_tmux(tag, "lesson-both-pumps-fail.toml", lesson, args)
}

/// [`lesson_in_tmux`] on the shipped lesson `name`.
fn lesson_file_in_tmux(
    tag: &str,
    name: &str,
    lesson: Option<String>,
    args: &str,
) -> (String, std::path::PathBuf, std::path::PathBuf) {
    let session = format!("tvc-{tag}-{}", std::process::id());
    let bin = env!("CARGO_BIN_EXE_tvc");
    let dir = std::env::temp_dir().join(format!("tvc-tmux-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(name);
    let file = match lesson {
        Some(text) => {
            let copy = dir.join(name.trim_start_matches("lesson-"));
            std::fs::write(&copy, text).expect("lesson copy");
            copy
        }
        None => shipped,
    };
    let pidfile = dir.join("pid");
    // The outer shell ignores the hang-up a killed session sends, to write the console's
    // exit status (`status`) after it; the console installs its own handler.
    let cmd = format!(
        "cd {} && trap '' HUP; sh -c 'echo $$ > {}; exec env XDG_DATA_HOME={} {bin} {} {args}'; s=$?; echo $s > status; echo CONSOLE-EXITED $s; sleep 30",
        dir.display(),
        pidfile.display(),
        dir.join("data").display(),
        file.display()
    );
    let _ = Command::new("tmux")
        .args(["new-session", "-d", "-s", &session, "-x", "160", "-y", "50", &cmd])
        .status()
        .expect("tmux");
    (session, dir, pidfile)
}

#[test]
fn a_lesson_in_tmux_briefs_refuses_grades_and_exits_on_sigterm_when_frozen() {
    // The shipped lesson, lending the trainee the rate (twice real time, so that the test
    // takes half the lesson's 21 s); the debrief goes to the per-user data folder (here the
    // test's own), never the current one.
    let shipped =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios/lesson-both-pumps-fail.toml");
    let text =
        std::fs::read_to_string(shipped).expect("lesson").replace("[lesson]\n", "[lesson]\ntrainee_may = [\"rate\"]\n");
    let (session, dir, pidfile) = lesson_in_tmux("lesson", Some(text), "--trainee ada");
    let brief = wait_for(&session, "BRIEFING · Both pumps fail");
    assert!(brief.contains("graded on") && brief.contains("Enter (or :start) begins the lesson"), "{brief}");
    assert!(!brief.contains("fails at 7 s"), "the trainee is not told the failure schedule:\n{brief}");
    // The trainee's fault command is refused, on screen.
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "pump a fail", "Enter"]);
    wait_for(&session, "faults and their repair are the instructor's");
    tmux(&["send-keys", "-t", &session, ":"]);
    // A refused line stays on the command line for correcting: Escape leaves it. The next
    // key waits: an Escape read together with the ':' after it is Alt+':' to a terminal.
    tmux(&["send-keys", "-t", &session, "Escape"]);
    sleep(Duration::from_millis(150));
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "rate 2", "Enter"]);
    wait_for(&session, "rate 2×");
    tmux(&["send-keys", "-t", &session, "Enter"]);
    let first = wait_for(&session, "lesson started");
    assert!(first.contains("[waiting] pump_failed"), "the criteria are shown:\n{first}");
    // A person's reaction to each alarm (a key pressed at once would be quicker than anyone
    // reacts, and flagged): half a second of wall time, a second of the lesson's at 2×.
    wait_for(&session, "pump A failed");
    sleep(Duration::from_millis(500));
    tmux(&["send-keys", "-t", &session, "a"]);
    wait_for(&session, "[PASS] pump_failed");
    wait_for(&session, "pump B failed");
    sleep(Duration::from_millis(500));
    tmux(&["send-keys", "-t", &session, "a"]);
    // The alarm's message may be replaced by the spool and position alarms that follow it
    // within 0.3 s of the lesson; its row in the alarm list (cut to the panel, "ACTIVE: rock
    // supply pressu…") stays.
    wait_for_any(&session, &["supply pressure low", ": rock supply", ": tilt supply"], 10.0);
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "supply ghu", "Enter"]);
    let end = wait_for(&session, "lesson PASSED");
    assert!(end.contains("FROZEN") && end.contains("[PASS] supply_low"), "frozen with the grade:\n{end}");
    // Frozen at the end, SIGTERM ends it.
    let pid = std::fs::read_to_string(&pidfile).expect("pid").trim().to_string();
    let _ = Command::new("kill").args(["-TERM", &pid]).status().expect("kill");
    wait_for(&session, "CONSOLE-EXITED 143");
    tmux(&["kill-session", "-t", &session]);
    assert!(!dir.join("tvc-both-pumps-fail-debrief.md").exists(), "nothing written into the current folder");
    let debriefs = dir.join("data/tvc/debriefs");
    let names: Vec<String> = std::fs::read_dir(&debriefs)
        .expect("debrief folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    let md_name = names
        .iter()
        .find(|n| n.starts_with("tvc-both-pumps-fail-ada-") && n.ends_with("-debrief.md"))
        .unwrap_or_else(|| panic!("named after the lesson, the trainee and the time: {names:?}"));
    let md = std::fs::read_to_string(debriefs.join(md_name)).expect("debrief");
    assert!(md.contains("grade: **PASSED** (2 of 2 criteria passed)"), "{md}");
    assert!(md.contains("trainee: **ada**"), "{md}");
    assert!(md.contains("| pump A failed | 7.000 |"), "{md}");
    assert!(md.contains("s: rate 2× (by the trainee)"), "the lent rate is flagged:\n{md}");
    let stem = md_name.trim_end_matches("-debrief.md");
    for png in ["angles", "hydraulics"] {
        let bytes = std::fs::read(debriefs.join(format!("{stem}-{png}.png"))).expect(png);
        assert_eq!(&bytes[..4], b"\x89PNG");
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn a_console_frozen_at_a_lessons_end_exits_when_its_terminal_goes_away() {
    // The instructor's console, run to the end at the maximum rate.
    let (session, dir, pidfile) = lesson_in_tmux("gone", None, "--instructor");
    wait_for(&session, "BRIEFING · Both pumps fail");
    tmux(&["send-keys", "-t", &session, "Enter"]);
    tmux(&["send-keys", "-t", &session, "w"]);
    tmux(&["send-keys", "-t", &session, "4"]);
    wait_for(&session, "lesson FAILED");
    let pid = std::fs::read_to_string(&pidfile).expect("pid").trim().to_string();
    assert!(alive(&pid));
    tmux(&["kill-session", "-t", &session]);
    // A lost terminal is a hang-up: the recording closed with its event log, status 129.
    let status = dir.join("status");
    for _ in 0..50 {
        if status.exists() {
            break;
        }
        sleep(Duration::from_millis(100));
    }
    let code = std::fs::read_to_string(&status).unwrap_or_default();
    assert_eq!(code.trim(), "129", "the console's exit status");
    let files: Vec<String> =
        std::fs::read_dir(&dir).expect("dir").filter_map(|e| e.ok()?.file_name().into_string().ok()).collect();
    assert!(files.iter().any(|f| f.ends_with("-events.log")), "the event log beside the recording: {files:?}");
    for _ in 0..50 {
        if !alive(&pid) {
            break;
        }
        sleep(Duration::from_millis(100));
    }
    let gone = !alive(&pid);
    if !gone {
        let _ = Command::new("kill").args(["-KILL", &pid]).status();
    }
    assert!(gone, "the console outlived its terminal by 5 s");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn sigterm_restores_the_terminal_and_the_exit_status_says_so() {
    let session = format!("tvc-term-{}", std::process::id());
    let bin = env!("CARGO_BIN_EXE_tvc");
    let pidfile = std::env::temp_dir().join(format!("{session}.pid"));
    // `exec` keeps the shell's pid, so the pid file names the console itself.
    let cmd = format!(
        "sh -c 'echo $$ > {}; exec {bin} --config pqm1'; echo CONSOLE-EXITED $?; stty -a | tr ' ;' '\\n\\n' | grep -x -- '-\\?echo'; echo STTY-DONE; sleep 30",
        pidfile.display()
    );
    let _ = Command::new("tmux")
        .args(["new-session", "-d", "-s", &session, "-x", "140", "-y", "45", &cmd])
        .status()
        .expect("tmux");
    wait_for(&session, "pitch / yaw (deg)");
    let pid = std::fs::read_to_string(&pidfile).expect("pid").trim().to_string();
    let _ = Command::new("kill").args(["-TERM", &pid]).status().expect("kill");
    wait_for(&session, "CONSOLE-EXITED 143");
    let end = wait_for(&session, "STTY-DONE");
    assert!(!end.contains("pitch / yaw (deg)"), "the alternate screen must be gone:\n{end}");
    assert!(end.lines().any(|l| l.trim() == "echo"), "echo is back on (not -echo):\n{end}");
    tmux(&["kill-session", "-t", &session]);
    let _ = std::fs::remove_file(pidfile);
}

#[test]
fn paused_at_the_maximum_rate_the_charts_keep_their_data_back_to_the_start() {
    let session = format!("tvc-pause-{}", std::process::id());
    let bin = env!("CARGO_BIN_EXE_tvc");
    let cmd = format!("{bin}; echo CONSOLE-EXITED; sleep 30");
    let _ = Command::new("tmux")
        .args(["new-session", "-d", "-s", &session, "-x", "140", "-y", "45", &cmd])
        .status()
        .expect("tmux");
    wait_for(&session, "pitch / yaw (deg)");
    tmux(&["send-keys", "-t", &session, ":"]);
    tmux(&["send-keys", "-t", &session, "sine pitch 1 0.5", "Enter"]);
    tmux(&["send-keys", "-t", &session, "4"]);
    sleep(Duration::from_secs(3));
    tmux(&["send-keys", "-t", &session, "p"]);
    let first = wait_for(&session, "PAUSED");
    let charts =
        |s: &str| s.lines().skip(1).take(30).map(|l| l.chars().take(98).collect::<String>()).collect::<Vec<_>>();
    // Six seconds of the maximum rate later, the paused view is the same picture.
    sleep(Duration::from_secs(6));
    let later = screen(&session);
    assert_eq!(charts(&later), charts(&first), "the paused view never changes:\n{first}\n---\n{later}");
    // Home: the session's first seconds, still drawn (braille dots in the angle chart).
    tmux(&["send-keys", "-t", &session, "Home"]);
    let start = wait_for(&session, "cursor 0.000 s");
    let angle_rows: String = start.lines().skip(2).take(6).collect();
    assert!(angle_rows.chars().any(|c| ('\u{2801}'..='\u{28FF}').contains(&c)), "data at t = 0:\n{start}");
    tmux(&["send-keys", "-t", &session, "q"]);
    wait_for(&session, "CONSOLE-EXITED");
    tmux(&["kill-session", "-t", &session]);
}

#[test]
fn a_trainee_typing_the_asked_command_after_enter_at_a_persons_pace_passes() {
    // The rock step at real time: Enter on the briefing, a second to read the screen, then
    // `:step rock 0.3` and Enter at three keys a second (docs/assumptions.md, the human
    // allowance): in force about 6 s into the lesson, inside its 8 s.
    let (session, dir, _pidfile) = lesson_file_in_tmux("human", "lesson-pqm1-prime-rock-step.toml", None, "");
    wait_for(&session, "BRIEFING");
    tmux(&["send-keys", "-t", &session, "Enter"]);
    wait_for(&session, "lesson started");
    sleep(Duration::from_secs(1));
    for key in std::iter::once(":".to_string()).chain("step rock 0.3".chars().map(String::from)) {
        // tmux reads `;` and some words as its own: each key as a literal.
        tmux(&["send-keys", "-t", &session, "-l", &key]);
        sleep(Duration::from_millis(333));
    }
    tmux(&["send-keys", "-t", &session, "Enter"]);
    let end = wait_within(&session, "lesson PASSED", 15.0);
    assert!(end.contains("[PASS] command rock"), "{end}");
    tmux(&["kill-session", "-t", &session]);
    let _ = std::fs::remove_dir_all(dir);
}
