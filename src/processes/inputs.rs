//! Input types shared by the processes (API.md "Process ids and their inputs") and their
//! resolution into model parameters.

use std::fmt;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer};
use utoipa::openapi::schema::{ObjectBuilder, OneOfBuilder, Type};
use utoipa::openapi::{Ref, RefOr, Schema};
use utoipa::{PartialSchema, ToSchema};

use super::process::ProcessError;
use super::validate::Checks;
use crate::model::oscillator::Oscillator;
use crate::model::presets::{self, TOWER_PRESETS};
use crate::model::spectra::{kaimal_length_scale_m, Kaimal, TurbulenceClass};
use crate::model::structure::flexibility_matrix_mode_count;
pub use crate::model::structure::{StiffnessRoute, Structure, TowerModel};
use crate::model::tabulated::TabulatedPdf;
use crate::model::tower::TowerParams;
use crate::model::ModelError;
pub use crate::study::load::{Forcing, Load, SigmaSource, WindLoad};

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
    pub monopile: Option<super::offshore::MonopileInput>,
    /// A tower from an OpenFAST ElastoDyn tower file: `modal` only so far.
    pub elastodyn: Option<super::offshore::ElastoDynInput>,
}

/// A tower preset by name, or a custom tower.
#[derive(Debug, Clone)]
pub enum TowerInput {
    Preset(String),
    Custom(CustomTowerInput),
}

impl<'de> Deserialize<'de> for TowerInput {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TowerVisitor;
        impl<'de> Visitor<'de> for TowerVisitor {
            type Value = TowerInput;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                write!(
                    f,
                    "a preset name ({}) or a custom tower object",
                    TOWER_PRESETS.join(", ")
                )
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<TowerInput, E> {
                Ok(TowerInput::Preset(v.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<TowerInput, A::Error> {
                CustomTowerInput::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(TowerInput::Custom)
            }
        }
        deserializer.deserialize_any(TowerVisitor)
    }
}

impl PartialSchema for TowerInput {
    fn schema() -> RefOr<Schema> {
        let preset = ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(TOWER_PRESETS.iter().copied()))
            .description(Some("A built-in tower"));
        OneOfBuilder::new()
            .item(preset)
            .item(Ref::from_schema_name("CustomTowerInput"))
            .into()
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
    pub height_m: f64,
    pub base_outer_diameter_m: f64,
    pub top_outer_diameter_m: f64,
    pub base_wall_thickness_m: f64,
    pub top_wall_thickness_m: f64,
    pub youngs_modulus_pa: f64,
    /// Not used by the Euler–Bernoulli model; default E/2.6.
    pub shear_modulus_pa: Option<f64>,
    pub density_kg_per_m3: f64,
    pub rotor_mass_kg: f64,
    pub nacelle_mass_kg: f64,
    /// Structural damping ratio of every mode, in (0, 1).
    pub damping_ratio: f64,
    /// Hub height for the turbulence length scale; default the tower height.
    pub hub_height_m: Option<f64>,
    /// Lateral DOFs (also settable as `discretisation.dofs`; default 20).
    #[schema(minimum = 1, maximum = 200)]
    pub dofs: Option<u64>,
}

/// A linear single-degree-of-freedom oscillator.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SdofInput {
    pub mass_kg: f64,
    pub stiffness_n_per_m: f64,
    /// In (0, 1).
    pub damping_ratio: f64,
}

/// `discretisation` for the structural processes.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DiscretisationInput {
    /// Lateral DOFs, equally spaced (default 20).
    #[schema(minimum = 1, maximum = 200)]
    pub dofs: Option<u64>,
    pub stiffness: Option<StiffnessRoute>,
    /// Beam elements, a multiple of `dofs` (default 2 × dofs: 40 as the thesis' frame model).
    #[schema(minimum = 1, maximum = 800)]
    pub elements: Option<u64>,
    /// Sampling step of white/AR(1) forces and of the AR(1) fit, s (default 0.05).
    pub time_step_s: Option<f64>,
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

/// Resolves `structure` with `discretisation`, recording every problem in `checks`.
/// `None` when something was recorded.
pub fn resolve_structure(
    structure: &StructureInput,
    disc: &DiscretisationInput,
    checks: &mut Checks,
) -> Option<Structure> {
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
            return None;
        }
    }
    match (&structure.tower, &structure.sdof) {
        (Some(_), Some(_)) => {
            checks.error(p, "give either `tower` or `sdof`, not both");
            None
        }
        (None, None) => {
            checks.error(format!("{p}/tower"), "a `tower` or an `sdof` is required");
            None
        }
        (None, Some(sdof)) => {
            let s = format!("{p}/sdof");
            checks.positive(&format!("{s}/mass_kg"), sdof.mass_kg);
            checks.positive(&format!("{s}/stiffness_n_per_m"), sdof.stiffness_n_per_m);
            checks.open_range(&format!("{s}/damping_ratio"), sdof.damping_ratio, 0.0, 1.0);
            if structure.mode.is_some_and(|m| m != 1) {
                checks.error(format!("{p}/mode"), "an SDOF has one mode");
            }
            for (name, given) in [
                ("dofs", disc.dofs.is_some()),
                ("stiffness", disc.stiffness.is_some()),
                ("elements", disc.elements.is_some()),
            ] {
                if given {
                    checks.error(
                        format!("/inputs/discretisation/{name}"),
                        "applies to a tower, not to an SDOF",
                    );
                }
            }
            checks.is_empty().then(|| {
                Structure::Sdof(Oscillator::from_damping_ratio(
                    sdof.mass_kg,
                    sdof.stiffness_n_per_m,
                    sdof.damping_ratio,
                ))
            })
        }
        (Some(tower), None) => {
            let (name, params, tower_dofs) = match tower {
                TowerInput::Preset(name) => match presets::tower_preset(name) {
                    Some(params) => (name.clone(), params, None),
                    None => {
                        checks.error(
                            format!("{p}/tower"),
                            format!(
                                "unknown tower preset '{name}'; known: {}",
                                TOWER_PRESETS.join(", ")
                            ),
                        );
                        return None;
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
                    ("custom".to_string(), params, custom.dofs)
                }
            };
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
            let dofs_ptr = if disc.dofs.is_some() {
                "/inputs/discretisation/dofs"
            } else {
                "/inputs/structure/tower/dofs"
            };
            checks.count(dofs_ptr, dofs, 1, MAX_DOFS);
            let stiffness = disc.stiffness.unwrap_or_default();
            let mut elements = None;
            match stiffness {
                StiffnessRoute::BeamFe => {
                    let n = disc.elements.unwrap_or(2 * dofs);
                    let ptr = "/inputs/discretisation/elements";
                    checks.count(ptr, n, 1, MAX_ELEMENTS);
                    if dofs > 0 && n % dofs != 0 {
                        checks.error(
                            ptr,
                            format!("{n} elements do not place {dofs} DOFs on nodes: use a multiple of {dofs}"),
                        );
                    }
                    elements = Some(n as usize);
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
                        checks.error(
                            "/inputs/discretisation/elements",
                            "applies to the beam-fe route only",
                        );
                    }
                }
            }
            let mode = structure.mode.unwrap_or(1);
            let available = match stiffness {
                StiffnessRoute::BeamFe => dofs,
                StiffnessRoute::FlexibilityMatrix => flexibility_matrix_mode_count() as u64,
            };
            if mode == 0 || mode > available {
                checks.error(
                    format!("{p}/mode"),
                    format!("must be between 1 and {available} (the physical modes of this model), got {mode}"),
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
    }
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

/// Overrides of the thesis thrust model's parameters for the regime in force.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ThrustInput {
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    pub c_mean: Option<f64>,
    pub c_fluct: Option<f64>,
    /// Wind speed where the regimes split (default 11 m/s).
    pub split_m_per_s: Option<f64>,
}

/// Wind at hub height: mean speed and turbulence (IEC NTM class or explicit σ_v).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WindInput {
    pub v_ref_m_per_s: f64,
    /// IEC class A, B or C (default B when no σ_v is given).
    pub turbulence_class: Option<TurbulenceClass>,
    /// Explicit turbulence standard deviation instead of the class.
    pub sigma_v_m_per_s: Option<f64>,
    /// Hub height for L_k (default: the tower's, 90.55 m for the preset and an SDOF).
    pub hub_height_m: Option<f64>,
    /// Kaimal length scale override (default 8.1·0.7·min(60 m, z_hub)).
    pub length_scale_m: Option<f64>,
    pub thrust: Option<ThrustInput>,
    pub forcing: Option<Forcing>,
}

impl WindInput {
    /// A wind load of mean `v_ref_m_per_s` with the default turbulence (IEC class B).
    pub fn at(v_ref_m_per_s: f64) -> Self {
        Self {
            v_ref_m_per_s,
            turbulence_class: None,
            sigma_v_m_per_s: None,
            hub_height_m: None,
            length_scale_m: None,
            thrust: None,
            forcing: None,
        }
    }

    /// A wind load of mean `v_ref_m_per_s` and turbulence `sigma_v_m_per_s`, the rest default.
    pub fn explicit(v_ref_m_per_s: f64, sigma_v_m_per_s: f64) -> Self {
        Self {
            v_ref_m_per_s,
            turbulence_class: None,
            sigma_v_m_per_s: Some(sigma_v_m_per_s),
            hub_height_m: None,
            length_scale_m: None,
            thrust: None,
            forcing: None,
        }
    }
}

/// A new Gaussian force every time step.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WhiteNoiseInput {
    #[serde(default)]
    pub mean_n: f64,
    pub std_n: f64,
}

/// F = mean + X, X_t = φ X_{t−1} + Z_t.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1Input {
    #[serde(default)]
    pub mean_n: f64,
    /// In (−1, 1).
    pub phi: f64,
    /// Variance σ² of the innovations Z, N².
    pub noise_variance_n2: f64,
}

/// Quadratic drag along the tower (MODEL.md §7).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TowerDragInput {
    pub v_ref_m_per_s: f64,
    /// Explicit σ_v; or `turbulence_class` (default B).
    pub sigma_v_m_per_s: Option<f64>,
    pub turbulence_class: Option<TurbulenceClass>,
    /// Default 0.3 (the thesis).
    pub drag_coefficient: Option<f64>,
    /// Default 1.25.
    pub air_density_kg_per_m3: Option<f64>,
    /// Default 0.14.
    pub shear_exponent: Option<f64>,
    /// Reference height of V_ref; default the tower height (87.6 m for the preset).
    pub z_ref_m: Option<f64>,
}

/// A measured or simulated series, for a Yule–Walker fit.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SeriesInput {
    pub values: Vec<f64>,
    /// Sampling step, s (default `discretisation.time_step_s`, else 0.05).
    pub time_step_s: Option<f64>,
}

/// A force PDF tabulated by the user (white forcing: a new independent force every time step):
/// densities at increasing forces, linear between them and zero outside; the PDE's force cells
/// hold its exact cell integrals, Monte Carlo draws from it by inverting its exact CDF.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ForcePdfInput {
    pub force_n: Vec<f64>,
    /// 1/N, non-negative; normalised by the solver.
    pub density: Vec<f64>,
}

/// `load`: exactly one of these members.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum LoadInput {
    Wind(WindInput),
    WhiteNoise(WhiteNoiseInput),
    Ar1(Ar1Input),
    TowerDrag(TowerDragInput),
    Series(SeriesInput),
    ForcePdf(ForcePdfInput),
}

impl LoadInput {
    /// The member name, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Wind(_) => "wind",
            Self::WhiteNoise(_) => "white_noise",
            Self::Ar1(_) => "ar1",
            Self::TowerDrag(_) => "tower_drag",
            Self::Series(_) => "series",
            Self::ForcePdf(_) => "force_pdf",
        }
    }
}

/// Resolves σ_v from an explicit value or an IEC class (default B).
pub fn resolve_sigma_v(
    v_ref: f64,
    sigma: Option<f64>,
    class: Option<TurbulenceClass>,
    pointer: &str,
    checks: &mut Checks,
) -> (f64, SigmaSource) {
    match (sigma, class) {
        (Some(_), Some(_)) => {
            checks.error(
                pointer,
                "give `sigma_v_m_per_s` or `turbulence_class`, not both",
            );
            (f64::NAN, SigmaSource::Explicit)
        }
        (Some(s), None) => {
            checks.positive_at_most(&format!("{pointer}/sigma_v_m_per_s"), s, 50.0);
            (s, SigmaSource::Explicit)
        }
        (None, c) => {
            let c = c.unwrap_or(TurbulenceClass::B);
            (c.sigma_v_m_per_s(v_ref), SigmaSource::TurbulenceClass(c))
        }
    }
}

/// Resolves a `wind` load; `default_hub_height_m` is the structure's.
pub fn resolve_wind(wind: &WindInput, default_hub_height_m: f64, checks: &mut Checks) -> WindLoad {
    resolve_wind_at(wind, default_hub_height_m, "/inputs/load/wind", checks)
}

/// [`resolve_wind`] for a wind load at pointer `p` (a lifetime's load cases).
pub fn resolve_wind_at(
    wind: &WindInput,
    default_hub_height_m: f64,
    p: &str,
    checks: &mut Checks,
) -> WindLoad {
    resolve_wind_forced(wind, default_hub_height_m, p, Forcing::Kaimal, checks)
}

/// [`resolve_wind_at`] with the route's default forcing (the PDE's is AR(1)).
pub fn resolve_wind_forced(
    wind: &WindInput,
    default_hub_height_m: f64,
    p: &str,
    default_forcing: Forcing,
    checks: &mut Checks,
) -> WindLoad {
    checks.positive_at_most(
        &format!("{p}/v_ref_m_per_s"),
        wind.v_ref_m_per_s,
        MAX_WIND_SPEED_M_PER_S,
    );
    let (sigma_v, source) = resolve_sigma_v(
        wind.v_ref_m_per_s,
        wind.sigma_v_m_per_s,
        wind.turbulence_class,
        p,
        checks,
    );
    let hub = wind.hub_height_m.unwrap_or(default_hub_height_m);
    if wind.hub_height_m.is_some() {
        checks.positive_at_most(&format!("{p}/hub_height_m"), hub, 1000.0);
    }
    let length = wind
        .length_scale_m
        .unwrap_or_else(|| kaimal_length_scale_m(hub));
    if wind.length_scale_m.is_some() {
        checks.positive_at_most(&format!("{p}/length_scale_m"), length, 10_000.0);
    }
    let mut model = presets::thesis_thrust_model();
    let overrides = wind.thrust.clone().unwrap_or_default();
    if let Some(split) = overrides.split_m_per_s {
        checks.positive(&format!("{p}/thrust/split_m_per_s"), split);
        model.split_m_per_s = split;
    }
    let mut regime = model.regime(wind.v_ref_m_per_s);
    for (name, value, target) in [
        ("alpha", overrides.alpha, &mut regime.alpha),
        ("beta", overrides.beta, &mut regime.beta),
        ("c_mean", overrides.c_mean, &mut regime.c_mean),
        ("c_fluct", overrides.c_fluct, &mut regime.c_fluct),
    ] {
        if let Some(v) = value {
            checks.finite_value(&format!("{p}/thrust/{name}"), v);
            *target = v;
        }
    }
    WindLoad {
        v_ref_m_per_s: wind.v_ref_m_per_s,
        sigma_v_m_per_s: sigma_v,
        sigma_v_source: source,
        hub_height_m: hub,
        kaimal: Kaimal {
            mean_speed_m_per_s: wind.v_ref_m_per_s,
            sigma_v_m_per_s: sigma_v,
            length_scale_m: length,
        },
        thrust: regime,
        forcing: wind.forcing.unwrap_or(default_forcing),
    }
}

/// Checks a `white_noise` load.
pub fn check_white_noise(w: &WhiteNoiseInput, checks: &mut Checks) {
    checks.finite_value("/inputs/load/white_noise/mean_n", w.mean_n);
    checks.positive("/inputs/load/white_noise/std_n", w.std_n);
}

/// Largest number of points of a tabulated `force_pdf`.
pub const MAX_FORCE_PDF_POINTS: usize = 100_000;

/// Checks a `force_pdf` load and returns its law (`None` after recording the problem).
pub fn resolve_force_pdf(t: &ForcePdfInput, checks: &mut Checks) -> Option<TabulatedPdf> {
    let q = "/inputs/load/force_pdf";
    if t.force_n.len() != t.density.len() || t.force_n.len() < 2 {
        checks.error(
            format!("{q}/density"),
            "needs as many values as force_n, at least 2",
        );
        return None;
    }
    if t.force_n.len() > MAX_FORCE_PDF_POINTS {
        checks.error(
            format!("{q}/force_n"),
            format!("exceeds the limit of {MAX_FORCE_PDF_POINTS} points"),
        );
        return None;
    }
    let mut ok = true;
    if let Some(i) = t.force_n.iter().position(|v| !v.is_finite()) {
        checks.error(format!("{q}/force_n/{i}"), "must be a finite number");
        ok = false;
    } else if let Some(i) = t.force_n.windows(2).position(|w| w[1] <= w[0]) {
        checks.error(format!("{q}/force_n/{}", i + 1), "forces must increase");
        ok = false;
    }
    if let Some(i) = t.density.iter().position(|v| !v.is_finite() || *v < 0.0) {
        checks.error(
            format!("{q}/density/{i}"),
            "must be a finite, non-negative number",
        );
        ok = false;
    } else if t.density.iter().all(|v| *v == 0.0) {
        checks.error(format!("{q}/density"), "is zero everywhere");
        ok = false;
    }
    if !ok {
        return None;
    }
    let law = TabulatedPdf::new(&t.force_n, &t.density);
    if law.is_none() {
        checks.error(
            format!("{q}/density"),
            "does not integrate to a finite, positive mass",
        );
    }
    law
}

/// Checks an `ar1` load and returns the innovations' standard deviation.
pub fn check_ar1(a: &Ar1Input, checks: &mut Checks) -> f64 {
    checks.finite_value("/inputs/load/ar1/mean_n", a.mean_n);
    checks.open_range("/inputs/load/ar1/phi", a.phi, -1.0, 1.0);
    checks.positive("/inputs/load/ar1/noise_variance_n2", a.noise_variance_n2);
    a.noise_variance_n2.max(0.0).sqrt()
}

/// Resolves a `tower_drag` load (defaults: C_D 0.3, ρ 1.25 kg/m³, α 0.14, z_ref the tower
/// height), recording every problem; an SDOF is refused.
pub fn resolve_drag(
    t: &TowerDragInput,
    structure: Option<&Structure>,
    checks: &mut Checks,
) -> crate::model::drag::DragParams {
    let q = "/inputs/load/tower_drag";
    checks.positive_at_most(
        &format!("{q}/v_ref_m_per_s"),
        t.v_ref_m_per_s,
        MAX_WIND_SPEED_M_PER_S,
    );
    let (sigma, _) = resolve_sigma_v(
        t.v_ref_m_per_s,
        t.sigma_v_m_per_s,
        t.turbulence_class,
        q,
        checks,
    );
    let cd = t.drag_coefficient.unwrap_or(0.3);
    checks.positive_at_most(&format!("{q}/drag_coefficient"), cd, 10.0);
    let rho = t.air_density_kg_per_m3.unwrap_or(1.25);
    checks.positive_at_most(&format!("{q}/air_density_kg_per_m3"), rho, 10.0);
    let alpha = t.shear_exponent.unwrap_or(0.14);
    checks.open_range(&format!("{q}/shear_exponent"), alpha, -1.0, 1.0);
    let z_ref = t.z_ref_m.unwrap_or(match structure {
        Some(Structure::Tower { model, .. }) => model.params.height_m,
        _ => 87.6,
    });
    checks.positive_at_most(&format!("{q}/z_ref_m"), z_ref, 1000.0);
    if matches!(structure, Some(Structure::Sdof(_))) {
        checks.error(
            "/inputs/structure/sdof",
            "drag along the tower needs a tower",
        );
    }
    crate::model::drag::DragParams {
        v_ref_m_per_s: t.v_ref_m_per_s,
        sigma_v_m_per_s: sigma,
        drag_coefficient: cd,
        air_density_kg_per_m3: rho,
        shear_exponent: alpha,
        z_ref_m: z_ref,
    }
}

/// Maps a model error raised while preparing into a field error where it has one.
pub fn model_error_at(pointer: &str, err: ModelError) -> ProcessError {
    match err {
        ModelError::ModeOutOfRange { .. } => ProcessError::field(pointer, err.to_string()),
        other => ProcessError::Solver(other),
    }
}

/// The loads a route takes.
pub struct LoadRoute {
    /// The members of `load` it accepts (`white_noise`, `ar1`, `wind`, `tower_drag`, `force_pdf`).
    pub accepts: &'static [&'static str],
    /// Why it refuses the others.
    pub refusal: &'static str,
    /// The forcing of a wind load that does not name one.
    pub default_forcing: Forcing,
    /// Why it refuses a wind load's Kaimal forcing, if it does (the PDE needs a sampled force).
    pub kaimal_refusal: Option<&'static str>,
}

/// Resolves `load` for a route on `structure`, recording every problem by pointer.
pub fn resolve_load(
    load: &LoadInput,
    structure: Option<&Structure>,
    route: &LoadRoute,
    checks: &mut Checks,
) -> Option<Load> {
    let p = "/inputs/load";
    if !route.accepts.contains(&load.kind()) {
        checks.error(format!("{p}/{}", load.kind()), route.refusal);
        return None;
    }
    match load {
        LoadInput::WhiteNoise(w) => {
            check_white_noise(w, checks);
            Some(Load::WhiteNoise {
                mean_n: w.mean_n,
                std_n: w.std_n,
            })
        }
        LoadInput::Ar1(a) => {
            let noise_std_n = check_ar1(a, checks);
            Some(Load::Ar1 {
                mean_n: a.mean_n,
                phi: a.phi,
                noise_std_n,
            })
        }
        LoadInput::Wind(w) => {
            let hub = structure.map_or_else(presets::thesis_hub_height_m, Structure::hub_height_m);
            let wind =
                resolve_wind_forced(w, hub, "/inputs/load/wind", route.default_forcing, checks);
            if let (Some(message), Forcing::Kaimal) = (route.kaimal_refusal, wind.forcing) {
                checks.error(format!("{p}/wind/forcing"), message);
            }
            Some(Load::Wind(wind))
        }
        LoadInput::TowerDrag(t) => Some(Load::TowerDrag(resolve_drag(t, structure, checks))),
        LoadInput::ForcePdf(t) => resolve_force_pdf(t, checks).map(Load::Tabulated),
        LoadInput::Series(_) => None,
    }
}
