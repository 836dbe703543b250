//! The workbench on the command line: `tvc run --metrics` (text and JSON) and `tvc compare`
//! of two recordings, with its overlay picture, as an engineer's script calls them.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn tvc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tvc"))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("tvc-workbench-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    dir
}

/// A 1 Hz, 1° tilt sine on the PQM-1' stand, the tilt servovalve left with `working` torque
/// motors at 3 s.
fn sine_with_lost_motors(dir: &Path, controller: &str, working: u8) -> PathBuf {
    let path = dir.join(format!("{controller}-tm{working}.toml"));
    let text = format!(
        "name = \"1 Hz sine, {controller}, {working} tilt torque motors\"\nparams = \"pqm1-prime\"\ncontroller = \
         \"{controller}\"\nduration = 8.0\n\n[[events]]\nt = 0.0\naction = \"command\"\nchannel = \"tilt\"\nshape = \
         \"sine\"\namplitude = 1.0\nfrequency = 1.0\n\n[[events]]\nt = 3.0\naction = \"torque_motors\"\naxis = \
         \"tilt\"\nworking = {working}\n"
    );
    std::fs::write(&path, text).expect("scenario");
    path
}

#[test]
fn run_metrics_prints_a_window_per_axis_and_json_for_scripts() {
    let dir = temp_dir("metrics");
    let s = sine_with_lost_motors(&dir, "flcu", 1);
    let o = tvc().arg("run").arg(&s).args(["--metrics", "4..8"]).output().expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = stdout(&o);
    assert!(text.contains("metrics over 4..8 s, 4001 rows"), "{text}");
    assert!(
        text.contains("| peak position error (deg) |") && text.contains("| time at the spool stops (s) |"),
        "{text}"
    );
    let o = tvc().arg("run").arg(&s).args(["--metrics", "4..8", "--format", "json"]).output().expect("run");
    assert!(o.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).expect("standard output is one JSON object");
    let tilt = &doc["metrics"]["axes"][0];
    assert_eq!(tilt["axis"], "tilt");
    let peak = tilt["peak_error_deg"].as_f64().expect("peak");
    let rms = tilt["rms_error_deg"].as_f64().expect("rms");
    // A sine error's RMS is its peak over √2 (within the ripple of the loop's harmonics).
    assert!((rms * 2f64.sqrt() / peak - 1.0).abs() < 0.05, "peak {peak}, rms {rms}");
    assert_eq!(doc["metrics"]["axes"][1]["peak_error_deg"].as_f64(), Some(0.0), "rock still");
    // A window outside the run is refused with its span.
    let o = tvc().arg("run").arg(&s).args(["--metrics", "9..12"]).output().expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("runs from 0 to 8 s"));
    // One that ends past the run is refused too, not measured over less than it says.
    let o = tvc().arg("run").arg(&s).args(["--metrics", "4..9"]).output().expect("run");
    assert_eq!(o.status.code(), Some(2));
    let says = String::from_utf8_lossy(&o.stderr);
    assert!(
        says.contains("--metrics 4..9 s: the scenario runs from 0 to 8 s; ask for a window within it (as 4..8)"),
        "{says}"
    );
    let o = tvc().arg("run").arg(&s).args(["--metrics", "5..4"]).output().expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("end after it starts"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn compare_puts_two_runs_side_by_side_and_overlays_them() {
    let dir = temp_dir("compare");
    let mut csvs = Vec::new();
    for working in [3, 1] {
        let s = sine_with_lost_motors(&dir, "flcu", working);
        let csv = dir.join(format!("tm{working}.csv"));
        let o = tvc().arg("run").arg(&s).arg("--csv").arg(&csv).output().expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        csvs.push(csv);
    }
    let plot = dir.join("overlay.png");
    let o = tvc()
        .arg("compare")
        .args(&csvs)
        .args(["--metrics", "4..8", "--signals", "tilt_deg,tilt_error_deg", "--plot"])
        .arg(&plot)
        .output()
        .expect("compare");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = stdout(&o);
    assert!(report.contains("| tilt_error_deg (deg) |") && report.contains("tilt B − A"), "{report}");
    // Before the loss at 3 s the runs are the same engine on the same inputs.
    let o = tvc().arg("compare").args(&csvs).args(["--json", "--signals", "tilt_deg"]).output().expect("compare");
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    let at = doc["differences"][0]["at"].as_f64().expect("at");
    assert!(at > 3.0, "the largest difference follows the loss: {at} s");
    let picture = std::fs::read(&plot).expect("the overlay");
    assert!(picture.starts_with(b"\x89PNG"));
    // A comparison with itself differs nowhere; an unknown signal is named.
    let o = tvc().arg("compare").arg(&csvs[0]).arg(&csvs[0]).args(["--json"]).output().expect("compare");
    let doc: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert!(doc["differences"].as_array().expect("list").iter().all(|d| d["max_abs"] == 0.0));
    let o = tvc().arg("compare").args(&csvs).args(["--signals", "tilt_flux"]).output().expect("compare");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no signal `tilt_flux`"));
    // A damaged recording is refused with its file, line and field.
    let text = std::fs::read_to_string(&csvs[1]).expect("csv");
    let bad = dir.join("bad.csv");
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    lines[3] = lines[3].replacen(',', ",x", 1);
    std::fs::write(&bad, lines.join("\n")).expect("bad");
    let o = tvc().arg("compare").arg(&csvs[0]).arg(&bad).output().expect("compare");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.csv:4: field `pitch_cmd_deg`"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_mcap_recording_exports_to_the_csv_recording_byte_for_byte() {
    let dir = temp_dir("mcap");
    let s = sine_with_lost_motors(&dir, "flcu", 2);
    let (mcap, csv, back) = (dir.join("run.mcap"), dir.join("run.csv"), dir.join("back.csv"));
    let o = tvc().arg("run").arg(&s).arg("--record").arg(&mcap).output().expect("run");
    assert!(o.status.success() && stdout(&o).contains("recorded: 8001 rows"), "{}", stdout(&o));
    assert!(tvc().arg("run").arg(&s).arg("--csv").arg(&csv).output().expect("run").status.success());
    let o = tvc().arg("export").arg(&mcap).arg("--csv").arg(&back).output().expect("export");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&back).expect("back") == std::fs::read(&csv).expect("csv"), "not byte-identical");
    // A CSV is not an MCAP file, and is refused by name.
    let o = tvc().arg("export").arg(&csv).output().expect("export");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("run.csv: not an MCAP file"));
    // A window is read through the chunk indexes: the CSV's rows of those times.
    let o = tvc().arg("export").arg(&mcap).args(["--from", "4", "--to", "4.5"]).output().expect("export");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).expect("csv");
    let inside: Vec<&str> = text
        .lines()
        .skip(1)
        .filter(|l| l.split(',').next().and_then(|t| t.parse::<f64>().ok()).is_some_and(|t| (4.0..=4.5).contains(&t)))
        .collect();
    let window = stdout(&o);
    assert_eq!(window.lines().skip(1).collect::<Vec<_>>(), inside);
    assert_eq!(inside.len(), 501);
    // `compare` reads either kind: the MCAP recording against the CSV of the same run
    // differs nowhere, and the B − A column says so without a sign.
    let o = tvc().arg("compare").arg(&mcap).arg(&csv).args(["--metrics", "4..8"]).output().expect("compare");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = stdout(&o);
    assert!(report.contains("| 0.00000 |") && !report.contains("-0.0"), "{report}");
    let o = tvc().args(["compare", "--list"]).output().expect("list");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout(&o).lines().any(|l| l.starts_with("total_qs_cis")), "{}", stdout(&o));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_export_into_a_closed_pipe_stops_quietly() {
    let dir = temp_dir("pipe");
    let s = sine_with_lost_motors(&dir, "flcu", 3);
    let mcap = dir.join("run.mcap");
    assert!(tvc().arg("run").arg(&s).arg("--record").arg(&mcap).output().expect("run").status.success());
    // `tvc export R.mcap | head -2`: the reader closes the pipe after two lines.
    let mut child = tvc()
        .arg("export")
        .arg(&mcap)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("export");
    let mut out = child.stdout.take().expect("stdout");
    let mut first = [0u8; 64];
    std::io::Read::read_exact(&mut out, &mut first).expect("the first bytes");
    drop(out);
    let o = child.wait_with_output().expect("exit");
    assert!(o.status.success(), "{:?}: {}", o.status, String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty(), "{}", String::from_utf8_lossy(&o.stderr));
    let _ = std::fs::remove_dir_all(&dir);
}
