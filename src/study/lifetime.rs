//! A design life (FATIGUE.md §5): the load cases of a wind climate, each solved by one route
//! (analytic, Monte Carlo or PDE) and weighted by its share of all time — lifetime damage and
//! DEL per section with each case's contribution, the long-term PDF of the top displacement and
//! the return-period extremes. Cases run in parallel on the job's pool while their memory fits
//! together; every case is deterministic, so the outcome does not depend on the thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::climate::{ClimateSettings, Coverage};
use super::error::{Part, StudyError};
use super::load::{Load, WindLoad};
use super::monte_carlo::MonteCarloProblem;
use super::pde::PdeStudy;
use super::sections::analytic::analytic_sections;
use super::sections::{SectionPlan, SectionsOutcome, SectionsSettings};
use super::turbine::{TowerWithRna, TurbineOnTower, LIFETIME_RELATIVE_TOLERANCE};
use crate::fatigue::assess::{MethodValues, HOURS_PER_YEAR};
use crate::fatigue::extremes::CrossingModel;
use crate::fatigue::lifetime::{lifetime_damage, lifetime_del, mixture_pdf, return_level};
use crate::model::oscillator::Oscillator;
use crate::model::structure::{ModalSystem, Structure, TowerModel};
use crate::observe::{Observer, Shares};

/// Points of the long-term PDF.
pub const LONG_TERM_POINTS: usize = 401;

/// The route that solves each load case.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "kebab-case")]
pub enum LifetimeMethod {
    /// Coherent modes, spectral fatigue (narrow-band, Dirlik, Tovo–Benasciutti), Rice extremes.
    #[default]
    Analytic,
    /// Simulated modal coordinates, rainflow, block maxima.
    MonteCarlo,
    /// The PDE of the solved mode, level-crossing fatigue.
    Pde,
}

/// One load case of the climate.
#[derive(Debug, Clone)]
pub struct LifetimeCase {
    pub wind: WindLoad,
    /// Its share of all time (0 outside the operating range).
    pub probability: f64,
    /// Its bin's edges (absent when not operating or from a histogram).
    pub bin_m_per_s: Option<[f64; 2]>,
    pub operating: bool,
}

/// How an operating case is solved.
pub enum CaseRoute {
    /// The analytic sections of the tower's modes (or a case outside the operating range).
    Analytic,
    MonteCarlo(Box<MonteCarloProblem>),
    Pde(Box<PdeStudy>),
}

/// The settings a lifetime's results state (the process adds the discretisation as given).
#[derive(Debug, Clone, Serialize)]
pub struct LifetimeSettings {
    pub structure: LifetimeStructure,
    pub method: LifetimeMethod,
    pub wind_distribution: ClimateSettings,
    pub operating_range_m_per_s: [f64; 2],
    pub design_life_years: f64,
    pub availability: f64,
    pub time_step_s: f64,
    pub sections: SectionsSettings,
    /// `rotor` or `thesis`.
    pub aerodynamics: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<LifetimeRotorSettings>,
    pub long_term_rate: &'static str,
    pub bins: &'static str,
}

/// The turbine a lifetime's cases ran with.
#[derive(Debug, Clone, Serialize)]
pub struct LifetimeRotorSettings {
    pub rotor: &'static str,
    pub body: crate::model::rna::RnaBody,
    pub blade_harmonics: usize,
    /// Øye's dynamic inflow in every case (`options.dynamic_inflow`; false: quasi-steady).
    pub dynamic_inflow: bool,
    pub cases: &'static str,
}

/// The structure of a lifetime.
#[derive(Debug, Clone, Serialize)]
#[serde(untagged)]
pub enum LifetimeStructure {
    Tower { tower: TowerModel, mode: usize },
    Sdof { sdof: Oscillator },
}

/// A lifetime problem: a tower, its sections, the weighted cases and the route of each.
pub struct LifetimeProblem {
    pub structure: Structure,
    pub plan: SectionPlan,
    pub cases: Vec<LifetimeCase>,
    /// One per case.
    pub routes: Vec<CaseRoute>,
    pub method: LifetimeMethod,
    pub design_life_years: f64,
    pub availability: f64,
    pub coverage: Coverage,
    pub climate: ClimateSettings,
    pub operating_range_m_per_s: [f64; 2],
    pub time_step_s: f64,
    pub memory_budget_bytes: u64,
    /// The turbine on the tower (`aerodynamics: rotor`: the analytic route's cases; the Monte
    /// Carlo route's carry it in their problems).
    pub turbine: Option<TurbineOnTower>,
    /// Why the thesis' model ran where the rotor was the default (a warning).
    pub aerodynamics_note: Option<String>,
}

/// One section in one load case.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CaseSection {
    pub height_m: f64,
    pub mean_mpa: f64,
    pub std_mpa: f64,
    pub damage_per_hour: MethodValues,
    pub del_mpa: MethodValues,
}

/// One load case: its bin and its short-term results.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct CaseDocument {
    pub v_ref_m_per_s: f64,
    pub sigma_v_m_per_s: f64,
    /// Its share of all time (0 outside the operating range).
    pub probability: f64,
    /// [lower, upper] edges of its bin (absent when not operating or from a histogram).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bin_m_per_s: Option<[f64; 2]>,
    pub operating: bool,
    pub displacement_mean_m: Option<f64>,
    pub displacement_std_m: Option<f64>,
    pub sections: Vec<CaseSection>,
    /// With the rotor: the case's operating point and the rotor's damping of the mode.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rotor: Option<CaseRotor>,
}

/// A load case's turbine (the rotor's cases).
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
pub struct CaseRotor {
    pub rotor_speed_rpm: f64,
    pub pitch_deg: f64,
    /// Re T_u(iω_n) φ² / (2 M̃ ω_n) with the controller, and with speed and pitch held.
    pub aerodynamic_damping_ratio: f64,
    pub frozen_aerodynamic_damping_ratio: f64,
    /// The thrust's σ on a still tower, N.
    pub thrust_std_n: f64,
}

/// One section over the lifetime.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeSection {
    pub height_m: f64,
    pub diameter_m: f64,
    pub thickness_m: f64,
    /// Palmgren–Miner damage over the design life (1 = failure).
    pub lifetime_damage: MethodValues,
    /// Years to a damage of 1 at this climate.
    pub fatigue_life_years: MethodValues,
    /// DEL of the nominal stress over the design life for N_eq = `reference_cycles`.
    pub lifetime_del_mpa: MethodValues,
    /// Each load case's share of `lifetime_damage`, in the order of `load_cases`.
    pub contributions: Vec<MethodValues>,
    /// The stress exceeded once per return period (long-term up-crossing rate).
    pub extreme_stress_mpa: f64,
}

/// The long-term PDF of the top displacement while operating.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LongTermPdf {
    pub x_m: Vec<f64>,
    /// 1/m, the mixture of the cases' PDFs weighted by their probability.
    pub density: Vec<f64>,
}

/// The long-term extremes.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeExtremes {
    pub return_period_years: f64,
    /// The top displacement exceeded once per return period.
    pub displacement_m: f64,
}

/// The outcome of a lifetime (its settings: [`LifetimeProblem::settings`]).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct LifetimeOutcome {
    pub method: LifetimeMethod,
    pub load_cases: Vec<CaseDocument>,
    pub sections: Vec<LifetimeSection>,
    pub long_term_pdf: LongTermPdf,
    pub extremes: LifetimeExtremes,
    pub coverage: Coverage,
    pub warnings: Vec<String>,
}

impl LifetimeProblem {
    /// The largest case's memory: cases run side by side only while as many as the pool runs
    /// at once fit in the budget together.
    pub fn largest_case_bytes(&self) -> u128 {
        self.routes
            .iter()
            .map(|r| match r {
                CaseRoute::Pde(study) => study.needs().memory_bytes,
                CaseRoute::MonteCarlo(problem) => problem.needs().memory_bytes,
                CaseRoute::Analytic => 0,
            })
            .max()
            .unwrap_or(0)
    }

    /// Whether the analytic route answers within a fraction of a second: up to about ten times
    /// the default's work (15 cases × 3² mode pairs, 15 × 21 sections: 19 ms on one core).
    pub fn is_quick(&self) -> bool {
        let cases = self.cases.iter().filter(|c| c.operating).count();
        let modes = self.plan.modes.len();
        self.method == LifetimeMethod::Analytic
            && cases * modes * modes <= 1_350
            && cases * self.plan.heights_m.len() <= 3_150
    }

    fn solve_case(
        &self,
        k: usize,
        system: Option<&ModalSystem>,
        tower: Option<&TowerWithRna>,
        observer: &dyn Observer,
    ) -> Result<(SectionsOutcome, Option<CaseRotor>), StudyError> {
        let case = &self.cases[k];
        let (outcome, warnings) = match &self.routes[k] {
            CaseRoute::Analytic if tower.is_some() => {
                let (Some(turbine), Some(tower)) = (&self.turbine, tower) else {
                    unreachable!("a tower with the RNA comes with the turbine")
                };
                let c = turbine.case_to(tower, &case.wind, LIFETIME_RELATIVE_TOLERANCE)?;
                let s = c.steady();
                let rotor = CaseRotor {
                    rotor_speed_rpm: s.rotor_speed_rad_per_s * 30.0 / std::f64::consts::PI,
                    pitch_deg: s.pitch_rad.to_degrees(),
                    aerodynamic_damping_ratio: c.response.aerodynamic_damping_ratio,
                    frozen_aerodynamic_damping_ratio: c.response.frozen_aerodynamic_damping_ratio,
                    thrust_std_n: c.response.thrust_std_n,
                };
                let mut o = c.sections(tower, &self.plan, false)?;
                let v_ref = case.wind.v_ref_m_per_s;
                o.warnings = o
                    .warnings
                    .iter()
                    .map(|w| format!("load case at {v_ref} m/s: {w}"))
                    .collect();
                return Ok((o, Some(rotor)));
            }
            CaseRoute::Analytic => {
                let (Structure::Tower { model, mode }, Some(system)) = (&self.structure, system)
                else {
                    return Err(StudyError::invalid(Part::Structure, "needs a tower"));
                };
                let analysis = system.analysis.as_ref().expect("a tower's analysis");
                let load = Load::Wind(case.wind).sampled(system, *mode, self.time_step_s)?;
                let spectrum = load
                    .spectrum()
                    .ok_or_else(|| StudyError::invalid(Part::Load, "not a Gaussian load"))?;
                return Ok((
                    analytic_sections(model, analysis, &self.plan, load.mean_n(), spectrum, false)?,
                    None,
                ));
            }
            CaseRoute::MonteCarlo(problem) => {
                let (outcome, sections) = problem.solve(observer)?;
                (sections, outcome.warnings)
            }
            CaseRoute::Pde(study) => {
                let (outcome, sections) = study.solve(observer)?;
                (sections, outcome.warnings)
            }
        };
        let mut o =
            outcome.ok_or_else(|| StudyError::invalid(Part::Sections, "no sections computed"))?;
        let v_ref = case.wind.v_ref_m_per_s;
        o.warnings = warnings
            .iter()
            .map(|w| format!("load case at {v_ref} m/s: {w}"))
            .collect();
        Ok((o, None))
    }

    /// Solves every operating case, then the lifetime.
    pub fn solve(&self, observer: &dyn Observer) -> Result<LifetimeOutcome, StudyError> {
        let operating: Vec<usize> = (0..self.cases.len())
            .filter(|k| self.cases[*k].operating)
            .collect();
        let total = operating.len();
        observer.report(0.0, &format!("{total} load cases"));
        // The modal analysis once, for the analytic route's cases.
        let system = match self.method {
            LifetimeMethod::Analytic => Some(self.structure.modal()?),
            _ => None,
        };
        // The tower with the turbine's RNA once, for the rotor's cases.
        let tower = match (&self.turbine, &self.structure) {
            (Some(t), Structure::Tower { model, mode })
                if self.method == LifetimeMethod::Analytic =>
            {
                Some(t.tower(model, *mode)?)
            }
            _ => None,
        };
        let shares = Shares::new(observer, 0.95, total);
        let one = |k: &usize| {
            if observer.is_cancelled() {
                return Err(StudyError::Cancelled);
            }
            let v = self.cases[*k].wind.v_ref_m_per_s;
            let part = shares.part(format!("load case at {v} m/s"));
            let o = self.solve_case(*k, system.as_ref(), tower.as_ref(), &part);
            shares.finish(|n| format!("load case at {v} m/s done ({n} of {total})"));
            o
        };
        let side_by_side = self
            .largest_case_bytes()
            .saturating_mul(rayon::current_num_threads() as u128)
            <= u128::from(self.memory_budget_bytes);
        let outcomes: Vec<Result<(SectionsOutcome, Option<CaseRotor>), StudyError>> =
            if side_by_side {
                operating.par_iter().map(one).collect()
            } else {
                operating.iter().map(one).collect()
            };
        if observer.is_cancelled() {
            return Err(StudyError::Cancelled);
        }
        let (outcomes, rotors): (Vec<SectionsOutcome>, Vec<Option<CaseRotor>>) = outcomes
            .into_iter()
            .collect::<Result<Vec<_>, _>>()?
            .into_iter()
            .unzip();
        observer.report(0.96, "lifetime");
        let mut outcome = self.assemble(&operating, &outcomes);
        for (k, r) in operating.iter().zip(rotors) {
            outcome.load_cases[*k].rotor = r;
        }
        observer.report(1.0, "done");
        Ok(outcome)
    }

    fn case_documents(
        &self,
        operating: &[usize],
        outcomes: &[SectionsOutcome],
    ) -> Vec<CaseDocument> {
        let mut docs: Vec<CaseDocument> = self
            .cases
            .iter()
            .map(|c| CaseDocument {
                v_ref_m_per_s: c.wind.v_ref_m_per_s,
                sigma_v_m_per_s: c.wind.sigma_v_m_per_s,
                probability: c.probability,
                bin_m_per_s: c.bin_m_per_s,
                operating: c.operating,
                displacement_mean_m: None,
                displacement_std_m: None,
                sections: Vec::new(),
                rotor: None,
            })
            .collect();
        for (k, o) in operating.iter().zip(outcomes) {
            let doc = &mut docs[*k];
            let (mean, std) = pdf_moments(&o.top.x_m, &o.top.density);
            doc.displacement_mean_m = Some(mean);
            doc.displacement_std_m = Some(std);
            doc.sections = o
                .sections
                .iter()
                .map(|s| CaseSection {
                    height_m: s.document.height_m,
                    mean_mpa: s.document.stress.mean_mpa,
                    std_mpa: s.document.stress.std_mpa,
                    damage_per_hour: s.document.fatigue.damage_per_hour,
                    del_mpa: s.document.fatigue.del_mpa,
                })
                .collect();
        }
        docs
    }

    /// Section `i` over the lifetime; its height goes to `extrapolated` when its return level
    /// lies beyond every case's tabulated rates.
    fn section(
        &self,
        i: usize,
        operating: &[usize],
        outcomes: &[SectionsOutcome],
        p: &[f64],
        extrapolated: &mut Vec<f64>,
    ) -> LifetimeSection {
        let f = &self.plan.fatigue;
        let d: Vec<MethodValues> = outcomes
            .iter()
            .map(|o| o.sections[i].document.fatigue.damage_per_hour)
            .collect();
        let del: Vec<MethodValues> = outcomes
            .iter()
            .map(|o| o.sections[i].document.fatigue.del_mpa)
            .collect();
        let damage = lifetime_damage(self.design_life_years, self.availability, p, &d);
        let hours = self.design_life_years * HOURS_PER_YEAR * self.availability;
        let mut contributions = vec![MethodValues::default(); self.cases.len()];
        for ((k, dk), pk) in operating.iter().zip(&d).zip(p) {
            contributions[*k] = dk.map(|x| Some(x * pk * hours));
            contributions[*k] = MethodValues::ratio(&contributions[*k], &damage);
        }
        let crossings: Vec<(f64, &CrossingModel)> = outcomes
            .iter()
            .zip(p)
            .map(|(o, pk)| (*pk, &o.sections[i].crossing))
            .collect();
        let first = &outcomes[0].sections[i].document;
        let level = return_level(&crossings, self.plan.extremes.return_period_years);
        if let Some(top) = tabulated_top(&crossings) {
            if level > top && !extrapolated.contains(&first.height_m) {
                extrapolated.push(first.height_m);
            }
        }
        LifetimeSection {
            height_m: first.height_m,
            diameter_m: first.diameter_m,
            thickness_m: first.thickness_m,
            fatigue_life_years: damage.map(|x| (x > 0.0).then(|| self.design_life_years / x)),
            lifetime_damage: damage,
            lifetime_del_mpa: lifetime_del(
                self.design_life_years,
                self.availability,
                p,
                &del,
                f.wohler_exponent,
                f.reference_cycles,
            ),
            contributions,
            extreme_stress_mpa: level,
        }
    }

    fn assemble(&self, operating: &[usize], outcomes: &[SectionsOutcome]) -> LifetimeOutcome {
        let mut warnings: Vec<String> = self.aerodynamics_note.iter().cloned().collect();
        for o in outcomes {
            for w in &o.warnings {
                if !warnings.contains(w) {
                    warnings.push(w.clone());
                }
            }
        }
        let p: Vec<f64> = operating
            .iter()
            .map(|k| self.cases[*k].probability)
            .collect();
        let mut extrapolated: Vec<f64> = Vec::new();
        let load_cases = self.case_documents(operating, outcomes);
        let sections = (0..self.plan.heights_m.len())
            .map(|i| self.section(i, operating, outcomes, &p, &mut extrapolated))
            .collect();
        if !extrapolated.is_empty() {
            warnings.push(format!(
                "the return-period stress at {} m lies beyond every case's tabulated up-crossing rates: it is extrapolated with an exponential tail (heavier than a Gaussian's, so on the safe side); widen the grid (PDE) or the records (Monte Carlo) to tabulate it",
                extrapolated.iter().map(|h| h.to_string()).collect::<Vec<_>>().join(", ")
            ));
        }
        let pdfs: Vec<(f64, &[f64], &[f64])> = outcomes
            .iter()
            .zip(&p)
            .map(|(o, pk)| (*pk, o.top.x_m.as_slice(), o.top.density.as_slice()))
            .collect();
        let (x_m, density) = mixture_pdf(&pdfs, LONG_TERM_POINTS);
        let tops: Vec<(f64, &CrossingModel)> = outcomes
            .iter()
            .zip(&p)
            .map(|(o, pk)| (*pk, &o.top.crossing))
            .collect();
        if self.coverage.not_covered_fraction > 0.05 {
            warnings.push(format!(
                "{:.1} % of the time lies outside the operating range or the load cases' bins and is not covered (parked or idling loads are not modelled)",
                100.0 * self.coverage.not_covered_fraction
            ));
        }
        let period = self.plan.extremes.return_period_years;
        LifetimeOutcome {
            method: self.method,
            load_cases,
            sections,
            long_term_pdf: LongTermPdf { x_m, density },
            extremes: LifetimeExtremes {
                return_period_years: period,
                displacement_m: return_level(&tops, period),
            },
            coverage: self.coverage.clone(),
            warnings,
        }
    }

    /// The climate, route, life and sections that produce its outcome.
    pub fn settings(&self) -> LifetimeSettings {
        LifetimeSettings {
            structure: match &self.structure {
                Structure::Tower { model, mode } => LifetimeStructure::Tower {
                    tower: model.clone(),
                    mode: *mode,
                },
                Structure::Sdof(o) => LifetimeStructure::Sdof { sdof: *o },
            },
            method: self.method,
            wind_distribution: self.climate.clone(),
            operating_range_m_per_s: self.operating_range_m_per_s,
            design_life_years: self.design_life_years,
            availability: self.availability,
            time_step_s: self.time_step_s,
            sections: self.plan.settings(),
            aerodynamics: if self.turbine.is_some() { "rotor" } else { "thesis" },
            rotor: self.turbine.as_ref().map(|t| LifetimeRotorSettings {
                rotor: "nrel5mw",
                body: t.body,
                blade_harmonics: t.blade_harmonics,
                dynamic_inflow: t.dynamic_inflow,
                cases: match self.method {
                    LifetimeMethod::MonteCarlo => "each case as monte-carlo's: the turbine nonlinear in the loop on the RNA tower's modes coupled through the hub (quasi-steady BEM table at the relative wind, DISCON's logic once a step), the disk-averaged and rotationally sampled Kaimal wind synthesised per realisation; the records' rainflow fatigue",
                    _ => "each case as analytic's: the RNA mode under the rotor linearised with its baseline controller at the case's steady state, the disk-averaged and rotationally sampled Kaimal wind; the mean moment by statics of the static response, the fluctuation the solved mode's",
                },
            }),
            long_term_rate: "nu_LT(a) = sum_k p_k nu_k(a) over the operating cases (availability not applied to extremes)",
            bins: "each case stands for the bin halfway to its neighbours, clipped to the operating range",
        }
    }
}

/// The highest level with a positive tabulated rate over the cases (`None` when a case is
/// Gaussian: Rice's rates need no table).
fn tabulated_top(cases: &[(f64, &CrossingModel)]) -> Option<f64> {
    let mut top = f64::NEG_INFINITY;
    for (_, m) in cases {
        match m {
            CrossingModel::Tabulated { levels, rates_hz } => {
                if let Some(k) = (0..levels.len().min(rates_hz.len()))
                    .rev()
                    .find(|k| rates_hz[*k] > 0.0)
                {
                    top = top.max(levels[k]);
                }
            }
            CrossingModel::Gaussian { .. } => return None,
        }
    }
    top.is_finite().then_some(top)
}

/// Mean and σ of a tabulated density (trapezoid).
fn pdf_moments(x: &[f64], f: &[f64]) -> (f64, f64) {
    let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
    for i in 1..x.len().min(f.len()) {
        let h = x[i] - x[i - 1];
        let (a, b) = (f[i - 1], f[i]);
        m0 += 0.5 * h * (a + b);
        m1 += 0.5 * h * (a * x[i - 1] + b * x[i]);
        m2 += 0.5 * h * (a * x[i - 1] * x[i - 1] + b * x[i] * x[i]);
    }
    if m0 <= 0.0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = m1 / m0;
    (mean, (m2 / m0 - mean * mean).max(0.0).sqrt())
}
