//! Joint-space impedance (the report's Eq. 2).

use nalgebra::DMatrix;

/// Eq. 2, joint-space impedance: τ = K_q (q₀ − q) + B_q (q̇₀ − q̇), with full n×n stiffness and damping matrices
/// (row-major products; nothing allocates). With q̇ = q̇₀ it is −∂/∂q of the spring potential
/// ½ (q₀ − q)ᵀ K_q (q₀ − q) for a symmetric K_q. `tau` (length n) is overwritten.
pub fn joint_impedance(
    stiffness: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    q0: &[f64],
    q: &[f64],
    qd0: &[f64],
    qd: &[f64],
    tau: &mut [f64],
) {
    let n = tau.len();
    debug_assert!(stiffness.nrows() == n && stiffness.ncols() == n && damping.nrows() == n && damping.ncols() == n);
    debug_assert!(q0.len() == n && q.len() == n && qd0.len() == n && qd.len() == n);
    for (i, t) in tau.iter_mut().enumerate() {
        let mut s = 0.0;
        for j in 0..n {
            s += stiffness[(i, j)] * (q0[j] - q[j]) + damping[(i, j)] * (qd0[j] - qd[j]);
        }
        *t = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spd(n: usize, seed: u64) -> DMatrix<f64> {
        let mut rng = fastrand::Rng::with_seed(seed);
        let a = DMatrix::from_fn(n, n, |_, _| rng.f64() - 0.5);
        &a * a.transpose() + DMatrix::identity(n, n)
    }

    #[test]
    fn stiffness_part_is_minus_the_gradient_of_the_spring_potential() {
        let n = 7;
        let k = spd(n, 1);
        let b = spd(n, 2);
        let mut rng = fastrand::Rng::with_seed(3);
        let q0: Vec<f64> = (0..n).map(|_| rng.f64() - 0.5).collect();
        let q: Vec<f64> = (0..n).map(|_| rng.f64() - 0.5).collect();
        let zero = vec![0.0; n];
        let mut tau = vec![0.0; n];
        joint_impedance(&k, &b, &q0, &q, &zero, &zero, &mut tau);
        let energy = |q: &[f64]| {
            let e = nalgebra::DVector::from_fn(n, |i, _| q0[i] - q[i]);
            0.5 * (e.transpose() * &k * &e)[(0, 0)]
        };
        let h = 1e-6;
        for i in 0..n {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[i] += h;
            qm[i] -= h;
            let grad = (energy(&qp) - energy(&qm)) / (2.0 * h);
            assert!((tau[i] + grad).abs() < 1e-7, "dof {i}: τ {} vs −∂V {}", tau[i], -grad);
        }
    }

    #[test]
    fn damping_part_is_minus_b_times_the_velocity_error() {
        let n = 7;
        let k = DMatrix::zeros(n, n);
        let b = spd(n, 4);
        let q: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let qd0: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
        let qd: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut tau = vec![0.0; n];
        joint_impedance(&k, &b, &q, &q, &qd0, &qd, &mut tau);
        let err = nalgebra::DVector::from_fn(n, |i, _| qd[i] - qd0[i]);
        let direct = -(&b * err);
        for i in 0..n {
            assert!((tau[i] - direct[i]).abs() < 1e-12);
        }
    }
}
