//! Process `rotor`: a rotor by blade-element momentum with its baseline controller — the steady
//! operating curve over a list of wind speeds with the thrust and torque derivatives, the Cp/Ct
//! surfaces, the spanwise loads at one speed (issue 22, Rotor I).

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::rotor::user_turbine;
pub use super::input::rotor::{
    DrivetrainInput, RnaInput, RotorChoice, UserRotorInput, MAX_AIRFOILS, MAX_ROTOR_FILE_BYTES,
};
use super::input::Checks;
use super::process::{respond, Limits, Locus, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
/// OpenFAST's steady states of the built-in rotor, for the service's presets.
pub use crate::rotor::nrel5mw::{openfast_rigid, OpenFastRigid};
use crate::rotor::{nrel5mw, AirfoilAerodynamics};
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
