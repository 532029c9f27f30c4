//! Process `ar1-fit`: AR(1) description of turbulence or of a series (MODEL.md §6): the
//! least-squares spectral fit to Kaimal, or Yule–Walker on a series, and the thrust AR(1)
//! parameters of a load case.

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::Checks;
use super::input::{
    resolve_load, resolve_time_step, DiscretisationInput, Load, LoadInput, LoadRoute, SeriesInput,
    MAX_SERIES_LEN, MAX_TIME_STEP_S,
};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::model::ar1::SpectralFitConfig;
use crate::observe::Observer;
use crate::study::ar1_fit::{Ar1FitOutcome, Ar1FitProblem, Ar1Target};
use crate::study::load::Forcing;

/// Inputs of `ar1-fit`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"load": {"wind": {"v_ref_m_per_s": 16, "turbulence_class": "B"}}}))]
pub struct Ar1FitInputs {
    /// `wind` (fit to its Kaimal spectrum) or `series` (Yule–Walker).
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: Ar1FitDiscretisation,
    #[serde(default)]
    pub options: Ar1FitOptions,
    /// `rotor`: fit the NREL 5-MW rotor's thrust on a still tower (linearised with its
    /// controller at the wind's mean speed, disk-averaged and rotationally sampled turbulence);
    /// `thesis` (the default: the route has no structure to carry a rotor): fit the hub-point
    /// Kaimal wind, the thrust by the thesis' gain.
    pub aerodynamics: Option<super::input::aerodynamics::AerodynamicsInput>,
}

/// `discretisation` of `ar1-fit`: the sampling step (no structure is analysed).
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1FitDiscretisation {
    /// Sampling step of the AR(1), s (default 0.05; a series' own `time_step_s` first).
    #[schema(exclusive_minimum = 0.0, maximum = 10.0)]
    pub time_step_s: Option<f64>,
}

/// Options of `ar1-fit`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1FitOptions {
    /// Points of the least-squares grid (default 100 001, at most 1 000 001).
    #[schema(minimum = 101, maximum = 1000001)]
    pub fit_points: Option<u64>,
    /// Upper end of the fitted band as a fraction of Nyquist (default 0.2, the thesis' 1/5).
    #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
    pub band_fraction: Option<f64>,
    /// Points of the spectra returned for plotting (default 256, at most 10 001).
    #[schema(minimum = 2, maximum = 10001)]
    pub spectrum_points: Option<u64>,
}

process! {
    /// AR(1) fit of turbulence or of a series
    ///
    /// Least-squares fit of an AR(1) spectrum to the Kaimal spectrum of a load case on [0,
    /// Nyquist/5] with the variance held (Brent's method), or Yule-Walker on a series; the thrust
    /// fluctuation's AR(1) parameters and both spectra for comparison.
    Ar1FitProcess = "ar1-fit", Ar1FitInputs => Ar1FitResults(Ar1FitOutcome), prepare
}

/// What it fits.
const FIT_LOADS: LoadRoute = LoadRoute::new(
    &["wind", "series"],
    "ar1-fit takes `wind` (fit to its Kaimal spectrum) or `series` (Yule-Walker)",
    Forcing::Kaimal,
);

/// Checks a series: 3 to 10⁶ finite samples, a positive step within the limit; whether it
/// passed.
fn check_series(s: &SeriesInput, checks: &mut Checks) -> bool {
    let p = "/inputs/load/series";
    let before = checks.len();
    if s.values.len() < 3 {
        checks.error(format!("{p}/values"), "needs at least 3 samples");
    } else if s.values.len() > MAX_SERIES_LEN {
        checks.error(
            format!("{p}/values"),
            format!(
                "{} samples exceed the limit of {MAX_SERIES_LEN}",
                s.values.len()
            ),
        );
    }
    if let Some(i) = s.values.iter().position(|v| !v.is_finite()) {
        checks.error(format!("{p}/values/{i}"), "must be a finite number");
    }
    if let Some(dt) = s.time_step_s {
        checks.positive_at_most(&format!("{p}/time_step_s"), dt, MAX_TIME_STEP_S);
    }
    checks.len() == before
}

fn prepare(raw: &Ar1FitInputs, _: &Value, _: &Limits) -> Preparation {
    let mut checks = Checks::new();
    let structural = DiscretisationInput {
        time_step_s: raw.discretisation.time_step_s,
        ..DiscretisationInput::default()
    };
    let mut time_step_s = resolve_time_step(&structural, &mut checks);
    let rotor = raw.aerodynamics == Some(super::input::aerodynamics::AerodynamicsInput::Rotor)
        && super::input::aerodynamics::check_rotor_load(&raw.load, &mut checks);
    let target = match &raw.load {
        LoadInput::Series(s) => {
            if let Some(dt) = s.time_step_s {
                time_step_s = dt;
            }
            check_series(s, &mut checks).then(|| Ar1Target::Series(s.values.clone()))
        }
        other => match resolve_load(other, None, &FIT_LOADS, &mut checks) {
            Some(Load::Wind(w)) if rotor => Some(Ar1Target::Rotor {
                wind: w,
                turbine: Box::new(super::analytic::nrel5mw_on_tower()),
            }),
            Some(Load::Wind(w)) => Some(Ar1Target::Wind(w)),
            _ => None,
        },
    };
    let fit_points = raw.options.fit_points.unwrap_or(100_001);
    checks.count("/inputs/options/fit_points", fit_points, 101, 1_000_001);
    let band = raw.options.band_fraction.unwrap_or(0.2);
    checks.positive_at_most("/inputs/options/band_fraction", band, 1.0);
    let spectrum_points = raw.options.spectrum_points.unwrap_or(256);
    checks.count(
        "/inputs/options/spectrum_points",
        spectrum_points,
        2,
        10_001,
    );
    checks.finish()?;
    Ok(Box::new(Ar1FitProblem {
        target: target.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
        time_step_s,
        fit: SpectralFitConfig {
            grid_points: fit_points as usize,
            band_fraction: band,
        },
        spectrum_points: spectrum_points as usize,
    }))
}

impl Prepared for Ar1FitProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("ar1-fit", self.solve(observer), onshore_pointer)
    }
}
