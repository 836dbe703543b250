//! The FMU's instance against the engine of a scenario, and its C functions' refusals.

#![allow(unsafe_code)] // the C functions are what is under test

use std::ffi::c_void;
use std::path::Path;

use tvc_core::Scenario;
use tvc_core::telemetry::COLUMNS;
use tvc_plant::description::{INSTANTIATION_TOKEN, model_description};
use tvc_plant::instance::Instance;
use tvc_plant::variables::{self, vr};
use tvc_plant::{ERROR, OK};

/// The columns that are the plant's state at a communication point (the others are the
/// last internal step's: commands, currents, supply readings, votes).
const STATES: [&str; 18] = [
    "pitch_deg",
    "yaw_deg",
    "tilt_deg",
    "rock_deg",
    "tilt_rate_dps",
    "rock_rate_dps",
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
    "tilt_th_inlbf",
    "rock_th_inlbf",
];

fn scenario(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/scenarios").join(format!("{name}.toml"));
    Scenario::load(&path).expect("a shipped scenario loads")
}

/// The pump-failure scenario through the FMU: its square command and faults as inputs held
/// over 1 ms communication steps; every state equal, bit for bit, to the scenario's run.
#[test]
fn the_instance_steps_the_states_of_the_scenario() {
    let s = scenario("pump-failure");
    let mut engine = s.engine();
    let mut expected = Vec::new();
    let h = 1e-3;
    let n = (s.duration / h).round() as usize;
    let mut fmu = Instance::default();
    fmu.set_int(vr::CONTROLLER, 2).expect("proportional is controller 2");
    fmu.set_f64(vr::MOTOR_TIME, 20.0).expect("a parameter before initialization");
    fmu.enter_initialization(0.0).expect("enters");
    fmu.exit_initialization().expect("builds the engine");
    for k in 0..n {
        let t = k as f64 * h;
        // The scenario's events (square from 0.1 s, pump A at 0.6 s, rock 2 motors at 1.4 s)
        // as the FMU's inputs.
        engine.run_until(t).expect("runs");
        expected.push(engine.sample(t));
        let command = match &s.events[1] {
            (t0, tvc_core::Event::Command { waveform, .. }) if t >= *t0 - 1e-9 => waveform.value(t),
            _ => 0.0,
        };
        fmu.set_f64(vr::PITCH_COMMAND, command).expect("an input");
        fmu.set_int(vr::PUMP_A_FAILED, i64::from(t >= 0.6 - 1e-9)).expect("an input");
        fmu.set_int(vr::ROCK_TORQUE_MOTORS, if t >= 1.4 - 1e-9 { 2 } else { 3 }).expect("an input");
        let got: Vec<f64> =
            (0..COLUMNS.len() as u32).skip(1).map(|c| fmu.get_f64(vr::OUTPUT0 + c).expect("an output")).collect();
        for name in STATES {
            let i = tvc_core::telemetry::column(name).expect("a column");
            let want = expected[k].values()[i];
            assert_eq!(got[i - 1].to_bits(), want.to_bits(), "{name} at {t} s: {} against {want}", got[i - 1]);
        }
        fmu.do_step(t, h).expect("steps");
    }
}

#[test]
fn bad_values_are_refused_with_the_reason() {
    let mut fmu = Instance::default();
    assert!(fmu.set_int(vr::TILT_TORQUE_MOTORS, 4).expect_err("refused").contains("0 to 3"));
    assert!(fmu.set_int(vr::CONFIGURATION, 9).expect_err("refused").contains("configuration = 9"));
    assert!(fmu.set_f64(vr::PITCH_COMMAND, f64::NAN).expect_err("refused").contains("not a finite number"));
    fmu.set_f64(vr::STEP, 0.01).expect("set before initialization");
    fmu.enter_initialization(0.0).expect("enters");
    assert!(fmu.exit_initialization().expect_err("refused").contains("step = 0.01 s"));
    let mut fmu = Instance::default();
    assert!(fmu.do_step(0.0, 1e-3).expect_err("refused").contains("step mode"));
    fmu.enter_initialization(0.0).expect("enters");
    fmu.exit_initialization().expect("builds");
    assert!(fmu.set_f64(vr::STEP, 1e-4).expect_err("refused").contains("before the end of initialization"));
    assert!(fmu.do_step(0.5, 1e-3).expect_err("refused").contains("the FMU is at 0 s"));
}

/// An instance through the C function, as an importer makes one (no logger).
fn instantiate(token: &std::ffi::CStr) -> *mut c_void {
    unsafe {
        tvc_plant::fmi3InstantiateCoSimulation(
            c"x".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            None,
            std::ptr::null(),
        )
    }
}

#[test]
fn the_c_functions_check_the_token_and_the_counts() {
    unsafe {
        assert!(instantiate(c"{not-this-one}").is_null());
        let token = std::ffi::CString::new(INSTANTIATION_TOKEN).expect("no NUL");
        let i = instantiate(&token);
        assert!(!i.is_null());
        let refs = [vr::OUTPUT0 + 3, vr::TIME];
        let mut out = [f64::NAN; 2];
        assert_eq!(tvc_plant::fmi3GetFloat64(i, refs.as_ptr(), 2, out.as_mut_ptr(), 1), ERROR);
        assert_eq!(tvc_plant::fmi3GetFloat64(i, refs.as_ptr(), 2, out.as_mut_ptr(), 2), OK);
        assert_eq!(out, [0.0, 0.0]);
        assert_eq!(tvc_plant::fmi3EnterInitializationMode(i, false, 0.0, 0.0, false, 0.0), OK);
        assert_eq!(tvc_plant::fmi3ExitInitializationMode(i), OK);
        let (mut a, mut b, mut c, mut last) = (true, true, true, 0.0);
        assert_eq!(tvc_plant::fmi3DoStep(i, 0.0, 1e-3, false, &mut a, &mut b, &mut c, &mut last), OK);
        assert!(!a && !b && !c && (last - 1e-3).abs() < 1e-12);
        assert_eq!(tvc_plant::fmi3GetClock(i, refs.as_ptr(), 0, std::ptr::null_mut()), ERROR);
        tvc_plant::fmi3FreeInstance(i);
    }
}

#[test]
fn the_description_has_every_variable_with_its_unit() {
    let xml = model_description();
    assert!(xml.contains(r#"fmiVersion="3.0""#) && xml.contains(INSTANTIATION_TOKEN));
    for v in variables::all() {
        assert!(xml.contains(&format!(r#"name="{}" valueReference="{}""#, v.name, v.vr)), "{}", v.name);
        if let Some(u) = v.unit {
            assert!(xml.contains(&format!(r#"<Unit name="{u}">"#)), "unit {u}");
        }
    }
    let outputs = variables::all().iter().filter(|v| v.causality == "output").count();
    assert_eq!(outputs, COLUMNS.len() - 1);
    assert_eq!(xml.matches("<Output ").count(), outputs);
}

/// The value of the XML attribute `name` on a line of the description.
fn attribute<'a>(line: &'a str, name: &str) -> Option<&'a str> {
    let start = line.find(&format!(" {name}=\""))? + name.len() + 3;
    line[start..].split('"').next()
}

/// Every start value the description declares is the value a fresh instance reads back:
/// an importer that trusts the XML starts where the instance does.
#[test]
fn every_declared_start_value_is_what_the_instance_starts_with() {
    let xml = model_description();
    let mut checked = 0;
    for line in xml.lines().filter(|l| l.contains(" valueReference=") && l.contains(" start=")) {
        let tag = line.trim_start().trim_start_matches('<').split(' ').next().expect("a tag");
        let (name, start) = (attribute(line, "name").expect("a name"), attribute(line, "start").expect("a start"));
        let reference: u32 = attribute(line, "valueReference").expect("a reference").parse().expect("a number");
        let mut fmu = Instance::default();
        match tag {
            "Float64" => {
                let declared: f64 = start.parse().expect("a number");
                assert_eq!(fmu.get_f64(reference).expect("readable"), declared, "{name}");
            }
            "Boolean" => assert_eq!(fmu.get_int(reference).expect("readable") != 0, start == "true", "{name}"),
            _ => assert_eq!(fmu.get_int(reference).expect("readable").to_string(), start, "{name}"),
        }
        checked += 1;
    }
    assert_eq!(checked, variables::all().iter().filter(|v| v.start.is_some()).count());
}

/// A communication step of a fraction of an internal step is refused (it would end off its
/// point, and the error would grow step after step); whole steps land on the point exactly.
#[test]
fn a_communication_step_is_a_whole_number_of_internal_steps() {
    let mut fmu = Instance::default();
    fmu.enter_initialization(0.0).expect("enters");
    fmu.exit_initialization().expect("builds");
    let why = fmu.do_step(0.0, 2.5e-4).expect_err("refused");
    assert!(why.contains("not a whole number of internal steps of 0.0002 s"), "{why}");
    let mut t = 0.0;
    for _ in 0..37 {
        let reached = fmu.do_step(t, 6e-4).expect("three internal steps");
        t += 6e-4;
        assert!((reached - t).abs() < 1e-12, "reached {reached} s at the point {t} s");
    }
    let mut fmu = Instance::default();
    fmu.set_f64(vr::STEP, 1e-4).expect("a parameter before initialization");
    fmu.enter_initialization(0.0).expect("enters");
    fmu.exit_initialization().expect("builds");
    assert!((fmu.do_step(0.0, 2.5e-4).expect_err("2.5 steps of 100 µs")).contains("0.0001 s"));
}

/// The inputs are the consoles' commands: beyond the gimbal or current limit refused with the
/// limit named, the declared `min`/`max` the widest any configuration allows.
#[test]
fn inputs_beyond_their_limits_are_refused_and_declared() {
    let mut fmu = Instance::default();
    let why = fmu.set_f64(vr::PITCH_COMMAND, 99.0).expect_err("refused");
    assert!(why.contains("pitch_command = 99 deg") && why.contains("gimbal limit"), "{why}");
    assert_eq!(fmu.get_f64(vr::PITCH_COMMAND).expect("readable"), 0.0, "a refused value is not held");
    let (gimbal, current) = tvc_plant::description::input_limits();
    let near = (0.9 * gimbal * 1e3).round() / 1e3;
    fmu.set_f64(vr::PITCH_COMMAND, near).expect("inside the limit");
    // Pitch and yaw together ask each actuator for the sum of their parts (φ = 45° on flight).
    let why = fmu.set_f64(vr::YAW_COMMAND, near).expect_err("the two together exceed it");
    assert!(why.contains(&format!("yaw_command = {near} deg")) && why.contains("gimbal limit"), "{why}");
    fmu.set_f64(vr::YAW_COMMAND, -0.05).expect("a small one with it");
    assert!(fmu.set_f64(vr::TILT_CURRENT, 61.0).expect_err("refused").contains("current limit of ±60 mA"));
    let why = fmu.set_int(vr::SUPPLY, 7).expect_err("refused");
    assert!(why.contains("0 (as configured)"), "{why}");
    let xml = model_description();
    let line =
        |name: &str| xml.lines().find(|l| l.contains(&format!(r#"name="{name}""#))).expect("declared").to_string();
    for name in ["pitch_command", "yaw_command"] {
        assert_eq!(attribute(&line(name), "max").map(str::parse::<f64>), Some(Ok(gimbal)), "{name}");
        assert_eq!(attribute(&line(name), "min").map(str::parse::<f64>), Some(Ok(-gimbal)), "{name}");
    }
    assert_eq!(attribute(&line("tilt_current"), "max").map(str::parse::<f64>), Some(Ok(current)));
    // The internal step is the `step` parameter, not a fixed attribute; outputs have no
    // direct feedthrough.
    assert!(!xml.contains("fixedInternalStepSize"));
    assert_eq!(xml.matches(r#"<Output valueReference"#).count(), xml.matches(r#"dependencies="""#).count());
}
