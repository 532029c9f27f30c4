//! Time integration: the exact zero-order-hold map of one oscillator, and Newmark average
//! acceleration (γ = ½, β = ¼) for the full lumped-mass tower.

use nalgebra::{DMatrix, DVector};

use crate::model::oscillator::Oscillator;
use crate::model::ModelError;
use crate::observe::{Cancelled, Observer, Silent};

/// Displacement and velocity samples of a response.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Response {
    pub displacement_m: Vec<f64>,
    pub velocity_m_per_s: Vec<f64>,
}

/// Integrates m ü + c u̇ + k u = F with F held over each step (ZOH); the state after step k uses
/// `force[k]` (for AR(1) forcing pass the series already advanced, F_{k+1}). Starts at the
/// static mean of the first force, at rest. Samples after `skip` steps are kept.
pub fn zoh(osc: &Oscillator, time_step_s: f64, force: &[f64], skip: usize) -> Response {
    zoh_observed(osc, time_step_s, force, skip, &Silent).unwrap_or_default()
}

/// Steps between two looks at the observer.
const CHECK_EVERY: usize = 1 << 16;

/// Reports step `k` of `n` and says whether to stop.
fn look(observer: &dyn Observer, k: usize, n: usize) -> Result<(), Cancelled> {
    observer.report(k as f64 / n.max(1) as f64, &format!("step {k} of {n}"));
    crate::observe::check(observer)
}

/// [`zoh`] that reports its progress to `observer` every few ten thousand steps and stops
/// when it is cancelled.
pub fn zoh_observed(
    osc: &Oscillator,
    time_step_s: f64,
    force: &[f64],
    skip: usize,
    observer: &dyn Observer,
) -> Result<Response, Cancelled> {
    let (a, b) = osc.zoh_map(time_step_s);
    let mut x = force.first().copied().unwrap_or(0.0) / osc.stiffness_n_per_m;
    let mut v = 0.0;
    let kept = force.len().saturating_sub(skip);
    let mut out = Response {
        displacement_m: Vec::with_capacity(kept),
        velocity_m_per_s: Vec::with_capacity(kept),
    };
    for (k, f) in force.iter().enumerate() {
        if k % CHECK_EVERY == 0 {
            look(observer, k, force.len())?;
        }
        let x2 = a[(0, 0)] * x + a[(0, 1)] * v + b[0] * f;
        let v2 = a[(1, 0)] * x + a[(1, 1)] * v + b[1] * f;
        x = x2;
        v = v2;
        if k >= skip {
            out.displacement_m.push(x);
            out.velocity_m_per_s.push(v);
        }
    }
    Ok(out)
}

/// The full tower: M ü + C u̇ + K u = e_top F(t), C with modal damping ζ in every mode.
#[derive(Debug, Clone)]
pub struct Newmark {
    k_eff: nalgebra::Cholesky<f64, nalgebra::Dyn>,
    mass: DVector<f64>,
    damping: DMatrix<f64>,
    stiffness: DMatrix<f64>,
    dt: f64,
}

impl Newmark {
    /// `shapes` are the mass-normalisable mode shapes (columns), `omegas` their angular
    /// frequencies: C = M Φ diag(2ζω_j / M̃_j) Φᵀ M.
    pub fn new(
        masses: &[f64],
        stiffness: DMatrix<f64>,
        shapes: &[Vec<f64>],
        omegas: &[f64],
        damping_ratio: f64,
        dt: f64,
    ) -> Result<Self, ModelError> {
        let n = masses.len();
        let mass = DVector::from_column_slice(masses);
        let mut damping = DMatrix::<f64>::zeros(n, n);
        for (phi, w) in shapes.iter().zip(omegas) {
            let modal_mass: f64 = (0..n).map(|i| masses[i] * phi[i] * phi[i]).sum();
            let mphi = DVector::from_fn(n, |i, _| masses[i] * phi[i]);
            damping += (&mphi * mphi.transpose()) * (2.0 * damping_ratio * w / modal_mass);
        }
        let mut k_eff = &stiffness + &damping * (2.0 / dt);
        for i in 0..n {
            k_eff[(i, i)] += 4.0 * masses[i] / (dt * dt);
        }
        let k_eff = k_eff.cholesky().ok_or(ModelError::NotPositiveDefinite {
            what: "Newmark effective stiffness",
        })?;
        Ok(Self {
            k_eff,
            mass,
            damping,
            stiffness,
            dt,
        })
    }

    /// Integrates from the static deflection under the first force; returns the top DOF's
    /// displacement and velocity after `skip` steps, reporting to `observer` as
    /// [`zoh_observed`].
    pub fn run(
        &self,
        top_force: &[f64],
        skip: usize,
        observer: &dyn Observer,
    ) -> Result<Response, Cancelled> {
        let n = self.mass.len();
        let dt = self.dt;
        let load = |f: f64| {
            let mut p = DVector::<f64>::zeros(n);
            p[n - 1] = f;
            p
        };
        let f0 = top_force.first().copied().unwrap_or(0.0);
        let mut u = self
            .stiffness
            .clone()
            .cholesky()
            .map(|c| c.solve(&load(f0)))
            .unwrap_or_else(|| DVector::zeros(n));
        let mut v = DVector::<f64>::zeros(n);
        let mut a = DVector::<f64>::zeros(n);
        let kept = top_force.len().saturating_sub(skip);
        let mut out = Response {
            displacement_m: Vec::with_capacity(kept),
            velocity_m_per_s: Vec::with_capacity(kept),
        };
        for (k, f) in top_force.iter().enumerate() {
            if k % (CHECK_EVERY / 16) == 0 {
                look(observer, k, top_force.len())?;
            }
            // p̂ = p + M(4/Δt² u + 4/Δt v + a) + C(2/Δt u + v)
            let mut rhs = load(*f);
            let m_term = &u * (4.0 / (dt * dt)) + &v * (4.0 / dt) + &a;
            for i in 0..n {
                rhs[i] += self.mass[i] * m_term[i];
            }
            rhs += &self.damping * (&u * (2.0 / dt) + &v);
            let u_next = self.k_eff.solve(&rhs);
            let v_next = (&u_next - &u) * (2.0 / dt) - &v;
            let a_next = (&u_next - &u) * (4.0 / (dt * dt)) - &v * (4.0 / dt) - &a;
            u = u_next;
            v = v_next;
            a = a_next;
            if k >= skip {
                out.displacement_m.push(u[n - 1]);
                out.velocity_m_per_s.push(v[n - 1]);
            }
        }
        Ok(out)
    }
}
