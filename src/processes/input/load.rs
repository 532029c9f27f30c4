//! `load`: every force a process may be given (API.md) — wind through the thrust model, white
//! noise, AR(1), tower drag, a series, a tabulated force PDF — and their resolution, by
//! pointer, into the study tier's one load model.

use serde::Deserialize;
use utoipa::ToSchema;

use super::structure::MAX_WIND_SPEED_M_PER_S;
use super::validate::Checks;
use crate::model::presets;
use crate::model::spectra::{kaimal_length_scale_m, Kaimal, TurbulenceClass};
use crate::model::structure::Structure;
use crate::model::tabulated::TabulatedPdf;
pub use crate::study::load::{Forcing, Load, SigmaSource, WindLoad};

/// Overrides of the thesis thrust model's parameters for the regime in force.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ThrustInput {
    pub alpha: Option<f64>,
    pub beta: Option<f64>,
    pub c_mean: Option<f64>,
    pub c_fluct: Option<f64>,
    /// Wind speed where the regimes split (default 11 m/s).
    #[schema(exclusive_minimum = 0.0)]
    pub split_m_per_s: Option<f64>,
}

/// Wind at hub height: mean speed and turbulence (IEC NTM class or explicit σ_v).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WindInput {
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub v_ref_m_per_s: f64,
    /// IEC class A, B or C (default B when no σ_v is given).
    pub turbulence_class: Option<TurbulenceClass>,
    /// Explicit turbulence standard deviation instead of the class.
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
    pub sigma_v_m_per_s: Option<f64>,
    /// Hub height for L_k (default: the tower's, 90.55 m for the preset and an SDOF).
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0)]
    pub hub_height_m: Option<f64>,
    /// Kaimal length scale override (default 8.1·0.7·min(60 m, z_hub)).
    #[schema(exclusive_minimum = 0.0, maximum = 10000.0)]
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
    #[schema(exclusive_minimum = 0.0)]
    pub std_n: f64,
}

/// F = mean + X, X_t = φ X_{t−1} + Z_t.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1Input {
    #[serde(default)]
    pub mean_n: f64,
    /// In (−1, 1).
    #[schema(exclusive_minimum = -1.0, exclusive_maximum = 1.0)]
    pub phi: f64,
    /// Variance σ² of the innovations Z, N².
    #[schema(exclusive_minimum = 0.0)]
    pub noise_variance_n2: f64,
}

/// Quadratic drag along the tower (MODEL.md §7).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TowerDragInput {
    #[schema(exclusive_minimum = 0.0, maximum = 100.0)]
    pub v_ref_m_per_s: f64,
    /// Explicit σ_v; or `turbulence_class` (default B).
    #[schema(exclusive_minimum = 0.0, maximum = 50.0)]
    pub sigma_v_m_per_s: Option<f64>,
    pub turbulence_class: Option<TurbulenceClass>,
    /// Default 0.3 (the thesis).
    #[schema(exclusive_minimum = 0.0, maximum = 10.0)]
    pub drag_coefficient: Option<f64>,
    /// Default 1.25.
    #[schema(exclusive_minimum = 0.0, maximum = 10.0)]
    pub air_density_kg_per_m3: Option<f64>,
    /// Default 0.14.
    #[schema(exclusive_minimum = -1.0, exclusive_maximum = 1.0)]
    pub shear_exponent: Option<f64>,
    /// Reference height of V_ref; default the tower height (87.6 m for the preset).
    #[schema(exclusive_minimum = 0.0, maximum = 1000.0)]
    pub z_ref_m: Option<f64>,
}

/// A measured or simulated series, for a Yule–Walker fit.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SeriesInput {
    #[schema(min_items = 3, max_items = 1000000)]
    pub values: Vec<f64>,
    /// Sampling step, s (default `discretisation.time_step_s`, else 0.05).
    #[schema(exclusive_minimum = 0.0, maximum = 10.0)]
    pub time_step_s: Option<f64>,
}

/// A force PDF tabulated by the user (white forcing: a new independent force every time step):
/// densities at increasing forces, linear between them and zero outside; the PDE's force cells
/// hold its exact cell integrals, Monte Carlo draws from it by inverting its exact CDF.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ForcePdfInput {
    #[schema(min_items = 2, max_items = 100000)]
    pub force_n: Vec<f64>,
    /// 1/N, non-negative; normalised by the solver.
    #[schema(min_items = 2, max_items = 100000)]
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

/// The members of `load` the sampled routes (PDE, Monte Carlo) take.
pub const SAMPLED_MEMBERS: &[&str] = &["white_noise", "ar1", "wind", "tower_drag", "force_pdf"];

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

impl LoadRoute {
    /// A route taking the members `accepts` (refusing the others with `refusal`), a wind load
    /// by `default_forcing` when it names none.
    pub const fn new(
        accepts: &'static [&'static str],
        refusal: &'static str,
        default_forcing: Forcing,
    ) -> Self {
        Self {
            accepts,
            refusal,
            default_forcing,
            kaimal_refusal: None,
        }
    }

    /// The same, refusing a wind load's Kaimal forcing with `why`.
    pub const fn refusing_kaimal(self, why: &'static str) -> Self {
        Self {
            kaimal_refusal: Some(why),
            ..self
        }
    }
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

/// What an onshore route resolves first: the structure, the time step and the load.
pub struct Basis {
    pub structure: Option<Structure>,
    pub time_step_s: f64,
    pub load: Option<Load>,
}

impl Basis {
    /// The structure, load and time step once `checks` came back empty.
    pub fn resolved(
        self,
    ) -> Result<(Structure, Load, f64), crate::processes::process::ProcessError> {
        let structure = super::structure::resolved(self.structure)?;
        let load = self.load.ok_or_else(|| {
            crate::processes::process::ProcessError::field("/inputs/load", "invalid load")
        })?;
        Ok((structure, load, self.time_step_s))
    }
}

/// Resolves `structure` with the structural `discretisation`, the time step and `load` for
/// `route`, recording every problem by pointer.
pub fn resolve_basis(
    structure: &super::structure::StructureInput,
    disc: &super::structure::DiscretisationInput,
    load: &LoadInput,
    route: &LoadRoute,
    checks: &mut Checks,
) -> Basis {
    let structure = super::structure::resolve_structure(structure, disc, checks);
    let time_step_s = super::structure::resolve_time_step(disc, checks);
    let load = resolve_load(load, structure.as_ref(), route, checks);
    Basis {
        structure,
        time_step_s,
        load,
    }
}
