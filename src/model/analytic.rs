//! Linear Gaussian random-vibration response of one oscillator (MODEL.md §5, §10).
//!
//! The modal equation M̃ η̈ + C̃ η̇ + K̃ η = φ_top F(t) with output u = φ_top η covers both the SDOF
//! (φ_top = 1) and the tower top in mode j. Variances are spectral integrals
//! σ² = φ_top⁴ ∫ ωⁿ |H|² S_F⁺ dω, evaluated by adaptive Gauss–Kronrod with breakpoints at the
//! resonance ω₀(1 ± ζ), ω₀(1 ± 3ζ), ω₀(1 ± 20ζ) and at the corner of the force spectrum.

use nalgebra::Matrix2;
use serde::Serialize;

use super::ar1::Ar1;
use super::law::normal_pdf;
use super::lyapunov::{zoh_stationary_covariance, SampledForce};
use super::oscillator::Oscillator;
use super::quadrature::{integrate, QuadratureConfig, Upper};
use super::spectra::{nyquist_rad_per_s, white_noise_psd, Kaimal};
use super::ModelError;

/// One-sided spectrum of the fluctuating force (N²·s/rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceSpectrum {
    /// A new N(μ, σ²) force every Δt: flat to Nyquist.
    DiscreteWhite { std_n: f64, time_step_s: f64 },
    /// gain·X with X an AR(1) process (for a given AR(1) force, gain = 1).
    Ar1 { process: Ar1, gain: f64 },
    /// gain·v with v Kaimal turbulence (the thrust model: gain = c_fluct V^β).
    Kaimal { spectrum: Kaimal, gain: f64 },
}

impl ForceSpectrum {
    /// S_F⁺(ω).
    pub fn psd(&self, omega_rad_per_s: f64) -> f64 {
        match self {
            Self::DiscreteWhite { std_n, time_step_s } => white_noise_psd(*std_n, *time_step_s),
            Self::Ar1 { process, gain } => gain * gain * process.psd_per_rad_per_s(omega_rad_per_s),
            Self::Kaimal { spectrum, gain } => {
                gain * gain * spectrum.psd_per_rad_per_s(omega_rad_per_s)
            }
        }
    }

    /// The upper end of the spectrum: Nyquist for sampled forces, none for Kaimal.
    pub fn cutoff_rad_per_s(&self) -> Option<f64> {
        match self {
            Self::DiscreteWhite { time_step_s, .. } => Some(nyquist_rad_per_s(*time_step_s)),
            Self::Ar1 { process, .. } => Some(nyquist_rad_per_s(process.time_step_s)),
            Self::Kaimal { .. } => None,
        }
    }

    /// Variance of the force fluctuation.
    pub fn variance(&self) -> f64 {
        match self {
            Self::DiscreteWhite { std_n, .. } => std_n * std_n,
            Self::Ar1 { process, gain } => gain * gain * process.variance(),
            Self::Kaimal { spectrum, gain } => (gain * spectrum.sigma_v_m_per_s).powi(2),
        }
    }

    /// Where the spectrum bends: the corner of Kaimal or of a strongly correlated AR(1).
    fn corner_rad_per_s(&self) -> Option<f64> {
        match self {
            Self::DiscreteWhite { .. } => None,
            Self::Ar1 { process, .. } => {
                Some((1.0 - process.phi).abs().max(1e-9) / process.time_step_s)
            }
            Self::Kaimal { spectrum, .. } => Some(
                2.0 * std::f64::consts::PI * spectrum.mean_speed_m_per_s
                    / (6.0 * spectrum.length_scale_m),
            ),
        }
    }
}

/// A linear Gaussian load case on one oscillator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModalLoad {
    pub oscillator: Oscillator,
    /// φ_top: the modal force is φ_top·F and the output u = φ_top·η (1 for an SDOF).
    pub participation: f64,
    pub mean_force_n: f64,
    pub spectrum: ForceSpectrum,
}

/// Mean and standard deviations of the stationary response.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ResponseMoments {
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
    pub std_m_per_s2: f64,
    /// Largest relative error estimate of the three spectral integrals.
    pub relative_error_estimate: f64,
    /// Integrand evaluations of the three integrals together.
    pub evaluations: usize,
}

impl ResponseMoments {
    /// Mean rate of up-crossings of the mean level, ν₀⁺ = σ_u̇/(2πσ_u).
    pub fn mean_upcrossing_rate_hz(&self) -> f64 {
        self.std_m_per_s / (2.0 * std::f64::consts::PI * self.std_m)
    }

    /// Rice's formula for a Gaussian process: ν⁺(a) = ν₀⁺ exp(−(a − μ)²/(2σ²)) (MODEL.md §10).
    pub fn upcrossing_rate_per_s(&self, level_m: f64) -> f64 {
        let z = (level_m - self.mean_m) / self.std_m;
        self.mean_upcrossing_rate_hz() * (-0.5 * z * z).exp()
    }

    /// Vanmarcke's irregularity factor α₂ = λ₂/√(λ₀λ₄) (1 for a narrow-band process).
    pub fn irregularity_factor(&self) -> f64 {
        self.std_m_per_s.powi(2) / (self.std_m * self.std_m_per_s2)
    }

    /// Displacement density on `x_m`.
    pub fn displacement_pdf(&self, x_m: &[f64]) -> Vec<f64> {
        x_m.iter()
            .map(|x| normal_pdf(*x, self.mean_m, self.std_m))
            .collect()
    }

    /// Velocity density (mean zero) on `v_m_per_s`.
    pub fn velocity_pdf(&self, v_m_per_s: &[f64]) -> Vec<f64> {
        v_m_per_s
            .iter()
            .map(|v| normal_pdf(*v, 0.0, self.std_m_per_s))
            .collect()
    }
}

/// Breakpoints for the spectral integrals, ascending, from 0 to the cutoff (if any).
fn breakpoints(load: &ModalLoad) -> Vec<f64> {
    let w0 = load.oscillator.natural_frequency_rad_per_s();
    let zeta = load.oscillator.damping_ratio();
    let mut points = vec![0.0];
    for k in [-20.0, -3.0, -1.0, 0.0, 1.0, 3.0, 20.0] {
        points.push(w0 * (1.0 + k * zeta));
    }
    if let Some(corner) = load.spectrum.corner_rad_per_s() {
        points.extend([corner, 10.0 * corner]);
    }
    let cutoff = load.spectrum.cutoff_rad_per_s();
    if let Some(c) = cutoff {
        points.retain(|p| *p < c);
        points.push(c);
    }
    points.retain(|p| *p >= 0.0 && p.is_finite());
    points.sort_by(f64::total_cmp);
    points.dedup();
    points
}

/// Stationary response moments by spectral integration.
pub fn response_moments(
    load: &ModalLoad,
    config: QuadratureConfig,
) -> Result<ResponseMoments, ModelError> {
    let points = breakpoints(load);
    let upper = if load.spectrum.cutoff_rad_per_s().is_some() {
        Upper::AtLastBreakpoint
    } else {
        Upper::Infinity
    };
    let osc = load.oscillator;
    let spectrum = load.spectrum;
    let moment = |power: i32| {
        integrate(
            |w| w.powi(power) * osc.transfer_squared(w) * spectrum.psd(w),
            &points,
            upper,
            config,
        )
    };
    let i0 = moment(0)?;
    let i2 = moment(2)?;
    let i4 = moment(4)?;
    let gain = load.participation * load.participation;
    let rel =
        |i: &super::quadrature::Integral| i.error_estimate / i.value.abs().max(f64::MIN_POSITIVE);
    Ok(ResponseMoments {
        mean_m: gain * load.mean_force_n / osc.stiffness_n_per_m,
        std_m: gain * i0.value.sqrt(),
        std_m_per_s: gain * i2.value.sqrt(),
        std_m_per_s2: gain * i4.value.sqrt(),
        relative_error_estimate: rel(&i0).max(rel(&i2)).max(rel(&i4)),
        evaluations: i0.evaluations + i2.evaluations + i4.evaluations,
    })
}

/// Exact stationary moments of the ZOH-sampled response to a sampled force (white or AR(1)):
/// the discrete Lyapunov equation on (η, η̇) or (η, η̇, F) (MODEL.md §5).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DiscreteMoments {
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
    /// Correlation of u and u̇ at the sampling instants (zero in continuous time).
    pub correlation: f64,
}

/// The discrete-time truth for sampled forces; `None` for a continuous (Kaimal) spectrum.
///
/// AR(1) convention (MODEL.md §8): F' = φF + Z, and the step to the next sample uses F'.
pub fn discrete_time_moments(load: &ModalLoad) -> Result<Option<DiscreteMoments>, ModelError> {
    let osc = load.oscillator;
    let (a2, b2, force) = match load.spectrum {
        ForceSpectrum::DiscreteWhite { std_n, time_step_s } => {
            let (a, b) = osc.zoh_map(time_step_s);
            (
                a,
                b,
                SampledForce::White {
                    variance: std_n * std_n,
                },
            )
        }
        ForceSpectrum::Ar1 { process, gain } => {
            let (a, b) = osc.zoh_map(process.time_step_s);
            let noise_variance = (gain * process.noise_std).powi(2);
            (
                a,
                b,
                SampledForce::Ar1 {
                    phi: process.phi,
                    noise_variance,
                },
            )
        }
        ForceSpectrum::Kaimal { .. } => return Ok(None),
    };
    let p = zoh_stationary_covariance(&a2, &b2, force)?;
    // Mean: (I − A) s̄ = B μ, which gives η̄ = μ/k and zero velocity.
    let mean_state = (Matrix2::identity() - a2)
        .try_inverse()
        .ok_or(ModelError::Singular {
            what: "I − A of the ZOH map",
        })?
        * b2
        * load.mean_force_n;
    let gain = load.participation * load.participation;
    let var_u = p[(0, 0)];
    let var_v = p[(1, 1)];
    Ok(Some(DiscreteMoments {
        mean_m: gain * mean_state[0],
        std_m: gain * var_u.sqrt(),
        std_m_per_s: gain * var_v.sqrt(),
        correlation: p[(0, 1)] / (var_u * var_v).sqrt(),
    }))
}

/// Spectral moments of several modes driven by the one top force, cross terms kept
/// (FATIGUE.md §1): λ_k^{ij} = φ_i φ_j ∫ ω^k Re(H_i H_j*) S_F dω for k = 0, 1, 2, 4, with η_j
/// = φ_j H_j F the modal coordinates. Any linear image y = Σ_j c_j η_j (a section's stress, the
/// top displacement) has moments λ_k = Σ_ij c_i c_j λ_k^{ij}.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalCrossMoments {
    pub modes: usize,
    /// λ_k^{ij} at `[k][i * modes + j]`, k indexing (0, 1, 2, 4).
    pub lambda: [Vec<f64>; 4],
    /// Mean modal coordinates φ_j F̄ / K̃_j.
    pub mean: Vec<f64>,
    pub relative_error_estimate: f64,
    pub evaluations: usize,
}

/// The spectral powers held in [`ModalCrossMoments::lambda`].
pub const MOMENT_POWERS: [i32; 4] = [0, 1, 2, 4];

impl ModalCrossMoments {
    /// (λ₀, λ₁, λ₂, λ₄) of Σ_j c_j η_j.
    pub fn combine(&self, c: &[f64]) -> [f64; 4] {
        let n = self.modes;
        let mut out = [0.0; 4];
        for (k, l) in self.lambda.iter().enumerate() {
            let mut s = 0.0;
            for i in 0..n {
                for j in 0..n {
                    s += c[i] * c[j] * l[i * n + j];
                }
            }
            out[k] = s.max(0.0);
        }
        out
    }

    /// Mean of Σ_j c_j η_j.
    pub fn combine_mean(&self, c: &[f64]) -> f64 {
        c.iter().zip(&self.mean).map(|(a, b)| a * b).sum()
    }
}

/// The complex dynamic stiffness (k − mω²) + i cω of a modal equation.
fn dynamic_stiffness(o: &Oscillator, w: f64) -> (f64, f64) {
    (
        o.stiffness_n_per_m - o.mass_kg * w * w,
        o.damping_kg_per_s * w,
    )
}

/// φ_i φ_j Re(H_i H_j*) at ω.
fn cross_receptance(a: &ModalLoad, b: &ModalLoad, w: f64) -> f64 {
    let (ar, ai) = dynamic_stiffness(&a.oscillator, w);
    let (br, bi) = dynamic_stiffness(&b.oscillator, w);
    // H = conj(d)/|d|², so Re(H_a conj H_b) = Re(d_a conj d_b)/(|d_a|²|d_b|²).
    a.participation * b.participation * (ar * br + ai * bi)
        / ((ar * ar + ai * ai) * (br * br + bi * bi))
}

/// One-sided PSD of Σ_j c_j η_j at ω: |Σ_j c_j φ_j H_j|² S_F.
pub fn combined_psd(loads: &[ModalLoad], c: &[f64], w: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (l, cj) in loads.iter().zip(c) {
        let (dr, di) = dynamic_stiffness(&l.oscillator, w);
        let d2 = dr * dr + di * di;
        re += cj * l.participation * dr / d2;
        im -= cj * l.participation * di / d2;
    }
    match loads.first() {
        Some(l) => (re * re + im * im) * l.spectrum.psd(w),
        None => 0.0,
    }
}

/// Cross-spectral moments of the modes `loads` (one oscillator and participation each, the same
/// force spectrum and mean). Diagonals to `config`'s relative tolerance; cross terms to the same
/// fraction of √(λ_ii λ_jj), since they may vanish.
pub fn modal_cross_moments(
    loads: &[ModalLoad],
    config: QuadratureConfig,
) -> Result<ModalCrossMoments, ModelError> {
    let n = loads.len();
    let first = loads
        .first()
        .ok_or_else(|| ModelError::InvalidParameter("no modes".into()))?;
    let mut points: Vec<f64> = loads.iter().flat_map(breakpoints).collect();
    points.sort_by(f64::total_cmp);
    points.dedup();
    let upper = if first.spectrum.cutoff_rad_per_s().is_some() {
        Upper::AtLastBreakpoint
    } else {
        Upper::Infinity
    };
    let spectrum = first.spectrum;
    let mut lambda: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n * n]);
    let mut rel: f64 = 0.0;
    let mut evaluations = 0;
    for (k, power) in MOMENT_POWERS.iter().enumerate() {
        // Diagonals first: they scale the cross terms' tolerance.
        let pairs = (0..n)
            .map(|i| (i, i))
            .chain((0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))));
        for (i, j) in pairs {
            {
                let scale = if i == j {
                    0.0
                } else {
                    (lambda[k][i * n + i] * lambda[k][j * n + j]).sqrt()
                };
                let cfg = QuadratureConfig {
                    absolute_tolerance: config.relative_tolerance * scale,
                    ..config
                };
                let r = integrate(
                    |w| {
                        w.powi(*power) * cross_receptance(&loads[i], &loads[j], w) * spectrum.psd(w)
                    },
                    &points,
                    upper,
                    cfg,
                )?;
                let denom = if i == j { r.value.abs() } else { scale };
                rel = rel.max(r.error_estimate / denom.max(f64::MIN_POSITIVE));
                evaluations += r.evaluations;
                lambda[k][i * n + j] = r.value;
                lambda[k][j * n + i] = r.value;
            }
        }
    }
    Ok(ModalCrossMoments {
        modes: n,
        lambda,
        mean: loads
            .iter()
            .map(|l| l.participation * l.mean_force_n / l.oscillator.stiffness_n_per_m)
            .collect(),
        relative_error_estimate: rel,
        evaluations,
    })
}
