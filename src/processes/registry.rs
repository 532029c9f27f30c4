//! The processes of the service, in the order `GET /processes` lists them: the CLI, the job
//! service and the OpenAPI document all read this one list.

use serde_json::Value;

use super::process::{Limits, Process, ProcessError};
use crate::observe::Observer;

static PROCESSES: &[&dyn Process] = &[
    &super::modal::ModalProcess,
    &super::analytic::AnalyticProcess,
    &super::ar1_fit::Ar1FitProcess,
    &super::tower_drag::TowerDragProcess,
    &super::pde::PdeProcess,
    &super::monte_carlo::MonteCarloProcess,
    &super::lifetime::LifetimeProcess,
    &super::offshore::OffshoreProcess,
    &super::rotor::RotorProcess,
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
        .ok_or_else(|| ProcessError::UnknownProcess {
            id: id.to_string(),
            known: registry()
                .iter()
                .map(|p| p.id())
                .collect::<Vec<_>>()
                .join(", "),
        })
}

/// Validates and runs a process in the foreground (the CLI's `run`).
pub fn run_to_completion(
    id: &str,
    inputs: &Value,
    observer: &dyn Observer,
) -> Result<Value, ProcessError> {
    find(id)?.prepare(inputs, &Limits::default())?.run(observer)
}
