//! One FMU instance: the FMI 3.0 co-simulation state machine around the core's engine.
//!
//! Inputs are held over a communication step: at the start of each `doStep` the inputs that
//! changed are applied to the engine as the events a scenario would schedule at that time
//! (a held angle command or current, torque motors, a pump, the supply), then the engine
//! steps to the step's end on its own fixed internal step. A scenario whose events fall on
//! communication points therefore runs the very steps `tvc run` runs.

use tvc_core::command_rule::{check_command, other_peaks};
use tvc_core::{Axis, Channel, ControllerKind, Engine, EngineConfig, Event, Params, Scheme, SupplyKind, Waveform};

use crate::variables::{CONFIGURATIONS, CONTROLLERS, SUPPLIES, output_column, vr};

/// Where the instance is in FMI's state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Instantiated: parameters and start values may be set.
    Instantiated,
    /// In initialization mode.
    Initialization,
    /// Stepping.
    Step,
    /// Terminated, or an error stopped it.
    Terminated,
}

/// The inputs, as last set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inputs {
    /// Servovalve currents (open loop), mA.
    pub currents: [f64; 2],
    /// Pitch and yaw commands, deg.
    pub commands: [f64; 2],
    /// Working torque motors per servovalve.
    pub torque_motors: [i32; 2],
    /// Pump failed, per unit.
    pub pump_failed: [bool; 2],
    /// Supply enumeration value (0: the configuration's own).
    pub supply: i64,
}

impl Default for Inputs {
    fn default() -> Self {
        Self { currents: [0.0; 2], commands: [0.0; 2], torque_motors: [3; 2], pump_failed: [false; 2], supply: 0 }
    }
}

/// A failed call: what to tell the importer through its logger.
pub type Refusal = String;

/// One instance.
pub struct Instance {
    /// State machine mode.
    pub mode: Mode,
    configuration: i64,
    controller: i64,
    step: f64,
    motor_time: f64,
    inputs: Inputs,
    /// The inputs the engine has in force.
    applied: Inputs,
    engine: Option<Engine>,
}

impl Default for Instance {
    fn default() -> Self {
        Self {
            mode: Mode::Instantiated,
            configuration: 1,
            controller: 4,
            step: tvc_core::DEFAULT_DT,
            motor_time: 0.0,
            inputs: Inputs::default(),
            applied: Inputs::default(),
            engine: None,
        }
    }
}

fn item<T: Copy>(items: &[T], value: i64, what: &str) -> Result<T, Refusal> {
    usize::try_from(value)
        .ok()
        .and_then(|v| v.checked_sub(1))
        .and_then(|i| items.get(i).copied())
        .ok_or_else(|| format!("{what} = {value}: one of 1 to {}", items.len()))
}

/// A pitch (`i` 0) or yaw (1) command set with the other held, checked by the rule every
/// console's command meets: the nozzle angle, and what the two ask of each actuator, inside
/// the gimbal limit.
fn check_angle_command(p: &Params, kind: ControllerKind, commands: [f64; 2], i: usize) -> Result<(), Refusal> {
    let held = |ch: Channel| match ch {
        Channel::Pitch => Waveform::hold(commands[0]),
        Channel::Yaw => Waveform::hold(commands[1]),
        _ => Waveform::hold(0.0),
    };
    let (channel, name) = if i == 0 { (Channel::Pitch, "pitch_command") } else { (Channel::Yaw, "yaw_command") };
    check_command(p, kind, channel, &held(channel), false, other_peaks(p, channel, held))
        .map_err(|e| format!("{name} = {} deg: {}", commands[i], e.message))
}

impl Instance {
    /// The configuration's embedded parameters.
    fn params(&self) -> Result<Params, Refusal> {
        let name = item(&CONFIGURATIONS, self.configuration, "configuration")?;
        Params::embedded(name).map_err(|e| e.to_string())
    }

    /// `f` of the parameters in force: the engine's once built, else the configuration's.
    fn with_params<T>(&self, f: impl FnOnce(&Params) -> T) -> Result<T, Refusal> {
        match &self.engine {
            Some(engine) => Ok(f(engine.params())),
            None => Ok(f(&self.params()?)),
        }
    }

    fn controller_kind(&self) -> Result<ControllerKind, Refusal> {
        item(&CONTROLLERS, self.controller, "controller")
    }

    /// Build the engine from the parameters (at the end of initialization, or when an
    /// output is asked for before).
    fn build(&mut self) -> Result<&mut Engine, Refusal> {
        if self.engine.is_none() {
            let kind = self.controller_kind()?;
            let params = self.params()?;
            // The rule of a scenario's `dt` and `tvc run --dt`, for this controller.
            let step = self.step;
            tvc_core::check_timing(step, step, Scheme::default(), step, false, &[kind], params.flp.sample_time)
                .map_err(|e| format!("step = {step} s: {}", e.message))?;
            let mut config = EngineConfig::new(params).controller(kind).dt(self.step);
            if self.inputs.supply != 0 {
                config = config.supply(item(&SUPPLIES, self.inputs.supply, "supply")?);
            }
            let mut engine = Engine::new(config);
            if self.motor_time != 0.0 {
                engine.apply(Event::MotorTime(self.motor_time));
            }
            self.applied = Inputs { supply: self.inputs.supply, ..Inputs::default() };
            self.engine = Some(engine);
        }
        Ok(self.engine.as_mut().expect("built above"))
    }

    /// Whether a parameter may be set now (fixed ones only before stepping).
    fn parameters_settable(&self) -> Result<(), Refusal> {
        match self.mode {
            Mode::Instantiated | Mode::Initialization => Ok(()),
            _ => Err("a fixed parameter is set only before the end of initialization".into()),
        }
    }

    /// Get Float64 variables.
    ///
    /// # Errors
    /// An unknown value reference.
    pub fn get_f64(&mut self, vr: u32) -> Result<f64, Refusal> {
        Ok(match vr {
            vr::TIME => self.engine.as_ref().map_or(0.0, Engine::time),
            vr::STEP => self.step,
            vr::MOTOR_TIME => self.motor_time,
            vr::TILT_CURRENT => self.inputs.currents[0],
            vr::ROCK_CURRENT => self.inputs.currents[1],
            vr::PITCH_COMMAND => self.inputs.commands[0],
            vr::YAW_COMMAND => self.inputs.commands[1],
            _ => {
                let k = output_column(vr).ok_or_else(|| format!("no Float64 variable has value reference {vr}"))?;
                let engine = self.build()?;
                engine.sample(engine.time()).values()[k]
            }
        })
    }

    /// Set a Float64 variable.
    ///
    /// # Errors
    /// An unknown or unsettable variable, or a value that is not finite.
    pub fn set_f64(&mut self, vr: u32, v: f64) -> Result<(), Refusal> {
        if !v.is_finite() {
            return Err(format!("value reference {vr}: {v} is not a finite number"));
        }
        match vr {
            vr::STEP | vr::MOTOR_TIME => {
                self.parameters_settable()?;
                self.engine = None;
                if vr == vr::STEP { self.step = v } else { self.motor_time = v }
            }
            vr::TILT_CURRENT | vr::ROCK_CURRENT => {
                let limit = self.with_params(|p| p.lcu.current_limit)?;
                if v.abs() > limit {
                    let name = if vr == vr::TILT_CURRENT { "tilt_current" } else { "rock_current" };
                    return Err(format!("{name} = {v} mA: beyond the current limit of ±{limit} mA"));
                }
                self.inputs.currents[usize::from(vr == vr::ROCK_CURRENT)] = v;
            }
            vr::PITCH_COMMAND | vr::YAW_COMMAND => {
                let i = usize::from(vr == vr::YAW_COMMAND);
                let mut commands = self.inputs.commands;
                commands[i] = v;
                let kind = self.controller_kind()?;
                self.with_params(|p| check_angle_command(p, kind, commands, i))??;
                self.inputs.commands = commands;
            }
            _ => return Err(format!("value reference {vr} is not a settable Float64")),
        }
        Ok(())
    }

    /// Get an Int32, Int64 (enumeration) or Boolean variable as an integer.
    ///
    /// # Errors
    /// An unknown value reference.
    pub fn get_int(&self, vr: u32) -> Result<i64, Refusal> {
        Ok(match vr {
            vr::CONFIGURATION => self.configuration,
            vr::CONTROLLER => self.controller,
            vr::TILT_TORQUE_MOTORS => i64::from(self.inputs.torque_motors[0]),
            vr::ROCK_TORQUE_MOTORS => i64::from(self.inputs.torque_motors[1]),
            vr::PUMP_A_FAILED => i64::from(self.inputs.pump_failed[0]),
            vr::PUMP_B_FAILED => i64::from(self.inputs.pump_failed[1]),
            vr::SUPPLY => self.inputs.supply,
            _ => return Err(format!("no integer or Boolean variable has value reference {vr}")),
        })
    }

    /// Set an Int32, Int64 (enumeration) or Boolean variable.
    ///
    /// # Errors
    /// An unknown variable or a value out of its range.
    pub fn set_int(&mut self, vr: u32, v: i64) -> Result<(), Refusal> {
        match vr {
            vr::CONFIGURATION | vr::CONTROLLER => {
                self.parameters_settable()?;
                if vr == vr::CONFIGURATION {
                    item(&CONFIGURATIONS, v, "configuration")?;
                    self.configuration = v;
                } else {
                    item(&CONTROLLERS, v, "controller")?;
                    self.controller = v;
                }
                self.engine = None;
            }
            vr::TILT_TORQUE_MOTORS | vr::ROCK_TORQUE_MOTORS => {
                if !(0..=3).contains(&v) {
                    return Err(format!("torque motors = {v}: 0 to 3 work"));
                }
                self.inputs.torque_motors[usize::from(vr == vr::ROCK_TORQUE_MOTORS)] = v as i32;
            }
            vr::PUMP_A_FAILED => self.inputs.pump_failed[0] = v != 0,
            vr::PUMP_B_FAILED => self.inputs.pump_failed[1] = v != 0,
            vr::SUPPLY => {
                if v != 0 {
                    item(&SUPPLIES, v, "supply")
                        .map_err(|_| format!("supply = {v}: 0 (as configured) or one of 1 to {}", SUPPLIES.len()))?;
                }
                self.inputs.supply = v;
            }
            _ => return Err(format!("value reference {vr} is not a settable integer or Boolean")),
        }
        Ok(())
    }

    /// `fmi3EnterInitializationMode`.
    ///
    /// # Errors
    /// Not in the instantiated mode, or a start time other than 0.
    pub fn enter_initialization(&mut self, start_time: f64) -> Result<(), Refusal> {
        if self.mode != Mode::Instantiated {
            return Err("enter initialization mode only once, after instantiation or reset".into());
        }
        if start_time != 0.0 {
            return Err(format!("start time {start_time} s: the engine starts at 0 s"));
        }
        self.mode = Mode::Initialization;
        Ok(())
    }

    /// `fmi3ExitInitializationMode`: the engine is built on the parameters set.
    ///
    /// # Errors
    /// Not initializing, or parameters the engine refuses.
    pub fn exit_initialization(&mut self) -> Result<(), Refusal> {
        if self.mode != Mode::Initialization {
            return Err("exit initialization mode only after entering it".into());
        }
        self.build()?;
        self.mode = Mode::Step;
        Ok(())
    }

    /// Apply the inputs that changed since the last step, as scheduled events would.
    fn apply_inputs(&mut self) -> Result<(), Refusal> {
        let (now, was) = (self.inputs, self.applied);
        let engine = self.build()?;
        let channels =
            [(Channel::Pitch, Channel::TiltCurrent, Axis::Tilt), (Channel::Yaw, Channel::RockCurrent, Axis::Rock)];
        for (i, (command, current, axis)) in channels.into_iter().enumerate() {
            if now.commands[i] != was.commands[i] {
                engine.apply(Event::Command { channel: command, waveform: Waveform::hold(now.commands[i]) });
            }
            if now.currents[i] != was.currents[i] {
                engine.apply(Event::Command { channel: current, waveform: Waveform::hold(now.currents[i]) });
            }
            if now.torque_motors[i] != was.torque_motors[i] {
                engine.apply(Event::TorqueMotors { axis, working: now.torque_motors[i] as u8 });
            }
            if now.pump_failed[i] != was.pump_failed[i] {
                engine.apply(Event::Pump { pump: axis, failed: now.pump_failed[i] });
            }
        }
        if now.supply != was.supply {
            let kind: SupplyKind =
                if now.supply == 0 { engine.initial_supply() } else { item(&SUPPLIES, now.supply, "supply")? };
            engine.apply(Event::Supply(kind));
        }
        self.applied = now;
        Ok(())
    }

    /// `fmi3DoStep`: the engine stepped from `t` by `h`, a whole number of its internal
    /// steps; returns the time reached.
    ///
    /// # Errors
    /// Not in step mode, a communication step that is not a whole number of internal steps,
    /// a communication point that is not the FMU's time, or the engine halted (the message
    /// says which state diverged).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<f64, Refusal> {
        if self.mode != Mode::Step {
            return Err("doStep only in step mode".into());
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("communication step {h} s: must be positive"));
        }
        let (now, dt) = {
            let engine = self.engine.as_ref().expect("built when initialization ended");
            (engine.time(), engine.dt())
        };
        // The engine steps only whole internal steps: a communication step of a fraction
        // would end off its point and the error would add up step after step.
        let steps = h / dt;
        if steps.round() < 1.0 || (steps - steps.round()).abs() > 1e-6 * steps {
            return Err(format!(
                "communication step {h} s: not a whole number of internal steps of {dt} s (set `step` to divide it)"
            ));
        }
        if (t - now).abs() > 0.5 * dt {
            return Err(format!("communication point {t} s: the FMU is at {now} s"));
        }
        self.apply_inputs()?;
        let engine = self.engine.as_mut().expect("built when initialization ended");
        if let Err(halt) = engine.run_until(t + h) {
            self.mode = Mode::Terminated;
            return Err(format!("the engine halted: {halt}"));
        }
        Ok(engine.time())
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) {
        self.mode = Mode::Terminated;
    }

    /// `fmi3Reset`: back to the instantiated state with the start values.
    pub fn reset(&mut self) {
        *self = Self::default();
    }
}
