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
use super::polar::Polar;
use super::table::PerformanceTable;

/// Air density of AeroDyn's NREL 5-MW model (AirDens), kg/m³.
pub const AIR_DENSITY_KG_PER_M3: f64 = 1.225;

/// Azimuths averaged when the shaft is tilted or the wind sheared (CCBlade's default
/// `nSector`; the loads are smooth and periodic in azimuth, so the trapezoid rule on 4 is exact
/// to their 3rd harmonic: at 20 m/s, 8 sectors move the NREL 5-MW's loads by about 1e-4).
pub const SECTORS: usize = 4;

/// How finely a rotor is solved.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fidelity {
    /// Every azimuth sector, each inflow angle to 1e-12 rad: the answer.
    Full,
    /// Every azimuth sector, each inflow angle to 1e-9 rad: a table's point (its coefficients
    /// within about 1e-8 of the answer's, one residual evaluation a station fewer).
    Table,
    /// One sector at the rotor's mean inflow, the angles to 1e-8 rad: a cheap estimate to
    /// bracket roots with (the steady state's scans), never an answer.
    Estimate,
}

/// The inflow angles of a previous solve (per sector and station) and the residual's slopes
/// there, to start the next one from: close operating points then take a few residual
/// evaluations instead of a bracket search.
#[derive(Debug, Clone, Default)]
pub struct WarmStart {
    phi: Vec<f64>,
    slope: Vec<f64>,
    /// On a line of equally spaced points (a surface's row): the solve before the last, whose
    /// angles with the last extrapolate to the next.
    line: Option<Vec<f64>>,
    /// On a line: the solve before that.
    line2: Vec<f64>,
    /// On a line: the slopes of the solve before the last.
    line_slope: Vec<f64>,
    /// Each cell's polar interval found last.
    segment: Vec<usize>,
}

impl WarmStart {
    /// A start for solves at equally spaced points along a line, each from the linear
    /// extrapolation of the two before it.
    pub fn along_a_line() -> WarmStart {
        WarmStart {
            line: Some(Vec::new()),
            ..WarmStart::default()
        }
    }

    /// A start along a line from this one's angles, the line's history dropped: a grid's row
    /// begun from the solve of its first point in a column.
    pub fn restart_line(&self) -> WarmStart {
        let n = self.phi.len();
        WarmStart {
            phi: self.phi.clone(),
            slope: self.slope.clone(),
            line: Some(vec![f64::NAN; n]),
            line2: vec![f64::NAN; n],
            line_slope: vec![f64::NAN; n],
            segment: self.segment.clone(),
        }
    }

    /// The starts of a grid's rows, `firsts` each row's first point: the first points solved
    /// in turn, each from the one before (a column's points are close), so no row begins with
    /// a bracket search. A point that does not solve leaves the start as it was.
    pub fn rows_from(
        rotor: &Rotor,
        firsts: impl IntoIterator<Item = OperatingPoint>,
        fidelity: Fidelity,
    ) -> Vec<WarmStart> {
        let mut column = WarmStart::along_a_line();
        firsts
            .into_iter()
            .map(|op| {
                let _ = rotor.loads_from(&op, fidelity, &mut column);
                column.restart_line()
            })
            .collect()
    }

    /// A start for `sectors` sectors from a one-sector solve's angles (an estimate's): each
    /// sector starts from the azimuth mean.
    pub fn spread(&self, sectors: usize) -> WarmStart {
        let repeat_usize = |v: &[usize], n: usize| (0..n).flat_map(|_| v.iter().copied()).collect();
        let repeat = |v: &[f64]| (0..sectors).flat_map(|_| v.iter().copied()).collect();
        WarmStart {
            phi: repeat(&self.phi),
            slope: repeat(&self.slope),
            line: None,
            line2: Vec::new(),
            line_slope: Vec::new(),
            segment: repeat_usize(&self.segment, sectors),
        }
    }

    /// Sized for `cells` angles, emptied where it was not.
    fn fit(&mut self, cells: usize) {
        if self.segment.len() != cells {
            self.segment = vec![0; cells];
        }
        if self.phi.len() != cells {
            self.phi = vec![f64::NAN; cells];
            self.slope = vec![f64::NAN; cells];
            if let Some(before) = &mut self.line {
                *before = vec![f64::NAN; cells];
                self.line2 = vec![f64::NAN; cells];
                self.line_slope = vec![f64::NAN; cells];
            }
        }
    }

    /// A cell's new angle and slope; on a line, its last angle becomes the one before.
    fn record(&mut self, cell: usize, (phi, slope): (f64, f64)) {
        if let Some(before) = &mut self.line {
            self.line2[cell] = before[cell];
            before[cell] = self.phi[cell];
            self.line_slope[cell] = self.slope[cell];
        }
        (self.phi[cell], self.slope[cell]) = (phi, slope);
    }

    /// Where cell's solve starts: the last angle there, carried on along the line where the
    /// two before it are known and close.
    fn guess(&self, cell: usize) -> (f64, f64) {
        let (last, slope) = (self.phi[cell], self.slope[cell]);
        match self.line.as_ref().and_then(|b| b.get(cell)) {
            Some(&before) if (last - before).abs() < 0.05 => {
                let b2 = self.line2[cell];
                let phi = if (before - b2).abs() < 0.05 {
                    3.0 * last - 3.0 * before + b2
                } else {
                    2.0 * last - before
                };
                // The slope carried on too where it changed little.
                let s0 = self.line_slope[cell];
                let slope = if (slope - s0).abs() < 0.2 * slope.abs() {
                    2.0 * slope - s0
                } else {
                    slope
                };
                (phi, slope)
            }
            _ => (last, slope),
        }
    }
}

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

/// The partial derivatives of thrust and torque at one operating point, each with the other two
/// of (V, Ω, θ) held: by the implicit function theorem on each station's residual,
/// dφ/dx = −(∂R/∂x)/(∂R/∂φ), and dL/dx = ∂L/∂x + ∂L/∂φ · dφ/dx for its forces L, the partials
/// at fixed φ by central differences (no re-solve, so no solver tolerance in them).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Derivatives {
    /// ∂T/∂V, N/(m/s).
    pub thrust_per_wind_n_s_per_m: f64,
    /// ∂T/∂Ω, N/(rad/s).
    pub thrust_per_rotor_speed_n_s_per_rad: f64,
    /// ∂T/∂θ, N/rad.
    pub thrust_per_pitch_n_per_rad: f64,
    /// ∂Q/∂V, N·m/(m/s).
    pub torque_per_wind_n_s: f64,
    /// ∂Q/∂Ω, N·m/(rad/s).
    pub torque_per_rotor_speed_n_m_s_per_rad: f64,
    /// ∂Q/∂θ, N·m/rad.
    pub torque_per_pitch_n_m_per_rad: f64,
}

/// (sin ψ, cos ψ) of sector k of `sectors` at ψ = 2πk/sectors. One sector stands for the
/// mean over the azimuth: cos ψ and sin ψ average to 0 (exact without tilt and shear; with
/// them, the estimate).
fn sector_azimuth(k: usize, sectors: usize) -> (f64, f64) {
    if sectors == 1 {
        (0.0, 0.0)
    } else {
        (2.0 * PI * k as f64 / sectors as f64).sin_cos()
    }
}

/// A solve's cell of sector k and station j of n: where its angle is kept in a [`WarmStart`].
fn cell(k: usize, j: usize, n: usize) -> usize {
    k * n + j
}

/// sin and cos of −precone, sin of −tilt, cos of tilt.
#[derive(Debug, Clone, Copy)]
struct Axes {
    sc: f64,
    cc: f64,
    st: f64,
    ct: f64,
}

/// The flow at a station: axial (normal to the rotor plane) and tangential speeds.
#[derive(Debug, Clone, Copy)]
struct Inflow {
    vx: f64,
    vy: f64,
}

/// 2/π acos(e^(−x)): Prandtl's loss factor for x = B (R − r) / (2 r sin φ); 1 to within 1e-16
/// once x > 38 (2/π acos(e^(−x)) = 1 − 2/π e^(−x) + …).
fn prandtl(x: f64) -> f64 {
    if x > 38.0 {
        1.0
    } else {
        2.0 / PI * (-x).exp().min(1.0).acos()
    }
}

/// A station's constants in one solve: what every residual evaluation there shares.
#[derive(Debug, Clone, Copy)]
struct StationSolve<'a> {
    polar: &'a Polar,
    /// The polar's range, rad.
    lo: f64,
    hi: f64,
    /// Twist plus pitch: α = φ − offset.
    offset: f64,
    /// σ′ / 4, σ′ = B c / (2π r) the local solidity.
    solidity_4: f64,
    /// Prandtl's exponents times sin φ: B (R_tip − r) / 2r, B (r − R_hub) / 2R_hub (∞ without
    /// a hub). AeroDyn's tip is the blade's last station (its zTip), not the tip radius.
    tip: f64,
    hub: f64,
    /// V_x / V_y, the inverse of the local speed ratio.
    inv_lambda: f64,
    drag_in_induction: bool,
}

impl<'a> StationSolve<'a> {
    fn new(rotor: &'a Rotor, st: &Station, pitch: f64, flow: Inflow) -> Self {
        let polar = &rotor.polars[st.airfoil];
        let (lo, hi) = polar.range_rad();
        let half_b = rotor.blades as f64 / 2.0;
        let r = st.r_m;
        StationSolve {
            polar,
            lo,
            hi,
            offset: st.twist_rad + pitch,
            solidity_4: rotor.blades as f64 * st.chord_m / (2.0 * PI * r) / 4.0,
            tip: half_b * (rotor.loss_tip_m() - r) / r,
            hub: if rotor.hub_radius_m > 0.0 {
                half_b * (r - rotor.hub_radius_m) / rotor.hub_radius_m
            } else {
                f64::INFINITY
            },
            inv_lambda: flow.vx / flow.vy,
            drag_in_induction: rotor.drag_in_induction,
        }
    }

    /// Prandtl's tip × hub loss for an inflow angle of sine `sin_phi`.
    fn loss(&self, sin_phi: f64) -> f64 {
        let s = sin_phi.abs().max(1e-12);
        // x > 38 (a factor of 1) known without the division.
        let factor = |e: f64| if e > 38.0 * s { 1.0 } else { prandtl(e / s) };
        factor(self.tip) * factor(self.hub)
    }
}

/// sin and cos of `phi`, from those of a point `near` it by the angle-sum formulas where the
/// step is under 2 mrad (the series of the step's sine and cosine then exact to 1e-22): the
/// root finder's later steps cost no trigonometry.
fn sin_cos_near(phi: f64, near: Option<(f64, f64, f64)>) -> (f64, f64) {
    match near {
        Some((p, s, c)) if (phi - p).abs() < 2e-3 => {
            let d = phi - p;
            let d2 = d * d;
            let sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0));
            let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
            (s * cd + c * sd, c * cd - s * sd)
        }
        _ => phi.sin_cos(),
    }
}

/// Everything at inflow angle φ: the residual and the state it implies.
#[derive(Debug, Clone, Copy)]
struct AtPhi {
    residual: f64,
    a: f64,
    ap: f64,
    alpha: f64,
    cl: f64,
    cd: f64,
    f: f64,
    inside_polar: bool,
    /// sin φ, cos φ.
    sin_cos: (f64, f64),
}

/// The state at φ whose sine and cosine are `(s, c)`; `segment` the polar's interval found
/// last (a hint, updated).
fn at_phi(k: &StationSolve, phi: f64, (s, c): (f64, f64), segment: &mut usize) -> AtPhi {
    let alpha = phi - k.offset;
    let inside_polar = alpha >= k.lo - 1e-12 && alpha <= k.hi + 1e-12;
    let (cl, cd) = k.polar.at_from(alpha.clamp(k.lo, k.hi), segment);
    let cn = cl * c + cd * s;
    let ct = cl * s - cd * c;
    let f = k.loss(s);
    // The induction's force coefficients: with or without the drag (AIDrag, TIDrag).
    let (cn_i, ct_i) = if k.drag_in_induction {
        (cn, ct)
    } else {
        (cl * c, cl * s)
    };
    let q = k.solidity_4 / (f * s);
    let kappa = q * cn_i / s;
    let kp = q * ct_i / c;
    let (a, residual) = if phi > 0.0 {
        if kappa <= 2.0 / 3.0 {
            // 1 / (1 − a) = 1 + κ.
            let residual = s * (1.0 + kappa) - c * k.inv_lambda * (1.0 - kp);
            (kappa / (1.0 + kappa), residual)
        } else {
            // Buhl (2005): the empirical thrust coefficient with the loss factor.
            let g1 = 2.0 * f * kappa - (10.0 / 9.0 - f);
            let g2 = (2.0 * f * kappa - f * (4.0 / 3.0 - f)).max(0.0);
            let g3 = 2.0 * f * kappa - (25.0 / 9.0 - 2.0 * f);
            let a = if g3.abs() < 1e-6 {
                1.0 - 1.0 / (2.0 * g2.sqrt())
            } else {
                (g1 - g2.sqrt()) / g3
            };
            (a, s / (1.0 - a) - c * k.inv_lambda * (1.0 - kp))
        }
    } else {
        let a = if kappa > 1.0 {
            kappa / (kappa - 1.0)
        } else {
            0.0
        };
        (a, s * (1.0 - kappa) - c * k.inv_lambda * (1.0 - kp))
    };
    AtPhi {
        residual,
        a,
        ap: kp / (1.0 - kp),
        alpha,
        cl,
        cd,
        f,
        inside_polar,
        sin_cos: (s, c),
    }
}

/// A station's loads from its inductions: the relative speed W, the load coefficients at α
/// (the table's, or its airfoil model's from them), and the forces per unit length normal to
/// and in the rotor plane, (c_l, c_d, N, T); (s, c) the sine and cosine of φ.
fn loads_at(
    rotor: &Rotor,
    st: &Station,
    flow: Inflow,
    (alpha, (s, c)): (f64, (f64, f64)),
    (a, ap): (f64, f64),
    static_cl_cd: (f64, f64),
) -> (f64, f64, f64, f64) {
    let w2 = (flow.vx * (1.0 - a)).powi(2) + (flow.vy * (1.0 + ap)).powi(2);
    let (cl, cd) = rotor.polars[st.airfoil].load_coefficients(
        alpha,
        static_cl_cd,
        w2.sqrt(),
        rotor.airfoil_aerodynamics,
    );
    let q = 0.5 * AIR_DENSITY_KG_PER_M3 * w2 * st.chord_m;
    (cl, cd, q * (cl * c + cd * s), q * (cl * s - cd * c))
}

/// A station whose induction AeroDyn fixes (its `FixedInductions`: where the tip- or hub-loss
/// constant is zero, the blade's last station and a first one at the hub radius): a = 1,
/// a′ = 0, so φ is the in-plane wind's direction and W its speed; (φ, α, c_l, c_d, N, T).
fn fixed_station(
    rotor: &Rotor,
    st: &Station,
    pitch: f64,
    flow: Inflow,
) -> (f64, f64, f64, f64, f64, f64) {
    let phi = 0.0f64.atan2(flow.vy);
    let alpha = phi - (st.twist_rad + pitch);
    let polar = &rotor.polars[st.airfoil];
    let (lo, hi) = polar.range_rad();
    let table = polar.at(alpha.clamp(lo, hi)).unwrap_or((0.0, 0.0));
    let (cl, cd, n, t) = loads_at(rotor, st, flow, (alpha, phi.sin_cos()), (1.0, 0.0), table);
    (phi, alpha, cl, cd, n, t)
}

/// The residual and the forces per unit length (normal, tangential) at inflow angle φ.
fn forces(rotor: &Rotor, st: &Station, pitch: f64, flow: Inflow, phi: f64) -> [f64; 3] {
    let k = StationSolve::new(rotor, st, pitch, flow);
    let s = at_phi(&k, phi, phi.sin_cos(), &mut 0);
    let (_, _, n, t) = loads_at(
        rotor,
        st,
        flow,
        (s.alpha, s.sin_cos),
        (s.a, s.ap),
        (s.cl, s.cd),
    );
    [s.residual, n, t]
}

/// The total derivatives of a station's forces with respect to (V, Ω, θ): [dN/dV, dN/dΩ,
/// dN/dθ, dT/dV, dT/dΩ, dT/dθ], `flow_at(V, Ω)` giving its inflow.
fn station_derivatives(
    rotor: &Rotor,
    st: &Station,
    op: &OperatingPoint,
    phi: f64,
    flow_at: &dyn Fn(f64, f64) -> Inflow,
) -> [f64; 6] {
    let (v, w, th) = (op.wind_m_per_s, op.rotor_speed_rad_per_s, op.pitch_rad);
    let at = |v: f64, w: f64, th: f64, phi: f64| forces(rotor, st, th, flow_at(v, w), phi);
    let central = |plus: [f64; 3], minus: [f64; 3], h: f64| {
        [
            (plus[0] - minus[0]) / (2.0 * h),
            (plus[1] - minus[1]) / (2.0 * h),
            (plus[2] - minus[2]) / (2.0 * h),
        ]
    };
    let hp = 1e-6;
    let d_phi = central(at(v, w, th, phi + hp), at(v, w, th, phi - hp), hp);
    let hv = 1e-6 * v.abs().max(1.0);
    let hw = 1e-6 * w.abs().max(0.1);
    let ht = 1e-6;
    let d_x = [
        central(at(v + hv, w, th, phi), at(v - hv, w, th, phi), hv),
        central(at(v, w + hw, th, phi), at(v, w - hw, th, phi), hw),
        central(at(v, w, th + ht, phi), at(v, w, th - ht, phi), ht),
    ];
    let mut out = [0.0; 6];
    if !(d_phi[0] != 0.0 && d_phi[0].is_finite()) {
        return out;
    }
    for (k, dx) in d_x.iter().enumerate() {
        let dphi_dx = -dx[0] / d_phi[0];
        out[k] = dx[1] + d_phi[1] * dphi_dx;
        out[3 + k] = dx[2] + d_phi[2] * dphi_dx;
    }
    out
}

/// Brent's method on [a, b] where f(a) = fa and f(b) = fb change sign (the ends not evaluated
/// again), to `tol`.
pub(crate) fn brent_between(
    mut f: impl FnMut(f64) -> f64,
    (a, fa): (f64, f64),
    (b, fb): (f64, f64),
    tol: f64,
) -> Option<f64> {
    let mut convergency = roots::SimpleConvergency {
        eps: tol,
        max_iter: 200,
    };
    let mut g = |x: f64| {
        if x == a {
            fa
        } else if x == b {
            fb
        } else {
            f(x)
        }
    };
    roots::find_root_brent(a.min(b), a.max(b), &mut g, &mut convergency).ok()
}

/// Ning's brackets of the inflow angle, in his order: the windmill and turbulent states
/// (0, π/2], the propeller brake (−π/4, 0), then (π/2, π).
const BRACKETS: [(f64, f64); 3] = [
    (INFLOW_EPS, PI / 2.0),
    (-PI / 4.0, -INFLOW_EPS),
    (PI / 2.0, PI - INFLOW_EPS),
];

/// How far a bracket's ends stay from 0 and π, rad.
const INFLOW_EPS: f64 = 1e-6;

/// The root of a station's residual g and the residual's slope there (NaN where unknown), the
/// root Ning's bracket search finds: in the first of [`BRACKETS`] whose ends change sign. From
/// `guess` (a nearby solution and the slope there, NaN where unknown) in its bracket, where the
/// brackets before it have no sign change, by the secant method while it stays inside and
/// converges within 8 steps, else (in the first bracket) stepping out from the guess to a sign
/// change (steps growing from 2 mrad) and Brent's method there; without a guess, or when neither
/// finds one, the brackets in turn by Brent's method.
fn inflow_angle(g: impl Fn(f64) -> f64, guess: Option<(f64, f64)>, tol: f64) -> Option<(f64, f64)> {
    // Each bracket's end values, evaluated once (π/2 ends two).
    let ends = std::cell::RefCell::new(std::collections::HashMap::<u64, f64>::new());
    let at_end = |x: f64| *ends.borrow_mut().entry(x.to_bits()).or_insert_with(|| g(x));
    let changes_sign = |(a, b): (f64, f64)| {
        let (fa, fb) = (at_end(a), at_end(b));
        (fa.is_finite() && fb.is_finite() && fa * fb <= 0.0).then_some((fa, fb))
    };
    if let Some((p0, m)) = guess {
        let inside = BRACKETS.iter().position(|&(lo, hi)| p0 > lo && p0 < hi);
        if let Some(k) =
            inside.filter(|&k| BRACKETS[..k].iter().all(|&b| changes_sign(b).is_none()))
        {
            if let Some(root) = from_guess(&g, (p0, m), BRACKETS[k], k == 0, tol) {
                return Some(root);
            }
        }
    }
    BRACKETS.iter().find_map(|&(a, b)| {
        let (fa, fb) = changes_sign((a, b))?;
        brent_between(&g, (a, fa), (b, fb), tol).map(|x| (x, f64::NAN))
    })
}

/// The secant method from `(p0, m)` inside the bracket (lo, hi) (see [`inflow_angle`]);
/// `rising`: the residual rises through its root there, so a failed secant steps out from the
/// guess towards it.
fn from_guess(
    g: &impl Fn(f64) -> f64,
    (p0, m): (f64, f64),
    (lo, hi): (f64, f64),
    rising: bool,
    tol: f64,
) -> Option<(f64, f64)> {
    let f0 = g(p0);
    if f0 == 0.0 {
        return Some((p0, m));
    }
    let within = |x: f64| x > lo && x < hi;
    // The secant method from the guess and a Newton step on the slope known there (a step of
    // at most 0.05 rad inside the interval), else a point 10 µrad beside it.
    let (mut x0, mut y0) = (p0, f0);
    let newton = p0 - f0 / m;
    let mut x1 = if m.is_finite() && m != 0.0 && (newton - p0).abs() < 0.05 && within(newton) {
        newton
    } else if within(p0 + 1e-5) {
        p0 + 1e-5
    } else {
        p0 - 1e-5
    };
    let mut y1 = g(x1);
    for _ in 0..8 {
        if y1 == 0.0 {
            return Some((x1, (y1 - y0) / (x1 - x0)));
        }
        let slope = (y1 - y0) / (x1 - x0);
        if !(slope.is_finite() && slope != 0.0) {
            break;
        }
        let x2 = x1 - y1 / slope;
        if !within(x2) {
            break;
        }
        // Converged: the step from x1 under the tolerance, from a residual that fell (the
        // residual is continuous in φ, so no jump can pass for a root): x1 is within the
        // tolerance of the root, and its state is the last evaluated.
        if (x2 - x1).abs() < tol && y1.abs() <= y0.abs() {
            return Some((x1, slope));
        }
        let y2 = g(x2);
        if y2 == 0.0 {
            return Some((x2, slope));
        }
        (x0, y0, x1, y1) = (x1, y1, x2, y2);
    }
    if !rising {
        return None;
    }
    // The residual rises through its root: step up from below, down from above.
    let dir = if f0 < 0.0 { 1.0 } else { -1.0 };
    let (mut a, mut fa, mut step) = (p0, f0, 2e-3);
    for _ in 0..10 {
        let b = (a + dir * step).clamp(lo, hi);
        let fb = g(b);
        if fb.is_finite() && fa * fb <= 0.0 {
            return brent_between(g, (a, fa), (b, fb), tol).map(|x| (x, f64::NAN));
        }
        if b == lo || b == hi {
            break;
        }
        (a, fa, step) = (b, fb, step * 3.0);
    }
    None
}

/// Solves one station from `guess` (an angle and the residual's slope there): its loads, and
/// the angle and slope found (none where its induction is fixed or no flow passes).
fn station(
    rotor: &Rotor,
    index: usize,
    op: &OperatingPoint,
    flow: Inflow,
    guess: Option<(f64, f64)>,
    tol: f64,
    polar_segment: &mut usize,
) -> Result<(StationLoads, Option<(f64, f64)>), RotorError> {
    let st = &rotor.stations[index];
    let r = st.r_m;
    let zero = StationLoads {
        r_m: r,
        loss_factor: 0.0,
        ..StationLoads::default()
    };
    if rotor.fixed_induction(index) {
        let (phi, alpha, cl, cd, n, t) = fixed_station(rotor, st, op.pitch_rad, flow);
        let (lo, hi) = rotor.polars[st.airfoil].range_rad();
        if !(alpha >= lo - 1e-12 && alpha <= hi + 1e-12) {
            return Err(RotorError::PolarRange {
                airfoil: rotor.polars[st.airfoil].name.clone(),
                station: index + 1,
                alpha_deg: alpha.to_degrees(),
            });
        }
        let loads = StationLoads {
            r_m: r,
            axial_induction: 1.0,
            tangential_induction: 0.0,
            inflow_angle_rad: phi,
            angle_of_attack_rad: alpha,
            lift_coefficient: cl,
            drag_coefficient: cd,
            loss_factor: 0.0,
            normal_n_per_m: n,
            tangential_n_per_m: t,
        };
        return Ok((loads, None));
    }
    // No load with no flow.
    if flow.vx.abs() < 1e-12 || flow.vy.abs() < 1e-12 {
        return Ok((zero, None));
    }
    // The root finder's last evaluation is usually its answer: kept, not evaluated again;
    // each evaluation's sine and cosine start the next's.
    let k = StationSolve::new(rotor, st, op.pitch_rad, flow);
    let last = std::cell::Cell::new(None::<(f64, AtPhi)>);
    let segment = std::cell::Cell::new(*polar_segment);
    let g = |phi: f64| {
        let near = last.get().map(|(p, s)| (p, s.sin_cos.0, s.sin_cos.1));
        let mut seg = segment.get();
        let s = at_phi(&k, phi, sin_cos_near(phi, near), &mut seg);
        segment.set(seg);
        last.set(Some((phi, s)));
        s.residual
    };
    let (phi, slope) = inflow_angle(g, guess, tol).ok_or(RotorError::NoSolution {
        station: index + 1,
        r_m: r,
        wind_m_per_s: op.wind_m_per_s,
        rotor_speed_rpm: op.rotor_speed_rad_per_s * 30.0 / PI,
        pitch_deg: op.pitch_rad.to_degrees(),
    })?;
    let s = match last.get() {
        Some((at, s)) if at == phi => s,
        _ => at_phi(&k, phi, phi.sin_cos(), &mut segment.get()),
    };
    *polar_segment = segment.get();
    if !s.inside_polar {
        return Err(RotorError::PolarRange {
            airfoil: rotor.polars[st.airfoil].name.clone(),
            station: index + 1,
            alpha_deg: s.alpha.to_degrees(),
        });
    }
    let (cl, cd, n, t) = loads_at(
        rotor,
        st,
        flow,
        (s.alpha, s.sin_cos),
        (s.a, s.ap),
        (s.cl, s.cd),
    );
    Ok((
        StationLoads {
            r_m: r,
            axial_induction: s.a,
            tangential_induction: s.ap,
            inflow_angle_rad: phi,
            angle_of_attack_rad: s.alpha,
            lift_coefficient: cl,
            drag_coefficient: cd,
            loss_factor: s.f,
            normal_n_per_m: n,
            tangential_n_per_m: t,
        },
        Some((phi, slope)),
    ))
}

/// [`along_blade`] of the values `y(i)` at the stations.
fn along_blade_by(rotor: &Rotor, y: impl Fn(usize) -> f64) -> f64 {
    let s = &rotor.stations;
    (1..s.len())
        .map(|i| 0.5 * (s[i].r_m - s[i - 1].r_m) * (y(i) + y(i - 1)))
        .sum()
}

/// ∫ y dr by the trapezoid rule on the stations: the loads linear between them, the blade
/// from its first station to its last (AeroDyn's line mesh, mapped to the hub).
fn along_blade(rotor: &Rotor, values: &[f64]) -> f64 {
    let s = &rotor.stations;
    (1..s.len().min(values.len()))
        .map(|i| 0.5 * (s[i].r_m - s[i - 1].r_m) * (values[i] + values[i - 1]))
        .sum()
}

/// Central differences of a station's forces `at(V, Ω, θ)` = [N, T] about `op` in V, Ω and θ,
/// in [`station_derivatives`]' order (no inflow angle re-solved).
fn central_in_v_omega_theta(
    at: impl Fn(f64, f64, f64) -> [f64; 2],
    op: &OperatingPoint,
) -> [f64; 6] {
    let (v, w, th) = (op.wind_m_per_s, op.rotor_speed_rad_per_s, op.pitch_rad);
    let (hv, hw, ht) = (1e-6 * v.abs().max(1.0), 1e-6 * w.abs().max(0.1), 1e-6);
    let d = [
        (at(v + hv, w, th), at(v - hv, w, th), hv),
        (at(v, w + hw, th), at(v, w - hw, th), hw),
        (at(v, w, th + ht), at(v, w, th - ht), ht),
    ];
    let mut out = [0.0; 6];
    for (k, (plus, minus, h)) in d.iter().enumerate() {
        out[k] = (plus[0] - minus[0]) / (2.0 * h);
        out[3 + k] = (plus[1] - minus[1]) / (2.0 * h);
    }
    out
}

/// The derivatives of a fixed-induction station's forces: central differences of
/// [`fixed_station`] (no inflow angle to solve).
fn fixed_derivatives(
    rotor: &Rotor,
    st: &Station,
    op: &OperatingPoint,
    flow_at: &dyn Fn(f64, f64) -> Inflow,
) -> [f64; 6] {
    let at = |v: f64, w: f64, th: f64| {
        let (.., n, t) = fixed_station(rotor, st, th, flow_at(v, w));
        [n, t]
    };
    central_in_v_omega_theta(at, op)
}

/// A station's forces per unit length (normal, tangential) with its induced velocities held at
/// `(w_x, w_y)` (axial, subtracted from the wind; tangential, added to the blade's speed): the
/// frozen wake's blade element, φ the direction of the flow it leaves.
fn frozen_forces(
    rotor: &Rotor,
    st: &Station,
    pitch: f64,
    flow: Inflow,
    (wx, wy): (f64, f64),
) -> [f64; 2] {
    let (ux, uy) = (flow.vx - wx, flow.vy + wy);
    let phi = ux.atan2(uy);
    let alpha = phi - (st.twist_rad + pitch);
    let polar = &rotor.polars[st.airfoil];
    let (lo, hi) = polar.range_rad();
    let table = polar.at_from(alpha.clamp(lo, hi), &mut 0);
    let inductions = (wx / flow.vx, wy / flow.vy);
    let (.., n, t) = loads_at(rotor, st, flow, (alpha, phi.sin_cos()), inductions, table);
    [n, t]
}

/// The derivatives of a station's forces with its wake frozen at the solution φ (the induced
/// velocities a·V_x and a′·V_y held while V, Ω or θ move), in [`station_derivatives`]' order.
fn frozen_derivatives(
    rotor: &Rotor,
    st: &Station,
    op: &OperatingPoint,
    phi: f64,
    flow_at: &dyn Fn(f64, f64) -> Inflow,
) -> [f64; 6] {
    let (v, w, th) = (op.wind_m_per_s, op.rotor_speed_rad_per_s, op.pitch_rad);
    let flow = flow_at(v, w);
    let k = StationSolve::new(rotor, st, th, flow);
    let s = at_phi(&k, phi, phi.sin_cos(), &mut 0);
    let induced = (s.a * flow.vx, s.ap * flow.vy);
    let at = |v: f64, w: f64, th: f64| frozen_forces(rotor, st, th, flow_at(v, w), induced);
    central_in_v_omega_theta(at, op)
}

/// One station's part in the rotor's partial derivatives when its wake is frozen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WakeStation {
    pub r_m: f64,
    /// What the rotor's six partials (∂T/∂V, ∂T/∂Ω, ∂T/∂θ, ∂Q/∂V, ∂Q/∂Ω, ∂Q/∂θ, in their units)
    /// gain from this station with its induced velocities held instead of in equilibrium: its
    /// blades' share of the integral over the span, the sectors averaged.
    pub frozen_minus_equilibrium: [f64; 6],
}

/// The rotor's partial derivatives with the wake frozen, station by station: the fast limit
/// of dynamic inflow, where the induction has no time to follow the flow.
#[derive(Debug, Clone, PartialEq)]
pub struct FrozenWake {
    /// The stations whose induction is solved (those AeroDyn fixes take no part).
    pub stations: Vec<WakeStation>,
    /// The axial induction averaged over the disk (over the annuli's areas, the sectors
    /// averaged; the solved stations).
    pub disk_axial_induction: f64,
    /// The equilibrium partials ([`Rotor::loads_and_derivatives`]).
    pub equilibrium: Derivatives,
    /// The partials with every station's wake frozen.
    pub frozen: Derivatives,
}

impl Derivatives {
    /// The six partials in order: ∂T/∂V, ∂T/∂Ω, ∂T/∂θ, ∂Q/∂V, ∂Q/∂Ω, ∂Q/∂θ.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.thrust_per_wind_n_s_per_m,
            self.thrust_per_rotor_speed_n_s_per_rad,
            self.thrust_per_pitch_n_per_rad,
            self.torque_per_wind_n_s,
            self.torque_per_rotor_speed_n_m_s_per_rad,
            self.torque_per_pitch_n_m_per_rad,
        ]
    }

    /// From [`Derivatives::to_array`]'s order.
    pub fn from_array(d: [f64; 6]) -> Derivatives {
        Derivatives {
            thrust_per_wind_n_s_per_m: d[0],
            thrust_per_rotor_speed_n_s_per_rad: d[1],
            thrust_per_pitch_n_per_rad: d[2],
            torque_per_wind_n_s: d[3],
            torque_per_rotor_speed_n_m_s_per_rad: d[4],
            torque_per_pitch_n_m_per_rad: d[5],
        }
    }
}

impl Rotor {
    /// The frozen wake at `op`: each solved station's forces differentiated with its induced
    /// velocities held at the equilibrium's, beside the equilibrium's derivatives. A rotor
    /// given by its performance table has no stations to hold: refused.
    pub fn frozen_wake(&self, op: &OperatingPoint) -> Result<FrozenWake, RotorError> {
        if self.performance.is_some() {
            return Err(RotorError::Invalid(
                "a frozen wake needs the blade's stations: a performance table has none".into(),
            ));
        }
        let mut warm = WarmStart::default();
        let (loads, equilibrium) = self.solve(op, true, Fidelity::Full, &mut warm)?;
        let equilibrium = equilibrium.unwrap_or_default();
        let axes = self.axes();
        let sectors = self.sectors(op.shear_exponent);
        let st = &self.stations;
        let n = st.len();
        // The trapezoid rule's weights: along_blade(y) = Σ weight_j y_j.
        let weight: Vec<f64> = (0..n)
            .map(|j| {
                let lo = st[j.saturating_sub(1)].r_m;
                let hi = st[(j + 1).min(n - 1)].r_m;
                0.5 * (hi - lo)
            })
            .collect();
        let per_sector = self.blades as f64 * axes.cc / sectors as f64;
        let mut stations: Vec<WakeStation> = st
            .iter()
            .map(|s| WakeStation {
                r_m: s.r_m,
                frozen_minus_equilibrium: [0.0; 6],
            })
            .collect();
        let mut solved = vec![false; n];
        for k in 0..sectors {
            let azimuth = sector_azimuth(k, sectors);
            for (j, s) in st.iter().enumerate() {
                let phi = warm.phi[cell(k, j, n)];
                if self.fixed_induction(j) || !phi.is_finite() {
                    continue;
                }
                solved[j] = true;
                let flow_at = self.sector_flow(s, axes, azimuth, sectors, op.shear_exponent);
                let eq = station_derivatives(self, s, op, phi, &flow_at);
                let fr = frozen_derivatives(self, s, op, phi, &flow_at);
                for (x, d) in stations[j].frozen_minus_equilibrium.iter_mut().enumerate() {
                    let arm = if x < 3 { 1.0 } else { s.r_m };
                    *d += per_sector * arm * weight[j] * (fr[x] - eq[x]);
                }
            }
        }
        let (mut area, mut induced) = (0.0, 0.0);
        for (j, l) in loads.stations.iter().enumerate() {
            if solved[j] {
                area += weight[j] * l.r_m;
                induced += weight[j] * l.r_m * l.axial_induction;
            }
        }
        let stations: Vec<WakeStation> = stations
            .into_iter()
            .zip(&solved)
            .filter_map(|(w, &s)| s.then_some(w))
            .collect();
        let mut frozen = equilibrium.to_array();
        for w in &stations {
            for (f, d) in frozen.iter_mut().zip(w.frozen_minus_equilibrium) {
                *f += d;
            }
        }
        Ok(FrozenWake {
            stations,
            disk_axial_induction: if area > 0.0 { induced / area } else { 0.0 },
            equilibrium,
            frozen: Derivatives::from_array(frozen),
        })
    }

    /// The loads of a performance-table rotor: thrust ½ρAV²C_t, torque ½ρAV²R C_q at
    /// λ = Ω R cos(precone) / V, the derivatives the interpolant's (shear and tilt play no
    /// part: the table holds what they did).
    fn table_loads(
        &self,
        table: &PerformanceTable,
        op: &OperatingPoint,
        derivatives: bool,
    ) -> (RotorLoads, Option<Derivatives>) {
        let (v, w, th) = (op.wind_m_per_s, op.rotor_speed_rad_per_s, op.pitch_rad);
        let arm = self.tip_radius_m * self.precone_rad.cos();
        let area = self.swept_area_m2();
        if v <= 0.0 {
            let loads = RotorLoads {
                thrust_n: 0.0,
                torque_n_m: 0.0,
                power_w: 0.0,
                power_coefficient: 0.0,
                thrust_coefficient: 0.0,
                tip_speed_ratio: f64::INFINITY,
                stations: Vec::new(),
            };
            return (loads, derivatives.then(Derivatives::default));
        }
        let lambda = w * arm / v;
        let (ct, cq) = (table.thrust(lambda, th), table.torque(lambda, th));
        let q = 0.5 * AIR_DENSITY_KG_PER_M3 * area * v * v;
        let (thrust, torque) = (q * ct.value, q * arm * cq.value);
        let loads = RotorLoads {
            thrust_n: thrust,
            torque_n_m: torque,
            power_w: torque * w,
            power_coefficient: torque * w / (q * v),
            thrust_coefficient: ct.value,
            tip_speed_ratio: lambda,
            stations: Vec::new(),
        };
        // dλ/dV = −λ/V, dλ/dΩ = R'/V; d(qC)/dV = 2qC/V + q C_λ dλ/dV.
        let d = derivatives.then(|| Derivatives {
            thrust_per_wind_n_s_per_m: 2.0 * thrust / v - q * ct.per_tip_speed_ratio * lambda / v,
            thrust_per_rotor_speed_n_s_per_rad: q * ct.per_tip_speed_ratio * arm / v,
            thrust_per_pitch_n_per_rad: q * ct.per_pitch_rad,
            torque_per_wind_n_s: 2.0 * torque / v - q * arm * cq.per_tip_speed_ratio * lambda / v,
            torque_per_rotor_speed_n_m_s_per_rad: q * arm * cq.per_tip_speed_ratio * arm / v,
            torque_per_pitch_n_m_per_rad: q * arm * cq.per_pitch_rad,
        });
        (loads, d)
    }

    /// The steady loads at `op` (no yaw; the wind sheared by `op.shear_exponent`).
    pub fn loads(&self, op: &OperatingPoint) -> Result<RotorLoads, RotorError> {
        Ok(self
            .solve(op, false, Fidelity::Full, &mut WarmStart::default())?
            .0)
    }

    /// The loads at `op` solved from the inflow angles of `warm` (a previous solve near it,
    /// or empty), which are replaced by this solve's. The same answer as [`Rotor::loads`] to
    /// the solver's tolerance wherever each station's residual has one root.
    pub fn loads_from(
        &self,
        op: &OperatingPoint,
        fidelity: Fidelity,
        warm: &mut WarmStart,
    ) -> Result<RotorLoads, RotorError> {
        Ok(self.solve(op, false, fidelity, warm)?.0)
    }

    /// The steady loads at `op` and the partial derivatives of thrust and torque.
    pub fn loads_and_derivatives(
        &self,
        op: &OperatingPoint,
    ) -> Result<(RotorLoads, Derivatives), RotorError> {
        self.loads_and_derivatives_from(op, &mut WarmStart::default())
    }

    /// [`Rotor::loads_and_derivatives`] started from `warm` (see [`Rotor::loads_from`]).
    pub fn loads_and_derivatives_from(
        &self,
        op: &OperatingPoint,
        warm: &mut WarmStart,
    ) -> Result<(RotorLoads, Derivatives), RotorError> {
        let (loads, d) = self.solve(op, true, Fidelity::Full, warm)?;
        Ok((loads, d.unwrap_or_default()))
    }

    /// The azimuth sectors a solve at `op` averages.
    pub fn sectors(&self, shear_exponent: f64) -> usize {
        if self.shaft_tilt_rad != 0.0 || shear_exponent != 0.0 {
            SECTORS
        } else {
            1
        }
    }

    /// The sines and cosines of precone and tilt in CCBlade's conventions (precone positive
    /// downwind, tilt positive up).
    fn axes(&self) -> Axes {
        let (sc, cc) = (-self.precone_rad).sin_cos();
        Axes {
            sc,
            cc,
            st: (-self.shaft_tilt_rad).sin(),
            ct: self.shaft_tilt_rad.cos(),
        }
    }

    /// The inflow at station `s` in the sector at azimuth (sin ψ, cos ψ) of `sectors`, as a
    /// function of the hub-height wind and the rotor speed (CCBlade's windComponents, no yaw;
    /// precone positive downwind, tilt positive up).
    fn sector_flow<'s>(
        &self,
        s: &'s Station,
        Axes { sc, cc, st, ct }: Axes,
        (sa, ca): (f64, f64),
        sectors: usize,
        shear_exponent: f64,
    ) -> impl Fn(f64, f64) -> Inflow + 's {
        // The station's height above the hub.
        let (x_az, z_az) = (-s.r_m * sc, s.r_m * cc);
        let above_hub = z_az * ca * ct - x_az * st;
        let profile = if sectors == 1 || shear_exponent == 0.0 {
            1.0
        } else {
            (1.0 + above_hub / self.hub_height_m)
                .max(0.0)
                .powf(shear_exponent)
        };
        move |wind: f64, omega: f64| {
            let v = wind * profile;
            Inflow {
                vx: v * (st * ca * sc + ct * cc),
                vy: v * st * sa + omega * s.r_m * cc,
            }
        }
    }

    fn solve(
        &self,
        op: &OperatingPoint,
        derivatives: bool,
        fidelity: Fidelity,
        warm: &mut WarmStart,
    ) -> Result<(RotorLoads, Option<Derivatives>), RotorError> {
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
        if let Some(table) = &self.performance {
            return Ok(self.table_loads(table, op, derivatives));
        }
        let axes = self.axes();
        let cc = axes.cc;
        let (sectors, tol) = match fidelity {
            Fidelity::Full => (self.sectors(op.shear_exponent), 1e-12),
            Fidelity::Table => (self.sectors(op.shear_exponent), 1e-9),
            Fidelity::Estimate => (1, 1e-8),
        };
        let n = self.stations.len();
        warm.fit(sectors * n);
        let mut sum = vec![StationLoads::default(); n];
        let (mut thrust, mut torque) = (0.0, 0.0);
        let mut dsum = [0.0; 6];
        for k in 0..sectors {
            let (sa, ca) = sector_azimuth(k, sectors);
            let mut loads = Vec::with_capacity(n);
            let mut dloads = if derivatives {
                vec![[0.0; 6]; n]
            } else {
                Vec::new()
            };
            for (j, s) in self.stations.iter().enumerate() {
                let flow_at = self.sector_flow(s, axes, (sa, ca), sectors, op.shear_exponent);
                // Start from the last solve's angle here (carried on along a line), else this
                // solve's in the sector before, else the station inboard's.
                let cell = cell(k, j, n);
                let guess = [warm.guess(cell)]
                    .into_iter()
                    .chain((k > 0).then(|| (warm.phi[cell - n], warm.slope[cell - n])))
                    .chain((j > 0).then(|| (warm.phi[cell - 1], warm.slope[cell - 1])))
                    .find(|(p, _)| p.is_finite());
                let (l, phi) = station(
                    self,
                    j,
                    op,
                    flow_at(op.wind_m_per_s, op.rotor_speed_rad_per_s),
                    guess,
                    tol,
                    &mut warm.segment[cell],
                )?;
                warm.record(cell, phi.unwrap_or((f64::NAN, f64::NAN)));
                if derivatives {
                    if self.fixed_induction(j) {
                        dloads[j] = fixed_derivatives(self, s, op, &flow_at);
                    } else if let Some((phi, _)) = phi {
                        dloads[j] = station_derivatives(self, s, op, phi, &flow_at);
                    }
                }
                loads.push(l);
            }
            if derivatives {
                for (k, d) in dsum.iter_mut().enumerate() {
                    let y: Vec<f64> = dloads
                        .iter()
                        .zip(&self.stations)
                        .map(|(dl, s)| {
                            if k < 3 {
                                dl[k] * cc
                            } else {
                                dl[k] * s.r_m * cc
                            }
                        })
                        .collect();
                    *d += self.blades as f64 * along_blade(self, &y);
                }
            }
            let b = self.blades as f64;
            thrust += b * along_blade_by(self, |i| loads[i].normal_n_per_m * cc);
            torque += b * along_blade_by(self, |i| loads[i].tangential_n_per_m * loads[i].r_m * cc);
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
        let d = dsum.map(|x| x / m);
        let derivs = derivatives.then_some(Derivatives {
            thrust_per_wind_n_s_per_m: d[0],
            thrust_per_rotor_speed_n_s_per_rad: d[1],
            thrust_per_pitch_n_per_rad: d[2],
            torque_per_wind_n_s: d[3],
            torque_per_rotor_speed_n_m_s_per_rad: d[4],
            torque_per_pitch_n_m_per_rad: d[5],
        });
        let loads = RotorLoads {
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
        };
        Ok((loads, derivs))
    }
}
