//! The job store: every read and write of jobs and results goes through [`Store`], so another
//! backend (PostgreSQL with `FOR UPDATE SKIP LOCKED`) replaces this one file.
//!
//! SQLite settings on every pooled connection: WAL, `synchronous=NORMAL`, a busy timeout and
//! foreign keys. Writes are single statements or short `BEGIN IMMEDIATE` transactions; none is
//! held across a solve.

use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions, SqliteRow,
    SqliteSynchronous,
};
use sqlx::Row;

use super::record::{now_ms, ClaimedJob, JobRecord, JobStatus};

/// Failures of the store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("database: {0}")]
    Database(#[from] sqlx::Error),
    #[error("migration: {0}")]
    Migration(#[from] sqlx::migrate::MigrateError),
    #[error("corrupt row: {0}")]
    Corrupt(String),
}

/// Filters and paging of `GET /jobs`.
#[derive(Debug, Clone, Default)]
pub struct ListFilter {
    pub statuses: Vec<JobStatus>,
    pub process_ids: Vec<String>,
    pub limit: u32,
    pub offset: u64,
}

/// The SQLite job store.
#[derive(Debug, Clone)]
pub struct Store {
    pool: SqlitePool,
}

macro_rules! job_columns {
    () => {
        "id, process_id, inputs, status, progress, message, created_ms, started_ms, \
         finished_ms, updated_ms, attempts, error"
    };
}
const SELECT_JOB_BY_ID: &str = concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = ?");

fn job_from_row(row: &SqliteRow) -> Result<JobRecord, StoreError> {
    let status: String = row.try_get("status")?;
    Ok(JobRecord {
        id: row.try_get("id")?,
        process_id: row.try_get("process_id")?,
        inputs: row.try_get("inputs")?,
        status: JobStatus::parse(&status)
            .ok_or_else(|| StoreError::Corrupt(format!("status {status}")))?,
        progress: row.try_get::<i64, _>("progress")?.clamp(0, 100) as u8,
        message: row.try_get("message")?,
        created_ms: row.try_get("created_ms")?,
        started_ms: row.try_get("started_ms")?,
        finished_ms: row.try_get("finished_ms")?,
        updated_ms: row.try_get("updated_ms")?,
        attempts: row.try_get("attempts")?,
        error: row.try_get("error")?,
    })
}

impl Store {
    /// Opens (creating if missing) the database at `path` and applies the embedded migrations.
    pub async fn open(path: &str, max_connections: u32) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::from_str(&format!("sqlite://{path}"))?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(Duration::from_secs(10))
            .foreign_keys(true);
        let pool = SqlitePoolOptions::new()
            .max_connections(max_connections.max(2))
            .connect_with(options)
            .await?;
        sqlx::migrate!("./migrations").run(&pool).await?;
        Ok(Self { pool })
    }

    /// Stores a new `accepted` job.
    pub async fn insert(
        &self,
        id: &str,
        process_id: &str,
        inputs: &str,
    ) -> Result<JobRecord, StoreError> {
        let now = now_ms();
        sqlx::query(
            "INSERT INTO jobs (id, process_id, inputs, status, progress, message, created_ms, updated_ms, seq)
             VALUES (?, ?, ?, 'accepted', 0, 'queued', ?, ?,
                     (SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs))",
        )
        .bind(id)
        .bind(process_id)
        .bind(inputs)
        .bind(now)
        .bind(now)
        .execute(&self.pool)
        .await?;
        Ok(JobRecord {
            id: id.into(),
            process_id: process_id.into(),
            inputs: inputs.into(),
            status: JobStatus::Accepted,
            progress: 0,
            message: Some("queued".into()),
            created_ms: now,
            started_ms: None,
            finished_ms: None,
            updated_ms: now,
            attempts: 0,
            error: None,
        })
    }

    /// One job.
    pub async fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let row = sqlx::query(SELECT_JOB_BY_ID)
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.as_ref().map(job_from_row).transpose()
    }

    /// Jobs newest first, filtered and paged, with the number matched before paging.
    pub async fn list(&self, filter: &ListFilter) -> Result<(Vec<JobRecord>, u64), StoreError> {
        let mut clauses = Vec::new();
        if !filter.statuses.is_empty() {
            clauses.push(format!(
                "status IN ({})",
                vec!["?"; filter.statuses.len()].join(", ")
            ));
        }
        if !filter.process_ids.is_empty() {
            clauses.push(format!(
                "process_id IN ({})",
                vec!["?"; filter.process_ids.len()].join(", ")
            ));
        }
        let where_clause = if clauses.is_empty() {
            String::new()
        } else {
            format!("WHERE {}", clauses.join(" AND "))
        };
        let list_sql = format!(
            concat!(
                "SELECT ",
                job_columns!(),
                " FROM jobs {} ORDER BY created_ms DESC, seq DESC LIMIT ? OFFSET ?"
            ),
            where_clause
        );
        let count_sql = format!("SELECT COUNT(*) AS n FROM jobs {where_clause}");
        // Safe: the SQL is built from constant fragments and `?` placeholders only; every
        // user-supplied value is bound.
        let mut list = sqlx::query(sqlx::AssertSqlSafe(list_sql));
        let mut count = sqlx::query(sqlx::AssertSqlSafe(count_sql));
        for s in &filter.statuses {
            list = list.bind(s.as_str());
            count = count.bind(s.as_str());
        }
        for p in &filter.process_ids {
            list = list.bind(p.as_str());
            count = count.bind(p.as_str());
        }
        let rows = list
            .bind(i64::from(filter.limit))
            .bind(filter.offset as i64)
            .fetch_all(&self.pool)
            .await?;
        let matched: i64 = count.fetch_one(&self.pool).await?.try_get("n")?;
        let jobs = rows.iter().map(job_from_row).collect::<Result<_, _>>()?;
        Ok((jobs, matched.max(0) as u64))
    }

    /// Jobs waiting to run.
    pub async fn queued_count(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query("SELECT COUNT(*) AS n FROM jobs WHERE status = 'accepted'")
            .fetch_one(&self.pool)
            .await?
            .try_get("n")?;
        Ok(n.max(0) as u64)
    }

    /// Atomically claims the oldest `accepted` job for `worker`, with a lease of `lease`.
    pub async fn claim(
        &self,
        worker: &str,
        lease: Duration,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let row = sqlx::query(
            "UPDATE jobs SET status = 'running', lease_owner = ?, lease_expires_ms = ?,
                 attempts = attempts + 1, started_ms = ?, updated_ms = ?, progress = 0,
                 message = 'running'
             WHERE id = (SELECT id FROM jobs WHERE status = 'accepted'
                         ORDER BY created_ms, seq LIMIT 1)
             RETURNING id, process_id, inputs, attempts",
        )
        .bind(worker)
        .bind(now + lease.as_millis() as i64)
        .bind(now)
        .bind(now)
        .fetch_optional(&mut *tx)
        .await?;
        tx.commit().await?;
        row.map(|r| {
            Ok(ClaimedJob {
                id: r.try_get("id")?,
                process_id: r.try_get("process_id")?,
                inputs: r.try_get("inputs")?,
                attempts: r.try_get("attempts")?,
            })
        })
        .transpose()
    }

    /// Extends the lease and records progress. `false` when the job is no longer this worker's
    /// running job (dismissed, or re-queued after the lease lapsed).
    pub async fn heartbeat(
        &self,
        id: &str,
        worker: &str,
        lease: Duration,
        progress: u8,
        message: &str,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET lease_expires_ms = ?, progress = ?, message = ?, updated_ms = ?
             WHERE id = ? AND status = 'running' AND lease_owner = ?",
        )
        .bind(now + lease.as_millis() as i64)
        .bind(i64::from(progress.min(100)))
        .bind(message)
        .bind(now)
        .bind(id)
        .bind(worker)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Stores the results document and marks the job `successful`, in one transaction; nothing
    /// is stored when the job is no longer this worker's (dismissed meanwhile).
    pub async fn complete(
        &self,
        id: &str,
        worker: &str,
        document: &str,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let updated = sqlx::query(
            "UPDATE jobs SET status = 'successful', progress = 100, message = 'done',
                 finished_ms = ?, updated_ms = ?, lease_owner = NULL, lease_expires_ms = NULL
             WHERE id = ? AND status = 'running' AND lease_owner = ?",
        )
        .bind(now)
        .bind(now)
        .bind(id)
        .bind(worker)
        .execute(&mut *tx)
        .await?;
        if updated.rows_affected() != 1 {
            tx.rollback().await?;
            return Ok(false);
        }
        sqlx::query(
            "INSERT OR REPLACE INTO results (job_id, document, created_ms) VALUES (?, ?, ?)",
        )
        .bind(id)
        .bind(document)
        .bind(now)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(true)
    }

    /// Marks the job `failed` with its problem document.
    pub async fn fail(
        &self,
        id: &str,
        worker: &str,
        message: &str,
        problem: &str,
    ) -> Result<bool, StoreError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'failed', message = ?, error = ?, finished_ms = ?,
                 updated_ms = ?, lease_owner = NULL, lease_expires_ms = NULL
             WHERE id = ? AND status = 'running' AND lease_owner = ?",
        )
        .bind(message)
        .bind(problem)
        .bind(now)
        .bind(now)
        .bind(id)
        .bind(worker)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Puts a claimed job back in the queue (graceful shutdown).
    pub async fn release(&self, id: &str, worker: &str, message: &str) -> Result<bool, StoreError> {
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0, message = ?, updated_ms = ?,
                 lease_owner = NULL, lease_expires_ms = NULL
             WHERE id = ? AND status = 'running' AND lease_owner = ?",
        )
        .bind(message)
        .bind(now_ms())
        .bind(id)
        .bind(worker)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    /// Dismisses a job: a queued or running one stops, a finished one loses its results.
    /// `None` when there is no such job.
    pub async fn dismiss(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        sqlx::query(
            "UPDATE jobs SET status = 'dismissed', message = 'dismissed', updated_ms = ?,
                 finished_ms = COALESCE(finished_ms, ?), lease_owner = NULL,
                 lease_expires_ms = NULL
             WHERE id = ? AND status != 'dismissed'",
        )
        .bind(now)
        .bind(now)
        .bind(id)
        .execute(&mut *tx)
        .await?;
        sqlx::query("DELETE FROM results WHERE job_id = ?")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        let row = sqlx::query(SELECT_JOB_BY_ID)
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        tx.commit().await?;
        row.as_ref().map(job_from_row).transpose()
    }

    /// The results document of a successful job.
    pub async fn results(&self, id: &str) -> Result<Option<String>, StoreError> {
        let row = sqlx::query("SELECT document FROM results WHERE job_id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.map(|r| r.try_get("document").map_err(StoreError::from))
            .transpose()
    }

    /// Start-up recovery: every `running` job belonged to a process that is gone; re-queue it.
    pub async fn requeue_all_running(&self) -> Result<u64, StoreError> {
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: the server restarted while it ran', updated_ms = ?,
                 lease_owner = NULL, lease_expires_ms = NULL
             WHERE status = 'running'",
        )
        .bind(now_ms())
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Re-queues running jobs whose lease lapsed (their worker died or hung).
    pub async fn requeue_expired(&self) -> Result<u64, StoreError> {
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: its lease lapsed', updated_ms = ?,
                 lease_owner = NULL, lease_expires_ms = NULL
             WHERE status = 'running' AND lease_expires_ms < ?",
        )
        .bind(now)
        .bind(now)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    /// Closes the pool (checkpointing the WAL).
    pub async fn close(&self) {
        self.pool.close().await;
    }
}
