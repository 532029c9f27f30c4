//! Process `offshore`: a tower on a monopile under aligned wind and irregular waves, one load
//! case by the analytic, Monte Carlo or PDE route, or a design life's wind-and-wave cases —
//! inputs, their validation by pointer, and the document of [`crate::study::offshore`].

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::analytic::nrel5mw_on_tower;
use super::declare::process;
use super::input::aerodynamics::{resolve_offshore_aerodynamics, AerodynamicsInput, OffshoreWind};
use super::input::Checks;
use super::input::{resolve_climate, Climate, ClimateInput};
use super::input::{resolve_monopile, MonopileInput};
use super::input::{resolve_wind, resolve_wind_at, WindInput};
use super::process::{
    onshore_pointer, respond, Limits, Locus, Preparation, Prepared, ProcessError,
};
use crate::model::structure::BeamStructure;
use crate::observe::Observer;
use crate::pde::four_d::Cells;
use crate::study::error::{Part, Size};
use crate::study::load::SeaLoad;
use crate::study::offshore::climate::{climate_sea, ClimateProblem};
use crate::study::offshore::outcome::OffshoreOutcome;
pub use crate::study::offshore::problem::OffshoreRoute;
use crate::study::offshore::problem::{
    DensitySettings, OffshoreProblem, RecordSettings, Route, Support,
};
use crate::study::offshore::turbine::with_rna;
use crate::waves::morison::Morison;
use crate::waves::spectrum::{SeaState, SpectrumKind, BREAKING_STEEPNESS};

/// Inputs of `offshore`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"structure": {"monopile": {"preset": "oc3"}}, "load": {"waves": {"significant_wave_height_m": 6, "peak_period_s": 10}, "wind": {"v_ref_m_per_s": 12}}}))]
pub struct OffshoreInputs {
    /// `rotor`: the NREL 5-MW turbine on the monopile — its RNA a rigid body with P-Δ on the
    /// beam, the rotor linearised with its baseline controller at the case's mean wind
    /// (aerodynamic damping, disk-averaged and rotationally sampled turbulence), damping the
    /// waves' response too; `monte-carlo` runs it nonlinear in the loop, `pde` (by name: its 4-D
    /// density's thrust state an AR(1) fitted to the rotor's spectrum). The default under wind
    /// on `analytic`, `monte-carlo` and a climate's cases, wherever the monopile carries the
    /// NREL 5-MW (`top_mass_kg` left out).
    /// `thesis`: the thesis' model (point-mass RNA, table-7 thrust, hub-point Kaimal, no
    /// aerodynamic damping), which waves alone keep.
    pub aerodynamics: Option<AerodynamicsInput>,
    /// The support structure (default the OC3 monopile).
    #[serde(default)]
    pub structure: OffshoreStructureInput,
    /// One load case (this or `climate`).
    pub load: Option<OffshoreLoadInput>,
    /// The load cases of a lifetime (route `analytic`): fatigue at the mudline and tower base.
    pub climate: Option<ClimateInput>,
    #[serde(default)]
    pub options: OffshoreOptions,
    /// Monte Carlo records (route `monte-carlo` only).
    #[serde(default)]
    pub discretisation: OffshoreDiscretisation,
}

/// Records of the `monte-carlo` route.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OffshoreDiscretisation {
    /// Kept length of each realisation, s (default 3 600, at most 21 600).
    #[schema(exclusive_minimum = 0.0, maximum = 21600.0)]
    pub duration_s: Option<f64>,
    /// Discarded start of each realisation, s (default 300).
    #[schema(minimum = 0.0, maximum = 21600.0)]
    pub transient_s: Option<f64>,
    /// Time step, s (default: the smaller of 0.1 s, T_p/40 and a tenth of the mode's period).
    #[schema(minimum = 0.01, maximum = 1.0)]
    pub time_step_s: Option<f64>,
    /// Realisations (default 4, at most 64), run in parallel.
    #[schema(minimum = 1, maximum = 64)]
    pub realisations: Option<u64>,
    pub seed: Option<u64>,
    /// Cells of the `pde` route.
    pub cells: Option<PdeCellsInput>,
}

/// Cells of the `pde` route (defaults 41, 41, 21, 21, 15, 15).
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeCellsInput {
    /// Modal displacement, 7 to 201.
    #[schema(minimum = 7, maximum = 201)]
    pub x: Option<u64>,
    /// Modal velocity, 7 to 201.
    #[schema(minimum = 7, maximum = 201)]
    pub v: Option<u64>,
    /// The thrust's state, 7 to 101.
    #[schema(minimum = 7, maximum = 101)]
    pub wind: Option<u64>,
    /// The wave force's state, 7 to 101.
    #[schema(minimum = 7, maximum = 101)]
    pub waves: Option<u64>,
    /// The thrust's innovation, 7 to 101.
    #[schema(minimum = 7, maximum = 101)]
    pub wind_noise: Option<u64>,
    /// The wave force's innovation, 7 to 101.
    #[schema(minimum = 7, maximum = 101)]
    pub waves_noise: Option<u64>,
}

/// `structure` of `offshore`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OffshoreStructureInput {
    #[serde(default)]
    pub monopile: MonopileInput,
    /// 1-based beam mode (default 1, the first fore-aft).
    #[schema(minimum = 1, maximum = 6)]
    pub mode: Option<u64>,
}

/// `load`: waves, optionally with aligned wind.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OffshoreLoadInput {
    pub waves: WavesInput,
    /// Wind at the hub (the thrust model and Kaimal turbulence of the wind routes).
    pub wind: Option<WindInput>,
}

/// A short-term sea state.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WavesInput {
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub significant_wave_height_m: f64,
    #[schema(exclusive_minimum = 0.0, maximum = 30.0)]
    pub peak_period_s: f64,
    /// `jonswap` (default) or `pierson-moskowitz`.
    pub spectrum: Option<SpectrumKind>,
    /// JONSWAP γ, 1 to 10 (default 3.3).
    #[schema(minimum = 1.0, maximum = 10.0)]
    pub peak_enhancement: Option<f64>,
}

/// Options of `offshore`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OffshoreOptions {
    /// `analytic` (default) or `monte-carlo`.
    pub route: Option<OffshoreRoute>,
    /// Monte Carlo drag: `true` (default) Morison's quadratic drag, `false` Borgman's
    /// linearisation (the analytic route's load).
    pub quadratic_drag: Option<bool>,
    /// Monte Carlo: Wheeler-stretched kinematics under the instantaneous surface, each level
    /// loaded over its wet part and the crests over the pile above the still water level up to
    /// the transition piece (default false; only with quadratic drag).
    pub wheeler: Option<bool>,
    /// Morison's inertia coefficient C_M (default 2).
    #[schema(minimum = 0.0, maximum = 10.0)]
    pub inertia_coefficient: Option<f64>,
    /// Morison's drag coefficient C_D (default 1).
    #[schema(minimum = 0.0, maximum = 10.0)]
    pub drag_coefficient: Option<f64>,
    /// Beam elements (default 120, at most 400).
    #[schema(minimum = 4, maximum = 400)]
    pub elements: Option<u64>,
    /// Morison's drag on the relative velocity u − ẋ (default false): linearised, the mode
    /// gains the hydrodynamic damping Σ φ² L √(8/π) σ_u ½ρC_D D on every route (the sampled
    /// routes keep their excitation by the flow).
    pub relative_velocity: Option<bool>,
    /// `pde` route: stop when the L1 norm of P p − p is below this (default 1e-7, 1e-12 to
    /// 1e-3).
    #[schema(minimum = 1e-12, maximum = 1e-3)]
    pub tolerance: Option<f64>,
}

/// Limits of the `monte-carlo` route.
pub const MAX_DURATION_S: f64 = 21_600.0;
pub const MAX_REALISATIONS: u64 = 64;
pub use crate::study::offshore::problem::MAX_TOTAL_STEPS as MAX_OFFSHORE_STEPS;
/// Limits of the `pde` route.
pub const MAX_PDE_STATE_AXIS: u64 = 201;
pub const MAX_PDE_FORCE_AXIS: u64 = 101;
/// Most beam elements of a monopile.
pub use super::modal::{DEFAULT_BEAM_ELEMENTS, MAX_BEAM_ELEMENTS};

/// Where the offshore problems' parts sit in `offshore`'s inputs.
pub fn offshore_pointer(locus: Locus) -> String {
    match locus {
        Locus::Grid | Locus::Axis(_) | Locus::Size(Size::Cells) => {
            "/inputs/discretisation/cells".into()
        }
        Locus::Size(Size::Steps) => "/inputs/discretisation/realisations".into(),
        Locus::Part(Part::Mode) => "/inputs/structure/mode".into(),
        Locus::Part(_) => "/inputs/structure".into(),
        other => onshore_pointer(other),
    }
}

/// The support's inputs, wherever they sit (`offshore`'s or a monopile `lifetime`'s).
pub struct SupportInputs<'a> {
    pub monopile: &'a MonopileInput,
    pub mode: Option<u64>,
    pub elements: Option<u64>,
    pub inertia_coefficient: Option<f64>,
    pub drag_coefficient: Option<f64>,
    pub relative_velocity: Option<bool>,
}

/// Resolves the monopile, its mode and mesh and Morison's coefficients by pointer.
pub fn resolve_support(s: &SupportInputs, checks: &mut Checks) -> Option<Support> {
    let structure = resolve_monopile(s.monopile, checks);
    let mode = s.mode.unwrap_or(1);
    checks.count("/inputs/structure/mode", mode, 1, 6);
    let elements = s.elements.unwrap_or(DEFAULT_BEAM_ELEMENTS);
    checks.count("/inputs/options/elements", elements, 4, MAX_BEAM_ELEMENTS);
    let cm = s.inertia_coefficient.unwrap_or(2.0);
    let cd = s.drag_coefficient.unwrap_or(1.0);
    for (name, c) in [("inertia_coefficient", cm), ("drag_coefficient", cd)] {
        let p = format!("/inputs/options/{name}");
        checks.non_negative(&p, c);
        if c > 10.0 {
            checks.error(p, "must be at most 10");
        }
    }
    let structure: BeamStructure = structure?;
    let monopile = structure.monopile.clone()?;
    Some(Support {
        structure,
        mode: mode as usize,
        elements: elements as usize,
        morison: Morison {
            density_kg_per_m3: monopile.water_density_kg_per_m3,
            diameter_m: monopile.pile_diameter_m,
            inertia_coefficient: cm,
            drag_coefficient: cd,
        },
        relative_velocity: s.relative_velocity.unwrap_or(false),
    })
}

/// The `monte-carlo` route's records.
fn record_settings(raw: &OffshoreInputs, checks: &mut Checks) -> RecordSettings {
    let d = &raw.discretisation;
    let q = "/inputs/discretisation";
    let duration = d.duration_s.unwrap_or(3600.0);
    let transient = d.transient_s.unwrap_or(300.0);
    checks.positive_at_most(&format!("{q}/duration_s"), duration, MAX_DURATION_S);
    if !(0.0..=MAX_DURATION_S).contains(&transient) {
        checks.error(
            format!("{q}/transient_s"),
            format!("must be from 0 to {MAX_DURATION_S}"),
        );
    }
    let realisations = d.realisations.unwrap_or(4);
    checks.count(
        &format!("{q}/realisations"),
        realisations,
        1,
        MAX_REALISATIONS,
    );
    let quadratic = raw.options.quadratic_drag.unwrap_or(true);
    let wheeler = raw.options.wheeler.unwrap_or(false);
    if wheeler && !quadratic {
        checks.error(
            "/inputs/options/wheeler",
            "Wheeler stretching applies to the quadratic drag only",
        );
    }
    RecordSettings {
        duration_s: duration,
        transient_s: transient,
        time_step_s: d.time_step_s,
        realisations: realisations as usize,
        seed: d.seed.unwrap_or(1),
        quadratic_drag: quadratic,
        wheeler,
    }
}

/// The `pde` route's cells and stopping rule.
fn density_settings(raw: &OffshoreInputs, checks: &mut Checks) -> DensitySettings {
    let q = "/inputs/discretisation/cells";
    let given = raw.discretisation.cells.clone().unwrap_or_default();
    let dflt = Cells::default();
    let mut cell = |name: &str, value: Option<u64>, default: usize, max: u64| {
        let n = value.unwrap_or(default as u64);
        checks.count(&format!("{q}/{name}"), n, 7, max);
        n as usize
    };
    let (state, force) = (MAX_PDE_STATE_AXIS, MAX_PDE_FORCE_AXIS);
    let cells = Cells {
        x: cell("x", given.x, dflt.x, state),
        v: cell("v", given.v, dflt.v, state),
        wind: cell("wind", given.wind, dflt.wind, force),
        waves: cell("waves", given.waves, dflt.waves, force),
        wind_noise: cell("wind_noise", given.wind_noise, dflt.wind_noise, force),
        waves_noise: cell("waves_noise", given.waves_noise, dflt.waves_noise, force),
    };
    let tolerance = raw.options.tolerance.unwrap_or(1e-7);
    if !(1e-12..=1e-3).contains(&tolerance) {
        checks.error("/inputs/options/tolerance", "must be from 1e-12 to 1e-3");
    }
    let (cm, cd) = (
        raw.options.inertia_coefficient.unwrap_or(2.0),
        raw.options.drag_coefficient.unwrap_or(1.0),
    );
    if cm == 0.0 && cd == 0.0 {
        checks.error(
            "/inputs/options/inertia_coefficient",
            "the pde route's wave-force state needs a wave force: C_M or C_D above 0",
        );
    }
    DensitySettings {
        cells,
        time_step_s: raw.discretisation.time_step_s,
        tolerance,
        quadratic_drag: raw.options.quadratic_drag.unwrap_or(true),
    }
}

/// Members that belong to another route.
fn refuse_other_routes(raw: &OffshoreInputs, route: OffshoreRoute, checks: &mut Checks) {
    let (d, o) = (&raw.discretisation, &raw.options);
    let q = "/inputs/discretisation";
    if route == OffshoreRoute::Analytic {
        checks.refuse("/inputs/options", &[
            ("quadratic_drag", o.quadratic_drag.is_some()),
            ("wheeler", o.wheeler.is_some()),
        ], "applies to the monte-carlo and pde routes only (the analytic route linearises the drag)");
    } else if route == OffshoreRoute::Pde && o.wheeler.is_some() {
        checks.error(
            "/inputs/options/wheeler",
            "applies to the monte-carlo route only (the pde route's wave force is at the still water level's kinematics)",
        );
    }
    if route != OffshoreRoute::MonteCarlo {
        let mut names = vec![
            ("duration_s", d.duration_s.is_some()),
            ("transient_s", d.transient_s.is_some()),
            ("realisations", d.realisations.is_some()),
            ("seed", d.seed.is_some()),
        ];
        if route == OffshoreRoute::Analytic {
            names.push(("time_step_s", d.time_step_s.is_some()));
        }
        checks.refuse(q, &names, "applies to the monte-carlo route only");
    }
    if route != OffshoreRoute::Analytic {
        if let Some(dt) = d.time_step_s {
            if !(0.01..=1.0).contains(&dt) {
                checks.error(format!("{q}/time_step_s"), "must be from 0.01 to 1 s");
            }
        }
    }
    if route != OffshoreRoute::Pde {
        if d.cells.is_some() {
            checks.error(format!("{q}/cells"), "applies to the pde route only");
        }
        if o.tolerance.is_some() {
            checks.error("/inputs/options/tolerance", "applies to the pde route only");
        }
    }
}

/// The route of one load case, its members checked.
fn resolve_route(raw: &OffshoreInputs, checks: &mut Checks) -> Route {
    let route = raw.options.route.unwrap_or_default();
    refuse_other_routes(raw, route, checks);
    match route {
        OffshoreRoute::Analytic => Route::Analytic,
        OffshoreRoute::MonteCarlo => Route::MonteCarlo(record_settings(raw, checks)),
        OffshoreRoute::Pde => Route::Pde(density_settings(raw, checks)),
    }
}

/// The sea state of `load.waves`.
fn resolve_sea(w: &WavesInput, checks: &mut Checks) -> SeaState {
    let p = "/inputs/load/waves";
    checks.positive_at_most(
        &format!("{p}/significant_wave_height_m"),
        w.significant_wave_height_m,
        30.0,
    );
    checks.positive_at_most(&format!("{p}/peak_period_s"), w.peak_period_s, 30.0);
    let gamma = w.peak_enhancement.unwrap_or(3.3);
    let kind = w.spectrum.unwrap_or(SpectrumKind::Jonswap);
    if w.peak_enhancement.is_some() {
        if kind == SpectrumKind::PiersonMoskowitz {
            checks.error(
                format!("{p}/peak_enhancement"),
                "a Pierson-Moskowitz spectrum has no peak enhancement",
            );
        } else if !(1.0..=10.0).contains(&gamma) {
            checks.error(
                format!("{p}/peak_enhancement"),
                format!("must be from 1 to 10, got {gamma}"),
            );
        }
    }
    match kind {
        SpectrumKind::PiersonMoskowitz => {
            SeaState::pierson_moskowitz(w.significant_wave_height_m, w.peak_period_s)
        }
        SpectrumKind::Jonswap => {
            SeaState::jonswap(w.significant_wave_height_m, w.peak_period_s, gamma)
        }
    }
}

/// Refuses a sea state steeper than breaking at `pointer` (its H_s).
fn check_breaking(sea: &SeaState, depth_m: f64, pointer: String) -> Result<(), ProcessError> {
    let steepness = sea.steepness(depth_m);
    if steepness > BREAKING_STEEPNESS {
        return Err(ProcessError::field(
            pointer,
            format!(
                "H_s/λ_p = {steepness:.3} at {depth_m} m of water is steeper than breaking (1/7 = {BREAKING_STEEPNESS:.3}); λ_p = {:.1} m for T_p = {} s",
                sea.peak_wavelength_m(depth_m),
                sea.peak_period_s
            ),
        ));
    }
    Ok(())
}

/// A climate's problem on `support` (`monopile` its input): every case checked against
/// breaking and given its speed's wind (IEC class B) at the monopile's hub, the turbine's or
/// the thesis' thrust model as `aerodynamics` resolves ([`resolve_offshore_aerodynamics`]).
pub fn climate_problem(
    support: Support,
    climate: Climate,
    aerodynamics: Option<AerodynamicsInput>,
    monopile_input: &MonopileInput,
) -> Result<ClimateProblem, ProcessError> {
    let monopile = support
        .monopile()
        .map_err(|e| ProcessError::from_study(e, offshore_pointer))?;
    let (depth, hub) = (monopile.water_depth_m, monopile.hub_height_m());
    let mut checks = Checks::new();
    let highest = climate
        .weighted
        .cases
        .iter()
        .map(|c| c.v_ref_m_per_s)
        .fold(0.0, f64::max);
    let choice = resolve_offshore_aerodynamics(
        aerodynamics,
        monopile_input,
        OffshoreWind::Climate {
            highest_m_per_s: highest,
        },
        true,
        &mut checks,
    );
    let mut winds = Vec::with_capacity(climate.weighted.cases.len());
    for (i, case) in climate.weighted.cases.iter().enumerate() {
        let q = format!("{}/{i}", climate.rows);
        check_breaking(
            &climate_sea(case),
            depth,
            format!("{q}/significant_wave_height_m"),
        )?;
        let input = WindInput::at(case.v_ref_m_per_s);
        winds.push(resolve_wind_at(&input, hub, &q, &mut checks));
    }
    checks.finish()?;
    let turbine = choice.rotor.then(nrel5mw_on_tower);
    let support = match &turbine {
        Some(t) => {
            with_rna(&support, t).map_err(|e| ProcessError::from_study(e, offshore_pointer))?
        }
        None => support,
    };
    Ok(ClimateProblem {
        turbine,
        aerodynamics_note: choice.default_declined,
        support,
        weighted: climate.weighted,
        winds,
        fatigue: climate.fatigue,
        sn_curve: climate.sn_curve,
        design_life_years: climate.design_life_years,
        availability: climate.availability,
        distribution: climate.distribution,
    })
}

/// A prepared `offshore`: one load case or a climate.
pub enum OffshoreRun {
    Case(OffshoreProblem),
    Climate(ClimateProblem),
}

/// Validates `offshore`'s inputs into its problem and sizes it.
fn resolve(raw: &OffshoreInputs, limits: &Limits) -> Result<OffshoreRun, ProcessError> {
    let mut checks = Checks::new();
    let o = &raw.options;
    let support = resolve_support(
        &SupportInputs {
            monopile: &raw.structure.monopile,
            mode: raw.structure.mode,
            elements: o.elements,
            inertia_coefficient: o.inertia_coefficient,
            drag_coefficient: o.drag_coefficient,
            relative_velocity: o.relative_velocity,
        },
        &mut checks,
    );
    match (&raw.load, &raw.climate) {
        (None, Some(c)) => {
            if o.route.unwrap_or_default() != OffshoreRoute::Analytic {
                checks.error(
                    "/inputs/options/route",
                    "a climate's cases run on the analytic route",
                );
            }
            refuse_other_routes(raw, OffshoreRoute::Analytic, &mut checks);
            let climate = resolve_climate(&c.fields(), &mut checks);
            checks.finish()?;
            let (support, climate) = (
                support.ok_or_else(|| ProcessError::field("/inputs/structure", "no structure"))?,
                climate.ok_or_else(|| ProcessError::field("/inputs/climate", "invalid"))?,
            );
            Ok(OffshoreRun::Climate(climate_problem(
                support,
                climate,
                raw.aerodynamics,
                &raw.structure.monopile,
            )?))
        }
        (Some(load), None) => {
            let route = resolve_route(raw, &mut checks);
            let choice = resolve_offshore_aerodynamics(
                raw.aerodynamics,
                &raw.structure.monopile,
                OffshoreWind::Case(load.wind.as_ref()),
                !matches!(route, Route::Pde(_)),
                &mut checks,
            );
            let sea = resolve_sea(&load.waves, &mut checks);
            let hub = support
                .as_ref()
                .and_then(|s| s.structure.monopile.as_ref())
                .map_or(90.0, |m| m.hub_height_m());
            let wind = load
                .wind
                .as_ref()
                .map(|w| resolve_wind(w, hub, &mut checks));
            checks.finish()?;
            let support =
                support.ok_or_else(|| ProcessError::field("/inputs/structure", "no structure"))?;
            let depth = support
                .structure
                .monopile
                .as_ref()
                .map_or(0.0, |m| m.water_depth_m);
            check_breaking(
                &sea,
                depth,
                "/inputs/load/waves/significant_wave_height_m".into(),
            )?;
            let morison = support.morison;
            let turbine = choice.rotor.then(nrel5mw_on_tower);
            let support = match &turbine {
                Some(t) => with_rna(&support, t)
                    .map_err(|e| ProcessError::from_study(e, offshore_pointer))?,
                None => support,
            };
            let problem = OffshoreProblem {
                support,
                sea: SeaLoad { sea, morison },
                wind,
                route,
                turbine,
                aerodynamics_note: choice.default_declined,
            };
            let problem = problem
                .prepare(limits.memory_budget_bytes)
                .map_err(|e| ProcessError::from_study(e, offshore_pointer))?;
            Ok(OffshoreRun::Case(problem))
        }
        _ => Err(ProcessError::field(
            "/inputs",
            "give `load` (one case) or `climate` (a lifetime's cases), one of them",
        )),
    }
}

impl Prepared for OffshoreRun {
    fn is_quick(&self) -> bool {
        match self {
            Self::Case(p) => p.is_quick(),
            Self::Climate(_) => true,
        }
    }

    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let outcome = match self {
            Self::Case(p) => p.solve(observer),
            Self::Climate(c) => c.solve(observer),
        };
        respond("offshore", outcome, offshore_pointer)
    }
}

process! {
    /// Wind and waves on a monopile
    ///
    /// A tower on a monopile (the OC3 preset, any field overridden) as one beam with the added mass
    /// of its wet pile; one mode under the rotor thrust with Kaimal turbulence and Morison's wave
    /// force (Pierson-Moskowitz or JONSWAP sea state, Airy kinematics over the depth, drag
    /// linearised by Borgman), responses superposed as independent: mean and standard deviation of
    /// the top displacement for waves, wind and both, with the spectra. Route `monte-carlo`: time
    /// series with Morison's quadratic drag (optionally on Wheeler-stretched kinematics); route
    /// `pde`: the 4-D density over (modal displacement, velocity, thrust state, wave-force state)
    /// with the quadratic drag through the wave force's marginal. `climate` instead of `load`: a
    /// lifetime's wind-and-wave cases (a table of sea states conditional on the wind speed, or a
    /// list), each by the analytic route, with Dirlik fatigue at the mudline and the tower base.
    OffshoreProcess = "offshore", OffshoreInputs => OffshoreResults(OffshoreOutcome), prepare
}

fn prepare(raw: &OffshoreInputs, _: &Value, limits: &Limits) -> Preparation {
    Ok(Box::new(resolve(raw, limits)?))
}
