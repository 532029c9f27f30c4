//! The study tier: a typed problem in, the engines called, a typed outcome out — no JSON, no
//! pointers, no HTTP (ARCHITECTURE.md). Each study states what it needs before it runs
//! ([`Needs`]), so that a process refuses an oversized problem before anything is queued;
//! each reports to one [`crate::observe::Observer`] and stops when it is cancelled.
//!
//! - [`load`]: the one load model every route reads;
//! - [`analytic`], [`pde`], [`monte_carlo`]: the onshore routes on a tower mode or an SDOF;
//! - [`sections`]: stresses, fatigue and extremes along the tower, per route;
//! - [`lifetime`]: a wind climate's load cases by one route, weighted into a design life;
//! - [`climate`]: the long-term wind at hub height and its bins;
//! - [`offshore`]: a tower on a monopile under wind and waves, and its climate;
//! - [`modal`], [`ar1_fit`], [`tower_drag`]: the modes, an AR(1) description, drag's modal force;
//! - [`rotor`]: a rotor and its controller alone: the operating curve, Cp/Ct surfaces, spanwise loads;
//! - [`turbine`]: the turbine on the tower (the RNA mode under the linearised rotor, its sections),
//!   shared by `analytic` and `lifetime`; [`turbine_records`] the same turbine nonlinear in the
//!   time domain, for `monte-carlo`.

pub mod analytic;
pub mod ar1_fit;
pub mod climate;
pub mod documents;
pub mod error;
pub mod lifetime;
pub mod load;
pub mod modal;
pub mod monte_carlo;
pub mod offshore;
pub mod pde;
pub mod rotor;
pub mod sections;
pub mod tower_drag;
pub mod turbine;
pub mod turbine_records;

pub use error::StudyError;

/// What a study needs before it runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Needs {
    /// Bytes it holds at its peak (the large buffers: densities, records, grids).
    pub memory_bytes: u128,
    /// Its work in its own unit: state cells × steps, time steps, spectral evaluations.
    pub work: u128,
}
