//! `stochtower run PROCESS INPUTS.json`: results on stdout, problems on stderr with exit code 2.

use std::io::Write;
use std::process::{Command, Stdio};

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
