//! Stepping the model: the fixed-step engine, what can happen to it (events and the command
//! waveforms), what it reports (telemetry, alarms) and how it keeps pace with a wall clock.

pub mod alarms;
pub(crate) mod chunked;
pub(crate) mod clock;
pub mod command_rule;
pub(crate) mod engine;
pub(crate) mod event;
pub mod history;
pub(crate) mod mcap_file;
pub mod pacing;
pub(crate) mod scheme;
pub mod telemetry;
pub(crate) mod trigger;
pub(crate) mod waveform;
