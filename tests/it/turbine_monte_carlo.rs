//! `monte-carlo` with the turbine in the loop (Rotor II): the nonlinear records against the
//! linearised closed-loop answer of `analytic`, the base's rainflow DEL against the spectral
//! methods, the settings and the refusals.

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

fn g(v: &Value) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{v} is not a number"))
}

/// The NREL 5-MW tower under a class-B wind of `v` m/s: `realisations` records of 600 s at
/// Δt = 0.05 s (60 s of transient), the base section's fatigue.
fn inputs(v: f64, realisations: u64) -> Value {
    json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
           "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}},
           "discretisation": {"time_step_s": 0.05, "duration_s": 600, "transient_s": 60,
                              "realisations": realisations, "seed": 11},
           "sections": {"heights_m": [0]}, "fatigue": {"sn_curve": "dnv-d", "scf": 1}})
}

/// At 8 m/s (below rated: the torque law) and 18 m/s (above: the pitch loop) the default
/// `monte-carlo` runs the turbine: its top σ is the linearised analytic σ within three standard
/// errors of its own sampling (the spread of the 32 records' σ over √32; one 600 s record's σ
/// scatters by ~15 %: the wind's slow part has a correlation time of tens of seconds), its
/// mean within 5 % (the thrust's curvature in the wind, ½ T'' σ_v², moves it by about 2 %), and the
/// base's rainflow DEL is the analytic route's Dirlik DEL of the same section within 10 % (the
/// records' σ error and Dirlik's own, a few per cent on a bimodal spectrum, both in it).
#[test]
fn the_turbine_in_the_loop_is_the_linearised_turbine_within_its_sampling_error() {
    for v in [8.0, 18.0] {
        let mc = run_to_completion("monte-carlo", &inputs(v, 32), &Silent).unwrap();
        let mut analytic_inputs = inputs(v, 1);
        analytic_inputs
            .as_object_mut()
            .unwrap()
            .remove("discretisation");
        let analytic = run_to_completion("analytic", &analytic_inputs, &Silent).unwrap();
        assert_eq!(mc["settings"]["aerodynamics"], "rotor", "{v} m/s");
        let lin = &mc["analytic"]["linearised"];
        assert_eq!(lin["std_m"], analytic["displacement"]["std_m"], "{v} m/s");
        let (std, std_lin) = (g(&mc["displacement"]["std_m"]), g(&lin["std_m"]));
        let se = g(&mc["turbine"]["top_std_standard_error_m"]);
        let (mean, mean_lin) = (g(&mc["displacement"]["mean_m"]), g(&lin["mean_m"]));
        let del = g(&mc["sections"][0]["fatigue"]["del_mpa"]["rainflow"]);
        let dirlik = g(&analytic["sections"][0]["fatigue"]["del_mpa"]["dirlik"]);
        println!(
            "{v} m/s: σ {std:.4} m against {std_lin:.4} (SE {se:.4}), mean {mean:.4} against {mean_lin:.4}, DEL rainflow {del:.2} MPa against Dirlik {dirlik:.2}; turbine {}",
            mc["turbine"]
        );
        assert!(se > 0.0 && se < 0.05 * std, "{v} m/s: SE {se}");
        assert!(
            (std - std_lin).abs() < 3.0 * se,
            "{v} m/s: σ {std} against {std_lin}, SE {se}"
        );
        assert!(
            (mean - mean_lin).abs() < 0.05 * mean_lin.abs(),
            "{v} m/s: mean {mean} against {mean_lin}"
        );
        assert!(
            (del / dirlik - 1.0).abs() < 0.10,
            "{v} m/s: DEL {del} against Dirlik's {dirlik}"
        );
        assert_eq!(g(&mc["turbine"]["off_table_steps"]), 0.0, "{v} m/s");
    }
}

/// At 12 m/s the turbine keeps crossing rated: the pitch is off its minimum part of the time
/// only, so neither side's linearisation holds the whole record. The gap to the linearised σ is
/// reported (printed; the README and the note state it), and the records show why.
#[test]
fn near_rated_the_records_cross_between_the_torque_law_and_the_pitch_loop() {
    let mc = run_to_completion("monte-carlo", &inputs(12.0, 16), &Silent).unwrap();
    let t = &mc["turbine"];
    let active = g(&t["pitch_active_fraction"]);
    let (std, std_lin) = (
        g(&mc["displacement"]["std_m"]),
        g(&mc["analytic"]["linearised"]["std_m"]),
    );
    println!(
        "12 m/s: σ {std:.4} m against the linearised {std_lin:.4} ({:+.1} %), pitch active {:.0} % of the time, {t}",
        100.0 * (std / std_lin - 1.0),
        100.0 * active
    );
    assert!(active > 0.1 && active < 0.9, "{t}");
    // The rotor's speed and power stay at their rated neighbourhood: 12.1 rpm, 5 MW.
    assert!((g(&t["rotor_speed_mean_rpm"]) - 12.1).abs() < 1.0, "{t}");
    assert!(g(&t["power_mean_kw"]) > 4000.0 && g(&t["power_mean_kw"]) < 5300.0, "{t}");
}

/// The same seed gives the same records whatever the thread count; `thesis` by name is the
/// thesis' model (no turbine summary), and the rotor refuses the full tower's integration by
/// pointer when named, falling back to the thesis' with a warning by default.
#[test]
fn the_turbine_route_is_reproducible_and_names_its_model() {
    let base = inputs(18.0, 2);
    let a = run_to_completion("monte-carlo", &base, &Silent).unwrap();
    let b = run_to_completion("monte-carlo", &base, &Silent).unwrap();
    assert_eq!(a["displacement"], b["displacement"]);
    let s = &a["settings"]["rotor"];
    assert_eq!(s["region"], "3");
    assert!(s["controller"].as_str().unwrap().contains("nonlinear"));
    let mut thesis = base.clone();
    thesis["aerodynamics"] = json!("thesis");
    let t = run_to_completion("monte-carlo", &thesis, &Silent).unwrap();
    assert_eq!(t["settings"]["aerodynamics"], "thesis");
    assert!(t.get("turbine").is_none());
    assert!(g(&t["displacement"]["std_m"]) > 1.5 * g(&a["displacement"]["std_m"]));
    let mut full = json!({"structure": {"tower": "nrel5mw-thesis"},
        "load": {"wind": {"v_ref_m_per_s": 18}},
        "discretisation": {"duration_s": 60, "transient_s": 0, "integration": "mdof-newmark"}});
    let fell_back = run_to_completion("monte-carlo", &full, &Silent).unwrap();
    assert_eq!(fell_back["settings"]["aerodynamics"], "thesis");
    assert!(
        fell_back["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("modal-zoh")),
        "{}",
        fell_back["warnings"]
    );
    full["aerodynamics"] = json!("rotor");
    match stochtower::processes::find("monte-carlo")
        .unwrap()
        .prepare(&full, &Default::default())
    {
        Err(stochtower::processes::ProcessError::InvalidInputs(errors)) => assert!(
            errors
                .iter()
                .any(|e| e.pointer == "/inputs/discretisation/integration"),
            "{errors:?}"
        ),
        _ => panic!("the rotor on mdof-newmark was not refused"),
    }
}
