//! PDE benchmark: `cargo bench --bench pde` (release, both cores).
//!
//! 1. `simple` on the SDOF white case at twice the thesis resolution (201 × 561 × 101) against
//!    the numpy/scipy power iteration of the same scheme (`shared/bench/pde_baseline.py 0.025`),
//!    run in the same process tree when python3 with numpy and scipy is available.
//! 2. The default `moment` scheme on the thesis grid (101 × 281 × 101).
//! 3. Tower mode 1, load case 10, AR(1) forcing at the thesis resolution (200 × 200 × 100 state
//!    cells, 30 noise cells): time, iterations, time per iteration, peak memory.

use std::process::Command;
use std::time::Instant;

use serde_json::{json, Value};
use stochtower::processes::{run_to_completion, Silent};

fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|k| k.parse::<f64>().ok())
            })
        })
        .map_or(f64::NAN, |kib| kib / 1024.0)
}

fn timed(inputs: Value) -> (f64, Value) {
    let t0 = Instant::now();
    let r = run_to_completion("pde", &inputs, &Silent).expect("pde runs");
    (t0.elapsed().as_secs_f64(), r)
}

fn main() {
    let sdof = json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}});
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    println!("| case | result |");
    println!("| --- | --- |");

    // 3 first, so that the peak memory is this case's.
    let (secs, r) = timed(json!({
        "structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B", "forcing": "ar1"}},
        "discretisation": {"grid": {"x": {"cells": 200}, "v": {"cells": 200}, "force": {"cells": 100}, "noise": {"cells": 30}}},
        "options": {"tolerance": 1e-6, "restart": 20}
    }));
    let it = r["convergence"]["iterations"].as_f64().unwrap();
    println!(
        "| tower LC10 AR(1), `moment`, 200×200×100 cells + 30 noise (4.0 M cells) | {secs:.1} s, {it} operator applications (GMRES(20), L1 residual {:.1e}), {:.0} ms per application incl. Krylov work, peak RSS {:.0} MiB; σ_u = {:.5} m vs exact discrete-time {:.5} m |",
        r["convergence"]["residual"].as_f64().unwrap(),
        1e3 * secs / it,
        peak_rss_mib(),
        r["displacement"]["std_m"].as_f64().unwrap(),
        r["analytic"]["std_m"].as_f64().unwrap()
    );

    let fine = json!({"x": {"min": 0.5, "max": 5.5, "cells": 201}, "v": {"min": -7, "max": 7, "cells": 561},
                      "force": {"min": 5, "max": 55, "cells": 101}});
    let mut best = f64::INFINITY;
    let mut simple = Value::Null;
    for _ in 0..3 {
        let (secs, r) = timed(
            json!({"structure": sdof, "load": white, "discretisation": {"scheme": "simple", "grid": fine}}),
        );
        if secs < best {
            best = secs;
            simple = r;
        }
    }
    let std = simple["displacement"]["std_m"].as_f64().unwrap();
    println!(
        "| `simple`, SDOF white, 201×561×101 (best of 3) | {best:.3} s, {} operator applications (aggregation), σ_u = {std:.7} m |",
        simple["convergence"]["iterations"]
    );
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/bench/pde_baseline.py"
    );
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
                "| numpy/scipy power iteration of the same scheme (same run) | {seconds:.1} s, σ_u = {their_std:.7} m → stochtower {:.0}× faster |",
                seconds / best
            );
        }
        None => println!(
            "| numpy/scipy baseline | not run: python3 with numpy and scipy is not installed |"
        ),
    }

    let thesis = json!({"x": {"min": 0.5, "max": 5.5, "cells": 101}, "v": {"min": -7, "max": 7, "cells": 281},
                        "force": {"min": 5, "max": 55, "cells": 101}});
    let (secs, r) =
        timed(json!({"structure": sdof, "load": white, "discretisation": {"grid": thesis}}));
    println!(
        "| `moment` (default), SDOF white, 101×281×101 | {secs:.2} s, {} operator applications (GMRES(30)), σ_u = {:.6} m vs discrete-time truth 0.444107 m |",
        r["convergence"]["iterations"],
        r["displacement"]["std_m"].as_f64().unwrap()
    );
    let (secs, r) = timed(
        json!({"structure": sdof, "load": white, "discretisation": {"scheme": "simple", "grid": thesis}}),
    );
    println!(
        "| `simple`, SDOF white, 101×281×101 | {secs:.3} s, σ_u = {:.6} m (the scheme's +3.0 % bias) |",
        r["displacement"]["std_m"].as_f64().unwrap()
    );
}
