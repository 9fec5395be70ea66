//! Virtual trajectories: the targets p0(t) and q0(t) (with their first two derivatives) that the impedance
//! controllers pull the arms towards — the report's minimum-jerk blend (Eq. 6), circle (Eq. 7) and the fig6
//! polygons of minimum-jerk edges, plus constant targets.
//!
//! Sampling never allocates and never panics, whatever the numbers; `validate` says what is wrong with a
//! trajectory (field and value) before it is used.

mod circle;
mod joint;
mod min_jerk;
mod polygon;

use nalgebra::Vector3;

pub use circle::{circle_period, circle_point};
pub use joint::JointTrajectory;
pub use min_jerk::{min_jerk_blend, min_jerk_point};
pub use polygon::Polygon;

/// Position, velocity and acceleration of a 3-D point at one instant (world frame, m, m/s, m/s²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSample {
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
}

impl PointSample {
    /// A point at rest.
    pub fn at_rest(p: Vector3<f64>) -> PointSample {
        PointSample {
            p,
            v: Vector3::zeros(),
            a: Vector3::zeros(),
        }
    }
}

/// A task-space target p0(t).
#[derive(Debug, Clone, PartialEq)]
pub enum PointTrajectory {
    /// A fixed point (also what a dragged target becomes).
    Constant { p: Vector3<f64> },
    /// Eq. 6 from `start` to `end` over [t0, t0 + duration].
    MinJerk {
        start: Vector3<f64>,
        end: Vector3<f64>,
        t0: f64,
        duration: f64,
    },
    /// Eq. 7: p0(t) = [rx, ry + r0 cos(ωt + φ), rz + r0 sin(ωt + φ)] with center = (rx, ry, rz), radius r0.
    /// ω = 0 is allowed: a still point at angle φ (no period).
    Circle {
        center: Vector3<f64>,
        radius: f64,
        omega: f64,
        phase: f64,
    },
    /// Minimum-jerk edges (Eq. 6) around a closed polygon.
    Polygon(Polygon),
}

impl PointTrajectory {
    /// p0, ṗ0, p̈0 at time t: constant, Eq. 6 ([`min_jerk_point`]), Eq. 7 ([`circle_point`]) or a polygon's edge.
    /// No allocation; no panic on unvalidated input (a polygon with no vertices gives zeros).
    pub fn sample(&self, t: f64) -> PointSample {
        match self {
            PointTrajectory::Constant { p } => PointSample::at_rest(*p),
            PointTrajectory::MinJerk {
                start,
                end,
                t0,
                duration,
            } => min_jerk_point(start, end, t, *t0, *duration),
            PointTrajectory::Circle {
                center,
                radius,
                omega,
                phase,
            } => circle_point(center, *radius, *omega, *phase, t),
            PointTrajectory::Polygon(poly) => poly.sample(t),
        }
    }

    /// Period for periodic targets (circle: 2π/|ω|, None when ω = 0), None otherwise.
    pub fn period(&self) -> Option<f64> {
        match self {
            PointTrajectory::Circle { omega, .. } => circle_period(*omega),
            _ => None,
        }
    }

    /// Checks: every number finite, duration > 0, radius ≥ 0 (ω may be 0: a still point), a polygon has ≥ 2
    /// vertices, edge_duration > 0 and hold ≥ 0. The error names the first offending field.
    pub fn validate(&self) -> Result<(), TrajectoryError> {
        match self {
            PointTrajectory::Constant { p } => check_vec("p", p),
            PointTrajectory::MinJerk {
                start,
                end,
                t0,
                duration,
            } => {
                check_vec("start", start)?;
                check_vec("end", end)?;
                check_finite("t0", *t0)?;
                check_positive("duration", *duration)
            }
            PointTrajectory::Circle {
                center,
                radius,
                omega,
                phase,
            } => {
                check_vec("center", center)?;
                check_finite("radius", *radius)?;
                if *radius < 0.0 {
                    return Err(TrajectoryError::invalid("radius", radius, "must be ≥ 0"));
                }
                check_finite("omega", *omega)?;
                check_finite("phase", *phase)
            }
            PointTrajectory::Polygon(poly) => {
                if poly.vertices.len() < 2 {
                    return Err(TrajectoryError::invalid(
                        "vertices",
                        format!("{} vertices", poly.vertices.len()),
                        "a polygon needs at least 2 vertices",
                    ));
                }
                for (i, v) in poly.vertices.iter().enumerate() {
                    check_vec(&format!("vertices[{i}]"), v)?;
                }
                check_finite("t0", poly.t0)?;
                check_positive("edge_duration", poly.edge_duration)?;
                check_finite("hold", poly.hold)?;
                if poly.hold < 0.0 {
                    return Err(TrajectoryError::invalid("hold", poly.hold, "must be ≥ 0"));
                }
                Ok(())
            }
        }
    }

    /// Points of the path ahead, for drawing: `n` samples of p over [t, t + horizon] (evenly spaced, both ends
    /// included; n = 1 gives p(t) alone). Clears `out` first; allocates only if `out` lacks capacity.
    pub fn preview(&self, t: f64, horizon: f64, n: usize, out: &mut Vec<Vector3<f64>>) {
        out.clear();
        match n {
            0 => {}
            1 => out.push(self.sample(t).p),
            _ => {
                let dt = horizon / (n - 1) as f64;
                out.extend((0..n).map(|i| self.sample(t + i as f64 * dt).p));
            }
        }
    }

    /// The same target mirrored right → left (PARAMETERS.md: task-space points change the sign of y). A circle
    /// stays a circle of Eq. 7 with ω → −ω and φ → π − φ (so that y − ry flips while z keeps its course).
    pub fn mirrored_y(&self) -> PointTrajectory {
        let m = |v: &Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
        match self {
            PointTrajectory::Constant { p } => PointTrajectory::Constant { p: m(p) },
            PointTrajectory::MinJerk {
                start,
                end,
                t0,
                duration,
            } => PointTrajectory::MinJerk {
                start: m(start),
                end: m(end),
                t0: *t0,
                duration: *duration,
            },
            PointTrajectory::Circle {
                center,
                radius,
                omega,
                phase,
            } => PointTrajectory::Circle {
                center: m(center),
                radius: *radius,
                omega: -omega,
                phase: std::f64::consts::PI - phase,
            },
            PointTrajectory::Polygon(poly) => PointTrajectory::Polygon(Polygon {
                vertices: poly.vertices.iter().map(m).collect(),
                ..poly.clone()
            }),
        }
    }
}

/// What is wrong with a trajectory, naming the field (e.g. "duration", "radius", `vertices[2].y`, `end[3]`) and
/// the value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    #[error("{field}: {message} (got {value})")]
    Invalid {
        field: String,
        value: String,
        message: String,
    },
}

impl TrajectoryError {
    /// An [`TrajectoryError::Invalid`] from displayable parts.
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, message: impl Into<String>) -> Self {
        TrajectoryError::Invalid {
            field: field.into(),
            value: value.to_string(),
            message: message.into(),
        }
    }

    /// The offending field's name.
    pub fn field(&self) -> &str {
        match self {
            TrajectoryError::Invalid { field, .. } => field,
        }
    }
}

pub(crate) fn check_finite(field: &str, value: f64) -> Result<(), TrajectoryError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(TrajectoryError::invalid(field, value, "must be finite"))
    }
}

pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), TrajectoryError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::invalid(
            field,
            value,
            "must be a positive finite number",
        ))
    }
}

fn check_vec(field: &str, v: &Vector3<f64>) -> Result<(), TrajectoryError> {
    for (axis, value) in ["x", "y", "z"].iter().zip(v.iter()) {
        if !value.is_finite() {
            return Err(TrajectoryError::invalid(
                format!("{field}.{axis}"),
                value,
                "must be finite",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod test_util {
    use super::PointTrajectory;

    /// Checks v and a against central finite differences of p at each time:
    /// v ≈ (p(t+h) − p(t−h)) / 2h and a ≈ (p(t+h) − 2 p(t) + p(t−h)) / h², with h = 1e-4 s.
    ///
    /// Error budget (|p| ≤ ~1.5 m, ε = 2.2e-16): velocity truncation h²/6·|p'''| ≲ 1e-8 for |p'''| ≤ 7 m/s³,
    /// rounding ε|p|/h ≈ 3e-12 → tolerance 1e-7. Acceleration truncation h²/12·|p''''| ≲ 1e-8, rounding
    /// 4ε|p|/h² ≈ 1.3e-7 → tolerance 1e-6 (h = 1e-4 balances the two; h = 1e-5 would make rounding 1e-5).
    /// Within h of a `kink` (a time where p''' jumps: min-jerk starts and ends, which are C² rest points) the
    /// second difference picks up h·(p'''₊ − p'''₋)/6, so the acceleration tolerance there adds h·jerk_max/3.
    pub fn check_derivatives(traj: &PointTrajectory, times: &[f64], jerk_max: f64, kinks: &[f64]) {
        let h = 1e-4;
        for &t in times {
            let s = traj.sample(t);
            let (pp, pm) = (traj.sample(t + h).p, traj.sample(t - h).p);
            let fd_v = (pp - pm) / (2.0 * h);
            let fd_a = (pp - 2.0 * s.p + pm) / (h * h);
            let near_kink = kinks.iter().any(|k| (t - k).abs() <= h);
            let tol_a = 1e-6 + if near_kink { h * jerk_max / 3.0 } else { 0.0 };
            let (ev, ea) = ((fd_v - s.v).norm(), (fd_a - s.a).norm());
            assert!(
                ev < 1e-7,
                "t = {t}: v = {:?}, finite difference {fd_v:?} (|Δ| = {ev:e})",
                s.v
            );
            assert!(
                ea < tol_a,
                "t = {t}: a = {:?}, finite difference {fd_a:?} (|Δ| = {ea:e} ≥ {tol_a:e})",
                s.a
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(t: &PointTrajectory) -> String {
        t.validate().map_or_else(|e| e.field().to_string(), |()| "ok".into())
    }

    #[test]
    fn validate_errors_name_their_field() {
        let v = Vector3::new(0.1, 0.2, 0.3);
        let nan_y = Vector3::new(0.0, f64::NAN, 0.0);
        assert_eq!(field(&PointTrajectory::Constant { p: v }), "ok");
        assert_eq!(
            field(&PointTrajectory::Constant {
                p: Vector3::new(f64::INFINITY, 0.0, 0.0)
            }),
            "p.x"
        );
        let mj = |start, end, t0, duration| PointTrajectory::MinJerk {
            start,
            end,
            t0,
            duration,
        };
        assert_eq!(field(&mj(v, v, 0.0, 1.0)), "ok");
        assert_eq!(field(&mj(nan_y, v, 0.0, 1.0)), "start.y");
        assert_eq!(field(&mj(v, Vector3::new(0.0, 0.0, f64::NAN), 0.0, 1.0)), "end.z");
        assert_eq!(field(&mj(v, v, f64::NAN, 1.0)), "t0");
        assert_eq!(field(&mj(v, v, 0.0, 0.0)), "duration");
        assert_eq!(field(&mj(v, v, 0.0, f64::INFINITY)), "duration");
        let c = |center, radius, omega, phase| PointTrajectory::Circle {
            center,
            radius,
            omega,
            phase,
        };
        assert_eq!(field(&c(v, 0.1, 1.0, 0.0)), "ok");
        assert_eq!(field(&c(v, 0.0, 0.0, 0.0)), "ok");
        assert_eq!(field(&c(nan_y, 0.1, 1.0, 0.0)), "center.y");
        assert_eq!(field(&c(v, -0.1, 1.0, 0.0)), "radius");
        assert_eq!(field(&c(v, f64::NAN, 1.0, 0.0)), "radius");
        assert_eq!(field(&c(v, 0.1, f64::INFINITY, 0.0)), "omega");
        assert_eq!(field(&c(v, 0.1, 1.0, f64::NAN)), "phase");
        let poly = |vertices, t0, edge_duration, hold| {
            PointTrajectory::Polygon(Polygon {
                vertices,
                t0,
                edge_duration,
                hold,
            })
        };
        assert_eq!(field(&poly(vec![v, v * 2.0, nan_y], 0.0, 1.0, 0.0)), "vertices[2].y");
        assert_eq!(field(&poly(vec![v], 0.0, 1.0, 0.0)), "vertices");
        assert_eq!(field(&poly(vec![], 0.0, 1.0, 0.0)), "vertices");
        assert_eq!(field(&poly(vec![v, -v], f64::NAN, 1.0, 0.0)), "t0");
        assert_eq!(field(&poly(vec![v, -v], 0.0, -1.0, 0.0)), "edge_duration");
        assert_eq!(field(&poly(vec![v, -v], 0.0, 1.0, -0.5)), "hold");
        assert_eq!(field(&poly(vec![v, -v], 0.0, 1.0, f64::NAN)), "hold");
        assert_eq!(field(&poly(vec![v, -v], 0.0, 1.0, 0.5)), "ok");
        let err = c(v, -0.1, 1.0, 0.0).validate().unwrap_err();
        assert_eq!(err.to_string(), "radius: must be ≥ 0 (got -0.1)");
        let err = poly(vec![v, v * 2.0, nan_y], 0.0, 1.0, 0.0).validate().unwrap_err();
        assert_eq!(err.to_string(), "vertices[2].y: must be finite (got NaN)");
    }

    #[test]
    fn constant_is_at_rest_and_checks_derivatives() {
        let p = Vector3::new(0.84, -0.32, 0.34);
        let traj = PointTrajectory::Constant { p };
        assert_eq!(traj.sample(-1.0), PointSample::at_rest(p));
        assert_eq!(traj.sample(1e9), PointSample::at_rest(p));
        assert_eq!(traj.period(), None);
        let times: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
        test_util::check_derivatives(&traj, &times, 0.0, &[]);
    }

    #[test]
    fn preview_samples_the_path_ahead() {
        let traj = PointTrajectory::Circle {
            center: Vector3::new(0.75, -0.3, 0.3),
            radius: 0.1,
            omega: std::f64::consts::PI,
            phase: 0.0,
        };
        let mut out = vec![Vector3::zeros(); 3];
        traj.preview(0.5, 1.0, 5, &mut out);
        assert_eq!(out.len(), 5);
        for (i, p) in out.iter().enumerate() {
            assert_eq!(*p, traj.sample(0.5 + 0.25 * i as f64).p);
        }
        traj.preview(0.5, 1.0, 1, &mut out);
        assert_eq!(out, vec![traj.sample(0.5).p]);
        traj.preview(0.5, 1.0, 0, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn sampling_garbage_does_not_panic() {
        let nan = f64::NAN;
        let v = Vector3::new(nan, f64::INFINITY, -1e308);
        let cases = [
            PointTrajectory::Constant { p: v },
            PointTrajectory::MinJerk {
                start: v,
                end: -v,
                t0: nan,
                duration: nan,
            },
            PointTrajectory::Circle {
                center: v,
                radius: -1.0,
                omega: f64::INFINITY,
                phase: nan,
            },
            PointTrajectory::Polygon(Polygon {
                vertices: vec![],
                t0: nan,
                edge_duration: 0.0,
                hold: -1.0,
            }),
            PointTrajectory::Polygon(Polygon {
                vertices: vec![v, -v],
                t0: nan,
                edge_duration: nan,
                hold: nan,
            }),
        ];
        let mut out = Vec::new();
        for traj in &cases {
            for t in [nan, f64::INFINITY, f64::NEG_INFINITY, 0.0, 1e300] {
                let _ = traj.sample(t);
                let _ = traj.period();
                let _ = traj.mirrored_y();
                traj.preview(t, nan, 4, &mut out);
            }
            assert!(traj.validate().is_err());
        }
    }

    #[test]
    fn mirrored_polygon_changes_sign_of_y() {
        let right = Polygon::regular_yz(Vector3::new(0.84, -0.32, 0.34), 0.2, 3, -1.0, 1.0, 2.0, 0.0);
        let left = PointTrajectory::Polygon(right.clone()).mirrored_y();
        let right = PointTrajectory::Polygon(right);
        for i in 0..100 {
            let t = i as f64 * 0.09;
            let (r, l) = (right.sample(t), left.sample(t));
            assert_eq!((l.p.x, l.p.y, l.p.z), (r.p.x, -r.p.y, r.p.z));
            assert_eq!((l.v.y, l.a.y), (-r.v.y, -r.a.y));
        }
    }
}
