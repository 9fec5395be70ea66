//! Position task-space impedance (the report's Eq. 3).

use super::{PointTarget, SiteState, jt_times};
use nalgebra::Matrix3;

/// Eq. 3, position task-space impedance: τ = J_pᵀ (K_p (p₀ − p) + B_p (ṗ₀ − ṗ)), with J_p the 3×n columns of
/// the site's position Jacobian at the arm's DoFs and ṗ = J_p q̇ over all DoFs (as [`SiteState`] holds it).
/// With ṗ = ṗ₀ it is −∂/∂q of the spring potential ½ (p₀ − p(q))ᵀ K_p (p₀ − p(q)) (symmetric K_p), since
/// ∂p/∂q = J_p. Writes the arm's torques into `tau` (length n) and returns the task-space force.
pub fn position_impedance(
    stiffness: &Matrix3<f64>,
    damping: &Matrix3<f64>,
    target: &PointTarget,
    site: &SiteState,
    tau: &mut [f64],
) -> nalgebra::Vector3<f64> {
    let f = stiffness * (target.p - site.p) + damping * (target.v - site.v);
    jt_times(site.jacp, site.dofs, &f, tau);
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, Vector3};

    #[test]
    fn torque_is_the_arm_columns_of_jt_times_the_spring_damper_force() {
        let nv = 5;
        let dofs = [1, 3, 4];
        let jacp: Vec<f64> = (0..3 * nv).map(|i| (i as f64 * 0.37).sin()).collect();
        let jacr = vec![0.0; 3 * nv];
        let qvel: Vec<f64> = (0..nv).map(|i| 0.5 - i as f64 * 0.2).collect();
        let site = SiteState {
            p: Vector3::new(0.1, 0.2, 0.3),
            v: super::super::j_times(&jacp, &qvel),
            r: Matrix3::identity(),
            omega: Vector3::zeros(),
            jdot_qdot: Vector3::zeros(),
            jacp: &jacp,
            jacr: &jacr,
            dofs: &dofs,
        };
        let target = PointTarget {
            p: Vector3::new(0.4, -0.1, 0.2),
            v: Vector3::new(0.0, 1.0, -0.5),
            a: Vector3::zeros(),
        };
        let k = Matrix3::new(500.0, 10.0, 0.0, 10.0, 400.0, 5.0, 0.0, 5.0, 300.0);
        let b = Matrix3::from_diagonal_element(10.0);
        let mut tau = [0.0; 3];
        let f = position_impedance(&k, &b, &target, &site, &mut tau);
        let j = DMatrix::from_row_slice(3, nv, &jacp);
        let pdot = &j * nalgebra::DVector::from_column_slice(&qvel);
        let want_f = k * (target.p - site.p) + b * (target.v - Vector3::new(pdot[0], pdot[1], pdot[2]));
        assert!((f - want_f).norm() < 1e-12);
        let full = j.transpose() * nalgebra::DVector::from_column_slice(want_f.as_slice());
        for (t, &d) in tau.iter().zip(&dofs) {
            assert!((t - full[d]).abs() < 1e-12);
        }
    }
}
