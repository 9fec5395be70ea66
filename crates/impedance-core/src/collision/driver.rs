//! The collision driver (MuJoCo 4.0.1 `engine_collision_driver.c`, `mj_collision`): which geom pairs are tested,
//! in which order, with which margin, and the contact parameters each contact gets.
//!
//! Stages, each with its contract:
//! 1. [`Collisions::broad_phase`] — the candidate body pairs, as signatures `(b1 << 16) + b2` with b1 < b2,
//!    sorted and unique: every pair involving the world's geoms or a world-welded body with a plane, and every
//!    pair of other collidable bodies whose bounding boxes (geom bounding spheres grown by their margins)
//!    overlap, less the pairs welded together or parent–child (`filterparent`). A conservative superset of the
//!    pairs MuJoCo's sweep-and-prune returns: a pair one finds and the other does not has no contact.
//! 2. [`Collisions::detect`] — per candidate body pair in signature order: the explicit `<pair>`s whose
//!    signature is not above it (MuJoCo's merge), then, unless the bodies' `contype`/`conaffinity` never match
//!    or the pair is `<exclude>`d, every geom of one body against every geom of the other not already an
//!    explicit pair, the contacts of a pair of multi-geom bodies sorted by their geom ids as MuJoCo's midphase
//!    sorts them; the explicit pairs left at the end.
//! 3. [`Collisions::collide_geoms`] (`mj_collideGeoms`) — one geom pair: ordered by type, the bitmask filter
//!    (dynamic pairs), the margin and gap (MuJoCo 4.0.1: the sums of the geoms', a pair's own; `o_margin`
//!    under `override`), the bounding-sphere filter and the narrow phase within margin + gap, then the
//!    parameters ([`mix_params`], `mj_contactParam`) and the frame ([`Contact::frame`], `mju_makeFrame`); a contact
//!    at or beyond the margin is kept but excluded from the rows (MuJoCo's `exclude = 1`).
//!
//! Everything is sized when the model is loaded; detection allocates nothing (the candidate list may grow past
//! its first reservation on a model with unusually many overlapping bodies, once). A step that finds more
//! contacts than the capacity keeps the first ones and counts the rest in [`Collisions::dropped`]: the simulation
//! stops on it.

use super::narrow::{self, CollisionGeom, CollisionScratch};
use super::primitive::MIN_VAL;
use super::{Contact, ContactBuffer, GeomPose, MAX_CONTACTS_PER_PAIR};
use crate::model::{Condim, GeomKind, Model, WORLD};
use nalgebra::{Matrix3, Vector3};

/// MuJoCo's `mjMINMU`: the smallest friction coefficient a contact gets.
pub const MIN_MU: f64 = 1e-5;

/// The most contacts a simulation may be asked to keep per step (each contact makes up to 10 dense constraint
/// rows; [`crate::model::check_dense_sizes`] bounds the rows further).
pub const MAX_CONTACT_CAPACITY: usize = 4096;

/// Whether `model` can make contacts at all: contacts enabled, and two bodies with geoms that some
/// `contype`/`conaffinity` lets collide, or an explicit pair.
pub fn can_collide(model: &Model) -> bool {
    if !model.opt.contact_enabled {
        return false;
    }
    if !model.pairs.is_empty() {
        return true;
    }
    let (mut types, mut affinities) = (0i32, 0i32);
    let mut bodies = model
        .geoms
        .iter()
        .filter(|g| g.contype != 0 || g.conaffinity != 0)
        .map(|g| g.body);
    let Some(first) = bodies.next() else { return false };
    for g in &model.geoms {
        types |= g.contype;
        affinities |= g.conaffinity;
    }
    (types & affinities) != 0 && bodies.any(|b| b != first)
}

/// Contacts a simulation of `model` keeps per step: the scenario's (`opt.contact.capacity`), else 8 per geom that
/// can collide, at least 64 and at most 512 — less when the dense constraint rows would not fit
/// [`crate::model::MAX_DENSE_ENTRIES`]; 0 when the model cannot collide.
pub fn contact_capacity(model: &Model) -> usize {
    if !can_collide(model) {
        return 0;
    }
    if let Some(c) = model.opt.contact.capacity {
        return c;
    }
    let collidable = model
        .geoms
        .iter()
        .filter(|g| g.contype != 0 || g.conaffinity != 0)
        .count();
    let wanted = (8 * collidable).clamp(64, 512);
    let max = crate::model::MAX_DENSE_ENTRIES;
    let fit_rows = ((max as f64).sqrt() as usize).min(max / model.nv.max(1));
    let base = crate::dynamics::ConstraintRows::base_capacity(model);
    let fit = fit_rows.saturating_sub(base) / rows_per_contact(model).max(1);
    wanted.min(fit)
}

/// Most constraint rows one contact of `model` makes: condim rows in an elliptic cone, 2 (condim − 1) in a
/// pyramidal one (1 for condim 1), for the largest condim of any geom or pair.
pub fn rows_per_contact(model: &Model) -> usize {
    let condim = model
        .geoms
        .iter()
        .map(|g| g.contact.condim)
        .chain(model.pairs.iter().map(|p| p.condim))
        .max()
        .unwrap_or(Condim::One)
        .dim();
    match model.opt.contact.cone {
        _ if condim == 1 => 1,
        crate::model::Cone::Pyramidal => 2 * (condim - 1),
        crate::model::Cone::Elliptic => condim,
    }
}

/// Whether the narrow phase has a collider for geoms of these types (`k1 ≤ k2`): every pair but plane–plane, as
/// MuJoCo's table ([`super::narrow`]).
pub fn has_collider(k1: GeomKind, k2: GeomKind) -> bool {
    !(k1 == GeomKind::Plane && k2 == GeomKind::Plane)
}

/// One contact with its parameters, as MuJoCo's `mjContact` after `mj_setContact`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// The two geoms, the one of lower type first (the normal points from `geom[0]` to `geom[1]`).
    pub geom: [usize; 2],
    /// Signed distance (m), negative in penetration.
    pub dist_m: f64,
    /// World point midway between the surfaces (m).
    pub pos_m: Vector3<f64>,
    /// Rows: the normal, then the two tangents (MuJoCo's `frame`, world coordinates).
    pub frame: Matrix3<f64>,
    /// The margin (m): the distance below which the contact makes constraint rows (it is detected within
    /// margin + gap).
    pub includemargin_m: f64,
    pub condim: Condim,
    /// Sliding ×2, torsional, rolling ×2, each ≥ [`MIN_MU`].
    pub friction: [f64; 5],
    pub solref: [f64; 2],
    /// (0, 0) when the frictional rows use `solref`.
    pub solreffriction: [f64; 2],
    pub solimp: [f64; 5],
    /// At or beyond `includemargin`: detected, but no rows (MuJoCo's `exclude == 1`).
    pub excluded: bool,
}

/// The contact parameters of one geom pair (MuJoCo's `mj_contactParam` output, or a `<pair>`'s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    pub condim: Condim,
    pub friction: [f64; 5],
    pub solref: [f64; 2],
    pub solreffriction: [f64; 2],
    pub solimp: [f64; 5],
}

/// The parameters of a dynamic pair from its two geoms' (MuJoCo 4.0.1 `mj_contactParam`): the geom of higher
/// `priority` gives condim, solref, solimp and friction; at equal priority condim and friction are the larger,
/// solimp the `solmix`-weighted mean, and solref that mean when both time constants are positive, else the
/// element-wise minimum (direct stiffness/damping). (Margins and gaps are summed where the pair is collided.)
pub fn mix_params(model: &Model, g1: usize, g2: usize) -> PairParams {
    let (a, b) = (&model.geoms[g1].contact, &model.geoms[g2].contact);
    let (condim, solref, solimp, fri) = if a.priority > b.priority {
        (a.condim, a.solref, a.solimp, a.friction)
    } else if a.priority < b.priority {
        (b.condim, b.solref, b.solimp, b.friction)
    } else {
        let mix = match (a.solmix >= MIN_VAL, b.solmix >= MIN_VAL) {
            (true, true) => a.solmix / (a.solmix + b.solmix),
            (false, false) => 0.5,
            (false, true) => 0.0,
            (true, false) => 1.0,
        };
        let solref = if a.solref[0] > 0.0 && b.solref[0] > 0.0 {
            std::array::from_fn(|i| mix * a.solref[i] + (1.0 - mix) * b.solref[i])
        } else {
            std::array::from_fn(|i| a.solref[i].min(b.solref[i]))
        };
        let solimp = std::array::from_fn(|i| mix * a.solimp[i] + (1.0 - mix) * b.solimp[i]);
        let fri = std::array::from_fn(|i| a.friction[i].max(b.friction[i]));
        (a.condim.max(b.condim), solref, solimp, fri)
    };
    PairParams {
        condim,
        friction: [fri[0], fri[0], fri[1], fri[2], fri[2]],
        solref,
        solreffriction: [0.0, 0.0],
        solimp,
    }
}

/// A geom's bounding sphere radius about its centre (MuJoCo's `geom_rbound`; 0 for a plane, which the filters
/// treat as unbounded), from its type and size.
pub fn geom_rbound(kind: GeomKind, size: &[f64; 3], mesh_rbound: Option<f64>) -> f64 {
    match kind {
        GeomKind::Plane => 0.0,
        GeomKind::Sphere => size[0],
        GeomKind::Capsule => size[0] + size[1],
        GeomKind::Ellipsoid => size[0].max(size[1]).max(size[2]),
        GeomKind::Cylinder => (size[0] * size[0] + size[1] * size[1]).sqrt(),
        GeomKind::Box => (size[0] * size[0] + size[1] * size[1] + size[2] * size[2]).sqrt(),
        // Without the mesh's vertices the geom has no known extent: never filtered out by its bound.
        GeomKind::Mesh => mesh_rbound.unwrap_or(f64::INFINITY),
    }
}

/// A geom's bounding box in its frame (centre, half-sizes), from its type and size, or a mesh's from its
/// processed vertices (unbounded when they were not read; a plane is unbounded in x and y).
fn geom_aabb(model: &Model, g: &crate::model::Geom) -> [f64; 6] {
    let s = g.size;
    let half = match g.kind {
        GeomKind::Plane => [f64::INFINITY, f64::INFINITY, 0.0],
        GeomKind::Sphere => [s[0]; 3],
        GeomKind::Capsule => [s[0], s[0], s[0] + s[1]],
        GeomKind::Ellipsoid | GeomKind::Box => s,
        GeomKind::Cylinder => [s[0], s[0], s[1]],
        GeomKind::Mesh => {
            let vert = g
                .mesh
                .and_then(|k| model.meshes[k].hull.as_deref())
                .map(|h| &h.vert[..]);
            let Some(vert) = vert.filter(|v| !v.is_empty()) else {
                return [0.0, 0.0, 0.0, f64::INFINITY, f64::INFINITY, f64::INFINITY];
            };
            let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
            for v in vert {
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
            return [
                0.5 * (lo[0] + hi[0]),
                0.5 * (lo[1] + hi[1]),
                0.5 * (lo[2] + hi[2]),
                0.5 * (hi[0] - lo[0]),
                0.5 * (hi[1] - lo[1]),
                0.5 * (hi[2] - lo[2]),
            ];
        }
    };
    [0.0, 0.0, 0.0, half[0], half[1], half[2]]
}

/// A geom's world-aligned box (centre, half-sizes) at pose (`pos`, `rot`) from its box in its own frame
/// (`aabb`): the centre moved, the half-sizes |R| h. A plane (radius 0) is a point box at its centre and a geom
/// with an unbounded box gets its sphere's (both as the bounding-sphere broad phase had them).
fn world_box(aabb: &[f64; 6], rbound: f64, pos: &Vector3<f64>, rot: &Matrix3<f64>) -> [f64; 6] {
    if rbound == 0.0 || !aabb[3..].iter().all(|h| h.is_finite()) {
        return [pos.x, pos.y, pos.z, rbound, rbound, rbound];
    }
    let c = pos + rot * Vector3::new(aabb[0], aabb[1], aabb[2]);
    let mut out = [c.x, c.y, c.z, 0.0, 0.0, 0.0];
    for i in 0..3 {
        out[3 + i] = (0..3).map(|j| rot[(i, j)].abs() * aabb[3 + j]).sum();
    }
    out
}

/// The per-model constants of collision detection (what MuJoCo's compiler stores as `body_weldid`,
/// `body_contype`, `body_conaffinity`, `body_geomadr`, `geom_rbound`, `pair_signature`, `exclude_signature`).
#[derive(Debug, Clone)]
pub struct CollisionConstants {
    /// Each body's weld body: itself when it has joints, else its parent's (the world's is 0).
    pub weld: Vec<usize>,
    /// The weld body of each body's weld body's parent (MuJoCo's `body_weldid[body_parentid[weldid]]`).
    pub parent_weld: Vec<usize>,
    /// The geoms of each body, in id order.
    pub body_geoms: Vec<Vec<usize>>,
    /// OR of the body's geoms' `contype` and `conaffinity`.
    pub body_contype: Vec<i32>,
    pub body_conaffinity: Vec<i32>,
    /// Bodies welded to the world that carry a plane, and the world when it has geoms: tested against every
    /// other collidable body.
    pub always: Vec<usize>,
    /// Bounding-sphere radius of each geom.
    pub geom_rbound: Vec<f64>,
    /// Each geom's bounding box in its own frame, centre then half-sizes (MuJoCo's `geom_aabb`; a plane's is
    /// unbounded in x and y).
    pub geom_aabb: Vec<[f64; 6]>,
    /// Whether each geom can take part in a collision (`contype` or `conaffinity` set, or in an explicit
    /// pair): the only geoms whose world boxes a step needs, and the only ones a body's sweep box spans.
    pub geom_colliding: Vec<bool>,
    /// Signatures of the explicit pairs and excluded body pairs (sorted, as `Model::pairs`/`excludes`).
    pub pair_signature: Vec<u32>,
    pub exclude_signature: Vec<u32>,
}

fn signature(b1: usize, b2: usize) -> u32 {
    let (lo, hi) = if b1 < b2 { (b1, b2) } else { (b2, b1) };
    ((lo as u32) << 16) + hi as u32
}

impl CollisionConstants {
    pub fn new(model: &Model) -> Self {
        let nbody = model.bodies.len();
        let mut weld = vec![0; nbody];
        for (b, body) in model.bodies.iter().enumerate().skip(1) {
            weld[b] = if body.joints.is_empty() { weld[body.parent] } else { b };
        }
        let parent_weld = (0..nbody).map(|b| weld[model.bodies[weld[b]].parent]).collect();
        let mut body_geoms = vec![Vec::new(); nbody];
        let mut body_contype = vec![0; nbody];
        let mut body_conaffinity = vec![0; nbody];
        let mut has_plane = vec![false; nbody];
        for (g, geom) in model.geoms.iter().enumerate() {
            body_geoms[geom.body].push(g);
            body_contype[geom.body] |= geom.contype;
            body_conaffinity[geom.body] |= geom.conaffinity;
            has_plane[geom.body] |= geom.kind == GeomKind::Plane;
        }
        let collidable = |b: usize| body_contype[b] != 0 || body_conaffinity[b] != 0;
        let always = (0..nbody)
            .filter(|&b| {
                collidable(b) && ((b == WORLD && !body_geoms[b].is_empty()) || (weld[b] == WORLD && has_plane[b]))
            })
            .collect();
        let geom_aabb: Vec<[f64; 6]> = model.geoms.iter().map(|g| geom_aabb(model, g)).collect();
        // a mesh's sphere bounds its box (MuJoCo: the distance to the box's farthest corner); a mesh whose
        // vertices were not read stays unbounded
        let geom_rbound = model
            .geoms
            .iter()
            .zip(&geom_aabb)
            .map(|(g, b)| {
                let mesh = (g.kind == GeomKind::Mesh && b[3].is_finite())
                    .then(|| (0..3).map(|k| (b[k].abs() + b[k + 3]).powi(2)).sum::<f64>().sqrt());
                geom_rbound(g.kind, &g.size, mesh)
            })
            .collect();
        let geom_body = |g: usize| model.geoms[g].body;
        let mut geom_colliding: Vec<bool> = model
            .geoms
            .iter()
            .map(|g| g.contype != 0 || g.conaffinity != 0)
            .collect();
        for p in &model.pairs {
            geom_colliding[p.geom1] = true;
            geom_colliding[p.geom2] = true;
        }
        CollisionConstants {
            pair_signature: model
                .pairs
                .iter()
                .map(|p| signature(geom_body(p.geom1), geom_body(p.geom2)))
                .collect(),
            exclude_signature: model.excludes.iter().map(|e| signature(e.body1, e.body2)).collect(),
            weld,
            parent_weld,
            body_geoms,
            body_contype,
            body_conaffinity,
            always,
            geom_rbound,
            geom_aabb,
            geom_colliding,
        }
    }

    fn collidable(&self, b: usize) -> bool {
        self.body_contype[b] != 0 || self.body_conaffinity[b] != 0
    }

    /// MuJoCo's `filterBodyPair`: true when the two bodies may not collide (welded together, or parent and
    /// child with `filterparent` on and neither welded to the world).
    fn filtered(&self, b1: usize, b2: usize, filterparent: bool) -> bool {
        let (w1, w2) = (self.weld[b1], self.weld[b2]);
        if w1 == w2 {
            return true;
        }
        filterparent && w1 != WORLD && w2 != WORLD && (w1 == self.parent_weld[b2] || w2 == self.parent_weld[b1])
    }
}

/// MuJoCo's `filterBitmask`: true when neither geom's type matches the other's affinity.
fn bitmask_filtered(t1: i32, a1: i32, t2: i32, a2: i32) -> bool {
    (t1 & a2) == 0 && (t2 & a1) == 0
}

/// What the collision stage of a step found, and its preallocated scratch.
#[derive(Debug, Clone)]
pub struct Collisions {
    pub consts: CollisionConstants,
    contacts: Vec<ContactPoint>,
    capacity: usize,
    dropped: usize,
    raw: ContactBuffer,
    scratch: CollisionScratch,
    body_pairs: Vec<u32>,
    sweep: Vec<(f64, u32)>,
    active: Vec<u32>,
    boxes: Vec<[f64; 6]>,
    /// Each colliding geom's world-aligned box this step (centre, half-sizes; see [`world_box`]); the others'
    /// are never read.
    world_boxes: Vec<[f64; 6]>,
    keys: Vec<([usize; 2], usize)>,
    reorder: Vec<ContactPoint>,
}

impl Collisions {
    /// Buffers for `model`'s contacts, at most `capacity` per step.
    pub fn new(model: &Model, capacity: usize) -> Self {
        let consts = CollisionConstants::new(model);
        let nbody = model.bodies.len();
        let pair_reserve = (nbody * nbody.saturating_sub(1) / 2).min(1 << 16);
        Collisions {
            consts,
            contacts: Vec::with_capacity(capacity),
            capacity,
            dropped: 0,
            raw: ContactBuffer::with_capacity(MAX_CONTACTS_PER_PAIR),
            scratch: CollisionScratch::for_model(model),
            body_pairs: Vec::with_capacity(pair_reserve),
            sweep: Vec::with_capacity(2 * nbody),
            active: Vec::with_capacity(nbody),
            boxes: vec![[0.0; 6]; nbody],
            world_boxes: vec![[0.0; 6]; model.geoms.len()],
            keys: Vec::with_capacity(capacity),
            reorder: Vec::with_capacity(capacity),
        }
    }

    /// The contacts of the last [`Self::detect`], in MuJoCo's order.
    pub fn contacts(&self) -> &[ContactPoint] {
        &self.contacts
    }

    /// Contacts the last detection found beyond the capacity (not kept).
    pub fn dropped(&self) -> usize {
        self.dropped
    }

    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// MuJoCo's `mj_assignMargin`: `o_margin` under `<flag override>`, else `margin`.
    fn assign_margin(model: &Model, margin: f64) -> f64 {
        if model.opt.contact.override_enabled {
            model.opt.contact.o_margin_m
        } else {
            margin
        }
    }

    /// Stage 1: the candidate body pairs into `self.body_pairs`, sorted and unique.
    fn broad_phase(&mut self, model: &Model, geom_xpos: &[Vector3<f64>], geom_xmat: &[Matrix3<f64>]) {
        let c = &self.consts;
        let filterparent = model.opt.contact.filterparent_enabled;
        self.body_pairs.clear();
        let nbody = model.bodies.len();
        for &b1 in &c.always {
            for b2 in 0..nbody {
                if b2 != b1 && c.collidable(b2) && c.weld[b2] != WORLD && !self.pair_bitmask_filtered(b1, b2) {
                    self.body_pairs.push(signature(b1, b2));
                }
            }
        }
        // Sweep and prune along the world axis over which the bodies' boxes spread most.
        let override_margin = model
            .opt
            .contact
            .override_enabled
            .then_some(0.5 * model.opt.contact.o_margin_m);
        for g in (0..self.world_boxes.len()).filter(|&g| self.consts.geom_colliding[g]) {
            self.world_boxes[g] = world_box(
                &self.consts.geom_aabb[g],
                self.consts.geom_rbound[g],
                &geom_xpos[g],
                &geom_xmat[g],
            );
        }
        self.sweep.clear();
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for b in 1..nbody {
            if !self.consts.collidable(b) || self.consts.body_geoms[b].is_empty() {
                continue;
            }
            let mut bx = [
                f64::INFINITY,
                f64::INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
                f64::NEG_INFINITY,
            ];
            for &g in self.consts.body_geoms[b]
                .iter()
                .filter(|&&g| self.consts.geom_colliding[g])
            {
                let c = &model.geoms[g].contact;
                let grow = override_margin.unwrap_or(c.margin_m) + c.gap_m;
                let wb = self.world_boxes[g];
                for k in 0..3 {
                    bx[k] = bx[k].min(wb[k] - wb[k + 3] - grow);
                    bx[k + 3] = bx[k + 3].max(wb[k] + wb[k + 3] + grow);
                }
            }
            // A NaN pose makes a box that overlaps nothing; the step reports the NaN elsewhere.
            if bx.iter().any(|v| v.is_nan()) {
                continue;
            }
            self.boxes[b] = bx;
            let centre = Vector3::new(bx[0] + bx[3], bx[1] + bx[4], bx[2] + bx[5]) * 0.5;
            lo = lo.inf(&centre);
            hi = hi.sup(&centre);
            self.sweep.push((0.0, b as u32));
        }
        let spread = hi - lo;
        let axis = if spread.x >= spread.y && spread.x >= spread.z {
            0
        } else if spread.y >= spread.z {
            1
        } else {
            2
        };
        let n = self.sweep.len();
        for i in 0..n {
            let b = self.sweep[i].1 as usize;
            self.sweep[i].0 = self.boxes[b][axis];
            self.sweep.push((self.boxes[b][axis + 3], b as u32 | 0x8000_0000));
        }
        // Starts before ends at equal coordinates, so touching boxes overlap.
        self.sweep
            .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then((a.1 >> 31).cmp(&(b.1 >> 31))));
        self.active.clear();
        for i in 0..self.sweep.len() {
            let (_, id) = self.sweep[i];
            if id & 0x8000_0000 != 0 {
                let b = id & 0x7fff_ffff;
                if let Some(k) = self.active.iter().position(|&a| a == b) {
                    self.active.swap_remove(k);
                }
                continue;
            }
            let b2 = id as usize;
            for k in 0..self.active.len() {
                let b1 = self.active[k] as usize;
                let (x, y) = (&self.boxes[b1], &self.boxes[b2]);
                let overlap = (0..3).all(|j| x[j] <= y[j + 3] && y[j] <= x[j + 3]);
                if overlap && !self.consts.filtered(b1, b2, filterparent) && !self.pair_bitmask_filtered(b1, b2) {
                    self.body_pairs.push(signature(b1, b2));
                }
            }
            self.active.push(id);
        }
        self.body_pairs.sort_unstable();
        self.body_pairs.dedup();
    }

    fn pair_bitmask_filtered(&self, b1: usize, b2: usize) -> bool {
        let c = &self.consts;
        bitmask_filtered(
            c.body_contype[b1],
            c.body_conaffinity[b1],
            c.body_contype[b2],
            c.body_conaffinity[b2],
        )
    }

    /// Stages 1–3 at the current geom poses: fills [`Self::contacts`] (cleared first).
    pub fn detect(&mut self, model: &Model, geom_xpos: &[Vector3<f64>], geom_xmat: &[Matrix3<f64>]) {
        self.contacts.clear();
        self.dropped = 0;
        if !model.opt.contact_enabled || model.bodies.len() < 2 {
            return;
        }
        self.broad_phase(model, geom_xpos, geom_xmat);
        let npair = model.pairs.len();
        let mut pairadr = 0;
        for i in 0..self.body_pairs.len() {
            let sig = self.body_pairs[i];
            let (b1, b2) = ((sig >> 16) as usize, (sig & 0xffff) as usize);
            let start = pairadr;
            let mut merged = false;
            while pairadr < npair && self.consts.pair_signature[pairadr] <= sig {
                merged |= self.consts.pair_signature[pairadr] == sig;
                let p = &model.pairs[pairadr];
                self.collide_geoms(model, p.geom1, p.geom2, Some(pairadr), geom_xpos, geom_xmat);
                pairadr += 1;
            }
            if self.pair_bitmask_filtered(b1, b2) || self.consts.exclude_signature.binary_search(&sig).is_ok() {
                continue;
            }
            let before = self.contacts.len();
            let (n1, n2) = (self.consts.body_geoms[b1].len(), self.consts.body_geoms[b2].len());
            for i1 in 0..n1 {
                for i2 in 0..n2 {
                    let (g1, g2) = (self.consts.body_geoms[b1][i1], self.consts.body_geoms[b2][i2]);
                    let explicit = merged
                        && model.pairs[start..pairadr]
                            .iter()
                            .any(|p| (p.geom1 == g1 && p.geom2 == g2) || (p.geom1 == g2 && p.geom2 == g1));
                    if !explicit {
                        self.collide_geoms(model, g1, g2, None, geom_xpos, geom_xmat);
                    }
                }
            }
            // MuJoCo's midphase (every body pair but two single-geom bodies) sorts its contacts by geom ids;
            // the sort is stable, which the running index reproduces.
            if n1 * n2 > 1 {
                self.sort_by_geoms(before);
            }
        }
        while pairadr < npair {
            let p = &model.pairs[pairadr];
            self.collide_geoms(model, p.geom1, p.geom2, Some(pairadr), geom_xpos, geom_xmat);
            pairadr += 1;
        }
    }

    /// Stage 3 for one geom pair (`mj_collideGeoms`); `pair` is the explicit pair's index.
    fn collide_geoms(
        &mut self,
        model: &Model,
        mut g1: usize,
        mut g2: usize,
        pair: Option<usize>,
        geom_xpos: &[Vector3<f64>],
        geom_xmat: &[Matrix3<f64>],
    ) {
        if model.geoms[g1].kind > model.geoms[g2].kind {
            std::mem::swap(&mut g1, &mut g2);
        }
        let (k1, k2) = (model.geoms[g1].kind, model.geoms[g2].kind);
        if k1 == GeomKind::Plane && k2 == GeomKind::Plane {
            return;
        }
        if pair.is_none() {
            let (a, b) = (&model.geoms[g1], &model.geoms[g2]);
            if bitmask_filtered(a.contype, a.conaffinity, b.contype, b.conaffinity) {
                return;
            }
        }
        // MuJoCo 4.0.1: a dynamic pair's margin and gap are the sums of its geoms' (a pair's its own), contacts
        // are detected within margin + gap and make rows within margin
        let (margin, gap) = match pair {
            Some(p) => (
                Self::assign_margin(model, model.pairs[p].margin_m),
                model.pairs[p].gap_m,
            ),
            None => {
                let (a, b) = (&model.geoms[g1].contact, &model.geoms[g2].contact);
                (Self::assign_margin(model, a.margin_m + b.margin_m), a.gap_m + b.gap_m)
            }
        };
        let detect = margin + gap;
        if self.sphere_filtered(model, g1, g2, detect, geom_xpos, geom_xmat) || self.box_filtered(g1, g2, detect) {
            return;
        }
        let collision_geom = |g: usize| {
            let geom = &model.geoms[g];
            CollisionGeom {
                kind: geom.kind,
                pose: GeomPose {
                    pos_m: geom_xpos[g],
                    rot: geom_xmat[g],
                    size: Vector3::from(geom.size),
                },
                hull: geom.mesh.and_then(|m| model.meshes[m].hull.as_deref()),
            }
        };
        let (c1, c2) = (collision_geom(g1), collision_geom(g2));
        self.raw.clear();
        let found = narrow::collide(&c1, &c2, detect, &model.opt.contact, &mut self.scratch, &mut self.raw);
        if found == 0 {
            return;
        }
        let params = match pair {
            Some(p) => {
                let p = &model.pairs[p];
                PairParams {
                    condim: p.condim,
                    friction: p.friction,
                    solref: p.solref,
                    solreffriction: p.solreffriction,
                    solimp: p.solimp,
                }
            }
            None => mix_params(model, g1, g2),
        };
        let o = &model.opt.contact;
        let (solref, solreffriction, solimp, friction_src) = if o.override_enabled {
            (o.o_solref, o.o_solref, o.o_solimp, o.o_friction)
        } else {
            (params.solref, params.solreffriction, params.solimp, params.friction)
        };
        let friction = friction_src.map(|f| f.max(MIN_MU));
        let includemargin_m = margin;
        for k in 0..found {
            let c: Contact = self.raw.as_slice()[k];
            if self.contacts.len() >= self.capacity {
                self.dropped += 1;
                continue;
            }
            self.contacts.push(ContactPoint {
                geom: [g1, g2],
                dist_m: c.dist_m,
                pos_m: c.pos_m,
                frame: Matrix3::from_row_slice(&c.frame()),
                includemargin_m,
                condim: params.condim,
                friction,
                solref,
                solreffriction,
                solimp,
                excluded: c.dist_m >= includemargin_m,
            });
        }
    }

    /// Stable sort of the contacts from `start` on by (geom 0, geom 1), allocation-free: keys with the running
    /// index (so equal geoms keep their order), sorted, then the contacts permuted through the scratch copy.
    fn sort_by_geoms(&mut self, start: usize) {
        let run = &self.contacts[start..];
        if run.windows(2).all(|w| w[0].geom <= w[1].geom) {
            return;
        }
        self.keys.clear();
        self.keys.extend(run.iter().enumerate().map(|(i, c)| (c.geom, i)));
        self.keys.sort_unstable();
        self.reorder.clear();
        self.reorder.extend(self.keys.iter().map(|&(_, i)| run[i]));
        self.contacts.truncate(start);
        self.contacts.extend_from_slice(&self.reorder);
    }

    /// True when the two geoms' world-aligned boxes (this step's, from their frames' boxes) are more than
    /// `margin` apart along a world axis: then the geoms are too, and no collider would find a contact. A
    /// plane, or a geom without a bounded box, is never filtered here.
    fn box_filtered(&self, g1: usize, g2: usize, margin: f64) -> bool {
        let (a, b) = (&self.world_boxes[g1], &self.world_boxes[g2]);
        let plane = self.consts.geom_rbound[g1] == 0.0 || self.consts.geom_rbound[g2] == 0.0;
        if plane || !(a[3..].iter().chain(&b[3..]).all(|h| h.is_finite())) {
            return false;
        }
        (0..3).any(|k| a[k] + a[k + 3] + margin < b[k] - b[k + 3] || b[k] + b[k + 3] + margin < a[k] - a[k + 3])
    }

    /// MuJoCo's `mj_filterSphere`: true when the bounding spheres (grown by `margin`) are apart, or a plane's
    /// other geom lies beyond its bound in front of the plane.
    fn sphere_filtered(
        &self,
        model: &Model,
        g1: usize,
        g2: usize,
        margin: f64,
        geom_xpos: &[Vector3<f64>],
        geom_xmat: &[Matrix3<f64>],
    ) -> bool {
        let (r1, r2) = (self.consts.geom_rbound[g1], self.consts.geom_rbound[g2]);
        if r1 > 0.0 && r2 > 0.0 {
            let bound = r1 + r2 + margin;
            return (geom_xpos[g1] - geom_xpos[g2]).norm_squared() > bound * bound;
        }
        let plane_far = |p: usize, g: usize, r: f64| {
            model.geoms[p].kind == GeomKind::Plane
                && r > 0.0
                && (geom_xpos[g] - geom_xpos[p]).dot(&geom_xmat[p].column(2)) > margin + r
        };
        plane_far(g1, g2, r2) || plane_far(g2, g1, r1)
    }
}
