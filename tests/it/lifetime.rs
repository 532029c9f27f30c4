//! Sections, fatigue, extremes and the lifetime through the processes (issue 10): the spectral
//! methods against hours of Monte Carlo rainflow on the tower base, the Poisson maximum against
//! Davenport and block maxima, the PDE's level-crossing damage against rainflow on the
//! non-Gaussian drag response, the lifetime against its cases recombined here, and the
//! validation of the new inputs.

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::{run_to_completion, ProcessError};

fn run(process: &str, inputs: Value) -> Value {
    run_to_completion(process, &inputs, &Silent)
        .unwrap_or_else(|e| panic!("{process}: {:?}", e.to_problem()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// One slope (m = 3, curve D's first), no thickness factor: Rychlik's bound applies as stated.
fn single_slope() -> Value {
    json!({"sn_curve": {"m1": 3, "log10_a1": 12.164}, "thickness_correction": false})
}

/// Load case 6 (12 m/s, Kaimal), modes 1–3, the base: quasi-static turbulence plus the first
/// resonance (α₂ ≈ 0.34). Ten hours of Monte Carlo at Δt 0.02 s (mode 3 at 9.2 Hz sampled five
/// times a period; Δt 0.01 s moves rainflow by 0.2 %) are the reference. Measured over three
/// seeds (spread 0.4 %): narrow-band 1.197, Dirlik 1.177, Tovo–Benasciutti 1.098 of rainflow;
/// DEL (m 4) +6.6 %, +5.3 %, +4.1 %.
#[test]
fn tower_base_spectral_methods_against_ten_hours_of_rainflow() {
    let base = json!({"aerodynamics": "thesis", "structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 12}},
        "sections": {"heights_m": [0.0]}, "fatigue": single_slope()});
    let analytic = run("analytic", base.clone());
    let mut mc_inputs = base;
    mc_inputs["discretisation"] = json!({"duration_s": 36000, "time_step_s": 0.02, "seed": 1});
    let mc = run("monte-carlo", mc_inputs);
    let a = &analytic["sections"][0];
    let m = &mc["sections"][0];
    // Mean: F̄ H (D/2)/I with the thesis tower's base from the reference table and the thrust
    // model's mean at 12 m/s (above the 11 m/s split: 5.515e6·V^−0.85 N).
    let table: Value = serde_json::from_str(
        &std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/data/tower_nrel5mw_thesis.json"
        ))
        .expect("reference tower"),
    )
    .unwrap();
    let thrust = 5.515e6 * 12f64.powf(-0.85);
    let lever = f(&table["height_m"]);
    let per_moment = f(&a["stress_per_moment_mpa_per_n_m"]);
    let d = f(&table["base_outer_diameter_m"]);
    let t = f(&table["base_wall_thickness_m"]);
    let i = std::f64::consts::PI / 64.0 * (d.powi(4) - (d - 2.0 * t).powi(4));
    assert!((per_moment / (0.5 * d / i * 1e-6) - 1.0).abs() < 1e-9);
    let mean = f(&a["stress"]["mean_mpa"]);
    assert!(
        (mean / (thrust * lever * per_moment) - 1.0).abs() < 1e-3,
        "{mean}"
    );
    assert!((f(&m["stress"]["mean_mpa"]) / mean - 1.0).abs() < 2e-3);
    // σ: the cross-spectral superposition against the simulated modes (measured 0.03 %).
    let sd = f(&a["stress"]["std_mpa"]);
    assert!(
        (f(&m["stress"]["std_mpa"]) / sd - 1.0).abs() < 0.01,
        "σ {sd}"
    );
    let alpha2 = f(&a["fatigue"]["irregularity_factor"]);
    assert!(alpha2 > 0.3 && alpha2 < 0.4, "α₂ {alpha2}");
    let rf = f(&m["fatigue"]["damage_per_hour"]["rainflow"]);
    let dmg = |k: &str| f(&a["fatigue"]["damage_per_hour"][k]);
    // Rychlik: for a Gaussian process the narrow-band damage bounds rainflow's from above.
    assert!(dmg("narrow_band") >= rf);
    for (k, measured) in [
        ("narrow_band", 1.197),
        ("dirlik", 1.177),
        ("tovo_benasciutti", 1.098),
    ] {
        let ratio = dmg(k) / rf;
        assert!((ratio - measured).abs() < 0.03, "{k}: {ratio}");
    }
    let del_rf = f(&m["fatigue"]["del_mpa"]["rainflow"]);
    for k in ["narrow_band", "dirlik", "tovo_benasciutti"] {
        let ratio = f(&a["fatigue"]["del_mpa"][k]) / del_rf;
        assert!(ratio > 1.0 && ratio < 1.09, "DEL {k}: {ratio}");
    }
    // Damage per hour and life are one number.
    let life = f(&a["fatigue"]["life_years"]["dirlik"]);
    assert!((life * dmg("dirlik") * 8766.0 - 1.0).abs() < 1e-12);
}

/// Mode 1 alone at 12 m/s (α₂ ≈ 0.88): the mean of the Poisson–Rice maximum over 600 s is
/// Davenport's μ + σ(√(2 ln ν₀T) + 0.5772/√(2 ln ν₀T)) (measured −0.4 %); 20 h of Monte Carlo
/// (120 blocks of 600 s, standard error of their mean 0.5 %) give maxima whose excursion above
/// the mean is 1.11–1.12 times smaller than Poisson's (three seeds): crossings of a narrow band
/// come in clumps, so the Poisson assumption errs on the safe side, by about 12 % of the
/// excursion here.
#[test]
fn poisson_maximum_against_davenport_and_block_maxima() {
    let base = json!({"aerodynamics": "thesis", "structure": {"tower": "nrel5mw-thesis", "modes": [1]},
        "load": {"wind": {"v_ref_m_per_s": 12}},
        "sections": {"heights_m": [0.0]}, "extremes": {"duration_s": 600}});
    let a = run("analytic", base.clone());
    let s = &a["sections"][0];
    let (mean, sd, nu0) = (
        f(&s["stress"]["mean_mpa"]),
        f(&s["stress"]["std_mpa"]),
        f(&s["fatigue"]["zero_upcrossing_rate_hz"]),
    );
    let r = (2.0 * (nu0 * 600.0).ln()).sqrt();
    let davenport = mean + sd * (r + 0.5772 / r);
    let poisson = f(&s["extremes"]["stress_max_mpa"]["mean"]);
    assert!(
        ((poisson - mean) / (davenport - mean) - 1.0).abs() < 0.015,
        "{poisson} vs Davenport {davenport}"
    );
    let mut mc_inputs = base;
    mc_inputs["discretisation"] = json!({"duration_s": 72000, "seed": 1});
    let mc = run("monte-carlo", mc_inputs);
    let block = &mc["sections"][0]["extremes"]["stress_max_mpa"];
    assert_eq!(block["method"], "block_maxima");
    assert_eq!(block["blocks"], 120);
    let ratio = (poisson - mean) / (f(&block["mean"]) - mean);
    assert!(ratio > 1.05 && ratio < 1.20, "excursion ratio {ratio}");
    // The top displacement likewise.
    let top_poisson = f(&a["extremes"]["displacement_max_m"]["mean"]);
    let top_block = f(&mc["extremes"]["displacement_max_m"]["mean"]);
    assert!(top_poisson > top_block && top_poisson < 1.12 * top_block);
}

/// Tower drag at 4 m/s on mode 1 (non-Gaussian: the quadratic drag): the PDE's level-crossing
/// damage from its joint PDF against rainflow on 40 h of Monte Carlo of the same modal
/// equation. Measured: level crossing 1.113e-12 per hour, rainflow 1.147e-12 (seeds: 1.05–1.18,
/// 6 % spread per 20 h): tolerance 12 %.
#[test]
fn pde_level_crossing_damage_against_rainflow_on_tower_drag() {
    let base = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}},
        "sections": {"heights_m": [0.0, 43.8]}, "fatigue": single_slope()});
    let pde = run("pde", base.clone());
    let mut mc_inputs = base;
    mc_inputs["discretisation"] = json!({"duration_s": 72000, "realisations": 2, "seed": 1});
    let mc = run("monte-carlo", mc_inputs);
    for k in 0..2 {
        let (p, m) = (&pde["sections"][k], &mc["sections"][k]);
        let lc = f(&p["fatigue"]["damage_per_hour"]["level_crossing"]);
        let rf = f(&m["fatigue"]["damage_per_hour"]["rainflow"]);
        assert!(
            (lc / rf - 1.0).abs() < 0.12,
            "section {k}: {lc:e} vs {rf:e}"
        );
        assert!((f(&p["stress"]["mean_mpa"]) / f(&m["stress"]["mean_mpa"]) - 1.0).abs() < 1e-3);
        // No λ₄ from a joint PDF of x and v: the PDE leaves the irregularity factor out.
        assert!(p["fatigue"].get("irregularity_factor").is_none());
        assert!(p["fatigue"]["range_pdf"]["density"]["level_crossing"].is_array());
    }
}

/// Weibull probabilities written here.
fn weibull_cdf(v: f64, k: f64, c: f64) -> f64 {
    1.0 - (-(v / c).powf(k)).exp()
}

/// Three load cases (one outside the operating range) and a Weibull climate: the lifetime is
/// the probability-weighted sum of the cases' own `analytic` results, recombined here.
#[test]
fn lifetime_is_the_probability_weighted_sum_of_its_cases() {
    let cases = [6.0, 11.0, 16.0, 27.0];
    let (k, c) = (2.2, 9.5);
    let heights = json!([0.0, 30.0]);
    let life = run(
        "lifetime",
        json!({"structure": {"tower": "nrel5mw-thesis"},
            "load_cases": cases.iter().map(|v| json!({"v_ref_m_per_s": v, "turbulence_class": "A"})).collect::<Vec<_>>(),
            "wind_distribution": {"weibull": {"shape": k, "scale_m_per_s": c}},
            "operating_range_m_per_s": [4.0, 24.0],
            "design_life_years": 25, "availability": 0.97,
            "sections": {"heights_m": heights},
            "extremes": {"return_period_years": 50}}),
    );
    // Bins: [4, 8.5], [8.5, 13.5], [13.5, 24]; the 27 m/s case is outside.
    let edges = [4.0, 8.5, 13.5, 24.0];
    let p: Vec<f64> = edges
        .windows(2)
        .map(|w| weibull_cdf(w[1], k, c) - weibull_cdf(w[0], k, c))
        .collect();
    let lc = life["load_cases"].as_array().unwrap();
    assert_eq!(lc.len(), 4);
    assert_eq!(lc[3]["operating"], false);
    assert_eq!(f(&lc[3]["probability"]), 0.0);
    for (j, pj) in p.iter().enumerate() {
        assert!((f(&lc[j]["probability"]) - pj).abs() < 1e-12);
    }
    let cov = &life["coverage"];
    let covered: f64 = lc.iter().map(|c| f(&c["probability"])).sum();
    assert!((covered + f(&cov["not_covered_fraction"]) - 1.0).abs() < 1e-12);
    assert!(
        (f(&cov["not_covered_fraction"])
            - (1.0 - weibull_cdf(24.0, k, c) + weibull_cdf(4.0, k, c)))
        .abs()
            < 1e-12
    );
    let hours = 25.0 * 8766.0 * 0.97;
    let singles: Vec<Value> = cases[..3]
        .iter()
        .map(|v| {
            run(
                "analytic",
                json!({"structure": {"tower": "nrel5mw-thesis"},
                    "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "A"}},
                    "sections": {"heights_m": heights}}),
            )
        })
        .collect();
    for (i, section) in life["sections"].as_array().unwrap().iter().enumerate() {
        for method in ["narrow_band", "dirlik", "tovo_benasciutti"] {
            let d: Vec<f64> = singles
                .iter()
                .map(|s| f(&s["sections"][i]["fatigue"]["damage_per_hour"][method]))
                .collect();
            let expected: f64 = hours * d.iter().zip(&p).map(|(a, b)| a * b).sum::<f64>();
            let got = f(&section["lifetime_damage"][method]);
            // The lifetime's rotor integrals run to 1e-6 relative, `analytic`'s to 1e-7; the
            // damage goes as σ^m (m up to 5): 5e-6.
            assert!(
                (got / expected - 1.0).abs() < 5e-6,
                "{method}: {got} vs {expected}"
            );
            let shares: f64 = section["contributions"]
                .as_array()
                .unwrap()
                .iter()
                .filter_map(|c| c[method].as_f64())
                .sum();
            assert!((shares - 1.0).abs() < 1e-12);
            // DEL: (T Σ p_k DEL_k⁴ / 10⁷)^(1/4), T in seconds.
            let m4: f64 = singles
                .iter()
                .zip(&p)
                .map(|(s, pk)| pk * f(&s["sections"][i]["fatigue"]["del_mpa"][method]).powi(4))
                .sum();
            let del = (hours * 3600.0 * m4 / 1e7).powf(0.25);
            // DEL ∝ σ: the integrals' 1e-6 (see above).
            assert!((f(&section["lifetime_del_mpa"][method]) / del - 1.0).abs() < 5e-6);
        }
        // The 50-year stress: Σ p_k ν_k(a) = 1 / 50 years with Rice's rates of each case.
        let a = f(&section["extreme_stress_mpa"]);
        let rate: f64 = singles
            .iter()
            .zip(&p)
            .map(|(s, pk)| {
                let st = &s["sections"][i]["stress"];
                let z = (a - f(&st["mean_mpa"])) / f(&st["std_mpa"]);
                pk * f(&s["sections"][i]["fatigue"]["zero_upcrossing_rate_hz"])
                    * (-0.5 * z * z).exp()
            })
            .sum();
        let target = 1.0 / (50.0 * 365.25 * 86400.0);
        assert!(
            (rate / target - 1.0).abs() < 1e-6,
            "rate {rate:e} vs {target:e}"
        );
    }
    // The long-term PDF is a density.
    let x = life["long_term_pdf"]["x_m"].as_array().unwrap();
    let y = life["long_term_pdf"]["density"].as_array().unwrap();
    let mass: f64 = x
        .windows(2)
        .zip(y.windows(2))
        .map(|(a, b)| 0.5 * (f(&a[1]) - f(&a[0])) * (f(&b[0]) + f(&b[1])))
        .sum();
    assert!((mass - 1.0).abs() < 1e-3, "mass {mass}");
}

/// The Monte Carlo lifetime is the same on one thread and on two.
#[test]
fn monte_carlo_lifetime_does_not_depend_on_the_thread_count() {
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"}, "method": "monte-carlo",
        "load_cases": [{"v_ref_m_per_s": 8}, {"v_ref_m_per_s": 14}],
        "discretisation": {"duration_s": 600, "realisations": 2, "seed": 5},
        "sections": {"heights_m": [0.0]}});
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run("lifetime", inputs.clone()))
    };
    let (one, two) = (on(1), on(2));
    assert_eq!(one, two);
    assert!(f(&one["sections"][0]["lifetime_damage"]["rainflow"]) > 0.0);
}

fn refused(process: &str, inputs: Value) -> Vec<(String, String)> {
    match run_to_completion(process, &inputs, &Silent) {
        Err(ProcessError::InvalidInputs(errors)) => {
            errors.into_iter().map(|e| (e.pointer, e.message)).collect()
        }
        Err(other) => panic!("{process}: not a field error: {:?}", other.to_problem()),
        Ok(_) => panic!("{process}: accepted {inputs}"),
    }
}

fn assert_points(process: &str, inputs: Value, pointer: &str) {
    let errors = refused(process, inputs);
    assert!(
        errors.iter().any(|(p, _)| p == pointer),
        "{pointer} not in {errors:?}"
    );
}

#[test]
fn bad_section_fatigue_and_lifetime_inputs_are_refused_by_pointer() {
    let tower = json!({"tower": "nrel5mw-thesis"});
    let wind = json!({"wind": {"v_ref_m_per_s": 10}});
    let with = |extra: Value| {
        let mut v = json!({"structure": tower, "load": wind});
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        v
    };
    // Heights outside the tower (87.6 m).
    assert_points(
        "analytic",
        with(json!({"sections": {"heights_m": [0, 87.7]}})),
        "/inputs/sections/heights_m/1",
    );
    assert_points(
        "analytic",
        with(json!({"sections": {"heights_m": [-1]}})),
        "/inputs/sections/heights_m/0",
    );
    // S–N: negative slope, a second slope that misses the knee, half a second slope.
    assert_points(
        "analytic",
        with(json!({"fatigue": {"sn_curve": {"m1": -3, "log10_a1": 12}}})),
        "/inputs/fatigue/sn_curve/m1",
    );
    assert_points(
        "analytic",
        with(
            json!({"fatigue": {"sn_curve": {"m1": 3, "log10_a1": 12.164, "m2": 5, "log10_a2": 16.0}}}),
        ),
        "/inputs/fatigue/sn_curve/log10_a2",
    );
    assert_points(
        "analytic",
        with(json!({"fatigue": {"sn_curve": {"m1": 3, "log10_a1": 12.164, "m2": 5}}})),
        "/inputs/fatigue/sn_curve/log10_a2",
    );
    assert_points(
        "analytic",
        with(json!({"fatigue": {"sn_curve": "dnv-x"}})),
        "/inputs/fatigue/sn_curve",
    );
    assert_points(
        "analytic",
        with(json!({"fatigue": {"scf": 0}})),
        "/inputs/fatigue/scf",
    );
    assert_points(
        "analytic",
        with(json!({"extremes": {"quantiles": [0.5, 1.0]}})),
        "/inputs/extremes/quantiles/1",
    );
    // The curve D of the standard meets its knee: accepted as a user curve.
    run(
        "analytic",
        with(
            json!({"fatigue": {"sn_curve": {"m1": 3, "log10_a1": 12.164, "m2": 5, "log10_a2": 15.606}}, "sections": {"heights_m": [0]}}),
        ),
    );
    // Modes: out of range, twice, on the PDE.
    assert_points(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": [1, 21]}, "load": wind}),
        "/inputs/structure/modes/1",
    );
    assert_points(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": [2, 2]}, "load": wind}),
        "/inputs/structure/modes/1",
    );
    assert_points(
        "pde",
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": [1, 2]}, "load": wind}),
        "/inputs/structure/modes",
    );
    // A route that cannot give it: sections of an SDOF, a return period outside `lifetime`,
    // full-tower Newmark records.
    assert_points(
        "analytic",
        json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 1, "damping_ratio": 0.1}}, "load": {"white_noise": {"std_n": 1}}, "sections": {}}),
        "/inputs/structure/sdof",
    );
    assert_points(
        "analytic",
        with(json!({"extremes": {"return_period_years": 50}})),
        "/inputs/extremes/return_period_years",
    );
    assert_points(
        "monte-carlo",
        with(json!({"sections": {}, "discretisation": {"integration": "mdof-newmark"}})),
        "/inputs/discretisation/integration",
    );
    // Lifetime: probabilities that do not sum, a case outside the range given weight, cases out
    // of order, an empty operating range, a route's member on another route.
    let lt = |extra: Value| {
        let mut v = json!({"structure": tower, "load_cases": [{"v_ref_m_per_s": 8}, {"v_ref_m_per_s": 12}]});
        for (k, x) in extra.as_object().unwrap() {
            v[k] = x.clone();
        }
        v
    };
    assert_points(
        "lifetime",
        lt(json!({"wind_distribution": {"histogram": {"probabilities": [0.7, 0.6]}}})),
        "/inputs/wind_distribution/histogram/probabilities",
    );
    assert_points(
        "lifetime",
        lt(json!({"wind_distribution": {"histogram": {"probabilities": [0.7]}}})),
        "/inputs/wind_distribution/histogram/probabilities",
    );
    assert_points(
        "lifetime",
        lt(
            json!({"operating_range_m_per_s": [9, 25], "wind_distribution": {"histogram": {"probabilities": [0.3, 0.6]}}}),
        ),
        "/inputs/wind_distribution/histogram/probabilities/0",
    );
    assert_points(
        "lifetime",
        json!({"structure": tower, "load_cases": [{"v_ref_m_per_s": 12}, {"v_ref_m_per_s": 8}]}),
        "/inputs/load_cases/1/v_ref_m_per_s",
    );
    assert_points(
        "lifetime",
        json!({"structure": tower, "load_cases": [{"v_ref_m_per_s": -8}]}),
        "/inputs/load_cases/0/v_ref_m_per_s",
    );
    assert_points(
        "lifetime",
        lt(json!({"operating_range_m_per_s": [25, 3]})),
        "/inputs/operating_range_m_per_s",
    );
    assert_points(
        "lifetime",
        lt(json!({"availability": 1.5})),
        "/inputs/availability",
    );
    assert_points(
        "lifetime",
        lt(json!({"discretisation": {"realisations": 3}})),
        "/inputs/discretisation/realisations",
    );
    assert_points(
        "lifetime",
        lt(json!({"wind_distribution": {"rayleigh": {}}})),
        "/inputs/wind_distribution/rayleigh/mean_m_per_s",
    );
    // A histogram that leaves hours out is accepted and says so.
    let r = run(
        "lifetime",
        lt(
            json!({"wind_distribution": {"histogram": {"probabilities": [0.3, 0.5]}}, "sections": {"heights_m": [0]}}),
        ),
    );
    assert!((f(&r["coverage"]["not_covered_fraction"]) - 0.2).abs() < 1e-12);
}

/// The PDE route over two cases, one of them load case 2 (4 m/s), whose default grid's coarse
/// multilevel level once tripped the frame guard: the lifetime's level-crossing damage is the
/// cases' own recombined, and each case's warnings come along, named.
#[test]
fn pde_lifetime_recombines_its_cases_level_crossing_damage() {
    let cases = [4.0, 12.0];
    let life = run(
        "lifetime",
        json!({"structure": {"tower": "nrel5mw-thesis"}, "method": "pde",
            "load_cases": cases.iter().map(|v| json!({"v_ref_m_per_s": v})).collect::<Vec<_>>(),
            "sections": {"heights_m": [0.0]}}),
    );
    let p: Vec<f64> = life["load_cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| f(&c["probability"]))
        .collect();
    let hours = 20.0 * 8766.0;
    let mut expected = 0.0;
    for (v, pk) in cases.iter().zip(&p) {
        let r = run(
            "pde",
            json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": v}},
                "sections": {"heights_m": [0.0]}}),
        );
        expected +=
            pk * hours * f(&r["sections"][0]["fatigue"]["damage_per_hour"]["level_crossing"]);
    }
    let got = f(&life["sections"][0]["lifetime_damage"]["level_crossing"]);
    assert!((got / expected - 1.0).abs() < 1e-9, "{got} vs {expected}");
    let warnings = life["warnings"].to_string();
    assert!(warnings.contains("load case at 4 m/s"), "{warnings}");
}

/// Dismissal reaches a lifetime inside a case (a long Monte Carlo case) and between cases: the
/// run returns `Cancelled` soon after the flag is raised.
#[test]
fn a_dismissed_lifetime_stops_within_and_between_load_cases() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use stochtower::processes::{find, Limits};
    struct CancelAfter(AtomicUsize, usize);
    impl stochtower::observe::Observer for CancelAfter {
        fn report(&self, _fraction: f64, _message: &str) {
            self.0.fetch_add(1, Ordering::SeqCst);
        }
        fn is_cancelled(&self) -> bool {
            self.0.load(Ordering::SeqCst) > self.1
        }
    }
    // Within: one case of 40 realisations × 2 h; cancelled after a few progress reports.
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"}, "method": "monte-carlo",
        "load_cases": [{"v_ref_m_per_s": 10}],
        "discretisation": {"duration_s": 7200, "realisations": 40},
        "sections": {"heights_m": [0.0]}});
    let prepared = find("lifetime")
        .unwrap()
        .prepare(&inputs, &Limits::default())
        .unwrap();
    let progress = CancelAfter(AtomicUsize::new(0), 3);
    let t0 = std::time::Instant::now();
    assert!(matches!(
        prepared.run(&progress),
        Err(ProcessError::Cancelled)
    ));
    assert!(t0.elapsed().as_secs_f64() < 20.0);
    // Between: the analytic route, cancelled before the first case finishes.
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"}});
    let prepared = find("lifetime")
        .unwrap()
        .prepare(&inputs, &Limits::default())
        .unwrap();
    let progress = CancelAfter(AtomicUsize::new(0), 0);
    assert!(matches!(
        prepared.run(&progress),
        Err(ProcessError::Cancelled)
    ));
}

/// Each new limit holds at its value and refuses one past it, naming the limit.
#[test]
fn section_and_lifetime_limits_hold_at_their_value() {
    let wind = json!({"wind": {"v_ref_m_per_s": 10}});
    let tower = json!({"tower": "nrel5mw-thesis"});
    let heights = |n: usize| {
        (0..n)
            .map(|i| 87.6 * i as f64 / n as f64)
            .collect::<Vec<_>>()
    };
    // 201 sections (MAX_SECTIONS) accepted, 202 refused.
    let r = run(
        "analytic",
        json!({"structure": tower, "load": wind, "sections": {"heights_m": heights(201)}}),
    );
    assert_eq!(r["sections"].as_array().unwrap().len(), 201);
    let e = refused(
        "analytic",
        json!({"structure": tower, "load": wind, "sections": {"heights_m": heights(202)}}),
    );
    assert!(
        e.iter()
            .any(|(p, m)| p == "/inputs/sections/heights_m" && m.contains("limit of 201")),
        "{e:?}"
    );
    // 20 quantiles accepted, 21 refused.
    let q = |n: usize| {
        (1..=n)
            .map(|i| i as f64 / (n + 1) as f64)
            .collect::<Vec<_>>()
    };
    run(
        "analytic",
        json!({"structure": tower, "load": wind, "extremes": {"quantiles": q(20)}, "sections": {"heights_m": [0]}}),
    );
    assert_points(
        "analytic",
        json!({"structure": tower, "load": wind, "extremes": {"quantiles": q(21)}}),
        "/inputs/extremes/quantiles",
    );
    // 20 superposed modes accepted (a 40-DOF tower), 21 refused by the limit.
    let modes = |n: u64| (1..=n).collect::<Vec<_>>();
    let r = run(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": modes(20)}, "load": wind,
        "discretisation": {"dofs": 40}, "sections": {"heights_m": [0]}}),
    );
    assert!(f(&r["sections"][0]["stress"]["std_mpa"]) > 0.0);
    let e = refused(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": modes(21)}, "load": wind,
        "discretisation": {"dofs": 40}}),
    );
    assert!(
        e.iter()
            .any(|(p, m)| p == "/inputs/structure/modes" && m.contains("limit of 20")),
        "{e:?}"
    );
    // SCF 20 accepted, 20.001 refused.
    run(
        "analytic",
        json!({"structure": tower, "load": wind, "fatigue": {"scf": 20}, "sections": {"heights_m": [0]}}),
    );
    assert_points(
        "analytic",
        json!({"structure": tower, "load": wind, "fatigue": {"scf": 20.001}}),
        "/inputs/fatigue/scf",
    );
    // 60 load cases accepted, 61 refused.
    let cases = |n: usize| {
        (0..n)
            .map(|i| json!({"v_ref_m_per_s": 3.0 + 22.0 * i as f64 / n as f64}))
            .collect::<Vec<_>>()
    };
    let r = run(
        "lifetime",
        json!({"structure": tower, "load_cases": cases(60), "sections": {"heights_m": [0]}}),
    );
    assert_eq!(r["load_cases"].as_array().unwrap().len(), 60);
    let e = refused(
        "lifetime",
        json!({"structure": tower, "load_cases": cases(61)}),
    );
    assert!(
        e.iter()
            .any(|(p, m)| p == "/inputs/load_cases" && m.contains("limit of 60")),
        "{e:?}"
    );
}

/// The top section carries no moment from the thesis' top load: every route gives zero stress,
/// empty densities and no damage there, not NaN or an overflowed density. (The rotor's thrust
/// acts at the hub above the top, its weight off the axis: the top carries their moment.)
#[test]
fn a_section_without_moment_is_zero_on_every_route() {
    let base = json!({"aerodynamics": "thesis", "structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": 12}},
        "sections": {"heights_m": [87.6]}});
    let mut mc = base.clone();
    mc["discretisation"] = json!({"duration_s": 1200});
    let mut pde = base.clone();
    pde["discretisation"] = json!({"grid": {"x": {"cells": 31}, "v": {"cells": 31}}});
    for (process, inputs) in [("analytic", base), ("monte-carlo", mc), ("pde", pde)] {
        let r = run(process, inputs);
        let s = &r["sections"][0];
        assert_eq!(f(&s["stress"]["std_mpa"]), 0.0, "{process}");
        assert_eq!(s["stress"]["pdf"]["density"], json!([]), "{process}");
        let damage = s["fatigue"]["damage_per_hour"].as_object().unwrap();
        assert!(
            !damage.is_empty() && damage.values().all(|d| f(d) == 0.0),
            "{process}: {damage:?}"
        );
        assert!(
            !r["sections"].to_string().contains("null"),
            "{process}: a null in the section"
        );
    }
}

/// Monte Carlo samples with sections are sized before anything runs: 2·10⁷ steps of three
/// modes would hold 2.4 GiB, over the 2 GiB budget.
#[test]
fn monte_carlo_section_records_are_refused_over_the_memory_budget() {
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": 12}},
        "discretisation": {"duration_s": 999_940, "transient_s": 60, "time_step_s": 0.05},
        "sections": {"heights_m": [0]}});
    match run_to_completion("monte-carlo", &inputs, &Silent) {
        Err(ProcessError::LimitExceeded {
            pointer, message, ..
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/duration_s");
            assert!(message.contains("memory budget"), "{message}");
        }
        other => panic!("not refused: {:?}", other.map(|_| ())),
    }
    // Without sections the same record fits (3 samples a step: 0.45 GiB) and is only sized.
    let mut plain = inputs.clone();
    plain.as_object_mut().unwrap().remove("sections");
    assert!(stochtower::processes::find("monte-carlo")
        .unwrap()
        .prepare(&plain, &stochtower::processes::Limits::default())
        .is_ok());
}

/// Narrow-band damage per hour written out here, independent of `fatigue::sn` and
/// `fatigue::spectral`: 3600 ν₀ ∫ p(S) / N(f·S) dS with S = 2A the Rayleigh range of a Gaussian
/// stress of σ (p(S) = S/(4σ²) e^{−S²/8σ²}), f the factor on the range (SCF × (t/25 mm)^0.2
/// above 25 mm), and DNV-RP-C203's two-slope curve in air (table 2-1): N = 10^a₁ S^−3 while
/// N ≤ 10⁷, 10^a₂ S^−5 beyond. Composite Simpson on [0, 20σ], 2·10⁵ panels.
fn narrow_band_damage_per_hour(sigma_mpa: f64, nu0_hz: f64, factor: f64, curve: (f64, f64)) -> f64 {
    let (log10_a1, log10_a2) = curve;
    let inverse_cycles = |s: f64| {
        let n1 = 10f64.powf(log10_a1) * s.powi(-3);
        if n1 <= 1e7 {
            1.0 / n1
        } else {
            s.powi(5) / 10f64.powf(log10_a2)
        }
    };
    let n = 200_000;
    let h = 20.0 * sigma_mpa / n as f64;
    let integrand = |s: f64| {
        s / (4.0 * sigma_mpa * sigma_mpa)
            * (-s * s / (8.0 * sigma_mpa * sigma_mpa)).exp()
            * inverse_cycles(factor * s)
    };
    let inner: f64 = (1..n)
        .map(|i| integrand(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
        .sum();
    3600.0 * nu0_hz * inner * h / 3.0
}

/// DNV-RP-C203 table 2-1, in air: (log₁₀ a₁, log₁₀ a₂) of curves D and E (m 3 / 5).
const DNV_D: (f64, f64) = (12.164, 15.606);
const DNV_E: (f64, f64) = (12.010, 15.350);

fn thickness_factor(t_m: f64) -> f64 {
    if t_m > 0.025 {
        (t_m / 0.025).powf(0.2)
    } else {
        1.0
    }
}

/// The production path of the default fatigue (`assess` → `spectral::rates` →
/// `FastCurve::damage`): `analytic` at load case 6 with the default curve (DNV D, two slopes)
/// and the thickness correction on by default, at the base (35.1 mm: f = 1.0702), mid-height
/// and near the top (24.9 mm at 87.4 m: no factor), against the narrow-band damage written out
/// above from the document's σ and ν₀ (spectral moments, not the S–N path). Then curve E with an
/// SCF of 1.3, and the correction off, whose ratio to on is the integrals' ratio (not f^m: both
/// slopes are crossed).
#[test]
fn the_default_two_slope_curves_with_the_thickness_correction_match_an_independent_narrow_band_damage(
) {
    let heights = [0.0, 43.8, 87.4];
    let base = json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 12}}, "sections": {"heights_m": heights}});
    let check = |doc: &Value, curve: (f64, f64), scf: f64, correction: bool| -> Vec<f64> {
        (0..heights.len())
            .map(|k| {
                let s = &doc["sections"][k];
                let t = f(&s["thickness_m"]);
                let factor = scf * if correction { thickness_factor(t) } else { 1.0 };
                let expected = narrow_band_damage_per_hour(
                    f(&s["stress"]["std_mpa"]),
                    f(&s["fatigue"]["zero_upcrossing_rate_hz"]),
                    factor,
                    curve,
                );
                let got = f(&s["fatigue"]["damage_per_hour"]["narrow_band"]);
                assert!(
                    (got / expected - 1.0).abs() < 1e-7,
                    "height {} (t {t} m, factor {factor}): {got:e} against {expected:e}",
                    heights[k]
                );
                got
            })
            .collect()
    };
    let default = run("analytic", base.clone());
    assert!(f(&default["sections"][0]["thickness_m"]) > 0.035);
    assert!(f(&default["sections"][2]["thickness_m"]) < 0.025);
    check(&default, DNV_D, 1.0, true);

    let mut e = base.clone();
    e["fatigue"] = json!({"sn_curve": "dnv-e", "scf": 1.3});
    let with = check(&run("analytic", e.clone()), DNV_E, 1.3, true);
    e["fatigue"]["thickness_correction"] = json!(false);
    let without = check(&run("analytic", e), DNV_E, 1.3, false);
    // At the base the correction multiplies the damage by 1.2–1.4 (f³ … f⁵); near the top by 1.
    let base_ratio = with[0] / without[0];
    assert!(
        base_ratio > 1.0702f64.powi(3) && base_ratio < 1.0702f64.powi(5),
        "{base_ratio}"
    );
    assert_eq!(with[2], without[2]);
}

/// The same path through `lifetime`: one case (12 m/s) standing for the whole operating range
/// [3, 25] m/s of a Rayleigh climate of mean 10 m/s, 20 years, curve E with its default
/// thickness correction. Damage at the base = 20 · 8766 h · P(3 < V < 25) · the narrow-band
/// rate written out above, P = e^{−π/4 (0.3)²} − e^{−π/4 (2.5)²} (Rayleigh by its mean).
#[test]
fn the_lifetime_damage_of_one_case_is_its_hours_times_the_independent_rate() {
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"},
        "load_cases": [{"v_ref_m_per_s": 12}],
        "wind_distribution": {"rayleigh": {"mean_m_per_s": 10}},
        "operating_range_m_per_s": [3, 25], "design_life_years": 20,
        "sections": {"heights_m": [0.0]}, "fatigue": {"sn_curve": "dnv-e"}});
    let life = run("lifetime", inputs);
    let nu0 = f(&run(
        "analytic",
        json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 12}}, "sections": {"heights_m": [0.0]}}),
    )["sections"][0]["fatigue"]["zero_upcrossing_rate_hz"]);
    let case = &life["load_cases"][0];
    let p = (-std::f64::consts::FRAC_PI_4 * 0.09f64).exp()
        - (-std::f64::consts::FRAC_PI_4 * 6.25f64).exp();
    assert!(
        (f(&case["probability"]) / p - 1.0).abs() < 1e-12,
        "{}",
        case["probability"]
    );
    let section = &life["sections"][0];
    let rate = narrow_band_damage_per_hour(
        f(&case["sections"][0]["std_mpa"]),
        nu0,
        thickness_factor(f(&section["thickness_m"])),
        DNV_E,
    );
    let expected = 20.0 * 8766.0 * p * rate;
    let got = f(&section["lifetime_damage"]["narrow_band"]);
    // The lifetime's rotor integrals run to 1e-6 relative, `analytic`'s (ν₀ here) to 1e-7;
    // the damage goes as σ^m (m up to 5): 5e-6.
    assert!(
        (got / expected - 1.0).abs() < 5e-6,
        "{got} against {expected}"
    );
}

/// The long-term PDF of the top is the cases' densities weighted by their probabilities: three
/// cases of unequal weight (bins [3, 9.5], [9.5, 15], [15, 25] m/s of a Rayleigh climate of mean
/// 10 m/s, each probability checked against the Rayleigh CDF at its bin's edges), analytic, so
/// each case's density is the Gaussian of its reported mean and σ. Point by point against
/// Σ p_k φ_k / Σ p_k (within 2e-3 of the peak: the cases' tables are interpolated linearly),
/// and its mean against Σ p_k μ_k / Σ p_k (an unweighted mixture misses it by far more than the
/// tolerance).
#[test]
fn the_long_term_pdf_weights_each_case_by_its_probability() {
    let life = run(
        "lifetime",
        json!({"structure": {"tower": "nrel5mw-thesis"},
            "load_cases": [{"v_ref_m_per_s": 6.5}, {"v_ref_m_per_s": 12.5}, {"v_ref_m_per_s": 17.5}],
            "wind_distribution": {"rayleigh": {"mean_m_per_s": 10}}, "operating_range_m_per_s": [3, 25]}),
    );
    let cdf = |v: f64| 1.0 - (-std::f64::consts::FRAC_PI_4 * (v / 10.0).powi(2)).exp();
    let cases: Vec<(f64, f64, f64)> = (0..3)
        .map(|k| {
            let c = &life["load_cases"][k];
            let (a, b) = (f(&c["bin_m_per_s"][0]), f(&c["bin_m_per_s"][1]));
            let p = f(&c["probability"]);
            assert!((p / (cdf(b) - cdf(a)) - 1.0).abs() < 1e-12, "case {k}: {p}");
            (p, f(&c["displacement_mean_m"]), f(&c["displacement_std_m"]))
        })
        .collect();
    assert_eq!(f(&life["load_cases"][0]["bin_m_per_s"][0]), 3.0);
    assert_eq!(f(&life["load_cases"][2]["bin_m_per_s"][1]), 25.0);
    let total: f64 = cases.iter().map(|c| c.0).sum();
    let mixture = |x: f64| {
        cases
            .iter()
            .map(|(p, mu, s)| {
                p * (-(x - mu).powi(2) / (2.0 * s * s)).exp()
                    / (s * (2.0 * std::f64::consts::PI).sqrt())
            })
            .sum::<f64>()
            / total
    };
    let x: Vec<f64> = life["long_term_pdf"]["x_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let density: Vec<f64> = life["long_term_pdf"]["density"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let peak = density.iter().cloned().fold(0.0, f64::max);
    for (xi, di) in x.iter().zip(&density) {
        assert!(
            (di - mixture(*xi)).abs() < 2e-3 * peak,
            "at {xi} m: {di} against {}",
            mixture(*xi)
        );
    }
    let h = x[1] - x[0];
    let mass: f64 = density.iter().sum::<f64>() * h;
    let mean: f64 = x.iter().zip(&density).map(|(a, d)| a * d).sum::<f64>() * h / mass;
    let weighted = cases.iter().map(|(p, mu, _)| p * mu).sum::<f64>() / total;
    let unweighted = cases.iter().map(|c| c.1).sum::<f64>() / 3.0;
    let spread = cases.iter().map(|c| c.2).fold(0.0, f64::max);
    assert!(
        (mean - weighted).abs() < 2e-3 * spread,
        "mean {mean} against {weighted}"
    );
    assert!(
        (unweighted - weighted).abs() > 10.0 * 2e-3 * spread,
        "the cases must be weighted unequally: {unweighted} against {weighted}"
    );
}
