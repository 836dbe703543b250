//! `tvc analyze` as a user runs it: the markdown tables, the SVG plots, and an exported
//! linear model from which another tool recomputes the same margins.

use std::process::Command;

use tvc_core::linear::StateSpace;
use tvc_core::linear::frequency::margins;

fn tvc() -> Command {
    Command::new(env!("CARGO_BIN_EXE_tvc"))
}

#[derive(serde::Deserialize)]
#[allow(non_snake_case)]
struct Exported {
    name: String,
    A: Vec<Vec<f64>>,
    B: Vec<Vec<f64>>,
    C: Vec<Vec<f64>>,
    D: Vec<Vec<f64>>,
    input: String,
    output: String,
}

fn matrix(rows: &[Vec<f64>], ncols: usize) -> nalgebra::DMatrix<f64> {
    nalgebra::DMatrix::from_fn(rows.len(), ncols, |r, c| rows[r][c])
}

#[test]
fn analyze_prints_tables_writes_plots_and_exports_loops_that_recompute_to_the_same_margins() {
    let dir = std::env::temp_dir().join(format!("tvc-analyze-{}", std::process::id()));
    let json = dir.join("loops.json");
    std::fs::create_dir_all(&dir).expect("dir");
    let out = tvc()
        .args(["analyze", "--config", "pqm1-prime", "--controller", "flcu", "--plots"])
        .arg(&dir)
        .arg("--export-linear")
        .arg(&json)
        .output()
        .expect("run tvc");
    let md = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{md}\n{}", String::from_utf8_lossy(&out.stderr));
    for section in ["## Loop margins", "## Closed-loop bandwidth", "## Requirements (Sec 2.8)", "### flcu"] {
        assert!(md.contains(section), "missing {section}:\n{md}");
    }
    for step in ["| 0.3° |", "| 1.0° |", "| 4.5° |", "| 6.0° |"] {
        assert!(md.contains(step), "missing step {step}");
    }
    for f in [
        "bode-flcu-inner-pressure-loop.svg",
        "bode-flcu-outer-position-loop.svg",
        "steps-flcu.svg",
        "frequency-response-flcu.svg",
    ] {
        let text = std::fs::read_to_string(dir.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(text.starts_with("<svg") && text.contains("<polyline"), "{f} is not a drawn SVG");
    }
    let loops: Vec<Exported> = serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("parse");
    let names: Vec<&str> = loops.iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["FLCU inner pressure loop", "FLCU outer position loop"]);
    for l in &loops {
        assert!(!l.input.is_empty() && !l.output.is_empty());
        let n = l.A.len();
        let ss = StateSpace::new(matrix(&l.A, n), matrix(&l.B, 1), matrix(&l.C, n), matrix(&l.D, 1));
        let m = margins(&ss, 0.01, 2000.0);
        // The markdown row of this loop carries the same margins.
        let row = md.lines().find(|r| r.starts_with(&format!("| {} |", l.name))).expect("row");
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let (gm, pm): (f64, f64) = (cells[3].parse().expect("GM"), cells[5].parse().expect("PM"));
        assert!(
            (m.gain_margin_db - gm).abs() < 0.01 && (m.phase_margin_deg - pm).abs() < 0.1,
            "{}: {m:?} vs {gm} {pm}",
            l.name
        );
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn analyze_refuses_an_unknown_controller() {
    let out = tvc().args(["analyze", "--controller", "pid"]).output().expect("run tvc");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--controller pid"));
}

/// A cell of a markdown table row that starts with `loop`, by column.
fn cell(table: &str, row: &str, col: usize) -> f64 {
    let line = table.lines().find(|l| l.starts_with(&format!("| {row} |"))).unwrap_or_else(|| panic!("{row}: {table}"));
    line.split('|').nth(col + 1).and_then(|c| c.trim().parse().ok()).unwrap_or_else(|| panic!("{line}"))
}

#[test]
fn analyze_with_two_tilt_torque_motors_lost_sets_the_degraded_system_beside_the_healthy() {
    let dir = std::env::temp_dir().join(format!("tvc-analyze-faults-{}", std::process::id()));
    let o = tvc()
        .args(["analyze", "--controller", "flcu", "--torque-motors", "tilt=1", "--plots"])
        .arg(&dir)
        .output()
        .expect("tvc analyze");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = String::from_utf8_lossy(&o.stdout);
    assert!(md.starts_with("# TVC analysis: flight with tilt servovalve on 1 torque motor"), "{md}");
    // The servovalve on one motor is slower (its spool's own loop has a third of its drive):
    // the inner loop's crossover falls and its phase margin with it; the outer loop, which
    // sees the slower inner loop, loses gain margin.
    let row = "FLCU inner pressure loop";
    let (pm_h, pm_d) = (cell(&md, row, 4), cell(&md, row, 5));
    assert!(pm_d < pm_h - 5.0, "inner PM {pm_h} → {pm_d}");
    let row = "FLCU outer position loop";
    let (gm_h, gm_d) = (cell(&md, row, 1), cell(&md, row, 2));
    assert!(gm_d < gm_h - 1.0, "outer GM {gm_h} → {gm_d}");
    // The healthy column is the healthy analysis' own figure.
    let healthy = tvc().args(["analyze", "--controller", "flcu"]).output().expect("healthy");
    let healthy = String::from_utf8_lossy(&healthy.stdout);
    let gm = healthy.lines().find(|l| l.starts_with("| FLCU outer position loop |")).expect("row");
    assert!(gm.contains(&format!("| {gm_h:.2} |")), "{gm}");
    assert!(dir.join("bode-flcu-outer-position-loop-healthy-against-degraded.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
    // Bad faults are refused by name.
    for (args, says) in [
        (["--torque-motors", "tilt=3"], "0, 1 or 2 working"),
        (["--torque-motors", "pitch=1"], "tilt or rock"),
        (["--supply", "nitrogen"], "hpu, ghu or ghu_accumulator"),
        (["--pump-failed", "c"], "a (feeds tilt)"),
    ] {
        let o = tvc().arg("analyze").args(args).output().expect("tvc analyze");
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(says), "{args:?}");
    }
}

#[test]
fn a_failed_pump_moves_both_actuators_on_the_shared_unit_and_its_droop_is_printed() {
    // Pump A failed: the selector valve puts tilt on HPU B, which then feeds both actuators.
    // One actuator's slew draws less than the unit's 396 cis (Appendix A), both together more:
    // the supply falls on its droop line only when both move, so the degraded runs must move
    // both for the failure to cost anything.
    let o = tvc()
        .args(["analyze", "--config", "flight", "--controller", "flcu", "--pump-failed", "a"])
        .output()
        .expect("tvc analyze");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = String::from_utf8_lossy(&o.stdout);
    assert!(md.contains("HPU B alone feeds both actuators"), "{md}");
    assert!(md.contains("3200 psi up to 396 cis, then -40.40 psi/cis"), "{md}");
    let supply = &md[md.find("## The supply").expect("the supply's section")..];
    let (healthy, degraded) = (cell(supply, "flcu", 1), cell(supply, "flcu", 2));
    assert!(healthy >= 3199.0, "healthy, each unit feeds one actuator: {healthy} psi");
    assert!(degraded < 2500.0, "both on one unit fall on its droop: {degraded} psi");
    // The degraded bandwidths and steps moved (they printed +0.00 when only tilt moved).
    let bw = md.lines().find(|l| l.starts_with("| flcu | 19.24")).expect("the bandwidth row");
    assert!(!bw.contains("13.10 → 13.10"), "{bw}");
}

#[test]
fn the_manual_prints_what_the_tool_prints_for_the_flight_configuration() {
    // docs/controllers.md quotes `tvc analyze --config flight` in its appendix (headings one
    // level down) and its bandwidths in a table: both must be what the tool prints now.
    let o = tvc().args(["analyze", "--config", "flight"]).output().expect("tvc analyze");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8_lossy(&o.stdout);
    let quoted: String = printed
        .lines()
        .skip(1)
        .map(|l| if l.starts_with("##") { format!("#{l}\n") } else { format!("{l}\n") })
        .collect();
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/controllers.md")).expect("doc");
    let head = "## Appendix: `tvc analyze --config flight`\n";
    let appendix = &doc[doc.find(head).expect("the appendix") + head.len()..];
    assert!(appendix == quoted, "docs/controllers.md's appendix is not today's output:\n{quoted}");
    let table = &printed[printed.find("## Closed-loop bandwidth").expect("bandwidths")..];
    for (kind, name) in [("flcu", "FLCU"), ("ilcu", "ILCU")] {
        let (lin, nl25, nl5) = (cell(table, kind, 1), cell(table, kind, 3), cell(table, kind, 4));
        let row = format!("| flight | {name} | {lin:.2} | {nl25:.2} | {nl5:.2} |");
        assert!(doc.contains(&row), "docs/controllers.md lacks {row}");
    }
}
