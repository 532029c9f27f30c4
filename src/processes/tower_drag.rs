//! Process `tower-drag`: the modal drag force R = Â v² + B̂ v + Ĉ of quadratic drag along the
//! tower and its non-Gaussian PDF (MODEL.md §7, eq. 111).

use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use utoipa::ToSchema;

use super::inputs::{
    resolve_drag, resolve_structure, resolved, DiscretisationInput, LoadInput, Structure,
    StructureInput, TowerModel,
};
use super::process::{Limits, Prepared, Process, ProcessError};
use super::schema::json_schema;
use super::validate::{parse, Checks};
use crate::model::drag::{DragParams, ModalDrag};
use crate::observe::Observer;

/// Inputs of `tower-drag`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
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
    pub std_range: Option<f64>,
}

/// The PDF of R as cell averages on equal cells (finite at the r_c singularity).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ForcePdf {
    /// Cell centres, N.
    pub r_n: Vec<f64>,
    /// Probability of each cell over its width, 1/N.
    pub density: Vec<f64>,
    pub cell_width_n: f64,
}

/// Results document of `tower-drag`.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TowerDragResults {
    pub process: String,
    /// Â, N/(m/s)².
    pub a: f64,
    /// B̂, N/(m/s).
    pub b: f64,
    /// Ĉ, N.
    pub c: f64,
    /// r_c = Ĉ − B̂²/(4Â): the bound of R's support.
    pub r_c_n: f64,
    pub mean_n: f64,
    pub std_n: f64,
    pub pdf: ForcePdf,
    /// Probability the grid holds (the rest lies beyond ±std_range σ_v).
    pub probability_on_grid: f64,
    pub warnings: Vec<String>,
    #[schema(value_type = Object)]
    pub settings: Value,
}

pub struct TowerDragProcess;

struct TowerDragRun {
    tower: TowerModel,
    mode: usize,
    params: DragParams,
    grid_points: usize,
    std_range: f64,
}

impl Process for TowerDragProcess {
    fn id(&self) -> &'static str {
        "tower-drag"
    }
    fn title(&self) -> &'static str {
        "Modal force of quadratic drag along the tower"
    }
    fn description(&self) -> &'static str {
        "Projects the drag F_i = 1/2 rho C_D d_i dz_i (V_ref (z_i/z_ref)^alpha + v)^2 on one \
         mode: the coefficients of R = a v^2 + b v + c, its bound r_c, mean and standard \
         deviation, and its exact (non-Gaussian) PDF for Gaussian turbulence."
    }
    fn inputs_schema(&self) -> Value {
        json_schema::<TowerDragInputs>()
    }
    fn outputs_schema(&self) -> Value {
        json_schema::<TowerDragResults>()
    }
    fn prepare(&self, inputs: &Value, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
        let raw: TowerDragInputs = parse(inputs)?;
        let mut checks = Checks::new();
        let structure = resolve_structure(&raw.structure, &raw.discretisation, &mut checks);
        let params = match &raw.load {
            LoadInput::TowerDrag(d) => Some(resolve_drag(d, structure.as_ref(), &mut checks)),
            other => {
                checks.error(
                    format!("/inputs/load/{}", other.kind()),
                    "tower-drag takes a `tower_drag` load",
                );
                None
            }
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
        Ok(Box::new(TowerDragRun {
            tower,
            mode,
            params: params.ok_or_else(|| ProcessError::field("/inputs/load", "invalid load"))?,
            grid_points: grid_points as usize,
            std_range,
        }))
    }
}

impl Prepared for TowerDragRun {
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        progress.report(0.0, "modal analysis");
        let analysis = self.tower.analyse()?;
        let mode = analysis.mode(self.mode)?;
        let drag = ModalDrag::project(&analysis.lumped, &mode.shape, &self.params);
        let mut warnings = analysis.warnings.clone();
        if drag.a == 0.0 && drag.b == 0.0 {
            return Err(ProcessError::field(
                "/inputs/structure/mode",
                "this mode takes no drag force (its projection vanishes)",
            ));
        }
        if drag.a < 0.0 {
            warnings.push(
                "Â < 0 for this mode: R is bounded above by r_c and its PDF extends downwards"
                    .into(),
            );
        }
        let (lo, hi) = drag.support(self.std_range);
        let (centres, density, held) = drag.cell_densities(lo, hi, self.grid_points);
        let results = TowerDragResults {
            process: "tower-drag".into(),
            a: drag.a,
            b: drag.b,
            c: drag.c,
            r_c_n: drag.critical_force_n(),
            mean_n: drag.mean_n(),
            std_n: drag.std_n(),
            pdf: ForcePdf {
                cell_width_n: (hi - lo) / self.grid_points as f64,
                r_n: centres,
                density,
            },
            probability_on_grid: held,
            warnings,
            settings: json!({
                "tower": self.tower,
                "mode": self.mode,
                "drag": self.params,
                "grid_points": self.grid_points,
                "std_range": self.std_range,
            }),
        };
        progress.report(1.0, "done");
        Ok(serde_json::to_value(results).expect("results serialise"))
    }
}
