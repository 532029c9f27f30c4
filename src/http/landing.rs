//! `/` (content-negotiated landing page or dashboard), `/conformance`, `/healthz`.

use axum::extract::{RawQuery, State};
use axum::http::{header, HeaderMap};
use axum::response::{Html, IntoResponse, Response};
use axum::Json;
use serde::{Deserialize, Serialize};
use utoipa::{IntoParams, ToSchema};

use super::problem::ApiError;
use super::state::AppState;
use crate::problem::Problem;

/// A link of an OGC resource.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Link {
    pub href: String,
    pub rel: String,
    #[serde(rename = "type", skip_serializing_if = "Option::is_none")]
    pub media_type: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub title: Option<String>,
}

impl Link {
    pub fn new(href: impl Into<String>, rel: &str, media_type: &str, title: &str) -> Self {
        Self {
            href: href.into(),
            rel: rel.into(),
            media_type: Some(media_type.into()),
            title: Some(title.into()),
        }
    }
}

/// The OGC API landing page.
#[derive(Debug, Serialize, ToSchema)]
pub struct LandingPage {
    pub title: String,
    pub description: String,
    pub links: Vec<Link>,
}

/// `f=json` or `f=html`.
#[derive(Debug, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct FormatQuery {
    /// `json` or `html`; without it, the `Accept` header decides.
    #[param(value_type = Format, inline, required = false)]
    pub f: Option<String>,
}

/// The representations of the landing page.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Json,
    Html,
}

/// Whether the client wants HTML: `?f=html`, or an `Accept` header that names `text/html`
/// before any JSON type. `*/*` (OWSLib, curl) gets JSON.
fn wants_html(headers: &HeaderMap, f: Option<&str>) -> Result<bool, ApiError> {
    match f {
        Some("html") => return Ok(true),
        Some("json") => return Ok(false),
        Some(other) => {
            return Err(Problem::new("invalid-parameter", "Invalid parameter", 400)
                .with_detail(format!("f must be json or html, got '{other}'"))
                .into())
        }
        None => {}
    }
    let accept = headers
        .get(header::ACCEPT)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("");
    for range in accept.split(',') {
        let media = range
            .split(';')
            .next()
            .unwrap_or("")
            .trim()
            .to_ascii_lowercase();
        match media.as_str() {
            "text/html" | "application/xhtml+xml" => return Ok(true),
            "application/json" | "*/*" | "application/*" => return Ok(false),
            _ => {}
        }
    }
    Ok(false)
}

/// Landing page (JSON) or dashboard (HTML).
#[utoipa::path(get, path = "/", tag = "landing", params(FormatQuery),
    responses((status = 200, description = "JSON landing page, or the dashboard as HTML",
                content((LandingPage = "application/json"), (String = "text/html"))),
              (status = 400, description = "`f` is neither json nor html, or given twice", body = Problem, content_type = "application/problem+json")))]
pub async fn landing(headers: HeaderMap, RawQuery(raw): RawQuery) -> Result<Response, ApiError> {
    let mut f: Option<String> = None;
    for (key, value) in form_urlencoded::parse(raw.unwrap_or_default().as_bytes()) {
        if key == "f" {
            if f.is_some() {
                return Err(Problem::new("invalid-parameter", "Invalid parameter", 400)
                    .with_detail("f is given more than once")
                    .into());
            }
            f = Some(value.into_owned());
        }
    }
    if wants_html(&headers, f.as_deref())? {
        return Ok(Html(crate::dashboard::INDEX_HTML).into_response());
    }
    let links = vec![
        Link::new("/", "self", "application/json", "This document"),
        Link::new("/?f=html", "alternate", "text/html", "The dashboard"),
        Link::new(
            "/openapi.json",
            "service-desc",
            "application/vnd.oai.openapi+json;version=3.1",
            "The API definition",
        ),
        Link::new(
            "/api-docs/",
            "service-doc",
            "text/html",
            "The API documentation",
        ),
        Link::new(
            "/conformance",
            "http://www.opengis.net/def/rel/ogc/1.0/conformance",
            "application/json",
            "OGC conformance classes implemented",
        ),
        Link::new(
            "/processes",
            "http://www.opengis.net/def/rel/ogc/1.0/processes",
            "application/json",
            "The processes",
        ),
        Link::new(
            "/jobs",
            "http://www.opengis.net/def/rel/ogc/1.0/job-list",
            "application/json",
            "The jobs",
        ),
    ];
    Ok(Json(LandingPage {
        title: "stochtower".into(),
        description: "Stochastic response of wind-turbine towers: modal, analytic, PDE and \
                      Monte Carlo solvers as OGC API - Processes"
            .into(),
        links,
    })
    .into_response())
}

/// OGC conformance declaration.
#[derive(Debug, Serialize, ToSchema)]
pub struct Conformance {
    #[serde(rename = "conformsTo")]
    pub conforms_to: Vec<String>,
}

/// The conformance classes of OGC API – Processes Part 1 this service implements.
pub const CONFORMANCE_CLASSES: &[&str] = &[
    "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/core",
    "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/json",
    "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/oas30",
    "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/job-list",
    "http://www.opengis.net/spec/ogcapi-processes-1/1.0/conf/dismiss",
];

#[utoipa::path(get, path = "/conformance", tag = "landing",
    responses((status = 200, body = Conformance)))]
pub async fn conformance() -> Json<Conformance> {
    Json(Conformance {
        conforms_to: CONFORMANCE_CLASSES.iter().map(|s| s.to_string()).collect(),
    })
}

/// Liveness and a glance at the queue.
#[derive(Debug, Serialize, ToSchema)]
pub struct Health {
    pub status: String,
    pub queued_jobs: u64,
    pub running_jobs_here: usize,
    pub workers: usize,
    /// This node's name (as in leases and statusInfo).
    pub node: String,
    /// `sqlite` or `postgres`.
    pub database: String,
}

#[utoipa::path(get, path = "/healthz", tag = "landing",
    responses((status = 200, body = Health), (status = 503, body = Problem, content_type = "application/problem+json")))]
pub async fn healthz(State(state): State<AppState>) -> Result<Json<Health>, ApiError> {
    let queued = state.service.store.queued_count().await?;
    Ok(Json(Health {
        status: "ok".into(),
        queued_jobs: queued,
        running_jobs_here: state.service.running_here(),
        workers: state.service.config.effective_workers(),
        node: state.service.node.clone(),
        database: state.service.store.backend_name().into(),
    }))
}

/// Built-in presets: the towers, the thesis' IEC class B load cases, the rotors and OpenFAST's
/// steady states of the NREL 5-MW rotor (rigid turbine) to compare the `rotor` process with.
#[derive(Debug, Serialize, ToSchema)]
pub struct Presets {
    pub towers: Vec<String>,
    #[schema(value_type = Vec<Object>)]
    pub load_cases_iec_class_b: Vec<crate::model::presets::LoadCase>,
    pub rotors: Vec<String>,
    pub openfast_nrel5mw_rigid: crate::processes::rotor::OpenFastRigid,
}

#[utoipa::path(get, path = "/presets", tag = "landing",
    responses((status = 200, body = Presets)))]
pub async fn presets() -> Json<Presets> {
    Json(Presets {
        towers: crate::model::presets::TOWER_PRESETS
            .iter()
            .map(|s| s.to_string())
            .collect(),
        load_cases_iec_class_b: crate::model::presets::iec_class_b_load_cases().to_vec(),
        rotors: vec!["nrel5mw".into()],
        openfast_nrel5mw_rigid: crate::processes::rotor::openfast_rigid().clone(),
    })
}
