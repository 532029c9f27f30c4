//! `structure` and `discretisation` (API.md "Process ids and their inputs"): a tower (preset or
//! custom) in one of its modes, or an SDOF, resolved by pointer into the model's structure.

use serde::{Deserialize, Deserializer};
use serde_json::Value;
use utoipa::openapi::{RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use super::schema::name_or_object_schema;
use super::validate::{name_or_object, Checks};
use crate::model::oscillator::Oscillator;
use crate::model::presets::{self, TOWER_PRESETS};
use crate::model::structure::flexibility_matrix_mode_count;
pub use crate::model::structure::{StiffnessRoute, Structure, TowerModel};
use crate::model::tower::TowerParams;
use crate::processes::process::ProcessError;

/// Most lateral DOFs a tower may have (a dense eigenproblem of this size takes milliseconds).
pub const MAX_DOFS: u64 = 200;
/// Most beam elements (the beam stiffness is factorised densely: 1 600² at this limit).
pub const MAX_ELEMENTS: u64 = 800;
/// Most samples a series may carry.
pub const MAX_SERIES_LEN: usize = 1_000_000;
/// Largest time step accepted, s.
pub const MAX_TIME_STEP_S: f64 = 10.0;
/// Largest mean wind speed accepted, m/s.
pub const MAX_WIND_SPEED_M_PER_S: f64 = 100.0;
/// The thesis' time step, the default for sampled forces.
pub const DEFAULT_TIME_STEP_S: f64 = 0.05;

/// `structure`: a tower (preset or custom) with the mode of interest, or an SDOF.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StructureInput {
    /// `"nrel5mw-thesis"` or a custom tower object.
    pub tower: Option<TowerInput>,
    pub sdof: Option<SdofInput>,
    /// 1-based mode whose response is computed (default 1).
    #[schema(minimum = 1)]
    pub mode: Option<u64>,
    /// 1-based modes superposed for section stresses (`analytic`, `monte-carlo`; default
    /// [1, 2, 3], or `mode` alone for tower drag; `pde` solves `mode` only).
    pub modes: Option<Vec<u64>>,
    /// A tower on a monopile (the OC3 preset, any field overridden): `modal` only so far.
    pub monopile: Option<super::monopile::MonopileInput>,
    /// A tower from an OpenFAST ElastoDyn tower file: `modal` only so far.
    pub elastodyn: Option<super::monopile::ElastoDynInput>,
    /// The turbine a `tower` carries: `"nrel5mw"` (the built-in NREL 5-MW, whose rigid RNA then
    /// replaces the tower's rotor and nacelle masses; the preset `nrel5mw-thesis` carries it
    /// without saying), or a user rotor as the `rotor` process takes one, with its `rna` (the
    /// rotor-nacelle assembly's rigid body, which replaces the tower's top mass). With it the
    /// rotor is the default aerodynamics, as on the preset.
    #[schema(value_type = Option<super::rotor::RotorChoice>)]
    pub rotor: Option<Value>,
}

/// A tower preset by name, or a custom tower.
#[derive(Debug, Clone)]
pub enum TowerInput {
    Preset(String),
    Custom(CustomTowerInput),
}

impl<'de> Deserialize<'de> for TowerInput {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let expecting = format!(
            "a preset name ({}) or a custom tower object",
            TOWER_PRESETS.join(", ")
        );
        name_or_object(
            deserializer,
            &expecting,
            |name| Ok(TowerInput::Preset(name.to_owned())),
            TowerInput::Custom,
        )
    }
}

impl PartialSchema for TowerInput {
    fn schema() -> RefOr<Schema> {
        name_or_object_schema(TOWER_PRESETS, "A built-in tower", "CustomTowerInput")
    }
}

impl ToSchema for TowerInput {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("CustomTowerInput".into(), CustomTowerInput::schema()));
        CustomTowerInput::schemas(schemas);
    }
}

/// A clamped tapered steel tube with a lumped rotor–nacelle mass (MODEL.md §1).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CustomTowerInput {
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0)]
    pub height_m: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub base_outer_diameter_m: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub top_outer_diameter_m: f64,
    #[schema(exclusive_minimum = 0.0)]
    pub base_wall_thickness_m: f64,
    #[schema(exclusive_minimum = 0.0)]
    pub top_wall_thickness_m: f64,
    #[schema(exclusive_minimum = 0.0)]
    pub youngs_modulus_pa: f64,
    /// Not used by the Euler–Bernoulli model; default E/2.6.
    #[schema(exclusive_minimum = 0.0)]
    pub shear_modulus_pa: Option<f64>,
    #[schema(exclusive_minimum = 0.0)]
    pub density_kg_per_m3: f64,
    #[schema(minimum = 0.0)]
    pub rotor_mass_kg: f64,
    #[schema(minimum = 0.0)]
    pub nacelle_mass_kg: f64,
    /// Structural damping ratio of every mode, in (0, 1).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub damping_ratio: f64,
    /// Hub height for the turbulence length scale; default the tower height.
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0)]
    pub hub_height_m: Option<f64>,
    /// Lateral DOFs (also settable as `discretisation.dofs`; default 20).
    #[schema(minimum = 1, maximum = 200)]
    pub dofs: Option<u64>,
}

/// A linear single-degree-of-freedom oscillator.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SdofInput {
    #[schema(exclusive_minimum = 0.0)]
    pub mass_kg: f64,
    #[schema(exclusive_minimum = 0.0)]
    pub stiffness_n_per_m: f64,
    /// In (0, 1).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub damping_ratio: f64,
}

/// Declares a `discretisation` input: the structural members every process's has (`dofs`,
/// `stiffness`, `elements`, `time_step_s`) followed by the route's own, with
/// [`structural`](DiscretisationInput) giving the first four.
macro_rules! discretisation {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Default, serde::Deserialize, serde::Serialize, utoipa::ToSchema)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            /// Lateral DOFs, equally spaced (default 20).
            #[schema(minimum = 1, maximum = 200)]
            pub dofs: Option<u64>,
            pub stiffness: Option<$crate::model::structure::StiffnessRoute>,
            /// Beam elements, a multiple of `dofs` (default 2 × dofs: 40 as the thesis' frame
            /// model).
            #[schema(minimum = 1, maximum = 800)]
            pub elements: Option<u64>,
            /// Time step of sampled forces (white, AR(1)), of the AR(1) fit, the mapping and the
            /// records, s (default 0.05).
            #[schema(exclusive_minimum = 0.0, maximum = 10.0)]
            pub time_step_s: Option<f64>,
            $($(#[$fmeta])* pub $field: $ty,)*
        }

        impl $name {
            /// The structural members.
            pub fn structural(&self) -> $crate::processes::input::structure::DiscretisationInput {
                $crate::processes::input::structure::DiscretisationInput {
                    dofs: self.dofs,
                    stiffness: self.stiffness,
                    elements: self.elements,
                    time_step_s: self.time_step_s,
                }
            }
        }
    };
}
pub(crate) use discretisation;

discretisation! {
    /// `discretisation` for the structural processes.
    DiscretisationInput {}
}

fn check_custom_tower(t: &CustomTowerInput, checks: &mut Checks) {
    let p = "/inputs/structure/tower";
    checks.positive_at_most(&format!("{p}/height_m"), t.height_m, 1000.0);
    for (name, d, th) in [
        ("base", t.base_outer_diameter_m, t.base_wall_thickness_m),
        ("top", t.top_outer_diameter_m, t.top_wall_thickness_m),
    ] {
        let dp = format!("{p}/{name}_outer_diameter_m");
        let tp = format!("{p}/{name}_wall_thickness_m");
        checks.positive_at_most(&dp, d, 100.0);
        checks.positive(&tp, th);
        if d.is_finite() && th.is_finite() && th > 0.0 && 2.0 * th > d {
            checks.error(
                tp,
                format!("a wall of {th} m does not fit a tube of outer diameter {d} m"),
            );
        }
    }
    checks.positive(&format!("{p}/youngs_modulus_pa"), t.youngs_modulus_pa);
    if let Some(g) = t.shear_modulus_pa {
        checks.positive(&format!("{p}/shear_modulus_pa"), g);
    }
    checks.positive(&format!("{p}/density_kg_per_m3"), t.density_kg_per_m3);
    checks.non_negative(&format!("{p}/rotor_mass_kg"), t.rotor_mass_kg);
    checks.non_negative(&format!("{p}/nacelle_mass_kg"), t.nacelle_mass_kg);
    checks.open_range(&format!("{p}/damping_ratio"), t.damping_ratio, 0.0, 1.0);
    if let Some(h) = t.hub_height_m {
        checks.positive_at_most(&format!("{p}/hub_height_m"), h, 1000.0);
    }
}

/// Refuses the structures whose load routes are not built (a monopile, an ElastoDyn tower).
fn refuse_beams(structure: &StructureInput, checks: &mut Checks) -> bool {
    let p = "/inputs/structure";
    for (given, name) in [
        (structure.monopile.is_some(), "monopile"),
        (structure.elastodyn.is_some(), "elastodyn"),
    ] {
        if given {
            checks.error(
                format!("{p}/{name}"),
                format!("a `{name}` structure is analysed by `modal` so far; its load routes are not built yet"),
            );
            return true;
        }
    }
    false
}

/// Resolves `structure` with `discretisation`, recording every problem in `checks`.
/// `None` when something was recorded.
pub fn resolve_structure(
    structure: &StructureInput,
    disc: &DiscretisationInput,
    checks: &mut Checks,
) -> Option<Structure> {
    let p = "/inputs/structure";
    if refuse_beams(structure, checks) {
        return None;
    }
    check_tower_rotor(structure, checks);
    match (&structure.tower, &structure.sdof) {
        (Some(_), Some(_)) => {
            checks.error(p, "give either `tower` or `sdof`, not both");
            None
        }
        (None, None) => {
            checks.error(format!("{p}/tower"), "a `tower` or an `sdof` is required");
            None
        }
        (None, Some(sdof)) => resolve_sdof(sdof, structure.mode, disc, checks),
        (Some(tower), None) => resolve_tower(tower, structure.mode, disc, checks),
    }
}

/// `structure.rotor` names the built-in NREL 5-MW on a `tower`: a user rotor's masses and
/// offsets are not read yet (the `rotor` process takes one alone), and an SDOF has no top.
pub fn check_tower_rotor(structure: &StructureInput, checks: &mut Checks) {
    let Some(rotor) = &structure.rotor else {
        return;
    };
    let p = "/inputs/structure/rotor";
    if structure.tower.is_none() {
        checks.error(p, "a rotor stands on a `tower`");
        return;
    }
    match rotor {
        Value::String(name) if name == "nrel5mw" => {}
        Value::Object(_) => {
            super::rotor::user_turbine(rotor, checks);
            super::rotor::user_rna(rotor, checks);
        }
        other => checks.error(
            p,
            format!("unknown rotor {other} on a tower; the built-in rotor is \"nrel5mw\", or give a user rotor with its `rna`"),
        ),
    }
}

/// The turbine on the tower of `structure` (checked by [`check_tower_rotor`]): a user rotor
/// with its RNA, else the built-in NREL 5-MW (the preset's and `"nrel5mw"`'s).
pub fn tower_turbine(structure: &StructureInput) -> crate::study::turbine::TurbineOnTower {
    let nrel = super::rotor::nrel5mw_on_tower();
    let Some(rotor @ Value::Object(_)) = &structure.rotor else {
        return nrel;
    };
    let mut checks = Checks::new();
    match (
        super::rotor::user_turbine(rotor, &mut checks),
        super::rotor::user_rna(rotor, &mut checks),
    ) {
        (Some((turbine, _)), Some(body)) => crate::study::turbine::TurbineOnTower {
            turbine,
            body,
            ..nrel
        },
        // Refused by `check_tower_rotor` before any problem is built: never reached.
        _ => {
            debug_assert!(
                false,
                "a user rotor that its checks refused reached a problem"
            );
            nrel
        }
    }
}

fn resolve_sdof(
    sdof: &SdofInput,
    mode: Option<u64>,
    disc: &DiscretisationInput,
    checks: &mut Checks,
) -> Option<Structure> {
    let s = "/inputs/structure/sdof";
    checks.positive(&format!("{s}/mass_kg"), sdof.mass_kg);
    checks.positive(&format!("{s}/stiffness_n_per_m"), sdof.stiffness_n_per_m);
    checks.open_range(&format!("{s}/damping_ratio"), sdof.damping_ratio, 0.0, 1.0);
    if mode.is_some_and(|m| m != 1) {
        checks.error("/inputs/structure/mode", "an SDOF has one mode");
    }
    checks.refuse(
        "/inputs/discretisation",
        &[
            ("dofs", disc.dofs.is_some()),
            ("stiffness", disc.stiffness.is_some()),
            ("elements", disc.elements.is_some()),
        ],
        "applies to a tower, not to an SDOF",
    );
    checks.is_empty().then(|| {
        Structure::Sdof(Oscillator::from_damping_ratio(
            sdof.mass_kg,
            sdof.stiffness_n_per_m,
            sdof.damping_ratio,
        ))
    })
}

/// A tower's name, parameters and its own `dofs`, from a preset or a custom tower.
fn tower_params(
    tower: &TowerInput,
    checks: &mut Checks,
) -> Option<(String, TowerParams, Option<u64>)> {
    match tower {
        TowerInput::Preset(name) => match presets::tower_preset(name) {
            Some(params) => Some((name.clone(), params, None)),
            None => {
                checks.error(
                    "/inputs/structure/tower",
                    format!(
                        "unknown tower preset '{name}'; known: {}",
                        TOWER_PRESETS.join(", ")
                    ),
                );
                None
            }
        },
        TowerInput::Custom(custom) => {
            check_custom_tower(custom, checks);
            let params = TowerParams {
                height_m: custom.height_m,
                base_outer_diameter_m: custom.base_outer_diameter_m,
                top_outer_diameter_m: custom.top_outer_diameter_m,
                base_wall_thickness_m: custom.base_wall_thickness_m,
                top_wall_thickness_m: custom.top_wall_thickness_m,
                youngs_modulus_pa: custom.youngs_modulus_pa,
                shear_modulus_pa: custom
                    .shear_modulus_pa
                    .unwrap_or(custom.youngs_modulus_pa / 2.6),
                density_kg_per_m3: custom.density_kg_per_m3,
                rotor_mass_kg: custom.rotor_mass_kg,
                nacelle_mass_kg: custom.nacelle_mass_kg,
                damping_ratio: custom.damping_ratio,
                hub_height_m: custom.hub_height_m.unwrap_or(custom.height_m),
            };
            Some(("custom".to_string(), params, custom.dofs))
        }
    }
}

/// The DOFs (`discretisation.dofs` or the tower's own, default 20), checked where given.
fn resolve_dofs(disc: &DiscretisationInput, tower_dofs: Option<u64>, checks: &mut Checks) -> u64 {
    let dofs = match (disc.dofs, tower_dofs) {
        (Some(a), Some(b)) if a != b => {
            checks.error(
                "/inputs/discretisation/dofs",
                format!("{a} contradicts structure/tower/dofs = {b}"),
            );
            a
        }
        (Some(a), _) | (None, Some(a)) => a,
        (None, None) => 20,
    };
    let pointer = if disc.dofs.is_some() {
        "/inputs/discretisation/dofs"
    } else {
        "/inputs/structure/tower/dofs"
    };
    checks.count(pointer, dofs, 1, MAX_DOFS);
    dofs
}

/// The beam elements of the beam-fe route (default 2 × dofs), or the checks of the thesis'
/// flexibility matrix (its preset, 20 DOFs, no elements).
fn resolve_stiffness(
    disc: &DiscretisationInput,
    name: &str,
    dofs: u64,
    checks: &mut Checks,
) -> (StiffnessRoute, Option<usize>) {
    let stiffness = disc.stiffness.unwrap_or_default();
    let elements = "/inputs/discretisation/elements";
    match stiffness {
        StiffnessRoute::BeamFe => {
            let n = disc.elements.unwrap_or(2 * dofs);
            checks.count(elements, n, 1, MAX_ELEMENTS);
            if dofs > 0 && n % dofs != 0 {
                checks.error(
                    elements,
                    format!(
                        "{n} elements do not place {dofs} DOFs on nodes: use a multiple of {dofs}"
                    ),
                );
            }
            (stiffness, Some(n as usize))
        }
        StiffnessRoute::FlexibilityMatrix => {
            let ptr = "/inputs/discretisation/stiffness";
            if name != presets::NREL5MW_THESIS {
                checks.error(
                    ptr,
                    "the thesis flexibility matrix belongs to the nrel5mw-thesis preset",
                );
            }
            if dofs != 20 {
                checks.error(ptr, "the thesis flexibility matrix has exactly 20 DOFs");
            }
            if disc.elements.is_some() {
                checks.error(elements, "applies to the beam-fe route only");
            }
            (stiffness, None)
        }
    }
}

fn resolve_tower(
    tower: &TowerInput,
    mode: Option<u64>,
    disc: &DiscretisationInput,
    checks: &mut Checks,
) -> Option<Structure> {
    let (name, params, tower_dofs) = tower_params(tower, checks)?;
    let dofs = resolve_dofs(disc, tower_dofs, checks);
    let (stiffness, elements) = resolve_stiffness(disc, &name, dofs, checks);
    let mode = mode.unwrap_or(1);
    let available = match stiffness {
        StiffnessRoute::BeamFe => dofs,
        StiffnessRoute::FlexibilityMatrix => flexibility_matrix_mode_count() as u64,
    };
    if mode == 0 || mode > available {
        checks.error(
            "/inputs/structure/mode",
            format!(
                "must be between 1 and {available} (the physical modes of this model), got {mode}"
            ),
        );
    }
    checks.is_empty().then_some(Structure::Tower {
        model: TowerModel {
            name,
            params,
            dofs: dofs as usize,
            stiffness,
            elements,
        },
        mode: mode as usize,
    })
}

/// The structure once `checks` came back empty (`resolve_structure` returns `Some` then).
pub fn resolved(structure: Option<Structure>) -> Result<Structure, ProcessError> {
    structure.ok_or_else(|| ProcessError::field("/inputs/structure", "invalid structure"))
}

/// Checks `discretisation.time_step_s` and returns it or the default 0.05 s.
pub fn resolve_time_step(disc: &DiscretisationInput, checks: &mut Checks) -> f64 {
    match disc.time_step_s {
        Some(dt) => {
            checks.positive_at_most("/inputs/discretisation/time_step_s", dt, MAX_TIME_STEP_S);
            dt
        }
        None => DEFAULT_TIME_STEP_S,
    }
}
