//! The OpenAPI 3.1 document, generated from the handlers and types.

use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
use utoipa::{Modify, OpenApi};

use super::{jobs, landing, processes};

struct BearerAuth;

impl Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

#[derive(OpenApi)]
#[openapi(
    info(
        title = "stochtower",
        description = "Stochastic response of wind-turbine towers as OGC API - Processes: modal, \
                       analytic (random vibration), PDE (cell-to-cell mapping) and Monte Carlo \
                       solvers. Errors are RFC 9457 problem details.",
        license(name = "MIT OR Apache-2.0")
    ),
    paths(
        landing::landing,
        landing::conformance,
        landing::healthz,
        landing::presets,
        processes::list_processes,
        processes::get_process,
        processes::execute,
        jobs::list_jobs,
        jobs::get_job,
        jobs::get_results,
        jobs::get_inputs,
        jobs::job_events,
        jobs::dismiss_job,
    ),
    components(schemas(
        crate::problem::Problem,
        crate::problem::FieldError,
        crate::processes::modal::ModalInputs,
        crate::processes::modal::ModalResults,
        crate::processes::analytic::AnalyticInputs,
        crate::processes::analytic::AnalyticResults,
        crate::processes::ar1_fit::Ar1FitInputs,
        crate::processes::ar1_fit::Ar1FitResults,
        crate::processes::tower_drag::TowerDragInputs,
        crate::processes::tower_drag::TowerDragResults,
        crate::processes::pde::PdeInputs,
        crate::processes::pde::PdeResults,
        crate::processes::monte_carlo::MonteCarloInputs,
        crate::processes::monte_carlo::MonteCarloResults,
    )),
    modifiers(&BearerAuth),
    tags(
        (name = "landing", description = "Landing page, conformance, health"),
        (name = "processes", description = "The solvers and their execution"),
        (name = "jobs", description = "Jobs: status, results, dismissal"),
    )
)]
pub struct ApiDoc;

/// The document as served at `/openapi.json` and committed as `openapi/openapi.json`.
pub fn document() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// Pretty JSON of [`document`], with a trailing newline.
pub fn document_json() -> String {
    let mut s = document().to_pretty_json().unwrap_or_default();
    s.push('\n');
    s
}
