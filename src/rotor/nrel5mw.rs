//! The NREL 5-MW baseline rotor as OpenFAST models it (`presets/rotor_nrel5mw.json`, copied
//! from OpenFAST/r-test with the sources it names): 3 blades of 19 AeroDyn stations, the eight
//! airfoil polars, 63 m tip and 1.5 m hub radius, precone −2.5°, shaft tilt −5°, hub height
//! 90 m; the masses, drivetrain and baseline controller constants beside them.

use std::sync::OnceLock;

use serde::Deserialize;

use super::controller::{Controller, Drivetrain, Turbine};
use super::geometry::{Rotor, Station};
use super::polar::{AirfoilAerodynamics, Polar, UnsteadyCoefficients};
use crate::model::rna::RnaBody;

const ROTOR_JSON: &str = include_str!("../../presets/rotor_nrel5mw.json");
const OPENFAST_RIGID_JSON: &str = include_str!("../../presets/rotor_nrel5mw_openfast_rigid.json");

#[derive(Deserialize)]
struct File {
    rotor: RotorBlock,
    blade: BladeBlock,
    airfoils: Vec<AirfoilBlock>,
    masses: Masses,
    drivetrain: DrivetrainBlock,
    controller: std::collections::BTreeMap<String, f64>,
}

#[derive(Deserialize)]
struct Masses {
    hub_mass_kg: f64,
    hub_inertia_kgm2: f64,
    nacelle_mass_kg: f64,
    nacelle_cm_xn_m: f64,
    nacelle_cm_zn_m: f64,
    blade_mass_elastodyn_summary_kg: f64,
    blade_cm_from_root_elastodyn_summary_m: f64,
    rotor_inertia_elastodyn_summary_kgm2: f64,
}

#[derive(Deserialize)]
struct DrivetrainBlock {
    gearbox_ratio: f64,
    gearbox_efficiency_pct: f64,
    generator_inertia_hss_kgm2: f64,
    generator_efficiency_pct: f64,
}

#[derive(Deserialize)]
struct RotorBlock {
    blades: usize,
    tip_radius_m: f64,
    hub_radius_m: f64,
    precone_deg: f64,
    shaft_tilt_deg: f64,
    hub_height_m: f64,
    overhang_m: f64,
    twr2shft_m: f64,
    hub_cm_m: f64,
}

#[derive(Deserialize)]
struct BladeBlock {
    r_m: Vec<f64>,
    chord_m: Vec<f64>,
    twist_deg: Vec<f64>,
    airfoil: Vec<usize>,
}

#[derive(Deserialize)]
struct AirfoilBlock {
    name: String,
    alpha_deg: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    unsteady: Option<UnsteadyBlock>,
}

#[derive(Deserialize)]
struct UnsteadyBlock {
    alpha0_deg: f64,
    c_nalpha_per_rad: f64,
    cd0: f64,
    ua_cutout_deg: f64,
    ua_cutout_delta_deg: f64,
}

fn file() -> File {
    serde_json::from_str(ROTOR_JSON).expect("the built-in rotor parses")
}

fn build() -> Rotor {
    let f = file();
    let b = &f.blade;
    Rotor {
        blades: f.rotor.blades,
        hub_radius_m: f.rotor.hub_radius_m,
        tip_radius_m: f.rotor.tip_radius_m,
        precone_rad: f.rotor.precone_deg.to_radians(),
        shaft_tilt_rad: f.rotor.shaft_tilt_deg.to_radians(),
        hub_height_m: f.rotor.hub_height_m,
        stations: (0..b.r_m.len())
            .map(|k| Station {
                r_m: b.r_m[k],
                chord_m: b.chord_m[k],
                twist_rad: b.twist_deg[k].to_radians(),
                airfoil: b.airfoil[k],
            })
            .collect(),
        polars: f
            .airfoils
            .iter()
            .map(|a| {
                let polar =
                    Polar::new(&a.name, &a.alpha_deg, &a.cl, &a.cd).expect("built-in polar");
                match &a.unsteady {
                    Some(u) => polar
                        .with_unsteady(UnsteadyCoefficients {
                            alpha0_rad: u.alpha0_deg.to_radians(),
                            normal_slope_per_rad: u.c_nalpha_per_rad,
                            cd0: u.cd0,
                            cutout_rad: u.ua_cutout_deg.to_radians(),
                            cutout_delta_rad: u.ua_cutout_delta_deg.to_radians(),
                        })
                        .expect("built-in unsteady coefficients"),
                    None => polar,
                }
            })
            .collect(),
        // As the model's AeroDyn file: AIDrag and TIDrag False, AFAeroMod 2 (UA_Mod 3).
        drag_in_induction: false,
        airfoil_aerodynamics: AirfoilAerodynamics::BeddoesLeishmanSteady,
        performance: None,
    }
}

/// The built-in NREL 5-MW rotor.
pub fn rotor() -> &'static Rotor {
    static ROTOR: OnceLock<Rotor> = OnceLock::new();
    ROTOR.get_or_init(build)
}

/// The DISCON constants a [`Controller`] is built from (SI: rad, rad/s, N·m, W, s).
pub const CONTROLLER_CONSTANTS: [&str; 17] = [
    "CornerFreq",
    "PC_KP",
    "PC_KI",
    "PC_KK",
    "PC_MinPit",
    "PC_MaxPit",
    "PC_MaxRat",
    "PC_RefSpd",
    "VS_CtInSp",
    "VS_Rgn2Sp",
    "VS_Rgn2K",
    "VS_RtGnSp",
    "VS_RtPwr",
    "VS_SlPc",
    "VS_MaxTq",
    "VS_MaxRat",
    "VS_Rgn3MP",
];

/// The built-in controller's DISCON constants, by name.
pub fn controller_constants() -> std::collections::BTreeMap<String, f64> {
    let f = file();
    CONTROLLER_CONSTANTS
        .iter()
        .map(|k| (k.to_string(), f.controller[*k]))
        .collect()
}

/// A controller from DISCON constants by name (each of [`CONTROLLER_CONSTANTS`]; a name
/// missing reads as NaN, which [`Controller::check`] refuses).
pub fn controller_from(k: &std::collections::BTreeMap<String, f64>) -> Controller {
    let k = |name: &str| k.get(name).copied().unwrap_or(f64::NAN);
    Controller {
        corner_frequency_rad_per_s: k("CornerFreq"),
        pitch_kp_s: k("PC_KP"),
        pitch_ki: k("PC_KI"),
        pitch_kk_rad: k("PC_KK"),
        pitch_min_rad: k("PC_MinPit"),
        pitch_max_rad: k("PC_MaxPit"),
        pitch_max_rate_rad_per_s: k("PC_MaxRat"),
        pitch_reference_speed_rad_per_s: k("PC_RefSpd"),
        cut_in_speed_rad_per_s: k("VS_CtInSp"),
        region2_start_rad_per_s: k("VS_Rgn2Sp"),
        region2_gain: k("VS_Rgn2K"),
        rated_speed_rad_per_s: k("VS_RtGnSp"),
        rated_power_w: k("VS_RtPwr"),
        slip_pct: k("VS_SlPc"),
        max_torque_n_m: k("VS_MaxTq"),
        torque_max_rate_n_m_per_s: k("VS_MaxRat"),
        region3_min_pitch_rad: k("VS_Rgn3MP"),
    }
}

fn build_turbine() -> Turbine {
    let f = file();
    Turbine {
        rotor: rotor().clone(),
        drivetrain: Drivetrain {
            gearbox_ratio: f.drivetrain.gearbox_ratio,
            gearbox_efficiency: f.drivetrain.gearbox_efficiency_pct / 100.0,
            generator_efficiency: f.drivetrain.generator_efficiency_pct / 100.0,
            generator_inertia_kg_m2: f.drivetrain.generator_inertia_hss_kgm2,
            hub_inertia_kg_m2: f.masses.hub_inertia_kgm2,
            rotor_inertia_kg_m2: f.masses.rotor_inertia_elastodyn_summary_kgm2,
        },
        controller: controller_from(&controller_constants()),
    }
}

/// The built-in NREL 5-MW turbine: the rotor, its drivetrain (gearbox 97:1, generator 94.4 %)
/// and the baseline controller.
pub fn turbine() -> &'static Turbine {
    static TURBINE: OnceLock<Turbine> = OnceLock::new();
    TURBINE.get_or_init(build_turbine)
}

/// The NREL 5-MW rotor-nacelle assembly as ElastoDyn's onshore model has it, a rigid body on
/// the tower top (x downwind, z up from the yaw bearing):
/// - the hub, a point mass HubCM = 0 from the rotor apex, which sits OverHang along the shaft
///   tilted ShftTilt from a point Twr2Shft above the top: (−5.000, 2.400) m;
/// - three blades of ElastoDyn's summary mass, their centre of mass BldCM from the root along
///   the blade coned PreCone, so the rotor's is that far upwind of the apex along the shaft;
/// - the nacelle, a point mass at (NacCMxn, NacCMzn): ElastoDyn gives it no pitch inertia
///   (only NacYIner, about the yaw axis);
/// - the rotor's nodding inertia about the apex: half its inertia about the shaft (three or
///   more blades in the rotor plane are isotropic in it; the hub's taken the same way).
///
/// The thrust acts at the apex along the shaft.
pub fn rna_body() -> RnaBody {
    let f = file();
    let (m, r) = (&f.masses, &f.rotor);
    let tilt = r.shaft_tilt_deg.to_radians();
    let (st, ct) = tilt.sin_cos();
    // The apex: OverHang along the shaft from the shaft's point above the top.
    // The shaft's downwind axis is (cos tilt, sin tilt): down going downwind for the NREL
    // 5-MW's tilt of −5°.
    let apex = (r.overhang_m * ct, r.twr2shft_m + r.overhang_m * st);
    let upwind = (-ct, -st);
    let hub = (apex.0 + r.hub_cm_m * ct, apex.1 + r.hub_cm_m * st);
    let blades_mass = r.blades as f64 * m.blade_mass_elastodyn_summary_kg;
    let blade_cm_radius = r.hub_radius_m + m.blade_cm_from_root_elastodyn_summary_m;
    let shift = -blade_cm_radius * r.precone_deg.to_radians().sin();
    let blades = (apex.0 + shift * upwind.0, apex.1 + shift * upwind.1);
    let nacelle = (m.nacelle_cm_xn_m, m.nacelle_cm_zn_m);
    let parts = [
        (m.hub_mass_kg, hub),
        (blades_mass, blades),
        (m.nacelle_mass_kg, nacelle),
    ];
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    let cm = (
        parts.iter().map(|p| p.0 * p.1 .0).sum::<f64>() / mass,
        parts.iter().map(|p| p.0 * p.1 .1).sum::<f64>() / mass,
    );
    let about_cm: f64 = parts
        .iter()
        .map(|(mi, (x, z))| mi * ((x - cm.0).powi(2) + (z - cm.1).powi(2)))
        .sum();
    RnaBody {
        mass_kg: mass,
        cm_downwind_m: cm.0,
        cm_above_top_m: cm.1,
        pitch_inertia_kg_m2: about_cm + 0.5 * m.rotor_inertia_elastodyn_summary_kgm2,
        hub_downwind_m: apex.0,
        hub_above_top_m: apex.1,
        thrust_tilt_rad: -tilt,
    }
}

/// OpenFAST's steady states of the rigid NREL 5-MW turbine (welib's stepped-wind run with
/// DISCON, every 0.5 m/s from 2 to 25 m/s; `presets/rotor_nrel5mw_openfast_rigid.json` names the
/// source): what the dashboard draws beside the operating curve.
#[derive(Debug, Clone, Deserialize, serde::Serialize, utoipa::ToSchema)]
pub struct OpenFastRigid {
    pub source: String,
    pub wind_speed_m_per_s: Vec<f64>,
    pub rotor_speed_rpm: Vec<f64>,
    pub pitch_deg: Vec<f64>,
    pub aerodynamic_thrust_n: Vec<f64>,
    pub generator_power_w: Vec<f64>,
}

/// The reference steady states of the built-in rotor.
pub fn openfast_rigid() -> &'static OpenFastRigid {
    static REFERENCE: OnceLock<OpenFastRigid> = OnceLock::new();
    REFERENCE.get_or_init(|| {
        serde_json::from_str(OPENFAST_RIGID_JSON).expect("the built-in reference parses")
    })
}
