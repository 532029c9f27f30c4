//! The rotor-nacelle assembly (RNA) as a rigid body on the tower top, and the geometric
//! stiffness of the weights the tower carries (issue 23, item 3).
//!
//! The thesis' model lumps the RNA as a point mass on the top DOF. Here the tower keeps its
//! lumped translational DOFs u₁ … uₙ (the tower's own masses) and gains the top's rotation θ
//! (positive: a point above the top moves downwind). The RNA is a rigid body fixed to the top:
//! a point at (x, z) from the top (x downwind, z up) moves by (u + zθ, −xθ), so the body's mass
//! m at its centre of mass (x_c, z_c) with rotary inertia J_c about it adds
//!
//! M_body = m [[1, z_c], [z_c, z_c² + x_c²]] + [[0, 0], [0, J_c]]
//!
//! on (uₙ, θ). The stiffness on (u, θ) is the clamped beam's, from the unit-load flexibility
//! extended by a top moment (exact on the piecewise-constant EI, as `beam_flexibility`).
//!
//! **P-Δ.** Each tower segment between DOFs (the base's u₀ = 0 below the first) carries the
//! weight above it, N = g·Σ(masses above) with the RNA's; its chord's rotation lowers the load,
//! −½N(Δu)²/L, so the segment adds −N/L [[1, −1], [−1, 1]]. The RNA's weight at z_c above the
//! top adds −m g z_c on θθ (its centre of mass drops ½z_cθ²). Its horizontal offset puts the
//! static moment m g x_c on θ (the overhung weight: negative for an RNA heavier upwind).
//!
//! **Thrust.** Along the shaft, downwind and tilted down by δ (the rotor's end up), at the hub
//! (x_h, z_h): the generalised force per newton is b = cos δ on uₙ and z_h cos δ + x_h sin δ on
//! θ — by reciprocity also the hub's velocity along the shaft per unit of (u̇ₙ, θ̇), which is
//! what the relative wind sees (the aerodynamic damping).

use nalgebra::{Cholesky, DMatrix, DVector, SymmetricEigen};
use serde::Serialize;

use super::stiffness::{beam_flexibility_with_top_rotation, stiffness_from_flexibility};
use super::tower::TowerParams;
use super::ModelError;

/// Standard gravity, m/s² (ElastoDyn's default).
pub const GRAVITY_M_PER_S2: f64 = 9.80665;

/// A rigid rotor-nacelle assembly and where its thrust acts, relative to the tower top.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RnaBody {
    pub mass_kg: f64,
    /// Centre of mass downwind of the tower's axis (negative: upwind), m.
    pub cm_downwind_m: f64,
    /// Centre of mass above the tower top, m.
    pub cm_above_top_m: f64,
    /// Rotary inertia about the centre of mass for fore-aft rotation (about the lateral axis),
    /// kg·m².
    pub pitch_inertia_kg_m2: f64,
    /// The hub (the thrust's point) downwind of the tower's axis (negative: upwind), m.
    pub hub_downwind_m: f64,
    /// The hub above the tower top, m.
    pub hub_above_top_m: f64,
    /// The thrust line's downward tilt δ going downwind (ElastoDyn's −ShftTilt), rad.
    pub thrust_tilt_rad: f64,
}

impl RnaBody {
    /// The thrust's generalised force per newton on (uₙ, θ).
    pub fn thrust_direction(&self) -> (f64, f64) {
        let (s, c) = self.thrust_tilt_rad.sin_cos();
        (c, self.hub_above_top_m * c + self.hub_downwind_m * s)
    }

    /// The overhung weight's static moment on θ, N·m.
    pub fn weight_moment_n_m(&self) -> f64 {
        self.mass_kg * GRAVITY_M_PER_S2 * self.cm_downwind_m
    }
}

/// One mode of the tower with its rigid RNA.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RnaMode {
    pub mode: usize,
    pub frequency_hz: f64,
    pub angular_frequency_rad_per_s: f64,
    /// φᵀMφ with the shape's largest translation 1.
    pub modal_mass_kg: f64,
    /// φᵀ(K − K_g)φ.
    pub modal_stiffness_n_per_m: f64,
    /// 2ζωM̃.
    pub modal_damping_kg_per_s: f64,
    /// The translations u₁ … uₙ, bottom to top, largest 1 (positive).
    pub shape: Vec<f64>,
    /// The top's rotation per unit modal coordinate, rad.
    pub top_rotation_rad: f64,
    /// bᵀφ: the hub's displacement along the shaft per unit modal coordinate (the thrust's
    /// modal force per newton).
    pub thrust_participation: f64,
    /// The overhung weight's static modal force m g x_c θ_φ, N.
    pub weight_modal_force_n: f64,
}

impl RnaMode {
    /// The tower top's translation per unit modal coordinate.
    pub fn top(&self) -> f64 {
        *self.shape.last().unwrap_or(&0.0)
    }
}

/// The tower's modes with the RNA as a rigid body, with or without the weights' geometric
/// stiffness.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RnaTowerModes {
    pub modes: Vec<RnaMode>,
    pub geometric_stiffness: bool,
    /// The top's static displacement per newton at the top, (K − K_g)⁻¹ₙₙ, m/N.
    pub top_flexibility_m_per_n: f64,
    /// Non-positive eigenvalues (rad²/s²) left out (a tower buckling under its weights).
    pub discarded_eigenvalues: Vec<f64>,
    /// The DOFs' heights, bottom to top, m.
    pub heights_m: Vec<f64>,
    /// The beam's elastic stiffness K on (u₁ … uₙ, θ): its forces are what the sections carry.
    #[serde(skip)]
    pub elastic_stiffness: DMatrix<f64>,
    /// K − K_g (K with P-Δ).
    #[serde(skip)]
    pub stiffness: DMatrix<f64>,
    /// The thrust's generalised force per newton (`RnaBody::thrust_direction`) and the
    /// overhung weight's moment, N·m.
    pub thrust_direction: (f64, f64),
    pub weight_moment_n_m: f64,
}

impl RnaTowerModes {
    /// The static displacements (u₁ … uₙ, θ) under a steady thrust `thrust_n` along the shaft
    /// and the overhung weight: (K − K_g)⁻¹ (T b + W).
    pub fn static_response(&self, thrust_n: f64) -> Result<Vec<f64>, ModelError> {
        let n = self.heights_m.len();
        let mut f = DVector::zeros(n + 1);
        f[n - 1] = thrust_n * self.thrust_direction.0;
        f[n] = thrust_n * self.thrust_direction.1 + self.weight_moment_n_m;
        let q = self
            .stiffness
            .clone()
            .lu()
            .solve(&f)
            .ok_or(ModelError::Singular {
                what: "the tower's stiffness under its weights",
            })?;
        Ok(q.iter().copied().collect())
    }

    /// The fore-aft bending moment at height `z_m` carried by the displacements `q` (u₁ … uₙ,
    /// θ): the elastic forces K q above the section times their levers, and the top's moment.
    pub fn moment_n_m(&self, q: &[f64], z_m: f64) -> f64 {
        let n = self.heights_m.len();
        let q = DVector::from_column_slice(q);
        let f = &self.elastic_stiffness * q;
        let mut m = f[n];
        for i in 0..n {
            if self.heights_m[i] > z_m {
                m += f[i] * (self.heights_m[i] - z_m);
            }
        }
        m
    }

    /// The moment at `z_m` per unit modal coordinate of `mode` (its index in `modes`).
    pub fn modal_moment_n_m(&self, mode: usize, z_m: f64) -> f64 {
        let m = &self.modes[mode];
        let mut q = m.shape.clone();
        q.push(m.top_rotation_rad);
        self.moment_n_m(&q, z_m)
    }
}

/// The modes of `tower` (its top mass replaced by `body`) on `n_dofs` lumped DOFs plus the top
/// rotation, its beam of `n_elements` elements; `p_delta` adds the weights' geometric
/// stiffness.
pub fn tower_with_rna(
    tower: &TowerParams,
    n_dofs: usize,
    n_elements: usize,
    body: &RnaBody,
    p_delta: bool,
) -> Result<RnaTowerModes, ModelError> {
    let lumped = tower.discretise(n_dofs);
    let n = n_dofs;
    let mut masses = lumped.lumped_masses_kg.clone();
    masses[n - 1] -= tower.top_mass_kg();
    let flex = beam_flexibility_with_top_rotation(tower, n_dofs, n_elements)?;
    let elastic = stiffness_from_flexibility(&flex)?;
    let mut k = elastic.clone();
    if p_delta {
        k -= geometric_stiffness(&lumped.heights_m, &masses, body);
    }
    let top_flexibility =
        k.clone()
            .try_inverse()
            .map(|f| f[(n - 1, n - 1)])
            .ok_or(ModelError::Singular {
                what: "the tower's stiffness under its weights",
            })?;
    let mut m = DMatrix::zeros(n + 1, n + 1);
    for (i, mi) in masses.iter().enumerate() {
        m[(i, i)] = *mi;
    }
    let (xc, zc) = (body.cm_downwind_m, body.cm_above_top_m);
    m[(n - 1, n - 1)] += body.mass_kg;
    m[(n - 1, n)] += body.mass_kg * zc;
    m[(n, n - 1)] += body.mass_kg * zc;
    m[(n, n)] += body.mass_kg * (zc * zc + xc * xc) + body.pitch_inertia_kg_m2;
    let chol = Cholesky::new(m.clone()).ok_or(ModelError::NotPositiveDefinite {
        what: "the tower's mass matrix with the RNA",
    })?;
    let l = chol.l();
    let l_inv = l.clone().try_inverse().ok_or(ModelError::Singular {
        what: "mass matrix",
    })?;
    let mut a = &l_inv * &k * l_inv.transpose();
    a = (&a + a.transpose()) * 0.5;
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..=n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let scale = eig.eigenvalues.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let (bu, bt) = body.thrust_direction();
    let mut modes = Vec::new();
    let mut discarded = Vec::new();
    for idx in order {
        let lambda = eig.eigenvalues[idx];
        if lambda <= 1e-12 * scale {
            discarded.push(lambda);
            continue;
        }
        let y: DVector<f64> = eig.eigenvectors.column(idx).into_owned();
        let mut phi = l_inv.transpose() * y;
        let peak = phi
            .rows(0, n)
            .iter()
            .fold(0.0_f64, |p, v| if v.abs() > p.abs() { *v } else { p });
        phi /= peak;
        let modal_mass = (phi.transpose() * &m * &phi)[(0, 0)];
        let modal_stiffness = (phi.transpose() * &k * &phi)[(0, 0)];
        let omega = lambda.sqrt();
        modes.push(RnaMode {
            mode: modes.len() + 1,
            frequency_hz: omega / (2.0 * std::f64::consts::PI),
            angular_frequency_rad_per_s: omega,
            modal_mass_kg: modal_mass,
            modal_stiffness_n_per_m: modal_stiffness,
            modal_damping_kg_per_s: 2.0 * tower.damping_ratio * omega * modal_mass,
            shape: phi.rows(0, n).iter().copied().collect(),
            top_rotation_rad: phi[n],
            thrust_participation: bu * phi[n - 1] + bt * phi[n],
            weight_modal_force_n: body.weight_moment_n_m() * phi[n],
        });
    }
    Ok(RnaTowerModes {
        modes,
        geometric_stiffness: p_delta,
        top_flexibility_m_per_n: top_flexibility,
        discarded_eigenvalues: discarded,
        heights_m: lumped.heights_m,
        elastic_stiffness: elastic,
        stiffness: k,
        thrust_direction: body.thrust_direction(),
        weight_moment_n_m: body.weight_moment_n_m(),
    })
}

/// K_g on (u₁ … uₙ, θ): each segment's chord under the weight above it, and the RNA's weight
/// above the top on θ.
fn geometric_stiffness(heights_m: &[f64], tower_masses_kg: &[f64], body: &RnaBody) -> DMatrix<f64> {
    let n = heights_m.len();
    let mut kg = DMatrix::zeros(n + 1, n + 1);
    let mut above = body.mass_kg;
    for i in (0..n).rev() {
        above += tower_masses_kg[i];
        let below = if i == 0 { 0.0 } else { heights_m[i - 1] };
        let c = GRAVITY_M_PER_S2 * above / (heights_m[i] - below);
        kg[(i, i)] += c;
        if i > 0 {
            kg[(i - 1, i - 1)] += c;
            kg[(i - 1, i)] -= c;
            kg[(i, i - 1)] -= c;
        }
    }
    kg[(n, n)] += body.mass_kg * GRAVITY_M_PER_S2 * body.cm_above_top_m;
    kg
}
