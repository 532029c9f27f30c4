//! The wind climate of a design life, one input for the onshore lifetime and the offshore
//! climate with one set of limits: the long-term wind at hub height (Rayleigh by its mean or
//! IEC class, Weibull, or a site's histogram of the load cases' shares), the operating range,
//! the design life and the availability.

use serde::Deserialize;
use utoipa::ToSchema;

use super::inputs::MAX_WIND_SPEED_M_PER_S;
use super::validate::Checks;
use crate::model::wind_climate::WindDistribution;
use crate::study::climate::WindClimate;

/// Largest mean (Rayleigh) or scale (Weibull) of a wind distribution, m/s.
pub const MAX_CLIMATE_WIND_M_PER_S: f64 = 50.0;
/// Largest Weibull shape.
pub const MAX_WEIBULL_SHAPE: f64 = 20.0;
/// Longest design life, years.
pub const MAX_DESIGN_LIFE_YEARS: f64 = 200.0;
/// The operating range of the NREL 5-MW, m/s.
pub const DEFAULT_OPERATING_RANGE_M_PER_S: [f64; 2] = [3.0, 25.0];

/// The long-term mean wind at hub height, or the load cases' own probabilities.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum WindDistributionInput {
    /// Rayleigh of mean `mean_m_per_s`, or of the IEC class' V_ave = 0.2 V_ref.
    Rayleigh(RayleighInput),
    Weibull(WeibullInput),
    /// Each load case's probability of all time, as a site's histogram (sum at most 1: the rest
    /// is not covered).
    Histogram(HistogramInput),
}

#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RayleighInput {
    pub mean_m_per_s: Option<f64>,
    /// `I` (10 m/s), `II` (8.5 m/s), `III` (7.5 m/s).
    pub iec_class: Option<IecClass>,
}

/// IEC 61400-1 wind turbine class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, ToSchema)]
pub enum IecClass {
    I,
    II,
    III,
}

impl IecClass {
    /// V_ave = 0.2 V_ref.
    pub fn mean_m_per_s(self) -> f64 {
        match self {
            Self::I => 10.0,
            Self::II => 8.5,
            Self::III => 7.5,
        }
    }
}

#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WeibullInput {
    pub shape: f64,
    pub scale_m_per_s: f64,
}

#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct HistogramInput {
    /// One per load case.
    pub probabilities: Vec<f64>,
}

/// Resolves the wind distribution at pointer `p`; a histogram is taken as given (its entries
/// are checked against the cases by the process that has them).
pub fn resolve_wind_climate(
    input: &WindDistributionInput,
    p: &str,
    checks: &mut Checks,
) -> WindClimate {
    match input {
        WindDistributionInput::Rayleigh(r) => {
            let mean = match (r.mean_m_per_s, r.iec_class) {
                (Some(_), Some(_)) => {
                    checks.error(
                        format!("{p}/rayleigh"),
                        "give `mean_m_per_s` or `iec_class`, not both",
                    );
                    10.0
                }
                (Some(m), None) => {
                    checks.positive_at_most(
                        &format!("{p}/rayleigh/mean_m_per_s"),
                        m,
                        MAX_CLIMATE_WIND_M_PER_S,
                    );
                    m
                }
                (None, Some(c)) => c.mean_m_per_s(),
                (None, None) => {
                    checks.error(
                        format!("{p}/rayleigh/mean_m_per_s"),
                        "give `mean_m_per_s` or `iec_class`",
                    );
                    10.0
                }
            };
            WindClimate::Distribution(WindDistribution::Rayleigh { mean_m_per_s: mean })
        }
        WindDistributionInput::Weibull(w) => {
            checks.positive_at_most(&format!("{p}/weibull/shape"), w.shape, MAX_WEIBULL_SHAPE);
            checks.positive_at_most(
                &format!("{p}/weibull/scale_m_per_s"),
                w.scale_m_per_s,
                MAX_CLIMATE_WIND_M_PER_S,
            );
            WindClimate::Distribution(WindDistribution::Weibull {
                shape: w.shape,
                scale_m_per_s: w.scale_m_per_s,
            })
        }
        WindDistributionInput::Histogram(h) => WindClimate::Histogram(h.probabilities.clone()),
    }
}

/// Resolves `[cut-in, cut-out]` at pointer `p` (default 3–25 m/s).
pub fn resolve_operating_range(range: Option<&[f64]>, p: &str, checks: &mut Checks) -> [f64; 2] {
    let range = range.unwrap_or(&DEFAULT_OPERATING_RANGE_M_PER_S);
    let max = MAX_WIND_SPEED_M_PER_S;
    match *range {
        [a, b] if a.is_finite() && b.is_finite() && a >= 0.0 && b > a && b <= max => [a, b],
        _ => {
            checks.error(
                p,
                format!(
                    "give [cut-in, cut-out] with 0 ≤ cut-in < cut-out ≤ {max} m/s, got {range:?}"
                ),
            );
            DEFAULT_OPERATING_RANGE_M_PER_S
        }
    }
}

/// Resolves the design life (default 20 years) and the availability (default 1) at
/// `life_pointer` and `availability_pointer`.
pub fn resolve_life(
    design_life_years: Option<f64>,
    availability: Option<f64>,
    [life_pointer, availability_pointer]: [&str; 2],
    checks: &mut Checks,
) -> (f64, f64) {
    let life = design_life_years.unwrap_or(20.0);
    checks.positive_at_most(life_pointer, life, MAX_DESIGN_LIFE_YEARS);
    let availability = availability.unwrap_or(1.0);
    if !(availability.is_finite() && availability > 0.0 && availability <= 1.0) {
        checks.error(
            availability_pointer,
            format!("must lie in (0, 1], got {availability}"),
        );
    }
    (life, availability)
}
