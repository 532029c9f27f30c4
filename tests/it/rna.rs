//! The rotor-nacelle assembly as a rigid body on the tower top, and P-Δ (issue 23, item 3).

use stochtower::model::presets::nrel5mw_thesis_tower;
use stochtower::model::rna::{tower_with_rna, RnaBody, GRAVITY_M_PER_S2};
use stochtower::model::stiffness::{beam_flexibility, beam_flexibility_with_top_rotation};
use stochtower::model::structure::{StiffnessRoute, TowerModel};
use stochtower::model::tower::TowerParams;
use stochtower::rotor::nrel5mw;

/// A uniform tube: the cantilever's closed forms hold.
fn uniform_tower() -> TowerParams {
    TowerParams {
        base_outer_diameter_m: 4.0,
        top_outer_diameter_m: 4.0,
        base_wall_thickness_m: 0.03,
        top_wall_thickness_m: 0.03,
        ..nrel5mw_thesis_tower()
    }
}

/// A point mass at the top: no offset, the thrust at the top, and a rotary inertia of 1 kg·m²
/// (the mass matrix must be definite; the tower's modes see ~10⁻⁹ of it).
fn point_body(mass_kg: f64) -> RnaBody {
    RnaBody {
        mass_kg,
        cm_downwind_m: 0.0,
        cm_above_top_m: 0.0,
        pitch_inertia_kg_m2: 1.0,
        hub_downwind_m: 0.0,
        hub_above_top_m: 0.0,
        thrust_tilt_rad: 0.0,
    }
}

/// The extended flexibility of a uniform cantilever of length L: a top moment gives
/// u(z) = Mz²/(2EI) and θ = ML/EI; a top load θ = PL²/(2EI) (to round-off: EI is constant).
#[test]
fn the_top_rotation_flexibility_is_the_cantilevers_closed_form() {
    let t = uniform_tower();
    let (n, e) = (20, 40);
    let f = beam_flexibility_with_top_rotation(&t, n, e).unwrap();
    let ei = t.youngs_modulus_pa * t.second_moment_m4(0.0);
    let l = t.height_m;
    let plain = beam_flexibility(&t, n, e).unwrap();
    for i in 0..n {
        for j in 0..n {
            assert_eq!(f[(i, j)], plain[(i, j)]);
        }
        let z = l * (i + 1) as f64 / n as f64;
        let want = z * z / (2.0 * ei);
        assert!((f[(i, n)] - want).abs() <= 1e-12 * want, "{i}");
        assert_eq!(f[(i, n)], f[(n, i)]);
    }
    assert!((f[(n, n)] - l / ei).abs() <= 1e-12 * l / ei);
    assert!((f[(n - 1, n - 1)] - l.powi(3) / (3.0 * ei)).abs() <= 1e-12 * l.powi(3) / ei);
}

/// A body with neither offset nor (but a token) rotary inertia, without P-Δ, is the point-mass
/// model: the rotation carries no mass, so condensing it is exact and every frequency is the
/// same (the first five to 1e-5: the token inertia moves the higher modes, whose tops rotate most); the rotation's own mode
/// lies above.
#[test]
fn a_point_body_is_the_point_mass_model() {
    let params = nrel5mw_thesis_tower();
    let point = TowerModel {
        name: "t".into(),
        params: params.clone(),
        dofs: 20,
        stiffness: StiffnessRoute::BeamFe,
        elements: Some(40),
    }
    .analyse()
    .unwrap();
    let rna = tower_with_rna(&params, 20, 40, &point_body(params.top_mass_kg()), false).unwrap();
    assert_eq!(rna.modes.len(), 21);
    for (a, b) in point.modal.modes.iter().zip(&rna.modes).take(5) {
        let rel = (a.frequency_hz - b.frequency_hz).abs() / a.frequency_hz;
        assert!(
            rel < 1e-5,
            "mode {}: {} vs {}",
            a.mode,
            a.frequency_hz,
            b.frequency_hz
        );
        assert!(
            (a.modal_mass_kg - b.modal_mass_kg).abs() < 1e-5 * a.modal_mass_kg,
            "mode {}: {} vs {}",
            a.mode,
            a.modal_mass_kg,
            b.modal_mass_kg
        );
        assert!((b.thrust_participation - b.top()).abs() < 1e-12);
    }
    assert!(rna.modes[20].frequency_hz > rna.modes[19].frequency_hz);
}

/// P-Δ against the beam-column's closed form: a massless uniform cantilever under an axial top
/// load P (k = √(P/EI)) has the lateral tip flexibility (tan kL − kL)/(Pk), which runs from
/// L³/3EI at P → 0 to ∞ at Euler's π²EI/4L². The lumped chords of 20 segments: within 0.3 %
/// at a tenth and at half of the buckling load.
#[test]
fn p_delta_is_the_beam_columns_tip_flexibility() {
    let t = TowerParams {
        density_kg_per_m3: 1e-9,
        rotor_mass_kg: 0.0,
        nacelle_mass_kg: 0.0,
        ..uniform_tower()
    };
    let ei = t.youngs_modulus_pa * t.second_moment_m4(0.0);
    let l = t.height_m;
    let euler = std::f64::consts::PI.powi(2) * ei / (4.0 * l * l);
    for share in [0.1, 0.5] {
        let p = share * euler;
        let body = point_body(p / GRAVITY_M_PER_S2);
        let with = tower_with_rna(&t, 20, 40, &body, true).unwrap();
        let k = (p / ei).sqrt();
        let want = ((k * l).tan() - k * l) / (p * k);
        let rel = with.top_flexibility_m_per_n / want - 1.0;
        assert!(rel.abs() < 3e-3, "P/Pcr {share}: {rel}");
        let without = tower_with_rna(&t, 20, 40, &body, false).unwrap();
        let plain = l.powi(3) / (3.0 * ei);
        assert!((without.top_flexibility_m_per_n / plain - 1.0).abs() < 1e-9);
    }
}

/// The NREL 5-MW RNA from ElastoDyn's figures: 349.4 t (the thesis lumps 350 t), its centre of
/// mass 0.41 m upwind and 1.97 m above the yaw bearing, the apex 5.00 m upwind and 2.40 m up
/// (hub height 90.0 m on the 87.6 m tower), the thrust 5° down going downwind.
#[test]
fn the_nrel5mw_rna_is_elastodyns() {
    let b = nrel5mw::rna_body();
    assert!((b.mass_kg - 349_389.8).abs() < 1.0, "{}", b.mass_kg);
    assert!(
        (b.hub_downwind_m + 5.0000).abs() < 1e-3,
        "{}",
        b.hub_downwind_m
    );
    assert!(
        (b.hub_above_top_m - 2.4000).abs() < 1e-3,
        "{}",
        b.hub_above_top_m
    );
    assert!((b.thrust_tilt_rad - 5f64.to_radians()).abs() < 1e-12);
    // Hand sums: hub 56 780 kg at (−5.000, 2.400), blades 52 609.8 kg 0.966 m further up
    // the shaft, nacelle 240 000 kg at (1.9, 1.75).
    let blades = (
        -5.0 - 0.9662 * 5f64.to_radians().cos(),
        2.4 + 0.9662 * 5f64.to_radians().sin(),
    );
    let xc = (56_780.0 * -5.0 + 52_609.842 * blades.0 + 240_000.0 * 1.9) / b.mass_kg;
    let zc = (56_780.0 * 2.4 + 52_609.842 * blades.1 + 240_000.0 * 1.75) / b.mass_kg;
    assert!(
        (b.cm_downwind_m - xc).abs() < 2e-3,
        "{} vs {xc}",
        b.cm_downwind_m
    );
    assert!(
        (b.cm_above_top_m - zc).abs() < 2e-3,
        "{} vs {zc}",
        b.cm_above_top_m
    );
    // Nodding inertia: half the rotor's 38.68e6 about the shaft plus the parts' offsets.
    assert!(b.pitch_inertia_kg_m2 > 0.5 * 38_677_040.6 + 4.0e6);
    assert!(b.pitch_inertia_kg_m2 < 0.5 * 38_677_040.6 + 6.0e6);
}

/// The thesis tower's first fore-aft mode with the NREL 5-MW RNA: the body (its centre of mass
/// 2 m above the top, its nodding inertia) and the weights' P-Δ each lower it from the
/// point-mass 0.336 Hz, to 0.316 Hz. Published for the full system (Jonkman et al. 2009, table
/// 9-1): FAST 0.3240 Hz, ADAMS 0.3195 Hz, both with flexible blades, which lower the tower's
/// mode further; FAST's tower is two assumed shapes (a Rayleigh–Ritz upper bound), ADAMS's
/// finely discretised. The rigid RNA lands 2.5 % below FAST and 1.1 % below ADAMS: nothing
/// tuned, the test pins those bounds.
#[test]
fn the_rna_and_p_delta_lower_the_first_mode_towards_elastodyns() {
    let params = nrel5mw_thesis_tower();
    let body = nrel5mw::rna_body();
    let point = TowerModel {
        name: "t".into(),
        params: params.clone(),
        dofs: 20,
        stiffness: StiffnessRoute::BeamFe,
        elements: Some(40),
    }
    .analyse()
    .unwrap();
    let f_point = point.modal.modes[0].frequency_hz;
    let rigid = tower_with_rna(&params, 20, 40, &body, false).unwrap();
    let full = tower_with_rna(&params, 20, 40, &body, true).unwrap();
    let (f_rigid, f_full) = (rigid.modes[0].frequency_hz, full.modes[0].frequency_hz);
    println!(
        "f1 point mass {f_point:.4} Hz, rigid RNA {f_rigid:.4}, with P-Δ {f_full:.4}; f2 {:.4} / {:.4} / {:.4}",
        point.modal.modes[1].frequency_hz, rigid.modes[1].frequency_hz, full.modes[1].frequency_hz
    );
    assert!((f_point - 0.336).abs() < 0.002, "{f_point}");
    assert!(f_rigid < f_point && f_full < f_rigid);
    assert!(f_full < 0.3240 && f_full > 0.3240 * 0.97, "{f_full}");
    assert!((f_full / 0.3195 - 1.0).abs() < 0.015, "{f_full}");
    let m = &full.modes[0];
    assert!((m.top() - 1.0).abs() < 1e-12);
    // The hub moves further than the top (the top rotates downwind with it).
    assert!(m.top_rotation_rad > 0.0 && m.thrust_participation > 1.0);
}

/// The sections under the rotor, by statics in the deformed configuration. The mean base
/// moment from the beam's elastic forces is the thrust's moment about the base (its horizontal
/// part at the hub's height, its vertical part at the hub's offset), the overhung weight's, and
/// every weight times its static sway (P-Δ: Σ g mᵢ ūᵢ, the RNA's at its centre of mass); the
/// fluctuation is the mode's: its inertial forces' moment plus its own P-Δ, times the modal
/// coordinate, σ_top / φ_top.
#[test]
fn the_rotors_sections_are_the_deformed_towers_statics() {
    use serde_json::json;
    use stochtower::model::sections::Section;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    let params = nrel5mw_thesis_tower();
    let body = nrel5mw::rna_body();
    let tower = tower_with_rna(&params, 20, 40, &body, true).unwrap();
    let lumped = params.discretise(20);
    let mut masses = lumped.lumped_masses_kg.clone();
    masses[19] -= params.top_mass_kg();
    let h = params.height_m;
    let g = GRAVITY_M_PER_S2;
    for v in [8.0, 12.0, 20.0] {
        let doc = run_to_completion(
            "analytic",
            &json!({"structure": {"tower": "nrel5mw-thesis", "modes": [1]}, "load": {"wind": {"v_ref_m_per_s": v}},
                    "sections": {"heights_m": [0.0, 87.6]}, "fatigue": {"sn_curve": "dnv-d"}}),
            &Silent,
        )
        .unwrap();
        assert_eq!(doc["settings"]["aerodynamics"], "rotor");
        assert_eq!(doc["settings"]["sections"]["modes"], json!([1]));
        // The mean thrust: the steady curve's mean over the slow wind.
        let thrust = doc["settings"]["rotor"]["equivalent_linearisation"]["mean_thrust_n"]
            .as_f64()
            .unwrap();
        let q = tower.static_response(thrust).unwrap();
        let (s, c) = body.thrust_tilt_rad.sin_cos();
        let theta = q[20];
        let external = thrust * c * (h + body.hub_above_top_m)
            + thrust * s * body.hub_downwind_m
            + body.mass_kg * g * body.cm_downwind_m;
        let sway: f64 = (0..20).map(|i| g * masses[i] * q[i]).sum::<f64>()
            + body.mass_kg * g * (q[19] + body.cm_above_top_m * theta);
        let base = &doc["sections"][0];
        let mean = base["moment"]["mean_n_m"].as_f64().unwrap();
        let want = external + sway;
        assert!(
            (mean / want - 1.0).abs() < 1e-9,
            "V {v}: {mean} against {want}"
        );
        assert!(
            sway > 0.01 * external && sway < 0.05 * external,
            "V {v}: {sway}"
        );
        // The top section carries the thrust's lever above it and the weight off its axis,
        // displaced by the top's rotation.
        let at_top = doc["sections"][1]["moment"]["mean_n_m"].as_f64().unwrap();
        let want_top = thrust * (c * body.hub_above_top_m + s * body.hub_downwind_m)
            + body.mass_kg * g * (body.cm_downwind_m + body.cm_above_top_m * theta);
        assert!(
            (at_top / want_top - 1.0).abs() < 1e-9,
            "V {v}: {at_top} against {want_top}"
        );
        // The mode's base moment per unit coordinate from its inertial forces (K φ = ω² M φ +
        // K_g φ): the tower's lumped masses, the body's (uₙ, θ) forces at the top, its P-Δ.
        let m = &tower.modes[0];
        let w2 = m.angular_frequency_rad_per_s.powi(2);
        let (phi, th) = (&m.shape, m.top_rotation_rad);
        let zc = body.cm_above_top_m;
        let f_u = body.mass_kg * (phi[19] + zc * th);
        let f_t = body.mass_kg * zc * phi[19]
            + (body.mass_kg * (zc * zc + body.cm_downwind_m.powi(2)) + body.pitch_inertia_kg_m2)
                * th;
        let inertial = w2
            * ((0..20)
                .map(|i| masses[i] * phi[i] * lumped.heights_m[i])
                .sum::<f64>()
                + f_u * h
                + f_t);
        let p_delta = (0..20).map(|i| g * masses[i] * phi[i]).sum::<f64>()
            + body.mass_kg * g * (phi[19] + zc * th);
        let per_top = (inertial + p_delta) / m.top();
        let std = base["moment"]["std_n_m"].as_f64().unwrap();
        let top_std = doc["displacement"]["std_m"].as_f64().unwrap();
        assert!(
            (std / (per_top * top_std) - 1.0).abs() < 1e-6,
            "V {v}: {std} against {}",
            per_top * top_std
        );
        // The stress is the moment's over the section modulus.
        let sec = Section::of(&params, 0.0);
        assert!(
            (base["stress"]["std_mpa"].as_f64().unwrap() - sec.stress_mpa(std)).abs()
                < 1e-9 * sec.stress_mpa(std)
        );
        assert!(
            base["fatigue"]["damage_per_hour"]["dirlik"]
                .as_f64()
                .unwrap()
                > 0.0
        );
    }
}

/// Superposed modes under the rotor couple through the hub: the receptances of the closed
/// form η_n = (p_n/d_n) F / (1 + iωT_u Σ p_m²/d_m) are the full modal system's
/// (diag d_n + iωT_u p pᵀ) η = p F solved directly (to 1e-12 at the first three modes'
/// frequencies and between); one mode is the single-mode hub response (λ₀, λ₂ to 1e-6); the
/// cross moments' pair integrals combine to a direct adaptive integral of Σ c_n η_n's PSD
/// (1e-5) for the top and the base's moment shapes; and all the modes at ω → 0 are the tower's
/// statics (the base's and a mid section's moment per newton of thrust, 1e-6).
#[test]
fn superposed_modes_under_the_rotor_couple_through_the_hub() {
    use nalgebra::{DMatrix, DVector};
    use realfft::num_complex::Complex64;
    use stochtower::model::quadrature::{integrate, QuadratureConfig, Upper};
    use stochtower::rotor::response::{
        coupled_cross_moments, coupled_output_psd, coupled_receptances, hub_response,
    };
    use stochtower::rotor::LinearTurbine;
    use stochtower::study::turbine::tower_mode;
    let params = nrel5mw_thesis_tower();
    let body = nrel5mw::rna_body();
    let tower = tower_with_rna(&params, 20, 40, &body, true).unwrap();
    let modes: Vec<_> = tower.modes[..3].iter().map(tower_mode).collect();
    let turbine = nrel5mw::turbine();
    for v in [8.0, 18.0] {
        let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
        for w in [
            0.3,
            2.0,
            2.0 * std::f64::consts::PI * tower.modes[1].frequency_hz,
            12.0,
        ] {
            let s = Complex64::new(0.0, w);
            let n = modes.len();
            let t = lin.thrust_per_wind(w);
            let d = DMatrix::from_fn(n, n, |i, j| {
                let m = &modes[i];
                let diag = if i == j {
                    Complex64::new(
                        m.modal_stiffness_n_per_m - m.modal_mass_kg * w * w,
                        w * m.modal_damping_kg_per_s,
                    )
                } else {
                    Complex64::new(0.0, 0.0)
                };
                diag + s * t * m.participation * modes[j].participation
            });
            let p = DVector::from_fn(n, |i, _| Complex64::new(modes[i].participation, 0.0));
            let direct = d.lu().solve(&p).unwrap();
            let closed = coupled_receptances(&lin, &modes, w);
            for (a, b) in closed.iter().zip(direct.iter()) {
                assert!(
                    (a - b).norm() <= 1e-12 * b.norm(),
                    "V {v}, ω {w}: {a} against {b}"
                );
            }
        }
        let (kaimal, wind) = class_b_rotor_wind(&lin, v);
        let psd = |f: f64| kaimal.psd_per_hz(f);
        let config = QuadratureConfig {
            relative_tolerance: 1e-8,
            ..QuadratureConfig::default()
        };
        // One mode: the hub response's moments.
        let one = coupled_cross_moments(&lin, &wind, psd, &modes[..1], config).unwrap();
        let hub = hub_response(&lin, &wind, psd, &modes[0], config).unwrap();
        let top2 = modes[0].output.powi(2);
        assert!((one.lambda[0][0] * top2 / hub.std_m.powi(2) - 1.0).abs() < 1e-6);
        assert!((one.lambda[2][0] * top2 / hub.std_m_per_s.powi(2) - 1.0).abs() < 1e-6);
        // Three: the combination against a direct integral of its PSD.
        let all = coupled_cross_moments(&lin, &wind, psd, &modes, config).unwrap();
        let base: Vec<f64> = (0..3).map(|i| tower.modal_moment_n_m(i, 0.0)).collect();
        let tops: Vec<f64> = modes.iter().map(|m| m.output).collect();
        let mut points = vec![0.0];
        for m in &modes {
            let wn = m.natural_frequency_rad_per_s();
            points.extend([0.9, 0.97, 1.0, 1.03, 1.1].map(|k| k * wn));
        }
        let bp = 3.0 * lin.steady.rotor_speed_rad_per_s;
        points.extend((1..=4).map(|k| k as f64 * bp));
        points.sort_by(f64::total_cmp);
        for c in [&base, &tops] {
            let direct = integrate(
                |w| coupled_output_psd(&lin, &wind, psd, &modes, c, w),
                &points,
                Upper::Infinity,
                config,
            )
            .unwrap()
            .value;
            let [l0, ..] = all.combine(c);
            assert!(
                (l0 / direct - 1.0).abs() < 1e-5,
                "V {v}: {l0} against {direct}"
            );
        }
        // All the modes at ω → 0 are the statics: Σ c_n p_n / K̃_n is the base moment per
        // newton of thrust (the rotor's feedback iωT_u G vanishes there).
        if v == 8.0 {
            let every: Vec<_> = tower.modes.iter().map(tower_mode).collect();
            let h = coupled_receptances(&lin, &every, 0.0);
            for z in [0.0, 50.0] {
                let modal: f64 = h
                    .iter()
                    .enumerate()
                    .map(|(i, h)| h.re * tower.modal_moment_n_m(i, z))
                    .sum();
                let unit = 1e6;
                let (q1, q0) = (
                    tower.static_response(unit).unwrap(),
                    tower.static_response(0.0).unwrap(),
                );
                let statics = (tower.moment_n_m(&q1, z) - tower.moment_n_m(&q0, z)) / unit;
                assert!(
                    (modal / statics - 1.0).abs() < 1e-6,
                    "z {z}: {modal} against {statics}"
                );
            }
        }
    }
}

/// `analytic` under the rotor superposes the sections' modes (1–3 by default, as the thesis'
/// model): the settings say so, no warning; the means are the statics' whatever the modes; the
/// modes move each section's σ a little (by more than 1e-4, under 10 %: mode 1 carries the
/// tower), and the base's σ of modes 1–3 is the engine's coupled cross moments of the moment
/// shapes at the case's equivalent linearisation (1e-6).
#[test]
fn analytic_superposes_the_modes_under_the_rotor() {
    use serde_json::json;
    use stochtower::model::quadrature::QuadratureConfig;
    use stochtower::model::sections::Section;
    use stochtower::observe::Silent;
    use stochtower::processes::run_to_completion;
    use stochtower::rotor::response::coupled_cross_moments;
    use stochtower::rotor::LinearTurbine;
    use stochtower::study::turbine::tower_mode;
    let v = 18.0;
    let run = |modes: serde_json::Value| {
        let mut structure = json!({"tower": "nrel5mw-thesis"});
        if !modes.is_null() {
            structure["modes"] = modes;
        }
        run_to_completion(
            "analytic",
            &json!({"structure": structure, "load": {"wind": {"v_ref_m_per_s": v}},
                    "sections": {"heights_m": [0.0, 50.0]}}),
            &Silent,
        )
        .unwrap()
    };
    let default = run(serde_json::Value::Null);
    let one = run(json!([1]));
    assert_eq!(default["settings"]["aerodynamics"], "rotor");
    assert_eq!(default["settings"]["sections"]["modes"], json!([1, 2, 3]));
    assert!(
        default["warnings"].as_array().is_none_or(|w| w.is_empty()),
        "{}",
        default["warnings"]
    );
    let std = |doc: &serde_json::Value, k: usize| {
        doc["sections"][k]["stress"]["std_mpa"].as_f64().unwrap()
    };
    for k in 0..2 {
        let change = (std(&default, k) / std(&one, k) - 1.0).abs();
        assert!(change > 1e-4 && change < 0.1, "section {k}: {change}");
        assert_eq!(
            default["sections"][k]["stress"]["mean_mpa"],
            one["sections"][k]["stress"]["mean_mpa"]
        );
    }
    // The engine's answer for the base.
    let params = nrel5mw_thesis_tower();
    let tower = tower_with_rna(&params, 20, 40, &nrel5mw::rna_body(), true).unwrap();
    let modes: Vec<_> = tower.modes[..3].iter().map(tower_mode).collect();
    let turbine = nrel5mw::turbine();
    let lin = LinearTurbine::at(turbine, v, 0.0).unwrap();
    let (kaimal, wind) = class_b_rotor_wind(&lin, v);
    let curve = stochtower::rotor::equivalent::SteadyThrustCurve::of(turbine).unwrap();
    let (lin, _) =
        stochtower::rotor::equivalent::equivalent(&lin, &wind, |f| kaimal.psd_per_hz(f), &curve)
            .unwrap();
    let config = QuadratureConfig {
        relative_tolerance: stochtower::study::analytic::ROTOR_RELATIVE_TOLERANCE,
        ..QuadratureConfig::default()
    };
    let cross =
        coupled_cross_moments(&lin, &wind, |f| kaimal.psd_per_hz(f), &modes, config).unwrap();
    let section = Section::of(&params, 0.0);
    let c: Vec<f64> = (0..3)
        .map(|i| section.stress_mpa(tower.modal_moment_n_m(i, 0.0)))
        .collect();
    let want = cross.combine(&c)[0].sqrt();
    assert!(
        (std(&default, 0) / want - 1.0).abs() < 1e-6,
        "{} against {want}",
        std(&default, 0)
    );
}

/// The class-B Kaimal spectrum at the hub and the wind the NREL 5-MW's rotor sees at `lin`'s
/// operating point (mean `v`, the blade harmonics to 12P), as the routes build them.
fn class_b_rotor_wind(
    lin: &stochtower::rotor::LinearTurbine,
    v: f64,
) -> (
    stochtower::model::spectra::Kaimal,
    stochtower::rotor::turbulence::RotorWind,
) {
    use stochtower::model::spectra::{kaimal_length_scale_m, Kaimal, TurbulenceClass};
    let lc = kaimal_length_scale_m(90.55);
    let kaimal = Kaimal {
        mean_speed_m_per_s: v,
        sigma_v_m_per_s: TurbulenceClass::B.sigma_v_m_per_s(v),
        length_scale_m: lc,
    };
    let wind = stochtower::rotor::turbulence::RotorWind {
        radius_m: nrel5mw::turbine().rotor.tip_radius_m,
        blades: 3,
        rotor_speed_rad_per_s: lin.steady.rotor_speed_rad_per_s,
        mean_wind_m_per_s: v,
        coherence_length_m: lc,
        harmonics: 4,
    };
    (kaimal, wind)
}
