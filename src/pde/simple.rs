//! The thesis' simple cell mapping (MODEL.md §8), exactly as the reference prototype
//! (`bench/pde_baseline.py`): x₂ = x₁ + Δt(ẋ₁ + Δẋ/2) with Δẋ the velocity cell size,
//! ẋ₂ = ẋ₁ + Δt(F − c(x₂ − x₁)/Δt − k x₂)/m, nearest centre (half to even, as numpy's
//! `rint`), images outside the domain clamped to the edge cell.
//!
//! Speed comes from structure, not from changing the scheme: the x-image does not depend on
//! the force, and the velocity image moves by Δt·ΔF/(m Δẋ) cells per force cell, so every source
//! spreads into one destination row along a contiguous run whose merged weights take one of a
//! few precomputed patterns. Rows are filled in parallel with no write conflicts.

use rayon::prelude::*;

use super::grid::{clamp_index, Axis, Distribution};
use super::solver::{Aggregate, Coarse};
use super::Transition;

/// m ẍ + c ẋ + k x = F for the mapping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dynamics {
    pub mass_kg: f64,
    pub damping_kg_per_s: f64,
    pub stiffness_n_per_m: f64,
    pub time_step_s: f64,
}

impl Dynamics {
    /// x₂ and the velocity image without the force term, for a source (x₁, ẋ₁).
    #[inline]
    fn images(&self, x1: f64, v1: f64, dv: f64) -> (f64, f64) {
        let dt = self.time_step_s;
        let x2 = x1 + dt * (v1 + 0.5 * dv);
        let v2 = v1
            + dt * (-self.damping_kg_per_s * ((x2 - x1) / dt) - self.stiffness_n_per_m * x2)
                / self.mass_kg;
        (x2, v2)
    }
}

/// Merged weights of one rounding pattern and their prefix sums.
#[derive(Debug, Clone)]
struct Pattern {
    offset: i64,
    weights: Vec<f64>,
    prefix: Vec<f64>,
}

/// Adds `scale · weights` to `row` from `base`, folding what falls outside onto the edges.
#[inline]
fn add_clamped(row: &mut [f64], base: i64, pattern: &Pattern, scale: f64) {
    let n = row.len() as i64;
    let len = pattern.weights.len() as i64;
    if base >= 0 && base + len <= n {
        let dst = &mut row[base as usize..(base + len) as usize];
        for (d, w) in dst.iter_mut().zip(&pattern.weights) {
            *d += scale * w;
        }
        return;
    }
    let a = (-base).clamp(0, len);
    let b = (n - base).clamp(0, len);
    row[0] += scale * pattern.prefix[a as usize];
    row[(n - 1) as usize] +=
        scale * (pattern.prefix[len as usize] - pattern.prefix[b.max(a) as usize]);
    for t in a..b {
        row[(base + t) as usize] += scale * pattern.weights[t as usize];
    }
}

/// White-noise forcing: state (x, ẋ), index `i·n_v + j`.
#[derive(Debug, Clone)]
pub struct SimpleWhite {
    x: Axis,
    v: Axis,
    patterns: Vec<Pattern>,
    thresholds: Vec<f64>,
    /// Sources grouped by destination row: `row_start[i2]..row_start[i2 + 1]` into `entries`.
    row_start: Vec<usize>,
    entries: Vec<(u32, i32, u16)>,
    /// Cells per aggregation block (x, ẋ) for [`Aggregate`], and each cell's block.
    block_cells: (usize, usize),
    block_of: Vec<u32>,
    /// Per pattern and phase (run start mod the block's velocity cells): the run's weight in
    /// each velocity block it touches, from the first, for runs that stay inside the grid.
    block_runs: Vec<Vec<Vec<f64>>>,
}

impl SimpleWhite {
    pub fn new(dynamics: Dynamics, x: Axis, v: Axis, force: &Distribution) -> Self {
        let dv = v.spacing();
        let r = dynamics.time_step_s * force.axis.spacing() / (dynamics.mass_kg * dv);
        // round(g + l r) − floor(g) depends on frac(g) only through these thresholds.
        let mut thresholds: Vec<f64> = (0..force.axis.cells)
            .map(|l| (0.5 - l as f64 * r).rem_euclid(1.0))
            .collect();
        thresholds.sort_by(f64::total_cmp);
        thresholds.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
        let mut edges = vec![0.0];
        edges.extend(thresholds.iter().copied());
        edges.push(1.0);
        let patterns = edges
            .windows(2)
            .map(|w| {
                let rep = 0.5 * (w[0] + w[1]);
                let offsets: Vec<i64> = (0..force.axis.cells)
                    .map(|l| (rep + l as f64 * r).round_ties_even() as i64)
                    .collect();
                let offset = offsets[0];
                let len = (offsets[offsets.len() - 1] - offset + 1) as usize;
                let mut weights = vec![0.0; len];
                for (o, p) in offsets.iter().zip(&force.probabilities) {
                    weights[(o - offset) as usize] += p;
                }
                let mut prefix = vec![0.0; len + 1];
                for k in 0..len {
                    prefix[k + 1] = prefix[k] + weights[k];
                }
                Pattern {
                    offset,
                    weights,
                    prefix,
                }
            })
            .collect();
        let f0 = force.axis.min;
        let mut rows: Vec<Vec<(u32, i32, u16)>> = vec![Vec::new(); x.cells];
        for i in 0..x.cells {
            for j in 0..v.cells {
                let (x2, v2) = dynamics.images(x.centre(i), v.centre(j), dv);
                let i2 = x.nearest(x2);
                let g = v.position(v2 + dynamics.time_step_s * f0 / dynamics.mass_kg);
                let fl = g.floor();
                let frac = g - fl;
                let pat = thresholds.partition_point(|t| *t <= frac);
                rows[i2].push(((i * v.cells + j) as u32, fl as i32, pat as u16));
            }
        }
        let mut row_start = Vec::with_capacity(x.cells + 1);
        let mut entries = Vec::with_capacity(x.cells * v.cells);
        row_start.push(0);
        for row in rows {
            entries.extend(row);
            row_start.push(entries.len());
        }
        Self {
            x,
            v,
            patterns,
            thresholds,
            row_start,
            entries,
            block_cells: (1, 1),
            block_of: Vec::new(),
            block_runs: Vec::new(),
        }
        .with_blocks_of(default_blocks(x.cells, v.cells))
    }
}

/// Aggregation blocks (cells along x and ẋ) for a grid: about 0.4 σ per block on the thesis
/// grids (8 × 28 cells measured best); on large grids the blocks widen so that the dense coarse
/// chain stays within 64 × 48 blocks (≈ 75 MB).
pub fn default_blocks(x_cells: usize, v_cells: usize) -> (usize, usize) {
    (8.max(x_cells.div_ceil(64)), 28.max(v_cells.div_ceil(48)))
}

impl SimpleWhite {
    fn with_blocks_of(self, (bx, bv): (usize, usize)) -> Self {
        self.with_blocks(bx, bv)
    }

    /// Sets the aggregation blocks (cells along x and ẋ) used by [`Aggregate`].
    pub fn with_blocks(mut self, bx: usize, bv: usize) -> Self {
        let (bx, bv) = (bx.max(1), bv.max(1));
        let (nx, nv) = (self.x.cells, self.v.cells);
        let cv = nv.div_ceil(bv);
        self.block_cells = (bx, bv);
        self.block_runs = self
            .patterns
            .iter()
            .map(|pattern| {
                (0..bv)
                    .map(|phase| {
                        let len = pattern.weights.len();
                        let mut sums = vec![0.0; (phase + len).div_ceil(bv)];
                        for (t, w) in pattern.weights.iter().enumerate() {
                            sums[(phase + t) / bv] += w;
                        }
                        sums
                    })
                    .collect()
            })
            .collect();
        self.block_of = (0..nx * nv)
            .map(|c| ((c / nv / bx) * cv + (c % nv) / bv) as u32)
            .collect();
        self
    }
}

impl Aggregate for SimpleWhite {
    fn blocks(&self) -> (usize, &[u32]) {
        let (bx, bv) = self.block_cells;
        (
            self.x.cells.div_ceil(bx) * self.v.cells.div_ceil(bv),
            &self.block_of,
        )
    }

    fn aggregate(&self, p: &[f64], mass: &[f64]) -> Coarse {
        let (bx, bv) = self.block_cells;
        let (nx, nv) = (self.x.cells, self.v.cells);
        let (cx, cv) = (nx.div_ceil(bx), nv.div_ceil(bv));
        let nb = cx * cv;
        let mut count = vec![0usize; nb];
        for &b in &self.block_of {
            count[b as usize] += 1;
        }
        let mut matrix = vec![0.0; nb * nb];
        // Each destination block row I is one contiguous chunk: filled in parallel.
        let bands: Vec<(usize, usize)> = matrix
            .par_chunks_mut(cv * nb)
            .enumerate()
            .map(|(block_row, chunk)| {
                let (mut lower, mut upper) = (0usize, 0usize);
                for i2 in block_row * bx..((block_row + 1) * bx).min(nx) {
                    for &(src, floor, pat) in
                        &self.entries[self.row_start[i2]..self.row_start[i2 + 1]]
                    {
                        let sb = self.block_of[src as usize] as usize;
                        let scale = if mass[sb] > 0.0 {
                            p[src as usize] / mass[sb]
                        } else {
                            1.0 / count[sb] as f64
                        };
                        if scale == 0.0 {
                            continue;
                        }
                        let pattern = &self.patterns[pat as usize];
                        let base = i64::from(floor) + pattern.offset;
                        let len = pattern.weights.len() as i64;
                        let mut add = |jb: usize, w: f64| {
                            let dest = block_row * cv + jb;
                            chunk[jb * nb + sb] += scale * w;
                            if dest > sb {
                                lower = lower.max(dest - sb);
                            } else {
                                upper = upper.max(sb - dest);
                            }
                        };
                        if base >= 0 && base + len <= nv as i64 {
                            // Inside the grid: the run's block weights by its phase.
                            let (first, phase) = (base as usize / bv, base as usize % bv);
                            for (k, w) in self.block_runs[pat as usize][phase].iter().enumerate() {
                                add(first + k, *w);
                            }
                            continue;
                        }
                        // Split the clamped run [base, base + len) by velocity blocks.
                        let mut t = 0i64;
                        while t < len {
                            let j = (base + t).clamp(0, nv as i64 - 1) as usize;
                            let jb = j / bv;
                            let t_end = if base + t < 0 {
                                (-base).min(len).max(t + 1)
                            } else if base + t >= nv as i64 {
                                len
                            } else {
                                ((jb as i64 + 1) * bv as i64 - base).min(len)
                            };
                            add(
                                jb,
                                pattern.prefix[t_end as usize] - pattern.prefix[t as usize],
                            );
                            t = t_end;
                        }
                    }
                }
                (lower, upper)
            })
            .collect();
        Coarse {
            blocks: nb,
            matrix,
            lower: bands.iter().map(|b| b.0).max().unwrap_or(0),
            upper: bands.iter().map(|b| b.1).max().unwrap_or(0),
        }
    }
}

impl Transition for SimpleWhite {
    fn cells(&self) -> usize {
        self.x.cells * self.v.cells
    }

    fn apply(&self, p: &[f64], out: &mut [f64]) {
        out.par_chunks_mut(self.v.cells)
            .enumerate()
            .for_each(|(i2, row)| {
                row.fill(0.0);
                for &(src, floor, pat) in &self.entries[self.row_start[i2]..self.row_start[i2 + 1]]
                {
                    let mass = p[src as usize];
                    if mass != 0.0 {
                        let pattern = &self.patterns[pat as usize];
                        add_clamped(row, i64::from(floor) + pattern.offset, pattern, mass);
                    }
                }
            });
    }

    fn bytes(&self) -> usize {
        self.entries.len() * 12
            + self.row_start.len() * 8
            + self.thresholds.len() * 8
            + self
                .patterns
                .iter()
                .map(|p| p.weights.len() * 16)
                .sum::<usize>()
            + self
                .block_runs
                .iter()
                .flatten()
                .map(|r| r.len() * 8 + 24)
                .sum::<usize>()
    }
}

/// AR(1)-correlated forcing: state (x, ẋ, F), index `f·n_x·n_v + i·n_v + j`. F' = φF + Z;
/// the velocity update uses F' (its exact value), and F' is mapped to its nearest cell.
#[derive(Debug, Clone)]
pub struct SimpleAr1 {
    x: Axis,
    v: Axis,
    f: Axis,
    dynamics: Dynamics,
    /// Destination x-row and the velocity image's position without force, per (i, j).
    dest_row: Vec<u32>,
    v_position: Vec<f64>,
    /// Per destination F-slice: (source slice, probability, velocity shift in cells).
    by_slice: Vec<Vec<(u32, f64, f64)>>,
}

impl SimpleAr1 {
    pub fn new(
        dynamics: Dynamics,
        x: Axis,
        v: Axis,
        f: Axis,
        phi: f64,
        noise: &Distribution,
    ) -> Self {
        let dv = v.spacing();
        let n2 = x.cells * v.cells;
        let mut dest_row = Vec::with_capacity(n2);
        let mut v_position = Vec::with_capacity(n2);
        for i in 0..x.cells {
            for j in 0..v.cells {
                let (x2, v2) = dynamics.images(x.centre(i), v.centre(j), dv);
                dest_row.push(x.nearest(x2) as u32);
                v_position.push(v.position(v2));
            }
        }
        let mut by_slice = vec![Vec::new(); f.cells];
        for fi in 0..f.cells {
            for (m, pz) in noise.probabilities.iter().enumerate() {
                if *pz == 0.0 {
                    continue;
                }
                let f_next = phi * f.centre(fi) + noise.axis.centre(m);
                let shift = dynamics.time_step_s * f_next / (dynamics.mass_kg * dv);
                by_slice[f.nearest(f_next)].push((fi as u32, *pz, shift));
            }
        }
        Self {
            x,
            v,
            f,
            dynamics,
            dest_row,
            v_position,
            by_slice,
        }
    }

    pub fn dynamics(&self) -> Dynamics {
        self.dynamics
    }
}

impl Transition for SimpleAr1 {
    fn cells(&self) -> usize {
        self.x.cells * self.v.cells * self.f.cells
    }

    fn apply(&self, p: &[f64], out: &mut [f64]) {
        let n2 = self.x.cells * self.v.cells;
        let nv = self.v.cells;
        out.par_chunks_mut(n2).enumerate().for_each(|(f2, slice)| {
            slice.fill(0.0);
            for &(fs, w, shift) in &self.by_slice[f2] {
                let src = &p[fs as usize * n2..(fs as usize + 1) * n2];
                for (ij, &mass) in src.iter().enumerate() {
                    if mass == 0.0 {
                        continue;
                    }
                    let j2 = clamp_index((self.v_position[ij] + shift).round_ties_even(), nv);
                    slice[self.dest_row[ij] as usize * nv + j2] += w * mass;
                }
            }
        });
    }

    fn bytes(&self) -> usize {
        self.dest_row.len() * 12 + self.by_slice.iter().map(|s| s.len() * 24).sum::<usize>()
    }
}
