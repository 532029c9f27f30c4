//! Narrow-band fatigue from level up-crossing rates (FATIGUE.md §3, the thesis' eq. 122): one
//! cycle of amplitude above s per up-crossing of μ + s, so cycles of stress range above S occur
//! at G(S) = ν⁺(μ + S/2c) per second (c the stress per unit response). For any response — a
//! PDE's non-Gaussian one included — the damage rate is ∫ n(S)/N(S) dS with n = −G', which by
//! parts is G(S_c) D(S_c) + ∫_{S_c}^∞ G(S) D'(S) dS (D = 1/N, S_c the cut-off).

use super::sn::SnCurve;
use crate::model::quadrature::gauss_legendre_pieces;

/// Up-crossing rates tabulated at increasing response levels, linear between them, zero
/// beyond the last.
#[derive(Debug, Clone, PartialEq)]
pub struct CrossingRates<'a> {
    pub levels: &'a [f64],
    pub rates_hz: &'a [f64],
}

impl CrossingRates<'_> {
    pub fn at(&self, level: f64) -> f64 {
        // Pairs only: a longer side's tail is ignored rather than read out of bounds.
        let n = self.levels.len().min(self.rates_hz.len());
        let (x, r) = (&self.levels[..n], &self.rates_hz[..n]);
        if n == 0 || level > x[n - 1] {
            return 0.0;
        }
        if n == 1 || level <= x[0] {
            return r[0];
        }
        let k = x.partition_point(|v| *v <= level).clamp(1, n - 1) - 1;
        let t = (level - x[k]) / (x[k + 1] - x[k]);
        r[k] * (1.0 - t) + r[k + 1] * t
    }
}

/// G(S) = ν⁺(μ + S/2c), the rate of cycles whose range exceeds S, with its largest range.
struct Exceedance<'a> {
    rates: &'a CrossingRates<'a>,
    mean: f64,
    c: f64,
    s_max: f64,
}

impl<'a> Exceedance<'a> {
    /// `None` when no range is counted (zero stress per unit, or no level above the mean).
    fn new(rates: &'a CrossingRates<'a>, mean: f64, stress_per_unit: f64) -> Option<Self> {
        let c = stress_per_unit.abs();
        let top = rates.levels.last().copied().unwrap_or(mean);
        (c > 0.0 && top > mean).then_some(Self {
            rates,
            mean,
            c,
            s_max: 2.0 * c * (top - mean),
        })
    }

    fn g(&self, s: f64) -> f64 {
        self.rates.at(self.mean + s / (2.0 * self.c))
    }

    /// ∫_{lower}^{S_max} G(S) w(S) dS on pieces between the tabulated levels and `breaks`.
    fn integral(&self, lower: f64, breaks: &[f64], w: impl Fn(f64) -> f64) -> f64 {
        let mut edges: Vec<f64> = self
            .rates
            .levels
            .iter()
            .map(|x| 2.0 * self.c * (x - self.mean))
            .chain(breaks.iter().copied())
            .filter(|s| *s > lower && *s < self.s_max)
            .collect();
        edges.push(lower);
        edges.push(self.s_max);
        gauss_legendre_pieces(edges, |s| self.g(s) * w(s))
    }
}

/// Damage per second at ranges `stress_per_unit` × 2 × amplitude (MPa per response unit,
/// SCF and thickness included), cycles counted about `mean`.
pub fn damage_rate(rates: &CrossingRates, mean: f64, stress_per_unit: f64, curve: &SnCurve) -> f64 {
    let Some(e) = Exceedance::new(rates, mean, stress_per_unit) else {
        return 0.0;
    };
    let s_c = curve.cutoff_mpa.unwrap_or(0.0).min(e.s_max);
    let jump = if s_c > 0.0 {
        e.g(s_c) * curve.damage(s_c * (1.0 + 1e-12))
    } else {
        0.0
    };
    jump + e.integral(s_c, &[curve.knee_mpa()], |s| curve.damage_slope(s))
}

/// ∫ n(S) S^m dS per second (the damage-equivalent range's m-th power rate), by parts
/// ∫ G(S) m S^(m−1) dS, for ranges `stress_per_unit` × 2 × amplitude.
pub fn range_moment_rate(
    rates: &CrossingRates,
    mean: f64,
    stress_per_unit: f64,
    wohler_exponent: f64,
) -> f64 {
    let m = wohler_exponent;
    Exceedance::new(rates, mean, stress_per_unit)
        .map_or(0.0, |e| e.integral(0.0, &[], |s| m * s.powf(m - 1.0)))
}

/// The density of ranges per cycle, −G'(S)/G(0), at `ranges_mpa` (central differences of half
/// the spacing; zero where no cycle is counted).
pub fn range_density(
    rates: &CrossingRates,
    mean: f64,
    stress_per_unit: f64,
    ranges_mpa: &[f64],
) -> Vec<f64> {
    let c = stress_per_unit.abs();
    let g0 = rates.at(mean);
    if c == 0.0 || g0 <= 0.0 || ranges_mpa.len() < 2 {
        return vec![0.0; ranges_mpa.len()];
    }
    let h = 0.5 * (ranges_mpa[1] - ranges_mpa[0]);
    let g = |s: f64| rates.at(mean + s.max(0.0) / (2.0 * c));
    ranges_mpa
        .iter()
        .map(|s| {
            let (a, b) = ((s - h).max(0.0), s + h);
            ((g(a) - g(b)) / (b - a) / g0).max(0.0)
        })
        .collect()
}
