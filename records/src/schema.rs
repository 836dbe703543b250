//! The store's schema, in versioned migrations: SQL both SQLite and PostgreSQL read the same
//! (TEXT, BIGINT, DOUBLE PRECISION; no auto-increment: ids are the records' own).
//!
//! A migration is never edited once released: a change is a new one at the end, applied in
//! its own transaction and written into `tvc_schema`, so that a store made by an older
//! station opens on a newer one.

/// One step of the schema.
pub struct Migration {
    /// Its version, from 1, in order.
    pub version: i64,
    /// What it does, in words (kept in `tvc_schema`).
    pub what: &'static str,
    /// Its statements.
    pub statements: &'static [&'static str],
}

/// Every migration, oldest first.
pub const MIGRATIONS: &[Migration] = &[
    Migration {
        version: 1,
        what: "runs, their attempts, criteria, cues, flags and files",
        statements: &[
            "CREATE TABLE runs (
                id TEXT PRIMARY KEY,
                trainee TEXT NOT NULL,
                lesson TEXT NOT NULL,
                lesson_hash TEXT NOT NULL,
                route TEXT NOT NULL,
                kind TEXT NOT NULL,
                started TEXT NOT NULL,
                status TEXT NOT NULL,
                wall_s DOUBLE PRECISION NOT NULL,
                sim_s DOUBLE PRECISION NOT NULL,
                passed BIGINT,
                graded_attempt BIGINT NOT NULL,
                official BIGINT NOT NULL,
                signature_key TEXT,
                signature TEXT
            )",
            "CREATE TABLE attempts (
                run_id TEXT NOT NULL,
                number BIGINT NOT NULL,
                from_s DOUBLE PRECISION NOT NULL,
                to_s DOUBLE PRECISION NOT NULL,
                ended_by TEXT NOT NULL,
                passed BIGINT,
                graded BIGINT NOT NULL,
                peak_error_deg DOUBLE PRECISION,
                PRIMARY KEY (run_id, number)
            )",
            "CREATE TABLE criteria (
                run_id TEXT NOT NULL,
                attempt BIGINT NOT NULL,
                idx BIGINT NOT NULL,
                goal TEXT NOT NULL,
                verdict TEXT NOT NULL,
                measured TEXT NOT NULL,
                figure DOUBLE PRECISION,
                tolerance DOUBLE PRECISION,
                unit TEXT NOT NULL,
                PRIMARY KEY (run_id, attempt, idx)
            )",
            "CREATE TABLE cues (
                run_id TEXT NOT NULL,
                attempt BIGINT NOT NULL,
                idx BIGINT NOT NULL,
                criterion TEXT NOT NULL,
                at_s DOUBLE PRECISION NOT NULL,
                reaction_s DOUBLE PRECISION,
                PRIMARY KEY (run_id, attempt, idx)
            )",
            "CREATE TABLE flags (
                run_id TEXT NOT NULL,
                attempt BIGINT NOT NULL,
                idx BIGINT NOT NULL,
                t_s DOUBLE PRECISION NOT NULL,
                what TEXT NOT NULL,
                count BIGINT NOT NULL,
                fails BIGINT NOT NULL,
                PRIMARY KEY (run_id, attempt, idx)
            )",
            "CREATE TABLE files (
                run_id TEXT NOT NULL,
                idx BIGINT NOT NULL,
                role TEXT NOT NULL,
                path TEXT NOT NULL,
                sha256 TEXT,
                PRIMARY KEY (run_id, idx)
            )",
        ],
    },
    Migration {
        version: 2,
        what: "indexes for a lesson's and a trainee's history; the instructor's overrides of prerequisites",
        statements: &[
            "CREATE INDEX runs_by_lesson ON runs (lesson, started)",
            "CREATE INDEX runs_by_trainee ON runs (trainee, started)",
            "CREATE TABLE overrides (
                trainee TEXT NOT NULL,
                lesson TEXT NOT NULL,
                instructor TEXT NOT NULL,
                reason TEXT NOT NULL,
                at TEXT NOT NULL,
                PRIMARY KEY (trainee, lesson, at)
            )",
        ],
    },
];

/// The newest version.
#[must_use]
pub fn latest() -> i64 {
    MIGRATIONS.last().map_or(0, |m| m.version)
}
