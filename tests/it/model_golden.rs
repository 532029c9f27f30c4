//! Golden values of MODEL.md §1–7 against the library layer, each with its tolerance stated.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use serde_json::Value;
use stochtower::model::analytic::{
    discrete_time_moments, response_moments, ForceSpectrum, ModalLoad,
};
use stochtower::model::ar1::{fit_to_spectrum, yule_walker, Ar1, SpectralFitConfig};
use stochtower::model::drag::{DragParams, ModalDrag};
use stochtower::model::modal::{modal_analysis, ModalAnalysis};
use stochtower::model::oscillator::Oscillator;
use stochtower::model::presets::{
    nrel5mw_thesis_flexibility, nrel5mw_thesis_tower, thesis_thrust_model,
};
use stochtower::model::quadrature::QuadratureConfig;
use stochtower::model::spectra::{kaimal_length_scale_m, Kaimal, TurbulenceClass};
use stochtower::model::stiffness::{
    beam_flexibility, flexibility_from_rows, stiffness_from_flexibility,
};

fn shared_tower() -> Value {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/tower_nrel5mw_thesis.json"
    ))
    .expect("reference tower (tests/data)");
    serde_json::from_str(&text).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn flexibility_route() -> ModalAnalysis {
    let tower = nrel5mw_thesis_tower();
    let lumped = tower.discretise(20);
    let k =
        stiffness_from_flexibility(&flexibility_from_rows(nrel5mw_thesis_flexibility())).unwrap();
    modal_analysis(&k, &lumped.lumped_masses_kg, tower.damping_ratio).unwrap()
}

fn beam_route(n_elements: usize) -> (DMatrix<f64>, ModalAnalysis) {
    let tower = nrel5mw_thesis_tower();
    let lumped = tower.discretise(20);
    let flex = beam_flexibility(&tower, 20, n_elements).unwrap();
    let k = stiffness_from_flexibility(&flex).unwrap();
    let modal = modal_analysis(&k, &lumped.lumped_masses_kg, tower.damping_ratio).unwrap();
    (k, modal)
}

#[test]
fn lumped_masses_match_thesis_table_2_within_1e_4() {
    let data = shared_tower();
    let lumped = nrel5mw_thesis_tower().discretise(20);
    for (i, row) in data["dofs"].as_array().unwrap().iter().enumerate() {
        let golden = row["lumped_mass_kg"].as_f64().unwrap();
        let err = rel(lumped.lumped_masses_kg[i], golden);
        assert!(
            err < 1e-4,
            "DOF {}: {} vs {golden} ({err:e})",
            i + 1,
            lumped.lumped_masses_kg[i]
        );
        let dz = row["dz_m"].as_f64().unwrap();
        assert!((lumped.segment_lengths_m[i] - dz).abs() < 1e-9);
        let d = row["outer_diameter_m"].as_f64().unwrap();
        assert!((lumped.outer_diameters_m[i] - d).abs() < 1e-9);
    }
    assert!((lumped.lumped_masses_kg[0] - 35841.6).abs() < 0.1);
    assert!((lumped.lumped_masses_kg[19] - 355622.2).abs() < 0.1);
}

#[test]
fn flexibility_route_reproduces_table_6_and_reports_two_negative_eigenvalues() {
    let modal = flexibility_route();
    assert_eq!(modal.discarded_eigenvalues.len(), 2);
    assert!(modal.discarded_eigenvalues.iter().all(|l| *l < 0.0));
    let golden = [
        (0.3361, 405574.9, 1809033.4, 17131.2),
        (3.0723, 142243.3, 53005758.2, 54917.1),
        (9.1793, 128105.5, 426131788.5, 147769.8),
    ];
    for (mode, (f, m, k, c)) in modal.modes.iter().zip(golden) {
        // Table 6 prints f to 4 decimals: compare it at half a unit of its last digit.
        assert!(
            (mode.frequency_hz - f).abs() <= 0.5e-4,
            "f {}",
            mode.frequency_hz
        );
        assert!(
            rel(mode.modal_mass_kg, m) < 1e-5,
            "M {}",
            mode.modal_mass_kg
        );
        assert!(
            rel(mode.modal_stiffness_n_per_m, k) < 1e-5,
            "K {}",
            mode.modal_stiffness_n_per_m
        );
        assert!(
            rel(mode.modal_damping_kg_per_s, c) < 1e-5,
            "C {}",
            mode.modal_damping_kg_per_s
        );
    }
}

#[test]
fn flexibility_route_shapes_match_table_5_within_1e_4() {
    let modal = flexibility_route();
    let data = shared_tower();
    for (i, row) in data["mode_shapes"]["rows"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        for (j, key) in ["phi1", "phi2", "phi3"].iter().enumerate() {
            let golden = row[key].as_f64().unwrap();
            let got = modal.modes[j].shape[i];
            assert!(
                (got - golden).abs() < 1e-4,
                "mode {} dof {}: {got} vs {golden}",
                j + 1,
                i + 1
            );
        }
    }
    assert!((modal.modes[1].top() + 0.168547).abs() < 1e-5);
}

#[test]
fn beam_route_frequencies_and_modal_masses_match_table_6() {
    let (_, modal) = beam_route(40);
    for (mode, f) in modal.modes.iter().zip([0.3361, 3.0723, 9.1793]) {
        assert!(
            rel(mode.frequency_hz, f) < 1e-3,
            "{} vs {f}",
            mode.frequency_hz
        );
    }
    // Modal mass and stiffness of the beam route against table 6 (measured: M̃ 7e-6, 7e-5,
    // 1.8e-3; K̃ 1.2e-4, 2.0e-4, 2.0e-3): a test of φᵀMφ and φᵀKφ that can fail, beside the
    // orthogonality test below, which restates their definition.
    for (mode, (m, k)) in modal.modes.iter().zip([
        (405574.9, 1809033.4),
        (142243.3, 53005758.2),
        (128105.5, 426131788.5),
    ]) {
        let tol = if mode.mode == 3 { 3e-3 } else { 5e-4 };
        assert!(
            rel(mode.modal_mass_kg, m) < tol,
            "M̃{}: {}",
            mode.mode,
            mode.modal_mass_kg
        );
        assert!(
            rel(mode.modal_stiffness_n_per_m, k) < tol,
            "K̃{}: {}",
            mode.mode,
            mode.modal_stiffness_n_per_m
        );
    }
    assert!(modal.discarded_eigenvalues.is_empty());
}

#[test]
fn beam_top_flexibility_matches_thesis_frame_model() {
    let tower = nrel5mw_thesis_tower();
    let flex = beam_flexibility(&tower, 20, 40).unwrap();
    assert!(rel(flex[(19, 19)], 5.5334e-7) < 2e-4, "{}", flex[(19, 19)]);
}

/// Independent route: the cubic Hermite finite-element model of the same piecewise-constant EI
/// (element stiffness EI/L³·[[12, 6L, −12, 6L], …], clamped at the base), factorised densely and
/// solved for a unit load at each DOF. It is nodally exact for nodal loads, so it must agree with
/// the unit-load closed form the product uses to round-off.
#[test]
fn beam_flexibility_equals_the_finite_element_solution() {
    let tower = nrel5mw_thesis_tower();
    for (n_dofs, n_elements) in [(20, 40), (10, 10), (5, 60), (3, 9)] {
        let flex = beam_flexibility(&tower, n_dofs, n_elements).unwrap();
        let l = tower.height_m / n_elements as f64;
        let n_free = 2 * n_elements;
        let mut k = DMatrix::<f64>::zeros(n_free, n_free);
        for e in 0..n_elements {
            let ei = tower.youngs_modulus_pa * tower.second_moment_m4((e as f64 + 0.5) * l);
            let c = ei / l.powi(3);
            let ke = [
                [12.0, 6.0 * l, -12.0, 6.0 * l],
                [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
                [-12.0, -6.0 * l, 12.0, -6.0 * l],
                [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
            ];
            // (w, θ) of nodes e and e + 1; node 0 is clamped.
            let index = |a: usize| (2 * e + a).checked_sub(2);
            for (a, row) in ke.iter().enumerate() {
                for (b, kab) in row.iter().enumerate() {
                    if let (Some(ia), Some(ib)) = (index(a), index(b)) {
                        k[(ia, ib)] += c * kab;
                    }
                }
            }
        }
        let chol = k.cholesky().unwrap();
        let step = n_elements / n_dofs;
        let w = |dof: usize| 2 * (dof + 1) * step - 2;
        for j in 0..n_dofs {
            let mut load = nalgebra::DVector::<f64>::zeros(n_free);
            load[w(j)] = 1.0;
            let x = chol.solve(&load);
            for i in 0..n_dofs {
                assert!(
                    rel(flex[(i, j)], x[w(i)]) < 1e-9,
                    "{n_dofs}/{n_elements} ({i},{j}): {} vs FE {}",
                    flex[(i, j)],
                    x[w(i)]
                );
            }
        }
    }
}

/// A uniform cantilever: f(a, b) = a²(3b − a)/(6EI) for a ≤ b (tip L³/3EI).
#[test]
fn a_uniform_cantilever_has_the_textbook_flexibility() {
    let mut tower = nrel5mw_thesis_tower();
    tower.top_outer_diameter_m = tower.base_outer_diameter_m;
    tower.top_wall_thickness_m = tower.base_wall_thickness_m;
    let ei = tower.youngs_modulus_pa * tower.second_moment_m4(0.0);
    let flex = beam_flexibility(&tower, 8, 16).unwrap();
    for i in 0..8 {
        for j in 0..8 {
            let a = (i.min(j) + 1) as f64 * tower.height_m / 8.0;
            let b = (i.max(j) + 1) as f64 * tower.height_m / 8.0;
            let exact = a * a * (3.0 * b - a) / (6.0 * ei);
            assert!(rel(flex[(i, j)], exact) < 1e-12, "({i},{j})");
        }
    }
}

#[test]
fn beam_stiffness_is_symmetric_positive_definite_and_shapes_m_orthogonal() {
    for n_elements in [20, 40, 100] {
        let (k, modal) = beam_route(n_elements);
        assert!((&k - k.transpose()).norm() <= 1e-12 * k.norm());
        assert!(
            k.clone().cholesky().is_some(),
            "K not SPD for {n_elements} elements"
        );
        let masses = nrel5mw_thesis_tower().discretise(20).lumped_masses_kg;
        assert!(masses.iter().all(|m| *m > 0.0));
        for a in &modal.modes {
            for b in &modal.modes {
                let dot: f64 = (0..20).map(|i| masses[i] * a.shape[i] * b.shape[i]).sum();
                if a.mode == b.mode {
                    assert!(rel(dot, a.modal_mass_kg) < 1e-12);
                } else {
                    let scale = (a.modal_mass_kg * b.modal_mass_kg).sqrt();
                    assert!(
                        dot.abs() < 1e-8 * scale,
                        "modes {} {}: {dot}",
                        a.mode,
                        b.mode
                    );
                }
            }
            let peak = a.shape.iter().fold(0.0_f64, |p, v| p.max(v.abs()));
            assert!((peak - 1.0).abs() < 1e-15);
            assert!(a.shape.iter().any(|v| (*v - 1.0).abs() < 1e-15));
        }
    }
}

fn sdof_example() -> Oscillator {
    Oscillator::from_damping_ratio(1.0, 10.0, 0.05)
}

#[test]
fn sdof_white_noise_spectral_and_discrete_golden() {
    let load = ModalLoad {
        oscillator: sdof_example(),
        participation: 1.0,
        mean_force_n: 30.0,
        spectrum: ForceSpectrum::DiscreteWhite {
            std_n: 5.0,
            time_step_s: 0.05,
        },
    };
    let m = response_moments(&load, QuadratureConfig::default()).unwrap();
    assert!((m.mean_m - 3.0).abs() < 1e-12);
    // σ_u² = 0.19764 (the band above Nyquist adds 3e-6 relative); σ_u̇² = 1.97008 to Nyquist.
    assert!(rel(m.std_m.powi(2), 0.19764) < 2e-5, "{}", m.std_m.powi(2));
    assert!(
        rel(m.std_m_per_s.powi(2), 1.97008) < 5e-6,
        "{}",
        m.std_m_per_s.powi(2)
    );
    let d = discrete_time_moments(&load).unwrap().unwrap();
    assert!((d.mean_m - 3.0).abs() < 1e-10);
    assert!(
        rel(d.std_m.powi(2), 0.19723) < 2.5e-5,
        "{}",
        d.std_m.powi(2)
    );
    assert!(
        rel(d.std_m_per_s.powi(2), 1.97227) < 2.5e-5,
        "{}",
        d.std_m_per_s.powi(2)
    );
    assert!(rel(d.std_m, 0.44411) < 1e-5, "{}", d.std_m);
}

#[test]
fn sdof_ar1_force_golden() {
    let process = Ar1 {
        phi: 0.7,
        noise_std: 12.75_f64.sqrt(),
        time_step_s: 0.05,
    };
    assert!(rel(process.variance(), 25.0) < 1e-12);
    let load = ModalLoad {
        oscillator: sdof_example(),
        participation: 1.0,
        mean_force_n: 30.0,
        spectrum: ForceSpectrum::Ar1 { process, gain: 1.0 },
    };
    let m = response_moments(&load, QuadratureConfig::default()).unwrap();
    // scipy.integrate.quad of the same integral: 0.9718397854.
    assert!(rel(m.std_m, 0.9718397854) < 1e-7, "{}", m.std_m);
    let d = discrete_time_moments(&load).unwrap().unwrap();
    assert!(
        rel(d.std_m, m.std_m) < 0.01,
        "discrete {} spectral {}",
        d.std_m,
        m.std_m
    );
}

fn tower_mode1_load(v: f64, sigma_v: f64) -> ModalLoad {
    let osc = Oscillator {
        mass_kg: 405574.9,
        stiffness_n_per_m: 1809033.4,
        damping_kg_per_s: 17131.2,
    };
    let regime = thesis_thrust_model().regime(v);
    ModalLoad {
        oscillator: osc,
        participation: 1.0,
        mean_force_n: regime.mean_n(v),
        spectrum: ForceSpectrum::Kaimal {
            spectrum: Kaimal {
                mean_speed_m_per_s: v,
                sigma_v_m_per_s: sigma_v,
                length_scale_m: kaimal_length_scale_m(90.55),
            },
            gain: regime.gain_n_per_m_per_s(v),
        },
    }
}

#[test]
fn tower_mode1_load_cases_2_and_10() {
    assert!((kaimal_length_scale_m(90.55) - 340.2).abs() < 1e-12);
    for (v, sigma_v, mean, std_golden, std_scipy) in [
        (4.0, 1.204, 0.1180, 0.02602, 0.026044337),
        (20.0, 2.884, 0.2389, 0.11148, 0.111607354),
    ] {
        assert!((TurbulenceClass::B.sigma_v_m_per_s(v) - sigma_v).abs() < 1e-12);
        let m =
            response_moments(&tower_mode1_load(v, sigma_v), QuadratureConfig::default()).unwrap();
        assert!((m.mean_m - mean).abs() < 0.5e-4, "mean {}", m.mean_m);
        // Against scipy.integrate.quad (epsrel 1e-12) of the same integral: 1e-6.
        assert!(
            rel(m.std_m, std_scipy) < 1e-6,
            "std {} vs {std_scipy}",
            m.std_m
        );
        // MODEL.md's printed golden is 0.1 % lower; it is reproduced with L_k ≈ 341.75 m instead
        // of 340.2 m, so it follows another length-scale convention. Stated tolerance: 0.2 %.
        assert!(
            rel(m.std_m, std_golden) < 2e-3,
            "std {} vs golden {std_golden}",
            m.std_m
        );
        assert!(m.relative_error_estimate < 1e-8);
    }
}

/// The adaptive integral against a brute-force composite Simpson rule on a fine uniform grid
/// (4 million panels to 40 rad/s) plus the analytic ω⁻⁴·ω^(−5/3) tail beyond.
#[test]
fn analytic_variance_equals_fine_grid_integration() {
    let load = tower_mode1_load(20.0, 2.884);
    let adaptive = response_moments(&load, QuadratureConfig::default()).unwrap();
    let osc = load.oscillator;
    let f = |w: f64| osc.transfer_squared(w) * load.spectrum.psd(w);
    let (upper, n) = (40.0, 4_000_000usize);
    let h = upper / n as f64;
    let mut sum = f(0.0) + f(upper);
    for i in 1..n {
        sum += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    // Tail: |H|² ≈ 1/(M²ω⁴), S ∝ ω^(−5/3) ⇒ ∫_W^∞ f ≈ f(W)·W/(4 + 5/3 − 1).
    let tail = f(upper) * upper / (4.0 + 5.0 / 3.0 - 1.0);
    let brute = (sum * h / 3.0 + tail).sqrt();
    assert!(
        rel(adaptive.std_m, brute) < 1e-6,
        "{} vs {brute}",
        adaptive.std_m
    );
}

#[test]
fn sigma_scales_linearly_with_c_fluct() {
    let base = tower_mode1_load(20.0, 2.884);
    let m1 = response_moments(&base, QuadratureConfig::default()).unwrap();
    for factor in [0.5, 2.0, 3.7] {
        let mut load = base;
        if let ForceSpectrum::Kaimal { gain, .. } = &mut load.spectrum {
            *gain *= factor;
        }
        let m = response_moments(&load, QuadratureConfig::default()).unwrap();
        assert!(rel(m.std_m, factor * m1.std_m) < 1e-9);
        assert!(rel(m.std_m_per_s, factor * m1.std_m_per_s) < 1e-9);
        assert_eq!(m.mean_m, m1.mean_m);
    }
}

/// Restates Rice's Gaussian formula (MODEL.md §10) for the tower; it stands beside the tests
/// that can fail for the same rate: the white-noise SDOF's ν₀ = f_n below, and the Monte Carlo
/// counted up-crossings against this formula (tests/it/montecarlo.rs).
#[test]
fn rice_formula_at_the_mean_is_sigma_ratio() {
    let m = response_moments(&tower_mode1_load(4.0, 1.204), QuadratureConfig::default()).unwrap();
    let nu0 = m.upcrossing_rate_per_s(m.mean_m);
    assert!(rel(nu0, m.std_m_per_s / (2.0 * PI * m.std_m)) < 1e-15);
    // At 4 m/s much of the Kaimal energy lies below the 0.336 Hz resonance (quasi-static
    // response), so the mean crossing rate is lower than the natural frequency.
    assert!(nu0 > 0.2 && nu0 < 0.336, "{nu0}");
    let a = m.mean_m + 2.0 * m.std_m;
    assert!(rel(m.upcrossing_rate_per_s(a), nu0 * (-2.0_f64).exp()) < 1e-12);
}

/// For an SDOF under white noise σ_u̇²/σ_u² = k/m exactly when the spectrum extends to ∞; the
/// Nyquist cut-off of the sampled force removes 0.3 % of σ_u̇² (MODEL.md §5: 1.97008 against
/// 1.9764), so ν₀⁺ is the natural frequency within 0.2 %.
#[test]
fn rice_mean_crossing_rate_of_white_noise_sdof_is_natural_frequency() {
    let load = ModalLoad {
        oscillator: sdof_example(),
        participation: 1.0,
        mean_force_n: 30.0,
        spectrum: ForceSpectrum::DiscreteWhite {
            std_n: 5.0,
            time_step_s: 0.05,
        },
    };
    let m = response_moments(&load, QuadratureConfig::default()).unwrap();
    let fn_hz = 10f64.sqrt() / (2.0 * PI);
    assert!(
        rel(m.mean_upcrossing_rate_hz(), fn_hz) < 2e-3,
        "{}",
        m.mean_upcrossing_rate_hz()
    );
}

#[test]
fn ar1_fit_to_kaimal_golden_eq_71() {
    let kaimal = Kaimal {
        mean_speed_m_per_s: 16.0,
        sigma_v_m_per_s: 2.464,
        length_scale_m: 340.2,
    };
    let fit = fit_to_spectrum(
        |w| kaimal.psd_per_rad_per_s(w),
        2.464_f64.powi(2),
        0.05,
        SpectralFitConfig::default(),
    )
    .unwrap();
    // Thesis: φ = 0.9966, σ = 0.203 (rounded). A precise fit: φ ≈ 0.99663, σ ≈ 0.2020;
    // scipy's bounded minimiser on the same 100 001-point grid gives 0.9966335, 0.2020119.
    assert!(
        (fit.process.phi - 0.9966335).abs() < 2e-7,
        "phi {}",
        fit.process.phi
    );
    assert!(
        (fit.process.noise_std - 0.2020119).abs() < 5e-5,
        "sigma {}",
        fit.process.noise_std
    );
    assert!((fit.process.phi - 0.9966).abs() < 0.5e-4);
    assert!((fit.process.noise_std - 0.203).abs() < 1.5e-3);
}

#[test]
fn yule_walker_recovers_an_ar1_series() {
    // A deterministic LCG + Box–Muller keeps the test free of RNG crates.
    let mut state: u64 = 0x2545_F491_4F6C_DD1D;
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    };
    let (phi, sigma, n) = (0.8, 1.5, 400_000);
    let mut x = 0.0;
    let mut series = Vec::with_capacity(n);
    for _ in 0..n {
        let z = (-2.0 * uniform().ln()).sqrt() * (2.0 * PI * uniform()).cos();
        x = phi * x + sigma * z;
        series.push(x + 10.0);
    }
    let (fit, mean) = yule_walker(&series, 0.05).unwrap();
    // Standard error of φ̂ ≈ √((1 − φ²)/n) = 9.5e-4: allow 4 of them.
    assert!((fit.phi - phi).abs() < 4e-3, "{}", fit.phi);
    assert!(rel(fit.noise_std, sigma) < 0.01, "{}", fit.noise_std);
    assert!((mean - 10.0).abs() < 0.1);
}

#[test]
fn tower_drag_golden_mode_1_load_case_2() {
    let modal = flexibility_route();
    let lumped = nrel5mw_thesis_tower().discretise(20);
    let params = DragParams {
        v_ref_m_per_s: 4.0,
        sigma_v_m_per_s: 1.204,
        drag_coefficient: 0.3,
        air_density_kg_per_m3: 1.25,
        shear_exponent: 0.14,
        z_ref_m: 87.6,
    };
    let drag = ModalDrag::project(&lumped, &modal.modes[0].shape, &params);
    assert!(rel(drag.a, 25.0108) < 1e-5, "{}", drag.a);
    assert!(rel(drag.b, 190.2907) < 1e-5, "{}", drag.b);
    assert!(rel(drag.c, 362.7748) < 1e-5, "{}", drag.c);
    assert!((drag.mean_n() - 400.0).abs() < 1.5, "{}", drag.mean_n());
    let rc = drag.critical_force_n();
    // r_c = Ĉ − B̂²/(4Â) ≈ 0.82 N is a difference of two 362 N terms: compare absolutely.
    assert!(
        (rc - (362.7748 - 190.2907f64.powi(2) / (4.0 * 25.0108))).abs() < 0.01,
        "{rc}"
    );
    // The density integrates to the CDF: trapezoid on a fine grid away from the r_c singularity.
    let (lo, hi) = (rc + 50.0, rc + 400.0);
    let n = 200_000;
    let h = (hi - lo) / n as f64;
    let mut s = 0.5 * (drag.pdf(lo) + drag.pdf(hi));
    for i in 1..n {
        s += drag.pdf(lo + i as f64 * h);
    }
    assert!(((s * h) - (drag.cdf(hi) - drag.cdf(lo))).abs() < 1e-7);
    let (lo8, hi8) = drag.support(8.0);
    assert!((lo8 - rc).abs() < 1e-12);
    let (centres, dens, mass) = drag.cell_densities(lo8, hi8, 400);
    let width = centres[1] - centres[0];
    assert!((dens.iter().sum::<f64>() * width - mass).abs() < 1e-12);
    assert!(mass > 0.999_999);
}

/// `integrate_many` meets each integral's tolerance on closed forms, on finite breakpoints and
/// the mapped tail: ∫₀^∞ e^{−x} = 1, ∫₀^∞ x³ e^{−x} = 6, ∫₀^∞ dx/(1 + x²) = π/2 and a resonance
/// ∫₀^∞ dx/((1 − x²)² + (0.02x)²) = π/(2·0.02) (as a ζ = 1 % mode's), and with one evaluation
/// per node serves them with fewer evaluations than four separate integrations.
#[test]
fn integrate_many_meets_every_integrals_tolerance() {
    use stochtower::model::quadrature::{integrate, integrate_many, QuadratureConfig, Upper};
    let config = QuadratureConfig {
        relative_tolerance: 1e-9,
        ..QuadratureConfig::default()
    };
    let points = [0.0, 0.97, 0.99, 1.0, 1.01, 1.03, 2.0];
    let fs = |x: f64| {
        [
            (-x).exp(),
            x.powi(3) * (-x).exp(),
            1.0 / (1.0 + x * x),
            1.0 / ((1.0 - x * x).powi(2) + (0.02 * x).powi(2)),
        ]
    };
    let exact = [
        1.0,
        6.0,
        std::f64::consts::FRAC_PI_2,
        std::f64::consts::PI / 0.04,
    ];
    let many = integrate_many(fs, &points, Upper::Infinity, config).unwrap();
    let mut separate = 0;
    for i in 0..4 {
        let rel = (many[i].value / exact[i] - 1.0).abs();
        assert!(
            rel < 1e-8,
            "integral {i}: {} against {}",
            many[i].value,
            exact[i]
        );
        assert!(many[i].error_estimate <= 1e-9 * many[i].value.abs());
        let one = integrate(|x| fs(x)[i], &points, Upper::Infinity, config).unwrap();
        assert!((one.value / exact[i] - 1.0).abs() < 1e-8);
        separate += one.evaluations;
    }
    assert!(
        many[0].evaluations < separate,
        "{} against {separate}",
        many[0].evaluations
    );
}

/// The AR(1) fitted to a mode's response and its force's spectrum at the resonance recovers an
/// AR(1) force it is given the two of (its variance free, so both are met by one φ): the RNA
/// mode of the NREL 5-MW tower in the top's coordinate (0.32 Hz, 6 % damping with the rotor's)
/// at Δt 0.05 s, forced by AR(1)s of φ 0.99 and 0.998. Capped below the root, φ is the cap, the
/// response still held (exact Lyapunov against the target to 1e-12) and the spectrum at the mode
/// above the target (a slower force puts less there: the cap's is more).
#[test]
fn the_resonant_ar1_fit_recovers_the_force_it_was_given() {
    use stochtower::model::ar1::{fit_to_response_and_resonance, response_variance_ratio};
    let osc = Oscillator {
        mass_kg: 4.4e5,
        stiffness_n_per_m: 4.4e5 * (2.0 * std::f64::consts::PI * 0.32f64).powi(2),
        damping_kg_per_s: 2.0 * 0.06 * 4.4e5 * 2.0 * std::f64::consts::PI * 0.32,
    };
    let dt = 0.05;
    let wn = osc.natural_frequency_rad_per_s();
    for (phi, std) in [(0.99, 8.0e4), (0.998, 5.0e4)] {
        let given = Ar1 {
            phi,
            noise_std: std * (1.0f64 - phi * phi).sqrt(),
            time_step_s: dt,
        };
        let response = given.variance() * response_variance_ratio(&osc, dt, phi).unwrap();
        let fit =
            fit_to_response_and_resonance(&osc, dt, response, given.psd_per_rad_per_s(wn), 0.9999)
                .unwrap();
        assert!(fit.exact);
        assert!((fit.process.phi - phi).abs() < 1e-9, "{fit:?}");
        assert!(
            (fit.process.variance().sqrt() / std - 1.0).abs() < 1e-7,
            "{fit:?}"
        );
        // Capped: φ the cap, the response held, more at the resonance than asked.
        let cap = phi - 0.004;
        let capped =
            fit_to_response_and_resonance(&osc, dt, response, given.psd_per_rad_per_s(wn), cap)
                .unwrap();
        assert!(!capped.exact);
        assert!((capped.process.phi - cap).abs() < 1e-12, "{capped:?}");
        let held = capped.process.variance()
            * response_variance_ratio(&osc, dt, capped.process.phi).unwrap();
        assert!((held / response - 1.0).abs() < 1e-12);
        assert!(capped.achieved_psd_at_mode > 1.05 * capped.target_psd_at_mode);
    }
    // A cap of 1 (no cap) is refused: φ = 1 is no stationary force.
    assert!(fit_to_response_and_resonance(&osc, dt, 1e-3, 1e-3, 1.0).is_err());
}
