//! The PDE engine: from a linear oscillator, a force law and (partial) grids to the stationary
//! density. It owns every numerical decision — default grids, how each input law is put on its
//! axis and how much of it the axis must hold, the scheme's operator, the warm start, the
//! solver and its stopping rule — so that the `pde` process only translates inputs and
//! documents.
//!
//! Two steps: [`plan`] resolves the grids, discretises the laws (refusing an axis that leaves
//! out more than [`LOST_REFUSE`] of its law) and estimates the memory, all before anything
//! large is allocated; [`Plan::solve`] builds the operator and finds the fixed point.

use nalgebra::{DMatrix, Matrix2, Vector2};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::error::SolveError;
use super::grid::{Axis, Discretised, Distribution};
use super::moment::{MomentAr1, MomentWhite};
use super::multilevel::{self, hierarchy, CycleConfig, LevelReport, MultilevelConfig};
use super::progress::Iterations;
use super::simple::{default_blocks, Dynamics, SimpleAr1, SimpleWhite};
use super::solver::{solve, solve_aggregated, Convergence, Criterion, Method, SolverConfig};
use super::stats::StateGrid;
use super::Transition;
use crate::model::drag::ModalDrag;
use crate::model::law::{Gaussian, Law};
use crate::model::lyapunov::{transient_path, zoh_stationary_covariance, SampledForce};
use crate::model::oscillator::Oscillator;
use crate::model::tabulated::TabulatedPdf;
use crate::model::ModelError;
use crate::observe::Observer;

/// Above this probability left off an input law's axis, the result carries a warning.
pub const LOST_WARN: f64 = 1e-6;
/// Above this probability left off an input law's axis, the grid is refused.
pub const LOST_REFUSE: f64 = 1e-3;
/// The frame (edge cells of the state grid) may hold at most this fraction of the interior.
pub const FRAME_LIMIT: f64 = 1e-3;
/// Largest number of cells along one axis.
pub const MAX_AXIS_CELLS: usize = 4001;

/// The mapping scheme.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// Exact zero-order-hold map with a six-point moment-preserving remap.
    #[default]
    Moment,
    /// The thesis' simple cell mapping (modified/implicit Euler, nearest centre).
    Simple,
}

/// The stationary solver.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SolverChoice {
    /// Aggregation for the simple scheme with white forcing, multilevel otherwise.
    #[default]
    Auto,
    /// Nested iteration over coarser grids, each level stopped when its remaining change is a
    /// small fraction of its discretisation error (see `pde::multilevel`).
    Multilevel,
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
pub enum CriterionChoice {
    /// Σ|P p − p| (default).
    #[default]
    L1,
    /// √mean (P p − p)², the thesis' RMS change.
    Rms,
}

/// A white force law: a new independent force every time step.
#[derive(Debug, Clone)]
pub enum WhiteLaw {
    Gaussian(Gaussian),
    Tabulated(TabulatedPdf),
    Drag(ModalDrag),
}

impl WhiteLaw {
    fn law(&self) -> &dyn Law {
        match self {
            Self::Gaussian(g) => g,
            Self::Tabulated(t) => t,
            Self::Drag(d) => d,
        }
    }

    /// Default force axis: μ ± 5σ for a Gaussian, the support of a table, ±6σ_v of the drag's
    /// turbulence (from r_c on its bounded side).
    fn default_axis(&self) -> (f64, f64, usize) {
        match self {
            Self::Gaussian(g) => (g.mean - 5.0 * g.std, g.mean + 5.0 * g.std, 101),
            Self::Tabulated(t) => {
                let (lo, hi) = t.support();
                (lo, hi, 101)
            }
            Self::Drag(d) => {
                let (lo, hi) = d.support(6.0);
                (lo, hi, 201)
            }
        }
    }
}

/// The force of the oscillator.
#[derive(Debug, Clone)]
pub enum ForceLaw {
    White(WhiteLaw),
    /// F' = φF + Z, Z ~ N((1 − φ)μ, σ_Z²): stationary mean μ.
    Ar1 {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
}

impl ForceLaw {
    pub fn is_ar1(&self) -> bool {
        matches!(self, Self::Ar1 { .. })
    }
}

/// One axis as requested; what is left out is chosen by the engine.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AxisSpec {
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub cells: Option<usize>,
}

/// The requested grids: state (x, v, and F for AR(1)), force cells (white) or noise cells.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GridSpec {
    pub x: AxisSpec,
    pub v: AxisSpec,
    pub force: AxisSpec,
    pub noise: AxisSpec,
}

/// How the fixed point is found.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SolveOptions {
    pub solver: SolverChoice,
    pub tolerance: Option<f64>,
    pub criterion: CriterionChoice,
    pub max_iterations: Option<usize>,
    pub restart: Option<usize>,
    pub warm_start: WarmStart,
}

/// Where a transient starts, in (x, v); for AR(1) forcing F starts in its stationary law,
/// independent of (x, v) (the wind blows; the structure is released).
#[derive(Debug, Clone, PartialEq)]
pub enum TransientStart {
    /// All probability at one point (at rest: v = 0), spread over the nearest cells with the
    /// moment-preserving weights, so the start's mean is the point itself.
    Point { x_m: f64, v_m_per_s: f64 },
    /// Independent Gaussians in x and v.
    Gaussian {
        mean_m: f64,
        std_m: f64,
        mean_m_per_s: f64,
        std_m_per_s: f64,
    },
    /// A joint density on its own grid (e.g. an earlier job's `joint_pdf`), interpolated.
    Pdf {
        x_m: Vec<f64>,
        v_m_per_s: Vec<f64>,
        density: Vec<Vec<f64>>,
    },
}

/// A transient: evolve the density from `start` and report it after each of `steps`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransientSpec {
    pub start: TransientStart,
    /// Increasing step counts (times / Δt, rounded).
    pub steps: Vec<usize>,
}

/// A PDE problem in the output coordinate: stationary, or a transient.
#[derive(Debug, Clone)]
pub struct Problem {
    pub oscillator: Oscillator,
    pub time_step_s: f64,
    pub force: ForceLaw,
    pub scheme: Scheme,
    pub grid: GridSpec,
    pub options: SolveOptions,
    pub transient: Option<TransientSpec>,
}

/// The density at one time of a transient: what is reported of it (the full state is kept only
/// for the last time).
#[derive(Debug, Clone)]
pub struct Snapshot {
    pub step: usize,
    /// Marginal probabilities of the x and v cells.
    pub px: Vec<f64>,
    pub pv: Vec<f64>,
    /// Probability on the frame over that inside it, and on the edge cells of x, v and force.
    pub frame_fraction: f64,
    pub edge_mass: [f64; 3],
    /// Exact mean and covariance of the same linear system at that step.
    pub exact_mean: Vec<f64>,
    pub exact_cov: DMatrix<f64>,
}

/// Why the engine refused or stopped.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum EngineError {
    #[error("cancelled")]
    Cancelled,
    /// An input law's axis leaves out too much of it.
    #[error("the {axis} axis {min} … {max} N holds {held:.6} of its law ({lost:.3e} left out, limit {limit:e}); {} … {} N would hold 1 − 1e-6", sig(*suggest_min), sig(*suggest_max))]
    LawOffGrid {
        axis: &'static str,
        min: f64,
        max: f64,
        held: f64,
        lost: f64,
        limit: f64,
        suggest_min: f64,
        suggest_max: f64,
    },
    /// An axis whose bounds cross once the missing one took its default.
    #[error("the {axis} axis: min {min} is not below max {max} (a bound left out takes its default): give both")]
    BoundsCross {
        axis: &'static str,
        min: f64,
        max: f64,
    },
    #[error("{0}")]
    OutOfDomain(String),
    #[error("the iteration diverged (non-finite values) at iteration {iteration}")]
    Diverged { iteration: usize },
    #[error(transparent)]
    Model(#[from] ModelError),
}

impl From<SolveError> for EngineError {
    fn from(e: SolveError) -> Self {
        match e {
            SolveError::Cancelled => EngineError::Cancelled,
            SolveError::OutOfDomain { .. } => EngineError::OutOfDomain(e.to_string()),
            SolveError::Diverged { iteration } => EngineError::Diverged { iteration },
        }
    }
}

impl EngineError {
    /// The grid axis the error is about, if any.
    pub fn axis(&self) -> Option<&'static str> {
        match self {
            Self::LawOffGrid { axis, .. } | Self::BoundsCross { axis, .. } => Some(axis),
            _ => None,
        }
    }
}

/// An input law as the grid holds it.
#[derive(Debug, Clone, Serialize)]
pub struct LawOnGrid {
    pub axis: Axis,
    /// Probability of the law inside the cells' outer edges.
    pub probability_on_grid: f64,
    pub mean: f64,
    pub std: f64,
    /// Mean and σ of the cell values (the law's own, for the moment scheme, up to what the grid
    /// leaves out).
    pub grid_mean: f64,
    pub grid_std: f64,
    pub discretisation: &'static str,
}

/// `x` to six significant digits, without an exponent for everyday magnitudes.
fn sig(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor() as i32;
    if !(-4..=9).contains(&magnitude) {
        return format!("{x:.5e}");
    }
    format!("{:.*}", (5 - magnitude).max(0) as usize, x)
}

/// Default cell counts: (x, v, force or F, noise).
pub fn default_cells(ar1: bool) -> (usize, usize, usize, usize) {
    if ar1 {
        (61, 61, 41, 31)
    } else {
        (101, 101, 101, 0)
    }
}

/// State cells and bytes a problem of this shape needs, from the requested cell counts alone
/// (before any law is resolved): the check that runs first.
pub fn memory_estimate(
    ar1: bool,
    scheme: Scheme,
    grid: &GridSpec,
    options: &SolveOptions,
) -> (u128, u128) {
    let (dx, dv, df, dz) = default_cells(ar1);
    let nx = grid.x.cells.unwrap_or(dx) as u128;
    let nv = grid.v.cells.unwrap_or(dv) as u128;
    let nf = grid.force.cells.unwrap_or(df) as u128;
    let nz = grid.noise.cells.unwrap_or(dz) as u128;
    let state = nx * nv * if ar1 { nf } else { 1 };
    let restart = options.restart.unwrap_or(30) as u128;
    let choice = resolve_choice(options.solver, scheme, ar1);
    let vectors: u128 = match choice {
        SolverChoice::Power => 4,
        SolverChoice::Aggregation => 6,
        // Per V-cycle on the finest level: p, q, the residual, the correction, its scratch and
        // defect, the carried coarse correction (7), the coarser levels (≤ 1/8 of that each in
        // 3-D, 1/4 in 2-D) and the coarsest level's GMRES basis: 9 in all, measured 1.09 GB at
        // 16.4 M cells (66 bytes per cell).
        SolverChoice::Multilevel => 9,
        _ => 6 + restart,
    };
    let plane = nx * nv;
    let threads = rayon::current_num_threads() as u128;
    let mut bytes = 8 * state * vectors + 24 * plane + 16 * plane * threads + 8 * (nf + nz) * nf;
    if choice == SolverChoice::Aggregation {
        // The dense coarse chain and each pattern's weights per velocity block and phase.
        let (bx, bv) = default_blocks(nx as usize, nv as usize);
        let blocks = (nx.div_ceil(bx as u128)) * (nv.div_ceil(bv as u128));
        bytes += 8 * blocks * blocks + 8 * (nf + 1) * (nf + 2 * bv as u128);
    }
    (state, bytes)
}

/// The solver that ran and the settings that shaped its answer, as results report them.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "solver", rename_all = "snake_case")]
pub enum SolverSettings {
    Multilevel {
        levels: usize,
        #[serde(flatten)]
        stopping: MultilevelConfig,
        /// V-cycles on every level above the coarsest (none: power steps).
        cycles: Option<CycleConfig>,
    },
    Aggregation {
        /// Cells per block along x and ẋ.
        block_cells: [usize; 2],
        smoothing_steps: usize,
        /// Stop when the predicted remaining L1 change of the x and ẋ marginals is below this.
        marginals_target: f64,
        max_iterations: usize,
        frame_limit: f64,
    },
    Gmres {
        restart: usize,
        #[serde(flatten)]
        config: SolverConfig,
    },
    Power {
        #[serde(flatten)]
        config: SolverConfig,
    },
    /// A transient: p ← P p for `steps` steps.
    TimeStepping { steps: usize },
}

fn resolve_choice(choice: SolverChoice, scheme: Scheme, ar1: bool) -> SolverChoice {
    match choice {
        SolverChoice::Auto if scheme == Scheme::Simple && !ar1 => SolverChoice::Aggregation,
        SolverChoice::Auto => SolverChoice::Multilevel,
        other => other,
    }
}

fn axis_of(spec: &AxisSpec, lo: f64, hi: f64, cells: usize) -> Axis {
    Axis::new(
        spec.min.unwrap_or(lo),
        spec.max.unwrap_or(hi),
        spec.cells.unwrap_or(cells),
    )
}

fn check_bounds(name: &'static str, axis: &Axis) -> Result<(), EngineError> {
    if axis.min < axis.max && axis.min.is_finite() && axis.max.is_finite() {
        Ok(())
    } else {
        Err(EngineError::BoundsCross {
            axis: name,
            min: axis.min,
            max: axis.max,
        })
    }
}

/// Puts `law` on `axis` the scheme's way and applies the guard.
fn discretise(
    name: &'static str,
    axis: Axis,
    law: &dyn Law,
    gaussian: Option<&Gaussian>,
    scheme: Scheme,
    warnings: &mut Vec<String>,
) -> Result<(Distribution, LawOnGrid), EngineError> {
    check_bounds(name, &axis)?;
    let (d, how): (Option<Discretised>, &'static str) = match (scheme, gaussian) {
        (Scheme::Moment, _) => (
            Distribution::moment_preserving(axis, law),
            "moment-preserving (quadratic weights: the cell values keep the law's mean and variance)",
        ),
        (Scheme::Simple, Some(g)) => (
            Distribution::centre_samples(axis, g),
            "density at the cell centres, normalised (the thesis)",
        ),
        (Scheme::Simple, None) => (
            Distribution::cell_integrals(axis, law),
            "probability of each cell [c − h/2, c + h/2]",
        ),
    };
    let held = d.as_ref().map_or(0.0, |d| 1.0 - d.lost);
    let lost = 1.0 - held;
    let suggest = || {
        (
            law.quantile(0.5 * LOST_WARN),
            law.quantile(1.0 - 0.5 * LOST_WARN),
        )
    };
    let refuse = d.is_none() || lost > LOST_REFUSE;
    if refuse {
        let (suggest_min, suggest_max) = suggest();
        return Err(EngineError::LawOffGrid {
            axis: name,
            min: axis.min,
            max: axis.max,
            held,
            lost,
            limit: LOST_REFUSE,
            suggest_min,
            suggest_max,
        });
    }
    let d = d.expect("checked above");
    if lost > LOST_WARN {
        let (lo, hi) = suggest();
        warnings.push(format!(
            "the {name} axis {} … {} N leaves out {lost:.2e} of its law (above {LOST_WARN:e}); {} … {} N would hold 1 − 1e-6",
            axis.min, axis.max, sig(lo), sig(hi)
        ));
    }
    let info = LawOnGrid {
        axis,
        probability_on_grid: held,
        mean: law.mean(),
        std: law.variance().sqrt(),
        grid_mean: d.distribution.mean(),
        grid_std: d.distribution.variance().sqrt(),
        discretisation: how,
    };
    Ok((d.distribution, info))
}

/// Exact stationary mean and covariance of the sampled system (ZOH), state (x, v) or (x, v, F).
fn stationary_moments(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    k: f64,
    force: &ForceLaw,
) -> Result<(Vec<f64>, DMatrix<f64>), ModelError> {
    let (mean, sampled) = match force {
        ForceLaw::White(w) => {
            let law = w.law();
            (
                vec![law.mean() / k, 0.0],
                SampledForce::White {
                    variance: law.variance(),
                },
            )
        }
        ForceLaw::Ar1 {
            mean_n,
            phi,
            noise_std_n,
        } => (
            vec![mean_n / k, 0.0, *mean_n],
            SampledForce::Ar1 {
                phi: *phi,
                noise_variance: noise_std_n * noise_std_n,
            },
        ),
    };
    Ok((mean, zoh_stationary_covariance(a, b, sampled)?))
}

fn sampled(force: &ForceLaw) -> SampledForce {
    match force {
        ForceLaw::White(w) => SampledForce::White {
            variance: w.law().variance(),
        },
        ForceLaw::Ar1 {
            phi, noise_std_n, ..
        } => SampledForce::Ar1 {
            phi: *phi,
            noise_variance: noise_std_n * noise_std_n,
        },
    }
}

fn mean_force(force: &ForceLaw) -> f64 {
    match force {
        ForceLaw::White(w) => w.law().mean(),
        ForceLaw::Ar1 { mean_n, .. } => *mean_n,
    }
}

/// Mean and covariance of a transient's start ((x, v), with F stationary for AR(1)).
fn start_moments(
    start: &TransientStart,
    force: &ForceLaw,
    stationary_mean: &[f64],
    stationary_cov: &DMatrix<f64>,
) -> (Vec<f64>, DMatrix<f64>) {
    let (m, c) = match start {
        TransientStart::Point { x_m, v_m_per_s } => ([*x_m, *v_m_per_s], [[0.0, 0.0], [0.0, 0.0]]),
        TransientStart::Gaussian {
            mean_m,
            std_m,
            mean_m_per_s,
            std_m_per_s,
        } => (
            [*mean_m, *mean_m_per_s],
            [[std_m * std_m, 0.0], [0.0, std_m_per_s * std_m_per_s]],
        ),
        TransientStart::Pdf {
            x_m,
            v_m_per_s,
            density,
        } => {
            // The density times each node's share of its axis.
            let (wx, wv) = (node_widths(x_m), node_widths(v_m_per_s));
            let (mut w, mut mx, mut mv) = (0.0, 0.0, 0.0);
            for (i, row) in density.iter().enumerate() {
                for (j, d) in row.iter().enumerate() {
                    let d = d * wx[i] * wv[j];
                    w += d;
                    mx += d * x_m[i];
                    mv += d * v_m_per_s[j];
                }
            }
            let (mx, mv) = (mx / w, mv / w);
            let (mut cxx, mut cxv, mut cvv) = (0.0, 0.0, 0.0);
            for (i, row) in density.iter().enumerate() {
                for (j, d) in row.iter().enumerate() {
                    let d = d * wx[i] * wv[j];
                    let (dx, dv) = (x_m[i] - mx, v_m_per_s[j] - mv);
                    cxx += d * dx * dx;
                    cxv += d * dx * dv;
                    cvv += d * dv * dv;
                }
            }
            ([mx, mv], [[cxx / w, cxv / w], [cxv / w, cvv / w]])
        }
    };
    if force.is_ar1() {
        let mut cov = DMatrix::zeros(3, 3);
        for i in 0..2 {
            for j in 0..2 {
                cov[(i, j)] = c[i][j];
            }
        }
        cov[(2, 2)] = stationary_cov[(2, 2)];
        (vec![m[0], m[1], stationary_mean[2]], cov)
    } else {
        (m.to_vec(), DMatrix::from_fn(2, 2, |i, j| c[i][j]))
    }
}

/// A resolved problem: grids, discretised laws, exact moments, settings; nothing large yet.
pub struct Plan {
    problem: Problem,
    a: Matrix2<f64>,
    b: Vector2<f64>,
    pub grid: StateGrid,
    /// White: the force cells.
    force: Option<Distribution>,
    /// AR(1): the noise cells and φ.
    noise: Option<(Distribution, f64)>,
    /// How the force (white) or noise (AR(1)) law sits on its axis.
    pub law_on_grid: LawOnGrid,
    /// Exact discrete-time stationary mean and covariance (x, v[, F]) under the law itself.
    pub exact_mean: Vec<f64>,
    pub exact_cov: DMatrix<f64>,
    pub config: SolverConfig,
    /// A transient's exact mean and covariance at each requested step.
    pub transient_exact: Vec<(Vec<f64>, DMatrix<f64>)>,
    pub multilevel: MultilevelConfig,
    /// V-cycles on the finest level (None: power steps).
    pub cycles: Option<CycleConfig>,
    pub choice: SolverChoice,
    pub warnings: Vec<String>,
}

/// Fine power steps after each aggregation–disaggregation (more measured no faster: 2, 3, 4
/// steps took 80, 111, 140 applications against 47 for one, to the same residual).
pub const AGGREGATION_SMOOTHING: usize = 1;

/// Fewest cells per state axis on a coarser level.
pub const MIN_LEVEL_CELLS: usize = 21;
/// Most grids in the multilevel hierarchy (the fine one included).
pub const MAX_LEVELS: usize = 3;

/// Resolves `problem`: default grids from the exact moments, the laws on their axes (refused
/// when an axis leaves out more than [`LOST_REFUSE`]).
pub fn plan(problem: Problem) -> Result<Plan, EngineError> {
    let osc = problem.oscillator;
    let dt = problem.time_step_s;
    let (a, b) = osc.zoh_map(dt);
    let k = osc.stiffness_n_per_m;
    let g = problem.grid;
    let mut warnings = Vec::new();
    let (mean, cov) = stationary_moments(&a, &b, k, &problem.force)?;
    let ar1 = problem.force.is_ar1();
    let (dx, dv, df, dz) = default_cells(ar1);
    // Default bounds: ±5σ about the stationary mean, widened for a transient to hold its start
    // and the exact mean ± 5σ at every step of its path.
    let (mut x_lo, mut x_hi) = (
        mean[0] - 5.0 * cov[(0, 0)].sqrt(),
        mean[0] + 5.0 * cov[(0, 0)].sqrt(),
    );
    let (mut v_lo, mut v_hi) = (-5.0 * cov[(1, 1)].sqrt(), 5.0 * cov[(1, 1)].sqrt());
    let mut transient_exact = Vec::new();
    if let Some(t) = &problem.transient {
        let (m0, c0) = start_moments(&t.start, &problem.force, &mean, &cov);
        let last = t.steps.last().copied().unwrap_or(0);
        let mut requested = t.steps.iter().peekable();
        transient_path(
            &a,
            &b,
            sampled(&problem.force),
            mean_force(&problem.force),
            &m0,
            &c0,
            last,
            |step, m, c| {
                let (sx, sv) = (c[(0, 0)].max(0.0).sqrt(), c[(1, 1)].max(0.0).sqrt());
                x_lo = x_lo.min(m[0] - 5.0 * sx);
                x_hi = x_hi.max(m[0] + 5.0 * sx);
                v_lo = v_lo.min(m[1] - 5.0 * sv);
                v_hi = v_hi.max(m[1] + 5.0 * sv);
                while requested.next_if_eq(&&step).is_some() {
                    transient_exact.push((m.to_vec(), c.clone()));
                }
            },
        );
        if let TransientStart::Pdf { x_m, v_m_per_s, .. } = &t.start {
            x_lo = x_lo.min(x_m[0]);
            x_hi = x_hi.max(x_m[x_m.len() - 1]);
            v_lo = v_lo.min(v_m_per_s[0]);
            v_hi = v_hi.max(v_m_per_s[v_m_per_s.len() - 1]);
        }
        // A point start: a few cells of margin around it.
        let (mx, mv) = (0.02 * (x_hi - x_lo), 0.02 * (v_hi - v_lo));
        x_lo -= mx;
        x_hi += mx;
        v_lo -= mv;
        v_hi += mv;
    }
    let x = axis_of(&g.x, x_lo, x_hi, dx);
    let v = axis_of(&g.v, v_lo, v_hi, dv);
    check_bounds("x", &x)?;
    check_bounds("v", &v)?;
    let (grid, force, noise, law_on_grid) = match &problem.force {
        ForceLaw::White(w) => {
            let (lo, hi, cells) = w.default_axis();
            let axis = axis_of(&g.force, lo, hi, cells.max(df));
            let gaussian = match w {
                WhiteLaw::Gaussian(g) => Some(g),
                _ => None,
            };
            let (d, info) = discretise(
                "force",
                axis,
                w.law(),
                gaussian,
                problem.scheme,
                &mut warnings,
            )?;
            (StateGrid { x, v, f: None }, Some(d), None, info)
        }
        ForceLaw::Ar1 {
            mean_n,
            phi,
            noise_std_n,
        } => {
            let sf = cov[(2, 2)].sqrt();
            let f = axis_of(&g.force, mean_n - 5.0 * sf, mean_n + 5.0 * sf, df);
            check_bounds("force", &f)?;
            let law = Gaussian {
                mean: (1.0 - phi) * mean_n,
                std: *noise_std_n,
            };
            let z = axis_of(
                &g.noise,
                law.mean - 5.0 * law.std,
                law.mean + 5.0 * law.std,
                dz,
            );
            let (d, info) =
                discretise("noise", z, &law, Some(&law), problem.scheme, &mut warnings)?;
            (StateGrid { x, v, f: Some(f) }, None, Some((d, *phi)), info)
        }
    };
    let o = problem.options;
    let criterion = match o.criterion {
        CriterionChoice::L1 => Criterion::L1,
        CriterionChoice::Rms => Criterion::Rms,
    };
    let restart = o.restart.unwrap_or(30);
    let choice = resolve_choice(o.solver, problem.scheme, ar1);
    // Aggregation stops on the marginals by the multilevel solver's rule: a quarter of the
    // discretisation error, clamped to [1e-7, 1e-5]; the simple scheme's own error (σ 1 % off)
    // is far above, so the ceiling, unless a tolerance is given. For power and
    // GMRES on the state's change: the moment scheme's Gaussian warm start already has the exact
    // mean and covariance, its residual is in the shape only; the simple scheme keeps the
    // baseline's 1e-10.
    let tolerance = o
        .tolerance
        .unwrap_or(match (choice, criterion, problem.scheme) {
            (SolverChoice::Aggregation, _, _) => 1e-5,
            (_, Criterion::L1, Scheme::Moment) => 1e-8,
            (_, Criterion::L1, Scheme::Simple) => 1e-10,
            (_, Criterion::Rms, _) => 1e-14,
        });
    let config = SolverConfig {
        method: match choice {
            SolverChoice::Power => Method::Power,
            _ => Method::Gmres { restart },
        },
        criterion,
        tolerance,
        max_iterations: o.max_iterations.unwrap_or(20_000),
        frame_limit: FRAME_LIMIT,
    };
    Ok(Plan {
        problem,
        a,
        b,
        grid,
        force,
        noise,
        law_on_grid,
        exact_mean: mean,
        exact_cov: cov,
        config,
        transient_exact,
        multilevel: MultilevelConfig {
            fraction: 0.25,
            floor: o.tolerance.unwrap_or(1e-7),
            ceiling: 1e-5_f64.max(o.tolerance.unwrap_or(0.0)),
            max_iterations: o.max_iterations.unwrap_or(20_000),
            frame_limit: FRAME_LIMIT,
        },
        cycles: Some(CycleConfig {
            pre_smoothing: 3,
            post_smoothing: 3,
            coarse_restart: 40,
            coarse_reduction: 1e-2,
            coarse_max_applications: 400,
        }),
        choice,
        warnings,
    })
}

/// The transition operator, typed where a solver needs more than [`Transition`].
enum Operator {
    SimpleWhite(SimpleWhite),
    Any(Box<dyn Transition>),
}

/// The stationary density and how it was found.
pub struct Solution {
    pub p: Vec<f64>,
    pub convergence: Convergence,
    /// e.g. `gmres(30)`.
    pub solver: String,
    /// The multilevel solver's levels, coarsest first (empty for the other solvers).
    pub levels: Vec<LevelReport>,
}

impl Plan {
    /// The solver this plan runs and its settings.
    pub fn solver_settings(&self) -> SolverSettings {
        if let Some(t) = &self.problem.transient {
            return SolverSettings::TimeStepping {
                steps: t.steps.last().copied().unwrap_or(0),
            };
        }
        let c = self.config;
        match (self.choice, c.method) {
            (SolverChoice::Multilevel, _) => SolverSettings::Multilevel {
                levels: hierarchy(self.grid, MIN_LEVEL_CELLS, MAX_LEVELS).len(),
                stopping: self.multilevel,
                cycles: self.cycles,
            },
            (SolverChoice::Aggregation, _) => {
                let (bx, bv) = default_blocks(self.grid.x.cells, self.grid.v.cells);
                SolverSettings::Aggregation {
                    block_cells: [bx, bv],
                    smoothing_steps: AGGREGATION_SMOOTHING,
                    marginals_target: c.tolerance,
                    max_iterations: c.max_iterations,
                    frame_limit: c.frame_limit,
                }
            }
            (_, Method::Gmres { restart }) => SolverSettings::Gmres { restart, config: c },
            (_, Method::Power) => SolverSettings::Power { config: c },
        }
    }

    pub fn problem(&self) -> &Problem {
        &self.problem
    }

    /// Bytes the solve will hold (the operator and the solver's vectors).
    pub fn memory_bytes(&self) -> u128 {
        memory_estimate(
            self.problem.force.is_ar1(),
            self.problem.scheme,
            &GridSpec {
                x: AxisSpec {
                    cells: Some(self.grid.x.cells),
                    ..Default::default()
                },
                v: AxisSpec {
                    cells: Some(self.grid.v.cells),
                    ..Default::default()
                },
                force: AxisSpec {
                    cells: Some(self.grid.f.map_or(self.law_on_grid.axis.cells, |f| f.cells)),
                    ..Default::default()
                },
                noise: AxisSpec {
                    cells: Some(self.law_on_grid.axis.cells),
                    ..Default::default()
                },
            },
            &self.problem.options,
        )
        .1
    }

    fn dynamics(&self) -> Dynamics {
        let o = self.problem.oscillator;
        Dynamics {
            mass_kg: o.mass_kg,
            damping_kg_per_s: o.damping_kg_per_s,
            stiffness_n_per_m: o.stiffness_n_per_m,
            time_step_s: self.problem.time_step_s,
        }
    }

    fn operator(&self) -> Operator {
        self.operator_on(&self.grid)
    }

    fn operator_on(&self, grid: &StateGrid) -> Operator {
        let StateGrid { x, v, f } = *grid;
        match (&self.force, &self.noise, f) {
            (Some(force), _, _) => match self.problem.scheme {
                Scheme::Moment => {
                    Operator::Any(Box::new(MomentWhite::new(self.a, self.b, x, v, force)))
                }
                Scheme::Simple => {
                    Operator::SimpleWhite(SimpleWhite::new(self.dynamics(), x, v, force))
                }
            },
            (None, Some((noise, phi)), Some(f)) => match self.problem.scheme {
                Scheme::Moment => Operator::Any(Box::new(MomentAr1::new(
                    self.a,
                    self.b,
                    x,
                    v,
                    f,
                    *phi,
                    noise,
                    self.exact_mean[2],
                ))),
                Scheme::Simple => Operator::Any(Box::new(SimpleAr1::new(
                    self.dynamics(),
                    x,
                    v,
                    f,
                    *phi,
                    noise,
                ))),
            },
            _ => unreachable!("a plan has a force or a noise distribution"),
        }
    }

    /// The start density of the iteration.
    fn start(&self) -> Result<Vec<f64>, EngineError> {
        self.start_on(&self.grid)
    }

    fn start_on(&self, grid: &StateGrid) -> Result<Vec<f64>, EngineError> {
        let mean = &self.exact_mean;
        Ok(match self.problem.options.warm_start {
            WarmStart::Gaussian => {
                let inv = self
                    .exact_cov
                    .clone()
                    .try_inverse()
                    .ok_or(ModelError::Singular {
                        what: "stationary covariance",
                    })?;
                let dims = mean.len();
                let mut p = Vec::with_capacity(grid.len());
                let mut d = vec![0.0; dims];
                for fi in 0..grid.slices() {
                    for i in 0..grid.x.cells {
                        for j in 0..grid.v.cells {
                            d[0] = grid.x.centre(i) - mean[0];
                            d[1] = grid.v.centre(j) - mean[1];
                            if let Some(f) = grid.f {
                                d[2] = f.centre(fi) - mean[2];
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
        })
    }

    /// Builds the operator and finds the stationary density.
    pub fn solve(&self, observer: &dyn Observer) -> Result<Solution, EngineError> {
        let grid = self.grid;
        if self.choice == SolverChoice::Multilevel {
            return self.solve_multilevel(observer);
        }
        observer.report(0.05, "building the transition operator");
        let op = self.operator();
        let start = self.start()?;
        let frame = |p: &[f64]| grid.frame_fraction(p);
        let config = &self.config;

        let solved = match (&op, self.choice) {
            (Operator::SimpleWhite(simple), SolverChoice::Aggregation) => {
                let marginals = |p: &[f64]| multilevel::marginals(&grid, p);
                solve_aggregated(
                    simple,
                    start,
                    &frame,
                    &marginals,
                    config,
                    AGGREGATION_SMOOTHING,
                    observer,
                )
            }
            (Operator::SimpleWhite(simple), _) => solve(simple, start, &frame, config, observer),
            (Operator::Any(any), _) => solve(any.as_ref(), start, &frame, config, observer),
        };
        let (p, convergence) = solved?;
        let solver = match (self.choice, self.config.method) {
            (SolverChoice::Aggregation, _) => "aggregation".into(),
            (SolverChoice::Multilevel, _) => "multilevel".into(),
            (_, Method::Power) => "power".into(),
            (_, Method::Gmres { restart }) => format!("gmres({restart})"),
        };
        Ok(Solution {
            p,
            convergence,
            solver,
            levels: Vec::new(),
        })
    }

    /// The start density of a transient on the grid.
    fn transient_start(&self, start: &TransientStart) -> Result<Vec<f64>, EngineError> {
        let grid = &self.grid;
        let (nx, nv) = (grid.x.cells, grid.v.cells);
        let mut plane = vec![0.0; nx * nv];
        match start {
            TransientStart::Point { x_m, v_m_per_s } => {
                let (i0, wi) = super::remap_weights(grid.x.position(*x_m));
                let (j0, wj) = super::remap_weights(grid.v.position(*v_m_per_s));
                for (a, wa) in wi.iter().enumerate() {
                    let i = (i0 + a as i64).clamp(0, nx as i64 - 1) as usize;
                    for (b, wb) in wj.iter().enumerate() {
                        let j = (j0 + b as i64).clamp(0, nv as i64 - 1) as usize;
                        plane[i * nv + j] += wa * wb;
                    }
                }
            }
            TransientStart::Gaussian {
                mean_m,
                std_m,
                mean_m_per_s,
                std_m_per_s,
            } => {
                for i in 0..nx {
                    let zx = (grid.x.centre(i) - mean_m) / std_m;
                    for j in 0..nv {
                        let zv = (grid.v.centre(j) - mean_m_per_s) / std_m_per_s;
                        plane[i * nv + j] = (-0.5 * (zx * zx + zv * zv)).exp();
                    }
                }
            }
            TransientStart::Pdf {
                x_m,
                v_m_per_s,
                density,
            } => {
                // Four-point Lagrange interpolation of the given density at the centres (two
                // points on a two-point axis), zero outside the given nodes: its moments are the
                // given PDF's to O(h⁴), where bilinear interpolation widens σ² by h²/6.
                let xs: Vec<Option<(usize, Vec<f64>)>> = (0..nx)
                    .map(|i| lagrange_weights(x_m, grid.x.centre(i)))
                    .collect();
                let vs: Vec<Option<(usize, Vec<f64>)>> = (0..nv)
                    .map(|j| lagrange_weights(v_m_per_s, grid.v.centre(j)))
                    .collect();
                for (i, xw) in xs.iter().enumerate() {
                    let Some((a0, wa)) = xw else { continue };
                    for (j, vw) in vs.iter().enumerate() {
                        let Some((b0, wb)) = vw else { continue };
                        let mut d = 0.0;
                        for (r, wr) in wa.iter().enumerate() {
                            let row = &density[a0 + r];
                            for (c, wc) in wb.iter().enumerate() {
                                d += wr * wc * row[b0 + c];
                            }
                        }
                        plane[i * nv + j] = d.max(0.0);
                    }
                }
            }
        }
        let total: f64 = plane.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return Err(EngineError::OutOfDomain(
                "the transient's start holds no probability on the grid".into(),
            ));
        }
        plane.iter_mut().for_each(|p| *p /= total);
        let Some(f) = grid.f else {
            return Ok(plane);
        };
        // F starts in its stationary law N(μ, σ_F²), kept exactly by the cells.
        let law = Gaussian {
            mean: self.exact_mean[2],
            std: self.exact_cov[(2, 2)].sqrt(),
        };
        let pf = Distribution::moment_preserving(f, &law)
            .ok_or_else(|| EngineError::OutOfDomain("the force axis holds no probability".into()))?
            .distribution
            .probabilities;
        let mut p = Vec::with_capacity(grid.len());
        for w in pf {
            p.extend(plane.iter().map(|q| q * w));
        }
        Ok(p)
    }

    /// Evolves the density of a transient: one snapshot per requested step, and the state
    /// density at the last.
    pub fn evolve(
        &self,
        observer: &dyn Observer,
    ) -> Result<(Vec<Snapshot>, Vec<f64>), EngineError> {
        let t = self
            .problem
            .transient
            .as_ref()
            .expect("evolve is called for transients");
        let observer = Iterations::new(observer, self.config.tolerance);
        observer.stage(0.05, "building the transition operator");
        let op: Box<dyn Transition> = match self.operator() {
            Operator::SimpleWhite(s) => Box::new(s),
            Operator::Any(a) => a,
        };
        let mut p = self.transient_start(&t.start)?;
        let mut q = vec![0.0; p.len()];
        let last = t.steps.last().copied().unwrap_or(0);
        let mut snapshots = Vec::with_capacity(t.steps.len());
        let mut next = 0;
        for step in 0..=last {
            if step > 0 {
                op.apply(&p, &mut q);
                std::mem::swap(&mut p, &mut q);
                if observer.cancelled() {
                    return Err(EngineError::Cancelled);
                }
                observer.step(step, last);
            }
            while next < t.steps.len() && t.steps[next] == step {
                let (m, c) = &self.transient_exact[next];
                let (px, pv, _) = self.grid.marginals(&p);
                snapshots.push(Snapshot {
                    step,
                    px,
                    pv,
                    frame_fraction: self.grid.frame_fraction(&p),
                    edge_mass: self.grid.edge_mass(&p),
                    exact_mean: m.clone(),
                    exact_cov: c.clone(),
                });
                next += 1;
            }
        }
        Ok((snapshots, p))
    }

    fn solve_multilevel(&self, observer: &dyn Observer) -> Result<Solution, EngineError> {
        let levels = hierarchy(self.grid, MIN_LEVEL_CELLS, MAX_LEVELS);
        // The inverse covariance of the warm start is checked once, here.
        self.start_on(&levels[0])?;
        let build = |g: &StateGrid| -> Box<dyn Transition> {
            match self.operator_on(g) {
                Operator::SimpleWhite(s) => Box::new(s),
                Operator::Any(a) => a,
            }
        };
        let warm = |g: &StateGrid| self.start_on(g).unwrap_or_else(|_| vec![1.0; g.len()]);
        let (p, convergence, levels) = multilevel::solve(
            &levels,
            &build,
            &warm,
            &self.multilevel,
            self.cycles.as_ref(),
            &Iterations::new(observer, self.config.tolerance),
        )?;
        Ok(Solution {
            p,
            convergence,
            solver: format!(
                "multilevel({} levels, {})",
                levels.len(),
                if self.cycles.is_some() {
                    "V-cycles"
                } else {
                    "power"
                }
            ),
            levels,
        })
    }
}

/// Each node's share of an increasing axis: half the distance between its neighbours, the whole
/// distance to the one neighbour at either end (a cell centred on each node where the nodes are
/// evenly spaced).
fn node_widths(nodes: &[f64]) -> Vec<f64> {
    let n = nodes.len();
    (0..n)
        .map(|i| match (i, n) {
            (_, 1) => 1.0,
            (0, _) => nodes[1] - nodes[0],
            (i, n) if i == n - 1 => nodes[n - 1] - nodes[n - 2],
            (i, _) => 0.5 * (nodes[i + 1] - nodes[i - 1]),
        })
        .collect()
}

/// Lagrange interpolation weights at `value` from the (up to) four increasing `nodes` around it:
/// the first node and the weights; `None` outside the nodes.
fn lagrange_weights(nodes: &[f64], value: f64) -> Option<(usize, Vec<f64>)> {
    let n = nodes.len();
    if n < 2 || value < nodes[0] || value > nodes[n - 1] {
        return None;
    }
    let k = nodes.partition_point(|a| *a <= value).clamp(1, n - 1) - 1;
    let m = n.min(4);
    let first = k.saturating_sub(1).min(n - m);
    let pts = &nodes[first..first + m];
    let weights = (0..m)
        .map(|r| {
            (0..m)
                .filter(|&c| c != r)
                .map(|c| (value - pts[c]) / (pts[r] - pts[c]))
                .product()
        })
        .collect();
    Some((first, weights))
}
