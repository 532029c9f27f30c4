//! Test support: the real server on an ephemeral port with a temporary database, and a small
//! HTTP/1.1 client over a TCP socket (no client crate needed).

#![allow(dead_code)]

pub mod postgres;

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use serde_json::Value;
use stochtower::config::Config;
use stochtower::server::{start, Running};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// A temporary directory removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(tag: &str) -> Self {
        static N: AtomicU32 = AtomicU32::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .unwrap()
            .subsec_nanos();
        let dir = std::env::temp_dir().join(format!(
            "stochtower-{tag}-{}-{}-{nanos}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    pub fn database(&self) -> String {
        self.0.join("jobs.db").to_string_lossy().into_owned()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The two store backends.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Sqlite,
    Postgres,
}

/// A database of `kind` for one test: a file in `dir`, or a fresh PostgreSQL database
/// (see [`postgres::database`]).
pub async fn database(kind: Kind, dir: &TempDir) -> String {
    match kind {
        Kind::Sqlite => dir.database(),
        Kind::Postgres => postgres::database().await,
    }
}

/// `on_both_backends!(a, b)`: tests `a::sqlite`, `a::postgres`, … calling `async fn a(Kind)`.
macro_rules! on_both_backends {
    ($($name:ident),+ $(,)?) => {
        $(
            mod $name {
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn sqlite() {
                    super::$name($crate::common::Kind::Sqlite).await
                }
                #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
                async fn postgres() {
                    super::$name($crate::common::Kind::Postgres).await
                }
            }
        )+
    };
}

/// The node name of [`test_config`].
pub const TEST_NODE: &str = "test-node";

/// A test configuration on `database`, port 0, two workers, fast heartbeats.
pub fn test_config(database: &str) -> Config {
    Config {
        bind: "127.0.0.1:0".into(),
        database: database.into(),
        node_name: Some(TEST_NODE.into()),
        workers: Some(2),
        heartbeat_ms: 200,
        lease_s: 2,
        poll_interval_ms: 50,
        shutdown_grace_s: 1,
        ..Default::default()
    }
}

/// Starts the real service.
pub async fn server(config: Config) -> Running {
    start(config).await.expect("server starts")
}

/// A parsed HTTP response.
#[derive(Debug)]
pub struct Reply {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: String,
}

impl Reply {
    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
    pub fn json(&self) -> Value {
        serde_json::from_str(&self.body).unwrap_or_else(|e| {
            panic!("not JSON ({e}): {}", &self.body[..self.body.len().min(300)])
        })
    }
}

fn decode_chunked(mut body: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    while let Some(line_end) = body.windows(2).position(|w| w == b"\r\n") {
        let size = usize::from_str_radix(
            std::str::from_utf8(&body[..line_end])
                .unwrap()
                .split(';')
                .next()
                .unwrap()
                .trim(),
            16,
        )
        .unwrap_or(0);
        body = &body[line_end + 2..];
        if size == 0 || body.len() < size {
            break;
        }
        out.extend_from_slice(&body[..size]);
        body = &body[(size + 2).min(body.len())..];
    }
    out
}

/// Longest a test waits for one whole response (an event stream included) before failing.
pub const RESPONSE_TIMEOUT: Duration = Duration::from_secs(120);

/// One request with `Connection: close`; fails the test if the whole response has not arrived
/// within [`RESPONSE_TIMEOUT`] (a stuck stream must not hang the suite).
pub async fn send(
    addr: std::net::SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: Option<&[u8]>,
) -> Reply {
    match tokio::time::timeout(
        RESPONSE_TIMEOUT,
        send_unbounded(addr, method, path, headers, body),
    )
    .await
    {
        Ok(reply) => reply,
        Err(_) => panic!("{method} {path}: no complete response within {RESPONSE_TIMEOUT:?}"),
    }
}

async fn send_unbounded(
    addr: std::net::SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: Option<&[u8]>,
) -> Reply {
    let mut stream = TcpStream::connect(addr).await.expect("connect");
    let mut head = format!("{method} {path} HTTP/1.1\r\nHost: {addr}\r\nConnection: close\r\n");
    for (k, v) in headers {
        head.push_str(&format!("{k}: {v}\r\n"));
    }
    if let Some(b) = body {
        head.push_str(&format!("Content-Length: {}\r\n", b.len()));
    }
    head.push_str("\r\n");
    stream.write_all(head.as_bytes()).await.unwrap();
    if let Some(b) = body {
        // The server may answer (413) before reading everything.
        let _ = stream.write_all(b).await;
    }
    let mut raw = Vec::new();
    let _ = stream.read_to_end(&mut raw).await;
    let split = raw
        .windows(4)
        .position(|w| w == b"\r\n\r\n")
        .unwrap_or_else(|| panic!("no response head: {}", String::from_utf8_lossy(&raw)));
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let mut lines = head.split("\r\n");
    let status: u16 = lines
        .next()
        .unwrap()
        .split(' ')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers: Vec<(String, String)> = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_string(), v.trim().to_string()))
        .collect();
    let mut body = raw[split + 4..].to_vec();
    if headers
        .iter()
        .any(|(k, v)| k.eq_ignore_ascii_case("transfer-encoding") && v.contains("chunked"))
    {
        body = decode_chunked(&body);
    }
    Reply {
        status,
        headers,
        body: String::from_utf8_lossy(&body).into_owned(),
    }
}

pub async fn get(addr: std::net::SocketAddr, path: &str) -> Reply {
    send(addr, "GET", path, &[], None).await
}

/// POST JSON to `/processes/{process}/execution` with an optional `Prefer`.
pub async fn execute(
    addr: std::net::SocketAddr,
    process: &str,
    body: &Value,
    prefer: Option<&str>,
) -> Reply {
    let text = serde_json::to_vec(body).unwrap();
    let mut headers = vec![("Content-Type", "application/json")];
    if let Some(p) = prefer {
        headers.push(("Prefer", p));
    }
    send(
        addr,
        "POST",
        &format!("/processes/{process}/execution"),
        &headers,
        Some(&text),
    )
    .await
}

/// Polls a job until its status is terminal, within `timeout`.
pub async fn wait_terminal(addr: std::net::SocketAddr, job: &str, timeout: Duration) -> Value {
    let t0 = Instant::now();
    loop {
        let reply = get(addr, &format!("/jobs/{job}")).await;
        if reply.status == 503 {
            // The store is out of reach (an outage test): ask again.
            assert!(
                t0.elapsed() < timeout,
                "job {job}: store unavailable for {timeout:?}"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
            continue;
        }
        let s = reply.json();
        let status = s["status"].as_str().unwrap().to_string();
        if matches!(status.as_str(), "successful" | "failed" | "dismissed") {
            return s;
        }
        assert!(
            t0.elapsed() < timeout,
            "job {job} still {status} after {timeout:?}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Every job in the store, via the API.
pub async fn job_count(addr: std::net::SocketAddr) -> u64 {
    get(addr, "/jobs?limit=1").await.json()["numberMatched"]
        .as_u64()
        .unwrap()
}
