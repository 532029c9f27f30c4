//! Process `monte-carlo`: the time-domain route that checks the others (MODEL.md §9) —
//! inputs, their validation and sizing, and the document of [`crate::study::monte_carlo`].

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::SAMPLED_MEMBERS;
use super::input::{discretisation, resolve_plan, route_inputs, Checks, LoadRoute};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::model::structure::Structure;
use crate::observe::Observer;
use crate::processes::input::aerodynamics::{AerodynamicsChoice, AerodynamicsInput};
use crate::processes::input::RotorSupport;
use crate::study::load::{Forcing, Load};
use crate::study::monte_carlo::{Estimators, MonteCarloOutcome, MonteCarloProblem};
pub use crate::study::monte_carlo::{Integration, MAX_TOTAL_STEPS};

/// Most realisations.
pub const MAX_REALISATIONS: u64 = 10_000;

route_inputs! {
    /// Inputs of `monte-carlo` (its sections come from the simulated modal coordinates: a tower,
    /// `modal-zoh`).
    #[schema(example = json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"mean_n": 30, "std_n": 5}}, "discretisation": {"duration_s": 600}}))]
    MonteCarloInputs {
        /// `white_noise`, `ar1`, `wind` (`forcing` `kaimal` default, `white`, `ar1`),
        /// `tower_drag` or `force_pdf` (white, tabulated).
        discretisation: MonteCarloDiscretisation,
        options: MonteCarloOptions
    }
}

discretisation! {
    /// `discretisation` of `monte-carlo`.
    MonteCarloDiscretisation {
        /// Kept record per realisation (default 1800 s).
        #[schema(exclusive_minimum = 0.0, maximum = 1e8)]
        duration_s: Option<f64>,
        /// Start-up transient discarded before it (default 60 s).
        #[schema(minimum = 0.0)]
        transient_s: Option<f64>,
        /// Default 1.
        seed: Option<u64>,
        /// Independent realisations, run in parallel (default 1).
        #[schema(minimum = 1, maximum = 10000)]
        realisations: Option<u64>,
        integration: Option<Integration>,
    }
}

/// Options of `monte-carlo`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloOptions {
    /// Points of the marginal PDFs (default 201).
    #[schema(minimum = 3, maximum = 20001)]
    pub grid_points: Option<u64>,
    /// Points per axis of the joint histogram (default 61).
    #[schema(minimum = 3, maximum = 1001)]
    pub joint_grid_points: Option<u64>,
    /// Half-width of the grids in sample standard deviations (default 5).
    #[schema(exclusive_minimum = 0.0, maximum = 40.0)]
    pub std_range: Option<f64>,
    /// Welch segment length, s (default 204.8 s).
    #[schema(exclusive_minimum = 0.0)]
    pub psd_segment_s: Option<f64>,
    /// Largest autocovariance lag, s (default 20 s).
    #[schema(exclusive_minimum = 0.0)]
    pub max_lag_s: Option<f64>,
}

process! {
    /// Monte Carlo simulation in the time domain
    ///
    /// Simulates the force (white noise, AR(1), Kaimal turbulence by FFT through the thrust model,
    /// tower drag) and integrates an SDOF or tower mode (exact ZOH) or the full tower (Newmark);
    /// sample moments, KDE and histogram PDFs, joint histogram, Welch PSD, autocovariance, counted
    /// up-crossings and tail probabilities with intervals. Seeded: the same seed gives the same
    /// result whatever the thread count.
    MonteCarloProcess = "monte-carlo", MonteCarloInputs => MonteCarloResults(MonteCarloOutcome), prepare
}

fn prepare(raw: &MonteCarloInputs, _: &Value, limits: &Limits) -> Preparation {
    let problem = problem(raw)?;
    problem
        .check_size(limits.memory_budget_bytes)
        .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
    Ok(Box::new(problem))
}

/// The loads Monte Carlo simulates.
pub const SIMULATED_LOADS: LoadRoute = LoadRoute::new(
    SAMPLED_MEMBERS,
    "monte-carlo takes white_noise, ar1, wind, tower_drag or force_pdf",
    Forcing::Kaimal,
);

/// The estimators' options, checked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EstimatorOptions {
    pub grid_points: u64,
    pub joint_points: u64,
    pub std_range: f64,
    pub psd_segment_s: f64,
    pub max_lag_s: f64,
}

impl EstimatorOptions {
    /// Checks `options` and applies the defaults (201 points, 61² joint, ±5σ, 204.8 s
    /// segments, 20 s of lags).
    pub fn resolve(o: &MonteCarloOptions, checks: &mut Checks) -> Self {
        let grid_points = o.grid_points.unwrap_or(201);
        checks.count("/inputs/options/grid_points", grid_points, 3, 20_001);
        let joint_points = o.joint_grid_points.unwrap_or(61);
        checks.count("/inputs/options/joint_grid_points", joint_points, 3, 1_001);
        let std_range = o.std_range.unwrap_or(5.0);
        checks.positive_at_most("/inputs/options/std_range", std_range, 40.0);
        let psd_segment_s = o.psd_segment_s.unwrap_or(204.8);
        checks.positive("/inputs/options/psd_segment_s", psd_segment_s);
        let max_lag_s = o.max_lag_s.unwrap_or(20.0);
        checks.positive("/inputs/options/max_lag_s", max_lag_s);
        Self {
            grid_points,
            joint_points,
            std_range,
            psd_segment_s,
            max_lag_s,
        }
    }

    /// The estimators on records of `steps` steps of `dt`, the first `skip` discarded.
    pub fn at(&self, dt: f64, steps: usize, skip: usize) -> Estimators {
        Estimators {
            grid_points: self.grid_points as usize,
            joint_points: self.joint_points as usize,
            std_range: self.std_range,
            segment: ((self.psd_segment_s / dt).round() as usize).clamp(16, steps - skip),
            max_lag: ((self.max_lag_s / dt).round() as usize).clamp(1, steps - skip - 1),
        }
    }
}

/// Steps per realisation and of the transient for records of `duration_s` after
/// `transient_s` at `dt`: refused over the step limit or when too short to estimate from.
pub fn record_steps(
    dt: f64,
    duration_s: f64,
    transient_s: f64,
    realisations: u64,
) -> Result<(usize, usize), ProcessError> {
    let steps_f = ((duration_s + transient_s) / dt).ceil();
    let total = steps_f * realisations as f64;
    if total > MAX_TOTAL_STEPS {
        return Err(ProcessError::LimitExceeded {
            pointer: "/inputs/discretisation/duration_s".into(),
            message: format!(
                "{realisations} realisation(s) of {steps_f} steps make {total:e} steps, over the limit of {MAX_TOTAL_STEPS:e}"
            ),
            limit: MAX_TOTAL_STEPS,
            requested: total,
        });
    }
    let skip = (transient_s / dt).round() as usize;
    let steps = steps_f as usize;
    if steps <= skip + 16 {
        return Err(ProcessError::field(
            "/inputs/discretisation/duration_s",
            "too short: keep at least 16 steps after the transient",
        ));
    }
    Ok((steps, skip))
}

/// Checks the records' length, transient and count.
pub fn check_records(duration_s: f64, transient_s: f64, realisations: u64, checks: &mut Checks) {
    let p = "/inputs/discretisation";
    checks.positive_at_most(&format!("{p}/duration_s"), duration_s, 1e8);
    checks.non_negative(&format!("{p}/transient_s"), transient_s);
    checks.count(
        &format!("{p}/realisations"),
        realisations,
        1,
        MAX_REALISATIONS,
    );
}

/// Checks that the integration fits the structure, the load and the sections.
fn check_integration(
    integration: Integration,
    structure: Option<&Structure>,
    load: Option<&Load>,
    sections: bool,
    checks: &mut Checks,
) {
    if integration != Integration::MdofNewmark {
        return;
    }
    let p = "/inputs/discretisation/integration";
    if matches!(structure, Some(Structure::Sdof(_))) {
        checks.error(p, "mdof-newmark needs a tower");
    }
    if load.is_some_and(|l| !l.acts_at_top()) {
        checks.error(
            p,
            "tower drag is simulated on the modal equation (modal-zoh)",
        );
    }
    if sections {
        checks.error(
            p,
            "sections are computed from the modal coordinates: use modal-zoh",
        );
    }
}

/// Validates and sizes `monte-carlo`'s inputs into its problem.
pub fn problem(raw: &MonteCarloInputs) -> Result<MonteCarloProblem, ProcessError> {
    let mut checks = Checks::new();
    let d = &raw.discretisation;
    let basis = raw.basis(&SIMULATED_LOADS, &mut checks);
    let mut choice = raw.rotor(RotorSupport::Yes, &mut checks);
    let (dt, load) = (basis.time_step_s, basis.load.clone());
    let duration = d.duration_s.unwrap_or(1800.0);
    let transient = d.transient_s.unwrap_or(60.0);
    let realisations = d.realisations.unwrap_or(1);
    check_records(duration, transient, realisations, &mut checks);
    let integration = d.integration.unwrap_or_default();
    let estimators = EstimatorOptions::resolve(&raw.options, &mut checks);
    let drag = load.as_ref().is_some_and(|l| !l.acts_at_top());
    let plan = match drag {
        true => raw.plan().single_mode_superposed(),
        false => raw.plan(),
    };
    let plan = resolve_plan(&plan, basis.structure.as_ref(), &mut checks);
    if choice.rotor && integration == Integration::MdofNewmark {
        if raw.aerodynamics == Some(AerodynamicsInput::Rotor) {
            checks.error(
                "/inputs/discretisation/integration",
                "the turbine runs in the loop on the RNA tower's modes: `modal-zoh`",
            );
        } else {
            choice = AerodynamicsChoice {
                rotor: false,
                default_declined: Some("the default aerodynamics is the rotor, which runs on the RNA tower's modes (`modal-zoh`), not the full tower's Newmark integration: this is the thesis' model, as `aerodynamics: thesis` gives it".into()),
            };
        }
    }
    let structure = basis.structure.as_ref();
    check_integration(
        integration,
        structure,
        load.as_ref(),
        plan.is_some(),
        &mut checks,
    );
    let mode = raw.structure.mode.unwrap_or(1) as usize;
    if drag && plan.as_ref().is_some_and(|p| p.modes != [mode]) {
        checks.error(
            "/inputs/structure/modes",
            format!("tower drag is projected on one mode: modes must be [{mode}] (the `mode` simulated)"),
        );
    }
    checks.finish()?;
    let (steps, skip) = record_steps(dt, duration, transient, realisations)?;
    let (structure, load, _) = basis.resolved()?;
    Ok(MonteCarloProblem {
        sections: plan,
        structure,
        load,
        time_step_s: dt,
        steps,
        skip,
        seed: d.seed.unwrap_or(1),
        realisations: realisations as usize,
        integration,
        estimators: estimators.at(dt, steps, skip),
        aerodynamics_note: choice.default_declined,
        rotor: choice
            .rotor
            .then(|| crate::processes::input::tower_turbine(&raw.structure)),
    })
}

impl Prepared for MonteCarloProblem {
    fn is_quick(&self) -> bool {
        MonteCarloProblem::is_quick(self)
    }

    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond(
            "monte-carlo",
            self.solve(observer).map(|o| o.0),
            onshore_pointer,
        )
    }
}
