//! The PDE route's sections: its one solved mode as a linear image, the stress PDF and
//! up-crossing rates mapped from the joint PDF's, level-crossing fatigue (FATIGUE.md §3).

use super::{
    modal_stress, section_document, zero_section, ExtremesDocument, SectionExtremes, SectionPlan,
    SectionResult, SectionsOutcome, StressPdf, StressUpcrossing, TopResult,
};
use crate::fatigue::assess::{range_axis, SectionFatigue};
use crate::fatigue::extremes::CrossingModel;
use crate::fatigue::level_crossing::CrossingRates;
use crate::model::sections::Section;
use crate::model::structure::{TowerAnalysis, TowerModel};
use crate::model::tower::TowerParams;
use crate::model::ModelError;
use crate::study::turbine::TowerWithRna;

/// The PDE's sections: its one solved mode as a linear image, σ = k(z) x with k = c(z)/φ_top
/// (x the top displacement of the mode), the stress PDF and up-crossing rates mapped from the
/// joint PDF's, and the level-crossing (narrow-band) damage from those rates (FATIGUE.md §3).
#[allow(clippy::too_many_arguments)]
pub fn pde_sections(
    model: &TowerModel,
    analysis: &TowerAnalysis,
    plan: &SectionPlan,
    mode: usize,
    x_m: &[f64],
    density_per_m: &[f64],
    rates_per_s: &[f64],
    mean_m: f64,
    std_m: f64,
) -> Result<SectionsOutcome, ModelError> {
    let m = analysis.mode(mode)?;
    let phi_top = m.top();
    let shape = |section: &Section| (modal_stress(analysis, &[m], section)[0] / phi_top, 0.0);
    let density = Density {
        x_m,
        density_per_m,
        rates_per_s,
        mean_m,
        std_m,
    };
    Ok(level_mapped_sections(&model.params, plan, shape, &density))
}

/// The PDE's sections under the rotor: the solved RNA mode's moment shape over its top
/// displacement, σ = σ̄(z) + k(z)(x − x̄), the mean σ̄ the statics' of the static response (the
/// thrust at the hub, the overhung weight, P-Δ) as on `analytic`, the density and rates mapped
/// from the top's as [`pde_sections`] does.
pub fn pde_rotor_sections(
    tower: &TowerWithRna,
    static_response: &[f64],
    plan: &SectionPlan,
    density: &Density,
) -> SectionsOutcome {
    let phi_top = tower.solved().top();
    let shape = |section: &Section| {
        let k = section.stress_mpa(tower.modes.modal_moment_n_m(tower.mode, section.height_m))
            / phi_top;
        let mean = section.stress_mpa(tower.modes.moment_n_m(static_response, section.height_m));
        (k, mean - k * density.mean_m)
    };
    level_mapped_sections(&tower.params, plan, shape, density)
}

/// The top displacement's density on the PDE's grid, its up-crossing rates and moments.
#[derive(Debug, Clone, Copy)]
pub struct Density<'a> {
    pub x_m: &'a [f64],
    pub density_per_m: &'a [f64],
    pub rates_per_s: &'a [f64],
    pub mean_m: f64,
    pub std_m: f64,
}

/// Sections whose stress is an affine image of the top displacement, σ = k x + b with
/// `shape(section)` = (k, b), MPa per metre and MPa.
fn level_mapped_sections(
    params: &TowerParams,
    plan: &SectionPlan,
    shape: impl Fn(&Section) -> (f64, f64),
    d: &Density,
) -> SectionsOutcome {
    let (x_m, density_per_m, rates_per_s, mean_m, std_m) =
        (d.x_m, d.density_per_m, d.rates_per_s, d.mean_m, d.std_m);
    let e = &plan.extremes;
    let mut sections = Vec::with_capacity(plan.heights_m.len());
    for z in &plan.heights_m {
        let section = Section::of(params, *z);
        let (k, b) = shape(&section);
        if k == 0.0 {
            // No moment here (the top): zero stress, no density, no cycles.
            sections.push(zero_section(&section, plan));
            continue;
        }
        // Stress levels ascending: a negative k mirrors the axis (down-crossings of x are
        // up-crossings of σ, and a stationary process has as many of each at every level).
        let mut pairs: Vec<(f64, f64, f64)> = x_m
            .iter()
            .zip(density_per_m)
            .zip(rates_per_s)
            .map(|((x, d), r)| (k * x + b, d / k.abs().max(f64::MIN_POSITIVE), *r))
            .collect();
        if k < 0.0 {
            pairs.reverse();
        }
        let levels: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let density: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let rates: Vec<f64> = pairs.iter().map(|p| p.2).collect();
        let (mean, std) = (k * mean_m + b, k.abs() * std_m);
        let nu0 = CrossingRates {
            levels: &levels,
            rates_hz: &rates,
        }
        .at(mean);
        let mut fatigue = SectionFatigue::new(None, nu0, range_axis(10.0 * std));
        fatigue.add_level_crossing(
            &CrossingRates {
                levels: &levels,
                rates_hz: &rates,
            },
            mean,
            1.0,
            &plan.fatigue,
            section.thickness_m,
        );
        let crossing = CrossingModel::Tabulated {
            levels: levels.clone(),
            rates_hz: rates.clone(),
        };
        let document = section_document(
            &section,
            mean,
            std,
            StressPdf {
                stress_mpa: levels.clone(),
                density,
            },
            None,
            StressUpcrossing {
                levels_mpa: levels,
                rate_per_s: rates,
            },
            fatigue,
            SectionExtremes {
                duration_s: e.duration_s,
                stress_max_mpa: crossing.max_distribution(e.duration_s, &e.quantiles),
            },
        );
        sections.push(SectionResult { document, crossing });
    }
    let crossing = CrossingModel::Tabulated {
        levels: x_m.to_vec(),
        rates_hz: rates_per_s.to_vec(),
    };
    let top = TopResult {
        x_m: x_m.to_vec(),
        density: density_per_m.to_vec(),
        extremes: ExtremesDocument {
            duration_s: e.duration_s,
            displacement_max_m: crossing.max_distribution(e.duration_s, &e.quantiles),
        },
        crossing,
    };
    SectionsOutcome {
        sections,
        top,
        warnings: Vec::new(),
    }
}
