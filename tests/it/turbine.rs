//! Rotor II's engine pieces: the linearised, controlled turbine and the wind its rotor sees.

use stochtower::model::spectra::kaimal_length_scale_m;
use stochtower::rotor::turbulence::{
    coherence_decay_per_m, disk_coherence, disk_distance_density, RotorWind,
};
use stochtower::rotor::{nrel5mw, LinearTurbine};

/// ∫₀² p(x) e^{−βx} dx by composite Simpson on 200 000 steps (the closed-form density).
fn closed_form_disk_average(beta: f64) -> f64 {
    let n = 200_000;
    let h = 2.0 / n as f64;
    let f = |x: f64| disk_distance_density(x) * (-beta * x).exp();
    let mut s = f(0.0) + f(2.0);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The disk average of the coherence (k = 0) against the Laplace transform of the closed-form
/// distance density of two points on a disk, from fully coherent to far past the tower's
/// frequency; the density integrates to 1 and the blade harmonics vanish in a coherent wind.
#[test]
fn the_disk_averaged_coherence_is_the_distance_densitys_laplace_transform() {
    for beta in [0.0, 0.05, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0] {
        let ours = disk_coherence(0, beta, 1.0);
        let closed = closed_form_disk_average(beta);
        assert!(
            (ours - closed).abs() <= 3e-5 * closed,
            "beta {beta}: {ours} against {closed}"
        );
    }
    // The radius scales the decay: b on a disk of 63 m is b·63 on the unit disk.
    assert_eq!(disk_coherence(0, 0.01, 63.0), disk_coherence(0, 0.63, 1.0));
    for k in [3, 6, 9] {
        let c = disk_coherence(k, 0.0, 1.0);
        assert!(c.abs() < 1e-5, "k {k}: {c}");
    }
}

/// The blade harmonics' coefficients E[e^{−βd} cos kΔψ] against a Monte Carlo of point pairs
/// drawn on the unit disk (2 million pairs, seed fixed), within 4 standard errors.
#[test]
fn the_blade_harmonics_match_a_monte_carlo_of_point_pairs() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let n = 2_000_000;
    let pairs: Vec<(f64, f64)> = (0..n)
        .map(|_| {
            let mut point = || {
                let (u, v): (f64, f64) = (rng.random(), rng.random());
                let (r, psi) = (u.sqrt(), 2.0 * std::f64::consts::PI * v);
                (r * psi.cos(), r * psi.sin(), psi)
            };
            let (a, b) = (point(), point());
            ((a.0 - b.0).hypot(a.1 - b.1), a.2 - b.2)
        })
        .collect();
    for (k, beta) in [(3, 0.5), (3, 2.0), (6, 2.0), (3, 8.0)] {
        let samples: Vec<f64> = pairs
            .iter()
            .map(|(d, dpsi)| (-beta * d).exp() * (k as f64 * dpsi).cos())
            .collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = (var / n as f64).sqrt();
        let ours = disk_coherence(k, beta, 1.0);
        println!("k {k} beta {beta}: {ours:.6e} MC {mean:.6e} ± {se:.1e}");
        assert!(
            (ours - mean).abs() <= 4.0 * se + 1e-5,
            "k {k}, beta {beta}: {ours} against {mean} ± {se}"
        );
        assert!(
            ours.abs() > 10.0 * se,
            "k {k}, beta {beta}: too small to test"
        );
    }
}

/// Rotating the rotor moves the turbulence's energy in frequency, never adds or removes it: the
/// effective wind's variance (all blade harmonics) is the same at any rotor speed, and equals
/// ∫ C_0 S + 2 Σ_m ∫ C_{3m} S taken directly (the modes ±k each shift by ∓k f_Ω).
#[test]
fn rotational_sampling_moves_the_variance_in_frequency_without_changing_it() {
    use stochtower::model::quadrature::{integrate, QuadratureConfig, Upper};
    use stochtower::model::spectra::Kaimal;
    let (v, sigma) = (8.0, 1.652);
    let kaimal = Kaimal {
        mean_speed_m_per_s: v,
        sigma_v_m_per_s: sigma,
        length_scale_m: kaimal_length_scale_m(90.0),
    };
    let lc = kaimal_length_scale_m(90.0);
    let config = QuadratureConfig {
        relative_tolerance: 1e-9,
        absolute_tolerance: 1e-12,
        max_intervals: 20_000,
    };
    let harmonics = 4;
    let variance_at = |rpm: f64| {
        let wind = RotorWind {
            radius_m: 63.0,
            blades: 3,
            rotor_speed_rad_per_s: rpm * std::f64::consts::PI / 30.0,
            mean_wind_m_per_s: v,
            coherence_length_m: lc,
            harmonics,
        };
        let f_rot = rpm / 60.0;
        let mut breaks: Vec<f64> = (0..=harmonics).map(|m| 3.0 * m as f64 * f_rot).collect();
        breaks.extend([1e-4, 1e-3, 1e-2, 0.1]);
        breaks.sort_by(f64::total_cmp);
        breaks.dedup();
        integrate(
            |f| wind.spectrum_per_hz(|g| kaimal.psd_per_hz(g), f),
            &breaks,
            Upper::Infinity,
            config,
        )
        .unwrap()
        .value
    };
    let direct: f64 = (0..=harmonics)
        .map(|m| {
            let c = |f: f64| {
                disk_coherence(3 * m, coherence_decay_per_m(f, v, lc), 63.0) * kaimal.psd_per_hz(f)
            };
            let one = integrate(c, &[0.0, 1e-4, 1e-3, 1e-2, 0.1], Upper::Infinity, config)
                .unwrap()
                .value;
            if m == 0 {
                one
            } else {
                2.0 * one
            }
        })
        .sum();
    let (slow, fast) = (variance_at(9.2), variance_at(18.4));
    println!(
        "direct {direct} slow {slow} fast {fast} point {}",
        sigma * sigma
    );
    assert!(
        (slow - direct).abs() <= 1e-6 * direct,
        "{slow} against {direct}"
    );
    assert!(
        (fast - direct).abs() <= 1e-6 * direct,
        "{fast} against {direct}"
    );
    // The disk keeps less than the point's variance.
    assert!(direct < sigma * sigma);
}

/// Averaged over the NREL 5-MW's disk the wind keeps a small fraction of the hub-point
/// spectrum at the tower's 0.34 Hz: 0.0005 at 4 m/s, 0.0019 at 8, 0.0166 at 25 and 0.023 at 30
/// (the coherence decays with f d / V), against the two-term asymptote of the Laplace transform,
/// 2/β² (1 − 4/(πβ)) with β = bR (from p(x) = 2x − 4x²/π + O(x⁴)), where β is large.
#[test]
fn the_disk_keeps_a_small_fraction_of_the_wind_at_the_towers_frequency() {
    let lc = kaimal_length_scale_m(90.0);
    let mut last = 0.0;
    for (v, printed) in [
        (4.0, 0.00047),
        (8.0, 0.00186),
        (12.0, 0.00410),
        (16.0, 0.00713),
        (20.0, 0.01091),
        (25.0, 0.01658),
        (30.0, 0.02320),
    ] {
        let b = coherence_decay_per_m(0.34, v, lc);
        let c = disk_coherence(0, b, 63.0);
        assert!((c - printed).abs() <= 5e-6, "V {v}: {c}");
        assert!(c > last, "V {v}");
        last = c;
        let beta = b * 63.0;
        if beta > 20.0 {
            let asymptote = 2.0 / (beta * beta) * (1.0 - 4.0 / (std::f64::consts::PI * beta));
            assert!(
                (c - asymptote).abs() <= 2e-4 * c,
                "V {v}: {c} against {asymptote}"
            );
        }
    }
}

/// The thrust's transfer from the rotor-effective wind: the steady state's slope dT/dV (by
/// central differences of the controlled steady states, the speed and pitch re-solved) at
/// low frequency, the frozen rotor's ∂T/∂V far above the loops; negative above rated.
#[test]
fn the_thrust_transfer_runs_from_the_steady_slope_to_the_frozen_rotor() {
    let turbine = nrel5mw::turbine();
    for v in [5.0, 7.0, 9.0, 14.0, 18.0, 24.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let h = 0.02;
        let thrust = |w: f64| turbine.steady_state(w, 0.0).unwrap().loads.thrust_n;
        let slope = (thrust(v + h) - thrust(v - h)) / (2.0 * h);
        let low = lin.thrust_per_wind(1e-6);
        let high = lin.thrust_per_wind(500.0);
        let tv = lin.frozen_damping_n_s_per_m();
        assert!(
            (low.re - slope).abs() <= 5e-3 * slope.abs(),
            "V {v}: {low} against {slope}"
        );
        assert!(
            (high.re - tv).abs() <= 2e-3 * tv,
            "V {v}: {high} against {tv}"
        );
        assert_eq!(v > 11.4, slope < 0.0, "V {v}");
    }
}

/// Below rated no pitch acts and the speed loop (rotor inertia against the torque law's slope)
/// is far slower than the tower: the aerodynamic damping at the tower's frequency is ∂T/∂V of
/// the frozen rotor to within 0.5 % (measured 0.05–0.2 %). Above rated the pitch loop's
/// integral, lagging the speed the tower's motion drives, adds to it, less the more the wind
/// (measured +14.7 % at 14 m/s, +10.2 % at 18, +4.3 % at 24). The thesis tower's first mode
/// (M̃ = 405 575 kg, 0.3361 Hz) gets a damping ratio of several per cent from the rotor.
#[test]
fn below_rated_the_aerodynamic_damping_is_the_frozen_rotors() {
    let turbine = nrel5mw::turbine();
    let omega_n = 2.0 * std::f64::consts::PI * 0.3361;
    let modal_mass = 405_574.9;
    // At 11 m/s (region 2½) the torque law is steep and the speed loop faster: 1 % there.
    let speeds = [
        (4.0, 5e-3),
        (5.0, 5e-3),
        (6.0, 5e-3),
        (7.0, 5e-3),
        (8.0, 5e-3),
    ];
    for (v, tol) in speeds
        .into_iter()
        .chain([(9.0, 5e-3), (10.0, 5e-3), (11.0, 1.5e-2)])
    {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        assert!(lin.pitch_gains.is_none(), "V {v}");
        let (c, tv) = (
            lin.aerodynamic_damping_n_s_per_m(omega_n),
            lin.frozen_damping_n_s_per_m(),
        );
        assert!((c - tv).abs() <= tol * tv, "V {v}: {c} against {tv}");
        let zeta = c / (2.0 * modal_mass * omega_n);
        assert!((0.01..0.1).contains(&zeta), "V {v}: {zeta}");
    }
    let mut last = f64::INFINITY;
    for v in [14.0, 18.0, 24.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let (c, tv) = (
            lin.aerodynamic_damping_n_s_per_m(omega_n),
            lin.frozen_damping_n_s_per_m(),
        );
        assert!(lin.pitch_gains.is_some(), "V {v}");
        let more = c / tv - 1.0;
        assert!(more > 0.02 && more < last, "V {v}: {c} against {tv}");
        last = more;
    }
}

/// The thesis tower's first mode (table 6: M̃, K̃, C̃; shape 1 at the top).
fn thesis_mode_1() -> stochtower::rotor::response::TowerMode {
    stochtower::rotor::response::TowerMode {
        modal_mass_kg: 405_574.9,
        modal_stiffness_n_per_m: 1_809_033.4,
        modal_damping_kg_per_s: 17_131.2,
        participation: 1.0,
        output: 1.0,
        steady_modal_force_n: 0.0,
    }
}

/// The hub's transfer from the effective wind has its two limits: quasi-static, φ² T_u(0)/K̃
/// (the controlled steady slope over the stiffness), and at resonance φ² T_u / (iω_n (C̃ +
/// φ² T_u)) — the rotor damps what it drives.
#[test]
fn the_hubs_transfer_is_quasi_static_below_and_damped_by_the_rotor_at_resonance() {
    use stochtower::rotor::response::hub_transfer_squared;
    let turbine = nrel5mw::turbine();
    let mode = thesis_mode_1();
    let wn = mode.natural_frequency_rad_per_s();
    for v in [6.0, 9.0, 16.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let low = hub_transfer_squared(&lin, &mode, 1e-7);
        let t0 = lin.thrust_per_wind(1e-7).re;
        let quasi = (t0 / mode.modal_stiffness_n_per_m).powi(2);
        assert!(
            (low - quasi).abs() <= 1e-6 * quasi,
            "V {v}: {low} against {quasi}"
        );
        let t = lin.thrust_per_wind(wn);
        let at = hub_transfer_squared(&lin, &mode, wn);
        let resonance = (t
            / (realfft::num_complex::Complex64::new(0.0, wn) * (t + mode.modal_damping_kg_per_s)))
            .norm_sqr();
        assert!(
            (at - resonance).abs() <= 1e-9 * resonance,
            "V {v}: {at} against {resonance}"
        );
    }
}

/// The thesis tower's first mode at the 15 class-B load cases: the thesis model (table-7
/// thrust, hub-point Kaimal, 1 % damping) against the linearised turbine (disk-averaged wind
/// with 3P harmonics, aerodynamic damping, the controller), the numbers printed for the notes.
#[test]
fn the_rotor_on_the_thesis_tower_against_the_thesis_model() {
    use stochtower::model::analytic::{response_moments, ForceSpectrum, ModalLoad};
    use stochtower::model::oscillator::Oscillator;
    use stochtower::model::presets::thesis_thrust_model;
    use stochtower::model::quadrature::QuadratureConfig;
    use stochtower::model::spectra::{Kaimal, TurbulenceClass};
    use stochtower::rotor::response::hub_response;
    let turbine = nrel5mw::turbine();
    let mode = thesis_mode_1();
    let lc = kaimal_length_scale_m(90.55);
    for k in 1..=15 {
        let v = 2.0 * k as f64;
        let sigma_v = TurbulenceClass::B.sigma_v_m_per_s(v);
        let kaimal = Kaimal {
            mean_speed_m_per_s: v,
            sigma_v_m_per_s: sigma_v,
            length_scale_m: lc,
        };
        let regime = thesis_thrust_model().regime(v);
        let thesis = response_moments(
            &ModalLoad {
                oscillator: Oscillator {
                    mass_kg: mode.modal_mass_kg,
                    stiffness_n_per_m: mode.modal_stiffness_n_per_m,
                    damping_kg_per_s: mode.modal_damping_kg_per_s,
                },
                participation: 1.0,
                mean_force_n: regime.mean_n(v),
                spectrum: ForceSpectrum::Kaimal {
                    spectrum: kaimal,
                    gain: regime.gain_n_per_m_per_s(v),
                },
            },
            QuadratureConfig::default(),
        )
        .unwrap();
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let wind = RotorWind {
            radius_m: turbine.rotor.tip_radius_m,
            blades: turbine.rotor.blades,
            rotor_speed_rad_per_s: lin.steady.rotor_speed_rad_per_s,
            mean_wind_m_per_s: v,
            coherence_length_m: lc,
            harmonics: 4,
        };
        let rotor = hub_response(
            &lin,
            &wind,
            |f| kaimal.psd_per_hz(f),
            &mode,
            QuadratureConfig::default(),
        )
        .unwrap();
        let no_3p = hub_response(
            &lin,
            &RotorWind {
                harmonics: 0,
                ..wind
            },
            |f| kaimal.psd_per_hz(f),
            &mode,
            QuadratureConfig::default(),
        )
        .unwrap();
        println!(
            "LC{k:2} V {v:4.1}: thesis mean {:.4} std {:.4} | rotor mean {:.4} std {:.4} (no 3P {:.4}) zeta_aero {:.4} frozen {:.4} rpm {:.2}",
            thesis.mean_m,
            thesis.std_m,
            rotor.mean_m,
            rotor.std_m,
            no_3p.std_m,
            rotor.aerodynamic_damping_ratio,
            rotor.frozen_aerodynamic_damping_ratio,
            lin.steady.rotor_speed_rad_per_s * 30.0 / std::f64::consts::PI
        );
        // From 6 m/s the rotor's σ is below the thesis' (0.3–0.6 of it above rated); at 2 and
        // 4 m/s the idling rotor and 3P (0.36 Hz at 7.15 rpm, on the tower's 0.336 Hz) put it
        // above: at 4 m/s the blade harmonics nearly double it.
        if k >= 3 {
            assert!(rotor.std_m < thesis.std_m, "LC{k}");
        }
        if k == 2 {
            assert!(rotor.std_m > 1.5 * no_3p.std_m, "LC{k}");
        }
        assert!(rotor.std_m >= no_3p.std_m, "LC{k}");
    }
}

/// `analytic` on the NREL 5-MW tower runs the rotor by default: its σ is the engine's for the
/// mode the route solved (the RNA mode's modal mass, stiffness, damping, its hub and top
/// participations and the overhung weight, read back from the document), below the thesis
/// model's at 20 m/s, with the operating point and the damping ratios in the settings;
/// `"aerodynamics": "thesis"` names the thesis' model, and `"rotor"` given is the default.
#[test]
fn analytic_with_the_rotor_is_the_engines_answer_for_the_routes_mode() {
    use serde_json::json;
    use stochtower::model::quadrature::QuadratureConfig;
    use stochtower::model::spectra::{Kaimal, TurbulenceClass};
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    use stochtower::rotor::response::{hub_response, TowerMode};
    let base = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                      "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B"}}});
    let mut named = base.clone();
    named["aerodynamics"] = json!("thesis");
    let mut given = base.clone();
    given["aerodynamics"] = json!("rotor");
    let thesis = run_to_completion("analytic", &named, &Silent).unwrap();
    let rotor = run_to_completion("analytic", &base, &Silent).unwrap();
    let explicit = run_to_completion("analytic", &given, &Silent).unwrap();
    assert_eq!(rotor["displacement"], explicit["displacement"]);
    assert_eq!(thesis["settings"]["aerodynamics"], "thesis");
    assert!(thesis["settings"].get("rotor").is_none());
    assert_eq!(rotor["settings"]["aerodynamics"], "rotor");
    let s = &rotor["settings"]["rotor"];
    assert!(
        (s["rotor_speed_rpm"].as_f64().unwrap() - 12.1).abs() < 0.01,
        "{s}"
    );
    assert_eq!(s["region"], "3");
    let osc = &rotor["oscillator"];
    let g = |v: &serde_json::Value| v.as_f64().unwrap();
    let st = &s["structure"];
    let top = g(&osc["participation"]);
    assert!((top - 1.0).abs() < 1e-12);
    let mode = TowerMode {
        modal_mass_kg: g(&osc["mass_kg"]),
        modal_stiffness_n_per_m: g(&osc["stiffness_n_per_m"]),
        modal_damping_kg_per_s: g(&osc["damping_kg_per_s"]),
        participation: g(&st["thrust_participation"]) * top,
        output: top,
        steady_modal_force_n: g(&st["overhung_weight_mean_m"]) * g(&osc["stiffness_n_per_m"]) / top,
    };
    // The RNA mode beside the point mass's: lower (the body and P-Δ).
    let f = g(&st["frequency_hz"]);
    assert!((g(&osc["natural_frequency_hz"]) - f).abs() < 1e-9 * f);
    assert!(f < g(&st["point_mass_frequency_hz"]) - 0.015, "{st}");
    assert!(g(&st["overhung_weight_mean_m"]) < 0.0, "{st}");
    let turbine = nrel5mw::turbine();
    let lin = LinearTurbine::at(turbine, 20.0, 0.0).unwrap();
    let lc = kaimal_length_scale_m(90.55);
    let kaimal = Kaimal {
        mean_speed_m_per_s: 20.0,
        sigma_v_m_per_s: TurbulenceClass::B.sigma_v_m_per_s(20.0),
        length_scale_m: lc,
    };
    let wind = RotorWind {
        radius_m: turbine.rotor.tip_radius_m,
        blades: 3,
        rotor_speed_rad_per_s: lin.steady.rotor_speed_rad_per_s,
        mean_wind_m_per_s: 20.0,
        coherence_length_m: lc,
        harmonics: 4,
    };
    let config = QuadratureConfig {
        relative_tolerance: stochtower::study::analytic::ROTOR_RELATIVE_TOLERANCE,
        ..QuadratureConfig::default()
    };
    // The equivalent linearisation on the steady curve, as the route's default.
    let curve = stochtower::rotor::equivalent::SteadyThrustCurve::of(turbine).unwrap();
    let (lin, _) =
        stochtower::rotor::equivalent::equivalent(&lin, &wind, |f| kaimal.psd_per_hz(f), &curve)
            .unwrap();
    let engine = hub_response(&lin, &wind, |f| kaimal.psd_per_hz(f), &mode, config).unwrap();
    let std = g(&rotor["displacement"]["std_m"]);
    assert!(
        (std - engine.std_m).abs() <= 1e-12 * engine.std_m,
        "{std} against {}",
        engine.std_m
    );
    assert!((g(&rotor["displacement"]["mean_m"]) - engine.mean_m).abs() <= 1e-9);
    assert!(std < 0.5 * g(&thesis["displacement"]["std_m"]));
    assert!((g(&s["aerodynamic_damping_ratio"]) - engine.aerodynamic_damping_ratio).abs() < 1e-15);
    assert_eq!(rotor["force"]["spectrum"], "rotor");
}

/// `aerodynamics: rotor` where it cannot run is refused by pointer, nothing queued: an SDOF,
/// the thesis' `thrust` coefficients, a `white_noise` load, AR(1) forcing, sections, a wind past
/// the rotor's 50 m/s (50 accepted), and the routes it has not reached; an unknown name is
/// refused by the schema.
#[test]
fn the_rotor_is_refused_by_pointer_where_it_cannot_run() {
    use serde_json::json;
    use stochtower::processes::{self, ProcessError};
    let wind = json!({"wind": {"v_ref_m_per_s": 12}});
    let tower = json!({"tower": "nrel5mw-thesis"});
    let cases = [
        (
            "analytic",
            json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": wind, "aerodynamics": "rotor"}),
            "/inputs/aerodynamics",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12, "thrust": {"c_mean": 1e5}}}, "aerodynamics": "rotor"}),
            "/inputs/load/wind/thrust",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": {"white_noise": {"mean_n": 0, "std_n": 1}}, "aerodynamics": "rotor"}),
            "/inputs/load",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12, "forcing": "ar1"}}, "aerodynamics": "rotor"}),
            "/inputs/load/wind/forcing",
        ),
        (
            "pde",
            json!({"structure": {"tower": "nrel5mw-thesis", "modes": [1, 2]}, "load": wind, "sections": {"heights_m": [0]}, "aerodynamics": "rotor"}),
            "/inputs/structure/modes",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 50.01}}, "aerodynamics": "rotor"}),
            "/inputs/load/wind/v_ref_m_per_s",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": wind, "discretisation": {"stiffness": "flexibility-matrix"}, "aerodynamics": "rotor"}),
            "/inputs/discretisation/stiffness",
        ),
        (
            "monte-carlo",
            json!({"structure": tower, "load": wind, "aerodynamics": "rotor", "discretisation": {"integration": "mdof-newmark"}}),
            "/inputs/discretisation/integration",
        ),
        (
            "analytic",
            json!({"structure": tower, "load": wind, "aerodynamics": "blade"}),
            "/inputs/aerodynamics",
        ),
    ];
    for (process, inputs, pointer) in cases {
        match processes::find(process)
            .unwrap()
            .prepare(&inputs, &Default::default())
        {
            Err(ProcessError::InvalidInputs(errors)) => assert!(
                errors.iter().any(|e| e.pointer == pointer),
                "{process} {inputs}: expected {pointer}, got {errors:?}"
            ),
            Err(other) => panic!("{process} {inputs}: expected invalid inputs, got {other:?}"),
            Ok(_) => panic!("{process} {inputs}: accepted"),
        }
    }
    // `thesis` is accepted everywhere it was.
    // At the rotor's wind limit the inputs are accepted (one step past it, refused above).
    let at_limit = json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 50}}, "aerodynamics": "rotor"});
    assert!(processes::find("analytic")
        .unwrap()
        .prepare(&at_limit, &Default::default())
        .is_ok());
    for process in ["analytic", "pde", "monte-carlo"] {
        let inputs = json!({"structure": tower, "load": wind, "aerodynamics": "thesis"});
        assert!(
            processes::find(process)
                .unwrap()
                .prepare(&inputs, &Default::default())
                .is_ok(),
            "{process}"
        );
    }
}

/// The linearisation against the turbine itself in time: the BEM at every step, the rotor's
/// speed integrated (one inertia), the torque law on the low-pass filtered generator speed and
/// DISCON's PI pitch with its gain scheduled at the last pitch command (anti-windup, limits),
/// under a wind of 0.05 m/s amplitude at 0.3 rad/s (between the loops' corners: the inertia,
/// the torque law's slope and the pitch gains all set the answer there). The thrust's
/// amplitude and phase, projected on the forcing over the last two periods, are T_u(0.3i) to
/// 0.5 % of |T_u| below rated (measured 0.04 % at 6 m/s, 0.1 % at 10) and 2 % above (0.9 % at
/// 16 m/s, where the schedule's linearisation in the pitch matters).
#[test]
fn the_linearisation_is_the_turbine_in_time_at_small_amplitude() {
    use stochtower::rotor::bem::{Fidelity, WarmStart};
    use stochtower::rotor::OperatingPoint;
    let turbine = nrel5mw::turbine();
    let (d, c) = (&turbine.drivetrain, &turbine.controller);
    let n = d.gearbox_ratio;
    let j = d.rotor_inertia_kg_m2 + n * n * d.generator_inertia_kg_m2;
    let (w, amp, dt) = (0.3, 0.05, 0.005);
    let period = 2.0 * std::f64::consts::PI / w;
    // Not 8 m/s: its steady state sits on the corner between regions 1½ and 2 of the torque
    // law (871 rpm on the generator), where no linearisation holds both sides.
    for v0 in [6.0, 10.0, 16.0] {
        let lin = LinearTurbine::at(turbine, v0, 0.0).unwrap();
        let s = &lin.steady;
        let (mut omega, mut pitch) = (s.rotor_speed_rad_per_s, s.pitch_rad);
        let mut filtered = n * omega;
        let mut integral = pitch / (c.gain_schedule(pitch) * c.pitch_ki);
        let mut warm = WarmStart::default();
        let alpha = 1.0 - (-c.corner_frequency_rad_per_s * dt).exp();
        let steps = (6.0 * period / dt) as usize;
        let fit_from = steps - (2.0 * period / dt) as usize;
        let (mut sin_sum, mut cos_sum, mut mean, mut count) = (0.0, 0.0, 0.0, 0.0);
        let mut record = Vec::new();
        for k in 0..steps {
            let t = k as f64 * dt;
            let wind = v0 + amp * (w * t).sin();
            let op = OperatingPoint {
                wind_m_per_s: wind,
                rotor_speed_rad_per_s: omega,
                pitch_rad: pitch,
                shear_exponent: 0.0,
            };
            let loads = turbine
                .rotor
                .loads_from(&op, Fidelity::Full, &mut warm)
                .unwrap();
            if k >= fit_from {
                record.push((t, loads.thrust_n));
                mean += loads.thrust_n;
                count += 1.0;
            }
            filtered += alpha * (n * omega - filtered);
            let (gen_torque, _) = c.generator_torque(filtered, pitch);
            omega += dt * (loads.torque_n_m - gen_torque * n / d.gearbox_efficiency) / j;
            let error = filtered - c.pitch_reference_speed_rad_per_s;
            let gk = c.gain_schedule(pitch);
            integral = (integral + error * dt).clamp(
                c.pitch_min_rad / (gk * c.pitch_ki),
                c.pitch_max_rad / (gk * c.pitch_ki),
            );
            pitch = (gk * (c.pitch_kp_s * error + c.pitch_ki * integral))
                .clamp(c.pitch_min_rad, c.pitch_max_rad);
        }
        mean /= count;
        for (t, thrust) in &record {
            sin_sum += (thrust - mean) * (w * t).sin();
            cos_sum += (thrust - mean) * (w * t).cos();
        }
        let (re, im) = (2.0 * sin_sum / count / amp, 2.0 * cos_sum / count / amp);
        let linear = lin.thrust_per_wind(w);
        let gap = ((re - linear.re).powi(2) + (im - linear.im).powi(2)).sqrt() / linear.norm();
        println!(
            "V {v0}: time ({re:.1}, {im:.1}) linear ({:.1}, {:.1}) gap {gap:.4}",
            linear.re, linear.im
        );
        let tol = if lin.pitch_gains.is_some() {
            0.02
        } else {
            0.005
        };
        assert!(gap < tol, "V {v0}: ({re}, {im}) against {linear}");
    }
}

/// The effective wind reads C_k from a table in ln β (40 points a decade, cubic between): at
/// points between the table's, for every harmonic, within 5e-6 of C_0 of the exact transform
/// (measured 2.5e-6; the kernel itself is good to 3e-5).
#[test]
fn the_coherence_table_interpolates_the_exact_transform() {
    use stochtower::rotor::turbulence::disk_coherence_interpolated;
    let mut worst: f64 = 0.0;
    for i in 0..300 {
        let beta = 2e-3 * 10f64.powf(i as f64 * 0.0237);
        let scale = disk_coherence(0, beta, 1.0);
        for k in [0, 3, 6, 9, 12, 24] {
            let (a, b) = (
                disk_coherence_interpolated(k, beta, 1.0),
                disk_coherence(k, beta, 1.0),
            );
            worst = worst.max((a - b).abs() / scale);
        }
    }
    println!("worst {worst:e}");
    assert!(worst < 5e-6, "{worst}");
}

/// The torque law's slope on the rotor shaft, N² dQ_g/dω_g / η, is the law's own in each region:
/// at 8 m/s (region 1½, on its corner with region 2: the slope of the side the steady state is
/// on) the line's, at 9.5 m/s region 2's 2Kω_g, at 16 m/s constant power's −P/ω_g².
#[test]
fn the_torque_laws_slope_is_its_regions() {
    use stochtower::rotor::Region;
    let turbine = nrel5mw::turbine();
    let (c, d) = (&turbine.controller, &turbine.drivetrain);
    let n2 = d.gearbox_ratio.powi(2) / d.gearbox_efficiency;
    for (v, region) in [
        (8.0, Region::OneAndHalf),
        (9.5, Region::Two),
        (16.0, Region::Three),
    ] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        let wg = lin.steady.generator_speed_rad_per_s;
        assert_eq!(lin.steady.region, region, "V {v}");
        let expected = n2
            * match region {
                Region::OneAndHalf => {
                    c.region2_gain * c.region2_start_rad_per_s.powi(2)
                        / (c.region2_start_rad_per_s - c.cut_in_speed_rad_per_s)
                }
                Region::Two => 2.0 * c.region2_gain * wg,
                _ => -c.rated_power_w / (wg * wg),
            };
        let got = lin.torque_law_slope_n_m_s_per_rad;
        assert!(
            (got - expected).abs() <= 1e-5 * expected.abs(),
            "V {v}: {got} against {expected}"
        );
    }
}

/// `options.rotational_sampling: false` keeps the disk average alone (no blade harmonics in
/// the settings); at 4 m/s, where 3P (0.357 Hz) sits 13 % above the tower's 0.316 Hz, σ falls
/// by a fifth. Without the rotor the switch is refused by pointer.
#[test]
fn rotational_sampling_is_a_switch_of_the_rotor() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{self, run_to_completion, ProcessError};
    let inputs = |sampling: bool| {
        json!({"structure": {"tower": "nrel5mw-thesis"}, "aerodynamics": "rotor",
               "load": {"wind": {"v_ref_m_per_s": 4}}, "options": {"rotational_sampling": sampling}})
    };
    let on = run_to_completion("analytic", &inputs(true), &Silent).unwrap();
    let off = run_to_completion("analytic", &inputs(false), &Silent).unwrap();
    assert_eq!(on["settings"]["rotor"]["blade_harmonics"], 4);
    assert_eq!(off["settings"]["rotor"]["blade_harmonics"], 0);
    let std = |r: &serde_json::Value| r["displacement"]["std_m"].as_f64().unwrap();
    assert!(
        std(&off) < 0.8 * std(&on),
        "{} against {}",
        std(&off),
        std(&on)
    );
    let thesis = json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": 4}},
                        "aerodynamics": "thesis", "options": {"rotational_sampling": false}});
    match processes::find("analytic")
        .unwrap()
        .prepare(&thesis, &Default::default())
    {
        Err(ProcessError::InvalidInputs(errors)) => {
            assert!(errors
                .iter()
                .any(|e| e.pointer == "/inputs/options/rotational_sampling"))
        }
        Err(other) => panic!("expected invalid inputs, got {other:?}"),
        Ok(_) => panic!("accepted"),
    }
}

/// The default `analytic` on the NREL 5-MW tower in a steady wind (σ_v 0.01 m/s: the
/// equivalent linearisation's mean thrust is then the steady state's): its mean top displacement
/// is the steady one (the mean thrust along the shaft at the hub, the overhung weight, P-Δ), against OpenFAST's
/// flexible steady states (`TTDspFA`, tests/data/nrel5mw_operating_points.json) within 7 % from
/// 4 to 20 m/s (−12 % at 24: ours falls faster above rated, with the thrust within 1 %; flexible
/// blades and the rotor's aerodynamic tilt moment are what OpenFAST has beside). The overhung
/// weight (−16 mm) is what brings 2–4 m/s in: without it 4 m/s would be 32 % high.
#[test]
fn the_default_mean_top_displacement_is_openfasts_steady_one() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let data: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("tests/data/nrel5mw_operating_points.json").unwrap(),
    )
    .unwrap();
    let flexible = &data["openfast_steady_state"]["flexible"];
    let cols: Vec<&str> = flexible["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    let ttd = cols.iter().position(|c| *c == "TTDspFA").unwrap();
    for v in [4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0, 20.0] {
        let row = flexible["rows"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r[0].as_f64() == Some(v))
            .unwrap();
        let want = row[ttd].as_f64().unwrap();
        let doc = run_to_completion(
            "analytic",
            &json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": v, "sigma_v_m_per_s": 0.01}}}),
            &Silent,
        )
        .unwrap();
        let mean = doc["displacement"]["mean_m"].as_f64().unwrap();
        let weight = doc["settings"]["rotor"]["structure"]["overhung_weight_mean_m"]
            .as_f64()
            .unwrap();
        assert!((weight + 0.0162).abs() < 5e-4, "{weight}");
        let rel = mean / want - 1.0;
        assert!(rel.abs() < 0.07, "V {v}: {mean} against OpenFAST's {want}");
        if v == 4.0 {
            assert!((mean - weight) / want - 1.0 > 0.25);
        }
    }
}

/// Where the rotor is the default but cannot run (the full tower's Newmark integration, the
/// thesis' flexibility matrix), the thesis' model runs and the warnings say why, naming the
/// field; where the
/// inputs are not the thesis' wind on a structure with a rotor (white noise, the thesis
/// model's own `thrust` coefficients or sampled forcing, an SDOF) the thesis' model runs as
/// before, silently; the other routes keep it.
#[test]
fn the_default_falls_back_to_the_thesis_by_name() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let tower = json!({"tower": "nrel5mw-thesis"});
    let run = |inputs: serde_json::Value| run_to_completion("analytic", &inputs, &Silent).unwrap();
    let mc =
        |inputs: serde_json::Value| run_to_completion("monte-carlo", &inputs, &Silent).unwrap();
    for (inputs, why, route) in [
        (
            json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12}}, "discretisation": {"duration_s": 120, "transient_s": 10, "integration": "mdof-newmark"}}),
            "Newmark",
            "monte-carlo",
        ),
        (
            json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12}}, "discretisation": {"stiffness": "flexibility-matrix"}}),
            "/inputs/discretisation/stiffness",
            "analytic",
        ),
    ] {
        let run = |i: serde_json::Value| if route == "analytic" { run(i) } else { mc(i) };
        let doc = run(inputs.clone());
        assert_eq!(doc["settings"]["aerodynamics"], "thesis", "{inputs}");
        let warnings = doc["warnings"].to_string();
        assert!(
            warnings.contains("the default aerodynamics is the rotor") && warnings.contains(why),
            "{warnings}"
        );
        let mut named = inputs.clone();
        named["aerodynamics"] = json!("thesis");
        let thesis = run(named);
        assert_eq!(doc["displacement"], thesis["displacement"]);
    }
    for inputs in [
        json!({"structure": tower, "load": {"white_noise": {"mean_n": 1e5, "std_n": 1e4}}}),
        json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12, "thrust": {"c_mean": 1e5}}}}),
        json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12, "forcing": "ar1"}}}),
        json!({"structure": {"sdof": {"mass_kg": 4e5, "stiffness_n_per_m": 1.8e6, "damping_ratio": 0.01}},
               "load": {"wind": {"v_ref_m_per_s": 12}}}),
    ] {
        let doc = run(inputs.clone());
        assert_eq!(doc["settings"]["aerodynamics"], "thesis", "{inputs}");
        assert!(
            !doc["warnings"].to_string().contains("aerodynamics"),
            "{inputs}"
        );
    }
    let pde = stochtower::processes::find("pde").unwrap();
    assert!(pde
        .prepare(
            &json!({"structure": tower, "load": {"wind": {"v_ref_m_per_s": 12}}}),
            &Default::default()
        )
        .is_ok());
}

/// `lifetime` runs the rotor by default on the analytic method: each case is `analytic`'s with
/// the same sections (the base's σ at 12 m/s to 1e-5: its integrals run to 1e-6, analytic's to
/// 1e-7), the 20-year life at the base is decades
/// where the thesis' model gives under one year (0.83); the PDE method runs it too,
/// each case as `pde` does, as on `pde`.
#[test]
fn lifetime_runs_the_rotor_by_default() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let base = json!({"structure": {"tower": "nrel5mw-thesis"}, "sections": {"heights_m": [0.0]},
                      "fatigue": {"sn_curve": "dnv-d"}});
    let rotor = run_to_completion("lifetime", &base, &Silent).unwrap();
    assert_eq!(rotor["settings"]["aerodynamics"], "rotor");
    let mut named = base.clone();
    named["aerodynamics"] = json!("thesis");
    let thesis = run_to_completion("lifetime", &named, &Silent).unwrap();
    assert_eq!(thesis["settings"]["aerodynamics"], "thesis");
    let life = |d: &serde_json::Value| {
        d["sections"][0]["fatigue_life_years"]["dirlik"]
            .as_f64()
            .unwrap()
    };
    println!(
        "base life (Dirlik): rotor {:.1} y, thesis {:.2} y",
        life(&rotor),
        life(&thesis)
    );
    assert!(life(&thesis) < 1.0);
    assert!(life(&rotor) > 20.0);
    let case = rotor["load_cases"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["v_ref_m_per_s"] == 12.0)
        .unwrap();
    let one = run_to_completion(
        "analytic",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "load": {"wind": {"v_ref_m_per_s": 12}},
                "sections": {"heights_m": [0.0]}, "fatigue": {"sn_curve": "dnv-d"}}),
        &Silent,
    )
    .unwrap();
    let a = one["sections"][0]["stress"]["std_mpa"].as_f64().unwrap();
    let b = case["sections"][0]["std_mpa"].as_f64().unwrap();
    assert!((a - b).abs() <= 1e-5 * a, "{a} against {b}");
    // The PDE's lifetime runs the rotor, each case as `pde` does (its sections the same to
    // 1e-9), by default as on `pde`; `thesis` by name runs the thesis' model.
    let grid = json!({"x": {"cells": 41}, "v": {"cells": 41}});
    let mut pde = base.clone();
    pde["method"] = json!("pde");
    pde["aerodynamics"] = json!("rotor");
    pde["load_cases"] = json!([{"v_ref_m_per_s": 18, "sigma_v_m_per_s": 2.2}]);
    pde["discretisation"] = json!({"grid": grid});
    let life_pde = run_to_completion("lifetime", &pde, &Silent).unwrap();
    assert_eq!(life_pde["settings"]["aerodynamics"], "rotor");
    let one_pde = run_to_completion(
        "pde",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "aerodynamics": "rotor",
                "load": {"wind": {"v_ref_m_per_s": 18, "sigma_v_m_per_s": 2.2}},
                "discretisation": {"grid": grid},
                "sections": {"heights_m": [0.0]}, "fatigue": {"sn_curve": "dnv-d"}}),
        &Silent,
    )
    .unwrap();
    let a = one_pde["sections"][0]["stress"]["std_mpa"]
        .as_f64()
        .unwrap();
    let b = life_pde["load_cases"][0]["sections"][0]["std_mpa"]
        .as_f64()
        .unwrap();
    assert!((a - b).abs() <= 1e-9 * a, "{a} against {b}");
    pde.as_object_mut().unwrap().remove("aerodynamics");
    let d = run_to_completion("lifetime", &pde, &Silent).unwrap();
    assert_eq!(d["settings"]["aerodynamics"], "rotor");
    let c = |d: &serde_json::Value| {
        d["load_cases"][0]["sections"][0]["std_mpa"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(c(&d), c(&life_pde));
    pde["aerodynamics"] = json!("thesis");
    let d = run_to_completion("lifetime", &pde, &Silent).unwrap();
    assert_eq!(d["settings"]["aerodynamics"], "thesis");
    assert!(!d["warnings"].to_string().contains("aerodynamics"));
}

/// `pde` with the rotor, its default on the NREL 5-MW tower: the RNA mode in the top's
/// coordinate with the rotor's damping, under an AR(1) fitted to the thrust on a still tower at
/// the mode's frequency and to the mode's analytic σ. Its mean is analytic's (the same steady
/// thrust, weight and mode), its σ analytic's one-mode σ (the fit holds it: the density's within
/// 1e-4 of it, the density's own exact discrete-time reference to 1e-9), its sections analytic's
/// stress per metre of top displacement.
#[test]
fn pde_runs_the_rotor_by_default() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 18}},
        "discretisation": {"grid": {"x": {"cells": 41}, "v": {"cells": 41}}},
        "sections": {"heights_m": [0.0, 60.0]}});
    let pde = run_to_completion("pde", &inputs, &Silent).unwrap();
    let analytic = run_to_completion(
        "analytic",
        &json!({"structure": {"tower": "nrel5mw-thesis", "modes": [1]},
                "load": {"wind": {"v_ref_m_per_s": 18}}, "sections": {"heights_m": [0.0, 60.0]}}),
        &Silent,
    )
    .unwrap();
    let g = |d: &serde_json::Value, p: &str| d.pointer(p).unwrap().as_f64().unwrap();
    // Its sections: the RNA mode's stress per metre of top displacement, analytic's, on the
    // PDE's σ; the mean moment the statics', analytic's (1e-9).
    for k in 0..2 {
        let at = |d: &serde_json::Value, what: &str| g(d, &format!("/sections/{k}/stress/{what}"));
        let (mp, ma) = (at(&pde, "mean_mpa"), at(&analytic, "mean_mpa"));
        assert!(
            (mp - ma).abs() <= 1e-9 * ma.abs(),
            "section {k}: {mp} against {ma}"
        );
        let per_m = |d: &serde_json::Value| at(d, "std_mpa") / g(d, "/displacement/std_m");
        assert!(
            (per_m(&pde) / per_m(&analytic) - 1.0).abs() < 1e-9,
            "section {k}: {} against {}",
            per_m(&pde),
            per_m(&analytic)
        );
    }
    assert!(pde["sections"][0]["fatigue"].is_object());
    assert_eq!(pde["settings"]["aerodynamics"], "rotor");
    assert_eq!(pde["settings"]["force"]["kind"], "ar1");
    assert!((g(&pde, "/displacement/mean_m") - g(&analytic, "/displacement/mean_m")).abs() < 1e-6);
    let (std, exact) = (g(&pde, "/displacement/std_m"), g(&pde, "/analytic/std_m"));
    assert!((std / exact - 1.0).abs() < 0.01, "{std} against {exact}");
    let a = g(&analytic, "/displacement/std_m");
    assert!(
        (exact / a - 1.0).abs() < 1e-9,
        "{exact} against analytic's {a}"
    );
    assert!((std / a - 1.0).abs() < 1e-4, "{std} against analytic's {a}");
    let fit = &pde["settings"]["rotor"]["thrust_fit"];
    assert_eq!(fit["exact"], true);
    assert!((g(fit, "/psd_at_mode_ratio") - 1.0).abs() < 1e-9);
    // The fit's force within 20 % of the still tower's thrust through the mode (its variance
    // is free: 66.6 kN against 71.8 kN at 18 m/s).
    let ratio = g(fit, "/force_std_n") / g(fit, "/still_tower_force_std_n");
    assert!((0.8..1.2).contains(&ratio), "{ratio}");
    let r = &pde["settings"]["rotor"];
    assert!(
        (g(r, "/aerodynamic_damping_ratio")
            - g(&analytic, "/settings/rotor/aerodynamic_damping_ratio"))
        .abs()
            < 1e-12
    );
    assert!((g(&pde, "/settings/structure/frequency_hz") - 0.3160).abs() < 5e-5);
    // `thesis` by name: the thesis' model.
    let mut thesis = inputs.clone();
    thesis["aerodynamics"] = json!("thesis");
    let d = run_to_completion("pde", &thesis, &Silent).unwrap();
    assert_eq!(d["settings"]["aerodynamics"], "thesis");
    assert!(d["settings"]["rotor"].is_null());
}

/// The equivalent linearisation's Gaussian expectations against closed forms, on steady curves
/// made for the purpose around the NREL 5-MW's 12 m/s operating point: a straight curve
/// T = a + b v keeps the slope (K₁ = b), leaves nothing (R = 0) and its mean is the curve's at
/// V; a corner T = c − d|v − V| has K₁ = 0, mean c − dσ√(2/π) and residual variance
/// d²σ²(1 − 2/π); the loops' part is scaled so that T_u(0) = K₁ while ∂T/∂V stays.
#[test]
fn the_equivalent_linearisation_is_the_gaussian_line_through_the_steady_curve() {
    use stochtower::rotor::equivalent::{equivalent, SteadyThrustCurve};
    use stochtower::rotor::turbulence::RotorWind;
    let turbine = stochtower::rotor::nrel5mw::turbine();
    let lin = stochtower::rotor::LinearTurbine::at(turbine, 12.0, 0.0).unwrap();
    let wind = RotorWind {
        radius_m: 63.0,
        blades: 3,
        rotor_speed_rad_per_s: lin.steady.rotor_speed_rad_per_s,
        mean_wind_m_per_s: 12.0,
        coherence_length_m: 340.2,
        harmonics: 4,
    };
    let kaimal = stochtower::model::spectra::Kaimal {
        sigma_v_m_per_s: 2.0,
        mean_speed_m_per_s: 12.0,
        length_scale_m: 340.2,
    };
    let winds: Vec<f64> = (0..=2000).map(|i| i as f64 * 0.025).collect();
    let curve = |f: &dyn Fn(f64) -> f64| SteadyThrustCurve {
        wind_m_per_s: winds.clone(),
        thrust_n: winds.iter().map(|v| f(*v)).collect(),
    };
    let (a, b) = (3.0e5, 2.5e4);
    let straight = curve(&|v| a + b * v);
    let (out, e) = equivalent(&lin, &wind, |f| kaimal.psd_per_hz(f), &straight).unwrap();
    let s = e.slow_wind_std_m_per_s;
    assert!(s > 0.5 && s < 2.0, "σ_s {s}");
    assert!(
        (e.equivalent_slope_n_s_per_m / b - 1.0).abs() < 1e-6,
        "{e:?}"
    );
    assert!(e.residual_thrust_std_n < 1e-3 * b * s, "{e:?}");
    assert!(
        (e.mean_thrust_n / (a + b * 12.0) - 1.0).abs() < 1e-9,
        "{e:?}"
    );
    assert!((out.thrust_per_wind(0.0).re / e.equivalent_slope_n_s_per_m - 1.0).abs() < 1e-9);
    assert_eq!(
        out.thrust_per_wind(1e6).re.round(),
        lin.frozen_damping_n_s_per_m().round()
    );
    let (c, d) = (7.0e5, 6.0e4);
    let corner = curve(&|v| c - d * (v - 12.0).abs());
    let (out, e) = equivalent(&lin, &wind, |f| kaimal.psd_per_hz(f), &corner).unwrap();
    let pi = std::f64::consts::PI;
    assert!(e.equivalent_slope_n_s_per_m.abs() < 1e-3 * d, "{e:?}");
    let mean = c - d * s * (2.0 / pi).sqrt();
    assert!(
        (e.mean_thrust_n / mean - 1.0).abs() < 1e-5,
        "{} vs {mean}",
        e.mean_thrust_n
    );
    let residual = d * s * (1.0 - 2.0 / pi).sqrt();
    assert!(
        (e.residual_thrust_std_n / residual - 1.0).abs() < 1e-4,
        "{} vs {residual}",
        e.residual_thrust_std_n
    );
    // The residual's PSD factor at ω → 0 is ρ = R/σ_s² on top of |K₁|².
    let rho = residual * residual / (s * s);
    assert!((out.thrust_psd_factor(0.0) / rho - 1.0).abs() < 1e-3);
    assert_eq!(out.mean_thrust_n, e.mean_thrust_n);
}

/// A user turbine's steady thrust curve and Monte Carlo table are tabulated once per process,
/// as the built-in's: the same turbine asked twice gets the same tables (one allocation), equal
/// to a fresh tabulation; another turbine (rated power 10 % down) gets its own, whose thrust
/// above rated differs.
#[test]
fn a_user_turbines_tables_are_kept_per_process() {
    use std::sync::Arc;
    use stochtower::rotor::equivalent::SteadyThrustCurve;
    use stochtower::study::turbine::steady_thrust_curve;
    use stochtower::study::turbine_records::rotor_table;
    let mut user = nrel5mw::turbine().clone();
    user.controller.rated_power_w *= 0.95;
    let (a, b) = (
        steady_thrust_curve(&user).unwrap(),
        steady_thrust_curve(&user).unwrap(),
    );
    assert!(Arc::ptr_eq(&a, &b));
    let fresh = SteadyThrustCurve::of(&user).unwrap();
    for v in [5.0, 11.0, 18.0] {
        assert_eq!(a.at(v), fresh.at(v));
    }
    let mut other = user.clone();
    other.controller.rated_power_w *= 0.9;
    let c = steady_thrust_curve(&other).unwrap();
    assert!(!Arc::ptr_eq(&a, &c));
    assert!(
        (c.at(18.0) / a.at(18.0) - 1.0).abs() > 1e-3,
        "{} {}",
        c.at(18.0),
        a.at(18.0)
    );
    let (t1, t2) = (
        rotor_table(&user, 12.0).unwrap(),
        rotor_table(&user, 12.0).unwrap(),
    );
    assert!(Arc::ptr_eq(&t1, &t2));
    assert!(!Arc::ptr_eq(&t1, &rotor_table(&user, 13.0).unwrap()));
}
