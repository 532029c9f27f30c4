//! The SQLite backend: one file, WAL, `synchronous=NORMAL`, a busy timeout, foreign keys and
//! incremental auto-vacuum (new files) on every pooled connection. Writes are single statements
//! or short `BEGIN IMMEDIATE` transactions; none is held across a solve. Times are this
//! machine's clock: every process on one file shares it.

use std::str::FromStr;
use std::time::Duration;

use sqlx::sqlite::{
    SqliteAutoVacuum, SqliteConnectOptions, SqliteJournalMode, SqlitePool, SqlitePoolOptions,
    SqliteRow, SqliteSynchronous,
};
use sqlx::Row;

use super::common::{
    list_where, parse_status, Admission, Inserted, KeyRecord, ListFilter, StoreError,
};
use crate::jobs::record::{now_ms, ClaimedJob, JobRecord, JobStatus};

/// The SQLite job store.
#[derive(Debug, Clone)]
pub struct SqliteStore {
    pool: SqlitePool,
    /// Every write of this process takes its turn here, first come first served, before it
    /// asks SQLite for the file's one write lock. Without it, writers on several pooled
    /// connections meet in SQLite's busy handler, which sleeps 1, 2, 5, … up to 100 ms between
    /// tries: a submission arriving while workers claim and complete jobs waited there (p99
    /// 445 ms under wrk). Other processes on the same file still meet in the busy handler.
    writer: std::sync::Arc<tokio::sync::Mutex<()>>,
}

macro_rules! job_columns {
    () => {
        "id, process_id, inputs, status, progress, message, created_ms, started_ms, \
         finished_ms, updated_ms, attempts, error, node, result_bytes, tenant"
    };
}
macro_rules! key_columns {
    () => {
        "prefix, hash, tenant, role, name, created_ms, expires_ms, revoked_ms, last_used_ms"
    };
}

fn key_from_row(row: &SqliteRow) -> Result<KeyRecord, StoreError> {
    Ok(KeyRecord {
        prefix: row.try_get("prefix")?,
        hash: row.try_get("hash")?,
        tenant: row.try_get("tenant")?,
        role: row.try_get("role")?,
        name: row.try_get("name")?,
        created_ms: row.try_get("created_ms")?,
        expires_ms: row.try_get("expires_ms")?,
        revoked_ms: row.try_get("revoked_ms")?,
        last_used_ms: row.try_get("last_used_ms")?,
    })
}

const SELECT_JOB_BY_ID: &str = concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = ?");

fn job_from_row(row: &SqliteRow) -> Result<JobRecord, StoreError> {
    let status: String = row.try_get("status")?;
    Ok(JobRecord {
        id: row.try_get("id")?,
        process_id: row.try_get("process_id")?,
        inputs: row.try_get("inputs")?,
        status: parse_status(&status)?,
        progress: row.try_get::<i64, _>("progress")?.clamp(0, 100) as u8,
        message: row.try_get("message")?,
        created_ms: row.try_get("created_ms")?,
        started_ms: row.try_get("started_ms")?,
        finished_ms: row.try_get("finished_ms")?,
        updated_ms: row.try_get("updated_ms")?,
        attempts: row.try_get("attempts")?,
        error: row.try_get("error")?,
        node: row.try_get("node")?,
        result_bytes: row.try_get("result_bytes")?,
        tenant: row.try_get("tenant")?,
    })
}

/// One listed job as [`SqliteStore::list`] packs it: the columns of [`job_from_row`] but the
/// inputs, in that order.
type ListedJob = (
    String,
    String,
    String,
    i64,
    Option<String>,
    i64,
    Option<i64>,
    Option<i64>,
    i64,
    i64,
    Option<String>,
    Option<String>,
    Option<i64>,
    String,
);

/// The jobs of a listing's JSON page, checked as [`job_from_row`] checks a row.
fn listed_jobs(page: &str) -> Result<Vec<JobRecord>, StoreError> {
    let rows: Vec<ListedJob> = serde_json::from_str(page)
        .map_err(|e| StoreError::Corrupt(format!("a listing's page: {e}")))?;
    rows.into_iter()
        .map(
            |(
                id,
                process_id,
                status,
                progress,
                message,
                created_ms,
                started_ms,
                finished_ms,
                updated_ms,
                attempts,
                error,
                node,
                result_bytes,
                tenant,
            )| {
                Ok(JobRecord {
                    id,
                    process_id,
                    inputs: String::new(),
                    status: parse_status(&status)?,
                    progress: progress.clamp(0, 100) as u8,
                    message,
                    created_ms,
                    started_ms,
                    finished_ms,
                    updated_ms,
                    attempts,
                    error,
                    node,
                    result_bytes,
                    tenant,
                })
            },
        )
        .collect()
}

impl SqliteStore {
    /// Opens (creating if missing) the database at `path` and applies the embedded migrations.
    pub async fn open(path: &str, max_connections: u32) -> Result<Self, StoreError> {
        let options = SqliteConnectOptions::from_str(&format!("sqlite://{path}"))?
            .create_if_missing(true)
            .journal_mode(SqliteJournalMode::Wal)
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(Duration::from_secs(10))
            .foreign_keys(true)
            // Takes effect on a new file only (an existing one keeps its mode).
            .auto_vacuum(SqliteAutoVacuum::Incremental);
        let pool = SqlitePoolOptions::new()
            .max_connections(max_connections.max(2))
            .acquire_timeout(Duration::from_secs(15))
            .connect_with(options)
            .await?;
        sqlx::migrate!("./migrations/sqlite").run(&pool).await?;
        Ok(Self {
            pool,
            writer: Default::default(),
        })
    }

    /// Stores a new `accepted` job if it fits `admission`, in one statement (SQLite has one
    /// writer: the counts and the insert are one atomic step across every process on the file).
    pub async fn insert_within(
        &self,
        id: &str,
        process_id: &str,
        inputs: &str,
        admission: &Admission<'_>,
    ) -> Result<Inserted, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let cap = |v: u64| v.min(i64::MAX as u64) as i64;
        let done = sqlx::query(
            "INSERT INTO jobs (id, process_id, inputs, status, progress, message, created_ms, updated_ms, seq, tenant)
             SELECT ?, ?, ?, 'accepted', 0, 'queued', ?, ?,
                    (SELECT COALESCE(MAX(seq), 0) + 1 FROM jobs), ?
             WHERE (SELECT COALESCE(SUM(n), 0) FROM job_counts WHERE status = 'accepted') < ?
               AND (? >= 9223372036854775807
                    OR (SELECT COALESCE(SUM(n), 0) FROM job_counts
                        WHERE tenant = ? AND status IN ('accepted', 'running')) < ?)
               AND (? >= 9223372036854775807
                    OR (SELECT COALESCE(SUM(result_bytes), 0) FROM jobs WHERE tenant = ?) < ?)",
        )
        .bind(id)
        .bind(process_id)
        .bind(inputs)
        .bind(now)
        .bind(now)
        .bind(admission.tenant)
        .bind(cap(admission.queue_cap))
        .bind(cap(admission.active_quota))
        .bind(admission.tenant)
        .bind(cap(admission.active_quota))
        .bind(cap(admission.result_bytes_quota))
        .bind(admission.tenant)
        .bind(cap(admission.result_bytes_quota))
        .execute(&self.pool)
        .await?;
        if done.rows_affected() == 0 {
            return self.refusal(admission).await;
        }
        Ok(Inserted::Stored(Box::new(JobRecord {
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
            node: None,
            result_bytes: None,
            tenant: admission.tenant.into(),
        })))
    }

    /// Which limit refused a submission (read after the refusal: for its message).
    async fn refusal(&self, admission: &Admission<'_>) -> Result<Inserted, StoreError> {
        let row = sqlx::query(
            "SELECT (SELECT COALESCE(SUM(n), 0) FROM job_counts WHERE tenant = ? AND status IN ('accepted', 'running')) AS active,
                    (SELECT COALESCE(SUM(result_bytes), 0) FROM jobs WHERE tenant = ?) AS bytes",
        )
        .bind(admission.tenant)
        .bind(admission.tenant)
        .fetch_one(&self.pool)
        .await?;
        let active = row.try_get::<i64, _>("active")?.max(0) as u64;
        let bytes = row.try_get::<i64, _>("bytes")?.max(0) as u64;
        Ok(admission.refusal(active, bytes))
    }

    pub async fn create_key(&self, key: &KeyRecord) -> Result<(), StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        sqlx::query(
            "INSERT INTO api_keys (prefix, hash, tenant, role, name, created_ms, expires_ms)
             VALUES (?, ?, ?, ?, ?, ?, ?)",
        )
        .bind(&key.prefix)
        .bind(&key.hash)
        .bind(&key.tenant)
        .bind(&key.role)
        .bind(&key.name)
        .bind(key.created_ms)
        .bind(key.expires_ms)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    pub async fn find_key(&self, prefix: &str) -> Result<Option<KeyRecord>, StoreError> {
        let row = sqlx::query(concat!(
            "SELECT ",
            key_columns!(),
            " FROM api_keys WHERE prefix = ?"
        ))
        .bind(prefix)
        .fetch_optional(&self.pool)
        .await?;
        row.as_ref().map(key_from_row).transpose()
    }

    pub async fn list_keys(&self) -> Result<Vec<KeyRecord>, StoreError> {
        let rows = sqlx::query(concat!(
            "SELECT ",
            key_columns!(),
            " FROM api_keys ORDER BY tenant, created_ms"
        ))
        .fetch_all(&self.pool)
        .await?;
        rows.iter().map(key_from_row).collect()
    }

    pub async fn revoke_key(&self, prefix: &str) -> Result<bool, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let done = sqlx::query(
            "UPDATE api_keys SET revoked_ms = ? WHERE prefix = ? AND revoked_ms IS NULL",
        )
        .bind(now_ms())
        .bind(prefix)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    pub async fn touch_keys(&self, used: &[(String, i64)]) -> Result<(), StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        for (prefix, ms) in used {
            sqlx::query(
                "UPDATE api_keys SET last_used_ms = MAX(COALESCE(last_used_ms, 0), ?) WHERE prefix = ?",
            )
            .bind(ms)
            .bind(prefix)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        Ok(())
    }

    /// One job.
    pub async fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let row = sqlx::query(SELECT_JOB_BY_ID)
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.as_ref().map(job_from_row).transpose()
    }

    /// Jobs newest first, filtered and paged, with the number matched before paging; without
    /// their inputs (`inputs` empty: a listing shows none). One statement and one row: SQLite
    /// counts the matches and packs the page into a JSON array itself, so the page crosses
    /// from the connection's thread in one piece instead of a row at a time (measured: the
    /// per-row hand-offs and copies were most of a listing's cost). Without a process filter
    /// the number matched is read from the per-tenant and status counts (`job_counts`).
    pub async fn list(&self, filter: &ListFilter) -> Result<(Vec<JobRecord>, u64), StoreError> {
        let where_clause = list_where(filter, |_| "?".into());
        let counted = if filter.process_ids.is_empty() {
            format!("SELECT COALESCE(SUM(n), 0) FROM job_counts {where_clause}")
        } else {
            format!("SELECT COUNT(*) FROM jobs {where_clause}")
        };
        let sql = format!(
            "SELECT ({counted}) AS n, \
             (SELECT json_group_array(json_array(id, process_id, status, progress, message, \
             created_ms, started_ms, finished_ms, updated_ms, attempts, error, node, \
             result_bytes, tenant) ORDER BY created_ms DESC, seq DESC) \
             FROM (SELECT * FROM jobs {w} ORDER BY created_ms DESC, seq DESC LIMIT ? OFFSET ?)) \
             AS page",
            w = where_clause
        );
        // Safe: the SQL is built from constant fragments and `?` placeholders only; every
        // user-supplied value is bound (the filter's values twice: the count's, the page's).
        let mut query = sqlx::query(sqlx::AssertSqlSafe(sql));
        for _ in 0..2 {
            for s in &filter.statuses {
                query = query.bind(s.as_str());
            }
            for p in &filter.process_ids {
                query = query.bind(p.as_str());
            }
            if let Some(t) = &filter.tenant {
                query = query.bind(t.as_str());
            }
        }
        let row = query
            .bind(i64::from(filter.limit))
            .bind(filter.offset as i64)
            .fetch_one(&self.pool)
            .await?;
        let matched: i64 = row.try_get("n")?;
        let page: String = row.try_get("page")?;
        let jobs = listed_jobs(&page)?;
        Ok((jobs, matched.max(0) as u64))
    }

    /// Jobs waiting to run.
    pub async fn queued_count(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query(
            "SELECT COALESCE(SUM(n), 0) AS n FROM job_counts WHERE status = 'accepted'",
        )
        .fetch_one(&self.pool)
        .await?
        .try_get("n")?;
        Ok(n.max(0) as u64)
    }

    /// Atomically claims the oldest `accepted` job for `worker`, with a lease of `lease`.
    pub async fn claim(
        &self,
        worker: &str,
        node: &str,
        lease: Duration,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let row = sqlx::query(
            "UPDATE jobs SET status = 'running', lease_owner = ?, node = ?, lease_expires_ms = ?,
                 attempts = attempts + 1, started_ms = ?, updated_ms = ?, progress = 0,
                 message = 'running'
             WHERE id = (SELECT id FROM jobs WHERE status = 'accepted'
                         ORDER BY created_ms, seq LIMIT 1)
             RETURNING id, process_id, inputs, attempts",
        )
        .bind(worker)
        .bind(node)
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

    pub async fn heartbeat(
        &self,
        id: &str,
        worker: &str,
        lease: Duration,
        progress: u8,
        message: &str,
    ) -> Result<bool, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'running', lease_expires_ms = ?, progress = ?, message = ?,
                 updated_ms = ?
             WHERE id = ? AND status IN ('running', 'accepted') AND lease_owner = ?",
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

    pub async fn complete(
        &self,
        id: &str,
        worker: &str,
        document: &str,
    ) -> Result<bool, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        let updated = sqlx::query(
            "UPDATE jobs SET status = 'successful', progress = 100, message = 'done',
                 finished_ms = ?, updated_ms = ?, lease_expires_ms = NULL, result_bytes = ?
             WHERE id = ? AND status IN ('running', 'accepted') AND lease_owner = ?",
        )
        .bind(now)
        .bind(now)
        .bind(document.len() as i64)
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

    pub async fn fail(
        &self,
        id: &str,
        worker: &str,
        message: &str,
        problem: &str,
    ) -> Result<bool, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'failed', message = ?, error = ?, finished_ms = ?,
                 updated_ms = ?, lease_expires_ms = NULL
             WHERE id = ? AND status IN ('running', 'accepted') AND lease_owner = ?",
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

    pub async fn release(&self, id: &str, worker: &str, message: &str) -> Result<bool, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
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

    pub async fn dismiss(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let mut tx = self.pool.begin_with("BEGIN IMMEDIATE").await?;
        sqlx::query(
            "UPDATE jobs SET status = 'dismissed', message = 'dismissed', updated_ms = ?,
                 finished_ms = COALESCE(finished_ms, ?), lease_owner = NULL,
                 lease_expires_ms = NULL, result_bytes = NULL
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

    pub async fn results(&self, id: &str) -> Result<Option<String>, StoreError> {
        let row = sqlx::query("SELECT document FROM results WHERE job_id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.map(|r| r.try_get("document").map_err(StoreError::from))
            .transpose()
    }

    pub async fn requeue_on_start(&self, node: &str) -> Result<u64, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: the node running it restarted', updated_ms = ?,
                 lease_expires_ms = NULL
             WHERE status = 'running' AND (node = ? OR lease_expires_ms < ?)",
        )
        .bind(now)
        .bind(node)
        .bind(now)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn requeue_expired(&self) -> Result<u64, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let now = now_ms();
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: its lease lapsed', updated_ms = ?, lease_expires_ms = NULL
             WHERE status = 'running' AND lease_expires_ms < ?",
        )
        .bind(now)
        .bind(now)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn purge_finished(&self, age: Duration, batch: u32) -> Result<u64, StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        let cutoff = now_ms() - age.as_millis() as i64;
        let done = sqlx::query(
            "DELETE FROM jobs WHERE id IN (
                 SELECT id FROM jobs
                 WHERE status IN ('successful', 'failed', 'dismissed') AND finished_ms < ?
                 LIMIT ?)",
        )
        .bind(cutoff)
        .bind(i64::from(batch))
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn result_bytes(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query(
            "SELECT COALESCE(SUM(LENGTH(CAST(document AS BLOB))), 0) AS n FROM results",
        )
        .fetch_one(&self.pool)
        .await?
        .try_get("n")?;
        Ok(n.max(0) as u64)
    }

    /// Hands the file's free pages back to the file system (a no-op on files created before
    /// incremental auto-vacuum was set: their free pages are reused instead).
    pub async fn reclaim_space(&self) -> Result<(), StoreError> {
        // One writer per process: see [`SqliteStore::writer`].
        let _writer = self.writer.lock().await;
        sqlx::query("PRAGMA incremental_vacuum")
            .execute(&self.pool)
            .await?;
        Ok(())
    }

    /// Closes the pool (checkpointing the WAL).
    pub async fn close(&self) {
        self.pool.close().await;
    }
}
