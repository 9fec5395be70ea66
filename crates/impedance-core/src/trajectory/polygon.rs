//! Polygons of minimum-jerk edges (the report's fig6 triangle and square).

use nalgebra::Vector3;

use super::PointSample;
use super::min_jerk::min_jerk_point;

/// Vertices visited in order and then back to the first, each edge a minimum-jerk segment (Eq. 6) of
/// `edge_duration`, the first starting at `t0`, with `hold` seconds of rest at each vertex after arriving
/// (0 = no holds); p0 = `vertices[0]` before t0 and after the last edge (the closing one).
///
/// Edge k (from vertex k to vertex (k + 1) mod n) runs over [t0 + k (D + hold), t0 + k (D + hold) + D].
#[derive(Debug, Clone, PartialEq)]
pub struct Polygon {
    pub vertices: Vec<Vector3<f64>>,
    pub t0: f64,
    pub edge_duration: f64,
    pub hold: f64,
}

impl Polygon {
    /// Regular polygon helpers used by presets: an equilateral triangle / a square (any `sides` ≥ 2) of side `side`
    /// in the YZ plane starting at `start`, going first along y with the sign of `first_dir_y` (−1: towards −y,
    /// +1 or 0: towards +y), then turning by the exterior angle 2π/sides towards +z, so the polygon lies at z ≥
    /// start.z. With `sides` < 2 the polygon is `start` alone (which `validate` rejects).
    ///
    /// PARAMETERS.md fig6: `regular_yz(p, 0.2, 3, -1.0, 1.0, 2.0, 0.0)` is the right arm's triangle,
    /// `regular_yz(p, 0.2, 4, 1.0, 1.0, 2.0, 0.0)` the left arm's square.
    pub fn regular_yz(
        start: Vector3<f64>,
        side: f64,
        sides: usize,
        first_dir_y: f64,
        t0: f64,
        edge_duration: f64,
        hold: f64,
    ) -> Polygon {
        let n = if sides < 2 { 1 } else { sides };
        let sign = if first_dir_y < 0.0 { -1.0 } else { 1.0 };
        // Direction angle in the (y, z) plane: 0 = +y, π = −y. Turning towards +z is clockwise (−) when heading
        // −y and counter-clockwise (+) when heading +y.
        let theta0 = if sign < 0.0 { std::f64::consts::PI } else { 0.0 };
        let turn = sign * std::f64::consts::TAU / n as f64;
        let mut vertices = Vec::with_capacity(n);
        let mut v = start;
        vertices.push(v);
        for k in 0..n - 1 {
            let (sin, cos) = (theta0 + k as f64 * turn).sin_cos();
            v += Vector3::new(0.0, side * cos, side * sin);
            vertices.push(v);
        }
        Polygon {
            vertices,
            t0,
            edge_duration,
            hold,
        }
    }

    /// Time at which the closing edge arrives back at `vertices[0]` (t0 before any edge for < 2 vertices).
    pub fn end_time(&self) -> f64 {
        let n = self.vertices.len();
        if n < 2 {
            return self.t0;
        }
        self.t0 + n as f64 * self.edge_duration + (n - 1) as f64 * self.hold
    }

    /// Position, velocity and acceleration at time t; allocation-free and panic-free on any input (no vertices:
    /// zeros; one vertex or non-positive edge duration: at rest on a vertex).
    pub fn sample(&self, t: f64) -> PointSample {
        let n = self.vertices.len();
        let Some(&first) = self.vertices.first() else {
            return PointSample::at_rest(Vector3::zeros());
        };
        let slot = self.edge_duration + self.hold.max(0.0);
        if n < 2 || t.is_nan() || t < self.t0 || !(slot > 0.0 && slot.is_finite()) {
            return PointSample::at_rest(first);
        }
        let k = ((t - self.t0) / slot).floor();
        if k.is_nan() || k >= n as f64 {
            return PointSample::at_rest(first);
        }
        let k = k as usize; // 0 ≤ k < n here.
        let start = self.vertices[k];
        let end = self.vertices[(k + 1) % n];
        min_jerk_point(&start, &end, t, self.t0 + k as f64 * slot, self.edge_duration)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_util::check_derivatives;
    use super::super::{PointTrajectory, TrajectoryError};
    use super::*;

    fn close(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
        (a - b).norm() <= tol
    }

    #[test]
    fn regular_yz_reproduces_fig6_vertices() {
        let right = Vector3::new(0.84, -0.32, 0.34);
        let tri = Polygon::regular_yz(right, 0.2, 3, -1.0, 1.0, 2.0, 0.0);
        let want = [
            right,
            right + Vector3::new(0.0, -0.2, 0.0),
            right + Vector3::new(0.0, -0.1, 0.1732051),
        ];
        assert_eq!(tri.vertices.len(), 3);
        for (i, (got, want)) in tri.vertices.iter().zip(&want).enumerate() {
            assert!(close(got, want, 1e-6), "triangle vertex {i}: {got:?} vs {want:?}");
        }
        assert_eq!((tri.t0, tri.edge_duration, tri.hold), (1.0, 2.0, 0.0));
        assert_eq!(tri.end_time(), 7.0, "PARAMETERS.md: the triangle ends at 7");

        let left = Vector3::new(0.84, 0.32, 0.34);
        let sq = Polygon::regular_yz(left, 0.2, 4, 1.0, 1.0, 2.0, 0.0);
        let want = [
            left,
            left + Vector3::new(0.0, 0.2, 0.0),
            left + Vector3::new(0.0, 0.2, 0.2),
            left + Vector3::new(0.0, 0.0, 0.2),
        ];
        assert_eq!(sq.vertices.len(), 4);
        for (i, (got, want)) in sq.vertices.iter().zip(&want).enumerate() {
            assert!(close(got, want, 1e-6), "square vertex {i}: {got:?} vs {want:?}");
        }
        assert_eq!(sq.end_time(), 9.0);

        // Regular: all sides equal and the closing edge too.
        for poly in [&tri, &sq] {
            let n = poly.vertices.len();
            for k in 0..n {
                let side = (poly.vertices[(k + 1) % n] - poly.vertices[k]).norm();
                assert!((side - 0.2).abs() < 1e-12, "side {k} = {side}");
                assert!(poly.vertices[k].x == poly.vertices[0].x, "in the YZ plane");
                assert!(poly.vertices[k].z >= poly.vertices[0].z - 1e-15, "turns towards +z");
            }
        }
        // Degenerate requests do not panic.
        assert_eq!(
            Polygon::regular_yz(left, 0.2, 0, 1.0, 0.0, 1.0, 0.0).vertices,
            vec![left]
        );
        assert_eq!(
            Polygon::regular_yz(left, 0.2, 2, f64::NAN, 0.0, 1.0, 0.0)
                .vertices
                .len(),
            2
        );
    }

    #[test]
    fn polygon_visits_vertices_on_time_and_returns() {
        for hold in [0.0, 0.5] {
            let start = Vector3::new(0.84, 0.32, 0.34);
            let poly = Polygon::regular_yz(start, 0.2, 4, 1.0, 1.0, 2.0, hold);
            let traj = PointTrajectory::Polygon(poly.clone());
            let n = poly.vertices.len();
            assert_eq!(traj.sample(-3.0).p, start, "before t0");
            assert_eq!(traj.sample(1.0).p, start, "at t0");
            for k in 1..=n {
                let arrive = 1.0 + k as f64 * 2.0 + (k - 1) as f64 * hold;
                let want = poly.vertices[k % n];
                for t in [arrive, arrive + 0.5 * hold] {
                    let s = traj.sample(t);
                    assert!(
                        close(&s.p, &want, 1e-12),
                        "hold {hold}: vertex {} at t = {t}: {:?}",
                        k % n,
                        s.p
                    );
                    assert!(s.v.norm() < 1e-12 && s.a.norm() < 1e-9, "at rest on arrival");
                }
                // Halfway along edge k − 1 the point is at the edge's midpoint.
                let mid = arrive - 1.0;
                let want_mid = (poly.vertices[k - 1] + want) * 0.5;
                assert!(
                    close(&traj.sample(mid).p, &want_mid, 1e-12),
                    "midpoint of edge {}",
                    k - 1
                );
            }
            assert_eq!(poly.end_time(), 9.0 + 3.0 * hold);
            for t in [poly.end_time(), poly.end_time() + 0.1, 100.0, f64::INFINITY] {
                let s = traj.sample(t);
                assert_eq!(s.p, start, "back to the start after the closing edge (t = {t})");
                assert_eq!(s.v, Vector3::zeros());
            }
        }
    }

    #[test]
    fn polygon_derivatives_match_finite_differences() {
        for hold in [0.0, 0.3] {
            let right = Vector3::new(0.84, -0.32, 0.34);
            let poly = Polygon::regular_yz(right, 0.2, 3, -1.0, 1.0, 2.0, hold);
            let mut kinks = Vec::new();
            for k in 0..3 {
                let t = 1.0 + k as f64 * (2.0 + hold);
                kinks.extend([t, t + 2.0]);
            }
            let mut times: Vec<f64> = (0..800).map(|i| 0.5 + i as f64 * 0.01013).collect();
            for &b in &kinks {
                times.extend([b - 1e-3, b - 1e-5, b, b + 1e-5, b + 1e-3]);
            }
            // max |p'''| of one edge: side · 60/D³.
            check_derivatives(&PointTrajectory::Polygon(poly), &times, 0.2 * 60.0 / 8.0, &kinks);
        }
    }

    #[test]
    fn polygon_degenerate_inputs_do_not_panic() {
        let empty = Polygon {
            vertices: vec![],
            t0: 0.0,
            edge_duration: 1.0,
            hold: 0.0,
        };
        let zeros = PointSample::at_rest(Vector3::zeros());
        for t in [-1.0, 0.5, 1e300, f64::NAN] {
            assert_eq!(empty.sample(t), zeros);
        }
        let p = Vector3::new(1.0, 2.0, 3.0);
        let one = Polygon {
            vertices: vec![p],
            t0: 0.0,
            edge_duration: 1.0,
            hold: 0.0,
        };
        assert_eq!(one.sample(0.5).p, p);
        for (d, h) in [
            (0.0, 0.0),
            (-1.0, 0.0),
            (f64::NAN, 0.0),
            (1.0, f64::NAN),
            (1.0, -5.0),
            (f64::INFINITY, 0.0),
        ] {
            let poly = Polygon {
                vertices: vec![p, -p, p * 2.0],
                t0: 0.0,
                edge_duration: d,
                hold: h,
            };
            for t in [-1.0, 0.0, 0.5, 3.0, 1e300, f64::NAN, f64::INFINITY] {
                let _ = poly.sample(t);
            }
            assert!(PointTrajectory::Polygon(poly).validate().is_err());
        }
        let huge = Polygon {
            vertices: vec![p, -p],
            t0: -1e308,
            edge_duration: 1e-300,
            hold: 0.0,
        };
        assert_eq!(huge.sample(1e308).p, p);
        match PointTrajectory::Polygon(one).validate() {
            Err(TrajectoryError::Invalid { field, .. }) => assert_eq!(field, "vertices"),
            other => panic!("{other:?}"),
        }
    }
}
