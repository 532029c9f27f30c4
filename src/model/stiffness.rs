//! Lateral stiffness matrices of the lumped tower (MODEL.md §1): beam finite elements condensed
//! to the DOFs, or the inverse of a given flexibility matrix.

use nalgebra::{DMatrix, DVector};

use super::tower::TowerParams;
use super::ModelError;

/// Euler–Bernoulli cubic Hermite element stiffness EI/L³·[[12, 6L, −12, 6L], …].
fn element_stiffness(ei: f64, l: f64) -> [[f64; 4]; 4] {
    let k = ei / l.powi(3);
    let l2 = l * l;
    [
        [12.0 * k, 6.0 * l * k, -12.0 * k, 6.0 * l * k],
        [6.0 * l * k, 4.0 * l2 * k, -6.0 * l * k, 2.0 * l2 * k],
        [-12.0 * k, -6.0 * l * k, 12.0 * k, -6.0 * l * k],
        [6.0 * l * k, 2.0 * l2 * k, -6.0 * l * k, 4.0 * l2 * k],
    ]
}

/// Flexibility at the DOF heights i·H/n of a clamped beam of `n_elements` Euler–Bernoulli
/// elements, section I taken at each element's mid-height.
///
/// `n_elements` must be a multiple of `n_dofs` so that every DOF sits on a node. The beam
/// stiffness (translation and rotation per free node) is factorised by Cholesky and solved for a
/// unit load at each DOF; the lateral entries at the DOFs form the flexibility matrix.
pub fn beam_flexibility(
    tower: &TowerParams,
    n_dofs: usize,
    n_elements: usize,
) -> Result<DMatrix<f64>, ModelError> {
    if n_dofs == 0 || n_elements % n_dofs != 0 {
        return Err(ModelError::InvalidParameter(format!(
            "{n_elements} elements cannot place {n_dofs} DOFs on nodes"
        )));
    }
    let l = tower.height_m / n_elements as f64;
    // Free DOFs: nodes 1..=n_elements, two each (w, θ); node 0 is clamped.
    let n_free = 2 * n_elements;
    let mut k = DMatrix::<f64>::zeros(n_free, n_free);
    for e in 0..n_elements {
        let z_mid = (e as f64 + 0.5) * l;
        let ei = tower.youngs_modulus_pa * tower.second_moment_m4(z_mid);
        let ke = element_stiffness(ei, l);
        // Global indices of the element's (w, θ) at node e and e + 1, shifted by the clamp.
        let idx = [
            2 * e as isize - 2,
            2 * e as isize - 1,
            2 * e as isize,
            2 * e as isize + 1,
        ];
        for (a, &ia) in idx.iter().enumerate() {
            if ia < 0 {
                continue;
            }
            for (b, &ib) in idx.iter().enumerate() {
                if ib < 0 {
                    continue;
                }
                k[(ia as usize, ib as usize)] += ke[a][b];
            }
        }
    }
    let chol = k.cholesky().ok_or(ModelError::NotPositiveDefinite {
        what: "beam stiffness matrix",
    })?;
    let step = n_elements / n_dofs;
    let w_index = |dof: usize| 2 * ((dof + 1) * step) - 2;
    let mut flex = DMatrix::<f64>::zeros(n_dofs, n_dofs);
    for j in 0..n_dofs {
        let mut rhs = DVector::<f64>::zeros(n_free);
        rhs[w_index(j)] = 1.0;
        let x = chol.solve(&rhs);
        for i in 0..n_dofs {
            flex[(i, j)] = x[w_index(i)];
        }
    }
    symmetrise(&mut flex);
    Ok(flex)
}

/// Stiffness K = f⁻¹ of a symmetric flexibility matrix, symmetrised against round-off.
///
/// No definiteness is required: the thesis' rounded table 11 has an indefinite inverse, which the
/// modal analysis detects and reports.
pub fn stiffness_from_flexibility(flex: &DMatrix<f64>) -> Result<DMatrix<f64>, ModelError> {
    let mut k = flex.clone().try_inverse().ok_or(ModelError::Singular {
        what: "flexibility matrix",
    })?;
    symmetrise(&mut k);
    Ok(k)
}

/// Converts rows of a flexibility table into a matrix.
pub fn flexibility_from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    DMatrix::from_fn(n, n, |i, j| rows[i][j])
}

fn symmetrise(m: &mut DMatrix<f64>) {
    let t = m.transpose();
    *m = (&*m + t) * 0.5;
}
