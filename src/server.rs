//! Starting and stopping the service: store, recovery, workers, listener, graceful shutdown.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use tokio::net::TcpListener;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;
use tracing::info;

use crate::config::Config;
use crate::http::{router, AppState};
use crate::jobs::service::JobService;
use crate::jobs::worker::{shutdown, spawn_workers};
use crate::jobs::Store;

/// A running service.
pub struct Running {
    pub addr: SocketAddr,
    pub service: Arc<JobService>,
    stop: Option<oneshot::Sender<()>>,
    server: JoinHandle<std::io::Result<()>>,
    workers: Vec<JoinHandle<()>>,
}

/// Opens the store (re-queueing jobs a dead process left running), starts the workers and
/// binds the listener.
pub async fn start(config: Config) -> anyhow::Result<Running> {
    let workers = config.effective_workers();
    let store = Store::open(&config.database, workers as u32 + 4)
        .await
        .with_context(|| format!("opening the database {}", config.database))?;
    let requeued = store.requeue_all_running().await?;
    if requeued > 0 {
        info!(
            jobs = requeued,
            "re-queued jobs left running by a previous process"
        );
    }
    let service = JobService::new(store, config.clone()).context("starting the solver pool")?;
    let listener = TcpListener::bind(&config.bind)
        .await
        .with_context(|| format!("binding {}", config.bind))?;
    let addr = listener.local_addr()?;
    let worker_handles = spawn_workers(service.clone(), workers);
    let app = router(AppState {
        service: service.clone(),
    });
    let (stop, stopped) = oneshot::channel::<()>();
    let server = tokio::spawn(async move {
        axum::serve(listener, app)
            .with_graceful_shutdown(async {
                let _ = stopped.await;
            })
            .await
    });
    info!(%addr, workers, database = %config.database, "stochtower listening");
    Ok(Running {
        addr,
        service,
        stop: Some(stop),
        server,
        workers: worker_handles,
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
        let _ = tokio::time::timeout(Duration::from_secs(5), &mut self.server).await;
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
