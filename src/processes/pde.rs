//! Process `pde`: the stationary response PDF by cell-to-cell mapping (MODEL.md §8), for an
//! SDOF or tower mode j, under white forcing with any force PDF (Gaussian, thrust, tower drag,
//! tabulated) or AR(1)-correlated forcing.

use std::time::Instant;

use nalgebra::{DMatrix, Matrix2, Vector2};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::analytic::oscillator_of;
use super::documents::{Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::inputs::{
    check_ar1, check_white_noise, resolve_drag, resolve_structure, resolve_time_step, resolve_wind,
    resolved, DiscretisationInput, Forcing, LoadInput, ResolvedStructure, StiffnessRoute,
    StructureInput,
};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use super::{Limits, Prepared, Process, ProcessError, Progress};
use crate::model::analytic::{zoh_stationary_covariance, SampledForce};
use crate::model::ar1::{fit_to_spectrum, SpectralFitConfig};
use crate::model::drag::{DragParams, ModalDrag};
use crate::model::oscillator::Oscillator;
use crate::model::ModelError;
use crate::pde::grid::{Axis, Distribution};
use crate::pde::moment::{MomentAr1, MomentWhite};
use crate::pde::simple::{Dynamics, SimpleAr1, SimpleWhite};
use crate::pde::solver::{
    solve, solve_aggregated, Convergence, Criterion, Method, Observer, SolveError, SolverConfig,
};
use crate::pde::stats::{moments, StateGrid};
use crate::pde::Transition;

/// Largest number of cells along one axis.
pub const MAX_AXIS_CELLS: u64 = 4001;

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
    /// AR(1) innovations Z, N.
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

/// The mapping scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Exact zero-order-hold map with a quadratic moment-preserving remap.
    #[default]
    Moment,
    /// The thesis' simple cell mapping (modified/implicit Euler, nearest centre).
    Simple,
}

/// The stationary solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SolverChoice {
    /// Aggregation for the simple white scheme, GMRES otherwise.
    #[default]
    Auto,
    /// Power iteration p ← P p (the thesis).
    Power,
    /// Restarted GMRES on (I − P + u1ᵀ) p = u.
    Gmres,
    /// Iterative aggregation–disaggregation (simple scheme, white forcing).
    Aggregation,
}

/// The initial density.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum WarmStart {
    /// The Gaussian with the exact discrete-time mean and covariance (default).
    #[default]
    Gaussian,
    /// All probability in the cell of the mean (the thesis).
    Delta,
}

/// Convergence criterion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum CriterionInput {
    /// Σ|P p − p| (default).
    #[default]
    L1,
    /// √mean (P p − p)², the thesis' RMS change.
    Rms,
}

/// Options of `pde`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeOptions {
    pub solver: Option<SolverChoice>,
    /// Default L1 1e-8 (moment) or 1e-10 (simple); RMS 1e-14.
    pub tolerance: Option<f64>,
    pub criterion: Option<CriterionInput>,
    /// Operator applications allowed (default 20 000, at most 1 000 000).
    pub max_iterations: Option<u64>,
    /// Krylov vectors per GMRES cycle (default 30).
    #[schema(minimum = 2, maximum = 200)]
    pub restart: Option<u64>,
    pub warm_start: Option<WarmStart>,
}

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

/// Results document of `pde`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeResults {
    pub process: String,
    pub displacement: Displacement,
    pub velocity: Velocity,
    pub joint_pdf: JointPdf,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force: Option<ForceMarginal>,
    pub upcrossing: PdeUpcrossing,
    pub convergence: ConvergenceDocument,
    /// Probability on the cells of the grid's frame.
    pub out_of_domain_probability: f64,
    /// Sum of negative cell probabilities (the moment scheme's remap weights can be negative).
    pub negative_probability: f64,
    /// Exact discrete-time moments of the same linear system (Gaussian reference).
    pub analytic: Value,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

/// The force, resolved except for the oscillator.
#[derive(Debug, Clone)]
enum ForceModel {
    Gaussian {
        mean_n: f64,
        std_n: f64,
    },
    Drag(DragParams),
    Tabulated {
        force_n: Vec<f64>,
        density: Vec<f64>,
    },
    Ar1Given {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    Wind {
        wind: super::inputs::WindLoad,
        ar1: bool,
    },
}

impl ForceModel {
    /// Whether the load acts at the tower top (participation φ_top) rather than being modal.
    fn at_top(&self) -> bool {
        !matches!(self, Self::Drag(_))
    }
}

struct PdeRun {
    structure: ResolvedStructure,
    force: ForceModel,
    scheme: Scheme,
    time_step_s: f64,
    grid: GridInput,
    options: PdeOptions,
    state_cells: usize,
}

pub struct PdeProcess;

fn axis_cells(a: Option<&AxisInput>, default: u64) -> u64 {
    a.and_then(|a| a.cells).unwrap_or(default)
}

fn check_axis(name: &str, a: Option<&AxisInput>, checks: &mut Checks) {
    let Some(a) = a else { return };
    let p = format!("/inputs/discretisation/grid/{name}");
    if let Some(c) = a.cells {
        checks.count(&format!("{p}/cells"), c, 3, MAX_AXIS_CELLS);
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

/// Default cell counts: (x, v, force or F, noise).
fn default_cells(ar1: bool) -> (u64, u64, u64, u64) {
    if ar1 {
        (61, 61, 41, 31)
    } else {
        (101, 101, 101, 0)
    }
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
        let force = match &raw.load {
            LoadInput::WhiteNoise(w) => {
                check_white_noise(w, &mut checks);
                Some(ForceModel::Gaussian {
                    mean_n: w.mean_n,
                    std_n: w.std_n,
                })
            }
            LoadInput::Ar1(a) => {
                let noise_std_n = check_ar1(a, &mut checks);
                Some(ForceModel::Ar1Given {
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
                Some(ForceModel::Wind { wind, ar1 })
            }
            LoadInput::TowerDrag(t) => Some(ForceModel::Drag(resolve_drag(
                t,
                structure.as_ref(),
                &mut checks,
            ))),
            LoadInput::ForcePdf(t) => {
                let q = format!("{p}/force_pdf");
                if t.force_n.len() != t.density.len() || t.force_n.len() < 2 {
                    checks.error(
                        format!("{q}/density"),
                        "needs as many values as force_n, at least 2",
                    );
                } else if t.force_n.len() > 100_000 {
                    checks.error(format!("{q}/force_n"), "exceeds the limit of 100000 points");
                } else {
                    if let Some(i) = t.force_n.iter().position(|v| !v.is_finite()) {
                        checks.error(format!("{q}/force_n/{i}"), "must be a finite number");
                    } else if let Some(i) = t.force_n.windows(2).position(|w| w[1] <= w[0]) {
                        checks.error(format!("{q}/force_n/{}", i + 1), "forces must increase");
                    }
                    if let Some(i) = t.density.iter().position(|v| !v.is_finite() || *v < 0.0) {
                        checks.error(
                            format!("{q}/density/{i}"),
                            "must be a finite, non-negative number",
                        );
                    } else if t.density.iter().all(|v| *v == 0.0) {
                        checks.error(format!("{q}/density"), "is zero everywhere");
                    }
                }
                Some(ForceModel::Tabulated {
                    force_n: t.force_n.clone(),
                    density: t.density.clone(),
                })
            }
            other => {
                checks.error(
                    format!("{p}/{}", other.kind()),
                    "the PDE takes white_noise, ar1, wind, tower_drag or force_pdf",
                );
                None
            }
        };
        let grid = d.grid.clone().unwrap_or_default();
        for (name, axis) in [
            ("x", grid.x.as_ref()),
            ("v", grid.v.as_ref()),
            ("force", grid.force.as_ref()),
            ("noise", grid.noise.as_ref()),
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
        let scheme = d.scheme.unwrap_or_default();
        let ar1 = matches!(
            force,
            Some(ForceModel::Ar1Given { .. }) | Some(ForceModel::Wind { ar1: true, .. })
        );
        if !ar1 && grid.noise.is_some() {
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
        checks.finish()?;
        let (dx, dv, df, dz) = default_cells(ar1);
        let (nx, nv, nf) = (
            axis_cells(grid.x.as_ref(), dx),
            axis_cells(grid.v.as_ref(), dv),
            axis_cells(grid.force.as_ref(), df),
        );
        let nz = axis_cells(grid.noise.as_ref(), dz);
        let state = (nx * nv * if ar1 { nf } else { 1 }) as u128;
        let restart = o.restart.unwrap_or(30) as u128;
        let solver = o.solver.unwrap_or_default();
        let vectors: u128 = match solver {
            SolverChoice::Power => 4,
            SolverChoice::Aggregation => 6,
            SolverChoice::Gmres => 6 + restart,
            SolverChoice::Auto if scheme == Scheme::Simple && !ar1 => 6,
            SolverChoice::Auto => 6 + restart,
        };
        let plane = (nx * nv) as u128;
        let threads = rayon::current_num_threads() as u128;
        let bytes = 8 * state * vectors
            + 24 * plane
            + 16 * plane * threads
            + 8 * (nf as u128 + nz as u128) * nf as u128;
        if bytes > u128::from(limits.memory_budget_bytes) {
            return Err(ProcessError::LimitExceeded {
                pointer: "/inputs/discretisation/grid".into(),
                message: format!(
                    "{state} state cells with this solver need {} MiB, over the memory budget of {} MiB; use fewer cells or solver `power`",
                    bytes >> 20,
                    limits.memory_budget_bytes >> 20
                ),
                limit: limits.memory_budget_bytes as f64,
                requested: bytes as f64,
            });
        }
        if scheme == Scheme::Simple && ar1 {
            let work = state * nz as u128;
            if work > 2_000_000_000 {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/discretisation/grid".into(),
                    message: format!("the simple AR(1) scheme maps {work} (cell, noise) pairs per step, over the limit of 2e9"),
                    limit: 2e9,
                    requested: work as f64,
                });
            }
        }
        Ok(Box::new(PdeRun {
            structure: resolved(structure)?,
            force: force.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
            scheme,
            time_step_s,
            grid,
            options: raw.options,
            state_cells: state as usize,
        }))
    }
}

/// The transition operator, typed where a solver needs more than [`Transition`].
enum Operator {
    SimpleWhite(SimpleWhite),
    Any(Box<dyn Transition>),
}

/// Adapts job progress to the solver's observer.
struct ProgressObserver<'a> {
    progress: &'a dyn Progress,
    tolerance: f64,
    first: std::cell::Cell<f64>,
}

impl Observer for ProgressObserver<'_> {
    fn iteration(&self, iteration: usize, residual: f64) {
        if self.first.get().is_nan() && residual.is_finite() && residual > 0.0 {
            self.first.set(residual);
        }
        let r0 = self.first.get();
        let fraction = if residual > 0.0 && r0 > self.tolerance {
            ((r0 / residual).ln() / (r0 / self.tolerance).ln()).clamp(0.0, 0.99)
        } else {
            0.0
        };
        self.progress.report(
            0.1 + 0.85 * fraction,
            &format!("iteration {iteration}, residual {residual:.2e}"),
        );
    }
    fn cancelled(&self) -> bool {
        self.progress.is_cancelled()
    }
}

/// Exact stationary mean and covariance of the sampled system (ZOH), state (x, v) or (x, v, F).
fn stationary_moments(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    k: f64,
    mean_force: f64,
    var_force: f64,
    ar1: Option<(f64, f64)>,
) -> Result<(Vec<f64>, DMatrix<f64>), ModelError> {
    let (mean, force) = match ar1 {
        None => (
            vec![mean_force / k, 0.0],
            SampledForce::White {
                variance: var_force,
            },
        ),
        Some((phi, noise_variance)) => (
            vec![mean_force / k, 0.0, mean_force],
            SampledForce::Ar1 {
                phi,
                noise_variance,
            },
        ),
    };
    Ok((mean, zoh_stationary_covariance(a, b, force)?))
}

fn axis_or(input: Option<&AxisInput>, mean: f64, half_width: f64, cells: u64) -> Axis {
    let a = input.copied().unwrap_or_default();
    Axis::new(
        a.min.unwrap_or(mean - half_width),
        a.max.unwrap_or(mean + half_width),
        a.cells.unwrap_or(cells) as usize,
    )
}

/// Refuses an axis whose bounds cross once the missing one took its default.
fn check_bounds(name: &str, axis: &Axis) -> Result<(), ProcessError> {
    if axis.min < axis.max && axis.min.is_finite() && axis.max.is_finite() {
        Ok(())
    } else {
        Err(ProcessError::field(
            format!("/inputs/discretisation/grid/{name}"),
            format!(
                "min {} is not below max {} (a bound left out is the mean ± 5σ): give both",
                axis.min, axis.max
            ),
        ))
    }
}

fn density_document(axis: &Axis, probabilities: &[f64]) -> Vec<f64> {
    let h = axis.spacing();
    probabilities.iter().map(|p| p.max(0.0) / h).collect()
}

impl Prepared for PdeRun {
    fn is_quick(&self) -> bool {
        false
    }

    fn run(&self, progress: &dyn Progress) -> Result<Value, ProcessError> {
        let t0 = Instant::now();
        progress.report(0.0, "modal model");
        let (osc, phi_top, mut warnings, structure_settings) = oscillator_of(&self.structure)?;
        let scale = phi_top * if self.force.at_top() { phi_top } else { 1.0 };
        if scale <= 0.0 {
            return Err(ProcessError::field(
                "/inputs/structure/mode",
                "the top of this mode moves against the drag load's modal force (φ_top < 0): use mode 1 or an SDOF",
            ));
        }
        // The oscillator in the output coordinate u = φ_top η, driven by the load itself.
        let eq = Oscillator {
            mass_kg: osc.mass_kg / scale,
            damping_kg_per_s: osc.damping_kg_per_s / scale,
            stiffness_n_per_m: osc.stiffness_n_per_m / scale,
        };
        let dt = self.time_step_s;
        let (a, b) = eq.zoh_map(dt);
        progress.report(0.02, "force model");
        let (dx_cells, dv_cells, df_cells, _) = default_cells(false);
        let (ax_cells, av_cells, af_cells, az_cells) = default_cells(true);
        let g = &self.grid;
        // White force distribution or AR(1) parameters.
        let mut ar1: Option<(f64, f64, f64)> = None; // (mean, phi, noise std)
        let mut white: Option<Distribution> = None;
        let mut force_settings = json!({});
        match &self.force {
            ForceModel::Gaussian { mean_n, std_n } => {
                let axis = axis_or(g.force.as_ref(), *mean_n, 5.0 * std_n, df_cells);
                white = Distribution::from_density(axis, |f| {
                    (-0.5 * ((f - mean_n) / std_n).powi(2)).exp()
                });
                force_settings = json!({"kind": "gaussian", "mean_n": mean_n, "std_n": std_n});
            }
            ForceModel::Drag(params) => {
                let analysis = match &self.structure {
                    ResolvedStructure::Tower { model, mode } => {
                        let an = model.analyse()?;
                        let shape = an.mode(*mode)?.shape.clone();
                        (an.lumped, shape)
                    }
                    ResolvedStructure::Sdof(_) => {
                        return Err(ProcessError::field(
                            "/inputs/structure/sdof",
                            "drag along the tower needs a tower",
                        ))
                    }
                };
                let drag = ModalDrag::project(&analysis.0, &analysis.1, params);
                let (lo, hi) = drag.support(6.0);
                let a_in = g.force.unwrap_or_default();
                let axis = Axis::new(
                    a_in.min.unwrap_or(lo),
                    a_in.max.unwrap_or(hi),
                    a_in.cells.unwrap_or(201) as usize,
                );
                // Exact cell probabilities from the CDF; the tails fold into the end cells.
                let h = axis.spacing();
                let mut probabilities: Vec<f64> = (0..axis.cells)
                    .map(|i| {
                        let c = axis.centre(i);
                        let upper = if i + 1 == axis.cells {
                            1.0
                        } else {
                            drag.cdf(c + 0.5 * h)
                        };
                        let lower = if i == 0 { 0.0 } else { drag.cdf(c - 0.5 * h) };
                        (upper - lower).max(0.0)
                    })
                    .collect();
                let total: f64 = probabilities.iter().sum();
                probabilities.iter_mut().for_each(|p| *p /= total);
                white = Some(Distribution {
                    axis,
                    probabilities,
                });
                force_settings = json!({"kind": "tower_drag", "drag": params, "a": drag.a, "b": drag.b, "c": drag.c, "r_c_n": drag.critical_force_n(), "mean_n": drag.mean_n(), "std_n": drag.std_n()});
            }
            ForceModel::Tabulated { force_n, density } => {
                let a_in = g.force.unwrap_or_default();
                let axis = Axis::new(
                    a_in.min.unwrap_or(force_n[0]),
                    a_in.max.unwrap_or(force_n[force_n.len() - 1]),
                    a_in.cells.unwrap_or(df_cells) as usize,
                );
                white = Distribution::from_density(axis, |f| {
                    let k = force_n.partition_point(|x| *x <= f);
                    if k == 0 || k >= force_n.len() {
                        if k == force_n.len() && f == force_n[k - 1] {
                            density[k - 1]
                        } else {
                            0.0
                        }
                    } else {
                        let t = (f - force_n[k - 1]) / (force_n[k] - force_n[k - 1]);
                        density[k - 1] * (1.0 - t) + density[k] * t
                    }
                });
                force_settings = json!({"kind": "tabulated", "points": force_n.len()});
            }
            ForceModel::Ar1Given {
                mean_n,
                phi,
                noise_std_n,
            } => {
                ar1 = Some((*mean_n, *phi, *noise_std_n));
                force_settings = json!({"kind": "ar1", "mean_n": mean_n, "phi": phi, "noise_std_n": noise_std_n});
            }
            ForceModel::Wind { wind, ar1: use_ar1 } => {
                let mean = wind.thrust.mean_n(wind.v_ref_m_per_s);
                let gain = wind.thrust.gain_n_per_m_per_s(wind.v_ref_m_per_s).abs();
                if *use_ar1 {
                    progress.report(0.03, "fitting AR(1) to the Kaimal spectrum");
                    let fit = fit_to_spectrum(
                        |w| wind.kaimal.psd_per_rad_per_s(w),
                        wind.sigma_v_m_per_s.powi(2),
                        dt,
                        SpectralFitConfig::default(),
                    )?;
                    ar1 = Some((mean, fit.process.phi, gain * fit.process.noise_std));
                    force_settings = json!({"kind": "thrust_ar1", "wind": wind, "mean_n": mean, "phi": fit.process.phi, "noise_std_n": gain * fit.process.noise_std});
                } else {
                    let std = gain * wind.sigma_v_m_per_s;
                    let axis = axis_or(g.force.as_ref(), mean, 5.0 * std, df_cells);
                    white = Distribution::from_density(axis, |f| {
                        (-0.5 * ((f - mean) / std).powi(2)).exp()
                    });
                    force_settings =
                        json!({"kind": "thrust_white", "wind": wind, "mean_n": mean, "std_n": std});
                }
            }
        }
        let k = eq.stiffness_n_per_m;
        let mut white_axis = None;
        let (op, grid, mean, cov, noise_axis): (
            Operator,
            StateGrid,
            Vec<f64>,
            DMatrix<f64>,
            Option<Axis>,
        ) = if let Some((mean_f, phi, noise_std)) = ar1 {
            let var_f = noise_std.powi(2) / (1.0 - phi * phi);
            let (mean, cov) =
                stationary_moments(&a, &b, k, mean_f, 0.0, Some((phi, noise_std.powi(2))))?;
            let x = axis_or(g.x.as_ref(), mean[0], 5.0 * cov[(0, 0)].sqrt(), ax_cells);
            let v = axis_or(g.v.as_ref(), 0.0, 5.0 * cov[(1, 1)].sqrt(), av_cells);
            let f = axis_or(g.force.as_ref(), mean_f, 5.0 * var_f.sqrt(), af_cells);
            let noise_mean = (1.0 - phi) * mean_f;
            let z_axis = axis_or(g.noise.as_ref(), noise_mean, 4.5 * noise_std, az_cells);
            for (name, axis) in [("x", &x), ("v", &v), ("force", &f), ("noise", &z_axis)] {
                check_bounds(name, axis)?;
            }
            let noise = Distribution::from_density(z_axis, |z| {
                (-0.5 * ((z - noise_mean) / noise_std).powi(2)).exp()
            })
            .ok_or_else(|| {
                ProcessError::DomainTooSmall("the noise grid holds no probability".into())
            })?;
            progress.report(0.05, "building the transition operator");
            let op = match self.scheme {
                Scheme::Moment => {
                    Operator::Any(Box::new(MomentAr1::new(a, b, x, v, f, phi, &noise)))
                }
                Scheme::Simple => Operator::Any(Box::new(SimpleAr1::new(
                    Dynamics {
                        mass_kg: eq.mass_kg,
                        damping_kg_per_s: eq.damping_kg_per_s,
                        stiffness_n_per_m: k,
                        time_step_s: dt,
                    },
                    x,
                    v,
                    f,
                    phi,
                    &noise,
                ))),
            };
            (op, StateGrid { x, v, f: Some(f) }, mean, cov, Some(z_axis))
        } else {
            let force = white.ok_or_else(|| {
                ProcessError::DomainTooSmall("the force grid holds no probability".into())
            })?;
            white_axis = Some(force.axis);
            let (mean, cov) = stationary_moments(&a, &b, k, force.mean(), force.variance(), None)?;
            let x = axis_or(g.x.as_ref(), mean[0], 5.0 * cov[(0, 0)].sqrt(), dx_cells);
            let v = axis_or(g.v.as_ref(), 0.0, 5.0 * cov[(1, 1)].sqrt(), dv_cells);
            for (name, axis) in [("x", &x), ("v", &v), ("force", &force.axis)] {
                check_bounds(name, axis)?;
            }
            progress.report(0.05, "building the transition operator");
            let op = match self.scheme {
                Scheme::Moment => Operator::Any(Box::new(MomentWhite::new(a, b, x, v, &force))),
                Scheme::Simple => Operator::SimpleWhite(SimpleWhite::new(
                    Dynamics {
                        mass_kg: eq.mass_kg,
                        damping_kg_per_s: eq.damping_kg_per_s,
                        stiffness_n_per_m: k,
                        time_step_s: dt,
                    },
                    x,
                    v,
                    &force,
                )),
            };
            (op, StateGrid { x, v, f: None }, mean, cov, None)
        };
        debug_assert_eq!(grid.len(), self.state_cells);
        // Warm start.
        let warm = self.options.warm_start.unwrap_or_default();
        let dims = mean.len();
        let start: Vec<f64> = match warm {
            WarmStart::Gaussian => {
                let inv = cov.clone().try_inverse().ok_or(ModelError::Singular {
                    what: "stationary covariance",
                })?;
                let mut p = Vec::with_capacity(grid.len());
                for fi in 0..grid.slices() {
                    for i in 0..grid.x.cells {
                        for j in 0..grid.v.cells {
                            let mut d =
                                vec![grid.x.centre(i) - mean[0], grid.v.centre(j) - mean[1]];
                            if let Some(f) = grid.f {
                                d.push(f.centre(fi) - mean[2]);
                            }
                            let mut q = 0.0;
                            for r in 0..dims {
                                for c in 0..dims {
                                    q += d[r] * inv[(r, c)] * d[c];
                                }
                            }
                            p.push((-0.5 * q).exp());
                        }
                    }
                }
                p
            }
            WarmStart::Delta => {
                let mut p = vec![0.0; grid.len()];
                let fi = grid.f.map_or(0, |f| f.nearest(mean[2]));
                p[fi * grid.plane()
                    + grid.x.nearest(mean[0]) * grid.v.cells
                    + grid.v.nearest(0.0)] = 1.0;
                p
            }
        };
        let criterion = match self.options.criterion.unwrap_or_default() {
            CriterionInput::L1 => Criterion::L1,
            CriterionInput::Rms => Criterion::Rms,
        };
        // The moment scheme's warm start already has the exact mean and covariance: its residual
        // is in the shape only, and σ is settled to 1e-6 long before 1e-8. The simple scheme
        // keeps the baseline's 1e-10.
        let tolerance = self
            .options
            .tolerance
            .unwrap_or(match (criterion, self.scheme) {
                (Criterion::L1, Scheme::Moment) => 1e-8,
                (Criterion::L1, Scheme::Simple) => 1e-10,
                (Criterion::Rms, _) => 1e-14,
            });
        let restart = self.options.restart.unwrap_or(30) as usize;
        let choice = match self.options.solver.unwrap_or_default() {
            SolverChoice::Auto if self.scheme == Scheme::Simple && ar1.is_none() => {
                SolverChoice::Aggregation
            }
            SolverChoice::Auto => SolverChoice::Gmres,
            other => other,
        };
        let config = SolverConfig {
            method: match choice {
                SolverChoice::Power => Method::Power,
                _ => Method::Gmres { restart },
            },
            criterion,
            tolerance,
            max_iterations: self.options.max_iterations.unwrap_or(20_000) as usize,
            frame_limit: 1e-3,
        };
        let observer = ProgressObserver {
            progress,
            tolerance,
            first: std::cell::Cell::new(f64::NAN),
        };
        let frame = |p: &[f64]| grid.frame_fraction(p);
        let solved = match (&op, choice) {
            (Operator::SimpleWhite(simple), SolverChoice::Aggregation) => {
                solve_aggregated(simple, start, &frame, &config, 1, &observer)
            }
            (Operator::SimpleWhite(simple), _) => solve(simple, start, &frame, &config, &observer),
            (Operator::Any(any), _) => solve(any.as_ref(), start, &frame, &config, &observer),
        };
        let (p, convergence): (Vec<f64>, Convergence) = solved.map_err(|e| match e {
            SolveError::Cancelled => ProcessError::Cancelled,
            SolveError::OutOfDomain { .. } => ProcessError::DomainTooSmall(e.to_string()),
            SolveError::Diverged { iteration } => ProcessError::Solver(ModelError::NoConvergence {
                iterations: iteration,
                residual: f64::NAN,
            }),
        })?;
        if !convergence.converged {
            warnings.push(format!(
                "not converged after {} iterations: residual {:.3e} above the tolerance {:.1e}",
                convergence.iterations, convergence.residual, tolerance
            ));
        }
        progress.report(0.97, "assembling results");
        let (px, pv, pf) = grid.marginals(&p);
        let xs = grid.x.centres();
        let vs = grid.v.centres();
        let (mx, sx) = moments(&xs, &px);
        let (mv, sv) = moments(&vs, &pv);
        let joint = grid.joint(&p);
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
        let frame_fraction = grid.frame_fraction(&p);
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
            force: force_doc,
            upcrossing: PdeUpcrossing {
                levels_m: xs,
                rate_per_s: rates,
            },
            convergence: ConvergenceDocument {
                iterations: convergence.iterations,
                converged: convergence.converged,
                residual: convergence.residual,
                residual_history: convergence.residual_history,
                termination: format!("{:?}", convergence.termination).to_lowercase(),
                solver: match choice {
                    SolverChoice::Aggregation => "aggregation".into(),
                    SolverChoice::Power => "power".into(),
                    _ => format!("gmres({restart})"),
                },
                criterion: format!("{criterion:?}").to_lowercase(),
                tolerance,
                seconds: t0.elapsed().as_secs_f64(),
            },
            out_of_domain_probability: frame_fraction / (1.0 + frame_fraction),
            negative_probability: negative,
            analytic: json!({
                "method": "discrete Lyapunov equation of the same sampled linear system (exact for Gaussian forcing)",
                "mean_m": mean[0],
                "std_m": cov[(0, 0)].sqrt(),
                "std_m_per_s": cov[(1, 1)].sqrt(),
            }),
            warnings,
            settings: json!({
                "structure": structure_settings,
                "scheme": self.scheme,
                "time_step_s": dt,
                "force": force_settings,
                "grid": {
                    "x": grid.x, "v": grid.v, "force": grid.f.or(white_axis), "noise": noise_axis,
                    "state_cells": grid.len(),
                },
                "oscillator_in_output_coordinate": { "mass_kg": eq.mass_kg, "damping_kg_per_s": eq.damping_kg_per_s, "stiffness_n_per_m": eq.stiffness_n_per_m },
                "solver": config,
                "warm_start": warm,
            }),
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}
