//! The convex colliders of MuJoCo 4.0.1 (`engine_collision_convex.c`): every pair without a closed-form
//! collider (ellipsoids, cylinders against anything but planes and spheres, boxes against round or meshed
//! geoms, meshes) goes through [`convex_convex`] (`mjc_Convex`: the native GJK/EPA of [`super::gjk`], with up
//! to 4 contacts for two geoms with flat faces and 2 for a capsule against one when multi-contact
//! (`multiccd`) is on), and a plane against an ellipsoid or a mesh through [`plane_convex`]
//! (`mjc_PlaneConvex`: the deepest support point, then the other corners of the mesh polygon most opposed to
//! the plane, at most 4). Meshes collide as their convex hull ([`ConvexHull`]).
//!
//! Each shape is a support function (`mjc_*Support`), given a unit direction in world coordinates:
//! spheres, capsules (sphere swept along the axis), ellipsoids (the unit-sphere point scaled back), cylinders
//! (a disc edge point, the cap by the sign of the axial component), boxes (the corner by the signs of the
//! local components, ≥ 0 taking +; the corner's id recorded for multi-contact) and meshes (with fewer than 10
//! vertices the first vertex of greatest projection over all vertices, warm-started at the previous support
//! vertex; else a hill climb on the hull graph from the better of the previous vertex and the seed of the
//! direction's 3×3×3 grid cell, moving to a strictly better neighbour until none is). A geom's margin enters
//! as half the margin added along the direction to each support point; spheres and capsules are first
//! shrunk to a point and a segment and the margins and radii added to the distance after (MuJoCo's
//! `mjc_ccd`).

use super::gjk::{self, CcdConfig, CcdScratch, V3, add3, dot3, mul_mat_t_vec3, normalize3, scl3, sub3};
use super::narrow::CollisionGeom;
use super::{Contact, ContactBuffer};
use crate::geometry::hull::ConvexHull;
use crate::model::{ContactOptions, GeomKind};
use nalgebra::Vector3;

/// Which support function is in use: the shape's own, or a sphere's centre / a capsule's segment (MuJoCo
/// swaps `mjc_pointSupport` / `mjc_lineSupport` in while it measures their distance).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SupportMode {
    Shape,
    Point,
    Line,
}

/// A convex object for GJK/EPA (MuJoCo's `mjCCDObj`): the geom's pose (row-major rotation, as `geom_xmat`),
/// size and margin, warm-start state of the mesh search, and the support points of the last simplex.
#[derive(Debug, Clone)]
pub(crate) struct CcdObj<'a> {
    pub kind: GeomKind,
    pub mode: SupportMode,
    pub size: [f64; 3],
    pub pos: V3,
    pub mat: [f64; 9],
    pub margin: f64,
    /// Last support vertex: mesh vertex, box corner (bits x, y, z), cylinder cap (0 top, 1 bottom); -1 none.
    pub vertindex: i32,
    /// Last hill-climb vertex (hull graph id); -1 none.
    pub meshindex: i32,
    pub suppvert: [f64; 12],
    pub suppind: [i32; 4],
    pub nsupp: usize,
    pub hull: Option<&'a ConvexHull>,
}

/// A single-precision coordinate of a mesh vertex times a direction (MuJoCo's `dot3f`).
#[inline]
fn dot3f(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `mat · local + pos` (MuJoCo's `localToGlobal`).
#[inline]
fn local_to_global(mat: &[f64; 9], local: &V3, pos: &V3) -> V3 {
    let mut r = gjk::mul_mat_vec3(mat, local);
    r[0] += pos[0];
    r[1] += pos[1];
    r[2] += pos[2];
    r
}

impl<'a> CcdObj<'a> {
    /// MuJoCo's `mjc_initCCDObj` for a geom (a mesh without hull data searches nothing: its centre).
    pub fn new(g: &CollisionGeom<'a>, margin: f64) -> Self {
        let r = &g.pose.rot;
        CcdObj {
            kind: g.kind,
            mode: SupportMode::Shape,
            size: [g.pose.size.x, g.pose.size.y, g.pose.size.z],
            pos: [g.pose.pos_m.x, g.pose.pos_m.y, g.pose.pos_m.z],
            mat: [
                r[(0, 0)],
                r[(0, 1)],
                r[(0, 2)],
                r[(1, 0)],
                r[(1, 1)],
                r[(1, 2)],
                r[(2, 0)],
                r[(2, 1)],
                r[(2, 2)],
            ],
            margin,
            vertindex: -1,
            meshindex: -1,
            suppvert: [0.0; 12],
            suppind: [0; 4],
            nsupp: 0,
            hull: g.hull,
        }
    }

    /// MuJoCo's `mjc_center`: the geom's position.
    pub fn center(&self) -> V3 {
        self.pos
    }

    /// The support point along the unit direction `dir` (world), per shape (module docs).
    pub fn support(&mut self, dir: &V3) -> V3 {
        match self.mode {
            SupportMode::Point => return self.pos,
            SupportMode::Line => {
                let m = &self.mat;
                let d = m[2] * dir[0] + m[5] * dir[1] + m[8] * dir[2];
                let scl = if d >= 0.0 { self.size[1] } else { -self.size[1] };
                return [
                    m[2] * scl + self.pos[0],
                    m[5] * scl + self.pos[1],
                    m[8] * scl + self.pos[2],
                ];
            }
            SupportMode::Shape => {}
        }
        let (mat, pos, size) = (&self.mat, &self.pos, &self.size);
        match self.kind {
            GeomKind::Sphere => {
                let r = size[0];
                [r * dir[0] + pos[0], r * dir[1] + pos[1], r * dir[2] + pos[2]]
            }
            GeomKind::Capsule => {
                let l = mul_mat_t_vec3(mat, dir);
                let mut s = [l[0] * size[0], l[1] * size[0], l[2] * size[0]];
                s[2] += if l[2] >= 0.0 { size[1] } else { -size[1] };
                local_to_global(mat, &s, pos)
            }
            GeomKind::Ellipsoid => {
                let l = mul_mat_t_vec3(mat, dir);
                let mut s = [l[0] * size[0], l[1] * size[1], l[2] * size[2]];
                let norm2 = s[0] * s[0] + s[1] * s[1] + s[2] * s[2];
                if norm2 < gjk::MINVAL * gjk::MINVAL {
                    return [
                        mat[0] * size[0] + pos[0],
                        mat[3] * size[0] + pos[1],
                        mat[6] * size[0] + pos[2],
                    ];
                }
                let inv = 1.0 / norm2.sqrt();
                s[0] *= inv * size[0];
                s[1] *= inv * size[1];
                s[2] *= inv * size[2];
                local_to_global(mat, &s, pos)
            }
            GeomKind::Cylinder => {
                let l = mul_mat_t_vec3(mat, dir);
                let n2 = l[0] * l[0] + l[1] * l[1];
                let scl = if n2 >= gjk::MINVAL * gjk::MINVAL {
                    size[0] / n2.sqrt()
                } else {
                    0.0
                };
                let s = [scl * l[0], scl * l[1], if l[2] >= 0.0 { size[1] } else { -size[1] }];
                self.vertindex = if l[2] >= 0.0 { 0 } else { 1 };
                local_to_global(mat, &s, pos)
            }
            GeomKind::Box => {
                let l = mul_mat_t_vec3(mat, dir);
                let s = [
                    if l[0] >= 0.0 { size[0] } else { -size[0] },
                    if l[1] >= 0.0 { size[1] } else { -size[1] },
                    if l[2] >= 0.0 { size[2] } else { -size[2] },
                ];
                self.vertindex = i32::from(s[0] > 0.0) | (i32::from(s[1] > 0.0) << 1) | (i32::from(s[2] > 0.0) << 2);
                local_to_global(mat, &s, pos)
            }
            GeomKind::Mesh => self.mesh_support(dir),
            GeomKind::Plane => *pos,
        }
    }

    /// MuJoCo's `mjc_meshSupport` (exhaustive) or `mjc_hillclimbSupport`.
    fn mesh_support(&mut self, dir: &V3) -> V3 {
        let Some(h) = self.hull else { return self.pos };
        if h.vert.is_empty() {
            return self.pos;
        }
        let local = mul_mat_t_vec3(&self.mat, dir);
        let imax = match (&h.graph, h.hill_climbs()) {
            (Some(g), true) => {
                let vert = |l: usize| &h.vert[g.globalid[l] as usize];
                let cell = |x: f64| usize::from(x > 0.4) + 1 - usize::from(x < -0.4);
                let grid = h.extrema[cell(local[0]) * 9 + cell(local[1]) * 3 + cell(local[2])] as usize;
                let mut imax = match usize::try_from(self.meshindex) {
                    Ok(cached) if cached < g.globalid.len() => {
                        let cached_dot = dot3f(&local, vert(cached));
                        let seed_dot = dot3f(&local, vert(grid));
                        if seed_dot > cached_dot { grid } else { cached }
                    }
                    _ => grid,
                };
                let mut max = dot3f(&local, vert(imax));
                // climb until no neighbour is better (each step strictly increases the projection)
                let mut prev = usize::MAX;
                let mut steps = 0;
                while imax != prev && steps <= g.globalid.len() {
                    prev = imax;
                    steps += 1;
                    let mut i = g.edge_adr[imax] as usize;
                    while let Some(&sub) = g.edge_localid.get(i) {
                        let Ok(sub) = usize::try_from(sub) else { break };
                        let vdot = dot3f(&local, vert(sub));
                        if vdot > max {
                            max = vdot;
                            imax = sub;
                        }
                        i += 1;
                    }
                }
                self.meshindex = imax as i32;
                g.globalid[imax] as usize
            }
            _ => {
                let mut max = -f64::from(f32::MAX);
                let mut imax = 0usize;
                if let Ok(cached) = usize::try_from(self.vertindex)
                    && cached < h.vert.len()
                {
                    imax = cached;
                    max = dot3f(&local, &h.vert[imax]);
                }
                for (i, v) in h.vert.iter().enumerate() {
                    let vdot = dot3f(&local, v);
                    if vdot > max {
                        max = vdot;
                        imax = i;
                    }
                }
                imax
            }
        };
        self.vertindex = imax as i32;
        local_to_global(&self.mat, &h.vert[imax], &self.pos)
    }
}

/// MuJoCo's `maxContacts` of `mjc_Convex`: 4 for two geoms with flat faces (boxes, meshes, cylinders), 2 for a
/// capsule against one of those or a capsule, else 1; 1 when multi-contact is off.
fn max_contacts(k1: GeomKind, k2: GeomKind, multiccd: bool) -> usize {
    if k1 == GeomKind::Box && k2 == GeomKind::Box {
        return 8;
    }
    if !multiccd {
        return 1;
    }
    let face = |k| matches!(k, GeomKind::Box | GeomKind::Mesh | GeomKind::Cylinder);
    let edge = |k| k == GeomKind::Capsule;
    if face(k1) && face(k2) {
        return 4;
    }
    if (edge(k1) && face(k2)) || (face(k1) && edge(k2)) || (edge(k1) && edge(k2)) {
        return 2;
    }
    1
}

fn push(out: &mut ContactBuffer, dist: f64, pos: V3, normal: V3) -> usize {
    usize::from(out.push(Contact {
        dist_m: dist,
        pos_m: Vector3::from(pos),
        normal: Vector3::from(normal),
        tangent_hint: Vector3::zeros(),
    }))
}

/// MuJoCo's `mjc_Convex` with the native collider (`mjc_penetration`): GJK/EPA on the two geoms inflated by
/// half the pair's `margin` each, up to [`max_contacts`] contacts; each contact's distance is `margin` plus
/// the witness points' signed distance, its point midway between them, its normal from the witness point on
/// geom 2 to that on geom 1 (from geom 1 towards geom 2 when they penetrate). No contact unless they
/// penetrate once inflated.
pub fn convex_convex(
    g1: &CollisionGeom,
    g2: &CollisionGeom,
    margin: f64,
    opt: &ContactOptions,
    scratch: &mut CcdScratch,
    out: &mut ContactBuffer,
) -> usize {
    let mut o1 = CcdObj::new(g1, margin);
    let mut o2 = CcdObj::new(g2, margin);
    let nconmax = max_contacts(g1.kind, g2.kind, opt.multiccd_enabled);
    let config = CcdConfig {
        max_iterations: opt.ccd_iterations,
        tolerance: opt.ccd_tolerance,
        max_contacts: nconmax,
        dist_cutoff: 0.0,
    };
    let dist = gjk::ccd(&config, scratch, &mut o1, &mut o2);
    // no contact unless they penetrate (a NaN distance included)
    if dist.is_nan() || dist >= 0.0 {
        return 0;
    }
    let st = &scratch.status;
    let mut added = 0;
    for i in 0..st.nx.min(gjk::MAXCONPAIR) {
        let x1 = [st.x1[3 * i], st.x1[3 * i + 1], st.x1[3 * i + 2]];
        let x2 = [st.x2[3 * i], st.x2[3 * i + 1], st.x2[3 * i + 2]];
        let pos = scl3(&add3(&x1, &x2), 0.5);
        let mut normal = sub3(&x1, &x2);
        normalize3(&mut normal);
        added += push(out, margin + st.dist[i], pos, normal);
    }
    added
}

/// MuJoCo's `hull4f`: up to 4 corners of a mesh polygon, from corner `a`, of greatest quadrilateral area.
fn hull4f(res: &mut [usize; 4], vert: &[[f64; 3]], idx: &[u32], a: usize) -> usize {
    let nhull = idx.len();
    let (mut b, mut c, mut d) = ((a + 1) % nhull, (a + 2) % nhull, (a + 3) % nhull);
    *res = [a, b, c, d];
    if nhull <= 4 {
        return nhull;
    }
    let p = |i: usize| &vert[idx[i] as usize];
    let area = |a: usize, b: usize, c: usize, d: usize| {
        let ca = sub3(p(a), p(c));
        let db = sub3(p(b), p(d));
        0.5 * gjk::norm3(&gjk::cross3(&ca, &db))
    };
    let mut m = area(a, b, c, d);
    loop {
        let d_next = (d + 1) % nhull;
        let m_next = area(a, b, c, d_next);
        if gjk::not_above(m_next, m) {
            break;
        }
        d = d_next;
        m = m_next;
        *res = [a, b, c, d];
        loop {
            let c_next = (c + 1) % nhull;
            let m_next = area(a, b, c_next, d);
            if gjk::not_above(m_next, m) {
                break;
            }
            c = c_next;
            m = m_next;
            *res = [a, b, c, d];
        }
        loop {
            let b_next = (b + 1) % nhull;
            let m_next = area(a, b_next, c, d);
            if gjk::not_above(m_next, m) {
                break;
            }
            b = b_next;
            m = m_next;
            *res = [a, b, c, d];
        }
    }
    4
}

/// MuJoCo's `mjc_PlaneConvex`: the plane (`g1`'s z axis through its position) against an ellipsoid or mesh
/// `g2`. The support point of `g2` against the normal is the first contact when within `margin`; for a mesh,
/// the other corners (at most 3, MuJoCo's largest-area choice for larger polygons, from that vertex on) of
/// the mesh polygon through it most opposed to the plane follow, each if within `margin` of the plane and not
/// above the mesh's centre. Points are midway between the surfaces, normals the plane's.
pub fn plane_convex(plane: &CollisionGeom, g2: &CollisionGeom, margin: f64, out: &mut ContactBuffer) -> usize {
    let pos1 = [plane.pose.pos_m.x, plane.pose.pos_m.y, plane.pose.pos_m.z];
    let z = plane.pose.rot.column(2);
    let normal = [z[0], z[1], z[2]];
    let mut obj = CcdObj::new(g2, 0.0);
    let dir = [-normal[0], -normal[1], -normal[2]];
    let v = obj.support(&dir);
    let dist = dot3(&normal, &sub3(&v, &pos1));
    if !matches!(
        dist.partial_cmp(&margin),
        Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
    ) {
        return 0;
    }
    let mut pos = v;
    for k in 0..3 {
        pos[k] += normal[k] * (-0.5 * dist);
    }
    let mut added = push(out, dist, pos, normal);
    let Some(h) = g2.hull.filter(|_| g2.kind == GeomKind::Mesh) else {
        return added;
    };
    let Ok(vi) = usize::try_from(obj.vertindex) else {
        return added;
    };
    if h.poly_adr.is_empty() || vi >= h.map_adr.len() {
        return added;
    }
    let local_normal = mul_mat_t_vec3(&obj.mat, &normal);
    let (ma, mn) = (h.map_adr[vi] as usize, h.map_num[vi] as usize);
    let mut best_poly = None;
    let mut best_dot = 1.0;
    for &idx in &h.map[ma..ma + mn] {
        let pn = h.poly_normal[idx as usize];
        let ndot = pn[0] * local_normal[0] + pn[1] * local_normal[1] + pn[2] * local_normal[2];
        if ndot < best_dot {
            best_dot = ndot;
            best_poly = Some(idx as usize);
        }
    }
    let Some(bp) = best_poly else { return added };
    let (fa, fnum) = (h.poly_adr[bp] as usize, h.poly_num[bp] as usize);
    let face = &h.poly_vert[fa..fa + fnum];
    if face.is_empty() {
        return added;
    }
    let a = face.iter().position(|&f| f as usize == vi).unwrap_or(0);
    let mut indices = [0usize; 4];
    let n = hull4f(&mut indices, &h.vert, face, a);
    let pos2 = obj.pos;
    for &ind in indices.iter().take(n).skip(1) {
        let local = h.vert[face[ind] as usize];
        let pnt = local_to_global(&obj.mat, &local, &pos2);
        let vdist = dot3(&normal, &sub3(&pnt, &pos1));
        if vdist > margin || dot3(&normal, &sub3(&pnt, &pos2)) > 0.0 {
            continue;
        }
        let mut p = pnt;
        for k in 0..3 {
            p[k] += normal[k] * (-0.5 * vdist);
        }
        added += push(out, vdist, p, normal);
    }
    added
}
