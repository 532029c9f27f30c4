//! Marginals, moments and the frame probability of a density on the cells.

use super::grid::Axis;

/// The state grid: (x, ẋ) or (x, ẋ, F), laid out `f·n_x·n_v + i·n_v + j`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateGrid {
    pub x: Axis,
    pub v: Axis,
    pub f: Option<Axis>,
}

impl StateGrid {
    pub fn plane(&self) -> usize {
        self.x.cells * self.v.cells
    }
    pub fn slices(&self) -> usize {
        self.f.map_or(1, |f| f.cells)
    }
    pub fn len(&self) -> usize {
        self.plane() * self.slices()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Joint (x, ẋ) probabilities, summed over F.
    pub fn joint(&self, p: &[f64]) -> Vec<f64> {
        let n2 = self.plane();
        let mut joint = vec![0.0; n2];
        for slice in p.chunks(n2) {
            joint.iter_mut().zip(slice).for_each(|(a, b)| *a += b);
        }
        joint
    }

    /// Marginal probabilities of x, ẋ and F.
    pub fn marginals(&self, p: &[f64]) -> (Vec<f64>, Vec<f64>, Option<Vec<f64>>) {
        let joint = self.joint(p);
        let nv = self.v.cells;
        let px = joint.chunks(nv).map(|r| r.iter().sum()).collect();
        let mut pv = vec![0.0; nv];
        for row in joint.chunks(nv) {
            pv.iter_mut().zip(row).for_each(|(a, b)| *a += b);
        }
        let pf = self
            .f
            .map(|_| p.chunks(self.plane()).map(|s| s.iter().sum()).collect());
        (px, pv, pf)
    }

    /// Probability on the edge cells of each axis: x (first and last rows), v (first and last
    /// columns), F (first and last slices; 0 without F).
    pub fn edge_mass(&self, p: &[f64]) -> [f64; 3] {
        let (nx, nv, nf) = (self.x.cells, self.v.cells, self.slices());
        let mut edges = [0.0; 3];
        for (f, slice) in p.chunks(self.plane()).enumerate() {
            let f_edge = self.f.is_some() && (f == 0 || f == nf - 1);
            for (i, row) in slice.chunks(nv).enumerate() {
                if i == 0 || i == nx - 1 {
                    edges[0] += row.iter().sum::<f64>();
                }
                edges[1] += row[0] + row[nv - 1];
                if f_edge {
                    edges[2] += row.iter().sum::<f64>();
                }
            }
        }
        edges
    }

    /// Probability on cells at the edge of any axis over that of the interior.
    pub fn frame_fraction(&self, p: &[f64]) -> f64 {
        let (nx, nv, nf) = (self.x.cells, self.v.cells, self.slices());
        let mut frame = 0.0;
        let mut total = 0.0;
        for (f, slice) in p.chunks(self.plane()).enumerate() {
            let f_edge = self.f.is_some() && (f == 0 || f == nf - 1);
            for (i, row) in slice.chunks(nv).enumerate() {
                let row_sum: f64 = row.iter().sum();
                total += row_sum;
                if f_edge || i == 0 || i == nx - 1 {
                    frame += row_sum;
                } else {
                    frame += row[0] + row[nv - 1];
                }
            }
        }
        let interior = total - frame;
        if interior <= 0.0 {
            f64::INFINITY
        } else {
            frame.abs() / interior
        }
    }
}

/// Mean and standard deviation of probabilities `p` at `centres`.
pub fn moments(centres: &[f64], p: &[f64]) -> (f64, f64) {
    let total: f64 = p.iter().sum();
    let mean = centres.iter().zip(p).map(|(c, q)| c * q).sum::<f64>() / total;
    let var = centres
        .iter()
        .zip(p)
        .map(|(c, q)| (c - mean).powi(2) * q)
        .sum::<f64>()
        / total;
    (mean, var.max(0.0).sqrt())
}

/// Skewness and excess kurtosis of probabilities `p` at `centres`.
pub fn shape(centres: &[f64], p: &[f64]) -> (f64, f64) {
    let (mean, std) = moments(centres, p);
    let total: f64 = p.iter().sum();
    let central = |k: i32| {
        centres
            .iter()
            .zip(p)
            .map(|(c, q)| (c - mean).powi(k) * q)
            .sum::<f64>()
            / total
    };
    if std > 0.0 {
        (central(3) / std.powi(3), central(4) / std.powi(4) - 3.0)
    } else {
        (0.0, 0.0)
    }
}

/// The value below which a fraction `q` of the probability lies, each cell's probability
/// spread evenly over [c − h/2, c + h/2] (negative cells count as empty).
pub fn quantile(axis: &Axis, p: &[f64], q: f64) -> f64 {
    let h = axis.spacing();
    let total: f64 = p.iter().map(|v| v.max(0.0)).sum();
    let target = q.clamp(0.0, 1.0) * total;
    let mut below = 0.0;
    for (i, v) in p.iter().enumerate() {
        let v = v.max(0.0);
        if v > 0.0 && below + v >= target {
            return axis.centre(i) - 0.5 * h + h * ((target - below) / v).clamp(0.0, 1.0);
        }
        below += v;
    }
    axis.max + 0.5 * h
}

/// Probability above `level` under the same convention as [`quantile`].
pub fn exceedance(axis: &Axis, p: &[f64], level: f64) -> f64 {
    let h = axis.spacing();
    let total: f64 = p.iter().map(|v| v.max(0.0)).sum();
    let above: f64 = p
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let lo = axis.centre(i) - 0.5 * h;
            v.max(0.0) * ((lo + h - level) / h).clamp(0.0, 1.0)
        })
        .sum();
    above / total
}
