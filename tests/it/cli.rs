//! `stochtower run PROCESS INPUTS.json`: results on stdout, problems on stderr with exit code 2,
//! no progress drawn when stderr is not a terminal, and Ctrl-C (SIGINT) cancelling the solver.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

fn stochtower(args: &[&str], stdin: Option<&str>) -> (i32, String, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    if let Some(text) = stdin {
        child
            .stdin
            .take()
            .unwrap()
            .write_all(text.as_bytes())
            .unwrap();
    }
    drop(child.stdin.take());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn run_prints_the_results_document() {
    let dir = std::env::temp_dir().join(format!("stochtower-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("inputs.json");
    std::fs::write(
        &path,
        r#"{"inputs": {"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                      "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}}"#,
    )
    .unwrap();
    let (code, out, _) = stochtower(&["run", "analytic", path.to_str().unwrap()], None);
    assert_eq!(code, 0);
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert!((doc["displacement"]["mean_m"].as_f64().unwrap() - 3.0).abs() < 1e-12);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn run_reads_bare_inputs_from_stdin() {
    let (code, out, _) = stochtower(
        &["run", "modal", "-"],
        Some(r#"{"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 2}}"#),
    );
    assert_eq!(code, 0);
    let doc: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["modes"].as_array().unwrap().len(), 2);
}

#[test]
fn invalid_inputs_exit_2_with_the_problem_on_stderr() {
    for (process, body, pointer) in [
        (
            "analytic",
            r#"{"structure": {"sdof": {"mass_kg": -1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"std_n": 5}}}"#,
            Some("/inputs/structure/sdof/mass_kg"),
        ),
        ("analytic", "{not json", None),
        ("no-such-process", "{}", None),
    ] {
        let (code, out, err) = stochtower(&["run", process, "-"], Some(body));
        assert_eq!(code, 2, "{process} {body}: {err}");
        assert!(out.is_empty());
        let problem: Value = serde_json::from_str(&err).unwrap();
        assert!(problem["type"].as_str().unwrap().starts_with("/problems/"));
        assert!(problem["status"].as_u64().unwrap() >= 400);
        if let Some(p) = pointer {
            assert_eq!(problem["errors"][0]["pointer"], p);
        }
    }
    let (code, _, err) = stochtower(&["run", "modal", "/nonexistent/inputs.json"], None);
    assert_eq!(code, 2);
    assert!(err.contains("unreadable-inputs"));
}

/// A PDE solve stopped only by its iteration count (power steps to a tolerance they do not
/// reach): minutes of work, checking for cancellation after every step.
const ENDLESS_PDE: &str = r#"{"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
    "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
    "options": {"solver": "power", "tolerance": 1e-300, "max_iterations": 1000000}}"#;

#[test]
fn a_run_whose_stderr_is_not_a_terminal_draws_no_progress() {
    // The same PDE solve that reports every iteration, with and without --quiet: stderr (a
    // pipe here) holds nothing, stdout only the document.
    let body = r#"{"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
                   "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}"#;
    for args in [
        &["run", "pde", "-"][..],
        &["run", "--quiet", "pde", "-"][..],
    ] {
        let (code, out, err) = stochtower(args, Some(body));
        assert_eq!(code, 0, "{args:?}: {err}");
        assert_eq!(err, "", "{args:?}");
        let doc: Value = serde_json::from_str(&out).unwrap();
        assert!(doc["convergence"]["iterations"].as_u64().unwrap() > 1);
    }
}

#[cfg(unix)]
#[test]
fn ctrl_c_cancels_the_solver_and_exits_130_without_results() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .args(["run", "pde", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(ENDLESS_PDE.as_bytes())
        .unwrap();
    // Let it read its inputs and start iterating (the handler is in place before the solve).
    std::thread::sleep(Duration::from_millis(1500));
    assert!(child.try_wait().unwrap().is_none(), "the solve ended early");
    let sent = Instant::now();
    let kill = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    let took = sent.elapsed();
    // Killed by the signal itself, the status would have no code; a clean cancel exits 130.
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("cancelled by Ctrl-C"));
    assert!(
        took < Duration::from_secs(10),
        "stopped {took:?} after Ctrl-C"
    );
}

/// `stochtower openapi | head -1`: the reader closes the pipe after one line; the command ends
/// with 141 (SIGPIPE's shell status) and says nothing, instead of panicking on the write.
#[test]
fn a_reader_that_closes_the_pipe_early_ends_the_command_quietly() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_stochtower"))
        .arg("openapi")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Close the read end at once: the document (≈ 200 kB) cannot fit in the pipe's buffer.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(141), "stderr: {stderr}");
    assert!(stderr.is_empty(), "stderr: {stderr}");
}

/// `keys create` prints the key once (stdout: the key alone), `keys list` shows its prefix,
/// tenant and role and never its secret, `keys revoke` by prefix marks it revoked (a second
/// revocation exits 2), bad arguments exit 2 with the reason; `serve` on a non-loopback address
/// without keys exits 2 naming `--allow-unauthenticated`.
#[test]
fn keys_are_created_listed_and_revoked_from_the_command_line() {
    let dir = crate::common::TempDir::new("cli-keys");
    let db = dir.database();
    let (code, key, err) = stochtower(
        &[
            "keys",
            "create",
            "--database",
            &db,
            "--tenant",
            "wind",
            "--role",
            "read",
            "--name",
            "ci",
            "--expires",
            "30",
        ],
        None,
    );
    assert_eq!(code, 0, "{err}");
    let key = key.trim().to_string();
    let prefix = stochtower::jobs::keys::prefix_of(&key)
        .expect("a well-formed key")
        .to_string();
    assert!(err.contains(&prefix) && !err.contains(&key[17..]), "{err}");
    let (code, list, _) = stochtower(&["keys", "list", "--database", &db], None);
    assert_eq!(code, 0);
    let row = list
        .lines()
        .find(|l| l.starts_with(&prefix))
        .expect("listed");
    let cols: Vec<&str> = row.split('\t').collect();
    assert_eq!(&cols[1..4], &["wind", "read", "ci"]);
    assert_ne!(cols[5], "-", "expires");
    assert_eq!(cols[6], "-", "not revoked");
    assert!(!list.contains(&key[17..]), "a secret in the list");
    let (code, out, _) = stochtower(&["keys", "revoke", "--database", &db, &prefix], None);
    assert_eq!(code, 0);
    assert!(out.contains("revoked"));
    let (_, list, _) = stochtower(&["keys", "list", "--database", &db], None);
    let row = list.lines().find(|l| l.starts_with(&prefix)).unwrap();
    assert_ne!(row.split('\t').nth(6), Some("-"), "revoked");
    let (code, _, err) = stochtower(&["keys", "revoke", "--database", &db, &key], None);
    assert_eq!(code, 2, "{err}");
    for bad in [
        vec!["--tenant", "a b", "--role", "read"],
        vec!["--tenant", "t", "--role", "owner"],
        vec!["--tenant", "t", "--role", "read", "--expires", "-1"],
    ] {
        let mut args = vec!["keys", "create", "--database", &db];
        args.extend(bad.iter());
        let (code, out, err) = stochtower(&args, None);
        assert_eq!(code, 2, "{bad:?}: {err}");
        assert!(out.is_empty());
    }
    let (code, _, err) = stochtower(&["serve", "--bind", "0.0.0.0:0", "--database", &db], None);
    assert_eq!(code, 2);
    assert!(err.contains("--allow-unauthenticated"), "{err}");
}
