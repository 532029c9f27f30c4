//! One tower mode under the linearised turbine: the thrust of the rotor-effective wind relative
//! to the moving hub. With the mode's modal mass M̃, stiffness K̃, damping C̃ and participation
//! φ (the shape at the hub), the hub's fore-aft displacement x = φη answers the effective wind
//! v through
//!
//! x/v = φ_o φ T_u(iω) / (K̃ − M̃ω² + iω C̃ + iω φ² T_u(iω)),
//!
//! T_u the thrust's transfer from the relative wind (see [`super::linear`]): the rotor forces
//! the mode and damps it through the same transfer, φ the hub's motion along the shaft per unit
//! modal coordinate, φ_o the reported point's (the tower top). The mean is φ_o (φ T̄ + F_g)/K̃
//! with the steady thrust along the shaft and F_g the other steady modal force (the RNA's
//! overhung weight).

use std::f64::consts::PI;

use realfft::num_complex::Complex64;

use super::linear::LinearTurbine;
use super::turbulence::RotorWind;
use crate::model::analytic::ModalCrossMoments;
use crate::model::quadrature::{integrate_many, QuadratureConfig, Upper};
use crate::model::ModelError;

/// A tower mode as the rotor sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TowerMode {
    pub modal_mass_kg: f64,
    pub modal_stiffness_n_per_m: f64,
    pub modal_damping_kg_per_s: f64,
    /// The hub's displacement along the shaft per unit modal coordinate (the thrust's modal
    /// force per newton; 1 for a point-mass top normalised there).
    pub participation: f64,
    /// The reported point's displacement per unit modal coordinate (the tower top).
    pub output: f64,
    /// A steady modal force beside the thrust's (the RNA's overhung weight), N.
    pub steady_modal_force_n: f64,
}

impl TowerMode {
    pub fn natural_frequency_rad_per_s(&self) -> f64 {
        (self.modal_stiffness_n_per_m / self.modal_mass_kg).sqrt()
    }
}

/// The reported point's response in one mode (the tower top; the hub's for a point-mass top).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HubResponse {
    pub mean_m: f64,
    pub std_m: f64,
    pub std_m_per_s: f64,
    pub std_m_per_s2: f64,
    /// λ₁ = ∫ ω S_x(ω) dω, m²/s (Dirlik's and Tovo–Benasciutti's bandwidth).
    pub first_moment_m2_per_s: f64,
    /// The thrust's fluctuation on a tower held still: √∫ |T_u|² S_eff dω, N.
    pub thrust_std_n: f64,
    /// The rotor's damping ratio of the mode, Re T_u(iω_n) φ² / (2 M̃ ω_n), with the controller.
    pub aerodynamic_damping_ratio: f64,
    /// The same with speed and pitch held (∂T/∂V alone).
    pub frozen_aerodynamic_damping_ratio: f64,
    pub relative_error_estimate: f64,
    /// Integrand evaluations (the five integrals share them).
    pub evaluations: usize,
}

/// The mode's dynamic stiffness with the rotor's feedback, K̃ − M̃ω² + iωC̃ + iωφ²T_u(iω): the
/// modal force per unit modal coordinate at ω, the rotor damping the mode through T_u.
pub fn dynamic_stiffness(lin: &LinearTurbine, mode: &TowerMode, omega: f64) -> Complex64 {
    let t = lin.thrust_per_wind(omega);
    let p2 = mode.participation * mode.participation;
    let s = Complex64::new(0.0, omega);
    Complex64::new(
        mode.modal_stiffness_n_per_m - mode.modal_mass_kg * omega * omega,
        0.0,
    ) + s * mode.modal_damping_kg_per_s
        + s * t * p2
}

/// |x/v|² at ω, x the reported point's displacement: S_x = |x/v|² S_eff, the thrust's PSD
/// factor ([`LinearTurbine::thrust_psd_factor`]: |T_u|² and an equivalent line's residual)
/// through the mode.
pub fn hub_transfer_squared(lin: &LinearTurbine, mode: &TowerMode, omega: f64) -> f64 {
    let po = mode.participation * mode.output;
    po * po * lin.thrust_psd_factor(omega) / dynamic_stiffness(lin, mode, omega).norm_sqr()
}

/// |x/F|² at ω: the reported point's displacement per unit of another modal force (the
/// waves'), the rotor's damping included, m²/N².
pub fn force_transfer_squared(lin: &LinearTurbine, mode: &TowerMode, omega: f64) -> f64 {
    mode.output * mode.output / dynamic_stiffness(lin, mode, omega).norm_sqr()
}

/// The reported point's one-sided PSD per rad/s at ω under the effective wind of `wind` from
/// the hub-point spectrum `point_per_hz`, m²·s/rad.
pub fn output_psd(
    lin: &LinearTurbine,
    wind: &RotorWind,
    point_per_hz: impl Fn(f64) -> f64,
    mode: &TowerMode,
    omega: f64,
) -> f64 {
    hub_transfer_squared(lin, mode, omega) * wind.spectrum_per_hz(&point_per_hz, omega / (2.0 * PI))
        / (2.0 * PI)
}

/// The quadrature's breakpoints under the rotor: each mode's half-power band with its rotor
/// damping (±1, 3, 20 damping ratios about its frequency) and the blade harmonics' kinks.
fn breakpoints(lin: &LinearTurbine, wind: &RotorWind, modes: &[TowerMode]) -> Vec<f64> {
    let mut points = vec![0.0];
    for m in modes {
        let wn = m.natural_frequency_rad_per_s();
        let critical = 2.0 * m.modal_mass_kg * wn;
        let p2 = m.participation * m.participation;
        let zeta = m.modal_damping_kg_per_s / critical
            + (lin.aerodynamic_damping_n_s_per_m(wn) * p2 / critical).max(0.0);
        for k in [-20.0, -3.0, -1.0, 0.0, 1.0, 3.0, 20.0] {
            points.push(wn * (1.0 + k * zeta.max(1e-3)));
        }
    }
    let bp = wind.rotor_speed_rad_per_s * wind.blades as f64;
    points.extend((1..=wind.harmonics).map(|m| m as f64 * bp));
    points.retain(|p| p.is_finite() && *p >= 0.0);
    points.sort_by(f64::total_cmp);
    points.dedup();
    points
}

/// The hub's mean and standard deviations in `mode` under the effective wind of `wind` from the
/// hub-point spectrum `point_per_hz` (one-sided, (m/s)²/Hz).
pub fn hub_response(
    lin: &LinearTurbine,
    wind: &RotorWind,
    point_per_hz: impl Fn(f64) -> f64,
    mode: &TowerMode,
    config: QuadratureConfig,
) -> Result<HubResponse, ModelError> {
    let wn = mode.natural_frequency_rad_per_s();
    let p2 = mode.participation * mode.participation;
    let critical = 2.0 * mode.modal_mass_kg * wn;
    let zeta_aero = lin.aerodynamic_damping_n_s_per_m(wn) * p2 / critical;
    let points = breakpoints(lin, wind, std::slice::from_ref(mode));
    // Per rad/s: S(ω) = S_hz(ω/2π)/2π. The five integrals share their nodes: each ω's
    // spectrum and transfers are computed once, one subdivision serves all.
    let [m0, m1, m2, m4, thrust] = integrate_many(
        |w| {
            let spectrum = wind.spectrum_per_hz(&point_per_hz, w / (2.0 * PI)) / (2.0 * PI);
            let x = hub_transfer_squared(lin, mode, w) * spectrum;
            let w2 = w * w;
            [
                x,
                w * x,
                w2 * x,
                w2 * w2 * x,
                lin.thrust_psd_factor(w) * spectrum,
            ]
        },
        &points,
        Upper::Infinity,
        config,
    )?;
    let rel = |i: &crate::model::quadrature::Integral| {
        if i.value > 0.0 {
            i.error_estimate / i.value
        } else {
            0.0
        }
    };
    Ok(HubResponse {
        mean_m: mode.output * (mode.participation * lin.mean_thrust_n + mode.steady_modal_force_n)
            / mode.modal_stiffness_n_per_m,
        std_m: m0.value.max(0.0).sqrt(),
        std_m_per_s: m2.value.max(0.0).sqrt(),
        std_m_per_s2: m4.value.max(0.0).sqrt(),
        first_moment_m2_per_s: m1.value.max(0.0),
        thrust_std_n: thrust.value.max(0.0).sqrt(),
        aerodynamic_damping_ratio: zeta_aero,
        frozen_aerodynamic_damping_ratio: lin.frozen_damping_n_s_per_m() * p2 / critical,
        relative_error_estimate: rel(&m0)
            .max(rel(&m1))
            .max(rel(&m2))
            .max(rel(&m4))
            .max(rel(&thrust)),
        evaluations: m0.evaluations,
    })
}

/// Several tower modes under the linearised turbine, coupled through the hub: with
/// d_n = K̃_n − M̃_nω² + iωC̃_n, p_n each mode's participation and G = Σ p_n²/d_n, a force F at
/// the hub (the thrust of the effective wind, or any other) moves the modal coordinates by
///
/// η_n = (p_n / d_n) F / (1 + iω T_u(iω) G),
///
/// the rotor damping every mode through the hub's velocity Σ p_n η̇_n (one mode: the
/// [`dynamic_stiffness`] above). The receptances η_n / F at ω.
pub fn coupled_receptances(lin: &LinearTurbine, modes: &[TowerMode], omega: f64) -> Vec<Complex64> {
    let s = Complex64::new(0.0, omega);
    let single: Vec<Complex64> = modes
        .iter()
        .map(|m| {
            let d = Complex64::new(
                m.modal_stiffness_n_per_m - m.modal_mass_kg * omega * omega,
                omega * m.modal_damping_kg_per_s,
            );
            m.participation / d
        })
        .collect();
    let g: Complex64 = single
        .iter()
        .zip(modes)
        .map(|(h, m)| h * m.participation)
        .sum();
    let feedback = Complex64::new(1.0, 0.0) + s * lin.thrust_per_wind(omega) * g;
    single.into_iter().map(|h| h / feedback).collect()
}

/// The one-sided PSD per rad/s at ω of y = Σ c_n η_n, the coordinates of `modes` coupled
/// through the hub ([`coupled_receptances`]), under the effective wind of `wind`.
pub fn coupled_output_psd(
    lin: &LinearTurbine,
    wind: &RotorWind,
    point_per_hz: impl Fn(f64) -> f64,
    modes: &[TowerMode],
    c: &[f64],
    omega: f64,
) -> f64 {
    let h: Complex64 = coupled_receptances(lin, modes, omega)
        .iter()
        .zip(c)
        .map(|(h, c)| h * c)
        .sum();
    h.norm_sqr()
        * lin.thrust_psd_factor(omega)
        * wind.spectrum_per_hz(&point_per_hz, omega / (2.0 * PI))
        / (2.0 * PI)
}

/// The spectral moments λ_k^{ij} (k = 0, 1, 2, 4) of the coordinates of `modes` coupled
/// through the hub under the effective wind of `wind`, cross terms kept: any y = Σ c_n η_n
/// (a section's stress, the top) has λ_k = Σ c_i c_j λ_k^{ij}
/// ([`ModalCrossMoments::combine`]). Each cross term is integrated as the positive
/// |H_i + H_j|², so its tolerance is relative to the pair's own moments: λ^{ij} = (λ(e_i +
/// e_j) − λ^{ii} − λ^{jj}) / 2. The means are the coordinates' under the mean thrust and each
/// mode's steady force, (p_n T̄ + F_g,n) / K̃_n.
pub fn coupled_cross_moments(
    lin: &LinearTurbine,
    wind: &RotorWind,
    point_per_hz: impl Fn(f64) -> f64,
    modes: &[TowerMode],
    config: QuadratureConfig,
) -> Result<ModalCrossMoments, ModelError> {
    /// Pairs integrated together (their integrand shares the spectrum and the receptances).
    const CHUNK: usize = 6;
    let n = modes.len();
    if n == 0 {
        return Err(ModelError::InvalidParameter("no modes".into()));
    }
    let points = breakpoints(lin, wind, modes);
    // The diagonals first, then the pairs.
    let pairs: Vec<(usize, usize)> = (0..n)
        .map(|i| (i, i))
        .chain((0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))))
        .collect();
    let mut sums = vec![[0.0; 4]; pairs.len()];
    let mut errors = vec![[0.0; 4]; pairs.len()];
    let mut evaluations = 0;
    for (chunk, range) in pairs.chunks(CHUNK).zip((0..pairs.len()).step_by(CHUNK)) {
        let out = integrate_many::<{ 4 * CHUNK }>(
            |w| {
                let spectrum = lin.thrust_psd_factor(w)
                    * wind.spectrum_per_hz(&point_per_hz, w / (2.0 * PI))
                    / (2.0 * PI);
                let h = coupled_receptances(lin, modes, w);
                let mut v = [0.0; 4 * CHUNK];
                for (p, &(i, j)) in chunk.iter().enumerate() {
                    let x = if i == j { h[i] } else { h[i] + h[j] }.norm_sqr() * spectrum;
                    let w2 = w * w;
                    v[4 * p..4 * p + 4].copy_from_slice(&[x, w * x, w2 * x, w2 * w2 * x]);
                }
                v
            },
            &points,
            Upper::Infinity,
            config,
        )?;
        evaluations += out[0].evaluations;
        for p in 0..chunk.len() {
            for k in 0..4 {
                sums[range + p][k] = out[4 * p + k].value;
                errors[range + p][k] = out[4 * p + k].error_estimate;
            }
        }
    }
    let mut lambda: [Vec<f64>; 4] = std::array::from_fn(|_| vec![0.0; n * n]);
    let mut rel: f64 = 0.0;
    for (p, &(i, j)) in pairs.iter().enumerate() {
        for k in 0..4 {
            let value = if i == j {
                sums[p][k]
            } else {
                0.5 * (sums[p][k] - lambda[k][i * n + i] - lambda[k][j * n + j])
            };
            let scale = if i == j {
                sums[p][k].abs()
            } else {
                (lambda[k][i * n + i] * lambda[k][j * n + j]).sqrt()
            };
            rel = rel.max(errors[p][k] / scale.max(f64::MIN_POSITIVE));
            lambda[k][i * n + j] = value;
            lambda[k][j * n + i] = value;
        }
    }
    Ok(ModalCrossMoments {
        modes: n,
        lambda,
        mean: modes
            .iter()
            .map(|m| {
                (m.participation * lin.mean_thrust_n + m.steady_modal_force_n)
                    / m.modal_stiffness_n_per_m
            })
            .collect(),
        relative_error_estimate: rel,
        evaluations,
    })
}
