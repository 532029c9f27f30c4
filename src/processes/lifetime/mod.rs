//! Process `lifetime` (FATIGUE.md §5, API.md): the load cases of a climate weighted into a
//! design life — on a tower, wind cases by one route each ([`onshore`]); on a tower on a
//! monopile, wind-and-wave cases through the offshore climate ([`monopile`]). Its inputs
//! ([`inputs`]) are shared by both.

use serde::Serialize;
use serde_json::Value;
use utoipa::ToSchema;

use super::declare::process;
use super::offshore::OffshoreResults;
use super::process::{Limits, Preparation};

pub mod inputs;
pub mod monopile;
pub mod onshore;

pub use crate::study::lifetime::{LifetimeMethod, LONG_TERM_POINTS};
pub use inputs::{LifetimeDiscretisation, LifetimeInputs, MAX_LOAD_CASES};
pub use onshore::{LifetimeResultSettings, LifetimeResults};

/// The results document of `lifetime`: on a tower, the cases and the lifetime of its sections;
/// on a monopile, the offshore climate's (labelled `lifetime`).
#[derive(Debug, Clone, Serialize, ToSchema)]
#[serde(untagged)]
pub enum LifetimeDocument {
    Tower(Box<LifetimeResults>),
    Monopile(Box<OffshoreResults>),
}

process! {
    /// Lifetime fatigue and extremes over a wind climate
    ///
    /// Solves a set of wind load cases (default the 15 IEC class-B cases) by the analytic, Monte
    /// Carlo or PDE route and weights them by the hub-height wind distribution inside the operating
    /// range: lifetime damage, fatigue life and DEL per tower section with each case's
    /// contribution, the long-term PDF of the top displacement, and the return-period extremes of
    /// stress and displacement. On a tower on a monopile (`structure.monopile`), wind-and-wave
    /// cases (`sea_states` conditional on the wind speed, or `wind_and_wave_cases`) weighted the
    /// same way, each by the analytic route of process `offshore`, with Dirlik fatigue at the
    /// mudline and the tower base.
    LifetimeProcess = "lifetime", LifetimeInputs => LifetimeDocument, prepare_any
}

/// A tower's lifetime, or a monopile's through the offshore climate.
fn prepare_any(raw: &LifetimeInputs, inputs: &Value, limits: &Limits) -> Preparation {
    if monopile::applies(inputs) {
        return monopile::prepare(raw, limits);
    }
    onshore::prepare(raw, limits)
}
