//! Section stresses, fatigue and extremes by route (FATIGUE.md §1, §3, §4): the analytic
//! superposition of coherent modes, Monte Carlo records of the modal coordinates, and the PDE's
//! one solved mode as a linear image. Each returns the same [`SectionsOutcome`].

use super::documents::linspace;
use super::inputs::{TowerAnalysis, TowerModel};
use super::sections::{
    ExtremesDocument, MomentDocument, SectionDocument, SectionExtremes, SectionPlan, SectionResult,
    SectionsOutcome, StressDocument, StressPdf, StressPsd, StressUpcrossing, TopResult,
};
use crate::fatigue::assess::{range_axis, SectionFatigue};
use crate::fatigue::extremes::{block_maxima, CrossingModel};
use crate::fatigue::level_crossing::CrossingRates;
use crate::fatigue::rainflow;
use crate::fatigue::spectral::Moments;
use crate::model::analytic::{combined_psd, modal_cross_moments, ForceSpectrum, ModalLoad};
use crate::model::law::normal_pdf;
use crate::model::modal::Mode;
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::sections::{modal_moment_shape, Section};
use crate::model::ModelError;
use crate::montecarlo::estimators;
use crate::pde::grid::Axis;

/// Points of the stress PDFs and up-crossing tables.
pub const PDF_POINTS: usize = 201;
/// Half-width of the Gaussian stress grids, standard deviations.
pub const PDF_STD_RANGE: f64 = 6.0;

/// The modes of `plan` from the analysis.
fn plan_modes<'a>(
    analysis: &'a TowerAnalysis,
    plan: &SectionPlan,
) -> Result<Vec<&'a Mode>, ModelError> {
    plan.modes.iter().map(|m| analysis.mode(*m)).collect()
}

/// MPa of outer-fibre stress at `section` per unit modal coordinate of each mode.
pub fn modal_stress(analysis: &TowerAnalysis, modes: &[&Mode], section: &Section) -> Vec<f64> {
    let lumped = &analysis.lumped;
    modes
        .iter()
        .map(|m| {
            section.stress_mpa(modal_moment_shape(
                m,
                &lumped.lumped_masses_kg,
                &lumped.heights_m,
                section.height_m,
            ))
        })
        .collect()
}

fn top_height(analysis: &TowerAnalysis) -> f64 {
    analysis.lumped.heights_m.last().copied().unwrap_or(0.0)
}

fn gaussian_pdf(mean: f64, std: f64) -> StressPdf {
    if std <= 0.0 {
        return StressPdf {
            stress_mpa: Vec::new(),
            density: Vec::new(),
        };
    }
    let s = linspace(
        mean - PDF_STD_RANGE * std,
        mean + PDF_STD_RANGE * std,
        PDF_POINTS,
    );
    StressPdf {
        density: s.iter().map(|x| normal_pdf(*x, mean, std)).collect(),
        stress_mpa: s,
    }
}

fn tabulate(crossing: &CrossingModel, levels: Vec<f64>) -> StressUpcrossing {
    StressUpcrossing {
        rate_per_s: levels.iter().map(|a| crossing.rate_hz(*a)).collect(),
        levels_mpa: levels,
    }
}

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

/// A section whose stress is identically zero: empty densities and tables, no damage.
fn zero_section(section: &Section, plan: &SectionPlan) -> SectionResult {
    let e = &plan.extremes;
    let crossing = CrossingModel::Gaussian {
        mean: 0.0,
        std: 0.0,
        nu0_hz: 0.0,
    };
    let zero = Moments {
        l0: 0.0,
        l1: 0.0,
        l2: 0.0,
        l4: 0.0,
    };
    let document = section_document(
        section,
        0.0,
        0.0,
        StressPdf {
            stress_mpa: Vec::new(),
            density: Vec::new(),
        },
        None,
        StressUpcrossing {
            levels_mpa: Vec::new(),
            rate_per_s: Vec::new(),
        },
        SectionFatigue::spectral(&zero, &plan.fatigue, section.thickness_m, false),
        SectionExtremes {
            duration_s: e.duration_s,
            stress_max_mpa: crossing.max_distribution(e.duration_s, &e.quantiles),
        },
    );
    SectionResult { document, crossing }
}

/// A section's document from its parts.
#[allow(clippy::too_many_arguments)]
fn section_document(
    section: &Section,
    mean_mpa: f64,
    std_mpa: f64,
    pdf: StressPdf,
    psd: Option<StressPsd>,
    upcrossing: StressUpcrossing,
    fatigue: SectionFatigue,
    extremes: SectionExtremes,
) -> SectionDocument {
    let per_moment = section.stress_mpa(1.0);
    SectionDocument {
        height_m: section.height_m,
        diameter_m: section.diameter_m,
        thickness_m: section.thickness_m,
        stress_per_moment_mpa_per_n_m: per_moment,
        moment: MomentDocument {
            mean_n_m: mean_mpa / per_moment,
            std_n_m: std_mpa / per_moment,
        },
        stress: StressDocument {
            mean_mpa,
            std_mpa,
            pdf,
            psd,
            upcrossing,
        },
        fatigue,
        extremes,
    }
}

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
    let duration = records
        .iter()
        .map(|r| r.eta.first().map_or(0, Vec::len) as f64 * dt)
        .sum::<f64>();
    let mut warnings = Vec::new();
    let mut sections = Vec::with_capacity(plan.heights_m.len());
    let e = &plan.extremes;
    for (k, z) in plan.heights_m.iter().enumerate() {
        let section = Section::of(&model.params, *z);
        let c = modal_stress(analysis, &modes, &section);
        let offset = static_top_force_n.map_or(0.0, |f| {
            section.stress_mpa(f * (top - z).max(0.0))
                - c.iter().zip(&static_eta).map(|(a, b)| a * b).sum::<f64>()
        });
        let [x, xd, xdd] = superposed(records, &c, offset);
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
        sections.push(SectionResult {
            document,
            crossing: counted.crossing,
        });
    }
    let phi: Vec<f64> = modes.iter().map(|m| m.top()).collect();
    let offset = static_top_force_n.map_or(0.0, |f| {
        f * analysis.top_flexibility_m_per_n
            - phi.iter().zip(&static_eta).map(|(a, b)| a * b).sum::<f64>()
    });
    let [x, xd, xdd] = superposed(records, &phi, offset);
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
    Ok(SectionsOutcome {
        sections,
        top,
        warnings,
    })
}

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
