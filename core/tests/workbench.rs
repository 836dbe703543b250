//! The workbench's readings checked against derivations of their own: the spectrum of a run's
//! sine, the area of the flexseal's torque-angle loop against the energy the Dahl model
//! dissipates per cycle, and the cursor statistics against the recording's CSV read by hand.

use std::path::Path;

use tvc_core::Scenario;
use tvc_core::analysis::signals;
use tvc_core::analysis::spectrum::spectrum;
use tvc_core::analysis::window::{between, loop_area, metrics};

/// A 1 Hz, 1° tilt sine with the FLCU on the PQM-1' stand, 8 s.
fn sine_run() -> (Scenario, Vec<[f64; 33]>) {
    let text = r#"
name = "workbench sine"
params = "pqm1-prime"
controller = "flcu"
duration = 8.0

[[events]]
t = 0.0
action = "command"
channel = "tilt"
shape = "sine"
amplitude = 1.0
frequency = 1.0
"#;
    let s = Scenario::from_toml_str(Path::new("workbench-sine.toml"), text).expect("scenario");
    let mut e = s.engine();
    let mut rows = Vec::new();
    let mut seen = 0;
    while e.time() < s.duration - 0.5 * e.dt() {
        e.run_until((e.time() + 0.5).min(s.duration)).expect("runs");
        rows.extend(e.telemetry().since(seen).map(tvc_core::telemetry::Sample::values));
        seen = e.telemetry().total();
    }
    (s, rows)
}

fn window_of(rows: &[[f64; 33]], t0: f64, t1: f64) -> Vec<[f64; 33]> {
    rows.iter().filter(|r| r[0] >= t0 - 1e-9 && r[0] < t1 - 1e-9).copied().collect()
}

#[test]
fn the_spectrum_of_a_sine_peaks_in_its_bin_with_its_amplitude() {
    let (_, rows) = sine_run();
    let w = window_of(&rows, 4.0, 8.0);
    assert_eq!(w.len(), 4000, "4 s at 1 kHz");
    let dt = w[1][0] - w[0][0];
    let c = |n| tvc_core::telemetry::column(n).expect(n);
    // The command is the sine itself: 1° at 1 Hz, on bin 4 of a 0.25 Hz grid.
    let cmd: Vec<f64> = w.iter().map(|r| r[c("tilt_cmd_deg")]).collect();
    let p = spectrum(&cmd, dt).expect("spectrum").peak().expect("peak");
    assert!((p.frequency - 1.0).abs() < 0.01, "{p:?}");
    assert!((p.amplitude - 1.0).abs() < 0.01, "{p:?}");
    // The measured angle: its amplitude at 1 Hz against a direct correlation over the same
    // whole periods, 2/N·|Σ y·e^(−iωt)|.
    let y: Vec<f64> = w.iter().map(|r| r[c("tilt_deg")]).collect();
    let p = spectrum(&y, dt).expect("spectrum").peak().expect("peak");
    let omega = std::f64::consts::TAU;
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let (si, co) = w.iter().zip(&y).fold((0.0, 0.0), |(s, c), (r, v)| {
        (s + (v - mean) * (omega * r[0]).sin(), c + (v - mean) * (omega * r[0]).cos())
    });
    let direct = 2.0 * si.hypot(co) / y.len() as f64;
    assert!((p.frequency - 1.0).abs() < 0.01, "{p:?}");
    eprintln!("tilt_deg at 1 Hz: spectrum {:.5}° at {:.4} Hz, correlation {direct:.5}°", p.amplitude, p.frequency);
    assert!((p.amplitude / direct - 1.0).abs() < 0.01, "spectrum {} against correlation {direct}", p.amplitude);
    assert!(direct > 0.9 && direct < 1.0, "the FLCU tracks a 1 Hz sine closely: {direct}");
}

#[test]
fn the_flexseal_loop_encloses_the_energy_the_dahl_model_dissipates() {
    let (s, rows) = sine_run();
    let cycle = window_of(&rows, 6.0, 7.0);
    let t4 = signals::find("tilt_t4_inlbf").expect("T4");
    let theta = tvc_core::telemetry::column("tilt_deg").expect("θ");
    let ks = s.params.flexseal.spring_rate;
    let pts: Vec<[f64; 2]> = cycle.iter().map(|r| [r[theta], t4.value(r, ks)]).collect();
    let area = loop_area(&pts).abs();
    // Dahl (Eq 2.2, exponent 2) on a steady cycle between θmin and θmax is rate-independent:
    // with u = 1 − Th/Tc on the rising branch, du/dθ = −(σ/Tc)·u², so 1/u grows by σ·Δθ/Tc.
    // The branch from −h to +h over the stroke 2A gives, with s = h/Tc and k = 2σA/Tc,
    // 1/(1 − s) − 1/(1 + s) = k, i.e. s = (√(1 + k²) − 1)/k; and the loop's area is twice the
    // rising branch's integral, E = 2·[2A·Tc − (Tc²/σ)·ln(1 + k·(1 + s))]. The spring Ks·θ
    // encloses nothing.
    let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| (a.min(p[0]), b.max(p[0])));
    let a = 0.5 * (hi - lo);
    let (sigma, tc) = (s.params.flexseal.dahl_sigma, s.params.flexseal.dahl_max_torque);
    let k = 2.0 * sigma * a / tc;
    let s_ = ((1.0 + k * k).sqrt() - 1.0) / k;
    let energy = 2.0 * (2.0 * a * tc - tc * tc / sigma * (1.0 + k * (1.0 + s_)).ln());
    eprintln!("flexseal loop over 6..7 s: {area:.0} in·lbf·deg; Dahl closed form {energy:.0} (A = {a:.4}°)");
    assert!((area / energy - 1.0).abs() < 0.02, "loop {area:.0} in·lbf·deg against Dahl {energy:.0} (A = {a:.4}°)");
}

/// A wall clock that never moves: the recording is handed over at its end.
struct Still;

impl tvc_core::pacing::WallClock for Still {
    fn now(&self) -> f64 {
        0.0
    }
}

#[test]
fn the_cursor_statistics_equal_those_of_the_csv_read_by_hand() {
    let dir = std::env::temp_dir().join(format!("tvc-workbench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let csv = dir.join("sine.csv");
    let (s, _) = sine_run();
    let mut e = s.engine();
    e.start_recording(&csv, std::sync::Arc::new(Still)).expect("record");
    e.run_until(s.duration).expect("runs");
    e.log_final_sample();
    e.hand_over_recording(e.time(), true);
    drop(e);
    // By hand: split the text, no CSV reader.
    let text = std::fs::read_to_string(&csv).expect("csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let (t_col, ic_col) = (0, header.iter().position(|h| *h == "tilt_ic_ma").expect("column"));
    let (ta, tb) = (2.25, 5.5);
    let inside: Vec<f64> = lines
        .map(|l| l.split(',').collect::<Vec<_>>())
        .filter(|f| {
            let t: f64 = f[t_col].parse().expect("t");
            (ta..=tb).contains(&t)
        })
        .map(|f| f[ic_col].parse().expect("value"))
        .collect();
    let n = inside.len() as f64;
    let mean = inside.iter().sum::<f64>() / n;
    let rms = (inside.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
    let (min, max) = inside.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    // The workbench's reading of the same file.
    let rows = tvc_core::replay::read_recording(&csv).expect("reads");
    let trace = signals::find("tilt_ic_ma").expect("signal").trace(&rows, &s.params);
    let b = between(&trace, ta, tb).expect("inside");
    assert_eq!(b.samples, inside.len());
    assert!((b.mean - mean).abs() < 1e-12 && (b.rms - rms).abs() < 1e-12, "{b:?}");
    assert_eq!((b.min, b.max), (min, max));
    // On sample times, the cursor values are the samples, and the slope their difference.
    assert_eq!(b.a, *inside.first().expect("first"));
    assert_eq!(b.b, *inside.last().expect("last"));
    assert!((b.slope - (b.b - b.a) / (tb - ta)).abs() < 1e-12);
    // The window's metrics on the same rows: the peak current is the largest |Ic| inside.
    let m = metrics(&rows, "2.25..5.5".parse().expect("window"), s.params.servovalve.spool_limit).expect("metrics");
    assert_eq!(m.axes[0].peak_current_ma, inside.iter().fold(0.0f64, |a, v| a.max(v.abs())));
    assert_eq!(m.rows, inside.len());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_lost_torque_motor_is_a_third_of_the_servovalve_drive_in_the_linear_plant() {
    use tvc_core::analysis::report::Faults;
    use tvc_core::control::lcu::linear_plant;
    let p = tvc_core::Params::resolve("flight", None).expect("flight");
    // Eq 3.22's servovalve rows: (τs + 1)·Qa = Kq·(Ic − Kv1·xsv) and (A1·s + Qx0)·xsv =
    // Ntm·Qa, so xsv/Ic = Ntm·Kq / ((τs + 1)(A1·s + Qx0) + Ntm·Kq·Kv1); the current reaches
    // the rest of the plant only through xsv. One motor of three changes the plant's
    // response by exactly R(s) = [1·D(s, 3)] / [3·D(s, 1)], D(s, n) the denominator above:
    // less than a third of the drive's gain is lost, the spool's feedback making up part.
    let f = Faults { axis: tvc_core::Axis::Tilt, torque_motors: Some(1), ..Faults::default() };
    let (healthy, degraded) = (linear_plant(&p), linear_plant(&f.linear_params(&p)));
    let sv = tvc_core::model::plant::Plant::new(&p).parts.servovalve;
    let d = |s: nalgebra::Complex<f64>, n: f64| (s * sv.tau + 1.0) * (s * sv.a1 + sv.qx0) + n * sv.kq * sv.kv1;
    for hz in [0.5, 3.0, 20.0, 150.0] {
        let s = nalgebra::Complex::new(0.0, std::f64::consts::TAU * hz);
        let r = d(s, 3.0) / (d(s, 1.0) * 3.0);
        for out in [tvc_core::linear::thesis::OUT_THETA, tvc_core::linear::thesis::OUT_PL] {
            let (h, g) = (healthy.siso(out, 0).at_hz(hz), degraded.siso(out, 0).at_hz(hz));
            let ratio = g / h;
            assert!((ratio - r).norm() < 1e-6 * r.norm(), "{hz} Hz, output {out}: {ratio} against {r}");
        }
        eprintln!(
            "{hz} Hz: one torque motor of three scales the plant by {:.4} ({:.2} dB, {:+.2}°)",
            r.norm(),
            20.0 * r.norm().log10(),
            r.arg().to_degrees()
        );
    }
    // The flight GHU regulates the HPUs' 3200 psi with a third of their flow (135 against
    // 396 cis, Appendix A): at rest, where the linear model is taken, nothing changes; its
    // cost is in the flow-limited nonlinear runs.
    let g = Faults { supply: Some(tvc_core::SupplyKind::Ghu), ..Faults::default() };
    let ps = |q: &tvc_core::Params| tvc_core::linear::thesis::rest_supply_pressure(q, q.supply.kind);
    assert_eq!(ps(&g.linear_params(&p)), ps(&p));
    assert_eq!(linear_plant(&g.linear_params(&p)).a, healthy.a);
    // A failed pump leaves the linear plant as it was: at rest the selector valve gives the
    // actuator the other pump's pressure.
    let a = Faults { failed_pump: Some(tvc_core::Axis::Tilt), ..Faults::default() };
    assert_eq!(a.linear_params(&p), p);
    assert_eq!(a.describe(), "pump A failed");
}
