//! What a process is to the CLI and the job service: typed inputs validated by pointer
//! ([`Process::prepare`]), a prepared run ([`Prepared::run`]) that returns the results document,
//! and the errors either may give, as RFC 9457 problems.

use serde_json::Value;

use crate::model::ModelError;
use crate::observe::Observer;
use crate::problem::{FieldError, Problem};
use crate::study::error::{Part, Size};
use crate::study::StudyError;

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
    /// No process has this id (`known` lists those that exist).
    #[error("unknown process {id}")]
    UnknownProcess { id: String, known: String },
    /// The solver failed on valid inputs (no convergence, an ill-posed structure).
    #[error("solver failed: {0}")]
    Solver(#[from] ModelError),
    /// The job was dismissed while running.
    #[error("cancelled")]
    Cancelled,
    /// The solution left the grid at `pointer`: the domain must be widened.
    #[error("{detail}")]
    DomainTooSmall { pointer: String, detail: String },
}

/// Where in a process's inputs each part of its study's problem sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Locus {
    Part(Part),
    Size(Size),
    /// A grid axis, as the engine names it.
    Axis(&'static str),
    /// The grid as a whole (a density that reached its frame).
    Grid,
}

/// The pointers of the onshore processes (`analytic`, `pde`, `monte-carlo`).
pub fn onshore_pointer(locus: Locus) -> String {
    match locus {
        Locus::Part(Part::Structure) => "/inputs/structure/sdof".into(),
        Locus::Part(Part::Mode) => "/inputs/structure/mode".into(),
        Locus::Part(Part::Load) => "/inputs/load".into(),
        Locus::Part(Part::Sections) => "/inputs/sections".into(),
        Locus::Size(Size::Cells) | Locus::Grid => "/inputs/discretisation/grid".into(),
        Locus::Size(Size::TransientWork) => "/inputs/options/transient/times_s".into(),
        Locus::Size(Size::Steps | Size::Records) => "/inputs/discretisation/duration_s".into(),
        Locus::Axis(axis) => format!("/inputs/discretisation/grid/{axis}"),
    }
}

impl ProcessError {
    /// A study's error as the process that posed its problem reports it: each part, size or
    /// axis at its field, found by `at`.
    pub fn from_study(e: StudyError, at: fn(Locus) -> String) -> Self {
        match e {
            StudyError::Model(m) => Self::Solver(m),
            StudyError::Cancelled => Self::Cancelled,
            StudyError::DomainTooSmall(detail) => Self::DomainTooSmall {
                pointer: at(Locus::Grid),
                detail,
            },
            StudyError::Axis { axis, message } => Self::field(at(Locus::Axis(axis)), message),
            StudyError::Limit {
                size,
                limit,
                requested,
                message,
            } => Self::LimitExceeded {
                pointer: at(Locus::Size(size)),
                message,
                limit,
                requested,
            },
            StudyError::Invalid { part, message } => Self::field(at(Locus::Part(part)), message),
        }
    }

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
            Self::DomainTooSmall { pointer, detail } => Self::DomainTooSmall {
                pointer: map(&pointer),
                detail,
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
            Self::UnknownProcess { id, known } => {
                Problem::new("no-such-process", "No such process", 404)
                    .with_detail(format!("no process has id '{id}'; known: {known}"))
            }
            Self::Solver(e) => {
                Problem::new("solver-failed", "Solver failed", 422).with_detail(e.to_string())
            }
            Self::DomainTooSmall { pointer, detail } => {
                Problem::new("domain-too-small", "Grid too small", 422)
                    .with_detail(detail.clone())
                    .with_errors(vec![FieldError::new(pointer.clone(), detail.clone())])
            }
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

/// What a process's `prepare` gives: its run, or why its inputs are refused.
pub type Preparation = Result<Box<dyn Prepared>, ProcessError>;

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
    /// The OpenAPI components of its inputs and results (named schemas with their
    /// dependencies), for the per-process execution path of the document.
    fn components(&self) -> Components {
        Components::default()
    }
    /// Parses and validates `inputs` (the value of the body's `inputs` member). Errors point
    /// into the request body, `/inputs/...`.
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError>;
}

/// A process's named OpenAPI schemas: its inputs and results types and everything they use.
#[derive(Default)]
pub struct Components {
    /// The name of the inputs schema.
    pub inputs: String,
    /// The name of the results schema.
    pub results: String,
    /// Every named schema they need, theirs included.
    pub schemas: Vec<(String, utoipa::openapi::RefOr<utoipa::openapi::Schema>)>,
}

/// The components of a process whose inputs are `I` and results `R`.
pub fn components_of<I: utoipa::ToSchema, R: utoipa::ToSchema>() -> Components {
    let mut schemas = vec![
        (I::name().into_owned(), I::schema()),
        (R::name().into_owned(), R::schema()),
    ];
    I::schemas(&mut schemas);
    R::schemas(&mut schemas);
    Components {
        inputs: I::name().into_owned(),
        results: R::name().into_owned(),
        schemas,
    }
}

/// The results document of a typed outcome, refused as a solver failure when it holds a number
/// that is not finite (JSON has none: it would read `null` where the schema promises a number).
pub fn document<T: serde::Serialize>(results: &T) -> Result<Value, ProcessError> {
    if let Some(pointer) = crate::finite::non_finite(results) {
        return Err(ProcessError::Solver(ModelError::InvalidParameter(format!(
            "the result at {pointer} is not a finite number: the inputs lie outside what the model holds"
        ))));
    }
    Ok(serde_json::to_value(results).expect("results serialise"))
}

/// A results document: the process's id and its study's outcome, flattened.
#[derive(serde::Serialize)]
struct Document<'a, O: serde::Serialize> {
    process: &'a str,
    #[serde(flatten)]
    outcome: O,
}

/// The results document of process `process` from its study's answer, a study error at the
/// field `at` names.
pub fn respond<O: serde::Serialize>(
    process: &str,
    outcome: Result<O, StudyError>,
    at: fn(Locus) -> String,
) -> Result<Value, ProcessError> {
    let outcome = outcome.map_err(|e| ProcessError::from_study(e, at))?;
    document(&Document { process, outcome })
}
