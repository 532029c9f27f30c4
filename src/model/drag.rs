//! Quadratic drag along the tower projected on one mode (MODEL.md §7):
//! R = Â v² + B̂ v + Ĉ for Gaussian turbulence v ~ N(0, σ_v²).

use serde::Serialize;

use super::law::{normal_cdf, normal_interval, normal_pdf, Law};
use super::quadrature::GAUSS_LEGENDRE_8;
use super::tower::LumpedTower;

/// Aerodynamic parameters of the drag load.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DragParams {
    pub v_ref_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    pub drag_coefficient: f64,
    pub air_density_kg_per_m3: f64,
    pub shear_exponent: f64,
    pub z_ref_m: f64,
}

/// The modal drag force R = a v² + b v + c (N) and its distribution for v ~ N(0, σ_v²).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ModalDrag {
    pub a: f64,
    pub b: f64,
    pub c: f64,
    pub sigma_v_m_per_s: f64,
}

impl ModalDrag {
    /// Â = Σφ_i a_i, B̂ = Σφ_i 2a_i V_ref p_i, Ĉ = Σφ_i a_i V_ref² p_i², a_i = ½ρC_D d_i dz_i,
    /// p_i = (z_i/z_ref)^α, d_i the outer diameter and dz_i the lumped segment length at DOF i.
    pub fn project(tower: &LumpedTower, shape: &[f64], params: &DragParams) -> Self {
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        let dofs = tower
            .heights_m
            .iter()
            .zip(&tower.outer_diameters_m)
            .zip(&tower.segment_lengths_m)
            .zip(shape);
        for (((z, d), dz), phi) in dofs {
            let ai = 0.5 * params.air_density_kg_per_m3 * params.drag_coefficient * d * dz;
            let p = (z / params.z_ref_m).powf(params.shear_exponent);
            a += phi * ai;
            b += phi * 2.0 * ai * params.v_ref_m_per_s * p;
            c += phi * ai * params.v_ref_m_per_s.powi(2) * p * p;
        }
        Self {
            a,
            b,
            c,
            sigma_v_m_per_s: params.sigma_v_m_per_s,
        }
    }

    /// Extreme value r_c = Ĉ − B̂²/(4Â): the minimum of R when Â > 0, its maximum when Â < 0.
    pub fn critical_force_n(&self) -> f64 {
        if self.a == 0.0 {
            return if self.b == 0.0 { self.c } else { f64::NAN };
        }
        self.c - self.b * self.b / (4.0 * self.a)
    }

    /// E[R] = Â σ_v² + Ĉ.
    pub fn mean_n(&self) -> f64 {
        self.a * self.sigma_v_m_per_s.powi(2) + self.c
    }

    /// Standard deviation: Var R = 2Â²σ⁴ + B̂²σ² (v², v uncorrelated for a centred Gaussian).
    pub fn std_n(&self) -> f64 {
        let s2 = self.sigma_v_m_per_s.powi(2);
        (2.0 * self.a * self.a * s2 * s2 + self.b * self.b * s2).sqrt()
    }

    /// The two roots v₁ ≤ v₂ of Â v² + B̂ v + Ĉ = r, where they exist.
    fn roots(&self, r: f64) -> Option<(f64, f64)> {
        let disc = self.b * self.b - 4.0 * self.a * (self.c - r);
        if disc < 0.0 {
            return None;
        }
        let s = disc.sqrt();
        let v1 = (-self.b - s) / (2.0 * self.a);
        let v2 = (-self.b + s) / (2.0 * self.a);
        Some((v1.min(v2), v1.max(v2)))
    }

    /// P(R ≤ r), exact from Φ at the roots.
    pub fn cdf(&self, r: f64) -> f64 {
        let s = self.sigma_v_m_per_s;
        if self.a == 0.0 {
            // Linear: R = B̂ v + Ĉ is Gaussian (B̂ ≠ 0 is checked by the caller's range).
            let z = (r - self.c) / (self.b.abs() * s);
            return normal_cdf(z);
        }
        match self.roots(r) {
            None => {
                if self.a > 0.0 {
                    0.0
                } else {
                    1.0
                }
            }
            Some((lo, hi)) => {
                let inside = normal_cdf(hi / s) - normal_cdf(lo / s);
                if self.a > 0.0 {
                    inside
                } else {
                    1.0 - inside
                }
            }
        }
    }

    /// Density f_R(r) = Σ f_v(v_i)/|B̂ + 2Âv_i| over the two roots (eq. 111); zero outside the
    /// valid domain, infinite (integrably) at r_c.
    pub fn pdf(&self, r: f64) -> f64 {
        let s = self.sigma_v_m_per_s;
        if self.a == 0.0 {
            return normal_pdf(r, self.c, self.b.abs() * s);
        }
        match self.roots(r) {
            None => 0.0,
            Some((v1, v2)) => {
                let d = (self.b * self.b - 4.0 * self.a * (self.c - r)).sqrt();
                (normal_pdf(v1, 0.0, s) + normal_pdf(v2, 0.0, s)) / d
            }
        }
    }

    /// The range of R for v within ±`n_std` σ_v, starting at r_c on the bounded side.
    pub fn support(&self, n_std: f64) -> (f64, f64) {
        let v = n_std * self.sigma_v_m_per_s;
        let r = |v: f64| self.a * v * v + self.b * v + self.c;
        let (lo, hi) = (r(-v).min(r(v)), r(-v).max(r(v)));
        if self.a > 0.0 {
            (
                self.critical_force_n().max(lo.min(self.critical_force_n())),
                hi,
            )
        } else if self.a < 0.0 {
            (
                lo,
                self.critical_force_n().min(hi.max(self.critical_force_n())),
            )
        } else {
            (lo, hi)
        }
    }

    /// Cell-averaged densities on `n_cells` equal cells spanning [lower, upper]: the exact
    /// probability of each cell divided by its width. Unlike point values this stays finite at
    /// r_c and integrates to exactly the probability the range holds. Returns cell centres,
    /// densities and that probability.
    pub fn cell_densities(
        &self,
        lower_n: f64,
        upper_n: f64,
        n_cells: usize,
    ) -> (Vec<f64>, Vec<f64>, f64) {
        let width = (upper_n - lower_n) / n_cells as f64;
        let mut centres = Vec::with_capacity(n_cells);
        let mut densities = Vec::with_capacity(n_cells);
        let mut previous = self.cdf(lower_n);
        let first = previous;
        for i in 0..n_cells {
            let edge = lower_n + (i + 1) as f64 * width;
            let next = self.cdf(edge);
            centres.push(lower_n + (i as f64 + 0.5) * width);
            densities.push((next - previous).max(0.0) / width);
            previous = next;
        }
        (centres, densities, previous - first)
    }
}

impl ModalDrag {
    /// The v-intervals (at most two) where a < R(v) ≤ b.
    fn preimage(&self, a: f64, b: f64) -> Vec<(f64, f64)> {
        if self.a == 0.0 {
            // R = B̂ v + Ĉ, monotone.
            let (va, vb) = ((a - self.c) / self.b, (b - self.c) / self.b);
            return vec![(va.min(vb), va.max(vb))];
        }
        let rc = self.critical_force_n();
        let centre = -self.b / (2.0 * self.a);
        // |R − r_c| = |Â| (v − v*)²: the interval of |R − r_c| that [a, b] covers.
        let (da, db) = if self.a > 0.0 {
            ((a - rc).max(0.0), (b - rc).max(0.0))
        } else {
            ((rc - b).max(0.0), (rc - a).max(0.0))
        };
        if db <= da {
            return Vec::new();
        }
        let (sa, sb) = ((da / self.a.abs()).sqrt(), (db / self.a.abs()).sqrt());
        if sa == 0.0 {
            vec![(centre - sb, centre + sb)]
        } else {
            vec![(centre - sb, centre - sa), (centre + sa, centre + sb)]
        }
    }
}

impl Law for ModalDrag {
    fn cdf(&self, y: f64) -> f64 {
        ModalDrag::cdf(self, y)
    }
    fn survival(&self, y: f64) -> f64 {
        // Above the largest value reachable on the bounded side, or in the unbounded tail.
        let s = self.sigma_v_m_per_s;
        self.preimage(y, f64::INFINITY)
            .iter()
            .map(|(lo, hi)| normal_interval(lo / s, hi / s))
            .sum()
    }
    fn partial_moments(&self, a: f64, b: f64, c: f64) -> [f64; 3] {
        let s = self.sigma_v_m_per_s;
        let mut m = [0.0; 3];
        for (lo, hi) in self.preimage(a, b) {
            // Clip to ±40σ_v: beyond, the Gaussian weight is below 1e-340.
            let (lo, hi) = (lo.max(-40.0 * s), hi.min(40.0 * s));
            if lo >= hi {
                continue;
            }
            m[0] += normal_interval(lo / s, hi / s);
            // Split long intervals so 8-point Gauss–Legendre stays exact to rounding.
            let pieces = ((hi - lo) / (0.25 * s)).ceil().clamp(1.0, 400.0) as usize;
            let width = (hi - lo) / pieces as f64;
            for k in 0..pieces {
                let (p0, p1) = (lo + k as f64 * width, lo + (k + 1) as f64 * width);
                let (mid, half) = (0.5 * (p0 + p1), 0.5 * (p1 - p0));
                for (x, w) in GAUSS_LEGENDRE_8 {
                    let v = mid + half * x;
                    let weight = w * half * normal_pdf(v, 0.0, s);
                    let d = self.a * v * v + self.b * v + self.c - c;
                    m[1] += weight * d;
                    m[2] += weight * d * d;
                }
            }
        }
        m
    }
    fn mean(&self) -> f64 {
        self.mean_n()
    }
    fn variance(&self) -> f64 {
        self.std_n().powi(2)
    }
}
