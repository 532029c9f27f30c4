//! How a stationary solve fails: shared by the Krylov kernels and the solvers above them.

/// Failures of a solve.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("cancelled")]
    Cancelled,
    #[error("the probability on the domain's frame reached {frame_fraction:.3e} of the interior at iteration {iteration} (limit {limit:e}): widen the grid")]
    OutOfDomain {
        frame_fraction: f64,
        limit: f64,
        iteration: usize,
    },
    #[error("the iteration diverged (non-finite values) at iteration {iteration}")]
    Diverged { iteration: usize },
}
