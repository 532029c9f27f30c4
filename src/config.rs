//! Service configuration: `config/default.toml` compiled in, overlaid by a file, the
//! environment and flags (in that order of precedence, flags last).

use serde::{Deserialize, Serialize};

/// The defaults, as shipped.
pub const DEFAULT_TOML: &str = include_str!("../config/default.toml");

/// Settings of `stochtower serve` and `stochtower worker`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub bind: String,
    /// A SQLite path (or `sqlite://PATH`), or a `postgres://` URL.
    pub database: String,
    /// Solver workers; `None` is one per core, `Some(0)` none (an API-only node).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub workers: Option<usize>,
    /// This node's name in leases and statusInfo; `None` is the host name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub node_name: Option<String>,
    /// Finished jobs older than this are deleted with their results; 0 keeps them.
    pub retention_days: f64,
    /// Where `stochtower worker` answers `GET /healthz`; `None`: no port at all.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub health_bind: Option<String>,
    pub max_body_bytes: usize,
    pub max_json_depth: usize,
    pub max_queued_jobs: u64,
    pub lease_s: u64,
    pub heartbeat_ms: u64,
    pub progress_interval_ms: u64,
    pub poll_interval_ms: u64,
    /// How often an event stream re-reads its job besides the change events.
    pub follow_poll_ms: u64,
    pub sync_timeout_s: u64,
    pub shutdown_grace_s: u64,
    pub max_attempts: i64,
    pub memory_budget_bytes: u64,
    /// The nice value of the solver threads (0–19; Linux, where it is per thread): above the
    /// request path's 0, so that the HTTP runtime and the store's writes are scheduled first
    /// while the workers use every core. 0 leaves them at the process's.
    pub solver_nice: i32,
    /// Legacy: with `auth = "none"`, POST and DELETE need `Authorization: Bearer <token>`;
    /// with `auth = "keys"`, one more admin key (tenant `default`).
    #[serde(default, skip_serializing)]
    pub auth_token: Option<String>,
    /// `none` (loopback use, the default) or `keys`: every route but the landing page,
    /// conformance, health, the OpenAPI document and the dashboard's assets needs an API key.
    #[serde(default)]
    pub auth: AuthMode,
    /// Per tenant (with keys): most queued + running jobs; 0 is no limit.
    pub quota_active_jobs: u64,
    /// Per tenant (with keys): stored result bytes past which submissions are refused; 0 is no
    /// limit.
    pub quota_result_bytes: u64,
    /// Per key and node: requests per second (a token bucket); 0 is no limit.
    pub rate_limit_per_s: f64,
    /// Per key and node: the bucket's size.
    pub rate_limit_burst: u32,
    /// Peers whose `X-Forwarded-For` names the client (a TLS-terminating proxy); others' is
    /// ignored.
    #[serde(default)]
    pub trusted_proxies: Vec<std::net::IpAddr>,
    /// Overrides per tenant: `[tenants.NAME]` with any of the four limits above.
    #[serde(default)]
    pub tenants: std::collections::BTreeMap<String, TenantLimits>,
}

/// How requests are authenticated.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AuthMode {
    #[default]
    None,
    Keys,
}

/// One tenant's limits, each overriding the default of the same name.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TenantLimits {
    pub quota_active_jobs: Option<u64>,
    pub quota_result_bytes: Option<u64>,
    pub rate_limit_per_s: Option<f64>,
    pub rate_limit_burst: Option<u32>,
}

/// The limits that apply to one tenant (`u64::MAX` / infinite: none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    pub active_jobs: u64,
    pub result_bytes: u64,
    pub rate_per_s: f64,
    pub burst: u32,
}

/// Why a configuration could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("invalid configuration {origin}: {message}")]
    Invalid { origin: String, message: String },
}

impl Default for Config {
    fn default() -> Self {
        toml::from_str(DEFAULT_TOML).expect("config/default.toml is valid")
    }
}

impl Config {
    /// The defaults overlaid by the TOML text `overlay` (any subset of keys).
    pub fn from_overlay(overlay: &str, origin: &str) -> Result<Self, ConfigError> {
        let invalid = |e: toml::de::Error| ConfigError::Invalid {
            origin: origin.to_string(),
            message: e.to_string(),
        };
        let mut base: toml::Table = toml::from_str(DEFAULT_TOML).map_err(invalid)?;
        let over: toml::Table = toml::from_str(overlay).map_err(invalid)?;
        for (k, v) in over {
            base.insert(k, v);
        }
        let config: Config = base.try_into().map_err(invalid)?;
        config.check(origin)?;
        Ok(config)
    }

    /// Reads `path` as an overlay of the defaults.
    pub fn from_file(path: &str) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.into(),
            source,
        })?;
        Self::from_overlay(&text, path)
    }

    /// Worker count: as set, or one per core.
    pub fn effective_workers(&self) -> usize {
        self.workers.unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
    }

    /// This node's name: as configured, else the host name.
    pub fn node(&self) -> String {
        self.node_name.clone().unwrap_or_else(host_name)
    }

    /// The retention as a duration; `None` keeps finished jobs forever.
    pub fn retention(&self) -> Option<std::time::Duration> {
        (self.retention_days > 0.0)
            .then(|| std::time::Duration::from_secs_f64(self.retention_days * 86_400.0))
    }

    /// The limits of `tenant`: its overrides, else the defaults (0 is no limit).
    pub fn limits(&self, tenant: &str) -> Limits {
        let t = self.tenants.get(tenant).cloned().unwrap_or_default();
        let unlimited = |v: u64| if v == 0 { u64::MAX } else { v };
        let rate = t.rate_limit_per_s.unwrap_or(self.rate_limit_per_s);
        Limits {
            active_jobs: unlimited(t.quota_active_jobs.unwrap_or(self.quota_active_jobs)),
            result_bytes: unlimited(t.quota_result_bytes.unwrap_or(self.quota_result_bytes)),
            rate_per_s: if rate == 0.0 { f64::INFINITY } else { rate },
            burst: t.rate_limit_burst.unwrap_or(self.rate_limit_burst),
        }
    }

    /// Why `serve` must not start on these settings: a non-loopback address with `auth =
    /// "none"` (anyone who reaches it reads and submits every job) unless `allowed`.
    pub fn exposure(&self, allowed: bool) -> Option<String> {
        use std::net::ToSocketAddrs;
        if self.auth != AuthMode::None || allowed {
            return None;
        }
        let loopback = self
            .bind
            .to_socket_addrs()
            .map(|mut a| a.all(|a| a.ip().is_loopback()))
            .unwrap_or(false);
        (!loopback).then(|| {
            format!(
                "bind {} is not a loopback address and auth is \"none\": set auth = \"keys\" (README, Deployment) or pass --allow-unauthenticated",
                self.bind
            )
        })
    }

    /// Rejects settings that cannot work.
    pub fn check(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |message: &str| {
            Err(ConfigError::Invalid {
                origin: origin.to_string(),
                message: message.to_string(),
            })
        };
        if self.lease_s == 0 || self.heartbeat_ms == 0 || self.heartbeat_ms >= self.lease_s * 1000 {
            return bad("heartbeat_ms must be positive and shorter than lease_s");
        }
        if self.max_body_bytes < 1024 {
            return bad("max_body_bytes must be at least 1024");
        }
        if self.poll_interval_ms == 0 || self.follow_poll_ms == 0 {
            return bad("poll_interval_ms and follow_poll_ms must be positive");
        }
        if self.max_attempts < 1 {
            return bad("max_attempts must be at least 1");
        }
        if !(0..=19).contains(&self.solver_nice) {
            return bad("solver_nice must be from 0 (the process's priority) to 19");
        }
        if self.workers.is_some_and(|w| w > 1024) {
            return bad("workers must be at most 1024");
        }
        if let Some(node) = &self.node_name {
            if node.is_empty()
                || node.len() > 64
                || !node
                    .bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b"-_.:".contains(&b))
            {
                return bad("node_name must be 1-64 characters of letters, digits and - _ . :");
            }
        }
        if !(self.retention_days.is_finite() && (0.0..=36_500.0).contains(&self.retention_days)) {
            return bad("retention_days must be from 0 (keep forever) to 36500");
        }
        if self.auth_token.as_deref() == Some("") {
            return bad("auth_token must not be empty (leave it out to disable auth)");
        }
        let rate_ok = |r: f64| r.is_finite() && (0.0..=1e6).contains(&r);
        if !rate_ok(self.rate_limit_per_s) || self.rate_limit_burst == 0 {
            return bad(
                "rate_limit_per_s must be from 0 (no limit) to 1e6 and rate_limit_burst at least 1",
            );
        }
        for (name, t) in &self.tenants {
            if !valid_tenant(name) {
                return bad("tenant names ([tenants.NAME]) must be 1-64 letters, digits and - _ .");
            }
            if t.rate_limit_per_s.is_some_and(|r| !rate_ok(r)) || t.rate_limit_burst == Some(0) {
                return bad("a tenant's rate_limit_per_s must be from 0 to 1e6 and its rate_limit_burst at least 1");
            }
        }
        Ok(())
    }
}

/// A tenant's name: 1–64 letters, digits and `-_.`.
pub fn valid_tenant(t: &str) -> bool {
    !t.is_empty()
        && t.len() <= 64
        && t.bytes()
            .all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b))
}

/// The machine's host name (a container's is its id), for node names.
pub fn host_name() -> String {
    std::env::var("HOSTNAME")
        .ok()
        .or_else(|| std::fs::read_to_string("/proc/sys/kernel/hostname").ok())
        .or_else(|| std::fs::read_to_string("/etc/hostname").ok())
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .map(|h| {
            h.chars()
                .map(|c| {
                    if c.is_ascii_alphanumeric() || "-_.:".contains(c) {
                        c
                    } else {
                        '-'
                    }
                })
                .take(64)
                .collect()
        })
        .unwrap_or_else(|| "localhost".into())
}
