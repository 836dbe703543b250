//! The instructor station over the network.
//!
//! `tvc serve` hosts one live session per trainee, paced at real time, with the recording,
//! grading and debrief on the server ([`server`]); both consoles attach with
//! `--connect ADDR` and draw from a [`client::Remote`], a [`tvc_core::SessionView`] of the session
//! on the server, as they draw from a local session. The seat (instructor, trainee, observer)
//! comes from the token ([`tokens`]); the messages and their framing are in [`protocol`];
//! TLS, for use beyond one machine, in [`tls`]; the signature that makes a saved run an
//! official grade in [`signing`].

pub mod client;
pub mod protocol;
pub mod server;
pub mod signing;
pub mod tls;
pub mod tokens;

pub use client::{Link, LinkStats, Options, Remote};
pub use protocol::Seat;
pub use server::{Running, ServeConfig, serve};
pub use tokens::Tokens;
