//! The analytic route's sections: coherent modes under one top force, spectral fatigue
//! (narrow-band, Dirlik, Tovo–Benasciutti) and Rice's extremes (FATIGUE.md §1, §3, §4).

use super::{
    gaussian_pdf, modal_stress, plan_modes, section_document, tabulate, top_height,
    ExtremesDocument, SectionExtremes, SectionPlan, SectionResult, SectionsOutcome, StressPsd,
    TopResult, PDF_POINTS, PDF_STD_RANGE,
};
use crate::fatigue::assess::SectionFatigue;
use crate::fatigue::extremes::CrossingModel;
use crate::fatigue::spectral::Moments;
use crate::model::analytic::{combined_psd, modal_cross_moments, ForceSpectrum, ModalLoad};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::sections::Section;
use crate::model::structure::{TowerAnalysis, TowerModel};
use crate::model::ModelError;
use crate::study::documents::linspace;

/// The angular frequencies of a stress PSD: log-spaced over the modes, dense at each resonance.
fn psd_grid(loads: &[ModalLoad]) -> Vec<f64> {
    let w: Vec<f64> = loads
        .iter()
        .map(|l| l.oscillator.natural_frequency_rad_per_s())
        .collect();
    let lo = w.iter().copied().fold(f64::INFINITY, f64::min) / 30.0;
    let mut hi = 4.0 * w.iter().copied().fold(0.0, f64::max);
    if let Some(c) = loads.first().and_then(|l| l.spectrum.cutoff_rad_per_s()) {
        hi = hi.min(c);
    }
    let n = 160;
    let mut grid: Vec<f64> = (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect();
    for l in loads {
        let (w0, z) = (
            l.oscillator.natural_frequency_rad_per_s(),
            l.oscillator.damping_ratio(),
        );
        grid.extend((-12..=12).map(|k| w0 * (1.0 + 0.5 * k as f64 * z)));
    }
    grid.retain(|x| *x > 0.0 && *x <= hi);
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    grid
}

/// Coherent multi-mode sections of a tower under one top force of mean `mean_force_n` and
/// spectrum `spectrum`: stress moments λ_k = Σ_ij c_i c_j λ_k^{ij}, the spectral fatigue
/// methods, Rice's extremes. The mean is the exact static F̄ (H − z), whatever modes are kept.
/// Without `documents` (the lifetime's cases) the PDFs, PSDs, tables and the maxima's mean are
/// left empty.
pub fn analytic_sections(
    model: &TowerModel,
    analysis: &TowerAnalysis,
    plan: &SectionPlan,
    mean_force_n: f64,
    spectrum: ForceSpectrum,
    documents: bool,
) -> Result<SectionsOutcome, ModelError> {
    let modes = plan_modes(analysis, plan)?;
    let loads: Vec<ModalLoad> = modes
        .iter()
        .map(|m| ModalLoad {
            oscillator: Oscillator {
                mass_kg: m.modal_mass_kg,
                stiffness_n_per_m: m.modal_stiffness_n_per_m,
                damping_kg_per_s: m.modal_damping_kg_per_s,
            },
            participation: m.top(),
            mean_force_n,
            spectrum,
        })
        .collect();
    let config = QuadratureConfig {
        relative_tolerance: 1e-6,
        ..QuadratureConfig::default()
    };
    let cross = modal_cross_moments(&loads, config)?;
    let omega = if documents {
        psd_grid(&loads)
    } else {
        Vec::new()
    };
    let top = top_height(analysis);
    let e = &plan.extremes;
    let mut sections = Vec::with_capacity(plan.heights_m.len());
    for z in &plan.heights_m {
        let section = Section::of(&model.params, *z);
        let c = modal_stress(analysis, &modes, &section);
        let [l0, l1, l2, l4] = cross.combine(&c);
        let m = Moments { l0, l1, l2, l4 };
        let mean = section.stress_mpa(mean_force_n * (top - z).max(0.0));
        let std = l0.sqrt();
        let nu0 = if std > 0.0 {
            m.zero_upcrossing_rate_hz()
        } else {
            0.0
        };
        let crossing = CrossingModel::Gaussian {
            mean,
            std,
            nu0_hz: nu0,
        };
        let levels = if std > 0.0 && documents {
            linspace(
                mean - PDF_STD_RANGE * std,
                mean + PDF_STD_RANGE * std,
                PDF_POINTS,
            )
        } else {
            Vec::new()
        };
        let document = section_document(
            &section,
            mean,
            std,
            gaussian_pdf(mean, if documents { std } else { 0.0 }),
            documents.then(|| StressPsd {
                psd_mpa2_s_per_rad: omega.iter().map(|w| combined_psd(&loads, &c, *w)).collect(),
                omega_rad_per_s: omega.clone(),
            }),
            tabulate(&crossing, levels),
            SectionFatigue::spectral(&m, &plan.fatigue, section.thickness_m, documents),
            SectionExtremes {
                duration_s: e.duration_s,
                stress_max_mpa: if documents {
                    crossing.max_distribution(e.duration_s, &e.quantiles)
                } else {
                    crossing.max_distribution_without_mean(e.duration_s, &e.quantiles)
                },
            },
        );
        sections.push(SectionResult { document, crossing });
    }
    // The top displacement Σ φ_j η_j about the exact static mean F̄ f_top.
    let phi: Vec<f64> = loads.iter().map(|l| l.participation).collect();
    let [l0, _, l2, _] = cross.combine(&phi);
    let (mean, std) = (mean_force_n * analysis.top_flexibility_m_per_n, l0.sqrt());
    let crossing = CrossingModel::Gaussian {
        mean,
        std,
        nu0_hz: if l0 > 0.0 {
            (l2 / l0).sqrt() / (2.0 * std::f64::consts::PI)
        } else {
            0.0
        },
    };
    // The long-term PDF mixes these: kept in every case.
    let pdf = gaussian_pdf(mean, std);
    let top = TopResult {
        x_m: pdf.stress_mpa,
        density: pdf.density,
        extremes: ExtremesDocument {
            duration_s: e.duration_s,
            displacement_max_m: crossing.max_distribution(e.duration_s, &e.quantiles),
        },
        crossing,
    };
    let mut warnings = Vec::new();
    if cross.relative_error_estimate > 1e-6 {
        warnings.push(format!(
            "the modal cross-spectral integrals' relative error estimate is {:.1e}",
            cross.relative_error_estimate
        ));
    }
    Ok(SectionsOutcome {
        sections,
        top,
        warnings,
    })
}
