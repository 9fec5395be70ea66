//! MuJoCo 4.0.1's native convex collision (`engine_collision_gjk.c`): GJK for the distance of two convex sets
//! (Montanari, Petrinic, Barbieri, ToG 2017: the signed-volume distance subalgorithm), EPA for the penetration
//! depth of intersecting ones, and the multi-contact recovery (`mjc_multicontact`) that clips the two touching
//! features against each other. The arithmetic follows MuJoCo's operation by operation (same formulas, same
//! order, same tolerances and tie rules), so that the witness points — and the contacts made from them — are
//! MuJoCo's to the bit (`tests/crosscheck_colliders.rs`):
//!
//! - GJK's next point is the origin's exact projection on the simplex's plane or line; it stops on a
//!   separating support point, the Frank–Wolfe duality gap (½·tolerance², 0 for two discrete shapes), a
//!   tetrahedron holding the origin, or a converged norm;
//! - EPA starts from GJK's final simplex (a hexahedron around a segment or on a triangle, repaired or reduced to
//!   a tetrahedron when it is not convex, or the tetrahedron itself), expands by support points along the
//!   nearest face's normal until the upper and lower bounds of the depth meet within the tolerance (1e-15 for
//!   discrete shapes), at most `ccd_iterations` (≤ 1000) times, with the polytope's faces, map and horizon in
//!   fixed arrays sized once ([`CcdScratch`]);
//! - multi-contact finds, from the support features of the final simplex, two anti-parallel faces (within
//!   0.996) or an edge in a face (within 0.0888; a cylinder's edge is its generator facing the other face), and
//!   clips one against the other (Sutherland–Hodgman), keeping points within the margin of the reference face,
//!   at most 4 (the largest-area quadrilateral) for faces, the two farthest apart for an edge.
//!
//! Sources: the MuJoCo repository's `engine_collision_gjk.c` (the version with `mjc_gjk`) for the structure, and
//! for what 4.0.1 changed since (the GJK step, `S1D`/`S2D`, the initial polytopes with `replaceSimplex2`,
//! `recoverHexa`, `originOnEdge` and `replaceBestSimplex3`, EPA's stopping and horizon tolerances,
//! `polygonClip`'s crossings, `geomEdgeNormals`' cylinder) the released 4.0.1 library itself, whose behaviour
//! these functions reproduce (GJK trajectories through its exported `mjc_gjk`, `mjc_ccd` and
//! `mjc_multicontact` on recorded states, and its machine code where those did not decide).
//!
//! Nothing here allocates: every buffer is in [`CcdScratch`], created once. The objects ([`CcdObj`]) and their
//! support functions are in [`super::convex`].

use super::convex::{CcdObj, SupportMode};
use crate::model::GeomKind;

pub(crate) type V3 = [f64; 3];

/// MuJoCo's `mjMINVAL`, its square, `mjMAX_LIMIT`.
pub(crate) const MINVAL: f64 = 1e-15;
const MINVAL2: f64 = MINVAL * MINVAL;
pub(crate) const MAX_LIMIT: f64 = f64::MAX;
/// `mjMINDIST2/3/4` and `mjMINEPATOL` in double precision.
const MINDIST: f64 = MINVAL2;
const MINEPATOL: f64 = MINVAL;
const MINEPATOL2: f64 = MINEPATOL * MINEPATOL;
/// `mjFACE_TOL`, `mjEDGE_TOL` (about 5.1°).
const FACE_TOL: f64 = 0.996;
const EDGE_TOL: f64 = 0.0888;
/// `mjMAXCONPAIR`.
pub(crate) const MAXCONPAIR: usize = 50;

/// EPA status (`mjEPAStatus`).
pub(crate) const EPA_NOCONTACT: i32 = -1;
const EPA_P2_NONCONVEX: i32 = 2;
const EPA_P3_BAD_NORMAL: i32 = 4;
const EPA_P3_INVALID_V4: i32 = 5;
const EPA_P3_INVALID_V5: i32 = 6;
const EPA_P3_MISSING_ORIGIN: i32 = 7;
const EPA_P3_ORIGIN_ON_FACE: i32 = 8;
const EPA_P4_MISSING_ORIGIN: i32 = 9;

// ---------------------------------------------------------------------------------------------------------
// 3-D vector helpers, each MuJoCo's inline function with the same operation order

#[inline]
pub(crate) fn add3(a: &V3, b: &V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn sub3(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn dot3(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn norm3(a: &V3) -> f64 {
    dot3(a, a).sqrt()
}
#[inline]
pub(crate) fn scl3(a: &V3, s: f64) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}
/// `v1 + s·v2` (MuJoCo's `addScl3`).
#[inline]
pub(crate) fn add_scl3(a: &V3, b: &V3, s: f64) -> V3 {
    [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]]
}
#[inline]
pub(crate) fn cross3(a: &V3, b: &V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// Determinant of the 3×3 matrix with columns a, b, c: a · (b × c).
#[inline]
fn det3(a: &V3, b: &V3, c: &V3) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) + a[2] * (b[0] * c[1] - b[1] * c[0])
}
/// MuJoCo's `mju_normalize3`: in place, by the reciprocal; (1, 0, 0) below mjMINVAL. Returns the length.
#[inline]
pub(crate) fn normalize3(v: &mut V3) -> f64 {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n < MINVAL {
        *v = [1.0, 0.0, 0.0];
    } else {
        let inv = 1.0 / n;
        v[0] *= inv;
        v[1] *= inv;
        v[2] *= inv;
    }
    n
}
/// `mat · v` for a row-major 3×3 (MuJoCo's `mju_mulMatVec3`).
#[inline]
pub(crate) fn mul_mat_vec3(m: &[f64; 9], v: &V3) -> V3 {
    [
        m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
        m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
        m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
    ]
}
/// `matᵀ · v` (MuJoCo's `mju_mulMatTVec3`).
#[inline]
pub(crate) fn mul_mat_t_vec3(m: &[f64; 9], v: &V3) -> V3 {
    [
        m[0] * v[0] + m[3] * v[1] + m[6] * v[2],
        m[1] * v[0] + m[4] * v[1] + m[7] * v[2],
        m[2] * v[0] + m[5] * v[1] + m[8] * v[2],
    ]
}
/// `mat · (l1, l2, l3) + pos` (MuJoCo's `globalcoord`).
#[inline]
fn globalcoord(m: &[f64; 9], pos: Option<&V3>, l1: f64, l2: f64, l3: f64) -> V3 {
    let mut r = [
        m[0] * l1 + m[1] * l2 + m[2] * l3,
        m[3] * l1 + m[4] * l2 + m[5] * l3,
        m[6] * l1 + m[7] * l2 + m[8] * l3,
    ];
    if let Some(p) = pos {
        r[0] += p[0];
        r[1] += p[1];
        r[2] += p[2];
    }
    r
}

/// A polytope vertex: the Minkowski-difference point and the two support points (with mesh/box vertex ids).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Vertex {
    vert: V3,
    vert1: V3,
    vert2: V3,
    index1: i32,
    index2: i32,
}

/// A polytope face (MuJoCo's `Face`; vertices unpacked).
#[derive(Debug, Clone, Copy, Default)]
struct Face {
    verts: [usize; 3],
    adj: [usize; 3],
    v: V3,
    dist2: f64,
    /// Position in the map; -1 not in the map, -2 deleted.
    index: i32,
}

/// What one run of [`ccd`] found (MuJoCo's `mjCCDStatus`).
#[derive(Debug, Clone)]
pub(crate) struct CcdStatus {
    pub separated: bool,
    pub dist: [f64; MAXCONPAIR],
    pub x1: [f64; 3 * MAXCONPAIR],
    pub x2: [f64; 3 * MAXCONPAIR],
    pub nx: usize,
    max_iterations: usize,
    tolerance: f64,
    max_contacts: usize,
    dist_cutoff: f64,
    gjk_iterations: usize,
    epa_iterations: usize,
    epa_status: i32,
}

impl Default for CcdStatus {
    fn default() -> Self {
        CcdStatus {
            separated: false,
            dist: [0.0; MAXCONPAIR],
            x1: [0.0; 3 * MAXCONPAIR],
            x2: [0.0; 3 * MAXCONPAIR],
            nx: 0,
            max_iterations: 0,
            tolerance: 0.0,
            max_contacts: 0,
            dist_cutoff: 0.0,
            gjk_iterations: 0,
            epa_iterations: 0,
            epa_status: EPA_NOCONTACT,
        }
    }
}

/// How one run of [`ccd`] is configured (MuJoCo's `mjCCDConfig`).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CcdConfig {
    pub max_iterations: usize,
    pub tolerance: f64,
    pub max_contacts: usize,
    pub dist_cutoff: f64,
}

/// The buffers of GJK/EPA/multi-contact, sized once (MuJoCo's `mjc_ccdSize` buffer): the EPA polytope for
/// `iterations` expansions and the clipping polygons for meshes of at most `polygon_vertices` vertices per
/// polygon and `vertex_degree` polygons per vertex (at least a cylinder's 16-gon and a box's 3 faces).
#[derive(Debug, Clone)]
pub struct CcdScratch {
    /// The last run's result (read by the caller after [`ccd`]).
    pub(crate) status: CcdStatus,
    buf: CcdBuffers,
}

/// The polytope's, EPA's and multi-contact's arrays (kept apart from [`CcdStatus`] so that a run borrows the
/// two separately, without moving the status in and out).
#[derive(Debug, Clone)]
struct CcdBuffers {
    iterations: usize,
    verts: Vec<Vertex>,
    faces: Vec<Face>,
    map: Vec<usize>,
    hor_indices: Vec<usize>,
    hor_edges: Vec<usize>,
    /// Explicit stack for the horizon's depth-first walk (MuJoCo recurses).
    hor_stack: Vec<HorizonFrame>,
    idx1: Vec<usize>,
    idx2: Vec<usize>,
    n1: Vec<V3>,
    n2: Vec<V3>,
    /// Edge directions of the two objects' support features (kept apart from their face normals).
    e1: Vec<V3>,
    e2: Vec<V3>,
    endverts: Vec<V3>,
    face1: Vec<V3>,
    face2: Vec<V3>,
    polygon: Vec<V3>,
    clipped: Vec<V3>,
    pn: Vec<V3>,
}

#[derive(Debug, Clone, Copy, Default)]
struct HorizonFrame {
    face: usize,
    e: usize,
    k: usize,
    verts: [usize; 3],
    ret: i32,
    /// The neighbour being visited (its edge) when this frame waits for a child.
    pending: Option<(usize, usize)>,
}

impl CcdScratch {
    /// Buffers for `iterations` (`ccd_iterations`) and meshes with polygons of at most `polygon_vertices`
    /// vertices and vertices in at most `vertex_degree` polygons.
    pub fn new(iterations: usize, polygon_vertices: usize, vertex_degree: usize) -> Self {
        let n = iterations.clamp(1, 1000);
        let npoly = polygon_vertices.max(16);
        let ndeg = vertex_degree.max(3);
        CcdScratch {
            status: CcdStatus::default(),
            buf: CcdBuffers::new(n, npoly, ndeg),
        }
    }

    /// The last run's GJK iterations, EPA iterations, EPA status and witness count.
    pub(crate) fn debug_stats(&self) -> (usize, usize, i32, usize) {
        let s = &self.status;
        (s.gjk_iterations, s.epa_iterations, s.epa_status, s.nx)
    }

    /// The EPA iterations these buffers hold.
    pub fn iterations(&self) -> usize {
        self.buf.iterations
    }
}

impl CcdBuffers {
    fn new(n: usize, npoly: usize, ndeg: usize) -> Self {
        let maxedges = 24 + n.saturating_sub(35);
        CcdBuffers {
            iterations: n,
            verts: vec![Vertex::default(); 5 + n + 1],
            faces: vec![Face::default(); 6 * n],
            map: vec![0; 6 * n],
            hor_indices: vec![0; maxedges],
            hor_edges: vec![0; maxedges],
            hor_stack: Vec::with_capacity(6 * n + 4),
            idx1: vec![0; ndeg],
            idx2: vec![0; ndeg],
            n1: vec![[0.0; 3]; ndeg],
            n2: vec![[0.0; 3]; ndeg],
            e1: vec![[0.0; 3]; ndeg],
            e2: vec![[0.0; 3]; ndeg],
            endverts: vec![[0.0; 3]; ndeg],
            face1: vec![[0.0; 3]; npoly],
            face2: vec![[0.0; 3]; npoly],
            polygon: vec![[0.0; 3]; 2 * npoly + 8],
            clipped: vec![[0.0; 3]; 2 * npoly + 8],
            pn: vec![[0.0; 3]; npoly],
        }
    }
}

/// The polytope's bookkeeping beside its arrays.
struct Polytope {
    nverts: usize,
    nfaces: usize,
    maxfaces: usize,
    center: V3,
    nmap: usize,
    nedges: usize,
    maxedges: usize,
    w: V3,
}

// ------------------------------------------------------------------------------------------------ GJK

/// Both objects discrete (MuJoCo's `discreteGeom`): no margin and a point, a segment, a box or a mesh.
fn discrete(o: &CcdObj) -> bool {
    if o.margin != 0.0 {
        return false;
    }
    if matches!(o.mode, SupportMode::Point | SupportMode::Line) {
        return true;
    }
    matches!(o.kind, GeomKind::Box | GeomKind::Mesh)
}

/// Support points of both objects (MuJoCo's `support`): `dir` on object 1, `dir_neg` on object 2, each pushed
/// out by half its margin.
fn support(o1: &mut CcdObj, o2: &mut CcdObj, dir: &V3, dir_neg: &V3) -> Vertex {
    let mut vert1 = o1.support(dir);
    if o1.margin > 0.0 {
        let m = 0.5 * o1.margin;
        vert1[0] += dir[0] * m;
        vert1[1] += dir[1] * m;
        vert1[2] += dir[2] * m;
    }
    let mut vert2 = o2.support(dir_neg);
    if o2.margin > 0.0 {
        let m = 0.5 * o2.margin;
        vert2[0] += dir_neg[0] * m;
        vert2[1] += dir_neg[1] * m;
        vert2[2] += dir_neg[2] * m;
    }
    Vertex {
        vert: sub3(&vert1, &vert2),
        vert1,
        vert2,
        index1: o1.vertindex,
        index2: o2.vertindex,
    }
}

/// MuJoCo's `gjkSupport`: along −x_k on object 1 (normalised by `x_norm`).
fn gjk_support(o1: &mut CcdObj, o2: &mut CcdObj, x_k: &V3, x_norm: f64) -> Vertex {
    let dir_neg = scl3(x_k, 1.0 / x_norm);
    let dir = scl3(&dir_neg, -1.0);
    support(o1, o2, &dir, &dir_neg)
}

/// MuJoCo's `lincomb` of up to 4 vectors.
#[inline]
fn lincomb(coef: &[f64; 4], n: usize, v: &[V3; 4]) -> V3 {
    match n {
        1 => [coef[0] * v[0][0], coef[0] * v[0][1], coef[0] * v[0][2]],
        2 => [
            coef[0] * v[0][0] + coef[1] * v[1][0],
            coef[0] * v[0][1] + coef[1] * v[1][1],
            coef[0] * v[0][2] + coef[1] * v[1][2],
        ],
        3 => [
            coef[0] * v[0][0] + coef[1] * v[1][0] + coef[2] * v[2][0],
            coef[0] * v[0][1] + coef[1] * v[1][1] + coef[2] * v[2][1],
            coef[0] * v[0][2] + coef[1] * v[1][2] + coef[2] * v[2][2],
        ],
        4 => [
            coef[0] * v[0][0] + coef[1] * v[1][0] + coef[2] * v[2][0] + coef[3] * v[3][0],
            coef[0] * v[0][1] + coef[1] * v[1][1] + coef[2] * v[2][1] + coef[3] * v[3][1],
            coef[0] * v[0][2] + coef[1] * v[1][2] + coef[2] * v[2][2] + coef[3] * v[3][2],
        ],
        _ => [0.0; 3],
    }
}

fn lincomb3(coef: &[f64; 3], a: &V3, b: &V3, c: &V3) -> V3 {
    lincomb(&[coef[0], coef[1], coef[2], 0.0], 3, &[*a, *b, *c, [0.0; 3]])
}

fn lincomb2(coef: &[f64; 2], a: &V3, b: &V3) -> V3 {
    lincomb(&[coef[0], coef[1], 0.0, 0.0], 2, &[*a, *b, [0.0; 3], [0.0; 3]])
}

fn vec_at(s: &[f64; 12], i: usize) -> V3 {
    [s[3 * i], s[3 * i + 1], s[3 * i + 2]]
}

/// MuJoCo 4's `projectOriginPlane`: the origin projected on the plane of (v1, v2, v3), from the normal at v2,
/// then v1, then v3 (the first usable one); `None` when a normal vanishes.
fn project_origin_plane(v1: &V3, v2: &V3, v3: &V3) -> Option<V3> {
    let diff21 = sub3(v2, v1);
    let diff31 = sub3(v3, v1);
    let diff32 = sub3(v3, v2);
    let n = cross3(&diff32, &diff21);
    let nv = dot3(&n, v2);
    let nn = dot3(&n, &n);
    if nn == 0.0 {
        return None;
    }
    if nv != 0.0 && nn > MINVAL {
        return Some(scl3(&n, nv / nn));
    }
    let n = cross3(&diff21, &diff31);
    let nv = dot3(&n, v1);
    let nn = dot3(&n, &n);
    if nn == 0.0 {
        return None;
    }
    if nv != 0.0 && nn > MINVAL {
        return Some(scl3(&n, nv / nn));
    }
    let n = cross3(&diff31, &diff32);
    let nv = dot3(&n, v3);
    let nn = dot3(&n, &n);
    if nn == 0.0 {
        return None;
    }
    Some(scl3(&n, nv / nn))
}

/// MuJoCo 4's `projectOriginLine`: `v2 − (v2·d / d·d)·d` with `d = v2 − v1`; `None` when the points coincide
/// (`d·d < mjMINVAL²`).
fn project_origin_line(v1: &V3, v2: &V3) -> Option<V3> {
    let diff = sub3(v2, v1);
    let dd = dot3(&diff, &diff);
    if dd < MINVAL2 {
        return None;
    }
    let scl = -(dot3(v2, &diff) / dd);
    Some([v2[0] + scl * diff[0], v2[1] + scl * diff[1], v2[2] + scl * diff[2]])
}

/// 1 both positive, -1 both negative, 0 otherwise (MuJoCo's `sameSign2`).
#[inline]
fn same_sign2(a: f64, b: f64) -> i32 {
    if a > 0.0 && b > 0.0 {
        return 1;
    }
    if a < 0.0 && b < 0.0 {
        return -1;
    }
    0
}

/// MuJoCo's `subdistance` (Montanari et al. 2017): barycentric coordinates of the point of the n-simplex
/// nearest the origin.
fn subdistance(lambda: &mut [f64; 4], n: usize, s: &[f64; 12]) {
    *lambda = [0.0; 4];
    let (s1, s2, s3, s4) = (vec_at(s, 0), vec_at(s, 1), vec_at(s, 2), vec_at(s, 3));
    match n {
        4 => s3d(lambda, &s1, &s2, &s3, &s4),
        3 => {
            let mut l = [0.0; 3];
            s2d(&mut l, &s1, &s2, &s3);
            lambda[..3].copy_from_slice(&l);
        }
        2 => {
            let mut l = [0.0; 2];
            s1d(&mut l, &s1, &s2);
            lambda[..2].copy_from_slice(&l);
        }
        _ => lambda[0] = 1.0,
    }
}

/// MuJoCo's `S3D`: the tetrahedron's own coordinates when the four cofactors share the determinant's sign, else
/// the nearest of the faces whose cofactor disagrees (the earlier on ties).
fn s3d(lambda: &mut [f64; 4], s1: &V3, s2: &V3, s3: &V3, s4: &V3) {
    let c41 = -det3(s2, s3, s4);
    let c42 = det3(s1, s3, s4);
    let c43 = -det3(s1, s2, s4);
    let c44 = det3(s1, s2, s3);
    let m_det = c41 + c42 + c43 + c44;
    let comp1 = same_sign2(m_det, c41);
    let comp2 = same_sign2(m_det, c42);
    let comp3 = same_sign2(m_det, c43);
    let comp4 = same_sign2(m_det, c44);
    if comp1 != 0 && comp2 != 0 && comp3 != 0 && comp4 != 0 {
        *lambda = [c41 / m_det, c42 / m_det, c43 / m_det, c44 / m_det];
        return;
    }
    let mut dmin = MAX_LIMIT;
    if comp1 == 0 {
        let mut l = [0.0; 3];
        s2d(&mut l, s2, s3, s4);
        let x = lincomb3(&l, s2, s3, s4);
        let d = dot3(&x, &x);
        *lambda = [0.0, l[0], l[1], l[2]];
        dmin = d;
    }
    if comp2 == 0 {
        let mut l = [0.0; 3];
        s2d(&mut l, s1, s3, s4);
        let x = lincomb3(&l, s1, s3, s4);
        let d = dot3(&x, &x);
        if d < dmin {
            *lambda = [l[0], 0.0, l[1], l[2]];
            dmin = d;
        }
    }
    if comp3 == 0 {
        let mut l = [0.0; 3];
        s2d(&mut l, s1, s2, s4);
        let x = lincomb3(&l, s1, s2, s4);
        let d = dot3(&x, &x);
        if d < dmin {
            *lambda = [l[0], l[1], 0.0, l[2]];
            dmin = d;
        }
    }
    if comp4 == 0 {
        let mut l = [0.0; 3];
        s2d(&mut l, s1, s2, s3);
        let x = lincomb3(&l, s1, s2, s3);
        let d = dot3(&x, &x);
        if d < dmin {
            *lambda = [l[0], l[1], l[2], 0.0];
        }
    }
}

/// The two coordinate axes kept when projecting a triangle with edges `d21`, `d31` (from its first vertex) to
/// 2-D: those of the largest minor (`M_14`, `M_24`, `M_34` in that order of preference), and that minor.
#[inline]
fn largest_minor(d21: &V3, d31: &V3) -> (f64, usize, usize) {
    let m14 = d21[1] * d31[2] - d21[2] * d31[1];
    let m24 = d21[0] * d31[2] - d21[2] * d31[0];
    let m34 = d21[0] * d31[1] - d21[1] * d31[0];
    let (mu1, mu2, mu3) = (m14.abs(), m24.abs(), m34.abs());
    if mu1 >= mu2 && mu1 >= mu3 {
        (m14, 1, 2)
    } else if mu2 >= mu3 {
        (m24, 0, 2)
    } else {
        (m34, 0, 1)
    }
}

/// The 2-D cofactors of `p` in the triangle (v1, v2, v3) on axes (x, y): the signed areas of (p, v2, v3),
/// (p, v3, v1), (p, v1, v2), each from the vertices relative to p.
#[inline]
fn cofactors2(v1: &V3, v2: &V3, v3: &V3, p: &V3, x: usize, y: usize) -> [f64; 3] {
    let (d1x, d1y) = (v1[x] - p[x], v1[y] - p[y]);
    let (d2x, d2y) = (v2[x] - p[x], v2[y] - p[y]);
    let (d3x, d3y) = (v3[x] - p[x], v3[y] - p[y]);
    [d2x * d3y - d3x * d2y, d3x * d1y - d1x * d3y, d1x * d2y - d2x * d1y]
}

/// MuJoCo 4's `S2D`: the origin projected on the triangle's plane, its coordinates on the coordinate plane of
/// the largest minor (cofactors over their sum) when all three agree in sign with that minor, else the nearest
/// of the edges whose cofactor disagrees (the earlier on ties); a degenerate plane tries all three edges.
fn s2d(lambda: &mut [f64; 3], s1: &V3, s2: &V3, s3: &V3) {
    let (mut comp1, mut comp2, mut comp3) = (0, 0, 0);
    if let Some(p_o) = project_origin_plane(s1, s2, s3) {
        let (m_max, x, y) = largest_minor(&sub3(s2, s1), &sub3(s3, s1));
        let [c31, c32, c33] = cofactors2(s1, s2, s3, &p_o, x, y);
        comp1 = same_sign2(m_max, c31);
        comp2 = same_sign2(m_max, c32);
        comp3 = same_sign2(m_max, c33);
        if comp1 != 0 && comp2 != 0 && comp3 != 0 {
            let m_det = c31 + c32 + c33;
            *lambda = [c31 / m_det, c32 / m_det, c33 / m_det];
            return;
        }
    }
    let mut dmin = MAX_LIMIT;
    if comp1 == 0 {
        let mut l = [0.0; 2];
        s1d(&mut l, s2, s3);
        let x = lincomb2(&l, s2, s3);
        let d = dot3(&x, &x);
        *lambda = [0.0, l[0], l[1]];
        dmin = d;
    }
    if comp2 == 0 {
        let mut l = [0.0; 2];
        s1d(&mut l, s1, s3);
        let x = lincomb2(&l, s1, s3);
        let d = dot3(&x, &x);
        if d < dmin {
            *lambda = [l[0], 0.0, l[1]];
            dmin = d;
        }
    }
    if comp3 == 0 {
        let mut l = [0.0; 2];
        s1d(&mut l, s1, s2);
        let x = lincomb2(&l, s1, s2);
        let d = dot3(&x, &x);
        if d < dmin {
            *lambda = [l[0], l[1], 0.0];
        }
    }
}

/// MuJoCo 4's `S1D`: the origin projected on the segment's line, its coordinate along the axis of the longest
/// shadow (the later axis on ties), or the nearer end; a degenerate segment gives its second point.
fn s1d(lambda: &mut [f64; 2], s1: &V3, s2: &V3) {
    let Some(p_o) = project_origin_line(s1, s2) else {
        *lambda = [0.0, 1.0];
        return;
    };
    let mut mu = s1[0] - s2[0];
    let mut mu_max = mu;
    let mut index = 0;
    mu = s1[1] - s2[1];
    if mu.abs() >= mu_max.abs() {
        mu_max = mu;
        index = 1;
    }
    mu = s1[2] - s2[2];
    if mu.abs() >= mu_max.abs() {
        mu_max = mu;
        index = 2;
    }
    let c1 = p_o[index] - s2[index];
    let c2 = s1[index] - p_o[index];
    let comp1 = same_sign2(mu_max, c1);
    let comp2 = same_sign2(mu_max, c2);
    *lambda = if comp1 != 0 && comp2 != 0 {
        [c1 / mu_max, c2 / mu_max]
    } else if comp1 != 0 {
        [1.0, 0.0]
    } else {
        [0.0, 1.0]
    };
}

/// MuJoCo 4's `gjk` (`engine_collision_gjk.c`): from the witness guesses in `st.x1`/`x2`, support points
/// towards the origin and the signed-volume subalgorithm shrink the simplex to its part nearest the origin; the
/// next point is the origin's exact projection on the simplex's plane or line (the barycentric combination for a
/// point or a degenerate simplex). Stops on a separating support (or one beyond the distance cutoff), on the
/// Frank–Wolfe gap, on a tetrahedron holding the origin, or when the norm converges or falls below the
/// tolerance. Leaves the distance (0 inside), the witness points and the final simplex in the objects'
/// `suppvert`.
fn gjk(st: &mut CcdStatus, o1: &mut CcdObj, o2: &mut CcdObj) {
    let get_dist = st.dist_cutoff > 0.0;
    let mut simplex = [0.0f64; 12];
    let mut n = 0usize;
    let mut k = 0usize;
    let kmax = st.max_iterations;
    let mut lambda = [0.0f64; 4];
    let tol2 = st.tolerance * st.tolerance;
    st.separated = false;
    o1.nsupp = 0;
    o2.nsupp = 0;
    let is_discrete = discrete(o1) && discrete(o2);
    let epsilon = if is_discrete { 0.0 } else { 0.5 * tol2 };
    let min_norm = if is_discrete || get_dist { MINVAL } else { st.tolerance };
    let mut x_k = sub3(&[st.x1[0], st.x1[1], st.x1[2]], &[st.x2[0], st.x2[1], st.x2[2]]);
    let mut x_norm = norm3(&x_k);
    if x_norm < MINVAL {
        x_k = [1.0, 0.0, 0.0];
        x_norm = 1.0;
    }
    while k < kmax {
        let v = gjk_support(o1, o2, &x_k, x_norm);
        let s_k = v.vert;
        simplex[3 * n..3 * n + 3].copy_from_slice(&v.vert);
        o1.suppvert[3 * n..3 * n + 3].copy_from_slice(&v.vert1);
        o2.suppvert[3 * n..3 * n + 3].copy_from_slice(&v.vert2);
        o1.suppind[n] = v.index1;
        o2.suppind[n] = v.index2;
        // lower / x_norm bounds the distance from below: positive means apart
        let lower = dot3(&x_k, &s_k);
        if !get_dist {
            if lower > 0.0 {
                st.separated = true;
                st.gjk_iterations = k;
                st.nx = 0;
                st.dist[0] = MAX_LIMIT;
                return;
            }
        } else if lower > 0.0 {
            st.separated = true;
            if st.dist_cutoff < MAX_LIMIT && lower >= st.dist_cutoff * x_norm {
                st.gjk_iterations = k;
                st.nx = 0;
                st.dist[0] = MAX_LIMIT;
                return;
            }
        }
        // the Frank-Wolfe duality gap
        if k > 0 {
            let gap = x_k[0] * (x_k[0] - s_k[0]) + x_k[1] * (x_k[1] - s_k[1]) + x_k[2] * (x_k[2] - s_k[2]);
            if gap < epsilon {
                break;
            }
        }
        subdistance(&mut lambda, n + 1, &simplex);
        n = 0;
        for i in 0..4 {
            if lambda[i] == 0.0 {
                continue;
            }
            if n != i {
                simplex.copy_within(3 * i..3 * i + 3, 3 * n);
                o1.suppvert.copy_within(3 * i..3 * i + 3, 3 * n);
                o2.suppvert.copy_within(3 * i..3 * i + 3, 3 * n);
                o1.suppind[n] = o1.suppind[i];
                o2.suppind[n] = o2.suppind[i];
            }
            lambda[n] = lambda[i];
            n += 1;
        }
        if n < 1 {
            st.gjk_iterations = k;
            st.nx = 0;
            st.dist[0] = MAX_LIMIT;
            st.separated = true;
            return;
        }
        if n == 4 {
            if !st.separated {
                x_norm = 0.0;
            }
            break;
        }
        let sv = [
            vec_at(&simplex, 0),
            vec_at(&simplex, 1),
            vec_at(&simplex, 2),
            vec_at(&simplex, 3),
        ];
        let projected = match n {
            3 => project_origin_plane(&sv[0], &sv[1], &sv[2]),
            2 => project_origin_line(&sv[0], &sv[1]),
            _ => None,
        };
        let x_next = projected.unwrap_or_else(|| lincomb(&lambda, n, &sv));
        let x_next_norm = norm3(&x_next);
        // a single point cannot seed EPA: only stop there at the origin
        let tol = if n > 1 { min_norm } else { MINVAL };
        let converged = x_next_norm < tol || (k > 0 && (x_next_norm - x_norm).abs() < MINVAL);
        x_k = x_next;
        x_norm = x_next_norm;
        if converged {
            break;
        }
        k += 1;
    }
    if n > 0 {
        let s1 = [
            vec_at(&o1.suppvert, 0),
            vec_at(&o1.suppvert, 1),
            vec_at(&o1.suppvert, 2),
            vec_at(&o1.suppvert, 3),
        ];
        let s2 = [
            vec_at(&o2.suppvert, 0),
            vec_at(&o2.suppvert, 1),
            vec_at(&o2.suppvert, 2),
            vec_at(&o2.suppvert, 3),
        ];
        let x1 = lincomb(&lambda, n, &s1);
        let x2 = lincomb(&lambda, n, &s2);
        st.x1[..3].copy_from_slice(&x1);
        st.x2[..3].copy_from_slice(&x2);
    }
    // an early exit: the final separation check
    if !st.separated && n < 4 && x_norm >= MINVAL {
        let tmp = gjk_support(o1, o2, &x_k, x_norm);
        if dot3(&x_k, &tmp.vert) > 0.0 {
            st.separated = true;
        }
    }
    st.nx = 1;
    st.gjk_iterations = k;
    o1.nsupp = n;
    o2.nsupp = n;
    st.dist[0] = x_norm;
}

// ------------------------------------------------------------------------------------------------ EPA

/// MuJoCo's `epaSupport`: a new polytope vertex along `d` (normalised by `dnorm`; x when too short).
fn epa_support(sc: &mut CcdBuffers, pt: &mut Polytope, o1: &mut CcdObj, o2: &mut CcdObj, d: &V3, dnorm: f64) -> usize {
    let mut dir = [1.0, 0.0, 0.0];
    let mut dir_neg = [-1.0, 0.0, 0.0];
    if dnorm > MINVAL {
        dir = [d[0] / dnorm, d[1] / dnorm, d[2] / dnorm];
        dir_neg = scl3(&dir, -1.0);
    }
    let n = pt.nverts;
    pt.nverts += 1;
    let v = support(o1, o2, &dir, &dir_neg);
    if let Some(slot) = sc.verts.get_mut(n) {
        *slot = v;
    }
    n
}

/// MuJoCo's `insertVertex`: simplex vertex `i` of the two objects into the polytope.
fn insert_vertex(sc: &mut CcdBuffers, pt: &mut Polytope, o1: &CcdObj, o2: &CcdObj, i: usize) -> usize {
    let n = pt.nverts;
    pt.nverts += 1;
    let vert1 = vec_at(&o1.suppvert, i);
    let vert2 = vec_at(&o2.suppvert, i);
    if let Some(v) = sc.verts.get_mut(n) {
        *v = Vertex {
            vert: sub3(&vert1, &vert2),
            vert1,
            vert2,
            index1: o1.suppind[i],
            index2: o2.suppind[i],
        };
    }
    n
}

/// MuJoCo's `replaceSimplex3`: the simplex becomes a triangle of the polytope, which is reset.
fn replace_simplex3(sc: &CcdBuffers, pt: &mut Polytope, o1: &mut CcdObj, o2: &mut CcdObj, v: [usize; 3]) {
    o1.nsupp = 3;
    o2.nsupp = 3;
    for (i, &vi) in v.iter().enumerate() {
        let vx = sc.verts[vi];
        o1.suppvert[3 * i..3 * i + 3].copy_from_slice(&vx.vert1);
        o2.suppvert[3 * i..3 * i + 3].copy_from_slice(&vx.vert2);
        o1.suppind[i] = vx.index1;
        o2.suppind[i] = vx.index2;
    }
    pt.nfaces = 0;
    pt.nverts = 0;
    pt.nmap = 0;
}

/// MuJoCo's `sameSide`: the origin and p3 on the same side of the plane (p0, p1, p2).
fn same_side(p0: &V3, p1: &V3, p2: &V3, p3: &V3) -> bool {
    let diff1 = sub3(p1, p0);
    let diff2 = sub3(p2, p0);
    let n = cross3(&diff1, &diff2);
    let diff3 = sub3(p3, p0);
    let dot1 = dot3(&n, &diff3);
    let diff4 = scl3(p0, -1.0);
    let dot2 = dot3(&n, &diff4);
    (dot1 > 0.0 && dot2 > 0.0) || (dot1 < 0.0 && dot2 < 0.0)
}

/// MuJoCo's `testTetra`: the origin inside the tetrahedron.
fn test_tetra(p0: &V3, p1: &V3, p2: &V3, p3: &V3) -> bool {
    same_side(p0, p1, p2, p3) && same_side(p1, p2, p3, p0) && same_side(p2, p3, p0, p1) && same_side(p3, p0, p1, p2)
}

/// MuJoCo's `rotmat`: rotation by 120° about `axis`.
fn rotmat(axis: &V3) -> [f64; 9] {
    let n = norm3(axis);
    let (u1, u2, u3) = (axis[0] / n, axis[1] / n, axis[2] / n);
    let sin = 0.86602540378;
    let cos = -0.5;
    [
        cos + u1 * u1 * (1.0 - cos),
        u1 * u2 * (1.0 - cos) - u3 * sin,
        u1 * u3 * (1.0 - cos) + u2 * sin,
        u2 * u1 * (1.0 - cos) + u3 * sin,
        cos + u2 * u2 * (1.0 - cos),
        u2 * u3 * (1.0 - cos) - u1 * sin,
        u1 * u3 * (1.0 - cos) - u2 * sin,
        u2 * u3 * (1.0 - cos) + u1 * sin,
        cos + u3 * u3 * (1.0 - cos),
    ]
}

/// MuJoCo 4's `rayTriangle`: 1 or -1 when the three volumes of the ray v1→v2 against the edges of the
/// triangle (v3, v4, v5) all reach `tol` with one sign (the ray crosses it), 0 otherwise; the volumes in `det`.
fn ray_triangle(det: &mut [f64; 3], v1: &V3, v2: &V3, v3: &V3, v4: &V3, v5: &V3, tol: f64) -> i32 {
    let diff12 = sub3(v2, v1);
    let diff13 = sub3(v3, v1);
    let diff14 = sub3(v4, v1);
    let diff15 = sub3(v5, v1);
    *det = [
        det3(&diff13, &diff14, &diff12),
        det3(&diff14, &diff15, &diff12),
        det3(&diff15, &diff13, &diff12),
    ];
    if det[0] >= tol && det[1] >= tol && det[2] >= tol {
        return 1;
    }
    if det[0] <= -tol && det[1] <= -tol && det[2] <= -tol {
        return -1;
    }
    0
}

/// MuJoCo's `attachFace`: a new face (v1, v2, v3) with its neighbours across (v1,v2), (v2,v3), (v3,v1); its
/// vector is the origin's projection on its plane (from the vertices reversed), turned outward from the
/// polytope's centre. Returns its squared distance, 0 if the projection cannot be made.
fn attach_face(sc: &mut CcdBuffers, pt: &mut Polytope, v: [usize; 3], adj: [usize; 3]) -> f64 {
    let fi = pt.nfaces;
    pt.nfaces += 1;
    let (Some(a), Some(b), Some(c)) = (sc.verts.get(v[0]), sc.verts.get(v[1]), sc.verts.get(v[2])) else {
        return 0.0;
    };
    let (va, vb, vc) = (a.vert, b.vert, c.vert);
    let Some(face) = sc.faces.get_mut(fi) else {
        return 0.0;
    };
    face.verts = v;
    face.adj = adj;
    let Some(mut p) = project_origin_plane(&vc, &vb, &va) else {
        return 0.0;
    };
    let outward = sub3(&va, &pt.center);
    if dot3(&p, &outward) < 0.0 {
        p = scl3(&p, -1.0);
    }
    face.v = p;
    face.dist2 = dot3(&p, &p);
    face.index = -1;
    face.dist2
}

/// Polytope vertex `i`'s Minkowski point.
#[inline]
fn pv(sc: &CcdBuffers, i: usize) -> V3 {
    sc.verts.get(i).map_or([0.0; 3], |v| v.vert)
}

/// Copy polytope vertex `v` into the objects' support slot `slot`.
fn copy_support(sc: &CcdBuffers, o1: &mut CcdObj, o2: &mut CcdObj, slot: usize, v: usize) {
    let vx = sc.verts[v];
    o1.suppvert[3 * slot..3 * slot + 3].copy_from_slice(&vx.vert1);
    o2.suppvert[3 * slot..3 * slot + 3].copy_from_slice(&vx.vert2);
    o1.suppind[slot] = vx.index1;
    o2.suppind[slot] = vx.index2;
}

/// MuJoCo 4's `replaceSimplex2`: the simplex becomes the polytope's edge (v1, v2); the polytope is emptied.
fn replace_simplex2(sc: &CcdBuffers, pt: &mut Polytope, o1: &mut CcdObj, o2: &mut CcdObj, v1: usize, v2: usize) {
    copy_support(sc, o1, o2, 0, v1);
    copy_support(sc, o1, o2, 1, v2);
    o1.nsupp = 2;
    o2.nsupp = 2;
    pt.nfaces = 0;
    pt.nverts = 0;
    pt.nmap = 0;
}

/// MuJoCo 4's `originOnEdge`: the origin strictly between v1 and v2, within `mjMINEPATOL` of their line.
fn origin_on_edge(v1: &V3, v2: &V3) -> bool {
    if dot3(v1, v2) < 0.0
        && let Some(p) = project_origin_line(v1, v2)
    {
        return dot3(&p, &p) < MINEPATOL2;
    }
    false
}

/// MuJoCo 4's `replaceBestSimplex3`: the simplex becomes the better of the triangles (v1, va, vb) and
/// (v2, vb, va) around the segment (v1, v2): a degenerate one loses, else the one whose nearest point to the
/// origin is nearer (the first on ties).
#[allow(clippy::too_many_arguments)]
fn replace_best_simplex3(
    sc: &CcdBuffers,
    pt: &mut Polytope,
    o1: &mut CcdObj,
    o2: &mut CcdObj,
    v1i: usize,
    v2i: usize,
    vai: usize,
    vbi: usize,
) {
    let (v1, v2, va, vb) = (pv(sc, v1i), pv(sc, v2i), pv(sc, vai), pv(sc, vbi));
    let n1 = cross3(&sub3(&va, &v1), &sub3(&vb, &v1));
    let nn1 = dot3(&n1, &n1);
    let n2 = cross3(&sub3(&vb, &v2), &sub3(&va, &v2));
    let nn2 = dot3(&n2, &n2);
    if nn1 < MINVAL && nn2 >= MINVAL {
        replace_simplex3(sc, pt, o1, o2, [v2i, vbi, vai]);
        return;
    }
    if nn2 < MINVAL && nn1 >= MINVAL {
        replace_simplex3(sc, pt, o1, o2, [v1i, vai, vbi]);
        return;
    }
    let mut l1 = [0.0; 3];
    s2d(&mut l1, &v1, &va, &vb);
    let p1 = lincomb3(&l1, &v1, &va, &vb);
    let d1 = dot3(&p1, &p1);
    let mut l2 = [0.0; 3];
    s2d(&mut l2, &v2, &vb, &va);
    let p2 = lincomb3(&l2, &v2, &vb, &va);
    let d2 = dot3(&p2, &p2);
    if d2 < d1 {
        replace_simplex3(sc, pt, o1, o2, [v2i, vbi, vai]);
    } else {
        replace_simplex3(sc, pt, o1, o2, [v1i, vai, vbi]);
    }
}

/// Map every face of the initial polytope.
fn map_all_faces(sc: &mut CcdBuffers, pt: &mut Polytope) -> i32 {
    for i in 0..pt.nfaces {
        sc.map[i] = i;
        sc.faces[i].index = i as i32;
    }
    pt.nmap = pt.nfaces;
    0
}

/// MuJoCo 4's `polytope2`: the initial polytope from GJK's segment (v1, v2): three support points 120° apart
/// around it; when the ray v1→v2 misses their triangle, a fourth support across the weakest edge replaces one
/// of them; then a hexahedron of six faces. A face through the origin starts `polytope3` over from the better
/// neighbouring triangle; a non-convex hexahedron stops EPA (unless a face is within `mjMINEPATOL`).
fn polytope2(sc: &mut CcdBuffers, pt: &mut Polytope, st: &mut CcdStatus, o1: &mut CcdObj, o2: &mut CcdObj) -> i32 {
    let v1i = insert_vertex(sc, pt, o1, o2, 0);
    let v2i = insert_vertex(sc, pt, o1, o2, 1);
    let diff = sub3(&pv(sc, v2i), &pv(sc, v1i));
    let mut value = MAX_LIMIT;
    let mut index = 0;
    for (i, d) in diff.iter().enumerate() {
        if d.abs() < value {
            value = d.abs();
            index = i;
        }
    }
    let mut e = [0.0; 3];
    e[index] = 1.0;
    let d1 = cross3(&e, &diff);
    let r = rotmat(&diff);
    let d2 = mul_mat_vec3(&r, &d1);
    let d3 = mul_mat_vec3(&r, &d2);
    let v3i = epa_support(sc, pt, o1, o2, &d1, norm3(&d1));
    let v4i = epa_support(sc, pt, o1, o2, &d2, norm3(&d2));
    let v5i = epa_support(sc, pt, o1, o2, &d3, norm3(&d3));
    let mut det = [0.0; 3];
    let diff2 = dot3(&diff, &diff);
    let tol = MINVAL * diff2 * diff2.sqrt();
    let (v1, v2) = (pv(sc, v1i), pv(sc, v2i));
    if ray_triangle(&mut det, &v1, &v2, &pv(sc, v3i), &pv(sc, v4i), &pv(sc, v5i), tol) == 0 {
        // the equator edge (va, vb) of least volume, which the segment passes on or outside of
        let (vai, vbi, vci) = if det[0] <= det[1] && det[0] <= det[2] {
            (v3i, v4i, v5i)
        } else if det[1] <= det[0] && det[1] <= det[2] {
            (v4i, v5i, v3i)
        } else {
            (v5i, v3i, v4i)
        };
        let (va, vb, vc) = (pv(sc, vai), pv(sc, vbi), pv(sc, vci));
        let edge = sub3(&vb, &va);
        let d1c = sub3(&vc, &v1);
        let mut d4 = cross3(&edge, &diff);
        let sign = if dot3(&d1c, &diff) >= 0.5 * diff2 { 1e-3 } else { -1e-3 };
        let s = sign * norm3(&edge);
        d4 = [d4[0] + s * diff[0], d4[1] + s * diff[1], d4[2] + s * diff[2]];
        // the new support is popped so that it can replace an equator vertex in place
        let v6i = epa_support(sc, pt, o1, o2, &d4, norm3(&d4));
        pt.nverts -= 1;
        let v6 = sc.verts[v6i];
        let mut scratch = [0.0; 3];
        let replace = if ray_triangle(&mut scratch, &v1, &v2, &v6.vert, &vb, &vc, tol) != 0 {
            Some(vai)
        } else if ray_triangle(&mut scratch, &v1, &v2, &va, &v6.vert, &vc, tol) != 0 {
            Some(vbi)
        } else if ray_triangle(&mut scratch, &v1, &v2, &va, &vb, &v6.vert, tol) != 0 {
            Some(vci)
        } else {
            None
        };
        if let Some(r) = replace {
            sc.verts[r] = v6;
        }
    }
    let (v3, v4, v5) = (pv(sc, v3i), pv(sc, v4i), pv(sc, v5i));
    for i in 0..3 {
        pt.center[i] = 0.2 * (v1[i] + v2[i] + v3[i] + v4[i] + v5[i]);
    }
    // the hexahedron; a face through the origin falls back to the better triangle at it
    let faces = [
        ([v1i, v3i, v4i], [1, 3, 2], (v3i, v4i)),
        ([v1i, v5i, v3i], [2, 4, 0], (v5i, v3i)),
        ([v1i, v4i, v5i], [0, 5, 1], (v4i, v5i)),
        ([v2i, v4i, v3i], [5, 0, 4], (v3i, v4i)),
        ([v2i, v3i, v5i], [3, 1, 5], (v5i, v3i)),
        ([v2i, v5i, v4i], [4, 2, 3], (v4i, v5i)),
    ];
    for (v, adj, (va, vb)) in faces {
        if attach_face(sc, pt, v, adj) < MINDIST {
            replace_best_simplex3(sc, pt, o1, o2, v1i, v2i, va, vb);
            return polytope3(sc, pt, st, o1, o2, false);
        }
    }
    let mut scratch = [0.0; 3];
    if ray_triangle(&mut scratch, &v1, &v2, &v3, &v4, &v5, 0.0) == 0 {
        for (i, (_, _, (va, vb))) in faces.iter().enumerate() {
            if sc.faces[i].dist2 < MINEPATOL2 {
                replace_best_simplex3(sc, pt, o1, o2, v1i, v2i, *va, *vb);
                return polytope3(sc, pt, st, o1, o2, false);
            }
        }
        return EPA_P2_NONCONVEX;
    }
    map_all_faces(sc, pt)
}

/// MuJoCo 4's `triAffineCoord`: the affine coordinates of `p` (in the plane of the triangle), from the signed
/// areas relative to `p` on the coordinate plane of the triangle's largest minor, over their sum.
fn tri_affine_coord(v1: &V3, v2: &V3, v3: &V3, p: &V3) -> [f64; 3] {
    let (_, x, y) = largest_minor(&sub3(v2, v1), &sub3(v3, v1));
    let [c31, c32, c33] = cofactors2(v1, v2, v3, p, x, y);
    let m_det = c31 + c32 + c33;
    [c31 / m_det, c32 / m_det, c33 / m_det]
}

/// MuJoCo's `triPointIntersect`: `p` in the triangle (non-negative coordinates that rebuild it within
/// `mjMINVAL`).
fn tri_point_intersect(v1: &V3, v2: &V3, v3: &V3, p: &V3) -> bool {
    let l = tri_affine_coord(v1, v2, v3, p);
    if l[0] < 0.0 || l[1] < 0.0 || l[2] < 0.0 {
        return false;
    }
    let pr = [
        v1[0] * l[0] + v2[0] * l[1] + v3[0] * l[2],
        v1[1] * l[0] + v2[1] * l[1] + v3[1] * l[2],
        v1[2] * l[0] + v2[2] * l[1] + v3[2] * l[2],
    ];
    norm3(&sub3(&pr, p)) < MINVAL
}

/// MuJoCo 4's `recoverHexa`: when the ray between the poles v4, v5 misses the triangle (v1, v2, v3), one
/// positive volume with the other two negative reorders the five vertices into a convex hexahedron (true);
/// otherwise the edge of most negative volume gives a tetrahedron (false, its edge in `idx[0..2]`).
fn recover_hexa(idx: &mut [usize; 5], det: &[f64; 3]) -> bool {
    let [i1, i2, i3, i4, i5] = *idx;
    if det[0] > 0.0 && det[1] < -MINVAL && det[2] < -MINVAL {
        *idx = [i3, i5, i4, i1, i2];
        return true;
    }
    if det[1] > 0.0 && det[2] < -MINVAL && det[0] < -MINVAL {
        *idx = [i1, i5, i4, i2, i3];
        return true;
    }
    if det[2] > 0.0 && det[0] < -MINVAL && det[1] < -MINVAL {
        *idx = [i2, i5, i4, i3, i1];
        return true;
    }
    if det[0] <= det[1] && det[0] <= det[2] {
        idx[0] = i1;
        idx[1] = i2;
    } else if det[1] <= det[0] && det[1] <= det[2] {
        idx[0] = i2;
        idx[1] = i3;
    } else {
        idx[0] = i3;
        idx[1] = i1;
    }
    false
}

/// MuJoCo 4's `polytope3`: the initial polytope from GJK's triangle: the supports against and along its normal
/// (in that order) close a hexahedron (or the tetrahedron [`recover_hexa`] finds). A degenerate normal, a pole in
/// the triangle or in its plane, or a polytope missing the origin stops EPA; a face through the origin does too,
/// unless (`allow_p2`) the origin is on an edge of the triangle, which starts `polytope2` from that edge.
fn polytope3(
    sc: &mut CcdBuffers,
    pt: &mut Polytope,
    st: &mut CcdStatus,
    o1: &mut CcdObj,
    o2: &mut CcdObj,
    allow_p2: bool,
) -> i32 {
    let v1i = insert_vertex(sc, pt, o1, o2, 0);
    let v2i = insert_vertex(sc, pt, o1, o2, 1);
    let v3i = insert_vertex(sc, pt, o1, o2, 2);
    let (v1, v2, v3) = (pv(sc, v1i), pv(sc, v2i), pv(sc, v3i));
    let n = cross3(&sub3(&v2, &v1), &sub3(&v3, &v1));
    let n_norm = norm3(&n);
    if n_norm < MINVAL {
        return EPA_P3_BAD_NORMAL;
    }
    let n_neg = scl3(&n, -1.0);
    let v5i = epa_support(sc, pt, o1, o2, &n_neg, n_norm);
    let v4i = epa_support(sc, pt, o1, o2, &n, n_norm);
    let (v4, v5) = (pv(sc, v4i), pv(sc, v5i));
    if tri_point_intersect(&v1, &v2, &v3, &v4) {
        return EPA_P3_INVALID_V4;
    }
    if tri_point_intersect(&v1, &v2, &v3, &v5) {
        return EPA_P3_INVALID_V5;
    }
    if dot3(&n, &sub3(&v4, &v1)) < MINEPATOL * n_norm || dot3(&n_neg, &sub3(&v5, &v1)) < MINEPATOL * n_norm {
        return EPA_P3_ORIGIN_ON_FACE;
    }
    let mut det = [0.0; 3];
    let mut idx = [v1i, v2i, v3i, v4i, v5i];
    let mut is_hexa = true;
    if ray_triangle(&mut det, &v4, &v5, &v1, &v2, &v3, 0.0) == 0 {
        is_hexa = recover_hexa(&mut idx, &det);
    }
    let [p1, p2, p3, p4, p5] = idx.map(|i| pv(sc, i));
    let mut dist = [MAX_LIMIT; 6];
    if is_hexa {
        for i in 0..3 {
            pt.center[i] = 0.2 * (p1[i] + p2[i] + p3[i] + p4[i] + p5[i]);
        }
        dist[0] = attach_face(sc, pt, [idx[3], idx[0], idx[1]], [1, 3, 2]);
        dist[1] = attach_face(sc, pt, [idx[3], idx[2], idx[0]], [2, 4, 0]);
        dist[2] = attach_face(sc, pt, [idx[3], idx[1], idx[2]], [0, 5, 1]);
        dist[3] = attach_face(sc, pt, [idx[4], idx[1], idx[0]], [5, 0, 4]);
        dist[4] = attach_face(sc, pt, [idx[4], idx[0], idx[2]], [3, 1, 5]);
        dist[5] = attach_face(sc, pt, [idx[4], idx[2], idx[1]], [4, 2, 3]);
    } else {
        let c = add3(&add3(&add3(&p1, &p2), &p4), &p5);
        pt.center = scl3(&c, 0.25);
        dist[0] = attach_face(sc, pt, [idx[0], idx[1], idx[3]], [1, 3, 2]);
        dist[1] = attach_face(sc, pt, [idx[0], idx[4], idx[1]], [2, 3, 0]);
        dist[2] = attach_face(sc, pt, [idx[0], idx[3], idx[4]], [0, 3, 1]);
        dist[3] = attach_face(sc, pt, [idx[4], idx[3], idx[1]], [2, 0, 1]);
    }
    if dist.iter().any(|&d| d < MINDIST) {
        if allow_p2 {
            for (a, b) in [(v1i, v2i), (v2i, v3i), (v3i, v1i)] {
                if origin_on_edge(&pv(sc, a), &pv(sc, b)) {
                    replace_simplex2(sc, pt, o1, o2, a, b);
                    return polytope2(sc, pt, st, o1, o2);
                }
            }
        }
        return EPA_P3_ORIGIN_ON_FACE;
    }
    // the polytope must hold the origin (faces within the tolerance pass)
    let tol2 = st.tolerance * st.tolerance;
    let missing = if is_hexa {
        (!same_side(&p4, &p1, &p2, &p3) && dist[0] >= tol2)
            || (!same_side(&p4, &p3, &p1, &p2) && dist[1] >= tol2)
            || (!same_side(&p4, &p2, &p3, &p1) && dist[2] >= tol2)
            || (!same_side(&p5, &p2, &p1, &p3) && dist[3] >= tol2)
            || (!same_side(&p5, &p1, &p3, &p2) && dist[4] >= tol2)
            || (!same_side(&p5, &p3, &p2, &p1) && dist[5] >= tol2)
    } else {
        (!same_side(&p1, &p2, &p4, &p5) && dist[0] >= tol2)
            || (!same_side(&p1, &p5, &p2, &p4) && dist[1] >= tol2)
            || (!same_side(&p1, &p4, &p5, &p2) && dist[2] >= tol2)
            || (!same_side(&p5, &p4, &p2, &p1) && dist[3] >= tol2)
    };
    if missing {
        return EPA_P3_MISSING_ORIGIN;
    }
    map_all_faces(sc, pt)
}

/// MuJoCo 4's `polytope4`: the initial polytope is GJK's tetrahedron; a face through the origin, or a
/// tetrahedron that numerically misses the origin with a face within `mjMINEPATOL`, starts `polytope3` over
/// from that face.
fn polytope4(sc: &mut CcdBuffers, pt: &mut Polytope, st: &mut CcdStatus, o1: &mut CcdObj, o2: &mut CcdObj) -> i32 {
    let v1 = insert_vertex(sc, pt, o1, o2, 0);
    let v2 = insert_vertex(sc, pt, o1, o2, 1);
    let v3 = insert_vertex(sc, pt, o1, o2, 2);
    let v4 = insert_vertex(sc, pt, o1, o2, 3);
    let c = add3(&add3(&add3(&pv(sc, v1), &pv(sc, v2)), &pv(sc, v3)), &pv(sc, v4));
    pt.center = scl3(&c, 0.25);
    let faces = [
        ([v1, v2, v3], [1, 3, 2]),
        ([v1, v4, v2], [2, 3, 0]),
        ([v1, v3, v4], [0, 3, 1]),
        ([v4, v3, v2], [2, 0, 1]),
    ];
    let mut dist = [0.0; 4];
    for (i, (v, adj)) in faces.iter().enumerate() {
        dist[i] = attach_face(sc, pt, *v, *adj);
        if dist[i] < MINDIST {
            replace_simplex3(sc, pt, o1, o2, *v);
            return polytope3(sc, pt, st, o1, o2, true);
        }
    }
    if !test_tetra(&pv(sc, v1), &pv(sc, v2), &pv(sc, v3), &pv(sc, v4)) {
        let mut dmin = dist[0];
        let mut best = faces[0].0;
        for i in 1..4 {
            if dist[i] < dmin {
                dmin = dist[i];
                best = faces[i].0;
            }
        }
        if dmin < MINEPATOL2 {
            replace_simplex3(sc, pt, o1, o2, best);
            return polytope3(sc, pt, st, o1, o2, true);
        }
        return EPA_P4_MISSING_ORIGIN;
    }
    map_all_faces(sc, pt)
}

/// MuJoCo's `deleteFace`.
fn delete_face(sc: &mut CcdBuffers, pt: &mut Polytope, f: usize) {
    let idx = sc.faces[f].index;
    if idx >= 0 {
        let idx = idx as usize;
        pt.nmap -= 1;
        let last = sc.map[pt.nmap];
        sc.map[idx] = last;
        sc.faces[last].index = idx as i32;
    }
    sc.faces[f].index = -2;
}

/// MuJoCo's `addEdge`: false when the horizon is full (the count still grows, for the warning).
fn add_edge(sc: &mut CcdBuffers, pt: &mut Polytope, index: usize, edge: usize) -> bool {
    let i = pt.nedges;
    pt.nedges += 1;
    if i < pt.maxedges {
        sc.hor_edges[i] = edge;
        sc.hor_indices[i] = index;
        return true;
    }
    false
}

/// MuJoCo's `getEdge`: the edge of face `f` that starts at `vertex`.
fn get_edge(sc: &CcdBuffers, f: usize, vertex: usize) -> usize {
    let v = sc.faces[f].verts;
    if v[0] == vertex {
        0
    } else if v[1] == vertex {
        1
    } else {
        2
    }
}

/// MuJoCo's `horizonRec`, depth first with an explicit stack: 1 if `face` is visible from w (deleted, its
/// neighbours walked), 0 if not, -1 if the horizon overflowed below it.
fn horizon_rec(sc: &mut CcdBuffers, pt: &mut Polytope, face: usize, e: usize) -> i32 {
    // visible by more than mjMINEPATOL times the face's distance (at least mjMINVAL)
    let visible = |sc: &CcdBuffers, pt: &Polytope, f: usize| {
        let face = &sc.faces[f];
        let tol = MINEPATOL * face.dist2.sqrt();
        let vis_tol = if tol > MINVAL { tol } else { MINVAL };
        dot3(&face.v, &pt.w) - face.dist2 > vis_tol
    };
    if !visible(sc, pt, face) {
        return 0;
    }
    sc.hor_stack.clear();
    let verts = sc.faces[face].verts;
    delete_face(sc, pt, face);
    sc.hor_stack.push(HorizonFrame {
        face,
        e,
        k: 1,
        verts,
        ret: 1,
        pending: None,
    });
    let mut child_result: Option<i32> = None;
    while let Some(top) = sc.hor_stack.last().copied() {
        let mut frame = top;
        // a child finished: account for it
        if let (Some(r), Some((i, adj_edge))) = (child_result.take(), frame.pending.take()) {
            let adj = sc.faces[frame.face].adj[i];
            if r < 0 || (r == 0 && !add_edge(sc, pt, adj, adj_edge)) {
                frame.ret = -1;
            }
        }
        let mut descended = false;
        while frame.k < 3 {
            let i = (frame.e + frame.k) % 3;
            frame.k += 1;
            let adj = sc.faces[frame.face].adj[i];
            if sc.faces[adj].index > -2 {
                let adj_edge = get_edge(sc, adj, frame.verts[(i + 1) % 3]);
                if visible(sc, pt, adj) {
                    // one frame per deleted face, so the stack made for 6·iterations faces never grows (never
                    // allocates); were it full, the horizon counts as overflowed
                    if sc.hor_stack.len() >= sc.hor_stack.capacity() {
                        return -1;
                    }
                    // descend: the child deletes itself and walks its neighbours
                    frame.pending = Some((i, adj_edge));
                    if let Some(slot) = sc.hor_stack.last_mut() {
                        *slot = frame;
                    }
                    let cverts = sc.faces[adj].verts;
                    delete_face(sc, pt, adj);
                    sc.hor_stack.push(HorizonFrame {
                        face: adj,
                        e: adj_edge,
                        k: 1,
                        verts: cverts,
                        ret: 1,
                        pending: None,
                    });
                    descended = true;
                    break;
                }
                // not visible: a horizon edge
                if !add_edge(sc, pt, adj, adj_edge) {
                    frame.ret = -1;
                }
            }
        }
        if descended {
            continue;
        }
        sc.hor_stack.pop();
        child_result = Some(frame.ret);
        if sc.hor_stack.is_empty() {
            return frame.ret;
        }
    }
    1
}

/// MuJoCo's `horizon`: delete `face` and walk its three neighbours; 0 on success, -1 on overflow.
fn horizon(sc: &mut CcdBuffers, pt: &mut Polytope, face: usize) -> i32 {
    delete_face(sc, pt, face);
    let verts = sc.faces[face].verts;
    let mut ret = 0;
    for i in 0..3 {
        let adj = sc.faces[face].adj[i];
        if sc.faces[adj].index > -2 {
            let adj_edge = get_edge(sc, adj, verts[(i + 1) % 3]);
            let r = horizon_rec(sc, pt, adj, adj_edge);
            if r < 0 || (r == 0 && !add_edge(sc, pt, adj, adj_edge)) {
                ret = -1;
            }
        }
    }
    ret
}

/// MuJoCo's `epaWitness`: witness points on the face; returns the signed distance.
fn epa_witness(sc: &CcdBuffers, f: usize, x1: &mut V3, x2: &mut V3) -> f64 {
    let face = &sc.faces[f];
    let (a, b, c) = (
        &sc.verts[face.verts[0]],
        &sc.verts[face.verts[1]],
        &sc.verts[face.verts[2]],
    );
    let l = tri_affine_coord(&a.vert, &b.vert, &c.vert, &face.v);
    *x1 = lincomb3(&l, &a.vert1, &b.vert1, &c.vert1);
    *x2 = lincomb3(&l, &a.vert2, &b.vert2, &c.vert2);
    -face.dist2.sqrt()
}

/// MuJoCo's `epa`: the face of the expanded polytope nearest the origin (witness points in `st`), or `None`.
fn epa(sc: &mut CcdBuffers, pt: &mut Polytope, st: &mut CcdStatus, o1: &mut CcdObj, o2: &mut CcdObj) -> Option<usize> {
    let mut upper = MAX_LIMIT;
    let mut upper2 = MAX_LIMIT;
    let mut face: Option<usize> = None;
    let is_discrete = discrete(o1) && discrete(o2);
    let tolerance = if is_discrete { MINEPATOL } else { st.tolerance };
    let kmax = st.max_iterations.min(1000);
    let mut k = 0;
    while k < kmax {
        let pface = face;
        let mut lower2 = MAX_LIMIT;
        for i in 0..pt.nmap {
            let f = sc.map[i];
            if sc.faces[f].dist2 < lower2 {
                face = Some(f);
                lower2 = sc.faces[f].dist2;
            }
        }
        let Some(fi) = face.filter(|_| lower2 <= upper2) else {
            face = pface;
            break;
        };
        if lower2 <= 0.0 {
            // MuJoCo warns: "EPA: origin lies on affine hull of face"
            break;
        }
        let lower = lower2.sqrt();
        if pt.nverts >= sc.verts.len() {
            break;
        }
        let fv = sc.faces[fi].v;
        let wi = epa_support(sc, pt, o1, o2, &fv, lower);
        let w = sc.verts[wi];
        let upper_k = dot3(&fv, &w.vert) / lower;
        if upper_k < upper {
            upper = upper_k;
            upper2 = upper * upper;
        }
        if upper_k - lower < tolerance {
            // GJK may stop within its tolerance with the origin just outside: no contact then
            if k == 0 && upper < lower - tolerance {
                face = None;
                st.epa_status = EPA_NOCONTACT;
            }
            break;
        }
        if is_discrete {
            let nverts = pt.nverts - 1;
            let repeated = (0..nverts).any(|i| w.index1 == sc.verts[i].index1 && w.index2 == sc.verts[i].index2);
            if repeated {
                break;
            }
        }
        pt.w = w.vert;
        if horizon(sc, pt, fi) < 0 {
            // MuJoCo warns: "EPA: out of memory for horizon edges on expanding polytope"
            face = None;
            break;
        }
        if pt.nedges < 3 {
            face = None;
            break;
        }
        let nfaces = pt.nfaces;
        let nedges = pt.nedges;
        if nedges > pt.maxfaces - pt.nfaces {
            // MuJoCo warns: "EPA: out of memory for faces on expanding polytope"
            break;
        }
        // the fan of new faces around w; a degenerate first face ends EPA at once, a later one with an empty map
        let mut first_degenerate = false;
        for i in 0..nedges {
            let cur = nfaces + i;
            let prev = if i == 0 { nfaces + nedges - 1 } else { cur - 1 };
            let next = nfaces + (i + 1) % nedges;
            let hor_index = sc.hor_indices[i];
            let hor_edge = sc.hor_edges[i];
            let hv = sc.faces[hor_index].verts;
            let v1 = hv[hor_edge];
            let v2 = hv[(hor_edge + 1) % 3];
            sc.faces[hor_index].adj[hor_edge] = cur;
            let dist2 = attach_face(sc, pt, [wi, v2, v1], [prev, hor_index, next]);
            if dist2 == 0.0 {
                if i == 0 {
                    first_degenerate = true;
                } else {
                    pt.nmap = 0;
                }
                break;
            }
            if dist2 >= lower2 && dist2 <= upper2 {
                let idx = pt.nmap;
                pt.nmap += 1;
                sc.map[idx] = pt.nfaces - 1;
                sc.faces[pt.nfaces - 1].index = idx as i32;
            }
        }
        if first_degenerate {
            break;
        }
        pt.nedges = 0;
        if pt.nmap == 0 || face.is_none() {
            break;
        }
        k += 1;
    }
    st.epa_iterations = k;
    if let Some(f) = face {
        let (mut x1, mut x2) = ([0.0; 3], [0.0; 3]);
        st.dist[0] = epa_witness(sc, f, &mut x1, &mut x2);
        st.x1[..3].copy_from_slice(&x1);
        st.x2[..3].copy_from_slice(&x2);
        st.nx = 1;
        o1.nsupp = 3;
        o2.nsupp = 3;
        let fv = sc.faces[f].verts;
        for (i, &vi) in fv.iter().enumerate() {
            let v = sc.verts[vi];
            o1.suppvert[3 * i..3 * i + 3].copy_from_slice(&v.vert1);
            o2.suppvert[3 * i..3 * i + 3].copy_from_slice(&v.vert2);
            o1.suppind[i] = v.index1;
            o2.suppind[i] = v.index2;
        }
    } else {
        st.nx = 0;
        st.dist[0] = 0.0;
    }
    face
}

// ------------------------------------------------------------------------------------------------ MultiCCD

/// `!(a > b)`: `a` not above `b`, or either NaN (MuJoCo's loops continue only while strictly larger).
#[inline]
pub(crate) fn not_above(a: f64, b: f64) -> bool {
    !matches!(a.partial_cmp(&b), Some(std::cmp::Ordering::Greater))
}

/// MuJoCo's `area4`: area of the quadrilateral (a, b, c, d) of `hull`.
fn area4(hull: &[V3], a: usize, b: usize, c: usize, d: usize) -> f64 {
    let ca = sub3(&hull[a], &hull[c]);
    let db = sub3(&hull[b], &hull[d]);
    0.5 * norm3(&cross3(&ca, &db))
}

/// MuJoCo's `hull4`: the largest-area quadrilateral of a convex polygon (rotating search from vertex 0; a NaN
/// area ends a search as no improvement does, so it always ends).
fn hull4(res: &mut [usize; 4], hull: &[V3], nhull: usize) {
    let (mut a, mut b, mut c, mut d) = (0usize, 1usize, 2usize, 3usize);
    *res = [0, 1, 2, 3];
    let mut m = area4(hull, a, b, c, d);
    while a < nhull {
        loop {
            let d_next = (d + 1) % nhull;
            let m_next = area4(hull, a, b, c, d_next);
            if not_above(m_next, m) {
                break;
            }
            d = d_next;
            m = m_next;
            *res = [a, b, c, d];
            loop {
                let c_next = (c + 1) % nhull;
                let m_next = area4(hull, a, b, c_next, d);
                if not_above(m_next, m) {
                    break;
                }
                c = c_next;
                m = m_next;
                *res = [a, b, c, d];
            }
            loop {
                let b_next = (b + 1) % nhull;
                let m_next = area4(hull, a, b_next, c, d);
                if not_above(m_next, m) {
                    break;
                }
                b = b_next;
                m = m_next;
                *res = [a, b, c, d];
            }
        }
        if b == a {
            b = (b + 1) % nhull;
            if c == b {
                c = (c + 1) % nhull;
                if d == c {
                    d = (d + 1) % nhull;
                }
            }
        }
        a += 1;
    }
}

/// MuJoCo's `planeNormal`: the unit normal of the plane through edge (v1, v2) perpendicular to the face of
/// normal n, and its offset.
fn plane_normal(v1: &V3, v2: &V3, n: &V3) -> (V3, f64) {
    let v3 = add3(v1, n);
    let diff1 = sub3(v2, v1);
    let diff2 = sub3(&v3, v1);
    let mut res = cross3(&diff1, &diff2);
    normalize3(&mut res);
    let d = dot3(&res, v1);
    (res, d)
}

/// MuJoCo's `halfspace`.
#[inline]
fn halfspace(a: &V3, n: &V3, p: &V3) -> bool {
    let diff = [p[0] - a[0], p[1] - a[1], p[2] - a[2]];
    dot3(&diff, n) > -MINVAL
}

/// MuJoCo's `witnessOnFace`: witness points of a clipped vertex on the face (point p, normal n) along dir.
fn witness_on_face(v: &V3, p: &V3, n: &V3, dir: &V3) -> (V3, V3, f64) {
    let d = [v[0] - p[0], v[1] - p[1], v[2] - p[2]];
    let w1 = add_scl3(v, n, -dot3(&d, n));
    let d = sub3(&w1, v);
    let dist = dot3(&d, dir);
    let w2 = add_scl3(&w1, dir, -dist);
    (w1, w2, dist)
}

/// Where multi-contact writes: two witness arrays and the distances (status arrays, possibly swapped).
struct Witness<'a> {
    x1: &'a mut [f64; 3 * MAXCONPAIR],
    x2: &'a mut [f64; 3 * MAXCONPAIR],
    dist: &'a mut [f64; MAXCONPAIR],
    swap: bool,
}

impl Witness<'_> {
    fn set(&mut self, i: usize, w1: &V3, w2: &V3, d: f64) {
        if i >= MAXCONPAIR {
            return;
        }
        let (a, b) = if self.swap {
            (&mut *self.x2, &mut *self.x1)
        } else {
            (&mut *self.x1, &mut *self.x2)
        };
        a[3 * i..3 * i + 3].copy_from_slice(w1);
        b[3 * i..3 * i + 3].copy_from_slice(w2);
        self.dist[i] = d;
    }
}

/// MuJoCo's `polygonClip`: clip polygon `face2` by the edges of `face1` (or keep it whole against a plane,
/// nface1 = 0), keep vertices within `margin` of face1, write witness points; returns how many.
#[allow(clippy::too_many_arguments)]
fn polygon_clip(
    sc: &mut CcdBuffers,
    out: &mut Witness,
    nconmax: usize,
    nface1: usize,
    nface2: usize,
    n: &V3,
    dir: &V3,
    margin: f64,
) -> usize {
    if nface1 != 0 && nface1 < 3 {
        return 0;
    }
    let cap = sc.polygon.len();
    if nface1 > 0 {
        for i in 0..nface1 {
            let j = if i + 1 < nface1 { i + 1 } else { 0 };
            sc.pn[i] = plane_normal(&sc.face1[i], &sc.face1[j], n).0;
        }
    }
    let mut npolygon = nface2;
    for i in 0..nface2 {
        sc.polygon[i] = sc.face2[i];
    }
    for e in 0..nface1 {
        let mut nclipped = 0;
        let (fe, pne) = (sc.face1[e], sc.pn[e]);
        for i in 0..npolygon {
            let p = sc.polygon[i];
            let q = if i < npolygon - 1 {
                sc.polygon[i + 1]
            } else {
                sc.polygon[0]
            };
            let pq = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
            let inside1 = halfspace(&fe, &pne, &p);
            let inside2 = halfspace(&fe, &pne, &q);
            if !inside1 && !inside2 {
                continue;
            }
            if inside1 && inside2 {
                if nclipped < cap {
                    sc.clipped[nclipped] = q;
                    nclipped += 1;
                }
                continue;
            }
            // the crossing, from the two ends' signed distances to the clipping plane
            let dist_p = (p[0] - fe[0]) * pne[0] + (p[1] - fe[1]) * pne[1] + (p[2] - fe[2]) * pne[2];
            let dist_q = (q[0] - fe[0]) * pne[0] + (q[1] - fe[1]) * pne[1] + (q[2] - fe[2]) * pne[2];
            let denom = dist_p - dist_q;
            if denom != 0.0 {
                let t = dist_p / denom;
                if (0.0..=1.0).contains(&t) && nclipped < cap {
                    sc.clipped[nclipped] = add_scl3(&p, &pq, t);
                    nclipped += 1;
                }
            }
            if inside2 && nclipped < cap {
                sc.clipped[nclipped] = q;
                nclipped += 1;
            }
        }
        std::mem::swap(&mut sc.polygon, &mut sc.clipped);
        npolygon = nclipped;
    }
    // keep vertices within margin of face1
    let f0 = sc.face1[0];
    let m = npolygon;
    npolygon = 0;
    for i in 0..m {
        let diff = sub3(&sc.polygon[i], &f0);
        if dot3(&diff, n) <= margin {
            if npolygon != i {
                sc.polygon[npolygon] = sc.polygon[i];
            }
            npolygon += 1;
        }
    }
    if npolygon < 1 {
        return 0;
    }
    if nconmax < 5 && npolygon > 4 {
        let mut idx = [0usize; 4];
        hull4(&mut idx, &sc.polygon, npolygon);
        for (i, &k) in idx.iter().enumerate() {
            let (w1, w2, d) = witness_on_face(&sc.polygon[k], &f0, n, dir);
            out.set(i, &w1, &w2, d);
        }
        return 4;
    }
    if nface2 == 2 && npolygon > 2 {
        let (mut best1, mut best2) = (0usize, 1usize);
        let mut d = 0.0;
        for i in 0..npolygon {
            for j in i + 1..npolygon {
                let diff = sub3(&sc.polygon[j], &sc.polygon[i]);
                let d2 = dot3(&diff, &diff);
                if d2 > d {
                    d = d2;
                    best1 = i;
                    best2 = j;
                }
            }
        }
        let (a1, a2, d0) = witness_on_face(&sc.polygon[best1], &f0, n, dir);
        let (b1, b2, d1) = witness_on_face(&sc.polygon[best2], &f0, n, dir);
        out.set(0, &a1, &a2, d0);
        out.set(1, &b1, &b2, d1);
        return 2;
    }
    let npolygon = npolygon.min(nconmax);
    for i in 0..npolygon {
        let (w1, w2, d) = witness_on_face(&sc.polygon[i], &f0, n, dir);
        out.set(i, &w1, &w2, d);
    }
    npolygon
}

/// MuJoCo's `intersect`: up to two common entries of two lists.
fn intersect(res: &mut [usize; 2], a: &[u32], b: &[u32]) -> usize {
    let mut count = 0;
    for &x in a {
        for &y in b {
            if x == y {
                res[count] = x as usize;
                count += 1;
                if count == 2 {
                    return 2;
                }
            }
        }
    }
    count
}

/// MuJoCo's `meshNormals`: the polygons (normals in world, indices) a mesh feature of `dim` vertices lies on.
fn mesh_normals(sc: &mut CcdBuffers, second: bool, dim: usize, obj: &CcdObj, vi: &[i32; 3]) -> usize {
    let Some(h) = obj.hull else { return 0 };
    let valid = |v: i32| usize::try_from(v).ok().filter(|&v| v < h.map_adr.len());
    let polys = |v: usize| {
        let a = h.map_adr[v] as usize;
        &h.map[a..a + h.map_num[v] as usize]
    };
    let (res, resind) = if second {
        (&mut sc.n2, &mut sc.idx2)
    } else {
        (&mut sc.n1, &mut sc.idx1)
    };
    let normal_of = |i: usize| {
        let n = h.poly_normal[i];
        globalcoord(&obj.mat, None, n[0], n[1], n[2])
    };
    match dim {
        3 => {
            let (Some(v1), Some(v2), Some(v3)) = (valid(vi[0]), valid(vi[1]), valid(vi[2])) else {
                return 0;
            };
            let mut edgeset = [0usize; 2];
            let n = intersect(&mut edgeset, polys(v1), polys(v2));
            if n == 0 {
                return 0;
            }
            let edges: [u32; 2] = [edgeset[0] as u32, edgeset[1] as u32];
            let mut faceset = [0usize; 2];
            let n = intersect(&mut faceset, &edges[..n], polys(v3));
            if n == 0 {
                return 0;
            }
            res[0] = normal_of(faceset[0]);
            resind[0] = faceset[0];
            1
        }
        2 => {
            let (Some(v1), Some(v2)) = (valid(vi[0]), valid(vi[1])) else {
                return 0;
            };
            let mut edgeset = [0usize; 2];
            let n = intersect(&mut edgeset, polys(v1), polys(v2));
            for i in 0..n {
                res[i] = normal_of(edgeset[i]);
                resind[i] = edgeset[i];
            }
            n
        }
        1 => {
            let Some(v1) = valid(vi[0]) else { return 0 };
            let p = polys(v1);
            let count = p.len().min(res.len());
            for i in 0..count {
                res[i] = normal_of(p[i] as usize);
                resind[i] = p[i] as usize;
            }
            count
        }
        _ => 0,
    }
}

/// MuJoCo's `meshEdgeNormals`: unit directions of the mesh edges a feature of `dim` (1 or 2) vertices is on,
/// with their far vertices; `v` (the feature's vertices) is set from the mesh.
fn mesh_edge_normals(
    sc: &mut CcdBuffers,
    second: bool,
    dim: usize,
    obj: &CcdObj,
    v: &mut [V3; 3],
    vi: &[i32; 3],
) -> usize {
    let Some(h) = obj.hull else { return 0 };
    let vert = |i: usize| h.vert.get(i).copied().unwrap_or([0.0; 3]);
    let Ok(v1i) = usize::try_from(vi[0]) else { return 0 };
    let p1 = vert(v1i);
    v[0] = globalcoord(&obj.mat, Some(&obj.pos), p1[0], p1[1], p1[2]);
    let res = if second { &mut sc.e2 } else { &mut sc.e1 };
    if dim == 2 {
        let Ok(v2i) = usize::try_from(vi[1]) else { return 0 };
        let p2 = vert(v2i);
        v[1] = globalcoord(&obj.mat, Some(&obj.pos), p2[0], p2[1], p2[2]);
        sc.endverts[0] = v[1];
        res[0] = sub3(&v[1], &v[0]);
        normalize3(&mut res[0]);
        return 1;
    }
    if dim == 1 {
        if v1i >= h.map_adr.len() {
            return 0;
        }
        let a = h.map_adr[v1i] as usize;
        let num = (h.map_num[v1i] as usize).min(res.len());
        for (i, r) in res.iter_mut().enumerate().take(num) {
            let idx = h.map[a + i] as usize;
            let adr = h.poly_adr[idx] as usize;
            let nvert = h.poly_num[idx] as usize;
            for j in 0..nvert {
                if h.poly_vert[adr + j] as usize == v1i {
                    let k = if j == 0 { nvert - 1 } else { j - 1 };
                    let pk = vert(h.poly_vert[adr + k] as usize);
                    sc.endverts[i] = globalcoord(&obj.mat, Some(&obj.pos), pk[0], pk[1], pk[2]);
                    *r = sub3(&sc.endverts[i], &v[0]);
                    normalize3(r);
                    break;
                }
            }
        }
        return num;
    }
    0
}

/// MuJoCo's `cylinderNormals`: a cap's normal when the feature is one cap vertex.
fn cylinder_normals(sc: &mut CcdBuffers, second: bool, dim: usize, obj: &CcdObj, vi: &[i32; 3]) -> usize {
    let (res, resind) = if second {
        (&mut sc.n2, &mut sc.idx2)
    } else {
        (&mut sc.n1, &mut sc.idx1)
    };
    if dim == 1 {
        res[0] = globalcoord(&obj.mat, None, 0.0, 0.0, if vi[0] != 0 { -1.0 } else { 1.0 });
        resind[0] = usize::from(vi[0] != 0);
        return 1;
    }
    0
}

/// MuJoCo's `boxNormals2`: the box face within mjFACE_TOL of `n`, if any.
fn box_normals2(res: &mut [V3], resind: &mut [usize], mat: &[f64; 9], n: &V3) -> usize {
    const NORMALS: [V3; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let local = mul_mat_t_vec3(mat, n);
    let local_n = scl3(&local, 1.0 / dot3(&local, &local).sqrt());
    for (i, nn) in NORMALS.iter().enumerate() {
        if dot3(&local_n, nn) > FACE_TOL {
            res[0] = globalcoord(mat, None, nn[0], nn[1], nn[2]);
            resind[0] = i;
            return 1;
        }
    }
    0
}

/// MuJoCo's `boxNormals`: the faces a box feature of `dim` corners (corner ids 0..7) lies on.
fn box_normals(sc: &mut CcdBuffers, second: bool, dim: usize, obj: &CcdObj, vi: &[i32; 3], dir: &V3) -> usize {
    let (res, resind) = if second {
        (&mut sc.n2, &mut sc.idx2)
    } else {
        (&mut sc.n1, &mut sc.idx1)
    };
    let mat = &obj.mat;
    let (v1, v2, v3) = (vi[0], vi[1], vi[2]);
    let b = |v: i32, bit: i32| v & bit != 0;
    match dim {
        3 => {
            let mut c = 0;
            let axis = |bit: i32| {
                i32::from(b(v1, bit) && b(v2, bit) && b(v3, bit)) - i32::from(!b(v1, bit) && !b(v2, bit) && !b(v3, bit))
            };
            let (x, y, z) = (axis(1), axis(2), axis(4));
            res[0] = globalcoord(mat, None, f64::from(x), f64::from(y), f64::from(z));
            let sgn = x + y + z;
            if x != 0 {
                resind[c] = 0;
                c += 1;
            }
            if y != 0 {
                resind[c] = 2;
                c += 1;
            }
            if z != 0 {
                resind[c] = 4;
                c += 1;
            }
            if sgn == -1 {
                resind[0] += 1;
            }
            if c == 1 { 1 } else { box_normals2(res, resind, mat, dir) }
        }
        2 => {
            let mut c = 0;
            let axis = |bit: i32| i32::from(b(v1, bit) && b(v2, bit)) - i32::from(!b(v1, bit) && !b(v2, bit));
            let (x, y, z) = (axis(1), axis(2), axis(4));
            if x != 0 {
                res[c] = globalcoord(mat, None, f64::from(x), 0.0, 0.0);
                resind[c] = if x > 0 { 0 } else { 1 };
                c += 1;
            }
            if y != 0 {
                res[c] = globalcoord(mat, None, 0.0, f64::from(y), 0.0);
                resind[c] = if y > 0 { 2 } else { 3 };
                c += 1;
            }
            if z != 0 {
                res[c] = globalcoord(mat, None, 0.0, 0.0, f64::from(z));
                resind[c] = if z > 0 { 4 } else { 5 };
                c += 1;
            }
            if c > 0 { c } else { box_normals2(res, resind, mat, dir) }
        }
        1 => {
            let x = if b(v1, 1) { 1.0 } else { -1.0 };
            let y = if b(v1, 2) { 1.0 } else { -1.0 };
            let z = if b(v1, 4) { 1.0 } else { -1.0 };
            res[0] = globalcoord(mat, None, x, 0.0, 0.0);
            res[1] = globalcoord(mat, None, 0.0, y, 0.0);
            res[2] = globalcoord(mat, None, 0.0, 0.0, z);
            resind[0] = if x > 0.0 { 0 } else { 1 };
            resind[1] = if y > 0.0 { 2 } else { 3 };
            resind[2] = if z > 0.0 { 4 } else { 5 };
            3
        }
        _ => 0,
    }
}

/// MuJoCo's `boxEdgeNormals`: directions of the box edges at a corner (dim 1) or along an edge (dim 2).
fn box_edge_normals(
    sc: &mut CcdBuffers,
    second: bool,
    dim: usize,
    obj: &CcdObj,
    v: &mut [V3; 3],
    vi: &[i32; 3],
) -> usize {
    let res = if second { &mut sc.e2 } else { &mut sc.e1 };
    let (mat, pos, size) = (&obj.mat, &obj.pos, &obj.size);
    let corner = |c: i32| {
        (
            if c & 1 != 0 { size[0] } else { -size[0] },
            if c & 2 != 0 { size[1] } else { -size[1] },
            if c & 4 != 0 { size[2] } else { -size[2] },
        )
    };
    let (x, y, z) = corner(vi[0]);
    v[0] = globalcoord(mat, Some(pos), x, y, z);
    if dim == 2 {
        let (x2, y2, z2) = corner(vi[1]);
        v[1] = globalcoord(mat, Some(pos), x2, y2, z2);
        sc.endverts[0] = v[1];
        res[0] = sub3(&v[1], &v[0]);
        normalize3(&mut res[0]);
        return 1;
    }
    if dim == 1 {
        sc.endverts[0] = globalcoord(mat, Some(pos), -x, y, z);
        res[0] = sub3(&sc.endverts[0], &v[0]);
        normalize3(&mut res[0]);
        sc.endverts[1] = globalcoord(mat, Some(pos), x, -y, z);
        res[1] = sub3(&sc.endverts[1], &v[0]);
        normalize3(&mut res[1]);
        sc.endverts[2] = globalcoord(mat, Some(pos), x, y, -z);
        res[2] = sub3(&sc.endverts[2], &v[0]);
        normalize3(&mut res[2]);
        return 3;
    }
    0
}

/// MuJoCo 4's `geomEdgeNormals` for a cylinder: its edge direction is the axis (the segment itself is the
/// generator [`cylinder_generator`] picks once the facing face is known).
fn cylinder_edge_normals(sc: &mut CcdBuffers, second: bool, obj: &CcdObj) -> usize {
    let res = if second { &mut sc.e2 } else { &mut sc.e1 };
    res[0] = [obj.mat[2], obj.mat[5], obj.mat[8]];
    1
}

/// MuJoCo 4's cylinder edge in `mjc_multicontact`: the generator of the cylinder's side on the far side from
/// the other geom's face normal `n` (`n` less its axial part, scaled to −radius, the full height along the axis),
/// from the bottom end to the top; `None` when `n` is (nearly) the axis.
fn cylinder_generator(obj: &CcdObj, n: &V3) -> Option<[V3; 2]> {
    let a = [obj.mat[2], obj.mat[5], obj.mat[8]];
    let d = n[0] * a[0] + n[1] * a[1] + n[2] * a[2];
    let p = [n[0] - d * a[0], n[1] - d * a[1], n[2] - d * a[2]];
    let norm = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    if MINVAL > norm || norm.is_nan() {
        return None;
    }
    let s = -obj.size[0] / norm;
    let c = [s * p[0] + obj.pos[0], s * p[1] + obj.pos[1], s * p[2] + obj.pos[2]];
    let h = obj.size[1];
    Some([
        [c[0] - h * a[0], c[1] - h * a[1], c[2] - h * a[2]],
        [c[0] + h * a[0], c[1] + h * a[1], c[2] + h * a[2]],
    ])
}

/// MuJoCo's `capsuleEdgeNormals`: the capsule's axis segment, shifted through the witness point w.
fn capsule_edge_normals(sc: &mut CcdBuffers, second: bool, obj: &CcdObj, v: &mut [V3; 3], w: &V3) -> usize {
    let res = if second { &mut sc.e2 } else { &mut sc.e1 };
    res[0] = [obj.mat[2], obj.mat[5], obj.mat[8]];
    let tmp = sub3(w, &obj.pos);
    let pr = dot3(&tmp, &res[0]);
    let length = obj.size[1];
    v[0] = add_scl3(w, &res[0], -pr - length);
    sc.endverts[0] = add_scl3(w, &res[0], -pr + length);
    1
}

/// MuJoCo's `cylinderFace`: a cap as a 16-gon.
fn cylinder_face(face: &mut [V3], obj: &CcdObj, idx: usize) -> usize {
    // MuJoCo's tables (cos and sin of k·22.5°, its literals)
    #[allow(clippy::approx_constant)]
    const COS16: [f64; 16] = [
        1.000000000000000,
        0.923879532511287,
        0.707106781186548,
        0.382683432365090,
        0.000000000000000,
        -0.382683432365090,
        -0.707106781186547,
        -0.923879532511287,
        -1.000000000000000,
        -0.923879532511287,
        -0.707106781186548,
        -0.382683432365090,
        0.000000000000000,
        0.382683432365090,
        0.707106781186547,
        0.923879532511287,
    ];
    #[allow(clippy::approx_constant)]
    const SIN16: [f64; 16] = [
        0.000000000000000,
        0.382683432365090,
        0.707106781186547,
        0.923879532511287,
        1.000000000000000,
        0.923879532511287,
        0.707106781186548,
        0.382683432365090,
        0.000000000000000,
        -0.382683432365090,
        -0.707106781186547,
        -0.923879532511287,
        -1.000000000000000,
        -0.923879532511287,
        -0.707106781186548,
        -0.382683432365090,
    ];
    let sgn = if idx != 0 { -1.0 } else { 1.0 };
    for i in 0..16 {
        let x = COS16[i] * obj.size[0];
        let y = -SIN16[i] * obj.size[0] * sgn;
        face[i] = globalcoord(&obj.mat, Some(&obj.pos), x, y, sgn * obj.size[1]);
    }
    16
}

/// MuJoCo's `boxFace`: face `idx` of a box (right, left, top, bottom, front, back).
fn box_face(face: &mut [V3], obj: &CcdObj, idx: usize) -> usize {
    let (m, p, s) = (&obj.mat, Some(&obj.pos), &obj.size);
    let g = |a: f64, b: f64, c: f64| globalcoord(m, p, a, b, c);
    let corners = match idx {
        0 => [
            g(s[0], s[1], s[2]),
            g(s[0], s[1], -s[2]),
            g(s[0], -s[1], -s[2]),
            g(s[0], -s[1], s[2]),
        ],
        1 => [
            g(-s[0], s[1], -s[2]),
            g(-s[0], s[1], s[2]),
            g(-s[0], -s[1], s[2]),
            g(-s[0], -s[1], -s[2]),
        ],
        2 => [
            g(-s[0], s[1], -s[2]),
            g(s[0], s[1], -s[2]),
            g(s[0], s[1], s[2]),
            g(-s[0], s[1], s[2]),
        ],
        3 => [
            g(-s[0], -s[1], s[2]),
            g(s[0], -s[1], s[2]),
            g(s[0], -s[1], -s[2]),
            g(-s[0], -s[1], -s[2]),
        ],
        4 => [
            g(-s[0], s[1], s[2]),
            g(s[0], s[1], s[2]),
            g(s[0], -s[1], s[2]),
            g(-s[0], -s[1], s[2]),
        ],
        5 => [
            g(s[0], s[1], -s[2]),
            g(-s[0], s[1], -s[2]),
            g(-s[0], -s[1], -s[2]),
            g(s[0], -s[1], -s[2]),
        ],
        _ => return 0,
    };
    face[..4].copy_from_slice(&corners);
    4
}

/// MuJoCo's `meshFace`: polygon `idx` of a mesh, its vertices in reverse order.
fn mesh_face(face: &mut [V3], obj: &CcdObj, idx: usize) -> usize {
    let Some(h) = obj.hull else { return 0 };
    if idx >= h.poly_adr.len() {
        return 0;
    }
    let adr = h.poly_adr[idx] as usize;
    let nvert = (h.poly_num[idx] as usize).min(face.len());
    for (j, i) in (0..nvert).rev().enumerate() {
        let v = h.vert[h.poly_vert[adr + i] as usize];
        face[j] = globalcoord(&obj.mat, Some(&obj.pos), v[0], v[1], v[2]);
    }
    nvert
}

/// MuJoCo's `alignedFaces`: the most anti-parallel pair of normals (within `face_tol`) facing along `dir`.
fn aligned_faces(res: &mut [usize; 2], v: &[V3], w: &[V3], dir: &V3, face_tol: f64) -> bool {
    let mut found = false;
    let mut best = -face_tol;
    let dir_tol = EDGE_TOL * norm3(dir);
    for (i, vi) in v.iter().enumerate() {
        if dot3(vi, dir) >= -dir_tol {
            continue;
        }
        for (j, wj) in w.iter().enumerate() {
            if dot3(wj, dir) <= dir_tol {
                continue;
            }
            let tmp = dot3(vi, wj);
            if tmp < best {
                best = tmp;
                *res = [i, j];
                found = true;
            }
        }
    }
    found
}

/// MuJoCo's `alignedFaceEdge`: an edge perpendicular (within mjEDGE_TOL) to a face facing along `dir`.
fn aligned_face_edge(res: &mut [usize; 2], edge: &[V3], face: &[V3], dir: &V3) -> bool {
    for (i, f) in face.iter().enumerate() {
        if dot3(f, dir) <= MINVAL {
            continue;
        }
        for (j, e) in edge.iter().enumerate() {
            if dot3(e, f).abs() < EDGE_TOL {
                *res = [j, i];
                return true;
            }
        }
    }
    false
}

/// MuJoCo's `simplexDim`: 1, 2 or 3 distinct vertices (reordered so the distinct ones come first).
fn simplex_dim(vi: &mut [i32; 3], v: &mut [V3; 3]) -> usize {
    if vi[0] != vi[1] {
        return if vi[2] == vi[0] || vi[2] == vi[1] { 2 } else { 3 };
    }
    if vi[0] != vi[2] {
        vi[1] = vi[2];
        v[1] = v[2];
        return 2;
    }
    1
}

/// MuJoCo's `inflate`: move the witness points out by the margins along `normal` (or x2 − x1).
fn inflate(st: &mut CcdStatus, nx: usize, margin1: f64, margin2: f64, normal: Option<&V3>) {
    if margin1 == 0.0 && margin2 == 0.0 {
        return;
    }
    let n = match normal {
        Some(n) => *n,
        None => {
            let mut n = sub3(&[st.x2[0], st.x2[1], st.x2[2]], &[st.x1[0], st.x1[1], st.x1[2]]);
            normalize3(&mut n);
            n
        }
    };
    for i in 0..nx.min(MAXCONPAIR) {
        if margin1 != 0.0 {
            let x = add_scl3(&[st.x1[3 * i], st.x1[3 * i + 1], st.x1[3 * i + 2]], &n, margin1);
            st.x1[3 * i..3 * i + 3].copy_from_slice(&x);
        }
        if margin2 != 0.0 {
            let x = add_scl3(&[st.x2[3 * i], st.x2[3 * i + 1], st.x2[3 * i + 2]], &n, -margin2);
            st.x2[3 * i..3 * i + 3].copy_from_slice(&x);
        }
        st.dist[i] -= margin1 + margin2;
    }
}

/// MuJoCo's `mjc_multicontact`: from the support features of the last GJK/EPA simplex, the contact polygon
/// (module docs); the first contact is in `st` already. Returns the number of contacts (1 when none found).
fn multicontact(sc: &mut CcdBuffers, st: &mut CcdStatus, o1: &CcdObj, o2: &CcdObj, nconmax: usize) -> usize {
    let plane1 = o1.kind == GeomKind::Plane;
    let plane2 = o2.kind == GeomKind::Plane;
    if (!plane1 && o1.nsupp < 1) || (!plane2 && o2.nsupp < 1) {
        return 1;
    }
    let no_polys = |o: &CcdObj| o.kind == GeomKind::Mesh && o.hull.is_none_or(|h| h.poly_adr.is_empty());
    if no_polys(o1) || no_polys(o2) {
        return 1;
    }
    let mut triface1i = [0i32; 3];
    let mut triface2i = [0i32; 3];
    let mut triface1 = [[0.0; 3]; 3];
    let mut triface2 = [[0.0; 3]; 3];
    let mut nface1 = 3usize;
    let mut nface2 = 3usize;
    if !plane1 {
        let s1 = if o1.nsupp > 1 { 1 } else { 0 };
        let s2 = if o1.nsupp > 2 { 2 } else { 0 };
        triface1i = [o1.suppind[0], o1.suppind[s1], o1.suppind[s2]];
        triface1 = [
            vec_at(&o1.suppvert, 0),
            vec_at(&o1.suppvert, s1),
            vec_at(&o1.suppvert, s2),
        ];
        nface1 = simplex_dim(&mut triface1i, &mut triface1);
    }
    if !plane2 {
        let s1 = if o2.nsupp > 1 { 1 } else { 0 };
        let s2 = if o2.nsupp > 2 { 2 } else { 0 };
        triface2i = [o2.suppind[0], o2.suppind[s1], o2.suppind[s2]];
        triface2 = [
            vec_at(&o2.suppvert, 0),
            vec_at(&o2.suppvert, s1),
            vec_at(&o2.suppvert, s2),
        ];
        nface2 = simplex_dim(&mut triface2i, &mut triface2);
    }
    let (dir, dir_neg) = if plane1 {
        let dn = [o1.mat[2], o1.mat[5], o1.mat[8]];
        (scl3(&dn, -1.0), dn)
    } else if plane2 {
        let d = [o2.mat[2], o2.mat[5], o2.mat[8]];
        (d, scl3(&d, -1.0))
    } else {
        let (x1, x2) = ([st.x1[0], st.x1[1], st.x1[2]], [st.x2[0], st.x2[1], st.x2[2]]);
        (sub3(&x2, &x1), sub3(&x1, &x2))
    };
    let face_normals = |sc: &mut CcdBuffers, second: bool, o: &CcdObj, nface: usize, vi: &[i32; 3], d: &V3| match o.kind
    {
        GeomKind::Box => box_normals(sc, second, nface, o, vi, d),
        GeomKind::Mesh => mesh_normals(sc, second, nface, o, vi),
        GeomKind::Cylinder => cylinder_normals(sc, second, nface, o, vi),
        GeomKind::Plane => {
            let n = [o.mat[2], o.mat[5], o.mat[8]];
            if second {
                sc.n2[0] = n;
                sc.idx2[0] = 0;
            } else {
                sc.n1[0] = n;
                sc.idx1[0] = 0;
            }
            1
        }
        _ => 0,
    };
    let nnorms1 = face_normals(sc, false, o1, nface1, &triface1i, &dir_neg);
    let nnorms2 = face_normals(sc, true, o2, nface2, &triface2i, &dir);
    let mut res = [0usize; 2];
    let (mut edgecon1, mut edgecon2) = (false, false);
    let face_tol = if plane1 || plane2 { 0.0 } else { FACE_TOL };
    let edge_normals =
        |sc: &mut CcdBuffers, second: bool, o: &CcdObj, nface: usize, tri: &mut [V3; 3], vi: &[i32; 3], w: &V3| match o
            .kind
        {
            GeomKind::Box => box_edge_normals(sc, second, nface, o, tri, vi),
            GeomKind::Mesh => mesh_edge_normals(sc, second, nface, o, tri, vi),
            GeomKind::Cylinder => cylinder_edge_normals(sc, second, o),
            GeomKind::Capsule => capsule_edge_normals(sc, second, o, tri, w),
            _ => 0,
        };
    if !aligned_faces(&mut res, &sc.n1[..nnorms1], &sc.n2[..nnorms2], &dir, face_tol) {
        // an edge of one against a face of the other: geom 1's edge first, unless geom 2's support feature is
        // the smaller (or geom 1 offers no face to geom 2's edge... as MuJoCo orders the two tries)
        let swap_order = (nface2 < nface1 || nnorms2 == 0) && nface2 < 3 && nnorms1 != 0;
        for k in 0..2 {
            let which = if swap_order { 2 - k } else { 1 + k };
            if which == 1 && nface1 < 3 && nnorms2 != 0 {
                let x1 = [st.x1[0], st.x1[1], st.x1[2]];
                let nedge = edge_normals(sc, false, o1, nface1, &mut triface1, &triface1i, &x1);
                if aligned_face_edge(&mut res, &sc.e1[..nedge], &sc.n2[..nnorms2], &dir) {
                    edgecon1 = true;
                    break;
                }
            }
            if which == 2 && nface2 < 3 && nnorms1 != 0 {
                let x2 = [st.x2[0], st.x2[1], st.x2[2]];
                let nedge = edge_normals(sc, true, o2, nface2, &mut triface2, &triface2i, &x2);
                if aligned_face_edge(&mut res, &sc.e2[..nedge], &sc.n1[..nnorms1], &dir_neg) {
                    edgecon2 = true;
                    break;
                }
            }
        }
        if !edgecon1 && !edgecon2 {
            return 1;
        }
    }
    let (i, j) = (res[0], res[1]);
    // geom 1's edge or face
    if edgecon1 {
        if o1.kind == GeomKind::Cylinder {
            let Some(g) = cylinder_generator(o1, &sc.n2[j]) else {
                return 1;
            };
            sc.face1[..2].copy_from_slice(&g);
        } else {
            sc.face1[0] = triface1[0];
            sc.face1[1] = sc.endverts[i];
        }
        nface1 = 2;
    } else {
        let ind = if edgecon2 { sc.idx1[j] } else { sc.idx1[i] };
        let mut f1 = std::mem::take(&mut sc.face1);
        nface1 = match o1.kind {
            GeomKind::Box => box_face(&mut f1, o1, ind),
            GeomKind::Mesh => mesh_face(&mut f1, o1, ind),
            GeomKind::Cylinder => cylinder_face(&mut f1, o1, ind),
            GeomKind::Plane => {
                f1[0] = o1.pos;
                0
            }
            _ => nface1,
        };
        sc.face1 = f1;
    }
    // geom 2's edge or face
    if edgecon2 {
        if o2.kind == GeomKind::Cylinder {
            let Some(g) = cylinder_generator(o2, &sc.n1[j]) else {
                return 1;
            };
            sc.face2[..2].copy_from_slice(&g);
        } else {
            sc.face2[0] = triface2[0];
            sc.face2[1] = sc.endverts[i];
        }
        nface2 = 2;
    } else {
        let ind = sc.idx2[j];
        let mut f2 = std::mem::take(&mut sc.face2);
        nface2 = match o2.kind {
            GeomKind::Box => box_face(&mut f2, o2, ind),
            GeomKind::Mesh => mesh_face(&mut f2, o2, ind),
            GeomKind::Cylinder => cylinder_face(&mut f2, o2, ind),
            GeomKind::Plane => {
                f2[0] = o2.pos;
                0
            }
            _ => nface2,
        };
        sc.face2 = f2;
    }
    let margin1 = if o1.kind != GeomKind::Capsule {
        0.5 * o1.margin
    } else {
        0.0
    };
    let margin2 = if o2.kind != GeomKind::Capsule {
        0.5 * o2.margin
    } else {
        0.0
    };
    let margin = margin1 + margin2;
    let (nx, normal);
    {
        let CcdStatus { x1, x2, dist, .. } = st;
        if edgecon1 || plane2 {
            // face1 is an edge or face2 a plane: clip face1 by face2
            let wit_dir = scl3(&sc.n2[j], -1.0);
            normal = wit_dir;
            let n = sc.n2[j];
            std::mem::swap(&mut sc.face1, &mut sc.face2);
            let mut out = Witness {
                x1,
                x2,
                dist,
                swap: true,
            };
            nx = polygon_clip(sc, &mut out, nconmax, nface2, nface1, &n, &wit_dir, margin);
            std::mem::swap(&mut sc.face1, &mut sc.face2);
        } else if edgecon2 || plane1 {
            let ind = if edgecon2 { j } else { i };
            let wit_dir = scl3(&sc.n1[ind], -1.0);
            normal = sc.n1[ind];
            let n = sc.n1[ind];
            let mut out = Witness {
                x1,
                x2,
                dist,
                swap: false,
            };
            nx = polygon_clip(sc, &mut out, nconmax, nface1, nface2, &n, &wit_dir, margin);
        } else {
            let wit_dir = sc.n2[j];
            normal = scl3(&sc.n2[j], -1.0);
            let n = sc.n1[i];
            let mut out = Witness {
                x1,
                x2,
                dist,
                swap: false,
            };
            nx = polygon_clip(sc, &mut out, nconmax, nface1, nface2, &n, &wit_dir, margin);
        }
    }
    if nx > 0 {
        inflate(st, nx, margin1, margin2, Some(&normal));
        return nx;
    }
    1
}

/// MuJoCo's `mjc_ccd`: the distance of two convex objects, or their penetration with up to
/// `config.max_contacts` witness pairs (module docs). Returns the least signed distance; results in
/// `scratch.status`.
pub(crate) fn ccd(config: &CcdConfig, sc: &mut CcdScratch, o1: &mut CcdObj, o2: &mut CcdObj) -> f64 {
    ccd_run(config, &mut sc.buf, &mut sc.status, o1, o2)
}

/// The body of MuJoCo 4.0.1's `mjc_ccd`: spheres and capsules shrunk to points and segments and the margins
/// taken out for a first GJK (a shallow contact is inflated back, and multi-contact run on it), else GJK on the
/// full shapes, the initial polytope and EPA, then multi-contact; returns the least distance.
fn ccd_run(config: &CcdConfig, sc: &mut CcdBuffers, st: &mut CcdStatus, o1: &mut CcdObj, o2: &mut CcdObj) -> f64 {
    let c1 = o1.center();
    let c2 = o2.center();
    st.x1[..3].copy_from_slice(&c1);
    st.x2[..3].copy_from_slice(&c2);
    st.gjk_iterations = 0;
    st.epa_iterations = 0;
    st.epa_status = EPA_NOCONTACT;
    st.tolerance = config.tolerance;
    st.max_iterations = config.max_iterations;
    st.max_contacts = config.max_contacts.min(MAXCONPAIR);
    st.dist_cutoff = config.dist_cutoff;

    let shrink = |k: GeomKind| matches!(k, GeomKind::Sphere | GeomKind::Capsule);
    if shrink(o1.kind) || shrink(o2.kind) || o1.margin > 0.0 || o2.margin > 0.0 {
        let (margin1, margin2) = (o1.margin, o2.margin);
        let (mode1, mode2) = (o1.mode, o2.mode);
        let mut full_margin1 = 0.5 * margin1;
        let mut full_margin2 = 0.5 * margin2;
        o1.margin = 0.0;
        o2.margin = 0.0;
        match o1.kind {
            GeomKind::Sphere => {
                full_margin1 += o1.size[0];
                o1.mode = SupportMode::Point;
            }
            GeomKind::Capsule => {
                full_margin1 += o1.size[0];
                o1.mode = SupportMode::Line;
            }
            _ => {}
        }
        match o2.kind {
            GeomKind::Sphere => {
                full_margin2 += o2.size[0];
                o2.mode = SupportMode::Point;
            }
            GeomKind::Capsule => {
                full_margin2 += o2.size[0];
                o2.mode = SupportMode::Line;
            }
            _ => {}
        }
        st.dist_cutoff += full_margin1 + full_margin2;
        gjk(st, o1, o2);
        st.dist_cutoff = config.dist_cutoff;
        o1.margin = margin1;
        o2.margin = margin2;
        o1.mode = mode1;
        o2.mode = mode2;
        if st.dist[0] > st.tolerance {
            let nx = st.nx;
            inflate(st, nx, full_margin1, full_margin2, None);
            if st.dist[0] > st.dist_cutoff {
                st.dist[0] = MAX_LIMIT;
            } else if config.max_contacts > 1 && st.dist[0] < 0.0 && o1.nsupp > 0 {
                let nconmax = st.max_contacts;
                st.nx = multicontact(sc, st, o1, o2, nconmax);
                let mut min_dist = st.dist[0];
                for i in 1..st.nx.min(MAXCONPAIR) {
                    if st.dist[i] < min_dist {
                        min_dist = st.dist[i];
                    }
                }
                return min_dist;
            }
            return st.dist[0];
        }
        if config.max_contacts == 0 {
            st.nx = 0;
            st.dist[0] = 0.0;
            return 0.0;
        }
        st.gjk_iterations = 0;
        let c1 = o1.center();
        let c2 = o2.center();
        st.x1[..3].copy_from_slice(&c1);
        st.x2[..3].copy_from_slice(&c2);
    }
    gjk(st, o1, o2);
    if config.max_contacts == 0 {
        return st.dist[0];
    }
    if st.dist[0] <= config.tolerance && o1.nsupp > 1 && !st.separated {
        let gjk_dist = st.dist[0];
        st.dist[0] = 0.0;
        let n = config.max_iterations.min(sc.iterations).max(1);
        let mut pt = Polytope {
            nverts: 0,
            nfaces: 0,
            maxfaces: 6 * n,
            center: [0.0; 3],
            nmap: 0,
            nedges: 0,
            maxedges: 24 + n.saturating_sub(35),
            w: [0.0; 3],
        };
        let ret = if o1.nsupp == 2 {
            polytope2(sc, &mut pt, st, o1, o2)
        } else if o1.nsupp == 3 {
            polytope3(sc, &mut pt, st, o1, o2, true)
        } else {
            polytope4(sc, &mut pt, st, o1, o2)
        };
        st.epa_status = ret;
        if ret == 0 {
            let face = epa(sc, &mut pt, st, o1, o2);
            if config.max_contacts > 1 && face.is_some() {
                let nconmax = st.max_contacts;
                st.nx = multicontact(sc, st, o1, o2, nconmax);
            }
            if face.is_none() && config.dist_cutoff > 0.0 && st.epa_status == EPA_NOCONTACT {
                st.nx = 1;
                st.dist[0] = gjk_dist;
            }
        }
    }
    let mut min_dist = st.dist[0];
    for i in 1..st.nx.min(MAXCONPAIR) {
        if st.dist[i] < min_dist {
            min_dist = st.dist[i];
        }
    }
    min_dist
}
