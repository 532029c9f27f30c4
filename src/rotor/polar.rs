//! An airfoil's steady lift and drag against the angle of attack, interpolated linearly (as
//! AeroDyn's default `InterpOrd` 1).

use super::error::RotorError;

/// Lift and drag coefficients on strictly increasing angles of attack.
#[derive(Debug, Clone, PartialEq)]
pub struct Polar {
    pub name: String,
    alpha_rad: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
}

impl Polar {
    /// From a table in degrees: at least two angles, strictly increasing, finite coefficients,
    /// drag not negative.
    pub fn new(name: &str, alpha_deg: &[f64], cl: &[f64], cd: &[f64]) -> Result<Self, RotorError> {
        let bad = |what: &str| Err(RotorError::Invalid(format!("airfoil {name}: {what}")));
        if alpha_deg.len() < 2 || cl.len() != alpha_deg.len() || cd.len() != alpha_deg.len() {
            return bad("needs at least two angles, each with a lift and a drag coefficient");
        }
        if let Some(k) = (1..alpha_deg.len()).find(|&k| {
            alpha_deg[k].partial_cmp(&alpha_deg[k - 1]) != Some(std::cmp::Ordering::Greater)
        }) {
            return bad(&format!(
                "the angles of attack must increase strictly (row {} after row {k})",
                k + 1
            ));
        }
        if let Some(k) = (0..cl.len()).find(|&k| {
            !(alpha_deg[k].is_finite() && cl[k].is_finite() && cd[k].is_finite() && cd[k] >= 0.0)
        }) {
            return bad(&format!(
                "row {}: coefficients must be finite and the drag not negative",
                k + 1
            ));
        }
        Ok(Self {
            name: name.to_string(),
            alpha_rad: alpha_deg.iter().map(|a| a.to_radians()).collect(),
            cl: cl.to_vec(),
            cd: cd.to_vec(),
        })
    }

    /// The angles covered, rad.
    pub fn range_rad(&self) -> (f64, f64) {
        (self.alpha_rad[0], self.alpha_rad[self.alpha_rad.len() - 1])
    }

    /// (c_l, c_d) at `alpha_rad`, or `None` outside the table.
    pub fn at(&self, alpha_rad: f64) -> Option<(f64, f64)> {
        let a = &self.alpha_rad;
        let (lo, hi) = self.range_rad();
        if !(alpha_rad >= lo - 1e-12 && alpha_rad <= hi + 1e-12) {
            return None;
        }
        let j = a.partition_point(|x| *x <= alpha_rad).clamp(1, a.len() - 1);
        let t = ((alpha_rad - a[j - 1]) / (a[j] - a[j - 1])).clamp(0.0, 1.0);
        Some((
            self.cl[j - 1] + t * (self.cl[j] - self.cl[j - 1]),
            self.cd[j - 1] + t * (self.cd[j] - self.cd[j - 1]),
        ))
    }
}
