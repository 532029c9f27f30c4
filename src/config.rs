//! Service configuration: `config/default.toml` compiled in, overlaid by a file, the
//! environment and flags (in that order of precedence, flags last).

use serde::{Deserialize, Serialize};

/// The defaults, as shipped.
pub const DEFAULT_TOML: &str = include_str!("../config/default.toml");

/// Settings of `stochtower serve`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub bind: String,
    pub database: String,
    pub workers: usize,
    pub max_body_bytes: usize,
    pub max_json_depth: usize,
    pub max_queued_jobs: u64,
    pub lease_s: u64,
    pub heartbeat_ms: u64,
    pub progress_interval_ms: u64,
    pub poll_interval_ms: u64,
    pub sync_timeout_s: u64,
    pub shutdown_grace_s: u64,
    pub max_attempts: i64,
    pub memory_budget_bytes: u64,
    #[serde(default, skip_serializing)]
    pub auth_token: Option<String>,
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

    /// Worker count with 0 meaning one per core.
    pub fn effective_workers(&self) -> usize {
        if self.workers == 0 {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        } else {
            self.workers
        }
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
        if self.max_attempts < 1 {
            return bad("max_attempts must be at least 1");
        }
        if self.workers > 1024 {
            return bad("workers must be at most 1024");
        }
        if self.auth_token.as_deref() == Some("") {
            return bad("auth_token must not be empty (leave it out to disable auth)");
        }
        Ok(())
    }
}
