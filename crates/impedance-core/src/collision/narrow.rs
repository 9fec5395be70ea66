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

#[cfg(test)]
mod tests {
    //! Closed forms through the dispatch (resting, penetrating, apart beyond the margin and within it) for the
    //! colliders the table sends to cylinders and to the convex path, and degenerate input for every pair.
    use super::*;
    use crate::collision::Contact;
    use nalgebra::{Matrix3, Rotation3, Vector3};

    fn geom(kind: GeomKind, pos: [f64; 3], rot: Matrix3<f64>, size: [f64; 3]) -> CollisionGeom<'static> {
        CollisionGeom {
            kind,
            pose: GeomPose {
                pos_m: Vector3::from(pos),
                rot,
                size: Vector3::from(size),
            },
            hull: None,
        }
    }

    fn opt(multiccd: bool) -> ContactOptions {
        ContactOptions {
            multiccd_enabled: multiccd,
            ..ContactOptions::default()
        }
    }

    fn run(g1: &CollisionGeom, g2: &CollisionGeom, margin: f64, multiccd: bool) -> Vec<Contact> {
        let o = opt(multiccd);
        let mut scratch = CollisionScratch::new(&o, 16, 8);
        let mut out = ContactBuffer::with_capacity(64);
        let n = collide(g1, g2, margin, &o, &mut scratch, &mut out);
        assert_eq!(n, out.len());
        out.as_slice().to_vec()
    }

    fn near(a: Vector3<f64>, b: [f64; 3], tol: f64) -> bool {
        (a - Vector3::from(b)).amax() <= tol
    }

    fn unit_cube() -> ConvexHull {
        let mut v = Vec::new();
        // half-size 1/8: exact in single precision, as MuJoCo stores mesh vertices
        for &x in &[-0.125, 0.125] {
            for &y in &[-0.125, 0.125] {
                for &z in &[-0.125, 0.125] {
                    v.push([x, y, z]);
                }
            }
        }
        ConvexHull::from_vertices(&v).expect("a cube has a hull")
    }

    const ID: fn() -> Matrix3<f64> = Matrix3::identity;

    #[test]
    fn plane_plane_and_out_of_order_pairs_give_nothing() {
        let p = geom(GeomKind::Plane, [0.0; 3], ID(), [0.0; 3]);
        assert!(run(&p, &p, 1.0, true).is_empty());
        let s = geom(GeomKind::Sphere, [0.0; 3], ID(), [0.1, 0.0, 0.0]);
        let b = geom(GeomKind::Box, [0.0; 3], ID(), [0.1; 3]);
        assert!(run(&b, &s, 0.0, true).is_empty(), "the caller orders the pair");
        assert_eq!(run(&s, &b, 0.0, true).len(), 1);
    }

    #[test]
    fn a_cylinder_on_a_plane_upright_and_lying() {
        let floor = geom(GeomKind::Plane, [0.0; 3], ID(), [0.0; 3]);
        // upright, 1 cm into the floor: three rim points of the bottom cap, 120° apart
        let c = geom(GeomKind::Cylinder, [0.0, 0.0, 0.19], ID(), [0.1, 0.2, 0.0]);
        let k = run(&floor, &c, 0.0, false);
        assert_eq!(k.len(), 3, "{k:?}");
        for c in &k {
            assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
            assert!((c.pos_m.z + 0.005).abs() <= 1e-15);
            assert!(((c.pos_m.x.powi(2) + c.pos_m.y.powi(2)).sqrt() - 0.1).abs() <= 1e-15);
            assert!(near(c.normal, [0.0, 0.0, 1.0], 0.0));
        }
        // lying along x, 1 cm deep: the lowest rim point of each cap
        let lying = Rotation3::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2).into_inner();
        let c = geom(GeomKind::Cylinder, [0.0, 0.0, 0.09], lying, [0.1, 0.2, 0.0]);
        let k = run(&floor, &c, 0.0, false);
        assert_eq!(k.len(), 2, "{k:?}");
        for c in &k {
            assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
            assert!((c.pos_m.x.abs() - 0.2).abs() <= 1e-15 && c.pos_m.y.abs() <= 1e-15);
        }
        // 2 cm above: nothing, unless the margin reaches
        let c = geom(GeomKind::Cylinder, [0.0, 0.0, 0.22], ID(), [0.1, 0.2, 0.0]);
        assert!(run(&floor, &c, 0.0, false).is_empty());
        let k = run(&floor, &c, 0.03, false);
        assert_eq!(k.len(), 3);
        assert!((k[0].dist_m - 0.02).abs() <= 1e-15);
    }

    #[test]
    fn a_sphere_against_a_cylinder_side_cap_and_rim() {
        let cyl = geom(GeomKind::Cylinder, [0.0; 3], ID(), [0.1, 0.2, 0.0]);
        let sphere = |p: [f64; 3]| geom(GeomKind::Sphere, p, ID(), [0.05, 0.0, 0.0]);
        // the side, 1 cm deep: normal from the sphere into the cylinder
        let k = run(&sphere([0.14, 0.0, 0.0]), &cyl, 0.0, false);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-15, "{}", k[0].dist_m);
        assert!(near(k[0].normal, [-1.0, 0.0, 0.0], 1e-15));
        assert!(near(k[0].pos_m, [0.095, 0.0, 0.0], 1e-15), "{:?}", k[0].pos_m);
        // the top cap
        let k = run(&sphere([0.03, 0.02, 0.24]), &cyl, 0.0, false);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-15, "{}", k[0].dist_m);
        assert!(near(k[0].normal, [0.0, 0.0, -1.0], 1e-15));
        assert!(near(k[0].pos_m, [0.03, 0.02, 0.195], 1e-15), "{:?}", k[0].pos_m);
        // beyond the rim, on its diagonal: 4 cm from the rim circle
        let d = 0.04 / std::f64::consts::SQRT_2;
        let k = run(&sphere([0.1 + d, 0.0, 0.2 + d]), &cyl, 0.0, false);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-15, "{}", k[0].dist_m);
        // 2 cm beside: only within a margin
        assert!(run(&sphere([0.17, 0.0, 0.0]), &cyl, 0.0, false).is_empty());
        let k = run(&sphere([0.17, 0.0, 0.0]), &cyl, 0.03, false);
        assert!((k[0].dist_m - 0.02).abs() <= 1e-15);
    }

    #[test]
    fn an_ellipsoid_on_a_plane_and_a_sphere_at_its_pole() {
        let floor = geom(GeomKind::Plane, [0.0; 3], ID(), [0.0; 3]);
        let e = geom(GeomKind::Ellipsoid, [0.0, 0.0, 0.29], ID(), [0.1, 0.2, 0.3]);
        let k = run(&floor, &e, 0.0, true);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-15, "{}", k[0].dist_m);
        assert!(near(k[0].pos_m, [0.0, 0.0, -0.005], 1e-15), "{:?}", k[0].pos_m);
        // GJK/EPA: a sphere 1 cm into the ellipsoid's top, at 2 cm within a margin
        let e = geom(GeomKind::Ellipsoid, [0.0; 3], ID(), [0.1, 0.2, 0.3]);
        let s = geom(GeomKind::Sphere, [0.0, 0.0, 0.34], ID(), [0.05, 0.0, 0.0]);
        let k = run(&s, &e, 0.0, true);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-12, "{}", k[0].dist_m);
        assert!(near(k[0].normal, [0.0, 0.0, -1.0], 1e-12));
        assert!(near(k[0].pos_m, [0.0, 0.0, 0.295], 1e-12), "{:?}", k[0].pos_m);
        let s = geom(GeomKind::Sphere, [0.0, 0.0, 0.37], ID(), [0.05, 0.0, 0.0]);
        assert!(run(&s, &e, 0.0, true).is_empty());
        let k = run(&s, &e, 0.03, true);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m - 0.02).abs() <= 1e-12, "{}", k[0].dist_m);
    }

    #[test]
    fn flat_faces_resting_give_four_contacts_with_multiccd_one_without() {
        let cube = unit_cube();
        let floor = geom(GeomKind::Plane, [0.0; 3], ID(), [0.0; 3]);
        // a mesh cube 1 cm into the floor: four bottom corners (MuJoCo's plane–mesh)
        let mut m = geom(GeomKind::Mesh, [0.0, 0.0, 0.115], ID(), [0.0; 3]);
        m.hull = Some(&cube);
        let k = run(&floor, &m, 0.0, false);
        assert_eq!(k.len(), 4, "{k:?}");
        for c in &k {
            assert!((c.dist_m + 0.01).abs() <= 1e-15, "{}", c.dist_m);
            assert!((c.pos_m.x.abs() - 0.125).abs() <= 1e-15 && (c.pos_m.y.abs() - 0.125).abs() <= 1e-15);
        }
        // a cylinder standing 1 cm into a box (GJK/EPA): one contact, or with multiccd four points of its
        // bottom cap clipped against the box's top face
        let b = geom(GeomKind::Box, [0.0; 3], ID(), [0.5, 0.5, 0.1]);
        let c = geom(GeomKind::Cylinder, [0.0, 0.0, 0.19], ID(), [0.05, 0.1, 0.0]);
        let k = run(&c, &b, 0.0, false);
        assert_eq!(k.len(), 1);
        assert!((k[0].dist_m + 0.01).abs() <= 1e-12, "{}", k[0].dist_m);
        assert!(near(k[0].normal, [0.0, 0.0, -1.0], 1e-12), "{:?}", k[0].normal);
        let k = run(&c, &b, 0.0, true);
        assert_eq!(k.len(), 4, "{k:?}");
        for c in &k {
            assert!((c.dist_m + 0.01).abs() <= 1e-12, "{}", c.dist_m);
            assert!((c.pos_m.z - 0.095).abs() <= 1e-12, "{:?}", c.pos_m);
            assert!(((c.pos_m.x.powi(2) + c.pos_m.y.powi(2)).sqrt() - 0.05).abs() <= 1e-12);
        }
        // a mesh cube on the box, apart by 2 cm: none, within a 3 cm margin its four corners at +2 cm
        let mut m = geom(GeomKind::Mesh, [0.0, 0.0, 0.245], ID(), [0.0; 3]);
        m.hull = Some(&cube);
        assert!(run(&b, &m, 0.0, true).is_empty());
        let k = run(&b, &m, 0.03, true);
        assert_eq!(k.len(), 4, "{k:?}");
        for c in &k {
            assert!((c.dist_m - 0.02).abs() <= 1e-12, "{}", c.dist_m);
            assert!(near(c.normal, [0.0, 0.0, 1.0], 1e-12));
        }
    }

    #[test]
    fn the_frame_is_mujocos_make_frame() {
        let c = |n: [f64; 3], t: [f64; 3]| Contact {
            dist_m: 0.0,
            pos_m: Vector3::zeros(),
            normal: Vector3::from(n),
            tangent_hint: Vector3::from(t),
        };
        // normal z: first tangent y (the normal's y is small), second z × y = −x
        assert_eq!(
            c([0.0, 0.0, 1.0], [0.0; 3]).frame(),
            [0.0, 0.0, 1.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0]
        );
        // normal y: first tangent z, second y × z = x
        assert_eq!(
            c([0.0, 1.0, 0.0], [0.0; 3]).frame(),
            [0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0]
        );
        // a capsule's axis as the hint, made orthogonal to the normal
        let f = c([0.0, 0.0, 1.0], [1.0, 0.0, 0.5]).frame();
        assert_eq!(&f[3..6], &[1.0, 0.0, 0.0]);
        assert_eq!(&f[6..9], &[0.0, 1.0, 0.0]);
        // a zero normal becomes x
        assert_eq!(&c([0.0; 3], [0.0; 3]).frame()[0..3], &[1.0, 0.0, 0.0]);
    }

    #[test]
    fn degenerate_geoms_never_panic() {
        let cube = unit_cube();
        let kinds = [
            GeomKind::Plane,
            GeomKind::Sphere,
            GeomKind::Capsule,
            GeomKind::Ellipsoid,
            GeomKind::Cylinder,
            GeomKind::Box,
            GeomKind::Mesh,
        ];
        let turned = Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let poses: Vec<([f64; 3], Matrix3<f64>, [f64; 3])> = vec![
            ([0.0; 3], ID(), [0.0; 3]),                      // zero size, coincident centres
            ([0.0; 3], ID(), [0.1, 0.2, 0.3]),               // coincident centres
            ([0.0; 3], turned, [0.1, 0.2, 0.3]),             // coincident, turned
            ([1e-300, 0.0, 0.0], ID(), [1e-300; 3]),         // tiny
            ([1e300, 0.0, 0.0], ID(), [1e300; 3]),           // huge
            ([f64::NAN, 0.0, 0.0], ID(), [0.1; 3]),          // NaN position
            ([0.0; 3], ID() * f64::NAN, [0.1; 3]),           // NaN frame
            ([0.0; 3], ID(), [f64::INFINITY, 0.1, 0.1]),     // infinite size
            ([0.0, 0.0, f64::NEG_INFINITY], ID(), [0.1; 3]), // infinite position
            ([0.01, 0.0, 0.0], ID() * 0.0, [0.1; 3]),        // zero frame
        ];
        let mut rng = fastrand::Rng::with_seed(20);
        for (i, &k1) in kinds.iter().enumerate() {
            for &k2 in &kinds[i..] {
                for (p1, r1, s1) in &poses {
                    for (p2, r2, s2) in &poses {
                        let mut g1 = geom(k1, *p1, *r1, *s1);
                        let mut g2 = geom(k2, *p2, *r2, *s2);
                        if k1 == GeomKind::Mesh {
                            g1.hull = Some(&cube);
                        }
                        if k2 == GeomKind::Mesh {
                            g2.hull = Some(&cube);
                        }
                        let finite = [p1, p2, s1, s2].iter().all(|v| v.iter().all(|x| x.is_finite()))
                            && r1.iter().chain(r2.iter()).all(|x| x.is_finite());
                        for multiccd in [false, true] {
                            let k = run(&g1, &g2, 0.01 * rng.f64(), multiccd);
                            assert!(finite || k.is_empty(), "{k1:?}-{k2:?}: {k:?}");
                        }
                    }
                }
            }
        }
    }
}
