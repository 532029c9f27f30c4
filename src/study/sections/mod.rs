//! Section stresses, fatigue and extremes (FATIGUE.md §1–§4): what a route computes at
//! heights along the tower from its modal response — the plan (heights, modes, S–N curve,
//! extremes), the documents every route fills in, and one file per route: the analytic
//! superposition of coherent modes ([`analytic`]), Monte Carlo records of the modal coordinates
//! ([`monte_carlo`]) and the PDE's one solved mode as a linear image ([`pde`]).

pub mod analytic;
pub mod monte_carlo;
pub mod pde;

use serde::Serialize;
use utoipa::ToSchema;

use super::documents::linspace;
use crate::fatigue::assess::{FatigueSettings, SectionFatigue};
use crate::fatigue::extremes::{CrossingModel, MaxDistribution};
use crate::fatigue::sn::REFERENCE_THICKNESS_M;
use crate::fatigue::spectral::Moments;
use crate::model::law::normal_pdf;
use crate::model::modal::Mode;
use crate::model::sections::{modal_moment_shape, Section};
use crate::model::structure::TowerAnalysis;
use crate::model::ModelError;

/// Points of the stress PDFs and up-crossing tables.
pub const PDF_POINTS: usize = 201;
/// Half-width of the Gaussian stress grids, standard deviations.
pub const PDF_STD_RANGE: f64 = 6.0;

/// The extremes settings in force.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExtremesSettings {
    pub duration_s: f64,
    pub quantiles: Vec<f64>,
    pub return_period_years: f64,
}

/// What sections, fatigue and extremes a run computes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionPlan {
    pub heights_m: Vec<f64>,
    pub modes: Vec<usize>,
    pub fatigue: FatigueSettings,
    pub sn_curve: String,
    pub extremes: ExtremesSettings,
}

/// The settings block results carry for sections.
#[derive(Debug, Clone, Serialize)]
pub struct SectionsSettings {
    pub heights_m: Vec<f64>,
    pub modes: Vec<usize>,
    pub sn_curve: String,
    pub curve: crate::fatigue::sn::SnCurve,
    pub scf: f64,
    pub thickness_exponent: Option<f64>,
    pub thickness_reference_m: f64,
    pub wohler_exponent: f64,
    pub reference_cycles: f64,
    pub del: &'static str,
    pub damage: &'static str,
    pub stress: &'static str,
    pub extremes: ExtremesSettings,
}

impl SectionPlan {
    /// The settings block of results that carry these sections.
    pub fn settings(&self) -> SectionsSettings {
        SectionsSettings {
            heights_m: self.heights_m.clone(),
            modes: self.modes.clone(),
            sn_curve: self.sn_curve.clone(),
            curve: self.fatigue.curve,
            scf: self.fatigue.scf,
            thickness_exponent: self.fatigue.thickness_exponent,
            thickness_reference_m: REFERENCE_THICKNESS_M,
            wohler_exponent: self.fatigue.wohler_exponent,
            reference_cycles: self.fatigue.reference_cycles,
            del: "nominal stress range (no SCF, no thickness factor), 1 Hz convention: N_eq = T cycles per T seconds",
            damage: "Palmgren-Miner on nominal range x SCF x thickness factor",
            stress: "outer-fibre fore-aft bending stress M (D/2)/I; self-weight axial stress not included",
            extremes: self.extremes.clone(),
        }
    }
}

/// Bending moment at a section.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct MomentDocument {
    pub mean_n_m: f64,
    pub std_n_m: f64,
}

/// A stress density.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StressPdf {
    pub stress_mpa: Vec<f64>,
    /// 1/MPa.
    pub density: Vec<f64>,
}

/// One-sided stress PSD on angular frequency.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StressPsd {
    pub omega_rad_per_s: Vec<f64>,
    /// MPa²·s/rad.
    pub psd_mpa2_s_per_rad: Vec<f64>,
}

/// Up-crossing rates of the stress.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StressUpcrossing {
    pub levels_mpa: Vec<f64>,
    pub rate_per_s: Vec<f64>,
}

/// The outer-fibre fore-aft bending stress at a section (self-weight not included).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct StressDocument {
    pub mean_mpa: f64,
    pub std_mpa: f64,
    pub pdf: StressPdf,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psd: Option<StressPsd>,
    pub upcrossing: StressUpcrossing,
}

/// The maximum stress in the short-term period.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SectionExtremes {
    pub duration_s: f64,
    pub stress_max_mpa: MaxDistribution,
}

/// One section's results.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SectionDocument {
    pub height_m: f64,
    pub diameter_m: f64,
    pub thickness_m: f64,
    /// (D/2)/I × 10⁻⁶: MPa per N·m of moment.
    pub stress_per_moment_mpa_per_n_m: f64,
    pub moment: MomentDocument,
    pub stress: StressDocument,
    pub fatigue: SectionFatigue,
    pub extremes: SectionExtremes,
}

/// The maximum of the top displacement in the short-term period.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ExtremesDocument {
    pub duration_s: f64,
    pub displacement_max_m: MaxDistribution,
}

/// A section's results with its stress' crossing model (for the lifetime's long-term extremes).
#[derive(Debug, Clone)]
pub struct SectionResult {
    pub document: SectionDocument,
    pub crossing: CrossingModel,
}

/// The top displacement behind the long-term PDF and the displacement extremes.
#[derive(Debug, Clone)]
pub struct TopResult {
    pub x_m: Vec<f64>,
    pub density: Vec<f64>,
    pub crossing: CrossingModel,
    pub extremes: ExtremesDocument,
}

/// Everything one load case gives the sections.
#[derive(Debug, Clone)]
pub struct SectionsOutcome {
    pub sections: Vec<SectionResult>,
    pub top: TopResult,
    pub warnings: Vec<String>,
}

/// The modes of `plan` from the analysis.
pub(crate) fn plan_modes<'a>(
    analysis: &'a TowerAnalysis,
    plan: &SectionPlan,
) -> Result<Vec<&'a Mode>, ModelError> {
    plan.modes.iter().map(|m| analysis.mode(*m)).collect()
}

/// MPa of outer-fibre stress at `section` per unit modal coordinate of each mode.
pub fn modal_stress(analysis: &TowerAnalysis, modes: &[&Mode], section: &Section) -> Vec<f64> {
    let lumped = &analysis.lumped;
    modes
        .iter()
        .map(|m| {
            section.stress_mpa(modal_moment_shape(
                m,
                &lumped.lumped_masses_kg,
                &lumped.heights_m,
                section.height_m,
            ))
        })
        .collect()
}

pub(crate) fn top_height(analysis: &TowerAnalysis) -> f64 {
    analysis.lumped.heights_m.last().copied().unwrap_or(0.0)
}

pub(crate) fn gaussian_pdf(mean: f64, std: f64) -> StressPdf {
    if std <= 0.0 {
        return StressPdf {
            stress_mpa: Vec::new(),
            density: Vec::new(),
        };
    }
    let s = linspace(
        mean - PDF_STD_RANGE * std,
        mean + PDF_STD_RANGE * std,
        PDF_POINTS,
    );
    StressPdf {
        density: s.iter().map(|x| normal_pdf(*x, mean, std)).collect(),
        stress_mpa: s,
    }
}

pub(crate) fn tabulate(crossing: &CrossingModel, levels: Vec<f64>) -> StressUpcrossing {
    StressUpcrossing {
        rate_per_s: levels.iter().map(|a| crossing.rate_hz(*a)).collect(),
        levels_mpa: levels,
    }
}

/// A section whose stress is identically zero: empty densities and tables, no damage.
pub(crate) fn zero_section(section: &Section, plan: &SectionPlan) -> SectionResult {
    let e = &plan.extremes;
    let crossing = CrossingModel::Gaussian {
        mean: 0.0,
        std: 0.0,
        nu0_hz: 0.0,
    };
    let zero = Moments {
        l0: 0.0,
        l1: 0.0,
        l2: 0.0,
        l4: 0.0,
    };
    let document = section_document(
        section,
        0.0,
        0.0,
        StressPdf {
            stress_mpa: Vec::new(),
            density: Vec::new(),
        },
        None,
        StressUpcrossing {
            levels_mpa: Vec::new(),
            rate_per_s: Vec::new(),
        },
        SectionFatigue::spectral(&zero, &plan.fatigue, section.thickness_m, false),
        SectionExtremes {
            duration_s: e.duration_s,
            stress_max_mpa: crossing.max_distribution(e.duration_s, &e.quantiles),
        },
    );
    SectionResult { document, crossing }
}

/// A section's document from its parts.
#[allow(clippy::too_many_arguments)]
pub(crate) fn section_document(
    section: &Section,
    mean_mpa: f64,
    std_mpa: f64,
    pdf: StressPdf,
    psd: Option<StressPsd>,
    upcrossing: StressUpcrossing,
    fatigue: SectionFatigue,
    extremes: SectionExtremes,
) -> SectionDocument {
    let per_moment = section.stress_mpa(1.0);
    SectionDocument {
        height_m: section.height_m,
        diameter_m: section.diameter_m,
        thickness_m: section.thickness_m,
        stress_per_moment_mpa_per_n_m: per_moment,
        moment: MomentDocument {
            mean_n_m: mean_mpa / per_moment,
            std_n_m: std_mpa / per_moment,
        },
        stress: StressDocument {
            mean_mpa,
            std_mpa,
            pdf,
            psd,
            upcrossing,
        },
        fatigue,
        extremes,
    }
}
