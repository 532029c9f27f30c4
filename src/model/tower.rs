//! Tapered tubular tower and its lumped-mass discretisation (MODEL.md §1).

use serde::Serialize;

/// Geometry, material and top mass of a clamped tapered steel tube.
///
/// Diameter and wall thickness vary linearly from base to top. All values SI.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TowerParams {
    pub height_m: f64,
    pub base_outer_diameter_m: f64,
    pub top_outer_diameter_m: f64,
    pub base_wall_thickness_m: f64,
    pub top_wall_thickness_m: f64,
    pub youngs_modulus_pa: f64,
    /// Kept for completeness (Timoshenko models); the Euler–Bernoulli route does not use it.
    pub shear_modulus_pa: f64,
    pub density_kg_per_m3: f64,
    pub rotor_mass_kg: f64,
    pub nacelle_mass_kg: f64,
    pub damping_ratio: f64,
    pub hub_height_m: f64,
}

impl TowerParams {
    /// Outer diameter at height `z_m`.
    pub fn outer_diameter_m(&self, z_m: f64) -> f64 {
        let s = z_m / self.height_m;
        self.base_outer_diameter_m + (self.top_outer_diameter_m - self.base_outer_diameter_m) * s
    }

    /// Wall thickness at height `z_m`.
    pub fn wall_thickness_m(&self, z_m: f64) -> f64 {
        let s = z_m / self.height_m;
        self.base_wall_thickness_m + (self.top_wall_thickness_m - self.base_wall_thickness_m) * s
    }

    /// Cross-section area π/4·(D² − (D − 2t)²) = π(Dt − t²) at `z_m`.
    pub fn area_m2(&self, z_m: f64) -> f64 {
        let d = self.outer_diameter_m(z_m);
        let t = self.wall_thickness_m(z_m);
        std::f64::consts::PI * (d * t - t * t)
    }

    /// Second moment of area π/64·(D⁴ − (D − 2t)⁴) at `z_m`.
    pub fn second_moment_m4(&self, z_m: f64) -> f64 {
        let d = self.outer_diameter_m(z_m);
        let di = d - 2.0 * self.wall_thickness_m(z_m);
        std::f64::consts::PI / 64.0 * (d.powi(4) - di.powi(4))
    }

    /// Tube volume between heights `a` and `b`. The area is quadratic in z, so Simpson's rule
    /// is exact (MODEL.md §1).
    pub fn volume_m3(&self, a_m: f64, b_m: f64) -> f64 {
        (b_m - a_m) / 6.0
            * (self.area_m2(a_m) + 4.0 * self.area_m2(0.5 * (a_m + b_m)) + self.area_m2(b_m))
    }

    /// Rotor plus nacelle mass, lumped at the top DOF.
    pub fn top_mass_kg(&self) -> f64 {
        self.rotor_mass_kg + self.nacelle_mass_kg
    }

    /// Discretises into `n_dofs` equally spaced lateral DOFs z_i = i·H/n.
    pub fn discretise(&self, n_dofs: usize) -> LumpedTower {
        let h = self.height_m / n_dofs as f64;
        let mut heights_m = Vec::with_capacity(n_dofs);
        let mut segment_lengths_m = Vec::with_capacity(n_dofs);
        let mut lumped_masses_kg = Vec::with_capacity(n_dofs);
        let mut outer_diameters_m = Vec::with_capacity(n_dofs);
        for i in 1..=n_dofs {
            let z = i as f64 * h;
            // DOF 1 takes the base half-segment, the top DOF ends at H (MODEL.md §1).
            let lower = if i == 1 { 0.0 } else { z - 0.5 * h };
            let upper = if i == n_dofs {
                self.height_m
            } else {
                z + 0.5 * h
            };
            let mut mass = self.density_kg_per_m3 * self.volume_m3(lower, upper);
            if i == n_dofs {
                mass += self.top_mass_kg();
            }
            heights_m.push(z);
            segment_lengths_m.push(upper - lower);
            lumped_masses_kg.push(mass);
            outer_diameters_m.push(self.outer_diameter_m(z));
        }
        LumpedTower {
            heights_m,
            segment_lengths_m,
            lumped_masses_kg,
            outer_diameters_m,
        }
    }
}

/// The lumped-mass model: one lateral DOF per height, bottom to top.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedTower {
    pub heights_m: Vec<f64>,
    /// Length of the tower segment lumped into each DOF (dz of thesis table 2).
    pub segment_lengths_m: Vec<f64>,
    pub lumped_masses_kg: Vec<f64>,
    /// Outer diameter at each DOF height.
    pub outer_diameters_m: Vec<f64>,
}

impl LumpedTower {
    pub fn n_dofs(&self) -> usize {
        self.heights_m.len()
    }
}
