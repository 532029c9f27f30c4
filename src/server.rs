//! Starting and stopping a node (`serve`: API and workers; `worker`: workers only): store,
//! recovery, workers, maintenance, listener, graceful shutdown.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tracing::info;

use crate::config::Config;
use crate::http::{health_router, router, AppState};
use crate::jobs::service::JobService;
use crate::jobs::worker::{shutdown, spawn_change_relay, spawn_maintenance, spawn_workers};
use crate::jobs::{Backend, Store};

/// A running node.
pub struct Running {
    /// The API's address (`serve`), or the health port's (`worker` with `health_bind`; else
    /// the unspecified address).
    pub addr: SocketAddr,
    pub service: Arc<JobService>,
    /// The API's authentication state (keys' cache, rate buckets, failure count).
    pub auth: Arc<crate::http::auth::Auth>,
    stop: Option<oneshot::Sender<()>>,
    server: Option<JoinHandle<std::io::Result<()>>>,
    workers: Vec<JoinHandle<()>>,
    background: Vec<JoinHandle<()>>,
}

/// Opens the store, recovers this node's jobs, starts the workers, the maintenance loop and
/// (on PostgreSQL) the relay of job announcements.
async fn start_node(
    config: Config,
) -> anyhow::Result<(Arc<JobService>, Vec<JoinHandle<()>>, Vec<JoinHandle<()>>)> {
    let workers = config.effective_workers();
    let backend = Backend::from_url(&config.database);
    let store = Store::open(&config.database, workers as u32 + 8)
        .await
        .with_context(|| format!("opening the database {}", backend.redacted()))?;
    let service = JobService::new(store, config.clone()).context("starting the solver pool")?;
    if workers > 0 {
        let requeued = service.store.requeue_on_start(&service.node).await?;
        if requeued > 0 {
            info!(
                jobs = requeued,
                node = %service.node,
                "re-queued jobs this node left running (or whose lease lapsed)"
            );
        }
    }
    let mut background = vec![spawn_maintenance(service.clone())];
    if let Some(relay) = spawn_change_relay(service.clone())
        .await
        .context("listening for job announcements")?
    {
        background.push(relay);
    }
    let worker_handles = spawn_workers(service.clone(), workers);
    Ok((service, worker_handles, background))
}

fn spawn_http(
    listener: TcpListener,
    app: axum::Router,
) -> (oneshot::Sender<()>, JoinHandle<std::io::Result<()>>) {
    let (stop, stopped) = oneshot::channel::<()>();
    let server = tokio::spawn(async move {
        axum::serve(
            listener,
            app.into_make_service_with_connect_info::<SocketAddr>(),
        )
        .with_graceful_shutdown(async {
            let _ = stopped.await;
        })
        .await
    });
    (stop, server)
}

/// `serve`: the API (dashboard included) and `workers` solver workers (none with
/// `workers = 0`: an API-only node).
pub async fn start(config: Config) -> anyhow::Result<Running> {
    let listener = TcpListener::bind(&config.bind)
        .await
        .with_context(|| format!("binding {}", config.bind))?;
    let addr = listener.local_addr()?;
    let (service, workers, background) = start_node(config.clone()).await?;
    let state = AppState::new(service.clone());
    let auth = state.auth.clone();
    let mut background = background;
    background.push(crate::http::auth::spawn_touch(state.clone()));
    let app = router(state);
    let (stop, server) = spawn_http(listener, app);
    info!(%addr, workers = workers.len(), node = %service.node,
        database = %Backend::from_url(&config.database).redacted(), "stochtower listening");
    Ok(Running {
        addr,
        service,
        auth,
        stop: Some(stop),
        server: Some(server),
        workers,
        background,
    })
}

/// `worker`: solver workers and no API; `GET /healthz` on `health_bind` when it is set.
pub async fn start_worker(config: Config) -> anyhow::Result<Running> {
    let listener = match &config.health_bind {
        Some(bind) => Some(
            TcpListener::bind(bind)
                .await
                .with_context(|| format!("binding {bind}"))?,
        ),
        None => None,
    };
    let (service, workers, background) = start_node(config.clone()).await?;
    let (addr, stop, server) = match listener {
        Some(listener) => {
            let addr = listener.local_addr()?;
            let app = health_router(AppState::new(service.clone()));
            let (stop, server) = spawn_http(listener, app);
            (addr, Some(stop), Some(server))
        }
        None => (SocketAddr::from(([0, 0, 0, 0], 0)), None, None),
    };
    info!(workers = workers.len(), node = %service.node, health = ?config.health_bind,
        database = %Backend::from_url(&config.database).redacted(), "stochtower worker started");
    Ok(Running {
        addr,
        service,
        auth: Default::default(),
        stop,
        server,
        workers,
        background,
    })
}

impl Running {
    /// Stops accepting requests, gives running jobs the configured grace, re-queues the rest
    /// and closes the store.
    pub async fn stop(mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        let grace = Duration::from_secs(self.service.config.shutdown_grace_s);
        shutdown(&self.service, std::mem::take(&mut self.workers), grace).await;
        for h in std::mem::take(&mut self.background) {
            let _ = tokio::time::timeout(Duration::from_secs(2), h).await;
        }
        if let Some(server) = self.server.as_mut() {
            let _ = tokio::time::timeout(Duration::from_secs(5), server).await;
        }
        self.service.store.close().await;
    }
}

/// Resolves on SIGTERM or Ctrl-C.
pub async fn termination_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let term = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let term = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {}
        _ = term => {}
    }
}

/// `stochtower serve`: runs until SIGTERM/Ctrl-C.
pub async fn serve(config: Config) -> anyhow::Result<()> {
    let running = start(config).await?;
    // The bound address on stdout, for scripts that bind port 0.
    println!("stochtower listening on http://{}", running.addr);
    termination_signal().await;
    info!("shutting down");
    running.stop().await;
    Ok(())
}

/// `stochtower worker`: runs until SIGTERM/Ctrl-C.
pub async fn worker(config: Config) -> anyhow::Result<()> {
    let health = config.health_bind.is_some();
    let running = start_worker(config).await?;
    if health {
        println!("stochtower worker health on http://{}", running.addr);
    } else {
        println!("stochtower worker started");
    }
    termination_signal().await;
    info!("shutting down");
    running.stop().await;
    Ok(())
}
