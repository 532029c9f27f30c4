//! The offshore Monte Carlo route (waves::simulate): random-phase waves at every wet level with
//! Morison's quadratic (or linearised) drag, optionally on Wheeler-stretched kinematics, the
//! thrust of Kaimal turbulence, exact ZOH; moments and quantiles of the top displacement for
//! waves, wind and both.

use serde::Serialize;
use utoipa::ToSchema;

use super::problem::RecordSettings;
use crate::model::oscillator::Oscillator;
use crate::observe::Observer;
use crate::study::error::StudyError;
use crate::study::load::WindLoad;
use crate::waves::loads::ModalWaveForce;
use crate::waves::simulate::{summary, Records, Simulation, TopWind};

/// The probabilities of the reported quantiles.
pub const QUANTILES: [f64; 5] = [0.00001, 0.001, 0.5, 0.999, 0.99999];

/// Quantiles of the top displacement, m.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
pub struct Quantiles {
    #[serde(rename = "0.00001")]
    pub p_0_00001: f64,
    #[serde(rename = "0.001")]
    pub p_0_001: f64,
    #[serde(rename = "0.5")]
    pub p_0_5: f64,
    #[serde(rename = "0.999")]
    pub p_0_999: f64,
    #[serde(rename = "0.99999")]
    pub p_0_99999: f64,
}

impl Quantiles {
    /// From values at [`QUANTILES`].
    pub fn of(q: &[f64]) -> Self {
        Self {
            p_0_00001: q[0],
            p_0_001: q[1],
            p_0_5: q[2],
            p_0_999: q[3],
            p_0_99999: q[4],
        }
    }
}

/// The records of one response pooled: moments and quantiles.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct RecordSummary {
    pub mean_m: f64,
    pub std_m: f64,
    pub skewness: f64,
    pub excess_kurtosis: f64,
    pub quantiles_m: Quantiles,
    pub samples: usize,
    /// σ of the top velocity (the combined records only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub velocity_std_m_per_s: Option<f64>,
}

/// How the records were made.
#[derive(Debug, Clone, Serialize)]
pub struct SimulationSettings {
    pub time_step_s: f64,
    pub duration_s: f64,
    pub transient_s: f64,
    pub realisations: usize,
    pub seed: u64,
    pub drag: &'static str,
    pub wheeler_stretching: bool,
    pub random_stream: &'static str,
    pub integration: &'static str,
}

/// The Monte Carlo route's block.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct MonteCarloBlock {
    pub warnings: Vec<String>,
    pub waves: RecordSummary,
    /// Absent (null) without wind.
    pub wind: Option<RecordSummary>,
    pub combined: RecordSummary,
    #[schema(value_type = Object)]
    pub settings: SimulationSettings,
}

/// Simulates the records of `m` on the mode `osc` (its value at the top `top`).
pub fn simulate(
    m: &RecordSettings,
    osc: &Oscillator,
    top: f64,
    waves: ModalWaveForce,
    wind: Option<&WindLoad>,
    observer: &dyn Observer,
) -> Result<MonteCarloBlock, StudyError> {
    let dt = m.time_step_s.expect("resolved in prepare");
    let sim = Simulation {
        oscillator: *osc,
        top_shape: top,
        waves,
        wind: wind.map(|w| TopWind {
            mean_thrust_n: w.mean_thrust_n(),
            gain_n_per_m_per_s: w.thrust_gain_n_per_m_per_s(),
            kaimal: w.kaimal,
        }),
        time_step_s: dt,
        steps: (m.duration_s / dt).round() as usize,
        transient_steps: (m.transient_s / dt).round() as usize,
        realisations: m.realisations,
        seed: m.seed,
        quadratic_drag: m.quadratic_drag,
        wheeler: m.wheeler,
    };
    let records = sim.run(observer)?;
    let block = |pick: fn(&Records) -> &Vec<f64>| {
        let (mo, q) = summary(records.iter().map(|r| pick(r).as_slice()), &QUANTILES);
        RecordSummary {
            mean_m: mo.mean,
            std_m: mo.std,
            skewness: mo.skewness,
            excess_kurtosis: mo.kurtosis,
            quantiles_m: Quantiles::of(&q),
            samples: records.iter().map(|r| pick(r).len()).sum::<usize>(),
            velocity_std_m_per_s: None,
        }
    };
    Ok(MonteCarloBlock {
        warnings: Vec::new(),
        waves: block(|r| &r.waves_m),
        wind: wind.is_some().then(|| block(|r| &r.wind_m)),
        combined: RecordSummary {
            velocity_std_m_per_s: Some(
                crate::montecarlo::estimators::moments(
                    &records
                        .iter()
                        .flat_map(|r| r.combined_velocity_m_per_s.iter().copied())
                        .collect::<Vec<f64>>(),
                )
                .std,
            ),
            ..block(|r| &r.combined_m)
        },
        settings: SimulationSettings {
            time_step_s: dt,
            duration_s: m.duration_s,
            transient_s: m.transient_s,
            realisations: m.realisations,
            seed: m.seed,
            drag: if m.quadratic_drag {
                "quadratic (Morison)"
            } else {
                "linearised (Borgman)"
            },
            wheeler_stretching: m.wheeler,
            random_stream: "ChaCha8, stream (seed, 2k) for the waves and (seed, 2k + 1) for the wind of realisation k",
            integration: "exact ZOH of the modal oscillator",
        },
    })
}
