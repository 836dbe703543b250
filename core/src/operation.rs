//! Operating the simulator: the operator session both consoles drive, and scenario files.

pub(crate) mod attempt;
pub(crate) mod authority;
pub mod bindings;
pub mod board;
pub(crate) mod command;
pub mod grading;
pub mod human;
pub mod lint;
pub mod log;
pub mod marks;
pub(crate) mod open;
pub(crate) mod recall;
pub mod regrade;
pub(crate) mod remote;
pub mod replay;
pub(crate) mod scenario;
pub(crate) mod session;
