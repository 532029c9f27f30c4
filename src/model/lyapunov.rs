//! Discrete Lyapunov equation P = A P Aᵀ + Q for small state vectors, used for the exact
//! stationary covariance of the ZOH-discretised oscillator (MODEL.md §5).

use nalgebra::{DMatrix, Matrix2, Vector2};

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

/// A force sampled every step, as the discrete-time Lyapunov equation sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SampledForce {
    /// A new independent sample every step.
    White { variance: f64 },
    /// F' = φF + Z, Var Z = `noise_variance`; the step to the next sample uses F'.
    Ar1 { phi: f64, noise_variance: f64 },
}

/// The sampled state's one-step recursion s' = Φ s + g Z: (x, ẋ) with Φ = A, g = B for white
/// forcing; the augmented (x, ẋ, F) with Φ = [[A, φB], [0, φ]], g = [B; 1] for AR(1) forcing
/// (F' = φF + Z, the step using F').
struct Recursion {
    phi: DMatrix<f64>,
    g: nalgebra::DVector<f64>,
    noise_variance: f64,
    /// E Z over the force mean: 1 for white forcing, 1 − φ for AR(1).
    noise_mean_per_force: f64,
}

impl Recursion {
    /// g gᵀ Var Z.
    fn noise_covariance(&self) -> DMatrix<f64> {
        &self.g * self.g.transpose() * self.noise_variance
    }

    fn new(a: &Matrix2<f64>, b: &Vector2<f64>, force: SampledForce) -> Self {
        match force {
            SampledForce::White { variance } => Self {
                phi: DMatrix::from_fn(2, 2, |i, j| a[(i, j)]),
                g: nalgebra::DVector::from_vec(vec![b[0], b[1]]),
                noise_variance: variance,
                noise_mean_per_force: 1.0,
            },
            SampledForce::Ar1 {
                phi,
                noise_variance,
            } => {
                let mut big = DMatrix::<f64>::zeros(3, 3);
                for i in 0..2 {
                    for j in 0..2 {
                        big[(i, j)] = a[(i, j)];
                    }
                    big[(i, 2)] = phi * b[i];
                }
                big[(2, 2)] = phi;
                Self {
                    phi: big,
                    g: nalgebra::DVector::from_vec(vec![b[0], b[1], 1.0]),
                    noise_variance,
                    noise_mean_per_force: 1.0 - phi,
                }
            }
        }
    }
}

/// Stationary covariance of the ZOH-sampled state s' = A s + B F: of (x, ẋ) for white forcing,
/// of (x, ẋ, F) for AR(1) forcing, where x' = [[A, φB], [0, φ]] x + [B; 1] Z (MODEL.md §5, §8).
pub fn zoh_stationary_covariance(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    force: SampledForce,
) -> Result<DMatrix<f64>, ModelError> {
    let r = Recursion::new(a, b, force);
    solve_discrete_lyapunov(&r.phi, &r.noise_covariance())
}

/// The exact mean and covariance of the ZOH-sampled state at every step 0, 1, …, `last` from a
/// start of mean `mean0` and covariance `cov0`, handed to `visit(step, mean, cov)` one step at a
/// time: (x, ẋ) for white forcing of mean `mean_force`, (x, ẋ, F) for AR(1) forcing
/// (F' = φF + Z, Z of mean (1 − φ)·`mean_force`, the step using F', as
/// [`zoh_stationary_covariance`]).
#[allow(clippy::too_many_arguments)]
pub fn transient_path(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    force: SampledForce,
    mean_force: f64,
    mean0: &[f64],
    cov0: &DMatrix<f64>,
    last: usize,
    mut visit: impl FnMut(usize, &[f64], &DMatrix<f64>),
) {
    let r = Recursion::new(a, b, force);
    let (phi_m, gv) = (&r.phi, &r.g);
    let noise_mean = r.noise_mean_per_force * mean_force;
    let q = r.noise_covariance();
    let mut m = nalgebra::DVector::from_column_slice(mean0);
    let mut c = cov0.clone();
    visit(0, m.as_slice(), &c);
    for step in 1..=last {
        m = phi_m * &m + gv * noise_mean;
        c = phi_m * &c * phi_m.transpose() + &q;
        visit(step, m.as_slice(), &c);
    }
}
