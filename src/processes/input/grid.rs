//! The PDE's `discretisation.grid` and `options` (API.md): the state and force axes, the
//! solver's settings, a transient's start and times — checked by pointer into the engine's
//! specifications.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::validate::Checks;
use crate::pde::engine::{AxisSpec, GridSpec, SolveOptions, TransientSpec, TransientStart};
pub use crate::pde::engine::{CriterionChoice, Scheme, SolverChoice, WarmStart, MAX_AXIS_CELLS};
pub use crate::study::pde::MAX_TRANSIENT_WORK;

/// The state and force grids: absolute values, mean included; centres spaced evenly from
/// `min` to `max` inclusive.
#[derive(Debug, Clone, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct GridInput {
    /// Displacement, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub x: Option<AxisInput>,
    /// Velocity, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub v: Option<AxisInput>,
    /// Force, N (white forcing: the force cells; AR(1): the force state).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub force: Option<AxisInput>,
    /// AR(1) innovations Z, N, absolute like every axis: Z ~ N((1 − φ)μ, σ_Z²), so its cells
    /// centre on (1 − φ)μ, not on zero. Example: φ 0.7, mean 30 N, noise variance 12.75 N² →
    /// Z ~ N(9, 3.571²), e.g. `{"min": -9, "max": 27, "cells": 73}`; the thesis' zero-centred
    /// −12.5 … 12.5 holds 0.85 of it and is refused, with the bounds that would hold 1 − 1e-6.
    /// Left out: (1 − φ)μ ± 5σ_Z.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub noise: Option<AxisInput>,
}

/// One axis; every member optional.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AxisInput {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    #[schema(minimum = 3, maximum = 4001)]
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cells: Option<u64>,
}

/// Options of `pde`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PdeOptions {
    pub solver: Option<SolverChoice>,
    /// `multilevel`: the floor of each level's target on the L1 change of the marginal PDFs
    /// still to come (default 1e-7; the target is a quarter of the discretisation error, at most
    /// 1e-5). `aggregation`: that target itself (default 1e-5). `gmres` and `power`: the state's
    /// change per step, L1 (default 1e-8 moment, 1e-10 simple) or RMS (1e-14).
    #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
    pub tolerance: Option<f64>,
    pub criterion: Option<CriterionChoice>,
    /// Operator applications allowed (default 20 000, at most 1 000 000).
    #[schema(minimum = 1, maximum = 1000000)]
    pub max_iterations: Option<u64>,
    /// Krylov vectors per GMRES cycle (default 30).
    #[schema(minimum = 2, maximum = 200)]
    pub restart: Option<u64>,
    pub warm_start: Option<WarmStart>,
    /// Evolve the density in time instead of solving for the stationary one.
    pub transient: Option<TransientInput>,
}

/// `options.transient`: the density after each of `times_s` from `start`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TransientInput {
    /// Default `"rest"` (x = 0, v = 0; for AR(1) forcing F starts in its stationary law).
    pub start: Option<TransientStartInput>,
    /// Times, s, non-decreasing, rounded to whole time steps; 1 to 200 of them.
    #[schema(example = json!([0.5, 1, 2, 5, 10, 30]))]
    #[schema(min_items = 1, max_items = 200)]
    pub times_s: Vec<f64>,
}

/// Where a transient starts.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TransientStartInput {
    /// At rest at x = 0.
    Rest,
    /// At a point (v default 0).
    Point { x_m: f64, v_m_per_s: Option<f64> },
    /// Independent Gaussians in x and v (mean velocity default 0).
    Gaussian {
        mean_m: f64,
        std_m: f64,
        mean_m_per_s: Option<f64>,
        std_m_per_s: f64,
    },
    /// A joint density, as a results document's `joint_pdf` (row per x).
    Pdf {
        x_m: Vec<f64>,
        v_m_per_s: Vec<f64>,
        density: Vec<Vec<f64>>,
    },
    /// An earlier successful job's stationary `joint_pdf`, by job id (the service replaces it
    /// with that `pdf` when the job is submitted).
    Job(String),
}

/// Most times of a transient.
pub const MAX_TRANSIENT_TIMES: usize = 200;
/// Most time steps of a transient.
pub const MAX_TRANSIENT_STEPS: usize = 1_000_000;

impl AxisInput {
    fn spec(a: Option<&AxisInput>) -> AxisSpec {
        a.map_or_else(AxisSpec::default, |a| AxisSpec {
            min: a.min,
            max: a.max,
            cells: a.cells.map(|c| c as usize),
        })
    }
}

fn check_axis(name: &str, a: Option<&AxisInput>, checks: &mut Checks) {
    let Some(a) = a else { return };
    let p = format!("/inputs/discretisation/grid/{name}");
    if let Some(c) = a.cells {
        checks.count(&format!("{p}/cells"), c, 3, MAX_AXIS_CELLS as u64);
    }
    for (k, v) in [("min", a.min), ("max", a.max)] {
        if let Some(v) = v {
            checks.finite_value(&format!("{p}/{k}"), v);
        }
    }
    if let (Some(lo), Some(hi)) = (a.min, a.max) {
        if lo.is_finite() && hi.is_finite() && lo >= hi {
            checks.error(
                format!("{p}/max"),
                format!("must exceed min ({lo}), got {hi}"),
            );
        }
    }
}

/// Checks a transient's times: 1 to 200 of them, finite, non-negative, not decreasing, the last
/// within the step limit.
fn check_times(times_s: &[f64], dt: f64, checks: &mut Checks) {
    let p = "/inputs/options/transient";
    if times_s.is_empty() || times_s.len() > MAX_TRANSIENT_TIMES {
        checks.error(
            format!("{p}/times_s"),
            format!(
                "needs 1 to {MAX_TRANSIENT_TIMES} times, got {}",
                times_s.len()
            ),
        );
    } else if let Some(i) = times_s.iter().position(|v| !v.is_finite() || *v < 0.0) {
        checks.error(
            format!("{p}/times_s/{i}"),
            "must be a finite, non-negative time",
        );
    } else if let Some(i) = times_s.windows(2).position(|w| w[1] < w[0]) {
        checks.error(format!("{p}/times_s/{}", i + 1), "times must not decrease");
    } else if dt > 0.0 {
        let last = (times_s[times_s.len() - 1] / dt).round();
        if last > MAX_TRANSIENT_STEPS as f64 {
            checks.error(
                format!("{p}/times_s/{}", times_s.len() - 1),
                format!("{last} steps of {dt} s exceed the limit of {MAX_TRANSIENT_STEPS}"),
            );
        }
    }
}

/// A transient's start (default at rest), checked; `None` for a job reference, which only the
/// service resolves.
fn resolve_start(
    start: Option<&TransientStartInput>,
    checks: &mut Checks,
) -> Option<TransientStart> {
    let q = "/inputs/options/transient/start";
    Some(match start.cloned().unwrap_or(TransientStartInput::Rest) {
        TransientStartInput::Rest => TransientStart::Point {
            x_m: 0.0,
            v_m_per_s: 0.0,
        },
        TransientStartInput::Point { x_m, v_m_per_s } => {
            checks.finite_value(&format!("{q}/point/x_m"), x_m);
            let v = v_m_per_s.unwrap_or(0.0);
            checks.finite_value(&format!("{q}/point/v_m_per_s"), v);
            TransientStart::Point { x_m, v_m_per_s: v }
        }
        TransientStartInput::Gaussian {
            mean_m,
            std_m,
            mean_m_per_s,
            std_m_per_s,
        } => {
            checks.finite_value(&format!("{q}/gaussian/mean_m"), mean_m);
            checks.positive(&format!("{q}/gaussian/std_m"), std_m);
            let mv = mean_m_per_s.unwrap_or(0.0);
            checks.finite_value(&format!("{q}/gaussian/mean_m_per_s"), mv);
            checks.positive(&format!("{q}/gaussian/std_m_per_s"), std_m_per_s);
            TransientStart::Gaussian {
                mean_m,
                std_m,
                mean_m_per_s: mv,
                std_m_per_s,
            }
        }
        TransientStartInput::Pdf {
            x_m,
            v_m_per_s,
            density,
        } => {
            let r = format!("{q}/pdf");
            for (name, axis) in [("x_m", &x_m), ("v_m_per_s", &v_m_per_s)] {
                if axis.len() < 2 || axis.len() > 1001 {
                    checks.error(format!("{r}/{name}"), "needs 2 to 1001 points");
                } else if let Some(i) = axis.iter().position(|v| !v.is_finite()) {
                    checks.error(format!("{r}/{name}/{i}"), "must be a finite number");
                } else if let Some(i) = axis.windows(2).position(|w| w[1] <= w[0]) {
                    checks.error(format!("{r}/{name}/{}", i + 1), "must increase");
                }
            }
            if density.len() != x_m.len() {
                checks.error(format!("{r}/density"), "needs one row per x_m");
            } else if let Some(i) = density.iter().position(|row| row.len() != v_m_per_s.len()) {
                checks.error(format!("{r}/density/{i}"), "needs one value per v_m_per_s");
            } else if let Some((i, j)) = density.iter().enumerate().find_map(|(i, row)| {
                row.iter()
                    .position(|d| !d.is_finite() || *d < 0.0)
                    .map(|j| (i, j))
            }) {
                checks.error(
                    format!("{r}/density/{i}/{j}"),
                    "must be a finite, non-negative number",
                );
            } else if density.iter().flatten().all(|d| *d == 0.0) {
                checks.error(format!("{r}/density"), "is zero everywhere");
            }
            TransientStart::Pdf {
                x_m,
                v_m_per_s,
                density,
            }
        }
        TransientStartInput::Job(_) => {
            checks.error(
                format!("{q}/job"),
                "a job reference is resolved by the service when a job is submitted; `stochtower run` takes the job's `joint_pdf` as `pdf`",
            );
            return None;
        }
    })
}

/// Checks `options.transient` and turns its times into steps of Δt.
pub fn check_transient(t: &TransientInput, dt: f64, checks: &mut Checks) -> Option<TransientSpec> {
    let before = checks.len();
    check_times(&t.times_s, dt, checks);
    let start = resolve_start(t.start.as_ref(), checks)?;
    if checks.len() > before || !(dt > 0.0 && dt.is_finite()) {
        return None;
    }
    let steps = t
        .times_s
        .iter()
        .map(|t| (t / dt).round() as usize)
        .collect();
    Some(TransientSpec { start, steps })
}

/// Checks the grid's axes and returns what they give.
pub fn resolve_grid(grid: &GridInput, checks: &mut Checks) -> GridSpec {
    for (name, axis) in [
        ("x", grid.x.as_ref()),
        ("v", grid.v.as_ref()),
        ("force", grid.force.as_ref()),
        ("noise", grid.noise.as_ref()),
    ] {
        check_axis(name, axis, checks);
    }
    GridSpec {
        x: AxisInput::spec(grid.x.as_ref()),
        v: AxisInput::spec(grid.v.as_ref()),
        force: AxisInput::spec(grid.force.as_ref()),
        noise: AxisInput::spec(grid.noise.as_ref()),
    }
}

/// Checks the solver's options and returns them.
pub fn resolve_options(o: &PdeOptions, checks: &mut Checks) -> SolveOptions {
    if let Some(t) = o.tolerance {
        checks.positive_at_most("/inputs/options/tolerance", t, 1.0);
    }
    if let Some(m) = o.max_iterations {
        checks.count("/inputs/options/max_iterations", m, 1, 1_000_000);
    }
    if let Some(r) = o.restart {
        checks.count("/inputs/options/restart", r, 2, 200);
    }
    SolveOptions {
        solver: o.solver.unwrap_or_default(),
        tolerance: o.tolerance,
        criterion: o.criterion.unwrap_or_default(),
        max_iterations: o.max_iterations.map(|m| m as usize),
        restart: o.restart.map(|r| r as usize),
        warm_start: o.warm_start.unwrap_or_default(),
    }
}

/// Checks that the grid's noise axis and the solver fit the forcing.
pub fn check_forcing(
    ar1: bool,
    scheme: Scheme,
    grid: &GridInput,
    options: &SolveOptions,
    checks: &mut Checks,
) {
    if !ar1 && grid.noise.is_some() {
        checks.error(
            "/inputs/discretisation/grid/noise",
            "noise cells apply to AR(1) forcing only",
        );
    }
    if options.solver == SolverChoice::Aggregation && (ar1 || scheme != Scheme::Simple) {
        checks.error(
            "/inputs/options/solver",
            "aggregation is implemented for the simple scheme with white forcing",
        );
    }
}
