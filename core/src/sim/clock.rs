//! The wall clock as the core sees it: handed in by a face, never read by the core itself.
//! The pacer follows it, and the recorder bounds its flush with it.

/// A wall clock (monotonic seconds), supplied by the face: the core never reads one itself.
pub trait WallClock {
    /// Seconds since an arbitrary origin.
    fn now(&self) -> f64;
}

/// A wall clock another thread may read too (the recorder's flush bound is kept on the
/// engine's thread, the clock handed in by a face).
pub type SharedClock = std::sync::Arc<dyn WallClock + Send + Sync>;
