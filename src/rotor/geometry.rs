//! A rotor's geometry: blades, hub and tip radii, precone, shaft tilt, the blade's stations
//! (radius from the rotor apex along the blade, chord, twist, airfoil) and its polars.

use super::error::RotorError;
use super::polar::{AirfoilAerodynamics, Polar};
use super::table::PerformanceTable;

/// One blade station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Station {
    /// Along the blade from the rotor apex, m.
    pub r_m: f64,
    pub chord_m: f64,
    /// Aerodynamic twist, rad (positive to feather, as AeroDyn's BlTwist).
    pub twist_rad: f64,
    /// Index into the rotor's polars.
    pub airfoil: usize,
}

/// A rotor for BEM.
#[derive(Debug, Clone, PartialEq)]
pub struct Rotor {
    pub blades: usize,
    pub hub_radius_m: f64,
    pub tip_radius_m: f64,
    /// Precone, rad (negative: tips upwind, as ElastoDyn's PreCone).
    pub precone_rad: f64,
    /// Shaft tilt, rad (ElastoDyn's sign: negative tilts the rotor up).
    pub shaft_tilt_rad: f64,
    pub hub_height_m: f64,
    pub stations: Vec<Station>,
    pub polars: Vec<Polar>,
    /// Drag in the induction equations (AeroDyn's `AIDrag` and `TIDrag`; CCBlade's `usecd`).
    /// The loads always carry the drag. Off in OpenFAST's NREL 5-MW model.
    pub drag_in_induction: bool,
    /// The coefficients that give the loads (the induction always takes the polar's).
    pub airfoil_aerodynamics: AirfoilAerodynamics,
    /// A performance table in place of the blade (then no stations or polars).
    pub performance: Option<PerformanceTable>,
}

impl Rotor {
    /// Checks the geometry: at least 1 blade, 0 < hub radius < tip radius, stations with
    /// radii strictly increasing within [hub, tip], positive chords, airfoils in range.
    pub fn check(&self) -> Result<(), RotorError> {
        let bad = |m: String| Err(RotorError::Invalid(m));
        if self.blades == 0 || self.blades > 20 {
            return bad(format!("blades must be 1 to 20, not {}", self.blades));
        }
        if !(self.hub_radius_m >= 0.0 && self.tip_radius_m > self.hub_radius_m) {
            return bad(format!(
                "the tip radius ({} m) must exceed the hub radius ({} m)",
                self.tip_radius_m, self.hub_radius_m
            ));
        }
        if self.performance.is_some() {
            return Ok(());
        }
        if self.stations.len() < 2 {
            return bad("a blade needs at least two stations".into());
        }
        for (k, s) in self.stations.iter().enumerate() {
            if !(s.chord_m > 0.0 && s.chord_m.is_finite()) {
                return bad(format!("station {}: the chord must be positive", k + 1));
            }
            if !(s.r_m >= self.hub_radius_m - 1e-9 && s.r_m <= self.tip_radius_m + 1e-9) {
                return bad(format!(
                    "station {}: r = {} m lies outside the hub and tip radii",
                    k + 1,
                    s.r_m
                ));
            }
            if k > 0
                && s.r_m.partial_cmp(&self.stations[k - 1].r_m) != Some(std::cmp::Ordering::Greater)
            {
                return bad(format!("station {}: the span must increase", k + 1));
            }
            if s.airfoil >= self.polars.len() {
                return bad(format!(
                    "station {}: airfoil {} of {}",
                    k + 1,
                    s.airfoil + 1,
                    self.polars.len()
                ));
            }
            if !s.twist_rad.is_finite() {
                return bad(format!("station {}: the twist must be finite", k + 1));
            }
        }
        Ok(())
    }

    /// The radius the tip loss vanishes at: the last station's (AeroDyn's zTip), m.
    pub fn loss_tip_m(&self) -> f64 {
        self.stations.last().map_or(self.tip_radius_m, |s| s.r_m)
    }

    /// Whether AeroDyn fixes station `index`'s induction (a = 1, a′ = 0): the last station,
    /// where the tip-loss constant B (R − r) / 2r is zero, and a first station at the hub
    /// radius, where the hub loss's is.
    pub fn fixed_induction(&self, index: usize) -> bool {
        index + 1 == self.stations.len()
            || (self.stations[index].r_m - self.hub_radius_m).abs()
                <= 1e-9 * self.hub_radius_m.max(1.0)
    }

    /// The swept area π (R cos precone)², m².
    pub fn swept_area_m2(&self) -> f64 {
        let r = self.tip_radius_m * self.precone_rad.cos();
        std::f64::consts::PI * r * r
    }
}
