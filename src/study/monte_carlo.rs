//! The Monte Carlo route (MODEL.md §9): the force synthesised from the load, the SDOF or tower
//! mode integrated exactly (ZOH) or the full tower by Newmark, realisations in parallel on
//! their own random streams; sample statistics of the top, and on a tower the sections of the
//! superposed modes from their simulated coordinates.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::documents::{Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::error::{Part, Size, StudyError};
use super::load::{Load, SampledLoad};
use super::sections::monte_carlo::{monte_carlo_sections, ModalRecord};
use super::sections::{
    ExtremesDocument, SectionDocument, SectionPlan, SectionsOutcome, SectionsSettings,
};
use super::Needs;
use crate::model::analytic::{discrete_time_moments, response_moments, ModalLoad};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::structure::{ModalSystem, Structure, StructureSettings, TowerAnalysis};
use crate::montecarlo::estimators::{self, Moments};
use crate::montecarlo::integrate::{zoh, zoh_observed, Newmark, Response};
use crate::montecarlo::stream;
use crate::observe::{Observer, Shares};
use crate::pde::grid::Axis;

/// Most time steps of all realisations together (the samples are kept for the estimators).
pub const MAX_TOTAL_STEPS: f64 = 2e7;

/// Most Runge–Kutta steps of the turbine in the loop, all realisations together: the records'
/// steps times [`crate::rotor::simulate::substeps_for`] the stiffest simulated mode (about
/// 0.5 µs each on one core with three modes: 100 s).
pub const MAX_TURBINE_RK_STEPS: f64 = 2e8;

/// How the structure is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Integration {
    /// The exact zero-order-hold map of the SDOF or of tower mode j (default).
    #[default]
    ModalZoh,
    /// Newmark average acceleration of the full lumped-mass tower, modal damping in every mode.
    MdofNewmark,
}

/// The estimators' grids and windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimators {
    /// Points of the marginal PDFs.
    pub grid_points: usize,
    /// Points per axis of the joint histogram.
    pub joint_points: usize,
    /// Half-width of the grids in sample standard deviations.
    pub std_range: f64,
    /// Welch segment, samples.
    pub segment: usize,
    /// Largest autocovariance lag, samples.
    pub max_lag: usize,
}

/// A Monte Carlo problem.
#[derive(Debug, Clone)]
pub struct MonteCarloProblem {
    pub structure: Structure,
    pub load: Load,
    pub time_step_s: f64,
    /// Steps per realisation, the transient included.
    pub steps: usize,
    /// Steps of the transient, discarded.
    pub skip: usize,
    pub seed: u64,
    pub realisations: usize,
    pub integration: Integration,
    pub estimators: Estimators,
    /// Sections of the superposed modes (a tower, `modal-zoh`).
    pub sections: Option<SectionPlan>,
    /// The turbine in the loop instead of the thesis' thrust model (`aerodynamics: rotor`): the
    /// solved RNA mode and the sections' other modes coupled through the hub, the rotor's
    /// quasi-steady loads at the relative wind, its speed and pitch integrated with the
    /// controller.
    pub rotor: Option<super::turbine::TurbineOnTower>,
    /// Why the thesis' model ran where the rotor was the default (a warning of the outcome).
    pub aerodynamics_note: Option<String>,
}

/// Sample statistics beyond mean and σ.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ShapeDocument {
    pub skewness: f64,
    pub excess_kurtosis: f64,
    /// Integrated autocorrelation time of the displacement, in samples.
    pub correlation_time_samples: f64,
    /// Samples over the correlation time: the size the intervals are based on.
    pub effective_samples: f64,
}

/// Tail probabilities with 95 % Wilson intervals on the effective sample size.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TailDocument {
    pub levels_m: Vec<f64>,
    pub exceedance_probability: Vec<f64>,
    pub ci_low: Vec<f64>,
    pub ci_high: Vec<f64>,
    /// The 10⁻³ and 1 − 10⁻³ sample quantiles.
    pub quantile_0_001_m: f64,
    pub quantile_0_999_m: f64,
}

/// Welch PSDs (one-sided, per rad/s).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PsdDocument {
    pub omega_rad_per_s: Vec<f64>,
    /// N²·s/rad.
    pub force: Vec<f64>,
    /// m²·s/rad.
    pub displacement: Vec<f64>,
}

/// Autocovariances at lags k·Δt.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct AutocovarianceDocument {
    pub lag_s: Vec<f64>,
    pub force_n2: Vec<f64>,
    pub displacement_m2: Vec<f64>,
}

/// Counted up-crossing rates.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CountedUpcrossing {
    pub levels_m: Vec<f64>,
    pub rate_per_s: Vec<f64>,
}

/// Mean and σ of a reference answer.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ReferenceMoments {
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
}

/// The analytic answer to the same force, where there is one.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum McAnalytic {
    /// Gaussian forces: the spectral and the exact discrete-time moments.
    Gaussian {
        spectral: ReferenceMoments,
        discrete_time: Option<ReferenceMoments>,
    },
    /// Drag along the tower: the mean, and where to compare the rest.
    Drag { gaussian_equivalent: DragEquivalent },
    /// The full tower.
    FullTower { note: String },
    /// The turbine: the linearised, closed-loop frequency-domain answer of the `analytic` route
    /// to the same wind.
    Rotor {
        linearised: ReferenceMoments,
        /// The same linearised turbine on the frequencies the records hold (k/(n Δt), k ≥ 1):
        /// what the records' σ estimates when the turbine is linear; `linearised` adds the
        /// effective wind's variance slower than the record, which no record holds.
        on_the_records_frequencies: ReferenceMoments,
        /// The share of the effective wind's variance on the records' frequencies (what the
        /// synthesised wind holds; the rest is slower than a record or above Nyquist).
        wind_variance_held: f64,
        note: String,
    },
}

/// The drag load's static mean response.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct DragEquivalent {
    pub mean_m: f64,
    pub note: String,
}

/// What produced a Monte Carlo outcome.
#[derive(Debug, Clone, Serialize)]
pub struct MonteCarloSettings {
    /// `thesis` or `rotor`.
    pub aerodynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<super::analytic::RotorSettings>,
    pub sections: Option<SectionsSettings>,
    pub structure: StructureSettings,
    pub time_step_s: f64,
    pub steps_per_realisation: usize,
    pub transient_steps: usize,
    pub realisations: usize,
    pub seed: u64,
    pub integration: Integration,
    pub psd_segment_samples: usize,
    pub random_stream: &'static str,
    pub pdf: &'static str,
}

/// The outcome of a Monte Carlo problem.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct MonteCarloOutcome {
    /// Kernel density estimate (Gaussian kernel, Silverman bandwidth) in `pdf`.
    pub displacement: Displacement,
    pub velocity: Velocity,
    /// Joint histogram.
    pub joint_pdf: JointPdf,
    pub samples: usize,
    /// Histogram of the displacement on the same grid.
    pub displacement_histogram: DisplacementPdf,
    pub shape: ShapeDocument,
    pub tail: TailDocument,
    pub upcrossing: CountedUpcrossing,
    pub psd: PsdDocument,
    pub autocovariance: AutocovarianceDocument,
    /// The analytic answer to the same force where there is one.
    pub analytic: McAnalytic,
    /// Section stresses (rainflow, block maxima) of the superposed `modes`, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<SectionDocument>>,
    /// Block maxima of the top displacement of the superposed modes (with `sections`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extremes: Option<ExtremesDocument>,
    /// With the rotor: its speed, pitch, power and thrust over the records, the top's σ per
    /// realisation and its standard error, the model's limits hit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turbine: Option<super::turbine_records::TurbineRecordSummary>,
    pub warnings: Vec<String>,
    /// The records, integration and random streams that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: MonteCarloSettings,
}

enum Integrator {
    Modal(Oscillator),
    Full(Box<Newmark>),
}

/// One realisation: the kept force, the response, the section modes' coordinates.
type Realisation = (Vec<f64>, Response, ModalRecord);

impl MonteCarloProblem {
    /// Time steps of all realisations together.
    pub fn total_steps(&self) -> f64 {
        (self.steps * self.realisations) as f64
    }

    /// What the records hold at once — force, displacement and velocity of every step kept;
    /// with sections, each superposed mode's η, η̇, η̈ and one section's σ, σ̇, σ̈ and pooled σ —
    /// and the steps.
    pub fn needs(&self) -> Needs {
        let kept = ((self.steps - self.skip) * self.realisations) as u128;
        // The rotor's records add η, η̇, η̈, thrust, speed, pitch, power and torque, and η, η̇,
        // η̈ of each mode simulated beside the solved one (at most the plan's modes).
        let rotor = match (&self.rotor, &self.sections) {
            (None, _) => 0,
            (Some(_), None) => 8,
            (Some(_), Some(p)) => 8 + 3 * p.modes.len() as u128,
        };
        let per_step =
            3 + rotor + self.sections.as_ref().map_or(0, |p| 3 * p.modes.len() + 4) as u128;
        Needs {
            memory_bytes: 8 * kept * per_step,
            work: (self.steps * self.realisations) as u128,
        }
    }

    /// The turbine in the loop's Runge–Kutta steps, all realisations, and the stiffest mode it
    /// simulates (1-based, Hz); `None` without the rotor or off a tower. Solves the RNA tower's
    /// modes (milliseconds).
    pub fn turbine_rk_steps(&self) -> Result<Option<(f64, usize, f64)>, StudyError> {
        let (Some(r), Structure::Tower { model, mode }) = (&self.rotor, &self.structure) else {
            return Ok(None);
        };
        let tower = r.tower(model, *mode)?;
        let coupled = super::turbine_records::coupled_modes(&tower, self.sections.as_ref());
        let (index, f) = std::iter::once(tower.mode)
            .chain(coupled)
            .map(|i| (i, tower.modes.modes[i].frequency_hz))
            .fold((tower.mode, 0.0), |a, b| if b.1 > a.1 { b } else { a });
        let substeps =
            crate::rotor::simulate::substeps_for(2.0 * std::f64::consts::PI * f, self.time_step_s);
        let total = (self.steps * self.realisations) as f64 * substeps as f64;
        Ok(Some((total, index + 1, f)))
    }

    /// Refuses records over the step limit or `memory_budget_bytes`, and the turbine in the
    /// loop over [`MAX_TURBINE_RK_STEPS`], with the limit named.
    pub fn check_size(&self, memory_budget_bytes: u64) -> Result<(), StudyError> {
        if let Some((total, mode, f)) = self.turbine_rk_steps()? {
            if total > MAX_TURBINE_RK_STEPS {
                return Err(StudyError::Limit {
                    size: Size::Steps,
                    message: format!(
                        "the turbine in the loop would take {total:e} Runge–Kutta steps ({} realisation(s) of {} steps, each cut for mode {mode} at {f:.1} Hz), over the limit of {MAX_TURBINE_RK_STEPS:e}: leave the stiff modes out of structure.modes, or shorten the records",
                        self.realisations, self.steps
                    ),
                    limit: MAX_TURBINE_RK_STEPS,
                    requested: total,
                });
            }
        }
        let needs = self.needs();
        let budget = u128::from(memory_budget_bytes);
        if needs.memory_bytes > budget {
            let gib = |b: f64| b / (1u64 << 30) as f64;
            return Err(StudyError::Limit {
                size: Size::Records,
                message: format!(
                    "{} realisation(s) of {} kept steps{} would hold {:.2} GiB of samples, over the memory budget of {:.2} GiB: shorten the records, use fewer realisations or modes",
                    self.realisations,
                    self.steps - self.skip,
                    self.sections.as_ref().map_or(String::new(), |p| format!(" with {} superposed mode(s)", p.modes.len())),
                    gib(needs.memory_bytes as f64),
                    gib(budget as f64)
                ),
                limit: budget as f64,
                requested: needs.memory_bytes as f64,
            });
        }
        Ok(())
    }

    /// Whether it finishes within a fraction of a second.
    pub fn is_quick(&self) -> bool {
        // The rotor's first run tabulates its BEM (seconds): never inline.
        (self.steps * self.realisations) < 500_000
            && self.integration == Integration::ModalZoh
            && self.rotor.is_none()
    }

    fn integrator(
        &self,
        system: &ModalSystem,
        eq: Oscillator,
        warnings: &mut Vec<String>,
    ) -> Result<Integrator, StudyError> {
        Ok(match (self.integration, &system.analysis) {
            (Integration::ModalZoh, _) => Integrator::Modal(eq),
            (Integration::MdofNewmark, Some(an)) => {
                let shapes: Vec<Vec<f64>> =
                    an.modal.modes.iter().map(|m| m.shape.clone()).collect();
                let omegas: Vec<f64> = an
                    .modal
                    .modes
                    .iter()
                    .map(|m| m.angular_frequency_rad_per_s)
                    .collect();
                if shapes.len() < an.lumped.n_dofs() {
                    warnings.push(
                        "some eigenvalues were not physical: their modes get no damping".into(),
                    );
                }
                Integrator::Full(Box::new(Newmark::new(
                    &an.lumped.lumped_masses_kg,
                    an.stiffness.clone(),
                    &shapes,
                    &omegas,
                    self.structure
                        .tower()
                        .map_or(0.0, |t| t.params.damping_ratio),
                    self.time_step_s,
                )?))
            }
            (Integration::MdofNewmark, None) => {
                return Err(StudyError::invalid(
                    Part::Structure,
                    "mdof-newmark needs a tower",
                ))
            }
        })
    }

    /// The section modes: each mode's equation and the factor of the simulated force in its
    /// modal force (φ_top for a top force, 1 for drag's modal force); a warning for a mode
    /// sampled fewer than four times per period (rainflow and block maxima miss its peaks).
    fn section_modes(
        &self,
        analysis: &TowerAnalysis,
        plan: &SectionPlan,
        at_top: bool,
        warnings: &mut Vec<String>,
    ) -> Result<Vec<(Oscillator, f64)>, StudyError> {
        let dt = self.time_step_s;
        let mut modes = Vec::with_capacity(plan.modes.len());
        for m in &plan.modes {
            let mode = analysis.mode(*m)?;
            modes.push((
                analysis.oscillator(*m)?,
                if at_top { mode.top() } else { 1.0 },
            ));
        }
        for m in &plan.modes {
            let f = analysis.mode(*m)?.frequency_hz;
            if f * dt > 0.25 {
                warnings.push(format!(
                    "mode {m} ({f:.2} Hz) is sampled {:.1} times per period at Δt = {dt} s: rainflow and block maxima miss part of its peaks; use time_step_s ≤ {:.3} s",
                    1.0 / (f * dt),
                    0.25 / f
                ));
            }
        }
        Ok(modes)
    }

    /// Runs every realisation in parallel, each a share of the progress.
    fn realisations(
        &self,
        load: &SampledLoad,
        integrator: &Integrator,
        section_modes: &[(Oscillator, f64)],
        observer: &dyn Observer,
    ) -> Result<Vec<Realisation>, StudyError> {
        let total = self.realisations;
        let shares = Shares::new(observer, 0.9, total);
        let (dt, skip) = (self.time_step_s, self.skip);
        let one = |r: usize| -> Option<Realisation> {
            if observer.is_cancelled() {
                return None;
            }
            let mut rng = stream(self.seed, r as u64);
            let forces = load.synthesise(&mut rng, self.steps);
            let part = shares.part(format!("realisation {} of {total}", r + 1));
            let response = match integrator {
                Integrator::Modal(o) => zoh_observed(o, dt, &forces, skip, &part).ok()?,
                Integrator::Full(nm) => nm.run(&forces, skip, &part).ok()?,
            };
            shares.finish(|_| format!("realisation {} of {total} done", r + 1));
            let record = modal_record(section_modes, &forces, dt, skip);
            Some((forces[skip..].to_vec(), response, record))
        };
        let runs: Vec<Option<Realisation>> = (0..total).into_par_iter().map(one).collect();
        if observer.is_cancelled() || runs.iter().any(Option::is_none) {
            return Err(StudyError::Cancelled);
        }
        Ok(runs.into_iter().flatten().collect())
    }

    /// Solves the problem: the outcome and, when sections were asked for, their typed outcome.
    pub fn solve(
        &self,
        observer: &dyn Observer,
    ) -> Result<(MonteCarloOutcome, Option<SectionsOutcome>), StudyError> {
        observer.report(0.0, "structure");
        let system = self.structure.modal()?;
        if let Some(r) = &self.rotor {
            return self.solve_rotor(r, &system, observer);
        }
        let mut warnings = system.warnings.clone();
        warnings.extend(self.aerodynamics_note.iter().cloned());
        let at_top = self.load.acts_at_top();
        let eq = match system.in_output_coordinate(at_top) {
            Some(eq) => eq,
            None if self.integration == Integration::ModalZoh => {
                return Err(StudyError::invalid(
                    Part::Mode,
                    "the top of this mode moves against the drag load's modal force (φ_top < 0): use mode 1",
                ))
            }
            None => system.oscillator,
        };
        let load = self
            .load
            .sampled(&system, self.structure.mode(), self.time_step_s)?;
        let integrator = self.integrator(&system, eq, &mut warnings)?;
        let section_model = match (&self.sections, &self.structure, &system.analysis) {
            (Some(plan), Structure::Tower { model, .. }, Some(an)) => Some((plan, model, an)),
            _ => None,
        };
        let section_modes = match &section_model {
            Some((plan, _, an)) => self.section_modes(an, plan, at_top, &mut warnings)?,
            None => Vec::new(),
        };
        let runs = self.realisations(&load, &integrator, &section_modes, observer)?;
        observer.report(0.92, "estimating");
        let (runs, records): (Vec<(Vec<f64>, Response)>, Vec<ModalRecord>) =
            runs.into_iter().map(|(f, r, m)| ((f, r), m)).unzip();
        let sections = match section_model {
            Some((plan, model, an)) => {
                observer.report(0.95, "sections");
                let static_force = at_top.then_some(load.mean_n());
                let o = monte_carlo_sections(
                    model,
                    an,
                    plan,
                    &records,
                    self.time_step_s,
                    static_force,
                    self.estimators.segment,
                )?;
                warnings.extend(o.warnings.iter().cloned());
                Some(o)
            }
            None => None,
        };
        drop(records);
        let analytic = self.analytic(&load, eq)?;
        let outcome = self.estimate(
            &runs,
            analytic,
            sections.as_ref(),
            warnings,
            system.settings,
        );
        observer.report(1.0, "done");
        Ok((outcome, sections))
    }

    /// The turbine in the loop on the solved RNA mode (and the sections' others, coupled): the
    /// linearised case for its steady state and the analytic reference, the records, their
    /// estimators and sections.
    fn solve_rotor(
        &self,
        r: &super::turbine::TurbineOnTower,
        system: &ModalSystem,
        observer: &dyn Observer,
    ) -> Result<(MonteCarloOutcome, Option<SectionsOutcome>), StudyError> {
        use super::turbine_records::{
            coupled_modes, record_sections, rotor_table, simulate_case, summarise,
        };
        let wind = self
            .load
            .wind()
            .ok_or_else(|| StudyError::invalid(Part::Load, "the rotor needs a wind load"))?;
        let Structure::Tower { model, mode } = &self.structure else {
            return Err(StudyError::invalid(
                Part::Structure,
                "the rotor stands on a tower",
            ));
        };
        if self.integration != Integration::ModalZoh {
            return Err(StudyError::invalid(
                Part::Structure,
                "the turbine runs on the RNA tower's modes: modal-zoh",
            ));
        }
        observer.report(0.01, "the turbine's steady state and quasi-steady table");
        let tower = r.tower(model, *mode)?;
        let case = r.case(&tower, wind)?;
        let table = rotor_table(&r.turbine, wind.v_ref_m_per_s)?;
        let dt = self.time_step_s;
        let mut warnings = system.warnings.clone();
        let coupled = coupled_modes(&tower, self.sections.as_ref());
        for i in std::iter::once(tower.mode).chain(coupled.iter().copied()) {
            let f = tower.modes.modes[i].frequency_hz;
            if f * dt > 0.25 {
                warnings.push(format!(
                    "mode {} ({f:.2} Hz) is sampled {:.1} times per period at Δt = {dt} s: rainflow and block maxima miss part of its peaks; use time_step_s ≤ {:.3} s",
                    i + 1,
                    1.0 / (f * dt),
                    0.25 / f
                ));
            }
        }
        let (records, substeps) = simulate_case(
            &case,
            r,
            &tower,
            &coupled,
            &table,
            dt,
            self.steps,
            self.skip,
            self.seed,
            self.realisations,
            observer,
        )?;
        observer.report(0.92, "estimating");
        let top = tower.solved().top();
        let mut summary = summarise(&records, top, r.turbine.controller.pitch_min_rad);
        summary.simulated_modes = std::iter::once(tower.mode)
            .chain(coupled.iter().copied())
            .map(|i| i + 1)
            .collect();
        summary.integration_substeps = substeps;
        let total_steps = (self.steps * self.realisations) as f64;
        if summary.off_table_steps > 0 {
            warnings.push(format!(
                "{:.2} % of the steps left the rotor's quasi-steady table (tip-speed ratio or pitch), where its edge values held",
                100.0 * summary.off_table_steps as f64 / total_steps
            ));
        }
        if summary.calm_steps > 0 {
            warnings.push(format!(
                "{:.2} % of the steps saw a relative wind under 0.1 m/s, where the rotor was taken as unloaded",
                100.0 * summary.calm_steps as f64 / total_steps
            ));
        }
        let sections = self.sections.as_ref().map(|plan| {
            observer.report(0.95, "sections");
            record_sections(
                &tower,
                &case,
                plan,
                &coupled,
                &records,
                dt,
                self.estimators.segment,
            )
        });
        if let Some(o) = &sections {
            warnings.extend(o.warnings.iter().cloned());
        }
        let runs: Vec<(Vec<f64>, crate::montecarlo::integrate::Response)> = records
            .into_iter()
            .map(|rec| {
                let response = crate::montecarlo::integrate::Response {
                    displacement_m: rec.eta.iter().map(|e| top * e).collect(),
                    velocity_m_per_s: rec.eta_dot.iter().map(|e| top * e).collect(),
                };
                (rec.thrust_n, response)
            })
            .collect();
        let hub = &case.response;
        let band =
            super::turbine_records::linear_on_the_records_frequencies(&case, dt, self.steps)?;
        if band.wind_variance_held < 0.7 {
            warnings.push(format!(
                "the records hold {:.0} % of the effective wind's variance (the rest is slower than a record of {:.0} s): their σ is below the stationary one; compare with analytic.on_the_records_frequencies, or lengthen duration_s",
                100.0 * band.wind_variance_held,
                self.steps as f64 * dt
            ));
        }
        let analytic = McAnalytic::Rotor {
            linearised: ReferenceMoments {
                mean_m: hub.mean_m,
                std_m: hub.std_m,
                std_m_per_s: hub.std_m_per_s,
            },
            on_the_records_frequencies: ReferenceMoments {
                mean_m: hub.mean_m,
                std_m: band.std_m,
                std_m_per_s: band.std_m_per_s,
            },
            wind_variance_held: band.wind_variance_held,
            note: "linearised: the analytic route's turbine linearised at the steady state with its controller, its stationary σ from 0 Hz; on_the_records_frequencies: the same on the synthesis's frequencies, without the wind slower than a record, which no record holds. The records' nonlinearity (the thrust's curvature, the torque law's and pitch loop's regions, the rate and pitch limits) is what separates them, most near rated".into(),
        };
        let point_mass_hz =
            system.oscillator.natural_frequency_rad_per_s() / (2.0 * std::f64::consts::PI);
        let mut rotor = super::analytic::rotor_settings(r, &case, &tower, point_mass_hz);
        rotor.controller = "baseline (DISCON) in the loop, nonlinear: the generator-speed filter, the torque law's five regions on the filtered speed, gain-scheduled PI pitch with anti-windup, pitch limits and rate limit, the torque's rate limit, once a step; the rotor's quasi-steady C_t and C_q (its BEM tabulated over tip-speed ratio and pitch) at the relative wind V + v − Σ φⱼη̇ⱼ of the simulated modes (turbine.simulated_modes, coupled through the hub); RK4, each step cut into turbine.integration_substeps so that ωh ≤ 0.5 for the stiffest mode";
        let mut outcome = self.estimate(
            &runs,
            analytic,
            sections.as_ref(),
            warnings,
            system.settings.clone(),
        );
        outcome.settings.aerodynamics = "rotor";
        outcome.settings.rotor = Some(rotor);
        outcome.turbine = Some(summary);
        observer.report(1.0, "done");
        Ok((outcome, sections))
    }

    /// The analytic answer to the same force.
    fn analytic(&self, load: &SampledLoad, eq: Oscillator) -> Result<McAnalytic, StudyError> {
        Ok(match (load.spectrum(), self.integration) {
            (Some(spectrum), Integration::ModalZoh) => {
                let modal = ModalLoad {
                    oscillator: eq,
                    participation: 1.0,
                    mean_force_n: load.mean_n(),
                    spectrum,
                };
                let spectral = response_moments(&modal, QuadratureConfig::default())?;
                let discrete = discrete_time_moments(&modal)?;
                McAnalytic::Gaussian {
                    spectral: ReferenceMoments {
                        mean_m: spectral.mean_m,
                        std_m: spectral.std_m,
                        std_m_per_s: spectral.std_m_per_s,
                    },
                    discrete_time: discrete.map(|d| ReferenceMoments {
                        mean_m: d.mean_m,
                        std_m: d.std_m,
                        std_m_per_s: d.std_m_per_s,
                    }),
                }
            }
            (None, Integration::ModalZoh) => McAnalytic::Drag {
                gaussian_equivalent: DragEquivalent {
                    mean_m: load.drag().map_or(f64::NAN, |d| d.mean_n()) / eq.stiffness_n_per_m,
                    note: "tower drag is non-Gaussian: compare with the pde process".into(),
                },
            },
            (_, Integration::MdofNewmark) => McAnalytic::FullTower {
                note: "full tower: compare with the analytic response of mode 1, which dominates"
                    .into(),
            },
        })
    }

    /// The estimators over the pooled records.
    fn estimate(
        &self,
        runs: &[(Vec<f64>, Response)],
        analytic: McAnalytic,
        sections: Option<&SectionsOutcome>,
        warnings: Vec<String>,
        structure: StructureSettings,
    ) -> MonteCarloOutcome {
        let (dt, e) = (self.time_step_s, &self.estimators);
        let x: Vec<f64> = runs
            .iter()
            .flat_map(|r| r.1.displacement_m.iter().copied())
            .collect();
        let v: Vec<f64> = runs
            .iter()
            .flat_map(|r| r.1.velocity_m_per_s.iter().copied())
            .collect();
        let first_force = &runs[0].0;
        let first_x = &runs[0].1.displacement_m;
        let mx: Moments = estimators::moments(&x);
        let mv: Moments = estimators::moments(&v);
        let r = e.std_range;
        let ax = Axis::new(mx.mean - r * mx.std, mx.mean + r * mx.std, e.grid_points);
        let av = Axis::new(mv.mean - r * mv.std, mv.mean + r * mv.std, e.grid_points);
        let (kde_x, _) = estimators::kde(&x, &ax);
        let (kde_v, _) = estimators::kde(&v, &av);
        let (hist_x, _) = estimators::histogram(&x, &ax);
        let jx = Axis::new(ax.min, ax.max, e.joint_points);
        let jv = Axis::new(av.min, av.max, e.joint_points);
        let joint = estimators::joint_histogram(&x, &v, &jx, &jv);
        let acov_x = estimators::autocovariance(first_x, e.max_lag);
        let tau = estimators::correlation_time_of(&acov_x);
        let n_eff = x.len() as f64 / tau;
        let tail = tail(&x, &mx, n_eff);
        let level_axis = Axis::new(ax.min, ax.max, 41);
        let mut rates = vec![0.0; level_axis.cells];
        for r in runs {
            let these = estimators::upcrossing_rates(&r.1.displacement_m, &level_axis, dt);
            rates
                .iter_mut()
                .zip(these)
                .for_each(|(a, b)| *a += b / runs.len() as f64);
        }
        let (omega, psd_f) = estimators::welch_psd(first_force, dt, e.segment);
        let (_, psd_x) = estimators::welch_psd(first_x, dt, e.segment);
        let acov_f = estimators::autocovariance(first_force, e.max_lag);
        MonteCarloOutcome {
            displacement: Displacement {
                mean_m: mx.mean,
                std_m: mx.std,
                pdf: DisplacementPdf {
                    x_m: ax.centres(),
                    density: kde_x,
                },
            },
            velocity: Velocity {
                mean_m_per_s: mv.mean,
                std_m_per_s: mv.std,
                pdf: VelocityPdf {
                    v_m_per_s: av.centres(),
                    density: kde_v,
                },
            },
            joint_pdf: JointPdf {
                x_m: jx.centres(),
                v_m_per_s: jv.centres(),
                density: joint,
            },
            samples: x.len(),
            displacement_histogram: DisplacementPdf {
                x_m: ax.centres(),
                density: hist_x,
            },
            shape: ShapeDocument {
                skewness: mx.skewness,
                excess_kurtosis: mx.kurtosis,
                correlation_time_samples: tau,
                effective_samples: n_eff,
            },
            tail,
            upcrossing: CountedUpcrossing {
                levels_m: level_axis.centres(),
                rate_per_s: rates,
            },
            psd: PsdDocument {
                omega_rad_per_s: omega,
                force: psd_f,
                displacement: psd_x,
            },
            autocovariance: AutocovarianceDocument {
                lag_s: (0..acov_x.len()).map(|k| k as f64 * dt).collect(),
                force_n2: acov_f,
                displacement_m2: acov_x,
            },
            analytic,
            extremes: sections.map(|o| o.top.extremes.clone()),
            sections: sections.map(|o| o.sections.iter().map(|s| s.document.clone()).collect()),
            warnings,
            turbine: None,
            settings: MonteCarloSettings {
                aerodynamics: "thesis",
                rotor: None,
                sections: self.sections.as_ref().map(SectionPlan::settings),
                structure,
                time_step_s: dt,
                steps_per_realisation: self.steps,
                transient_steps: self.skip,
                realisations: self.realisations,
                seed: self.seed,
                integration: self.integration,
                psd_segment_samples: e.segment,
                random_stream: "ChaCha8, seeded by (seed, realisation index)",
                pdf: "Gaussian kernel density, Silverman bandwidth; joint: histogram",
            },
        }
    }
}

/// P(X > μ + kσ) for k = 2, 3, 4 with intervals, and the 10⁻³ quantiles.
fn tail(x: &[f64], m: &Moments, effective_samples: f64) -> TailDocument {
    let levels: Vec<f64> = [2.0, 3.0, 4.0].iter().map(|k| m.mean + k * m.std).collect();
    let mut tail = TailDocument {
        levels_m: levels.clone(),
        exceedance_probability: Vec::new(),
        ci_low: Vec::new(),
        ci_high: Vec::new(),
        quantile_0_001_m: estimators::quantile(x, 1e-3),
        quantile_0_999_m: estimators::quantile(x, 1.0 - 1e-3),
    };
    for l in &levels {
        let (p, lo, hi) = estimators::exceedance(x, *l, effective_samples);
        tail.exceedance_probability.push(p);
        tail.ci_low.push(lo);
        tail.ci_high.push(hi);
    }
    tail
}

/// The section modes' coordinates η from their modal equations M̃ η̈ + C̃ η̇ + K̃ η = gain·F (the
/// ZOH of the equation divided by gain, for η itself), with accelerations from the equation.
fn modal_record(modes: &[(Oscillator, f64)], forces: &[f64], dt: f64, skip: usize) -> ModalRecord {
    let mut rec = ModalRecord::default();
    for (osc, gain) in modes {
        let eq = Oscillator {
            mass_kg: osc.mass_kg / gain,
            damping_kg_per_s: osc.damping_kg_per_s / gain,
            stiffness_n_per_m: osc.stiffness_n_per_m / gain,
        };
        let r = zoh(&eq, dt, forces, skip);
        let acc: Vec<f64> = forces[skip..]
            .iter()
            .zip(r.displacement_m.iter().zip(&r.velocity_m_per_s))
            .map(|(f, (x, v))| {
                (gain * f - osc.damping_kg_per_s * v - osc.stiffness_n_per_m * x) / osc.mass_kg
            })
            .collect();
        rec.eta.push(r.displacement_m);
        rec.eta_dot.push(r.velocity_m_per_s);
        rec.eta_ddot.push(acc);
    }
    rec
}
