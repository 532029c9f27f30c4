//! The turbine on the tower (`aerodynamics: rotor`, issue 23): the tower's mode with the RNA as
//! a rigid body and P-Δ ([`crate::model::rna`]), the rotor linearised with its controller at a
//! load case's steady state and the wind its disk and blades see ([`crate::rotor`]), the top's
//! response and the sections' stresses. Shared by `analytic` and `lifetime`.

use serde::Serialize;
use utoipa::ToSchema;

use super::error::{Part, StudyError};
use super::load::WindLoad;
use super::sections::{
    gaussian_pdf, section_document, tabulate, ExtremesDocument, SectionExtremes, SectionPlan,
    SectionResult, SectionsOutcome, StressPsd, TopResult, PDF_POINTS, PDF_STD_RANGE,
};
use crate::fatigue::assess::SectionFatigue;
use crate::fatigue::extremes::CrossingModel;
use crate::fatigue::spectral::Moments;
use std::f64::consts::PI;

use crate::model::analytic::ModalCrossMoments;
use crate::model::ar1::{fit_to_response_and_resonance, Ar1, ResonantFit};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::rna::{tower_with_rna, RnaBody, RnaMode, RnaTowerModes};
use crate::model::sections::Section;
use crate::model::spectra::Kaimal;
use crate::model::structure::{StiffnessRoute, TowerModel};
use crate::model::ModelError;
use crate::rotor::equivalent::{equivalent, Equivalence, SteadyThrustCurve};
use crate::rotor::response::{
    coupled_cross_moments, coupled_output_psd, hub_response, output_psd, HubResponse, TowerMode,
};
use crate::rotor::turbulence::RotorWind;
use crate::rotor::{LinearTurbine, SteadyState, Turbine};
use crate::study::documents::linspace;
use std::sync::{Arc, Mutex};

/// The relative tolerance of the spectral integrals with the rotor: the effective wind is read
/// from a table good to ~1e-5, the model to far less.
pub const ROTOR_RELATIVE_TOLERANCE: f64 = 1e-7;

/// The relative tolerance of a lifetime case's integrals: its damage (σ⁴ for m = 4) then moves
/// by about 4e-6, far inside what a climate's bins decide.
pub const LIFETIME_RELATIVE_TOLERANCE: f64 = 1e-6;

/// The turbine a tower carries: its rotor and controller, the blade harmonics kept, its RNA.
#[derive(Debug, Clone)]
pub struct TurbineOnTower {
    pub turbine: Turbine,
    /// The blade-passing harmonics of the effective wind (3P, 6P, …) kept.
    pub blade_harmonics: usize,
    /// The rotor-nacelle assembly on the tower top (in place of the tower's point mass).
    pub body: RnaBody,
    /// The linearisation made equivalent over the slow wind across the operating curve's
    /// corners ([`crate::rotor::equivalent`]); `false`: the tangent at the operating point.
    pub equivalent_linearisation: bool,
    /// The induction's lag behind the flow by Øye's model ([`crate::rotor::linear::DynamicInflow`]);
    /// `false` (the default): quasi-steady inflow, as OpenFAST's AeroDyn runs by default.
    pub dynamic_inflow: bool,
}

/// What a turbine costs to tabulate, kept per process and keyed by the turbine and a number
/// (its wind's bits, or 0): the built-in NREL 5-MW's and a user's alike, the last `capacity`
/// kept. Built outside the lock, so two workers tabulating different keys run side by side.
pub struct TurbineCache<T> {
    entries: Mutex<Vec<(Turbine, u64, Arc<T>)>>,
    capacity: usize,
}

impl<T> TurbineCache<T> {
    pub const fn new(capacity: usize) -> Self {
        TurbineCache {
            entries: Mutex::new(Vec::new()),
            capacity,
        }
    }

    /// The entry of (`turbine`, `key`), built by `build` where there is none.
    pub fn get_or_build<E>(
        &self,
        turbine: &Turbine,
        key: u64,
        build: impl FnOnce() -> Result<T, E>,
    ) -> Result<Arc<T>, E> {
        let find = |entries: &Vec<(Turbine, u64, Arc<T>)>| {
            entries
                .iter()
                .find(|(t, k, _)| *k == key && t == turbine)
                .map(|(_, _, v)| v.clone())
        };
        if let Some(v) = find(&self.entries.lock().unwrap_or_else(|e| e.into_inner())) {
            return Ok(v);
        }
        let value = Arc::new(build()?);
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(v) = find(&entries) {
            return Ok(v);
        }
        if entries.len() >= self.capacity {
            entries.remove(0);
        }
        entries.push((turbine.clone(), key, value.clone()));
        Ok(value)
    }
}

/// The steady thrust curve of `turbine` (251 steady states, ~0.1 s): tabulated once per
/// turbine and process, the last 8 turbines kept.
pub fn steady_thrust_curve(turbine: &Turbine) -> Result<Arc<SteadyThrustCurve>, StudyError> {
    static CURVES: TurbineCache<SteadyThrustCurve> = TurbineCache::new(8);
    CURVES.get_or_build(turbine, 0, || {
        SteadyThrustCurve::of(turbine)
            .map_err(|e| StudyError::invalid(Part::Load, format!("the rotor's steady curve: {e}")))
    })
}

/// The beam elements of `model`'s flexibility with the top's rotation: its own, or two per DOF.
pub fn rna_elements(model: &TowerModel) -> usize {
    model.elements.unwrap_or(2 * model.dofs)
}

/// The modes of `model` with `body` in place of its top mass, P-Δ included (the beam-fe
/// stiffness's elements, [`rna_elements`]).
pub fn rna_tower_modes(model: &TowerModel, body: &RnaBody) -> Result<RnaTowerModes, StudyError> {
    Ok(tower_with_rna(
        &model.params,
        model.dofs,
        rna_elements(model),
        body,
        true,
    )?)
}

/// An RNA tower's mode as the rotor sees it, the top its output.
pub fn tower_mode(m: &RnaMode) -> TowerMode {
    TowerMode {
        modal_mass_kg: m.modal_mass_kg,
        modal_stiffness_n_per_m: m.modal_stiffness_n_per_m,
        modal_damping_kg_per_s: m.modal_damping_kg_per_s,
        participation: m.thrust_participation,
        output: m.top(),
        steady_modal_force_n: m.weight_modal_force_n,
    }
}

/// A tower with the turbine's RNA: its modes and the solved one.
#[derive(Debug, Clone)]
pub struct TowerWithRna {
    pub params: crate::model::tower::TowerParams,
    pub modes: RnaTowerModes,
    /// The index of the solved mode in `modes.modes`.
    pub mode: usize,
}

impl TowerWithRna {
    pub fn solved(&self) -> &RnaMode {
        &self.modes.modes[self.mode]
    }
}

/// One load case of the turbine on the tower.
#[derive(Debug, Clone)]
pub struct TurbineCase {
    pub linear: LinearTurbine,
    pub wind: RotorWind,
    pub kaimal: Kaimal,
    pub mode: TowerMode,
    pub response: HubResponse,
    /// The static displacements (u₁ … uₙ, θ) under the mean thrust and the overhung weight.
    pub static_response: Vec<f64>,
    /// What the equivalent linearisation did (absent when off).
    pub equivalence: Option<Equivalence>,
    /// The relative tolerance of its integrals (the sections' too).
    pub relative_tolerance: f64,
}

/// What a run states of its equivalent linearisation ([`crate::rotor::equivalent`]).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct EquivalenceSettings {
    pub method: &'static str,
    /// σ_s: the slow part of the effective wind the loops track, m/s.
    pub slow_wind_std_m_per_s: f64,
    /// The steady curve's tangent at the operating point, N·s/m.
    pub tangent_slope_n_s_per_m: f64,
    /// E[T_ss′(V + u_s)]: the equivalent slope the loops' part is scaled to, N·s/m.
    pub equivalent_slope_n_s_per_m: f64,
    /// The slow thrust the equivalent line leaves (forcing the tower with the slow wind's
    /// spectrum), N.
    pub residual_thrust_std_n: f64,
    /// E[T_ss(V + u_s)]: the mean thrust the mean response carries, N.
    pub mean_thrust_n: f64,
}

/// How the equivalence is made, as results state it.
pub const EQUIVALENCE_METHOD: &str = "statistical linearisation of the quasi-static thrust over the slow wind u_s the control loops track (sigma_s^2 = integral of |L|^2 S_eff, L the loops' part of T_u normalised at 0): the loops' part scaled so that T_u(0) = E[T_ss'(V + u_s)], the residual Var T_ss - slope^2 sigma_s^2 as thrust noise with the slow wind's spectrum, the mean thrust E[T_ss(V + u_s)]; T_ss the steady curve every 0.2 m/s";

impl EquivalenceSettings {
    pub fn of(e: &Equivalence) -> Self {
        Self {
            method: EQUIVALENCE_METHOD,
            slow_wind_std_m_per_s: e.slow_wind_std_m_per_s,
            tangent_slope_n_s_per_m: e.steady_slope_n_s_per_m,
            equivalent_slope_n_s_per_m: e.equivalent_slope_n_s_per_m,
            residual_thrust_std_n: e.residual_thrust_std_n,
            mean_thrust_n: e.mean_thrust_n,
        }
    }
}

impl TurbineOnTower {
    /// The tower's modes with the RNA and P-Δ, `mode` (1-based) solved; beam-fe stiffness only.
    pub fn tower(&self, model: &TowerModel, mode: usize) -> Result<TowerWithRna, StudyError> {
        if model.stiffness != StiffnessRoute::BeamFe {
            return Err(StudyError::invalid(
                Part::Structure,
                "the RNA's rigid body needs the top's rotation: the beam-fe stiffness",
            ));
        }
        let modes = rna_tower_modes(model, &self.body)?;
        if mode == 0 || mode > modes.modes.len() {
            return Err(ModelError::ModeOutOfRange {
                requested: mode,
                available: modes.modes.len(),
            }
            .into());
        }
        Ok(TowerWithRna {
            params: model.params.clone(),
            modes,
            mode: mode - 1,
        })
    }

    /// The turbine linearised at `wind`'s mean speed (made equivalent over the slow wind, by
    /// default) and the wind its rotor sees.
    pub fn linearised(&self, wind: &WindLoad) -> Result<(LinearTurbine, RotorWind), StudyError> {
        let (linear, effective, _) = self.linearised_with(wind)?;
        Ok((linear, effective))
    }

    /// [`Self::linearised`] with what the equivalence did (`None` when it is off).
    pub fn linearised_with(
        &self,
        wind: &WindLoad,
    ) -> Result<(LinearTurbine, RotorWind, Option<Equivalence>), StudyError> {
        let v = wind.v_ref_m_per_s;
        let at_v = |e: crate::rotor::RotorError| {
            StudyError::invalid(Part::Load, format!("the rotor at {v} m/s: {e}"))
        };
        let mut linear = LinearTurbine::at(&self.turbine, v, 0.0).map_err(at_v)?;
        if self.dynamic_inflow && v > 0.0 {
            let s = &linear.steady;
            let op = crate::rotor::OperatingPoint {
                wind_m_per_s: v,
                rotor_speed_rad_per_s: s.rotor_speed_rad_per_s,
                pitch_rad: s.pitch_rad,
                shear_exponent: 0.0,
            };
            let wake = self.turbine.rotor.frozen_wake(&op).map_err(at_v)?;
            linear.dynamic_inflow = Some(crate::rotor::linear::DynamicInflow::oye(
                &wake,
                self.turbine.rotor.tip_radius_m,
                v,
            ));
        }
        let effective = RotorWind {
            radius_m: self.turbine.rotor.tip_radius_m,
            blades: self.turbine.rotor.blades,
            rotor_speed_rad_per_s: linear.steady.rotor_speed_rad_per_s,
            mean_wind_m_per_s: v,
            coherence_length_m: wind.kaimal.length_scale_m,
            harmonics: self.blade_harmonics,
        };
        if !self.equivalent_linearisation {
            return Ok((linear, effective, None));
        }
        let curve = steady_thrust_curve(&self.turbine)?;
        let kaimal = wind.kaimal;
        let (linear, eq) = equivalent(&linear, &effective, |f| kaimal.psd_per_hz(f), &curve)?;
        Ok((linear, effective, Some(eq)))
    }

    /// The thrust under `wind` on a still tower (`ar1-fit`): the closed-loop rotor's thrust
    /// per unit effective wind times the effective wind's spectrum.
    pub fn still_tower_thrust(&self, wind: &WindLoad) -> Result<StillTowerThrust, StudyError> {
        let (linear, effective) = self.linearised(wind)?;
        Ok(StillTowerThrust {
            linear,
            wind: effective,
            kaimal: wind.kaimal,
        })
    }

    /// The load case `wind` on `tower`: the turbine linearised at its mean speed, the top's
    /// response in the solved mode, its integrals to [`ROTOR_RELATIVE_TOLERANCE`].
    pub fn case(&self, tower: &TowerWithRna, wind: &WindLoad) -> Result<TurbineCase, StudyError> {
        self.case_to(tower, wind, ROTOR_RELATIVE_TOLERANCE)
    }

    /// [`Self::case`] with its integrals to `relative_tolerance`.
    pub fn case_to(
        &self,
        tower: &TowerWithRna,
        wind: &WindLoad,
        relative_tolerance: f64,
    ) -> Result<TurbineCase, StudyError> {
        let (linear, effective, equivalence) = self.linearised_with(wind)?;
        let mode = tower_mode(tower.solved());
        let kaimal = wind.kaimal;
        let config = QuadratureConfig {
            relative_tolerance,
            ..QuadratureConfig::default()
        };
        let response = hub_response(&linear, &effective, |f| kaimal.psd_per_hz(f), &mode, config)?;
        let static_response = tower.modes.static_response(linear.mean_thrust_n)?;
        Ok(TurbineCase {
            linear,
            wind: effective,
            kaimal,
            mode,
            response,
            static_response,
            equivalence,
            relative_tolerance,
        })
    }
}

/// The turbine's thrust on a still tower: the linearised, controlled rotor under the wind its
/// disk and blades see.
#[derive(Debug, Clone)]
pub struct StillTowerThrust {
    pub linear: LinearTurbine,
    pub wind: RotorWind,
    pub kaimal: Kaimal,
}

impl StillTowerThrust {
    /// The thrust's one-sided PSD per rad/s at ω, N²·s/rad: |T_u(iω)|² S_eff(ω).
    pub fn psd_per_rad(&self, omega: f64) -> f64 {
        let k = self.kaimal;
        self.linear.thrust_psd_factor(omega)
            * self
                .wind
                .spectrum_per_hz(|f| k.psd_per_hz(f), omega / (2.0 * PI))
            / (2.0 * PI)
    }

    /// The thrust's variance, N², to [`ROTOR_RELATIVE_TOLERANCE`]: the spectrum's integral
    /// with the blade harmonics' kinks as breakpoints.
    pub fn variance_n2(&self) -> Result<crate::model::quadrature::Integral, StudyError> {
        let bp = self.wind.rotor_speed_rad_per_s * self.wind.blades as f64;
        let mut points = vec![0.0];
        points.extend((1..=self.wind.harmonics).map(|m| m as f64 * bp));
        let config = QuadratureConfig {
            relative_tolerance: ROTOR_RELATIVE_TOLERANCE,
            ..QuadratureConfig::default()
        };
        Ok(crate::model::quadrature::integrate(
            |w| self.psd_per_rad(w),
            &points,
            crate::model::quadrature::Upper::Infinity,
            config,
        )?)
    }
}

/// The spectra behind a rotor case, for plots: the hub-point and the rotor-effective wind, the
/// tower's transfer from the effective wind to the top, and the top's PSD, on a log grid.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct RotorSpectra {
    /// 241 log-spaced points from 0.005 to 30 rad/s.
    pub omega_rad_per_s: Vec<f64>,
    /// The hub-point Kaimal spectrum, one-sided, (m/s)²·s/rad.
    pub point_wind_m2_per_s2_s_per_rad: Vec<f64>,
    /// The rotor-effective wind: the disk average with the blade harmonics (what drives the
    /// rotor), (m/s)²·s/rad.
    pub effective_wind_m2_per_s2_s_per_rad: Vec<f64>,
    /// The disk average alone (no rotational sampling), (m/s)²·s/rad.
    pub disk_average_wind_m2_per_s2_s_per_rad: Vec<f64>,
    /// |x/v|²: the top's displacement per unit effective wind, the rotor damping the mode and
    /// forcing it, m²/(m/s)².
    pub tower_transfer_squared_m2_per_m2_per_s2: Vec<f64>,
    /// The top's displacement PSD, m²·s/rad.
    pub top_displacement_m2_s_per_rad: Vec<f64>,
    /// The solved mode's natural frequency and the blade-passing one (3P), rad/s.
    pub mode_rad_per_s: f64,
    pub blade_passing_rad_per_s: f64,
}

impl TurbineCase {
    /// The case's spectra on [`RotorSpectra`]'s grid.
    pub fn spectra(&self) -> RotorSpectra {
        let k = self.kaimal;
        let omega: Vec<f64> = (0..241)
            .map(|i| 0.005 * (30.0f64 / 0.005).powf(i as f64 / 240.0))
            .collect();
        let per_rad = |wind: &RotorWind, w: f64| {
            wind.spectrum_per_hz(|f| k.psd_per_hz(f), w / (2.0 * PI)) / (2.0 * PI)
        };
        let disk = RotorWind {
            harmonics: 0,
            ..self.wind
        };
        let transfer: Vec<f64> = omega
            .iter()
            .map(|w| crate::rotor::response::hub_transfer_squared(&self.linear, &self.mode, *w))
            .collect();
        let effective: Vec<f64> = omega.iter().map(|w| per_rad(&self.wind, *w)).collect();
        RotorSpectra {
            point_wind_m2_per_s2_s_per_rad: omega
                .iter()
                .map(|w| k.psd_per_hz(w / (2.0 * PI)) / (2.0 * PI))
                .collect(),
            disk_average_wind_m2_per_s2_s_per_rad: omega
                .iter()
                .map(|w| per_rad(&disk, *w))
                .collect(),
            top_displacement_m2_s_per_rad: transfer
                .iter()
                .zip(&effective)
                .map(|(h, s)| h * s)
                .collect(),
            effective_wind_m2_per_s2_s_per_rad: effective,
            tower_transfer_squared_m2_per_m2_per_s2: transfer,
            mode_rad_per_s: self.mode.natural_frequency_rad_per_s(),
            blade_passing_rad_per_s: self.wind.rotor_speed_rad_per_s * self.wind.blades as f64,
            omega_rad_per_s: omega,
        }
    }

    pub fn steady(&self) -> &SteadyState {
        &self.linear.steady
    }

    /// The top displacement's one-sided PSD per rad/s at ω.
    pub fn top_psd(&self, omega: f64) -> f64 {
        let k = self.kaimal;
        output_psd(
            &self.linear,
            &self.wind,
            |f| k.psd_per_hz(f),
            &self.mode,
            omega,
        )
    }

    /// The top's spectral moments λ₀, λ₁, λ₂, λ₄.
    pub fn top_moments(&self) -> Moments {
        let r = &self.response;
        Moments {
            l0: r.std_m * r.std_m,
            l1: r.first_moment_m2_per_s,
            l2: r.std_m_per_s * r.std_m_per_s,
            l4: r.std_m_per_s2 * r.std_m_per_s2,
        }
    }

    /// The sections of `plan` in its superposed modes: the mean moment by statics of the
    /// static response (thrust at the hub, overhung weight, P-Δ), the fluctuation the modes'
    /// moment shapes times their coordinates, coupled through the hub (the rotor damps each
    /// mode by the hub's velocity in all of them, [`coupled_cross_moments`]); the solved mode
    /// alone from its response. Spectral fatigue and Rice's extremes as the thesis' route.
    /// Without `documents` (the lifetime's cases) the PDFs, PSDs and tables are left empty.
    pub fn sections(
        &self,
        tower: &TowerWithRna,
        plan: &SectionPlan,
        documents: bool,
    ) -> Result<SectionsOutcome, StudyError> {
        let available = tower.modes.modes.len();
        let indices: Vec<usize> = plan
            .modes
            .iter()
            .map(|&m| {
                (m >= 1 && m <= available)
                    .then_some(m - 1)
                    .ok_or(ModelError::ModeOutOfRange {
                        requested: m,
                        available,
                    })
            })
            .collect::<Result<_, _>>()?;
        let modes: Vec<TowerMode> = indices
            .iter()
            .map(|&i| tower_mode(&tower.modes.modes[i]))
            .collect();
        let kaimal = self.kaimal;
        let solved_alone = indices == [tower.mode];
        let cross = if solved_alone {
            // The solved mode's coordinate: the top's moments over φ_top².
            let top = self.top_moments();
            let p2 = tower.solved().top().powi(2);
            ModalCrossMoments {
                modes: 1,
                lambda: [top.l0, top.l1, top.l2, top.l4].map(|l| vec![l / p2]),
                mean: vec![self.response.mean_m / tower.solved().top()],
                relative_error_estimate: self.response.relative_error_estimate,
                evaluations: self.response.evaluations,
            }
        } else {
            let config = QuadratureConfig {
                relative_tolerance: self.relative_tolerance,
                ..QuadratureConfig::default()
            };
            coupled_cross_moments(
                &self.linear,
                &self.wind,
                |f| kaimal.psd_per_hz(f),
                &modes,
                config,
            )?
        };
        let omega = if documents {
            self.psd_grid(&modes)
        } else {
            Vec::new()
        };
        // The PSD of Σ c_n η_n on the grid.
        let psd = |c: &[f64]| -> Vec<f64> {
            omega
                .iter()
                .map(|&w| {
                    if solved_alone {
                        c[0] * c[0] * self.top_psd(w) / tower.solved().top().powi(2)
                    } else {
                        coupled_output_psd(
                            &self.linear,
                            &self.wind,
                            |f| kaimal.psd_per_hz(f),
                            &modes,
                            c,
                            w,
                        )
                    }
                })
                .collect()
        };
        let moments = |c: &[f64]| {
            let [l0, l1, l2, l4] = cross.combine(c);
            Moments { l0, l1, l2, l4 }
        };
        let e = &plan.extremes;
        let mut sections = Vec::with_capacity(plan.heights_m.len());
        for z in &plan.heights_m {
            let section = Section::of(&tower.params, *z);
            // Stress per unit coordinate of each mode.
            let c: Vec<f64> = indices
                .iter()
                .map(|&i| section.stress_mpa(tower.modes.modal_moment_n_m(i, *z)))
                .collect();
            let m = moments(&c);
            let mean = section.stress_mpa(tower.modes.moment_n_m(&self.static_response, *z));
            let std = m.l0.sqrt();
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
                    psd_mpa2_s_per_rad: psd(&c),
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
        let n = tower.modes.heights_m.len();
        let c_top: Vec<f64> = indices
            .iter()
            .map(|&i| tower.modes.modes[i].top())
            .collect();
        let top = moments(&c_top);
        let (mean, std) = (self.static_response[n - 1], top.l0.sqrt());
        let crossing = CrossingModel::Gaussian {
            mean,
            std,
            nu0_hz: if top.l0 > 0.0 {
                (top.l2 / top.l0).sqrt() / (2.0 * std::f64::consts::PI)
            } else {
                0.0
            },
        };
        let pdf = gaussian_pdf(mean, std);
        Ok(SectionsOutcome {
            sections,
            top: TopResult {
                x_m: pdf.stress_mpa,
                density: pdf.density,
                extremes: ExtremesDocument {
                    duration_s: e.duration_s,
                    displacement_max_m: crossing.max_distribution(e.duration_s, &e.quantiles),
                },
                crossing,
            },
            warnings: Vec::new(),
        })
    }

    /// Log-spaced from a thirtieth of the solved mode's frequency to past 12P and past the
    /// highest of `modes`, dense at each mode's resonance and at each blade harmonic.
    fn psd_grid(&self, modes: &[TowerMode]) -> Vec<f64> {
        let w0 = self.mode.natural_frequency_rad_per_s();
        let bp = self.wind.rotor_speed_rad_per_s * self.wind.blades as f64;
        let lo = w0 / 30.0;
        let hi = modes.iter().fold(
            (4.0 * w0).max(1.2 * bp * self.wind.harmonics.max(1) as f64),
            |hi, m| hi.max(1.5 * m.natural_frequency_rad_per_s()),
        );
        let n = 160;
        let mut grid: Vec<f64> = (0..n)
            .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
            .collect();
        let z = (self.mode.modal_damping_kg_per_s / (2.0 * self.mode.modal_mass_kg * w0)
            + self.response.aerodynamic_damping_ratio.max(0.0))
        .max(1e-3);
        grid.extend((-12..=12).map(|k| w0 * (1.0 + 0.5 * k as f64 * z)));
        for m in modes.iter().filter(|m| **m != self.mode) {
            let wm = m.natural_frequency_rad_per_s();
            let critical = 2.0 * m.modal_mass_kg * wm;
            let p2 = m.participation * m.participation;
            let zm = (m.modal_damping_kg_per_s / critical
                + (self.linear.aerodynamic_damping_n_s_per_m(wm) * p2 / critical).max(0.0))
            .max(1e-3);
            grid.extend((-12..=12).map(|k| wm * (1.0 + 0.5 * k as f64 * zm)));
        }
        for h in 1..=self.wind.harmonics {
            grid.extend((-4..=4).map(|k| h as f64 * bp * (1.0 + 0.01 * k as f64)));
        }
        grid.retain(|x| *x > 0.0 && *x <= hi);
        grid.sort_by(f64::total_cmp);
        grid.dedup();
        grid
    }
}

/// A turbine case as the PDE solves it: the solved mode in the top's coordinate with the
/// rotor's aerodynamic damping at its frequency, forced by an AR(1) fitted to the thrust on a
/// still tower (|T_u|² times the disk-averaged and rotationally sampled wind) through the mode:
/// its spectrum at the mode's frequency the thrust's, its variance the one under which the
/// mode's σ is analytic's ([`fit_to_response_and_resonance`]). The PDE's σ is then analytic's
/// one-mode σ; its contribution the density's shape.
#[derive(Debug, Clone)]
pub struct PdeEquivalent {
    pub oscillator: Oscillator,
    /// The top-coordinate force's mean: the steady thrust's and the overhung weight's, N.
    pub mean_force_n: f64,
    pub ar1: Ar1,
    /// The aerodynamic damping added to the mode, kg/s (modal).
    pub aerodynamic_damping_kg_per_s: f64,
    /// The top-coordinate force's standard deviation, the fit's, N.
    pub force_std_n: f64,
    /// The same of the thrust on a still tower (|T_u|² S_eff integrated), N.
    pub still_tower_force_std_n: f64,
    pub fit: ResonantFit,
}

/// What the PDE states of its turbine.
#[derive(Debug, Clone, Serialize)]
pub struct PdeRotorSettings {
    pub rotor: &'static str,
    pub wind_m_per_s: f64,
    pub rotor_speed_rpm: f64,
    pub pitch_deg: f64,
    pub region: &'static str,
    pub thrust_n: f64,
    pub aerodynamic_damping_ratio: f64,
    pub blade_harmonics: usize,
    pub structure: RnaStructureSettings,
    pub thrust_fit: PdeThrustFit,
    pub model: &'static str,
}

/// How the PDE's AR(1) thrust was fitted.
#[derive(Debug, Clone, Serialize)]
pub struct PdeThrustFit {
    pub method: &'static str,
    pub phi: f64,
    /// The top-coordinate force's σ, the fit's, N.
    pub force_std_n: f64,
    /// The same of the thrust on a still tower, N: the fit's variance is free.
    pub still_tower_force_std_n: f64,
    /// The analytic σ of the top in the mode (the target), m.
    pub target_response_std_m: f64,
    /// The fitted force's σ of the ZOH-sampled mode, m.
    pub achieved_response_std_m: f64,
    /// The fit's spectrum at the mode's frequency over the thrust's.
    pub psd_at_mode_ratio: f64,
    /// false when no φ meets both (then the closest at the resonance, the response held).
    pub exact: bool,
}

/// The largest φ of the PDE's thrust (Δt 0.05 s: a correlation time of 50 s). Above it the
/// AR(1)'s mean reversion per step, (1 − φ)·5σ_F at the force axis's edge, falls below a
/// hundredth of a force cell and the cell-to-cell map loses it: the discrete chain's force
/// wanders to the frame (measured at 8–14 m/s, where the fit asks 0.9997–0.99987).
pub const PDE_MAX_PHI: f64 = 0.999;

impl TurbineCase {
    /// The PDE's equivalent of this case at the sampling step `time_step_s`.
    pub fn pde_equivalent(
        &self,
        tower: &TowerWithRna,
        time_step_s: f64,
    ) -> Result<PdeEquivalent, StudyError> {
        let m = tower.solved();
        let top = m.top();
        let scale = top * top;
        let wn = self.mode.natural_frequency_rad_per_s();
        let aero = self.linear.aerodynamic_damping_n_s_per_m(wn).max(0.0)
            * m.thrust_participation
            * m.thrust_participation;
        let oscillator = Oscillator {
            mass_kg: m.modal_mass_kg / scale,
            stiffness_n_per_m: m.modal_stiffness_n_per_m / scale,
            damping_kg_per_s: (m.modal_damping_kg_per_s + aero) / scale,
        };
        let gain = m.thrust_participation / top;
        let mean_force_n =
            (m.thrust_participation * self.linear.mean_thrust_n + m.weight_modal_force_n) / top;
        let k = self.kaimal;
        let psd = |w: f64| {
            gain * gain
                * self.linear.thrust_psd_factor(w)
                * self
                    .wind
                    .spectrum_per_hz(|f| k.psd_per_hz(f), w / (2.0 * PI))
                / (2.0 * PI)
        };
        let wn_pde = oscillator.natural_frequency_rad_per_s();
        let fit = fit_to_response_and_resonance(
            &oscillator,
            time_step_s,
            self.response.std_m * self.response.std_m,
            psd(wn_pde),
            PDE_MAX_PHI,
        )?;
        Ok(PdeEquivalent {
            oscillator,
            mean_force_n,
            ar1: fit.process,
            aerodynamic_damping_kg_per_s: aero,
            force_std_n: fit.process.variance().sqrt(),
            still_tower_force_std_n: gain.abs() * self.response.thrust_std_n,
            fit,
        })
    }

    /// The PDE's settings of this case.
    pub fn pde_settings(
        &self,
        tower: &TowerWithRna,
        turbine: &TurbineOnTower,
        eq: &PdeEquivalent,
        point_mass_frequency_hz: f64,
    ) -> PdeRotorSettings {
        let s = self.steady();
        PdeRotorSettings {
            rotor: "nrel5mw",
            wind_m_per_s: s.wind_m_per_s,
            rotor_speed_rpm: s.rotor_speed_rad_per_s * 30.0 / PI,
            pitch_deg: s.pitch_rad.to_degrees(),
            region: s.region.name(),
            thrust_n: s.loads.thrust_n,
            aerodynamic_damping_ratio: self.response.aerodynamic_damping_ratio,
            blade_harmonics: turbine.blade_harmonics,
            structure: RnaStructureSettings::of(tower, &turbine.body, point_mass_frequency_hz),
            thrust_fit: PdeThrustFit {
                method: "response and resonance: the AR(1) whose spectrum at the mode's frequency is the thrust's |T_u|² S_eff and whose variance holds the mode's analytic σ",
                phi: eq.fit.process.phi,
                force_std_n: eq.force_std_n,
                still_tower_force_std_n: eq.still_tower_force_std_n,
                target_response_std_m: eq.fit.target_response_m2.sqrt(),
                achieved_response_std_m: eq.fit.achieved_response_m2.sqrt(),
                psd_at_mode_ratio: eq.fit.achieved_psd_at_mode / eq.fit.target_psd_at_mode,
                exact: eq.fit.exact,
            },
            model: "the RNA mode in the top's coordinate with the rotor's aerodynamic damping Re T_u(iω_n) at its frequency, forced by an AR(1) fitted to the thrust on a still tower (|T_u|² S_eff, disk-averaged, rotationally sampled Kaimal wind) at the mode's frequency and to the mode's analytic σ (thrust_fit): the PDE's σ is analytic's one-mode σ, its contribution the density's shape",
        }
    }
}

/// What a run with the turbine states about the tower it stands on.
#[derive(Debug, Clone, Serialize)]
pub struct RnaStructureSettings {
    pub model: &'static str,
    pub body: RnaBody,
    pub geometric_stiffness: &'static str,
    pub frequency_hz: f64,
    /// The same mode with the RNA a point mass on the top DOF (the thesis' model).
    pub point_mass_frequency_hz: f64,
    /// The hub's motion along the shaft per unit top displacement in the mode.
    pub thrust_participation: f64,
    /// The top's rotation per metre of its displacement in the mode, rad/m.
    pub top_rotation_rad_per_m: f64,
    /// The overhung weight's share of the mean top displacement in the mode, m.
    pub overhung_weight_mean_m: f64,
}

impl RnaStructureSettings {
    pub fn of(tower: &TowerWithRna, body: &RnaBody, point_mass_frequency_hz: f64) -> Self {
        let m = tower.solved();
        let top = m.top();
        Self {
            model: "the tower's lumped DOFs and the top's rotation; the RNA a rigid body (mass, offset centre of mass, nodding inertia) in place of the point mass; the thrust along the shaft at the hub",
            body: *body,
            geometric_stiffness: "P-Δ of the weights: each segment under the tower and RNA above it, the RNA's weight above the top",
            frequency_hz: m.frequency_hz,
            point_mass_frequency_hz,
            thrust_participation: m.thrust_participation / top,
            top_rotation_rad_per_m: m.top_rotation_rad / top,
            overhung_weight_mean_m: top * m.weight_modal_force_n / m.modal_stiffness_n_per_m,
        }
    }
}
