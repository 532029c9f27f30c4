//! `aerodynamics` (top level of the onshore routes' inputs, issue 23): `"thesis"`, the thesis'
//! whole model (point-mass RNA, table-7 thrust at the hub point, hub-point Kaimal, no
//! aerodynamic damping), or `"rotor"`, the NREL 5-MW rotor linearised with its baseline
//! controller at the load case's steady state (aerodynamic damping, disk-averaged and
//! rotationally sampled turbulence). Today `"thesis"` is the default on every route and
//! `"rotor"` runs on `analytic` alone, one tower mode, no sections; the others refuse it by
//! pointer until Rotor II reaches them.

use serde::Deserialize;
use utoipa::ToSchema;

use super::load::LoadInput;
use super::structure::{StructureInput, TowerInput};
use super::validate::Checks;
use crate::model::presets::NREL5MW_THESIS;

/// The highest mean wind the rotor's steady states cover, m/s.
pub const MAX_ROTOR_WIND_M_PER_S: f64 = 50.0;

/// Which aerodynamics a route runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum AerodynamicsInput {
    /// The NREL 5-MW rotor and its controller, linearised at the load case's steady state
    /// (`analytic` only so far; the NREL 5-MW tower preset, a `wind` load).
    Rotor,
    /// The thesis' model: table-7 thrust at the hub point, hub-point Kaimal turbulence, no
    /// aerodynamic damping (the default so far).
    Thesis,
}

/// Whether the rotor runs: `"rotor"` needs `route_has_rotor`, the NREL 5-MW tower preset, a
/// `wind` load with Kaimal turbulence and without `thrust` coefficients (the thesis model's),
/// and no sections, fatigue or extremes yet; each refusal names its field.
pub fn resolve_aerodynamics(
    given: Option<AerodynamicsInput>,
    structure: &StructureInput,
    load: &LoadInput,
    sections_asked: bool,
    route_has_rotor: bool,
    checks: &mut Checks,
) -> bool {
    if given != Some(AerodynamicsInput::Rotor) {
        return false;
    }
    let p = "/inputs/aerodynamics";
    if !route_has_rotor {
        checks.error(
            p,
            "`rotor` runs on `analytic` so far (Rotor II reaches the other routes next): use `thesis`",
        );
        return false;
    }
    let mut ok = true;
    if !matches!(&structure.tower, Some(TowerInput::Preset(name)) if name == NREL5MW_THESIS) {
        checks.error(
            p,
            format!("`rotor` needs a structure with a rotor: the tower `{NREL5MW_THESIS}` (the NREL 5-MW)"),
        );
        ok = false;
    }
    match load {
        LoadInput::Wind(w) => {
            if !(w.v_ref_m_per_s > 0.0 && w.v_ref_m_per_s <= MAX_ROTOR_WIND_M_PER_S) {
                checks.error(
                    "/inputs/load/wind/v_ref_m_per_s",
                    format!(
                        "the rotor's steady states cover 0 to {MAX_ROTOR_WIND_M_PER_S} m/s at the hub"
                    ),
                );
                ok = false;
            }
            if w.thrust.is_some() {
                checks.error(
                    "/inputs/load/wind/thrust",
                    "`thrust` holds the thesis model's coefficients: not with `aerodynamics: rotor`",
                );
                ok = false;
            }
            if w.forcing
                .is_some_and(|f| f != crate::study::load::Forcing::Kaimal)
            {
                checks.error(
                    "/inputs/load/wind/forcing",
                    "the rotor's turbulence is the disk-averaged Kaimal spectrum: `forcing` must be `kaimal`",
                );
                ok = false;
            }
        }
        other => {
            checks.error(
                "/inputs/load",
                format!(
                    "`aerodynamics: rotor` needs a `wind` load, not `{}`",
                    other.kind()
                ),
            );
            ok = false;
        }
    }
    if sections_asked {
        checks.error(
            p,
            "sections, fatigue and extremes with `rotor` come with Rotor II's section moments: use `thesis` for them",
        );
        ok = false;
    }
    ok
}
