//! Benchmark: the NREL 5-MW rotor (issue 22's targets, one core). `cargo bench --bench rotor`.
//!
//! - the controlled steady state and the six thrust/torque derivatives at 30 wind speeds
//!   (3 to 25 m/s), target < 20 ms;
//! - the Cp/Ct surface on ROSCO's 60 × 80 grid (tip-speed ratio 0.1–22, pitch −5–40°), target
//!   < 50 ms;
//! - the whole `rotor` process with its defaults (51 speeds 0–50 m/s, no surfaces) and with the
//!   default surfaces, results document included.

use std::hint::black_box;
use std::time::Instant;

use serde_json::json;
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;
use stochtower::rotor::bem::{Fidelity, WarmStart};
use stochtower::rotor::{nrel5mw, OperatingPoint};

fn median_ms(runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let turbine = nrel5mw::turbine();
    let speeds: Vec<f64> = (0..30).map(|k| 3.0 + 22.0 * k as f64 / 29.0).collect();
    let curve = median_ms(15, || {
        for &v in &speeds {
            // The steady state carries its six derivatives.
            black_box(turbine.steady_state(v, 0.0).unwrap());
        }
    });
    let rotor = &turbine.rotor;
    // As the `rotor` process does: each row along the pitch, each point started from the last.
    let surface = median_ms(9, || {
        for i in 0..60 {
            let l = 0.1 + 21.9 * i as f64 / 59.0;
            let mut warm = WarmStart::along_a_line();
            for j in 0..80 {
                let p = -5.0 + 45.0 * j as f64 / 79.0;
                let loads = rotor.loads_from(
                    &OperatingPoint {
                        wind_m_per_s: 10.0,
                        rotor_speed_rad_per_s: l * 10.0
                            / (rotor.tip_radius_m * rotor.precone_rad.cos()),
                        pitch_rad: f64::to_radians(p),
                        shear_exponent: 0.0,
                    },
                    Fidelity::Full,
                    &mut warm,
                );
                black_box(loads.ok());
            }
        }
    });
    let process = median_ms(9, || {
        black_box(
            run_to_completion(
                "rotor",
                &json!({"structure": {"rotor": "nrel5mw"}}),
                &Silent,
            )
            .unwrap(),
        );
    });
    let with_surfaces = median_ms(5, || {
        black_box(
            run_to_completion(
                "rotor",
                &json!({"structure": {"rotor": "nrel5mw"}, "options": {"surfaces": {}}}),
                &Silent,
            )
            .unwrap(),
        );
    });
    println!("| case | median ms | target |");
    println!("| --- | --- | --- |");
    println!("| steady state + derivatives, 30 speeds 3–25 m/s | {curve:.1} | < 20 |");
    println!("| Cp/Ct surface 60 × 80, one core | {surface:.1} | < 50 |");
    println!("| `rotor` process, defaults (51 speeds 0–50 m/s) | {process:.1} | |");
    println!(
        "| `rotor` process with the default surfaces (60 × 80, rows on {} threads) | {with_surfaces:.1} | |",
        rayon::current_num_threads()
    );
}
