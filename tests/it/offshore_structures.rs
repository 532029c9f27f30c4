//! Structures beyond the thesis tower: the general beam against closed forms, an OpenFAST
//! ElastoDyn tower file (the NREL 5-MW onshore tower), and the OC3 monopile.

use std::f64::consts::PI;

use stochtower::model::beam::{Base, Beam, Station};
use stochtower::model::elastodyn::parse_tower;
use stochtower::model::monopile::Monopile;

fn uniform(mu: f64, ei: f64, length: f64, top: f64, base: Base) -> Beam {
    Beam {
        stations: vec![
            Station {
                z_m: 0.0,
                mass_per_length_kg_per_m: mu,
                bending_stiffness_n_m2: ei,
            },
            Station {
                z_m: length,
                mass_per_length_kg_per_m: mu,
                bending_stiffness_n_m2: ei,
            },
        ],
        top_mass_kg: top,
        top_inertia_kg_m2: 0.0,
        base,
        rna: None,
        gravity: None,
    }
}

/// The root β of 1 + cos β cosh β + r β (cos β sinh β − sin β cosh β) = 0 in [a, b] by
/// bisection: a cantilever with a tip mass of r times its own mass (Blevins).
fn tip_mass_root(r: f64, mut a: f64, mut b: f64) -> f64 {
    let f = |x: f64| 1.0 + x.cos() * x.cosh() + r * x * (x.cos() * x.sinh() - x.sin() * x.cosh());
    for _ in 0..200 {
        let m = 0.5 * (a + b);
        if f(a) * f(m) <= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

/// β_n² √(EI/(μL⁴)) with β = 1.8751, 4.6941, 7.8548; 100 elements are 7e-10, 3e-9 and 3e-8
/// off (the Hermite elements' h⁴ convergence).
#[test]
fn a_uniform_cantilever_has_the_closed_form_frequencies() {
    let (mu, ei, l) = (4000.0, 4.0e11, 80.0);
    let modes = uniform(mu, ei, l, 0.0, Base::Clamped)
        .modes(100, 3)
        .unwrap();
    for (mode, beta) in modes.iter().zip([
        1.875_104_068_711_961,
        4.694_091_132_974_175,
        7.854_757_438_237_613,
    ]) {
        let exact = beta * beta * (ei / (mu * l.powi(4))).sqrt() / (2.0 * PI);
        assert!(
            (mode.frequency_hz / exact - 1.0).abs() < 1e-7,
            "{} vs {exact}",
            mode.frequency_hz
        );
    }
    assert_eq!(modes[0].shape[0], 0.0, "clamped base");
    assert_eq!(
        *modes[0].shape.last().unwrap(),
        1.0,
        "max-normalised at the top"
    );
}

#[test]
fn a_cantilever_with_a_tip_mass_matches_its_transcendental_equation() {
    let (mu, ei, l) = (4000.0, 4.0e11, 80.0);
    for r in [0.2, 1.0, 3.0] {
        let beam = uniform(mu, ei, l, r * mu * l, Base::Clamped);
        let f = beam.modes(100, 1).unwrap()[0].frequency_hz;
        let beta = tip_mass_root(r, 0.3, 1.875_104_068_711_961);
        let exact = beta * beta * (ei / (mu * l.powi(4))).sqrt() / (2.0 * PI);
        // 100 elements: within 1e-9 (round-off in K⁻¹ grows as the mesh refines: 1e-7 at
        // 200 elements, 8e-7 at 400; hence the beam structures' element limit).
        assert!((f / exact - 1.0).abs() < 3e-8, "r {r}: {f} vs {exact}");
    }
}

#[test]
fn foundation_springs_soften_the_beam_and_stiff_ones_clamp_it() {
    let (mu, ei, l) = (4000.0, 4.0e11, 80.0);
    let clamped = uniform(mu, ei, l, 3e5, Base::Clamped)
        .modes(100, 1)
        .unwrap()[0]
        .frequency_hz;
    let stiff = uniform(
        mu,
        ei,
        l,
        3e5,
        Base::Springs {
            lateral_n_per_m: 1e16,
            rocking_n_m_per_rad: 1e18,
        },
    )
    .modes(100, 1)
    .unwrap()[0]
        .frequency_hz;
    assert!((stiff / clamped - 1.0).abs() < 1e-5, "{stiff} vs {clamped}");
    // A rocking spring equal to the tower's own EI/L: by Rayleigh's quotient the frequency
    // drops, and the base rotates.
    let soft = uniform(
        mu,
        ei,
        l,
        3e5,
        Base::Springs {
            lateral_n_per_m: 1e16,
            rocking_n_m_per_rad: ei / l,
        },
    )
    .modes(100, 1)
    .unwrap();
    assert!(
        soft[0].frequency_hz < 0.7 * clamped,
        "{}",
        soft[0].frequency_hz
    );
}

/// The NREL 5-MW onshore tower as an ElastoDyn file (Jonkman et al. 2009, table 6-1): 87.6 m of
/// flexible tower and the 350 t rotor–nacelle mass as a point at the top. Published (Jonkman et
/// al. 2009, table 9-1, full system in FAST): 0.3240 Hz fore-aft, 0.3120 Hz side-to-side. The
/// point-mass model has neither the rotor–nacelle inertia nor its offset centre of mass, and the
/// test pins the figure it gives.
#[test]
fn the_nrel_5mw_elastodyn_tower_file_gives_its_published_frequency() {
    let text = std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap();
    let tower = parse_tower(&text).unwrap();
    assert_eq!(tower.stations.len(), 11);
    assert_eq!(tower.fore_aft_damping_ratio, Some(0.01));
    let beam = tower.fore_aft_beam(87.6, 350_000.0);
    let modes = beam.modes(120, 2).unwrap();
    let f1 = modes[0].frequency_hz;
    eprintln!(
        "NREL 5-MW tower file: f1 {f1:.4} Hz, f2 {:.4} Hz",
        modes[1].frequency_hz
    );
    assert!((f1 / 0.3240 - 1.0).abs() < 0.05, "f1 {f1}");
    // The tower mass is the integral of TMassDen: 347 460 kg in the report (table 6-1's text).
    let mass: f64 = beam
        .stations
        .windows(2)
        .map(|w| {
            0.5 * (w[0].mass_per_length_kg_per_m + w[1].mass_per_length_kg_per_m)
                * (w[1].z_m - w[0].z_m)
        })
        .sum();
    assert!((mass / 347_460.0 - 1.0).abs() < 2e-3, "tower mass {mass}");
}

#[test]
fn bad_elastodyn_files_are_refused_with_their_line() {
    let good = std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let station = lines
        .iter()
        .position(|l| l.starts_with("0.0000000E+00"))
        .unwrap();
    // Stations that do not increase.
    let mut swapped = lines.clone();
    swapped.swap(station + 3, station + 4);
    let e = parse_tower(&swapped.join("\n")).unwrap_err();
    assert_eq!(e.line, station + 5, "{e}");
    assert!(e.message.contains("does not increase"), "{e}");
    // A value that is not a number.
    let bad = good.replacen("5.2324300E+03", "5.23x", 1);
    let e = parse_tower(&bad).unwrap_err();
    assert_eq!(e.line, station + 2, "{e}");
    assert!(e.message.contains("TMassDen"), "{e}");
    // Fewer stations than NTwInpSt.
    let short = lines[..station + 5].join("\n");
    let e = parse_tower(&short).unwrap_err();
    assert!(e.message.contains("ends after 5 stations"), "{e}");
    // Not a tower file.
    let e = parse_tower("hello\nworld\n").unwrap_err();
    assert!(e.message.contains("NTwInpSt"), "{e}");
    // The adjustment factors apply.
    let doubled = good.replace("1   AdjFASt", "4   AdjFASt");
    let t = parse_tower(&doubled).unwrap();
    let f = |t: &stochtower::model::elastodyn::ElastoDynTower| {
        t.fore_aft_beam(87.6, 350_000.0).modes(60, 1).unwrap()[0].frequency_hz
    };
    assert!(
        (f(&t) / f(&parse_tower(&good).unwrap()) - 2.0).abs() < 1e-9,
        "4× EI doubles f"
    );
}

/// OC3 monopile (20 m of water, clamped at the mudline): the mesh converges (120 against 240, 1.4e-5 apart;
/// elements), and the added mass of the wet pile shifts the first frequency as first-order
/// perturbation theory predicts from the dry mode: f_wet ≈ f_dry (1 − ΔM/(2M̃)), ΔM = ∫ m_a φ² dz
/// over the wet 20 m; a compliant mudline lowers it further.
#[test]
fn the_oc3_monopile_first_frequency() {
    let oc3 = Monopile::oc3();
    let coarse = oc3.beam(20).modes(120, 1).unwrap()[0].frequency_hz;
    let fine = oc3.beam(20).modes(240, 2).unwrap();
    let f1 = fine[0].frequency_hz;
    eprintln!(
        "OC3 monopile, clamped: f1 {f1:.5} Hz, f2 {:.5} Hz",
        fine[1].frequency_hz
    );
    assert!((coarse / f1 - 1.0).abs() < 5e-5, "mesh: {coarse} vs {f1}");

    let dry_model = Monopile {
        added_mass_coefficient: 0.0,
        ..Monopile::oc3()
    };
    let dry_beam = dry_model.beam(20);
    let dry = &dry_beam.modes(240, 1).unwrap()[0];
    let heights = dry_beam.node_heights_m(240);
    let added_per_m = 1025.0 * PI * 36.0 / 4.0;
    let mut delta = 0.0;
    for j in 1..heights.len() {
        let (z0, z1) = (heights[j - 1], heights[j]);
        if z1 <= 20.0 + 1e-9 {
            delta +=
                0.5 * added_per_m * (dry.shape[j - 1].powi(2) + dry.shape[j].powi(2)) * (z1 - z0);
        }
    }
    let predicted = dry.frequency_hz * (1.0 - delta / (2.0 * dry.modal_mass_kg));
    let shift = dry.frequency_hz - f1;
    assert!(
        shift > 0.0,
        "added mass lowers f1: {f1} vs dry {}",
        dry.frequency_hz
    );
    assert!(
        ((dry.frequency_hz - predicted) / shift - 1.0).abs() < 0.05,
        "shift {shift:e}, first-order prediction {:e}",
        dry.frequency_hz - predicted
    );

    let sprung = Monopile {
        mudline_springs_n_per_m_and_n_m_per_rad: Some((1e9, 1e11)),
        ..Monopile::oc3()
    }
    .beam(20)
    .modes(240, 1)
    .unwrap()[0]
        .frequency_hz;
    assert!(sprung < f1, "springs soften: {sprung} vs {f1}");
}

/// The `modal` process on the new structures: the OC3 preset and an ElastoDyn file give the
/// model's numbers; bad inputs are refused by pointer (and the file's line); the load routes
/// refuse these structures until they are built.
#[test]
fn modal_analyses_monopiles_and_elastodyn_towers_and_refuses_bad_ones() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{run_to_completion, ProcessError};
    // The thesis' point-mass beam (the turbine's RNA is modal's default on a monopile:
    // offshore_turbine::modal_carries_the_rna_on_the_monopile).
    let doc = run_to_completion(
        "modal",
        &json!({"structure": {"monopile": {}}, "aerodynamics": "thesis"}),
        &Silent,
    )
    .unwrap();
    let direct = Monopile::oc3().beam(20).modes(120, 1).unwrap()[0].frequency_hz;
    assert!((doc["modes"][0]["frequency_hz"].as_f64().unwrap() - direct).abs() < 1e-12);
    assert_eq!(doc["elevations_m"][0], -20.0);
    assert_eq!(doc["settings"]["structure"]["name"], "oc3");
    let file = std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap();
    let doc = run_to_completion(
        "modal",
        &json!({"structure": {"elastodyn": {"tower_file": file, "tower_height_m": 87.6, "top_mass_kg": 350000}}}),
        &Silent,
    )
    .unwrap();
    let f1 = doc["modes"][0]["frequency_hz"].as_f64().unwrap();
    assert!((f1 / 0.3240 - 1.0).abs() < 0.05, "{f1}");
    assert_eq!(doc["modes"][0]["damping_ratio"], 0.01, "TwrFADmp(1) = 1 %");

    let refused = |inputs: serde_json::Value, process: &str| -> Vec<(String, String)> {
        match run_to_completion(process, &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => {
                errors.into_iter().map(|e| (e.pointer, e.message)).collect()
            }
            other => panic!("{inputs}: {other:?}"),
        }
    };
    let e = refused(
        json!({"structure": {"monopile": {"water_depth_m": -5}}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure/monopile/water_depth_m");
    let e = refused(
        json!({"structure": {"monopile": {"transition_height_m": -1}}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure/monopile/transition_height_m");
    assert!(e[0].1.contains("still water level"), "{e:?}");
    let e = refused(
        json!({"structure": {"monopile": {"pile_wall_m": 4}}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure/monopile/pile_wall_m");
    let e = refused(
        json!({"structure": {"monopile": {"lateral_spring_n_per_m": 1e9}}}),
        "modal",
    );
    assert_eq!(
        e[0].0,
        "/inputs/structure/monopile/rocking_spring_n_m_per_rad"
    );
    let e = refused(
        json!({"structure": {"monopile": {"preset": "oc4"}}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure/monopile/preset");
    let broken = file.replacen("4.8857600E+03", "4.88x", 1);
    let e = refused(
        json!({"structure": {"elastodyn": {"tower_file": broken, "tower_height_m": 87.6, "top_mass_kg": 350000}}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure/elastodyn/tower_file");
    assert!(
        e[0].1.contains("line 22") && e[0].1.contains("TMassDen"),
        "{e:?}"
    );
    let e = refused(
        json!({"structure": {"monopile": {}, "tower": "nrel5mw-thesis"}}),
        "modal",
    );
    assert_eq!(e[0].0, "/inputs/structure");
    let e = refused(
        json!({"structure": {"monopile": {}}, "load": {"wind": {"v_ref_m_per_s": 12}}}),
        "analytic",
    );
    assert_eq!(e[0].0, "/inputs/structure/monopile");
}

/// The `offshore` process (analytic route): the wave response is the engine's spectral
/// integral on the same mode, the combined variance is the sum of the wind's and the waves',
/// and bad sea states are refused by pointer — one steeper than breaking (H_s/λ_p > 1/7) just
/// past the limit, one just inside accepted.
#[test]
fn the_offshore_process_superposes_wind_and_waves_and_refuses_breaking_seas() {
    use serde_json::json;
    use stochtower::model::oscillator::Oscillator;
    use stochtower::observe::Silent;
    use stochtower::processes::{run_to_completion, ProcessError};
    use stochtower::waves::loads::{monopile_wet_levels, ModalWaveForce};
    use stochtower::waves::morison::Morison;
    use stochtower::waves::spectrum::SeaState;

    let doc = run_to_completion(
        "offshore",
        &json!({"aerodynamics": "thesis",
                "load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10},
                          "wind": {"v_ref_m_per_s": 12}}}),
        &Silent,
    )
    .unwrap();
    let oc3 = Monopile::oc3();
    let beam = oc3.beam(20);
    let mode = &beam.modes(120, 1).unwrap()[0];
    let levels = monopile_wet_levels(
        &beam.node_heights_m(120),
        &mode.shape,
        20.0,
        Morison {
            density_kg_per_m3: 1025.0,
            diameter_m: 6.0,
            inertia_coefficient: 2.0,
            drag_coefficient: 1.0,
        },
    );
    let force = ModalWaveForce::new(SeaState::jonswap(6.0, 10.0, 3.3), 20.0, levels);
    let w = 2.0 * PI * mode.frequency_hz;
    let osc = Oscillator::from_damping_ratio(mode.modal_mass_kg, w * w * mode.modal_mass_kg, 0.01);
    let wave = force.response_variance_m2(&osc).sqrt();
    assert!((doc["waves"]["std_m"].as_f64().unwrap() / wave - 1.0).abs() < 1e-12);
    let wind = doc["wind"]["std_m"].as_f64().unwrap();
    let combined = doc["combined"]["std_m"].as_f64().unwrap();
    assert!((combined * combined - wind * wind - wave * wave).abs() < 1e-12 * combined * combined);
    // Mean top displacement under the mean thrust: F̄ / K̃ (mode normalised to 1 at the top).
    let mean_thrust = doc["wind"]["mean_thrust_n"].as_f64().unwrap();
    let k = doc["mode"]["modal_stiffness_n_per_m"].as_f64().unwrap();
    assert!((doc["combined"]["mean_m"].as_f64().unwrap() - mean_thrust / k).abs() < 1e-12);
    assert_eq!(doc["sea_state"]["elevation_std_m"], 1.5, "H_s/4");

    let refused = |inputs: serde_json::Value| -> Vec<(String, String)> {
        match run_to_completion("offshore", &inputs, &Silent) {
            Err(ProcessError::InvalidInputs(errors)) => {
                errors.into_iter().map(|e| (e.pointer, e.message)).collect()
            }
            other => panic!("{inputs}: {other:?}"),
        }
    };
    let waves = |hs: f64, tp: f64| json!({"load": {"waves": {"significant_wave_height_m": hs, "peak_period_s": tp}}});
    let e = refused(waves(0.0, 8.0));
    assert_eq!(e[0].0, "/inputs/load/waves/significant_wave_height_m");
    let e = refused(waves(3.0, -1.0));
    assert_eq!(e[0].0, "/inputs/load/waves/peak_period_s");
    // T_p 6 s in 20 m: λ_p = 2π/k(ω_p); the breaking H_s is λ_p/7.
    let k = stochtower::waves::kinematics::wave_number_rad_per_m(2.0 * PI / 6.0, 20.0);
    let breaking = 2.0 * PI / k / 7.0;
    let e = refused(waves(breaking * 1.001, 6.0));
    assert_eq!(e[0].0, "/inputs/load/waves/significant_wave_height_m");
    assert!(e[0].1.contains("steeper than breaking"), "{e:?}");
    assert!(run_to_completion("offshore", &waves(breaking * 0.999, 6.0), &Silent).is_ok());
    let e = refused(
        json!({"load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8,
                                               "spectrum": "pierson-moskowitz", "peak_enhancement": 2}}}),
    );
    assert_eq!(e[0].0, "/inputs/load/waves/peak_enhancement");
    let e = refused(
        json!({"load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8, "peak_enhancement": 0.5}}}),
    );
    assert_eq!(e[0].0, "/inputs/load/waves/peak_enhancement");
    let e = refused(json!({"structure": {"monopile": {"water_depth_m": -3}},
                           "load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8}}}));
    assert_eq!(e[0].0, "/inputs/structure/monopile/water_depth_m");
    let e = refused(
        json!({"structure": {"mode": 7}, "load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8}}}),
    );
    assert_eq!(e[0].0, "/inputs/structure/mode");
    let e = refused(
        json!({"load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8}},
                           "options": {"drag_coefficient": -1}}),
    );
    assert_eq!(e[0].0, "/inputs/options/drag_coefficient");
}

/// The `offshore` process's Monte Carlo route: with the linearised drag it reproduces the
/// analytic σ (the same load in the time domain: 8 realisations of an hour, within 1.5 %);
/// with Morison's quadratic drag on the inertia-dominated OC3 pile it stays within 2 % of it;
/// route-specific settings are refused on the other route, and sizes past the limit up front.
#[test]
fn the_offshore_monte_carlo_route_reproduces_the_analytic_one_with_the_linearised_drag() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{run_to_completion, ProcessError};
    let run = |options: serde_json::Value| {
        run_to_completion(
            "offshore",
            &json!({"load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10}},
                    "options": options, "discretisation": {"realisations": 8, "seed": 3}}),
            &Silent,
        )
        .unwrap()
    };
    let linear = run(json!({"route": "monte-carlo", "quadratic_drag": false}));
    let analytic = linear["waves"]["std_m"].as_f64().unwrap();
    let mc = linear["monte_carlo"]["waves"]["std_m"].as_f64().unwrap();
    assert!(
        (mc / analytic - 1.0).abs() < 0.015,
        "linearised MC {mc} vs analytic {analytic}"
    );
    let quadratic = run(json!({"route": "monte-carlo"}));
    let mc = quadratic["monte_carlo"]["waves"]["std_m"].as_f64().unwrap();
    assert!(
        (mc / analytic - 1.0).abs() < 0.02,
        "quadratic MC {mc} vs analytic {analytic}"
    );
    assert_eq!(
        quadratic["monte_carlo"]["settings"]["wheeler_stretching"],
        false
    );
    // Wheeler stretching with the crests loading the pile above the still water level and
    // every level loaded over its wet part: the force's σ is 3 % above the unstretched one
    // (tests/it/waves.rs), the response's 12 % (measured): the surface's modulation of the column
    // puts sum-frequency force near the lightly damped tower's 0.29 Hz. No warning.
    let stretched = run(json!({"route": "monte-carlo", "wheeler": true}));
    let s = &stretched["monte_carlo"]["waves"];
    eprintln!("stretched {s}, unstretched σ {mc}");
    assert!(stretched["monte_carlo"]["warnings"]
        .as_array()
        .unwrap()
        .is_empty());
    let ratio = s["std_m"].as_f64().unwrap() / mc;
    assert!(
        ratio > 1.0 && ratio < 1.25,
        "stretched σ / unstretched {ratio}"
    );

    let refused = |inputs: serde_json::Value| match run_to_completion("offshore", &inputs, &Silent)
    {
        Err(ProcessError::InvalidInputs(errors)) => errors[0].pointer.clone(),
        Err(ProcessError::LimitExceeded { pointer, .. }) => pointer,
        other => panic!("{inputs}: {other:?}"),
    };
    let waves = json!({"waves": {"significant_wave_height_m": 3, "peak_period_s": 8}});
    assert_eq!(
        refused(json!({"load": waves, "discretisation": {"realisations": 2}})),
        "/inputs/discretisation/realisations"
    );
    assert_eq!(
        refused(json!({"load": waves, "options": {"wheeler": true}})),
        "/inputs/options/wheeler"
    );
    assert_eq!(
        refused(
            json!({"load": waves, "options": {"route": "monte-carlo", "quadratic_drag": false, "wheeler": true}})
        ),
        "/inputs/options/wheeler"
    );
    assert_eq!(
        refused(json!({"load": waves, "options": {"route": "monte-carlo"},
                       "discretisation": {"realisations": 64, "duration_s": 21600, "time_step_s": 0.01}})),
        "/inputs/discretisation/realisations"
    );
    assert_eq!(
        refused(
            json!({"load": waves, "options": {"route": "monte-carlo"}, "discretisation": {"realisations": 65}})
        ),
        "/inputs/discretisation/realisations"
    );
}

/// Sizes are refused before anything is queued, at their limit + 1: 4e7 steps in all (40
/// realisations of 10⁶ steps pass, 41 do not), the memory budget, 400 beam elements.
#[test]
fn offshore_and_beam_sizes_are_refused_up_front_at_their_limits() {
    use serde_json::json;
    use stochtower::processes::{find, Limits, ProcessError};
    let inputs = |realisations: u64| {
        json!({"load": {"waves": {"significant_wave_height_m": 3, "peak_period_s": 8}},
               "options": {"route": "monte-carlo"},
               "discretisation": {"realisations": realisations, "duration_s": 9000,
                                  "transient_s": 1000, "time_step_s": 0.01}})
    };
    let roomy = Limits {
        memory_budget_bytes: u64::MAX / 2,
    };
    let offshore = find("offshore").unwrap();
    assert!(
        offshore.prepare(&inputs(40), &roomy).is_ok(),
        "4e7 steps is the limit itself"
    );
    match offshore.prepare(&inputs(41), &roomy) {
        Err(ProcessError::LimitExceeded {
            pointer,
            limit,
            requested,
            ..
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/realisations");
            assert_eq!(limit, 4e7);
            assert_eq!(requested, 4.1e7);
        }
        other => panic!("{:?}", other.err()),
    }
    let tight = Limits {
        memory_budget_bytes: 1,
    };
    match offshore.prepare(&inputs(1), &tight) {
        Err(ProcessError::LimitExceeded { pointer, .. }) => {
            assert_eq!(pointer, "/inputs/discretisation/duration_s")
        }
        other => panic!("{:?}", other.err()),
    }
    let modal = find("modal").unwrap();
    let beam = |elements: u64| json!({"structure": {"monopile": {}}, "discretisation": {"elements": elements}});
    assert!(modal.prepare(&beam(400), &Limits::default()).is_ok());
    match modal.prepare(&beam(401), &Limits::default()) {
        Err(ProcessError::InvalidInputs(e)) => {
            assert_eq!(e[0].pointer, "/inputs/discretisation/elements")
        }
        other => panic!("{:?}", other.err()),
    }
}

/// The modal bending moment by the inertia forces (mode-displacement method) against EI φ''
/// of a uniform clamped cantilever's first mode, φ = cosh βx − cos βx − σ(sinh βx − sin βx),
/// β L = 1.87510, normalised to 1 at the tip: at the root and at mid-height.
#[test]
fn the_modal_moment_of_a_cantilever_is_its_bending_stiffness_times_curvature() {
    use stochtower::model::beam::modal_moment_n_m_per_m;
    let (mu, ei, l) = (500.0, 2e9, 60.0);
    let beam = uniform(mu, ei, l, 0.0, Base::Clamped);
    let mode = &beam.modes(200, 1).unwrap()[0];
    let bl = 1.875_104_068_711_961;
    let b = bl / l;
    let sigma = (bl.cosh() + bl.cos()) / (bl.sinh() + bl.sin());
    let phi = |x: f64| (b * x).cosh() - (b * x).cos() - sigma * ((b * x).sinh() - (b * x).sin());
    let curvature = |x: f64| {
        b * b * ((b * x).cosh() + (b * x).cos() - sigma * ((b * x).sinh() + (b * x).sin()))
    };
    for x in [0.0, 0.5 * l] {
        let exact = ei * curvature(x) / phi(l);
        let m = modal_moment_n_m_per_m(&beam, 200, mode, x);
        // Tributary masses: the inertia sum is a midpoint rule over the elements (h² error).
        assert!((m / exact - 1.0).abs() < 1e-3, "x {x}: {m} vs {exact}");
    }
}

/// The ElastoDyn limits at the limit and one past it: 1 000 stations parse, 1 001 are refused
/// naming NTwInpSt's line; a file of 1 MiB passes the size check, one byte more is refused by
/// pointer before parsing.
#[test]
fn elastodyn_limits_hold_at_the_limit_and_one_past_it() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{run_to_completion, ProcessError};
    let good = std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let first = lines
        .iter()
        .position(|l| l.starts_with("0.0000000E+00"))
        .unwrap();
    let with = |n: usize| {
        let mut out: Vec<String> = lines[..first]
            .iter()
            .map(|l| l.replace("         11   NTwInpSt", &format!("{n:>11}   NTwInpSt")))
            .collect();
        for k in 0..n {
            out.push(format!(
                "{:.7E}  5.5908700E+03  6.1434000E+11  6.1434000E+11",
                k as f64 / (n - 1) as f64
            ));
        }
        out.extend(lines[first + 11..].iter().map(|l| l.to_string()));
        out.join("\n")
    };
    let t = parse_tower(&with(1000)).unwrap();
    let f = t.fore_aft_beam(87.6, 350_000.0).modes(60, 1).unwrap()[0].frequency_hz;
    assert!(f > 0.3 && f < 0.5, "{f}");
    let e = parse_tower(&with(1001)).unwrap_err();
    assert!(e.message.contains("from 2 to 1000"), "{e}");
    assert_eq!(e.line, 4);

    let limit = 1 << 20;
    let padded = |bytes: usize| {
        let mut s = good.clone();
        s.push('\n');
        s.push_str(&" ".repeat(bytes - s.len()));
        s
    };
    let modal = |file: String| {
        run_to_completion(
            "modal",
            &json!({"structure": {"elastodyn": {"tower_file": file, "tower_height_m": 87.6, "top_mass_kg": 350000}}}),
            &Silent,
        )
    };
    assert!(modal(padded(limit)).is_ok());
    match modal(padded(limit + 1)) {
        Err(ProcessError::InvalidInputs(v)) => {
            assert_eq!(v[0].pointer, "/inputs/structure/elastodyn/tower_file");
            assert!(
                v[0].message.contains("the limit is 1048576"),
                "{}",
                v[0].message
            );
        }
        other => panic!("{other:?}"),
    }
}

/// Records reports; asks to stop once a realisation has reported.
struct StopInRealisation {
    reports: std::sync::Mutex<Vec<(f64, String)>>,
    asked: std::sync::Mutex<Option<std::time::Instant>>,
}

impl stochtower::observe::Observer for StopInRealisation {
    fn report(&self, fraction: f64, message: &str) {
        self.reports
            .lock()
            .unwrap()
            .push((fraction, message.to_string()));
        if message.contains("realisation") {
            let mut asked = self.asked.lock().unwrap();
            asked.get_or_insert_with(std::time::Instant::now);
        }
    }
    fn is_cancelled(&self) -> bool {
        self.asked.lock().unwrap().is_some()
    }
}

#[test]
fn the_offshore_monte_carlo_reports_its_realisations_and_stops_when_dismissed() {
    use serde_json::json;
    use stochtower::processes::{run_to_completion, ProcessError};
    // 64 realisations of 6 h: about 20 s of work on two cores, were it not stopped.
    let inputs = json!({"structure": {"monopile": {"preset": "oc3"}},
        "load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10},
                 "wind": {"v_ref_m_per_s": 12}},
        "options": {"route": "monte-carlo", "wheeler": true},
        "discretisation": {"duration_s": 21600, "realisations": 64}});
    let watch = StopInRealisation {
        reports: Default::default(),
        asked: Default::default(),
    };
    let err = run_to_completion("offshore", &inputs, &watch).unwrap_err();
    let stopped = watch.asked.lock().unwrap().expect("a realisation reported");
    assert!(matches!(err, ProcessError::Cancelled), "{err:?}");
    // Unstopped, the run is ~20 s of work on two cores (more under the suite's load); the
    // in-flight realisations stop within a few thousand steps. 10 s, not 2: the suite runs
    // beside it on the same two cores.
    let latency = stopped.elapsed();
    assert!(
        latency < std::time::Duration::from_secs(10),
        "stopped {latency:?} after it was asked"
    );
    let reports = watch.reports.lock().unwrap();
    let done = reports.iter().filter(|(_, m)| m.ends_with("done")).count();
    assert!(done < 8, "{done} realisations finished after the dismissal");
    assert!(
        reports
            .iter()
            .any(|(f, m)| m.starts_with("realisation 1 of 64") && *f >= 0.7 && *f < 0.95),
        "{:?}",
        reports.iter().take(6).collect::<Vec<_>>()
    );
}

/// What an offshore result states about its numerics: the elements used beside those requested
/// (the mesh puts nodes on the mudline, the still water level and the transition piece: 120 →
/// 113 on OC3), the mode's shape at the nodes, the wave load's levels, the band every route
/// resolves and the variance it leaves out — for Pierson–Moskowitz exactly
/// 1 − exp(−5/4·12⁻⁴) + exp(−5/4·0.4⁻⁴), its spectrum's cumulative distribution being
/// exp(−5/4 (ω_p/ω)⁴) — and the waves' mean (0). And the top's σ no longer moves with the mesh:
/// 120 and 400 elements within 2e-4 (measured 2e-5; the trapezoid rule on the nodes had it +1.2 %
/// at 120, 0.1 % at 400).
#[test]
fn offshore_results_state_their_mesh_mode_levels_and_the_band_left_out() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let run = |extra: serde_json::Value| {
        let mut inputs = json!({"load": {"waves": {"significant_wave_height_m": 4, "peak_period_s": 9,
            "spectrum": "pierson-moskowitz"}}});
        for (k, v) in extra.as_object().unwrap() {
            inputs[k] = v.clone();
        }
        run_to_completion("offshore", &inputs, &Silent).unwrap()
    };
    let doc = run(json!({}));
    let settings = &doc["settings"];
    assert_eq!(settings["elements_requested"], 120);
    assert_eq!(settings["elements"], 113);
    assert_eq!(settings["wet_levels"], 36);
    let heights = doc["mode"]["heights_m"].as_array().unwrap();
    let shape = doc["mode"]["shape"].as_array().unwrap();
    assert_eq!(heights.len(), 114);
    assert_eq!(shape.len(), 114);
    assert_eq!(shape[0], 0.0);
    assert_eq!(shape[113], doc["mode"]["shape_top"]);
    let sea = &doc["sea_state"];
    let wp = 2.0 * PI / 9.0;
    assert!((sea["band_rad_per_s"][0].as_f64().unwrap() / (0.4 * wp) - 1.0).abs() < 1e-12);
    assert!((sea["band_rad_per_s"][1].as_f64().unwrap() / (12.0 * wp) - 1.0).abs() < 1e-12);
    let want = -(-1.25 / 12f64.powi(4)).exp_m1() + (-1.25 / 0.4f64.powi(4)).exp();
    let got = sea["elevation_variance_outside_band_fraction"]
        .as_f64()
        .unwrap();
    assert!((got / want - 1.0).abs() < 1e-6, "{got} vs {want}");
    assert_eq!(doc["waves"]["mean_m"], 0.0);
    let fine = run(json!({"options": {"elements": 400}}));
    let (a, b) = (
        doc["waves"]["std_m"].as_f64().unwrap(),
        fine["waves"]["std_m"].as_f64().unwrap(),
    );
    eprintln!("σ 120 vs 400 elements {:+e}", a / b - 1.0);
    assert!((a / b - 1.0).abs() < 2e-4, "{a} vs {b}");
}
