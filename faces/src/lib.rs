//! tvc-faces: what both consoles share and the core must not hold. The core draws nothing
//! and reads no clock; a face hands it a wall clock ([`clock`]) and a debrief writer
//! ([`debrief`]: markdown and PNG strip charts), and reads the same command-line words to
//! open a session ([`args`]); both keep the charts' time window and its keys by one rule
//! ([`chart_window`]).

pub mod args;
pub mod campaign;
pub mod chart_window;
pub mod clock;
pub mod debrief;
pub mod driven;
pub mod overlay;
pub mod plot;
pub mod render;
mod strip;

pub use driven::Driven;

use std::sync::Arc;

use tvc_core::Session;

/// Give a session what a face gives it: the system's wall clock (the recorder's flush
/// bound) and the debrief writer.
pub fn install(session: &mut Session) {
    session.set_wall_clock(Arc::new(clock::SystemClock::default()));
    session.set_debrief_writer(Arc::new(debrief::Writer));
}
