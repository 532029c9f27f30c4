//! The inputs the processes share — structures, loads, sections and fatigue, the climate, a
//! monopile, the PDE's grid — their JSON Schemas, and their validation by JSON pointer into
//! the study tier's typed problems (parse, don't validate later).

pub mod aerodynamics;
pub mod climate;
pub mod grid;
pub mod load;
pub mod monopile;
pub mod rotor;
pub mod route;
pub mod schema;
pub mod sections;
pub mod structure;
pub mod validate;

pub use aerodynamics::*;
pub use climate::*;
pub use grid::*;
pub use load::*;
pub use monopile::*;
pub(crate) use route::route_inputs;
pub use schema::*;
pub use sections::*;
pub use structure::*;
pub use validate::*;
