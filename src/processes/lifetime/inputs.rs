//! The inputs of `lifetime`, shared by its tower and monopile routes.

use serde::Deserialize;
use utoipa::ToSchema;

use crate::processes::input::discretisation;
use crate::processes::input::{
    ExtremesInput, FatigueInput, GridInput, Scheme, SeaStateRowInput, SectionsInput,
    StructureInput, WindDistributionInput, WindInput,
};
use crate::study::lifetime::LifetimeMethod;

/// Most load cases of one lifetime.
pub const MAX_LOAD_CASES: usize = 60;

/// Inputs of `lifetime`.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"structure": {"tower": "nrel5mw-thesis"}, "wind_distribution": {"rayleigh": {"mean_m_per_s": 10}}}))]
pub struct LifetimeInputs {
    /// A tower (the onshore routes) or `{"monopile": …}` with `sea_states` or
    /// `wind_and_wave_cases` (process `offshore`'s climate: each case analytic, fatigue at the
    /// mudline and the tower base).
    pub structure: StructureInput,
    /// On a monopile: sea states conditional on the wind speed (a speed's probabilities sum to
    /// 1), weighted by `wind_distribution`'s bins.
    pub sea_states: Option<Vec<SeaStateRowInput>>,
    /// On a monopile: wind-and-wave cases with their shares of all time.
    pub wind_and_wave_cases: Option<Vec<SeaStateRowInput>>,
    /// `wind` loads at increasing `v_ref_m_per_s` (default the 15 IEC class-B cases of thesis
    /// table 3, 2 … 30 m/s).
    #[schema(min_items = 1, max_items = 60)]
    pub load_cases: Option<Vec<WindInput>>,
    /// Default `{"rayleigh": {"mean_m_per_s": 10}}` (IEC class I).
    pub wind_distribution: Option<WindDistributionInput>,
    /// [cut-in, cut-out] (default [3, 25] m/s, NREL 5-MW): cases outside are not solved and
    /// their hours are reported as not covered.
    #[schema(min_items = 2, max_items = 2)]
    pub operating_range_m_per_s: Option<Vec<f64>>,
    /// Default 20 years.
    #[schema(exclusive_minimum = 0.0, maximum = 200.0)]
    pub design_life_years: Option<f64>,
    /// Fraction of the time the turbine operates (default 1).
    #[schema(exclusive_minimum = 0.0, maximum = 1.0)]
    pub availability: Option<f64>,
    /// Route of every case (default `analytic`).
    pub method: Option<LifetimeMethod>,
    #[serde(default)]
    pub discretisation: LifetimeDiscretisation,
    pub sections: Option<SectionsInput>,
    pub fatigue: Option<FatigueInput>,
    pub extremes: Option<ExtremesInput>,
    /// `rotor` (the default for the NREL 5-MW tower on the `analytic` method: the turbine on
    /// the tower in every case, the solved mode's sections) or `thesis` (the thesis' model;
    /// the default elsewhere so far).
    pub aerodynamics: Option<crate::processes::input::AerodynamicsInput>,
    #[serde(default)]
    pub options: LifetimeOptions,
}

/// `options` of `lifetime`.
#[derive(Debug, Clone, Default, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct LifetimeOptions {
    /// With the rotor on the `analytic` method: the induction lags the flow by Øye's model in
    /// every case, as `analytic`'s `options.dynamic_inflow` (default false: quasi-steady).
    pub dynamic_inflow: Option<bool>,
}

discretisation! {
    /// `discretisation` of `lifetime`: the structure's, and the route's own members.
    LifetimeDiscretisation {
        /// Monte Carlo: record per realisation (default 600 s).
        #[schema(exclusive_minimum = 0.0, maximum = 1e8)]
        duration_s: Option<f64>,
        /// Monte Carlo: transient discarded (default 60 s).
        #[schema(minimum = 0.0)]
        transient_s: Option<f64>,
        /// Monte Carlo: realisations per case (default 6).
        #[schema(minimum = 1, maximum = 10000)]
        realisations: Option<u64>,
        /// Monte Carlo: case k (0-based in `load_cases`) uses seed + k (default 1).
        seed: Option<u64>,
        /// PDE: the grid, as the `pde` process takes it.
        grid: Option<GridInput>,
        /// PDE: `moment` (default) or `simple`.
        scheme: Option<Scheme>,
    }
}
