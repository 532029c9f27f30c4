//! Process `monte-carlo`: the time-domain route that checks the others (MODEL.md §9).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::analytic::oscillator_of;
use super::documents::{Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::inputs::{
    check_ar1, check_white_noise, hub_height_of, resolve_drag, resolve_force_pdf,
    resolve_structure, resolve_time_step, resolve_wind, resolved, DiscretisationInput, Forcing,
    LoadInput, ResolvedStructure, StiffnessRoute, StructureInput, WindLoad,
};
use super::schema::json_schema;
use super::sections::SectionsOutcome;
use super::sections::{
    plan_settings, resolve_plan, ExtremesDocument, ExtremesInput, FatigueInput, PlanInputs,
    SectionDocument, SectionPlan, SectionsInput,
};
use super::stress::{monte_carlo_sections, ModalRecord};
use super::validate::{parse, Checks};
use super::{Limits, Observer, Prepared, Process, ProcessError};
use crate::model::analytic::{discrete_time_moments, response_moments, ForceSpectrum, ModalLoad};
use crate::model::ar1::{fit_to_spectrum, Ar1, SpectralFitConfig};
use crate::model::drag::{DragParams, ModalDrag};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::tabulated::TabulatedPdf;
use crate::montecarlo::estimators::{self, Moments};
use crate::montecarlo::integrate::{zoh_observed, Newmark, Response};
use crate::montecarlo::{stream, synthesis};
use crate::observe::Shares;
use crate::pde::grid::Axis;

/// Most time steps of all realisations together (the samples are kept for the estimators).
pub const MAX_TOTAL_STEPS: f64 = 2e7;
/// Most realisations.
pub const MAX_REALISATIONS: u64 = 10_000;

/// Inputs of `monte-carlo`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloInputs {
    pub structure: StructureInput,
    /// `white_noise`, `ar1`, `wind` (`forcing` `kaimal` default, `white`, `ar1`), `tower_drag` or
    /// `force_pdf` (white, tabulated).
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: MonteCarloDiscretisation,
    #[serde(default)]
    pub options: MonteCarloOptions,
    /// Section stresses from the simulated modal coordinates (tower, `modal-zoh`).
    pub sections: Option<SectionsInput>,
    pub fatigue: Option<FatigueInput>,
    pub extremes: Option<ExtremesInput>,
}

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

/// `discretisation` of `monte-carlo`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MonteCarloDiscretisation {
    pub dofs: Option<u64>,
    pub stiffness: Option<StiffnessRoute>,
    pub elements: Option<u64>,
    /// Default 0.05 s.
    pub time_step_s: Option<f64>,
    /// Kept record per realisation (default 1800 s).
    pub duration_s: Option<f64>,
    /// Start-up transient discarded before it (default 60 s).
    pub transient_s: Option<f64>,
    /// Default 1.
    pub seed: Option<u64>,
    /// Independent realisations, run in parallel (default 1).
    #[schema(minimum = 1, maximum = 10000)]
    pub realisations: Option<u64>,
    pub integration: Option<Integration>,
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
    pub std_range: Option<f64>,
    /// Welch segment length, s (default 204.8 s).
    pub psd_segment_s: Option<f64>,
    /// Largest autocovariance lag, s (default 20 s).
    pub max_lag_s: Option<f64>,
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

/// Results document of `monte-carlo`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct MonteCarloResults {
    pub process: String,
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
    /// The analytic Gaussian answer to the same force where there is one.
    pub analytic: Value,
    /// Section stresses (rainflow, block maxima) of the superposed `modes`, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<SectionDocument>>,
    /// Block maxima of the top displacement of the superposed modes (with `sections`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extremes: Option<ExtremesDocument>,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

#[derive(Debug, Clone)]
enum McForce {
    White {
        mean_n: f64,
        std_n: f64,
    },
    Ar1 {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    Wind(WindLoad),
    Drag(DragParams),
    Tabulated(TabulatedPdf),
}

pub struct McRun {
    structure: ResolvedStructure,
    plan: Option<SectionPlan>,
    force: McForce,
    dt: f64,
    steps: usize,
    skip: usize,
    seed: u64,
    realisations: usize,
    integration: Integration,
    grid_points: usize,
    joint_points: usize,
    std_range: f64,
    segment: usize,
    max_lag: usize,
}

pub struct MonteCarloProcess;

impl Process for MonteCarloProcess {
    fn id(&self) -> &'static str {
        "monte-carlo"
    }
    fn title(&self) -> &'static str {
        "Monte Carlo simulation in the time domain"
    }
    fn description(&self) -> &'static str {
        "Simulates the force (white noise, AR(1), Kaimal turbulence by FFT through the thrust \
         model, tower drag) and integrates an SDOF or tower mode (exact ZOH) or the full tower \
         (Newmark); sample moments, KDE and histogram PDFs, joint histogram, Welch PSD, \
         autocovariance, counted up-crossings and tail probabilities with intervals. Seeded: \
         the same seed gives the same result whatever the thread count."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<MonteCarloInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<MonteCarloResults>()
    }
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        Ok(Box::new(self.prepare_run(inputs, limits)?))
    }
}

impl MonteCarloProcess {
    fn prepare_run(&self, inputs: &Value, limits: &Limits) -> Result<McRun, ProcessError> {
        let raw: MonteCarloInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let d = &raw.discretisation;
        let disc = DiscretisationInput {
            dofs: d.dofs,
            stiffness: d.stiffness,
            elements: d.elements,
            time_step_s: d.time_step_s,
        };
        let structure = resolve_structure(&raw.structure, &disc, &mut checks);
        let dt = resolve_time_step(&disc, &mut checks);
        let p = "/inputs/load";
        let force = match &raw.load {
            LoadInput::WhiteNoise(w) => {
                check_white_noise(w, &mut checks);
                Some(McForce::White {
                    mean_n: w.mean_n,
                    std_n: w.std_n,
                })
            }
            LoadInput::Ar1(a) => {
                let noise_std_n = check_ar1(a, &mut checks);
                Some(McForce::Ar1 {
                    mean_n: a.mean_n,
                    phi: a.phi,
                    noise_std_n,
                })
            }
            LoadInput::Wind(w) => {
                let hub = structure.as_ref().map(hub_height_of).unwrap_or(90.55);
                Some(McForce::Wind(resolve_wind(w, hub, &mut checks)))
            }
            LoadInput::TowerDrag(t) => Some(McForce::Drag(resolve_drag(
                t,
                structure.as_ref(),
                &mut checks,
            ))),
            LoadInput::ForcePdf(t) => resolve_force_pdf(t, &mut checks).map(McForce::Tabulated),
            other => {
                checks.error(
                    format!("{p}/{}", other.kind()),
                    "monte-carlo takes white_noise, ar1, wind, tower_drag or force_pdf",
                );
                None
            }
        };
        let duration = d.duration_s.unwrap_or(1800.0);
        checks.positive_at_most("/inputs/discretisation/duration_s", duration, 1e8);
        let transient = d.transient_s.unwrap_or(60.0);
        checks.non_negative("/inputs/discretisation/transient_s", transient);
        let realisations = d.realisations.unwrap_or(1);
        checks.count(
            "/inputs/discretisation/realisations",
            realisations,
            1,
            MAX_REALISATIONS,
        );
        let integration = d.integration.unwrap_or_default();
        if integration == Integration::MdofNewmark {
            if matches!(structure, Some(ResolvedStructure::Sdof(_))) {
                checks.error(
                    "/inputs/discretisation/integration",
                    "mdof-newmark needs a tower",
                );
            }
            if matches!(force, Some(McForce::Drag(_))) {
                checks.error(
                    "/inputs/discretisation/integration",
                    "tower drag is simulated on the modal equation (modal-zoh)",
                );
            }
        }
        let o = &raw.options;
        let grid_points = o.grid_points.unwrap_or(201);
        checks.count("/inputs/options/grid_points", grid_points, 3, 20_001);
        let joint_points = o.joint_grid_points.unwrap_or(61);
        checks.count("/inputs/options/joint_grid_points", joint_points, 3, 1_001);
        let std_range = o.std_range.unwrap_or(5.0);
        checks.positive_at_most("/inputs/options/std_range", std_range, 40.0);
        let segment_s = o.psd_segment_s.unwrap_or(204.8);
        checks.positive("/inputs/options/psd_segment_s", segment_s);
        let max_lag_s = o.max_lag_s.unwrap_or(20.0);
        checks.positive("/inputs/options/max_lag_s", max_lag_s);
        let drag = matches!(force, Some(McForce::Drag(_)));
        let mode = raw.structure.mode.unwrap_or(1) as usize;
        let plan = resolve_plan(
            &PlanInputs {
                structure: &raw.structure,
                sections: raw.sections.as_ref(),
                fatigue: raw.fatigue.as_ref(),
                extremes: raw.extremes.as_ref(),
                lifetime: false,
                default_modes: if drag { vec![mode] } else { vec![1, 2, 3] },
                superposes: true,
            },
            structure.as_ref(),
            &mut checks,
        );
        if let Some(plan) = &plan {
            if integration == Integration::MdofNewmark {
                checks.error(
                    "/inputs/discretisation/integration",
                    "sections are computed from the modal coordinates: use modal-zoh",
                );
            }
            if drag && plan.modes != [mode] {
                checks.error(
                    "/inputs/structure/modes",
                    format!("tower drag is projected on one mode: modes must be [{mode}] (the `mode` simulated)"),
                );
            }
        }
        checks.finish()?;
        let steps_f = ((duration + transient) / dt).ceil();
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
        let skip = (transient / dt).round() as usize;
        let steps = steps_f as usize;
        if steps <= skip + 16 {
            return Err(ProcessError::field(
                "/inputs/discretisation/duration_s",
                "too short: keep at least 16 steps after the transient",
            ));
        }
        let run = McRun {
            plan,
            structure: resolved(structure)?,
            force: force.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
            dt,
            steps,
            skip,
            seed: d.seed.unwrap_or(1),
            realisations: realisations as usize,
            integration,
            grid_points: grid_points as usize,
            joint_points: joint_points as usize,
            std_range,
            segment: ((segment_s / dt).round() as usize).clamp(16, steps - skip),
            max_lag: ((max_lag_s / dt).round() as usize).clamp(1, steps - skip - 1),
        };
        // The records are held for the estimators: with sections, every superposed mode's
        // too. Refused up front, with the budget named, rather than exhausting memory.
        let bytes = run.memory_bytes();
        let budget = u128::from(limits.memory_budget_bytes);
        if bytes > budget {
            return Err(ProcessError::LimitExceeded {
                pointer: "/inputs/discretisation/duration_s".into(),
                message: format!(
                    "{} realisation(s) of {} kept steps{} would hold {:.2} GiB of samples, over the memory budget of {:.2} GiB: shorten the records, use fewer realisations or modes",
                    run.realisations,
                    run.steps - run.skip,
                    run.plan.as_ref().map_or(String::new(), |p| format!(" with {} superposed mode(s)", p.modes.len())),
                    bytes as f64 / (1u64 << 30) as f64,
                    budget as f64 / (1u64 << 30) as f64
                ),
                limit: budget as f64,
                requested: bytes as f64,
            });
        }
        Ok(run)
    }
}

enum Integrator {
    Modal(Oscillator),
    Full(Box<Newmark>),
}

impl Prepared for McRun {
    fn is_quick(&self) -> bool {
        (self.steps * self.realisations) < 500_000 && self.integration == Integration::ModalZoh
    }

    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        let (results, _) = self.solve(progress)?;
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}

impl McRun {
    /// Parses and validates `inputs` of `monte-carlo` (for processes that run it per case).
    pub fn prepare(inputs: &Value, limits: &Limits) -> Result<Self, ProcessError> {
        MonteCarloProcess.prepare_run(inputs, limits)
    }

    /// Bytes the samples hold at once: force, displacement and velocity of every step kept;
    /// with sections, each superposed mode's η, η̇, η̈ and one section's σ, σ̇, σ̈ and pooled σ.
    pub fn memory_bytes(&self) -> u128 {
        let kept = ((self.steps - self.skip) * self.realisations) as u128;
        let per_step = 3 + self.plan.as_ref().map_or(0, |p| 3 * p.modes.len() + 4) as u128;
        8 * kept * per_step
    }

    /// The results document and, when sections were asked for, their typed outcome.
    pub fn solve(
        &self,
        progress: &dyn Observer,
    ) -> Result<(MonteCarloResults, Option<SectionsOutcome>), ProcessError> {
        progress.report(0.0, "structure");
        let (osc, phi_top, mut warnings, structure_settings) = oscillator_of(&self.structure)?;
        let dt = self.dt;
        // Force series generator and the matching analytic load.
        let at_top = !matches!(self.force, McForce::Drag(_));
        let scale = phi_top * if at_top { phi_top } else { 1.0 };
        if self.integration == Integration::ModalZoh && scale <= 0.0 {
            return Err(ProcessError::field("/inputs/structure/mode", "the top of this mode moves against the drag load's modal force (φ_top < 0): use mode 1"));
        }
        let eq = Oscillator {
            mass_kg: osc.mass_kg / scale,
            damping_kg_per_s: osc.damping_kg_per_s / scale,
            stiffness_n_per_m: osc.stiffness_n_per_m / scale,
        };
        let mut drag = None;
        let (ar1_fit, spectrum, mean_force) = match &self.force {
            McForce::White { mean_n, std_n } => (
                None,
                Some(ForceSpectrum::DiscreteWhite {
                    std_n: *std_n,
                    time_step_s: dt,
                }),
                *mean_n,
            ),
            McForce::Ar1 {
                mean_n,
                phi,
                noise_std_n,
            } => (
                None,
                Some(ForceSpectrum::Ar1 {
                    process: Ar1 {
                        phi: *phi,
                        noise_std: *noise_std_n,
                        time_step_s: dt,
                    },
                    gain: 1.0,
                }),
                *mean_n,
            ),
            McForce::Wind(w) => {
                let gain = w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s);
                let mean = w.thrust.mean_n(w.v_ref_m_per_s);
                match w.forcing {
                    Forcing::Kaimal => (
                        None,
                        Some(ForceSpectrum::Kaimal {
                            spectrum: w.kaimal,
                            gain,
                        }),
                        mean,
                    ),
                    Forcing::White => (
                        None,
                        Some(ForceSpectrum::DiscreteWhite {
                            std_n: gain.abs() * w.sigma_v_m_per_s,
                            time_step_s: dt,
                        }),
                        mean,
                    ),
                    Forcing::Ar1 => {
                        let fit = fit_to_spectrum(
                            |om| w.kaimal.psd_per_rad_per_s(om),
                            w.sigma_v_m_per_s.powi(2),
                            dt,
                            SpectralFitConfig::default(),
                        )?;
                        (
                            Some(fit.process),
                            Some(ForceSpectrum::Ar1 {
                                process: fit.process,
                                gain,
                            }),
                            mean,
                        )
                    }
                }
            }
            McForce::Tabulated(law) => (
                None,
                Some(ForceSpectrum::DiscreteWhite {
                    std_n: law.variance().sqrt(),
                    time_step_s: dt,
                }),
                law.mean(),
            ),
            McForce::Drag(params) => {
                let (lumped, shape) = match &self.structure {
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
                let md = ModalDrag::project(&lumped, &shape, params);
                drag = Some(md);
                (None, None, md.mean_n())
            }
        };
        let integrator = match self.integration {
            Integration::ModalZoh => Integrator::Modal(eq),
            Integration::MdofNewmark => {
                let ResolvedStructure::Tower { model, .. } = &self.structure else {
                    return Err(ProcessError::field(
                        "/inputs/discretisation/integration",
                        "mdof-newmark needs a tower",
                    ));
                };
                let an = model.analyse()?;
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
                    model.params.damping_ratio,
                    dt,
                )?))
            }
        };
        // The section modes: each mode's equation in the output coordinate u = φ_top η, and
        // the factor of the simulated force in its modal force.
        let section_model = match (&self.plan, &self.structure) {
            (Some(_), ResolvedStructure::Tower { model, .. }) => Some((model, model.analyse()?)),
            _ => None,
        };
        let section_modes: Vec<(Oscillator, f64)> = match (&self.plan, &section_model) {
            (Some(plan), Some((_, an))) => plan
                .modes
                .iter()
                .map(|m| {
                    let mode = an.mode(*m)?;
                    Ok((
                        Oscillator {
                            mass_kg: mode.modal_mass_kg,
                            damping_kg_per_s: mode.modal_damping_kg_per_s,
                            stiffness_n_per_m: mode.modal_stiffness_n_per_m,
                        },
                        if at_top { mode.top() } else { 1.0 },
                    ))
                })
                .collect::<Result<_, crate::model::ModelError>>()?,
            _ => Vec::new(),
        };
        // A record sampled fewer than four times per period of a superposed mode misses its
        // peaks: rainflow and block maxima then undercount that mode.
        if let (Some(plan), Some((_, an))) = (&self.plan, &section_model) {
            for m in &plan.modes {
                let f = an.mode(*m)?.frequency_hz;
                if f * dt > 0.25 {
                    warnings.push(format!(
                        "mode {m} ({f:.2} Hz) is sampled {:.1} times per period at Δt = {dt} s: rainflow and block maxima miss part of its peaks; use time_step_s ≤ {:.3} s",
                        1.0 / (f * dt),
                        0.25 / f
                    ));
                }
            }
        }
        let modal_record = |forces: &[f64]| -> ModalRecord {
            let mut rec = ModalRecord::default();
            for (osc, gain) in &section_modes {
                // η from the modal equation M̃ η̈ + C̃ η̇ + K̃ η = gain·F (the ZOH of the
                // equation divided by gain, for η itself).
                let eq = Oscillator {
                    mass_kg: osc.mass_kg / gain,
                    damping_kg_per_s: osc.damping_kg_per_s / gain,
                    stiffness_n_per_m: osc.stiffness_n_per_m / gain,
                };
                let r = crate::montecarlo::integrate::zoh(&eq, dt, forces, self.skip);
                let acc: Vec<f64> = forces[self.skip..]
                    .iter()
                    .zip(r.displacement_m.iter().zip(&r.velocity_m_per_s))
                    .map(|(f, (x, v))| {
                        (gain * f - osc.damping_kg_per_s * v - osc.stiffness_n_per_m * x)
                            / osc.mass_kg
                    })
                    .collect();
                rec.eta.push(r.displacement_m);
                rec.eta_dot.push(r.velocity_m_per_s);
                rec.eta_ddot.push(acc);
            }
            rec
        };
        let total = self.realisations;
        let shares = Shares::new(progress, 0.9, total);
        let one = |r: usize| -> Option<(Vec<f64>, Response, ModalRecord)> {
            if progress.is_cancelled() {
                return None;
            }
            let mut rng = stream(self.seed, r as u64);
            let n = self.steps;
            let forces: Vec<f64> = match &self.force {
                McForce::White { mean_n, std_n } => {
                    synthesis::white_noise(&mut rng, n, *mean_n, *std_n)
                }
                McForce::Ar1 {
                    mean_n,
                    phi,
                    noise_std_n,
                } => synthesis::ar1(&mut rng, n, *mean_n, *phi, *noise_std_n),
                McForce::Wind(w) => {
                    let gain = w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s);
                    let mean = w.thrust.mean_n(w.v_ref_m_per_s);
                    let v = match (w.forcing, ar1_fit) {
                        (Forcing::Kaimal, _) => {
                            synthesis::kaimal_series(&mut rng, &w.kaimal, dt, n)
                        }
                        (Forcing::White, _) => {
                            synthesis::white_noise(&mut rng, n, 0.0, w.sigma_v_m_per_s)
                        }
                        (Forcing::Ar1, Some(p)) => {
                            synthesis::ar1(&mut rng, n, 0.0, p.phi, p.noise_std)
                        }
                        (Forcing::Ar1, None) => vec![0.0; n],
                    };
                    v.iter().map(|x| mean + gain * x).collect()
                }
                McForce::Tabulated(law) => synthesis::tabulated(&mut rng, n, law),
                McForce::Drag(params) => {
                    let md = drag.expect("drag projected above");
                    synthesis::white_noise(&mut rng, n, 0.0, params.sigma_v_m_per_s)
                        .iter()
                        .map(|v| md.a * v * v + md.b * v + md.c)
                        .collect()
                }
            };
            let part = shares.part(format!("realisation {} of {total}", r + 1));
            let response = match &integrator {
                Integrator::Modal(o) => zoh_observed(o, dt, &forces, self.skip, &part).ok()?,
                Integrator::Full(nm) => nm.run(&forces, self.skip, &part).ok()?,
            };
            let k = shares.finish(&format!("realisation {} of {total} done", r + 1));
            let _ = k;
            let record = modal_record(&forces);
            Some((forces[self.skip..].to_vec(), response, record))
        };
        let runs: Vec<Option<(Vec<f64>, Response, ModalRecord)>> =
            (0..self.realisations).into_par_iter().map(one).collect();
        if progress.is_cancelled() || runs.iter().any(Option::is_none) {
            return Err(ProcessError::Cancelled);
        }
        progress.report(0.92, "estimating");
        let (runs, records): (Vec<(Vec<f64>, Response)>, Vec<ModalRecord>) = runs
            .into_iter()
            .flatten()
            .map(|(f, r, m)| ((f, r), m))
            .unzip();
        let outcome = match (&self.plan, &section_model) {
            (Some(plan), Some((model, an))) => {
                progress.report(0.95, "sections");
                let static_force = at_top.then_some(mean_force);
                let o = monte_carlo_sections(
                    model,
                    an,
                    plan,
                    &records,
                    dt,
                    static_force,
                    self.segment,
                )?;
                warnings.extend(o.warnings.iter().cloned());
                Some(o)
            }
            _ => None,
        };
        drop(records);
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
        let r = self.std_range;
        let ax = Axis::new(mx.mean - r * mx.std, mx.mean + r * mx.std, self.grid_points);
        let av = Axis::new(mv.mean - r * mv.std, mv.mean + r * mv.std, self.grid_points);
        let (kde_x, _) = estimators::kde(&x, &ax);
        let (kde_v, _) = estimators::kde(&v, &av);
        let (hist_x, _) = estimators::histogram(&x, &ax);
        let jx = Axis::new(ax.min, ax.max, self.joint_points);
        let jv = Axis::new(av.min, av.max, self.joint_points);
        let joint = estimators::joint_histogram(&x, &v, &jx, &jv);
        let acov_x = estimators::autocovariance(first_x, self.max_lag);
        let tau = estimators::correlation_time_of(&acov_x);
        let n_eff = x.len() as f64 / tau;
        let levels: Vec<f64> = [2.0, 3.0, 4.0]
            .iter()
            .map(|k| mx.mean + k * mx.std)
            .collect();
        let mut tail = TailDocument {
            levels_m: levels.clone(),
            exceedance_probability: Vec::new(),
            ci_low: Vec::new(),
            ci_high: Vec::new(),
            quantile_0_001_m: estimators::quantile(&x, 1e-3),
            quantile_0_999_m: estimators::quantile(&x, 1.0 - 1e-3),
        };
        for l in &levels {
            let (p, lo, hi) = estimators::exceedance(&x, *l, n_eff);
            tail.exceedance_probability.push(p);
            tail.ci_low.push(lo);
            tail.ci_high.push(hi);
        }
        let level_axis = Axis::new(ax.min, ax.max, 41);
        let up_levels = level_axis.centres();
        let mut rates = vec![0.0; level_axis.cells];
        for r in &runs {
            let these = estimators::upcrossing_rates(&r.1.displacement_m, &level_axis, dt);
            rates
                .iter_mut()
                .zip(these)
                .for_each(|(a, b)| *a += b / runs.len() as f64);
        }
        let (omega, psd_f) = estimators::welch_psd(first_force, dt, self.segment);
        let (_, psd_x) = estimators::welch_psd(first_x, dt, self.segment);
        let acov_f = estimators::autocovariance(first_force, self.max_lag);
        let analytic = match (spectrum, self.integration) {
            (Some(spec), Integration::ModalZoh) => {
                let load = ModalLoad {
                    oscillator: eq,
                    participation: 1.0,
                    mean_force_n: mean_force,
                    spectrum: spec,
                };
                let spectral = response_moments(&load, QuadratureConfig::default())?;
                let discrete = discrete_time_moments(&load)?;
                json!({"spectral": {"mean_m": spectral.mean_m, "std_m": spectral.std_m, "std_m_per_s": spectral.std_m_per_s},
                       "discrete_time": discrete.map(|d| json!({"mean_m": d.mean_m, "std_m": d.std_m, "std_m_per_s": d.std_m_per_s}))})
            }
            (None, Integration::ModalZoh) => {
                let md = drag.expect("drag");
                json!({"gaussian_equivalent": {"mean_m": md.mean_n() / eq.stiffness_n_per_m,
                        "note": "tower drag is non-Gaussian: compare with the pde process"}})
            }
            (_, Integration::MdofNewmark) => {
                json!({"note": "full tower: compare with the analytic response of mode 1, which dominates"})
            }
        };
        let results = MonteCarloResults {
            process: "monte-carlo".into(),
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
                levels_m: up_levels,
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
            extremes: outcome.as_ref().map(|o| o.top.extremes.clone()),
            sections: outcome
                .as_ref()
                .map(|o| o.sections.iter().map(|s| s.document.clone()).collect()),
            warnings,
            settings: json!({
                "sections": self.plan.as_ref().map(plan_settings),
                "structure": structure_settings,
                "time_step_s": dt,
                "steps_per_realisation": self.steps,
                "transient_steps": self.skip,
                "realisations": self.realisations,
                "seed": self.seed,
                "integration": self.integration,
                "psd_segment_samples": self.segment,
                "random_stream": "ChaCha8, seeded by (seed, realisation index)",
                "pdf": "Gaussian kernel density, Silverman bandwidth; joint: histogram",
            }),
        };
        progress.report(1.0, "done");
        Ok((results, outcome))
    }
}
