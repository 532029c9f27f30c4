//! The PostgreSQL backend, for many API and worker nodes on one database. Claims take the oldest
//! queued row with `FOR UPDATE SKIP LOCKED` (claimers never wait on each other), every time is
//! `stochtower_now_ms()` (the database's clock, so lease arithmetic does not depend on any
//! node's), and a trigger announces each change of a job on the `stochtower_jobs` channel.
//!
//! A pool acquire waits at most [`ACQUIRE_TIMEOUT`]: while the database is down, requests fail
//! fast with a store error (the API's 503) instead of hanging.

use std::str::FromStr;
use std::time::Duration;

use sqlx::postgres::{PgConnectOptions, PgListener, PgPool, PgPoolOptions, PgRow};
use sqlx::Row;

use super::common::{
    list_where, parse_status, Admission, Inserted, KeyRecord, ListFilter, StoreError,
};
use crate::jobs::record::{ClaimedJob, JobRecord, JobStatus};

/// Longest wait for a pooled connection.
pub const ACQUIRE_TIMEOUT: Duration = Duration::from_secs(5);

/// The channel the trigger of `migrations/postgres` notifies.
pub const CHANNEL: &str = "stochtower_jobs";

/// The PostgreSQL job store.
#[derive(Debug, Clone)]
pub struct PgStore {
    pool: PgPool,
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

fn key_from_row(row: &PgRow) -> Result<KeyRecord, StoreError> {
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

fn job_from_row(row: &PgRow) -> Result<JobRecord, StoreError> {
    let status: String = row.try_get("status")?;
    Ok(JobRecord {
        id: row.try_get("id")?,
        process_id: row.try_get("process_id")?,
        inputs: row.try_get("inputs")?,
        status: parse_status(&status)?,
        progress: row.try_get::<i32, _>("progress")?.clamp(0, 100) as u8,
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

/// One announced change of a job.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct Change {
    pub id: String,
    pub status: JobStatus,
    pub progress: u8,
    pub message: String,
}

/// The `LISTEN` side of the trigger's notifications, on its own connection.
pub struct ChangeFeed {
    listener: PgListener,
}

impl ChangeFeed {
    /// The next change; `Ok(None)` when the connection was lost (and is re-established on the
    /// next call): changes made meanwhile were not seen, so followers should re-read.
    pub async fn next(&mut self) -> Result<Option<Change>, StoreError> {
        loop {
            match self.listener.try_recv().await? {
                None => return Ok(None),
                Some(n) => match serde_json::from_str::<Change>(n.payload()) {
                    Ok(change) => return Ok(Some(change)),
                    Err(e) => {
                        tracing::warn!(error = %e, payload = n.payload(), "unreadable job notification")
                    }
                },
            }
        }
    }
}

impl PgStore {
    /// Connects and applies `migrations/postgres` (under the migrator's advisory lock, so nodes
    /// starting together migrate once).
    pub async fn open(url: &str, max_connections: u32) -> Result<Self, StoreError> {
        let options = PgConnectOptions::from_str(url)?.application_name("stochtower");
        // No ping before each acquire (a round trip per query): a dead connection fails its
        // query, which is a store error (503) like any other, and the pool replaces it.
        let pool = PgPoolOptions::new()
            .max_connections(max_connections.max(2))
            .acquire_timeout(ACQUIRE_TIMEOUT)
            .test_before_acquire(false)
            .connect_with(options)
            .await?;
        sqlx::migrate!("./migrations/postgres").run(&pool).await?;
        Ok(Self { pool })
    }

    /// Follows the trigger's notifications.
    pub async fn changes(&self) -> Result<ChangeFeed, StoreError> {
        let mut listener = PgListener::connect_with(&self.pool).await?;
        listener.listen(CHANNEL).await?;
        Ok(ChangeFeed { listener })
    }

    /// Stores a new `accepted` job if it fits `admission`. With a tenant quota the insert runs
    /// under a transaction-scoped advisory lock on the tenant, so two nodes admitting the same
    /// tenant's jobs at once count each other's (READ COMMITTED sees what the lock's previous
    /// holder committed).
    pub async fn insert_within(
        &self,
        id: &str,
        process_id: &str,
        inputs: &str,
        admission: &Admission<'_>,
    ) -> Result<Inserted, StoreError> {
        let cap = |v: u64| v.min(i64::MAX as u64) as i64;
        let quotas = admission.active_quota != u64::MAX || admission.result_bytes_quota != u64::MAX;
        let mut tx = self.pool.begin().await?;
        if quotas {
            sqlx::query(
                "SELECT pg_advisory_xact_lock(hashtextextended('stochtower-tenant:' || $1, 0))",
            )
            .bind(admission.tenant)
            .execute(&mut *tx)
            .await?;
        }
        let row = sqlx::query(concat!(
            "INSERT INTO jobs (id, process_id, inputs, status, progress, message, tenant)
             SELECT $1, $2, $3, 'accepted', 0, 'queued', $4
             WHERE (SELECT COUNT(*) FROM jobs WHERE status = 'accepted') < $5
               AND ($6 >= 9223372036854775807
                    OR (SELECT COUNT(*) FROM jobs WHERE tenant = $4 AND status IN ('accepted', 'running')) < $6)
               AND ($7 >= 9223372036854775807
                    OR (SELECT COALESCE(SUM(result_bytes), 0) FROM jobs WHERE tenant = $4) < $7)
             RETURNING ",
            job_columns!()
        ))
        .bind(id)
        .bind(process_id)
        .bind(inputs)
        .bind(admission.tenant)
        .bind(cap(admission.queue_cap))
        .bind(cap(admission.active_quota))
        .bind(cap(admission.result_bytes_quota))
        .fetch_optional(&mut *tx)
        .await?;
        let refusal = match row {
            Some(row) => {
                tx.commit().await?;
                return Ok(Inserted::Stored(Box::new(job_from_row(&row)?)));
            }
            None => {
                sqlx::query(
                    "SELECT (SELECT COUNT(*) FROM jobs WHERE tenant = $1 AND status IN ('accepted', 'running')) AS active,
                            (SELECT COALESCE(SUM(result_bytes), 0)::bigint FROM jobs WHERE tenant = $1) AS bytes",
                )
                .bind(admission.tenant)
                .fetch_one(&mut *tx)
                .await?
            }
        };
        tx.commit().await?;
        let active = refusal.try_get::<i64, _>("active")?.max(0) as u64;
        let bytes = refusal.try_get::<i64, _>("bytes")?.max(0) as u64;
        Ok(admission.refusal(active, bytes))
    }

    pub async fn create_key(&self, key: &KeyRecord) -> Result<(), StoreError> {
        sqlx::query(
            "INSERT INTO api_keys (prefix, hash, tenant, role, name, created_ms, expires_ms)
             VALUES ($1, $2, $3, $4, $5, $6, $7)",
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
            " FROM api_keys WHERE prefix = $1"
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
        let done = sqlx::query(
            "UPDATE api_keys SET revoked_ms = stochtower_now_ms() WHERE prefix = $1 AND revoked_ms IS NULL",
        )
        .bind(prefix)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    pub async fn touch_keys(&self, used: &[(String, i64)]) -> Result<(), StoreError> {
        let (prefixes, times): (Vec<String>, Vec<i64>) = used.iter().cloned().unzip();
        sqlx::query(
            "UPDATE api_keys k SET last_used_ms = GREATEST(COALESCE(k.last_used_ms, 0), u.ms)
             FROM UNNEST($1::text[], $2::bigint[]) AS u(prefix, ms) WHERE k.prefix = u.prefix",
        )
        .bind(&prefixes)
        .bind(&times)
        .execute(&self.pool)
        .await?;
        Ok(())
    }

    pub async fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let row = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE id = $1"
        ))
        .bind(id)
        .fetch_optional(&self.pool)
        .await?;
        row.as_ref().map(job_from_row).transpose()
    }

    pub async fn list(&self, filter: &ListFilter) -> Result<(Vec<JobRecord>, u64), StoreError> {
        let where_clause = list_where(filter, |i| format!("${i}"));
        let n =
            filter.statuses.len() + filter.process_ids.len() + usize::from(filter.tenant.is_some());
        let list_sql = format!(
            concat!(
                "SELECT ",
                job_columns!(),
                " FROM jobs {} ORDER BY created_ms DESC, seq DESC LIMIT ${} OFFSET ${}"
            ),
            where_clause,
            n + 1,
            n + 2
        );
        let count_sql = format!("SELECT COUNT(*) AS n FROM jobs {where_clause}");
        // Safe: the SQL is built from constant fragments and numbered placeholders only; every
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
        if let Some(t) = &filter.tenant {
            list = list.bind(t.as_str());
            count = count.bind(t.as_str());
        }
        let rows = list
            .bind(i64::from(filter.limit))
            .bind(filter.offset.min(i64::MAX as u64) as i64)
            .fetch_all(&self.pool)
            .await?;
        let matched: i64 = count.fetch_one(&self.pool).await?.try_get("n")?;
        let jobs = rows.iter().map(job_from_row).collect::<Result<_, _>>()?;
        Ok((jobs, matched.max(0) as u64))
    }

    pub async fn queued_count(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query("SELECT COUNT(*) AS n FROM jobs WHERE status = 'accepted'")
            .fetch_one(&self.pool)
            .await?
            .try_get("n")?;
        Ok(n.max(0) as u64)
    }

    pub async fn claim(
        &self,
        worker: &str,
        node: &str,
        lease: Duration,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        let row = sqlx::query(
            "UPDATE jobs SET status = 'running', lease_owner = $1, node = $2,
                 lease_expires_ms = stochtower_now_ms() + $3, attempts = attempts + 1,
                 started_ms = stochtower_now_ms(), updated_ms = stochtower_now_ms(),
                 progress = 0, message = 'running'
             WHERE id = (SELECT id FROM jobs WHERE status = 'accepted'
                         ORDER BY created_ms, seq LIMIT 1 FOR UPDATE SKIP LOCKED)
             RETURNING id, process_id, inputs, attempts",
        )
        .bind(worker)
        .bind(node)
        .bind(lease.as_millis() as i64)
        .fetch_optional(&self.pool)
        .await?;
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
        let done = sqlx::query(
            "UPDATE jobs SET status = 'running', lease_expires_ms = stochtower_now_ms() + $1,
                 progress = $2, message = $3, updated_ms = stochtower_now_ms()
             WHERE id = $4 AND status IN ('running', 'accepted') AND lease_owner = $5",
        )
        .bind(lease.as_millis() as i64)
        .bind(i32::from(progress.min(100)))
        .bind(message)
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
        let mut tx = self.pool.begin().await?;
        let updated = sqlx::query(
            "UPDATE jobs SET status = 'successful', progress = 100, message = 'done',
                 finished_ms = stochtower_now_ms(), updated_ms = stochtower_now_ms(),
                 lease_expires_ms = NULL, result_bytes = $1
             WHERE id = $2 AND status IN ('running', 'accepted') AND lease_owner = $3",
        )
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
            "INSERT INTO results (job_id, document, created_ms) VALUES ($1, $2, stochtower_now_ms())
             ON CONFLICT (job_id) DO UPDATE SET document = EXCLUDED.document,
                 created_ms = EXCLUDED.created_ms",
        )
        .bind(id)
        .bind(document)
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
        let done = sqlx::query(
            "UPDATE jobs SET status = 'failed', message = $1, error = $2,
                 finished_ms = stochtower_now_ms(), updated_ms = stochtower_now_ms(),
                 lease_expires_ms = NULL
             WHERE id = $3 AND status IN ('running', 'accepted') AND lease_owner = $4",
        )
        .bind(message)
        .bind(problem)
        .bind(id)
        .bind(worker)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    pub async fn release(&self, id: &str, worker: &str, message: &str) -> Result<bool, StoreError> {
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0, message = $1,
                 updated_ms = stochtower_now_ms(), lease_owner = NULL, lease_expires_ms = NULL
             WHERE id = $2 AND status = 'running' AND lease_owner = $3",
        )
        .bind(message)
        .bind(id)
        .bind(worker)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected() == 1)
    }

    pub async fn dismiss(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let mut tx = self.pool.begin().await?;
        sqlx::query(
            "UPDATE jobs SET status = 'dismissed', message = 'dismissed',
                 updated_ms = stochtower_now_ms(),
                 finished_ms = COALESCE(finished_ms, stochtower_now_ms()), lease_owner = NULL,
                 lease_expires_ms = NULL, result_bytes = NULL
             WHERE id = $1 AND status != 'dismissed'",
        )
        .bind(id)
        .execute(&mut *tx)
        .await?;
        sqlx::query("DELETE FROM results WHERE job_id = $1")
            .bind(id)
            .execute(&mut *tx)
            .await?;
        let row = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE id = $1"
        ))
        .bind(id)
        .fetch_optional(&mut *tx)
        .await?;
        tx.commit().await?;
        row.as_ref().map(job_from_row).transpose()
    }

    pub async fn results(&self, id: &str) -> Result<Option<String>, StoreError> {
        let row = sqlx::query("SELECT document FROM results WHERE job_id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.map(|r| r.try_get("document").map_err(StoreError::from))
            .transpose()
    }

    pub async fn requeue_on_start(&self, node: &str) -> Result<u64, StoreError> {
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: the node running it restarted',
                 updated_ms = stochtower_now_ms(), lease_expires_ms = NULL
             WHERE status = 'running' AND (node = $1 OR lease_expires_ms < stochtower_now_ms())",
        )
        .bind(node)
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn requeue_expired(&self) -> Result<u64, StoreError> {
        let done = sqlx::query(
            "UPDATE jobs SET status = 'accepted', progress = 0,
                 message = 're-queued: its lease lapsed', updated_ms = stochtower_now_ms(),
                 lease_expires_ms = NULL
             WHERE status = 'running' AND lease_expires_ms < stochtower_now_ms()",
        )
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn purge_finished(&self, age: Duration, batch: u32) -> Result<u64, StoreError> {
        let done = sqlx::query(
            "DELETE FROM jobs WHERE id IN (
                 SELECT id FROM jobs
                 WHERE status IN ('successful', 'failed', 'dismissed')
                   AND finished_ms < stochtower_now_ms() - $1
                 LIMIT $2)",
        )
        .bind(age.as_millis().min(i64::MAX as u128) as i64)
        .bind(i64::from(batch))
        .execute(&self.pool)
        .await?;
        Ok(done.rows_affected())
    }

    pub async fn result_bytes(&self) -> Result<u64, StoreError> {
        let n: i64 = sqlx::query(
            "SELECT COALESCE(SUM(octet_length(document)), 0)::bigint AS n FROM results",
        )
        .fetch_one(&self.pool)
        .await?
        .try_get("n")?;
        Ok(n.max(0) as u64)
    }

    pub async fn close(&self) {
        self.pool.close().await;
    }
}
