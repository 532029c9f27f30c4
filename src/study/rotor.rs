//! The rotor on its own (issue 22, Rotor I): the controlled steady state over a list of wind
//! speeds (rotor speed, pitch, thrust, torque, aerodynamic and generator power, Cp, Ct, tip-speed
//! ratio and the six partial derivatives Rotor II's linearisation uses), the Cp/Ct surfaces over
//! tip-speed ratio and pitch, and the spanwise loads and inductions at one wind speed.

use serde::Serialize;
use utoipa::ToSchema;

use super::error::{Part, StudyError};
use crate::observe::{check, Observer};
use crate::rotor::bem::{Fidelity, OperatingPoint, WarmStart, AIR_DENSITY_KG_PER_M3};
use crate::rotor::AirfoilAerodynamics;
use crate::rotor::{RotorError, Turbine};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A rotor problem.
#[derive(Debug, Clone)]
pub struct RotorProblem {
    /// The rotor's name as the input gave it ("nrel5mw").
    pub name: String,
    /// The DISCON constants a user rotor left to the NREL 5-MW's.
    pub controller_defaults: Vec<String>,
    pub turbine: Turbine,
    pub wind_speeds_m_per_s: Vec<f64>,
    pub shear_exponent: f64,
    /// The Cp/Ct surfaces' axes, when asked for.
    pub surface: Option<SurfaceAxes>,
    /// Where the spanwise loads are reported, m/s.
    pub spanwise_at_m_per_s: f64,
}

/// The axes of the Cp/Ct surfaces.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SurfaceAxes {
    pub tip_speed_ratio: Vec<f64>,
    pub pitch_deg: Vec<f64>,
}

/// The steady operating curve, one entry per wind speed.
#[derive(Debug, Clone, Default, Serialize, ToSchema)]
pub struct OperatingCurve {
    pub wind_speed_m_per_s: Vec<f64>,
    pub rotor_speed_rpm: Vec<f64>,
    pub pitch_deg: Vec<f64>,
    /// The torque law's region: "1", "1.5", "2", "2.5" or "3".
    pub region: Vec<&'static str>,
    pub thrust_n: Vec<f64>,
    pub aerodynamic_torque_n_m: Vec<f64>,
    pub aerodynamic_power_w: Vec<f64>,
    pub generator_speed_rpm: Vec<f64>,
    pub generator_torque_n_m: Vec<f64>,
    pub generator_power_w: Vec<f64>,
    pub power_coefficient: Vec<f64>,
    pub thrust_coefficient: Vec<f64>,
    pub tip_speed_ratio: Vec<f64>,
    /// ∂T/∂V at fixed Ω and θ, N/(m/s).
    pub dthrust_dwind_n_s_per_m: Vec<f64>,
    /// ∂T/∂Ω, N/(rad/s).
    pub dthrust_drotor_speed_n_s_per_rad: Vec<f64>,
    /// ∂T/∂θ, N/rad.
    pub dthrust_dpitch_n_per_rad: Vec<f64>,
    /// ∂Q/∂V, N·m/(m/s).
    pub dtorque_dwind_n_s: Vec<f64>,
    /// ∂Q/∂Ω, N·m/(rad/s).
    pub dtorque_drotor_speed_n_m_s_per_rad: Vec<f64>,
    /// ∂Q/∂θ, N·m/rad.
    pub dtorque_dpitch_n_m_per_rad: Vec<f64>,
}

/// Cp and Ct over tip-speed ratio (rows) and pitch (columns); null where BEM has no solution.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Surfaces {
    pub tip_speed_ratio: Vec<f64>,
    pub pitch_deg: Vec<f64>,
    pub power_coefficient: Vec<Vec<Option<f64>>>,
    pub thrust_coefficient: Vec<Vec<Option<f64>>>,
    /// Points left null, and the first one's reason.
    pub unsolved_points: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_unsolved: Option<String>,
}

/// The spanwise solution at one steady state (averaged over the azimuths).
#[derive(Debug, Clone, Default, Serialize, ToSchema)]
pub struct Spanwise {
    pub wind_speed_m_per_s: f64,
    pub rotor_speed_rpm: f64,
    pub pitch_deg: f64,
    pub r_m: Vec<f64>,
    pub axial_induction: Vec<f64>,
    pub tangential_induction: Vec<f64>,
    pub inflow_angle_deg: Vec<f64>,
    pub angle_of_attack_deg: Vec<f64>,
    pub lift_coefficient: Vec<f64>,
    pub drag_coefficient: Vec<f64>,
    pub loss_factor: Vec<f64>,
    pub normal_force_n_per_m: Vec<f64>,
    pub tangential_force_n_per_m: Vec<f64>,
}

/// What produced a rotor outcome.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct RotorSettings {
    /// "nrel5mw" or "user".
    pub rotor: String,
    /// The DISCON constants taken from the NREL 5-MW (a user rotor's omitted ones).
    pub controller_defaults: Vec<String>,
    pub blades: usize,
    pub tip_radius_m: f64,
    pub hub_radius_m: f64,
    pub precone_deg: f64,
    pub shaft_tilt_deg: f64,
    pub hub_height_m: f64,
    pub stations: usize,
    pub air_density_kg_per_m3: f64,
    pub shear_exponent: f64,
    /// "Ning (2014) residual in φ, Prandtl tip and hub loss, Buhl (2005), tangential induction".
    pub bem: &'static str,
    pub drag_in_induction: bool,
    /// "beddoes_leishman" (the unsteady airfoil model's steady limit) or "static".
    pub airfoil_aerodynamics: &'static str,
    /// Azimuths averaged (8 with tilt or shear, else 1).
    pub azimuth_sectors: usize,
    pub gearbox_ratio: f64,
    pub generator_efficiency: f64,
    pub rated_power_w: f64,
    pub pitch_reference_speed_rpm: f64,
}

/// The outcome of a rotor study.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct RotorOutcome {
    pub operating_curve: OperatingCurve,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub surfaces: Option<Surfaces>,
    pub spanwise: Spanwise,
    pub settings: RotorSettings,
}

/// A performance-table rotor's failed steady state, said with the table's ranges (past its edges
/// the table's edge values hold, so no balance there means the table is too small).
fn on_table(t: &Turbine, v: f64, e: RotorError) -> StudyError {
    match &t.rotor.performance {
        Some(tab) => {
            let (l, p) = (&tab.tip_speed_ratio, &tab.pitch_rad);
            StudyError::Invalid {
                part: Part::Structure,
                message: format!(
                    "at {v} m/s no steady state on the performance table (tip-speed ratio {} to \
                     {}, pitch {:.2}° to {:.2}°): {e}",
                    l[0],
                    l[l.len() - 1],
                    p[0].to_degrees(),
                    p[p.len() - 1].to_degrees()
                ),
            }
        }
        None => e.into(),
    }
}

/// A performance-table rotor's steady state off its table: refused, with the table's ranges.
fn off_table(t: &Turbine, v: f64, tip_speed_ratio: f64, pitch_rad: f64) -> Result<(), StudyError> {
    match &t.rotor.performance {
        Some(tab) if v > 0.0 && !tab.covers(tip_speed_ratio, pitch_rad) => {
            let (l, p) = (&tab.tip_speed_ratio, &tab.pitch_rad);
            Err(StudyError::Invalid {
                part: Part::Structure,
                message: format!(
                    "at {v} m/s the steady state (tip-speed ratio {tip_speed_ratio:.3}, pitch \
                     {:.2}°) lies outside the performance table (tip-speed ratio {} to {}, \
                     pitch {:.2}° to {:.2}°)",
                    pitch_rad.to_degrees(),
                    l[0],
                    l[l.len() - 1],
                    p[0].to_degrees(),
                    p[p.len() - 1].to_degrees()
                ),
            })
        }
        _ => Ok(()),
    }
}

impl From<RotorError> for StudyError {
    fn from(e: RotorError) -> Self {
        StudyError::Invalid {
            part: Part::Structure,
            message: e.to_string(),
        }
    }
}

const RPM: f64 = 30.0 / std::f64::consts::PI;

impl RotorProblem {
    /// Solves the operating curve, the surfaces and the spanwise loads.
    pub fn solve(&self, observer: &dyn Observer) -> Result<RotorOutcome, StudyError> {
        self.turbine.check()?;
        let t = &self.turbine;
        let n_surface = self
            .surface
            .as_ref()
            .map_or(0, |s| s.tip_speed_ratio.len() * s.pitch_deg.len());
        let total = (self.wind_speeds_m_per_s.len() + n_surface / 20 + 1) as f64;
        let mut curve = OperatingCurve::default();
        for (k, &v) in self.wind_speeds_m_per_s.iter().enumerate() {
            check(observer).map_err(|_| StudyError::Cancelled)?;
            let s = t
                .steady_state(v, self.shear_exponent)
                .map_err(|e| on_table(t, v, e))?;
            off_table(t, v, s.loads.tip_speed_ratio, s.pitch_rad)?;
            let d = s.derivatives;
            let c = &mut curve;
            c.wind_speed_m_per_s.push(v);
            c.rotor_speed_rpm.push(s.rotor_speed_rad_per_s * RPM);
            c.pitch_deg.push(s.pitch_rad.to_degrees());
            c.region.push(s.region.name());
            c.thrust_n.push(s.loads.thrust_n);
            c.aerodynamic_torque_n_m.push(s.loads.torque_n_m);
            c.aerodynamic_power_w.push(s.loads.power_w);
            c.generator_speed_rpm
                .push(s.generator_speed_rad_per_s * RPM);
            c.generator_torque_n_m.push(s.generator_torque_n_m);
            c.generator_power_w.push(s.generator_power_w);
            c.power_coefficient.push(s.loads.power_coefficient);
            c.thrust_coefficient.push(s.loads.thrust_coefficient);
            c.tip_speed_ratio.push(if v > 0.0 {
                s.loads.tip_speed_ratio
            } else {
                0.0
            });
            c.dthrust_dwind_n_s_per_m.push(d.thrust_per_wind_n_s_per_m);
            c.dthrust_drotor_speed_n_s_per_rad
                .push(d.thrust_per_rotor_speed_n_s_per_rad);
            c.dthrust_dpitch_n_per_rad
                .push(d.thrust_per_pitch_n_per_rad);
            c.dtorque_dwind_n_s.push(d.torque_per_wind_n_s);
            c.dtorque_drotor_speed_n_m_s_per_rad
                .push(d.torque_per_rotor_speed_n_m_s_per_rad);
            c.dtorque_dpitch_n_m_per_rad
                .push(d.torque_per_pitch_n_m_per_rad);
            observer.report((k + 1) as f64 / total, &format!("steady state at {v} m/s"));
        }
        let surfaces = match &self.surface {
            Some(axes) => Some(self.surfaces(axes, observer, total)?),
            None => None,
        };
        let at = t.steady_state(self.spanwise_at_m_per_s, self.shear_exponent)?;
        let st = &at.loads.stations;
        let spanwise = Spanwise {
            wind_speed_m_per_s: self.spanwise_at_m_per_s,
            rotor_speed_rpm: at.rotor_speed_rad_per_s * RPM,
            pitch_deg: at.pitch_rad.to_degrees(),
            r_m: st.iter().map(|s| s.r_m).collect(),
            axial_induction: st.iter().map(|s| s.axial_induction).collect(),
            tangential_induction: st.iter().map(|s| s.tangential_induction).collect(),
            inflow_angle_deg: st.iter().map(|s| s.inflow_angle_rad.to_degrees()).collect(),
            angle_of_attack_deg: st
                .iter()
                .map(|s| s.angle_of_attack_rad.to_degrees())
                .collect(),
            lift_coefficient: st.iter().map(|s| s.lift_coefficient).collect(),
            drag_coefficient: st.iter().map(|s| s.drag_coefficient).collect(),
            loss_factor: st.iter().map(|s| s.loss_factor).collect(),
            normal_force_n_per_m: st.iter().map(|s| s.normal_n_per_m).collect(),
            tangential_force_n_per_m: st.iter().map(|s| s.tangential_n_per_m).collect(),
        };
        let r = &t.rotor;
        let c = &t.controller;
        Ok(RotorOutcome {
            operating_curve: curve,
            surfaces,
            spanwise,
            settings: RotorSettings {
                rotor: self.name.clone(),
                controller_defaults: self.controller_defaults.clone(),
                blades: r.blades,
                tip_radius_m: r.tip_radius_m,
                hub_radius_m: r.hub_radius_m,
                precone_deg: r.precone_rad.to_degrees(),
                shaft_tilt_deg: r.shaft_tilt_rad.to_degrees(),
                hub_height_m: r.hub_height_m,
                stations: r.stations.len(),
                air_density_kg_per_m3: AIR_DENSITY_KG_PER_M3,
                shear_exponent: self.shear_exponent,
                bem: "Ning (2014) residual in the inflow angle, Prandtl tip and hub loss, Buhl (2005) high induction, tangential induction; AeroDyn v15's blade: the tip loss vanishing at the last station, the induction fixed (a = 1, a' = 0) there and at a station on the hub radius, the loads linear between the stations",
                drag_in_induction: r.drag_in_induction,
                airfoil_aerodynamics: match r.airfoil_aerodynamics {
                    AirfoilAerodynamics::BeddoesLeishmanSteady => "beddoes_leishman",
                    AirfoilAerodynamics::Static => "static",
                },
                azimuth_sectors: r.sectors(self.shear_exponent),
                gearbox_ratio: t.drivetrain.gearbox_ratio,
                generator_efficiency: t.drivetrain.generator_efficiency,
                rated_power_w: c.rated_power_w,
                pitch_reference_speed_rpm: c.pitch_reference_speed_rad_per_s
                    / t.drivetrain.gearbox_ratio
                    * RPM,
            },
        })
    }

    /// Cp and Ct at each (λ, θ), the wind fixed at 10 m/s (the coefficients depend on λ and θ
    /// alone in uniform inflow; with shear, on the wind too).
    fn surfaces(
        &self,
        axes: &SurfaceAxes,
        observer: &dyn Observer,
        total: f64,
    ) -> Result<Surfaces, StudyError> {
        let rotor = &self.turbine.rotor;
        let v = 10.0;
        let done = self.wind_speeds_m_per_s.len() as f64;
        let n = axes.tip_speed_ratio.len() as f64;
        let rows_done = AtomicUsize::new(0);
        // One row per task (the rows are independent), each point of a row started from the two
        // before it: along a row the pitch steps little.
        type Row = (Vec<Option<f64>>, Vec<Option<f64>>, usize, Option<String>);
        let at = |l: f64, p: f64| OperatingPoint {
            wind_m_per_s: v,
            rotor_speed_rad_per_s: l * v / (rotor.tip_radius_m * rotor.precone_rad.cos()),
            pitch_rad: p.to_radians(),
            shear_exponent: self.shear_exponent,
        };
        // The rows' first points solved down the column first, each row's from its own.
        let p0 = axes.pitch_deg.first().copied().unwrap_or(0.0);
        let starts = WarmStart::rows_from(
            rotor,
            axes.tip_speed_ratio.iter().map(|&l| at(l, p0)),
            Fidelity::Table,
        );
        let rows: Vec<Row> = axes
            .tip_speed_ratio
            .par_iter()
            .zip(starts)
            .map(|(&l, mut warm)| {
                check(observer).map_err(|_| StudyError::Cancelled)?;
                let (mut row_p, mut row_t) = (Vec::new(), Vec::new());
                let (mut unsolved, mut first) = (0, None);
                for &p in &axes.pitch_deg {
                    let op = at(l, p);
                    let outside = rotor
                        .performance
                        .as_ref()
                        .is_some_and(|tab| !tab.covers(l, p.to_radians()));
                    let solved = match rotor.loads_from(&op, Fidelity::Table, &mut warm) {
                        Ok(_) if outside => Err(format!(
                            "tip-speed ratio {l}, pitch {p}°: outside the performance table"
                        )),
                        Ok(loads) => Ok(loads),
                        Err(e) => Err(format!("tip-speed ratio {l}, pitch {p}°: {e}")),
                    };
                    match solved {
                        Ok(loads) => {
                            row_p.push(Some(loads.power_coefficient));
                            row_t.push(Some(loads.thrust_coefficient));
                        }
                        Err(e) => {
                            unsolved += 1;
                            first.get_or_insert(e);
                            row_p.push(None);
                            row_t.push(None);
                        }
                    }
                }
                let k = rows_done.fetch_add(1, Ordering::Relaxed) + 1;
                observer.report(
                    (done + k as f64 / n * (total - done - 1.0)) / total,
                    "Cp/Ct surfaces",
                );
                Ok((row_p, row_t, unsolved, first))
            })
            .collect::<Result<_, StudyError>>()?;
        let unsolved = rows.iter().map(|r| r.2).sum();
        // The first unsolved point in the surface's order: the first row that has one.
        let first = rows.iter().find_map(|r| r.3.clone());
        let (cp, ct) = rows.into_iter().map(|r| (r.0, r.1)).unzip();
        Ok(Surfaces {
            tip_speed_ratio: axes.tip_speed_ratio.clone(),
            pitch_deg: axes.pitch_deg.clone(),
            power_coefficient: cp,
            thrust_coefficient: ct,
            unsolved_points: unsolved,
            first_unsolved: first,
        })
    }
}
