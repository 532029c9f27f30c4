//! The outcome of an offshore problem — one load case's blocks by its route, or a climate's —
//! and the two solves that assemble it from the route modules.

use serde::Serialize;
use utoipa::ToSchema;

use super::analytic::{
    analyse, blocks, CaseSettings, CombinedBlock, ElevationSample, SeaStateBlock, SpectraBlock,
    WavesBlock, WindBlock,
};
use super::climate::{ClimateBlock, ClimateProblem, SeaClimateSettings};
use super::monte_carlo::{simulate, simulate_turbine, MonteCarloBlock};
use super::pde::PdeWind;
use super::pde::{density, PdeBlock};
use super::problem::{ModeBlock, OffshoreProblem, Route};
use crate::observe::{Observer, Stage};
use crate::study::error::StudyError;
use crate::waves::loads::monopile_splash_levels;

/// The settings of an offshore outcome: one load case's or a climate's.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum OffshoreSettings {
    Case(Box<CaseSettings>),
    Climate(Box<SeaClimateSettings>),
}

/// The outcome of an offshore problem: one load case's blocks, or a climate's.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct OffshoreOutcome {
    /// What the run wants a reader to know (the rotor declined where it was the default).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
    pub mode: ModeBlock,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sea_state: Option<SeaStateBlock>,
    /// Top displacement from the waves alone.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub waves: Option<WavesBlock>,
    /// Top displacement from the wind alone (absent without wind).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindBlock>,
    /// Wind and waves together (independent, superposed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub combined: Option<CombinedBlock>,
    /// ω and the one-sided spectra: elevation, modal wave force, top displacement by waves and
    /// by wind.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spectra: Option<SpectraBlock>,
    /// The `monte-carlo` route's moments and quantiles of the top displacement.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub monte_carlo: Option<MonteCarloBlock>,
    /// The `pde` route's density of the top displacement (wind and waves together), its
    /// moments and quantiles, the force states and how the grid holds them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pde: Option<PdeBlock>,
    /// 20 minutes of synthesised elevation (random phases, seed 1) at T_p/20, for a look at the
    /// sea state.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elevation_sample: Option<ElevationSample>,
    /// A climate's cases and its lifetime fatigue (instead of the one case's blocks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub climate: Option<ClimateBlock>,
    /// The structure, Morison's coefficients and the wind that produced these numbers.
    #[schema(value_type = Object)]
    pub settings: OffshoreSettings,
}

impl OffshoreProblem {
    /// Solves the load case: the analytic blocks, then its route's own.
    pub fn solve(&self, observer: &dyn Observer) -> Result<OffshoreOutcome, StudyError> {
        let case = analyse(self, observer)?;
        let (osc, top) = (&case.oscillator, case.modal.top);
        let (monte_carlo, pde) = match &self.route {
            Route::Analytic => (None, None),
            Route::MonteCarlo(m) => {
                observer.report(0.7, "monte carlo");
                let waves = if m.wheeler {
                    let monopile = self.support.monopile()?;
                    case.force
                        .clone()
                        .with_splash_levels(monopile_splash_levels(
                            &case.modal.heights_m,
                            &case.modal.mode.shape,
                            monopile.water_depth_m,
                            monopile.transition_height_m,
                            self.support.morison,
                        ))
                } else {
                    case.force.clone()
                };
                let stage = Stage::new(observer, 0.7, 0.25, "");
                let block = match (&case.turbine, &self.turbine) {
                    (Some(tc), Some(t)) => {
                        let mut block = simulate_turbine(m, tc, t, waves, osc, top, &stage)?;
                        if let Some(summary) = block.turbine.as_mut() {
                            summary.simulated_modes = vec![self.support.mode];
                        }
                        block
                    }
                    _ => simulate(m, osc, top, waves, self.wind.as_ref(), &stage)?,
                };
                (Some(block), None)
            }
            Route::Pde(p) => {
                observer.report(0.65, "4-D density");
                let wind = match (&case.turbine, &case.wind) {
                    (Some(t), _) => Some(PdeWind::Turbine(t)),
                    (None, Some((w, m))) => Some(PdeWind::Thesis(w, m)),
                    _ => None,
                };
                (
                    None,
                    Some(density(p, osc, top, &case.force, wind, observer)?),
                )
            }
        };
        let b = blocks(self, &case)?;
        observer.report(1.0, "done");
        Ok(OffshoreOutcome {
            warnings: self.aerodynamics_note.iter().cloned().collect(),
            mode: b.mode,
            sea_state: Some(b.sea_state),
            waves: Some(b.waves),
            wind: b.wind,
            combined: Some(b.combined),
            spectra: Some(b.spectra),
            monte_carlo,
            pde,
            elevation_sample: Some(b.elevation_sample),
            climate: None,
            settings: OffshoreSettings::Case(Box::new(b.settings)),
        })
    }
}

impl ClimateProblem {
    /// Solves every case, then the lifetime's fatigue.
    pub fn solve(&self, observer: &dyn Observer) -> Result<OffshoreOutcome, StudyError> {
        let (mode, climate, settings) = self.cases_and_lifetime(observer)?;
        Ok(OffshoreOutcome {
            warnings: self.aerodynamics_note.iter().cloned().collect(),
            mode,
            sea_state: None,
            waves: None,
            wind: None,
            combined: None,
            spectra: None,
            monte_carlo: None,
            pde: None,
            elevation_sample: None,
            climate: Some(climate),
            settings: OffshoreSettings::Climate(Box::new(settings)),
        })
    }
}
