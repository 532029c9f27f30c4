//! Process `ar1-fit`: AR(1) description of turbulence or of a series (MODEL.md §6): the
//! least-squares spectral fit to Kaimal, or Yule–Walker on a series, and the thrust AR(1)
//! parameters of a load case.

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::inputs::{
    resolve_time_step, resolve_wind, DiscretisationInput, LoadInput, WindLoad, MAX_SERIES_LEN,
    MAX_TIME_STEP_S,
};
use super::process::{Limits, Prepared, Process, ProcessError};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use crate::model::ar1::{fit_to_spectrum, yule_walker, Ar1, SpectralFitConfig};
use crate::observe::Observer;
use crate::study::documents::linspace;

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

/// Target and fitted spectra, one-sided per rad/s.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SpectraComparison {
    pub omega_rad_per_s: Vec<f64>,
    /// The Kaimal target, (m/s)²·s/rad; absent for a series.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target: Option<Vec<f64>>,
    /// The fitted AR(1) spectrum, same unit as the series² · s/rad.
    pub ar1: Vec<f64>,
}

/// The thrust fluctuation's AR(1): φ_T = φ_v, σ_T = c_fluct V^β σ.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ThrustAr1 {
    pub phi: f64,
    pub noise_std_n: f64,
    pub variance_n2: f64,
    pub mean_n: f64,
    pub gain_n_per_m_per_s: f64,
}

/// Results document of `ar1-fit`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Ar1FitResults {
    pub process: String,
    pub phi: f64,
    /// σ of the innovations, in the unit of the series (m/s for wind).
    pub noise_std: f64,
    /// Variance σ²/(1 − φ²) of the fitted process.
    pub variance: f64,
    /// Unit of `noise_std` (`m/s` for wind).
    pub unit: String,
    /// `least-squares spectral fit` or `yule-walker`.
    pub method: String,
    pub time_step_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub residual_sum_of_squares: Option<f64>,
    /// Sample mean of a series.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean: Option<f64>,
    pub spectra: SpectraComparison,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thrust: Option<ThrustAr1>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

pub struct Ar1FitProcess;

enum Target {
    Wind(WindLoad),
    Series(Vec<f64>),
}

struct Ar1FitRun {
    target: Target,
    time_step_s: f64,
    fit: SpectralFitConfig,
    spectrum_points: usize,
}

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
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: Ar1FitInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let mut time_step_s = resolve_time_step(&raw.discretisation, &mut checks);
        let target = match &raw.load {
            LoadInput::Wind(w) => Some(Target::Wind(resolve_wind(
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
                Some(Target::Series(s.values.clone()))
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
        Ok(Box::new(Ar1FitRun {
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

impl Prepared for Ar1FitRun {
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        progress.report(0.0, "fitting");
        let omega_max = self.fit.band_fraction * std::f64::consts::PI / self.time_step_s;
        let omega = linspace(0.0, omega_max, self.spectrum_points);
        let ar1_psd = |p: &Ar1| omega.iter().map(|w| p.psd_per_rad_per_s(*w)).collect();
        let results = match &self.target {
            Target::Wind(wind) => {
                let fit = fit_to_spectrum(
                    |w| wind.kaimal.psd_per_rad_per_s(w),
                    wind.sigma_v_m_per_s.powi(2),
                    self.time_step_s,
                    self.fit,
                )?;
                let p = fit.process;
                let gain = wind.thrust.gain_n_per_m_per_s(wind.v_ref_m_per_s);
                let thrust_noise = gain.abs() * p.noise_std;
                Ar1FitResults {
                    process: "ar1-fit".into(),
                    phi: p.phi,
                    noise_std: p.noise_std,
                    variance: p.variance(),
                    unit: "m/s".into(),
                    method: "least-squares spectral fit".into(),
                    time_step_s: self.time_step_s,
                    residual_sum_of_squares: Some(fit.residual_sum_of_squares),
                    mean: None,
                    spectra: SpectraComparison {
                        target: Some(
                            omega
                                .iter()
                                .map(|w| wind.kaimal.psd_per_rad_per_s(*w))
                                .collect(),
                        ),
                        ar1: ar1_psd(&p),
                        omega_rad_per_s: omega.clone(),
                    },
                    thrust: Some(ThrustAr1 {
                        phi: p.phi,
                        noise_std_n: thrust_noise,
                        variance_n2: thrust_noise.powi(2) / (1.0 - p.phi * p.phi),
                        mean_n: wind.thrust.mean_n(wind.v_ref_m_per_s),
                        gain_n_per_m_per_s: gain,
                    }),
                    settings: json!({ "wind": wind, "fit": self.fit, "evaluations": fit.evaluations }),
                }
            }
            Target::Series(values) => {
                let (p, mean) = yule_walker(values, self.time_step_s)?;
                Ar1FitResults {
                    process: "ar1-fit".into(),
                    phi: p.phi,
                    noise_std: p.noise_std,
                    variance: p.variance(),
                    unit: "unit of the series".into(),
                    method: "yule-walker".into(),
                    time_step_s: self.time_step_s,
                    residual_sum_of_squares: None,
                    mean: Some(mean),
                    spectra: SpectraComparison {
                        target: None,
                        ar1: ar1_psd(&p),
                        omega_rad_per_s: omega.clone(),
                    },
                    thrust: None,
                    settings: json!({ "samples": values.len() }),
                }
            }
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}
