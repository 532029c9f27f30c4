//! Univariate force laws as the PDE discretises them: the CDF, the partial moments over an
//! interval and the exact mean and variance. Implemented for the Gaussian (white noise, AR(1)
//! innovations, thrust), the tabulated `force_pdf` and the modal drag force.

use std::f64::consts::{PI, SQRT_2};

/// A probability law on the real line.
pub trait Law {
    /// P(Y ≤ y).
    fn cdf(&self, y: f64) -> f64;
    /// P(Y > y), accurate in the upper tail.
    fn survival(&self, y: f64) -> f64 {
        1.0 - self.cdf(y)
    }
    /// [∫ dF, ∫ (y − c) dF, ∫ (y − c)² dF] over a < y ≤ b.
    fn partial_moments(&self, a: f64, b: f64, c: f64) -> [f64; 3];
    fn mean(&self) -> f64;
    fn variance(&self) -> f64;
    /// A value with P(Y ≤ y) = u, for 0 < u < 1 (bisection on the CDF unless overridden).
    fn quantile(&self, u: f64) -> f64 {
        let (m, s) = (self.mean(), self.variance().sqrt().max(f64::MIN_POSITIVE));
        let (mut lo, mut hi) = (m - s, m + s);
        let mut k = 0;
        while self.cdf(lo) > u && k < 200 {
            lo = m - (m - lo) * 2.0;
            k += 1;
        }
        while self.cdf(hi) < u && k < 400 {
            hi = m + (hi - m) * 2.0;
            k += 1;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.cdf(mid) < u {
                lo = mid;
            } else {
                hi = mid;
            }
            if hi - lo <= 1e-12 * (lo.abs() + hi.abs()).max(s * 1e-6) {
                break;
            }
        }
        0.5 * (lo + hi)
    }
}

/// Standard normal CDF Φ(x), accurate in the lower tail (Φ(−z) is the upper tail Q(z)).
pub fn normal_cdf(x: f64) -> f64 {
    0.5 * libm::erfc(-x / SQRT_2)
}

/// Normal density N(mean, std²) at x (zero at ±∞).
pub fn normal_pdf(x: f64, mean: f64, std: f64) -> f64 {
    let z = (x - mean) / std;
    (-0.5 * z * z).exp() / (std * (2.0 * PI).sqrt())
}

/// P(za < Z ≤ zb) for a standard normal, without cancellation in either tail.
pub fn normal_interval(za: f64, zb: f64) -> f64 {
    if za >= zb {
        0.0
    } else if za >= 0.0 {
        normal_cdf(-za) - normal_cdf(-zb)
    } else if zb <= 0.0 {
        normal_cdf(zb) - normal_cdf(za)
    } else {
        1.0 - normal_cdf(-zb) - normal_cdf(za)
    }
}

/// N(mean, std²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gaussian {
    pub mean: f64,
    pub std: f64,
}

impl Law for Gaussian {
    fn cdf(&self, y: f64) -> f64 {
        normal_cdf((y - self.mean) / self.std)
    }
    fn survival(&self, y: f64) -> f64 {
        normal_cdf((self.mean - y) / self.std)
    }
    fn partial_moments(&self, a: f64, b: f64, c: f64) -> [f64; 3] {
        let (za, zb) = ((a - self.mean) / self.std, (b - self.mean) / self.std);
        let (pa, pb) = (normal_pdf(za, 0.0, 1.0), normal_pdf(zb, 0.0, 1.0));
        let j0 = normal_interval(za, zb);
        let j1 = pa - pb;
        let za_pa = if za.is_finite() { za * pa } else { 0.0 };
        let zb_pb = if zb.is_finite() { zb * pb } else { 0.0 };
        let j2 = j0 + za_pa - zb_pb;
        let (s, d) = (self.std, self.mean - c);
        [
            j0,
            s * j1 + d * j0,
            s * s * j2 + 2.0 * s * d * j1 + d * d * j0,
        ]
    }
    fn mean(&self) -> f64 {
        self.mean
    }
    fn variance(&self) -> f64 {
        self.std * self.std
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::drag::ModalDrag;
    use crate::model::tabulated::TabulatedPdf;

    /// Partial moments over a partition sum to the full moments, for every law.
    fn check(law: &dyn Law, edges: &[f64]) {
        let c = law.mean();
        let mut total = [0.0; 3];
        for w in edges.windows(2) {
            let m = law.partial_moments(w[0], w[1], c);
            for k in 0..3 {
                total[k] += m[k];
            }
        }
        assert!((total[0] - 1.0).abs() < 1e-9, "mass {}", total[0]);
        assert!(
            total[1].abs() < 1e-8 * law.variance().sqrt(),
            "mean {}",
            total[1]
        );
        assert!(
            (total[2] / law.variance() - 1.0).abs() < 1e-8,
            "variance {} vs {}",
            total[2],
            law.variance()
        );
    }

    #[test]
    fn partial_moments_add_up_to_the_exact_moments() {
        let g = Gaussian {
            mean: 30.0,
            std: 5.0,
        };
        let mut edges = vec![f64::NEG_INFINITY];
        edges.extend((0..=40).map(|i| 5.0 + 1.3 * i as f64));
        edges.push(f64::INFINITY);
        check(&g, &edges);
        let t = TabulatedPdf::new(&[0.0, 1.0, 4.0], &[0.0, 2.0, 0.5]).unwrap();
        let e: Vec<f64> = (0..=17).map(|i| -0.3 + 0.27 * i as f64).collect();
        check(&t, &e);
        let drag = ModalDrag {
            a: 25.01,
            b: 190.29,
            c: 362.77,
            sigma_v_m_per_s: 1.204,
        };
        let rc = drag.critical_force_n();
        let e: Vec<f64> = (0..=300).map(|i| rc - 3.0 + 7.3 * i as f64).collect();
        let mut e = e;
        e.push(f64::INFINITY);
        check(&drag, &e);
        // The bounded-above case (Â < 0).
        let neg = ModalDrag { a: -25.01, ..drag };
        let rc = neg.critical_force_n();
        let mut e = vec![f64::NEG_INFINITY];
        e.extend((0..=300).map(|i| rc + 3.0 - 7.3 * (300 - i) as f64));
        check(&neg, &e);
        // Quantiles invert the CDF.
        for law in [&g as &dyn Law, &t, &drag] {
            for u in [1e-6, 0.3, 0.999999] {
                let y = law.quantile(u);
                assert!(
                    (law.cdf(y) - u).abs() < 1e-9 * u.max(1e-3),
                    "{u}: {}",
                    law.cdf(y)
                );
            }
        }
        // Published standard normal quantiles: z(0.975) = 1.959963985, z(1e-7) = −5.199337582.
        assert!((g.quantile(0.975) - (g.mean + 1.959963985 * g.std)).abs() < 1e-8 * g.std);
        assert!((g.quantile(1e-7) - (g.mean - 5.199337582 * g.std)).abs() < 1e-8 * g.std);
    }

    /// The upper tail without cancellation: the Gaussian's Q(z) against published values, and
    /// the trait's default (1 − F) on a tabulated density against its area by hand.
    #[test]
    fn survival_is_the_upper_tail() {
        let g = Gaussian {
            mean: 30.0,
            std: 5.0,
        };
        // Standard normal Q(6) = 9.865876450377e-10, Q(−1) = 0.8413447460685429.
        assert!((g.survival(60.0) / 9.865876450377e-10 - 1.0).abs() < 1e-9);
        assert!((g.survival(25.0) - 0.8413447460685429).abs() < 1e-14);
        // Piecewise linear through (0, 0), (1, 2), (4, 0.5): area 1 + 3.75, 3.75 of it above 1.
        let t = TabulatedPdf::new(&[0.0, 1.0, 4.0], &[0.0, 2.0, 0.5]).unwrap();
        assert!((t.survival(1.0) - 3.75 / 4.75).abs() < 1e-12);
    }

    /// A Gaussian's partial moments about a centre other than its mean, on a finite interval,
    /// against Simpson's rule on its density (the check above takes c = mean, where the
    /// cross terms vanish).
    #[test]
    fn gaussian_partial_moments_about_any_centre_match_quadrature() {
        let g = Gaussian {
            mean: 30.0,
            std: 5.0,
        };
        let (a, b, c) = (25.0, 41.0, 22.0);
        let n = 4000;
        let h = (b - a) / n as f64;
        let mut want = [0.0; 3];
        for i in 0..=n {
            let y = a + h * i as f64;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let f = normal_pdf(y, g.mean, g.std) * w * h / 3.0;
            want[0] += f;
            want[1] += f * (y - c);
            want[2] += f * (y - c) * (y - c);
        }
        let got = g.partial_moments(a, b, c);
        for k in 0..3 {
            assert!(
                (got[k] / want[k] - 1.0).abs() < 1e-12,
                "{k}: {} against {}",
                got[k],
                want[k]
            );
        }
    }
}
