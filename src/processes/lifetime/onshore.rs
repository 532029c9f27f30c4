//! `lifetime` on a tower: the load cases of a wind climate, each solved by one route, weighted
//! into a design life ([`crate::study::lifetime`]): validation by pointer, each case's typed
//! problem, and the results document.

use serde::Serialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::inputs::{LifetimeDiscretisation, LifetimeInputs, MAX_LOAD_CASES};
use crate::model::presets;
use crate::model::structure::Structure;
use crate::observe::Observer;
use crate::pde::engine::GridSpec;
use crate::processes::input::resolve_lifetime_aerodynamics;
use crate::processes::input::{
    check_forcing, resolve_grid, resolve_life, resolve_operating_range, resolve_options,
    resolve_plan, resolve_structure, resolve_time_step, resolve_wind_climate, resolve_wind_forced,
    resolved, Checks, PdeOptions, PlanInputs, WindInput,
};
use crate::processes::monte_carlo::{
    check_records, record_steps, EstimatorOptions, MonteCarloOptions,
};
use crate::processes::process::{
    document, onshore_pointer, Limits, Preparation, Prepared, ProcessError,
};
use crate::study::climate::{Weights, WindClimate};
use crate::study::lifetime::{
    CaseRoute, LifetimeCase, LifetimeMethod, LifetimeOutcome, LifetimeProblem, LifetimeSettings,
};
use crate::study::load::{Forcing, Load, WindLoad};
use crate::study::monte_carlo::{Integration, MonteCarloProblem};
use crate::study::pde::PdeProblem;
use crate::study::sections::SectionPlan;

/// The settings of a lifetime's results: the study's and the discretisation as given.
#[derive(Debug, Clone, Serialize)]
pub struct LifetimeResultSettings {
    #[serde(flatten)]
    pub study: LifetimeSettings,
    pub discretisation: LifetimeDiscretisation,
}

/// Results document of `lifetime`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeResults {
    pub process: String,
    #[serde(flatten)]
    pub outcome: LifetimeOutcome,
    /// The climate, route, life, discretisation and sections that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: LifetimeResultSettings,
}

/// A lifetime ready to run: its problem and the discretisation it echoes.
struct LifetimeRun {
    problem: LifetimeProblem,
    discretisation: LifetimeDiscretisation,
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
    if method != LifetimeMethod::MonteCarlo {
        checks.refuse(p, &mc, "applies to method monte-carlo only");
    }
    let pde = [("grid", d.grid.is_some()), ("scheme", d.scheme.is_some())];
    if method != LifetimeMethod::Pde {
        checks.refuse(p, &pde, "applies to method pde only");
    }
}

/// The load cases' winds, checked at `/inputs/load_cases/k` (the PDE's default forcing is
/// AR(1), the others' the Kaimal spectrum).
fn resolve_cases(
    raw: &LifetimeInputs,
    hub: f64,
    method: LifetimeMethod,
    checks: &mut Checks,
) -> Vec<WindLoad> {
    let p = "/inputs/load_cases";
    let forcing = if method == LifetimeMethod::Pde {
        Forcing::Ar1
    } else {
        Forcing::Kaimal
    };
    let Some(list) = &raw.load_cases else {
        return presets::iec_class_b_load_cases()
            .iter()
            .map(|c| {
                let input = WindInput::explicit(c.v_ref_m_per_s, c.sigma_v_m_per_s);
                resolve_wind_forced(&input, hub, "/inputs/load_cases/-", forcing, checks)
            })
            .collect();
    };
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
    let mut winds = Vec::with_capacity(list.len());
    for (k, w) in list.iter().enumerate() {
        let at = format!("{p}/{k}");
        let wind = resolve_wind_forced(w, hub, &at, forcing, checks);
        if method == LifetimeMethod::Pde && wind.forcing == Forcing::Kaimal {
            checks.error(
                format!("{at}/forcing"),
                "the PDE needs a sampled force: `white` or `ar1`",
            );
        }
        winds.push(wind);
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
    winds
}

/// Checks a histogram's probabilities against the cases.
fn check_histogram(q: &[f64], weights: &Weights, range: [f64; 2], checks: &mut Checks) {
    let p = "/inputs/wind_distribution/histogram/probabilities";
    let n = weights.operating.len();
    if q.len() != n {
        checks.error(
            p,
            format!(
                "give one probability per load case: {} for {n} cases",
                q.len()
            ),
        );
    }
    for (k, x) in q.iter().enumerate() {
        if !(x.is_finite() && (0.0..=1.0).contains(x)) {
            checks.error(format!("{p}/{k}"), format!("must lie in [0, 1], got {x}"));
        } else if *x > 0.0 && !weights.operating.get(k).copied().unwrap_or(true) {
            checks.error(
                format!("{p}/{k}"),
                format!("this case lies outside the operating range [{}, {}] m/s, where the thrust model does not apply: give it 0", range[0], range[1]),
            );
        }
    }
    let sum: f64 = q.iter().sum();
    if sum > 1.0 + 1e-9 {
        checks.error(p, format!("the probabilities sum to {sum}, more than 1"));
    }
}

/// A per-case problem's error points at the lifetime's own inputs.
fn case_error(e: ProcessError, k: usize, given: bool) -> ProcessError {
    let map = |p: &str| match p.strip_prefix("/inputs/load/wind") {
        Some(rest) if given => format!("/inputs/load_cases/{k}{rest}"),
        Some(rest) => format!("/inputs/load_cases{rest}"),
        None => p.to_string(),
    };
    e.map_pointers(map, |m| format!("load case {k}: {m}"))
}

/// An operating load case: its wind, its index in `load_cases` and the time step.
struct Case {
    wind: WindLoad,
    k: usize,
    time_step_s: f64,
}

/// The route of an operating case (Monte Carlo: `seed` + k).
fn case_route(
    raw: &LifetimeInputs,
    structure: &Structure,
    plan: &SectionPlan,
    grid: &GridSpec,
    Case {
        wind,
        k,
        time_step_s,
    }: Case,
    limits: &Limits,
    turbine: Option<&crate::study::turbine::TurbineOnTower>,
) -> Result<CaseRoute, ProcessError> {
    let d = &raw.discretisation;
    let given = raw.load_cases.is_some();
    let study = |e| case_error(ProcessError::from_study(e, onshore_pointer), k, given);
    Ok(match raw.method.unwrap_or_default() {
        LifetimeMethod::Analytic => CaseRoute::Analytic,
        LifetimeMethod::MonteCarlo => {
            let realisations = d.realisations.unwrap_or(6);
            let (steps, skip) = record_steps(
                time_step_s,
                d.duration_s.unwrap_or(600.0),
                d.transient_s.unwrap_or(60.0),
                realisations,
            )
            .map_err(|e| case_error(e, k, given))?;
            let mut checks = Checks::new();
            let estimators = EstimatorOptions::resolve(&MonteCarloOptions::default(), &mut checks);
            let problem = MonteCarloProblem {
                structure: structure.clone(),
                load: Load::Wind(wind),
                time_step_s,
                steps,
                skip,
                seed: d.seed.unwrap_or(1).wrapping_add(k as u64),
                realisations: realisations as usize,
                integration: Integration::ModalZoh,
                estimators: estimators.at(time_step_s, steps, skip),
                sections: Some(plan.clone()),
                rotor: turbine.cloned(),
                aerodynamics_note: None,
            };
            problem
                .check_size(limits.memory_budget_bytes)
                .map_err(study)?;
            CaseRoute::MonteCarlo(Box::new(problem))
        }
        LifetimeMethod::Pde => {
            let mut checks = Checks::new();
            let options = resolve_options(&PdeOptions::default(), &mut checks);
            let scheme = d.scheme.unwrap_or_default();
            let grid_in = d.grid.clone().unwrap_or_default();
            let ar1 = wind.forcing == Forcing::Ar1;
            check_forcing(ar1, scheme, &grid_in, &options, &mut checks);
            checks.finish().map_err(|e| case_error(e, k, given))?;
            let problem = PdeProblem {
                structure: structure.clone(),
                load: Load::Wind(wind),
                time_step_s,
                scheme,
                grid: *grid,
                options,
                transient: None,
                sections: Some(plan.clone()),
                rotor: turbine.cloned(),
            };
            let study = problem.prepare(limits.memory_budget_bytes).map_err(study)?;
            CaseRoute::Pde(Box::new(study))
        }
    })
}

/// Validates a lifetime's inputs and builds every operating case's problem.
/// A tower's lifetime, ready to run.
pub fn prepare(raw: &LifetimeInputs, limits: &Limits) -> Preparation {
    Ok(Box::new(prepare_run(raw, limits)?))
}

fn prepare_run(raw: &LifetimeInputs, limits: &Limits) -> Result<LifetimeRun, ProcessError> {
    let mut checks = Checks::new();
    let d = &raw.discretisation;
    let disc = d.structural();
    let structure = resolve_structure(&raw.structure, &disc, &mut checks);
    let time_step_s = resolve_time_step(&disc, &mut checks);
    let method = raw.method.unwrap_or_default();
    let mode = raw.structure.mode.unwrap_or(1) as usize;
    let pde = method == LifetimeMethod::Pde;
    let plan = resolve_plan(
        &PlanInputs {
            structure: &raw.structure,
            sections: raw.sections.as_ref(),
            fatigue: raw.fatigue.as_ref(),
            extremes: raw.extremes.as_ref(),
            lifetime: true,
            default_modes: if pde { vec![mode] } else { vec![1, 2, 3] },
            superposes: !pde,
        },
        structure.as_ref(),
        &mut checks,
    );
    check_route_members(method, d, &mut checks);
    let grid = resolve_grid(&d.grid.clone().unwrap_or_default(), &mut checks);
    if method == LifetimeMethod::MonteCarlo {
        check_records(
            d.duration_s.unwrap_or(600.0),
            d.transient_s.unwrap_or(60.0),
            d.realisations.unwrap_or(6),
            &mut checks,
        );
    }
    let range = resolve_operating_range(
        raw.operating_range_m_per_s.as_deref(),
        "/inputs/operating_range_m_per_s",
        &mut checks,
    );
    let choice = resolve_lifetime_aerodynamics(
        raw.aerodynamics,
        &raw.structure,
        disc.stiffness,
        !pde,
        raw.load_cases.as_deref(),
        range,
        &mut checks,
    );
    let dynamic_inflow = raw.options.dynamic_inflow.unwrap_or(false);
    if raw.options.dynamic_inflow.is_some() {
        let p = "/inputs/options/dynamic_inflow";
        if method != LifetimeMethod::Analytic {
            checks.error(
                p,
                "applies to method analytic only (the turbine in the loop has no induction states)",
            );
        } else if !choice.rotor {
            checks.error(p, "dynamic inflow is the rotor's: it runs with `aerodynamics: rotor` (the default for the NREL 5-MW tower)");
        }
    }
    let (design_life_years, availability) = resolve_life(
        raw.design_life_years,
        raw.availability,
        ["/inputs/design_life_years", "/inputs/availability"],
        &mut checks,
    );
    let hub = structure
        .as_ref()
        .map_or_else(presets::thesis_hub_height_m, Structure::hub_height_m);
    let winds = resolve_cases(raw, hub, method, &mut checks);
    let climate = match &raw.wind_distribution {
        Some(w) => resolve_wind_climate(w, "/inputs/wind_distribution", &mut checks),
        None => WindClimate::Distribution(crate::model::wind_climate::WindDistribution::Rayleigh {
            mean_m_per_s: 10.0,
        }),
    };
    let speeds: Vec<f64> = winds.iter().map(|w| w.v_ref_m_per_s).collect();
    let weights = climate.weigh(&speeds, range);
    if !winds.is_empty() && !weights.operating.iter().any(|o| *o) {
        checks.error(
            "/inputs/operating_range_m_per_s",
            format!(
                "no load case lies in the operating range [{}, {}] m/s",
                range[0], range[1]
            ),
        );
    }
    if let WindClimate::Histogram(q) = &climate {
        check_histogram(q, &weights, range, &mut checks);
    }
    checks.finish()?;
    let plan = plan.ok_or_else(|| ProcessError::field("/inputs/structure", "invalid"))?;
    let structure = resolved(structure)?;
    let cases: Vec<LifetimeCase> = winds
        .into_iter()
        .enumerate()
        .map(|(k, wind)| LifetimeCase {
            wind,
            probability: weights.probabilities[k],
            bin_m_per_s: weights.bins_m_per_s[k],
            operating: weights.operating[k],
        })
        .collect();
    let turbine = choice.rotor.then(|| crate::study::turbine::TurbineOnTower {
        dynamic_inflow,
        ..crate::processes::input::tower_turbine(&raw.structure)
    });
    crate::processes::input::rotor::check_dynamic_inflow(dynamic_inflow, turbine.as_ref())?;
    let mut routes = Vec::with_capacity(cases.len());
    for (k, case) in cases.iter().enumerate() {
        routes.push(if case.operating {
            let case = Case {
                wind: case.wind,
                k,
                time_step_s,
            };
            case_route(
                raw,
                &structure,
                &plan,
                &grid,
                case,
                limits,
                turbine.as_ref(),
            )?
        } else {
            CaseRoute::Analytic
        });
    }
    Ok(LifetimeRun {
        problem: LifetimeProblem {
            structure,
            plan,
            cases,
            routes,
            method,
            design_life_years,
            availability,
            coverage: weights.coverage,
            climate: climate.settings(),
            operating_range_m_per_s: range,
            time_step_s,
            memory_budget_bytes: limits.memory_budget_bytes,
            turbine,
            aerodynamics_note: choice.default_declined,
        },
        discretisation: raw.discretisation.clone(),
    })
}

impl Prepared for LifetimeRun {
    fn is_quick(&self) -> bool {
        self.problem.is_quick()
    }

    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let outcome = self
            .problem
            .solve(observer)
            .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
        document(&LifetimeResults {
            process: "lifetime".into(),
            outcome,
            settings: LifetimeResultSettings {
                study: self.problem.settings(),
                discretisation: self.discretisation.clone(),
            },
        })
    }
}
