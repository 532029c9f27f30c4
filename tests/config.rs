//! Configuration: defaults, file overlays, refusals, the environment variables of API.md and a
//! clean exit on SIGTERM.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use stochtower::config::{Config, ConfigError};

#[test]
fn defaults_and_overlays() {
    let d = Config::default();
    assert_eq!(d.bind, "127.0.0.1:8080", "loopback by default");
    assert_eq!(d.database, "stochtower.db");
    assert_eq!(d.workers, 0);
    assert!(d.auth_token.is_none());
    assert!(d.effective_workers() >= 1);
    let c = Config::from_overlay("workers = 3\nauth_token = \"t\"\n", "test").unwrap();
    assert_eq!(c.workers, 3);
    assert_eq!(c.auth_token.as_deref(), Some("t"));
    assert_eq!(c.lease_s, d.lease_s, "keys left out keep their defaults");
}

#[test]
fn bad_configurations_are_refused_with_their_origin() {
    for (text, needle) in [
        ("colour = \"red\"", "unknown field"),
        ("workers = -1", "invalid"),
        ("heartbeat_ms = 60000", "heartbeat_ms"),
        ("auth_token = \"\"", "auth_token"),
        ("max_body_bytes = 10", "max_body_bytes"),
    ] {
        match Config::from_overlay(text, "my.toml") {
            Err(ConfigError::Invalid { origin, message }) => {
                assert_eq!(origin, "my.toml");
                assert!(message.contains(needle), "{text}: {message}");
            }
            other => panic!("{text}: {other:?}"),
        }
    }
    assert!(matches!(
        Config::from_file("/nonexistent/stochtower.toml"),
        Err(ConfigError::Read { .. })
    ));
}

#[test]
fn environment_variables_configure_serve_and_sigterm_stops_it_cleanly() {
    let dir = std::env::temp_dir().join(format!("stochtower-env-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("env.db");
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .arg("serve")
        .env("STOCHTOWER_BIND", "127.0.0.1:0")
        .env("STOCHTOWER_DATABASE", &db)
        .env("STOCHTOWER_WORKERS", "1")
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    assert!(
        line.starts_with("stochtower listening on http://127.0.0.1:"),
        "{line}"
    );
    assert!(
        db.exists(),
        "the database named by STOCHTOWER_DATABASE was created"
    );
    let t0 = Instant::now();
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success(), "{status:?}");
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(15),
            "serve did not stop on SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let bad = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(["serve", "--config", "/nonexistent.toml"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("/nonexistent.toml"));
    std::fs::remove_dir_all(&dir).ok();
}
