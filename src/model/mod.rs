//! Physics and numerics of MODEL.md §1–7 and §10: pure functions, no I/O, no async.
//!
//! Arrows point down only: `processes` builds on this module, never the other way round.

pub mod analytic;
pub mod ar1;
pub mod beam;
pub mod drag;
pub mod elastodyn;
pub mod law;
pub mod lyapunov;
pub mod modal;
pub mod monopile;
pub mod morison_marginal;
pub mod optimize;
pub mod oscillator;
pub mod presets;
pub mod quadrature;
pub mod rna;
pub mod sections;
pub mod spectra;
pub mod stiffness;
pub mod structure;
pub mod tabulated;
pub mod thrust;
pub mod tower;
pub mod wind_climate;

/// Errors of the physics layer; each carries what the caller needs to explain it.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum ModelError {
    /// A matrix that must be symmetric positive definite is not.
    #[error("{what} is not positive definite")]
    NotPositiveDefinite { what: &'static str },
    /// A matrix that must be inverted is singular.
    #[error("{what} is singular")]
    Singular { what: &'static str },
    /// The requested mode does not exist among the physical (positive) modes.
    #[error("mode {requested} requested but only {available} physical modes exist")]
    ModeOutOfRange { requested: usize, available: usize },
    /// An iterative routine did not reach its tolerance.
    #[error("no convergence after {iterations} iterations (residual {residual:e})")]
    NoConvergence { iterations: usize, residual: f64 },
    /// The parameters are outside the model's domain (checked upstream, kept as a guard).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
}
