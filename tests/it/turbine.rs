//! Rotor II's engine pieces: the linearised, controlled turbine and the wind its rotor sees.

use stochtower::model::spectra::kaimal_length_scale_m;
use stochtower::rotor::turbulence::{
    coherence_decay_per_m, disk_coherence, disk_distance_density, RotorWind,
};
use stochtower::rotor::{nrel5mw, LinearTurbine};

/// ∫₀² p(x) e^{−βx} dx by composite Simpson on 200 000 steps (the closed-form density).
fn closed_form_disk_average(beta: f64) -> f64 {
    let n = 200_000;
    let h = 2.0 / n as f64;
    let f = |x: f64| disk_distance_density(x) * (-beta * x).exp();
    let mut s = f(0.0) + f(2.0);
    for i in 1..n {
        s += f(i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The disk average of the coherence (k = 0) against the Laplace transform of the closed-form
/// distance density of two points on a disk, from fully coherent to far past the tower's
/// frequency; the density integrates to 1 and the blade harmonics vanish in a coherent wind.
#[test]
fn the_disk_averaged_coherence_is_the_distance_densitys_laplace_transform() {
    for beta in [0.0, 0.05, 0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0] {
        let ours = disk_coherence(0, beta, 1.0);
        let closed = closed_form_disk_average(beta);
        assert!(
            (ours - closed).abs() <= 3e-5 * closed,
            "beta {beta}: {ours} against {closed}"
        );
    }
    // The radius scales the decay: b on a disk of 63 m is b·63 on the unit disk.
    assert_eq!(disk_coherence(0, 0.01, 63.0), disk_coherence(0, 0.63, 1.0));
    for k in [3, 6, 9] {
        let c = disk_coherence(k, 0.0, 1.0);
        assert!(c.abs() < 1e-5, "k {k}: {c}");
    }
}

/// The blade harmonics' coefficients E[e^{−βd} cos kΔψ] against a Monte Carlo of point pairs
/// drawn on the unit disk (2 million pairs, seed fixed), within 4 standard errors.
#[test]
fn the_blade_harmonics_match_a_monte_carlo_of_point_pairs() {
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2026);
    let n = 2_000_000;
    let pairs: Vec<(f64, f64)> = (0..n)
        .map(|_| {
            let mut point = || {
                let (u, v): (f64, f64) = (rng.random(), rng.random());
                let (r, psi) = (u.sqrt(), 2.0 * std::f64::consts::PI * v);
                (r * psi.cos(), r * psi.sin(), psi)
            };
            let (a, b) = (point(), point());
            ((a.0 - b.0).hypot(a.1 - b.1), a.2 - b.2)
        })
        .collect();
    for (k, beta) in [(3, 0.5), (3, 2.0), (6, 2.0), (3, 8.0)] {
        let samples: Vec<f64> = pairs
            .iter()
            .map(|(d, dpsi)| (-beta * d).exp() * (k as f64 * dpsi).cos())
            .collect();
        let mean = samples.iter().sum::<f64>() / n as f64;
        let var = samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = (var / n as f64).sqrt();
        let ours = disk_coherence(k, beta, 1.0);
        println!("k {k} beta {beta}: {ours:.6e} MC {mean:.6e} ± {se:.1e}");
        assert!(
            (ours - mean).abs() <= 4.0 * se + 1e-5,
            "k {k}, beta {beta}: {ours} against {mean} ± {se}"
        );
        assert!(
            ours.abs() > 10.0 * se,
            "k {k}, beta {beta}: too small to test"
        );
    }
}
