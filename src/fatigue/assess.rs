//! A section's fatigue by every counting route it has (FATIGUE.md §2–3): the spectral methods
//! from the stress PSD's moments, rainflow from a stress record, level crossing from tabulated
//! up-crossing rates. Damage uses the S–N curve on ranges times SCF and the thickness factor;
//! the damage-equivalent range (DEL) is of the nominal range, at the 1 Hz convention (N_eq = T
//! cycles in a record of T seconds), so DEL^m is the range-moment rate Σ n S^m / T.

use serde::Serialize;
use utoipa::ToSchema;

use super::level_crossing::{self, CrossingRates};
use super::rainflow::Cycle;
use super::sn::{thickness_factor, SnCurve};
use super::spectral::{self, Method, Moments};

/// Hours in a year (365.25 days).
pub const HOURS_PER_YEAR: f64 = 8766.0;

/// How damage and DEL are computed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FatigueSettings {
    pub curve: SnCurve,
    /// Stress concentration factor on the nominal range.
    pub scf: f64,
    /// DNV-RP-C203 thickness exponent k, or `None` for no thickness correction.
    pub thickness_exponent: Option<f64>,
    /// m of the DEL.
    pub wohler_exponent: f64,
    /// N_eq of the lifetime DEL.
    pub reference_cycles: f64,
}

impl FatigueSettings {
    /// SCF × (t/t_ref)^k: the factor on the nominal range that the S–N curve sees.
    pub fn damage_factor(&self, thickness_m: f64) -> f64 {
        self.scf
            * self
                .thickness_exponent
                .map_or(1.0, |k| thickness_factor(thickness_m, k))
    }
}

/// One number per counting method; absent where the route has no such method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, ToSchema)]
pub struct MethodValues {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub narrow_band: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dirlik: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tovo_benasciutti: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rainflow: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_crossing: Option<f64>,
}

impl MethodValues {
    /// The methods present, by name.
    pub fn entries(&self) -> Vec<(&'static str, f64)> {
        [
            ("narrow_band", self.narrow_band),
            ("dirlik", self.dirlik),
            ("tovo_benasciutti", self.tovo_benasciutti),
            ("rainflow", self.rainflow),
            ("level_crossing", self.level_crossing),
        ]
        .into_iter()
        .filter_map(|(k, v)| v.map(|v| (k, v)))
        .collect()
    }

    /// `f` applied method by method to the values of `self` and `other`.
    fn zip(&self, other: &Self, f: impl Fn(Option<f64>, Option<f64>) -> Option<f64>) -> Self {
        Self {
            narrow_band: f(self.narrow_band, other.narrow_band),
            dirlik: f(self.dirlik, other.dirlik),
            tovo_benasciutti: f(self.tovo_benasciutti, other.tovo_benasciutti),
            rainflow: f(self.rainflow, other.rainflow),
            level_crossing: f(self.level_crossing, other.level_crossing),
        }
    }

    /// `f` applied to every present value (a value `f` maps to `None` is dropped).
    pub fn map(&self, f: impl Fn(f64) -> Option<f64>) -> Self {
        self.zip(self, |x, _| x.and_then(&f))
    }

    /// Element-wise a·x + y over the methods present in both (`first`: a·x alone).
    pub fn axpy(a: f64, x: &Self, y: &Self, first: bool) -> Self {
        x.zip(y, |xv, yv| match (xv, yv, first) {
            (Some(x), _, true) => Some(a * x),
            (Some(x), Some(y), false) => Some(a * x + y),
            _ => None,
        })
    }

    /// x / y per method present in both (absent where y is 0).
    pub fn ratio(x: &Self, y: &Self) -> Self {
        x.zip(y, |a, b| match (a, b) {
            (Some(a), Some(b)) if b != 0.0 => Some(a / b),
            _ => None,
        })
    }

    fn set(&mut self, method: &str, value: f64) {
        let slot = match method {
            "narrow_band" => &mut self.narrow_band,
            "dirlik" => &mut self.dirlik,
            "tovo_benasciutti" => &mut self.tovo_benasciutti,
            "rainflow" => &mut self.rainflow,
            _ => &mut self.level_crossing,
        };
        *slot = Some(value);
    }
}

/// Range densities per cycle (1/MPa), one array per method present.
#[derive(Debug, Clone, Default, PartialEq, Serialize, ToSchema)]
pub struct MethodDensities {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub narrow_band: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dirlik: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tovo_benasciutti: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rainflow: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub level_crossing: Option<Vec<f64>>,
}

/// The distribution of counted ranges (nominal stress).
#[derive(Debug, Clone, Default, PartialEq, Serialize, ToSchema)]
pub struct RangePdf {
    pub range_mpa: Vec<f64>,
    pub density: MethodDensities,
}

/// A section's fatigue by every method of its route.
#[derive(Debug, Clone, Default, PartialEq, Serialize, ToSchema)]
pub struct SectionFatigue {
    /// α₂ = λ₂/√(λ₀λ₄) of the stress (1: narrow band); absent where the route has no λ₄ (the
    /// PDE's joint PDF of displacement and velocity).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub irregularity_factor: Option<f64>,
    pub zero_upcrossing_rate_hz: f64,
    pub cycles_per_hour: MethodValues,
    /// Palmgren–Miner damage in one hour of this load case.
    pub damage_per_hour: MethodValues,
    /// 1 / (damage per hour × 8766 h): years to failure in this load case alone (absent where
    /// no damage is done).
    pub life_years: MethodValues,
    /// Damage-equivalent range of the nominal stress, 1 Hz convention, Wöhler exponent
    /// `wohler_exponent` of the settings.
    pub del_mpa: MethodValues,
    pub range_pdf: RangePdf,
}

/// Points of a range PDF.
pub const RANGE_POINTS: usize = 101;

/// Ranges 0 … `max_mpa`, [`RANGE_POINTS`] of them.
pub fn range_axis(max_mpa: f64) -> Vec<f64> {
    let max = if max_mpa > 0.0 && max_mpa.is_finite() {
        max_mpa
    } else {
        1.0
    };
    (0..RANGE_POINTS)
        .map(|i| max * i as f64 / (RANGE_POINTS - 1) as f64)
        .collect()
}

impl SectionFatigue {
    /// An empty assessment on `range_mpa` with the stress' bandwidth figures.
    pub fn new(
        irregularity_factor: Option<f64>,
        zero_upcrossing_rate_hz: f64,
        range_mpa: Vec<f64>,
    ) -> Self {
        Self {
            irregularity_factor,
            zero_upcrossing_rate_hz,
            range_pdf: RangePdf {
                range_mpa,
                density: MethodDensities::default(),
            },
            ..Self::default()
        }
    }

    /// From the spectral moments of the nominal stress: narrow-band, Dirlik and TB (range PDFs
    /// only `with_pdfs`).
    pub fn spectral(
        m: &Moments,
        settings: &FatigueSettings,
        thickness_m: f64,
        with_pdfs: bool,
    ) -> Self {
        let sd = m.l0.sqrt();
        let mut out = Self::new(
            Some(finite_or_zero(m.alpha2())),
            finite_or_zero(m.zero_upcrossing_rate_hz()),
            range_axis(10.0 * sd),
        );
        let factor = settings.damage_factor(thickness_m);
        for (name, method) in [
            ("narrow_band", Method::NarrowBand),
            ("dirlik", Method::Dirlik),
            ("tovo_benasciutti", Method::TovoBenasciutti),
        ] {
            if !(sd > 0.0 && sd.is_finite()) {
                // No stress: no cycles, no damage, for every method alike.
                out.record(name, 0.0, 0.0, 0.0, settings, Vec::new());
                continue;
            }
            let r = spectral::rates(method, m, &settings.curve, factor, settings.wohler_exponent);
            let (cycles, damage, moment) = (r.cycles_hz, r.damage_per_s, r.range_moment_per_s);
            let shape = spectral::RangeDensity::new(method, m);
            let density = if with_pdfs {
                out.range_pdf
                    .range_mpa
                    .iter()
                    .map(|s| shape.at(*s) / cycles)
                    .collect()
            } else {
                Vec::new()
            };
            out.record(name, cycles, damage, moment, settings, density);
        }
        out
    }

    /// Adds rainflow counts of a record of `duration_s` seconds.
    pub fn add_rainflow(
        &mut self,
        cycles: &[Cycle],
        duration_s: f64,
        settings: &FatigueSettings,
        thickness_m: f64,
    ) {
        let factor = settings.damage_factor(thickness_m);
        let m = settings.wohler_exponent;
        let (mut n, mut damage, mut moment) = (0.0, 0.0, 0.0);
        for c in cycles {
            n += c.count;
            damage += c.count * settings.curve.damage(c.range * factor);
            moment += c.count * c.range.powf(m);
        }
        let axis = &self.range_pdf.range_mpa;
        let h = axis.get(1).map_or(1.0, |a| a - axis[0]);
        let mut density = vec![0.0; axis.len()];
        for c in cycles {
            let k = (c.range / h).round() as usize;
            if let Some(d) = density.get_mut(k) {
                *d += c.count;
            }
        }
        // The first bin is half as wide (ranges ≥ 0).
        let norm = |k: usize| if k == 0 { 0.5 * h } else { h } * n.max(f64::MIN_POSITIVE);
        let density = density
            .iter()
            .enumerate()
            .map(|(k, d)| d / norm(k))
            .collect();
        self.record(
            "rainflow",
            n / duration_s,
            damage / duration_s,
            moment / duration_s,
            settings,
            density,
        );
    }

    /// Adds the level-crossing count from up-crossing rates of a response of which the nominal
    /// stress is `stress_per_unit` × (x − `mean`).
    pub fn add_level_crossing(
        &mut self,
        rates: &CrossingRates,
        mean: f64,
        stress_per_unit: f64,
        settings: &FatigueSettings,
        thickness_m: f64,
    ) {
        let factor = settings.damage_factor(thickness_m);
        let cycles = rates.at(mean);
        let damage =
            level_crossing::damage_rate(rates, mean, stress_per_unit * factor, &settings.curve);
        let moment = level_crossing::range_moment_rate(
            rates,
            mean,
            stress_per_unit,
            settings.wohler_exponent,
        );
        let density =
            level_crossing::range_density(rates, mean, stress_per_unit, &self.range_pdf.range_mpa);
        self.record("level_crossing", cycles, damage, moment, settings, density);
    }

    fn record(
        &mut self,
        name: &str,
        cycles_per_s: f64,
        damage_per_s: f64,
        moment_per_s: f64,
        settings: &FatigueSettings,
        density: Vec<f64>,
    ) {
        let damage_per_hour = 3600.0 * damage_per_s;
        self.cycles_per_hour.set(name, 3600.0 * cycles_per_s);
        self.damage_per_hour.set(name, damage_per_hour);
        if damage_per_hour > 0.0 {
            self.life_years
                .set(name, 1.0 / (damage_per_hour * HOURS_PER_YEAR));
        }
        self.del_mpa.set(
            name,
            moment_per_s.max(0.0).powf(1.0 / settings.wohler_exponent),
        );
        let d = &mut self.range_pdf.density;
        let slot = match name {
            "narrow_band" => &mut d.narrow_band,
            "dirlik" => &mut d.dirlik,
            "tovo_benasciutti" => &mut d.tovo_benasciutti,
            "rainflow" => &mut d.rainflow,
            _ => &mut d.level_crossing,
        };
        *slot = Some(density);
    }
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        0.0
    }
}
