//! How a study fails, in the terms of its typed problem: which part of it, or which size. The
//! process that posed the problem names the field (a JSON pointer) for each.

use crate::model::ModelError;
use crate::observe::Cancelled;
use crate::pde::engine::EngineError;

/// The part of a problem a refusal is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The structure as a whole (an SDOF where a tower is needed).
    Structure,
    /// The solved mode (its top moving against a modal force, a mode the beam lacks).
    Mode,
    /// The load.
    Load,
    /// The sections asked for.
    Sections,
}

/// A size a study checks before it allocates or queues anything.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Size {
    /// Cells of a density's grid, or the memory they take.
    Cells,
    /// Steps of a transient times its cells.
    TransientWork,
    /// Time steps of records, in all realisations.
    Steps,
    /// Memory the records take.
    Records,
}

/// Why a study produced no outcome.
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// The model failed on a valid problem (no convergence, an ill-posed structure).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The observer asked to stop.
    #[error("cancelled")]
    Cancelled,
    /// The density reached its grid's frame: the domain must be widened.
    #[error("{0}")]
    DomainTooSmall(String),
    /// An input law or a bound does not fit an axis of the grid (named as the engine names it:
    /// `x`, `v`, `force`, `noise`, `wind`, `waves`).
    #[error("{message}")]
    Axis { axis: &'static str, message: String },
    /// A size over its limit.
    #[error("{message}")]
    Limit {
        size: Size,
        limit: f64,
        requested: f64,
        message: String,
    },
    /// A part of the problem that cannot be solved as posed.
    #[error("{message}")]
    Invalid { part: Part, message: String },
}

impl StudyError {
    /// A refusal of `part`.
    pub fn invalid(part: Part, message: impl Into<String>) -> Self {
        Self::Invalid {
            part,
            message: message.into(),
        }
    }
}

impl From<Cancelled> for StudyError {
    fn from(_: Cancelled) -> Self {
        Self::Cancelled
    }
}

impl From<EngineError> for StudyError {
    fn from(e: EngineError) -> Self {
        match e {
            EngineError::Cancelled => Self::Cancelled,
            EngineError::LawOffGrid { axis, .. } | EngineError::BoundsCross { axis, .. } => {
                Self::Axis {
                    axis,
                    message: e.to_string(),
                }
            }
            EngineError::OutOfDomain(detail) => Self::DomainTooSmall(detail),
            EngineError::Diverged { iteration } => Self::Model(ModelError::NoConvergence {
                iterations: iteration,
                residual: f64::NAN,
            }),
            EngineError::Model(m) => Self::Model(m),
        }
    }
}
