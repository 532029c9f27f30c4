//! Process `offshore`: a tower on a monopile under aligned wind and irregular waves. Analytic
//! route: one beam mode, the rotor thrust with Kaimal turbulence at the top (MODEL.md §4–5) and
//! Morison's wave force along the wet pile with its drag linearised (Borgman), the two
//! responses independent and superposed; `monte-carlo` (waves::simulate) and `pde`
//! (pde::four_d) on the same mode; `climate` (offshore_climate) for a lifetime's cases.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::inputs::{resolve_wind, WindInput, WindLoad};
use super::offshore::{resolve_monopile, BeamStructure, MonopileInput};
use super::offshore_climate::{self, Climate, ClimateInput, StressSection};
use super::process::{Limits, Prepared, Process, ProcessError};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use crate::model::analytic::{response_moments, ForceSpectrum, ModalLoad};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::observe::Observer;
use crate::pde::four_d::{self, Cells, ForceMap, ForceState};
use crate::waves::loads::{monopile_wet_levels, ModalWaveForce};
use crate::waves::markov::WaveMarkov;
use crate::waves::morison::Morison;
use crate::waves::spectrum::{SeaState, SpectrumKind, BREAKING_STEEPNESS};

/// Inputs of `offshore`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OffshoreInputs {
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
    pub duration_s: Option<f64>,
    /// Discarded start of each realisation, s (default 300).
    pub transient_s: Option<f64>,
    /// Time step, s (default: the smaller of 0.1 s, T_p/40 and a tenth of the mode's period).
    pub time_step_s: Option<f64>,
    /// Realisations (default 4, at most 64), run in parallel.
    pub realisations: Option<u64>,
    pub seed: Option<u64>,
    /// Cells of the `pde` route.
    pub cells: Option<PdeCellsInput>,
}

/// The solution route.
#[derive(Debug, Clone, Copy, Default, PartialEq, Deserialize, Serialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum OffshoreRoute {
    /// Linearised drag, spectral integrals (Gaussian).
    #[default]
    Analytic,
    /// Time-domain records: quadratic drag (default), optional Wheeler stretching.
    MonteCarlo,
    /// The 4-D density over (η, η̇, ζ_wind, ζ_waves): quadratic drag (default) through the
    /// wave force's marginal.
    Pde,
}

/// Cells of the `pde` route (defaults 41, 41, 21, 21, 15, 15).
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeCellsInput {
    /// Modal displacement, 7 to 201.
    pub x: Option<u64>,
    /// Modal velocity, 7 to 201.
    pub v: Option<u64>,
    /// The thrust's state, 7 to 101.
    pub wind: Option<u64>,
    /// The wave force's state, 7 to 101.
    pub waves: Option<u64>,
    /// The thrust's innovation, 7 to 101.
    pub wind_noise: Option<u64>,
    /// The wave force's innovation, 7 to 101.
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
    pub significant_wave_height_m: f64,
    pub peak_period_s: f64,
    /// `jonswap` (default) or `pierson-moskowitz`.
    pub spectrum: Option<SpectrumKind>,
    /// JONSWAP γ, 1 to 10 (default 3.3).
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
    pub inertia_coefficient: Option<f64>,
    /// Morison's drag coefficient C_D (default 1).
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
    pub tolerance: Option<f64>,
}

/// Results document of `offshore` (see the process description for the fields).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct OffshoreResults {
    pub process: String,
    #[schema(value_type = Object)]
    pub mode: Value,
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sea_state: Option<Value>,
    /// Top displacement from the waves alone.
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waves: Option<Value>,
    /// Top displacement from the wind alone (absent without wind).
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<Value>,
    /// Wind and waves together (independent, superposed).
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combined: Option<Value>,
    /// ω and the one-sided spectra: elevation, modal wave force, top displacement by waves and
    /// by wind.
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectra: Option<Value>,
    /// The `monte-carlo` route's moments and quantiles of the top displacement.
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<Value>,
    /// The `pde` route's density of the top displacement (wind and waves together), its
    /// moments and quantiles, the force states and how the grid holds them.
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pde: Option<Value>,
    /// 20 minutes of synthesised elevation (random phases, seed 1) at T_p/20, for a look at the
    /// sea state.
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_sample: Option<Value>,
    /// A climate's cases and its lifetime fatigue (instead of the one case's blocks).
    #[schema(value_type = Option<Object>)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub climate: Option<Value>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

/// Limits of the `monte-carlo` route.
pub const MAX_DURATION_S: f64 = 21_600.0;
pub const MAX_REALISATIONS: u64 = 64;
pub const MAX_TOTAL_STEPS: f64 = 4.0e7;

pub struct OffshoreProcess;

/// The `monte-carlo` route's settings, resolved.
#[derive(Debug, Clone, Copy, Serialize)]
struct McSettings {
    duration_s: f64,
    transient_s: f64,
    time_step_s: Option<f64>,
    realisations: usize,
    seed: u64,
    quadratic_drag: bool,
    wheeler: bool,
}

/// The `pde` route's settings, resolved.
#[derive(Debug, Clone, Copy)]
struct PdeSettings {
    cells: Cells,
    time_step_s: Option<f64>,
    tolerance: f64,
    quadratic_drag: bool,
}

/// Limits of the `pde` route.
pub const MAX_PDE_STATE_AXIS: u64 = 201;
pub const MAX_PDE_FORCE_AXIS: u64 = 101;

struct OffshoreRun {
    relative_velocity: bool,
    monte_carlo: Option<McSettings>,
    pde: Option<PdeSettings>,
    climate: Option<(Climate, Vec<WindLoad>)>,
    structure: BeamStructure,
    mode: usize,
    elements: usize,
    sea: SeaState,
    morison: Morison,
    wind: Option<WindLoad>,
}

impl Process for OffshoreProcess {
    fn id(&self) -> &'static str {
        "offshore"
    }
    fn title(&self) -> &'static str {
        "Wind and waves on a monopile"
    }
    fn description(&self) -> &'static str {
        "A tower on a monopile (the OC3 preset, any field overridden) as one beam with the added \
         mass of its wet pile; one mode under the rotor thrust with Kaimal turbulence and \
         Morison's wave force (Pierson-Moskowitz or JONSWAP sea state, Airy kinematics over the \
         depth, drag linearised by Borgman), responses superposed as independent: mean and \
         standard deviation of the top displacement for waves, wind and both, with the spectra. \
         Route `monte-carlo`: time series with Morison's quadratic drag (optionally on \
         Wheeler-stretched kinematics); route `pde`: the 4-D density over (modal displacement, \
         velocity, thrust state, wave-force state) with the quadratic drag through the wave \
         force's marginal. `climate` instead of `load`: a lifetime's wind-and-wave cases (a \
         table of sea states conditional on the wind speed, or a list), each by the analytic \
         route, with Dirlik fatigue at the mudline and the tower base."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<OffshoreInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<OffshoreResults>()
    }
    fn prepare(&self, inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: OffshoreInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let route = raw.options.route.unwrap_or_default();
        let climate = raw
            .climate
            .as_ref()
            .and_then(|c| offshore_climate::resolve(c, &mut checks));
        let load = match (&raw.load, &raw.climate) {
            (Some(l), None) => l.clone(),
            (None, Some(_)) => {
                if route != OffshoreRoute::Analytic {
                    checks.error(
                        "/inputs/options/route",
                        "a climate's cases run on the analytic route",
                    );
                }
                if !checks.is_empty() {
                    return Err(checks.finish().expect_err("errors recorded"));
                }
                // The single-case checks below run on the first case (all are checked after).
                let first = climate.as_ref().expect("resolved").weighted.cases[0];
                OffshoreLoadInput {
                    waves: WavesInput {
                        significant_wave_height_m: first.significant_wave_height_m,
                        peak_period_s: first.peak_period_s,
                        spectrum: None,
                        peak_enhancement: None,
                    },
                    wind: None,
                }
            }
            _ => {
                return Err(ProcessError::field(
                    "/inputs",
                    "give `load` (one case) or `climate` (a lifetime's cases), one of them",
                ))
            }
        };
        let d = &raw.discretisation;
        let q = "/inputs/discretisation";
        let mc = if route == OffshoreRoute::MonteCarlo {
            let duration = d.duration_s.unwrap_or(3600.0);
            let transient = d.transient_s.unwrap_or(300.0);
            checks.positive_at_most(&format!("{q}/duration_s"), duration, MAX_DURATION_S);
            if !(0.0..=MAX_DURATION_S).contains(&transient) {
                checks.error(
                    format!("{q}/transient_s"),
                    format!("must be from 0 to {MAX_DURATION_S}"),
                );
            }
            if let Some(dt) = d.time_step_s {
                if !(0.01..=1.0).contains(&dt) {
                    checks.error(format!("{q}/time_step_s"), "must be from 0.01 to 1 s");
                }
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
            Some(McSettings {
                duration_s: duration,
                transient_s: transient,
                time_step_s: d.time_step_s,
                realisations: realisations as usize,
                seed: d.seed.unwrap_or(1),
                quadratic_drag: quadratic,
                wheeler,
            })
        } else {
            if route == OffshoreRoute::Analytic {
                for (name, given) in [
                    ("quadratic_drag", raw.options.quadratic_drag.is_some()),
                    ("wheeler", raw.options.wheeler.is_some()),
                ] {
                    if given {
                        checks.error(
                            format!("/inputs/options/{name}"),
                            "applies to the monte-carlo and pde routes only (the analytic route linearises the drag)",
                        );
                    }
                }
            } else if raw.options.wheeler.is_some() {
                checks.error(
                    "/inputs/options/wheeler",
                    "applies to the monte-carlo route only (the pde route's wave force is at the still water level's kinematics)",
                );
            }
            let mut names = vec![
                ("duration_s", d.duration_s.is_some()),
                ("transient_s", d.transient_s.is_some()),
                ("time_step_s", d.time_step_s.is_some()),
                ("realisations", d.realisations.is_some()),
                ("seed", d.seed.is_some()),
            ];
            if route == OffshoreRoute::Analytic {
                names.push(("time_step_s", d.time_step_s.is_some()));
            }
            for (name, given) in names {
                if given {
                    checks.error(
                        format!("{q}/{name}"),
                        "applies to the monte-carlo route only",
                    );
                }
            }
            None
        };
        if route != OffshoreRoute::MonteCarlo {
            if let Some(dt) = d.time_step_s.filter(|_| route == OffshoreRoute::Pde) {
                if !(0.01..=1.0).contains(&dt) {
                    checks.error(format!("{q}/time_step_s"), "must be from 0.01 to 1 s");
                }
            }
        }
        if route != OffshoreRoute::Pde {
            if d.cells.is_some() {
                checks.error(format!("{q}/cells"), "applies to the pde route only");
            }
            if raw.options.tolerance.is_some() {
                checks.error("/inputs/options/tolerance", "applies to the pde route only");
            }
        }
        let pde = (route == OffshoreRoute::Pde).then(|| {
            let given = d.cells.clone().unwrap_or_default();
            let dflt = Cells::default();
            let mut cell = |name: &str, value: Option<u64>, default: usize, max: u64| {
                let n = value.unwrap_or(default as u64);
                checks.count(&format!("{q}/cells/{name}"), n, 7, max);
                n as usize
            };
            let cells = Cells {
                x: cell("x", given.x, dflt.x, MAX_PDE_STATE_AXIS),
                v: cell("v", given.v, dflt.v, MAX_PDE_STATE_AXIS),
                wind: cell("wind", given.wind, dflt.wind, MAX_PDE_FORCE_AXIS),
                waves: cell("waves", given.waves, dflt.waves, MAX_PDE_FORCE_AXIS),
                wind_noise: cell(
                    "wind_noise",
                    given.wind_noise,
                    dflt.wind_noise,
                    MAX_PDE_FORCE_AXIS,
                ),
                waves_noise: cell(
                    "waves_noise",
                    given.waves_noise,
                    dflt.waves_noise,
                    MAX_PDE_FORCE_AXIS,
                ),
            };
            let tolerance = raw.options.tolerance.unwrap_or(1e-7);
            if !(1e-12..=1e-3).contains(&tolerance) {
                checks.error("/inputs/options/tolerance", "must be from 1e-12 to 1e-3");
            }
            PdeSettings {
                cells,
                time_step_s: d.time_step_s,
                tolerance,
                quadratic_drag: raw.options.quadratic_drag.unwrap_or(true),
            }
        });
        let structure = resolve_monopile(&raw.structure.monopile, &mut checks);
        let mode = raw.structure.mode.unwrap_or(1);
        checks.count("/inputs/structure/mode", mode, 1, 6);
        let elements = raw
            .options
            .elements
            .unwrap_or(super::modal::DEFAULT_BEAM_ELEMENTS);
        checks.count(
            "/inputs/options/elements",
            elements,
            4,
            super::modal::MAX_BEAM_ELEMENTS,
        );
        let w = &load.waves;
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
        let cm = raw.options.inertia_coefficient.unwrap_or(2.0);
        let cd = raw.options.drag_coefficient.unwrap_or(1.0);
        checks.non_negative("/inputs/options/inertia_coefficient", cm);
        checks.non_negative("/inputs/options/drag_coefficient", cd);
        if cm > 10.0 {
            checks.error("/inputs/options/inertia_coefficient", "must be at most 10");
        }
        if cd > 10.0 {
            checks.error("/inputs/options/drag_coefficient", "must be at most 10");
        }
        if route == OffshoreRoute::Pde && cm == 0.0 && cd == 0.0 {
            checks.error(
                "/inputs/options/inertia_coefficient",
                "the pde route's wave-force state needs a wave force: C_M or C_D above 0",
            );
        }
        let wind = load.wind.as_ref().map(|wind| {
            let hub = structure
                .as_ref()
                .and_then(|s| s.monopile.as_ref())
                .map_or(90.0, |m| m.tower_top_height_m + 2.4);
            resolve_wind(wind, hub, &mut checks)
        });
        checks.finish()?;
        let structure =
            structure.ok_or_else(|| ProcessError::field("/inputs/structure", "no structure"))?;
        let monopile = structure.monopile.clone().expect("a monopile structure");
        let sea = match kind {
            SpectrumKind::PiersonMoskowitz => {
                SeaState::pierson_moskowitz(w.significant_wave_height_m, w.peak_period_s)
            }
            SpectrumKind::Jonswap => {
                SeaState::jonswap(w.significant_wave_height_m, w.peak_period_s, gamma)
            }
        };
        let steepness = sea.steepness(monopile.water_depth_m);
        if steepness > BREAKING_STEEPNESS {
            return Err(ProcessError::field(
                format!("{p}/significant_wave_height_m"),
                format!(
                    "H_s/λ_p = {steepness:.3} at {} m of water is steeper than breaking (1/7 = {:.3}); \
                     λ_p = {:.1} m for T_p = {} s",
                    monopile.water_depth_m,
                    BREAKING_STEEPNESS,
                    sea.peak_wavelength_m(monopile.water_depth_m),
                    w.peak_period_s
                ),
            ));
        }
        let climate = match climate {
            None => None,
            Some(c) => {
                let name = if raw.climate.as_ref().is_some_and(|c| c.sea_states.is_some()) {
                    "sea_states"
                } else {
                    "cases"
                };
                let hub = monopile.tower_top_height_m + 2.4;
                let mut winds = Vec::new();
                let mut checks = Checks::new();
                for (i, case) in c.weighted.cases.iter().enumerate() {
                    let q = format!("/inputs/climate/{name}/{i}");
                    let sea = climate_sea(case);
                    offshore_climate::breaking(
                        sea.steepness(monopile.water_depth_m),
                        format!("{q}/significant_wave_height_m"),
                        BREAKING_STEEPNESS,
                    )?;
                    let input: WindInput =
                        serde_json::from_value(json!({"v_ref_m_per_s": case.v_ref_m_per_s}))
                            .map_err(|e| ProcessError::field(q.clone(), e.to_string()))?;
                    winds.push(super::inputs::resolve_wind_at(
                        &input,
                        hub,
                        &format!("{q}/v_ref_m_per_s"),
                        &mut checks,
                    ));
                }
                checks.finish()?;
                Some((c, winds))
            }
        };
        let mut mc = mc;
        let mut pde = pde;
        // Sized here, before anything is queued: the default step resolves the waves and the
        // mode (a tenth of its period), so it needs the mode's frequency (milliseconds).
        let frequency_hz = if mc.is_some() || pde.is_some() {
            structure
                .beam
                .modes(elements as usize, mode as usize)?
                .get(mode as usize - 1)
                .map(|m| m.frequency_hz)
                .ok_or_else(|| {
                    ProcessError::field("/inputs/structure/mode", "the beam has fewer modes")
                })?
        } else {
            f64::NAN
        };
        let default_step = 0.1f64.min(w.peak_period_s / 40.0).min(0.1 / frequency_hz);
        if let Some(p) = &mut pde {
            p.time_step_s = Some(p.time_step_s.unwrap_or(default_step));
            let mut cells = p.cells;
            if load.wind.is_none() {
                cells.wind = 1;
                cells.wind_noise = 1;
            }
            let need = four_d::memory_bytes(&cells);
            if need > limits.memory_budget_bytes as u128 {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/discretisation/cells".into(),
                    message: format!(
                        "{} state cells need {need} bytes; the memory budget is {}",
                        cells.state(),
                        limits.memory_budget_bytes
                    ),
                    limit: limits.memory_budget_bytes as f64,
                    requested: need as f64,
                });
            }
        }
        if let Some(m) = &mut mc {
            let dt = m.time_step_s.unwrap_or(default_step);
            m.time_step_s = Some(dt);
            let per_realisation = ((m.duration_s + m.transient_s) / dt).ceil();
            let total = per_realisation * m.realisations as f64;
            if total > MAX_TOTAL_STEPS {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/discretisation/realisations".into(),
                    message: format!(
                        "{total:.3e} steps in all (duration, transient and realisations at Δt {dt:.4} s); the limit is {MAX_TOTAL_STEPS:.0e}"
                    ),
                    limit: MAX_TOTAL_STEPS,
                    requested: total,
                });
            }
            let wet = structure
                .beam
                .node_heights_m(elements as usize)
                .iter()
                .filter(|z| **z <= monopile.water_depth_m + 1e-9)
                .count() as f64;
            let side_by_side = rayon::current_num_threads().min(m.realisations).max(1) as f64;
            let need = crate::waves::simulate::bytes_per_step(wet as usize) as f64
                * per_realisation
                * side_by_side;
            if need > limits.memory_budget_bytes as f64 {
                return Err(ProcessError::LimitExceeded {
                    pointer: "/inputs/discretisation/duration_s".into(),
                    message: format!(
                        "{side_by_side} realisations side by side need {need:.3e} bytes; the memory budget is {}",
                        limits.memory_budget_bytes
                    ),
                    limit: limits.memory_budget_bytes as f64,
                    requested: need,
                });
            }
        }
        Ok(Box::new(OffshoreRun {
            relative_velocity: raw.options.relative_velocity.unwrap_or(false),
            monte_carlo: mc,
            pde,
            climate,
            morison: Morison {
                density_kg_per_m3: monopile.water_density_kg_per_m3,
                diameter_m: monopile.pile_diameter_m,
                inertia_coefficient: cm,
                drag_coefficient: cd,
            },
            structure,
            mode: mode as usize,
            elements: elements as usize,
            sea,
            wind,
        }))
    }
}

impl OffshoreRun {
    fn simulate(
        &self,
        m: &McSettings,
        osc: &Oscillator,
        top: f64,
        waves: ModalWaveForce,
        observer: &dyn Observer,
    ) -> Result<Value, ProcessError> {
        use crate::waves::simulate::{summary, Simulation, TopWind};
        let dt = m.time_step_s.expect("resolved in prepare");
        let sim = Simulation {
            oscillator: *osc,
            top_shape: top,
            waves,
            wind: self.wind.as_ref().map(|w| TopWind {
                mean_thrust_n: w.thrust.mean_n(w.v_ref_m_per_s),
                gain_n_per_m_per_s: w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s),
                kaimal: w.kaimal,
            }),
            time_step_s: dt,
            steps: (m.duration_s / dt).round() as usize,
            transient_steps: (m.transient_s / dt).round() as usize,
            realisations: m.realisations,
            seed: m.seed,
            quadratic_drag: m.quadratic_drag,
            wheeler: m.wheeler,
        };
        let records = sim.run(observer).map_err(|_| ProcessError::Cancelled)?;
        let block = |pick: fn(&crate::waves::simulate::Records) -> &Vec<f64>| {
            let (mo, q) = summary(
                records.iter().map(|r| pick(r).as_slice()),
                &[0.00001, 0.001, 0.5, 0.999, 0.99999],
            );
            json!({
                "mean_m": mo.mean,
                "std_m": mo.std,
                "skewness": mo.skewness,
                "excess_kurtosis": mo.kurtosis,
                "quantiles_m": {"0.00001": q[0], "0.001": q[1], "0.5": q[2], "0.999": q[3], "0.99999": q[4]},
                "samples": records.iter().map(|r| pick(r).len()).sum::<usize>(),
            })
        };
        let warnings: Vec<String> = Vec::new();
        Ok(json!({
            "warnings": warnings,
            "waves": block(|r| &r.waves_m),
            "wind": if self.wind.is_some() { Some(block(|r| &r.wind_m)) } else { None },
            "combined": block(|r| &r.combined_m),
            "settings": {
                "time_step_s": dt,
                "duration_s": m.duration_s,
                "transient_s": m.transient_s,
                "realisations": m.realisations,
                "seed": m.seed,
                "drag": if m.quadratic_drag { "quadratic (Morison)" } else { "linearised (Borgman)" },
                "wheeler_stretching": m.wheeler,
                "random_stream": "ChaCha8, stream (seed, 2k) for the waves and (seed, 2k + 1) for the wind of realisation k",
                "integration": "exact ZOH of the modal oscillator",
            },
        }))
    }
}

impl OffshoreRun {
    /// The `pde` route: both force states fitted to the mode's response, the 4-D density, its
    /// top-displacement law.
    fn density(
        &self,
        p: &PdeSettings,
        osc: &Oscillator,
        top: f64,
        force: &ModalWaveForce,
        wind: Option<&(&WindLoad, crate::model::analytic::ResponseMoments)>,
        progress: &dyn Observer,
    ) -> Result<Value, ProcessError> {
        use crate::model::ar1::fit_to_response;
        use crate::pde::stats::{moments, quantile, shape};
        let dt = p.time_step_s.expect("resolved in prepare");
        let waves = WaveMarkov::new(force, osc, dt, p.quadratic_drag)?;
        let wave_state = ForceState {
            phi: waves.fit.phi,
            map: match waves.marginal {
                Some(m) => ForceMap::Morison(m),
                None => ForceMap::Linear {
                    mean_n: 0.0,
                    std_n: waves.linear_std_n,
                },
            },
        };
        let mut wind_fit = None;
        let wind_state = match wind {
            Some((w, m)) => {
                let gain = w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s);
                // Modal force top·T; the analytic σ of the top is top²·√∫|H|²gain²S_v.
                let target = (m.std_m / (top * top * gain)).powi(2) / w.sigma_v_m_per_s.powi(2);
                let fit = fit_to_response(osc, dt, target)?;
                wind_fit = Some(fit);
                Some(ForceState {
                    phi: fit.phi,
                    map: ForceMap::Linear {
                        mean_n: top * w.thrust.mean_n(w.v_ref_m_per_s),
                        std_n: (top * gain * w.sigma_v_m_per_s).abs(),
                    },
                })
            }
            None => None,
        };
        let spec = four_d::Spec {
            oscillator: *osc,
            time_step_s: dt,
            wind: wind_state,
            waves: wave_state,
            cells: p.cells,
            tolerance: p.tolerance,
            max_iterations: 20_000,
        };
        let plan = four_d::plan(spec).map_err(engine_error)?;
        let started = std::time::Instant::now();
        let solution = plan.solve(progress).map_err(engine_error)?;
        let seconds = started.elapsed().as_secs_f64();
        let [px, pv, pw1, pw2] = &solution.marginals;
        // Top displacement = top·η (the mode is normalised to 1 at its largest value).
        let xs: Vec<f64> = plan.x.centres().iter().map(|e| top * e).collect();
        let vs: Vec<f64> = plan.v.centres().iter().map(|e| top * e).collect();
        let (mean, std) = moments(&xs, px);
        let (skewness, kurtosis) = shape(&xs, px);
        let (_, std_v) = moments(&vs, pv);
        let q = |level: f64| {
            let probability = if top >= 0.0 { level } else { 1.0 - level };
            top * quantile(&plan.x, px, probability)
        };
        let h = (top * plan.x.spacing()).abs();
        let density: Vec<f64> = px.iter().map(|v| v.max(0.0) / h).collect();
        let linear_std = top.abs() * plan.linear_cov[(0, 0)].sqrt();
        let (g1, g2) = plan.force_values();
        let mut warnings = plan.warnings.clone();
        for (name, fit) in [("wind", wind_fit), ("waves", Some(waves.fit))] {
            if let Some(f) = fit.filter(|f| !f.exact) {
                warnings.push(format!(
                    "no AR(1) reproduces the {name} response variance: the closest (φ {:.6}) gives {:.4} of it",
                    f.phi,
                    f.achieved_m2_per_n2 / f.target_m2_per_n2
                ));
            }
        }
        if !solution.convergence.converged {
            warnings.push(format!(
                "not converged: residual {:.2e} after {} iterations (tolerance {:e})",
                solution.convergence.residual, solution.convergence.iterations, p.tolerance
            ));
        }
        let marginal_doc = |axis: &crate::pde::grid::Axis, pr: &[f64], values: &[f64]| {
            json!({
                "zeta": axis.centres(),
                "force_n": values,
                "probabilities": pr,
            })
        };
        Ok(json!({
            "warnings": warnings,
            "combined": {
                "mean_m": mean,
                "std_m": std,
                "skewness": skewness,
                "excess_kurtosis": kurtosis,
                "quantiles_m": {"0.00001": q(0.00001), "0.001": q(0.001), "0.5": q(0.5), "0.999": q(0.999), "0.99999": q(0.99999)},
                "velocity_std_m_per_s": std_v,
                "linear_equivalent_std_m": linear_std,
            },
            "pdf": {"top_displacement_m": xs, "density_per_m": density},
            "force_states": {
                "wind": wind_fit.map(|f| json!({
                    "phi": f.phi,
                    "response_variance_ratio": f.achieved_m2_per_n2 / f.target_m2_per_n2,
                    "marginal": marginal_doc(&plan.wind_axis, pw1, &g1),
                })),
                "waves": {
                    "phi": waves.fit.phi,
                    "response_variance_ratio": waves.fit.achieved_m2_per_n2 / waves.fit.target_m2_per_n2,
                    "force_std_n": wave_state.map.std_n(),
                    "force_excess_kurtosis": waves.marginal.map_or(0.0, |m| m.excess_kurtosis()),
                    "marginal": marginal_doc(&plan.waves_axis, pw2, &g2),
                },
            },
            "grid": {
                "cells": p.cells_used(wind.is_some()),
                "state_cells": solution.p.len(),
                "x_m": [top * plan.x.min, top * plan.x.max],
                "v_m_per_s": [top * plan.v.min, top * plan.v.max],
                "force_state_span": [-four_d::FORCE_SPAN_STD, four_d::FORCE_SPAN_STD],
                "force_state_probability_on_grid": plan.state_on_grid,
                "noise_on_grid": {"wind": plan.noise_on_grid[0], "waves": plan.noise_on_grid[1]},
                "frame_fraction": solution.frame_fraction,
                "memory_bytes": four_d::memory_bytes(&p.cells_used(wind.is_some())),
            },
            "convergence": {
                "iterations": solution.convergence.iterations,
                "residual": solution.convergence.residual,
                "converged": solution.convergence.converged,
                "seconds": seconds,
            },
            "settings": {
                "time_step_s": dt,
                "tolerance": p.tolerance,
                "solver": format!("gmres({})", four_d::RESTART),
                "scheme": "moment (exact ZOH push, six-point moment-preserving remap), two AR(1) transfers",
                "drag": if p.quadratic_drag { "quadratic (Morison): the wave force state translated onto the marginal of A + B xi|xi|" } else { "linearised (Borgman)" },
                "force_fit": "each force state's AR(1) phi holds the force variance and the mode's spectral response variance (not the least-squares spectrum fit of eq. 71)",
            },
        }))
    }
}

/// 1 200 s of η(t) by the FFT synthesis at Δt = T_p/20 (stream (1, 0)), rounded to 1e-4 m.
fn elevation_sample(sea: &SeaState) -> Value {
    let dt = sea.peak_period_s / 20.0;
    let n = (1200.0 / dt).ceil() as usize;
    let mut rng = crate::montecarlo::stream(1, 0);
    let waves = crate::waves::synthesis::RandomWaves::new(&mut rng, sea, dt, n);
    let eta: Vec<f64> = waves
        .elevation_m()
        .iter()
        .map(|e| (e * 1e4).round() / 1e4)
        .collect();
    let std = (eta.iter().map(|e| e * e).sum::<f64>() / eta.len() as f64).sqrt();
    json!({
        "time_step_s": dt,
        "elevation_m": eta,
        "sample_std_m": std,
        "seed": 1,
        "method": "random phases on the FFT grid (waves::synthesis), the sea state's band 0.4 to 12 omega_p",
    })
}

/// A climate case's document, probability and (damage, range-moment) rates per section.
type CaseOutcome = (Value, f64, Vec<(f64, f64)>);

/// The sea state of a climate case: JONSWAP with DNV-RP-C205's γ from T_p/√H_s.
fn climate_sea(case: &crate::waves::climate::SeaStateRow) -> SeaState {
    let (hs, tp) = (case.significant_wave_height_m, case.peak_period_s);
    SeaState::jonswap(hs, tp, crate::waves::spectrum::dnv_peak_enhancement(hs, tp))
}

impl OffshoreRun {
    /// Every case of the climate by the analytic route, then the lifetime's fatigue.
    #[allow(clippy::too_many_arguments)]
    fn run_climate(
        &self,
        climate: &Climate,
        winds: &[WindLoad],
        mode: &crate::model::beam::BeamMode,
        osc: &Oscillator,
        top: f64,
        levels: &[crate::waves::loads::WetLevel],
        progress: &dyn Observer,
    ) -> Result<Value, ProcessError> {
        use rayon::prelude::*;
        let monopile = self.structure.monopile.as_ref().expect("a monopile");
        let beam = &self.structure.beam;
        let depth = monopile.water_depth_m;
        let stress = |z: f64, d: f64, t: f64| {
            let (_, second_moment) = crate::model::beam::tube_properties(1.0, d, t);
            crate::model::beam::modal_moment_n_m_per_m(beam, self.elements, mode, z) * 0.5 * d
                / second_moment
                / 1e6
        };
        let sections = [
            StressSection {
                name: "mudline",
                z_m: 0.0,
                stress_mpa_per_m: stress(0.0, monopile.pile_diameter_m, monopile.pile_wall_m),
                wall_m: monopile.pile_wall_m,
            },
            StressSection {
                name: "tower base",
                z_m: depth + monopile.transition_height_m,
                stress_mpa_per_m: stress(
                    depth + monopile.transition_height_m,
                    monopile.tower_base_diameter_m,
                    monopile.tower_base_wall_m,
                ),
                wall_m: monopile.tower_base_wall_m,
            },
        ];
        let omega1 = osc.natural_frequency_rad_per_s();
        let done = std::sync::atomic::AtomicUsize::new(0);
        let n = climate.weighted.cases.len();
        let results: Vec<Result<CaseOutcome, ProcessError>> = climate
            .weighted
            .cases
            .par_iter()
            .zip(winds)
            .map(|(case, w)| {
                if progress.is_cancelled() {
                    return Err(ProcessError::Cancelled);
                }
                let sea = climate_sea(case);
                let force = ModalWaveForce::new(sea, depth, levels.to_vec());
                let case_osc = Oscillator {
                    damping_kg_per_s: osc.damping_kg_per_s
                        + if self.relative_velocity {
                            force.hydrodynamic_damping_kg_per_s()
                        } else {
                            0.0
                        },
                    ..*osc
                };
                let osc = &case_osc;
                let gain = top * w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s);
                let grid =
                    offshore_climate::case_grid(sea.band_rad_per_s(), omega1, osc.damping_ratio());
                let (mut s_wave, mut s_wind) = (Vec::new(), Vec::new());
                for om in &grid {
                    let h2 = osc.transfer_squared(*om);
                    let band = sea.band_rad_per_s();
                    let waves = if *om >= band.0 && *om <= band.1 {
                        force.psd(*om)
                    } else {
                        0.0
                    };
                    s_wave.push(h2 * waves);
                    s_wind.push(h2 * gain * gain * w.kaimal.psd_per_rad_per_s(*om));
                }
                let total: Vec<f64> = s_wave.iter().zip(&s_wind).map(|(a, b)| a + b).collect();
                let var = |s: &[f64]| crate::fatigue::spectral::Moments::of_psd(&grid, s).l0;
                let (wave_var, wind_var) = (var(&s_wave), var(&s_wind));
                let rates: Vec<(f64, f64, f64)> = sections
                    .iter()
                    .map(|sec| offshore_climate::section_rates(climate, sec, &grid, &total))
                    .collect();
                let mean_top = top * top * w.thrust.mean_n(w.v_ref_m_per_s) / osc.stiffness_n_per_m;
                let k = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress.report(
                    0.1 + 0.85 * k as f64 / n as f64,
                    &format!("case {k} of {n}"),
                );
                let doc = json!({
                    "v_ref_m_per_s": case.v_ref_m_per_s,
                    "significant_wave_height_m": case.significant_wave_height_m,
                    "peak_period_s": case.peak_period_s,
                    "peak_enhancement": sea.peak_enhancement,
                    "probability": case.probability,
                    "top_mean_m": mean_top,
                    "top_std_m": (top * top * (wave_var + wind_var)).sqrt(),
                    "top_std_waves_m": (top * top * wave_var).sqrt(),
                    "top_std_wind_m": (top * top * wind_var).sqrt(),
                    "sections": sections.iter().zip(&rates).map(|(s, r)| json!({
                        "section": s.name,
                        "stress_std_mpa": r.0,
                        "damage_per_year": r.1 * 3600.0 * 8766.0,
                    })).collect::<Vec<_>>(),
                });
                Ok((
                    doc,
                    case.probability,
                    rates.iter().map(|r| (r.1, r.2)).collect(),
                ))
            })
            .collect();
        let mut docs = Vec::with_capacity(n);
        let mut per_case = Vec::with_capacity(n);
        for r in results {
            let (doc, p, rates) = r?;
            docs.push(doc);
            per_case.push((p, rates));
        }
        let lifetime = offshore_climate::lifetime(climate, &sections, &per_case);
        progress.report(1.0, "done");
        let results = OffshoreResults {
            process: "offshore".into(),
            mode: json!({
                "mode": self.mode,
                "frequency_hz": mode.frequency_hz,
                "modal_mass_kg": mode.modal_mass_kg,
                "modal_stiffness_n_per_m": osc.stiffness_n_per_m,
                "damping_ratio": osc.damping_ratio(),
                "shape_top": top,
            }),
            sea_state: None,
            waves: None,
            wind: None,
            combined: None,
            spectra: None,
            monte_carlo: None,
            pde: None,
            climate: Some(json!({"cases": docs, "lifetime": lifetime})),
            elevation_sample: None,
            settings: json!({
                "structure": self.structure,
                "elements": self.elements,
                "morison": {
                    "inertia_coefficient": self.morison.inertia_coefficient,
                    "drag_coefficient": self.morison.drag_coefficient,
                    "drag": "linearised (Borgman) per case",
                },
                "sea_states": "JONSWAP, gamma from DNV-RP-C205 (T_p/sqrt(H_s)); wind and waves aligned, independent",
                "wind": "IEC class B turbulence, Kaimal, the thrust model at each case's speed",
                "stress": "mode-displacement method: M(z) = omega^2 sum m_i phi_i (z_i - z) per unit modal displacement, sigma = M (D/2)/I",
            }),
        };
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}

impl PdeSettings {
    fn cells_used(&self, wind: bool) -> Cells {
        let mut c = self.cells;
        if !wind {
            c.wind = 1;
            c.wind_noise = 1;
        }
        c
    }
}

impl Prepared for OffshoreRun {
    fn is_quick(&self) -> bool {
        self.monte_carlo.is_none() && self.pde.is_none()
    }

    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        progress.report(0.0, "modal analysis");
        let beam = &self.structure.beam;
        let monopile = self.structure.monopile.as_ref().expect("a monopile");
        let modes = beam.modes(self.elements, self.mode)?;
        let mode = modes.get(self.mode - 1).ok_or_else(|| {
            ProcessError::field("/inputs/structure/mode", "the beam has fewer modes")
        })?;
        let heights = beam.node_heights_m(self.elements);
        let omega = 2.0 * PI * mode.frequency_hz;
        let zeta = self.structure.damping_ratio;
        let osc = Oscillator::from_damping_ratio(
            mode.modal_mass_kg,
            omega * omega * mode.modal_mass_kg,
            zeta,
        );
        let top = *mode.shape.last().unwrap_or(&0.0);
        let depth = monopile.water_depth_m;
        let levels = monopile_wet_levels(&heights, &mode.shape, depth, self.morison);
        if let Some((climate, winds)) = &self.climate {
            return self.run_climate(climate, winds, mode, &osc, top, &levels, progress);
        }
        progress.report(0.3, "wave load");
        let force = ModalWaveForce::new(self.sea, depth, levels);
        // Relative velocity: Morison's drag on u − φη̇, linearised, adds the hydrodynamic
        // damping Σ φ² L c_lin to the mode (c_lin from the flow's σ_u).
        let hydrodynamic_damping = if self.relative_velocity {
            force.hydrodynamic_damping_kg_per_s()
        } else {
            0.0
        };
        let osc = Oscillator {
            damping_kg_per_s: osc.damping_kg_per_s + hydrodynamic_damping,
            ..osc
        };
        let wave_var = force.response_variance_m2(&osc) * top * top;
        progress.report(0.6, "wind load");
        let wind = match &self.wind {
            Some(w) => {
                let load = ModalLoad {
                    oscillator: osc,
                    participation: top,
                    mean_force_n: w.thrust.mean_n(w.v_ref_m_per_s),
                    spectrum: ForceSpectrum::Kaimal {
                        spectrum: w.kaimal,
                        gain: w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s),
                    },
                };
                Some((w, response_moments(&load, QuadratureConfig::default())?))
            }
            None => None,
        };
        let wind_var = wind.as_ref().map_or(0.0, |(_, m)| m.std_m * m.std_m);
        let wind_mean = wind.as_ref().map_or(0.0, |(_, m)| m.mean_m);
        let total_var = wave_var + wind_var;
        // Spectra on a grid covering the sea state and the mode.
        let (lo, hi) = self.sea.band_rad_per_s();
        let w_max = hi.max(3.0 * omega);
        let n = 400;
        let omegas: Vec<f64> = (0..n)
            .map(|i| lo * (w_max / lo).powf(i as f64 / (n - 1) as f64))
            .collect();
        let s_eta: Vec<f64> = omegas
            .iter()
            .map(|w| self.sea.psd_per_rad_per_s(*w))
            .collect();
        let s_force: Vec<f64> = omegas.iter().map(|w| force.psd(*w)).collect();
        let s_wave_x: Vec<f64> = omegas
            .iter()
            .zip(&s_force)
            .map(|(w, s)| top * top * osc.transfer_squared(*w) * s)
            .collect();
        let s_wind_x: Option<Vec<f64>> = wind.as_ref().map(|(w, _)| {
            let gain = w.thrust.gain_n_per_m_per_s(w.v_ref_m_per_s);
            omegas
                .iter()
                .map(|om| {
                    top.powi(4)
                        * osc.transfer_squared(*om)
                        * gain
                        * gain
                        * w.kaimal.psd_per_rad_per_s(*om)
                })
                .collect()
        });
        let monte_carlo = match &self.monte_carlo {
            None => None,
            Some(m) => {
                progress.report(0.7, "monte carlo");
                let waves = if m.wheeler {
                    force
                        .clone()
                        .with_splash_levels(crate::waves::loads::monopile_splash_levels(
                            &heights,
                            &mode.shape,
                            depth,
                            monopile.transition_height_m,
                            self.morison,
                        ))
                } else {
                    force.clone()
                };
                Some(self.simulate(
                    m,
                    &osc,
                    top,
                    waves,
                    &crate::observe::Stage::new(progress, 0.7, 0.25, ""),
                )?)
            }
        };
        let pde = match &self.pde {
            None => None,
            Some(p) => {
                progress.report(0.65, "4-D density");
                Some(self.density(p, &osc, top, &force, wind.as_ref(), progress)?)
            }
        };
        let wet_top = force.flow_std_m_per_s.last().copied().unwrap_or(f64::NAN);
        let wet_bottom = force.flow_std_m_per_s.first().copied().unwrap_or(f64::NAN);
        let results = OffshoreResults {
            process: "offshore".into(),
            mode: json!({
                "mode": self.mode,
                "frequency_hz": mode.frequency_hz,
                "modal_mass_kg": mode.modal_mass_kg,
                "modal_stiffness_n_per_m": osc.stiffness_n_per_m,
                "damping_ratio": osc.damping_ratio(),
                "structural_damping_ratio": zeta,
                "hydrodynamic_damping_kg_per_s": hydrodynamic_damping,
                "shape_top": top,
            }),
            sea_state: Some(json!({
                "significant_wave_height_m": self.sea.significant_wave_height_m,
                "peak_period_s": self.sea.peak_period_s,
                "spectrum": self.sea.kind,
                "peak_enhancement": self.sea.peak_enhancement,
                "normalisation": self.sea.normalisation(),
                "elevation_std_m": self.sea.elevation_variance_m2().sqrt(),
                "peak_wavelength_m": self.sea.peak_wavelength_m(depth),
                "steepness": self.sea.steepness(depth),
                "flow_std_at_still_water_level_m_per_s": wet_top,
                "flow_std_at_mudline_m_per_s": wet_bottom,
            })),
            waves: Some(json!({
                "modal_force_std_n": force.variance_n2().sqrt(),
                "std_m": wave_var.sqrt(),
            })),
            wind: wind.as_ref().map(|(w, m)| {
                json!({
                    "v_ref_m_per_s": w.v_ref_m_per_s,
                    "sigma_v_m_per_s": w.sigma_v_m_per_s,
                    "mean_thrust_n": w.thrust.mean_n(w.v_ref_m_per_s),
                    "mean_m": m.mean_m,
                    "std_m": m.std_m,
                })
            }),
            combined: Some(json!({
                "mean_m": wind_mean,
                "std_m": total_var.sqrt(),
                "wave_share_of_variance": if total_var > 0.0 { wave_var / total_var } else { 0.0 },
            })),
            spectra: Some(json!({
                "omega_rad_per_s": omegas,
                "elevation_m2_s_per_rad": s_eta,
                "modal_wave_force_n2_s_per_rad": s_force,
                "top_displacement_waves_m2_s_per_rad": s_wave_x,
                "top_displacement_wind_m2_s_per_rad": s_wind_x,
            })),
            elevation_sample: Some(elevation_sample(&self.sea)),
            monte_carlo,
            pde,
            climate: None,
            settings: json!({
                "structure": self.structure,
                "elements": heights.len() - 1,
                "morison": {
                    "inertia_coefficient": self.morison.inertia_coefficient,
                    "drag_coefficient": self.morison.drag_coefficient,
                    "water_density_kg_per_m3": self.morison.density_kg_per_m3,
                    "diameter_m": self.morison.diameter_m,
                    "drag": "linearised (Borgman): sqrt(8/pi) sigma_u u with sigma_u of the undisturbed flow at each level",
                    "relative_velocity": if self.relative_velocity { "the drag on u − φη̇, linearised: hydrodynamic damping Σ φ² L c_lin added to the mode (every route)" } else { "no: the drag on the undisturbed flow" },
                    "kinematics": "linear (Airy) up to the still water level",
                },
                "superposition": "wind and waves aligned and independent: variances add",
                "wind": self.wind.as_ref().map(|w| json!({
                    "hub_height_m": w.hub_height_m,
                    "kaimal": w.kaimal,
                    "thrust": w.thrust,
                })),
            }),
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}

fn engine_error(e: crate::pde::engine::EngineError) -> ProcessError {
    ProcessError::from_study(e.into(), |locus| match locus {
        super::process::Locus::Grid | super::process::Locus::Axis(_) => {
            "/inputs/discretisation/cells".into()
        }
        other => super::process::onshore_pointer(other),
    })
}
