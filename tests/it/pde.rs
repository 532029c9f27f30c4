//! The PDE process on the thesis' SDOF grids and small tower grids (the thesis-resolution
//! tower case is in `benches/pde.rs`), against exact values: the discrete-time (ZOH) Lyapunov
//! moments, golden values of MODEL.md, the continuous truth of a tabulated law, and Monte Carlo
//! for a clearly skewed response.
//!
//! The moment scheme's default warm start is the Gaussian with the exact stationary mean and
//! covariance, so every accuracy test also runs from the thesis' start (all probability in one
//! cell, `warm_start: "delta"`), where a solver that did nothing would be far off, and asserts
//! that the solve converged through a residual history spanning many decades.

use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::{self, run_to_completion, Limits, ProcessError};

fn run(inputs: Value) -> Value {
    run_to_completion("pde", &inputs, &Silent).unwrap_or_else(|e| panic!("{:?}", e.to_problem()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The same inputs started from the thesis' delta.
fn from_delta(mut inputs: Value) -> Value {
    inputs["options"]["warm_start"] = json!("delta");
    inputs
}

/// The solve converged, and from far. Single-grid solvers: the residual history falls by at
/// least `decades`. The multilevel solver: its coarsest level started from the warm start
/// (here the delta) and iterated, and every level met its target. (What proves the work is the
/// accuracy each test then asserts: a delta is nowhere near the answer.)
fn assert_converged_from_far(r: &Value, decades: f64) {
    let c = &r["convergence"];
    assert_eq!(c["converged"], true, "{c}");
    assert!(f(&c["iterations"]) >= 2.0, "{c}");
    if let Some(levels) = c["levels"].as_array() {
        let coarsest = &levels[0];
        assert_eq!(coarsest["start"], "warm start", "{c}");
        assert!(f(&coarsest["iterations"]) >= 20.0, "{coarsest}");
        for level in levels {
            assert!(
                f(&level["remaining_estimate"]) < f(&level["target"]),
                "{level}"
            );
        }
        return;
    }
    let history: Vec<f64> = c["residual_history"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| f(&p[1]))
        .collect();
    let largest = history.iter().cloned().fold(0.0, f64::max);
    assert!(
        largest > f(&c["tolerance"]) * 10f64.powf(decades),
        "the residual never was far above the tolerance: {history:?}"
    );
    assert!(f(&c["residual"]) < f(&c["tolerance"]));
}

/// max |p(x) − N(x; μ, σ²)| over the grid, relative to the Gaussian's peak.
fn gaussian_shape_error(xs: &Value, density: &Value, mean: f64, std: f64) -> f64 {
    let peak = 1.0 / (std * (2.0 * std::f64::consts::PI).sqrt());
    xs.as_array()
        .unwrap()
        .iter()
        .zip(density.as_array().unwrap())
        .map(|(x, d)| {
            let z = (f(x) - mean) / std;
            (f(d) - peak * (-0.5 * z * z).exp()).abs() / peak
        })
        .fold(0.0, f64::max)
}

fn sdof() -> Value {
    json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}})
}

fn thesis_white_grid() -> Value {
    json!({"x": {"min": 0.5, "max": 5.5, "cells": 101}, "v": {"min": -7, "max": 7, "cells": 281},
           "force": {"min": 5, "max": 55, "cells": 101}})
}

#[test]
fn simple_scheme_reproduces_its_own_answer_on_the_thesis_grid() {
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "discretisation": {"scheme": "simple", "time_step_s": 0.05, "grid": thesis_white_grid()}}),
    );
    let std = f(&r["displacement"]["std_m"]);
    // MODEL.md §8: 0.4573 (+2.9 % against 0.4445); scipy power iteration of the same scheme
    // (bench/pde_baseline.py): 0.4573307.
    assert!(rel(std, 0.4573) < 0.01, "{std}");
    assert!((std - 0.4573307).abs() < 2e-6, "{std}");
    // The scheme's known bias: mean velocity −Δẋ/2 is absorbed; the mean displacement stays 3.
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
    // The simple scheme does not keep the warm start's exact moments (its answer is 3 % off
    // them), so these figures are the solver's work.
    assert!(r["convergence"]["converged"].as_bool().unwrap());
    assert!(f(&r["convergence"]["iterations"]) > 10.0);
    assert_eq!(r["convergence"]["solver"], "aggregation");
}

#[test]
fn power_iteration_gmres_and_aggregation_agree_on_the_simple_scheme() {
    let base = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                      "discretisation": {"scheme": "simple", "grid": thesis_white_grid()}});
    let with = |options: Value| {
        let mut inputs = base.clone();
        inputs["options"] = options;
        run(inputs)
    };
    // Power iteration and GMRES from the thesis' delta start to an L1 change of 1e-10 per step.
    let p = with(json!({"solver": "power", "warm_start": "delta"}));
    let g = with(json!({"solver": "gmres", "warm_start": "delta"}));
    for r in [&p, &g] {
        assert_eq!(r["convergence"]["converged"], true);
    }
    let sp = f(&p["displacement"]["std_m"]);
    assert!((f(&g["displacement"]["std_m"]) - sp).abs() < 1e-8);
    // Aggregation (the default) stops when the marginals' predicted remaining change is below
    // 1e-5 (L1): measured 4.6e-6 from the converged marginals on this grid, σ 2.0e-6 (4.2e-6
    // and 1.9e-6 on the 201 × 561 grid); with a tolerance of 1e-9 the same to 1e-8.
    let a = run(base.clone());
    assert_eq!(a["convergence"]["termination"], "settled");
    assert_eq!(a["settings"]["solver"]["solver"], "aggregation");
    assert_eq!(a["settings"]["solver"]["marginals_target"], 1e-5);
    let marginals_l1 = |r: &Value| {
        let (h_x, h_v) = (0.05, 0.05);
        let l1 = |key: &str, h: f64| {
            r[key]["pdf"]["density"]
                .as_array()
                .unwrap()
                .iter()
                .zip(p[key]["pdf"]["density"].as_array().unwrap())
                .map(|(a, b)| (f(a) - f(b)).abs() * h)
                .sum::<f64>()
        };
        l1("displacement", h_x) + l1("velocity", h_v)
    };
    let off = marginals_l1(&a);
    assert!(off < 1e-5, "marginals {off:e} from the converged ones");
    assert!(rel(f(&a["displacement"]["std_m"]), sp) < 1e-5);
    let tight = with(json!({"tolerance": 1e-9}));
    assert!(marginals_l1(&tight) < 1e-9 * 10.0);
    assert!((f(&tight["displacement"]["std_m"]) - sp).abs() < 1e-8);
    assert!(f(&p["convergence"]["iterations"]) > 10.0 * f(&a["convergence"]["iterations"]));
}

/// Gaussian white noise on the thesis grid: the stationary density is exactly Gaussian with the
/// discrete-time Lyapunov moments (MODEL.md §5: σ_u² = 0.19723, σ_u̇² = 1.97227).
#[test]
fn moment_scheme_gives_the_exact_discrete_gaussian_on_the_thesis_grid_from_either_start() {
    let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                        "discretisation": {"grid": thesis_white_grid()}});
    for r in [run(inputs.clone()), run(from_delta(inputs))] {
        let std = f(&r["displacement"]["std_m"]);
        let exact = f(&r["analytic"]["std_m"]);
        // What is left: the frame's clamp and the force law's 1 − 4.4e-7 on its axis
        // (measured 1.3e-5).
        assert!(rel(std, exact) < 3e-5, "{std} vs {exact}");
        assert!(rel(std * std, 0.19723) < 5e-5, "{std}");
        let sv = f(&r["velocity"]["std_m_per_s"]);
        assert!(rel(sv * sv, 1.97227) < 5e-5, "{sv}");
        assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
        // The shape, not only the moments: within 1e-3 of the Gaussian's peak everywhere
        // (measured 1.4e-4; the earlier three-point remap's odd-even ripple was 1.7e-2).
        let shape = gaussian_shape_error(
            &r["displacement"]["pdf"]["x_m"],
            &r["displacement"]["pdf"]["density"],
            3.0,
            exact,
        );
        assert!(shape < 1e-3, "x marginal off the Gaussian by {shape}");
        let shape_v = gaussian_shape_error(
            &r["velocity"]["pdf"]["v_m_per_s"],
            &r["velocity"]["pdf"]["density"],
            0.0,
            f(&r["analytic"]["std_m_per_s"]),
        );
        assert!(shape_v < 1e-3, "v marginal off the Gaussian by {shape_v}");
        assert!(f(&r["shape"]["excess_kurtosis"]).abs() < 2e-3);
        // Gaussian tail beyond μ + 3σ: 1.3499e-3.
        assert!(rel(f(&r["tail"]["exceedance_probability"][1]), 1.3499e-3) < 0.02);
        assert!(f(&r["negative_probability"]) > -1e-8);
        assert!(f(&r["out_of_domain_probability"]) < 1e-5);
        // Beside the shape check, which can fail: the reported density integrates to 1.
        let mass: f64 = r["displacement"]["pdf"]["density"]
            .as_array()
            .unwrap()
            .iter()
            .map(f)
            .sum::<f64>()
            * 0.05;
        assert!((mass - 1.0).abs() < 1e-6, "{mass}");
        assert!(
            r["warnings"].as_array().unwrap().is_empty(),
            "{}",
            r["warnings"]
        );
    }
    let r = run(from_delta(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                        "discretisation": {"grid": thesis_white_grid()}}),
    ));
    assert_converged_from_far(&r, 6.0);
}

/// The thesis' AR(1) example (φ 0.7, σ_Z² 12.75, so σ_F = 5): against the exact discrete-time
/// AR(1) response computed by the analytic process, and the continuous golden 0.9718 m.
#[test]
fn sdof_ar1_force_matches_the_exact_discrete_response_from_either_start() {
    let load = json!({"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}});
    let analytic = run_to_completion(
        "analytic",
        &json!({"structure": sdof(), "load": load.clone()}),
        &Silent,
    )
    .unwrap();
    let exact = f(&analytic["discrete_time"]["std_m"]);
    let inputs = json!({"structure": sdof(), "load": load});
    let (gaussian, delta) = (run(inputs.clone()), run(from_delta(inputs)));
    assert_converged_from_far(&delta, 6.0);
    for r in [gaussian, delta] {
        let std = f(&r["displacement"]["std_m"]);
        // Measured 1.1e-5 on the default 61 × 61 × 41 grid.
        assert!(rel(std, exact) < 3e-5, "{std} vs {exact}");
        // ZOH against the continuous spectral answer: 0.1 % apart.
        assert!(rel(std, 0.9718) < 2e-3, "{std}");
        assert!(rel(f(&r["force"]["std_n"]), 5.0) < 1e-4);
        assert!((f(&r["force"]["mean_n"]) - 30.0).abs() < 1e-6);
        assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
        assert_eq!(r["joint_pdf"]["density"].as_array().unwrap().len(), 61);
        assert_eq!(r["input_law"]["axis"], "noise");
        assert!(f(&r["input_law"]["probability_on_grid"]) > 1.0 - 1e-6);
    }
}

#[test]
fn tower_mode_1_load_case_10_ar1_matches_the_exact_discrete_response_from_delta() {
    let wind = json!({"v_ref_m_per_s": 20, "turbulence_class": "B", "forcing": "ar1"});
    let analytic = run_to_completion(
        "analytic",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": wind.clone()}}),
        &Silent,
    )
    .unwrap();
    let r = run(from_delta(
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1}, "load": {"wind": wind},
               "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}, "force": {"cells": 31}, "noise": {"cells": 21}}}}),
    ));
    assert_converged_from_far(&r, 6.0);
    let exact = f(&analytic["discrete_time"]["std_m"]);
    let std = f(&r["displacement"]["std_m"]);
    // A coarse grid (h = σ/4): measured 5e-5 (with an L1 tolerance of 1e-6, 2.3e-4).
    assert!(rel(std, exact) < 2e-4, "{std} vs {exact}");
    assert!(
        rel(
            f(&r["displacement"]["mean_m"]),
            f(&analytic["displacement"]["mean_m"])
        ) < 1e-6
    );
}

/// With φ = 0 and the noise cells on the force cells, the simple AR(1) mapping is the white
/// one: the (x, ẋ) marginal must agree.
#[test]
fn simple_ar1_with_zero_correlation_equals_simple_white() {
    let grid = json!({"x": {"min": 0.5, "max": 5.5, "cells": 26}, "v": {"min": -7, "max": 7, "cells": 57},
                      "force": {"min": 5, "max": 55, "cells": 21}});
    let white = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                           "discretisation": {"scheme": "simple", "grid": grid.clone()},
                           "options": {"solver": "gmres"}}),
    );
    // F' = 0·F + Z with Z ~ N(30, 25) on the force cells: the white force, cell for cell.
    let mut g3b = grid.clone();
    g3b["noise"] = grid["force"].clone();
    let ar1 = run(
        json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.0, "noise_variance_n2": 25}},
                         "discretisation": {"scheme": "simple", "grid": g3b},
                         "options": {"solver": "gmres"}}),
    );
    let (a, b) = (
        f(&white["displacement"]["std_m"]),
        f(&ar1["displacement"]["std_m"]),
    );
    assert!((a - b).abs() < 1e-7, "white {a} vs ar1 {b}");
}

#[test]
fn non_gaussian_drag_force_moments_follow_the_linear_system_exactly_from_delta() {
    let r = run(from_delta(
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                       "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}},
                       "discretisation": {"stiffness": "flexibility-matrix"}}),
    ));
    assert_converged_from_far(&r, 6.0);
    let settings = &r["settings"]["force"];
    assert!((f(&settings["a"]) - 25.0108).abs() < 1e-3);
    // The moment scheme keeps the mean and variance of the linear response to the drag law
    // (its cells keep the law's own mean and variance): measured 2e-9 and 1.8e-5.
    assert!(rel(f(&r["displacement"]["mean_m"]), f(&r["analytic"]["mean_m"])) < 1e-6);
    assert!(rel(f(&r["displacement"]["std_m"]), f(&r["analytic"]["std_m"])) < 1e-4);
    // Mean modal force ≈ 399.03 N (MODEL.md §7) over K̃ = 1809033.4 N/m (table 6).
    assert!((f(&r["displacement"]["mean_m"]) - 399.03 / 1809033.4).abs() < 1e-8);
    assert!(f(&r["input_law"]["probability_on_grid"]) > 1.0 - 1e-6);
}

struct CancelAfter(AtomicUsize);

impl stochtower::observe::Observer for CancelAfter {
    fn report(&self, _fraction: f64, _message: &str) {
        self.0.fetch_add(1, Ordering::SeqCst);
    }
    fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::SeqCst) > 20
    }
}

#[test]
fn cancellation_stops_the_solver_within_iterations() {
    let inputs = json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                        "options": {"solver": "power", "max_iterations": 1000000, "tolerance": 1e-300}});
    let progress = CancelAfter(AtomicUsize::new(0));
    let err = run_to_completion("pde", &inputs, &progress).unwrap_err();
    assert!(matches!(err, ProcessError::Cancelled), "{err:?}");
    assert!(progress.0.load(Ordering::SeqCst) < 40);
}

#[test]
fn grids_over_the_memory_budget_are_refused_before_allocating() {
    let inputs = json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
                        "discretisation": {"grid": {"x": {"cells": 400}, "v": {"cells": 400}, "force": {"cells": 400}}}});
    let pde = processes::find("pde").unwrap();
    let refusal = |budget: u64| match pde.prepare(
        &inputs,
        &Limits {
            memory_budget_bytes: budget,
        },
    ) {
        Err(ProcessError::LimitExceeded {
            pointer,
            limit,
            requested,
            ..
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/grid");
            assert_eq!(limit, budget as f64);
            Some(requested)
        }
        Err(e) => panic!("{e:?}"),
        Ok(_) => None,
    };
    // 64 M state cells: far over the default 2 GiB.
    let requested = refusal(2 << 30).expect("refused at the default budget");
    assert!(requested > (2u64 << 30) as f64);
    // The estimate is the limit: accepted at exactly that budget, refused one byte below.
    assert!(
        refusal(requested as u64).is_none(),
        "refused at its own estimate"
    );
    assert_eq!(refusal(requested as u64 - 1), Some(requested));
}

/// The transient's limits, at each limit (accepted) and one past it (refused, naming it):
/// 200 times, 10⁶ steps of Δt = 0.05 s and 5·10¹⁰ cell-steps.
#[test]
fn transient_limits_hold_at_the_limit_and_refuse_one_past_it() {
    let pde = processes::find("pde").unwrap();
    let prepare = |times: Vec<f64>, grid: Value| {
        let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                            "discretisation": {"grid": grid},
                            "options": {"transient": {"times_s": times}}});
        pde.prepare(&inputs, &Limits::default()).map(|_| ())
    };
    let small = json!({"x": {"cells": 21}, "v": {"cells": 21}});
    let times = |n: usize| (0..n).map(|i| i as f64 * 0.05).collect::<Vec<_>>();
    assert!(prepare(times(200), small.clone()).is_ok());
    match prepare(times(201), small.clone()) {
        Err(ProcessError::InvalidInputs(errors)) => {
            assert_eq!(errors[0].pointer, "/inputs/options/transient/times_s");
            assert!(errors[0].message.contains("200"), "{errors:?}");
        }
        other => panic!("{other:?}"),
    }
    assert!(prepare(vec![50_000.0], small.clone()).is_ok());
    match prepare(vec![50_000.05], small.clone()) {
        Err(ProcessError::InvalidInputs(errors)) => {
            assert_eq!(errors[0].pointer, "/inputs/options/transient/times_s/0");
            assert!(errors[0].message.contains("1000000"), "{errors:?}");
        }
        other => panic!("{other:?}"),
    }
    // 100 × 500 cells × 10⁶ steps = 5·10¹⁰ exactly; one more v cell is over.
    let grid = |nv: usize| json!({"x": {"cells": 100}, "v": {"cells": nv}});
    assert!(prepare(vec![50_000.0], grid(500)).is_ok());
    match prepare(vec![50_000.0], grid(501)) {
        Err(ProcessError::LimitExceeded {
            pointer,
            limit,
            requested,
            ..
        }) => {
            assert_eq!(pointer, "/inputs/options/transient/times_s");
            assert_eq!(limit, 5e10);
            assert_eq!(requested, 100.0 * 501.0 * 1e6);
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}

#[test]
fn a_grid_too_narrow_for_the_response_fails_with_the_frame_probability() {
    let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                        "discretisation": {"grid": {"x": {"min": 2.8, "max": 3.2, "cells": 21}}}});
    match run_to_completion("pde", &inputs, &Silent) {
        Err(ProcessError::DomainTooSmall { detail, .. }) => {
            assert!(detail.contains("frame"), "{detail}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn pde_inputs_are_validated_by_pointer() {
    let white = json!({"white_noise": {"mean_n": 30, "std_n": 5}});
    let cases = vec![
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"grid": {"x": {"cells": 2}}}}),
            "/inputs/discretisation/grid/x/cells",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"grid": {"v": {"min": 3, "max": 1}}}}),
            "/inputs/discretisation/grid/v/max",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"scheme": "fancy"}}),
            "/inputs/discretisation/scheme",
        ),
        (
            json!({"structure": sdof(), "load": white, "options": {"solver": "aggregation"}}),
            "/inputs/options/solver",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"grid": {"noise": {"cells": 9}}}}),
            "/inputs/discretisation/grid/noise",
        ),
        (
            json!({"structure": sdof(), "load": {"wind": {"v_ref_m_per_s": 10, "forcing": "kaimal"}}}),
            "/inputs/load/wind/forcing",
        ),
        (
            json!({"structure": sdof(), "load": {"force_pdf": {"force_n": [1, 0], "density": [1, 1]}}}),
            "/inputs/load/force_pdf/force_n/1",
        ),
        (
            json!({"structure": sdof(), "load": {"tower_drag": {"v_ref_m_per_s": 4}}}),
            "/inputs/structure/sdof",
        ),
        (
            json!({"structure": sdof(), "load": white, "options": {"tolerance": -1}}),
            "/inputs/options/tolerance",
        ),
        (
            json!({"structure": sdof(), "load": white, "discretisation": {"grid": {"x": {"cells": 4002}, "v": {"cells": 3}}}}),
            "/inputs/discretisation/grid/x/cells",
        ),
    ];
    // The axis limit itself is accepted.
    let at_limit = json!({"structure": sdof(), "load": white, "discretisation": {"grid": {"x": {"cells": 4001}, "v": {"cells": 3}}}});
    assert!(processes::find("pde")
        .unwrap()
        .prepare(&at_limit, &Limits::default())
        .is_ok());
    for (inputs, pointer) in cases {
        match run_to_completion("pde", &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => {
                assert!(
                    errors.iter().any(|e| e.pointer == pointer),
                    "{inputs}: {errors:?}"
                )
            }
            other => panic!("{inputs}: {other:?}"),
        }
    }
}

#[test]
fn a_tabulated_force_pdf_gives_the_continuous_truth() {
    // A uniform force on [20, 40] N: mean 30, variance 100/3 exactly. The exact ZOH response to
    // a white force of that variance (MODEL.md §5 scaled by 100/3 ÷ 25: σ_u² = 0.19723·4/3),
    // computed independently by the analytic process: 0.5128105 m.
    let analytic = run_to_completion(
        "analytic",
        &json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": (100.0f64 / 3.0).sqrt()}}}),
        &Silent,
    )
    .unwrap();
    let truth = f(&analytic["discrete_time"]["std_m"]);
    assert!(rel(truth * truth, 0.19723 * 4.0 / 3.0) < 5e-5);
    let force: Vec<f64> = (0..=40).map(|i| 20.0 + 0.5 * i as f64).collect();
    let density = vec![1.0; force.len()];
    let r = run(from_delta(
        json!({"structure": sdof(), "load": {"force_pdf": {"force_n": force, "density": density}}}),
    ));
    assert_converged_from_far(&r, 6.0);
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
    // Measured 5.7e-6 (the force cells hold the law's exact variance, not 34.0 as point
    // samples of the density did).
    let std = f(&r["displacement"]["std_m"]);
    assert!(rel(std, truth) < 3e-5, "{std} vs {truth}");
    assert!(rel(f(&r["input_law"]["grid_std_n"]), (100.0f64 / 3.0).sqrt()) < 1e-9);
    assert_eq!(f(&r["input_law"]["probability_on_grid"]), 1.0);
}

fn exponential_force() -> Value {
    let force: Vec<f64> = (0..=300).map(|i| 0.5 * i as f64).collect();
    let density: Vec<f64> = force.iter().map(|x| (-x / 10.0).exp()).collect();
    json!({"force_pdf": {"force_n": force, "density": density}})
}

/// A heavily damped oscillator (ζ 0.7, Δt 0.2 s: the response forgets in about five steps)
/// under an exponential force (mean 10 N, skewness 2): a clearly skewed response, checked
/// against Monte Carlo on skewness, kurtosis and the 10⁻³ quantiles, where the Gaussian with
/// the same mean and σ fails.
#[test]
fn a_skewed_response_agrees_with_monte_carlo_where_the_gaussian_fails() {
    let structure = json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.7}});
    let pde = run(from_delta(
        json!({"structure": structure, "load": exponential_force(),
        "discretisation": {"time_step_s": 0.2,
            "grid": {"x": {"min": -1.2, "max": 12, "cells": 265}, "v": {"min": -8, "max": 20, "cells": 141}}}}),
    ));
    assert_converged_from_far(&pde, 6.0);
    let mc = run_to_completion(
        "monte-carlo",
        &json!({"structure": structure, "load": exponential_force(),
            "discretisation": {"time_step_s": 0.2, "duration_s": 990000, "realisations": 4, "seed": 7}}),
        &Silent,
    )
    .unwrap();
    assert_eq!(mc["samples"], 19_800_000);
    let (mean, std) = (
        f(&pde["displacement"]["mean_m"]),
        f(&pde["displacement"]["std_m"]),
    );
    // Exact moments first (the law's mean is 10 (1 − e⁻¹⁵) N).
    assert!(rel(std, f(&pde["analytic"]["std_m"])) < 1e-6);
    assert!((mean - f(&pde["analytic"]["mean_m"])).abs() < 1e-6);
    // Monte Carlo's sampling error for 2·10⁷ samples, the standard deviation over 8 seeds:
    // skewness 0.0019, excess kurtosis 0.011, q(0.999) 0.0027 m, q(0.001) 0.00022 m. Tolerances:
    // 4 such errors plus the PDE grid's effect on each (halving h moves the quantiles by up to
    // 0.003 m, the moments by < 1e-6).
    let checks = [
        ("skewness", f(&mc["shape"]["skewness"]), 0.01),
        ("excess kurtosis", f(&mc["shape"]["excess_kurtosis"]), 0.05),
        ("q(0.001)", f(&mc["tail"]["quantile_0_001_m"]), 0.004),
        ("q(0.999)", f(&mc["tail"]["quantile_0_999_m"]), 0.015),
    ];
    let pde_values = [
        f(&pde["shape"]["skewness"]),
        f(&pde["shape"]["excess_kurtosis"]),
        f(&pde["tail"]["quantile_0_001_m"]),
        f(&pde["tail"]["quantile_0_999_m"]),
    ];
    // The Gaussian of the same mean and σ: no skewness, no excess kurtosis, μ ∓ 3.0902σ.
    let gaussian = [0.0, 0.0, mean - 3.0902 * std, mean + 3.0902 * std];
    for (((name, mc_value, tolerance), pde_value), gauss) in
        checks.iter().zip(pde_values).zip(gaussian)
    {
        assert!(
            (pde_value - mc_value).abs() < *tolerance,
            "{name}: PDE {pde_value} vs Monte Carlo {mc_value}"
        );
        assert!(
            (gauss - mc_value).abs() > 10.0 * tolerance,
            "{name}: the Gaussian {gauss} would pass against {mc_value}"
        );
    }
    // Clearly skewed: about 1.0 and 1.59.
    assert!(pde_values[0] > 0.9 && pde_values[1] > 1.4, "{pde_values:?}");
}

/// Issue 9's converged, wrong answer: the thesis' grid with its noise axis centred on zero
/// holds 0.85 of N((1 − φ)μ, σ_Z²) = N(9, 3.571²). Refused by pointer, with the bounds that
/// would hold the law; a loss between 1e-6 and 1e-3 runs with a warning.
#[test]
fn an_input_law_off_its_axis_is_refused_or_warned_about() {
    let thesis = json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
        "discretisation": {"grid": {"x": {"min": -0.5, "max": 6.5, "cells": 141}, "v": {"min": -11, "max": 11, "cells": 441},
                                    "force": {"min": 10, "max": 50, "cells": 81}, "noise": {"min": -12.5, "max": 12.5, "cells": 51}}}});
    let started = std::time::Instant::now();
    match processes::find("pde")
        .unwrap()
        .prepare(&thesis, &Limits::default())
    {
        Err(ProcessError::InvalidInputs(errors)) => {
            let e = &errors[0];
            assert_eq!(e.pointer, "/inputs/discretisation/grid/noise");
            // P(−12.75 < Z ≤ 12.75) for Z ~ N(9, 12.75): 0.853189 (scipy.stats.norm).
            for needle in [
                "-12.5 … 12.5",
                "0.853189",
                "would hold 1 − 1e-6",
                "-8.46664",
                "26.4666",
            ] {
                assert!(e.message.contains(needle), "{needle}: {}", e.message);
            }
        }
        Err(e) => panic!("{e:?}"),
        Ok(_) => panic!("the thesis' zero-centred noise axis was accepted"),
    }
    assert!(
        started.elapsed() < std::time::Duration::from_secs(5),
        "refused before solving"
    );
    // White noise on ±4σ, 101 cells (h = 0.08σ): 2Q(4.04) = 5.3451e-5 left out.
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "discretisation": {"grid": {"force": {"min": 10, "max": 50}}}}),
    );
    let held = f(&r["input_law"]["probability_on_grid"]);
    assert!(rel(1.0 - held, 5.3451e-5) < 1e-3, "{held}");
    let warnings = r["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().any(|w| w
            .as_str()
            .unwrap()
            .contains("force axis 10 … 50 N leaves out 5.35e-5")),
        "{warnings:?}"
    );
}

/// The transient from rest: a point at x = 0, v = 0 under the thesis' white noise. The state
/// stays Gaussian; its mean and covariance follow the exact discrete-time recursion, which the
/// moment scheme keeps step by step (measured: σ within 8e-6, the mean within 1e-9).
#[test]
fn a_transient_from_rest_follows_the_exact_time_dependent_moments() {
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "options": {"transient": {"times_s": [0, 0.5, 1, 2, 5, 10, 30]}}}),
    );
    let t = &r["transient"];
    assert_eq!(t["steps"], json!([0, 10, 20, 40, 100, 200, 600]));
    assert_eq!(r["convergence"]["termination"], "times_reached");
    // Independent of the engine: the undamped-free response to a step of 30 N from rest,
    // 3 (1 − e^{−ζω₀t}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t)), at t = 1 s, for the continuous
    // system; the ZOH mean equals it at the sample times.
    let (zeta, w0) = (0.05f64, 10f64.sqrt());
    let wd = w0 * (1.0 - zeta * zeta).sqrt();
    let step = |t: f64| {
        3.0 * (1.0
            - (-zeta * w0 * t).exp()
                * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin()))
    };
    for (k, time) in [0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 30.0].iter().enumerate() {
        let (m, e) = (f(&t["moments"]["mean_m"][k]), f(&t["exact"]["mean_m"][k]));
        assert!((m - e).abs() < 1e-6, "t = {time}: mean {m} vs {e}");
        assert!(
            (e - step(*time)).abs() < 1e-9,
            "t = {time}: exact {e} vs {}",
            step(*time)
        );
        if k > 0 {
            for (ours, exact) in [("std_m", "std_m"), ("std_m_per_s", "std_m_per_s")] {
                let (a, b) = (f(&t["moments"][ours][k]), f(&t["exact"][exact][k]));
                assert!(rel(a, b) < 3e-5, "t = {time}: {ours} {a} vs {b}");
            }
        }
    }
    // The density at 2 s is the Gaussian of those moments.
    let xs = t["x_m"].clone();
    let shape = gaussian_shape_error(
        &xs,
        &t["displacement_density"][3],
        f(&t["exact"]["mean_m"][3]),
        f(&t["exact"]["std_m"][3]),
    );
    // Measured 2.8e-4 of the peak.
    assert!(shape < 1e-3, "{shape}");
    // It approaches the stationary σ (MODEL.md §5: 0.44411).
    assert!(rel(f(&t["moments"]["std_m"][6]), 0.44411) < 1e-4);
}

#[test]
fn an_ar1_transient_from_a_gaussian_and_bad_transients() {
    let r = run(
        json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}},
        "options": {"transient": {"start": {"gaussian": {"mean_m": 1, "std_m": 0.2, "std_m_per_s": 0.5}},
                                  "times_s": [0, 1, 3, 10]}}}),
    );
    let t = &r["transient"];
    for k in 0..4 {
        let (m, e) = (f(&t["moments"]["mean_m"][k]), f(&t["exact"]["mean_m"][k]));
        // Measured 1.4e-7 m and 5.1e-6 (default grid, 6-point remap).
        assert!((m - e).abs() < 1e-6, "{k}: {m} vs {e}");
        let (s, se) = (f(&t["moments"]["std_m"][k]), f(&t["exact"]["std_m"][k]));
        assert!(rel(s, se) < 3e-5, "{k}: {s} vs {se}");
    }
    for (options, pointer) in [
        (
            json!({"transient": {"times_s": [2, 1]}}),
            "/inputs/options/transient/times_s/1",
        ),
        (
            json!({"transient": {"times_s": []}}),
            "/inputs/options/transient/times_s",
        ),
        (
            json!({"transient": {"times_s": [1e9]}}),
            "/inputs/options/transient/times_s/0",
        ),
        (
            json!({"transient": {"times_s": [1], "start": {"gaussian": {"mean_m": 0, "std_m": 0, "std_m_per_s": 1}}}}),
            "/inputs/options/transient/start/gaussian/std_m",
        ),
        (
            json!({"transient": {"times_s": [1], "start": {"job": "abc"}}}),
            "/inputs/options/transient/start/job",
        ),
    ] {
        let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}}, "options": options});
        match run_to_completion("pde", &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => {
                assert!(
                    errors.iter().any(|e| e.pointer == pointer),
                    "{pointer}: {errors:?}"
                )
            }
            other => panic!("{pointer}: {other:?}"),
        }
    }
}

/// The state grid's frame, like an input law's axis: a warning above 1e-6.
#[test]
fn a_crowded_frame_is_warned_about() {
    // x to ±3.5σ: the edges hold about 2Q(3.5) of the mass.
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "discretisation": {"grid": {"x": {"min": 1.446, "max": 4.554}}}}),
    );
    let warnings = r["warnings"].as_array().unwrap();
    assert!(
        warnings
            .iter()
            .any(|w| w.as_str().unwrap().contains("edge cells")
                && w.as_str().unwrap().contains("on the x axis")),
        "{warnings:?}"
    );
    // A transient whose start sits on the grid's edge, the later times well inside: the
    // crowded time is named.
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
               "discretisation": {"grid": {"x": {"min": 0.0, "max": 6.5}, "v": {"min": -9, "max": 9}}},
               "options": {"transient": {"times_s": [0, 0.5, 30]}}}),
    );
    let warnings = r["warnings"].as_array().unwrap();
    assert!(
        warnings.iter().any(|w| w
            .as_str()
            .unwrap()
            .starts_with("at t = 0 s the grid's edge cells")),
        "{warnings:?}"
    );
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    let wide =
        run(json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}));
    assert!(
        wide["warnings"].as_array().unwrap().is_empty(),
        "{}",
        wide["warnings"]
    );
}
