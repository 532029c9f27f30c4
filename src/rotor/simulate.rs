//! The turbine on the tower's modes in the time domain, nonlinear: the rotor's quasi-steady thrust
//! and torque at the wind it sees relative to the moving hub, the rotor's speed integrated with
//! the drivetrain's inertia, and the baseline controller (DISCON's logic) stepping with the
//! record — the generator-speed low-pass filter, the torque law on the filtered speed, the
//! gain-scheduled PI pitch loop with its anti-windup and the pitch-rate limit, the torque's
//! rate limit (VS_MaxRat).
//!
//! The rotor is the BEM's own, tabulated once over tip-speed ratio and pitch
//! ([`quasi_steady_table`]: C_t and C_q of the uniform inflow, the tilt's azimuth average
//! included; cubic in λ and θ, [`PerformanceTable::coefficients_cubic`]), so a step costs table
//! lookups instead of BEM solves. With each mode's modal mass M̃ⱼ, stiffness K̃ⱼ, damping C̃ⱼ,
//! the hub's participation φⱼ and the relative wind u = V + v − Σⱼ φⱼη̇ⱼ (the modes coupled
//! through the hub's velocity):
//!
//! M̃ⱼ η̈ⱼ + C̃ⱼ η̇ⱼ + K̃ⱼ ηⱼ = φⱼ T(u, Ω, θ) + F_g,ⱼ (+ F(t) on the solved mode),
//! J Ω̇ = Q(u, Ω, θ) − N T_g / η_gb,
//!
//! integrated by classical Runge–Kutta with the controller's torque and pitch held over each
//! step (the controller runs once a step, as DISCON does once a call), v (and F(t), another
//! modal force such as the waves', [`TimeDomainTurbine::simulate_forced`]) linear between its
//! samples. A step is cut into [`TimeDomainTurbine::substeps`] equal Runge–Kutta steps so
//! that ωh ≤ [`MAX_OMEGA_H`] for the stiffest mode (the RNA tower's third, 5.2 Hz, at Δt
//! 0.05 s: 4; the first mode alone: 1), where classical RK4's numerical damping is 2·10⁻⁴ of
//! critical and its period error 5·10⁻⁴. Linearised, this is exactly [`super::linear`]'s model with the
//! filter and the PI loop in continuous time; the tests check the two against each other at
//! small amplitude.

use super::bem::{OperatingPoint, AIR_DENSITY_KG_PER_M3};
use super::controller::{SteadyState, Turbine};
use super::error::RotorError;
use super::geometry::Rotor;
use super::response::TowerMode;
use super::table::PerformanceTable;
use crate::observe::Cancelled;

/// The tip-speed ratios of the quasi-steady table: 0.5 to 20 in steps of 0.25 (the NREL 5-MW
/// runs at 7.5 below rated, 2.5–4 near cut-out; a gust or a lull moves it a few units), then
/// to 40 in steps of 2 (an idling rotor in a lull).
pub fn table_tip_speed_ratios() -> Vec<f64> {
    let fine = (0..=78).map(|i| 0.5 + 0.25 * i as f64);
    let coarse = (1..=10).map(|i| 20.0 + 2.0 * i as f64);
    fine.chain(coarse).collect()
}

/// The pitch angles of the quasi-steady table: −2° to 40° in steps of 0.5° (the NREL 5-MW's
/// steady pitch reaches 23.5° at 25 m/s).
pub fn table_pitches_rad() -> Vec<f64> {
    (0..=84)
        .map(|i| (-2.0 + 0.5 * i as f64).to_radians())
        .collect()
}

/// The rotor's C_t and C_q of uniform inflow (no shear) on the grid of `tip_speed_ratio` ×
/// `pitch_rad` by its BEM at the wind `wind_m_per_s`, each row in λ solved from the one before
/// it; C_p = λ C_q. A point where a station does not converge is the error, with its λ and
/// pitch.
///
/// The coefficients are not quite functions of (λ, θ) alone: the airfoils' Beddoes–Leishman
/// coefficients depend on the Mach number of the blade's relative speed, which at a fixed λ
/// scales with the wind (the NREL 5-MW's C_t at its 5 m/s operating point is 0.3 % higher
/// tabulated at 10 m/s, 1.7 % at 20 m/s). Tabulate at the record's mean wind: a fluctuation of
/// a fifth of it then moves C_t by under 0.1 %.
pub fn quasi_steady_table(
    rotor: &Rotor,
    tip_speed_ratio: &[f64],
    pitch_rad: &[f64],
    wind_m_per_s: f64,
) -> Result<PerformanceTable, RotorError> {
    if !(wind_m_per_s.is_finite() && wind_m_per_s > 0.0) {
        return Err(RotorError::Invalid(format!(
            "the quasi-steady table's wind must be positive and finite, not {wind_m_per_s} m/s"
        )));
    }
    let wind = wind_m_per_s;
    let arm = rotor.tip_radius_m * rotor.precone_rad.cos();
    let q = 0.5 * AIR_DENSITY_KG_PER_M3 * rotor.swept_area_m2() * wind * wind;
    let (nl, np) = (tip_speed_ratio.len(), pitch_rad.len());
    let mut ct = vec![vec![0.0; np]; nl];
    let mut cq = vec![vec![0.0; np]; nl];
    let mut cp = vec![vec![0.0; np]; nl];
    for (j, pitch) in pitch_rad.iter().enumerate() {
        let mut warm = super::bem::WarmStart::along_a_line();
        for (i, lambda) in tip_speed_ratio.iter().enumerate() {
            let op = OperatingPoint {
                wind_m_per_s: wind,
                rotor_speed_rad_per_s: lambda * wind / arm,
                pitch_rad: *pitch,
                shear_exponent: 0.0,
            };
            let loads = rotor
                .loads_from(&op, super::bem::Fidelity::Full, &mut warm)
                .map_err(|e| {
                    RotorError::Invalid(format!(
                        "the quasi-steady table at λ = {lambda}, pitch {:.1}°: {e}",
                        pitch.to_degrees()
                    ))
                })?;
            ct[i][j] = loads.thrust_n / q;
            cq[i][j] = loads.torque_n_m / (q * arm);
            cp[i][j] = lambda * cq[i][j];
        }
    }
    Ok(PerformanceTable {
        tip_speed_ratio: tip_speed_ratio.to_vec(),
        pitch_rad: pitch_rad.to_vec(),
        power_coefficient: cp,
        thrust_coefficient: ct,
        torque_coefficient: cq,
    })
}

/// The turbine's nonlinear time-domain model on the tower's modes.
#[derive(Debug, Clone)]
pub struct TimeDomainTurbine<'a> {
    pub turbine: &'a Turbine,
    /// The rotor's quasi-steady C_t and C_q ([`quasi_steady_table`], at the record's mean wind).
    pub table: &'a PerformanceTable,
    /// The solved mode (the record's η; an external force acts on it).
    pub mode: TowerMode,
    /// Further modes, coupled to it and to the rotor through the hub's velocity (empty: the
    /// solved mode alone).
    pub coupled: &'a [TowerMode],
    pub time_step_s: f64,
}

/// The largest ωh of a Runge–Kutta step for the stiffest mode (see the module's note).
pub const MAX_OMEGA_H: f64 = 0.5;

/// Runge–Kutta steps per record step of `time_step_s` for a stiffest mode at
/// `stiffest_rad_per_s`: ωh ≤ [`MAX_OMEGA_H`], at least 1.
pub fn substeps_for(stiffest_rad_per_s: f64, time_step_s: f64) -> usize {
    ((stiffest_rad_per_s * time_step_s / MAX_OMEGA_H).ceil() as usize).max(1)
}

/// One further mode's record: its coordinate, rate and acceleration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ModalSeries {
    pub eta: Vec<f64>,
    pub eta_dot: Vec<f64>,
    pub eta_ddot: Vec<f64>,
}

/// One simulated record, the samples after the transient.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TurbineRecord {
    /// The mode's coordinate η, its rate and its acceleration.
    pub eta: Vec<f64>,
    pub eta_dot: Vec<f64>,
    pub eta_ddot: Vec<f64>,
    /// The aerodynamic thrust, N.
    pub thrust_n: Vec<f64>,
    pub rotor_speed_rad_per_s: Vec<f64>,
    pub pitch_rad: Vec<f64>,
    /// Electrical power, W.
    pub power_w: Vec<f64>,
    /// The generator torque commanded, N·m (high-speed shaft).
    pub generator_torque_n_m: Vec<f64>,
    /// The coupled modes' records, in [`TimeDomainTurbine::coupled`]'s order.
    pub coupled: Vec<ModalSeries>,
    /// Steps (all, the transient's included) whose (λ, θ) left the table (its edge values
    /// held), whose relative wind fell under [`MIN_RELATIVE_WIND_M_PER_S`], whose pitch
    /// command the rate limit cut, and whose torque command VS_MaxRat cut.
    pub off_table_steps: usize,
    pub calm_steps: usize,
    pub rate_limited_steps: usize,
    pub torque_rate_limited_steps: usize,
}

/// The relative wind below which the rotor is taken as unloaded, m/s.
pub const MIN_RELATIVE_WIND_M_PER_S: f64 = 0.1;

/// The controller's state between steps (DISCON's saved variables).
#[derive(Debug, Clone, Copy)]
struct ControllerState {
    filtered_speed_rad_per_s: f64,
    integral_rad_s_per_rad: f64,
    pitch_rad: f64,
    torque_n_m: f64,
    /// Whether the last call's torque change was cut by VS_MaxRat.
    torque_rate_limited: bool,
}

/// What the rotor did at one stage.
struct Stage {
    thrust: f64,
    on_table: bool,
    calm: bool,
}

/// How many steps between two looks at the cancel flag.
const CHECK_EVERY: usize = 2048;

impl TimeDomainTurbine<'_> {
    /// Thrust and aerodynamic torque at relative wind `u`, rotor speed `omega`, pitch `pitch`,
    /// and whether (λ, θ) lay on the table.
    fn aero(&self, u: f64, omega: f64, pitch: f64) -> (f64, f64, bool) {
        let rotor = &self.turbine.rotor;
        let arm = rotor.tip_radius_m * rotor.precone_rad.cos();
        if u < MIN_RELATIVE_WIND_M_PER_S {
            return (0.0, 0.0, true);
        }
        let lambda = omega * arm / u;
        let q = 0.5 * AIR_DENSITY_KG_PER_M3 * rotor.swept_area_m2() * u * u;
        let (t, c) = self.table.coefficients_cubic(lambda, pitch);
        (q * t, q * arm * c, self.table.covers(lambda, pitch))
    }

    /// The derivatives `d` of the state (η, η̇, Ω of the solved mode and the rotor, then η, η̇
    /// of each coupled mode) at wind fluctuation `v` and external modal force `f`, the controls
    /// held.
    fn rates(
        &self,
        y: &[f64],
        (v, f): (f64, f64),
        mean: f64,
        c: &ControllerState,
        d: &mut [f64],
    ) -> Stage {
        let m = &self.mode;
        let drive = &self.turbine.drivetrain;
        let hub = self
            .coupled
            .iter()
            .enumerate()
            .fold(m.participation * y[1], |h, (j, mj)| {
                h + mj.participation * y[4 + 2 * j]
            });
        let u = mean + v - hub;
        let (thrust, torque, on_table) = self.aero(u, y[2], c.pitch_rad);
        d[0] = y[1];
        d[1] = (m.participation * thrust + m.steady_modal_force_n + f
            - m.modal_damping_kg_per_s * y[1]
            - m.modal_stiffness_n_per_m * y[0])
            / m.modal_mass_kg;
        let inertia =
            drive.rotor_inertia_kg_m2 + drive.gearbox_ratio.powi(2) * drive.generator_inertia_kg_m2;
        let shaft = c.torque_n_m * drive.gearbox_ratio / drive.gearbox_efficiency;
        d[2] = (torque - shaft) / inertia;
        for (j, mj) in self.coupled.iter().enumerate() {
            let (eta, eta_dot) = (y[3 + 2 * j], y[4 + 2 * j]);
            d[3 + 2 * j] = eta_dot;
            d[4 + 2 * j] = (mj.participation * thrust + mj.steady_modal_force_n
                - mj.modal_damping_kg_per_s * eta_dot
                - mj.modal_stiffness_n_per_m * eta)
                / mj.modal_mass_kg;
        }
        Stage {
            thrust,
            on_table,
            calm: u < MIN_RELATIVE_WIND_M_PER_S,
        }
    }

    /// How many Runge–Kutta steps a record's step is cut into: ωh ≤ [`MAX_OMEGA_H`] for the
    /// stiffest mode.
    pub fn substeps(&self) -> usize {
        let stiffest = std::iter::once(&self.mode)
            .chain(self.coupled)
            .map(TowerMode::natural_frequency_rad_per_s)
            .fold(0.0, f64::max);
        substeps_for(stiffest, self.time_step_s)
    }

    /// One controller call at generator speed `gen_speed`: the filter, the torque law on the
    /// filtered speed, the PI pitch loop (anti-windup on the integral, the pitch limits and the
    /// rate limit); whether the rate limit cut the command.
    fn control(&self, c: &mut ControllerState, gen_speed: f64) -> bool {
        let k = &self.turbine.controller;
        let dt = self.time_step_s;
        let alpha = (-dt * k.corner_frequency_rad_per_s).exp();
        c.filtered_speed_rad_per_s = (1.0 - alpha) * gen_speed + alpha * c.filtered_speed_rad_per_s;
        let w = c.filtered_speed_rad_per_s;
        // The torque law at the pitch last commanded (its region 3 by pitch), its change per
        // call held to VS_MaxRat, as DISCON.
        let torque = k.generator_torque(w, c.pitch_rad).0;
        let torque_step = k.torque_max_rate_n_m_per_s * dt;
        c.torque_rate_limited = (torque - c.torque_n_m).abs() > torque_step;
        c.torque_n_m += (torque - c.torque_n_m).clamp(-torque_step, torque_step);
        let gk = k.gain_schedule(c.pitch_rad);
        let error = w - k.pitch_reference_speed_rad_per_s;
        c.integral_rad_s_per_rad = (c.integral_rad_s_per_rad + error * dt).clamp(
            k.pitch_min_rad / (gk * k.pitch_ki),
            k.pitch_max_rad / (gk * k.pitch_ki),
        );
        let command = (gk * (k.pitch_kp_s * error + k.pitch_ki * c.integral_rad_s_per_rad))
            .clamp(k.pitch_min_rad, k.pitch_max_rad);
        let step = k.pitch_max_rate_rad_per_s * dt;
        let limited = (command - c.pitch_rad).abs() > step;
        c.pitch_rad += (command - c.pitch_rad).clamp(-step, step);
        limited
    }

    /// The record of `wind` (the rotor-effective wind's fluctuation about the steady state's
    /// mean, one sample a step), started at `steady` (the mode at its static deflection, the
    /// rotor at its speed and pitch, the integrator where it holds that pitch), the first
    /// `skip` steps dropped; `cancelled` is asked every few thousand steps.
    pub fn simulate(
        &self,
        steady: &SteadyState,
        wind: &[f64],
        skip: usize,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<TurbineRecord, Cancelled> {
        self.simulate_forced(steady, wind, &[], skip, cancelled)
    }

    /// [`Self::simulate`] with another modal force beside the rotor's (the waves'), one sample
    /// a step (linear between samples, as the wind; absent samples are zero), N.
    pub fn simulate_forced(
        &self,
        steady: &SteadyState,
        wind: &[f64],
        force: &[f64],
        skip: usize,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<TurbineRecord, Cancelled> {
        let m = &self.mode;
        let k = &self.turbine.controller;
        let n_gb = self.turbine.drivetrain.gearbox_ratio;
        let dt = self.time_step_s;
        let mean = steady.wind_m_per_s;
        let gk = k.gain_schedule(steady.pitch_rad);
        let mut c = ControllerState {
            filtered_speed_rad_per_s: steady.generator_speed_rad_per_s,
            integral_rad_s_per_rad: steady.pitch_rad.max(k.pitch_min_rad) / (gk * k.pitch_ki),
            pitch_rad: steady.pitch_rad,
            torque_n_m: steady.generator_torque_n_m,
            torque_rate_limited: false,
        };
        let at_rest = |m: &TowerMode| {
            (m.participation * steady.loads.thrust_n + m.steady_modal_force_n)
                / m.modal_stiffness_n_per_m
        };
        let mut y = vec![at_rest(m), 0.0, steady.rotor_speed_rad_per_s];
        for mj in self.coupled {
            y.extend([at_rest(mj), 0.0]);
        }
        let n = y.len();
        let kept = wind.len().saturating_sub(skip);
        let series = || Vec::with_capacity(kept);
        let mut out = TurbineRecord {
            eta: series(),
            eta_dot: series(),
            eta_ddot: series(),
            thrust_n: series(),
            rotor_speed_rad_per_s: series(),
            pitch_rad: series(),
            power_w: series(),
            generator_torque_n_m: series(),
            coupled: (0..self.coupled.len())
                .map(|_| ModalSeries {
                    eta: series(),
                    eta_dot: series(),
                    eta_ddot: series(),
                })
                .collect(),
            ..TurbineRecord::default()
        };
        let eff = self.turbine.drivetrain.generator_efficiency;
        let substeps = self.substeps();
        let h = dt / substeps as f64;
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut stage = vec![0.0; n];
        let add = |stage: &mut [f64], y: &[f64], d: &[f64], h: f64| {
            for ((s, y), d) in stage.iter_mut().zip(y).zip(d) {
                *s = y + h * d;
            }
        };
        for (i, v0) in wind.iter().enumerate() {
            if i % CHECK_EVERY == 0 && cancelled() {
                return Err(Cancelled);
            }
            if self.control(&mut c, y[2] * n_gb) {
                out.rate_limited_steps += 1;
            }
            out.torque_rate_limited_steps += usize::from(c.torque_rate_limited);
            let v1 = wind.get(i + 1).copied().unwrap_or(*v0);
            let f0 = force.get(i).copied().unwrap_or(0.0);
            let f1 = force.get(i + 1).copied().unwrap_or(f0);
            // The wind and the force at a fraction `a` of the step, linear between samples.
            let at = |a: f64| ((1.0 - a) * v0 + a * v1, (1.0 - a) * f0 + a * f1);
            for sub in 0..substeps {
                let a0 = sub as f64 / substeps as f64;
                let am = (sub as f64 + 0.5) / substeps as f64;
                let a1 = (sub + 1) as f64 / substeps as f64;
                let first = self.rates(&y, at(a0), mean, &c, &mut k1);
                if sub == 0 {
                    out.off_table_steps += usize::from(!first.on_table);
                    out.calm_steps += usize::from(first.calm);
                    if i >= skip {
                        out.eta.push(y[0]);
                        out.eta_dot.push(y[1]);
                        out.eta_ddot.push(k1[1]);
                        out.thrust_n.push(first.thrust);
                        out.rotor_speed_rad_per_s.push(y[2]);
                        out.pitch_rad.push(c.pitch_rad);
                        out.power_w.push(c.torque_n_m * y[2] * n_gb * eff);
                        out.generator_torque_n_m.push(c.torque_n_m);
                        for (j, r) in out.coupled.iter_mut().enumerate() {
                            r.eta.push(y[3 + 2 * j]);
                            r.eta_dot.push(y[4 + 2 * j]);
                            r.eta_ddot.push(k1[4 + 2 * j]);
                        }
                    }
                }
                add(&mut stage, &y, &k1, 0.5 * h);
                self.rates(&stage, at(am), mean, &c, &mut k2);
                add(&mut stage, &y, &k2, 0.5 * h);
                self.rates(&stage, at(am), mean, &c, &mut k3);
                add(&mut stage, &y, &k3, h);
                self.rates(&stage, at(a1), mean, &c, &mut k4);
                for (j, y) in y.iter_mut().enumerate() {
                    *y += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
            }
        }
        Ok(out)
    }
}
