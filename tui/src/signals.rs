//! The signals that ask a run to stop (SIGTERM, SIGHUP, SIGINT): one flag that the terminal
//! console checks every frame and `tvc run` between slices of its run, so that both close a
//! recording and exit 128 + the signal.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Set by the first stop signal to its number; the default is never set.
#[derive(Debug, Clone, Default)]
pub struct StopSignal(Arc<AtomicUsize>);

impl StopSignal {
    /// Register for SIGTERM, SIGHUP and SIGINT.
    ///
    /// # Errors
    /// A handler cannot be installed.
    pub fn register() -> std::io::Result<Self> {
        let flag = Arc::new(AtomicUsize::new(0));
        for sig in [signal_hook::consts::SIGTERM, signal_hook::consts::SIGHUP, signal_hook::consts::SIGINT] {
            signal_hook::flag::register_usize(sig, Arc::clone(&flag), usize::try_from(sig).unwrap_or(1))?;
        }
        Ok(Self(flag))
    }

    /// The signal received, if one was.
    #[must_use]
    pub fn received(&self) -> Option<i32> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            sig => i32::try_from(sig).ok(),
        }
    }
}
