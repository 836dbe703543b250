//! Stepping the model: the fixed-step engine, what can happen to it (events and the command
//! waveforms), what it reports (telemetry, alarms) and how it keeps pace with a wall clock.

pub mod alarms;
pub mod chunked;
pub mod clock;
pub mod command_rule;
pub mod engine;
pub mod event;
pub mod history;
pub mod mcap_file;
pub mod pacing;
pub mod scheme;
pub mod telemetry;
pub mod trigger;
pub mod waveform;
