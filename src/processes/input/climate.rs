//! The climate of a design life, one input for the onshore lifetime and the offshore climate
//! with one set of limits: the long-term wind at hub height (Rayleigh by its mean or IEC class,
//! Weibull, or a site's histogram of the load cases' shares), the operating range, the design
//! life and the availability; and on a monopile its wind-and-wave cases — a table of sea states
//! conditional on the wind speed or a list with shares of all time — as process `offshore`
//! takes them under `climate` and process `lifetime` as its own members.

use serde::Deserialize;
use utoipa::ToSchema;

use super::sections::{fatigue_members, resolve_fatigue, FatigueInput};
use super::structure::MAX_WIND_SPEED_M_PER_S;
use super::validate::Checks;
use crate::fatigue::assess::FatigueSettings;
use crate::model::wind_climate::WindDistribution;
use crate::study::climate::WindClimate;
use crate::waves::climate::{weight_list, weight_table, SeaStateRow, WeightedCases};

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
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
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
    #[schema(exclusive_minimum = 0.0, maximum = 20.0)]
    pub shape: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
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

/// Most cases of one climate.
pub const MAX_CLIMATE_CASES: usize = 200;

/// One sea state of a wind speed.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SeaStateRowInput {
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub v_ref_m_per_s: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub significant_wave_height_m: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub peak_period_s: f64,
    /// Table form: the probability of this sea state given the wind speed (a speed's rows sum
    /// to 1). List form: the share of all time.
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub probability: f64,
}

fatigue_members! {
    /// `climate` of process `offshore`: the load cases of a lifetime (instead of `load`), and
    /// their fatigue members.
    ClimateInput {
        /// Sea states conditional on the wind speed (needs `wind_distribution`).
        #[schema(min_items = 1, max_items = 200)]
        sea_states: Option<Vec<SeaStateRowInput>>,
        /// Or: cases with their share of all time (sum at most 1).
        #[schema(min_items = 1, max_items = 200)]
        cases: Option<Vec<SeaStateRowInput>>,
        /// The long-term wind of `sea_states`: Rayleigh (mean or IEC class) or Weibull.
        wind_distribution: Option<WindDistributionInput>,
        /// [cut-in, cut-out], default [3, 25] m/s.
        operating_range_m_per_s: Option<Vec<f64>>,
        /// Default 20.
        #[schema(exclusive_minimum = 0.0, maximum = 200.0)]
        design_life_years: Option<f64>,
        /// Default 1.
        #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
        availability: Option<f64>,
    }
}

/// A climate's inputs wherever they sit, each with its pointer.
pub struct ClimateFields<'a> {
    /// The object that holds them (for "one of the two forms" problems).
    pub root: &'a str,
    /// The table form and its pointer.
    pub sea_states: (Option<&'a [SeaStateRowInput]>, &'a str),
    /// The list form and its pointer.
    pub cases: (Option<&'a [SeaStateRowInput]>, &'a str),
    pub wind_distribution: (Option<&'a WindDistributionInput>, &'a str),
    pub operating_range: (Option<&'a [f64]>, &'a str),
    pub design_life_years: (Option<f64>, &'a str),
    pub availability: (Option<f64>, &'a str),
    /// The fatigue members and the object they sit in.
    pub fatigue: (FatigueInput, &'a str),
}

impl ClimateInput {
    /// The fields of process `offshore`'s `climate`.
    pub fn fields(&self) -> ClimateFields<'_> {
        let p = "/inputs/climate";
        ClimateFields {
            root: p,
            sea_states: (self.sea_states.as_deref(), "/inputs/climate/sea_states"),
            cases: (self.cases.as_deref(), "/inputs/climate/cases"),
            wind_distribution: (
                self.wind_distribution.as_ref(),
                "/inputs/climate/wind_distribution",
            ),
            operating_range: (
                self.operating_range_m_per_s.as_deref(),
                "/inputs/climate/operating_range_m_per_s",
            ),
            design_life_years: (self.design_life_years, "/inputs/climate/design_life_years"),
            availability: (self.availability, "/inputs/climate/availability"),
            fatigue: (self.fatigue(), p),
        }
    }
}

/// A climate resolved: its weighted cases, fatigue and life.
#[derive(Debug, Clone)]
pub struct Climate {
    pub weighted: WeightedCases,
    /// The pointer of the rows the cases came from (`…/sea_states` or `…/cases`).
    pub rows: String,
    pub fatigue: FatigueSettings,
    pub sn_curve: String,
    pub design_life_years: f64,
    pub availability: f64,
    pub distribution: Option<WindDistribution>,
}

fn check_rows(rows: &[SeaStateRowInput], name: &str, checks: &mut Checks) {
    for (i, r) in rows.iter().enumerate() {
        let q = format!("{name}/{i}");
        checks.positive_at_most(
            &format!("{q}/v_ref_m_per_s"),
            r.v_ref_m_per_s,
            MAX_WIND_SPEED_M_PER_S,
        );
        checks.positive_at_most(
            &format!("{q}/significant_wave_height_m"),
            r.significant_wave_height_m,
            30.0,
        );
        checks.positive_at_most(&format!("{q}/peak_period_s"), r.peak_period_s, 30.0);
        if !(0.0..=1.0).contains(&r.probability) {
            checks.error(format!("{q}/probability"), "must be from 0 to 1");
        }
    }
}

/// The distribution of a table form (a histogram gives shares of all time: the list form).
fn table_distribution(
    f: &ClimateFields,
    table: bool,
    checks: &mut Checks,
) -> Option<Option<WindDistribution>> {
    let (given, p) = f.wind_distribution;
    match (table, given) {
        (true, None) => {
            checks.error(p, "the sea_states table needs the wind distribution");
            None
        }
        (false, Some(_)) => {
            checks.error(
                p,
                "`cases` carry their own probabilities: no wind distribution",
            );
            None
        }
        (false, None) => Some(None),
        (true, Some(w)) => match resolve_wind_climate(w, p, checks) {
            WindClimate::Distribution(d) => Some(Some(d)),
            WindClimate::Histogram(_) => {
                checks.error(
                    format!("{p}/histogram"),
                    "a histogram gives each case's share of all time: give the cases as a list with their shares instead",
                );
                None
            }
        },
    }
}

/// Resolves a climate, recording every problem by pointer; `None` when one was recorded.
pub fn resolve_climate(f: &ClimateFields, checks: &mut Checks) -> Option<Climate> {
    let ((rows, name), table) = match (f.sea_states.0, f.cases.0) {
        (Some(r), None) => ((r, f.sea_states.1), true),
        (None, Some(r)) => ((r, f.cases.1), false),
        _ => {
            checks.error(
                f.root,
                "give the sea states conditional on the wind speed (with the wind distribution) or the cases with their shares, one of them",
            );
            return None;
        }
    };
    if rows.is_empty() || rows.len() > MAX_CLIMATE_CASES {
        checks.error(
            name,
            format!("give 1 to {MAX_CLIMATE_CASES} rows, got {}", rows.len()),
        );
        return None;
    }
    check_rows(rows, name, checks);
    let range = resolve_operating_range(f.operating_range.0, f.operating_range.1, checks);
    let distribution = table_distribution(f, table, checks)?;
    let (life, availability) = resolve_life(
        f.design_life_years.0,
        f.availability.0,
        [f.design_life_years.1, f.availability.1],
        checks,
    );
    let (fatigue, sn_curve) = resolve_fatigue(&f.fatigue.0, f.fatigue.1, checks);
    if !checks.is_empty() {
        return None;
    }
    let rows: Vec<SeaStateRow> = rows
        .iter()
        .map(|r| SeaStateRow {
            v_ref_m_per_s: r.v_ref_m_per_s,
            significant_wave_height_m: r.significant_wave_height_m,
            peak_period_s: r.peak_period_s,
            probability: r.probability,
        })
        .collect();
    let weighted = match &distribution {
        Some(d) => weight_table(d, &rows, range[0], range[1]),
        None => weight_list(&rows),
    };
    let weighted = match weighted {
        Ok(w) => w,
        Err(e) => {
            let pointer = match e.row {
                Some(i) => format!("{name}/{i}"),
                None => name.to_string(),
            };
            checks.error(pointer, e.message);
            return None;
        }
    };
    Some(Climate {
        weighted,
        rows: name.to_string(),
        fatigue,
        sn_curve,
        design_life_years: life,
        availability,
        distribution,
    })
}
