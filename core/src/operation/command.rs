//! The command language: what an operator (at a keyboard, a button, a script or, later, the
//! network) asks a session for, as a typed [`Command`]. Text is read with [`FromStr`] and
//! written back with [`Display`], so that `line.parse::<Command>()` of a command's display is
//! the command again (a saved line replays as typed). Reading needs no session: whether a
//! command can be carried out *now* (a time that has passed, a rate out of range, a gimbal
//! limit) is the session's to say when it executes it, as a [`CommandError`].
//!
//! [`FromStr`]: std::str::FromStr
//! [`Display`]: std::fmt::Display

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use crate::control::sensing::{SensorFault, Transducer};
use crate::diag::Num;
use crate::kinds::{ControllerKind, SupplyKind};
use crate::model::axes::Axis;
use crate::operation::authority::{Privilege, Role};
use crate::sim::alarms::AlarmKind;
use crate::sim::event::Channel;
use crate::sim::pacing::Rate;
use crate::sim::telemetry::{COLUMNS, column};
use crate::sim::trigger::{Condition, OperatorAction, Repeat};
use crate::sim::waveform::{Shape, Waveform};

mod fault;
mod forms;

pub use fault::{Fault, malfunctions};
pub(crate) use forms::help;
pub use forms::{FORMS, Form};

/// When an armed malfunction applies.
#[derive(Debug, Clone, PartialEq)]
pub enum When {
    /// Now.
    Now,
    /// When simulated time reaches this, s.
    At(f64),
    /// When a condition holds (a signal passing a value, an alarm, an operator action).
    On(Condition),
}

/// Something the operator asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum Command {
    /// Command a waveform on a channel; its start is taken as now.
    Set {
        /// Channel.
        channel: Channel,
        /// Shape, amplitude, frequency, offset, width (start is ignored).
        waveform: Waveform,
    },
    /// Move a channel's command by this much from its present value: a hold at the new
    /// value, rounded to 0.01 (the nudge keys and buttons).
    Nudge(Channel, f64),
    /// Switch the controller.
    Controller(ControllerKind),
    /// Switch to the next loop closure design (and open loop with `true`: the expert view).
    NextController(bool),
    /// Switch the supply.
    Supply(SupplyKind),
    /// Switch to the next supply.
    NextSupply,
    /// Inject or repair a malfunction now.
    Fault(Fault),
    /// Lose one more torque motor on a servovalve (3 → 2 → 1 → 0, then all three back).
    NextTorqueMotors(Axis),
    /// Fail a healthy pump, restore a failed one.
    TogglePump(Axis),
    /// Freeze (true) or resume simulated time.
    Freeze(bool),
    /// Freeze when running, resume when frozen.
    ToggleFreeze,
    /// Back to the initial conditions.
    Reset,
    /// Run rate.
    Rate(Rate),
    /// Motor action time, s.
    MotorTime(f64),
    /// Start recording (a file name, or one chosen in the recording folder).
    Record(Option<PathBuf>),
    /// Stop recording.
    StopRecording,
    /// Start a recording in the recording folder, or stop the one running.
    ToggleRecording,
    /// Acknowledge the alarms.
    Acknowledge,
    /// Save the session so far as a scenario file that replays it.
    Save(PathBuf),
    /// Keep the whole simulation state under a name.
    Snapshot(String),
    /// Open a saved session at its end: replayed headless, it reaches the state it was saved
    /// in exactly (the engine is deterministic), so a saved session is a snapshot on file.
    Load(PathBuf),
    /// Stop a load under way (a long saved session replays over many frames).
    CancelLoad,
    /// Write the debrief now.
    Debrief,
    /// Return to a named snapshot exactly.
    Restore(String),
    /// Go back to the latest automatic snapshot at or before this time, s.
    Rewind(f64),
    /// Arm a malfunction: now, at a time, or when a condition holds.
    Arm {
        /// The malfunction.
        fault: Fault,
        /// When.
        when: When,
        /// Seconds from the condition to the fault.
        delay: f64,
        /// Once or every time.
        repeat: Repeat,
    },
    /// Disarm the armed malfunction with this identifier (as `armed` lists them; an
    /// identifier is never reused).
    Disarm(usize),
    /// List what is armed.
    Armed,
    /// Start the lesson from its briefing.
    Start,
    /// Write a note in the event log (the instructor's, in a lesson).
    Note(String),
    /// In review: put the run at this time, s.
    Seek(f64),
    /// In review: to the next mark on the timeline (true) or the previous one.
    Mark(bool),
}

impl Command {
    /// The privilege a command needs in a lesson, if any (an absolute command: relative ones
    /// are resolved first, so `toggle pump a` needs what `pump a fail` needs).
    #[must_use]
    pub fn privilege(&self) -> Option<Privilege> {
        match self {
            Command::Fault(_)
            | Command::NextTorqueMotors(_)
            | Command::TogglePump(_)
            | Command::MotorTime(_)
            | Command::Arm { when: When::Now, .. } => Some(Privilege::Faults),
            Command::Arm { .. } | Command::Disarm(_) | Command::Armed => Some(Privilege::Arming),
            Command::Freeze(_) | Command::ToggleFreeze => Some(Privilege::Freeze),
            Command::Rate(_) => Some(Privilege::Rate),
            Command::Snapshot(_) | Command::Restore(_) | Command::Rewind(_) | Command::Seek(_) | Command::Mark(_) => {
                Some(Privilege::Rewind)
            }
            Command::Reset | Command::Load(_) | Command::CancelLoad => Some(Privilege::LessonControl),
            Command::Note(_) => Some(Privilege::Notes),
            Command::Set { .. }
            | Command::Nudge(..)
            | Command::Controller(_)
            | Command::NextController(_)
            | Command::Supply(_)
            | Command::NextSupply
            | Command::Record(_)
            | Command::StopRecording
            | Command::ToggleRecording
            | Command::Acknowledge
            | Command::Save(_)
            | Command::Debrief
            | Command::Start => None,
        }
    }
}

/// Why a command was refused: what refused it, and the limit where there is one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CommandError {
    /// The text is not a command of the language.
    #[error("{0}")]
    Syntax(String),
    /// A number outside what the console or the model allows.
    #[error("{what} {}: {limit}", crate::diag::short(*value))]
    OutOfRange {
        /// What the number is.
        what: &'static str,
        /// The number given.
        value: f64,
        /// The range allowed, in words (`choose 0.01 to 10, or max`).
        limit: &'static str,
    },
    /// A rule of the configuration refused it (the same rule a scenario file's event meets):
    /// the field and why.
    #[error("{field}: {reason}")]
    Rule {
        /// The field the rule is about (`amplitude`, `frequency`, …).
        field: String,
        /// Why, with the limit.
        reason: String,
    },
    /// A valid command that cannot be carried out in the session's present state.
    #[error("{0}")]
    NotNow(String),
    /// Its author may not do this here: a trainee asked for what is the instructor's in a
    /// lesson.
    #[error("`{command}`: {reason} (this console has the {role}'s authority)")]
    NotAllowed {
        /// The command, as typed back.
        command: String,
        /// Who asked.
        role: Role,
        /// Why not, in words.
        reason: &'static str,
    },
    /// Carrying it out failed (a file that cannot be written or read).
    #[error("{0}")]
    Failed(String),
}

/// What a carried-out command changed, so that a face can follow (charts back to live after
/// a jump in time, say) without reading the message.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Effect {
    /// The model: a command, a switch, a fault, an acknowledgement, an armed trigger.
    Model,
    /// How time runs: freeze, resume, rate.
    Pacing,
    /// Recording started or stopped.
    Recording,
    /// Simulated time jumped: reset, restore, rewind, load.
    Jump,
    /// Nothing changed; something was reported or written (armed list, save, snapshot,
    /// debrief).
    Report,
}

/// A command carried out: the operator's confirmation, and what it changed.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The confirmation a console shows (`pitch ← step 1 at 2.000 s`).
    pub message: String,
    /// What it changed.
    pub effect: Effect,
}

impl Outcome {
    pub(crate) fn new(effect: Effect, message: impl Into<String>) -> Self {
        Self { message: message.into(), effect }
    }
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Command::Set { channel, waveform: w } => {
                let ch = channel.name();
                let offset =
                    |f: &mut fmt::Formatter<'_>| if w.offset == 0.0 { Ok(()) } else { write!(f, " {}", Num(w.offset)) };
                match w.shape {
                    Shape::Hold => write!(f, "hold {ch} {}", Num(w.offset)),
                    Shape::Step => write!(f, "step {ch} {}", Num(w.amplitude)).and_then(|()| offset(f)),
                    Shape::Sine | Shape::Square => {
                        write!(f, "{} {ch} {} {}", w.shape.name(), Num(w.amplitude), Num(w.frequency))
                            .and_then(|()| offset(f))
                    }
                    Shape::Pulse => {
                        write!(f, "pulse {ch} {} {}", Num(w.amplitude), Num(w.width)).and_then(|()| offset(f))
                    }
                }
            }
            Command::Nudge(ch, d) => write!(f, "nudge {} {}", ch.name(), Num(*d)),
            Command::Controller(k) => write!(f, "controller {}", k.name()),
            Command::NextController(open_loop) => {
                write!(f, "next controller{}", if *open_loop { " open_loop" } else { "" })
            }
            Command::Supply(k) => write!(f, "supply {}", k.name()),
            Command::NextSupply => write!(f, "next supply"),
            Command::Fault(fault) => write!(f, "{fault}"),
            Command::NextTorqueMotors(axis) => write!(f, "next tm {}", axis.name()),
            Command::TogglePump(pump) => write!(f, "toggle pump {}", ["a", "b"][pump.index()]),
            Command::Freeze(true) => write!(f, "freeze"),
            Command::Freeze(false) => write!(f, "resume"),
            Command::ToggleFreeze => write!(f, "toggle freeze"),
            Command::Reset => write!(f, "reset"),
            Command::Rate(Rate::Factor(x)) => write!(f, "rate {}", Num(*x)),
            Command::Rate(Rate::Unlimited) => write!(f, "rate max"),
            Command::MotorTime(t) => write!(f, "motor {}", Num(*t)),
            Command::Record(None) => write!(f, "record"),
            Command::Record(Some(p)) => write!(f, "record {}", p.display()),
            Command::StopRecording => write!(f, "stop"),
            Command::ToggleRecording => write!(f, "toggle record"),
            Command::Acknowledge => write!(f, "ack"),
            Command::Save(p) => write!(f, "save {}", p.display()),
            Command::Snapshot(n) => write!(f, "snapshot {n}"),
            Command::Load(p) => write!(f, "load {}", p.display()),
            Command::CancelLoad => write!(f, "cancel load"),
            Command::Debrief => write!(f, "debrief"),
            Command::Restore(n) => write!(f, "restore {n}"),
            Command::Rewind(t) => write!(f, "rewind {}", Num(*t)),
            Command::Arm { fault, when, delay, repeat } => {
                write!(f, "arm {fault}")?;
                match when {
                    When::Now => {}
                    When::At(t) => write!(f, " at {}", Num(*t))?,
                    When::On(Condition::Above { column, value }) => {
                        write!(f, " when {} above {}", COLUMNS[*column], Num(*value))?;
                    }
                    When::On(Condition::Below { column, value }) => {
                        write!(f, " when {} below {}", COLUMNS[*column], Num(*value))?;
                    }
                    When::On(Condition::AlarmRaised(None)) => write!(f, " on alarm any")?,
                    When::On(Condition::AlarmRaised(Some(k))) => write!(f, " on alarm {k}")?,
                    When::On(Condition::AlarmAcknowledged) => write!(f, " on ack")?,
                    When::On(Condition::Operator(a)) => write!(f, " on operator {}", a.name())?,
                }
                if *delay != 0.0 {
                    write!(f, " delay {}", Num(*delay))?;
                }
                if *repeat == Repeat::Every {
                    write!(f, " every")?;
                }
                Ok(())
            }
            Command::Disarm(n) => write!(f, "disarm {n}"),
            Command::Armed => write!(f, "armed"),
            Command::Start => write!(f, "start"),
            Command::Note(text) => write!(f, "note {text}"),
            Command::Seek(t) => write!(f, "seek {}", Num(*t)),
            Command::Mark(true) => write!(f, "mark next"),
            Command::Mark(false) => write!(f, "mark prev"),
        }
    }
}

fn syntax(m: impl Into<String>) -> CommandError {
    CommandError::Syntax(m.into())
}

/// A finite number, or what is wrong with the word.
fn number(w: Option<&&str>, what: &str) -> Result<f64, CommandError> {
    let s = w.ok_or_else(|| syntax(format!("missing {what}")))?;
    let v: f64 = s.parse().map_err(|_| syntax(format!("`{s}` is not a number ({what})")))?;
    if v.is_finite() { Ok(v) } else { Err(syntax(format!("{what} must be finite"))) }
}

fn optional(w: &[&str], i: usize) -> Result<f64, CommandError> {
    w.get(i).map_or(Ok(0.0), |s| s.parse::<f64>().map_err(|_| syntax(format!("`{s}` is not a number"))))
}

fn channel(w: &[&str], i: usize) -> Result<Channel, CommandError> {
    let name =
        w.get(i).ok_or_else(|| syntax("missing channel (pitch, yaw, tilt, rock, tilt_current, rock_current)"))?;
    Channel::from_name(name).ok_or_else(|| syntax(format!("unknown channel `{name}`")))
}

fn axis(w: &[&str], i: usize) -> Result<Axis, CommandError> {
    let name = w.get(i).ok_or_else(|| syntax("missing actuator (tilt or rock)"))?;
    Axis::from_name(name).ok_or_else(|| syntax(format!("unknown actuator `{name}` (tilt/A or rock/B)")))
}

/// The rest of the line from word `i` on, as one argument (a file name may have spaces).
fn rest(line: &str, i: usize) -> Option<String> {
    let mut s = line.trim_start();
    for _ in 0..i {
        s = s.split_once(char::is_whitespace).map_or("", |(_, r)| r).trim_start();
    }
    let s = s.trim_end();
    (!s.is_empty()).then(|| s.to_string())
}

fn fault(w: &[&str]) -> Result<Fault, CommandError> {
    match w.first().copied() {
        Some("tm") => {
            let n = number(w.get(2), "working torque motors (0-3)")?;
            if !(0.0..=3.0).contains(&n) || n.fract() != 0.0 {
                return Err(CommandError::OutOfRange {
                    what: "torque motors",
                    value: n,
                    limit: "a servovalve has 0 to 3 working",
                });
            }
            Ok(Fault::TorqueMotors(axis(w, 1)?, n as u8))
        }
        Some("pump") => {
            let failed = match w.get(2).copied() {
                Some("fail") => true,
                Some("restore" | "ok") => false,
                _ => return Err(syntax("pump A|B fail|restore")),
            };
            Ok(Fault::Pump(axis(w, 1)?, failed))
        }
        Some("xducer" | "transducer") => {
            let kind = w
                .get(2)
                .and_then(|k| Transducer::from_name(k))
                .ok_or_else(|| syntax("xducer tilt|rock position|pressure 1-3 fault"))?;
            let ch = number(w.get(3), "channel (1-3)")?;
            if !(ch == 1.0 || ch == 2.0 || ch == 3.0) {
                return Err(CommandError::OutOfRange {
                    what: "channel",
                    value: ch,
                    limit: "a triplex has channels 1, 2 and 3",
                });
            }
            let fault = match w.get(4).copied() {
                Some("ok" | "none" | "heal") => None,
                Some(f) => Some(
                    SensorFault::from_name(f)
                        .ok_or_else(|| syntax(format!("unknown fault `{f}` (fail_zero, hard_over, stuck, ok)")))?,
                ),
                None => return Err(syntax("missing fault (fail_zero, hard_over, stuck, ok)")),
            };
            Ok(Fault::Transducer(axis(w, 1)?, kind, ch as u8 - 1, fault))
        }
        _ => Err(syntax("a malfunction is a torque motor (tm), pump or transducer (xducer) fault")),
    }
}

/// `arm FAULT [at T | when SIGNAL above|below V | on alarm NAME|any | on ack | on operator
/// ACTION] [delay D] [every]`.
fn arm(w: &[&str]) -> Result<Command, CommandError> {
    const KEYS: [&str; 5] = ["at", "when", "on", "delay", "every"];
    let split = w.iter().position(|x| KEYS.contains(x)).unwrap_or(w.len());
    if split == 0 {
        return Err(syntax(
            "arm FAULT [at T | when SIGNAL above|below V | on alarm NAME | on ack | on operator ACTION] [delay D] [every]",
        ));
    }
    let fault = fault(&w[..split])?;
    let rest = &w[split..];
    let (mut when, mut delay, mut repeat) = (When::Now, 0.0, Repeat::Once);
    let mut i = 0;
    while i < rest.len() {
        match rest[i] {
            "at" => {
                let at = number(rest.get(i + 1), "time (s)")?;
                if !(0.0..=crate::sim::command_rule::MAX_DURATION).contains(&at) {
                    return Err(CommandError::OutOfRange { what: "time", value: at, limit: "choose 0 to 86400 s" });
                }
                when = When::At(at);
                i += 2;
            }
            "when" => {
                let sig = rest.get(i + 1).ok_or_else(|| syntax("when SIGNAL above|below VALUE"))?;
                let column = column(sig).ok_or_else(|| {
                    syntax(format!("unknown signal `{sig}` (a telemetry column: pitch_deg, tilt_ps_psi, …)"))
                })?;
                let value = number(rest.get(i + 3), "threshold")?;
                // The file's rule, so that a session saved with it loads.
                crate::sim::trigger::check_threshold(value)
                    .map_err(|m| CommandError::Rule { field: "threshold".into(), reason: m })?;
                when = When::On(match rest.get(i + 2).copied() {
                    Some("above") => Condition::Above { column, value },
                    Some("below") => Condition::Below { column, value },
                    _ => return Err(syntax("when SIGNAL above|below VALUE")),
                });
                i += 4;
            }
            "on" => match (rest.get(i + 1).copied(), rest.get(i + 2).copied()) {
                (Some("ack"), _) => {
                    when = When::On(Condition::AlarmAcknowledged);
                    i += 2;
                }
                (Some("alarm"), Some(name)) => {
                    let known = AlarmKind::NAMES;
                    if name != "any" && !known.contains(&name) {
                        return Err(syntax(format!("unknown alarm `{name}`: any, {}", known.join(", "))));
                    }
                    when = When::On(Condition::AlarmRaised((name != "any").then(|| name.to_string())));
                    i += 3;
                }
                (Some("operator"), Some(a)) => {
                    let action = OperatorAction::from_name(a).ok_or_else(|| {
                        syntax(format!("unknown operator action `{a}`: supply, controller, acknowledge, command"))
                    })?;
                    when = When::On(Condition::Operator(action));
                    i += 3;
                }
                _ => return Err(syntax("on alarm NAME|any · on ack · on operator ACTION")),
            },
            "delay" => {
                delay = number(rest.get(i + 1), "delay (s)")?;
                if !(0.0..=crate::sim::trigger::MAX_DELAY).contains(&delay) {
                    return Err(CommandError::OutOfRange { what: "delay", value: delay, limit: "choose 0 to 86400 s" });
                }
                i += 2;
            }
            "every" => {
                repeat = Repeat::Every;
                i += 1;
            }
            other => return Err(syntax(format!("`{other}`: expected at, when, on, delay or every"))),
        }
    }
    if when == When::Now && (delay > 0.0 || repeat == Repeat::Every) {
        return Err(syntax("delay and every need a condition (at, when or on)"));
    }
    Ok(Command::Arm { fault, when, delay, repeat })
}

/// Longest command line, characters: the same on every face (a console's line, a remote
/// console's message, a script's `execute`); the longest command is some 80.
pub const MAX_LINE: usize = 1_000;

impl FromStr for Command {
    type Err = CommandError;

    /// One line of the language (see [`FORMS`]).
    fn from_str(line: &str) -> Result<Self, CommandError> {
        if line.chars().count() > MAX_LINE {
            return Err(syntax(format!("a line longer than {MAX_LINE} characters: no command is")));
        }
        let w: Vec<&str> = line.split_whitespace().collect();
        let Some(&verb) = w.first() else { return Err(syntax("empty command")) };
        Ok(match verb {
            "hold" | "step" | "sine" | "square" | "pulse" => {
                let c = channel(&w, 1)?;
                let amp = number(w.get(2), "amplitude")?;
                let (shape, frequency, width, offset_at) = match verb {
                    "hold" => (Shape::Hold, 0.0, 0.0, None),
                    "step" => (Shape::Step, 0.0, 0.0, Some(3)),
                    "sine" => (Shape::Sine, number(w.get(3), "frequency (Hz)")?, 0.0, Some(4)),
                    "square" => (Shape::Square, number(w.get(3), "frequency (Hz)")?, 0.0, Some(4)),
                    _ => (Shape::Pulse, 0.0, number(w.get(3), "width (s)")?, Some(4)),
                };
                let offset = offset_at.map_or(Ok(0.0), |i| optional(&w, i))?;
                let wf = Waveform::from_fields(shape, amp, frequency, offset, width);
                Command::Set { channel: c, waveform: wf }
            }
            "nudge" => Command::Nudge(channel(&w, 1)?, number(w.get(2), "change")?),
            "controller" | "ctl" => {
                let name = w.get(1).ok_or_else(|| syntax("missing controller (ilcu, flcu, flp, open_loop)"))?;
                Command::Controller(
                    ControllerKind::from_name(name).ok_or_else(|| syntax(format!("unknown controller `{name}`")))?,
                )
            }
            "supply" => {
                let name = w.get(1).ok_or_else(|| syntax("missing supply (hpu, ghu, ghu_accumulator)"))?;
                Command::Supply(
                    SupplyKind::ALL
                        .into_iter()
                        .find(|k| k.name() == *name)
                        .ok_or_else(|| syntax(format!("unknown supply `{name}`")))?,
                )
            }
            "next" => match (w.get(1).copied(), w.get(2).copied()) {
                (Some("controller"), None) => Command::NextController(false),
                (Some("controller"), Some("open_loop")) => Command::NextController(true),
                (Some("supply"), None) => Command::NextSupply,
                (Some("tm"), Some(_)) => Command::NextTorqueMotors(axis(&w, 2)?),
                _ => return Err(syntax("next controller [open_loop] · next supply · next tm tilt|rock")),
            },
            "toggle" => match w.get(1).copied() {
                Some("freeze") => Command::ToggleFreeze,
                Some("record") => Command::ToggleRecording,
                Some("pump") => Command::TogglePump(axis(&w, 2)?),
                _ => return Err(syntax("toggle freeze · toggle record · toggle pump a|b")),
            },
            "tm" | "pump" | "xducer" | "transducer" => Command::Fault(fault(&w)?),
            "freeze" => Command::Freeze(true),
            "resume" => Command::Freeze(false),
            "reset" => Command::Reset,
            "rate" => match w.get(1).copied() {
                Some("max") => Command::Rate(Rate::Unlimited),
                _ => Command::Rate(Rate::Factor(number(w.get(1), "rate (0.1, 0.5, 1 or max)")?)),
            },
            "motor" => Command::MotorTime(number(w.get(1), "motor action time (s)")?),
            "record" => Command::Record(rest(line, 1).map(PathBuf::from)),
            "stop" => Command::StopRecording,
            "ack" => Command::Acknowledge,
            "save" => Command::Save(PathBuf::from(rest(line, 1).ok_or_else(|| syntax("save FILE.toml"))?)),
            "arm" => arm(&w[1..])?,
            "disarm" => {
                let n = number(w.get(1), "number of the armed malfunction (see `armed`)")?;
                if n < 1.0 || n.fract() != 0.0 {
                    return Err(CommandError::OutOfRange {
                        what: "armed malfunction",
                        value: n,
                        limit: "they are numbered from 1 (see `armed`)",
                    });
                }
                Command::Disarm(n as usize)
            }
            "armed" => Command::Armed,
            "start" => Command::Start,
            "seek" => Command::Seek(number(w.get(1), "time to review (s)")?),
            "mark" => match w.get(1).copied() {
                Some("next") => Command::Mark(true),
                Some("prev") => Command::Mark(false),
                _ => return Err(syntax("mark next · mark prev")),
            },
            "note" => Command::Note(rest(line, 1).ok_or_else(|| syntax("note TEXT"))?),
            "snapshot" => Command::Snapshot(rest(line, 1).ok_or_else(|| syntax("snapshot NAME"))?),
            "load" => {
                Command::Load(PathBuf::from(rest(line, 1).ok_or_else(|| syntax("load FILE.toml (a saved session)"))?))
            }
            "debrief" => Command::Debrief,
            "cancel" => match w.get(1).copied() {
                Some("load") | None => Command::CancelLoad,
                _ => return Err(syntax("cancel load")),
            },
            "restore" => Command::Restore(rest(line, 1).ok_or_else(|| syntax("restore NAME"))?),
            "rewind" => Command::Rewind(number(w.get(1), "time to rewind to (s)")?),
            _ => return Err(syntax(format!("unknown command `{verb}` (press ? for help)"))),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn every_form_of_the_help_parses_and_reads_back() {
        for f in FORMS {
            let c: Command = f.example.parse().unwrap_or_else(|e| panic!("{}: {e}", f.example));
            let verbs = f.syntax.trim_start_matches("in review: ").split(' ').next().unwrap_or("");
            let verb = f.example.split(' ').next().unwrap_or("");
            assert!(verbs.split('|').any(|v| v == verb), "{} is not a line of {}", f.example, f.syntax);
            assert_eq!(c.to_string().parse::<Command>().ok(), Some(c), "{}", f.example);
        }
        assert!(help().starts_with("step|hold CH A [offset] · sine|square"));
        assert_eq!(help().split(" · ").count(), FORMS.len());
    }

    fn finite() -> impl Strategy<Value = f64> {
        prop_oneof![-1e3..1e3f64, any::<f64>().prop_filter("finite", |x| x.is_finite()), Just(0.0), Just(0.5)]
    }

    fn threshold() -> impl Strategy<Value = f64> {
        prop_oneof![-1e3..1e3f64, -1e7..=1e7f64, Just(0.0), Just(1e7), Just(-1e7)]
    }

    fn name() -> impl Strategy<Value = String> {
        "[a-z0-9_./-]{1,12}( [a-z0-9_.-]{1,6})?"
    }

    fn axis() -> impl Strategy<Value = Axis> {
        prop_oneof![Just(Axis::Tilt), Just(Axis::Rock)]
    }

    fn fault() -> impl Strategy<Value = Fault> {
        prop_oneof![
            (axis(), 0..=3u8).prop_map(|(a, n)| Fault::TorqueMotors(a, n)),
            (axis(), any::<bool>()).prop_map(|(a, f)| Fault::Pump(a, f)),
            (
                axis(),
                prop_oneof![Just(Transducer::Position), Just(Transducer::Pressure)],
                0..3u8,
                prop_oneof![
                    Just(None),
                    Just(Some(SensorFault::FailZero)),
                    Just(Some(SensorFault::HardOver)),
                    Just(Some(SensorFault::Stuck))
                ]
            )
                .prop_map(|(a, k, c, f)| Fault::Transducer(a, k, c, f)),
        ]
    }

    fn when() -> impl Strategy<Value = When> {
        prop_oneof![
            // What the language accepts (a file's ranges): times within a day, thresholds
            // within ±1e7.
            (0.0..=86_400.0f64).prop_map(When::At),
            (0..COLUMNS.len(), threshold()).prop_map(|(column, value)| When::On(Condition::Above { column, value })),
            (0..COLUMNS.len(), threshold()).prop_map(|(column, value)| When::On(Condition::Below { column, value })),
            Just(When::On(Condition::AlarmRaised(None))),
            (0..AlarmKind::NAMES.len())
                .prop_map(|i| When::On(Condition::AlarmRaised(Some(AlarmKind::NAMES[i].to_string())))),
            Just(When::On(Condition::AlarmAcknowledged)),
            (0..OperatorAction::ALL.len()).prop_map(|i| When::On(Condition::Operator(OperatorAction::ALL[i]))),
        ]
    }

    fn waveform() -> impl Strategy<Value = Waveform> {
        (0..5usize, finite(), finite(), finite()).prop_map(|(shape, a, b, offset)| match shape {
            0 => Waveform::hold(a),
            1 => Waveform::step(a, 0.0).with_offset(offset),
            2 => Waveform::sine(a, b, 0.0).with_offset(offset),
            3 => Waveform::square(a, b, 0.0).with_offset(offset),
            _ => Waveform::pulse(a, 0.0, b).with_offset(offset),
        })
    }

    fn command() -> impl Strategy<Value = Command> {
        let channel = (0..Channel::ALL.len()).prop_map(|i| Channel::ALL[i]);
        prop_oneof![
            (channel.clone(), waveform()).prop_map(|(channel, waveform)| Command::Set { channel, waveform }),
            (channel, finite()).prop_map(|(c, d)| Command::Nudge(c, d)),
            (0..ControllerKind::ALL.len()).prop_map(|i| Command::Controller(ControllerKind::ALL[i])),
            any::<bool>().prop_map(Command::NextController),
            (0..SupplyKind::ALL.len()).prop_map(|i| Command::Supply(SupplyKind::ALL[i])),
            Just(Command::NextSupply),
            fault().prop_map(Command::Fault),
            axis().prop_map(Command::NextTorqueMotors),
            axis().prop_map(Command::TogglePump),
            any::<bool>().prop_map(Command::Freeze),
            Just(Command::ToggleFreeze),
            Just(Command::Reset),
            finite().prop_map(|x| Command::Rate(Rate::Factor(x))),
            Just(Command::Rate(Rate::Unlimited)),
            finite().prop_map(Command::MotorTime),
            proptest::option::of(name()).prop_map(|p| Command::Record(p.map(PathBuf::from))),
            Just(Command::StopRecording),
            Just(Command::ToggleRecording),
            Just(Command::Acknowledge),
            name().prop_map(|p| Command::Save(PathBuf::from(p))),
            name().prop_map(Command::Snapshot),
            name().prop_map(|p| Command::Load(PathBuf::from(p))),
            Just(Command::Debrief),
            Just(Command::CancelLoad),
            name().prop_map(Command::Restore),
            finite().prop_map(Command::Rewind),
            (fault(), prop_oneof![Just(When::Now), when()], 0.0..86_400.0f64, any::<bool>()).prop_map(
                |(fault, when, delay, every)| {
                    let timed = when != When::Now;
                    Command::Arm {
                        fault,
                        when,
                        delay: if timed { delay } else { 0.0 },
                        repeat: if timed && every { Repeat::Every } else { Repeat::Once },
                    }
                }
            ),
            (1..10_000usize).prop_map(Command::Disarm),
            Just(Command::Armed),
            Just(Command::Start),
            name().prop_map(Command::Note),
            finite().prop_map(Command::Seek),
            any::<bool>().prop_map(Command::Mark),
        ]
    }

    proptest! {
        #[test]
        fn a_command_reads_back_from_its_display(c in command()) {
            let line = c.to_string();
            prop_assert_eq!(line.parse::<Command>(), Ok(c), "{}", line);
        }

        #[test]
        fn any_text_reads_as_a_command_or_a_refusal_never_a_panic(line in "\\PC{0,60}") {
            let _ = line.parse::<Command>();
        }
    }

    #[test]
    fn the_language_reads_as_the_help_says() {
        let step: Command = "step pitch 2".parse().expect("step");
        assert_eq!(step, Command::Set { channel: Channel::Pitch, waveform: Waveform::step(2.0, 0.0) });
        assert_eq!("pump B fail".parse(), Ok(Command::Fault(Fault::Pump(Axis::Rock, true))));
        assert_eq!("save my run.toml".parse(), Ok(Command::Save(PathBuf::from("my run.toml"))));
        assert_eq!(
            "arm pump a fail at 5".parse(),
            Ok(Command::Arm {
                fault: Fault::Pump(Axis::Tilt, true),
                when: When::At(5.0),
                delay: 0.0,
                repeat: Repeat::Once
            })
        );
        assert_eq!(
            "tm tilt 4".parse::<Command>(),
            Err(CommandError::OutOfRange {
                what: "torque motors",
                value: 4.0,
                limit: "a servovalve has 0 to 3 working"
            })
        );
        assert_eq!(
            "tm tilt 4".parse::<Command>().map_err(|e| e.to_string()),
            Err("torque motors 4: a servovalve has 0 to 3 working".into())
        );
        assert!(matches!("warp 9".parse::<Command>(), Err(CommandError::Syntax(m)) if m.contains("unknown command")));
        assert_eq!(Num(1e308).to_string(), "1e308", "short, with an exponent");
        assert_eq!(Num(0.25).to_string(), "0.25");
    }
}
