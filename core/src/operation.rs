//! Operating the simulator: the operator session both consoles drive, and scenario files.

pub mod scenario;
pub mod session;
