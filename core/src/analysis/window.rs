//! What an engineer reads over a stretch of a run: the statistics between two cursors, the
//! metrics of a window per axis (`tvc run --metrics`, `tvc compare`), and the area of an XY
//! loop (the energy a hysteresis dissipates per cycle).

use serde::{Deserialize, Serialize};

use crate::analysis::signals::Row;
use crate::sim::telemetry::column;

/// A stretch of simulated time, `T0..T1` s.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Window {
    /// Start, s.
    pub t0: f64,
    /// End, s.
    pub t1: f64,
}

impl std::str::FromStr for Window {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (a, b) = s.split_once("..").ok_or_else(|| format!("{s}: a window is T0..T1 in seconds, as 4..8"))?;
        let n = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite() && *x >= 0.0);
        match (n(a), n(b)) {
            (Some(t0), Some(t1)) if t1 > t0 => Ok(Self { t0, t1 }),
            (Some(_), Some(_)) => Err(format!("{s}: the window must end after it starts")),
            _ => Err(format!("{s}: the window's ends are times ≥ 0 s, as 4..8")),
        }
    }
}

impl std::fmt::Display for Window {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}..{} s", crate::diag::Num(self.t0), crate::diag::Num(self.t1))
    }
}

/// A trace's value at `t`, linear between its samples (`None` outside it).
#[must_use]
pub fn value_at(trace: &[[f64; 2]], t: f64) -> Option<f64> {
    let k = trace.partition_point(|p| p[0] < t);
    match (k.checked_sub(1).and_then(|i| trace.get(i)), trace.get(k)) {
        (_, Some(b)) if b[0] == t => Some(b[1]),
        (Some(a), Some(b)) => Some(a[1] + (b[1] - a[1]) * (t - a[0]) / (b[0] - a[0])),
        _ => None,
    }
}

/// What the A/B cursors read of one trace.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Between {
    /// The value at A and at B (interpolated).
    pub a: f64,
    /// The value at B.
    pub b: f64,
    /// B − A in time, s.
    pub dt: f64,
    /// B − A in value.
    pub dv: f64,
    /// Δvalue / Δt, the unit per second.
    pub slope: f64,
    /// Mean of the samples from A to B (inclusive).
    pub mean: f64,
    /// Root mean square of those samples.
    pub rms: f64,
    /// Smallest of them.
    pub min: f64,
    /// Largest of them.
    pub max: f64,
    /// How many samples lie between.
    pub samples: usize,
}

/// The statistics of `trace` between cursors at `ta` and `tb` (either order); `None` when a
/// cursor is outside the trace or no sample lies between them.
#[must_use]
pub fn between(trace: &[[f64; 2]], ta: f64, tb: f64) -> Option<Between> {
    let (a, b) = (value_at(trace, ta)?, value_at(trace, tb)?);
    let (lo, hi) = if ta <= tb { (ta, tb) } else { (tb, ta) };
    let inside = &trace[trace.partition_point(|p| p[0] < lo)..trace.partition_point(|p| p[0] <= hi)];
    if inside.is_empty() {
        return None;
    }
    let n = inside.len() as f64;
    let (mut sum, mut sq, mut min, mut max) = (0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY);
    for p in inside {
        sum += p[1];
        sq += p[1] * p[1];
        min = min.min(p[1]);
        max = max.max(p[1]);
    }
    let dt = tb - ta;
    let dv = b - a;
    Some(Between {
        a,
        b,
        dt,
        dv,
        slope: if dt == 0.0 { 0.0 } else { dv / dt },
        mean: sum / n,
        rms: (sq / n).sqrt(),
        min,
        max,
        samples: inside.len(),
    })
}

/// The signed area an XY curve encloses (the shoelace formula, closing the curve from its
/// last point to its first): for a hysteresis loop of torque against angle traversed once,
/// the energy dissipated in the cycle, in the product of the two units.
#[must_use]
pub fn loop_area(points: &[[f64; 2]]) -> f64 {
    let n = points.len();
    if n < 3 {
        return 0.0;
    }
    let mut twice = 0.0;
    for k in 0..n {
        let (p, q) = (points[k], points[(k + 1) % n]);
        twice += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * twice
}

/// The area an XY curve encloses per cycle of its x signal: the curve cut where x rises
/// through the middle of its range (from below it at the start, or after falling below it by
/// a tenth of the range, so noise at the middle starts no second cycle), each whole cycle's [`loop_area`], averaged. For a
/// hysteresis loop of torque against angle, the energy dissipated in one cycle. `None`
/// without one whole cycle.
#[must_use]
pub fn loop_area_per_cycle(points: &[[f64; 2]]) -> Option<(f64, usize)> {
    let (lo, hi) = points.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p[0]), hi.max(p[0])));
    let (mid, band) = (0.5 * (lo + hi), 0.1 * (hi - lo));
    if band.is_nan() || band <= 0.0 {
        return None;
    }
    let mut starts = Vec::new();
    // A curve that starts below the middle may rise through it at once: that is a start.
    let mut armed = points[0][0] < mid;
    for (k, w) in points.windows(2).enumerate() {
        if w[0][0] < mid - band {
            armed = true;
        }
        if armed && w[0][0] < mid && w[1][0] >= mid {
            starts.push(k + 1);
            armed = false;
        }
    }
    let cycles: Vec<f64> = starts.windows(2).map(|c| loop_area(&points[c[0]..=c[1]])).collect();
    (!cycles.is_empty()).then(|| (cycles.iter().sum::<f64>() / cycles.len() as f64, cycles.len()))
}

/// One actuator's metrics over a window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AxisMetrics {
    /// `tilt` or `rock`.
    pub axis: String,
    /// Largest |commanded − measured| angle, deg.
    pub peak_error_deg: f64,
    /// RMS of the position error, deg.
    pub rms_error_deg: f64,
    /// Largest |rate|, deg/s.
    pub peak_rate_dps: f64,
    /// Largest |servovalve current|, mA.
    pub peak_current_ma: f64,
    /// Lowest supply pressure at the actuator, psi.
    pub min_supply_psi: f64,
    /// Time the second-stage spool spent on its stops, s.
    pub at_spool_stops_s: f64,
}

/// A window's metrics, per actuator.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// The window asked for.
    pub window: Window,
    /// Rows inside it.
    pub rows: usize,
    /// Tilt, then rock.
    pub axes: Vec<AxisMetrics>,
}

/// The spool counts as on its stop within this fraction of the stroke (the engine clamps
/// it exactly at the limit; a recording's shortest round-trip digits keep it there).
const ON_STOP: f64 = 1e-9;

/// The metrics of `rows` over `window`; `spool_limit` is the spool's stop, in.
///
/// # Errors
/// No row lies in the window (the message gives the rows' span).
pub fn metrics(rows: &[Row], window: Window, spool_limit: f64) -> Result<Metrics, String> {
    let inside: Vec<&Row> = rows.iter().filter(|r| r[0] >= window.t0 && r[0] <= window.t1).collect();
    if inside.is_empty() {
        let span = match (rows.first(), rows.last()) {
            (Some(a), Some(b)) => format!("{}..{} s", crate::diag::Num(a[0]), crate::diag::Num(b[0])),
            _ => "nothing".into(),
        };
        return Err(format!("the window {window} holds no row: the run covers {span}"));
    }
    // The interval each row stands for: the sampling interval of the run.
    let interval =
        if inside.len() > 1 { (inside[inside.len() - 1][0] - inside[0][0]) / (inside.len() - 1) as f64 } else { 0.0 };
    let axes = ["tilt", "rock"]
        .into_iter()
        .map(|axis| {
            let c = |name: &str| column(&format!("{axis}_{name}")).unwrap_or_else(|| unreachable!("{axis}_{name}"));
            let (cmd, deg, rate, ic, ps, xsv) =
                (c("cmd_deg"), c("deg"), c("rate_dps"), c("ic_ma"), c("ps_psi"), c("xsv_in"));
            let mut m = AxisMetrics {
                axis: axis.to_string(),
                peak_error_deg: 0.0,
                rms_error_deg: 0.0,
                peak_rate_dps: 0.0,
                peak_current_ma: 0.0,
                min_supply_psi: f64::INFINITY,
                at_spool_stops_s: 0.0,
            };
            let mut sq = 0.0;
            for r in &inside {
                let e = r[cmd] - r[deg];
                m.peak_error_deg = m.peak_error_deg.max(e.abs());
                sq += e * e;
                m.peak_rate_dps = m.peak_rate_dps.max(r[rate].abs());
                m.peak_current_ma = m.peak_current_ma.max(r[ic].abs());
                m.min_supply_psi = m.min_supply_psi.min(r[ps]);
                if r[xsv].abs() >= spool_limit * (1.0 - ON_STOP) {
                    m.at_spool_stops_s += interval;
                }
            }
            m.rms_error_deg = (sq / inside.len() as f64).sqrt();
            m
        })
        .collect();
    Ok(Metrics { window, rows: inside.len(), axes })
}

impl Metrics {
    /// The metrics as a markdown table, a row per metric and a column per axis; with
    /// `other`, side by side with another run's (A, B, B − A).
    #[must_use]
    pub fn table(&self, other: Option<&Metrics>) -> String {
        type Get = fn(&AxisMetrics) -> f64;
        let rows: [(&str, Get, usize); 6] = [
            ("peak position error (deg)", |m| m.peak_error_deg, 4),
            ("RMS position error (deg)", |m| m.rms_error_deg, 4),
            ("peak rate (deg/s)", |m| m.peak_rate_dps, 2),
            ("peak current (mA)", |m| m.peak_current_ma, 2),
            ("minimum supply pressure (psi)", |m| m.min_supply_psi, 0),
            ("time at the spool stops (s)", |m| m.at_spool_stops_s, 3),
        ];
        let mut out = String::new();
        match other {
            None => {
                out.push_str(&format!("| {} | tilt | rock |\n|---|---:|---:|\n", self.window));
                for (name, get, digits) in rows {
                    out.push_str(&format!(
                        "| {name} | {:.digits$} | {:.digits$} |\n",
                        get(&self.axes[0]),
                        get(&self.axes[1])
                    ));
                }
            }
            Some(b) => {
                out.push_str(&format!(
                    "| {} | tilt A | tilt B | tilt B − A | rock A | rock B | rock B − A |\n|---|---:|---:|---:|---:|---:|---:|\n",
                    self.window
                ));
                for (name, get, digits) in rows {
                    let cells: Vec<String> = (0..2)
                        .flat_map(|k| {
                            let (x, y) = (get(&self.axes[k]), get(&b.axes[k]));
                            [
                                format!("{x:.digits$}"),
                                format!("{y:.digits$}"),
                                crate::diag::Delta(y - x, digits).to_string(),
                            ]
                        })
                        .collect();
                    out.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_window_reads_and_refuses() {
        assert_eq!("4..8".parse::<Window>(), Ok(Window { t0: 4.0, t1: 8.0 }));
        assert!("8..4".parse::<Window>().expect_err("backwards").contains("end after"));
        assert!("4-8".parse::<Window>().expect_err("no dots").contains("T0..T1"));
        assert!("-1..2".parse::<Window>().is_err());
    }

    #[test]
    fn the_cursor_statistics_of_a_ramp_are_its_own() {
        // v = 2t at 1 ms: between 0.25 and 0.75 s the mean is 1, the slope 2, and the RMS
        // that of the 501 samples 2k/1000, k = 250..=750: sqrt(4·Σk²/501)/1000.
        let trace: Vec<[f64; 2]> = (0..=1000).map(|k| [k as f64 * 1e-3, 2.0 * k as f64 * 1e-3]).collect();
        let s = between(&trace, 0.75, 0.25).expect("inside");
        assert!((s.a - 1.5).abs() < 1e-12 && (s.b - 0.5).abs() < 1e-12);
        assert!((s.slope - 2.0).abs() < 1e-9 && (s.dt + 0.5).abs() < 1e-12);
        assert!((s.mean - 1.0).abs() < 1e-9);
        let sum_sq: f64 = (250..=750).map(|k| f64::from(k * k)).sum();
        let rms = (4.0 * sum_sq / 501.0).sqrt() / 1000.0;
        assert!((s.rms - rms).abs() < 1e-12, "{} against {rms}", s.rms);
        assert_eq!((s.min, s.max, s.samples), (0.5, 1.5, 501));
        assert!(between(&trace, 0.5, 2.0).is_none(), "a cursor past the end");
    }

    #[test]
    fn a_circle_encloses_pi_r_squared() {
        let n = 10_000;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                [2.0 * a.cos(), 2.0 * a.sin()]
            })
            .collect();
        assert!((loop_area(&pts) - std::f64::consts::PI * 4.0).abs() < 1e-6);
    }

    #[test]
    fn the_area_per_cycle_is_one_loop_of_many() {
        // Five and a half turns of a circle of radius 2 starting at the top: the window
        // encloses about 5.5 × 4π, each of its five whole cycles 4π, clockwise negative.
        let n = 11_000;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let a = 5.5 * std::f64::consts::TAU * k as f64 / n as f64 + 0.5 * std::f64::consts::PI;
                [2.0 * a.cos(), 2.0 * a.sin()]
            })
            .collect();
        let (area, cycles) = loop_area_per_cycle(&pts).expect("whole cycles");
        assert_eq!(cycles, 4, "five rising crossings after the first fall: four whole cycles between them");
        assert!((area - 4.0 * std::f64::consts::PI).abs() < 1e-3, "{area}");
        let reversed: Vec<[f64; 2]> = pts.iter().map(|p| [p[0], -p[1]]).collect();
        assert!((loop_area_per_cycle(&reversed).expect("cycles").0 + 4.0 * std::f64::consts::PI).abs() < 1e-3);
        assert!(loop_area_per_cycle(&pts[..1000]).is_none(), "half a turn is no cycle");
        assert!(loop_area_per_cycle(&[[1.0, 0.0]; 10]).is_none(), "no motion, no cycle");
    }
}
