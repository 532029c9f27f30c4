//! Monte Carlo: synthesis, integration and estimators against exact values, and the process
//! against the analytic and PDE routes and against a reference built from the thesis' own
//! tables. Every tolerance is a small multiple (about 4×) of the estimate's sampling error,
//! stated beside it: from theory where it is simple, else the standard deviation of the same
//! estimate over 8 seeds, measured once with the release build.

use serde_json::{json, Value};
use stochtower::model::spectra::Kaimal;
use stochtower::montecarlo::{estimators, stream, synthesis};
use stochtower::observe::Silent;
use stochtower::processes::{run_to_completion, ProcessError};

fn run(process: &str, inputs: Value) -> Value {
    run_to_completion(process, &inputs, &Silent).unwrap_or_else(|e| panic!("{:?}", e.to_problem()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn lc8() -> Kaimal {
    Kaimal {
        mean_speed_m_per_s: 16.0,
        sigma_v_m_per_s: 2.464,
        length_scale_m: 340.2,
    }
}

#[test]
fn kaimal_synthesis_has_the_target_variance_and_spectrum() {
    let dt = 0.05;
    let n = 1 << 20; // 14.6 h
    let v = synthesis::kaimal_series(&mut stream(7, 0), &lc8(), dt, n);
    let m = estimators::moments(&v);
    // Random phases, fixed amplitudes √(2 S(ω_k) Δω): over its full period the record's variance
    // is exactly Σ S(ω_k) Δω, whatever the phases (orthogonal Fourier modes).
    let d_omega = 2.0 * std::f64::consts::PI / (n as f64 * dt);
    let lines: f64 = (1..n / 2)
        .map(|k| lc8().psd_per_rad_per_s(k as f64 * d_omega) * d_omega)
        .sum();
    assert!(
        rel(m.std * m.std, lines) < 1e-9,
        "{} vs {lines}",
        m.std * m.std
    );
    // And the lines hold σ_v² but the part below Δω and above Nyquist (0.5 % here).
    assert!(rel(lines, 2.464f64.powi(2)) < 0.01, "variance {lines}");
    // Welch periodogram against the spectrum, averaged over bands of 0.2–2 and 2–20 rad/s.
    let (omega, psd) = estimators::welch_psd(&v, dt, 1 << 13);
    for (lo, hi) in [(0.2, 2.0), (2.0, 20.0)] {
        let (mut est, mut target) = (0.0, 0.0);
        for (w, p) in omega.iter().zip(&psd) {
            if *w >= lo && *w < hi {
                est += p;
                target += lc8().psd_per_rad_per_s(*w);
            }
        }
        assert!(rel(est, target) < 0.05, "band {lo}-{hi}: {est} vs {target}");
    }
}

#[test]
fn ar1_series_variance_and_lag_one_correlation() {
    let (phi, sigma) = (0.9966, 0.203);
    let x = synthesis::ar1(&mut stream(3, 0), 4_000_000, 0.0, phi, sigma);
    let var = sigma * sigma / (1.0 - phi * phi);
    let c = estimators::autocovariance(&x, 1);
    // φ close to 1: Var(ŝ²)/σ⁴ ≈ (2/n)(1 + φ²)/(1 − φ²), a standard error of 1.2 %; allow 5 %.
    assert!(rel(c[0], var) < 0.05, "{} vs {var}", c[0]);
    // The lag-1 estimate's standard error is √((1 − φ²)/n) = 4.1e-5: allow 4 of them (φ = 0.995
    // is 1.6e-3 away).
    let se = ((1.0 - phi * phi) / 4e6f64).sqrt();
    assert!((c[1] / c[0] - phi).abs() < 4.0 * se, "{}", c[1] / c[0]);
    let white = synthesis::ar1(&mut stream(3, 1), 1_000_000, 5.0, 0.7, 12.75f64.sqrt());
    let m = estimators::moments(&white);
    assert!((m.mean - 5.0).abs() < 0.05);
    assert!(rel(m.std * m.std, 25.0) < 0.01);
    let c = estimators::autocovariance(&white, 3);
    for lag in 1..=3 {
        assert!((c[lag] / c[0] - 0.7f64.powi(lag as i32)).abs() < 5e-3);
    }
}

#[test]
fn one_pass_upcrossing_rates_equal_level_by_level_counts() {
    let x = synthesis::ar1(&mut stream(5, 0), 20_000, 0.0, 0.9, 1.0);
    let levels = stochtower::pde::grid::Axis::new(-4.0, 4.0, 17);
    let fast = estimators::upcrossing_rates(&x, &levels, 0.1);
    for (i, rate) in fast.iter().enumerate() {
        let slow = estimators::upcrossing_rate(&x, levels.centre(i), 0.1);
        assert!((rate - slow).abs() < 1e-12, "level {i}: {rate} vs {slow}");
    }
    let mut sorted = x.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(estimators::quantile(&x, 0.0), sorted[0]);
    assert_eq!(estimators::quantile(&x, 1.0), sorted[sorted.len() - 1]);
    let q = estimators::quantile(&x, 0.999);
    let pos = 0.999 * (sorted.len() - 1) as f64;
    let want = sorted[pos as usize] * (1.0 - pos.fract()) + sorted[pos as usize + 1] * pos.fract();
    assert!((q - want).abs() < 1e-12);
}

#[test]
fn fft_autocovariance_equals_the_direct_sum() {
    let x = synthesis::white_noise(&mut stream(11, 0), 5000, 2.0, 1.5);
    let c = estimators::autocovariance(&x, 10);
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    for (lag, value) in c.iter().enumerate() {
        let direct: f64 = (0..x.len() - lag)
            .map(|i| (x[i] - mean) * (x[i + lag] - mean))
            .sum::<f64>()
            / x.len() as f64;
        assert!((value - direct).abs() < 1e-12, "lag {lag}");
    }
}

fn sdof() -> Value {
    json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}})
}

#[test]
fn sdof_white_noise_matches_the_discrete_truth_within_its_sampling_error() {
    let r = run(
        "monte-carlo",
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "discretisation": {"duration_s": 249900, "transient_s": 60, "realisations": 4, "seed": 5}}),
    );
    assert_eq!(r["samples"], 19_992_000);
    // Exact ZOH σ_u = 0.444107 (MODEL.md §5: σ_u² = 0.19723, σ_u̇² = 1.97227). Sampling error of
    // σ̂ for 2·10⁷ samples: Var(ŝ²)/σ⁴ ≈ (2/n)Σρ_k² ≈ 1/(nζω₀Δt), 0.13 % (over 8 seeds: 0.14 %);
    // of the mean σ_F/(k√n) = 1.1e-4 m. Allow 4 of each.
    let std = f(&r["displacement"]["std_m"]);
    assert!(rel(std, 0.444107) < 0.0056, "{std}");
    assert!(rel(f(&r["velocity"]["std_m_per_s"]), 1.97227f64.sqrt()) < 0.0056);
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 4.5e-4);
    // Gaussian response: skewness and excess kurtosis within 4 standard errors of 0
    // (√(6/n_eff), √(24/n_eff) with n_eff the effective sample size).
    let n_eff = f(&r["shape"]["effective_samples"]);
    assert!(f(&r["shape"]["skewness"]).abs() < 4.0 * (6.0 / n_eff).sqrt());
    assert!(f(&r["shape"]["excess_kurtosis"]).abs() < 4.0 * (24.0 / n_eff).sqrt());
    // Counted up-crossings of the mean (the middle of 41 levels over μ ± 5σ) against Rice's
    // formula σ_u̇/(2πσ_u) with the exact moments: 0.5 % (the sampled record misses crossings
    // within a step, (ω₀Δt)²/24 ≈ 1e-3; about 5·10⁵ crossings counted).
    let levels = r["upcrossing"]["levels_m"].as_array().unwrap();
    assert!((f(&levels[20]) - f(&r["displacement"]["mean_m"])).abs() < 1e-9);
    let rice = 1.97227f64.sqrt() / (2.0 * std::f64::consts::PI * 0.444107);
    let counted = f(&r["upcrossing"]["rate_per_s"][20]);
    assert!(rel(counted, rice) < 5e-3, "{counted} vs {rice}");
    // The Gaussian tail P(X > μ + 3σ) = 1.3499e-3 lies in the 95 % Wilson interval.
    let tail = &r["tail"];
    let (lo, hi) = (f(&tail["ci_low"][1]), f(&tail["ci_high"][1]));
    assert!(lo <= 1.3499e-3 && 1.3499e-3 <= hi, "[{lo}, {hi}]");
    assert!(
        hi - lo < 2e-4,
        "an interval this wide says nothing: [{lo}, {hi}]"
    );
}

#[test]
fn tower_mode_1_load_case_10_matches_the_spectral_answer_within_its_sampling_error() {
    let r = run(
        "monte-carlo",
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1}, "aerodynamics": "thesis",
        "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B"}},
        "discretisation": {"duration_s": 36000, "seed": 2}}),
    );
    let analytic = f(&r["analytic"]["spectral"]["std_m"]);
    assert!(rel(analytic, 0.111622) < 1e-5);
    // Fixed amplitudes and random phases make σ̂ nearly deterministic: over 8 seeds its standard
    // deviation is 7.7e-5 m (0.07 %), the mean's 4.8e-5 m. Holding the force over each 0.05 s
    // step lowers σ by about (ω₁Δt)²/24 = 4e-4 relative (4.5e-5 m). Allow 4 deviations plus that.
    let std = f(&r["displacement"]["std_m"]);
    assert!(
        (std - analytic).abs() < 4.0 * 7.7e-5 + 4.5e-5,
        "{std} vs {analytic}"
    );
    let mean = f(&r["displacement"]["mean_m"]);
    assert!(
        (mean - f(&r["analytic"]["spectral"]["mean_m"])).abs() < 2e-4,
        "{mean}"
    );
}

/// σ² = ∫ |Σ_j φ_j,top²/(K̃_j − M̃_j ω² + i C̃_j ω)|² (c_fluct V^β)² S_v(ω) dω over the thesis'
/// table 6 modes and table 5 top values, by composite Simpson on a grid fine at the resonances;
/// independent of the code under test.
fn three_mode_reference_std_m(v: f64) -> f64 {
    let m = [405574.9, 142243.3, 128105.5];
    let k = [1809033.4, 53005758.2, 426131788.5];
    let c = [17131.2, 54917.1, 147769.8];
    let phi = [1.0, -0.168547, -0.091946];
    let sigma_v = 0.14 * (0.75 * v + 5.6);
    let length = 8.1 * 0.7 * 60.0;
    let gain = 1.682e6 * v.powf(-1.35);
    let integrand = |w: f64| {
        let (mut re, mut im) = (0.0, 0.0);
        for j in 0..3 {
            // φ²/(a + ib) = φ²(a − ib)/(a² + b²)
            let (a, b) = (k[j] - m[j] * w * w, c[j] * w);
            let d = a * a + b * b;
            re += phi[j] * phi[j] * a / d;
            im -= phi[j] * phi[j] * b / d;
        }
        let f_hz = w / (2.0 * std::f64::consts::PI);
        let s_v = 4.0 * sigma_v * sigma_v * (length / v)
            / (1.0 + 6.0 * f_hz * length / v).powf(5.0 / 3.0)
            / (2.0 * std::f64::consts::PI);
        (re * re + im * im) * gain * gain * s_v
    };
    let edges = [0.0, 1.5, 2.0, 2.2, 2.6, 15.0, 25.0, 50.0, 70.0, 125.66];
    let mut total = 0.0;
    for pair in edges.windows(2) {
        let n = 20_000;
        let h = (pair[1] - pair[0]) / n as f64;
        let mut s = integrand(pair[0]) + integrand(pair[1]);
        for i in 1..n {
            s += if i % 2 == 1 { 4.0 } else { 2.0 } * integrand(pair[0] + i as f64 * h);
        }
        total += s * h / 3.0;
    }
    total.sqrt()
}

#[test]
fn the_full_tower_by_newmark_matches_a_three_mode_reference_from_the_thesis_tables() {
    let reference = three_mode_reference_std_m(20.0);
    // The same integral in Python (200 000 panels per piece): 0.1116260 m; mode 1 alone 0.1116074.
    assert!(rel(reference, 0.1116260) < 1e-6, "{reference}");
    let r = run(
        "monte-carlo",
        json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 20}},
        "discretisation": {"duration_s": 72000, "time_step_s": 0.025, "integration": "mdof-newmark", "seed": 4}}),
    );
    // Over 8 seeds σ̂ scatters by 4.2e-5 m and the mean by 2.0e-5 m (72 000 s, fixed amplitudes).
    // Model differences: the beam FE route is 0.01 % stiffer-flexible than table 11 at the top
    // (5.5340e-7 vs 5.5334e-7 m/N: +2.6e-5 m on the mean), the 0.025 s hold lowers σ by 1e-4
    // relative. Allow 4 scatters plus those.
    let std = f(&r["displacement"]["std_m"]);
    assert!(
        (std - reference).abs() < 4.0 * 4.2e-5 + 2.5e-5,
        "{std} vs {reference}"
    );
    // Mean: the static top deflection under the mean thrust 5.515e6·20^−0.85 N with the thesis'
    // top flexibility 5.5334e-7 m/N (table 11): 0.239145 m.
    let mean_reference = 5.515e6 * 20f64.powf(-0.85) * 5.5334e-7;
    let mean = f(&r["displacement"]["mean_m"]);
    assert!(
        (mean - mean_reference).abs() < 4.0 * 2.0e-5 + 2.6e-5,
        "{mean} vs {mean_reference}"
    );
}

#[test]
fn the_same_seed_gives_identical_results_on_any_thread_count() {
    let inputs = json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
        "discretisation": {"duration_s": 600, "realisations": 5, "seed": 42}});
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let a = one.install(|| run("monte-carlo", inputs.clone()));
    let b = two.install(|| run("monte-carlo", inputs.clone()));
    assert!(a == b, "results depend on the thread count");
    let mut other = inputs.clone();
    other["discretisation"]["seed"] = json!(43);
    let c = run("monte-carlo", other);
    assert_ne!(a["displacement"]["std_m"], c["displacement"]["std_m"]);
}

/// Tower drag, load case 2, white forcing: PDE against 2·10⁷ Monte Carlo samples.
#[test]
fn tower_drag_pde_and_monte_carlo_agree_on_mean_sigma_and_the_tails() {
    let structure = json!({"tower": "nrel5mw-thesis", "mode": 1});
    let load = json!({"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}});
    let pde = run("pde", json!({"structure": structure, "load": load}));
    let mc = run(
        "monte-carlo",
        json!({"structure": structure, "load": load,
        "discretisation": {"duration_s": 249700, "transient_s": 200, "realisations": 4, "seed": 9}}),
    );
    assert_eq!(mc["samples"], 19_976_000);
    let (pm, ps) = (
        f(&pde["displacement"]["mean_m"]),
        f(&pde["displacement"]["std_m"]),
    );
    let (mm, ms) = (
        f(&mc["displacement"]["mean_m"]),
        f(&mc["displacement"]["std_m"]),
    );
    // Sampling errors for 2·10⁷ samples, over 8 seeds: mean 2.5e-8 m (theory σ_F/(K̃√n) =
    // 2.9e-8), σ 6.1e-7 m (0.29 %; theory 0.34 %), upper 10⁻³ quantile 5.8e-6 m (0.028 σ),
    // lower 4.6e-6 m. Allow 4 of each.
    assert!((mm - pm).abs() < 1.2e-7, "mean {mm} vs {pm}");
    assert!((ms - ps).abs() < 4.0 * 6.1e-7, "std {ms} vs {ps}");
    let (pq_hi, pq_lo) = (
        f(&pde["tail"]["quantile_0_999_m"]),
        f(&pde["tail"]["quantile_0_001_m"]),
    );
    let (mq_hi, mq_lo) = (
        f(&mc["tail"]["quantile_0_999_m"]),
        f(&mc["tail"]["quantile_0_001_m"]),
    );
    assert!(
        (mq_hi - pq_hi).abs() < 4.0 * 5.8e-6,
        "q0.999: MC {mq_hi} vs PDE {pq_hi}"
    );
    assert!(
        (mq_lo - pq_lo).abs() < 4.0 * 4.6e-6,
        "q0.001: MC {mq_lo} vs PDE {pq_lo}"
    );
}

#[test]
fn monte_carlo_limits_and_validation() {
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    match run_to_completion(
        "monte-carlo",
        &json!({"structure": sdof(), "load": white, "discretisation": {"duration_s": 1e7}}),
        &Silent,
    ) {
        Err(ProcessError::LimitExceeded {
            limit,
            requested,
            pointer,
            ..
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/duration_s");
            assert!(requested > limit);
        }
        other => panic!("{other:?}"),
    }
    for (inputs, pointer) in [
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"realisations": 0}}),
            "/inputs/discretisation/realisations",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"integration": "mdof-newmark"}}),
            "/inputs/discretisation/integration",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"transient_s": -1}}),
            "/inputs/discretisation/transient_s",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"seed": -1}}),
            "/inputs/discretisation/seed",
        ),
    ] {
        match run_to_completion("monte-carlo", &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => {
                assert!(errors.iter().any(|e| e.pointer == pointer), "{errors:?}")
            }
            other => panic!("{inputs}: {other:?}"),
        }
    }
}

struct Recorder {
    reports: std::sync::Mutex<Vec<(f64, String)>>,
    cancel_after: usize,
}

impl stochtower::observe::Observer for Recorder {
    fn report(&self, fraction: f64, message: &str) {
        self.reports
            .lock()
            .unwrap()
            .push((fraction, message.to_string()));
    }
    fn is_cancelled(&self) -> bool {
        self.reports.lock().unwrap().len() > self.cancel_after
    }
}

#[test]
fn a_long_realisation_reports_progress_and_stops_on_cancellation() {
    let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "discretisation": {"duration_s": 50000, "time_step_s": 0.01}});
    let watch = Recorder {
        reports: Default::default(),
        cancel_after: usize::MAX,
    };
    run_to_completion("monte-carlo", &inputs, &watch).unwrap();
    let reports = watch.reports.lock().unwrap();
    assert!(
        reports
            .iter()
            .any(|(f, m)| *f > 0.1 && *f < 0.9 && m.contains("step")),
        "no progress inside the realisation: {:?}",
        reports.iter().take(5).collect::<Vec<_>>()
    );
    let stop = Recorder {
        reports: Default::default(),
        cancel_after: 3,
    };
    let t0 = std::time::Instant::now();
    let err = run_to_completion("monte-carlo", &inputs, &stop).unwrap_err();
    assert!(matches!(err, ProcessError::Cancelled), "{err:?}");
    assert!(stop.reports.lock().unwrap().len() < 10);
    assert!(t0.elapsed() < std::time::Duration::from_secs(5));
}
