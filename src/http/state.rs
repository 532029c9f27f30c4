//! What every handler can reach.

use std::sync::Arc;

use crate::jobs::service::JobService;

/// What every handler can reach.
#[derive(Clone)]
pub struct AppState {
    pub service: Arc<JobService>,
}
