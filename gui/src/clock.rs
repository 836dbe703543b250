//! Wall clocks for the session's pacer: the real monotonic one, and a manual one that tests
//! move by hand so a headless run is repeatable.

use std::cell::Cell;
use std::rc::Rc;
use std::time::Instant;

use tvc_core::sim::pacing::WallClock;

/// The monotonic clock of the running app.
#[derive(Debug, Clone, Copy)]
pub struct SystemClock(Instant);

impl Default for SystemClock {
    fn default() -> Self {
        Self(Instant::now())
    }
}

impl WallClock for SystemClock {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// A clock that moves only when told; clones share one time.
#[derive(Debug, Clone, Default)]
pub struct ManualClock(Rc<Cell<f64>>);

impl ManualClock {
    /// Move the clock on by `dt` seconds.
    pub fn advance(&self, dt: f64) {
        self.0.set(self.0.get() + dt);
    }
}

impl WallClock for ManualClock {
    fn now(&self) -> f64 {
        self.0.get()
    }
}
