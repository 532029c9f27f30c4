//! `/processes`: the solvers, their descriptions, and execution (sync or async).

use std::time::Duration;

use axum::body::{to_bytes, Body};
use axum::extract::{Path, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use serde::Serialize;
use serde_json::{json, Map, Value};
use tokio::sync::broadcast::error::RecvError;
use utoipa::ToSchema;

use super::jobs::{results_response, StatusInfo};
use super::landing::Link;
use super::problem::ApiError;
use super::state::AppState;
use crate::jobs::JobStatus;
use crate::problem::{FieldError, Problem};
use crate::processes::input::inline_refs;
use crate::processes::{self, Limits, Process};

/// One entry of `GET /processes`.
#[derive(Debug, Serialize, ToSchema)]
pub struct ProcessSummary {
    pub id: String,
    pub title: String,
    pub description: String,
    pub version: String,
    #[serde(rename = "jobControlOptions")]
    pub job_control_options: Vec<String>,
    #[serde(rename = "outputTransmission")]
    pub output_transmission: Vec<String>,
    pub links: Vec<Link>,
}

/// `GET /processes`.
#[derive(Debug, Serialize, ToSchema)]
pub struct ProcessList {
    pub processes: Vec<ProcessSummary>,
    pub links: Vec<Link>,
}

fn summary(p: &dyn Process) -> ProcessSummary {
    ProcessSummary {
        id: p.id().into(),
        title: p.title().into(),
        description: p.description().into(),
        version: env!("CARGO_PKG_VERSION").into(),
        job_control_options: vec![
            "sync-execute".into(),
            "async-execute".into(),
            "dismiss".into(),
        ],
        output_transmission: vec!["value".into()],
        links: vec![
            Link::new(
                format!("/processes/{}", p.id()),
                "self",
                "application/json",
                "Process description",
            ),
            Link::new(
                format!("/processes/{}/execution", p.id()),
                "http://www.opengis.net/def/rel/ogc/1.0/execute",
                "application/json",
                "Execute",
            ),
        ],
    }
}

#[utoipa::path(get, path = "/processes", tag = "processes",
    responses((status = 200, body = ProcessList)))]
pub async fn list_processes() -> Json<ProcessList> {
    Json(ProcessList {
        processes: processes::registry().iter().map(|p| summary(*p)).collect(),
        links: vec![Link::new(
            "/processes",
            "self",
            "application/json",
            "The processes",
        )],
    })
}

/// The OGC process description: the summary, each input with its JSON Schema (references
/// inlined), the results document's schema, and the whole inputs schema with `$defs`.
pub fn describe(p: &dyn Process) -> Value {
    let inputs_schema = p.inputs_schema();
    let outputs_schema = p.outputs_schema();
    let empty = Map::new();
    let defs = inputs_schema["$defs"].as_object().unwrap_or(&empty);
    let required: Vec<&str> = inputs_schema["required"]
        .as_array()
        .map(|r| r.iter().filter_map(Value::as_str).collect())
        .unwrap_or_default();
    let mut inputs = Map::new();
    if let Some(props) = inputs_schema["properties"].as_object() {
        for (name, schema) in props {
            let inlined = inline_refs(schema, defs);
            inputs.insert(
                name.clone(),
                json!({
                    "title": name,
                    "description": inlined.get("description").cloned().unwrap_or(Value::Null),
                    "schema": inlined,
                    "minOccurs": if required.contains(&name.as_str()) { 1 } else { 0 },
                    "maxOccurs": 1,
                }),
            );
        }
    }
    let out_defs = outputs_schema["$defs"].as_object().unwrap_or(&empty);
    let mut doc = serde_json::to_value(summary(p)).unwrap_or(Value::Null);
    doc["inputs"] = Value::Object(inputs);
    doc["outputs"] = json!({
        "results": {
            "title": "Results document",
            "schema": inline_refs(&outputs_schema, out_defs),
        }
    });
    doc["inputsSchema"] = inputs_schema;
    doc
}

#[utoipa::path(get, path = "/processes/{processId}", tag = "processes",
    params(("processId" = String, Path, description = "modal, analytic, ar1-fit, tower-drag, ...")),
    responses((status = 200, description = "OGC process description with the JSON Schema of inputs and outputs", body = Object),
              (status = 404, body = Problem, content_type = "application/problem+json")))]
pub async fn get_process(Path(id): Path<String>) -> Result<Json<Value>, ApiError> {
    let p = processes::find(&id)?;
    Ok(Json(describe(p)))
}

/// What the client asked for with `Prefer`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Preference {
    Async,
    Sync(Option<u64>),
    Unspecified,
}

fn preference(headers: &HeaderMap) -> Preference {
    let mut pref = Preference::Unspecified;
    for value in headers.get_all("prefer") {
        let Ok(text) = value.to_str() else { continue };
        for token in text
            .split([',', ';'])
            .map(|t| t.trim().to_ascii_lowercase())
        {
            if token == "respond-async" {
                return Preference::Async;
            } else if token == "respond-sync" {
                pref = Preference::Sync(None);
            } else if let Some(secs) = token.strip_prefix("wait=") {
                pref = Preference::Sync(secs.trim().parse().ok());
            }
        }
    }
    pref
}

fn json_depth(v: &Value) -> usize {
    match v {
        Value::Array(a) => 1 + a.iter().map(json_depth).max().unwrap_or(0),
        Value::Object(o) => 1 + o.values().map(json_depth).max().unwrap_or(0),
        _ => 0,
    }
}

/// A `pde` transient may start from an earlier job's stationary PDF, named by id: the job's
/// `joint_pdf` replaces the reference before validation, so the stored inputs are
/// self-contained and a re-run does not depend on the other job still existing.
async fn resolve_job_references(
    state: &AppState,
    caller: &super::auth::Caller,
    process_id: &str,
    mut inputs: Value,
) -> Result<Value, ApiError> {
    const POINTER: &str = "/inputs/options/transient/start/job";
    let Some(id) = inputs
        .pointer("/options/transient/start/job")
        .and_then(Value::as_str)
        .map(str::to_string)
    else {
        return Ok(inputs);
    };
    if process_id != "pde" {
        return Ok(inputs);
    }
    let refuse =
        |message: String| -> ApiError { processes::ProcessError::field(POINTER, message).into() };
    let job = state
        .service
        .store
        .get(&id)
        .await?
        .filter(|j| caller.owns(j))
        .ok_or_else(|| refuse(format!("no job {id}")))?;
    if job.status != JobStatus::Successful {
        return Err(refuse(format!(
            "job {id} is {}, not successful",
            job.status.as_str()
        )));
    }
    let document = state
        .service
        .store
        .results(&id)
        .await?
        .ok_or_else(|| refuse(format!("job {id} has no results")))?;
    let results: Value = serde_json::from_str(&document)
        .map_err(|_| refuse(format!("job {id}'s results cannot be read")))?;
    let joint = &results["joint_pdf"];
    if !joint["density"].is_array() {
        return Err(refuse(format!(
            "job {id} ({}) has no joint_pdf",
            job.process_id
        )));
    }
    let pdf = serde_json::json!({"pdf": {
        "x_m": joint["x_m"], "v_m_per_s": joint["v_m_per_s"], "density": joint["density"]}});
    if let Some(start) = inputs.pointer_mut("/options/transient/start") {
        *start = pdf;
    }
    Ok(inputs)
}

/// Reads and checks an execute request body: size, media type, JSON, depth, shape.
async fn read_execute_body(
    state: &AppState,
    headers: &HeaderMap,
    body: Body,
) -> Result<Value, ApiError> {
    let limit = state.service.config.max_body_bytes;
    let too_large = |size: Option<u64>| -> ApiError {
        let mut p = Problem::new("payload-too-large", "Payload too large", 413)
            .with_detail(format!("the body exceeds the limit of {limit} bytes"));
        p.limit = Some(limit as f64);
        p.requested = size.map(|s| s as f64);
        p.into()
    };
    if let Some(len) = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.parse::<u64>().ok())
    {
        if len > limit as u64 {
            return Err(too_large(Some(len)));
        }
    }
    if let Some(ct) = headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
    {
        let media = ct
            .split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_ascii_lowercase();
        if !(media == "application/json" || media.ends_with("+json") || media.is_empty()) {
            return Err(
                Problem::new("unsupported-media-type", "Unsupported media type", 415)
                    .with_detail(format!("send application/json, not {media}"))
                    .into(),
            );
        }
    }
    let bytes = to_bytes(body, limit).await.map_err(|_| too_large(None))?;
    let value: Value = serde_json::from_slice(&bytes).map_err(|e| {
        ApiError::from(
            Problem::new("malformed-json", "Malformed JSON", 400)
                .with_detail(format!("the body is not valid JSON: {e}")),
        )
    })?;
    let max_depth = state.service.config.max_json_depth;
    let depth = json_depth(&value);
    if depth > max_depth {
        let mut p = Problem::new("json-too-deep", "JSON nested too deeply", 400).with_detail(
            format!("the body nests {depth} levels; the limit is {max_depth}"),
        );
        p.limit = Some(max_depth as f64);
        p.requested = Some(depth as f64);
        return Err(p.into());
    }
    let Value::Object(map) = value else {
        return Err(invalid(vec![FieldError::new(
            "",
            "the body must be a JSON object with `inputs`",
        )]));
    };
    let mut errors = Vec::new();
    for key in map.keys() {
        if !matches!(
            key.as_str(),
            "inputs" | "outputs" | "response" | "subscriber"
        ) {
            errors.push(FieldError::new(
                format!("/{}", crate::processes::input::escape_token(key)),
                "unknown member; an execute request has inputs, outputs, response, subscriber",
            ));
        }
    }
    // `outputs` and `subscriber` are accepted and ignored, but only in their documented shape.
    for member in ["outputs", "subscriber"] {
        if map
            .get(member)
            .is_some_and(|v| !v.is_null() && !v.is_object())
        {
            errors.push(FieldError::new(
                format!("/{member}"),
                "must be an object (or null): it is accepted and ignored",
            ));
        }
    }
    if map.get("inputs").is_some_and(|v| !v.is_object()) {
        errors.push(FieldError::new("/inputs", "must be an object"));
    }
    if let Some(r) = map.get("response").filter(|r| !r.is_null()) {
        if r != "document" && r != "raw" {
            errors.push(FieldError::new(
                "/response",
                "must be \"document\" or \"raw\"",
            ));
        }
    }
    if !errors.is_empty() {
        return Err(invalid(errors));
    }
    Ok(map.get("inputs").cloned().unwrap_or_else(|| json!({})))
}

fn invalid(errors: Vec<FieldError>) -> ApiError {
    crate::processes::ProcessError::InvalidInputs(errors).into()
}

fn with_location(mut response: Response, job_id: &str, applied: &'static str) -> Response {
    let headers = response.headers_mut();
    if let Ok(v) = HeaderValue::from_str(&format!("/jobs/{job_id}")) {
        headers.insert(header::LOCATION, v);
    }
    headers.insert("preference-applied", HeaderValue::from_static(applied));
    response
}

/// Validates the inputs, stores the job and answers async (201 + Location + statusInfo) or,
/// when asked for or when the process is quick, waits and answers 200 with the results.
#[utoipa::path(post, path = "/processes/{processId}/execution", tag = "processes",
    params(("processId" = String, Path, description = "The process id"),
           ("Prefer" = Option<String>, Header, description = "respond-async, respond-sync or wait=N")),
    request_body(content = ExecuteRequest, content_type = "application/json"),
    responses((status = 200, description = "Synchronous: the results document", body = Object),
              (status = 201, description = "Asynchronous: the job was created", body = StatusInfo,
               headers(("Location" = String, description = "/jobs/{jobId}"))),
              (status = 400, body = Problem, content_type = "application/problem+json"),
              (status = 401, body = Problem, content_type = "application/problem+json"),
              (status = 404, body = Problem, content_type = "application/problem+json"),
              (status = 413, body = Problem, content_type = "application/problem+json"),
              (status = 422, description = "Invalid inputs, each by JSON pointer", body = Problem, content_type = "application/problem+json"),
              (status = 503, description = "Queue full (Retry-After)", body = Problem, content_type = "application/problem+json")),
    security((), ("bearer" = [])))]
pub async fn execute(
    State(state): State<AppState>,
    axum::Extension(caller): axum::Extension<super::auth::Caller>,
    Path(process_id): Path<String>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let process = processes::find(&process_id)?;
    let inputs = read_execute_body(&state, &headers, body).await?;
    let limits = Limits {
        memory_budget_bytes: state.service.config.memory_budget_bytes,
    };
    let inputs = resolve_job_references(&state, &caller, &process_id, inputs).await?;
    // Validation solves nothing but may analyse the structure and put the load's law on its
    // grid (milliseconds): off the async runtime. Nothing is stored for a rejected request.
    let checked = inputs.clone();
    let quick = tokio::task::spawn_blocking(move || {
        process.prepare(&checked, &limits).map(|p| p.is_quick())
    })
    .await
    .map_err(|e| {
        tracing::error!(error = %e, "validation task");
        ApiError::from(
            Problem::new("internal", "Internal error", 500)
                .with_detail("validating the inputs failed unexpectedly"),
        )
    })??;
    let pref = preference(&headers);
    let wait = match pref {
        Preference::Async => None,
        Preference::Sync(secs) => Some(secs.unwrap_or(u64::MAX)),
        Preference::Unspecified if quick => Some(u64::MAX),
        Preference::Unspecified => None,
    }
    .map(|s| Duration::from_secs(s.min(state.service.config.sync_timeout_s)));
    let mut events = state.service.events.subscribe();
    let inputs_text = serde_json::to_string(&inputs).unwrap_or_default();
    let job = state
        .service
        .submit(process.id(), &inputs_text, &caller.tenant)
        .await?;
    let async_answer = |job: &crate::jobs::JobRecord| {
        let response = (StatusCode::CREATED, Json(StatusInfo::from_record(job))).into_response();
        with_location(response, &job.id, "respond-async")
    };
    let Some(wait) = wait else {
        return Ok(async_answer(&job));
    };
    let deadline = tokio::time::Instant::now() + wait;
    // Besides the events, the job is re-read every half second: another process may run it
    // (API-only nodes, several processes on one SQLite file).
    let mut poll = tokio::time::interval(Duration::from_millis(500));
    poll.tick().await;
    loop {
        let reread = tokio::select! {
            _ = tokio::time::sleep_until(deadline) => break,
            ev = events.recv() => match ev {
                Ok(ev) if ev.job_id == job.id && ev.status.is_terminal() => break,
                Ok(ev) => ev.job_id.is_empty(),
                Err(RecvError::Lagged(_)) => true,
                Err(RecvError::Closed) => break,
            },
            _ = poll.tick() => true,
        };
        if reread {
            let now = state.service.store.get(&job.id).await?;
            if now.is_some_and(|j| j.status.is_terminal()) {
                break;
            }
        }
    }
    let current = state.service.store.get(&job.id).await?.unwrap_or(job);
    if current.status == JobStatus::Accepted || current.status == JobStatus::Running {
        return Ok(async_answer(&current));
    }
    let response = results_response(&state, &current)
        .await
        .unwrap_or_else(|e| e.into_response());
    Ok(with_location(response, &current.id, "respond-sync"))
}

/// An OGC execute request.
#[derive(Debug, Serialize, ToSchema)]
pub struct ExecuteRequest {
    /// The process's inputs: see `GET /processes/{processId}` for their schema.
    #[schema(value_type = Object)]
    pub inputs: Value,
    /// Accepted and ignored: every process returns one results document.
    #[schema(value_type = Option<Object>)]
    pub outputs: Option<Value>,
    /// `document` (default) or `raw`: both return the results document.
    #[schema(value_type = Option<ResponseMode>)]
    pub response: Option<String>,
}

/// The `response` member of an execute request.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum ResponseMode {
    Document,
    Raw,
}
