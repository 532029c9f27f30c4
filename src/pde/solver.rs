//! Stationary solvers for p = P p, Σp = 1: the thesis' power iteration, and restarted GMRES on
//! (I − P + u 1ᵀ) p = u (u the warm start, so the constraint Σp = 1 is built in).
//!
//! The executor owns the iteration budget, tolerance, residual history, progress and
//! cancellation; the operator only knows how to apply one step.

use rayon::prelude::*;

use super::error::SolveError;
use super::krylov::{axpy, chunked_sum, gmres_cycle, normalise, sum};
use super::progress::Iterations;
use crate::observe::Observer;
use serde::Serialize;

use super::Transition;

/// How to find the fixed point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "method")]
pub enum Method {
    /// p ← P p / Σ(P p) (the thesis).
    Power,
    /// Restarted GMRES with `restart` Krylov vectors per cycle.
    Gmres { restart: usize },
}

/// How the change per iteration is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Σ|P p − p| (probability moved per step).
    L1,
    /// √(mean (P p − p)²), the thesis' RMS change.
    Rms,
}

/// Settings of the executor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SolverConfig {
    /// (Reported by the caller's own settings, which name the solver.)
    #[serde(skip)]
    pub method: Method,
    pub criterion: Criterion,
    pub tolerance: f64,
    /// Operator applications allowed.
    pub max_iterations: usize,
    /// Fail when the probability on the domain's frame exceeds this fraction of the interior.
    pub frame_limit: f64,
}

/// Why the solver stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The residual fell below the tolerance.
    Converged,
    /// The multilevel solver's stopping rule on the reported quantities was met.
    Settled,
    MaxIterations,
}

/// What the solve did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Convergence {
    /// Operator applications.
    pub iterations: usize,
    pub converged: bool,
    pub termination: Termination,
    /// Final residual in the configured criterion.
    pub residual: f64,
    /// (iteration, residual) pairs, at most a few hundred.
    pub residual_history: Vec<(usize, f64)>,
}

impl Convergence {
    /// The record of a solve that ended by its own stopping rule (`settled`) or not.
    pub fn settled(
        iterations: usize,
        residual: f64,
        settled: bool,
        residual_history: Vec<(usize, f64)>,
    ) -> Self {
        Self {
            iterations,
            converged: settled,
            termination: if settled {
                Termination::Settled
            } else {
                Termination::MaxIterations
            },
            residual,
            residual_history,
        }
    }

    /// The record of a solve that stopped after `iterations` with `residual`.
    fn new(iterations: usize, residual: f64, tolerance: f64, history: History) -> Self {
        let converged = residual < tolerance;
        Self {
            iterations,
            converged,
            termination: if converged {
                Termination::Converged
            } else {
                Termination::MaxIterations
            },
            residual,
            residual_history: history.points,
        }
    }
}

fn change(criterion: Criterion, p: &[f64], q: &[f64]) -> f64 {
    match criterion {
        Criterion::L1 => chunked_sum(p, q, |a, b| (a - b).abs()),
        Criterion::Rms => (chunked_sum(p, q, |a, b| (a - b).powi(2)) / p.len() as f64).sqrt(),
    }
}

struct History {
    points: Vec<(usize, f64)>,
    every: usize,
}

impl History {
    fn new(max_iterations: usize) -> Self {
        Self {
            points: Vec::new(),
            every: (max_iterations / 400).max(1),
        }
    }
    fn record(&mut self, iteration: usize, residual: f64, force: bool) {
        if force || iteration % self.every == 0 {
            self.points.push((iteration, residual));
        }
    }
}

/// Finds the stationary density from `start`; `frame_fraction(p)` is the probability on the
/// domain's frame over that of the interior.
pub fn solve(
    op: &dyn Transition,
    start: Vec<f64>,
    frame_fraction: &dyn Fn(&[f64]) -> f64,
    config: &SolverConfig,
    observer: &dyn Observer,
) -> Result<(Vec<f64>, Convergence), SolveError> {
    let progress = Iterations::new(observer, config.tolerance);
    match config.method {
        Method::Power => power(op, start, frame_fraction, config, &progress),
        Method::Gmres { restart } => {
            gmres(op, start, frame_fraction, config, restart.max(2), &progress)
        }
    }
}

fn check_frame(
    p: &[f64],
    frame_fraction: &dyn Fn(&[f64]) -> f64,
    config: &SolverConfig,
    iteration: usize,
) -> Result<(), SolveError> {
    let f = frame_fraction(p);
    if f > config.frame_limit {
        return Err(SolveError::OutOfDomain {
            frame_fraction: f,
            limit: config.frame_limit,
            iteration,
        });
    }
    Ok(())
}

fn power(
    op: &dyn Transition,
    mut p: Vec<f64>,
    frame_fraction: &dyn Fn(&[f64]) -> f64,
    config: &SolverConfig,
    observer: &Iterations,
) -> Result<(Vec<f64>, Convergence), SolveError> {
    normalise(&mut p).ok_or(SolveError::Diverged { iteration: 0 })?;
    let mut q = vec![0.0; p.len()];
    let mut history = History::new(config.max_iterations);
    let mut residual = f64::INFINITY;
    for it in 1..=config.max_iterations {
        op.apply(&p, &mut q);
        normalise(&mut q).ok_or(SolveError::Diverged { iteration: it })?;
        residual = change(config.criterion, &p, &q);
        std::mem::swap(&mut p, &mut q);
        let converged = residual < config.tolerance;
        history.record(it, residual, converged);
        observer.iteration(it, residual);
        if observer.cancelled() {
            return Err(SolveError::Cancelled);
        }
        if it % 50 == 0 || converged {
            check_frame(&p, frame_fraction, config, it)?;
        }
        if converged {
            return Ok((p, Convergence::new(it, residual, config.tolerance, history)));
        }
    }
    check_frame(&p, frame_fraction, config, config.max_iterations)?;
    let convergence = Convergence::new(config.max_iterations, residual, config.tolerance, history);
    Ok((p, convergence))
}

fn gmres(
    op: &dyn Transition,
    mut x: Vec<f64>,
    frame_fraction: &dyn Fn(&[f64]) -> f64,
    config: &SolverConfig,
    restart: usize,
    observer: &Iterations,
) -> Result<(Vec<f64>, Convergence), SolveError> {
    let n = x.len();
    normalise(&mut x).ok_or(SolveError::Diverged { iteration: 0 })?;
    let u = x.clone();
    let mut scratch = vec![0.0; n];
    // M v = v − P v + u Σv
    let mut apply_m = |v: &[f64], out: &mut Vec<f64>| {
        op.apply(v, out);
        let s = sum(v);
        out.iter_mut()
            .zip(v)
            .zip(&u)
            .for_each(|((o, vi), ui)| *o = vi - *o + ui * s);
    };
    let true_residual = |x: &[f64], scratch: &mut Vec<f64>| {
        op.apply(x, scratch);
        let mut px = scratch.clone();
        normalise(&mut px);
        change(config.criterion, x, &px)
    };
    let mut history = History::new(config.max_iterations);
    let mut iterations = 1;
    let mut residual = true_residual(&x, &mut scratch);
    history.record(0, residual, true);
    // The inner estimate is a 2-norm; stop a cycle once it implies the L1 target.
    let inner_target = 0.5 * config.tolerance / (n as f64).sqrt();
    while residual >= config.tolerance && iterations < config.max_iterations {
        apply_m(&x, &mut scratch);
        let r: Vec<f64> = u.iter().zip(&scratch).map(|(a, b)| a - b).collect();
        let cycle = gmres_cycle(&mut apply_m, r, restart, &mut |estimate| {
            iterations += 1;
            observer.iteration(iterations, estimate * (n as f64).sqrt());
            if observer.cancelled() {
                return Err(SolveError::Cancelled);
            }
            Ok(estimate < inner_target || iterations >= config.max_iterations)
        })
        .map_err(|e| match e {
            SolveError::Diverged { .. } => SolveError::Diverged {
                iteration: iterations,
            },
            other => other,
        })?;
        if cycle.steps == 0 {
            break;
        }
        axpy(&mut x, 1.0, &cycle.update);
        normalise(&mut x).ok_or(SolveError::Diverged {
            iteration: iterations,
        })?;
        residual = true_residual(&x, &mut scratch);
        iterations += 1;
        history.record(iterations, residual, true);
        check_frame(&x, frame_fraction, config, iterations)?;
    }
    let convergence = Convergence::new(iterations, residual, config.tolerance, history);
    Ok((x, convergence))
}

/// The stopping rule on reported quantities: from the successive changes δ of the marginal PDFs
/// (L1), the change still to come, estimated as twice the geometric tail δρ/(1 − ρ) with the
/// contraction ρ measured over `span` checks (with several rates mixed the last one seen is
/// optimistic: measured, a true remaining change 2.4× the plain estimate).
#[derive(Debug, Clone)]
pub struct Settling {
    span: usize,
    /// How many successive contraction estimates the largest is taken of.
    memory: usize,
    changes: Vec<f64>,
}

impl Settling {
    /// ρ from the last `span` checks.
    pub fn new(span: usize) -> Self {
        Self {
            span: span.max(1),
            memory: 1,
            changes: Vec::new(),
        }
    }

    /// ρ the largest of the last `memory` estimates, so that one sudden drop of the change
    /// (a mode removed by a coarse correction) does not read as a fast rate for the rest.
    pub fn cautious(mut self, memory: usize) -> Self {
        self.memory = memory.max(1);
        self
    }

    /// Records a change and returns the estimated change still to come (∞ until it can tell).
    pub fn push(&mut self, delta: f64) -> f64 {
        self.changes.push(delta);
        let (k, span) = (self.changes.len(), self.span);
        if k < span + self.memory {
            return f64::INFINITY;
        }
        let mut rho = 0.0f64;
        for back in 0..self.memory {
            let (now, before) = (
                self.changes[k - 1 - back],
                self.changes[k - 1 - back - span],
            );
            if before <= 0.0 {
                return f64::INFINITY;
            }
            rho = rho.max((now / before).powf(1.0 / span as f64));
        }
        let rho = rho.min(0.999);
        2.0 * self.changes[k - 1] * rho / (1.0 - rho)
    }
}

/// A chain aggregated into blocks for [`solve_aggregated`]: row-major `blocks × blocks`
/// transition probabilities (`matrix[dest · blocks + src]`) and the band that holds them.
#[derive(Debug, Clone)]
pub struct Coarse {
    pub blocks: usize,
    pub matrix: Vec<f64>,
    /// Largest dest − src and src − dest over the nonzeros.
    pub lower: usize,
    pub upper: usize,
}

/// An operator that can build its coarse chain (iterative aggregation–disaggregation).
pub trait Aggregate: Transition {
    /// Number of blocks and the block of every cell.
    fn blocks(&self) -> (usize, &[u32]);
    /// The chain aggregated with weights `p`, given each block's probability `mass`
    /// (uniform weights in blocks without mass).
    fn aggregate(&self, p: &[f64], mass: &[f64]) -> Coarse;
}

/// Stationary vector of a column-stochastic chain (row-major `c[i·n + j]` = P(j → i)) whose
/// nonzeros lie within a band: the most probable state (by `guess`) is fixed to 1 and the
/// remaining system, column diagonally dominant, is eliminated in band storage without
/// pivoting. Removing the pivot row and column can only narrow the band.
fn coarse_stationary(coarse: &Coarse, guess: &[f64]) -> Option<Vec<f64>> {
    let (c, n) = (&coarse.matrix, coarse.blocks);
    let pivot = (0..n).max_by(|&a, &b| guess[a].total_cmp(&guess[b]))?;
    let (lower, upper) = (coarse.lower, coarse.upper);
    // Reduced indices skip the pivot.
    let m = n - 1;
    let red = |k: usize| if k < pivot { k } else { k + 1 };
    let width = lower + upper + 1;
    // band[r][d] = A[r][r − lower + d]; fill stays within [r − lower, r + upper + lower].
    let w = width + lower;
    let mut band = vec![0.0; m * w];
    let mut rhs = vec![0.0; m];
    for r in 0..m {
        let i = red(r);
        rhs[r] = c[i * n + pivot];
        let lo = r.saturating_sub(lower);
        let hi = (r + upper).min(m - 1);
        for col in lo..=hi {
            let j = red(col);
            let a = if i == j { 1.0 } else { 0.0 } - c[i * n + j];
            band[r * w + (col + lower - r)] = a;
        }
    }
    let at = |r: usize, col: usize| r * w + (col + lower - r);
    for k in 0..m {
        let pivot_value = band[at(k, k)];
        if pivot_value.abs() < 1e-300 {
            return None;
        }
        let last_row = (k + lower).min(m - 1);
        let last_col = (k + upper + lower).min(m - 1);
        // Row k's columns k + 1 … last_col, and the same columns of each row below: contiguous
        // runs, row r's after row k's.
        let len = last_col - k;
        let (head, tail) = band.split_at_mut(at(k, k + 1) + len);
        let pivot_row = &head[head.len() - len..];
        let (rhs_head, rhs_tail) = rhs.split_at_mut(k + 1);
        let rk = rhs_head[k];
        for (r, rhs_r) in (k + 1..=last_row).zip(rhs_tail.iter_mut()) {
            let base = at(r, k) - head.len();
            let f = tail[base] / pivot_value;
            if f == 0.0 {
                continue;
            }
            tail[base] = 0.0;
            for (a, b) in tail[base + 1..base + 1 + len].iter_mut().zip(pivot_row) {
                *a -= f * b;
            }
            *rhs_r -= f * rk;
        }
    }
    let mut z = vec![0.0; m];
    for r in (0..m).rev() {
        let last_col = (r + upper + lower).min(m - 1);
        let s: f64 = (r + 1..=last_col)
            .map(|col| band[at(r, col)] * z[col])
            .sum();
        z[r] = (rhs[r] - s) / band[at(r, r)];
    }
    let mut full = vec![0.0; n];
    for r in 0..m {
        full[red(r)] = z[r].max(0.0);
    }
    full[pivot] = 1.0;
    let total: f64 = full.iter().sum();
    full.iter_mut().for_each(|v| *v /= total);
    Some(full)
}

/// Iterative aggregation–disaggregation (Takahashi; Koury–McAllister–Stewart): solve the
/// aggregated chain exactly, rescale each block to its coarse probability, then `smoothing`
/// steps of the fine operator. The slow, smooth modes that stall power iteration are removed
/// on the coarse level.
///
/// Stops by the rule on what is reported ([`Settling`]): when the change of the `marginals`
/// still to come is below `config.tolerance` (L1 of the concatenated marginal PDFs); the state's
/// own L1 change Σ|Pp − p| is the reported residual.
pub fn solve_aggregated(
    op: &dyn Aggregate,
    mut p: Vec<f64>,
    frame_fraction: &dyn Fn(&[f64]) -> f64,
    marginals: &dyn Fn(&[f64]) -> Vec<f64>,
    config: &SolverConfig,
    smoothing: usize,
    observer: &dyn Observer,
) -> Result<(Vec<f64>, Convergence), SolveError> {
    let observer = &Iterations::new(observer, config.tolerance);
    normalise(&mut p).ok_or(SolveError::Diverged { iteration: 0 })?;
    let mut q = vec![0.0; p.len()];
    let mut history = History::new(config.max_iterations);
    let mut iterations = 0;
    let mut residual = f64::INFINITY;
    let mut settling = Settling::new(1).cautious(2);
    let mut last = marginals(&p);
    let mut settled = false;
    let (blocks, block_of) = op.blocks();
    let mut count = vec![0usize; blocks];
    for &b in block_of {
        count[b as usize] += 1;
    }
    while iterations < config.max_iterations {
        // Block masses: per fixed chunk of cells, then added in order (deterministic).
        let partial: Vec<Vec<f64>> = p
            .par_chunks(16384)
            .zip(block_of.par_chunks(16384))
            .map(|(pc, bc)| {
                let mut m = vec![0.0; blocks];
                for (v, &b) in pc.iter().zip(bc) {
                    m[b as usize] += v;
                }
                m
            })
            .collect();
        let mut mass = vec![0.0; blocks];
        for m in &partial {
            mass.iter_mut().zip(m).for_each(|(a, b)| *a += b);
        }
        let coarse = op.aggregate(&p, &mass);
        if let Some(z) = coarse_stationary(&coarse, &mass) {
            p.par_chunks_mut(16384)
                .zip(block_of.par_chunks(16384))
                .for_each(|(pc, bc)| {
                    for (v, &b) in pc.iter_mut().zip(bc) {
                        let b = b as usize;
                        *v = if mass[b] > 0.0 {
                            *v * z[b] / mass[b]
                        } else {
                            z[b] / count[b] as f64
                        };
                    }
                });
            normalise(&mut p).ok_or(SolveError::Diverged {
                iteration: iterations,
            })?;
        }
        for _ in 0..smoothing.max(1) {
            op.apply(&p, &mut q);
            normalise(&mut q).ok_or(SolveError::Diverged {
                iteration: iterations,
            })?;
            residual = change(config.criterion, &p, &q);
            std::mem::swap(&mut p, &mut q);
            iterations += 1;
            observer.iteration(iterations, residual);
            if observer.cancelled() {
                return Err(SolveError::Cancelled);
            }
        }
        history.record(iterations, residual, true);
        check_frame(&p, frame_fraction, config, iterations)?;
        let now = marginals(&p);
        let delta = super::krylov::l1(&now, &last);
        last = now;
        if settling.push(delta) < config.tolerance || delta == 0.0 {
            settled = true;
            break;
        }
    }
    let convergence = Convergence::settled(iterations, residual, settled, history.points);
    Ok((p, convergence))
}

#[cfg(test)]
mod tests {
    use super::Settling;

    #[test]
    fn the_remaining_change_is_twice_the_geometric_tail_and_cautious_after_a_drop() {
        // δ = 1, 1/2, 1/4: ρ = 1/2, tail δρ/(1 − ρ) = 1/4, estimate twice that.
        let mut s = Settling::new(1);
        assert_eq!(s.push(1.0), f64::INFINITY);
        s.push(0.5);
        assert!((s.push(0.25) - 0.5).abs() < 1e-15);
        // Over two checks (power steps): δ = 1, –, 1/4 gives ρ = 1/2 per check.
        let mut s = Settling::new(2);
        s.push(1.0);
        s.push(0.6);
        assert!((s.push(0.25) - 0.5).abs() < 1e-15);
        // A sudden drop: the plain rule reads ρ = 1/900, the cautious one keeps ρ = 0.9.
        let mut plain = Settling::new(1);
        let mut cautious = Settling::new(1).cautious(2);
        for d in [1.0, 0.9] {
            plain.push(d);
            cautious.push(d);
        }
        assert!(plain.push(0.001) < 1e-5);
        assert!((cautious.push(0.001) - 2.0 * 0.001 * 0.9 / 0.1).abs() < 1e-12);
    }
}
