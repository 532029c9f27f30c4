//! Modal analysis (MODEL.md §2): natural frequencies, max-normalised shapes and modal mass,
//! stiffness and damping of a lumped tower (beam elements or the thesis' flexibility matrix)
//! or of a beam structure (a tower on a monopile, an ElastoDyn tower).

use serde::Serialize;
use utoipa::ToSchema;

use super::error::StudyError;
use crate::model::structure::{BeamStructure, TowerModel};
use crate::observe::Observer;

/// A modal problem.
#[derive(Debug, Clone)]
pub enum ModalProblem {
    /// A lumped tower and how many of its lowest modes to report (all physical ones when
    /// `None`).
    Tower {
        tower: TowerModel,
        max_modes: Option<usize>,
    },
    /// A beam on `elements` elements and its `max_modes` lowest modes.
    Beam {
        structure: BeamStructure,
        elements: usize,
        max_modes: usize,
    },
}

/// One mode.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ModeDocument {
    pub mode: usize,
    pub frequency_hz: f64,
    pub angular_frequency_rad_per_s: f64,
    pub period_s: f64,
    pub modal_mass_kg: f64,
    pub modal_stiffness_n_per_m: f64,
    pub modal_damping_kg_per_s: f64,
    pub damping_ratio: f64,
    /// One value per DOF, bottom to top; max |φ| = 1 with that entry positive.
    pub shape: Vec<f64>,
}

/// What produced a modal outcome.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum ModalSettings {
    Tower {
        tower: TowerModel,
    },
    Beam {
        structure: BeamStructure,
        elements_requested: usize,
        elements: usize,
        model: &'static str,
    },
}

/// The outcome of a modal analysis.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ModalOutcome {
    pub modes: Vec<ModeDocument>,
    /// DOF heights, bottom to top.
    pub heights_m: Vec<f64>,
    /// The same from the still water level (monopile and ElastoDyn structures).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevations_m: Option<Vec<f64>>,
    pub lumped_masses_kg: Vec<f64>,
    pub total_mass_kg: f64,
    /// Flexibility of the top DOF under a unit top load.
    pub top_flexibility_m_per_n: f64,
    /// Non-positive eigenvalues excluded from `modes`.
    pub discarded_eigenvalues_rad2_per_s2: Vec<f64>,
    pub warnings: Vec<String>,
    /// The structure and discretisation that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: ModalSettings,
}

impl ModalProblem {
    /// Solves the eigenproblem.
    pub fn solve(&self, observer: &dyn Observer) -> Result<ModalOutcome, StudyError> {
        let outcome = match self {
            Self::Tower { tower, max_modes } => {
                observer.report(0.0, "modal analysis");
                tower_modes(tower, *max_modes)?
            }
            Self::Beam {
                structure,
                elements,
                max_modes,
            } => {
                observer.report(0.0, "modal analysis of the beam");
                beam_modes(structure, *elements, *max_modes)?
            }
        };
        observer.report(1.0, "done");
        Ok(outcome)
    }
}

fn tower_modes(tower: &TowerModel, max_modes: Option<usize>) -> Result<ModalOutcome, StudyError> {
    let analysis = tower.analyse()?;
    let zeta = tower.params.damping_ratio;
    let modes = analysis
        .modal
        .modes
        .iter()
        .take(max_modes.unwrap_or(usize::MAX))
        .map(|m| ModeDocument {
            mode: m.mode,
            frequency_hz: m.frequency_hz,
            angular_frequency_rad_per_s: m.angular_frequency_rad_per_s,
            period_s: 1.0 / m.frequency_hz,
            modal_mass_kg: m.modal_mass_kg,
            modal_stiffness_n_per_m: m.modal_stiffness_n_per_m,
            modal_damping_kg_per_s: m.modal_damping_kg_per_s,
            damping_ratio: zeta,
            shape: m.shape.clone(),
        })
        .collect();
    Ok(ModalOutcome {
        modes,
        heights_m: analysis.lumped.heights_m.clone(),
        elevations_m: None,
        total_mass_kg: analysis.lumped.lumped_masses_kg.iter().sum(),
        lumped_masses_kg: analysis.lumped.lumped_masses_kg.clone(),
        top_flexibility_m_per_n: analysis.top_flexibility_m_per_n,
        discarded_eigenvalues_rad2_per_s2: analysis.modal.discarded_eigenvalues.clone(),
        warnings: analysis.warnings.clone(),
        settings: ModalSettings::Tower {
            tower: tower.clone(),
        },
    })
}

fn beam_modes(
    structure: &BeamStructure,
    elements: usize,
    max_modes: usize,
) -> Result<ModalOutcome, StudyError> {
    let beam = &structure.beam;
    let modes = beam.modes(elements, max_modes)?;
    let zeta = structure.damping_ratio;
    let documents: Vec<ModeDocument> = modes
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let omega = 2.0 * std::f64::consts::PI * m.frequency_hz;
            ModeDocument {
                mode: i + 1,
                frequency_hz: m.frequency_hz,
                angular_frequency_rad_per_s: omega,
                period_s: 1.0 / m.frequency_hz,
                modal_mass_kg: m.modal_mass_kg,
                modal_stiffness_n_per_m: omega * omega * m.modal_mass_kg,
                modal_damping_kg_per_s: 2.0 * zeta * omega * m.modal_mass_kg,
                damping_ratio: zeta,
                shape: m.shape.clone(),
            }
        })
        .collect();
    let heights = beam.node_heights_m(elements);
    let nodal = beam.nodal_masses_kg(elements);
    let mesh_elements = nodal.len() - 1;
    Ok(ModalOutcome {
        modes: documents,
        elevations_m: Some(
            heights
                .iter()
                .map(|z| z + structure.base_elevation_m)
                .collect(),
        ),
        heights_m: heights,
        total_mass_kg: nodal.iter().sum(),
        lumped_masses_kg: nodal,
        top_flexibility_m_per_n: beam.top_flexibility_m_per_n(elements)?,
        discarded_eigenvalues_rad2_per_s2: Vec::new(),
        warnings: Vec::new(),
        settings: ModalSettings::Beam {
            structure: structure.clone(),
            elements_requested: elements,
            elements: mesh_elements,
            model: "Euler-Bernoulli Hermite elements with consistent mass; shapes are the \
                    lateral displacement at the element nodes (heights_m from the base, \
                    elevations_m from the still water level); lumped_masses_kg are the \
                    nodes' tributary masses",
        },
    })
}
