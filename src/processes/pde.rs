//! Process `pde`: the stationary response PDF by cell-to-cell mapping (MODEL.md §8), for an
//! SDOF or tower mode j, under white forcing with any force PDF (Gaussian, thrust, tower drag,
//! tabulated) or AR(1)-correlated forcing.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use super::input::json_schema;
use super::input::{
    check_forcing, check_transient, resolve_grid, resolve_options, GridInput, PdeOptions, Scheme,
};
use super::input::{parse, Checks};
use super::input::{
    resolve_load, resolve_structure, resolve_time_step, resolved, DiscretisationInput, LoadInput,
    LoadRoute, StiffnessRoute, StructureInput,
};
use super::input::{resolve_plan, ExtremesInput, FatigueInput, PlanInputs, SectionsInput};
use super::process::{
    components_of, document, onshore_pointer, Components, Limits, Prepared, Process, ProcessError,
};
use crate::observe::Observer;
use crate::study::load::Forcing;
use crate::study::pde::{PdeOutcome, PdeProblem, PdeStudy};

/// Inputs of `pde`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeInputs {
    pub structure: StructureInput,
    /// `white_noise`, `ar1`, `wind` (`forcing` `white` or `ar1`, default `ar1`), `tower_drag`
    /// (white, non-Gaussian) or `force_pdf` (white, tabulated).
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: PdeDiscretisation,
    #[serde(default)]
    pub options: PdeOptions,
    /// Section stresses of the solved mode (its linear image) with level-crossing fatigue.
    pub sections: Option<SectionsInput>,
    pub fatigue: Option<FatigueInput>,
    pub extremes: Option<ExtremesInput>,
}

/// `discretisation` of `pde`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeDiscretisation {
    pub dofs: Option<u64>,
    pub stiffness: Option<StiffnessRoute>,
    pub elements: Option<u64>,
    /// Time step of the mapping and of the sampled force, s (default 0.05).
    pub time_step_s: Option<f64>,
    /// Cell grids; any part left out is chosen from the analytic moments.
    pub grid: Option<GridInput>,
    /// `moment` (default: exact ZOH map, moment-preserving remap) or `simple` (the thesis).
    pub scheme: Option<Scheme>,
}

/// Results document of `pde`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeResults {
    pub process: String,
    #[serde(flatten)]
    pub outcome: PdeOutcome,
}

pub struct PdeProcess;

impl Process for PdeProcess {
    fn id(&self) -> &'static str {
        "pde"
    }
    fn title(&self) -> &'static str {
        "Stationary response PDF by cell-to-cell mapping"
    }
    fn description(&self) -> &'static str {
        "Probability density evolution of an SDOF or tower mode by cell-to-cell mapping: white \
         forcing with any force PDF (Gaussian, thrust, tower drag, tabulated) on (x, v), or AR(1) \
         forcing on (x, v, F). Schemes: `moment` (exact ZOH map, moment-preserving remap; \
         default) and `simple` (the thesis). Stationary solve by GMRES, aggregation or power \
         iteration from a Gaussian warm start."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<PdeInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<PdeResults>()
    }
    fn components(&self) -> Components {
        components_of::<PdeInputs, PdeResults>()
    }
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let study = problem(inputs)?
            .prepare(limits.memory_budget_bytes)
            .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
        Ok(Box::new(study))
    }
}

/// The sampled loads.
pub const SAMPLED_LOADS: LoadRoute = LoadRoute {
    accepts: &["white_noise", "ar1", "wind", "tower_drag", "force_pdf"],
    refusal: "the PDE takes white_noise, ar1, wind, tower_drag or force_pdf",
    default_forcing: Forcing::Ar1,
    kaimal_refusal: Some(
        "the PDE needs a sampled force: `white` or `ar1` (the Kaimal spectrum itself is process `analytic`)",
    ),
};

/// Parses and validates `inputs` of `pde` into its problem.
pub fn problem(inputs: &Value) -> Result<PdeProblem, ProcessError> {
    let raw: PdeInputs = parse(inputs)?;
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
    let load = resolve_load(&raw.load, structure.as_ref(), &SAMPLED_LOADS, &mut checks);
    let grid_in = d.grid.clone().unwrap_or_default();
    let grid = resolve_grid(&grid_in, &mut checks);
    let options = resolve_options(&raw.options, &mut checks);
    let transient = raw
        .options
        .transient
        .as_ref()
        .and_then(|t| check_transient(t, time_step_s, &mut checks));
    let scheme = d.scheme.unwrap_or_default();
    let ar1 = load.as_ref().is_some_and(|l| l.is_ar1());
    check_forcing(ar1, scheme, &grid_in, &options, &mut checks);
    let mode = raw.structure.mode.unwrap_or(1) as usize;
    let sections = resolve_plan(
        &PlanInputs {
            structure: &raw.structure,
            sections: raw.sections.as_ref(),
            fatigue: raw.fatigue.as_ref(),
            extremes: raw.extremes.as_ref(),
            lifetime: false,
            default_modes: vec![mode],
            superposes: false,
        },
        structure.as_ref(),
        &mut checks,
    );
    if sections.is_some() && transient.is_some() {
        checks.error(
            "/inputs/options/transient",
            "sections, fatigue and extremes are of the stationary density: leave out `transient`",
        );
    }
    checks.finish()?;
    Ok(PdeProblem {
        structure: resolved(structure)?,
        load: load.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
        time_step_s,
        scheme,
        grid,
        options,
        transient,
        sections,
    })
}

impl Prepared for PdeStudy {
    fn is_quick(&self) -> bool {
        false
    }

    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let (outcome, _) = self
            .solve(observer)
            .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
        Ok(document(&PdeResults {
            process: "pde".into(),
            outcome,
        }))
    }
}
