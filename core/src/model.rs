//! The physical parts, one module each, and the plant that assembles them into the 22-state
//! right-hand side (Jung, Chapter 2).

pub mod actuator;
pub mod axes;
pub mod flexseal;
pub mod lanes;
pub mod nozzle;
pub mod orifice;
pub mod plant;
pub mod servovalve;
pub mod supply;
pub mod torques;
