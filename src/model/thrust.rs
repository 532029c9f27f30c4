//! Simplified rotor thrust T(V, v) = c_mean·V^α + c_fluct·V^β·v (MODEL.md §4, thesis table 7).

use serde::Serialize;

/// Parameters of one regime of the thrust model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThrustRegime {
    /// Exponent of the mean thrust in V.
    pub alpha: f64,
    /// Exponent of the fluctuation gain in V.
    pub beta: f64,
    /// Mean thrust coefficient, N/(m/s)^α.
    pub c_mean: f64,
    /// Fluctuation coefficient, N/(m/s)^(β+1).
    pub c_fluct: f64,
}

impl ThrustRegime {
    /// Mean thrust c_mean·V^α in N.
    pub fn mean_n(&self, v_ref_m_per_s: f64) -> f64 {
        self.c_mean * v_ref_m_per_s.powf(self.alpha)
    }

    /// Gain from turbulence v (m/s) to thrust fluctuation (N): c_fluct·V^β.
    pub fn gain_n_per_m_per_s(&self, v_ref_m_per_s: f64) -> f64 {
        self.c_fluct * v_ref_m_per_s.powf(self.beta)
    }
}

/// The two-regime thrust model, split at `split_m_per_s` (the regime "above" applies at and above).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ThrustModel {
    pub split_m_per_s: f64,
    pub below: ThrustRegime,
    pub above: ThrustRegime,
}

impl ThrustModel {
    /// The regime that applies at mean wind speed `v_ref_m_per_s`.
    pub fn regime(&self, v_ref_m_per_s: f64) -> ThrustRegime {
        if v_ref_m_per_s < self.split_m_per_s {
            self.below
        } else {
            self.above
        }
    }

    /// Thrust T(V, v) in N for mean wind V and turbulence v.
    pub fn thrust_n(&self, v_ref_m_per_s: f64, turbulence_m_per_s: f64) -> f64 {
        let r = self.regime(v_ref_m_per_s);
        r.mean_n(v_ref_m_per_s) + r.gain_n_per_m_per_s(v_ref_m_per_s) * turbulence_m_per_s
    }
}
