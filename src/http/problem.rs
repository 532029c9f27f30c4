//! Problem details as HTTP responses (`application/problem+json`).

use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

use crate::jobs::service::SubmitError;
use crate::jobs::StoreError;
use crate::problem::Problem;
use crate::processes::ProcessError;

/// The error type of every handler: a boxed problem document.
#[derive(Debug)]
pub struct ApiError(pub Box<Problem>);

impl From<Problem> for ApiError {
    fn from(p: Problem) -> Self {
        Self(Box::new(p))
    }
}

impl From<ProcessError> for ApiError {
    fn from(e: ProcessError) -> Self {
        e.to_problem().into()
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        // Logged once here, where it is handled; the client sees no internal text.
        tracing::error!(error = %e, "store");
        Problem::new("storage-unavailable", "Storage unavailable", 503)
            .with_detail("the job store could not be reached; try again")
            .into()
    }
}

impl From<SubmitError> for ApiError {
    fn from(e: SubmitError) -> Self {
        match e {
            SubmitError::QueueFull { queued, limit } => {
                let mut p = Problem::new("queue-full", "Queue full", 503).with_detail(format!(
                    "{queued} jobs are waiting, the limit is {limit}; retry later"
                ));
                p.limit = Some(limit as f64);
                p.into()
            }
            SubmitError::ActiveQuota { limit, .. } => {
                let mut p = Problem::new("quota-active-jobs", "Quota of active jobs reached", 429)
                    .with_detail(format!("{e}; retry when some have finished"))
                    .with_retry_after(10);
                p.limit = Some(limit as f64);
                p.into()
            }
            SubmitError::ResultBytesQuota { limit, .. } => {
                let mut p =
                    Problem::new("quota-result-bytes", "Quota of stored results reached", 429)
                        .with_detail(e.to_string())
                        .with_retry_after(60);
                p.limit = Some(limit as f64);
                p.into()
            }
            SubmitError::Store(s) => s.into(),
        }
    }
}

/// A problem response with the right status and media type.
pub fn problem_response(problem: &Problem) -> Response {
    let status = StatusCode::from_u16(problem.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    let body = serde_json::to_vec(problem).unwrap_or_default();
    let mut response = (status, body).into_response();
    let headers = response.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/problem+json"),
    );
    if problem.problem_type == "/problems/queue-full" {
        headers.insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
    }
    if let Some(s) = problem.retry_after_s {
        headers.insert(header::RETRY_AFTER, HeaderValue::from(s));
    }
    if problem.status == 401 {
        headers.insert(
            header::WWW_AUTHENTICATE,
            HeaderValue::from_static("Bearer realm=\"stochtower\""),
        );
    }
    response
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        problem_response(&self.0)
    }
}

/// 404 for any path the service does not have.
pub async fn not_found(uri: axum::http::Uri) -> ApiError {
    Problem::new("not-found", "Not found", 404)
        .with_detail(format!("no resource at {}", uri.path()))
        .with_instance(uri.path().to_string())
        .into()
}

/// 405 for a known path with another method.
pub async fn method_not_allowed(method: axum::http::Method, uri: axum::http::Uri) -> ApiError {
    Problem::new("method-not-allowed", "Method not allowed", 405)
        .with_detail(format!("{method} is not supported on {}", uri.path()))
        .with_instance(uri.path().to_string())
        .into()
}
