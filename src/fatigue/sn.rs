//! S–N curves (DNV-RP-C203, in air), Palmgren–Miner damage and the damage-equivalent range.

use serde::Serialize;

/// N = a₁ Δσ^(−m₁) up to `knee_cycles`, a₂ Δσ^(−m₂) beyond (one slope when `m2` is `None`);
/// ranges below `cutoff_mpa` do no damage. Δσ in MPa.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SnCurve {
    pub m1: f64,
    pub log10_a1: f64,
    pub m2: Option<f64>,
    pub log10_a2: Option<f64>,
    pub knee_cycles: f64,
    pub cutoff_mpa: Option<f64>,
}

/// DNV-RP-C203's reference thickness and the exponent of curves D and E.
pub const REFERENCE_THICKNESS_M: f64 = 0.025;
pub const THICKNESS_EXPONENT_D_E: f64 = 0.20;

impl SnCurve {
    /// DNV-RP-C203 curve D in air: m 3 / 5, log₁₀ ā 12.164 / 15.606, knee at 10⁷ cycles.
    pub fn dnv_d() -> Self {
        Self::two_slope(3.0, 12.164, 5.0, 15.606)
    }

    /// DNV-RP-C203 curve E in air: m 3 / 5, log₁₀ ā 12.010 / 15.350.
    pub fn dnv_e() -> Self {
        Self::two_slope(3.0, 12.010, 5.0, 15.350)
    }

    pub fn two_slope(m1: f64, log10_a1: f64, m2: f64, log10_a2: f64) -> Self {
        Self {
            m1,
            log10_a1,
            m2: Some(m2),
            log10_a2: Some(log10_a2),
            knee_cycles: 1e7,
            cutoff_mpa: None,
        }
    }

    /// The stress range at the knee, (a₁ / N_knee)^(1/m₁).
    pub fn knee_mpa(&self) -> f64 {
        10f64.powf((self.log10_a1 - self.knee_cycles.log10()) / self.m1)
    }

    /// Cycles to failure at range `range_mpa` (∞ at or below the cut-off, and for zero).
    pub fn cycles(&self, range_mpa: f64) -> f64 {
        if range_mpa <= 0.0 || self.cutoff_mpa.is_some_and(|c| range_mpa <= c) {
            return f64::INFINITY;
        }
        let log_s = range_mpa.log10();
        let n1 = 10f64.powf(self.log10_a1 - self.m1 * log_s);
        match (self.m2, self.log10_a2) {
            (Some(m2), Some(a2)) if n1 > self.knee_cycles => 10f64.powf(a2 - m2 * log_s),
            _ => n1,
        }
    }

    /// Damage of one cycle of range `range_mpa`, 1/N.
    pub fn damage(&self, range_mpa: f64) -> f64 {
        1.0 / self.cycles(range_mpa)
    }

    /// d(1/N)/dΔσ = m/(N Δσ) with the slope in effect at `range_mpa` (0 below the cut-off).
    pub fn damage_slope(&self, range_mpa: f64) -> f64 {
        let n = self.cycles(range_mpa);
        if !n.is_finite() {
            return 0.0;
        }
        let m = match self.m2 {
            Some(m2) if n > self.knee_cycles => m2,
            _ => self.m1,
        };
        m / (n * range_mpa)
    }
}

/// An S–N curve's damage 1/N with its constants worked out: 1/ā and integer slopes by
/// multiplication.
#[derive(Debug, Clone, Copy)]
pub struct FastCurve {
    inv_a1: f64,
    m1: f64,
    inv_a2: Option<f64>,
    m2: f64,
    knee_mpa: f64,
    cutoff_mpa: f64,
}

impl FastCurve {
    /// 1/N(Δσ), as [`SnCurve::damage`].
    #[inline]
    pub fn damage(&self, range_mpa: f64) -> f64 {
        if range_mpa <= 0.0 || range_mpa <= self.cutoff_mpa {
            return 0.0;
        }
        match self.inv_a2 {
            Some(inv) if range_mpa < self.knee_mpa => inv * int_pow(range_mpa, self.m2),
            _ => self.inv_a1 * int_pow(range_mpa, self.m1),
        }
    }
}

#[inline]
fn int_pow(x: f64, m: f64) -> f64 {
    if m.fract() == 0.0 && m.abs() <= 16.0 {
        x.powi(m as i32)
    } else {
        x.powf(m)
    }
}

impl SnCurve {
    /// The same curve for many evaluations. The knee is where N = `knee_cycles` on the first
    /// slope, as in [`SnCurve::cycles`].
    pub fn fast(&self) -> FastCurve {
        let (inv_a2, m2) = match (self.m2, self.log10_a2) {
            (Some(m2), Some(a2)) => (Some(10f64.powf(-a2)), m2),
            _ => (None, self.m1),
        };
        FastCurve {
            inv_a1: 10f64.powf(-self.log10_a1),
            m1: self.m1,
            inv_a2,
            m2,
            knee_mpa: self.knee_mpa(),
            cutoff_mpa: self.cutoff_mpa.unwrap_or(0.0),
        }
    }
}

/// The factor on nominal ranges of a wall `thickness_m` thick: (t/t_ref)^k above t_ref.
pub fn thickness_factor(thickness_m: f64, exponent: f64) -> f64 {
    if thickness_m > REFERENCE_THICKNESS_M {
        (thickness_m / REFERENCE_THICKNESS_M).powf(exponent)
    } else {
        1.0
    }
}

/// Palmgren–Miner: Σ n_i / N(Δσ_i) over (range, count) pairs.
pub fn miner(curve: &SnCurve, cycles: impl IntoIterator<Item = (f64, f64)>) -> f64 {
    cycles.into_iter().map(|(s, n)| n * curve.damage(s)).sum()
}

/// The constant range that does the same damage in `reference_cycles` cycles with one Wöhler
/// exponent m: (Σ n_i Δσ_i^m / N_eq)^(1/m).
pub fn damage_equivalent_range(
    cycles: impl IntoIterator<Item = (f64, f64)>,
    wohler_exponent: f64,
    reference_cycles: f64,
) -> f64 {
    let sum: f64 = cycles
        .into_iter()
        .map(|(s, n)| n * s.powf(wohler_exponent))
        .sum();
    (sum / reference_cycles).powf(1.0 / wohler_exponent)
}
