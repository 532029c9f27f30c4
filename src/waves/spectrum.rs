//! Sea states: Pierson–Moskowitz (thesis eq. 62, MODEL.md §3) and JONSWAP spectra of the wave
//! elevation, and the checks a sea state must pass.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::kinematics::wave_number_rad_per_m;
use crate::model::quadrature::{integrate, QuadratureConfig, Upper};
use crate::model::spectra::pierson_moskowitz;

/// The spectral shape.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum SpectrumKind {
    /// Fully developed sea (thesis eq. 62).
    PiersonMoskowitz,
    /// Fetch-limited sea: Pierson–Moskowitz times the peak enhancement γ^r (DNV-RP-C205
    /// §3.5.5), normalised so that the area is exactly H_s²/16 (DNV's 1 − 0.287 ln γ is within
    /// 0.3 % for γ ≤ 5 but 1.8 % off at γ = 7).
    Jonswap,
}

/// A short-term sea state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SeaState {
    pub significant_wave_height_m: f64,
    pub peak_period_s: f64,
    pub kind: SpectrumKind,
    /// JONSWAP peak enhancement factor γ (1 is Pierson–Moskowitz).
    pub peak_enhancement: f64,
    /// The factor that makes the area H_s²/16 (1 for Pierson–Moskowitz).
    normalisation: f64,
}

/// JONSWAP spectral width σ: 0.07 below the peak, 0.09 above.
pub const JONSWAP_SIGMA_BELOW: f64 = 0.07;
pub const JONSWAP_SIGMA_ABOVE: f64 = 0.09;

/// The largest H_s/λ_p accepted: waves steeper than 1/7 break (Miche's deep-water limit).
pub const BREAKING_STEEPNESS: f64 = 1.0 / 7.0;

/// DNV-RP-C205's JONSWAP peak enhancement for T_p/√H_s (s/√m): 5 below 3.6, 1 above 5, else
/// exp(5.75 − 1.15 T_p/√H_s).
pub fn dnv_peak_enhancement(significant_wave_height_m: f64, peak_period_s: f64) -> f64 {
    let r = peak_period_s / significant_wave_height_m.sqrt();
    if r <= 3.6 {
        5.0
    } else if r >= 5.0 {
        1.0
    } else {
        (5.75 - 1.15 * r).exp()
    }
}

impl SeaState {
    pub fn pierson_moskowitz(significant_wave_height_m: f64, peak_period_s: f64) -> Self {
        Self {
            significant_wave_height_m,
            peak_period_s,
            kind: SpectrumKind::PiersonMoskowitz,
            peak_enhancement: 1.0,
            normalisation: 1.0,
        }
    }

    /// JONSWAP with peak enhancement `gamma` ≥ 1, its area normalised to H_s²/16 by quadrature
    /// (relative tolerance 1e-12).
    pub fn jonswap(significant_wave_height_m: f64, peak_period_s: f64, gamma: f64) -> Self {
        let mut sea = Self {
            significant_wave_height_m,
            peak_period_s,
            kind: SpectrumKind::Jonswap,
            peak_enhancement: gamma,
            normalisation: 1.0,
        };
        let wp = sea.peak_rad_per_s();
        let area = integrate(
            |w| sea.psd_per_rad_per_s(w),
            &[0.0, 0.5 * wp, 0.9 * wp, wp, 1.1 * wp, 2.0 * wp, 5.0 * wp],
            Upper::Infinity,
            QuadratureConfig {
                relative_tolerance: 1e-12,
                ..QuadratureConfig::default()
            },
        )
        .map(|i| i.value)
        .unwrap_or(0.0);
        if area > 0.0 && area.is_finite() {
            sea.normalisation = sea.elevation_variance_m2() / area;
        }
        sea
    }

    /// The normalisation factor of the spectral shape (1 for Pierson–Moskowitz; close to DNV's
    /// 1 − 0.287 ln γ for JONSWAP).
    pub fn normalisation(&self) -> f64 {
        self.normalisation
    }

    /// ω_p = 2π/T_p.
    pub fn peak_rad_per_s(&self) -> f64 {
        2.0 * PI / self.peak_period_s
    }

    /// The elevation spectrum S_η(ω), m²·s/rad, one-sided.
    pub fn psd_per_rad_per_s(&self, omega_rad_per_s: f64) -> f64 {
        let pm = pierson_moskowitz(
            omega_rad_per_s,
            self.significant_wave_height_m,
            self.peak_period_s,
        );
        match self.kind {
            SpectrumKind::PiersonMoskowitz => pm,
            SpectrumKind::Jonswap => {
                let gamma = self.peak_enhancement;
                let wp = self.peak_rad_per_s();
                let sigma = if omega_rad_per_s <= wp {
                    JONSWAP_SIGMA_BELOW
                } else {
                    JONSWAP_SIGMA_ABOVE
                };
                let r = (-0.5 * ((omega_rad_per_s - wp) / (sigma * wp)).powi(2)).exp();
                self.normalisation * pm * gamma.powf(r)
            }
        }
    }

    /// The elevation variance H_s²/16 the spectrum is normalised to.
    pub fn elevation_variance_m2(&self) -> f64 {
        self.significant_wave_height_m.powi(2) / 16.0
    }

    /// The frequency band [0.4 ω_p, 12 ω_p] the engines resolve: below it the spectrum is
    /// below e⁻⁴⁸ of its peak; the ω⁻⁵ tail beyond it holds 5/4·12⁻⁴ ≈ 6e-5 of the variance.
    pub fn band_rad_per_s(&self) -> (f64, f64) {
        let wp = self.peak_rad_per_s();
        (0.4 * wp, 12.0 * wp)
    }

    /// The elevation variance outside [`SeaState::band_rad_per_s`] (below it and the tail
    /// beyond it, by quadrature), m²: what every route leaves out.
    pub fn variance_outside_band_m2(&self) -> f64 {
        let (lo, hi) = self.band_rad_per_s();
        let config = QuadratureConfig {
            relative_tolerance: 1e-10,
            ..QuadratureConfig::default()
        };
        let part = |points: &[f64], upper| {
            integrate(|w| self.psd_per_rad_per_s(w), points, upper, config)
                .map_or(f64::NAN, |i| i.value)
        };
        part(&[0.0, 0.5 * lo, lo], Upper::AtLastBreakpoint) + part(&[hi, 2.0 * hi], Upper::Infinity)
    }

    /// Peak wavelength λ_p = 2π/k(ω_p) at depth `depth_m`.
    pub fn peak_wavelength_m(&self, depth_m: f64) -> f64 {
        2.0 * PI / wave_number_rad_per_m(self.peak_rad_per_s(), depth_m)
    }

    /// H_s/λ_p at depth `depth_m`.
    pub fn steepness(&self, depth_m: f64) -> f64 {
        self.significant_wave_height_m / self.peak_wavelength_m(depth_m)
    }
}
