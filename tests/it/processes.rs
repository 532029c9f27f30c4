//! The processes end to end through their typed inputs (the same path the CLI and the service
//! take), with golden values and the validation corpus.

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::{self, run_to_completion, ProcessError};

fn run(process: &str, inputs: Value) -> Value {
    run_to_completion(process, &inputs, &Silent)
        .unwrap_or_else(|e| panic!("{process}: {:?}", e.to_problem()))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn trapezoid(x: &[Value], y: &[Value]) -> f64 {
    x.windows(2)
        .zip(y.windows(2))
        .map(|(xw, yw)| 0.5 * (f(&xw[1]) - f(&xw[0])) * (f(&yw[0]) + f(&yw[1])))
        .sum()
}

#[test]
fn modal_flexibility_route_warns_and_matches_table_6() {
    let r = run(
        "modal",
        json!({"structure": {"tower": "nrel5mw-thesis"},
               "discretisation": {"stiffness": "flexibility-matrix"}, "options": {"modes": 3}}),
    );
    let modes = r["modes"].as_array().unwrap();
    assert_eq!(modes.len(), 3);
    for (m, (fhz, k)) in modes.iter().zip([
        (0.3361, 1809033.4),
        (3.0723, 53005758.2),
        (9.1793, 426131788.5),
    ]) {
        assert!((f(&m["frequency_hz"]) - fhz).abs() < 0.5e-4);
        assert!(rel(f(&m["modal_stiffness_n_per_m"]), k) < 1e-5);
        assert_eq!(m["shape"].as_array().unwrap().len(), 20);
    }
    assert_eq!(
        r["discarded_eigenvalues_rad2_per_s2"]
            .as_array()
            .unwrap()
            .len(),
        2
    );
    assert!(r["warnings"][0]
        .as_str()
        .unwrap()
        .contains("2 non-positive eigenvalue"));
    assert_eq!(r["heights_m"].as_array().unwrap().len(), 20);
    assert!(rel(f(&r["lumped_masses_kg"][19]), 355622.2) < 1e-6);
}

#[test]
fn custom_tower_equal_to_preset_gives_preset_results_and_other_sizes_work() {
    let custom = json!({
        "height_m": 87.6, "base_outer_diameter_m": 6.0, "top_outer_diameter_m": 3.87,
        "base_wall_thickness_m": 0.0351, "top_wall_thickness_m": 0.0247,
        "youngs_modulus_pa": 210e9, "density_kg_per_m3": 8500.0,
        "rotor_mass_kg": 110000.0, "nacelle_mass_kg": 240000.0, "damping_ratio": 0.01,
        "hub_height_m": 90.55
    });
    // The preset carries the NREL 5-MW's RNA by default; a user's tower, with no rotor, the
    // point mass: compare the thesis' model of both.
    let preset = run(
        "modal",
        json!({"structure": {"tower": "nrel5mw-thesis"}, "aerodynamics": "thesis"}),
    );
    let mine = run("modal", json!({"structure": {"tower": custom.clone()}}));
    assert_eq!(preset["modes"], mine["modes"]);
    // Refining the beam (40 → 200 elements) moves the first frequency by under 0.1 %.
    let fine = run(
        "modal",
        json!({"structure": {"tower": custom.clone()}, "discretisation": {"elements": 200}}),
    );
    assert!(
        rel(
            f(&fine["modes"][0]["frequency_hz"]),
            f(&preset["modes"][0]["frequency_hz"])
        ) < 1e-3
    );
    // Ten DOFs: the first frequency stays within 0.5 % (mass lumping is coarser).
    let coarse = run(
        "modal",
        json!({"structure": {"tower": custom}, "discretisation": {"dofs": 10, "elements": 30}}),
    );
    assert_eq!(coarse["modes"].as_array().unwrap().len(), 10);
    assert!(rel(f(&coarse["modes"][0]["frequency_hz"]), 0.3361) < 5e-3);
}

#[test]
fn analytic_sdof_white_noise_moments_pdfs_and_discrete_truth() {
    let r = run(
        "analytic",
        json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}},
               "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
               "discretisation": {"time_step_s": 0.05}}),
    );
    let d = &r["displacement"];
    assert!((f(&d["mean_m"]) - 3.0).abs() < 1e-12);
    assert!(rel(f(&d["std_m"]).powi(2), 0.19764) < 2e-5);
    assert!(rel(f(&r["velocity"]["std_m_per_s"]).powi(2), 1.97008) < 5e-6);
    assert!(rel(f(&r["discrete_time"]["std_m"]), 0.44411) < 1e-5);
    // The density is N(3, 0.19764) (MODEL.md §5) point by point, within 1e-4 of its peak: a
    // check that fails for a wrong σ or formula, beside the normalisation that follows.
    let sigma = 0.19764f64.sqrt();
    let peak = 1.0 / (sigma * (2.0 * std::f64::consts::PI).sqrt());
    for (x, p) in d["pdf"]["x_m"]
        .as_array()
        .unwrap()
        .iter()
        .zip(d["pdf"]["density"].as_array().unwrap())
    {
        let z = (f(x) - 3.0) / sigma;
        assert!(
            (f(p) - peak * (-0.5 * z * z).exp()).abs() < 1e-4 * peak,
            "at {x}"
        );
    }
    // ±5σ holds 1 − 5.7e-7 of a Gaussian; 201 points integrate it to 1e-4.
    let mass = trapezoid(
        d["pdf"]["x_m"].as_array().unwrap(),
        d["pdf"]["density"].as_array().unwrap(),
    );
    assert!((mass - 1.0).abs() < 1e-4, "{mass}");
    let j = &r["joint_pdf"];
    let x = j["x_m"].as_array().unwrap();
    let v = j["v_m_per_s"].as_array().unwrap();
    let rows = j["density"].as_array().unwrap();
    assert_eq!(rows.len(), x.len());
    let row_integrals: Vec<Value> = rows
        .iter()
        .map(|row| json!(trapezoid(v, row.as_array().unwrap())))
        .collect();
    let total = trapezoid(x, &row_integrals);
    assert!((total - 1.0).abs() < 1e-3, "{total}");
    let levels = r["upcrossing"]["levels_m"].as_array().unwrap();
    assert_eq!(levels.len(), 201);
}

#[test]
fn analytic_tower_load_cases_2_and_10_mode_1() {
    for (v, mean, std) in [(4.0, 0.1180, 0.026044337), (20.0, 0.2389, 0.111607354)] {
        let r = run(
            "analytic",
            json!({"aerodynamics": "thesis", "structure": {"tower": "nrel5mw-thesis", "mode": 1},
                   "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}},
                   "discretisation": {"stiffness": "flexibility-matrix"}}),
        );
        assert!((f(&r["displacement"]["mean_m"]) - mean).abs() < 0.5e-4);
        // Table 6's rounded modal values give scipy's 0.026044337 / 0.111607354; the
        // unrounded flexibility route differs from them by < 2e-6.
        assert!(rel(f(&r["displacement"]["std_m"]), std) < 1e-5);
        assert_eq!(r["force"]["spectrum"], "kaimal");
        assert!(r["discrete_time"].is_null());
        assert!((f(&r["settings"]["wind"]["kaimal"]["length_scale_m"]) - 340.2).abs() < 1e-9);
    }
}

#[test]
fn analytic_higher_modes_use_the_top_participation() {
    let base = json!({"aerodynamics": "thesis", "structure": {"tower": "nrel5mw-thesis", "mode": 2},
                      "load": {"wind": {"v_ref_m_per_s": 20}},
                      "discretisation": {"stiffness": "flexibility-matrix"}});
    let r = run("analytic", base);
    let phi = f(&r["oscillator"]["participation"]);
    assert!((phi + 0.168547).abs() < 1e-5);
    // μ_u = φ_top² c_mean V^α / K̃.
    let mean = phi * phi * 5.515e6 * 20f64.powf(-0.85) / 53005758.2;
    assert!(rel(f(&r["displacement"]["mean_m"]), mean) < 1e-5);
}

#[test]
fn analytic_wind_ar1_forcing_keeps_the_thrust_variance() {
    let r = run(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis"},
               "load": {"wind": {"v_ref_m_per_s": 20, "forcing": "ar1"}}}),
    );
    let gain = 1.682e6 * 20f64.powf(-1.35);
    assert!(rel(f(&r["force"]["std_n"]), gain * 2.884) < 1e-9);
    assert_eq!(r["force"]["spectrum"], "ar1");
    assert!(f(&r["force"]["ar1_phi"]) > 0.99);
    assert!(r["discrete_time"]["std_m"].is_number());
    // The spectral and the exact sampled answers to the same AR(1) force agree to 1 %.
    assert!(
        rel(
            f(&r["discrete_time"]["std_m"]),
            f(&r["displacement"]["std_m"])
        ) < 0.01
    );
}

#[test]
fn ar1_fit_golden_and_thrust_parameters() {
    let r = run(
        "ar1-fit",
        json!({"load": {"wind": {"v_ref_m_per_s": 16, "turbulence_class": "B"}},
               "discretisation": {"time_step_s": 0.05}}),
    );
    assert!((f(&r["phi"]) - 0.99663).abs() < 1e-5);
    assert!((f(&r["noise_std"]) - 0.2020).abs() < 1e-4);
    assert!(rel(f(&r["variance"]), 2.464f64.powi(2)) < 1e-9);
    let gain = 1.682e6 * 16f64.powf(-1.35);
    assert!(rel(f(&r["thrust"]["noise_std_n"]), gain * f(&r["noise_std"])) < 1e-12);
    assert_eq!(
        r["spectra"]["omega_rad_per_s"].as_array().unwrap().len(),
        256
    );
    assert_eq!(r["spectra"]["target"].as_array().unwrap().len(), 256);
}

#[test]
fn ar1_fit_of_a_series_by_yule_walker() {
    // A true AR(1) series, φ = 0.5, σ = 2, mean 7: φ̂ has standard error √((1 − φ²)/n) ≈ 0.0043.
    let values = stochtower::montecarlo::synthesis::ar1(
        &mut stochtower::montecarlo::stream(21, 0),
        40_000,
        7.0,
        0.5,
        2.0,
    );
    let r = run(
        "ar1-fit",
        json!({"load": {"series": {"values": values, "time_step_s": 0.1}}}),
    );
    assert_eq!(r["method"], "yule-walker");
    assert_eq!(r["time_step_s"], json!(0.1));
    assert!((f(&r["phi"]) - 0.5).abs() < 0.02, "{}", r["phi"]);
    assert!(rel(f(&r["noise_std"]), 2.0) < 0.02, "{}", r["noise_std"]);
    assert!((f(&r["mean"]) - 7.0).abs() < 0.05, "{}", r["mean"]);
    assert!(
        rel(f(&r["variance"]), 4.0 / 0.75) < 0.05,
        "{}",
        r["variance"]
    );
}

#[test]
fn tower_drag_golden() {
    let r = run(
        "tower-drag",
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
               "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204,
                 "drag_coefficient": 0.3, "air_density_kg_per_m3": 1.25,
                 "shear_exponent": 0.14, "z_ref_m": 87.6}},
               "discretisation": {"stiffness": "flexibility-matrix"}}),
    );
    assert!(rel(f(&r["a"]), 25.0108) < 1e-5);
    assert!(rel(f(&r["b"]), 190.2907) < 1e-5);
    assert!(rel(f(&r["c"]), 362.7748) < 1e-5);
    assert!((f(&r["mean_n"]) - 399.03).abs() < 0.01);
    let w = f(&r["pdf"]["cell_width_n"]);
    let total: f64 = r["pdf"]["density"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .sum::<f64>()
        * w;
    assert!((total - f(&r["probability_on_grid"])).abs() < 1e-12);
    assert!(f(&r["probability_on_grid"]) > 1.0 - 1e-8);
    assert!((f(&r["pdf"]["r_n"][0]) - f(&r["r_c_n"]) - 0.5 * w).abs() < 1e-9);
}

/// Bad inputs: each names the field by JSON pointer.
#[test]
fn validation_corpus_names_each_field() {
    let sdof = json!({"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05});
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    let cases: Vec<(&str, Value, &str)> = vec![
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": -1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": white}),
            "/inputs/structure/sdof/mass_kg",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 0, "damping_ratio": 0.05}}, "load": white}),
            "/inputs/structure/sdof/stiffness_n_per_m",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 1.0}}, "load": white}),
            "/inputs/structure/sdof/damping_ratio",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.0}}, "load": white}),
            "/inputs/structure/sdof/damping_ratio",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": "1", "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": white}),
            "/inputs/structure/sdof/mass_kg",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"white_noise": {"std_n": -5}}}),
            "/inputs/load/white_noise/std_n",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"ar1": {"phi": 1.0, "noise_variance_n2": 1}}}),
            "/inputs/load/ar1/phi",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"ar1": {"phi": 0.5, "noise_variance_n2": -1}}}),
            "/inputs/load/ar1/noise_variance_n2",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 0}}),
            "/inputs/discretisation/time_step_s",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 1000}}),
            "/inputs/discretisation/time_step_s",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"tower_drag": {"v_ref_m_per_s": 4}}}),
            "/inputs/load/tower_drag",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"wind": {"v_ref_m_per_s": 500}}}),
            "/inputs/load/wind/v_ref_m_per_s",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"wind": {"v_ref_m_per_s": 4, "turbulence_class": "D"}}}),
            "/inputs/load/wind/turbulence_class",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"wind": {"v_ref_m_per_s": 4, "turbulence_class": "B", "sigma_v_m_per_s": 1}}}),
            "/inputs/load/wind",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"grid_points": 10_000_000}}),
            "/inputs/options/grid_points",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}}),
            "/inputs/load",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof, "tower": "nrel5mw-thesis"}, "load": white}),
            "/inputs/structure",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 100_000}}),
            "/inputs/discretisation/dofs",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 0}}),
            "/inputs/discretisation/dofs",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"elements": 1_000_000}}),
            "/inputs/discretisation/elements",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"elements": 30}}),
            "/inputs/discretisation/elements",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"stiffness": "magic"}}),
            "/inputs/discretisation/stiffness",
        ),
        (
            "modal",
            json!({"structure": {"tower": "not-a-tower"}}),
            "/inputs/structure/tower",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis", "mode": 0}}),
            "/inputs/structure/mode",
        ),
        (
            "modal",
            json!({"structure": {"tower": {"height_m": 80}}}),
            "/inputs/structure/tower/base_outer_diameter_m",
        ),
        (
            "modal",
            json!({"structure": {"tower": {"height_m": 80, "base_outer_diameter_m": 6, "top_outer_diameter_m": 4,
            "base_wall_thickness_m": 4, "top_wall_thickness_m": 0.02, "youngs_modulus_pa": 2e11, "density_kg_per_m3": 8500,
            "rotor_mass_kg": 1, "nacelle_mass_kg": 1, "damping_ratio": 0.01}}}),
            "/inputs/structure/tower/base_wall_thickness_m",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "unexpected": true}),
            "/inputs/unexpected",
        ),
        ("modal", json!([1, 2]), "/inputs"),
        (
            "tower-drag",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"tower_drag": {"v_ref_m_per_s": 4, "drag_coefficient": -1}}}),
            "/inputs/load/tower_drag/drag_coefficient",
        ),
        (
            "tower-drag",
            json!({"structure": {"sdof": sdof}, "load": {"tower_drag": {"v_ref_m_per_s": 4}}}),
            "/inputs/structure/sdof",
        ),
        (
            "ar1-fit",
            json!({"load": {"series": {"values": [1.0]}}}),
            "/inputs/load/series/values",
        ),
        (
            "ar1-fit",
            json!({"load": {"series": {"values": [1.0, 2.0, 3.0]}}, "options": {"fit_points": 5}}),
            "/inputs/options/fit_points",
        ),
    ];
    for (process, inputs, pointer) in cases {
        match run_to_completion(process, &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => assert!(
                errors.iter().any(|e| e.pointer == pointer),
                "{process} {inputs}: expected {pointer}, got {errors:?}"
            ),
            other => panic!("{process} {inputs}: expected invalid inputs, got {other:?}"),
        }
        let problem = processes::find(process)
            .unwrap()
            .prepare(&inputs, &Default::default())
            .err()
            .unwrap()
            .to_problem();
        assert_eq!(problem.status, 422);
        assert_eq!(problem.problem_type, "/problems/invalid-inputs");
    }
    assert!(matches!(
        run_to_completion("nope", &json!({}), &Silent),
        Err(ProcessError::UnknownProcess { .. })
    ));
}

fn collect_refs(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            if let Some(Value::String(r)) = m.get("$ref") {
                out.push(r.clone());
            }
            m.values().for_each(|x| collect_refs(x, out));
        }
        Value::Array(a) => a.iter().for_each(|x| collect_refs(x, out)),
        _ => {}
    }
}

#[test]
fn every_schema_is_self_contained() {
    for p in processes::registry() {
        for schema in [p.inputs_schema(), p.outputs_schema()] {
            // An object, or one of several (lifetime: a tower's document or a monopile's).
            assert!(
                schema["properties"].is_object() || schema["oneOf"].is_array(),
                "{}: {schema}",
                p.id()
            );
            let mut refs = Vec::new();
            collect_refs(&schema, &mut refs);
            for r in refs {
                let name = r
                    .strip_prefix("#/$defs/")
                    .unwrap_or_else(|| panic!("{}: {r}", p.id()));
                assert!(
                    schema["$defs"][name].is_object(),
                    "{}: dangling {r}",
                    p.id()
                );
            }
        }
    }
    let analytic = processes::find("analytic").unwrap().inputs_schema();
    assert!(analytic["required"]
        .as_array()
        .unwrap()
        .contains(&json!("load")));
}

/// Every size limit, at its value (accepted: validation only, nothing is solved) and one unit
/// beyond (refused by pointer, with the limit in the message).
#[test]
fn every_limit_is_accepted_at_its_value_and_refused_just_beyond() {
    let sdof = json!({"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05});
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    let series = |n: usize| json!({"load": {"series": {"values": (0..n).map(|i| (i % 7) as f64).collect::<Vec<_>>()}}});
    let force_pdf = |n: usize| {
        json!({"structure": {"sdof": sdof}, "load": {"force_pdf": {
            "force_n": (0..n).map(|i| i as f64).collect::<Vec<_>>(), "density": vec![1.0; n]}}})
    };
    // (process, inputs at the limit, inputs one beyond, pointer, limit as printed)
    let cases: Vec<(&str, Value, Value, &str, &str)> = vec![
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"grid_points": 20_001}}),
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"grid_points": 20_002}}),
            "/inputs/options/grid_points",
            "20001",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"joint_grid_points": 1_001}}),
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"joint_grid_points": 1_002}}),
            "/inputs/options/joint_grid_points",
            "1001",
        ),
        (
            "monte-carlo",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"joint_grid_points": 1_001}}),
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"joint_grid_points": 1_002}}),
            "/inputs/options/joint_grid_points",
            "1001",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 200}}),
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 201}}),
            "/inputs/discretisation/dofs",
            "200",
        ),
        (
            "modal",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 200, "elements": 800}}),
            json!({"structure": {"tower": "nrel5mw-thesis"}, "discretisation": {"dofs": 1, "elements": 801}}),
            "/inputs/discretisation/elements",
            "800",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 10}}),
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 10.000001}}),
            "/inputs/discretisation/time_step_s",
            "10",
        ),
        (
            "analytic",
            json!({"structure": {"sdof": sdof}, "load": {"wind": {"v_ref_m_per_s": 100}}}),
            json!({"structure": {"sdof": sdof}, "load": {"wind": {"v_ref_m_per_s": 100.00001}}}),
            "/inputs/load/wind/v_ref_m_per_s",
            "100",
        ),
        (
            "ar1-fit",
            series(1_000_000),
            series(1_000_001),
            "/inputs/load/series/values",
            "1000000",
        ),
        (
            "pde",
            force_pdf(100_000),
            force_pdf(100_001),
            "/inputs/load/force_pdf/force_n",
            "100000",
        ),
        (
            "monte-carlo",
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"duration_s": 1, "transient_s": 0, "realisations": 10_000}}),
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"duration_s": 1, "transient_s": 0, "realisations": 10_001}}),
            "/inputs/discretisation/realisations",
            "10000",
        ),
        // 2·10⁷ steps in all: (duration + transient)/Δt with a binary-exact Δt.
        (
            "monte-carlo",
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 0.0625, "duration_s": 1_249_940, "transient_s": 60}}),
            json!({"structure": {"sdof": sdof}, "load": white, "discretisation": {"time_step_s": 0.0625, "duration_s": 1_249_940.062_5, "transient_s": 60}}),
            "/inputs/discretisation/duration_s",
            "2e7",
        ),
        (
            "pde",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"max_iterations": 1_000_000, "restart": 200}}),
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"max_iterations": 1_000_001}}),
            "/inputs/options/max_iterations",
            "1000000",
        ),
        (
            "pde",
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"restart": 200}}),
            json!({"structure": {"sdof": sdof}, "load": white, "options": {"restart": 201}}),
            "/inputs/options/restart",
            "200",
        ),
    ];
    for (process, at, beyond, pointer, limit) in cases {
        let p = processes::find(process).unwrap();
        if let Err(e) = p.prepare(&at, &Default::default()) {
            panic!(
                "{process} {pointer}: refused at the limit: {:?}",
                e.to_problem()
            );
        }
        let problem = match p.prepare(&beyond, &Default::default()) {
            Ok(_) => panic!("{process} {pointer}: accepted beyond the limit"),
            Err(e) => e.to_problem(),
        };
        let named = problem
            .errors
            .iter()
            .find(|e| e.pointer == pointer)
            .unwrap_or_else(|| panic!("{process}: {pointer} not named: {problem:?}"));
        assert!(
            named.message.contains(limit),
            "{process} {pointer}: the message does not name the limit {limit}: {}",
            named.message
        );
    }
}

/// The OpenAPI document from the registry: a literal execution path per process, with its
/// inputs and results by reference, and no two schemas of one name that differ.
#[test]
fn every_process_has_its_own_execution_path_in_the_openapi_document() {
    let doc = stochtower::http::openapi::document();
    let schemas = doc["components"]["schemas"].as_object().unwrap();
    let mut seen: std::collections::BTreeMap<String, Value> = Default::default();
    for p in processes::registry() {
        let c = p.components();
        for (name, schema) in c.schemas {
            let schema = serde_json::to_value(schema).unwrap();
            if let Some(before) = seen.insert(name.clone(), schema.clone()) {
                assert_eq!(before, schema, "two schemas named {name}");
            }
            let mut refined = schema.clone();
            stochtower::processes::input::refine(&name, &mut refined);
            assert_eq!(schemas[&name], refined, "{name} in the document");
        }
        let path = format!("/processes/{}/execution", p.id());
        let op = &doc["paths"][&path]["post"];
        assert_eq!(
            op["operationId"],
            json!(format!("execute_{}", p.id().replace('-', "_"))),
            "{path}"
        );
        let body = &op["requestBody"]["content"]["application/json"]["schema"];
        assert_eq!(
            body["properties"]["inputs"]["$ref"],
            json!(format!("#/components/schemas/{}", c.inputs))
        );
        assert!(schemas.contains_key(&c.inputs) && schemas.contains_key(&c.results));
        let ok = &op["responses"]["200"]["content"]["application/json"]["schema"]["$ref"];
        assert_eq!(ok, &json!(format!("#/components/schemas/{}", c.results)));
        assert!(
            op["parameters"]
                .as_array()
                .unwrap()
                .iter()
                .all(|p| p["in"] != "path"),
            "{path} has no path parameter"
        );
    }
    assert!(doc["paths"]["/processes/{processId}/execution"]["post"].is_object());
}

/// Every process's inputs schema carries an example (the OpenAPI document's, Swagger UI's and
/// schemathesis' first request), and the example runs.
#[test]
fn every_process_example_runs() {
    for p in processes::registry() {
        let example = p.inputs_schema()["example"].clone();
        assert!(example.is_object(), "{}: no example", p.id());
        let results = run_to_completion(p.id(), &example, &Silent)
            .unwrap_or_else(|e| panic!("{}: {:?}", p.id(), e.to_problem()));
        assert_eq!(results["process"], json!(p.id()), "{}", p.id());
    }
}
