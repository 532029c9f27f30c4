//! Monte Carlo benchmark: `cargo bench --bench montecarlo`.
//!
//! One 1 800 s realisation at Δt = 0.0125 s (144 000 steps) of tower mode 1 under load case 10
//! (Kaimal turbulence by FFT through the thrust model, exact ZOH integration, every estimator of
//! the results document), on one core; then the scaling with realisations on both cores.

use std::hint::black_box;
use std::time::Instant;

use serde_json::json;
use stochtower::model::oscillator::Oscillator;
use stochtower::model::spectra::Kaimal;
use stochtower::montecarlo::integrate::zoh;
use stochtower::montecarlo::{estimators, stream, synthesis};
use stochtower::observe::Silent;
use stochtower::pde::grid::Axis;
use stochtower::processes::run_to_completion;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let dt = 0.0125;
    let n = 144_000;
    let kaimal = Kaimal {
        mean_speed_m_per_s: 20.0,
        sigma_v_m_per_s: 2.884,
        length_scale_m: 340.2,
    };
    let osc = Oscillator {
        mass_kg: 405574.9,
        stiffness_n_per_m: 1809033.4,
        damping_kg_per_s: 17131.2,
    };
    let (mean, gain) = (5.515e6 * 20f64.powf(-0.85), 1.682e6 * 20f64.powf(-1.35));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut t_synth = Vec::new();
    let mut t_int = Vec::new();
    let mut t_est = Vec::new();
    let mut laps: Vec<(&'static str, f64)> = Vec::new();
    one.install(|| {
        for seed in 0..21 {
            let t0 = Instant::now();
            let v = synthesis::kaimal_series(&mut stream(seed, 0), &kaimal, dt, n);
            let force: Vec<f64> = v.iter().map(|x| mean + gain * x).collect();
            let t1 = Instant::now();
            let r = zoh(&osc, dt, &force, 0);
            let t2 = Instant::now();
            let mut lap = Instant::now();
            let mut mark = |name: &'static str, laps: &mut Vec<(&'static str, f64)>| {
                laps.push((name, lap.elapsed().as_secs_f64() * 1e3));
                lap = Instant::now();
            };
            let m = estimators::moments(&r.displacement_m);
            let ax = Axis::new(m.mean - 5.0 * m.std, m.mean + 5.0 * m.std, 201);
            let mv = estimators::moments(&r.velocity_m_per_s);
            let av = Axis::new(-5.0 * mv.std, 5.0 * mv.std, 201);
            mark("moments", &mut laps);
            black_box(estimators::kde(&r.displacement_m, &ax));
            black_box(estimators::kde(&r.velocity_m_per_s, &av));
            mark("2 KDEs", &mut laps);
            black_box(estimators::histogram(&r.displacement_m, &ax));
            black_box(estimators::joint_histogram(
                &r.displacement_m,
                &r.velocity_m_per_s,
                &Axis::new(ax.min, ax.max, 61),
                &Axis::new(av.min, av.max, 61),
            ));
            mark("histogram + joint 61²", &mut laps);
            black_box(estimators::welch_psd(&force, dt, 16384));
            black_box(estimators::welch_psd(&r.displacement_m, dt, 16384));
            mark("2 Welch PSDs", &mut laps);
            black_box(estimators::autocovariance(&force, 1600));
            let acov = estimators::autocovariance(&r.displacement_m, 1600);
            mark("2 FFT autocovariances", &mut laps);
            black_box(estimators::quantile(&r.displacement_m, 0.999));
            black_box(estimators::correlation_time_of(&acov));
            mark("quantile + correlation time", &mut laps);
            black_box(estimators::upcrossing_rates(
                &r.displacement_m,
                &Axis::new(ax.min, ax.max, 41),
                dt,
            ));
            mark("up-crossings (41 levels)", &mut laps);
            let t3 = Instant::now();
            t_synth.push((t1 - t0).as_secs_f64() * 1e3);
            t_int.push((t2 - t1).as_secs_f64() * 1e3);
            t_est.push((t3 - t2).as_secs_f64() * 1e3);
        }
    });
    let (s, i, e) = (median(t_synth), median(t_int), median(t_est));
    println!(
        "| stage (one 1 800 s realisation, Δt = 0.0125 s, 144 000 steps, one core) | median |"
    );
    println!("| --- | --- |");
    println!("| Kaimal synthesis (inverse real FFT) + thrust | {s:.2} ms |");
    println!("| exact ZOH integration | {i:.2} ms |");
    println!("| estimators (moments, 2 KDEs, histogram, joint 61², 2 Welch PSDs, 2 FFT autocovariances, quantile, 41 up-crossing levels) | {e:.2} ms |");
    println!("| total | {:.2} ms |", s + i + e);
    let mut names: Vec<&str> = laps.iter().map(|l| l.0).collect();
    names.dedup();
    for name in names.iter().take(7) {
        let t = median(laps.iter().filter(|l| l.0 == *name).map(|l| l.1).collect());
        println!("| — of which {name} | {t:.2} ms |");
    }
    println!();
    println!("| realisations of 1 800 s (`monte-carlo` process, both cores) | wall time | per realisation |");
    println!("| --- | --- | --- |");
    for r in [1u64, 2, 4, 8, 16] {
        let inputs = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1},
            "load": {"wind": {"v_ref_m_per_s": 20}},
            "discretisation": {"time_step_s": dt, "duration_s": 1800, "transient_s": 60, "realisations": r}});
        let mut times = Vec::new();
        for _ in 0..3 {
            let t0 = Instant::now();
            black_box(run_to_completion("monte-carlo", &inputs, &Silent).unwrap());
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
        let t = median(times);
        println!("| {r} | {t:.0} ms | {:.1} ms |", t / r as f64);
    }
}
