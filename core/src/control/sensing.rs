//! Redundant sensing: three differential pressure transducers per actuator and three LVDTs
//! per nozzle position transducer, mid-value selected (Sec 2, "Other examples of redundancy").
//!
//! The median of three passes any single failed channel: with one channel wrong the selected
//! value lies between the two good ones. A second fault on the same triplex can win the
//! vote, and the loop then acts on a wrong measurement. A channel further than a threshold
//! from the selected value is flagged as disagreeing, for the operator's alarms.

/// Which kind of transducer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Transducer {
    /// Nozzle position (LVDT), deg.
    Position,
    /// Actuator differential pressure, psi.
    Pressure,
}

impl Transducer {
    /// Name in files and messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Transducer::Position => "position",
            Transducer::Pressure => "pressure",
        }
    }

    /// Parse a name.
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        [Transducer::Position, Transducer::Pressure].into_iter().find(|t| t.name() == s)
    }

    /// The reading of a hard-over channel: beyond full scale (assumption).
    #[must_use]
    pub fn hard_over(self) -> f64 {
        match self {
            Transducer::Position => 10.0,
            Transducer::Pressure => 5000.0,
        }
    }

    /// Distance from the selected value beyond which a channel disagrees (assumption).
    #[must_use]
    pub fn disagreement(self) -> f64 {
        match self {
            Transducer::Position => 0.1,
            Transducer::Pressure => 100.0,
        }
    }
}

/// How a channel fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorFault {
    /// Reads zero.
    FailZero,
    /// Reads beyond full scale.
    HardOver,
    /// Holds the value it had when it failed.
    Stuck,
}

impl SensorFault {
    /// Name in files and messages.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            SensorFault::FailZero => "fail_zero",
            SensorFault::HardOver => "hard_over",
            SensorFault::Stuck => "stuck",
        }
    }

    /// Parse a name.
    #[must_use]
    pub fn from_name(s: &str) -> Option<Self> {
        [SensorFault::FailZero, SensorFault::HardOver, SensorFault::Stuck].into_iter().find(|f| f.name() == s)
    }
}

/// Three channels measuring one quantity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Triplex {
    kind: Transducer,
    faults: [Option<SensorFault>; 3],
    /// No fault in force (read at every step: one test instead of three).
    healthy: bool,
    stuck_at: [f64; 3],
    last: [f64; 3],
}

/// One vote.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vote {
    /// Each channel's reading.
    pub channels: [f64; 3],
    /// The mid value.
    pub selected: f64,
    /// Channels further than the threshold from the mid value.
    pub disagreeing: [bool; 3],
}

impl Triplex {
    /// Three healthy channels.
    #[must_use]
    pub fn new(kind: Transducer) -> Self {
        Self { kind, faults: [None; 3], healthy: true, stuck_at: [0.0; 3], last: [0.0; 3] }
    }

    /// Fail channel `ch` (0-2), or heal it with `None`. A stuck channel holds its last reading.
    pub fn set_fault(&mut self, ch: usize, fault: Option<SensorFault>) {
        if let Some(slot) = self.faults.get_mut(ch) {
            *slot = fault;
            self.stuck_at[ch] = self.last[ch];
            self.healthy = self.faults == [None; 3];
        }
    }

    /// The faults in force.
    #[must_use]
    pub fn faults(&self) -> [Option<SensorFault>; 3] {
        self.faults
    }

    /// Whether every channel is healthy (its votes then have no channel disagreeing).
    #[inline]
    #[must_use]
    pub fn is_healthy(&self) -> bool {
        self.healthy
    }

    /// Read the true value `truth` through the three channels and vote.
    #[inline]
    pub fn read(&mut self, truth: f64) -> Vote {
        if self.healthy {
            // All healthy (the usual case): the vote is the truth.
            self.last = [truth; 3];
            return Vote { channels: [truth; 3], selected: truth, disagreeing: [false; 3] };
        }
        let mut channels = [truth; 3];
        for (i, c) in channels.iter_mut().enumerate() {
            *c = match self.faults[i] {
                None => truth,
                Some(SensorFault::FailZero) => 0.0,
                Some(SensorFault::HardOver) => self.kind.hard_over(),
                Some(SensorFault::Stuck) => self.stuck_at[i],
            };
        }
        self.last = channels;
        let [a, b, c] = channels;
        let selected = a.max(b).min(a.min(b).max(c));
        let lim = self.kind.disagreement();
        Vote { channels, selected, disagreeing: channels.map(|x| (x - selected).abs() > lim) }
    }
}

/// Every triplex of the two actuators.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Nozzle position triplex of tilt and rock.
    pub position: [Triplex; 2],
    /// Differential pressure triplex of tilt and rock.
    pub pressure: [Triplex; 2],
}

impl Default for Sensors {
    fn default() -> Self {
        Self { position: [Triplex::new(Transducer::Position); 2], pressure: [Triplex::new(Transducer::Pressure); 2] }
    }
}

impl Sensors {
    /// The triplex of an axis and kind.
    pub fn triplex_mut(&mut self, axis: usize, kind: Transducer) -> &mut Triplex {
        match kind {
            Transducer::Position => &mut self.position[axis],
            Transducer::Pressure => &mut self.pressure[axis],
        }
    }

    /// The triplex of an axis and kind.
    #[must_use]
    pub fn triplex(&self, axis: usize, kind: Transducer) -> &Triplex {
        match kind {
            Transducer::Position => &self.position[axis],
            Transducer::Pressure => &self.pressure[axis],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_fault_is_voted_out_two_can_win() {
        let mut t = Triplex::new(Transducer::Position);
        assert_eq!(t.read(1.0).selected, 1.0);
        t.set_fault(1, Some(SensorFault::HardOver));
        let v = t.read(1.0);
        assert_eq!(v.selected, 1.0);
        assert_eq!(v.disagreeing, [false, true, false]);
        t.set_fault(2, Some(SensorFault::HardOver));
        assert_eq!(t.read(1.0).selected, 10.0, "two hard-over channels outvote the good one");
    }

    #[test]
    fn stuck_channel_holds_its_last_reading() {
        let mut t = Triplex::new(Transducer::Pressure);
        t.read(250.0);
        t.set_fault(0, Some(SensorFault::Stuck));
        t.set_fault(1, Some(SensorFault::FailZero));
        let v = t.read(900.0);
        assert_eq!(v.channels, [250.0, 0.0, 900.0]);
        assert_eq!(v.selected, 250.0);
        t.set_fault(0, None);
        t.set_fault(1, None);
        assert_eq!(t.read(900.0).selected, 900.0);
    }
}
