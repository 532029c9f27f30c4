//! Process `pde`: the stationary response PDF by cell-to-cell mapping (MODEL.md §8), for an
//! SDOF or tower mode j, under white forcing with any force PDF (Gaussian, thrust, tower drag,
//! tabulated) or AR(1)-correlated forcing.

use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::analytic::oscillator_of;
use super::documents::{Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::inputs::TowerModel;
use super::inputs::{
    check_ar1, check_white_noise, resolve_drag, resolve_force_pdf, resolve_structure,
    resolve_time_step, resolve_wind, resolved, DiscretisationInput, Forcing, LoadInput,
    ResolvedStructure, StiffnessRoute, StructureInput,
};
use super::schema::json_schema;
use super::sections::{
    plan_settings, resolve_plan, ExtremesDocument, ExtremesInput, FatigueInput, PlanInputs,
    SectionDocument, SectionPlan, SectionsInput, SectionsOutcome,
};
use super::stress::pde_sections;
use super::validate::{parse, Checks};
use super::{Limits, Observer, Prepared, Process, ProcessError};
use crate::model::ar1::{fit_to_spectrum, SpectralFitConfig};
use crate::model::drag::{DragParams, ModalDrag};
use crate::model::law::Gaussian;
use crate::model::oscillator::Oscillator;
use crate::model::ModelError;
use crate::pde::engine::{
    default_cells, memory_estimate, plan, AxisSpec, EngineError, ForceLaw, GridSpec, Plan, Problem,
    SolveOptions, TransientSpec, TransientStart, WhiteLaw,
};
pub use crate::pde::engine::{CriterionChoice, Scheme, SolverChoice, WarmStart, MAX_AXIS_CELLS};
use crate::pde::grid::Axis;
use crate::pde::stats::{exceedance, moments, quantile, shape};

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

/// The state and force grids: absolute values, mean included; centres spaced evenly from
/// `min` to `max` inclusive.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GridInput {
    /// Displacement, m.
    pub x: Option<AxisInput>,
    /// Velocity, m/s.
    pub v: Option<AxisInput>,
    /// Force, N (white forcing: the force cells; AR(1): the force state).
    pub force: Option<AxisInput>,
    /// AR(1) innovations Z, N, absolute like every axis: Z ~ N((1 − φ)μ, σ_Z²), so its cells
    /// centre on (1 − φ)μ, not on zero. Example: φ 0.7, mean 30 N, noise variance 12.75 N² →
    /// Z ~ N(9, 3.571²), e.g. `{"min": -9, "max": 27, "cells": 73}`; the thesis' zero-centred
    /// −12.5 … 12.5 holds 0.85 of it and is refused, with the bounds that would hold 1 − 1e-6.
    /// Left out: (1 − φ)μ ± 5σ_Z.
    pub noise: Option<AxisInput>,
}

/// One axis; every member optional.
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AxisInput {
    pub min: Option<f64>,
    pub max: Option<f64>,
    #[schema(minimum = 3, maximum = 4001)]
    pub cells: Option<u64>,
}

/// Options of `pde`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeOptions {
    pub solver: Option<SolverChoice>,
    /// `multilevel`: the floor of each level's target on the L1 change of the marginal PDFs
    /// still to come (default 1e-7; the target is a quarter of the discretisation error, at most
    /// 1e-5). `aggregation`: that target itself (default 1e-5). `gmres` and `power`: the state's
    /// change per step, L1 (default 1e-8 moment, 1e-10 simple) or RMS (1e-14).
    pub tolerance: Option<f64>,
    pub criterion: Option<CriterionChoice>,
    /// Operator applications allowed (default 20 000, at most 1 000 000).
    pub max_iterations: Option<u64>,
    /// Krylov vectors per GMRES cycle (default 30).
    #[schema(minimum = 2, maximum = 200)]
    pub restart: Option<u64>,
    pub warm_start: Option<WarmStart>,
    /// Evolve the density in time instead of solving for the stationary one.
    pub transient: Option<TransientInput>,
}

/// `options.transient`: the density after each of `times_s` from `start`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TransientInput {
    /// Default `"rest"` (x = 0, v = 0; for AR(1) forcing F starts in its stationary law).
    pub start: Option<TransientStartInput>,
    /// Times, s, non-decreasing, rounded to whole time steps; 1 to 200 of them.
    #[schema(example = json!([0.5, 1, 2, 5, 10, 30]))]
    pub times_s: Vec<f64>,
}

/// Where a transient starts.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TransientStartInput {
    /// At rest at x = 0.
    Rest,
    /// At a point (v default 0).
    Point { x_m: f64, v_m_per_s: Option<f64> },
    /// Independent Gaussians in x and v (mean velocity default 0).
    Gaussian {
        mean_m: f64,
        std_m: f64,
        mean_m_per_s: Option<f64>,
        std_m_per_s: f64,
    },
    /// A joint density, as a results document's `joint_pdf` (row per x).
    Pdf {
        x_m: Vec<f64>,
        v_m_per_s: Vec<f64>,
        density: Vec<Vec<f64>>,
    },
    /// An earlier successful job's stationary `joint_pdf`, by job id (the service replaces it
    /// with that `pdf` when the job is submitted).
    Job(String),
}

/// Most times of a transient.
pub const MAX_TRANSIENT_TIMES: usize = 200;
/// Most time steps of a transient.
pub const MAX_TRANSIENT_STEPS: usize = 1_000_000;
/// Most cell-steps (state cells × steps) of a transient.
pub const MAX_TRANSIENT_WORK: f64 = 5e10;

/// Convergence of the stationary solve.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ConvergenceDocument {
    pub iterations: usize,
    pub converged: bool,
    pub residual: f64,
    /// [iteration, residual] pairs.
    pub residual_history: Vec<(usize, f64)>,
    pub termination: String,
    pub solver: String,
    pub criterion: String,
    pub tolerance: f64,
    pub seconds: f64,
    /// The multilevel solver's grids, coarsest first: cells, iterations, seconds, start,
    /// stopping target, predicted remaining change and the discretisation-error estimate of the
    /// marginals (L1), and σ_x on each.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[schema(value_type = Vec<Object>)]
    pub levels: Vec<crate::pde::multilevel::LevelReport>,
}

/// The force state's marginal (AR(1) forcing).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ForceMarginal {
    pub mean_n: f64,
    pub std_n: f64,
    pub force_n: Vec<f64>,
    /// 1/N.
    pub density: Vec<f64>,
}

/// Up-crossing rates from the joint PDF (Rice, MODEL.md §10).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeUpcrossing {
    pub levels_m: Vec<f64>,
    pub rate_per_s: Vec<f64>,
}

/// Shape of the displacement marginal beyond mean and σ.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeShape {
    pub skewness: f64,
    pub excess_kurtosis: f64,
}

/// Tail of the displacement marginal (each cell's probability spread evenly over the cell).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeTail {
    /// μ + 2σ, μ + 3σ, μ + 4σ.
    pub levels_m: Vec<f64>,
    pub exceedance_probability: Vec<f64>,
    pub quantile_0_001_m: f64,
    pub quantile_0_999_m: f64,
}

/// An input law on its grid axis.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct InputLawDocument {
    /// `force` (white forcing) or `noise` (AR(1) innovations).
    pub axis: String,
    pub min_n: f64,
    pub max_n: f64,
    pub cells: usize,
    /// Probability of the law within the outer cells' edges (min − h/2 … max + h/2); above
    /// 1e-6 left out the result warns, above 1e-3 the grid is refused.
    pub probability_on_grid: f64,
    pub mean_n: f64,
    pub std_n: f64,
    /// Mean and σ of the cell values.
    pub grid_mean_n: f64,
    pub grid_std_n: f64,
    pub discretisation: String,
}

/// Moments at each time of a transient.
#[derive(Debug, Clone, Default, Serialize, ToSchema)]
pub struct TransientMoments {
    pub mean_m: Vec<f64>,
    pub std_m: Vec<f64>,
    pub mean_m_per_s: Vec<f64>,
    pub std_m_per_s: Vec<f64>,
}

/// The density evolving in time.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TransientDocument {
    /// The reported times: whole steps of Δt.
    pub times_s: Vec<f64>,
    pub steps: Vec<usize>,
    /// Of the PDE's density.
    pub moments: TransientMoments,
    /// Of the same linear system, exactly (discrete-time mean and covariance recursion).
    pub exact: TransientMoments,
    pub x_m: Vec<f64>,
    pub v_m_per_s: Vec<f64>,
    /// Marginal densities at each time, 1/m and s/m.
    pub displacement_density: Vec<Vec<f64>>,
    pub velocity_density: Vec<Vec<f64>>,
    pub out_of_domain_probability: Vec<f64>,
}

/// Results document of `pde`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeResults {
    pub process: String,
    pub displacement: Displacement,
    pub velocity: Velocity,
    pub joint_pdf: JointPdf,
    pub shape: PdeShape,
    pub tail: PdeTail,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force: Option<ForceMarginal>,
    pub upcrossing: PdeUpcrossing,
    pub convergence: ConvergenceDocument,
    /// Probability on the cells of the grid's frame.
    pub out_of_domain_probability: f64,
    /// Sum of negative cell probabilities (the moment scheme's remap weights can be negative).
    pub negative_probability: f64,
    /// Exact discrete-time moments of the same linear system under the force law itself.
    pub analytic: Value,
    /// How the white force law (or, for AR(1), the innovations' law) sits on its axis.
    pub input_law: InputLawDocument,
    /// The transient, when `options.transient` was given (the other fields then describe the
    /// density at its last time).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transient: Option<TransientDocument>,
    /// Section stresses of the solved mode with level-crossing fatigue, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<SectionDocument>>,
    /// The maximum of the top displacement from the joint PDF's up-crossing rates (Poisson).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extremes: Option<ExtremesDocument>,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

pub struct PdeProcess;

impl AxisInput {
    fn spec(a: Option<&AxisInput>) -> AxisSpec {
        a.map_or_else(AxisSpec::default, |a| AxisSpec {
            min: a.min,
            max: a.max,
            cells: a.cells.map(|c| c as usize),
        })
    }
}

fn check_axis(name: &str, a: Option<&AxisInput>, checks: &mut Checks) {
    let Some(a) = a else { return };
    let p = format!("/inputs/discretisation/grid/{name}");
    if let Some(c) = a.cells {
        checks.count(&format!("{p}/cells"), c, 3, MAX_AXIS_CELLS as u64);
    }
    for (k, v) in [("min", a.min), ("max", a.max)] {
        if let Some(v) = v {
            checks.finite_value(&format!("{p}/{k}"), v);
        }
    }
    if let (Some(lo), Some(hi)) = (a.min, a.max) {
        if lo.is_finite() && hi.is_finite() && lo >= hi {
            checks.error(
                format!("{p}/max"),
                format!("must exceed min ({lo}), got {hi}"),
            );
        }
    }
}

/// The load as the PDE takes it, before the structure is analysed.
#[derive(Debug, Clone)]
enum LoadModel {
    White(WhiteLaw),
    Ar1 {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    Wind {
        wind: super::inputs::WindLoad,
        ar1: bool,
    },
    Drag(DragParams),
}

/// Maps an engine error to the problem a user sees.
pub(super) fn engine_error(e: EngineError) -> ProcessError {
    let grid = "/inputs/discretisation/grid";
    match e {
        EngineError::Cancelled => ProcessError::Cancelled,
        EngineError::LawOffGrid { axis, .. } | EngineError::BoundsCross { axis, .. } => {
            ProcessError::field(format!("{grid}/{axis}"), e.to_string())
        }
        EngineError::OutOfDomain(detail) => ProcessError::DomainTooSmall(detail),
        EngineError::Diverged { iteration } => ProcessError::Solver(ModelError::NoConvergence {
            iterations: iteration,
            residual: f64::NAN,
        }),
        EngineError::Model(m) => ProcessError::Solver(m),
    }
}

fn over_budget(state: u128, bytes: u128, budget: u64) -> ProcessError {
    ProcessError::LimitExceeded {
        pointer: "/inputs/discretisation/grid".into(),
        message: format!(
            "{state} state cells with this solver need {} MiB, over the memory budget of {} MiB; use fewer cells or solver `power`",
            bytes >> 20,
            budget >> 20
        ),
        limit: budget as f64,
        requested: bytes as f64,
    }
}

/// Checks `options.transient` and turns its times into steps of Δt.
fn check_transient(t: &TransientInput, dt: f64, checks: &mut Checks) -> Option<TransientSpec> {
    let p = "/inputs/options/transient";
    let before = checks.len();
    if t.times_s.is_empty() || t.times_s.len() > MAX_TRANSIENT_TIMES {
        checks.error(
            format!("{p}/times_s"),
            format!(
                "needs 1 to {MAX_TRANSIENT_TIMES} times, got {}",
                t.times_s.len()
            ),
        );
    } else if let Some(i) = t.times_s.iter().position(|v| !v.is_finite() || *v < 0.0) {
        checks.error(
            format!("{p}/times_s/{i}"),
            "must be a finite, non-negative time",
        );
    } else if let Some(i) = t.times_s.windows(2).position(|w| w[1] < w[0]) {
        checks.error(format!("{p}/times_s/{}", i + 1), "times must not decrease");
    } else if dt > 0.0 {
        let last = (t.times_s[t.times_s.len() - 1] / dt).round();
        if last > MAX_TRANSIENT_STEPS as f64 {
            checks.error(
                format!("{p}/times_s/{}", t.times_s.len() - 1),
                format!("{last} steps of {dt} s exceed the limit of {MAX_TRANSIENT_STEPS}"),
            );
        }
    }
    let q = format!("{p}/start");
    let start = match t.start.clone().unwrap_or(TransientStartInput::Rest) {
        TransientStartInput::Rest => TransientStart::Point {
            x_m: 0.0,
            v_m_per_s: 0.0,
        },
        TransientStartInput::Point { x_m, v_m_per_s } => {
            checks.finite_value(&format!("{q}/point/x_m"), x_m);
            let v = v_m_per_s.unwrap_or(0.0);
            checks.finite_value(&format!("{q}/point/v_m_per_s"), v);
            TransientStart::Point { x_m, v_m_per_s: v }
        }
        TransientStartInput::Gaussian {
            mean_m,
            std_m,
            mean_m_per_s,
            std_m_per_s,
        } => {
            checks.finite_value(&format!("{q}/gaussian/mean_m"), mean_m);
            checks.positive(&format!("{q}/gaussian/std_m"), std_m);
            let mv = mean_m_per_s.unwrap_or(0.0);
            checks.finite_value(&format!("{q}/gaussian/mean_m_per_s"), mv);
            checks.positive(&format!("{q}/gaussian/std_m_per_s"), std_m_per_s);
            TransientStart::Gaussian {
                mean_m,
                std_m,
                mean_m_per_s: mv,
                std_m_per_s,
            }
        }
        TransientStartInput::Pdf {
            x_m,
            v_m_per_s,
            density,
        } => {
            let r = format!("{q}/pdf");
            for (name, axis) in [("x_m", &x_m), ("v_m_per_s", &v_m_per_s)] {
                if axis.len() < 2 || axis.len() > 1001 {
                    checks.error(format!("{r}/{name}"), "needs 2 to 1001 points");
                } else if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
                    checks.error(format!("{r}/{name}/{i}"), "must be a finite number");
                } else if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
                    checks.error(format!("{r}/{name}/{}", i + 1), "must increase");
                }
            }
            if density.len() != x_m.len() {
                checks.error(format!("{r}/density"), "needs one row per x_m");
            } else if let Some(i) = density.iter().position(|row| row.len() != v_m_per_s.len()) {
                checks.error(format!("{r}/density/{i}"), "needs one value per v_m_per_s");
            } else if let Some((i, j)) = density.iter().enumerate().find_map(|(i, row)| {
                row.iter()
                    .position(|d| !d.is_finite() || *d < 0.0)
                    .map(|j| (i, j))
            }) {
                checks.error(
                    format!("{r}/density/{i}/{j}"),
                    "must be a finite, non-negative number",
                );
            } else if density.iter().flatten().all(|d| *d == 0.0) {
                checks.error(format!("{r}/density"), "is zero everywhere");
            }
            TransientStart::Pdf {
                x_m,
                v_m_per_s,
                density,
            }
        }
        TransientStartInput::Job(_) => {
            checks.error(
                format!("{q}/job"),
                "a job reference is resolved by the service when a job is submitted; `stochtower run` takes the job's `joint_pdf` as `pdf`",
            );
            return None;
        }
    };
    if checks.len() > before || !(dt > 0.0 && dt.is_finite()) {
        return None;
    }
    let steps = t
        .times_s
        .iter()
        .map(|t| (t / dt).round() as usize)
        .collect();
    Some(TransientSpec { start, steps })
}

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
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        Ok(Box::new(PdeRun::prepare(inputs, limits)?))
    }
}

impl PdeRun {
    /// Parses and validates `inputs` of `pde` (for processes that run it per case).
    pub fn prepare(inputs: &Value, limits: &Limits) -> Result<Self, ProcessError> {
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
        let p = "/inputs/load";
        let load = match &raw.load {
            LoadInput::WhiteNoise(w) => {
                check_white_noise(w, &mut checks);
                Some(LoadModel::White(WhiteLaw::Gaussian(Gaussian {
                    mean: w.mean_n,
                    std: w.std_n,
                })))
            }
            LoadInput::Ar1(a) => {
                let noise_std_n = check_ar1(a, &mut checks);
                Some(LoadModel::Ar1 {
                    mean_n: a.mean_n,
                    phi: a.phi,
                    noise_std_n,
                })
            }
            LoadInput::Wind(w) => {
                let hub = structure
                    .as_ref()
                    .map(super::inputs::hub_height_of)
                    .unwrap_or(90.55);
                let wind = resolve_wind(w, hub, &mut checks);
                let ar1 = match w.forcing {
                    None | Some(Forcing::Ar1) => true,
                    Some(Forcing::White) => false,
                    Some(Forcing::Kaimal) => {
                        checks.error(
                            format!("{p}/wind/forcing"),
                            "the PDE needs a sampled force: `white` or `ar1` (the Kaimal spectrum itself is process `analytic`)",
                        );
                        false
                    }
                };
                Some(LoadModel::Wind { wind, ar1 })
            }
            LoadInput::TowerDrag(t) => Some(LoadModel::Drag(resolve_drag(
                t,
                structure.as_ref(),
                &mut checks,
            ))),
            LoadInput::ForcePdf(t) => {
                resolve_force_pdf(t, &mut checks).map(|l| LoadModel::White(WhiteLaw::Tabulated(l)))
            }
            other => {
                checks.error(
                    format!("{p}/{}", other.kind()),
                    "the PDE takes white_noise, ar1, wind, tower_drag or force_pdf",
                );
                None
            }
        };
        let grid_in = d.grid.clone().unwrap_or_default();
        for (name, axis) in [
            ("x", grid_in.x.as_ref()),
            ("v", grid_in.v.as_ref()),
            ("force", grid_in.force.as_ref()),
            ("noise", grid_in.noise.as_ref()),
        ] {
            check_axis(name, axis, &mut checks);
        }
        let o = &raw.options;
        if let Some(t) = o.tolerance {
            checks.positive_at_most("/inputs/options/tolerance", t, 1.0);
        }
        if let Some(m) = o.max_iterations {
            checks.count("/inputs/options/max_iterations", m, 1, 1_000_000);
        }
        if let Some(r) = o.restart {
            checks.count("/inputs/options/restart", r, 2, 200);
        }
        let transient = o
            .transient
            .as_ref()
            .and_then(|t| check_transient(t, time_step_s, &mut checks));
        let scheme = d.scheme.unwrap_or_default();
        let ar1 = matches!(
            load,
            Some(LoadModel::Ar1 { .. }) | Some(LoadModel::Wind { ar1: true, .. })
        );
        if !ar1 && grid_in.noise.is_some() {
            checks.error(
                "/inputs/discretisation/grid/noise",
                "noise cells apply to AR(1) forcing only",
            );
        }
        if o.solver == Some(SolverChoice::Aggregation) && (ar1 || scheme != Scheme::Simple) {
            checks.error(
                "/inputs/options/solver",
                "aggregation is implemented for the simple scheme with white forcing",
            );
        }
        let mode = raw.structure.mode.unwrap_or(1) as usize;
        let section_plan = resolve_plan(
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
        if section_plan.is_some() && transient.is_some() {
            checks.error(
                "/inputs/options/transient",
                "sections, fatigue and extremes are of the stationary density: leave out `transient`",
            );
        }
        checks.finish()?;
        let grid = GridSpec {
            x: AxisInput::spec(grid_in.x.as_ref()),
            v: AxisInput::spec(grid_in.v.as_ref()),
            force: AxisInput::spec(grid_in.force.as_ref()),
            noise: AxisInput::spec(grid_in.noise.as_ref()),
        };
        let options = SolveOptions {
            solver: o.solver.unwrap_or_default(),
            tolerance: o.tolerance,
            criterion: o.criterion.unwrap_or_default(),
            max_iterations: o.max_iterations.map(|m| m as usize),
            restart: o.restart.map(|r| r as usize),
            warm_start: o.warm_start.unwrap_or_default(),
        };
        // Sizes first, from the cell counts alone: nothing is analysed for a grid over budget.
        let (state, bytes) = memory_estimate(ar1, scheme, &grid, &options);
        if bytes > u128::from(limits.memory_budget_bytes) {
            return Err(over_budget(state, bytes, limits.memory_budget_bytes));
        }
        if scheme == Scheme::Simple && ar1 {
            let (.., dz) = default_cells(true);
            let work = state * grid.noise.cells.unwrap_or(dz) as u128;
            if work > 2_000_000_000 {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/discretisation/grid".into(),
                    message: format!("the simple AR(1) scheme maps {work} (cell, noise) pairs per step, over the limit of 2e9"),
                    limit: 2e9,
                    requested: work as f64,
                });
            }
        }
        let structure = resolved(structure)?;
        let load = load.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?;
        // The structure and the load's law, then the engine's plan: every input law is put on
        // its axis here, so a grid that leaves out too much is refused before anything is queued.
        let (osc, phi_top, warnings, structure_settings) = oscillator_of(&structure)?;
        let at_top = !matches!(load, LoadModel::Drag(_));
        let scale = phi_top * if at_top { phi_top } else { 1.0 };
        if scale <= 0.0 {
            return Err(ProcessError::field(
                "/inputs/structure/mode",
                "the top of this mode moves against the drag load's modal force (φ_top < 0): use mode 1 or an SDOF",
            ));
        }
        // The oscillator in the output coordinate u = φ_top η, driven by the load itself.
        let oscillator = Oscillator {
            mass_kg: osc.mass_kg / scale,
            damping_kg_per_s: osc.damping_kg_per_s / scale,
            stiffness_n_per_m: osc.stiffness_n_per_m / scale,
        };
        let (force, force_settings) = resolve_load(&load, &structure, time_step_s)?;
        let problem = Problem {
            oscillator,
            time_step_s,
            force,
            scheme,
            grid,
            options,
            transient,
        };
        let plan = plan(problem).map_err(engine_error)?;
        if let Some(t) = &plan.problem().transient {
            let steps = t.steps.last().copied().unwrap_or(0) as f64;
            let work = steps * plan.grid.len() as f64;
            if work > MAX_TRANSIENT_WORK {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/options/transient/times_s".into(),
                    message: format!(
                        "{steps} steps of {} cells make {work:e} cell-steps, over the limit of {MAX_TRANSIENT_WORK:e}",
                        plan.grid.len()
                    ),
                    limit: MAX_TRANSIENT_WORK,
                    requested: work,
                });
            }
        }
        let bytes = plan.memory_bytes();
        if bytes > u128::from(limits.memory_budget_bytes) {
            return Err(over_budget(
                plan.grid.len() as u128,
                bytes,
                limits.memory_budget_bytes,
            ));
        }
        let sections = match (section_plan, &structure) {
            (Some(p), ResolvedStructure::Tower { model, mode }) => Some((p, model.clone(), *mode)),
            _ => None,
        };
        Ok(PdeRun {
            plan,
            sections,
            warnings,
            structure_settings,
            force_settings,
        })
    }
}

/// The force law of a load: AR(1) fitted to the Kaimal spectrum for wind, the drag projected
/// on the mode.
fn resolve_load(
    load: &LoadModel,
    structure: &ResolvedStructure,
    dt: f64,
) -> Result<(ForceLaw, Value), ProcessError> {
    Ok(match load {
        LoadModel::White(WhiteLaw::Gaussian(g)) => (
            ForceLaw::White(WhiteLaw::Gaussian(*g)),
            json!({"kind": "gaussian", "mean_n": g.mean, "std_n": g.std}),
        ),
        LoadModel::White(w) => {
            let (mean, std) = match w {
                WhiteLaw::Tabulated(t) => (t.mean(), t.variance().sqrt()),
                _ => (f64::NAN, f64::NAN),
            };
            (
                ForceLaw::White(w.clone()),
                json!({"kind": "tabulated", "mean_n": mean, "std_n": std}),
            )
        }
        LoadModel::Ar1 {
            mean_n,
            phi,
            noise_std_n,
        } => (
            ForceLaw::Ar1 {
                mean_n: *mean_n,
                phi: *phi,
                noise_std_n: *noise_std_n,
            },
            json!({"kind": "ar1", "mean_n": mean_n, "phi": phi, "noise_std_n": noise_std_n}),
        ),
        LoadModel::Wind { wind, ar1 } => {
            let mean = wind.thrust.mean_n(wind.v_ref_m_per_s);
            let gain = wind.thrust.gain_n_per_m_per_s(wind.v_ref_m_per_s).abs();
            if *ar1 {
                let fit = fit_to_spectrum(
                    |w| wind.kaimal.psd_per_rad_per_s(w),
                    wind.sigma_v_m_per_s.powi(2),
                    dt,
                    SpectralFitConfig::default(),
                )?;
                let noise_std_n = gain * fit.process.noise_std;
                (
                    ForceLaw::Ar1 {
                        mean_n: mean,
                        phi: fit.process.phi,
                        noise_std_n,
                    },
                    json!({"kind": "thrust_ar1", "wind": wind, "mean_n": mean, "phi": fit.process.phi, "noise_std_n": noise_std_n}),
                )
            } else {
                let std = gain * wind.sigma_v_m_per_s;
                (
                    ForceLaw::White(WhiteLaw::Gaussian(Gaussian { mean, std })),
                    json!({"kind": "thrust_white", "wind": wind, "mean_n": mean, "std_n": std}),
                )
            }
        }
        LoadModel::Drag(params) => {
            let ResolvedStructure::Tower { model, mode } = structure else {
                return Err(ProcessError::field(
                    "/inputs/structure/sdof",
                    "drag along the tower needs a tower",
                ));
            };
            let an = model.analyse()?;
            let shape = an.mode(*mode)?.shape.clone();
            let drag = ModalDrag::project(&an.lumped, &shape, params);
            (
                ForceLaw::White(WhiteLaw::Drag(drag)),
                json!({"kind": "tower_drag", "drag": params, "a": drag.a, "b": drag.b, "c": drag.c, "r_c_n": drag.critical_force_n(), "mean_n": drag.mean_n(), "std_n": drag.std_n()}),
            )
        }
    })
}

pub struct PdeRun {
    plan: Plan,
    sections: Option<(SectionPlan, TowerModel, usize)>,
    warnings: Vec<String>,
    structure_settings: Value,
    force_settings: Value,
}

fn density_document(axis: &Axis, probabilities: &[f64]) -> Vec<f64> {
    let h = axis.spacing();
    probabilities.iter().map(|p| p.max(0.0) / h).collect()
}

impl Prepared for PdeRun {
    fn is_quick(&self) -> bool {
        false
    }

    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        let (results, _) = self.solve(progress)?;
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}

impl PdeRun {
    /// Bytes the solve will hold.
    pub fn memory_bytes(&self) -> u128 {
        self.plan.memory_bytes()
    }

    /// The results document and, when sections were asked for, their typed outcome.
    pub fn solve(
        &self,
        progress: &dyn Observer,
    ) -> Result<(PdeResults, Option<SectionsOutcome>), ProcessError> {
        let t0 = Instant::now();
        let plan = &self.plan;
        let mut warnings = self.warnings.clone();
        warnings.extend(plan.warnings.iter().cloned());
        let tolerance = plan.config.tolerance;
        let mut transient_doc = None;
        let solution = if plan.problem().transient.is_some() {
            let (snapshots, last_p) = plan.evolve(progress).map_err(engine_error)?;
            let grid = plan.grid;
            let (xs, vs) = (grid.x.centres(), grid.v.centres());
            let dt = plan.problem().time_step_s;
            let mut doc = TransientDocument {
                times_s: snapshots.iter().map(|s| s.step as f64 * dt).collect(),
                steps: snapshots.iter().map(|s| s.step).collect(),
                moments: TransientMoments::default(),
                exact: TransientMoments::default(),
                x_m: xs.clone(),
                v_m_per_s: vs.clone(),
                displacement_density: Vec::new(),
                velocity_density: Vec::new(),
                out_of_domain_probability: Vec::new(),
            };
            for snap in &snapshots {
                let (mx, sx) = moments(&xs, &snap.px);
                let (mv, sv) = moments(&vs, &snap.pv);
                doc.moments.mean_m.push(mx);
                doc.moments.std_m.push(sx);
                doc.moments.mean_m_per_s.push(mv);
                doc.moments.std_m_per_s.push(sv);
                doc.exact.mean_m.push(snap.exact_mean[0]);
                doc.exact.std_m.push(snap.exact_cov[(0, 0)].max(0.0).sqrt());
                doc.exact.mean_m_per_s.push(snap.exact_mean[1]);
                doc.exact
                    .std_m_per_s
                    .push(snap.exact_cov[(1, 1)].max(0.0).sqrt());
                doc.displacement_density
                    .push(density_document(&grid.x, &snap.px));
                doc.velocity_density
                    .push(density_document(&grid.v, &snap.pv));
                let frame = snap.frame_fraction;
                doc.out_of_domain_probability.push(frame / (1.0 + frame));
            }
            // The last time is checked with the stationary results below; an earlier crowded
            // frame is named here.
            if let Some(snap) = snapshots[..snapshots.len() - 1]
                .iter()
                .find(|s| s.edge_mass.iter().any(|m| *m > 1e-6))
            {
                warnings.push(format!(
                    "at t = {} s the grid's edge cells hold {:.2e} of the probability (above 1e-6): what crosses an edge is held there, which biases σ and the tails at that time; widen the grid",
                    (snap.step as f64 * dt * 1e9).round() / 1e9,
                    snap.frame_fraction / (1.0 + snap.frame_fraction)
                ));
            }
            let last = snapshots.last().expect("at least one time");
            transient_doc = Some(doc);
            crate::pde::engine::Solution {
                p: last_p,
                convergence: crate::pde::solver::Convergence::settled(
                    last.step,
                    0.0,
                    true,
                    Vec::new(),
                ),
                solver: "transient (time stepping)".into(),
                levels: Vec::new(),
            }
        } else {
            plan.solve(progress).map_err(engine_error)?
        };
        let convergence = &solution.convergence;
        if !convergence.converged {
            warnings.push(format!(
                "not converged after {} iterations: residual {:.3e} above the tolerance {:.1e}",
                convergence.iterations, convergence.residual, tolerance
            ));
        }
        progress.report(0.97, "assembling results");
        let grid = plan.grid;
        let p = &solution.p;
        let (px, pv, pf) = grid.marginals(p);
        let xs = grid.x.centres();
        let vs = grid.v.centres();
        let (mx, sx) = moments(&xs, &px);
        let (mv, sv) = moments(&vs, &pv);
        let (skewness, excess_kurtosis) = shape(&xs, &px);
        let levels: Vec<f64> = [2.0, 3.0, 4.0].iter().map(|k| mx + k * sx).collect();
        let tail = PdeTail {
            exceedance_probability: levels
                .iter()
                .map(|l| exceedance(&grid.x, &px, *l))
                .collect(),
            levels_m: levels,
            quantile_0_001_m: quantile(&grid.x, &px, 1e-3),
            quantile_0_999_m: quantile(&grid.x, &px, 1.0 - 1e-3),
        };
        let joint = grid.joint(p);
        let cell_area = grid.x.spacing() * grid.v.spacing();
        let density: Vec<Vec<f64>> = joint
            .chunks(grid.v.cells)
            .map(|row| row.iter().map(|q| q.max(0.0) / cell_area).collect())
            .collect();
        let rates: Vec<f64> = joint
            .chunks(grid.v.cells)
            .map(|row| {
                row.iter()
                    .zip(&vs)
                    .filter(|(_, v)| **v > 0.0)
                    .map(|(q, v)| q.max(0.0) * v)
                    .sum::<f64>()
                    / grid.x.spacing()
            })
            .collect();
        let frame_fraction = grid.frame_fraction(p);
        // The state grid's frame, like an input law's axis: a warning above 1e-6 (the solve
        // fails above 1e-3 of the interior).
        let edges = grid.edge_mass(p);
        let crowded: Vec<&str> = ["x", "v", "force"]
            .iter()
            .zip(edges)
            .filter(|(_, m)| *m > 1e-6)
            .map(|(name, _)| *name)
            .collect();
        if !crowded.is_empty() {
            warnings.push(format!(
                "the grid's edge cells hold {:.2e} of the probability (above 1e-6), on the {} {}: what crosses an edge is held there, which biases σ and the tails; widen {}",
                frame_fraction / (1.0 + frame_fraction),
                crowded.join(", "),
                if crowded.len() > 1 { "axes" } else { "axis" },
                if crowded.len() > 1 { "those axes" } else { "that axis" }
            ));
        }
        let negative: f64 = p.iter().filter(|q| **q < 0.0).sum();
        let force_doc = match (grid.f, pf) {
            (Some(f), Some(pf)) => {
                let fs = f.centres();
                let (mf, sf) = moments(&fs, &pf);
                Some(ForceMarginal {
                    mean_n: mf,
                    std_n: sf,
                    density: density_document(&f, &pf),
                    force_n: fs,
                })
            }
            _ => None,
        };
        let law = &plan.law_on_grid;
        let input_law = InputLawDocument {
            axis: if grid.f.is_some() { "noise" } else { "force" }.into(),
            min_n: law.axis.min,
            max_n: law.axis.max,
            cells: law.axis.cells,
            probability_on_grid: law.probability_on_grid,
            mean_n: law.mean,
            std_n: law.std,
            grid_mean_n: law.grid_mean,
            grid_std_n: law.grid_std,
            discretisation: law.discretisation.into(),
        };
        let outcome = match &self.sections {
            Some((section_plan, model, mode)) => {
                let analysis = model.analyse()?;
                let density_x = density_document(&grid.x, &px);
                let o = pde_sections(
                    model,
                    &analysis,
                    section_plan,
                    *mode,
                    &xs,
                    &density_x,
                    &rates,
                    mx,
                    sx,
                )?;
                Some(o)
            }
            None => None,
        };
        let problem = plan.problem();
        let eq = problem.oscillator;
        let (mean, cov) = (&plan.exact_mean, &plan.exact_cov);
        let results = PdeResults {
            process: "pde".into(),
            displacement: Displacement {
                mean_m: mx,
                std_m: sx,
                pdf: DisplacementPdf {
                    density: density_document(&grid.x, &px),
                    x_m: xs.clone(),
                },
            },
            velocity: Velocity {
                mean_m_per_s: mv,
                std_m_per_s: sv,
                pdf: VelocityPdf {
                    density: density_document(&grid.v, &pv),
                    v_m_per_s: vs.clone(),
                },
            },
            joint_pdf: JointPdf {
                x_m: xs.clone(),
                v_m_per_s: vs,
                density,
            },
            shape: PdeShape {
                skewness,
                excess_kurtosis,
            },
            tail,
            force: force_doc,
            upcrossing: PdeUpcrossing {
                levels_m: xs,
                rate_per_s: rates,
            },
            convergence: ConvergenceDocument {
                iterations: convergence.iterations,
                converged: convergence.converged,
                residual: convergence.residual,
                residual_history: convergence.residual_history.clone(),
                termination: if transient_doc.is_some() {
                    "times_reached".into()
                } else {
                    format!("{:?}", convergence.termination).to_lowercase()
                },
                solver: solution.solver.clone(),
                criterion: if solution.levels.is_empty() {
                    format!("{:?}", plan.config.criterion).to_lowercase()
                } else {
                    "marginals".into()
                },
                tolerance: solution.levels.last().map_or(tolerance, |l| l.target),
                seconds: t0.elapsed().as_secs_f64(),
                levels: solution.levels.clone(),
            },
            out_of_domain_probability: frame_fraction / (1.0 + frame_fraction),
            negative_probability: negative,
            analytic: json!({
                "method": "exact discrete-time (zero-order-hold) mean and σ of the same linear system under the force law itself (discrete Lyapunov equation); the PDF is Gaussian only for Gaussian forcing",
                "mean_m": mean[0],
                "std_m": cov[(0, 0)].sqrt(),
                "std_m_per_s": cov[(1, 1)].sqrt(),
            }),
            input_law,
            transient: transient_doc,
            extremes: outcome.as_ref().map(|o| o.top.extremes.clone()),
            sections: outcome
                .as_ref()
                .map(|o| o.sections.iter().map(|s| s.document.clone()).collect()),
            warnings,
            settings: json!({
                "sections": self.sections.as_ref().map(|s| plan_settings(&s.0)),
                "structure": self.structure_settings,
                "scheme": problem.scheme,
                "time_step_s": problem.time_step_s,
                "force": self.force_settings,
                "grid": {
                    "x": grid.x, "v": grid.v, "force": grid.f.unwrap_or(law.axis),
                    "noise": grid.f.map(|_| law.axis),
                    "state_cells": grid.len(),
                },
                "oscillator_in_output_coordinate": { "mass_kg": eq.mass_kg, "damping_kg_per_s": eq.damping_kg_per_s, "stiffness_n_per_m": eq.stiffness_n_per_m },
                "solver": plan.solver_settings(),
                "warm_start": problem.options.warm_start,
            }),
        };
        progress.report(1.0, "done");
        Ok((results, outcome))
    }
}
