//! Process `rotor`: a rotor by blade-element momentum with its baseline controller — the steady
//! operating curve over a list of wind speeds with the thrust and torque derivatives, the Cp/Ct
//! surfaces, the spanwise loads at one speed (issue 22, Rotor I).

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::Checks;
use super::process::{respond, Limits, Locus, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
use crate::rotor::files::{
    build_rotor, parse_aerodyn_blade, parse_airfoil, table_rotor, RotorLayout,
};
/// OpenFAST's steady states of the built-in rotor, for the service's presets.
pub use crate::rotor::nrel5mw::{openfast_rigid, OpenFastRigid};
use crate::rotor::table::parse_performance_table;
use crate::rotor::{nrel5mw, AirfoilAerodynamics, Turbine};
use crate::study::error::Part;
use crate::study::rotor::{RotorOutcome, RotorProblem, SurfaceAxes};

/// Inputs of `rotor`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"structure": {"rotor": "nrel5mw"}, "wind_speeds_m_per_s": [4, 8, 11.4, 15, 25]}))]
pub struct RotorInputs {
    pub structure: RotorStructureInput,
    /// Hub-height wind speeds of the operating curve, each 0 to 50 m/s (default 0, 1, …, 50).
    #[serde(default)]
    pub wind_speeds_m_per_s: Option<Vec<f64>>,
    #[serde(default)]
    pub options: RotorOptions,
}

/// The rotor.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RotorStructureInput {
    /// A built-in rotor, "nrel5mw" (OpenFAST's NREL 5-MW rotor, drivetrain and baseline
    /// controller), or a user rotor from its AeroDyn files.
    #[schema(value_type = RotorChoice)]
    pub rotor: Value,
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
    /// VS_MaxTq, VS_Rgn3MP; SI: rad, rad/s on the generator, N·m, W, per cent for VS_SlPc);
    /// each omitted takes the NREL 5-MW's, and the results' settings name them.
    #[serde(default)]
    pub controller: Option<std::collections::BTreeMap<String, f64>>,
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

/// An evenly spaced axis.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RotorAxisInput {
    pub from: f64,
    pub to: f64,
    /// Points, 2 to 200, both ends included.
    pub count: u64,
}

/// The Cp/Ct surfaces' axes.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RotorSurfaceInput {
    /// Tip-speed ratios, each in (0, 30] (default 60 points from 0.1 to 22, as ROSCO's table).
    #[serde(default)]
    pub tip_speed_ratio: Option<RotorAxisInput>,
    /// Pitch angles, each in [−30, 90]° (default 80 points from −5 to 40°).
    #[serde(default)]
    pub pitch_deg: Option<RotorAxisInput>,
}

/// Options of `rotor`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct RotorOptions {
    /// Power-law exponent of the wind's vertical profile over the rotor (default 0: uniform, as
    /// OpenFAST's steady-state runs); 0 to 1.
    #[serde(default)]
    pub shear_exponent: Option<f64>,
    /// The Cp/Ct surfaces; `{}` for the default axes, absent for none.
    #[serde(default)]
    pub surfaces: Option<RotorSurfaceInput>,
    /// The wind speed of the spanwise loads, 0 to 50 m/s (default 8).
    #[serde(default)]
    pub spanwise_at_m_per_s: Option<f64>,
    /// The coefficients of the loads: "beddoes_leishman" (default: the steady limit of
    /// AeroDyn's unsteady airfoil model, UA_Mod 3, on the airfoils that carry its coefficients,
    /// as OpenFAST runs the NREL 5-MW) or "static" (the polars' tables, as AeroDyn with
    /// AFAeroMod 1, CCBlade or WT_Perf). The inductions take the tables either way, as AeroDyn.
    #[serde(default)]
    pub airfoil_aerodynamics: Option<String>,
}

/// Most wind speeds in one operating curve.
pub const MAX_WIND_SPEEDS: usize = 500;
/// Most points of one surface axis, and of both together.
pub const MAX_AXIS_POINTS: u64 = 200;
pub const MAX_SURFACE_POINTS: u64 = 20_000;

process! {
    /// Rotor aerodynamics and control
    ///
    /// Steady blade-element momentum (Ning's residual in the inflow angle, Prandtl tip and hub
    /// losses, Buhl's high-induction correction, tangential induction, precone and tilt) with
    /// the baseline controller's torque regions and PI pitch: rotor speed, pitch, thrust,
    /// torque, aerodynamic and generator power, Cp, Ct and the partial derivatives of thrust and
    /// torque over wind speeds 0 to 50 m/s; Cp/Ct surfaces; spanwise loads and inductions.
    RotorProcess = "rotor", RotorInputs => RotorResults(RotorOutcome), prepare
}

fn axis(
    checks: &mut Checks,
    pointer: &str,
    given: Option<&RotorAxisInput>,
    default: (f64, f64, u64),
    range: (f64, f64),
) -> Vec<f64> {
    let (from, to, count) = given.map_or(default, |a| (a.from, a.to, a.count));
    let before = checks.len();
    checks.count(&format!("{pointer}/count"), count, 2, MAX_AXIS_POINTS);
    for (name, value) in [("from", from), ("to", to)] {
        let p = format!("{pointer}/{name}");
        checks.finite_value(&p, value);
        if value.is_finite() && !(value >= range.0 && value <= range.1) {
            checks.error(
                p,
                format!("must lie in [{}, {}], got {value}", range.0, range.1),
            );
        }
    }
    if from.is_finite() && to.is_finite() && to <= from {
        checks.error(format!("{pointer}/to"), "must exceed `from`");
    }
    if checks.len() > before {
        return Vec::new();
    }
    (0..count)
        .map(|k| from + (to - from) * k as f64 / (count - 1) as f64)
        .collect()
}

/// A user rotor's turbine, each fault at its pointer; `None` when any.
fn user_turbine(value: &Value, checks: &mut Checks) -> Option<(Turbine, Vec<String>)> {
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

fn prepare(raw: &RotorInputs, _: &Value, _: &Limits) -> Preparation {
    let mut checks = Checks::new();
    let (mut turbine, mut name, mut defaults) = (None, String::new(), Vec::new());
    match &raw.structure.rotor {
        Value::String(s) if s == "nrel5mw" => {
            turbine = Some(nrel5mw::turbine().clone());
            name = s.clone();
        }
        Value::Object(_) => {
            if let Some((t, d)) = user_turbine(&raw.structure.rotor, &mut checks) {
                turbine = Some(t);
                defaults = d;
                name = "user".into();
            }
        }
        other => checks.error(
            "/inputs/structure/rotor",
            format!(
                "unknown rotor {other}; the built-in rotor is \"nrel5mw\", or give a user rotor \
                 {{\"aerodyn_blade\": …, \"airfoils\": […], …}}"
            ),
        ),
    }
    let speeds = raw
        .wind_speeds_m_per_s
        .clone()
        .unwrap_or_else(|| (0..=50).map(f64::from).collect());
    if speeds.is_empty() {
        checks.error(
            "/inputs/wind_speeds_m_per_s",
            "give at least one wind speed",
        );
    }
    if speeds.len() > MAX_WIND_SPEEDS {
        return Err(ProcessError::LimitExceeded {
            pointer: "/inputs/wind_speeds_m_per_s".into(),
            message: format!(
                "{} wind speeds exceed the limit of {MAX_WIND_SPEEDS}",
                speeds.len()
            ),
            limit: MAX_WIND_SPEEDS as f64,
            requested: speeds.len() as f64,
        });
    }
    for (k, v) in speeds.iter().enumerate() {
        wind_speed(&mut checks, &format!("/inputs/wind_speeds_m_per_s/{k}"), *v);
    }
    let shear = raw.options.shear_exponent.unwrap_or(0.0);
    let p = "/inputs/options/shear_exponent";
    checks.finite_value(p, shear);
    if shear.is_finite() && !(0.0..=1.0).contains(&shear) {
        checks.error(p, format!("must lie in [0, 1], got {shear}"));
    }
    if shear != 0.0
        && turbine
            .as_ref()
            .is_some_and(|t| t.rotor.performance.is_some())
    {
        checks.error(
            p,
            "a performance-table rotor has no blade to shear: the table holds the wind it was made in",
        );
    }
    let spanwise = raw.options.spanwise_at_m_per_s.unwrap_or(8.0);
    wind_speed(&mut checks, "/inputs/options/spanwise_at_m_per_s", spanwise);
    let surface = raw.options.surfaces.as_ref().map(|s| {
        let p = "/inputs/options/surfaces";
        SurfaceAxes {
            tip_speed_ratio: axis(
                &mut checks,
                &format!("{p}/tip_speed_ratio"),
                s.tip_speed_ratio.as_ref(),
                (0.1, 22.0, 60),
                (1e-3, 30.0),
            ),
            pitch_deg: axis(
                &mut checks,
                &format!("{p}/pitch_deg"),
                s.pitch_deg.as_ref(),
                (-5.0, 40.0, 80),
                (-30.0, 90.0),
            ),
        }
    });
    if let Some(s) = &surface {
        let n = (s.tip_speed_ratio.len() * s.pitch_deg.len()) as u64;
        if n > MAX_SURFACE_POINTS {
            return Err(ProcessError::LimitExceeded {
                pointer: "/inputs/options/surfaces".into(),
                message: format!("{n} surface points exceed the limit of {MAX_SURFACE_POINTS}"),
                limit: MAX_SURFACE_POINTS as f64,
                requested: n as f64,
            });
        }
    }
    let model = match raw.options.airfoil_aerodynamics.as_deref() {
        None | Some("beddoes_leishman") => Some(AirfoilAerodynamics::BeddoesLeishmanSteady),
        Some("static") => Some(AirfoilAerodynamics::Static),
        Some(other) => {
            checks.error(
                "/inputs/options/airfoil_aerodynamics",
                format!("unknown airfoil model {other:?}: \"beddoes_leishman\" or \"static\""),
            );
            None
        }
    };
    checks.finish()?;
    if let (Some(t), Some(m)) = (turbine.as_mut(), model) {
        t.rotor.airfoil_aerodynamics = m;
    }
    let turbine =
        turbine.ok_or_else(|| ProcessError::field("/inputs/structure/rotor", "no rotor"))?;
    Ok(Box::new(RotorProblem {
        name,
        controller_defaults: defaults,
        turbine,
        wind_speeds_m_per_s: speeds,
        shear_exponent: shear,
        surface,
        spanwise_at_m_per_s: spanwise,
    }))
}

fn wind_speed(checks: &mut Checks, pointer: &str, v: f64) {
    checks.finite_value(pointer, v);
    if v.is_finite() && !(0.0..=50.0).contains(&v) {
        checks.error(pointer, format!("must lie in 0 to 50 m/s, got {v}"));
    }
}

/// The rotor process's pointers: the rotor is its one part.
fn rotor_pointer(locus: Locus) -> String {
    match locus {
        Locus::Part(Part::Structure) => "/inputs/structure/rotor".into(),
        _ => "/inputs".into(),
    }
}

impl Prepared for RotorProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("rotor", self.solve(observer), rotor_pointer)
    }
}
