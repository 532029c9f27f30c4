//! Process `pde`: the stationary response PDF by cell-to-cell mapping (MODEL.md §8), for an
//! SDOF or tower mode j, under white forcing with any force PDF (Gaussian, thrust, tower drag,
//! tabulated) or AR(1)-correlated forcing — inputs, their validation and sizing, and the
//! document of [`crate::study::pde`].

use serde_json::Value;

use super::declare::process;
use super::input::SAMPLED_MEMBERS;
use super::input::{
    check_forcing, check_transient, discretisation, resolve_grid, resolve_options, resolve_plan,
    route_inputs, Checks, GridInput, LoadRoute, PdeOptions, Scheme,
};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
use crate::processes::input::RotorSupport;
use crate::study::load::Forcing;
use crate::study::pde::{PdeOutcome, PdeProblem, PdeStudy};

route_inputs! {
    /// Inputs of `pde` (its sections are the solved mode's linear image, with level-crossing
    /// fatigue).
    #[schema(example = json!({"structure": {"sdof": {"mass_kg": 1, "stiffness_n_per_m": 10, "damping_ratio": 0.05}}, "load": {"white_noise": {"mean_n": 30, "std_n": 5}}}))]
    PdeInputs {
        /// `white_noise`, `ar1`, `wind` (`forcing` `white` or `ar1`, default `ar1`),
        /// `tower_drag` (white, non-Gaussian) or `force_pdf` (white, tabulated).
        discretisation: PdeDiscretisation,
        options: PdeOptions
    }
}

discretisation! {
    /// `discretisation` of `pde`.
    PdeDiscretisation {
        /// Cell grids; any part left out is chosen from the analytic moments.
        grid: Option<GridInput>,
        /// `moment` (default: exact ZOH map, moment-preserving remap) or `simple` (the thesis).
        scheme: Option<Scheme>,
    }
}

process! {
    /// Stationary response PDF by cell-to-cell mapping
    ///
    /// Probability density evolution of an SDOF or tower mode by cell-to-cell mapping: white
    /// forcing with any force PDF (Gaussian, thrust, tower drag, tabulated) on (x, v), or AR(1)
    /// forcing on (x, v, F). Schemes: `moment` (exact ZOH map, moment-preserving remap; default)
    /// and `simple` (the thesis). Stationary solve by GMRES, aggregation or power iteration from a
    /// Gaussian warm start.
    PdeProcess = "pde", PdeInputs => PdeResults(PdeOutcome), prepare
}

fn prepare(raw: &PdeInputs, _: &Value, limits: &Limits) -> Preparation {
    let study = problem(raw)?
        .prepare(limits.memory_budget_bytes)
        .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
    Ok(Box::new(study))
}

/// The sampled loads.
pub const SAMPLED_LOADS: LoadRoute = LoadRoute::new(
    SAMPLED_MEMBERS,
    "the PDE takes white_noise, ar1, wind, tower_drag or force_pdf",
    Forcing::Ar1,
)
.refusing_kaimal(
    "the PDE needs a sampled force: `white` or `ar1` (the Kaimal spectrum itself is process `analytic`)",
);

/// Validates `pde`'s inputs into its problem.
pub fn problem(raw: &PdeInputs) -> Result<PdeProblem, ProcessError> {
    let mut checks = Checks::new();
    let d = &raw.discretisation;
    let basis = raw.basis(&SAMPLED_LOADS, &mut checks);
    let choice = raw.rotor(RotorSupport::SolvedModeSections, &mut checks);
    let grid_in = d.grid.clone().unwrap_or_default();
    let grid = resolve_grid(&grid_in, &mut checks);
    let options = resolve_options(&raw.options, &mut checks);
    let transient = raw
        .options
        .transient
        .as_ref()
        .and_then(|t| check_transient(t, basis.time_step_s, &mut checks));
    let scheme = d.scheme.unwrap_or_default();
    let ar1 = basis.load.as_ref().is_some_and(|l| l.is_ar1());
    check_forcing(ar1, scheme, &grid_in, &options, &mut checks);
    let plan = raw.plan().single_mode();
    let sections = resolve_plan(&plan, basis.structure.as_ref(), &mut checks);
    if sections.is_some() && transient.is_some() {
        checks.error(
            "/inputs/options/transient",
            "sections, fatigue and extremes are of the stationary density: leave out `transient`",
        );
    }
    checks.finish()?;
    let (structure, load, time_step_s) = basis.resolved()?;
    Ok(PdeProblem {
        structure,
        load,
        time_step_s,
        scheme,
        grid,
        options,
        transient,
        sections,
        rotor: choice
            .rotor
            .then(|| crate::processes::input::tower_turbine(&raw.structure)),
    })
}

impl Prepared for PdeStudy {
    fn is_quick(&self) -> bool {
        false
    }

    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("pde", self.solve(observer).map(|o| o.0), onshore_pointer)
    }
}
