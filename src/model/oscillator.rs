//! Linear single-degree-of-freedom oscillator m ü + c u̇ + k u = f: transfer function and exact
//! zero-order-hold (ZOH) discretisation (MODEL.md §5).

use nalgebra::{Matrix2, Vector2};
use serde::Serialize;

/// A linear oscillator: an SDOF, or the modal equation of one tower mode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Oscillator {
    pub mass_kg: f64,
    pub damping_kg_per_s: f64,
    pub stiffness_n_per_m: f64,
}

impl Oscillator {
    /// From mass, stiffness and damping ratio: c = 2ζ√(km).
    pub fn from_damping_ratio(mass_kg: f64, stiffness_n_per_m: f64, damping_ratio: f64) -> Self {
        Self {
            mass_kg,
            stiffness_n_per_m,
            damping_kg_per_s: 2.0 * damping_ratio * (stiffness_n_per_m * mass_kg).sqrt(),
        }
    }

    /// Undamped natural angular frequency ω₀ = √(k/m).
    pub fn natural_frequency_rad_per_s(&self) -> f64 {
        (self.stiffness_n_per_m / self.mass_kg).sqrt()
    }

    /// Damping ratio ζ = c/(2√(km)).
    pub fn damping_ratio(&self) -> f64 {
        self.damping_kg_per_s / (2.0 * (self.stiffness_n_per_m * self.mass_kg).sqrt())
    }

    /// |H(ω)|² = 1/((k − mω²)² + (cω)²), displacement per unit force.
    pub fn transfer_squared(&self, omega_rad_per_s: f64) -> f64 {
        let re = self.stiffness_n_per_m - self.mass_kg * omega_rad_per_s * omega_rad_per_s;
        let im = self.damping_kg_per_s * omega_rad_per_s;
        1.0 / (re * re + im * im)
    }

    /// Exact ZOH map of the state (u, u̇) over `time_step_s` for a force held constant in the step:
    /// s' = A s + B f, A = exp(A_c Δt), B = A_c⁻¹ (A − I) b_c.
    pub fn zoh_map(&self, time_step_s: f64) -> (Matrix2<f64>, Vector2<f64>) {
        let ac = Matrix2::new(
            0.0,
            1.0,
            -self.stiffness_n_per_m / self.mass_kg,
            -self.damping_kg_per_s / self.mass_kg,
        );
        let a = (ac * time_step_s).exp();
        let bc = Vector2::new(0.0, 1.0 / self.mass_kg);
        // A_c is invertible for k > 0, which validation guarantees.
        let ac_inv = ac.try_inverse().unwrap_or_else(Matrix2::zeros);
        let b = ac_inv * (a - Matrix2::identity()) * bc;
        (a, b)
    }
}
