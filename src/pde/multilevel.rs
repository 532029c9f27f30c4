//! The default stationary solver: nested iteration over a hierarchy of grids with a stopping
//! rule tied to what is reported.
//!
//! The grids share the fine grid's bounds with about half the cells per state axis at each
//! coarser level. The coarsest level starts from the warm start; each finer level starts from the
//! better (by residual) of the coarser solution interpolated onto it and the warm start. Each level
//! iterates p ← P p (two vectors: it fits grids where a Krylov basis would not) and stops once the
//! change still to come in the reported marginal PDFs — the last change between checks times
//! ρ/(1 − ρ), ρ the observed contraction — is a small fraction of that level's discretisation
//! error, estimated from the difference between its marginals and the coarser level's
//! (second-order: |m_h − m_2h|/3). Iterating beyond that changes the answer by less than the grid
//! already gets wrong; a tighter floor (`tolerance`) bounds it from below.

use std::time::Instant;

use rayon::prelude::*;
use serde::Serialize;

use super::error::SolveError;
use super::grid::Axis;
use super::krylov::{axpy, dot, gmres_cycle, l1, normalise, CHUNK};
use super::progress::Iterations;
use super::solver::{Convergence, Settling};
use super::stats::StateGrid;
use super::Transition;

/// Operator applications between two looks at the marginals.
pub const CHECK_EVERY: usize = 10;

/// Settings of the multilevel solve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MultilevelConfig {
    /// Stop a level when the predicted remaining L1 change of its marginals is below
    /// `fraction` × its discretisation-error estimate …
    pub fraction: f64,
    /// … but never above `ceiling` nor below `floor` (L1 of the concatenated marginals).
    pub floor: f64,
    pub ceiling: f64,
    /// Operator applications allowed over all levels.
    pub max_iterations: usize,
    /// Fail when the frame holds more than this fraction of the interior.
    pub frame_limit: f64,
}

/// What one level did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelReport {
    /// Cells per state axis: x, v and (AR(1)) F.
    pub cells: Vec<usize>,
    /// Power steps, or V-cycles.
    pub iterations: usize,
    /// Operator applications of this level and, within V-cycles, of the coarser ones weighted
    /// by their share of this level's cells.
    pub fine_equivalent_applications: f64,
    pub seconds: f64,
    /// `warm start` or `coarser level`, then how the level iterated.
    pub start: String,
    /// The stopping target for this level (L1 of the marginals).
    pub target: f64,
    /// Predicted change still to come when it stopped.
    pub remaining_estimate: f64,
    /// Discretisation-error estimate of the marginals (L1), from the coarser level.
    pub discretisation_estimate: Option<f64>,
    /// Displacement σ at this level.
    pub std_m: f64,
}

/// Grids of the hierarchy, coarsest first, ending with `fine`: state axes halved while every
/// one keeps at least `min_cells` cells (and never fewer than four), at most `max_levels` grids.
pub fn hierarchy(fine: StateGrid, min_cells: usize, max_levels: usize) -> Vec<StateGrid> {
    let min_cells = min_cells.max(4);
    let halve = |a: Axis| Axis::new(a.min, a.max, (a.cells - 1).div_ceil(2) + 1);
    let mut levels = vec![fine];
    while levels.len() < max_levels {
        let g = levels[levels.len() - 1];
        let next = StateGrid {
            x: halve(g.x),
            v: halve(g.v),
            f: g.f.map(halve),
        };
        let axes = [Some(next.x), Some(next.v), next.f];
        if axes.iter().flatten().any(|a| a.cells < min_cells) {
            break;
        }
        levels.push(next);
    }
    levels.reverse();
    levels
}

/// Four-point Lagrange interpolation of a density given at `from`'s centres onto `to`'s
/// centres (same bounds): for each target index, the first source node and four weights.
/// Every level of [`hierarchy`] has at least four cells per axis.
fn interpolation(from: &Axis, to: &Axis) -> Vec<(usize, [f64; 4])> {
    let n = from.cells;
    assert!(n >= 4, "four-point interpolation from {n} cells");
    (0..to.cells)
        .map(|i| {
            let g = from.position(to.centre(i));
            let first = (g.floor() as i64 - 1).clamp(0, n as i64 - 4) as usize;
            let t = g - first as f64;
            let d = [t, t - 1.0, t - 2.0, t - 3.0];
            let w = [
                -d[1] * d[2] * d[3] / 6.0,
                d[0] * d[2] * d[3] / 2.0,
                -d[0] * d[1] * d[3] / 2.0,
                d[0] * d[1] * d[2] / 6.0,
            ];
            (first, w)
        })
        .collect()
}

/// Probabilities on `from` (cells of `from`) interpolated as a density onto `to`, along one
/// axis of a row-major block: `outer` blocks of `n_from × inner` values.
fn along(p: &[f64], outer: usize, inner: usize, from: &Axis, to: &Axis) -> Vec<f64> {
    let table = interpolation(from, to);
    let ratio = to.spacing() / from.spacing();
    let (nf, nt) = (from.cells, to.cells);
    let mut out = vec![0.0; outer * nt * inner];
    out.par_chunks_mut(nt * inner)
        .zip(p.par_chunks(nf * inner))
        .for_each(|(dst, src)| {
            for (i, (first, w)) in table.iter().enumerate() {
                let row = &mut dst[i * inner..(i + 1) * inner];
                for (k, wk) in w.iter().enumerate() {
                    let s = &src[(first + k) * inner..(first + k + 1) * inner];
                    for (d, v) in row.iter_mut().zip(s) {
                        *d += wk * ratio * v;
                    }
                }
            }
        });
    out
}

/// A density on `from` carried onto `to` (same bounds), axis by axis.
pub fn prolong(from: &StateGrid, p: &[f64], to: &StateGrid) -> Vec<f64> {
    let (fs, ts) = (from.slices(), to.slices());
    // v: innermost.
    let a = along(p, fs * from.x.cells, 1, &from.v, &to.v);
    // x: blocks of n_v values.
    let b = along(&a, fs, to.v.cells, &from.x, &to.x);
    match (from.f, to.f) {
        (Some(ff), Some(tf)) => along(&b, 1, to.x.cells * to.v.cells, &ff, &tf),
        _ => {
            debug_assert_eq!(fs, ts);
            b
        }
    }
}

/// The transpose of [`along`] without the spacing ratio: values on `fine` summed onto
/// `coarse` with the interpolation weights, so that the total is kept.
fn restrict_along(r: &[f64], outer: usize, inner: usize, fine: &Axis, coarse: &Axis) -> Vec<f64> {
    let table = interpolation(coarse, fine);
    let (nf, nc) = (fine.cells, coarse.cells);
    let mut out = vec![0.0; outer * nc * inner];
    out.par_chunks_mut(nc * inner)
        .zip(r.par_chunks(nf * inner))
        .for_each(|(dst, src)| {
            for (i, (first, w)) in table.iter().enumerate() {
                let s = &src[i * inner..(i + 1) * inner];
                for (k, wk) in w.iter().enumerate() {
                    let d = &mut dst[(first + k) * inner..(first + k + 1) * inner];
                    for (dv, sv) in d.iter_mut().zip(s) {
                        *dv += wk * sv;
                    }
                }
            }
        });
    out
}

/// A residual on `fine` carried to `coarse` (its total kept), axis by axis.
pub fn restrict(fine: &StateGrid, r: &[f64], coarse: &StateGrid) -> Vec<f64> {
    let fs = fine.slices();
    let a = restrict_along(r, fs * fine.x.cells, 1, &fine.v, &coarse.v);
    let b = restrict_along(&a, fs, coarse.v.cells, &fine.x, &coarse.x);
    match (fine.f, coarse.f) {
        (Some(ff), Some(cf)) => restrict_along(&b, 1, coarse.x.cells * coarse.v.cells, &ff, &cf),
        _ => b,
    }
}

/// e ← P e + rhs, `steps` times: Richardson on (I − P) e = rhs (`q` is scratch).
fn smooth(op: &dyn Transition, e: &mut Vec<f64>, rhs: &[f64], steps: usize, q: &mut Vec<f64>) {
    for _ in 0..steps {
        op.apply(e, q);
        q.par_chunks_mut(CHUNK)
            .zip(rhs.par_chunks(CHUNK))
            .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x += y));
        std::mem::swap(e, q);
    }
}

/// rhs − (I − P) e.
fn defect(op: &dyn Transition, e: &[f64], rhs: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; e.len()];
    op.apply(e, &mut out);
    out.par_chunks_mut(CHUNK)
        .zip(rhs.par_chunks(CHUNK).zip(e.par_chunks(CHUNK)))
        .for_each(|(o, (r, x))| {
            o.iter_mut()
                .zip(r.iter().zip(x))
                .for_each(|(ov, (rv, xv))| *ov += rv - xv)
        });
    out
}

/// Restarted GMRES for (I − P) e = rhs from e = 0 (Σ rhs = 0: the Krylov space stays in the
/// Σ = 0 subspace, where I − P is regular). Stops at `relative` reduction of the defect or after
/// `max_applications`. Returns e and the applications used.
fn gmres_correction(
    op: &dyn Transition,
    rhs: &[f64],
    restart: usize,
    relative: f64,
    max_applications: usize,
    cancelled: &dyn Fn() -> bool,
) -> Result<(Vec<f64>, usize), SolveError> {
    let mut e = vec![0.0; rhs.len()];
    let target = relative * dot(rhs, rhs).sqrt();
    if target == 0.0 {
        return Ok((e, 0));
    }
    // w = (I − P) v
    let mut apply = |v: &[f64], out: &mut Vec<f64>| {
        op.apply(v, out);
        out.iter_mut().zip(v).for_each(|(o, x)| *o = x - *o);
    };
    let mut used = 0;
    while used < max_applications {
        let r = defect(op, &e, rhs);
        used += 1;
        if dot(&r, &r).sqrt() <= target {
            break;
        }
        let cycle = gmres_cycle(&mut apply, r, restart, &mut |estimate| {
            used += 1;
            if cancelled() {
                return Err(SolveError::Cancelled);
            }
            Ok(estimate <= target || used >= max_applications)
        })
        .map_err(|err| match err {
            SolveError::Diverged { .. } => SolveError::Diverged { iteration: used },
            other => other,
        })?;
        axpy(&mut e, 1.0, &cycle.update);
        if cycle.steps == 0 || cycle.estimate <= target {
            break;
        }
    }
    Ok((e, used))
}

/// Settings of a V-cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CycleConfig {
    /// Richardson steps before and after each coarse correction.
    pub pre_smoothing: usize,
    pub post_smoothing: usize,
    /// Krylov vectors of the coarsest level's GMRES and its defect reduction.
    pub coarse_restart: usize,
    pub coarse_reduction: f64,
    pub coarse_max_applications: usize,
}

/// One V-cycle for (I − P_ℓ) e = rhs from e = 0; `work` counts operator applications weighted
/// by each level's share of the fine level's cells.
fn vcycle(
    grids: &[StateGrid],
    ops: &[Box<dyn Transition>],
    level: usize,
    rhs: &[f64],
    config: &CycleConfig,
    work: &mut f64,
    cancelled: &dyn Fn() -> bool,
) -> Result<Vec<f64>, SolveError> {
    let fine_cells = ops[ops.len() - 1].cells() as f64;
    let share = ops[level].cells() as f64 / fine_cells;
    if level == 0 {
        let (e, used) = gmres_correction(
            ops[0].as_ref(),
            rhs,
            config.coarse_restart,
            config.coarse_reduction,
            config.coarse_max_applications,
            cancelled,
        )?;
        *work += used as f64 * share;
        return Ok(e);
    }
    let op = ops[level].as_ref();
    let mut e = vec![0.0; rhs.len()];
    let mut q = vec![0.0; rhs.len()];
    smooth(op, &mut e, rhs, config.pre_smoothing, &mut q);
    let d = defect(op, &e, rhs);
    *work += (config.pre_smoothing + 1) as f64 * share;
    let coarse_rhs = restrict(&grids[level], &d, &grids[level - 1]);
    let correction = vcycle(grids, ops, level - 1, &coarse_rhs, config, work, cancelled)?;
    let carried = prolong(&grids[level - 1], &correction, &grids[level]);
    e.par_chunks_mut(CHUNK)
        .zip(carried.par_chunks(CHUNK))
        .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x += y));
    smooth(op, &mut e, rhs, config.post_smoothing, &mut q);
    *work += config.post_smoothing as f64 * share;
    if cancelled() {
        return Err(SolveError::Cancelled);
    }
    Ok(e)
}

/// The marginals of x, v (and F), concatenated, each summing to the density's total.
pub fn marginals(grid: &StateGrid, p: &[f64]) -> Vec<f64> {
    let (px, pv, pf) = grid.marginals(p);
    let mut all = px;
    all.extend(pv);
    if let Some(pf) = pf {
        all.extend(pf);
    }
    all
}

/// Marginals of `from` interpolated onto `to`'s axes, concatenated like [`marginals`].
fn marginals_onto(from: &StateGrid, m: &[f64], to: &StateGrid) -> Vec<f64> {
    let (nx, nv) = (from.x.cells, from.v.cells);
    let mut out = along(&m[..nx], 1, 1, &from.x, &to.x);
    out.extend(along(&m[nx..nx + nv], 1, 1, &from.v, &to.v));
    if let (Some(ff), Some(tf)) = (from.f, to.f) {
        out.extend(along(&m[nx + nv..], 1, 1, &ff, &tf));
    }
    out
}

/// Solves level by level. `build` makes the operator of a grid, `warm` its warm start. With
/// `cycles`, every level but the coarsest is solved by V-cycles over the levels below it (coarse-grid correction
/// of the Richardson iteration, GMRES on the coarsest grid) instead of p ← P p.
pub fn solve(
    levels: &[StateGrid],
    build: &dyn Fn(&StateGrid) -> Box<dyn Transition>,
    warm: &dyn Fn(&StateGrid) -> Vec<f64>,
    config: &MultilevelConfig,
    cycles: Option<&CycleConfig>,
    observer: &Iterations,
) -> Result<(Vec<f64>, Convergence, Vec<LevelReport>), SolveError> {
    let mut reports = Vec::with_capacity(levels.len());
    let mut ops: Vec<Box<dyn Transition>> = Vec::with_capacity(levels.len());
    let mut total = 0usize;
    let mut history = Vec::new();
    let mut previous: Option<(StateGrid, Vec<f64>, Vec<f64>)> = None;
    let mut residual = f64::NAN;
    let mut all_settled = true;
    let cancelled = || observer.cancelled();
    // Each level's part of the progress, in proportion to its cells (an operator application
    // costs in proportion to them).
    let all_cells: f64 = levels.iter().map(|g| g.len() as f64).sum();
    let mut cells_before = 0.0;
    for (index, grid) in levels.iter().enumerate() {
        let t0 = Instant::now();
        let fine = index + 1 == levels.len();
        let observer = observer.part(cells_before / all_cells, grid.len() as f64 / all_cells);
        cells_before += grid.len() as f64;
        observer.stage(
            0.05,
            &format!(
                "level {} of {}: building the transition operator",
                index + 1,
                levels.len()
            ),
        );
        ops.push(build(grid));
        let op = ops[index].as_ref();
        let n = op.cells();
        let mut q = vec![0.0; n];
        // The start: the warm start, or the coarser solution if its residual is smaller.
        let mut p = warm(grid);
        normalise(&mut p).ok_or(SolveError::Diverged { iteration: total })?;
        let mut start = "warm start";
        if let Some((coarse_grid, coarse_p, _)) = &previous {
            let mut carried = prolong(coarse_grid, coarse_p, grid);
            if normalise(&mut carried).is_some() {
                op.apply(&p, &mut q);
                normalise(&mut q);
                let r_warm = l1(&p, &q);
                op.apply(&carried, &mut q);
                normalise(&mut q);
                let r_carried = l1(&carried, &q);
                total += 2;
                if r_carried < r_warm {
                    p = carried;
                    start = "coarser level";
                }
            }
        }
        let coarse_marginals = previous
            .as_ref()
            .map(|(g, _, m)| marginals_onto(g, m, grid));
        let cycle = cycles.filter(|_| index >= 1);
        let check_every = if cycle.is_some() { 1 } else { CHECK_EVERY };
        let mut last = marginals(grid, &p);
        let mut settling = Settling::new(if cycle.is_some() { 1 } else { 2 });
        let mut iterations = 0usize;
        let mut target = config.ceiling;
        let mut remaining = f64::INFINITY;
        let mut estimate = None;
        let mut settled = false;
        let mut work = 0.0f64;
        while total < config.max_iterations {
            if let Some(cycle) = cycle {
                // r = P p − p, then p += e with (I − P) e = r by one V-cycle.
                op.apply(&p, &mut q);
                let r: Vec<f64> = q.iter().zip(&p).map(|(a, b)| a - b).collect();
                residual = r.iter().map(|v| v.abs()).sum();
                let mut used = 1.0;
                let e = vcycle(levels, &ops, index, &r, cycle, &mut used, &cancelled)?;
                p.par_chunks_mut(CHUNK)
                    .zip(e.par_chunks(CHUNK))
                    .for_each(|(a, b)| a.iter_mut().zip(b).for_each(|(x, y)| *x += y));
                normalise(&mut p).ok_or(SolveError::Diverged { iteration: total })?;
                work += used;
                total = total.max(1) + used.ceil() as usize;
            } else {
                op.apply(&p, &mut q);
                normalise(&mut q).ok_or(SolveError::Diverged { iteration: total })?;
                std::mem::swap(&mut p, &mut q);
                total += 1;
                work += 1.0;
            }
            iterations += 1;
            if observer.cancelled() {
                return Err(SolveError::Cancelled);
            }
            if iterations % check_every != 0 {
                continue;
            }
            if cycle.is_none() {
                residual = l1(&p, &q);
            }
            // A coarse level's numerical diffusion widens the density (LC 2 at 4 m/s puts
            // 1.06e-3 on the frame of a 31-cell level and 6e-6 on the 61-cell grid): coarser
            // levels, which only start the next one, are held to a limit ten times looser.
            let frame = grid.frame_fraction(&p);
            let limit = if fine {
                config.frame_limit
            } else {
                10.0 * config.frame_limit
            };
            if frame > limit {
                return Err(SolveError::OutOfDomain {
                    frame_fraction: frame,
                    limit,
                    iteration: total,
                });
            }
            let now = marginals(grid, &p);
            let delta: f64 = now.iter().zip(&last).map(|(a, b)| (a - b).abs()).sum();
            last = now;
            // Discretisation error of this level's marginals, from the coarser level's.
            estimate = coarse_marginals
                .as_ref()
                .map(|c| last.iter().zip(c).map(|(a, b)| (a - b).abs()).sum::<f64>() / 3.0);
            // Coarser levels only start the next one and estimate its discretisation error:
            // ten times looser.
            target = if fine {
                estimate
                    .map_or(config.ceiling, |d| config.fraction * d)
                    .clamp(config.floor, config.ceiling)
            } else {
                (10.0 * config.ceiling).max(config.floor)
            };
            // Contraction per check (over two checks for the power steps).
            remaining = settling.push(delta);
            if fine {
                history.push((total, residual));
            }
            observer.iteration_towards(total, remaining, target);
            if remaining < target || delta == 0.0 {
                settled = true;
                break;
            }
        }
        all_settled &= settled;
        let (_, std_m) = super::stats::moments(&grid.x.centres(), &grid.marginals(&p).0);
        reports.push(LevelReport {
            cells: [
                Some(grid.x.cells),
                Some(grid.v.cells),
                grid.f.map(|f| f.cells),
            ]
            .into_iter()
            .flatten()
            .collect(),
            iterations,
            fine_equivalent_applications: work,
            seconds: t0.elapsed().as_secs_f64(),
            start: if cycle.is_some() {
                format!("{start}, then V-cycles")
            } else {
                start.into()
            },
            target,
            remaining_estimate: remaining,
            discretisation_estimate: estimate,
            std_m,
        });
        let marg = marginals(grid, &p);
        previous = Some((*grid, p, marg));
        if !settled && total >= config.max_iterations {
            break;
        }
    }
    let (grid, p, _) = previous.expect("at least one level");
    let reached_fine = grid == levels[levels.len() - 1];
    let p = if reached_fine {
        p
    } else {
        let mut carried = prolong(&grid, &p, &levels[levels.len() - 1]);
        normalise(&mut carried).ok_or(SolveError::Diverged { iteration: total })?;
        carried
    };
    let converged = all_settled && reached_fine;
    let convergence = Convergence::settled(total, residual, converged, history);
    Ok((p, convergence, reports))
}
