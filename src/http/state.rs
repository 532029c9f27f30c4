//! What every handler can reach.

use std::sync::Arc;

use super::keycache::Auth;
use crate::jobs::service::JobService;

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub service: Arc<JobService>,
    pub auth: Arc<Auth>,
}

impl AppState {
    pub fn new(service: Arc<JobService>) -> Self {
        Self {
            service,
            auth: Arc::default(),
        }
    }
}
