//! Vector kernels and one restarted-GMRES cycle, shared by the fine-grid solver and the
//! multilevel solver's coarse corrections.
//!
//! Every reduction runs over fixed chunks whose partial sums are added in order, so results do
//! not depend on the thread count or scheduling (jobs are reproducible).

use rayon::prelude::*;

use super::error::SolveError;

/// Cells per parallel chunk.
pub const CHUNK: usize = 8192;
/// Below this length the kernels run on one thread.
const PAR_MIN: usize = 1 << 16;

/// Σ f(a_i, b_i).
pub fn chunked_sum(a: &[f64], b: &[f64], f: impl Fn(f64, f64) -> f64 + Sync) -> f64 {
    if a.len() < PAR_MIN {
        return a.iter().zip(b).map(|(x, y)| f(*x, *y)).sum();
    }
    let partial: Vec<f64> = a
        .par_chunks(CHUNK)
        .zip(b.par_chunks(CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| f(*p, *q)).sum::<f64>())
        .collect();
    partial.iter().sum()
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    chunked_sum(a, b, |x, y| x * y)
}

pub fn sum(p: &[f64]) -> f64 {
    chunked_sum(p, p, |x, _| x)
}

/// Σ |p − q|.
pub fn l1(p: &[f64], q: &[f64]) -> f64 {
    chunked_sum(p, q, |a, b| (a - b).abs())
}

/// y += alpha·x
pub fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    if y.len() >= PAR_MIN {
        y.par_chunks_mut(CHUNK)
            .zip(x.par_chunks(CHUNK))
            .for_each(|(ys, xs)| ys.iter_mut().zip(xs).for_each(|(a, b)| *a += alpha * b));
    } else {
        y.iter_mut().zip(x).for_each(|(a, b)| *a += alpha * b);
    }
}

pub fn scale(p: &mut [f64], factor: f64) {
    if p.len() >= PAR_MIN {
        p.par_chunks_mut(CHUNK)
            .for_each(|c| c.iter_mut().for_each(|x| *x *= factor));
    } else {
        p.iter_mut().for_each(|x| *x *= factor);
    }
}

/// Scales p to Σ p = 1 and returns the former total; `None` (p untouched) when the total is zero
/// or not finite.
pub fn normalise(p: &mut [f64]) -> Option<f64> {
    let total = sum(p);
    if !(total.is_finite() && total != 0.0) {
        return None;
    }
    scale(p, 1.0 / total);
    Some(total)
}

/// What one GMRES cycle found.
pub struct Cycle {
    /// The correction V y to add to the iterate.
    pub update: Vec<f64>,
    /// Arnoldi steps taken (operator applications).
    pub steps: usize,
    /// The 2-norm of the residual after the update, as the Givens rotations estimate it.
    pub estimate: f64,
}

/// One cycle of restarted GMRES from the residual `r` of the current iterate: at most `restart`
/// Arnoldi steps (modified Gram–Schmidt, Givens rotations) with `apply(v, out)` writing A v.
/// After each step `step(estimate)` is told the estimated residual 2-norm and returns whether to
/// end the cycle (or an error, e.g. on cancellation).
pub fn gmres_cycle(
    apply: &mut dyn FnMut(&[f64], &mut Vec<f64>),
    mut r: Vec<f64>,
    restart: usize,
    step: &mut dyn FnMut(f64) -> Result<bool, SolveError>,
) -> Result<Cycle, SolveError> {
    let n = r.len();
    let beta = dot(&r, &r).sqrt();
    if !beta.is_finite() {
        return Err(SolveError::Diverged { iteration: 0 });
    }
    if beta == 0.0 || restart == 0 {
        return Ok(Cycle {
            update: vec![0.0; n],
            steps: 0,
            estimate: beta,
        });
    }
    scale(&mut r, 1.0 / beta);
    let mut basis: Vec<Vec<f64>> = Vec::with_capacity(restart + 1);
    basis.push(r);
    let mut h = vec![vec![0.0; restart]; restart + 1];
    let (mut cs, mut sn) = (vec![0.0; restart], vec![0.0; restart]);
    let mut g = vec![0.0; restart + 1];
    g[0] = beta;
    let mut k_used = 0;
    for k in 0..restart {
        let mut w = vec![0.0; n];
        apply(&basis[k], &mut w);
        for (i, vi) in basis.iter().enumerate() {
            let hik = dot(&w, vi);
            h[i][k] = hik;
            axpy(&mut w, -hik, vi);
        }
        let hn = dot(&w, &w).sqrt();
        h[k + 1][k] = hn;
        for i in 0..k {
            let t = cs[i] * h[i][k] + sn[i] * h[i + 1][k];
            h[i + 1][k] = -sn[i] * h[i][k] + cs[i] * h[i + 1][k];
            h[i][k] = t;
        }
        let denom = (h[k][k] * h[k][k] + h[k + 1][k] * h[k + 1][k]).sqrt();
        if denom == 0.0 {
            break;
        }
        cs[k] = h[k][k] / denom;
        sn[k] = h[k + 1][k] / denom;
        h[k][k] = denom;
        h[k + 1][k] = 0.0;
        g[k + 1] = -sn[k] * g[k];
        g[k] *= cs[k];
        k_used = k + 1;
        if step(g[k + 1].abs())? || hn == 0.0 {
            break;
        }
        scale(&mut w, 1.0 / hn);
        basis.push(w);
    }
    // y = H⁻¹ g (upper triangular), update = V y.
    let mut y = vec![0.0; k_used];
    for i in (0..k_used).rev() {
        let s: f64 = (i + 1..k_used).map(|j| h[i][j] * y[j]).sum();
        y[i] = (g[i] - s) / h[i][i];
    }
    let mut update = vec![0.0; n];
    for (yi, vi) in y.iter().zip(&basis) {
        axpy(&mut update, *yi, vi);
    }
    Ok(Cycle {
        update,
        steps: k_used,
        estimate: g[k_used].abs(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small nonsymmetric system solved to its exact answer by restarted cycles.
    #[test]
    fn gmres_cycles_solve_a_small_nonsymmetric_system() {
        // A = tridiag(−1, 3, −0.5), n = 50, x* = (1, 2, …), b = A x*.
        let n = 50;
        let a = |v: &[f64], out: &mut Vec<f64>| {
            for i in 0..n {
                let left = if i > 0 { v[i - 1] } else { 0.0 };
                let right = if i + 1 < n { v[i + 1] } else { 0.0 };
                out[i] = 3.0 * v[i] - left - 0.5 * right;
            }
        };
        let exact: Vec<f64> = (1..=n).map(|i| i as f64).collect();
        let mut b = vec![0.0; n];
        a(&exact, &mut b);
        let mut x = vec![0.0; n];
        let mut apply = a;
        for _ in 0..20 {
            let mut ax = vec![0.0; n];
            apply(&x, &mut ax);
            let r: Vec<f64> = b.iter().zip(&ax).map(|(p, q)| p - q).collect();
            let cycle = gmres_cycle(&mut apply, r, 8, &mut |e| Ok(e < 1e-12)).unwrap();
            axpy(&mut x, 1.0, &cycle.update);
            if cycle.estimate < 1e-12 {
                break;
            }
        }
        let err = x
            .iter()
            .zip(&exact)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "max error {err:e}");
    }
}
