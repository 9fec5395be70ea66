//! qhull 2020.2's facet merging (`merge_r.c`), being ported for MuJoCo's options (`qhull Qt`, 3-d) on
//! qhull's general facets: a facet's vertices, neighbours and ridges are qhull sets ([`QSet`]) so that their
//! orders — which decide the order of qhull's merges, vertex renames and `qh_triangulate`'s triangles — are
//! qhull's.
//!
//! Ported so far: the facet and ridge records and `qh_makeridges` (the explicit ridges a simplicial facet
//! gets before its first merge). Not used by the merge-free build ([`super::qhull`]) yet.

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
}

/// The facets and ridges qhull's merge functions work on (qhull's `qhT` facet and ridge memory).
#[derive(Clone, Debug, Default)]
pub(crate) struct Merge {
    pub(crate) facets: Vec<GFacet>,
    pub(crate) ridges: Vec<Ridge>,
    /// `qh.ridge_id`: the id of the next ridge.
    pub(crate) ridge_id: u32,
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
        });
        self.ridge_id += 1;
        self.ridges.len() - 1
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
        m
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
