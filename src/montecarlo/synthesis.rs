//! Force and turbulence time series.

use std::f64::consts::PI;

use rand::{Rng, RngExt};
use rand_distr::{Distribution, StandardNormal};

use crate::model::spectra::Kaimal;
use crate::model::tabulated::TabulatedPdf;

/// `n` samples of N(mean, std²).
pub fn white_noise(rng: &mut impl Rng, n: usize, mean: f64, std: f64) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let z: f64 = StandardNormal.sample(rng);
            mean + std * z
        })
        .collect()
}

/// `n` samples of mean + X, X_t = φ X_{t−1} + Z_t, Z ~ N(0, σ²), started in the stationary
/// distribution (no transient of its own).
pub fn ar1(rng: &mut impl Rng, n: usize, mean: f64, phi: f64, noise_std: f64) -> Vec<f64> {
    let mut x = {
        let z: f64 = StandardNormal.sample(rng);
        z * noise_std / (1.0 - phi * phi).sqrt()
    };
    (0..n)
        .map(|_| {
            let z: f64 = StandardNormal.sample(rng);
            x = phi * x + noise_std * z;
            mean + x
        })
        .collect()
}

/// Turbulence by spectral decomposition with random phases (MODEL.md §3):
/// v(t_j) = Σ_k √(2 S(ω_k) Δω) cos(ω_k t_j + ψ_k), ω_k = kΔω, Δω = 2π/(nΔt), k = 1 … ⌈n/2⌉ − 1,
/// evaluated for all j at once by one inverse real FFT (the sum is its definition).
pub fn kaimal_series(
    rng: &mut impl Rng,
    spectrum: &Kaimal,
    time_step_s: f64,
    n: usize,
) -> Vec<f64> {
    SpectralSeries::new(|w| spectrum.psd_per_rad_per_s(w), time_step_s, n).sample(rng)
}

/// A Gaussian series of any one-sided spectrum by the random phases of [`kaimal_series`], its
/// amplitudes √(2 S(ω_k) Δω) computed once for every realisation.
#[derive(Debug, Clone)]
pub struct SpectralSeries {
    /// The amplitudes of the bins k = 0 … n/2 (0 at DC and at an even n's Nyquist bin).
    amplitudes: Vec<f64>,
    n: usize,
}

impl SpectralSeries {
    /// `n` samples every `time_step_s` of the spectrum `psd_per_rad_per_s` (one-sided, per
    /// rad/s).
    pub fn new(psd_per_rad_per_s: impl Fn(f64) -> f64, time_step_s: f64, n: usize) -> Self {
        if n < 4 {
            return Self {
                amplitudes: Vec::new(),
                n,
            };
        }
        let d_omega = 2.0 * PI / (n as f64 * time_step_s);
        let bins = n / 2 + 1;
        let amplitudes = (0..bins)
            .map(|k| {
                // DC carries no fluctuation; the Nyquist bin of an even n must be real: left out.
                if k == 0 || (n % 2 == 0 && k == bins - 1) {
                    0.0
                } else {
                    (2.0 * psd_per_rad_per_s(k as f64 * d_omega) * d_omega).sqrt()
                }
            })
            .collect();
        Self { amplitudes, n }
    }

    /// One realisation, its phases drawn from `rng` bin by bin.
    pub fn sample(&self, rng: &mut impl Rng) -> Vec<f64> {
        let n = self.n;
        if n < 4 {
            return vec![0.0; n];
        }
        let c2r = super::fft::inverse(n);
        let mut spectrum_bins = c2r.make_input_vec();
        let last = spectrum_bins.len() - 1;
        for (k, (bin, amplitude)) in spectrum_bins.iter_mut().zip(&self.amplitudes).enumerate() {
            if k == 0 || (n % 2 == 0 && k == last) {
                continue;
            }
            let phase: f64 = rng.random::<f64>() * 2.0 * PI;
            // x_j = Σ_k X_k e^{2πijk/n} + c.c. = Σ_k 2|X_k| cos(…): |X_k| = amplitude / 2.
            *bin = realfft::num_complex::Complex::from_polar(0.5 * amplitude, phase);
        }
        let mut out = c2r.make_output_vec();
        // Hermitian input by construction, so the transform cannot fail.
        c2r.process(&mut spectrum_bins, &mut out)
            .expect("inverse FFT of a Hermitian spectrum");
        out
    }
}

/// `n` independent draws of a tabulated force law by inversion of its exact CDF.
pub fn tabulated(rng: &mut impl Rng, n: usize, law: &TabulatedPdf) -> Vec<f64> {
    (0..n).map(|_| law.quantile(rng.random::<f64>())).collect()
}
