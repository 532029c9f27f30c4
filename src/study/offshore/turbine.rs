//! The turbine on the monopile (`aerodynamics: rotor`, issue 23): the beam with the NREL 5-MW's
//! rotor-nacelle assembly as a rigid body and gravity's P-Δ ([`crate::model::beam`]), and at a
//! load case's mean wind the rotor linearised with its controller, as onshore
//! ([`TurbineOnTower`]). The thrust of the disk-averaged, rotationally sampled wind forces the
//! mode, and the same transfer T_u from the hub's velocity damps it — under the waves too: with
//! D(ω) = K̃ − M̃ω² + iωC̃ + iωφ²T_u(iω) (C̃ the structure's and the hydrodynamic damping), the
//! modal coordinate answers a modal force F by F/D, the waves' as the wind's φT_u v.

use std::f64::consts::PI;

use super::problem::{ModalSupport, Support};
use crate::model::oscillator::Oscillator;
use crate::model::quadrature::QuadratureConfig;
use crate::model::spectra::Kaimal;
use crate::rotor::response::{dynamic_stiffness, hub_response, HubResponse, TowerMode};
use crate::rotor::turbulence::RotorWind;
use crate::rotor::LinearTurbine;
use crate::study::analytic::{RnaStructureSettings, RotorSettings};
use crate::study::error::StudyError;
use crate::study::load::WindLoad;
use crate::study::turbine::{TurbineOnTower, ROTOR_RELATIVE_TOLERANCE};

/// `support` carrying the turbine's RNA: the beam's top point mass (and inertia) replaced by
/// the rigid body, gravity's P-Δ on, the added mass of the wet pile weightless.
pub fn with_rna(support: &Support, turbine: &TurbineOnTower) -> Result<Support, StudyError> {
    let monopile = support.monopile()?.clone();
    let mut s = support.clone();
    let beam = &mut s.structure.beam;
    beam.top_mass_kg = 0.0;
    beam.top_inertia_kg_m2 = 0.0;
    beam.rna = Some(turbine.body);
    beam.gravity = Some(monopile.gravity());
    Ok(s)
}

/// The thesis' support under `support` with the RNA: the monopile's top mass a point mass on
/// the top (350 t for the NREL 5-MW, whose ElastoDyn body sums to 349.4 t), no P-Δ.
pub fn point_mass(support: &Support) -> Result<Support, StudyError> {
    let top = support.monopile()?.top_mass_kg;
    let mut s = support.clone();
    let beam = &mut s.structure.beam;
    beam.rna = None;
    beam.top_mass_kg = top;
    beam.gravity = None;
    Ok(s)
}

/// One load case's turbine on the solved mode of the monopile.
#[derive(Debug, Clone)]
pub struct OffshoreTurbineCase {
    pub linear: LinearTurbine,
    pub wind: RotorWind,
    pub kaimal: Kaimal,
    /// The mode as the rotor sees it, its output the tower top.
    pub mode: TowerMode,
    /// The top's response to the wind alone.
    pub response: HubResponse,
    /// The top's rotation per unit modal coordinate, rad.
    pub top_rotation_rad: f64,
    /// What the equivalent linearisation did (absent when off).
    pub equivalence: Option<crate::rotor::equivalent::Equivalence>,
}

impl OffshoreTurbineCase {
    /// `turbine` at `wind`'s mean speed on `modal`'s mode with `oscillator`'s modal mass,
    /// stiffness and damping (the hydrodynamic included).
    pub fn new(
        turbine: &TurbineOnTower,
        wind: &WindLoad,
        modal: &ModalSupport,
        oscillator: &Oscillator,
    ) -> Result<Self, StudyError> {
        let (linear, effective, equivalence) = turbine.linearised_with(wind)?;
        let body = &turbine.body;
        let (bu, bt) = body.thrust_direction();
        let theta = modal.mode.top_rotation_rad;
        let mode = TowerMode {
            modal_mass_kg: oscillator.mass_kg,
            modal_stiffness_n_per_m: oscillator.stiffness_n_per_m,
            modal_damping_kg_per_s: oscillator.damping_kg_per_s,
            participation: bu * modal.top + bt * theta,
            output: modal.top,
            steady_modal_force_n: body.weight_moment_n_m() * theta,
        };
        let kaimal = wind.kaimal;
        let config = QuadratureConfig {
            relative_tolerance: ROTOR_RELATIVE_TOLERANCE,
            ..QuadratureConfig::default()
        };
        let response = hub_response(&linear, &effective, |f| kaimal.psd_per_hz(f), &mode, config)?;
        Ok(Self {
            linear,
            wind: effective,
            kaimal,
            mode,
            response,
            top_rotation_rad: theta,
            equivalence,
        })
    }

    /// |1/D(ω)|²: the modal coordinate per unit modal force, the rotor's damping in it.
    pub fn modal_transfer_squared(&self, omega: f64) -> f64 {
        1.0 / dynamic_stiffness(&self.linear, &self.mode, omega).norm_sqr()
    }

    /// The wind's modal force PSD per rad/s, φ²|T_u|² S_eff (the still tower's thrust along
    /// the shaft times the hub's participation), N²·s/rad.
    pub fn modal_wind_force_psd(&self, omega: f64) -> f64 {
        let k = self.kaimal;
        let p = self.mode.participation;
        p * p
            * self.linear.thrust_psd_factor(omega)
            * self
                .wind
                .spectrum_per_hz(|f| k.psd_per_hz(f), omega / (2.0 * PI))
            / (2.0 * PI)
    }

    /// The mode's damping ratio: the structure's, the hydrodynamic and the rotor's at the
    /// mode's frequency.
    pub fn damping_ratio(&self) -> f64 {
        let m = &self.mode;
        m.modal_damping_kg_per_s / (2.0 * m.modal_mass_kg * m.natural_frequency_rad_per_s())
            + self.response.aerodynamic_damping_ratio.max(0.0)
    }

    /// The top's mean displacement: the steady thrust's and the overhung weight's, m.
    pub fn mean_top_m(&self) -> f64 {
        self.response.mean_m
    }

    /// The highest blade-passing harmonic kept, rad/s (where the spectra's grids must reach).
    pub fn highest_harmonic_rad_per_s(&self) -> f64 {
        (self.wind.harmonics as f64 + 1.0)
            * self.wind.blades as f64
            * self.wind.rotor_speed_rad_per_s
    }

    /// What the run states of its turbine, `frequency_hz` the mode's with the RNA and
    /// `point_mass_frequency_hz` the thesis' point-mass one.
    pub fn settings(
        &self,
        turbine: &TurbineOnTower,
        frequency_hz: f64,
        point_mass_frequency_hz: f64,
    ) -> RotorSettings {
        let s = &self.linear.steady;
        let top = self.mode.output;
        RotorSettings {
            rotor: "nrel5mw",
            wind_m_per_s: s.wind_m_per_s,
            rotor_speed_rpm: s.rotor_speed_rad_per_s * 30.0 / PI,
            pitch_deg: s.pitch_rad.to_degrees(),
            region: s.region.name(),
            thrust_n: s.loads.thrust_n,
            thrust_per_wind_n_s_per_m: self.linear.frozen_damping_n_s_per_m(),
            steady_thrust_slope_n_s_per_m: self.linear.thrust_per_wind(0.0).re,
            aerodynamic_damping_ratio: self.response.aerodynamic_damping_ratio,
            frozen_aerodynamic_damping_ratio: self.response.frozen_aerodynamic_damping_ratio,
            turbulence: "IEC 61400-1 exponential coherence averaged uniformly over the rotor disk, with the blade-passing harmonics of rotational sampling",
            blade_harmonics: turbine.blade_harmonics,
            controller: "baseline (DISCON) linearised: rotor and generator inertia, torque law on the filtered speed, gain-scheduled PI pitch (schedule linearised in the pitch); the same transfer damps the waves' response",
            structure: RnaStructureSettings {
                model: "the monopile's beam (cubic Hermite elements, the wet pile's added mass) with the RNA a rigid body on the top's rotation (mass, offset centre of mass, nodding inertia) in place of the point mass; the thrust along the shaft at the hub",
                body: turbine.body,
                geometric_stiffness: "P-Δ of the weights: each element under the structural mass above it (the added mass weighs nothing) and the RNA's, the RNA's weight above the top",
                frequency_hz,
                point_mass_frequency_hz,
                thrust_participation: self.mode.participation / top,
                top_rotation_rad_per_m: self.top_rotation_rad / top,
                overhung_weight_mean_m: top * self.mode.steady_modal_force_n
                    / self.mode.modal_stiffness_n_per_m,
            },
            equivalent_linearisation: self
                .equivalence
                .as_ref()
                .map(crate::study::turbine::EquivalenceSettings::of),
            dynamic_inflow: None,
        }
    }
}
