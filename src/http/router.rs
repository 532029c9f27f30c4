//! The service's routes and their middleware: one router for the API and the dashboard, one
//! for a worker node's health port.

use std::time::Duration;

use axum::extract::{DefaultBodyLimit, Request};
use axum::middleware;
use axum::routing::get;
use axum::Router;
use tower_http::request_id::{MakeRequestUuid, PropagateRequestIdLayer, SetRequestIdLayer};
use tower_http::trace::TraceLayer;
use utoipa_swagger_ui::SwaggerUi;

use super::state::AppState;
use super::{jobs, landing, openapi, problem, processes};

/// A worker node's health port: `GET /healthz` only.
pub fn health_router(state: AppState) -> Router {
    Router::new()
        .route("/healthz", get(landing::healthz))
        .fallback(problem::not_found)
        .with_state(state)
}

/// The whole service as a router, so tests drive it in-process or on a real port.
pub fn router(state: AppState) -> Router {
    let api = Router::new()
        .route("/", get(landing::landing))
        .route("/conformance", get(landing::conformance))
        .route("/healthz", get(landing::healthz))
        .route("/presets", get(landing::presets))
        .route("/whoami", get(super::auth::whoami))
        .route("/processes", get(processes::list_processes))
        .route("/processes/{process_id}", get(processes::get_process))
        .route(
            "/processes/{process_id}/execution",
            axum::routing::post(processes::execute).layer(DefaultBodyLimit::disable()),
        )
        .route("/jobs", get(jobs::list_jobs))
        .route(
            "/jobs/{job_id}",
            get(jobs::get_job).delete(jobs::dismiss_job),
        )
        .route("/jobs/{job_id}/results", get(jobs::get_results))
        .route("/jobs/{job_id}/inputs", get(jobs::get_inputs))
        .route("/jobs/{job_id}/events", get(jobs::job_events))
        .method_not_allowed_fallback(problem::method_not_allowed)
        .route_layer(middleware::from_fn_with_state(
            state.clone(),
            super::auth::authenticate,
        ))
        .with_state(state);
    api.merge(crate::dashboard::router())
        .merge(SwaggerUi::new("/api-docs").external_url_unchecked("/openapi.json", openapi::document()))
        .fallback(problem::not_found)
        .layer(
            TraceLayer::new_for_http().make_span_with(|req: &Request| {
                let request_id = req
                    .headers()
                    .get("x-request-id")
                    .and_then(|v| v.to_str().ok())
                    .unwrap_or("");
                tracing::info_span!("request", method = %req.method(), path = %req.uri().path(), request_id)
            }),
        )
        .layer(PropagateRequestIdLayer::x_request_id())
        .layer(SetRequestIdLayer::x_request_id(MakeRequestUuid))
        .layer(tower_http::timeout::TimeoutLayer::with_status_code(
            axum::http::StatusCode::REQUEST_TIMEOUT,
            Duration::from_secs(120),
        ))
}
