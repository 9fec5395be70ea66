//! Orientation task-space impedance (the report's Eq. 4), the axis-angle it needs and the orientation error the
//! report plots.

use super::{SiteState, jt_times};
use nalgebra::{Matrix3, Vector3};

/// Below this sin θ (with cos θ > 0) the axis is arbitrary: x is returned.
const TINY: f64 = 1e-300;

/// Axis-angle (θ, ε) of a rotation matrix: R = exp(θ ⌊ε⌋×), θ ∈ [0, π], |ε| = 1. Robust at both ends:
///
/// - θ is atan2(sin θ, cos θ) with sin θ = |w|, w = vee(R − Rᵀ)/2 = sin θ ε, and cos θ = (tr R − 1)/2, so it is
///   accurate over the whole range (no acos of a number near ±1);
/// - for cos θ ≥ 0 the axis is w/|w| (exact in small angles: w = θε + O(θ³)); at θ = 0 exactly it is x;
/// - for cos θ < 0, where w is small and loses digits, the axis comes from the symmetric part,
///   (R + Rᵀ)/2 − cos θ I = (1 − cos θ) εεᵀ: the column with the largest diagonal, normalised, with its sign
///   chosen so that ε·w ≥ 0; at θ = π exactly (w = 0) the sign makes the largest-magnitude component positive.
pub fn axis_angle(r: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let w = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]) * 0.5;
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let s = w.norm();
    let theta = s.atan2(c);
    if c >= 0.0 {
        if s > TINY {
            return (theta, w / s);
        }
        return (0.0, Vector3::x());
    }
    let sym = (r + r.transpose()) * 0.5 - Matrix3::identity() * c;
    let k = (0..3).max_by(|&a, &b| sym[(a, a)].total_cmp(&sym[(b, b)])).unwrap_or(0);
    let col: Vector3<f64> = sym.column(k).into();
    let mut axis = col / col.norm();
    let dot = axis.dot(&w);
    let flip = if dot != 0.0 {
        dot < 0.0
    } else {
        let big = (0..3)
            .max_by(|&a, &b| axis[a].abs().total_cmp(&axis[b].abs()))
            .unwrap_or(0);
        axis[big] < 0.0
    };
    if flip {
        axis = -axis;
    }
    (theta, axis)
}

/// The report's orientation error ‖R_cᵀ R_d − I‖ (Frobenius): √(4(1 − cos θ)) = 2√2 sin(θ/2), θ the angle of
/// R_cᵀ R_d (so 0 when aligned).
pub fn orientation_error(r_c: &Matrix3<f64>, r_d: &Matrix3<f64>) -> f64 {
    (r_c.transpose() * r_d - Matrix3::identity()).norm()
}

/// θ and the world-frame axis ⁰ε = R_c ε of the error rotation ᶜR_d = R_cᵀ R_d.
pub fn orientation_error_axis(r_c: &Matrix3<f64>, r_d: &Matrix3<f64>) -> (f64, Vector3<f64>) {
    let (theta, axis_c) = axis_angle(&(r_c.transpose() * r_d));
    (theta, r_c * axis_c)
}

/// Eq. 4, orientation task-space impedance: τ = J_ωᵀ (k_θ θ ⁰ε − b_θ ω), with (θ, ε) the axis-angle of
/// ᶜR_d = R_cᵀ R_d, the axis in the world frame (⁰ε = R_c ε), ω = J_ω q̇ the site's angular velocity (all DoFs)
/// and J_ω the arm's columns of the angular Jacobian. Returns the task-space moment.
///
/// The spring part is −∂/∂q of the potential V = ½ k_θ θ(q)² (not of k_θ(1 − cos θ), whose gradient would carry
/// sin θ): moving the joints by δq turns the site by δφ = J_ω δq (world), so R_cᵀ R_d becomes
/// exp(−[R_cᵀ δφ]×) R_cᵀ R_d and its rotation vector φ = θε changes by −J_l⁻¹(φ) R_cᵀ δφ (J_l the left Jacobian
/// of SO(3)). Since φ is an eigenvector of J_l⁻ᵀ with eigenvalue 1, δ(½θ²) = φᵀδφ_e = −θ εᵀ R_cᵀ J_ω δq
/// = −θ ⁰εᵀ J_ω δq, hence −∂V/∂q = k_θ θ J_ωᵀ ⁰ε. (V has a kink at θ = π, where the axis flips.)
pub fn orientation_impedance(
    stiffness: f64,
    damping: f64,
    r_d: &Matrix3<f64>,
    site: &SiteState,
    tau: &mut [f64],
) -> Vector3<f64> {
    let (theta, axis) = orientation_error_axis(&site.r, r_d);
    let m = axis * (stiffness * theta) - site.omega * damping;
    jt_times(site.jacr, site.dofs, &m, tau);
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};

    fn rodrigues(axis: &Vector3<f64>, theta: f64) -> Matrix3<f64> {
        *Rotation3::from_axis_angle(&Unit::new_normalize(*axis), theta).matrix()
    }

    fn axes() -> Vec<Vector3<f64>> {
        vec![
            Vector3::x(),
            Vector3::y(),
            Vector3::z(),
            -Vector3::x(),
            Vector3::new(1.0, 1.0, 1.0).normalize(),
            Vector3::new(0.3, -0.8, 0.52).normalize(),
            Vector3::new(-1e-3, 1.0, 2e-4).normalize(),
        ]
    }

    #[test]
    fn identity_gives_zero_angle_and_a_unit_axis() {
        let (theta, axis) = axis_angle(&Matrix3::identity());
        assert_eq!(theta, 0.0);
        assert!((axis.norm() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn tiny_angles_round_trip() {
        for axis in axes() {
            for theta in [1e-12, 1e-9, 1e-6] {
                let (t, e) = axis_angle(&rodrigues(&axis, theta));
                assert!(t.is_finite() && e.iter().all(|x| x.is_finite()));
                assert!((t - theta).abs() < 1e-15 + 1e-9 * theta, "θ {t} vs {theta}");
                assert!((e - axis).norm() < 1e-6, "axis {e} vs {axis} at θ {theta}");
                // the product θε, what the controller uses, is exact to rounding
                assert!((e * t - axis * theta).norm() < 1e-15);
            }
        }
    }

    #[test]
    fn angles_near_and_at_pi() {
        for axis in axes() {
            for theta in [std::f64::consts::PI - 1e-9, std::f64::consts::PI - 1e-6] {
                let r = rodrigues(&axis, theta);
                let (t, e) = axis_angle(&r);
                assert!((t - theta).abs() < 1e-12, "θ {t} vs {theta}");
                assert!(
                    (e - axis).norm() < 1e-7,
                    "axis {e} vs {axis} at π − {}",
                    std::f64::consts::PI - theta
                );
            }
            // exactly π: the axis up to sign, and it reproduces R
            let r = rodrigues(&axis, std::f64::consts::PI);
            let (t, e) = axis_angle(&r);
            assert!((t - std::f64::consts::PI).abs() < 1e-12);
            assert!((e.norm() - 1.0).abs() < 1e-12 && (e - axis).norm().min((e + axis).norm()) < 1e-12);
            assert!((rodrigues(&e, t) - r).norm() < 1e-12);
        }
        // an exact π matrix built by hand (no rounding in the skew part): diag(1, −1, −1) about x
        let (t, e) = axis_angle(&Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, -1.0)));
        assert_eq!(t, std::f64::consts::PI);
        assert_eq!(e, Vector3::x());
        // about (1, 1, 0)/√2: 2εεᵀ − I, signs chosen consistently (largest component positive)
        let a = Vector3::new(-1.0, -1.0, 0.0).normalize();
        let (t, e) = axis_angle(&(a * a.transpose() * 2.0 - Matrix3::identity()));
        assert!(
            (t - std::f64::consts::PI).abs() < 1e-12 && (e + a).norm() < 1e-12,
            "{e}"
        );
    }

    #[test]
    fn random_rotations_round_trip() {
        let mut rng = fastrand::Rng::with_seed(5);
        for _ in 0..2000 {
            let axis = Vector3::new(rng.f64() - 0.5, rng.f64() - 0.5, rng.f64() - 0.5).normalize();
            let theta = rng.f64() * std::f64::consts::PI;
            let r = rodrigues(&axis, theta);
            let (t, e) = axis_angle(&r);
            assert!((0.0..=std::f64::consts::PI).contains(&t));
            assert!((t - theta).abs() < 1e-10, "θ {t} vs {theta}");
            assert!(
                (e - axis).norm() < 1e-8 / theta.sin().max(1e-3),
                "axis {e} vs {axis} at θ {theta}"
            );
            assert!((rodrigues(&e, t) - r).norm() < 1e-12);
        }
    }

    #[test]
    fn orientation_error_is_the_frobenius_distance() {
        let r_d = rodrigues(&Vector3::new(0.2, 0.5, -1.0), 0.7);
        assert!(orientation_error(&r_d, &r_d) < 1e-15);
        let r_c = rodrigues(&Vector3::new(1.0, -0.3, 0.4), 1.1);
        let (t, _) = axis_angle(&(r_c.transpose() * r_d));
        assert!((orientation_error(&r_c, &r_d) - (4.0 * (1.0 - t.cos())).sqrt()).abs() < 1e-12);
    }
}
