//! Teams on one service (`auth = "keys"`): API keys, job ownership, roles, quotas and the rate
//! limit, on both backends. Each test starts the real service on a port and talks HTTP to it.

use std::time::{Duration, Instant};

use serde_json::{json, Value};
use stochtower::config::{AuthMode, Config, TenantLimits};
use stochtower::jobs::keys::{self, Role};
use stochtower::jobs::Store;

use crate::common::{self, send, server, test_config, Kind, Reply, TempDir};

fn keyed(database: &str) -> Config {
    Config {
        auth: AuthMode::Keys,
        ..test_config(database)
    }
}

/// A new key of `tenant` with `role`, stored.
async fn key(store: &Store, tenant: &str, role: Role) -> String {
    let (key, record) = keys::generate(tenant, role, Some("test".into()), None).unwrap();
    store.create_key(&record).await.unwrap();
    key
}

async fn call(
    addr: std::net::SocketAddr,
    method: &str,
    path: &str,
    key: Option<&str>,
    body: Option<&Value>,
) -> Reply {
    let auth = key.map(|k| format!("Bearer {k}"));
    let mut headers = vec![("Content-Type", "application/json")];
    if let Some(a) = &auth {
        headers.push(("Authorization", a.as_str()));
    }
    headers.push(("Prefer", "respond-async"));
    let text = body.map(|b| serde_json::to_vec(&json!({ "inputs": b })).unwrap());
    send(addr, method, path, &headers, text.as_deref()).await
}

fn modal() -> Value {
    json!({"structure": {"tower": "nrel5mw-thesis"}})
}

async fn submit(addr: std::net::SocketAddr, key: &str) -> Reply {
    call(
        addr,
        "POST",
        "/processes/modal/execution",
        Some(key),
        Some(&modal()),
    )
    .await
}

/// Another tenant's job answers exactly as an unknown id on every job route (status, results,
/// inputs, events, DELETE) and as the start of a PDE transient; `GET /jobs` lists the caller's
/// tenant, an admin's every tenant's; a read key reads but cannot submit or dismiss (403); no
/// key is a 401 with `WWW-Authenticate` everywhere but the open routes; the legacy `auth_token`
/// is one more admin key.
async fn tenants_own_their_jobs(kind: Kind) {
    let dir = TempDir::new("tenants");
    let db = common::database(kind, &dir).await;
    let node = server(Config {
        auth_token: Some("legacy-token-0123456789".into()),
        ..keyed(&db)
    })
    .await;
    let addr = node.addr;
    let store = &node.service.store;
    let a = key(store, "team-a", Role::Submit).await;
    let a_read = key(store, "team-a", Role::Read).await;
    let b = key(store, "team-b", Role::Submit).await;
    let admin = key(store, "ops", Role::Admin).await;
    // Open routes and refused ones.
    for open in [
        "/",
        "/conformance",
        "/healthz",
        "/openapi.json",
        "/dashboard/app.js",
    ] {
        assert_eq!(
            call(addr, "GET", open, None, None).await.status,
            200,
            "{open}"
        );
    }
    for closed in ["/jobs", "/processes", "/presets", "/processes/modal"] {
        let r = call(addr, "GET", closed, None, None).await;
        assert_eq!(r.status, 401, "{closed}");
        assert!(r.header("WWW-Authenticate").unwrap().starts_with("Bearer"));
        assert_eq!(r.json()["type"], "/problems/unauthorized");
        let wrong = call(
            addr,
            "GET",
            closed,
            Some(&b.replace('a', "b").replace('1', "2")),
            None,
        )
        .await;
        assert_eq!(wrong.status, 401, "{closed}");
    }
    let r = submit(addr, &a).await;
    assert_eq!(r.status, 201, "{}", r.body);
    let id = r.json()["jobID"].as_str().unwrap().to_string();
    let done = wait(addr, &a, &id).await;
    assert_eq!(done["status"], "successful");
    let unknown = "00000000-0000-4000-8000-000000000000";
    for route in ["", "/results", "/inputs", "/events"] {
        let theirs = call(addr, "GET", &format!("/jobs/{id}{route}"), Some(&b), None).await;
        let none = call(
            addr,
            "GET",
            &format!("/jobs/{unknown}{route}"),
            Some(&b),
            None,
        )
        .await;
        assert_eq!(theirs.status, 404, "{route}: {}", theirs.body);
        assert_eq!(
            theirs.body.replace(&id, unknown),
            none.body,
            "{route}: another tenant's job must read as an unknown one"
        );
        let mine = call(
            addr,
            "GET",
            &format!("/jobs/{id}{route}"),
            Some(&a_read),
            None,
        )
        .await;
        assert_eq!(mine.status, 200, "{route}");
        let all = call(
            addr,
            "GET",
            &format!("/jobs/{id}{route}"),
            Some(&admin),
            None,
        )
        .await;
        assert_eq!(all.status, 200, "{route}");
    }
    let theirs = call(addr, "DELETE", &format!("/jobs/{id}"), Some(&b), None).await;
    assert_eq!(theirs.status, 404);
    // A PDE transient from another tenant's job: "no job", as an unknown id.
    let transient = json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
        "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "options": {"transient": {"start": {"job": id}, "times_s": [1.0]}}});
    let r = call(
        addr,
        "POST",
        "/processes/pde/execution",
        Some(&b),
        Some(&transient),
    )
    .await;
    assert_eq!(r.status, 422, "{}", r.body);
    assert!(r.body.contains(&format!("no job {id}")), "{}", r.body);
    // Listings.
    let count = |r: Reply| r.json()["numberMatched"].as_u64().unwrap();
    assert_eq!(count(call(addr, "GET", "/jobs", Some(&a), None).await), 1);
    assert_eq!(
        count(call(addr, "GET", "/jobs", Some(&a_read), None).await),
        1
    );
    assert_eq!(count(call(addr, "GET", "/jobs", Some(&b), None).await), 0);
    let rb = submit(addr, &b).await;
    assert_eq!(rb.status, 201);
    assert_eq!(count(call(addr, "GET", "/jobs", Some(&b), None).await), 1);
    assert_eq!(
        count(call(addr, "GET", "/jobs", Some(&admin), None).await),
        2
    );
    let legacy = "legacy-token-0123456789";
    assert_eq!(
        count(call(addr, "GET", "/jobs", Some(legacy), None).await),
        2
    );
    // A read key: 403 on POST and DELETE, nothing stored or dismissed.
    let r = submit(addr, &a_read).await;
    assert_eq!(r.status, 403, "{}", r.body);
    assert_eq!(r.json()["type"], "/problems/forbidden");
    let r = call(addr, "DELETE", &format!("/jobs/{id}"), Some(&a_read), None).await;
    assert_eq!(r.status, 403);
    assert_eq!(count(call(addr, "GET", "/jobs", Some(&a), None).await), 1);
    // The owner dismisses it.
    let r = call(addr, "DELETE", &format!("/jobs/{id}"), Some(&a), None).await;
    assert_eq!(r.status, 200);
    assert_eq!(r.json()["status"], "dismissed");
    // Jobs stored without keys belong to `default`: seen by an admin only.
    store.insert("old-job", "modal", "{}").await.unwrap();
    let r = call(addr, "GET", "/jobs/old-job", Some(&a), None).await;
    assert_eq!(r.status, 404);
    let r = call(addr, "GET", "/jobs/old-job", Some(&admin), None).await;
    assert_eq!(r.status, 200);
    node.stop().await;
}

async fn wait(addr: std::net::SocketAddr, key: &str, id: &str) -> Value {
    let t0 = Instant::now();
    loop {
        let s = call(addr, "GET", &format!("/jobs/{id}"), Some(key), None)
            .await
            .json();
        if matches!(
            s["status"].as_str(),
            Some("successful" | "failed" | "dismissed")
        ) {
            return s;
        }
        assert!(t0.elapsed() < Duration::from_secs(60), "{s}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Each quota at its value and one past: a tenant with `quota_active_jobs = 2` (its override;
/// no workers, so its jobs stay queued) has two accepted and the third refused with 429,
/// `Retry-After` and the limit, while another tenant submits; a tenant whose stored results
/// reach `quota_result_bytes` is refused its next submission, the job that ran untouched.
async fn quotas_hold_at_their_value(kind: Kind) {
    let dir = TempDir::new("quotas");
    let db = common::database(kind, &dir).await;
    let mut tenants = std::collections::BTreeMap::new();
    for t in ["small", "burst"] {
        tenants.insert(
            t.to_string(),
            TenantLimits {
                quota_active_jobs: Some(2),
                ..Default::default()
            },
        );
    }
    let node = server(Config {
        workers: Some(0),
        tenants: tenants.clone(),
        ..keyed(&db)
    })
    .await;
    let addr = node.addr;
    let small = key(&node.service.store, "small", Role::Submit).await;
    let other = key(&node.service.store, "other", Role::Submit).await;
    for _ in 0..2 {
        assert_eq!(submit(addr, &small).await.status, 201);
    }
    let r = submit(addr, &small).await;
    assert_eq!(r.status, 429, "{}", r.body);
    assert_eq!(r.json()["type"], "/problems/quota-active-jobs");
    assert_eq!(r.json()["limit"], 2.0);
    assert!(r.header("Retry-After").is_some());
    assert_eq!(submit(addr, &other).await.status, 201);
    // Atomic across nodes: 20 submissions at once through two nodes for a tenant of quota 2
    // with none active: exactly 2 stored.
    let second = server(Config {
        workers: Some(0),
        node_name: Some("node-2".into()),
        tenants: tenants.clone(),
        ..keyed(&db)
    })
    .await;
    let burst = key(&node.service.store, "burst", Role::Submit).await;
    let tasks: Vec<_> = (0..20)
        .map(|i| {
            let k = burst.clone();
            let at = if i % 2 == 0 { addr } else { second.addr };
            tokio::spawn(async move { submit(at, &k).await.status })
        })
        .collect();
    let mut statuses = Vec::new();
    for t in tasks {
        statuses.push(t.await.unwrap());
    }
    let accepted = statuses.iter().filter(|s| **s == 201).count();
    assert_eq!(accepted, 2, "{statuses:?}");
    assert!(
        statuses.iter().all(|s| *s == 201 || *s == 429),
        "{statuses:?}"
    );
    second.stop().await;
    node.stop().await;
    // Result bytes: one job's results are stored, then the tenant is at its quota.
    let dir2 = TempDir::new("quotas-bytes");
    let db2 = common::database(kind, &dir2).await;
    tenants.insert(
        "small".to_string(),
        TenantLimits {
            quota_result_bytes: Some(1),
            ..Default::default()
        },
    );
    let node = server(Config {
        tenants,
        ..keyed(&db2)
    })
    .await;
    let addr = node.addr;
    let small = key(&node.service.store, "small", Role::Submit).await;
    let r = submit(addr, &small).await;
    assert_eq!(r.status, 201, "{}", r.body);
    let id = r.json()["jobID"].as_str().unwrap().to_string();
    assert_eq!(wait(addr, &small, &id).await["status"], "successful");
    let r = submit(addr, &small).await;
    assert_eq!(r.status, 429, "{}", r.body);
    assert_eq!(r.json()["type"], "/problems/quota-result-bytes");
    let results = call(
        addr,
        "GET",
        &format!("/jobs/{id}/results"),
        Some(&small),
        None,
    )
    .await;
    assert_eq!(results.status, 200);
    // At the quota and one past it: a second node on the same database whose quota is the
    // stored bytes refuses, one whose quota is a byte more accepts.
    let stored = wait(addr, &small, &id).await["resultBytes"]
        .as_u64()
        .unwrap();
    for (quota, status) in [(stored, 429), (stored + 1, 201)] {
        let mut t = std::collections::BTreeMap::new();
        t.insert(
            "small".to_string(),
            TenantLimits {
                quota_result_bytes: Some(quota),
                ..Default::default()
            },
        );
        let other = server(Config {
            workers: Some(0),
            node_name: Some(format!("node-{quota}")),
            tenants: t,
            ..keyed(&db2)
        })
        .await;
        let r = submit(other.addr, &small).await;
        assert_eq!(
            r.status, status,
            "quota {quota} with {stored} stored: {}",
            r.body
        );
        if status == 201 {
            let extra = r.json()["jobID"].as_str().unwrap().to_string();
            call(
                other.addr,
                "DELETE",
                &format!("/jobs/{extra}"),
                Some(&small),
                None,
            )
            .await;
        }
        other.stop().await;
    }
    // Dismissing it frees the space: the next submission is accepted.
    call(addr, "DELETE", &format!("/jobs/{id}"), Some(&small), None).await;
    assert_eq!(submit(addr, &small).await.status, 201);
    node.stop().await;
}

/// A key revoked through one node is refused by another on the same database within the
/// bound the README states (3 s: the cache holds a lookup 2 s).
async fn a_revoked_key_is_refused_on_a_second_node_within_the_bound(kind: Kind) {
    let dir = TempDir::new("revoke");
    let db = common::database(kind, &dir).await;
    let one = server(Config {
        node_name: Some("node-1".into()),
        ..keyed(&db)
    })
    .await;
    let two = server(Config {
        node_name: Some("node-2".into()),
        workers: Some(0),
        ..keyed(&db)
    })
    .await;
    let k = key(&one.service.store, "t", Role::Read).await;
    assert_eq!(
        call(two.addr, "GET", "/jobs", Some(&k), None).await.status,
        200
    );
    let prefix = keys::prefix_of(&k).unwrap().to_string();
    assert!(one.service.store.revoke_key(&prefix).await.unwrap());
    let t0 = Instant::now();
    loop {
        let s = call(two.addr, "GET", "/jobs", Some(&k), None).await.status;
        if s == 401 {
            break;
        }
        assert_eq!(s, 200);
        assert!(
            t0.elapsed() < Duration::from_secs(3),
            "still served after 3 s"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    eprintln!("refused on the second node after {:?}", t0.elapsed());
    // "Last used" reaches the database off the request path.
    tokio::time::sleep(stochtower::http::auth::TOUCH_EVERY + Duration::from_secs(1)).await;
    let rec = one.service.store.find_key(&prefix).await.unwrap().unwrap();
    assert!(
        rec.last_used_ms.is_some() && rec.revoked_ms.is_some(),
        "{rec:?}"
    );
    one.stop().await;
    two.stop().await;
}

/// The key's plaintext is nowhere in the database (the SQLite file and its WAL, or every
/// PostgreSQL row of the keys and jobs), nor in a job's inputs or results; its hash is.
async fn the_plaintext_key_is_not_stored(kind: Kind) {
    let dir = TempDir::new("plaintext");
    let db = common::database(kind, &dir).await;
    let node = server(keyed(&db)).await;
    let k = key(&node.service.store, "t", Role::Submit).await;
    let r = submit(node.addr, &k).await;
    let id = r.json()["jobID"].as_str().unwrap().to_string();
    wait(node.addr, &k, &id).await;
    let secret = &k[17..];
    let hash = keys::hash(&k);
    let text = match kind {
        Kind::Sqlite => {
            let mut all = Vec::new();
            for entry in std::fs::read_dir(&dir.0).unwrap() {
                all.extend(std::fs::read(entry.unwrap().path()).unwrap());
            }
            String::from_utf8_lossy(&all).into_owned()
        }
        Kind::Postgres => {
            use sqlx::Row;
            let pool = sqlx::PgPool::connect(&db).await.unwrap();
            let mut out = String::new();
            for table in ["api_keys", "jobs", "results"] {
                let rows = sqlx::query(sqlx::AssertSqlSafe(format!(
                    "SELECT row_to_json(t)::text AS j FROM {table} t"
                )))
                .fetch_all(&pool)
                .await
                .unwrap();
                for r in rows {
                    out += &r.get::<String, _>("j");
                }
            }
            pool.close().await;
            out
        }
    };
    assert!(text.contains(&hash), "the hash is stored");
    assert!(
        !text.contains(secret),
        "the key's secret is in the database"
    );
    node.stop().await;
}

on_both_backends!(
    tenants_own_their_jobs,
    quotas_hold_at_their_value,
    a_revoked_key_is_refused_on_a_second_node_within_the_bound,
    the_plaintext_key_is_not_stored,
    the_rate_limit_is_a_token_bucket_per_key,
    a_flood_of_wrong_keys_is_refused_while_a_good_key_is_served,
);

/// A key's token bucket on one node: `rate_limit_burst` requests at once, then 429 with
/// `Retry-After`, then served again after the refill; another key is not affected.
async fn the_rate_limit_is_a_token_bucket_per_key(kind: Kind) {
    let dir = TempDir::new("rate");
    let db = common::database(kind, &dir).await;
    let node = server(Config {
        rate_limit_per_s: 2.0,
        rate_limit_burst: 3,
        ..keyed(&db)
    })
    .await;
    let k = key(&node.service.store, "t", Role::Read).await;
    let other = key(&node.service.store, "t", Role::Read).await;
    for _ in 0..3 {
        assert_eq!(
            call(node.addr, "GET", "/jobs", Some(&k), None).await.status,
            200
        );
    }
    let r = call(node.addr, "GET", "/jobs", Some(&k), None).await;
    assert_eq!(r.status, 429, "{}", r.body);
    assert_eq!(r.json()["type"], "/problems/rate-limited");
    assert_eq!(r.header("Retry-After"), Some("1"));
    assert_eq!(
        call(node.addr, "GET", "/jobs", Some(&other), None)
            .await
            .status,
        200
    );
    tokio::time::sleep(Duration::from_millis(600)).await;
    assert_eq!(
        call(node.addr, "GET", "/jobs", Some(&k), None).await.status,
        200
    );
    node.stop().await;
}

/// 1 000 wrong keys in a burst (well-formed unknown ones, half of them malformed) are all 401
/// and counted, while a good key is served throughout.
async fn a_flood_of_wrong_keys_is_refused_while_a_good_key_is_served(kind: Kind) {
    let dir = TempDir::new("flood");
    let db = common::database(kind, &dir).await;
    let node = server(keyed(&db)).await;
    let good = key(&node.service.store, "t", Role::Read).await;
    let addr = node.addr;
    let mut tasks = Vec::new();
    for i in 0..1000u32 {
        let wrong = if i % 2 == 0 {
            let (k, _) = keys::generate("x", Role::Admin, None, None).unwrap();
            k
        } else {
            format!("not-a-key-{i}")
        };
        tasks.push(tokio::spawn(async move {
            call(addr, "GET", "/jobs", Some(&wrong), None).await.status
        }));
        if i % 100 == 0 {
            assert_eq!(
                call(addr, "GET", "/jobs", Some(&good), None).await.status,
                200
            );
        }
    }
    for t in tasks {
        assert_eq!(t.await.unwrap(), 401);
    }
    assert_eq!(
        node.auth
            .failures
            .load(std::sync::atomic::Ordering::Relaxed),
        1000,
        "every failed authentication counted"
    );
    node.stop().await;
}

/// `serve` refuses a non-loopback bind with `auth = "none"` unless allowed; loopback, or keys,
/// start.
#[test]
fn an_unauthenticated_service_is_not_exposed_by_accident() {
    let at = |bind: &str, auth: AuthMode| Config {
        bind: bind.into(),
        auth,
        ..Default::default()
    };
    assert!(at("0.0.0.0:8080", AuthMode::None).exposure(false).is_some());
    assert!(at("0.0.0.0:8080", AuthMode::None).exposure(true).is_none());
    assert!(at("0.0.0.0:8080", AuthMode::Keys).exposure(false).is_none());
    assert!(at("127.0.0.1:8080", AuthMode::None)
        .exposure(false)
        .is_none());
    assert!(at("[::1]:8080", AuthMode::None).exposure(false).is_none());
}
