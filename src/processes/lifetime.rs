//! Process `lifetime` (FATIGUE.md §5, API.md): the load cases of a wind climate solved by one
//! route (`analytic`, `monte-carlo` or `pde`), each weighted by its bin of the hub-height wind
//! distribution inside the operating range: lifetime damage and DEL per section with each case's
//! contribution, the long-term PDF of the top displacement and the return-period extremes.
//! Cases are solved in parallel on the job's rayon pool; every case is deterministic, so the
//! result does not depend on the thread count.

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::analytic::ForceSpec;
use super::inputs::{
    hub_height_of, resolve_structure, resolve_time_step, resolve_wind_at, resolved,
    DiscretisationInput, ResolvedStructure, StiffnessRoute, StructureInput, TowerAnalysis,
    WindInput, WindLoad,
};
use super::monte_carlo::McRun;
use super::pde::PdeRun;
use super::schema::json_schema;
use super::sections::{
    plan_settings, resolve_plan, ExtremesInput, FatigueInput, PlanInputs, SectionPlan,
    SectionsInput, SectionsOutcome,
};
use super::stress::analytic_sections;
use super::validate::{parse, Checks};
use super::{Limits, Observer, Prepared, Process, ProcessError};
use crate::fatigue::assess::{MethodValues, HOURS_PER_YEAR};
use crate::fatigue::extremes::CrossingModel;
use crate::fatigue::lifetime::{lifetime_damage, lifetime_del, mixture_pdf, return_level};
use crate::model::presets;
use crate::model::wind_climate::{bins, WindDistribution};

/// Most load cases of one lifetime.
pub const MAX_LOAD_CASES: usize = 60;
/// Points of the long-term PDF.
pub const LONG_TERM_POINTS: usize = 401;

/// Inputs of `lifetime`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LifetimeInputs {
    /// A tower (the onshore routes) or `{"monopile": …}` with `sea_states` or
    /// `wind_and_wave_cases` (process `offshore`'s climate: each case analytic, fatigue at the
    /// mudline and the tower base).
    pub structure: StructureInput,
    /// On a monopile: sea states conditional on the wind speed (a speed's probabilities sum to
    /// 1), weighted by `wind_distribution`'s bins.
    pub sea_states: Option<Vec<super::offshore_climate::SeaStateRowInput>>,
    /// On a monopile: wind-and-wave cases with their shares of all time.
    pub wind_and_wave_cases: Option<Vec<super::offshore_climate::SeaStateRowInput>>,
    /// `wind` loads at increasing `v_ref_m_per_s` (default the 15 IEC class-B cases of thesis
    /// table 3, 2 … 30 m/s).
    pub load_cases: Option<Vec<WindInput>>,
    /// Default `{"rayleigh": {"mean_m_per_s": 10}}` (IEC class I).
    pub wind_distribution: Option<WindDistributionInput>,
    /// [cut-in, cut-out] (default [3, 25] m/s, NREL 5-MW): cases outside are not solved and
    /// their hours are reported as not covered.
    pub operating_range_m_per_s: Option<Vec<f64>>,
    /// Default 20 years.
    pub design_life_years: Option<f64>,
    /// Fraction of the time the turbine operates (default 1).
    pub availability: Option<f64>,
    /// Route of every case (default `analytic`).
    pub method: Option<LifetimeMethod>,
    #[serde(default)]
    pub discretisation: LifetimeDiscretisation,
    pub sections: Option<SectionsInput>,
    pub fatigue: Option<FatigueInput>,
    pub extremes: Option<ExtremesInput>,
}

/// The route that solves each load case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LifetimeMethod {
    /// Coherent modes, spectral fatigue (narrow-band, Dirlik, Tovo–Benasciutti), Rice extremes.
    #[default]
    Analytic,
    /// Simulated modal coordinates, rainflow, block maxima.
    MonteCarlo,
    /// The PDE of the solved mode, level-crossing fatigue.
    Pde,
}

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
    fn mean_m_per_s(self) -> f64 {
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

/// `discretisation` of `lifetime`: the structure's, and the route's own members (passed to it).
#[derive(Debug, Clone, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LifetimeDiscretisation {
    pub dofs: Option<u64>,
    pub stiffness: Option<StiffnessRoute>,
    pub elements: Option<u64>,
    pub time_step_s: Option<f64>,
    /// Monte Carlo: record per realisation (default 600 s).
    pub duration_s: Option<f64>,
    /// Monte Carlo: transient discarded (default 60 s).
    pub transient_s: Option<f64>,
    /// Monte Carlo: realisations per case (default 6).
    pub realisations: Option<u64>,
    /// Monte Carlo: case k (0-based among the operating cases) uses seed + k (default 1).
    pub seed: Option<u64>,
    /// PDE: the grid, as the `pde` process takes it.
    #[schema(value_type = Object)]
    pub grid: Option<Value>,
    /// PDE: `moment` (default) or `simple`.
    #[schema(value_type = String)]
    pub scheme: Option<Value>,
}

/// One section in one load case.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CaseSection {
    pub height_m: f64,
    pub mean_mpa: f64,
    pub std_mpa: f64,
    pub damage_per_hour: MethodValues,
    pub del_mpa: MethodValues,
}

/// One load case: its bin and its short-term results.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CaseDocument {
    pub v_ref_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    /// Its share of all time (0 outside the operating range).
    pub probability: f64,
    /// [lower, upper] edges of its bin (absent when not operating or from a histogram).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bin_m_per_s: Option<[f64; 2]>,
    pub operating: bool,
    pub displacement_mean_m: Option<f64>,
    pub displacement_std_m: Option<f64>,
    pub sections: Vec<CaseSection>,
}

/// One section over the lifetime.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeSection {
    pub height_m: f64,
    pub diameter_m: f64,
    pub thickness_m: f64,
    /// Palmgren–Miner damage over the design life (1 = failure).
    pub lifetime_damage: MethodValues,
    /// Years to a damage of 1 at this climate.
    pub fatigue_life_years: MethodValues,
    /// DEL of the nominal stress over the design life for N_eq = `reference_cycles`.
    pub lifetime_del_mpa: MethodValues,
    /// Each load case's share of `lifetime_damage`, in the order of `load_cases`.
    pub contributions: Vec<MethodValues>,
    /// The stress exceeded once per return period (long-term up-crossing rate).
    pub extreme_stress_mpa: f64,
}

/// The long-term PDF of the top displacement while operating.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LongTermPdf {
    pub x_m: Vec<f64>,
    /// 1/m, the mixture of the cases' PDFs weighted by their probability.
    pub density: Vec<f64>,
}

/// How much of the wind climate the load cases cover.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Coverage {
    pub operating_fraction: f64,
    pub not_covered_fraction: f64,
    /// Σ of the cases' probabilities (equals `operating_fraction` for a distribution).
    pub probability_sum: f64,
}

/// The long-term extremes.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeExtremes {
    pub return_period_years: f64,
    /// The top displacement exceeded once per return period.
    pub displacement_m: f64,
}

/// Results document of `lifetime`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeResults {
    pub process: String,
    pub method: LifetimeMethod,
    pub load_cases: Vec<CaseDocument>,
    pub sections: Vec<LifetimeSection>,
    pub long_term_pdf: LongTermPdf,
    pub extremes: LifetimeExtremes,
    pub coverage: Coverage,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

/// A load case resolved.
struct Case {
    wind: WindLoad,
    /// The case's `wind` object for the per-case process inputs.
    json: Value,
    probability: f64,
    bin: Option<[f64; 2]>,
    operating: bool,
}

/// A case ready to run on its route.
enum Runner {
    Analytic,
    MonteCarlo(Box<McRun>),
    Pde(Box<PdeRun>),
}

struct LifetimeRun {
    structure: ResolvedStructure,
    plan: SectionPlan,
    cases: Vec<Case>,
    runners: Vec<Runner>,
    method: LifetimeMethod,
    design_life_years: f64,
    availability: f64,
    distribution: Value,
    operating_range: [f64; 2],
    time_step_s: f64,
    coverage: Coverage,
    discretisation: LifetimeDiscretisation,
    memory_budget_bytes: u64,
}

pub struct LifetimeProcess;

impl Process for LifetimeProcess {
    fn id(&self) -> &'static str {
        "lifetime"
    }
    fn title(&self) -> &'static str {
        "Lifetime fatigue and extremes over a wind climate"
    }
    fn description(&self) -> &'static str {
        "Solves a set of wind load cases (default the 15 IEC class-B cases) by the analytic, \
         Monte Carlo or PDE route and weights them by the hub-height wind distribution inside \
         the operating range: lifetime damage, fatigue life and DEL per tower section with each \
         case's contribution, the long-term PDF of the top displacement, and the return-period \
         extremes of stress and displacement. On a tower on a monopile (`structure.monopile`), \
         wind-and-wave cases (`sea_states` conditional on the wind speed, or \
         `wind_and_wave_cases`) weighted the same way, each by the analytic route of process \
         `offshore`, with Dirlik fatigue at the mudline and the tower base."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<LifetimeInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<LifetimeResults>()
    }
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        if super::lifetime_offshore::applies(inputs) {
            return super::lifetime_offshore::prepare(inputs, limits);
        }
        let raw: LifetimeInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let d = &raw.discretisation;
        let disc = DiscretisationInput {
            dofs: d.dofs,
            stiffness: d.stiffness,
            elements: d.elements,
            time_step_s: d.time_step_s,
        };
        let structure = resolve_structure(&raw.structure, &disc, &mut checks);
        let time_step_s = resolve_time_step(&disc, &mut checks);
        let method = raw.method.unwrap_or_default();
        let mode = raw.structure.mode.unwrap_or(1) as usize;
        let plan = resolve_plan(
            &PlanInputs {
                structure: &raw.structure,
                sections: raw.sections.as_ref(),
                fatigue: raw.fatigue.as_ref(),
                extremes: raw.extremes.as_ref(),
                lifetime: true,
                default_modes: if method == LifetimeMethod::Pde {
                    vec![mode]
                } else {
                    vec![1, 2, 3]
                },
                superposes: method != LifetimeMethod::Pde,
            },
            structure.as_ref(),
            &mut checks,
        );
        check_route_members(method, d, &mut checks);
        let range = raw
            .operating_range_m_per_s
            .clone()
            .unwrap_or_else(|| vec![3.0, 25.0]);
        let rp = "/inputs/operating_range_m_per_s";
        let operating_range = match range[..] {
            [a, b] if a.is_finite() && b.is_finite() && a >= 0.0 && b > a && b <= 100.0 => [a, b],
            _ => {
                checks.error(
                    rp,
                    format!(
                        "give [cut-in, cut-out] with 0 ≤ cut-in < cut-out ≤ 100 m/s, got {range:?}"
                    ),
                );
                [3.0, 25.0]
            }
        };
        let design_life_years = raw.design_life_years.unwrap_or(20.0);
        checks.positive_at_most("/inputs/design_life_years", design_life_years, 200.0);
        let availability = raw.availability.unwrap_or(1.0);
        if !(availability.is_finite() && availability > 0.0 && availability <= 1.0) {
            checks.error(
                "/inputs/availability",
                format!("must lie in (0, 1], got {availability}"),
            );
        }
        let hub = structure.as_ref().map(hub_height_of).unwrap_or(90.55);
        let (winds, jsons) = resolve_cases(&raw, inputs, hub, &mut checks);
        let distribution =
            raw.wind_distribution
                .clone()
                .unwrap_or(WindDistributionInput::Rayleigh(RayleighInput {
                    mean_m_per_s: Some(10.0),
                    iec_class: None,
                }));
        let (cases, coverage, distribution_settings) =
            weigh_cases(&distribution, winds, jsons, operating_range, &mut checks);
        checks.finish()?;
        let plan = plan.ok_or_else(|| ProcessError::field("/inputs/structure", "invalid"))?;
        let structure = resolved(structure)?;
        let mut runners = Vec::with_capacity(cases.len());
        for (k, case) in cases.iter().enumerate() {
            if !case.operating {
                runners.push(Runner::Analytic);
                continue;
            }
            let case_inputs = || case_inputs(inputs, &raw, &plan, case, method, k as u64);
            let remap = |e: ProcessError| remap_case_error(e, k, raw.load_cases.is_some());
            runners.push(match method {
                LifetimeMethod::Analytic => Runner::Analytic,
                LifetimeMethod::MonteCarlo => Runner::MonteCarlo(Box::new(
                    McRun::prepare(&case_inputs(), limits).map_err(remap)?,
                )),
                LifetimeMethod::Pde => Runner::Pde(Box::new(
                    PdeRun::prepare(&case_inputs(), limits).map_err(remap)?,
                )),
            });
        }
        Ok(Box::new(LifetimeRun {
            structure,
            plan,
            cases,
            runners,
            method,
            design_life_years,
            availability,
            distribution: distribution_settings,
            operating_range,
            time_step_s,
            coverage,
            discretisation: raw.discretisation.clone(),
            memory_budget_bytes: limits.memory_budget_bytes,
        }))
    }
}

/// The route's own members of `discretisation` belong to that route.
fn check_route_members(method: LifetimeMethod, d: &LifetimeDiscretisation, checks: &mut Checks) {
    let p = "/inputs/discretisation";
    let mc = [
        ("duration_s", d.duration_s.is_some()),
        ("transient_s", d.transient_s.is_some()),
        ("realisations", d.realisations.is_some()),
        ("seed", d.seed.is_some()),
    ];
    let pde = [("grid", d.grid.is_some()), ("scheme", d.scheme.is_some())];
    for (name, given) in mc {
        if given && method != LifetimeMethod::MonteCarlo {
            checks.error(format!("{p}/{name}"), "applies to method monte-carlo only");
        }
    }
    for (name, given) in pde {
        if given && method != LifetimeMethod::Pde {
            checks.error(format!("{p}/{name}"), "applies to method pde only");
        }
    }
}

/// The load cases' winds (checked at `/inputs/load_cases/k`) and their JSON.
fn resolve_cases(
    raw: &LifetimeInputs,
    inputs: &Value,
    hub: f64,
    checks: &mut Checks,
) -> (Vec<WindLoad>, Vec<Value>) {
    let p = "/inputs/load_cases";
    match &raw.load_cases {
        None => presets::iec_class_b_load_cases()
            .iter()
            .map(|c| {
                let json =
                    json!({"v_ref_m_per_s": c.v_ref_m_per_s, "sigma_v_m_per_s": c.sigma_v_m_per_s});
                let input: WindInput = serde_json::from_value(json.clone()).expect("preset case");
                (
                    resolve_wind_at(&input, hub, "/inputs/load_cases/-", checks),
                    json,
                )
            })
            .unzip(),
        Some(list) => {
            if list.is_empty() {
                checks.error(p, "give at least one load case");
            }
            if list.len() > MAX_LOAD_CASES {
                checks.error(
                    p,
                    format!(
                        "{} load cases exceed the limit of {MAX_LOAD_CASES}",
                        list.len()
                    ),
                );
            }
            let mut winds = Vec::new();
            let mut jsons = Vec::new();
            for (k, w) in list.iter().enumerate() {
                let at = format!("{p}/{k}");
                winds.push(resolve_wind_at(w, hub, &at, checks));
                jsons.push(inputs["load_cases"][k].clone());
                if k > 0 && w.v_ref_m_per_s <= list[k - 1].v_ref_m_per_s {
                    checks.error(
                        format!("{at}/v_ref_m_per_s"),
                        format!(
                            "load cases must be in increasing order of v_ref_m_per_s: {} follows {}",
                            w.v_ref_m_per_s,
                            list[k - 1].v_ref_m_per_s
                        ),
                    );
                }
            }
            (winds, jsons)
        }
    }
}

/// Each case's probability and bin, and the coverage.
fn weigh_cases(
    distribution: &WindDistributionInput,
    winds: Vec<WindLoad>,
    jsons: Vec<Value>,
    [cut_in, cut_out]: [f64; 2],
    checks: &mut Checks,
) -> (Vec<Case>, Coverage, Value) {
    let p = "/inputs/wind_distribution";
    let operating: Vec<bool> = winds
        .iter()
        .map(|w| w.v_ref_m_per_s >= cut_in && w.v_ref_m_per_s <= cut_out)
        .collect();
    if !winds.is_empty() && !operating.iter().any(|o| *o) {
        checks.error(
            "/inputs/operating_range_m_per_s",
            format!("no load case lies in the operating range [{cut_in}, {cut_out}] m/s"),
        );
    }
    let mut probabilities = vec![0.0; winds.len()];
    let mut edges: Vec<Option<[f64; 2]>> = vec![None; winds.len()];
    let (coverage, settings) = match distribution {
        WindDistributionInput::Histogram(h) => {
            let q = &h.probabilities;
            if q.len() != winds.len() {
                checks.error(
                    format!("{p}/histogram/probabilities"),
                    format!(
                        "give one probability per load case: {} for {} cases",
                        q.len(),
                        winds.len()
                    ),
                );
            }
            for (k, x) in q.iter().enumerate() {
                if !(x.is_finite() && (0.0..=1.0).contains(x)) {
                    checks.error(
                        format!("{p}/histogram/probabilities/{k}"),
                        format!("must lie in [0, 1], got {x}"),
                    );
                } else if *x > 0.0 && !operating.get(k).copied().unwrap_or(true) {
                    checks.error(
                        format!("{p}/histogram/probabilities/{k}"),
                        format!("this case lies outside the operating range [{cut_in}, {cut_out}] m/s, where the thrust model does not apply: give it 0"),
                    );
                }
            }
            let sum: f64 = q.iter().sum();
            if sum > 1.0 + 1e-9 {
                checks.error(
                    format!("{p}/histogram/probabilities"),
                    format!("the probabilities sum to {sum}, more than 1"),
                );
            }
            for (k, x) in q.iter().enumerate().take(winds.len()) {
                probabilities[k] = *x;
            }
            (
                Coverage {
                    operating_fraction: sum,
                    not_covered_fraction: 1.0 - sum,
                    probability_sum: sum,
                },
                json!({"histogram": q}),
            )
        }
        other => {
            let dist = match other {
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
                            checks.positive_at_most(&format!("{p}/rayleigh/mean_m_per_s"), m, 50.0);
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
                    WindDistribution::Rayleigh { mean_m_per_s: mean }
                }
                WindDistributionInput::Weibull(w) => {
                    checks.positive_at_most(&format!("{p}/weibull/shape"), w.shape, 20.0);
                    checks.positive_at_most(
                        &format!("{p}/weibull/scale_m_per_s"),
                        w.scale_m_per_s,
                        50.0,
                    );
                    WindDistribution::Weibull {
                        shape: w.shape,
                        scale_m_per_s: w.scale_m_per_s,
                    }
                }
                WindDistributionInput::Histogram(_) => unreachable!("handled above"),
            };
            let speeds: Vec<f64> = winds
                .iter()
                .zip(&operating)
                .filter(|(_, o)| **o)
                .map(|(w, _)| w.v_ref_m_per_s)
                .collect();
            let valid = checks.is_empty();
            let b = if valid {
                bins(&dist, &speeds, cut_in, cut_out)
            } else {
                None
            };
            let coverage = match b {
                Some(b) => {
                    let mut j = 0;
                    for k in 0..winds.len() {
                        if operating[k] {
                            probabilities[k] = b.probabilities[j];
                            edges[k] = Some([b.edges_m_per_s[j], b.edges_m_per_s[j + 1]]);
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
            };
            (coverage, json!(dist))
        }
    };
    let cases = winds
        .into_iter()
        .zip(jsons)
        .enumerate()
        .map(|(k, (wind, json))| Case {
            wind,
            json,
            probability: probabilities[k],
            bin: edges[k],
            operating: operating[k],
        })
        .collect();
    (cases, coverage, settings)
}

/// The per-case inputs of the route's own process.
fn case_inputs(
    inputs: &Value,
    raw: &LifetimeInputs,
    plan: &SectionPlan,
    case: &Case,
    method: LifetimeMethod,
    k: u64,
) -> Value {
    let d = &raw.discretisation;
    let mut disc = json!({});
    for (name, v) in [
        ("dofs", d.dofs.map(|x| json!(x))),
        ("stiffness", d.stiffness.map(|x| json!(x))),
        ("elements", d.elements.map(|x| json!(x))),
        ("time_step_s", d.time_step_s.map(|x| json!(x))),
    ] {
        if let Some(v) = v {
            disc[name] = v;
        }
    }
    match method {
        LifetimeMethod::MonteCarlo => {
            disc["duration_s"] = json!(d.duration_s.unwrap_or(600.0));
            disc["realisations"] = json!(d.realisations.unwrap_or(6));
            disc["seed"] = json!(d.seed.unwrap_or(1).wrapping_add(k));
            if let Some(t) = d.transient_s {
                disc["transient_s"] = json!(t);
            }
        }
        LifetimeMethod::Pde => {
            if let Some(g) = &d.grid {
                disc["grid"] = g.clone();
            }
            if let Some(s) = &d.scheme {
                disc["scheme"] = s.clone();
            }
        }
        LifetimeMethod::Analytic => {}
    }
    let mut out = json!({
        "structure": inputs["structure"].clone(),
        "load": {"wind": case.json.clone()},
        "discretisation": disc,
        "sections": {"heights_m": plan.heights_m},
        "extremes": {"duration_s": plan.extremes.duration_s, "quantiles": plan.extremes.quantiles},
    });
    if let Some(f) = inputs.get("fatigue") {
        out["fatigue"] = f.clone();
    }
    out
}

/// A per-case error points at the lifetime's own inputs.
fn remap_case_error(e: ProcessError, k: usize, given: bool) -> ProcessError {
    let map = |p: &str| match p.strip_prefix("/inputs/load/wind") {
        Some(rest) if given => format!("/inputs/load_cases/{k}{rest}"),
        Some(rest) => format!("/inputs/load_cases{rest}"),
        None => p.to_string(),
    };
    e.map_pointers(map, |m| format!("load case {k}: {m}"))
}

/// A case's progress as a share of the whole job.
struct CaseProgress<'a> {
    parent: &'a dyn Observer,
    done: &'a AtomicUsize,
    total: usize,
    label: String,
}

impl Observer for CaseProgress<'_> {
    fn report(&self, fraction: f64, message: &str) {
        let done = self.done.load(Ordering::Relaxed) as f64;
        self.parent.report(
            0.95 * (done + fraction.clamp(0.0, 1.0)) / self.total as f64,
            &format!("{}: {message}", self.label),
        );
    }
    fn is_cancelled(&self) -> bool {
        self.parent.is_cancelled()
    }
}

impl LifetimeRun {
    fn solve_case(
        &self,
        k: usize,
        analysis: Option<&TowerAnalysis>,
        progress: &dyn Observer,
    ) -> Result<SectionsOutcome, ProcessError> {
        let case = &self.cases[k];
        match &self.runners[k] {
            Runner::Analytic => {
                let (ResolvedStructure::Tower { model, .. }, Some(analysis)) =
                    (&self.structure, analysis)
                else {
                    return Err(ProcessError::field(
                        "/inputs/structure/sdof",
                        "needs a tower",
                    ));
                };
                let spec = ForceSpec::Wind {
                    wind: case.wind,
                    time_step_s: self.time_step_s,
                };
                let (mean, spectrum, _) = spec.spectrum()?;
                Ok(analytic_sections(
                    model, analysis, &self.plan, mean, spectrum, false,
                )?)
            }
            Runner::MonteCarlo(run) => {
                let (results, outcome) = run.solve(progress)?;
                with_case_warnings(outcome, &results.warnings, case.wind.v_ref_m_per_s)
            }
            Runner::Pde(run) => {
                let (results, outcome) = run.solve(progress)?;
                with_case_warnings(outcome, &results.warnings, case.wind.v_ref_m_per_s)
            }
        }
    }
}

impl Prepared for LifetimeRun {
    /// The analytic route answers synchronously up to about ten times the default's work
    /// (15 cases × 3² mode pairs, 15 × 21 sections: 19 ms on one core).
    fn is_quick(&self) -> bool {
        let cases = self.cases.iter().filter(|c| c.operating).count();
        let modes = self.plan.modes.len();
        self.method == LifetimeMethod::Analytic
            && cases * modes * modes <= 1_350
            && cases * self.plan.heights_m.len() <= 3_150
    }

    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        let operating: Vec<usize> = (0..self.cases.len())
            .filter(|k| self.cases[*k].operating)
            .collect();
        let total = operating.len();
        let done = AtomicUsize::new(0);
        progress.report(0.0, &format!("{total} load cases"));
        // The modal analysis once, for the analytic route's cases.
        let analysis = match (&self.structure, self.method) {
            (ResolvedStructure::Tower { model, .. }, LifetimeMethod::Analytic) => {
                Some(model.analyse()?)
            }
            _ => None,
        };
        let one = |k: &usize| {
            if progress.is_cancelled() {
                return Err(ProcessError::Cancelled);
            }
            let case = &self.cases[*k];
            let sub = CaseProgress {
                parent: progress,
                done: &done,
                total,
                label: format!("load case at {} m/s", case.wind.v_ref_m_per_s),
            };
            let o = self.solve_case(*k, analysis.as_ref(), &sub);
            let n = done.fetch_add(1, Ordering::SeqCst) + 1;
            progress.report(
                0.95 * n as f64 / total as f64,
                &format!(
                    "load case at {} m/s done ({n} of {total})",
                    case.wind.v_ref_m_per_s
                ),
            );
            o
        };
        // Each PDE or Monte Carlo case was sized against the whole memory budget: side by side
        // only while as many as the pool runs at once fit in it together, else one after
        // another (each solve spreads over the pool itself; PDE cases take about 1.6× the time
        // for the default grids).
        let largest = self
            .runners
            .iter()
            .map(|r| match r {
                Runner::Pde(run) => run.memory_bytes(),
                Runner::MonteCarlo(run) => run.memory_bytes(),
                Runner::Analytic => 0,
            })
            .max()
            .unwrap_or(0);
        let side_by_side = largest.saturating_mul(rayon::current_num_threads() as u128)
            <= u128::from(self.memory_budget_bytes);
        let outcomes: Vec<Result<SectionsOutcome, ProcessError>> = if side_by_side {
            operating.par_iter().map(one).collect()
        } else {
            operating.iter().map(one).collect()
        };
        if progress.is_cancelled() {
            return Err(ProcessError::Cancelled);
        }
        let outcomes: Vec<SectionsOutcome> = outcomes.into_iter().collect::<Result<_, _>>()?;
        progress.report(0.96, "lifetime");
        let results = self.assemble(&operating, &outcomes);
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}

impl LifetimeRun {
    fn assemble(&self, operating: &[usize], outcomes: &[SectionsOutcome]) -> LifetimeResults {
        let mut warnings: Vec<String> = Vec::new();
        for o in outcomes {
            for w in &o.warnings {
                if !warnings.contains(w) {
                    warnings.push(w.clone());
                }
            }
        }
        let p: Vec<f64> = operating
            .iter()
            .map(|k| self.cases[*k].probability)
            .collect();
        let f = &self.plan.fatigue;
        let mut extrapolated: Vec<f64> = Vec::new();
        let mut load_cases: Vec<CaseDocument> = self
            .cases
            .iter()
            .map(|c| CaseDocument {
                v_ref_m_per_s: c.wind.v_ref_m_per_s,
                sigma_v_m_per_s: c.wind.sigma_v_m_per_s,
                probability: c.probability,
                bin_m_per_s: c.bin,
                operating: c.operating,
                displacement_mean_m: None,
                displacement_std_m: None,
                sections: Vec::new(),
            })
            .collect();
        for (k, o) in operating.iter().zip(outcomes) {
            let doc = &mut load_cases[*k];
            let (mean, std) = pdf_moments(&o.top.x_m, &o.top.density);
            doc.displacement_mean_m = Some(mean);
            doc.displacement_std_m = Some(std);
            doc.sections = o
                .sections
                .iter()
                .map(|s| CaseSection {
                    height_m: s.document.height_m,
                    mean_mpa: s.document.stress.mean_mpa,
                    std_mpa: s.document.stress.std_mpa,
                    damage_per_hour: s.document.fatigue.damage_per_hour,
                    del_mpa: s.document.fatigue.del_mpa,
                })
                .collect();
        }
        let sections = (0..self.plan.heights_m.len())
            .map(|i| {
                let d: Vec<MethodValues> = outcomes
                    .iter()
                    .map(|o| o.sections[i].document.fatigue.damage_per_hour)
                    .collect();
                let del: Vec<MethodValues> = outcomes
                    .iter()
                    .map(|o| o.sections[i].document.fatigue.del_mpa)
                    .collect();
                let damage = lifetime_damage(self.design_life_years, self.availability, &p, &d);
                let hours = self.design_life_years * HOURS_PER_YEAR * self.availability;
                let mut contributions = vec![MethodValues::default(); self.cases.len()];
                for ((k, dk), pk) in operating.iter().zip(&d).zip(&p) {
                    contributions[*k] = dk.map(|x| Some(x * pk * hours));
                    contributions[*k] = MethodValues::ratio(&contributions[*k], &damage);
                }
                let crossings: Vec<(f64, &CrossingModel)> = outcomes
                    .iter()
                    .zip(&p)
                    .map(|(o, pk)| (*pk, &o.sections[i].crossing))
                    .collect();
                let first = &outcomes[0].sections[i].document;
                let level = return_level(&crossings, self.plan.extremes.return_period_years);
                if let Some(top) = tabulated_top(&crossings) {
                    if level > top && !extrapolated.contains(&first.height_m) {
                        extrapolated.push(first.height_m);
                    }
                }
                LifetimeSection {
                    height_m: first.height_m,
                    diameter_m: first.diameter_m,
                    thickness_m: first.thickness_m,
                    fatigue_life_years: damage
                        .map(|x| (x > 0.0).then(|| self.design_life_years / x)),
                    lifetime_damage: damage,
                    lifetime_del_mpa: lifetime_del(
                        self.design_life_years,
                        self.availability,
                        &p,
                        &del,
                        f.wohler_exponent,
                        f.reference_cycles,
                    ),
                    contributions,
                    extreme_stress_mpa: level,
                }
            })
            .collect();
        if !extrapolated.is_empty() {
            warnings.push(format!(
                "the return-period stress at {} m lies beyond every case's tabulated up-crossing rates: it is extrapolated with an exponential tail (heavier than a Gaussian's, so on the safe side); widen the grid (PDE) or the records (Monte Carlo) to tabulate it",
                extrapolated.iter().map(|h| h.to_string()).collect::<Vec<_>>().join(", ")
            ));
        }
        let pdfs: Vec<(f64, &[f64], &[f64])> = outcomes
            .iter()
            .zip(&p)
            .map(|(o, pk)| (*pk, o.top.x_m.as_slice(), o.top.density.as_slice()))
            .collect();
        let (x_m, density) = mixture_pdf(&pdfs, LONG_TERM_POINTS);
        let tops: Vec<(f64, &CrossingModel)> = outcomes
            .iter()
            .zip(&p)
            .map(|(o, pk)| (*pk, &o.top.crossing))
            .collect();
        if self.coverage.not_covered_fraction > 0.05 {
            warnings.push(format!(
                "{:.1} % of the time lies outside the operating range or the load cases' bins and is not covered (parked or idling loads are not modelled)",
                100.0 * self.coverage.not_covered_fraction
            ));
        }
        LifetimeResults {
            process: "lifetime".into(),
            method: self.method,
            load_cases,
            sections,
            long_term_pdf: LongTermPdf { x_m, density },
            extremes: LifetimeExtremes {
                return_period_years: self.plan.extremes.return_period_years,
                displacement_m: return_level(&tops, self.plan.extremes.return_period_years),
            },
            coverage: self.coverage.clone(),
            warnings,
            settings: json!({
                "structure": match &self.structure {
                    ResolvedStructure::Tower { model, mode } => json!({"tower": model, "mode": mode}),
                    ResolvedStructure::Sdof(o) => json!({"sdof": o}),
                },
                "method": self.method,
                "wind_distribution": self.distribution,
                "operating_range_m_per_s": self.operating_range,
                "design_life_years": self.design_life_years,
                "availability": self.availability,
                "time_step_s": self.time_step_s,
                "discretisation": self.discretisation,
                "sections": plan_settings(&self.plan),
                "long_term_rate": "nu_LT(a) = sum_k p_k nu_k(a) over the operating cases (availability not applied to extremes)",
                "bins": "each case stands for the bin halfway to its neighbours, clipped to the operating range",
            }),
        }
    }
}

/// A case's outcome with its own process' warnings, named by its wind speed.
fn with_case_warnings(
    outcome: Option<SectionsOutcome>,
    warnings: &[String],
    v_ref: f64,
) -> Result<SectionsOutcome, ProcessError> {
    let mut o =
        outcome.ok_or_else(|| ProcessError::field("/inputs/sections", "no sections computed"))?;
    o.warnings = warnings
        .iter()
        .map(|w| format!("load case at {v_ref} m/s: {w}"))
        .collect();
    Ok(o)
}

/// The highest level with a positive tabulated rate over the cases (`None` when a case is
/// Gaussian: Rice's rates need no table).
fn tabulated_top(cases: &[(f64, &CrossingModel)]) -> Option<f64> {
    let mut top = f64::NEG_INFINITY;
    for (_, m) in cases {
        match m {
            CrossingModel::Tabulated { levels, rates_hz } => {
                if let Some(k) = (0..levels.len().min(rates_hz.len()))
                    .rev()
                    .find(|k| rates_hz[*k] > 0.0)
                {
                    top = top.max(levels[k]);
                }
            }
            CrossingModel::Gaussian { .. } => return None,
        }
    }
    top.is_finite().then_some(top)
}

/// Mean and σ of a tabulated density (trapezoid).
fn pdf_moments(x: &[f64], f: &[f64]) -> (f64, f64) {
    let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for i in 1..x.len().min(f.len()) {
        let h = x[i] - x[i - 1];
        let (a, b) = (f[i - 1], f[i]);
        m0 += 0.5 * h * (a + b);
        m1 += 0.5 * h * (a * x[i - 1] + b * x[i]);
        m2 += 0.5 * h * (a * x[i - 1] * x[i - 1] + b * x[i] * x[i]);
    }
    if m0 <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = m1 / m0;
    (mean, (m2 / m0 - mean * mean).max(0.0).sqrt())
}
