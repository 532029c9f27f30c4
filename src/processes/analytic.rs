//! Process `analytic`: the linear Gaussian response of an SDOF or of tower mode j (MODEL.md §5,
//! §6, §10): moments, PDFs, joint PDF and Rice's up-crossing rates.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::documents::{linspace, Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::inputs::{
    check_ar1, check_white_noise, hub_height_of, resolve_structure, resolve_time_step,
    resolve_wind, resolved, DiscretisationInput, Forcing, LoadInput, ResolvedStructure,
    StructureInput, WindLoad,
};
use super::schema::json_schema;
use super::sections::{
    plan_settings, resolve_plan, ExtremesDocument, ExtremesInput, FatigueInput, PlanInputs,
    SectionDocument, SectionPlan, SectionsInput,
};
use super::stress::analytic_sections;
use super::validate::{parse, Checks};
use super::{Limits, Observer, Prepared, Process, ProcessError};
use crate::model::analytic::{
    discrete_time_moments, response_moments, DiscreteMoments, ForceSpectrum, ModalLoad,
    ResponseMoments,
};
use crate::model::ar1::{fit_to_spectrum, Ar1, SpectralFitConfig};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::ModelError;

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

/// Acceleration of the tower top (or SDOF).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Acceleration {
    pub mean_m_per_s2: f64,
    pub std_m_per_s2: f64,
}

/// Rice's up-crossing rates of the Gaussian displacement (MODEL.md §10).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Upcrossing {
    /// ν₀⁺ = σ_u̇/(2πσ_u), the rate of up-crossings of the mean.
    pub mean_upcrossing_rate_hz: f64,
    /// Vanmarcke's α₂ = λ₂/√(λ₀λ₄).
    pub irregularity_factor: f64,
    pub levels_m: Vec<f64>,
    /// ν⁺(a) at each level, 1/s.
    pub rate_per_s: Vec<f64>,
}

/// Exact moments of the sampled response (zero-order hold, discrete Lyapunov equation).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct DiscreteTime {
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
    pub correlation_x_v: f64,
    pub time_step_s: f64,
}

/// The force fluctuation driving the oscillator.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ForceSummary {
    pub mean_n: f64,
    pub std_n: f64,
    /// `white_noise`, `ar1` or `kaimal`.
    pub spectrum: String,
    /// The AR(1) parameters where the force is AR(1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ar1_phi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ar1_noise_std_n: Option<f64>,
}

/// The oscillator whose response is computed (the modal equation for a tower).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct OscillatorSummary {
    pub mass_kg: f64,
    pub stiffness_n_per_m: f64,
    pub damping_kg_per_s: f64,
    pub natural_frequency_hz: f64,
    pub damping_ratio: f64,
    /// φ_top: 1 for an SDOF.
    pub participation: f64,
}

/// Results document of `analytic`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct AnalyticResults {
    pub process: String,
    pub displacement: Displacement,
    pub velocity: Velocity,
    pub acceleration: Acceleration,
    pub joint_pdf: JointPdf,
    pub upcrossing: Upcrossing,
    /// Present for sampled forces (white noise, AR(1)).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub discrete_time: Option<DiscreteTime>,
    pub force: ForceSummary,
    pub oscillator: OscillatorSummary,
    /// Section stresses, fatigue and extremes of the superposed `modes` (when asked for).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sections: Option<Vec<SectionDocument>>,
    /// The maximum of the top displacement of the superposed modes (with `sections`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub extremes: Option<ExtremesDocument>,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

/// A force model not yet bound to an oscillator.
#[derive(Debug, Clone)]
pub enum ForceSpec {
    White {
        mean_n: f64,
        std_n: f64,
        time_step_s: f64,
    },
    Ar1 {
        mean_n: f64,
        process: Ar1,
    },
    Wind {
        wind: WindLoad,
        time_step_s: f64,
    },
}

impl ForceSpec {
    /// Resolves `load` for a Gaussian response; `tower_drag` and `series` are refused.
    pub fn resolve(
        load: &LoadInput,
        structure: Option<&ResolvedStructure>,
        time_step_s: f64,
        checks: &mut Checks,
    ) -> Option<Self> {
        let p = "/inputs/load";
        match load {
            LoadInput::WhiteNoise(w) => {
                check_white_noise(w, checks);
                Some(Self::White {
                    mean_n: w.mean_n,
                    std_n: w.std_n,
                    time_step_s,
                })
            }
            LoadInput::Ar1(a) => {
                let noise_std_n = check_ar1(a, checks);
                Some(Self::Ar1 {
                    mean_n: a.mean_n,
                    process: Ar1 {
                        phi: a.phi,
                        noise_std: noise_std_n,
                        time_step_s,
                    },
                })
            }
            LoadInput::Wind(w) => {
                let hub = structure.map(hub_height_of).unwrap_or(90.55);
                Some(Self::Wind {
                    wind: resolve_wind(w, hub, checks),
                    time_step_s,
                })
            }
            other => {
                checks.error(
                    format!("{p}/{}", other.kind()),
                    "not a Gaussian load: use `wind`, `white_noise` or `ar1` (tower drag: process \
                     `tower-drag`)",
                );
                None
            }
        }
    }

    /// Mean force, spectrum and a summary for the results.
    pub fn spectrum(&self) -> Result<(f64, ForceSpectrum, ForceSummary), ModelError> {
        let summary =
            |mean_n: f64, spec: &ForceSpectrum, name: &str, ar: Option<(f64, f64)>| ForceSummary {
                mean_n,
                std_n: spec.variance().sqrt(),
                spectrum: name.into(),
                ar1_phi: ar.map(|a| a.0),
                ar1_noise_std_n: ar.map(|a| a.1),
            };
        Ok(match self {
            Self::White {
                mean_n,
                std_n,
                time_step_s,
            } => {
                let s = ForceSpectrum::DiscreteWhite {
                    std_n: *std_n,
                    time_step_s: *time_step_s,
                };
                (*mean_n, s, summary(*mean_n, &s, "white_noise", None))
            }
            Self::Ar1 { mean_n, process } => {
                let s = ForceSpectrum::Ar1 {
                    process: *process,
                    gain: 1.0,
                };
                let ar = Some((process.phi, process.noise_std));
                (*mean_n, s, summary(*mean_n, &s, "ar1", ar))
            }
            Self::Wind { wind, time_step_s } => {
                let mean = wind.thrust.mean_n(wind.v_ref_m_per_s);
                let gain = wind.thrust.gain_n_per_m_per_s(wind.v_ref_m_per_s);
                match wind.forcing {
                    Forcing::Kaimal => {
                        let s = ForceSpectrum::Kaimal {
                            spectrum: wind.kaimal,
                            gain,
                        };
                        (mean, s, summary(mean, &s, "kaimal", None))
                    }
                    Forcing::White => {
                        let s = ForceSpectrum::DiscreteWhite {
                            std_n: gain.abs() * wind.sigma_v_m_per_s,
                            time_step_s: *time_step_s,
                        };
                        (mean, s, summary(mean, &s, "white_noise", None))
                    }
                    Forcing::Ar1 => {
                        let fit = fit_to_spectrum(
                            |w| wind.kaimal.psd_per_rad_per_s(w),
                            wind.sigma_v_m_per_s.powi(2),
                            *time_step_s,
                            SpectralFitConfig::default(),
                        )?;
                        let s = ForceSpectrum::Ar1 {
                            process: fit.process,
                            gain,
                        };
                        let ar = Some((fit.process.phi, gain.abs() * fit.process.noise_std));
                        (mean, s, summary(mean, &s, "ar1", ar))
                    }
                }
            }
        })
    }
}

/// The oscillator and participation of a resolved structure (runs the modal analysis for a
/// tower), with the modal analysis' warnings.
pub fn oscillator_of(
    structure: &ResolvedStructure,
) -> Result<(Oscillator, f64, Vec<String>, Value), ModelError> {
    match structure {
        ResolvedStructure::Sdof(osc) => Ok((*osc, 1.0, Vec::new(), json!({ "sdof": osc }))),
        ResolvedStructure::Tower { model, mode } => {
            let analysis = model.analyse()?;
            let m = analysis.mode(*mode)?;
            let osc = Oscillator {
                mass_kg: m.modal_mass_kg,
                stiffness_n_per_m: m.modal_stiffness_n_per_m,
                damping_kg_per_s: m.modal_damping_kg_per_s,
            };
            Ok((
                osc,
                m.top(),
                analysis.warnings.clone(),
                json!({ "tower": model, "mode": mode, "frequency_hz": m.frequency_hz }),
            ))
        }
    }
}

/// Output grid settings.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct GridSettings {
    pub grid_points: usize,
    pub joint_grid_points: usize,
    pub std_range: f64,
}

impl GridSettings {
    /// Checks `options` and applies the defaults.
    pub fn resolve(options: &AnalyticOptions, checks: &mut Checks) -> Self {
        let grid_points = options.grid_points.unwrap_or(201);
        checks.count("/inputs/options/grid_points", grid_points, 2, 20_001);
        let joint = options.joint_grid_points.unwrap_or(101);
        checks.count("/inputs/options/joint_grid_points", joint, 2, 1_001);
        let std_range = options.std_range.unwrap_or(5.0);
        checks.positive_at_most("/inputs/options/std_range", std_range, 40.0);
        Self {
            grid_points: grid_points as usize,
            joint_grid_points: joint as usize,
            std_range,
        }
    }
}

pub struct AnalyticProcess;

struct AnalyticRun {
    structure: ResolvedStructure,
    plan: Option<SectionPlan>,
    force: ForceSpec,
    grid: GridSettings,
    time_step_s: f64,
}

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
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: AnalyticInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
        let time_step_s = resolve_time_step(&raw.discretisation, &mut checks);
        let force = ForceSpec::resolve(&raw.load, structure.as_ref(), time_step_s, &mut checks);
        let grid = GridSettings::resolve(&raw.options, &mut checks);
        let plan = resolve_plan(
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
        Ok(Box::new(AnalyticRun {
            plan,
            structure: resolved(structure)?,
            force: force.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
            grid,
            time_step_s,
        }))
    }
}

/// Assembles the Gaussian parts of a results document from moments.
pub fn gaussian_documents(
    m: &ResponseMoments,
    grid: &GridSettings,
) -> (Displacement, Velocity, JointPdf, Upcrossing) {
    let r = grid.std_range;
    let x = linspace(
        m.mean_m - r * m.std_m,
        m.mean_m + r * m.std_m,
        grid.grid_points,
    );
    let v = linspace(-r * m.std_m_per_s, r * m.std_m_per_s, grid.grid_points);
    let xj = linspace(
        m.mean_m - r * m.std_m,
        m.mean_m + r * m.std_m,
        grid.joint_grid_points,
    );
    let vj = linspace(
        -r * m.std_m_per_s,
        r * m.std_m_per_s,
        grid.joint_grid_points,
    );
    let fx = m.displacement_pdf(&xj);
    let fv = m.velocity_pdf(&vj);
    let joint = fx
        .iter()
        .map(|a| fv.iter().map(|b| a * b).collect())
        .collect();
    let rates = x.iter().map(|a| m.upcrossing_rate_per_s(*a)).collect();
    (
        Displacement {
            mean_m: m.mean_m,
            std_m: m.std_m,
            pdf: DisplacementPdf {
                density: m.displacement_pdf(&x),
                x_m: x.clone(),
            },
        },
        Velocity {
            mean_m_per_s: 0.0,
            std_m_per_s: m.std_m_per_s,
            pdf: VelocityPdf {
                density: m.velocity_pdf(&v),
                v_m_per_s: v,
            },
        },
        JointPdf {
            x_m: xj,
            v_m_per_s: vj,
            density: joint,
        },
        Upcrossing {
            mean_upcrossing_rate_hz: m.mean_upcrossing_rate_hz(),
            irregularity_factor: m.irregularity_factor(),
            levels_m: x,
            rate_per_s: rates,
        },
    )
}

impl Prepared for AnalyticRun {
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        progress.report(0.0, "modal model");
        let (oscillator, participation, warnings, structure_settings) =
            oscillator_of(&self.structure)?;
        progress.report(0.3, "force spectrum");
        let (mean_force_n, spectrum, force) = self.force.spectrum()?;
        let load = ModalLoad {
            oscillator,
            participation,
            mean_force_n,
            spectrum,
        };
        progress.report(0.6, "spectral integrals");
        let quadrature = QuadratureConfig::default();
        let moments = response_moments(&load, quadrature)?;
        let discrete: Option<DiscreteMoments> = discrete_time_moments(&load)?;
        let (displacement, velocity, joint_pdf, upcrossing) =
            gaussian_documents(&moments, &self.grid);
        let wind = match &self.force {
            ForceSpec::Wind { wind, .. } => Some(wind),
            _ => None,
        };
        let mut warnings = warnings;
        let outcome = match (&self.plan, &self.structure) {
            (Some(plan), ResolvedStructure::Tower { model, .. }) => {
                progress.report(0.8, "sections");
                let analysis = model.analyse()?;
                let outcome =
                    analytic_sections(model, &analysis, plan, mean_force_n, spectrum, true)?;
                warnings.extend(outcome.warnings.iter().cloned());
                Some(outcome)
            }
            _ => None,
        };
        let results = AnalyticResults {
            process: "analytic".into(),
            displacement,
            velocity,
            acceleration: Acceleration {
                mean_m_per_s2: 0.0,
                std_m_per_s2: moments.std_m_per_s2,
            },
            joint_pdf,
            upcrossing,
            discrete_time: discrete.map(|d| DiscreteTime {
                mean_m: d.mean_m,
                std_m: d.std_m,
                std_m_per_s: d.std_m_per_s,
                correlation_x_v: d.correlation,
                time_step_s: self.time_step_s,
            }),
            force,
            oscillator: OscillatorSummary {
                mass_kg: oscillator.mass_kg,
                stiffness_n_per_m: oscillator.stiffness_n_per_m,
                damping_kg_per_s: oscillator.damping_kg_per_s,
                natural_frequency_hz: oscillator.natural_frequency_rad_per_s()
                    / (2.0 * std::f64::consts::PI),
                damping_ratio: oscillator.damping_ratio(),
                participation,
            },
            extremes: outcome.as_ref().map(|o| o.top.extremes.clone()),
            sections: outcome.map(|o| o.sections.into_iter().map(|s| s.document).collect()),
            warnings,
            settings: json!({
                "sections": self.plan.as_ref().map(plan_settings),
                "structure": structure_settings,
                "wind": wind,
                "time_step_s": self.time_step_s,
                "grid": self.grid,
                "integration": {
                    "method": "adaptive Gauss-Kronrod (7, 15), breakpoints at ω₀(1 ± ζ), ω₀(1 ± 3ζ), ω₀(1 ± 20ζ) and the spectrum's corner; Kaimal to ∞ (mapped tail), sampled forces to Nyquist π/Δt",
                    "relative_tolerance": quadrature.relative_tolerance,
                    "relative_error_estimate": moments.relative_error_estimate,
                    "evaluations": moments.evaluations,
                },
            }),
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}
