//! The narrow phase's dispatch: for two geoms, MuJoCo 4.0.1's collider for their types (the table
//! `mjCOLLISIONFUNC` of `engine_collision_driver.c`, without height fields and SDFs), called as MuJoCo's
//! driver calls it (with the pair's margin plus gap as `margin`):
//!
//! | g1 \ g2   | sphere          | capsule         | ellipsoid    | cylinder        | box          | mesh         |
//! |-----------|-----------------|-----------------|--------------|-----------------|--------------|--------------|
//! | plane     | plane_sphere    | plane_capsule   | plane_convex | plane_cylinder  | plane_box    | plane_convex |
//! | sphere    | sphere_sphere   | sphere_capsule  | convex       | sphere_cylinder | sphere_box   | convex       |
//! | capsule   |                 | capsule_capsule | convex       | convex          | capsule_box  | convex       |
//! | ellipsoid |                 |                 | convex       | convex          | convex       | convex       |
//! | cylinder  |                 |                 |              | convex          | convex       | convex       |
//! | box       |                 |                 |              |                 | box_box      | convex       |
//! | mesh      |                 |                 |              |                 |              | convex       |
//!
//! Plane–plane gives nothing (MuJoCo does not collide them). The caller orders the pair so that
//! `g1.kind <= g2.kind` (MuJoCo's order); the normals point from `g1` to `g2`.

use super::convex::{convex_convex, plane_convex};
use super::gjk::CcdScratch;
use super::{ContactBuffer, GeomPose, boxes, primitive};
use crate::geometry::hull::ConvexHull;
use crate::model::{ContactOptions, GeomKind, Model};

/// A geom as the narrow phase sees it: its type, world pose and size (MuJoCo's `geom_xpos`, `geom_xmat`,
/// `geom_size`), and for a mesh its collision data (vertices in the geom frame).
#[derive(Debug, Clone, Copy)]
pub struct CollisionGeom<'a> {
    pub kind: GeomKind,
    pub pose: GeomPose,
    /// The mesh's hull ([`crate::model::Mesh::hull`]); `None` for primitives (a mesh without one collides as a
    /// point at its origin).
    pub hull: Option<&'a ConvexHull>,
}

/// The working memory of the convex collider, sized once so that [`collide`] allocates nothing: the EPA
/// polytope for `ccd_iterations` expansions (MuJoCo's `mjc_ccdSize` buffer) and the clipping polygons of the
/// model's meshes. Make it with [`Self::for_model`] (or [`Self::new`]) when the model is loaded and reuse it for
/// every pair of every step. Collisions with more EPA iterations than it holds run with the iterations it
/// holds (MuJoCo's own cap is 1000); polygons larger than it holds are cut to its size — neither happens with
/// a scratch made for the model and options in use.
#[derive(Debug, Clone)]
pub struct CollisionScratch {
    pub(crate) ccd: CcdScratch,
}

impl CollisionScratch {
    /// Room for `opt.ccd_iterations` EPA iterations and meshes with polygons of at most
    /// `max_polygon_vertices` vertices and vertices on at most `max_vertex_degree` polygons (MuJoCo's
    /// `npolygonmax`, `nmeshdegmax`).
    pub fn new(opt: &ContactOptions, max_polygon_vertices: usize, max_vertex_degree: usize) -> Self {
        CollisionScratch {
            ccd: CcdScratch::new(opt.ccd_iterations, max_polygon_vertices, max_vertex_degree),
        }
    }

    /// The last convex collision's GJK iterations, EPA iterations, EPA status and witness count (diagnostics).
    #[doc(hidden)]
    pub fn debug_stats(&self) -> (usize, usize, i32, usize) {
        self.ccd.debug_stats()
    }

    /// Sized for `model`'s contact options and meshes.
    pub fn for_model(model: &Model) -> Self {
        let hulls = model.meshes.iter().filter_map(|m| m.hull.as_deref());
        let (poly, deg) = hulls.fold((0, 0), |(p, d), h| {
            (p.max(h.max_polygon_vertices()), d.max(h.max_vertex_degree()))
        });
        CollisionScratch::new(&model.opt.contact, poly, deg)
    }
}

/// Whether MuJoCo collides geoms of these types (`k1 ≤ k2`) with a closed-form collider (primitive or box),
/// rather than through the convex path (GJK/EPA, multi-contact clipping, plane–convex).
pub fn is_closed_form(k1: GeomKind, k2: GeomKind) -> bool {
    use GeomKind::*;
    matches!(
        (k1, k2),
        (Plane, Sphere | Capsule | Cylinder | Box)
            | (Sphere, Sphere | Capsule | Cylinder | Box)
            | (Capsule, Capsule | Box)
            | (Box, Box)
    )
}

/// Whether some geom pair of `model` that may collide (`contype`/`conaffinity` allow it, on different bodies, or
/// an explicit pair) goes through the convex path ([`is_closed_form`] false).
pub fn uses_convex_path(model: &Model) -> bool {
    let collidable: Vec<&crate::model::Geom> = model
        .geoms
        .iter()
        .filter(|g| g.contype != 0 || g.conaffinity != 0)
        .collect();
    let mut kinds: Vec<(GeomKind, i32, i32)> = Vec::new();
    for g in &collidable {
        match kinds.iter_mut().find(|k| k.0 == g.kind) {
            Some(k) => {
                k.1 |= g.contype;
                k.2 |= g.conaffinity;
            }
            None => kinds.push((g.kind, g.contype, g.conaffinity)),
        }
    }
    let convex = |a: GeomKind, b: GeomKind| {
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        !(a == GeomKind::Plane && b == GeomKind::Plane) && !is_closed_form(a, b)
    };
    kinds.iter().any(|a| {
        kinds
            .iter()
            .any(|b| ((a.1 & b.2) != 0 || (b.1 & a.2) != 0) && convex(a.0, b.0))
    }) || model
        .pairs
        .iter()
        .any(|p| convex(model.geoms[p.geom1].kind, model.geoms[p.geom2].kind))
}

fn finite(g: &CollisionGeom) -> bool {
    let p = &g.pose;
    p.pos_m.iter().all(|x| x.is_finite()) && p.rot.iter().all(|x| x.is_finite()) && p.size.iter().all(|x| x.is_finite())
}

/// The contacts of `g1` and `g2` (`g1.kind <= g2.kind`) within `margin` (m), appended to `out` in MuJoCo's
/// order by MuJoCo's collider for the pair (module docs); returns how many were appended. `opt` gives
/// `multiccd`, `ccd_iterations` and `ccd_tolerance`; `scratch` is the convex collider's memory (made once,
/// [`CollisionScratch::for_model`]). Nothing is allocated. A pair out of order, plane–plane, or a geom with a
/// non-finite pose or size gives no contact.
pub fn collide(
    g1: &CollisionGeom,
    g2: &CollisionGeom,
    margin: f64,
    opt: &ContactOptions,
    scratch: &mut CollisionScratch,
    out: &mut ContactBuffer,
) -> usize {
    use GeomKind::*;
    if !finite(g1) || !finite(g2) || !margin.is_finite() {
        return 0;
    }
    let (p1, p2) = (&g1.pose, &g2.pose);
    match (g1.kind, g2.kind) {
        (Plane, Sphere) => primitive::plane_sphere(p1, p2, margin, out),
        (Plane, Capsule) => primitive::plane_capsule(p1, p2, margin, out),
        (Plane, Cylinder) => primitive::plane_cylinder(p1, p2, margin, out),
        (Plane, Box) => primitive::plane_box(p1, p2, margin, out),
        (Plane, Ellipsoid | Mesh) => plane_convex(g1, g2, margin, out),
        (Sphere, Sphere) => primitive::sphere_sphere(p1, p2, margin, out),
        (Sphere, Capsule) => primitive::sphere_capsule(p1, p2, margin, out),
        (Sphere, Cylinder) => primitive::sphere_cylinder(p1, p2, margin, out),
        (Sphere, Box) => boxes::sphere_box(p1, p2, margin, out),
        (Capsule, Capsule) => primitive::capsule_capsule(p1, p2, margin, out),
        (Capsule, Box) => boxes::capsule_box(p1, p2, margin, out),
        (Box, Box) => boxes::box_box(p1, p2, margin, out),
        (Plane, Plane) => 0,
        (a, b) if (a as u8) <= (b as u8) && a != Plane => convex_convex(g1, g2, margin, opt, &mut scratch.ccd, out),
        _ => 0,
    }
}
