//! # tvc-gui: the desktop operator console
//!
//! An egui face on the same [`tvc_core::Session`] the terminal console
//! drives: it translates clicks and keys into the session's calls and draws what the session
//! exposes. Beside everything the terminal shows, it draws what a terminal cannot: strip
//! charts with zoom and read-out, the hydraulic circuit, the nozzle's attitude, Bode plots.
//!
//! [`app::ConsoleApp`] holds the state and draws a frame; the modules each draw one part.

pub mod analysis;
pub mod app;
pub mod attitude;
pub mod campaign;
pub mod charts;
pub mod circuit;
pub mod console;
mod keys;
pub mod panels;
pub mod records;
pub mod render;
pub mod tables;
pub mod workbench;

pub use app::ConsoleApp;
pub use console::{Prefs, Tab};
