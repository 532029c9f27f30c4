//! A force law given as a table: density linear between the tabulated points, zero outside
//! them (the `force_pdf` load). Exact CDF, moments and inverse CDF, so that the PDE's force
//! cells hold exact cell integrals and Monte Carlo draws from the same law.

use super::law::Law;

/// A piecewise-linear density on increasing points, normalised to unit mass.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedPdf {
    points: Vec<f64>,
    density: Vec<f64>,
    /// CDF at each point.
    cumulative: Vec<f64>,
}

impl TabulatedPdf {
    /// From increasing `points` and non-negative `density` (same length, at least 2, not all
    /// zero); `None` otherwise. The density is normalised here.
    pub fn new(points: &[f64], density: &[f64]) -> Option<Self> {
        let n = points.len();
        if n < 2 || density.len() != n {
            return None;
        }
        if points.iter().any(|p| !p.is_finite())
            || points.windows(2).any(|w| w[1] <= w[0])
            || density.iter().any(|d| !d.is_finite() || *d < 0.0)
        {
            return None;
        }
        let mut cumulative = vec![0.0; n];
        for k in 1..n {
            cumulative[k] = cumulative[k - 1]
                + 0.5 * (density[k - 1] + density[k]) * (points[k] - points[k - 1]);
        }
        let total = cumulative[n - 1];
        if !(total > 0.0 && total.is_finite()) {
            return None;
        }
        Some(Self {
            points: points.to_vec(),
            density: density.iter().map(|d| d / total).collect(),
            cumulative: cumulative.iter().map(|c| c / total).collect(),
        })
    }

    /// The support [first point, last point].
    pub fn support(&self) -> (f64, f64) {
        (self.points[0], self.points[self.points.len() - 1])
    }

    /// The linear pieces (x₀, x₁, f(x₀), f(x₁)), normalised.
    pub fn segments(&self) -> impl Iterator<Item = (f64, f64, f64, f64)> + '_ {
        (0..self.points.len() - 1).map(|k| {
            (
                self.points[k],
                self.points[k + 1],
                self.density[k],
                self.density[k + 1],
            )
        })
    }

    pub fn pdf(&self, x: f64) -> f64 {
        let (lo, hi) = self.support();
        if !(lo..=hi).contains(&x) {
            return 0.0;
        }
        let k = self.segment(x);
        let t = (x - self.points[k]) / (self.points[k + 1] - self.points[k]);
        self.density[k] * (1.0 - t) + self.density[k + 1] * t
    }

    /// Segment k with points[k] ≤ x ≤ points[k + 1] (x inside the support).
    fn segment(&self, x: f64) -> usize {
        self.points
            .partition_point(|p| *p <= x)
            .clamp(1, self.points.len() - 1)
            - 1
    }

    pub fn cdf(&self, x: f64) -> f64 {
        let (lo, hi) = self.support();
        if x <= lo {
            return 0.0;
        }
        if x >= hi {
            return 1.0;
        }
        let k = self.segment(x);
        let (x0, h) = (self.points[k], self.points[k + 1] - self.points[k]);
        let s = x - x0;
        let slope = (self.density[k + 1] - self.density[k]) / h;
        self.cumulative[k] + self.density[k] * s + 0.5 * slope * s * s
    }

    /// ∫ x^j f(x) dx over the support for j = 1, 2 (exact for the piecewise-linear density).
    fn raw_moment(&self, j: i32) -> f64 {
        let mut m = 0.0;
        for k in 0..self.points.len() - 1 {
            let (a, b) = (self.points[k], self.points[k + 1]);
            let (fa, fb) = (self.density[k], self.density[k + 1]);
            // f(x) = fa + (fb − fa)(x − a)/(b − a): integrate x^j f exactly.
            let slope = (fb - fa) / (b - a);
            let c0 = fa - slope * a;
            let p = |x: f64| {
                c0 * x.powi(j + 1) / f64::from(j + 1) + slope * x.powi(j + 2) / f64::from(j + 2)
            };
            m += p(b) - p(a);
        }
        m
    }

    pub fn mean(&self) -> f64 {
        self.raw_moment(1)
    }

    pub fn variance(&self) -> f64 {
        let m = self.mean();
        // About the mean, for accuracy when |mean| ≫ σ.
        let mut v = 0.0;
        for k in 0..self.points.len() - 1 {
            let (a, b) = (self.points[k] - m, self.points[k + 1] - m);
            let (fa, fb) = (self.density[k], self.density[k + 1]);
            let slope = (fb - fa) / (b - a);
            let c0 = fa - slope * a;
            let p = |x: f64| c0 * x.powi(3) / 3.0 + slope * x.powi(4) / 4.0;
            v += p(b) - p(a);
        }
        v.max(0.0)
    }

    /// The x with cdf(x) = u, for u in [0, 1].
    pub fn quantile(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        let n = self.points.len();
        let k = self.cumulative.partition_point(|c| *c < u).clamp(1, n - 1) - 1;
        let (x0, h) = (self.points[k], self.points[k + 1] - self.points[k]);
        let (f0, f1) = (self.density[k], self.density[k + 1]);
        let target = u - self.cumulative[k];
        let slope = (f1 - f0) / h;
        // f0 s + slope s²/2 = target, the root in [0, h], in a cancellation-free form.
        let s = if slope.abs() * h < 1e-12 * f0.max(f64::MIN_POSITIVE) {
            if f0 > 0.0 {
                target / f0
            } else {
                0.0
            }
        } else {
            let disc = (f0 * f0 + 2.0 * slope * target).max(0.0);
            2.0 * target / (f0 + disc.sqrt()).max(f64::MIN_POSITIVE)
        };
        x0 + s.clamp(0.0, h)
    }
}

impl Law for TabulatedPdf {
    fn cdf(&self, y: f64) -> f64 {
        TabulatedPdf::cdf(self, y)
    }
    fn partial_moments(&self, a: f64, b: f64, c: f64) -> [f64; 3] {
        let mut m = [0.0; 3];
        for (x0, x1, f0, f1) in self.segments() {
            let (lo, hi) = (a.max(x0), b.min(x1));
            if lo >= hi {
                continue;
            }
            // f(y) = f0 + s (y − x0) = A + s u with u = y − c.
            let s = (f1 - f0) / (x1 - x0);
            let big_a = f0 + s * (c - x0);
            let (ul, uh) = (lo - c, hi - c);
            for (k, mk) in m.iter_mut().enumerate() {
                let k = k as i32;
                let p = |u: f64| {
                    big_a * u.powi(k + 1) / f64::from(k + 1) + s * u.powi(k + 2) / f64::from(k + 2)
                };
                *mk += p(uh) - p(ul);
            }
        }
        m
    }
    fn mean(&self) -> f64 {
        TabulatedPdf::mean(self)
    }
    fn variance(&self) -> f64 {
        TabulatedPdf::variance(self)
    }
    fn quantile(&self, u: f64) -> f64 {
        TabulatedPdf::quantile(self, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_and_triangle_moments_cdf_and_quantiles_are_exact() {
        let u = TabulatedPdf::new(&[20.0, 30.0, 40.0], &[3.0, 3.0, 3.0]).unwrap();
        assert!((u.mean() - 30.0).abs() < 1e-12);
        assert!((u.variance() - 100.0 / 3.0).abs() < 1e-10);
        assert!((u.cdf(25.0) - 0.25).abs() < 1e-15);
        assert!((u.quantile(0.75) - 35.0).abs() < 1e-12);
        // Triangle on [0, 2] peaking at 2: f = x/2, F = x²/4, mean 4/3, variance 2/9.
        let t = TabulatedPdf::new(&[0.0, 2.0], &[0.0, 1.0]).unwrap();
        assert!((t.mean() - 4.0 / 3.0).abs() < 1e-12);
        assert!((t.variance() - 2.0 / 9.0).abs() < 1e-12);
        assert!((t.cdf(1.0) - 0.25).abs() < 1e-15);
        for q in [0.0, 0.01, 0.25, 0.5, 0.99, 1.0] {
            assert!((t.cdf(t.quantile(q)) - q).abs() < 1e-12, "{q}");
        }
        assert!(TabulatedPdf::new(&[0.0, 0.0], &[1.0, 1.0]).is_none());
        assert!(TabulatedPdf::new(&[0.0, 1.0], &[0.0, 0.0]).is_none());
    }
}
