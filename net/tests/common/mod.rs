//! What the network tests share: a wall clock, a seat's token, and a bounded wait on a
//! console.

use std::sync::Arc;
use std::time::{Duration, Instant};

use tvc_core::Session;
use tvc_core::pacing::WallClock;
use tvc_net::{Remote, Tokens};

/// The monotonic clock a face hands its sessions and the server (the consoles' own is
/// `tvc_faces::clock::SystemClock`; the faces use this crate, so its tests do not use them).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Monotonic(Instant);

impl Default for Monotonic {
    fn default() -> Self {
        Self(Instant::now())
    }
}

impl WallClock for Monotonic {
    fn now(&self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
}

/// A session given a face's wall clock, as a console gives it one (no debrief writer: a
/// test leaves none behind).
pub(crate) fn install(session: &mut Session) {
    session.set_wall_clock(Arc::new(Monotonic::default()));
}

/// The token of the seat `label` names (`instructor`, `observer`, `trainee ada`).
pub(crate) fn token(tokens: &Tokens, label: &str) -> String {
    tokens.listing().into_iter().find(|(l, _)| l == label).map(|(_, t)| t).expect("a seat")
}

/// Poll `r` until `done` holds, for at most five seconds.
pub(crate) fn until(r: &mut Remote, what: &str, done: impl Fn(&Remote) -> bool) {
    let end = Instant::now() + Duration::from_secs(5);
    loop {
        r.poll();
        if done(r) {
            return;
        }
        assert!(Instant::now() < end, "waited 5 s for {what}; messages {:?}", r.messages());
        std::thread::sleep(Duration::from_millis(10));
    }
}
