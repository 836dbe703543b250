//! The sample: one logged instant, whose fields are the CSV columns of `telemetry.md`.

use serde::Serialize;

/// One logged instant, in the operator's units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[allow(missing_docs)] // each field is a telemetry.md column, named with its unit
pub struct Sample {
    pub t_s: f64,
    pub pitch_cmd_deg: f64,
    pub yaw_cmd_deg: f64,
    pub pitch_deg: f64,
    pub yaw_deg: f64,
    pub tilt_cmd_deg: f64,
    pub rock_cmd_deg: f64,
    pub tilt_deg: f64,
    pub rock_deg: f64,
    pub tilt_rate_dps: f64,
    pub rock_rate_dps: f64,
    pub tilt_ic_ma: f64,
    pub rock_ic_ma: f64,
    pub tilt_xsv_in: f64,
    pub rock_xsv_in: f64,
    pub tilt_xp_in: f64,
    pub rock_xp_in: f64,
    pub tilt_p1_psi: f64,
    pub tilt_p2_psi: f64,
    pub rock_p1_psi: f64,
    pub rock_p2_psi: f64,
    pub tilt_dp_psi: f64,
    pub rock_dp_psi: f64,
    pub tilt_ps_psi: f64,
    pub rock_ps_psi: f64,
    pub tilt_qs_cis: f64,
    pub rock_qs_cis: f64,
    pub tilt_th_inlbf: f64,
    pub rock_th_inlbf: f64,
    // Added after the telemetry.md columns: what the loop closure unit sees after voting.
    pub tilt_meas_deg: f64,
    pub rock_meas_deg: f64,
    pub tilt_meas_dp_psi: f64,
    pub rock_meas_dp_psi: f64,
}

/// The column names, in CSV order: telemetry.md's 29, then the voted measurements.
pub const COLUMNS: [&str; 33] = [
    "t_s",
    "pitch_cmd_deg",
    "yaw_cmd_deg",
    "pitch_deg",
    "yaw_deg",
    "tilt_cmd_deg",
    "rock_cmd_deg",
    "tilt_deg",
    "rock_deg",
    "tilt_rate_dps",
    "rock_rate_dps",
    "tilt_ic_ma",
    "rock_ic_ma",
    "tilt_xsv_in",
    "rock_xsv_in",
    "tilt_xp_in",
    "rock_xp_in",
    "tilt_p1_psi",
    "tilt_p2_psi",
    "rock_p1_psi",
    "rock_p2_psi",
    "tilt_dp_psi",
    "rock_dp_psi",
    "tilt_ps_psi",
    "rock_ps_psi",
    "tilt_qs_cis",
    "rock_qs_cis",
    "tilt_th_inlbf",
    "rock_th_inlbf",
    "tilt_meas_deg",
    "rock_meas_deg",
    "tilt_meas_dp_psi",
    "rock_meas_dp_psi",
];

impl Sample {
    /// The sample as its CSV columns, in [`COLUMNS`] order: charts and conditions address a
    /// column by its index.
    #[must_use]
    pub fn values(&self) -> [f64; 33] {
        [
            self.t_s,
            self.pitch_cmd_deg,
            self.yaw_cmd_deg,
            self.pitch_deg,
            self.yaw_deg,
            self.tilt_cmd_deg,
            self.rock_cmd_deg,
            self.tilt_deg,
            self.rock_deg,
            self.tilt_rate_dps,
            self.rock_rate_dps,
            self.tilt_ic_ma,
            self.rock_ic_ma,
            self.tilt_xsv_in,
            self.rock_xsv_in,
            self.tilt_xp_in,
            self.rock_xp_in,
            self.tilt_p1_psi,
            self.tilt_p2_psi,
            self.rock_p1_psi,
            self.rock_p2_psi,
            self.tilt_dp_psi,
            self.rock_dp_psi,
            self.tilt_ps_psi,
            self.rock_ps_psi,
            self.tilt_qs_cis,
            self.rock_qs_cis,
            self.tilt_th_inlbf,
            self.rock_th_inlbf,
            self.tilt_meas_deg,
            self.rock_meas_deg,
            self.tilt_meas_dp_psi,
            self.rock_meas_dp_psi,
        ]
    }

    /// A sample from its CSV columns (the inverse of [`Sample::values`]): what a console on
    /// a remote session reads its newest row as.
    #[must_use]
    pub fn from_values(v: &[f64; 33]) -> Self {
        Self {
            t_s: v[0],
            pitch_cmd_deg: v[1],
            yaw_cmd_deg: v[2],
            pitch_deg: v[3],
            yaw_deg: v[4],
            tilt_cmd_deg: v[5],
            rock_cmd_deg: v[6],
            tilt_deg: v[7],
            rock_deg: v[8],
            tilt_rate_dps: v[9],
            rock_rate_dps: v[10],
            tilt_ic_ma: v[11],
            rock_ic_ma: v[12],
            tilt_xsv_in: v[13],
            rock_xsv_in: v[14],
            tilt_xp_in: v[15],
            rock_xp_in: v[16],
            tilt_p1_psi: v[17],
            tilt_p2_psi: v[18],
            rock_p1_psi: v[19],
            rock_p2_psi: v[20],
            tilt_dp_psi: v[21],
            rock_dp_psi: v[22],
            tilt_ps_psi: v[23],
            rock_ps_psi: v[24],
            tilt_qs_cis: v[25],
            rock_qs_cis: v[26],
            tilt_th_inlbf: v[27],
            rock_th_inlbf: v[28],
            tilt_meas_deg: v[29],
            rock_meas_deg: v[30],
            tilt_meas_dp_psi: v[31],
            rock_meas_dp_psi: v[32],
        }
    }
}

/// The index of a column by its `telemetry.md` name.
#[must_use]
pub fn column(name: &str) -> Option<usize> {
    COLUMNS.iter().position(|c| *c == name)
}

/// A row's values, as [`Sample::values`] gives them.
pub(crate) type Row = [f64; 33];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::telemetry::COLUMNS;

    #[test]
    fn header_is_the_telemetry_spec() {
        // The serialized field names must equal COLUMNS, which must equal telemetry.md.
        let mut w = csv::Writer::from_writer(vec![]);
        w.serialize(Sample::default()).expect("serialize");
        let text = String::from_utf8(w.into_inner().expect("inner")).expect("utf8");
        let header = text.lines().next().expect("header");
        assert_eq!(header, COLUMNS.join(","));
    }
}
