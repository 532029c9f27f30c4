//! The service end to end: the real server on an ephemeral port with a temporary database.

use std::time::Duration;

use crate::common::*;
use serde_json::{json, Value};
use stochtower::jobs::Store;
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

fn sdof_white() -> Value {
    json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                      "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}})
}

fn cases() -> Vec<(&'static str, Value)> {
    vec![
        (
            "modal",
            json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"}}}),
        ),
        ("analytic", sdof_white()),
        (
            "ar1-fit",
            json!({"inputs": {"load": {"wind": {"v_ref_m_per_s": 16}}}}),
        ),
        (
            "tower-drag",
            json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"},
                              "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}}}}),
        ),
        (
            "pde",
            json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                              "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                              "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}, "force": {"cells": 31}}}}}),
        ),
        (
            "monte-carlo",
            json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                              "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                              "discretisation": {"duration_s": 600, "realisations": 3, "seed": 11}}}),
        ),
        (
            "lifetime",
            json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"},
                              "load_cases": [{"v_ref_m_per_s": 8}, {"v_ref_m_per_s": 12}],
                              "sections": {"heights_m": [0.0, 43.8]}}}),
        ),
        (
            "offshore",
            json!({"inputs": {"load": {"waves": {"significant_wave_height_m": 4, "peak_period_s": 9},
                                       "wind": {"v_ref_m_per_s": 10}}}}),
        ),
        (
            "rotor",
            json!({"inputs": {"structure": {"rotor": "nrel5mw"}, "wind_speeds_m_per_s": [3, 8, 12, 20]}}),
        ),
    ]
}

/// What `stochtower run PROCESS FILE` prints, parsed.
fn cli_result(process: &str, body: &Value) -> Value {
    let dir = TempDir::new("cli");
    let path = dir.0.join("inputs.json");
    std::fs::write(&path, serde_json::to_vec(body).unwrap()).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(["run", process, path.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{process}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Wall-clock fields differ between runs; everything else must be identical.
fn without_timings(mut v: Value) -> Value {
    if v["convergence"].is_object() {
        v["convergence"]["seconds"] = json!(0);
        if let Some(levels) = v["convergence"]["levels"].as_array_mut() {
            for level in levels {
                level["seconds"] = json!(0);
            }
        }
    }
    v
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn landing_page_negotiates_json_and_html() {
    let dir = TempDir::new("landing");
    let s = server(test_config(&dir.database())).await;
    for accept in ["*/*", "application/json", "application/json, text/html"] {
        let r = send(s.addr, "GET", "/", &[("Accept", accept)], None).await;
        assert_eq!(r.status, 200);
        assert!(
            r.header("content-type")
                .unwrap()
                .starts_with("application/json"),
            "{accept}"
        );
        let links = r.json()["links"].as_array().unwrap().clone();
        for rel in [
            "service-desc",
            "http://www.opengis.net/def/rel/ogc/1.0/conformance",
            "http://www.opengis.net/def/rel/ogc/1.0/processes",
            "http://www.opengis.net/def/rel/ogc/1.0/job-list",
        ] {
            assert!(links.iter().any(|l| l["rel"] == rel), "{rel}");
        }
    }
    let no_accept = get(s.addr, "/").await;
    assert!(no_accept
        .header("content-type")
        .unwrap()
        .starts_with("application/json"));
    let browser = send(
        s.addr,
        "GET",
        "/",
        &[("Accept", "text/html,application/xhtml+xml,*/*;q=0.8")],
        None,
    )
    .await;
    assert!(browser
        .header("content-type")
        .unwrap()
        .starts_with("text/html"));
    assert!(browser.body.contains("<html"));
    assert!(get(s.addr, "/?f=html").await.body.contains("<html"));
    let forced = send(s.addr, "GET", "/?f=json", &[("Accept", "text/html")], None).await;
    assert!(forced.json()["links"].is_array());
    assert_eq!(get(s.addr, "/?f=xml").await.status, 400);
    let conf = get(s.addr, "/conformance").await.json();
    assert!(conf["conformsTo"]
        .as_array()
        .unwrap()
        .iter()
        .any(|c| c.as_str().unwrap().ends_with("/conf/core")));
    assert_eq!(get(s.addr, "/healthz").await.json()["status"], "ok");
    assert_eq!(get(s.addr, "/api-docs/").await.status, 200);
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn processes_are_listed_and_described_with_schemas() {
    let dir = TempDir::new("processes");
    let s = server(test_config(&dir.database())).await;
    let list = get(s.addr, "/processes").await.json();
    let ids: Vec<&str> = list["processes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["id"].as_str().unwrap())
        .collect();
    for id in ["modal", "analytic", "ar1-fit", "tower-drag"] {
        assert!(ids.contains(&id), "{id}");
        let d = get(s.addr, &format!("/processes/{id}")).await.json();
        assert_eq!(d["id"], id);
        assert!(d["jobControlOptions"]
            .as_array()
            .unwrap()
            .contains(&json!("async-execute")));
        assert!(d["inputs"].as_object().unwrap().len() >= 2);
        assert!(d["outputs"]["results"]["schema"]["properties"].is_object());
        // Inlined input schemas stand alone: no dangling references.
        assert!(!d["inputs"].to_string().contains("$ref"), "{id}");
    }
    let analytic = get(s.addr, "/processes/analytic").await.json();
    assert_eq!(analytic["inputs"]["load"]["minOccurs"], 1);
    assert_eq!(analytic["inputs"]["options"]["minOccurs"], 0);
    let missing = get(s.addr, "/processes/nope").await;
    assert_eq!(missing.status, 404);
    assert_eq!(
        missing.header("content-type"),
        Some("application/problem+json")
    );
    s.stop().await;
}

async fn every_process_end_to_end_sync_and_async_matches_the_cli(kind: Kind) {
    let dir = TempDir::new("e2e");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let processes: Vec<&str> = cases().iter().map(|c| c.0).collect();
    let listed = get(s.addr, "/processes").await.json();
    for p in listed["processes"].as_array().unwrap() {
        assert!(
            processes.contains(&p["id"].as_str().unwrap()),
            "{} is not covered",
            p["id"]
        );
    }
    for (process, body) in cases() {
        // The CLI binary itself, as a user runs it.
        let expected = without_timings(cli_result(process, &body));
        // Synchronous: 200 with the results document.
        let sync = execute(s.addr, process, &body, Some("respond-sync")).await;
        assert_eq!(sync.status, 200, "{process}: {}", sync.body);
        assert!(
            without_timings(sync.json()) == expected,
            "{process}: the sync result differs from the CLI's"
        );
        assert!(sync.header("location").unwrap().starts_with("/jobs/"));
        // Asynchronous: 201, Location, statusInfo; then poll and fetch.
        let r = execute(s.addr, process, &body, Some("respond-async")).await;
        assert_eq!(r.status, 201, "{process}: {}", r.body);
        let info = r.json();
        assert_eq!(info["processID"], process);
        assert_eq!(info["status"], "accepted");
        let id = info["jobID"].as_str().unwrap().to_string();
        assert_eq!(r.header("location"), Some(format!("/jobs/{id}").as_str()));
        let done = wait_terminal(s.addr, &id, Duration::from_secs(30)).await;
        assert_eq!(done["status"], "successful");
        assert_eq!(done["progress"], 100);
        assert!(done["finished"].is_string() && done["started"].is_string());
        let results = send(
            s.addr,
            "GET",
            &format!("/jobs/{id}/results"),
            &[("Accept", "*/*")],
            None,
        )
        .await;
        assert_eq!(results.status, 200);
        assert!(
            without_timings(results.json()) == expected,
            "{process}: the async result differs from the CLI's"
        );
    }
    // Without Prefer, a quick process answers synchronously; wait=N too.
    assert_eq!(
        execute(s.addr, "modal", &cases()[0].1, None).await.status,
        200
    );
    assert_eq!(
        execute(s.addr, "modal", &cases()[0].1, Some("wait=10"))
            .await
            .status,
        200
    );
    s.stop().await;
}

async fn job_list_filters_and_pages_newest_first(kind: Kind) {
    let dir = TempDir::new("list");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let mut ids = Vec::new();
    for i in 0..7 {
        let (process, body) = if i % 2 == 0 {
            cases()[0].clone()
        } else {
            cases()[1].clone()
        };
        let r = execute(s.addr, process, &body, Some("respond-sync")).await;
        assert_eq!(r.status, 200);
        ids.push(
            r.header("location")
                .unwrap()
                .trim_start_matches("/jobs/")
                .to_string(),
        );
    }
    let all = get(s.addr, "/jobs").await.json();
    assert_eq!(all["numberMatched"], 7);
    let listed: Vec<String> = all["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["jobID"].as_str().unwrap().to_string())
        .collect();
    let mut newest_first = ids.clone();
    newest_first.reverse();
    assert_eq!(listed, newest_first);
    let modal = get(s.addr, "/jobs?processID=modal").await.json();
    assert_eq!(modal["numberMatched"], 4);
    assert!(modal["jobs"]
        .as_array()
        .unwrap()
        .iter()
        .all(|j| j["processID"] == "modal"));
    let both = get(
        s.addr,
        "/jobs?processID=modal&processID=analytic&status=successful",
    )
    .await
    .json();
    assert_eq!(both["numberMatched"], 7);
    assert_eq!(
        get(s.addr, "/jobs?status=failed,running").await.json()["numberMatched"],
        0
    );
    // Paging: 3 + 3 + 1 with next/prev links.
    let p1 = get(s.addr, "/jobs?limit=3").await.json();
    assert_eq!(p1["numberReturned"], 3);
    let next = p1["links"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["rel"] == "next")
        .unwrap()["href"]
        .as_str()
        .unwrap()
        .to_string();
    let p2 = get(s.addr, &next).await.json();
    assert_eq!(p2["jobs"][0]["jobID"], json!(newest_first[3]));
    assert!(p2["links"]
        .as_array()
        .unwrap()
        .iter()
        .any(|l| l["rel"] == "prev"));
    let p3 = get(s.addr, "/jobs?limit=3&offset=6").await.json();
    assert_eq!(p3["numberReturned"], 1);
    assert!(!p3["links"]
        .as_array()
        .unwrap()
        .iter()
        .any(|l| l["rel"] == "next"));
    for bad in [
        "/jobs?limit=0",
        "/jobs?limit=5000",
        "/jobs?limit=x",
        "/jobs?status=done",
        "/jobs?offset=-1",
        "/jobs?colour=red",
    ] {
        let r = get(s.addr, bad).await;
        assert_eq!(r.status, 400, "{bad}");
        assert_eq!(r.header("content-type"), Some("application/problem+json"));
    }
    s.stop().await;
}

async fn bad_requests_get_problems_and_store_nothing(kind: Kind) {
    let dir = TempDir::new("bad");
    let db = database(kind, &dir).await;
    let mut config = test_config(&db);
    config.max_body_bytes = 64 * 1024;
    let s = server(config).await;
    let big = format!(
        "{{\"inputs\": {{\"pad\": \"{}\"}}}}",
        "x".repeat(100 * 1024)
    );
    let deep = format!("{}1{}", "[".repeat(100), "]".repeat(100));
    let raw: Vec<(&str, String, u16, Option<&str>)> = vec![
        ("analytic", "{not json".into(), 400, None),
        ("analytic", "{\"inputs\": {\"structure\": NaN}}".into(), 400, None),
        ("analytic", "[1, 2]".into(), 422, None),
        ("analytic", big, 413, None),
        ("analytic", deep, 400, None),
        ("analytic", json!({"inputs": {"structure": {"sdof": {"mass_kg": "heavy", "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"std_n": 5}}}}).to_string(), 422, Some("/inputs/structure/sdof/mass_kg")),
        ("analytic", json!({"inputs": {"structure": {"sdof": {"mass_kg": -1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"std_n": 5}}}}).to_string(), 422, Some("/inputs/structure/sdof/mass_kg")),
        ("analytic", json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"std_n": 5}}, "options": {"grid_points": 1_000_000_000}}}).to_string(), 422, Some("/inputs/options/grid_points")),
        ("modal", json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 1_000_000_000u64}}}).to_string(), 422, Some("/inputs/discretisation/dofs")),
        ("modal", json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"elements": -4}}}).to_string(), 422, Some("/inputs/discretisation/elements")),
        ("modal", json!({"inputs": {"structure": {"tower": "atlantis"}}}).to_string(), 422, Some("/inputs/structure/tower")),
        ("modal", json!({"inputs": {"structure": {"tower": "nrel5mw-thesis"}}, "extra": 1}).to_string(), 422, Some("/extra")),
        ("no-such-process", "{\"inputs\": {}}".into(), 404, None),
    ];
    for (process, body, status, pointer) in raw {
        let r = send(
            s.addr,
            "POST",
            &format!("/processes/{process}/execution"),
            &[("Content-Type", "application/json")],
            Some(body.as_bytes()),
        )
        .await;
        assert_eq!(
            r.status,
            status,
            "{process} {}: {}",
            &body[..body.len().min(80)],
            r.body
        );
        assert_eq!(r.header("content-type"), Some("application/problem+json"));
        let p = r.json();
        assert!(p["type"].as_str().unwrap().starts_with("/problems/"));
        assert_eq!(p["status"], status);
        if let Some(ptr) = pointer {
            assert!(
                p["errors"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|e| e["pointer"] == ptr),
                "{ptr}: {p}"
            );
        }
    }
    let wrong_type = send(
        s.addr,
        "POST",
        "/processes/modal/execution",
        &[("Content-Type", "text/plain")],
        Some(b"{}"),
    )
    .await;
    assert_eq!(wrong_type.status, 415);
    assert_eq!(
        job_count(s.addr).await,
        0,
        "a rejected request stored a job"
    );
    for path in ["/jobs/does-not-exist", "/jobs/does-not-exist/results"] {
        let r = get(s.addr, path).await;
        assert_eq!(r.status, 404);
        assert_eq!(r.json()["type"], "/problems/no-such-job");
    }
    assert_eq!(
        send(s.addr, "DELETE", "/jobs/does-not-exist", &[], None)
            .await
            .status,
        404
    );
    assert_eq!(send(s.addr, "PATCH", "/jobs", &[], None).await.status, 405);
    assert_eq!(get(s.addr, "/no/such/path").await.status, 404);
    s.stop().await;
}

async fn hundred_concurrent_submissions_are_stored_once_and_complete(kind: Kind) {
    let dir = TempDir::new("concurrent");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let addr = s.addr;
    let body = cases()[0].1.clone();
    let tasks: Vec<_> = (0..100)
        .map(|_| {
            let body = body.clone();
            tokio::spawn(async move { execute(addr, "modal", &body, Some("respond-async")).await })
        })
        .collect();
    let mut ids = std::collections::HashSet::new();
    for t in tasks {
        let r = t.await.unwrap();
        assert_eq!(r.status, 201, "{}", r.body);
        assert!(ids.insert(r.json()["jobID"].as_str().unwrap().to_string()));
    }
    assert_eq!(job_count(addr).await, 100);
    for id in &ids {
        let done = wait_terminal(addr, id, Duration::from_secs(60)).await;
        assert_eq!(done["status"], "successful");
        assert_eq!(done["attempts"], 1, "job {id} ran more than once: {done}");
    }
    let done = get(addr, "/jobs?status=successful&limit=1").await.json();
    assert_eq!(done["numberMatched"], 100);
    s.stop().await;
}

async fn dismissing_a_finished_job_removes_its_results(kind: Kind) {
    let dir = TempDir::new("dismiss-done");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let r = execute(s.addr, "modal", &cases()[0].1, Some("respond-sync")).await;
    let id = r
        .header("location")
        .unwrap()
        .trim_start_matches("/jobs/")
        .to_string();
    let d = send(s.addr, "DELETE", &format!("/jobs/{id}"), &[], None).await;
    assert_eq!(d.status, 200);
    assert_eq!(d.json()["status"], "dismissed");
    let results = get(s.addr, &format!("/jobs/{id}/results")).await;
    assert_eq!(results.status, 410);
    assert_eq!(results.json()["type"], "/problems/dismissed");
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bearer_token_guards_post_and_delete() {
    let dir = TempDir::new("auth");
    let mut config = test_config(&dir.database());
    config.auth_token = Some("s3cret".into());
    let s = server(config).await;
    let body = serde_json::to_vec(&cases()[0].1).unwrap();
    let denied = send(
        s.addr,
        "POST",
        "/processes/modal/execution",
        &[("Content-Type", "application/json")],
        Some(&body),
    )
    .await;
    assert_eq!(denied.status, 401);
    assert_eq!(denied.json()["type"], "/problems/unauthorized");
    assert!(denied
        .header("www-authenticate")
        .unwrap()
        .starts_with("Bearer"));
    let wrong = send(
        s.addr,
        "POST",
        "/processes/modal/execution",
        &[
            ("Content-Type", "application/json"),
            ("Authorization", "Bearer nope"),
        ],
        Some(&body),
    )
    .await;
    assert_eq!(wrong.status, 401);
    let ok = send(
        s.addr,
        "POST",
        "/processes/modal/execution",
        &[
            ("Content-Type", "application/json"),
            ("Authorization", "Bearer s3cret"),
        ],
        Some(&body),
    )
    .await;
    assert_eq!(ok.status, 200);
    assert_eq!(get(s.addr, "/jobs").await.status, 200, "reads stay open");
    assert_eq!(
        send(s.addr, "DELETE", "/jobs/x", &[], None).await.status,
        401
    );
    assert_eq!(job_count(s.addr).await, 1);
    s.stop().await;
}

async fn a_full_queue_answers_503_with_retry_after(kind: Kind) {
    let dir = TempDir::new("queue");
    let db = database(kind, &dir).await;
    let mut config = test_config(&db);
    config.max_queued_jobs = 0;
    let s = server(config).await;
    let r = execute(s.addr, "modal", &cases()[0].1, Some("respond-async")).await;
    assert_eq!(r.status, 503);
    assert_eq!(r.header("retry-after"), Some("5"));
    assert_eq!(r.json()["limit"], 0.0);
    assert_eq!(job_count(s.addr).await, 0);
    s.stop().await;
}

/// A job a dead process left `running` is re-queued at start-up and gives the same result.
async fn jobs_left_running_by_a_dead_process_rerun_at_startup(kind: Kind) {
    let dir = TempDir::new("recover");
    let db = database(kind, &dir).await;
    let (process, body) = cases()[1].clone();
    let inputs = body["inputs"].to_string();
    {
        let store = Store::open(&db, 2).await.unwrap();
        store.insert("orphan", process, &inputs).await.unwrap();
        let claimed = store
            .claim("dead-worker", TEST_NODE, Duration::from_secs(3600))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(claimed.id, "orphan");
        store.close().await;
    }
    let s = server(test_config(&db)).await;
    let done = wait_terminal(s.addr, "orphan", Duration::from_secs(30)).await;
    assert_eq!(done["status"], "successful");
    assert_eq!(done["attempts"], 2);
    let expected = run_to_completion(process, &body["inputs"], &Silent).unwrap();
    assert!(
        get(s.addr, "/jobs/orphan/results").await.json() == expected,
        "recovered result differs"
    );
    s.stop().await;
}

/// A running job whose worker stops renewing its lease is taken back by the reaper and run
/// again. The service has one worker, kept busy, so only the hung worker can claim the job first.
async fn a_lapsed_lease_is_requeued_while_serving(kind: Kind) {
    let dir = TempDir::new("lease");
    let db = database(kind, &dir).await;
    let mut config = test_config(&db);
    config.workers = Some(1);
    let s = server(config).await;
    let busy = execute(s.addr, "pde", &endless_pde(), Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    wait_running(s.addr, &busy).await;
    let other = Store::open(&db, 2).await.unwrap();
    other
        .insert("stolen", "modal", &cases()[0].1["inputs"].to_string())
        .await
        .unwrap();
    let claimed = other
        .claim("hung-worker", "hung-node", Duration::from_millis(300))
        .await
        .unwrap()
        .unwrap();
    assert_eq!(claimed.id, "stolen");
    // The reaper (every heartbeat, 200 ms here) puts it back once the 300 ms lease lapses.
    let t0 = std::time::Instant::now();
    loop {
        let job = other.get("stolen").await.unwrap().unwrap();
        if job.status.as_str() == "accepted" {
            assert!(job.message.unwrap_or_default().contains("lease"));
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "the lapsed lease was never reclaimed"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    send(s.addr, "DELETE", &format!("/jobs/{busy}"), &[], None).await;
    let done = wait_terminal(s.addr, "stolen", Duration::from_secs(30)).await;
    assert_eq!(done["status"], "successful");
    assert_eq!(done["attempts"], 2);
    assert_eq!(done["node"], TEST_NODE, "the serving node ran it");
    // The hung worker's late result is refused: another worker claimed and finished the job.
    assert!(!other.complete("stolen", "hung-worker", "{}").await.unwrap());
    assert!(!other
        .heartbeat("stolen", "hung-worker", Duration::from_secs(1), 50, "late")
        .await
        .unwrap());
    assert_ne!(get(s.addr, "/jobs/stolen/results").await.body, "{}");
    other.close().await;
    s.stop().await;
}

/// A job interrupted on every attempt fails instead of looping.
async fn a_job_interrupted_too_often_is_abandoned(kind: Kind) {
    let dir = TempDir::new("abandon");
    let db = database(kind, &dir).await;
    {
        let store = Store::open(&db, 2).await.unwrap();
        store
            .insert("cursed", "modal", &cases()[0].1["inputs"].to_string())
            .await
            .unwrap();
        for _ in 0..3 {
            store
                .claim("dead", "dead-node", Duration::from_secs(3600))
                .await
                .unwrap()
                .unwrap();
            store.requeue_on_start("dead-node").await.unwrap();
        }
        store.close().await;
    }
    let s = server(test_config(&db)).await;
    let done = wait_terminal(s.addr, "cursed", Duration::from_secs(30)).await;
    assert_eq!(done["status"], "failed");
    let problem = get(s.addr, "/jobs/cursed/results").await;
    assert_eq!(problem.json()["type"], "/problems/abandoned");
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn served_openapi_matches_the_committed_document() {
    let dir = TempDir::new("openapi");
    let s = server(test_config(&dir.database())).await;
    let served = get(s.addr, "/openapi.json").await.json();
    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/openapi/openapi.json"))
            .unwrap(),
    )
    .unwrap();
    assert!(
        served == committed,
        "openapi/openapi.json is stale: regenerate it with `cargo run -- openapi > openapi/openapi.json`"
    );
    assert_eq!(served["openapi"], "3.1.0");
    for path in [
        "/processes/{processId}/execution",
        "/jobs/{jobId}/results",
        "/jobs",
    ] {
        assert!(served["paths"][path].is_object(), "{path}");
    }
    s.stop().await;
}

/// A PDE job that runs until it is stopped (its tolerance cannot be met).
fn endless_pde() -> Value {
    json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                      "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                      "options": {"solver": "power", "tolerance": 1e-300, "max_iterations": 1000000}}})
}

/// A PDE job of a few seconds.
fn long_pde() -> Value {
    json!({"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                      "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                      "options": {"solver": "power", "tolerance": 1e-12}}})
}

async fn wait_running(addr: std::net::SocketAddr, id: &str) {
    let t0 = std::time::Instant::now();
    loop {
        let s = get(addr, &format!("/jobs/{id}")).await.json();
        let iterating = s["message"]
            .as_str()
            .is_some_and(|m| m.starts_with("iteration"));
        if s["status"] == "running" && iterating {
            return;
        }
        assert!(t0.elapsed() < Duration::from_secs(30), "job never ran: {s}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Dismissal reaches the running solver: it stops long before it could finish (its tolerance
/// cannot be met in 10⁶ iterations) and the job stays dismissed. How fast it stops is measured
/// in `cargo bench --bench load` (dismissal latency), not asserted beside other solvers here.
async fn dismissing_a_running_job_stops_its_solver(kind: Kind) {
    let dir = TempDir::new("dismiss-running");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let r = execute(s.addr, "pde", &endless_pde(), None).await;
    assert_eq!(
        r.status, 201,
        "a long process answers asynchronously without Prefer"
    );
    let id = r.json()["jobID"].as_str().unwrap().to_string();
    wait_running(s.addr, &id).await;
    let d = send(s.addr, "DELETE", &format!("/jobs/{id}"), &[], None).await;
    assert_eq!(d.status, 200);
    assert_eq!(d.json()["status"], "dismissed");
    let t0 = std::time::Instant::now();
    loop {
        let h = get(s.addr, "/healthz").await.json();
        if h["running_jobs_here"] == 0 {
            break;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the solver still runs {:?} after the dismissal",
            t0.elapsed()
        );
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    let info = get(s.addr, &format!("/jobs/{id}")).await.json();
    assert_eq!(info["status"], "dismissed");
    assert_ne!(info["progress"], 100);
    assert_eq!(
        get(s.addr, &format!("/jobs/{id}/results")).await.status,
        410
    );
    s.stop().await;
}

/// "Newest first" must not depend on distinct millisecond timestamps: jobs stored within the
/// same millisecond keep their insertion order (the store's sequence), in listings and claims.
async fn jobs_created_in_the_same_millisecond_keep_their_order(kind: Kind) {
    let dir = TempDir::new("ties");
    let db = database(kind, &dir).await;
    let store = Store::open(&db, 2).await.unwrap();
    // Ids in no particular order (as UUIDs are), so a tie broken by id is a shuffle.
    let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
    let ids: Vec<String> = (0..300)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            format!("{x:016x}")
        })
        .collect();
    for id in &ids {
        store.insert(id, "modal", "{}").await.unwrap();
    }
    let (jobs, matched) = store
        .list(&stochtower::jobs::store::ListFilter {
            limit: 1000,
            ..Default::default()
        })
        .await
        .unwrap();
    assert_eq!(matched, 300);
    let created: Vec<i64> = jobs.iter().map(|j| j.created_ms).collect();
    let ties = created.windows(2).filter(|w| w[0] == w[1]).count();
    assert!(ties > 10, "only {ties} ties: the test would prove nothing");
    let listed: Vec<&str> = jobs.iter().map(|j| j.id.as_str()).collect();
    let newest_first: Vec<&str> = ids.iter().rev().map(|s| s.as_str()).collect();
    assert_eq!(listed, newest_first);
    for id in ids.iter().take(5) {
        let claimed = store
            .claim("test", "test", Duration::from_secs(30))
            .await
            .unwrap()
            .unwrap();
        assert_eq!(&claimed.id, id, "the queue is not first in, first out");
    }
    store.close().await;
}

/// A listed job is its stored record (every field but the inputs, which a listing does not
/// show): a queued, a running (claimed, with progress and a message), a failed (its problem
/// document) and a successful job (its result's size), under every filter and a page that
/// starts past the first; the number matched is counted under the same filter.
async fn a_listed_job_is_its_stored_record(kind: Kind) {
    use stochtower::jobs::record::JobStatus;
    use stochtower::jobs::store::ListFilter;
    let dir = TempDir::new("listed");
    let db = database(kind, &dir).await;
    let store = Store::open(&db, 2).await.unwrap();
    let lease = Duration::from_secs(30);
    for (id, process) in [("a", "modal"), ("b", "pde"), ("c", "pde"), ("d", "modal")] {
        store.insert(id, process, "{\"x\": 1}").await.unwrap();
    }
    let run = store.claim("w1", "node-1", lease).await.unwrap().unwrap();
    assert!(store
        .heartbeat(&run.id, "w1", lease, 42, "half way")
        .await
        .unwrap());
    let failed = store.claim("w2", "node-2", lease).await.unwrap().unwrap();
    assert!(store
        .fail(&failed.id, "w2", "it broke", "{\"title\": \"broken\"}")
        .await
        .unwrap());
    let done = store.claim("w3", "node-3", lease).await.unwrap().unwrap();
    assert!(store
        .complete(&done.id, "w3", "{\"result\": [1, 2, 3]}")
        .await
        .unwrap());
    let filter =
        |statuses: Vec<JobStatus>, processes: &[&str], limit: u32, offset: u64| ListFilter {
            statuses,
            process_ids: processes.iter().map(|p| p.to_string()).collect(),
            tenant: Some("default".into()),
            limit,
            offset,
        };
    for (f, want_matched, want_ids) in [
        (filter(vec![], &[], 10, 0), 4, vec!["d", "c", "b", "a"]),
        (
            filter(vec![JobStatus::Running, JobStatus::Failed], &[], 10, 0),
            2,
            vec!["b", "a"],
        ),
        (filter(vec![], &["pde"], 10, 0), 2, vec!["c", "b"]),
        (filter(vec![], &[], 2, 1), 4, vec!["c", "b"]),
        (
            filter(vec![JobStatus::Successful], &["modal"], 10, 0),
            0,
            vec![],
        ),
    ] {
        let (jobs, matched) = store.list(&f).await.unwrap();
        assert_eq!(matched, want_matched, "{f:?}");
        let ids: Vec<&str> = jobs.iter().map(|j| j.id.as_str()).collect();
        assert_eq!(ids, want_ids, "{f:?}");
        for listed in jobs {
            let mut stored = store.get(&listed.id).await.unwrap().unwrap();
            stored.inputs = listed.inputs.clone();
            assert_eq!(listed, stored, "{f:?}");
        }
    }
    let (all, _) = store.list(&filter(vec![], &[], 10, 0)).await.unwrap();
    let by_id = |id: &str| all.iter().find(|j| j.id == id).unwrap().clone();
    assert_eq!(by_id(&run.id).progress, 42);
    assert_eq!(by_id(&run.id).message.as_deref(), Some("half way"));
    assert_eq!(by_id(&run.id).node.as_deref(), Some("node-1"));
    assert!(by_id(&failed.id)
        .error
        .as_deref()
        .unwrap()
        .contains("broken"));
    assert!(by_id(&done.id).result_bytes.unwrap() > 0);
    assert_eq!(by_id("d").status, JobStatus::Accepted);
    // The number matched without a process filter (SQLite: the trigger-kept counts) is the
    // count with one (the rows themselves), status by status, through claims, ends, a
    // dismissal and a purge; the queue's count is the accepted one.
    let agree = |expected: [u64; 5]| {
        let store = &store;
        async move {
            for (status, want) in JobStatus::ALL.into_iter().zip(expected) {
                let (_, counted) = store.list(&filter(vec![status], &[], 1, 0)).await.unwrap();
                let (_, rows) = store
                    .list(&filter(vec![status], &["modal", "pde"], 1, 0))
                    .await
                    .unwrap();
                assert_eq!((counted, rows), (want, want), "{status:?}");
            }
            assert_eq!(store.queued_count().await.unwrap(), expected[0]);
        }
    };
    // accepted, running, successful, failed, dismissed
    agree([1, 1, 1, 1, 0]).await;
    store.dismiss("d").await.unwrap();
    agree([0, 1, 1, 1, 1]).await;
    tokio::time::sleep(Duration::from_millis(5)).await;
    let purged = store.purge_finished(Duration::ZERO, 100).await.unwrap();
    assert_eq!(purged, 3);
    agree([0, 1, 0, 0, 0]).await;
    store.close().await;
}

async fn a_graceful_stop_mid_job_requeues_it_and_the_next_server_finishes_it_identically(
    kind: Kind,
) {
    let dir = TempDir::new("graceful");
    let db = database(kind, &dir).await;
    let body = long_pde();
    let expected = run_to_completion("pde", &body["inputs"], &Silent).unwrap();
    let s = server(test_config(&db)).await;
    let id = execute(s.addr, "pde", &body, Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    wait_running(s.addr, &id).await;
    s.stop().await;
    let store = Store::open(&db, 2).await.unwrap();
    let job = store.get(&id).await.unwrap().unwrap();
    assert_eq!(
        job.status.as_str(),
        "accepted",
        "shutdown put it back: {job:?}"
    );
    store.close().await;
    let s = server(test_config(&db)).await;
    let done = wait_terminal(s.addr, &id, Duration::from_secs(120)).await;
    assert_eq!(done["status"], "successful");
    let mut got = get(s.addr, &format!("/jobs/{id}/results")).await.json();
    let mut want = expected.clone();
    // Wall-clock seconds differ between runs; everything else is identical.
    got["convergence"]["seconds"] = json!(0);
    want["convergence"]["seconds"] = json!(0);
    assert!(
        got == want,
        "the resumed job's result differs from a clean run"
    );
    s.stop().await;
}

async fn sigkill_of_a_spawned_server_mid_job_loses_nothing(kind: Kind) {
    use std::io::{BufRead, BufReader};
    use std::process::{Command, Stdio};
    let dir = TempDir::new("sigkill");
    let db = database(kind, &dir).await;
    let body = long_pde();
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args([
            "serve",
            "--bind",
            "127.0.0.1:0",
            "--database",
            &db,
            "--workers",
            "1",
        ])
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr: std::net::SocketAddr = line.trim().rsplit("//").next().unwrap().parse().unwrap();
    let id = execute(addr, "pde", &body, Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    let queued = execute(addr, "modal", &cases()[0].1, Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    wait_running(addr, &id).await;
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let expected = run_to_completion("pde", &body["inputs"], &Silent).unwrap();
    let s = server(test_config(&db)).await;
    for job in [&id, &queued] {
        assert_eq!(
            wait_terminal(s.addr, job, Duration::from_secs(120)).await["status"],
            "successful"
        );
    }
    let info = get(s.addr, &format!("/jobs/{id}")).await.json();
    assert_eq!(info["attempts"], 2);
    let mut got = get(s.addr, &format!("/jobs/{id}/results")).await.json();
    let mut want = expected;
    got["convergence"]["seconds"] = json!(0);
    want["convergence"]["seconds"] = json!(0);
    assert!(
        got == want,
        "the re-run after SIGKILL differs from a clean run"
    );
    s.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn presets_inputs_etags_and_dashboard_assets() {
    let dir = TempDir::new("dashboard");
    let s = server(test_config(&dir.database())).await;
    let presets = get(s.addr, "/presets").await.json();
    assert_eq!(
        presets["load_cases_iec_class_b"].as_array().unwrap().len(),
        15
    );
    assert_eq!(presets["load_cases_iec_class_b"][9]["v_ref_m_per_s"], 20.0);
    let body = cases()[0].1.clone();
    let r = execute(s.addr, "modal", &body, Some("respond-sync")).await;
    assert_eq!(
        r.status,
        200,
        "{:?} {}",
        r.headers,
        &r.body[..r.body.len().min(300)]
    );
    let id = r
        .header("location")
        .unwrap()
        .trim_start_matches("/jobs/")
        .to_string();
    assert_eq!(
        get(s.addr, &format!("/jobs/{id}/inputs")).await.json(),
        body["inputs"]
    );
    for path in [format!("/jobs/{id}"), "/jobs".to_string()] {
        let first = get(s.addr, &path).await;
        let tag = first.header("etag").unwrap().to_string();
        let again = send(s.addr, "GET", &path, &[("If-None-Match", &tag)], None).await;
        assert_eq!(again.status, 304, "{path}");
        assert!(again.body.is_empty());
    }
    let list_before = get(s.addr, "/jobs").await;
    let tag_before = list_before.header("etag").unwrap().to_string();
    execute(s.addr, "modal", &body, Some("respond-sync")).await;
    // A change: the old ETag no longer matches, and the new body and ETag differ.
    let list = send(
        s.addr,
        "GET",
        "/jobs",
        &[("If-None-Match", &tag_before)],
        None,
    )
    .await;
    assert_eq!(list.status, 200, "the stale ETag was answered 304");
    assert_ne!(list.header("etag").unwrap(), tag_before);
    assert_ne!(list.body, list_before.body);
    assert_eq!(list.json()["numberMatched"], 2);
    for (path, media) in [
        ("/dashboard/app.js", "text/javascript"),
        ("/dashboard/app.css", "text/css"),
        ("/dashboard/vendor/uPlot.iife.min.js", "text/javascript"),
        ("/dashboard/vendor/uPlot.min.css", "text/css"),
    ] {
        let a = get(s.addr, path).await;
        assert_eq!(a.status, 200, "{path}");
        assert!(a.header("content-type").unwrap().starts_with(media));
        assert!(a.body.len() > 1000, "{path}");
    }
    let page = send(s.addr, "GET", "/", &[("Accept", "text/html")], None).await;
    assert!(page.body.contains("/dashboard/app.js") && !page.body.contains("https://"));
    s.stop().await;
}

async fn server_sent_events_follow_a_job_to_its_end(kind: Kind) {
    let dir = TempDir::new("sse");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let id = execute(s.addr, "pde", &long_pde(), Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    let r = send(
        s.addr,
        "GET",
        &format!("/jobs/{id}/events"),
        &[("Accept", "text/event-stream")],
        None,
    )
    .await;
    assert_eq!(r.status, 200);
    assert!(r
        .header("content-type")
        .unwrap()
        .starts_with("text/event-stream"));
    let statuses: Vec<Value> = r
        .body
        .lines()
        .filter_map(|l| l.strip_prefix("data: "))
        .map(|d| serde_json::from_str(d).unwrap())
        .collect();
    assert!(
        statuses.len() >= 3,
        "{} events: {:?}",
        statuses.len(),
        &r.body[..r.body.len().min(300)]
    );
    assert_eq!(statuses.last().unwrap()["status"], "successful");
    assert!(statuses
        .iter()
        .any(|s| s["status"] == "running" && s["progress"].as_u64().unwrap() > 0));
    // A finished job's stream is its final status, then the end.
    let again = send(s.addr, "GET", &format!("/jobs/{id}/events"), &[], None).await;
    assert_eq!(again.body.matches("event: status").count(), 1);
    assert_eq!(get(s.addr, "/jobs/nope/events").await.status, 404);
    s.stop().await;
}

/// The body and nesting limits at their value and one beyond (defaults: 8 MiB, depth 32).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn body_size_and_depth_limits_hold_at_their_value_and_refuse_one_beyond() {
    let dir = TempDir::new("limits");
    let s = server(test_config(&dir.database())).await;
    let limit = s.service.config.max_body_bytes;
    assert_eq!(limit, 8 * 1024 * 1024);
    let modal = r#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}}"#;
    let padded = |size: usize| {
        let mut b = modal.as_bytes().to_vec();
        b.resize(size, b' ');
        b
    };
    let post = |body: Vec<u8>| async move {
        send(
            s.addr,
            "POST",
            "/processes/modal/execution",
            &[("Content-Type", "application/json")],
            Some(&body),
        )
        .await
    };
    assert_eq!(
        post(padded(limit)).await.status,
        200,
        "refused at exactly the limit"
    );
    let over = post(padded(limit + 1)).await;
    assert_eq!(over.status, 413);
    assert_eq!(over.json()["limit"], limit as f64);
    // Depth: the body object, `inputs`, then nested arrays under an unknown member (refused
    // as unknown, 422, when within the depth limit; as too deep, 400, beyond it).
    let nested = |depth: usize| {
        let arrays = depth - 2;
        format!(
            r#"{{"inputs": {{"pad": {}1{}}}}}"#,
            "[".repeat(arrays),
            "]".repeat(arrays)
        )
        .into_bytes()
    };
    let at = post(nested(32)).await;
    assert_eq!(at.status, 422, "{}", at.body);
    assert_eq!(at.json()["errors"][0]["pointer"], "/inputs/pad");
    let beyond = post(nested(33)).await;
    assert_eq!(beyond.status, 400, "{}", beyond.body);
    assert_eq!(beyond.json()["limit"], 32.0);
    assert_eq!(beyond.json()["requested"], 33.0);
    // The ignored members in their documented shape only (schemathesis sent a string).
    for (body, pointer) in [
        (
            r#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}, "outputs": "x"}"#,
            "/outputs",
        ),
        (
            r#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}, "subscriber": 3}"#,
            "/subscriber",
        ),
        (r#"{"inputs": "nrel5mw-thesis"}"#, "/inputs"),
    ] {
        let r = post(body.as_bytes().to_vec()).await;
        assert_eq!(r.status, 422, "{body}: {}", r.body);
        assert_eq!(r.json()["errors"][0]["pointer"], pointer, "{body}");
    }
    let ok = post(
        br#"{"inputs": {"structure": {"tower": "nrel5mw-thesis"}}, "outputs": {}, "subscriber": null}"#
            .to_vec(),
    ).await;
    assert_eq!(ok.status, 200, "{}", ok.body);
    assert_eq!(job_count(s.addr).await, 2);
    s.stop().await;
}

/// A transient may start from an earlier job's stationary PDF by id; the stored inputs carry
/// the PDF itself. Unknown or unfinished jobs are refused by pointer, nothing stored.
async fn a_transient_starts_from_an_earlier_jobs_pdf(kind: Kind) {
    let dir = TempDir::new("transient-job");
    let db = database(kind, &dir).await;
    let s = server(test_config(&db)).await;
    let sdof = json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}});
    let stationary = json!({"inputs": {"structure": sdof, "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}}}}});
    let r = execute(s.addr, "pde", &stationary, Some("respond-sync")).await;
    assert_eq!(r.status, 200, "{}", r.body);
    let first = r
        .header("location")
        .unwrap()
        .trim_start_matches("/jobs/")
        .to_string();
    // From that PDF, the load doubled: the mean moves from 3 m towards 6 m.
    let body = json!({"inputs": {"structure": sdof, "load": {"white_noise": {"mean_n": 60, "std_n": 5}},
        "options": {"transient": {"start": {"job": first}, "times_s": [0, 1, 20]}}}});
    let r = execute(s.addr, "pde", &body, Some("respond-sync")).await;
    assert_eq!(r.status, 200, "{}", r.body);
    let t = r.json()["transient"].clone();
    let at = |what: &str, name: &str, k: usize| t[what][name][k].as_f64().unwrap();
    // The exact start is the first job's PDF (mean 3 m); the PDE's start is that PDF
    // interpolated onto the transient's wider grid (four-point Lagrange): measured 1.6e-5 m in
    // the mean and 2.7e-6 in σ (bilinear interpolation gave −4.9e-4 m and +0.52 %).
    assert!(
        (at("exact", "mean_m", 0) - 3.0).abs() < 1e-6,
        "{}",
        t["exact"]
    );
    assert!((at("moments", "mean_m", 0) - at("exact", "mean_m", 0)).abs() < 1e-4);
    let (s0, e0) = (at("moments", "std_m", 0), at("exact", "std_m", 0));
    assert!((s0 / e0 - 1.0).abs() < 3e-5, "σ at the start {s0} vs {e0}");
    // At 20 s: measured 7e-7 m.
    assert!((at("moments", "mean_m", 2) - at("exact", "mean_m", 2)).abs() < 1e-5);
    let second = r
        .header("location")
        .unwrap()
        .trim_start_matches("/jobs/")
        .to_string();
    let stored = get(s.addr, &format!("/jobs/{second}/inputs")).await.json();
    assert!(
        stored["options"]["transient"]["start"]["pdf"]["density"].is_array(),
        "{stored}"
    );
    let before = job_count(s.addr).await;
    let mut missing = body.clone();
    missing["inputs"]["options"]["transient"]["start"] = json!({"job": "no-such-job"});
    let r = execute(s.addr, "pde", &missing, Some("respond-sync")).await;
    assert_eq!(r.status, 422, "{}", r.body);
    assert_eq!(
        r.json()["errors"][0]["pointer"],
        "/inputs/options/transient/start/job"
    );
    assert_eq!(job_count(s.addr).await, before);
    s.stop().await;
}

/// Result sizes, dismissal and retention: statusInfo carries the stored document's size; DELETE
/// of a finished job deletes its document (the store holds exactly that many bytes less); with
/// `retention_days` set, finished jobs past it are deleted with their results while a running
/// job stays.
async fn results_are_sized_freed_on_delete_and_purged_past_the_retention(kind: Kind) {
    let dir = TempDir::new("retention");
    let db = database(kind, &dir).await;
    let mut config = test_config(&db);
    config.retention_days = 6.0 / 86_400.0; // six seconds
    let s = server(config).await;
    let store = Store::open(&db, 2).await.unwrap();
    let running = execute(s.addr, "pde", &endless_pde(), Some("respond-async"))
        .await
        .json()["jobID"]
        .as_str()
        .unwrap()
        .to_string();
    let mut ids = Vec::new();
    for _ in 0..2 {
        let r = execute(s.addr, "analytic", &sdof_white(), Some("respond-async")).await;
        ids.push(r.json()["jobID"].as_str().unwrap().to_string());
    }
    let mut sizes = Vec::new();
    for id in &ids {
        let done = wait_terminal(s.addr, id, Duration::from_secs(30)).await;
        let document = get(s.addr, &format!("/jobs/{id}/results")).await.body;
        assert_eq!(done["resultBytes"].as_u64(), Some(document.len() as u64));
        sizes.push(document.len() as u64);
    }
    assert_eq!(store.result_bytes().await.unwrap(), sizes[0] + sizes[1]);
    let dismissed = send(s.addr, "DELETE", &format!("/jobs/{}", ids[1]), &[], None).await;
    assert_eq!(dismissed.status, 200);
    assert!(dismissed.json().get("resultBytes").is_none());
    assert_eq!(
        store.result_bytes().await.unwrap(),
        sizes[0],
        "the dismissed job's document is deleted"
    );
    assert_eq!(
        get(s.addr, &format!("/jobs/{}/results", ids[1]))
            .await
            .status,
        410
    );
    // Past the retention both finished jobs go, rows and documents; the running one stays.
    let t0 = std::time::Instant::now();
    while get(s.addr, &format!("/jobs/{}", ids[0])).await.status != 404
        || get(s.addr, &format!("/jobs/{}", ids[1])).await.status != 404
    {
        assert!(
            t0.elapsed() < Duration::from_secs(30),
            "finished jobs were not purged"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(
        t0.elapsed() > Duration::from_secs(3),
        "purged before the retention"
    );
    assert_eq!(store.result_bytes().await.unwrap(), 0);
    assert_eq!(
        get(s.addr, &format!("/jobs/{running}")).await.json()["status"],
        "running"
    );
    send(s.addr, "DELETE", &format!("/jobs/{running}"), &[], None).await;
    store.close().await;
    s.stop().await;
}

on_both_backends!(
    results_are_sized_freed_on_delete_and_purged_past_the_retention,
    every_process_end_to_end_sync_and_async_matches_the_cli,
    job_list_filters_and_pages_newest_first,
    bad_requests_get_problems_and_store_nothing,
    hundred_concurrent_submissions_are_stored_once_and_complete,
    dismissing_a_finished_job_removes_its_results,
    a_full_queue_answers_503_with_retry_after,
    jobs_left_running_by_a_dead_process_rerun_at_startup,
    a_lapsed_lease_is_requeued_while_serving,
    a_job_interrupted_too_often_is_abandoned,
    dismissing_a_running_job_stops_its_solver,
    jobs_created_in_the_same_millisecond_keep_their_order,
    a_listed_job_is_its_stored_record,
    a_graceful_stop_mid_job_requeues_it_and_the_next_server_finishes_it_identically,
    sigkill_of_a_spawned_server_mid_job_loses_nothing,
    server_sent_events_follow_a_job_to_its_end,
    a_transient_starts_from_an_earlier_jobs_pdf,
);
