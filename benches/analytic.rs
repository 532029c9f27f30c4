//! Benchmark: the analytic response of the NREL 5-MW tower for all 15 thesis load cases
//! (IEC class B), modes 1–3. `cargo bench --bench analytic`.
//!
//! Two figures: the spectral solves alone (modal analysis done once), and the whole `analytic`
//! process per case (modal analysis, integrals, PDFs and the results document).

use std::hint::black_box;
use std::time::Instant;

use serde_json::json;
use stochtower::model::analytic::{response_moments, ForceSpectrum, ModalLoad};
use stochtower::model::oscillator::Oscillator;
use stochtower::model::presets::{iec_class_b_load_cases, thesis_thrust_model};
use stochtower::model::quadrature::QuadratureConfig;
use stochtower::model::spectra::{kaimal_length_scale_m, Kaimal};
use stochtower::model::structure::{StiffnessRoute, TowerModel};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let tower = TowerModel {
        name: "nrel5mw-thesis".into(),
        params: stochtower::model::presets::nrel5mw_thesis_tower(),
        dofs: 20,
        stiffness: StiffnessRoute::BeamFe,
        elements: Some(40),
    };
    let analysis = tower.analyse().unwrap();
    let thrust = thesis_thrust_model();
    let cases = iec_class_b_load_cases();
    let mut solve_ms = Vec::new();
    let mut evaluations = 0;
    for _ in 0..50 {
        let t0 = Instant::now();
        evaluations = 0;
        for case in cases {
            let regime = thrust.regime(case.v_ref_m_per_s);
            for mode in &analysis.modal.modes[..3] {
                let load = ModalLoad {
                    oscillator: Oscillator {
                        mass_kg: mode.modal_mass_kg,
                        stiffness_n_per_m: mode.modal_stiffness_n_per_m,
                        damping_kg_per_s: mode.modal_damping_kg_per_s,
                    },
                    participation: mode.top(),
                    mean_force_n: regime.mean_n(case.v_ref_m_per_s),
                    spectrum: ForceSpectrum::Kaimal {
                        spectrum: Kaimal {
                            mean_speed_m_per_s: case.v_ref_m_per_s,
                            sigma_v_m_per_s: case.sigma_v_m_per_s,
                            length_scale_m: kaimal_length_scale_m(90.55),
                        },
                        gain: regime.gain_n_per_m_per_s(case.v_ref_m_per_s),
                    },
                };
                let m = response_moments(&load, QuadratureConfig::default()).unwrap();
                evaluations += m.evaluations;
                black_box(m);
            }
        }
        solve_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let mut process_ms = Vec::new();
    for _ in 0..5 {
        let t0 = Instant::now();
        for case in cases {
            for mode in 1..=3 {
                let inputs = json!({
                    "structure": {"tower": "nrel5mw-thesis", "mode": mode}, "aerodynamics": "thesis",
                    "load": {"wind": {"v_ref_m_per_s": case.v_ref_m_per_s, "turbulence_class": "B"}},
                });
                black_box(run_to_completion("analytic", &inputs, &Silent).unwrap());
            }
        }
        process_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    // The default on the NREL 5-MW tower, the rotor (issue 23): one load case, and the 15 of
    // mode 1; the coherence table is built once per process, here in a first call outside the
    // timing (reported apart). The rows above name the thesis' model.
    let rotor_case = |v: f64| {
        json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
               "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}}})
    };
    let t0 = Instant::now();
    black_box(run_to_completion("analytic", &rotor_case(20.0), &Silent).unwrap());
    let first_ms = t0.elapsed().as_secs_f64() * 1e3;
    let mut one_ms = Vec::new();
    for _ in 0..9 {
        let t0 = Instant::now();
        black_box(run_to_completion("analytic", &rotor_case(20.0), &Silent).unwrap());
        one_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    // The same case with `options.dynamic_inflow` (the frozen wake's extra BEM solve and each
    // station's lag in every integrand evaluation).
    let mut dynamic = rotor_case(20.0);
    dynamic["options"] = json!({"dynamic_inflow": true});
    let mut dynamic_ms = Vec::new();
    for _ in 0..9 {
        let t0 = Instant::now();
        black_box(run_to_completion("analytic", &dynamic, &Silent).unwrap());
        dynamic_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    let mut all_ms = Vec::new();
    for _ in 0..3 {
        let t0 = Instant::now();
        for case in cases {
            black_box(
                run_to_completion("analytic", &rotor_case(case.v_ref_m_per_s), &Silent).unwrap(),
            );
        }
        all_ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    println!("| what (15 load cases × modes 1-3 = 45 responses) | median time |");
    println!("| --- | --- |");
    println!(
        "| spectral solves (σ_u, σ_u̇, σ_ü to 1e-10; {evaluations} integrand evaluations) | {:.2} ms |",
        median(solve_ms)
    );
    println!(
        "| whole `analytic` process per case (`aerodynamics: thesis`; modal analysis, PDFs, JSON document) | {:.1} ms |",
        median(process_ms)
    );
    println!(
        "| `analytic` by default (the rotor), one load case (20 m/s, mode 1; target < 5 ms) | {:.1} ms |",
        median(one_ms)
    );
    println!(
        "| the same with `options.dynamic_inflow` | {:.1} ms |",
        median(dynamic_ms)
    );
    println!(
        "| the same, 15 load cases of mode 1 | {:.1} ms |",
        median(all_ms)
    );
    println!("| first rotor call of a process (builds the coherence table) | {first_ms:.0} ms |");
}
