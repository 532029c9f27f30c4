//! Who is asking: API keys (`auth = "keys"`), the legacy shared token, roles, tenants and the
//! per-key rate limit. The middleware puts a [`Caller`] on every request it lets through;
//! handlers scope what they read and write to it.
//!
//! Keys are looked up by their public prefix and checked against the stored SHA-256 in constant
//! time. Each node caches what it read of a key (found or not) for [`KEY_CACHE`], so a revocation
//! reaches every node within that bound plus one lookup. When a key was last used is gathered in
//! memory and written by a background task every [`TOUCH_EVERY`], never on the request path.

use std::net::{IpAddr, SocketAddr};
use std::sync::atomic::Ordering;
use std::time::Duration;

use axum::extract::{ConnectInfo, Request, State};
use axum::http::{header, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::problem::ApiError;
use super::state::AppState;
use crate::config::AuthMode;
use crate::jobs::keys::{self, Role};
use crate::jobs::record::now_ms;
use crate::jobs::store::DEFAULT_TENANT;
use crate::jobs::JobRecord;
use crate::problem::Problem;

pub use super::keycache::{Auth, KEY_CACHE};

/// How often "last used" is written.
pub const TOUCH_EVERY: Duration = Duration::from_secs(5);

/// The caller of a request.
#[derive(Debug, Clone, PartialEq)]
pub struct Caller {
    pub tenant: String,
    pub role: Role,
    /// The key's public prefix (`None` without keys, or the legacy token).
    pub prefix: Option<String>,
}

impl Caller {
    /// Without keys: the one local user, who sees every job.
    pub fn local() -> Self {
        Self {
            tenant: DEFAULT_TENANT.into(),
            role: Role::Admin,
            prefix: None,
        }
    }

    /// Whether this caller may see `job` (an admin sees every tenant's).
    pub fn owns(&self, job: &JobRecord) -> bool {
        self.role == Role::Admin || job.tenant == self.tenant
    }

    /// The tenant a listing is scoped to (`None`: all, for an admin).
    pub fn scope(&self) -> Option<String> {
        (self.role != Role::Admin).then(|| self.tenant.clone())
    }
}

/// Constant-time equality of two secrets' bytes.
fn same(a: &str, b: &str) -> bool {
    a.len() == b.len()
        && a.bytes()
            .zip(b.bytes())
            .fold(0u8, |acc, (x, y)| acc | (x ^ y))
            == 0
}

/// The routes anyone may read: the landing page, conformance, health (the OpenAPI document,
/// its viewer and the dashboard's assets are outside this middleware).
fn open(path: &str) -> bool {
    matches!(path, "/" | "/conformance" | "/healthz")
}

fn bearer(request: &Request) -> Option<&str> {
    request
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer "))
        .map(str::trim)
}

/// The client's address for logs: the peer's, or the forwarded one when the peer is a trusted
/// proxy.
fn client(state: &AppState, request: &Request) -> String {
    let peer = request
        .extensions()
        .get::<ConnectInfo<SocketAddr>>()
        .map(|c| c.0.ip());
    let trusted = peer.is_some_and(|p| state.service.config.trusted_proxies.contains(&p));
    if trusted {
        if let Some(f) = request
            .headers()
            .get("x-forwarded-for")
            .and_then(|v| v.to_str().ok())
            .and_then(|v| v.rsplit(',').next())
            .and_then(|v| v.trim().parse::<IpAddr>().ok())
        {
            return f.to_string();
        }
    }
    peer.map_or_else(|| "unknown".into(), |p| p.to_string())
}

fn unauthorized(detail: &str) -> Response {
    ApiError::from(Problem::new("unauthorized", "Unauthorized", 401).with_detail(detail))
        .into_response()
}

fn forbidden(detail: String) -> Response {
    ApiError::from(Problem::new("forbidden", "Forbidden", 403).with_detail(detail)).into_response()
}

/// Counts and logs a failed authentication (the key's prefix at most, never the key).
fn failed(state: &AppState, request: &Request, prefix: Option<&str>, why: &str) -> Response {
    let n = state.auth.failures.fetch_add(1, Ordering::Relaxed) + 1;
    tracing::warn!(peer = %client(state, request), prefix = prefix.unwrap_or("-"), failures = n, why, "authentication failed");
    unauthorized(
        "this route needs Authorization: Bearer <key>, a valid key (`stochtower keys create`)",
    )
}

/// The middleware: who is asking, and may they.
pub async fn authenticate(
    State(state): State<AppState>,
    mut request: Request,
    next: Next,
) -> Response {
    let config = &state.service.config;
    let writes = matches!(*request.method(), Method::POST | Method::DELETE);
    if config.auth == AuthMode::None {
        if let (true, Some(token)) = (writes, config.auth_token.as_deref()) {
            if !bearer(&request).is_some_and(|g| same(g, token)) {
                return failed(&state, &request, None, "legacy token");
            }
        }
        request.extensions_mut().insert(Caller::local());
        return next.run(request).await;
    }
    if open(request.uri().path()) {
        return next.run(request).await;
    }
    let Some(given) = bearer(&request).map(str::to_string) else {
        return failed(&state, &request, None, "no key");
    };
    let caller = if config
        .auth_token
        .as_deref()
        .is_some_and(|t| same(&given, t))
    {
        Caller {
            tenant: DEFAULT_TENANT.into(),
            role: Role::Admin,
            prefix: Some("auth_token".into()),
        }
    } else {
        let Some(prefix) = keys::prefix_of(&given) else {
            return failed(&state, &request, None, "malformed key");
        };
        let record = match state.auth.lookup(&state.service.store, prefix).await {
            Ok(r) => r,
            Err(e) => return ApiError::from(e).into_response(),
        };
        let now = now_ms();
        let Some(record) = record.filter(|r| {
            keys::matches(&given, &r.hash)
                && r.revoked_ms.is_none()
                && r.expires_ms.map_or(true, |e| e > now)
        }) else {
            return failed(
                &state,
                &request,
                Some(prefix),
                "unknown, revoked or expired key",
            );
        };
        let Some(role) = Role::parse(&record.role) else {
            return failed(&state, &request, Some(prefix), "key with an unknown role");
        };
        state.auth.note_use(&record.prefix, now);
        Caller {
            tenant: record.tenant.clone(),
            role,
            prefix: Some(record.prefix.clone()),
        }
    };
    let limits = config.limits(&caller.tenant);
    let bucket = caller.prefix.as_deref().unwrap_or("auth_token");
    if let Err(wait) = state
        .auth
        .take_token(bucket, limits.rate_per_s, limits.burst)
    {
        return ApiError::from(
            Problem::new("rate-limited", "Too many requests", 429)
                .with_detail(format!(
                    "this key may make {} requests per second on this node (burst {}); retry in {wait} s",
                    limits.rate_per_s, limits.burst
                ))
                .with_retry_after(wait),
        )
        .into_response();
    }
    if writes && caller.role == Role::Read {
        return forbidden(format!(
            "a read key of tenant {} cannot submit or dismiss jobs: use a submit key",
            caller.tenant
        ));
    }
    request.extensions_mut().insert(caller);
    next.run(request).await
}

/// Writes "last used" every [`TOUCH_EVERY`] until the service stops.
pub fn spawn_touch(state: AppState) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let mut shutdown = state.service.shutdown.subscribe();
        let mut tick = tokio::time::interval(TOUCH_EVERY);
        loop {
            let stop = tokio::select! {
                _ = tick.tick() => false,
                _ = shutdown.changed() => true,
            };
            let used = state.auth.take_used();
            if let Err(e) = state.service.store.touch_keys(&used).await {
                tracing::warn!(error = %e, "recording when keys were last used");
            }
            if stop || *shutdown.borrow() {
                return;
            }
        }
    })
}

/// Who a request's key is.
#[derive(Debug, serde::Serialize, utoipa::ToSchema)]
pub struct WhoAmI {
    /// `none` or `keys`.
    pub auth: &'static str,
    pub tenant: String,
    /// `read`, `submit` or `admin` (without keys, the local user: `admin`).
    pub role: &'static str,
    /// The key's public prefix.
    pub prefix: Option<String>,
}

/// The caller: the service's authentication mode and the key's tenant and role (the
/// dashboard shows them).
#[utoipa::path(get, path = "/whoami", tag = "landing",
    responses((status = 200, body = WhoAmI)))]
pub async fn whoami(
    State(state): State<AppState>,
    axum::Extension(caller): axum::Extension<Caller>,
) -> axum::Json<WhoAmI> {
    axum::Json(WhoAmI {
        auth: match state.service.config.auth {
            AuthMode::None => "none",
            AuthMode::Keys => "keys",
        },
        tenant: caller.tenant,
        role: caller.role.as_str(),
        prefix: caller.prefix,
    })
}
