//! Globally adaptive Gauss–Kronrod (7, 15) quadrature with breakpoints and a mapped tail.
//!
//! The resonance of a ζ = 1 % mode is a peak of relative width 2ζ: the caller passes breakpoints
//! around it, and the routine bisects whichever interval has the largest error estimate
//! (QUADPACK QAGS without extrapolation) until the total estimate meets the tolerance.
//! A semi-infinite upper range [b, ∞) is integrated on t ∈ [0, 1) with x = b + t/(1 − t).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::ModelError;

const XGK: [f64; 8] = [
    0.991_455_371_120_812_6,
    0.949_107_912_342_758_5,
    0.864_864_423_359_769_1,
    0.741_531_185_599_394_4,
    0.586_087_235_467_691_1,
    0.405_845_151_377_397_2,
    0.207_784_955_007_898_5,
    0.0,
];
const WGK: [f64; 8] = [
    0.022_935_322_010_529_22,
    0.063_092_092_629_978_55,
    0.104_790_010_322_250_18,
    0.140_653_259_715_525_92,
    0.169_004_726_639_267_9,
    0.190_350_578_064_785_4,
    0.204_432_940_075_298_9,
    0.209_482_141_084_727_83,
];
/// Gauss weights of the 7-point rule at XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_7,
    0.279_705_391_489_276_7,
    0.381_830_050_505_118_9,
    0.417_959_183_673_469_4,
];

/// Gauss–Legendre nodes and weights on [−1, 1], eight points (exact for degree 15).
pub const GAUSS_LEGENDRE_8: [(f64, f64); 8] = [
    (-0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_3, 0.101_228_536_290_376_26),
];

/// ∫ f over the pieces between successive `edges` (sorted and deduplicated here), eight-point
/// Gauss–Legendre on each.
pub fn gauss_legendre_pieces(mut edges: Vec<f64>, f: impl Fn(f64) -> f64) -> f64 {
    edges.sort_by(f64::total_cmp);
    edges.dedup();
    edges
        .windows(2)
        .map(|w| {
            let (mid, half) = (0.5 * (w[0] + w[1]), 0.5 * (w[1] - w[0]));
            GAUSS_LEGENDRE_8
                .iter()
                .map(|(x, wt)| wt * half * f(mid + half * x))
                .sum::<f64>()
        })
        .sum()
}

/// Where the integration range ends.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Upper {
    /// At the last breakpoint.
    AtLastBreakpoint,
    /// At +∞, beyond the last breakpoint.
    Infinity,
}

/// Tolerances and limits of [`integrate`].
#[derive(Debug, Clone, Copy)]
pub struct QuadratureConfig {
    pub relative_tolerance: f64,
    pub absolute_tolerance: f64,
    pub max_intervals: usize,
}

impl Default for QuadratureConfig {
    fn default() -> Self {
        Self {
            relative_tolerance: 1e-10,
            absolute_tolerance: 0.0,
            max_intervals: 4000,
        }
    }
}

/// The value of an integral and its error estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Integral {
    pub value: f64,
    pub error_estimate: f64,
    pub evaluations: usize,
}

#[derive(Debug, Clone, Copy)]
struct Piece {
    a: f64,
    b: f64,
    value: f64,
    error: f64,
    tail: bool,
}

impl PartialEq for Piece {
    fn eq(&self, other: &Self) -> bool {
        self.error.total_cmp(&other.error) == Ordering::Equal
    }
}
impl Eq for Piece {}
impl PartialOrd for Piece {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Piece {
    fn cmp(&self, other: &Self) -> Ordering {
        self.error.total_cmp(&other.error)
    }
}

fn gauss_kronrod(f: &impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let fc = f(centre);
    let mut kronrod = WGK[7] * fc;
    let mut gauss = WG[3] * fc;
    for j in 0..7 {
        let dx = half * XGK[j];
        let sum = f(centre - dx) + f(centre + dx);
        kronrod += WGK[j] * sum;
        if j % 2 == 1 {
            gauss += WG[j / 2] * sum;
        }
    }
    (kronrod * half, ((kronrod - gauss) * half).abs())
}

/// Integrates `f` over the consecutive intervals of `breakpoints` (ascending, at least two, or one
/// with `Upper::Infinity`), and over [last, ∞) when `upper` is `Infinity`.
///
/// Returns `NoConvergence` when `max_intervals` is reached above the tolerance.
pub fn integrate(
    f: impl Fn(f64) -> f64,
    breakpoints: &[f64],
    upper: Upper,
    config: QuadratureConfig,
) -> Result<Integral, ModelError> {
    let last = *breakpoints
        .last()
        .ok_or_else(|| ModelError::InvalidParameter("no integration range".into()))?;
    // On the tail, x = last + t/(1 − t) and dx = dt/(1 − t)²; GK never evaluates t = 1.
    let tail_f = |t: f64| {
        let s = 1.0 - t;
        f(last + t / s) / (s * s)
    };
    let eval = |a: f64, b: f64, tail: bool| {
        let (value, error) = if tail {
            gauss_kronrod(&tail_f, a, b)
        } else {
            gauss_kronrod(&f, a, b)
        };
        Piece {
            a,
            b,
            value,
            error,
            tail,
        }
    };
    let mut heap = BinaryHeap::new();
    for w in breakpoints.windows(2) {
        if w[1] > w[0] {
            heap.push(eval(w[0], w[1], false));
        }
    }
    if upper == Upper::Infinity {
        heap.push(eval(0.0, 1.0, true));
    }
    let mut evaluations = 15 * heap.len();
    loop {
        let value: f64 = heap.iter().map(|p| p.value).sum();
        let error: f64 = heap.iter().map(|p| p.error).sum();
        let target = config
            .absolute_tolerance
            .max(config.relative_tolerance * value.abs());
        if error <= target || !error.is_finite() {
            if !value.is_finite() {
                return Err(ModelError::NoConvergence {
                    iterations: heap.len(),
                    residual: error,
                });
            }
            return Ok(Integral {
                value,
                error_estimate: error,
                evaluations,
            });
        }
        if heap.len() >= config.max_intervals {
            return Err(ModelError::NoConvergence {
                iterations: heap.len(),
                residual: error,
            });
        }
        let worst = heap.pop().expect("non-empty");
        let mid = 0.5 * (worst.a + worst.b);
        heap.push(eval(worst.a, mid, worst.tail));
        heap.push(eval(mid, worst.b, worst.tail));
        evaluations += 30;
    }
}

/// One rule on [a, b] for N integrands at once: the values and error estimates of each.
fn gauss_kronrod_many<const N: usize>(
    f: &impl Fn(f64) -> [f64; N],
    a: f64,
    b: f64,
) -> ([f64; N], [f64; N]) {
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let fc = f(centre);
    let mut kronrod = fc.map(|v| WGK[7] * v);
    let mut gauss = fc.map(|v| WG[3] * v);
    for j in 0..7 {
        let dx = half * XGK[j];
        let (lo, hi) = (f(centre - dx), f(centre + dx));
        for i in 0..N {
            let sum = lo[i] + hi[i];
            kronrod[i] += WGK[j] * sum;
            if j % 2 == 1 {
                gauss[i] += WG[j / 2] * sum;
            }
        }
    }
    let mut error = [0.0; N];
    for i in 0..N {
        error[i] = ((kronrod[i] - gauss[i]) * half).abs();
        kronrod[i] *= half;
    }
    (kronrod, error)
}

/// [`integrate`] for N integrands that share their nodes (an expensive common factor, e.g. a
/// spectrum): one subdivision serves all, bisecting the interval whose error is the largest
/// share of its integrand's tolerance, until every integral meets its own. Each integral is
/// as accurate as `integrate` would make it alone; the integrand is evaluated once per node.
pub fn integrate_many<const N: usize>(
    f: impl Fn(f64) -> [f64; N],
    breakpoints: &[f64],
    upper: Upper,
    config: QuadratureConfig,
) -> Result<[Integral; N], ModelError> {
    let last = *breakpoints
        .last()
        .ok_or_else(|| ModelError::InvalidParameter("no integration range".into()))?;
    let tail_f = |t: f64| {
        let s = 1.0 - t;
        f(last + t / s).map(|v| v / (s * s))
    };
    struct Many<const N: usize> {
        a: f64,
        b: f64,
        value: [f64; N],
        error: [f64; N],
        tail: bool,
    }
    let eval = |a: f64, b: f64, tail: bool| {
        let (value, error) = if tail {
            gauss_kronrod_many(&tail_f, a, b)
        } else {
            gauss_kronrod_many(&f, a, b)
        };
        Many {
            a,
            b,
            value,
            error,
            tail,
        }
    };
    let mut pieces = Vec::new();
    for w in breakpoints.windows(2) {
        if w[1] > w[0] {
            pieces.push(eval(w[0], w[1], false));
        }
    }
    if upper == Upper::Infinity {
        pieces.push(eval(0.0, 1.0, true));
    }
    let mut evaluations = 15 * pieces.len();
    loop {
        let mut value = [0.0; N];
        let mut error = [0.0; N];
        for p in &pieces {
            for i in 0..N {
                value[i] += p.value[i];
                error[i] += p.error[i];
            }
        }
        let target: [f64; N] = std::array::from_fn(|i| {
            config
                .absolute_tolerance
                .max(config.relative_tolerance * value[i].abs())
        });
        let done = (0..N).all(|i| error[i] <= target[i] || !error[i].is_finite());
        if done {
            if value.iter().any(|v| !v.is_finite()) {
                return Err(ModelError::NoConvergence {
                    iterations: pieces.len(),
                    residual: error.iter().fold(0.0, |m: f64, e| m.max(*e)),
                });
            }
            return Ok(std::array::from_fn(|i| Integral {
                value: value[i],
                error_estimate: error[i],
                evaluations,
            }));
        }
        if pieces.len() >= config.max_intervals {
            return Err(ModelError::NoConvergence {
                iterations: pieces.len(),
                residual: error.iter().fold(0.0, |m: f64, e| m.max(*e)),
            });
        }
        // The piece with the largest error relative to its integrand's tolerance, among the
        // integrals not yet converged.
        let share = |p: &Many<N>| {
            (0..N)
                .filter(|i| error[*i] > target[*i])
                .map(|i| {
                    if target[i] > 0.0 {
                        p.error[i] / target[i]
                    } else {
                        p.error[i]
                    }
                })
                .fold(0.0, f64::max)
        };
        let worst = (0..pieces.len())
            .max_by(|&x, &y| share(&pieces[x]).total_cmp(&share(&pieces[y])))
            .expect("non-empty");
        let p = pieces.swap_remove(worst);
        let mid = 0.5 * (p.a + p.b);
        pieces.push(eval(p.a, mid, p.tail));
        pieces.push(eval(mid, p.b, p.tail));
        evaluations += 30;
    }
}
