//! Pacing: follow the wall clock at a chosen rate, and say when the engine falls behind.
//!
//! The core never reads a clock itself; the caller hands in a [`WallClock`] (the consoles a
//! monotonic one, tests a fake). At rate `r` the engine's target is
//! `sim_anchor + r·(wall − wall_anchor)`. Each call to [`Pacer::advance`] steps toward the
//! target within a wall-time budget (one frame), so drawing keeps its frame rate. When the
//! engine lags the target by more than `max_lag` the pacer counts an overrun and re-anchors
//! instead of trying to catch up in a burst.

use crate::sim::engine::{Engine, Halt};

pub use crate::sim::clock::{SharedClock, WallClock};

/// CPU seconds this process has used (user + system; Linux `/proc/self/stat`, 0 elsewhere),
/// for the run figures the consoles report. The engine never reads it.
#[must_use]
pub fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return 0.0 };
    let Some((_, rest)) = stat.rsplit_once(')') else { return 0.0 };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // utime and stime, in clock ticks of 1/100 s on Linux.
    (ticks(11) + ticks(12)) / 100.0
}

/// How fast simulated time runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rate {
    /// Simulated seconds per wall second (0.1, 0.5, 1 …).
    Factor(f64),
    /// As fast as the machine allows within each frame budget.
    Unlimited,
}

impl std::fmt::Display for Rate {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Rate::Factor(r) => write!(f, "{r}×"),
            Rate::Unlimited => write!(f, "max"),
        }
    }
}

/// What one call to [`Pacer::advance`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PaceReport {
    /// Steps taken.
    pub steps: u64,
    /// How far simulated time trails its target after the call, s (0 when unlimited).
    pub lag: f64,
    /// Whether this call ended with an overrun (the lag exceeded `max_lag`).
    pub overrun: bool,
}

/// Keeps an engine on the wall clock.
#[derive(Debug, Clone)]
pub struct Pacer {
    rate: Rate,
    paused: bool,
    anchor: Option<(f64, f64)>,
    /// Lag beyond which the pacer re-anchors, s of simulated time.
    pub max_lag: f64,
    overruns: u64,
    worst_lag: f64,
    stop_at: Option<f64>,
    hold_at: Option<f64>,
}

impl Pacer {
    /// A pacer at `rate`, running.
    #[must_use]
    pub fn new(rate: Rate) -> Self {
        Self {
            rate,
            paused: false,
            anchor: None,
            max_lag: 0.1,
            overruns: 0,
            worst_lag: 0.0,
            stop_at: None,
            hold_at: None,
        }
    }

    /// Stop this advance at simulated time `t` without freezing (a point the caller wants
    /// the engine to sit on exactly, a rewind point say); the next advance goes on past it.
    pub fn set_hold_at(&mut self, t: Option<f64>) {
        self.hold_at = t;
    }

    /// Never step past simulated time `t` (a run's end); `None` lifts the limit.
    pub fn set_stop_time(&mut self, t: Option<f64>) {
        self.stop_at = t;
    }

    /// Current rate.
    #[must_use]
    pub fn rate(&self) -> Rate {
        self.rate
    }

    /// Change the rate; takes effect from now, with no jump.
    pub fn set_rate(&mut self, rate: Rate) {
        self.rate = rate;
        self.anchor = None;
    }

    /// Freeze or resume simulated time.
    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
        self.anchor = None;
    }

    /// Whether frozen.
    #[must_use]
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Overruns counted so far.
    #[must_use]
    pub fn overruns(&self) -> u64 {
        self.overruns
    }

    /// Largest lag seen, s.
    #[must_use]
    pub fn worst_lag(&self) -> f64 {
        self.worst_lag
    }

    /// Forget the anchor (after a reset of the engine's time).
    pub fn reanchor(&mut self) {
        self.anchor = None;
    }

    /// Step `engine` toward the wall clock, spending at most `budget` wall seconds.
    ///
    /// # Errors
    /// The engine halted.
    pub fn advance(&mut self, engine: &mut Engine, clock: &dyn WallClock, budget: f64) -> Result<PaceReport, Halt> {
        let start = clock.now();
        if self.paused {
            return Ok(PaceReport::default());
        }
        let (wall0, sim0) = *self.anchor.get_or_insert((start, engine.time()));
        let mut report = PaceReport::default();
        const CHUNK: u64 = 32;
        let steps_to = |t: f64| (t / engine.dt() - 1e-9).ceil().max(0.0) as u64;
        let n_stop = self.stop_at.map_or(u64::MAX, steps_to);
        let n_hold = self.hold_at.map_or(u64::MAX, steps_to);
        // Unlimited runs to the stop (or the budget); a factor runs to the wall clock's target.
        let target = match self.rate {
            Rate::Unlimited => None,
            Rate::Factor(r) => Some(sim0 + r * (start - wall0)),
        };
        // (A margin for the float rounding of t/dt: 0.15 s / 200 µs is 749.999….)
        let n_target = target.map_or(n_stop, |t| ((t / engine.dt() + 1e-9).floor() as u64).min(n_stop)).min(n_hold);
        while engine.steps() < n_target {
            let n = (n_target - engine.steps()).min(CHUNK);
            for _ in 0..n {
                engine.step()?;
            }
            report.steps += n;
            if clock.now() - start >= budget {
                break;
            }
        }
        if let Some(target) = target {
            let limit = self.stop_at.unwrap_or(f64::INFINITY).min(self.hold_at.unwrap_or(f64::INFINITY));
            report.lag = (target.min(limit) - engine.time()).max(0.0);
            self.worst_lag = self.worst_lag.max(report.lag);
            if report.lag > self.max_lag {
                report.overrun = true;
                self.overruns += 1;
                self.anchor = Some((clock.now(), engine.time()));
            }
        }
        Ok(report)
    }
}
