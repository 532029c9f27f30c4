//! No answer changes: every dashboard preset (with each process it offers) and one input per
//! process and route, run through the same path as the CLI and the service, compared with the
//! results document committed in `tests/golden/` — number by number, within 1e-12 relative
//! (of the number, or of the largest magnitude in its array for entries near zero), every
//! other value exactly. Wall-clock fields (`seconds`) are not compared.
//!
//! The copies are regenerated only on purpose, after a change that is meant to move an
//! answer: `STOCHTOWER_BLESS=1 cargo test --test it golden` (then review the diff).

use std::path::PathBuf;

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

/// Relative tolerance of a number against its golden copy.
const RELATIVE: f64 = 1e-12;

const SDOF: &str = r#"{"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}"#;

fn sdof() -> Value {
    serde_json::from_str(SDOF).unwrap()
}

/// (name, process, inputs): the dashboard's presets (src/dashboard/app.js) with each of their
/// processes, then inputs that reach the other routes and loads.
fn cases() -> Vec<(&'static str, &'static str, Value)> {
    let white = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "discretisation": {"time_step_s": 0.05}});
    let transient = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "options": {"transient": {"start": "rest", "times_s": [0, 0.25, 0.5, 1, 1.5, 2, 3, 4, 6, 8, 10, 15, 20, 30]}}});
    let ar1 = json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}}});
    let tower_lc = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                          "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B"}}});
    let drag = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204, "drag_coefficient": 0.3,
                                "air_density_kg_per_m3": 1.25, "shear_exponent": 0.14, "z_ref_m": 87.6}}});
    let lifetime = json!({"structure": {"tower": "nrel5mw-thesis"},
        "wind_distribution": {"rayleigh": {"mean_m_per_s": 10}}, "operating_range_m_per_s": [3, 25],
        "design_life_years": 20, "availability": 1, "method": "analytic",
        "fatigue": {"sn_curve": "dnv-d", "scf": 1, "wohler_exponent": 4}, "extremes": {"return_period_years": 50}});
    let sections = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"wind": {"v_ref_m_per_s": 12, "turbulence_class": "B"}},
        "sections": {"heights_m": [0, 21.9, 43.8, 65.7]}, "fatigue": {"sn_curve": "dnv-d", "scf": 1},
        "extremes": {"duration_s": 600, "quantiles": [0.5, 0.9, 0.99]}});
    let modal = json!({"structure": {"tower": "nrel5mw-thesis"},
                       "discretisation": {"dofs": 20, "stiffness": "beam-fe", "elements": 40}});
    let oc3_waves = json!({"structure": {"monopile": {"preset": "oc3"}, "mode": 1},
        "load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10, "spectrum": "jonswap", "peak_enhancement": 3.3},
                 "wind": {"v_ref_m_per_s": 12, "turbulence_class": "B"}},
        "options": {"route": "analytic"}});
    let sea_states = json!([
        {"v_ref_m_per_s": 4, "significant_wave_height_m": 1.0, "peak_period_s": 6, "probability": 0.6},
        {"v_ref_m_per_s": 4, "significant_wave_height_m": 1.5, "peak_period_s": 7, "probability": 0.4},
        {"v_ref_m_per_s": 10, "significant_wave_height_m": 1.8, "peak_period_s": 7, "probability": 0.5},
        {"v_ref_m_per_s": 10, "significant_wave_height_m": 2.5, "peak_period_s": 8, "probability": 0.5},
        {"v_ref_m_per_s": 16, "significant_wave_height_m": 3.0, "peak_period_s": 8.5, "probability": 1},
        {"v_ref_m_per_s": 22, "significant_wave_height_m": 4.5, "peak_period_s": 10, "probability": 1}]);
    let oc3_climate = json!({"structure": {"monopile": {"preset": "oc3"}},
        "climate": {"wind_distribution": {"weibull": {"shape": 2, "scale_m_per_s": 10}}, "design_life_years": 20,
                    "availability": 1, "sn_curve": "dnv-d", "sea_states": sea_states}});
    let oc3_modal = json!({"structure": {"monopile": {"preset": "oc3"}}});
    let ar1_fit = json!({"load": {"wind": {"v_ref_m_per_s": 16, "turbulence_class": "B"}},
                         "discretisation": {"time_step_s": 0.05}});
    let elastodyn =
        std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap();
    let small_pde_grid = json!({"x": {"cells": 41}, "v": {"cells": 41}, "force": {"cells": 21}, "noise": {"cells": 15}});
    let three_cases = json!([{"v_ref_m_per_s": 6}, {"v_ref_m_per_s": 12}, {"v_ref_m_per_s": 20}]);
    let with = |base: &Value, patch: Value| {
        let mut out = base.clone();
        merge(&mut out, patch);
        out
    };
    vec![
        ("preset-sdof-white-pde", "pde", white.clone()),
        ("preset-sdof-white-analytic", "analytic", white.clone()),
        (
            "preset-sdof-white-monte-carlo",
            "monte-carlo",
            white.clone(),
        ),
        ("preset-sdof-transient-pde", "pde", transient),
        ("preset-sdof-ar1-pde", "pde", ar1.clone()),
        ("preset-sdof-ar1-analytic", "analytic", ar1.clone()),
        ("preset-sdof-ar1-monte-carlo", "monte-carlo", ar1.clone()),
        ("preset-tower-lc-analytic", "analytic", tower_lc.clone()),
        ("preset-tower-lc-pde", "pde", tower_lc.clone()),
        (
            "preset-tower-lc-monte-carlo",
            "monte-carlo",
            tower_lc.clone(),
        ),
        ("preset-tower-drag-tower-drag", "tower-drag", drag.clone()),
        ("preset-tower-drag-pde", "pde", drag.clone()),
        ("preset-tower-drag-monte-carlo", "monte-carlo", drag.clone()),
        ("preset-lifetime-base", "lifetime", lifetime.clone()),
        (
            "preset-tower-sections-analytic",
            "analytic",
            sections.clone(),
        ),
        (
            "preset-tower-sections-monte-carlo",
            "monte-carlo",
            sections.clone(),
        ),
        ("preset-tower-sections-pde", "pde", sections.clone()),
        ("preset-modal", "modal", modal),
        ("preset-oc3-waves", "offshore", oc3_waves.clone()),
        ("preset-oc3-climate", "offshore", oc3_climate.clone()),
        ("preset-oc3-modal", "modal", oc3_modal),
        ("preset-ar1-fit", "ar1-fit", ar1_fit),
        // The other routes, loads and structures.
        (
            "lifetime-thesis",
            "lifetime",
            with(&lifetime, json!({"aerodynamics": "thesis"})),
        ),
        (
            "offshore-thesis-waves",
            "offshore",
            with(&oc3_waves, json!({"aerodynamics": "thesis"})),
        ),
        (
            "offshore-thesis-climate",
            "offshore",
            with(&oc3_climate, json!({"aerodynamics": "thesis"})),
        ),
        (
            "analytic-thesis-tower-lc",
            "analytic",
            with(&tower_lc, json!({"aerodynamics": "thesis"})),
        ),
        (
            "modal-flexibility-matrix",
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"stiffness": "flexibility-matrix"}}),
        ),
        (
            "modal-elastodyn",
            "modal",
            json!({"structure": {"elastodyn": {"tower_file": elastodyn, "tower_height_m": 87.6, "top_mass_kg": 350000}}}),
        ),
        (
            "analytic-wind-ar1",
            "analytic",
            with(&tower_lc, json!({"load": {"wind": {"forcing": "ar1"}}})),
        ),
        (
            "analytic-wind-white-mode-2",
            "analytic",
            with(
                &tower_lc,
                json!({"structure": {"mode": 2}, "load": {"wind": {"forcing": "white", "hub_height_m": 100}}}),
            ),
        ),
        (
            "ar1-fit-series",
            "ar1-fit",
            json!({"load": {"series": {"values": (0..400).map(|k| ((k * 37 % 101) as f64 - 50.0) / 7.0).collect::<Vec<_>>()}}}),
        ),
        (
            "tower-drag-class-a",
            "tower-drag",
            json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                   "load": {"tower_drag": {"v_ref_m_per_s": 8, "turbulence_class": "A"}}, "options": {"grid_points": 50}}),
        ),
        (
            "pde-simple-white",
            "pde",
            with(&white, json!({"discretisation": {"scheme": "simple"}})),
        ),
        (
            "pde-force-pdf",
            "pde",
            json!({"structure": sdof(), "load": {"force_pdf": {"force_n": [0, 10, 20, 40], "density": [0, 1, 2, 0]}}}),
        ),
        (
            "pde-wind-white-gmres",
            "pde",
            with(
                &tower_lc,
                json!({"load": {"wind": {"forcing": "white"}}, "options": {"solver": "gmres"}}),
            ),
        ),
        (
            "monte-carlo-mdof-newmark",
            "monte-carlo",
            with(
                &tower_lc,
                json!({"discretisation": {"integration": "mdof-newmark", "duration_s": 300, "seed": 3}}),
            ),
        ),
        (
            "monte-carlo-force-pdf-realisations",
            "monte-carlo",
            json!({"structure": sdof(), "load": {"force_pdf": {"force_n": [0, 10, 20, 40], "density": [0, 1, 2, 0]}},
                   "discretisation": {"duration_s": 200, "realisations": 3}}),
        ),
        (
            "monte-carlo-wind-ar1-sections",
            "monte-carlo",
            with(
                &sections,
                json!({"load": {"wind": {"forcing": "ar1"}}, "structure": {"modes": [1, 2]},
                                   "discretisation": {"duration_s": 900, "time_step_s": 0.025}}),
            ),
        ),
        (
            "lifetime-monte-carlo",
            "lifetime",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load_cases": three_cases, "method": "monte-carlo",
                   "discretisation": {"duration_s": 300, "realisations": 2, "seed": 5},
                   "wind_distribution": {"weibull": {"shape": 2.2, "scale_m_per_s": 9.5}}}),
        ),
        (
            "lifetime-pde-rotor",
            "lifetime",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load_cases": three_cases, "method": "pde",
                   "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}}},
                   "sections": {"heights_m": [0, 40]}, "fatigue": {"sn_curve": "dnv-d"}}),
        ),
        (
            "lifetime-pde",
            "lifetime",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load_cases": three_cases, "method": "pde",
                   "aerodynamics": "thesis",
                   "discretisation": {"grid": small_pde_grid}, "sections": {"heights_m": [0, 40]},
                   "wind_distribution": {"rayleigh": {"iec_class": "II"}},
                   "fatigue": {"sn_curve": {"m1": 3, "log10_a1": 12.164, "m2": 5, "log10_a2": 15.606}}}),
        ),
        (
            "lifetime-histogram",
            "lifetime",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load_cases": three_cases,
                   "wind_distribution": {"histogram": {"probabilities": [0.3, 0.4, 0.1]}},
                   "fatigue": {"sn_curve": "dnv-e", "scf": 1.2, "thickness_correction": false}}),
        ),
        (
            "lifetime-monopile",
            "lifetime",
            json!({"structure": {"monopile": {"preset": "oc3"}},
                   "sea_states": sea_states, "wind_distribution": {"rayleigh": {"mean_m_per_s": 9}},
                   "fatigue": {"sn_curve": "dnv-e", "scf": 1.1}}),
        ),
        (
            "offshore-monte-carlo",
            "offshore",
            with(
                &oc3_waves,
                json!({"options": {"route": "monte-carlo", "wheeler": true},
                                    "discretisation": {"duration_s": 600, "transient_s": 100, "realisations": 2}}),
            ),
        ),
        (
            "offshore-monte-carlo-linear-drag",
            "offshore",
            with(
                &oc3_waves,
                json!({"options": {"route": "monte-carlo", "quadratic_drag": false, "relative_velocity": true},
                                    "discretisation": {"duration_s": 300, "transient_s": 60}}),
            ),
        ),
        (
            "offshore-pde",
            "offshore",
            with(
                &oc3_waves,
                json!({"options": {"route": "pde"},
                "discretisation": {"cells": {"x": 31, "v": 31, "wind": 17, "waves": 17, "wind_noise": 9, "waves_noise": 9}}}),
            ),
        ),
        (
            "offshore-pde-waves-only",
            "offshore",
            json!({"structure": {"monopile": {"preset": "oc3", "water_depth_m": 25}},
                   "load": {"waves": {"significant_wave_height_m": 8, "peak_period_s": 12, "spectrum": "pierson-moskowitz"}},
                   "options": {"route": "pde", "drag_coefficient": 2}, "discretisation": {"cells": {"x": 21, "v": 21}}}),
        ),
        (
            "offshore-climate-list",
            "offshore",
            json!({"structure": {"monopile": {"preset": "oc3"}},
                   "climate": {"cases": [
                       {"v_ref_m_per_s": 8, "significant_wave_height_m": 1.5, "peak_period_s": 7, "probability": 0.5},
                       {"v_ref_m_per_s": 14, "significant_wave_height_m": 3, "peak_period_s": 9, "probability": 0.3}],
                       "sn_curve": "dnv-e", "scf": 1.3, "wohler_exponent": 3, "availability": 0.9}}),
        ),
    ]
}

/// Merges `patch` into `base` (objects member by member, anything else replaced).
fn merge(base: &mut Value, patch: Value) {
    match (base, patch) {
        (Value::Object(b), Value::Object(p)) => {
            for (k, v) in p {
                merge(b.entry(k).or_insert(Value::Null), v);
            }
        }
        (b, p) => *b = p,
    }
}

fn golden_path(name: &str) -> PathBuf {
    PathBuf::from("tests/golden").join(format!("{name}.json"))
}

/// Differences between `got` and `want` at `path`, with the largest relative deviation seen.
fn compare(
    got: &Value,
    want: &Value,
    path: &str,
    scale: f64,
    out: &mut Vec<String>,
    worst: &mut f64,
) {
    match (got, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            if a == b {
                return;
            }
            let reference = b.abs().max(a.abs()).max(scale);
            let deviation = (a - b).abs() / reference;
            *worst = worst.max(deviation);
            if deviation.is_nan() || deviation > RELATIVE {
                out.push(format!(
                    "{path}: {a:e} against {b:e} (relative {deviation:.2e})"
                ));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            let scale = b
                .iter()
                .filter_map(Value::as_f64)
                .fold(0.0, |m: f64, x| m.max(x.abs()));
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                compare(x, y, &format!("{path}/{i}"), scale, out, worst);
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let keys_a: Vec<&String> = a.keys().collect();
            let keys_b: Vec<&String> = b.keys().collect();
            if keys_a != keys_b {
                out.push(format!("{path}: members {keys_a:?} against {keys_b:?}"));
                return;
            }
            for (k, x) in a {
                if k == "seconds" {
                    continue;
                }
                compare(x, &b[k], &format!("{path}/{k}"), 0.0, out, worst);
            }
        }
        (a, b) if a == b => {}
        (a, b) => {
            let show = |v: &Value| {
                let s = v.to_string();
                if s.len() > 120 {
                    format!("{}…", &s[..120])
                } else {
                    s
                }
            };
            out.push(format!("{path}: {} against {}", show(a), show(b)));
        }
    }
}

#[test]
fn every_results_document_equals_its_golden_copy() {
    let bless = std::env::var_os("STOCHTOWER_BLESS").is_some();
    let mut failures = Vec::new();
    for (name, process, inputs) in cases() {
        let got = run_to_completion(process, &inputs, &Silent)
            .unwrap_or_else(|e| panic!("{name}: {:?}", e.to_problem()));
        let path = golden_path(name);
        if bless {
            std::fs::create_dir_all("tests/golden").unwrap();
            std::fs::write(&path, serde_json::to_string(&got).unwrap() + "\n").unwrap();
            continue;
        }
        let want: Value = match std::fs::read_to_string(&path) {
            Ok(text) => serde_json::from_str(&text).unwrap(),
            Err(e) => {
                failures.push(format!(
                    "{name}: no golden copy at {} ({e})",
                    path.display()
                ));
                continue;
            }
        };
        let mut differences = Vec::new();
        let mut worst = 0.0;
        compare(&got, &want, "", 0.0, &mut differences, &mut worst);
        if !differences.is_empty() {
            let shown: Vec<&String> = differences.iter().take(8).collect();
            failures.push(format!(
                "{name} ({process}): {} differences, e.g. {shown:#?}",
                differences.len()
            ));
        } else if worst > 0.0 {
            eprintln!("{name}: equal within {worst:.1e} relative");
        }
    }
    assert!(
        failures.is_empty(),
        "results differ from tests/golden (regenerate on purpose with STOCHTOWER_BLESS=1 cargo test --test it golden):\n{}",
        failures.join("\n")
    );
}

#[test]
fn the_comparison_catches_a_change() {
    let want = json!({"a": [1.0, 2.0, 1e-20], "b": "x", "seconds": 3.0});
    let mut out = Vec::new();
    let mut worst = 0.0;
    compare(
        &json!({"a": [1.0, 2.0, 2e-20], "b": "x", "seconds": 9.0}),
        &want,
        "",
        0.0,
        &mut out,
        &mut worst,
    );
    assert!(
        out.is_empty(),
        "{out:?}: near-zero entries scale with their array"
    );
    compare(
        &json!({"a": [1.0 + 1e-9, 2.0, 1e-20], "b": "x", "seconds": 3.0}),
        &want,
        "",
        0.0,
        &mut out,
        &mut worst,
    );
    assert_eq!(out.len(), 1, "{out:?}");
    compare(
        &json!({"a": [1.0, 2.0, 1e-20], "b": "y", "seconds": 3.0}),
        &want,
        "",
        0.0,
        &mut out,
        &mut worst,
    );
    assert_eq!(out.len(), 2, "{out:?}");
}
