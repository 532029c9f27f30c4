//! The 4-D cell mapping of one mode under two independent correlated forces — the rotor thrust
//! and the wave force on a monopile — over (η, η̇, ζ_wind, ζ_waves): the modal coordinate, its
//! velocity and each force's state (thesis §2.3.3: the wave load adds "at least one dimension").
//!
//! Each force state ζ is a standard-normal AR(1), ζ' = φζ + ε, ε ~ N(0, 1 − φ²); the force is
//! g(ζ'), linear for the thrust (μ + σζ) and, for the waves, either linear (the drag linearised)
//! or the translation g = F⁻¹∘Φ onto the marginal of Morison's force with its quadratic drag
//! ([`MorisonMarginal`]), so the state stays Gaussian and the force is not. A step is the
//! moment scheme's (see [`super::moment`]) with two transfers: ζ_waves' along its axis, ζ_wind'
//! along its axis, then the exact ZOH push η' = A η + B (g_wind + g_waves) per (ζ_wind',
//! ζ_waves') slice, remapped with the six-point weights. Slices run in parallel.

use nalgebra::{DMatrix, Matrix2, Vector2};
use rayon::prelude::*;
use serde::Serialize;

use super::engine::{EngineError, FRAME_LIMIT, LOST_REFUSE, LOST_WARN};
use super::grid::{Axis, Distribution};
use super::moment::{ar1_transfer, deposit, pushed_positions};
use super::solver::{solve, Convergence, Criterion, Method, SolverConfig};
use super::Transition;
use crate::model::law::{normal_cdf, Gaussian};
use crate::model::lyapunov::solve_discrete_lyapunov;
use crate::model::morison_marginal::MorisonMarginal;
use crate::model::oscillator::Oscillator;
use crate::observe::Observer;

/// The force as a function of its standard-normal state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ForceMap {
    /// μ + σζ.
    Linear { mean_n: f64, std_n: f64 },
    /// The translation onto Morison's marginal (mean 0).
    Morison(MorisonMarginal),
}

impl ForceMap {
    pub fn value_n(&self, zeta: f64) -> f64 {
        match self {
            Self::Linear { mean_n, std_n } => mean_n + std_n * zeta,
            Self::Morison(m) => m.translation_n(zeta),
        }
    }
    pub fn mean_n(&self) -> f64 {
        match self {
            Self::Linear { mean_n, .. } => *mean_n,
            Self::Morison(_) => 0.0,
        }
    }
    pub fn std_n(&self) -> f64 {
        match self {
            Self::Linear { std_n, .. } => *std_n,
            Self::Morison(m) => m.variance_n2().sqrt(),
        }
    }
}

/// One force: its state's AR(1) coefficient and its map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceState {
    pub phi: f64,
    pub map: ForceMap,
}

/// Cells per axis: the state (η, η̇, ζ_wind, ζ_waves) and each force's innovation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Cells {
    pub x: usize,
    pub v: usize,
    pub wind: usize,
    pub waves: usize,
    pub wind_noise: usize,
    pub waves_noise: usize,
}

impl Default for Cells {
    /// The default: σ of the top displacement within 1 % of Monte Carlo on the OC3 cases of the
    /// README's benchmark.
    fn default() -> Self {
        Self {
            x: 41,
            v: 41,
            wind: 21,
            waves: 21,
            wind_noise: 15,
            waves_noise: 15,
        }
    }
}

impl Cells {
    pub fn state(&self) -> u128 {
        self.x as u128 * self.v as u128 * self.wind as u128 * self.waves as u128
    }
}

/// GMRES restart of the 4-D solve.
pub const RESTART: usize = 30;
/// The state axes of η and η̇ span ± this many σ of the linear-equivalent stationary law (the
/// quadratic drag's heavier tails need more than the 5σ of a Gaussian), the force states ±5.
pub const STATE_SPAN_STD: f64 = 6.0;
pub const FORCE_SPAN_STD: f64 = 5.0;

/// Bytes the solve holds: GMRES's basis and work vectors, the transfer's intermediate state,
/// the pushed positions and each thread's plane.
pub fn memory_bytes(cells: &Cells) -> u128 {
    let n = cells.state();
    let plane = cells.x as u128 * cells.v as u128;
    let threads = rayon::current_num_threads() as u128;
    8 * n * (RESTART as u128 + 8) + 16 * plane + 8 * plane * threads
}

/// What to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spec {
    pub oscillator: Oscillator,
    pub time_step_s: f64,
    /// The thrust (None: waves alone, the wind axis one cell at ζ = 0).
    pub wind: Option<ForceState>,
    pub waves: ForceState,
    pub cells: Cells,
    /// L1 of P p − p at which the solve stops.
    pub tolerance: f64,
    pub max_iterations: usize,
}

/// How an innovation law sits on its axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoiseOnGrid {
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub cells: usize,
    pub probability_on_grid: f64,
}

/// A resolved 4-D problem: axes, innovation cells, exact linear-equivalent moments.
pub struct Plan {
    pub spec: Spec,
    a: Matrix2<f64>,
    b: Vector2<f64>,
    pub x: Axis,
    pub v: Axis,
    pub wind_axis: Axis,
    pub waves_axis: Axis,
    wind_noise: Option<Distribution>,
    waves_noise: Distribution,
    /// Wind (absent without wind), waves.
    pub noise_on_grid: [Option<NoiseOnGrid>; 2],
    /// Probability of the stationary N(0, 1) of each force state within its axis.
    pub state_on_grid: f64,
    /// Mean and covariance of (η, η̇, ζ_wind, ζ_waves) with each force replaced by its linear
    /// equivalent μ + σζ (exact for linear maps).
    pub linear_mean: [f64; 4],
    pub linear_cov: DMatrix<f64>,
    pub warnings: Vec<String>,
}

/// Exact stationary covariance of (η, η̇, ζ₁, ζ₂) under F = μ + s₁ζ₁' + s₂ζ₂'.
fn linear_covariance(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    phi: [f64; 2],
    slope: [f64; 2],
) -> Result<DMatrix<f64>, EngineError> {
    let mut m = DMatrix::zeros(4, 4);
    let mut g = DMatrix::zeros(4, 2);
    for r in 0..2 {
        for c in 0..2 {
            m[(r, c)] = a[(r, c)];
        }
    }
    for k in 0..2 {
        let rho = (1.0 - phi[k] * phi[k]).max(0.0).sqrt();
        for r in 0..2 {
            m[(r, 2 + k)] = b[r] * slope[k] * phi[k];
            g[(r, k)] = b[r] * slope[k] * rho;
        }
        m[(2 + k, 2 + k)] = phi[k];
        g[(2 + k, k)] = rho;
    }
    let q = &g * g.transpose();
    Ok(solve_discrete_lyapunov(&m, &q)?)
}

fn noise_cells(
    name: &str,
    phi: f64,
    cells: usize,
    warnings: &mut Vec<String>,
) -> Result<(Distribution, NoiseOnGrid), EngineError> {
    let std = (1.0 - phi * phi).max(0.0).sqrt();
    let law = Gaussian { mean: 0.0, std };
    let axis = Axis::new(-5.0 * std, 5.0 * std, cells);
    let d = Distribution::moment_preserving(axis, &law).ok_or(EngineError::LawOffGrid {
        axis: "noise",
        min: axis.min,
        max: axis.max,
        held: 0.0,
        lost: 1.0,
        limit: LOST_REFUSE,
        suggest_min: axis.min,
        suggest_max: axis.max,
    })?;
    if d.lost > LOST_REFUSE {
        return Err(EngineError::OutOfDomain(format!(
            "the {name} innovation's cells hold {:.6} of its law (limit 1 − {LOST_REFUSE:e})",
            1.0 - d.lost
        )));
    }
    if d.lost > LOST_WARN {
        warnings.push(format!(
            "the {name} innovation's cells leave out {:.2e} of its law",
            d.lost
        ));
    }
    let info = NoiseOnGrid {
        std,
        min: axis.min,
        max: axis.max,
        cells,
        probability_on_grid: 1.0 - d.lost,
    };
    Ok((d.distribution, info))
}

/// Resolves `spec`: axes from the exact linear-equivalent moments, innovation cells.
pub fn plan(spec: Spec) -> Result<Plan, EngineError> {
    let mut c = spec.cells;
    if spec.wind.is_none() {
        c.wind = 1;
        c.wind_noise = 1;
    }
    let mut spec = spec;
    spec.cells = c;
    let mut sizes = vec![
        ("x", c.x),
        ("v", c.v),
        ("waves", c.waves),
        ("waves noise", c.waves_noise),
    ];
    if spec.wind.is_some() {
        sizes.extend([("wind", c.wind), ("wind noise", c.wind_noise)]);
    }
    for (name, n) in sizes {
        if n < 7 {
            return Err(EngineError::OutOfDomain(format!(
                "the {name} axis needs at least 7 cells, got {n}"
            )));
        }
    }
    let (a, b) = spec.oscillator.zoh_map(spec.time_step_s);
    let phi = [spec.wind.map_or(0.0, |w| w.phi), spec.waves.phi];
    let slope = [
        spec.wind.map_or(0.0, |w| w.map.std_n()),
        spec.waves.map.std_n(),
    ];
    for p in phi {
        if !(0.0..1.0).contains(&p) {
            return Err(EngineError::OutOfDomain(format!(
                "an AR(1) coefficient {p} outside [0, 1)"
            )));
        }
    }
    let cov = linear_covariance(&a, &b, phi, slope)?;
    let mean_force = spec.wind.map_or(0.0, |w| w.map.mean_n()) + spec.waves.map.mean_n();
    let mean = [
        mean_force / spec.oscillator.stiffness_n_per_m,
        0.0,
        0.0,
        0.0,
    ];
    let (sx, sv) = (cov[(0, 0)].sqrt(), cov[(1, 1)].sqrt());
    let x = Axis::new(
        mean[0] - STATE_SPAN_STD * sx,
        mean[0] + STATE_SPAN_STD * sx,
        c.x,
    );
    let v = Axis::new(-STATE_SPAN_STD * sv, STATE_SPAN_STD * sv, c.v);
    let wind_axis = match spec.wind {
        Some(_) => Axis::new(-FORCE_SPAN_STD, FORCE_SPAN_STD, c.wind),
        None => Axis::new(0.0, 0.0, 1),
    };
    let waves_axis = Axis::new(-FORCE_SPAN_STD, FORCE_SPAN_STD, c.waves);
    let mut warnings = Vec::new();
    let (wind_noise, wind_info) = match spec.wind {
        Some(w) => {
            let (d, info) = noise_cells("wind", w.phi, c.wind_noise, &mut warnings)?;
            (Some(d), Some(info))
        }
        None => (None, None),
    };
    let (waves_noise, waves_info) =
        noise_cells("waves", spec.waves.phi, c.waves_noise, &mut warnings)?;
    let h = waves_axis.spacing();
    let state_on_grid = 1.0 - 2.0 * normal_cdf(-(FORCE_SPAN_STD + 0.5 * h));
    Ok(Plan {
        spec,
        a,
        b,
        x,
        v,
        wind_axis,
        waves_axis,
        wind_noise,
        waves_noise,
        noise_on_grid: [wind_info, Some(waves_info)],
        state_on_grid,
        linear_mean: mean,
        linear_cov: cov,
        warnings,
    })
}

/// The 4-D transition, index `((w₁·n₂ + w₂)·n_x + i)·n_v + j`.
pub struct Operator {
    nx: usize,
    nv: usize,
    n1: usize,
    n2: usize,
    pushed: Vec<(f64, f64)>,
    t1: Vec<Vec<(u32, f64)>>,
    t2: Vec<Vec<(u32, f64)>>,
    /// Grid shift of B (g₁ + g₂ − μ) per (w₁, w₂) slice.
    shift: Vec<(f64, f64)>,
}

impl Plan {
    /// Force values at the state cells: (wind, waves), N.
    pub fn force_values(&self) -> (Vec<f64>, Vec<f64>) {
        let g1 = match self.spec.wind {
            Some(w) => self
                .wind_axis
                .centres()
                .iter()
                .map(|z| w.map.value_n(*z))
                .collect(),
            None => vec![0.0],
        };
        let g2 = self
            .waves_axis
            .centres()
            .iter()
            .map(|z| self.spec.waves.map.value_n(*z))
            .collect();
        (g1, g2)
    }

    pub fn operator(&self) -> Operator {
        let mean_force = self.linear_mean[0] * self.spec.oscillator.stiffness_n_per_m;
        let pushed = pushed_positions(&self.a, self.b * mean_force, &self.x, &self.v);
        let (g1, g2) = self.force_values();
        let mut shift = Vec::with_capacity(g1.len() * g2.len());
        for f1 in &g1 {
            for f2 in &g2 {
                let f = f1 + f2 - mean_force;
                shift.push((
                    self.b[0] * f / self.x.spacing(),
                    self.b[1] * f / self.v.spacing(),
                ));
            }
        }
        Operator {
            nx: self.x.cells,
            nv: self.v.cells,
            n1: self.wind_axis.cells,
            n2: self.waves_axis.cells,
            pushed,
            t1: match (&self.spec.wind, &self.wind_noise) {
                (Some(w), Some(noise)) => ar1_transfer(&self.wind_axis, w.phi, noise),
                _ => vec![vec![(0, 1.0)]],
            },
            t2: ar1_transfer(&self.waves_axis, self.spec.waves.phi, &self.waves_noise),
            shift,
        }
    }

    /// The Gaussian with the linear-equivalent mean and covariance, on the cells.
    pub fn warm_start(&self) -> Result<Vec<f64>, EngineError> {
        let inv = self
            .linear_cov
            .clone()
            .try_inverse()
            .ok_or(EngineError::Model(crate::model::ModelError::Singular {
                what: "stationary covariance",
            }))?;
        let (xs, vs) = (self.x.centres(), self.v.centres());
        let (z1, z2) = (self.wind_axis.centres(), self.waves_axis.centres());
        let plane = xs.len() * vs.len();
        let mut p = vec![0.0; plane * z1.len() * z2.len()];
        p.par_chunks_mut(plane).enumerate().for_each(|(s, slice)| {
            let (w1, w2) = (s / z2.len(), s % z2.len());
            let mut d = [0.0; 4];
            d[2] = z1[w1] - self.linear_mean[2];
            d[3] = z2[w2] - self.linear_mean[3];
            for (i, xi) in xs.iter().enumerate() {
                d[0] = xi - self.linear_mean[0];
                for (j, vj) in vs.iter().enumerate() {
                    d[1] = vj - self.linear_mean[1];
                    let mut q = 0.0;
                    for r in 0..4 {
                        for c in 0..4 {
                            q += d[r] * inv[(r, c)] * d[c];
                        }
                    }
                    slice[i * vs.len() + j] = (-0.5 * q).exp();
                }
            }
        });
        Ok(p)
    }

    /// Builds the operator and finds the stationary density by restarted GMRES from the warm
    /// start.
    pub fn solve(&self, observer: &dyn Observer) -> Result<Solution, EngineError> {
        observer.report(0.05, "building the 4-D transition operator");
        let op = self.operator();
        let start = self.warm_start()?;
        let config = SolverConfig {
            method: Method::Gmres { restart: RESTART },
            criterion: Criterion::L1,
            tolerance: self.spec.tolerance,
            max_iterations: self.spec.max_iterations,
            frame_limit: FRAME_LIMIT,
        };
        let frame = |p: &[f64]| op.frame_fraction(p);
        let (p, convergence) = solve(&op, start, &frame, &config, observer)?;
        let marginals = op.marginals(&p);
        let frame_fraction = op.frame_fraction(&p);
        Ok(Solution {
            p,
            convergence,
            marginals,
            frame_fraction,
            operator_bytes: op.bytes(),
        })
    }
}

/// The stationary density and its marginals.
pub struct Solution {
    pub p: Vec<f64>,
    pub convergence: Convergence,
    /// Marginal probabilities of η, η̇, ζ_wind, ζ_waves.
    pub marginals: [Vec<f64>; 4],
    pub frame_fraction: f64,
    pub operator_bytes: usize,
}

impl Operator {
    fn slice_edge(&self, s: usize) -> bool {
        let (w1, w2) = (s / self.n2, s % self.n2);
        (self.n1 > 1 && (w1 == 0 || w1 + 1 == self.n1)) || w2 == 0 || w2 + 1 == self.n2
    }

    /// Probability on the edge cells of any axis over that inside.
    pub fn frame_fraction(&self, p: &[f64]) -> f64 {
        let (nx, nv) = (self.nx, self.nv);
        let (frame, inside) = p
            .par_chunks(nx * nv)
            .enumerate()
            .map(|(s, slice)| {
                if self.slice_edge(s) {
                    return (slice.iter().map(|v| v.abs()).sum::<f64>(), 0.0);
                }
                let (mut f, mut i) = (0.0, 0.0);
                for (r, row) in slice.chunks(nv).enumerate() {
                    if r == 0 || r + 1 == nx {
                        f += row.iter().map(|v| v.abs()).sum::<f64>();
                    } else {
                        f += row[0].abs() + row[nv - 1].abs();
                        i += row[1..nv - 1].iter().sum::<f64>();
                    }
                }
                (f, i)
            })
            .reduce(|| (0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
        if inside > 0.0 {
            frame / inside
        } else {
            f64::INFINITY
        }
    }

    /// Marginal probabilities of η, η̇, ζ_wind, ζ_waves.
    pub fn marginals(&self, p: &[f64]) -> [Vec<f64>; 4] {
        let (nx, nv) = (self.nx, self.nv);
        let mut px = vec![0.0; nx];
        let mut pv = vec![0.0; nv];
        let mut p1 = vec![0.0; self.n1];
        let mut p2 = vec![0.0; self.n2];
        for (s, slice) in p.chunks(nx * nv).enumerate() {
            let (w1, w2) = (s / self.n2, s % self.n2);
            for (i, row) in slice.chunks(nv).enumerate() {
                let r: f64 = row.iter().sum();
                px[i] += r;
                p1[w1] += r;
                p2[w2] += r;
                pv.iter_mut().zip(row).for_each(|(a, b)| *a += b);
            }
        }
        [px, pv, p1, p2]
    }
}

impl Transition for Operator {
    fn cells(&self) -> usize {
        self.nx * self.nv * self.n1 * self.n2
    }

    fn apply(&self, p: &[f64], out: &mut [f64]) {
        let (nx, nv, n2) = (self.nx, self.nv, self.n2);
        let plane = nx * nv;
        // Stage 1: ζ_waves' = φ ζ_waves + ε along its axis.
        let mut tmp = vec![0.0; p.len()];
        tmp.par_chunks_mut(plane).enumerate().for_each(|(s, dst)| {
            let (w1, w2) = (s / n2, s % n2);
            for &(ws, w) in &self.t2[w2] {
                let start = (w1 * n2 + ws as usize) * plane;
                for (d, v) in dst.iter_mut().zip(&p[start..start + plane]) {
                    *d += w * v;
                }
            }
        });
        // Stage 2: ζ_wind' along its axis, then the push with B (g_wind + g_waves) per slice.
        out.par_chunks_mut(plane).enumerate().for_each_init(
            || vec![0.0; plane],
            |q, (s, slice)| {
                let (w1, w2) = (s / n2, s % n2);
                q.fill(0.0);
                for &(ws, w) in &self.t1[w1] {
                    let start = (ws as usize * n2 + w2) * plane;
                    for (d, v) in q.iter_mut().zip(&tmp[start..start + plane]) {
                        *d += w * v;
                    }
                }
                slice.fill(0.0);
                let (sx, sv) = self.shift[s];
                for (cell, &mass) in q.iter().enumerate() {
                    if mass != 0.0 {
                        let (gi, gj) = self.pushed[cell];
                        deposit(slice, nx, nv, gi + sx, gj + sv, mass);
                    }
                }
            },
        );
    }

    fn bytes(&self) -> usize {
        self.pushed.len() * 16
            + self.shift.len() * 16
            + (self.t1.iter().map(Vec::len).sum::<usize>()
                + self.t2.iter().map(Vec::len).sum::<usize>())
                * 16
            + self.cells() * 8
    }
}
