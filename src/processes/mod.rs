//! The processes of the service (API.md): thin adapters, one file each — typed inputs (serde +
//! utoipa schema), validation by JSON pointer into a study's typed problem, and the results
//! document of its typed outcome.
//!
//! A process is registered in [`registry`]; the CLI, the job service and the OpenAPI document
//! only see the [`Process`] trait, so a new solver plugs in by adding one file and one line
//! there.

pub mod analytic;
pub mod ar1_fit;
pub mod declare;
pub mod input;
pub mod lifetime;
pub mod modal;
pub mod monte_carlo;
pub mod offshore;
pub mod pde;
pub mod process;
pub mod registry;
pub mod rotor;
pub mod tower_drag;

pub use process::{Limits, Locus, Prepared, Process, ProcessError};
pub use registry::{find, registry, run_to_completion};
