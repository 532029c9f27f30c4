//! `lifetime` on a monopile: its wind-and-wave cases (`sea_states`, a table conditional on the
//! wind speed, or `wind_and_wave_cases`, a list with shares of all time) are resolved from the
//! lifetime's own typed members into the offshore climate's problem, each problem at the
//! lifetime's field, and the document is labelled `lifetime`.

use serde_json::Value;

use super::inputs::LifetimeInputs;
use crate::observe::Observer;
use crate::processes::input::Checks;
use crate::processes::input::{resolve_climate, ClimateFields};
use crate::processes::offshore::{
    climate_problem, offshore_pointer, resolve_support, OffshoreResults, SupportInputs,
};
use crate::processes::process::{document, Limits, Prepared, ProcessError};
use crate::study::lifetime::LifetimeMethod;
use crate::study::offshore::climate::ClimateProblem;

/// Whether `inputs` are a monopile's lifetime.
pub fn applies(inputs: &Value) -> bool {
    inputs.pointer("/structure/monopile").is_some()
        || inputs.get("sea_states").is_some()
        || inputs.get("wind_and_wave_cases").is_some()
}

/// The lifetime's members that have no place in wind-and-wave cases.
fn refuse_onshore_members(raw: &LifetimeInputs, checks: &mut Checks) {
    let s = &raw.structure;
    let p = "/inputs/structure";
    let onshore = [
        ("tower", s.tower.is_some()),
        ("sdof", s.sdof.is_some()),
        ("elastodyn", s.elastodyn.is_some()),
        ("modes", s.modes.is_some()),
    ];
    let why = "not with wind-and-wave cases: they need a tower on a monopile, `structure.monopile`";
    checks.refuse(p, &onshore, why);
    if raw.aerodynamics == Some(crate::processes::input::AerodynamicsInput::Rotor) {
        checks.error(
            "/inputs/aerodynamics",
            "the rotor on a monopile's tower comes with Rotor II's offshore step: use `thesis`",
        );
    }
    let d = &raw.discretisation;
    let route_members = d.dofs.is_some()
        || d.stiffness.is_some()
        || d.elements.is_some()
        || d.time_step_s.is_some()
        || d.duration_s.is_some()
        || d.transient_s.is_some()
        || d.realisations.is_some()
        || d.seed.is_some()
        || d.grid.is_some()
        || d.scheme.is_some();
    let why = "not for wind-and-wave cases on a monopile (each case runs the analytic route; fatigue at the mudline and the tower base)";
    checks.refuse(
        "/inputs",
        &[
            ("load_cases", raw.load_cases.is_some()),
            ("discretisation", route_members),
            ("sections", raw.sections.is_some()),
            ("extremes", raw.extremes.is_some()),
            ("options", raw.options.dynamic_inflow.is_some()),
            (
                "method",
                raw.method.is_some_and(|m| m != LifetimeMethod::Analytic),
            ),
        ],
        why,
    );
}

/// A monopile lifetime's climate problem.
struct MonopileLifetime(ClimateProblem);

impl Prepared for MonopileLifetime {
    fn run(&self, observer: &dyn Observer) -> Result<Value, ProcessError> {
        let outcome = self
            .0
            .solve(observer)
            .map_err(|e| ProcessError::from_study(e, offshore_pointer))?;
        document(&OffshoreResults {
            process: "lifetime".into(),
            outcome,
        })
    }
}

/// Prepares a monopile lifetime as the offshore climate's problem.
pub fn prepare(raw: &LifetimeInputs, _limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
    let mut checks = Checks::new();
    let Some(monopile) = &raw.structure.monopile else {
        return Err(ProcessError::field(
            "/inputs/structure",
            "wind-and-wave cases need a tower on a monopile: `structure.monopile`",
        ));
    };
    refuse_onshore_members(raw, &mut checks);
    let support = resolve_support(
        &SupportInputs {
            monopile,
            mode: raw.structure.mode,
            elements: None,
            inertia_coefficient: None,
            drag_coefficient: None,
            relative_velocity: None,
        },
        &mut checks,
    );
    let fields = ClimateFields {
        root: "/inputs",
        sea_states: (raw.sea_states.as_deref(), "/inputs/sea_states"),
        cases: (
            raw.wind_and_wave_cases.as_deref(),
            "/inputs/wind_and_wave_cases",
        ),
        wind_distribution: (raw.wind_distribution.as_ref(), "/inputs/wind_distribution"),
        operating_range: (
            raw.operating_range_m_per_s.as_deref(),
            "/inputs/operating_range_m_per_s",
        ),
        design_life_years: (raw.design_life_years, "/inputs/design_life_years"),
        availability: (raw.availability, "/inputs/availability"),
        fatigue: (raw.fatigue.clone().unwrap_or_default(), "/inputs/fatigue"),
    };
    let climate = resolve_climate(&fields, &mut checks);
    checks.finish()?;
    let support = support.ok_or_else(|| ProcessError::field("/inputs/structure", "invalid"))?;
    let climate = climate.ok_or_else(|| ProcessError::field("/inputs", "invalid climate"))?;
    Ok(Box::new(MonopileLifetime(climate_problem(
        support,
        climate,
        raw.aerodynamics,
        monopile,
    )?)))
}
