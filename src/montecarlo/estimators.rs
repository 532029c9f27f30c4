//! Estimators from samples: moments, histogram and kernel-density PDFs, joint histogram,
//! Welch PSD, autocovariance, up-crossing rates and tail probabilities with intervals.

use std::f64::consts::PI;

use crate::pde::grid::Axis;

/// Sample moments.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Moments {
    pub mean: f64,
    pub std: f64,
    pub skewness: f64,
    /// Excess kurtosis (0 for a Gaussian).
    pub kurtosis: f64,
}

pub fn moments(x: &[f64]) -> Moments {
    let n = x.len().max(1) as f64;
    let mean = x.iter().sum::<f64>() / n;
    let (mut m2, mut m3, mut m4) = (0.0, 0.0, 0.0);
    for v in x {
        let d = v - mean;
        let d2 = d * d;
        m2 += d2;
        m3 += d2 * d;
        m4 += d2 * d2;
    }
    let (m2, m3, m4) = (m2 / n, m3 / n, m4 / n);
    Moments {
        mean,
        std: m2.sqrt(),
        skewness: m3 / m2.powf(1.5),
        kurtosis: m4 / (m2 * m2) - 3.0,
    }
}

/// Histogram density on cells centred at `axis`'s centres (width = spacing); samples outside
/// are not counted. Returns densities and the fraction of samples inside.
pub fn histogram(x: &[f64], axis: &Axis) -> (Vec<f64>, f64) {
    let h = axis.spacing();
    let mut counts = vec![0u64; axis.cells];
    let mut inside = 0u64;
    for v in x {
        let pos = axis.position(*v).round();
        if pos >= 0.0 && pos < axis.cells as f64 {
            counts[pos as usize] += 1;
            inside += 1;
        }
    }
    let n = x.len().max(1) as f64;
    (
        counts.iter().map(|c| *c as f64 / (n * h)).collect(),
        inside as f64 / n,
    )
}

/// Gaussian kernel density on `axis`'s centres with Silverman's bandwidth 1.06 σ n^(−1/5):
/// samples linearly binned onto a grid 4× finer, then convolved with the kernel.
pub fn kde(x: &[f64], axis: &Axis) -> (Vec<f64>, f64) {
    let m = moments(x);
    let bandwidth = 1.06 * m.std * (x.len().max(2) as f64).powf(-0.2);
    let fine = Axis::new(axis.min, axis.max, 4 * (axis.cells - 1) + 1);
    let hf = fine.spacing();
    let mut bins = vec![0.0; fine.cells];
    for v in x {
        let p = fine.position(*v);
        if p >= 0.0 && p <= (fine.cells - 1) as f64 {
            let i = p.floor() as usize;
            let t = p - i as f64;
            bins[i] += 1.0 - t;
            if i + 1 < fine.cells {
                bins[i + 1] += t;
            }
        }
    }
    let n = x.len().max(1) as f64;
    let reach = (5.0 * bandwidth / hf).ceil() as i64;
    let kernel: Vec<f64> = (-reach..=reach)
        .map(|k| {
            let z = k as f64 * hf / bandwidth;
            (-0.5 * z * z).exp() / (bandwidth * (2.0 * PI).sqrt())
        })
        .collect();
    let density = (0..axis.cells)
        .map(|i| {
            let centre = (4 * i) as i64;
            let mut s = 0.0;
            for (kk, w) in kernel.iter().enumerate() {
                let j = centre + kk as i64 - reach;
                if j >= 0 && (j as usize) < fine.cells {
                    s += w * bins[j as usize];
                }
            }
            s / n
        })
        .collect();
    (density, bandwidth)
}

/// Joint histogram density of (x, v): one row per x cell.
pub fn joint_histogram(x: &[f64], v: &[f64], ax: &Axis, av: &Axis) -> Vec<Vec<f64>> {
    let mut counts = vec![vec![0u64; av.cells]; ax.cells];
    for (a, b) in x.iter().zip(v) {
        let (i, j) = (ax.position(*a).round(), av.position(*b).round());
        if i >= 0.0 && j >= 0.0 && i < ax.cells as f64 && j < av.cells as f64 {
            counts[i as usize][j as usize] += 1;
        }
    }
    let norm = x.len().max(1) as f64 * ax.spacing() * av.spacing();
    counts
        .iter()
        .map(|r| r.iter().map(|c| *c as f64 / norm).collect())
        .collect()
}

/// Welch's one-sided PSD per rad/s: Hann-windowed segments of `segment` samples, 50 % overlap.
/// Returns (ω, S(ω)).
pub fn welch_psd(x: &[f64], time_step_s: f64, segment: usize) -> (Vec<f64>, Vec<f64>) {
    let segment = segment.min(x.len()).max(8);
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let window: Vec<f64> = (0..segment)
        .map(|i| 0.5 - 0.5 * (2.0 * PI * i as f64 / segment as f64).cos())
        .collect();
    let u: f64 = window.iter().map(|w| w * w).sum();
    let r2c = super::fft::forward(segment);
    let mut input = r2c.make_input_vec();
    let mut output = r2c.make_output_vec();
    let mut acc = vec![0.0; output.len()];
    let mut count = 0usize;
    let mut start = 0;
    while start + segment <= x.len() {
        for (i, slot) in input.iter_mut().enumerate() {
            *slot = (x[start + i] - mean) * window[i];
        }
        if r2c.process(&mut input, &mut output).is_ok() {
            for (a, c) in acc.iter_mut().zip(&output) {
                *a += c.norm_sqr();
            }
            count += 1;
        }
        start += segment / 2;
    }
    let fs = 1.0 / time_step_s;
    let last = acc.len() - 1;
    let omega = (0..acc.len())
        .map(|k| 2.0 * PI * k as f64 * fs / segment as f64)
        .collect();
    let psd = acc
        .iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (segment % 2 == 0 && k == last) {
                1.0
            } else {
                2.0
            };
            // Per Hz: one_sided |X|² / (fs Σw²); per rad/s: / 2π.
            one_sided * a / (count.max(1) as f64 * fs * u) / (2.0 * PI)
        })
        .collect();
    (omega, psd)
}

/// Autocovariance at lags 0 … max_lag (biased estimator, mean removed), by FFT: the record
/// zero-padded to twice its length, |X|², transformed back (Wiener–Khinchin).
pub fn autocovariance(x: &[f64], max_lag: usize) -> Vec<f64> {
    let n = x.len();
    if n == 0 {
        return Vec::new();
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    // Zero-padding to n + max_lag keeps the lags of interest free of wrap-around.
    let max_lag = max_lag.min(n - 1);
    let m = fast_size(n + max_lag + 1);
    let r2c = super::fft::forward(m);
    let c2r = super::fft::inverse(m);
    let mut input = r2c.make_input_vec();
    for (slot, v) in input.iter_mut().zip(x) {
        *slot = v - mean;
    }
    let mut spectrum = r2c.make_output_vec();
    if r2c.process(&mut input, &mut spectrum).is_err() {
        return Vec::new();
    }
    for c in spectrum.iter_mut() {
        *c = realfft::num_complex::Complex::new(c.norm_sqr(), 0.0);
    }
    let mut out = c2r.make_output_vec();
    if c2r.process(&mut spectrum, &mut out).is_err() {
        return Vec::new();
    }
    out.truncate(max_lag + 1);
    // realfft's inverse is unnormalised (factor m); the biased estimator divides by n.
    out.iter().map(|v| v / (m as f64 * n as f64)).collect()
}

/// The smallest 2^a, 3·2^a or 9·2^a at least `n`: radices rustfft does fast, with at most a
/// third of padding instead of up to a half.
fn fast_size(n: usize) -> usize {
    [1usize, 3, 9]
        .iter()
        .map(|f| f * n.div_ceil(*f).next_power_of_two())
        .min()
        .unwrap_or(n)
}

/// Integrated autocorrelation time τ = 1 + 2 Σ ρ_k, summed until ρ first turns negative.
pub fn correlation_time(x: &[f64], max_lag: usize) -> f64 {
    correlation_time_of(&autocovariance(x, max_lag))
}

/// [`correlation_time`] from an autocovariance already computed.
pub fn correlation_time_of(c: &[f64]) -> f64 {
    if c.is_empty() || c[0] <= 0.0 {
        return 1.0;
    }
    let mut tau = 1.0;
    for ck in &c[1..] {
        let rho = ck / c[0];
        if rho <= 0.0 {
            break;
        }
        tau += 2.0 * rho;
    }
    tau
}

/// Up-crossings of `level` per second.
pub fn upcrossing_rate(x: &[f64], level: f64, time_step_s: f64) -> f64 {
    let crossings = x
        .windows(2)
        .filter(|w| w[0] < level && w[1] >= level)
        .count();
    crossings as f64 / ((x.len().max(2) - 1) as f64 * time_step_s)
}

/// Up-crossing rates of every level of an evenly spaced `levels` axis, in one pass: a rise
/// from x_i to x_{i+1} crosses the levels in (x_i, x_{i+1}].
pub fn upcrossing_rates(x: &[f64], levels: &Axis, time_step_s: f64) -> Vec<f64> {
    let n = levels.cells;
    // Difference array: +1 where a crossed range starts, −1 after it ends.
    let mut counts = vec![0i64; n + 1];
    for w in x.windows(2) {
        if w[1] <= w[0] {
            continue;
        }
        // Levels with index in (pos(x_i), pos(x_{i+1})].
        let lo = levels.position(w[0]).floor() + 1.0;
        let hi = levels.position(w[1]).floor();
        let (lo, hi) = (lo.max(0.0), hi.min((n - 1) as f64));
        if hi >= lo {
            counts[lo as usize] += 1;
            counts[hi as usize + 1] -= 1;
        }
    }
    let duration = (x.len().max(2) - 1) as f64 * time_step_s;
    let mut running = 0i64;
    (0..n)
        .map(|i| {
            running += counts[i];
            running as f64 / duration
        })
        .collect()
}

/// P(X > level) with a 95 % Wilson interval on `effective_n` independent samples.
pub fn exceedance(x: &[f64], level: f64, effective_n: f64) -> (f64, f64, f64) {
    let p = x.iter().filter(|v| **v > level).count() as f64 / x.len().max(1) as f64;
    let z = 1.959_963_984_540_054;
    let n = effective_n.max(1.0);
    let denom = 1.0 + z * z / n;
    let centre = (p + z * z / (2.0 * n)) / denom;
    let half = z * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt() / denom;
    (p, (centre - half).max(0.0), (centre + half).min(1.0))
}

/// The sample quantile at probability `q`, interpolated between order statistics (selection,
/// not a full sort).
pub fn quantile(x: &[f64], q: f64) -> f64 {
    let mut s = x.to_vec();
    let pos = q.clamp(0.0, 1.0) * (s.len() - 1) as f64;
    let i = pos.floor() as usize;
    let t = pos - i as f64;
    let (_, lower, rest) = s.select_nth_unstable_by(i, f64::total_cmp);
    let lower = *lower;
    match rest.iter().copied().min_by(f64::total_cmp) {
        Some(next) if t > 0.0 => lower * (1.0 - t) + next * t,
        _ => lower,
    }
}
