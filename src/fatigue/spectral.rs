//! Spectral fatigue from a one-sided stress PSD S(ω) (MPa²·s/rad on ω in rad/s): the spectral
//! moments λ_k = ∫ ω^k S dω, the bandwidth parameters, and the cycle-range densities n(S)
//! (cycles per second per MPa of range) of the narrow-band, Dirlik (1985) and
//! Tovo–Benasciutti (2005) methods, whose integrals against 1/N(S) are damage rates.

use std::f64::consts::PI;

use serde::Serialize;

use super::sn::SnCurve;
use crate::model::quadrature::{gauss_legendre_pieces, GAUSS_LEGENDRE_8};

/// Spectral moments λ₀, λ₁, λ₂, λ₄ of a one-sided PSD on angular frequency.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Moments {
    pub l0: f64,
    pub l1: f64,
    pub l2: f64,
    pub l4: f64,
}

impl Moments {
    /// By the trapezoidal rule over the given (increasing) angular frequencies.
    pub fn of_psd(omega: &[f64], psd: &[f64]) -> Self {
        let mut l = [0.0; 5];
        for (w, s) in omega.windows(2).zip(psd.windows(2)) {
            let h = w[1] - w[0];
            for (k, lk) in l.iter_mut().enumerate() {
                *lk += 0.5 * h * (w[0].powi(k as i32) * s[0] + w[1].powi(k as i32) * s[1]);
            }
        }
        Self {
            l0: l[0],
            l1: l[1],
            l2: l[2],
            l4: l[4],
        }
    }

    /// Mean rate of zero up-crossings, √(λ₂/λ₀)/2π.
    pub fn zero_upcrossing_rate_hz(&self) -> f64 {
        (self.l2 / self.l0).sqrt() / (2.0 * PI)
    }

    /// Mean rate of peaks, √(λ₄/λ₂)/2π.
    pub fn peak_rate_hz(&self) -> f64 {
        (self.l4 / self.l2).sqrt() / (2.0 * PI)
    }

    /// Irregularity factor α₂ = λ₂/√(λ₀λ₄): 1 for a narrow band, smaller for a broad one.
    pub fn alpha2(&self) -> f64 {
        self.l2 / (self.l0 * self.l4).sqrt()
    }

    /// α₁ = λ₁/√(λ₀λ₂).
    pub fn alpha1(&self) -> f64 {
        self.l1 / (self.l0 * self.l2).sqrt()
    }
}

/// How cycles are counted from the spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Rayleigh ranges at the zero up-crossing rate (exact for a narrow band, conservative for a
    /// broad one).
    NarrowBand,
    /// Dirlik's empirical range density at the peak rate.
    Dirlik,
    /// Tovo–Benasciutti: a mix of the narrow-band and range-counting bounds, weight b(α₁, α₂).
    TovoBenasciutti,
}

/// Rayleigh density of ranges S = 2·amplitude of a Gaussian process of variance `variance`.
fn rayleigh_range(s: f64, variance: f64) -> f64 {
    s / (4.0 * variance) * (-s * s / (8.0 * variance)).exp()
}

/// Tovo–Benasciutti's weight b (Benasciutti & Tovo 2005), within [0, 1].
pub fn tovo_benasciutti_weight(m: &Moments) -> f64 {
    let (a1, a2) = (m.alpha1(), m.alpha2());
    if (1.0 - a2).abs() < 1e-9 {
        return 1.0;
    }
    let b = (a1 - a2) * (1.112 * (1.0 + a1 * a2 - (a1 + a2)) * (2.11 * a2).exp() + (a1 - a2))
        / (a2 - 1.0).powi(2);
    b.clamp(0.0, 1.0)
}

/// Dirlik's parameters (D₁, D₂, D₃, Q, R).
fn dirlik_parameters(m: &Moments) -> (f64, f64, f64, f64, f64) {
    let gamma = m.alpha2();
    let xm = m.l1 / m.l0 * (m.l2 / m.l4).sqrt();
    let d1 = (2.0 * (xm - gamma * gamma) / (1.0 + gamma * gamma)).max(1e-12);
    let r = (gamma - xm - d1 * d1) / (1.0 - gamma - d1 + d1 * d1);
    let d2 = (1.0 - gamma - d1 + d1 * d1) / (1.0 - r);
    let d3 = 1.0 - d1 - d2;
    let q = 1.25 * (gamma - d3 - d2 * r) / d1;
    (d1, d2, d3, q, r)
}

/// n(S): cycles per second per MPa of range S.
pub fn range_rate_density(method: Method, m: &Moments, s: f64) -> f64 {
    RangeDensity::new(method, m).at(s)
}

/// A method's range density with its constants worked out once (the integrals evaluate it
/// thousands of times).
#[derive(Debug, Clone, Copy)]
pub struct RangeDensity {
    method: Method,
    /// Rate and variance of the first Rayleigh term (NB, TB).
    rate_a: f64,
    var_a: f64,
    /// Rate and variance of TB's second term.
    rate_b: f64,
    var_b: f64,
    /// Dirlik: D₁/Q, D₂/R², D₃, 1/Q, 1/(2R²), and ν_p/(2σ), 1/(2σ).
    dirlik: [f64; 7],
}

impl RangeDensity {
    pub fn new(method: Method, m: &Moments) -> Self {
        let mut out = Self {
            method,
            rate_a: 0.0,
            var_a: m.l0,
            rate_b: 0.0,
            var_b: m.l0,
            dirlik: [0.0; 7],
        };
        match method {
            Method::NarrowBand => out.rate_a = m.zero_upcrossing_rate_hz(),
            Method::TovoBenasciutti => {
                let b = tovo_benasciutti_weight(m);
                let a2 = m.alpha2();
                out.rate_a = b * m.zero_upcrossing_rate_hz();
                out.rate_b = (1.0 - b) * m.peak_rate_hz();
                out.var_b = a2 * a2 * m.l0;
            }
            Method::Dirlik => {
                let (d1, d2, d3, q, r) = dirlik_parameters(m);
                let sd = m.l0.sqrt();
                out.dirlik = [
                    d1 / q,
                    d2 / (r * r),
                    d3,
                    1.0 / q,
                    1.0 / (2.0 * r * r),
                    m.peak_rate_hz() / (2.0 * sd),
                    1.0 / (2.0 * sd),
                ];
            }
        }
        out
    }

    /// n(S), cycles per second per MPa.
    #[inline]
    pub fn at(&self, s: f64) -> f64 {
        if s < 0.0 {
            return 0.0;
        }
        match self.method {
            Method::NarrowBand => self.rate_a * rayleigh_range(s, self.var_a),
            Method::TovoBenasciutti => {
                let first = if self.rate_a > 0.0 {
                    self.rate_a * rayleigh_range(s, self.var_a)
                } else {
                    0.0
                };
                let second = if self.rate_b > 0.0 {
                    self.rate_b * rayleigh_range(s, self.var_b)
                } else {
                    0.0
                };
                first + second
            }
            Method::Dirlik => {
                let [a, b, d3, iq, ir2, scale, iz] = self.dirlik;
                let z = s * iz;
                let p = a * (-z * iq).exp()
                    + b * z * (-z * z * ir2).exp()
                    + d3 * z * (-0.5 * z * z).exp();
                scale * p
            }
        }
    }
}

/// Cycle rate, damage rate and range-moment rate of one method, from one pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralRates {
    pub cycles_hz: f64,
    pub damage_per_s: f64,
    pub range_moment_per_s: f64,
}

/// ∫ n, ∫ n/N(factor·S) and ∫ n S^m in one pass over the same nodes (split at the knee and
/// cut-off).
pub fn rates(
    method: Method,
    m: &Moments,
    curve: &SnCurve,
    factor: f64,
    wohler_exponent: f64,
) -> SpectralRates {
    let mut breaks = vec![curve.knee_mpa() / factor];
    if let Some(c) = curve.cutoff_mpa {
        breaks.push(c / factor);
    }
    let density = RangeDensity::new(method, m);
    let Some(edges) = edges(method, m, &breaks) else {
        return SpectralRates {
            cycles_hz: 0.0,
            damage_per_s: 0.0,
            range_moment_per_s: 0.0,
        };
    };
    let fast = curve.fast();
    let power = Power::new(wohler_exponent);
    let (mut n, mut d, mut r) = (0.0, 0.0, 0.0);
    for w in edges.windows(2) {
        let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
        for (x, wt) in GAUSS_LEGENDRE_8.iter() {
            let s = mid + half * x;
            let f = wt * half * density.at(s);
            n += f;
            d += f * fast.damage(s * factor);
            r += f * power.of(s);
        }
    }
    SpectralRates {
        cycles_hz: n,
        damage_per_s: d,
        range_moment_per_s: r,
    }
}

/// x^m, by multiplication for small integer m.
#[derive(Debug, Clone, Copy)]
struct Power {
    m: f64,
    integer: Option<i32>,
}

impl Power {
    fn new(m: f64) -> Self {
        let integer = (m.fract() == 0.0 && m.abs() <= 16.0).then_some(m as i32);
        Self { m, integer }
    }
    #[inline]
    fn of(&self, x: f64) -> f64 {
        match self.integer {
            Some(k) => x.powi(k),
            None => x.powf(self.m),
        }
    }
}

/// The pieces of the range integrals: σ/4 wide, split at `breaks` (the S–N knee and cut-off),
/// out to where the densities are below 1e-30 of their peak (`None` for a zero spectrum).
fn edges(method: Method, m: &Moments, breaks: &[f64]) -> Option<Vec<f64>> {
    let sd = m.l0.sqrt();
    if !(sd > 0.0 && sd.is_finite()) {
        return None;
    }
    // The Rayleigh terms e^{−S²/8σ²} have left e^{−32} by 16σ: pieces of σ/2 there (against
    // σ/4 out to 24σ, tower damages and DELs move by 2e-9). Dirlik's exponential term decays as
    // e^{−S/(2σQ)}: beyond, where it has weight, pieces of 4σQ (two e-folds) out to 140σQ. At
    // most 4 000 pieces, whatever Q is.
    let gaussian = 16.0 * sd;
    let mut edges: Vec<f64> = (0..=32).map(|k| gaussian * k as f64 / 32.0).collect();
    if method == Method::Dirlik {
        let (d1, _, _, q, _) = dirlik_parameters(m);
        if d1 > 1e-9 && q.is_finite() && q > 0.0 {
            let reach = (140.0 * sd * q).min(2000.0 * sd);
            let step = (4.0 * sd * q).max((reach - gaussian) / 3900.0);
            let mut s = gaussian + step;
            while s < reach {
                edges.push(s);
                s += step;
            }
            if reach > gaussian {
                edges.push(reach);
            }
        }
    }
    let reach = *edges.last().expect("edges");
    edges.extend(breaks.iter().copied().filter(|b| *b > 0.0 && *b < reach));
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    Some(edges)
}

/// ∫₀^∞ n(S) g(S) dS by eight-point Gauss–Legendre on the pieces of [`edges`].
fn integrate(method: Method, m: &Moments, breaks: &[f64], g: impl Fn(f64) -> f64) -> f64 {
    let density = RangeDensity::new(method, m);
    match edges(method, m, breaks) {
        Some(e) => gauss_legendre_pieces(e, |s| density.at(s) * g(s)),
        None => 0.0,
    }
}

/// Cycles per second of all ranges.
pub fn cycle_rate_hz(method: Method, m: &Moments) -> f64 {
    integrate(method, m, &[], |_| 1.0)
}

/// Palmgren–Miner damage per second for ranges multiplied by `factor` (SCF × thickness).
pub fn damage_rate(method: Method, m: &Moments, curve: &SnCurve, factor: f64) -> f64 {
    let mut breaks = vec![curve.knee_mpa() / factor];
    if let Some(c) = curve.cutoff_mpa {
        breaks.push(c / factor);
    }
    integrate(method, m, &breaks, |s| curve.damage(s * factor))
}

/// ∫ n(S) S^m dS per second: times a duration over N_eq, the damage-equivalent range to the m.
pub fn range_moment_rate(method: Method, m: &Moments, wohler_exponent: f64) -> f64 {
    integrate(method, m, &[], |s| s.powf(wohler_exponent))
}
