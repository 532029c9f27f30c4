//! Why a rotor or a BEM solve is refused, and why a rotor's file does not parse.

/// A parse failure at a 1-based line of a rotor's file (an AeroDyn blade or airfoil file, a
/// performance table).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct FileError {
    pub line: usize,
    pub message: String,
}

/// Why a rotor or a solve is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RotorError {
    #[error("{0}")]
    Invalid(String),
    /// A station's BEM residual has no root where it was sought.
    #[error("BEM: station {station} (r = {r_m:.3} m) has no inflow angle solving the momentum balance at V = {wind_m_per_s} m/s, Ω = {rotor_speed_rpm:.3} rpm, pitch {pitch_deg:.3}°")]
    NoSolution {
        station: usize,
        r_m: f64,
        wind_m_per_s: f64,
        rotor_speed_rpm: f64,
        pitch_deg: f64,
    },
    /// A station meets an angle of attack its polar does not cover.
    #[error(
        "airfoil {airfoil} (station {station}) has no data at {alpha_deg:.2}° angle of attack"
    )]
    PolarRange {
        airfoil: String,
        station: usize,
        alpha_deg: f64,
    },
}
