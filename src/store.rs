//! The SQLite store in the data folder: demonstrations, jobs (which are also the job queue), results,
//! signs, API keys.
//!
//! Durability: WAL with `synchronous = FULL`, so a transaction that returned is on disk even after a
//! power cut (NORMAL would only survive a process crash; the job queue is small, so the extra fsync per
//! commit is cheap). Every write is one transaction. The queue lives in the `jobs` table: a worker claims
//! the oldest `queued` row with one `UPDATE ... RETURNING`, so a crash leaves at most `running` rows,
//! which [`Store::recover`] puts back in the queue at start.
//!
//! Connections come from a small pool (WAL lets readers run while a writer commits); every call is
//! blocking, so async handlers go through [`Store::call`] (tokio's blocking pool).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use anyhow::Context;
use rusqlite::{params, Connection, OptionalExtension, Row, TransactionBehavior};
use serde::{Deserialize, Serialize};

use crate::error::ApiError;

/// Schema migrations, applied in order; `PRAGMA user_version` counts the applied ones.
const MIGRATIONS: &[&str] = &[
    r#"
CREATE TABLE demonstrations (
    id TEXT PRIMARY KEY,
    name TEXT,
    source TEXT,
    frames INTEGER NOT NULL,
    duration REAL NOT NULL,
    created_at TEXT NOT NULL,
    body TEXT NOT NULL,
    -- 'upload' (POST /v1/demonstrations, jobs) or 'sign' (a dictionary entry's motion)
    origin TEXT NOT NULL DEFAULT 'upload'
);
CREATE TABLE jobs (
    seq INTEGER PRIMARY KEY AUTOINCREMENT,
    id TEXT NOT NULL UNIQUE,
    demonstration_id TEXT NOT NULL REFERENCES demonstrations(id),
    robot TEXT NOT NULL,
    method TEXT NOT NULL,
    options TEXT NOT NULL,
    status TEXT NOT NULL,
    progress TEXT,
    error TEXT,
    outcome TEXT,
    cancel_requested INTEGER NOT NULL DEFAULT 0,
    attempts INTEGER NOT NULL DEFAULT 0,
    idempotency_key TEXT UNIQUE,
    request_hash TEXT,
    sign_slug TEXT,
    created_at TEXT NOT NULL,
    started_at TEXT,
    finished_at TEXT
);
CREATE INDEX jobs_by_status ON jobs(status, seq);
CREATE TABLE results (
    job_id TEXT PRIMARY KEY REFERENCES jobs(id),
    body TEXT NOT NULL
);
CREATE TABLE signs (
    slug TEXT PRIMARY KEY,
    gloss TEXT NOT NULL,
    language TEXT NOT NULL,
    meaning TEXT NOT NULL,
    tags TEXT NOT NULL,
    provenance TEXT NOT NULL,
    demonstration_id TEXT NOT NULL REFERENCES demonstrations(id),
    builtin INTEGER NOT NULL,
    created_at TEXT NOT NULL,
    updated_at TEXT NOT NULL
);
CREATE TABLE seeded_signs (slug TEXT PRIMARY KEY);
CREATE TABLE sign_trajectories (
    slug TEXT NOT NULL,
    robot TEXT NOT NULL,
    method TEXT NOT NULL,
    job_id TEXT NOT NULL REFERENCES jobs(id),
    PRIMARY KEY (slug, robot, method)
);
CREATE TABLE api_keys (
    hash BLOB PRIMARY KEY,
    created_at TEXT NOT NULL
);
"#,
    r#"
-- What was assumed in reading a demonstration (JSON list of warnings; NULL when none), kept
-- beside its body so that a job, and a list, show it without parsing the body; a job copies its
-- demonstration's when it is created.
ALTER TABLE demonstrations ADD COLUMN warnings TEXT;
ALTER TABLE jobs ADD COLUMN warnings TEXT;
"#,
    r#"
-- Who created a demonstration or a job: the owner id of the API key it was made with (the key's
-- hex SHA-256, never the key). NULL for rows made without a key (an instance with no keys
-- configured) or before this column existed: any key may change those.
ALTER TABLE demonstrations ADD COLUMN owner TEXT;
ALTER TABLE jobs ADD COLUMN owner TEXT;
CREATE INDEX jobs_by_owner ON jobs(owner, status);
"#,
];

/// What [`Store::recover`] did with the jobs a crash left running.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Recovered {
    /// Put back in the queue.
    pub requeued: usize,
    /// Ended `failed`: they had used up their attempts.
    pub failed: usize,
}

/// A job's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JobStatus {
    Queued,
    Running,
    Succeeded,
    Failed,
    Cancelled,
}

impl JobStatus {
    pub const ALL: [JobStatus; 5] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Succeeded,
        JobStatus::Failed,
        JobStatus::Cancelled,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    /// The status named `s` (as [`JobStatus::as_str`] spells it).
    pub fn from_name(s: &str) -> Option<JobStatus> {
        JobStatus::ALL.into_iter().find(|j| j.as_str() == s)
    }

    fn parse(s: &str) -> rusqlite::Result<JobStatus> {
        JobStatus::from_name(s).ok_or_else(|| {
            rusqlite::Error::InvalidColumnType(0, s.to_string(), rusqlite::types::Type::Text)
        })
    }

    pub fn is_terminal(self) -> bool {
        matches!(
            self,
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled
        )
    }
}

/// A stored demonstration's summary (the body is fetched separately).
#[derive(Debug, Clone)]
pub struct DemoRow {
    pub id: String,
    pub name: Option<String>,
    pub source: Option<String>,
    pub frames: i64,
    pub duration: f64,
    pub created_at: String,
    /// Its warnings (JSON list), when it has any.
    pub warnings: Option<String>,
}

/// A job row. JSON columns are kept as text; the API layer parses them.
#[derive(Debug, Clone)]
pub struct JobRow {
    pub id: String,
    pub demonstration_id: String,
    pub robot: String,
    pub method: String,
    /// The run's options (JSON of `retarget::Options`).
    pub options: String,
    pub status: JobStatus,
    /// Last progress report (JSON of `retarget::Progress`).
    pub progress: Option<String>,
    /// Why it failed (JSON: `{title, detail, path?, frame?}`).
    pub error: Option<String>,
    /// `feasible` or `infeasible` for a succeeded job.
    pub outcome: Option<String>,
    pub cancel_requested: bool,
    /// How many times a worker started it (more than 1 after a restart).
    pub attempts: i64,
    /// The sign this job retargets, for sign trajectories.
    pub sign_slug: Option<String>,
    pub created_at: String,
    pub started_at: Option<String>,
    pub finished_at: Option<String>,
    /// Its demonstration's warnings (JSON list), when it has any.
    pub warnings: Option<String>,
    /// The owner id of the key that created it (see [`may_change`]); `None` when made without one.
    pub owner: Option<String>,
}

const JOB_COLUMNS: &str =
    "id, demonstration_id, robot, method, options, status, progress, error, outcome, \
     cancel_requested, attempts, sign_slug, created_at, started_at, finished_at, warnings, owner";

fn job_from_row(r: &Row<'_>) -> rusqlite::Result<JobRow> {
    Ok(JobRow {
        id: r.get(0)?,
        demonstration_id: r.get(1)?,
        robot: r.get(2)?,
        method: r.get(3)?,
        options: r.get(4)?,
        status: JobStatus::parse(&r.get::<_, String>(5)?)?,
        progress: r.get(6)?,
        error: r.get(7)?,
        outcome: r.get(8)?,
        cancel_requested: r.get(9)?,
        attempts: r.get(10)?,
        sign_slug: r.get(11)?,
        created_at: r.get(12)?,
        started_at: r.get(13)?,
        finished_at: r.get(14)?,
        warnings: r.get(15)?,
        owner: r.get(16)?,
    })
}

/// What a new job runs.
#[derive(Debug, Clone)]
pub struct NewJob {
    pub demonstration_id: String,
    pub robot: String,
    pub method: String,
    pub options: String,
    pub sign_slug: Option<String>,
    /// The owner id of the key that asks for it (`None` without keys, and for a sign's trajectory).
    pub owner: Option<String>,
}

/// Whether `caller` (a key's owner id; `None` on an instance without API keys, where every request
/// may) may cancel or delete a row created by `owner`: only its owner may, except that a row no
/// configured key owns any key may: made without keys, before rows had owners, or by a key the
/// operator has since removed from the configuration (`owner_configured` false: a team that
/// rotates its keys can still clear what the old ones made).
pub fn may_change(owner: Option<&str>, caller: Option<&str>, owner_configured: bool) -> bool {
    match (owner, caller) {
        (Some(o), Some(c)) => o == c || !owner_configured,
        _ => true,
    }
}

/// Whether the owner id `owner` is one of the configured keys' (the `api_keys` table holds their
/// digests; an owner id is the digest in lower-case hex).
fn owner_configured(conn: &Connection, owner: Option<&str>) -> rusqlite::Result<bool> {
    let Some(owner) = owner else {
        return Ok(false);
    };
    conn.query_row(
        "SELECT EXISTS (SELECT 1 FROM api_keys WHERE lower(hex(hash)) = ?1)",
        [owner],
        |r| r.get(0),
    )
}

/// The outcome of [`Store::create_job`].
#[derive(Debug)]
pub enum Created {
    New(JobRow),
    /// The `Idempotency-Key` was seen before with the same request: the job it made.
    Existing(JobRow),
    /// The key was seen before with a different request.
    KeyReused,
    /// The queue holds this many jobs already.
    QueueFull(usize),
    /// The job's owner has this many jobs queued or running already.
    QuotaExceeded(usize),
    /// Its demonstration (this id) is not, or no longer, stored.
    NoDemonstration(String),
}

/// The outcome of [`Store::delete_job`].
#[derive(Debug)]
pub enum JobDeletion {
    /// It was queued and is now cancelled (it stays, `cancelled`).
    Cancelled(JobRow),
    /// It is running; the worker stops it at its next check.
    Requested(JobRow),
    /// It had ended; it and its result are gone.
    Removed,
    /// It had ended, and it holds this sign's cached trajectory: kept.
    SignTrajectory(String),
    /// Another key created it.
    NotOwner(JobRow),
    NotFound,
}

/// The outcome of [`Store::delete_demonstration`].
#[derive(Debug)]
pub enum DemoDeletion {
    /// It and the finished jobs made from it are gone.
    Deleted,
    /// Another key stored it.
    NotOwner,
    /// This sign of the dictionary shows it.
    Sign(String),
    /// These jobs, queued or running, use it (oldest first).
    InUse(Vec<String>),
    NotFound,
}

/// A sign as stored.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SignRow {
    pub slug: String,
    pub gloss: String,
    pub language: String,
    pub meaning: String,
    pub tags: Vec<String>,
    pub provenance: serde_json::Value,
    pub demonstration_id: String,
    pub builtin: bool,
    pub created_at: String,
    pub updated_at: String,
}

fn sign_from_row(r: &Row<'_>) -> rusqlite::Result<SignRow> {
    let tags: String = r.get(4)?;
    let prov: String = r.get(5)?;
    Ok(SignRow {
        slug: r.get(0)?,
        gloss: r.get(1)?,
        language: r.get(2)?,
        meaning: r.get(3)?,
        tags: serde_json::from_str(&tags).unwrap_or_default(),
        provenance: serde_json::from_str(&prov).unwrap_or(serde_json::Value::Null),
        demonstration_id: r.get(6)?,
        builtin: r.get(7)?,
        created_at: r.get(8)?,
        updated_at: r.get(9)?,
    })
}

const SIGN_COLUMNS: &str =
    "slug, gloss, language, meaning, tags, provenance, demonstration_id, builtin, created_at, updated_at";

/// Filters of the sign list.
#[derive(Debug, Clone, Default)]
pub struct SignQuery {
    /// Case-insensitive text searched in slug, gloss, meaning and tags.
    pub q: Option<String>,
    pub language: Option<String>,
    pub tag: Option<String>,
    pub limit: i64,
    pub offset: i64,
}

/// Connections the store keeps open for reuse; a call beyond them opens one and closes it after.
pub const POOL_SIZE: usize = 16;

/// The store.
pub struct Store {
    path: PathBuf,
    pool: Mutex<Vec<Connection>>,
}

/// A pooled connection, returned to the pool when dropped.
pub struct Conn<'a> {
    store: &'a Store,
    conn: Option<Connection>,
}

impl std::ops::Deref for Conn<'_> {
    type Target = Connection;
    fn deref(&self) -> &Connection {
        self.conn.as_ref().expect("connection present until drop")
    }
}
impl std::ops::DerefMut for Conn<'_> {
    fn deref_mut(&mut self) -> &mut Connection {
        self.conn.as_mut().expect("connection present until drop")
    }
}
impl Drop for Conn<'_> {
    fn drop(&mut self) {
        if let (Some(c), Ok(mut pool)) = (self.conn.take(), self.store.pool.lock()) {
            if pool.len() < POOL_SIZE {
                pool.push(c);
            }
        }
    }
}

/// Current time, RFC 3339 in UTC with milliseconds.
/// How a running job ended, for [`Store::finish_job`].
#[derive(Debug, Clone, Copy)]
pub struct JobEnd<'a> {
    /// The final status (succeeded, failed or cancelled).
    pub status: JobStatus,
    /// `feasible` or `infeasible` for a succeeded job (the result's verdict, kept for listing).
    pub outcome: Option<&'a str>,
    /// The failure document of a failed job.
    pub error_json: Option<&'a str>,
    /// The result document of a succeeded job.
    pub result: Option<&'a str>,
    /// The last progress report, if not stored yet.
    pub progress_json: Option<&'a str>,
}

impl<'a> JobEnd<'a> {
    /// An end with `status` and nothing else.
    pub fn new(status: JobStatus) -> JobEnd<'a> {
        JobEnd {
            status,
            outcome: None,
            error_json: None,
            result: None,
            progress_json: None,
        }
    }
}

pub fn now() -> String {
    let d = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    let secs = d.as_secs() as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02}T{:02}:{:02}:{:02}.{:03}Z",
        rem / 3600,
        rem / 60 % 60,
        rem % 60,
        d.subsec_millis()
    )
}

impl Store {
    /// Opens (creating when needed) `dir/signmotion.db` and applies pending migrations.
    pub fn open(dir: &Path) -> anyhow::Result<Store> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create data folder {}", dir.display()))?;
        let store = Store {
            path: dir.join("signmotion.db"),
            pool: Mutex::new(Vec::new()),
        };
        let mut conn = store.conn()?;
        let mode: String = conn.query_row("PRAGMA journal_mode = WAL", [], |r| r.get(0))?;
        anyhow::ensure!(
            mode.eq_ignore_ascii_case("wal"),
            "SQLite refused WAL mode (got {mode})"
        );
        let version: i64 = conn.query_row("PRAGMA user_version", [], |r| r.get(0))?;
        for (i, sql) in MIGRATIONS.iter().enumerate().skip(version.max(0) as usize) {
            let tx = conn.transaction()?;
            tx.execute_batch(sql)
                .with_context(|| format!("migration {}", i + 1))?;
            tx.pragma_update(None, "user_version", (i + 1) as i64)?;
            tx.commit()?;
        }
        drop(conn);
        Ok(store)
    }

    fn conn(&self) -> anyhow::Result<Conn<'_>> {
        if let Some(c) = self
            .pool
            .lock()
            .map_err(|_| anyhow::anyhow!("store pool poisoned"))?
            .pop()
        {
            return Ok(Conn {
                store: self,
                conn: Some(c),
            });
        }
        let c = Connection::open(&self.path)
            .with_context(|| format!("cannot open {}", self.path.display()))?;
        c.busy_timeout(std::time::Duration::from_secs(10))?;
        c.pragma_update(None, "synchronous", "FULL")?;
        c.pragma_update(None, "foreign_keys", "ON")?;
        Ok(Conn {
            store: self,
            conn: Some(c),
        })
    }

    /// Runs a blocking store call on tokio's blocking pool.
    pub async fn call<R, F>(self: &Arc<Self>, f: F) -> Result<R, ApiError>
    where
        R: Send + 'static,
        F: FnOnce(&Store) -> Result<R, ApiError> + Send + 'static,
    {
        let store = self.clone();
        tokio::task::spawn_blocking(move || f(&store))
            .await
            .map_err(|e| ApiError::Internal(anyhow::anyhow!("store task failed: {e}")))?
    }

    pub fn ping(&self) -> anyhow::Result<()> {
        self.conn()?.query_row("SELECT 1", [], |_| Ok(()))?;
        Ok(())
    }

    // ---- demonstrations ----

    /// Stores an uploaded demonstration, made by the key with owner id `owner` (`None`: without a key).
    pub fn insert_demonstration(
        &self,
        row: &DemoRow,
        body: &str,
        owner: Option<&str>,
    ) -> anyhow::Result<()> {
        self.conn()?.execute(
            "INSERT INTO demonstrations (id, name, source, frames, duration, created_at, body, warnings, owner) \
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
            params![
                row.id,
                row.name,
                row.source,
                row.frames,
                row.duration,
                row.created_at,
                body,
                row.warnings,
                owner
            ],
        )?;
        Ok(())
    }

    pub fn get_demonstration(&self, id: &str) -> anyhow::Result<Option<(DemoRow, String)>> {
        Ok(self
            .conn()?
            .query_row(
                "SELECT id, name, source, frames, duration, created_at, warnings, body FROM demonstrations WHERE id = ?1",
                [id],
                |r| Ok((demo_from_row(r)?, r.get(7)?)),
            )
            .optional()?)
    }

    /// Uploaded demonstrations (not the signs'), newest first.
    pub fn list_demonstrations(
        &self,
        limit: i64,
        offset: i64,
    ) -> anyhow::Result<(Vec<DemoRow>, i64)> {
        let conn = self.conn()?;
        let total = conn.query_row(
            "SELECT COUNT(*) FROM demonstrations WHERE origin = 'upload'",
            [],
            |r| r.get(0),
        )?;
        let mut stmt = conn.prepare(
            "SELECT id, name, source, frames, duration, created_at, warnings FROM demonstrations \
             WHERE origin = 'upload' ORDER BY rowid DESC LIMIT ?1 OFFSET ?2",
        )?;
        let rows = stmt
            .query_map([limit, offset], demo_from_row)?
            .collect::<Result<_, _>>()?;
        Ok((rows, total))
    }

    // ---- jobs ----

    /// Jobs, newest first, optionally only those with one status; and how many match in all.
    pub fn list_jobs(
        &self,
        status: Option<JobStatus>,
        limit: i64,
        offset: i64,
    ) -> anyhow::Result<(Vec<JobRow>, i64)> {
        let conn = self.conn()?;
        let status = status.map(JobStatus::as_str);
        let total = conn.query_row(
            "SELECT COUNT(*) FROM jobs WHERE ?1 IS NULL OR status = ?1",
            [status],
            |r| r.get(0),
        )?;
        let mut stmt = conn.prepare(&format!(
            "SELECT {JOB_COLUMNS} FROM jobs WHERE ?1 IS NULL OR status = ?1 \
             ORDER BY seq DESC LIMIT ?2 OFFSET ?3"
        ))?;
        let rows = stmt
            .query_map(params![status, limit, offset], job_from_row)?
            .collect::<Result<_, _>>()?;
        Ok((rows, total))
    }

    /// Creates a queued job unless the idempotency key was used before, the job's owner has
    /// `per_owner` jobs queued or running already, or the queue is full. `idempotency` is
    /// `(key, hash of the request)`.
    pub fn create_job(
        &self,
        job: &NewJob,
        idempotency: Option<(&str, &str)>,
        queue_size: usize,
        per_owner: usize,
    ) -> anyhow::Result<Created> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        if let Some((key, hash)) = idempotency {
            let seen: Option<(String, Option<String>)> = tx
                .query_row(
                    "SELECT id, request_hash FROM jobs WHERE idempotency_key = ?1",
                    [key],
                    |r| Ok((r.get(0)?, r.get(1)?)),
                )
                .optional()?;
            if let Some((id, seen_hash)) = seen {
                if seen_hash.as_deref() != Some(hash) {
                    return Ok(Created::KeyReused);
                }
                let row = tx.query_row(
                    &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                    [id],
                    job_from_row,
                )?;
                return Ok(Created::Existing(row));
            }
        }
        if !demonstration_in(&tx, &job.demonstration_id)? {
            return Ok(Created::NoDemonstration(job.demonstration_id.clone()));
        }
        if let Some(owner) = &job.owner {
            let active = active_jobs_of(&tx, owner)?;
            if active >= per_owner {
                return Ok(Created::QuotaExceeded(active));
            }
        }
        let queued = queued_count(&tx)?;
        if queued >= queue_size {
            return Ok(Created::QueueFull(queued));
        }
        let row = insert_job(&tx, job, idempotency)?;
        tx.commit()?;
        Ok(Created::New(row))
    }

    /// Jobs queued or running that the key with owner id `owner` created (its quota's use).
    pub fn active_jobs(&self, owner: &str) -> anyhow::Result<usize> {
        Ok(active_jobs_of(&*self.conn()?, owner)?)
    }

    /// A job made before with this `Idempotency-Key`: the same job when the request hash matches.
    pub fn find_idempotent(&self, key: &str, hash: &str) -> anyhow::Result<Option<Created>> {
        let conn = self.conn()?;
        let seen: Option<(String, Option<String>)> = conn
            .query_row(
                "SELECT id, request_hash FROM jobs WHERE idempotency_key = ?1",
                [key],
                |r| Ok((r.get(0)?, r.get(1)?)),
            )
            .optional()?;
        let Some((id, seen_hash)) = seen else {
            return Ok(None);
        };
        if seen_hash.as_deref() != Some(hash) {
            return Ok(Some(Created::KeyReused));
        }
        let row = conn.query_row(
            &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
            [id],
            job_from_row,
        )?;
        Ok(Some(Created::Existing(row)))
    }

    pub fn get_job(&self, id: &str) -> anyhow::Result<Option<JobRow>> {
        Ok(self
            .conn()?
            .query_row(
                &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                [id],
                job_from_row,
            )
            .optional()?)
    }

    /// Takes the oldest queued job and marks it running (one statement: two workers never get the same job).
    pub fn claim_next(&self) -> anyhow::Result<Option<JobRow>> {
        Ok(self
            .conn()?
            .query_row(
                &format!(
                    "UPDATE jobs SET status = 'running', started_at = ?1, attempts = attempts + 1, progress = NULL \
                     WHERE seq = (SELECT seq FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1) \
                     RETURNING {JOB_COLUMNS}"
                ),
                [now()],
                job_from_row,
            )
            .optional()?)
    }

    pub fn set_progress(&self, id: &str, progress_json: &str) -> anyhow::Result<()> {
        self.conn()?.execute(
            "UPDATE jobs SET progress = ?2 WHERE id = ?1 AND status = 'running'",
            params![id, progress_json],
        )?;
        Ok(())
    }

    /// Ends a running job in one transaction: its status, its result document when there is one, and
    /// its last progress report when the run's throttled progress writes had not stored it yet.
    /// Returns the job as it ended (what its followers are told).
    pub fn finish_job(&self, id: &str, end: &JobEnd<'_>) -> anyhow::Result<JobRow> {
        let JobEnd {
            status,
            outcome,
            error_json,
            result,
            progress_json,
        } = *end;
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        if let Some(body) = result {
            tx.execute(
                "INSERT OR REPLACE INTO results (job_id, body) VALUES (?1, ?2)",
                params![id, body],
            )?;
        }
        if let Some(p) = progress_json {
            tx.execute(
                "UPDATE jobs SET progress = ?2 WHERE id = ?1",
                params![id, p],
            )?;
        }
        let row = tx.query_row(
            &format!(
                "UPDATE jobs SET status = ?2, outcome = ?3, error = ?4, finished_at = ?5 WHERE id = ?1 \
                 RETURNING {JOB_COLUMNS}"
            ),
            params![id, status.as_str(), outcome, error_json, now()],
            job_from_row,
        )?;
        tx.commit()?;
        Ok(row)
    }

    /// Puts a running job back in the queue (a graceful shutdown while it ran); returns it as
    /// queued (`None` when it was not running). The run's attempt is given back: only a start that
    /// the process did not survive counts against `--max-attempts` (see [`Store::recover`]), so
    /// restarts of a healthy service never fail a healthy job.
    pub fn requeue(&self, id: &str) -> anyhow::Result<Option<JobRow>> {
        Ok(self
            .conn()?
            .query_row(
                &format!(
                    "UPDATE jobs SET status = 'queued', started_at = NULL, progress = NULL, \
                     attempts = MAX(attempts - 1, 0) \
                     WHERE id = ?1 AND status = 'running' RETURNING {JOB_COLUMNS}"
                ),
                [id],
                job_from_row,
            )
            .optional()?)
    }

    /// At start: jobs left running by a crash run again, unless their cancellation was requested,
    /// or a worker already started them `max_attempts` times: those end `failed` ("the worker died
    /// while running this job"), so that a job that kills the process cannot kill every restart.
    /// (A job a graceful shutdown re-queued is not running here: its attempt was given back.)
    pub fn recover(&self, max_attempts: i64) -> anyhow::Result<Recovered> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        tx.execute(
            "UPDATE jobs SET status = 'cancelled', finished_at = ?1 WHERE status = 'running' AND cancel_requested = 1",
            [now()],
        )?;
        let error = serde_json::json!({
            "title": "the worker died while running this job",
            "detail": format!(
                "the process ended while this job ran, {max_attempts} time(s): it is not run again"
            ),
        })
        .to_string();
        let failed = tx.execute(
            "UPDATE jobs SET status = 'failed', error = ?1, finished_at = ?2 \
             WHERE status = 'running' AND attempts >= ?3",
            params![error, now(), max_attempts],
        )?;
        let requeued = tx.execute(
            "UPDATE jobs SET status = 'queued', started_at = NULL, progress = NULL WHERE status = 'running'",
            [],
        )?;
        tx.commit()?;
        Ok(Recovered { requeued, failed })
    }

    /// `DELETE /v1/jobs/{id}` for `caller` (a key's owner id, `None` without keys; see
    /// [`may_change`]): a queued job is cancelled, a running one asked to stop, a finished one removed
    /// with its result (unless it is a sign's cached trajectory).
    pub fn delete_job(&self, id: &str, caller: Option<&str>) -> anyhow::Result<JobDeletion> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let Some(row) = tx
            .query_row(
                &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                [id],
                job_from_row,
            )
            .optional()?
        else {
            return Ok(JobDeletion::NotFound);
        };
        let configured = owner_configured(&tx, row.owner.as_deref())?;
        if !may_change(row.owner.as_deref(), caller, configured) {
            return Ok(JobDeletion::NotOwner(row));
        }
        let result = match row.status {
            JobStatus::Queued => {
                tx.execute(
                    "UPDATE jobs SET status = 'cancelled', cancel_requested = 1, finished_at = ?2 WHERE id = ?1",
                    params![id, now()],
                )?;
                let row = tx.query_row(
                    &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                    [id],
                    job_from_row,
                )?;
                JobDeletion::Cancelled(row)
            }
            JobStatus::Running => {
                tx.execute("UPDATE jobs SET cancel_requested = 1 WHERE id = ?1", [id])?;
                JobDeletion::Requested(JobRow {
                    cancel_requested: true,
                    ..row
                })
            }
            JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled => {
                let sign: Option<String> = tx
                    .query_row(
                        "SELECT slug FROM sign_trajectories WHERE job_id = ?1",
                        [id],
                        |r| r.get(0),
                    )
                    .optional()?;
                match sign {
                    Some(slug) => JobDeletion::SignTrajectory(slug),
                    None => {
                        tx.execute("DELETE FROM results WHERE job_id = ?1", [id])?;
                        tx.execute("DELETE FROM jobs WHERE id = ?1", [id])?;
                        JobDeletion::Removed
                    }
                }
            }
        };
        tx.commit()?;
        Ok(result)
    }

    /// Deletes a demonstration for `caller` (see [`may_change`]) with the finished jobs made from it
    /// and their results; refused while a sign shows it or a job queued or running uses it.
    pub fn delete_demonstration(
        &self,
        id: &str,
        caller: Option<&str>,
    ) -> anyhow::Result<DemoDeletion> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let Some(owner) = tx
            .query_row(
                "SELECT owner FROM demonstrations WHERE id = ?1",
                [id],
                |r| r.get::<_, Option<String>>(0),
            )
            .optional()?
        else {
            return Ok(DemoDeletion::NotFound);
        };
        let configured = owner_configured(&tx, owner.as_deref())?;
        if !may_change(owner.as_deref(), caller, configured) {
            return Ok(DemoDeletion::NotOwner);
        }
        let sign: Option<String> = tx
            .query_row(
                "SELECT slug FROM signs WHERE demonstration_id = ?1 ORDER BY slug LIMIT 1",
                [id],
                |r| r.get(0),
            )
            .optional()?;
        if let Some(slug) = sign {
            return Ok(DemoDeletion::Sign(slug));
        }
        let active: Vec<String> = tx
            .prepare(
                "SELECT id FROM jobs WHERE demonstration_id = ?1 AND status IN ('queued', 'running') \
                 ORDER BY seq",
            )?
            .query_map([id], |r| r.get(0))?
            .collect::<Result<_, _>>()?;
        if !active.is_empty() {
            return Ok(DemoDeletion::InUse(active));
        }
        let made_from = "(SELECT id FROM jobs WHERE demonstration_id = ?1)";
        tx.execute(
            &format!("DELETE FROM sign_trajectories WHERE job_id IN {made_from}"),
            [id],
        )?;
        tx.execute(
            &format!("DELETE FROM results WHERE job_id IN {made_from}"),
            [id],
        )?;
        tx.execute("DELETE FROM jobs WHERE demonstration_id = ?1", [id])?;
        tx.execute("DELETE FROM demonstrations WHERE id = ?1", [id])?;
        tx.commit()?;
        Ok(DemoDeletion::Deleted)
    }

    pub fn get_result(&self, job_id: &str) -> anyhow::Result<Option<String>> {
        Ok(self
            .conn()?
            .query_row(
                "SELECT body FROM results WHERE job_id = ?1",
                [job_id],
                |r| r.get(0),
            )
            .optional()?)
    }

    /// Number of jobs in each status (every status present, zero when none).
    pub fn job_counts(&self) -> anyhow::Result<Vec<(JobStatus, i64)>> {
        let conn = self.conn()?;
        let mut stmt = conn.prepare("SELECT status, COUNT(*) FROM jobs GROUP BY status")?;
        let found: Vec<(String, i64)> = stmt
            .query_map([], |r| Ok((r.get(0)?, r.get(1)?)))?
            .collect::<Result<_, _>>()?;
        Ok(JobStatus::ALL
            .into_iter()
            .map(|s| {
                (
                    s,
                    found
                        .iter()
                        .find(|(n, _)| n == s.as_str())
                        .map_or(0, |(_, c)| *c),
                )
            })
            .collect())
    }

    // ---- signs ----

    /// Inserts or replaces a sign with its demonstration. Cached trajectories of the old version are dropped.
    pub fn put_sign(
        &self,
        sign: &SignRow,
        demo: &DemoRow,
        demo_body: &str,
    ) -> anyhow::Result<bool> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let existed = put_sign_tx(&tx, sign, demo, demo_body)?;
        tx.commit()?;
        Ok(existed)
    }

    /// Loads built-in signs never loaded before (a built-in sign deleted through the API stays deleted).
    /// Returns the slugs loaded.
    pub fn seed_signs(&self, signs: &[(SignRow, DemoRow, String)]) -> anyhow::Result<Vec<String>> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let mut loaded = Vec::new();
        for (sign, demo, body) in signs {
            if tx.execute(
                "INSERT OR IGNORE INTO seeded_signs (slug) VALUES (?1)",
                [&sign.slug],
            )? == 1
            {
                put_sign_tx(&tx, sign, demo, body)?;
                loaded.push(sign.slug.clone());
            }
        }
        tx.commit()?;
        Ok(loaded)
    }

    pub fn get_sign(&self, slug: &str) -> anyhow::Result<Option<SignRow>> {
        Ok(self
            .conn()?
            .query_row(
                &format!("SELECT {SIGN_COLUMNS} FROM signs WHERE slug = ?1"),
                [slug],
                sign_from_row,
            )
            .optional()?)
    }

    pub fn delete_sign(&self, slug: &str) -> anyhow::Result<bool> {
        let mut conn = self.conn()?;
        let tx = conn.transaction()?;
        tx.execute("DELETE FROM sign_trajectories WHERE slug = ?1", [slug])?;
        let n = tx.execute("DELETE FROM signs WHERE slug = ?1", [slug])?;
        tx.commit()?;
        Ok(n == 1)
    }

    /// Signs matching the query, by slug, and the number matching in all.
    pub fn list_signs(&self, q: &SignQuery) -> anyhow::Result<(Vec<SignRow>, i64)> {
        let conn = self.conn()?;
        let filter = "(?1 IS NULL OR slug LIKE ?1 ESCAPE '\\' OR gloss LIKE ?1 ESCAPE '\\' \
                         OR meaning LIKE ?1 ESCAPE '\\' OR tags LIKE ?1 ESCAPE '\\') \
                      AND (?2 IS NULL OR language = ?2 COLLATE NOCASE) \
                      AND (?3 IS NULL OR EXISTS (SELECT 1 FROM json_each(signs.tags) WHERE value = ?3 COLLATE NOCASE))";
        let pattern = q.q.as_ref().map(|t| {
            let escaped = t
                .replace('\\', "\\\\")
                .replace('%', "\\%")
                .replace('_', "\\_");
            format!("%{escaped}%")
        });
        let total = conn.query_row(
            &format!("SELECT COUNT(*) FROM signs WHERE {filter}"),
            params![pattern, q.language, q.tag],
            |r| r.get(0),
        )?;
        let mut stmt = conn.prepare(&format!(
            "SELECT {SIGN_COLUMNS} FROM signs WHERE {filter} ORDER BY slug LIMIT ?4 OFFSET ?5"
        ))?;
        let rows = stmt
            .query_map(
                params![pattern, q.language, q.tag, q.limit, q.offset],
                sign_from_row,
            )?
            .collect::<Result<_, _>>()?;
        Ok((rows, total))
    }

    /// The job that computes (or computed) a sign's trajectory for a robot and method; a new one is queued
    /// when there is none or the last one was cancelled or failed (a failure is tried again on the next
    /// request rather than answered for ever).
    pub fn sign_trajectory_job(
        &self,
        slug: &str,
        job: &NewJob,
        queue_size: usize,
    ) -> anyhow::Result<Created> {
        let mut conn = self.conn()?;
        let tx = conn.transaction_with_behavior(TransactionBehavior::Immediate)?;
        let existing = tx
            .query_row(
                &format!(
                    "SELECT {} FROM sign_trajectories s JOIN jobs j ON j.id = s.job_id \
                     WHERE s.slug = ?1 AND s.robot = ?2 AND s.method = ?3",
                    JOB_COLUMNS
                        .split(", ")
                        .map(|c| format!("j.{c}"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                params![slug, job.robot, job.method],
                job_from_row,
            )
            .optional()?;
        if let Some(row) = existing {
            if !matches!(row.status, JobStatus::Cancelled | JobStatus::Failed) {
                return Ok(Created::Existing(row));
            }
        }
        if !demonstration_in(&tx, &job.demonstration_id)? {
            return Ok(Created::NoDemonstration(job.demonstration_id.clone()));
        }
        let queued = queued_count(&tx)?;
        if queued >= queue_size {
            return Ok(Created::QueueFull(queued));
        }
        let row = insert_job(&tx, job, None)?;
        tx.execute(
            "INSERT OR REPLACE INTO sign_trajectories (slug, robot, method, job_id) VALUES (?1, ?2, ?3, ?4)",
            params![slug, job.robot, job.method, row.id],
        )?;
        tx.commit()?;
        Ok(Created::New(row))
    }

    // ---- API keys ----

    /// Makes the stored key hashes exactly `hashes` (the configuration is the source of truth).
    pub fn replace_api_keys(&self, hashes: &[[u8; 32]]) -> anyhow::Result<()> {
        let mut conn = self.conn()?;
        let tx = conn.transaction()?;
        tx.execute("DELETE FROM api_keys", [])?;
        for h in hashes {
            tx.execute(
                "INSERT OR IGNORE INTO api_keys (hash, created_at) VALUES (?1, ?2)",
                params![&h[..], now()],
            )?;
        }
        tx.commit()?;
        Ok(())
    }

    pub fn api_key_hashes(&self) -> anyhow::Result<Vec<Vec<u8>>> {
        let conn = self.conn()?;
        let mut stmt = conn.prepare("SELECT hash FROM api_keys")?;
        let rows = stmt
            .query_map([], |r| r.get(0))?
            .collect::<Result<_, _>>()?;
        Ok(rows)
    }
}

fn demo_from_row(r: &Row<'_>) -> rusqlite::Result<DemoRow> {
    Ok(DemoRow {
        id: r.get(0)?,
        name: r.get(1)?,
        source: r.get(2)?,
        frames: r.get(3)?,
        duration: r.get(4)?,
        created_at: r.get(5)?,
        warnings: r.get(6)?,
    })
}

/// Whether the demonstration is stored (checked in the transaction that creates a job on it, so a
/// demonstration deleted meanwhile is an answer, not a foreign-key failure).
fn demonstration_in(tx: &rusqlite::Transaction<'_>, id: &str) -> rusqlite::Result<bool> {
    Ok(tx
        .query_row("SELECT 1 FROM demonstrations WHERE id = ?1", [id], |_| {
            Ok(())
        })
        .optional()?
        .is_some())
}

/// Jobs queued or running created by the key with owner id `owner`.
fn active_jobs_of(conn: &Connection, owner: &str) -> rusqlite::Result<usize> {
    let n: i64 = conn.query_row(
        "SELECT COUNT(*) FROM jobs WHERE owner = ?1 AND status IN ('queued', 'running')",
        [owner],
        |r| r.get(0),
    )?;
    Ok(n as usize)
}

/// Jobs waiting for a worker: the bound that makes a full queue answer 503.
fn queued_count(tx: &rusqlite::Transaction<'_>) -> rusqlite::Result<usize> {
    let n: i64 = tx.query_row(
        "SELECT COUNT(*) FROM jobs WHERE status = 'queued'",
        [],
        |r| r.get(0),
    )?;
    Ok(n as usize)
}

fn insert_job(
    tx: &rusqlite::Transaction<'_>,
    job: &NewJob,
    idempotency: Option<(&str, &str)>,
) -> anyhow::Result<JobRow> {
    let id = uuid::Uuid::new_v4().to_string();
    Ok(tx.query_row(
        &format!(
            "INSERT INTO jobs (id, demonstration_id, robot, method, options, status, idempotency_key, request_hash, \
             sign_slug, created_at, warnings, owner) VALUES (?1, ?2, ?3, ?4, ?5, 'queued', ?6, ?7, ?8, ?9, \
             (SELECT warnings FROM demonstrations WHERE id = ?2), ?10) RETURNING {JOB_COLUMNS}"
        ),
        params![
            id,
            job.demonstration_id,
            job.robot,
            job.method,
            job.options,
            idempotency.map(|i| i.0),
            idempotency.map(|i| i.1),
            job.sign_slug,
            now(),
            job.owner
        ],
        job_from_row,
    )?)
}

fn put_sign_tx(
    tx: &rusqlite::Transaction<'_>,
    sign: &SignRow,
    demo: &DemoRow,
    demo_body: &str,
) -> anyhow::Result<bool> {
    tx.execute(
        "INSERT INTO demonstrations (id, name, source, frames, duration, created_at, body, origin, warnings) \
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 'sign', ?8)",
        params![
            demo.id,
            demo.name,
            demo.source,
            demo.frames,
            demo.duration,
            demo.created_at,
            demo_body,
            demo.warnings
        ],
    )?;
    let created_at: Option<String> = tx
        .query_row(
            "SELECT created_at FROM signs WHERE slug = ?1",
            [&sign.slug],
            |r| r.get(0),
        )
        .optional()?;
    let existed = created_at.is_some();
    tx.execute(
        "DELETE FROM sign_trajectories WHERE slug = ?1",
        [&sign.slug],
    )?;
    tx.execute(
        &format!("INSERT OR REPLACE INTO signs ({SIGN_COLUMNS}) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)"),
        params![
            sign.slug,
            sign.gloss,
            sign.language,
            sign.meaning,
            serde_json::to_string(&sign.tags)?,
            serde_json::to_string(&sign.provenance)?,
            sign.demonstration_id,
            sign.builtin,
            created_at.unwrap_or_else(|| sign.created_at.clone()),
            sign.updated_at,
        ],
    )?;
    Ok(existed)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo(id: &str) -> DemoRow {
        DemoRow {
            id: id.into(),
            name: None,
            source: None,
            frames: 2,
            duration: 1.0,
            created_at: now(),
            warnings: None,
        }
    }

    fn new_job(demo: &str) -> NewJob {
        NewJob {
            demonstration_id: demo.into(),
            robot: "yumi-inspire".into(),
            method: "dmp".into(),
            options: "{}".into(),
            sign_slug: None,
            owner: None,
        }
    }

    #[test]
    fn queue_claims_in_order_and_recovers_after_a_crash() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.insert_demonstration(&demo("d"), "{}", None).unwrap();
        let ids: Vec<String> = (0..3)
            .map(
                |_| match store.create_job(&new_job("d"), None, 10, 10).unwrap() {
                    Created::New(j) => j.id,
                    other => panic!("{other:?}"),
                },
            )
            .collect();
        let first = store.claim_next().unwrap().unwrap();
        assert_eq!(first.id, ids[0]);
        assert_eq!(first.status, JobStatus::Running);
        drop(store);
        // "Crash": reopen; the running job goes back to the queue and is claimed first again.
        let store = Store::open(dir.path()).unwrap();
        let requeued = Recovered {
            requeued: 1,
            failed: 0,
        };
        assert_eq!(store.recover(2).unwrap(), requeued);
        let again = store.claim_next().unwrap().unwrap();
        assert_eq!(again.id, ids[0]);
        assert_eq!(again.attempts, 2);
        assert_eq!(store.claim_next().unwrap().unwrap().id, ids[1]);
    }

    /// A job that was running at both of its allowed starts (it may be what kills the process)
    /// ends failed at the next start, with the reason, instead of running a third time.
    #[test]
    fn a_job_that_died_with_its_worker_max_attempts_times_ends_failed() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.insert_demonstration(&demo("d"), "{}", None).unwrap();
        let Created::New(job) = store.create_job(&new_job("d"), None, 10, 10).unwrap() else {
            panic!("created")
        };
        for attempt in 1..=2 {
            let claimed = store.claim_next().unwrap().unwrap();
            assert_eq!(
                (claimed.id.as_str(), claimed.attempts),
                (job.id.as_str(), attempt)
            );
            let want = if attempt < 2 {
                Recovered {
                    requeued: 1,
                    failed: 0,
                }
            } else {
                Recovered {
                    requeued: 0,
                    failed: 1,
                }
            };
            assert_eq!(store.recover(2).unwrap(), want, "after attempt {attempt}");
        }
        assert!(
            store.claim_next().unwrap().is_none(),
            "not run a third time"
        );
        let row = store.get_job(&job.id).unwrap().unwrap();
        assert_eq!(row.status, JobStatus::Failed);
        assert!(row
            .error
            .unwrap()
            .contains("the worker died while running this job"));
    }

    /// A graceful shutdown's re-queue gives the run's attempt back (#16): a job re-queued by many
    /// restarts of a healthy service is still run, and the crash rule still counts its crashes.
    #[test]
    fn a_graceful_requeue_gives_its_attempt_back_and_crashes_still_count() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.insert_demonstration(&demo("d"), "{}", None).unwrap();
        let Created::New(job) = store.create_job(&new_job("d"), None, 10, 10).unwrap() else {
            panic!("created")
        };
        for restart in 1..=5 {
            let claimed = store.claim_next().unwrap().unwrap();
            assert_eq!(
                claimed.attempts, 1,
                "start after {restart} graceful re-queue(s)"
            );
            let queued = store.requeue(&job.id).unwrap().unwrap();
            assert_eq!((queued.status, queued.attempts), (JobStatus::Queued, 0));
            let none = Recovered {
                requeued: 0,
                failed: 0,
            };
            assert_eq!(store.recover(2).unwrap(), none, "nothing was left running");
        }
        assert!(store.requeue(&job.id).unwrap().is_none(), "not running");
        // Then two crashes while it runs: the poison-job rule as before.
        assert_eq!(store.claim_next().unwrap().unwrap().attempts, 1);
        let once = Recovered {
            requeued: 1,
            failed: 0,
        };
        assert_eq!(store.recover(2).unwrap(), once);
        assert_eq!(store.claim_next().unwrap().unwrap().attempts, 2);
        let poisoned = Recovered {
            requeued: 0,
            failed: 1,
        };
        assert_eq!(store.recover(2).unwrap(), poisoned);
        assert_eq!(
            store.get_job(&job.id).unwrap().unwrap().status,
            JobStatus::Failed
        );
    }

    #[test]
    fn queue_size_and_idempotency() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.insert_demonstration(&demo("d"), "{}", None).unwrap();
        let a = match store
            .create_job(&new_job("d"), Some(("k", "h1")), 2, 2)
            .unwrap()
        {
            Created::New(j) => j,
            other => panic!("{other:?}"),
        };
        match store
            .create_job(&new_job("d"), Some(("k", "h1")), 2, 2)
            .unwrap()
        {
            Created::Existing(j) => assert_eq!(j.id, a.id),
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            store
                .create_job(&new_job("d"), Some(("k", "h2")), 2, 2)
                .unwrap(),
            Created::KeyReused
        ));
        assert!(matches!(
            store.create_job(&new_job("d"), None, 2, 2).unwrap(),
            Created::New(_)
        ));
        assert!(matches!(
            store.create_job(&new_job("d"), None, 2, 2).unwrap(),
            Created::QueueFull(2)
        ));
    }

    /// A data folder from before rows had owners opens with its rows intact and ownerless: any key
    /// may cancel their jobs; a job a key created only that key may.
    #[test]
    fn rows_from_before_owners_keep_working_and_only_the_owner_changes_an_owned_job() {
        let dir = tempfile::tempdir().unwrap();
        {
            let conn = Connection::open(dir.path().join("signmotion.db")).unwrap();
            for sql in &MIGRATIONS[..2] {
                conn.execute_batch(sql).unwrap();
            }
            conn.pragma_update(None, "user_version", 2).unwrap();
            conn.execute_batch(
                "INSERT INTO demonstrations (id, frames, duration, created_at, body) \
                 VALUES ('old', 2, 1.0, '2026-01-01T00:00:00.000Z', '{}'); \
                 INSERT INTO jobs (id, demonstration_id, robot, method, options, status, created_at) \
                 VALUES ('old-job', 'old', 'yumi-inspire', 'dmp', '{}', 'queued', '2026-01-01T00:00:00.000Z');",
            )
            .unwrap();
        }
        let store = Store::open(dir.path()).unwrap();
        assert!(store.get_demonstration("old").unwrap().is_some());
        let old = store.get_job("old-job").unwrap().unwrap();
        assert_eq!(old.owner, None);
        assert!(matches!(
            store.delete_job("old-job", Some("key-a")).unwrap(),
            JobDeletion::Cancelled(_)
        ));

        let owned = NewJob {
            owner: Some("key-a".into()),
            ..new_job("old")
        };
        let Created::New(job) = store.create_job(&owned, None, 10, 10).unwrap() else {
            panic!("created")
        };
        assert_eq!(job.owner.as_deref(), Some("key-a"));
        assert!(matches!(
            store.delete_job(&job.id, Some("key-b")).unwrap(),
            JobDeletion::NotOwner(_)
        ));
        assert_eq!(
            store.get_job(&job.id).unwrap().unwrap().status,
            JobStatus::Queued,
            "another key's cancel changed nothing"
        );
        assert!(matches!(
            store.delete_job(&job.id, Some("key-a")).unwrap(),
            JobDeletion::Cancelled(_)
        ));
    }

    #[test]
    fn timestamps_are_rfc3339() {
        let t = now();
        assert_eq!(t.len(), 24, "{t}");
        assert!(
            t.ends_with('Z') && &t[4..5] == "-" && &t[10..11] == "T",
            "{t}"
        );
        assert!(t.as_str() > "2024-01-01");
    }
}
