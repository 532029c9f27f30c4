//! Probability density evolution by cell-to-cell mapping (MODEL.md §8).
//!
//! A transition operator maps a density on the cells to the density one time step later;
//! its fixed point is the stationary response PDF. Two schemes:
//! - [`simple`]: the thesis' simple cell mapping (modified/implicit Euler, nearest centre),
//!   kept for reproducibility;
//! - [`moment`]: the exact zero-order-hold map with a conservative quadratic remap that keeps
//!   the first and second moments of every mapped point mass, so the scheme's mean and
//!   covariance follow the discrete Lyapunov recursion exactly on any grid.
//!
//! [`solver`] finds the fixed point (power iteration or restarted GMRES), reporting progress
//! and honouring cancellation every iteration.

pub mod grid;
pub mod moment;
pub mod simple;
pub mod solver;
pub mod stats;

/// A linear map of densities on `len()` cells that conserves total probability.
pub trait Transition: Sync {
    /// Number of cells.
    fn cells(&self) -> usize;
    /// `out = P p` (`out` is overwritten).
    fn apply(&self, p: &[f64], out: &mut [f64]);
    /// Bytes the operator holds (precomputed maps).
    fn bytes(&self) -> usize;
}

/// Quadratic moment-preserving weights for a point at offset `t` ∈ [−½, ½] from its nearest
/// node, on the nodes −1, 0, +1: they keep Σw = 1, Σw·d = t, Σw·d² = t² (the transpose of
/// quadratic Lagrange interpolation; the outer weights are slightly negative on one side).
#[inline]
pub fn quadratic_weights(t: f64) -> [f64; 3] {
    let t2 = t * t;
    [0.5 * (t2 - t), 1.0 - t2, 0.5 * (t2 + t)]
}
