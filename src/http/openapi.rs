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

/// Links from the 201 of an execution to the job's operations (stateful clients and testers
/// follow them from the `jobID` in the body).
struct JobLinks;

impl Modify for JobLinks {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::link::LinkBuilder;
        use utoipa::openapi::RefOr;
        let Some(item) = openapi
            .paths
            .paths
            .get_mut("/processes/{processId}/execution")
        else {
            return;
        };
        let Some(post) = item.post.as_mut() else {
            return;
        };
        let Some(RefOr::T(created)) = post.responses.responses.get_mut("201") else {
            return;
        };
        for (name, operation, description) in [
            ("GetJobStatus", "get_job", "The job's status"),
            (
                "FollowJob",
                "job_events",
                "The job's status as server-sent events",
            ),
            (
                "GetJobResults",
                "get_results",
                "The job's results, once it is finished",
            ),
            (
                "GetJobInputs",
                "get_inputs",
                "The inputs the job was submitted with",
            ),
            ("DismissJob", "dismiss_job", "Dismisses the job"),
        ] {
            created.links.insert(
                name.into(),
                RefOr::T(
                    LinkBuilder::new()
                        .operation_id(operation)
                        .parameter("jobId", "$response.body#/jobID")
                        .description(description)
                        .build(),
                ),
            );
        }
    }
}

/// A link from a process description to its execution.
struct ExecuteLink;

impl Modify for ExecuteLink {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::link::LinkBuilder;
        use utoipa::openapi::RefOr;
        let Some(get) = openapi
            .paths
            .paths
            .get_mut("/processes/{processId}")
            .and_then(|item| item.get.as_mut())
        else {
            return;
        };
        if let Some(RefOr::T(ok)) = get.responses.responses.get_mut("200") {
            ok.links.insert(
                "ExecuteProcess".into(),
                RefOr::T(
                    LinkBuilder::new()
                        .operation_id("execute")
                        .parameter("processId", "$response.body#/id")
                        .description("Executes this process")
                        .build(),
                ),
            );
        }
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
        landing::Format,
        processes::ResponseMode,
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
        crate::processes::offshore::OffshoreInputs,
        crate::processes::offshore::OffshoreResults,
    )),
    modifiers(&BearerAuth, &JobLinks, &ExecuteLink),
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
