//! Turbulence, wind profile and wave spectra (MODEL.md §3). One-sided spectra; "per rad/s" means
//! S(ω) = S(f)/(2π).

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// IEC 61400-1 ed. 3 turbulence class (reference intensity I_ref).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub enum TurbulenceClass {
    A,
    B,
    C,
}

impl TurbulenceClass {
    /// I_ref: 0.16 (A), 0.14 (B), 0.12 (C).
    pub fn reference_intensity(self) -> f64 {
        match self {
            Self::A => 0.16,
            Self::B => 0.14,
            Self::C => 0.12,
        }
    }

    /// Normal turbulence model σ_v = I_ref·(0.75·V_hub + 5.6 m/s).
    pub fn sigma_v_m_per_s(self, v_hub_m_per_s: f64) -> f64 {
        self.reference_intensity() * (0.75 * v_hub_m_per_s + 5.6)
    }
}

/// Kaimal integral length scale L_k = 8.1 · 0.7 · min(60 m, z_hub) (IEC 61400-1 ed. 3).
pub fn kaimal_length_scale_m(hub_height_m: f64) -> f64 {
    8.1 * 0.7 * hub_height_m.min(60.0)
}

/// The Kaimal spectrum of the longitudinal turbulence.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Kaimal {
    pub mean_speed_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    pub length_scale_m: f64,
}

impl Kaimal {
    /// S_v(f) = 4σ²(L/V)/(1 + 6fL/V)^(5/3), one-sided, (m/s)²/Hz; ∫S df = σ².
    pub fn psd_per_hz(&self, frequency_hz: f64) -> f64 {
        let lv = self.length_scale_m / self.mean_speed_m_per_s;
        // x^(5/3) as x·∛x² (cbrt is several times cheaper than powf; the spectral integrals
        // evaluate this thousands of times).
        let x = 1.0 + 6.0 * frequency_hz * lv;
        let c = x.cbrt();
        4.0 * self.sigma_v_m_per_s.powi(2) * lv / (x * c * c)
    }

    /// The same per rad/s: S(ω) = S(f = ω/2π)/(2π).
    pub fn psd_per_rad_per_s(&self, omega_rad_per_s: f64) -> f64 {
        self.psd_per_hz(omega_rad_per_s / (2.0 * PI)) / (2.0 * PI)
    }
}

/// Power-law mean wind profile V(z) = V_ref (z/z_ref)^α.
pub fn mean_wind_speed_m_per_s(v_ref_m_per_s: f64, z_m: f64, z_ref_m: f64, alpha: f64) -> f64 {
    v_ref_m_per_s * (z_m / z_ref_m).powf(alpha)
}

/// Pierson–Moskowitz wave spectrum S(ω) = 5/16 H_s² ω_p⁴ ω⁻⁵ exp(−5/4 (ω/ω_p)⁻⁴), m²·s/rad,
/// with ω_p = 2π/T_p (the DNV form, area H_s²/16; the thesis prints ω_p²).
pub fn pierson_moskowitz(
    omega_rad_per_s: f64,
    significant_wave_height_m: f64,
    peak_period_s: f64,
) -> f64 {
    if omega_rad_per_s <= 0.0 {
        return 0.0;
    }
    let wp = 2.0 * PI / peak_period_s;
    5.0 / 16.0
        * significant_wave_height_m.powi(2)
        * wp.powi(4)
        * omega_rad_per_s.powi(-5)
        * (-1.25 * (omega_rad_per_s / wp).powi(-4)).exp()
}

/// Discrete white noise (a new N(μ, σ²) sample every Δt) as a flat one-sided spectrum σ²Δt/π per
/// rad/s up to the Nyquist frequency π/Δt (MODEL.md §5).
pub fn white_noise_psd(std: f64, time_step_s: f64) -> f64 {
    std * std * time_step_s / PI
}

/// Nyquist angular frequency π/Δt.
pub fn nyquist_rad_per_s(time_step_s: f64) -> f64 {
    PI / time_step_s
}
