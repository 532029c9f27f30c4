//! All integration tests in one crate, so the library links once instead of once per file.
//! Each file is a module: `cargo test --test it service::` runs the service's tests,
//! `cargo test --test it golden` the golden documents.

#[macro_use]
mod common;

mod architecture;
mod cli;
mod config;
mod dynamic_inflow;
mod fatigue;
mod golden;
mod lifetime;
mod model_golden;
mod montecarlo;
mod offshore_pde;
mod offshore_structures;
mod offshore_turbine;
mod pde;
mod processes;
mod rna;
mod rotor;
mod rotor_time_domain;
mod scale_out;
mod sections;
mod service;
mod tenants;
mod turbine;
mod turbine_monte_carlo;
mod turbine_routes;
mod waves;
mod wind_climate;
