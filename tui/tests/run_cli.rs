//! `tvc run` as a user calls it: runs a shipped scenario, records the telemetry.md columns,
//! prints the summary with the speed line, and turns bad input into a clear error and exit 2.

use std::process::Command;
use std::time::{Duration, Instant};

fn tvc() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_tvc"));
    // The lessons these runs grade are recorded in a store of the tests' own.
    c.env("TVC_RECORDS", std::env::temp_dir().join(format!("tvc-run-cli-records-{}.sqlite", std::process::id())));
    c
}

fn root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The run folders `tvc serve` made under a record folder, oldest first.
fn run_folders(record_dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut runs: Vec<_> = std::fs::read_dir(record_dir)
        .map(|d| d.map(|e| e.expect("entry").path()).filter(|p| p.is_dir()).collect())
        .unwrap_or_default();
    runs.sort();
    runs
}

#[test]
fn run_prints_the_summary_and_writes_the_csv() {
    let csv = std::env::temp_dir().join(format!("tvc-run-{}.csv", std::process::id()));
    let out = tvc()
        .arg("run")
        .arg(root().join("assets/scenarios/open-loop-current-step.toml"))
        .arg("--csv")
        .arg(&csv)
        .args(["--duration", "0.5"])
        .output()
        .expect("run tvc");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    for key in ["peak rate:", "peak pressure difference:", "minimum supply pressure:", "final angles:", "speed:"] {
        assert!(stdout.contains(key), "missing `{key}` in:\n{stdout}");
    }
    let speed_line = stdout.lines().find(|l| l.starts_with("speed: ")).expect("speed line");
    assert!(speed_line.ends_with("× real time"), "{speed_line}");
    let factor: f64 =
        speed_line.trim_start_matches("speed: ").trim_end_matches("× real time").parse().expect("a number");
    assert!(factor > 0.0);
    // The GHU droops under a full-current step: the minimum supply pressure says so.
    let min_ps: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("minimum supply pressure: "))
        .and_then(|v| v.trim_end_matches(" psi").parse().ok())
        .expect("minimum supply");
    assert!(min_ps < 2000.0, "{min_ps}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header = lines.next().expect("header");
    assert!(
        header.starts_with(
            "t_s,pitch_cmd_deg,yaw_cmd_deg,pitch_deg,yaw_deg,tilt_cmd_deg,rock_cmd_deg,tilt_deg,rock_deg,"
        )
    );
    assert!(header.contains(",tilt_th_inlbf,rock_th_inlbf,"), "telemetry.md columns first, ours after: {header}");
    assert_eq!(lines.count(), 501, "0.5 s at 1 ms, both ends");
    let _ = std::fs::remove_file(csv);
}

#[test]
fn bad_scenario_is_an_error_with_file_line_and_field() {
    let bad = root().join("tests/invalid_scenarios/beyond-gimbal.toml");
    let out = tvc().arg("run").arg(&bad).output().expect("run tvc");
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("beyond-gimbal.toml:13: field `events[0].amplitude`"), "{stderr}");
}

#[test]
fn bad_overrides_are_refused() {
    let s = root().join("assets/scenarios/flight-pitch-step.toml");
    let out = tvc().arg("run").arg(&s).args(["--dt", "0.5"]).output().expect("run tvc");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--dt"));
    // The same rules as the file's: no endless runs, no empty ones, no step that silently
    // changes the logging interval, none beyond what the accuracy study supports.
    for (args, says) in [
        (["--duration", "1e12"], "--duration: 1e12 s is outside"),
        (["--duration", "1e-300"], "--duration: 1e-300 s is outside [2e-4 s (one step)"),
        (["--dt", "3e-5"], "is not a whole number of steps of 3e-5 s"),
        (["--dt", "2e-3"], "--dt: 0.002 s is outside [1e-7, 2e-4] s: the accuracy study supports"),
        // The proportional smoke-test loop with the held current: 50 µs (docs/accuracy.md).
        (["--scheme", "rk4"], "--dt: 2e-4 s is outside [1e-7, 5e-5] s"),
        (["--scheme", "euler"], "--scheme euler: one of rk4, rk4-foh, heun, heun-foh"),
    ] {
        let out = tvc().arg("run").arg(&s).args(args).output().expect("run tvc");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: expected `{says}` in {err}");
    }
}

#[test]
fn the_default_scheme_runs_at_200_us_and_the_thesis_engine_stays_selectable() {
    let s = root().join("assets/scenarios/flight-pitch-step.toml");
    for (args, says) in [
        (&[][..], "in 10000 steps of 200 µs (rk4-foh)"),
        (&["--scheme", "rk4", "--dt", "5e-5"][..], "in 40000 steps of 50 µs (rk4)"),
    ] {
        let out = tvc().arg("run").arg(&s).args(args).output().expect("run tvc");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(stdout.contains(says), "{args:?}: {stdout}");
    }
    // Beyond what the study supports for the scheme: refused, naming the option.
    let out = tvc().arg("run").arg(&s).args(["--scheme", "rk4-foh", "--dt", "4e-4"]).output().expect("run tvc");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--dt: 4e-4 s is outside [1e-7, 2e-4] s"));
}

#[test]
fn a_run_that_cannot_be_trusted_exits_non_zero_and_says_why() {
    // A disk that is full from the start: refused before the run.
    let s = root().join("assets/scenarios/open-loop-sine.toml");
    let out = tvc().arg("run").arg(&s).args(["--csv", "/dev/full"]).output().expect("run tvc");
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    // One that fills up during the run (a 64 KiB file-size limit): the run goes on, says the
    // recording failed, exits 1, and the CSV ends on a complete row.
    let dir = std::env::temp_dir().join(format!("tvc-full-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("cut.csv");
    let script = format!(
        "trap '' XFSZ; ulimit -f 128; exec {} run {} --csv {}",
        env!("CARGO_BIN_EXE_tvc"),
        s.display(),
        csv.display()
    );
    let out = std::process::Command::new("sh").args(["-c", &script]).output().expect("sh");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert!(stderr.contains("recording failed") && stderr.contains("not trustworthy"), "{stderr}");
    assert!(stdout.contains("alarms that rose") && stdout.contains("recording failed"), "{stdout}");
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert!(text.len() <= 128 * 512 && text.ends_with('\n'), "cut at the limit, on a row's end");
    let columns = text.lines().next().map_or(0, |h| h.split(',').count());
    assert!(text.lines().all(|l| l.split(',').count() == columns), "every row complete");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn paced_run_keeps_to_the_wall_clock() {
    // Half a second at 1× takes about half a second, with no overrun on an idle machine.
    let s = root().join("assets/scenarios/open-loop-sine.toml");
    let start = std::time::Instant::now();
    let out = tvc().arg("run").arg(&s).args(["--duration", "0.5", "--rate", "1"]).output().expect("run tvc");
    let wall = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("pacing: "), "{stdout}");
    assert!((0.45..3.0).contains(&wall), "0.5 s at 1× took {wall} s");
    let speed: f64 = stdout
        .lines()
        .find_map(|l| l.strip_prefix("speed: "))
        .and_then(|v| v.trim_end_matches("× real time").parse().ok())
        .expect("speed");
    assert!(speed < 1.2, "paced at 1×, reported {speed}×");
    // Pacing changes when steps run, never what they compute.
    let fast = tvc().arg("run").arg(&s).args(["--duration", "0.5"]).output().expect("run tvc");
    let finals = |o: &str| o.lines().find(|l| l.starts_with("final angles")).map(str::to_string);
    assert_eq!(finals(&stdout), finals(&String::from_utf8_lossy(&fast.stdout)));
}

#[test]
fn replay_says_identical_or_names_the_first_difference() {
    let dir = std::env::temp_dir().join(format!("tvc-replay-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("run.csv");
    let scenario = root().join("assets/scenarios/pump-failure.toml");
    let out = tvc().arg("run").arg(&scenario).arg("--csv").arg(&csv).output().expect("run");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The recording covers the scenario's 2 s; replaying it reproduces every row, the final
    // sample included.
    let out = tvc().arg("replay").arg(&scenario).arg("--against").arg(&csv).output().expect("replay");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("practice: unsigned\nidentical: 2001 rows"),
        "{stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );

    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut fields: Vec<String> = lines[300].split(',').map(str::to_string).collect();
    fields[21] = "12345".into();
    lines[300] = fields.join(",");
    std::fs::write(&csv, lines.join("\n") + "\n").expect("write");
    let out = tvc().arg("replay").arg(&scenario).arg("--against").arg(&csv).output().expect("replay");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("row 300 (line 301") && stdout.contains("column tilt_dp_psi: recorded 12345"), "{stdout}");
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn run_all_prints_a_table_of_every_scenario_and_fails_on_a_broken_one() {
    let out = tvc().arg("run").arg("--all").arg(root().join("assets/scenarios")).output().expect("run --all");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let shipped = std::fs::read_dir(root().join("assets/scenarios")).expect("dir").count();
    let rows = stdout.lines().filter(|l| l.starts_with("| ") && l.ends_with("| as expected |")).count();
    assert_eq!(rows, shipped, "{stdout}");
    assert!(stdout.contains(&format!("{shipped} scenarios,")), "{stdout}");
    // Every lesson passes with its model answer and fails without it.
    let lessons = std::fs::read_dir(root().join("assets/scenarios"))
        .expect("dir")
        .filter(|e| e.as_ref().is_ok_and(|e| e.file_name().to_string_lossy().starts_with("lesson-")))
        .count();
    assert!(lessons >= 8);
    assert_eq!(
        stdout.lines().filter(|l| l.contains(" | pass | fail | ") && l.contains(" runs ok |")).count(),
        lessons,
        "{stdout}"
    );
    // A lesson whose answer comes too late is not as expected: the batch says so and fails.
    let dir = std::env::temp_dir().join(format!("tvc-batch-late-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let text = std::fs::read_to_string(root().join("assets/scenarios/lesson-both-pumps-fail.toml")).expect("lesson");
    std::fs::write(dir.join("late.toml"), text.replace("within = 8.0", "within = 0.1")).expect("write");
    let out = tvc().arg("run").arg("--all").arg(&dir).output().expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("| fail | fail |") && stdout.contains("NOT AS EXPECTED"), "{stdout}");
    assert!(
        stdout.contains("supply_low rises: supply to ghu within 0.1 s of each rising: occurrence 1 at")
            && stdout.contains("no response within 0.1 s"),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&dir);
    // A folder with a broken file: the table says which, and the exit status is 1.
    let out = tvc()
        .arg("run")
        .arg("--all")
        .arg(root().join("tests/invalid_scenarios"))
        .args(["--jobs", "2"])
        .output()
        .expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("| unknown-channel |") && stdout.contains("FAILED to load"), "{stdout}");
}

#[test]
fn the_console_without_a_terminal_says_it_needs_one() {
    let out = tvc().stdin(std::process::Stdio::null()).output().expect("run tvc");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("needs a terminal") && stderr.contains("tvc run"), "{stderr}");
}

#[test]
fn a_recording_killed_at_a_random_time_parses_to_its_last_complete_row() {
    let dir = std::env::temp_dir().join(format!("tvc-kill-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let s = root().join("assets/scenarios/lesson-pqm1-tilt-sine-half-hz.toml");
    // A time between 150 and 650 ms, different on every run (the clock's nanoseconds).
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.subsec_nanos());
    let after = std::time::Duration::from_millis(150 + u64::from(nanos % 500));
    for round in 0..3 {
        let csv = dir.join(format!("killed-{round}.csv"));
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_tvc"))
            .arg("run")
            .arg(&s)
            .args(["--rate", "1"])
            .arg("--csv")
            .arg(&csv)
            .stdout(std::process::Stdio::null())
            .spawn()
            .expect("spawn");
        std::thread::sleep(after + std::time::Duration::from_millis(97 * round));
        child.kill().expect("SIGKILL");
        let _ = child.wait();
        let text = std::fs::read_to_string(&csv).expect("csv");
        let complete: Vec<&str> = text.split_inclusive('\n').filter(|l| l.ends_with('\n')).collect();
        assert!(complete.len() > 10, "rows were on disk before the kill ({} after {after:?})", complete.len());
        let columns = complete[0].trim_end().split(',').count();
        assert_eq!(columns, 33);
        for (i, line) in complete.iter().enumerate().skip(1) {
            let values: Vec<f64> =
                line.trim_end().split(',').map(|v| v.parse().unwrap_or_else(|_| panic!("row {i}: {line}"))).collect();
            assert_eq!(values.len(), columns, "row {i} is complete");
        }
        // Rows are written whole: a kill leaves nothing, or at most an unterminated tail.
        assert!(text.len() - complete.iter().map(|l| l.len()).sum::<usize>() < 400);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn dispersion_prints_distributions_writes_plots_and_repeats_with_its_seed() {
    let dir = std::env::temp_dir().join(format!("tvc-dispersion-{}", std::process::id()));
    let run = || {
        let out = tvc()
            .args(["analyze", "--dispersion", "3", "--seed", "5", "--controller", "flcu", "--plots"])
            .arg(&dir)
            .output()
            .expect("run");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).expect("utf-8");
        // Everything but the timing line is a function of the seed.
        text.lines().filter(|l| !l.contains(" s on ")).collect::<Vec<_>>().join("\n")
    };
    let first = run();
    assert!(first.contains("# Dispersion: flight (3 samples, seed 5)"), "{first}");
    assert!(first.contains("| FLCU outer position loop: PM (deg) | 47.24 |"), "{first}");
    assert!(first.contains("| overshoot |"), "{first}");
    for f in ["bode-envelope.svg", "histogram-bandwidth.svg", "histogram-flcu-flcu-outer-position-loop-gm-db.svg"] {
        assert!(dir.join(f).is_file(), "{f} not written");
    }
    assert_eq!(first, run(), "the same seed must print the same report");
    let bad = tvc().args(["analyze", "--dispersion", "2", "--ranges", "/nonexistent.toml"]).output().expect("run");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent.toml"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_headless_run_stopped_by_a_signal_hands_over_every_row_and_says_so() {
    let dir = std::env::temp_dir().join(format!("tvc-sigterm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("stopped.csv");
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_tvc"))
        .arg("run")
        .arg(root().join("assets/scenarios/flight-pitch-step.toml"))
        .args(["--duration", "3600", "--csv"])
        .arg(&csv)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    std::thread::sleep(std::time::Duration::from_millis(400));
    let status = std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("wait");
    assert_eq!(out.status.code(), Some(128 + 15), "exit status 128 + SIGTERM");
    let err = String::from_utf8_lossy(&out.stderr);
    let rows: usize = err
        .split("recording closed (")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no closing line: {err}"));
    let text = std::fs::read_to_string(&csv).expect("csv");
    assert!(text.ends_with('\n'), "the file ends on a whole row");
    assert_eq!(text.lines().count(), rows + 1, "every row the run made is in the file (and the header)");
    assert!(rows > 100, "{rows} rows");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_on_a_lesson_prints_the_grade_and_fails_on_a_fail() {
    let lesson = root().join("assets/scenarios/lesson-both-pumps-fail.toml");
    let out = tvc().arg("run").arg(&lesson).output().expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "the model answer passes: {stdout}");
    assert!(stdout.contains("lesson: Both pumps fail: PASSED"), "{stdout}");
    assert!(stdout.contains("[PASS] supply_low rises: supply to ghu within 8 s of each rising:"), "{stdout}");
    // Without the model answer's switch to the GHU the lesson fails, and so does the run.
    let dir = std::env::temp_dir().join(format!("tvc-run-lesson-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let text = std::fs::read_to_string(&lesson).expect("lesson");
    let cut = text.find("[[events]]\nwhen = { alarm = \"supply_low\" }").expect("the answer's switch");
    std::fs::write(dir.join("no-switch.toml"), &text[..cut]).expect("write");
    let out = tvc().arg("run").arg(dir.join("no-switch.toml")).output().expect("run");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("lesson: Both pumps fail: FAILED") && stdout.contains("[FAIL] supply_low"), "{stdout}");
    assert!(String::from_utf8_lossy(&out.stderr).contains("the lesson failed"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn replay_grades_a_saved_lesson_run_again() {
    // A lesson file with its operator events is what a saved trainee's run looks like.
    let lesson = root().join("assets/scenarios/lesson-torque-motors-lost.toml");
    let out = tvc().arg("replay").arg(&lesson).output().expect("replay");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("lesson: Torque motors lost during a sine: PASSED"), "{stdout}");
    assert!(stdout.contains("acknowledged 2 of 2 in time"), "{stdout}");
    // Not a lesson: only a comparison with a recording makes sense.
    let out = tvc().arg("replay").arg(root().join("assets/scenarios/flight-pitch-step.toml")).output().expect("replay");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not a lesson run"));
}

#[test]
fn run_all_says_which_debrief_was_not_written_and_fails() {
    let dir = std::env::temp_dir().join(format!("tvc-batch-debrief-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let lessons = dir.join("lessons");
    std::fs::create_dir_all(&lessons).expect("dir");
    std::fs::copy(root().join("assets/scenarios/lesson-both-pumps-fail.toml"), lessons.join("pumps.toml"))
        .expect("copy");
    let run = |debrief: &std::path::Path, jobs: &str| {
        let mut cmd = tvc();
        cmd.arg("run").arg("--all").arg(&lessons).arg("--debrief").arg(debrief).args(["--jobs", jobs]);
        let out = cmd.output().expect("run");
        (
            out.status.code(),
            String::from_utf8_lossy(&out.stdout).into_owned(),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    };
    // A debrief folder that is a file, or under /proc: said at once, with the path.
    let file = dir.join("a-file");
    std::fs::write(&file, "x").expect("write");
    for d in [file.clone(), std::path::PathBuf::from("/proc/tvc-debriefs")] {
        let (code, _, stderr) = run(&d, "1");
        assert_eq!(code, Some(2), "{stderr}");
        assert!(stderr.contains(&d.display().to_string()), "{stderr}");
    }
    // A debrief that cannot be written (a folder stands where the page goes): named, exit 1,
    // and nothing half-written left behind.
    let out = dir.join("out");
    std::fs::create_dir_all(out.join("pumps-debrief.md")).expect("dir");
    let (code, stdout, stderr) = run(&out, "8");
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stderr.contains("debrief not written") && stderr.contains("pumps-debrief.md"), "{stderr}");
    // What ran is what is reported: one file, one thread, whatever --jobs asked.
    assert!(stdout.contains("on 1 thread "), "{stdout}");
    let left: Vec<String> =
        std::fs::read_dir(&out).expect("out").filter_map(|e| e.ok()?.file_name().into_string().ok()).collect();
    assert!(!left.iter().any(|n| n.contains("partial")), "{left:?}");
    // --jobs 0 and --jobs 100000 are refused.
    for jobs in ["0", "100000"] {
        let (code, _, stderr) = run(&out, jobs);
        assert_eq!(code, Some(2), "--jobs {jobs}: {stderr}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn replay_tells_an_official_run_from_an_edited_one_and_from_practice() {
    // A station's run, signed at shutdown with the key it makes beside its data.
    let dir = std::env::temp_dir().join(format!("tvc-signed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let lesson = root().join("assets/scenarios/lesson-pump-failure-at-40s.toml");
    let out = tvc()
        .args(["serve", "--trainee", "ada", "--listen", "127.0.0.1:0", "--quit-after", "0.5", "--record-dir"])
        .arg(&dir)
        .arg(&lesson)
        .output()
        .expect("serve");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("saved runs are signed by station key") && stdout.contains("ada: signed"), "{stdout}");
    let run = run_folders(&dir).pop().expect("the run's folder");
    let saved = run.join("ada/ada-session.toml");
    let replay = |path: &std::path::Path| tvc().arg("replay").arg(path).output().expect("replay");
    let official = replay(&saved);
    let text = String::from_utf8_lossy(&official.stdout);
    assert!(text.contains("official, unchanged (signed by station key "), "{text}");
    // Three actions added by hand to the saved run: edited, not a grade, a non-zero status.
    let original = std::fs::read_to_string(&saved).expect("saved");
    let ack = "{ t = 0.0, by = \"operator\", action = \"acknowledge\" }";
    let edited_text = if original.contains("events = []") {
        original.replacen("events = []", &format!("events = [{ack}, {ack}, {ack}]"), 1)
    } else {
        let event = "\n[[events]]\nt = 0.0\nby = \"operator\"\naction = \"acknowledge\"\n";
        format!("{original}{}", event.repeat(3))
    };
    assert!(tvc_core::Scenario::from_toml_str(&saved, &edited_text).is_ok(), "the edited run loads:\n{edited_text}");
    std::fs::write(&saved, &edited_text).expect("edit");
    let edited = replay(&saved);
    let text = String::from_utf8_lossy(&edited.stdout);
    assert!(
        text.contains("edited: not an official grade (ada-session.toml differs from what the station signed)"),
        "{text}"
    );
    assert_eq!(edited.status.code(), Some(3), "{text}");
    // Its recording changed instead: edited too.
    std::fs::write(&saved, &original).expect("restore");
    let csv = run.join("ada/tvc-recording-001.csv");
    let mut rows = std::fs::read_to_string(&csv).expect("csv");
    rows.push_str("0.001\n");
    std::fs::write(&csv, rows).expect("edit csv");
    let text = String::from_utf8_lossy(&replay(&saved).stdout).into_owned();
    assert!(text.contains("tvc-recording-001.csv differs"), "{text}");
    // A run saved on a trainee's own console is practice.
    let practice = dir.join("practice.toml");
    std::fs::write(&practice, &original).expect("copy");
    let text = String::from_utf8_lossy(&replay(&practice).stdout).into_owned();
    assert!(text.contains("practice: unsigned"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn two_station_runs_on_one_record_folder_keep_each_others_files() {
    let dir = std::env::temp_dir().join(format!("tvc-two-runs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for _ in 0..2 {
        let out = tvc()
            .args(["serve", "--trainee", "ada", "--listen", "127.0.0.1:0", "--quit-after", "0.3", "--record-dir"])
            .arg(&dir)
            .output()
            .expect("serve");
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success() && stdout.contains("this run's files: "), "{stdout}");
    }
    let runs = run_folders(&dir);
    assert_eq!(runs.len(), 2, "a folder per run: {runs:?}");
    for run in &runs {
        for file in ["ada/ada-session.toml", "ada/ada-session.sig.toml", "ada/tvc-recording-001.csv"] {
            assert!(run.join(file).is_file(), "{}", run.join(file).display());
        }
    }
    // The second run's files are its own: the first's replay as official still.
    let first = tvc().arg("replay").arg(runs[0].join("ada/ada-session.toml")).output().expect("replay");
    assert!(String::from_utf8_lossy(&first.stdout).contains("official, unchanged"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// `tvc serve` under a shell that first runs `pre` (a file-size limit, say), for `seconds`.
fn serve_under(pre: &str, dir: &std::path::Path, seconds: &str) -> std::process::Output {
    let script = format!(
        "{pre}; exec \"$0\" serve --trainee ada --listen 127.0.0.1:0 --quit-after {seconds} --record-dir \"$1\""
    );
    Command::new("sh")
        .args(["-c", &script, env!("CARGO_BIN_EXE_tvc")])
        .arg(dir)
        .env("TVC_RECORDS", dir.with_extension("records.sqlite"))
        .output()
        .expect("sh")
}

#[test]
fn a_recording_cut_by_a_full_disk_is_said_at_once_in_the_status_and_by_the_replay() {
    // The file-size limit stands in for a full disk: writes past 512 kB fail (EFBIG, the
    // signal that would kill the process ignored, as a full disk sends none). The CSV grows
    // some 300 kB a simulated second, so it fails within two.
    let dir = std::env::temp_dir().join(format!("tvc-full-disk-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = serve_under("trap '' XFSZ; ulimit -f 1000", &dir, "3");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(4), "{stdout}{stderr}");
    assert!(stderr.contains("ada: recording stopped: recording "), "{stderr}");
    assert!(stderr.contains("of this run's writes failed"), "{stderr}");
    // The events log and the saved session were written all the same (small files), and the
    // replay tells the recording is unfinished: its rows agree, it is not the whole run.
    let run = run_folders(&dir).pop().expect("the run's folder");
    let csv = run.join("ada/tvc-recording-001.csv");
    assert_eq!(tvc_core::log::recording_complete(&csv), Some(false));
    let replay =
        tvc().arg("replay").arg(run.join("ada/ada-session.toml")).arg("--against").arg(&csv).output().expect("replay");
    let text = String::from_utf8_lossy(&replay.stdout);
    assert!(text.contains("unfinished: the recording's "), "{text}{}", String::from_utf8_lossy(&replay.stderr));
    assert_eq!(replay.status.code(), Some(1), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_station_killed_outright_leaves_its_log_and_its_session_to_replay() {
    let dir = std::env::temp_dir().join(format!("tvc-killed-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut child = tvc()
        .args(["serve", "--trainee", "ada", "--listen", "127.0.0.1:0", "--quit-after", "30", "--record-dir"])
        .arg(&dir)
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("serve");
    std::thread::sleep(std::time::Duration::from_millis(2500));
    child.kill().expect("SIGKILL");
    let _ = child.wait();
    let run = run_folders(&dir).pop().expect("the run's folder");
    let (saved, csv) = (run.join("ada/ada-session.toml"), run.join("ada/tvc-recording-001.csv"));
    let kept = tvc_core::Scenario::load(&saved).expect("the checkpoint of the last second loads");
    assert!(kept.duration > 0.5, "{}", kept.duration);
    let log = std::fs::read_to_string(tvc_core::log::events_path(&csv)).expect("the events log");
    assert!(log.contains("recording to"), "{log}");
    assert_eq!(tvc_core::log::recording_complete(&csv), Some(false));
    let c = tvc_core::replay::compare(&kept, &csv).expect("compares");
    assert!(matches!(c, tvc_core::replay::Comparison::Unfinished { .. }), "{c}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// CPU seconds a process has used (user and system), from `/proc/PID/stat`.
fn cpu_seconds(pid: u32) -> f64 {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).expect("stat");
    let fields: Vec<&str> = stat.rsplit_once(") ").expect("fields").1.split(' ').collect();
    let ticks: f64 = fields[11].parse::<f64>().expect("utime") + fields[12].parse::<f64>().expect("stime");
    ticks / 100.0
}

#[test]
fn a_station_out_of_file_descriptors_backs_off_and_still_lets_a_console_in() {
    // 64 descriptors and 150 sockets opened at it, all on 127.0.0.1: the server's slots stay
    // under what its limit leaves, the oldest unheard sockets make room, and a failing
    // accept waits instead of spinning.
    let dir = std::env::temp_dir().join(format!("tvc-emfile-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let tokens = dir.join("tokens.toml");
    std::fs::write(&tokens, "instructor = \"i-secret-000000000001\"\nobserver = \"o-secret-000000000001\"\n[trainees]\nada = \"a-secret-000000000001\"\n").expect("tokens");
    let port = std::net::TcpListener::bind("127.0.0.1:0").expect("a free port").local_addr().expect("addr").port();
    let script = format!(
        "ulimit -n 64; exec \"$0\" serve --trainee ada --tokens \"$1\" --listen 127.0.0.1:{port} --quit-after 20 --record-dir \"$2\""
    );
    let mut server = Command::new("sh")
        .args(["-c", &script, env!("CARGO_BIN_EXE_tvc")])
        .arg(&tokens)
        .arg(dir.join("served"))
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("serve");
    let addr = format!("127.0.0.1:{port}");
    let end = Instant::now() + Duration::from_secs(10);
    while std::net::TcpStream::connect(&addr).is_err() {
        assert!(Instant::now() < end, "the server never listened");
        std::thread::sleep(Duration::from_millis(50));
    }
    let crowd: Vec<std::net::TcpStream> = (0..150).filter_map(|_| std::net::TcpStream::connect(&addr).ok()).collect();
    std::thread::sleep(Duration::from_millis(300));
    let before = cpu_seconds(server.id());
    std::thread::sleep(Duration::from_secs(2));
    let spent = cpu_seconds(server.id()) - before;
    let t0 = Instant::now();
    let console = tvc_net::Remote::connect(&addr, "a-secret-000000000001");
    let attach = t0.elapsed();
    let _ = server.kill();
    let _ = server.wait();
    drop(crowd);
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("out of descriptors: {spent:.3} s of CPU in 2 s with 150 sockets held; a console attached in {attach:?}");
    assert!(spent < 0.4, "{spent} s of CPU in 2 s with {} sockets held", 150);
    assert!(console.is_ok(), "{:?}", console.err());
    assert!(attach < Duration::from_secs(3), "{attach:?} to attach");
}

#[test]
fn an_override_is_checked_as_the_file_is_naming_file_field_and_limit() {
    let scenario = root().join("assets/scenarios/flight-sine-5hz.toml");
    let err = |set: &str| {
        let out = tvc().arg("run").arg(&scenario).args(["--set", set]).output().expect("run");
        assert_eq!(out.status.code(), Some(2), "{set}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let e = err("events[2].amplitude=99");
    assert!(
        e.contains("flight-sine-5hz.toml: field `events[2].amplitude`") && e.contains("gimbal limit of 7.11"),
        "{e}"
    );
    let e = err("params.supply.hpu.flow=-5");
    assert!(
        e.contains("<embedded flight>: field `supply.hpu.flow`: -5 is outside the sane range [0.1, 100000]"),
        "{e}"
    );
    let e = err("events[7].t=1");
    assert!(e.contains("has 3 entries (0 to 2), no [7]"), "{e}");
    let e = err("duration=1e9");
    assert!(e.contains("field `duration`"), "{e}");
    let e = err("params.supply.hpu.flo=200");
    assert!(e.contains("unknown field `flo`"), "{e}");
}

#[test]
fn a_sweeps_table_is_the_runs_made_one_by_one_whatever_the_threads() {
    // The HPU's flow limit in a 5 Hz sine, healthy and with pump A failed: the engineer's
    // question in one command. Its figures are those of each run made alone.
    let scenario = root().join("assets/scenarios/flight-sine-5hz.toml");
    let sweep = |jobs: &str| {
        let out = tvc()
            .arg("sweep")
            .arg(&scenario)
            .args(["--set", "events[2].amplitude=0.4..0.6/3", "--set", "events[1].failed=false,true"])
            .args(["--format", "json", "--jobs", jobs])
            .output()
            .expect("sweep");
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("json")
    };
    let (one, two) = (sweep("1"), sweep("2"));
    assert_eq!(one, two, "the same table on one thread and two");
    let cases = one.as_array().expect("cases");
    assert_eq!(cases.len(), 6);
    for case in cases {
        let set: Vec<String> = case["set"]
            .as_array()
            .expect("set")
            .iter()
            .map(|p| format!("{}={}", p[0].as_str().expect("path"), p[1].as_str().expect("value")))
            .collect();
        let mut run = tvc();
        run.arg("run").arg(&scenario).args(["--metrics", "0..1.5", "--format", "json"]);
        for s in &set {
            run.args(["--set", s]);
        }
        let alone: serde_json::Value =
            serde_json::from_slice(&run.output().expect("run").stdout).expect("the run's json");
        let figures = &case["outcome"]["Ok"];
        for k in 0..2 {
            for f in ["peak_error_deg", "rms_error_deg", "min_supply_psi", "peak_current_ma"] {
                assert_eq!(figures["axes"][k][f], alone["metrics"]["axes"][k][f], "{set:?} {f}");
            }
        }
    }
    // With pump A failed, HPU B meets its limit between 0.4° and 0.5° (the healthy pair does
    // not): the table says where.
    let on_limit = |i: usize| cases[i]["outcome"]["Ok"]["on_flow_limit_s"].as_f64().expect("figure");
    assert_eq!((on_limit(0), on_limit(1)), (0.0, 0.0), "0.4°: neither");
    assert!(on_limit(3) > 0.1 && on_limit(2) == 0.0, "0.5°: only with pump A failed");
}

#[test]
fn a_sweep_writes_its_table_and_plot_and_names_a_wrong_figure() {
    let dir = std::env::temp_dir().join(format!("tvc-sweep-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let scenario = root().join("assets/scenarios/flight-sine-5hz.toml");
    let out = tvc()
        .arg("sweep")
        .arg(&scenario)
        .args(["--set", "events[2].amplitude=0.2..0.8/4", "--format", "csv", "--out"])
        .arg(dir.join("t.csv"))
        .arg("--plot")
        .arg(dir.join("p.png"))
        .args(["--figure", "tilt lowest supply (psi)"])
        .output()
        .expect("sweep");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("t.csv")).expect("table");
    assert_eq!(csv.lines().count(), 5, "{csv}");
    assert!(csv.starts_with("events[2].amplitude,tilt peak error (deg)"), "{csv}");
    assert!(std::fs::read(dir.join("p.png")).expect("png").starts_with(b"\x89PNG"));
    let out = tvc()
        .arg("sweep")
        .arg(&scenario)
        .args(["--set", "events[2].amplitude=0.2,0.4", "--plot"])
        .arg(dir.join("q.png"))
        .args(["--figure", "pressure"])
        .output()
        .expect("sweep");
    let e = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        e.contains("--figure \"pressure\": not a column; the columns are: events[2].amplitude, tilt peak error"),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_campaign_writes_its_worksheet_and_heatmap_and_shards_merge_to_the_same_bytes() {
    let dir = std::env::temp_dir().join(format!("tvc-campaign-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scenario = root().join("assets/scenarios/flight-sine-5hz.toml");
    let campaign = |extra: &[&str], out: &std::path::Path| {
        let o = tvc()
            .arg("campaign")
            .arg(&scenario)
            .args(["--faults", "tm rock 2,tm rock 1,pump a fail", "--times", "0.2..1.0/3", "--out"])
            .arg(out)
            .args(extra)
            .output()
            .expect("campaign");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    campaign(&[], &dir.join("whole"));
    let csv = std::fs::read_to_string(dir.join("whole/fmea.csv")).expect("worksheet");
    assert_eq!(csv.lines().count(), 1 + 9, "{csv}");
    assert!(csv.starts_with("case,controller,failure mode,when (s),local effect,system effect,detection"), "{csv}");
    let md = std::fs::read_to_string(dir.join("whole/fmea.md")).expect("markdown");
    assert!(md.contains("| tm rock 1 | 0.6 |"), "{md}");
    assert!(std::fs::read(dir.join("whole/heatmap.png")).expect("heatmap").starts_with(b"\x89PNG"));
    for k in 1..=2 {
        campaign(&["--shard", &format!("{k}/2"), "--jobs", "1"], &dir.join(format!("shard{k}")));
    }
    let merged = tvc()
        .args(["campaign", "merge"])
        .arg(dir.join("shard2/fmea.csv"))
        .arg(dir.join("shard1/fmea.csv"))
        .arg("--out")
        .arg(dir.join("merged"))
        .output()
        .expect("merge");
    assert!(merged.status.success(), "{}", String::from_utf8_lossy(&merged.stderr));
    assert_eq!(std::fs::read(dir.join("merged/fmea.csv")).expect("merged"), csv.as_bytes(), "the same bytes");
    assert_eq!(std::fs::read_to_string(dir.join("merged/fmea.md")).expect("merged"), md);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The training records through the programs (a module of this test binary: one link of the
/// whole workspace, not one more).
#[path = "cli/records.rs"]
mod records;
