//! Configuration: defaults, file overlays, refusals, the environment variables of API.md and a
//! clean exit on SIGTERM.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use stochtower::config::{Config, ConfigError};

#[test]
fn defaults_and_overlays() {
    let d = Config::default();
    assert_eq!(d.bind, "127.0.0.1:8080", "loopback by default");
    assert_eq!(d.database, "stochtower.db");
    assert_eq!(d.workers, None, "one worker per core unless set");
    assert!(d.auth_token.is_none());
    assert_eq!(
        d.effective_workers(),
        std::thread::available_parallelism().unwrap().get()
    );
    assert_eq!(
        d.retention(),
        None,
        "finished jobs are kept unless a retention is set"
    );
    let c = Config::from_overlay("workers = 3\nauth_token = \"t\"\n", "test").unwrap();
    assert_eq!(c.workers, Some(3));
    let api_only = Config::from_overlay("workers = 0\nretention_days = 0.5\n", "test").unwrap();
    assert_eq!(
        api_only.effective_workers(),
        0,
        "workers = 0 is an API-only node"
    );
    assert_eq!(api_only.retention(), Some(Duration::from_secs(43_200)));
    assert_eq!(c.auth_token.as_deref(), Some("t"));
    assert_eq!(c.lease_s, d.lease_s, "keys left out keep their defaults");
    assert_eq!(d.follow_poll_ms, 1000);
    // The smallest interval is accepted.
    assert_eq!(
        Config::from_overlay("follow_poll_ms = 1\n", "test")
            .unwrap()
            .follow_poll_ms,
        1
    );
}

#[test]
fn bad_configurations_are_refused_with_their_origin() {
    for (text, needle) in [
        ("colour = \"red\"", "unknown field"),
        ("workers = -1", "invalid"),
        ("heartbeat_ms = 60000", "heartbeat_ms"),
        ("auth_token = \"\"", "auth_token"),
        ("max_body_bytes = 10", "max_body_bytes"),
        ("retention_days = -1", "retention_days"),
        ("node_name = \"a b\"", "node_name"),
        ("node_name = \"\"", "node_name"),
        ("follow_poll_ms = 0", "follow_poll_ms"),
        ("poll_interval_ms = 0", "poll_interval_ms"),
        ("solver_nice = 20", "solver_nice"),
        ("solver_nice = -1", "solver_nice"),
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
    let (mut child, addr) = spawn_serve(
        &[],
        &[
            ("STOCHTOWER_BIND", Path::new("127.0.0.1:0")),
            ("STOCHTOWER_DATABASE", &db),
            ("STOCHTOWER_WORKERS", Path::new("1")),
        ],
    );
    assert!(addr.starts_with("127.0.0.1:"), "{addr}");
    let (status, _) = http(&addr, "GET", "/", None);
    assert_eq!(status, 200);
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

/// Spawns `stochtower serve` with `args` and `env`, returns the child and its address.
fn spawn_serve(args: &[&str], env: &[(&str, &Path)]) -> (std::process::Child, String) {
    spawn_node("serve", args, env)
}

/// `stochtower SUB ARGS…` and the address its first line of output names.
fn spawn_node(sub: &str, args: &[&str], env: &[(&str, &Path)]) -> (std::process::Child, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_stochtower"));
    cmd.arg(sub).args(args).env("RUST_LOG", "warn");
    for key in [
        "STOCHTOWER_BIND",
        "STOCHTOWER_DATABASE",
        "STOCHTOWER_WORKERS",
        "STOCHTOWER_NODE",
        "STOCHTOWER_HEALTH_BIND",
    ] {
        cmd.env_remove(key);
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .rsplit("//")
        .next()
        .unwrap_or_else(|| panic!("no address in {line:?}"))
        .to_string();
    (child, addr)
}

/// One blocking HTTP/1.1 exchange; returns (status, body).
fn http(addr: &str, method: &str, path: &str, body: Option<&str>) -> (u16, String) {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(addr).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(30)))
        .unwrap();
    let body = body.unwrap_or("");
    write!(
        stream,
        "{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\nContent-Type: application/json\r\nPrefer: respond-async\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut raw = String::new();
    stream.read_to_string(&mut raw).unwrap();
    let status = raw.split(' ').nth(1).unwrap().parse().unwrap();
    let body = raw.split("\r\n\r\n").nth(1).unwrap_or("").to_string();
    (status, body)
}

fn stop(mut child: std::process::Child) {
    Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    child.wait().unwrap();
}

/// A valid `--config FILE` is loaded (a key only the file sets takes effect), and each layer
/// overrides the one before: file ← environment ← flags.
#[test]
fn config_file_environment_and_flags_apply_in_that_order() {
    let dir = std::env::temp_dir().join(format!("stochtower-layers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (file_db, env_db, flag_db) = (dir.join("file.db"), dir.join("env.db"), dir.join("flag.db"));
    let config = dir.join("stochtower.toml");
    std::fs::write(
        &config,
        format!(
            "bind = \"127.0.0.1:0\"\nworkers = 3\nmax_queued_jobs = 0\ndatabase = \"{}\"\n",
            file_db.display()
        ),
    )
    .unwrap();
    let config = config.to_str().unwrap().to_string();
    let modal = r#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}}"#;

    // The file alone: its database, its worker count, its queue limit (0: every submission 503).
    let (child, addr) = spawn_serve(&["--config", &config], &[]);
    let (_, health) = http(&addr, "GET", "/healthz", None);
    assert!(health.contains("\"workers\":3"), "{health}");
    let (status, _) = http(&addr, "POST", "/processes/modal/execution", Some(modal));
    assert_eq!(status, 503, "max_queued_jobs = 0 from the file");
    stop(child);
    assert!(file_db.exists());

    // The environment over the file.
    let two = std::path::Path::new("2");
    let (child, addr) = spawn_serve(
        &["--config", &config],
        &[
            ("STOCHTOWER_DATABASE", &env_db),
            ("STOCHTOWER_WORKERS", two),
        ],
    );
    let (_, health) = http(&addr, "GET", "/healthz", None);
    assert!(health.contains("\"workers\":2"), "{health}");
    stop(child);
    assert!(env_db.exists());

    // Flags over both.
    let (child, addr) = spawn_serve(
        &[
            "--config",
            &config,
            "--database",
            flag_db.to_str().unwrap(),
            "--workers",
            "1",
        ],
        &[
            ("STOCHTOWER_DATABASE", &env_db),
            ("STOCHTOWER_WORKERS", two),
        ],
    );
    let (_, health) = http(&addr, "GET", "/healthz", None);
    assert!(health.contains("\"workers\":1"), "{health}");
    let (status, _) = http(&addr, "POST", "/processes/modal/execution", Some(modal));
    assert_eq!(
        status, 503,
        "keys the flags do not set still come from the file"
    );
    stop(child);
    assert!(flag_db.exists());
    std::fs::remove_dir_all(&dir).ok();
}

fn healthcheck(url: &str) -> i32 {
    Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(["healthcheck", url])
        .stderr(Stdio::null())
        .status()
        .unwrap()
        .code()
        .unwrap()
}

/// The roles on one SQLite file: an API-only node (`serve --workers 0`) and a worker node
/// (`worker`, no API, health on its own port) share the queue; the job runs on the worker node
/// and statusInfo names it; `stochtower healthcheck` passes on both health endpoints and fails
/// on a port nobody answers.
#[test]
fn an_api_only_node_and_a_worker_node_share_one_queue() {
    let dir = std::env::temp_dir().join(format!("stochtower-roles-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("roles.db");
    let db = db.to_str().unwrap();
    let (api, api_addr) = spawn_node(
        "serve",
        &[
            "--bind",
            "127.0.0.1:0",
            "--database",
            db,
            "--workers",
            "0",
            "--node-name",
            "api-1",
        ],
        &[],
    );
    let (worker, health_addr) = spawn_node(
        "worker",
        &[
            "--database",
            db,
            "--workers",
            "1",
            "--health-bind",
            "127.0.0.1:0",
        ],
        &[("STOCHTOWER_NODE", Path::new("worker-1"))],
    );
    let (_, health) = http(&api_addr, "GET", "/healthz", None);
    assert!(
        health.contains("\"workers\":0") && health.contains("\"node\":\"api-1\""),
        "{health}"
    );
    let (status, health) = http(&health_addr, "GET", "/healthz", None);
    assert_eq!(status, 200);
    assert!(
        health.contains("\"workers\":1") && health.contains("\"node\":\"worker-1\""),
        "{health}"
    );
    let (status, _) = http(&health_addr, "GET", "/jobs", None);
    assert_eq!(status, 404, "a worker node serves no API");

    let modal = r#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}}"#;
    let (status, body) = http(&api_addr, "POST", "/processes/modal/execution", Some(modal));
    assert_eq!(status, 201, "{body}");
    let id = serde_json::from_str::<serde_json::Value>(&body).unwrap()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    let t0 = Instant::now();
    let info = loop {
        let (_, body) = http(&api_addr, "GET", &format!("/jobs/{id}"), None);
        let info: serde_json::Value = serde_json::from_str(&body).unwrap();
        if info["status"] == "successful" {
            break info;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "never finished: {info}"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(info["node"], "worker-1");
    assert!(info["resultBytes"].as_u64().unwrap() > 1000, "{info}");

    assert_eq!(healthcheck(&format!("http://{api_addr}/healthz")), 0);
    assert_eq!(healthcheck(&format!("http://{health_addr}/healthz")), 0);
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let port = closed.local_addr().unwrap().port();
    drop(closed);
    assert_eq!(healthcheck(&format!("http://127.0.0.1:{port}/healthz")), 1);
    assert_eq!(
        healthcheck("https://example.invalid/healthz"),
        1,
        "http only"
    );
    stop(worker);
    stop(api);
    std::fs::remove_dir_all(&dir).ok();
}

/// The solver pool's threads run at `solver_nice` (10 by default) and the request path's threads
/// keep the process's priority: the nice value is per thread on Linux, so a solver thread's
/// setting leaves the thread that made the pool, and a thread started after, as they were.
/// A value at or under the thread's own is left alone (an unprivileged thread cannot raise its
/// priority back).
#[cfg(target_os = "linux")]
#[test]
fn solver_threads_yield_to_the_request_path() {
    use stochtower::jobs::service::{lower_this_threads_priority, JobService};
    let nice = || unsafe { libc::getpriority(libc::PRIO_PROCESS, 0) };
    let before = nice();
    assert_eq!(Config::default().solver_nice, 10);
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let dir = crate::common::TempDir::new("nice");
    let url = dir.0.join("nice.db").display().to_string();
    let store = rt
        .block_on(stochtower::jobs::store::Store::open(&url, 2))
        .unwrap();
    let config = Config {
        workers: Some(2),
        ..Config::default()
    };
    let service = JobService::new(store, config).unwrap();
    let solver = service.pool.install(nice);
    assert_eq!(solver, before.max(10), "a solver thread");
    assert_eq!(nice(), before, "the thread that built the pool");
    assert_eq!(
        std::thread::spawn(nice).join().unwrap(),
        before,
        "another thread"
    );
    // Already at 15: 10 leaves it there; 0 does nothing.
    let kept = std::thread::spawn(move || {
        lower_this_threads_priority(15).unwrap();
        lower_this_threads_priority(10).unwrap();
        lower_this_threads_priority(0).unwrap();
        nice()
    });
    assert_eq!(kept.join().unwrap(), before.max(15));
}
