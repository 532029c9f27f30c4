//! The job store: every read and write of jobs and results goes through [`Store`], one interface
//! over two backends chosen by the database URL:
//!
//! - **SQLite** (`sqlite://PATH` or a bare path; the embedded default): one file, right for one
//!   machine; several processes on the same file share its queue through SQLite's locks.
//! - **PostgreSQL** (`postgres://…` or `postgresql://…`): the scale-out backend for many API and
//!   worker nodes: claims with `FOR UPDATE SKIP LOCKED`, every time from the database's clock,
//!   and job changes announced with `NOTIFY` by a trigger (see `migrations/postgres`).
//!
//! Both apply their own embedded migrations at start. The lease protocol is the same on both:
//! a claim names its worker in `lease_owner`, which stays there until another claim replaces it,
//! so a worker whose lease lapsed while the database was out of reach takes its job back at its
//! next heartbeat unless another worker has claimed it meanwhile; only the current owner can
//! complete a job, so none completes twice.

mod common;
mod postgres;
mod sqlite;

use std::time::Duration;

use super::record::{ClaimedJob, JobRecord};

pub use common::{Admission, Inserted, KeyRecord, ListFilter, StoreError};

/// The tenant of jobs submitted without keys (and of jobs from before tenants).
pub const DEFAULT_TENANT: &str = "default";
pub use postgres::{Change, ChangeFeed, PgStore};
pub use sqlite::SqliteStore;

/// Which database a URL names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Backend {
    /// A SQLite file at this path.
    Sqlite(String),
    /// A PostgreSQL connection URL.
    Postgres(String),
}

impl Backend {
    /// `postgres://…`/`postgresql://…` select PostgreSQL; `sqlite://PATH`, `sqlite:PATH` or a
    /// bare path select SQLite.
    pub fn from_url(url: &str) -> Self {
        if url.starts_with("postgres://") || url.starts_with("postgresql://") {
            Self::Postgres(url.to_string())
        } else {
            let path = url
                .strip_prefix("sqlite://")
                .or_else(|| url.strip_prefix("sqlite:"))
                .unwrap_or(url);
            Self::Sqlite(path.to_string())
        }
    }

    /// The URL with any password masked, for logs and `/healthz`.
    pub fn redacted(&self) -> String {
        match self {
            Self::Sqlite(path) => format!("sqlite://{path}"),
            Self::Postgres(url) => redact_password(url),
        }
    }
}

fn redact_password(url: &str) -> String {
    let Some((scheme, rest)) = url.split_once("://") else {
        return url.to_string();
    };
    let authority_end = rest.find('/').unwrap_or(rest.len());
    let (authority, tail) = rest.split_at(authority_end);
    match authority.rsplit_once('@') {
        Some((userinfo, host)) => {
            let user = userinfo.split(':').next().unwrap_or("");
            let masked = if userinfo.contains(':') {
                format!("{user}:***")
            } else {
                user.to_string()
            };
            format!("{scheme}://{masked}@{host}{tail}")
        }
        None => url.to_string(),
    }
}

/// The job store on one of its backends.
#[derive(Debug, Clone)]
pub enum Store {
    Sqlite(SqliteStore),
    Postgres(PgStore),
}

macro_rules! on_backend {
    ($self:ident, $s:ident => $e:expr) => {
        match $self {
            Store::Sqlite($s) => $e,
            Store::Postgres($s) => $e,
        }
    };
}

impl Store {
    /// Opens the database `url` names (creating a SQLite file if missing) and applies that
    /// backend's embedded migrations.
    pub async fn open(url: &str, max_connections: u32) -> Result<Self, StoreError> {
        Ok(match Backend::from_url(url) {
            Backend::Sqlite(path) => Self::Sqlite(SqliteStore::open(&path, max_connections).await?),
            Backend::Postgres(url) => Self::Postgres(PgStore::open(&url, max_connections).await?),
        })
    }

    /// `sqlite` or `postgres`.
    pub fn backend_name(&self) -> &'static str {
        match self {
            Self::Sqlite(_) => "sqlite",
            Self::Postgres(_) => "postgres",
        }
    }

    /// Whether the database itself announces job changes to every node (PostgreSQL's
    /// `NOTIFY`); otherwise each process publishes its own.
    pub fn announces_changes(&self) -> bool {
        matches!(self, Self::Postgres(_))
    }

    /// The database's own announcements of job changes (PostgreSQL), on a connection of their
    /// own; `None` on SQLite.
    pub async fn changes(&self) -> Result<Option<ChangeFeed>, StoreError> {
        match self {
            Self::Sqlite(_) => Ok(None),
            Self::Postgres(s) => s.changes().await.map(Some),
        }
    }

    /// Stores a new `accepted` job of tenant `default`, uncapped.
    pub async fn insert(
        &self,
        id: &str,
        process_id: &str,
        inputs: &str,
    ) -> Result<JobRecord, StoreError> {
        match self
            .insert_within(
                id,
                process_id,
                inputs,
                &Admission::queue_only(DEFAULT_TENANT, u64::MAX),
            )
            .await?
        {
            Inserted::Stored(job) => Ok(*job),
            other => Err(StoreError::Corrupt(format!(
                "an uncapped insert refused: {other:?}"
            ))),
        }
    }

    /// Stores a new `accepted` job unless the queue cap or its tenant's quotas refuse it, in
    /// one atomic step across every node (see each backend).
    pub async fn insert_within(
        &self,
        id: &str,
        process_id: &str,
        inputs: &str,
        admission: &Admission<'_>,
    ) -> Result<Inserted, StoreError> {
        on_backend!(self, s => s.insert_within(id, process_id, inputs, admission).await)
    }

    /// Stores a new API key (its hash and prefix).
    pub async fn create_key(&self, key: &KeyRecord) -> Result<(), StoreError> {
        on_backend!(self, s => s.create_key(key).await)
    }

    /// The key with this public prefix, revoked or not.
    pub async fn find_key(&self, prefix: &str) -> Result<Option<KeyRecord>, StoreError> {
        on_backend!(self, s => s.find_key(prefix).await)
    }

    /// Every key, by tenant.
    pub async fn list_keys(&self) -> Result<Vec<KeyRecord>, StoreError> {
        on_backend!(self, s => s.list_keys().await)
    }

    /// Revokes a key; `false` when there is none with this prefix or it was revoked already.
    pub async fn revoke_key(&self, prefix: &str) -> Result<bool, StoreError> {
        on_backend!(self, s => s.revoke_key(prefix).await)
    }

    /// Records when keys were last used (batched, off the request path).
    pub async fn touch_keys(&self, used: &[(String, i64)]) -> Result<(), StoreError> {
        if used.is_empty() {
            return Ok(());
        }
        on_backend!(self, s => s.touch_keys(used).await)
    }

    /// One job.
    pub async fn get(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        on_backend!(self, s => s.get(id).await)
    }

    /// Jobs newest first, filtered and paged, with the number matched before paging (on SQLite
    /// without their inputs, which a listing does not show).
    pub async fn list(&self, filter: &ListFilter) -> Result<(Vec<JobRecord>, u64), StoreError> {
        on_backend!(self, s => s.list(filter).await)
    }

    /// Jobs waiting to run.
    pub async fn queued_count(&self) -> Result<u64, StoreError> {
        on_backend!(self, s => s.queued_count().await)
    }

    /// Atomically claims the oldest `accepted` job for `worker` of `node`, with a lease of
    /// `lease`.
    pub async fn claim(
        &self,
        worker: &str,
        node: &str,
        lease: Duration,
    ) -> Result<Option<ClaimedJob>, StoreError> {
        on_backend!(self, s => s.claim(worker, node, lease).await)
    }

    /// Extends the lease and records progress; takes the job back when its lease lapsed and
    /// nobody claimed it since. `false` when the job is no longer this worker's (dismissed, or
    /// claimed by another worker).
    pub async fn heartbeat(
        &self,
        id: &str,
        worker: &str,
        lease: Duration,
        progress: u8,
        message: &str,
    ) -> Result<bool, StoreError> {
        on_backend!(self, s => s.heartbeat(id, worker, lease, progress, message).await)
    }

    /// Stores the results document and marks the job `successful`, in one transaction; nothing
    /// is stored when the job is no longer this worker's.
    pub async fn complete(
        &self,
        id: &str,
        worker: &str,
        document: &str,
    ) -> Result<bool, StoreError> {
        on_backend!(self, s => s.complete(id, worker, document).await)
    }

    /// Marks the job `failed` with its problem document.
    pub async fn fail(
        &self,
        id: &str,
        worker: &str,
        message: &str,
        problem: &str,
    ) -> Result<bool, StoreError> {
        on_backend!(self, s => s.fail(id, worker, message, problem).await)
    }

    /// Puts a claimed job back in the queue (graceful shutdown).
    pub async fn release(&self, id: &str, worker: &str, message: &str) -> Result<bool, StoreError> {
        on_backend!(self, s => s.release(id, worker, message).await)
    }

    /// Dismisses a job: a queued or running one stops, a finished one loses its results (their
    /// space is freed). `None` when there is no such job.
    pub async fn dismiss(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        on_backend!(self, s => s.dismiss(id).await)
    }

    /// The results document of a successful job.
    pub async fn results(&self, id: &str) -> Result<Option<String>, StoreError> {
        on_backend!(self, s => s.results(id).await)
    }

    /// Start-up recovery of node `node`: its running jobs belonged to a process that is gone
    /// (the same node restarted), and so do those whose lease lapsed; re-queue them. Jobs of
    /// other live nodes are left alone.
    pub async fn requeue_on_start(&self, node: &str) -> Result<u64, StoreError> {
        on_backend!(self, s => s.requeue_on_start(node).await)
    }

    /// Re-queues running jobs whose lease lapsed (their worker died or hung).
    pub async fn requeue_expired(&self) -> Result<u64, StoreError> {
        on_backend!(self, s => s.requeue_expired().await)
    }

    /// Deletes finished jobs (and their results) that finished more than `age` ago, at most
    /// `batch` of them; returns how many.
    pub async fn purge_finished(&self, age: Duration, batch: u32) -> Result<u64, StoreError> {
        on_backend!(self, s => s.purge_finished(age, batch).await)
    }

    /// Bytes of results documents held.
    pub async fn result_bytes(&self) -> Result<u64, StoreError> {
        on_backend!(self, s => s.result_bytes().await)
    }

    /// Returns freed pages to the file system where the backend needs asking (SQLite's
    /// incremental vacuum; PostgreSQL's autovacuum does it by itself).
    pub async fn reclaim_space(&self) -> Result<(), StoreError> {
        match self {
            Self::Sqlite(s) => s.reclaim_space().await,
            Self::Postgres(_) => Ok(()),
        }
    }

    /// Closes the pool.
    pub async fn close(&self) {
        on_backend!(self, s => s.close().await)
    }
}

#[cfg(test)]
mod tests {
    use super::common::list_where;
    use super::*;
    use crate::jobs::record::JobStatus;

    #[test]
    fn urls_select_the_backend() {
        assert_eq!(
            Backend::from_url("stochtower.db"),
            Backend::Sqlite("stochtower.db".into())
        );
        assert_eq!(
            Backend::from_url("sqlite:///var/lib/x.db"),
            Backend::Sqlite("/var/lib/x.db".into())
        );
        assert_eq!(
            Backend::from_url("postgresql://u@h/db"),
            Backend::Postgres("postgresql://u@h/db".into())
        );
        assert_eq!(
            Backend::from_url("postgres://user:secret@db:5432/st?sslmode=disable").redacted(),
            "postgres://user:***@db:5432/st?sslmode=disable"
        );
        assert_eq!(
            Backend::from_url("postgres://db/st").redacted(),
            "postgres://db/st"
        );
    }

    #[test]
    fn list_filters_number_their_placeholders() {
        let f = ListFilter {
            statuses: vec![JobStatus::Accepted, JobStatus::Running],
            process_ids: vec!["pde".into()],
            ..Default::default()
        };
        assert_eq!(
            list_where(&f, |i| format!("${i}")),
            "WHERE status IN ($1, $2) AND process_id IN ($3)"
        );
        let t = ListFilter {
            process_ids: vec!["pde".into()],
            tenant: Some("a".into()),
            ..Default::default()
        };
        assert_eq!(
            list_where(&t, |i| format!("${i}")),
            "WHERE process_id IN ($1) AND tenant = $2"
        );
        assert_eq!(list_where(&ListFilter::default(), |_| "?".into()), "");
    }
}
