//! Monte Carlo: synthesis, integration and estimators against exact values, and the process
//! against the analytic and PDE routes.

use serde_json::{json, Value};
use stochtower::model::spectra::Kaimal;
use stochtower::montecarlo::{estimators, stream, synthesis};
use stochtower::processes::{run_to_completion, ProcessError, Silent};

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
    assert!(
        rel(m.std * m.std, 2.464f64.powi(2)) < 0.02,
        "variance {}",
        m.std * m.std
    );
    assert!(
        m.mean.abs() < 1e-9,
        "a random-phase sum has no mean: {}",
        m.mean
    );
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
    // φ close to 1: the effective sample size is n(1 − φ)/(1 + φ) ≈ 6 800, so allow 5 %.
    assert!(rel(c[0], var) < 0.05, "{} vs {var}", c[0]);
    assert!((c[1] / c[0] - phi).abs() < 2e-3, "{}", c[1] / c[0]);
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
fn sdof_white_noise_within_3_percent_of_the_discrete_truth() {
    let r = run(
        "monte-carlo",
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
        "discretisation": {"duration_s": 20000, "transient_s": 60, "realisations": 2, "seed": 5}}),
    );
    assert!(rel(f(&r["displacement"]["std_m"]), 0.44411) < 0.03);
    assert!(rel(f(&r["velocity"]["std_m_per_s"]), 1.97227f64.sqrt()) < 0.03);
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 0.01);
    assert_eq!(r["samples"], 800_000);
    // Gaussian response: small skewness and excess kurtosis; Rice at the mean ≈ f_n.
    assert!(
        f(&r["shape"]["skewness"]).abs() < 0.05 && f(&r["shape"]["excess_kurtosis"]).abs() < 0.1
    );
    let tail = &r["tail"];
    let p3 = f(&tail["exceedance_probability"][1]);
    assert!(f(&tail["ci_low"][1]) <= p3 && p3 <= f(&tail["ci_high"][1]));
    assert!((p3 - 1.35e-3).abs() < 1e-3, "P(X > μ + 3σ) = {p3}");
}

#[test]
fn tower_mode_1_load_case_10_within_5_percent_over_10_hours() {
    let r = run(
        "monte-carlo",
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B"}},
        "discretisation": {"duration_s": 36000, "seed": 2}}),
    );
    let analytic = f(&r["analytic"]["spectral"]["std_m"]);
    assert!(rel(analytic, 0.111622) < 1e-4);
    assert!(
        rel(f(&r["displacement"]["std_m"]), analytic) < 0.05,
        "{}",
        r["displacement"]["std_m"]
    );
    assert!(rel(f(&r["displacement"]["mean_m"]), 0.2389) < 0.01);
}

#[test]
fn the_full_tower_by_newmark_agrees_with_mode_1() {
    let r = run(
        "monte-carlo",
        json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 20}},
        "discretisation": {"duration_s": 7200, "time_step_s": 0.025, "integration": "mdof-newmark", "seed": 4}}),
    );
    // Mode 1 carries the response; higher modes and sampling error stay within 5 %.
    assert!(
        rel(f(&r["displacement"]["std_m"]), 0.111622) < 0.05,
        "{}",
        r["displacement"]["std_m"]
    );
    assert!(rel(f(&r["displacement"]["mean_m"]), 0.2389) < 0.02);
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

/// The non-Gaussian case of the PDE issue: tower drag, load case 2, white forcing.
#[test]
fn tower_drag_pde_and_monte_carlo_agree_on_mean_sigma_and_the_upper_tail() {
    let structure = json!({"tower": "nrel5mw-thesis", "mode": 1});
    let load = json!({"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}});
    let pde = run("pde", json!({"structure": structure, "load": load}));
    let mc = run(
        "monte-carlo",
        json!({"structure": structure, "load": load,
        "discretisation": {"duration_s": 100000, "transient_s": 200, "seed": 9}}),
    );
    let (pm, ps) = (
        f(&pde["displacement"]["mean_m"]),
        f(&pde["displacement"]["std_m"]),
    );
    let (mm, ms) = (
        f(&mc["displacement"]["mean_m"]),
        f(&mc["displacement"]["std_m"]),
    );
    assert!(rel(mm, pm) < 0.01, "mean {mm} vs {pm}");
    assert!(rel(ms, ps) < 0.05, "std {ms} vs {ps}");
    // Upper 10⁻³ quantile of the PDE's marginal.
    let xs: Vec<f64> = pde["displacement"]["pdf"]["x_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let dens: Vec<f64> = pde["displacement"]["pdf"]["density"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .collect();
    let h = xs[1] - xs[0];
    let mut cdf = 0.0;
    let mut q = xs[xs.len() - 1];
    for (x, d) in xs.iter().zip(&dens) {
        cdf += d * h;
        if cdf >= 1.0 - 1e-3 {
            q = *x;
            break;
        }
    }
    let mq = f(&mc["tail"]["quantile_0_999_m"]);
    assert!(
        ((mq - q) / ps).abs() < 0.15,
        "q0.999: MC {mq} vs PDE {q} (σ {ps})"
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

impl stochtower::processes::Progress for Recorder {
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
