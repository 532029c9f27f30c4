//! The HTTP layer (OGC API – Processes, API.md): one module per resource, problem details,
//! the OpenAPI document. Handlers validate, talk to the job service and never compute.

pub mod auth;
pub mod jobs;
pub mod keycache;
pub mod landing;
pub mod openapi;
pub mod problem;
pub mod processes;
pub mod router;
pub mod state;

pub use router::{health_router, router};
pub use state::AppState;
