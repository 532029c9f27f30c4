//! Load benchmark of the service: `cargo bench --bench load`.
//!
//! Starts the release binary (`stochtower serve --bind 127.0.0.1:0`) on a temporary database,
//! then drives it over keep-alive HTTP/1.1 connections from this process:
//! 1. async submissions (`modal`, `Prefer: respond-async`) per second;
//! 2. status GETs per second with p50/p99 latency;
//! 3. status p99 while two long jobs keep both cores busy;
//! 4. dismissal latency: from the `DELETE` answer of a running PDE job to its solver's stop
//!    (the worker count of `/healthz` back to zero), for power iteration and GMRES.
//!
//! 5. scale-out, on SQLite (one file) and on PostgreSQL (a private cluster with its durable
//!    defaults: fsync on): 2 API-only nodes (`serve --workers 0`) and 2 worker nodes (`worker
//!    --workers 1`), submissions and status GETs spread over both API nodes while the workers
//!    drain the queue.
//!
//! Every loop is bounded in count and time and targets loopback only.
//! `cargo bench --bench load -- scale-out` runs phase 5 alone.

#[path = "../tests/it/common/postgres.rs"]
#[allow(dead_code)]
mod postgres;

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tokio::io::{AsyncBufReadExt, AsyncReadExt, AsyncWriteExt, BufReader as AsyncBufReader};
use tokio::net::TcpStream;

struct Conn {
    stream: AsyncBufReader<TcpStream>,
}

impl Conn {
    async fn open(addr: SocketAddr) -> Self {
        let s = TcpStream::connect(addr).await.expect("connect");
        s.set_nodelay(true).ok();
        Self {
            stream: AsyncBufReader::new(s),
        }
    }

    /// One request on the kept-alive connection; returns status and body.
    async fn request(
        &mut self,
        method: &str,
        path: &str,
        headers: &str,
        body: &[u8],
    ) -> (u16, Vec<u8>) {
        let head = format!(
            "{method} {path} HTTP/1.1\r\nHost: bench\r\nContent-Length: {}\r\n{headers}\r\n",
            body.len()
        );
        let inner = self.stream.get_mut();
        inner.write_all(head.as_bytes()).await.unwrap();
        inner.write_all(body).await.unwrap();
        let mut line = String::new();
        self.stream.read_line(&mut line).await.unwrap();
        let status: u16 = line
            .split(' ')
            .nth(1)
            .and_then(|s| s.parse().ok())
            .unwrap_or(0);
        let mut length = 0usize;
        loop {
            line.clear();
            self.stream.read_line(&mut line).await.unwrap();
            if line == "\r\n" || line.is_empty() {
                break;
            }
            if let Some((k, v)) = line.split_once(':') {
                if k.eq_ignore_ascii_case("content-length") {
                    length = v.trim().parse().unwrap_or(0);
                }
            }
        }
        let mut body = vec![0; length];
        self.stream.read_exact(&mut body).await.unwrap();
        (status, body)
    }
}

/// Solver runs on this node, from `/healthz`.
async fn running(conn: &mut Conn) -> u64 {
    let (_, b) = conn.request("GET", "/healthz", "", &[]).await;
    let h: serde_json::Value = serde_json::from_slice(&b).unwrap();
    h["running_jobs_here"].as_u64().unwrap_or(0)
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Runs `per_conn` requests on each of `conns` connections; returns (requests/s, latencies ms).
async fn hammer<F>(
    addr: SocketAddr,
    conns: usize,
    per_conn: usize,
    make: F,
) -> (f64, Vec<f64>, usize)
where
    F: Fn(usize) -> (String, String, String, Vec<u8>) + Send + Sync + 'static,
{
    hammer_nodes(&[addr], conns, per_conn, make).await
}

/// [`hammer`] with connection `c` on node `c mod n`.
async fn hammer_nodes<F>(
    addrs: &[SocketAddr],
    conns: usize,
    per_conn: usize,
    make: F,
) -> (f64, Vec<f64>, usize)
where
    F: Fn(usize) -> (String, String, String, Vec<u8>) + Send + Sync + 'static,
{
    let make = Arc::new(make);
    let t0 = Instant::now();
    let tasks: Vec<_> = (0..conns)
        .map(|c| {
            let make = make.clone();
            let addr = addrs[c % addrs.len()];
            tokio::spawn(async move {
                let mut conn = Conn::open(addr).await;
                let mut lat = Vec::with_capacity(per_conn);
                let mut bad = 0;
                for i in 0..per_conn {
                    let (m, p, h, b) = make(c * per_conn + i);
                    let t = Instant::now();
                    let (status, _) = conn.request(&m, &p, &h, &b).await;
                    lat.push(t.elapsed().as_secs_f64() * 1e3);
                    if status >= 400 {
                        bad += 1;
                    }
                }
                (lat, bad)
            })
        })
        .collect();
    let mut all = Vec::new();
    let mut failures = 0;
    for t in tasks {
        let (lat, bad) = t.await.unwrap();
        all.extend(lat);
        failures += bad;
    }
    let secs = t0.elapsed().as_secs_f64();
    all.sort_by(f64::total_cmp);
    (all.len() as f64 / secs, all, failures)
}

/// The long job of phase 3: a PDE solve that runs until dismissed.
fn long_job_body() -> (String, Vec<u8>) {
    (
        "/processes/pde/execution".into(),
        br#"{"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
             "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
             "options": {"solver": "power", "tolerance": 1e-300, "max_iterations": 1000000}}}"#
            .to_vec(),
    )
}

/// Starts `stochtower ARGS…` and returns it with the address its first line names.
fn spawn_node(args: &[&str]) -> (std::process::Child, Option<SocketAddr>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(args)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start stochtower");
    let mut first = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    let addr = first
        .trim()
        .rsplit("//")
        .next()
        .and_then(|a| a.parse().ok());
    (child, addr)
}

/// Authentication's cost: status GETs on two idle API-only nodes, one without keys and one
/// with `auth = "keys"` (its rate limit raised out of the way, the bucket still taken), each on
/// its own fresh database holding one job, alternated three times in the same run.
async fn auth_cost(dir: &std::path::Path) {
    let submit_body =
        br#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 3}}}"#
            .to_vec();
    let json = "Content-Type: application/json\r\nPrefer: respond-async\r\n";
    let config = dir.join("keyed.toml");
    std::fs::write(
        &config,
        "auth = \"keys\"\nrate_limit_per_s = 1000000\nrate_limit_burst = 4000000000\n",
    )
    .unwrap();
    let plain_db = dir.join("auth-plain.db");
    let keyed_db = dir.join("auth-keyed.db");
    let made = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args([
            "keys",
            "create",
            "--database",
            keyed_db.to_str().unwrap(),
            "--tenant",
            "bench",
            "--role",
            "submit",
        ])
        .output()
        .expect("keys create");
    let key = String::from_utf8(made.stdout).unwrap().trim().to_string();
    let node = |db: &std::path::Path, keyed: bool| {
        let mut args = vec![
            "serve",
            "--bind",
            "127.0.0.1:0",
            "--workers",
            "0",
            "--database",
            db.to_str().unwrap(),
        ];
        if keyed {
            args.extend(["--config", config.to_str().unwrap()]);
        }
        let (child, addr) = spawn_node(&args);
        (child, addr.expect("address"))
    };
    let (mut plain, plain_addr) = node(&plain_db, false);
    let (mut keyed, keyed_addr) = node(&keyed_db, true);
    let bearer = format!("Authorization: Bearer {key}\r\n");
    let mut paths = Vec::new();
    for (addr, h) in [(plain_addr, String::new()), (keyed_addr, bearer.clone())] {
        let mut c = Conn::open(addr).await;
        let (_, b) = c
            .request(
                "POST",
                "/processes/modal/execution",
                &format!("{json}{h}"),
                &submit_body,
            )
            .await;
        let d: serde_json::Value = serde_json::from_slice(&b).unwrap();
        paths.push(format!("/jobs/{}", d["jobID"].as_str().unwrap()));
    }
    let (mut rates, mut p50s) = ([Vec::new(), Vec::new()], [Vec::new(), Vec::new()]);
    let mut errors = 0;
    for _ in 0..3 {
        for (k, (addr, h)) in [(plain_addr, String::new()), (keyed_addr, bearer.clone())]
            .into_iter()
            .enumerate()
        {
            let p = paths[k].clone();
            let (rate, lat, bad) = hammer(addr, 16, 2000, move |_| {
                ("GET".into(), p.clone(), h.clone(), Vec::new())
            })
            .await;
            rates[k].push(rate);
            p50s[k].push(percentile(&lat, 0.5));
            errors += bad;
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (r0, r1) = (median(&mut rates[0]), median(&mut rates[1]));
    let (l0, l1) = (median(&mut p50s[0]), median(&mut p50s[1]));
    println!(
        "| status GETs on an idle API node, median of 3 alternated runs: without keys / with a key | {r0:.0} /s (p50 {l0:.3} ms) / {r1:.0} /s (p50 {l1:.3} ms): {:+.1} % throughput, {:+.0} µs at p50, {errors} errors |",
        100.0 * (r1 / r0 - 1.0),
        1e3 * (l1 - l0)
    );
    for c in [&mut plain, &mut keyed] {
        let _ = Command::new("kill").arg(c.id().to_string()).status();
        let _ = c.wait();
    }
}

/// Phase 5 on one database: rows of the scale-out table.
async fn scale_out(label: &str, db: &str) -> Vec<String> {
    let mut nodes = Vec::new();
    let mut addrs = Vec::new();
    for name in ["api-1", "api-2"] {
        let (child, addr) = spawn_node(&[
            "serve",
            "--bind",
            "127.0.0.1:0",
            "--workers",
            "0",
            "--node-name",
            name,
            "--database",
            db,
        ]);
        nodes.push(child);
        addrs.push(addr.expect("API address"));
    }
    for name in ["worker-1", "worker-2"] {
        nodes.push(
            spawn_node(&[
                "worker",
                "--workers",
                "1",
                "--node-name",
                name,
                "--database",
                db,
            ])
            .0,
        );
    }
    let submit_body =
        br#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 3}}}"#
            .to_vec();
    let json = "Content-Type: application/json\r\nPrefer: respond-async\r\n".to_string();
    let (subs_per_s, sub_lat, sub_bad) = {
        let body = submit_body.clone();
        let headers = json.clone();
        hammer_nodes(&addrs, 16, 250, move |_| {
            (
                "POST".into(),
                "/processes/modal/execution".into(),
                headers.clone(),
                body.clone(),
            )
        })
        .await
    };
    let mut conn = Conn::open(addrs[0]).await;
    let (_, body) = conn
        .request("POST", "/processes/modal/execution", &json, &submit_body)
        .await;
    let doc: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let path = format!("/jobs/{}", doc["jobID"].as_str().unwrap());
    let (gets_per_s, get_lat, get_bad) = hammer_nodes(&addrs, 16, 2000, move |_| {
        ("GET".into(), path.clone(), String::new(), Vec::new())
    })
    .await;
    // How far the two workers got meanwhile.
    let (_, b) = conn
        .request("GET", "/jobs?status=successful&limit=1", "", &[])
        .await;
    let done: serde_json::Value = serde_json::from_slice(&b).unwrap();
    for mut n in nodes {
        let _ = Command::new("kill").arg(n.id().to_string()).status();
        let _ = n.wait();
    }
    vec![
        format!(
            "| {label}: async submissions over both API nodes | {subs_per_s:.0} /s (p50 {:.2} ms, p99 {:.2} ms, {sub_bad} errors) |",
            percentile(&sub_lat, 0.5),
            percentile(&sub_lat, 0.99)
        ),
        format!(
            "| {label}: status GETs over both API nodes, workers draining the queue | {gets_per_s:.0} /s (p50 {:.2} ms, p99 {:.2} ms, {get_bad} errors) |",
            percentile(&get_lat, 0.5),
            percentile(&get_lat, 0.99)
        ),
        format!(
            "| {label}: jobs the 2 worker nodes finished by then (of 4 001) | {} |",
            done["numberMatched"]
        ),
    ]
}

async fn scale_out_table(dir: &std::path::Path) {
    let sqlite = dir.join("scale.db");
    let mut rows = scale_out("SQLite", sqlite.to_str().unwrap()).await;
    let cluster = postgres::Cluster::start_with(true);
    let db = cluster.create_database().await;
    rows.extend(scale_out("PostgreSQL", &db).await);
    drop(cluster);
    println!("| scale-out: 2 API + 2 worker nodes, 16 keep-alive connections | result |");
    println!("| --- | --- |");
    for r in rows {
        println!("{r}");
    }
}

#[tokio::main(flavor = "multi_thread", worker_threads = 1)]
async fn main() {
    let dir = std::env::temp_dir().join(format!("stochtower-load-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    if std::env::args().any(|a| a == "auth") {
        println!("| measurement (16 keep-alive connections, loopback) | result |");
        println!("| --- | --- |");
        auth_cost(&dir).await;
        let _ = std::fs::remove_dir_all(&dir);
        return;
    }
    if std::env::args().any(|a| a == "scale-out") {
        scale_out_table(&dir).await;
        let _ = std::fs::remove_dir_all(&dir);
        return;
    }
    let db = dir.join("load.db");
    let (mut child, addr) = spawn_node(&[
        "serve",
        "--bind",
        "127.0.0.1:0",
        "--database",
        db.to_str().unwrap(),
    ]);
    let addr = addr.expect("address");

    let submit_body =
        br#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 3}}}"#
            .to_vec();
    let json = "Content-Type: application/json\r\nPrefer: respond-async\r\n".to_string();

    // 1. Submissions.
    let (subs_per_s, sub_lat, sub_bad) = {
        let body = submit_body.clone();
        let headers = json.clone();
        hammer(addr, 16, 250, move |_| {
            (
                "POST".into(),
                "/processes/modal/execution".into(),
                headers.clone(),
                body.clone(),
            )
        })
        .await
    };
    // A job id to poll.
    let mut conn = Conn::open(addr).await;
    let (_, body) = conn
        .request("POST", "/processes/modal/execution", &json, &submit_body)
        .await;
    let doc: serde_json::Value = serde_json::from_slice(&body).unwrap();
    let job = doc["jobID"].as_str().unwrap().to_string();
    tokio::time::sleep(Duration::from_secs(3)).await;

    // 2. Status GETs on an idle server.
    let path = format!("/jobs/{job}");
    let (gets_per_s, get_lat, get_bad) = {
        let path = path.clone();
        hammer(addr, 16, 2000, move |_| {
            ("GET".into(), path.clone(), String::new(), Vec::new())
        })
        .await
    };

    // 3. Status GETs while two long jobs keep both cores busy.
    let (long_path, long_body) = long_job_body();
    let mut long_ids = Vec::new();
    for _ in 0..2 {
        let (_, b) = conn.request("POST", &long_path, &json, &long_body).await;
        let d: serde_json::Value = serde_json::from_slice(&b).unwrap();
        long_ids.push(d["jobID"].as_str().unwrap().to_string());
    }
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let (busy_per_s, busy_lat, busy_bad) = {
        let path = path.clone();
        hammer(addr, 16, 500, move |_| {
            ("GET".into(), path.clone(), String::new(), Vec::new())
        })
        .await
    };
    let (_, b) = conn.request("GET", "/healthz", "", &[]).await;
    let health: serde_json::Value = serde_json::from_slice(&b).unwrap();

    println!("| measurement (16 keep-alive connections, loopback) | result |");
    println!("| --- | --- |");
    println!(
        "| async submissions (`modal`, stored + queued) | {subs_per_s:.0} /s (p50 {:.2} ms, p99 {:.2} ms, {sub_bad} errors) |",
        percentile(&sub_lat, 0.5),
        percentile(&sub_lat, 0.99)
    );
    println!(
        "| status GETs, idle workers | {gets_per_s:.0} /s (p50 {:.2} ms, p99 {:.2} ms, {get_bad} errors) |",
        percentile(&get_lat, 0.5),
        percentile(&get_lat, 0.99)
    );
    println!(
        "| status GETs, both cores solving long jobs ({} running) | {busy_per_s:.0} /s (p50 {:.2} ms, p99 {:.2} ms, {busy_bad} errors) |",
        health["running_jobs_here"],
        percentile(&busy_lat, 0.5),
        percentile(&busy_lat, 0.99)
    );
    for id in long_ids {
        conn.request("DELETE", &format!("/jobs/{id}"), "", &[])
            .await;
    }
    // 3b. What a client sees while both workers drain the queue (issue 25): submissions, then
    // status GETs, with the queue holding thousands of `modal` jobs (phase 1's and these).
    let (_, b) = conn.request("GET", "/healthz", "", &[]).await;
    let before: serde_json::Value = serde_json::from_slice(&b).unwrap();
    let (drain_subs, drain_sub_lat, drain_sub_bad) = {
        let body = submit_body.clone();
        let headers = json.clone();
        hammer(addr, 16, 250, move |_| {
            (
                "POST".into(),
                "/processes/modal/execution".into(),
                headers.clone(),
                body.clone(),
            )
        })
        .await
    };
    let (drain_gets, drain_get_lat, drain_get_bad) = {
        let path = path.clone();
        hammer(addr, 16, 1000, move |_| {
            ("GET".into(), path.clone(), String::new(), Vec::new())
        })
        .await
    };
    let (drain_list, drain_list_lat, drain_list_bad) = hammer(addr, 16, 100, move |_| {
        (
            "GET".into(),
            "/jobs?limit=50".into(),
            String::new(),
            Vec::new(),
        )
    })
    .await;
    println!(
        "| while both workers drain the queue (they run each job as it arrives; {} queued at the start): async submissions | {drain_subs:.0} /s (p50 {:.2} ms, p99 {:.2} ms, p99.9 {:.2} ms, {drain_sub_bad} errors) |",
        before["queued_jobs"],
        percentile(&drain_sub_lat, 0.5),
        percentile(&drain_sub_lat, 0.99),
        percentile(&drain_sub_lat, 0.999)
    );
    println!(
        "| while both workers drain the queue: status GETs | {drain_gets:.0} /s (p50 {:.2} ms, p99 {:.2} ms, p99.9 {:.2} ms, {drain_get_bad} errors) |",
        percentile(&drain_get_lat, 0.5),
        percentile(&drain_get_lat, 0.99),
        percentile(&drain_get_lat, 0.999)
    );
    println!(
        "| while both workers drain the queue: job listing (`/jobs?limit=50`) | {drain_list:.0} /s (p50 {:.2} ms, p99 {:.2} ms, p99.9 {:.2} ms, {drain_list_bad} errors) |",
        percentile(&drain_list_lat, 0.5),
        percentile(&drain_list_lat, 0.99),
        percentile(&drain_list_lat, 0.999)
    );
    // 4. Dismissal latency, one running job at a time.
    let t_idle = Instant::now();
    while running(&mut conn).await > 0 && t_idle.elapsed() < Duration::from_secs(30) {
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    for solver in ["power", "gmres"] {
        let body = format!(
            r#"{{"inputs": {{"structure": {{"sdof": {{"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}}},
                 "load": {{"ar1": {{"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}}}},
                 "options": {{"solver": "{solver}", "tolerance": 1e-300, "max_iterations": 1000000}}}}}}"#
        );
        let mut latencies = Vec::new();
        for _ in 0..5 {
            let (_, b) = conn
                .request("POST", &long_path, &json, body.as_bytes())
                .await;
            let d: serde_json::Value = serde_json::from_slice(&b).unwrap();
            let id = d["jobID"].as_str().unwrap().to_string();
            // Until it iterates.
            let t_start = Instant::now();
            loop {
                let (_, b) = conn.request("GET", &format!("/jobs/{id}"), "", &[]).await;
                let s: serde_json::Value = serde_json::from_slice(&b).unwrap();
                if s["message"]
                    .as_str()
                    .is_some_and(|m| m.starts_with("iteration"))
                    || t_start.elapsed() > Duration::from_secs(30)
                {
                    break;
                }
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            tokio::time::sleep(Duration::from_millis(300)).await;
            conn.request("DELETE", &format!("/jobs/{id}"), "", &[])
                .await;
            let t0 = Instant::now();
            while running(&mut conn).await > 0 && t0.elapsed() < Duration::from_secs(30) {
                tokio::time::sleep(Duration::from_millis(2)).await;
            }
            latencies.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        latencies.sort_by(f64::total_cmp);
        println!(
            "| dismissal of a running PDE job ({solver}, 61 × 61 × 41 cells) until its solver stops | p50 {:.0} ms, max {:.0} ms over 5 |",
            percentile(&latencies, 0.5),
            latencies[latencies.len() - 1]
        );
    }
    let _ = Command::new("kill").arg(child.id().to_string()).status();
    let _ = child.wait();
    auth_cost(&dir).await;
    println!();
    scale_out_table(&dir).await;
    let _ = std::fs::remove_dir_all(&dir);
}
