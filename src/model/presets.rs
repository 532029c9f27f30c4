//! Reference tables shipped inside the binary (copied from the thesis data files).
//!
//! The JSON files under `presets/` are the thesis' tables 2, 3, 5, 6, 7 and 11; they are parsed
//! once on first use.

use std::sync::OnceLock;

use serde::Deserialize;

use super::thrust::{ThrustModel, ThrustRegime};
use super::tower::TowerParams;

const TOWER_JSON: &str = include_str!("../../presets/tower_nrel5mw_thesis.json");
const THRUST_JSON: &str = include_str!("../../presets/thrust_model_thesis.json");
const LOAD_CASES_JSON: &str = include_str!("../../presets/load_cases_iec_class_b.json");

/// Name of the built-in thesis tower preset.
pub const NREL5MW_THESIS: &str = "nrel5mw-thesis";

/// The preset tower names a user may send.
pub const TOWER_PRESETS: &[&str] = &[NREL5MW_THESIS];

#[derive(Debug, Deserialize)]
struct TowerFile {
    height_m: f64,
    base_outer_diameter_m: f64,
    top_outer_diameter_m: f64,
    base_wall_thickness_m: f64,
    top_wall_thickness_m: f64,
    youngs_modulus_pa: f64,
    shear_modulus_pa: f64,
    density_kg_per_m3: f64,
    rotor_mass_kg: f64,
    nacelle_mass_kg: f64,
    damping_ratio: f64,
    hub_height_m: f64,
    flexibility_matrix_m_per_n: FlexibilityFile,
}

#[derive(Debug, Deserialize)]
struct FlexibilityFile {
    rows: Vec<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
struct ThrustFile {
    regimes: Vec<ThrustRegimeFile>,
}

#[derive(Debug, Deserialize)]
struct ThrustRegimeFile {
    v_min_m_per_s: f64,
    alpha: f64,
    beta: f64,
    c_mean: f64,
    c_fluct: f64,
}

/// One IEC load case of thesis table 3.
#[derive(Debug, Clone, Deserialize, serde::Serialize)]
pub struct LoadCase {
    pub load_case: u32,
    pub v_ref_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    pub turbulence_intensity_percent: f64,
}

#[derive(Debug, Deserialize)]
struct LoadCaseFile {
    load_cases: Vec<LoadCase>,
}

struct Tables {
    tower: TowerParams,
    flexibility: Vec<Vec<f64>>,
    thrust: ThrustModel,
    load_cases: Vec<LoadCase>,
}

fn tables() -> &'static Tables {
    static TABLES: OnceLock<Tables> = OnceLock::new();
    TABLES.get_or_init(|| {
        // The files are compiled in and covered by tests, so a parse failure is a build defect.
        let tower: TowerFile = serde_json::from_str(TOWER_JSON).expect("embedded tower preset");
        let thrust: ThrustFile = serde_json::from_str(THRUST_JSON).expect("embedded thrust model");
        let cases: LoadCaseFile =
            serde_json::from_str(LOAD_CASES_JSON).expect("embedded load cases");
        let below = &thrust.regimes[0];
        let above = &thrust.regimes[1];
        let regime = |r: &ThrustRegimeFile| ThrustRegime {
            alpha: r.alpha,
            beta: r.beta,
            c_mean: r.c_mean,
            c_fluct: r.c_fluct,
        };
        Tables {
            tower: TowerParams {
                height_m: tower.height_m,
                base_outer_diameter_m: tower.base_outer_diameter_m,
                top_outer_diameter_m: tower.top_outer_diameter_m,
                base_wall_thickness_m: tower.base_wall_thickness_m,
                top_wall_thickness_m: tower.top_wall_thickness_m,
                youngs_modulus_pa: tower.youngs_modulus_pa,
                shear_modulus_pa: tower.shear_modulus_pa,
                density_kg_per_m3: tower.density_kg_per_m3,
                rotor_mass_kg: tower.rotor_mass_kg,
                nacelle_mass_kg: tower.nacelle_mass_kg,
                damping_ratio: tower.damping_ratio,
                hub_height_m: tower.hub_height_m,
            },
            flexibility: tower.flexibility_matrix_m_per_n.rows,
            thrust: ThrustModel {
                split_m_per_s: above.v_min_m_per_s,
                below: regime(below),
                above: regime(above),
            },
            load_cases: cases.load_cases,
        }
    })
}

/// The thesis tower (MODEL.md §1).
pub fn nrel5mw_thesis_tower() -> TowerParams {
    tables().tower.clone()
}

/// The thesis' hub height, 90.55 m: where a wind load on an SDOF, or on a structure not yet
/// resolved, takes its turbulence length scale.
pub fn thesis_hub_height_m() -> f64 {
    nrel5mw_thesis_tower().hub_height_m
}

/// Thesis table 11: the 20 × 20 flexibility matrix in m/N, as printed (rounded).
pub fn nrel5mw_thesis_flexibility() -> &'static [Vec<f64>] {
    &tables().flexibility
}

/// Thesis table 7: the simplified thrust model (MODEL.md §4).
pub fn thesis_thrust_model() -> ThrustModel {
    tables().thrust
}

/// Thesis table 3: the 15 IEC class B load cases.
pub fn iec_class_b_load_cases() -> &'static [LoadCase] {
    &tables().load_cases
}

/// Looks up a tower preset by name.
pub fn tower_preset(name: &str) -> Option<TowerParams> {
    (name == NREL5MW_THESIS).then(nrel5mw_thesis_tower)
}
