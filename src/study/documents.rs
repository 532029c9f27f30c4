//! Result-document parts shared by `analytic`, `pde` and `monte-carlo` (API.md).

use serde::Serialize;
use utoipa::ToSchema;

/// A displacement density on a grid.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct DisplacementPdf {
    pub x_m: Vec<f64>,
    /// 1/m.
    pub density: Vec<f64>,
}

/// A velocity density on a grid.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct VelocityPdf {
    pub v_m_per_s: Vec<f64>,
    /// s/m.
    pub density: Vec<f64>,
}

/// Displacement of the tower top (or SDOF), mean included.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Displacement {
    pub mean_m: f64,
    pub std_m: f64,
    pub pdf: DisplacementPdf,
}

/// Velocity of the tower top (or SDOF).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Velocity {
    pub mean_m_per_s: f64,
    pub std_m_per_s: f64,
    pub pdf: VelocityPdf,
}

/// Joint density of (x, v): `density[i][j]` at (`x_m[i]`, `v_m_per_s[j]`), one row per x.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct JointPdf {
    pub x_m: Vec<f64>,
    pub v_m_per_s: Vec<f64>,
    /// 1/(m²/s).
    pub density: Vec<Vec<f64>>,
}

/// `n` points evenly spaced from `lower` to `upper` inclusive (numpy's `linspace`).
pub fn linspace(lower: f64, upper: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![0.5 * (lower + upper)],
        _ => (0..n)
            .map(|i| lower + (upper - lower) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}
