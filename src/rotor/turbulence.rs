//! The turbulence a rotor's thrust sees: the longitudinal wind averaged over the rotor disk
//! (uniformly over its area, as RAFT's `IECKaimal` does) and sampled by the rotating blades.
//!
//! IEC 61400-1 ed. 3's coherence between two points a distance d apart is
//! Coh(d, f) = exp(−12 √((f d / V)² + (0.12 d / L_c)²)) = exp(−b(f) d), b = 12 √((f/V)² +
//! (0.12/L_c)²), L_c = 8.1 Λ (Λ = 0.7 min(z_hub, 60 m)). Write the wind on the disk in azimuth
//! modes, u(r, ψ, t) = Σ_k u_k(r, t) e^{ikψ}: a blade at azimuth Ωt + 2πb/B sees every mode
//! shifted by kΩ, and the sum over B equally spaced blades keeps the modes k ∈ BZ. The thrust's
//! effective wind, the mean over blades and over the disk's area, then has the one-sided spectrum
//!
//! S_eff(f) = Σ_{k ∈ BZ} C_|k|(b(|f − k f_Ω|)) S(|f − k f_Ω|),
//!
//! with C_k(b) = E[e^{−b d} cos kΔψ] over two points drawn uniformly on the disk (d their
//! distance, Δψ the angle between them seen from the centre). C_0 is the disk average of the
//! coherence (k = 0 alone: the disk-averaged spectrum without rotational sampling); the others
//! put the turbulence's low-frequency energy at the multiples of the blade-passing frequency
//! B f_Ω (3P, 6P, …). The expectation is a Laplace transform in d, C_k(b) = ∫₀^{2R} q_k(d)
//! e^{−bd} dd, of a kernel q_k(d) = p(d) E[cos kΔψ | d] that depends on the disk alone (p(d) is
//! the distance's density, q_0 = p): tabulated once on the unit disk by Gauss–Legendre over the
//! first point's radius and the direction to the second, the transform then exact on the
//! table's piecewise-linear interpolant.
//!
//! Why uniform over the area: below rated the thrust's sensitivity to a local wind change per
//! unit area is close to uniform over the outer blade, where most of the area is (momentum
//! theory: 4a(1 − a)ρV per unit area with a near its design value), and it keeps the average a
//! property of the disk alone, comparable with RAFT and checkable in closed form.

use std::f64::consts::PI;
use std::sync::OnceLock;

use crate::model::quadrature::GAUSS_LEGENDRE_8;

/// The azimuth harmonics tabulated: k = 0, B, 2B, … up to this.
pub const MAX_HARMONIC: usize = 24;

/// IEC 61400-1 ed. 3's coherence decay b(f) = 12 √((f/V)² + (0.12/L_c)²), 1/m.
pub fn coherence_decay_per_m(frequency_hz: f64, mean_wind_m_per_s: f64, length_m: f64) -> f64 {
    12.0 * ((frequency_hz / mean_wind_m_per_s).powi(2) + (0.12 / length_m).powi(2)).sqrt()
}

/// The density of the distance between two points drawn uniformly on the unit disk, for
/// 0 ≤ x ≤ 2: (4x/π)(acos(x/2) − (x/2)√(1 − x²/4)).
pub fn disk_distance_density(x: f64) -> f64 {
    if !(0.0..=2.0).contains(&x) {
        return 0.0;
    }
    let h = 0.5 * x;
    4.0 * x / PI * (h.acos() - h * (1.0 - h * h).max(0.0).sqrt())
}

/// The kernels q_k on the unit disk at the table's distances.
struct Kernels {
    x: Vec<f64>,
    /// `q[m][i]`: harmonic m (k = m), distance x[i].
    q: Vec<Vec<f64>>,
}

/// ∫ over [a, b] split in `n` equal pieces, eight Gauss–Legendre points on each: the nodes and
/// weights.
fn gauss_nodes(a: f64, b: f64, n: usize) -> impl Iterator<Item = (f64, f64)> {
    let h = (b - a) / n as f64;
    (0..n).flat_map(move |i| {
        let mid = a + (i as f64 + 0.5) * h;
        GAUSS_LEGENDRE_8
            .iter()
            .map(move |&(t, w)| (mid + 0.5 * h * t, 0.5 * h * w))
    })
}

/// q_k(x) for k = 0..=MAX_HARMONIC on the unit disk: the first point at radius r (density 2r
/// dr), the second at distance x in direction β (the area element x dx dβ over the disk's area
/// π), inside the disk where cos β ≤ (1 − r² − x²)/(2rx); cos kΔψ by the Chebyshev recurrence.
fn kernel_at(x: f64) -> Vec<f64> {
    let mut out = vec![0.0; MAX_HARMONIC + 1];
    if x <= 0.0 || x >= 2.0 {
        return out;
    }
    // The radii where the second point's circle leaves the disk: [0, 1 − x] whole, beyond it
    // an arc (x < 1); for x ≥ 1 only r ≥ x − 1 reaches the disk.
    let mut nodes: Vec<(f64, f64)> = if x < 1.0 {
        gauss_nodes(0.0, 1.0 - x, 4).collect()
    } else {
        Vec::new()
    };
    // Where the arc begins (r = |1 − x|) its length grows as √(r − a): r = a + (1 − a)t²
    // makes the integrand smooth in t.
    let a = (x - 1.0).abs();
    nodes.extend(
        gauss_nodes(0.0, 1.0, 10).map(|(t, w)| (a + (1.0 - a) * t * t, w * 2.0 * (1.0 - a) * t)),
    );
    let mut cos_k = vec![0.0; MAX_HARMONIC + 1];
    for (r, wr) in nodes {
        let c = (1.0 - r * r - x * x) / (2.0 * r * x);
        if c <= -1.0 {
            continue;
        }
        let from = c.min(1.0).acos();
        // The arc [from, 2π − from] is symmetric about β = π: twice [from, π].
        for (beta, wb) in gauss_nodes(from, PI, 6) {
            let (sb, cb) = beta.sin_cos();
            let (dy, dx) = (x * sb, r + x * cb);
            let d = dy.hypot(dx);
            let c1 = if d > 0.0 { dx / d } else { 1.0 };
            cos_k[0] = 1.0;
            if MAX_HARMONIC > 0 {
                cos_k[1] = c1;
            }
            for k in 2..=MAX_HARMONIC {
                cos_k[k] = 2.0 * c1 * cos_k[k - 1] - cos_k[k - 2];
            }
            let w = 2.0 * r * wr * 2.0 * wb;
            for (o, ck) in out.iter_mut().zip(&cos_k) {
                *o += w * ck;
            }
        }
    }
    for o in &mut out {
        *o *= x / PI;
    }
    out
}

/// The table's uniform steps beyond its geometric start (the transform is exact on the
/// piecewise-linear interpolant: a trapezoid error of h²/12 · |q′| ≈ 2e-6 at b = 0).
const UNIFORM: usize = 480;

fn kernels() -> &'static Kernels {
    static TABLE: OnceLock<Kernels> = OnceLock::new();
    TABLE.get_or_init(|| {
        // Geometric near 0 (the transform at large b reads only small distances), uniform
        // beyond.
        // Steps of 5 % of the distance until they reach the uniform part's.
        let mut x = vec![1e-4];
        while 0.05 * x[x.len() - 1] < 2.0 / UNIFORM as f64 {
            x.push(1.05 * x[x.len() - 1]);
        }
        let start = *x.last().unwrap();
        x.extend((1..=UNIFORM).map(|i| start + (2.0 - start) * i as f64 / UNIFORM as f64));
        x.insert(0, 0.0);
        let rows: Vec<Vec<f64>> = x.iter().map(|&xi| kernel_at(xi)).collect();
        let q = (0..=MAX_HARMONIC)
            .map(|m| rows.iter().map(|row| row[m]).collect())
            .collect();
        Kernels { x, q }
    })
}

/// ∫ g(x) e^{−βx} dx over [a, b] for g linear from ga to gb, exactly.
fn linear_laplace(a: f64, b: f64, ga: f64, gb: f64, beta: f64) -> f64 {
    let h = b - a;
    let t = beta * h;
    if t < 1e-4 {
        // Series in t: avoids the cancellation of the closed form.
        let e = (-beta * a).exp();
        return e * h * (ga * (0.5 - t / 6.0 + t * t / 24.0) + gb * (0.5 - t / 3.0 + t * t / 8.0));
    }
    let (ea, eb) = ((-beta * a).exp(), (-beta * b).exp());
    // ∫0^h (ga + (gb − ga) s/h) e^{−β(a+s)} ds.
    let i0 = (ea - eb) / beta;
    let i1 = (ea - eb * (1.0 + t)) / (beta * beta);
    ga * i0 + (gb - ga) / h * i1
}

/// C_k(b) on a disk of radius `radius_m`: E[e^{−b d} cos kΔψ] for two points uniform on it.
pub fn disk_coherence(harmonic: usize, decay_per_m: f64, radius_m: f64) -> f64 {
    if harmonic > MAX_HARMONIC {
        return 0.0;
    }
    let k = kernels();
    let beta = decay_per_m * radius_m;
    let q = &k.q[harmonic];
    (1..k.x.len())
        .map(|i| linear_laplace(k.x[i - 1], k.x[i], q[i - 1], q[i], beta))
        .sum()
}

/// C_k(β) tabulated on the unit disk against ln β (β = bR) for interpolation: [`TABLE_BETA_MIN`]
/// to [`TABLE_BETA_MAX`], [`TABLE_PER_DECADE`] points a decade, each the exact transform.
struct CoherenceTable {
    /// `g[m][i]`: C_m(β_i)·(1 + β_i)², smooth and of order one across the range (C_k falls as
    /// 2/β² at large β).
    g: Vec<Vec<f64>>,
    /// The β range whose four Catmull–Rom neighbours lie in the table (computed once: two
    /// `powf` a lookup were a fifth of its cost).
    lo: f64,
    hi: f64,
}

const TABLE_BETA_MIN: f64 = 1e-3;
const TABLE_BETA_MAX: f64 = 1e5;
const TABLE_PER_DECADE: usize = 40;

fn coherence_table() -> &'static CoherenceTable {
    static TABLE: OnceLock<CoherenceTable> = OnceLock::new();
    TABLE.get_or_init(|| {
        let decades = (TABLE_BETA_MAX / TABLE_BETA_MIN).log10();
        let n = (decades * TABLE_PER_DECADE as f64).round() as usize + 1;
        let g = (0..=MAX_HARMONIC)
            .map(|m| {
                (0..n)
                    .map(|i| {
                        let beta = table_beta(i);
                        disk_coherence(m, beta, 1.0) * (1.0 + beta).powi(2)
                    })
                    .collect()
            })
            .collect();
        CoherenceTable {
            g,
            lo: TABLE_BETA_MIN * 10f64.powf(1.0 / TABLE_PER_DECADE as f64),
            hi: TABLE_BETA_MAX / 10f64.powf(2.0 / TABLE_PER_DECADE as f64),
        }
    })
}

fn table_beta(i: usize) -> f64 {
    TABLE_BETA_MIN * 10f64.powf(i as f64 / TABLE_PER_DECADE as f64)
}

/// C_k(b) on a disk of radius `radius_m` from the table: cubic (Catmull–Rom) in ln β between
/// its points, the exact transform outside its range; within 5e-6 of [`disk_coherence`]
/// relative to C_0 (checked in the tests).
pub fn disk_coherence_interpolated(harmonic: usize, decay_per_m: f64, radius_m: f64) -> f64 {
    let beta = decay_per_m * radius_m;
    if harmonic > MAX_HARMONIC {
        return 0.0;
    }
    let table = coherence_table();
    if !(beta > table.lo && beta < table.hi) {
        return disk_coherence(harmonic, decay_per_m, radius_m);
    }
    let g = &table.g[harmonic];
    let x = (beta / TABLE_BETA_MIN).log10() * TABLE_PER_DECADE as f64;
    let i = x.floor() as usize;
    let t = x - i as f64;
    let (p0, p1, p2, p3) = (g[i - 1], g[i], g[i + 1], g[i + 2]);
    let value = p1
        + 0.5
            * t
            * (p2 - p0
                + t * (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3 + t * (3.0 * (p1 - p2) + p3 - p0)));
    value / (1.0 + beta).powi(2)
}

/// The rotor-effective wind's spectrum: a rotor of radius R with B blades at speed Ω in a wind
/// of mean V with IEC coherence length L_c.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorWind {
    pub radius_m: f64,
    pub blades: usize,
    pub rotor_speed_rad_per_s: f64,
    pub mean_wind_m_per_s: f64,
    pub coherence_length_m: f64,
    /// The blade-passing harmonics kept (k = B, 2B, … this many); 0: the disk average alone.
    pub harmonics: usize,
}

impl RotorWind {
    /// The one-sided spectrum of the effective wind at `frequency_hz`, given the point
    /// spectrum `point` (one-sided, same units per Hz).
    pub fn spectrum_per_hz(&self, point: impl Fn(f64) -> f64, frequency_hz: f64) -> f64 {
        let f_rot = self.rotor_speed_rad_per_s / (2.0 * PI);
        let mut total = 0.0;
        let b = self.blades.max(1) as f64;
        for m in 0..=self.harmonics {
            let k = m * self.blades.max(1);
            if k > MAX_HARMONIC {
                break;
            }
            // The modes +k and −k shift the point spectrum by ∓k f_Ω.
            let shifts: &[f64] = if m == 0 { &[0.0] } else { &[1.0, -1.0] };
            for &sign in shifts {
                let g = (frequency_hz - sign * m as f64 * b * f_rot).abs();
                let decay =
                    coherence_decay_per_m(g, self.mean_wind_m_per_s, self.coherence_length_m);
                total += disk_coherence_interpolated(k, decay, self.radius_m) * point(g);
            }
        }
        total
    }
}
