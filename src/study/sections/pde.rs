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
use crate::model::ModelError;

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
    let e = &plan.extremes;
    let mut sections = Vec::with_capacity(plan.heights_m.len());
    for z in &plan.heights_m {
        let section = Section::of(&model.params, *z);
        let k = modal_stress(analysis, &[m], &section)[0] / phi_top;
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
            .map(|((x, d), r)| (k * x, d / k.abs().max(f64::MIN_POSITIVE), *r))
            .collect();
        if k < 0.0 {
            pairs.reverse();
        }
        let levels: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        let density: Vec<f64> = pairs.iter().map(|p| p.1).collect();
        let rates: Vec<f64> = pairs.iter().map(|p| p.2).collect();
        let (mean, std) = (k * mean_m, k.abs() * std_m);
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
    Ok(SectionsOutcome {
        sections,
        top,
        warnings: Vec::new(),
    })
}
