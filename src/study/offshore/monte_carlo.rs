//! The offshore Monte Carlo route (waves::simulate): random-phase waves at every wet level with
//! Morison's quadratic (or linearised) drag, optionally on Wheeler-stretched kinematics, the
//! thrust of Kaimal turbulence, exact ZOH; moments and quantiles of the top displacement for
//! waves, wind and both.

use serde::Serialize;
use utoipa::ToSchema;

use std::f64::consts::PI;

use rayon::prelude::*;

use super::problem::RecordSettings;
use super::turbine::OffshoreTurbineCase;
use crate::model::oscillator::Oscillator;
use crate::montecarlo::stream;
use crate::montecarlo::synthesis::SpectralSeries;
use crate::observe::Observer;
use crate::observe::Shares;
use crate::rotor::simulate::{TimeDomainTurbine, TurbineRecord};
use crate::study::error::StudyError;
use crate::study::load::WindLoad;
use crate::study::turbine::TurbineOnTower;
use crate::study::turbine_records::{rotor_table, summarise, TurbineRecordSummary};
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

impl SimulationSettings {
    /// The settings of records `m` at step `dt`, made from `random_stream` by `integration`.
    fn of(
        m: &RecordSettings,
        dt: f64,
        random_stream: &'static str,
        integration: &'static str,
    ) -> Self {
        Self {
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
            random_stream,
            integration,
        }
    }
}

/// One response of `records` pooled (`pick` chooses it): moments and quantiles.
fn pooled(records: &[Records], pick: fn(&Records) -> &Vec<f64>) -> RecordSummary {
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
}

/// The Monte Carlo route's block.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct MonteCarloBlock {
    pub warnings: Vec<String>,
    /// The turbine in the loop (with the rotor): its speed, pitch, power and thrust over the
    /// combined records, the top's σ per realisation and its standard error.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turbine: Option<TurbineRecordSummary>,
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
    let block = |pick: fn(&Records) -> &Vec<f64>| pooled(&records, pick);
    Ok(MonteCarloBlock {
        warnings: Vec::new(),
        turbine: None,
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
        settings: SimulationSettings::of(
            m,
            dt,
            "ChaCha8, stream (seed, 2k) for the waves and (seed, 2k + 1) for the wind of realisation k",
            "exact ZOH of the modal oscillator",
        ),
    })
}

/// The records of `m` with the turbine in the loop on the mode of `case` (its modal mass,
/// stiffness and damping with the hydrodynamic; the top its output): per realisation k the
/// waves' modal force of `waves` (stream (seed, 2k), as the thesis' route) and the rotor-effective
/// wind (stream (seed, 2k + 1)), each alone and both through the nonlinear turbine of
/// [`crate::rotor::simulate`]: thrust at the wind relative to the moving hub, rotor speed and
/// DISCON's controller stepping. "Waves alone" is the turbine in its steady wind under the waves,
/// about the steady deflection (the rotor damping them).
pub fn simulate_turbine(
    m: &RecordSettings,
    case: &OffshoreTurbineCase,
    turbine: &TurbineOnTower,
    waves: ModalWaveForce,
    osc: &Oscillator,
    top: f64,
    observer: &dyn Observer,
) -> Result<MonteCarloBlock, StudyError> {
    let dt = m.time_step_s.expect("resolved in prepare");
    let steps = (m.duration_s / dt).round() as usize;
    let skip = (m.transient_s / dt).round() as usize;
    let n = steps + skip;
    let sim = Simulation {
        oscillator: *osc,
        top_shape: top,
        waves,
        wind: None,
        time_step_s: dt,
        steps,
        transient_steps: skip,
        realisations: m.realisations,
        seed: m.seed,
        quadratic_drag: m.quadratic_drag,
        wheeler: m.wheeler,
    };
    let steady = &case.linear.steady;
    observer.report(0.0, "the rotor's table");
    let table = rotor_table(&turbine.turbine, steady.wind_m_per_s)?;
    let (kaimal, wind) = (case.kaimal, case.wind);
    let series = SpectralSeries::new(
        |w| wind.spectrum_per_hz(|f| kaimal.psd_per_hz(f), w / (2.0 * PI)) / (2.0 * PI),
        dt,
        n,
    );
    let td = TimeDomainTurbine {
        turbine: &turbine.turbine,
        table: &table,
        mode: case.mode,
        coupled: &[],
        time_step_s: dt,
    };
    let eta0 = (case.mode.participation * steady.loads.thrust_n + case.mode.steady_modal_force_n)
        / case.mode.modal_stiffness_n_per_m;
    let still = vec![0.0; n];
    let shares = Shares::new(observer, 1.0, m.realisations);
    let cancelled = || observer.is_cancelled();
    let one = |k: usize| -> Result<(Records, TurbineRecord), StudyError> {
        let r = m.realisations;
        let part = shares.part(format!("realisation {} of {r}", k + 1));
        let force = sim
            .wave_force(k, &part)
            .map_err(|_| StudyError::Cancelled)?;
        let v = series.sample(&mut stream(m.seed, 2 * k as u64 + 1));
        let run = |wind: &[f64], force: &[f64]| {
            td.simulate_forced(steady, wind, force, skip, &cancelled)
                .map_err(|_| StudyError::Cancelled)
        };
        let wind_only = run(&v, &[])?;
        let waves_only = run(&still, &force)?;
        let both = run(&v, &force)?;
        shares.finish(|_| format!("realisation {} of {r} done", k + 1));
        let scale = |x: &[f64], about: f64| x.iter().map(|e| top * (e - about)).collect();
        Ok((
            Records {
                waves_m: scale(&waves_only.eta, eta0),
                wind_m: scale(&wind_only.eta, 0.0),
                combined_m: scale(&both.eta, 0.0),
                combined_velocity_m_per_s: scale(&both.eta_dot, 0.0),
            },
            both,
        ))
    };
    let runs: Vec<Result<(Records, TurbineRecord), StudyError>> =
        (0..m.realisations).into_par_iter().map(one).collect();
    let mut records = Vec::with_capacity(runs.len());
    let mut turbine_records = Vec::with_capacity(runs.len());
    for r in runs {
        let (a, b) = r?;
        records.push(a);
        turbine_records.push(b);
    }
    let summary_of = |pick: fn(&Records) -> &Vec<f64>| pooled(&records, pick);
    let velocity: Vec<f64> = records
        .iter()
        .flat_map(|r| r.combined_velocity_m_per_s.iter().copied())
        .collect();
    let mut warnings = Vec::new();
    let mut summary = summarise(
        &turbine_records,
        top,
        turbine.turbine.controller.pitch_min_rad,
    );
    summary.integration_substeps = td.substeps();
    if summary.off_table_steps + summary.calm_steps > 0 {
        warnings.push(format!(
            "the rotor left its table on {} steps and met a calm on {} (edge values held, no load)",
            summary.off_table_steps, summary.calm_steps
        ));
    }
    Ok(MonteCarloBlock {
        warnings,
        turbine: Some(summary),
        waves: summary_of(|r| &r.waves_m),
        wind: Some(summary_of(|r| &r.wind_m)),
        combined: RecordSummary {
            velocity_std_m_per_s: Some(crate::montecarlo::estimators::moments(&velocity).std),
            ..summary_of(|r| &r.combined_m)
        },
        settings: SimulationSettings::of(
            m,
            dt,
            "ChaCha8, stream (seed, 2k) for the waves and (seed, 2k + 1) for the rotor-effective wind of realisation k",
            "the turbine nonlinear in the loop (quasi-steady C_t, C_q of the BEM at the relative wind, rotor speed with the drivetrain, DISCON's controller once a step), classical Runge-Kutta over each step",
        ),
    })
}
