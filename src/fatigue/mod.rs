//! Fatigue of tower sections (FATIGUE.md §2–3): rainflow counting of stress records (ASTM
//! E1049-85), S–N curves with Palmgren–Miner damage and damage-equivalent ranges, and the
//! spectral methods (narrow-band, Dirlik, Tovo–Benasciutti) that give range distributions and
//! damage rates from a stress PSD. Pure functions; stresses in MPa, time in seconds.

pub mod assess;
pub mod extremes;
pub mod level_crossing;
pub mod lifetime;
pub mod rainflow;
pub mod sn;
pub mod spectral;
