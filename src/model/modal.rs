//! Modal analysis K φ = ω² M φ with lumped (diagonal) M (MODEL.md §2).

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::Serialize;

use super::ModelError;

/// One physical mode: frequency, max-abs-normalised shape and modal properties.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Mode {
    /// 1-based index among the physical (positive-eigenvalue) modes.
    pub mode: usize,
    pub angular_frequency_rad_per_s: f64,
    pub frequency_hz: f64,
    /// φᵀMφ with max |φ| = 1.
    pub modal_mass_kg: f64,
    /// φᵀKφ.
    pub modal_stiffness_n_per_m: f64,
    /// 2ζωM̃.
    pub modal_damping_kg_per_s: f64,
    /// One value per DOF, bottom to top, max |φ| = 1 with that entry positive.
    pub shape: Vec<f64>,
}

impl Mode {
    /// The shape's value at the top DOF (where the thrust acts, MODEL.md §4).
    pub fn top(&self) -> f64 {
        *self.shape.last().unwrap_or(&0.0)
    }
}

/// Result of a modal analysis: the physical modes ascending, and the eigenvalues discarded.
#[derive(Debug, Clone, PartialEq)]
pub struct ModalAnalysis {
    pub modes: Vec<Mode>,
    /// Non-positive eigenvalues ω² (rad²/s²) that were excluded, ascending.
    pub discarded_eigenvalues: Vec<f64>,
}

/// Solves K φ = ω² M φ for diagonal M via the symmetric standard problem
/// (M^{-1/2} K M^{-1/2}) y = ω² y, φ = M^{-1/2} y.
///
/// Eigenvalues at or below `1e-12·max|λ|` are not modes: they are reported in
/// `discarded_eigenvalues`, never presented as modes (MODEL.md §1, route 1).
pub fn modal_analysis(
    stiffness: &DMatrix<f64>,
    lumped_masses_kg: &[f64],
    damping_ratio: f64,
) -> Result<ModalAnalysis, ModelError> {
    let n = lumped_masses_kg.len();
    if stiffness.nrows() != n || stiffness.ncols() != n {
        return Err(ModelError::InvalidParameter(format!(
            "stiffness is {}×{} but there are {n} masses",
            stiffness.nrows(),
            stiffness.ncols()
        )));
    }
    let inv_sqrt_m: Vec<f64> = lumped_masses_kg.iter().map(|m| 1.0 / m.sqrt()).collect();
    let a = DMatrix::from_fn(n, n, |i, j| {
        inv_sqrt_m[i] * stiffness[(i, j)] * inv_sqrt_m[j]
    });
    let eig = SymmetricEigen::new(a);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let scale = eig.eigenvalues.iter().fold(0.0_f64, |s, l| s.max(l.abs()));
    let threshold = 1e-12 * scale;

    let mut modes = Vec::new();
    let mut discarded = Vec::new();
    for idx in order {
        let lambda = eig.eigenvalues[idx];
        if lambda <= threshold {
            discarded.push(lambda);
            continue;
        }
        let y = eig.eigenvectors.column(idx);
        let mut phi = DVector::from_fn(n, |i, _| inv_sqrt_m[i] * y[i]);
        let peak = phi
            .iter()
            .fold(0.0_f64, |p, v| if v.abs() > p.abs() { *v } else { p });
        phi /= peak;
        let modal_mass: f64 = (0..n).map(|i| lumped_masses_kg[i] * phi[i] * phi[i]).sum();
        let modal_stiffness = (phi.transpose() * stiffness * &phi)[(0, 0)];
        let omega = lambda.sqrt();
        modes.push(Mode {
            mode: modes.len() + 1,
            angular_frequency_rad_per_s: omega,
            frequency_hz: omega / (2.0 * std::f64::consts::PI),
            modal_mass_kg: modal_mass,
            modal_stiffness_n_per_m: modal_stiffness,
            modal_damping_kg_per_s: 2.0 * damping_ratio * omega * modal_mass,
            shape: phi.iter().copied().collect(),
        });
    }
    Ok(ModalAnalysis {
        modes,
        discarded_eigenvalues: discarded,
    })
}
