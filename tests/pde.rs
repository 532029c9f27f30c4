//! The PDE process on the thesis' SDOF grids and small tower grids (the thesis-resolution
//! tower case is in `benches/pde.rs`).

use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::{json, Value};
use stochtower::processes::{self, run_to_completion, Limits, ProcessError, Progress, Silent};

fn run(inputs: Value) -> Value {
    run_to_completion("pde", &inputs, &Silent).unwrap_or_else(|e| panic!("{:?}", e.to_problem()))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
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
    // (shared/bench/pde_baseline.py): 0.4573307.
    assert!(rel(std, 0.4573) < 0.01, "{std}");
    assert!((std - 0.4573307).abs() < 2e-6, "{std}");
    // The scheme's known bias: mean velocity −Δẋ/2 is absorbed; the mean displacement stays 3.
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
    assert!(r["convergence"]["converged"].as_bool().unwrap());
    assert_eq!(r["convergence"]["solver"], "aggregation");
}

#[test]
fn power_iteration_and_aggregation_agree_on_the_simple_scheme() {
    let base = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                      "discretisation": {"scheme": "simple", "grid": thesis_white_grid()}});
    let mut power = base.clone();
    power["options"] = json!({"solver": "power", "warm_start": "delta"});
    let a = run(base);
    let p = run(power);
    assert!((f(&a["displacement"]["std_m"]) - f(&p["displacement"]["std_m"])).abs() < 1e-7);
    assert!(f(&p["convergence"]["iterations"]) > 10.0 * f(&a["convergence"]["iterations"]));
}

#[test]
fn moment_scheme_is_within_0_5_percent_of_the_discrete_truth_on_the_same_grid() {
    let r = run(
        json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                       "discretisation": {"grid": thesis_white_grid()}}),
    );
    let std = f(&r["displacement"]["std_m"]);
    assert!(rel(std, 0.44411) < 0.005, "{std}");
    // In fact the remap keeps second moments exactly: the gap is the force grid's ±5σ cut.
    assert!(rel(std, 0.444107) < 1e-4, "{std}");
    assert!(rel(f(&r["velocity"]["std_m_per_s"]), 1.97227f64.sqrt()) < 1e-4);
    assert!(f(&r["negative_probability"]) > -1e-8);
    assert!(f(&r["out_of_domain_probability"]) < 1e-5);
    // The reported PDFs integrate to 1.
    let dx = 5.0 / 100.0;
    let mass: f64 = r["displacement"]["pdf"]["density"]
        .as_array()
        .unwrap()
        .iter()
        .map(f)
        .sum::<f64>()
        * dx;
    assert!((mass - 1.0).abs() < 1e-6, "{mass}");
}

#[test]
fn sdof_ar1_force_within_1_5_percent_of_the_analytic_response() {
    let r = run(
        json!({"structure": sdof(), "load": {"ar1": {"mean_n": 30, "phi": 0.7, "noise_variance_n2": 12.75}}}),
    );
    let std = f(&r["displacement"]["std_m"]);
    assert!(rel(std, 0.9718) < 0.015, "{std}");
    assert!(rel(f(&r["force"]["std_n"]), 5.0) < 0.01);
    assert!((f(&r["force"]["mean_n"]) - 30.0).abs() < 1e-6);
    assert_eq!(r["joint_pdf"]["density"].as_array().unwrap().len(), 61);
}

#[test]
fn tower_mode_1_load_case_10_ar1_within_2_percent_of_the_analytic_ar1_response() {
    let wind = json!({"v_ref_m_per_s": 20, "turbulence_class": "B", "forcing": "ar1"});
    let analytic = run_to_completion(
        "analytic",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": wind.clone()}}),
        &Silent,
    )
    .unwrap();
    let r = run(
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1}, "load": {"wind": wind},
                       "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}, "force": {"cells": 31}, "noise": {"cells": 21}}},
                       "options": {"tolerance": 1e-6}}),
    );
    let expected = f(&analytic["displacement"]["std_m"]);
    let std = f(&r["displacement"]["std_m"]);
    assert!(rel(std, expected) < 0.02, "{std} vs {expected}");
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
                         "discretisation": {"scheme": "simple", "grid": g3b}}),
    );
    let (a, b) = (
        f(&white["displacement"]["std_m"]),
        f(&ar1["displacement"]["std_m"]),
    );
    assert!((a - b).abs() < 1e-7, "white {a} vs ar1 {b}");
}

#[test]
fn non_gaussian_drag_force_moments_follow_the_linear_system_exactly() {
    let r = run(json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                       "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}},
                       "discretisation": {"stiffness": "flexibility-matrix"}}));
    let settings = &r["settings"]["force"];
    assert!((f(&settings["a"]) - 25.0108).abs() < 1e-3);
    // The moment scheme keeps the mean and variance of the linear response to any force PDF.
    assert!(rel(f(&r["displacement"]["mean_m"]), f(&r["analytic"]["mean_m"])) < 1e-6);
    assert!(rel(f(&r["displacement"]["std_m"]), f(&r["analytic"]["std_m"])) < 1e-3);
    // Mean modal force ≈ 399 N over K̃ = 1.809e6 N/m.
    assert!((f(&r["displacement"]["mean_m"]) - 399.03 / 1809033.4).abs() < 1e-6);
}

struct CancelAfter(AtomicUsize);

impl Progress for CancelAfter {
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
    let limits = Limits {
        memory_budget_bytes: 2 << 30,
    };
    match processes::find("pde").unwrap().prepare(&inputs, &limits) {
        Err(ProcessError::LimitExceeded {
            pointer,
            limit,
            requested,
            ..
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/grid");
            assert_eq!(limit, (2u64 << 30) as f64);
            assert!(requested > limit);
        }
        Err(e) => panic!("{e:?}"),
        Ok(_) => panic!("accepted a grid over budget"),
    }
}

#[test]
fn a_grid_too_narrow_for_the_response_fails_with_the_frame_probability() {
    let inputs = json!({"structure": sdof(), "load": {"white_noise": {"mean_n": 30, "std_n": 5}},
                        "discretisation": {"grid": {"x": {"min": 2.8, "max": 3.2, "cells": 21}}}});
    match run_to_completion("pde", &inputs, &Silent) {
        Err(ProcessError::DomainTooSmall(detail)) => assert!(detail.contains("frame"), "{detail}"),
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
    ];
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
fn a_tabulated_force_pdf_is_accepted() {
    // A uniform force on [20, 40] N: variance 100/3.
    let force: Vec<f64> = (0..=40).map(|i| 20.0 + 0.5 * i as f64).collect();
    let density = vec![1.0; force.len()];
    let r = run(
        json!({"structure": sdof(), "load": {"force_pdf": {"force_n": force, "density": density}}}),
    );
    assert!((f(&r["displacement"]["mean_m"]) - 3.0).abs() < 1e-6);
    assert!(rel(f(&r["displacement"]["std_m"]), f(&r["analytic"]["std_m"])) < 1e-3);
}
