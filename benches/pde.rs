//! PDE benchmark: `cargo bench --bench pde` (release, both cores). Default options unless a
//! row says otherwise; every case runs in its own `stochtower run pde` process (the release
//! binary), so that its peak memory is its own (from `/usr/bin/time` where it exists).
//!
//! 0. The default: the NREL 5-MW tower under the rotor at 4, 8, 12 and 18 m/s on the default
//!    grid (the AR(1) thrust fitted to the mode's analytic σ and the thrust's spectrum at the
//!    mode): seconds, cells, φ, σ against the analytic one-mode σ, peak RSS.
//! 1. Tower mode 1, load case 10, the thesis' AR(1) forcing at 1 M, 4 M and 16 M state cells (+ 30 noise
//!    cells): seconds, operator applications, σ against the exact discrete-time value, peak RSS.
//! 2. The SDOF AR(1) example on the thesis' grid, noise axis shifted to hold its law.
//! 3. `simple` on the SDOF white case at twice the thesis resolution (201 × 561 × 101) against
//!    the numpy/scipy power iteration of the same scheme (`bench/pde_baseline.py 0.025`),
//!    run in the same bench when python3 has numpy and scipy.
//! 4. The default `moment` scheme on the thesis' SDOF white grid, and a transient.

use std::io::Write;
use std::process::{Command, Stdio};
use std::time::Instant;

use serde_json::{json, Value};

/// Runs `stochtower run pde` on `inputs`: (wall seconds, results, peak RSS in MiB).
fn run(inputs: &Value) -> (f64, Value, Option<f64>) {
    let binary = env!("CARGO_BIN_EXE_stochtower");
    let timed = std::path::Path::new("/usr/bin/time").exists();
    let mut cmd = if timed {
        let mut c = Command::new("/usr/bin/time");
        c.args(["-f", "PEAK_KB %M", binary]);
        c
    } else {
        Command::new(binary)
    };
    let t0 = Instant::now();
    let mut child = cmd
        .args(["run", "pde", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start stochtower");
    child
        .stdin
        .take()
        .unwrap()
        .write_all(inputs.to_string().as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    let secs = t0.elapsed().as_secs_f64();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let peak = stderr
        .lines()
        .find_map(|l| l.strip_prefix("PEAK_KB "))
        .and_then(|k| k.trim().parse::<f64>().ok())
        .map(|k| k / 1024.0);
    (secs, serde_json::from_slice(&out.stdout).unwrap(), peak)
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn rss(peak: Option<f64>) -> String {
    peak.map_or("n/a".into(), |m| format!("{m:.0} MiB"))
}

fn main() {
    let sdof = json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}});
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    println!("| case (default options unless stated) | cells | seconds | s per M cells | operator applications (fine-grid equivalents) | σ_u vs exact discrete-time | peak RSS |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for v in [4.0, 8.0, 12.0, 18.0] {
        let inputs = json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": v}}});
        let (secs, r, peak) = run(&inputs);
        let g = &r["settings"]["grid"];
        let cells: f64 = ["x", "v", "force"]
            .iter()
            .map(|a| f(&g[a]["cells"]))
            .product();
        let fit = &r["settings"]["rotor"]["thrust_fit"];
        let (std, exact) = (
            f(&r["displacement"]["std_m"]),
            f(&fit["target_response_std_m"]),
        );
        println!(
            "| default (rotor), tower {v} m/s, φ {:.5}{} | {:.2} M | {secs:.1} | {:.2} | | {std:.6} m vs analytic {exact:.6} m ({:+.1e}) | {} |",
            f(&fit["phi"]),
            if fit["exact"] == true { "" } else { " (capped)" },
            cells / 1e6,
            secs / (cells / 1e6),
            std / exact - 1.0,
            rss(peak)
        );
    }
    for (nx, nf) in [(126, 63), (200, 100), (320, 160)] {
        let inputs = json!({
            "structure": {"tower": "nrel5mw-thesis", "mode": 1},
            "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B", "forcing": "ar1"}},
            "discretisation": {"grid": {"x": {"cells": nx}, "v": {"cells": nx}, "force": {"cells": nf}, "noise": {"cells": 30}}}
        });
        let (secs, r, peak) = run(&inputs);
        let cells = (nx * nx * nf) as f64;
        let levels = r["convergence"]["levels"]
            .as_array()
            .cloned()
            .unwrap_or_default();
        let work: f64 = levels
            .iter()
            .map(|l| {
                f(&l["fine_equivalent_applications"]) * {
                    let c: f64 = l["cells"].as_array().unwrap().iter().map(f).product();
                    c / cells
                }
            })
            .sum();
        let (std, exact) = (f(&r["displacement"]["std_m"]), f(&r["analytic"]["std_m"]));
        println!(
            "| tower LC10 AR(1), {nx} × {nx} × {nf} + 30 noise | {:.1} M | {secs:.1} | {:.2} | {work:.0} ({} levels) | {std:.6} m vs {exact:.6} m ({:+.1e}) | {} |",
            cells / 1e6,
            secs / (cells / 1e6),
            levels.len(),
            std / exact - 1.0,
            rss(peak)
        );
    }
    let thesis_ar1 = json!({"structure": sdof, "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
        "discretisation": {"grid": {"x": {"min": -0.5, "max": 6.5, "cells": 141}, "v": {"min": -11, "max": 11, "cells": 441},
                                    "force": {"min": 10, "max": 50, "cells": 81}, "noise": {"min": -3.5, "max": 21.5, "cells": 51}}}});
    let (secs, r, peak) = run(&thesis_ar1);
    println!(
        "| SDOF AR(1), thesis grid 141 × 441 × 81, noise −3.5 … 21.5 (51) | 5.0 M | {secs:.1} | {:.2} | {} | {:.5} m vs {:.5} m (the grid's ±3.6σ frame; warned) | {} |",
        secs / 5.03,
        r["convergence"]["iterations"],
        f(&r["displacement"]["std_m"]),
        f(&r["analytic"]["std_m"]),
        rss(peak)
    );
    let thesis = json!({"x": {"min": 0.5, "max": 5.5, "cells": 101}, "v": {"min": -7, "max": 7, "cells": 281},
                        "force": {"min": 5, "max": 55, "cells": 101}});
    let (secs, r, _) =
        run(&json!({"structure": sdof, "load": white, "discretisation": {"grid": thesis}}));
    println!(
        "| `moment`, SDOF white, thesis grid 101 × 281 × 101 force | 28 k | {secs:.2} | | {} | {:.6} m vs {:.6} m | |",
        r["convergence"]["iterations"],
        f(&r["displacement"]["std_m"]),
        f(&r["analytic"]["std_m"])
    );
    let (secs, r, _) = run(&json!({"structure": sdof, "load": white,
        "options": {"transient": {"times_s": [0.5, 1, 2, 5, 10, 30, 60]}}}));
    let t = &r["transient"];
    let last = t["steps"].as_array().unwrap().len() - 1;
    println!(
        "| transient from rest, SDOF white, 101 × 101, 1 200 steps | 10 k | {secs:.2} | | {} steps | σ(60 s) {:.6} m vs {:.6} m | |",
        r["convergence"]["iterations"],
        f(&t["moments"]["std_m"][last]),
        f(&t["exact"]["std_m"][last])
    );

    println!();
    println!("| `simple` scheme, SDOF white, 201 × 561 × 101 (best of 3) | seconds | σ_u |");
    println!("| --- | --- | --- |");
    let fine = json!({"x": {"min": 0.5, "max": 5.5, "cells": 201}, "v": {"min": -7, "max": 7, "cells": 561},
                      "force": {"min": 5, "max": 55, "cells": 101}});
    // Default options first; beside them, labelled, a target as deep as the baseline's.
    let best_of_3 = |options: Value| {
        let mut best = f64::INFINITY;
        let mut simple = Value::Null;
        for _ in 0..3 {
            let (_, r, _) = run(&json!({"structure": sdof, "load": white,
                "discretisation": {"scheme": "simple", "grid": fine}, "options": options}));
            // The solve itself, as the baseline times its own.
            let secs = f(&r["convergence"]["seconds"]);
            if secs < best {
                best = secs;
                simple = r;
            }
        }
        (best, simple)
    };
    let (best, simple) = best_of_3(json!({}));
    let (tight_secs, tight) = best_of_3(json!({"tolerance": 1e-10}));
    println!(
        "| stochtower, default options (aggregation, marginals target 1e-5: {} operator applications) | {best:.3} | {:.7} m |",
        simple["convergence"]["iterations"],
        f(&simple["displacement"]["std_m"])
    );
    println!(
        "| stochtower, tuned: `tolerance` 1e-10 ({} operator applications) | {tight_secs:.3} | {:.7} m |",
        tight["convergence"]["iterations"],
        f(&tight["displacement"]["std_m"])
    );
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/bench/pde_baseline.py");
    let baseline = Command::new("python3")
        .args([script, "0.025"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned());
    match baseline {
        Some(out) => {
            let seconds = out
                .split("'seconds': ")
                .nth(1)
                .and_then(|s| s.split(',').next())
                .and_then(|s| s.trim().parse::<f64>().ok())
                .unwrap_or(f64::NAN);
            let their_std = out
                .split("'std': np.float64(")
                .nth(1)
                .or_else(|| out.split("'std': ").nth(1))
                .and_then(|s| s.split([')', ',']).next())
                .and_then(|s| s.trim().parse::<f64>().ok())
                .unwrap_or(f64::NAN);
            println!(
                "| numpy/scipy power iteration of the same scheme, L1 1e-10 (same run) | {seconds:.1} | {their_std:.7} m → stochtower {:.0}× faster at default options, {:.0}× tuned |",
                seconds / best,
                seconds / tight_secs
            );
        }
        None => println!(
            "| numpy/scipy baseline | not run: python3 with numpy and scipy is not installed | |"
        ),
    }
}
