//! The PDE route (MODEL.md §8): the stationary response PDF by cell-to-cell mapping of an SDOF
//! or a tower mode, under white forcing with any force law or AR(1)-correlated forcing, or the
//! density's evolution in time; on a tower, its sections by level crossing.

use std::time::Instant;

use serde::Serialize;
use utoipa::ToSchema;

use super::documents::{Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::error::{Part, Size, StudyError};
use super::load::{ForceSettings, Load};
use super::sections::pde::{pde_rotor_sections, pde_sections, Density};
use super::sections::{
    ExtremesDocument, SectionDocument, SectionPlan, SectionsOutcome, SectionsSettings,
};
use super::turbine::{PdeRotorSettings, TowerWithRna, TurbineOnTower};
use super::Needs;
use crate::model::structure::{Structure, StructureSettings, TowerModel};
use crate::observe::Observer;
use crate::pde::engine::{
    default_cells, memory_estimate, plan, GridSpec, Plan, Problem, Scheme, Solution, SolveOptions,
    SolverSettings, TransientSpec, WarmStart,
};
use crate::pde::grid::Axis;
use crate::pde::solver::Convergence;
use crate::pde::stats::{exceedance, moments, quantile, shape};

/// Most cell-steps (state cells × steps) of a transient.
pub const MAX_TRANSIENT_WORK: f64 = 5e10;
/// Most (cell, noise) pairs the simple AR(1) scheme maps per step.
pub const MAX_SIMPLE_AR1_PAIRS: u128 = 2_000_000_000;

/// A PDE problem.
#[derive(Debug, Clone)]
pub struct PdeProblem {
    pub structure: Structure,
    /// A sampled load: white (any law) or AR(1).
    pub load: Load,
    pub time_step_s: f64,
    pub scheme: Scheme,
    /// Cells; any part left out is chosen from the exact moments.
    pub grid: GridSpec,
    pub options: SolveOptions,
    /// The density's evolution in time instead of the stationary one.
    pub transient: Option<TransientSpec>,
    /// Sections of the solved mode (a tower).
    pub sections: Option<SectionPlan>,
    /// The turbine on the tower (`aerodynamics: rotor`): the solved RNA mode with the rotor's
    /// damping under its thrust's fitted AR(1), its sections the RNA mode's.
    pub rotor: Option<TurbineOnTower>,
}

/// Where a PDE's sections come from: the thesis' tower mode, or the RNA mode with the
/// turbine's static response.
enum PdeSections {
    Tower(SectionPlan, TowerModel, usize),
    Rotor(SectionPlan, Box<TowerWithRna>, Vec<f64>),
}

impl PdeSections {
    fn plan(&self) -> &SectionPlan {
        match self {
            PdeSections::Tower(p, ..) | PdeSections::Rotor(p, ..) => p,
        }
    }
}

/// A PDE problem with its load on the grid, sized: ready to solve.
pub struct PdeStudy {
    plan: Plan,
    sections: Option<PdeSections>,
    warnings: Vec<String>,
    structure: StructureSettings,
    force: ForceSettings,
    rotor: Option<PdeRotorSettings>,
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

/// Exact discrete-time moments of the same linear system under the force law itself.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeAnalytic {
    pub method: String,
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
}

/// The grids of a PDE outcome.
#[derive(Debug, Clone, Serialize)]
pub struct PdeGridSettings {
    pub x: Axis,
    pub v: Axis,
    pub force: Axis,
    pub noise: Option<Axis>,
    pub state_cells: usize,
}

/// The oscillator the density is of.
#[derive(Debug, Clone, Serialize)]
pub struct OutputOscillator {
    pub mass_kg: f64,
    pub damping_kg_per_s: f64,
    pub stiffness_n_per_m: f64,
}

/// What produced a PDE outcome.
#[derive(Debug, Clone, Serialize)]
pub struct PdeSettings {
    pub sections: Option<SectionsSettings>,
    pub structure: StructureSettings,
    pub scheme: Scheme,
    pub time_step_s: f64,
    pub force: ForceSettings,
    pub grid: PdeGridSettings,
    pub oscillator_in_output_coordinate: OutputOscillator,
    pub solver: SolverSettings,
    pub warm_start: WarmStart,
    /// `rotor` or `thesis`.
    pub aerodynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<PdeRotorSettings>,
}

/// The outcome of a PDE problem.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PdeOutcome {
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
    pub analytic: PdeAnalytic,
    /// How the white force law (or, for AR(1), the innovations' law) sits on its axis.
    pub input_law: InputLawDocument,
    /// The transient, when one was asked for (the other fields then describe the density at
    /// its last time).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transient: Option<TransientDocument>,
    /// Section stresses of the solved mode with level-crossing fatigue, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<SectionDocument>>,
    /// The maximum of the top displacement from the joint PDF's up-crossing rates (Poisson).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extremes: Option<ExtremesDocument>,
    pub warnings: Vec<String>,
    /// The structure, force law, grids and solver that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: PdeSettings,
}

fn over_budget(state: u128, bytes: u128, budget: u64) -> StudyError {
    StudyError::Limit {
        size: Size::Cells,
        message: format!(
            "{state} state cells with this solver need {} MiB, over the memory budget of {} MiB; use fewer cells or solver `power`",
            bytes >> 20,
            budget >> 20
        ),
        limit: budget as f64,
        requested: bytes as f64,
    }
}

fn density_document(axis: &Axis, probabilities: &[f64]) -> Vec<f64> {
    let h = axis.spacing();
    probabilities.iter().map(|p| p.max(0.0) / h).collect()
}

/// The force axis's default cells under the rotor's AR(1) of coefficient `phi`: ±5σ_F in
/// cells of about 3⅓ innovations (σ_Z = σ_F √(1 − φ²)), odd, 41 to 161. Five innovations a
/// cell (45 cells at φ = 0.999) left 1.1e-3 of the density on the frame at 8 m/s; 3⅓ (67
/// cells) holds it.
pub fn rotor_force_cells(phi: f64) -> usize {
    let cells = (3.0 / (1.0 - phi * phi).max(1e-12).sqrt()).ceil() as usize;
    (cells | 1).clamp(41, 161)
}

impl PdeProblem {
    /// Memory of the grid from its cell counts alone (before anything is analysed).
    pub fn rough_needs(&self) -> Needs {
        let (state, bytes) =
            memory_estimate(self.load.is_ar1(), self.scheme, &self.grid, &self.options);
        Needs {
            memory_bytes: bytes,
            work: state,
        }
    }

    /// Sizes the problem against `memory_budget_bytes` from its cell counts first, then puts
    /// the load's law on its axis (a grid that leaves out too much of it is refused here) and
    /// sizes the plan: nothing is queued that would not fit.
    pub fn prepare(mut self, memory_budget_bytes: u64) -> Result<PdeStudy, StudyError> {
        // The turbine: its case becomes the PDE's oscillator and AR(1) force.
        let mut rotor = None;
        let mut rotor_sections = None;
        if let Some(t) = self.rotor.take() {
            let (Structure::Tower { model, mode }, Some(wind)) =
                (&self.structure, self.load.wind())
            else {
                return Err(StudyError::invalid(
                    Part::Load,
                    "the rotor needs a tower and a wind load",
                ));
            };
            let point = self.structure.modal()?;
            let point_hz =
                point.oscillator.natural_frequency_rad_per_s() / (2.0 * std::f64::consts::PI);
            let tower = t.tower(model, *mode)?;
            let case = t.case(&tower, wind)?;
            let eq = case.pde_equivalent(&tower, self.time_step_s)?;
            let settings = StructureSettings::Tower {
                tower: model.clone(),
                mode: *mode,
                frequency_hz: tower.solved().frequency_hz,
            };
            rotor = Some((settings, case.pde_settings(&tower, &t, &eq, point_hz)));
            if let Some(plan) = self.sections.take() {
                rotor_sections = Some(PdeSections::Rotor(
                    plan,
                    Box::new(tower.clone()),
                    case.static_response.clone(),
                ));
            }
            // The rotor's thrust is slower than the hub point's (the disk keeps the low
            // frequencies: φ ≈ 0.999 at Δt 0.05 s against the thesis' 0.997): the force axis's
            // default cells from φ, a cell about five innovations wide, where the AR(1)
            // default's 41 cells let 6–10 m/s reach the frame.
            if self.grid.force.cells.is_none() {
                self.grid.force.cells = Some(rotor_force_cells(eq.ar1.phi));
            }
            self.structure = Structure::Sdof(eq.oscillator);
            self.load = Load::Ar1 {
                mean_n: eq.mean_force_n,
                phi: eq.ar1.phi,
                noise_std_n: eq.ar1.noise_std,
            };
        }
        let rough = self.rough_needs();
        if rough.memory_bytes > u128::from(memory_budget_bytes) {
            return Err(over_budget(
                rough.work,
                rough.memory_bytes,
                memory_budget_bytes,
            ));
        }
        let ar1 = self.load.is_ar1();
        if self.scheme == Scheme::Simple && ar1 {
            let (.., dz) = default_cells(true);
            let work = rough.work * self.grid.noise.cells.unwrap_or(dz) as u128;
            if work > MAX_SIMPLE_AR1_PAIRS {
                return Err(StudyError::Limit {
                    size: Size::Cells,
                    message: format!("the simple AR(1) scheme maps {work} (cell, noise) pairs per step, over the limit of 2e9"),
                    limit: MAX_SIMPLE_AR1_PAIRS as f64,
                    requested: work as f64,
                });
            }
        }
        let system = self.structure.modal()?;
        let at_top = self.load.acts_at_top();
        let oscillator = system.in_output_coordinate(at_top).ok_or_else(|| {
            StudyError::invalid(
                Part::Mode,
                "the top of this mode moves against the drag load's modal force (φ_top < 0): use mode 1 or an SDOF",
            )
        })?;
        let sampled = self
            .load
            .sampled(&system, self.structure.mode(), self.time_step_s)?;
        let (force, force_settings) = sampled.law().ok_or_else(|| {
            StudyError::invalid(
                Part::Load,
                "the PDE needs a sampled force: `white` or `ar1`",
            )
        })?;
        let plan = plan(Problem {
            oscillator,
            time_step_s: self.time_step_s,
            force,
            scheme: self.scheme,
            grid: self.grid,
            options: self.options,
            transient: self.transient,
        })?;
        if let Some(t) = &plan.problem().transient {
            let steps = t.steps.last().copied().unwrap_or(0) as f64;
            let work = steps * plan.grid.len() as f64;
            if work > MAX_TRANSIENT_WORK {
                return Err(StudyError::Limit {
                    size: Size::TransientWork,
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
        if bytes > u128::from(memory_budget_bytes) {
            return Err(over_budget(
                plan.grid.len() as u128,
                bytes,
                memory_budget_bytes,
            ));
        }
        let sections = match (self.sections, &self.structure) {
            (Some(p), Structure::Tower { model, mode }) => {
                Some(PdeSections::Tower(p, model.clone(), *mode))
            }
            _ => rotor_sections,
        };
        let (structure, rotor) = match rotor {
            Some((s, r)) => (s, Some(r)),
            None => (system.settings, None),
        };
        Ok(PdeStudy {
            plan,
            sections,
            warnings: system.warnings,
            structure,
            force: force_settings,
            rotor,
        })
    }
}

impl PdeStudy {
    /// What the solve holds and the grid it steps.
    pub fn needs(&self) -> Needs {
        Needs {
            memory_bytes: self.plan.memory_bytes(),
            work: self.plan.grid.len() as u128,
        }
    }

    /// The transient's steps and their document, or the stationary solve.
    fn run(
        &self,
        observer: &dyn Observer,
        warnings: &mut Vec<String>,
    ) -> Result<(Solution, Option<TransientDocument>), StudyError> {
        let plan = &self.plan;
        if plan.problem().transient.is_none() {
            return Ok((plan.solve(observer)?, None));
        }
        let (snapshots, last_p) = plan.evolve(observer)?;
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
            doc.out_of_domain_probability.push(frame_share(frame));
        }
        // The last time is checked with the stationary results; an earlier crowded frame is
        // named here.
        if let Some(snap) = snapshots[..snapshots.len() - 1]
            .iter()
            .find(|s| s.edge_mass.iter().any(|m| *m > 1e-6))
        {
            warnings.push(format!(
                "at t = {} s the grid's edge cells hold {:.2e} of the probability (above 1e-6): what crosses an edge is held there, which biases σ and the tails at that time; widen the grid",
                (snap.step as f64 * dt * 1e9).round() / 1e9,
                frame_share(snap.frame_fraction)
            ));
        }
        let last = snapshots.last().expect("at least one time");
        let solution = Solution {
            p: last_p,
            convergence: Convergence::settled(last.step, 0.0, true, Vec::new()),
            solver: "transient (time stepping)".into(),
            levels: Vec::new(),
        };
        Ok((solution, Some(doc)))
    }

    /// Solves: the stationary density (or the transient), its marginals, moments, tails and
    /// rates, the sections of the solved mode.
    pub fn solve(
        &self,
        observer: &dyn Observer,
    ) -> Result<(PdeOutcome, Option<SectionsOutcome>), StudyError> {
        let t0 = Instant::now();
        let plan = &self.plan;
        let mut warnings = self.warnings.clone();
        warnings.extend(plan.warnings.iter().cloned());
        let tolerance = plan.config.tolerance;
        let (solution, transient) = self.run(observer, &mut warnings)?;
        let convergence = &solution.convergence;
        if !convergence.converged {
            warnings.push(format!(
                "not converged after {} iterations: residual {:.3e} above the tolerance {:.1e}",
                convergence.iterations, convergence.residual, tolerance
            ));
        }
        observer.report(0.97, "assembling results");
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
        self.warn_crowded_edges(p, frame_fraction, &mut warnings);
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
        let sections = match &self.sections {
            Some(PdeSections::Tower(section_plan, model, mode)) => {
                let analysis = model.analyse()?;
                let density_x = density_document(&grid.x, &px);
                Some(pde_sections(
                    model,
                    &analysis,
                    section_plan,
                    *mode,
                    &xs,
                    &density_x,
                    &rates,
                    mx,
                    sx,
                )?)
            }
            Some(PdeSections::Rotor(section_plan, tower, static_response)) => {
                let density_x = density_document(&grid.x, &px);
                Some(pde_rotor_sections(
                    tower,
                    static_response,
                    section_plan,
                    &Density {
                        x_m: &xs,
                        density_per_m: &density_x,
                        rates_per_s: &rates,
                        mean_m: mx,
                        std_m: sx,
                    },
                ))
            }
            None => None,
        };
        let convergence = ConvergenceDocument {
            iterations: convergence.iterations,
            converged: convergence.converged,
            residual: convergence.residual,
            residual_history: convergence.residual_history.clone(),
            termination: if transient.is_some() {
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
        };
        let outcome = PdeOutcome {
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
            convergence,
            out_of_domain_probability: frame_share(frame_fraction),
            negative_probability: negative,
            analytic: PdeAnalytic {
                method: "exact discrete-time (zero-order-hold) mean and σ of the same linear system under the force law itself (discrete Lyapunov equation); the PDF is Gaussian only for Gaussian forcing".into(),
                mean_m: plan.exact_mean[0],
                std_m: plan.exact_cov[(0, 0)].sqrt(),
                std_m_per_s: plan.exact_cov[(1, 1)].sqrt(),
            },
            input_law: self.input_law(),
            transient,
            extremes: sections.as_ref().map(|o| o.top.extremes.clone()),
            sections: sections
                .as_ref()
                .map(|o| o.sections.iter().map(|s| s.document.clone()).collect()),
            warnings,
            settings: self.settings(),
        };
        observer.report(1.0, "done");
        Ok((outcome, sections))
    }

    /// The state grid's frame, like an input law's axis: a warning above 1e-6 (the solve fails
    /// above 1e-3 of the interior).
    fn warn_crowded_edges(&self, p: &[f64], frame_fraction: f64, warnings: &mut Vec<String>) {
        let edges = self.plan.grid.edge_mass(p);
        let crowded: Vec<&str> = ["x", "v", "force"]
            .iter()
            .zip(edges)
            .filter(|(_, m)| *m > 1e-6)
            .map(|(name, _)| *name)
            .collect();
        if !crowded.is_empty() {
            let several = crowded.len() > 1;
            warnings.push(format!(
                "the grid's edge cells hold {:.2e} of the probability (above 1e-6), on the {} {}: what crosses an edge is held there, which biases σ and the tails; widen {}",
                frame_share(frame_fraction),
                crowded.join(", "),
                if several { "axes" } else { "axis" },
                if several { "those axes" } else { "that axis" }
            ));
        }
    }

    fn input_law(&self) -> InputLawDocument {
        let law = &self.plan.law_on_grid;
        InputLawDocument {
            axis: if self.plan.grid.f.is_some() {
                "noise"
            } else {
                "force"
            }
            .into(),
            min_n: law.axis.min,
            max_n: law.axis.max,
            cells: law.axis.cells,
            probability_on_grid: law.probability_on_grid,
            mean_n: law.mean,
            std_n: law.std,
            grid_mean_n: law.grid_mean,
            grid_std_n: law.grid_std,
            discretisation: law.discretisation.into(),
        }
    }

    fn settings(&self) -> PdeSettings {
        let plan = &self.plan;
        let problem = plan.problem();
        let (grid, law) = (plan.grid, &plan.law_on_grid);
        let eq = problem.oscillator;
        PdeSettings {
            sections: self.sections.as_ref().map(|s| s.plan().settings()),
            structure: self.structure.clone(),
            aerodynamics: if self.rotor.is_some() {
                "rotor"
            } else {
                "thesis"
            },
            rotor: self.rotor.clone(),
            scheme: problem.scheme,
            time_step_s: problem.time_step_s,
            force: self.force.clone(),
            grid: PdeGridSettings {
                x: grid.x,
                v: grid.v,
                force: grid.f.unwrap_or(law.axis),
                noise: grid.f.map(|_| law.axis),
                state_cells: grid.len(),
            },
            oscillator_in_output_coordinate: OutputOscillator {
                mass_kg: eq.mass_kg,
                damping_kg_per_s: eq.damping_kg_per_s,
                stiffness_n_per_m: eq.stiffness_n_per_m,
            },
            solver: plan.solver_settings(),
            warm_start: problem.options.warm_start,
        }
    }
}

/// The share of the probability on the frame from the frame-to-interior ratio: 1 when the
/// interior is empty (an infinite ratio), so a start on the edge reads as all of it out.
fn frame_share(frame_to_interior: f64) -> f64 {
    if frame_to_interior.is_infinite() {
        1.0
    } else {
        frame_to_interior / (1.0 + frame_to_interior)
    }
}

#[cfg(test)]
mod tests {
    use super::frame_share;

    #[test]
    fn the_frame_share_is_the_frame_over_the_whole_and_one_when_the_interior_is_empty() {
        // frame 1, interior 3: a quarter of the whole.
        assert!((frame_share(1.0 / 3.0) - 0.25).abs() < 1e-15);
        assert_eq!(frame_share(0.0), 0.0);
        assert_eq!(frame_share(f64::INFINITY), 1.0);
    }
}
