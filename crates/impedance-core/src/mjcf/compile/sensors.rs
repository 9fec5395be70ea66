//! `<sensor>` compiled into [`Sensor`]s, MuJoCo 4.0.1's attributes and checks (XML reference, "sensor"):
//! `touch`, `force`, `torque`, `gyro`, `velocimeter`, `accelerometer`, `magnetometer` (on a site); `framepos`,
//! `framequat`, `framexaxis`/`y`/`z`, `framelinvel`, `frameangvel` (on a body, xbody, geom or site, optionally in
//! a reference frame), `framelinacc`, `frameangacc`; `subtreecom`, `subtreelinvel`, `subtreeangmom`; `jointpos`,
//! `jointvel`, `jointactuatorfrc`, `jointlimitpos`/`vel`/`frc` (hinge or slide joint), `ballquat`, `ballangvel`
//! (ball joint); `tendonpos`, `tendonvel`, `tendonlimitpos`/`vel`/`frc`; `actuatorpos`, `actuatorvel`,
//! `actuatorfrc`; `clock`.
//! Every other MuJoCo sensor type of fixed size keeps its place in `sensordata` (MuJoCo's addresses) with NaN
//! values and a warning, and so do a site's distance-only `rangefinder` and a `user` sensor; the types whose
//! size this engine cannot tell (other rangefinders, `contact`, `plugin`, `tactile`) are refused.

use super::Builder;
use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Elem, Node, at, check_attrs};
use crate::model::{Actuator, FrameObject, JointKind, Sensor, SensorKind};
use std::collections::HashMap;

/// Most sensors a model may declare.
pub(crate) const MAX_SENSORS: usize = 100_000;

/// MuJoCo's fixed-size sensor types this engine does not compute, with their dimension (MuJoCo `sensorSize`).
const UNSUPPORTED: [(&str, usize); 7] = [
    ("camprojection", 2),
    ("distance", 1),
    ("normal", 3),
    ("fromto", 6),
    ("e_potential", 1),
    ("e_kinetic", 1),
    ("insidesite", 1),
];

/// Types whose size depends on their attributes, the model or a plugin: refused (but a site's rangefinder that
/// measures the distance alone has one value, and a `user` sensor its `dim`: those are kept as NaN, see
/// [`variable_dim`]).
const VARIABLE: [&str; 5] = ["rangefinder", "contact", "user", "plugin", "tactile"];

/// Attributes every sensor may have that change its output over time: refused when set (MuJoCo 3.3+'s
/// sampling history).
const HISTORY: [&str; 4] = ["nsample", "interp", "delay", "interval"];

impl<'a, 'c> Builder<'a, 'c> {
    /// The children of one `<sensor>` section, appended to `out`; `nsensordata` counts the values so far.
    pub(super) fn sensors(
        &mut self,
        n: Node<'a>,
        acts: &[Actuator],
        out: &mut Vec<Sensor>,
        nsensordata: &mut usize,
    ) -> Result<(), MjcfError> {
        let mut geoms: Option<HashMap<String, usize>> = None;
        for ch in self.ctx.elements(n) {
            if out.len() >= MAX_SENSORS {
                return Err(self.ctx.invalid_node(ch, format!("more than {MAX_SENSORS} sensors")));
            }
            let tag = ch.tag_name().name();
            let variable = if VARIABLE.contains(&tag) {
                variable_dim(self, ch)?
            } else {
                None
            };
            if VARIABLE.contains(&tag) && variable.is_none() {
                let e = self.ctx.unsupported_node(
                    ch,
                    format!("the <{tag}> sensor (its size in sensordata depends on its settings)"),
                );
                self.refuse(e);
                continue;
            }
            let fixed = UNSUPPORTED
                .iter()
                .find(|(t, _)| *t == tag)
                .map(|&(_, d)| d)
                .or(variable);
            let e = Elem::new(ch, "sensor", None);
            let kind = match tag {
                "touch" => SensorKind::Touch {
                    site: self.sensor_site(ch, &e)?,
                },
                "force" => SensorKind::Force {
                    site: self.sensor_site(ch, &e)?,
                },
                "torque" => SensorKind::Torque {
                    site: self.sensor_site(ch, &e)?,
                },
                "gyro" => SensorKind::Gyro {
                    site: self.sensor_site(ch, &e)?,
                },
                "magnetometer" => SensorKind::Magnetometer {
                    site: self.sensor_site(ch, &e)?,
                },
                "velocimeter" => SensorKind::Velocimeter {
                    site: self.sensor_site(ch, &e)?,
                },
                "accelerometer" => SensorKind::Accelerometer {
                    site: self.sensor_site(ch, &e)?,
                },
                "framepos" | "framequat" | "framelinvel" | "framexaxis" | "frameyaxis" | "framezaxis"
                | "frameangvel" | "framelinacc" | "frameangacc" => {
                    let object = self.frame_object(ch, &e, "objtype", "objname", &mut geoms)?;
                    let object = object.ok_or_else(|| {
                        self.ctx
                            .invalid_node(ch, format!("<{tag}> needs 'objtype' and 'objname'"))
                    })?;
                    let reference = self.frame_object(ch, &e, "reftype", "refname", &mut geoms)?;
                    match tag {
                        "framepos" => SensorKind::FramePos { object, reference },
                        "framequat" => SensorKind::FrameQuat { object, reference },
                        "framelinvel" => SensorKind::FrameLinVel { object, reference },
                        "frameangvel" => SensorKind::FrameAngVel { object, reference },
                        "framexaxis" | "frameyaxis" | "framezaxis" => SensorKind::FrameAxis {
                            object,
                            reference,
                            axis: usize::from(tag.as_bytes()[5] - b'x'),
                        },
                        // MuJoCo's frame accelerations are in the world whatever the reference
                        "framelinacc" => SensorKind::FrameLinAcc { object },
                        _ => SensorKind::FrameAngAcc { object },
                    }
                }
                "subtreecom" | "subtreelinvel" | "subtreeangmom" => {
                    let a = required(self, ch, &e, "body")?;
                    crate::model::work::tick(1);
                    let body = self
                        .index
                        .bodies
                        .get(a.value)
                        .copied()
                        .ok_or_else(|| self.ctx.bad(&a, format!("unknown body '{}'", a.value)))?;
                    match tag {
                        "subtreecom" => SensorKind::SubtreeCom { body },
                        "subtreelinvel" => SensorKind::SubtreeLinVel { body },
                        _ => SensorKind::SubtreeAngMom { body },
                    }
                }
                "jointpos" => SensorKind::JointPos {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "jointvel" => SensorKind::JointVel {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "jointactuatorfrc" => SensorKind::JointActuatorFrc {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "jointlimitpos" => SensorKind::JointLimitPos {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "jointlimitvel" => SensorKind::JointLimitVel {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "jointlimitfrc" => SensorKind::JointLimitFrc {
                    joint: self.sensor_joint(ch, &e, false)?,
                },
                "ballquat" => SensorKind::BallQuat {
                    joint: self.sensor_joint(ch, &e, true)?,
                },
                "ballangvel" => SensorKind::BallAngVel {
                    joint: self.sensor_joint(ch, &e, true)?,
                },
                "tendonpos" => SensorKind::TendonPos {
                    tendon: self.sensor_tendon(ch, &e)?,
                },
                "tendonvel" => SensorKind::TendonVel {
                    tendon: self.sensor_tendon(ch, &e)?,
                },
                "tendonlimitpos" => SensorKind::TendonLimitPos {
                    tendon: self.sensor_tendon(ch, &e)?,
                },
                "tendonlimitvel" => SensorKind::TendonLimitVel {
                    tendon: self.sensor_tendon(ch, &e)?,
                },
                "tendonlimitfrc" => SensorKind::TendonLimitFrc {
                    tendon: self.sensor_tendon(ch, &e)?,
                },
                "actuatorfrc" => SensorKind::ActuatorFrc {
                    actuator: self.sensor_actuator(ch, &e, acts)?,
                },
                "actuatorpos" => SensorKind::ActuatorPos {
                    actuator: self.sensor_actuator(ch, &e, acts)?,
                },
                "actuatorvel" => SensorKind::ActuatorVel {
                    actuator: self.sensor_actuator(ch, &e, acts)?,
                },
                "clock" => SensorKind::Clock,
                _ if fixed.is_some() => {
                    self.ctx.warn(
                        at(ch),
                        format!(
                            "the <{tag}> sensor is not computed by this engine: its {} value(s) in sensordata are NaN",
                            fixed.unwrap_or(0)
                        ),
                    );
                    SensorKind::Unsupported { tag: tag.to_string() }
                }
                _ => {
                    self.ctx
                        .warn(at(ch), format!("unknown element <{tag}> in <sensor>, ignored"));
                    continue;
                }
            };
            if !matches!(kind, SensorKind::Unsupported { .. }) {
                check_attrs(self.ctx, ch, tag_spec(tag));
            }
            for h in HISTORY {
                if let Some(a) = e.own(h) {
                    let err = self.ctx.unsupported(
                        a.pos,
                        tag,
                        Some(h),
                        "sensor sampling history (nsample, delay, interval)",
                    );
                    self.refuse(err);
                }
            }
            let name = self.unique("sensor", e.own("name"))?;
            let noise = self.nonneg(&e, "noise", 0.0)?;
            let cutoff = self.nonneg(&e, "cutoff", 0.0)?;
            if cutoff > 0.0
                && matches!(
                    kind,
                    SensorKind::FrameQuat { .. } | SensorKind::BallQuat { .. } | SensorKind::FrameAxis { .. }
                )
                && let Some(a) = e.own("cutoff")
            {
                return Err(self
                    .ctx
                    .bad(&a, "a quaternion or axis sensor cannot have a cutoff (MuJoCo)"));
            }
            let dim = Sensor::dim_of(&kind).or(fixed).unwrap_or(0);
            if *nsensordata + dim > crate::model::MAX_DENSE_ENTRIES {
                return Err(self.ctx.invalid_node(
                    ch,
                    format!(
                        "the sensors' values would be more than the {} numbers a model's arrays may hold",
                        crate::model::MAX_DENSE_ENTRIES
                    ),
                ));
            }
            out.push(Sensor {
                name,
                kind,
                noise,
                cutoff,
                adr: *nsensordata,
                dim,
            });
            *nsensordata += dim;
        }
        Ok(())
    }

    fn sensor_site(&self, n: Node<'a>, e: &Elem<'a, '_>) -> Result<usize, MjcfError> {
        let a = required(self, n, e, "site")?;
        crate::model::work::tick(1);
        self.index
            .sites
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(&a, format!("unknown site '{}'", a.value)))
    }

    /// A hinge or slide joint (MuJoCo: "joint must be slide or hinge in sensor"), or a ball joint when `ball`.
    fn sensor_joint(&self, n: Node<'a>, e: &Elem<'a, '_>, ball: bool) -> Result<usize, MjcfError> {
        let a = required(self, n, e, "joint")?;
        crate::model::work::tick(1);
        let j = self
            .index
            .joints
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(&a, format!("unknown joint '{}'", a.value)))?;
        match (self.joints[j].kind, ball) {
            (JointKind::Hinge | JointKind::Slide, false) | (JointKind::Ball, true) => Ok(j),
            (kind, _) => Err(self.ctx.bad(
                &a,
                format!(
                    "joint '{}' is a {} joint: {}",
                    a.value,
                    kind.name(),
                    if ball {
                        "a ball joint sensor needs a ball joint"
                    } else {
                        "a joint sensor needs a hinge or slide joint"
                    }
                ),
            )),
        }
    }

    fn sensor_tendon(&self, n: Node<'a>, e: &Elem<'a, '_>) -> Result<usize, MjcfError> {
        let a = required(self, n, e, "tendon")?;
        crate::model::work::tick(1);
        self.index
            .tendons
            .get(a.value)
            .copied()
            .ok_or_else(|| self.ctx.bad(&a, format!("unknown tendon '{}'", a.value)))
    }

    fn sensor_actuator(&self, n: Node<'a>, e: &Elem<'a, '_>, acts: &[Actuator]) -> Result<usize, MjcfError> {
        let a = required(self, n, e, "actuator")?;
        crate::model::work::tick(1);
        acts.iter()
            .position(|x| !x.name.is_empty() && x.name == a.value)
            .ok_or_else(|| self.ctx.bad(&a, format!("unknown actuator '{}'", a.value)))
    }

    /// The object of a frame sensor's `type_attr` / `name_attr` pair (`None` when neither is given).
    fn frame_object(
        &self,
        n: Node<'a>,
        e: &Elem<'a, '_>,
        type_attr: &str,
        name_attr: &str,
        geoms: &mut Option<HashMap<String, usize>>,
    ) -> Result<Option<FrameObject>, MjcfError> {
        let (t, name) = (e.own(type_attr), e.own(name_attr));
        let (t, name) = match (t, name) {
            (None, None) => return Ok(None),
            (Some(t), Some(name)) => (t, name),
            (Some(t), None) => return Err(self.ctx.bad(&t, format!("'{type_attr}' needs '{name_attr}'"))),
            (None, Some(name)) => return Err(self.ctx.bad(&name, format!("'{name_attr}' needs '{type_attr}'"))),
        };
        if t.value == "camera" {
            return Err(self
                .ctx
                .unsupported(t.pos, n.tag_name().name(), Some(type_attr), "frame sensors of cameras"));
        }
        let kind = self.ctx.keyword(&t, &["body", "xbody", "geom", "site"])?;
        let unknown = |s: &Self, what: &str| s.ctx.bad(&name, format!("unknown {what} '{}'", name.value));
        crate::model::work::tick(1);
        Ok(Some(match kind {
            0 | 1 => {
                let b = self
                    .index
                    .bodies
                    .get(name.value)
                    .copied()
                    .ok_or_else(|| unknown(self, "body"))?;
                if kind == 0 {
                    FrameObject::Body(b)
                } else {
                    FrameObject::XBody(b)
                }
            }
            2 => {
                let index = geoms.get_or_insert_with(|| {
                    let mut m = HashMap::new();
                    for (i, g) in self.geoms.iter().enumerate() {
                        if let Some(nm) = &g.name {
                            m.entry(nm.clone()).or_insert(i);
                        }
                    }
                    m
                });
                FrameObject::Geom(index.get(name.value).copied().ok_or_else(|| unknown(self, "geom"))?)
            }
            _ => FrameObject::Site(
                self.index
                    .sites
                    .get(name.value)
                    .copied()
                    .ok_or_else(|| unknown(self, "site"))?,
            ),
        }))
    }
}

/// The size of a variable-size sensor when this engine can tell it: a site's `rangefinder` measuring the distance
/// alone (no `data`, or `data="dist"`: one value) and a `user` sensor (its `dim`, ≥ 1); `None` for the others.
fn variable_dim<'a>(b: &Builder<'a, '_>, n: Node<'a>) -> Result<Option<usize>, MjcfError> {
    let e = Elem::new(n, "sensor", None);
    match n.tag_name().name() {
        "rangefinder" => {
            Ok((e.own("site").is_some() && e.own("data").is_none_or(|d| d.value.trim() == "dist")).then_some(1))
        }
        "user" => match e.own("dim") {
            Some(a) => {
                let d = b.ctx.int(&a)?;
                if d < 1 {
                    return Err(b.ctx.bad(&a, "a user sensor needs a positive dim"));
                }
                Ok(Some(d as usize))
            }
            None => Ok(None),
        },
        _ => Ok(None),
    }
}

/// A required attribute, or an error naming the element.
fn required<'a>(b: &Builder<'a, '_>, n: Node<'a>, e: &Elem<'a, '_>, name: &str) -> Result<AttrVal<'a>, MjcfError> {
    e.own(name).ok_or_else(|| {
        b.ctx
            .invalid_node(n, format!("<{}> needs a '{name}'", n.tag_name().name()))
    })
}

/// The attribute spec ([`crate::mjcf::parse::spec`]) of a computed sensor type.
fn tag_spec(tag: &str) -> &'static str {
    match tag {
        "touch" | "force" | "torque" | "gyro" | "velocimeter" | "accelerometer" | "magnetometer" => "sensor_site",
        t if t.starts_with("frame") => "sensor_frame",
        t if t.starts_with("joint") || t.starts_with("ball") => "sensor_joint",
        t if t.starts_with("tendon") => "sensor_tendon",
        "subtreecom" | "subtreelinvel" | "subtreeangmom" => "sensor_body",
        "clock" => "sensor_clock",
        _ => "sensor_actuator",
    }
}
