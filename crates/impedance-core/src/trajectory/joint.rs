//! Joint-space virtual trajectories q0(t) (the report's fig2 uses Eq. 6 per joint).

use super::min_jerk::min_jerk_blend;
use super::{TrajectoryError, check_finite, check_positive};

/// A joint-space target q0(t) with q̇0 and q̈0.
#[derive(Debug, Clone, PartialEq)]
pub enum JointTrajectory {
    /// A fixed posture (q̇0 = q̈0 = 0).
    Constant { q: Vec<f64> },
    /// Eq. 6 per joint from `start` to `end` over [t0, t0 + duration].
    MinJerk {
        start: Vec<f64>,
        end: Vec<f64>,
        t0: f64,
        duration: f64,
    },
}

impl JointTrajectory {
    /// Number of joints: `q.len()`, or `start.len()` for a minimum-jerk trajectory.
    pub fn dim(&self) -> usize {
        match self {
            JointTrajectory::Constant { q } => q.len(),
            JointTrajectory::MinJerk { start, .. } => start.len(),
        }
    }

    /// Writes q0, q̇0, q̈0 (each of length dim()) at time t, using Eq. 6 for `MinJerk`; no allocation.
    ///
    /// Never panics: entries of a slice beyond dim() are set to 0, and slices shorter than dim() get their first
    /// entries only. On an unvalidated `MinJerk` whose `end` is shorter than `start`, the missing joints rest at
    /// `start`.
    pub fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        qd.fill(0.0);
        qdd.fill(0.0);
        match self {
            JointTrajectory::Constant { q: q0 } => {
                for (i, qi) in q.iter_mut().enumerate() {
                    *qi = q0.get(i).copied().unwrap_or(0.0);
                }
            }
            JointTrajectory::MinJerk {
                start,
                end,
                t0,
                duration,
            } => {
                let (b, bd, bdd) = min_jerk_blend(t, *t0, *duration);
                for (i, qi) in q.iter_mut().enumerate() {
                    *qi = match (start.get(i), end.get(i)) {
                        (Some(_), Some(e)) if b == 1.0 => *e,
                        (Some(s), Some(e)) => s + (e - s) * b,
                        (Some(s), None) => *s,
                        _ => 0.0,
                    };
                }
                let n = start.len().min(end.len());
                for (i, (s, e)) in start.iter().zip(end).enumerate().take(n) {
                    let d = e - s;
                    if let Some(v) = qd.get_mut(i) {
                        *v = d * bd;
                    }
                    if let Some(a) = qdd.get_mut(i) {
                        *a = d * bdd;
                    }
                }
            }
        }
    }

    /// Checks: finite numbers, duration > 0, `end` as long as `start`.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        match self {
            JointTrajectory::Constant { q } => {
                for (i, v) in q.iter().enumerate() {
                    check_finite(&format!("q[{i}]"), *v)?;
                }
            }
            JointTrajectory::MinJerk {
                start,
                end,
                t0,
                duration,
            } => {
                for (i, v) in start.iter().enumerate() {
                    check_finite(&format!("start[{i}]"), *v)?;
                }
                if end.len() != start.len() {
                    return Err(TrajectoryError::invalid(
                        "end",
                        format!("{} values", end.len()),
                        format!("must have as many values as start ({})", start.len()),
                    ));
                }
                for (i, v) in end.iter().enumerate() {
                    check_finite(&format!("end[{i}]"), *v)?;
                }
                check_finite("t0", *t0)?;
                check_positive("duration", *duration)?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// PARAMETERS.md fig2, right arm.
    fn fig2_right() -> JointTrajectory {
        JointTrajectory::MinJerk {
            start: vec![-0.314, 0.1, 1.571, 1.571, 0.393, 1.571, -1.571],
            end: vec![-0.105, 0.033, 0.524, 0.524, 0.131, 0.524, -0.524],
            t0: 1.0,
            duration: 2.0,
        }
    }

    #[test]
    fn joint_sample_fills_slices_of_dim() {
        let traj = fig2_right();
        assert_eq!(traj.dim(), 7);
        assert!(traj.validate().is_ok());
        let (mut q, mut qd, mut qdd) = ([9.0; 7], [9.0; 7], [9.0; 7]);
        traj.sample(0.0, &mut q, &mut qd, &mut qdd);
        assert_eq!(q, [-0.314, 0.1, 1.571, 1.571, 0.393, 1.571, -1.571]);
        assert_eq!((qd, qdd), ([0.0; 7], [0.0; 7]));
        traj.sample(5.0, &mut q, &mut qd, &mut qdd);
        assert_eq!(q, [-0.105, 0.033, 0.524, 0.524, 0.131, 0.524, -0.524]);
        assert_eq!((qd, qdd), ([0.0; 7], [0.0; 7]));
        traj.sample(2.0, &mut q, &mut qd, &mut qdd);
        assert!((q[2] - 0.5 * (1.571 + 0.524)).abs() < 1e-15);
        assert!(
            (qd[2] - (0.524 - 1.571) * 15.0 / 16.0).abs() < 1e-14,
            "peak speed Δ · 15/(8D)"
        );

        let c = JointTrajectory::Constant { q: vec![0.1, 0.2, 0.3] };
        assert_eq!(c.dim(), 3);
        let (mut q, mut qd, mut qdd) = ([9.0; 3], [9.0; 3], [9.0; 3]);
        c.sample(1.0, &mut q, &mut qd, &mut qdd);
        assert_eq!((q, qd, qdd), ([0.1, 0.2, 0.3], [0.0; 3], [0.0; 3]));
    }

    #[test]
    fn joint_sample_wrong_lengths_do_not_panic() {
        let traj = fig2_right();
        let (mut q, mut qd, mut qdd) = ([9.0; 3], [9.0; 9], [9.0; 0]);
        traj.sample(2.0, &mut q, &mut qd, &mut qdd);
        assert_eq!(&qd[7..], &[0.0, 0.0]);
        let bad = JointTrajectory::MinJerk {
            start: vec![1.0, 2.0],
            end: vec![3.0],
            t0: 0.0,
            duration: 0.0,
        };
        let (mut q, mut qd, mut qdd) = ([9.0; 3], [9.0; 3], [9.0; 3]);
        bad.sample(1.0, &mut q, &mut qd, &mut qdd);
        assert_eq!(q, [3.0, 2.0, 0.0]);
        assert_eq!((qd, qdd), ([0.0; 3], [0.0; 3]));
        assert!(bad.validate().is_err());
    }

    #[test]
    fn joint_derivatives_match_finite_differences() {
        // Same step and tolerance reasoning as `test_util::check_derivatives` (h = 1e-4; |q| ≤ 1.6 rad).
        let traj = fig2_right();
        let h = 1e-4;
        let (mut q, mut qd, mut qdd) = ([0.0; 7], [0.0; 7], [0.0; 7]);
        let (mut qp, mut qm, mut scratch) = ([0.0; 7], [0.0; 7], [0.0; 7]);
        let mut scratch2 = [0.0; 7];
        let mut times: Vec<f64> = (0..400).map(|i| 0.5 + i as f64 * 0.0101).collect();
        times.extend([1.0 - 1e-5, 1.0, 1.0 + 1e-5, 3.0 - 1e-5, 3.0, 3.0 + 1e-5]);
        for &t in &times {
            traj.sample(t, &mut q, &mut qd, &mut qdd);
            traj.sample(t + h, &mut qp, &mut scratch, &mut scratch2);
            traj.sample(t - h, &mut qm, &mut scratch, &mut scratch2);
            let near_kink = (t - 1.0).abs() <= h || (t - 3.0).abs() <= h;
            // max |q'''| = max |Δq| · 60/D³ with max |Δq| = 1.047 rad.
            let jerk = 1.047 * 60.0 / 8.0;
            for i in 0..7 {
                let fd_v = (qp[i] - qm[i]) / (2.0 * h);
                let fd_a = (qp[i] - 2.0 * q[i] + qm[i]) / (h * h);
                let tol_a = 1e-6 + if near_kink { h * jerk / 3.0 } else { 0.0 };
                assert!(
                    (fd_v - qd[i]).abs() < 1e-7,
                    "t = {t}, joint {i}: qd {} vs fd {fd_v}",
                    qd[i]
                );
                assert!(
                    (fd_a - qdd[i]).abs() < tol_a,
                    "t = {t}, joint {i}: qdd {} vs fd {fd_a}",
                    qdd[i]
                );
            }
        }
    }

    #[test]
    fn joint_validate_names_fields() {
        let field = |t: JointTrajectory| match t.validate() {
            Err(TrajectoryError::Invalid { field, .. }) => field,
            Ok(()) => "ok".into(),
        };
        let mut end = vec![0.0; 7];
        end[3] = f64::NAN;
        let mk = |end: Vec<f64>, t0: f64, duration: f64| JointTrajectory::MinJerk {
            start: vec![0.0; 7],
            end,
            t0,
            duration,
        };
        assert_eq!(field(mk(end, 0.0, 1.0)), "end[3]");
        assert_eq!(field(mk(vec![0.0; 6], 0.0, 1.0)), "end");
        assert_eq!(field(mk(vec![0.0; 7], 0.0, 0.0)), "duration");
        assert_eq!(field(mk(vec![0.0; 7], f64::INFINITY, 1.0)), "t0");
        assert_eq!(
            field(JointTrajectory::Constant {
                q: vec![0.0, f64::NEG_INFINITY]
            }),
            "q[1]"
        );
        assert_eq!(field(mk(vec![0.0; 7], 0.0, 1.0)), "ok");
        let err = mk(vec![0.0; 7], 0.0, -2.0).validate().unwrap_err();
        assert_eq!(err.to_string(), "duration: must be a positive finite number (got -2)");
    }
}
