//! OpenFAST's rotor files as text: the AeroDyn v15 blade file (`NumBlNds` and its table, the
//! columns found by name: `BlSpn`, `BlTwist`, `BlChord`, `BlAFID`) and AirfoilInfo v1 polar
//! files (the first table of `NumTabs`, as AeroDyn's `AFTabMod` 1: `NumAlf` rows of α, c_l, c_d
//! in the default columns 1–3, and where `InclUAdata` is true the unsteady coefficients its
//! steady limit uses: `alpha0`, `C_nalpha`, `Cd0`, `UACutout`, `UACutout_delta`). Errors name
//! the file's 1-based line.

use super::polar::UnsteadyCoefficients;

pub use super::error::FileError;

fn err<T>(line: usize, message: impl Into<String>) -> Result<T, FileError> {
    Err(FileError {
        line,
        message: message.into(),
    })
}

/// One row of a blade file.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeNode {
    /// `BlSpn`: along the blade from its root, m.
    pub span_m: f64,
    /// `BlTwist`, degrees.
    pub twist_deg: f64,
    /// `BlChord`, m.
    pub chord_m: f64,
    /// `BlAFID`: the 1-based airfoil index.
    pub airfoil_id: usize,
    /// The node's line in the file.
    pub line: usize,
}

/// An airfoil file's first table and its unsteady coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct AirfoilFile {
    pub alpha_deg: Vec<f64>,
    pub cl: Vec<f64>,
    pub cd: Vec<f64>,
    /// Where `InclUAdata` is true.
    pub unsteady: Option<UnsteadyCoefficients>,
}

/// The most nodes of a blade and rows of a polar table.
pub const MAX_ROWS: usize = 2_000;

/// The value of the first `value  Name  …` line named `name` at or after line index `from`.
fn keyed(lines: &[&str], name: &str, from: usize) -> Option<(usize, String)> {
    lines.iter().enumerate().skip(from).find_map(|(i, l)| {
        let mut t = l.split_whitespace();
        let value = t.next()?;
        (t.next()?.eq_ignore_ascii_case(name)).then(|| (i + 1, value.to_string()))
    })
}

fn number(line: usize, name: &str, text: &str) -> Result<f64, FileError> {
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .map_or_else(
            || err(line, format!("{name} must be a number, got '{text}'")),
            Ok,
        )
}

fn count(line: usize, name: &str, text: &str) -> Result<usize, FileError> {
    match text.parse::<usize>() {
        Ok(n) if (2..=MAX_ROWS).contains(&n) => Ok(n),
        Ok(n) => err(line, format!("{name} = {n}: 2 to {MAX_ROWS} rows")),
        Err(_) => err(line, format!("{name} must be a whole number, got '{text}'")),
    }
}

/// The numbers of a table row, `want` of them at least.
fn row(lines: &[&str], index: usize, want: usize, what: &str) -> Result<Vec<f64>, FileError> {
    let line = index + 1;
    let Some(text) = lines.get(index) else {
        return err(line, format!("the file ends before {what}"));
    };
    let values: Result<Vec<f64>, FileError> = text
        .split_whitespace()
        .map(|t| number(line, what, t))
        .collect();
    let values = values?;
    if values.len() < want {
        return err(
            line,
            format!("{what}: {want} numbers expected, {} found", values.len()),
        );
    }
    Ok(values)
}

/// Parses an AeroDyn v15 blade file.
pub fn parse_aerodyn_blade(text: &str) -> Result<Vec<BladeNode>, FileError> {
    let lines: Vec<&str> = text.lines().collect();
    let (n_line, n_text) = keyed(&lines, "NumBlNds", 0).ok_or_else(|| FileError {
        line: 1,
        message: "no NumBlNds line: not an AeroDyn v15 blade file".into(),
    })?;
    let n = count(n_line, "NumBlNds", &n_text)?;
    // The column names on the line after NumBlNds, the units on the next, then the rows.
    let header_line = n_line + 1;
    let names: Vec<String> = lines
        .get(n_line)
        .map(|l| {
            l.split_whitespace()
                .map(|s| s.to_ascii_lowercase())
                .collect()
        })
        .unwrap_or_default();
    let column = |name: &str| {
        names
            .iter()
            .position(|c| c == &name.to_ascii_lowercase())
            .ok_or_else(|| FileError {
                line: header_line,
                message: format!("no {name} column in the header {:?}", names.join(" ")),
            })
    };
    let (span, twist, chord, afid) = (
        column("BlSpn")?,
        column("BlTwist")?,
        column("BlChord")?,
        column("BlAFID")?,
    );
    let width = names.len();
    let mut nodes = Vec::with_capacity(n);
    for k in 0..n {
        let index = n_line + 2 + k;
        let r = row(
            &lines,
            index,
            width,
            &format!("blade node {} of {n}", k + 1),
        )?;
        let line = index + 1;
        let id = r[afid];
        if !(id >= 1.0 && id.fract() == 0.0) {
            return err(
                line,
                format!("BlAFID must be a whole number from 1, got {id}"),
            );
        }
        nodes.push(BladeNode {
            span_m: r[span],
            twist_deg: r[twist],
            chord_m: r[chord],
            airfoil_id: id as usize,
            line,
        });
    }
    for (k, node) in nodes.iter().enumerate() {
        if node.chord_m <= 0.0 {
            return err(
                node.line,
                format!("BlChord must be positive, got {}", node.chord_m),
            );
        }
        if node.span_m < 0.0 {
            return err(
                node.line,
                format!("BlSpn must not be negative, got {}", node.span_m),
            );
        }
        if k > 0 && node.span_m <= nodes[k - 1].span_m {
            return err(
                node.line,
                format!(
                    "BlSpn must increase: {} after {}",
                    node.span_m,
                    nodes[k - 1].span_m
                ),
            );
        }
    }
    Ok(nodes)
}

/// A `True`/`False` flag.
fn flag(line: usize, name: &str, text: &str) -> Result<bool, FileError> {
    match text.trim_matches('"').to_ascii_lowercase().as_str() {
        "true" | "t" => Ok(true),
        "false" | "f" => Ok(false),
        other => err(line, format!("{name} must be True or False, got '{other}'")),
    }
}

/// Parses an AirfoilInfo v1 file.
pub fn parse_airfoil(text: &str) -> Result<AirfoilFile, FileError> {
    let lines: Vec<&str> = text.lines().collect();
    let (n_line, n_text) = keyed(&lines, "NumAlf", 0).ok_or_else(|| FileError {
        line: 1,
        message: "no NumAlf line: not an AirfoilInfo file".into(),
    })?;
    let n = count(n_line, "NumAlf", &n_text)?;
    // The table's rows: the next n lines that are not comments.
    let mut alpha = Vec::with_capacity(n);
    let (mut cl, mut cd) = (Vec::with_capacity(n), Vec::with_capacity(n));
    let mut index = n_line;
    while alpha.len() < n {
        let Some(text) = lines.get(index) else {
            return err(
                index + 1,
                format!("the file ends after {} of NumAlf = {n} rows", alpha.len()),
            );
        };
        let t = text.trim();
        if t.is_empty() || t.starts_with('!') {
            index += 1;
            continue;
        }
        let r = row(
            &lines,
            index,
            3,
            &format!("table row {} of {n}", alpha.len() + 1),
        )?;
        let line = index + 1;
        if let Some(&last) = alpha.last() {
            if r[0] <= last {
                return err(
                    line,
                    format!("the angles must increase: {} after {last}", r[0]),
                );
            }
        }
        if r[2] < 0.0 {
            return err(line, format!("the drag must not be negative, got {}", r[2]));
        }
        alpha.push(r[0]);
        cl.push(r[1]);
        cd.push(r[2]);
        index += 1;
    }
    let before = &lines[..n_line];
    let unsteady = match keyed(before, "InclUAdata", 0) {
        Some((line, text)) if flag(line, "InclUAdata", &text)? => {
            let value = |name: &str, default: Option<f64>| -> Result<f64, FileError> {
                match keyed(before, name, 0) {
                    Some((line, text))
                        if text.trim_matches('"').eq_ignore_ascii_case("default") =>
                    {
                        default.map_or_else(
                            || {
                                err(
                                    line,
                                    format!(
                                        "{name} \"DEFAULT\" (AeroDyn computes it from the table): \
                                         give its value"
                                    ),
                                )
                            },
                            Ok,
                        )
                    }
                    Some((line, text)) => number(line, name, &text),
                    None => default.map_or_else(
                        || err(n_line, format!("InclUAdata is True but {name} is missing")),
                        Ok,
                    ),
                }
            };
            Some(UnsteadyCoefficients {
                alpha0_rad: value("alpha0", None)?.to_radians(),
                normal_slope_per_rad: value("C_nalpha", None)?,
                cd0: value("Cd0", None)?,
                cutout_rad: value("UACutout", Some(45.0))?.to_radians(),
                cutout_delta_rad: value("UACutout_delta", Some(5.0))?.to_radians(),
            })
        }
        _ => None,
    };
    Ok(AirfoilFile {
        alpha_deg: alpha,
        cl,
        cd,
        unsteady,
    })
}

/// Where the rotor sits and how its blade is swept: what the blade and airfoil files leave out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorLayout {
    pub blades: usize,
    pub hub_radius_m: f64,
    pub tip_radius_m: f64,
    pub precone_rad: f64,
    pub shaft_tilt_rad: f64,
    pub hub_height_m: f64,
    pub drag_in_induction: bool,
}

/// A rotor from a blade file's nodes and its airfoils, named, in `BlAFID` order: stations at
/// r = hub radius + `BlSpn`, the unsteady coefficients where the files give them.
pub fn build_rotor(
    layout: &RotorLayout,
    nodes: &[BladeNode],
    airfoils: &[(String, AirfoilFile)],
) -> Result<super::geometry::Rotor, super::error::RotorError> {
    use super::geometry::{Rotor, Station};
    use super::polar::{AirfoilAerodynamics, Polar};
    let polars = airfoils
        .iter()
        .map(|(name, a)| {
            let p = Polar::new(name, &a.alpha_deg, &a.cl, &a.cd)?;
            match a.unsteady {
                Some(u) => p.with_unsteady(u),
                None => Ok(p),
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let rotor = Rotor {
        blades: layout.blades,
        hub_radius_m: layout.hub_radius_m,
        tip_radius_m: layout.tip_radius_m,
        precone_rad: layout.precone_rad,
        shaft_tilt_rad: layout.shaft_tilt_rad,
        hub_height_m: layout.hub_height_m,
        stations: nodes
            .iter()
            .map(|n| Station {
                r_m: layout.hub_radius_m + n.span_m,
                chord_m: n.chord_m,
                twist_rad: n.twist_deg.to_radians(),
                airfoil: n.airfoil_id - 1,
            })
            .collect(),
        polars,
        drag_in_induction: layout.drag_in_induction,
        airfoil_aerodynamics: AirfoilAerodynamics::BeddoesLeishmanSteady,
        performance: None,
    };
    rotor.check()?;
    Ok(rotor)
}

/// A rotor by its performance table (no stations or polars).
pub fn table_rotor(
    layout: &RotorLayout,
    table: super::table::PerformanceTable,
) -> super::geometry::Rotor {
    use super::polar::AirfoilAerodynamics;
    super::geometry::Rotor {
        blades: layout.blades,
        hub_radius_m: layout.hub_radius_m,
        tip_radius_m: layout.tip_radius_m,
        precone_rad: layout.precone_rad,
        shaft_tilt_rad: layout.shaft_tilt_rad,
        hub_height_m: layout.hub_height_m,
        stations: Vec::new(),
        polars: Vec::new(),
        drag_in_induction: layout.drag_in_induction,
        airfoil_aerodynamics: AirfoilAerodynamics::Static,
        performance: Some(table),
    }
}
