//! Every signal an engineer can put on a chart, plot against another or take the spectrum
//! of: the telemetry columns (`telemetry.md`) and the ones derived from them (position
//! errors, the total flexseal torque, the total supply flow), each with its unit and what it
//! is. One catalogue for the consoles' signal browsers, `tvc run --metrics` and `tvc compare`.

use crate::params::Params;
use crate::sim::telemetry::COLUMNS;

/// A telemetry row, in [`COLUMNS`] order.
pub type Row = [f64; 33];

/// How a signal's value comes from a row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// A telemetry column, by index.
    Column(usize),
    /// Commanded minus measured: (command column, measured column).
    Error(usize, usize),
    /// The flexseal's total torque T4 = Th + Ks·θ (Eq 2.3): (θ column, Th column).
    FlexsealTorque(usize, usize),
    /// The sum of two columns.
    Sum(usize, usize),
}

/// One signal of the catalogue.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Signal {
    /// Its name (a column's own, or the derived one's).
    pub name: String,
    /// Its unit, as charts label it.
    pub unit: &'static str,
    /// What it is.
    pub description: String,
    /// Where its value comes from.
    pub source: Source,
}

/// A column's unit, from its name's suffix (telemetry.md names every column with its unit).
#[must_use]
pub fn unit_of(column: &str) -> &'static str {
    [
        ("_deg", "deg"),
        ("_dps", "deg/s"),
        ("_ma", "mA"),
        ("_in", "in"),
        ("_psi", "psi"),
        ("_cis", "in³/s"),
        ("_inlbf", "in·lbf"),
        ("_s", "s"),
    ]
    .iter()
    .find(|(suffix, _)| column.ends_with(suffix))
    .map_or("", |(_, unit)| unit)
}

fn describe(column: &str) -> String {
    let axis = column.split('_').next().unwrap_or("");
    let what = match column.trim_start_matches(axis).trim_start_matches('_') {
        "s" => "simulated time".to_string(),
        "cmd_deg" => "commanded angle".into(),
        "deg" => "nozzle angle".into(),
        "rate_dps" => "nozzle rate".into(),
        "ic_ma" => "servovalve current".into(),
        "xsv_in" => "second-stage spool position".into(),
        "xp_in" => "piston position".into(),
        "p1_psi" => "chamber 1 pressure".into(),
        "p2_psi" => "chamber 2 pressure".into(),
        "dp_psi" => "load pressure P1 − P2".into(),
        "ps_psi" => "supply pressure at the actuator".into(),
        "qs_cis" => "supply flow drawn".into(),
        "th_inlbf" => "flexseal Dahl friction torque".into(),
        "meas_deg" => "voted position measurement".into(),
        "meas_dp_psi" => "voted ΔP measurement".into(),
        other => other.replace('_', " "),
    };
    if axis == "t" { what } else { format!("{axis} {what}") }
}

fn col(name: &str) -> usize {
    crate::sim::telemetry::column(name).unwrap_or_else(|| unreachable!("{name} is a telemetry column"))
}

/// The whole catalogue: the columns in CSV order, then the derived signals (built once: a
/// workbench looks its signals up by name on every frame).
#[must_use]
pub fn catalogue() -> &'static [Signal] {
    static ALL: std::sync::OnceLock<Vec<Signal>> = std::sync::OnceLock::new();
    ALL.get_or_init(build)
}

fn build() -> Vec<Signal> {
    let mut all: Vec<Signal> = COLUMNS
        .iter()
        .enumerate()
        .map(|(k, name)| Signal {
            name: (*name).to_string(),
            unit: unit_of(name),
            description: describe(name),
            source: Source::Column(k),
        })
        .collect();
    for axis in ["pitch", "yaw", "tilt", "rock"] {
        all.push(Signal {
            name: format!("{axis}_error_deg"),
            unit: "deg",
            description: format!("{axis} position error: commanded − measured"),
            source: Source::Error(col(&format!("{axis}_cmd_deg")), col(&format!("{axis}_deg"))),
        });
    }
    for axis in ["tilt", "rock"] {
        all.push(Signal {
            name: format!("{axis}_t4_inlbf"),
            unit: "in·lbf",
            description: format!("{axis} flexseal torque T4 = Th + Ks·θ (Eq 2.3)"),
            source: Source::FlexsealTorque(col(&format!("{axis}_deg")), col(&format!("{axis}_th_inlbf"))),
        });
    }
    all.push(Signal {
        name: "total_qs_cis".into(),
        unit: "in³/s",
        description: "supply flow drawn by both actuators".into(),
        source: Source::Sum(col("tilt_qs_cis"), col("rock_qs_cis")),
    });
    all
}

/// A signal by name.
#[must_use]
pub fn find(name: &str) -> Option<&'static Signal> {
    catalogue().iter().find(|s| s.name == name)
}

/// The signals whose name or description holds every word of `query` (case-insensitive),
/// as a signal browser's search box filters.
#[must_use]
pub fn search(query: &str) -> Vec<&'static Signal> {
    let words: Vec<String> = query.split_whitespace().map(str::to_lowercase).collect();
    catalogue()
        .iter()
        .filter(|s| {
            let hay = format!("{} {} {}", s.name, s.description, s.unit).to_lowercase();
            words.iter().all(|w| hay.contains(w.as_str()))
        })
        .collect()
}

impl Signal {
    /// Its value in a row; `ks` is the flexseal spring rate, in·lbf/deg (for T4).
    #[must_use]
    pub fn value(&self, row: &Row, ks: f64) -> f64 {
        match self.source {
            Source::Column(k) => row[k],
            Source::Error(c, m) => row[c] - row[m],
            Source::FlexsealTorque(theta, th) => row[th] + ks * row[theta],
            Source::Sum(a, b) => row[a] + row[b],
        }
    }

    /// Its samples over rows, as (t, value).
    #[must_use]
    pub fn trace(&self, rows: &[Row], params: &Params) -> Vec<[f64; 2]> {
        let ks = params.flexseal.spring_rate;
        rows.iter().map(|r| [r[0], self.value(r, ks)]).collect()
    }

    /// `name (unit)`, as a chart's legend writes it.
    #[must_use]
    pub fn label(&self) -> String {
        if self.unit.is_empty() { self.name.clone() } else { format!("{} ({})", self.name, self.unit) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_column_has_a_unit_and_the_derived_ones_follow() {
        let all = catalogue();
        assert_eq!(all.len(), 33 + 4 + 2 + 1);
        assert!(all.iter().all(|s| !s.unit.is_empty()), "every signal has a unit");
        assert_eq!(find("tilt_qs_cis").map(|s| s.unit), Some("in³/s"));
        assert_eq!(find("rock_rate_dps").map(|s| s.description.as_str()), Some("rock nozzle rate"));
        let names: std::collections::HashSet<_> = all.iter().map(|s| s.name.clone()).collect();
        assert_eq!(names.len(), all.len(), "names are unique");
    }

    #[test]
    fn derived_values_are_what_they_say() {
        let mut row = [0.0; 33];
        let c = |n| crate::sim::telemetry::column(n).expect(n);
        row[c("pitch_cmd_deg")] = 1.0;
        row[c("pitch_deg")] = 0.75;
        row[c("tilt_deg")] = 2.0;
        row[c("tilt_th_inlbf")] = 100.0;
        row[c("tilt_qs_cis")] = 3.0;
        row[c("rock_qs_cis")] = 4.5;
        assert_eq!(find("pitch_error_deg").expect("e").value(&row, 0.0), 0.25);
        let ks = 195_000.0;
        let t4 = find("tilt_t4_inlbf").expect("t4").value(&row, ks);
        assert_eq!(t4, 100.0 + 2.0 * ks);
        assert_eq!(find("total_qs_cis").expect("q").value(&row, 0.0), 7.5);
    }

    #[test]
    fn the_search_matches_every_word() {
        let names: Vec<String> = search("rock pressure").into_iter().map(|s| s.name.clone()).collect();
        assert!(names.contains(&"rock_p1_psi".to_string()) && names.contains(&"rock_ps_psi".to_string()));
        assert!(names.iter().all(|n| n.starts_with("rock")), "{names:?}");
        assert_eq!(search("flexseal torque").len(), 4, "Th and T4 per axis");
    }
}
