//! The Monte Carlo route's sections: the records of the modal coordinates superposed at each
//! section, rainflow per realisation, block maxima, the irregularity factor from the sample
//! variances (FATIGUE.md §1–§4).

use super::{
    modal_stress, plan_modes, section_document, top_height, ExtremesDocument, SectionExtremes,
    SectionPlan, SectionResult, SectionsOutcome, StressPdf, StressPsd, StressUpcrossing, TopResult,
    PDF_POINTS, PDF_STD_RANGE,
};
use crate::fatigue::assess::{range_axis, SectionFatigue};
use crate::fatigue::extremes::{block_maxima, CrossingModel};
use crate::fatigue::rainflow;
use crate::model::sections::Section;
use crate::model::structure::{TowerAnalysis, TowerModel};
use crate::model::ModelError;
use crate::montecarlo::estimators;
use crate::pde::grid::Axis;

/// x, ẋ and ẍ of Σ_j c_j η_j(t) (+ offset on x) for every record.
fn superposed(records: &[ModalRecord], c: &[f64], offset: f64) -> [Vec<Vec<f64>>; 3] {
    [
        records
            .iter()
            .map(|r| superpose(&r.eta, c, offset))
            .collect(),
        records
            .iter()
            .map(|r| superpose(&r.eta_dot, c, 0.0))
            .collect(),
        records
            .iter()
            .map(|r| superpose(&r.eta_ddot, c, 0.0))
            .collect(),
    ]
}

/// One realisation's modal coordinates η_j(t), their rates and accelerations, per mode of the
/// plan, sampled every `dt`.
#[derive(Debug, Clone, Default)]
pub struct ModalRecord {
    pub eta: Vec<Vec<f64>>,
    pub eta_dot: Vec<Vec<f64>>,
    pub eta_ddot: Vec<Vec<f64>>,
}

/// Σ_j c_j y_j(t) + offset.
fn superpose(records: &[Vec<f64>], c: &[f64], offset: f64) -> Vec<f64> {
    let n = records.first().map_or(0, Vec::len);
    let mut out = vec![offset; n];
    for (r, cj) in records.iter().zip(c) {
        for (o, y) in out.iter_mut().zip(r) {
            *o += cj * y;
        }
    }
    out
}

fn variance(x: &[f64]) -> f64 {
    estimators::moments(x).std.powi(2)
}

/// A response given as records: moments, counted rates, KDE, block maxima or Poisson extremes,
/// rainflow.
struct Counted {
    mean: f64,
    std: f64,
    alpha2: f64,
    nu0: f64,
    levels: Vec<f64>,
    rates: Vec<f64>,
    pdf_x: Vec<f64>,
    pdf: Vec<f64>,
    crossing: CrossingModel,
    maxima: crate::fatigue::extremes::MaxDistribution,
}

fn count_records(
    x: &[Vec<f64>],
    xd: &[Vec<f64>],
    xdd: &[Vec<f64>],
    dt: f64,
    plan: &SectionPlan,
    warnings: &mut Vec<String>,
    what: &str,
) -> Counted {
    let pooled: Vec<f64> = x.iter().flatten().copied().collect();
    let m = estimators::moments(&pooled);
    let (mean, std) = (m.mean, m.std);
    let l2: f64 = xd.iter().map(|r| variance(r)).sum::<f64>() / xd.len().max(1) as f64;
    let l4: f64 = xdd.iter().map(|r| variance(r)).sum::<f64>() / xdd.len().max(1) as f64;
    let alpha2 = if std > 0.0 && l4 > 0.0 {
        l2 / (std * std * l4).sqrt()
    } else {
        0.0
    };
    let nu0 = x
        .iter()
        .map(|r| estimators::upcrossing_rate(r, mean, dt))
        .sum::<f64>()
        / x.len().max(1) as f64;
    let half = if std > 0.0 { PDF_STD_RANGE * std } else { 1e-9 };
    let axis = Axis::new(mean - half, mean + half, PDF_POINTS);
    let mut rates = vec![0.0; PDF_POINTS];
    for r in x {
        for (a, b) in rates
            .iter_mut()
            .zip(estimators::upcrossing_rates(r, &axis, dt))
        {
            *a += b / x.len() as f64;
        }
    }
    let levels = axis.centres();
    // A section that carries no moment (the top, under the top load) has no spread: no density
    // to estimate.
    let (pdf_x, pdf) = if std > 0.0 {
        (axis.centres(), estimators::kde(&pooled, &axis).0)
    } else {
        (Vec::new(), Vec::new())
    };
    let crossing = CrossingModel::Tabulated {
        levels: levels.clone(),
        rates_hz: rates.clone(),
    };
    let e = &plan.extremes;
    let block = (e.duration_s / dt).round() as usize;
    let refs: Vec<&[f64]> = x.iter().map(Vec::as_slice).collect();
    let maxima = block_maxima(&refs, block, &e.quantiles).unwrap_or_else(|| {
        warnings.push(format!(
            "{what}: the records are shorter than the extremes' period of {} s, so its maxima come from the counted up-crossing rates (Poisson), not from block maxima",
            e.duration_s
        ));
        crossing.max_distribution(e.duration_s, &e.quantiles)
    });
    Counted {
        mean,
        std,
        alpha2,
        nu0,
        levels,
        rates,
        pdf_x,
        pdf,
        crossing,
        maxima,
    }
}

/// Monte Carlo sections from modal records (every realisation, same plan modes): σ(z, t) =
/// Σ_j c_j(z) η_j(t), shifted to the exact static mean F̄ (H − z) where the load is one top
/// force of mean `static_top_force_n`; rainflow per realisation, block maxima over the extremes'
/// period, the irregularity factor from the sample variances of σ, σ̇ and σ̈.
#[allow(clippy::too_many_arguments)]
pub fn monte_carlo_sections(
    model: &TowerModel,
    analysis: &TowerAnalysis,
    plan: &SectionPlan,
    records: &[ModalRecord],
    dt: f64,
    static_top_force_n: Option<f64>,
    psd_segment: usize,
) -> Result<SectionsOutcome, ModelError> {
    let modes = plan_modes(analysis, plan)?;
    let top = top_height(analysis);
    let static_eta: Vec<f64> = modes
        .iter()
        .map(|m| static_top_force_n.unwrap_or(0.0) * m.top() / m.modal_stiffness_n_per_m)
        .collect();
    let sections = plan
        .heights_m
        .iter()
        .map(|z| {
            let section = Section::of(&model.params, *z);
            let coefficients = modal_stress(analysis, &modes, &section);
            let offset = static_top_force_n.map_or(0.0, |f| {
                section.stress_mpa(f * (top - z).max(0.0))
                    - coefficients
                        .iter()
                        .zip(&static_eta)
                        .map(|(a, b)| a * b)
                        .sum::<f64>()
            });
            RecordSection {
                section,
                coefficients,
                offset,
            }
        })
        .collect();
    let phi: Vec<f64> = modes.iter().map(|m| m.top()).collect();
    let offset = static_top_force_n.map_or(0.0, |f| {
        f * analysis.top_flexibility_m_per_n
            - phi.iter().zip(&static_eta).map(|(a, b)| a * b).sum::<f64>()
    });
    Ok(sections_of_records(
        plan,
        sections,
        (&phi, offset),
        records,
        dt,
        psd_segment,
    ))
}

/// A section's stress in terms of the records' modal coordinates: σ(t) = offset + Σ_j c_j η_j(t).
#[derive(Debug, Clone)]
pub struct RecordSection {
    pub section: Section,
    /// Stress per unit modal coordinate of each record's mode, MPa.
    pub coefficients: Vec<f64>,
    pub offset: f64,
}

/// The sections of `sections` and the top (its displacement `top.1 + Σ_j top.0[j] η_j`) from
/// modal records: moments, counted rates and densities, rainflow per realisation, block maxima
/// over the extremes' period (or the counted rates' Poisson maxima on shorter records), the
/// irregularity factor from the sample variances of σ, σ̇ and σ̈.
pub fn sections_of_records(
    plan: &SectionPlan,
    sections: Vec<RecordSection>,
    top: (&[f64], f64),
    records: &[ModalRecord],
    dt: f64,
    psd_segment: usize,
) -> SectionsOutcome {
    let duration = records
        .iter()
        .map(|r| r.eta.first().map_or(0, Vec::len) as f64 * dt)
        .sum::<f64>();
    let mut warnings = Vec::new();
    let mut out = Vec::with_capacity(sections.len());
    let e = &plan.extremes;
    for (k, s) in sections.into_iter().enumerate() {
        let section = s.section;
        let [x, xd, xdd] = superposed(records, &s.coefficients, s.offset);
        let mut own = Vec::new();
        let counted = count_records(&x, &xd, &xdd, dt, plan, &mut own, "stress");
        if k == 0 {
            warnings.extend(own);
        }
        let cycles: Vec<rainflow::Cycle> = x.iter().flat_map(|r| rainflow::count(r)).collect();
        let largest = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
        let mut fatigue = SectionFatigue::new(
            Some(counted.alpha2),
            counted.nu0,
            range_axis((10.0 * counted.std).max(largest)),
        );
        fatigue.add_rainflow(&cycles, duration, &plan.fatigue, section.thickness_m);
        let psd = x.first().filter(|r| r.len() >= 16).map(|r| {
            let (omega, psd) = estimators::welch_psd(r, dt, psd_segment.min(r.len()));
            StressPsd {
                omega_rad_per_s: omega,
                psd_mpa2_s_per_rad: psd,
            }
        });
        let document = section_document(
            &section,
            counted.mean,
            counted.std,
            StressPdf {
                stress_mpa: counted.pdf_x,
                density: counted.pdf,
            },
            psd,
            StressUpcrossing {
                levels_mpa: counted.levels,
                rate_per_s: counted.rates,
            },
            fatigue,
            SectionExtremes {
                duration_s: e.duration_s,
                stress_max_mpa: counted.maxima,
            },
        );
        out.push(SectionResult {
            document,
            crossing: counted.crossing,
        });
    }
    let [x, xd, xdd] = superposed(records, top.0, top.1);
    let mut own = Vec::new();
    let counted = count_records(&x, &xd, &xdd, dt, plan, &mut own, "top displacement");
    let top = TopResult {
        x_m: counted.pdf_x,
        density: counted.pdf,
        extremes: ExtremesDocument {
            duration_s: e.duration_s,
            displacement_max_m: counted.maxima,
        },
        crossing: counted.crossing,
    };
    SectionsOutcome {
        sections: out,
        top,
        warnings,
    }
}
