//! What both backends share: the store's errors, the job list's filter and its SQL.

use crate::jobs::record::{JobRecord, JobStatus};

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
    /// One tenant's jobs only (`None`: every tenant's, an admin's view).
    pub tenant: Option<String>,
    pub limit: u32,
    pub offset: u64,
}

/// What a submission must fit in: the global queue cap and its tenant's quotas (`u64::MAX`:
/// none).
#[derive(Debug, Clone, Copy)]
pub struct Admission<'a> {
    pub tenant: &'a str,
    /// Most jobs waiting in the whole queue.
    pub queue_cap: u64,
    /// Most queued and running jobs of the tenant.
    pub active_quota: u64,
    /// Most stored result bytes of the tenant (a submission is refused at or past it).
    pub result_bytes_quota: u64,
}

impl<'a> Admission<'a> {
    /// The global cap alone, for `tenant`.
    pub fn queue_only(tenant: &'a str, queue_cap: u64) -> Self {
        Self {
            tenant,
            queue_cap,
            active_quota: u64::MAX,
            result_bytes_quota: u64::MAX,
        }
    }
}

/// What an insert under an [`Admission`] did.
#[derive(Debug, Clone, PartialEq)]
pub enum Inserted {
    Stored(Box<JobRecord>),
    /// The global queue is full.
    QueueFull,
    /// The tenant has `active` queued and running jobs, at its quota.
    ActiveQuota {
        active: u64,
    },
    /// The tenant's stored results hold `bytes`, at or past its quota.
    ResultBytesQuota {
        bytes: u64,
    },
}

impl Admission<'_> {
    /// Which limit refused a submission, from the tenant's counts read after the refusal.
    pub(crate) fn refusal(&self, active: u64, bytes: u64) -> Inserted {
        if active >= self.active_quota {
            Inserted::ActiveQuota { active }
        } else if bytes >= self.result_bytes_quota {
            Inserted::ResultBytesQuota { bytes }
        } else {
            Inserted::QueueFull
        }
    }
}

/// An API key as stored: its public prefix, the SHA-256 of the whole key (hex), never the key.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyRecord {
    pub prefix: String,
    pub hash: String,
    pub tenant: String,
    /// `submit`, `read` or `admin`.
    pub role: String,
    pub name: Option<String>,
    pub created_ms: i64,
    pub expires_ms: Option<i64>,
    pub revoked_ms: Option<i64>,
    pub last_used_ms: Option<i64>,
}

/// The status column, checked.
pub(crate) fn parse_status(status: &str) -> Result<JobStatus, StoreError> {
    JobStatus::parse(status).ok_or_else(|| StoreError::Corrupt(format!("status {status}")))
}

/// The SQL `WHERE` clause of a list filter, with `placeholder(i)` for the i-th bound value
/// (statuses first, then process ids, then the tenant).
pub(crate) fn list_where(filter: &ListFilter, placeholder: impl Fn(usize) -> String) -> String {
    let mut clauses = Vec::new();
    let mut n = 0;
    let mut group = |count: usize| {
        let list: Vec<String> = (0..count)
            .map(|_| {
                n += 1;
                placeholder(n)
            })
            .collect();
        list.join(", ")
    };
    if !filter.statuses.is_empty() {
        clauses.push(format!("status IN ({})", group(filter.statuses.len())));
    }
    if !filter.process_ids.is_empty() {
        clauses.push(format!(
            "process_id IN ({})",
            group(filter.process_ids.len())
        ));
    }
    if filter.tenant.is_some() {
        clauses.push(format!("tenant = {}", group(1)));
    }
    if clauses.is_empty() {
        String::new()
    } else {
        format!("WHERE {}", clauses.join(" AND "))
    }
}
