//! The lifetime (FATIGUE.md §5): short-term results of the load cases weighted by their share
//! of the hub-height wind climate. Damage D = T_life · availability · Σ p_k d_k; the lifetime
//! DEL from the range-moment rates, (T_life · availability · Σ p_k R_k / N_eq)^(1/m); the
//! long-term PDF as the probability-weighted mixture of the short-term PDFs; the return level
//! where the long-term up-crossing rate ν_LT(a) = Σ p_k ν_k⁺(a) equals one per return period.

use super::assess::MethodValues;
use super::extremes::{max_quantile, CrossingModel};

/// Seconds in a year (365.25 days).
pub const SECONDS_PER_YEAR: f64 = 365.25 * 86_400.0;

/// Σ_k w_k x_k per method, over the methods every case has.
pub fn weighted_sum(weights: &[f64], values: &[MethodValues]) -> MethodValues {
    let mut out = MethodValues::default();
    for (k, (w, v)) in weights.iter().zip(values).enumerate() {
        out = MethodValues::axpy(*w, v, &out, k == 0);
    }
    out
}

/// Lifetime damage per method from damage per hour `d_per_hour` of each case.
pub fn lifetime_damage(
    design_life_years: f64,
    availability: f64,
    probabilities: &[f64],
    d_per_hour: &[MethodValues],
) -> MethodValues {
    let hours = design_life_years * SECONDS_PER_YEAR / 3600.0 * availability;
    weighted_sum(probabilities, d_per_hour).map(|d| Some(d * hours))
}

/// Σ_k w_k x_k in the order of the cases, as [`weighted_sum`] for one method.
fn weighted(weights: &[f64], values: &[f64]) -> f64 {
    let mut out = 0.0;
    for (k, (w, x)) in weights.iter().zip(values).enumerate() {
        out = if k == 0 { w * x } else { w * x + out };
    }
    out
}

/// Lifetime damage of one method from each case's damage per hour.
pub fn damage_over_life(
    design_life_years: f64,
    availability: f64,
    probabilities: &[f64],
    d_per_hour: &[f64],
) -> f64 {
    let hours = design_life_years * SECONDS_PER_YEAR / 3600.0 * availability;
    weighted(probabilities, d_per_hour) * hours
}

/// Lifetime DEL of one method from each case's range-moment rate per second (the 1 Hz DEL^m),
/// for N_eq = `reference_cycles`.
pub fn del_over_life(
    design_life_years: f64,
    availability: f64,
    probabilities: &[f64],
    rates_per_s: &[f64],
    wohler_exponent: f64,
    reference_cycles: f64,
) -> f64 {
    let seconds = design_life_years * SECONDS_PER_YEAR * availability;
    (seconds * weighted(probabilities, rates_per_s) / reference_cycles).powf(1.0 / wohler_exponent)
}

/// Lifetime DEL per method from each case's 1 Hz DEL (DEL^m = range-moment rate per second).
pub fn lifetime_del(
    design_life_years: f64,
    availability: f64,
    probabilities: &[f64],
    del_1hz: &[MethodValues],
    wohler_exponent: f64,
    reference_cycles: f64,
) -> MethodValues {
    let m = wohler_exponent;
    let rates: Vec<MethodValues> = del_1hz.iter().map(|d| d.map(|x| Some(x.powf(m)))).collect();
    let seconds = design_life_years * SECONDS_PER_YEAR * availability;
    weighted_sum(probabilities, &rates)
        .map(|r| Some((seconds * r / reference_cycles).powf(1.0 / m)))
}

/// The mixture Σ w_k f_k / Σ w_k of densities tabulated on their own grids (linear between
/// points, zero outside), on `points` points spanning all of them.
pub fn mixture_pdf(cases: &[(f64, &[f64], &[f64])], points: usize) -> (Vec<f64>, Vec<f64>) {
    let total: f64 = cases.iter().map(|c| c.0).sum();
    let lo = cases
        .iter()
        .filter_map(|c| c.1.first())
        .copied()
        .fold(f64::INFINITY, f64::min);
    let hi = cases
        .iter()
        .filter_map(|c| c.1.last())
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    if !(total > 0.0 && hi > lo && points >= 2) {
        return (Vec::new(), Vec::new());
    }
    let x: Vec<f64> = (0..points)
        .map(|i| lo + (hi - lo) * i as f64 / (points - 1) as f64)
        .collect();
    let density = x
        .iter()
        .map(|a| {
            cases
                .iter()
                .map(|(w, xs, fs)| w * interpolate(xs, fs, *a))
                .sum::<f64>()
                / total
        })
        .collect();
    (x, density)
}

fn interpolate(xs: &[f64], fs: &[f64], a: f64) -> f64 {
    let n = xs.len().min(fs.len());
    if n < 2 || a < xs[0] || a > xs[n - 1] {
        return 0.0;
    }
    let k = xs[..n].partition_point(|x| *x <= a).clamp(1, n - 1) - 1;
    let t = (a - xs[k]) / (xs[k + 1] - xs[k]);
    fs[k] * (1.0 - t) + fs[k + 1] * t
}

/// ν_LT(a) = Σ p_k ν_k⁺(a).
pub fn long_term_rate_hz(cases: &[(f64, &CrossingModel)], level: f64) -> f64 {
    cases.iter().map(|(p, m)| p * m.rate_hz(level)).sum()
}

/// The level whose long-term up-crossing rate is one per `return_period_years`.
pub fn return_level(cases: &[(f64, &CrossingModel)], return_period_years: f64) -> f64 {
    let (mut from, mut to) = (f64::INFINITY, f64::NEG_INFINITY);
    for (p, m) in cases {
        if *p > 0.0 {
            let (a, b) = m.search_range();
            from = from.min(a);
            to = to.max(b);
        }
    }
    if !(from.is_finite() && to.is_finite()) {
        return f64::NAN;
    }
    // exp(−ν T) = e⁻¹ ⇔ ν T = 1.
    max_quantile(
        |a| long_term_rate_hz(cases, a),
        return_period_years * SECONDS_PER_YEAR,
        (-1.0f64).exp(),
        from,
        to,
    )
}
