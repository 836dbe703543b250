//! The malfunctions the command language names (`tm`, `pump`, `xducer`, `arm FAULT`): each a
//! part's fault or its repair, the engine's event for it, and the instructor's menu of them.

use std::fmt;

use crate::control::sensing::{SensorFault, Transducer};
use crate::model::axes::Axis;
use crate::sim::event::Event;

/// A malfunction (or its repair) of one part: what `tm`, `pump` and `xducer` name.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// Working torque motors on a servovalve (0 to 3).
    TorqueMotors(Axis, u8),
    /// Fail (true) or restore a pump.
    Pump(Axis, bool),
    /// Fail or heal a transducer channel (0-2; shown 1-3).
    Transducer(Axis, Transducer, u8, Option<SensorFault>),
}

impl Fault {
    /// The engine's event for it.
    #[must_use]
    pub fn event(self) -> Event {
        match self {
            Fault::TorqueMotors(axis, working) => Event::TorqueMotors { axis, working },
            Fault::Pump(pump, failed) => Event::Pump { pump, failed },
            Fault::Transducer(axis, kind, channel, fault) => Event::Transducer { axis, kind, channel, fault },
        }
    }
}

/// The malfunctions the engine knows, by category, as an instructor's menu lists them:
/// each a fault to fire now, at a time or on a condition (`arm FAULT …`).
#[must_use]
pub fn malfunctions() -> Vec<(&'static str, Fault)> {
    use crate::control::sensing::SensorFault as S;
    let mut out =
        vec![("supply and pumps", Fault::Pump(Axis::Tilt, true)), ("supply and pumps", Fault::Pump(Axis::Rock, true))];
    for axis in [Axis::Tilt, Axis::Rock] {
        for n in [2, 1, 0] {
            out.push(("servovalves and torque motors", Fault::TorqueMotors(axis, n)));
        }
    }
    for axis in [Axis::Tilt, Axis::Rock] {
        for kind in [Transducer::Position, Transducer::Pressure] {
            for f in [S::HardOver, S::Stuck, S::FailZero] {
                out.push(("transducers", Fault::Transducer(axis, kind, 0, Some(f))));
            }
        }
    }
    out
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::TorqueMotors(axis, n) => write!(f, "tm {} {n}", axis.name()),
            Fault::Pump(pump, failed) => {
                write!(f, "pump {} {}", ["a", "b"][pump.index()], if *failed { "fail" } else { "restore" })
            }
            Fault::Transducer(axis, kind, ch, fault) => {
                write!(f, "xducer {} {} {} {}", axis.name(), kind.name(), ch + 1, fault.map_or("ok", SensorFault::name))
            }
        }
    }
}
