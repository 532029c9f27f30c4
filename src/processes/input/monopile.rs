//! Structure inputs beyond the thesis tower, shared by the processes: a tower on a monopile
//! (`structure.monopile`, the OC3 preset with any field overridden) and a tower read from an
//! OpenFAST ElastoDyn tower file (`structure.elastodyn`). Both resolve to a [`Beam`].

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::validate::Checks;
use crate::model::elastodyn::parse_tower;
use crate::model::monopile::Monopile;
pub use crate::model::structure::BeamStructure;

/// Stations per part of a monopile beam (submerged pile, dry pile, tower).
pub const MONOPILE_STATIONS_PER_PART: usize = 20;
/// Largest ElastoDyn file accepted, bytes.
pub const MAX_ELASTODYN_BYTES: usize = 1 << 20;

/// `structure.monopile`: the OC3 monopile under the NREL 5-MW (Jonkman & Musial 2010) unless a
/// field says otherwise.
#[derive(Debug, Clone, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct MonopileInput {
    /// `oc3` (the only preset, and the default).
    pub preset: Option<String>,
    /// Still water depth at the pile, m (OC3: 20).
    #[schema(exclusive_minimum = 0.0, maximum = 200.0)]
    pub water_depth_m: Option<f64>,
    /// Pile outer diameter, m (OC3: 6).
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub pile_diameter_m: Option<f64>,
    /// Pile wall, m (OC3: 0.06).
    #[schema(exclusive_minimum = 0.0)]
    pub pile_wall_m: Option<f64>,
    /// Pile top (tower base) above the still water level, m (OC3: 10).
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub transition_height_m: Option<f64>,
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub tower_base_diameter_m: Option<f64>,
    #[schema(exclusive_minimum = 0.0)]
    pub tower_base_wall_m: Option<f64>,
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub tower_top_diameter_m: Option<f64>,
    #[schema(exclusive_minimum = 0.0)]
    pub tower_top_wall_m: Option<f64>,
    /// Tower top above the still water level, m (OC3: 87.6).
    #[schema(exclusive_minimum = 0.0, maximum = 500.0)]
    pub tower_top_height_m: Option<f64>,
    #[schema(exclusive_minimum = 0.0)]
    pub youngs_modulus_pa: Option<f64>,
    /// Steel density, kg/m³ (OC3: 8 500, for paint, bolts and flanges).
    #[schema(exclusive_minimum = 0.0)]
    pub steel_density_kg_per_m3: Option<f64>,
    /// Rotor and nacelle mass at the top, kg (NREL 5-MW: 350 000).
    #[schema(minimum = 0.0)]
    pub top_mass_kg: Option<f64>,
    #[schema(exclusive_minimum = 0.0)]
    pub water_density_kg_per_m3: Option<f64>,
    /// C_a of the hydrodynamic added mass (OC3: 1, i.e. C_M = 2).
    #[schema(minimum = 0.0)]
    pub added_mass_coefficient: Option<f64>,
    /// Lateral mudline spring, N/m (with `rocking_spring_n_m_per_rad`; default clamped).
    #[schema(exclusive_minimum = 0.0)]
    pub lateral_spring_n_per_m: Option<f64>,
    /// Rocking mudline spring, N·m/rad.
    #[schema(exclusive_minimum = 0.0)]
    pub rocking_spring_n_m_per_rad: Option<f64>,
    /// Structural damping ratio of every mode (default 0.01).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub damping_ratio: Option<f64>,
}

/// `structure.elastodyn`: a tower from an OpenFAST ElastoDyn tower file.
#[derive(Debug, Clone, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ElastoDynInput {
    /// The tower file's text (`HtFract`, `TMassDen`, `TwFAStif`, `TwSSStif` stations).
    pub tower_file: String,
    /// Flexible tower length (ElastoDyn's TowerHt − TowerBsHt), m.
    #[schema(exclusive_minimum = 0.0, maximum = 500.0)]
    pub tower_height_m: f64,
    /// Rotor–nacelle mass at the top, kg.
    #[schema(minimum = 0.0)]
    pub top_mass_kg: f64,
    /// Damping ratio of every mode (default: the file's TwrFADmp(1), else 0.01).
    #[schema(exclusive_minimum = 0.0, exclusive_maximum = 1.0)]
    pub damping_ratio: Option<f64>,
}

/// Resolves `structure.monopile`, recording problems by pointer.
pub fn resolve_monopile(input: &MonopileInput, checks: &mut Checks) -> Option<BeamStructure> {
    let p = "/inputs/structure/monopile";
    if let Some(name) = &input.preset {
        if name != "oc3" {
            checks.error(
                format!("{p}/preset"),
                format!("unknown preset '{name}'; known: oc3"),
            );
            return None;
        }
    }
    let mut m = Monopile::oc3();
    macro_rules! take {
        ($field:ident) => {
            if let Some(v) = input.$field {
                m.$field = v;
            }
        };
    }
    take!(water_depth_m);
    take!(pile_diameter_m);
    take!(pile_wall_m);
    take!(transition_height_m);
    take!(tower_base_diameter_m);
    take!(tower_base_wall_m);
    take!(tower_top_diameter_m);
    take!(tower_top_wall_m);
    take!(tower_top_height_m);
    take!(youngs_modulus_pa);
    take!(steel_density_kg_per_m3);
    take!(top_mass_kg);
    take!(water_density_kg_per_m3);
    take!(added_mass_coefficient);
    let before = checks.len();
    check_monopile(&mut m, input, checks);
    let zeta = input.damping_ratio.unwrap_or(0.01);
    checks.open_range(&format!("{p}/damping_ratio"), zeta, 0.0, 1.0);
    if checks.len() > before {
        return None;
    }
    Some(BeamStructure {
        name: if serde_json::to_value(input).ok()
            == serde_json::to_value(MonopileInput::default()).ok()
        {
            "oc3".into()
        } else {
            "oc3 (modified)".into()
        },
        beam: m.beam(MONOPILE_STATIONS_PER_PART),
        damping_ratio: zeta,
        base_elevation_m: -m.water_depth_m,
        monopile: Some(m),
    })
}

/// Checks a monopile's dimensions and materials, and sets its mudline springs (both or
/// neither).
fn check_monopile(m: &mut Monopile, input: &MonopileInput, checks: &mut Checks) {
    let p = "/inputs/structure/monopile";
    checks.positive_at_most(&format!("{p}/water_depth_m"), m.water_depth_m, 200.0);
    if m.transition_height_m.is_finite() && m.transition_height_m <= 0.0 {
        checks.error(
            format!("{p}/transition_height_m"),
            format!(
                "the pile must reach above the still water level: its top is {} m above it",
                m.transition_height_m
            ),
        );
    } else {
        checks.positive_at_most(
            &format!("{p}/transition_height_m"),
            m.transition_height_m,
            100.0,
        );
    }
    if m.tower_top_height_m.is_finite()
        && m.transition_height_m.is_finite()
        && m.tower_top_height_m <= m.transition_height_m
    {
        checks.error(
            format!("{p}/tower_top_height_m"),
            "the tower top must be above the transition height",
        );
    } else {
        checks.positive_at_most(
            &format!("{p}/tower_top_height_m"),
            m.tower_top_height_m,
            500.0,
        );
    }
    for (d_name, d, t_name, t) in [
        (
            "pile_diameter_m",
            m.pile_diameter_m,
            "pile_wall_m",
            m.pile_wall_m,
        ),
        (
            "tower_base_diameter_m",
            m.tower_base_diameter_m,
            "tower_base_wall_m",
            m.tower_base_wall_m,
        ),
        (
            "tower_top_diameter_m",
            m.tower_top_diameter_m,
            "tower_top_wall_m",
            m.tower_top_wall_m,
        ),
    ] {
        checks.positive_at_most(&format!("{p}/{d_name}"), d, 30.0);
        checks.positive(&format!("{p}/{t_name}"), t);
        if d.is_finite() && t.is_finite() && t > 0.0 && 2.0 * t > d {
            checks.error(
                format!("{p}/{t_name}"),
                format!("a wall of {t} m does not fit a tube of outer diameter {d} m"),
            );
        }
    }
    checks.positive(&format!("{p}/youngs_modulus_pa"), m.youngs_modulus_pa);
    checks.positive(
        &format!("{p}/steel_density_kg_per_m3"),
        m.steel_density_kg_per_m3,
    );
    checks.non_negative(&format!("{p}/top_mass_kg"), m.top_mass_kg);
    checks.positive(
        &format!("{p}/water_density_kg_per_m3"),
        m.water_density_kg_per_m3,
    );
    checks.non_negative(
        &format!("{p}/added_mass_coefficient"),
        m.added_mass_coefficient,
    );
    match (
        input.lateral_spring_n_per_m,
        input.rocking_spring_n_m_per_rad,
    ) {
        (None, None) => {}
        (Some(k), Some(r)) => {
            checks.positive(&format!("{p}/lateral_spring_n_per_m"), k);
            checks.positive(&format!("{p}/rocking_spring_n_m_per_rad"), r);
            m.mudline_springs_n_per_m_and_n_m_per_rad = Some((k, r));
        }
        (Some(_), None) => checks.error(
            format!("{p}/rocking_spring_n_m_per_rad"),
            "a lateral spring needs its rocking spring (or give neither: clamped)",
        ),
        (None, Some(_)) => checks.error(
            format!("{p}/lateral_spring_n_per_m"),
            "a rocking spring needs its lateral spring (or give neither: clamped)",
        ),
    }
}

/// Resolves `structure.elastodyn`; a file that does not parse is refused naming its line.
pub fn resolve_elastodyn(input: &ElastoDynInput, checks: &mut Checks) -> Option<BeamStructure> {
    let p = "/inputs/structure/elastodyn";
    let before = checks.len();
    checks.positive_at_most(&format!("{p}/tower_height_m"), input.tower_height_m, 500.0);
    checks.non_negative(&format!("{p}/top_mass_kg"), input.top_mass_kg);
    if input.tower_file.len() > MAX_ELASTODYN_BYTES {
        checks.error(
            format!("{p}/tower_file"),
            format!(
                "{} bytes; the limit is {MAX_ELASTODYN_BYTES}",
                input.tower_file.len()
            ),
        );
        return None;
    }
    let tower = match parse_tower(&input.tower_file) {
        Ok(t) => t,
        Err(e) => {
            checks.error(
                format!("{p}/tower_file"),
                format!("ElastoDyn tower file, {e}"),
            );
            return None;
        }
    };
    let zeta = input
        .damping_ratio
        .or(tower.fore_aft_damping_ratio)
        .unwrap_or(0.01);
    checks.open_range(&format!("{p}/damping_ratio"), zeta, 0.0, 1.0);
    if checks.len() > before {
        return None;
    }
    Some(BeamStructure {
        name: "elastodyn".into(),
        beam: tower.fore_aft_beam(input.tower_height_m, input.top_mass_kg),
        damping_ratio: zeta,
        base_elevation_m: 0.0,
        monopile: None,
    })
}
