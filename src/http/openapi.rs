//! The OpenAPI 3.1 document, generated from the handlers and types.

use serde_json::{json, Value};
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
        super::auth::whoami,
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
        super::auth::WhoAmI,
        landing::Format,
        processes::ResponseMode,
        crate::problem::Problem,
        crate::problem::FieldError,
        processes::ExecuteRequest,
    )),
    modifiers(&BearerAuth, &JobLinks, &ExecuteLink),
    tags(
        (name = "landing", description = "Landing page, conformance, health"),
        (name = "processes", description = "The solvers and their execution"),
        (name = "jobs", description = "Jobs: status, results, dismissal"),
    )
)]
pub struct ApiDoc;

/// The document as served at `/openapi.json` and committed as `openapi/openapi.json`: the
/// handlers' paths, and for every process of the registry its own execution path with its
/// inputs' and results' schemas.
pub fn document() -> Value {
    let mut doc = serde_json::to_value(ApiDoc::openapi()).expect("the document serialises");
    add_process_paths(&mut doc);
    add_security(&mut doc);
    doc
}

/// Every operation but the open ones (landing, conformance, health) takes the bearer key: none
/// on a service with `auth = "none"` (`{}`), a key with `auth = "keys"`; each says its 401, 429
/// and, where it writes, 403 (a read key).
fn add_security(doc: &mut Value) {
    let problem = |description: &str| {
        json!({"description": description, "content": {"application/problem+json": {
            "schema": {"$ref": "#/components/schemas/Problem"}}}})
    };
    let Some(paths) = doc["paths"].as_object_mut() else {
        return;
    };
    for (path, item) in paths.iter_mut() {
        if matches!(path.as_str(), "/" | "/conformance" | "/healthz") {
            continue;
        }
        let Some(item) = item.as_object_mut() else {
            continue;
        };
        for (method, op) in item.iter_mut() {
            op["security"] = json!([{}, {"bearer": []}]);
            let responses = &mut op["responses"];
            responses["401"] = problem("No key, or an unknown, revoked or expired one (`auth = \"keys\"`); `WWW-Authenticate: Bearer`");
            responses["429"] =
                problem("The key's rate limit on this node, or its tenant's quota (`Retry-After`)");
            if method == "post" || method == "delete" {
                responses["403"] = problem("A read key cannot submit or dismiss");
            }
        }
    }
}

/// The templated execution path, the generic one for clients that name the process.
const EXECUTE: &str = "/processes/{processId}/execution";

/// The operation id of a process's own execution path: `execute_{id}`, `-` as `_`.
pub fn execute_operation_id(process_id: &str) -> String {
    format!("execute_{}", process_id.replace('-', "_"))
}

/// A literal `/processes/{id}/execution` per process of the registry: the templated operation
/// with the process's inputs as the body's `inputs` and its results as the 200 answer, every
/// schema they use among the components.
fn add_process_paths(doc: &mut Value) {
    let template = doc["paths"][EXECUTE]["post"].clone();
    let request = doc["components"]["schemas"]["ExecuteRequest"].clone();
    for process in crate::processes::registry() {
        let c = process.components();
        let schemas = doc["components"]["schemas"]
            .as_object_mut()
            .expect("components.schemas is an object");
        for (name, schema) in c.schemas {
            let mut schema = serde_json::to_value(schema).expect("a schema serialises");
            crate::processes::input::refine(&name, &mut schema);
            schemas.entry(name).or_insert(schema);
        }
        let reference = |name: &str| json!({"$ref": format!("#/components/schemas/{name}")});
        let mut body = request.clone();
        body["properties"]["inputs"] = reference(&c.inputs);
        body["description"] = json!(format!("Executes process `{}`.", process.id()));
        let mut op = template.clone();
        op["operationId"] = json!(execute_operation_id(process.id()));
        op["summary"] = json!(process.title());
        op["description"] = json!(process.description());
        if let Some(parameters) = op["parameters"].as_array_mut() {
            parameters.retain(|p| p["in"] != "path");
        }
        op["requestBody"]["content"]["application/json"]["schema"] = body;
        op["responses"]["200"]["content"]["application/json"]["schema"] = reference(&c.results);
        let path = format!("/processes/{}/execution", process.id());
        doc["paths"][path] = json!({ "post": op });
    }
}

/// Pretty JSON of [`document`], with a trailing newline.
pub fn document_json() -> String {
    let mut s = serde_json::to_string_pretty(&document()).unwrap_or_default();
    s.push('\n');
    s
}
