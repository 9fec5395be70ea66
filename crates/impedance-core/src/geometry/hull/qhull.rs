//! qhull 2020.2's quickhull for MuJoCo's options (`qhull Qt`, 3-d), for hulls that qhull builds without
//! merging a single facet: its precision thresholds, its partitioning of points (outside sets, the coplanar
//! sets it keeps for near-inside points, `qh.max_outside`), its searches and its list orders, so that the
//! hull is qhull's to the bit (libqhull_r.c, geom_r.c, poly_r.c, poly2_r.c, merge_r.c `qh_checkzero`).
//!
//! [`build`] returns `None` as soon as qhull would merge facets — a point coplanar with a horizon facet
//! (`qh_findhorizon` marks it `coplanarhorizon`, and `qh_premerge` merges the new facet into it), a new cone
//! that `qh_checkzero` does not find clearly convex and in which `qh_getmergeset_initial`'s centrum tests
//! (`qh_test_centrum_merge`) find a pair to merge, or a flipped new facet — since merging is not ported yet;
//! the caller then builds the hull its own (tolerance ε) way.
//!
//! Differences from the ε builder of the parent module, each qhull's:
//! - a facet is visible beyond `qh.MINvisible`, a point is outside beyond `qh.MINoutside`, `qh_findbestnew`
//!   stops at `qh_DISToutside` and `qh_findbesthorizon` searches `qh_SEARCHdist` below the best facet;
//! - `qh_partitionall` keeps points closer than `qh_DISToutside` for `qh_partitionpoint`;
//! - a point that qhull's directed search finds inside the hull is dropped even if it is above a facet
//!   elsewhere (qhull loses it, and so MuJoCo's hull does not contain it);
//! - near-inside points (within `qh.NEARinside`, kept since qhull merges) go to coplanar sets, raise
//!   `qh.max_outside`, and are partitioned again when their facet becomes visible (`qh_partitioncoplanar`);
//! - a facet that gets its first outside point while partitioning moves to the end of the facet list, after
//!   `qh.facet_next` (`qh_partitionpoint`).
//!
//! Bounded: each step makes one point a vertex, the searches visit each facet at most once per call, and the
//! repartitioning of a coplanar point (`qh_partitioncoplanar` → `qh_partitionpoint`) happens at most once per
//! call.

use std::collections::HashMap;

use super::plane::{Plane, distplane, setfacetplane};
use super::precision::Precision;
use super::{NIL, QhullOrder};

/// user_r.h `qh_RATIOcoplanaroutside`.
const RATIO_COPLANAROUTSIDE: f64 = 30.0;

/// A simplicial facet (qhull's `facetT` for a triangle).
struct Facet {
    /// `facet->vertices`: point indices in decreasing vertex id.
    v: [u32; 3],
    /// The same points counter-clockwise seen from outside.
    ccw: [u32; 3],
    plane: Plane,
    /// `facet->neighbors`: neighbour `i` is opposite `v[i]`.
    nb: [usize; 3],
    /// `facet->outsideset` (furthest last) and `facet->furthestdist`.
    outside: Vec<u32>,
    furthest: f64,
    /// `facet->coplanarset` (furthest last).
    coplanar: Vec<u32>,
    alive: bool,
    visible: bool,
    /// `facet->newfacet`.
    new: bool,
    visit: u64,
    /// `facet->f.replace`.
    replace: usize,
    next: usize,
    prev: usize,
}

struct Qhull<'a> {
    p: &'a [[f64; 3]],
    prec: Precision,
    interior: [f64; 3],
    f: Vec<Facet>,
    head: usize,
    tail: usize,
    /// `qh.facet_next`.
    facet_next: usize,
    /// `qh.newfacet_list` (NIL: none).
    newfacet_list: usize,
    /// Vertex ids (u32::MAX: not a vertex) and the vertex list.
    vid: Vec<u32>,
    vnext: Vec<usize>,
    vprev: Vec<usize>,
    vflag: Vec<bool>,
    vcount: Vec<u32>,
    vhead: usize,
    vtail: usize,
    next_id: u32,
    /// `qh.visit_id`.
    stamp: u64,
    /// `qh.max_outside`, `qh.MAXoutside`.
    max_outside: f64,
    max_outside_target: f64,
    /// `qh.findbestnew`, `qh.findbest_notsharp`.
    findbestnew: bool,
    notsharp: bool,
    /// A coplanar point is being partitioned again as an outside point (qhull's `qh.repart_facetid`).
    repartitioning: bool,
}

/// Why qhull would leave the merge-free path.
struct NeedsMerge;

impl<'a> Qhull<'a> {
    fn dist(&self, f: usize, q: u32) -> f64 {
        distplane(&self.p[q as usize], &self.f[f].plane)
    }

    /// user_r.h `qh_DISToutside` (no merges: `qh_USEfindbestnew` is false).
    fn dist_outside(&self) -> f64 {
        (2.0 * self.prec.min_outside).max(self.max_outside)
    }

    /// user_r.h `qh_SEARCHdist` (no merges).
    fn search_dist(&self) -> f64 {
        self.max_outside + 2.0 * self.prec.dist_round + self.prec.min_visible.max(self.prec.max_coplanar)
    }

    /// qhull's `qh_removefacet`.
    fn facet_remove(&mut self, f: usize) {
        if self.facet_next == f {
            self.facet_next = self.f[f].next;
        }
        if self.newfacet_list == f {
            self.newfacet_list = self.f[f].next;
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

    /// qhull's `qh_appendfacet`.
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

    /// qhull's `qh_removevertex`.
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

    /// qhull's `qh_appendvertex`.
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

    /// qhull's `qh_newfacet` + `qh_setfacetplane` for the triangle `ccw` (counter-clockwise from outside).
    fn new_facet(&mut self, ccw: [u32; 3]) -> usize {
        let mut v = ccw;
        v.sort_by(|a, b| self.vid[*b as usize].cmp(&self.vid[*a as usize]));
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
            furthest: 0.0,
            coplanar: Vec::new(),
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

    /// qhull's `qh_checkflipped` (all errors): the interior point is not clearly below the facet.
    fn flipped(&self, f: usize) -> bool {
        distplane(&self.interior, &self.f[f].plane) > -self.prec.dist_round
    }

    /// qhull's `qh_findbesthorizon` (not `qh_IScheckmax`): coplanar and better facets around `start`.
    fn findbesthorizon(&mut self, q: u32, start: usize, bestdist: &mut f64) -> usize {
        self.stamp += 1;
        let stamp = self.stamp;
        let searchdist = self.search_dist();
        let mut minsearch = *bestdist - searchdist;
        let mut best = start;
        // qh.coplanarfacetset, used as a stack
        let mut coplanarset: Vec<usize> = Vec::new();
        self.f[start].visit = stamp;
        let mut facet = start;
        let mut nextfacet = NIL;
        loop {
            for k in 0..3 {
                let nb = self.f[facet].nb[k];
                if nb == NIL || self.f[nb].visit == stamp {
                    continue;
                }
                self.f[nb].visit = stamp;
                let d = self.dist(nb, q);
                if d > *bestdist {
                    minsearch = d - searchdist;
                    if d > *bestdist + searchdist {
                        coplanarset.clear();
                    }
                    best = nb;
                    *bestdist = d;
                } else if d < minsearch {
                    continue;
                }
                if nextfacet != NIL {
                    coplanarset.push(nextfacet);
                }
                nextfacet = nb;
            }
            facet = nextfacet;
            if facet != NIL {
                nextfacet = NIL;
            } else if let Some(f) = coplanarset.pop() {
                facet = f;
            } else {
                break;
            }
        }
        best
    }

    /// qhull's `qh_findbestnew`: the new facets from `start` to the end of the list, then from the first new
    /// facet to `start`; then `qh_findbesthorizon`. Returns the facet, its distance and `isoutside`.
    fn findbestnew(&mut self, q: u32, start: usize, bestoutside: bool) -> (usize, f64, bool) {
        self.stamp += 1;
        let stamp = self.stamp;
        let distoutside = self.dist_outside();
        let mut bestdist = -f64::MAX / 2.0;
        let mut best = NIL;
        let mut f = start;
        for pass in 0..2 {
            if pass == 1 {
                f = self.newfacet_list;
            }
            while f != NIL {
                if pass == 1 && f == start {
                    break;
                }
                self.f[f].visit = stamp;
                let d = self.dist(f, q);
                if d > bestdist {
                    best = f;
                    if !bestoutside && d >= distoutside {
                        return (f, d, true);
                    }
                    bestdist = d;
                }
                f = self.f[f].next;
            }
        }
        let from = if best == NIL { start } else { best };
        let best = self.findbesthorizon(q, from, &mut bestdist);
        (best, bestdist, bestdist >= self.prec.min_outside)
    }

    /// qhull's `qh_sharpnewfacets`: the new facets' normals are not all in one orthant.
    fn sharpnewfacets(&self) -> bool {
        let mut f = self.newfacet_list;
        let mut quadrant = [false; 3];
        let mut first = true;
        while f != NIL {
            let n = self.f[f].plane.normal;
            if first {
                quadrant = [n[0] > 0.0, n[1] > 0.0, n[2] > 0.0];
                first = false;
            } else if (0..3).any(|k| quadrant[k] != (n[k] > 0.0)) {
                return true;
            }
            f = self.f[f].next;
        }
        false
    }

    /// qhull's `qh_findbest` (no upper Delaunay, no flipped facets): the directed search from `start` (over
    /// new facets only if `isnewfacets`), the switch to `qh_findbestnew` for sharp new facets, then
    /// `qh_findbesthorizon`. Returns the facet, its distance and `isoutside`.
    fn findbest(&mut self, q: u32, start: usize, bestoutside: bool, isnewfacets: bool) -> (usize, f64, bool) {
        self.stamp += 1;
        let stamp = self.stamp;
        let d = self.dist(start, q);
        if !bestoutside && d >= self.prec.min_outside {
            return (start, d, true);
        }
        let (mut best, mut bestdist) = (start, d);
        self.f[start].visit = stamp;
        let mut facet = start;
        loop {
            let mut moved = NIL;
            for k in 0..3 {
                let nb = self.f[facet].nb[k];
                if nb == NIL || (isnewfacets && !self.f[nb].new) || self.f[nb].visit == stamp {
                    continue;
                }
                self.f[nb].visit = stamp;
                let dn = self.dist(nb, q);
                if dn > bestdist {
                    if !bestoutside && dn >= self.prec.min_outside {
                        return (nb, dn, true);
                    }
                    best = nb;
                    bestdist = dn;
                    moved = nb;
                    break;
                }
            }
            if moved == NIL {
                break;
            }
            facet = moved;
        }
        if isnewfacets && !self.notsharp && bestdist < -self.prec.dist_round {
            if self.sharpnewfacets() {
                self.findbestnew = true;
                return self.findbestnew(q, best, bestoutside);
            }
            self.notsharp = true;
        }
        let best = self.findbesthorizon(q, best, &mut bestdist);
        (best, bestdist, bestdist >= self.prec.min_outside)
    }

    /// qhull's `qh_partitionpoint`: outside set, coplanar set, or dropped.
    fn partitionpoint(&mut self, q: u32, start: usize) {
        let (best, bestdist, isoutside) = if self.findbestnew {
            self.findbestnew(q, start, false)
        } else {
            self.findbest(q, start, false, true)
        };
        if isoutside {
            let mut isnewoutside = false;
            let fc = &mut self.f[best];
            if fc.outside.is_empty() {
                fc.outside.push(q);
                fc.furthest = bestdist;
                isnewoutside = true;
            } else if fc.furthest < bestdist {
                fc.outside.push(q);
                fc.furthest = bestdist;
            } else {
                let at = fc.outside.len() - 1;
                fc.outside.insert(at, q);
            }
            if isnewoutside && self.facet_next != best {
                if self.f[best].new {
                    if self.facet_next != NIL && self.f[self.facet_next].new {
                        self.facet_next = self.newfacet_list;
                    }
                } else {
                    self.facet_remove(best);
                    self.facet_append(best);
                    if self.newfacet_list != NIL {
                        self.f[best].new = true;
                    }
                }
            }
        } else if bestdist >= -self.prec.max_coplanar || bestdist >= -self.prec.near_inside {
            // qh.KEEPnearinside (merging): coplanar and near-inside points are kept
            self.partitioncoplanar(q, best, Some(bestdist), self.findbestnew);
        }
    }

    /// qhull's `qh_partitioncoplanar` with `qh.KEEPnearinside`: `dist` known (from `qh_partitionpoint`) or
    /// searched for from `facet`.
    fn partitioncoplanar(&mut self, q: u32, facet: usize, dist: Option<f64>, allnew: bool) {
        let (best, bestdist) = match dist {
            Some(d) => (facet, d),
            None => {
                let (best, bestdist, _) = if allnew {
                    self.findbestnew(q, facet, true)
                } else {
                    self.findbest(q, facet, true, false)
                };
                if bestdist < -self.prec.near_inside {
                    return;
                }
                (best, bestdist)
            }
        };
        if bestdist > self.max_outside {
            let mut repartition = false;
            if dist.is_none() && facet != best {
                let (a, b) = (&self.f[facet].plane.normal, &self.f[best].plane.normal);
                let angle = 0.0 + a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                if angle < 0.0 {
                    repartition = true;
                }
            }
            if !repartition && bestdist > self.max_outside_target * RATIO_COPLANAROUTSIDE {
                repartition = true;
            }
            if repartition && !self.repartitioning {
                // (qhull errors out, QH6332, where this would recurse again)
                self.repartitioning = true;
                let old = self.findbestnew;
                self.findbestnew = false;
                // qh_partitionpoint from the best facet: the point is then outside (or coplanar with dist known)
                self.partitionpoint(q, best);
                self.findbestnew = old;
                self.repartitioning = false;
                return;
            }
            self.max_outside = bestdist;
        }
        let oldfurthest = self.f[best].coplanar.last().copied();
        let append = match oldfurthest {
            None => true,
            Some(o) => self.dist(best, o) < bestdist,
        };
        let set = &mut self.f[best].coplanar;
        if append || set.is_empty() {
            set.push(q);
        } else {
            let at = set.len() - 1;
            set.insert(at, q);
        }
    }

    /// qhull's `qh_checkzero` for the new facets (not `testall`), after its test for flipped new facets
    /// (`LABELproblem`, see [`Self::flipped`]): each new facet is clearly convex with its neighbours.
    fn checkzero(&self, new_facets: &[usize]) -> bool {
        let twice = -2.0 * self.prec.dist_round;
        for &f in new_facets {
            let fc = &self.f[f];
            for i in 1..3 {
                let nb = fc.nb[i];
                if self.dist(nb, fc.v[i]) >= twice {
                    return false;
                }
            }
            let horizon = fc.nb[0];
            let opposite = self.f[horizon].v.iter().find(|&&w| w != fc.v[1] && w != fc.v[2]);
            if opposite.is_some_and(|&opp| self.dist(f, opp) >= twice) {
                return false;
            }
        }
        true
    }

    /// qhull's `qh_detmaxoutside`: `qh.MAXoutside`, the target of qhull's ratio tests of distances.
    fn detmaxoutside(&mut self) {
        self.max_outside_target = self
            .max_outside
            .max(self.prec.one_merge + self.prec.dist_round)
            .max(self.prec.min_outside);
    }

    /// qhull's `qh_getcentrum` of a simplicial facet: its vertices' mean (`qh_getcenter`, summed in vertex
    /// order) projected onto its hyperplane (`qh_projectpoint`).
    fn getcentrum(&self, f: usize) -> [f64; 3] {
        let fc = &self.f[f];
        let mut center = [0.0; 3];
        for (k, c) in center.iter_mut().enumerate() {
            *c = fc.v.iter().fold(0.0, |sum, &q| sum + self.p[q as usize][k]) / 3.0;
        }
        let dist = distplane(&center, &fc.plane);
        let n = &fc.plane.normal;
        [
            center[0] - dist * n[0],
            center[1] - dist * n[1],
            center[2] - dist * n[2],
        ]
    }

    /// qhull's `qh_test_centrum_merge` (no angle test): whether facet `f` and its neighbour `nb` would be
    /// merged, each one's centrum not clearly below the other's hyperplane (`qh.centrum_radius`, the
    /// pre-merge centrum).
    fn test_centrum_merge(&self, f: usize, nb: usize) -> bool {
        let radius = self.prec.premerge_centrum;
        let dist = distplane(&self.getcentrum(f), &self.f[nb].plane);
        let dist2 = distplane(&self.getcentrum(nb), &self.f[f].plane);
        let isconcave = dist > radius || dist2 > radius;
        let iscoplanar = dist >= -radius || dist2 >= -radius;
        isconcave || iscoplanar
    }

    /// qhull's `qh_getmergeset_initial` over the new facets (in list order, each pair once, a horizon facet
    /// once per new facet): whether any pair would be merged (`qh_test_appendmerge`).
    fn getmergeset_initial(&mut self, new_facets: &[usize]) -> bool {
        self.stamp += 1;
        let stamp = self.stamp;
        for &f in new_facets {
            self.f[f].visit = stamp;
            for k in 0..3 {
                let nb = self.f[f].nb[k];
                if self.f[nb].visit != stamp && self.test_centrum_merge(f, nb) {
                    return true;
                }
            }
        }
        false
    }

    /// qhull's `qh_addpoint` of `apex`, the furthest point of facet `start`, without merging.
    fn addpoint(&mut self, apex: u32, start: usize) -> Result<(), NeedsMerge> {
        self.detmaxoutside();
        // qh_findhorizon
        self.stamp += 1;
        let stamp = self.stamp;
        let mut vis = vec![start];
        self.facet_remove(start);
        self.facet_append(start);
        self.f[start].visible = true;
        self.f[start].replace = NIL;
        let mut i = 0;
        while i < vis.len() {
            let v = vis[i];
            self.f[v].visit = stamp;
            for k in 0..3 {
                let nb = self.f[v].nb[k];
                if nb == NIL || self.f[nb].visit == stamp {
                    continue;
                }
                self.f[nb].visit = stamp;
                let d = self.dist(nb, apex);
                if d > self.prec.min_visible {
                    self.facet_remove(nb);
                    self.facet_append(nb);
                    self.f[nb].visible = true;
                    self.f[nb].replace = NIL;
                    vis.push(nb);
                } else if d >= -self.prec.max_coplanar {
                    // a coplanar horizon facet: qh_premerge merges the new facet into it
                    return Err(NeedsMerge);
                }
            }
            i += 1;
        }
        // qh_makenewfacets (qh_makenew_simplicial): one new facet per horizon ridge
        self.vid[apex as usize] = self.next_id;
        self.next_id += 1;
        self.vertex_append(apex as usize);
        let mut flagged = vec![apex as usize];
        self.newfacet_list = NIL;
        let mut new_facets = Vec::new();
        for &v in &vis {
            for k in 0..3 {
                let nb = self.f[v].nb[k];
                if nb == NIL || self.f[nb].visible {
                    continue;
                }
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
                if self.newfacet_list == NIL {
                    self.newfacet_list = nf;
                }
                self.f[nf].nb[0] = nb;
                if let Some(s) = (0..3).find(|&s| self.f[nb].nb[s] == v) {
                    self.f[nb].nb[s] = nf;
                }
                self.f[v].replace = nf;
                new_facets.push(nf);
            }
        }
        // qh_matchnewfacets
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
        if !open.is_empty() || new_facets.is_empty() {
            // unmatched ridges (qhull's duplicate ridges are merged)
            return Err(NeedsMerge);
        }
        // qh_premerge: qh_checkzero's problems (a flipped new facet: qh_flippedmerges merges it); nothing
        // to merge when it finds the new facets clearly convex, else qh_getmergeset_initial's tests decide
        if new_facets.iter().any(|&f| self.flipped(f)) {
            return Err(NeedsMerge);
        }
        if !self.checkzero(&new_facets) && self.getmergeset_initial(&new_facets) {
            return Err(NeedsMerge);
        }
        // qh_update_vertexneighbors_cone: the visible facets' vertices in no new facet are deleted (in
        // visible-list order, each facet's vertices in order), their points partitioned as coplanar
        let mut deleted: Vec<u32> = Vec::new();
        for &v in &vis {
            for q in self.f[v].v {
                if !self.vflag[q as usize] && !deleted.contains(&q) {
                    deleted.push(q);
                }
            }
        }
        // qh_partitionvisible
        self.findbestnew = false;
        self.notsharp = false;
        for &v in &vis {
            if self.f[v].outside.is_empty() && self.f[v].coplanar.is_empty() {
                continue;
            }
            let mut s = self.f[v].replace;
            if s == NIL {
                s = self.newfacet_list;
            }
            let pts = std::mem::take(&mut self.f[v].outside);
            for q in pts {
                self.partitionpoint(q, s);
            }
            let pts = std::mem::take(&mut self.f[v].coplanar);
            for q in pts {
                self.partitioncoplanar(q, s, None, self.findbestnew);
            }
        }
        if let Some(first) = (self.newfacet_list != NIL).then_some(self.newfacet_list) {
            for q in deleted {
                self.partitioncoplanar(q, first, None, true);
            }
        }
        self.findbestnew = false;
        self.notsharp = false;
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
        // qh_resetlists: new facets (and facets moved behind them) are no longer new
        let mut f = self.newfacet_list;
        while f != NIL {
            self.f[f].new = false;
            f = self.f[f].next;
        }
        self.newfacet_list = NIL;
        Ok(())
    }
}

/// qhull's hull of `points` from the initial `simplex` (qh_maxsimplex's points, in order) without merging,
/// or `None` where qhull would merge facets (module docs).
pub(crate) fn build(points: &[[f64; 3]], simplex: &[usize], prec: Precision) -> Option<QhullOrder> {
    let n = points.len();
    if simplex.len() != 4 {
        return None;
    }
    let mut b = Qhull {
        p: points,
        prec,
        interior: [0.0; 3],
        f: Vec::new(),
        head: NIL,
        tail: NIL,
        facet_next: NIL,
        newfacet_list: NIL,
        vid: vec![u32::MAX; n],
        vnext: vec![NIL; n],
        vprev: vec![NIL; n],
        vflag: vec![false; n],
        vcount: vec![0; n],
        vhead: NIL,
        vtail: NIL,
        next_id: 4,
        stamp: 0,
        max_outside: 0.0,
        max_outside_target: 0.0,
        findbestnew: false,
        notsharp: false,
        repartitioning: false,
    };
    // qh_detroundoff ends with qh_detmaxoutside
    b.detmaxoutside();
    for (id, &s) in simplex.iter().enumerate() {
        b.vid[s] = id as u32;
    }
    // qh_initialvertices: descending ids; qh_createsimplex: facet i omits vertex i
    let desc = [simplex[3], simplex[2], simplex[1], simplex[0]];
    for &s in &desc {
        b.vertex_append(s);
    }
    // qh_initialhull: qh.interior_point (qh_getcenter)
    for (k, c) in b.interior.iter_mut().enumerate() {
        *c = desc.iter().fold(0.0, |sum, &s| sum + points[s][k]) / 4.0;
    }
    for omit in 0..4 {
        let tri: Vec<u32> = (0..4).filter(|&j| j != omit).map(|j| desc[j] as u32).collect();
        let (a, bb, c) = (tri[0], tri[1], tri[2]);
        let (pa, pb, pc) = (&points[a as usize], &points[bb as usize], &points[c as usize]);
        let e1 = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
        let e2 = [pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]];
        let nrm = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        let out = (0..3).map(|k| nrm[k] * (pa[k] - b.interior[k])).sum::<f64>();
        let ccw = if out > 0.0 { [a, bb, c] } else { [a, c, bb] };
        let f = b.new_facet(ccw);
        b.facet_append(f);
    }
    for fi in 0..4 {
        let v = b.f[fi].v;
        for (k, &vk) in v.iter().enumerate() {
            b.f[fi].nb[k] = desc.iter().position(|&d| d as u32 == vk)?;
        }
        // qh_initialhull's orientation check: the interior point must be clearly below every facet
        if distplane(&b.interior, &b.f[fi].plane) > b.prec.dist_round {
            return None;
        }
    }
    for f in b.vflag.iter_mut() {
        *f = false;
    }
    b.facet_next = b.head;

    // qh_partitionall
    let distoutside = b.dist_outside();
    let mut pointset: Vec<u32> = (0..n as u32).filter(|&q| !simplex.contains(&(q as usize))).collect();
    let mut f = b.head;
    while f != NIL {
        let mut best: Option<(u32, f64)> = None;
        let mut keep = Vec::with_capacity(pointset.len());
        for &q in &pointset {
            let d = b.dist(f, q);
            if d < distoutside {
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
    b.findbestnew = true;
    for q in pointset {
        let h = b.head;
        b.partitionpoint(q, h);
    }
    b.findbestnew = false;
    // qh_initbuild: qh.facet_next, qh_furthestnext (the facet with the furthest point first)
    b.facet_next = b.head;
    let mut best = NIL;
    let mut bestd = -f64::MAX;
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

    // qh_buildhull / qh_nextfurthest: at most one step per point
    for _ in 0..n {
        let mut f = b.facet_next;
        while f != NIL && b.f[f].outside.is_empty() {
            f = b.f[f].next;
            b.facet_next = f;
        }
        if f == NIL {
            break;
        }
        let apex = b.f[f].outside.pop()?;
        if b.addpoint(apex, f).is_err() {
            return None;
        }
    }
    // every outside point processed (qhull's QH6167 otherwise)
    let mut f = b.head;
    while f != NIL {
        if !b.f[f].outside.is_empty() {
            return None;
        }
        f = b.f[f].next;
    }

    let mut facets = Vec::new();
    let mut faces = Vec::new();
    let mut f = b.head;
    while f != NIL {
        let fc = &b.f[f];
        let v = fc.v;
        facets.push(v);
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
    Some(QhullOrder {
        facets,
        faces,
        vertices,
    })
}

#[cfg(test)]
mod tests {
    use super::super::{epsilon_order, initial_simplex, tests::general_position_points};
    use super::*;

    fn exact(points: &[[f64; 3]]) -> Option<QhullOrder> {
        let (simplex, prec, _) = initial_simplex(points).expect("a 3-d hull");
        build(points, &simplex, prec)
    }

    /// In general position qhull merges nothing, and its hull is the ε build's (which is MuJoCo's there).
    #[test]
    fn general_position_needs_no_merge_and_agrees_with_the_epsilon_build() {
        let p = general_position_points();
        let q = exact(&p).expect("no merge in general position");
        let (simplex, prec, eps) = initial_simplex(&p).unwrap();
        let e = epsilon_order(&p, &simplex, prec, eps).unwrap();
        assert_eq!(q.facets, e.facets);
        assert_eq!(q.faces, e.faces);
        assert_eq!(q.vertices, e.vertices);
    }

    /// Points on a sphere, with near-inside points just below the surface (qhull keeps those in coplanar
    /// sets): no merge, and every hull vertex is a sphere point.
    #[test]
    fn near_inside_points_are_not_vertices() {
        let n = 400;
        let mut p: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let t = i as f64 * 2.399_963_229_728_653;
                [r * t.cos(), r * t.sin(), z]
            })
            .collect();
        let inner: Vec<[f64; 3]> = p.iter().step_by(7).map(|v| v.map(|c| c * (1.0 - 1e-15))).collect();
        p.extend(inner);
        let q = exact(&p).expect("no merge on a sphere");
        assert_eq!(q.vertices.len(), n);
        assert!(q.vertices.iter().all(|&v| (v as usize) < n));
        assert_eq!(q.facets.len(), 2 * n - 4);
    }

    /// Awkward inputs — grids (coplanar and collinear points, duplicates), near-duplicate clusters, noisy
    /// spheres, far-off offsets — never panic; every hull is a closed triangulated sphere (each directed edge
    /// once, its reverse once, F = 2V - 4).
    #[test]
    fn awkward_inputs_give_closed_hulls() {
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut rnd = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..300 {
            let n = 4 + (rnd() * 60.0) as usize;
            let offset = if case % 5 == 0 { 1e6 } else { 0.0 };
            let p: Vec<[f64; 3]> = (0..n)
                .map(|i| {
                    let q = match case % 4 {
                        0 => [rnd(), rnd(), rnd()],
                        1 => [(rnd() * 3.0).floor(), (rnd() * 3.0).floor(), (rnd() * 3.0).floor()],
                        2 => {
                            let c = [(i % 5) as f64, ((i / 5) % 3) as f64, 0.5];
                            [c[0] + 1e-12 * rnd(), c[1] + 1e-12 * rnd(), c[2] + rnd() * 1e-9]
                        }
                        _ => {
                            let (z, t) = (2.0 * rnd() - 1.0, std::f64::consts::TAU * rnd());
                            let r = (1.0 - z * z).sqrt() * (1.0 + 1e-14 * rnd());
                            [r * t.cos(), r * t.sin(), z]
                        }
                    };
                    [q[0] + offset, q[1] + offset, q[2]]
                })
                .collect();
            let Ok(h) = super::super::qhull_order(&p) else { continue };
            let mut edges = std::collections::HashSet::new();
            for f in &h.faces {
                for k in 0..3 {
                    assert!(edges.insert((f[k], f[(k + 1) % 3])), "case {case}: edge twice");
                }
            }
            for &(a, b) in &edges {
                assert!(edges.contains(&(b, a)), "case {case}: open edge");
            }
            assert_eq!(h.faces.len(), 2 * h.vertices.len() - 4, "case {case}");
            let mut used: Vec<u32> = h.faces.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            let mut listed = h.vertices.clone();
            listed.sort_unstable();
            assert_eq!(used, listed, "case {case}: vertex list");
        }
    }

    /// A cube's face centres are coplanar with its faces: qhull merges, so the merge-free build declines and
    /// the hull comes from the ε build.
    #[test]
    fn coplanar_faces_need_merging() {
        let mut p = Vec::new();
        for x in [0.0, 1.0] {
            for y in [0.0, 1.0] {
                for z in [0.0, 1.0] {
                    p.push([x, y, z]);
                }
            }
        }
        p.extend([[0.5, 0.5, 0.0], [0.5, 0.5, 1.0], [0.5, 0.0, 0.5], [0.0, 0.5, 0.5]]);
        assert!(exact(&p).is_none());
        assert_eq!(super::super::qhull_order(&p).unwrap().vertices.len(), 8);
    }
}
