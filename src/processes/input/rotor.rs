//! A user rotor's inputs — OpenFAST's AeroDyn files as text, or a ROSCO performance table,
//! its controller, drivetrain and rigid RNA — checked by pointer under
//! `/inputs/structure/rotor` and built into a turbine: the `rotor` process's and a tower's.

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::validate::Checks;
use crate::model::rna::RnaBody;
use crate::rotor::files::{
    build_rotor, parse_aerodyn_blade, parse_airfoil, table_rotor, RotorLayout,
};
use crate::rotor::table::parse_performance_table;
use crate::rotor::{nrel5mw, Turbine};
use crate::study::turbine::TurbineOnTower;

/// The blade-passing harmonics of the rotor's effective wind kept (3P to 12P: beyond, the
/// tower's transfer and the disk's coherence leave nothing the quadrature sees).
pub const BLADE_HARMONICS: usize = 4;

/// The NREL 5-MW on its tower as every route's default turbine: its rotor and controller, the
/// blade harmonics [`BLADE_HARMONICS`], its RNA body.
pub fn nrel5mw_on_tower() -> TurbineOnTower {
    TurbineOnTower {
        turbine: nrel5mw::turbine().clone(),
        blade_harmonics: BLADE_HARMONICS,
        body: nrel5mw::rna_body(),
        equivalent_linearisation: true,
        dynamic_inflow: false,
    }
}

/// A built-in rotor's name or a user rotor (documentation of `structure.rotor`).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(untagged)]
pub enum RotorChoice {
    /// "nrel5mw".
    Preset(String),
    User(Box<UserRotorInput>),
}

/// A user rotor: OpenFAST's files as text, with what they leave out.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct UserRotorInput {
    /// An AeroDyn v15 blade file (`NumBlNds`, then the table with `BlSpn`, `BlTwist`,
    /// `BlChord`, `BlAFID` by name), at most 1 MB; with `airfoils`, or `performance_table`
    /// instead.
    #[serde(default)]
    pub aerodyn_blade: Option<String>,
    /// AirfoilInfo v1 files in `BlAFID` order (1 to 100 of them, each at most 1 MB): the first
    /// table, α in degrees with c_l and c_d in columns 1–3, covering −180° to 180°; where
    /// `InclUAdata` is True, `alpha0`, `C_nalpha` and `Cd0` as numbers.
    #[serde(default)]
    pub airfoils: Option<Vec<String>>,
    /// A ROSCO `Cp_Ct_Cq` text file instead of the blade: the pitch vector (deg), the TSR
    /// vector, the power, thrust and (optionally) torque coefficients, one row per TSR. The
    /// steady state must fall on the table; no shear (the table holds what the wind did).
    #[serde(default)]
    pub performance_table: Option<String>,
    /// Names of the airfoils, in the same order (default "airfoil 1", …).
    #[serde(default)]
    pub airfoil_names: Option<Vec<String>>,
    /// Blades, 1 to 20 (default 3).
    #[serde(default)]
    pub blades: Option<u64>,
    /// From the rotor apex to the blade root (ElastoDyn's HubRad), m, > 0 (with a blade file).
    #[serde(default)]
    pub hub_radius_m: Option<f64>,
    /// From the rotor apex to the tip (TipRad), m: the swept area's radius.
    pub tip_radius_m: f64,
    /// ElastoDyn's PreCone (negative: tips upwind), −30 to 30° (default 0).
    #[serde(default)]
    pub precone_deg: Option<f64>,
    /// ElastoDyn's ShftTilt (negative: rotor tilted up), −30 to 30° (default 0).
    #[serde(default)]
    pub shaft_tilt_deg: Option<f64>,
    /// Hub height, m, > tip radius (the wind's shear is referred to it).
    pub hub_height_m: f64,
    /// Drag in the inductions (AeroDyn's AIDrag and TIDrag; default false).
    #[serde(default)]
    pub drag_in_induction: Option<bool>,
    /// The drivetrain; each field omitted takes the NREL 5-MW's.
    #[serde(default)]
    pub drivetrain: Option<DrivetrainInput>,
    /// DISCON constants by name (CornerFreq, PC_KP, PC_KI, PC_KK, PC_MinPit, PC_MaxPit,
    /// PC_MaxRat, PC_RefSpd, VS_CtInSp, VS_Rgn2Sp, VS_Rgn2K, VS_RtGnSp, VS_RtPwr, VS_SlPc,
    /// VS_MaxTq, VS_MaxRat, VS_Rgn3MP; SI: rad, rad/s on the generator, N·m, N·m/s, W, per
    /// cent for VS_SlPc);
    /// each omitted takes the NREL 5-MW's, and the results' settings name them.
    #[serde(default)]
    pub controller: Option<std::collections::BTreeMap<String, f64>>,
    /// The rotor-nacelle assembly as a rigid body on a tower's top: what carrying this rotor
    /// on a `tower` needs (required there; the `rotor` process does not use it).
    #[serde(default)]
    pub rna: Option<RnaInput>,
}

/// A rotor-nacelle assembly as a rigid body on the tower top (ElastoDyn's masses, centres of
/// mass and overhang reduced to one body; the NREL 5-MW's: 350 000 kg, cm 0.41 m upwind and
/// 1.97 m above the top, 3.9e7 kg·m² about it with half the rotor's shaft inertia, the apex
/// 4.98 m upwind and 2.43 m above, `stochtower::rotor::nrel5mw::rna_body`).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RnaInput {
    /// Mass of rotor, hub and nacelle, kg (> 0).
    pub mass_kg: f64,
    /// Its centre of mass downwind of the tower's axis (negative: upwind), m.
    pub cm_downwind_m: f64,
    /// Its centre of mass above the tower top, m.
    pub cm_above_top_m: f64,
    /// Its rotary inertia about the centre of mass for fore-aft rotation (about the lateral
    /// axis), kg·m² (≥ 0).
    pub pitch_inertia_kg_m2: f64,
    /// The rotor apex (where the thrust acts) downwind of the tower's axis (negative: upwind),
    /// m.
    pub hub_downwind_m: f64,
    /// The rotor apex above the tower top, m.
    pub hub_above_top_m: f64,
}

/// A user rotor's rigid RNA on a tower, checked by pointer at `/inputs/structure/rotor/rna`:
/// the body with the thrust tilted by the rotor's shaft tilt (ElastoDyn's sign).
pub(crate) fn user_rna(value: &Value, checks: &mut Checks) -> Option<RnaBody> {
    let p = "/inputs/structure/rotor/rna";
    let u: UserRotorInput = serde_json::from_value(value.clone()).ok()?;
    let Some(r) = u.rna else {
        checks.error(
            p,
            "a user rotor on a tower needs its RNA: mass_kg, cm_downwind_m, cm_above_top_m, \
             pitch_inertia_kg_m2, hub_downwind_m, hub_above_top_m",
        );
        return None;
    };
    let before = checks.len();
    checks.positive_at_most(&format!("{p}/mass_kg"), r.mass_kg, 1e8);
    checks.non_negative(&format!("{p}/pitch_inertia_kg_m2"), r.pitch_inertia_kg_m2);
    for (name, v) in [
        ("cm_downwind_m", r.cm_downwind_m),
        ("cm_above_top_m", r.cm_above_top_m),
        ("hub_downwind_m", r.hub_downwind_m),
        ("hub_above_top_m", r.hub_above_top_m),
    ] {
        checks.open_range(&format!("{p}/{name}"), v, -100.0, 100.0);
    }
    (checks.len() == before).then(|| RnaBody {
        mass_kg: r.mass_kg,
        cm_downwind_m: r.cm_downwind_m,
        cm_above_top_m: r.cm_above_top_m,
        pitch_inertia_kg_m2: r.pitch_inertia_kg_m2,
        hub_downwind_m: r.hub_downwind_m,
        hub_above_top_m: r.hub_above_top_m,
        thrust_tilt_rad: -u.shaft_tilt_deg.unwrap_or(0.0).to_radians(),
    })
}

/// A drivetrain.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DrivetrainInput {
    pub gearbox_ratio: Option<f64>,
    pub gearbox_efficiency_pct: Option<f64>,
    pub generator_efficiency_pct: Option<f64>,
    pub generator_inertia_kg_m2: Option<f64>,
    pub hub_inertia_kg_m2: Option<f64>,
    pub rotor_inertia_kg_m2: Option<f64>,
}

/// The largest rotor file, bytes.
pub const MAX_ROTOR_FILE_BYTES: usize = 1 << 20;
/// The most airfoil files.
pub const MAX_AIRFOILS: usize = 100;

/// A user rotor's turbine, each fault at its pointer; `None` when any.
pub(crate) fn user_turbine(value: &Value, checks: &mut Checks) -> Option<(Turbine, Vec<String>)> {
    let p = "/inputs/structure/rotor";
    let u: UserRotorInput = match serde_json::from_value(value.clone()) {
        Ok(u) => u,
        Err(e) => {
            checks.error(p, format!("a user rotor: {e}"));
            return None;
        }
    };
    let before = checks.len();
    let blades = u.blades.unwrap_or(3);
    checks.count(&format!("{p}/blades"), blades, 1, 20);
    let with_blade = u.aerodyn_blade.is_some() || u.airfoils.is_some();
    if with_blade == u.performance_table.is_some() {
        checks.error(
            p,
            "give either aerodyn_blade with airfoils or performance_table",
        );
        return None;
    }
    let hub = u.hub_radius_m.unwrap_or(0.0);
    if with_blade {
        match u.hub_radius_m {
            Some(h) => checks.positive_at_most(&format!("{p}/hub_radius_m"), h, 100.0),
            None => checks.error(
                format!("{p}/hub_radius_m"),
                "a blade file needs the hub radius",
            ),
        }
    }
    checks.positive_at_most(&format!("{p}/tip_radius_m"), u.tip_radius_m, 300.0);
    if u.tip_radius_m.is_finite() && hub.is_finite() && u.tip_radius_m <= hub {
        checks.error(
            format!("{p}/tip_radius_m"),
            format!(
                "must exceed the hub radius ({hub} m), got {}",
                u.tip_radius_m
            ),
        );
    }
    checks.positive_at_most(&format!("{p}/hub_height_m"), u.hub_height_m, 1000.0);
    if u.hub_height_m.is_finite() && u.hub_height_m <= u.tip_radius_m {
        checks.error(
            format!("{p}/hub_height_m"),
            "must exceed the tip radius (the tip would pass below the ground)",
        );
    }
    let angle = |checks: &mut Checks, name: &str, v: Option<f64>| {
        let v = v.unwrap_or(0.0);
        let q = format!("{p}/{name}");
        checks.finite_value(&q, v);
        if v.is_finite() && v.abs() > 30.0 {
            checks.error(q, format!("must lie in [-30, 30] degrees, got {v}"));
        }
        v.to_radians()
    };
    let precone = angle(checks, "precone_deg", u.precone_deg);
    let tilt = angle(checks, "shaft_tilt_deg", u.shaft_tilt_deg);
    let mut blade_parts = None;
    let mut table = None;
    if let Some(text) = &u.performance_table {
        let q = format!("{p}/performance_table");
        if text.len() > MAX_ROTOR_FILE_BYTES {
            checks.error(
                q,
                format!("{} bytes; the limit is {MAX_ROTOR_FILE_BYTES}", text.len()),
            );
            return None;
        }
        match parse_performance_table(text) {
            Ok(t) => table = Some(t),
            Err(e) => checks.error(q, format!("Cp_Ct_Cq file, {e}")),
        }
    } else {
        let (Some(blade_text), Some(files)) = (&u.aerodyn_blade, &u.airfoils) else {
            checks.error(p, "a blade file needs both aerodyn_blade and airfoils");
            return None;
        };
        if blade_text.len() > MAX_ROTOR_FILE_BYTES {
            checks.error(
                format!("{p}/aerodyn_blade"),
                format!(
                    "{} bytes; the limit is {MAX_ROTOR_FILE_BYTES}",
                    blade_text.len()
                ),
            );
            return None;
        }
        let nodes = match parse_aerodyn_blade(blade_text) {
            Ok(n) => Some(n),
            Err(e) => {
                checks.error(
                    format!("{p}/aerodyn_blade"),
                    format!("AeroDyn blade file, {e}"),
                );
                None
            }
        };
        if files.is_empty() || files.len() > MAX_AIRFOILS {
            checks.error(
                format!("{p}/airfoils"),
                format!("1 to {MAX_AIRFOILS} airfoil files, got {}", files.len()),
            );
            return None;
        }
        let names: Vec<String> = match &u.airfoil_names {
            Some(n) if n.len() == files.len() => n.clone(),
            Some(n) => {
                checks.error(
                    format!("{p}/airfoil_names"),
                    format!("{} names for {} airfoils", n.len(), files.len()),
                );
                return None;
            }
            None => (1..=files.len()).map(|k| format!("airfoil {k}")).collect(),
        };
        let mut airfoils = Vec::with_capacity(files.len());
        for (k, text) in files.iter().enumerate() {
            let q = format!("{p}/airfoils/{k}");
            if text.len() > MAX_ROTOR_FILE_BYTES {
                checks.error(
                    q,
                    format!("{} bytes; the limit is {MAX_ROTOR_FILE_BYTES}", text.len()),
                );
                continue;
            }
            match parse_airfoil(text) {
                Ok(a) => {
                    // AeroDyn's BEM can meet any angle: the table must cover them all.
                    let (lo, hi) = (a.alpha_deg[0], a.alpha_deg[a.alpha_deg.len() - 1]);
                    if lo > -180.0 + 1e-9 || hi < 180.0 - 1e-9 {
                        checks.error(
                            q,
                            format!(
                                "AirfoilInfo file ({}): the table covers {lo}° to {hi}°; it must cover \
                                 -180° to 180°, the angles a rotor can meet",
                                names[k]
                            ),
                        );
                    } else {
                        airfoils.push((names[k].clone(), a));
                    }
                }
                Err(e) => checks.error(q, format!("AirfoilInfo file ({}), {e}", names[k])),
            }
        }
        let nodes = nodes?;
        for n in &nodes {
            if n.airfoil_id > files.len() {
                checks.error(
                    format!("{p}/aerodyn_blade"),
                    format!(
                        "AeroDyn blade file, line {}: BlAFID {} but {} airfoil files were given",
                        n.line,
                        n.airfoil_id,
                        files.len()
                    ),
                );
            }
        }
        if let Some(last) = nodes.last() {
            if hub + last.span_m > u.tip_radius_m + 1e-6 {
                checks.error(
                    format!("{p}/aerodyn_blade"),
                    format!(
                        "AeroDyn blade file, line {}: BlSpn {} m puts the node beyond the tip radius \
                         ({} m from the hub radius)",
                        last.line,
                        last.span_m,
                        u.tip_radius_m - hub
                    ),
                );
            }
        }
        blade_parts = Some((nodes, airfoils));
    }
    // The drivetrain and controller: the NREL 5-MW's where not given.
    let base = nrel5mw::turbine();
    let d = u.drivetrain.clone().unwrap_or_default();
    let mut drivetrain = base.drivetrain;
    let q = format!("{p}/drivetrain");
    for (name, given, slot, scale) in [
        (
            "gearbox_ratio",
            d.gearbox_ratio,
            &mut drivetrain.gearbox_ratio,
            1.0,
        ),
        (
            "gearbox_efficiency_pct",
            d.gearbox_efficiency_pct,
            &mut drivetrain.gearbox_efficiency,
            0.01,
        ),
        (
            "generator_efficiency_pct",
            d.generator_efficiency_pct,
            &mut drivetrain.generator_efficiency,
            0.01,
        ),
        (
            "generator_inertia_kg_m2",
            d.generator_inertia_kg_m2,
            &mut drivetrain.generator_inertia_kg_m2,
            1.0,
        ),
        (
            "hub_inertia_kg_m2",
            d.hub_inertia_kg_m2,
            &mut drivetrain.hub_inertia_kg_m2,
            1.0,
        ),
        (
            "rotor_inertia_kg_m2",
            d.rotor_inertia_kg_m2,
            &mut drivetrain.rotor_inertia_kg_m2,
            1.0,
        ),
    ] {
        if let Some(v) = given {
            checks.finite_value(&format!("{q}/{name}"), v);
            *slot = v * scale;
        }
    }
    let mut constants = nrel5mw::controller_constants();
    let mut defaults: Vec<String> = constants.keys().cloned().collect();
    for (name, v) in u.controller.iter().flatten() {
        let q = format!("{p}/controller/{name}");
        if !constants.contains_key(name) {
            checks.error(
                q,
                format!(
                    "unknown DISCON constant; known: {}",
                    nrel5mw::CONTROLLER_CONSTANTS.join(", ")
                ),
            );
            continue;
        }
        checks.finite_value(&q, *v);
        constants.insert(name.clone(), *v);
        defaults.retain(|k| k != name);
    }
    if checks.len() > before {
        return None;
    }
    let layout = RotorLayout {
        blades: blades as usize,
        hub_radius_m: hub,
        tip_radius_m: u.tip_radius_m,
        precone_rad: precone,
        shaft_tilt_rad: tilt,
        hub_height_m: u.hub_height_m,
        drag_in_induction: u.drag_in_induction.unwrap_or(false),
    };
    let rotor = match (blade_parts, table) {
        (Some((nodes, airfoils)), _) => match build_rotor(&layout, &nodes, &airfoils) {
            Ok(r) => r,
            Err(e) => {
                checks.error(p, e.to_string());
                return None;
            }
        },
        (None, Some(t)) => table_rotor(&layout, t),
        (None, None) => return None,
    };
    let turbine = Turbine {
        rotor,
        drivetrain,
        controller: nrel5mw::controller_from(&constants),
    };
    if let Err(e) = turbine.check() {
        let at = if e.to_string().contains("efficiency")
            || e.to_string().contains("gearbox")
            || e.to_string().contains("inertia")
        {
            format!("{p}/drivetrain")
        } else {
            format!("{p}/controller")
        };
        checks.error(at, e.to_string());
        return None;
    }
    Some((turbine, defaults))
}

/// Dynamic inflow needs the blade's stations: refused by pointer on a rotor given by its
/// performance table (once the user rotor's own checks have passed and it is built).
pub fn check_dynamic_inflow(
    dynamic_inflow: bool,
    turbine: Option<&TurbineOnTower>,
) -> Result<(), crate::processes::process::ProcessError> {
    if dynamic_inflow && turbine.is_some_and(|t| t.turbine.rotor.performance.is_some()) {
        return Err(crate::processes::process::ProcessError::field(
            "/inputs/options/dynamic_inflow",
            "dynamic inflow needs the blade's stations: a rotor given by its performance table has none",
        ));
    }
    Ok(())
}
