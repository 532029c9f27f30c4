//! A rotor by its performance table instead of its blade: ROSCO's `Cp_Ct_Cq` text (the pitch
//! vector in degrees, the tip-speed-ratio vector, then the power, thrust and torque
//! coefficients, one row per tip-speed ratio), interpolated bilinearly in (λ, θ) (cubically for
//! the time domain's quasi-steady loads, [`PerformanceTable::coefficients_cubic`]). Thrust
//! ½ρAV²C_t, torque ½ρAV²R C_q (C_p / λ where the file has no C_q); outside the table the edge
//! values hold, and an operating point there is reported by the study.

use super::error::FileError;

/// Cp, Ct and Cq on a (tip-speed ratio, pitch) grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PerformanceTable {
    /// Strictly increasing tip-speed ratios.
    pub tip_speed_ratio: Vec<f64>,
    /// Strictly increasing pitch angles, rad.
    pub pitch_rad: Vec<f64>,
    /// `[i][j]` at tip-speed ratio i, pitch j.
    pub power_coefficient: Vec<Vec<f64>>,
    pub thrust_coefficient: Vec<Vec<f64>>,
    pub torque_coefficient: Vec<Vec<f64>>,
}

/// A value and its partials in λ and θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub value: f64,
    pub per_tip_speed_ratio: f64,
    pub per_pitch_rad: f64,
}

/// The cell of `x` on `axis` and the fraction within it; the fraction clamped to the edge cell
/// (`inside` false) outside the axis.
fn cell(axis: &[f64], x: f64) -> (usize, f64, bool) {
    let n = axis.len();
    let j = axis.partition_point(|a| *a <= x).clamp(1, n - 1);
    let t = (x - axis[j - 1]) / (axis[j] - axis[j - 1]);
    let inside = (0.0..=1.0).contains(&t);
    (j, t.clamp(0.0, 1.0), inside)
}

/// The four nodes of `axis` around `x` (clamped onto the axis) and their cubic Lagrange
/// weights: the first node's index and the weights (two nodes, linear, on an axis of fewer
/// than four; the rest zero).
fn lagrange(axis: &[f64], x: f64) -> (usize, [f64; 4]) {
    let n = axis.len();
    let x = x.clamp(axis[0], axis[n - 1]);
    if n < 4 {
        let (j, t, _) = cell(axis, x);
        return (j - 1, [1.0 - t, t, 0.0, 0.0]);
    }
    let j = axis.partition_point(|a| *a <= x).clamp(1, n - 1);
    let start = j.saturating_sub(2).min(n - 4);
    let nodes = &axis[start..start + 4];
    let mut w = [1.0; 4];
    for (k, wk) in w.iter_mut().enumerate() {
        for (m, xm) in nodes.iter().enumerate() {
            if m != k {
                *wk *= (x - xm) / (nodes[k] - xm);
            }
        }
    }
    (start, w)
}

impl PerformanceTable {
    /// C_t and C_q at (λ, θ) by cubic Lagrange interpolation on the 4 × 4 nodes around it (the
    /// edge values held outside): its partials err by O(h³), where the bilinear ones of
    /// [`PerformanceTable::thrust`] err by O(h) — the difference that matters where a small
    /// slope is the difference of two large ones (the thrust along the steady states above
    /// rated, −16.5 kN/(m/s) at 18 m/s from ∂T/∂V = 74 kN/(m/s) and the pitch's −91: the
    /// bilinear table's is 6 % off on steps of 0.5°).
    pub fn coefficients_cubic(&self, tip_speed_ratio: f64, pitch_rad: f64) -> (f64, f64) {
        let (i0, wl) = lagrange(&self.tip_speed_ratio, tip_speed_ratio);
        let (j0, wp) = lagrange(&self.pitch_rad, pitch_rad);
        let (mut ct, mut cq) = (0.0, 0.0);
        for (a, wa) in wl.iter().enumerate() {
            if *wa == 0.0 {
                continue;
            }
            let (rt, rq) = (
                &self.thrust_coefficient[i0 + a],
                &self.torque_coefficient[i0 + a],
            );
            let (mut st, mut sq) = (0.0, 0.0);
            for (b, wb) in wp.iter().enumerate() {
                if *wb != 0.0 {
                    st += wb * rt[j0 + b];
                    sq += wb * rq[j0 + b];
                }
            }
            ct += wa * st;
            cq += wa * sq;
        }
        (ct, cq)
    }

    /// Whether (λ, θ) lies on the table.
    pub fn covers(&self, tip_speed_ratio: f64, pitch_rad: f64) -> bool {
        let (l, p) = (&self.tip_speed_ratio, &self.pitch_rad);
        tip_speed_ratio >= l[0]
            && tip_speed_ratio <= l[l.len() - 1]
            && pitch_rad >= p[0]
            && pitch_rad <= p[p.len() - 1]
    }

    fn sample(&self, grid: &[Vec<f64>], tip_speed_ratio: f64, pitch_rad: f64) -> Sample {
        let (i, u, in_l) = cell(&self.tip_speed_ratio, tip_speed_ratio);
        let (j, w, in_p) = cell(&self.pitch_rad, pitch_rad);
        let (f00, f01) = (grid[i - 1][j - 1], grid[i - 1][j]);
        let (f10, f11) = (grid[i][j - 1], grid[i][j]);
        let dl = self.tip_speed_ratio[i] - self.tip_speed_ratio[i - 1];
        let dp = self.pitch_rad[j] - self.pitch_rad[j - 1];
        Sample {
            value: (1.0 - u) * ((1.0 - w) * f00 + w * f01) + u * ((1.0 - w) * f10 + w * f11),
            per_tip_speed_ratio: if in_l {
                ((1.0 - w) * (f10 - f00) + w * (f11 - f01)) / dl
            } else {
                0.0
            },
            per_pitch_rad: if in_p {
                ((1.0 - u) * (f01 - f00) + u * (f11 - f10)) / dp
            } else {
                0.0
            },
        }
    }

    /// C_t at (λ, θ).
    pub fn thrust(&self, tip_speed_ratio: f64, pitch_rad: f64) -> Sample {
        self.sample(&self.thrust_coefficient, tip_speed_ratio, pitch_rad)
    }

    /// C_q at (λ, θ).
    pub fn torque(&self, tip_speed_ratio: f64, pitch_rad: f64) -> Sample {
        self.sample(&self.torque_coefficient, tip_speed_ratio, pitch_rad)
    }
}

/// A `#` block: its header (lower case), its line, and its rows of numbers with their lines.
type Block = (String, usize, Vec<(usize, Vec<f64>)>);

fn numbers(line_no: usize, text: &str) -> Result<Vec<f64>, FileError> {
    text.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| FileError {
                    line: line_no,
                    message: format!("'{t}' is not a number"),
                })
        })
        .collect()
}

/// Parses ROSCO's `Cp_Ct_Cq` text: `#` lines name the blocks (`Pitch angle vector`, `TSR
/// vector`, `Power coefficient`, `Thrust coefficient`, `Torque coefficient`; a `Wind speed
/// vector` is read and ignored), the numbers follow each.
pub fn parse_performance_table(text: &str) -> Result<PerformanceTable, FileError> {
    let lines: Vec<&str> = text.lines().collect();
    // Each block: its header's line and the numbers (with their lines) until the next header.
    let mut blocks: Vec<Block> = Vec::new();
    for (k, l) in lines.iter().enumerate() {
        let t = l.trim();
        if let Some(h) = t.strip_prefix('#') {
            blocks.push((h.to_ascii_lowercase(), k + 1, Vec::new()));
        } else if !t.is_empty() {
            let row = numbers(k + 1, t)?;
            match blocks.last_mut() {
                Some(b) => b.2.push((k + 1, row)),
                None => {
                    return Err(FileError {
                        line: k + 1,
                        message: "numbers before any '#' header: not a Cp_Ct_Cq file".into(),
                    })
                }
            }
        }
    }
    let find = |words: &[&str]| {
        blocks
            .iter()
            .find(|(h, _, _)| words.iter().all(|w| h.contains(w)))
    };
    let vector = |words: &[&str], name: &str| -> Result<Vec<f64>, FileError> {
        let (_, line, rows) = find(words).ok_or_else(|| FileError {
            line: 1,
            message: format!("no '# {name}' block: not a Cp_Ct_Cq file"),
        })?;
        let v: Vec<f64> = rows.iter().flat_map(|(_, r)| r.iter().copied()).collect();
        if v.len() < 2 || v.windows(2).any(|w| w[1] <= w[0]) {
            return Err(FileError {
                line: *line,
                message: format!("the {name} needs at least 2 strictly increasing values"),
            });
        }
        Ok(v)
    };
    let pitch_deg = vector(&["pitch", "vector"], "pitch angle vector")?;
    let tsr = vector(&["tsr", "vector"], "TSR vector")?;
    if tsr[0] <= 0.0 {
        return Err(FileError {
            line: find(&["tsr", "vector"]).map_or(1, |b| b.1),
            message: "tip-speed ratios must be positive".into(),
        });
    }
    let matrix = |words: &[&str], name: &str| -> Result<Option<Vec<Vec<f64>>>, FileError> {
        let Some((_, line, rows)) = find(words) else {
            return Ok(None);
        };
        if rows.len() != tsr.len() {
            return Err(FileError {
                line: *line,
                message: format!(
                    "the {name}: {} rows, one per tip-speed ratio ({}) expected",
                    rows.len(),
                    tsr.len()
                ),
            });
        }
        for (l, r) in rows {
            if r.len() != pitch_deg.len() {
                return Err(FileError {
                    line: *l,
                    message: format!(
                        "{} values, one per pitch angle ({}) expected",
                        r.len(),
                        pitch_deg.len()
                    ),
                });
            }
        }
        Ok(Some(rows.iter().map(|(_, r)| r.clone()).collect()))
    };
    let cp = matrix(&["power", "coef"], "power coefficient")?.ok_or_else(|| FileError {
        line: 1,
        message: "no '# Power coefficient' block".into(),
    })?;
    let ct = matrix(&["thrust", "coef"], "thrust coefficient")?.ok_or_else(|| FileError {
        line: 1,
        message: "no '# Thrust coefficient' block".into(),
    })?;
    let cq = match matrix(&["torque", "coef"], "torque coefficient")? {
        Some(q) => q,
        None => cp
            .iter()
            .zip(&tsr)
            .map(|(row, l)| row.iter().map(|c| c / l).collect())
            .collect(),
    };
    Ok(PerformanceTable {
        tip_speed_ratio: tsr,
        pitch_rad: pitch_deg.iter().map(|p| p.to_radians()).collect(),
        power_coefficient: cp,
        thrust_coefficient: ct,
        torque_coefficient: cq,
    })
}
