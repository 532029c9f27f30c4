//! Discrete Lyapunov equation P = A P Aᵀ + Q for small state vectors, used for the exact
//! stationary covariance of the ZOH-discretised oscillator (MODEL.md §5).

use nalgebra::DMatrix;

use super::ModelError;

/// Solves P = A P Aᵀ + Q by vectorisation, (I − A ⊗ A) vec P = vec Q. Intended for n ≤ 4.
///
/// Fails with `Singular` when A has an eigenvalue on the unit circle (no stationary state).
pub fn solve_discrete_lyapunov(
    a: &DMatrix<f64>,
    q: &DMatrix<f64>,
) -> Result<DMatrix<f64>, ModelError> {
    let n = a.nrows();
    let kron = a.kronecker(a);
    let lhs = DMatrix::<f64>::identity(n * n, n * n) - kron;
    let rhs = DMatrix::from_column_slice(n * n, 1, q.as_slice());
    let sol = lhs.lu().solve(&rhs).ok_or(ModelError::Singular {
        what: "discrete Lyapunov operator",
    })?;
    let mut p = DMatrix::from_column_slice(n, n, sol.as_slice());
    let t = p.transpose();
    p = (&p + t) * 0.5;
    Ok(p)
}
