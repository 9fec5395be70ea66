//! The primitive colliders — plane, sphere, capsule and box pairs with closed-form contacts — with the geometry
//! MuJoCo 4.0.1's `engine_collision_primitive.c` uses, so points, normals and distances are MuJoCo's:
//!
//! - a contact's point lies midway between the two surfaces along the normal, the normal points from the first
//!   geom (the one of lower type: plane < sphere < capsule < box) to the second;
//! - a pair farther apart than `margin` gives no contact;
//! - a capsule is the set of points within its radius of its axis segment (half-length `size[1]` along local z);
//!   against a plane it is its two end spheres, each contact's frame aligned with the axis;
//! - a box against a plane gives its (at most 4) corners below `margin` that face the plane, in corner order
//!   x, then y, then z (− before +).
//!
//! Each function appends to a [`ContactBuffer`] and returns how many contacts it appended (fewer when the buffer is
//! full, which the buffer counts in [`ContactBuffer::dropped`]).

use super::{Contact, ContactBuffer, GeomPose};
use nalgebra::Vector3;

/// MuJoCo's `mjMINVAL`: below this a length counts as zero.
pub const MIN_VAL: f64 = 1e-15;

/// `v / |v|`, or (1, 0, 0) when |v| < [`MIN_VAL`] (MuJoCo's `mju_normalize3`), with the length.
pub fn normalize_or_x(v: Vector3<f64>) -> (Vector3<f64>, f64) {
    let n = v.norm();
    if n < MIN_VAL { (Vector3::x(), n) } else { (v / n, n) }
}

fn push(out: &mut ContactBuffer, dist_m: f64, pos_m: Vector3<f64>, normal: Vector3<f64>, hint: Vector3<f64>) -> usize {
    usize::from(out.push(Contact {
        dist_m,
        pos_m,
        normal,
        tangent_hint: hint,
    }))
}

/// A sphere of radius `radius` at `center` against the plane through `plane.pos_m` with normal `plane`'s z axis
/// (the plane is infinite on its front side: MuJoCo's planes are one-sided half-spaces).
fn plane_point_sphere(
    plane: &GeomPose,
    center: Vector3<f64>,
    radius: f64,
    margin: f64,
    out: &mut ContactBuffer,
) -> usize {
    let normal = plane.axis_z();
    let height = (center - plane.pos_m).dot(&normal);
    if height > margin + radius {
        return 0;
    }
    let dist = height - radius;
    push(
        out,
        dist,
        center - normal * (dist / 2.0 + radius),
        normal,
        Vector3::zeros(),
    )
}

/// Plane : sphere.
pub fn plane_sphere(plane: &GeomPose, sphere: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    plane_point_sphere(plane, sphere.pos_m, sphere.size.x, margin, out)
}

/// Plane : capsule — its two end spheres, each contact's frame aligned with the capsule's axis.
pub fn plane_capsule(plane: &GeomPose, capsule: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let axis = capsule.axis_z();
    let half = axis * capsule.size.y;
    let mut added = 0;
    for end in [capsule.pos_m + half, capsule.pos_m - half] {
        let before = out.len();
        added += plane_point_sphere(plane, end, capsule.size.x, margin, out);
        if out.len() > before {
            out.last_mut_hint(axis);
        }
    }
    added
}

/// Plane : box — the corners within `margin` of the plane that do not point away from it, at most 4.
pub fn plane_box(plane: &GeomPose, cuboid: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let normal = plane.axis_z();
    let centre_height = (cuboid.pos_m - plane.pos_m).dot(&normal);
    let s = cuboid.size;
    let (mut added, mut found) = (0, 0);
    for i in 0..8 {
        let local = Vector3::new(
            if i & 1 != 0 { s.x } else { -s.x },
            if i & 2 != 0 { s.y } else { -s.y },
            if i & 4 != 0 { s.z } else { -s.z },
        );
        let corner = cuboid.rot * local;
        let along = normal.dot(&corner);
        if centre_height + along > margin || along > 0.0 {
            continue;
        }
        let dist = centre_height + along;
        added += push(
            out,
            dist,
            corner + cuboid.pos_m - normal * (dist / 2.0),
            normal,
            Vector3::zeros(),
        );
        found += 1;
        if found >= 4 {
            break;
        }
    }
    added
}

/// Two spheres given by centre, radius and frame (the frames only choose the normal when the centres coincide:
/// the cross product of the two z axes, or x when those are parallel).
#[allow(clippy::too_many_arguments)]
fn sphere_sphere_raw(
    c1: Vector3<f64>,
    z1: Vector3<f64>,
    r1: f64,
    c2: Vector3<f64>,
    z2: Vector3<f64>,
    r2: f64,
    margin: f64,
    out: &mut ContactBuffer,
) -> usize {
    let reach = margin + r1 + r2;
    let gap = c1 - c2;
    let centre_dist_sq = gap.dot(&gap);
    if centre_dist_sq > reach * reach {
        return 0;
    }
    let dist = centre_dist_sq.sqrt() - r1 - r2;
    let (mut normal, len) = normalize_or_x(c2 - c1);
    if len < MIN_VAL {
        normal = normalize_or_x(z1.cross(&z2)).0;
    }
    push(out, dist, c1 + normal * (r1 + dist / 2.0), normal, Vector3::zeros())
}

/// Sphere : sphere.
pub fn sphere_sphere(a: &GeomPose, b: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    sphere_sphere_raw(
        a.pos_m,
        a.axis_z(),
        a.size.x,
        b.pos_m,
        b.axis_z(),
        b.size.x,
        margin,
        out,
    )
}

/// Sphere : capsule — the sphere against the nearest point of the capsule's axis segment.
pub fn sphere_capsule(sphere: &GeomPose, capsule: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let axis = capsule.axis_z();
    let h = capsule.size.y;
    let t = axis.dot(&(sphere.pos_m - capsule.pos_m)).clamp(-h, h);
    let nearest = capsule.pos_m + axis * t;
    sphere_sphere_raw(
        sphere.pos_m,
        sphere.axis_z(),
        sphere.size.x,
        nearest,
        axis,
        capsule.size.x,
        margin,
        out,
    )
}

/// Capsule : capsule — the nearest points of the two axis segments (clipped to the segments as MuJoCo clips
/// them); parallel axes give up to two contacts, from the segments' ends.
pub fn capsule_capsule(a: &GeomPose, b: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (za, zb) = (a.axis_z(), b.axis_z());
    let (ra, rb) = (a.size.x, b.size.x);
    let half_a = za * a.size.y;
    let half_b = zb * b.size.y;
    let gap = a.pos_m - b.pos_m;
    // the nearest points a.pos + s·half_a, b.pos + t·half_b solve [[aa, ab], [ab, bb]] (s, t) = (u, v)
    let aa = half_a.dot(&half_a);
    let ab = -half_a.dot(&half_b);
    let bb = half_b.dot(&half_b);
    let u = -half_a.dot(&gap);
    let v = half_b.dot(&gap);
    let det = aa * bb - ab * ab;
    let pair = |s: f64, t: f64, out: &mut ContactBuffer| {
        sphere_sphere_raw(a.pos_m + half_a * s, za, ra, b.pos_m + half_b * t, zb, rb, margin, out)
    };
    if det.abs() >= MIN_VAL {
        let mut s = (bb * u - ab * v) / det;
        let mut t = (aa * v - ab * u) / det;
        if s > 1.0 {
            s = 1.0;
            t = (v - ab) / bb;
        } else if s < -1.0 {
            s = -1.0;
            t = (v + ab) / bb;
        }
        if t > 1.0 {
            t = 1.0;
            s = ((u - ab) / aa).clamp(-1.0, 1.0);
        } else if t < -1.0 {
            t = -1.0;
            s = ((u + ab) / aa).clamp(-1.0, 1.0);
        }
        return pair(s, t, out);
    }
    // parallel axes: a's ends against b's segment, then b's ends against a's, until two contacts are found
    let mut found = pair(1.0, ((v - ab) / bb).clamp(-1.0, 1.0), out);
    found += pair(-1.0, ((v + ab) / bb).clamp(-1.0, 1.0), out);
    if found >= 2 {
        return found;
    }
    found += pair(((u - ab) / aa).clamp(-1.0, 1.0), 1.0, out);
    if found >= 2 {
        return found;
    }
    found + pair(((u + ab) / aa).clamp(-1.0, 1.0), -1.0, out)
}

#[cfg(test)]
mod tests {
    //! Closed-form cases: each collider's distance, point and normal where the answer is known exactly.
    use super::*;
    use nalgebra::{Matrix3, Rotation3};

    fn pose(pos: [f64; 3], rot: Matrix3<f64>, size: [f64; 3]) -> GeomPose {
        GeomPose {
            pos_m: Vector3::from(pos),
            rot,
            size: Vector3::from(size),
        }
    }

    fn floor() -> GeomPose {
        pose([0.0, 0.0, 0.0], Matrix3::identity(), [0.0, 0.0, 0.0])
    }

    fn close(a: Vector3<f64>, b: [f64; 3]) -> bool {
        (a - Vector3::from(b)).amax() <= 1e-15
    }

    #[test]
    fn a_sphere_on_a_plane_touches_midway_and_a_far_one_does_not() {
        let mut out = ContactBuffer::with_capacity(8);
        // radius 0.1 at height 0.08: 2 cm deep, the point 1 cm below the plane
        let s = pose([0.3, -0.2, 0.08], Matrix3::identity(), [0.1, 0.0, 0.0]);
        assert_eq!(plane_sphere(&floor(), &s, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.02).abs() <= 1e-15, "{}", c.dist_m);
        assert!(close(c.pos_m, [0.3, -0.2, -0.01]), "{:?}", c.pos_m);
        assert!(close(c.normal, [0.0, 0.0, 1.0]));
        // 5 mm above the plane: only within a margin of 1 cm
        let s = pose([0.0, 0.0, 0.105], Matrix3::identity(), [0.1, 0.0, 0.0]);
        out.clear();
        assert_eq!(plane_sphere(&floor(), &s, 0.0, &mut out), 0);
        assert_eq!(plane_sphere(&floor(), &s, 0.01, &mut out), 1);
        assert!((out.as_slice()[0].dist_m - 0.005).abs() <= 1e-15);
    }

    #[test]
    fn a_capsule_lying_on_a_plane_touches_at_both_ends_along_its_axis() {
        let mut out = ContactBuffer::with_capacity(8);
        // axis along world x (z rotated onto x), half-length 0.2, radius 0.05, centre 4 cm up: 1 cm deep
        let lying = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2).into_inner();
        let c = pose([0.0, 0.0, 0.04], lying, [0.05, 0.2, 0.0]);
        assert_eq!(plane_capsule(&floor(), &c, 0.0, &mut out), 2);
        for (k, x) in [(0, 0.2), (1, -0.2)] {
            let con = out.as_slice()[k];
            assert!((con.dist_m + 0.01).abs() <= 1e-15, "{}", con.dist_m);
            assert!(
                (con.pos_m - Vector3::new(x, 0.0, -0.005)).amax() <= 1e-15,
                "{:?}",
                con.pos_m
            );
            assert!((con.tangent_hint - Vector3::x()).amax() <= 1e-15);
        }
    }

    #[test]
    fn a_tilted_box_rests_on_its_lowest_corners_at_most_four() {
        let mut out = ContactBuffer::with_capacity(8);
        // an axis-aligned 0.1 half-size cube 5 mm into the floor: its four bottom corners
        let b = pose([0.0, 0.0, 0.095], Matrix3::identity(), [0.1, 0.1, 0.1]);
        assert_eq!(plane_box(&floor(), &b, 0.0, &mut out), 4);
        for c in out.as_slice() {
            assert!((c.dist_m + 0.005).abs() <= 1e-15);
            assert!((c.pos_m.z + 0.0025).abs() <= 1e-15);
            assert!((c.pos_m.x.abs() - 0.1).abs() <= 1e-15 && (c.pos_m.y.abs() - 0.1).abs() <= 1e-15);
        }
        // on an edge (turned 45° about y) only the two corners of the lowest edge touch
        out.clear();
        let turned = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_4).into_inner();
        let edge = 0.1 * std::f64::consts::SQRT_2;
        let b = pose([0.0, 0.0, edge - 0.001], turned, [0.1, 0.1, 0.1]);
        assert_eq!(plane_box(&floor(), &b, 0.0, &mut out), 2);
        for c in out.as_slice() {
            assert!((c.dist_m + 0.001).abs() <= 1e-15, "{}", c.dist_m);
        }
    }

    #[test]
    fn spheres_and_capsules_meet_on_the_line_between_their_nearest_points() {
        let mut out = ContactBuffer::with_capacity(8);
        let id = Matrix3::identity();
        let a = pose([0.0, 0.0, 0.0], id, [0.1, 0.0, 0.0]);
        let b = pose([0.0, 0.25, 0.0], id, [0.2, 0.0, 0.0]);
        assert_eq!(sphere_sphere(&a, &b, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.05).abs() <= 1e-15);
        assert!(close(c.normal, [0.0, 1.0, 0.0]));
        assert!(close(c.pos_m, [0.0, 0.075, 0.0]), "{:?}", c.pos_m);
        // coincident centres: the normal is z1 × z2, else x for parallel frames
        out.clear();
        assert_eq!(
            sphere_sphere(&a, &pose([0.0; 3], id, [0.1, 0.0, 0.0]), 0.0, &mut out),
            1
        );
        assert!(close(out.as_slice()[0].normal, [1.0, 0.0, 0.0]));
        // a sphere beside a vertical capsule's end: the nearest axis point is the end (clipped)
        out.clear();
        let cap = pose([0.0, 0.0, 0.0], id, [0.05, 0.3, 0.0]);
        let s = pose([0.0, 0.0, 0.44], id, [0.1, 0.0, 0.0]);
        assert_eq!(sphere_capsule(&s, &cap, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
        assert!(close(c.normal, [0.0, 0.0, -1.0]));
        // two crossing capsules (x and y axes), 1 cm apart at their middles
        out.clear();
        let along_x = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2).into_inner();
        let along_y = Rotation3::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2).into_inner();
        let c1 = pose([0.0, 0.0, 0.0], along_x, [0.05, 0.3, 0.0]);
        let c2 = pose([0.0, 0.0, 0.09], along_y, [0.05, 0.3, 0.0]);
        assert_eq!(capsule_capsule(&c1, &c2, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
        assert!((c.normal - Vector3::z()).amax() <= 1e-15);
        assert!(
            (c.pos_m - Vector3::new(0.0, 0.0, 0.045)).amax() <= 1e-15,
            "{:?}",
            c.pos_m
        );
        // two parallel capsules side by side: two contacts, at the overlapping ends
        out.clear();
        let p1 = pose([0.0, 0.0, 0.0], id, [0.05, 0.3, 0.0]);
        let p2 = pose([0.09, 0.0, 0.1], id, [0.05, 0.3, 0.0]);
        assert_eq!(capsule_capsule(&p1, &p2, 0.0, &mut out), 2);
        for c in out.as_slice() {
            assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
            assert!((c.normal - Vector3::x()).amax() <= 1e-15);
        }
    }

    #[test]
    fn a_full_buffer_drops_contacts_and_counts_them() {
        let mut out = ContactBuffer::with_capacity(2);
        let b = pose([0.0, 0.0, 0.095], Matrix3::identity(), [0.1, 0.1, 0.1]);
        assert_eq!(plane_box(&floor(), &b, 0.0, &mut out), 2);
        assert_eq!((out.len(), out.dropped()), (2, 2));
    }
}
