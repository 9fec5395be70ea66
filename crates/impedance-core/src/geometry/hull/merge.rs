//! qhull 2020.2's facet merging (`merge_r.c`), being ported for MuJoCo's options (`qhull Qt`, 3-d) on
//! qhull's general facets: a facet's vertices, neighbours and ridges are qhull sets ([`QSet`]) so that their
//! orders — which decide the order of qhull's merges, vertex renames and `qh_triangulate`'s triangles — are
//! qhull's.
//!
//! Ported so far: the facet, ridge and vertex records, the vertex list (`qh_appendvertex`,
//! `qh_removevertex`, `qh_newvertices`, `qh.newvertex_list`), `qh_makeridges` (the explicit ridges a
//! simplicial facet gets before its first merge), `qh_addfacetvertex`, `qh_delridge`, `qh_delridge_merge`,
//! `qh_mergevertex_del` and `qh_mergesimplex` (the merge of a simplicial facet into a neighbour, which is how
//! qhull merges a new facet into a coplanar horizon facet); for merges of non-simplicial facets,
//! `qh_mergeneighbors`, `qh_mergeridges`, `qh_mergevertices` and `qh_mergevertex_neighbors`; for
//! `qh_reducevertices`, `qh_vertexridges` (with `qh_vertexridges_facet`). Not used by the merge-free build
//! ([`super::qhull`]) yet; no vertex merges are ported, so `qh.vertex_mergeset` is always empty.

use super::NIL;
use super::set::{QSet, SetError};

/// qhull's `qh_MERGEridge`: the neighbour slot of a duplicated ridge (`qh_matchdupridge`).
pub(crate) const MERGE_RIDGE: usize = usize::MAX - 1;

/// A qhull `facetT` in 3-d (the fields the merge path reads).
#[derive(Clone, Debug, Default)]
pub(crate) struct GFacet {
    /// `facet->id`.
    pub(crate) id: u32,
    /// `facet->vertices`: vertex indices, sorted by decreasing vertex id.
    pub(crate) vertices: QSet<usize>,
    /// `facet->neighbors`: facet indices (or [`MERGE_RIDGE`]); for a simplicial facet neighbour `i` is
    /// opposite `vertices[i]`.
    pub(crate) neighbors: QSet<usize>,
    /// `facet->ridges`: ridge indices (empty while the facet is simplicial and has none).
    pub(crate) ridges: QSet<usize>,
    /// `facet->toporient`, `facet->simplicial`, `facet->tested`, `facet->seen`.
    pub(crate) toporient: bool,
    pub(crate) simplicial: bool,
    pub(crate) tested: bool,
    pub(crate) seen: bool,
    /// `facet->newfacet`, `facet->dupridge`, `facet->visitid`.
    pub(crate) newfacet: bool,
    pub(crate) dupridge: bool,
    pub(crate) visitid: u64,
}

/// A qhull `vertexT` (the fields the merge path reads).
#[derive(Clone, Debug)]
pub(crate) struct GVertex {
    /// `vertex->id`.
    pub(crate) id: u32,
    /// `vertex->neighbors`: the facets that contain the vertex.
    pub(crate) neighbors: QSet<usize>,
    /// `vertex->seen`, `vertex->delridge`, `vertex->deleted`, `vertex->newfacet`.
    pub(crate) seen: bool,
    pub(crate) delridge: bool,
    pub(crate) deleted: bool,
    pub(crate) newfacet: bool,
    /// `vertex->next`, `vertex->previous` on `qh.vertex_list` (NIL: none).
    pub(crate) next: usize,
    pub(crate) prev: usize,
    /// `vertex->visitid` (compared with `qh.vertex_visit`).
    pub(crate) visitid: u64,
}

impl GVertex {
    /// A vertex with id `id`, on no list.
    pub(crate) fn new(id: u32) -> Self {
        GVertex {
            id,
            neighbors: QSet::default(),
            seen: false,
            delridge: false,
            deleted: false,
            newfacet: false,
            next: NIL,
            prev: NIL,
            visitid: 0,
        }
    }
}

/// A qhull `ridgeT` in 3-d: an edge between two facets.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Ridge {
    /// `ridge->id`.
    pub(crate) id: u32,
    /// `ridge->vertices`: the edge's two vertices, decreasing vertex id.
    pub(crate) vertices: QSet<usize>,
    /// `ridge->top`, `ridge->bottom`: the ridge's vertices are oriented for `top`.
    pub(crate) top: usize,
    pub(crate) bottom: usize,
    /// `ridge->simplicialtop`, `ridge->simplicialbot`, `ridge->tested`.
    pub(crate) simplicialtop: bool,
    pub(crate) simplicialbot: bool,
    pub(crate) tested: bool,
    /// False once `qh_delridge` freed it.
    pub(crate) alive: bool,
}

/// The facets and ridges qhull's merge functions work on (qhull's `qhT` facet and ridge memory).
#[derive(Clone, Debug, Default)]
pub(crate) struct Merge {
    pub(crate) facets: Vec<GFacet>,
    pub(crate) ridges: Vec<Ridge>,
    pub(crate) vertices: Vec<GVertex>,
    /// `qh.ridge_id`: the id of the next ridge.
    pub(crate) ridge_id: u32,
    /// `qh.vertex_list`, its last vertex (qhull's sentinel `qh.vertex_tail` is implicit) and
    /// `qh.newvertex_list` (NIL: the sentinel, i.e. no new vertices).
    pub(crate) vertex_head: usize,
    pub(crate) vertex_last: usize,
    pub(crate) newvertex_list: usize,
    /// `qh.visit_id`, `qh.vertex_visit`.
    pub(crate) visit_id: u64,
    pub(crate) vertex_visit: u64,
    /// `qh.del_vertices`: vertices deleted by merges, for `qh_deletevisible`/`qh_reducevertices`.
    pub(crate) del_vertices: QSet<usize>,
}

/// `otherfacet_(ridge, facet)`.
pub(crate) fn otherfacet(ridge: &Ridge, facet: usize) -> usize {
    if ridge.top == facet { ridge.bottom } else { ridge.top }
}

impl Merge {
    /// qhull's `qh_newridge`: a ridge with the next ridge id.
    fn newridge(&mut self, vertices: QSet<usize>, top: usize, bottom: usize) -> usize {
        self.ridges.push(Ridge {
            id: self.ridge_id,
            vertices,
            top,
            bottom,
            simplicialtop: false,
            simplicialbot: false,
            tested: false,
            alive: true,
        });
        self.ridge_id += 1;
        self.ridges.len() - 1
    }

    /// qhull's `qh_appendvertex` (poly_r.c): `v` goes to the end of `qh.vertex_list`, marked new (the first
    /// new vertex starts `qh.newvertex_list`).
    pub(crate) fn appendvertex(&mut self, v: usize) {
        if self.newvertex_list == NIL {
            self.newvertex_list = v;
        }
        let last = self.vertex_last;
        let vx = &mut self.vertices[v];
        vx.newfacet = true;
        vx.prev = last;
        vx.next = NIL;
        if last == NIL {
            self.vertex_head = v;
        } else {
            self.vertices[last].next = v;
        }
        self.vertex_last = v;
    }

    /// qhull's `qh_removevertex` (poly_r.c): unlinks `v` from `qh.vertex_list`.
    pub(crate) fn removevertex(&mut self, v: usize) {
        let (next, prev) = (self.vertices[v].next, self.vertices[v].prev);
        if self.newvertex_list == v {
            self.newvertex_list = next;
        }
        if prev == NIL {
            self.vertex_head = next;
        } else {
            self.vertices[prev].next = next;
        }
        if next == NIL {
            self.vertex_last = prev;
        } else {
            self.vertices[next].prev = prev;
        }
        self.vertices[v].next = NIL;
        self.vertices[v].prev = NIL;
    }

    /// qhull's `qh_newvertices` (merge_r.c): the vertices of `vertices` not yet new move to the end of
    /// `qh.vertex_list` (onto `qh.newvertex_list`).
    pub(crate) fn newvertices(&mut self, vertices: &QSet<usize>) {
        for v in vertices.iter() {
            if !self.vertices[v].newfacet {
                self.removevertex(v);
                self.appendvertex(v);
            }
        }
    }

    /// qhull's `qh_addfacetvertex` (poly2_r.c): inserts `v` into `facet`'s vertices (decreasing id) unless
    /// there; true if inserted.
    pub(crate) fn addfacetvertex(&mut self, facet: usize, v: usize) -> Result<bool, SetError> {
        let id = self.vertices[v].id;
        let mut at = 0;
        for (i, w) in self.facets[facet].vertices.iter().enumerate() {
            at = i;
            if self.vertices[w].id < id {
                break;
            } else if self.vertices[w].id == id {
                return Ok(false);
            }
            at = i + 1;
        }
        self.facets[facet].vertices.addnth(at, v)?;
        Ok(true)
    }

    /// qhull's `qh_delridge` (poly2_r.c): removes `ridge` from its facets' ridge sets and frees it.
    pub(crate) fn delridge(&mut self, ridge: usize) {
        let (top, bottom) = (self.ridges[ridge].top, self.ridges[ridge].bottom);
        self.facets[top].ridges.del(ridge);
        self.facets[bottom].ridges.del(ridge);
        self.ridges[ridge].alive = false;
        self.ridges[ridge].vertices = QSet::default();
    }

    /// qhull's `qh_delridge_merge` (merge_r.c): deletes `ridge` because of a merge, marking its vertices
    /// `delridge` for `qh_reducevertices` (no ridge is nonconvex and `qh.vertex_mergeset` is empty for
    /// MuJoCo's options so far: `qh_copynonconvex` and the merge-set scan have nothing to do).
    pub(crate) fn delridge_merge(&mut self, ridge: usize) {
        for v in self.ridges[ridge].vertices.to_vec() {
            self.vertices[v].delridge = true;
        }
        let (top, bottom) = (self.ridges[ridge].top, self.ridges[ridge].bottom);
        self.facets[top].ridges.del(ridge);
        self.facets[bottom].ridges.del(ridge);
        self.delridge(ridge);
    }

    /// qhull's `qh_mergevertex_del` (merge_r.c): `v` is deleted because of merging into `facet2`.
    pub(crate) fn mergevertex_del(&mut self, v: usize, facet2: usize) {
        self.facets[facet2].vertices.delsorted(v);
        self.vertices[v].deleted = true;
        self.del_vertices.append(v);
    }

    /// qhull's `qh_mergesimplex` (merge_r.c): merges simplicial `facet1` into `facet2` (both with ridges);
    /// `mergeapex` (`qh_MERGEapex`) when `facet1` is a new facet merged into its horizon facet, whose apex
    /// is `facet1`'s first vertex. `facet1` is not deleted.
    pub(crate) fn mergesimplex(&mut self, facet1: usize, facet2: usize, mergeapex: bool) -> Result<(), SetError> {
        let mut isnew = false;
        let opposite;
        if mergeapex {
            opposite = self.facets[facet1]
                .vertices
                .first()
                .ok_or(SetError("qh_mergesimplex: facet without vertices"))?;
            if !self.facets[facet2].newfacet {
                let vertices = self.facets[facet2].vertices.clone();
                self.newvertices(&vertices);
            }
            if self.facets[facet2].vertices.first() != Some(opposite) {
                self.facets[facet2].vertices.addnth(0, opposite)?;
                isnew = true;
            }
        } else {
            for v in self.facets[facet1].vertices.to_vec() {
                self.vertices[v].seen = false;
            }
            for r in self.facets[facet1].ridges.to_vec() {
                if otherfacet(&self.ridges[r], facet1) == facet2 {
                    for v in self.ridges[r].vertices.to_vec() {
                        self.vertices[v].seen = true;
                        self.vertices[v].delridge = true;
                    }
                    break;
                }
            }
            // "must occur": a simplicial facet has a vertex off its ridge with facet2
            opposite = self.facets[facet1]
                .vertices
                .iter()
                .find(|&v| !self.vertices[v].seen)
                .ok_or(SetError("qh_mergesimplex: no vertex opposite the merged ridge"))?;
            isnew = self.addfacetvertex(facet2, opposite)?;
            if !self.facets[facet2].newfacet {
                let vertices = self.facets[facet2].vertices.clone();
                self.newvertices(&vertices);
            } else if !self.vertices[opposite].newfacet {
                self.removevertex(opposite);
                self.appendvertex(opposite);
            }
        }
        for v in self.facets[facet1].vertices.to_vec() {
            if v == opposite && isnew {
                self.vertices[v].neighbors.replace(facet1, Some(facet2))?;
            } else {
                self.vertices[v].neighbors.del(facet1);
                if self.vertices[v].neighbors.second().is_none() {
                    self.mergevertex_del(v, facet2);
                }
            }
        }
        self.visit_id += 1;
        let visit = self.visit_id;
        for nb in self.facets[facet2].neighbors.to_vec() {
            self.facets[nb].visitid = visit;
        }
        // FOREACHridge_ with `ridgep--` after a deletion: the slot is visited again (qh_setdel moved the
        // last ridge into it); each turn deletes a ridge or advances
        let mut i = 0;
        for _ in 0..2 * self.facets[facet1].ridges.size() + 1 {
            let Some(r) = self.facets[facet1].ridges.nth(i) else {
                return Ok(());
            };
            let other = otherfacet(&self.ridges[r], facet1);
            if other == facet2 {
                self.delridge_merge(r);
                self.facets[facet2].neighbors.del(facet1);
                continue;
            }
            if self.facets[other].dupridge && !self.facets[other].neighbors.contains(facet1) {
                return Err(SetError("qh_mergesimplex: a dupridge neighbour cannot be merged"));
            }
            self.facets[facet2].ridges.append(r);
            if self.facets[other].visitid != visit {
                self.facets[facet2].neighbors.append(other);
                self.facets[other].neighbors.replace(facet1, Some(facet2))?;
                self.facets[other].visitid = visit;
            } else {
                if self.facets[other].simplicial {
                    self.makeridges(other)?;
                }
                if self.facets[other].neighbors.first() == Some(facet1) {
                    self.facets[other].neighbors.del(facet2);
                    self.facets[other].neighbors.replace(facet1, Some(facet2))?;
                } else {
                    self.facets[other].neighbors.del(facet1);
                }
            }
            let ridge = &mut self.ridges[r];
            if ridge.top == facet1 {
                ridge.top = facet2;
                ridge.simplicialtop = false;
            } else {
                ridge.bottom = facet2;
                ridge.simplicialbot = false;
            }
            i += 1;
        }
        Err(SetError("qh_mergesimplex: ridge loop did not end"))
    }

    /// qhull's `qh_mergeneighbors` (merge_r.c, 3-d): facet1's neighbours become facet2's; a neighbour of
    /// both keeps facet2 in facet1's slot if facet1 came first (a new facet keeps its horizon facet first).
    pub(crate) fn mergeneighbors(&mut self, facet1: usize, facet2: usize) -> Result<(), SetError> {
        self.visit_id += 1;
        let visit = self.visit_id;
        for nb in self.facets[facet2].neighbors.to_vec() {
            self.facets[nb].visitid = visit;
        }
        for nb in self.facets[facet1].neighbors.to_vec() {
            if self.facets[nb].visitid == visit {
                if self.facets[nb].simplicial {
                    self.makeridges(nb)?;
                }
                if self.facets[nb].neighbors.first() != Some(facet1) {
                    self.facets[nb].neighbors.del(facet1);
                } else {
                    self.facets[nb].neighbors.del(facet2);
                    self.facets[nb].neighbors.replace(facet1, Some(facet2))?;
                }
            } else if nb != facet2 {
                self.facets[facet2].neighbors.append(nb);
                self.facets[nb].neighbors.replace(facet1, Some(facet2))?;
            }
        }
        self.facets[facet1].neighbors.del(facet2);
        self.facets[facet2].neighbors.del(facet1);
        Ok(())
    }

    /// qhull's `qh_mergeridges` (merge_r.c): the ridges between facet1 and facet2 are deleted, facet1's
    /// others move to facet2 (appended in facet1's order).
    pub(crate) fn mergeridges(&mut self, facet1: usize, facet2: usize) {
        // FOREACHridge_ with `ridgep--` after a deletion (qh_setdel moved the last ridge into the slot)
        let mut i = 0;
        for _ in 0..2 * self.facets[facet2].ridges.size() + 1 {
            let Some(r) = self.facets[facet2].ridges.nth(i) else {
                break;
            };
            if self.ridges[r].top == facet1 || self.ridges[r].bottom == facet1 {
                self.delridge_merge(r);
            } else {
                i += 1;
            }
        }
        for r in self.facets[facet1].ridges.to_vec() {
            let ridge = &mut self.ridges[r];
            if ridge.top == facet1 {
                ridge.top = facet2;
                ridge.simplicialtop = false;
            } else {
                ridge.bottom = facet2;
                ridge.simplicialbot = false;
            }
            self.facets[facet2].ridges.append(r);
        }
    }

    /// qhull's `qh_mergevertices` (merge_r.c, 3-d): facet2's vertices become the union of both facets'
    /// (decreasing id); an error if they share fewer than two vertices (no ridge).
    pub(crate) fn mergevertices(&mut self, facet1: usize, facet2: usize) -> Result<(), SetError> {
        let (v1, v2) = (
            self.facets[facet1].vertices.to_vec(),
            self.facets[facet2].vertices.to_vec(),
        );
        let newsize = (v1.len() + v2.len() + 1).saturating_sub(3);
        let id = |v: usize| self.vertices[v].id;
        let mut merged = QSet::default();
        let mut j = 0;
        for &v in &v1 {
            if j >= v2.len() || id(v) > id(v2[j]) {
                merged.append(v);
            } else {
                while j < v2.len() && id(v2[j]) > id(v) {
                    merged.append(v2[j]);
                    j += 1;
                }
                if j >= v2.len() || id(v2[j]) < id(v) {
                    merged.append(v);
                } else {
                    merged.append(v2[j]);
                    j += 1;
                }
            }
        }
        for &v in &v2[j..] {
            merged.append(v);
        }
        if newsize < merged.size() {
            return Err(SetError("qh_mergevertices: facets did not share a ridge"));
        }
        self.facets[facet2].vertices = merged;
        Ok(())
    }

    /// qhull's `qh_mergevertex_neighbors` (merge_r.c): in the vertex neighbours of facet1's vertices, facet1
    /// becomes facet2, or is deleted where the vertex was already facet2's (`vertex->visitid ==
    /// qh.vertex_visit`); a vertex left with one facet is deleted (`qh_mergevertex_del`).
    pub(crate) fn mergevertex_neighbors(&mut self, facet1: usize, facet2: usize) -> Result<(), SetError> {
        for v in self.facets[facet1].vertices.to_vec() {
            if self.vertices[v].visitid != self.vertex_visit {
                self.vertices[v].neighbors.replace(facet1, Some(facet2))?;
            } else {
                self.vertices[v].neighbors.del(facet1);
                if self.vertices[v].neighbors.second().is_none() {
                    self.mergevertex_del(v, facet2);
                }
            }
        }
        Ok(())
    }

    /// qhull's `qh_vertexridges` (merge_r.c): the ridges of `vertex`'s facets that contain it, each once
    /// (facet by facet in `vertex->neighbors` order, a ridge when first met from an unvisited side); the
    /// last facet is skipped unless `allneighbors` (its ridges are its neighbours' for new facets).
    pub(crate) fn vertexridges(&mut self, vertex: usize, allneighbors: bool) -> QSet<usize> {
        // visit_id for the vertex's facets, visit_id - 1 for those already processed
        self.visit_id += 2;
        let visit = self.visit_id;
        let neighbors = self.vertices[vertex].neighbors.to_vec();
        for &nb in &neighbors {
            self.facets[nb].visitid = visit;
        }
        let mut ridges = QSet::default();
        for (i, &nb) in neighbors.iter().enumerate() {
            if i + 1 < neighbors.len() || allneighbors {
                self.vertexridges_facet(vertex, nb, &mut ridges);
            }
        }
        ridges
    }

    /// qhull's `qh_vertexridges_facet` (merge_r.c, 3-d): appends `facet`'s ridges with `vertex` whose other
    /// facet is still unprocessed (`visitid == qh.visit_id`), then marks `facet` processed.
    pub(crate) fn vertexridges_facet(&mut self, vertex: usize, facet: usize, ridges: &mut QSet<usize>) {
        for r in self.facets[facet].ridges.to_vec() {
            let ridge = &self.ridges[r];
            let neighbor = otherfacet(ridge, facet);
            if self.facets[neighbor].visitid == self.visit_id
                && (ridge.vertices.first() == Some(vertex) || ridge.vertices.nth(1) == Some(vertex))
            {
                ridges.append(r);
            }
        }
        self.facets[facet].visitid = self.visit_id - 1;
    }

    /// qhull's `qh_makeridges` (merge_r.c): explicit ridges between simplicial `facet` and each neighbour it
    /// has no ridge with yet, in neighbour order; the ridge opposite `vertices[i]` is oriented for `facet`
    /// when `facet->toporient ^ (i & 1)`; `qh_MERGEridge` slots are dropped at the end.
    pub(crate) fn makeridges(&mut self, facet: usize) -> Result<(), SetError> {
        if !self.facets[facet].simplicial {
            return Ok(());
        }
        self.facets[facet].simplicial = false;
        let mut mergeridge = false;
        for nb in self.facets[facet].neighbors.to_vec() {
            if nb == MERGE_RIDGE {
                mergeridge = true;
            } else {
                self.facets[nb].seen = false;
            }
        }
        for r in self.facets[facet].ridges.to_vec() {
            let other = otherfacet(&self.ridges[r], facet);
            self.facets[other].seen = true;
        }
        // FOREACHneighbor_i_ visits every slot (qhull's neighbor_n is the set's size)
        let neighbors = self.facets[facet].neighbors.clone();
        for neighbor_i in 0..neighbors.size() {
            let Some(nb) = neighbors.nth(neighbor_i) else {
                continue;
            };
            if nb == MERGE_RIDGE || self.facets[nb].seen {
                continue;
            }
            let vertices = self.facets[facet].vertices.new_delnthsorted(3, neighbor_i, 0)?;
            let toporient = self.facets[facet].toporient ^ (neighbor_i & 1 == 1);
            let nb_simplicial = self.facets[nb].simplicial;
            let r = if toporient {
                let r = self.newridge(vertices, facet, nb);
                self.ridges[r].simplicialtop = true;
                self.ridges[r].simplicialbot = nb_simplicial;
                r
            } else {
                let r = self.newridge(vertices, nb, facet);
                self.ridges[r].simplicialtop = nb_simplicial;
                self.ridges[r].simplicialbot = true;
                r
            };
            if self.facets[facet].tested && !mergeridge {
                self.ridges[r].tested = true;
            }
            self.facets[facet].ridges.append(r);
            self.facets[nb].ridges.append(r);
        }
        if mergeridge {
            // bounded by the set's size: each pass deletes one slot
            for _ in 0..neighbors.size() {
                if !self.facets[facet].neighbors.del(MERGE_RIDGE) {
                    break;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// qhull's initial simplex of vertices 3, 2, 1, 0 (`qh_createsimplex`): facet i omits the i-th
    /// vertex of the descending list, its neighbour opposite vertex v is the facet that omits v, and
    /// `toporient` alternates.
    fn simplex() -> Merge {
        let desc = [3usize, 2, 1, 0];
        let mut m = Merge::default();
        for omit in 0..4 {
            let vertices: Vec<usize> = (0..4).filter(|&j| j != omit).map(|j| desc[j]).collect();
            let neighbors: Vec<usize> = vertices
                .iter()
                .map(|v| desc.iter().position(|d| d == v).unwrap())
                .collect();
            m.facets.push(GFacet {
                id: omit as u32,
                vertices: QSet::from_slice(&vertices),
                neighbors: QSet::from_slice(&neighbors),
                toporient: omit % 2 == 0,
                simplicial: true,
                ..GFacet::default()
            });
        }
        // qh_vertexneighbors: each vertex's facets in facet order; no vertex new
        for v in 0..4 {
            m.vertices.push(GVertex::new(v as u32));
        }
        m.vertex_head = NIL;
        m.vertex_last = NIL;
        m.newvertex_list = NIL;
        for v in desc {
            m.appendvertex(v);
            m.vertices[v].newfacet = false;
        }
        m.newvertex_list = NIL;
        for f in 0..4 {
            for v in m.facets[f].vertices.to_vec() {
                m.vertices[v].neighbors.append(f);
            }
        }
        m
    }

    fn vertex_list(m: &Merge) -> Vec<usize> {
        let mut out = Vec::new();
        let mut v = m.vertex_head;
        while v != NIL && out.len() <= m.vertices.len() {
            out.push(v);
            v = m.vertices[v].next;
        }
        out
    }

    #[test]
    fn mergesimplex_moves_the_ridges_neighbours_and_opposite_vertex() {
        let mut m = simplex();
        for f in 0..4 {
            m.makeridges(f).unwrap();
        }
        // facet 0 = {2, 1, 0} into facet 1 = {3, 1, 0}: their ridge {1, 0} goes, vertex 2 joins facet 1
        m.mergesimplex(0, 1, false).unwrap();
        assert_eq!(m.facets[1].vertices.to_vec(), [3, 2, 1, 0]);
        // qh_setdel of facet 0 from [0, 2, 3] moves the last neighbour into its slot
        assert_eq!(m.facets[1].neighbors.to_vec(), [3, 2]);
        assert_eq!(m.facets[2].neighbors.to_vec(), [1, 3]);
        assert_eq!(m.facets[3].neighbors.to_vec(), [1, 2]);
        assert!(!m.ridges[0].alive && m.facets[1].ridges.size() == 4);
        for r in m.facets[1].ridges.iter() {
            let ridge = &m.ridges[r];
            assert!(ridge.alive && (ridge.top == 1 || ridge.bottom == 1) && ridge.top != 0 && ridge.bottom != 0);
        }
        assert!(m.vertices[1].delridge && m.vertices[0].delridge && !m.vertices[2].delridge);
        assert_eq!(m.vertices[2].neighbors.to_vec(), [1, 2, 3]);
        assert_eq!(m.vertices[1].neighbors.to_vec(), [3, 1]);
        assert_eq!(m.vertices[0].neighbors.to_vec(), [2, 1]);
        assert!(m.del_vertices.is_empty());
        // qh_newvertices: facet 1's vertices, in its order, become the new vertices
        assert_eq!(vertex_list(&m), [3, 2, 1, 0]);
        assert_eq!(m.newvertex_list, 3);
        assert!((0..4).all(|v| m.vertices[v].newfacet));
    }

    #[test]
    fn merging_non_simplicial_facets_joins_vertices_ridges_and_neighbours() {
        let mut m = simplex();
        for f in 0..4 {
            m.makeridges(f).unwrap();
        }
        // qh_mergefacet's general branch for facet 0 = {2, 1, 0} into facet 1 = {3, 1, 0}
        m.vertex_visit += 1;
        for v in m.facets[1].vertices.to_vec() {
            m.vertices[v].visitid = m.vertex_visit;
        }
        m.mergeneighbors(0, 1).unwrap();
        m.mergevertices(0, 1).unwrap();
        m.mergeridges(0, 1);
        m.mergevertex_neighbors(0, 1).unwrap();
        assert_eq!(m.facets[1].vertices.to_vec(), [3, 2, 1, 0]);
        // facets 2 and 3 neighboured both: facet 0 came first in theirs, so facet 1 takes its slot
        assert_eq!(m.facets[1].neighbors.to_vec(), [3, 2]);
        assert_eq!(m.facets[2].neighbors.to_vec(), [1, 3]);
        assert_eq!(m.facets[3].neighbors.to_vec(), [1, 2]);
        assert!(!m.ridges[0].alive);
        let ridges = m.facets[1].ridges.to_vec();
        assert_eq!(ridges.len(), 4);
        assert!(
            ridges
                .iter()
                .all(|&r| m.ridges[r].alive && (m.ridges[r].top == 1 || m.ridges[r].bottom == 1))
        );
        assert_eq!(m.vertices[2].neighbors.to_vec(), [1, 2, 3]);
        assert_eq!(m.vertices[1].neighbors.to_vec(), [3, 1]);
        assert!(m.del_vertices.is_empty());
        // facets {3, 2, 0} and {2, 1, 0} share a ridge; {4, 1, 0} and {3, 2, 0} share one vertex only
        m.facets[3].vertices = QSet::from_slice(&[2, 1, 0]);
        m.mergevertices(3, 2).unwrap();
        assert_eq!(m.facets[2].vertices.to_vec(), [3, 2, 1, 0]);
        m.vertices.push(GVertex::new(4));
        m.facets[2].vertices = QSet::from_slice(&[3, 2, 0]);
        m.facets[3].vertices = QSet::from_slice(&[4, 1, 0]);
        assert!(m.mergevertices(3, 2).is_err());
    }

    #[test]
    fn vertexridges_lists_each_ridge_of_a_vertex_once() {
        let mut m = simplex();
        for f in 0..4 {
            m.makeridges(f).unwrap();
        }
        // vertex 0 is in facets 0, 1, 2 (ridges r0 = 0|1, r1 = 2|0, r3 = 1|2 hold it); the last facet's
        // ridges are its neighbours'
        let all = m.vertexridges(0, true).to_vec();
        let skip_last = m.vertexridges(0, false).to_vec();
        assert_eq!(all, skip_last);
        assert_eq!(all, [0, 1, 3]);
        for &r in &all {
            assert!(m.ridges[r].vertices.contains(0));
        }
    }

    #[test]
    fn mergesimplex_of_an_apex_puts_it_first() {
        let mut m = simplex();
        for f in 0..4 {
            m.makeridges(f).unwrap();
        }
        // facet 3 = {3, 2, 1} has the largest vertex first, as a new facet's apex; facet 2 = {3, 2, 0}
        // already holds vertex 3 first, so only the ridges and neighbours move
        m.facets[3].newfacet = true;
        m.mergesimplex(3, 2, true).unwrap();
        assert_eq!(m.facets[2].vertices.to_vec(), [3, 2, 0]);
        assert_eq!(m.facets[2].neighbors.to_vec(), [0, 1]);
        // vertex 3 was in facets 1, 2, 3 (not isnew: deleted from its neighbours, keeps two)
        assert_eq!(m.vertices[3].neighbors.to_vec(), [1, 2]);
        assert!(m.del_vertices.is_empty());
        assert_eq!(m.newvertex_list, 3);
    }

    #[test]
    fn makeridges_gives_each_edge_one_ridge_oriented_for_its_top() {
        let mut m = simplex();
        m.makeridges(0).unwrap();
        assert_eq!(m.ridges.len(), 3);
        m.makeridges(0).unwrap();
        assert_eq!(m.ridges.len(), 3, "a facet with ridges is no longer simplicial");
        m.makeridges(1).unwrap();
        // facet 1 shares ridge 0 with facet 0 and gets two new ones
        assert_eq!(m.ridges.len(), 5);
        assert_eq!(m.facets[1].ridges.to_vec(), [0, 3, 4]);
        for f in 2..4 {
            m.makeridges(f).unwrap();
        }
        assert_eq!(m.ridges.len(), 6);
        for (r, ridge) in m.ridges.iter().enumerate() {
            assert_eq!(ridge.id as usize, r);
            let v = ridge.vertices.to_vec();
            assert!(v.len() == 2 && v[0] > v[1]);
            for f in [ridge.top, ridge.bottom] {
                assert!(m.facets[f].ridges.contains(r));
                assert!(v.iter().all(|&x| m.facets[f].vertices.contains(x)));
            }
            assert_ne!(ridge.top, ridge.bottom);
        }
        // facet 0 = {2, 1, 0}, toporient: top of the ridges opposite vertices 2 and 0 (slots 0 and 2)
        let r0: Vec<(usize, usize)> = m.facets[0]
            .ridges
            .iter()
            .map(|r| (m.ridges[r].top, m.ridges[r].bottom))
            .collect();
        assert_eq!(r0, [(0, 1), (2, 0), (0, 3)]);
        assert_eq!(m.ridges[0].vertices.to_vec(), [1, 0]);
    }

    #[test]
    fn makeridges_drops_merge_ridge_slots() {
        let mut m = simplex();
        m.facets[0].neighbors = QSet::from_slice(&[1, MERGE_RIDGE, 3]);
        m.facets[0].tested = true;
        m.makeridges(0).unwrap();
        assert_eq!(m.facets[0].neighbors.to_vec(), [1, 3]);
        assert_eq!(m.ridges.len(), 2);
        assert!(
            m.ridges.iter().all(|r| !r.tested),
            "ridges next to a qh_MERGEridge are not marked tested"
        );
        assert_eq!(m.ridges[1].vertices.to_vec(), [2, 1]);
    }
}
