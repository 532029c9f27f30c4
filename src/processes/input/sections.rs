//! The optional `sections`, `fatigue` and `extremes` inputs of `analytic`, `monte-carlo`, `pde`
//! and `lifetime` (API.md "Sections, fatigue, extremes, lifetime"), their validation, and the
//! section documents every route fills in. The engines are `model::sections` (geometry, moment
//! shapes) and `fatigue` (counting, damage, extremes).

use serde::{Deserialize, Deserializer};
use utoipa::openapi::schema::Schema;
use utoipa::openapi::RefOr;
use utoipa::{PartialSchema, ToSchema};

use super::schema::name_or_object_schema;
use super::structure::StructureInput;
use super::validate::{name_or_object, Checks};
use crate::fatigue::assess::FatigueSettings;
use crate::fatigue::sn::{SnCurve, THICKNESS_EXPONENT_D_E};
use crate::model::structure::{Structure, TowerModel};
pub use crate::study::sections::{ExtremesSettings, SectionPlan};

/// Most sections one result may hold.
pub const MAX_SECTIONS: usize = 201;
/// Most modes that may be superposed.
pub const MAX_MODES: usize = 20;
/// Most quantiles of a maximum.
pub const MAX_QUANTILES: usize = 20;
/// The default short-term period of the extremes, s.
pub const DEFAULT_DURATION_S: f64 = 600.0;
/// Largest stress-concentration factor accepted.
pub const MAX_SCF: f64 = 20.0;

/// `sections`: where along the tower stresses are computed.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SectionsInput {
    /// Heights above the base, within [0, tower height] (default: the base and every DOF).
    #[schema(min_items = 1, max_items = 201)]
    pub heights_m: Option<Vec<f64>>,
}

/// A built-in S–N curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SnCurveName {
    DnvD,
    DnvE,
}

/// `fatigue.sn_curve`: `"dnv-d"`, `"dnv-e"` or a user curve.
#[derive(Debug, Clone)]
pub enum SnCurveInput {
    Named(SnCurveName),
    Custom(CustomSnCurve),
}

impl<'de> Deserialize<'de> for SnCurveInput {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        name_or_object(
            deserializer,
            "\"dnv-d\", \"dnv-e\" or a curve object {m1, log10_a1, ...}",
            |name| {
                match name {
                "dnv-d" => Ok(SnCurveInput::Named(SnCurveName::DnvD)),
                "dnv-e" => Ok(SnCurveInput::Named(SnCurveName::DnvE)),
                other => Err(format!(
                    "unknown S-N curve '{other}': built in are \"dnv-d\" and \"dnv-e\", or give {{m1, log10_a1, m2, log10_a2, knee_cycles}}"
                )),
            }
            },
            SnCurveInput::Custom,
        )
    }
}

impl PartialSchema for SnCurveInput {
    fn schema() -> RefOr<Schema> {
        name_or_object_schema(
            &["dnv-d", "dnv-e"],
            "DNV-RP-C203 curve D or E in air",
            "CustomSnCurve",
        )
    }
}

impl ToSchema for SnCurveInput {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("CustomSnCurve".into(), CustomSnCurve::schema()));
    }
}

/// A user S–N curve: N = ā₁ Δσ^(−m₁) up to `knee_cycles`, ā₂ Δσ^(−m₂) beyond (Δσ in MPa).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CustomSnCurve {
    #[schema(exclusive_minimum = 0.0, maximum = 20.0)]
    pub m1: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 40.0)]
    pub log10_a1: f64,
    /// Second slope (give it with `log10_a2`, or neither for one slope).
    #[schema(exclusive_minimum = 0.0, maximum = 40.0)]
    pub m2: Option<f64>,
    #[schema(exclusive_minimum = 0.0, maximum = 60.0)]
    pub log10_a2: Option<f64>,
    /// Cycles at the knee (default 10⁷).
    #[schema(exclusive_minimum = 0.0, maximum = 1e15)]
    pub knee_cycles: Option<f64>,
    /// Ranges at or below this do no damage (default none).
    #[schema(exclusive_minimum = 0.0)]
    pub cutoff_mpa: Option<f64>,
    /// Thickness exponent k (default 0.20, as curves D and E).
    #[schema(minimum = 0.0, maximum = 1.0)]
    pub thickness_exponent: Option<f64>,
}

/// Declares an input that holds the fatigue members — `sn_curve`, `scf`,
/// `thickness_correction`, `wohler_exponent`, `reference_cycles` — after its own, with
/// `fatigue()` giving them as a [`FatigueInput`].
macro_rules! fatigue_members {
    ($(#[$meta:meta])* $name:ident { $($(#[$fmeta:meta])* $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Default, serde::Deserialize, utoipa::ToSchema)]
        #[serde(deny_unknown_fields)]
        pub struct $name {
            $($(#[$fmeta])* pub $field: $ty,)*
            /// `"dnv-d"` (default), `"dnv-e"` or a user curve.
            pub sn_curve: Option<$crate::processes::input::sections::SnCurveInput>,
            /// Stress-concentration factor on the nominal range of the damage (default 1, at
            /// most 20).
            #[schema(exclusive_minimum = 0.0, maximum = 20.0)]
            pub scf: Option<f64>,
            /// DNV-RP-C203 thickness correction (t/25 mm)^k of the damage for walls over 25 mm
            /// (default true).
            pub thickness_correction: Option<bool>,
            /// Wöhler exponent m of the DEL (default 4).
            #[schema(exclusive_minimum = 0.0, maximum = 20.0)]
            pub wohler_exponent: Option<f64>,
            /// N_eq of the DEL (default 10⁷).
            #[schema(exclusive_minimum = 0.0, maximum = 1e15)]
            pub reference_cycles: Option<f64>,
        }

        impl $name {
            /// The fatigue members.
            pub fn fatigue(&self) -> $crate::processes::input::sections::FatigueInput {
                $crate::processes::input::sections::FatigueInput {
                    sn_curve: self.sn_curve.clone(),
                    scf: self.scf,
                    thickness_correction: self.thickness_correction,
                    wohler_exponent: self.wohler_exponent,
                    reference_cycles: self.reference_cycles,
                }
            }
        }
    };
}
pub(crate) use fatigue_members;

fatigue_members! {
    /// `fatigue`: S–N curve, factors and the DEL's convention.
    FatigueInput {}
}

/// `extremes`: the short-term period and the quantiles of its maximum.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ExtremesInput {
    /// Default 600 s.
    #[schema(exclusive_minimum = 0.0, maximum = 1e8)]
    pub duration_s: Option<f64>,
    /// Probabilities in (0, 1) (default [0.5, 0.9, 0.99]).
    #[schema(max_items = 20)]
    pub quantiles: Option<Vec<f64>>,
    /// `lifetime` only: the return period of the long-term extremes (default 50 years).
    #[schema(exclusive_minimum = 0.0, maximum = 1e4)]
    pub return_period_years: Option<f64>,
}

/// The inputs a process passes to [`resolve_plan`].
pub struct PlanInputs<'a> {
    pub structure: &'a StructureInput,
    pub sections: Option<&'a SectionsInput>,
    pub fatigue: Option<&'a FatigueInput>,
    pub extremes: Option<&'a ExtremesInput>,
    /// Whether `return_period_years` may be given (`lifetime`).
    pub lifetime: bool,
    /// The modes superposed by default (`[mode]` for the single-mode routes).
    pub default_modes: Vec<usize>,
    /// Whether the route superposes modes at all (`pde` does not).
    pub superposes: bool,
}

impl<'a> PlanInputs<'a> {
    /// A route's plan inputs: the modes 1–3 superposed by default, no return period.
    pub fn new(
        structure: &'a StructureInput,
        sections: Option<&'a SectionsInput>,
        fatigue: Option<&'a FatigueInput>,
        extremes: Option<&'a ExtremesInput>,
    ) -> Self {
        Self {
            structure,
            sections,
            fatigue,
            extremes,
            lifetime: false,
            default_modes: vec![1, 2, 3],
            superposes: true,
        }
    }

    /// A route whose sections are of `structure.mode` by default, which may still list
    /// `modes` (Monte Carlo of drag along the tower, projected on one mode).
    pub fn single_mode_superposed(self) -> Self {
        let mode = self.structure.mode.unwrap_or(1) as usize;
        Self {
            default_modes: vec![mode],
            ..self
        }
    }

    /// A route that solves `structure.mode` alone (the PDE): it superposes nothing.
    pub fn single_mode(self) -> Self {
        let mode = self.structure.mode.unwrap_or(1) as usize;
        Self {
            default_modes: vec![mode],
            superposes: false,
            ..self
        }
    }
}

/// Checks `sections`, `fatigue`, `extremes` and `structure.modes` against the resolved tower;
/// `None` when none of them was given (and the route is not `lifetime`) or an error was recorded.
pub fn resolve_plan(
    inputs: &PlanInputs,
    structure: Option<&Structure>,
    checks: &mut Checks,
) -> Option<SectionPlan> {
    let asked = inputs.sections.is_some()
        || inputs.fatigue.is_some()
        || inputs.extremes.is_some()
        || inputs.structure.modes.is_some();
    if !asked && !inputs.lifetime {
        return None;
    }
    let before = checks.len();
    let tower = match structure {
        Some(Structure::Tower { model, .. }) => Some(model),
        Some(Structure::Sdof(_)) => {
            checks.error(
                "/inputs/structure/sdof",
                "sections, fatigue and extremes need a tower (an SDOF has no sections)",
            );
            None
        }
        None => None,
    };
    let heights = resolve_heights(inputs.sections, tower, checks);
    let modes = resolve_modes(inputs, tower, checks);
    let (fatigue, sn_curve) = resolve_fatigue(
        inputs.fatigue.unwrap_or(&FatigueInput::default()),
        "/inputs/fatigue",
        checks,
    );
    let extremes = resolve_extremes(inputs.extremes, inputs.lifetime, checks);
    (checks.len() == before && tower.is_some()).then_some(SectionPlan {
        heights_m: heights,
        modes,
        fatigue,
        sn_curve,
        extremes,
    })
}

fn resolve_heights(
    sections: Option<&SectionsInput>,
    tower: Option<&TowerModel>,
    checks: &mut Checks,
) -> Vec<f64> {
    let p = "/inputs/sections/heights_m";
    let Some(tower) = tower else {
        return Vec::new();
    };
    let h = tower.params.height_m;
    match sections.and_then(|s| s.heights_m.as_ref()) {
        None => {
            let lumped = tower.params.discretise(tower.dofs);
            std::iter::once(0.0)
                .chain(lumped.heights_m.iter().copied())
                .collect()
        }
        Some(list) => {
            if list.is_empty() {
                checks.error(p, "give at least one height");
            }
            if list.len() > MAX_SECTIONS {
                checks.error(
                    p,
                    format!("{} heights exceed the limit of {MAX_SECTIONS}", list.len()),
                );
            }
            for (i, z) in list.iter().enumerate() {
                if !z.is_finite() || *z < 0.0 || *z > h {
                    checks.error(
                        format!("{p}/{i}"),
                        format!("{z} m is outside the tower: heights lie in [0, {h}] m"),
                    );
                }
            }
            list.clone()
        }
    }
}

fn resolve_modes(
    inputs: &PlanInputs,
    tower: Option<&TowerModel>,
    checks: &mut Checks,
) -> Vec<usize> {
    let p = "/inputs/structure/modes";
    let Some(tower) = tower else {
        return Vec::new();
    };
    let available = tower.available_modes();
    match &inputs.structure.modes {
        None => inputs
            .default_modes
            .iter()
            .copied()
            .filter(|m| *m <= available)
            .collect(),
        Some(list) => {
            if !inputs.superposes {
                checks.error(
                    p,
                    "this route solves one mode (`mode`); superposed modes are for analytic and monte-carlo",
                );
            }
            if list.is_empty() {
                checks.error(p, "give at least one mode");
            }
            if list.len() > MAX_MODES {
                checks.error(
                    p,
                    format!("{} modes exceed the limit of {MAX_MODES}", list.len()),
                );
            }
            let mut seen = Vec::new();
            for (i, m) in list.iter().enumerate() {
                if *m == 0 || *m as usize > available {
                    checks.error(
                        format!("{p}/{i}"),
                        format!("must be between 1 and {available} (the physical modes of this model), got {m}"),
                    );
                } else if seen.contains(m) {
                    checks.error(format!("{p}/{i}"), format!("mode {m} is listed twice"));
                }
                seen.push(*m);
            }
            list.iter().map(|m| *m as usize).collect()
        }
    }
}

/// Checks a fatigue input whose members sit at `p` and returns its settings and the S–N
/// curve's name (defaults: DNV D, SCF 1, thickness correction, m 4, N_eq 10⁷).
pub fn resolve_fatigue(
    f: &FatigueInput,
    p: &str,
    checks: &mut Checks,
) -> (FatigueSettings, String) {
    let (curve, name, exponent) = match &f.sn_curve {
        None | Some(SnCurveInput::Named(SnCurveName::DnvD)) => (
            SnCurve::dnv_d(),
            "dnv-d".to_string(),
            THICKNESS_EXPONENT_D_E,
        ),
        Some(SnCurveInput::Named(SnCurveName::DnvE)) => (
            SnCurve::dnv_e(),
            "dnv-e".to_string(),
            THICKNESS_EXPONENT_D_E,
        ),
        Some(SnCurveInput::Custom(c)) => {
            let (curve, k) = check_custom_curve(c, &format!("{p}/sn_curve"), checks);
            (curve, "custom".to_string(), k)
        }
    };
    let scf = f.scf.unwrap_or(1.0);
    checks.positive_at_most(&format!("{p}/scf"), scf, MAX_SCF);
    let wohler = f.wohler_exponent.unwrap_or(4.0);
    checks.positive_at_most(&format!("{p}/wohler_exponent"), wohler, 20.0);
    let reference = f.reference_cycles.unwrap_or(1e7);
    checks.positive_at_most(&format!("{p}/reference_cycles"), reference, 1e15);
    (
        FatigueSettings {
            curve,
            scf,
            thickness_exponent: f.thickness_correction.unwrap_or(true).then_some(exponent),
            wohler_exponent: wohler,
            reference_cycles: reference,
        },
        name,
    )
}

fn check_custom_curve(c: &CustomSnCurve, p: &str, checks: &mut Checks) -> (SnCurve, f64) {
    checks.positive_at_most(&format!("{p}/m1"), c.m1, 20.0);
    checks.positive_at_most(&format!("{p}/log10_a1"), c.log10_a1, 40.0);
    let knee = c.knee_cycles.unwrap_or(1e7);
    checks.positive_at_most(&format!("{p}/knee_cycles"), knee, 1e15);
    if let Some(cut) = c.cutoff_mpa {
        checks.positive(&format!("{p}/cutoff_mpa"), cut);
    }
    let k = c.thickness_exponent.unwrap_or(THICKNESS_EXPONENT_D_E);
    if !(k.is_finite() && (0.0..=1.0).contains(&k)) {
        checks.error(
            format!("{p}/thickness_exponent"),
            format!("must lie in [0, 1], got {k}"),
        );
    }
    let mut curve = SnCurve {
        m1: c.m1,
        log10_a1: c.log10_a1,
        m2: None,
        log10_a2: None,
        knee_cycles: knee,
        cutoff_mpa: c.cutoff_mpa,
    };
    match (c.m2, c.log10_a2) {
        (None, None) => {}
        (Some(m2), Some(a2)) => {
            checks.positive_at_most(&format!("{p}/m2"), m2, 40.0);
            checks.positive_at_most(&format!("{p}/log10_a2"), a2, 60.0);
            if m2.is_finite() && m2 > 0.0 && c.m1.is_finite() && m2 < c.m1 {
                checks.error(
                    format!("{p}/m2"),
                    format!("the slope beyond the knee must not be steeper than the first: m2 {m2} < m1 {}", c.m1),
                );
            }
            curve.m2 = Some(m2);
            curve.log10_a2 = Some(a2);
            // The two slopes must meet at the knee (DNV's rounded tables do within 1e-3
            // decades), or N(Δσ) would jump there.
            let s_knee = curve.knee_mpa();
            let gap = a2 - m2 * s_knee.log10() - knee.log10();
            if s_knee.is_finite() && gap.is_finite() && gap.abs() > 0.02 {
                checks.error(
                    format!("{p}/log10_a2"),
                    format!(
                        "the second slope does not meet the first at the knee ({knee:e} cycles, {s_knee:.4} MPa): it gives log10 N = {:.4} there; log10_a2 = {:.4} would",
                        a2 - m2 * s_knee.log10(),
                        knee.log10() + m2 * s_knee.log10()
                    ),
                );
            }
        }
        (Some(_), None) => checks.error(
            format!("{p}/log10_a2"),
            "a second slope `m2` needs its `log10_a2`",
        ),
        (None, Some(_)) => checks.error(format!("{p}/m2"), "`log10_a2` needs its slope `m2`"),
    }
    (curve, k)
}

fn resolve_extremes(
    input: Option<&ExtremesInput>,
    lifetime: bool,
    checks: &mut Checks,
) -> ExtremesSettings {
    let p = "/inputs/extremes";
    let default = ExtremesInput::default();
    let e = input.unwrap_or(&default);
    let duration = e.duration_s.unwrap_or(DEFAULT_DURATION_S);
    checks.positive_at_most(&format!("{p}/duration_s"), duration, 1e8);
    let quantiles = e.quantiles.clone().unwrap_or_else(|| vec![0.5, 0.9, 0.99]);
    if quantiles.len() > MAX_QUANTILES {
        checks.error(
            format!("{p}/quantiles"),
            format!(
                "{} quantiles exceed the limit of {MAX_QUANTILES}",
                quantiles.len()
            ),
        );
    }
    for (i, q) in quantiles.iter().enumerate() {
        checks.open_range(&format!("{p}/quantiles/{i}"), *q, 0.0, 1.0);
    }
    let period = e.return_period_years.unwrap_or(50.0);
    if e.return_period_years.is_some() && !lifetime {
        checks.error(
            format!("{p}/return_period_years"),
            "return periods are long-term: they belong to process `lifetime`",
        );
    }
    checks.positive_at_most(&format!("{p}/return_period_years"), period, 1e4);
    ExtremesSettings {
        duration_s: duration,
        quantiles,
        return_period_years: period,
    }
}
