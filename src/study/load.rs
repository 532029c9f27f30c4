//! The one load model (MODEL.md §3–§7): a typed description of every force a route may see —
//! a discrete white or AR(1) force, the rotor thrust of a wind load through the thesis model
//! (its turbulence as the Kaimal spectrum, white samples or the fitted AR(1)), quadratic drag
//! along the tower, a tabulated force law, and a sea state's Morison load — and the one
//! interface the routes call: the force spectrum (analytic), its law on a grid (PDE) and a
//! synthesised record (Monte Carlo). A wind load's AR(1) is fitted here, once.
//!
//! It lives in the study tier, the lowest that may import every engine its variants need (the
//! waves today; the rotor next): a route asks [`SampledLoad`] and never matches on a variant.

use rand::Rng;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::error::{Part, StudyError};
use crate::model::analytic::ForceSpectrum;
use crate::model::ar1::{fit_to_spectrum, Ar1, SpectralFit, SpectralFitConfig};
use crate::model::drag::{DragParams, ModalDrag};
use crate::model::law::Gaussian;
use crate::model::spectra::{Kaimal, TurbulenceClass};
use crate::model::structure::ModalSystem;
use crate::model::tabulated::TabulatedPdf;
use crate::model::thrust::ThrustRegime;
use crate::montecarlo::synthesis;
use crate::pde::engine::{ForceLaw, WhiteLaw};
use crate::waves::morison::Morison;
use crate::waves::spectrum::SeaState;

/// How a wind load's turbulence enters the force.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Forcing {
    /// The Kaimal spectrum itself (default for the analytic response and Monte Carlo).
    #[default]
    Kaimal,
    /// A new Gaussian sample of the same variance every time step.
    White,
    /// The AR(1) process fitted to the Kaimal spectrum (MODEL.md §6; the PDE's default).
    Ar1,
}

/// Where σ_v came from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SigmaSource {
    TurbulenceClass(TurbulenceClass),
    Explicit,
}

/// A wind load at hub height: the mean speed, the turbulence and the thrust it makes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindLoad {
    pub v_ref_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    pub sigma_v_source: SigmaSource,
    pub hub_height_m: f64,
    pub kaimal: Kaimal,
    /// The thesis thrust model's regime in force at v_ref, overrides applied (MODEL.md §4).
    pub thrust: ThrustRegime,
    pub forcing: Forcing,
}

impl WindLoad {
    /// The mean thrust c_mean V^α, N.
    pub fn mean_thrust_n(&self) -> f64 {
        self.thrust.mean_n(self.v_ref_m_per_s)
    }

    /// The thrust per m/s of turbulence, c_fluct V^β.
    pub fn thrust_gain_n_per_m_per_s(&self) -> f64 {
        self.thrust.gain_n_per_m_per_s(self.v_ref_m_per_s)
    }

    /// The AR(1) of the turbulence (m/s) fitted to its Kaimal spectrum at step `time_step_s`,
    /// the variance held (MODEL.md §6): the one place a wind load is made AR(1).
    pub fn turbulence_ar1(
        &self,
        time_step_s: f64,
        config: SpectralFitConfig,
    ) -> Result<SpectralFit, StudyError> {
        Ok(fit_to_spectrum(
            |w| self.kaimal.psd_per_rad_per_s(w),
            self.sigma_v_m_per_s.powi(2),
            time_step_s,
            config,
        )?)
    }
}

/// A sea state's Morison load on the wet part of a monopile (waves::loads): the sea and the
/// pile's Morison coefficients.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaLoad {
    pub sea: SeaState,
    pub morison: Morison,
}

/// Every force an onshore route may see, before it is sampled.
#[derive(Debug, Clone)]
pub enum Load {
    /// A new Gaussian force every time step.
    WhiteNoise { mean_n: f64, std_n: f64 },
    /// F = mean + X, X_t = φ X_{t−1} + Z_t, Z ~ N(0, σ_Z²).
    Ar1 {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    /// The rotor thrust of a wind load at the tower top.
    Wind(WindLoad),
    /// Quadratic drag along the tower (a modal force).
    TowerDrag(DragParams),
    /// A tabulated force law, a new independent force every time step.
    Tabulated(TabulatedPdf),
}

/// The turbulence of a sampled wind load.
#[derive(Debug, Clone, Copy)]
enum Turbulence {
    Kaimal,
    White,
    Ar1(Ar1),
}

#[derive(Debug, Clone)]
enum Sampled {
    White {
        mean_n: f64,
        std_n: f64,
    },
    Ar1 {
        mean_n: f64,
        process: Ar1,
    },
    Thrust {
        wind: WindLoad,
        turbulence: Turbulence,
    },
    Drag {
        params: DragParams,
        drag: ModalDrag,
    },
    Tabulated(TabulatedPdf),
}

/// A load bound to a time step (and drag to the mode it is projected on): what the routes ask.
#[derive(Debug, Clone)]
pub struct SampledLoad {
    sampled: Sampled,
    time_step_s: f64,
}

/// The force fluctuation, as an analytic result states it.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ForceSummary {
    pub mean_n: f64,
    pub std_n: f64,
    /// `white_noise`, `ar1` or `kaimal`.
    pub spectrum: String,
    /// The AR(1) parameters where the force is AR(1).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ar1_phi: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ar1_noise_std_n: Option<f64>,
}

/// The force law the PDE put on its grid, as its results state it.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ForceSettings {
    Gaussian {
        mean_n: f64,
        std_n: f64,
    },
    Tabulated {
        mean_n: f64,
        std_n: f64,
    },
    Ar1 {
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    ThrustAr1 {
        wind: WindLoad,
        mean_n: f64,
        phi: f64,
        noise_std_n: f64,
    },
    ThrustWhite {
        wind: WindLoad,
        mean_n: f64,
        std_n: f64,
    },
    TowerDrag {
        drag: DragParams,
        a: f64,
        b: f64,
        c: f64,
        r_c_n: f64,
        mean_n: f64,
        std_n: f64,
    },
}

impl Load {
    /// Whether the force acts at the tower top (or on the SDOF); drag along the tower is a
    /// modal force.
    pub fn acts_at_top(&self) -> bool {
        !matches!(self, Self::TowerDrag(_))
    }

    /// The wind load, if this is one.
    pub fn wind(&self) -> Option<&WindLoad> {
        match self {
            Self::Wind(w) => Some(w),
            _ => None,
        }
    }

    /// Whether the force is AR(1)-correlated once sampled (a PDE then carries the force state).
    pub fn is_ar1(&self) -> bool {
        match self {
            Self::Ar1 { .. } => true,
            Self::Wind(w) => w.forcing == Forcing::Ar1,
            _ => false,
        }
    }

    /// Samples the load every `time_step_s` on `system` (the structure's mode): a wind load
    /// with AR(1) forcing gets its fit, drag along the tower its projection on the mode.
    pub fn sampled(
        &self,
        system: &ModalSystem,
        mode: usize,
        time_step_s: f64,
    ) -> Result<SampledLoad, StudyError> {
        let sampled = match self {
            Self::WhiteNoise { mean_n, std_n } => Sampled::White {
                mean_n: *mean_n,
                std_n: *std_n,
            },
            Self::Ar1 {
                mean_n,
                phi,
                noise_std_n,
            } => Sampled::Ar1 {
                mean_n: *mean_n,
                process: Ar1 {
                    phi: *phi,
                    noise_std: *noise_std_n,
                    time_step_s,
                },
            },
            Self::Wind(wind) => Sampled::Thrust {
                wind: *wind,
                turbulence: match wind.forcing {
                    Forcing::Kaimal => Turbulence::Kaimal,
                    Forcing::White => Turbulence::White,
                    Forcing::Ar1 => Turbulence::Ar1(
                        wind.turbulence_ar1(time_step_s, SpectralFitConfig::default())?
                            .process,
                    ),
                },
            },
            Self::TowerDrag(params) => {
                let analysis = system.analysis.as_ref().ok_or_else(|| {
                    StudyError::invalid(Part::Structure, "drag along the tower needs a tower")
                })?;
                Sampled::Drag {
                    params: *params,
                    drag: analysis.project_drag(mode, params)?,
                }
            }
            Self::Tabulated(law) => Sampled::Tabulated(law.clone()),
        };
        Ok(SampledLoad {
            sampled,
            time_step_s,
        })
    }
}

impl SampledLoad {
    /// Whether the force acts at the tower top (drag along the tower is a modal force).
    pub fn acts_at_top(&self) -> bool {
        !matches!(self.sampled, Sampled::Drag { .. })
    }

    /// The mean force, N.
    pub fn mean_n(&self) -> f64 {
        match &self.sampled {
            Sampled::White { mean_n, .. } | Sampled::Ar1 { mean_n, .. } => *mean_n,
            Sampled::Thrust { wind, .. } => wind.mean_thrust_n(),
            Sampled::Drag { drag, .. } => drag.mean_n(),
            Sampled::Tabulated(law) => law.mean(),
        }
    }

    /// The modal drag, for drag along the tower.
    pub fn drag(&self) -> Option<&ModalDrag> {
        match &self.sampled {
            Sampled::Drag { drag, .. } => Some(drag),
            _ => None,
        }
    }

    /// The one-sided spectrum of the fluctuating force (a tabulated law: the white spectrum of
    /// its variance); `None` for the non-Gaussian drag.
    pub fn spectrum(&self) -> Option<ForceSpectrum> {
        let dt = self.time_step_s;
        Some(match &self.sampled {
            Sampled::White { std_n, .. } => ForceSpectrum::DiscreteWhite {
                std_n: *std_n,
                time_step_s: dt,
            },
            Sampled::Ar1 { process, .. } => ForceSpectrum::Ar1 {
                process: *process,
                gain: 1.0,
            },
            Sampled::Thrust { wind, turbulence } => {
                let gain = wind.thrust_gain_n_per_m_per_s();
                match turbulence {
                    Turbulence::Kaimal => ForceSpectrum::Kaimal {
                        spectrum: wind.kaimal,
                        gain,
                    },
                    Turbulence::White => ForceSpectrum::DiscreteWhite {
                        std_n: gain.abs() * wind.sigma_v_m_per_s,
                        time_step_s: dt,
                    },
                    Turbulence::Ar1(process) => ForceSpectrum::Ar1 {
                        process: *process,
                        gain,
                    },
                }
            }
            Sampled::Tabulated(law) => ForceSpectrum::DiscreteWhite {
                std_n: law.variance().sqrt(),
                time_step_s: dt,
            },
            Sampled::Drag { .. } => return None,
        })
    }

    /// The force as an analytic result states it (Gaussian loads).
    pub fn summary(&self) -> Option<ForceSummary> {
        let spectrum = self.spectrum()?;
        let (name, ar1) = match (&self.sampled, spectrum) {
            (Sampled::Ar1 { process, .. }, _) => ("ar1", Some((process.phi, process.noise_std))),
            (Sampled::Thrust { wind, .. }, ForceSpectrum::Ar1 { process, .. }) => (
                "ar1",
                Some((
                    process.phi,
                    wind.thrust_gain_n_per_m_per_s().abs() * process.noise_std,
                )),
            ),
            (_, ForceSpectrum::Kaimal { .. }) => ("kaimal", None),
            _ => ("white_noise", None),
        };
        Some(ForceSummary {
            mean_n: self.mean_n(),
            std_n: spectrum.variance().sqrt(),
            spectrum: name.into(),
            ar1_phi: ar1.map(|a| a.0),
            ar1_noise_std_n: ar1.map(|a| a.1),
        })
    }

    /// The force law the PDE puts on its grid (MODEL.md §8): white with any law, or AR(1);
    /// `None` for the Kaimal spectrum itself, which is not a sampled force.
    pub fn law(&self) -> Option<(ForceLaw, ForceSettings)> {
        Some(match &self.sampled {
            Sampled::White { mean_n, std_n } => (
                ForceLaw::White(WhiteLaw::Gaussian(Gaussian {
                    mean: *mean_n,
                    std: *std_n,
                })),
                ForceSettings::Gaussian {
                    mean_n: *mean_n,
                    std_n: *std_n,
                },
            ),
            Sampled::Tabulated(law) => (
                ForceLaw::White(WhiteLaw::Tabulated(law.clone())),
                ForceSettings::Tabulated {
                    mean_n: law.mean(),
                    std_n: law.variance().sqrt(),
                },
            ),
            Sampled::Ar1 { mean_n, process } => (
                ForceLaw::Ar1 {
                    mean_n: *mean_n,
                    phi: process.phi,
                    noise_std_n: process.noise_std,
                },
                ForceSettings::Ar1 {
                    mean_n: *mean_n,
                    phi: process.phi,
                    noise_std_n: process.noise_std,
                },
            ),
            Sampled::Thrust { wind, turbulence } => {
                let mean = wind.mean_thrust_n();
                let gain = wind.thrust_gain_n_per_m_per_s().abs();
                match turbulence {
                    Turbulence::Ar1(p) => {
                        let noise_std_n = gain * p.noise_std;
                        (
                            ForceLaw::Ar1 {
                                mean_n: mean,
                                phi: p.phi,
                                noise_std_n,
                            },
                            ForceSettings::ThrustAr1 {
                                wind: *wind,
                                mean_n: mean,
                                phi: p.phi,
                                noise_std_n,
                            },
                        )
                    }
                    Turbulence::White => {
                        let std = gain * wind.sigma_v_m_per_s;
                        (
                            ForceLaw::White(WhiteLaw::Gaussian(Gaussian { mean, std })),
                            ForceSettings::ThrustWhite {
                                wind: *wind,
                                mean_n: mean,
                                std_n: std,
                            },
                        )
                    }
                    Turbulence::Kaimal => return None,
                }
            }
            Sampled::Drag { params, drag } => (
                ForceLaw::White(WhiteLaw::Drag(*drag)),
                ForceSettings::TowerDrag {
                    drag: *params,
                    a: drag.a,
                    b: drag.b,
                    c: drag.c,
                    r_c_n: drag.critical_force_n(),
                    mean_n: drag.mean_n(),
                    std_n: drag.std_n(),
                },
            ),
        })
    }

    /// `n` samples of the force, N, one per time step (MODEL.md §9): Gaussian white or AR(1),
    /// the thrust of synthesised turbulence (Kaimal by FFT with random phases, white, or the
    /// fitted AR(1)), drag of white turbulence, or draws of a tabulated law.
    pub fn synthesise(&self, rng: &mut impl Rng, n: usize) -> Vec<f64> {
        match &self.sampled {
            Sampled::White { mean_n, std_n } => synthesis::white_noise(rng, n, *mean_n, *std_n),
            Sampled::Ar1 { mean_n, process } => {
                synthesis::ar1(rng, n, *mean_n, process.phi, process.noise_std)
            }
            Sampled::Thrust { wind, turbulence } => {
                let v = match turbulence {
                    Turbulence::Kaimal => {
                        synthesis::kaimal_series(rng, &wind.kaimal, self.time_step_s, n)
                    }
                    Turbulence::White => synthesis::white_noise(rng, n, 0.0, wind.sigma_v_m_per_s),
                    Turbulence::Ar1(p) => synthesis::ar1(rng, n, 0.0, p.phi, p.noise_std),
                };
                let (mean, gain) = (wind.mean_thrust_n(), wind.thrust_gain_n_per_m_per_s());
                v.iter().map(|x| mean + gain * x).collect()
            }
            Sampled::Tabulated(law) => synthesis::tabulated(rng, n, law),
            Sampled::Drag { params, drag } => {
                synthesis::white_noise(rng, n, 0.0, params.sigma_v_m_per_s)
                    .iter()
                    .map(|v| drag.a * v * v + drag.b * v + drag.c)
                    .collect()
            }
        }
    }
}
