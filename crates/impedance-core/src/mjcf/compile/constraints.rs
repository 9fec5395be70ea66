//! `<tendon>` (fixed tendons) and `<equality>` (connect, weld, joint, tendon) compiled into [`Tendon`]s and
//! [`Equality`]s, MuJoCo 4.0.1's attributes, defaults and checks (XML reference, "tendon/fixed" and "equality").
//! The equality frames MuJoCo computes at qpos0 (a connect's anchor on body2, a weld's anchor on body1 and
//! relative orientation) are filled by [`resolve_equality_frames`] once the model's kinematics exist.

use super::Builder;
use crate::dynamics::{Data, SOLIMP, SOLREF, body_xquat, forward_kinematics};
use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Elem, Node, at, check_attrs};
use crate::model::{Equality, EqualityKind, Model, Tendon, TendonJoint};
use nalgebra::Vector3;

/// Most tendons, joints per tendon and equality constraints a model may declare.
pub(crate) const MAX_TENDONS: usize = 10_000;
pub(crate) const MAX_TENDON_JOINTS: usize = 10_000;
pub(crate) const MAX_EQUALITIES: usize = 10_000;

/// Marks a frame that [`resolve_equality_frames`] computes from qpos0.
const AT_QPOS0: f64 = f64::NAN;

impl<'a, 'c> Builder<'a, 'c> {
    /// `solref`-like attribute: 1 or 2 numbers written over `default` and the default class's values, as MuJoCo
    /// 4.0.1 reads it ([`Builder::filled`]).
    pub(super) fn solref_attr(&self, e: &Elem<'a, '_>, name: &str, default: [f64; 2]) -> Result<[f64; 2], MjcfError> {
        Ok(self.filled(e, name, default, 1)?.v)
    }

    /// `solimp`-like attribute: 1 to 5 numbers written over `default` and the default class's values, as MuJoCo
    /// 4.0.1 reads it ([`Builder::filled`]).
    pub(super) fn solimp_attr(&self, e: &Elem<'a, '_>, name: &str, default: [f64; 5]) -> Result<[f64; 5], MjcfError> {
        Ok(self.filled(e, name, default, 1)?.v)
    }

    /// A hinge or slide joint by name: tendons and joint equalities couple scalar joints only (MuJoCo: "must be
    /// slide or hinge").
    fn joint_named(&self, a: &AttrVal<'a>) -> Result<usize, MjcfError> {
        crate::model::work::tick(1);
        let j = self
            .index
            .joints
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(a, format!("unknown joint '{}'", a.value)))?;
        match self.joints[j].kind {
            crate::model::JointKind::Hinge | crate::model::JointKind::Slide => Ok(j),
            kind => Err(self.ctx.bad(
                a,
                format!(
                    "joint '{}' is a {} joint: only hinge and slide joints can be used here",
                    a.value,
                    kind.name()
                ),
            )),
        }
    }

    fn body_named(&self, a: &AttrVal<'a>) -> Result<usize, MjcfError> {
        crate::model::work::tick(1);
        self.index
            .bodies
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(a, format!("unknown body '{}'", a.value)))
    }

    fn site_named(&self, a: &AttrVal<'a>) -> Result<usize, MjcfError> {
        crate::model::work::tick(1);
        self.index
            .sites
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(a, format!("unknown site '{}'", a.value)))
    }

    /// The children of one `<tendon>` section: `<fixed>` tendons (spatial tendons are refused).
    pub(super) fn tendons(&mut self, n: Node<'a>, out: &mut Vec<Tendon>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "fixed" | "spatial" => {}
                tag => {
                    self.ctx
                        .warn(at(ch), format!("unknown element <{tag}> in <tendon>, ignored"));
                    continue;
                }
            }
            if out.len() >= MAX_TENDONS {
                return Err(self.ctx.invalid_node(ch, format!("more than {MAX_TENDONS} tendons")));
            }
            match self.fixed_tendon(ch)? {
                Some(t) => out.push(t),
                None => continue,
            }
        }
        Ok(())
    }

    /// A `<fixed>` or `<spatial>` tendon; `None` when a spatial tendon uses wrapping (refused, reported with the
    /// file's other refusals).
    fn fixed_tendon(&mut self, n: Node<'a>) -> Result<Option<Tendon>, MjcfError> {
        check_attrs(self.ctx, n, "tendon");
        let spatial = n.tag_name().name() == "spatial";
        let e = Elem::new(n, "tendon", self.class_of(n, None)?);
        let name = self.unique("tendon", e.own("name"))?;
        let mut joints: Vec<TendonJoint> = Vec::new();
        let mut sites: Vec<usize> = Vec::new();
        for ch in self.ctx.elements(n).into_iter().filter(|_| spatial) {
            match ch.tag_name().name() {
                "site" => {
                    if sites.len() >= MAX_TENDON_JOINTS {
                        return Err(self
                            .ctx
                            .invalid_node(ch, format!("more than {MAX_TENDON_JOINTS} sites in a tendon")));
                    }
                    let Some(sa) = Elem::new(ch, "site", None).own("site") else {
                        return Err(self.ctx.invalid_node(ch, "a tendon <site> needs a 'site'"));
                    };
                    sites.push(self.site_named(&sa)?);
                }
                tag @ ("geom" | "pulley") => {
                    let e = self.ctx.unsupported_node(
                        ch,
                        format!("<{tag}> in a spatial tendon (wrapping and pulleys; straight site paths are)"),
                    );
                    self.refuse(e);
                    return Ok(None);
                }
                tag => self
                    .ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <spatial>, ignored")),
            }
        }
        if spatial && sites.len() < 2 {
            return Err(self
                .ctx
                .invalid_node(n, "a spatial tendon needs at least two <site>s in its path"));
        }
        for ch in self.ctx.elements(n).into_iter().filter(|_| !spatial) {
            if ch.tag_name().name() != "joint" {
                self.ctx.warn(
                    at(ch),
                    format!("unknown element <{}> in <fixed>, ignored", ch.tag_name().name()),
                );
                continue;
            }
            check_attrs(self.ctx, ch, "tendon_joint");
            if joints.len() >= MAX_TENDON_JOINTS {
                return Err(self
                    .ctx
                    .invalid_node(ch, format!("more than {MAX_TENDON_JOINTS} joints in a tendon")));
            }
            let je = Elem::new(ch, "tendon_joint", None);
            let Some(ja) = je.own("joint") else {
                return Err(self.ctx.invalid_node(ch, "a tendon <joint> needs a 'joint'"));
            };
            let joint = self.joint_named(&ja)?;
            let Some(ca) = je.own("coef") else {
                return Err(self.ctx.invalid_node(ch, "a tendon <joint> needs a 'coef'"));
            };
            let coef = self.ctx.float(&ca)?;
            joints.push(TendonJoint { joint, coef });
        }
        if joints.is_empty() && !spatial {
            return Err(self.ctx.invalid_node(
                n,
                "a fixed tendon needs at least one <joint> (its path cannot be empty)",
            ));
        }
        let range_attr = e.get("range");
        let limited = self.limited(&e, "limited", range_attr)?;
        let range = match range_attr {
            Some(a) => Some((a, self.range(&a)?)),
            None => None,
        };
        let range = match (limited, range) {
            (false, _) => None,
            (true, Some((_, (lo, hi)))) if lo < hi => Some((lo, hi)),
            (true, Some((a, _))) => return Err(self.ctx.bad(&a, "a limited tendon needs range lower < upper")),
            (true, None) => return Err(self.ctx.invalid_node(n, "tendon is limited but has no 'range'")),
        };
        if let Some(a) = e.get("margin")
            && self.ctx.float(&a)? != 0.0
        {
            self.ctx
                .warn(a.pos, "tendon limit margins are not supported by this engine, ignored");
        }
        if let Some(a) = e.get("armature")
            && self.ctx.float(&a)? != 0.0
        {
            return Err(self
                .ctx
                .unsupported(a.pos, "fixed", Some("armature"), "tendon armature is not supported"));
        }
        // springlength: "-1 -1" (the default) is the length at the joints' springref (MuJoCo's qpos_spring);
        // one value is a zero-width deadband
        let springlength = match e.get("springlength") {
            Some(a) => {
                let v = self.ctx.floats(&a, 1, 2)?;
                let (lo, hi) = (v[0], *v.get(1).unwrap_or(&v[0]));
                if lo > hi {
                    return Err(self.ctx.bad(&a, format!("lower bound {lo} is above upper bound {hi}")));
                }
                if lo == -1.0 && hi == -1.0 { None } else { Some((lo, hi)) }
            }
            None => None,
        };
        // (a spatial tendon's length at qpos_spring needs the kinematics: NaN here, set by
        // `dynamics::set_constants`)
        let springlength = springlength.unwrap_or_else(|| {
            if spatial {
                return (f64::NAN, f64::NAN);
            }
            let l: f64 = joints.iter().map(|tj| tj.coef * self.joints[tj.joint].springref).sum();
            (l, l)
        });
        Ok(Some(Tendon {
            name,
            joints,
            sites,
            range,
            solref_limit: self.solref_attr(&e, "solreflimit", SOLREF)?,
            solimp_limit: self.solimp_attr(&e, "solimplimit", SOLIMP)?,
            frictionloss: self.frictionloss(&e)?,
            solref_friction: self.solref_attr(&e, "solreffriction", SOLREF)?,
            solimp_friction: self.solimp_attr(&e, "solimpfriction", SOLIMP)?,
            stiffness: self.nonneg(&e, "stiffness", 0.0)?,
            damping: self.nonneg(&e, "damping", 0.0)?,
            springlength,
            length0: 0.0,
            invweight0: 0.0,
        }))
    }

    /// The children of one `<equality>` section.
    pub(super) fn equalities(&mut self, n: Node<'a>, out: &mut Vec<Equality>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            let tag = ch.tag_name().name();
            match tag {
                "connect" | "weld" | "joint" | "tendon" => {}
                "flex" | "flexvert" | "flexstrain" | "distance" => {
                    return Err(self
                        .ctx
                        .unsupported_node(ch, format!("<{tag}> equality constraints are not supported")));
                }
                _ => {
                    self.ctx
                        .warn(at(ch), format!("unknown element <{tag}> in <equality>, ignored"));
                    continue;
                }
            }
            if out.len() >= MAX_EQUALITIES {
                return Err(self
                    .ctx
                    .invalid_node(ch, format!("more than {MAX_EQUALITIES} equality constraints")));
            }
            check_attrs(self.ctx, ch, "equality");
            let e = Elem::new(ch, "equality", self.class_of(ch, None)?);
            let name = self.unique("equality", e.own("name"))?;
            let active = match e.get("active") {
                Some(a) => self.ctx.boolean(&a)?,
                None => true,
            };
            let kind = match tag {
                "connect" | "weld" => self.body_equality(ch, &e, tag == "weld")?,
                _ => self.scalar_equality(ch, &e, tag == "tendon")?,
            };
            out.push(Equality {
                name,
                kind,
                active,
                solref: self.solref_attr(&e, "solref", SOLREF)?,
                solimp: self.solimp_attr(&e, "solimp", SOLIMP)?,
            });
        }
        Ok(())
    }

    /// `connect` / `weld` between bodies (`body1`, `body2` default world, `anchor`, weld `relpose`,
    /// `torquescale`) or between sites (`site1`, `site2`).
    fn body_equality(&mut self, n: Node<'a>, e: &Elem<'a, '_>, weld: bool) -> Result<EqualityKind, MjcfError> {
        let tag = n.tag_name().name();
        let torquescale = match e.get("torquescale") {
            Some(a) if weld => self.ctx.float(&a)?,
            _ => 1.0,
        };
        let (b1, b2, s1, s2) = (e.own("body1"), e.own("body2"), e.own("site1"), e.own("site2"));
        if b1.is_some() && (s1.is_some() || s2.is_some()) || b2.is_some() && (s1.is_some() || s2.is_some()) {
            return Err(self
                .ctx
                .invalid_node(n, format!("an equality <{tag}> uses either bodies or sites, not both")));
        }
        if let Some(s1) = s1 {
            let Some(s2) = s2 else {
                return Err(self
                    .ctx
                    .invalid_node(n, format!("an equality <{tag}> with 'site1' needs 'site2'")));
            };
            let (site1, site2) = (self.site_named(&s1)?, self.site_named(&s2)?);
            return Ok(if weld {
                EqualityKind::WeldSites {
                    site1,
                    site2,
                    torquescale,
                }
            } else {
                EqualityKind::ConnectSites { site1, site2 }
            });
        }
        let Some(b1) = b1 else {
            return Err(self
                .ctx
                .invalid_node(n, format!("an equality <{tag}> needs 'body1' (or 'site1' and 'site2')")));
        };
        let body1 = self.body_named(&b1)?;
        let body2 = match b2 {
            Some(a) => self.body_named(&a)?,
            None => crate::model::WORLD,
        };
        if weld {
            let anchor2 = self.vec3_or(e, "anchor", [0.0; 3])?;
            let (anchor1, relquat) = match e.get("relpose") {
                Some(a) => {
                    let v = self.ctx.floats(&a, 7, 7)?;
                    let q = [v[3], v[4], v[5], v[6]];
                    let norm = q.iter().map(|x| x * x).sum::<f64>().sqrt();
                    if norm == 0.0 {
                        // MuJoCo's default relpose "0 1 0 0 0 0 0" has a zero quaternion: computed from qpos0
                        ([AT_QPOS0; 3].into(), [AT_QPOS0; 4])
                    } else {
                        (
                            Vector3::new(v[0], v[1], v[2]),
                            [q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm],
                        )
                    }
                }
                None => ([AT_QPOS0; 3].into(), [AT_QPOS0; 4]),
            };
            Ok(EqualityKind::Weld {
                body1,
                body2,
                anchor1,
                anchor2,
                relquat,
                torquescale,
            })
        } else {
            let Some(a) = e.get("anchor") else {
                return Err(self
                    .ctx
                    .invalid_node(n, "an equality <connect> between bodies needs an 'anchor'"));
            };
            Ok(EqualityKind::Connect {
                body1,
                body2,
                anchor1: Vector3::from(self.ctx.vec3(&a)?),
                anchor2: [AT_QPOS0; 3].into(),
            })
        }
    }

    /// `joint` (joint1, joint2) / `tendon` (tendon1, tendon2) equalities with their `polycoef` (5 numbers).
    fn scalar_equality(&mut self, n: Node<'a>, e: &Elem<'a, '_>, tendon: bool) -> Result<EqualityKind, MjcfError> {
        let (what, a1, a2) = if tendon {
            ("tendon", "tendon1", "tendon2")
        } else {
            ("joint", "joint1", "joint2")
        };
        let polycoef = match e.get("polycoef") {
            Some(a) => {
                let v = self.ctx.floats(&a, 5, 5)?;
                [v[0], v[1], v[2], v[3], v[4]]
            }
            None => [0.0, 1.0, 0.0, 0.0, 0.0],
        };
        let Some(first) = e.own(a1) else {
            return Err(self.ctx.invalid_node(n, format!("an equality <{what}> needs '{a1}'")));
        };
        let find = |b: &Self, a: &AttrVal<'a>| -> Result<usize, MjcfError> {
            if tendon {
                crate::model::work::tick(1);
                b.index
                    .tendons
                    .get(a.value)
                    .copied()
                    .ok_or_else(|| b.ctx.bad(a, format!("unknown tendon '{}'", a.value)))
            } else {
                b.joint_named(a)
            }
        };
        let id1 = find(self, &first)?;
        let id2 = match e.own(a2) {
            Some(a) => Some(find(self, &a)?),
            None => None,
        };
        Ok(if tendon {
            EqualityKind::Tendon {
                tendon1: id1,
                tendon2: id2,
                polycoef,
            }
        } else {
            EqualityKind::Joint {
                joint1: id1,
                joint2: id2,
                polycoef,
            }
        })
    }
}

/// The equality frames MuJoCo's compiler computes at qpos0 (`mjCEquality::Compile`): a connect's anchor in
/// body2's frame, R₂ᵀ (p₁ + R₁ a₁ − p₂); a weld's anchor in body1's frame, R₁ᵀ (p₂ + R₂ a₂ − p₁), and its
/// relative orientation q̄₁ ⊗ q₂ (when `relpose` leaves them to the compiler).
pub(crate) fn resolve_equality_frames(model: &mut Model) {
    if model.equalities.is_empty() {
        return;
    }
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data);
    let qpos0 = model.qpos0();
    let quats: Vec<[f64; 4]> = (0..model.bodies.len()).map(|b| body_xquat(model, &qpos0, b)).collect();
    for eq in &mut model.equalities {
        match &mut eq.kind {
            EqualityKind::Connect {
                body1,
                body2,
                anchor1,
                anchor2,
            } if anchor2.x.is_nan() => {
                let world = data.xpos[*body1] + data.xmat[*body1] * *anchor1;
                *anchor2 = data.xmat[*body2].transpose() * (world - data.xpos[*body2]);
            }
            EqualityKind::Weld {
                body1,
                body2,
                anchor1,
                anchor2,
                relquat,
                ..
            } if anchor1.x.is_nan() => {
                let world = data.xpos[*body2] + data.xmat[*body2] * *anchor2;
                *anchor1 = data.xmat[*body1].transpose() * (world - data.xpos[*body1]);
                let (q1, q2) = (quats[*body1], quats[*body2]);
                let q1c = [q1[0], -q1[1], -q1[2], -q1[3]];
                *relquat = mul(&q1c, &q2);
            }
            _ => {}
        }
    }
}

fn mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
        a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
        a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
        a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0],
    ]
}
