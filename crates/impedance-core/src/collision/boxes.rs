//! MuJoCo 4.0.1's box colliders (`engine_collision_box.c`), in its arithmetic:
//!
//! - [`sphere_box`] (`mjraw_SphereBox`): the sphere's centre clamped into the box gives the nearest box point;
//!   a centre inside the box is pushed out through the nearest face;
//! - [`capsule_box`] (`mjraw_CapsuleBox`): the point of the capsule's segment nearest the box (tested against
//!   the faces from the segment's ends and against the 12 edges), then a second point along the segment when
//!   the segment lies along a face or an edge (the farthest point still above the box), each collided as a
//!   sphere with the box: at most 2 contacts;
//! - [`box_box`] (`mjraw_BoxBox`): the separating-axis test over the 15 axes (face axes preferred on
//!   near-ties; an edge axis within 8° of the best face axis yields to it unless 5 % deeper), then for a face
//!   axis the incident face clipped against the reference face's side planes, each clipped vertex within the
//!   margin a contact (at most 8), or for an edge axis one contact midway between the two edges' nearest
//!   points.
//!
//! The normal points from geom 1 to geom 2 (the sphere or capsule is geom 1 as its type is lower).

use super::gjk::{V3, add3, dot3, mul_mat_t_vec3, mul_mat_vec3, normalize3, sub3};
use super::{Contact, ContactBuffer, GeomPose};
use nalgebra::Vector3;

/// MuJoCo's `mjMINVAL`, `mjMAXVAL`.
const MINVAL: f64 = 1e-15;
const MAXVAL: f64 = 1e10;

fn v3(v: &Vector3<f64>) -> V3 {
    [v.x, v.y, v.z]
}

/// Row-major rotation (MuJoCo's `geom_xmat`) of a pose.
pub(crate) fn mat9(p: &GeomPose) -> [f64; 9] {
    let r = &p.rot;
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
    ]
}

fn push(out: &mut ContactBuffer, dist: f64, pos: V3, normal: V3) -> usize {
    usize::from(out.push(Contact {
        dist_m: dist,
        pos_m: Vector3::from(pos),
        normal: Vector3::from(normal),
        tangent_hint: Vector3::zeros(),
    }))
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

/// `res += v · s` (MuJoCo's `mju_addToScl3`).
#[inline]
fn add_to_scl(res: &mut V3, v: &V3, s: f64) {
    res[0] += v[0] * s;
    res[1] += v[1] * s;
    res[2] += v[2] * s;
}

/// MuJoCo's `mjraw_SphereBox`: sphere (centre `pos1`, radius `r1`) against box (`pos2`, `mat2`, half-sizes
/// `size2`).
fn raw_sphere_box(
    out: &mut ContactBuffer,
    margin: f64,
    pos1: &V3,
    r1: f64,
    pos2: &V3,
    mat2: &[f64; 9],
    size2: &V3,
) -> usize {
    let center = mul_mat_t_vec3(mat2, &sub3(pos1, pos2));
    let mut clamped = center;
    for i in 0..3 {
        if size2[i] > 0.0 {
            clamped[i] = clip(clamped[i], -size2[i], size2[i]);
        }
    }
    let mut deepest = center;
    let mut tmp = sub3(&clamped, &center);
    let mut dist = normalize3(&mut tmp);
    if dist - r1 > margin {
        return 0;
    }
    let pos;
    let normal;
    if dist <= MINVAL {
        let mut closest = (size2[0] + size2[1] + size2[2]) * 2.0;
        let mut k = 0;
        for i in 0..6 {
            let face = if i % 2 != 0 { 1.0 } else { -1.0 } * size2[i / 2];
            if closest > (face - center[i / 2]).abs() {
                closest = (face - center[i / 2]).abs();
                k = i;
            }
        }
        let mut nearest = [0.0; 3];
        nearest[k / 2] = if k % 2 != 0 { -1.0 } else { 1.0 };
        let mut p = center;
        add_to_scl(&mut p, &nearest, (r1 - closest) / 2.0);
        pos = p;
        normal = mul_mat_vec3(mat2, &nearest);
        dist = -closest;
    } else {
        add_to_scl(&mut deepest, &tmp, r1);
        let mut p = [0.0; 3];
        add_to_scl(&mut p, &clamped, 0.5);
        add_to_scl(&mut p, &deepest, 0.5);
        pos = p;
        normal = mul_mat_vec3(mat2, &tmp);
    }
    let world = add3(&mul_mat_vec3(mat2, &pos), pos2);
    push(out, dist - r1, world, normal)
}

/// Sphere : box.
pub fn sphere_box(sphere: &GeomPose, cuboid: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    raw_sphere_box(
        out,
        margin,
        &v3(&sphere.pos_m),
        sphere.size.x,
        &v3(&cuboid.pos_m),
        &mat9(cuboid),
        &v3(&cuboid.size),
    )
}

/// Capsule : box (module docs).
pub fn capsule_box(capsule: &GeomPose, cuboid: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, mat1) = (v3(&capsule.pos_m), mat9(capsule));
    let size1 = v3(&capsule.size);
    let (pos2, mat2, size2) = (v3(&cuboid.pos_m), mat9(cuboid), v3(&cuboid.size));
    let halflength = size1[1];
    let mut secondpos = -4.0;
    let pos = mul_mat_t_vec3(&mat2, &sub3(&pos1, &pos2));
    let axis = mul_mat_t_vec3(&mat2, &[mat1[2], mat1[5], mat1[8]]);
    let halfaxis = [axis[0] * halflength, axis[1] * halflength, axis[2] * halflength];
    let mut axisdir = 0i32;
    if halfaxis[0] > 0.0 {
        axisdir += 1;
    }
    if halfaxis[1] > 0.0 {
        axisdir += 2;
    }
    if halfaxis[2] > 0.0 {
        axisdir += 4;
    }
    let bestdistmax = margin + 2.0 * (size1[0] + halflength + size2[0] + size2[1] + size2[2]);
    let mut bestdist = bestdistmax;
    let mut bestsegmentpos = 0.0;
    let mut bestboxpos = 0.0;
    let mut cltype = -4i32;
    let mut clface = -1i32;
    let mut clcorner = 0i32;
    let mut cledge = 0usize;

    // a face of the box nearest a segment end
    for i in [-1.0f64, 1.0] {
        let mut tmp1 = pos;
        add_to_scl(&mut tmp1, &halfaxis, i);
        let tmp2 = tmp1;
        let (mut c1, mut c2) = (0, -1i32);
        for j in 0..3 {
            if tmp1[j] < -size2[j] {
                c1 += 1;
                c2 = j as i32;
                tmp1[j] = -size2[j];
            } else if tmp1[j] > size2[j] {
                c1 += 1;
                c2 = j as i32;
                tmp1[j] = size2[j];
            }
        }
        if c1 > 1 {
            continue;
        }
        let d = sub3(&tmp1, &tmp2);
        let dist = dot3(&d, &d);
        if dist < bestdist {
            bestdist = dist;
            bestsegmentpos = i;
            cltype = -2 + i as i32;
            clface = c2;
        }
    }

    // the edges of the box
    for j in 0..3 {
        for i in 0..8i32 {
            if i & (1 << j) != 0 {
                continue;
            }
            let mut tmp3 = [
                if i & 1 != 0 { 1.0 } else { -1.0 } * size2[0],
                if i & 2 != 0 { 1.0 } else { -1.0 } * size2[1],
                if i & 4 != 0 { 1.0 } else { -1.0 } * size2[2],
            ];
            tmp3[j] = 0.0;
            let dif = sub3(&tmp3, &pos);
            let ma = size2[j] * size2[j];
            let mb = -size2[j] * halfaxis[j];
            let mc = size1[1] * size1[1];
            let u = -size2[j] * dif[j];
            let v = dot3(&halfaxis, &dif);
            let det = ma * mc - mb * mb;
            if det.abs() < MINVAL {
                continue;
            }
            let idet = 1.0 / det;
            let mut x1 = (mc * u - mb * v) * idet;
            let mut x2 = (ma * v - mb * u) * idet;
            let (mut s1, mut s2) = (1, 1);
            if x1 > 1.0 {
                x1 = 1.0;
                s1 = 2;
                x2 = (v - mb) * (1.0 / mc);
            } else if x1 < -1.0 {
                x1 = -1.0;
                s1 = 0;
                x2 = (v + mb) * (1.0 / mc);
            }
            let clamp1 = |x1: &mut f64, s1: &mut i32| {
                if *x1 > 1.0 {
                    *x1 = 1.0;
                    *s1 = 2;
                } else if *x1 < -1.0 {
                    *x1 = -1.0;
                    *s1 = 0;
                }
            };
            if x2 > 1.0 {
                x2 = 1.0;
                s2 = 2;
                x1 = (u - mb) * (1.0 / ma);
                clamp1(&mut x1, &mut s1);
            } else if x2 < -1.0 {
                x2 = -1.0;
                s2 = 0;
                x1 = (u + mb) * (1.0 / ma);
                clamp1(&mut x1, &mut s1);
            }
            let mut dif = sub3(&tmp3, &pos);
            add_to_scl(&mut dif, &halfaxis, -x2);
            dif[j] += size2[j] * x1;
            let d2 = dot3(&dif, &dif);
            let c1 = s1 * 3 + s2;
            if d2 < bestdist - MINVAL {
                bestdist = d2;
                bestsegmentpos = x2;
                bestboxpos = x1;
                let c2 = c1 / 6;
                clcorner = i + (1 << j) * c2;
                cledge = j;
                cltype = c1;
            }
        }
    }

    if cltype == -4 {
        return 0;
    }
    'skip: {
        if cltype >= 0 && cltype / 3 != 1 {
            // nearest a corner of the box
            let mut c1 = axisdir ^ clcorner;
            if c1 == 0 || c1 == 7 {
                break 'skip;
            }
            let (mut mul, mut de, mut dp) = (0.0, 0.0, 0.0);
            if c1 == 1 || c1 == 2 || c1 == 4 {
                mul = 1.0;
                de = 1.0 - bestsegmentpos;
                dp = 1.0 + bestsegmentpos;
            }
            if c1 == 3 || c1 == 5 || c1 == 6 {
                mul = -1.0;
                c1 = 7 - c1;
                dp = 1.0 - bestsegmentpos;
                de = 1.0 + bestsegmentpos;
            }
            let (ax, ax1, ax2) = match c1 {
                1 => (0, 1, 2),
                2 => (1, 2, 0),
                _ => (2, 0, 1),
            };
            if axis[ax] * axis[ax] > 0.5 {
                secondpos = de;
                let e1 = 2.0 * size2[ax] / halfaxis[ax].abs();
                if e1 < secondpos {
                    secondpos = e1;
                }
                secondpos *= mul;
            } else {
                secondpos = dp;
                let e1 = 2.0 * size2[ax1] / halfaxis[ax1].abs();
                if e1 < secondpos {
                    secondpos = e1;
                }
                let e1 = 2.0 * size2[ax2] / halfaxis[ax2].abs();
                if e1 < secondpos {
                    secondpos = e1;
                }
                secondpos *= -mul;
            }
        } else if cltype >= 0 && cltype / 3 == 1 {
            // on an edge of the box
            let mut c1 = axisdir ^ clcorner;
            c1 &= 7 - (1 << cledge);
            if c1 != 1 && c1 != 2 && c1 != 4 {
                break 'skip;
            }
            let (mut ax1, mut ax2) = match cledge {
                0 => (1usize, 2usize),
                1 => (2, 0),
                _ => (0, 1),
            };
            let ax = cledge;
            if axis[ax1].abs() > axis[ax2].abs() {
                ax1 = ax2;
            }
            ax2 = 3 - ax - ax1;
            let mul;
            if c1 & (1 << ax2) != 0 {
                mul = 1.0;
                secondpos = 1.0 - bestsegmentpos;
            } else {
                mul = -1.0;
                secondpos = 1.0 + bestsegmentpos;
            }
            let e1 = 2.0 * size2[ax2] / halfaxis[ax2].abs();
            if e1 < secondpos {
                secondpos = e1;
            }
            let e2 = if ((axisdir & (1 << ax)) != 0) == ((c1 & (1 << ax2)) != 0) {
                1.0 - bestboxpos
            } else {
                1.0 + bestboxpos
            };
            let e1 = size2[ax] * e2 / halfaxis[ax].abs();
            if e1 < secondpos {
                secondpos = e1;
            }
            secondpos *= mul;
        } else if cltype < 0 {
            // a segment end nearest a face
            if clface == -1 {
                break 'skip;
            }
            let mul = if cltype == -3 { 1.0 } else { -1.0 };
            secondpos = 2.0;
            let mut tmp1 = pos;
            add_to_scl(&mut tmp1, &halfaxis, -mul);
            for i in 0..3 {
                if i as i32 != clface {
                    let e1 = (size2[i] - tmp1[i]) / halfaxis[i] * mul;
                    if e1 > 0.0 && e1 < secondpos {
                        secondpos = e1;
                    }
                    let e1 = (-size2[i] - tmp1[i]) / halfaxis[i] * mul;
                    if e1 > 0.0 && e1 < secondpos {
                        secondpos = e1;
                    }
                }
            }
            secondpos *= mul;
        }
    }

    let sphere_at = |s: f64| {
        let mut tmp1 = pos;
        add_to_scl(&mut tmp1, &halfaxis, s);
        add3(&mul_mat_vec3(&mat2, &tmp1), &pos2)
    };
    let c = sphere_at(bestsegmentpos);
    let mut n = raw_sphere_box(out, margin, &c, size1[0], &pos2, &mat2, &size2);
    if secondpos > -3.0 {
        let c = sphere_at(secondpos + bestsegmentpos);
        n += raw_sphere_box(out, margin, &c, size1[0], &pos2, &mat2, &size2);
    }
    n
}

/// `mat1ᵀ · mat2` (MuJoCo's `mju_mulMatTMat3`).
fn mul_mat_t_mat3(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut r = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            r[3 * i + j] = a[i] * b[j] + a[3 + i] * b[3 + j] + a[6 + i] * b[6 + j];
        }
    }
    r
}

/// MuJoCo's `mjBOXBOX_*` rounding scales (double precision).
const SEPEPS: f64 = 1e-13;
const PAREPS: f64 = 1e-16;
const SGNEPS: f64 = 1e-9;
const DUPEPS: f64 = 1e-14;
const EDGEBIAS: f64 = 1e-6;
const MAXVERT: usize = 12;

/// MuJoCo's `clipHalfPlane`: clip the polygon `cur` (`nin` vertices) by `sign·v[coord] ≤ limit`; when all
/// are inside it is left untouched, else the result goes to `spare` and the two swap.
fn clip_half_plane(
    nin: usize,
    cur: &mut [[f64; 3]; MAXVERT],
    spare: &mut [[f64; 3]; MAXVERT],
    coord: usize,
    sign: f64,
    limit: f64,
) -> usize {
    let mut d = [0.0; MAXVERT];
    let mut all_inside = true;
    for k in 0..nin {
        d[k] = sign * cur[k][coord] - limit;
        all_inside &= d[k] <= 0.0;
    }
    if all_inside {
        return nin;
    }
    let mut nout = 0;
    for k in 0..nin {
        let p = cur[k];
        let k1 = if k + 1 == nin { 0 } else { k + 1 };
        let (dp, dq) = (d[k], d[k1]);
        if dp <= 0.0 && nout < MAXVERT {
            spare[nout] = p;
            nout += 1;
        }
        if ((dp < 0.0 && dq > 0.0) || (dp > 0.0 && dq < 0.0)) && nout < MAXVERT {
            let q = cur[k1];
            let t = dp / (dp - dq);
            spare[nout] = [
                p[0] + t * (q[0] - p[0]),
                p[1] + t * (q[1] - p[1]),
                p[2] + t * (q[2] - p[2]),
            ];
            nout += 1;
        }
    }
    std::mem::swap(cur, spare);
    nout
}

/// Box : box (module docs).
pub fn box_box(b1: &GeomPose, b2: &GeomPose, margin: f64, out: &mut ContactBuffer) -> usize {
    let (pos1, mat1, size1) = (v3(&b1.pos_m), mat9(b1), v3(&b1.size));
    let (pos2, mat2, size2) = (v3(&b2.pos_m), mat9(b2), v3(&b2.size));
    let pos21 = mul_mat_t_vec3(&mat1, &sub3(&pos2, &pos1));
    let pos12 = mul_mat_t_vec3(&mat2, &sub3(&pos1, &pos2));
    let rot = mul_mat_t_mat3(&mat1, &mat2);
    let mut rotabs = [0.0; 9];
    for i in 0..9 {
        rotabs[i] = rot[i].abs();
    }

    // stage 1: separating axes
    let septol = margin + SEPEPS * (size1[0] + size1[1] + size1[2] + size2[0] + size2[1] + size2[2]);
    let mut sep_best = -MAXVAL;
    let mut code: i32 = -1;
    for i in 0..3 {
        let radius2 = rotabs[3 * i] * size2[0] + rotabs[3 * i + 1] * size2[1] + rotabs[3 * i + 2] * size2[2];
        let sep = pos21[i].abs() - size1[i] - radius2;
        if sep > septol {
            return 0;
        }
        if sep > sep_best {
            sep_best = sep;
            code = i as i32;
        }
    }
    for j in 0..3 {
        let radius1 = rotabs[j] * size1[0] + rotabs[3 + j] * size1[1] + rotabs[6 + j] * size1[2];
        let sep = pos12[j].abs() - size2[j] - radius1;
        if sep > septol {
            return 0;
        }
        if sep > sep_best {
            sep_best = sep;
            code = 3 + j as i32;
        }
    }
    let sep_face = sep_best;
    let code_face = code;
    for i in 0..3 {
        for j in 0..3 {
            let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
            let mut ax1 = -rot[3 * i2 + j];
            let mut ax2 = rot[3 * i1 + j];
            let norm2 = ax1 * ax1 + ax2 * ax2;
            if norm2 < PAREPS {
                continue;
            }
            let inv = 1.0 / norm2.sqrt();
            ax1 *= inv;
            ax2 *= inv;
            let radius1 = size1[i1] * ax1.abs() + size1[i2] * ax2.abs();
            let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
            let a2_1 = ax1 * rot[3 * i1 + j1] + ax2 * rot[3 * i2 + j1];
            let a2_2 = ax1 * rot[3 * i1 + j2] + ax2 * rot[3 * i2 + j2];
            let radius2 = size2[j1] * a2_1.abs() + size2[j2] * a2_2.abs();
            let sep = (ax1 * pos21[i1] + ax2 * pos21[i2]).abs() - radius1 - radius2;
            if sep > septol {
                return 0;
            }
            if sep - EDGEBIAS * sep.abs() > sep_best && sep > sep_face {
                sep_best = sep;
                code = 6 + 3 * i as i32 + j as i32;
            }
        }
    }
    if code < 0 {
        return 0;
    }
    let edge_axis = |code: i32| {
        let i = ((code - 6) / 3) as usize;
        let j = ((code - 6) % 3) as usize;
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let mut axis = [0.0; 3];
        axis[i] = 0.0;
        axis[i1] = -rot[3 * i2 + j];
        axis[i2] = rot[3 * i1 + j];
        normalize3(&mut axis);
        axis
    };
    if code >= 6 {
        let axis = edge_axis(code);
        let face_dot = if code_face < 3 {
            axis[code_face as usize].abs()
        } else {
            let f = (code_face - 3) as usize;
            (axis[0] * rot[f] + axis[1] * rot[3 + f] + axis[2] * rot[6 + f]).abs()
        };
        if face_dot > 0.99 && sep_best < sep_face + 0.05 * sep_face.abs() + MINVAL {
            code = code_face;
        }
    }

    // stage 2a: edge-edge
    if code >= 6 {
        let i = ((code - 6) / 3) as usize;
        let j = ((code - 6) % 3) as usize;
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        let mut axis = edge_axis(code);
        if dot3(&axis, &pos21) < 0.0 {
            axis = [-axis[0], -axis[1], -axis[2]];
        }
        let a2 = [
            axis[0] * rot[0] + axis[1] * rot[3] + axis[2] * rot[6],
            axis[0] * rot[1] + axis[1] * rot[4] + axis[2] * rot[7],
            axis[0] * rot[2] + axis[1] * rot[5] + axis[2] * rot[8],
        ];
        let (mut amb1, mut amb2) = (None, None);
        if axis[i1].abs() < SGNEPS {
            amb1 = Some(i1);
        } else if axis[i2].abs() < SGNEPS {
            amb1 = Some(i2);
        }
        if a2[j1].abs() < SGNEPS {
            amb2 = Some(j1);
        } else if a2[j2].abs() < SGNEPS {
            amb2 = Some(j2);
        }
        let d2 = [rot[j], rot[3 + j], rot[6 + j]];
        let b = d2[i];
        let denom = 1.0 - b * b;
        let (mut w1, mut w2) = ([0.0; 3], [0.0; 3]);
        let mut best_d2 = MAXVAL;
        for v1 in 0..if amb1.is_some() { 2 } else { 1 } {
            for v2 in 0..if amb2.is_some() { 2 } else { 1 } {
                let mut c1 = [0.0; 3];
                c1[i] = 0.0;
                c1[i1] = if axis[i1] >= 0.0 { size1[i1] } else { -size1[i1] };
                c1[i2] = if axis[i2] >= 0.0 { size1[i2] } else { -size1[i2] };
                if let Some(a) = amb1
                    && v1 != 0
                {
                    c1[a] = -c1[a];
                }
                let mut cc = [0.0; 3];
                cc[j] = 0.0;
                cc[j1] = if a2[j1] >= 0.0 { -size2[j1] } else { size2[j1] };
                cc[j2] = if a2[j2] >= 0.0 { -size2[j2] } else { size2[j2] };
                if let Some(a) = amb2
                    && v2 != 0
                {
                    cc[a] = -cc[a];
                }
                let c2 = add3(&mul_mat_vec3(&rot, &cc), &pos21);
                let e = sub3(&c2, &c1);
                let d1e = e[i];
                let d2e = dot3(&d2, &e);
                let s = if denom < MINVAL { 0.0 } else { (d1e - b * d2e) / denom };
                let s = clip(s, -size1[i], size1[i]);
                let t = clip(b * s - d2e, -size2[j], size2[j]);
                let s = clip(d1e + b * t, -size1[i], size1[i]);
                let mut p1 = c1;
                p1[i] += s;
                let mut p2 = c2;
                add_to_scl(&mut p2, &d2, t);
                let gap = sub3(&p2, &p1);
                let gap2 = dot3(&gap, &gap);
                if gap2 < best_d2 {
                    best_d2 = gap2;
                    w1 = p1;
                    w2 = p2;
                }
            }
        }
        let gap = sub3(&w2, &w1);
        let dist = dot3(&gap, &axis);
        if dist > septol {
            return 0;
        }
        let mid = [0.5 * (w1[0] + w2[0]), 0.5 * (w1[1] + w2[1]), 0.5 * (w1[2] + w2[2])];
        let pos = add3(&mul_mat_vec3(&mat1, &mid), &pos1);
        let normal = mul_mat_vec3(&mat1, &axis);
        return push(out, dist, pos, normal);
    }

    // stage 2b: face contact
    let ref1 = code < 3;
    let a = if ref1 { code as usize } else { (code - 3) as usize };
    let (sizeref, sizeinc) = if ref1 { (size1, size2) } else { (size2, size1) };
    let (posref, matref) = if ref1 { (pos1, mat1) } else { (pos2, mat2) };
    let posoi = if ref1 { pos21 } else { pos12 };
    let rinc = if ref1 {
        rot
    } else {
        [rot[0], rot[3], rot[6], rot[1], rot[4], rot[7], rot[2], rot[5], rot[8]]
    };
    let sgn = if posoi[a] >= 0.0 { 1.0 } else { -1.0 };
    let mut binc = 0;
    for k in 1..3 {
        if rinc[3 * a + k].abs() > rinc[3 * a + binc].abs() {
            binc = k;
        }
    }
    let tinc = if sgn * rinc[3 * a + binc] > 0.0 { -1.0 } else { 1.0 };
    let (ax, ay) = ((a + 1) % 3, (a + 2) % 3);
    let (bu, bv) = ((binc + 1) % 3, (binc + 2) % 3);
    let (mut cx, mut du, mut dv) = ([0.0; 3], [0.0; 3], [0.0; 3]);
    for r in 0..3 {
        let c = match r {
            0 => ax,
            1 => ay,
            _ => a,
        };
        cx[r] = posoi[c] + tinc * sizeinc[binc] * rinc[3 * c + binc];
        du[r] = sizeinc[bu] * rinc[3 * c + bu];
        dv[r] = sizeinc[bv] * rinc[3 * c + bv];
    }
    cx[2] = sgn * cx[2] - sizeref[a];
    du[2] *= sgn;
    dv[2] *= sgn;
    const CORNER: [[f64; 2]; 4] = [[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]];
    let mut cur = [[0.0; 3]; MAXVERT];
    let mut spare = [[0.0; 3]; MAXVERT];
    for (k, cs) in CORNER.iter().enumerate() {
        let (su, sv) = (cs[0], cs[1]);
        cur[k] = [
            cx[0] + su * du[0] + sv * dv[0],
            cx[1] + su * du[1] + sv * dv[1],
            cx[2] + su * du[2] + sv * dv[2],
        ];
    }
    let mut nvert = 4;
    nvert = clip_half_plane(nvert, &mut cur, &mut spare, 0, 1.0, sizeref[ax]);
    nvert = clip_half_plane(nvert, &mut cur, &mut spare, 0, -1.0, sizeref[ax]);
    nvert = clip_half_plane(nvert, &mut cur, &mut spare, 1, 1.0, sizeref[ay]);
    nvert = clip_half_plane(nvert, &mut cur, &mut spare, 1, -1.0, sizeref[ay]);
    let mut accepted = [[0.0; 3]; MAXVERT];
    let mut naccept = 0;
    let dupe2 = DUPEPS * (sizeref[ax] * sizeref[ax] + sizeref[ay] * sizeref[ay]);
    for v in cur.iter().take(nvert) {
        if v[2] > margin {
            continue;
        }
        let dupe = accepted[..naccept].iter().any(|q| {
            let (dx, dy) = (q[0] - v[0], q[1] - v[1]);
            dx * dx + dy * dy < dupe2
        });
        if !dupe {
            accepted[naccept] = *v;
            naccept += 1;
        }
    }
    if naccept == 0 {
        return 0;
    }
    let nsign = if ref1 { sgn } else { -sgn };
    let normal = [nsign * matref[a], nsign * matref[3 + a], nsign * matref[6 + a]];
    let mut added = 0;
    for v in accepted.iter().take(naccept) {
        let mut posc = [0.0; 3];
        posc[ax] = v[0];
        posc[ay] = v[1];
        posc[a] = sgn * (sizeref[a] + 0.5 * v[2]);
        let pos = add3(&mul_mat_vec3(&matref, &posc), &posref);
        added += push(out, v[2], pos, normal);
    }
    added
}

#[cfg(test)]
mod tests {
    //! Closed forms: resting, penetrating, separated beyond the margin and within it.
    use super::*;
    use nalgebra::{Matrix3, Rotation3};

    fn pose(pos: [f64; 3], rot: Matrix3<f64>, size: [f64; 3]) -> GeomPose {
        GeomPose {
            pos_m: Vector3::from(pos),
            rot,
            size: Vector3::from(size),
        }
    }

    #[test]
    fn a_sphere_against_a_box_face_and_corner() {
        let id = Matrix3::identity();
        let b = pose([0.0; 3], id, [0.1, 0.2, 0.3]);
        let mut out = ContactBuffer::with_capacity(8);
        // above the +z face, 1 cm deep
        let s = pose([0.02, -0.05, 0.34], id, [0.05, 0.0, 0.0]);
        assert_eq!(sphere_box(&s, &b, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.01).abs() < 1e-15, "{}", c.dist_m);
        assert!((c.normal - Vector3::new(0.0, 0.0, -1.0)).amax() < 1e-15);
        assert!(
            (c.pos_m - Vector3::new(0.02, -0.05, 0.295)).amax() < 1e-15,
            "{:?}",
            c.pos_m
        );
        // 2 cm away: nothing, unless the margin reaches
        out.clear();
        let s = pose([0.0, 0.0, 0.37], id, [0.05, 0.0, 0.0]);
        assert_eq!(sphere_box(&s, &b, 0.0, &mut out), 0);
        assert_eq!(sphere_box(&s, &b, 0.03, &mut out), 1);
        assert!((out.as_slice()[0].dist_m - 0.02).abs() < 1e-15);
        // centre inside, 1 cm from the +x face: the normal into the box (−x), 6 cm deep
        out.clear();
        let s = pose([0.09, 0.0, 0.0], id, [0.05, 0.0, 0.0]);
        assert_eq!(sphere_box(&s, &b, 0.0, &mut out), 1);
        let c = out.as_slice()[0];
        assert!((c.dist_m + 0.06).abs() < 1e-15, "{}", c.dist_m);
        assert!((c.normal + Vector3::x()).amax() < 1e-15);
        assert!((c.pos_m - Vector3::new(0.07, 0.0, 0.0)).amax() < 1e-15, "{:?}", c.pos_m);
        // beside a corner along the diagonal
        out.clear();
        let d = 0.05 / 3f64.sqrt();
        let s = pose([0.1 + d, 0.2 + d, 0.3 + d], id, [0.06, 0.0, 0.0]);
        assert_eq!(sphere_box(&s, &b, 0.0, &mut out), 1);
        assert!((out.as_slice()[0].dist_m + 0.01).abs() < 1e-15);
    }

    #[test]
    fn a_capsule_lying_on_a_box_touches_at_two_points() {
        let id = Matrix3::identity();
        let b = pose([0.0; 3], id, [0.5, 0.5, 0.1]);
        let along_x = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2).into_inner();
        let c = pose([0.0, 0.0, 0.14], along_x, [0.05, 0.2, 0.0]);
        let mut out = ContactBuffer::with_capacity(8);
        assert_eq!(capsule_box(&c, &b, 0.0, &mut out), 2);
        for k in out.as_slice() {
            assert!((k.dist_m + 0.01).abs() < 1e-14, "{}", k.dist_m);
            assert!((k.normal - Vector3::new(0.0, 0.0, -1.0)).amax() < 1e-14);
            assert!((k.pos_m.x.abs() - 0.2).abs() < 1e-14, "{:?}", k.pos_m);
        }
        // lifted 2 cm above contact: only within a margin
        out.clear();
        let c = pose([0.0, 0.0, 0.17], along_x, [0.05, 0.2, 0.0]);
        assert_eq!(capsule_box(&c, &b, 0.0, &mut out), 0);
        assert_eq!(capsule_box(&c, &b, 0.03, &mut out), 2);
    }

    #[test]
    fn a_box_resting_on_a_box_gives_the_clipped_face() {
        let id = Matrix3::identity();
        let b1 = pose([0.0; 3], id, [0.2, 0.2, 0.1]);
        // a smaller box, 1 cm into the top face: its four bottom corners
        let b2 = pose([0.05, 0.0, 0.19], id, [0.1, 0.1, 0.1]);
        let mut out = ContactBuffer::with_capacity(16);
        assert_eq!(box_box(&b1, &b2, 0.0, &mut out), 4);
        for c in out.as_slice() {
            assert!((c.dist_m + 0.01).abs() < 1e-15, "{}", c.dist_m);
            assert!((c.normal - Vector3::z()).amax() < 1e-15);
            assert!((c.pos_m.z - 0.095).abs() < 1e-15);
        }
        // a box turned 45° about z on top of an equal one: the octagon of the clipped square
        out.clear();
        let turned = Rotation3::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4).into_inner();
        let b1 = pose([0.0; 3], id, [0.1, 0.1, 0.1]);
        let b2 = pose([0.0, 0.0, 0.199], turned, [0.1, 0.1, 0.1]);
        assert_eq!(box_box(&b1, &b2, 0.0, &mut out), 8);
        // separated 1 cm: none without margin
        out.clear();
        let b2 = pose([0.0, 0.0, 0.21], id, [0.1, 0.1, 0.1]);
        assert_eq!(box_box(&b1, &b2, 0.0, &mut out), 0);
        assert_eq!(box_box(&b1, &b2, 0.02, &mut out), 4);
        assert!((out.as_slice()[0].dist_m - 0.01).abs() < 1e-15);
    }
}
