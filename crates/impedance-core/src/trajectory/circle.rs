//! The report's circular virtual trajectory (Eq. 7).

use nalgebra::Vector3;

use super::PointSample;

/// The report's circle (Eq. 7): p0(t) = [rx, ry + r0 cos(ωt + φ), rz + r0 sin(ωt + φ)] with center = (rx, ry, rz),
/// with its analytic velocity ṗ0 = r0 ω [0, −sin, cos] and acceleration p̈0 = −r0 ω² [0, cos, sin].
///
/// ω = 0 is allowed and gives a still point on the circle at angle φ.
pub fn circle_point(center: &Vector3<f64>, radius: f64, omega: f64, phase: f64, t: f64) -> PointSample {
    let (sin, cos) = (omega * t + phase).sin_cos();
    let rw = radius * omega;
    let rw2 = rw * omega;
    PointSample {
        p: Vector3::new(center.x, center.y + radius * cos, center.z + radius * sin),
        v: Vector3::new(0.0, -rw * sin, rw * cos),
        a: Vector3::new(0.0, -rw2 * cos, -rw2 * sin),
    }
}

/// Period of Eq. 7's circle, 2π/|ω|; None for ω = 0 (a still point) or a non-finite ω.
pub fn circle_period(omega: f64) -> Option<f64> {
    (omega != 0.0 && omega.is_finite()).then(|| std::f64::consts::TAU / omega.abs())
}

#[cfg(test)]
mod tests {
    use super::super::PointTrajectory;
    use super::super::test_util::check_derivatives;
    use super::*;
    use std::f64::consts::PI;

    /// fig3's right-arm circle: center (0.75, −0.30, 0.30), r0 = 0.10, ω = π, φ = 0.
    fn fig3_right() -> PointTrajectory {
        PointTrajectory::Circle {
            center: Vector3::new(0.75, -0.30, 0.30),
            radius: 0.10,
            omega: PI,
            phase: 0.0,
        }
    }

    #[test]
    fn circle_radius_center_and_period() {
        let traj = fig3_right();
        let center = Vector3::new(0.75, -0.30, 0.30);
        assert_eq!(traj.period(), Some(2.0));
        for i in 0..200 {
            let t = i as f64 * 0.0237;
            let s = traj.sample(t);
            assert!(((s.p - center).norm() - 0.10).abs() < 1e-15, "radius at t = {t}");
            assert_eq!(s.p.x, 0.75, "stays in the plane x = rx");
            assert!((s.v.norm() - 0.10 * PI).abs() < 1e-14, "speed r0 ω");
            assert!((s.a.norm() - 0.10 * PI * PI).abs() < 1e-14, "centripetal r0 ω²");
            assert!(
                (s.a + (s.p - center) * PI * PI).norm() < 1e-14,
                "acceleration points to the centre"
            );
            assert!((traj.sample(t + 2.0).p - s.p).norm() < 1e-14, "periodic");
        }
        // The report's values at t = 0 and a quarter period.
        assert!((traj.sample(0.0).p - Vector3::new(0.75, -0.20, 0.30)).norm() < 1e-15);
        assert!((traj.sample(0.5).p - Vector3::new(0.75, -0.30, 0.40)).norm() < 1e-15);
        // Negative ω: same period, opposite direction.
        let back = PointTrajectory::Circle {
            center,
            radius: 0.1,
            omega: -PI,
            phase: 0.0,
        };
        assert_eq!(back.period(), Some(2.0));
        assert!(back.sample(0.0).v.z < 0.0 && traj.sample(0.0).v.z > 0.0);
    }

    #[test]
    fn circle_with_zero_omega_is_a_still_point() {
        let traj = PointTrajectory::Circle {
            center: Vector3::new(1.0, 2.0, 3.0),
            radius: 0.5,
            omega: 0.0,
            phase: PI,
        };
        assert_eq!(traj.period(), None);
        assert!(traj.validate().is_ok());
        let s = traj.sample(7.0);
        assert!((s.p - Vector3::new(1.0, 1.5, 3.0)).norm() < 1e-15);
        assert_eq!(s.v, Vector3::zeros());
        assert_eq!(s.a.norm(), 0.0);
    }

    #[test]
    fn circle_mirror_is_fig3_left() {
        // PARAMETERS.md fig3 left: [0.75, 0.30 − 0.10 cos(π t), 0.30 + 0.10 sin(π t)].
        let left = fig3_right().mirrored_y();
        for i in 0..100 {
            let t = i as f64 * 0.041;
            let want = Vector3::new(0.75, 0.30 - 0.10 * (PI * t).cos(), 0.30 + 0.10 * (PI * t).sin());
            assert!((left.sample(t).p - want).norm() < 1e-14, "t = {t}");
        }
    }

    #[test]
    fn circle_derivatives_match_finite_differences() {
        let times: Vec<f64> = (0..500).map(|i| -1.0 + i as f64 * 0.0123).collect();
        check_derivatives(&fig3_right(), &times, 0.10 * PI.powi(3), &[]);
        let fast = PointTrajectory::Circle {
            center: Vector3::new(0.2, 0.1, -0.3),
            radius: 0.25,
            omega: -3.0,
            phase: 0.7,
        };
        check_derivatives(&fast, &times, 0.25 * 27.0, &[]);
    }
}
