//! Training records: every graded run in a database (SQLite by default, one file in the
//! user's data folder; PostgreSQL by URL for a centre of several stations), a trainee's
//! history and trends, a lesson's statistics, a curriculum's qualifications, and the xAPI
//! statements a learning record store reads.
//!
//! The record of a run is taken from its [`tvc_core::Session`] ([`RunRecord::of`]) by the
//! [`Journal`] a face keeps beside the session, and written by the store's own thread
//! ([`Writer`]): never on a console's frame or the station's network thread.

pub mod curriculum;
mod journal;
mod record;
mod schema;
mod store;
pub mod xapi;

pub use journal::{Journal, Signer, Writer};
pub use record::{
    AttemptRecord, CriterionRecord, CueRecord, FileRecord, FlagRecord, Kind, RecordSignature, Route, RunHead,
    RunRecord, Status, UNNAMED, hex, sha256_file,
};
pub use schema::{MIGRATIONS, Migration, latest};
pub use store::{Backend, Filter, LessonStats, Outcome, Override, RunSummary, Store, StoreError, now};

/// Where the records go when no `--records` names a store: `tvc/records.sqlite` in the
/// user's data folder (`$XDG_DATA_HOME`, else `~/.local/share`).
#[must_use]
pub fn default_store() -> std::path::PathBuf {
    let base = std::env::var_os("XDG_DATA_HOME")
        .filter(|d| !d.is_empty())
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::PathBuf::from(h).join(".local/share")))
        .unwrap_or_else(std::env::temp_dir);
    base.join("tvc").join("records.sqlite")
}
