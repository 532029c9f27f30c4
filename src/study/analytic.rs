//! The analytic route (MODEL.md §5, §6, §10): the linear Gaussian response of an SDOF or of a
//! tower mode to a Gaussian load — moments by adaptive spectral integration, the exact
//! zero-order-hold answer for sampled forces, Gaussian marginal and joint PDFs, Rice's
//! up-crossing rates — and, on a tower, the sections of the superposed modes.

use serde::Serialize;
use utoipa::ToSchema;

use super::documents::{linspace, Displacement, DisplacementPdf, JointPdf, Velocity, VelocityPdf};
use super::error::{Part, StudyError};
use super::load::{ForceSummary, Load, WindLoad};
use super::sections::analytic::analytic_sections;
use super::sections::{
    ExtremesDocument, SectionDocument, SectionPlan, SectionsOutcome, SectionsSettings,
};
use super::Needs;
use crate::model::analytic::{
    discrete_time_moments, response_moments, DiscreteMoments, ModalLoad, ResponseMoments,
};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::rna::RnaMode;
use crate::model::structure::{Structure, StructureSettings};
use crate::observe::Observer;

/// The output grids of a Gaussian response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GridSettings {
    /// Points of each marginal PDF.
    pub grid_points: usize,
    /// Points per axis of the joint PDF.
    pub joint_grid_points: usize,
    /// Half-width of the grids in standard deviations about the mean.
    pub std_range: f64,
}

/// The rotor on the tower (`aerodynamics: rotor`).
pub use super::turbine::TurbineOnTower as RotorAerodynamics;
pub use super::turbine::{RnaStructureSettings, ROTOR_RELATIVE_TOLERANCE};

/// What the rotor's run states: its operating point and what it did to the mode.
#[derive(Debug, Clone, Serialize)]
pub struct RotorSettings {
    pub rotor: &'static str,
    pub wind_m_per_s: f64,
    pub rotor_speed_rpm: f64,
    pub pitch_deg: f64,
    pub region: &'static str,
    /// The steady aerodynamic thrust, N (the mean force).
    pub thrust_n: f64,
    /// ∂T/∂V at fixed speed and pitch (the frozen rotor), N·s/m.
    pub thrust_per_wind_n_s_per_m: f64,
    /// The thrust transfer at ω → 0: the controlled steady state's dT/dV, made equivalent over
    /// the slow wind (the tangent is `equivalent_linearisation.tangent_slope_n_s_per_m`), N·s/m.
    pub steady_thrust_slope_n_s_per_m: f64,
    /// Re T_u(iω_n) φ² / (2 M̃ ω_n): the rotor's damping ratio of the mode, with the controller.
    pub aerodynamic_damping_ratio: f64,
    /// The same with speed and pitch held.
    pub frozen_aerodynamic_damping_ratio: f64,
    pub turbulence: &'static str,
    pub blade_harmonics: usize,
    pub controller: &'static str,
    pub structure: RnaStructureSettings,
    /// The equivalent linearisation across the operating curve's corners (absent when off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equivalent_linearisation: Option<super::turbine::EquivalenceSettings>,
    /// The induction's lag by Øye's model (absent when off: quasi-steady inflow).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dynamic_inflow: Option<DynamicInflowSettings>,
}

/// What dynamic inflow ran with and what it moved.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct DynamicInflowSettings {
    /// "Øye (OpenFAST's DBEMT_Mod 2), linearised station by station".
    pub model: &'static str,
    /// τ₁ = 1.1 / (1 − 1.3 ā) R/V, s.
    pub tau1_s: f64,
    /// ā: the disk's axial induction (over the annuli's areas).
    pub disk_axial_induction: f64,
    /// Øye's k.
    pub k: f64,
    /// ∂T/∂V with the wake frozen (the limit far above 1/τ₂), N·s/m.
    pub frozen_wake_thrust_per_wind_n_s_per_m: f64,
    /// Re δT/δV at the mode's frequency, speed and pitch held, N·s/m.
    pub thrust_per_wind_at_mode_n_s_per_m: f64,
    /// The mode's aerodynamic damping ratio with quasi-steady inflow (the default's), with the
    /// controller: `aerodynamic_damping_ratio` is the same with the lag.
    pub quasi_steady_aerodynamic_damping_ratio: f64,
}

impl DynamicInflowSettings {
    /// Of the linearised turbine `lin` on `mode` (none without dynamic inflow).
    pub fn of(
        lin: &crate::rotor::LinearTurbine,
        mode: &crate::rotor::response::TowerMode,
    ) -> Option<Self> {
        let di = lin.dynamic_inflow.as_ref()?;
        let wn = mode.natural_frequency_rad_per_s();
        let p2 = mode.participation * mode.participation;
        let critical = 2.0 * mode.modal_mass_kg * wn;
        let quasi = crate::rotor::LinearTurbine {
            dynamic_inflow: None,
            ..lin.clone()
        };
        Some(DynamicInflowSettings {
            model: "Øye (OpenFAST's DBEMT_Mod 2), linearised station by station",
            tau1_s: di.tau1_s,
            disk_axial_induction: di.disk_axial_induction,
            k: crate::rotor::linear::OYE_K,
            frozen_wake_thrust_per_wind_n_s_per_m: di.frozen.thrust_per_wind_n_s_per_m,
            thrust_per_wind_at_mode_n_s_per_m: lin.partials(wn)[0].re,
            quasi_steady_aerodynamic_damping_ratio: quasi.aerodynamic_damping_n_s_per_m(wn) * p2
                / critical,
        })
    }
}

/// An analytic problem.
#[derive(Debug, Clone)]
pub struct AnalyticProblem {
    pub structure: Structure,
    /// A Gaussian load (white noise, AR(1) or wind).
    pub load: Load,
    /// The sampling step of white and AR(1) forces.
    pub time_step_s: f64,
    pub grid: GridSettings,
    /// Sections of the superposed modes (a tower).
    pub sections: Option<SectionPlan>,
    /// The rotor instead of the thesis' thrust model (`aerodynamics: rotor`).
    pub rotor: Option<RotorAerodynamics>,
    /// Why the thesis' model ran where the rotor was the default (a warning of the outcome).
    pub aerodynamics_note: Option<String>,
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

impl OscillatorSummary {
    fn of(oscillator: &Oscillator, participation: f64) -> Self {
        Self {
            mass_kg: oscillator.mass_kg,
            stiffness_n_per_m: oscillator.stiffness_n_per_m,
            damping_kg_per_s: oscillator.damping_kg_per_s,
            natural_frequency_hz: oscillator.natural_frequency_rad_per_s()
                / (2.0 * std::f64::consts::PI),
            damping_ratio: oscillator.damping_ratio(),
            participation,
        }
    }
}

/// How the spectral integrals were evaluated.
#[derive(Debug, Clone, Serialize)]
pub struct IntegrationSettings {
    pub method: &'static str,
    pub relative_tolerance: f64,
    pub relative_error_estimate: f64,
    pub evaluations: usize,
}

/// What produced an analytic outcome.
#[derive(Debug, Clone, Serialize)]
pub struct AnalyticSettings {
    pub sections: Option<SectionsSettings>,
    pub structure: StructureSettings,
    pub wind: Option<WindLoad>,
    pub time_step_s: f64,
    pub grid: GridSettings,
    pub integration: IntegrationSettings,
    /// `thesis` or `rotor`.
    pub aerodynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<RotorSettings>,
}

/// The outcome of an analytic problem.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct AnalyticOutcome {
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
    /// With the rotor: the wind spectra, the tower's transfer and the top's PSD (for plots).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor_spectra: Option<super::turbine::RotorSpectra>,
    /// The structure, load, grids and integration that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: AnalyticSettings,
}

/// The Gaussian parts of an outcome from the response moments.
pub fn gaussian_documents(
    m: &ResponseMoments,
    grid: &GridSettings,
) -> (Displacement, Velocity, JointPdf, Upcrossing) {
    let r = grid.std_range;
    let (lo, hi) = (m.mean_m - r * m.std_m, m.mean_m + r * m.std_m);
    let x = linspace(lo, hi, grid.grid_points);
    let v = linspace(-r * m.std_m_per_s, r * m.std_m_per_s, grid.grid_points);
    let xj = linspace(lo, hi, grid.joint_grid_points);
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

/// What a run of `case` on `tower` states of its turbine: the operating point, the derivatives,
/// the aerodynamic damping, the wind and controller models, the RNA tower beside the point-mass
/// one's frequency.
pub fn rotor_settings(
    r: &RotorAerodynamics,
    case: &super::turbine::TurbineCase,
    tower: &super::turbine::TowerWithRna,
    point_mass_frequency_hz: f64,
) -> RotorSettings {
    let s = case.steady();
    let lin = &case.linear;
    let hub = &case.response;
    RotorSettings {
        rotor: "nrel5mw",
        wind_m_per_s: s.wind_m_per_s,
        rotor_speed_rpm: s.rotor_speed_rad_per_s * 30.0 / std::f64::consts::PI,
        pitch_deg: s.pitch_rad.to_degrees(),
        region: s.region.name(),
        thrust_n: s.loads.thrust_n,
        thrust_per_wind_n_s_per_m: lin.frozen_damping_n_s_per_m(),
        steady_thrust_slope_n_s_per_m: lin.thrust_per_wind(0.0).re,
        aerodynamic_damping_ratio: hub.aerodynamic_damping_ratio,
        frozen_aerodynamic_damping_ratio: hub.frozen_aerodynamic_damping_ratio,
        turbulence: "IEC 61400-1 exponential coherence averaged uniformly over the rotor disk, with the blade-passing harmonics of rotational sampling",
        blade_harmonics: r.blade_harmonics,
        controller: "baseline (DISCON) linearised: rotor and generator inertia, torque law on the filtered speed, gain-scheduled PI pitch (schedule linearised in the pitch)",
        structure: RnaStructureSettings::of(tower, &r.body, point_mass_frequency_hz),
        equivalent_linearisation: case
            .equivalence
            .as_ref()
            .map(super::turbine::EquivalenceSettings::of),
        dynamic_inflow: DynamicInflowSettings::of(lin, &case.mode),
    }
}

impl AnalyticProblem {
    /// The RNA mode under the linearised turbine at the wind load's mean speed, and its
    /// sections when asked for.
    #[allow(clippy::type_complexity)]
    fn rotor_response(
        &self,
        r: &RotorAerodynamics,
        system: &crate::model::structure::ModalSystem,
    ) -> Result<
        (
            ResponseMoments,
            ForceSummary,
            RotorSettings,
            RnaMode,
            Option<SectionsOutcome>,
            super::turbine::RotorSpectra,
        ),
        StudyError,
    > {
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
        let tower = r.tower(model, *mode)?;
        let case = r.case(&tower, wind)?;
        let hub = &case.response;
        let moments = ResponseMoments {
            mean_m: hub.mean_m,
            std_m: hub.std_m,
            std_m_per_s: hub.std_m_per_s,
            std_m_per_s2: hub.std_m_per_s2,
            relative_error_estimate: hub.relative_error_estimate,
            evaluations: hub.evaluations,
        };
        let force = ForceSummary {
            mean_n: case.linear.mean_thrust_n,
            std_n: hub.thrust_std_n,
            spectrum: "rotor".into(),
            ar1_phi: None,
            ar1_noise_std_n: None,
        };
        let settings = rotor_settings(
            r,
            &case,
            &tower,
            system.oscillator.natural_frequency_rad_per_s() / (2.0 * std::f64::consts::PI),
        );
        let sections = self
            .sections
            .as_ref()
            .map(|plan| case.sections(&tower, plan, true))
            .transpose()?;
        let spectra = case.spectra();
        Ok((
            moments,
            force,
            settings,
            tower.solved().clone(),
            sections,
            spectra,
        ))
    }

    /// The grids it fills and the spectral integrals' work (a few hundred thousand evaluations
    /// at most): milliseconds.
    pub fn needs(&self) -> Needs {
        let g = &self.grid;
        let points = 4 * g.grid_points + 2 * g.joint_grid_points + g.joint_grid_points.pow(2);
        Needs {
            memory_bytes: 8 * points as u128,
            work: points as u128,
        }
    }

    /// Solves the problem.
    pub fn solve(&self, observer: &dyn Observer) -> Result<AnalyticOutcome, StudyError> {
        observer.report(0.0, "modal model");
        let system = self.structure.modal()?;
        observer.report(0.3, "force spectrum");
        let load = self
            .load
            .sampled(&system, self.structure.mode(), self.time_step_s)?;
        let (Some(spectrum), Some(force)) = (load.spectrum(), load.summary()) else {
            return Err(StudyError::invalid(Part::Load, "not a Gaussian load"));
        };
        let modal_load = ModalLoad {
            oscillator: system.oscillator,
            participation: system.participation,
            mean_force_n: load.mean_n(),
            spectrum,
        };
        observer.report(0.6, "spectral integrals");
        // With the rotor its integrals run to ROTOR_RELATIVE_TOLERANCE (the thesis' to 1e-10,
        // as its goldens).
        let quadrature = match &self.rotor {
            None => QuadratureConfig::default(),
            Some(_) => QuadratureConfig {
                relative_tolerance: ROTOR_RELATIVE_TOLERANCE,
                ..QuadratureConfig::default()
            },
        };
        let mut rotor_sections = None;
        let mut rotor_spectra = None;
        let mut oscillator = OscillatorSummary::of(&system.oscillator, system.participation);
        let (moments, discrete, force, rotor) = match &self.rotor {
            None => (
                response_moments(&modal_load, quadrature)?,
                discrete_time_moments(&modal_load)?,
                force,
                None,
            ),
            Some(r) => {
                let (moments, force, settings, m, sections, spectra) =
                    self.rotor_response(r, &system)?;
                rotor_sections = sections;
                rotor_spectra = Some(spectra);
                oscillator = OscillatorSummary::of(
                    &Oscillator {
                        mass_kg: m.modal_mass_kg,
                        stiffness_n_per_m: m.modal_stiffness_n_per_m,
                        damping_kg_per_s: m.modal_damping_kg_per_s,
                    },
                    m.top(),
                );
                (moments, None, force, Some(settings))
            }
        };
        let discrete: Option<DiscreteMoments> = discrete;
        let (displacement, velocity, joint_pdf, upcrossing) =
            gaussian_documents(&moments, &self.grid);
        let mut warnings = system.warnings.clone();
        warnings.extend(self.aerodynamics_note.iter().cloned());
        let sections = match (&self.sections, &self.structure, &system.analysis) {
            _ if rotor_sections.is_some() => rotor_sections,
            (Some(plan), Structure::Tower { model, .. }, Some(analysis)) => {
                observer.report(0.8, "sections");
                let outcome =
                    analytic_sections(model, analysis, plan, load.mean_n(), spectrum, true)?;
                warnings.extend(outcome.warnings.iter().cloned());
                Some(outcome)
            }
            _ => None,
        };
        observer.report(1.0, "done");
        Ok(AnalyticOutcome {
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
            oscillator,
            extremes: sections.as_ref().map(|o| o.top.extremes.clone()),
            sections: sections.map(|o| o.sections.into_iter().map(|s| s.document).collect()),
            warnings,
            rotor_spectra,
            settings: AnalyticSettings {
                sections: self.sections.as_ref().map(SectionPlan::settings),
                structure: system.settings,
                wind: self.load.wind().copied(),
                time_step_s: self.time_step_s,
                grid: self.grid,
                aerodynamics: if rotor.is_some() { "rotor" } else { "thesis" },
                rotor,
                integration: IntegrationSettings {
                    method: "adaptive Gauss-Kronrod (7, 15), breakpoints at ω₀(1 ± ζ), ω₀(1 ± 3ζ), ω₀(1 ± 20ζ) and the spectrum's corner (with the rotor: the blade-passing harmonics); Kaimal to ∞ (mapped tail), sampled forces to Nyquist π/Δt",
                    relative_tolerance: quadrature.relative_tolerance,
                    relative_error_estimate: moments.relative_error_estimate,
                    evaluations: moments.evaluations,
                },
            },
        })
    }
}
