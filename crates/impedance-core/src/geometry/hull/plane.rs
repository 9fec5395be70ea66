//! qhull's hyperplane arithmetic in 3-d (geom_r.c), operation for operation, so that facet normals, offsets
//! and point distances are qhull's to the bit:
//!
//! - [`setfacetplane`]: `qh_setfacetplane` for a simplicial facet — `qh_sethyperplane_det` (the normal from
//!   2×2 determinants of the vertices relative to the first, `qh_normalize2`, the offset through the first
//!   vertex) and, when a vertex is then further than `qh.DISTround` from the plane, `qh_sethyperplane_gauss`
//!   (`qh_gausselim`, `qh_backnormal`) with `qh_orientoutside`;
//! - [`distplane`]: `qh_distplane` (offset first, then the coordinates in order).
//!
//! qhull's hyperplane is `normal · x + offset = 0`, the normal pointing out of the hull.

use super::precision::Precision;

/// A facet's hyperplane, qhull's `facet->normal` and `facet->offset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Plane {
    pub normal: [f64; 3],
    pub offset: f64,
}

/// qhull's `qh_distplane` (3-d): the signed distance of `point` above `plane`.
pub(crate) fn distplane(point: &[f64; 3], plane: &Plane) -> f64 {
    let n = &plane.normal;
    plane.offset + point[0] * n[0] + point[1] * n[1] + point[2] * n[2]
}

/// qhull's `qh_divzero` (geom2_r.c): `numer / denom` unless the quotient would overflow (`None`, qhull's
/// `zerodiv`).
fn divzero(numer: f64, denom: f64, mindenom1: f64) -> Option<f64> {
    if numer < mindenom1 && numer > -mindenom1 {
        if numer.abs() < denom.abs() {
            Some(numer / denom)
        } else {
            None
        }
    } else {
        let temp = denom / numer;
        if temp > mindenom1 || temp < -mindenom1 {
            Some(numer / denom)
        } else {
            None
        }
    }
}

/// qhull's `qh_normalize2` (3-d, no minimum norm): scale `normal` to unit length, negated unless `toporient`.
fn normalize2(normal: &mut [f64; 3], toporient: bool, prec: &Precision) {
    let mut norm = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    if norm > prec.min_denom {
        if !toporient {
            norm = -norm;
        }
        for c in normal.iter_mut() {
            *c /= norm;
        }
    } else if norm == 0.0 {
        let temp = (1.0_f64 / 3.0).sqrt();
        *normal = [temp; 3];
    } else {
        if !toporient {
            norm = -norm;
        }
        for k in 0..3 {
            match divzero(normal[k], norm, prec.min_denom_1) {
                Some(q) => normal[k] = q,
                None => {
                    // qh_maxabsval: the first coordinate of greatest |value|
                    let mut maxk = 0;
                    let mut maxval = -f64::MAX;
                    for (j, c) in normal.iter().enumerate() {
                        if c.abs() > maxval {
                            maxval = c.abs();
                            maxk = j;
                        }
                    }
                    let temp = if normal[maxk] * norm >= 0.0 { 1.0 } else { -1.0 };
                    *normal = [0.0; 3];
                    normal[maxk] = temp;
                    return;
                }
            }
        }
    }
}

/// qhull's `qh_gausselim` (geom_r.c) on the 2×3 `rows` (partial pivoting; `sign` flips at each row exchange).
/// Returns qhull's `nearzero`: a pivot at most `qh.NEARzero[k]`.
fn gausselim(rows: &mut [[f64; 3]; 2], sign: &mut bool, prec: &Precision) -> bool {
    let (numrow, numcol) = (2, 3);
    let mut nearzero = false;
    for k in 0..numrow {
        let mut pivot_abs = rows[k][k].abs();
        let mut pivoti = k;
        for (i, row) in rows.iter().enumerate().skip(k + 1) {
            let temp = row[k].abs();
            if temp > pivot_abs {
                pivot_abs = temp;
                pivoti = i;
            }
        }
        if pivoti != k {
            rows.swap(pivoti, k);
            *sign = !*sign;
        }
        if pivot_abs <= prec.near_zero[k] {
            nearzero = true;
            if pivot_abs == 0.0 {
                continue;
            }
        }
        let pivotrow = rows[k];
        for row in rows.iter_mut().skip(k + 1) {
            let n = row[k] / pivotrow[k];
            // qhull leaves the eliminated entry row[k] as it was (only the diagonal and above are read)
            for (a, b) in row.iter_mut().zip(pivotrow.iter()).take(numcol).skip(k + 1) {
                *a -= n * b;
            }
        }
    }
    nearzero
}

/// qhull's `qh_backnormal` (geom_r.c): back substitution over the upper-triangular `rows` for the normal
/// `[x0, x1, ±1]`. Returns qhull's `nearzero` (a zero diagonal).
fn backnormal(rows: &[[f64; 3]; 2], sign: bool, normal: &mut [f64; 3], prec: &Precision) -> bool {
    let (numrow, numcol) = (2, 3);
    let unit = if sign { -1.0 } else { 1.0 };
    normal[numcol - 1] = unit;
    let mut zerocol = false;
    for i in (0..numrow).rev() {
        normal[i] = 0.0;
        for j in i + 1..numcol {
            normal[i] -= rows[i][j] * normal[j];
        }
        let diagonal = rows[i][i];
        if diagonal.abs() > prec.min_denom_2 {
            normal[i] /= diagonal;
        } else {
            match divzero(normal[i], diagonal, prec.min_denom_1_2) {
                Some(q) => normal[i] = q,
                None => {
                    zerocol = true;
                    normal[i] = unit;
                    for c in normal.iter_mut().skip(i + 1) {
                        *c = 0.0;
                    }
                }
            }
        }
    }
    zerocol
}

/// qhull's `qh_setfacetplane` for a simplicial 3-d facet whose `facet->vertices` are the points `rows` (in
/// that order: qhull's decreasing vertex ids), with qhull's `facet->toporient`. `interior` is
/// `qh.interior_point` (the initial simplex's centre), which orients a nearly singular facet
/// (`qh_orientoutside`).
pub(crate) fn setfacetplane(rows: [&[f64; 3]; 3], toporient: bool, interior: &[f64; 3], prec: &Precision) -> Plane {
    // qh_sethyperplane_det, dim 3
    let p0 = rows[0];
    let d = |i: usize, k: usize| rows[i][k] - p0[k];
    let det2 = |a1: f64, a2: f64, b1: f64, b2: f64| a1 * b2 - a2 * b1;
    let mut normal = [
        det2(d(2, 1), d(2, 2), d(1, 1), d(1, 2)),
        det2(d(1, 0), d(1, 2), d(2, 0), d(2, 2)),
        det2(d(2, 0), d(2, 1), d(1, 0), d(1, 1)),
    ];
    normalize2(&mut normal, toporient, prec);
    let offset = -(p0[0] * normal[0] + p0[1] * normal[1] + p0[2] * normal[2]);
    let mut nearzero = false;
    for point in rows.iter().skip(1).rev() {
        let dist = offset + (point[0] * normal[0] + point[1] * normal[1] + point[2] * normal[2]);
        if dist > prec.dist_round || dist < -prec.dist_round {
            nearzero = true;
            break;
        }
    }
    if !nearzero {
        return Plane { normal, offset };
    }
    // qh_sethyperplane_gauss on the vertices relative to the first
    let mut m = [[0.0; 3]; 2];
    for (r, point) in m.iter_mut().zip(rows.iter().skip(1)) {
        for k in 0..3 {
            r[k] = point[k] - p0[k];
        }
    }
    let mut sign = toporient;
    let mut nearzero = gausselim(&mut m, &mut sign, prec);
    for (k, row) in m.iter().enumerate().rev() {
        if row[k] < 0.0 {
            sign = !sign;
        }
    }
    let mut normal = [0.0; 3];
    if backnormal(&m, sign, &mut normal, prec) {
        nearzero = true;
    }
    normalize2(&mut normal, true, prec);
    let mut offset = -(p0[0] * normal[0]);
    for k in 1..3 {
        offset -= p0[k] * normal[k];
    }
    let mut plane = Plane { normal, offset };
    // qh_orientoutside
    if nearzero && distplane(interior, &plane) > 0.0 {
        plane.normal = [-normal[0], -normal[1], -normal[2]];
        plane.offset = -offset;
    }
    plane
}

#[cfg(test)]
mod tests {
    use super::super::precision::{Precision, maxmin};
    use super::*;

    fn prec(points: &[[f64; 3]]) -> Precision {
        Precision::new(&maxmin(points))
    }

    /// The determinant normal is (v2 - v0) × (v1 - v0), normalized, through v0; `toporient` negates it.
    #[test]
    fn det_plane_through_the_first_vertex() {
        let pts = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]];
        let p = prec(&pts);
        let interior = [0.25; 3];
        let plane = setfacetplane([&pts[0], &pts[1], &pts[2]], true, &interior, &p);
        // (v2 - v0) × (v1 - v0) = (-1, 0, 1) × (-1, 1, 0) = (-1, -1, -1)
        let s = 3.0_f64.sqrt();
        assert_eq!(plane.normal, [-1.0 / s, -1.0 / s, -1.0 / s]);
        assert_eq!(
            plane.offset,
            -(1.0 * plane.normal[0] + 0.0 * plane.normal[1] + 0.0 * plane.normal[2])
        );
        let flipped = setfacetplane([&pts[0], &pts[1], &pts[2]], false, &interior, &p);
        assert_eq!(flipped.normal, [-plane.normal[0], -plane.normal[1], -plane.normal[2]]);
        assert_eq!(flipped.offset, -plane.offset);
        assert!(distplane(&interior, &flipped) < 0.0);
        for v in &pts[..3] {
            assert!(distplane(v, &plane).abs() <= p.dist_round);
        }
    }

    /// A sliver whose determinant plane misses a vertex by more than DISTround is redone by Gaussian
    /// elimination, oriented away from the interior point when nearly singular.
    #[test]
    fn gauss_plane_for_a_sliver() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1e6, 1e-9, 0.0],
            [2e6, 0.0, 1e-12],
            [0.0, 0.0, 1.0],
            [0.0, 1.0, 0.0],
        ];
        let p = prec(&pts);
        let interior = [5e5, 0.25, 0.25];
        let plane = setfacetplane([&pts[2], &pts[1], &pts[0]], true, &interior, &p);
        let len = plane.normal.iter().map(|c| c * c).sum::<f64>().sqrt();
        assert!((len - 1.0).abs() < 1e-12, "{plane:?}");
        for v in &pts[..3] {
            assert!(distplane(v, &plane).abs() < 1e-6, "{plane:?}");
        }
    }

    /// qh_divzero refuses a quotient that would overflow.
    #[test]
    fn divzero_refuses_overflow() {
        assert_eq!(divzero(1.0, 2.0, f64::MIN_POSITIVE), Some(0.5));
        assert_eq!(divzero(1e300, 1e-300, f64::MIN_POSITIVE), None);
        assert_eq!(divzero(1e-310, 1e-320, f64::MIN_POSITIVE), None);
        assert_eq!(divzero(1e-320, 1e-310, f64::MIN_POSITIVE), Some(1e-320 / 1e-310));
    }
}
