//! Steady blade-element momentum theory (Ning 2014, "A simple solution method for the blade
//! element momentum equations with guaranteed convergence", Wind Energy 17; the method of
//! CCBlade and of AeroDyn v15's BEM): at each station one residual in the inflow angle φ,
//!
//!   R(φ) = sin φ / (1 − a) − cos φ / λ_r · (1 − κ′)   (φ > 0, windmill and turbulent states)
//!   R(φ) = sin φ (1 − κ) − cos φ / λ_r · (1 − κ′)      (φ < 0, propeller brake)
//!
//! with κ = σ′ c_n / (4F sin²φ), κ′ = σ′ c_t / (4F sin φ cos φ), σ′ = B c / (2π r), F Prandtl's
//! tip × hub loss, a = κ/(1 + κ) up to κ = 2/3 and Buhl's (2005) high-induction correction above
//! it, a′ = κ′/(1 − κ′) (drag in both inductions, as AeroDyn's `TanInd`, `AIDrag`, `TIDrag`).
//! R is bracketed on (0, π/2], else (−π/4, 0), else (π/2, π) and solved by Brent's method, so a
//! station either converges or is reported by index and operating point. With shaft tilt the
//! inflow varies round the rotor, and with a sheared wind: the loads are averaged over 8 azimuths
//! (CCBlade's `nSector`).

use std::f64::consts::PI;

use super::error::RotorError;
use super::geometry::{Rotor, Station};

/// Air density of AeroDyn's NREL 5-MW model (AirDens), kg/m³.
pub const AIR_DENSITY_KG_PER_M3: f64 = 1.225;

/// Azimuths averaged when the shaft is tilted or the wind sheared.
pub const SECTORS: usize = 8;

/// Where the rotor runs: hub-height wind, rotor speed, collective pitch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OperatingPoint {
    pub wind_m_per_s: f64,
    pub rotor_speed_rad_per_s: f64,
    /// Collective blade pitch, rad (positive to feather).
    pub pitch_rad: f64,
    /// The power law of the wind's vertical profile, V(z) = V (z / z_hub)^α (0: uniform).
    pub shear_exponent: f64,
}

/// One station's solution, averaged over the azimuths.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StationLoads {
    pub r_m: f64,
    pub axial_induction: f64,
    pub tangential_induction: f64,
    pub inflow_angle_rad: f64,
    pub angle_of_attack_rad: f64,
    pub lift_coefficient: f64,
    pub drag_coefficient: f64,
    pub loss_factor: f64,
    /// Force per unit length normal to the rotor plane (out of plane), N/m.
    pub normal_n_per_m: f64,
    /// Force per unit length in the rotor plane, driving the rotor, N/m.
    pub tangential_n_per_m: f64,
}

/// The rotor's loads at one operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct RotorLoads {
    /// Aerodynamic thrust along the shaft, N (OpenFAST's RtAeroFxh).
    pub thrust_n: f64,
    /// Aerodynamic torque about the shaft, N·m (RtAeroMxh).
    pub torque_n_m: f64,
    /// Aerodynamic power QΩ, W.
    pub power_w: f64,
    pub power_coefficient: f64,
    pub thrust_coefficient: f64,
    pub tip_speed_ratio: f64,
    pub stations: Vec<StationLoads>,
}

/// The flow at a station: axial (normal to the rotor plane) and tangential speeds.
#[derive(Debug, Clone, Copy)]
struct Inflow {
    vx: f64,
    vy: f64,
}

/// Prandtl's tip and hub loss at radius r for inflow angle φ.
fn loss(rotor: &Rotor, r: f64, phi: f64) -> f64 {
    let b = rotor.blades as f64;
    let s = phi.sin().abs().max(1e-12);
    let tip = 2.0 / PI
        * (-(b / 2.0) * (rotor.tip_radius_m - r) / (r * s))
            .exp()
            .min(1.0)
            .acos();
    let hub = if rotor.hub_radius_m > 0.0 {
        2.0 / PI
            * (-(b / 2.0) * (r - rotor.hub_radius_m) / (rotor.hub_radius_m * s))
                .exp()
                .min(1.0)
                .acos()
    } else {
        1.0
    };
    tip * hub
}

/// Everything at inflow angle φ: the residual and the state it implies.
struct AtPhi {
    residual: f64,
    a: f64,
    ap: f64,
    alpha: f64,
    cl: f64,
    cd: f64,
    f: f64,
    cn: f64,
    ct: f64,
    inside_polar: bool,
}

fn at_phi(rotor: &Rotor, st: &Station, pitch: f64, flow: Inflow, phi: f64) -> AtPhi {
    let polar = &rotor.polars[st.airfoil];
    let alpha = phi - (st.twist_rad + pitch);
    let (lo, hi) = polar.range_rad();
    let inside_polar = alpha >= lo - 1e-12 && alpha <= hi + 1e-12;
    let (cl, cd) = polar.at(alpha.clamp(lo, hi)).unwrap_or((0.0, 0.0));
    let (s, c) = phi.sin_cos();
    let cn = cl * c + cd * s;
    let ct = cl * s - cd * c;
    let f = loss(rotor, st.r_m, phi);
    let sigma = rotor.blades as f64 * st.chord_m / (2.0 * PI * st.r_m);
    let k = sigma * cn / (4.0 * f * s * s);
    let kp = sigma * ct / (4.0 * f * s * c);
    let lambda = flow.vy / flow.vx;
    let (a, residual) = if phi > 0.0 {
        let a = if k <= 2.0 / 3.0 {
            k / (1.0 + k)
        } else {
            // Buhl (2005): the empirical thrust coefficient with the loss factor.
            let g1 = 2.0 * f * k - (10.0 / 9.0 - f);
            let g2 = (2.0 * f * k - f * (4.0 / 3.0 - f)).max(0.0);
            let g3 = 2.0 * f * k - (25.0 / 9.0 - 2.0 * f);
            if g3.abs() < 1e-6 {
                1.0 - 1.0 / (2.0 * g2.sqrt())
            } else {
                (g1 - g2.sqrt()) / g3
            }
        };
        (a, s / (1.0 - a) - c / lambda * (1.0 - kp))
    } else {
        let a = if k > 1.0 { k / (k - 1.0) } else { 0.0 };
        (a, s * (1.0 - k) - c / lambda * (1.0 - kp))
    };
    AtPhi {
        residual,
        a,
        ap: kp / (1.0 - kp),
        alpha,
        cl,
        cd,
        f,
        cn,
        ct,
        inside_polar,
    }
}

/// Brent's method on [lo, hi] (a sign change there).
fn brent(mut f: impl FnMut(f64) -> f64, lo: f64, hi: f64) -> Option<f64> {
    let mut convergency = roots::SimpleConvergency {
        eps: 1e-12,
        max_iter: 200,
    };
    roots::find_root_brent(lo, hi, &mut f, &mut convergency).ok()
}

/// Solves one station.
fn station(
    rotor: &Rotor,
    index: usize,
    op: &OperatingPoint,
    flow: Inflow,
) -> Result<StationLoads, RotorError> {
    let st = &rotor.stations[index];
    let r = st.r_m;
    let zero = StationLoads {
        r_m: r,
        loss_factor: 0.0,
        ..StationLoads::default()
    };
    // No load where the loss factor vanishes (the hub and the tip) or with no flow.
    if r <= rotor.hub_radius_m + 1e-9 || r >= rotor.tip_radius_m - 1e-9 {
        return Ok(zero);
    }
    if flow.vx.abs() < 1e-12 || flow.vy.abs() < 1e-12 {
        return Ok(zero);
    }
    let g = |phi: f64| at_phi(rotor, st, op.pitch_rad, flow, phi).residual;
    let eps = 1e-6;
    let brackets = [(eps, PI / 2.0), (-PI / 4.0, -eps), (PI / 2.0, PI - eps)];
    let phi = brackets
        .iter()
        .find(|(a, b)| {
            let (fa, fb) = (g(*a), g(*b));
            fa.is_finite() && fb.is_finite() && fa * fb <= 0.0
        })
        .and_then(|(a, b)| brent(g, *a, *b))
        .ok_or(RotorError::NoSolution {
            station: index + 1,
            r_m: r,
            wind_m_per_s: op.wind_m_per_s,
            rotor_speed_rpm: op.rotor_speed_rad_per_s * 30.0 / PI,
            pitch_deg: op.pitch_rad.to_degrees(),
        })?;
    let s = at_phi(rotor, st, op.pitch_rad, flow, phi);
    if !s.inside_polar {
        return Err(RotorError::PolarRange {
            airfoil: rotor.polars[st.airfoil].name.clone(),
            station: index + 1,
            alpha_deg: s.alpha.to_degrees(),
        });
    }
    let w2 = (flow.vx * (1.0 - s.a)).powi(2) + (flow.vy * (1.0 + s.ap)).powi(2);
    let q = 0.5 * AIR_DENSITY_KG_PER_M3 * w2 * st.chord_m;
    Ok(StationLoads {
        r_m: r,
        axial_induction: s.a,
        tangential_induction: s.ap,
        inflow_angle_rad: phi,
        angle_of_attack_rad: s.alpha,
        lift_coefficient: s.cl,
        drag_coefficient: s.cd,
        loss_factor: s.f,
        normal_n_per_m: s.cn * q,
        tangential_n_per_m: s.ct * q,
    })
}

/// ∫ y dr by the trapezoid rule on the stations, zero load at the hub and the tip beyond them.
fn along_blade(rotor: &Rotor, values: &[f64]) -> f64 {
    let mut r: Vec<f64> = vec![rotor.hub_radius_m];
    let mut y: Vec<f64> = vec![0.0];
    for (s, v) in rotor.stations.iter().zip(values) {
        r.push(s.r_m);
        y.push(*v);
    }
    r.push(rotor.tip_radius_m);
    y.push(0.0);
    (1..r.len())
        .map(|i| 0.5 * (r[i] - r[i - 1]) * (y[i] + y[i - 1]))
        .sum()
}

impl Rotor {
    /// The steady loads at `op` (hub-height wind uniform over the rotor, no yaw).
    pub fn loads(&self, op: &OperatingPoint) -> Result<RotorLoads, RotorError> {
        if !(op.wind_m_per_s.is_finite()
            && op.rotor_speed_rad_per_s.is_finite()
            && op.pitch_rad.is_finite())
        {
            return Err(RotorError::Invalid(
                "the operating point must be finite".into(),
            ));
        }
        // A rotor built by hand could hold an airfoil index out of range: refuse, never panic.
        self.check()?;
        // CCBlade's conventions: precone positive downwind, tilt positive up.
        let (sc, cc) = (-self.precone_rad).sin_cos();
        let st = (-self.shaft_tilt_rad).sin();
        let ct = self.shaft_tilt_rad.cos();
        let sectors = if self.shaft_tilt_rad != 0.0 || op.shear_exponent != 0.0 {
            SECTORS
        } else {
            1
        };
        let n = self.stations.len();
        let mut sum = vec![StationLoads::default(); n];
        let (mut thrust, mut torque) = (0.0, 0.0);
        for k in 0..sectors {
            let psi = 2.0 * PI * k as f64 / sectors as f64;
            let (sa, ca) = psi.sin_cos();
            let mut loads = Vec::with_capacity(n);
            for (j, s) in self.stations.iter().enumerate() {
                // The station's height above the hub (CCBlade's windComponents, no yaw).
                let (x_az, z_az) = (-s.r_m * sc, s.r_m * cc);
                let above_hub = z_az * ca * ct - x_az * st;
                let v = op.wind_m_per_s
                    * (1.0 + above_hub / self.hub_height_m)
                        .max(0.0)
                        .powf(op.shear_exponent);
                let flow = Inflow {
                    vx: v * (st * ca * sc + ct * cc),
                    vy: v * st * sa + op.rotor_speed_rad_per_s * s.r_m * cc,
                };
                loads.push(station(self, j, op, flow)?);
            }
            let np: Vec<f64> = loads.iter().map(|l| l.normal_n_per_m * cc).collect();
            let tq: Vec<f64> = loads
                .iter()
                .map(|l| l.tangential_n_per_m * l.r_m * cc)
                .collect();
            thrust += self.blades as f64 * along_blade(self, &np);
            torque += self.blades as f64 * along_blade(self, &tq);
            for (acc, l) in sum.iter_mut().zip(&loads) {
                acc.r_m = l.r_m;
                acc.axial_induction += l.axial_induction;
                acc.tangential_induction += l.tangential_induction;
                acc.inflow_angle_rad += l.inflow_angle_rad;
                acc.angle_of_attack_rad += l.angle_of_attack_rad;
                acc.lift_coefficient += l.lift_coefficient;
                acc.drag_coefficient += l.drag_coefficient;
                acc.loss_factor += l.loss_factor;
                acc.normal_n_per_m += l.normal_n_per_m;
                acc.tangential_n_per_m += l.tangential_n_per_m;
            }
        }
        let m = sectors as f64;
        let stations = sum
            .into_iter()
            .map(|s| StationLoads {
                r_m: s.r_m,
                axial_induction: s.axial_induction / m,
                tangential_induction: s.tangential_induction / m,
                inflow_angle_rad: s.inflow_angle_rad / m,
                angle_of_attack_rad: s.angle_of_attack_rad / m,
                lift_coefficient: s.lift_coefficient / m,
                drag_coefficient: s.drag_coefficient / m,
                loss_factor: s.loss_factor / m,
                normal_n_per_m: s.normal_n_per_m / m,
                tangential_n_per_m: s.tangential_n_per_m / m,
            })
            .collect();
        let (thrust, torque) = (thrust / m, torque / m);
        let power = torque * op.rotor_speed_rad_per_s;
        let area = self.swept_area_m2();
        let v = op.wind_m_per_s;
        let q = 0.5 * AIR_DENSITY_KG_PER_M3 * area * v * v;
        let (cp, ctc) = if v > 0.0 {
            (power / (q * v), thrust / q)
        } else {
            (0.0, 0.0)
        };
        Ok(RotorLoads {
            thrust_n: thrust,
            torque_n_m: torque,
            power_w: power,
            power_coefficient: cp,
            thrust_coefficient: ctc,
            tip_speed_ratio: if v > 0.0 {
                op.rotor_speed_rad_per_s * self.tip_radius_m * cc / v
            } else {
                f64::INFINITY
            },
            stations,
        })
    }
}
