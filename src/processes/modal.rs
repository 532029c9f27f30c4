//! Process `modal`: natural frequencies, shapes and modal properties of a tower (MODEL.md §2).

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::aerodynamics::{
    monopile_has_rotor, resolve_structure_aerodynamics, AerodynamicsInput, NREL5MW_RNA_MASS_KG,
};
use super::input::Checks;
use super::input::{resolve_elastodyn, resolve_monopile};
use super::input::{resolve_structure, DiscretisationInput, Structure, StructureInput};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
use crate::study::modal::{ModalOutcome, ModalProblem};

/// Inputs of `modal`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"structure": {"tower": "nrel5mw-thesis"}}))]
pub struct ModalInputs {
    /// A tower (`mode` is ignored here: every physical mode is returned).
    pub structure: StructureInput,
    #[serde(default)]
    pub discretisation: DiscretisationInput,
    #[serde(default)]
    pub options: ModalOptions,
    /// `rotor`: the turbine's RNA a rigid body on the top's rotation with the weights' P-Δ (the
    /// default for the NREL 5-MW tower on the beam-fe stiffness and for a monopile carrying the
    /// NREL 5-MW, `top_mass_kg` left out), each mode beside its point-mass frequency;
    /// `thesis`: the thesis' point-mass tower.
    pub aerodynamics: Option<AerodynamicsInput>,
}

/// Options of `modal`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModalOptions {
    /// How many of the lowest modes to return (default all physical modes).
    #[schema(minimum = 1)]
    pub modes: Option<u64>,
}

process! {
    /// Modal analysis of a tower
    ///
    /// Lumped-mass tower, stiffness from Euler-Bernoulli beam elements or the thesis flexibility
    /// matrix; natural frequencies, max-normalised shapes, modal mass, stiffness and damping.
    /// Non-positive eigenvalues are reported as warnings, never as modes.
    ModalProcess = "modal", ModalInputs => ModalResults(ModalOutcome), prepare
}

fn prepare(raw: &ModalInputs, _: &Value, _: &Limits) -> Preparation {
    if raw.structure.monopile.is_some() || raw.structure.elastodyn.is_some() {
        return prepare_beam(raw);
    }
    let mut checks = Checks::new();
    let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
    let choice = resolve_structure_aerodynamics(
        raw.aerodynamics,
        &raw.structure,
        raw.discretisation.stiffness,
        &mut checks,
    );
    if let Some(t) = raw.discretisation.time_step_s {
        checks.finite_value("/inputs/discretisation/time_step_s", t);
    }
    if let Some(m) = raw.options.modes {
        checks.count("/inputs/options/modes", m, 1, super::input::MAX_DOFS);
    }
    checks.finish()?;
    match super::input::resolved(structure)? {
        Structure::Tower { model, .. } => Ok(Box::new(ModalProblem::Tower {
            tower: model,
            max_modes: raw.options.modes.map(|m| m as usize),
            rna: choice
                .rotor
                .then(|| super::input::tower_turbine(&raw.structure).body),
            aerodynamics_note: choice.default_declined,
        })),
        Structure::Sdof(_) => Err(ProcessError::field(
            "/inputs/structure/sdof",
            "modal analysis needs a tower; an SDOF's frequency is √(k/m)/(2π)",
        )),
    }
}

/// Elements of a beam structure (monopile, ElastoDyn tower) by default: one per metre or so of
/// a 100 m structure; its lowest modes are then converged to better than 1e-8.
pub const DEFAULT_BEAM_ELEMENTS: u64 = 120;
/// Most elements of a beam structure: the flexibility form's round-off grows with the mesh
/// (1e-9 of f₁ at 100 elements, ~1e-6 at 400), beyond its discretisation error.
pub const MAX_BEAM_ELEMENTS: u64 = 400;

fn prepare_beam(raw: &ModalInputs) -> Result<Box<dyn Prepared>, ProcessError> {
    let p = "/inputs/structure";
    let s = &raw.structure;
    let mut checks = Checks::new();
    super::input::structure::check_tower_rotor(s, &mut checks);
    // A monopile carries the NREL 5-MW's RNA unless its top mass says another; an ElastoDyn
    // tower carries its top mass as a point.
    let rna = match (&s.monopile, raw.aerodynamics) {
        (_, Some(AerodynamicsInput::Thesis)) => false,
        (Some(m), _) if monopile_has_rotor(m) => true,
        (Some(_), Some(AerodynamicsInput::Rotor)) => {
            checks.error(
                "/inputs/structure/monopile/top_mass_kg",
                format!("`rotor` is the NREL 5-MW, whose rotor-nacelle assembly is {NREL5MW_RNA_MASS_KG} kg: leave `top_mass_kg` out, or use `thesis` for another top mass"),
            );
            false
        }
        (None, Some(AerodynamicsInput::Rotor)) => {
            checks.error(
                "/inputs/aerodynamics",
                "the RNA as a rigid body stands on the NREL 5-MW tower preset and a monopile; an ElastoDyn tower's modes carry their top mass as a point: use `thesis`",
            );
            false
        }
        _ => false,
    };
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
    checks.refuse(
        "/inputs/discretisation",
        &[
            ("dofs", raw.discretisation.dofs.is_some()),
            ("stiffness", raw.discretisation.stiffness.is_some()),
        ],
        "a beam structure takes `elements` only (its modes are given at the element nodes)",
    );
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
    Ok(Box::new(ModalProblem::Beam {
        structure,
        elements: elements as usize,
        max_modes: raw.options.modes.unwrap_or(6) as usize,
        rna: rna.then(crate::rotor::nrel5mw::rna_body),
    }))
}

impl Prepared for ModalProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("modal", self.solve(observer), onshore_pointer)
    }
}
