//! The store: SQLite in one file (WAL, so readers never wait on a writer) or PostgreSQL by
//! URL, one schema on both through sqlx's Any driver. Calls block: the store runs its own
//! single-threaded runtime, so a console, `tvc run` or the station's writer thread uses it
//! without an async world of its own.

use std::path::{Path, PathBuf};
use std::time::Duration;

use sqlx::AnyPool;
use sqlx::Row as _;
use sqlx::any::{AnyPoolOptions, AnyRow};

use crate::record::{
    AttemptRecord, CriterionRecord, CueRecord, FileRecord, FlagRecord, Kind, RecordSignature, Route, RunRecord, Status,
};
use crate::schema::{MIGRATIONS, latest};

/// How long a writer waits for another's transaction on SQLite before giving up, ms.
pub(crate) const BUSY_TIMEOUT_MS: u64 = 10_000;

/// A store error, naming the store.
#[derive(Debug, thiserror::Error)]
#[error("records {store}: {message}")]
pub struct StoreError {
    /// The file or URL (its password hidden).
    pub store: String,
    /// What went wrong.
    pub message: String,
}

/// Which database holds the records.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// One SQLite file.
    Sqlite,
    /// A PostgreSQL server.
    Postgres,
}

/// The records of a training centre or of one machine.
pub struct Store {
    rt: tokio::runtime::Runtime,
    pool: AnyPool,
    name: String,
    backend: Backend,
}

impl std::fmt::Debug for Store {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Store({})", self.name)
    }
}

/// A run in a listing.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Its id.
    pub id: String,
    /// Who.
    pub trainee: String,
    /// Which lesson.
    pub lesson: String,
    /// When it started, RFC 3339.
    pub started: String,
    /// How it was made.
    pub route: Route,
    /// Graded or a demonstration.
    pub kind: Kind,
    /// Unfinished or finished.
    pub status: Status,
    /// The grade.
    pub passed: Option<bool>,
    /// Signed by a station.
    pub official: bool,
    /// Simulated length, s.
    pub sim_s: f64,
    /// Attempts made.
    pub attempts: u32,
}

/// What `list` is narrowed to.
#[derive(Debug, Clone, Default)]
pub struct Filter {
    /// One trainee.
    pub trainee: Option<String>,
    /// One lesson (its title).
    pub lesson: Option<String>,
    /// Runs started on or after this date or time (RFC 3339, or `YYYY-MM-DD`).
    pub since: Option<String>,
}

/// A lesson's figures over every finished graded run of it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LessonStats {
    /// The lesson.
    pub lesson: String,
    /// Runs recorded (every kind and state).
    pub runs: u64,
    /// Finished graded runs.
    pub graded: u64,
    /// Of them, passed.
    pub passed: u64,
    /// Criteria by how often they failed in the graded attempt: goal, failed, judged.
    pub failing: Vec<(String, u64, u64)>,
    /// Each response criterion's answered cues' reaction times in the graded attempts, s,
    /// ascending, and how many of its cues were not answered in time; by criterion.
    pub reactions: Vec<(String, Vec<f64>, u64)>,
}

/// A trainee's finished graded run of a lesson, for a curriculum's rules.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Who.
    pub trainee: String,
    /// Which lesson.
    pub lesson: String,
    /// When, RFC 3339.
    pub started: String,
    /// Passed.
    pub passed: bool,
    /// Graded on its first attempt, never rewound before the grade.
    pub first_attempt: bool,
    /// Signed by a station.
    pub official: bool,
}

/// An instructor's override of a lesson's prerequisites for one trainee.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// Whose.
    pub trainee: String,
    /// Which lesson may be taken.
    pub lesson: String,
    /// Who allowed it.
    pub instructor: String,
    /// Why.
    pub reason: String,
    /// When, RFC 3339.
    pub at: String,
}

fn b(v: bool) -> i64 {
    i64::from(v)
}

fn u(v: u32) -> i64 {
    i64::from(v)
}

impl Store {
    /// Open (made if missing, migrated to the newest schema) the store at `target`: a
    /// SQLite file's path, or a `postgres://` URL.
    ///
    /// # Errors
    /// The file cannot be made, the server cannot be reached, or a migration fails.
    pub fn open(target: &str) -> Result<Self, StoreError> {
        Self::open_at(target, latest())
    }

    /// [`Store::open`] migrated no further than `version` (a test of the migrations opens
    /// the first schema, writes, then opens again).
    ///
    /// # Errors
    /// As [`Store::open`].
    pub fn open_at(target: &str, version: i64) -> Result<Self, StoreError> {
        let postgres = target.starts_with("postgres://") || target.starts_with("postgresql://");
        let name = if postgres { hide_password(target) } else { target.to_string() };
        let fail = |m: String| StoreError { store: name.clone(), message: m };
        let rt = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| fail(format!("no runtime: {e}")))?;
        sqlx::any::install_default_drivers();
        let url = if postgres {
            target.to_string()
        } else {
            let path = Path::new(target);
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir).map_err(|e| fail(format!("{}: {e}", dir.display())))?;
            }
            format!("sqlite://{target}?mode=rwc")
        };
        let pool = rt
            .block_on(
                AnyPoolOptions::new()
                    .max_connections(if postgres { 4 } else { 1 })
                    .acquire_timeout(Duration::from_secs(30))
                    .after_connect(move |conn, _| {
                        Box::pin(async move {
                            if !postgres {
                                for pragma in [
                                    "PRAGMA journal_mode = WAL".to_string(),
                                    "PRAGMA synchronous = NORMAL".to_string(),
                                    format!("PRAGMA busy_timeout = {BUSY_TIMEOUT_MS}"),
                                ] {
                                    sqlx::query(sqlx::AssertSqlSafe(pragma)).execute(&mut *conn).await?;
                                }
                            }
                            Ok(())
                        })
                    })
                    .connect(&url),
            )
            .map_err(|e| fail(e.to_string()))?;
        let store = Self { rt, pool, name, backend: if postgres { Backend::Postgres } else { Backend::Sqlite } };
        store.migrate(version)?;
        Ok(store)
    }

    /// The store's name (its path, or its URL without the password).
    #[must_use]
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Which database it is.
    #[must_use]
    pub fn backend(&self) -> Backend {
        self.backend
    }

    fn err(&self, e: impl std::fmt::Display) -> StoreError {
        StoreError { store: self.name.clone(), message: e.to_string() }
    }

    /// The schema's version now.
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn version(&self) -> Result<i64, StoreError> {
        self.rt
            .block_on(async {
                let row = sqlx::query("SELECT COALESCE(MAX(version), 0) FROM tvc_schema").fetch_one(&self.pool).await?;
                row.try_get::<i64, _>(0)
            })
            .map_err(|e| self.err(e))
    }

    /// Apply every migration up to `version` not yet applied, each in its own transaction
    /// (two stations opening a new store at once: the second finds the version taken and
    /// goes on).
    fn migrate(&self, version: i64) -> Result<(), StoreError> {
        self.rt
            .block_on(async {
                sqlx::query(
                    "CREATE TABLE IF NOT EXISTS tvc_schema (version BIGINT PRIMARY KEY, applied TEXT NOT NULL, what TEXT NOT NULL)",
                )
                .execute(&self.pool)
                .await?;
                for m in MIGRATIONS.iter().filter(|m| m.version <= version) {
                    let mut tx = self.pool.begin().await?;
                    // The claim first: it takes the write lock, and a version already
                    // applied (by us before, or by another station now) conflicts.
                    let claimed = sqlx::query(
                        "INSERT INTO tvc_schema (version, applied, what) VALUES ($1, $2, $3) ON CONFLICT (version) DO NOTHING",
                    )
                    .bind(m.version)
                    .bind(now())
                    .bind(m.what)
                    .execute(&mut *tx)
                    .await?;
                    if claimed.rows_affected() == 0 {
                        tx.rollback().await?;
                        continue;
                    }
                    for s in m.statements {
                        sqlx::query(*s).execute(&mut *tx).await?;
                    }
                    tx.commit().await?;
                }
                Ok::<_, sqlx::Error>(())
            })
            .map_err(|e| self.err(format!("migrating: {e}")))
    }

    /// Write `record` whole, in one transaction: a new run, or a run's later state over its
    /// earlier one (begun unfinished, then finished).
    ///
    /// # Errors
    /// The store cannot be written.
    pub fn save(&self, r: &RunRecord) -> Result<(), StoreError> {
        self.rt.block_on(self.save_async(r)).map_err(|e| self.err(format!("run {}: {e}", r.id)))
    }

    async fn save_async(&self, r: &RunRecord) -> Result<(), sqlx::Error> {
        let mut tx = self.pool.begin().await?;
        // The run's row first: the write lock is taken at the transaction's first statement.
        sqlx::query(
            "INSERT INTO runs (id, trainee, lesson, lesson_hash, route, kind, started, status, wall_s, sim_s, passed,
                graded_attempt, official, signature_key, signature)
             VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13, $14, $15)
             ON CONFLICT (id) DO UPDATE SET trainee = excluded.trainee, lesson = excluded.lesson,
                lesson_hash = excluded.lesson_hash, route = excluded.route, kind = excluded.kind,
                started = excluded.started, status = excluded.status, wall_s = excluded.wall_s,
                sim_s = excluded.sim_s, passed = excluded.passed, graded_attempt = excluded.graded_attempt,
                official = excluded.official, signature_key = excluded.signature_key, signature = excluded.signature",
        )
        .bind(&r.id)
        .bind(&r.trainee)
        .bind(&r.lesson)
        .bind(&r.lesson_hash)
        .bind(r.route.name())
        .bind(r.kind.name())
        .bind(&r.started)
        .bind(r.status.name())
        .bind(r.wall_s)
        .bind(r.sim_s)
        .bind(r.passed.map(b))
        .bind(u(r.graded_attempt))
        .bind(b(r.official))
        .bind(r.signature.as_ref().map(|s| s.key.clone()))
        .bind(r.signature.as_ref().map(|s| s.signature.clone()))
        .execute(&mut *tx)
        .await?;
        for table in ["attempts", "criteria", "cues", "flags", "files"] {
            sqlx::query(sqlx::AssertSqlSafe(format!("DELETE FROM {table} WHERE run_id = $1")))
                .bind(&r.id)
                .execute(&mut *tx)
                .await?;
        }
        for a in &r.attempts {
            let n = u(a.number);
            sqlx::query(
                "INSERT INTO attempts (run_id, number, from_s, to_s, ended_by, passed, graded, peak_error_deg)
                 VALUES ($1, $2, $3, $4, $5, $6, $7, $8)",
            )
            .bind(&r.id)
            .bind(n)
            .bind(a.from_s)
            .bind(a.to_s)
            .bind(&a.ended_by)
            .bind(a.passed.map(b))
            .bind(b(a.graded))
            .bind(a.peak_error_deg)
            .execute(&mut *tx)
            .await?;
            for (i, c) in (0_i64..).zip(&a.criteria) {
                sqlx::query(
                    "INSERT INTO criteria (run_id, attempt, idx, goal, verdict, measured, figure, tolerance, unit)
                     VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9)",
                )
                .bind(&r.id)
                .bind(n)
                .bind(i)
                .bind(&c.goal)
                .bind(&c.verdict)
                .bind(&c.measured)
                .bind(c.figure)
                .bind(c.tolerance)
                .bind(&c.unit)
                .execute(&mut *tx)
                .await?;
            }
            for (i, c) in (0_i64..).zip(&a.cues) {
                sqlx::query(
                    "INSERT INTO cues (run_id, attempt, idx, criterion, at_s, reaction_s) VALUES ($1, $2, $3, $4, $5, $6)",
                )
                .bind(&r.id)
                .bind(n)
                .bind(i)
                .bind(&c.criterion)
                .bind(c.at_s)
                .bind(c.reaction_s)
                .execute(&mut *tx)
                .await?;
            }
            for (i, f) in (0_i64..).zip(&a.flags) {
                sqlx::query(
                    "INSERT INTO flags (run_id, attempt, idx, t_s, what, count, fails) VALUES ($1, $2, $3, $4, $5, $6, $7)",
                )
                .bind(&r.id)
                .bind(n)
                .bind(i)
                .bind(f.t_s)
                .bind(&f.what)
                .bind(u(f.count))
                .bind(b(f.fails))
                .execute(&mut *tx)
                .await?;
            }
        }
        for (i, f) in (0_i64..).zip(&r.files) {
            sqlx::query("INSERT INTO files (run_id, idx, role, path, sha256) VALUES ($1, $2, $3, $4, $5)")
                .bind(&r.id)
                .bind(i)
                .bind(&f.role)
                .bind(&f.path)
                .bind(f.sha256.clone())
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await
    }

    /// A run's whole record.
    ///
    /// # Errors
    /// No run has that id (or a unique prefix of it), or the store cannot be read.
    pub fn load(&self, id: &str) -> Result<RunRecord, StoreError> {
        let id = self.resolve_id(id)?;
        self.rt.block_on(self.load_async(&id)).map_err(|e| self.err(format!("run {id}: {e}")))
    }

    /// The id a prefix names, when it names exactly one run.
    fn resolve_id(&self, prefix: &str) -> Result<String, StoreError> {
        let ids: Vec<String> = self
            .rt
            .block_on(async {
                let rows = sqlx::query(
                    "SELECT id FROM runs WHERE id = $1 OR substr(id, 1, length($2)) = $2 ORDER BY id LIMIT 3",
                )
                .bind(prefix)
                .bind(prefix)
                .fetch_all(&self.pool)
                .await?;
                rows.iter().map(|r| r.try_get::<String, _>(0)).collect::<Result<Vec<_>, _>>()
            })
            .map_err(|e| self.err(e))?;
        match ids.as_slice() {
            [one] => Ok(one.clone()),
            _ if ids.iter().any(|i| i == prefix) => Ok(prefix.to_string()),
            [] => Err(self.err(format!("no run {prefix:?} (`tvc records list` shows the ids)"))),
            _ => Err(self.err(format!("{prefix:?} names more than one run: give more of the id"))),
        }
    }

    async fn load_async(&self, id: &str) -> Result<RunRecord, sqlx::Error> {
        let row = sqlx::query(
            "SELECT id, trainee, lesson, lesson_hash, route, kind, started, status, wall_s, sim_s, passed,
                graded_attempt, official, signature_key, signature FROM runs WHERE id = $1",
        )
        .bind(id)
        .fetch_one(&self.pool)
        .await?;
        let mut r = run_from_row(&row)?;
        let key: Option<String> = row.try_get(13)?;
        let sig: Option<String> = row.try_get(14)?;
        r.signature = key.zip(sig).map(|(key, signature)| RecordSignature { key, signature });
        let attempts = sqlx::query(
            "SELECT number, from_s, to_s, ended_by, passed, graded, peak_error_deg FROM attempts WHERE run_id = $1 ORDER BY number",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?;
        for a in &attempts {
            r.attempts.push(AttemptRecord {
                number: count(a.try_get(0)?),
                from_s: a.try_get(1)?,
                to_s: a.try_get(2)?,
                ended_by: a.try_get(3)?,
                passed: a.try_get::<Option<i64>, _>(4)?.map(|v| v != 0),
                graded: a.try_get::<i64, _>(5)? != 0,
                peak_error_deg: a.try_get(6)?,
                criteria: Vec::new(),
                cues: Vec::new(),
                flags: Vec::new(),
            });
        }
        let find = |r: &mut RunRecord, n: i64| r.attempts.iter_mut().position(|a| i64::from(a.number) == n);
        let rows = sqlx::query(
            "SELECT attempt, goal, verdict, measured, figure, tolerance, unit FROM criteria WHERE run_id = $1 ORDER BY attempt, idx",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?;
        for c in &rows {
            if let Some(k) = find(&mut r, c.try_get(0)?) {
                r.attempts[k].criteria.push(CriterionRecord {
                    goal: c.try_get(1)?,
                    verdict: c.try_get(2)?,
                    measured: c.try_get(3)?,
                    figure: c.try_get(4)?,
                    tolerance: c.try_get(5)?,
                    unit: c.try_get(6)?,
                });
            }
        }
        let rows = sqlx::query(
            "SELECT attempt, criterion, at_s, reaction_s FROM cues WHERE run_id = $1 ORDER BY attempt, idx",
        )
        .bind(id)
        .fetch_all(&self.pool)
        .await?;
        for c in &rows {
            if let Some(k) = find(&mut r, c.try_get(0)?) {
                r.attempts[k].cues.push(CueRecord {
                    criterion: c.try_get(1)?,
                    at_s: c.try_get(2)?,
                    reaction_s: c.try_get(3)?,
                });
            }
        }
        let rows =
            sqlx::query("SELECT attempt, t_s, what, count, fails FROM flags WHERE run_id = $1 ORDER BY attempt, idx")
                .bind(id)
                .fetch_all(&self.pool)
                .await?;
        for f in &rows {
            if let Some(k) = find(&mut r, f.try_get(0)?) {
                r.attempts[k].flags.push(FlagRecord {
                    t_s: f.try_get(1)?,
                    what: f.try_get(2)?,
                    count: count(f.try_get(3)?),
                    fails: f.try_get::<i64, _>(4)? != 0,
                });
            }
        }
        let rows = sqlx::query("SELECT role, path, sha256 FROM files WHERE run_id = $1 ORDER BY idx")
            .bind(id)
            .fetch_all(&self.pool)
            .await?;
        for f in &rows {
            r.files.push(FileRecord { role: f.try_get(0)?, path: f.try_get(1)?, sha256: f.try_get(2)? });
        }
        Ok(r)
    }

    /// The runs `filter` allows, newest first.
    ///
    /// # Errors
    /// The store cannot be read, or `since` is not a date.
    pub fn list(&self, filter: &Filter) -> Result<Vec<RunSummary>, StoreError> {
        let since = filter.since.as_deref().map(since_bound).transpose().map_err(|e| self.err(e))?;
        self.rt
            .block_on(async {
                let rows = sqlx::query(
                    "SELECT r.id, r.trainee, r.lesson, r.lesson_hash, r.route, r.kind, r.started, r.status, r.wall_s,
                        r.sim_s, r.passed, r.graded_attempt, r.official,
                        (SELECT COUNT(*) FROM attempts a WHERE a.run_id = r.id)
                     FROM runs r
                     WHERE ($1 = '' OR r.trainee = $1) AND ($2 = '' OR r.lesson = $2) AND ($3 = '' OR r.started >= $3)
                     ORDER BY r.started DESC, r.id DESC",
                )
                .bind(filter.trainee.clone().unwrap_or_default())
                .bind(filter.lesson.clone().unwrap_or_default())
                .bind(since.unwrap_or_default())
                .fetch_all(&self.pool)
                .await?;
                rows.iter()
                    .map(|row| {
                        let r = run_from_row(row)?;
                        Ok(RunSummary {
                            id: r.id,
                            trainee: r.trainee,
                            lesson: r.lesson,
                            started: r.started,
                            route: r.route,
                            kind: r.kind,
                            status: r.status,
                            passed: r.passed,
                            official: r.official,
                            sim_s: r.sim_s,
                            attempts: count(row.try_get(13)?),
                        })
                    })
                    .collect::<Result<Vec<_>, sqlx::Error>>()
            })
            .map_err(|e| self.err(e))
    }

    /// A lesson's pass rate, the criteria that fail most and its reaction times, over its
    /// finished graded runs (the graded attempt of each).
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn lesson_stats(&self, lesson: &str) -> Result<LessonStats, StoreError> {
        self.rt
            .block_on(async {
                let mut s = LessonStats { lesson: lesson.to_string(), ..LessonStats::default() };
                let row = sqlx::query(
                    "SELECT COUNT(*),
                        SUM(CASE WHEN status = 'finished' AND kind = 'graded' THEN 1 ELSE 0 END),
                        SUM(CASE WHEN status = 'finished' AND kind = 'graded' AND passed = 1 THEN 1 ELSE 0 END)
                     FROM runs WHERE lesson = $1",
                )
                .bind(lesson)
                .fetch_one(&self.pool)
                .await?;
                s.runs = wide(row.try_get(0)?);
                s.graded = wide(row.try_get::<Option<i64>, _>(1)?.unwrap_or(0));
                s.passed = wide(row.try_get::<Option<i64>, _>(2)?.unwrap_or(0));
                let rows = sqlx::query(
                    "SELECT c.goal, SUM(CASE WHEN c.verdict = 'FAIL' THEN 1 ELSE 0 END), COUNT(*)
                     FROM runs r
                     JOIN attempts a ON a.run_id = r.id AND a.graded = 1
                     JOIN criteria c ON c.run_id = r.id AND c.attempt = a.number
                     WHERE r.lesson = $1 AND r.status = 'finished' AND r.kind = 'graded'
                     GROUP BY c.goal",
                )
                .bind(lesson)
                .fetch_all(&self.pool)
                .await?;
                for row in &rows {
                    s.failing.push((row.try_get(0)?, wide(row.try_get(1)?), wide(row.try_get(2)?)));
                }
                s.failing.sort_by(|a, b| b.1.cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
                let rows = sqlx::query(
                    "SELECT q.criterion, q.reaction_s
                     FROM runs r
                     JOIN attempts a ON a.run_id = r.id AND a.graded = 1
                     JOIN cues q ON q.run_id = r.id AND q.attempt = a.number
                     WHERE r.lesson = $1 AND r.status = 'finished' AND r.kind = 'graded'",
                )
                .bind(lesson)
                .fetch_all(&self.pool)
                .await?;
                for row in &rows {
                    let criterion: String = row.try_get(0)?;
                    let k = match s.reactions.iter().position(|(c, ..)| *c == criterion) {
                        Some(k) => k,
                        None => {
                            s.reactions.push((criterion, Vec::new(), 0));
                            s.reactions.len() - 1
                        }
                    };
                    match row.try_get::<Option<f64>, _>(1)? {
                        Some(t) => s.reactions[k].1.push(t),
                        None => s.reactions[k].2 += 1,
                    }
                }
                s.reactions.sort_by(|a, b| a.0.cmp(&b.0));
                for (_, times, _) in &mut s.reactions {
                    times.sort_by(f64::total_cmp);
                }
                Ok::<_, sqlx::Error>(s)
            })
            .map_err(|e| self.err(e))
    }

    /// Every finished graded run's outcome, for a curriculum (one trainee's, or everyone's),
    /// oldest first.
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn outcomes(&self, trainee: Option<&str>) -> Result<Vec<Outcome>, StoreError> {
        self.rt
            .block_on(async {
                let rows = sqlx::query(
                    "SELECT r.trainee, r.lesson, r.started, r.passed, r.graded_attempt, r.official
                     FROM runs r
                     WHERE r.status = 'finished' AND r.kind = 'graded' AND ($1 = '' OR r.trainee = $1)
                     ORDER BY r.started",
                )
                .bind(trainee.unwrap_or_default())
                .fetch_all(&self.pool)
                .await?;
                rows.iter()
                    .map(|row| {
                        Ok(Outcome {
                            trainee: row.try_get(0)?,
                            lesson: row.try_get(1)?,
                            started: row.try_get(2)?,
                            passed: row.try_get::<Option<i64>, _>(3)? == Some(1),
                            first_attempt: row.try_get::<i64, _>(4)? == 1,
                            official: row.try_get::<i64, _>(5)? != 0,
                        })
                    })
                    .collect::<Result<Vec<_>, sqlx::Error>>()
            })
            .map_err(|e| self.err(e))
    }

    /// Every trainee with a record, by name.
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn trainees(&self) -> Result<Vec<String>, StoreError> {
        self.rt
            .block_on(async {
                let rows =
                    sqlx::query("SELECT DISTINCT trainee FROM runs ORDER BY trainee").fetch_all(&self.pool).await?;
                rows.iter().map(|r| r.try_get::<String, _>(0)).collect::<Result<Vec<_>, _>>()
            })
            .map_err(|e| self.err(e))
    }

    /// Log an instructor's override of `lesson`'s prerequisites for `trainee`.
    ///
    /// # Errors
    /// The store cannot be written.
    pub fn add_override(&self, o: &Override) -> Result<(), StoreError> {
        self.rt
            .block_on(async {
                sqlx::query(
                    "INSERT INTO overrides (trainee, lesson, instructor, reason, at) VALUES ($1, $2, $3, $4, $5)",
                )
                .bind(&o.trainee)
                .bind(&o.lesson)
                .bind(&o.instructor)
                .bind(&o.reason)
                .bind(&o.at)
                .execute(&self.pool)
                .await
            })
            .map(|_| ())
            .map_err(|e| self.err(e))
    }

    /// The overrides logged (one trainee's, or everyone's), oldest first.
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn overrides(&self, trainee: Option<&str>) -> Result<Vec<Override>, StoreError> {
        self.rt
            .block_on(async {
                let rows = sqlx::query(
                    "SELECT trainee, lesson, instructor, reason, at FROM overrides WHERE ($1 = '' OR trainee = $1) ORDER BY at",
                )
                .bind(trainee.unwrap_or_default())
                .fetch_all(&self.pool)
                .await?;
                rows.iter()
                    .map(|r| {
                        Ok(Override {
                            trainee: r.try_get(0)?,
                            lesson: r.try_get(1)?,
                            instructor: r.try_get(2)?,
                            reason: r.try_get(3)?,
                            at: r.try_get(4)?,
                        })
                    })
                    .collect::<Result<Vec<_>, sqlx::Error>>()
            })
            .map_err(|e| self.err(e))
    }

    /// Remove every record of `trainee` (runs, their attempts and files' entries, the
    /// overrides), in one transaction. Returns the files of the trainee's own the records
    /// named (not the scenario a run ran), for the caller to remove.
    ///
    /// # Errors
    /// The store cannot be written.
    pub fn forget(&self, trainee: &str) -> Result<(usize, Vec<PathBuf>), StoreError> {
        self.rt
            .block_on(async {
                let mut tx = self.pool.begin().await?;
                sqlx::query("DELETE FROM overrides WHERE trainee = $1").bind(trainee).execute(&mut *tx).await?;
                // The run's own files only: a scenario it ran (a shipped lesson) is not its.
                let rows = sqlx::query(
                    "SELECT f.path FROM files f JOIN runs r ON r.id = f.run_id WHERE r.trainee = $1 AND f.role <> 'scenario'",
                )
                .bind(trainee)
                .fetch_all(&mut *tx)
                .await?;
                let files: Vec<PathBuf> =
                    rows.iter().map(|r| r.try_get::<String, _>(0).map(PathBuf::from)).collect::<Result<_, _>>()?;
                for table in ["attempts", "criteria", "cues", "flags", "files"] {
                    sqlx::query(sqlx::AssertSqlSafe(format!(
                        "DELETE FROM {table} WHERE run_id IN (SELECT id FROM runs WHERE trainee = $1)"
                    )))
                    .bind(trainee)
                    .execute(&mut *tx)
                    .await?;
                }
                let runs = sqlx::query("DELETE FROM runs WHERE trainee = $1").bind(trainee).execute(&mut *tx).await?;
                tx.commit().await?;
                Ok::<_, sqlx::Error>((usize::try_from(runs.rows_affected()).unwrap_or(usize::MAX), files))
            })
            .map_err(|e| self.err(e))
    }

    /// SQLite's `PRAGMA integrity_check` (`ok`), or PostgreSQL's word that it keeps its own.
    ///
    /// # Errors
    /// The store cannot be read.
    pub fn integrity(&self) -> Result<String, StoreError> {
        if self.backend == Backend::Postgres {
            return Ok("ok (PostgreSQL)".into());
        }
        self.rt
            .block_on(async {
                let row = sqlx::query("PRAGMA integrity_check").fetch_one(&self.pool).await?;
                row.try_get::<String, _>(0)
            })
            .map_err(|e| self.err(e))
    }

    /// Run `sql` (the tests' and the benchmark's way to reach the tables).
    ///
    /// # Errors
    /// The statement fails.
    #[doc(hidden)]
    pub fn execute_raw(&self, sql: &str) -> Result<u64, StoreError> {
        self.rt
            .block_on(sqlx::query(sqlx::AssertSqlSafe(sql.to_string())).execute(&self.pool))
            .map(|r| r.rows_affected())
            .map_err(|e| self.err(e))
    }
}

/// A run's columns 0–12 (`SELECT id, trainee, lesson, lesson_hash, route, kind, started,
/// status, wall_s, sim_s, passed, graded_attempt, official`), without children.
fn run_from_row(row: &AnyRow) -> Result<RunRecord, sqlx::Error> {
    let word = |i: usize, what: &str| -> Result<String, sqlx::Error> {
        row.try_get::<String, _>(i).map_err(|e| sqlx::Error::Decode(format!("{what}: {e}").into()))
    };
    let bad = |what: &str, v: &str| sqlx::Error::Decode(format!("{what} {v:?} is not one this program knows").into());
    let route = word(4, "route")?;
    let kind = word(5, "kind")?;
    let status = word(7, "status")?;
    Ok(RunRecord {
        id: word(0, "id")?,
        trainee: word(1, "trainee")?,
        lesson: word(2, "lesson")?,
        lesson_hash: word(3, "lesson_hash")?,
        route: Route::from_name(&route).ok_or_else(|| bad("route", &route))?,
        kind: Kind::from_name(&kind).ok_or_else(|| bad("kind", &kind))?,
        started: word(6, "started")?,
        status: Status::from_name(&status).ok_or_else(|| bad("status", &status))?,
        wall_s: row.try_get(8)?,
        sim_s: row.try_get(9)?,
        passed: row.try_get::<Option<i64>, _>(10)?.map(|v| v != 0),
        graded_attempt: count(row.try_get(11)?),
        official: row.try_get::<i64, _>(12)? != 0,
        attempts: Vec::new(),
        files: Vec::new(),
        signature: None,
    })
}

fn count(v: i64) -> u32 {
    u32::try_from(v).unwrap_or(0)
}

fn wide(v: i64) -> u64 {
    u64::try_from(v).unwrap_or(0)
}

/// Now, RFC 3339 UTC to the second (`2026-12-24T09:41:00Z`).
#[must_use]
pub fn now() -> String {
    time::OffsetDateTime::now_utc()
        .format(time::macros::format_description!("[year]-[month]-[day]T[hour]:[minute]:[second]Z"))
        .unwrap_or_default()
}

/// `--since`: a date (`2026-12-01`) or an RFC 3339 time, as the bound started times
/// compare against (they are all UTC RFC 3339, so text order is time order).
fn since_bound(since: &str) -> Result<String, String> {
    let date = time::macros::format_description!("[year]-[month]-[day]");
    if time::Date::parse(since, &date).is_ok() {
        return Ok(format!("{since}T00:00:00Z"));
    }
    time::OffsetDateTime::parse(since, &time::format_description::well_known::Rfc3339)
        .map_err(|_| format!("--since {since:?}: a date (2026-12-01) or an RFC 3339 time (2026-12-01T09:00:00Z)"))
        .and_then(|t| {
            t.to_offset(time::UtcOffset::UTC)
                .format(&time::format_description::well_known::Rfc3339)
                .map_err(|e| e.to_string())
        })
}

/// A URL with its password replaced by `***`.
fn hide_password(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else { return url.to_string() };
    match rest.split_once('@') {
        Some((user, host)) if user.contains(':') => {
            format!("{scheme}://{}:***@{host}", user.split(':').next().unwrap_or(""))
        }
        _ => url.to_string(),
    }
}
