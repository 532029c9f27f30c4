//! The wave engine against closed forms: spectra areas and the thesis' Pierson–Moskowitz peak,
//! the dispersion relation, Airy kinematics (deep and intermediate depth), Morison's inertia
//! force on a rigid pile, Borgman's linearisation, and random-phase synthesis.

use std::f64::consts::PI;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use stochtower::model::quadrature::{integrate, QuadratureConfig, Upper};
use stochtower::montecarlo::estimators::welch_psd;
use stochtower::waves::kinematics::{transfer, wave_number_rad_per_m, wheeler_stretched_z};
use stochtower::waves::morison::{
    rigid_pile_inertia_amplitude_closed_form_n, rigid_pile_inertia_amplitude_n, Morison,
    BORGMAN_FACTOR,
};
use stochtower::waves::spectrum::SeaState;
use stochtower::waves::synthesis::{stretched_series, RandomWaves};
use stochtower::waves::GRAVITY_M_PER_S2;

fn area(sea: &SeaState) -> f64 {
    let wp = sea.peak_rad_per_s();
    integrate(
        |w| sea.psd_per_rad_per_s(w),
        &[0.0, 0.5 * wp, 0.9 * wp, wp, 1.1 * wp, 2.0 * wp, 5.0 * wp],
        Upper::Infinity,
        QuadratureConfig::default(),
    )
    .unwrap()
    .value
}

/// ∫S_η dω = H_s²/16 for Pierson–Moskowitz and for JONSWAP at any γ (normalised exactly; DNV's
/// 1 − 0.287 ln γ, measured here at −0.22, +0.24, 0.00 and −1.75 % for γ 2, 3.3, 5, 7, stays
/// within 2 % of the exact factor).
#[test]
fn spectra_hold_the_variance_of_their_significant_wave_height() {
    for (hs, tp) in [(2.19, 6.37), (6.0, 10.0), (12.0, 15.0)] {
        let pm = SeaState::pierson_moskowitz(hs, tp);
        let exact = hs * hs / 16.0;
        assert!((area(&pm) / exact - 1.0).abs() < 1e-9, "PM {hs} {tp}");
        let j1 = SeaState::jonswap(hs, tp, 1.0);
        assert!((area(&j1) / exact - 1.0).abs() < 1e-9, "JONSWAP γ 1 is PM");
        for gamma in [2.0, 3.3, 5.0, 7.0] {
            let j = SeaState::jonswap(hs, tp, gamma);
            let ratio = area(&j) / exact;
            assert!(
                (ratio - 1.0).abs() < 1e-9,
                "JONSWAP γ {gamma}: area ratio {ratio}"
            );
            let dnv = 1.0 - 0.287 * f64::ln(gamma);
            // Measured (exact factor / DNV's − 1, the same on every sea state): +0.2176 %,
            // −0.2410 %, −0.0003 %, +1.7848 % (Simpson in Python, 4·10⁵ panels); held to 1e-5.
            let measured = match gamma {
                2.0 => 2.1764e-3,
                3.3 => -2.4104e-3,
                5.0 => -2.7e-6,
                _ => 1.78478e-2,
            };
            let deviation = j.normalisation() / dnv - 1.0;
            assert!(
                (deviation - measured).abs() < 1e-5,
                "γ {gamma}: {deviation:e}"
            );
            // The peak is enhanced by γ (times the normalisation).
            let wp = j.peak_rad_per_s();
            let enhanced = j.psd_per_rad_per_s(wp) / pm.psd_per_rad_per_s(wp);
            assert!((enhanced - j.normalisation() * gamma).abs() < 1e-12);
        }
    }
}

/// JONSWAP written out independently (DNV-RP-C205 eq. 3.5.5: S_PM(ω)·γ^exp(−(ω − ω_p)²/(2σ²ω_p²)),
/// σ 0.07 at and below the peak, 0.09 above, S_PM = 5/16 H_s² ω_p⁴ ω⁻⁵ exp(−5/4 (ω/ω_p)⁻⁴)), its
/// normalisation by composite Simpson on [0.2, 60] ω_p (split at ω_p) plus the ω⁻⁵ tail beyond
/// in closed form: the product's S(ω) point by point from 0.5 to 4 ω_p, within 1e-8 relative.
/// Both peak widths at 0.08 moves S by up to ±10 % near the peak.
#[test]
fn jonswap_equals_the_formula_point_by_point() {
    fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
        let h = (b - a) / n as f64;
        let inner: f64 = (1..n)
            .map(|i| f(a + i as f64 * h) * if i % 2 == 1 { 4.0 } else { 2.0 })
            .sum();
        (f(a) + f(b) + inner) * h / 3.0
    }
    for (hs, tp, gamma) in [(6.0f64, 10.0f64, 3.3f64), (2.5, 7.0, 2.0), (9.0, 13.0, 5.0)] {
        let wp = 2.0 * PI / tp;
        let pm = |w: f64| {
            5.0 / 16.0 * hs * hs * wp.powi(4) * w.powi(-5) * (-1.25 * (wp / w).powi(4)).exp()
        };
        let shape = |w: f64| {
            let sigma = if w <= wp { 0.07 } else { 0.09 };
            pm(w) * gamma.powf((-(w - wp).powi(2) / (2.0 * sigma * sigma * wp * wp)).exp())
        };
        let area = simpson(shape, 0.2 * wp, wp, 20_000)
            + simpson(shape, wp, 60.0 * wp, 400_000)
            + 5.0 / 64.0 * hs * hs * 60f64.powi(-4);
        let norm = hs * hs / 16.0 / area;
        let sea = SeaState::jonswap(hs, tp, gamma);
        assert!(
            (sea.normalisation() / norm - 1.0).abs() < 1e-8,
            "{hs} {tp} {gamma}"
        );
        for k in 0..=70 {
            let w = wp * (0.5 + 0.05 * k as f64);
            let expected = norm * shape(w);
            let got = sea.psd_per_rad_per_s(w);
            assert!(
                (got / expected - 1.0).abs() < 1e-8,
                "H_s {hs} T_p {tp} γ {gamma} at {:.2} ω_p: {got} against {expected}",
                w / wp
            );
        }
    }
}

/// DNV-RP-C205's γ from T_p/√H_s on its three branches and at both joints: 5 at and below 3.6,
/// exp(5.75 − 1.15 r) between (e^0.805 = 2.23670… at r = 4.3), 1 at and above 5.
#[test]
fn dnv_peak_enhancement_follows_its_three_branches() {
    use stochtower::waves::spectrum::dnv_peak_enhancement;
    let at = |r: f64| dnv_peak_enhancement(4.0, 2.0 * r);
    assert_eq!(at(2.0), 5.0);
    assert_eq!(at(3.6), 5.0);
    assert!((at(3.6 + 1e-9) - (5.75 - 1.15 * (3.6 + 1e-9f64)).exp()).abs() < 1e-12);
    assert!(
        (at(4.3) - 2.236_696_498_819_988).abs() < 1e-12,
        "{}",
        at(4.3)
    );
    assert!((at(4.999_999) - (5.75 - 1.15 * 4.999_999f64).exp()).abs() < 1e-12);
    assert_eq!(at(5.0), 1.0);
    assert_eq!(at(8.0), 1.0);
    // H_s enters as √H_s: the same ratio from another sea state.
    assert!((dnv_peak_enhancement(9.0, 3.0 * 4.3) - at(4.3)).abs() < 1e-12);
}

/// The thesis' example sea state (H_s 2.19 m, T_p 6.37 s, its figure 14): the spectrum peaks at
/// ω_p = 2π/T_p = 0.98637 rad/s with S(ω_p) = 5/16 H_s² ω_p⁻¹ e^{−5/4} = 0.43534 m²·s.
#[test]
fn the_thesis_pierson_moskowitz_example_peaks_where_and_as_high_as_the_formula_says() {
    let sea = SeaState::pierson_moskowitz(2.19, 6.37);
    let wp = 2.0 * PI / 6.37;
    let (mut best, mut at) = (0.0, 0.0);
    for i in 0..200_001 {
        let w = 0.5 + 1.5 * i as f64 / 200_000.0;
        let s = sea.psd_per_rad_per_s(w);
        if s > best {
            (best, at) = (s, w);
        }
    }
    assert!((at - wp).abs() < 2e-5, "peak at {at}, ω_p {wp}");
    let expected = 5.0 / 16.0 * 2.19f64.powi(2) / wp * (-1.25f64).exp();
    assert!((sea.psd_per_rad_per_s(wp) - expected).abs() < 1e-12 * expected);
    assert!((expected - 0.435_34).abs() < 5e-6, "{expected}");
}

#[test]
fn the_wave_number_solves_the_dispersion_relation_with_both_limits() {
    let g = GRAVITY_M_PER_S2;
    for depth in [1.0, 5.0, 20.0, 50.0, 200.0, 4000.0] {
        for i in 1..200 {
            let w = 0.01 * i as f64 * 3.0;
            let k = wave_number_rad_per_m(w, depth);
            let residual = g * k * (k * depth).tanh() - w * w;
            assert!(
                residual.abs() < 1e-12 * w * w,
                "d {depth} ω {w}: {residual}"
            );
        }
    }
    // Deep water: k = ω²/g; shallow water: phase speed √(g d).
    let w = 2.0 * PI / 8.0;
    assert_eq!(wave_number_rad_per_m(w, f64::INFINITY), w * w / g);
    assert!((wave_number_rad_per_m(w, 1000.0) / (w * w / g) - 1.0).abs() < 1e-12);
    let (w, d) = (2.0 * PI / 60.0, 2.0);
    let c = w / wave_number_rad_per_m(w, d);
    assert!(
        (c / (g * d).sqrt() - 1.0).abs() < 1e-3,
        "shallow phase speed {c}"
    );
}

/// Airy kinematics: in deep water u = ω a e^{kz}; at any depth the transfer functions satisfy
/// continuity (k H_u = dH_w/dz, by central differences), no flow through the seabed
/// (H_w(−d) = 0), the kinematic surface condition (H_w(0) = ω) and u̇ = ∂u/∂t (H_a = ω H_u).
#[test]
fn airy_kinematics_match_the_closed_forms_in_deep_and_intermediate_water() {
    let g = GRAVITY_M_PER_S2;
    let w = 2.0 * PI / 8.0;
    let k = w * w / g;
    for z in [0.0, -1.0, -5.0, -20.0, -60.0] {
        let t = transfer(w, z, 2000.0);
        let closed = w * (k * z).exp();
        assert!((t.velocity_per_s - closed).abs() < 1e-12 * w, "deep z {z}");
        assert!((t.vertical_velocity_per_s - closed).abs() < 1e-12 * w);
    }
    for (depth, period) in [(20.0, 10.0), (20.0, 4.0), (35.0, 12.0), (8.0, 7.0)] {
        let w = 2.0 * PI / period;
        let k = wave_number_rad_per_m(w, depth);
        let at = |z: f64| transfer(w, z, depth);
        assert!(at(-depth).vertical_velocity_per_s.abs() < 1e-12);
        assert!((at(0.0).vertical_velocity_per_s - w).abs() < 1e-12 * w);
        for i in 1..20 {
            let z = -depth * i as f64 / 20.0;
            let h = 1e-4 * depth;
            let dwdz =
                (at(z + h).vertical_velocity_per_s - at(z - h).vertical_velocity_per_s) / (2.0 * h);
            let ku = k * at(z).velocity_per_s;
            assert!((dwdz - ku).abs() < 1e-6 * ku, "d {depth} T {period} z {z}");
            assert!((at(z).acceleration_per_s2 - w * at(z).velocity_per_s).abs() < 1e-12);
            // The closed form written out.
            let closed = w * (k * (z + depth)).cosh() / (k * depth).sinh();
            assert!((at(z).velocity_per_s - closed).abs() < 1e-12 * closed);
        }
    }
}

#[test]
fn wheeler_stretching_maps_the_wet_column_onto_the_linear_one() {
    let d = 20.0;
    assert_eq!(wheeler_stretched_z(-d, 1.5, d), Some(-d));
    assert!(
        (wheeler_stretched_z(1.5, 1.5, d).unwrap()).abs() < 1e-12,
        "crest → z = 0"
    );
    assert!(
        (wheeler_stretched_z(-2.0, -2.0, d).unwrap()).abs() < 1e-12,
        "trough → z = 0"
    );
    assert_eq!(
        wheeler_stretched_z(1.6, 1.5, d),
        None,
        "dry above the crest"
    );
    assert_eq!(
        wheeler_stretched_z(-1.0, 0.0, d),
        Some(-1.0),
        "still water: identity"
    );
}

/// Morison inertia on a rigid OC3 pile (D 6 m, C_M 2, ρ 1025 kg/m³, 20 m of water): the
/// integral over depth equals ρ C_M A g a tanh(kd).
#[test]
fn morison_inertia_on_a_rigid_pile_equals_the_closed_form() {
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 2.0,
        drag_coefficient: 1.0,
    };
    for (period, depth) in [(10.0, 20.0), (5.0, 20.0), (14.0, 35.0), (8.0, 300.0)] {
        let w = 2.0 * PI / period;
        let numeric = rigid_pile_inertia_amplitude_n(&pile, w, 1.0, depth, 16);
        let closed = rigid_pile_inertia_amplitude_closed_form_n(&pile, w, 1.0, depth);
        assert!(
            (numeric / closed - 1.0).abs() < 1e-10,
            "T {period} d {depth}: {numeric} vs {closed}"
        );
    }
    // T 10 s in 20 m: ρ C_M πD²/4 g tanh(kd) per metre of amplitude, written out.
    let k = wave_number_rad_per_m(2.0 * PI / 10.0, 20.0);
    let expected = 1025.0 * 2.0 * PI * 9.0 * GRAVITY_M_PER_S2 * (20.0 * k).tanh();
    assert!(
        (rigid_pile_inertia_amplitude_closed_form_n(&pile, 2.0 * PI / 10.0, 1.0, 20.0) - expected)
            .abs()
            < 1e-6 * expected
    );
    // Force per unit length: inertia plus quadratic drag on the relative velocity.
    let f = pile.force_per_m(1.2, 0.5, 0.2);
    let expected = 1025.0 * 2.0 * 9.0 * PI * 0.5 + 0.5 * 1025.0 * 1.0 * 6.0 * 1.0 * 1.0;
    assert!((f - expected).abs() < 1e-9 * expected);
}

/// Borgman: for Gaussian u of σ, E[u|u|·u]/E[u²] = √(8/π) σ (by quadrature).
#[test]
fn borgman_linearisation_is_the_least_squares_coefficient() {
    assert!((BORGMAN_FACTOR - (8.0 / PI).sqrt()).abs() < 1e-15);
    for sigma in [0.3, 1.0, 1.7] {
        let pdf = |u: f64| (-0.5 * (u / sigma).powi(2)).exp() / (sigma * (2.0 * PI).sqrt());
        let num = 2.0
            * integrate(
                |u| u * u * u * pdf(u),
                &[0.0, sigma, 3.0 * sigma],
                Upper::Infinity,
                QuadratureConfig::default(),
            )
            .unwrap()
            .value;
        let c = num / (sigma * sigma);
        assert!((c - BORGMAN_FACTOR * sigma).abs() < 1e-9, "σ {sigma}: {c}");
    }
}

/// Random-phase synthesis: over its full period a realisation's variance is the spectrum
/// summed on its frequency grid (the FFT scaling), within 1e-4 of H_s²/16 here; the
/// kinematics at a depth hold ∫|H_u|²S dω the same way; Welch's PSD of 16 realisations of 2¹⁵
/// steps follows the spectrum in bands around the peak within 3 % (the estimate's spread is
/// about 1 % per band).
#[test]
fn synthesised_elevation_and_kinematics_have_the_spectrum_they_were_drawn_from() {
    let sea = SeaState::jonswap(6.0, 10.0, 3.3);
    let (dt, n, depth) = (0.25, 1 << 15, 20.0);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let waves = RandomWaves::new(&mut rng, &sea, dt, n);
    let eta = waves.elevation_m();
    let var = eta.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let dw = waves.d_omega_rad_per_s;
    let (lo, hi) = sea.band_rad_per_s();
    let grid: f64 = (1..n / 2)
        .map(|k| k as f64 * dw)
        .filter(|w| *w >= lo && *w <= hi)
        .map(|w| sea.psd_per_rad_per_s(w) * dw)
        .sum();
    assert!(
        (var / grid - 1.0).abs() < 1e-10,
        "FFT scaling: {var} vs {grid}"
    );
    assert!((grid / area(&sea) - 1.0).abs() < 1e-4, "grid sum {grid}");

    let z = -8.0;
    let (u, du) = waves.kinematics_at(z, depth);
    let var_u = u.iter().map(|x| x * x).sum::<f64>() / n as f64;
    let grid_u: f64 = (1..n / 2)
        .map(|k| k as f64 * dw)
        .filter(|w| *w >= lo && *w <= hi)
        .map(|w| transfer(w, z, depth).velocity_per_s.powi(2) * sea.psd_per_rad_per_s(w) * dw)
        .sum();
    assert!((var_u / grid_u - 1.0).abs() < 1e-10);
    // u̇ is the time derivative of u: a central difference agrees where the sampling resolves
    // the waves (Δt = T_p/40).
    let mut worst: f64 = 0.0;
    let scale = du.iter().map(|x| x.abs()).fold(0.0, f64::max);
    for j in 1..n - 1 {
        let fd = (u[j + 1] - u[j - 1]) / (2.0 * dt);
        worst = worst.max((fd - du[j]).abs() / scale);
    }
    assert!(worst < 0.03, "u̇ against the difference of u: {worst}");

    // Welch over 16 realisations.
    let segment = 2048;
    let mut acc: Option<(Vec<f64>, Vec<f64>)> = None;
    for seed in 0..16 {
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        let eta = RandomWaves::new(&mut rng, &sea, dt, n).elevation_m();
        let (w, s) = welch_psd(&eta, dt, segment);
        match &mut acc {
            None => acc = Some((w, s)),
            Some((_, total)) => total.iter_mut().zip(&s).for_each(|(a, b)| *a += b),
        }
    }
    let (w, s) = acc.unwrap();
    let wp = sea.peak_rad_per_s();
    for (a, b) in [(0.8, 0.95), (0.95, 1.05), (1.05, 1.3), (1.3, 2.0)] {
        let (mut est, mut exact) = (0.0, 0.0);
        for (wi, si) in w.iter().zip(&s) {
            if *wi >= a * wp && *wi < b * wp {
                est += si / 16.0;
                exact += sea.psd_per_rad_per_s(*wi);
            }
        }
        assert!(
            (est / exact - 1.0).abs() < 0.03,
            "Welch band {a}-{b} ω_p: {}",
            est / exact
        );
    }

    // Wheeler: a node at the seabed sees the unstretched seabed kinematics; a node above every
    // crest is always dry.
    let levels: Vec<f64> = (0..=20).map(|i| -depth + i as f64).collect();
    let at_levels: Vec<Vec<f64>> = levels
        .iter()
        .map(|&zl| waves.kinematics_at(zl, depth).0)
        .collect();
    let bottom = stretched_series(-depth, depth, &eta, &levels, &at_levels);
    assert!(bottom
        .iter()
        .zip(&at_levels[0])
        .all(|(a, b)| (a - b).abs() < 1e-12));
    let crest = eta.iter().cloned().fold(f64::MIN, f64::max);
    let dry = stretched_series(crest + 0.01, depth, &eta, &levels, &at_levels);
    assert!(dry.iter().all(|v| *v == 0.0));
}

/// The linearised modal wave force on OC3's first mode (H_s 6 m, T_p 10 s, JONSWAP γ 3.3 in
/// 20 m of water; C_M 2, C_D 1, D 6 m), built two ways: the complex transfer function
/// Σ φ L (ρC_M A iω H_u + c_lin H_u) integrated against S_η, and in the time domain from the
/// synthesised u and u̇ at each wet level, f = ρC_M A u̇ + c_lin u, summed with the mode's
/// weights. The force variance agrees to the frequency grid's resolution (the two forms are
/// independent: a wrong phase between inertia and drag would separate them), and the modal
/// response of the ZOH-integrated oscillator over 16 realisations agrees with the spectral
/// integral within its sampling error.
#[test]
fn linearised_wave_force_and_response_agree_between_spectral_and_time_domain() {
    use stochtower::model::monopile::Monopile;
    use stochtower::model::oscillator::Oscillator;
    use stochtower::montecarlo::integrate::zoh;
    use stochtower::waves::loads::{monopile_wet_levels, ModalWaveForce};

    let oc3 = Monopile::oc3();
    let beam = oc3.beam(20);
    let elements = 120;
    let mode = &beam.modes(elements, 1).unwrap()[0];
    let z = beam.node_heights_m(elements);
    let depth = oc3.water_depth_m;
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 2.0,
        drag_coefficient: 1.0,
    };
    let wet = monopile_wet_levels(&z, &mode.shape, depth, pile);
    let wet_length: f64 = wet.iter().map(|l| l.length_m).sum();
    assert!(
        (wet_length - depth).abs() < 1e-9,
        "the wet levels cover the depth: {wet_length}"
    );
    let sea = SeaState::jonswap(6.0, 10.0, 3.3);
    assert!(sea.steepness(depth) < 1.0 / 7.0);
    let force = ModalWaveForce::new(sea, depth, wet.clone());
    let variance = force.variance_n2();
    let omega1 = 2.0 * PI * mode.frequency_hz;
    let osc = Oscillator::from_damping_ratio(
        mode.modal_mass_kg,
        omega1 * omega1 * mode.modal_mass_kg,
        0.01,
    );
    let response = force.response_variance_m2(&osc);

    let (dt, n) = (0.1, 1 << 16);
    let mut variances = Vec::new();
    for seed in 0..16 {
        let mut rng = ChaCha8Rng::seed_from_u64(500 + seed);
        let waves = RandomWaves::new(&mut rng, &sea, dt, n);
        let mut f = vec![0.0; n];
        for (level, c) in wet.iter().zip(&force.linear_drag_kg_per_m_s) {
            let (u, du) = waves.kinematics_at(level.z_m, depth);
            let w = level.mode_shape * level.length_m;
            for t in 0..n {
                f[t] += w * (pile.inertia_kg_per_m() * du[t] + c * u[t]);
            }
        }
        if seed == 0 {
            let var_f = f.iter().map(|x| x * x).sum::<f64>() / n as f64;
            // Measured: 1.9e-7 (the synthesis' frequency grid against the quadrature).
            assert!(
                (var_f / variance - 1.0).abs() < 1e-6,
                "force variance: time domain {var_f:e}, spectral {variance:e}"
            );
        }
        let skip = 2000;
        let r = zoh(&osc, dt, &f, skip);
        let x = &r.displacement_m;
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        variances.push(x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64);
    }
    let mean_var = variances.iter().sum::<f64>() / variances.len() as f64;
    let spread = (variances
        .iter()
        .map(|v| (v - mean_var).powi(2))
        .sum::<f64>()
        / (variances.len() - 1) as f64)
        .sqrt()
        / (variances.len() as f64).sqrt();
    eprintln!(
        "wave response: time domain {mean_var:e} ± {spread:e}, spectral {response:e}, force σ {:.3e} N",
        variance.sqrt()
    );
    // Measured: +0.23 % with a standard error of 0.22 % over the 16 realisations.
    assert!(
        (mean_var / response - 1.0).abs() < 0.01,
        "{mean_var:e} vs {response:e}"
    );
}

/// Full quadratic drag against its Borgman linearisation on one level of pure drag (C_M 0):
/// E[(u|u|)²] = 3σ⁴ against (8/π)σ⁴, so the nonlinear force's variance is 3π/8 = 1.178 times
/// the linearised one; 16 realisations of 2¹⁵ steps hold it within 2 % (measured below 1 %).
/// With Wheeler stretching the level near the surface is dry under troughs and its force
/// skews towards the crests (without, u|u| of a symmetric u has none in expectation).
#[test]
fn quadratic_drag_has_the_variance_the_linearisation_trades_away() {
    use stochtower::waves::loads::{ModalWaveForce, WetLevel};
    let sea = SeaState::jonswap(4.0, 9.0, 3.3);
    let drag_only = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 2.0,
        inertia_coefficient: 0.0,
        drag_coefficient: 1.0,
    };
    let level = WetLevel {
        z_m: -6.0,
        length_m: 1.0,
        span_m: [-6.0, -5.0],
        mode_shape: 1.0,
        morison: drag_only,
    };
    let force = ModalWaveForce::new(sea, 30.0, vec![level]);
    let linear = force.variance_n2();
    let (mut total, mut count) = (0.0, 0usize);
    for seed in 0..16 {
        let mut rng = ChaCha8Rng::seed_from_u64(900 + seed);
        let waves = RandomWaves::new(&mut rng, &sea, 0.25, 1 << 15);
        let f = force.nonlinear_series(&waves, false);
        total += f.iter().map(|x| x * x).sum::<f64>();
        count += f.len();
    }
    let ratio = total / count as f64 / linear;
    // Measured +0.76 %.
    assert!(
        (ratio / (3.0 * PI / 8.0) - 1.0).abs() < 0.03,
        "ratio {ratio}"
    );

    // Wheeler: a level 0.5 m below the still water level is dry whenever η < −0.5 m.
    let near = WetLevel {
        z_m: -0.5,
        span_m: [-1.5, -0.5],
        ..level
    };
    let force = ModalWaveForce::new(sea, 30.0, vec![level, near]);
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let waves = RandomWaves::new(&mut rng, &sea, 0.25, 1 << 15);
    let skewness = |f: &[f64]| {
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        let m2 = f.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / f.len() as f64;
        let m3 = f.iter().map(|x| (x - mean).powi(3)).sum::<f64>() / f.len() as f64;
        m3 / m2.powf(1.5)
    };
    // Measured on this record (seed 77): 1.21 stretched, −0.22 unstretched. Over 12 records
    // (seeds 77–88): stretched 1.30 ± 0.085 (one standard deviation), unstretched 0.00 ± 0.13
    // (u|u| has heavy tails). Windows ≈ 4 standard deviations.
    let stretched = skewness(&force.nonlinear_series(&waves, true));
    let fixed = skewness(&force.nonlinear_series(&waves, false));
    assert!(
        stretched > 0.95 && stretched < 1.65,
        "stretched drag force skewness {stretched}"
    );
    assert!(fixed.abs() < 0.5, "unstretched drag force skewness {fixed}");
}

/// The quadratic drag's exact second-order statistics (waves::loads::QuadraticDrag) on the OC3
/// pile's wet levels of mode 1, drag only (C_M 0, C_D 2, H_s 8 m, T_p 12 s): its variance with
/// the levels' mutual correlations, the linearised part's (equal to the Borgman force's
/// spectral variance), and the mode's response to the residual beyond Borgman's, each against
/// 16 time series of Morison's drag on the same levels.
#[test]
fn the_quadratic_drag_statistics_match_its_time_series() {
    use stochtower::model::monopile::Monopile;
    use stochtower::model::oscillator::Oscillator;
    use stochtower::montecarlo::integrate::zoh;
    use stochtower::waves::loads::{
        monopile_wet_levels, quadratic_drag_correlation, ModalWaveForce,
    };

    // h(ρ): 3 at 1, 8ρ/π to first order, odd.
    assert!((quadratic_drag_correlation(1.0) - 3.0).abs() < 1e-12);
    assert!((quadratic_drag_correlation(1e-4) / (8e-4 / PI) - 1.0).abs() < 1e-6);
    assert!((quadratic_drag_correlation(-0.3) + quadratic_drag_correlation(0.3)).abs() < 1e-15);

    let oc3 = Monopile::oc3();
    let beam = oc3.beam(20);
    let mode = &beam.modes(120, 1).unwrap()[0];
    let z = beam.node_heights_m(120);
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 0.0,
        drag_coefficient: 2.0,
    };
    let depth = oc3.water_depth_m;
    let sea = SeaState::jonswap(8.0, 12.0, 3.3);
    let force = ModalWaveForce::new(
        sea,
        depth,
        monopile_wet_levels(&z, &mode.shape, depth, pile),
    );
    let omega1 = 2.0 * PI * mode.frequency_hz;
    let osc = Oscillator::from_damping_ratio(
        mode.modal_mass_kg,
        omega1 * omega1 * mode.modal_mass_kg,
        0.01,
    );
    let drag = force.quadratic_drag(&osc);
    let linear = force.variance_n2();
    assert!(
        (drag.linearised_variance_n2 / linear - 1.0).abs() < 1e-3,
        "{} vs {linear}",
        drag.linearised_variance_n2
    );
    // Coherent levels would give 3/(8/π) = 1.178 of the linearised variance; less coherent
    // ones a little less.
    let ratio = drag.variance_n2 / drag.linearised_variance_n2;
    assert!(ratio > 1.15 && ratio <= 3.0 * PI / 8.0 + 1e-9, "{ratio}");

    let (dt, n) = (0.1, 1 << 15);
    let (mut var_d, mut var_res) = (Vec::new(), Vec::new());
    for seed in 0..16 {
        let mut rng = ChaCha8Rng::seed_from_u64(1300 + seed);
        let waves = RandomWaves::new(&mut rng, &sea, dt, n);
        let d = force.nonlinear_series(&waves, false);
        let l = waves.series(|w| force.transfer(w));
        var_d.push(d.iter().map(|x| x * x).sum::<f64>() / n as f64);
        let residual: Vec<f64> = d.iter().zip(&l).map(|(a, b)| a - b).collect();
        let r = zoh(&osc, dt, &residual, 2000);
        let x = &r.displacement_m;
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        var_res.push(x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (md, mr) = (mean(&var_d), mean(&var_res));
    // The standard error of each mean from the 16 series' own spread.
    let se = |v: &[f64], m: f64| {
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64 / v.len() as f64)
            .sqrt()
            / m
    };
    eprintln!(
        "Var D {:+e} (SE {:e}); residual response {:+e} (SE {:e})",
        md / drag.variance_n2 - 1.0,
        se(&var_d, md),
        mr / drag.residual_response_variance_m2 - 1.0,
        se(&var_res, mr)
    );
    // Measured: −1.7 % (standard error 0.6 %) and +0.19 % (standard error 5.0 %: the response
    // to the residual is a narrow-band process, 16 series of 55 min hold it no better). The
    // tolerances are ≈ 5 and 2 standard errors; a tighter residual check needs ~25 times the
    // series, a benchmark's budget, not a test's.
    assert!((md / drag.variance_n2 - 1.0).abs() < 0.03, "Var D");
    assert!(
        (mr / drag.residual_response_variance_m2 - 1.0).abs() < 0.1,
        "residual response"
    );
}

/// Wheeler stretching with partial wetting and the crests on the pile above the still water
/// level (OC3 levels of mode 1, 11 levels up to the transition at +10 m): in the linear limit
/// (H_s 0.25 m) the stretched modal force's σ tends to the unstretched one (measured −0.057 %,
/// the wet parts' midpoints against the depth quadrature's points; −0.47 % when the levels were
/// the mesh's nodes); at H_s 6 m the crests carry what the unstretched column cannot: +4.2 %
/// against −11.7 % without them. Over 12 records (seeds 0–11): −0.055 % ± 0.011 %, +4.21 % ±
/// 0.37 %, −11.71 % ± 0.14 % (one standard deviation); windows ≈ 3–4 standard deviations
/// around them (the linear limit's from its bias).
#[test]
fn wheeler_stretching_with_the_crests_tends_to_the_linear_column() {
    use stochtower::model::monopile::Monopile;
    use stochtower::waves::loads::{monopile_splash_levels, monopile_wet_levels, ModalWaveForce};
    let oc3 = Monopile::oc3();
    let beam = oc3.beam(20);
    let mode = &beam.modes(120, 1).unwrap()[0];
    let z = beam.node_heights_m(120);
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 2.0,
        drag_coefficient: 1.0,
    };
    let levels = monopile_wet_levels(&z, &mode.shape, 20.0, pile);
    let splash = monopile_splash_levels(&z, &mode.shape, 20.0, 10.0, pile);
    assert_eq!(splash.len(), 12);
    let splash_length: f64 = splash.iter().map(|l| l.length_m).sum();
    assert!((splash_length - 10.0).abs() < 1e-9, "{splash_length}");
    let std = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt()
    };
    let ratios = |hs: f64| {
        let sea = SeaState::jonswap(hs, 10.0, 3.3);
        let plain = ModalWaveForce::new(sea, 20.0, levels.clone());
        let crests = plain.clone().with_splash_levels(splash.clone());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let waves = RandomWaves::new(&mut rng, &sea, 0.1, 1 << 16);
        let base = std(&plain.nonlinear_series(&waves, false));
        (
            std(&crests.nonlinear_series(&waves, true)) / base,
            std(&plain.nonlinear_series(&waves, true)) / base,
        )
    };
    let (small, _) = ratios(0.25);
    assert!((small - 1.0).abs() < 1.5e-3, "linear limit {small}");
    let (with, without) = ratios(6.0);
    assert!(with > 1.03 && with < 1.055, "with the crests {with}");
    assert!(without > 0.877 && without < 0.889, "without {without}");
}

/// The wave load's depth quadrature resolves e^{kz} independently of the beam's mesh: the
/// inertia part of the modal force transfer Σ φ L ρC_M A ω H_u(z) (drag left out: its Borgman
/// coefficient is itself a spectral integral per level) against Simpson's rule on 20 000
/// intervals of the wet length, with the dispersion relation and cosh k(z+d)/sinh kd written out
/// here and the 400-element mode between its nodes (0.27 m apart) by the cubic through 4.
/// On the reference's own mode the quadrature agrees to 5e-6 at every ω up to 8 rad/s (measured
/// 2e-7 at 2 rad/s, 1.5e-6 at 8: Gauss–Legendre's (kΔ)⁸ on the intervals a few metres down); on the
/// 120-element mode to 1e-4 (measured −2.7e-5 at every ω alike: the two meshes' mode shapes,
/// not the depth integral); the trapezoid rule on the 120-element nodes that the levels were before
/// is off by +0.5 % at 2 rad/s and by tens of per cent at 6 rad/s (measured here, and asserted,
/// so that the reference can tell).
#[test]
fn the_depth_quadrature_of_the_wave_load_is_independent_of_the_mesh() {
    use stochtower::model::monopile::Monopile;
    use stochtower::waves::loads::{
        depth_quadrature, mode_shape_at, monopile_wet_levels, ModalWaveForce,
    };

    let oc3 = Monopile::oc3();
    let beam = oc3.beam(20);
    let depth = oc3.water_depth_m;
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 2.0,
        drag_coefficient: 0.0,
    };
    let inertia = 1025.0 * 2.0 * PI * 9.0; // ρ C_M π D²/4 with D = 6 m
    let fine_z = beam.node_heights_m(400);
    let fine = &beam.modes(400, 1).unwrap()[0].shape;
    // Linear interpolation would be off by h²/4z² of φ ∝ z² near the clamped base (4e-4 at
    // 5 m): the cubic through 4 nodes (the library's, on the other mesh) is within 1e-6.
    let phi = |h: f64| mode_shape_at(&fine_z, fine, h);
    let k_of = |w: f64| {
        let mut k = w * w / 9.80665;
        for _ in 0..100 {
            let f = 9.80665 * k * (k * depth).tanh() - w * w;
            let df = 9.80665 * ((k * depth).tanh() + k * depth / (k * depth).cosh().powi(2));
            k -= f / df;
        }
        k
    };
    let reference = |w: f64| {
        let k = k_of(w);
        let n = 20_000;
        let h = depth / n as f64;
        let g = |i: usize| {
            let height = i as f64 * h; // above the mudline
            phi(height) * inertia * w * w * (k * height).cosh() / (k * depth).sinh()
        };
        (0..=n)
            .map(|i| {
                let c = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c * g(i)
            })
            .sum::<f64>()
            * h
            / 3.0
    };
    let mode = &beam.modes(120, 1).unwrap()[0];
    let z = beam.node_heights_m(120);
    let levels = monopile_wet_levels(&z, &mode.shape, depth, pile);
    assert_eq!(levels.len(), depth_quadrature(depth).len());
    let force = ModalWaveForce::new(SeaState::jonswap(3.0, 8.0, 3.3), depth, levels);
    let trapezoid = |w: f64| {
        let k = k_of(w);
        let wet: Vec<usize> = (0..z.len()).filter(|&j| z[j] <= depth + 1e-9).collect();
        wet.iter()
            .map(|&j| {
                let below = if j > 0 { 0.5 * (z[j] - z[j - 1]) } else { 0.0 };
                let above = if j + 1 < z.len() && z[j + 1] <= depth + 1e-9 {
                    0.5 * (z[j + 1] - z[j])
                } else {
                    0.0
                };
                (below + above) * mode.shape[j] * inertia * w * w * (k * z[j]).cosh()
                    / (k * depth).sinh()
            })
            .sum::<f64>()
    };
    let same_mesh = ModalWaveForce::new(
        SeaState::jonswap(3.0, 8.0, 3.3),
        depth,
        monopile_wet_levels(&fine_z, fine, depth, pile),
    );
    let (mut worst, mut worst_same): (f64, f64) = (0.0, 0.0);
    for w in [0.3, 0.6, 1.0, 2.0, 3.0, 4.0, 6.0, 8.0] {
        let want = reference(w);
        let got = force.transfer(w).norm();
        worst = worst.max((got / want - 1.0).abs());
        let same = same_mesh.transfer(w).norm() / want - 1.0;
        worst_same = worst_same.max(same.abs());
        eprintln!(
            "ω {w}: quadrature {same:+.2e} (400 elements), {:+.2e} (120), trapezoid on the 120 nodes {:+.2e}",
            got / want - 1.0,
            trapezoid(w) / want - 1.0
        );
    }
    assert!(
        worst_same < 5e-6,
        "quadrature on the reference's mode: {worst_same:e}"
    );
    assert!(worst < 1e-4, "worst {worst:e}");
    assert!(trapezoid(2.0) / reference(2.0) - 1.0 > 2e-3);
    assert!(trapezoid(6.0) / reference(6.0) - 1.0 > 0.1);
}

/// The band the engines resolve, [0.4 ω_p, 12 ω_p], and the variance outside it, against the
/// Pierson–Moskowitz closed form ∫_ω^∞ S dω = (H_s²/16)(1 − e^{−1.25 (ω_p/ω)⁴}).
#[test]
fn the_variance_outside_the_band_is_the_closed_form_tail() {
    let sea = SeaState::pierson_moskowitz(6.0, 10.0);
    let wp = 2.0 * PI / 10.0;
    let (lo, hi) = sea.band_rad_per_s();
    assert!((lo / (0.4 * wp) - 1.0).abs() < 1e-15 && (hi / (12.0 * wp) - 1.0).abs() < 1e-15);
    let m0 = 36.0 / 16.0;
    let tail = |w: f64| m0 * (1.0 - (-1.25 * (wp / w).powi(4)).exp());
    let want = (m0 - tail(lo)) + tail(hi);
    let got = sea.variance_outside_band_m2();
    assert!((got / want - 1.0).abs() < 1e-8, "{got} against {want}");
    // 5/4 · 12⁻⁴ of the variance, as the band's documentation says.
    assert!((got / m0 / (1.25 / 12f64.powi(4)) - 1.0).abs() < 1e-3);
}

/// The OC3 monopile's first mode (60 elements) under a JONSWAP sea (H_s 6 m, T_p 10 s, γ 3.3),
/// its pile with Morison's C_M 2 and the given C_D.
fn oc3_modal_wave_force(drag_coefficient: f64) -> stochtower::waves::loads::ModalWaveForce {
    use stochtower::model::monopile::Monopile;
    use stochtower::waves::loads::{monopile_wet_levels, ModalWaveForce};
    let beam = Monopile::oc3().beam(20);
    let mode = &beam.modes(60, 1).unwrap()[0];
    let pile = Morison {
        density_kg_per_m3: 1025.0,
        diameter_m: 6.0,
        inertia_coefficient: 2.0,
        drag_coefficient,
    };
    ModalWaveForce::new(
        SeaState::jonswap(6.0, 10.0, 3.3),
        20.0,
        monopile_wet_levels(&beam.node_heights_m(60), &mode.shape, 20.0, pile),
    )
}

/// The inertia part of the modal wave force alone: with no drag (C_D = 0) the whole linearised
/// force is inertia, so `inertia_variance_n2` (its own sum over the levels) equals the force
/// variance from the complex transfer H_F.
#[test]
fn without_drag_the_modal_force_is_its_inertia_part() {
    let force = oc3_modal_wave_force(0.0);
    let (inertia, total) = (force.inertia_variance_n2(), force.variance_n2());
    assert!(total > 0.0);
    assert!(
        (inertia / total - 1.0).abs() < 1e-9,
        "{inertia} against {total}"
    );
}

/// The mode between the nodes: linear on a mesh of fewer than 4 nodes, the cubic through the 4
/// around the height otherwise (so a cubic is reproduced exactly, to rounding).
#[test]
fn the_mode_between_nodes_is_linear_on_short_meshes_and_cubic_otherwise() {
    use stochtower::waves::loads::mode_shape_at;
    assert!((mode_shape_at(&[0.0, 10.0, 20.0], &[0.0, 0.5, 2.0], 15.0) - 1.25).abs() < 1e-15);
    assert!((mode_shape_at(&[0.0, 10.0], &[0.0, 1.0], 2.5) - 0.25).abs() < 1e-15);
    let x: Vec<f64> = (0..8).map(|k| 3.0 * k as f64).collect();
    let f = |z: f64| 0.1 + 0.02 * z - 0.003 * z * z + 1e-4 * z * z * z;
    let y: Vec<f64> = x.iter().map(|&z| f(z)).collect();
    for z in [0.5, 4.0, 10.7, 19.9, 20.5] {
        assert!((mode_shape_at(&x, &y, z) - f(z)).abs() < 1e-12, "{z}");
    }
    // Only the 4 nodes around the height count: a far node changed moves nothing.
    let mut far = y.clone();
    far[0] += 1.0;
    far[7] += 1.0;
    assert_eq!(mode_shape_at(&x, &far, 10.7), mode_shape_at(&x, &y, 10.7));
}

/// The response variance integrates over the sea state's band only, as every route does: a
/// mode resonating above the band (ω₀ = 20 ω_p) and one inside it, against Simpson's rule on
/// [0.4 ω_p, 12 ω_p] (200 000 intervals) of |H|² S_F.
#[test]
fn the_response_variance_covers_the_band_and_its_resonance_only() {
    use stochtower::model::oscillator::Oscillator;
    let force = oc3_modal_wave_force(1.0);
    let sea = force.sea;
    let (lo, hi) = sea.band_rad_per_s();
    let wp = sea.peak_rad_per_s();
    for w0 in [2.9, 20.0 * wp] {
        let osc = Oscillator::from_damping_ratio(4e5, w0 * w0 * 4e5, 0.05);
        let n = 200_000;
        let h = (hi - lo) / n as f64;
        let want: f64 = (0..=n)
            .map(|i| {
                let w = lo + h * i as f64;
                let c = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                c * osc.transfer_squared(w) * force.psd(w)
            })
            .sum::<f64>()
            * h
            / 3.0;
        let got = force.response_variance_m2(&osc);
        assert!(
            (got / want - 1.0).abs() < 1e-6,
            "ω₀ {w0}: {got} against {want}"
        );
    }
}
