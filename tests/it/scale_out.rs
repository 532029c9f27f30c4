//! Scale-out on PostgreSQL with real processes: API-only nodes (`serve --workers 0`) and worker
//! nodes (`worker`) on one database. Each test starts its own nodes from the built binary; the
//! outage test also its own PostgreSQL cluster, which it stops and starts again.

use std::collections::{HashMap, HashSet};
use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::common::*;
use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

/// Fast leases so that a killed worker's job is taken over within seconds.
const FAST: &str =
    "lease_s = 2\nheartbeat_ms = 200\npoll_interval_ms = 100\nshutdown_grace_s = 1\n";

/// A node process; killed (SIGKILL) on drop.
struct Node {
    child: Child,
    addr: Option<SocketAddr>,
    log: PathBuf,
}

impl Node {
    fn spawn(dir: &Path, db: &str, name: &str, args: &[&str]) -> Self {
        Self::spawn_with(dir, db, name, args, FAST)
    }

    /// A node on its own configuration overlay `config`.
    fn spawn_with(dir: &Path, db: &str, name: &str, args: &[&str], config: &str) -> Self {
        let text = config;
        let config = dir.join(format!("{name}.toml"));
        std::fs::write(&config, text).unwrap();
        let log = dir.join(format!("{name}.log"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
            .args(args)
            .arg("--config")
            .arg(&config)
            .args(["--database", db, "--node-name", name])
            .env("RUST_LOG", "info,sqlx=warn")
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .unwrap();
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        assert!(
            line.starts_with("stochtower"),
            "{name} did not start: {line} {}",
            std::fs::read_to_string(&log).unwrap_or_default()
        );
        let addr = line.trim().rsplit("//").next().and_then(|a| a.parse().ok());
        Self { child, addr, log }
    }

    fn api(dir: &Path, db: &str, name: &str) -> Self {
        Self::spawn(
            dir,
            db,
            name,
            &["serve", "--bind", "127.0.0.1:0", "--workers", "0"],
        )
    }

    fn worker(dir: &Path, db: &str, name: &str) -> Self {
        Self::spawn(dir, db, name, &["worker", "--workers", "1"])
    }

    fn addr(&self) -> SocketAddr {
        self.addr.expect("an API node")
    }

    /// Job ids this node logged as successful.
    fn completions(&self) -> Vec<String> {
        std::fs::read_to_string(&self.log)
            .unwrap_or_default()
            .lines()
            .filter(|l| l.contains("job successful"))
            .filter_map(|l| l.split("job_id=").nth(1))
            .map(|rest| rest.split([' ', '}']).next().unwrap_or("").to_string())
            .collect()
    }

    fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl Drop for Node {
    fn drop(&mut self) {
        self.kill();
    }
}

/// An AR(1) fit of the wind at `v` m/s: 20 kB of results, milliseconds to solve, and a variance
/// known in closed form: σ_v = I_ref (0.75 V + 5.6), I_ref = 0.14 (IEC class B).
fn fit(v: f64) -> Value {
    json!({"inputs": {"load": {"wind": {"v_ref_m_per_s": v}}}})
}

fn check_fit(v: f64, result: &Value) {
    assert_eq!(result["settings"]["wind"]["v_ref_m_per_s"], json!(v));
    let sigma = 0.14 * (0.75 * v + 5.6);
    let variance = result["variance"].as_f64().unwrap();
    assert!(
        (variance - sigma * sigma).abs() < 1e-9 * sigma * sigma,
        "V {v}: variance {variance}, expected {}",
        sigma * sigma
    );
}

fn long_pde() -> Value {
    json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                      "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                      "options": {"solver": "power", "tolerance": 1e-12}}})
}

async fn submit(addr: SocketAddr, process: &str, body: &Value) -> String {
    let r = execute(addr, process, body, Some("respond-async")).await;
    assert_eq!(r.status, 201, "{}", r.body);
    r.json()["jobID"].as_str().unwrap().to_string()
}

/// Waits until `numberMatched` of `query` reaches `n`.
async fn wait_count(addr: SocketAddr, query: &str, n: u64, timeout: Duration) {
    let t0 = Instant::now();
    loop {
        let r = get(addr, &format!("/jobs?{query}&limit=1")).await;
        if r.status == 200 && r.json()["numberMatched"].as_u64() == Some(n) {
            return;
        }
        assert!(
            t0.elapsed() < timeout,
            "{query}: {} after {timeout:?}, expected {n}",
            r.body
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// An RFC 3339 timestamp of a statusInfo.
fn instant(job: &Value, field: &str) -> time::OffsetDateTime {
    let text = job[field]
        .as_str()
        .unwrap_or_else(|| panic!("no {field}: {job}"));
    time::OffsetDateTime::parse(text, &time::format_description::well_known::Rfc3339).unwrap()
}

/// Cross-node events travel by PostgreSQL's LISTEN/NOTIFY, not by polling: with every poll at
/// 30 s (workers' `poll_interval_ms`, streams' `follow_poll_ms`), a job submitted through one API
/// node is claimed by a worker node within 500 ms of its creation (the announcement wakes it),
/// and a stream opened on another API node while the job runs sees it finish within 500 ms of
/// its `finished` time. Removing the trigger or the relay leaves both waiting for the 30 s polls.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn job_events_cross_nodes_by_the_database_announcements_within_half_a_second() {
    const SLOW_POLLS: &str = "lease_s = 30\nheartbeat_ms = 2000\npoll_interval_ms = 30000\nfollow_poll_ms = 30000\nshutdown_grace_s = 1\n";
    let dir = TempDir::new("notify");
    let db = postgres::database().await;
    let api = ["serve", "--bind", "127.0.0.1:0", "--workers", "0"];
    let submitter = Node::spawn_with(&dir.0, &db, "api-a", &api, SLOW_POLLS);
    let follower = Node::spawn_with(&dir.0, &db, "api-b", &api, SLOW_POLLS);
    let _worker = Node::spawn_with(
        &dir.0,
        &db,
        "worker-w",
        &["worker", "--workers", "1"],
        SLOW_POLLS,
    );
    // The worker's first look at the empty queue is over: from now on only a wake-up or its
    // 30 s poll makes it look again.
    tokio::time::sleep(Duration::from_millis(500)).await;
    for round in 0..2 {
        let id = submit(submitter.addr(), "pde", &long_pde()).await;
        let events = get(follower.addr(), &format!("/jobs/{id}/events")).await;
        let received = time::OffsetDateTime::now_utc();
        let job = get(follower.addr(), &format!("/jobs/{id}")).await.json();
        assert_eq!(job["status"], "successful", "{job}");
        let statuses: Vec<Value> = events
            .body
            .lines()
            .filter_map(|l| l.strip_prefix("data: "))
            .map(|d| serde_json::from_str(d).unwrap())
            .collect();
        // The stream was open while the job ran: it began before the end.
        assert!(
            statuses.len() >= 2 && statuses[0]["status"] != "successful",
            "{statuses:?}"
        );
        assert_eq!(statuses.last().unwrap()["status"], "successful");
        let claimed = instant(&job, "started") - instant(&job, "created");
        let delivered = received - instant(&job, "finished");
        eprintln!("round {round}: claimed after {claimed}, the end delivered after {delivered}");
        assert!(
            claimed < time::Duration::milliseconds(500),
            "claimed after {claimed}"
        );
        assert!(
            delivered < time::Duration::milliseconds(500),
            "delivered after {delivered}"
        );
    }
}

/// 1 000 jobs submitted across two API nodes and run by two worker nodes: each runs exactly
/// once (one claim, one completion in the workers' logs) with its own result, and each API
/// node's event stream follows a job that a worker node runs.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_thousand_jobs_across_two_api_and_two_worker_nodes_run_once_each() {
    const JOBS: usize = 1000;
    let dir = TempDir::new("scale");
    let db = postgres::database().await;
    let apis = [
        Node::api(&dir.0, &db, "api-1"),
        Node::api(&dir.0, &db, "api-2"),
    ];
    let workers = [
        Node::worker(&dir.0, &db, "worker-1"),
        Node::worker(&dir.0, &db, "worker-2"),
    ];
    let addrs: Vec<SocketAddr> = apis.iter().map(Node::addr).collect();
    // A client of api-2 follows a job submitted through api-1.
    let followed = submit(addrs[0], "ar1-fit", &fit(5.0)).await;
    let follower = addrs[1];
    let stream =
        tokio::spawn(async move { get(follower, &format!("/jobs/{}/events", followed)).await });
    let speeds: Vec<f64> = (1..JOBS).map(|i| 5.0 + 0.02 * i as f64).collect();
    let mut submitted: HashMap<String, f64> = HashMap::new();
    for chunk in speeds.chunks(50) {
        let tasks: Vec<_> = chunk
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let addr = addrs[i % 2];
                tokio::spawn(async move { (submit(addr, "ar1-fit", &fit(v)).await, v) })
            })
            .collect();
        for t in tasks {
            let (id, v) = t.await.unwrap();
            submitted.insert(id, v);
        }
    }
    let events = stream.await.unwrap();
    assert!(
        events.body.contains("\"status\":\"successful\"")
            && events.body.contains("\"node\":\"worker-"),
        "api-2's stream did not see the job finish on a worker node: {}",
        events.body
    );
    wait_count(
        addrs[1],
        "status=successful",
        JOBS as u64,
        Duration::from_secs(300),
    )
    .await;
    let list = get(addrs[0], "/jobs?limit=1000").await.json();
    let jobs = list["jobs"].as_array().unwrap();
    assert_eq!(jobs.len(), JOBS);
    let mut by_node: HashMap<String, usize> = HashMap::new();
    for job in jobs {
        assert_eq!(job["status"], "successful", "{job}");
        assert_eq!(job["attempts"], 1, "claimed once: {job}");
        *by_node
            .entry(job["node"].as_str().unwrap().to_string())
            .or_default() += 1;
    }
    assert_eq!(
        by_node.keys().collect::<HashSet<_>>(),
        HashSet::from([&"worker-1".to_string(), &"worker-2".to_string()]),
        "both worker nodes ran jobs, no API node did: {by_node:?}"
    );
    let mut completions: Vec<String> = workers.iter().flat_map(Node::completions).collect();
    completions.sort();
    let before = completions.len();
    completions.dedup();
    assert_eq!(before, JOBS, "completions logged");
    assert_eq!(completions.len(), JOBS, "no job completed twice");
    // Every result is its own: the settings echo its speed, and its variance is the closed form.
    for (i, (id, v)) in submitted.iter().enumerate() {
        let r = get(addrs[i % 2], &format!("/jobs/{id}/results")).await;
        assert_eq!(r.status, 200);
        check_fit(*v, &r.json());
    }
    let sample = submitted.iter().next().unwrap();
    let clean = run_to_completion("ar1-fit", &fit(*sample.1)["inputs"], &Silent).unwrap();
    assert!(
        get(addrs[0], &format!("/jobs/{}/results", sample.0))
            .await
            .json()
            == clean
    );
}

/// SIGKILL of the worker node running a job: the other worker node takes it over when its
/// lease lapses and finishes it with the clean run's result.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_of_a_worker_node_mid_job_is_finished_by_another() {
    let dir = TempDir::new("scale-kill");
    let db = postgres::database().await;
    let api = Node::api(&dir.0, &db, "api-1");
    let mut workers = [
        Node::worker(&dir.0, &db, "worker-1"),
        Node::worker(&dir.0, &db, "worker-2"),
    ];
    let body = long_pde();
    let id = submit(api.addr(), "pde", &body).await;
    let t0 = Instant::now();
    let victim = loop {
        let s = get(api.addr(), &format!("/jobs/{id}")).await.json();
        if s["status"] == "running"
            && s["message"]
                .as_str()
                .is_some_and(|m| m.starts_with("iteration"))
        {
            break s["node"].as_str().unwrap().to_string();
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "never ran: {s}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    };
    let (gone, survivor) = if victim == "worker-1" {
        (0, "worker-2")
    } else {
        (1, "worker-1")
    };
    workers[gone].kill();
    let expected = run_to_completion("pde", &body["inputs"], &Silent).unwrap();
    let done = wait_terminal(api.addr(), &id, Duration::from_secs(240)).await;
    assert_eq!(done["status"], "successful", "{done}");
    assert_eq!(done["attempts"], 2);
    assert_eq!(done["node"], survivor);
    let mut got = get(api.addr(), &format!("/jobs/{id}/results")).await.json();
    let mut want = expected;
    got["convergence"]["seconds"] = json!(0);
    want["convergence"]["seconds"] = json!(0);
    assert!(
        got == want,
        "the take-over's result differs from a clean run"
    );
}

/// PostgreSQL stopped (as in a crash) and started again mid-run: meanwhile the API answers 503
/// problems promptly, the workers' solvers keep running; afterwards every job finishes exactly
/// once and nothing is lost.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_postgres_outage_mid_run_loses_nothing() {
    let dir = TempDir::new("scale-outage");
    let mut cluster = postgres::Cluster::start();
    let db = cluster.create_database().await;
    let api = Node::api(&dir.0, &db, "api-1");
    let workers = [
        Node::worker(&dir.0, &db, "worker-1"),
        Node::worker(&dir.0, &db, "worker-2"),
    ];
    let body = long_pde();
    let long = submit(api.addr(), "pde", &body).await;
    let mut fits: Vec<(String, f64)> = Vec::new();
    for i in 0..20 {
        let v = 6.0 + i as f64;
        fits.push((submit(api.addr(), "ar1-fit", &fit(v)).await, v));
    }
    let t0 = Instant::now();
    loop {
        let s = get(api.addr(), &format!("/jobs/{long}")).await.json();
        if s["status"] == "running" {
            break;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "never ran: {s}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    cluster.halt();
    // Queued work submitted during the outage is refused, not lost silently.
    let t = Instant::now();
    let during = get(api.addr(), &format!("/jobs/{long}")).await;
    assert_eq!(during.status, 503, "{}", during.body);
    assert_eq!(
        during.header("content-type"),
        Some("application/problem+json")
    );
    let refused = execute(api.addr(), "ar1-fit", &fit(30.0), Some("respond-async")).await;
    assert_eq!(refused.status, 503, "{}", refused.body);
    assert!(
        t.elapsed() < Duration::from_secs(15),
        "answers during the outage took {:?}",
        t.elapsed()
    );
    // Longer than the 2 s lease: every running job's lease has lapsed by the database's clock.
    tokio::time::sleep(Duration::from_secs(4)).await;
    cluster.resume();
    let done = wait_terminal(api.addr(), &long, Duration::from_secs(240)).await;
    assert_eq!(done["status"], "successful", "{done}");
    for (id, v) in &fits {
        let s = wait_terminal(api.addr(), id, Duration::from_secs(120)).await;
        assert_eq!(s["status"], "successful", "{s}");
        check_fit(
            *v,
            &get(api.addr(), &format!("/jobs/{id}/results")).await.json(),
        );
    }
    let list = get(api.addr(), "/jobs?limit=100").await.json();
    assert_eq!(list["numberMatched"], 21, "nothing lost, nothing extra");
    let mut completions: Vec<String> = workers.iter().flat_map(Node::completions).collect();
    completions.sort();
    let n = completions.len();
    completions.dedup();
    let logs: String = workers
        .iter()
        .map(|w| std::fs::read_to_string(&w.log).unwrap_or_default())
        .collect();
    assert_eq!(n, 21, "each job completed once: {completions:?}\n{logs}");
    assert_eq!(completions.len(), 21);
    let mut got = get(api.addr(), &format!("/jobs/{long}/results"))
        .await
        .json();
    let mut want = run_to_completion("pde", &body["inputs"], &Silent).unwrap();
    got["convergence"]["seconds"] = json!(0);
    want["convergence"]["seconds"] = json!(0);
    assert!(
        got == want,
        "the result after the outage differs from a clean run"
    );
}
