//! Lateral stiffness matrices of the lumped tower (MODEL.md §1): beam finite elements condensed
//! to the DOFs, or the inverse of a given flexibility matrix.

use nalgebra::DMatrix;

use super::tower::TowerParams;
use super::ModelError;

/// Flexibility at the DOF heights i·H/n of a clamped Euler–Bernoulli beam of `n_elements`
/// elements, section I taken at each element's mid-height.
///
/// `n_elements` must be a multiple of `n_dofs` so that every DOF sits on a node. The cantilever
/// is statically determinate, so the unit-load method gives the flexibility exactly on this
/// piecewise-constant EI — the nodal displacements of the cubic Hermite finite-element model of
/// the same beam, without its 2·n_elements-square factorisation:
/// f(a, b) = ∫₀^a (a − s)(b − s)/EI(s) ds for a ≤ b. With p = a − s and d = b − a ≥ 0 each
/// element contributes [(p³/3 + d·p²/2)]/EI between its ends, sums of positive terms:
/// f(a, b) = A₃(a)/3 + (b − a)·A₂(a)/2 with A_k(a) = Σ_e (p_hi^k − p_lo^k)/EI_e.
/// O(n_dofs · n_elements + n_dofs²).
pub fn beam_flexibility(
    tower: &TowerParams,
    n_dofs: usize,
    n_elements: usize,
) -> Result<DMatrix<f64>, ModelError> {
    if n_dofs == 0 || n_elements % n_dofs != 0 {
        return Err(ModelError::InvalidParameter(format!(
            "{n_elements} elements cannot place {n_dofs} DOFs on nodes"
        )));
    }
    let l = tower.height_m / n_elements as f64;
    let compliance: Vec<f64> = (0..n_elements)
        .map(|e| 1.0 / (tower.youngs_modulus_pa * tower.second_moment_m4((e as f64 + 0.5) * l)))
        .collect();
    if compliance.iter().any(|c| !c.is_finite() || *c <= 0.0) {
        return Err(ModelError::NotPositiveDefinite {
            what: "beam stiffness matrix",
        });
    }
    let step = n_elements / n_dofs;
    let height = |dof: usize| ((dof + 1) * step) as f64 * l;
    // A₂ and A₃ at each DOF: the elements below its node m, p from (m − e − 1)·l to (m − e)·l.
    let moments: Vec<(f64, f64)> = (0..n_dofs)
        .map(|dof| {
            let m = (dof + 1) * step;
            compliance[..m]
                .iter()
                .enumerate()
                .fold((0.0, 0.0), |(a2, a3), (e, c)| {
                    let (lo, hi) = (((m - e - 1) as f64) * l, ((m - e) as f64) * l);
                    (
                        a2 + (hi * hi - lo * lo) * c,
                        a3 + (hi.powi(3) - lo.powi(3)) * c,
                    )
                })
        })
        .collect();
    Ok(DMatrix::from_fn(n_dofs, n_dofs, |i, j| {
        let (low, high) = if i <= j { (i, j) } else { (j, i) };
        let (a2, a3) = moments[low];
        a3 / 3.0 + (height(high) - height(low)) * a2 / 2.0
    }))
}

/// The flexibility of [`beam_flexibility`] extended by the top's rotation: generalised loads
/// (P₁ … Pₙ, M at the top), displacements (u₁ … uₙ, θ at the top). A top moment bends the
/// cantilever uniformly, so u(a) per unit moment is ∫₀^a (a − s)/EI ds (also θ per unit load
/// at a, by reciprocity) and θ per unit moment is ∫₀^H ds/EI; the same piecewise-constant EI.
pub fn beam_flexibility_with_top_rotation(
    tower: &TowerParams,
    n_dofs: usize,
    n_elements: usize,
) -> Result<DMatrix<f64>, ModelError> {
    let translations = beam_flexibility(tower, n_dofs, n_elements)?;
    let l = tower.height_m / n_elements as f64;
    let step = n_elements / n_dofs;
    let compliance =
        |e: usize| 1.0 / (tower.youngs_modulus_pa * tower.second_moment_m4((e as f64 + 0.5) * l));
    // ∫₀^a (a − s) c ds over whole elements below a = m·l.
    let per_moment = |m: usize| {
        let a = m as f64 * l;
        (0..m)
            .map(|e| {
                let (lo, hi) = (e as f64 * l, (e + 1) as f64 * l);
                compliance(e) * (a * (hi - lo) - 0.5 * (hi * hi - lo * lo))
            })
            .sum::<f64>()
    };
    let n = n_dofs;
    let mut f = DMatrix::zeros(n + 1, n + 1);
    f.view_mut((0, 0), (n, n)).copy_from(&translations);
    for dof in 0..n {
        let v = per_moment((dof + 1) * step);
        f[(dof, n)] = v;
        f[(n, dof)] = v;
    }
    f[(n, n)] = (0..n_elements).map(|e| compliance(e) * l).sum();
    Ok(f)
}

/// Stiffness K = f⁻¹ of a symmetric flexibility matrix, symmetrised against round-off.
///
/// No definiteness is required: the thesis' rounded table 11 has an indefinite inverse, which the
/// modal analysis detects and reports.
pub fn stiffness_from_flexibility(flex: &DMatrix<f64>) -> Result<DMatrix<f64>, ModelError> {
    let mut k = flex.clone().try_inverse().ok_or(ModelError::Singular {
        what: "flexibility matrix",
    })?;
    symmetrise(&mut k);
    Ok(k)
}

/// Converts rows of a flexibility table into a matrix.
pub fn flexibility_from_rows(rows: &[Vec<f64>]) -> DMatrix<f64> {
    let n = rows.len();
    DMatrix::from_fn(n, n, |i, j| rows[i][j])
}

fn symmetrise(m: &mut DMatrix<f64>) {
    let t = m.transpose();
    *m = (&*m + t) * 0.5;
}
