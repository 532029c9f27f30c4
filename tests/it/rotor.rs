//! The rotor engine (src/rotor/) against OpenFAST's steady-state operating points of the NREL
//! 5-MW turbine (tests/data/nrel5mw_operating_points.json, welib's stepped-wind runs).

use serde_json::Value;
use stochtower::rotor::{nrel5mw, OperatingPoint};

fn operating_points() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/nrel5mw_operating_points.json"
    );
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// BEM at OpenFAST's rigid-turbine rotor speed and pitch, 4 to 25 m/s every 1 m/s: the
/// aerodynamic thrust against RtAeroFxh and the aerodynamic torque against RtAeroMxh (work in
/// progress, issue 22: see the tolerance).
#[test]
fn bem_at_openfasts_rigid_operating_points_gives_its_thrust_and_torque() {
    let data = operating_points();
    let rigid = &data["openfast_steady_state"]["rigid"];
    let col = |name: &str| {
        rigid["columns"]
            .as_array()
            .unwrap()
            .iter()
            .position(|c| c == name)
            .unwrap()
    };
    let (ws, rpm, pitch, fx, mx, tsr) = (
        col("WS"),
        col("RotSpeed"),
        col("BldPitch"),
        col("RtAeroFxh"),
        col("RtAeroMxh"),
        col("RtTSR"),
    );
    let rotor = nrel5mw::rotor();
    rotor.check().unwrap();
    let (mut worst_t, mut worst_q): (f64, f64) = (0.0, 0.0);
    for row in rigid["rows"].as_array().unwrap() {
        let r: Vec<f64> = row
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let v = r[ws];
        if v < 4.0 || v.fract() != 0.0 {
            continue;
        }
        let omega = r[rpm] * std::f64::consts::PI / 30.0;
        let v_avg = omega * 63.0 / r[tsr];
        let loads = rotor
            .loads(&OperatingPoint {
                wind_m_per_s: v,
                rotor_speed_rad_per_s: omega,
                pitch_rad: r[pitch].to_radians(),
                shear_exponent: 0.0,
            })
            .unwrap();
        let dt = loads.thrust_n / (1e3 * r[fx]) - 1.0;
        let dq = loads.torque_n_m / (1e3 * r[mx]) - 1.0;
        eprintln!(
            "V {v:4}: thrust {dt:+.4} torque {dq:+.4} (average wind {:.4} of the hub's)",
            v_avg / v
        );
        worst_t = worst_t.max(dt.abs());
        worst_q = worst_q.max(dq.abs());
    }
    eprintln!("worst thrust {worst_t:.4}, torque {worst_q:.4}");
    // Measured with the hub-height wind uniform over the rotor: thrust +3 … +10 %, torque +2 …
    // +12 % (worst at 4 m/s). Not yet the 3 %: OpenFAST's rotor-averaged wind is 0.992
    // of the hub's (RtTSR against Ω R / V: shear or the tower's potential flow in that run), and
    // with it folded in ~4 % remains. Pinned here as measured so that a change shows.
    assert!(
        worst_t < 0.105 && worst_q < 0.125,
        "thrust {worst_t}, torque {worst_q}"
    );
}

/// BEM against the NREL 5-MW Cp/Ct table (60 tip-speed ratios × 80 pitch angles; welib's copy,
/// which does not say what computed it), every other point of both axes where the table's Cp >
/// 0.2 and the pitch is at or above the controller's minimum (0°): measured 100 points, Cp within
/// 2.5 % (the aim 3 %), Ct within 3.4 % (aim 2 %: not met yet, at TSR 9.75 and pitch
/// 6.4°, a lightly loaded rotor); at the table's optimum (TSR 7.524, pitch −0.443°) Cp 0.4821
/// against 0.4851. Below 0° pitch at high TSR (a ≈ 0.9, the turbulent-wake state) Cp departs by up
/// to 16 % while Ct stays within 0.5 %: the two tools' high-induction models differ there.
#[test]
fn bem_reproduces_the_cp_ct_table() {
    let data = operating_points();
    let t = &data["performance_table"];
    let axis = |k: &str| -> Vec<f64> {
        t[k].as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let (tsr, pitch) = (axis("tsr"), axis("pitch_deg"));
    let rotor = nrel5mw::rotor();
    let at = |l: f64, p: f64| {
        let v = 8.0;
        rotor
            .loads(&OperatingPoint {
                wind_m_per_s: v,
                rotor_speed_rad_per_s: l * v / rotor.tip_radius_m,
                pitch_rad: p.to_radians(),
                shear_exponent: 0.0,
            })
            .unwrap()
    };
    let (mut worst_cp, mut worst_ct, mut n): (f64, f64, usize) = (0.0, 0.0, 0);
    for i in (0..tsr.len()).step_by(2) {
        for j in (0..pitch.len()).step_by(2) {
            let (cp, ct) = (
                t["cp"][i][j].as_f64().unwrap(),
                t["ct"][i][j].as_f64().unwrap(),
            );
            if cp <= 0.2 || pitch[j] < 0.0 {
                continue;
            }
            let loads = at(tsr[i], pitch[j]);
            worst_cp = worst_cp.max((loads.power_coefficient / cp - 1.0).abs());
            worst_ct = worst_ct.max((loads.thrust_coefficient / ct - 1.0).abs());
            n += 1;
        }
    }
    let best = at(7.524, -0.443);
    eprintln!(
        "{n} points: Cp worst {worst_cp:.4}, Ct worst {worst_ct:.4}; optimum Cp {:.4} (table 0.4851)",
        best.power_coefficient
    );
    assert_eq!(n, 100);
    assert!(
        worst_cp < 0.03 && worst_ct < 0.04,
        "Cp {worst_cp}, Ct {worst_ct}"
    );
    assert!((best.power_coefficient / 0.4851 - 1.0).abs() < 0.01);
}

/// A rotor built with an airfoil index out of range, or a tip inside the hub, is refused with
/// its station named, never a panic; the loads of a non-finite operating point likewise.
#[test]
fn a_bad_rotor_is_refused_not_a_panic() {
    use stochtower::rotor::RotorError;
    let op = OperatingPoint {
        wind_m_per_s: 8.0,
        rotor_speed_rad_per_s: 1.0,
        pitch_rad: 0.0,
        shear_exponent: 0.0,
    };
    let mut bad = nrel5mw::rotor().clone();
    bad.stations[5].airfoil = 99;
    match bad.loads(&op) {
        Err(RotorError::Invalid(m)) => assert!(m.contains("station 6"), "{m}"),
        other => panic!("{other:?}"),
    }
    let mut inside = nrel5mw::rotor().clone();
    inside.tip_radius_m = 1.0;
    assert!(matches!(inside.loads(&op), Err(RotorError::Invalid(_))));
    let nan = OperatingPoint {
        wind_m_per_s: f64::NAN,
        ..op
    };
    assert!(nrel5mw::rotor().loads(&nan).is_err());
}
