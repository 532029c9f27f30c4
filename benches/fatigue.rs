//! Fatigue benchmark: `cargo bench --bench fatigue` (issue 10's speed targets).
//!
//! 1. `lifetime` by the analytic route with its defaults — the rotor with modes 1–3 coupled
//!    through the hub (the thesis' model beside it: 3 modes), the base and every DOF below the
//!    top (20 sections),
//!    narrow-band, Dirlik and Tovo–Benasciutti — over all 15 IEC class-B cases (operating range
//!    widened to [2, 30] m/s so that every case is solved), on one core.
//! 2. Rainflow counting of a 10⁷-sample broad-band record on one core, against the PyPI
//!    `rainflow` package on the same record in the same run (`bench/rainflow_baseline.py`,
//!    skipped with a note when python3 or the package is missing).
//! 3. `lifetime` by Monte Carlo: the 15 cases × 6 realisations × 600 s on both cores.

use std::hint::black_box;
use std::io::Write;
use std::process::Command;
use std::time::Instant;

use serde_json::{json, Value};
use stochtower::fatigue::rainflow;
use stochtower::montecarlo::{stream, synthesis};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn lifetime(method: &str) -> Value {
    json!({"structure": {"tower": "nrel5mw-thesis"}, "method": method,
           "operating_range_m_per_s": [2.0, 30.0]})
}

fn main() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // `cargo bench --bench fatigue -- rainflow` runs only part 2 (without the baseline),
    // `-- analytic` only part 1.
    let only_rainflow = std::env::args().any(|a| a == "rainflow");
    if only_rainflow {
        rainflow_part(&one, false);
        return;
    }
    let only_analytic = std::env::args().any(|a| a == "analytic");
    // 1. Analytic lifetime, one core: the default (the rotor on the NREL 5-MW tower: modes 1–3
    // coupled through the hub), then the thesis' model (3 modes superposed).
    for (label, aerodynamics) in [
        ("default: the rotor", None),
        ("aerodynamics thesis", Some("thesis")),
    ] {
        let mut inputs = lifetime("analytic");
        if let Some(a) = aerodynamics {
            inputs["aerodynamics"] = json!(a);
        }
        let mut times = Vec::new();
        let mut last = Value::Null;
        one.install(|| {
            for _ in 0..15 {
                let t0 = Instant::now();
                last = run_to_completion("lifetime", &inputs, &Silent).expect("lifetime");
                times.push(t0.elapsed().as_secs_f64());
            }
        });
        let sections = last["sections"].as_array().map_or(0, Vec::len);
        let modes = last["settings"]["sections"]["modes"]
            .as_array()
            .map_or(0, Vec::len);
        let cases = last["load_cases"]
            .as_array()
            .map_or(0, |c| c.iter().filter(|c| c["operating"] == true).count());
        // What a service user gets: the cases on the pool's threads (both cores here).
        let mut both = Vec::new();
        for _ in 0..15 {
            let t0 = Instant::now();
            black_box(run_to_completion("lifetime", &inputs, &Silent).expect("lifetime"));
            both.push(t0.elapsed().as_secs_f64());
        }
        let base = &last["sections"][0];
        println!(
            "lifetime, analytic route ({label}; defaults, operating range [2, 30] m/s), one core:"
        );
        println!(
            "  {cases} load cases × {modes} mode(s) × {sections} sections × 3 spectral methods: median {:.1} ms of {} runs (min {:.1} ms)",
            1e3 * median(times.clone()),
            times.len(),
            1e3 * times.iter().copied().fold(f64::INFINITY, f64::min)
        );
        println!(
            "  base: lifetime damage Dirlik {:.3}, DEL(m 4, 10⁷) {:.2} MPa, 50-year stress {:.1} MPa",
            base["lifetime_damage"]["dirlik"]
                .as_f64()
                .unwrap_or(f64::NAN),
            base["lifetime_del_mpa"]["dirlik"]
                .as_f64()
                .unwrap_or(f64::NAN),
            base["extreme_stress_mpa"].as_f64().unwrap_or(f64::NAN)
        );
        println!(
            "  the same on {} threads: median {:.1} ms",
            rayon::current_num_threads(),
            1e3 * median(both)
        );
    }

    if only_analytic {
        return;
    }
    rainflow_part(&one, true);
    monte_carlo_part();
}

/// 2. Rainflow on a broad-band record: white noise plus a slow AR(1), 10⁷ samples.
fn rainflow_part(one: &rayon::ThreadPool, baseline: bool) {
    let n = 10_000_000;
    let mut rng = stream(7, 0);
    let slow = synthesis::ar1(&mut rng, n, 0.0, 0.995, 0.1);
    let fast = synthesis::white_noise(&mut rng, n, 0.0, 1.0);
    let record: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
    let mut rf = Vec::new();
    let mut cycles = Vec::new();
    one.install(|| {
        for _ in 0..5 {
            let t0 = Instant::now();
            cycles = black_box(rainflow::count(black_box(&record)));
            rf.push(t0.elapsed().as_secs_f64());
        }
    });
    let t = median(rf);
    let counted: f64 = cycles.iter().map(|c| c.count).sum();
    let m3: f64 = cycles.iter().map(|c| c.count * c.range.powi(3)).sum();
    println!("rainflow (ASTM E1049-85), 10⁷-sample broad-band record, one core:");
    println!(
        "  stochtower: {:.3} s, {:.1} M samples/s, {counted} cycles, Σ n S³ = {m3:.6e}",
        t,
        n as f64 / t / 1e6
    );
    if !baseline {
        return;
    }
    let path = std::env::temp_dir().join("stochtower_rainflow_bench.f64");
    let mut file = std::fs::File::create(&path).expect("temp file");
    let bytes: Vec<u8> = record.iter().flat_map(|x| x.to_le_bytes()).collect();
    file.write_all(&bytes).expect("write record");
    drop(file);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/bench/rainflow_baseline.py");
    match Command::new("python3")
        .arg(script)
        .arg(&path)
        .arg("3")
        .output()
    {
        Ok(out) if out.status.success() => {
            let line = String::from_utf8_lossy(&out.stdout);
            let v: Value = serde_json::from_str(line.trim()).unwrap_or(Value::Null);
            let secs = v["seconds"].as_f64().unwrap_or(f64::NAN);
            println!(
                "  {}: {:.3} s, {:.2} M samples/s, {} cycles, Σ n S³ = {:.6e} → stochtower {:.0}× faster",
                v["package"].as_str().unwrap_or("rainflow"),
                secs,
                n as f64 / secs / 1e6,
                v["cycles"],
                v["sum_count_range_cubed"].as_f64().unwrap_or(f64::NAN),
                secs / t
            );
        }
        Ok(out) => println!(
            "  PyPI rainflow baseline skipped: {}",
            String::from_utf8_lossy(&out.stderr)
                .lines()
                .last()
                .unwrap_or("failed")
        ),
        Err(e) => println!("  PyPI rainflow baseline skipped: python3 not found ({e})"),
    }
    let _ = std::fs::remove_file(&path);
}

/// 3. Monte Carlo lifetime on both cores.
fn monte_carlo_part() {
    let inputs = lifetime("monte-carlo");
    let mut mc = Vec::new();
    let mut last = Value::Null;
    for _ in 0..3 {
        let t0 = Instant::now();
        last = run_to_completion("lifetime", &inputs, &Silent).expect("lifetime");
        mc.push(t0.elapsed().as_secs_f64());
    }
    let base = &last["sections"][0];
    println!(
        "lifetime, Monte Carlo route (15 cases × 6 realisations × 600 s, Δt 0.05 s), {} threads:",
        rayon::current_num_threads()
    );
    println!(
        "  median {:.2} s of {} runs; base: lifetime damage rainflow {:.3}, DEL {:.2} MPa",
        median(mc),
        3,
        base["lifetime_damage"]["rainflow"]
            .as_f64()
            .unwrap_or(f64::NAN),
        base["lifetime_del_mpa"]["rainflow"]
            .as_f64()
            .unwrap_or(f64::NAN)
    );
}
