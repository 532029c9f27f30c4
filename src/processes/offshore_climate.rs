//! The `climate` of process `offshore`: wind-and-wave load cases (V, H_s, T_p, aligned) over a
//! design life — a table of sea states conditional on the wind speed weighted by the wind
//! distribution's bins, or a list with each case's share of all time — each solved by the
//! analytic route (linearised drag), with spectral fatigue (Dirlik) of the bending stress at
//! the mudline and at the tower base (mode-displacement method), weighted into the lifetime's
//! damage and damage-equivalent range.

use std::f64::consts::PI;

use serde::Deserialize;
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::process::ProcessError;
use super::validate::Checks;
use crate::fatigue::sn::{
    thickness_factor, SnCurve, REFERENCE_THICKNESS_M, THICKNESS_EXPONENT_D_E,
};
use crate::fatigue::spectral::{damage_rate, range_moment_rate, Method, Moments};
use crate::model::wind_climate::WindDistribution;
use crate::waves::climate::{weight_list, weight_table, SeaStateRow, WeightedCases};

/// Most cases of one climate.
pub const MAX_CLIMATE_CASES: usize = 200;
const SECONDS_PER_YEAR: f64 = 3600.0 * 8766.0;

/// One sea state of a wind speed.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SeaStateRowInput {
    pub v_ref_m_per_s: f64,
    pub significant_wave_height_m: f64,
    pub peak_period_s: f64,
    /// Table form: the probability of this sea state given the wind speed (a speed's rows sum
    /// to 1). List form: the share of all time.
    pub probability: f64,
}

/// The long-term hub-height wind (table form).
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ClimateWindInput {
    Rayleigh { mean_m_per_s: f64 },
    Weibull { shape: f64, scale_m_per_s: f64 },
}

/// DNV-RP-C203 curve (in air), thickness-corrected.
#[derive(Debug, Clone, Copy, Default, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum ClimateCurve {
    #[default]
    DnvD,
    DnvE,
}

/// `climate`: the load cases of a lifetime (instead of `load`).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ClimateInput {
    /// Sea states conditional on the wind speed (needs `wind_distribution`).
    pub sea_states: Option<Vec<SeaStateRowInput>>,
    /// Or: cases with their share of all time (sum at most 1).
    pub cases: Option<Vec<SeaStateRowInput>>,
    pub wind_distribution: Option<ClimateWindInput>,
    /// [cut-in, cut-out], default [3, 25] m/s.
    pub operating_range_m_per_s: Option<Vec<f64>>,
    /// Default 20.
    pub design_life_years: Option<f64>,
    /// Default 1.
    pub availability: Option<f64>,
    /// `dnv-d` (default) or `dnv-e`.
    pub sn_curve: Option<ClimateCurve>,
    /// Stress concentration factor (default 1, at most 10).
    pub scf: Option<f64>,
    /// Wöhler exponent of the damage-equivalent range (default 4) at 10⁷ cycles.
    pub wohler_exponent: Option<f64>,
}

/// A resolved climate.
#[derive(Debug, Clone)]
pub struct Climate {
    pub weighted: WeightedCases,
    pub design_life_years: f64,
    pub availability: f64,
    pub curve: SnCurve,
    pub curve_name: &'static str,
    pub scf: f64,
    pub wohler_exponent: f64,
    pub distribution: Option<WindDistribution>,
}

pub fn resolve(c: &ClimateInput, checks: &mut Checks) -> Option<Climate> {
    let p = "/inputs/climate";
    let (rows, table) = match (&c.sea_states, &c.cases) {
        (Some(r), None) => (r, true),
        (None, Some(r)) => (r, false),
        _ => {
            checks.error(
                p,
                "give `sea_states` (with `wind_distribution`) or `cases`, one of them",
            );
            return None;
        }
    };
    let name = if table { "sea_states" } else { "cases" };
    if rows.is_empty() || rows.len() > MAX_CLIMATE_CASES {
        checks.error(
            format!("{p}/{name}"),
            format!("give 1 to {MAX_CLIMATE_CASES} rows, got {}", rows.len()),
        );
        return None;
    }
    for (i, r) in rows.iter().enumerate() {
        let q = format!("{p}/{name}/{i}");
        checks.positive_at_most(&format!("{q}/v_ref_m_per_s"), r.v_ref_m_per_s, 50.0);
        checks.positive_at_most(
            &format!("{q}/significant_wave_height_m"),
            r.significant_wave_height_m,
            30.0,
        );
        checks.positive_at_most(&format!("{q}/peak_period_s"), r.peak_period_s, 30.0);
        if !(0.0..=1.0).contains(&r.probability) {
            checks.error(format!("{q}/probability"), "must be from 0 to 1");
        }
    }
    let range = c.operating_range_m_per_s.clone().unwrap_or(vec![3.0, 25.0]);
    if range.len() != 2 || !(range[0] >= 0.0 && range[0] < range[1] && range[1] <= 50.0) {
        checks.error(
            format!("{p}/operating_range_m_per_s"),
            "give [cut-in, cut-out] with 0 ≤ cut-in < cut-out ≤ 50 m/s",
        );
        return None;
    }
    let distribution = match (table, c.wind_distribution) {
        (true, None) => {
            checks.error(
                format!("{p}/wind_distribution"),
                "the sea_states table needs the wind distribution",
            );
            return None;
        }
        (false, Some(_)) => {
            checks.error(
                format!("{p}/wind_distribution"),
                "`cases` carry their own probabilities: no wind distribution",
            );
            return None;
        }
        (_, Some(ClimateWindInput::Rayleigh { mean_m_per_s })) => {
            checks.positive_at_most(
                &format!("{p}/wind_distribution/rayleigh/mean_m_per_s"),
                mean_m_per_s,
                50.0,
            );
            Some(WindDistribution::Rayleigh { mean_m_per_s })
        }
        (
            _,
            Some(ClimateWindInput::Weibull {
                shape,
                scale_m_per_s,
            }),
        ) => {
            checks.positive_at_most(&format!("{p}/wind_distribution/weibull/shape"), shape, 20.0);
            checks.positive_at_most(
                &format!("{p}/wind_distribution/weibull/scale_m_per_s"),
                scale_m_per_s,
                50.0,
            );
            Some(WindDistribution::Weibull {
                shape,
                scale_m_per_s,
            })
        }
        (false, None) => None,
    };
    let life = c.design_life_years.unwrap_or(20.0);
    checks.positive_at_most(&format!("{p}/design_life_years"), life, 200.0);
    let availability = c.availability.unwrap_or(1.0);
    if !(availability > 0.0 && availability <= 1.0) {
        checks.error(format!("{p}/availability"), "must be in (0, 1]");
    }
    let scf = c.scf.unwrap_or(1.0);
    checks.positive_at_most(&format!("{p}/scf"), scf, 10.0);
    let wohler = c.wohler_exponent.unwrap_or(4.0);
    checks.positive_at_most(&format!("{p}/wohler_exponent"), wohler, 20.0);
    if !checks.is_empty() {
        return None;
    }
    let rows: Vec<SeaStateRow> = rows
        .iter()
        .map(|r| SeaStateRow {
            v_ref_m_per_s: r.v_ref_m_per_s,
            significant_wave_height_m: r.significant_wave_height_m,
            peak_period_s: r.peak_period_s,
            probability: r.probability,
        })
        .collect();
    let weighted = match distribution {
        Some(d) => weight_table(&d, &rows, range[0], range[1]),
        None => weight_list(&rows),
    };
    let weighted = match weighted {
        Ok(w) => w,
        Err(e) => {
            let pointer = match e.row {
                Some(i) => format!("{p}/{name}/{i}"),
                None => format!("{p}/{name}"),
            };
            checks.error(pointer, e.message);
            return None;
        }
    };
    let (curve, curve_name) = match c.sn_curve.unwrap_or_default() {
        ClimateCurve::DnvD => (SnCurve::dnv_d(), "dnv-d"),
        ClimateCurve::DnvE => (SnCurve::dnv_e(), "dnv-e"),
    };
    Some(Climate {
        weighted,
        design_life_years: life,
        availability,
        curve,
        curve_name,
        scf,
        wohler_exponent: wohler,
        distribution,
    })
}

/// A section whose bending stress is assessed: its name, height above the mudline, the stress
/// per unit modal displacement and its wall.
#[derive(Debug, Clone, Copy)]
pub struct StressSection {
    pub name: &'static str,
    pub z_m: f64,
    pub stress_mpa_per_m: f64,
    pub wall_m: f64,
}

/// Fatigue of one case at one section from the spectrum of the modal displacement (per rad/s,
/// on increasing `omega`): damage per second (Dirlik) and ∫n(S)S^m dS per second.
pub fn section_rates(
    climate: &Climate,
    section: &StressSection,
    omega: &[f64],
    modal_psd: &[f64],
) -> (f64, f64, f64) {
    let c2 = section.stress_mpa_per_m.powi(2);
    let psd: Vec<f64> = modal_psd.iter().map(|s| c2 * s).collect();
    let m = Moments::of_psd(omega, &psd);
    let factor = climate.scf
        * if section.wall_m > REFERENCE_THICKNESS_M {
            thickness_factor(section.wall_m, THICKNESS_EXPONENT_D_E)
        } else {
            1.0
        };
    (
        m.l0.sqrt(),
        damage_rate(Method::Dirlik, &m, &climate.curve, factor),
        range_moment_rate(Method::Dirlik, &m, climate.wohler_exponent)
            * factor.powf(climate.wohler_exponent),
    )
}

/// The lifetime from each case's (probability, [damage rate, range-moment rate] per section):
/// damage over the design life and the DEL at 10⁷ cycles per section.
pub fn lifetime(
    climate: &Climate,
    sections: &[StressSection],
    per_case: &[(f64, Vec<(f64, f64)>)],
) -> Value {
    let seconds = SECONDS_PER_YEAR * climate.design_life_years * climate.availability;
    let docs: Vec<Value> = sections
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let damage: f64 = per_case.iter().map(|(p, r)| p * r[k].0).sum::<f64>() * seconds;
            let moment: f64 = per_case.iter().map(|(p, r)| p * r[k].1).sum::<f64>() * seconds;
            let del = (moment / 1e7).powf(1.0 / climate.wohler_exponent);
            json!({
                "section": s.name,
                "z_above_mudline_m": s.z_m,
                "wall_m": s.wall_m,
                "stress_per_modal_displacement_mpa_per_m": s.stress_mpa_per_m,
                "damage": damage,
                "fatigue_life_years": if damage > 0.0 { climate.design_life_years / damage } else { f64::INFINITY },
                "del_mpa": del,
            })
        })
        .collect();
    json!({
        "sections": docs,
        "design_life_years": climate.design_life_years,
        "availability": climate.availability,
        "covered_fraction": climate.weighted.covered_fraction,
        "not_covered_fraction": 1.0 - climate.weighted.covered_fraction,
        "wind_bins": climate.weighted.bins,
        "wind_distribution": climate.distribution,
        "sn_curve": climate.curve_name,
        "scf": climate.scf,
        "wohler_exponent": climate.wohler_exponent,
        "reference_cycles": 1e7,
        "method": "Dirlik on the stress spectrum (analytic route per case: Borgman-linearised waves, Kaimal thrust), thickness-corrected (t/25 mm)^0.2 above 25 mm",
    })
}

/// An ω grid for a case: 0, then log-spaced from 1e-5 rad/s (the Kaimal spectrum holds several
/// per cent of its variance below 0.005 rad/s) over the sea's band, refined linearly over the
/// resonance ±20 half-widths.
pub fn case_grid(band: (f64, f64), omega1: f64, zeta: f64) -> Vec<f64> {
    let lo = band.0.min(1e-5);
    let hi = band.1.max(5.0 * omega1);
    let mut w: Vec<f64> = (0..3000)
        .map(|i| lo * (hi / lo).powf(i as f64 / 2999.0))
        .collect();
    let (a, b) = (omega1 * (1.0 - 20.0 * zeta), omega1 * (1.0 + 20.0 * zeta));
    w.extend((0..=800).map(|i| a + (b - a) * i as f64 / 800.0));
    w.push(0.0);
    w.sort_by(f64::total_cmp);
    w.dedup();
    let _ = PI;
    w
}

/// Checks a climate case at `pointer` is not steeper than breaking.
pub fn breaking(steepness: f64, pointer: String, limit: f64) -> Result<(), ProcessError> {
    if steepness > limit {
        return Err(ProcessError::field(
            pointer,
            format!("H_s/λ_p = {steepness:.3} is steeper than breaking (1/7 = {limit:.3})"),
        ));
    }
    Ok(())
}
