//! Process `analytic`: the linear Gaussian response of an SDOF or of tower mode j (MODEL.md §5,
//! §6, §10) — inputs, their validation, and the document of [`crate::study::analytic`].

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use super::input::json_schema;
use super::input::{parse, Checks};
use super::input::{
    resolve_load, resolve_structure, resolve_time_step, resolved, DiscretisationInput, LoadInput,
    LoadRoute, StructureInput,
};
use super::input::{resolve_plan, ExtremesInput, FatigueInput, PlanInputs, SectionsInput};
use super::process::{
    components_of, document, onshore_pointer, Components, Limits, Prepared, Process, ProcessError,
};
use crate::observe::Observer;
use crate::study::analytic::{AnalyticOutcome, AnalyticProblem, GridSettings};
use crate::study::load::Forcing;

/// Inputs of `analytic`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalyticInputs {
    pub structure: StructureInput,
    /// `wind` (thrust model), `white_noise` or `ar1`.
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: DiscretisationInput,
    #[serde(default)]
    pub options: AnalyticOptions,
    /// Section stresses at these heights (tower only; with `fatigue` or `extremes` alone, the
    /// default heights).
    pub sections: Option<SectionsInput>,
    pub fatigue: Option<FatigueInput>,
    pub extremes: Option<ExtremesInput>,
}

/// Output grids of `analytic`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalyticOptions {
    /// Points of each marginal PDF (default 201, at most 20 001).
    #[schema(minimum = 2, maximum = 20001)]
    pub grid_points: Option<u64>,
    /// Points per axis of the joint PDF (default 101, at most 1 001).
    #[schema(minimum = 2, maximum = 1001)]
    pub joint_grid_points: Option<u64>,
    /// Half-width of the grids in standard deviations about the mean (default 5).
    pub std_range: Option<f64>,
}

/// Results document of `analytic`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct AnalyticResults {
    pub process: String,
    #[serde(flatten)]
    pub outcome: AnalyticOutcome,
}

/// The Gaussian loads.
pub const GAUSSIAN_LOADS: LoadRoute = LoadRoute {
    accepts: &["wind", "white_noise", "ar1"],
    refusal:
        "not a Gaussian load: use `wind`, `white_noise` or `ar1` (tower drag: process `tower-drag`)",
    default_forcing: Forcing::Kaimal,
    kaimal_refusal: None,
};

/// Checks `options` and applies the defaults.
pub fn resolve_grid(options: &AnalyticOptions, checks: &mut Checks) -> GridSettings {
    let grid_points = options.grid_points.unwrap_or(201);
    checks.count("/inputs/options/grid_points", grid_points, 2, 20_001);
    let joint = options.joint_grid_points.unwrap_or(101);
    checks.count("/inputs/options/joint_grid_points", joint, 2, 1_001);
    let std_range = options.std_range.unwrap_or(5.0);
    checks.positive_at_most("/inputs/options/std_range", std_range, 40.0);
    GridSettings {
        grid_points: grid_points as usize,
        joint_grid_points: joint as usize,
        std_range,
    }
}

pub struct AnalyticProcess;

impl Process for AnalyticProcess {
    fn id(&self) -> &'static str {
        "analytic"
    }
    fn title(&self) -> &'static str {
        "Analytic Gaussian response (random vibration)"
    }
    fn description(&self) -> &'static str {
        "Stationary response of an SDOF or of one tower mode to discrete white noise, an AR(1) \
         force, or rotor thrust under Kaimal turbulence: mean and standard deviation of \
         displacement, velocity and acceleration by adaptive spectral integration, Gaussian \
         marginal and joint PDFs, Rice's up-crossing rates, and for sampled forces the exact \
         zero-order-hold answer."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<AnalyticInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<AnalyticResults>()
    }
    fn components(&self) -> Components {
        components_of::<AnalyticInputs, AnalyticResults>()
    }
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: AnalyticInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
        let time_step_s = resolve_time_step(&raw.discretisation, &mut checks);
        let load = resolve_load(&raw.load, structure.as_ref(), &GAUSSIAN_LOADS, &mut checks);
        let grid = resolve_grid(&raw.options, &mut checks);
        let sections = resolve_plan(
            &PlanInputs {
                structure: &raw.structure,
                sections: raw.sections.as_ref(),
                fatigue: raw.fatigue.as_ref(),
                extremes: raw.extremes.as_ref(),
                lifetime: false,
                default_modes: vec![1, 2, 3],
                superposes: true,
            },
            structure.as_ref(),
            &mut checks,
        );
        checks.finish()?;
        Ok(Box::new(AnalyticProblem {
            structure: resolved(structure)?,
            load: load.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
            time_step_s,
            grid,
            sections,
        }))
    }
}

impl Prepared for AnalyticProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let outcome = self
            .solve(observer)
            .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
        Ok(document(&AnalyticResults {
            process: "analytic".into(),
            outcome,
        }))
    }
}
