//! The long-term wind at hub height a design life is weighted by (FATIGUE.md §5): a Rayleigh or
//! Weibull distribution, whose bins around the load cases inside the operating range give each
//! case its share of all time, or a site's histogram of those shares. The onshore lifetime and
//! the offshore climate both read it.

use serde::Serialize;
use utoipa::ToSchema;

use crate::model::wind_climate::{bins, WindDistribution};

/// The long-term wind.
#[derive(Debug, Clone, PartialEq)]
pub enum WindClimate {
    Distribution(WindDistribution),
    /// Each load case's share of all time (at most 1 in all: the rest is not covered).
    Histogram(Vec<f64>),
}

/// How much of the wind climate the load cases cover.
#[derive(Debug, Clone, PartialEq, Serialize, ToSchema)]
pub struct Coverage {
    pub operating_fraction: f64,
    pub not_covered_fraction: f64,
    /// Σ of the cases' probabilities (equals `operating_fraction` for a distribution).
    pub probability_sum: f64,
}

/// Each load case's share of all time, its bin and whether it lies in the operating range.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    pub probabilities: Vec<f64>,
    pub bins_m_per_s: Vec<Option<[f64; 2]>>,
    pub operating: Vec<bool>,
    pub coverage: Coverage,
}

/// The climate as results state it.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ClimateSettings {
    Histogram { histogram: Vec<f64> },
    Distribution(WindDistribution),
}

impl WindClimate {
    /// The settings block of the results.
    pub fn settings(&self) -> ClimateSettings {
        match self {
            Self::Distribution(d) => ClimateSettings::Distribution(*d),
            Self::Histogram(q) => ClimateSettings::Histogram {
                histogram: q.clone(),
            },
        }
    }

    /// The distribution, for a table of sea states conditional on the wind speed.
    pub fn distribution(&self) -> Option<&WindDistribution> {
        match self {
            Self::Distribution(d) => Some(d),
            Self::Histogram(_) => None,
        }
    }

    /// Weighs load cases at increasing mean speeds `speeds_m_per_s`: each case inside the
    /// operating range [cut-in, cut-out] stands for the bin halfway to its neighbours, clipped to
    /// the range; cases outside are not loaded and their hours not covered.
    pub fn weigh(&self, speeds_m_per_s: &[f64], [cut_in, cut_out]: [f64; 2]) -> Weights {
        let n = speeds_m_per_s.len();
        let operating: Vec<bool> = speeds_m_per_s
            .iter()
            .map(|v| *v >= cut_in && *v <= cut_out)
            .collect();
        let mut probabilities = vec![0.0; n];
        let mut bins_m_per_s = vec![None; n];
        let coverage = match self {
            Self::Histogram(q) => {
                for (k, x) in q.iter().enumerate().take(n) {
                    probabilities[k] = *x;
                }
                let sum: f64 = q.iter().sum();
                Coverage {
                    operating_fraction: sum,
                    not_covered_fraction: 1.0 - sum,
                    probability_sum: sum,
                }
            }
            Self::Distribution(dist) => {
                let inside: Vec<f64> = speeds_m_per_s
                    .iter()
                    .zip(&operating)
                    .filter(|(_, o)| **o)
                    .map(|(v, _)| *v)
                    .collect();
                match bins(dist, &inside, cut_in, cut_out) {
                    Some(b) => {
                        let mut j = 0;
                        for k in 0..n {
                            if operating[k] {
                                probabilities[k] = b.probabilities[j];
                                bins_m_per_s[k] =
                                    Some([b.edges_m_per_s[j], b.edges_m_per_s[j + 1]]);
                                j += 1;
                            }
                        }
                        Coverage {
                            operating_fraction: b.operating_fraction,
                            not_covered_fraction: b.not_covered_fraction,
                            probability_sum: b.probabilities.iter().sum(),
                        }
                    }
                    None => Coverage {
                        operating_fraction: f64::NAN,
                        not_covered_fraction: f64::NAN,
                        probability_sum: f64::NAN,
                    },
                }
            }
        };
        Weights {
            probabilities,
            bins_m_per_s,
            operating,
            coverage,
        }
    }
}
