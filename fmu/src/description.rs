//! `modelDescription.xml`, written from the variable table.

use std::fmt::Write as _;

use tvc_core::Params;
use tvc_core::command_rule::gimbal_limit;

use crate::variables::{self, CONFIGURATIONS, CONTROLLERS, SUPPLIES, Type, UNITS, vr};

/// The model's name and its binary's name in the FMU.
pub const MODEL_NAME: &str = "tvc-plant";
/// The shared library's name (without `.so`) under `binaries/x86_64-linux/`.
pub const MODEL_IDENTIFIER: &str = "tvc_plant";
/// Ties an FMU's description to its binary: `fmi3Instantiate*` refuses any other.
pub const INSTANTIATION_TOKEN: &str = "{6c1f2d0e-7a4b-4c55-9e0d-tvc-plant-0001}";

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The widest input ranges of the configurations: the gimbal limit (deg) and the current
/// limit (mA). An instance holds its own configuration's, which may be narrower.
#[must_use]
pub fn input_limits() -> (f64, f64) {
    CONFIGURATIONS.iter().fold((0.0, 0.0), |(g, c), name| {
        let p = Params::embedded(name).expect("the embedded configurations load");
        (f64::max(g, gimbal_limit(&p)), f64::max(c, p.lcu.current_limit))
    })
}

/// The whole model description.
#[must_use]
pub fn model_description() -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{MODEL_NAME}" instantiationToken="{INSTANTIATION_TOKEN}" description="Titan IV SRMU two-axis electrohydraulic thrust vector control: nonlinear nozzle, flexseal, actuators, jet-deflector servovalves and hydraulic supply (after Jung, MIT 1993), stepped by the tvc engine" generationTool="tvc-fmu {}" version="{}" license="MIT OR Apache-2.0" variableNamingConvention="flat">"#,
        env!("CARGO_PKG_VERSION"),
        env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{MODEL_IDENTIFIER}" canHandleVariableCommunicationStepSize="true" canReturnEarlyAfterIntermediateUpdate="false" canGetAndSetFMUState="false" canSerializeFMUState="false" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" hasEventMode="false"/>"#,
    );
    unit_definitions(&mut x);
    type_definitions(&mut x);
    let _ = writeln!(x, r#"  <DefaultExperiment startTime="0" stopTime="2" stepSize="0.001"/>"#);
    let all = variables::all();
    model_variables(&mut x, &all);
    model_structure(&mut x, &all);
    x.push_str("</fmiModelDescription>\n");
    x
}

/// The units the variables are in, each by its SI base units and factor.
fn unit_definitions(x: &mut String) {
    x.push_str("  <UnitDefinitions>\n");
    for (name, [kg, m, s, a, rad], factor) in UNITS {
        let mut base = String::new();
        for (sym, e) in [("kg", kg), ("m", m), ("s", s), ("A", a), ("rad", rad)] {
            if e != 0 {
                let _ = write!(base, r#" {sym}="{e}""#);
            }
        }
        if factor != 1.0 {
            let _ = write!(base, r#" factor="{factor:e}""#);
        }
        let _ = writeln!(x, r#"    <Unit name="{}"><BaseUnit{base}/></Unit>"#, escape(name));
    }
    x.push_str("  </UnitDefinitions>\n");
}

/// The enumerations: configuration, controller and supply.
fn type_definitions(x: &mut String) {
    x.push_str("  <TypeDefinitions>\n");
    let enumeration = |x: &mut String, name: &str, description: &str, items: &[(&str, i64, &str)]| {
        let _ = writeln!(x, r#"    <EnumerationType name="{name}" description="{description}">"#);
        for (item, value, d) in items {
            let _ = writeln!(x, r#"      <Item name="{item}" value="{value}" description="{}"/>"#, escape(d));
        }
        x.push_str("    </EnumerationType>\n");
    };
    let configs: Vec<(&str, i64, &str)> = CONFIGURATIONS
        .iter()
        .zip(1..)
        .map(|(n, v)| {
            let d = match *n {
                "flight" => "The flight system: two HPUs with the selector valve, flight loads",
                "pqm1" => "The PQM-1 test stand",
                _ => "The PQM-1 test stand as modified (PQM-1')",
            };
            (*n, v, d)
        })
        .collect();
    enumeration(x, "Configuration", "The embedded configurations", &configs);
    let controllers: Vec<(&str, i64, &str)> = CONTROLLERS
        .iter()
        .zip(1..)
        .map(|(k, v)| {
            let d = match k.name() {
                "open_loop" => "No loop closure: the current inputs drive the servovalves",
                "proportional" => "The proportional smoke-test loop",
                "ilcu" => "The inner loop closure unit (position loop)",
                "flcu" => "The flight loop closure unit (pressure and position loops)",
                _ => "Feedback-linearized pole placement with a disturbance observer",
            };
            (k.name(), v, d)
        })
        .collect();
    enumeration(x, "Controller", "What drives the servovalves", &controllers);
    let mut supplies: Vec<(&str, i64, &str)> = vec![("as_configured", 0, "The configuration's own supply")];
    supplies.extend(SUPPLIES.iter().zip(1..).map(|(k, v)| {
        let d = match k.name() {
            "hpu" => "Two flight hydraulic power units, one per actuator, with the selector valve",
            "ghu" => "Two ground hydraulic units without accumulator",
            _ => "One ground unit with accumulator: a single source, unlimited flow",
        };
        (k.name(), v, d)
    }));
    enumeration(x, "Supply", "The hydraulic supply", &supplies);
    x.push_str("  </TypeDefinitions>\n");
}

/// Every variable with its type, unit, causality, variability, range and start.
fn model_variables(x: &mut String, all: &[variables::Variable]) {
    x.push_str("  <ModelVariables>\n");
    let (gimbal, current) = input_limits();
    for v in all {
        let (tag, declared) = match v.ty {
            Type::Float64 => ("Float64", String::new()),
            Type::Int32 => ("Int32", String::new()),
            Type::Boolean => ("Boolean", String::new()),
            Type::Enumeration(t) => ("Enumeration", format!(r#" declaredType="{t}""#)),
        };
        let unit = v.unit.map_or(String::new(), |u| format!(r#" unit="{}""#, escape(u)));
        let start = v.start.map_or(String::new(), |s| format!(r#" start="{s}""#));
        let min_max = match v.vr {
            vr::TILT_TORQUE_MOTORS | vr::ROCK_TORQUE_MOTORS => r#" min="0" max="3""#.to_string(),
            vr::PITCH_COMMAND | vr::YAW_COMMAND => format!(r#" min="{}" max="{gimbal}""#, -gimbal),
            vr::TILT_CURRENT | vr::ROCK_CURRENT => format!(r#" min="{}" max="{current}""#, -current),
            _ => String::new(),
        };
        let _ = writeln!(
            x,
            r#"    <{tag} name="{}" valueReference="{}" description="{}" causality="{}" variability="{}"{declared}{unit}{min_max}{start}/>"#,
            v.name,
            v.vr,
            escape(v.description),
            v.causality,
            v.variability,
        );
    }
    x.push_str("  </ModelVariables>\n");
}

/// The outputs and initial unknowns.
fn model_structure(x: &mut String, all: &[variables::Variable]) {
    x.push_str("  <ModelStructure>\n");
    // An output is the state at the communication point: no input reaches it before the
    // next `doStep` (no direct feedthrough), so it depends on none.
    for v in all.iter().filter(|v| v.causality == "output") {
        let _ = writeln!(x, r#"    <Output valueReference="{}" dependencies=""/>"#, v.vr);
    }
    for v in all.iter().filter(|v| v.causality == "output") {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{}"/>"#, v.vr);
    }
    x.push_str("  </ModelStructure>\n");
}
