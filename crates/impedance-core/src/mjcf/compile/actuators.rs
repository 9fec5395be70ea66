//! `<actuator>`: defaults per class, the shortcut elements (motor, position, velocity) and `general`, limits, and position servos' `dampratio`.

use super::{ActSpec, Builder, own};
use crate::mjcf::defaults::{ACTUATOR_TAGS, Defaults};
use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Node, at, check_attrs};
use crate::model::{Actuator, ActuatorKind, BiasKind, GainKind, JointKind, Model, NPRM, Transmission};

/// Position servos written with `dampratio` (a positive biasprm[2]) get kv = dampratio · 2 √(kp · m), m the
/// reflected inertia (J M⁻¹ Jᵀ)⁻¹ at qpos0 = 1 / (gear² (M⁻¹)ᵢᵢ) for a joint transmission (MuJoCo's
/// `position/@dampratio`, resolved at compile time since 4.0.0); biasprm[2] becomes −kv.
pub(super) fn resolve_dampratio(model: &mut Model) {
    let invweight = model.dof_invweight0.clone();
    for act in &mut model.actuators {
        // as MuJoCo 4.0.1: an affine bias whose position gain cancels the gain's constant term, either gain type
        let servo = act.bias == BiasKind::Affine && act.gainprm[0] == -act.biasprm[1];
        if !(servo && act.biasprm[2] > 0.0) {
            continue;
        }
        let minv = act.gear
            * act.gear
            * match act.transmission {
                Transmission::Joint(j) => invweight[model.joints[j].dof],
                Transmission::Tendon(t) => model.tendons[t].invweight0,
            };
        if minv > 0.0 {
            let mass = 1.0 / minv;
            act.biasprm[2] = -act.biasprm[2] * 2.0 * (act.gainprm[0] * mass).sqrt();
        }
    }
}

impl<'a, 'c> Builder<'a, 'c> {
    /// The actuator default of every class (MuJoCo's `mjCDef` actuator spec): the parent's, edited by the class's
    /// own actuator elements in document order.
    pub(super) fn actuator_defaults(&mut self) -> Result<(), MjcfError> {
        let defs: &'c Defaults<'a> = self.defs;
        let mut names: Vec<&'a str> = defs.names().collect();
        // parents first: a class is deeper than its parent
        names.sort_by_key(|n| {
            let mut depth = 0;
            let mut c = defs.by_name(n).and_then(|c| c.parent);
            while let Some(p) = c {
                depth += 1;
                c = defs.by_name(p).and_then(|c| c.parent);
            }
            depth
        });
        for name in names {
            let Some(class) = defs.by_name(name) else { continue };
            let mut spec = match class.parent.and_then(|p| self.act_specs.get(p)) {
                Some(p) => p.clone(),
                None => ActSpec::fresh(),
            };
            for &node in &class.actuator_nodes {
                let source = self.param_source(node.tag_name().name(), &spec, class.parent);
                spec = self.apply_actuator(spec, &source, node)?;
            }
            self.act_specs.insert(name, spec);
        }
        Ok(())
    }

    /// Where a shortcut takes its parameters (kp, kv, …) from, as MuJoCo 4.0 (changelog 4.0.0 "Actuation" 29): the
    /// nearest actuator default up the class hierarchy written with the same shortcut or with `general`, else the
    /// shortcut's documented defaults (which are those of a fresh spec).
    pub(super) fn param_source(&self, tag: &str, current: &ActSpec<'a>, mut parent: Option<&'a str>) -> ActSpec<'a> {
        let wanted = match tag {
            "motor" => Some(ActuatorKind::Motor),
            "position" => Some(ActuatorKind::Position),
            "velocity" => Some(ActuatorKind::Velocity),
            _ => None,
        };
        let matches = |s: &ActSpec<'a>| s.kind == ActuatorKind::General || Some(s.kind) == wanted;
        if matches(current) {
            return current.clone();
        }
        while let Some(p) = parent {
            if let Some(s) = self.act_specs.get(p)
                && matches(s)
            {
                return s.clone();
            }
            parent = self.defs.by_name(p).and_then(|c| c.parent);
        }
        ActSpec::fresh()
    }

    /// Apply one actuator element (in a default class or in `<actuator>`) to a spec, as MuJoCo's XML reader does
    /// (`OneActuator`, then `mjs_setToMotor` / `mjs_setToPosition` / `mjs_setToVelocity` of `user_api.cc`).
    pub(super) fn apply_actuator(
        &mut self,
        mut spec: ActSpec<'a>,
        source: &ActSpec<'a>,
        node: Node<'a>,
    ) -> Result<ActSpec<'a>, MjcfError> {
        let tag = node.tag_name().name();
        let own = |name: &str| own(node, name);
        for (slot, name) in [
            (&mut spec.gear, "gear"),
            (&mut spec.ctrlrange, "ctrlrange"),
            (&mut spec.ctrllimited, "ctrllimited"),
            (&mut spec.forcerange, "forcerange"),
            (&mut spec.forcelimited, "forcelimited"),
            (&mut spec.damping, "damping"),
            (&mut spec.armature, "armature"),
        ] {
            if let Some(a) = own(name) {
                *slot = Some(a);
            }
        }
        let ctx = &*self.ctx;
        match tag {
            "general" => {
                spec.kind = ActuatorKind::General;
                if let Some(a) = own("gaintype") {
                    match ctx.keyword(&a, &["fixed", "affine", "muscle", "dcmotor", "pid", "so3", "user"])? {
                        0 => (spec.gain, spec.unsupported_gain) = (GainKind::Fixed, None),
                        1 => (spec.gain, spec.unsupported_gain) = (GainKind::Affine, None),
                        _ => spec.unsupported_gain = Some(a),
                    }
                }
                if let Some(a) = own("biastype") {
                    match ctx.keyword(&a, &["none", "affine", "muscle", "dcmotor", "so3", "user"])? {
                        0 => (spec.bias, spec.unsupported_bias) = (BiasKind::None, None),
                        1 => (spec.bias, spec.unsupported_bias) = (BiasKind::Affine, None),
                        _ => spec.unsupported_bias = Some(a),
                    }
                }
                if let Some(a) = own("dyntype") {
                    let k = ctx.keyword(
                        &a,
                        &[
                            "none",
                            "integrator",
                            "filter",
                            "filterexact",
                            "pid",
                            "dcmotor",
                            "muscle",
                            "user",
                        ],
                    )?;
                    spec.unsupported_dyn = (k != 0).then_some(a);
                }
                for (prm, name) in [(&mut spec.gainprm, "gainprm"), (&mut spec.biasprm, "biasprm")] {
                    if let Some(a) = own(name) {
                        for (p, v) in prm.iter_mut().zip(ctx.floats(&a, 0, NPRM)?) {
                            *p = v;
                        }
                    }
                }
                if let Some(a) = own("inheritrange") {
                    spec.inheritrange = ctx.float(&a)?;
                }
            }
            "motor" => spec.set_control(ActuatorKind::Motor),
            "position" => {
                let kp = match own("kp") {
                    Some(a) => ctx.float(&a)?,
                    None => source.gainprm[0],
                };
                let kv = own("kv");
                let dampratio = own("dampratio");
                if let (Some(_), Some(d)) = (kv, dampratio) {
                    return Err(ctx.bad(&d, "kv and dampratio cannot both be defined"));
                }
                let mut b2 = source.biasprm[2];
                if let Some(a) = kv {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "kv cannot be negative"));
                    }
                    b2 = -v;
                }
                if let Some(a) = dampratio {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "dampratio cannot be negative"));
                    }
                    b2 = v;
                }
                let mut filter = None;
                if let Some(a) = own("timeconst") {
                    let v = ctx.float(&a)?;
                    if v < 0.0 {
                        return Err(ctx.bad(&a, "timeconst cannot be negative"));
                    }
                    filter = (v != 0.0).then_some(a);
                }
                let inheritrange = match own("inheritrange") {
                    Some(a) => ctx.float(&a)?,
                    None => source.inheritrange,
                };
                if inheritrange > 0.0
                    && let Some(a) = own("ctrlrange")
                {
                    return Err(ctx.bad(&a, "ctrlrange and inheritrange cannot both be defined"));
                }
                if kp < 0.0
                    && let Some(a) = own("kp")
                {
                    self.ctx
                        .warn(a.pos, "negative kp: the servo pushes away from its setpoint");
                }
                spec.set_control(ActuatorKind::Position);
                spec.gainprm[0] = kp;
                spec.biasprm[1] = -kp;
                spec.biasprm[2] = b2;
                spec.bias = BiasKind::Affine;
                spec.inheritrange = inheritrange;
                spec.unsupported_dyn = filter;
            }
            "velocity" => {
                let kv = match own("kv") {
                    Some(a) => ctx.float(&a)?,
                    None => source.gainprm[0],
                };
                if kv < 0.0
                    && let Some(a) = own("kv")
                {
                    self.ctx.warn(a.pos, "negative kv: the velocity servo is unstable");
                }
                spec.set_control(ActuatorKind::Velocity);
                spec.gainprm[0] = kv;
                spec.biasprm[2] = -kv;
                spec.bias = BiasKind::Affine;
            }
            _ => {
                spec.set_control(ActuatorKind::General);
                spec.unsupported_element = Some(node);
            }
        }
        Ok(spec)
    }

    /// Actuator limits (`ctrllimited`/`forcelimited` with their ranges): as MuJoCo, a limited range needs
    /// lower < upper, and "auto" with compiler autolimits means limited exactly when lower < upper.
    pub(super) fn actuator_limits(
        &self,
        node: Node<'a>,
        flag: Option<AttrVal<'a>>,
        range: Option<AttrVal<'a>>,
        what: &str,
    ) -> Result<Option<(f64, f64)>, MjcfError> {
        let r = match range {
            Some(a) => {
                let v = self.ctx.floats(&a, 2, 2)?;
                Some((v[0], v[1]))
            }
            None => None,
        };
        let limited = match flag {
            Some(a) => self.ctx.tristate(&a)?,
            None => None,
        };
        match limited {
            Some(false) => Ok(None),
            Some(true) => match (r, range) {
                (Some((lo, hi)), _) if lo < hi => Ok(Some((lo, hi))),
                (Some((lo, hi)), Some(a)) => Err(self.ctx.bad(
                    &a,
                    format!("a limited {what} range needs lower < upper, got [{lo}, {hi}]"),
                )),
                _ => Err(self
                    .ctx
                    .invalid_node(node, format!("{what}limited is true but there is no '{what}range'"))),
            },
            None if self.comp.autolimits => Ok(r.filter(|(lo, hi)| lo < hi)),
            None => match range {
                Some(a) => Err(self.ctx.bad(
                    &a,
                    format!("a range is given but '{what}limited' is not, and compiler autolimits is false"),
                )),
                None => Ok(None),
            },
        }
    }

    pub(super) fn actuators(&mut self, n: Node<'a>, out: &mut Vec<Actuator>) -> Result<(), MjcfError> {
        for ch in self.ctx.elements(n) {
            let tag = ch.tag_name().name();
            if !ACTUATOR_TAGS.contains(&tag) {
                self.ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <actuator>, ignored"));
                continue;
            }
            if !matches!(tag, "motor" | "position" | "velocity" | "general") {
                return Err(self.ctx.unsupported_node(
                    ch,
                    format!(
                        "actuator <{tag}> (this engine has motor, position, velocity and general actuators without \
                         internal dynamics)"
                    ),
                ));
            }
            check_attrs(self.ctx, ch, tag);
            let class = self.class_of(ch, None)?;
            let class_name = class.map_or("main", |c| c.name);
            let base = self.act_specs.get(class_name).cloned().unwrap_or_else(ActSpec::fresh);
            let parent = class.and_then(|c| c.parent);
            let source = self.param_source(tag, &base, parent);
            let spec = self.apply_actuator(base, &source, ch)?;
            out.push(self.compile_actuator(ch, spec)?);
        }
        Ok(())
    }

    /// The compiled actuator of a resolved spec: refusals, transmission, gear, limits, inheritrange.
    pub(super) fn compile_actuator(&mut self, ch: Node<'a>, spec: ActSpec<'a>) -> Result<Actuator, MjcfError> {
        let tag = ch.tag_name().name();
        if let Some(node) = spec.unsupported_element {
            return Err(self.ctx.unsupported_node(
                node,
                format!(
                    "actuator default <{}> (its control model is not simulated by this engine)",
                    node.tag_name().name()
                ),
            ));
        }
        for (a, what) in [
            (
                spec.unsupported_dyn,
                "actuator dynamics (dyntype other than none, or a position timeconst)",
            ),
            (spec.unsupported_gain, "this gaintype (only fixed and affine)"),
            (spec.unsupported_bias, "this biastype (only none and affine)"),
        ] {
            if let Some(a) = a {
                return Err(self.ctx.unsupported(a.pos, a.element, Some(a.name), what));
            }
        }
        for t in ["site", "body", "jointinparent", "cranksite", "slidersite", "refsite"] {
            if let Some(a) = own(ch, t) {
                return Err(self.ctx.unsupported(
                    a.pos,
                    tag,
                    Some(t),
                    "only joint transmissions are supported (tendon ones once tendons are loaded)",
                ));
            }
        }
        let (ja, transmission) = match (own(ch, "joint"), own(ch, "tendon")) {
            (Some(_), Some(t)) => {
                return Err(self.ctx.bad(
                    &t,
                    format!("a {tag} actuator has one transmission: 'joint' or 'tendon'"),
                ));
            }
            (None, None) => {
                return Err(self
                    .ctx
                    .invalid_node(ch, format!("a {tag} actuator needs a 'joint' or a 'tendon'")));
            }
            (Some(ja), None) => {
                crate::model::work::tick(1);
                let joint = self
                    .index
                    .joints
                    .get(ja.value)
                    .copied()
                    .ok_or_else(|| self.ctx.bad(&ja, format!("unknown joint '{}'", ja.value)))?;
                if !matches!(self.joints[joint].kind, JointKind::Hinge | JointKind::Slide) {
                    return Err(self.ctx.unsupported(
                        ja.pos,
                        tag,
                        Some("joint"),
                        format!("actuators on {} joints", self.joints[joint].kind.name()),
                    ));
                }
                (ja, Transmission::Joint(joint))
            }
            (None, Some(ta)) => {
                crate::model::work::tick(1);
                let tendon = self
                    .index
                    .tendons
                    .get(ta.value)
                    .copied()
                    .ok_or_else(|| self.ctx.bad(&ta, format!("unknown tendon '{}'", ta.value)))?;
                (ta, Transmission::Tendon(tendon))
            }
        };
        let name = self.unique("actuator", own(ch, "name"))?;
        let gear = match spec.gear {
            Some(a) => {
                let g = self.ctx.floats(&a, 1, 6)?;
                if g.iter().skip(1).any(|x| *x != 0.0) {
                    self.ctx.warn(
                        a.pos,
                        "gear components after the first only apply to ball/free joints, ignored",
                    );
                }
                g[0]
            }
            None => 1.0,
        };
        if let Some(a) = spec.damping
            && self.ctx.floats(&a, 1, 3)?.iter().any(|x| *x != 0.0)
        {
            return Err(self
                .ctx
                .unsupported(a.pos, a.element, Some("damping"), "actuator damping"));
        }
        if let Some(a) = spec.armature
            && self.ctx.float(&a)? != 0.0
        {
            return Err(self
                .ctx
                .unsupported(a.pos, a.element, Some("armature"), "actuator armature"));
        }
        // inheritrange: a position servo's ctrlrange from its joint's range (MuJoCo's `position/@inheritrange`)
        let servo =
            spec.gain == GainKind::Fixed && spec.bias == BiasKind::Affine && spec.gainprm[0] == -spec.biasprm[1];
        let ctrlrange = if spec.inheritrange > 0.0 && servo {
            let range = match transmission {
                Transmission::Joint(j) => self.joints[j].range,
                Transmission::Tendon(t) => self.tendons[t].range,
            };
            let Some((lo, hi)) = range else {
                return Err(self
                    .ctx
                    .bad(&ja, format!("inheritrange is used but '{}' has no range", ja.value)));
            };
            let (mid, half) = ((lo + hi) / 2.0, spec.inheritrange * (hi - lo) / 2.0);
            Some((mid - half, mid + half))
        } else {
            self.actuator_limits(ch, spec.ctrllimited, spec.ctrlrange, "ctrl")?
        };
        let forcerange = self.actuator_limits(ch, spec.forcelimited, spec.forcerange, "force")?;
        Ok(Actuator {
            name,
            gear,
            ctrlrange,
            kind: spec.kind,
            transmission,
            gain: spec.gain,
            gainprm: spec.gainprm,
            bias: spec.bias,
            biasprm: spec.biasprm,
            forcerange,
        })
    }
}
