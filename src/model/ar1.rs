//! First-order autoregression X_t = φ X_{t−1} + Z_t, Z_t ~ N(0, σ²) (MODEL.md §6).

use std::f64::consts::PI;

use serde::Serialize;

use super::optimize::minimise_bounded;
use super::ModelError;

/// An AR(1) process sampled every `time_step_s`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ar1 {
    pub phi: f64,
    /// σ, the standard deviation of the innovations Z.
    pub noise_std: f64,
    pub time_step_s: f64,
}

impl Ar1 {
    /// Stationary variance σ²/(1 − φ²).
    pub fn variance(&self) -> f64 {
        self.noise_std.powi(2) / (1.0 - self.phi * self.phi)
    }

    /// Autocovariance φ^|τ|·var at lag τ steps.
    pub fn autocovariance(&self, lag_steps: i32) -> f64 {
        self.phi.powi(lag_steps.abs()) * self.variance()
    }

    /// One-sided spectrum per rad/s, σ²Δt / (π (1 − 2φ cos ωΔt + φ²)), for 0 ≤ ω ≤ π/Δt.
    pub fn psd_per_rad_per_s(&self, omega_rad_per_s: f64) -> f64 {
        let c = (omega_rad_per_s * self.time_step_s).cos();
        self.noise_std.powi(2) * self.time_step_s
            / (PI * (1.0 - 2.0 * self.phi * c + self.phi * self.phi))
    }
}

/// Settings of the least-squares spectral fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpectralFitConfig {
    /// Points of the uniform grid on [0, band_fraction·π/Δt], both ends included.
    pub grid_points: usize,
    /// Upper end of the band as a fraction of the Nyquist frequency (thesis: 1/5).
    pub band_fraction: f64,
}

impl Default for SpectralFitConfig {
    fn default() -> Self {
        // 100 001 points: the fitted φ then moves less than 1e-6 when the grid is refined.
        Self {
            grid_points: 100_001,
            band_fraction: 0.2,
        }
    }
}

/// Outcome of a spectral fit: the process and the residual sum of squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpectralFit {
    pub process: Ar1,
    pub residual_sum_of_squares: f64,
    pub evaluations: usize,
}

/// Least-squares fit of an AR(1) spectrum to `target_psd` (per rad/s) with the AR variance held
/// at `target_variance`, σ² = var·(1 − φ²) (thesis attachment 5, MODEL.md §6).
///
/// The objective in φ is scanned on a logarithmic grid in 1 − φ to bracket the minimum, then
/// Brent's method refines it to 1e-12.
pub fn fit_to_spectrum(
    target_psd: impl Fn(f64) -> f64,
    target_variance: f64,
    time_step_s: f64,
    config: SpectralFitConfig,
) -> Result<SpectralFit, ModelError> {
    if config.grid_points < 3 || !(config.band_fraction > 0.0 && config.band_fraction <= 1.0) {
        return Err(ModelError::InvalidParameter("spectral fit grid".into()));
    }
    let omega_max = config.band_fraction * PI / time_step_s;
    let n = config.grid_points;
    let mut target = Vec::with_capacity(n);
    let mut cosines = Vec::with_capacity(n);
    for i in 0..n {
        let w = omega_max * i as f64 / (n - 1) as f64;
        target.push(target_psd(w));
        cosines.push((w * time_step_s).cos());
    }
    let objective = |phi: f64| -> f64 {
        let scale = target_variance * (1.0 - phi * phi) * time_step_s / PI;
        let p2 = 1.0 + phi * phi;
        target
            .iter()
            .zip(&cosines)
            .map(|(t, c)| {
                let d = t - scale / (p2 - 2.0 * phi * c);
                d * d
            })
            .sum()
    };
    // Bracket on s = −log10(1 − φ) ∈ [0, 9]: φ from 0 to 1 − 1e-9.
    let phi_of = |s: f64| 1.0 - 10f64.powf(-s);
    let scan = 90;
    let mut best = (0usize, f64::INFINITY);
    for i in 0..=scan {
        let v = objective(phi_of(9.0 * i as f64 / scan as f64));
        if v < best.1 {
            best = (i, v);
        }
    }
    let lo = phi_of(9.0 * best.0.saturating_sub(1) as f64 / scan as f64);
    let hi = phi_of(9.0 * (best.0 + 1).min(scan) as f64 / scan as f64);
    let min = minimise_bounded(objective, lo, hi, 1e-13, 500);
    let phi = min.x;
    Ok(SpectralFit {
        process: Ar1 {
            phi,
            noise_std: (target_variance * (1.0 - phi * phi)).sqrt(),
            time_step_s,
        },
        residual_sum_of_squares: min.value,
        evaluations: min.evaluations + scan + 1,
    })
}

/// Yule–Walker estimate from a series: φ = r₁/r₀, σ² = r₀(1 − φ²), mean removed.
pub fn yule_walker(series: &[f64], time_step_s: f64) -> Result<(Ar1, f64), ModelError> {
    let n = series.len();
    if n < 3 {
        return Err(ModelError::InvalidParameter(
            "Yule–Walker needs at least 3 samples".into(),
        ));
    }
    let mean = series.iter().sum::<f64>() / n as f64;
    let r0 = series.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
    if r0 <= 0.0 {
        return Err(ModelError::InvalidParameter(
            "the series is constant: its variance is zero".into(),
        ));
    }
    let r1 = series
        .windows(2)
        .map(|w| (w[0] - mean) * (w[1] - mean))
        .sum::<f64>()
        / n as f64;
    let phi = r1 / r0;
    Ok((
        Ar1 {
            phi,
            noise_std: (r0 * (1.0 - phi * phi)).sqrt(),
            time_step_s,
        },
        mean,
    ))
}

/// An AR(1) fitted to a force through the structure it drives (see [`fit_to_response`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResponseFit {
    pub phi: f64,
    /// Target σ²_η / σ²_F: the spectral response variance of the oscillator per unit force
    /// variance, m²/N².
    pub target_m2_per_n2: f64,
    /// The fitted AR(1)'s value of the same ratio (exact ZOH Lyapunov).
    pub achieved_m2_per_n2: f64,
    /// false when no φ reaches the target (then the closest).
    pub exact: bool,
}

/// σ²_η / σ²_F of the ZOH map (a, b) under a unit-variance AR(1) force of `phi`.
fn stationary_ratio(
    a: &nalgebra::Matrix2<f64>,
    b: &nalgebra::Vector2<f64>,
    phi: f64,
) -> Result<f64, ModelError> {
    let c = super::lyapunov::zoh_stationary_covariance(
        a,
        b,
        super::lyapunov::SampledForce::Ar1 {
            phi,
            noise_variance: 1.0 - phi * phi,
        },
    )?;
    Ok(c[(0, 0)])
}

/// The ZOH-sampled oscillator's stationary displacement variance per unit force variance under
/// an AR(1) force of `phi` (exact Lyapunov), m²/N².
pub fn response_variance_ratio(
    oscillator: &super::oscillator::Oscillator,
    time_step_s: f64,
    phi: f64,
) -> Result<f64, ModelError> {
    let (a, b) = oscillator.zoh_map(time_step_s);
    stationary_ratio(&a, &b, phi)
}

/// The φ of a unit-variance AR(1) force (Z variance 1 − φ²) under which the ZOH-sampled
/// oscillator's stationary displacement variance equals `target_m2_per_n2` times the force
/// variance: the fit that keeps the response σ of a force whose spectrum an AR(1) cannot follow
/// (a wave force peaked at the sea's frequency; a least-squares fit of the spectrum misplaces
/// its energy relative to the resonance). Of several roots, the one nearest φ = 1 (the longest
/// correlation, nearest the quasi-static limit). The ratio is scanned on 400 points of
/// log(1 − φ) from 1e-6 to 0.999, then bisected to 1e-13 in 1 − φ.
pub fn fit_to_response(
    oscillator: &super::oscillator::Oscillator,
    time_step_s: f64,
    target_m2_per_n2: f64,
) -> Result<ResponseFit, ModelError> {
    let (a, b) = oscillator.zoh_map(time_step_s);
    let ratio = |one_minus_phi: f64| stationary_ratio(&a, &b, 1.0 - one_minus_phi);
    if !(target_m2_per_n2 > 0.0 && target_m2_per_n2.is_finite()) {
        return Err(ModelError::InvalidParameter(format!(
            "response variance per force variance {target_m2_per_n2}"
        )));
    }
    let (u, exact) = scan_root(1e-6, 0.999, |u| Ok(ratio(u)? - target_m2_per_n2))?;
    Ok(ResponseFit {
        phi: 1.0 - u,
        target_m2_per_n2,
        achieved_m2_per_n2: ratio(u)?,
        exact,
    })
}

/// The root of `f` in 1 − φ on 400 points of log(1 − φ) from `lo` to `hi`: the first bracket
/// (nearest φ = 1) bisected to 1e-13, `(u, true)`; without a sign change, the point of the
/// smallest |f|, `(u, false)`.
fn scan_root(
    lo: f64,
    hi: f64,
    f: impl Fn(f64) -> Result<f64, ModelError>,
) -> Result<(f64, bool), ModelError> {
    let n = 400;
    let points: Vec<f64> = (0..n)
        .map(|i| (lo.ln() + (hi.ln() - lo.ln()) * i as f64 / (n - 1) as f64).exp())
        .collect();
    let values = points
        .iter()
        .map(|u| f(*u))
        .collect::<Result<Vec<_>, _>>()?;
    for k in 1..n {
        let (r0, r1) = (values[k - 1], values[k]);
        if r0 == 0.0 || r0.signum() != r1.signum() {
            let (mut lo, mut hi, mut rlo) = (points[k - 1], points[k], r0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                let rm = f(mid)?;
                if rm.signum() == rlo.signum() {
                    lo = mid;
                    rlo = rm;
                } else {
                    hi = mid;
                }
                if hi - lo < 1e-13 {
                    break;
                }
            }
            return Ok((0.5 * (lo + hi), true));
        }
    }
    let (k, _) = values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))
        .expect("points");
    Ok((points[k], false))
}

/// An AR(1) force fitted to a structure's response and to the force's spectrum at the
/// structure's resonance (see [`fit_to_response_and_resonance`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResonantFit {
    pub process: Ar1,
    /// The target stationary displacement variance, m².
    pub target_response_m2: f64,
    /// The fitted force's, under the ZOH-sampled oscillator (exact Lyapunov), m².
    pub achieved_response_m2: f64,
    /// The target one-sided force spectrum at ω_n, N²·s/rad.
    pub target_psd_at_mode: f64,
    /// The fitted AR(1)'s there.
    pub achieved_psd_at_mode: f64,
    /// false when no φ reaches both targets (then the closest on the resonance, the response
    /// held).
    pub exact: bool,
}

/// The AR(1) force, its variance free, under which the ZOH-sampled `oscillator`'s stationary
/// displacement variance is `target_response_m2` and whose one-sided spectrum at the
/// oscillator's natural frequency ω_n is `psd_at_mode_per_rad_per_s`: the two things a
/// lightly or moderately damped mode takes from its force, the energy at its resonance and the
/// total it responds to (the quasi-static part below it). For a force whose spectrum falls
/// faster than an AR(1)'s ω⁻² above its corner (a thrust averaged over a rotor disk), holding
/// the force's variance instead makes the AR(1) either too strong at the resonance (the
/// least-squares fit) or nearly quasi-static (the response held, φ → 1); here the variance is
/// what the fit gives.
///
/// For each φ the force variance that holds the response is target / ratio(φ) (see
/// [`response_variance_ratio`]); the spectrum at ω_n then goes from 0 at φ → 1 to the white
/// force's at φ = 0, which is above any target whose response is at least its resonant part. The
/// root in 1 − φ is bracketed on 400 points of log(1 − φ) from 1 − `max_phi` (at least 1e-8)
/// to 1 and bisected to 1e-13; of several, the one nearest φ = 1. Where the root lies above
/// `max_phi` (a force nearly quasi-static for the mode, whose φ a solver's grid cannot carry),
/// φ is `max_phi` with the response held: the spectrum at ω_n is then above the target, and
/// `exact` false.
pub fn fit_to_response_and_resonance(
    oscillator: &super::oscillator::Oscillator,
    time_step_s: f64,
    target_response_m2: f64,
    psd_at_mode_per_rad_per_s: f64,
    max_phi: f64,
) -> Result<ResonantFit, ModelError> {
    for (name, v) in [
        ("response variance", target_response_m2),
        ("force spectrum at the mode", psd_at_mode_per_rad_per_s),
        ("time step", time_step_s),
        ("largest phi", max_phi),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(ModelError::InvalidParameter(format!("{name} {v}")));
        }
    }
    let wn = oscillator.natural_frequency_rad_per_s();
    if wn * time_step_s >= PI || wn.is_nan() {
        return Err(ModelError::InvalidParameter(format!(
            "the natural frequency {wn} rad/s is above the Nyquist frequency of the step {time_step_s} s"
        )));
    }
    let (a, b) = oscillator.zoh_map(time_step_s);
    // The process at 1 − φ = u holding the response.
    let at = |u: f64| -> Result<Ar1, ModelError> {
        let phi = 1.0 - u;
        let variance = target_response_m2 / stationary_ratio(&a, &b, phi)?;
        Ok(Ar1 {
            phi,
            noise_std: (variance * (1.0 - phi * phi)).sqrt(),
            time_step_s,
        })
    };
    let miss = |u: f64| -> Result<f64, ModelError> {
        Ok((at(u)?.psd_per_rad_per_s(wn) / psd_at_mode_per_rad_per_s).ln())
    };
    if max_phi >= 1.0 {
        return Err(ModelError::InvalidParameter(format!(
            "largest phi {max_phi}"
        )));
    }
    let done = |u: f64, exact: bool| -> Result<ResonantFit, ModelError> {
        let process = at(u)?;
        Ok(ResonantFit {
            process,
            target_response_m2,
            achieved_response_m2: process.variance() * stationary_ratio(&a, &b, process.phi)?,
            target_psd_at_mode: psd_at_mode_per_rad_per_s,
            achieved_psd_at_mode: process.psd_per_rad_per_s(wn),
            exact,
        })
    };
    let (u, exact) = scan_root((1.0 - max_phi).max(1e-8), 1.0, miss)?;
    done(u, exact)
}
