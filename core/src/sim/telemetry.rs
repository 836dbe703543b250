//! Telemetry: one sample per logging interval, a bounded ring for charts and a CSV recorder.
//!
//! The sample's fields are the CSV columns of `telemetry.md`, in order, so the header is the
//! struct itself. The recorder hands rows to a writer thread, which formats them and gives
//! them to the operating system: the engine's thread pays for a copy of the sample, not for
//! formatting 33 floats, so recording costs a run little as long as a core is free. Rows reach
//! the operating system at most [`HAND_OVER_EVERY`] of wall time after they are logged, and
//! on every way out (stop, drop, halt, signal) before the call returns: a recording survives
//! the program dying with everything logged up to that moment, less at most that much.
//!
//! One file each: the sample and its columns, the ring, the CSV text, the MCAP container, and
//! the recorder with its writer thread.
mod csv;
mod mcap;
mod recorder;
mod ring;
mod sample;

pub use csv::{RowFormatter, write_csv};
pub use mcap::{MCAP_SCHEMA, MCAP_TOPIC, mcap_schema_text, mcap_time, read_mcap, read_mcap_window};
pub use recorder::{HAND_OVER_EVERY, RecordError, Recorder, SEND_EVERY};
pub use ring::Ring;
pub use sample::{COLUMNS, Sample, column};

/// Rows the recorder sends its writer thread at once when they come faster than
/// [`SEND_EVERY`], and the rows the CSV text is formatted in at a time.
pub const BATCH: usize = 512;
