//! The fatigue engine against published and independently derived values: the ASTM E1049-85
//! rainflow example, a sine, DNV-RP-C203's curves, the narrow-band damage in closed form
//! (incomplete gamma functions written here through erfc), and the spectral methods against
//! rainflow counting of a long Gaussian record synthesised from the same PSD.

use std::f64::consts::PI;

use rand::RngExt;
use rand_chacha::rand_core::SeedableRng;
use stochtower::fatigue::rainflow::{count, Cycle};
use stochtower::fatigue::sn::{damage_equivalent_range, miner, thickness_factor, SnCurve};
use stochtower::fatigue::spectral::{
    cycle_rate_hz, damage_rate, range_moment_rate, range_rate_density, tovo_benasciutti_weight,
    Method, Moments,
};

fn counts_by_range(cycles: &[Cycle]) -> Vec<(f64, f64)> {
    let mut table: Vec<(f64, f64)> = Vec::new();
    for c in cycles {
        match table.iter_mut().find(|(r, _)| (*r - c.range).abs() < 1e-12) {
            Some(entry) => entry.1 += c.count,
            None => table.push((c.range, c.count)),
        }
    }
    table.sort_by(|a, b| a.0.total_cmp(&b.0));
    table
}

/// ASTM E1049-85, §5.4.4 and its Table 4: −2, 1, −3, 5, −1, 3, −4, 4, −2.
#[test]
fn rainflow_reproduces_the_astm_example_table() {
    let cycles = count(&[-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0]);
    assert_eq!(
        counts_by_range(&cycles),
        vec![(3.0, 0.5), (4.0, 1.5), (6.0, 0.5), (8.0, 1.0), (9.0, 0.5)]
    );
    // The full cycle is the one of range 4 between −1 and 3: mean 1.
    let full: Vec<&Cycle> = cycles.iter().filter(|c| c.count == 1.0).collect();
    assert_eq!(full.len(), 1);
    assert_eq!((full[0].range, full[0].mean), (4.0, 1.0));
}

/// A sine of amplitude A over 100 periods: one cycle of range 2A per period (99.5 counted: the
/// ends are half ranges of A), nothing else but those two half cycles.
#[test]
fn rainflow_of_a_sine_counts_one_cycle_per_period_at_twice_the_amplitude() {
    let amplitude = 3.0;
    let series: Vec<f64> = (0..=100 * 64)
        .map(|i| amplitude * (2.0 * PI * i as f64 / 64.0).sin())
        .collect();
    let table = counts_by_range(&count(&series));
    let full: f64 = table
        .iter()
        .filter(|(r, _)| (r - 2.0 * amplitude).abs() < 1e-9)
        .map(|e| e.1)
        .sum();
    assert_eq!(full, 99.5);
    let rest: f64 = table
        .iter()
        .filter(|(r, _)| (r - 2.0 * amplitude).abs() >= 1e-9)
        .map(|e| e.1)
        .sum();
    assert_eq!(rest, 1.0);
}

/// DNV-RP-C203 in air: knees at 52.63 MPa (D) and 46.78 MPa (E), continuous there; the
/// thickness effect (t/25 mm)^0.2 above 25 mm; Miner and the damage-equivalent range.
#[test]
fn dnv_curves_knees_thickness_miner_and_del() {
    let (d, e) = (SnCurve::dnv_d(), SnCurve::dnv_e());
    // (10^12.164 / 10⁷)^(1/3) = 52.64: the standard's table rounds to 52.63.
    assert!((d.knee_mpa() - 52.63).abs() < 0.02, "{}", d.knee_mpa());
    assert!((e.knee_mpa() - 46.78).abs() < 0.02, "{}", e.knee_mpa());
    for c in [d, e] {
        let k = c.knee_mpa();
        let (above, below) = (c.cycles(k * (1.0 + 1e-9)), c.cycles(k * (1.0 - 1e-9)));
        assert!((above / 1e7 - 1.0).abs() < 2e-3 && (below / 1e7 - 1.0).abs() < 2e-3);
    }
    // 100 MPa on curve D: N = 10^12.164 / 10⁶; 20 MPa on the second slope: 10^15.606 / 20⁵.
    assert!((d.cycles(100.0) / 10f64.powf(6.164) - 1.0).abs() < 1e-12);
    assert!((d.cycles(20.0) / (10f64.powf(15.606) / 20f64.powi(5)) - 1.0).abs() < 1e-12);
    assert!((thickness_factor(0.05, 0.2) - 2f64.powf(0.2)).abs() < 1e-15);
    assert_eq!(thickness_factor(0.02, 0.2), 1.0);
    let cycles = [(100.0, 1000.0), (20.0, 1e6)];
    let expected = 1000.0 / d.cycles(100.0) + 1e6 / d.cycles(20.0);
    assert!((miner(&d, cycles) - expected).abs() < 1e-15);
    // DEL with m = 4 over N_eq = 10⁷: (1000·100⁴ + 10⁶·20⁴)/10⁷, to the 1/4.
    let del = damage_equivalent_range(cycles, 4.0, 1e7);
    assert!((del - ((1000.0 * 1e8 + 1e6 * 1.6e5) / 1e7f64).powf(0.25)).abs() < 1e-12);
}

/// Γ(s, x) for half-integer s through Γ(1/2, x) = √π erfc(√x) and Γ(s + 1, x) = sΓ(s, x) +
/// x^s e^{−x}: an independent route to the narrow-band damage of a bilinear curve.
fn upper_gamma_half_integer(s: f64, x: f64) -> f64 {
    let mut a = 0.5;
    let mut g = PI.sqrt() * libm::erfc(x.sqrt());
    while a + 0.5 < s + 1e-12 {
        g = a * g + x.powf(a) * (-x).exp();
        a += 1.0;
    }
    assert!((a - s).abs() < 1e-12, "s must be a half-integer");
    g
}

fn band(omega_hz: &[(f64, f64, f64)]) -> (Vec<f64>, Vec<f64>) {
    // Peaks (centre Hz, width Hz, height) on 0 … 6 Hz, 60 000 points.
    let omega: Vec<f64> = (0..=60_000)
        .map(|i| 2.0 * PI * 6.0 * i as f64 / 60_000.0)
        .collect();
    let psd = omega
        .iter()
        .map(|w| {
            omega_hz
                .iter()
                .map(|(c, b, h)| {
                    let (c, b) = (2.0 * PI * c, 2.0 * PI * b);
                    h * (-(w - c).powi(2) / (2.0 * b * b)).exp()
                })
                .sum()
        })
        .collect();
    (omega, psd)
}

/// Narrow-band damage: one slope in closed form, ν₀ (2√2 σ)^m Γ(1 + m/2) / a; curve D's two
/// slopes through the incomplete gamma functions at z = S_knee² / (8σ²).
#[test]
fn narrow_band_damage_matches_its_closed_forms() {
    let (omega, psd) = band(&[(0.3, 0.01, 400.0)]);
    let m = Moments::of_psd(&omega, &psd);
    let sigma = m.l0.sqrt();
    let nu0 = m.zero_upcrossing_rate_hz();
    assert!(m.alpha2() > 0.99, "{}", m.alpha2());
    let one_slope = SnCurve {
        m2: None,
        log10_a2: None,
        ..SnCurve::dnv_d()
    };
    let a1 = 10f64.powf(12.164);
    let closed = nu0 * (2.0 * 2f64.sqrt() * sigma).powi(3) * libm::tgamma(2.5) / a1;
    let ours = damage_rate(Method::NarrowBand, &m, &one_slope, 1.0);
    assert!((ours / closed - 1.0).abs() < 1e-9, "{ours:e} vs {closed:e}");
    // Bilinear: ranges above the knee on m₁ = 3 (upper Γ), below on m₂ = 5 (lower γ).
    let d = SnCurve::dnv_d();
    let z = d.knee_mpa().powi(2) / (8.0 * sigma * sigma);
    let a2 = 10f64.powf(15.606);
    let root = 2.0 * 2f64.sqrt() * sigma;
    let closed = nu0
        * (root.powi(3) / a1 * upper_gamma_half_integer(2.5, z)
            + root.powi(5) / a2 * (libm::tgamma(3.5) - upper_gamma_half_integer(3.5, z)));
    let ours = damage_rate(Method::NarrowBand, &m, &d, 1.0);
    assert!((ours / closed - 1.0).abs() < 1e-8, "{ours:e} vs {closed:e}");
    // One Rayleigh cycle per zero up-crossing.
    assert!((cycle_rate_hz(Method::NarrowBand, &m) / nu0 - 1.0).abs() < 1e-10);
    // An ideal narrow band (α₁ = α₂ = 1: Dirlik's D₁ vanishes) stays finite and narrow-band.
    let w0 = 2.0 * PI * 0.3;
    let ideal = Moments {
        l0: m.l0,
        l1: w0 * m.l0,
        l2: w0 * w0 * m.l0,
        l4: w0.powi(4) * m.l0,
    };
    for method in [Method::Dirlik, Method::TovoBenasciutti] {
        let d = damage_rate(method, &ideal, &one_slope, 1.0);
        let reference = damage_rate(Method::NarrowBand, &ideal, &one_slope, 1.0);
        assert!(
            (d / reference - 1.0).abs() < 0.01,
            "{method:?}: {d:e} vs {reference:e}"
        );
    }
    // For a narrow band the three methods agree (measured within 1 %).
    for method in [Method::Dirlik, Method::TovoBenasciutti] {
        let other = damage_rate(method, &m, &one_slope, 1.0);
        assert!(
            (other / closed_one(&m, a1) - 1.0).abs() < 0.03,
            "{method:?}: {other:e}"
        );
    }
    // And rainflow on a Gaussian record of the same spectrum (2²² samples of 0.05 s, 58 h,
    // about 63 000 cycles) counts the same damage within 3 %.
    let (dt, n) = (0.05, 1usize << 22);
    let series = synthesise(&omega, &psd, dt, n, 3);
    let cycles: Vec<(f64, f64)> = count(&series).iter().map(|c| (c.range, c.count)).collect();
    let rainflow = miner(&one_slope, cycles.iter().copied()) / (n as f64 * dt);
    for method in [Method::NarrowBand, Method::Dirlik, Method::TovoBenasciutti] {
        let spectral = damage_rate(method, &m, &one_slope, 1.0);
        assert!(
            (spectral / rainflow - 1.0).abs() < 0.03,
            "{method:?}: {spectral:e} vs rainflow {rainflow:e}"
        );
    }
}

fn closed_one(m: &Moments, a1: f64) -> f64 {
    m.zero_upcrossing_rate_hz() * (2.0 * 2f64.sqrt() * m.l0.sqrt()).powi(3) * libm::tgamma(2.5) / a1
}

/// A bimodal stress PSD (the tower's first mode and a higher one): a Gaussian record
/// synthesised from it (random phases, one inverse FFT, 2²² samples of 0.02 s), counted by
/// rainflow, against the spectral methods' damage and DEL.
#[test]
fn spectral_methods_follow_rainflow_on_a_broad_band_gaussian_record() {
    let (omega, psd) = band(&[(0.3, 0.02, 300.0), (1.5, 0.08, 25.0)]);
    let m = Moments::of_psd(&omega, &psd);
    let alpha2 = m.alpha2();
    assert!(alpha2 > 0.3 && alpha2 < 0.8, "α₂ {alpha2}");
    let (dt, n) = (0.02, 1usize << 22);
    let series = synthesise(&omega, &psd, dt, n, 7);
    let duration = n as f64 * dt;
    let cycles: Vec<(f64, f64)> = count(&series).iter().map(|c| (c.range, c.count)).collect();
    let curve = SnCurve {
        m2: None,
        log10_a2: None,
        ..SnCurve::dnv_d()
    };
    let rainflow = miner(&curve, cycles.iter().copied()) / duration;
    let del_rainflow = damage_equivalent_range(cycles.iter().copied(), 4.0, duration);
    let nb = damage_rate(Method::NarrowBand, &m, &curve, 1.0);
    let dk = damage_rate(Method::Dirlik, &m, &curve, 1.0);
    let tb = damage_rate(Method::TovoBenasciutti, &m, &curve, 1.0);
    let del = |method| (range_moment_rate(method, &m, 4.0)).powf(0.25);
    // Lutes & Larsen's single-moment method, (2√2)^m Γ(1 + m/2) λ_{2/m}^{m/2} / (2π a): a third
    // spectral estimate, written here.
    let l23: f64 = omega
        .windows(2)
        .zip(psd.windows(2))
        .map(|(w, p)| {
            0.5 * (w[1] - w[0]) * (w[0].powf(2.0 / 3.0) * p[0] + w[1].powf(2.0 / 3.0) * p[1])
        })
        .sum();
    let single_moment = (2.0 * 2f64.sqrt()).powi(3) * libm::tgamma(2.5) * l23.powf(1.5)
        / (2.0 * PI * 10f64.powf(12.164));
    // Every peak starts a rainflow range: cycles per second at the peak rate (Dirlik's too).
    let total: f64 = cycles.iter().map(|c| c.1).sum();
    assert!((total / duration / m.peak_rate_hz() - 1.0).abs() < 2e-3);
    assert!((cycle_rate_hz(Method::Dirlik, &m) / m.peak_rate_hz() - 1.0).abs() < 1e-6);
    let b = tovo_benasciutti_weight(&m);
    let tb_rate = b * m.zero_upcrossing_rate_hz() + (1.0 - b) * m.peak_rate_hz();
    assert!((cycle_rate_hz(Method::TovoBenasciutti, &m) / tb_rate - 1.0).abs() < 1e-6);
    // Narrow-band is conservative for a broad band.
    assert!(nb > 1.1 * rainflow);
    // Measured over five seeds (rainflow's spread 0.1 %): NB 1.335, Dirlik 0.922, TB 0.962 and
    // the single-moment method 0.908 of rainflow; DEL (m = 4) Dirlik and TB −3.1 %. The
    // spectral methods' known accuracy on a bimodal spectrum is about 10 %; α₂ = 0.556, b = 0.596.
    for (name, estimate) in [("Dirlik", dk), ("TB", tb), ("single-moment", single_moment)] {
        assert!(
            (estimate / rainflow - 1.0).abs() < 0.10,
            "{name} {estimate:e} vs rainflow {rainflow:e}"
        );
    }
    assert!(tb > dk, "TB sits between Dirlik and rainflow here");
    // The range distribution: the fraction of rainflow cycles below 2σZ against Dirlik's,
    // measured 0.2545 / 0.2321, 0.4981 / 0.4924, 0.7751 / 0.7712, 0.9434 / 0.9512 at Z = 0.25,
    // 0.5, 1, 2. (Dirlik's exponential term, which holds the small ranges, does almost no damage
    // here, and rainflow cannot tell its Q apart from a Q 20 % smaller.)
    let sd = m.l0.sqrt();
    for z in [0.25, 0.5, 1.0, 2.0] {
        let s_max = 2.0 * sd * z;
        let below: f64 = cycles
            .iter()
            .filter(|c| c.0 < s_max)
            .map(|c| c.1)
            .sum::<f64>()
            / total;
        let steps = 20_000;
        let h = s_max / steps as f64;
        let dirlik: f64 = (0..steps)
            .map(|i| h * range_rate_density(Method::Dirlik, &m, (i as f64 + 0.5) * h))
            .sum::<f64>()
            / m.peak_rate_hz();
        assert!(
            (below - dirlik).abs() < 0.03,
            "Z < {z}: rainflow {below} vs Dirlik {dirlik}"
        );
    }
    // Pinned to their measured ratios (±2 %, ten times the seeds' spread), so that a change of
    // either formula shows: the published accuracy above is too loose to notice one.
    assert!(
        (dk / rainflow - 0.922).abs() < 0.02,
        "Dirlik {}",
        dk / rainflow
    );
    assert!((tb / rainflow - 0.962).abs() < 0.02, "TB {}", tb / rainflow);
    for method in [Method::Dirlik, Method::TovoBenasciutti] {
        assert!((del(method) / del_rainflow - 1.0).abs() < 0.05);
    }
}

/// A Gaussian record of the one-sided PSD (random phases, one inverse FFT).
fn synthesise(omega: &[f64], psd: &[f64], dt: f64, n: usize, seed: u64) -> Vec<f64> {
    let d_omega = 2.0 * PI / (n as f64 * dt);
    let psd_at = |w: f64| {
        let k = (w / omega[1]).floor() as usize;
        if k + 1 >= omega.len() {
            return 0.0;
        }
        let t = w / omega[1] - k as f64;
        psd[k] * (1.0 - t) + psd[k + 1] * t
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut planner = realfft::RealFftPlanner::<f64>::new();
    let c2r = planner.plan_fft_inverse(n);
    let mut bins = c2r.make_input_vec();
    let last = bins.len() - 1;
    for (k, bin) in bins.iter_mut().enumerate() {
        if k == 0 || k == last {
            continue;
        }
        let amplitude = (2.0 * psd_at(k as f64 * d_omega) * d_omega).sqrt();
        let phase: f64 = rng.random::<f64>() * 2.0 * PI;
        *bin = realfft::num_complex::Complex::from_polar(0.5 * amplitude, phase);
    }
    let mut series = c2r.make_output_vec();
    c2r.process(&mut bins, &mut series).unwrap();
    series
}

/// Extremes over 600 s of a Gaussian response (ν₀ 0.3 Hz): the Poisson–Rice quantiles in closed
/// form and by bisection on the rate agree; the mean of that distribution, integrated here, is
/// Davenport's expected maximum to its asymptotic accuracy.
#[test]
fn the_maximum_over_a_duration_follows_rice_poisson_and_davenport() {
    use stochtower::fatigue::extremes::{
        davenport_expected_max, gaussian_max_quantile, gaussian_upcrossing_rate_hz, max_cdf,
        max_quantile,
    };
    let (mean, std, nu0, t) = (3.0, 0.45, 0.3, 600.0);
    let rate = |a: f64| gaussian_upcrossing_rate_hz(mean, std, nu0, a);
    for p in [0.5, 0.9, 0.99] {
        let closed = gaussian_max_quantile(mean, std, nu0, t, p);
        let bisected = max_quantile(rate, t, p, mean, mean + 20.0 * std);
        assert!(
            (closed - bisected).abs() < 1e-9,
            "{p}: {closed} vs {bisected}"
        );
        assert!((max_cdf(rate(closed), t) - p).abs() < 1e-12);
    }
    // Median: μ + σ √(2 ln(ν₀T / ln 2)) = 3 + 0.45 · √(2 ln 259.69) = 4.4969 m.
    let median = gaussian_max_quantile(mean, std, nu0, t, 0.5);
    assert!((median - (3.0 + 0.45 * (2.0 * (180.0 / 2f64.ln()).ln()).sqrt())).abs() < 1e-12);
    // E[max] = ∫ a dF over the Poisson law (its mass below the mean is e^{−ν₀T} ≈ 7e-79).
    let (lo, hi, steps) = (mean, mean + 12.0 * std, 200_000);
    let h = (hi - lo) / steps as f64;
    let mut expected = lo;
    for i in 0..steps {
        let a = lo + (i as f64 + 0.5) * h;
        expected += h * (1.0 - max_cdf(rate(a), t));
    }
    // The library's mean maximum of the same Gaussian crossing model (its quadrature).
    let model = stochtower::fatigue::extremes::CrossingModel::Gaussian {
        mean,
        std,
        nu0_hz: nu0,
    };
    let library = model.expected_max(t);
    assert!(
        ((library - expected) / (expected - mean)).abs() < 1e-6,
        "{library} vs {expected}"
    );
    let davenport = davenport_expected_max(mean, std, nu0, t);
    // Davenport's formula is the first two terms of the asymptotic expansion in 1/√(2 ln ν₀T):
    // measured −0.71 % of the mean excursion here.
    assert!(
        ((expected - mean) / (davenport - mean) - 1.0).abs() < 0.01,
        "{expected} vs Davenport {davenport}"
    );
}

/// Rice's Gaussian up-crossing rates tabulated on ±8σ about the mean, 801 levels (the shape of
/// a PDE's tabulated rates).
fn rice_table(mean: f64, std: f64, nu0: f64) -> (Vec<f64>, Vec<f64>) {
    use stochtower::fatigue::extremes::gaussian_upcrossing_rate_hz;
    let levels: Vec<f64> = (0..=801)
        .map(|i| mean - 8.0 * std + 16.0 * std * i as f64 / 801.0)
        .collect();
    let rates = levels
        .iter()
        .map(|x| gaussian_upcrossing_rate_hz(mean, std, nu0, *x))
        .collect();
    (levels, rates)
}

/// Level-crossing damage (the PDE's route): with Rice's Gaussian rates tabulated on ±8σ it is
/// the narrow-band damage, in closed form for one slope and against the spectral integral for
/// curve D; a cut-off removes what lies below it.
#[test]
fn level_crossing_damage_of_gaussian_rates_is_the_narrow_band_damage() {
    use stochtower::fatigue::level_crossing::{damage_rate as lc_damage, CrossingRates};
    let (mean, std, nu0) = (0.2, 0.08, 0.34);
    // 1 m of top displacement ↦ 250 MPa at the section.
    let c = 250.0;
    let (levels, rates) = rice_table(mean, std, nu0);
    let table = CrossingRates {
        levels: &levels,
        rates_hz: &rates,
    };
    let one_slope = SnCurve {
        m2: None,
        log10_a2: None,
        ..SnCurve::dnv_d()
    };
    let sigma_s = c * std;
    let closed =
        nu0 * (2.0 * 2f64.sqrt() * sigma_s).powi(3) * libm::tgamma(2.5) / 10f64.powf(12.164);
    let ours = lc_damage(&table, mean, c, &one_slope);
    // The rates are linear between levels 0.02σ apart: measured +6.7e-5 here, +3.2e-4 for
    // curve D, +8.6e-5 with the cut-off (deterministic quadrature errors: held to about twice
    // each).
    assert!(
        (ours / closed - 1.0).abs() < 1.5e-4,
        "{ours:e} vs {closed:e}"
    );
    // Curve D against the narrow-band spectral integral of a PSD with the same σ and ν₀.
    let w0 = 2.0 * PI * nu0;
    let m = Moments {
        l0: sigma_s * sigma_s,
        l1: w0 * sigma_s * sigma_s,
        l2: w0 * w0 * sigma_s * sigma_s,
        l4: w0.powi(4) * sigma_s * sigma_s,
    };
    let d = SnCurve::dnv_d();
    let spectral = damage_rate(Method::NarrowBand, &m, &d, 1.0);
    let ours = lc_damage(&table, mean, c, &d);
    assert!(
        (ours / spectral - 1.0).abs() < 6e-4,
        "{ours:e} vs {spectral:e}"
    );
    // A cut-off at the knee: only the first slope's share remains (the upper incomplete Γ).
    let cut = SnCurve {
        cutoff_mpa: Some(d.knee_mpa()),
        ..d
    };
    let z = d.knee_mpa().powi(2) / (8.0 * sigma_s * sigma_s);
    let upper = nu0 * (2.0 * 2f64.sqrt() * sigma_s).powi(3) / 10f64.powf(12.164)
        * upper_gamma_half_integer(2.5, z);
    let ours = lc_damage(&table, mean, c, &cut);
    assert!((ours / upper - 1.0).abs() < 2e-4, "{ours:e} vs {upper:e}");
}

/// The rest of the level-crossing route on the same Gaussian table (Rice's rates on ±8σ, 801
/// levels): the m-th range moment (the DEL's) is ν₀ (2√2 σ_S)^m Γ(1 + m/2) (Rayleigh ranges),
/// the range density per cycle the Rayleigh density S/(4σ_S²) e^{−S²/8σ_S²}; the tabulated
/// crossing model's tail beyond its last level is the exponential through its last two
/// positive points (a secant of the concave log-rate: above the Gaussian, on the safe side);
/// the maximum over 10 minutes and an hour of the tabulated model has the Gaussian quantiles
/// μ + σ √(2 ln(ν₀T/−ln p)), written out here.
#[test]
fn level_crossing_moments_densities_tails_and_maxima_of_gaussian_rates() {
    use stochtower::fatigue::extremes::{gaussian_upcrossing_rate_hz, CrossingModel};
    use stochtower::fatigue::level_crossing::{
        range_density, range_moment_rate as lc_moment, CrossingRates,
    };
    let (mean, std, nu0) = (0.2, 0.08, 0.34);
    let c = 250.0;
    let sigma_s = c * std;
    let (levels, rates) = rice_table(mean, std, nu0);
    let table = CrossingRates {
        levels: &levels,
        rates_hz: &rates,
    };
    for m in [3.0, 4.0, 5.0] {
        let closed = nu0 * (2.0 * 2f64.sqrt() * sigma_s).powf(m) * libm::tgamma(1.0 + m / 2.0);
        let ours = lc_moment(&table, mean, c, m);
        // Linear rates between levels 0.02σ apart: measured within 3e-4.
        assert!(
            (ours / closed - 1.0).abs() < 1e-3,
            "m {m}: {ours:e} vs {closed:e}"
        );
    }
    let ranges: Vec<f64> = (0..=100)
        .map(|i| 8.0 * sigma_s * i as f64 / 100.0)
        .collect();
    let density = range_density(&table, mean, c, &ranges);
    let rayleigh =
        |s: f64| s / (4.0 * sigma_s * sigma_s) * (-s * s / (8.0 * sigma_s * sigma_s)).exp();
    let peak = rayleigh(2.0 * sigma_s);
    for (s, d) in ranges.iter().zip(&density).skip(1) {
        assert!(
            (d - rayleigh(*s)).abs() < 2e-3 * peak,
            "S {s}: {d} vs {}",
            rayleigh(*s)
        );
    }

    // A table that stops at μ + 3σ.
    let short: Vec<usize> = (0..levels.len())
        .filter(|k| levels[*k] <= mean + 3.0 * std)
        .collect();
    let (l, r): (Vec<f64>, Vec<f64>) = short.iter().map(|k| (levels[*k], rates[*k])).unzip();
    let n = l.len();
    let tabulated = CrossingModel::Tabulated {
        levels: l.clone(),
        rates_hz: r.clone(),
    };
    let slope = (r[n - 1] / r[n - 2]).ln() / (l[n - 1] - l[n - 2]);
    assert!(slope < 0.0);
    for z in [3.5, 4.0, 6.0] {
        let a = mean + z * std;
        let expected = r[n - 1] * (slope * (a - l[n - 1])).exp();
        let got = tabulated.rate_hz(a);
        assert!(
            (got / expected - 1.0).abs() < 1e-12,
            "z {z}: {got} vs {expected}"
        );
        let gaussian = gaussian_upcrossing_rate_hz(mean, std, nu0, a);
        assert!(
            got > gaussian && got < r[n - 1],
            "z {z}: tail {got}, Gaussian {gaussian}"
        );
    }

    // Maxima of the full table against the Gaussian's closed form.
    let full = CrossingModel::Tabulated {
        levels: levels.clone(),
        rates_hz: rates.clone(),
    };
    for duration in [600.0, 3600.0] {
        for p in [0.5, 0.9, 0.99] {
            let closed = mean + std * (2.0 * (nu0 * duration / -f64::ln(p)).ln()).sqrt();
            let got = full.max_quantile(duration, p);
            // The rates are linear between levels 0.02σ apart, a relative error of ≈ h²z²/8 in
            // ν⁺, so ≈ h²z/8 in the level: measured at most 1.3e-4 σ.
            assert!(
                (got - closed).abs() < 3e-4 * std,
                "T {duration} p {p}: {got} vs {closed}"
            );
        }
    }
}

/// The return level: the level a whose long-term rate Σ p_k ν_k⁺(a) is once per T_R. Two
/// Gaussian cases (p 0.7 and 0.3, different means and σ; one of them tabulated) for 1 and 50
/// years, against the root of Σ p_k ν₀_k e^{−(a−μ_k)²/2σ_k²} = 1/(T_R · 365.25 · 86 400 s)
/// found here by bisection; a single case has the closed form μ + σ √(2 ln(p ν₀ T_R)).
#[test]
fn return_levels_solve_the_long_term_rate_against_an_independent_root() {
    use stochtower::fatigue::extremes::{gaussian_upcrossing_rate_hz, CrossingModel};
    use stochtower::fatigue::lifetime::return_level;
    let a = CrossingModel::Gaussian {
        mean: 0.3,
        std: 0.1,
        nu0_hz: 0.33,
    };
    let levels: Vec<f64> = (0..=2000).map(|i| -0.5 + 2.0 * i as f64 / 2000.0).collect();
    let rates: Vec<f64> = levels
        .iter()
        .map(|x| gaussian_upcrossing_rate_hz(0.2, 0.06, 0.36, *x))
        .collect();
    let b = CrossingModel::Tabulated {
        levels,
        rates_hz: rates,
    };
    let year = 365.25 * 86_400.0;
    for period in [1.0, 50.0] {
        let target = 1.0 / (period * year);
        let rate = |x: f64| {
            0.7 * gaussian_upcrossing_rate_hz(0.3, 0.1, 0.33, x)
                + 0.3 * gaussian_upcrossing_rate_hz(0.2, 0.06, 0.36, x)
        };
        let (mut lo, mut hi) = (0.3, 2.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if rate(mid) > target {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let got = return_level(&[(0.7, &a), (0.3, &b)], period);
        assert!((got - lo).abs() < 1e-6, "{period} y: {got} vs {lo}");
        let single = return_level(&[(0.7, &a)], period);
        let closed = 0.3 + 0.1 * (2.0 * (0.7 * 0.33 * period * year).ln()).sqrt();
        assert!(
            (single - closed).abs() < 1e-9,
            "{period} y: {single} vs {closed}"
        );
    }
}

/// Dirlik and Tovo–Benasciutti (the 2005 weight b, Benasciutti & Tovo, FLife's "method 2")
/// against FLife 2.3 (PyPI; `FLife.Dirlik`, `FLife.TovoBenasciutti(...).get_life(C, k,
/// method="method 2")`, run once in a scratch venv on the band-limited PSDs named below, sampled
/// on 0–20 Hz at 10⁻⁴ Hz): seven spectra, α₂ from 0.28 to 0.96, unimodal and bimodal. FLife's
/// moments (∫ ωⁱ S df, ω = 2πf: our λᵢ) are the inputs here, and its damage per second 1/life
/// for N = C s_a^−k (amplitudes, C = 10¹²) is ours for N = C 2^k ΔS^−k (ranges).
#[test]
fn dirlik_and_tovo_benasciutti_match_flife_over_unimodal_and_bimodal_spectra() {
    // (name, [m0, m1, m2, m3, m4], α₂, [(k, Dirlik 1/s, TB 1/s)], b)
    #[allow(clippy::type_complexity)]
    let cases: [(&str, [f64; 5], f64, [(f64, f64, f64); 2], f64); 7] = [
        (
            "narrow unimodal 0.8-1.4 Hz",
            [
                25.000000000000004,
                172.77974196580476,
                1223.722381731603,
                8866.64173118015,
                65584.91805816036,
            ],
            0.9556765042962382,
            [
                (3.0, 5.123212178259601e-10, 5.051899715840482e-10),
                (5.0, 6.320175076981595e-08, 6.107681144446728e-08),
            ],
            0.5999350644276343,
        ),
        (
            "bimodal 0.1-0.15 + 5-6 Hz",
            [
                25.04050000000001,
                188.54425390151826,
                6000.689210720435,
                208083.36158703011,
                7249551.65243521,
            ],
            0.44537318115609387,
            [
                (3.0, 3.069842576646323e-10, 3.3594257491468824e-10),
                (5.0, 1.8367864541840666e-08, 2.1576489937617554e-08),
            ],
            0.1135881870898182,
        ),
        (
            "wide unimodal 0.2-4 Hz",
            [
                25.00065789473684,
                329.8759093434711,
                5540.346239387909,
                104446.76519755549,
                2100065.523633457,
            ],
            0.7646184358510167,
            [
                (3.0, 9.28805452887043e-10, 9.265052707880206e-10),
                (5.0, 1.0963107813311266e-07, 1.0214443272999247e-07),
            ],
            0.595545733258162,
        ),
        (
            "bimodal 0.1-0.12 + 4-4.5 Hz",
            [
                25.000400000000013,
                69.30698969010982,
                1439.096112563296,
                38230.577714527746,
                1024216.2723823481,
            ],
            0.2843940366690329,
            [
                (3.0, 1.1299536624557048e-10, 1.2850965803178085e-10),
                (5.0, 1.0170750500619704e-08, 1.162534176496906e-08),
            ],
            0.15836291311061432,
        ),
        (
            "bimodal 0.3-0.4 + 3-3.5 Hz",
            [
                25.021,
                146.14846104132397,
                2186.9645175306537,
                43053.35561028844,
                880368.9775264699,
            ],
            0.4659690164073243,
            [
                (3.0, 3.483815859380335e-10, 3.823116446834671e-10),
                (5.0, 3.766202363949174e-08, 3.919386990687832e-08),
            ],
            0.4200814791922707,
        ),
        (
            "bimodal 0.3-0.4 + 6-7 Hz",
            [
                24.0132,
                516.5532304738483,
                20115.536819571393,
                822500.0155025625,
                33784287.265688576,
            ],
            0.7062349847288096,
            [
                (3.0, 1.1548146246443418e-09, 1.1957386103050328e-09),
                (5.0, 8.80010895772238e-08, 9.31250247844765e-08),
            ],
            0.1754400308104258,
        ),
        (
            "bimodal 0.3-0.5 + 1.5-2 Hz",
            [
                25.006500000000006,
                232.5281218481022,
                2467.253386838071,
                27220.51948561842,
                304596.3790333363,
            ],
            0.8939740870349625,
            [
                (3.0, 6.571984116279693e-10, 6.454440342805389e-10),
                (5.0, 7.470417611301428e-08, 7.092377150451584e-08),
            ],
            0.3444328279673056,
        ),
    ];
    let mut worst: f64 = 0.0;
    for (name, m, alpha2, rates, b) in cases {
        let moments = Moments {
            l0: m[0],
            l1: m[1],
            l2: m[2],
            l4: m[4],
        };
        assert!((moments.alpha2() / alpha2 - 1.0).abs() < 1e-12, "{name}");
        assert!(
            (tovo_benasciutti_weight(&moments) / b - 1.0).abs() < 1e-9,
            "{name}: b"
        );
        for (k, dirlik, tb) in rates {
            let curve = SnCurve {
                m1: k,
                log10_a1: (1e12 * 2f64.powf(k)).log10(),
                m2: None,
                log10_a2: None,
                ..SnCurve::dnv_d()
            };
            for (method, flife) in [(Method::Dirlik, dirlik), (Method::TovoBenasciutti, tb)] {
                let ours = damage_rate(method, &moments, &curve, 1.0);
                let error = (ours / flife - 1.0).abs();
                worst = worst.max(error);
                // Measured 2.3e-11 at worst (the quadratures' agreement).
                assert!(
                    error < 1e-9,
                    "{name}, k {k}, {method:?}: {ours:e} against FLife {flife:e}"
                );
            }
        }
    }
    eprintln!("Dirlik and Tovo–Benasciutti against FLife: worst {worst:e}");
}

/// `fatigue::assess`, the layer every route's section fatigue goes through, on values written
/// out here: the damage factor SCF × (t/25 mm)^0.2 above 25 mm (1 at or below it, and without
/// the correction); the methods' names in order and their arithmetic (a·x + y where both are
/// present, a·x on the first term, x/y); one-slope narrow-band damage, cycles, life and DEL in
/// closed form (ν₀ (2√2 σ f)^m Γ(1 + m/2) / a, DEL^m′ = ν₀ (2√2 σ)^m′ Γ(1 + m′/2) without the
/// factor); rainflow of a cycle list by hand, its range density normalised with the first bin
/// half as wide.
#[test]
fn assessment_scales_records_and_names_every_method_as_written_out() {
    use stochtower::fatigue::assess::{FatigueSettings, MethodValues, SectionFatigue};
    let curve = SnCurve {
        m1: 3.0,
        log10_a1: 12.0,
        m2: None,
        log10_a2: None,
        knee_cycles: 1e7,
        cutoff_mpa: None,
    };
    let settings = FatigueSettings {
        curve,
        scf: 1.3,
        thickness_exponent: Some(0.2),
        wohler_exponent: 4.0,
        reference_cycles: 1e7,
    };
    let thick = 1.3 * 2.4f64.powf(0.2);
    assert!((settings.damage_factor(0.06) / thick - 1.0).abs() < 1e-14);
    assert!((settings.damage_factor(0.02) - 1.3).abs() < 1e-14);
    let plain = FatigueSettings {
        thickness_exponent: None,
        ..settings
    };
    assert!((plain.damage_factor(0.06) - 1.3).abs() < 1e-14);

    let x = MethodValues {
        narrow_band: Some(2.0),
        dirlik: Some(3.0),
        rainflow: Some(5.0),
        ..MethodValues::default()
    };
    let y = MethodValues {
        narrow_band: Some(10.0),
        dirlik: Some(20.0),
        tovo_benasciutti: Some(7.0),
        ..MethodValues::default()
    };
    assert_eq!(
        x.entries(),
        vec![("narrow_band", 2.0), ("dirlik", 3.0), ("rainflow", 5.0)]
    );
    let sum = MethodValues::axpy(0.5, &x, &y, false);
    assert_eq!(sum.entries(), vec![("narrow_band", 11.0), ("dirlik", 21.5)]);
    let first = MethodValues::axpy(0.5, &x, &y, true);
    assert_eq!(
        first.entries(),
        vec![("narrow_band", 1.0), ("dirlik", 1.5), ("rainflow", 2.5)]
    );
    let r = MethodValues::ratio(&x, &y);
    assert_eq!(r.entries(), vec![("narrow_band", 0.2), ("dirlik", 0.15)]);
    assert_eq!(
        x.map(|v| (v > 2.5).then_some(v * 2.0)).entries(),
        vec![("dirlik", 6.0), ("rainflow", 10.0)]
    );

    // A narrow band at 0.3 Hz, σ² = 400·√(2π)·2π·0.01 MPa².
    let (omega, psd) = band(&[(0.3, 0.01, 400.0)]);
    let m = Moments::of_psd(&omega, &psd);
    let s = SectionFatigue::spectral(&m, &settings, 0.06, true);
    let (sd, nu0) = (m.l0.sqrt(), m.zero_upcrossing_rate_hz());
    let gamma_5_2 = 0.75 * PI.sqrt(); // Γ(1 + 3/2)
    let damage_s = nu0 * (2.0 * 2f64.sqrt() * sd * thick).powi(3) * gamma_5_2 / 1e12;
    let nb = |v: &MethodValues| v.narrow_band.unwrap();
    assert!((nb(&s.damage_per_hour) / (3600.0 * damage_s) - 1.0).abs() < 1e-9);
    assert!((nb(&s.cycles_per_hour) / (3600.0 * nu0) - 1.0).abs() < 1e-9);
    assert!((nb(&s.life_years) * 3600.0 * damage_s * 8766.0 - 1.0).abs() < 1e-9);
    let del = (nu0 * (2.0 * 2f64.sqrt() * sd).powi(4) * 2.0).powf(0.25); // Γ(3) = 2
    assert!((nb(&s.del_mpa) / del - 1.0).abs() < 1e-9);
    assert_eq!(s.irregularity_factor, Some(m.alpha2()));
    let density = s.range_pdf.density.narrow_band.as_ref().unwrap();
    let axis = &s.range_pdf.range_mpa;
    // The ranges' axis: 101 points from 0 to 10 σ.
    assert_eq!(axis.len(), 101);
    assert!((axis[100] / (10.0 * sd) - 1.0).abs() < 1e-12 && axis[0] == 0.0);
    let rayleigh = |r: f64| r / (4.0 * sd * sd) * (-r * r / (8.0 * sd * sd)).exp();
    assert!((density[30] / rayleigh(axis[30]) - 1.0).abs() < 1e-9);

    // Rainflow: two full cycles of 10 MPa, a half of 30 MPa and one of 1 MPa in 100 s.
    let mut rf = SectionFatigue::new(None, 0.0, (0..=10).map(|k| 5.0 * k as f64).collect());
    let cycles = [
        Cycle {
            range: 10.0,
            mean: 0.0,
            count: 1.0,
        },
        Cycle {
            range: 10.0,
            mean: 1.0,
            count: 1.0,
        },
        Cycle {
            range: 30.0,
            mean: 0.0,
            count: 0.5,
        },
        Cycle {
            range: 1.0,
            mean: 0.0,
            count: 1.0,
        },
    ];
    rf.add_rainflow(&cycles, 100.0, &settings, 0.06);
    let per_hour = |d: f64| 3600.0 * d / 100.0;
    let damage =
        (2.0 * (10.0 * thick).powi(3) + 0.5 * (30.0 * thick).powi(3) + thick.powi(3)) / 1e12;
    assert!((rf.damage_per_hour.rainflow.unwrap() / per_hour(damage) - 1.0).abs() < 1e-12);
    assert!((rf.cycles_per_hour.rainflow.unwrap() / per_hour(3.5) - 1.0).abs() < 1e-12);
    let del = ((2.0 * 1e4 + 0.5 * 30f64.powi(4) + 1.0) / 100.0).powf(0.25);
    assert!((rf.del_mpa.rainflow.unwrap() / del - 1.0).abs() < 1e-12);
    let d = rf.range_pdf.density.rainflow.unwrap();
    // 2 of 3.5 cycles in the 5 MPa-wide bin at 10 MPa, 0.5 in the one at 30 MPa, 1 in the
    // first, 2.5 MPa wide.
    assert!((d[2] - 2.0 / 3.5 / 5.0).abs() < 1e-12);
    assert!((d[6] - 0.5 / 3.5 / 5.0).abs() < 1e-12);
    assert!((d[0] - 1.0 / 3.5 / 2.5).abs() < 1e-12);
    assert_eq!(d[1], 0.0);
    assert_eq!(rf.damage_per_hour.entries().len(), 1);

    // Level crossing through the assessment: Rice's rates of a response x (σ 0.08, ν₀ 0.34 Hz)
    // at 250 MPa per unit, damage with the factor, the DEL without it, both in closed form
    // (the rates' table holds them to 1.5e-4).
    let (mean, std, nu0) = (0.2, 0.08, 0.34);
    let (levels, rates) = rice_table(mean, std, nu0);
    let table = stochtower::fatigue::level_crossing::CrossingRates {
        levels: &levels,
        rates_hz: &rates,
    };
    let mut lc = SectionFatigue::new(None, nu0, (0..=10).map(|k| 10.0 * k as f64).collect());
    lc.add_level_crossing(&table, mean, 250.0, &settings, 0.06);
    let sigma_s = 250.0 * std;
    let want = nu0 * (2.0 * 2f64.sqrt() * sigma_s * thick).powi(3) * gamma_5_2 / 1e12;
    let got = lc.damage_per_hour.level_crossing.unwrap() / 3600.0;
    assert!((got / want - 1.0).abs() < 1.5e-4, "{got:e} vs {want:e}");
    let del = (nu0 * (2.0 * 2f64.sqrt() * sigma_s).powi(4) * 2.0).powf(0.25);
    assert!((lc.del_mpa.level_crossing.unwrap() / del - 1.0).abs() < 1.5e-4);
    // ν⁺ at the mean, linear between levels 0.02σ apart about the peak: (h/σ)²/8 = 5e-5.
    assert!((lc.cycles_per_hour.level_crossing.unwrap() / (3600.0 * nu0) - 1.0).abs() < 1e-4);

    // No stress: no cycles, no damage and no life (not an infinite one) for every method.
    let quiet = SectionFatigue::spectral(
        &Moments {
            l0: 0.0,
            l1: 0.0,
            l2: 0.0,
            l4: 0.0,
        },
        &settings,
        0.06,
        false,
    );
    assert_eq!(
        quiet.damage_per_hour.entries(),
        vec![
            ("narrow_band", 0.0),
            ("dirlik", 0.0),
            ("tovo_benasciutti", 0.0)
        ]
    );
    assert!(quiet.life_years.entries().is_empty());
}

/// The tabulated crossing model's tail reads the last two *positive* rates (a table ending in
/// zero rates extrapolates from before them), and two equal last rates give no tail (no
/// decay to extrapolate) rather than a constant one.
#[test]
fn the_tabulated_tail_starts_from_the_last_positive_rates() {
    use stochtower::fatigue::extremes::CrossingModel;
    let table = CrossingModel::Tabulated {
        levels: vec![0.0, 1.0, 2.0, 3.0, 4.0],
        rates_hz: vec![1.0, 0.5, 0.25, 0.0, 0.0],
    };
    // Beyond 2 (the last positive), ν = 0.25 · (0.25/0.5)^(a − 2).
    for a in [2.5, 3.0, 5.0] {
        let want = 0.25 * 0.5f64.powf(a - 2.0);
        assert!((table.rate_hz(a) / want - 1.0).abs() < 1e-12, "{a}");
    }
    let flat = CrossingModel::Tabulated {
        levels: vec![0.0, 1.0, 2.0],
        rates_hz: vec![1.0, 0.5, 0.5],
    };
    assert_eq!(flat.rate_hz(3.0), 0.0);
}

/// Block maxima by hand: records cut into whole blocks (a shorter tail dropped), the maxima's
/// mean, and quantiles interpolated between order statistics.
#[test]
fn block_maxima_of_a_short_record_by_hand() {
    use stochtower::fatigue::extremes::block_maxima;
    let a = [1.0, 3.0, 2.0, 5.0, 4.0, 0.0, 7.0];
    let b = [-1.0, -2.0, -3.0];
    let d = block_maxima(&[&a, &b], 3, &[0.25, 1.0]).unwrap();
    // Maxima 3, 5 (the 7 is a partial block) and −1, sorted −1, 3, 5.
    assert_eq!(d.blocks, Some(3));
    assert!((d.mean - 7.0 / 3.0).abs() < 1e-15);
    assert_eq!(d.median, 3.0);
    assert_eq!(d.quantiles[0].value, 1.0); // between −1 and 3, halfway
    assert_eq!(d.quantiles[1].value, 5.0);
    assert!(block_maxima(&[&b], 4, &[0.5]).is_none());
    assert!(block_maxima(&[&a], 0, &[0.5]).is_none());
}

/// `fatigue::lifetime`'s sums by hand: Σ p_k x_k over the methods every case has, damage over
/// T · availability hours, the lifetime DEL (T · availability · Σ p_k DEL_k^m / N_eq)^(1/m),
/// the long-term mixture of tabulated densities;
/// and the level-crossing range density on a two-point axis (the shortest it takes).
#[test]
fn lifetime_sums_by_hand() {
    use stochtower::fatigue::assess::MethodValues;
    use stochtower::fatigue::lifetime::{
        damage_over_life, del_over_life, lifetime_damage, lifetime_del, weighted_sum,
    };
    let p = [0.25, 0.75];
    let values = [
        MethodValues {
            narrow_band: Some(2.0),
            dirlik: Some(4.0),
            ..MethodValues::default()
        },
        MethodValues {
            narrow_band: Some(6.0),
            dirlik: Some(8.0),
            rainflow: Some(1.0),
            ..MethodValues::default()
        },
    ];
    assert_eq!(
        weighted_sum(&p, &values).entries(),
        vec![("narrow_band", 5.0), ("dirlik", 7.0)]
    );
    let hours = 20.0 * 365.25 * 24.0 * 0.9;
    let life = lifetime_damage(20.0, 0.9, &p, &values);
    assert!((life.narrow_band.unwrap() / (5.0 * hours) - 1.0).abs() < 1e-14);
    let one = damage_over_life(20.0, 0.9, &p, &[2.0, 6.0]);
    assert!((one / (5.0 * hours) - 1.0).abs() < 1e-14);
    let seconds = hours * 3600.0;
    let del = del_over_life(20.0, 0.9, &p, &[16.0, 81.0], 4.0, 1e7);
    let want = (seconds * (0.25 * 16.0 + 0.75 * 81.0) / 1e7).powf(0.25);
    assert!((del / want - 1.0).abs() < 1e-14);
    let dels = [
        MethodValues {
            dirlik: Some(2.0),
            ..MethodValues::default()
        },
        MethodValues {
            dirlik: Some(3.0),
            ..MethodValues::default()
        },
    ];
    let lifetime = lifetime_del(20.0, 0.9, &p, &dels, 4.0, 1e7);
    assert!((lifetime.dirlik.unwrap() / want - 1.0).abs() < 1e-14);

    // The mixture Σ w f / Σ w of two tabulated densities on the span of both, by hand: a box
    // of height 0.5 on [0, 2] (weight 1) and a ramp 0 → 1 on [1, 3] (weight 3), 5 points.
    use stochtower::fatigue::lifetime::mixture_pdf;
    let (x, f) = mixture_pdf(
        &[
            (1.0, &[0.0, 2.0], &[0.5, 0.5]),
            (3.0, &[1.0, 3.0], &[0.0, 1.0]),
        ],
        5,
    );
    assert_eq!(x, vec![0.0, 0.75, 1.5, 2.25, 3.0]);
    let want = [
        0.5 / 4.0,
        0.5 / 4.0,
        (0.5 + 3.0 * 0.25) / 4.0,
        3.0 * 0.625 / 4.0,
        3.0 / 4.0,
    ];
    for (a, b) in f.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{f:?}");
    }
    assert!(mixture_pdf(&[(0.0, &[0.0, 1.0], &[1.0, 1.0])], 5)
        .0
        .is_empty());
    assert!(mixture_pdf(&[(1.0, &[0.0, 1.0], &[1.0, 1.0])], 1)
        .0
        .is_empty());

    // Range density on a two-point axis: Rice's rates, the first cell's density is positive.
    use stochtower::fatigue::level_crossing::{range_density, CrossingRates};
    let (levels, rates) = rice_table(0.0, 1.0, 0.3);
    let table = CrossingRates {
        levels: &levels,
        rates_hz: &rates,
    };
    let d = range_density(&table, 0.0, 1.0, &[1.0, 2.0]);
    // −G′(S)/G(0) by the central difference over S ± 0.5 (half the spacing), G(S) = e^{−S²/8}
    // for ranges of 2 × amplitude; the table's linear rates hold it to 1e-3.
    for (s, v) in [1.0f64, 2.0].iter().zip(&d) {
        let (a, b) = (s - 0.5, s + 0.5);
        let want = ((-a * a / 8.0).exp() - (-b * b / 8.0).exp()) / (b - a);
        assert!((v / want - 1.0).abs() < 1e-3, "{s}: {v} vs {want}");
    }
}
