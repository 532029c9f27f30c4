//! Quadratic drag along the tower projected on one mode (MODEL.md §7, eq. 111): the
//! coefficients of the modal force R = Â v² + B̂ v + Ĉ, its bound r_c, mean and σ, and its exact
//! non-Gaussian PDF for Gaussian turbulence as cell averages.

use serde::Serialize;
use utoipa::ToSchema;

use super::error::{Part, StudyError};
use crate::model::drag::DragParams;
use crate::model::structure::TowerModel;
use crate::observe::Observer;

/// A drag projection.
#[derive(Debug, Clone)]
pub struct TowerDragProblem {
    pub tower: TowerModel,
    pub mode: usize,
    pub params: DragParams,
    /// Cells of the PDF grid.
    pub grid_points: usize,
    /// The grid spans v within ±`std_range` σ_v.
    pub std_range: f64,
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

/// What produced a projection.
#[derive(Debug, Clone, Serialize)]
pub struct TowerDragSettings {
    pub tower: TowerModel,
    pub mode: usize,
    pub drag: DragParams,
    pub grid_points: usize,
    pub std_range: f64,
}

/// The outcome of a drag projection.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TowerDragOutcome {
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
    /// The tower, mode, drag and grid that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: TowerDragSettings,
}

impl TowerDragProblem {
    /// Projects the drag and tabulates its law.
    pub fn solve(&self, observer: &dyn Observer) -> Result<TowerDragOutcome, StudyError> {
        observer.report(0.0, "modal analysis");
        let analysis = self.tower.analyse()?;
        let drag = analysis.project_drag(self.mode, &self.params)?;
        let mut warnings = analysis.warnings.clone();
        if drag.a == 0.0 && drag.b == 0.0 {
            return Err(StudyError::invalid(
                Part::Mode,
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
        observer.report(1.0, "done");
        Ok(TowerDragOutcome {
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
            settings: TowerDragSettings {
                tower: self.tower.clone(),
                mode: self.mode,
                drag: self.params,
                grid_points: self.grid_points,
                std_range: self.std_range,
            },
        })
    }
}
