//! The event log: what happened, in words, with its time; bounded, the oldest let go.

use super::LOG_KEPT;
use crate::sim::chunked::Chunked;

/// The event log's lines and how many were let go from the front.
#[derive(Debug, Clone, Default)]
pub(super) struct EventLog {
    pub(super) lines: Chunked<(f64, String)>,
    pub(super) dropped: usize,
}

impl EventLog {
    /// A line in the event log, the oldest let go beyond [`LOG_KEPT`].
    pub(super) fn push(&mut self, entry: (f64, String)) {
        self.lines.push(entry);
        if self.lines.len() > LOG_KEPT {
            self.dropped += self.lines.drop_oldest_chunk();
        }
    }
}
