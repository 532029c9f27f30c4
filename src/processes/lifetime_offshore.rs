//! `lifetime` on a monopile: wind-and-wave cases (`sea_states`, a table conditional on the wind
//! speed, or `wind_and_wave_cases`, a list with shares of all time) are the climate of process
//! `offshore`; this adapter maps the lifetime's inputs onto it, the pointers of its problems
//! back, and labels the document `lifetime`.

use serde_json::{json, Map, Value};

use super::process::{Limits, Prepared, Process, ProcessError};
use crate::observe::Observer;

/// Whether `inputs` are a monopile's lifetime.
pub fn applies(inputs: &Value) -> bool {
    inputs.pointer("/structure/monopile").is_some()
        || inputs.get("sea_states").is_some()
        || inputs.get("wind_and_wave_cases").is_some()
}

/// Lifetime pointers for the climate's.
const POINTERS: [(&str, &str); 10] = [
    ("/inputs/climate/sea_states", "/inputs/sea_states"),
    ("/inputs/climate/cases", "/inputs/wind_and_wave_cases"),
    (
        "/inputs/climate/wind_distribution",
        "/inputs/wind_distribution",
    ),
    (
        "/inputs/climate/operating_range_m_per_s",
        "/inputs/operating_range_m_per_s",
    ),
    (
        "/inputs/climate/design_life_years",
        "/inputs/design_life_years",
    ),
    ("/inputs/climate/availability", "/inputs/availability"),
    ("/inputs/climate/sn_curve", "/inputs/fatigue/sn_curve"),
    ("/inputs/climate/scf", "/inputs/fatigue/scf"),
    (
        "/inputs/climate/wohler_exponent",
        "/inputs/fatigue/wohler_exponent",
    ),
    ("/inputs/climate", "/inputs"),
];

fn back(pointer: &str) -> String {
    for (from, to) in POINTERS {
        if let Some(rest) = pointer.strip_prefix(from) {
            return format!("{to}{rest}");
        }
    }
    pointer.to_string()
}

fn remap(e: ProcessError) -> ProcessError {
    e.map_pointers(back, |m| m)
}

/// The offshore inputs of a monopile lifetime, or the field that has no place there.
fn climate_inputs(inputs: &Value) -> Result<Value, ProcessError> {
    let o = inputs
        .as_object()
        .ok_or_else(|| ProcessError::field("/inputs", "must be an object"))?;
    if inputs.pointer("/structure/monopile").is_none() {
        return Err(ProcessError::field(
            "/inputs/structure",
            "wind-and-wave cases need a tower on a monopile: `structure.monopile`",
        ));
    }
    let mut climate = Map::new();
    for (key, value) in o {
        match key.as_str() {
            "structure" => {}
            "sea_states" => {
                climate.insert("sea_states".into(), value.clone());
            }
            "wind_and_wave_cases" => {
                climate.insert("cases".into(), value.clone());
            }
            "operating_range_m_per_s" | "design_life_years" | "availability" => {
                climate.insert(key.clone(), value.clone());
            }
            "wind_distribution" => {
                let mut d = value.clone();
                // A Rayleigh by IEC class: V_ave = 0.2 V_ref.
                if let Some(class) = value.pointer("/rayleigh/iec_class").and_then(Value::as_str) {
                    let mean = match class {
                        "I" => 10.0,
                        "II" => 8.5,
                        "III" => 7.5,
                        _ => {
                            return Err(ProcessError::field(
                                "/inputs/wind_distribution/rayleigh/iec_class",
                                "must be I, II or III",
                            ))
                        }
                    };
                    d = json!({"rayleigh": {"mean_m_per_s": mean}});
                }
                climate.insert("wind_distribution".into(), d);
            }
            "fatigue" => {
                let f = value
                    .as_object()
                    .ok_or_else(|| ProcessError::field("/inputs/fatigue", "must be an object"))?;
                for (k, v) in f {
                    match k.as_str() {
                        "sn_curve" | "scf" | "wohler_exponent" => {
                            climate.insert(k.clone(), v.clone());
                        }
                        _ => {
                            return Err(ProcessError::field(
                                format!("/inputs/fatigue/{k}"),
                                "not for wind-and-wave cases (DNV D or E with the thickness correction, `scf`, `wohler_exponent`)",
                            ))
                        }
                    }
                }
            }
            "method" if value == "analytic" => {}
            other => {
                return Err(ProcessError::field(
                    format!("/inputs/{other}"),
                    "not for wind-and-wave cases on a monopile (each case runs the analytic route; fatigue at the mudline and the tower base)",
                ))
            }
        }
    }
    let structure = inputs.get("structure").cloned().unwrap_or(Value::Null);
    Ok(json!({"structure": structure, "climate": climate}))
}

struct Labelled(Box<dyn Prepared>);

impl Prepared for Labelled {
    fn is_quick(&self) -> bool {
        self.0.is_quick()
    }
    fn run(&self, progress: &dyn Observer) -> Result<Value, ProcessError> {
        let mut doc = self.0.run(progress).map_err(remap)?;
        doc["process"] = json!("lifetime");
        Ok(doc)
    }
}

/// Prepares a monopile lifetime through process `offshore`'s climate.
pub fn prepare(inputs: &Value, limits: &Limits) -> Result<Box<dyn Prepared>, ProcessError> {
    let offshore = climate_inputs(inputs)?;
    let inner = super::offshore_analytic::OffshoreProcess
        .prepare(&offshore, limits)
        .map_err(remap)?;
    Ok(Box::new(Labelled(inner)))
}
