//! Dynamic inflow (`options.dynamic_inflow` on `analytic`): the linearised Øye model of
//! `rotor::linear::DynamicInflow` against a time-domain Øye simulation written here, station by
//! station, on the NREL 5-MW rotor, and its effect on the tower's aerodynamic damping.

use stochtower::rotor::bem::{FrozenWake, AIR_DENSITY_KG_PER_M3};
use stochtower::rotor::linear::{DynamicInflow, OYE_K};
use stochtower::rotor::{nrel5mw, OperatingPoint, Rotor};

/// The NREL 5-MW rotor untilted: one azimuth sector, so each station's loads are one solve's.
fn untilted() -> Rotor {
    let mut r = nrel5mw::rotor().clone();
    r.shaft_tilt_rad = 0.0;
    r
}

/// A station's normal force per unit length with its induced velocities (w_x, w_y), from the
/// blade element alone: the flow's angle, the polar, the airfoil model's coefficients.
fn normal_force(
    rotor: &Rotor,
    j: usize,
    pitch: f64,
    (vx, vy): (f64, f64),
    (wx, wy): (f64, f64),
) -> f64 {
    let st = &rotor.stations[j];
    let (ux, uy) = (vx - wx, vy + wy);
    let phi = ux.atan2(uy);
    let alpha = phi - st.twist_rad - pitch;
    let polar = &rotor.polars[st.airfoil];
    let table = polar.at(alpha).expect("inside the polar");
    let w2 = ux * ux + uy * uy;
    let (cl, cd) = polar.load_coefficients(alpha, table, w2.sqrt(), rotor.airfoil_aerodynamics);
    0.5 * AIR_DENSITY_KG_PER_M3 * w2 * st.chord_m * (cl * phi.cos() + cd * phi.sin())
}

/// δT/δV at ω by simulating Øye's filter on every solved station (trapezoidal steps of `dt`,
/// τ₁ and τ₂ of the operating point) under V = V₀ + A sin ωt with the rotor speed and pitch
/// held: the quasi-steady inductions from a full BEM solve each step, the thrust the
/// quasi-steady one plus each station's change with its lagged induced velocity; the
/// response's first harmonic by projection over whole periods after the start has died out.
fn simulated_thrust_per_wind(
    rotor: &Rotor,
    op: &OperatingPoint,
    tau1: f64,
    omega: f64,
) -> (f64, f64) {
    let cc = rotor.precone_rad.cos();
    let b = rotor.blades as f64;
    let n = rotor.stations.len();
    let r = |j: usize| rotor.stations[j].r_m;
    let weight: Vec<f64> = (0..n)
        .map(|j| 0.5 * (r((j + 1).min(n - 1)) - r(j.saturating_sub(1))))
        .collect();
    let solved: Vec<usize> = (0..n).filter(|&j| !rotor.fixed_induction(j)).collect();
    let tau2: Vec<f64> = solved
        .iter()
        .map(|&j| {
            let x = r(j) / rotor.tip_radius_m;
            (0.39 - 0.26 * x * x) * tau1
        })
        .collect();
    let amplitude = 0.01;
    let period = 2.0 * std::f64::consts::PI / omega;
    let steps_per_period = 400;
    let dt = period / steps_per_period as f64;
    let settle = (12.0 * tau1 / period).ceil() as usize;
    let periods = settle + 2;
    // Per solved station and component: the first stage's y = W_int − k W_qs, and W.
    let mut state: Vec<[f64; 4]> = Vec::new();
    let mut last_qs: Vec<[f64; 2]> = Vec::new();
    let (mut re, mut im) = (0.0, 0.0);
    for step in 0..=periods * steps_per_period {
        let t = step as f64 * dt;
        let v = op.wind_m_per_s + amplitude * (omega * t).sin();
        let here = OperatingPoint {
            wind_m_per_s: v,
            ..*op
        };
        let loads = rotor.loads(&here).unwrap();
        let flow = |j: usize| (v * cc, op.rotor_speed_rad_per_s * r(j) * cc);
        let qs: Vec<[f64; 2]> = solved
            .iter()
            .map(|&j| {
                let l = &loads.stations[j];
                let (vx, vy) = flow(j);
                [l.axial_induction * vx, l.tangential_induction * vy]
            })
            .collect();
        if step == 0 {
            // At rest in the quasi-steady state: W = W_int = W_qs.
            state = qs
                .iter()
                .map(|q| [(1.0 - OYE_K) * q[0], (1.0 - OYE_K) * q[1], q[0], q[1]])
                .collect();
        } else {
            for (k, s) in state.iter_mut().enumerate() {
                for c in 0..2 {
                    let (u0, u1) = (last_qs[k][c], qs[k][c]);
                    let int0 = s[c] + OYE_K * u0;
                    // τ₁ y′ = (1 − k) W_qs − y, then τ₂ W′ = W_int − W, each by the trapezoid.
                    s[c] = ((2.0 * tau1 - dt) * s[c] + dt * (1.0 - OYE_K) * (u0 + u1))
                        / (2.0 * tau1 + dt);
                    let int1 = s[c] + OYE_K * u1;
                    s[2 + c] = ((2.0 * tau2[k] - dt) * s[2 + c] + dt * (int0 + int1))
                        / (2.0 * tau2[k] + dt);
                }
            }
        }
        last_qs = qs.clone();
        let mut thrust = loads.thrust_n;
        for (k, &j) in solved.iter().enumerate() {
            let lagged = normal_force(rotor, j, op.pitch_rad, flow(j), (state[k][2], state[k][3]));
            let quasi = normal_force(rotor, j, op.pitch_rad, flow(j), (qs[k][0], qs[k][1]));
            thrust += b * cc * weight[j] * (lagged - quasi);
        }
        // Whole periods after the settling ones (the end point left out: one sample a phase).
        if step >= settle * steps_per_period && step < periods * steps_per_period {
            re += thrust * (omega * t).sin();
            im += thrust * (omega * t).cos();
        }
    }
    let samples = (2 * steps_per_period) as f64;
    (
        2.0 * re / (samples * amplitude),
        2.0 * im / (samples * amplitude),
    )
}

/// Below rated (8 m/s) and pitched (18 m/s), at the induction's own time scale (0.3 rad/s,
/// between 1/τ₁ and 1/τ₂) and at the tower's first frequency (2 rad/s): the linearised model's
/// δT/δV at fixed speed and pitch is the simulated filter's within 1e-5 of |δT/δV| (measured
/// 3e-7 at 8 m/s, 0.3 rad/s: the simulation's steps and the thrust's curvature over ±0.01 m/s). At ω = 0 the
/// model is the equilibrium's partial; far above 1/τ₂ the frozen wake's.
#[test]
fn the_linearised_oye_model_is_the_simulated_filter_on_every_station() {
    let rotor = untilted();
    let turbine = nrel5mw::turbine();
    for v in [8.0, 18.0] {
        let s = turbine.steady_state(v, 0.0).unwrap();
        let op = OperatingPoint {
            wind_m_per_s: v,
            rotor_speed_rad_per_s: s.rotor_speed_rad_per_s,
            pitch_rad: s.pitch_rad,
            shear_exponent: 0.0,
        };
        let wake: FrozenWake = rotor.frozen_wake(&op).unwrap();
        let di = DynamicInflow::oye(&wake, rotor.tip_radius_m, v);
        // τ₁ = 1.1 / (1 − 1.3 ā) R/V, ā over the solved stations' annuli.
        let loads = rotor.loads(&op).unwrap();
        let st = &rotor.stations;
        let n = st.len();
        let (mut area, mut induced) = (0.0, 0.0);
        for j in (0..n).filter(|&j| !rotor.fixed_induction(j)) {
            let dr = 0.5 * (st[(j + 1).min(n - 1)].r_m - st[j.saturating_sub(1)].r_m);
            area += dr * st[j].r_m;
            induced += dr * st[j].r_m * loads.stations[j].axial_induction;
        }
        let a = induced / area;
        let tau1 = 1.1 / (1.0 - 1.3 * a) * rotor.tip_radius_m / v;
        assert!(
            (di.tau1_s / tau1 - 1.0).abs() < 1e-12,
            "{} against {tau1}",
            di.tau1_s
        );
        assert!(a > 0.0 && a < 0.5, "{a}");
        let eq = wake.equilibrium.thrust_per_wind_n_s_per_m;
        let model = |w: f64| eq + di.added(w)[0];
        assert_eq!(model(0.0).re, eq);
        assert_eq!(model(0.0).im, 0.0);
        let far = model(1e4);
        assert!(
            (far.re / wake.frozen.thrust_per_wind_n_s_per_m - 1.0).abs() < 1e-3,
            "{v} m/s: {far} against the frozen {}",
            wake.frozen.thrust_per_wind_n_s_per_m
        );
        for w in [0.3, 2.0] {
            let (re, im) = simulated_thrust_per_wind(&rotor, &op, di.tau1_s, w);
            let m = model(w);
            let gap = ((m.re - re).powi(2) + (m.im - im).powi(2)).sqrt() / m.norm();
            eprintln!(
                "{v} m/s, ω {w}: model {:.1} {:+.1}i, simulated {re:.1} {im:+.1}i, gap {gap:.2e}; equilibrium {eq:.1}, frozen {:.1}, τ₁ {:.2} s",
                m.re, m.im, wake.frozen.thrust_per_wind_n_s_per_m, di.tau1_s
            );
            assert!(gap < 1e-5, "{v} m/s, ω {w}: gap {gap}");
            // What the wake's lag moves is a hundred times what the check resolves.
            assert!((m - eq).norm() > 1e-3 * m.norm(), "{v} m/s, ω {w}");
        }
    }
}

/// `options.dynamic_inflow` on `analytic`: off by default (the document has no
/// `settings.rotor.dynamic_inflow` and its numbers are the option's `false`), on it raises the
/// first mode's aerodynamic damping where the frozen wake's ∂T/∂V exceeds the equilibrium's
/// (above rated by far the most: at 14 m/s from 0.054 to 0.065), reports τ₁ and the quasi-steady
/// ratio beside; refused with the thesis' model and with a rotor given by its performance table,
/// by pointer.
#[test]
fn dynamic_inflow_is_an_option_of_analytic_that_raises_the_damping_above_rated() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{self, run_to_completion, ProcessError};
    let inputs = |v: f64, di: Option<bool>| {
        let mut j = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
                           "load": {"wind": {"v_ref_m_per_s": v, "turbulence_class": "B"}}});
        if let Some(di) = di {
            j["options"] = json!({"dynamic_inflow": di});
        }
        j
    };
    let num = |d: &serde_json::Value, p: &str| d.pointer(p).and_then(|x| x.as_f64()).unwrap();
    for (v, low, high) in [(8.0, 1.01, 1.06), (14.0, 1.10, 1.30)] {
        let default = run_to_completion("analytic", &inputs(v, None), &Silent).unwrap();
        let off = run_to_completion("analytic", &inputs(v, Some(false)), &Silent).unwrap();
        let on = run_to_completion("analytic", &inputs(v, Some(true)), &Silent).unwrap();
        assert!(default.pointer("/settings/rotor/dynamic_inflow").is_none());
        assert_eq!(default["displacement"], off["displacement"]);
        let zeta = |d: &serde_json::Value| num(d, "/settings/rotor/aerodynamic_damping_ratio");
        let ratio = zeta(&on) / zeta(&off);
        assert!(
            ratio > low && ratio < high,
            "{v} m/s: ζ {} against {}",
            zeta(&on),
            zeta(&off)
        );
        let di = &on["settings"]["rotor"]["dynamic_inflow"];
        // τ₁ = 1.1 / (1 − 1.3 ā) R/V.
        let a = num(di, "/disk_axial_induction");
        let tau1 = 1.1 / (1.0 - 1.3 * a) * 63.0 / v;
        assert!((num(di, "/tau1_s") / tau1 - 1.0).abs() < 1e-12);
        // The quasi-steady ratio beside is the option's off within its equivalence's shift (the
        // slow wind's filter sees the lag too): 1 %.
        let qs = num(di, "/quasi_steady_aerodynamic_damping_ratio");
        assert!(
            (qs / zeta(&off) - 1.0).abs() < 0.01,
            "{qs} against {}",
            zeta(&off)
        );
        assert!(
            num(di, "/frozen_wake_thrust_per_wind_n_s_per_m")
                > num(&on, "/settings/rotor/thrust_per_wind_n_s_per_m")
        );
    }
    let refused = |inputs: serde_json::Value| match processes::find("analytic")
        .unwrap()
        .prepare(&inputs, &Default::default())
    {
        Err(ProcessError::InvalidInputs(errors)) => {
            assert!(
                errors
                    .iter()
                    .any(|e| e.pointer == "/inputs/options/dynamic_inflow"),
                "{errors:?}"
            )
        }
        Err(other) => panic!("expected invalid inputs, got {other:?}"),
        Ok(_) => panic!("accepted"),
    };
    let mut thesis = inputs(8.0, Some(true));
    thesis["aerodynamics"] = json!("thesis");
    refused(thesis);
    let text = std::fs::read_to_string(format!(
        "{}/tests/data/nrel5mw_aerodyn/NREL5MW_CPCTCQ.txt",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    let mut table = inputs(8.0, Some(true));
    let b = nrel5mw::rna_body();
    let rna = json!({"mass_kg": b.mass_kg, "cm_downwind_m": b.cm_downwind_m,
        "cm_above_top_m": b.cm_above_top_m, "pitch_inertia_kg_m2": b.pitch_inertia_kg_m2,
        "hub_downwind_m": b.hub_downwind_m, "hub_above_top_m": b.hub_above_top_m});
    table["structure"]["rotor"] = json!({"performance_table": text, "tip_radius_m": 63.0,
                                          "hub_height_m": 90.0, "rna": rna});
    refused(table);
}

/// `options.dynamic_inflow` on `lifetime` (the analytic method): every case's turbine with the
/// lag, stated in `settings.rotor.dynamic_inflow`. The default's base (Rayleigh 10 m/s, Dirlik)
/// lives 144 years quasi-steady, 157 with the lag (DEL 32.6 → 32.2 MPa): the damping above
/// rated wins over the stiffer gust response below. The default is the option's `false`;
/// refused on the Monte Carlo method and on a monopile's climate, by pointer.
#[test]
fn dynamic_inflow_is_an_option_of_the_lifetime() {
    use serde_json::json;
    use stochtower::observe::Silent;
    use stochtower::processes::{self, run_to_completion, ProcessError};
    let with = |di: Option<bool>| {
        let mut j = json!({"structure": {"tower": "nrel5mw-thesis"}});
        if let Some(di) = di {
            j["options"] = json!({"dynamic_inflow": di});
        }
        run_to_completion("lifetime", &j, &Silent).unwrap()
    };
    let (default, off, on) = (with(None), with(Some(false)), with(Some(true)));
    assert_eq!(default["sections"], off["sections"]);
    assert_eq!(off["settings"]["rotor"]["dynamic_inflow"], false);
    assert_eq!(on["settings"]["rotor"]["dynamic_inflow"], true);
    let base = |d: &serde_json::Value, key: &str| d["sections"][0][key]["dirlik"].as_f64().unwrap();
    let life = base(&on, "fatigue_life_years") / base(&off, "fatigue_life_years");
    let del = base(&on, "lifetime_del_mpa") / base(&off, "lifetime_del_mpa");
    assert!(life > 1.03 && life < 1.2, "life ×{life}");
    assert!(del > 0.95 && del < 0.997, "DEL ×{del}");
    let refused = |inputs: serde_json::Value| match processes::find("lifetime")
        .unwrap()
        .prepare(&inputs, &Default::default())
    {
        Err(ProcessError::InvalidInputs(errors)) => assert!(
            errors
                .iter()
                .any(|e| e.pointer.starts_with("/inputs/options")),
            "{errors:?}"
        ),
        Err(other) => panic!("expected invalid inputs, got {other:?}"),
        Ok(_) => panic!("accepted"),
    };
    refused(
        json!({"structure": {"tower": "nrel5mw-thesis"}, "method": "monte-carlo",
                   "options": {"dynamic_inflow": true}}),
    );
    refused(
        json!({"structure": {"tower": "nrel5mw-thesis"}, "aerodynamics": "thesis",
                   "options": {"dynamic_inflow": true}}),
    );
    refused(
        json!({"structure": {"monopile": {"preset": "oc3"}}, "options": {"dynamic_inflow": true},
                   "sea_states": [{"v_ref_m_per_s": 10, "significant_wave_height_m": 2,
                                   "peak_period_s": 8, "probability": 1}]}),
    );
}
