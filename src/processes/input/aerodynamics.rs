//! `aerodynamics` (top level of the onshore routes' inputs, issue 23): `"thesis"`, the thesis'
//! whole model (point-mass RNA, table-7 thrust at the hub point, hub-point Kaimal, no
//! aerodynamic damping), or `"rotor"`, the NREL 5-MW rotor linearised with its baseline
//! controller at the load case's steady state (aerodynamic damping, disk-averaged and
//! rotationally sampled turbulence) on the tower with its rigid RNA and P-Δ. `"rotor"` is the
//! default of `analytic` (one tower mode and its sections), `monte-carlo` (the turbine nonlinear
//! in the loop on the solved mode, its sections) and the analytic and Monte Carlo `lifetime` for the NREL 5-MW
//! tower under a wind load, and of `modal` (the rigid RNA with P-Δ) for that tower; `pde` runs
//! it by name; the other routes keep `"thesis"` and refuse `"rotor"` by pointer until Rotor II
//! reaches them.

use serde::Deserialize;
use utoipa::ToSchema;

use super::load::{LoadInput, WindInput};
use super::structure::{StructureInput, TowerInput};
use super::validate::Checks;
use crate::model::presets::NREL5MW_THESIS;
use crate::model::structure::StiffnessRoute;

/// The highest mean wind the rotor's steady states cover, m/s.
pub const MAX_ROTOR_WIND_M_PER_S: f64 = 50.0;

/// Which aerodynamics a route runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum AerodynamicsInput {
    /// The structure's rotor and its controller on the tower with its rigid RNA: linearised at
    /// the load case's steady state (`analytic`, `pde`, `ar1-fit`, `offshore`, the analytic and
    /// PDE `lifetime`) or nonlinear in the loop (`monte-carlo`); the default wherever the
    /// structure has a rotor (the NREL 5-MW tower preset, a tower with `structure.rotor`) under
    /// a `wind` load of the thesis' turbulence without its `thrust` coefficients.
    Rotor,
    /// The thesis' model: point-mass RNA, table-7 thrust at the hub point, hub-point Kaimal
    /// turbulence, no aerodynamic damping (the default without a rotor, or with the thesis'
    /// `thrust` coefficients or a named forcing).
    Thesis,
}

/// Where a route stands with the rotor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RotorSupport {
    /// Not yet: `rotor` refused, the thesis' model the default.
    No,
    /// The rotor and its sections, superposed modes included (`analytic`; `monte-carlo`, the
    /// modes coupled in the loop).
    Yes,
    /// The rotor and its sections of the solved mode alone (`pde`: its density is the solved
    /// mode's).
    SolvedModeSections,
}

/// What runs: the rotor, or the thesis' model with, where the rotor was the default but could
/// not run, the reason (the results' warnings say it).
#[derive(Debug, Clone, PartialEq)]
pub struct AerodynamicsChoice {
    pub rotor: bool,
    pub default_declined: Option<String>,
}

/// Whether the structure carries a rotor: the NREL 5-MW tower preset, or a tower with
/// `structure.rotor: "nrel5mw"` or a user rotor.
pub fn structure_has_rotor(structure: &StructureInput) -> bool {
    match (&structure.tower, &structure.rotor) {
        (Some(TowerInput::Preset(name)), None) => name == NREL5MW_THESIS,
        (Some(_), Some(rotor)) => rotor == "nrel5mw" || rotor.is_object(),
        _ => false,
    }
}

/// Why the rotor cannot run on these inputs (pointer, message), all at once; empty when it can.
fn rotor_obstacles(
    structure: &StructureInput,
    stiffness: Option<StiffnessRoute>,
    load: &LoadInput,
    sections_asked: bool,
    support: RotorSupport,
) -> Vec<(String, String)> {
    let p = "/inputs/aerodynamics";
    let mut out: Vec<(String, String)> = Vec::new();
    if support == RotorSupport::No {
        out.push((
            p.into(),
            "`rotor` runs on `analytic`, `monte-carlo`, `pde` and the analytic `lifetime` so far (Rotor II reaches the other routes next): use `thesis`"
                .to_string(),
        ));
        return out;
    }
    if !structure_has_rotor(structure) {
        out.push((
            p.into(),
            format!("`rotor` needs a structure with a rotor: the tower `{NREL5MW_THESIS}` (the NREL 5-MW), or a tower with `structure.rotor` (\"nrel5mw\" or a user rotor with its `rna`)"),
        ));
    }
    if stiffness == Some(StiffnessRoute::FlexibilityMatrix) {
        out.push((
            "/inputs/discretisation/stiffness".into(),
            "the rotor's RNA is a rigid body on the top's rotation, which the thesis' flexibility matrix lacks: use `beam-fe` (the default)".to_string(),
        ));
    }
    out.extend(wind_obstacles(load));
    if sections_asked && support == RotorSupport::SolvedModeSections {
        if let Some(obstacle) = superposed_obstacle(structure) {
            out.push(obstacle);
        }
    }
    out
}

/// Superposed `structure.modes` where the rotor's route solves one mode (the PDE).
fn superposed_obstacle(structure: &StructureInput) -> Option<(String, String)> {
    let mode = structure.mode.unwrap_or(1);
    structure
        .modes
        .as_ref()
        .is_some_and(|m| m.as_slice() != [mode])
        .then(|| {
            (
                "/inputs/structure/modes".into(),
                format!("the density is the solved mode's, so its sections are that mode's, [{mode}] (`structure.mode`): superposed modes under the rotor run on `analytic` and `monte-carlo` (and their lifetimes); use `thesis` for them here"),
            )
        })
}

/// Why the rotor cannot run on `load`: a `wind` load of Kaimal turbulence, without the thesis
/// model's `thrust` coefficients, within the steady states' wind range.
fn wind_obstacles(load: &LoadInput) -> Vec<(String, String)> {
    match load {
        LoadInput::Wind(w) => wind_input_obstacles(w, "/inputs/load/wind"),
        other => vec![(
            "/inputs/load".into(),
            format!(
                "`aerodynamics: rotor` needs a `wind` load, not `{}`",
                other.kind()
            ),
        )],
    }
}

/// Why the rotor cannot run on the wind `w` at pointer `at`: Kaimal turbulence, no `thrust`
/// coefficients, a mean within the steady states' range.
fn wind_input_obstacles(w: &WindInput, at: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    if !(w.v_ref_m_per_s > 0.0 && w.v_ref_m_per_s <= MAX_ROTOR_WIND_M_PER_S) {
        out.push((
            format!("{at}/v_ref_m_per_s"),
            format!("the rotor's steady states cover 0 to {MAX_ROTOR_WIND_M_PER_S} m/s at the hub"),
        ));
    }
    if w.thrust.is_some() {
        out.push((
            format!("{at}/thrust"),
            "`thrust` holds the thesis model's coefficients: not with `aerodynamics: rotor`".into(),
        ));
    }
    if w.forcing
        .is_some_and(|f| f != crate::study::load::Forcing::Kaimal)
    {
        out.push((
            format!("{at}/forcing"),
            "the rotor's turbulence is the disk-averaged Kaimal spectrum: `forcing` must be `kaimal`".into(),
        ));
    }
    out
}

/// The NREL 5-MW's rotor-nacelle mass, which a monopile carries unless told otherwise, kg.
pub const NREL5MW_RNA_MASS_KG: f64 = 350_000.0;

/// Whether a monopile carries the NREL 5-MW turbine: every monopile does unless its
/// `top_mass_kg` says another rotor-nacelle mass.
pub fn monopile_has_rotor(monopile: &super::monopile::MonopileInput) -> bool {
    monopile
        .top_mass_kg
        .map_or(true, |m| m == NREL5MW_RNA_MASS_KG)
}

/// What an `offshore` case or climate gives the rotor: the wind of one case, or a climate's
/// (whose cases' winds are the IEC class B ones at the climate's speeds).
pub enum OffshoreWind<'a> {
    /// One load case, with or without wind.
    Case(Option<&'a WindInput>),
    /// A climate's cases: the highest mean wind among them.
    Climate { highest_m_per_s: f64 },
}

/// Whether `offshore` (one case on any route, or a climate's cases) runs the turbine: as
/// [`resolve_aerodynamics`], the default wherever the monopile carries the NREL 5-MW and the
/// wind is the thesis' (Kaimal, no `thrust`) and `default_here` (not on `pde`, where the rotor
/// runs by name, as onshore: its nearly quasi-static thrust state needs wider grids than the
/// thesis' defaults hold). Without wind the rotor has no operating point: the thesis'
/// point-mass model runs, and `rotor` by name is refused.
pub fn resolve_offshore_aerodynamics(
    given: Option<AerodynamicsInput>,
    monopile: &super::monopile::MonopileInput,
    wind: OffshoreWind,
    default_here: bool,
    checks: &mut Checks,
) -> AerodynamicsChoice {
    let thesis = AerodynamicsChoice {
        rotor: false,
        default_declined: None,
    };
    if given == Some(AerodynamicsInput::Thesis) || (given.is_none() && !default_here) {
        return thesis;
    }
    let thesis_wind = match &wind {
        OffshoreWind::Case(Some(w)) => {
            w.thrust.is_none()
                && (w.forcing.is_none() || w.forcing == Some(crate::study::load::Forcing::Kaimal))
        }
        OffshoreWind::Case(None) => false,
        OffshoreWind::Climate { .. } => true,
    };
    if given.is_none() && (!monopile_has_rotor(monopile) || !thesis_wind) {
        return thesis;
    }
    let mut out: Vec<(String, String)> = Vec::new();
    if !monopile_has_rotor(monopile) {
        out.push((
            "/inputs/structure/monopile/top_mass_kg".into(),
            format!("`rotor` is the NREL 5-MW, whose rotor-nacelle assembly is {NREL5MW_RNA_MASS_KG} kg: leave `top_mass_kg` out, or use `thesis` for another top mass"),
        ));
    }
    match wind {
        OffshoreWind::Case(None) => out.push((
            "/inputs/load/wind".into(),
            "`aerodynamics: rotor` needs a wind (the rotor's operating point); waves alone run the thesis' point-mass model: use `thesis`".into(),
        )),
        OffshoreWind::Case(Some(w)) => out.extend(wind_input_obstacles(w, "/inputs/load/wind")),
        OffshoreWind::Climate { highest_m_per_s } => {
            if highest_m_per_s > MAX_ROTOR_WIND_M_PER_S {
                out.push((
                    "/inputs/climate".into(),
                    format!("a case's wind of {highest_m_per_s} m/s is past the rotor's steady states (0 to {MAX_ROTOR_WIND_M_PER_S} m/s)"),
                ));
            }
        }
    }
    decide(given, out, checks, |why| {
        format!("the default aerodynamics is the rotor, which cannot run on these inputs ({why}): this is the thesis' model, as `aerodynamics: thesis` gives it")
    })
}

/// Checks that the rotor can take `load` (`ar1-fit`, which has no structure), each refusal at
/// its field; whether it can.
pub fn check_rotor_load(load: &LoadInput, checks: &mut Checks) -> bool {
    let obstacles = wind_obstacles(load);
    let ok = obstacles.is_empty();
    for (pointer, message) in obstacles {
        checks.error(pointer, message);
    }
    ok
}

/// Whether the rotor runs. `"rotor"` given: it must be able to (the route's `support`, the NREL
/// 5-MW tower preset on the beam-fe stiffness, a `wind` load with Kaimal turbulence and without
/// the thesis model's `thrust` coefficients, sections of the solved mode alone), each
/// refusal at its field. Nothing given: the rotor is the default where the structure has one
/// and a wind load is the thesis' wind (Kaimal, no `thrust`); where it cannot run on such
/// inputs the thesis' model runs and the choice says why. `"thesis"`: the thesis' model.
pub fn resolve_aerodynamics(
    given: Option<AerodynamicsInput>,
    structure: &StructureInput,
    stiffness: Option<StiffnessRoute>,
    load: &LoadInput,
    sections_asked: bool,
    support: RotorSupport,
    checks: &mut Checks,
) -> AerodynamicsChoice {
    let thesis = AerodynamicsChoice {
        rotor: false,
        default_declined: None,
    };
    match given {
        Some(AerodynamicsInput::Thesis) => thesis,
        Some(AerodynamicsInput::Rotor) => {
            let obstacles = rotor_obstacles(structure, stiffness, load, sections_asked, support);
            let rotor = obstacles.is_empty();
            for (pointer, message) in obstacles {
                checks.error(pointer, message);
            }
            AerodynamicsChoice {
                rotor,
                default_declined: None,
            }
        }
        None => {
            // The default reaches a structure with a rotor under the thesis' wind load; other
            // loads (white, AR(1), drag, a tabulated law) and the thesis model's own thrust
            // coefficients or sampled forcing keep their meaning.
            let thesis_wind = matches!(load, LoadInput::Wind(w)
                if w.thrust.is_none()
                    && (w.forcing.is_none() || w.forcing == Some(crate::study::load::Forcing::Kaimal)));
            if !structure_has_rotor(structure) || !thesis_wind {
                return thesis;
            }
            let obstacles = rotor_obstacles(structure, stiffness, load, sections_asked, support);
            if obstacles.is_empty() {
                return AerodynamicsChoice {
                    rotor: true,
                    default_declined: None,
                };
            }
            let why = obstacles
                .iter()
                .map(|(p, m)| format!("{p}: {m}"))
                .collect::<Vec<_>>()
                .join("; ");
            AerodynamicsChoice {
                rotor: false,
                default_declined: Some(format!(
                    "the default aerodynamics is the rotor, which cannot run on these inputs ({why}): this is the thesis' model, as `aerodynamics: thesis` gives it"
                )),
            }
        }
    }
}

/// Whether a route without a load (`modal`) carries the turbine's RNA: `"rotor"` needs a
/// structure with a rotor on the beam-fe stiffness, each refusal at its field; by default the
/// RNA stands where the structure has a rotor, and where the stiffness is the thesis'
/// flexibility matrix the point mass does with the reason in the choice.
pub fn resolve_structure_aerodynamics(
    given: Option<AerodynamicsInput>,
    structure: &StructureInput,
    stiffness: Option<StiffnessRoute>,
    checks: &mut Checks,
) -> AerodynamicsChoice {
    let thesis = AerodynamicsChoice {
        rotor: false,
        default_declined: None,
    };
    if given == Some(AerodynamicsInput::Thesis)
        || (given.is_none() && !structure_has_rotor(structure))
    {
        return thesis;
    }
    let mut out: Vec<(&str, String)> = Vec::new();
    if !structure_has_rotor(structure) {
        out.push((
            "/inputs/aerodynamics",
            format!("`rotor` needs a structure with a rotor: the tower `{NREL5MW_THESIS}` (the NREL 5-MW), or a tower with `structure.rotor` (\"nrel5mw\" or a user rotor with its `rna`)"),
        ));
    }
    if stiffness == Some(StiffnessRoute::FlexibilityMatrix) {
        out.push((
            "/inputs/discretisation/stiffness",
            "the rotor's RNA is a rigid body on the top's rotation, which the thesis' flexibility matrix lacks: use `beam-fe` (the default)".into(),
        ));
    }
    decide(given, out, checks, |why| {
        format!("the default is the turbine's RNA, which cannot stand on these inputs ({why}): this is the thesis' point-mass tower, as `aerodynamics: thesis` gives it")
    })
}

/// Whether a lifetime's cases run the rotor: as [`resolve_aerodynamics`] for each of its wind
/// load cases (the 15 IEC class-B cases when none are given); `superposes`: the method
/// superposes modes under the rotor (the analytic one; the Monte Carlo and PDE methods run the
/// solved mode). Past the rotor's 50 m/s, cases outside the operating range are not solved and
/// do not count against it.
pub fn resolve_lifetime_aerodynamics(
    given: Option<AerodynamicsInput>,
    structure: &StructureInput,
    stiffness: Option<StiffnessRoute>,
    superposes: bool,
    load_cases: Option<&[WindInput]>,
    operating_range_m_per_s: [f64; 2],
    checks: &mut Checks,
) -> AerodynamicsChoice {
    let thesis = AerodynamicsChoice {
        rotor: false,
        default_declined: None,
    };
    if given == Some(AerodynamicsInput::Thesis) {
        return thesis;
    }
    let cases = load_cases.unwrap_or(&[]);
    let thesis_wind = cases.iter().all(|w| {
        w.thrust.is_none()
            && (w.forcing.is_none() || w.forcing == Some(crate::study::load::Forcing::Kaimal))
    });
    if given.is_none() && (!structure_has_rotor(structure) || !thesis_wind) {
        return thesis;
    }
    let p = "/inputs/aerodynamics";
    let mut out: Vec<(String, String)> = Vec::new();
    if !structure_has_rotor(structure) {
        out.push((
            p.into(),
            format!("`rotor` needs a structure with a rotor: the tower `{NREL5MW_THESIS}` (the NREL 5-MW), or a tower with `structure.rotor` (\"nrel5mw\" or a user rotor with its `rna`)"),
        ));
    }
    if stiffness == Some(StiffnessRoute::FlexibilityMatrix) {
        out.push((
            "/inputs/discretisation/stiffness".into(),
            "the rotor's RNA is a rigid body on the top's rotation, which the thesis' flexibility matrix lacks: use `beam-fe` (the default)".into(),
        ));
    }
    if !superposes {
        out.extend(superposed_obstacle(structure));
    }
    for (k, w) in cases.iter().enumerate() {
        let at = format!("/inputs/load_cases/{k}");
        if w.thrust.is_some() {
            out.push((
                format!("{at}/thrust"),
                "`thrust` holds the thesis model's coefficients: not with `aerodynamics: rotor`"
                    .into(),
            ));
        }
        if w.forcing
            .is_some_and(|f| f != crate::study::load::Forcing::Kaimal)
        {
            out.push((
                format!("{at}/forcing"),
                "the rotor's turbulence is the disk-averaged Kaimal spectrum: `forcing` must be `kaimal`".into(),
            ));
        }
        let v = w.v_ref_m_per_s;
        let operating = v >= operating_range_m_per_s[0] && v <= operating_range_m_per_s[1];
        if operating && !(v > 0.0 && v <= MAX_ROTOR_WIND_M_PER_S) {
            out.push((
                format!("{at}/v_ref_m_per_s"),
                format!(
                    "the rotor's steady states cover 0 to {MAX_ROTOR_WIND_M_PER_S} m/s at the hub"
                ),
            ));
        }
    }
    decide(given, out, checks, |why| {
        format!("the default aerodynamics is the rotor, which cannot run on these inputs ({why}): this is the thesis' model, as `aerodynamics: thesis` gives it")
    })
}

/// The choice from the obstacles `out`: named `rotor`, each is refused at its field; by
/// default the rotor runs where there are none, else the thesis' model with `declined(why)`.
fn decide<P: Into<String> + std::fmt::Display>(
    given: Option<AerodynamicsInput>,
    out: Vec<(P, String)>,
    checks: &mut Checks,
    declined: impl FnOnce(String) -> String,
) -> AerodynamicsChoice {
    if given == Some(AerodynamicsInput::Rotor) {
        let rotor = out.is_empty();
        for (pointer, message) in out {
            checks.error(pointer, message);
        }
        return AerodynamicsChoice {
            rotor,
            default_declined: None,
        };
    }
    if out.is_empty() {
        return AerodynamicsChoice {
            rotor: true,
            default_declined: None,
        };
    }
    let why = out
        .iter()
        .map(|(p, m)| format!("{p}: {m}"))
        .collect::<Vec<_>>()
        .join("; ");
    AerodynamicsChoice {
        rotor: false,
        default_declined: Some(declined(why)),
    }
}
