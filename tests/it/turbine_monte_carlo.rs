//! `monte-carlo` with the turbine in the loop (Rotor II): the nonlinear records against the
//! linearised closed-loop answer of `analytic`, the base's rainflow DEL against the spectral
//! methods, the settings and the refusals.

use serde_json::{json, Value};
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;

fn g(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("{v} is not a number"))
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

/// The records' σ against the linearised turbine's on the frequencies they hold
/// (`on_the_records_frequencies`): the stationary σ of `analytic` adds the effective wind
/// slower than a 660 s record (16 % of a point Kaimal's variance at 10 m/s), which the tower
/// follows quasi-statically and no record holds — 11 % of the top's σ at 6 m/s, 2 % at 18.
fn records_and_linear(mc: &Value) -> (f64, f64, f64, f64, f64) {
    let rec = &mc["analytic"]["on_the_records_frequencies"];
    (
        g(&mc["displacement"]["std_m"]),
        g(&rec["std_m"]),
        g(&mc["turbine"]["top_std_standard_error_m"]),
        g(&mc["velocity"]["std_m_per_s"]),
        g(&rec["std_m_per_s"]),
    )
}

/// At small turbulence (σ_v = 0.1 m/s, the class-B spectrum's shape) the turbine in the loop
/// is the linearised one: at 6 m/s (the torque law's region 1½), 10 m/s (region 2) and 18 m/s
/// (the pitch loop) the records' σ of displacement and velocity are the linear σ on their
/// frequencies within three standard errors plus 1.5 % — the time domain's transfer sits
/// 0.5–1.4 % under the linear one from 0.05 to 3 rad/s
/// (`rotor_time_domain::the_simulation_at_small_amplitude_is_the_linearised_turbine`: the
/// table's cubic partials and the controller's step). Not 8 m/s: its steady state sits
/// 0.07 rpm (generator) under the corner of regions 1½ and 2, so any fluctuation meets both
/// slopes of the torque law and the one-sided linearisation misses by 4.5 % (below).
#[test]
fn at_small_turbulence_the_turbine_in_the_loop_is_the_linearised_turbine() {
    let mut held_before = 0.0;
    for v in [6.0, 10.0, 18.0] {
        let mut i = inputs(v, 32);
        i["load"]["wind"] = json!({"v_ref_m_per_s": v, "sigma_v_m_per_s": 0.1});
        let mc = run_to_completion("monte-carlo", &i, &Silent).unwrap();
        assert_eq!(mc["settings"]["aerodynamics"], "rotor", "{v} m/s");
        let (std, std_lin, se, vel, vel_lin) = records_and_linear(&mc);
        let held = g(&mc["analytic"]["wind_variance_held"]);
        println!("{v} m/s, σ_v 0.1: σ {std:.6} against {std_lin:.6} (SE {se:.6}), velocity {vel:.6} against {vel_lin:.6}, wind variance held {held:.4}");
        assert!(
            (std - std_lin).abs() < 3.0 * se + 0.015 * std_lin,
            "{v} m/s: σ {std} against {std_lin}, SE {se}"
        );
        assert!(
            (vel / vel_lin - 1.0).abs() < 0.015 + 3.0 * se / std,
            "{v} m/s: velocity σ {vel} against {vel_lin}"
        );
        // The records' 660 s hold the more of the effective wind's variance the faster the wind
        // (Kaimal's corner frequency V/(6L) rises with V): 76 %, 85 %, 91 %; under 70 % the
        // route warns.
        assert!(
            held > 0.7 && held < 1.0 && held > held_before,
            "{v} m/s: {held}"
        );
        held_before = held;
        // The stationary σ holds the slow wind besides: it is the larger.
        assert!(
            g(&mc["analytic"]["linearised"]["std_m"]) > std_lin,
            "{v} m/s"
        );
    }
}

/// At class-B turbulence, 8 m/s (below rated: the torque law) and 18 m/s (above: the pitch
/// loop), the default `monte-carlo` runs the turbine, nonlinear. The resonant part is linear:
/// the velocity's σ is the linear one on the records' frequencies within 3 %. The
/// displacement's σ: the quasi-static thrust of the slow wind is nonlinear at σ_v of 1.8–2.3
/// m/s (at 18 m/s the steady slope, −16.5 kN/(m/s), is the difference of ∂T/∂V's 74 and the
/// pitch's −91, both of which move by tens of per cent over the pitch's swing; at 8 m/s the
/// speed crosses between the torque law's region 1½ and 2), which the equivalent linearisation
/// (`rotor::equivalent`) carries: within 5 % of the records' (tangent linearisation: +6 % and
/// +9 %; equivalent: −1.8 % and +1.8 % measured). The mean within 2 % (the steady curve's mean
/// over the slow wind), the base's rainflow DEL within 10 % of the analytic route's Dirlik DEL
/// (Dirlik's own error on a bimodal spectrum in it).
#[test]
fn the_turbine_in_the_loop_against_the_linearised_turbine_at_class_b() {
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
        let (std, std_rec, se, vel, vel_rec) = records_and_linear(&mc);
        let (mean, mean_lin) = (g(&mc["displacement"]["mean_m"]), g(&lin["mean_m"]));
        let del = g(&mc["sections"][0]["fatigue"]["del_mpa"]["rainflow"]);
        let dirlik = g(&analytic["sections"][0]["fatigue"]["del_mpa"]["dirlik"]);
        println!(
            "{v} m/s: σ {std:.4} m against {std_rec:.4} on the records' frequencies (SE {se:.4}; stationary {:.4}), velocity {vel:.4} against {vel_rec:.4}, mean {mean:.4} against {mean_lin:.4}, DEL rainflow {del:.2} MPa against Dirlik {dirlik:.2}; turbine {}",
            g(&lin["std_m"]),
            mc["turbine"]
        );
        assert!(se > 0.0 && se < 0.05 * std, "{v} m/s: SE {se}");
        assert!(
            (vel / vel_rec - 1.0).abs() < 0.03,
            "{v} m/s: velocity σ {vel} against {vel_rec}"
        );
        let gap = std / std_rec;
        assert!(
            (gap - 1.0).abs() < 0.05,
            "{v} m/s: σ {std} against {std_rec}, SE {se}"
        );
        assert!(
            (mean - mean_lin).abs() < 0.02 * mean_lin.abs(),
            "{v} m/s: mean {mean} against {mean_lin}"
        );
        assert!(
            (del / dirlik - 1.0).abs() < 0.10,
            "{v} m/s: DEL {del} against Dirlik's {dirlik}"
        );
        assert_eq!(g(&mc["turbine"]["off_table_steps"]), 0.0, "{v} m/s");
    }
}

/// At 11 and 12 m/s the turbine keeps crossing rated: the pitch is off its minimum part of the
/// time only, so neither side's tangent holds the whole record (at 12 m/s the tangent, the
/// pitch loop's steady slope −136 kN/(m/s), put the linear σ at 2.2× the records'). The
/// equivalent linearisation averages the steady curve's slope over the slow wind (K₁ = 18.7 and
/// −27.4 kN/(m/s)) and forces the tower with what the line leaves: the records' σ is the
/// equivalent linear σ on their frequencies within 20 % (+13.6 % and +5.7 % measured with 32
/// realisations; a statistical linearisation keeps the variance of the line's residual, not its
/// timing), the mean within 3 % (the steady curve's mean over the slow wind, 12 % under the
/// peak's at 11 m/s). The records show why: the pitch active part of the time.
#[test]
fn near_rated_the_records_cross_between_the_torque_law_and_the_pitch_loop() {
    for v in [11.0, 12.0] {
        let mc = run_to_completion("monte-carlo", &inputs(v, 16), &Silent).unwrap();
        let (std, std_rec, se, _, _) = records_and_linear(&mc);
        let (mean, mean_lin) = (
            g(&mc["displacement"]["mean_m"]),
            g(&mc["analytic"]["linearised"]["mean_m"]),
        );
        let t = &mc["turbine"];
        println!(
            "{v} m/s: σ {std:.4} m against the equivalent linear {std_rec:.4} on the records' frequencies ({:+.1} %, SE {se:.4}), mean {mean:.4} against {mean_lin:.4}, pitch active {:.0} % of the time",
            100.0 * (std / std_rec - 1.0),
            100.0 * g(&t["pitch_active_fraction"])
        );
        assert!(
            (std / std_rec - 1.0).abs() < 0.2,
            "{v} m/s: {std} against {std_rec}"
        );
        assert!(
            (mean / mean_lin - 1.0).abs() < 0.03,
            "{v} m/s: {mean} against {mean_lin}"
        );
    }
    let mc = run_to_completion("monte-carlo", &inputs(12.0, 16), &Silent).unwrap();
    let t = &mc["turbine"];
    let active = g(&t["pitch_active_fraction"]);
    assert!(active > 0.1 && active < 0.9, "{t}");
    // The rotor's speed and power stay at their rated neighbourhood: 12.1 rpm, 5 MW.
    assert!((g(&t["rotor_speed_mean_rpm"]) - 12.1).abs() < 1.0, "{t}");
    assert!(
        g(&t["power_mean_kw"]) > 4000.0 && g(&t["power_mean_kw"]) < 5300.0,
        "{t}"
    );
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

/// The lifetime's `monte-carlo` method runs the turbine by default: each case is the
/// `monte-carlo` route's answer to the same case (its seed + k, the same records), so the
/// case's base damage rate equals that route's exactly, its top σ within the density
/// estimate's smoothing; the settings say which ran.
#[test]
fn the_lifetimes_monte_carlo_runs_the_turbine_case_by_case() {
    let cases = [8.0, 18.0];
    let life = run_to_completion(
        "lifetime",
        &json!({"structure": {"tower": "nrel5mw-thesis"},
                "load_cases": cases.iter().map(|v| json!({"v_ref_m_per_s": v, "turbulence_class": "B"})).collect::<Vec<_>>(),
                "method": "monte-carlo",
                "discretisation": {"duration_s": 300, "realisations": 2, "seed": 5},
                "sections": {"heights_m": [0]}, "fatigue": {"sn_curve": "dnv-d", "scf": 1}}),
        &Silent,
    )
    .unwrap();
    assert_eq!(life["settings"]["aerodynamics"], "rotor");
    assert!(life["settings"]["rotor"]["cases"]
        .as_str()
        .unwrap()
        .contains("monte-carlo"));
    for (k, v) in cases.iter().enumerate() {
        let mc = run_to_completion(
            "monte-carlo",
            &json!({"structure": {"tower": "nrel5mw-thesis"},
                    "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}},
                    "discretisation": {"duration_s": 300, "realisations": 2, "seed": 5 + k as u64},
                    "sections": {"heights_m": [0]}, "fatigue": {"sn_curve": "dnv-d", "scf": 1}}),
            &Silent,
        )
        .unwrap();
        assert_eq!(mc["settings"]["aerodynamics"], "rotor");
        let case = &life["load_cases"][k];
        let std = g(&case["displacement_std_m"]);
        let mc_std = g(&mc["displacement"]["std_m"]);
        // The lifetime's σ is the moments of the top's density estimate, whose kernel adds its
        // bandwidth's square to the variance (Silverman's h ≈ 1.06 σ n^(−1/5)): a few per cent.
        assert!(
            (std / mc_std - 1.0).abs() < 0.03,
            "{v} m/s: {std} against {mc_std}"
        );
        let rate = g(&case["sections"][0]["damage_per_hour"]["rainflow"]);
        let mc_rate = g(&mc["sections"][0]["fatigue"]["damage_per_hour"]["rainflow"]);
        assert!(
            (rate / mc_rate - 1.0).abs() < 1e-9,
            "{v} m/s: {rate} against {mc_rate}"
        );
    }
}

/// Modes 1–3 under the turbine in the loop (the sections' default), coupled through the hub,
/// against `analytic`'s coupled receptances at 18 m/s (class B, 16 × 600 s at Δt 0.02 s, the
/// base): the second and third modes (2.2 and 5.2 Hz with the RNA) add cycles — the
/// records' rainflow count rises from 1 595 to 2 738 an hour, Dirlik's expected count from
/// 1 590 to 2 747 — and lower the irregularity factor α₂ from 0.40 to 0.25 (analytic 0.39 to
/// 0.25): the counts within 3 %, α₂ within 5 %, each mode set's rise in cycles within 3 % of
/// analytic's. The base's σ falls 2 % in both (the higher modes' quasi-static share of the
/// base moment), within 4 % of analytic's (the wind slower than a record, which no record
/// holds). Rainflow's DEL moves by −0.4 %, Dirlik's by +2.6 %: Dirlik's own bias on a
/// bimodal spectrum, not the records'.
#[test]
fn superposed_modes_in_the_loop_count_the_cycles_analytic_predicts() {
    let case = |modes: Value| {
        let mut mc = inputs(18.0, 16);
        mc["structure"]["modes"] = modes;
        mc["discretisation"]["time_step_s"] = json!(0.02);
        let mut an = mc.clone();
        an.as_object_mut().unwrap().remove("discretisation");
        let mc = run_to_completion("monte-carlo", &mc, &Silent).unwrap();
        let an = run_to_completion("analytic", &an, &Silent).unwrap();
        let (m, a) = (&mc["sections"][0], &an["sections"][0]);
        (
            mc["turbine"]["simulated_modes"].clone(),
            [
                g(&m["fatigue"]["cycles_per_hour"]["rainflow"]),
                g(&m["fatigue"]["irregularity_factor"]),
                g(&m["stress"]["std_mpa"]),
            ],
            [
                g(&a["fatigue"]["cycles_per_hour"]["dirlik"]),
                g(&a["fatigue"]["irregularity_factor"]),
                g(&a["stress"]["std_mpa"]),
            ],
        )
    };
    let (one, [c1, a1, s1], [d1, b1, t1]) = case(json!([1]));
    let (three, [c3, a3, s3], [d3, b3, t3]) = case(json!([1, 2, 3]));
    println!("mode 1: cycles {c1:.0}/{d1:.0}, α₂ {a1:.3}/{b1:.3}, σ {s1:.3}/{t1:.3}; modes 1–3: cycles {c3:.0}/{d3:.0}, α₂ {a3:.3}/{b3:.3}, σ {s3:.3}/{t3:.3}");
    assert_eq!(one, json!([1]));
    assert_eq!(three, json!([1, 2, 3]));
    for (c, d, a, b, s, t) in [(c1, d1, a1, b1, s1, t1), (c3, d3, a3, b3, s3, t3)] {
        assert!((c / d - 1.0).abs() < 0.03, "cycles {c} against {d}");
        assert!((a / b - 1.0).abs() < 0.05, "α₂ {a} against {b}");
        assert!((s / t - 1.0).abs() < 0.04, "σ {s} against {t}");
    }
    assert!(c3 > 1.5 * c1 && a3 < 0.75 * a1, "{c1} → {c3}, {a1} → {a3}");
    assert!(((c3 / c1) / (d3 / d1) - 1.0).abs() < 0.03);
    assert!(s3 < s1 && t3 < t1);
}

/// The turbine in the loop cuts each step for its stiffest simulated mode, so a stiff mode in
/// `structure.modes` multiplies the work: the NREL 5-MW tower's mode 20 (479 Hz with the RNA)
/// needs ⌈2π f Δt / 0.5⌉ = 302 Runge–Kutta steps a sample at Δt 0.05 s. Records of 660 s are
/// accepted up to the realisations whose steps times 302 reach the limit of 2e8 and refused,
/// by pointer with the limit named, one realisation past it (a run that would take minutes
/// instead of being refused up front).
#[test]
fn the_turbine_in_the_loops_work_is_refused_one_realisation_past_its_limit() {
    use stochtower::processes::{find, ProcessError};
    let modal = run_to_completion(
        "modal",
        &json!({"structure": {"tower": "nrel5mw-thesis"}, "options": {"modes": 20}}),
        &Silent,
    )
    .unwrap();
    let f20 = g(&modal["modes"][19]["frequency_hz"]);
    let dt = 0.05;
    let substeps = (2.0 * std::f64::consts::PI * f20 * dt / 0.5).ceil();
    let steps = (660.0_f64 / dt).ceil();
    let most = (2e8 / (steps * substeps)).floor() as u64;
    assert!(
        substeps > 300.0 && most > 10,
        "{substeps} substeps, {most} realisations"
    );
    let inputs = |realisations: u64| {
        json!({"structure": {"tower": "nrel5mw-thesis", "modes": (1..=20).collect::<Vec<u32>>()},
               "load": {"wind": {"v_ref_m_per_s": 12}},
               "sections": {"heights_m": [0]},
               "discretisation": {"time_step_s": dt, "duration_s": 600, "transient_s": 60,
                                  "realisations": realisations}})
    };
    let mc = find("monte-carlo").unwrap();
    assert!(mc.prepare(&inputs(most), &Default::default()).is_ok());
    match mc.prepare(&inputs(most + 1), &Default::default()) {
        Err(ProcessError::LimitExceeded {
            pointer,
            message,
            limit,
            requested,
        }) => {
            assert_eq!(pointer, "/inputs/discretisation/duration_s");
            assert!(message.contains("mode 20"), "{message}");
            assert_eq!(limit, 2e8);
            assert_eq!(requested, (most + 1) as f64 * steps * substeps);
        }
        Err(other) => panic!("{} realisations: {other:?}", most + 1),
        Ok(_) => panic!("{} realisations accepted", most + 1),
    }
}
