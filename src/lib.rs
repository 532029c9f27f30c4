//! stochtower: stochastic response of wind-turbine towers.
//!
//! Layers, arrows pointing down only:
//! - [`model`]: physics and numerics (MODEL.md), no I/O;
//! - [`pde`], [`montecarlo`], [`fatigue`], [`waves`]: the engines, on the model;
//! - [`processes`]: one file per process: typed inputs, validation, results documents;
//! - [`jobs`]: the durable queue (SQLite) and the worker pool;
//! - [`http`]: OGC API – Processes over the job service; [`server`] starts and stops it;
//! - [`problem`]: RFC 9457 problem details shared by the CLI and the service.

pub mod config;
pub mod dashboard;
pub mod fatigue;
pub mod http;
pub mod jobs;
pub mod model;
pub mod observe;
pub mod problem;
pub mod processes;
pub mod server;
pub mod study;

pub use http::{router as app, AppState};
pub mod montecarlo;
pub mod pde;
pub mod waves;
