//! The PDE solvers' view of the [`Observer`]: stages before the iteration, and each
//! iteration's residual turned into the fraction of the way, on a log scale, from the first
//! residual to the tolerance.

use std::cell::Cell;

use crate::observe::Observer;

/// Progress of an iterative solve, reported to an observer.
pub struct Iterations<'a> {
    observer: &'a dyn Observer,
    tolerance: f64,
    first: Cell<f64>,
}

impl<'a> Iterations<'a> {
    /// Reports to `observer`; a residual of `tolerance` is the end of the iteration.
    pub fn new(observer: &'a dyn Observer, tolerance: f64) -> Self {
        Self {
            observer,
            tolerance,
            first: Cell::new(f64::NAN),
        }
    }

    /// A stage of the work before or after the iteration (fraction of the whole, 0–1).
    pub fn stage(&self, fraction: f64, message: &str) {
        self.observer.report(fraction, message);
    }

    /// After an operator application, with the current residual estimate: 10 % to 95 % of the
    /// whole as ln(r₀/r) / ln(r₀/tolerance).
    pub fn iteration(&self, iteration: usize, residual: f64) {
        if self.first.get().is_nan() && residual.is_finite() && residual > 0.0 {
            self.first.set(residual);
        }
        let r0 = self.first.get();
        let fraction = if residual > 0.0 && r0 > self.tolerance {
            ((r0 / residual).ln() / (r0 / self.tolerance).ln()).clamp(0.0, 0.99)
        } else {
            0.0
        };
        self.observer.report(
            0.1 + 0.85 * fraction,
            &format!("iteration {iteration}, residual {residual:.2e}"),
        );
    }

    /// A transient's step `step` of `last`: 10 % to 95 % of the whole in proportion.
    pub fn step(&self, step: usize, last: usize) {
        self.observer.report(
            0.1 + 0.85 * step as f64 / last.max(1) as f64,
            &format!("step {step} of {last}"),
        );
    }

    /// Whether the observer asks to stop.
    pub fn cancelled(&self) -> bool {
        self.observer.is_cancelled()
    }
}
