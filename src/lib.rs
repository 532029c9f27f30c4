//! stochtower: stochastic response of wind-turbine towers.
//!
//! Layers, arrows pointing down only (ARCHITECTURE.md; `tests/it/architecture.rs` enforces them):
//! - [`model`]: physics and numerics (MODEL.md), pure functions, no I/O;
//! - [`observe`]: the one observer of progress and cancellation; [`problem`]: RFC 9457 problem
//!   details shared by the CLI and the service; [`finite`]: where a document holds a non-finite
//!   number; [`config`], [`dashboard`]: the service's
//!   configuration and embedded assets;
//! - [`pde`], [`montecarlo`], [`waves`], [`fatigue`], [`rotor`]: the engines, on the model;
//! - [`study`]: typed problem → engines → typed outcome, each study's needs stated before it
//!   runs; [`study::load`] is the one load model every route reads;
//! - [`processes`]: one thin adapter per process: typed inputs, validation by pointer, the
//!   study, the results document; [`processes::registry`] lists them;
//! - [`jobs`]: the durable queue (SQLite or PostgreSQL) and the worker pool;
//! - [`http`]: OGC API – Processes over the job service; [`server`] starts and stops a node.
//!
//! The binary (`main.rs`, with its terminal progress bar) sits on top.

pub mod config;
pub mod dashboard;
pub mod fatigue;
pub mod finite;
pub mod http;
pub mod jobs;
pub mod model;
pub mod observe;
pub mod problem;
pub mod processes;
pub mod rotor;
pub mod server;
pub mod study;

pub use http::{router as app, AppState};
pub mod montecarlo;
pub mod pde;
pub mod waves;
