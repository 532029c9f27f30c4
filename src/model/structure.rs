//! The structures the onshore routes solve (MODEL.md §1–2): a tower — a preset or custom tube,
//! discretised into lumped DOFs with beam-element or the thesis' flexibility-matrix stiffness —
//! in one of its modes, or a single-degree-of-freedom oscillator; their modal system (the
//! oscillator of the mode, its value at the top) and the hub height a wind load is taken at.

use std::sync::OnceLock;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::beam::Beam;
use super::drag::{DragParams, ModalDrag};
use super::modal::{modal_analysis, ModalAnalysis, Mode};
use super::monopile::Monopile;
use super::oscillator::Oscillator;
use super::presets;
use super::stiffness::{beam_flexibility, flexibility_from_rows, stiffness_from_flexibility};
use super::tower::{LumpedTower, TowerParams};
use super::ModelError;

/// How the lateral stiffness is obtained (MODEL.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum StiffnessRoute {
    /// Euler–Bernoulli beam elements condensed to the DOFs (default).
    #[default]
    BeamFe,
    /// The thesis' table 11 inverted (preset `nrel5mw-thesis`, 20 DOFs only).
    FlexibilityMatrix,
}

/// A tower ready for modal analysis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TowerModel {
    /// The preset's name, or `"custom"`.
    pub name: String,
    pub params: TowerParams,
    pub dofs: usize,
    pub stiffness: StiffnessRoute,
    /// Beam elements (beam-fe route only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
}

/// A tower after modal analysis.
#[derive(Debug, Clone)]
pub struct TowerAnalysis {
    pub lumped: LumpedTower,
    /// The condensed lateral stiffness, N/m.
    pub stiffness: nalgebra::DMatrix<f64>,
    pub modal: ModalAnalysis,
    pub top_flexibility_m_per_n: f64,
    pub warnings: Vec<String>,
}

impl TowerModel {
    /// Physical modes this model has (the thesis flexibility matrix: 18 of its 20).
    pub fn available_modes(&self) -> usize {
        match self.stiffness {
            StiffnessRoute::BeamFe => self.dofs,
            StiffnessRoute::FlexibilityMatrix => flexibility_matrix_mode_count(),
        }
    }

    /// Discretises, builds the stiffness and solves the eigenproblem.
    pub fn analyse(&self) -> Result<TowerAnalysis, ModelError> {
        let lumped = self.params.discretise(self.dofs);
        let flex = match self.stiffness {
            StiffnessRoute::BeamFe => beam_flexibility(
                &self.params,
                self.dofs,
                self.elements.unwrap_or(2 * self.dofs),
            )?,
            StiffnessRoute::FlexibilityMatrix => {
                flexibility_from_rows(presets::nrel5mw_thesis_flexibility())
            }
        };
        let k = stiffness_from_flexibility(&flex)?;
        let modal = modal_analysis(&k, &lumped.lumped_masses_kg, self.params.damping_ratio)?;
        let mut warnings = Vec::new();
        if !modal.discarded_eigenvalues.is_empty() {
            warnings.push(format!(
                "the stiffness matrix is not positive definite: {} non-positive eigenvalue(s) \
                 ω² = [{}] rad²/s² were discarded and are not reported as modes",
                modal.discarded_eigenvalues.len(),
                modal
                    .discarded_eigenvalues
                    .iter()
                    .map(|l| format!("{l:.6e}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        let n = self.dofs;
        Ok(TowerAnalysis {
            lumped,
            stiffness: k,
            modal,
            top_flexibility_m_per_n: flex[(n - 1, n - 1)],
            warnings,
        })
    }
}

impl TowerAnalysis {
    /// The 1-based physical mode `mode`.
    pub fn mode(&self, mode: usize) -> Result<&Mode, ModelError> {
        self.modal
            .modes
            .get(mode.wrapping_sub(1))
            .ok_or(ModelError::ModeOutOfRange {
                requested: mode,
                available: self.modal.modes.len(),
            })
    }

    /// The modal equation of `mode`: M̃, C̃, K̃.
    pub fn oscillator(&self, mode: usize) -> Result<Oscillator, ModelError> {
        let m = self.mode(mode)?;
        Ok(Oscillator {
            mass_kg: m.modal_mass_kg,
            stiffness_n_per_m: m.modal_stiffness_n_per_m,
            damping_kg_per_s: m.modal_damping_kg_per_s,
        })
    }

    /// Quadratic drag along the tower projected on `mode` (MODEL.md §7).
    pub fn project_drag(&self, mode: usize, params: &DragParams) -> Result<ModalDrag, ModelError> {
        Ok(ModalDrag::project(
            &self.lumped,
            &self.mode(mode)?.shape,
            params,
        ))
    }
}

/// Physical modes of the thesis flexibility matrix (18 of 20; computed once).
pub fn flexibility_matrix_mode_count() -> usize {
    static COUNT: OnceLock<usize> = OnceLock::new();
    *COUNT.get_or_init(|| {
        let model = TowerModel {
            name: presets::NREL5MW_THESIS.into(),
            params: presets::nrel5mw_thesis_tower(),
            dofs: 20,
            stiffness: StiffnessRoute::FlexibilityMatrix,
            elements: None,
        };
        model.analyse().map(|a| a.modal.modes.len()).unwrap_or(0)
    })
}

/// The structure of an onshore route: a tower in one of its modes, or an SDOF.
#[derive(Debug, Clone)]
pub enum Structure {
    Tower { model: TowerModel, mode: usize },
    Sdof(Oscillator),
}

/// What produced a structure's numbers, as its results state it.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum StructureSettings {
    Sdof {
        sdof: Oscillator,
    },
    Tower {
        tower: TowerModel,
        mode: usize,
        frequency_hz: f64,
    },
}

/// The oscillator a route solves, with the structure's analysis behind it.
#[derive(Debug, Clone)]
pub struct ModalSystem {
    /// The modal equation (an SDOF: itself).
    pub oscillator: Oscillator,
    /// φ_top of the mode: the top displacement per unit modal coordinate (1 for an SDOF).
    pub participation: f64,
    /// The tower's analysis (`None` for an SDOF).
    pub analysis: Option<TowerAnalysis>,
    pub warnings: Vec<String>,
    pub settings: StructureSettings,
}

impl Structure {
    /// The hub height a wind load on this structure is taken at: the tower's, or the thesis'
    /// 90.55 m for an SDOF.
    pub fn hub_height_m(&self) -> f64 {
        match self {
            Self::Tower { model, .. } => model.params.hub_height_m,
            Self::Sdof(_) => presets::thesis_hub_height_m(),
        }
    }

    /// The 1-based mode solved (1 for an SDOF).
    pub fn mode(&self) -> usize {
        match self {
            Self::Tower { mode, .. } => *mode,
            Self::Sdof(_) => 1,
        }
    }

    /// The tower, if this is one.
    pub fn tower(&self) -> Option<&TowerModel> {
        match self {
            Self::Tower { model, .. } => Some(model),
            Self::Sdof(_) => None,
        }
    }

    /// Runs the modal analysis (a tower) and returns the oscillator of the solved mode.
    pub fn modal(&self) -> Result<ModalSystem, ModelError> {
        match self {
            Self::Sdof(osc) => Ok(ModalSystem {
                oscillator: *osc,
                participation: 1.0,
                analysis: None,
                warnings: Vec::new(),
                settings: StructureSettings::Sdof { sdof: *osc },
            }),
            Self::Tower { model, mode } => {
                let analysis = model.analyse()?;
                let m = analysis.mode(*mode)?;
                Ok(ModalSystem {
                    oscillator: analysis.oscillator(*mode)?,
                    participation: m.top(),
                    warnings: analysis.warnings.clone(),
                    settings: StructureSettings::Tower {
                        tower: model.clone(),
                        mode: *mode,
                        frequency_hz: m.frequency_hz,
                    },
                    analysis: Some(analysis),
                })
            }
        }
    }
}

impl ModalSystem {
    /// The oscillator in the output coordinate u = φ_top η driven by the load itself: a top
    /// force enters the modal equation as φ_top F (scale φ_top²), a modal force as itself
    /// (scale φ_top).
    pub fn in_output_coordinate(&self, load_at_top: bool) -> Option<Oscillator> {
        let phi = self.participation;
        let scale = phi * if load_at_top { phi } else { 1.0 };
        (scale > 0.0).then(|| Oscillator {
            mass_kg: self.oscillator.mass_kg / scale,
            damping_kg_per_s: self.oscillator.damping_kg_per_s / scale,
            stiffness_n_per_m: self.oscillator.stiffness_n_per_m / scale,
        })
    }
}

/// A resolved beam structure and what produced it.
#[derive(Debug, Clone, Serialize)]
pub struct BeamStructure {
    pub name: String,
    pub beam: Beam,
    pub damping_ratio: f64,
    /// Elevation of the beam's base relative to the still water level (−depth for a monopile,
    /// 0 for a tower), m.
    pub base_elevation_m: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monopile: Option<Monopile>,
}
