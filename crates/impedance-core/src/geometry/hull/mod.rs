//! The 3-D convex hull of a mesh's vertices, as MuJoCo 4.0.1 builds it (`user_mesh.cc` `mjCMesh::MakeGraph`,
//! qhull with `Qt`), and what MuJoCo derives from it for collisions:
//!
//! - the hull itself, for `<mesh inertia="convex">` ([`convex_hull`]: MuJoCo integrates volume and inertia over
//!   the hull's triangles, `ComputeVolume` / `ComputeInertia`);
//! - the hull's graph (MuJoCo's `mesh_graph`: hull vertices, the edges of each, the hull triangles), which the
//!   convex collider hill-climbs for support points, the seeds of that climb (`mesh_extrema`), and the mesh's
//!   polygons (coplanar hull triangles merged, `mjCMesh::MakePolygons`, with `mesh_polynormal` and the map from
//!   vertices to polygons), which the multi-contact collider clips: [`ConvexHull`].
//!
//! The hull is quickhull (Barber, Dobkin, Huhdanpaa 1996) making qhull's choices in qhull's order, so that the
//! hull's vertex order, triangle order and vertex order within each triangle — which decide where each of
//! MuJoCo's polygons starts, and so the order of multi-point contacts — are MuJoCo's for meshes in general
//! position (no four hull vertices coplanar; qhull merges coplanar facets before triangulating them, which this
//! port does not do, so for such meshes the polygons are the same but may start at another vertex):
//!
//! 1. the initial simplex (`qh_maxmin`, `qh_maxsimplex`): the points of least and greatest x among the extreme
//!    points of each axis, then the point giving the largest |determinant| in the first 2, then 3 coordinates;
//! 2. outside sets (`qh_partitionall`): facet by facet, a point goes to the first facet it is above, the
//!    furthest kept last; the facet with the furthest point is processed first (`qh_furthestnext`);
//! 3. each step (`qh_buildhull`, `qh_addpoint`) takes the furthest point of the first facet (in the facet list)
//!    that has outside points, grows the visible set breadth-first across neighbours (`qh_findhorizon`; a
//!    facet's neighbour `i` is opposite its vertex `i`, vertices in decreasing creation order), makes one new
//!    facet per horizon ridge in that order (`qh_makenewfacets`), moving the new facets' vertices to the end of
//!    the vertex list, and hands the visible facets' outside points to new facets by qhull's directed search
//!    (`qh_partitionvisible`, `qh_findbest`, `qh_findbestnew`, `qh_findbesthorizon`).
//!
//! The polygons come out in MuJoCo's order too: `MakePolygons` keys them by their normals' rounded angles in a
//! libc++ `std::unordered_map` with boost's `hash_combine`, whose iteration order this file reproduces
//! (`LibcxxPairMap`).
//!
//! Two builds, both with qhull's hyperplanes and distances to the bit (`plane`: `qh_setfacetplane`,
//! `qh_sethyperplane_det` / `_gauss`, `qh_distplane`):
//!
//! - where qhull merges no facet — no point coplanar with a horizon facet, every new cone clearly convex
//!   (`qh_checkzero`) — `qhull` is qhull's own build: its precision constants (`precision`: `qh_maxmin`,
//!   `qh_detroundoff`) and thresholds, its partitioning with coplanar sets and `qh.max_outside`, and its
//!   searches, which can lose a point that is just outside the hull (so MuJoCo's hull does not contain it);
//! - elsewhere (qhull merges coplanar facets, not ported yet) the ε build described here and below, which
//!   makes qhull's choices with a tolerance ε instead of qhull's thresholds and merges nothing.
//!
//! Robustness (as before the port): a point counts as above a facet only beyond a distance tolerance ε (a few
//! hundred ulps of the points' extent), so duplicate and nearly coplanar points never make facets; the visible
//! set grows only through shared edges, so the horizon is the boundary of one connected region; each step makes
//! one point a hull vertex and forgets it, so the loop ends after at most n steps; a point above the hull that
//! qhull's local search would miss is found by a scan of the new facets (never lost). Degenerate inputs are
//! errors with MuJoCo's messages (its own tests, `MakeGraph`, first): colocated, collinear or coplanar vertices.
//! Memory is linear in the vertex count, time O(n log n) typical.
//!
//! Written here rather than taken from a crate: the hull is a few hundred lines, and the browser build has
//! almost no room left under its size budget for a general geometry crate.

use std::collections::HashMap;

mod plane;
mod precision;
mod qhull;
// qhull's facet merging and its sets, being ported (not used by the merge-free build yet)
#[allow(dead_code)]
mod merge;
#[allow(dead_code)]
mod set;

use plane::{Plane, distplane, setfacetplane};
use precision::Precision;

/// MuJoCo's `mjMINVAL`.
const MINVAL: f64 = 1e-15;

/// MuJoCo's `mjMESH_HILLCLIMB_MIN`: meshes with fewer vertices are searched exhaustively for support points.
pub const HILLCLIMB_MIN: usize = 10;

/// No facet / vertex.
const NIL: usize = usize::MAX;

fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: &[f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// MuJoCo 4.0.1's own degeneracy tests before qhull (`mjCMesh::MakeGraph`), with its messages: all vertices
/// within mjMINVAL of the first (colocated), no vertex off the line of the first two distinct ones (collinear),
/// none off their plane (coplanar), each with MuJoCo's relative tolerances.
pub fn mujoco_degeneracy(p: &[[f64; 3]]) -> Result<(), String> {
    let dist3 = |a: &[f64; 3], b: &[f64; 3]| norm(&sub(a, b));
    let Some(first) = p.first() else {
        return Err("at least 4 vertices are required".into());
    };
    let mut v1 = None;
    let mut len1 = 0.0;
    for (i, q) in p.iter().enumerate().skip(1) {
        len1 = dist3(q, first);
        if len1 > MINVAL {
            v1 = Some(i);
            break;
        }
    }
    let Some(v1) = v1 else {
        return Err("colocated vertices, cannot compute convex hull. Consider using a small sphere instead".into());
    };
    let edge1 = sub(&p[v1], first);
    let mut normal = [0.0; 3];
    let mut collinear = true;
    for (i, q) in p.iter().enumerate().skip(1) {
        if i == v1 {
            continue;
        }
        let edge2 = sub(q, first);
        let len2 = dot(&edge2, &edge2).sqrt();
        if len2 < MINVAL {
            continue;
        }
        normal = cross(&edge1, &edge2);
        let n = dot(&normal, &normal).sqrt();
        if n > MINVAL * len1 * len2 {
            normal = [normal[0] / n, normal[1] / n, normal[2] / n];
            collinear = false;
            break;
        }
    }
    if collinear {
        return Err("collinear vertices, cannot compute convex hull. Consider using a thin capsule instead".into());
    }
    let d = dot(&normal, first);
    if p.iter().all(|q| (dot(&normal, q) - d).abs() <= MINVAL * len1) {
        return Err(
            "coplanar vertices, cannot compute convex hull. Consider using a primitive geom type \
                    (plane or thin box) instead"
                .into(),
        );
    }
    Ok(())
}

/// A hull triangle while the hull is built.
struct Facet {
    /// Point indices in decreasing vertex-creation order (qhull's `facet->vertices`).
    v: [u32; 3],
    /// The same points counter-clockwise seen from outside.
    ccw: [u32; 3],
    /// qhull's hyperplane (unit outward normal, n · x + offset = 0), to the bit.
    plane: Plane,
    /// Neighbour `i` shares the edge opposite `v[i]`.
    nb: [usize; 3],
    /// Points above this facet, the furthest last.
    outside: Vec<u32>,
    furthest: f64,
    alive: bool,
    visible: bool,
    new: bool,
    visit: u64,
    /// The last new facet made from this visible facet (qhull's `f.replace`).
    replace: usize,
    next: usize,
    prev: usize,
}

/// A hull in qhull's orders: triangles in the final facet-list order (each in decreasing vertex-creation
/// order, and counter-clockwise from outside), hull vertices in vertex-list order.
pub(crate) struct QhullOrder {
    /// Per facet: point indices in decreasing creation order.
    pub facets: Vec<[u32; 3]>,
    /// Per facet: MuJoCo's graph face, counter-clockwise seen from outside, ending with the earliest vertex.
    pub faces: Vec<[u32; 3]>,
    /// Hull vertices (point indices) in qhull's vertex-list order.
    pub vertices: Vec<u32>,
}

struct Builder<'a> {
    p: &'a [[f64; 3]],
    f: Vec<Facet>,
    head: usize,
    tail: usize,
    facet_next: usize,
    /// Vertex creation order (u32::MAX: not a vertex) and the vertex list.
    vid: Vec<u32>,
    vnext: Vec<usize>,
    vprev: Vec<usize>,
    vflag: Vec<bool>,
    vcount: Vec<u32>,
    vhead: usize,
    vtail: usize,
    next_id: u32,
    stamp: u64,
    /// qhull's MINvisible / MINoutside, its `qh_DISToutside` and `DISTround` (here ε, 2ε, ε/2).
    eps: f64,
    /// qhull's precision constants and `qh.interior_point` (for [`setfacetplane`]).
    prec: Precision,
    interior: [f64; 3],
    first_new: usize,
    findbestnew: bool,
    notsharp: bool,
}

impl<'a> Builder<'a> {
    /// qhull's `qh_distplane`: point `q`'s signed distance above facet `f`'s plane.
    fn dist(&self, f: usize, q: u32) -> f64 {
        distplane(&self.p[q as usize], &self.f[f].plane)
    }

    /// qhull's `qh_removefacet`: unlink facet `f` from the facet list.
    fn facet_remove(&mut self, f: usize) {
        if self.facet_next == f {
            self.facet_next = self.f[f].next;
        }
        let (prev, next) = (self.f[f].prev, self.f[f].next);
        if prev == NIL {
            self.head = next;
        } else {
            self.f[prev].next = next;
        }
        if next == NIL {
            self.tail = prev;
        } else {
            self.f[next].prev = prev;
        }
        self.f[f].prev = NIL;
        self.f[f].next = NIL;
    }

    /// qhull's `qh_appendfacet`: link facet `f` at the end of the facet list.
    fn facet_append(&mut self, f: usize) {
        if self.facet_next == NIL {
            self.facet_next = f;
        }
        self.f[f].prev = self.tail;
        self.f[f].next = NIL;
        if self.tail == NIL {
            self.head = f;
        } else {
            let t = self.tail;
            self.f[t].next = f;
        }
        self.tail = f;
    }

    /// qhull's `qh_removevertex`: unlink vertex `q` from the vertex list.
    fn vertex_remove(&mut self, q: usize) {
        let (prev, next) = (self.vprev[q], self.vnext[q]);
        if prev == NIL {
            self.vhead = next;
        } else {
            self.vnext[prev] = next;
        }
        if next == NIL {
            self.vtail = prev;
        } else {
            self.vprev[next] = prev;
        }
        self.vprev[q] = NIL;
        self.vnext[q] = NIL;
    }

    /// qhull's `qh_appendvertex`: link vertex `q` at the end of the vertex list.
    fn vertex_append(&mut self, q: usize) {
        self.vprev[q] = self.vtail;
        self.vnext[q] = NIL;
        if self.vtail == NIL {
            self.vhead = q;
        } else {
            let t = self.vtail;
            self.vnext[t] = q;
        }
        self.vtail = q;
        self.vflag[q] = true;
    }

    /// A facet through `ccw` (counter-clockwise from outside) with its vertices sorted by creation order.
    fn new_facet(&mut self, ccw: [u32; 3]) -> usize {
        let mut v = ccw;
        v.sort_by(|a, b| self.vid[*b as usize].cmp(&self.vid[*a as usize]));
        // qhull's toporient: the determinant normal (v2 - v0) × (v1 - v0) points out when v is not a
        // rotation of the counter-clockwise order
        let rotation = (0..3).any(|r| (0..3).all(|j| v[j] == ccw[(j + r) % 3]));
        let rows = [&self.p[v[0] as usize], &self.p[v[1] as usize], &self.p[v[2] as usize]];
        let plane = setfacetplane(rows, !rotation, &self.interior, &self.prec);
        for q in v {
            self.vcount[q as usize] += 1;
        }
        self.f.push(Facet {
            v,
            ccw,
            plane,
            nb: [NIL; 3],
            outside: Vec::new(),
            furthest: f64::NEG_INFINITY,
            alive: true,
            visible: false,
            new: false,
            visit: 0,
            replace: NIL,
            next: NIL,
            prev: NIL,
        });
        self.f.len() - 1
    }

    /// qhull's `qh_partitionpoint` into an outside set: the furthest point stays last.
    fn add_outside(&mut self, f: usize, q: u32, d: f64) {
        let fc = &mut self.f[f];
        if fc.outside.is_empty() || fc.furthest < d {
            fc.outside.push(q);
            fc.furthest = d;
        } else {
            let at = fc.outside.len() - 1;
            fc.outside.insert(at, q);
        }
    }

    /// New facets in list order, starting at `start` and wrapping (qhull's `qh_findbestnew` visit order).
    fn findbestnew(&mut self, q: u32, start: usize) -> Option<(usize, f64)> {
        let mut best = None;
        let mut bestd = f64::MIN / 2.0;
        let mut f = start;
        for pass in 0..2 {
            if pass == 1 {
                f = self.first_new;
            }
            while f != NIL {
                if pass == 1 && f == start {
                    break;
                }
                let d = self.dist(f, q);
                if d > bestd && d > self.eps {
                    best = Some(f);
                    if d >= 2.0 * self.eps {
                        return Some((f, d));
                    }
                    bestd = d;
                }
                f = self.f[f].next;
            }
        }
        let from = best.unwrap_or(start);
        let fromd = if best.is_some() { bestd } else { self.dist(start, q) };
        self.findbesthorizon(q, from, fromd)
    }

    /// qhull's `qh_findbesthorizon` (new facets skipped): old facets near `start` that `q` is further above.
    fn findbesthorizon(&mut self, q: u32, start: usize, startd: f64) -> Option<(usize, f64)> {
        self.stamp += 1;
        let stamp = self.stamp;
        let search = 2.0 * self.eps;
        let (mut best, mut bestd) = (start, startd);
        let mut minsearch = bestd - search;
        self.f[start].visit = stamp;
        let mut stack: Vec<usize> = Vec::new();
        let mut facet = start;
        loop {
            let mut nextfacet = NIL;
            for k in 0..3 {
                let nb = self.f[facet].nb[k];
                if nb == NIL || self.f[nb].new || self.f[nb].visit == stamp || !self.f[nb].alive {
                    continue;
                }
                self.f[nb].visit = stamp;
                let d = self.dist(nb, q);
                if d > bestd {
                    minsearch = d - search;
                    best = nb;
                    bestd = d;
                } else if d < minsearch {
                    continue;
                }
                if nextfacet != NIL {
                    stack.push(nextfacet);
                }
                nextfacet = nb;
            }
            if nextfacet != NIL {
                facet = nextfacet;
            } else if let Some(f) = stack.pop() {
                facet = f;
            } else {
                break;
            }
        }
        (bestd > self.eps).then_some((best, bestd))
    }

    /// qhull's `qh_findbest` from a new facet (directed search over new facets, then the checks above).
    fn findbest(&mut self, q: u32, start: usize) -> Option<(usize, f64)> {
        self.stamp += 1;
        let stamp = self.stamp;
        let d = self.dist(start, q);
        if d > self.eps {
            return Some((start, d));
        }
        let (mut best, mut bestd) = (start, d);
        self.f[start].visit = stamp;
        let mut facet = start;
        loop {
            let mut moved = NIL;
            for k in 0..3 {
                let nb = self.f[facet].nb[k];
                if nb == NIL || !self.f[nb].new || self.f[nb].visit == stamp {
                    continue;
                }
                self.f[nb].visit = stamp;
                let dn = self.dist(nb, q);
                if dn > bestd {
                    if dn > self.eps {
                        return Some((nb, dn));
                    }
                    best = nb;
                    bestd = dn;
                    moved = nb;
                    break;
                }
            }
            if moved == NIL {
                break;
            }
            facet = moved;
        }
        if !self.notsharp && bestd < -0.5 * self.eps {
            if self.sharp() {
                self.findbestnew = true;
                return self.findbestnew(q, best);
            }
            self.notsharp = true;
        }
        self.findbesthorizon(q, best, bestd)
    }

    /// qhull's `qh_sharpnewfacets`: the new facets' normals are not all in one octant.
    fn sharp(&self) -> bool {
        let mut f = self.first_new;
        let first = f;
        let mut quadrant = [false; 3];
        while f != NIL {
            let n = self.f[f].plane.normal;
            if f == first {
                quadrant = [n[0] > 0.0, n[1] > 0.0, n[2] > 0.0];
            } else if (0..3).any(|k| quadrant[k] != (n[k] > 0.0)) {
                return true;
            }
            f = self.f[f].next;
        }
        false
    }

    /// qhull's `qh_partitionpoint`: hand point `q` to the facet qhull's directed search from `start` finds
    /// (`qh_findbest`, or `qh_findbestnew` while partitioning visible facets' points), else — for robustness —
    /// to the first facet it is above; a point above none is inside and dropped.
    fn partitionpoint(&mut self, q: u32, start: usize) {
        let found = if self.findbestnew {
            self.findbestnew(q, start)
        } else {
            self.findbest(q, start)
        };
        if let Some((f, d)) = found {
            self.add_outside(f, q, d);
        }
    }

    /// qhull's `qh_addpoint` of `apex`, the furthest point of facet `start`.
    fn addpoint(&mut self, apex: u32, start: usize) {
        // qh_findhorizon: visible facets breadth-first, moved to the end of the facet list
        self.stamp += 1;
        let stamp = self.stamp;
        let mut vis = vec![start];
        self.facet_remove(start);
        self.facet_append(start);
        self.f[start].visible = true;
        self.f[start].visit = stamp;
        let mut i = 0;
        while i < vis.len() {
            let v = vis[i];
            for k in 0..3 {
                let nb = self.f[v].nb[k];
                if nb == NIL || self.f[nb].visit == stamp {
                    continue;
                }
                self.f[nb].visit = stamp;
                if self.dist(nb, apex) > self.eps {
                    self.facet_remove(nb);
                    self.facet_append(nb);
                    self.f[nb].visible = true;
                    vis.push(nb);
                }
            }
            i += 1;
        }
        // qh_makenewfacets: one new facet per horizon ridge, in visible order then neighbour order
        self.vid[apex as usize] = self.next_id;
        self.next_id += 1;
        self.vertex_append(apex as usize);
        let mut flagged = vec![apex as usize];
        self.first_new = NIL;
        let mut new_facets = Vec::new();
        for &v in &vis {
            for k in 0..3 {
                let nb = self.f[v].nb[k];
                if nb == NIL || self.f[nb].visible {
                    continue;
                }
                // the ridge opposite v[k], directed as in v's counter-clockwise order
                let omit = self.f[v].v[k];
                let c = self.f[v].ccw;
                let j = (0..3).find(|&j| c[j] == omit).unwrap_or(0);
                let (a, b) = (c[(j + 1) % 3], c[(j + 2) % 3]);
                let nf = self.new_facet([a, b, apex]);
                for q in self.f[nf].v {
                    let q = q as usize;
                    if !self.vflag[q] {
                        self.vertex_remove(q);
                        self.vertex_append(q);
                        flagged.push(q);
                    }
                }
                self.f[nf].new = true;
                self.facet_append(nf);
                if self.first_new == NIL {
                    self.first_new = nf;
                }
                self.f[nf].nb[0] = nb;
                if let Some(s) = (0..3).find(|&s| self.f[nb].nb[s] == v) {
                    self.f[nb].nb[s] = nf;
                }
                self.f[v].replace = nf;
                new_facets.push(nf);
            }
        }
        // qh_matchnewfacets: new facets sharing an edge through the apex
        let mut open: HashMap<u32, (usize, usize)> = HashMap::new();
        for &nf in &new_facets {
            let v = self.f[nf].v;
            for slot in 1..3 {
                let other = v[3 - slot];
                if let Some((g, gs)) = open.remove(&other) {
                    self.f[nf].nb[slot] = g;
                    self.f[g].nb[gs] = nf;
                } else {
                    open.insert(other, (nf, slot));
                }
            }
        }
        // qh_partitionvisible
        self.findbestnew = false;
        self.notsharp = false;
        for &v in &vis {
            if self.f[v].outside.is_empty() {
                continue;
            }
            let mut s = self.f[v].replace;
            if s == NIL {
                s = self.first_new;
            }
            let pts = std::mem::take(&mut self.f[v].outside);
            for q in pts {
                if q != apex && s != NIL {
                    self.partitionpoint(q, s);
                }
            }
        }
        // qh_deletevisible
        for &v in &vis {
            self.facet_remove(v);
            self.f[v].alive = false;
            for q in self.f[v].v {
                let q = q as usize;
                self.vcount[q] -= 1;
                if self.vcount[q] == 0 {
                    self.vertex_remove(q);
                }
            }
        }
        for q in flagged {
            self.vflag[q] = false;
        }
        for nf in new_facets {
            self.f[nf].new = false;
        }
    }
}

/// qhull's `qh_determinant` of the first `dim` coordinates of `rows` (2 or 3), with its near-zero test.
fn determinant(rows: &[[f64; 3]], dim: usize, nearzero: &[f64; 3]) -> (f64, bool) {
    if dim == 2 {
        let det = rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0];
        (det, det.abs() < 10.0 * nearzero[1])
    } else {
        let det2 = |a1: f64, a2: f64, b1: f64, b2: f64| a1 * b2 - a2 * b1;
        let (a, b, c) = (rows[0], rows[1], rows[2]);
        let det = a[0] * det2(b[1], b[2], c[1], c[2]) - b[0] * det2(a[1], a[2], c[1], c[2])
            + c[0] * det2(a[1], a[2], b[1], b[2]);
        (det, det.abs() < 10.0 * nearzero[2])
    }
}

/// The checks and the initial simplex of [`qhull_order`]: qhull's simplex (`qh_maxsimplex`, in order), its
/// precision constants, and the tolerance ε of the ε build.
pub(crate) fn initial_simplex(points: &[[f64; 3]]) -> Result<(Vec<usize>, Precision, f64), String> {
    if points.len() < 4 {
        return Err("at least 4 vertices are required".into());
    }
    if points.iter().any(|p| p.iter().any(|x| !x.is_finite())) {
        return Err("a vertex coordinate is not finite".into());
    }
    if points.len() >= u32::MAX as usize {
        return Err("too many vertices".into());
    }
    let maxabs = points
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    let eps = 1e3 * f64::EPSILON * maxabs.max(f64::MIN_POSITIVE);

    // qh_maxmin: the points of least and greatest coordinate k, for k = x, y, z; qh_detroundoff
    let mm = precision::maxmin(points);
    let maxpoints: Vec<usize> = mm.points.to_vec();
    let maxwidth = mm.max_width;
    let nearzero = mm.near_zero;
    let prec = Precision::new(&mm);

    // Degenerate inputs (the tolerance ε): the points' extent, a line, a plane.
    let collinear = || "collinear vertices, cannot compute convex hull. Consider using a thin capsule instead";
    let coplanar = || {
        "coplanar vertices, cannot compute convex hull. Consider using a primitive geom type (plane or thin box) \
         instead"
    };
    if maxwidth <= eps {
        return Err(collinear().into());
    }

    // qh_maxsimplex
    let (mut minx, mut maxx) = (NIL, NIL);
    let (mut mincoord, mut maxcoord) = (f64::MAX, f64::MIN);
    for &i in &maxpoints {
        if maxcoord < points[i][0] {
            maxcoord = points[i][0];
            maxx = i;
        }
        if mincoord > points[i][0] {
            mincoord = points[i][0];
            minx = i;
        }
    }
    let mut simplex: Vec<usize> = vec![minx];
    if maxx != minx {
        simplex.push(maxx);
    }
    let mut maxdet = maxcoord - mincoord;
    if simplex.len() < 2 {
        // all points share an x coordinate: start from the extremes of the widest axis instead
        let k = (0..3)
            .max_by(|&a, &b| {
                let sa = points[maxpoints[2 * a + 1]][a] - points[maxpoints[2 * a]][a];
                let sb = points[maxpoints[2 * b + 1]][b] - points[maxpoints[2 * b]][b];
                sa.total_cmp(&sb)
            })
            .unwrap_or(0);
        simplex = vec![maxpoints[2 * k], maxpoints[2 * k + 1]];
        maxdet = points[simplex[1]][k] - points[simplex[0]][k];
    }
    for i in 2..4 {
        let prevdet = maxdet;
        let mut maxpoint = NIL;
        let mut maxnear = false;
        maxdet = -1.0;
        let det_of = |q: usize, simplex: &[usize]| {
            let mut rows = [[0.0; 3]; 3];
            for (r, &s) in simplex.iter().take(i).enumerate() {
                rows[r] = sub(&points[s], &points[q]);
            }
            determinant(&rows, i, &nearzero)
        };
        for &q in &maxpoints {
            if !simplex.contains(&q) && q != maxpoint {
                let (det, nz) = det_of(q, &simplex);
                if det.abs() > maxdet {
                    maxdet = det.abs();
                    maxpoint = q;
                    maxnear = nz;
                }
            }
        }
        let targetdet = prevdet * maxwidth;
        let falsenarrow = maxdet > 0.0 && maxdet / targetdet < 1e-3;
        if maxpoint == NIL || maxnear || falsenarrow {
            for q in 0..points.len() {
                if !maxpoints.contains(&q) && !simplex.contains(&q) {
                    let (det, _) = det_of(q, &simplex);
                    if det.abs() > maxdet {
                        maxdet = det.abs();
                        maxpoint = q;
                    }
                }
            }
        }
        if maxpoint == NIL {
            return Err(if i == 2 { collinear() } else { coplanar() }.into());
        }
        simplex.push(maxpoint);
    }
    // the simplex must be full-dimensional beyond the tolerance
    let (s0, s1, s2, s3) = (
        points[simplex[0]],
        points[simplex[1]],
        points[simplex[2]],
        points[simplex[3]],
    );
    let line = sub(&s1, &s0);
    if norm(&cross(&line, &sub(&s2, &s0))) / norm(&line) <= eps {
        // qhull picked a third point near the line only if every point is: check them all
        let far = points
            .iter()
            .any(|q| norm(&cross(&line, &sub(q, &s0))) / norm(&line) > eps);
        return Err(if far { coplanar() } else { collinear() }.into());
    }
    let pn = cross(&line, &sub(&s2, &s0));
    let pn = [pn[0] / norm(&pn), pn[1] / norm(&pn), pn[2] / norm(&pn)];
    if dot(&pn, &sub(&s3, &s0)).abs() <= eps {
        return Err(coplanar().into());
    }

    Ok((simplex, prec, eps))
}

/// Build the hull in qhull's orders (module docs): qhull's own build ([`qhull::build`]) where qhull merges no
/// facet, else the ε build. Errors for fewer than 4 points, non-finite coordinates, or points with no 3-D hull
/// within the tolerance.
pub(crate) fn qhull_order(points: &[[f64; 3]]) -> Result<QhullOrder, String> {
    let (simplex, prec, eps) = initial_simplex(points)?;
    if let Some(order) = qhull::build(points, &simplex, prec.clone()) {
        return Ok(order);
    }
    epsilon_order(points, &simplex, prec, eps)
}

/// The ε build (module docs) from the initial `simplex`.
pub(crate) fn epsilon_order(
    points: &[[f64; 3]],
    simplex: &[usize],
    prec: Precision,
    eps: f64,
) -> Result<QhullOrder, String> {
    let n = points.len();
    let mut b = Builder {
        p: points,
        f: Vec::new(),
        head: NIL,
        tail: NIL,
        facet_next: NIL,
        vid: vec![u32::MAX; n],
        vnext: vec![NIL; n],
        vprev: vec![NIL; n],
        vflag: vec![false; n],
        vcount: vec![0; n],
        vhead: NIL,
        vtail: NIL,
        next_id: 0,
        stamp: 0,
        eps,
        prec,
        interior: [0.0; 3],
        first_new: NIL,
        findbestnew: false,
        notsharp: false,
    };
    for (id, &s) in simplex.iter().enumerate() {
        b.vid[s] = id as u32;
    }
    b.next_id = 4;
    // qh_createsimplex: vertices in decreasing id order; facet i omits vertex i
    let desc = [simplex[3], simplex[2], simplex[1], simplex[0]];
    for &s in &desc {
        b.vertex_append(s);
    }
    // qh_initialhull: qh.interior_point is qh_getcenter of the simplex's vertices (in set order)
    for (k, c) in b.interior.iter_mut().enumerate() {
        *c = desc.iter().fold(0.0, |sum, &s| sum + points[s][k]) / 4.0;
    }
    let centre = {
        let mut c = [0.0; 3];
        for &s in &desc {
            for k in 0..3 {
                c[k] += points[s][k] / 4.0;
            }
        }
        c
    };
    for omit in 0..4 {
        let tri: Vec<u32> = (0..4).filter(|&j| j != omit).map(|j| desc[j] as u32).collect();
        let (a, bb, c) = (tri[0], tri[1], tri[2]);
        let nrm = cross(
            &sub(&points[bb as usize], &points[a as usize]),
            &sub(&points[c as usize], &points[a as usize]),
        );
        let ccw = if dot(&nrm, &sub(&points[a as usize], &centre)) > 0.0 {
            [a, bb, c]
        } else {
            [a, c, bb]
        };
        let f = b.new_facet(ccw);
        b.facet_append(f);
    }
    for fi in 0..4 {
        let v = b.f[fi].v;
        for (k, &vk) in v.iter().enumerate() {
            // the facet omitting v[k]
            let j = desc.iter().position(|&d| d as u32 == vk).unwrap_or(0);
            b.f[fi].nb[k] = j;
        }
    }
    for f in b.vflag.iter_mut() {
        *f = false;
    }

    // qh_partitionall
    let mut pointset: Vec<u32> = (0..n as u32).filter(|&q| !simplex.contains(&(q as usize))).collect();
    let mut f = b.head;
    while f != NIL {
        let mut best: Option<(u32, f64)> = None;
        let mut keep = Vec::with_capacity(pointset.len());
        for &q in &pointset {
            let d = b.dist(f, q);
            if d <= eps {
                keep.push(q);
            } else {
                match best {
                    None => best = Some((q, d)),
                    Some((bq, bd)) if d > bd => {
                        b.f[f].outside.push(bq);
                        best = Some((q, d));
                    }
                    Some(_) => b.f[f].outside.push(q),
                }
            }
        }
        if let Some((bq, bd)) = best {
            b.f[f].outside.push(bq);
            b.f[f].furthest = bd;
        }
        pointset = keep;
        f = b.f[f].next;
    }
    // qh_furthestnext: the facet with the furthest point first
    let mut best = NIL;
    let mut bestd = f64::MIN;
    let mut f = b.head;
    while f != NIL {
        if !b.f[f].outside.is_empty() && b.f[f].furthest > bestd {
            best = f;
            bestd = b.f[f].furthest;
        }
        f = b.f[f].next;
    }
    if best != NIL && best != b.head {
        b.facet_remove(best);
        let h = b.head;
        b.f[best].next = h;
        b.f[best].prev = NIL;
        b.f[h].prev = best;
        b.head = best;
    }
    b.facet_next = b.head;

    // qh_buildhull
    loop {
        let mut f = b.facet_next;
        while f != NIL && b.f[f].outside.is_empty() {
            f = b.f[f].next;
            b.facet_next = f;
        }
        if f == NIL {
            // outside points left behind the cursor (never for qhull's own search): from the start
            let mut g = b.head;
            while g != NIL && b.f[g].outside.is_empty() {
                g = b.f[g].next;
            }
            if g == NIL {
                break;
            }
            b.facet_next = g;
            f = g;
        }
        let Some(apex) = b.f[f].outside.pop() else { break };
        if b.f[f].outside.is_empty() {
            b.f[f].furthest = f64::NEG_INFINITY;
        }
        b.addpoint(apex, f);
    }

    let mut facets = Vec::new();
    let mut faces = Vec::new();
    let mut f = b.head;
    while f != NIL {
        let fc = &b.f[f];
        let v = fc.v;
        facets.push(v);
        // the counter-clockwise rotation that ends with the earliest vertex (v[2])
        let c = fc.ccw;
        let j = (0..3).find(|&j| c[j] == v[2]).unwrap_or(2);
        faces.push([c[(j + 1) % 3], c[(j + 2) % 3], c[j]]);
        f = fc.next;
    }
    let mut vertices = Vec::new();
    let mut q = b.vhead;
    while q != NIL {
        vertices.push(q as u32);
        q = b.vnext[q];
    }
    Ok(QhullOrder {
        facets,
        faces,
        vertices,
    })
}

/// The triangles (vertex indices into `points`, outward counter-clockwise, in MuJoCo's graph order) of the
/// convex hull of `points`. Errors (MuJoCo's messages, `mesh 'NAME' has …` added by the caller) for fewer than 4
/// points, collinear or coplanar points, or non-finite coordinates.
pub fn convex_hull(points: &[[f64; 3]]) -> Result<Vec<[usize; 3]>, String> {
    let h = qhull_order(points)?;
    Ok(h.faces
        .iter()
        .map(|f| [f[0] as usize, f[1] as usize, f[2] as usize])
        .collect())
}

/// MuJoCo's `mesh_vert`: the processed double vertices narrowed to single precision.
fn round_f32(processed: &[[f64; 3]]) -> Vec<[f64; 3]> {
    processed
        .iter()
        .map(|v| [f64::from(v[0] as f32), f64::from(v[1] as f32), f64::from(v[2] as f32)])
        .collect()
}

/// A polygon while coplanar triangles are merged (MuJoCo's `MeshPolygon`): boundary edges and the island each
/// belongs to (inserted triangles that do not yet touch the polygon start islands).
struct MeshPolygon {
    edges: Vec<(u32, u32)>,
    islands: Vec<usize>,
    nisland: usize,
}

impl MeshPolygon {
    fn new(v: [u32; 3]) -> Self {
        MeshPolygon {
            edges: vec![(v[0], v[1]), (v[1], v[2]), (v[2], v[0])],
            islands: vec![0, 0, 0],
            nisland: 1,
        }
    }

    /// MuJoCo's `MeshPolygon::CombineIslands` (`user_mesh.cc`): merge two islands of coplanar hull triangles
    /// into one polygon.
    fn combine(&mut self, island1: &mut usize, island2: usize) {
        let (mut a, mut b) = (*island1, island2);
        if b < a {
            std::mem::swap(&mut a, &mut b);
        }
        for k in self.islands.iter_mut() {
            if *k == b {
                *k = a;
            } else if *k > b {
                *k -= 1;
            }
        }
        *island1 = a;
    }

    /// MuJoCo's `MeshPolygon::InsertFace`.
    fn insert(&mut self, v: [u32; 3]) {
        let mut add = [true; 3];
        let mut island: Option<usize> = None;
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            if let Some(i) = self.edges.iter().position(|&(x, y)| x == b && y == a) {
                let isl2 = self.islands[i];
                match island {
                    None => island = Some(isl2),
                    Some(mut isl) if isl2 != isl => {
                        self.nisland -= 1;
                        self.combine(&mut isl, isl2);
                        island = Some(isl);
                    }
                    Some(_) => {}
                }
                add[e] = false;
                self.edges.remove(i);
                self.islands.remove(i);
            }
        }
        let island = match island {
            Some(i) => i,
            None => {
                self.nisland += 1;
                self.nisland - 1
            }
        };
        for e in 0..3 {
            if add[e] {
                self.edges.push((v[e], v[(e + 1) % 3]));
                self.islands.push(island);
            }
        }
    }

    /// MuJoCo's `MeshPolygon::Paths`: the boundary of each island, from its first edge.
    fn paths(&self) -> Vec<Vec<u32>> {
        let mut paths = Vec::new();
        for i in 0..self.nisland {
            let mut path = Vec::new();
            if let Some(j) = self.islands.iter().position(|&k| k == i) {
                path.push(self.edges[j].0);
                path.push(self.edges[j].1);
            }
            if path.is_empty() {
                continue;
            }
            let mut next = path[path.len() - 1];
            for _ in 0..self.edges.len() {
                let mut finished = false;
                for k in 1..self.edges.len() {
                    if self.islands[k] == i && self.edges[k].0 == next {
                        next = self.edges[k].1;
                        if next == path[0] {
                            paths.push(std::mem::take(&mut path));
                            finished = true;
                            break;
                        }
                        path.push(next);
                        break;
                    }
                }
                if finished {
                    break;
                }
            }
        }
        paths
    }
}

/// MuJoCo's `MeshPolygonKey`: the triangle's unit normal as azimuth and polar angle rounded to `tol` (rad), the
/// polygon a triangle joins; `None` for a triangle of no area.
fn polygon_key(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], tol: f64) -> Option<(f64, f64)> {
    let n = cross(&sub(b, a), &sub(c, a));
    let len = dot(&n, &n).sqrt();
    if len < MINVAL {
        return None;
    }
    let n = [n[0] / len + 0.0, n[1] / len + 0.0, n[2] / len + 0.0];
    if n[2].abs() > 1.0 - 1e-7 {
        let phi = if n[2] < 0.0 {
            (std::f64::consts::PI / tol).round()
        } else {
            0.0
        };
        return Some((0.0, phi));
    }
    Some(((n[1].atan2(n[0]) / tol).round(), (n[2].acos() / tol).round()))
}

/// The iteration order of MuJoCo's `std::unordered_map<std::pair<double, double>, MeshPolygon, PairHash>`
/// (libc++'s hash table, which the PyPI build of MuJoCo uses: one singly linked list of nodes, a new node first
/// in its bucket or, in an empty bucket, first in the list; prime bucket counts growing as 2·n + 1 when the
/// load factor would pass 1; MuJoCo's `PairHash` combining the two `std::hash<double>` (the bits, 0 for ±0) as
/// boost's `hash_combine`). Keys are given in insertion order; the result is the order of iteration.
struct LibcxxPairMap {
    /// Node keys and successor (`NIL`: end); `head`: the first node.
    keys: Vec<(f64, f64)>,
    hashes: Vec<u64>,
    next: Vec<usize>,
    head: usize,
    /// Per bucket, the node before the bucket's first node (`BEFORE`: the list head), `NIL` if empty.
    buckets: Vec<usize>,
    index: HashMap<(u64, u64), usize>,
}

const BEFORE: usize = usize::MAX - 1;

impl LibcxxPairMap {
    fn new() -> Self {
        LibcxxPairMap {
            keys: Vec::new(),
            hashes: Vec::new(),
            next: Vec::new(),
            head: NIL,
            buckets: Vec::new(),
            index: HashMap::new(),
        }
    }

    /// libc++'s `std::hash<double>`: the bits, with −0 hashed as +0.
    fn bits(x: f64) -> u64 {
        if x == 0.0 { 0 } else { x.to_bits() }
    }

    /// MuJoCo's `PairHash` (`user_mesh.cc`): boost's `hash_combine` of the two doubles' hashes.
    fn hash(k: (f64, f64)) -> u64 {
        let (h1, h2) = (Self::bits(k.0), Self::bits(k.1));
        h1 ^ h2.wrapping_add(0x9e37_79b9).wrapping_add(h1 << 6).wrapping_add(h1 >> 2)
    }

    /// libc++'s `__constrain_hash`: the bucket of hash `h` among `bc` buckets (a mask for powers of two).
    fn constrain(h: u64, bc: usize) -> usize {
        let bc64 = bc as u64;
        if bc & (bc - 1) == 0 {
            (h & (bc64 - 1)) as usize
        } else if h < bc64 {
            h as usize
        } else {
            (h % bc64) as usize
        }
    }

    /// libc++'s `__next_prime`: the least prime not below `n` (the bucket counts `rehash` picks).
    fn next_prime(mut n: usize) -> usize {
        let prime = |n: usize| n >= 2 && (2..).take_while(|d| d * d <= n).all(|d| !n.is_multiple_of(d));
        while !prime(n) {
            n += 1;
        }
        n
    }

    fn get_next(&self, node: usize) -> usize {
        if node == BEFORE { self.head } else { self.next[node] }
    }

    fn set_next(&mut self, node: usize, to: usize) {
        if node == BEFORE {
            self.head = to;
        } else {
            self.next[node] = to;
        }
    }

    /// libc++'s `__do_rehash` for unique keys.
    fn rehash(&mut self, nbc: usize) {
        self.buckets = vec![NIL; nbc];
        let mut pp = BEFORE;
        let mut cp = self.head;
        if cp == NIL {
            return;
        }
        let mut phash = Self::constrain(self.hashes[cp], nbc);
        self.buckets[phash] = pp;
        pp = cp;
        cp = self.next[cp];
        while cp != NIL {
            let chash = Self::constrain(self.hashes[cp], nbc);
            if chash == phash {
                pp = cp;
            } else if self.buckets[chash] == NIL {
                self.buckets[chash] = pp;
                pp = cp;
                phash = chash;
            } else {
                let bprev = self.buckets[chash];
                self.next[pp] = self.next[cp];
                let after = self.get_next(bprev);
                self.next[cp] = after;
                self.set_next(bprev, cp);
            }
            cp = self.get_next(pp);
        }
    }

    /// The node of `k`, inserting it if new (libc++'s `__emplace_unique_key_args`); `true` if inserted.
    fn insert(&mut self, k: (f64, f64)) -> (usize, bool) {
        let id = (Self::bits(k.0), Self::bits(k.1));
        if let Some(&i) = self.index.get(&id) {
            return (i, false);
        }
        let h = Self::hash(k);
        let node = self.keys.len();
        self.keys.push(k);
        self.hashes.push(h);
        self.next.push(NIL);
        let size = node;
        let mut bc = self.buckets.len();
        if size + 1 > bc || bc == 0 {
            let pow2 = bc > 2 && bc & (bc - 1) == 0;
            let mut n = (2 * bc + usize::from(!pow2)).max(size + 1);
            if n == 1 {
                n = 2;
            } else if n & (n - 1) != 0 {
                n = Self::next_prime(n);
            }
            if n > bc {
                self.rehash(n);
            }
            bc = self.buckets.len();
        }
        let ch = Self::constrain(h, bc);
        let pn = self.buckets[ch];
        if pn == NIL {
            self.next[node] = self.head;
            self.head = node;
            self.buckets[ch] = BEFORE;
            let nx = self.next[node];
            if nx != NIL {
                let b = Self::constrain(self.hashes[nx], bc);
                self.buckets[b] = node;
            }
        } else {
            let after = self.get_next(pn);
            self.next[node] = after;
            self.set_next(pn, node);
        }
        self.index.insert(id, node);
        (node, true)
    }

    /// Nodes in iteration order.
    fn order(&self) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.keys.len());
        let mut n = self.head;
        while n != NIL {
            out.push(n);
            n = self.next[n];
        }
        out
    }
}

/// MuJoCo's `MakePolygonNormals`: the unit normal of a polygon by Newell's method ((1, 0, 0) if degenerate).
fn newell_normal(v: &[[f64; 3]], poly: &[u32]) -> [f64; 3] {
    let mut n = [0.0; 3];
    let m = poly.len();
    for j in 0..m {
        let v0 = &v[poly[j] as usize];
        let v1 = &v[poly[(j + 1) % m] as usize];
        n[0] += (v0[1] - v1[1]) * (v0[2] + v1[2]);
        n[1] += (v0[2] - v1[2]) * (v0[0] + v1[0]);
        n[2] += (v0[0] - v1[0]) * (v0[1] + v1[1]);
    }
    let nrm = dot(&n, &n).sqrt();
    if nrm < 1e-14 {
        [1.0, 0.0, 0.0]
    } else {
        [n[0] / nrm, n[1] / nrm, n[2] / nrm]
    }
}

/// The hull graph of a mesh (MuJoCo's `mesh_graph`): hull vertices in qhull's order, each with its neighbours.
#[derive(Debug, Clone, PartialEq)]
pub struct HullGraph {
    /// `vert_globalid`: mesh vertex of each hull vertex.
    pub globalid: Vec<u32>,
    /// `vert_edgeadr`: start of each hull vertex's neighbour list in [`Self::edge_localid`].
    pub edge_adr: Vec<u32>,
    /// `edge_localid`: neighbours (hull vertex ids), each list ended by -1.
    pub edge_localid: Vec<i32>,
    /// `face_globalid`: hull triangles (mesh vertices), counter-clockwise seen from outside.
    pub faces: Vec<[u32; 3]>,
}

/// A mesh as MuJoCo 4.0.1 collides it: its processed vertices, the hull graph and the polygons (module docs).
/// All coordinates in the geom frame (MuJoCo's `mesh_vert`: single precision, held here as `f64`).
#[derive(Debug, Clone, PartialEq)]
pub struct ConvexHull {
    /// Every mesh vertex (`mesh_vert`), hull or not, in the file's order (m).
    pub vert: Vec<[f64; 3]>,
    /// The hull graph (`None` for a mesh of fewer than 4 vertices; MuJoCo then searches every vertex).
    pub graph: Option<HullGraph>,
    /// `mesh_extrema`: the hull vertex (graph id) of greatest projection on each of the 27 directions of the
    /// 3×3×3 grid, seeds of the hill climb.
    pub extrema: [u32; 27],
    /// Polygons (`mesh_polyvertadr`, `mesh_polyvertnum`, `mesh_polyvert`, `mesh_polynormal`).
    pub poly_adr: Vec<u32>,
    pub poly_num: Vec<u32>,
    pub poly_vert: Vec<u32>,
    pub poly_normal: Vec<[f64; 3]>,
    /// Per mesh vertex, the polygons through it (`mesh_polymapadr`, `mesh_polymapnum`, `mesh_polymap`).
    pub map_adr: Vec<u32>,
    pub map_num: Vec<u32>,
    pub map: Vec<u32>,
}

impl ConvexHull {
    /// The collision data of a mesh, as `mjCMesh::Process` makes it: the hull, graph and polygons of the file's
    /// vertices `file` (as read, widened to double), the polygon normals of the processed vertices `processed`
    /// (double, in the geom frame), and the processed vertices rounded to single precision (MuJoCo's
    /// `mesh_vert`). `righthand`: the mesh's scale has a positive determinant (a mirror reverses every
    /// polygon). Errors are MuJoCo's (degenerate vertices), without the mesh's name.
    pub fn new(file: &[[f64; 3]], processed: &[[f64; 3]], righthand: bool) -> Result<ConvexHull, String> {
        if file.len() >= 4 {
            mujoco_degeneracy(file)?;
            let q = qhull_order(file)?;
            return ConvexHull::from_order(file, processed, righthand, q);
        }
        Ok(ConvexHull::without_graph(processed))
    }

    fn without_graph(processed: &[[f64; 3]]) -> ConvexHull {
        let nvert = processed.len();
        ConvexHull {
            vert: round_f32(processed),
            graph: None,
            extrema: [0; 27],
            poly_adr: Vec::new(),
            poly_num: Vec::new(),
            poly_vert: Vec::new(),
            poly_normal: Vec::new(),
            map_adr: vec![0; nvert],
            map_num: vec![0; nvert],
            map: Vec::new(),
        }
    }

    /// [`Self::new`] from a hull already built by [`qhull_order`] on `file`.
    pub(crate) fn from_order(
        file: &[[f64; 3]],
        processed: &[[f64; 3]],
        righthand: bool,
        q: QhullOrder,
    ) -> Result<ConvexHull, String> {
        let nvert = file.len();
        if processed.len() != nvert {
            return Err("processed and file vertices differ in number".into());
        }
        let vert = round_f32(processed);
        // graph (MakeGraph): vertex neighbours from the facets in list order
        let mut local = vec![-1i32; nvert];
        for (i, &g) in q.vertices.iter().enumerate() {
            local[g as usize] = i as i32;
        }
        let mut facets_of: Vec<Vec<usize>> = vec![Vec::new(); q.vertices.len()];
        for (fi, f) in q.facets.iter().enumerate() {
            for &v in f {
                if let Ok(l) = usize::try_from(local[v as usize]) {
                    facets_of[l].push(fi);
                }
            }
        }
        let mut edge_adr = Vec::with_capacity(q.vertices.len());
        let mut edge_localid: Vec<i32> = Vec::new();
        for (i, &g) in q.vertices.iter().enumerate() {
            edge_adr.push(edge_localid.len() as u32);
            let start = edge_localid.len();
            for &fi in &facets_of[i] {
                for &v in &q.facets[fi] {
                    if v != g {
                        let l = local[v as usize];
                        if !edge_localid[start..].contains(&l) {
                            edge_localid.push(l);
                        }
                    }
                }
            }
            edge_localid.push(-1);
        }
        let mut faces = q.faces.clone();

        // polygons (MakePolygons) from the graph's triangles, grouped by rounded normal on the file's vertices
        let mut keys = LibcxxPairMap::new();
        let mut polys: Vec<MeshPolygon> = Vec::new();
        for f in &faces {
            let Some(k) = polygon_key(&file[f[0] as usize], &file[f[1] as usize], &file[f[2] as usize], 0.01) else {
                continue;
            };
            let (node, inserted) = keys.insert(k);
            if inserted {
                polys.push(MeshPolygon::new(*f));
            } else {
                polys[node].insert(*f);
            }
        }
        let mut polygons: Vec<Vec<u32>> = keys
            .order()
            .into_iter()
            .flat_map(|node| polys[node].paths())
            .filter(|path| path.len() >= 3)
            .collect();
        if !righthand {
            for f in faces.iter_mut() {
                f.swap(1, 2);
            }
            for p in polygons.iter_mut() {
                p[1..].reverse();
            }
        }
        // polygon normals (MakePolygonNormals) on the processed vertices
        let poly_normal: Vec<[f64; 3]> = polygons.iter().map(|p| newell_normal(processed, p)).collect();
        let mut poly_adr = Vec::with_capacity(polygons.len());
        let mut poly_num = Vec::with_capacity(polygons.len());
        let mut poly_vert = Vec::new();
        let mut vert_polys: Vec<Vec<u32>> = vec![Vec::new(); nvert];
        for (i, p) in polygons.iter().enumerate() {
            poly_adr.push(poly_vert.len() as u32);
            poly_num.push(p.len() as u32);
            poly_vert.extend_from_slice(p);
            for &v in p {
                vert_polys[v as usize].push(i as u32);
            }
        }
        let mut map_adr = Vec::with_capacity(nvert);
        let mut map_num = Vec::with_capacity(nvert);
        let mut map = Vec::new();
        for vp in &vert_polys {
            map_adr.push(map.len() as u32);
            map_num.push(vp.len() as u32);
            map.extend_from_slice(vp);
        }
        // extrema: for each grid direction, the hull vertex of greatest projection (first of equals)
        let mut extrema = [0u32; 27];
        for (slot, e) in extrema.iter_mut().enumerate() {
            let d = [
                (slot / 9) as f64 - 1.0,
                ((slot / 3) % 3) as f64 - 1.0,
                (slot % 3) as f64 - 1.0,
            ];
            let mut best = f64::NEG_INFINITY;
            for (i, &g) in q.vertices.iter().enumerate() {
                let x = dot(&d, &vert[g as usize]);
                if x > best {
                    best = x;
                    *e = i as u32;
                }
            }
        }
        Ok(ConvexHull {
            vert,
            graph: Some(HullGraph {
                globalid: q.vertices,
                edge_adr,
                edge_localid,
                faces,
            }),
            extrema,
            poly_adr,
            poly_num,
            poly_vert,
            poly_normal,
            map_adr,
            map_num,
            map,
        })
    }

    /// The hull of the given vertices taken as already processed (geom frame): for tests and for meshes built
    /// in code.
    pub fn from_vertices(vertices: &[[f64; 3]]) -> Result<ConvexHull, String> {
        ConvexHull::new(vertices, vertices, true)
    }

    /// The most vertices of one polygon (MuJoCo's `npolygonmax` for this mesh).
    pub fn max_polygon_vertices(&self) -> usize {
        self.poly_num.iter().copied().max().unwrap_or(0) as usize
    }

    /// The most polygons through one vertex (MuJoCo's `nmeshdegmax` for this mesh).
    pub fn max_vertex_degree(&self) -> usize {
        self.map_num.iter().copied().max().unwrap_or(0) as usize
    }

    /// Whether the convex collider hill-climbs this mesh's graph (else it searches every vertex).
    pub fn hill_climbs(&self) -> bool {
        self.graph.is_some() && self.vert.len() >= HILLCLIMB_MIN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Signed volume of a closed triangle surface (divergence theorem).
    fn volume(p: &[[f64; 3]], faces: &[[usize; 3]]) -> f64 {
        faces
            .iter()
            .map(|f| dot(&p[f[0]], &cross(&p[f[1]], &p[f[2]])) / 6.0)
            .sum()
    }

    fn plane(p: &[[f64; 3]], v: [usize; 3]) -> ([f64; 3], f64) {
        let n = cross(&sub(&p[v[1]], &p[v[0]]), &sub(&p[v[2]], &p[v[0]]));
        let len = norm(&n);
        let n = [n[0] / len, n[1] / len, n[2] / len];
        (n, dot(&n, &p[v[0]]))
    }

    #[test]
    fn hull_of_a_cube_with_inner_and_duplicate_points() {
        let mut p = Vec::new();
        for i in 0..8 {
            p.push([(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64]);
        }
        p.push([0.5, 0.5, 0.5]);
        p.push([1.0, 1.0, 1.0]);
        p.push([0.5, 0.5, 1.0]); // on a face
        let f = convex_hull(&p).unwrap();
        assert!((volume(&p, &f) - 1.0).abs() < 1e-14, "{}", volume(&p, &f));
        // every edge is shared by exactly two faces, in opposite directions
        let mut e: Vec<(usize, usize)> = f
            .iter()
            .flat_map(|v| [(v[0], v[1]), (v[1], v[2]), (v[2], v[0])])
            .collect();
        e.sort_unstable();
        assert!(e.windows(2).all(|w| w[0] != w[1]));
        for &(a, b) in &e {
            assert!(e.binary_search(&(b, a)).is_ok());
        }
        assert!(f.iter().all(|v| !v.contains(&8)));
    }

    #[test]
    fn hull_of_points_on_a_sphere() {
        // a deterministic spiral of points on the unit sphere
        let n = 2000;
        let p: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let t = i as f64 * 2.399_963_229_728_653;
                [r * t.cos(), r * t.sin(), z]
            })
            .collect();
        let f = convex_hull(&p).unwrap();
        let v = volume(&p, &f);
        assert!(v > 4.15 && v < 4.0 * std::f64::consts::PI / 3.0, "{v}");
        assert_eq!(f.len(), 2 * n - 4);
        // every point lies inside or on every face plane
        for t in &f {
            let (nrm, off) = plane(&p, *t);
            assert!(p.iter().all(|x| dot(&nrm, x) - off < 1e-12));
        }
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let line: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        assert!(convex_hull(&line).unwrap_err().contains("collinear"));
        let same = vec![[1.0, 2.0, 3.0]; 6];
        assert!(convex_hull(&same).unwrap_err().contains("collinear"));
        assert!(mujoco_degeneracy(&same).unwrap_err().contains("colocated"));
        let flat = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.3, 0.2, 0.0],
        ];
        assert!(convex_hull(&flat).unwrap_err().contains("coplanar"));
        assert!(mujoco_degeneracy(&flat).unwrap_err().contains("coplanar"));
        assert!(mujoco_degeneracy(&line).unwrap_err().contains("collinear"));
        assert!(convex_hull(&flat[..3]).unwrap_err().contains("at least 4"));
        let bad = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, f64::NAN]];
        assert!(convex_hull(&bad).is_err());
    }

    /// MuJoCo 4.0.1's graph and polygons of a 14-point convex mesh (points on an ellipsoid, printed by MuJoCo
    /// from `mesh_graph`, `mesh_polyvert`): the same hull vertex order, triangles and polygon starts.
    #[test]
    fn a_general_position_mesh_gets_mujocos_graph_and_polygons() {
        let p = general_position_points();
        let h = ConvexHull::from_vertices(&p).unwrap();
        let g = h.graph.as_ref().unwrap();
        assert_eq!(g.globalid, vec![7, 1, 6, 3, 9, 10, 8, 11, 0, 12, 13, 2, 5, 4]);
        let faces: Vec<[u32; 3]> = vec![
            [4, 7, 3],
            [7, 4, 5],
            [7, 11, 3],
            [7, 5, 8],
            [11, 7, 8],
            [1, 4, 0],
            [10, 1, 0],
            [4, 1, 2],
            [5, 13, 8],
            [13, 10, 8],
            [1, 13, 2],
            [13, 1, 10],
            [11, 6, 3],
            [6, 11, 0],
            [6, 4, 3],
            [4, 6, 0],
            [10, 9, 8],
            [9, 11, 8],
            [9, 10, 0],
            [11, 9, 0],
            [13, 12, 2],
            [12, 13, 5],
            [12, 4, 2],
            [4, 12, 5],
        ];
        assert_eq!(g.faces, faces);
        assert_eq!(g.edge_adr, vec![0, 6, 12, 17, 22, 27, 33, 40, 47, 54, 59, 66, 71, 77]);
        let polys: Vec<Vec<u32>> = (0..h.poly_adr.len())
            .map(|i| {
                let a = h.poly_adr[i] as usize;
                h.poly_vert[a..a + h.poly_num[i] as usize].to_vec()
            })
            .collect();
        let want: Vec<Vec<u32>> = [
            [4, 12, 5],
            [12, 13, 5],
            [7, 4, 5],
            [11, 9, 0],
            [12, 4, 2],
            [4, 6, 0],
            [9, 11, 8],
            [9, 10, 0],
            [11, 6, 3],
            [6, 4, 3],
            [5, 13, 8],
            [13, 12, 2],
            [6, 11, 0],
            [1, 13, 2],
            [10, 9, 8],
            [13, 1, 10],
            [13, 10, 8],
            [10, 1, 0],
            [1, 4, 0],
            [4, 7, 3],
            [11, 7, 8],
            [7, 5, 8],
            [7, 11, 3],
            [4, 1, 2],
        ]
        .iter()
        .map(|p| p.to_vec())
        .collect();
        assert_eq!(polys, want);
        assert_eq!((h.max_polygon_vertices(), h.max_vertex_degree()), (3, 8));
    }

    /// The vertices of `tests/data/contact_meshes/convex14.obj` (single precision, as read).
    pub(crate) fn general_position_points() -> Vec<[f64; 3]> {
        include_str!("../../../../../tests/data/contact_meshes/convex14.obj")
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let v: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
                [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])]
            })
            .collect()
    }
}
