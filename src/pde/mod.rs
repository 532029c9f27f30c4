//! Probability density evolution by cell-to-cell mapping (MODEL.md §8).
//!
//! A transition operator maps a density on the cells to the density one time step later;
//! its fixed point is the stationary response PDF. Two schemes:
//! - [`simple`]: the thesis' simple cell mapping (modified/implicit Euler, nearest centre),
//!   kept for reproducibility;
//! - [`moment`]: the exact zero-order-hold map with a conservative six-point remap that keeps
//!   the first five moments of every mapped point mass, so the scheme's mean and
//!   covariance follow the discrete Lyapunov recursion exactly on any grid.
//!
//! [`solver`] finds the fixed point (power iteration or restarted GMRES), reporting progress
//! and honouring cancellation every iteration.

pub mod engine;
pub mod error;
pub mod four_d;
pub mod grid;
pub mod krylov;
pub mod moment;
pub mod multilevel;
pub mod progress;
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

/// Moment-preserving weights of a point mass at continuous grid position `position` on the six
/// nodes ⌊position⌋ − 2 … ⌊position⌋ + 3: the transpose of six-point Lagrange interpolation.
/// They keep Σw·dᵏ = tᵏ for k = 0 … 5, so every remap preserves the mass, mean, variance and
/// the third to fifth moments of each point mass, and they vary continuously with the position.
/// Measured on the SDOF and tower cases (MODEL.md §8), against the exact Gaussian stationary
/// density: the three-point quadratic remap (moments 0–2, discontinuous at half-cells) left an
/// odd–even oscillation of 1.7 % of the peak; four-point Catmull–Rom (moments 0–2, C¹) removed
/// it but its fourth-moment error accumulates over the ~500 remaps of a lightly damped tower's
/// relaxation time (2.5 % of the peak and −3e-3 negative probability on a 41² grid); six points
/// leave 0.2 % and −6e-8 there. The outer weights are slightly negative. Returns the first node
/// and the weights.
/// Number of nodes a remapped point mass spreads over, per axis.
pub const REMAP_NODES: usize = 6;

#[inline]
pub fn remap_weights(position: f64) -> (i64, [f64; REMAP_NODES]) {
    // ⌊position⌋ without a libm call (baseline x86-64 has no rounding instruction).
    let truncated = position as i64;
    let floor = if (truncated as f64) > position {
        truncated - 1
    } else {
        truncated
    };
    let t = position - floor as f64;
    // Lagrange basis on the nodes −2 … 3 at t: w_k = Π_{j≠k}(t − d_j) / Π_{j≠k}(d_k − d_j), by
    // prefix and suffix products.
    let d = [t + 2.0, t + 1.0, t, t - 1.0, t - 2.0, t - 3.0];
    const INV_DENOM: [f64; REMAP_NODES] = [
        -1.0 / 120.0,
        1.0 / 24.0,
        -1.0 / 12.0,
        1.0 / 12.0,
        -1.0 / 24.0,
        1.0 / 120.0,
    ];
    let p1 = d[0];
    let p2 = p1 * d[1];
    let p3 = p2 * d[2];
    let p4 = p3 * d[3];
    let p5 = p4 * d[4];
    let s4 = d[5];
    let s3 = s4 * d[4];
    let s2 = s3 * d[3];
    let s1 = s2 * d[2];
    let s0 = s1 * d[1];
    (
        floor - 2,
        [
            s0 * INV_DENOM[0],
            p1 * s1 * INV_DENOM[1],
            p2 * s2 * INV_DENOM[2],
            p3 * s3 * INV_DENOM[3],
            p4 * s4 * INV_DENOM[4],
            p5 * INV_DENOM[5],
        ],
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn remap_weights_keep_five_moments_and_are_continuous() {
        // The weight a given node receives, as a function of the position.
        let weight = |node: i64, position: f64| {
            let (first, w) = super::remap_weights(position);
            let d = node - first;
            if (0..super::REMAP_NODES as i64).contains(&d) {
                w[d as usize]
            } else {
                0.0
            }
        };
        for k in 0..=2000 {
            let position = -3.0 + 0.003 * k as f64;
            let (first, w) = super::remap_weights(position);
            for k in 0..=5 {
                // Moments about the point itself: Σw (node − position)^k = δ_k0.
                let m: f64 = w
                    .iter()
                    .enumerate()
                    .map(|(d, wd)| wd * ((first + d as i64) as f64 - position).powi(k))
                    .sum();
                let want = if k == 0 { 1.0 } else { 0.0 };
                assert!((m - want).abs() < 1e-11, "k {k} at {position}: {m}");
            }
            // Continuous: across a step of 1e-6 (over integers too) no node's weight jumps.
            for node in first - 1..=first + super::REMAP_NODES as i64 {
                let jump = (weight(node, position + 1e-6) - weight(node, position)).abs();
                assert!(jump < 1e-5, "node {node} at {position}: {jump}");
            }
        }
        for integer in [-2.0, 0.0, 1.0, 7.0] {
            for node in -6..=12 {
                let jump = (weight(node, integer - 1e-9) - weight(node, integer)).abs();
                assert!(jump < 1e-7, "node {node} at {integer}: {jump}");
            }
        }
    }
}
