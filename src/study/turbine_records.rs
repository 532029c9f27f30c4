//! The turbine on the tower in the time domain (`monte-carlo` with `aerodynamics: rotor`, issue
//! 23): the rotor-effective wind synthesised from its spectrum (disk-averaged, rotationally
//! sampled), the nonlinear turbine of [`crate::rotor::simulate`] on the solved RNA mode and
//! the sections' other modes, coupled through the hub, the realisations in parallel on their
//! own random streams; the sections of the records.

use std::sync::Arc;

use super::turbine::TurbineCache;

use rayon::prelude::*;
use serde::Serialize;
use utoipa::ToSchema;

use super::error::{Part, StudyError};
use super::sections::monte_carlo::{sections_of_records, ModalRecord, RecordSection};
use super::sections::{SectionPlan, SectionsOutcome};
use super::turbine::{tower_mode, TowerWithRna, TurbineCase, TurbineOnTower};
use crate::model::sections::Section;
use crate::montecarlo::estimators;
use crate::montecarlo::stream;
use crate::montecarlo::synthesis::SpectralSeries;
use crate::observe::{Observer, Shares};
use crate::rotor::response::{hub_transfer_squared, TowerMode};
use crate::rotor::simulate::{
    quasi_steady_table, table_pitches_rad, table_tip_speed_ratios, ModalSeries, TimeDomainTurbine,
    TurbineRecord,
};
use crate::rotor::table::PerformanceTable;
use crate::rotor::Turbine;

/// How many of the built-in rotor's tables (one per mean wind) a process keeps: a lifetime's
/// 15 cases and a few more.
const CACHED_TABLES: usize = 32;

/// The rotor's quasi-steady table at the mean wind `wind_m_per_s` (see [`quasi_steady_table`]
/// for why the wind): tabulated once per turbine, wind and process (0.2–0.3 s on one core; the
/// last [`CACHED_TABLES`] kept), the built-in NREL 5-MW's and a user's alike.
pub fn rotor_table(
    turbine: &Turbine,
    wind_m_per_s: f64,
) -> Result<Arc<PerformanceTable>, StudyError> {
    static TABLES: TurbineCache<PerformanceTable> = TurbineCache::new(CACHED_TABLES);
    TABLES.get_or_build(turbine, wind_m_per_s.to_bits(), || {
        quasi_steady_table(
            &turbine.rotor,
            &table_tip_speed_ratios(),
            &table_pitches_rad(),
            wind_m_per_s,
        )
        .map_err(|e| StudyError::invalid(Part::Load, format!("the rotor's table: {e}")))
    })
}

/// What the records say of the turbine: the operating point's spread and the model's limits hit.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TurbineRecordSummary {
    pub rotor_speed_mean_rpm: f64,
    pub rotor_speed_std_rpm: f64,
    pub pitch_mean_deg: f64,
    pub pitch_std_deg: f64,
    pub pitch_max_deg: f64,
    /// The share of the samples with the pitch off its minimum (the pitch loop acting: above
    /// rated).
    pub pitch_active_fraction: f64,
    pub power_mean_kw: f64,
    pub power_std_kw: f64,
    pub thrust_mean_n: f64,
    pub thrust_std_n: f64,
    /// The top's σ realisation by realisation: its spread over √(realisations) is the standard
    /// error of the pooled σ (absent with one realisation, which has no spread).
    pub top_std_per_realisation_m: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub top_std_standard_error_m: Option<f64>,
    /// Steps (all records, transients included) where (λ, θ) left the table, the relative wind
    /// fell under 0.1 m/s, the pitch rate limit cut the command, or the generator torque's
    /// rate limit (VS_MaxRat) cut its command.
    pub off_table_steps: usize,
    pub calm_steps: usize,
    pub rate_limited_steps: usize,
    pub torque_rate_limited_steps: usize,
    /// The modes simulated (1-based): the solved one, then the sections' others, coupled
    /// through the hub's velocity in the relative wind.
    pub simulated_modes: Vec<usize>,
    /// Runge–Kutta steps per record step (ωh ≤ 0.5 for the stiffest simulated mode).
    pub integration_substeps: usize,
}

/// The indices (in `tower.modes.modes`) of the modes simulated beside the solved one: the
/// plan's other modes, in its order (none without a plan).
pub fn coupled_modes(tower: &TowerWithRna, plan: Option<&SectionPlan>) -> Vec<usize> {
    plan.map_or_else(Vec::new, |p| {
        p.modes
            .iter()
            .map(|m| m - 1)
            .filter(|&i| i != tower.mode && i < tower.modes.modes.len())
            .collect()
    })
}

/// The records of `realisations` runs of `steps` steps (the first `skip` dropped) of `case`'s
/// turbine on its solved mode and the tower's modes `coupled` ([`coupled_modes`]), realisation
/// r on random stream (seed, r).
#[allow(clippy::too_many_arguments)]
pub fn simulate_case(
    case: &TurbineCase,
    turbine: &TurbineOnTower,
    tower: &TowerWithRna,
    coupled: &[usize],
    table: &PerformanceTable,
    time_step_s: f64,
    steps: usize,
    skip: usize,
    seed: u64,
    realisations: usize,
    observer: &dyn Observer,
) -> Result<(Vec<TurbineRecord>, usize), StudyError> {
    let kaimal = case.kaimal;
    let wind = case.wind;
    let series = SpectralSeries::new(
        |w| {
            wind.spectrum_per_hz(|f| kaimal.psd_per_hz(f), w / (2.0 * std::f64::consts::PI))
                / (2.0 * std::f64::consts::PI)
        },
        time_step_s,
        steps,
    );
    let coupled: Vec<TowerMode> = coupled
        .iter()
        .map(|&i| tower_mode(&tower.modes.modes[i]))
        .collect();
    let sim = TimeDomainTurbine {
        turbine: &turbine.turbine,
        table,
        mode: case.mode,
        coupled: &coupled,
        time_step_s,
    };
    let shares = Shares::new(observer, 0.9, realisations);
    let cancelled = || observer.is_cancelled();
    let one = |r: usize| -> Option<TurbineRecord> {
        if observer.is_cancelled() {
            return None;
        }
        let mut rng = stream(seed, r as u64);
        let v = series.sample(&mut rng);
        let record = sim.simulate(case.steady(), &v, skip, &cancelled).ok()?;
        shares.finish(|_| format!("realisation {} of {realisations} done", r + 1));
        Some(record)
    };
    let runs: Vec<Option<TurbineRecord>> = (0..realisations).into_par_iter().map(one).collect();
    if observer.is_cancelled() || runs.iter().any(Option::is_none) {
        return Err(StudyError::Cancelled);
    }
    Ok((runs.into_iter().flatten().collect(), sim.substeps()))
}

/// The linearised turbine's top σ of displacement and velocity on the frequencies the records
/// hold: the sums over the synthesis's bins ω_k = k·2π/(n Δt), k = 1 … n/2 − 1, of |x/v|² S_eff
/// Δω, which is what `n` samples at `time_step_s` can show. The stationary σ of `analytic`
/// integrates from 0: the effective wind's variance below the first bin (periods longer than
/// the record, 16 % of a point Kaimal's at 10 m/s for 660 s) is in it and in no record, and the
/// tower follows it quasi-statically — below rated, where the thrust's slope is steep, 5–10 %
/// of the top's σ.
pub fn linear_on_the_records_frequencies(
    case: &TurbineCase,
    time_step_s: f64,
    n: usize,
) -> Result<RecordsBand, StudyError> {
    let two_pi = 2.0 * std::f64::consts::PI;
    let d_omega = two_pi / (n as f64 * time_step_s);
    let kaimal = case.kaimal;
    let wind_per_rad = |w: f64| {
        case.wind
            .spectrum_per_hz(|f| kaimal.psd_per_hz(f), w / two_pi)
            / two_pi
    };
    let (mut x, mut v, mut held) = (0.0, 0.0, 0.0);
    for k in 1..n.div_ceil(2) {
        let w = k as f64 * d_omega;
        let s = wind_per_rad(w) * d_omega;
        let h = hub_transfer_squared(&case.linear, &case.mode, w) * s;
        x += h;
        v += w * w * h;
        held += s;
    }
    // The effective wind's whole variance: its spectrum to ∞, the blade harmonics' kinks as
    // breakpoints.
    let bp = case.wind.rotor_speed_rad_per_s * case.wind.blades as f64;
    let mut points = vec![0.0];
    points.extend((1..=case.wind.harmonics).map(|m| m as f64 * bp));
    let total = crate::model::quadrature::integrate(
        wind_per_rad,
        &points,
        crate::model::quadrature::Upper::Infinity,
        crate::model::quadrature::QuadratureConfig {
            relative_tolerance: 1e-6,
            ..Default::default()
        },
    )?
    .value;
    Ok(RecordsBand {
        std_m: x.sqrt(),
        std_m_per_s: v.sqrt(),
        wind_variance_held: if total > 0.0 { held / total } else { 1.0 },
    })
}

/// The linearised turbine on the records' frequencies and what share of the effective wind's
/// variance those frequencies hold.
#[derive(Debug, Clone, Copy)]
pub struct RecordsBand {
    pub std_m: f64,
    pub std_m_per_s: f64,
    /// Σ_k S_eff(ω_k) Δω over ∫₀^∞ S_eff dω: the rest is slower than a record or above Nyquist.
    pub wind_variance_held: f64,
}

/// The records' summary; `top` the solved mode's top displacement per unit η.
pub fn summarise(records: &[TurbineRecord], top: f64, pitch_min_rad: f64) -> TurbineRecordSummary {
    let pooled = |f: &dyn Fn(&TurbineRecord) -> &Vec<f64>| {
        let all: Vec<f64> = records.iter().flat_map(|r| f(r).iter().copied()).collect();
        estimators::moments(&all)
    };
    let rpm = 30.0 / std::f64::consts::PI;
    let speed = pooled(&|r| &r.rotor_speed_rad_per_s);
    let pitch = pooled(&|r| &r.pitch_rad);
    let power = pooled(&|r| &r.power_w);
    let thrust = pooled(&|r| &r.thrust_n);
    let per: Vec<f64> = records
        .iter()
        .map(|r| top.abs() * estimators::moments(&r.eta).std)
        .collect();
    let n = per.len() as f64;
    let mean_std = per.iter().sum::<f64>() / n.max(1.0);
    let spread = (per.len() > 1)
        .then(|| (per.iter().map(|s| (s - mean_std).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    TurbineRecordSummary {
        rotor_speed_mean_rpm: speed.mean * rpm,
        rotor_speed_std_rpm: speed.std * rpm,
        pitch_mean_deg: pitch.mean.to_degrees(),
        pitch_std_deg: pitch.std.to_degrees(),
        pitch_max_deg: records
            .iter()
            .flat_map(|r| r.pitch_rad.iter().copied())
            .fold(f64::NEG_INFINITY, f64::max)
            .to_degrees(),
        pitch_active_fraction: {
            let all = records.iter().map(|r| r.pitch_rad.len()).sum::<usize>();
            let active = records
                .iter()
                .flat_map(|r| r.pitch_rad.iter())
                .filter(|p| **p > pitch_min_rad + 1e-4)
                .count();
            active as f64 / all.max(1) as f64
        },
        power_mean_kw: power.mean / 1e3,
        power_std_kw: power.std / 1e3,
        thrust_mean_n: thrust.mean,
        thrust_std_n: thrust.std,
        top_std_standard_error_m: spread.map(|s| s / n.sqrt()),
        top_std_per_realisation_m: per,
        off_table_steps: records.iter().map(|r| r.off_table_steps).sum(),
        calm_steps: records.iter().map(|r| r.calm_steps).sum(),
        rate_limited_steps: records.iter().map(|r| r.rate_limited_steps).sum(),
        torque_rate_limited_steps: records.iter().map(|r| r.torque_rate_limited_steps).sum(),
        simulated_modes: Vec::new(),
        integration_substeps: 1,
    }
}

/// The sections of the records on the RNA tower: σ(z, t) = σ_static(z) + Σⱼ cⱼ(z)(ηⱼ(t) − η̄ⱼ),
/// the static stress of the full static response (thrust at the hub, overhung weight, P-Δ),
/// the fluctuation each of the plan's modes' moment times its coordinate about its static value
/// η̄ⱼ = (φⱼ T̄ + F_g,ⱼ)/K̃ⱼ (the records' modes are the solved one, then `coupled`, as
/// [`simulate_case`] ran them; the solved mode weighs nothing where the plan leaves it out);
/// rainflow, block maxima and the rest as the thesis' Monte Carlo sections.
#[allow(clippy::too_many_arguments)]
pub fn record_sections(
    tower: &TowerWithRna,
    case: &TurbineCase,
    plan: &SectionPlan,
    coupled: &[usize],
    records: &[TurbineRecord],
    time_step_s: f64,
    psd_segment: usize,
) -> SectionsOutcome {
    let order: Vec<usize> = std::iter::once(tower.mode)
        .chain(coupled.iter().copied())
        .collect();
    let in_plan = |i: usize| plan.modes.contains(&(i + 1));
    let thrust = case.steady().loads.thrust_n;
    let at_rest: Vec<f64> = order
        .iter()
        .map(|&i| {
            let m = &tower.modes.modes[i];
            (m.thrust_participation * thrust + m.weight_modal_force_n) / m.modal_stiffness_n_per_m
        })
        .collect();
    let weighed = |i: usize, c: f64| if in_plan(i) { c } else { 0.0 };
    let sections = plan
        .heights_m
        .iter()
        .map(|z| {
            let section = Section::of(&tower.params, *z);
            let c: Vec<f64> = order
                .iter()
                .map(|&i| weighed(i, section.stress_mpa(tower.modes.modal_moment_n_m(i, *z))))
                .collect();
            let mean = section.stress_mpa(tower.modes.moment_n_m(&case.static_response, *z));
            let offset = mean - c.iter().zip(&at_rest).map(|(c, e)| c * e).sum::<f64>();
            RecordSection {
                section,
                coefficients: c,
                offset,
            }
        })
        .collect();
    let n = tower.modes.heights_m.len();
    let tops: Vec<f64> = order
        .iter()
        .map(|&i| weighed(i, tower.modes.modes[i].top()))
        .collect();
    let top_offset =
        case.static_response[n - 1] - tops.iter().zip(&at_rest).map(|(t, e)| t * e).sum::<f64>();
    let modal: Vec<ModalRecord> = records
        .iter()
        .map(|r| {
            let series = |own: &Vec<f64>, f: fn(&ModalSeries) -> &Vec<f64>| {
                std::iter::once(own.clone())
                    .chain(r.coupled.iter().map(|c| f(c).clone()))
                    .collect()
            };
            ModalRecord {
                eta: series(&r.eta, |c| &c.eta),
                eta_dot: series(&r.eta_dot, |c| &c.eta_dot),
                eta_ddot: series(&r.eta_ddot, |c| &c.eta_ddot),
            }
        })
        .collect();
    sections_of_records(
        plan,
        sections,
        (&tops, top_offset),
        &modal,
        time_step_s,
        psd_segment,
    )
}
