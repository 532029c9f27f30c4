//! The controlled turbine linearised about a steady state, in the frequency domain: the rotor's
//! speed (one inertia, rotor and generator through the gearbox), the torque law and the
//! gain-scheduled PI pitch loop on the low-pass filtered generator speed, and the rotor's six
//! partial derivatives. What comes out is the thrust's transfer from the wind the rotor sees
//! relative to it, u = v_eff − ẋ_hub: T_u(iω) = δT/δu. The tower's motion enters through the
//! same u, so the thrust on a tower moving at velocity ẋ is −T_u(iω)·ẋ: its real part is the
//! aerodynamic damping (N·s/m), its imaginary part an added stiffness or mass.
//!
//! With s = iω, filter H_f(s) = ω_c/(s + ω_c), gearbox ratio N, the torque law's slope K_q (the
//! generator's torque on the rotor shaft against rotor speed, from the filtered speed as DISCON
//! reads it) and the pitch loop's G(s) = g (K_p + K_i/s) on the generator-speed error:
//!
//! J s δΩ = Q_V u + Q_Ω δΩ + Q_θ δθ − K_q H_f δΩ,   δθ = N G H_f δΩ,
//! T_u(s) = T_V + (T_Ω + T_θ N G H_f) Q_V / (J s − Q_Ω + H_f (K_q − Q_θ N G)).
//!
//! At ω → 0 the integral action holds the speed: T_u(0) = T_V − T_θ Q_V/Q_θ, the steady slope of
//! thrust against wind with the speed held and the pitch moving (negative above rated); without
//! the pitch loop (below rated) T_u(0) = T_V + T_Ω Q_V/(K_q − Q_Ω), the slope along the torque
//! law. Far above the loops' bandwidth T_u → T_V, the partial at fixed Ω and θ.
//!
//! The gain schedule: DISCON evaluates g = 1/(1 + θ/PC_KK) at the pitch it last commanded, so
//! θ = g(θ)·(K_p e + K_i ∫e) and, linearised at θ₀ = g(θ₀) K_i I₀, the loop's gain is
//! g(θ₀)/(1 + θ₀/(PC_KK + θ₀)), not g(θ₀) alone. The pitch loop is active where the steady
//! pitch is above its minimum (else its integrator rests on the anti-windup limit); the pitch
//! actuator is taken as ideal (its rate limit is a large-signal effect).

use realfft::num_complex::Complex64;

use super::bem::FrozenWake;
use super::controller::{Region, SteadyState, Turbine};
use super::error::RotorError;

/// Øye's filter constant k (OpenFAST's DBEMT, Snel and Schepers 1995).
pub const OYE_K: f64 = 0.6;

/// Dynamic inflow by Øye's model, linearised (OpenFAST's DBEMT_Mod 2): each station's induced
/// velocity W follows its quasi-steady value W_qs through
///
///   W_int + τ₁ dW_int/dt = W_qs + k τ₁ dW_qs/dt,   W + τ₂ dW/dt = W_int,
///
/// so W/W_qs = D(s) = (1 + k s τ₁) / ((1 + s τ₁)(1 + s τ₂)), with τ₁ = 1.1 / (1 − 1.3 ā) · R/V
/// (ā the disk's axial induction, at most 0.5), τ₂ = (0.39 − 0.26 (r/R)²) τ₁, k = 0.6. A partial
/// derivative P of thrust or torque is then P_eq + Σ_j (1 − D_j(iω)) (P_frozen − P_eq)_j: the
/// equilibrium's at ω → 0, the frozen wake's far above 1/τ₂.
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicInflow {
    pub tau1_s: f64,
    pub disk_axial_induction: f64,
    /// Each solved station's τ₂ and its frozen-minus-equilibrium partials.
    pub stations: Vec<(f64, [f64; 6])>,
    /// The partials with the wake frozen (the limit ω → ∞).
    pub frozen: super::bem::Derivatives,
}

impl DynamicInflow {
    /// Øye's model on `wake` at hub-height wind `wind_m_per_s` (> 0) on a rotor of tip radius
    /// `radius_m`.
    pub fn oye(wake: &FrozenWake, radius_m: f64, wind_m_per_s: f64) -> Self {
        let a = wake.disk_axial_induction.clamp(0.0, 0.5);
        let tau1 = 1.1 / (1.0 - 1.3 * a) * radius_m / wind_m_per_s;
        DynamicInflow {
            tau1_s: tau1,
            disk_axial_induction: wake.disk_axial_induction,
            stations: wake
                .stations
                .iter()
                .map(|w| {
                    let x = w.r_m / radius_m;
                    ((0.39 - 0.26 * x * x) * tau1, w.frozen_minus_equilibrium)
                })
                .collect(),
            frozen: wake.frozen,
        }
    }

    /// 1 − D(iω) for a station of time constant τ₂: s ((1 − k)τ₁ + τ₂ + s τ₁τ₂) / ((1 + sτ₁)(1 + sτ₂)),
    /// 0 at ω = 0 exactly.
    pub fn lag(&self, tau2_s: f64, omega_rad_per_s: f64) -> Complex64 {
        let s = Complex64::new(0.0, omega_rad_per_s.abs());
        let t1 = self.tau1_s;
        s * ((1.0 - OYE_K) * t1 + tau2_s + s * t1 * tau2_s) / ((s * t1 + 1.0) * (s * tau2_s + 1.0))
    }

    /// What the wake's lag adds to the six partials at ω (in `Derivatives::to_array`'s order).
    pub fn added(&self, omega_rad_per_s: f64) -> [Complex64; 6] {
        let mut out = [Complex64::new(0.0, 0.0); 6];
        if omega_rad_per_s == 0.0 {
            return out;
        }
        for (tau2, d) in &self.stations {
            let lag = self.lag(*tau2, omega_rad_per_s);
            for (o, x) in out.iter_mut().zip(d) {
                *o += lag * *x;
            }
        }
        out
    }
}

/// The linearised turbine at one steady state.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearTurbine {
    pub steady: SteadyState,
    /// Rotor, hub and generator (through the gearbox ratio squared) about the shaft, kg·m².
    pub inertia_kg_m2: f64,
    /// d(generator torque on the rotor shaft)/dΩ along the torque law, N·m·s/rad.
    pub torque_law_slope_n_m_s_per_rad: f64,
    /// The pitch loop's gain on the generator-speed error, the schedule's linearisation in it:
    /// (K_p in s, K_i), rad per rad/s; none where the loop rests on its pitch limit.
    pub pitch_gains: Option<(f64, f64)>,
    pub gearbox_ratio: f64,
    /// The speed filter's corner, rad/s.
    pub corner_frequency_rad_per_s: f64,
    /// The loops' part of T_u scaled (1: the linearisation; [`super::equivalent`] sets it so
    /// that T_u(0) is the steady curve's slope averaged over the slow wind).
    pub loops_scale: f64,
    /// ρ: the slow thrust the equivalent line leaves per unit slow-wind variance, its spectrum
    /// the slow wind's, N²/(m/s)² (0: none).
    pub residual_per_slow_variance: f64,
    /// The mean thrust: the steady state's, or the steady curve's mean over the slow wind
    /// ([`super::equivalent`]: lower than the peak's near rated, higher on a convex stretch), N.
    pub mean_thrust_n: f64,
    /// The induction's lag behind the flow (none: quasi-steady inflow, OpenFAST's default).
    pub dynamic_inflow: Option<DynamicInflow>,
}

impl LinearTurbine {
    /// The turbine linearised at its steady state at `wind_m_per_s` (shear exponent `shear`).
    pub fn at(turbine: &Turbine, wind_m_per_s: f64, shear: f64) -> Result<Self, RotorError> {
        let steady = turbine.steady_state(wind_m_per_s, shear)?;
        Ok(Self::from_steady(turbine, steady))
    }

    /// The turbine linearised at a steady state already solved.
    pub fn from_steady(turbine: &Turbine, steady: SteadyState) -> Self {
        let d = &turbine.drivetrain;
        let c = &turbine.controller;
        let n = d.gearbox_ratio;
        let inertia = d.rotor_inertia_kg_m2 + n * n * d.generator_inertia_kg_m2;
        // The torque law's slope by central differences on the generator speed, within the
        // steady state's region (a one-sided difference where a region edge is near).
        let (w, th) = (steady.generator_speed_rad_per_s, steady.pitch_rad);
        let law = |x: f64| c.generator_torque(x, th);
        let h = 1e-6 * w.max(1.0);
        let (lo, hi) = (law(w - h), law(w + h));
        let slope_gen = match (lo.1 == steady.region, hi.1 == steady.region) {
            (true, true) => (hi.0 - lo.0) / (2.0 * h),
            (false, true) => (hi.0 - law(w).0) / h,
            (true, false) => (law(w).0 - lo.0) / h,
            (false, false) => 0.0,
        };
        let slope = slope_gen * n * n / d.gearbox_efficiency;
        let active = steady.region == Region::Three && th > c.pitch_min_rad + 1e-9;
        let pitch_gains = active.then(|| {
            let g = c.gain_schedule(th) / (1.0 + th / (c.pitch_kk_rad + th));
            (g * c.pitch_kp_s, g * c.pitch_ki)
        });
        let mean_thrust_n = steady.loads.thrust_n;
        Self {
            steady,
            inertia_kg_m2: inertia,
            torque_law_slope_n_m_s_per_rad: slope,
            pitch_gains,
            gearbox_ratio: n,
            corner_frequency_rad_per_s: c.corner_frequency_rad_per_s,
            loops_scale: 1.0,
            residual_per_slow_variance: 0.0,
            mean_thrust_n,
            dynamic_inflow: None,
        }
    }

    /// δT/δu at angular frequency ω ≥ 0, N/(m/s): u the rotor-effective wind relative to the
    /// hub (wind minus the hub's fore-aft velocity): ∂T/∂V and the loops' part, scaled by
    /// [`Self::loops_scale`].
    pub fn thrust_per_wind(&self, omega_rad_per_s: f64) -> Complex64 {
        let p = self.partials(omega_rad_per_s);
        self.loops_with(omega_rad_per_s, &p) * self.loops_scale + p[0]
    }

    /// The six partial derivatives at ω (`Derivatives::to_array`'s order): the steady state's,
    /// with the wake's lag where dynamic inflow is on.
    pub fn partials(&self, omega_rad_per_s: f64) -> [Complex64; 6] {
        let mut p = self
            .steady
            .derivatives
            .to_array()
            .map(|x| Complex64::new(x, 0.0));
        if let Some(di) = &self.dynamic_inflow {
            for (p, a) in p.iter_mut().zip(di.added(omega_rad_per_s)) {
                *p += a;
            }
        }
        p
    }

    /// The thrust's PSD per unit PSD of the effective wind at ω: |T_u|² and the equivalent
    /// line's residual ρ|L|², L the loops' part normalised at ω = 0, N²/(m/s)².
    pub fn thrust_psd_factor(&self, omega_rad_per_s: f64) -> f64 {
        let t = self.thrust_per_wind(omega_rad_per_s).norm_sqr();
        if self.residual_per_slow_variance == 0.0 {
            return t;
        }
        let l0 = self.loops(0.0);
        t + self.residual_per_slow_variance * (self.loops(omega_rad_per_s) / l0).norm_sqr()
    }

    /// T_u − ∂T/∂V unscaled: what the rotor speed and the pitch add through the loops, N·s/m
    /// (0 for a singular loop, an idling rotor with no speed sensitivity).
    pub fn loops(&self, omega_rad_per_s: f64) -> Complex64 {
        self.loops_with(omega_rad_per_s, &self.partials(omega_rad_per_s))
    }

    /// [`Self::loops`] on the partials at ω already evaluated.
    fn loops_with(&self, omega_rad_per_s: f64, partials: &[Complex64; 6]) -> Complex64 {
        let [_, t_w, t_th, q_v, q_w, q_th] = *partials;
        let s = Complex64::new(0.0, omega_rad_per_s.abs());
        let wc = self.corner_frequency_rad_per_s;
        let filter = Complex64::new(wc, 0.0) / (s + wc);
        let n = self.gearbox_ratio;
        let k_q = self.torque_law_slope_n_m_s_per_rad;
        let j = self.inertia_kg_m2;
        let transfer = match self.pitch_gains {
            // Numerator and denominator multiplied by s: finite at ω = 0.
            Some((kp, ki)) => {
                let gs = (s * kp + ki) * n * filter;
                let den = s * (s * j - q_w + filter * k_q) - gs * q_th;
                let num = (s * t_w + gs * t_th) * q_v;
                num / den
            }
            None => {
                let den = s * j - q_w + filter * k_q;
                t_w * q_v / den
            }
        };
        if transfer.re.is_finite() && transfer.im.is_finite() {
            transfer
        } else {
            Complex64::new(0.0, 0.0)
        }
    }

    /// The aerodynamic damping at ω, N·s/m: the real part of δT/δu, the thrust a unit hub
    /// velocity takes off.
    pub fn aerodynamic_damping_n_s_per_m(&self, omega_rad_per_s: f64) -> f64 {
        self.thrust_per_wind(omega_rad_per_s).re
    }

    /// The aerodynamic damping of the frozen rotor (speed and pitch held): ∂T/∂V, N·s/m.
    pub fn frozen_damping_n_s_per_m(&self) -> f64 {
        self.steady.derivatives.thrust_per_wind_n_s_per_m
    }
}
