//! The job service: submission, dismissal and the events workers and handlers share.
//! Handlers talk to this, never to the workers directly.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU8, Ordering};
use std::sync::{Arc, Mutex};

use tokio::sync::{broadcast, watch, Notify};

use super::record::{JobRecord, JobStatus};
use super::store::{Admission, Inserted, Store, StoreError};
use crate::config::Config;

/// Why a running solver is asked to stop.
pub mod cancel {
    pub const NONE: u8 = 0;
    /// The job was dismissed.
    pub const DISMISSED: u8 = 1;
    /// The server is shutting down: the job goes back to the queue.
    pub const SHUTDOWN: u8 = 2;
}

/// A change of a job's status or progress, for synchronous waits and live views. An event with
/// an empty `job_id` tells every follower to re-read its job (announcements may have been missed).
#[derive(Debug, Clone, PartialEq)]
pub struct JobEvent {
    pub job_id: String,
    pub status: JobStatus,
    pub progress: u8,
    pub message: String,
}

/// Why a submission was refused.
#[derive(Debug, thiserror::Error)]
pub enum SubmitError {
    #[error("the queue holds {queued} jobs (limit {limit})")]
    QueueFull { queued: u64, limit: u64 },
    #[error("tenant {tenant} has {active} queued and running jobs, its quota (quota_active_jobs {limit})")]
    ActiveQuota {
        tenant: String,
        active: u64,
        limit: u64,
    },
    #[error("tenant {tenant}'s stored results hold {bytes} bytes, at or past its quota (quota_result_bytes {limit}): dismiss finished jobs to free it")]
    ResultBytesQuota {
        tenant: String,
        bytes: u64,
        limit: u64,
    },
    #[error(transparent)]
    Store(#[from] StoreError),
}

/// Shared state of the job service.
pub struct JobService {
    pub store: Store,
    pub config: Config,
    pub events: broadcast::Sender<JobEvent>,
    /// Wakes idle workers when a job is queued.
    pub wakeup: Notify,
    /// `true` once shutdown began: workers stop claiming.
    pub shutdown: watch::Sender<bool>,
    cancels: Mutex<HashMap<String, Arc<AtomicU8>>>,
    /// The bounded pool every solver runs on (never the async runtime).
    pub pool: rayon::ThreadPool,
    /// This node's name (leases, statusInfo, logs).
    pub node: String,
}

/// Sets the calling thread's nice value to `nice` (never lower than it is): on Linux the nice
/// value is per thread, so only this solver thread yields to the request path. Elsewhere, where
/// it would move the whole process, nothing is done.
pub fn lower_this_threads_priority(nice: i32) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    {
        if nice <= 0 {
            return Ok(());
        }
        // SAFETY: getpriority and setpriority take no pointers; with PRIO_PROCESS and who = 0
        // Linux applies them to the calling thread alone (its nice value is per thread).
        // getpriority's −1 is ambiguous with an error, which only lowers the bar here.
        let current = unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
        if current >= nice {
            return Ok(());
        }
        // SAFETY: as above.
        if unsafe { libc::setpriority(libc::PRIO_PROCESS, 0, nice) } != 0 {
            return Err(std::io::Error::last_os_error());
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = nice;
    Ok(())
}

impl JobService {
    pub fn new(store: Store, config: Config) -> Result<Arc<Self>, rayon::ThreadPoolBuildError> {
        let nice = config.solver_nice;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(config.effective_workers().max(1))
            .thread_name(|i| format!("solver-{i}"))
            .start_handler(move |_| {
                if let Err(e) = lower_this_threads_priority(nice) {
                    tracing::warn!("solver thread kept its priority (solver_nice = {nice}): {e}");
                }
            })
            .build()?;
        let (events, _) = broadcast::channel(1024);
        let (shutdown, _) = watch::channel(false);
        Ok(Arc::new(Self {
            store,
            events,
            wakeup: Notify::new(),
            shutdown,
            cancels: Mutex::new(HashMap::new()),
            pool,
            node: config.node(),
            config,
        }))
    }

    /// Stores a new job of `tenant` (inputs already validated) and wakes a worker. With keys,
    /// the tenant's quotas are checked in the same atomic step as the insert.
    pub async fn submit(
        &self,
        process_id: &str,
        inputs: &str,
        tenant: &str,
    ) -> Result<JobRecord, SubmitError> {
        let id = uuid::Uuid::new_v4().to_string();
        let limit = self.config.max_queued_jobs;
        let admission = if self.config.auth == crate::config::AuthMode::Keys {
            let l = self.config.limits(tenant);
            Admission {
                tenant,
                queue_cap: limit,
                active_quota: l.active_jobs,
                result_bytes_quota: l.result_bytes,
            }
        } else {
            Admission::queue_only(tenant, limit)
        };
        let job = match self
            .store
            .insert_within(&id, process_id, inputs, &admission)
            .await?
        {
            Inserted::Stored(job) => *job,
            Inserted::QueueFull => {
                return Err(SubmitError::QueueFull {
                    queued: self.store.queued_count().await?,
                    limit,
                })
            }
            Inserted::ActiveQuota { active } => {
                return Err(SubmitError::ActiveQuota {
                    tenant: tenant.into(),
                    active,
                    limit: admission.active_quota,
                })
            }
            Inserted::ResultBytesQuota { bytes } => {
                return Err(SubmitError::ResultBytesQuota {
                    tenant: tenant.into(),
                    bytes,
                    limit: admission.result_bytes_quota,
                })
            }
        };
        self.publish(&job.id, JobStatus::Accepted, 0, "queued");
        self.wakeup.notify_one();
        Ok(job)
    }

    /// Dismisses a job; a running solver on this host is told at once, and one elsewhere sees
    /// it at its next heartbeat. A finished job's results are deleted and their space freed.
    pub async fn dismiss(&self, id: &str) -> Result<Option<JobRecord>, StoreError> {
        let before = self.store.get(id).await?;
        let job = self.store.dismiss(id).await?;
        if before.is_some_and(|j| j.status == JobStatus::Successful) {
            if let Err(e) = self.store.reclaim_space().await {
                tracing::warn!(error = %e, "reclaiming the space of dismissed results");
            }
        }
        if job.is_some() {
            if let Some(flag) = self.cancels.lock().expect("cancel registry").get(id) {
                flag.store(cancel::DISMISSED, Ordering::SeqCst);
            }
            self.publish(id, JobStatus::Dismissed, 0, "dismissed");
        }
        Ok(job)
    }

    /// Publishes a job event to this process's followers (nobody listening is fine). On a
    /// database that announces changes itself (PostgreSQL) the announcement, relayed by
    /// [`JobService::relay`], reaches every node instead, this one included.
    pub fn publish(&self, id: &str, status: JobStatus, progress: u8, message: &str) {
        if self.store.announces_changes() {
            return;
        }
        self.relay(id, status, progress, message);
    }

    /// Hands an event to this process's followers; an `accepted` job wakes an idle worker.
    pub fn relay(&self, id: &str, status: JobStatus, progress: u8, message: &str) {
        if status == JobStatus::Accepted {
            self.wakeup.notify_one();
        }
        let _ = self.events.send(JobEvent {
            job_id: id.to_string(),
            status,
            progress,
            message: message.to_string(),
        });
    }

    /// Tells every follower to re-read its job.
    pub fn resync(&self) {
        let _ = self.events.send(JobEvent {
            job_id: String::new(),
            status: JobStatus::Accepted,
            progress: 0,
            message: String::new(),
        });
    }

    pub(crate) fn register_cancel(&self, id: &str, flag: Arc<AtomicU8>) {
        self.cancels
            .lock()
            .expect("cancel registry")
            .insert(id.to_string(), flag);
    }

    pub(crate) fn unregister_cancel(&self, id: &str) {
        self.cancels.lock().expect("cancel registry").remove(id);
    }

    /// Asks every running solver to stop for shutdown.
    pub(crate) fn cancel_all_for_shutdown(&self) {
        for flag in self.cancels.lock().expect("cancel registry").values() {
            let _ = flag.compare_exchange(
                cancel::NONE,
                cancel::SHUTDOWN,
                Ordering::SeqCst,
                Ordering::SeqCst,
            );
        }
    }

    /// Jobs running on this host.
    pub fn running_here(&self) -> usize {
        self.cancels.lock().expect("cancel registry").len()
    }
}
