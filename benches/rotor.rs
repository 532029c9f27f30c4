//! Benchmark: the NREL 5-MW rotor (issue 22's targets, one core). `cargo bench --bench rotor`.
//!
//! - the controlled steady state and the six thrust/torque derivatives at 30 wind speeds
//!   (3 to 25 m/s), target < 20 ms;
//! - the Cp/Ct surface on ROSCO's 60 × 80 grid (tip-speed ratio 0.1–22, pitch −5–40°), target
//!   < 50 ms;
//! - the whole `rotor` process with its defaults (51 speeds 0–50 m/s, no surfaces) and with the
//!   default surfaces, results document included;
//! - Rotor II's turbine in the loop (`monte-carlo` with `aerodynamics: rotor`): the quasi-steady
//!   table (89 × 85 BEM solves, once per mean wind and process), one realisation of 600 s at Δt = 0.05 s
//!   (12 000 steps: effective-wind synthesis, RK4 with the controller) on one core, target
//!   < 50 ms, on mode 1 and on modes 1–3 coupled through the hub; the `monte-carlo` process at
//!   18 m/s with 8 realisations on the pool's threads, without and with the default sections.
//!   `cargo bench --bench rotor -- loop` runs these alone.

use std::hint::black_box;
use std::time::Instant;

use serde_json::json;
use stochtower::observe::Silent;
use stochtower::processes::run_to_completion;
use stochtower::rotor::bem::{Fidelity, WarmStart};
use stochtower::rotor::simulate::{
    quasi_steady_table, table_pitches_rad, table_tip_speed_ratios, TimeDomainTurbine,
};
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
    let at = |i: usize, j: usize| OperatingPoint {
        wind_m_per_s: 10.0,
        rotor_speed_rad_per_s: (0.1 + 21.9 * i as f64 / 59.0) * 10.0
            / (rotor.tip_radius_m * rotor.precone_rad.cos()),
        pitch_rad: f64::to_radians(-5.0 + 45.0 * j as f64 / 79.0),
        shear_exponent: 0.0,
    };
    let surface = median_ms(9, || {
        let starts = WarmStart::rows_from(rotor, (0..60).map(|i| at(i, 0)), Fidelity::Table);
        for (i, mut warm) in starts.into_iter().enumerate() {
            for j in 0..80 {
                black_box(rotor.loads_from(&at(i, j), Fidelity::Table, &mut warm).ok());
            }
        }
    });
    // `cargo bench --bench rotor -- surface`: the first two rows alone.
    if std::env::args().any(|a| a == "surface") {
        println!("steady state + derivatives, 30 speeds: {curve:.1} ms; surface 60 × 80: {surface:.1} ms");
        return;
    }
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
    let table = median_ms(3, || {
        black_box(
            quasi_steady_table(rotor, &table_tip_speed_ratios(), &table_pitches_rad(), 10.0)
                .unwrap(),
        );
    });
    let l = turbine_in_the_loop();
    // `cargo bench --bench rotor -- loop`: the turbine in the loop's rows alone.
    if std::env::args().any(|a| a == "loop") {
        println!(
            "one realisation 600 s: mode 1 {:.2} ms, modes 1–3 {:.2} ms; monte-carlo 8 × 600 s: {:.1} ms, with sections {:.1} ms",
            l.realisation, l.superposed, l.process, l.sections
        );
        return;
    }
    // The turbine on the OC3 monopile, offshore's defaults: one case at 12 m/s with H_s 6 m,
    // T_p 10 s (the turbulence kernel's table warm after the first run), beside the thesis'.
    let oc3 = json!({"load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10},
        "wind": {"v_ref_m_per_s": 12, "turbulence_class": "B"}}});
    let offshore_ms = |inputs: &serde_json::Value, n: usize| {
        median_ms(n, || {
            black_box(run_to_completion("offshore", inputs, &Silent).unwrap());
        })
    };
    let mut thesis = oc3.clone();
    thesis["aerodynamics"] = json!("thesis");
    let offshore_rotor = offshore_ms(&oc3, 9);
    let offshore_thesis = offshore_ms(&thesis, 9);
    let mut mc = oc3.clone();
    mc["options"] = json!({"route": "monte-carlo"});
    let offshore_mc = offshore_ms(&mc, 3);
    println!("| case | median ms | target |");
    println!("| --- | --- | --- |");
    println!("| steady state + derivatives, 30 speeds 3–25 m/s | {curve:.1} | < 20 |");
    println!("| Cp/Ct surface 60 × 80, one core | {surface:.1} | < 50 |");
    println!("| `rotor` process, defaults (51 speeds 0–50 m/s) | {process:.1} | |");
    println!(
        "| `rotor` process with the default surfaces (60 × 80, rows on {} threads) | {with_surfaces:.1} | |",
        rayon::current_num_threads()
    );
    println!(
        "| quasi-steady table 89 × 85 (once per mean wind and process), one core | {table:.1} | |"
    );
    println!(
        "| turbine in the loop: one realisation, 600 s at Δt 0.05 s (synthesis + RK4 + controller), mode 1, one core | {:.2} | < 50 |",
        l.realisation
    );
    println!(
        "| the same on modes 1–3 coupled through the hub (4 RK4 steps a sample for the 5.2 Hz mode), one core | {:.2} | < 50 |",
        l.superposed
    );
    println!(
        "| `monte-carlo` default at 18 m/s, 8 realisations of 600 s, {} threads (table cached) | {:.1} | |",
        rayon::current_num_threads(),
        l.process
    );
    println!(
        "| the same with the default sections (modes 1–3 superposed in the loop, 21 heights) | {:.1} | |",
        l.sections
    );
    println!(
        "| `offshore` analytic default (the turbine), OC3 at 12 m/s, H_s 6 m | {offshore_rotor:.1} | |"
    );
    println!("| the same with `\"aerodynamics\": \"thesis\"` | {offshore_thesis:.1} | |");
    println!(
        "| `offshore` monte-carlo default (the turbine in the loop, 4 × 3 900 s at Δt 0.05 s, both responses and the waves alone), {} threads | {offshore_mc:.1} | |",
        rayon::current_num_threads()
    );
}

/// One realisation of the turbine on the RNA tower's mode 1 (and modes 1–3) at 18 m/s on one core, and the
/// `monte-carlo` process with 8, median ms.
fn turbine_in_the_loop() -> Loop {
    use stochtower::model::spectra::{kaimal_length_scale_m, Kaimal, TurbulenceClass};
    use stochtower::montecarlo::{stream, synthesis::SpectralSeries};
    use stochtower::rotor::response::TowerMode;
    use stochtower::rotor::turbulence::RotorWind;
    use stochtower::rotor::LinearTurbine;
    let turbine = nrel5mw::turbine();
    let table = quasi_steady_table(
        &turbine.rotor,
        &table_tip_speed_ratios(),
        &table_pitches_rad(),
        18.0,
    )
    .unwrap();
    let lin = LinearTurbine::at(turbine, 18.0, 0.0).unwrap();
    let lc = kaimal_length_scale_m(90.55);
    let kaimal = Kaimal {
        mean_speed_m_per_s: 18.0,
        sigma_v_m_per_s: TurbulenceClass::B.sigma_v_m_per_s(18.0),
        length_scale_m: lc,
    };
    let wind = RotorWind {
        radius_m: turbine.rotor.tip_radius_m,
        blades: 3,
        rotor_speed_rad_per_s: lin.steady.rotor_speed_rad_per_s,
        mean_wind_m_per_s: 18.0,
        coherence_length_m: lc,
        harmonics: 4,
    };
    // The RNA tower's modes 1–3 in frequency (0.32, 2.2 and 5.2 Hz).
    let mode_at = |f_hz: f64, participation: f64| {
        let mass = 4.4e5;
        let wn = 2.0 * std::f64::consts::PI * f_hz;
        TowerMode {
            modal_mass_kg: mass,
            modal_stiffness_n_per_m: mass * wn * wn,
            modal_damping_kg_per_s: 2.0 * 0.01 * mass * wn,
            participation,
            output: 1.0,
            steady_modal_force_n: 0.0,
        }
    };
    let modes = [
        mode_at(0.316, 1.0),
        mode_at(2.23, -0.4),
        mode_at(5.19, 0.15),
    ];
    let n = 12_000;
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut seed = 0;
    let mut realisation_ms = |coupled: &[TowerMode]| {
        let sim = TimeDomainTurbine {
            turbine,
            table: &table,
            mode: modes[0],
            coupled,
            time_step_s: 0.05,
        };
        one.install(|| {
            median_ms(21, || {
                // The amplitudes once per job, the phases per realisation: both timed here.
                let series = SpectralSeries::new(
                    |w| {
                        wind.spectrum_per_hz(
                            |f| kaimal.psd_per_hz(f),
                            w / (2.0 * std::f64::consts::PI),
                        ) / (2.0 * std::f64::consts::PI)
                    },
                    0.05,
                    n,
                );
                seed += 1;
                let v = series.sample(&mut stream(seed, 0));
                black_box(sim.simulate(&lin.steady, &v, 0, &|| false).unwrap());
            })
        })
    };
    let realisation = realisation_ms(&[]);
    let superposed = realisation_ms(&modes[1..]);
    let inputs = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
        "load": {"wind": {"v_ref_m_per_s": 18, "turbulence_class": "B"}},
        "discretisation": {"time_step_s": 0.05, "duration_s": 600, "transient_s": 60, "realisations": 8}});
    black_box(run_to_completion("monte-carlo", &inputs, &Silent).unwrap());
    let process = median_ms(5, || {
        black_box(run_to_completion("monte-carlo", &inputs, &Silent).unwrap());
    });
    let mut with_sections = inputs.clone();
    with_sections["sections"] = json!({});
    let sections = median_ms(5, || {
        black_box(run_to_completion("monte-carlo", &with_sections, &Silent).unwrap());
    });
    Loop {
        realisation,
        superposed,
        process,
        sections,
    }
}

/// The turbine in the loop's timings, median ms.
struct Loop {
    /// One realisation on mode 1, one core.
    realisation: f64,
    /// One realisation on modes 1–3 coupled through the hub, one core.
    superposed: f64,
    /// `monte-carlo`'s default without sections, 8 realisations.
    process: f64,
    /// The same with the default sections (modes 1–3 superposed, 21 heights).
    sections: f64,
}
