//! The report's minimum-jerk blend (Eq. 6) and the point-to-point trajectory built on it.

use nalgebra::Vector3;

use super::PointSample;

/// The report's minimum-jerk blend (Eq. 6): with s = (t − t0)/D clamped to [0, 1], returns (b, ḃ, b̈) where
/// b = 10 s³ − 15 s⁴ + 6 s⁵, ḃ = (30 s² − 60 s³ + 30 s⁴)/D and b̈ = (60 s − 180 s² + 120 s³)/D².
///
/// Outside [t0, t0 + D] b is 0 (before) or 1 (after) and both derivatives are zero. Never panics: a duration that
/// is not a positive finite number makes the blend a step at t0 (b = 0 before, 1 from t0 on, zero derivatives);
/// NaN inputs give NaN outputs.
pub fn min_jerk_blend(t: f64, t0: f64, duration: f64) -> (f64, f64, f64) {
    if !(duration > 0.0 && duration.is_finite()) {
        return (if t >= t0 { 1.0 } else { 0.0 }, 0.0, 0.0);
    }
    let s = (t - t0) / duration;
    if s <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if s >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    if s.is_nan() {
        return (f64::NAN, f64::NAN, f64::NAN);
    }
    let s2 = s * s;
    let s3 = s2 * s;
    let b = s3 * (10.0 + s * (-15.0 + 6.0 * s));
    let bd = s2 * (30.0 + s * (-60.0 + 30.0 * s)) / duration;
    let bdd = s * (60.0 + s * (-180.0 + 120.0 * s)) / (duration * duration);
    (b, bd, bdd)
}

/// Eq. 6 applied to a 3-D point: p(t) = start + (end − start) b(t), with its velocity and acceleration
/// (exactly `end` from t0 + duration on).
pub fn min_jerk_point(start: &Vector3<f64>, end: &Vector3<f64>, t: f64, t0: f64, duration: f64) -> PointSample {
    let (b, bd, bdd) = min_jerk_blend(t, t0, duration);
    let d = end - start;
    // b = 1 exactly once arrived: return `end` itself, not start + (end − start), which may round.
    let p = if b == 1.0 { *end } else { start + d * b };
    PointSample {
        p,
        v: d * bd,
        a: d * bdd,
    }
}

#[cfg(test)]
mod tests {
    use super::super::PointTrajectory;
    use super::super::test_util::check_derivatives;
    use super::*;

    #[test]
    fn blend_boundary_conditions() {
        let (t0, d) = (1.0, 2.0);
        let (b, bd, bdd) = min_jerk_blend(t0, t0, d);
        assert_eq!((b, bd, bdd), (0.0, 0.0, 0.0));
        let (b, bd, bdd) = min_jerk_blend(t0 + d, t0, d);
        assert_eq!((b, bd, bdd), (1.0, 0.0, 0.0));
        let (b, _, bdd) = min_jerk_blend(t0 + 0.5 * d, t0, d);
        assert!((b - 0.5).abs() < 1e-15, "b(1/2) = {b}");
        assert!(bdd.abs() < 1e-15, "b''(1/2) = {bdd} (inflection point)");
        // Just inside the ends the polynomial itself tends to the same values (not only the clamp).
        let eps = 1e-9;
        let (b, bd, bdd) = min_jerk_blend(t0 + eps, t0, d);
        assert!(b.abs() < 1e-20 && bd.abs() < 1e-15 && bdd.abs() < 1e-7);
        let (b, bd, bdd) = min_jerk_blend(t0 + d - eps, t0, d);
        assert!((b - 1.0).abs() < 1e-15 && bd.abs() < 1e-13 && bdd.abs() < 1e-7);
        // Outside the interval: clamped.
        assert_eq!(min_jerk_blend(-5.0, t0, d), (0.0, 0.0, 0.0));
        assert_eq!(min_jerk_blend(50.0, t0, d), (1.0, 0.0, 0.0));
        // Peak speed of the blend is 15/8 / D at the midpoint.
        let (_, bd, _) = min_jerk_blend(t0 + 0.5 * d, t0, d);
        assert!((bd - 15.0 / 8.0 / d).abs() < 1e-14);
    }

    #[test]
    fn blend_degenerate_inputs_do_not_panic() {
        assert_eq!(min_jerk_blend(0.0, 1.0, 0.0), (0.0, 0.0, 0.0));
        assert_eq!(min_jerk_blend(1.0, 1.0, 0.0), (1.0, 0.0, 0.0));
        assert_eq!(min_jerk_blend(2.0, 1.0, -3.0), (1.0, 0.0, 0.0));
        assert_eq!(min_jerk_blend(2.0, 1.0, f64::NAN), (1.0, 0.0, 0.0));
        assert_eq!(min_jerk_blend(2.0, 1.0, f64::INFINITY), (1.0, 0.0, 0.0));
        let (b, bd, bdd) = min_jerk_blend(f64::NAN, 1.0, 2.0);
        assert!(b.is_nan() && bd.is_nan() && bdd.is_nan());
        let _ = min_jerk_blend(f64::INFINITY, f64::NEG_INFINITY, f64::MAX);
    }

    #[test]
    fn min_jerk_endpoints_and_midpoint() {
        let start = Vector3::new(0.1, -0.2, 0.3);
        let end = Vector3::new(0.5, 0.4, -0.1);
        let traj = PointTrajectory::MinJerk {
            start,
            end,
            t0: 1.0,
            duration: 2.0,
        };
        assert_eq!(traj.sample(0.0).p, start);
        assert_eq!(traj.sample(1.0).p, start);
        assert_eq!(traj.sample(3.0).p, end);
        assert_eq!(traj.sample(9.0).p, end);
        assert_eq!(traj.sample(9.0).v, Vector3::zeros());
        assert!((traj.sample(2.0).p - (start + end) * 0.5).norm() < 1e-15);
    }

    #[test]
    fn min_jerk_derivatives_match_finite_differences() {
        let traj = PointTrajectory::MinJerk {
            start: Vector3::new(0.84, -0.32, 0.34),
            end: Vector3::new(0.6, 0.1, 0.7),
            t0: 1.0,
            duration: 2.0,
        };
        let mut times: Vec<f64> = (0..400).map(|i| 0.5 + i as f64 * 0.0101).collect();
        for b in [1.0, 3.0] {
            times.extend([b - 1e-3, b - 1e-5, b, b + 1e-5, b + 1e-3]);
        }
        // |Δ| = 0.559 m, max |b'''| = 60/D³.
        let jerk = (Vector3::new(0.6, 0.1, 0.7) - Vector3::new(0.84, -0.32, 0.34)).norm() * 60.0 / 8.0;
        check_derivatives(&traj, &times, jerk, &[1.0, 3.0]);
    }
}
