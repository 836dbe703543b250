//! Scenario files (telemetry.md, "Scenario files"): a configuration, initial conditions, a
//! duration, the logging interval and a time-ordered list of events.
//!
//! ```toml
//! name = "pitch step"
//! params = "flight"            # an embedded configuration, or a path relative to this file
//! controller = "proportional"  # or "open_loop"
//! supply = "hpu"               # optional: the configuration's supply otherwise
//! duration = 2.0               # s
//! dt = 5e-5                    # optional, s
//! log_interval = 1e-3          # optional, s
//!
//! [initial]                    # optional
//! tilt = 0.0                   # deg
//! rock = 0.0
//!
//! [[events]]
//! t = 0.1
//! action = "command"           # command, torque_motors, pump, controller, supply, motor_time,
//!                              # transducer (axis, transducer = position|pressure, value = channel 1-3,
//!                              # fault = fail_zero|hard_over|stuck|none)
//! channel = "pitch"            # pitch, yaw, tilt, rock (deg); tilt_current, rock_current (mA)
//! shape = "step"               # hold, step, sine, square, pulse
//! amplitude = 1.0
//! ```

use std::path::Path;

use serde::Deserialize;

use crate::control::controller::ControllerKind;
use crate::control::sensing::{SensorFault, Transducer};
use crate::diag::{FieldError, FileError, from_toml};
use crate::params::{Params, SupplyKind};
use crate::sim::engine::{DEFAULT_DT, DEFAULT_LOG_INTERVAL, DEFAULT_RING, Engine, EngineConfig};
use crate::sim::event::{Axis, Channel, Event};
use crate::sim::waveform::{Shape, Waveform};

/// Highest command frequency accepted, Hz: well past the servovalve's 52 Hz bandwidth.
pub const MAX_COMMAND_FREQUENCY: f64 = 200.0;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScenario {
    name: String,
    #[serde(default)]
    description: String,
    params: String,
    controller: ControllerKind,
    supply: Option<SupplyKind>,
    duration: f64,
    dt: Option<f64>,
    log_interval: Option<f64>,
    #[serde(default)]
    tilt_only: bool,
    #[serde(default)]
    initial: RawInitial,
    #[serde(default)]
    events: Vec<RawEvent>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawInitial {
    #[serde(default)]
    tilt: f64,
    #[serde(default)]
    rock: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum Action {
    Command,
    TorqueMotors,
    Pump,
    Controller,
    Supply,
    MotorTime,
    Transducer,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawEvent {
    t: f64,
    action: Action,
    channel: Option<String>,
    shape: Option<Shape>,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    offset: Option<f64>,
    width: Option<f64>,
    start: Option<f64>,
    axis: Option<String>,
    working: Option<u8>,
    pump: Option<String>,
    failed: Option<bool>,
    controller: Option<ControllerKind>,
    supply: Option<SupplyKind>,
    value: Option<f64>,
    transducer: Option<String>,
    fault: Option<String>,
}

/// A validated scenario.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Parameters.
    pub params: Params,
    /// Controller at start.
    pub controller: ControllerKind,
    /// Supply at start.
    pub supply: Option<SupplyKind>,
    /// Duration, s.
    pub duration: f64,
    /// Step, s.
    pub dt: f64,
    /// Logging interval, s.
    pub log_interval: f64,
    /// Integrate tilt only.
    pub tilt_only: bool,
    /// Initial tilt/rock angles, deg.
    pub initial: [f64; 2],
    /// Events with their times, in file order.
    pub events: Vec<(f64, Event)>,
    /// The configuration as named: an embedded name, or the parameter file's path.
    pub params_source: String,
}

/// Largest commandable nozzle angle, deg: the stroke stop seen through the moment arm.
#[must_use]
pub fn gimbal_limit(params: &Params) -> f64 {
    crate::model::plant::Plant::new(params).gimbal_limit_deg()
}

impl Scenario {
    /// Load and validate a scenario file.
    ///
    /// # Errors
    /// The file cannot be read; its TOML, a field or the parameter file it names is wrong.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        Self::from_toml_str(path, &crate::diag::read_file(path)?)
    }

    /// Parse and validate scenario text; `file` names it in errors and anchors relative paths.
    ///
    /// # Errors
    /// As [`Scenario::load`].
    pub fn from_toml_str(file: &Path, text: &str) -> Result<Self, FileError> {
        let raw: RawScenario = from_toml(file, text)?;
        let params = Params::resolve(&raw.params, file.parent()).map_err(|e| {
            if e.file.as_os_str() == raw.params.as_str() || e.line.is_some() {
                e
            } else {
                FieldError::new("params", format!("{}: {}", e.file.display(), e.message)).in_file(file, text)
            }
        })?;
        let source = if crate::params::EMBEDDED.iter().any(|(n, _)| *n == raw.params) {
            raw.params.clone()
        } else {
            file.parent().map_or_else(|| raw.params.clone(), |d| d.join(&raw.params).display().to_string())
        };
        let mut s = Self::validate(raw, params).map_err(|e| e.in_file(file, text))?;
        s.params_source = source;
        Ok(s)
    }

    fn validate(raw: RawScenario, params: Params) -> Result<Self, FieldError> {
        let positive = |field: &str, x: f64, lo: f64, hi: f64| {
            if !x.is_finite() || x < lo || x > hi {
                Err(FieldError::new(field, format!("{x} is outside [{lo}, {hi}]")))
            } else {
                Ok(x)
            }
        };
        let duration = positive("duration", raw.duration, 1e-6, 86_400.0)?;
        let dt = positive("dt", raw.dt.unwrap_or(DEFAULT_DT), 1e-7, 1e-2)?;
        let log_interval = positive("log_interval", raw.log_interval.unwrap_or(DEFAULT_LOG_INTERVAL), dt, 10.0)?;
        let gimbal = gimbal_limit(&params);
        positive("initial.tilt", raw.initial.tilt.abs(), 0.0, gimbal)?;
        positive("initial.rock", raw.initial.rock.abs(), 0.0, gimbal)?;
        let mut events = Vec::with_capacity(raw.events.len());
        for (i, e) in raw.events.into_iter().enumerate() {
            let f = |name: &str| format!("events[{i}].{name}");
            let need = |name: &str, v: Option<f64>| {
                v.ok_or_else(|| FieldError::new(f(name), format!("required for action {:?}", e.action)))
            };
            let t = positive(&f("t"), e.t, 0.0, 86_400.0)?;
            let event = match e.action {
                Action::Command => {
                    let name =
                        e.channel.as_deref().ok_or_else(|| FieldError::new(f("channel"), "required for a command"))?;
                    let channel = Channel::from_name(name).ok_or_else(|| {
                        FieldError::new(
                            f("channel"),
                            format!("unknown channel `{name}` (pitch, yaw, tilt, rock, tilt_current, rock_current)"),
                        )
                    })?;
                    let shape = e.shape.ok_or_else(|| FieldError::new(f("shape"), "required for a command"))?;
                    let amplitude =
                        if shape == Shape::Hold { e.amplitude.unwrap_or(0.0) } else { need("amplitude", e.amplitude)? };
                    let frequency = if matches!(shape, Shape::Sine | Shape::Square) {
                        positive(&f("frequency"), need("frequency", e.frequency)?, 1e-3, MAX_COMMAND_FREQUENCY)?
                    } else {
                        0.0
                    };
                    let width = if shape == Shape::Pulse {
                        positive(&f("width"), need("width", e.width)?, 1e-6, 86_400.0)?
                    } else {
                        0.0
                    };
                    let w = Waveform {
                        shape,
                        amplitude: positive(&f("amplitude"), amplitude, -1e6, 1e6)?,
                        frequency,
                        start: positive(&f("start"), e.start.unwrap_or(t), 0.0, 86_400.0)?,
                        offset: positive(&f("offset"), e.offset.unwrap_or(0.0), -1e6, 1e6)?,
                        width,
                    };
                    let (limit, what) = if channel.unit() == "mA" {
                        (params.lcu.current_limit, "current limit")
                    } else {
                        (gimbal, "gimbal limit")
                    };
                    if w.peak() > limit {
                        let field = if w.offset.abs() > limit { "offset" } else { "amplitude" };
                        return Err(FieldError::new(
                            f(field),
                            format!(
                                "command peaks at {:.3} {}, beyond the {what} of {limit:.3}",
                                w.peak(),
                                channel.unit()
                            ),
                        ));
                    }
                    Event::Command { channel, waveform: w }
                }
                Action::TorqueMotors => {
                    let axis = parse_axis(e.axis.as_deref(), &f("axis"))?;
                    let working = e
                        .working
                        .ok_or_else(|| FieldError::new(f("working"), "required: 0 to 3 working torque motors"))?;
                    if working > 3 {
                        return Err(FieldError::new(
                            f("working"),
                            format!("{working} torque motors: a servovalve has 3"),
                        ));
                    }
                    Event::TorqueMotors { axis, working }
                }
                Action::Pump => Event::Pump {
                    pump: parse_axis(e.pump.as_deref(), &f("pump"))?,
                    failed: e
                        .failed
                        .ok_or_else(|| FieldError::new(f("failed"), "required: true to fail, false to restore"))?,
                },
                Action::Controller => {
                    Event::Controller(e.controller.ok_or_else(|| FieldError::new(f("controller"), "required"))?)
                }
                Action::Supply => Event::Supply(e.supply.ok_or_else(|| FieldError::new(f("supply"), "required"))?),
                Action::MotorTime => Event::MotorTime(positive(&f("value"), need("value", e.value)?, 0.0, 1000.0)?),
                Action::Transducer => {
                    let axis = parse_axis(e.axis.as_deref(), &f("axis"))?;
                    let name = e
                        .transducer
                        .as_deref()
                        .ok_or_else(|| FieldError::new(f("transducer"), "required: position or pressure"))?;
                    let kind = Transducer::from_name(name).ok_or_else(|| {
                        FieldError::new(f("transducer"), format!("unknown `{name}`: position or pressure"))
                    })?;
                    let channel =
                        e.value.ok_or_else(|| FieldError::new(f("value"), "required: the channel, 1 to 3"))?;
                    if !(channel == 1.0 || channel == 2.0 || channel == 3.0) {
                        return Err(FieldError::new(
                            f("value"),
                            format!("channel {channel}: a triplex has channels 1, 2 and 3"),
                        ));
                    }
                    let fault = match e.fault.as_deref() {
                        None | Some("none") => None,
                        Some(n) => Some(SensorFault::from_name(n).ok_or_else(|| {
                            FieldError::new(f("fault"), format!("unknown `{n}`: fail_zero, hard_over, stuck or none"))
                        })?),
                    };
                    Event::Transducer { axis, kind, channel: channel as u8 - 1, fault }
                }
            };
            events.push((t, event));
        }
        Ok(Self {
            name: raw.name,
            description: raw.description,
            params,
            controller: raw.controller,
            supply: raw.supply,
            duration,
            dt,
            log_interval,
            tilt_only: raw.tilt_only,
            initial: [raw.initial.tilt, raw.initial.rock],
            events,
            params_source: String::new(),
        })
    }

    /// The engine this scenario describes, with its events scheduled.
    #[must_use]
    pub fn engine(&self) -> Engine {
        let config = EngineConfig {
            params: self.params.clone(),
            controller: self.controller,
            supply: self.supply,
            dt: self.dt,
            log_interval: self.log_interval,
            ring_capacity: DEFAULT_RING,
            initial_angles: self.initial,
            tilt_only: self.tilt_only,
        };
        let mut engine = Engine::new(config);
        for (t, e) in &self.events {
            engine.schedule(*t, e.clone());
        }
        engine
    }
}

fn parse_axis(name: Option<&str>, field: &str) -> Result<Axis, FieldError> {
    let name = name.ok_or_else(|| FieldError::new(field, "required: tilt (A) or rock (B)"))?;
    Axis::from_name(name).ok_or_else(|| FieldError::new(field, format!("unknown `{name}`: tilt (A) or rock (B)")))
}

/// Write a scenario file that replays an engine's run: its configuration (`params`: an
/// embedded name or a path), its start, and every event applied with its time. Numbers are
/// written in Rust's shortest round-trip form, so the replay is bit-identical.
#[must_use]
pub fn write_toml(name: &str, params: &str, engine: &Engine, duration: f64) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let q = |x: &str| format!("{x:?}");
    let _ = writeln!(s, "name = {}", q(name));
    let _ = writeln!(s, "description = \"recorded session\"");
    let _ = writeln!(s, "params = {}", q(params));
    let _ = writeln!(s, "controller = {}", q(engine.initial_controller().name()));
    let _ = writeln!(s, "supply = {}", q(engine.initial_supply().name()));
    let _ = writeln!(s, "duration = {duration:?}");
    let _ = writeln!(s, "dt = {:?}", engine.dt());
    let _ = writeln!(s, "log_interval = {:?}", engine.log_interval());
    let _ = writeln!(s, "tilt_only = {}", engine.plant().active_axes == 1);
    let [tilt, rock] = engine.initial_angles();
    let _ = writeln!(s, "\n[initial]\ntilt = {tilt:?}\nrock = {rock:?}");
    for (t, e) in engine.applied_events() {
        let _ = writeln!(s, "\n[[events]]\nt = {t:?}");
        match e {
            Event::Command { channel, waveform: w } => {
                let _ =
                    writeln!(s, "action = \"command\"\nchannel = {}\nshape = {}", q(channel.name()), q(w.shape.name()));
                let _ = writeln!(s, "amplitude = {:?}\noffset = {:?}\nstart = {:?}", w.amplitude, w.offset, w.start);
                if matches!(w.shape, Shape::Sine | Shape::Square) {
                    let _ = writeln!(s, "frequency = {:?}", w.frequency);
                }
                if w.shape == Shape::Pulse {
                    let _ = writeln!(s, "width = {:?}", w.width);
                }
            }
            Event::TorqueMotors { axis, working } => {
                let _ = writeln!(s, "action = \"torque_motors\"\naxis = {}\nworking = {working}", q(axis.name()));
            }
            Event::Pump { pump, failed } => {
                let _ = writeln!(s, "action = \"pump\"\npump = {}\nfailed = {failed}", q(pump.name()));
            }
            Event::Controller(k) => {
                let _ = writeln!(s, "action = \"controller\"\ncontroller = {}", q(k.name()));
            }
            Event::Supply(k) => {
                let _ = writeln!(s, "action = \"supply\"\nsupply = {}", q(k.name()));
            }
            Event::MotorTime(tm) => {
                let _ = writeln!(s, "action = \"motor_time\"\nvalue = {tm:?}");
            }
            Event::Transducer { axis, kind, channel, fault } => {
                let _ = writeln!(
                    s,
                    "action = \"transducer\"\naxis = {}\ntransducer = {}\nvalue = {}\nfault = {}",
                    q(axis.name()),
                    q(kind.name()),
                    channel + 1,
                    q(fault.map_or("none", SensorFault::name))
                );
            }
        }
    }
    s
}
