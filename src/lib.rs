//! stochtower: stochastic response of wind-turbine towers.
//!
//! Layers, arrows pointing down only:
//! - [`model`]: physics and numerics (MODEL.md), no I/O;
//! - [`processes`]: one file per process: typed inputs, validation, results documents;
//! - [`problem`]: RFC 9457 problem details shared by the CLI and the service.

pub mod model;
pub mod problem;
pub mod processes;
