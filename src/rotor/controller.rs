//! The baseline controller of the NREL 5-MW turbine (Jonkman et al. 2009, NREL/TP-500-38060,
//! §7; the DISCON source's constants): a generator-torque law over five regions and a
//! gain-scheduled PI pitch controller on the filtered generator speed, and the steady state they
//! reach with the rotor at any wind speed.
//!
//! Torque law on the generator (HSS) speed ω_g, the regions of DISCON:
//! - 1 (ω_g ≤ `VS_CtInSp`): no torque; the rotor idles where its aerodynamic torque vanishes;
//! - 1½: a straight line from cut-in up to the start of region 2;
//! - 2: the optimal-tracking law K ω_g²;
//! - 2½: a straight line to rated torque at `VS_RtGnSp`, through the synchronous speed of a
//!   generator with slip `VS_SlPc`;
//! - 3 (ω_g ≥ `VS_RtGnSp` or pitch ≥ `VS_Rgn3MP`): constant power `VS_RtPwr` / ω_g;
//!   never above `VS_MaxTq`.
//!
//! The PI pitch loop integrates the speed error, so in a steady state with the pitch above its
//! minimum the generator runs at `PC_RefSpd` exactly; with the pitch at its minimum (anti-windup)
//! the torque law alone sets the speed. Its gains (`PC_KP`, `PC_KI`, scheduled by 1/(1 + θ/`PC_KK`))
//! and the speed filter do not move a steady state; they are kept for the linearised loop.

use std::f64::consts::PI;

use super::bem::{brent_between, Derivatives, Fidelity, OperatingPoint, RotorLoads, WarmStart};
use super::error::RotorError;
use super::geometry::Rotor;

/// The drivetrain between rotor and generator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drivetrain {
    /// Generator speed over rotor speed (GBRatio).
    pub gearbox_ratio: f64,
    /// Gearbox efficiency, 0 < η ≤ 1 (GBoxEff).
    pub gearbox_efficiency: f64,
    /// Electrical power over generator shaft power, 0 < η ≤ 1 (the controller's VS_GenEff).
    pub generator_efficiency: f64,
    /// Generator inertia about the HSS, kg·m² (GenIner).
    pub generator_inertia_kg_m2: f64,
    /// Hub inertia about the shaft, kg·m² (HubIner).
    pub hub_inertia_kg_m2: f64,
    /// Rotor inertia about the shaft, blades and hub, kg·m².
    pub rotor_inertia_kg_m2: f64,
}

/// The baseline controller's constants, in DISCON's units (generator side, rad/s, N·m, rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Controller {
    /// Corner frequency of the generator-speed low-pass filter, rad/s (CornerFreq).
    pub corner_frequency_rad_per_s: f64,
    /// Proportional gain at zero pitch, s (PC_KP).
    pub pitch_kp_s: f64,
    /// Integral gain at zero pitch (PC_KI).
    pub pitch_ki: f64,
    /// Pitch at which the gains have halved, rad (PC_KK).
    pub pitch_kk_rad: f64,
    pub pitch_min_rad: f64,
    pub pitch_max_rad: f64,
    /// Maximum pitch rate, rad/s (PC_MaxRat).
    pub pitch_max_rate_rad_per_s: f64,
    /// Generator speed the pitch loop holds, rad/s (PC_RefSpd).
    pub pitch_reference_speed_rad_per_s: f64,
    /// Cut-in generator speed, rad/s (VS_CtInSp).
    pub cut_in_speed_rad_per_s: f64,
    /// Generator speed where region 2 begins, rad/s (VS_Rgn2Sp).
    pub region2_start_rad_per_s: f64,
    /// Optimal-mode gain K, N·m/(rad/s)² (VS_Rgn2K).
    pub region2_gain: f64,
    /// Rated generator speed, rad/s (VS_RtGnSp).
    pub rated_speed_rad_per_s: f64,
    /// Rated generator shaft power in region 3, W (VS_RtPwr).
    pub rated_power_w: f64,
    /// Slip of the region 2½ line, per cent (VS_SlPc).
    pub slip_pct: f64,
    /// Maximum generator torque, N·m (VS_MaxTq).
    pub max_torque_n_m: f64,
    /// Maximum rate of the generator torque, N·m/s (VS_MaxRat): DISCON limits the commanded
    /// torque's change per call to it (time domain only; the linearised loops' small signals
    /// never reach it).
    pub torque_max_rate_n_m_per_s: f64,
    /// Pitch above which the torque law is region 3's whatever the speed, rad (VS_Rgn3MP).
    pub region3_min_pitch_rad: f64,
}

/// A region of the torque law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Region {
    /// Below cut-in: no generator torque.
    One,
    OneAndHalf,
    Two,
    TwoAndHalf,
    Three,
}

impl Region {
    pub fn name(self) -> &'static str {
        match self {
            Region::One => "1",
            Region::OneAndHalf => "1.5",
            Region::Two => "2",
            Region::TwoAndHalf => "2.5",
            Region::Three => "3",
        }
    }
}

impl Controller {
    /// Checks the constants: positive speeds in the order cut-in < region 2 < rated ≤ reference,
    /// positive gains, power and torque, 0 ≤ slip < 100 %, pitch limits ordered.
    pub fn check(&self) -> Result<(), RotorError> {
        let bad = |m: &str| Err(RotorError::Invalid(m.to_string()));
        let all = [
            self.corner_frequency_rad_per_s,
            self.pitch_kp_s,
            self.pitch_ki,
            self.pitch_kk_rad,
            self.pitch_min_rad,
            self.pitch_max_rad,
            self.pitch_max_rate_rad_per_s,
            self.pitch_reference_speed_rad_per_s,
            self.cut_in_speed_rad_per_s,
            self.region2_start_rad_per_s,
            self.region2_gain,
            self.rated_speed_rad_per_s,
            self.rated_power_w,
            self.slip_pct,
            self.max_torque_n_m,
            self.torque_max_rate_n_m_per_s,
            self.region3_min_pitch_rad,
        ];
        if all.iter().any(|v| !v.is_finite()) {
            return bad("every controller constant must be finite");
        }
        if self.pitch_kp_s < 0.0 || self.pitch_ki < 0.0 {
            return bad("the pitch gains PC_KP and PC_KI must not be negative");
        }
        if self.pitch_kk_rad <= 0.0 || self.corner_frequency_rad_per_s <= 0.0 {
            return bad("PC_KK and CornerFreq must be positive");
        }
        if self.pitch_max_rate_rad_per_s <= 0.0 {
            return bad("PC_MaxRat must be positive");
        }
        if self.torque_max_rate_n_m_per_s <= 0.0 {
            return bad("VS_MaxRat must be positive");
        }
        if !(self.pitch_min_rad < self.pitch_max_rad && self.pitch_max_rad <= PI / 2.0 + 1e-9) {
            return bad("the pitch limits must satisfy PC_MinPit < PC_MaxPit ≤ 90°");
        }
        if !(self.cut_in_speed_rad_per_s >= 0.0
            && self.region2_start_rad_per_s > self.cut_in_speed_rad_per_s
            && self.rated_speed_rad_per_s > self.region2_start_rad_per_s
            && self.pitch_reference_speed_rad_per_s >= self.rated_speed_rad_per_s)
        {
            return bad(
                "the generator speeds must satisfy 0 ≤ VS_CtInSp < VS_Rgn2Sp < VS_RtGnSp ≤ PC_RefSpd",
            );
        }
        if self.region2_gain < 0.0 || self.rated_power_w <= 0.0 || self.max_torque_n_m <= 0.0 {
            return bad("VS_Rgn2K must not be negative, VS_RtPwr and VS_MaxTq must be positive");
        }
        if !(self.slip_pct > 0.0 && self.slip_pct < 100.0) {
            return bad("VS_SlPc must lie in (0, 100) per cent");
        }
        if self.transition_speed_rad_per_s() < self.region2_start_rad_per_s {
            return bad("the region 2½ line meets K ω² below VS_Rgn2Sp: lower VS_Rgn2K or VS_SlPc");
        }
        Ok(())
    }

    /// The synchronous speed of the region 2½ line, rad/s.
    fn synchronous_speed(&self) -> f64 {
        self.rated_speed_rad_per_s / (1.0 + 0.01 * self.slip_pct)
    }

    /// The slope of the region 2½ line, N·m/(rad/s).
    fn slope_25(&self) -> f64 {
        (self.rated_power_w / self.rated_speed_rad_per_s)
            / (self.rated_speed_rad_per_s - self.synchronous_speed())
    }

    /// Where K ω² meets the region 2½ line (DISCON's VS_TrGnSp), rad/s.
    pub fn transition_speed_rad_per_s(&self) -> f64 {
        let (k, s, sy) = (self.region2_gain, self.slope_25(), self.synchronous_speed());
        if k == 0.0 {
            sy
        } else {
            (s - (s * (s - 4.0 * k * sy)).max(0.0).sqrt()) / (2.0 * k)
        }
    }

    /// The generator torque at generator speed ω_g and pitch θ, N·m, and its region.
    pub fn generator_torque(&self, gen_speed_rad_per_s: f64, pitch_rad: f64) -> (f64, Region) {
        let w = gen_speed_rad_per_s;
        let (torque, region) =
            if w >= self.rated_speed_rad_per_s || pitch_rad >= self.region3_min_pitch_rad {
                (self.rated_power_w / w.max(1e-9), Region::Three)
            } else if w <= self.cut_in_speed_rad_per_s {
                (0.0, Region::One)
            } else if w < self.region2_start_rad_per_s {
                let slope = self.region2_gain * self.region2_start_rad_per_s.powi(2)
                    / (self.region2_start_rad_per_s - self.cut_in_speed_rad_per_s);
                (
                    slope * (w - self.cut_in_speed_rad_per_s),
                    Region::OneAndHalf,
                )
            } else if w < self.transition_speed_rad_per_s() {
                (self.region2_gain * w * w, Region::Two)
            } else {
                (
                    self.slope_25() * (w - self.synchronous_speed()),
                    Region::TwoAndHalf,
                )
            };
        (torque.min(self.max_torque_n_m), region)
    }

    /// The scheduled gain factor 1 / (1 + θ / PC_KK) of the PI pitch loop.
    pub fn gain_schedule(&self, pitch_rad: f64) -> f64 {
        1.0 / (1.0 + pitch_rad / self.pitch_kk_rad)
    }
}

/// A turbine's rotor with its drivetrain and controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Turbine {
    pub rotor: Rotor,
    pub drivetrain: Drivetrain,
    pub controller: Controller,
}

/// The controlled turbine's steady state at one wind speed.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    pub wind_m_per_s: f64,
    pub rotor_speed_rad_per_s: f64,
    pub pitch_rad: f64,
    pub region: Region,
    pub generator_speed_rad_per_s: f64,
    pub generator_torque_n_m: f64,
    /// Electrical power: generator shaft power × generator efficiency, W.
    pub generator_power_w: f64,
    /// The rotor's aerodynamic loads at this operating point.
    pub loads: RotorLoads,
    /// The partial derivatives of thrust and torque there.
    pub derivatives: Derivatives,
}

impl Turbine {
    /// Checks rotor, drivetrain and controller.
    pub fn check(&self) -> Result<(), RotorError> {
        self.rotor.check()?;
        let d = &self.drivetrain;
        if !(d.gearbox_ratio.is_finite() && d.gearbox_ratio > 0.0) {
            return Err(RotorError::Invalid(
                "the gearbox ratio must be positive".into(),
            ));
        }
        for (name, eta) in [
            ("gearbox", d.gearbox_efficiency),
            ("generator", d.generator_efficiency),
        ] {
            if !(eta > 0.0 && eta <= 1.0) {
                return Err(RotorError::Invalid(format!(
                    "the {name} efficiency must lie in (0, 100] per cent"
                )));
            }
        }
        for (name, i) in [
            ("generator", d.generator_inertia_kg_m2),
            ("hub", d.hub_inertia_kg_m2),
            ("rotor", d.rotor_inertia_kg_m2),
        ] {
            if !(i.is_finite() && i >= 0.0) {
                return Err(RotorError::Invalid(format!(
                    "the {name} inertia must not be negative"
                )));
            }
        }
        self.controller.check()
    }

    fn point(&self, wind: f64, omega: f64, pitch: f64, shear: f64) -> OperatingPoint {
        OperatingPoint {
            wind_m_per_s: wind,
            rotor_speed_rad_per_s: omega,
            pitch_rad: pitch,
            shear_exponent: shear,
        }
    }

    /// The generator's torque on the rotor shaft (through the gearbox) at rotor speed Ω, N·m.
    fn shaft_torque(&self, omega: f64, pitch: f64) -> f64 {
        let d = &self.drivetrain;
        let (tg, _) = self
            .controller
            .generator_torque(omega * d.gearbox_ratio, pitch);
        tg * d.gearbox_ratio / d.gearbox_efficiency
    }

    /// The steady state at hub-height wind `wind_m_per_s` (0 to 50 m/s) with wind shear exponent
    /// `shear`: pitch at its minimum and the speed where the aerodynamic torque equals the torque
    /// law's (regions 1 to 2½, and 3 below the reference speed), else the reference speed and the
    /// pitch (the first, from the minimum up) where the aerodynamic torque equals rated torque.
    pub fn steady_state(&self, wind_m_per_s: f64, shear: f64) -> Result<SteadyState, RotorError> {
        let v = wind_m_per_s;
        if !(0.0..=50.0).contains(&v) {
            return Err(RotorError::Invalid(format!(
                "the wind speed must lie in 0 to 50 m/s, not {v}"
            )));
        }
        let c = &self.controller;
        let g = self.drivetrain.gearbox_ratio;
        let omega_ref = c.pitch_reference_speed_rad_per_s / g;
        let theta0 = c.pitch_min_rad;
        let (mut warm_estimate, mut warm_full) = (WarmStart::default(), WarmStart::default());
        let mut aero = |omega: f64, pitch: f64, fidelity: Fidelity| -> Result<f64, RotorError> {
            let warm = match fidelity {
                Fidelity::Full | Fidelity::Table => &mut warm_full,
                Fidelity::Estimate => &mut warm_estimate,
            };
            Ok(self
                .rotor
                .loads_from(&self.point(v, omega, pitch, shear), fidelity, warm)?
                .torque_n_m)
        };
        // The full model at the reference speed started from the estimate's angles there.
        let rated_excess = if v == 0.0 {
            0.0
        } else {
            let mut seed = WarmStart::default();
            let op = self.point(v, omega_ref, theta0, shear);
            self.rotor.loads_from(&op, Fidelity::Estimate, &mut seed)?;
            let mut full = seed.spread(self.rotor.sectors(shear));
            let q = self
                .rotor
                .loads_from(&op, Fidelity::Full, &mut full)?
                .torque_n_m;
            q - self.shaft_torque(omega_ref, theta0)
        };
        let (omega, pitch) = if v == 0.0 {
            (0.0, theta0)
        } else if rated_excess > 0.0 {
            // Above rated: the speed held at the reference, the pitch found.
            let target = self.shaft_torque(omega_ref, c.region3_min_pitch_rad.max(theta0));
            let excess =
                |pitch: f64, fidelity: Fidelity| Ok(aero(omega_ref, pitch, fidelity)? - target);
            let pitch = first_root(excess, theta0, c.pitch_max_rad, 30)?.ok_or_else(|| {
                RotorError::Invalid(format!(
                    "at {v} m/s the rotor's torque exceeds rated torque at every pitch up to \
                     PC_MaxPit"
                ))
            })?;
            (omega_ref, pitch)
        } else {
            // Below rated: the balance is > 0 as Ω → 0 (the starting torque), ≤ 0 at Ω_ref.
            let balance = |omega: f64, fidelity: Fidelity| {
                Ok(aero(omega, theta0, fidelity)? - self.shaft_torque(omega, theta0))
            };
            let lo = 1e-4 * omega_ref;
            let omega = first_root(balance, lo, omega_ref, 20)?.unwrap_or(omega_ref);
            (omega, theta0)
        };
        let (loads, derivatives) = self
            .rotor
            .loads_and_derivatives_from(&self.point(v, omega, pitch, shear), &mut warm_full)?;
        let gen_speed = omega * g;
        let (gen_torque, region) = c.generator_torque(gen_speed, pitch);
        Ok(SteadyState {
            wind_m_per_s: v,
            rotor_speed_rad_per_s: omega,
            pitch_rad: pitch,
            region,
            generator_speed_rad_per_s: gen_speed,
            generator_torque_n_m: gen_torque,
            generator_power_w: gen_torque * gen_speed * self.drivetrain.generator_efficiency,
            loads,
            derivatives,
        })
    }
}

/// The first sign change of `f(·, Full)` on [lo, hi]: `f(·, Estimate)` scanned on `n` equal
/// steps to its first sign change and refined by Brent's method there, then `f(·, Full)` solved
/// from that root by the secant method, or where that fails bracketed round it (a bracket
/// growing from 0.3 % of [lo, hi]) and solved by Brent's method; where the estimate changes
/// sign nowhere, or the full function not near its root, `f(·, Full)` itself is scanned. None
/// when that keeps its sign at every step.
fn first_root(
    mut f: impl FnMut(f64, Fidelity) -> Result<f64, RotorError>,
    lo: f64,
    hi: f64,
    n: usize,
) -> Result<Option<f64>, RotorError> {
    let scan = |f: &mut dyn FnMut(f64, Fidelity) -> Result<f64, RotorError>,
                fidelity: Fidelity,
                tol: f64|
     -> Result<Option<f64>, RotorError> {
        let mut a = lo;
        let mut fa = f(a, fidelity)?;
        if fa == 0.0 {
            return Ok(Some(a));
        }
        for k in 1..=n {
            let b = lo + (hi - lo) * k as f64 / n as f64;
            let fb = f(b, fidelity)?;
            if fa * fb <= 0.0 {
                return solve_between(&mut |x| f(x, fidelity), (a, fa), (b, fb), tol).map(Some);
            }
            (a, fa) = (b, fb);
        }
        Ok(None)
    };
    let tol = 1e-12 * (hi - lo).abs().max(1.0);
    if let Some(guess) = scan(&mut f, Fidelity::Estimate, 1e-9 * (hi - lo))? {
        // The full model's root next to the estimate's: the secant method from it (a smooth
        // function there, a few solves), accepted where the last step is under the tolerance;
        // else a bracket round the estimate's root and Brent's method.
        let h = 1e-4 * (hi - lo);
        let (mut x0, mut x1) = (guess, (guess + h).min(hi));
        if x1 == x0 {
            x1 = x0 - h;
        }
        let (mut y0, mut y1) = (f(x0, Fidelity::Full)?, f(x1, Fidelity::Full)?);
        for _ in 0..10 {
            if y1 == 0.0 {
                return Ok(Some(x1));
            }
            let slope = (y1 - y0) / (x1 - x0);
            if !(slope.is_finite() && slope != 0.0) {
                break;
            }
            let x2 = x1 - y1 / slope;
            if !(x2 >= lo && x2 <= hi) {
                break;
            }
            if (x2 - x1).abs() <= tol.max(1e-10 * x2.abs()) {
                return Ok(Some(x2));
            }
            (x0, y0) = (x1, y1);
            x1 = x2;
            y1 = f(x1, Fidelity::Full)?;
        }
        let mut d = 3e-3 * (hi - lo);
        while d < 0.2 * (hi - lo) {
            let (a, b) = ((guess - d).max(lo), (guess + d).min(hi));
            let (fa, fb) = (f(a, Fidelity::Full)?, f(b, Fidelity::Full)?);
            if fa * fb <= 0.0 {
                let mut full = |x| f(x, Fidelity::Full);
                return solve_between(&mut full, (a, fa), (b, fb), tol).map(Some);
            }
            d *= 4.0;
        }
    }
    scan(&mut f, Fidelity::Full, tol)
}

/// Brent's method on a bracket whose ends are known, an error inside carried out.
fn solve_between(
    f: &mut dyn FnMut(f64) -> Result<f64, RotorError>,
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    tol: f64,
) -> Result<f64, RotorError> {
    let mut err = None;
    let g = |x: f64| match f(x) {
        Ok(y) => y,
        Err(e) => {
            err.get_or_insert(e);
            0.0
        }
    };
    let root = brent_between(g, (a, fa), (b, fb), tol);
    match err {
        Some(e) => Err(e),
        None => Ok(root.unwrap_or(0.5 * (a + b))),
    }
}
