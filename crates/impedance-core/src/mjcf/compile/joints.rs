//! Joints: `<joint>` and `<freejoint>`, their limits, addresses in qpos/qvel and actuator force ranges.

use super::{Builder, own};
use crate::mjcf::defaults::ClassDef;
use crate::mjcf::error::MjcfError;
use crate::mjcf::orientation as ori;
use crate::mjcf::parse::{AttrVal, Elem, Node, at, check_attrs};
use crate::model::{Joint, JointKind, WORLD};
use nalgebra::Vector3;

impl<'a, 'c> Builder<'a, 'c> {
    pub(super) fn limited(&self, e: &Elem<'a, '_>, flag: &str, range: Option<AttrVal<'a>>) -> Result<bool, MjcfError> {
        let l = match e.get(flag) {
            Some(a) => self.ctx.tristate(&a)?,
            None => None,
        };
        match l {
            Some(v) => Ok(v),
            None if self.comp.autolimits => Ok(range.is_some()),
            None => match range {
                Some(r) => Err(self.ctx.bad(
                    &r,
                    format!("a range is given but '{flag}' is not, and compiler autolimits is false"),
                )),
                None => Ok(false),
            },
        }
    }

    pub(super) fn joint(
        &mut self,
        n: Node<'a>,
        body: usize,
        childclass: Option<&'c ClassDef<'a>>,
    ) -> Result<(), MjcfError> {
        check_attrs(self.ctx, n, "joint");
        let e = Elem::new(n, "joint", self.class_of(n, childclass)?);
        let kind = match e.get("type") {
            Some(a) => match self.ctx.keyword(&a, &["hinge", "slide", "ball", "free"])? {
                0 => JointKind::Hinge,
                1 => JointKind::Slide,
                2 => JointKind::Ball,
                _ => JointKind::Free,
            },
            None => JointKind::Hinge,
        };
        let name = self.unique("joint", e.own("name"))?;
        let pos = self.vec3_or(&e, "pos", [0.0; 3])?;
        let axis = self.vec3_or(&e, "axis", [0.0, 0.0, 1.0])?;
        let Some(axis) = ori::unit(axis) else {
            let a = e.get("axis");
            return Err(match a {
                Some(a) => self.ctx.bad(&a, "zero joint axis"),
                None => self.ctx.invalid_node(n, "zero joint axis"),
            });
        };
        let ang = |v: f64| {
            if matches!(kind, JointKind::Hinge | JointKind::Ball) {
                self.comp.angle(v)
            } else {
                v
            }
        };
        let range_attr = e.get("range");
        let limited = self.limited(&e, "limited", range_attr)?;
        let range = match range_attr {
            Some(a) => Some(self.range(&a)?),
            None => None,
        };
        // MuJoCo: a ball joint's limit is on its rotation angle, range = (0, largest angle); a free joint has none
        if kind == JointKind::Ball
            && limited
            && let (Some(a), Some((lo, _))) = (range_attr, range)
            && lo != 0.0
        {
            return Err(self.ctx.bad(
                &a,
                "range[0] should be 0 in a ball joint (its limit is on the rotation angle: range=\"0 max\")",
            ));
        }
        let range = if kind == JointKind::Free {
            None
        } else if limited {
            match range {
                Some((lo, hi)) if lo < hi => Some((ang(lo), ang(hi))),
                Some(_) => {
                    let a = range_attr.unwrap_or(AttrVal {
                        name: "range",
                        value: "",
                        pos: at(n),
                        element: "joint",
                        class: None,
                    });
                    return Err(self.ctx.bad(&a, "a limited joint needs range lower < upper"));
                }
                None => {
                    return Err(self.ctx.invalid_node(n, "joint is limited but has no 'range'"));
                }
            }
        } else {
            None
        };
        // ball and free joints have no axis, reference or spring reference (MuJoCo sets the axis to z)
        let scalar = matches!(kind, JointKind::Hinge | JointKind::Slide);
        let (qpos_adr, dof) = self.next_joint_address();
        let actfrcrange = self.joint_actfrcrange(&e)?;
        if actfrcrange.is_some()
            && !matches!(kind, JointKind::Hinge | JointKind::Slide)
            && let Some(a) = e.get("actuatorfrcrange")
        {
            return Err(self.ctx.unsupported(
                a.pos,
                "joint",
                Some("actuatorfrcrange"),
                format!("actuator force ranges on {} joints", kind.name()),
            ));
        }
        let actgravcomp = match e.get("actuatorgravcomp") {
            Some(a) => self.ctx.boolean(&a)?,
            None => false,
        };
        let (fp, fq) = self.in_frame;
        let joint = Joint {
            name,
            kind,
            body,
            pos_body: if kind == JointKind::Free {
                Vector3::zeros()
            } else {
                fp + fq * pos
            },
            axis_body: if scalar { fq * axis } else { Vector3::z() },
            range,
            damping: self.nonneg(&e, "damping", 0.0)?,
            armature: self.nonneg(&e, "armature", 0.0)?,
            stiffness: self.nonneg(&e, "stiffness", 0.0)?,
            springref: if scalar {
                ang(self.f64_or(&e, "springref", 0.0)?)
            } else {
                0.0
            },
            qpos_ref: if scalar { ang(self.f64_or(&e, "ref", 0.0)?) } else { 0.0 },
            qpos_adr,
            dof,
            solref_limit: self.solref_attr(&e, "solreflimit", crate::dynamics::SOLREF)?,
            solimp_limit: self.solimp_attr(&e, "solimplimit", crate::dynamics::SOLIMP)?,
            frictionloss: self.frictionloss(&e)?,
            solref_friction: self.solref_attr(&e, "solreffriction", crate::dynamics::SOLREF)?,
            solimp_friction: self.solimp_attr(&e, "solimpfriction", crate::dynamics::SOLIMP)?,
            actfrcrange,
            actgravcomp,
        };
        self.joints.push(joint);
        Ok(())
    }

    /// qpos and qvel addresses of the next joint: after the last one's coordinates.
    pub(super) fn next_joint_address(&self) -> (usize, usize) {
        self.joints
            .last()
            .map_or((0, 0), |j| (j.qpos_range().end, j.dofs().end))
    }

    /// `<freejoint>`: a free joint with MuJoCo's defaults (no class: damping, armature and stiffness are 0).
    pub(super) fn freejoint(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        for a in n.attributes() {
            let v = AttrVal::of(n, a);
            match v.name {
                "name" | "group" => {}
                "align" => {
                    if self.ctx.keyword(&v, &["false", "true", "auto"])? == 1 {
                        return Err(self.ctx.unsupported(
                            v.pos,
                            "freejoint",
                            Some("align"),
                            "aligning a free body with its inertial frame (align=\"true\")",
                        ));
                    }
                }
                other => {
                    return Err(self.ctx.bad(&v, format!("unknown attribute '{other}' of <freejoint>")));
                }
            }
        }
        let name = self.unique("joint", own(n, "name"))?;
        let (qpos_adr, dof) = self.next_joint_address();
        self.joints.push(Joint {
            name,
            kind: JointKind::Free,
            body,
            pos_body: Vector3::zeros(),
            axis_body: Vector3::z(),
            range: None,
            damping: 0.0,
            armature: 0.0,
            stiffness: 0.0,
            springref: 0.0,
            qpos_ref: 0.0,
            qpos_adr,
            dof,
            solref_limit: crate::dynamics::SOLREF,
            solimp_limit: crate::dynamics::SOLIMP,
            frictionloss: 0.0,
            solref_friction: crate::dynamics::SOLREF,
            solimp_friction: crate::dynamics::SOLIMP,
            actfrcrange: None,
            actgravcomp: false,
        });
        Ok(())
    }

    /// MuJoCo's rules for a body's joints: a free joint only in a child of the world and alone, at most 6 DoFs.
    pub(super) fn check_body_joints(&mut self, n: Node<'a>, body: usize) -> Result<(), MjcfError> {
        let Some(b) = self.bodies.get(body) else { return Ok(()) };
        let joints = &self.joints[b.joints.clone()];
        let dofs: usize = joints.iter().map(|j| j.kind.nv()).sum();
        if joints.iter().any(|j| j.kind == JointKind::Free) && b.parent != WORLD {
            return Err(self.ctx.invalid_node(
                n,
                format!(
                    "a free joint can only be used in a top-level body (a child of <worldbody>); '{}' is inside '{}'",
                    b.name, self.bodies[b.parent].name
                ),
            ));
        }
        if dofs > 6 {
            return Err(self.ctx.invalid_node(
                n,
                format!(
                    "more than 6 DoFs in body '{}' ({dofs}; a free joint must be its body's only joint)",
                    b.name
                ),
            ));
        }
        Ok(())
    }

    /// A joint's `actuatorfrcrange` / `actuatorfrclimited` (MuJoCo's `jnt_actfrcrange`, `jnt_actfrclimited`).
    pub(super) fn joint_actfrcrange(&self, e: &Elem<'a, '_>) -> Result<Option<(f64, f64)>, MjcfError> {
        let range_attr = e.get("actuatorfrcrange");
        if !self.limited(e, "actuatorfrclimited", range_attr)? {
            return Ok(None);
        }
        match range_attr {
            Some(a) => {
                let (lo, hi) = self.range(&a)?;
                Ok(Some((lo, hi)))
            }
            None => Err(self
                .ctx
                .invalid_node(e.node, "actuatorfrclimited is true but there is no 'actuatorfrcrange'")),
        }
    }
}
