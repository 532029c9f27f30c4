//! Morison's equation on a vertical circular cylinder and the Borgman linearisation of its drag.

use std::f64::consts::PI;

use super::kinematics::{transfer, wave_number_rad_per_m};
use crate::model::quadrature::gauss_legendre_pieces;

/// Coefficients of Morison's force per unit length on a cylinder of diameter D:
/// f = ρ C_M (πD²/4) u̇ + ½ ρ C_D D u_r |u_r|, u_r = u − ẋ (relative) or u.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Morison {
    pub density_kg_per_m3: f64,
    pub diameter_m: f64,
    /// C_M = 1 + C_a.
    pub inertia_coefficient: f64,
    pub drag_coefficient: f64,
}

/// Morison's equation per unit length with its coefficients precomputed: the one place the
/// force f = ρ C_M A u̇ + ½ ρ C_D D u_r |u_r| is written ([`Morison::force_per_m`] and every
/// time series of the wave load use it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MorisonPerLength {
    /// ρ C_M πD²/4.
    pub inertia_kg_per_m: f64,
    /// ½ ρ C_D D.
    pub drag_kg_per_m2: f64,
}

impl MorisonPerLength {
    /// The force per unit length, N/m, at relative flow velocity `u_rel` and flow acceleration
    /// `du`.
    #[inline]
    pub fn force_n_per_m(&self, u_rel: f64, du: f64) -> f64 {
        self.inertia_kg_per_m * du + self.drag_kg_per_m2 * u_rel * u_rel.abs()
    }
}

/// √(8/π): Borgman's equivalent linear coefficient of u|u| for a zero-mean Gaussian u, per σ_u.
pub const BORGMAN_FACTOR: f64 = 1.595_769_121_605_730_7;

impl Morison {
    /// Cross-section πD²/4, m².
    pub fn area_m2(&self) -> f64 {
        PI * self.diameter_m * self.diameter_m / 4.0
    }

    /// ρ C_M πD²/4, kg/m: the inertia force per unit length per unit acceleration.
    pub fn inertia_kg_per_m(&self) -> f64 {
        self.density_kg_per_m3 * self.inertia_coefficient * self.area_m2()
    }

    /// ½ ρ C_D D, kg/m²: the drag force per unit length per (m/s)².
    pub fn drag_kg_per_m2(&self) -> f64 {
        0.5 * self.density_kg_per_m3 * self.drag_coefficient * self.diameter_m
    }

    /// The force per unit length, N/m, at flow velocity `u` and acceleration `du` relative to a
    /// structure moving with velocity `structure_velocity` (0 for a fixed cylinder; the
    /// structure's added mass ρ C_a A ẍ belongs to its mass matrix).
    pub fn force_per_m(&self, u: f64, du: f64, structure_velocity: f64) -> f64 {
        self.per_length().force_n_per_m(u - structure_velocity, du)
    }

    /// The coefficients per unit length, computed once for a loop over time steps.
    pub fn per_length(&self) -> MorisonPerLength {
        MorisonPerLength {
            inertia_kg_per_m: self.inertia_kg_per_m(),
            drag_kg_per_m2: self.drag_kg_per_m2(),
        }
    }

    /// Borgman's linearised drag coefficient √(8/π) σ_u ½ρC_D D, kg/(m·s): the c minimising
    /// E[(u|u| − c u)²] over Gaussian u of standard deviation `sigma_u`, times ½ρC_D D.
    pub fn linearised_drag_kg_per_m_s(&self, sigma_u_m_per_s: f64) -> f64 {
        BORGMAN_FACTOR * sigma_u_m_per_s * self.drag_kg_per_m2()
    }
}

/// The inertia force on a rigid cylinder from the seabed to the still water level under a
/// regular wave of amplitude `amplitude_m`: the amplitude of ∫_{−d}^{0} ρ C_M A u̇ dz, N, by
/// Gauss–Legendre over `pieces` slices of the depth.
pub fn rigid_pile_inertia_amplitude_n(
    morison: &Morison,
    omega_rad_per_s: f64,
    amplitude_m: f64,
    depth_m: f64,
    pieces: usize,
) -> f64 {
    let n = pieces.max(1);
    let edges: Vec<f64> = (0..=n)
        .map(|i| -depth_m + depth_m * i as f64 / n as f64)
        .collect();
    let integral = gauss_legendre_pieces(edges, |z| {
        transfer(omega_rad_per_s, z, depth_m).acceleration_per_s2
    });
    morison.inertia_kg_per_m() * amplitude_m * integral
}

/// The same in closed form: ρ C_M A g a tanh(kd) (∫ ω² cosh(k(z+d))/sinh(kd) dz = ω²/k and
/// ω² = g k tanh(kd)).
pub fn rigid_pile_inertia_amplitude_closed_form_n(
    morison: &Morison,
    omega_rad_per_s: f64,
    amplitude_m: f64,
    depth_m: f64,
) -> f64 {
    let k = wave_number_rad_per_m(omega_rad_per_s, depth_m);
    morison.inertia_kg_per_m() * super::GRAVITY_M_PER_S2 * amplitude_m * (k * depth_m).tanh()
}
