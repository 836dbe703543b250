//! The engine: fixed-step RK4 of the plant, with events, a controller, telemetry and stops.
//!
//! Each step of length `dt` at `t = n·dt` (time is a step count, so it never drifts) runs
//! four phases, each on a part that holds its own state:
//! 1. the [schedule]: apply every event due at `t`;
//! 2. sensing and control: vote the triplexes, run the controller on the measurements at
//!    `t`, blend and hold its currents over the step;
//! 3. the [integrator]: one RK4 or Heun step of the plant (its first evaluation
//!    gives the supply reading logged with the sample), onto the hard stops;
//! 4. the [watch]: figures, alarm limits, the logged sample, and the test that every
//!    next state is finite and in bounds — a non-finite state halts the engine with
//!    [`Halt::Diverged`] naming it, and the last finite state is kept, so NaN never reaches
//!    a chart or a recording.
//!
//! The engine never reads the wall clock: pacing is [`crate::sim::pacing`]'s job.

mod integrator;
mod log;
mod schedule;
mod watch;

use integrator::Integrator;
use log::EventLog;
use schedule::{FireRule, Fired, Schedule};
use watch::{Looked, Watch};

use crate::control::controller::{ControlInput, Controller};
use crate::control::sensing::{Sensors, Transducer, Vote};
use crate::kinds::{ControllerKind, SupplyKind};
use crate::model::axes::Axis;
use crate::model::axes::AxisRotation;
use crate::model::plant::CurrentHold;
use crate::model::plant::{
    AXIS_STATES, P1, P2, Plant, PlantInput, RATE, STATES, State, SupplyReading, TH, THETA, XP, XSV,
};
use crate::model::supply::SupplyState;
use crate::params::Params;
use crate::sim::alarms::{AlarmKind, Alarms};
use crate::sim::chunked::Chunked;
use crate::sim::event::{Channel, Event};
use crate::sim::scheme::Scheme;
use crate::sim::telemetry::{RecordError, Recorder, Ring, Sample};
use crate::sim::trigger::{Occurrence, OperatorAction, Trigger};
use crate::sim::waveform::Waveform;

const DEG: f64 = 180.0 / std::f64::consts::PI;

/// Time constant of the current mean the controller transfer blends from, s.
pub(crate) const CURRENT_MEAN_TIME: f64 = 5e-3;
/// Default integration step, s (see docs/accuracy.md).
pub const DEFAULT_DT: f64 = 200e-6;
/// Default logging interval, s.
pub const DEFAULT_LOG_INTERVAL: f64 = 1e-3;
/// Default ring capacity: two minutes at the default logging interval.
pub const DEFAULT_RING: usize = 120_000;

/// How an engine is set up.
#[derive(Debug, Clone)]
pub struct EngineConfig {
    /// Parameters.
    pub params: Params,
    /// Controller at start.
    pub controller: ControllerKind,
    /// Supply at start (the parameter file's when `None`).
    pub supply: Option<SupplyKind>,
    /// Integration step, s.
    pub dt: f64,
    /// Integration scheme (docs/accuracy.md, "Schemes").
    pub scheme: Scheme,
    /// Logging interval, s (rounded to a whole number of steps).
    pub log_interval: f64,
    /// Telemetry ring capacity, samples.
    pub ring_capacity: usize,
    /// Initial tilt/rock angles, deg.
    pub initial_angles: [f64; 2],
    /// Integrate the tilt axis only (rock frozen at rest), for characterization.
    pub tilt_only: bool,
    /// The parameters the controllers are designed on, when the plant is not the one they
    /// were designed for (a dispersion sample: the plant varies, the design stays nominal).
    pub design: Option<Params>,
}

impl EngineConfig {
    /// Defaults for a parameter set: proportional loop, the file's supply, 50 µs step.
    #[must_use]
    pub fn new(params: Params) -> Self {
        Self {
            params,
            controller: ControllerKind::Proportional,
            supply: None,
            dt: DEFAULT_DT,
            scheme: Scheme::default(),
            log_interval: DEFAULT_LOG_INTERVAL,
            ring_capacity: DEFAULT_RING,
            initial_angles: [0.0; 2],
            tilt_only: false,
            design: None,
        }
    }

    /// With an integration scheme.
    #[must_use]
    pub fn scheme(mut self, scheme: Scheme) -> Self {
        self.scheme = scheme;
        self
    }

    /// With a controller.
    #[must_use]
    pub fn controller(mut self, kind: ControllerKind) -> Self {
        self.controller = kind;
        self
    }

    /// With a supply.
    #[must_use]
    pub fn supply(mut self, kind: SupplyKind) -> Self {
        self.supply = Some(kind);
        self
    }

    /// With an integration step, s.
    #[must_use]
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// With controllers designed on `design` rather than on the plant's parameters.
    #[must_use]
    pub fn designed_on(mut self, design: Params) -> Self {
        self.design = Some(design);
        self
    }
}

/// Why the engine stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Halt {
    /// A state became non-finite.
    #[error("diverged at t = {t:.6} s: {axis} {state} became {value}")]
    Diverged {
        /// Time of the last finite state, s.
        t: f64,
        /// Axis name.
        axis: &'static str,
        /// State name.
        state: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A state left what the physics allows: the step is too large for the controller, or
    /// the model was driven where it does not hold. The last state within bounds is kept.
    #[error("out of bounds at t = {t:.6} s: {axis} {state} reached {value:.4e}, beyond {bound:.4e}")]
    OutOfBounds {
        /// Time of the last state within bounds, s.
        t: f64,
        /// Axis name.
        axis: &'static str,
        /// State name.
        state: &'static str,
        /// The offending value.
        value: f64,
        /// The bound it passed (in the state's inside unit: rad, rad/s, psi).
        bound: f64,
    },
}

/// Event-log lines kept in memory (a chunk more at most); older ones are counted, not kept:
/// a day of a square wave flapping an alarm stays bounded.
pub const LOG_KEPT: usize = 100_000;

/// Chamber pressures beyond this many times the highest supply pressure are not physical
/// (no check valve is modelled, so a chamber may sit somewhat above supply, never this far).
pub(crate) const PRESSURE_BOUND_FACTOR: f64 = 5.0;
/// Nozzle angles beyond this many times the gimbal limit (the stroke stop) are not physical.
pub(crate) const ANGLE_BOUND_FACTOR: f64 = 1.5;
/// Nozzle rates beyond this are not physical, deg/s: the flow the servovalves pass at full
/// stroke moves the nozzle at about 25 deg/s; ten times that is a numerical runaway.
pub(crate) const RATE_BOUND_DPS: f64 = 250.0;

/// Figures of a run, updated at every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunStats {
    /// Largest |nozzle rate| on either axis, deg/s.
    pub peak_rate_dps: f64,
    /// Largest |P1 − P2| on either axis, psi.
    pub peak_dp_psi: f64,
    /// Lowest supply pressure seen by either actuator, psi.
    pub min_supply_psi: f64,
    /// Steps taken.
    pub steps: u64,
}

impl Default for RunStats {
    fn default() -> Self {
        Self { peak_rate_dps: 0.0, peak_dp_psi: 0.0, min_supply_psi: f64::INFINITY, steps: 0 }
    }
}

/// Commands in force: a waveform per channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Commands {
    /// Pitch, yaw, tilt, rock (deg) and tilt, rock currents (mA), in [`Channel::ALL`] order.
    pub waveforms: [Waveform; 6],
}

impl Default for Commands {
    fn default() -> Self {
        Self { waveforms: [Waveform::hold(0.0); 6] }
    }
}

impl Commands {
    /// The waveform on a channel.
    #[must_use]
    pub fn get(&self, c: Channel) -> &Waveform {
        &self.waveforms[c as usize]
    }

    fn set(&mut self, c: Channel, w: Waveform) {
        self.waveforms[c as usize] = w;
    }
}

/// Faults in force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Faults {
    /// Working torque motors per servovalve.
    pub torque_motors: [u8; 2],
}

/// The triplex transducers and what their mid-value select gave at the last step: the
/// engine's sensing, as the loop closure units see the actuators.
#[derive(Debug, Clone, Copy)]
struct Sensing {
    sensors: Sensors,
    /// Per axis: the position vote, then the pressure-difference vote.
    votes: [[Vote; 2]; 2],
}

impl Default for Sensing {
    fn default() -> Self {
        let vote = Vote { channels: [0.0; 3], selected: 0.0, disagreeing: [false; 3] };
        Self { sensors: Sensors::default(), votes: [[vote; 2]; 2] }
    }
}

impl Sensing {
    /// Read every triplex on the state `x` (angles in degrees, `P1 − P2` in psi).
    #[inline(always)]
    fn vote(&mut self, x: &State) {
        for i in 0..2 {
            let b = i * AXIS_STATES;
            self.votes[i][0] = self.sensors.position[i].read(x[b + THETA] * DEG);
            self.votes[i][1] = self.sensors.pressure[i].read(x[b + P1] - x[b + P2]);
        }
    }
}

/// The controller's current across steps: the blend from the old controller's current after
/// a switch, the mean it blends from, and the last step's currents the first-order hold
/// extrapolates from.
#[derive(Debug, Clone, Copy, Default)]
struct Transfer {
    /// Blending since this time from these currents, mA.
    blend: Option<(f64, [f64; 2])>,
    /// The currents' running mean, mA (over [`CURRENT_MEAN_TIME`]).
    mean: [f64; 2],
    /// The currents applied at a step (its number), for the first-order hold's slope.
    last: Option<(u64, [f64; 2])>,
}

/// The initial conditions: the state, controller and supply an engine starts with and a reset
/// returns to, and the angles the state was trimmed at.
#[derive(Debug, Clone, Copy)]
struct Initial {
    state: State,
    controller: ControllerKind,
    supply: SupplyKind,
    /// Tilt/rock, deg.
    angles: [f64; 2],
}

/// The telemetry recording: the file being written, or the failure that stopped the last one.
/// Neither is simulation state: a snapshot leaves both out, a restore keeps them.
#[derive(Default)]
struct Recording {
    recorder: Option<Recorder>,
    error: Option<RecordError>,
}

/// The simulation engine.
pub struct Engine {
    params: Params,
    /// What the controllers are designed on (the plant's parameters unless configured).
    design: Params,
    plant: Plant,
    rotation: AxisRotation,
    dt: f64,
    log_every: u64,
    step: u64,
    x: State,
    /// What a reset returns to.
    initial: Initial,
    input: PlantInput,
    supply: SupplyState,
    controller: Box<dyn Controller>,
    commands: Commands,
    faults: Faults,
    /// The schedule: timed events, triggers, the note on show.
    schedule: Schedule,
    log: EventLog,
    applied: Chunked<(f64, Event)>,
    ring: Ring,
    /// The telemetry file being written, or why the last one stopped.
    recording: Recording,
    halt: Option<Halt>,
    /// The tilt/rock angles commanded at the last step, deg.
    last_command: [f64; 2],
    /// The sensors and voting.
    sensing: Sensing,
    last_input: ControlInput,
    transfer: Transfer,
    /// The integrator: scheme, torques, the next state, the last supply reading.
    integrator: Integrator,
    /// The watch: alarms, bounds, figures.
    watch: Watch,
    log_interval: f64,
    rate: Option<f64>,
    /// Step with the copy compiled for AVX (the CPU has it, and no one asked for the
    /// baseline copy: `Engine::use_baseline_code`, a test hook).
    avx: bool,
}

/// The whole simulation state at one instant: plant, controller with its filters and
/// observers, sensors and votes, alarms, commands, faults, supply, pending events, motor time,
/// the applied-event history. Restoring it and stepping on gives, bit for bit, the telemetry
/// the uninterrupted run gave. The telemetry ring and any recording are not part of it: the
/// ring is what was seen, the recording a file.
pub struct Snapshot {
    engine: Box<Engine>,
    /// Time of the last sample logged when it was taken (the sample of its own instant may
    /// still be due).
    logged_through: Option<f64>,
}

impl std::fmt::Debug for Snapshot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Snapshot").field("t", &self.time()).finish_non_exhaustive()
    }
}

impl Snapshot {
    /// The engine as it was kept (its configuration, step and scheme).
    #[must_use]
    pub(crate) fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Simulated time of the snapshot, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        self.engine.time()
    }
}

impl std::fmt::Debug for Engine {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Engine")
            .field("t", &self.time())
            .field("params", &self.params.name)
            .field("halt", &self.halt)
            .finish_non_exhaustive()
    }
}

/// Whether this CPU runs the step's AVX copy.
fn avx_detected() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::arch::is_x86_feature_detected!("avx");
    #[cfg(not(target_arch = "x86_64"))]
    return false;
}

/// A servovalve current within ±`limit` mA, a NaN (a controller's failure) as zero.
#[inline]
fn limited(i: f64, limit: f64) -> f64 {
    if i.is_nan() { 0.0 } else { i.clamp(-limit, limit) }
}

impl Engine {
    /// A new engine at rest (or at the configured initial angles).
    #[must_use]
    pub fn new(config: EngineConfig) -> Self {
        let EngineConfig {
            params,
            controller,
            supply,
            dt,
            scheme,
            log_interval,
            ring_capacity,
            initial_angles,
            tilt_only,
            design,
        } = config;
        let design = design.unwrap_or_else(|| params.clone());
        let mut plant = Plant::new(&params);
        if tilt_only {
            plant.active_axes = 1;
        }
        let watch = Watch::new(&params, &plant);
        let supply_kind = supply.unwrap_or(params.supply.kind);
        let supply = SupplyState::new(supply_kind);
        let ps = plant.rest_supply(&supply);
        let x0 = plant.state_at_angles(&ps, initial_angles.map(|a| a / DEG));
        let ntm = f64::from(params.servovalve.torque_motors);
        let log_every = ((log_interval / dt).round() as u64).max(1);
        Self {
            rotation: AxisRotation::new(params.axes.rotation),
            controller: crate::control::build(controller, &design, dt),
            design,
            initial: Initial { state: x0, controller, supply: supply_kind, angles: initial_angles },
            input: PlantInput {
                currents: [0.0; 2],
                torque_motors: [ntm; 2],
                motor_time0: params.torques.motor_time,
                commanded_deg: [0.0; 2],
                hold: CurrentHold::Zero,
            },
            faults: Faults { torque_motors: [params.servovalve.torque_motors; 2] },
            plant,
            dt,
            log_every,
            step: 0,
            x: x0,
            supply,
            commands: Commands::default(),
            schedule: Schedule::default(),
            log: EventLog::default(),
            applied: Chunked::default(),
            ring: Ring::new(ring_capacity),
            recording: Recording::default(),
            halt: None,
            last_command: [0.0; 2],
            sensing: Sensing::default(),
            last_input: ControlInput::default(),
            transfer: Transfer::default(),
            integrator: Integrator::new(scheme, SupplyReading { pressure: ps, flow: [0.0; 2] }),
            watch,
            log_interval: log_every as f64 * dt,
            rate: Self::whole_rate(dt),
            avx: avx_detected(),
            params,
        }
    }

    /// Simulated time, s.
    #[must_use]
    pub fn time(&self) -> f64 {
        // Steps per second when that is a whole number (20,000 at 50 µs): `step / rate` is the
        // double nearest the decimal time, so typed and logged times read 6.8564, not
        // 6.856400000000001 (`step × dt` carries dt's representation error).
        match self.rate {
            Some(rate) => self.step as f64 / rate,
            None => self.step as f64 * self.dt,
        }
    }

    /// Integration scheme.
    #[must_use]
    pub fn scheme(&self) -> Scheme {
        self.integrator.scheme
    }

    /// Integration step, s.
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.step
    }

    /// The parameters.
    #[must_use]
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The plant's constants.
    #[must_use]
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The tilt and rock servovalve currents held over the last step, mA (limited, blended).
    #[must_use]
    pub fn currents(&self) -> [f64; 2] {
        self.input.currents
    }

    /// The state vector.
    #[must_use]
    pub fn state(&self) -> &State {
        &self.x
    }

    /// Overwrite the state (a test hook: the `test-hooks` feature, not the public API).
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    pub fn set_state(&mut self, x: State) {
        self.x = x;
    }

    /// Commands in force.
    #[must_use]
    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    /// Faults in force.
    #[must_use]
    pub fn faults(&self) -> &Faults {
        &self.faults
    }

    /// Supply state (kind, failed pumps, selector valve).
    #[must_use]
    pub fn supply(&self) -> &SupplyState {
        &self.supply
    }

    /// The controller in use.
    #[must_use]
    pub fn controller_kind(&self) -> ControllerKind {
        self.controller.kind()
    }

    /// Figures of the run so far.
    #[must_use]
    pub fn stats(&self) -> &RunStats {
        &self.watch.stats
    }

    /// Why the engine stopped, if it did.
    #[must_use]
    pub fn halt(&self) -> Option<&Halt> {
        self.halt.as_ref()
    }

    /// Telemetry ring.
    #[must_use]
    pub fn telemetry(&self) -> &Ring {
        &self.ring
    }

    /// Event-log lines let go from the front (beyond [`LOG_KEPT`]).
    #[must_use]
    pub fn log_dropped(&self) -> usize {
        self.log.dropped
    }

    /// A line in the event log.
    fn log_push(&mut self, entry: (f64, String)) {
        self.log.push(entry);
    }

    /// The event log, oldest first (at most [`LOG_KEPT`] lines; [`Engine::log_dropped`]
    /// counts those let go).
    #[must_use]
    pub fn event_log(&self) -> &Chunked<(f64, String)> {
        &self.log.lines
    }

    /// Pending events.
    #[must_use]
    pub fn pending_events(&self) -> usize {
        self.schedule.events.len()
    }

    /// The last supply reading.
    #[must_use]
    pub fn supply_reading(&self) -> &SupplyReading {
        &self.integrator.last_reading
    }

    /// The axis rotation.
    #[must_use]
    pub fn rotation(&self) -> &AxisRotation {
        &self.rotation
    }

    /// Schedule an event at absolute time `t`, s.
    pub fn schedule(&mut self, t: f64, event: Event) {
        self.schedule.events.push(t, event);
    }

    /// Apply an event now.
    pub fn apply(&mut self, event: Event) {
        let t = self.time();
        self.log_push((t, event.to_string()));
        self.applied.push((t, event.clone()));
        self.effect(&event, t);
    }

    fn effect(&mut self, event: &Event, t: f64) {
        match event {
            Event::Command { channel, waveform } => {
                self.commands.set(*channel, *waveform);
                self.input.commanded_deg = self.commanded_peaks();
            }
            Event::TorqueMotors { axis, working } => {
                let w = (*working).min(3);
                self.faults.torque_motors[axis.index()] = w;
                self.input.torque_motors[axis.index()] = f64::from(w);
                let full = self.params.servovalve.torque_motors;
                for n in 0..full {
                    self.fault_alarm(AlarmKind::TorqueMotorsLost(*axis, n), n == w, t);
                }
            }
            Event::Pump { pump, failed } => {
                let both_before = self.supply.pump_failed.iter().all(|f| *f);
                self.supply.pump_failed[pump.index()] = *failed;
                let both_now = self.supply.pump_failed.iter().all(|f| *f);
                if both_now && !both_before {
                    let p = self.integrator.last_reading.pressure[0].max(self.integrator.last_reading.pressure[1]);
                    self.supply.decay_from = Some((t, p));
                } else if !both_now {
                    self.supply.decay_from = None;
                }
                self.fault_alarm(AlarmKind::PumpFailed(*pump), *failed, t);
            }
            Event::Controller(kind) => {
                if *kind != self.controller.kind() {
                    // Bumpless transfer: the new controller's filters start settled on the
                    // present measurements, and its current is blended in from the old one.
                    let mut next = crate::control::build(*kind, &self.design, self.dt);
                    next.init(&self.last_input);
                    self.controller = next;
                    // Blend from the recent mean current, not its last sample: a controller
                    // may dither its current faster than the servovalve follows.
                    self.transfer.blend = Some((t, self.transfer.mean));
                }
            }
            Event::Transducer { axis, kind, channel, fault } => {
                self.sensing.sensors.triplex_mut(axis.index(), *kind).set_fault(usize::from(*channel), *fault);
                self.fault_alarm(AlarmKind::TransducerFailed(*axis, *kind, *channel), fault.is_some(), t);
            }
            Event::Supply(kind) => {
                self.supply.switch(*kind);
                // The pump alarms follow the pumps now in use.
                for pump in [Axis::Tilt, Axis::Rock] {
                    self.fault_alarm(AlarmKind::PumpFailed(pump), self.supply.pump_failed[pump.index()], t);
                }
            }
            Event::MotorTime(tm) => {
                self.input.motor_time0 = tm - t;
                self.integrator.forget_torques();
            }
            Event::Note(text) => self.schedule.note_shown = Some((t, text.clone())),
            Event::Acknowledge => {
                self.watch.alarms.acknowledge(t);
                self.occurred(&Occurrence::Acknowledged);
            }
            Event::Instructor(inner) => self.effect(inner, t),
            Event::Operator(inner) => {
                self.effect(inner, t);
                if let Some(action) = OperatorAction::of(inner) {
                    self.occurred(&Occurrence::Operator(action));
                }
            }
        }
    }

    /// A fault's alarm: raised when the fault is injected, cleared when it is healed.
    fn fault_alarm(&mut self, kind: AlarmKind, active: bool, t: f64) {
        if self.watch.alarms.set(kind, active, t) {
            self.log_push((t, format!("ALARM {kind}")));
            self.occurred(&Occurrence::Raised(kind));
        }
    }

    /// Every event applied since the start or the last reset, with its time: replayed as a
    /// scenario they reproduce the run ([`crate::operation::scenario::write_toml`]).
    #[must_use]
    pub fn applied_events(&self) -> &Chunked<(f64, Event)> {
        &self.applied
    }

    /// Motor action time now, s (the parameter file's start, moved by `MotorTime` events).
    #[must_use]
    pub fn motor_time(&self) -> f64 {
        self.input.motor_time0 + self.time()
    }

    /// The controller the engine started with.
    #[must_use]
    pub fn initial_controller(&self) -> ControllerKind {
        self.initial.controller
    }

    /// The supply the engine started with.
    #[must_use]
    pub fn initial_supply(&self) -> SupplyKind {
        self.initial.supply
    }

    /// Logging interval, s.
    #[must_use]
    pub fn log_interval(&self) -> f64 {
        self.log_interval
    }

    /// Initial tilt/rock angles, deg.
    #[must_use]
    pub fn initial_angles(&self) -> [f64; 2] {
        self.initial.angles
    }

    /// Start recording telemetry to a CSV file; `clock` is the wall clock that bounds how
    /// long a row waits for the operating system (the engine reads none of its own).
    ///
    /// # Errors
    /// The file cannot be created.
    pub fn start_recording(
        &mut self,
        path: &std::path::Path,
        clock: crate::sim::clock::SharedClock,
    ) -> Result<(), RecordError> {
        self.recording = Recording { recorder: Some(Recorder::create(path, clock)?), error: None };
        self.log_push((self.time(), format!("recording to {}", path.display())));
        Ok(())
    }

    /// Stop recording; returns the file and rows written.
    pub fn stop_recording(&mut self) -> Option<(std::path::PathBuf, u64)> {
        self.hand_over_recording(self.time(), true);
        let r = self.recording.recorder.take()?;
        self.log_push((self.time(), format!("recording stopped: {} rows in {}", r.rows(), r.path().display())));
        Some((r.path().to_path_buf(), r.rows()))
    }

    /// The active recording, if any.
    #[must_use]
    pub fn recording(&self) -> Option<&Recorder> {
        self.recording.recorder.as_ref()
    }

    /// A recording failure that stopped the recorder.
    #[must_use]
    pub fn record_error(&self) -> Option<&RecordError> {
        self.recording.error.as_ref()
    }

    /// Everything but the telemetry ring and the recording (the ring left empty).
    fn clone_state(&self) -> Engine {
        Engine {
            params: self.params.clone(),
            design: self.design.clone(),
            plant: self.plant.clone(),
            rotation: self.rotation,
            dt: self.dt,
            log_every: self.log_every,
            step: self.step,
            x: self.x,
            initial: self.initial,
            input: self.input,
            supply: self.supply.clone(),
            controller: self.controller.clone_box(),
            commands: self.commands,
            faults: self.faults,
            schedule: self.schedule.clone(),
            log: self.log.clone(),
            applied: self.applied.clone(),
            ring: Ring::new(self.ring.capacity()),
            recording: Recording::default(),
            halt: self.halt.clone(),
            last_command: self.last_command,
            sensing: self.sensing,
            last_input: self.last_input,
            transfer: self.transfer,
            integrator: self.integrator,
            watch: self.watch.clone(),
            log_interval: self.log_interval,
            rate: self.rate,
            avx: self.avx,
        }
    }

    /// The simulation state now (see [`Snapshot`]).
    #[must_use]
    pub fn snapshot(&self) -> Snapshot {
        Snapshot { engine: Box::new(self.clone_state()), logged_through: self.ring.latest().map(|s| s.t_s) }
    }

    /// Return to a snapshot exactly. The telemetry ring keeps what it held up to the
    /// snapshot's time; a recording in progress goes on in the same file.
    pub fn restore(&mut self, s: &Snapshot) {
        let mut e = s.engine.clone_state();
        let t = e.time();
        std::mem::swap(&mut e.ring, &mut self.ring);
        e.ring.truncate_after(s.logged_through.unwrap_or(f64::NEG_INFINITY));
        e.recording = std::mem::take(&mut self.recording);
        e.log_push((t, format!("restored the snapshot of t = {t:.3} s")));
        *self = e;
    }

    /// Back to the initial conditions at t = 0: state, controller, supply, commands, faults;
    /// pending events and telemetry are dropped.
    pub fn reset(&mut self) {
        self.step = 0;
        self.x = self.initial.state;
        self.controller = crate::control::build(self.initial.controller, &self.design, self.dt);
        self.sensing = Sensing::default();
        self.transfer = Transfer::default();
        self.watch.reset();
        self.applied.clear();
        self.supply = SupplyState::new(self.initial.supply);
        self.commands = Commands::default();
        let ntm = self.params.servovalve.torque_motors;
        self.faults = Faults { torque_motors: [ntm; 2] };
        self.input = PlantInput {
            currents: [0.0; 2],
            torque_motors: [f64::from(ntm); 2],
            motor_time0: self.params.torques.motor_time,
            commanded_deg: [0.0; 2],
            hold: CurrentHold::Zero,
        };
        self.schedule.reset();
        self.ring.clear();
        self.halt = None;
        self.integrator.forget_torques();
        self.integrator.last_reading = SupplyReading { pressure: self.plant.rest_supply(&self.supply), flow: [0.0; 2] };
        self.log_push((0.0, "reset to initial conditions".to_string()));
    }

    /// Peak commanded tilt/rock deflection, deg: bounds of the rotated pitch/yaw peaks plus the
    /// tilt/rock channels' peaks.
    fn commanded_peaks(&self) -> [f64; 2] {
        let [pitch, yaw] = [Channel::Pitch, Channel::Yaw].map(|c| self.commands.get(c).peak());
        let [tilt, rock] = [Channel::Tilt, Channel::Rock].map(|c| self.commands.get(c).peak());
        let (c, s) =
            (self.params.axes.rotation.to_radians().cos().abs(), self.params.axes.rotation.to_radians().sin().abs());
        [c * pitch + s * yaw + tilt, s * pitch + c * yaw + rock]
    }

    /// Commanded tilt/rock angles at `t`, deg: pitch/yaw rotated, plus the tilt/rock channels.
    #[must_use]
    #[inline(always)]
    pub fn angle_command(&self, t: f64) -> [f64; 2] {
        let pv = [self.commands.get(Channel::Pitch).value(t), self.commands.get(Channel::Yaw).value(t)];
        let [tilt, rock] = self.rotation.to_actuators(pv);
        [tilt + self.commands.get(Channel::Tilt).value(t), rock + self.commands.get(Channel::Rock).value(t)]
    }

    /// Advance one step.
    ///
    /// # Errors
    /// The engine has halted (now or before); the state stays at its last finite value.
    pub fn step(&mut self) -> Result<(), Halt> {
        #[cfg(target_arch = "x86_64")]
        if self.avx {
            #[allow(unsafe_code)]
            // SAFETY: `avx` is set only when the CPU has AVX (`avx_detected`).
            return unsafe { self.advance_avx() };
        }
        self.advance()
    }

    /// Step with the copy of the step compiled for baseline x86-64 even when the CPU has AVX:
    /// the same operations, so the same results to the bit (the tests compare the two; a test
    /// hook of the `test-hooks` feature).
    #[cfg(any(test, feature = "test-hooks"))]
    #[doc(hidden)]
    pub fn use_baseline_code(&mut self) {
        self.avx = false;
    }

    /// [`Engine::advance`] compiled for AVX: the 128-bit lanes' operations in their
    /// three-operand VEX form, which needs no register copies (docs/performance.md).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx")]
    fn advance_avx(&mut self) -> Result<(), Halt> {
        self.advance()
    }

    /// One step (what [`Engine::step`] runs), inlined into each copy: the phases in order,
    /// each on its own state.
    #[inline(always)]
    fn advance(&mut self) -> Result<(), Halt> {
        if let Some(h) = &self.halt {
            return Err(h.clone());
        }
        let t = self.time();
        self.due_at(t);
        self.sense_and_control(t);
        let reading = self.integrate(t);
        self.watch_step(t, reading)?;
        self.x = self.integrator.next;
        self.step += 1;
        Ok(())
    }

    /// The schedule: the ignition's message, then the events due at `t`.
    #[inline(always)]
    fn due_at(&mut self, t: f64) {
        // The kick a flight run shows at ignition with no command: say what it is.
        let tq = &self.params.torques;
        if tq.motor_firing {
            let tm = self.input.motor_time0 + t;
            if tm <= tq.separation_start && tq.separation_start < tm + self.dt {
                let (t0, t1) = (tq.separation_start, tq.separation_start + tq.separation_duration);
                self.log_push((t, format!("ignition: flow-separation pulse {t0:.1}–{t1:.1} s of motor time")));
            }
        }
        // Events due at t (with a margin for the float rounding of scenario times).
        while let Some((_, e)) = self.schedule.events.pop_due(t + 1e-9 * self.dt) {
            self.apply(e);
        }
    }

    /// Sensing and control: the triplexes voted, the controller's currents limited and
    /// blended after a switch, and how they are held across the step.
    #[inline(always)]
    fn sense_and_control(&mut self, t: f64) {
        // Sensors (mid-value select) and controller.
        let angle_command = self.angle_command(t);
        self.sensing.vote(&self.x);
        let input = ControlInput {
            t,
            dt: self.dt,
            angle_command,
            current_command: [
                self.commands.get(Channel::TiltCurrent).value(t),
                self.commands.get(Channel::RockCurrent).value(t),
            ],
            angle: [self.sensing.votes[0][0].selected, self.sensing.votes[1][0].selected],
            pressure: [self.sensing.votes[0][1].selected, self.sensing.votes[1][1].selected],
            chambers: [[self.x[P1], self.x[P2]], [self.x[AXIS_STATES + P1], self.x[AXIS_STATES + P2]]],
        };
        let limit = self.params.lcu.current_limit;
        let mut currents = self.controller.update(&input).map(|i| limited(i, limit));
        if let Some((t0, from)) = self.transfer.blend {
            let a = (t - t0) / self.params.lcu.transfer_time.max(1e-12);
            if a >= 1.0 {
                self.transfer.blend = None;
            } else {
                currents = [0, 1].map(|i| from[i] + a * (currents[i] - from[i]));
            }
        }
        self.input.currents = currents;
        self.input.hold = CurrentHold::Zero;
        if self.integrator.scheme.first_order_hold() && !self.controller.kind().holds_its_output() {
            let open_loop = self.controller.kind() == ControllerKind::OpenLoop && self.transfer.blend.is_none();
            let rate = if open_loop {
                // Open loop the current is the command, known ahead: follow it to the next
                // step's value (a step in the command becomes a ramp over one step).
                let next = [Channel::TiltCurrent, Channel::RockCurrent]
                    .map(|c| self.commands.get(c).value(t + self.dt))
                    .map(|i| limited(i, limit));
                [0, 1].map(|i| (next[i] - currents[i]) / self.dt)
            } else {
                // Closed loop the next current depends on the next state: extrapolate the
                // last two.
                match self.transfer.last {
                    Some((n, last)) if n + 1 == self.step => [0, 1].map(|i| (currents[i] - last[i]) / self.dt),
                    _ => [0.0; 2],
                }
            };
            self.input.hold = CurrentHold::First { rate, from: t, limit };
            self.transfer.last = Some((self.step, currents));
        }
        let a = (self.dt / CURRENT_MEAN_TIME).min(1.0);
        for (m, c) in self.transfer.mean.iter_mut().zip(currents) {
            *m += a * (c - *m);
        }
        self.last_input = input;
        self.last_command = angle_command;
    }

    /// The integrator's step of the plant into its next state; returns the supply at `t`.
    #[inline(always)]
    fn integrate(&mut self, t: f64) -> SupplyReading {
        self.integrator.step(&self.plant, &self.input, &self.supply, &self.x, (self.step, t, self.dt))
    }

    /// The watch: statistics, alarms and the logged sample on the state at `t`, and the one
    /// test that every next state is finite and in bounds (the halt says which is not).
    #[inline(always)]
    fn watch_step(&mut self, t: f64, reading: SupplyReading) -> Result<(), Halt> {
        // Bookkeeping on the state at t.
        self.integrator.last_reading = reading;
        self.watch.update_stats(&self.plant, &self.x, &reading);
        self.check_limits(t);
        if self.step % self.log_every == 0 {
            self.log_sample(t);
        }
        // One test for the usual case; the halt is worked out only when it fails.
        if !self.watch.finite_and_bounded(&self.integrator.next) {
            let next = self.integrator.next;
            return self.diverged_or_out(t, &next);
        }
        Ok(())
    }

    /// The halt for a step whose next state `next` failed the finite-and-bounded test.
    #[cold]
    fn diverged_or_out(&mut self, t: f64, next: &State) -> Result<(), Halt> {
        if let Some(k) = next.iter().position(|v| !v.is_finite()) {
            let (axis, state) = crate::model::plant::state_name(k);
            let halt = Halt::Diverged { t, axis, state, value: next[k] };
            self.log_push((t, format!("ALARM engine halted: {halt}")));
            self.watch.alarms.set(AlarmKind::Diverged, true, t);
            self.halt = Some(halt.clone());
            self.hand_over_recording(t, true);
            return Err(halt);
        }
        if let Some(halt) = self.watch.out_of_bounds(t, &self.plant, next) {
            self.log_push((t, format!("ALARM engine halted: {halt}")));
            self.watch.alarms.set(AlarmKind::OutOfBounds, true, t);
            self.halt = Some(halt.clone());
            self.hand_over_recording(t, true);
            return Err(halt);
        }
        // Out of bounds on an axis not integrated (a tilt-only run's rock is at rest, so
        // this does not happen): carry on as the per-axis check does.
        self.x = *next;
        self.step += 1;
        Ok(())
    }

    /// Run until `t_end` (s). Each step logs the state it starts from, so the state at
    /// `t_end` is logged by the next step, or by [`Engine::log_final_sample`] at the end of a run.
    ///
    /// # Errors
    /// The engine halted on the way.
    pub fn run_until(&mut self, t_end: f64) -> Result<(), Halt> {
        let n_end = (t_end / self.dt - 1e-9).ceil().max(0.0) as u64;
        while self.step < n_end {
            self.step()?;
        }
        Ok(())
    }

    /// `1/dt` when it is a whole number of steps per second.
    fn whole_rate(dt: f64) -> Option<f64> {
        let rate = (1.0 / dt).round();
        ((rate * dt - 1.0).abs() < 1e-12).then_some(rate)
    }

    /// At the end of a run: log the present state if it falls on the logging grid (the step
    /// that would log it is never taken).
    pub fn log_final_sample(&mut self) {
        if self.halt.is_none()
            && self.step % self.log_every == 0
            && self.ring.latest().is_none_or(|s| s.t_s < self.time())
        {
            let mut k = [0.0; STATES];
            let tq = self.plant.torques_at(self.time(), self.input.motor_time0);
            self.integrator.last_reading =
                self.plant.derivatives(self.time(), &self.x, &self.input, &self.supply, &tq, &mut k);
            self.last_command = self.angle_command(self.time());
            self.log_sample(self.time());
        }
    }

    /// The watch's alarm limits on the state at `t`; each alarm raised is logged and may
    /// fire a trigger.
    #[inline(always)]
    fn check_limits(&mut self, t: f64) {
        let at = Looked {
            x: &self.x,
            command: self.last_command,
            reading: &self.integrator.last_reading,
            sensing: &self.sensing,
            closed_loop: !matches!(self.controller.kind(), ControllerKind::OpenLoop),
        };
        for kind in self.watch.limits(t, &self.params, &self.plant, &at) {
            self.log_push((t, format!("ALARM {kind}")));
            self.occurred(&Occurrence::Raised(kind));
        }
    }

    /// The last instructor's note shown, with its time.
    #[must_use]
    pub fn note_shown(&self) -> Option<&(f64, String)> {
        self.schedule.note_shown.as_ref()
    }

    /// Arm a trigger; returns its identifier.
    pub fn arm(&mut self, mut trigger: Trigger) -> usize {
        self.schedule.next_id += 1;
        let id = self.schedule.next_id;
        trigger.set_id(id);
        self.log_push((self.time(), format!("armed #{id}: {trigger}")));
        self.schedule.triggers.push(trigger);
        id
    }

    /// Disarm the trigger with this identifier ([`Trigger::id`]).
    pub fn disarm(&mut self, id: usize) -> Option<Trigger> {
        let index = self.schedule.triggers.iter().position(|t| t.id() == id)?;
        let t = self.schedule.triggers.remove(index);
        self.log_push((self.time(), format!("disarmed #{id}: {t}")));
        Some(t)
    }

    /// The triggers, armed or spent, in the order armed.
    #[must_use]
    pub fn triggers(&self) -> &[Trigger] {
        &self.schedule.triggers
    }

    /// The operator did something a trigger may wait for (the session tells the engine).
    pub fn operator_action(&mut self, action: OperatorAction) {
        self.occurred(&Occurrence::Operator(action));
    }

    fn occurred(&mut self, what: &Occurrence) {
        let t = self.time();
        let rule = FireRule { params: &self.params, controller: self.controller.kind(), commands: &self.commands };
        let fired = self.schedule.occurred(t, what, &mut self.log, &rule);
        self.after_firing(fired, t);
    }

    /// A trigger stopped for a cycle raises its alarm (which may itself fire triggers,
    /// bounded the same way).
    fn after_firing(&mut self, fired: Fired, t: f64) {
        if fired.cycle_stopped && self.watch.alarms.set(AlarmKind::TriggerCycle, true, t) {
            self.log_push((t, format!("ALARM {}", AlarmKind::TriggerCycle)));
            self.occurred(&Occurrence::Raised(AlarmKind::TriggerCycle));
        }
    }

    /// Write a line in the event log at the present time (what the session tells the operator
    /// and wants kept with the run).
    pub fn note(&mut self, text: &str) {
        self.log_push((self.time(), text.to_string()));
    }

    /// The latched alarms.
    #[must_use]
    pub fn alarms(&self) -> &Alarms {
        &self.watch.alarms
    }

    /// Acknowledge every alarm.
    pub fn acknowledge_alarms(&mut self) {
        self.apply(Event::Acknowledge);
    }

    /// The telemetry sample of the current state.
    #[must_use]
    pub fn sample(&self, t: f64) -> Sample {
        let x = &self.x;
        let r = &self.integrator.last_reading;
        let (a, b) = (0, AXIS_STATES);
        let [pitch, yaw] = self.rotation.to_vehicle([x[a + THETA] * DEG, x[b + THETA] * DEG]);
        let [pitch_cmd, yaw_cmd] = self.rotation.to_vehicle(self.last_command);
        Sample {
            t_s: t,
            pitch_cmd_deg: pitch_cmd,
            yaw_cmd_deg: yaw_cmd,
            pitch_deg: pitch,
            yaw_deg: yaw,
            tilt_cmd_deg: self.last_command[0],
            rock_cmd_deg: self.last_command[1],
            tilt_deg: x[a + THETA] * DEG,
            rock_deg: x[b + THETA] * DEG,
            tilt_rate_dps: x[a + RATE] * DEG,
            rock_rate_dps: x[b + RATE] * DEG,
            tilt_ic_ma: self.input.currents[0],
            rock_ic_ma: self.input.currents[1],
            tilt_xsv_in: x[a + XSV],
            rock_xsv_in: x[b + XSV],
            tilt_xp_in: x[a + XP],
            rock_xp_in: x[b + XP],
            tilt_p1_psi: x[a + P1],
            tilt_p2_psi: x[a + P2],
            rock_p1_psi: x[b + P1],
            rock_p2_psi: x[b + P2],
            tilt_dp_psi: x[a + P1] - x[a + P2],
            rock_dp_psi: x[b + P1] - x[b + P2],
            tilt_ps_psi: r.pressure[0],
            rock_ps_psi: r.pressure[1],
            tilt_qs_cis: r.flow[0],
            rock_qs_cis: r.flow[1],
            tilt_th_inlbf: x[a + TH],
            rock_th_inlbf: x[b + TH],
            tilt_meas_deg: self.sensing.votes[0][0].selected,
            rock_meas_deg: self.sensing.votes[1][0].selected,
            tilt_meas_dp_psi: self.sensing.votes[0][1].selected,
            rock_meas_dp_psi: self.sensing.votes[1][1].selected,
        }
    }

    fn log_sample(&mut self, t: f64) {
        let s = self.sample(t);
        self.ring.push(s);
        let rule = FireRule { params: &self.params, controller: self.controller.kind(), commands: &self.commands };
        let fired = self.schedule.sampled(t, &s, &mut self.log, &rule);
        self.after_firing(fired, t);
        if let Some(rec) = &mut self.recording.recorder
            && let Err(e) = rec.write(&s)
        {
            self.recording_failed(t, e);
        }
    }

    /// Hand the recording's waiting rows to the operating system: all of them (`now`, on a
    /// halt or before the program ends), or those older than the recorder's 50 ms bound (the
    /// consoles call this every frame, so rows of a paused run go out too).
    pub fn hand_over_recording(&mut self, t: f64, now: bool) {
        if let Some(rec) = &mut self.recording.recorder {
            let result = if now { rec.hand_over() } else { rec.hand_over_if_due() };
            if let Err(e) = result {
                self.recording_failed(t, e);
            }
        }
    }

    /// A write failed: the recording stops with an alarm, the file ending on a whole row.
    fn recording_failed(&mut self, t: f64, e: RecordError) {
        self.log_push((t, format!("ALARM recording stopped: {e}")));
        self.watch.alarms.set(AlarmKind::RecordingFailed, true, t);
        self.recording = Recording { recorder: None, error: Some(e) };
    }

    /// The last vote of a transducer triplex.
    #[must_use]
    pub fn vote(&self, axis: Axis, kind: Transducer) -> &Vote {
        &self.sensing.votes[axis.index()][match kind {
            Transducer::Position => 0,
            Transducer::Pressure => 1,
        }]
    }

    /// The triplexes with their faults.
    #[must_use]
    pub fn sensors(&self) -> &Sensors {
        &self.sensing.sensors
    }
}
