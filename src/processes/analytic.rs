//! Process `analytic`: the linear Gaussian response of an SDOF or of tower mode j (MODEL.md §5,
//! §6, §10) — inputs, their validation, and the document of [`crate::study::analytic`].

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::{
    resolve_plan, route_inputs, AerodynamicsInput, Checks, DiscretisationInput, LoadRoute,
};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
use crate::processes::input::RotorSupport;
use crate::study::analytic::{AnalyticOutcome, AnalyticProblem, GridSettings, RotorAerodynamics};
use crate::study::load::Forcing;

route_inputs! {
    /// Inputs of `analytic`.
    #[schema(example = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1}, "load": {"wind": {"v_ref_m_per_s": 20, "turbulence_class": "B"}}}))]
    AnalyticInputs {
        /// `wind` (thrust model), `white_noise` or `ar1`.
        discretisation: DiscretisationInput,
        options: AnalyticOptions
    }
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
    #[schema(exclusive_minimum = 0.0, maximum = 40.0)]
    pub std_range: Option<f64>,
    /// With `aerodynamics: rotor`: the turbulence the rotating blades sample, its
    /// blade-passing harmonics 3P … 12P in the thrust (default true); false keeps the disk
    /// average alone.
    pub rotational_sampling: Option<bool>,
    /// With `aerodynamics: rotor`: the induction lags the flow by Øye's model (OpenFAST's
    /// DBEMT_Mod 2), linearised station by station (default false: quasi-steady inflow, as
    /// OpenFAST's AeroDyn by default). Not with a rotor given by its performance table.
    pub dynamic_inflow: Option<bool>,
}

process! {
    /// Analytic Gaussian response (random vibration)
    ///
    /// Stationary response of an SDOF or of one tower mode to discrete white noise, an AR(1) force,
    /// or rotor thrust under Kaimal turbulence: mean and standard deviation of displacement,
    /// velocity and acceleration by adaptive spectral integration, Gaussian marginal and joint
    /// PDFs, Rice's up-crossing rates, and for sampled forces the exact zero-order-hold answer.
    AnalyticProcess = "analytic", AnalyticInputs => AnalyticResults(AnalyticOutcome), prepare
}

/// The blade harmonics every route keeps and the default turbine (see `input::rotor`).
pub use super::input::rotor::{nrel5mw_on_tower, BLADE_HARMONICS};

/// The Gaussian loads.
pub const GAUSSIAN_LOADS: LoadRoute = LoadRoute::new(
    &["wind", "white_noise", "ar1"],
    "not a Gaussian load: use `wind`, `white_noise` or `ar1` (tower drag: process `tower-drag`)",
    Forcing::Kaimal,
);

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

fn prepare(raw: &AnalyticInputs, _: &Value, _: &Limits) -> Preparation {
    let mut checks = Checks::new();
    let basis = raw.basis(&GAUSSIAN_LOADS, &mut checks);
    let grid = resolve_grid(&raw.options, &mut checks);
    let sections = resolve_plan(&raw.plan(), basis.structure.as_ref(), &mut checks);
    let choice = raw.rotor(RotorSupport::Yes, &mut checks);
    if raw.options.rotational_sampling.is_some()
        && !choice.rotor
        && raw.aerodynamics != Some(AerodynamicsInput::Rotor)
    {
        checks.error(
            "/inputs/options/rotational_sampling",
            "rotational sampling is the rotor's: it runs with `aerodynamics: rotor` (the default for the NREL 5-MW tower under wind)",
        );
    }
    let dynamic_inflow = raw.options.dynamic_inflow.unwrap_or(false);
    if raw.options.dynamic_inflow.is_some()
        && !choice.rotor
        && raw.aerodynamics != Some(AerodynamicsInput::Rotor)
    {
        checks.error(
            "/inputs/options/dynamic_inflow",
            "dynamic inflow is the rotor's: it runs with `aerodynamics: rotor` (the default for the NREL 5-MW tower under wind)",
        );
    }
    let harmonics = if raw.options.rotational_sampling.unwrap_or(true) {
        BLADE_HARMONICS
    } else {
        0
    };
    checks.finish()?;
    // The user rotor built only once its checks have passed.
    let turbine = choice
        .rotor
        .then(|| crate::processes::input::tower_turbine(&raw.structure));
    crate::processes::input::rotor::check_dynamic_inflow(dynamic_inflow, turbine.as_ref())?;
    let (structure, load, time_step_s) = basis.resolved()?;
    Ok(Box::new(AnalyticProblem {
        structure,
        load,
        time_step_s,
        grid,
        sections,
        aerodynamics_note: choice.default_declined,
        rotor: turbine.map(|t| RotorAerodynamics {
            blade_harmonics: harmonics,
            dynamic_inflow,
            ..t
        }),
    }))
}

impl Prepared for AnalyticProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("analytic", self.solve(observer), onshore_pointer)
    }
}
