//! Who is asking: API keys (`auth = "keys"`), the legacy shared token, roles, tenants and the
//! per-key rate limit. The middleware puts a [`Caller`] on every request it lets through;
//! handlers scope what they read and write to it.
//!
//! Keys are looked up by their public prefix and checked against the stored SHA-256 in constant
//! time. Each node caches what it read of a key (found or not) for [`KEY_CACHE`], so a revocation
//! reaches every node within that bound plus one lookup. When a key was last used is gathered in
//! memory and written by a background task every [`TOUCH_EVERY`], never on the request path.

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use axum::extract::{ConnectInfo, Request, State};
use axum::http::{header, Method};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::problem::ApiError;
use super::state::AppState;
use crate::config::AuthMode;
use crate::jobs::keys::{self, Role};
use crate::jobs::record::now_ms;
use crate::jobs::store::{KeyRecord, DEFAULT_TENANT};
use crate::jobs::JobRecord;
use crate::problem::Problem;

/// How long a node trusts what it read of a key: the bound on a revocation's reach.
pub const KEY_CACHE: Duration = Duration::from_secs(2);
/// How often "last used" is written.
pub const TOUCH_EVERY: Duration = Duration::from_secs(5);
/// Most cached lookups (found or not) before the cache is cleared.
const MAX_CACHED: usize = 100_000;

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

struct Bucket {
    tokens: f64,
    at: Instant,
}

/// A node's authentication state.
#[derive(Default)]
pub struct Auth {
    cache: Mutex<HashMap<String, (Option<KeyRecord>, Instant)>>,
    buckets: Mutex<HashMap<String, Bucket>>,
    used: Mutex<HashMap<String, i64>>,
    /// Failed authentications since start.
    pub failures: AtomicU64,
}

impl Auth {
    /// Takes what was used since the last call, for the store.
    pub fn take_used(&self) -> Vec<(String, i64)> {
        std::mem::take(&mut *self.used.lock().expect("used"))
            .into_iter()
            .collect()
    }

    /// One token of `prefix`'s bucket; `Err(seconds)` until the next when it is empty.
    fn take_token(&self, prefix: &str, rate: f64, burst: u32) -> Result<(), u64> {
        if rate.is_infinite() {
            return Ok(());
        }
        let now = Instant::now();
        let mut buckets = self.buckets.lock().expect("buckets");
        if buckets.len() > MAX_CACHED {
            buckets.clear();
        }
        let b = buckets.entry(prefix.to_string()).or_insert(Bucket {
            tokens: f64::from(burst),
            at: now,
        });
        b.tokens = (b.tokens + now.duration_since(b.at).as_secs_f64() * rate).min(f64::from(burst));
        b.at = now;
        if b.tokens >= 1.0 {
            b.tokens -= 1.0;
            Ok(())
        } else {
            Err(((1.0 - b.tokens) / rate).ceil().max(1.0) as u64)
        }
    }

    /// The key of `prefix`, from the cache while it is fresh.
    async fn lookup(
        &self,
        state: &AppState,
        prefix: &str,
    ) -> Result<Option<KeyRecord>, crate::jobs::StoreError> {
        if let Some((rec, at)) = self.cache.lock().expect("cache").get(prefix) {
            if at.elapsed() < KEY_CACHE {
                return Ok(rec.clone());
            }
        }
        let rec = state.service.store.find_key(prefix).await?;
        let mut cache = self.cache.lock().expect("cache");
        if cache.len() > MAX_CACHED {
            cache.clear();
        }
        cache.insert(prefix.to_string(), (rec.clone(), Instant::now()));
        Ok(rec)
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
        let record = match state.auth.lookup(&state, prefix).await {
            Ok(r) => r,
            Err(e) => return ApiError::from(e).into_response(),
        };
        let now = now_ms();
        let Some(record) = record.filter(|r| {
            keys::matches(&given, &r.hash)
                && r.revoked_ms.is_none()
                && r.expires_ms.is_none_or(|e| e > now)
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
        state
            .auth
            .used
            .lock()
            .expect("used")
            .insert(record.prefix.clone(), now);
        Caller {
            tenant: record.tenant,
            role,
            prefix: Some(record.prefix),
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
