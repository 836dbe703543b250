//! Parameter sets: every Appendix A value with its unit, loaded from TOML and validated.
//!
//! Values are stored in the thesis' units (per-degree rates included) so a file reads like
//! the appendix; [`crate::model::plant::Plant`] converts once to the radian state.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::diag::{FieldError, FileError, from_toml, short};
use crate::kinds::SupplyKind;

/// The configurations shipped in `assets/params/`, embedded in the binary.
pub const EMBEDDED: [(&str, &str); 3] = [
    ("flight", include_str!("../../assets/params/flight.toml")),
    ("pqm1", include_str!("../../assets/params/pqm1.toml")),
    ("pqm1-prime", include_str!("../../assets/params/pqm1-prime.toml")),
];

/// A whole configuration of the TVC system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Short name (`flight`, `pqm1`, `pqm1-prime`).
    pub name: String,
    /// One line for the operator.
    pub description: String,
    /// Nozzle inertia and moment arm.
    pub nozzle: Nozzle,
    /// Flexseal spring and friction.
    pub flexseal: Flexseal,
    /// Structural compliance between piston and nozzle.
    pub compliance: Compliance,
    /// External torques as functions of motor action time.
    pub torques: Torques,
    /// Actuator piston and chambers.
    pub piston: Piston,
    /// Fluid properties and orifice coefficients.
    pub fluid: Fluid,
    /// Jet-deflector servovalve.
    pub servovalve: Servovalve,
    /// Hydraulic supply.
    pub supply: Supply,
    /// Pitch/yaw to tilt/rock geometry.
    pub axes: Axes,
    /// Loop closure unit settings common to every controller.
    pub lcu: Lcu,
    /// The feedback-linearized controller's design (defaults: docs/assumptions.md).
    #[serde(default)]
    pub flp: Flp,
    /// The nozzle's optional structural mode (off unless a file turns it on).
    #[serde(default)]
    pub structure: Structure,
    /// The overrides these parameters were loaded with (`supply.hpu.flow=300`, from `--set
    /// params.…` or a scenario's `set`), so that a saved run names them and replays on them.
    #[serde(skip)]
    pub set: Vec<String>,
}

/// A flexible mode of the nozzle on its attachment (docs/structural-mode.md): the exit cone,
/// of modal inertia `Jm`, turns by `φ` relative to the part the actuator and the position
/// transducer attach to, through a spring and damper tuned to `frequency` and `damping` with
/// that part held. The thesis suspects such a mode behind the 27 Hz in the measured rock
/// current (Secs 3.7, Ch. 5); the shipped configurations leave it off.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Structure {
    /// Whether the mode is modelled.
    pub enabled: bool,
    /// Frequency of the exit cone with its attachment held, Hz.
    pub frequency: f64,
    /// Damping ratio of the mode.
    pub damping: f64,
    /// Modal inertia Jm, in·lbf·s² (a part of the nozzle inertia J).
    pub modal_inertia: f64,
}

impl Default for Structure {
    fn default() -> Self {
        Self { enabled: false, frequency: 27.0, damping: 0.02, modal_inertia: 20_000.0 }
    }
}

/// How the moment arm L is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MomentArm {
    /// L fixed at `arm_length`.
    Constant,
    /// L(θ) from the attach-point geometry, Eqs 2.11-2.14.
    Geometric,
}

/// Nozzle (Sec 2.1, App. A.1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Nozzle {
    /// Nozzle inertia J, in·lbf·s² (App. A.1: 193,000).
    pub inertia: f64,
    /// Moment arm model.
    pub moment_arm: MomentArm,
    /// Constant moment arm L, in (App. A.1: 53.82 average).
    pub arm_length: f64,
    /// Aft-skirt attach point, radial distance ATY, in (54.5).
    pub aty: f64,
    /// Aft-skirt attach point, axial distance ATX, in (0.7).
    pub atx: f64,
    /// Nozzle attach point, radial distance ARY, in (46.11).
    pub ary: f64,
    /// Nozzle attach point, axial distance ARX, in (51.38).
    pub arx: f64,
}

/// Flexseal friction model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FlexsealModel {
    /// Dahl solid friction, Eq 2.2.
    Dahl,
    /// The older variable damping plus Coulomb model, Eqs 2.4-2.6.
    VariableDamping,
}

/// Flexseal (Sec 2.1.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Flexseal {
    /// Friction model.
    pub model: FlexsealModel,
    /// Spring rate Ks, in·lbf/deg.
    pub spring_rate: f64,
    /// Dahl maximum rate of change sigma, in·lbf/deg (198,000).
    pub dahl_sigma: f64,
    /// Dahl maximum torque Tc, in·lbf (202,000).
    pub dahl_max_torque: f64,
    /// BV1, in·lbf (28,000).
    pub bv1: f64,
    /// BV2, deg²/s² (1.2).
    pub bv2: f64,
    /// BV3, in·lbf·s/deg (12,000).
    pub bv3: f64,
    /// Coulomb torque Tcf, in·lbf (4,000).
    pub coulomb_torque: f64,
    /// Deflection above which BV3 applies, deg (1.2).
    pub damping_switch: f64,
    /// Rate band smoothing Tcf·sgn(rate), deg/s (assumption).
    pub coulomb_rate_band: f64,
}

/// Compliance (Sec 2.1.5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Compliance {
    /// Nozzle stiffness K1, lbf/in (500,000).
    pub k1: f64,
    /// Aft skirt stiffness K3, lbf/in (2,690,000).
    pub k3: f64,
    /// Actuator rod stiffness K4, lbf/in (3,085,000).
    pub k4: f64,
    /// Combined compliance Ke, lbf/in, when measured (test stands: 388,000); otherwise the
    /// series stiffness of K1, K3 and K4.
    #[serde(default)]
    pub ke: Option<f64>,
}

impl Compliance {
    /// Combined compliance Ke, lbf/in: `ke` if given, else `1/(1/K1 + 1/K3 + 1/K4)`.
    #[must_use]
    pub fn ke(&self) -> f64 {
        self.ke.unwrap_or(1.0 / (1.0 / self.k1 + 1.0 / self.k3 + 1.0 / self.k4))
    }
}

/// External torques (Secs 2.1.1-2.1.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Torques {
    /// Whether the motor fires (aero and heat-shield torques act).
    pub motor_firing: bool,
    /// Motor action time at t = 0 of a run, s.
    pub motor_time: f64,
    /// Internal aerotorque rate vs motor time: `[t s, in·lbf/deg]` points.
    pub internal_aero_rate: Vec<[f64; 2]>,
    /// External aerotorque magnitude vs motor time: `[t s, in·lbf]` points.
    pub external_aero: Vec<[f64; 2]>,
    /// Heat-shield torque rate vs motor time: `[t s, in·lbf/deg]` points.
    pub heat_shield_rate: Vec<[f64; 2]>,
    /// Flow-separation pulse peak, in·lbf (3.6e6).
    pub separation_peak: f64,
    /// Pulse start after ignition, s (0.1).
    pub separation_start: f64,
    /// Pulse duration, s (0.1).
    pub separation_duration: f64,
    /// Seed of the pulse direction.
    pub separation_seed: u64,
}

/// Piston and chambers (Sec 2.2, App. A.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Piston {
    /// Piston area Ap, in² (24.6).
    pub area: f64,
    /// Piston mass Mp, lbf·s²/in (0.5208).
    pub mass: f64,
    /// Viscous damping Bfa, lbf·s/in (60).
    pub viscous_damping: f64,
    /// Coulomb friction Fca, lbf (4).
    pub coulomb_friction: f64,
    /// Velocity band smoothing Fca·sgn(v), in/s (assumption).
    pub coulomb_velocity_band: f64,
    /// Total stroke XTS, in (13.358).
    pub total_stroke: f64,
    /// Chamber volume factor for the lines (1.1, Eq 2.18).
    pub line_volume_factor: f64,
}

/// Fluid and orifices (Secs 2.2-2.3, App. A.2).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Bulk modulus beta_e, psi (112,840).
    pub bulk_modulus: f64,
    /// Air entrainment factor AE (0.983).
    pub air_entrainment: f64,
    /// External leakage Cem, cis/psi (0).
    pub external_leakage: f64,
    /// Internal leakage Cim, cis/psi (0.000695).
    pub internal_leakage: f64,
    /// Orifice coefficient CO, in/s/sqrt(psi) (73.9).
    pub orifice_coefficient: f64,
    /// Area gradient WS, in (1.569).
    pub area_gradient: f64,
    /// Line loss RF, psi/cis² (0.0028).
    pub line_loss: f64,
    /// Valve loss ratio FQ (1).
    pub valve_loss_ratio: f64,
    /// Reservoir pressure Pr, psi gauge (0).
    pub reservoir_pressure: f64,
    /// Square-root regularization band, psi (assumption).
    pub orifice_band: f64,
}

/// Servovalve (Sec 2.5, App. A.3).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Servovalve {
    /// First-stage time constant tau, s (0.0025).
    pub time_constant: f64,
    /// Spool drive area A1, in² (0.3068).
    pub drive_area: f64,
    /// Feedback gain Kv1, mA/in (590).
    pub feedback_gain: f64,
    /// First-stage flow gain Kq, cis/mA (0.04).
    pub first_stage_gain: f64,
    /// Number of torque motors NTM (3).
    pub torque_motors: u8,
    /// First-stage flow limit Qs1, cis (0.475).
    pub flow_limit: f64,
    /// First-stage flow threshold Qs2, cis (0.004).
    pub flow_threshold: f64,
    /// Pressure coefficient Qx0, cis/in (10.68).
    pub pressure_coefficient: f64,
    /// Spool limit XSL, in (0.063).
    pub spool_limit: f64,
}

/// A pump unit's pressure-flow line (Sec 2.4).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PumpUnit {
    /// Regulated pressure P0 = PG, psi.
    pub pressure: f64,
    /// Flow QG up to which pressure holds, cis.
    pub flow: f64,
    /// Droop slope SPQ beyond QG, psi/cis (negative).
    pub droop: f64,
}

/// The accumulator cart (Sec 3.7).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Accumulator {
    /// Source pressure, psi (3800).
    pub pressure: f64,
}

/// Hydraulic supply (Sec 2.4).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Supply {
    /// The supply at start.
    pub kind: SupplyKind,
    /// Pilot flow Q+, cis, drawn from each unit.
    pub pilot_flow: f64,
    /// Pressure decay with both pumps failed, psi/s (10,000).
    pub failed_decay_rate: f64,
    /// Supply pressure below which the console raises an alarm, psi (assumption).
    pub alarm_pressure: f64,
    /// Flight hydraulic power unit.
    pub hpu: PumpUnit,
    /// Ground hydraulic unit.
    pub ghu: PumpUnit,
    /// Ground unit with accumulator.
    pub accumulator: Accumulator,
}

/// Axis geometry (model decisions, "Two axes").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// Rotation phi from pitch/yaw to tilt/rock, deg (45).
    pub rotation: f64,
}

/// Loop closure unit settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lcu {
    /// Servovalve current limit, mA (60, assumption).
    pub current_limit: f64,
    /// Gain of the plain proportional loop, mA/deg.
    pub proportional_gain: f64,
    /// Apparent flexseal stiffness increase for small motions Kfdg (Eq 3.1), in·lbf/deg:
    /// used by the linear model and the feedback-linearized controller.
    pub kfdg: f64,
    /// ILCU loop gain, mA/deg (tuned, docs/controllers.md).
    pub ilcu_gain: f64,
    /// ILCU feedback lead zero damping (the thesis writes 0.05, docs/controllers.md).
    pub ilcu_lead_zero_damping: f64,
    /// FLCU inner (dynamic pressure feedback) gain, mA/psi (tuned).
    pub flcu_inner_gain: f64,
    /// FLCU outer (position) gain, mA/deg (tuned).
    pub flcu_outer_gain: f64,
    /// Time over which the current is blended from the old controller to the new, s.
    pub transfer_time: f64,
    /// The controller a console opens on (scenarios name their own): the ILCU on the PQM-1
    /// Pathfinder stand, whose tests ran on it (Sec 2.6), the FLCU elsewhere.
    #[serde(default = "flcu")]
    pub default_controller: crate::ControllerKind,
}

/// The feedback-linearized controller's design (docs/controllers.md): sample time, the
/// LQR's weights (Bryson's rule: the size of each quantity that costs as much as the others)
/// and the Kalman filter's noise levels, which set how fast it estimates the torque.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Flp {
    /// Sample time, s.
    pub sample_time: f64,
    /// Angle error weight, deg.
    pub angle_weight: f64,
    /// Angle rate weight, deg/s.
    pub rate_weight: f64,
    /// Current weight, mA.
    pub current_weight: f64,
    /// Process noise on the current, mA (the flow gain's uncertainty as current).
    pub current_noise: f64,
    /// External torque random walk, in·lbf/√s.
    pub torque_noise: f64,
    /// Angle measurement noise, deg.
    pub angle_noise: f64,
    /// Load pressure measurement noise, psi.
    pub pressure_noise: f64,
}

impl Default for Flp {
    fn default() -> Self {
        Self {
            sample_time: 200e-6,
            angle_weight: 0.1,
            rate_weight: 8.0,
            current_weight: 60.0,
            current_noise: 1.0,
            torque_noise: 2e5,
            angle_noise: 0.001,
            pressure_noise: 5.0,
        }
    }
}

fn flcu() -> crate::ControllerKind {
    crate::ControllerKind::Flcu
}

impl Params {
    /// Parse and validate a parameter file's text; `file` names it in errors.
    ///
    /// # Errors
    /// Syntax, type, missing or unknown fields, and values out of their physical range.
    pub fn from_toml_str(file: &Path, text: &str) -> Result<Self, FileError> {
        let params: Params = from_toml(file, text)?;
        params.validate().map_err(|e| e.in_file(file, text))?;
        Ok(params)
    }

    /// Load and validate a parameter file.
    ///
    /// # Errors
    /// The file cannot be read, or [`Params::from_toml_str`] fails.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        Self::from_toml_str(path, &crate::diag::read_file(path)?)
    }

    /// One of the embedded configurations by name (`flight`, `pqm1`, `pqm1-prime`).
    ///
    /// # Errors
    /// The name is not one of [`EMBEDDED`].
    pub fn embedded(name: &str) -> Result<Self, FileError> {
        let Some((_, text)) = EMBEDDED.iter().find(|(n, _)| *n == name) else {
            let known: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
            return Err(FileError {
                file: name.into(),
                line: None,
                field: String::new(),
                message: format!("no embedded configuration `{name}` (known: {})", known.join(", ")),
            });
        };
        Self::from_toml_str(Path::new(&format!("<embedded {name}>")), text)
    }

    /// [`Params::resolve`] with `--set` overrides of its fields (`supply.hpu.max_flow=300`):
    /// the file as written, then with them, through the same checks.
    ///
    /// # Errors
    /// As [`Params::resolve`], an override that does not fit, or a value out of its range
    /// (the field and the limit named, with the overrides).
    pub fn resolve_with(
        name_or_path: &str,
        relative_to: Option<&Path>,
        overrides: &[crate::diag::overrides::Override],
    ) -> Result<Self, FileError> {
        let as_written = Self::resolve(name_or_path, relative_to)?;
        if overrides.is_empty() {
            return Ok(as_written);
        }
        let (file, text) = match EMBEDDED.iter().find(|(n, _)| *n == name_or_path) {
            Some((n, text)) => (PathBuf::from(format!("<embedded {n}>")), (*text).to_string()),
            None => {
                let p = Path::new(name_or_path);
                let p = match relative_to {
                    Some(base) if p.is_relative() => base.join(p),
                    _ => p.to_path_buf(),
                };
                let text = crate::diag::read_file(&p)?;
                (p, text)
            }
        };
        let given = overrides.iter().map(|o| format!("params.{o}")).collect::<Vec<_>>().join(" ");
        let text = crate::diag::overrides::apply_all(&text, overrides).map_err(|(field, message)| FileError {
            file: file.clone(),
            line: None,
            field,
            message,
        })?;
        let mut params = Self::from_toml_str(&file, &text).map_err(|e| FileError {
            line: None,
            message: format!("{} (with --set {given})", e.message),
            ..e
        })?;
        params.set = overrides.iter().map(ToString::to_string).collect();
        Ok(params)
    }

    /// A configuration named either as an embedded name or as a path to a TOML file.
    ///
    /// # Errors
    /// As [`Params::embedded`] or [`Params::load`].
    pub fn resolve(name_or_path: &str, relative_to: Option<&Path>) -> Result<Self, FileError> {
        if EMBEDDED.iter().any(|(n, _)| *n == name_or_path) {
            return Self::embedded(name_or_path);
        }
        let p = Path::new(name_or_path);
        let p = match relative_to {
            Some(base) if p.is_relative() => base.join(p),
            _ => p.to_path_buf(),
        };
        if !p.exists() {
            let names: Vec<&str> = EMBEDDED.iter().map(|(n, _)| *n).collect();
            let hint = match EMBEDDED.iter().find(|(n, _)| n.eq_ignore_ascii_case(name_or_path)) {
                Some((n, _)) => format!("no such file; did you mean the embedded configuration `{n}`?"),
                None => format!("no such file, and not an embedded configuration ({})", names.join(", ")),
            };
            return Err(FileError { file: p, line: None, field: String::new(), message: hint });
        }
        Self::load(&p)
    }

    /// Check every value against its physical range.
    ///
    /// # Errors
    /// The first field that is non-finite or out of range.
    pub fn validate(&self) -> Result<(), FieldError> {
        let mut v = Validator::default();
        // Section by section, in the file's order: the first field out of range is the one told.
        check_nozzle(&mut v, &self.nozzle);
        check_flexseal(&mut v, &self.flexseal);
        check_compliance(&mut v, &self.compliance);
        check_torques(&mut v, &self.torques);
        check_piston(&mut v, &self.piston);
        check_fluid(&mut v, &self.fluid);
        check_servovalve(&mut v, &self.servovalve);
        check_supply(&mut v, &self.supply);
        check_axes_and_gains(&mut v, &self.axes, &self.lcu);
        check_flp(&mut v, &self.flp);
        check_structure(&mut v, &self.structure, self.nozzle.inertia);
        v.range("lcu.transfer_time", self.lcu.transfer_time, 0.0, 10.0);
        v.finish()
    }
}

/// The nozzle: inertia and the actuator attachment geometry.
fn check_nozzle(v: &mut Validator, n: &Nozzle) {
    v.range("nozzle.inertia", n.inertia, 1.0, 1e8);
    v.range("nozzle.arm_length", n.arm_length, 1.0, 500.0);
    for (f, x) in [("nozzle.aty", n.aty), ("nozzle.ary", n.ary), ("nozzle.arx", n.arx)] {
        v.range(f, x, 0.01, 500.0);
    }
    v.range("nozzle.atx", n.atx, -500.0, 500.0);
    if n.aty <= n.ary {
        v.fail("nozzle.aty", "must exceed nozzle.ary (the actuator would have no length)");
    }
}

/// The flexseal: spring, Dahl friction and damping.
fn check_flexseal(v: &mut Validator, f: &Flexseal) {
    v.range("flexseal.spring_rate", f.spring_rate, 0.0, 1e8);
    v.range("flexseal.dahl_sigma", f.dahl_sigma, 0.0, 1e9);
    v.range("flexseal.dahl_max_torque", f.dahl_max_torque, 1.0, 1e9);
    v.range("flexseal.bv1", f.bv1, 0.0, 1e8);
    v.range("flexseal.bv2", f.bv2, 1e-6, 1e6);
    v.range("flexseal.bv3", f.bv3, 0.0, 1e8);
    v.range("flexseal.coulomb_torque", f.coulomb_torque, 0.0, 1e8);
    v.range("flexseal.damping_switch", f.damping_switch, 0.0, 30.0);
    v.range("flexseal.coulomb_rate_band", f.coulomb_rate_band, 1e-6, 10.0);
}

/// The structural compliances.
fn check_compliance(v: &mut Validator, c: &Compliance) {
    for (name, k) in [("compliance.k1", c.k1), ("compliance.k3", c.k3), ("compliance.k4", c.k4)] {
        v.range(name, k, 1.0, 1e10);
    }
    if let Some(ke) = c.ke {
        v.range("compliance.ke", ke, 1.0, 1e10);
    }
}

/// The disturbance torques' profiles and the motor time.
fn check_torques(v: &mut Validator, t: &Torques) {
    v.range("torques.motor_time", t.motor_time, 0.0, 1000.0);
    v.profile("torques.internal_aero_rate", &t.internal_aero_rate);
    v.profile("torques.external_aero", &t.external_aero);
    v.profile("torques.heat_shield_rate", &t.heat_shield_rate);
    v.range("torques.separation_peak", t.separation_peak, 0.0, 1e8);
    v.range("torques.separation_start", t.separation_start, 0.0, 100.0);
    v.range("torques.separation_duration", t.separation_duration, 1e-4, 100.0);
}

/// The piston.
fn check_piston(v: &mut Validator, p: &Piston) {
    v.range("piston.area", p.area, 0.01, 1000.0);
    v.range("piston.mass", p.mass, 1e-4, 1000.0);
    v.range("piston.viscous_damping", p.viscous_damping, 0.0, 1e6);
    v.range("piston.coulomb_friction", p.coulomb_friction, 0.0, 1e5);
    v.range("piston.coulomb_velocity_band", p.coulomb_velocity_band, 1e-6, 10.0);
    v.range("piston.total_stroke", p.total_stroke, 0.01, 100.0);
    v.range("piston.line_volume_factor", p.line_volume_factor, 1.0001, 10.0);
}

/// The fluid and the orifices.
fn check_fluid(v: &mut Validator, fl: &Fluid) {
    v.range("fluid.bulk_modulus", fl.bulk_modulus, 1000.0, 1e7);
    v.range("fluid.air_entrainment", fl.air_entrainment, 0.01, 1.0);
    v.range("fluid.external_leakage", fl.external_leakage, 0.0, 1.0);
    v.range("fluid.internal_leakage", fl.internal_leakage, 0.0, 1.0);
    v.range("fluid.orifice_coefficient", fl.orifice_coefficient, 0.01, 1e4);
    v.range("fluid.area_gradient", fl.area_gradient, 0.001, 100.0);
    v.range("fluid.line_loss", fl.line_loss, 0.0, 1.0);
    v.range("fluid.valve_loss_ratio", fl.valve_loss_ratio, 0.01, 1.0);
    v.range("fluid.reservoir_pressure", fl.reservoir_pressure, 0.0, 1000.0);
    v.range("fluid.orifice_band", fl.orifice_band, 1e-3, 500.0);
}

/// The servovalve, and its torque motors.
fn check_servovalve(v: &mut Validator, s: &Servovalve) {
    v.range("servovalve.time_constant", s.time_constant, 1e-5, 1.0);
    v.range("servovalve.drive_area", s.drive_area, 1e-3, 10.0);
    v.range("servovalve.feedback_gain", s.feedback_gain, 0.0, 1e5);
    v.range("servovalve.first_stage_gain", s.first_stage_gain, 1e-6, 10.0);
    if s.torque_motors > 3 {
        v.fail("servovalve.torque_motors", format!("{} torque motors: the servovalve has at most 3", s.torque_motors));
    }
    v.range("servovalve.flow_limit", s.flow_limit, 1e-4, 100.0);
    v.range("servovalve.flow_threshold", s.flow_threshold, 0.0, 100.0);
    if s.flow_threshold >= s.flow_limit {
        v.fail("servovalve.flow_threshold", "must be below servovalve.flow_limit");
    }
    v.range("servovalve.pressure_coefficient", s.pressure_coefficient, 0.0, 1e4);
    v.range("servovalve.spool_limit", s.spool_limit, 1e-4, 1.0);
}

/// The hydraulic supply: HPU, GHU and accumulator.
fn check_supply(v: &mut Validator, su: &Supply) {
    v.range("supply.pilot_flow", su.pilot_flow, 0.0, 1000.0);
    v.range("supply.failed_decay_rate", su.failed_decay_rate, 1.0, 1e7);
    v.range("supply.alarm_pressure", su.alarm_pressure, 0.0, 20000.0);
    for (name, u) in [("supply.hpu", su.hpu), ("supply.ghu", su.ghu)] {
        v.range(&format!("{name}.pressure"), u.pressure, 100.0, 20000.0);
        v.range(&format!("{name}.flow"), u.flow, 0.1, 1e5);
        v.range(&format!("{name}.droop"), u.droop, -1e6, -1e-6);
    }
    v.range("supply.accumulator.pressure", su.accumulator.pressure, 100.0, 20000.0);
}

/// The axes' rotation and the loop closure units' gains.
fn check_axes_and_gains(v: &mut Validator, axes: &Axes, lcu: &Lcu) {
    v.range("axes.rotation", axes.rotation, -180.0, 180.0);
    v.range("lcu.current_limit", lcu.current_limit, 0.1, 1000.0);
    v.range("lcu.proportional_gain", lcu.proportional_gain, 0.0, 1e4);
    v.range("lcu.kfdg", lcu.kfdg, 0.0, 1e8);
    v.range("lcu.ilcu_gain", lcu.ilcu_gain, 0.0, 1e5);
    v.range("lcu.ilcu_lead_zero_damping", lcu.ilcu_lead_zero_damping, 0.0, 5.0);
    v.range("lcu.flcu_inner_gain", lcu.flcu_inner_gain, 0.0, 1e3);
    v.range("lcu.flcu_outer_gain", lcu.flcu_outer_gain, 0.0, 1e5);
}

/// The feedback-linearized pole placement's design weights and noises.
fn check_flp(v: &mut Validator, f: &Flp) {
    v.range("flp.sample_time", f.sample_time, 1e-6, 0.01);
    v.range("flp.angle_weight", f.angle_weight, 1e-6, 100.0);
    v.range("flp.rate_weight", f.rate_weight, 1e-3, 1e6);
    v.range("flp.current_weight", f.current_weight, 1e-3, 1e4);
    v.range("flp.current_noise", f.current_noise, 1e-6, 1e4);
    v.range("flp.torque_noise", f.torque_noise, 1e-3, 1e12);
    v.range("flp.angle_noise", f.angle_noise, 1e-9, 10.0);
    v.range("flp.pressure_noise", f.pressure_noise, 1e-6, 1e4);
}

/// The nozzle's structural mode (its cone a part of the nozzle's inertia).
fn check_structure(v: &mut Validator, st: &Structure, nozzle_inertia: f64) {
    v.range("structure.frequency", st.frequency, 0.1, 10_000.0);
    v.range("structure.damping", st.damping, 0.0, 10.0);
    v.range("structure.modal_inertia", st.modal_inertia, 1e-3, 1e9);
    if st.enabled {
        // The cone is a part of the nozzle: what is left must still turn.
        v.range("structure.modal_inertia", st.modal_inertia, 1e-3, 0.99 * nozzle_inertia);
    }
}

/// Collects the first range failure.
#[derive(Default)]
struct Validator {
    error: Option<FieldError>,
}

impl Validator {
    fn fail(&mut self, field: &str, message: impl Into<String>) {
        if self.error.is_none() {
            self.error = Some(FieldError::new(field, message));
        }
    }

    fn range(&mut self, field: &str, x: f64, lo: f64, hi: f64) {
        if !x.is_finite() {
            self.fail(field, format!("{} is not a finite number", short(x)));
        } else if x < lo || x > hi {
            self.fail(field, format!("{} is outside the sane range [{}, {}]", short(x), short(lo), short(hi)));
        }
    }

    fn profile(&mut self, field: &str, points: &[[f64; 2]]) {
        if points.is_empty() {
            self.fail(field, "needs at least one [time, value] point");
        }
        for (i, w) in points.windows(2).enumerate() {
            if w[1][0] <= w[0][0] {
                self.fail(
                    field,
                    format!("times must increase: point {} ({} s) is not after point {i}", i + 1, w[1][0]),
                );
            }
        }
        if points.iter().flatten().any(|x| !x.is_finite()) {
            self.fail(field, "every point must be finite");
        }
    }

    fn finish(self) -> Result<(), FieldError> {
        self.error.map_or(Ok(()), Err)
    }
}
