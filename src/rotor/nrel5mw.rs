//! The NREL 5-MW baseline rotor as OpenFAST models it (`presets/rotor_nrel5mw.json`, copied
//! from OpenFAST/r-test with the sources it names): 3 blades of 19 AeroDyn stations, the eight
//! airfoil polars, 63 m tip and 1.5 m hub radius, precone −2.5°, shaft tilt −5°, hub height
//! 90 m; the masses, drivetrain and baseline controller constants beside them.

use std::sync::OnceLock;

use serde::Deserialize;

use super::geometry::{Rotor, Station};
use super::polar::Polar;

const ROTOR_JSON: &str = include_str!("../../presets/rotor_nrel5mw.json");

#[derive(Deserialize)]
struct File {
    rotor: RotorBlock,
    blade: BladeBlock,
    airfoils: Vec<AirfoilBlock>,
}

#[derive(Deserialize)]
struct RotorBlock {
    blades: usize,
    tip_radius_m: f64,
    hub_radius_m: f64,
    precone_deg: f64,
    shaft_tilt_deg: f64,
    hub_height_m: f64,
}

#[derive(Deserialize)]
struct BladeBlock {
    r_m: Vec<f64>,
    chord_m: Vec<f64>,
    twist_deg: Vec<f64>,
    airfoil: Vec<usize>,
}

#[derive(Deserialize)]
struct AirfoilBlock {
    name: String,
    alpha_deg: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
}

fn build() -> Rotor {
    let f: File = serde_json::from_str(ROTOR_JSON).expect("the built-in rotor parses");
    let b = &f.blade;
    Rotor {
        blades: f.rotor.blades,
        hub_radius_m: f.rotor.hub_radius_m,
        tip_radius_m: f.rotor.tip_radius_m,
        precone_rad: f.rotor.precone_deg.to_radians(),
        shaft_tilt_rad: f.rotor.shaft_tilt_deg.to_radians(),
        hub_height_m: f.rotor.hub_height_m,
        stations: (0..b.r_m.len())
            .map(|k| Station {
                r_m: b.r_m[k],
                chord_m: b.chord_m[k],
                twist_rad: b.twist_deg[k].to_radians(),
                airfoil: b.airfoil[k],
            })
            .collect(),
        polars: f
            .airfoils
            .iter()
            .map(|a| Polar::new(&a.name, &a.alpha_deg, &a.cl, &a.cd).expect("built-in polar"))
            .collect(),
    }
}

/// The built-in NREL 5-MW rotor.
pub fn rotor() -> &'static Rotor {
    static ROTOR: OnceLock<Rotor> = OnceLock::new();
    ROTOR.get_or_init(build)
}
