//! The maximum of a stationary response over a duration T under the Poisson assumption
//! (FATIGUE.md §4): P(max ≤ a) = exp(−ν⁺(a) T), with ν⁺ Rice's up-crossing rate of a Gaussian
//! process or any level-crossing rate (e.g. a PDE's joint PDF).

/// Rice: ν⁺(a) = ν₀ exp(−(a − μ)² / 2σ²) for a Gaussian process of zero up-crossing rate ν₀.
pub fn gaussian_upcrossing_rate_hz(mean: f64, std: f64, nu0_hz: f64, level: f64) -> f64 {
    let z = (level - mean) / std;
    nu0_hz * (-0.5 * z * z).exp()
}

/// P(max over `duration_s` ≤ `level`).
pub fn max_cdf(rate_hz: f64, duration_s: f64) -> f64 {
    (-rate_hz * duration_s).exp()
}

/// The level whose maximum over T is not exceeded with probability p, for a Gaussian process:
/// μ + σ √(2 ln(ν₀T / −ln p)) (the mean when ν₀T ≤ −ln p, where the formula has no root).
pub fn gaussian_max_quantile(mean: f64, std: f64, nu0_hz: f64, duration_s: f64, p: f64) -> f64 {
    let ratio = nu0_hz * duration_s / -p.ln();
    if ratio <= 1.0 {
        return mean;
    }
    mean + std * (2.0 * ratio.ln()).sqrt()
}

/// The same for any decreasing up-crossing rate above `from` (a level at or below the mode of
/// the maximum), by bisection on exp(−ν⁺(a)T) = p up to `to`.
pub fn max_quantile(
    rate_hz: impl Fn(f64) -> f64,
    duration_s: f64,
    p: f64,
    from: f64,
    to: f64,
) -> f64 {
    let target = -p.ln() / duration_s;
    let (mut lo, mut hi) = (from, to);
    if rate_hz(lo) <= target {
        return lo;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if rate_hz(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Davenport's expected maximum of a Gaussian process over T:
/// μ + σ (√(2 ln ν₀T) + 0.5772 / √(2 ln ν₀T)).
pub fn davenport_expected_max(mean: f64, std: f64, nu0_hz: f64, duration_s: f64) -> f64 {
    let r = (2.0 * (nu0_hz * duration_s).ln()).sqrt();
    mean + std * (r + 0.5772 / r)
}

/// One quantile of a maximum.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, utoipa::ToSchema)]
pub struct Quantile {
    pub p: f64,
    pub value: f64,
}

/// The distribution of the maximum over a duration: median and the requested quantiles (the
/// response's units, named by the field that holds it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, utoipa::ToSchema)]
pub struct MaxDistribution {
    /// The expected maximum.
    pub mean: f64,
    pub median: f64,
    pub quantiles: Vec<Quantile>,
    /// How it was obtained: `rice` (Gaussian), `level_crossing` (tabulated rates, Poisson) or
    /// `block_maxima` (Monte Carlo).
    pub method: String,
    /// Block maxima behind it (Monte Carlo only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blocks: Option<usize>,
}

/// Up-crossing rates of a response: Rice's for a Gaussian, or tabulated (linear between the
/// levels; beyond the last positive rate, ln ν⁺ extrapolated linearly from the last two positive
/// rates: an exponential tail, heavier than a Gaussian's, so return levels from a short table
/// err high, not low).
#[derive(Debug, Clone, PartialEq)]
pub enum CrossingModel {
    Gaussian {
        mean: f64,
        std: f64,
        nu0_hz: f64,
    },
    Tabulated {
        levels: Vec<f64>,
        rates_hz: Vec<f64>,
    },
}

impl CrossingModel {
    /// ν⁺(a), 1/s.
    pub fn rate_hz(&self, level: f64) -> f64 {
        match self {
            Self::Gaussian { mean, std, nu0_hz } => {
                if *std > 0.0 {
                    gaussian_upcrossing_rate_hz(*mean, *std, *nu0_hz, level)
                } else {
                    0.0
                }
            }
            Self::Tabulated { levels, rates_hz } => {
                let n = levels.len().min(rates_hz.len());
                let positive: Vec<usize> = (0..n).filter(|k| rates_hz[*k] > 0.0).collect();
                let Some(&last) = positive.last() else {
                    return 0.0;
                };
                if level <= levels[last] {
                    return super::level_crossing::CrossingRates {
                        levels: &levels[..n],
                        rates_hz: &rates_hz[..n],
                    }
                    .at(level);
                }
                match positive[..] {
                    [.., a, b] if levels[b] > levels[a] && rates_hz[a] > rates_hz[b] => {
                        let slope = (rates_hz[b] / rates_hz[a]).ln() / (levels[b] - levels[a]);
                        rates_hz[b] * (slope * (level - levels[b])).exp()
                    }
                    _ => 0.0,
                }
            }
        }
    }

    /// The level of largest rate (where the maximum's distribution starts) and a level far
    /// above any quantile asked of it.
    pub fn search_range(&self) -> (f64, f64) {
        match self {
            Self::Gaussian { mean, std, .. } => (*mean, mean + 60.0 * std.abs()),
            Self::Tabulated { levels, rates_hz } => {
                let n = levels.len().min(rates_hz.len());
                if n == 0 {
                    return (0.0, 0.0);
                }
                let k = (0..n)
                    .max_by(|a, b| rates_hz[*a].total_cmp(&rates_hz[*b]))
                    .unwrap_or(0);
                let span = (levels[n - 1] - levels[0]).abs().max(f64::MIN_POSITIVE);
                (levels[k], levels[n - 1] + 100.0 * span)
            }
        }
    }

    /// The level whose maximum over `duration_s` stays below with probability p.
    pub fn max_quantile(&self, duration_s: f64, p: f64) -> f64 {
        match self {
            Self::Gaussian { mean, std, nu0_hz } => {
                gaussian_max_quantile(*mean, *std, *nu0_hz, duration_s, p)
            }
            _ => {
                let (from, to) = self.search_range();
                max_quantile(|a| self.rate_hz(a), duration_s, p, from, to)
            }
        }
    }

    /// E[max over T] = a₀ + ∫_{a₀}^∞ (1 − e^{−ν⁺(a)T}) da from the level of largest rate a₀
    /// (what lies below a₀ has probability e^{−ν⁺(a₀)T}, neglected), by Gauss–Legendre on 400
    /// pieces out to where e^{−ν⁺T} > 1 − 10⁻¹² (a smooth step: 64 pieces hold it to 1e-9).
    pub fn expected_max(&self, duration_s: f64) -> f64 {
        let (from, _) = self.search_range();
        let to = self.max_quantile(duration_s, 1.0 - 1e-12);
        if to.partial_cmp(&from) != Some(std::cmp::Ordering::Greater) {
            return from;
        }
        let edges: Vec<f64> = (0..=64)
            .map(|i| from + (to - from) * i as f64 / 64.0)
            .collect();
        from + crate::model::quadrature::gauss_legendre_pieces(edges, |a| {
            1.0 - (-self.rate_hz(a) * duration_s).exp()
        })
    }

    /// Median and `quantiles` of the maximum over `duration_s`.
    pub fn max_distribution(&self, duration_s: f64, quantiles: &[f64]) -> MaxDistribution {
        MaxDistribution {
            mean: self.expected_max(duration_s),
            ..self.max_distribution_without_mean(duration_s, quantiles)
        }
    }

    /// [`Self::max_distribution`] with its mean left NaN (the integral skipped).
    pub fn max_distribution_without_mean(
        &self,
        duration_s: f64,
        quantiles: &[f64],
    ) -> MaxDistribution {
        MaxDistribution {
            mean: f64::NAN,
            median: self.max_quantile(duration_s, 0.5),
            quantiles: quantiles
                .iter()
                .map(|p| Quantile {
                    p: *p,
                    value: self.max_quantile(duration_s, *p),
                })
                .collect(),
            method: match self {
                Self::Gaussian { .. } => "rice",
                Self::Tabulated { .. } => "level_crossing",
            }
            .into(),
            blocks: None,
        }
    }
}

/// The empirical distribution of block maxima: the record(s) cut into blocks of `block_len`
/// samples (a shorter tail is dropped), quantiles by linear interpolation between order
/// statistics. `None` when no record holds a whole block.
pub fn block_maxima(
    records: &[&[f64]],
    block_len: usize,
    quantiles: &[f64],
) -> Option<MaxDistribution> {
    if block_len == 0 {
        return None;
    }
    let mut maxima: Vec<f64> = records
        .iter()
        .flat_map(|r| {
            r.chunks_exact(block_len)
                .map(|b| b.iter().copied().fold(f64::NEG_INFINITY, f64::max))
        })
        .collect();
    if maxima.is_empty() {
        return None;
    }
    maxima.sort_by(f64::total_cmp);
    let q = |p: f64| {
        let pos = p.clamp(0.0, 1.0) * (maxima.len() - 1) as f64;
        let k = pos.floor() as usize;
        let t = pos - k as f64;
        let next = maxima[(k + 1).min(maxima.len() - 1)];
        maxima[k] * (1.0 - t) + next * t
    };
    Some(MaxDistribution {
        mean: maxima.iter().sum::<f64>() / maxima.len() as f64,
        median: q(0.5),
        quantiles: quantiles
            .iter()
            .map(|p| Quantile {
                p: *p,
                value: q(*p),
            })
            .collect(),
        method: "block_maxima".into(),
        blocks: Some(maxima.len()),
    })
}
