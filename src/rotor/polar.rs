//! An airfoil's steady lift and drag against the angle of attack, interpolated linearly (as
//! AeroDyn's default `InterpOrd` 1), and the loads AeroDyn's unsteady aerodynamics give in
//! steady flow: the limit of its Beddoes–Leishman model (UA_Mod 3, Minnema/Pierce, with the
//! f′ lookup) at a constant angle of attack, where every lag and deficiency state has decayed
//! (OpenFAST v5.0.0 `UnsteadyAero.f90`: `ComputeKelvinChain`, `Get_f_from_Lookup`,
//! `Get_f_c_from_Lookup`, `UA_CalcOutput`, `UA_BlendSteady`). It caps the normal force at the
//! file's attached-flow slope C_nα and the chordwise force at its potential-flow value, so
//! where a polar's own slope is steeper than C_nα (the NREL 5-MW's DU sections) the lift falls
//! below the table's; AeroDyn's induction solve keeps the table's coefficients.

use super::error::RotorError;

/// Speed of sound of AeroDyn's NREL 5-MW model (SpdSound), m/s: the Mach number's
/// Prandtl–Glauert factor on C_nα.
pub const SPEED_OF_SOUND_M_PER_S: f64 = 335.0;

/// The unsteady-aerodynamics coefficients of an AirfoilInfo file that its steady limit uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnsteadyCoefficients {
    /// Zero-lift angle of attack, rad (`alpha0`).
    pub alpha0_rad: f64,
    /// Attached-flow slope of the normal force, per rad (`C_nalpha`).
    pub normal_slope_per_rad: f64,
    /// Drag at zero lift (`Cd0`).
    pub cd0: f64,
    /// Beyond this |α| the static polar alone (`UACutout`, default 45°), rad.
    pub cutout_rad: f64,
    /// The blend to static below the cutout (`UACutout_delta`, default 5°), rad.
    pub cutout_delta_rad: f64,
}

/// Which coefficients give a station's loads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AirfoilAerodynamics {
    /// The polar's table (AeroDyn's AFAeroMod 1, CCBlade, WT_Perf).
    Static,
    /// The steady limit of AeroDyn's Beddoes–Leishman model (AFAeroMod 2 / UA_Mod 3, as
    /// OpenFAST runs the NREL 5-MW) on airfoils with unsteady coefficients; the table on the
    /// others (constant polars, as the cylinders, have none).
    #[default]
    BeddoesLeishmanSteady,
}

/// Lift and drag coefficients on strictly increasing angles of attack.
#[derive(Debug, Clone, PartialEq)]
pub struct Polar {
    pub name: String,
    alpha_rad: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    /// The unsteady-aerodynamics coefficients, where the file has them.
    pub unsteady: Option<UnsteadyCoefficients>,
    /// A lookup for the interval: equal bins over the table's range, each holding the first
    /// row above a point half a bin below its left edge, so a lookup starts at most a few rows
    /// below its answer (`partition_point`'s, found without a binary search).
    bin_start: Vec<u32>,
    bin_per_rad: f64,
}

/// At most this many lookup bins per polar (a table of 1 000 rows at 0.25° over ±180°
/// needs 1 440 for one row per bin).
const MAX_BINS: usize = 4096;

impl Polar {
    /// From a table in degrees: at least two angles, strictly increasing, finite coefficients,
    /// drag not negative.
    pub fn new(name: &str, alpha_deg: &[f64], cl: &[f64], cd: &[f64]) -> Result<Self, RotorError> {
        let bad = |what: &str| Err(RotorError::Invalid(format!("airfoil {name}: {what}")));
        if alpha_deg.len() < 2 || cl.len() != alpha_deg.len() || cd.len() != alpha_deg.len() {
            return bad("needs at least two angles, each with a lift and a drag coefficient");
        }
        if let Some(k) = (1..alpha_deg.len()).find(|&k| {
            alpha_deg[k].partial_cmp(&alpha_deg[k - 1]) != Some(std::cmp::Ordering::Greater)
        }) {
            return bad(&format!(
                "the angles of attack must increase strictly (row {} after row {k})",
                k + 1
            ));
        }
        if let Some(k) = (0..cl.len()).find(|&k| {
            !(alpha_deg[k].is_finite() && cl[k].is_finite() && cd[k].is_finite() && cd[k] >= 0.0)
        }) {
            return bad(&format!(
                "row {}: coefficients must be finite and the drag not negative",
                k + 1
            ));
        }
        let alpha_rad: Vec<f64> = alpha_deg.iter().map(|a| a.to_radians()).collect();
        let (lo, hi) = (alpha_rad[0], alpha_rad[alpha_rad.len() - 1]);
        // Bins no wider than the narrowest row (one row step per lookup at most), capped.
        let narrowest = alpha_rad
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let bins = ((hi - lo) / narrowest).ceil().clamp(1.0, MAX_BINS as f64) as usize;
        let bin_per_rad = bins as f64 / (hi - lo);
        let bin_start = (0..bins)
            .map(|b| {
                // Half a bin below the edge: an angle rounded into the bin is above it.
                let edge = lo + (b as f64 - 0.5) / bin_per_rad;
                alpha_rad.partition_point(|x| *x <= edge) as u32
            })
            .collect();
        Ok(Self {
            name: name.to_string(),
            alpha_rad,
            cl: cl.to_vec(),
            cd: cd.to_vec(),
            unsteady: None,
            bin_start,
            bin_per_rad,
        })
    }

    /// With unsteady-aerodynamics coefficients (checked: a finite slope ≥ 0, finite angles,
    /// Cd0 ≥ 0, 0 ≤ delta ≤ cutout). As AeroDyn, a zero slope or a constant polar (a
    /// cylinder: no attached flow) turns the model off for this airfoil.
    pub fn with_unsteady(mut self, u: UnsteadyCoefficients) -> Result<Self, RotorError> {
        let ok = u.alpha0_rad.is_finite()
            && u.normal_slope_per_rad.is_finite()
            && u.normal_slope_per_rad >= 0.0
            && u.cd0.is_finite()
            && u.cd0 >= 0.0
            && u.cutout_rad.is_finite()
            && u.cutout_delta_rad >= 0.0
            && u.cutout_delta_rad <= u.cutout_rad;
        if !ok {
            return Err(RotorError::Invalid(format!(
                "airfoil {}: the unsteady coefficients need C_nalpha >= 0, Cd0 >= 0 and \
                 0 <= UACutout_delta <= UACutout",
                self.name
            )));
        }
        let constant =
            self.cl.windows(2).all(|w| w[0] == w[1]) && self.cd.windows(2).all(|w| w[0] == w[1]);
        self.unsteady = (!constant && u.normal_slope_per_rad > 0.0).then_some(u);
        Ok(self)
    }

    /// The (c_l, c_d) that give the loads at `alpha_rad` with relative speed `w_m_per_s`,
    /// `static_cl_cd` being the table's there.
    pub fn load_coefficients(
        &self,
        alpha_rad: f64,
        static_cl_cd: (f64, f64),
        w_m_per_s: f64,
        model: AirfoilAerodynamics,
    ) -> (f64, f64) {
        match (model, &self.unsteady) {
            (AirfoilAerodynamics::BeddoesLeishmanSteady, Some(u)) => {
                beddoes_leishman_steady(u, alpha_rad, static_cl_cd, w_m_per_s)
            }
            _ => static_cl_cd,
        }
    }

    /// The angles covered, rad.
    pub fn range_rad(&self) -> (f64, f64) {
        (self.alpha_rad[0], self.alpha_rad[self.alpha_rad.len() - 1])
    }

    /// (c_l, c_d) at `alpha_rad`, or `None` outside the table.
    pub fn at(&self, alpha_rad: f64) -> Option<(f64, f64)> {
        let (lo, hi) = self.range_rad();
        if !(alpha_rad >= lo - 1e-12 && alpha_rad <= hi + 1e-12) {
            return None;
        }
        Some(self.at_from(alpha_rad, &mut 0))
    }

    /// (c_l, c_d) at `alpha_rad`, linear between the rows about it (the ends held outside the
    /// table): the interval tried first is `segment`'s (the last one found, updated), since a
    /// root finder's steps mostly stay in one, else the first row above α from its bin's start
    /// (as `partition_point` would find it).
    pub fn at_from(&self, alpha_rad: f64, segment: &mut usize) -> (f64, f64) {
        let a = &self.alpha_rad;
        let j = *segment;
        let j = if j >= 1 && j < a.len() && a[j - 1] <= alpha_rad && alpha_rad < a[j] {
            j
        } else {
            let (lo, hi) = self.range_rad();
            let alpha = alpha_rad.clamp(lo, hi);
            let bin =
                (((alpha - lo) * self.bin_per_rad).max(0.0) as usize).min(self.bin_start.len() - 1);
            let mut j = self.bin_start[bin] as usize;
            while j < a.len() && a[j] <= alpha {
                j += 1;
            }
            j.clamp(1, a.len() - 1)
        };
        *segment = j;
        let t = ((alpha_rad - a[j - 1]) / (a[j] - a[j - 1])).clamp(0.0, 1.0);
        (
            self.cl[j - 1] + t * (self.cl[j] - self.cl[j - 1]),
            self.cd[j - 1] + t * (self.cd[j] - self.cd[j - 1]),
        )
    }
}

/// 0 at or below `lo`, 1 at or above `hi`, a half cosine between (NWTC's `BlendCosine`).
fn blend_cosine(x: f64, lo: f64, hi: f64) -> f64 {
    if x >= hi {
        1.0
    } else if x <= lo {
        0.0
    } else {
        0.5 * (1.0 - ((x - lo) / (hi - lo) * std::f64::consts::PI).cos())
    }
}

/// The steady limit of UA_Mod 3 (see the module's note): with Δ = α − α0 and the slope
/// C = C_nα / √(1 − M²), the normal force is the table's, C_n = c_l cos α + (c_d − C_d0) sin α,
/// where C_n / (CΔ) lies in (0, 1), else CΔ; the chordwise force the table's,
/// C_c = c_l sin α − (c_d − C_d0) cos α, where q = C_c / (CΔ tan α) lies in [−0.2, 1], else
/// CΔ tan α (min(1.2, |q + 0.2|) − 0.2); then c_l = C_n cos α + C_c sin α,
/// c_d = C_n sin α − C_c cos α + C_d0, blended to the table's for |α| from cutout − delta to
/// cutout and for relative speeds below 1 m/s.
fn beddoes_leishman_steady(
    u: &UnsteadyCoefficients,
    alpha: f64,
    (cl, cd): (f64, f64),
    w: f64,
) -> (f64, f64) {
    let speed = w.abs().max(0.01);
    let mach = (speed / SPEED_OF_SOUND_M_PER_S).min(0.99);
    let slope = u.normal_slope_per_rad / (1.0 - mach * mach).sqrt();
    let (sa, ca) = alpha.sin_cos();
    let mut delta = alpha - u.alpha0_rad;
    if delta.abs() > std::f64::consts::PI {
        delta -= (2.0 * std::f64::consts::PI).copysign(delta);
    }
    let attached = slope * delta;
    let cn_table = cl * ca + (cd - u.cd0) * sa;
    let ratio = if delta.abs() < 1e-12 {
        0.0
    } else {
        (cn_table / attached).max(0.0)
    };
    let cn = if ratio > 0.0 && ratio < 1.0 {
        cn_table
    } else {
        attached
    };
    let potential = attached * (sa / ca);
    let cc = if alpha.abs() < 1e-12 || delta.abs() < 1e-12 {
        potential
    } else {
        let cc_table = cl * sa - (cd - u.cd0) * ca;
        let q = cc_table / potential;
        potential * ((q + 0.2).abs().min(1.2) - 0.2)
    };
    let (cl_ua, cd_ua) = (cn * ca + cc * sa, cn * sa - cc * ca + u.cd0);
    let weight =
        (1.0 - blend_cosine(
            alpha.abs(),
            (u.cutout_rad - u.cutout_delta_rad).max(0.0),
            u.cutout_rad,
        )) * blend_cosine(speed, 0.01, 1.0);
    (
        weight * cl_ua + (1.0 - weight) * cl,
        weight * cd_ua + (1.0 - weight) * cd,
    )
}
