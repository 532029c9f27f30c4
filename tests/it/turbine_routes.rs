//! The selector on the routes without a load case's dynamics (Rotor II): `modal` carries the
//! NREL 5-MW's RNA as a rigid body with P-Δ by default, each mode beside its point-mass
//! frequency; `ar1-fit` fits the rotor's thrust on a still tower when asked for by name.

use serde_json::{json, Value};
use stochtower::model::presets::nrel5mw_thesis_tower;
use stochtower::model::rna::tower_with_rna;
use stochtower::model::structure::{StiffnessRoute, TowerModel};
use stochtower::observe::Silent;
use stochtower::processes::{find, run_to_completion, ProcessError};
use stochtower::rotor::nrel5mw;

fn g(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
}

/// The pointers `process` refuses `inputs` at.
fn refused(process: &str, inputs: &Value) -> Vec<String> {
    match find(process).unwrap().prepare(inputs, &Default::default()) {
        Err(ProcessError::InvalidInputs(errors)) => errors.into_iter().map(|e| e.pointer).collect(),
        Err(e) => panic!("{process} {inputs}: {e:?}"),
        Ok(_) => panic!("{process} {inputs} was not refused"),
    }
}

/// `modal` on the NREL 5-MW tower: by default the modes of the tower with the rigid RNA and
/// P-Δ, the same eigenproblem the engine solves on its own (20 DOFs, 40 elements: the preset's
/// discretisation), f₁ 0.316 Hz against FAST's 0.3240 (rigid blades: 2.5 % low, see
/// `rna::the_rna_and_p_delta_lower_the_first_mode_towards_elastodyns`); each mode's
/// point-mass frequency is `thesis`' frequency of that mode, and `thesis` by name is the
/// point-mass tower unchanged.
#[test]
fn modal_carries_the_rna_by_default_beside_the_point_mass_modes() {
    let rotor = run_to_completion(
        "modal",
        &json!({"structure": {"tower": "nrel5mw-thesis"}}),
        &Silent,
    )
    .unwrap();
    let thesis = run_to_completion(
        "modal",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "aerodynamics": "thesis"}),
        &Silent,
    )
    .unwrap();
    assert_eq!(rotor["settings"]["aerodynamics"], "rotor");
    assert_eq!(thesis["settings"]["aerodynamics"], "thesis");
    assert!(thesis["modes"][0].get("point_mass_frequency_hz").is_none());
    let params = nrel5mw_thesis_tower();
    let body = nrel5mw::rna_body();
    let direct = tower_with_rna(&params, 20, 40, &body, true).unwrap();
    let point = TowerModel {
        name: "t".into(),
        params: params.clone(),
        dofs: 20,
        stiffness: StiffnessRoute::BeamFe,
        elements: None,
    }
    .analyse()
    .unwrap();
    let modes = rotor["modes"].as_array().unwrap();
    assert_eq!(modes.len(), direct.modes.len());
    for (doc, m) in modes.iter().zip(&direct.modes) {
        let k = m.mode - 1;
        assert!((g(&doc["frequency_hz"]) - m.frequency_hz).abs() <= 1e-12 * m.frequency_hz);
        assert_eq!(g(&doc["top_rotation_rad"]), m.top_rotation_rad);
        // The top's rotation adds a DOF: the RNA tower's highest mode has no point-mass twin.
        if k >= point.modal.modes.len() {
            assert!(doc.get("point_mass_frequency_hz").is_none(), "{doc}");
            continue;
        }
        assert_eq!(
            g(&doc["point_mass_frequency_hz"]),
            g(&thesis["modes"][k]["frequency_hz"])
        );
        assert_eq!(
            g(&thesis["modes"][k]["frequency_hz"]),
            point.modal.modes[k].frequency_hz
        );
    }
    let f1 = g(&modes[0]["frequency_hz"]);
    assert!(f1 < 0.3240 && f1 > 0.97 * 0.3240, "{f1}");
    assert!(g(&modes[0]["point_mass_frequency_hz"]) > f1);
    // The RNA's mass replaces the point mass on the top DOF: the totals differ by their
    // difference alone.
    let dm = body.mass_kg - params.top_mass_kg();
    let totals = g(&rotor["total_mass_kg"]) - g(&thesis["total_mass_kg"]);
    assert!(
        (totals - dm).abs() < 1e-6 * g(&thesis["total_mass_kg"]),
        "{totals} {dm}"
    );
    // P-Δ softens the top: its flexibility grows.
    assert!(g(&rotor["top_flexibility_m_per_n"]) > g(&thesis["top_flexibility_m_per_n"]));
    assert_eq!(rotor["settings"]["rna"]["elements"], 40);
}

/// The rotor's RNA needs the NREL 5-MW preset on the beam-fe stiffness: named, it is refused at
/// the field that stops it; by default the thesis' flexibility matrix keeps the point mass and
/// says so, and a user's tower or a beam structure keeps it silently.
#[test]
fn modal_refuses_the_rna_where_it_cannot_stand() {
    let flex = json!({"structure": {"tower": "nrel5mw-thesis"},
                      "discretisation": {"stiffness": "flexibility-matrix"}});
    let out = run_to_completion("modal", &flex, &Silent).unwrap();
    assert_eq!(out["settings"]["aerodynamics"], "thesis");
    assert!(
        out["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("beam-fe")),
        "{}",
        out["warnings"]
    );
    let mut named = flex.clone();
    named["aerodynamics"] = json!("rotor");
    assert_eq!(
        refused("modal", &named),
        ["/inputs/discretisation/stiffness"]
    );
    // A monopile with another top mass is another turbine; an ElastoDyn tower carries its top
    // mass as a point.
    let monopile = json!({"structure": {"monopile": {"preset": "oc3", "top_mass_kg": 400000}}, "aerodynamics": "rotor"});
    assert_eq!(
        refused("modal", &monopile),
        ["/inputs/structure/monopile/top_mass_kg"]
    );
    let elastodyn = json!({"structure": {"elastodyn": {
        "tower_file": std::fs::read_to_string("tests/data/nrel5mw_onshore_elastodyn_tower.dat").unwrap(),
        "tower_height_m": 87.6, "top_mass_kg": 350000}}, "aerodynamics": "rotor"});
    assert_eq!(refused("modal", &elastodyn), ["/inputs/aerodynamics"]);
}

/// `ar1-fit` with `rotor`: the thrust's variance (quadrature of |T_u|² S_eff over the blade
/// harmonics' kinks) is the `analytic` route's thrust σ of the same case (its five integrals
/// on the resonance's breakpoints) within their tolerances; the AR(1) holds it; below rated
/// the thrust per wind is the steady slope's sign, above rated the two differ in sign (the
/// pitch loop sheds thrust). `thesis` stays the default: the route has no structure.
#[test]
fn ar1_fit_fits_the_rotors_thrust_when_asked() {
    for (v, above) in [(8.0, false), (18.0, true)] {
        let wind = json!({"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}});
        let fit = run_to_completion(
            "ar1-fit",
            &json!({"load": wind, "aerodynamics": "rotor"}),
            &Silent,
        )
        .unwrap();
        let analytic = run_to_completion(
            "analytic",
            &json!({"structure": {"tower": "nrel5mw-thesis"}, "load": wind}),
            &Silent,
        )
        .unwrap();
        let s = &fit["settings"];
        assert_eq!(s["aerodynamics"], "rotor", "{v}");
        assert_eq!(fit["unit"], "N");
        let sigma = g(&s["rotor"]["thrust_std_n"]);
        let sigma_analytic = g(&analytic["force"]["std_n"]);
        println!(
            "{v} m/s: thrust σ {sigma:.1} N against analytic's {sigma_analytic:.1}; φ {}",
            fit["phi"]
        );
        assert!(
            (sigma / sigma_analytic - 1.0).abs() < 1e-5,
            "{v}: {sigma} {sigma_analytic}"
        );
        assert!(
            (g(&fit["variance"]) / (sigma * sigma) - 1.0).abs() < 1e-6,
            "{v}"
        );
        let phi = g(&fit["phi"]);
        assert!(phi > 0.0 && phi < 1.0, "{v}: {phi}");
        let slope = g(&s["rotor"]["steady_thrust_slope_n_s_per_m"]);
        let frozen = g(&s["rotor"]["thrust_per_wind_n_s_per_m"]);
        assert!(frozen > 0.0, "{v}");
        assert_eq!(slope < 0.0, above, "{v}: slope {slope}");
        assert_eq!(g(&fit["thrust"]["mean_n"]), g(&analytic["force"]["mean_n"]));
        let thesis = run_to_completion("ar1-fit", &json!({"load": wind}), &Silent).unwrap();
        assert_eq!(thesis["settings"]["aerodynamics"], "thesis");
        assert_eq!(thesis["unit"], "m/s");
    }
    let refusals = [
        (
            json!({"series": {"values": [1.0, 2.0, 1.5, 0.5]}}),
            "/inputs/load",
        ),
        (
            json!({"wind": {"v_ref_m_per_s": 12, "thrust": {"c_mean": 1.0}}}),
            "/inputs/load/wind/thrust",
        ),
        (
            json!({"wind": {"v_ref_m_per_s": 60}}),
            "/inputs/load/wind/v_ref_m_per_s",
        ),
    ];
    for (load, pointer) in refusals {
        let at = refused("ar1-fit", &json!({"load": load, "aerodynamics": "rotor"}));
        assert!(at.contains(&pointer.to_string()), "{load}: {at:?}");
    }
}

/// `analytic` with the rotor gives the spectra behind its σ (the dashboard plots them): the
/// top's PSD is the tower's transfer times the effective wind at every point; the point
/// spectrum is the case's Kaimal; rotational sampling only adds to the disk average; at the
/// tower's frequency the disk keeps a small fraction of the point spectrum
/// (`turbine::the_disk_keeps_a_small_fraction_of_the_wind_at_the_towers_frequency`); and the
/// PSD's integral on the log grid (trapezoids in ln ω, the flat part below it added) is the
/// route's σ within 2 %.
#[test]
fn analytic_gives_the_spectra_behind_its_sigma() {
    let out = run_to_completion(
        "analytic",
        &json!({"structure": {"tower": "nrel5mw-thesis"},
                "load": {"wind": {"v_ref_m_per_s": 10, "turbulence_class": "B"}}}),
        &Silent,
    )
    .unwrap();
    let s = &out["rotor_spectra"];
    let col = |k: &str| -> Vec<f64> { s[k].as_array().unwrap().iter().map(g).collect() };
    let (w, point, eff, disk, h, top) = (
        col("omega_rad_per_s"),
        col("point_wind_m2_per_s2_s_per_rad"),
        col("effective_wind_m2_per_s2_s_per_rad"),
        col("disk_average_wind_m2_per_s2_s_per_rad"),
        col("tower_transfer_squared_m2_per_m2_per_s2"),
        col("top_displacement_m2_s_per_rad"),
    );
    assert_eq!(w.len(), 241);
    let sigma = g(&out["settings"]["wind"]["sigma_v_m_per_s"]);
    let l = g(&out["settings"]["wind"]["kaimal"]["length_scale_m"]);
    for i in 0..w.len() {
        assert!((top[i] - h[i] * eff[i]).abs() <= 1e-12 * top[i].abs().max(1e-300));
        assert!(disk[i] <= eff[i] * (1.0 + 1e-12), "{}", w[i]);
        let f = w[i] / (2.0 * std::f64::consts::PI);
        let kaimal = 4.0 * sigma * sigma * (l / 10.0) / (1.0 + 6.0 * f * l / 10.0).powf(5.0 / 3.0);
        assert!((point[i] - kaimal / (2.0 * std::f64::consts::PI)).abs() < 1e-9 * point[i]);
    }
    let wn = g(&s["mode_rad_per_s"]);
    let k = w.iter().position(|x| *x >= wn).unwrap();
    assert!(disk[k] < 0.05 * point[k], "{} {}", disk[k], point[k]);
    let var: f64 = (1..w.len())
        .map(|i| 0.5 * (top[i] * w[i] + top[i - 1] * w[i - 1]) * (w[i] / w[i - 1]).ln())
        .sum::<f64>()
        // Below the grid's 0.005 rad/s the spectrum is flat (Kaimal's corner is near 0.03
        // rad/s at 10 m/s) and the tower quasi-static: S(ω₀)·ω₀, 9 % of the variance.
        + top[0] * w[0];
    let std = g(&out["displacement"]["std_m"]);
    assert!(
        (var.sqrt() / std - 1.0).abs() < 0.02,
        "{} {std}",
        var.sqrt()
    );
}

/// The lifetime's rotor cases state their operating point and damping: each is `analytic`'s for
/// the same case (the damping ratios are evaluated, not integrated: equal to 1e-12).
#[test]
fn lifetime_cases_state_the_rotors_damping() {
    let life = run_to_completion(
        "lifetime",
        &json!({"structure": {"tower": "nrel5mw-thesis"}}),
        &Silent,
    )
    .unwrap();
    let cases = life["load_cases"].as_array().unwrap();
    let mut checked = 0;
    for c in cases.iter().filter(|c| c["operating"] == true) {
        let v = g(&c["v_ref_m_per_s"]);
        if ![6.0, 12.0, 20.0].iter().any(|x| (x - v).abs() < 1e-9) {
            continue;
        }
        let a = run_to_completion(
            "analytic",
            &json!({"structure": {"tower": "nrel5mw-thesis"},
                    "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}}}),
            &Silent,
        )
        .unwrap();
        let (r, ar) = (&c["rotor"], &a["settings"]["rotor"]);
        for key in [
            "aerodynamic_damping_ratio",
            "frozen_aerodynamic_damping_ratio",
            "rotor_speed_rpm",
            "pitch_deg",
        ] {
            assert!(
                (g(&r[key]) - g(&ar[key])).abs() <= 1e-12 * g(&ar[key]).abs().max(1.0),
                "{v} m/s {key}"
            );
        }
        assert!(
            (g(&r["thrust_std_n"]) / g(&a["force"]["std_n"]) - 1.0).abs() < 1e-5,
            "{v} m/s"
        );
        checked += 1;
    }
    assert_eq!(checked, 3, "the default cases include 6, 12 and 20 m/s");
}

/// A user tower carries the NREL 5-MW with `structure.rotor: "nrel5mw"`: the rotor is then its
/// default, as on the preset — the preset's own parameters as a custom tower give the preset's
/// answer to 1e-12, and a stiffer tower moves its mode up; without it a custom tower keeps the
/// thesis' model. Another rotor name, a rotor on an SDOF or on a monopile are refused at
/// `/inputs/structure/rotor`.
#[test]
fn a_user_tower_carries_the_turbine_by_structure_rotor() {
    let p = nrel5mw_thesis_tower();
    let custom = preset_as_custom_tower();
    let wind = json!({"wind": {"v_ref_m_per_s": 14, "turbulence_class": "B"}});
    let run = |structure: Value| {
        run_to_completion(
            "analytic",
            &json!({"structure": structure, "load": wind}),
            &Silent,
        )
        .unwrap()
    };
    let preset = run(json!({"tower": "nrel5mw-thesis", "mode": 1}));
    let user = run(json!({"tower": custom, "mode": 1, "rotor": "nrel5mw"}));
    let bare = run(json!({"tower": custom, "mode": 1}));
    assert_eq!(user["settings"]["aerodynamics"], "rotor");
    assert_eq!(bare["settings"]["aerodynamics"], "thesis");
    for k in ["mean_m", "std_m"] {
        let (a, b) = (g(&user["displacement"][k]), g(&preset["displacement"][k]));
        assert!((a / b - 1.0).abs() < 1e-12, "{k}: {a} vs {b}");
    }
    let mut stiff = custom.clone();
    stiff["youngs_modulus_pa"] = json!(2.0 * p.youngs_modulus_pa);
    let stiffer = run(json!({"tower": stiff, "mode": 1, "rotor": "nrel5mw"}));
    let f = |d: &Value| g(&d["settings"]["rotor"]["structure"]["frequency_hz"]);
    assert!(
        f(&stiffer) > 1.3 * f(&user),
        "{} vs {}",
        f(&stiffer),
        f(&user)
    );
    let pointer = |structure: Value| -> Vec<String> {
        refused("analytic", &json!({"structure": structure, "load": wind}))
    };
    assert!(pointer(json!({"tower": custom, "rotor": "iea15mw"}))
        .contains(&"/inputs/structure/rotor".to_string()));
    assert!(pointer(json!({"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}, "rotor": "nrel5mw"}))
        .contains(&"/inputs/structure/rotor".to_string()));
    assert!(refused(
        "modal",
        &json!({"structure": {"monopile": {"preset": "oc3"}, "rotor": "nrel5mw"}})
    )
    .contains(&"/inputs/structure/rotor".to_string()));
}

/// A user tower carries a user rotor with its RNA: the NREL 5-MW's own AeroDyn files as a user
/// rotor, with the built-in RNA's body as numbers, on the preset's tower parameters, is the
/// preset's answer (mean and σ of the top to 1e-6: the user rotor's steady states are the
/// built-in's to ~1e-10, `rotor::a_user_rotor_from_aerodyn_files_is_the_built_in_rotor`); a
/// heavier RNA lowers the mode, and `modal` carries the user's body. Refused by pointer: a
/// user rotor on a tower without its `rna`, a mass of 0 or past 1e8 kg, a negative inertia,
/// an offset of ±100 m, and a user rotor's own errors under `/inputs/structure/rotor`.
#[test]
fn a_user_tower_carries_a_user_rotor_with_its_rna() {
    let custom = preset_as_custom_tower();
    let b = nrel5mw::rna_body();
    let rna = json!({"mass_kg": b.mass_kg, "cm_downwind_m": b.cm_downwind_m,
        "cm_above_top_m": b.cm_above_top_m, "pitch_inertia_kg_m2": b.pitch_inertia_kg_m2,
        "hub_downwind_m": b.hub_downwind_m, "hub_above_top_m": b.hub_above_top_m});
    let mut rotor = crate::rotor::user_nrel5mw();
    rotor["rna"] = rna.clone();
    let wind = json!({"wind": {"v_ref_m_per_s": 14, "turbulence_class": "B"}});
    let run = |process: &str, structure: Value| {
        run_to_completion(
            process,
            &json!({"structure": structure, "load": wind}),
            &Silent,
        )
        .unwrap()
    };
    let preset = run("analytic", json!({"tower": "nrel5mw-thesis", "mode": 1}));
    let user = run(
        "analytic",
        json!({"tower": custom, "mode": 1, "rotor": rotor}),
    );
    assert_eq!(user["settings"]["aerodynamics"], "rotor");
    for k in ["mean_m", "std_m"] {
        let (a, b) = (g(&user["displacement"][k]), g(&preset["displacement"][k]));
        assert!((a / b - 1.0).abs() < 1e-6, "{k}: {a} vs {b}");
    }
    let f = |d: &Value| g(&d["settings"]["rotor"]["structure"]["frequency_hz"]);
    assert!((f(&user) / f(&preset) - 1.0).abs() < 1e-9);
    let mut heavy = rotor.clone();
    heavy["rna"]["mass_kg"] = json!(1.5 * b.mass_kg);
    let heavier = run(
        "analytic",
        json!({"tower": custom, "mode": 1, "rotor": heavy}),
    );
    assert!(
        f(&heavier) < 0.9 * f(&user),
        "{} vs {}",
        f(&heavier),
        f(&user)
    );
    let modal = |rotor: &Value| {
        run_to_completion(
            "modal",
            &json!({"structure": {"tower": custom, "rotor": rotor}}),
            &Silent,
        )
        .unwrap()
    };
    let f1 = |d: &Value| g(&d["modes"][0]["frequency_hz"]);
    assert!((f1(&modal(&rotor)) / f(&user) - 1.0).abs() < 1e-9);
    // Refusals by pointer, nothing queued.
    let pointers = |rotor: Value| {
        refused(
            "analytic",
            &json!({"structure": {"tower": custom, "rotor": rotor}, "load": wind}),
        )
    };
    let mut bare = rotor.clone();
    bare.as_object_mut().unwrap().remove("rna");
    assert!(pointers(bare).contains(&"/inputs/structure/rotor/rna".to_string()));
    // Each at its limit or one step past it (mass in (0, 1e8] kg, inertia ≥ 0, offsets in
    // (−100, 100) m).
    for (field, value) in [
        ("mass_kg", json!(0)),
        ("mass_kg", json!(1.000001e8)),
        ("pitch_inertia_kg_m2", json!(-1e-9)),
        ("hub_downwind_m", json!(-100)),
        ("cm_above_top_m", json!(100)),
    ] {
        let mut bad = rotor.clone();
        bad["rna"][field] = value;
        let got = pointers(bad);
        assert!(
            got.contains(&format!("/inputs/structure/rotor/rna/{field}")),
            "{field}: {got:?}"
        );
    }
    let mut tip = rotor.clone();
    tip["tip_radius_m"] = json!(1.0);
    assert!(pointers(tip).contains(&"/inputs/structure/rotor/tip_radius_m".to_string()));
}

/// The preset `nrel5mw-thesis`'s parameters as a custom tower.
fn preset_as_custom_tower() -> Value {
    let p = nrel5mw_thesis_tower();
    json!({"height_m": p.height_m, "base_outer_diameter_m": p.base_outer_diameter_m,
        "top_outer_diameter_m": p.top_outer_diameter_m, "base_wall_thickness_m": p.base_wall_thickness_m,
        "top_wall_thickness_m": p.top_wall_thickness_m, "youngs_modulus_pa": p.youngs_modulus_pa,
        "shear_modulus_pa": p.shear_modulus_pa, "density_kg_per_m3": p.density_kg_per_m3,
        "rotor_mass_kg": p.rotor_mass_kg, "nacelle_mass_kg": p.nacelle_mass_kg,
        "damping_ratio": p.damping_ratio, "hub_height_m": p.hub_height_m})
}
