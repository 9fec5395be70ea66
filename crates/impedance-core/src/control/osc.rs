//! Operational space control, position part (the report's Eq. 8), and det(J M⁻¹ Jᵀ), the singularity measure the
//! report plots.

use super::{PointTarget, SiteState, jt_times};
use crate::dynamics::{Data, half_solve3_ltdl_upto, pivot, solve_ltdl};
use nalgebra::{Matrix3, Vector3};

/// How Λ = (J M⁻¹ Jᵀ)⁻¹ is formed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum OscInverse {
    /// The plain inverse, as in the report: it grows without bound near a singularity, and when J M⁻¹ Jᵀ is
    /// exactly singular Λ (hence the force) is NaN — left for the runner's divergence check to catch.
    Exact,
    /// Damped least squares: Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹, λ > 0 (λ² in the units of J M⁻¹ Jᵀ, 1/kg; not in the
    /// report).
    Damped { lambda: f64 },
}

/// OSC gains: K_o and B_o (3×3) and the choice of inverse.
#[derive(Debug, Clone, PartialEq)]
pub struct OscGains {
    pub stiffness: Matrix3<f64>,
    pub damping: Matrix3<f64>,
    pub inverse: OscInverse,
}

impl OscGains {
    pub fn zero() -> Self {
        Self {
            stiffness: Matrix3::zeros(),
            damping: Matrix3::zeros(),
            inverse: OscInverse::Exact,
        }
    }
}

/// Λ⁻¹ = J M⁻¹ Jᵀ (3×3) of a 3×nv row-major `jacp`, with M⁻¹ applied through the sparse LᵀDL factor
/// (`data.qld`, valid after `step1`). `scratch` holds 3·nv values; nothing allocates.
pub fn lambda_inv(data: &Data, jacp: &[f64], scratch: &mut [f64]) -> Matrix3<f64> {
    // J M⁻¹ Jᵀ = Yᵀ D⁻¹ Y with Y = L⁻ᵀ Jᵀ: three half-solves of M's factor, then dot products scaled by 1/D.
    // J is zero beyond its last non-zero column (a site's chain ends there), and so is Y: neither the solves nor
    // the sums visit those DoFs, and a DoF where all three rows of Y vanish adds only zeros (skipped)
    let nv = scratch.len() / 3;
    let Some(last) = (0..nv).rev().find(|&i| (0..3).any(|k| jacp[k * nv + i] != 0.0)) else {
        return Matrix3::zeros();
    };
    scratch[..3 * nv].copy_from_slice(&jacp[..3 * nv]);
    half_solve3_ltdl_upto(&data.paths, &data.qld, scratch, last);
    let mut a = Matrix3::zeros();
    for i in 0..=last {
        let y = [scratch[i], scratch[nv + i], scratch[2 * nv + i]];
        if y == [0.0; 3] {
            continue;
        }
        let inv_d = 1.0 / pivot(&data.paths, &data.qld, i);
        for r in 0..3 {
            for k in 0..=r {
                a[(r, k)] += y[r] * y[k] * inv_d;
            }
        }
    }
    for r in 0..3 {
        for k in r + 1..3 {
            a[(r, k)] = a[(k, r)];
        }
    }
    a
}

/// det(J M⁻¹ Jᵀ) = 1/det Λ for any site's 3×nv position Jacobian: positive away from singularities, → 0 as the
/// arm straightens (the report's Fig. 7 c/f). See [`lambda_inv`] for the arguments.
pub fn det_lambda_inv(data: &Data, jacp: &[f64], scratch: &mut [f64]) -> f64 {
    lambda_inv(data, jacp, scratch).determinant()
}

/// b* = −J M⁻¹ (C q̇ + g) = −J M⁻¹ qfrc_bias, the site acceleration the bias forces would cause.
pub fn bias_acceleration(data: &Data, jacp: &[f64], scratch: &mut [f64]) -> Vector3<f64> {
    let nv = scratch.len() / 3;
    let scratch = &mut scratch[..nv];
    scratch.copy_from_slice(&data.qfrc_bias);
    solve_ltdl(&data.paths, &data.qld, scratch);
    Vector3::from_fn(|r, _| -dot(&jacp[r * nv..(r + 1) * nv], scratch))
}

/// Λ from Λ⁻¹ per [`OscInverse`]; all NaN when the exact inverse does not exist.
pub fn lambda(lambda_inv: &Matrix3<f64>, inverse: OscInverse) -> Matrix3<f64> {
    let m = match inverse {
        OscInverse::Exact => *lambda_inv,
        OscInverse::Damped { lambda } => lambda_inv + Matrix3::identity() * (lambda * lambda),
    };
    m.try_inverse().unwrap_or(Matrix3::repeat(f64::NAN))
}

/// Eq. 8, operational space control (position): τ = Jᵀ F with
/// F = Λ (p̈₀ + K_o (p₀ − p) + B_o (ṗ₀ − ṗ)) + Λ (−b* − J̇q̇), Λ = (J M⁻¹ Jᵀ)⁻¹, b* = −J M⁻¹ (C q̇ + g),
/// J the 3×nv position Jacobian of the site and M the full mass matrix; τ only on the arm's DoFs (the site's
/// Jacobian is zero elsewhere). Needs `data` after `step1` (factor and bias) and `site.jdot_qdot`. Closed-loop,
/// without other forces or limits, the site accelerates as p̈ = p̈₀ + K_o (p₀ − p) + B_o (ṗ₀ − ṗ).
/// Returns (F, J M⁻¹ Jᵀ).
pub fn operational_space(
    data: &Data,
    site: &SiteState,
    gains: &OscGains,
    target: &PointTarget,
    scratch: &mut [f64],
    tau: &mut [f64],
) -> (Vector3<f64>, Matrix3<f64>) {
    let a_inv = lambda_inv(data, site.jacp, scratch);
    let b_star = bias_acceleration(data, site.jacp, scratch);
    let lam = lambda(&a_inv, gains.inverse);
    let desired = target.a + gains.stiffness * (target.p - site.p) + gains.damping * (target.v - site.v);
    let f = lam * (desired - b_star - site.jdot_qdot);
    jt_times(site.jacp, site.dofs, &f, tau);
    (f, a_inv)
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn singular_exact_inverse_is_nan_and_damped_is_finite() {
        let singular = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 0.0));
        assert!(lambda(&singular, OscInverse::Exact).iter().all(|x| x.is_nan()));
        let damped = lambda(&singular, OscInverse::Damped { lambda: 0.1 });
        assert!(damped.iter().all(|x| x.is_finite()));
        assert!((damped[(2, 2)] - 100.0).abs() < 1e-9);
        let regular = Matrix3::new(2.0, 0.5, 0.0, 0.5, 1.0, 0.1, 0.0, 0.1, 3.0);
        assert!((lambda(&regular, OscInverse::Exact) * regular - Matrix3::identity()).norm() < 1e-14);
    }
}
