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

use super::boxes::mat9;
use super::gjk::{V3, add3, cross3, dot3, mul_mat_vec3, normalize3, scl3, sub3};
use super::{Contact, ContactBuffer, GeomPose};
use nalgebra::Vector3;

/// MuJoCo's `mjMINVAL`: below this a length counts as zero.
pub const MIN_VAL: f64 = 1e-15;

/// `v / |v|` (by the reciprocal), or (1, 0, 0) when |v| < [`MIN_VAL`] (MuJoCo's `mju_normalize3`), with the
/// length.
pub fn normalize_or_x(v: Vector3<f64>) -> (Vector3<f64>, f64) {
    let mut a = [v.x, v.y, v.z];
    let n = normalize3(&mut a);
    (Vector3::from(a), n)
}

fn v3(v: &Vector3<f64>) -> V3 {
    [v.x, v.y, v.z]
}

fn push(out: &mut ContactBuffer, dist_m: f64, pos: V3, normal: V3, hint: V3) -> usize {
    usize::from(out.push(Contact {
        dist_m,
        pos_m: Vector3::from(pos),
        normal: Vector3::from(normal),
        tangent_hint: Vector3::from(hint),
    }))
}

/// `res += v · s` (MuJoCo's `mju_addToScl3`).
#[inline]
fn add_to_scl(res: &mut V3, v: &V3, s: f64) {
    res[0] += v[0] * s;
    res[1] += v[1] * s;
    res[2] += v[2] * s;
}

/// MuJoCo's `mju_clip`.
#[inline]
fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// MuJoCo's `mjraw_PlaneSphere`: a sphere (centre `pos2`, radius `r2`) against the plane through `pos1` with
/// normal `normal` (MuJoCo's planes are one-sided half-spaces, infinite on their front).
fn raw_plane_sphere(
    out: &mut ContactBuffer,
    margin: f64,
    pos1: &V3,
    normal: &V3,
    pos2: &V3,
    r2: f64,
    hint: V3,
) -> usize {
    let cdist = dot3(&sub3(pos2, pos1), normal);
    if cdist > margin + r2 {
        return 0;
    }
    let dist = cdist - r2;
    let pos = add3(pos2, &scl3(normal, -dist / 2.0 - r2));
    push(out, dist, pos, *normal, hint)
}

fn axis_z(p: &GeomPose) -> V3 {
    let z = p.rot.column(2);
    [z[0], z[1], z[2]]
}

/// Plane : sphere (MuJoCo's `mjc_PlaneSphere`).
pub fn plane_sphere(plane: &GeomPose, sphere: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    raw_plane_sphere(
        out,
        margin,
        &v3(&plane.pos_m),
        &axis_z(plane),
        &v3(&sphere.pos_m),
        sphere.size.x,
        [0.0; 3],
    )
}

/// Plane : capsule (MuJoCo's `mjc_PlaneCapsule`): its two end spheres, the end along +axis first, each contact's
/// frame aligned with the axis.
pub fn plane_capsule(plane: &GeomPose, capsule: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let axis = axis_z(capsule);
    let h = capsule.size.y;
    let segment = [h * axis[0], h * axis[1], h * axis[2]];
    let (pos1, normal, pos2) = (v3(&plane.pos_m), axis_z(plane), v3(&capsule.pos_m));
    let r = capsule.size.x;
    raw_plane_sphere(out, margin, &pos1, &normal, &add3(&pos2, &segment), r, axis)
        + raw_plane_sphere(out, margin, &pos1, &normal, &sub3(&pos2, &segment), r, axis)
}

/// Plane : cylinder (MuJoCo's `mjc_PlaneCylinder`): the rim point nearest the plane on the cap nearer it, then
/// the matching point of the other cap, then two more points of the near cap 120° either side, each within
/// `margin` (none when the nearest is not): at most 4.
pub fn plane_cylinder(plane: &GeomPose, cylinder: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, pos2) = (v3(&plane.pos_m), v3(&cylinder.pos_m));
    let mat2 = mat9(cylinder);
    let size2 = v3(&cylinder.size);
    let normal = axis_z(plane);
    let mut axis = axis_z(cylinder);
    let mut prjaxis = dot3(&normal, &axis);
    if prjaxis > 0.0 {
        axis = scl3(&axis, -1.0);
        prjaxis = -prjaxis;
    }
    let dist0 = dot3(&sub3(&pos2, &pos1), &normal);
    let mut vec = sub3(&scl3(&axis, prjaxis), &normal);
    let len_sqr = dot3(&vec, &vec);
    if len_sqr >= MIN_VAL * MIN_VAL {
        let scl = size2[0] / len_sqr.sqrt();
        vec = [vec[0] * scl, vec[1] * scl, vec[2] * scl];
    } else {
        vec = [mat2[0] * size2[0], mat2[3] * size2[0], mat2[6] * size2[0]];
    }
    let prjvec = dot3(&vec, &normal);
    axis = scl3(&axis, size2[1]);
    prjaxis *= size2[1];
    let contact = |out: &mut ContactBuffer, dist: f64, mut pos: V3| {
        add_to_scl(&mut pos, &normal, -dist * 0.5);
        push(out, dist, pos, normal, [0.0; 3])
    };
    let d1 = dist0 + prjaxis + prjvec;
    if d1 > margin {
        return 0;
    }
    let mut cnt = contact(out, d1, add3(&add3(&pos2, &vec), &axis));
    let d2 = dist0 - prjaxis + prjvec;
    if d2 <= margin {
        cnt += contact(out, d2, sub3(&add3(&pos2, &vec), &axis));
    }
    let prjvec1 = -prjvec * 0.5;
    let d3 = dist0 + prjaxis + prjvec1;
    if d3 <= margin {
        let mut vec1 = cross3(&vec, &axis);
        normalize3(&mut vec1);
        vec1 = scl3(&vec1, size2[0] * 3f64.sqrt() / 2.0);
        let mut a = add3(&add3(&pos2, &vec1), &axis);
        add_to_scl(&mut a, &vec, -0.5);
        cnt += contact(out, d3, a);
        let mut b = add3(&sub3(&pos2, &vec1), &axis);
        add_to_scl(&mut b, &vec, -0.5);
        cnt += contact(out, d3, b);
    }
    cnt
}

/// Plane : box (MuJoCo's `mjc_PlaneBox`): the corners within `margin` of the plane that do not point away from
/// it, in corner order x, then y, then z (− before +), at most 4.
pub fn plane_box(plane: &GeomPose, cuboid: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, pos2) = (v3(&plane.pos_m), v3(&cuboid.pos_m));
    let mat2 = mat9(cuboid);
    let s = v3(&cuboid.size);
    let norm = axis_z(plane);
    let dist = dot3(&sub3(&pos2, &pos1), &norm);
    let (mut added, mut found) = (0, 0);
    for i in 0..8 {
        let vec = [
            if i & 1 != 0 { s[0] } else { -s[0] },
            if i & 2 != 0 { s[1] } else { -s[1] },
            if i & 4 != 0 { s[2] } else { -s[2] },
        ];
        let corner = mul_mat_vec3(&mat2, &vec);
        let ldist = dot3(&norm, &corner);
        if dist + ldist > margin || ldist > 0.0 {
            continue;
        }
        let d = dist + ldist;
        let pos = add3(&add3(&corner, &pos2), &scl3(&norm, -d / 2.0));
        added += push(out, d, pos, norm, [0.0; 3]);
        found += 1;
        if found >= 4 {
            break;
        }
    }
    added
}

/// MuJoCo's `mjraw_SphereSphere`: two spheres given by centre, radius and z axis (the axes only choose the
/// normal when the centres coincide: their cross product, or x when parallel).
#[allow(clippy::too_many_arguments)]
fn raw_sphere_sphere(
    out: &mut ContactBuffer,
    margin: f64,
    pos1: &V3,
    z1: &V3,
    r1: f64,
    pos2: &V3,
    z2: &V3,
    r2: f64,
) -> usize {
    let dif = sub3(pos1, pos2);
    let cdist_sqr = dot3(&dif, &dif);
    let min_dist = margin + r1 + r2;
    if cdist_sqr > min_dist * min_dist {
        return 0;
    }
    let dist = cdist_sqr.sqrt() - r1 - r2;
    let mut normal = sub3(pos2, pos1);
    let len = normalize3(&mut normal);
    if len < MIN_VAL {
        normal = cross3(z1, z2);
        normalize3(&mut normal);
    }
    let pos = add3(&scl3(&normal, r1 + dist / 2.0), pos1);
    push(out, dist, pos, normal, [0.0; 3])
}

/// Sphere : sphere (MuJoCo's `mjc_SphereSphere`).
pub fn sphere_sphere(a: &GeomPose, b: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    raw_sphere_sphere(
        out,
        margin,
        &v3(&a.pos_m),
        &axis_z(a),
        a.size.x,
        &v3(&b.pos_m),
        &axis_z(b),
        b.size.x,
    )
}

/// Sphere : capsule (MuJoCo's `mjc_SphereCapsule`): the sphere against the nearest point of the capsule's axis
/// segment.
pub fn sphere_capsule(sphere: &GeomPose, capsule: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let axis = axis_z(capsule);
    let (pos1, pos2) = (v3(&sphere.pos_m), v3(&capsule.pos_m));
    let len = capsule.size.y;
    let x = clip(dot3(&axis, &sub3(&pos1, &pos2)), -len, len);
    let nearest = add3(&scl3(&axis, x), &pos2);
    raw_sphere_sphere(
        out,
        margin,
        &pos1,
        &axis_z(sphere),
        sphere.size.x,
        &nearest,
        &axis,
        capsule.size.x,
    )
}

/// Sphere : cylinder (MuJoCo's `mjc_SphereCylinder`): against the side (sphere–sphere with the nearest axis
/// point), a cap (plane–sphere, normal flipped) or the rim (sphere–sphere with a point sphere), by where the
/// centre projects; a centre inside takes the nearer of side and cap.
pub fn sphere_cylinder(sphere: &GeomPose, cylinder: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, pos2) = (v3(&sphere.pos_m), v3(&cylinder.pos_m));
    let (radius, height) = (cylinder.size.x, cylinder.size.y);
    let axis = axis_z(cylinder);
    let z1 = axis_z(sphere);
    let r1 = sphere.size.x;
    let vec = sub3(&pos1, &pos2);
    let x = dot3(&axis, &vec);
    let a_proj = scl3(&axis, x);
    let mut p_proj = sub3(&vec, &a_proj);
    let p_proj_sqr = dot3(&p_proj, &p_proj);
    let mut collide_side = x.abs() < height;
    let mut collide_cap = p_proj_sqr < radius * radius;
    if collide_side && collide_cap {
        let dist_cap = height - x.abs();
        let dist_radius = radius - p_proj_sqr.sqrt();
        if dist_cap < dist_radius {
            collide_side = false;
        } else {
            collide_cap = false;
        }
    }
    if collide_side {
        let c = add3(&a_proj, &pos2);
        return raw_sphere_sphere(out, margin, &pos1, &z1, r1, &c, &axis, radius);
    }
    if collide_cap {
        let (pos_cap, cap_normal) = if x > 0.0 {
            (add3(&pos2, &scl3(&axis, height)), axis)
        } else {
            (add3(&pos2, &scl3(&axis, -height)), [-axis[0], -axis[1], -axis[2]])
        };
        let before = out.len();
        let n = raw_plane_sphere(out, margin, &pos_cap, &cap_normal, &pos1, r1, [0.0; 3]);
        if n == 1 && out.len() > before {
            out.last_mut_normal_flip();
        }
        return n;
    }
    p_proj = scl3(&p_proj, radius / p_proj_sqr.sqrt());
    let mut c = scl3(&axis, if x > 0.0 { height } else { -height });
    c = add3(&c, &p_proj);
    c = add3(&c, &pos2);
    raw_sphere_sphere(out, margin, &pos1, &z1, r1, &c, &axis, 0.0)
}

/// MuJoCo's `clampSeg`: clamp t to [0, 1], re-solving s at the clamped end.
fn clamp_seg(s: f64, t: f64, s0: f64, s1: f64) -> [f64; 2] {
    if t < 0.0 {
        [clip(s0, 0.0, 1.0), 0.0]
    } else if t > 1.0 {
        [clip(s1, 0.0, 1.0), 1.0]
    } else {
        [s, t]
    }
}

/// MuJoCo's `mjc_segWeights`: weights (s, t) in [0, 1] of the nearest points a + s(b − a), c + t(d − c) of two
/// segments; two pairs (from the ends of the first) when they are parallel within sin² = 1e-8.
fn seg_weights(a: &V3, b: &V3, c: &V3, d: &V3) -> ([f64; 4], usize) {
    let sin2 = 1e-8;
    let ab = sub3(b, a);
    let cd = sub3(d, c);
    let ca = sub3(a, c);
    let dot1 = dot3(&ab, &ab);
    let dot2 = dot3(&cd, &cd);
    let dot3v = dot3(&cd, &ca);
    let dot4 = dot3(&ab, &ca);
    let dot5 = dot3(&ab, &cd);
    if dot1 <= MIN_VAL && dot2 <= MIN_VAL {
        return ([0.0; 4], 1);
    }
    if dot1 <= MIN_VAL {
        return ([0.0, clip(dot3v / dot2, 0.0, 1.0), 0.0, 0.0], 1);
    }
    if dot2 <= MIN_VAL {
        return ([clip(-dot4 / dot1, 0.0, 1.0), 0.0, 0.0, 0.0], 1);
    }
    let s0 = -dot4 / dot1;
    let s1 = (dot5 - dot4) / dot1;
    let cross = cross3(&ab, &cd);
    let det = dot3(&cross, &cross);
    if det > sin2 * dot1 * dot2 {
        let cross_ca = cross3(&cd, &ca);
        let s = clip(dot3(&cross, &cross_ca) / det, 0.0, 1.0);
        let w = clamp_seg(s, (dot5 * s + dot3v) / dot2, s0, s1);
        return ([w[0], w[1], 0.0, 0.0], 1);
    }
    let w1 = clamp_seg(0.0, dot3v / dot2, s0, s1);
    let w2 = clamp_seg(1.0, (dot5 + dot3v) / dot2, s0, s1);
    ([w1[0], w1[1], w2[0], w2[1]], 2)
}

/// Capsule : capsule (MuJoCo 4.0.1's `mjc_CapsuleCapsule`): the nearest points of the two axis segments
/// (`mjc_segWeights`), one pair, or two for parallel axes (from the first segment's ends), each collided as two
/// spheres.
pub fn capsule_capsule(a: &GeomPose, b: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, pos2) = (v3(&a.pos_m), v3(&b.pos_m));
    let (z1, z2) = (axis_z(a), axis_z(b));
    let axis1 = [z1[0] * a.size.y, z1[1] * a.size.y, z1[2] * a.size.y];
    let axis2 = [z2[0] * b.size.y, z2[1] * b.size.y, z2[2] * b.size.y];
    let (p1, p2) = (sub3(&pos1, &axis1), add3(&pos1, &axis1));
    let (q1, q2) = (sub3(&pos2, &axis2), add3(&pos2, &axis2));
    let (w, n) = seg_weights(&p1, &p2, &q1, &q2);
    let mut ncon = 0;
    for i in 0..n {
        let mut v1 = [0.0; 3];
        let mut v2 = [0.0; 3];
        for k in 0..3 {
            v1[k] = p1[k] + w[2 * i] * (p2[k] - p1[k]);
            v2[k] = q1[k] + w[2 * i + 1] * (q2[k] - q1[k]);
        }
        ncon += raw_sphere_sphere(out, margin, &v1, &z1, a.size.x, &v2, &z2, b.size.x);
    }
    ncon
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
