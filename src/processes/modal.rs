//! Process `modal`: natural frequencies, shapes and modal properties of a tower (MODEL.md §2).

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use super::inputs::{
    resolve_structure, DiscretisationInput, Structure, StructureInput, TowerModel,
};
use super::offshore::{resolve_elastodyn, resolve_monopile, BeamStructure};
use super::process::{Limits, Prepared, Process, ProcessError};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use crate::observe::Observer;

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
        if raw.structure.monopile.is_some() || raw.structure.elastodyn.is_some() {
            return prepare_beam(&raw);
        }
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
            Structure::Tower { model, .. } => Ok(Box::new(ModalRun {
                tower: model,
                max_modes: raw.options.modes.map(|m| m as usize),
            })),
            Structure::Sdof(_) => Err(ProcessError::field(
                "/inputs/structure/sdof",
                "modal analysis needs a tower; an SDOF's frequency is √(k/m)/(2π)",
            )),
        }
    }
}

/// Elements of a beam structure (monopile, ElastoDyn tower) by default: one per metre or so of
/// a 100 m structure; its lowest modes are then converged to better than 1e-8.
pub const DEFAULT_BEAM_ELEMENTS: u64 = 120;
/// Most elements of a beam structure: the flexibility form's round-off grows with the mesh
/// (1e-9 of f₁ at 100 elements, ~1e-6 at 400), beyond its discretisation error.
pub const MAX_BEAM_ELEMENTS: u64 = 400;

struct BeamModalRun {
    structure: BeamStructure,
    elements: usize,
    max_modes: usize,
}

fn prepare_beam(raw: &ModalInputs) -> Result<Box<dyn Prepared>, ProcessError> {
    let p = "/inputs/structure";
    let s = &raw.structure;
    let mut checks = Checks::new();
    let given = [
        ("tower", s.tower.is_some()),
        ("sdof", s.sdof.is_some()),
        ("monopile", s.monopile.is_some()),
        ("elastodyn", s.elastodyn.is_some()),
    ];
    let names: Vec<&str> = given.iter().filter(|g| g.1).map(|g| g.0).collect();
    if names.len() > 1 {
        checks.error(
            p,
            format!("give one structure, not {}", names.join(" and ")),
        );
    }
    for (field, present) in [
        ("dofs", raw.discretisation.dofs.is_some()),
        ("stiffness", raw.discretisation.stiffness.is_some()),
    ] {
        if present {
            checks.error(
                format!("/inputs/discretisation/{field}"),
                "a beam structure takes `elements` only (its modes are given at the element nodes)",
            );
        }
    }
    let elements = raw.discretisation.elements.unwrap_or(DEFAULT_BEAM_ELEMENTS);
    checks.count(
        "/inputs/discretisation/elements",
        elements,
        4,
        MAX_BEAM_ELEMENTS,
    );
    if let Some(m) = raw.options.modes {
        checks.count("/inputs/options/modes", m, 1, 20);
    }
    let structure = match (&s.monopile, &s.elastodyn) {
        (Some(m), _) => resolve_monopile(m, &mut checks),
        (None, Some(e)) => resolve_elastodyn(e, &mut checks),
        (None, None) => None,
    };
    checks.finish()?;
    let structure = structure.ok_or_else(|| ProcessError::field(p, "no structure"))?;
    Ok(Box::new(BeamModalRun {
        structure,
        elements: elements as usize,
        max_modes: raw.options.modes.unwrap_or(6) as usize,
    }))
}

impl Prepared for BeamModalRun {
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        progress.report(0.0, "modal analysis of the beam");
        let beam = &self.structure.beam;
        let modes = beam.modes(self.elements, self.max_modes)?;
        let zeta = self.structure.damping_ratio;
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
        let heights = beam.node_heights_m(self.elements);
        let nodal = beam.nodal_masses_kg(self.elements);
        let mesh_elements = nodal.len() - 1;
        let results = ModalResults {
            process: "modal".into(),
            modes: documents,
            elevations_m: Some(
                heights
                    .iter()
                    .map(|z| z + self.structure.base_elevation_m)
                    .collect(),
            ),
            heights_m: heights,
            total_mass_kg: nodal.iter().sum(),
            lumped_masses_kg: nodal,
            top_flexibility_m_per_n: beam.top_flexibility_m_per_n(self.elements)?,
            discarded_eigenvalues_rad2_per_s2: Vec::new(),
            warnings: Vec::new(),
            settings: serde_json::json!({
                "structure": self.structure,
                "elements_requested": self.elements,
                "elements": mesh_elements,
                "model": "Euler-Bernoulli Hermite elements with consistent mass; shapes are the \
                          lateral displacement at the element nodes (heights_m from the base, \
                          elevations_m from the still water level); lumped_masses_kg are the \
                          nodes' tributary masses",
            }),
        };
        let results = serde_json::to_value(results).expect("results serialise");
        progress.report(1.0, "done");
        Ok(results)
    }
}

impl Prepared for ModalRun {
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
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
            elevations_m: None,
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
