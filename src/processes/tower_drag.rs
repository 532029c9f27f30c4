//! Process `tower-drag`: the modal drag force R = Â v² + B̂ v + Ĉ of quadratic drag along the
//! tower and its non-Gaussian PDF (MODEL.md §7, eq. 111).

use serde::Deserialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::input::Checks;
use super::input::{
    resolve_load, resolve_structure, resolved, DiscretisationInput, Load, LoadInput, LoadRoute,
    Structure, StructureInput,
};
use super::process::{onshore_pointer, respond, Limits, Preparation, Prepared, ProcessError};
use crate::observe::Observer;
use crate::study::load::Forcing;
use crate::study::tower_drag::{TowerDragOutcome, TowerDragProblem};

/// Inputs of `tower-drag`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"structure": {"tower": "nrel5mw-thesis", "mode": 1}, "load": {"tower_drag": {"v_ref_m_per_s": 4, "sigma_v_m_per_s": 1.204}}}))]
pub struct TowerDragInputs {
    /// A tower and the mode to project on.
    pub structure: StructureInput,
    /// `tower_drag`.
    pub load: LoadInput,
    #[serde(default)]
    pub discretisation: DiscretisationInput,
    #[serde(default)]
    pub options: TowerDragOptions,
}

/// Options of `tower-drag`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TowerDragOptions {
    /// Cells of the PDF grid (default 400, at most 100 000).
    #[schema(minimum = 2, maximum = 100000)]
    pub grid_points: Option<u64>,
    /// The grid spans v within ±`std_range` σ_v (default 6).
    #[schema(exclusive_minimum = 0.0, maximum = 40.0)]
    pub std_range: Option<f64>,
}

process! {
    /// Modal force of quadratic drag along the tower
    ///
    /// Projects the drag F_i = 1/2 rho C_D d_i dz_i (V_ref (z_i/z_ref)^alpha + v)^2 on one mode:
    /// the coefficients of R = a v^2 + b v + c, its bound r_c, mean and standard deviation, and its
    /// exact (non-Gaussian) PDF for Gaussian turbulence.
    TowerDragProcess = "tower-drag", TowerDragInputs => TowerDragResults(TowerDragOutcome), prepare
}

/// The one load it takes.
const DRAG_LOAD: LoadRoute = LoadRoute::new(
    &["tower_drag"],
    "tower-drag takes a `tower_drag` load",
    Forcing::Kaimal,
);

fn prepare(raw: &TowerDragInputs, _: &Value, _: &Limits) -> Preparation {
    let mut checks = Checks::new();
    let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
    let params = match resolve_load(&raw.load, structure.as_ref(), &DRAG_LOAD, &mut checks) {
        Some(Load::TowerDrag(params)) => Some(params),
        _ => None,
    };
    let grid_points = raw.options.grid_points.unwrap_or(400);
    checks.count("/inputs/options/grid_points", grid_points, 2, 100_000);
    let std_range = raw.options.std_range.unwrap_or(6.0);
    checks.positive_at_most("/inputs/options/std_range", std_range, 40.0);
    if let Some(t) = raw.discretisation.time_step_s {
        checks.finite_value("/inputs/discretisation/time_step_s", t);
    }
    checks.finish()?;
    let (tower, mode) = match resolved(structure)? {
        Structure::Tower { model, mode } => (model, mode),
        Structure::Sdof(_) => {
            return Err(ProcessError::field(
                "/inputs/structure/sdof",
                "drag along the tower needs a tower",
            ))
        }
    };
    Ok(Box::new(TowerDragProblem {
        tower,
        mode,
        params: params.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
        grid_points: grid_points as usize,
        std_range,
    }))
}

impl Prepared for TowerDragProblem {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        respond("tower-drag", self.solve(observer), onshore_pointer)
    }
}
