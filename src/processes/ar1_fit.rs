//! Process `ar1-fit`: AR(1) description of turbulence or of a series (MODEL.md §6): the
//! least-squares spectral fit to Kaimal, or Yule–Walker on a series, and the thrust AR(1)
//! parameters of a load case.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

use super::input::json_schema;
use super::input::{parse, Checks};
use super::input::{
    resolve_time_step, resolve_wind, DiscretisationInput, LoadInput, MAX_SERIES_LEN,
    MAX_TIME_STEP_S,
};
use super::process::{
    components_of, document, onshore_pointer, Components, Limits, Prepared, Process, ProcessError,
};
use crate::model::ar1::SpectralFitConfig;
use crate::observe::Observer;
use crate::study::ar1_fit::{Ar1FitOutcome, Ar1FitProblem, Ar1Target};

/// Inputs of `ar1-fit`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1FitInputs {
    /// `wind` (fit to its Kaimal spectrum) or `series` (Yule–Walker).
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: DiscretisationInput,
    #[serde(default)]
    pub options: Ar1FitOptions,
}

/// Options of `ar1-fit`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Ar1FitOptions {
    /// Points of the least-squares grid (default 100 001, at most 1 000 001).
    #[schema(minimum = 101, maximum = 1000001)]
    pub fit_points: Option<u64>,
    /// Upper end of the fitted band as a fraction of Nyquist (default 0.2, the thesis' 1/5).
    pub band_fraction: Option<f64>,
    /// Points of the spectra returned for plotting (default 256, at most 10 001).
    #[schema(minimum = 2, maximum = 10001)]
    pub spectrum_points: Option<u64>,
}

/// Results document of `ar1-fit`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Ar1FitResults {
    pub process: String,
    #[serde(flatten)]
    pub outcome: Ar1FitOutcome,
}

pub struct Ar1FitProcess;

impl Process for Ar1FitProcess {
    fn id(&self) -> &'static str {
        "ar1-fit"
    }
    fn title(&self) -> &'static str {
        "AR(1) fit of turbulence or of a series"
    }
    fn description(&self) -> &'static str {
        "Least-squares fit of an AR(1) spectrum to the Kaimal spectrum of a load case on \
         [0, Nyquist/5] with the variance held (Brent's method), or Yule-Walker on a series; \
         the thrust fluctuation's AR(1) parameters and both spectra for comparison."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<Ar1FitInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<Ar1FitResults>()
    }
    fn components(&self) -> Components {
        components_of::<Ar1FitInputs, Ar1FitResults>()
    }
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: Ar1FitInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let mut time_step_s = resolve_time_step(&raw.discretisation, &mut checks);
        let target = match &raw.load {
            LoadInput::Wind(w) => Some(Ar1Target::Wind(resolve_wind(
                w,
                crate::model::presets::thesis_hub_height_m(),
                &mut checks,
            ))),
            LoadInput::Series(s) => {
                let p = "/inputs/load/series";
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
                    time_step_s = dt;
                }
                Some(Ar1Target::Series(s.values.clone()))
            }
            other => {
                checks.error(
                    format!("/inputs/load/{}", other.kind()),
                    "ar1-fit takes `wind` (fit to its Kaimal spectrum) or `series` (Yule-Walker)",
                );
                None
            }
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
}

impl Prepared for Ar1FitProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let outcome = self
            .solve(observer)
            .map_err(|e| ProcessError::from_study(e, onshore_pointer))?;
        Ok(document(&Ar1FitResults {
            process: "ar1-fit".into(),
            outcome,
        }))
    }
}
