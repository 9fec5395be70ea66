//! `<geom>` (primitive and mesh, sizes, fitting, mass and inertia contributions) and `<site>`.

use super::Builder;
use crate::mjcf::defaults::ClassDef;
use crate::mjcf::error::MjcfError;
use crate::mjcf::inertia::{self, Part};
use crate::mjcf::orientation as ori;
use crate::mjcf::parse::{AttrVal, Elem, Node, at, check_attrs};
use crate::model::{Geom, GeomKind, Site, WORLD};
use nalgebra::{UnitQuaternion, Vector3};

impl<'a, 'c> Builder<'a, 'c> {
    /// `fromto` on capsule/cylinder/box/ellipsoid: centre, orientation (z along the segment) and half-length.
    pub(super) fn fromto(&self, a: &AttrVal<'a>) -> Result<(Vector3<f64>, UnitQuaternion<f64>, f64), MjcfError> {
        let v = self.ctx.floats(a, 6, 6)?;
        let from = Vector3::new(v[0], v[1], v[2]);
        let to = Vector3::new(v[3], v[4], v[5]);
        // MuJoCo points the frame's z axis from `to` towards `from`.
        let d = from - to;
        let q = ori::from_zaxis([d.x, d.y, d.z]).ok_or_else(|| self.ctx.bad(a, "the two points coincide"))?;
        Ok(((from + to) * 0.5, q, d.norm() * 0.5))
    }

    pub(super) fn geom(
        &mut self,
        n: Node<'a>,
        body: usize,
        childclass: Option<&'c ClassDef<'a>>,
    ) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "geom");
        let e = Elem::new(n, "geom", self.class_of(n, childclass)?);
        let type_attr = e.get("type");
        let kind = match type_attr {
            Some(a) => {
                const T: [&str; 9] = [
                    "plane",
                    "sphere",
                    "capsule",
                    "ellipsoid",
                    "cylinder",
                    "box",
                    "mesh",
                    "hfield",
                    "sdf",
                ];
                match self.ctx.keyword(&a, &T)? {
                    0 => GeomKind::Plane,
                    1 => GeomKind::Sphere,
                    2 => GeomKind::Capsule,
                    3 => GeomKind::Ellipsoid,
                    4 => GeomKind::Cylinder,
                    5 => GeomKind::Box,
                    6 => GeomKind::Mesh,
                    _ => {
                        let e = self.ctx.unsupported(
                            a.pos,
                            a.element,
                            Some("type"),
                            format!("geom type '{}'", a.value.trim()),
                        );
                        self.refuse(e);
                        return Ok(());
                    }
                }
            }
            None => GeomKind::Sphere,
        };
        let name = self.unique("geom", e.own("name"))?;
        let mut size = [0.0; 3];
        let size_attr = e.get("size");
        if let Some(a) = size_attr {
            for (s, v) in size.iter_mut().zip(self.ctx.floats(&a, 1, 3)?) {
                *s = v;
            }
        }
        let (mut pos, mut quat) = self.frame(&e)?;
        let fromto = e.get("fromto");
        if let Some(a) = fromto
            && e.get("mesh").is_none()
        {
            let (p, q, half) = match kind {
                GeomKind::Capsule | GeomKind::Cylinder | GeomKind::Box | GeomKind::Ellipsoid => self.fromto(&a)?,
                _ => {
                    return Err(self
                        .ctx
                        .bad(&a, "fromto needs a capsule, cylinder, box or ellipsoid geom"));
                }
            };
            pos = p;
            quat = q;
            match kind {
                GeomKind::Capsule | GeomKind::Cylinder => size[1] = half,
                // As MuJoCo: the cross-section of a box or ellipsoid along fromto is square / circular.
                _ => {
                    size[1] = size[0];
                    size[2] = half;
                }
            }
        }
        // A mesh geom sits at its pose composed with the mesh's inertial frame; a primitive with a `mesh` is fitted
        // to it (MuJoCo `mjCGeom::Compile`, `mjCMesh::FitGeom`). `absent`: the mesh file is not there.
        let mut mesh = None;
        let mut absent = None;
        match e.get("mesh") {
            Some(a) => {
                crate::model::work::tick(1);
                let idx = self
                    .index
                    .meshes
                    .get(a.value)
                    .copied()
                    .ok_or_else(|| self.ctx.bad(&a, format!("unknown mesh '{}'", a.value)))?;
                if let Some(f) = fromto {
                    return Err(self.ctx.bad(&f, "fromto cannot be used with a mesh geom (MuJoCo)"));
                }
                if kind == GeomKind::Plane {
                    return Err(self.ctx.bad(&a, "a plane cannot be fitted to a mesh (MuJoCo)"));
                }
                match self.mesh_processed(idx)? {
                    Some(p) => {
                        let mut mesh_pos = p.pos;
                        if kind != GeomKind::Mesh {
                            let fitscale = self.f64_or(&e, "fitscale", 1.0)?;
                            let (s, mp) = crate::mjcf::meshinertia::fit(kind, &p, self.comp.fitaabb, fitscale, size);
                            size = s;
                            mesh_pos = mp;
                        }
                        pos += quat * mesh_pos;
                        quat *= p.unit_quat();
                    }
                    None => absent = Some(idx),
                }
                if kind == GeomKind::Mesh {
                    mesh = Some(idx);
                }
            }
            None if kind == GeomKind::Mesh => {
                return Err(self.ctx.invalid_node(n, "a mesh geom needs a 'mesh' attribute"));
            }
            None => {}
        }
        let (pos, quat) = self.framed(pos, quat);
        // Sizes a primitive needs, which must be positive (unknown for a primitive fitted to an absent mesh).
        let needed = match kind {
            GeomKind::Sphere => 1,
            GeomKind::Capsule | GeomKind::Cylinder => 2,
            GeomKind::Box | GeomKind::Ellipsoid => 3,
            GeomKind::Plane | GeomKind::Mesh => 0,
        };
        let fitted = e.get("mesh").is_some() && kind != GeomKind::Mesh;
        if let Some(k) = size.iter().take(needed).position(|s| *s <= 0.0)
            && absent.is_none()
        {
            let msg = if fitted {
                format!("size[{k}] of a {kind:?} geom fitted to its mesh is not positive")
            } else {
                format!("size[{k}] of a {kind:?} geom must be positive")
            };
            return Err(match size_attr {
                Some(a) if !fitted => self.ctx.bad(&a, msg),
                _ if fitted => self.ctx.invalid_node(n, msg),
                _ => self.ctx.invalid_node(n, format!("{msg} (no 'size' given)")),
            });
        }
        if kind == GeomKind::Plane
            && size.iter().any(|s| *s < 0.0)
            && let Some(a) = size_attr
        {
            return Err(self.ctx.bad(&a, "plane sizes must be non-negative"));
        }
        let material = match e.get("material") {
            Some(a) => Some(
                self.index
                    .materials
                    .get(a.value)
                    .copied()
                    .ok_or_else(|| self.ctx.bad(&a, format!("unknown material '{}'", a.value)))?,
            ),
            None => None,
        };
        let int_or = |s: &Self, name: &str, d: i32| -> Result<i32, MjcfError> {
            match e.get(name) {
                Some(a) => s.ctx.int(&a),
                None => Ok(d),
            }
        };
        if let Some(a) = e.get("fluidshape")
            && self.ctx.keyword(&a, &["none", "ellipsoid"])? == 1
        {
            return Err(self.ctx.unsupported(
                a.pos,
                "geom",
                Some("fluidshape"),
                "fluidshape=\"ellipsoid\" (MuJoCo's ellipsoid fluid model; only the inertia-box model is implemented)",
            ));
        }
        let group = int_or(self, "group", 0)?;
        let contype = int_or(self, "contype", 1)?;
        let conaffinity = int_or(self, "conaffinity", 1)?;
        // As MuJoCo 4.0.1 (`mjCMesh::MakeGraph`): a mesh a colliding geom uses needs a 3-D convex hull.
        if kind == GeomKind::Mesh
            && (contype != 0 || conaffinity != 0)
            && let Some(m) = mesh
            && let Some(Some(Some(p))) = self.mesh_proc.get(m)
            && let Err(why) = &p.hull
        {
            let shown = self.files.shown(&self.mesh_dir.join(&self.meshes[m].file));
            let msg = format!(
                "mesh '{}' ({shown}) has {why} (MuJoCo refuses a mesh that a colliding geom uses; \
                 contype=\"0\" conaffinity=\"0\" makes the geom visual only)",
                self.meshes[m].name
            );
            return Err(match e.get("mesh") {
                Some(a) => self.ctx.bad(&a, msg),
                None => self.ctx.invalid_node(n, msg),
            });
        }
        let rgba = self.rgba(&e, [0.5, 0.5, 0.5, 1.0])?;
        let mass_attr = e.get("mass");
        let mass = match mass_attr {
            Some(a) => {
                let m = self.ctx.float(&a)?;
                if m < 0.0 {
                    return Err(self.ctx.bad(&a, "mass must be non-negative"));
                }
                Some(m)
            }
            None => None,
        };
        let density = self.nonneg(&e, "density", 1000.0)?;
        let (g0, g1) = self.comp.inertiagrouprange;
        if body != WORLD && group >= g0 && group <= g1 {
            match kind {
                // Reported only if the body ends up taking its inertia from geoms (see finish_inertias).
                _ if absent.is_some() => {
                    if mass != Some(0.0)
                        && let (Some(m), Some(list)) = (absent, self.mesh_missing.get_mut(body))
                        && !list.contains(&m)
                    {
                        list.push(m);
                    }
                }
                GeomKind::Mesh => {
                    if let Some(p) = mesh.and_then(|m| self.mesh_proc.get(m).cloned().flatten().flatten()) {
                        let (m, diag) = crate::mjcf::meshinertia::geom_mass_inertia(&p, mass, density);
                        if let Some(parts) = self.parts.get_mut(body) {
                            parts.push(Part {
                                mass: m,
                                pos,
                                quat,
                                diag,
                            });
                        }
                    }
                }
                GeomKind::Plane => {}
                _ => {
                    let vol = inertia::volume(kind, &size);
                    let dens = match mass {
                        Some(m) if vol > 0.0 => m / vol,
                        Some(_) => 0.0,
                        None => density,
                    };
                    let (m, diag) = inertia::geom_inertia(kind, &size, dens);
                    if !m.is_finite() || diag.iter().any(|x| !x.is_finite()) {
                        let msg = "the geom's mass or inertia overflows";
                        return Err(match size_attr {
                            Some(a) => self.ctx.bad(&a, msg),
                            None => self.ctx.invalid_node(n, msg),
                        });
                    }
                    if let Some(p) = self.parts.get_mut(body) {
                        p.push(Part {
                            mass: m,
                            pos,
                            quat,
                            diag,
                        });
                    }
                }
            }
        }
        let contact = self.geom_contact(&e)?;
        // As MuJoCo: a discarded visual geom still counts for the body's inertia; one a contact pair names is kept.
        if self.comp.discardvisual
            && contype == 0
            && conaffinity == 0
            && (name.is_empty() || !self.pair_geoms.contains(name.as_str()))
        {
            return Ok(());
        }
        if fitted && let Some(m) = absent {
            let msg = format!(
                "the file of mesh '{}' is absent: this {kind:?} geom fitted to it has no size, skipped",
                self.meshes[m].name
            );
            self.ctx.warn(at(n), msg);
            return Ok(());
        }
        self.geoms.push(Geom {
            name: (!name.is_empty()).then_some(name),
            body,
            kind,
            size,
            pos_body: pos,
            quat_body: quat,
            rgba,
            mesh,
            material,
            group,
            contype,
            conaffinity,
            contact,
        });
        Ok(())
    }

    pub(super) fn site(
        &mut self,
        n: Node<'a>,
        body: usize,
        childclass: Option<&'c ClassDef<'a>>,
    ) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "site");
        let e = Elem::new(n, "site", self.class_of(n, childclass)?);
        let name = self.unique("site", e.own("name"))?;
        let (mut pos, mut quat) = self.frame(&e)?;
        let site_type = match e.get("type") {
            Some(a) => self
                .ctx
                .keyword(&a, &["sphere", "capsule", "ellipsoid", "cylinder", "box"])?,
            None => 0,
        };
        let kind = [
            GeomKind::Sphere,
            GeomKind::Capsule,
            GeomKind::Ellipsoid,
            GeomKind::Cylinder,
            GeomKind::Box,
        ][site_type];
        let mut size = crate::model::SITE_SIZE;
        if let Some(a) = e.get("size") {
            for (s, v) in size.iter_mut().zip(self.ctx.floats(&a, 1, 3)?) {
                *s = v;
            }
        }
        if let Some(a) = e.get("fromto") {
            if site_type == 0 {
                return Err(self
                    .ctx
                    .bad(&a, "fromto needs a capsule, cylinder, box or ellipsoid site"));
            }
            let (p, q, half) = self.fromto(&a)?;
            pos = p;
            quat = q;
            // as for geoms: the half-length along the segment, a square / circular cross-section
            match kind {
                GeomKind::Capsule | GeomKind::Cylinder => size[1] = half,
                _ => {
                    size[1] = size[0];
                    size[2] = half;
                }
            }
        }
        let (pos, quat) = self.framed(pos, quat);
        self.sites.push(Site {
            name,
            body,
            pos_body: pos,
            quat_body: quat,
            kind,
            size,
        });
        Ok(())
    }
}
