//! Operating the simulator: the operator session both consoles drive, and scenario files.

pub mod attempt;
pub mod authority;
pub mod bindings;
pub mod board;
pub mod command;
pub mod grading;
pub mod human;
pub mod lint;
pub mod log;
pub mod marks;
pub mod open;
pub mod recall;
pub mod regrade;
pub mod remote;
pub mod replay;
pub mod scenario;
pub mod session;
