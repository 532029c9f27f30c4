//! The processes of the service (API.md): one file each, with typed inputs (serde + utoipa
//! schema), validation into solver parameters, and a `run` that returns the results document.
//!
//! A process is registered in [`registry`]; the CLI and the job service only see the
//! [`Process`] trait, so a new solver plugs in by adding one file and one line there.

pub mod analytic;
pub mod ar1_fit;
pub mod documents;
pub mod inputs;
pub mod lifetime;
pub mod lifetime_offshore;
pub mod modal;
pub mod monte_carlo;
pub mod offshore;
pub mod offshore_analytic;
pub mod offshore_climate;
pub mod pde;
pub mod schema;
pub mod sections;
pub mod stress;
pub mod tower_drag;
pub mod validate;

use serde_json::Value;

use crate::model::ModelError;
pub use crate::observe::Observer;
use crate::problem::{FieldError, Problem};

/// Why a process did not produce a result.
#[derive(Debug, thiserror::Error)]
pub enum ProcessError {
    /// The inputs are invalid: each error names its field by JSON pointer.
    #[error("invalid inputs ({} errors)", .0.len())]
    InvalidInputs(Vec<FieldError>),
    /// A requested size exceeds a configured limit.
    #[error("{message}")]
    LimitExceeded {
        pointer: String,
        message: String,
        limit: f64,
        requested: f64,
    },
    /// No process has this id.
    #[error("unknown process {0}")]
    UnknownProcess(String),
    /// The solver failed on valid inputs (no convergence, an ill-posed structure).
    #[error("solver failed: {0}")]
    Solver(#[from] ModelError),
    /// The job was dismissed while running.
    #[error("cancelled")]
    Cancelled,
    /// The solution left the grid: the domain must be widened.
    #[error("{0}")]
    DomainTooSmall(String),
}

impl ProcessError {
    /// The same problem with every field pointer passed through `map` and a limit's message
    /// through `message` (a process answering for another's inputs).
    pub fn map_pointers(
        self,
        map: impl Fn(&str) -> String,
        message: impl FnOnce(String) -> String,
    ) -> Self {
        match self {
            Self::InvalidInputs(errors) => Self::InvalidInputs(
                errors
                    .into_iter()
                    .map(|mut f| {
                        f.pointer = map(&f.pointer);
                        f
                    })
                    .collect(),
            ),
            Self::LimitExceeded {
                pointer,
                message: m,
                limit,
                requested,
            } => Self::LimitExceeded {
                pointer: map(&pointer),
                message: message(m),
                limit,
                requested,
            },
            other => other,
        }
    }

    /// A single invalid field.
    pub fn field(pointer: impl Into<String>, message: impl Into<String>) -> Self {
        Self::InvalidInputs(vec![FieldError::new(pointer, message)])
    }

    /// The RFC 9457 document for this error. Solver messages are the model's own typed errors
    /// (no internal text such as file paths or panics reaches them).
    pub fn to_problem(&self) -> Problem {
        match self {
            Self::InvalidInputs(errors) => Problem::new("invalid-inputs", "Invalid inputs", 422)
                .with_detail(summarise(errors))
                .with_errors(errors.clone()),
            Self::LimitExceeded {
                pointer,
                message,
                limit,
                requested,
            } => {
                let mut p = Problem::new("limit-exceeded", "Limit exceeded", 422)
                    .with_detail(message.clone())
                    .with_errors(vec![FieldError::new(pointer.clone(), message.clone())]);
                p.limit = Some(*limit);
                p.requested = Some(*requested);
                p
            }
            Self::UnknownProcess(id) => Problem::new("no-such-process", "No such process", 404)
                .with_detail(format!(
                    "no process has id '{id}'; known: {}",
                    registry()
                        .iter()
                        .map(|p| p.id())
                        .collect::<Vec<_>>()
                        .join(", ")
                )),
            Self::Solver(e) => {
                Problem::new("solver-failed", "Solver failed", 422).with_detail(e.to_string())
            }
            Self::DomainTooSmall(detail) => Problem::new("domain-too-small", "Grid too small", 422)
                .with_detail(detail.clone())
                .with_errors(vec![FieldError::new(
                    "/inputs/discretisation/grid",
                    detail.clone(),
                )]),
            Self::Cancelled => Problem::new("dismissed", "Job dismissed", 410)
                .with_detail("the job was dismissed before it finished"),
        }
    }
}

fn summarise(errors: &[FieldError]) -> String {
    match errors {
        [one] => format!("{}: {}", one.pointer, one.message),
        _ => format!(
            "{} invalid inputs: {}",
            errors.len(),
            errors
                .iter()
                .map(|e| e.pointer.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Resource limits a process checks before anything is queued or allocated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest working set a solver may allocate, bytes.
    pub memory_budget_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            memory_budget_bytes: 2 << 30,
        }
    }
}

/// A process whose inputs passed validation, ready to run.
pub trait Prepared: Send {
    /// Whether it normally finishes within a fraction of a second (eligible for a synchronous
    /// answer).
    fn is_quick(&self) -> bool {
        true
    }
    /// Runs the solver and returns the results document.
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError>;
}

/// One solver of the service.
pub trait Process: Send + Sync {
    fn id(&self) -> &'static str;
    fn title(&self) -> &'static str;
    fn description(&self) -> &'static str;
    /// JSON Schema of `inputs` (self-contained, with `$defs`).
    fn inputs_schema(&self) -> Value;
    /// JSON Schema of the results document.
    fn outputs_schema(&self) -> Value;
    /// Parses and validates `inputs` (the value of the body's `inputs` member). Errors point
    /// into the request body, `/inputs/...`.
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError>;
}

static PROCESSES: &[&dyn Process] = &[
    &modal::ModalProcess,
    &analytic::AnalyticProcess,
    &ar1_fit::Ar1FitProcess,
    &tower_drag::TowerDragProcess,
    &pde::PdeProcess,
    &monte_carlo::MonteCarloProcess,
    &lifetime::LifetimeProcess,
    &offshore_analytic::OffshoreProcess,
];

/// All processes, in the order `GET /processes` lists them.
pub fn registry() -> &'static [&'static dyn Process] {
    PROCESSES
}

/// Finds a process by id.
pub fn find(id: &str) -> Result<&'static dyn Process, ProcessError> {
    registry()
        .iter()
        .copied()
        .find(|p| p.id() == id)
        .ok_or_else(|| ProcessError::UnknownProcess(id.to_string()))
}

/// Validates and runs a process in the foreground (the CLI's `run`).
pub fn run_to_completion(
    id: &str,
    inputs: &Value,
    observer: &dyn Observer,
) -> Result<Value, ProcessError> {
    find(id)?.prepare(inputs, &Limits::default())?.run(observer)
}
