//! Cell grids: centres spaced evenly from `min` to `max` inclusive (the thesis' `linspace`).

use serde::Serialize;

/// One axis of the state space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Axis {
    pub min: f64,
    pub max: f64,
    pub cells: usize,
}

impl Axis {
    pub fn new(min: f64, max: f64, cells: usize) -> Self {
        Self { min, max, cells }
    }

    /// Distance between neighbouring centres.
    pub fn spacing(&self) -> f64 {
        (self.max - self.min) / (self.cells.max(2) - 1) as f64
    }

    /// Centre of cell `i`.
    pub fn centre(&self, i: usize) -> f64 {
        self.min + self.spacing() * i as f64
    }

    pub fn centres(&self) -> Vec<f64> {
        (0..self.cells).map(|i| self.centre(i)).collect()
    }

    /// Continuous index of `value` (0 at `min`, cells − 1 at `max`).
    #[inline]
    pub fn position(&self, value: f64) -> f64 {
        (value - self.min) / self.spacing()
    }

    /// Nearest cell, clamped to the axis, rounding half to even as numpy's `rint`.
    #[inline]
    pub fn nearest(&self, value: f64) -> usize {
        clamp_index(self.position(value).round_ties_even(), self.cells)
    }
}

/// Clamps a rounded position to `[0, n)`.
#[inline]
pub fn clamp_index(position: f64, n: usize) -> usize {
    if position <= 0.0 {
        0
    } else if position >= (n - 1) as f64 {
        n - 1
    } else {
        position as usize
    }
}

/// A discrete distribution on an evenly spaced axis (force or noise cells).
#[derive(Debug, Clone, PartialEq)]
pub struct Distribution {
    pub axis: Axis,
    /// Probability of each cell, summing to 1.
    pub probabilities: Vec<f64>,
}

impl Distribution {
    /// Cell probabilities proportional to `density` at the centres, normalised.
    pub fn from_density(axis: Axis, density: impl Fn(f64) -> f64) -> Option<Self> {
        let mut probabilities: Vec<f64> = (0..axis.cells)
            .map(|i| density(axis.centre(i)).max(0.0))
            .collect();
        let total: f64 = probabilities.iter().sum();
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        probabilities.iter_mut().for_each(|p| *p /= total);
        Some(Self {
            axis,
            probabilities,
        })
    }

    pub fn mean(&self) -> f64 {
        self.probabilities
            .iter()
            .enumerate()
            .map(|(i, p)| p * self.axis.centre(i))
            .sum()
    }

    pub fn variance(&self) -> f64 {
        let m = self.mean();
        self.probabilities
            .iter()
            .enumerate()
            .map(|(i, p)| p * (self.axis.centre(i) - m).powi(2))
            .sum()
    }
}
