//! Wall clocks for the session's pacer and the recorder's flush bound: the real monotonic
//! one, and a manual one that tests move by hand so a headless run is repeatable.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use tvc_core::pacing::WallClock;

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

/// A clock that moves only when told; clones share one time (across threads too).
#[derive(Debug, Clone, Default)]
pub struct ManualClock(Arc<AtomicU64>);

impl ManualClock {
    /// Move the clock on by `dt` seconds.
    pub fn advance(&self, dt: f64) {
        let now = f64::from_bits(self.0.load(Ordering::Acquire));
        self.0.store((now + dt).to_bits(), Ordering::Release);
    }
}

impl WallClock for ManualClock {
    fn now(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Acquire))
    }
}
