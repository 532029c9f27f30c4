//! Process `modal`: natural frequencies, shapes and modal properties of a tower (MODEL.md §2).

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use super::inputs::{
    resolve_structure, DiscretisationInput, ResolvedStructure, StructureInput, TowerModel,
};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use super::{Limits, Prepared, Process, ProcessError, Progress};

/// Inputs of `modal`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalInputs {
    /// A tower (`mode` is ignored here: every physical mode is returned).
    pub structure: StructureInput,
    #[serde(default)]
    pub discretisation: DiscretisationInput,
    #[serde(default)]
    pub options: ModalOptions,
}

/// Options of `modal`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalOptions {
    /// How many of the lowest modes to return (default all physical modes).
    #[schema(minimum = 1)]
    pub modes: Option<u64>,
}

/// One mode of the results document.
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

/// Results document of `modal`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ModalResults {
    pub process: String,
    pub modes: Vec<ModeDocument>,
    /// DOF heights, bottom to top.
    pub heights_m: Vec<f64>,
    pub lumped_masses_kg: Vec<f64>,
    pub total_mass_kg: f64,
    /// Flexibility of the top DOF under a unit top load.
    pub top_flexibility_m_per_n: f64,
    /// Non-positive eigenvalues excluded from `modes`.
    pub discarded_eigenvalues_rad2_per_s2: Vec<f64>,
    pub warnings: Vec<String>,
    /// The tower and discretisation that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: Value,
}

pub struct ModalProcess;

struct ModalRun {
    tower: TowerModel,
    max_modes: Option<usize>,
}

impl Process for ModalProcess {
    fn id(&self) -> &'static str {
        "modal"
    }
    fn title(&self) -> &'static str {
        "Modal analysis of a tower"
    }
    fn description(&self) -> &'static str {
        "Lumped-mass tower, stiffness from Euler-Bernoulli beam elements or the thesis \
         flexibility matrix; natural frequencies, max-normalised shapes, modal mass, stiffness \
         and damping. Non-positive eigenvalues are reported as warnings, never as modes."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<ModalInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<ModalResults>()
    }
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: ModalInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
        if let Some(t) = raw.discretisation.time_step_s {
            checks.finite_value("/inputs/discretisation/time_step_s", t);
        }
        if let Some(m) = raw.options.modes {
            checks.count("/inputs/options/modes", m, 1, super::inputs::MAX_DOFS);
        }
        checks.finish()?;
        match super::inputs::resolved(structure)? {
            ResolvedStructure::Tower { model, .. } => Ok(Box::new(ModalRun {
                tower: model,
                max_modes: raw.options.modes.map(|m| m as usize),
            })),
            ResolvedStructure::Sdof(_) => Err(ProcessError::field(
                "/inputs/structure/sdof",
                "modal analysis needs a tower; an SDOF's frequency is √(k/m)/(2π)",
            )),
        }
    }
}

impl Prepared for ModalRun {
    fn run(&self, progress: &dyn Progress) -> Result<Value, ProcessError> {
        progress.report(0.0, "modal analysis");
        let analysis = self.tower.analyse()?;
        let zeta = self.tower.params.damping_ratio;
        let modes = analysis
            .modal
            .modes
            .iter()
            .take(self.max_modes.unwrap_or(usize::MAX))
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
        let results = ModalResults {
            process: "modal".into(),
            modes,
            heights_m: analysis.lumped.heights_m.clone(),
            total_mass_kg: analysis.lumped.lumped_masses_kg.iter().sum(),
            lumped_masses_kg: analysis.lumped.lumped_masses_kg.clone(),
            top_flexibility_m_per_n: analysis.top_flexibility_m_per_n,
            discarded_eigenvalues_rad2_per_s2: analysis.modal.discarded_eigenvalues.clone(),
            warnings: analysis.warnings.clone(),
            settings: serde_json::json!({ "tower": self.tower }),
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}
