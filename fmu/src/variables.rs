//! The FMU's variables: one table that the C functions read and write by value reference
//! and that `modelDescription.xml` is written from, so the two cannot disagree.

use tvc_core::telemetry::COLUMNS;
use tvc_core::{ControllerKind, SupplyKind};

/// How a variable is typed in FMI 3.0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// `Float64`.
    Float64,
    /// `Int32`.
    Int32,
    /// `Boolean`.
    Boolean,
    /// `Enumeration` of the named type (get and set as Int64).
    Enumeration(&'static str),
}

/// A variable of the FMU.
#[derive(Debug, Clone, Copy)]
pub struct Variable {
    /// Its name in the model description.
    pub name: &'static str,
    /// Its value reference.
    pub vr: u32,
    /// Its type.
    pub ty: Type,
    /// `structuralParameter`, `parameter`, `input`, `output` or `independent`.
    pub causality: &'static str,
    /// `fixed`, `discrete` or `continuous`.
    pub variability: &'static str,
    /// Its unit (one of [`UNITS`]), or none.
    pub unit: Option<&'static str>,
    /// What it is.
    pub description: &'static str,
    /// Its start value as written in the XML (inputs and parameters).
    pub start: Option<&'static str>,
}

/// Value references of the variables the instance reads or writes by name.
#[allow(missing_docs)]
pub mod vr {
    pub const TIME: u32 = 0;
    pub const CONFIGURATION: u32 = 1;
    pub const CONTROLLER: u32 = 2;
    pub const STEP: u32 = 3;
    pub const MOTOR_TIME: u32 = 4;
    pub const TILT_CURRENT: u32 = 10;
    pub const ROCK_CURRENT: u32 = 11;
    pub const PITCH_COMMAND: u32 = 12;
    pub const YAW_COMMAND: u32 = 13;
    pub const TILT_TORQUE_MOTORS: u32 = 14;
    pub const ROCK_TORQUE_MOTORS: u32 = 15;
    pub const PUMP_A_FAILED: u32 = 16;
    pub const PUMP_B_FAILED: u32 = 17;
    pub const SUPPLY: u32 = 18;
    /// Output `k` is telemetry column `k` (column 0, the time, is the independent variable).
    pub const OUTPUT0: u32 = 100;
}

/// The configurations, as the `Configuration` enumeration's items (values from 1).
pub const CONFIGURATIONS: [&str; 3] = ["flight", "pqm1", "pqm1-prime"];

/// The controllers, as the `Controller` enumeration's items (values from 1).
pub const CONTROLLERS: [ControllerKind; 5] = ControllerKind::ALL;

/// The supplies, as the `Supply` enumeration's items (values from 1).
pub const SUPPLIES: [SupplyKind; 3] = SupplyKind::ALL;

/// Units with their SI base: (name, exponents kg m s A rad, factor).
pub const UNITS: [(&str, [i32; 5], f64); 8] = [
    ("s", [0, 0, 1, 0, 0], 1.0),
    ("deg", [0, 0, 0, 0, 1], std::f64::consts::PI / 180.0),
    ("deg/s", [0, 0, -1, 0, 1], std::f64::consts::PI / 180.0),
    ("mA", [0, 0, 0, 1, 0], 1e-3),
    ("in", [0, 1, 0, 0, 0], 0.0254),
    ("psi", [1, -1, -2, 0, 0], 6_894.757_293_168_361),
    ("in3/s", [0, 3, -1, 0, 0], 1.638_706_4e-5),
    ("lbf.in", [1, 2, -2, 0, 0], 0.112_984_829_027_616_7),
];

const PARAMETERS: [Variable; 5] = [
    Variable {
        name: "time",
        vr: vr::TIME,
        ty: Type::Float64,
        causality: "independent",
        variability: "continuous",
        unit: Some("s"),
        description: "Simulated time",
        start: None,
    },
    Variable {
        name: "configuration",
        vr: vr::CONFIGURATION,
        ty: Type::Enumeration("Configuration"),
        causality: "structuralParameter",
        variability: "fixed",
        unit: None,
        description: "The embedded configuration: the flight system or a PQM-1 test stand",
        start: Some("1"),
    },
    Variable {
        name: "controller",
        vr: vr::CONTROLLER,
        ty: Type::Enumeration("Controller"),
        causality: "structuralParameter",
        variability: "fixed",
        unit: None,
        description: "What drives the servovalves: the current inputs (open_loop) or a loop closure unit \
                      following the angle commands",
        start: Some("4"),
    },
    Variable {
        name: "step",
        vr: vr::STEP,
        ty: Type::Float64,
        causality: "parameter",
        variability: "fixed",
        unit: Some("s"),
        description: "The engine's internal integration step (RK4 with the current on a first-order hold)",
        start: Some("0.0002"),
    },
    Variable {
        name: "motor_time",
        vr: vr::MOTOR_TIME,
        ty: Type::Float64,
        causality: "parameter",
        variability: "fixed",
        unit: Some("s"),
        description: "Solid rocket motor burn time at the start (the aerodynamic and ignition torques follow it)",
        start: Some("0"),
    },
];

const INPUTS: [Variable; 9] = [
    input_f64(vr::TILT_CURRENT, "tilt_current", "mA", "Tilt servovalve current (controller = open_loop)"),
    input_f64(vr::ROCK_CURRENT, "rock_current", "mA", "Rock servovalve current (controller = open_loop)"),
    input_f64(vr::PITCH_COMMAND, "pitch_command", "deg", "Pitch angle command to the loop closure unit"),
    input_f64(vr::YAW_COMMAND, "yaw_command", "deg", "Yaw angle command to the loop closure unit"),
    Variable {
        name: "tilt_torque_motors",
        vr: vr::TILT_TORQUE_MOTORS,
        ty: Type::Int32,
        causality: "input",
        variability: "discrete",
        unit: None,
        description: "Torque motors working on the tilt servovalve (0 to 3)",
        start: Some("3"),
    },
    Variable {
        name: "rock_torque_motors",
        vr: vr::ROCK_TORQUE_MOTORS,
        ty: Type::Int32,
        causality: "input",
        variability: "discrete",
        unit: None,
        description: "Torque motors working on the rock servovalve (0 to 3)",
        start: Some("3"),
    },
    Variable {
        name: "pump_a_failed",
        vr: vr::PUMP_A_FAILED,
        ty: Type::Boolean,
        causality: "input",
        variability: "discrete",
        unit: None,
        description: "Pump of supply unit A (tilt's) failed; the selector valve puts tilt on B",
        start: Some("false"),
    },
    Variable {
        name: "pump_b_failed",
        vr: vr::PUMP_B_FAILED,
        ty: Type::Boolean,
        causality: "input",
        variability: "discrete",
        unit: None,
        description: "Pump of supply unit B (rock's) failed; the selector valve puts rock on A",
        start: Some("false"),
    },
    Variable {
        name: "supply",
        vr: vr::SUPPLY,
        ty: Type::Enumeration("Supply"),
        causality: "input",
        variability: "discrete",
        unit: None,
        description: "The hydraulic supply: the configuration's own, flight HPUs or a ground unit",
        start: Some("0"),
    },
];

const fn input_f64(vr: u32, name: &'static str, unit: &'static str, description: &'static str) -> Variable {
    Variable {
        name,
        vr,
        ty: Type::Float64,
        causality: "input",
        variability: "continuous",
        unit: Some(unit),
        description,
        start: Some("0"),
    }
}

/// What each telemetry column is, for the outputs' descriptions.
const OUTPUT_DESCRIPTIONS: [&str; 32] = [
    "Pitch angle command (as the last internal step acted on it)",
    "Yaw angle command (as the last internal step acted on it)",
    "Pitch angle of the nozzle",
    "Yaw angle of the nozzle",
    "Tilt actuator's angle command (last internal step)",
    "Rock actuator's angle command (last internal step)",
    "Tilt angle",
    "Rock angle",
    "Tilt angular rate",
    "Rock angular rate",
    "Tilt servovalve current (as held over the last step)",
    "Rock servovalve current (as held over the last step)",
    "Tilt servovalve spool position",
    "Rock servovalve spool position",
    "Tilt piston position",
    "Rock piston position",
    "Tilt chamber 1 pressure",
    "Tilt chamber 2 pressure",
    "Rock chamber 1 pressure",
    "Rock chamber 2 pressure",
    "Tilt pressure difference P1 - P2",
    "Rock pressure difference P1 - P2",
    "Tilt supply pressure (at the last step)",
    "Rock supply pressure (at the last step)",
    "Tilt supply flow (at the last step)",
    "Rock supply flow (at the last step)",
    "Tilt flexseal hysteresis torque state",
    "Rock flexseal hysteresis torque state",
    "Tilt angle as the loop closure unit last saw it (voted transducers)",
    "Rock angle as the loop closure unit last saw it (voted transducers)",
    "Tilt pressure difference as the loop closure unit last saw it (voted)",
    "Rock pressure difference as the loop closure unit last saw it (voted)",
];

/// A telemetry column's unit, from its name's suffix.
fn column_unit(name: &str) -> &'static str {
    match name.rsplit('_').next() {
        Some("deg") => "deg",
        Some("dps") => "deg/s",
        Some("ma") => "mA",
        Some("in") => "in",
        Some("psi") => "psi",
        Some("cis") => "in3/s",
        Some("inlbf") => "lbf.in",
        _ => "s",
    }
}

/// Every variable, in value-reference order.
#[must_use]
pub fn all() -> Vec<Variable> {
    let mut v: Vec<Variable> = PARAMETERS.iter().chain(INPUTS.iter()).copied().collect();
    for (k, name) in COLUMNS.iter().enumerate().skip(1) {
        v.push(Variable {
            name,
            vr: vr::OUTPUT0 + k as u32,
            ty: Type::Float64,
            causality: "output",
            variability: "continuous",
            unit: Some(column_unit(name)),
            description: OUTPUT_DESCRIPTIONS[k - 1],
            start: None,
        });
    }
    v
}

/// The output's telemetry column for a value reference.
#[must_use]
pub fn output_column(vr: u32) -> Option<usize> {
    let k = vr.checked_sub(vr::OUTPUT0)? as usize;
    (1..COLUMNS.len()).contains(&k).then_some(k)
}
