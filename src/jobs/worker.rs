//! Workers: each claims a job, runs its solver on the rayon pool, renews the lease, records
//! progress at most every `progress_interval_ms`, and stores the outcome. A panic fails that
//! job alone; a dismissal stops the solver at its next iteration; a shutdown puts the job back.
//! While the database is out of reach the solver keeps running and its outcome is written when
//! the database answers again. Beside the workers: the maintenance loop (lapsed leases,
//! retention) and, on PostgreSQL, the relay of the database's job announcements.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tracing::{error, info, warn, Instrument};

use super::record::{ClaimedJob, JobStatus};
use super::service::{cancel, JobService};
use crate::observe::Observer;
use crate::problem::Problem;
use crate::processes::{self, Limits, ProcessError};

/// Observer shared between a solver thread and its worker.
struct JobProgress {
    cancel: Arc<AtomicU8>,
    state: Mutex<(f64, String)>,
    dirty: AtomicBool,
}

impl Observer for JobProgress {
    fn report(&self, fraction: f64, message: &str) {
        if let Ok(mut s) = self.state.lock() {
            *s = (fraction.clamp(0.0, 1.0), message.to_string());
        }
        self.dirty.store(true, Ordering::Release);
    }
    fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) != cancel::NONE
    }
}

type Outcome = std::thread::Result<Result<Value, ProcessError>>;

/// Starts `n` workers (ids `{node}-{random}-{i}`, unique across restarts); they stop when
/// `service.shutdown` turns true.
pub fn spawn_workers(service: Arc<JobService>, n: usize) -> Vec<JoinHandle<()>> {
    let instance = uuid::Uuid::new_v4().simple().to_string();
    (0..n)
        .map(|i| {
            let svc = service.clone();
            let worker_id = format!("{}-{}-{i}", service.node, &instance[..8]);
            tokio::spawn(worker_loop(svc, worker_id))
        })
        .collect()
}

/// Finished jobs deleted per statement of the retention purge.
const PURGE_BATCH: u32 = 500;

/// Every node's housekeeping, each heartbeat period: re-queue jobs whose lease lapsed, delete
/// finished jobs past the retention (in batches) and free their space.
pub fn spawn_maintenance(service: Arc<JobService>) -> JoinHandle<()> {
    tokio::spawn(async move {
        let mut shutdown = service.shutdown.subscribe();
        let period = Duration::from_millis(service.config.heartbeat_ms.max(100));
        loop {
            tokio::select! {
                _ = tokio::time::sleep(period) => {}
                _ = shutdown.changed() => return,
            }
            match service.store.requeue_expired().await {
                Ok(0) => {}
                Ok(n) => {
                    warn!(jobs = n, "re-queued jobs whose lease lapsed");
                    service.wakeup.notify_waiters();
                }
                Err(e) => error!(error = %e, "lease reaper"),
            }
            if let Some(age) = service.config.retention() {
                let mut purged = 0;
                loop {
                    match service.store.purge_finished(age, PURGE_BATCH).await {
                        Ok(n) => {
                            purged += n;
                            if n < u64::from(PURGE_BATCH) {
                                break;
                            }
                        }
                        Err(e) => {
                            error!(error = %e, "retention purge");
                            break;
                        }
                    }
                }
                if purged > 0 {
                    info!(
                        jobs = purged,
                        retention_days = service.config.retention_days,
                        "deleted finished jobs past the retention"
                    );
                    if let Err(e) = service.store.reclaim_space().await {
                        warn!(error = %e, "reclaiming space after the purge");
                    }
                }
            }
        }
    })
}

/// On a database that announces job changes (PostgreSQL), relays every announcement to this
/// node's followers and idle workers; after a lost connection, every follower is told to
/// re-read (announcements made meanwhile were missed).
pub async fn spawn_change_relay(
    service: Arc<JobService>,
) -> Result<Option<JoinHandle<()>>, crate::jobs::StoreError> {
    let Some(mut feed) = service.store.changes().await? else {
        return Ok(None);
    };
    Ok(Some(tokio::spawn(async move {
        let mut shutdown = service.shutdown.subscribe();
        let mut lost = false;
        loop {
            let next = tokio::select! {
                n = feed.next() => n,
                _ = shutdown.changed() => return,
            };
            match next {
                Ok(Some(change)) => {
                    if lost {
                        info!("job announcements resumed");
                        lost = false;
                    }
                    service.relay(&change.id, change.status, change.progress, &change.message);
                }
                Ok(None) => {
                    if !lost {
                        warn!("lost the database's job announcements; reconnecting");
                        lost = true;
                    }
                    service.resync();
                    tokio::time::sleep(Duration::from_millis(200)).await;
                }
                Err(e) => {
                    if !lost {
                        warn!(error = %e, "job announcements unavailable; retrying");
                        lost = true;
                    }
                    service.resync();
                    tokio::time::sleep(Duration::from_millis(500)).await;
                }
            }
        }
    })))
}

/// Runs a store write until it succeeds: while the database is out of reach the outcome of a
/// solve waits here (retrying with backoff up to 1 s) instead of being lost. Gives up only
/// during shutdown, after the grace period, leaving the job to the lease recovery.
async fn persist<T, F, Fut>(service: &JobService, what: &str, mut write: F) -> Option<T>
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Result<T, crate::jobs::StoreError>>,
{
    let mut delay = Duration::from_millis(100);
    let mut since_shutdown: Option<Instant> = None;
    let grace = Duration::from_secs(service.config.shutdown_grace_s.max(1));
    let mut failures = 0u32;
    loop {
        match write().await {
            Ok(v) => {
                if failures > 0 {
                    info!(failures, "{what}: written after the database came back");
                }
                return Some(v);
            }
            Err(e) => {
                if failures == 0 {
                    warn!(error = %e, "{what}: the database is out of reach; retrying until it answers");
                }
                failures += 1;
            }
        }
        if *service.shutdown.borrow() {
            let t0 = *since_shutdown.get_or_insert_with(Instant::now);
            if t0.elapsed() > grace {
                error!(
                    "{what}: not written before shutdown; the job is re-run after its lease lapses"
                );
                return None;
            }
        }
        tokio::time::sleep(delay).await;
        delay = (delay * 2).min(Duration::from_secs(1));
    }
}

async fn worker_loop(service: Arc<JobService>, worker_id: String) {
    let mut shutdown = service.shutdown.subscribe();
    let lease = Duration::from_secs(service.config.lease_s);
    let poll = Duration::from_millis(service.config.poll_interval_ms.max(10));
    let mut failing = false;
    loop {
        if *shutdown.borrow() {
            return;
        }
        let claimed = service.store.claim(&worker_id, &service.node, lease).await;
        if failing && claimed.is_ok() {
            info!(worker = %worker_id, "the database answers again");
            failing = false;
        }
        match claimed {
            Ok(Some(job)) => run_job(&service, &worker_id, job).await,
            Ok(None) => {
                tokio::select! {
                    _ = service.wakeup.notified() => {}
                    _ = tokio::time::sleep(poll) => {}
                    _ = shutdown.changed() => {}
                }
            }
            Err(e) => {
                // Logged once per outage, not once per poll.
                if !failing {
                    error!(error = %e, worker = %worker_id, "claim failed; retrying until the database answers");
                    failing = true;
                }
                tokio::time::sleep(poll).await;
                continue;
            }
        }
    }
}

fn panic_problem() -> Problem {
    Problem::new("solver-panicked", "Solver crashed", 500)
        .with_detail("the solver stopped on an internal error; it has been logged")
}

async fn run_job(service: &Arc<JobService>, worker_id: &str, job: ClaimedJob) {
    let span = tracing::info_span!(
        "job",
        job_id = %job.id,
        process = %job.process_id,
        attempt = job.attempts
    );
    async {
        let started = Instant::now();
        service.publish(&job.id, JobStatus::Running, 0, "running");
        let store = &service.store;
        let job_id = job.id.as_str();
        let fail = |problem: Problem| async move {
            let doc = serde_json::to_string(&problem).unwrap_or_default();
            let message = problem.detail.clone().unwrap_or(problem.title.clone());
            let written = persist(service, "recording a failure", || {
                store.fail(job_id, worker_id, &message, &doc)
            })
            .await;
            if written == Some(true) {
                service.publish(job_id, JobStatus::Failed, 0, &message);
            }
        };
        if job.attempts > service.config.max_attempts {
            warn!("giving up: interrupted on every attempt");
            fail(
                Problem::new("abandoned", "Job abandoned", 500).with_detail(format!(
                    "the job was interrupted {} times (restarts or crashes) and is not run again",
                    job.attempts - 1
                )),
            )
            .await;
            return;
        }
        let prepared = serde_json::from_str::<Value>(&job.inputs)
            .map_err(|e| ProcessError::field("/inputs", e.to_string()))
            .and_then(|inputs| {
                let limits = Limits {
                    memory_budget_bytes: service.config.memory_budget_bytes,
                };
                processes::find(&job.process_id)?.prepare(&inputs, &limits)
            });
        let prepared = match prepared {
            Ok(p) => p,
            Err(e) => {
                fail(e.to_problem()).await;
                return;
            }
        };
        let flag = Arc::new(AtomicU8::new(cancel::NONE));
        let progress = Arc::new(JobProgress {
            cancel: flag.clone(),
            state: Mutex::new((0.0, "running".into())),
            dirty: AtomicBool::new(false),
        });
        service.register_cancel(&job.id, flag.clone());
        let (tx, mut rx) = oneshot::channel::<Outcome>();
        let solver_progress = progress.clone();
        service.pool.spawn(move || {
            let outcome = catch_unwind(AssertUnwindSafe(|| prepared.run(&*solver_progress)));
            let _ = tx.send(outcome);
        });

        let lease = Duration::from_secs(service.config.lease_s);
        let heartbeat = Duration::from_millis(service.config.heartbeat_ms);
        let mut ticker =
            tokio::time::interval(Duration::from_millis(service.config.progress_interval_ms.max(50)));
        let mut last_beat = Instant::now();
        let mut beat_failing = false;
        let outcome: Option<Outcome> = loop {
            tokio::select! {
                r = &mut rx => break r.ok(),
                _ = ticker.tick() => {
                    let dirty = progress.dirty.swap(false, Ordering::AcqRel);
                    if !dirty && last_beat.elapsed() < heartbeat {
                        continue;
                    }
                    let (fraction, message) = progress.state.lock().map(|s| s.clone()).unwrap_or_default();
                    let percent = (fraction * 100.0).floor() as u8;
                    last_beat = Instant::now();
                    let beat = store.heartbeat(&job.id, worker_id, lease, percent, &message).await;
                    if beat_failing && beat.is_ok() {
                        info!("heartbeats written again");
                        beat_failing = false;
                    }
                    match beat {
                        Ok(true) => {
                            if dirty {
                                service.publish(&job.id, JobStatus::Running, percent, &message);
                            }
                        }
                        // Dismissed (or taken over after a lapsed lease): stop the solver.
                        Ok(false) => {
                            let _ = flag.compare_exchange(cancel::NONE, cancel::DISMISSED, Ordering::SeqCst, Ordering::SeqCst);
                        }
                        // The database is out of reach: the solver goes on; the lease is renewed
                        // (or the job taken back) once it answers. Logged once per outage.
                        Err(e) => {
                            if !beat_failing {
                                warn!(error = %e, "heartbeat failed; the solver goes on");
                                beat_failing = true;
                            }
                        }
                    }
                }
            }
        };
        service.unregister_cancel(&job.id);
        let duration_ms = started.elapsed().as_millis() as u64;
        match outcome {
            Some(Ok(Ok(document))) => {
                let text = serde_json::to_string(&document).unwrap_or_default();
                let written = persist(service, "storing the result", || {
                    store.complete(&job.id, worker_id, &text)
                })
                .await;
                match written {
                    Some(true) => {
                        info!(duration_ms, bytes = text.len(), "job successful");
                        service.publish(&job.id, JobStatus::Successful, 100, "done");
                    }
                    Some(false) => info!(
                        duration_ms,
                        "result discarded: the job was dismissed or claimed by another worker"
                    ),
                    None => {}
                }
            }
            Some(Ok(Err(ProcessError::Cancelled))) => {
                if flag.load(Ordering::SeqCst) == cancel::SHUTDOWN {
                    if let Err(e) = store
                        .release(&job.id, worker_id, "re-queued: the server shut down while it ran")
                        .await
                    {
                        error!(error = %e, "releasing on shutdown");
                    }
                    info!(duration_ms, "job put back in the queue for shutdown");
                } else {
                    info!(duration_ms, "job dismissed while running");
                }
            }
            Some(Ok(Err(e))) => {
                info!(duration_ms, error = %e, "job failed");
                fail(e.to_problem()).await;
            }
            Some(Err(_panic)) => {
                error!(duration_ms, "solver panicked");
                fail(panic_problem()).await;
            }
            None => {
                error!(duration_ms, "solver thread vanished");
                fail(panic_problem()).await;
            }
        }
    }
    .instrument(span)
    .await
}

/// Graceful stop: no more claims, running jobs get `grace` to finish, then are asked to stop
/// and put back in the queue; returns when the workers are done (or after a further second).
pub async fn shutdown(service: &Arc<JobService>, handles: Vec<JoinHandle<()>>, grace: Duration) {
    let _ = service.shutdown.send(true);
    let deadline = Instant::now() + grace;
    while service.running_here() > 0 && Instant::now() < deadline {
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    if service.running_here() > 0 {
        warn!(
            jobs = service.running_here(),
            "grace period over: stopping running jobs"
        );
        service.cancel_all_for_shutdown();
    }
    let all = futures_join(handles);
    if tokio::time::timeout(Duration::from_secs(2), all)
        .await
        .is_err()
    {
        warn!("workers did not stop in time; their jobs are re-queued at the next start");
    }
}

async fn futures_join(handles: Vec<JoinHandle<()>>) {
    for h in handles {
        let _ = h.await;
    }
}
