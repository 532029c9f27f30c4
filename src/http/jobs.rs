//! `/jobs`: the job list, status, results and dismissal (OGC API – Processes job-list and
//! dismiss classes).

use axum::extract::{Path, RawQuery, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Extension;
use axum::Json;
use serde::Serialize;
use utoipa::ToSchema;

use super::auth::Caller;
use super::landing::Link;
use super::problem::{problem_response, ApiError};
use super::state::AppState;
use crate::jobs::record::rfc3339;
use crate::jobs::{JobRecord, JobStatus, ListFilter};
use crate::problem::{FieldError, Problem};

/// Default and largest page size of `GET /jobs`.
pub const DEFAULT_PAGE: u32 = 100;
pub const MAX_PAGE: u32 = 1000;

/// OGC statusInfo.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StatusInfo {
    #[serde(rename = "jobID")]
    pub job_id: String,
    #[serde(rename = "processID")]
    pub process_id: String,
    /// Always `process`.
    #[serde(rename = "type")]
    pub kind: String,
    pub status: JobStatus,
    pub message: Option<String>,
    /// 0–100.
    pub progress: u8,
    pub created: String,
    pub started: Option<String>,
    pub finished: Option<String>,
    pub updated: String,
    /// Times the job was claimed by a worker (more than 1 after a restart).
    pub attempts: i64,
    /// The node whose worker runs or ran the job (absent while it has not been claimed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub node: Option<String>,
    /// Size of the stored results document, bytes (successful jobs).
    #[serde(rename = "resultBytes", skip_serializing_if = "Option::is_none")]
    pub result_bytes: Option<i64>,
    pub links: Vec<Link>,
}

impl StatusInfo {
    pub fn from_record(job: &JobRecord) -> Self {
        let mut links = vec![Link::new(
            format!("/jobs/{}", job.id),
            "self",
            "application/json",
            "This job's status",
        )];
        if job.status == JobStatus::Successful || job.status == JobStatus::Failed {
            links.push(Link::new(
                format!("/jobs/{}/results", job.id),
                "http://www.opengis.net/def/rel/ogc/1.0/results",
                "application/json",
                "The job's results",
            ));
        }
        Self {
            job_id: job.id.clone(),
            process_id: job.process_id.clone(),
            kind: "process".into(),
            status: job.status,
            message: job.message.clone(),
            progress: job.progress,
            created: rfc3339(job.created_ms),
            started: job.started_ms.map(rfc3339),
            finished: job.finished_ms.map(rfc3339),
            updated: rfc3339(job.updated_ms),
            attempts: job.attempts,
            node: job.node.clone(),
            result_bytes: job.result_bytes,
            links,
        }
    }
}

/// `GET /jobs`.
#[derive(Debug, Serialize, ToSchema)]
pub struct JobList {
    pub jobs: Vec<StatusInfo>,
    pub links: Vec<Link>,
    #[serde(rename = "numberMatched")]
    pub number_matched: u64,
    #[serde(rename = "numberReturned")]
    pub number_returned: usize,
}

fn bad_parameter(name: &str, message: String) -> ApiError {
    Problem::new("invalid-parameter", "Invalid query parameter", 400)
        .with_detail(format!("{name}: {message}"))
        .with_errors(vec![FieldError::new(format!("/{name}"), message)])
        .into()
}

fn parse_filter(raw: Option<&str>) -> Result<ListFilter, ApiError> {
    let mut filter = ListFilter {
        limit: DEFAULT_PAGE,
        ..Default::default()
    };
    for (key, value) in form_urlencoded::parse(raw.unwrap_or("").as_bytes()) {
        match key.as_ref() {
            "status" => {
                for s in value.split(',').filter(|s| !s.is_empty()) {
                    let status = JobStatus::parse(s).ok_or_else(|| {
                        bad_parameter(
                            "status",
                            format!("'{s}' is not one of accepted, running, successful, failed, dismissed"),
                        )
                    })?;
                    filter.statuses.push(status);
                }
            }
            "processID" | "processId" | "process_id" => filter
                .process_ids
                .extend(value.split(',').filter(|s| !s.is_empty()).map(String::from)),
            "limit" => {
                filter.limit = value
                    .parse::<u32>()
                    .ok()
                    .filter(|l| (1..=MAX_PAGE).contains(l))
                    .ok_or_else(|| {
                        bad_parameter(
                            "limit",
                            format!("must be an integer from 1 to {MAX_PAGE}, got '{value}'"),
                        )
                    })?
            }
            "offset" => {
                filter.offset = value
                    .parse::<u64>()
                    .ok()
                    .filter(|&o| o <= i64::MAX as u64)
                    .ok_or_else(|| {
                        bad_parameter(
                            "offset",
                            format!("must be an integer from 0 to {}, got '{value}'", i64::MAX),
                        )
                    })?
            }
            "f" if value == "json" => {}
            other => {
                return Err(bad_parameter(
                    other,
                    "unknown parameter; known: status, processID, limit, offset".into(),
                ))
            }
        }
    }
    Ok(filter)
}

fn page_link(filter: &ListFilter, offset: u64, rel: &str) -> Link {
    let mut q = form_urlencoded::Serializer::new(String::new());
    if !filter.statuses.is_empty() {
        let s: Vec<&str> = filter.statuses.iter().map(|s| s.as_str()).collect();
        q.append_pair("status", &s.join(","));
    }
    if !filter.process_ids.is_empty() {
        q.append_pair("processID", &filter.process_ids.join(","));
    }
    q.append_pair("limit", &filter.limit.to_string());
    q.append_pair("offset", &offset.to_string());
    Link::new(
        format!("/jobs?{}", q.finish()),
        rel,
        "application/json",
        rel,
    )
}

/// The jobs, newest first.
#[utoipa::path(get, path = "/jobs", tag = "jobs",
    params(
        ("status" = Option<String>, Query, description = "Comma-separated or repeated statuses",
            pattern = r"^(accepted|running|successful|failed|dismissed)?(,(accepted|running|successful|failed|dismissed)?)*$"),
        ("processID" = Option<String>, Query, description = "Comma-separated or repeated process ids"),
        ("limit" = Option<u32>, Query, description = "Page size, 1-1000 (default 100)", minimum = 1, maximum = 1000),
        ("offset" = Option<u64>, Query, description = "Jobs to skip", minimum = 0, maximum = 9223372036854775807_u64),
    ),
    responses((status = 200, body = JobList, headers(("ETag" = String, description = "weak validator; send If-None-Match"))),
              (status = 304, description = "Not modified since the ETag sent"),
              (status = 400, body = Problem, content_type = "application/problem+json")))]
pub async fn list_jobs(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    headers: axum::http::HeaderMap,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let mut filter = parse_filter(raw.as_deref())?;
    filter.tenant = caller.scope();
    let (jobs, matched) = state.service.store.list(&filter).await?;
    let mut links = vec![page_link(&filter, filter.offset, "self")];
    if filter.offset + (jobs.len() as u64) < matched {
        links.push(page_link(
            &filter,
            filter.offset + u64::from(filter.limit),
            "next",
        ));
    }
    if filter.offset > 0 {
        links.push(page_link(
            &filter,
            filter.offset.saturating_sub(u64::from(filter.limit)),
            "prev",
        ));
    }
    Ok(with_etag(
        &headers,
        &JobList {
            number_returned: jobs.len(),
            jobs: jobs.iter().map(StatusInfo::from_record).collect(),
            links,
            number_matched: matched,
        },
    ))
}

/// The job `id` if `caller` may see it; another tenant's job is "no such job", exactly as an
/// unknown id (nothing says it exists).
pub async fn owned_job(state: &AppState, caller: &Caller, id: &str) -> Result<JobRecord, ApiError> {
    state
        .service
        .store
        .get(id)
        .await?
        .filter(|j| caller.owns(j))
        .ok_or_else(|| no_such_job(id))
}

pub fn no_such_job(id: &str) -> ApiError {
    Problem::new("no-such-job", "No such job", 404)
        .with_detail(format!("there is no job '{id}'"))
        .with_instance(format!("/jobs/{id}"))
        .into()
}

/// One job's status.
#[utoipa::path(get, path = "/jobs/{jobId}", tag = "jobs",
    params(("jobId" = String, Path, description = "The job id")),
    responses((status = 200, body = StatusInfo, headers(("ETag" = String, description = "weak validator; send If-None-Match"))),
              (status = 304, description = "Not modified since the ETag sent"),
              (status = 404, body = Problem, content_type = "application/problem+json")))]
pub async fn get_job(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    headers: axum::http::HeaderMap,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = owned_job(&state, &caller, &id).await?;
    Ok(with_etag(&headers, &StatusInfo::from_record(&job)))
}

/// The results document of a successful job; the failure's problem of a failed one.
#[utoipa::path(get, path = "/jobs/{jobId}/results", tag = "jobs",
    params(("jobId" = String, Path, description = "The job id")),
    responses((status = 200, description = "The process's results document", body = Object),
              (status = 404, description = "No such job, or `result-not-ready`", body = Problem, content_type = "application/problem+json"),
              (status = 410, description = "The job was dismissed", body = Problem, content_type = "application/problem+json"),
              (status = 422, description = "The job failed: its problem", body = Problem, content_type = "application/problem+json")))]
pub async fn get_results(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = owned_job(&state, &caller, &id).await?;
    results_response(&state, &job).await
}

/// The response for a job's results, by its status.
pub async fn results_response(state: &AppState, job: &JobRecord) -> Result<Response, ApiError> {
    let instance = format!("/jobs/{}/results", job.id);
    match job.status {
        JobStatus::Successful => {
            let doc = state
                .service
                .store
                .results(&job.id)
                .await?
                .ok_or_else(|| no_such_job(&job.id))?;
            let mut response = (StatusCode::OK, doc).into_response();
            response.headers_mut().insert(
                header::CONTENT_TYPE,
                HeaderValue::from_static("application/json"),
            );
            Ok(response)
        }
        JobStatus::Failed => {
            let problem = job
                .error
                .as_deref()
                .and_then(|e| serde_json::from_str::<Problem>(e).ok())
                .unwrap_or_else(|| Problem::new("job-failed", "Job failed", 500))
                .with_instance(instance);
            Ok(problem_response(&problem))
        }
        JobStatus::Dismissed => Err(Problem::new("dismissed", "Job dismissed", 410)
            .with_detail("the job was dismissed; it has no results")
            .with_instance(instance)
            .into()),
        JobStatus::Accepted | JobStatus::Running => {
            Err(Problem::new("result-not-ready", "Result not ready", 404)
                .with_detail(format!(
                    "the job is {}; poll /jobs/{}",
                    job.status.as_str(),
                    job.id
                ))
                .with_instance(instance)
                .into())
        }
    }
}

/// Server-sent events: the job's statusInfo now and after every change (`event: status`), until
/// it is successful, failed or dismissed; comments keep the connection alive.
#[utoipa::path(get, path = "/jobs/{jobId}/events", tag = "jobs",
    params(("jobId" = String, Path, description = "The job id")),
    responses((status = 200, description = "text/event-stream of statusInfo documents", content_type = "text/event-stream"),
              (status = 404, body = Problem, content_type = "application/problem+json")))]
pub async fn job_events(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    use axum::response::sse::{Event, KeepAlive, Sse};
    use tokio::sync::broadcast::error::RecvError;
    let receiver = state.service.events.subscribe();
    let job = owned_job(&state, &caller, &id).await?;
    let event = |job: &JobRecord| {
        Event::default()
            .event("status")
            .json_data(StatusInfo::from_record(job))
            .unwrap_or_default()
    };
    let first = event(&job);
    let done = job.status.is_terminal();
    // (receiver, last statusInfo sent, finished?, first event pending). Besides the events, the
    // job is re-read every `follow_poll_ms`: a job run by a process on the same SQLite file, or
    // changed while PostgreSQL's announcements were interrupted, is still followed.
    let last = serde_json::to_string(&StatusInfo::from_record(&job)).unwrap_or_default();
    let stream = futures_util::stream::unfold(
        (receiver, last, done, Some(first)),
        move |(mut rx, last, finished, pending)| {
            let state = state.clone();
            let id = id.clone();
            async move {
                if let Some(e) = pending {
                    return Some((
                        Ok::<_, std::convert::Infallible>(e),
                        (rx, last, finished, None),
                    ));
                }
                if finished {
                    return None;
                }
                let mut poll = tokio::time::interval(std::time::Duration::from_millis(
                    state.service.config.follow_poll_ms.max(1),
                ));
                poll.tick().await;
                loop {
                    let reread = tokio::select! {
                        ev = rx.recv() => match ev {
                            Ok(ev) => ev.job_id == id || ev.job_id.is_empty(),
                            Err(RecvError::Lagged(_)) => true,
                            Err(RecvError::Closed) => return None,
                        },
                        _ = poll.tick() => true,
                    };
                    if !reread {
                        continue;
                    }
                    // A store error (database down): keep following; the next poll retries.
                    let Ok(found) = state.service.store.get(&id).await else {
                        continue;
                    };
                    let job = found?;
                    let info =
                        serde_json::to_string(&StatusInfo::from_record(&job)).unwrap_or_default();
                    if info == last {
                        continue;
                    }
                    let terminal = job.status.is_terminal();
                    return Some((Ok(event(&job)), (rx, info, terminal, None)));
                }
            }
        },
    );
    Ok(Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response())
}

/// The inputs a job was submitted with; a dismissed job keeps them (with its status), so it can be
/// sent again.
#[utoipa::path(get, path = "/jobs/{jobId}/inputs", tag = "jobs",
    params(("jobId" = String, Path, description = "The job id")),
    responses((status = 200, description = "The execute request's `inputs`", body = Object),
              (status = 404, body = Problem, content_type = "application/problem+json")))]
pub async fn get_inputs(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let job = owned_job(&state, &caller, &id).await?;
    let mut response = (StatusCode::OK, job.inputs).into_response();
    response.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    Ok(response)
}

/// A JSON response with a weak ETag of its body; `304 Not Modified` when the client's
/// `If-None-Match` already names it (cheap polling for the dashboard).
pub fn with_etag<T: Serialize>(headers: &axum::http::HeaderMap, value: &T) -> Response {
    use std::hash::{Hash, Hasher};
    let body = serde_json::to_vec(value).unwrap_or_default();
    let mut hasher = std::collections::hash_map::DefaultHasher::new();
    body.hash(&mut hasher);
    let tag = format!("W/\"{:016x}\"", hasher.finish());
    let matches = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|t| t.trim() == tag));
    let mut response = if matches {
        StatusCode::NOT_MODIFIED.into_response()
    } else {
        let mut r = (StatusCode::OK, body).into_response();
        r.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("application/json"),
        );
        r
    };
    if let Ok(v) = HeaderValue::from_str(&tag) {
        response.headers_mut().insert(header::ETAG, v);
    }
    response
}

/// Dismisses a job: a queued one never runs, a running one stops within about a second, a
/// finished one loses its results (then 410). Its status and inputs stay readable.
#[utoipa::path(delete, path = "/jobs/{jobId}", tag = "jobs",
    params(("jobId" = String, Path, description = "The job id")),
    responses((status = 200, body = StatusInfo),
              (status = 401, body = Problem, content_type = "application/problem+json"),
              (status = 404, body = Problem, content_type = "application/problem+json")),
    security((), ("bearer" = [])))]
pub async fn dismiss_job(
    State(state): State<AppState>,
    Extension(caller): Extension<Caller>,
    Path(id): Path<String>,
) -> Result<Json<StatusInfo>, ApiError> {
    owned_job(&state, &caller, &id).await?;
    let job = state
        .service
        .dismiss(&id)
        .await?
        .ok_or_else(|| no_such_job(&id))?;
    Ok(Json(StatusInfo::from_record(&job)))
}
