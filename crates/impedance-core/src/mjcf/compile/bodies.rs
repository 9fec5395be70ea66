//! The body tree: `<body>`, `<frame>` and `<inertial>`, the bodies' inertias from their geoms, and MuJoCo's mass checks.

use super::{Builder, InertiaFromGeom, own};
use crate::mjcf::defaults::{ClassDef, Defaults, MAX_DEPTH};
use crate::mjcf::error::MjcfError;
use crate::mjcf::inertia::{self, Part};
use crate::mjcf::parse::{Elem, Node, at, check_attrs};
use crate::model::{Body, Inertial, WORLD};
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

impl<'a, 'c> Builder<'a, 'c> {
    /// Process the children of a body (or the world): first its own elements, then child bodies, so that
    /// joints, geoms and sites are numbered body by body in depth-first order, as MuJoCo does. Elements inside
    /// `<frame>`s count as the body's own, in document order, with the frame composed into their pose.
    pub(super) fn body_children(
        &mut self,
        nodes: &[Node<'a>],
        body: usize,
        childclass: Option<&'c ClassDef<'a>>,
        depth: usize,
    ) -> Result<(), MjcfError> {
        let world = body == WORLD;
        let mut inertial_seen = false;
        let first_joint = self.joints.len();
        let mut items = Vec::new();
        let mut child_bodies = Vec::new();
        let identity = (Vector3::zeros(), UnitQuaternion::identity());
        // Several <worldbody> sections (e.g. one per included file) make one world body, as in MuJoCo.
        for &n in nodes {
            self.collect_frames(n, identity, childclass, false, 0, &mut items, &mut child_bodies)?;
        }
        for (ch, pose, childclass, in_frame) in items {
            self.in_frame = pose;
            let tag = ch.tag_name().name();
            match tag {
                "inertial" if in_frame => {
                    return Err(self.ctx.invalid_node(ch, "<inertial> is not allowed in a <frame>"));
                }
                "inertial" if !world => {
                    if inertial_seen {
                        return Err(self.ctx.invalid_node(ch, "more than one <inertial> in a body"));
                    }
                    inertial_seen = true;
                    self.inertial(ch, body)?;
                }
                "joint" if !world => self.joint(ch, body, childclass)?,
                "geom" => self.geom(ch, body, childclass)?,
                "site" => self.site(ch, body, childclass)?,
                // Rendering only.
                "camera" | "light" => {}
                "freejoint" if !world => self.freejoint(ch, body)?,
                "inertial" | "joint" | "freejoint" => {
                    return Err(self
                        .ctx
                        .invalid_node(ch, format!("<{tag}> is not allowed in <worldbody>")));
                }
                "composite" | "flexcomp" | "replicate" | "attach" | "plugin" => {
                    self.refuse(self.ctx.unsupported_node(ch, format!("<{tag}> inside a body")));
                }
                _ => self.ctx.warn(
                    at(ch),
                    format!(
                        "unknown element <{tag}> in <{}>, ignored",
                        ch.parent_element().map_or("", |p| p.tag_name().name())
                    ),
                ),
            }
        }
        self.in_frame = identity;
        if let Some(b) = self.bodies.get_mut(body) {
            b.joints = first_joint..self.joints.len();
        }
        if !world && let Some(&node) = nodes.first() {
            self.check_body_joints(node, body)?;
        }
        for (ch, pose, childclass) in child_bodies {
            self.in_frame = pose;
            self.body(ch, body, childclass, depth + 1)?;
        }
        self.in_frame = identity;
        Ok(())
    }

    /// The children of a body or `<frame>` `n` (whose pose in the body is `pose`): the body's own elements
    /// (element, frame pose, childclass, whether inside a frame) into `items`, child bodies into `bodies`.
    /// MuJoCo (XML reference, `frame`): a frame's pose (pos and one orientation specifier, in the compiler's
    /// angle unit and eulerseq) is composed into the poses of everything it holds, frames nest, and its
    /// `childclass` applies to its children; a frame adds no body.
    #[allow(clippy::type_complexity, clippy::too_many_arguments)]
    pub(super) fn collect_frames(
        &mut self,
        n: Node<'a>,
        pose: (Vector3<f64>, UnitQuaternion<f64>),
        childclass: Option<&'c ClassDef<'a>>,
        in_frame: bool,
        depth: usize,
        items: &mut Vec<(
            Node<'a>,
            (Vector3<f64>, UnitQuaternion<f64>),
            Option<&'c ClassDef<'a>>,
            bool,
        )>,
        bodies: &mut Vec<(Node<'a>, (Vector3<f64>, UnitQuaternion<f64>), Option<&'c ClassDef<'a>>)>,
    ) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "body" => bodies.push((ch, pose, childclass)),
                "frame" => {
                    if depth >= MAX_DEPTH {
                        return Err(self
                            .ctx
                            .invalid_node(ch, format!("frames nested deeper than {MAX_DEPTH}")));
                    }
                    check_attrs(self.ctx, ch, "frame");
                    let cc = match own(ch, "childclass") {
                        Some(a) => {
                            let defs: &'c Defaults<'a> = self.defs;
                            Some(defs.class(self.ctx, &a)?)
                        }
                        None => childclass,
                    };
                    let (fp, fq) = self.frame(&Elem::new(ch, "frame", None))?;
                    let composed = (pose.0 + pose.1 * fp, pose.1 * fq);
                    self.collect_frames(ch, composed, cc, true, depth + 1, items, bodies)?;
                }
                _ => items.push((ch, pose, childclass, in_frame)),
            }
        }
        Ok(())
    }

    /// A pose given inside the current `<frame>` (see [`Self::collect_frames`]), in the body frame.
    pub(super) fn framed(&self, pos: Vector3<f64>, quat: UnitQuaternion<f64>) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let (fp, fq) = self.in_frame;
        (fp + fq * pos, fq * quat)
    }

    pub(super) fn body(
        &mut self,
        n: Node<'a>,
        parent: usize,
        childclass: Option<&'c ClassDef<'a>>,
        depth: usize,
    ) -> Result<(), MjcfError> {
        if depth > MAX_DEPTH {
            return Err(self
                .ctx
                .invalid_node(n, format!("bodies nested deeper than {MAX_DEPTH}")));
        }
        check_attrs(self.ctx, n, "body");
        if self.bodies.len() >= super::contact::MAX_BODIES {
            return Err(self.ctx.invalid_node(
                n,
                format!(
                    "a model may have at most {} bodies with the world (MuJoCo 4.0.1: \"number of bodies plus \
                     flexes must be less than 65534\"; a contact signature holds a body id in 16 bits)",
                    super::contact::MAX_BODIES
                ),
            ));
        }
        let childclass = match own(n, "childclass") {
            Some(a) => {
                let defs: &'c Defaults<'a> = self.defs;
                Some(defs.class(self.ctx, &a)?)
            }
            None => childclass,
        };
        let e = Elem::new(n, "body", None);
        let name = self.unique("body", e.own("name"))?;
        let (pos, quat) = self.frame(&e)?;
        let gravcomp = self.f64_or(&e, "gravcomp", 0.0)?;
        let (pos, quat) = self.framed(pos, quat);
        let idx = self.bodies.len();
        self.bodies.push(Body {
            name,
            parent,
            pos_parent: pos,
            quat_parent: quat,
            inertial: Inertial::zero(),
            joints: 0..0,
            gravcomp,
        });
        self.parts.push(Vec::new());
        self.explicit.push(false);
        self.mesh_missing.push(Vec::new());
        self.body_at.push(at(n));
        self.body_children(&[n], idx, childclass, depth)
    }

    pub(super) fn inertial(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "inertial");
        let e = Elem::new(n, "inertial", None);
        let Some(pa) = e.own("pos") else {
            return Err(self.ctx.invalid_node(n, "missing required attribute 'pos'"));
        };
        let pos = Vector3::from(self.ctx.vec3(&pa)?);
        let Some(ma) = e.own("mass") else {
            return Err(self.ctx.invalid_node(n, "missing required attribute 'mass'"));
        };
        let mass = self.ctx.float(&ma)?;
        if mass < 0.0 {
            return Err(self.ctx.bad(&ma, "mass must be non-negative"));
        }
        let q = self.orientation(&e)?;
        let (diag, quat) = match (e.own("diaginertia"), e.own("fullinertia")) {
            (Some(_), Some(f)) => {
                return Err(self.ctx.bad(&f, "give either diaginertia or fullinertia, not both"));
            }
            (None, None) => {
                return Err(self.ctx.invalid_node(n, "missing 'diaginertia' or 'fullinertia'"));
            }
            (Some(d), None) => {
                let v = self.ctx.vec3(&d)?;
                if v.iter().any(|x| *x < 0.0) {
                    return Err(self.ctx.bad(&d, "inertia must be non-negative"));
                }
                (Vector3::from(v), q.unwrap_or_else(UnitQuaternion::identity))
            }
            (None, Some(f)) => {
                if q.is_some() {
                    return Err(self
                        .ctx
                        .bad(&f, "fullinertia cannot be combined with an inertial orientation"));
                }
                let v = self.ctx.floats(&f, 6, 6)?;
                let m = Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2]);
                inertia::principal(&m)
                    .ok_or_else(|| self.ctx.bad(&f, "inertia matrix is not positive semi-definite"))?
            }
        };
        let diag = self.check_inertia(diag, &e)?;
        if let Some(b) = self.bodies.get_mut(body) {
            b.inertial = Inertial {
                mass_kg: mass,
                com_body: pos,
                principal_quat_body: quat,
                principal_inertia_kg_m2: diag,
            };
        }
        if let Some(x) = self.explicit.get_mut(body) {
            *x = true;
        }
        Ok(())
    }

    /// MuJoCo's triangle-inequality check (or `balanceinertia`).
    pub(super) fn check_inertia(&self, d: Vector3<f64>, e: &Elem<'a, '_>) -> Result<Vector3<f64>, MjcfError> {
        let tol = 1e-12 * (d.x + d.y + d.z);
        let ok = d.x + d.y >= d.z - tol && d.y + d.z >= d.x - tol && d.x + d.z >= d.y - tol;
        if ok {
            return Ok(d);
        }
        if self.comp.balanceinertia {
            let m = (d.x + d.y + d.z) / 3.0;
            return Ok(Vector3::new(m, m, m));
        }
        let at = e.own("diaginertia").or(e.own("fullinertia"));
        let msg = "principal inertia violates A + B >= C (use compiler balanceinertia=\"true\" to fix)";
        Err(match at {
            Some(a) => self.ctx.bad(&a, msg),
            None => self.ctx.invalid_node(e.node, msg),
        })
    }

    /// Bodies without `<inertial>` take theirs from their geoms (compiler inertiafromgeom); bounds and
    /// settotalmass are applied last.
    pub(super) fn finish_inertias(&mut self) -> Result<(), MjcfError> {
        for i in 1..self.bodies.len() {
            let explicit = self.explicit.get(i).copied().unwrap_or(false);
            let from_geoms = match self.comp.inertiafromgeom {
                InertiaFromGeom::True => true,
                InertiaFromGeom::False => false,
                InertiaFromGeom::Auto => !explicit,
            };
            if from_geoms {
                let parts = self.parts.get(i).map(Vec::as_slice).unwrap_or(&[]);
                let at = self.body_at.get(i).copied().unwrap_or(0);
                let Some(inertial) = inertia::combine(parts) else {
                    return Err(self.ctx.invalid(
                        at,
                        "body",
                        None,
                        "the inertia computed from the geoms is not finite",
                    ));
                };
                let missing = self.mesh_missing.get(i).cloned().unwrap_or_default();
                if !missing.is_empty() {
                    self.report_missing_meshes(i, &missing);
                }
                self.bodies[i].inertial = inertial;
            }
            let (bm, bi) = (self.comp.boundmass, self.comp.boundinertia);
            let inr = &mut self.bodies[i].inertial;
            inr.mass_kg = inr.mass_kg.max(bm);
            inr.principal_inertia_kg_m2 = inr.principal_inertia_kg_m2.map(|x| x.max(bi));
        }
        if self.comp.settotalmass > 0.0 {
            let total: f64 = self.bodies.iter().map(|b| b.inertial.mass_kg).sum();
            if total > 0.0 {
                let s = self.comp.settotalmass / total;
                for b in &mut self.bodies {
                    b.inertial.mass_kg *= s;
                    b.inertial.principal_inertia_kg_m2 *= s;
                }
            }
        }
        Ok(())
    }

    /// As MuJoCo: every body with joints, together with the bodies welded to it (descendants reached without
    /// crossing another joint), must have mass and rotational inertia above 1e-15; otherwise M is singular.
    pub(super) fn check_moving_masses(&self) -> Result<(), MjcfError> {
        const MIN: f64 = 1e-15;
        let n = self.bodies.len();
        // Weld root of each body (itself when it has joints) and its pose in the root's frame.
        let mut root = vec![WORLD; n];
        let mut pose = vec![(Vector3::zeros(), UnitQuaternion::identity()); n];
        let mut parts: Vec<Vec<Part>> = (0..n).map(|_| Vec::new()).collect();
        for i in 1..n {
            let b = &self.bodies[i];
            if b.joints.is_empty() {
                root[i] = root[b.parent];
                let (pp, pq) = pose[b.parent];
                pose[i] = (pp + pq * b.pos_parent, pq * b.quat_parent);
            } else {
                root[i] = i;
            }
            let (p, q) = pose[i];
            let inr = &b.inertial;
            parts[root[i]].push(Part {
                mass: inr.mass_kg,
                pos: p + q * inr.com_body,
                quat: q * inr.principal_quat_body,
                diag: inr.principal_inertia_kg_m2,
            });
        }
        for (i, welded) in parts.iter().enumerate().skip(1) {
            if self.bodies[i].joints.is_empty() {
                continue;
            }
            let ok = match inertia::combine(welded) {
                Some(c) => c.mass_kg >= MIN && c.principal_inertia_kg_m2.max() >= MIN,
                None => true, // overflow is reported where the numbers come from
            };
            if !ok {
                let at = self.body_at.get(i).copied().unwrap_or(0);
                return Err(self.ctx.invalid(
                    at,
                    "body",
                    None,
                    format!(
                        "body '{}' moves (has joints) but it and the bodies welded to it have no mass or no \
                         rotational inertia (MuJoCo: mass and inertia of moving bodies must be larger than mjMINVAL)",
                        self.bodies[i].name
                    ),
                ));
            }
        }
        Ok(())
    }
}
