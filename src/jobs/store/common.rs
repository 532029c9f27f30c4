//! What both backends share: the store's errors, the job list's filter and its SQL.

use crate::jobs::record::JobStatus;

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

/// The status column, checked.
pub(crate) fn parse_status(status: &str) -> Result<JobStatus, StoreError> {
    JobStatus::parse(status).ok_or_else(|| StoreError::Corrupt(format!("status {status}")))
}

/// The SQL `WHERE` clause of a list filter, with `placeholder(i)` for the i-th bound value
/// (statuses first, then process ids).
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
    if clauses.is_empty() {
        String::new()
    } else {
        format!("WHERE {}", clauses.join(" AND "))
    }
}
