//! Contact parameters: a geom's (`condim`, `friction`, `solmix`, `solref`, `solimp`, `margin`, `gap`,
//! `priority`) and the `<contact>` section's `<pair>`s and `<exclude>`s, compiled as MuJoCo 4.0.1 compiles them
//! (XML reference "body/geom", "contact/pair", "contact/exclude"; `mjs_defaultGeom` and `mjs_defaultPair` in
//! `user_init.c`; `mjCGeom::Compile`, `mjCPair::Compile`, `mjCBodyPair::Compile` in `user_objects.cc`; the
//! signature sort in `user_model.cc`), each rule measured on MuJoCo 4.0.1's compiled `mjModel`
//! (`tests/crosscheck_contact_params.rs`).
//!
//! MuJoCo 4.0.1 accepts some values that have no meaning for a contact; this loader refuses those that would
//! silently change what the author wrote — a negative friction coefficient, margin or gap, non-finite numbers —
//! and accepts, with a warning, those MuJoCo gives a harmless meaning: a negative `solmix` (weighs as 0 when two
//! geoms' solver parameters are mixed), a pair of geoms of one body (the contact cannot move anything) and an
//! exclude of a body with itself (a body never collides with itself).

use super::{Builder, Filled};
use crate::dynamics::{SOLIMP, SOLREF};
use crate::mjcf::error::MjcfError;
use crate::mjcf::parse::{AttrVal, Ctx, Elem, Node, at, at_attr, check_attrs};
use crate::model::{Condim, ContactExclude, ContactPair, FRICTION, GeomContact, body_pair_signature};

/// MuJoCo's pair friction default (`mjs_defaultPair`): sliding ×2, torsional, rolling ×2.
pub(crate) const PAIR_FRICTION: [f64; 5] = [1.0, 1.0, 0.005, 0.0001, 0.0001];

/// Most bodies a model may have, the world included: MuJoCo 4.0.1 refuses 65,534 or more ("number of bodies
/// plus flexes must be less than 65534", `mjCModel::Compile` in `user_model.cc`), which keeps body ids within
/// the 16 bits a pair signature gives each ([`crate::model::body_pair_signature`]).
pub(crate) const MAX_BODIES: usize = 65_533;

/// The names of the geoms `<pair>`s of these `<contact>` sections refer to: with compiler `discardvisual`,
/// MuJoCo keeps a visual geom a pair names (measured on 4.0.1).
pub(super) fn pair_geom_names<'a>(ctx: &Ctx<'a>, sections: &[Node<'a>]) -> std::collections::HashSet<&'a str> {
    let mut out = std::collections::HashSet::new();
    for &s in sections {
        for p in ctx.elements(s).into_iter().filter(|c| c.tag_name().name() == "pair") {
            out.extend(["geom1", "geom2"].iter().filter_map(|k| p.attribute(*k)));
        }
    }
    out
}

impl<'a, 'c> Builder<'a, 'c> {
    /// `condim` of a geom or pair: an integer among 1, 3, 4, 6 (MuJoCo: "invalid condim in geom" /
    /// "invalid condim in contact pair"); `None` when not written.
    fn condim(&self, e: &Elem<'a, '_>) -> Result<Option<Condim>, MjcfError> {
        let Some(a) = e.get("condim") else { return Ok(None) };
        let d = self.ctx.int(&a)?;
        match Condim::from_dim(i64::from(d)) {
            Some(c) => Ok(Some(c)),
            None => Err(self.ctx.bad(&a, format!("condim must be 1, 3, 4 or 6, got {d}"))),
        }
    }

    /// A distance attribute (`margin`, `gap`): finite and non-negative, 0 when not written (MuJoCo's default).
    fn distance(&self, e: &Elem<'a, '_>, name: &str) -> Result<f64, MjcfError> {
        let Some(a) = e.get(name) else { return Ok(0.0) };
        let v = self.ctx.float(&a)?;
        if v < 0.0 {
            return Err(self.ctx.bad(&a, format!("{name} must be non-negative, got {v}")));
        }
        Ok(v)
    }

    /// A geom's contact parameters, own attributes over its default class over MuJoCo's defaults
    /// (`mjs_defaultGeom`: condim 3, friction 1 0.005 0.0001, solmix 1, solref 0.02 1, solimp 0.9 0.95 0.001 0.5 2,
    /// margin and gap 0, priority 0); `friction`, `solref` and `solimp` are written component by component over
    /// the class's values as MuJoCo reads them ([`Builder::filled`]). Refused: a condim other than 1, 3, 4, 6 (as
    /// MuJoCo), negative friction, margin or gap, non-finite numbers; a negative solmix warns.
    pub(super) fn geom_contact(&mut self, e: &Elem<'a, '_>) -> Result<GeomContact, MjcfError> {
        let condim = self.condim(e)?.unwrap_or_default();
        let friction: Filled<'a, 3> = self.filled(e, "friction", FRICTION, 1)?;
        self.nonneg_filled(&friction, "friction")?;
        let solmix = match e.get("solmix") {
            Some(a) => {
                let v = self.ctx.float(&a)?;
                if v < 0.0 {
                    self.ctx.warn(
                        a.pos,
                        format!(
                            "negative solmix {v} weighs as 0 when two geoms' solref and solimp are mixed (as in MuJoCo)"
                        ),
                    );
                }
                v
            }
            None => 1.0,
        };
        let priority = match e.get("priority") {
            Some(a) => self.ctx.int(&a)?,
            None => 0,
        };
        Ok(GeomContact {
            condim,
            friction: friction.v,
            solmix,
            solref: self.solref_attr(e, "solref", SOLREF)?,
            solimp: self.solimp_attr(e, "solimp", SOLIMP)?,
            margin_m: self.distance(e, "margin")?,
            gap_m: self.distance(e, "gap")?,
            priority,
        })
    }

    /// Look up the object a required attribute of `n` names: `None` when the attribute is absent (refused as
    /// missing), else the attribute and the index `find` gives its value (refused, naming it, when unknown).
    fn named(
        &self,
        n: Node<'a>,
        attr: &str,
        kind: &str,
        find: impl Fn(&str) -> Option<usize>,
    ) -> Result<(AttrVal<'a>, usize), MjcfError> {
        let Some(a) = n.attribute_node(attr).map(|x| AttrVal::of(n, x)) else {
            return Err(self.ctx.invalid_node(n, format!("missing required attribute '{attr}'")));
        };
        crate::model::work::tick(1);
        let found = if a.value.is_empty() { None } else { find(a.value) };
        match found {
            Some(i) => Ok((a, i)),
            None => Err(self.ctx.bad(&a, format!("unknown {kind} '{}'", a.value))),
        }
    }

    /// One `<contact>` section: its `<pair>`s and `<exclude>`s, in file order, each with its body signature
    /// ([`body_pair_signature`]; the caller sorts them as MuJoCo does).
    pub(super) fn contact_section(
        &mut self,
        n: Node<'a>,
        pairs: &mut Vec<(u32, ContactPair)>,
        excludes: &mut Vec<(u32, ContactExclude)>,
    ) -> Result<(), MjcfError> {
        for a in n.attributes() {
            self.ctx.warn(
                at_attr(n, a),
                format!("<contact> attribute '{}' is unknown, ignored", a.name()),
            );
        }
        for ch in self.ctx.elements(n) {
            match ch.tag_name().name() {
                "pair" => {
                    let p = self.pair(ch)?;
                    let sig = body_pair_signature(self.geoms[p.geom1].body, self.geoms[p.geom2].body);
                    pairs.push((sig, p));
                }
                "exclude" => {
                    let x = self.exclude(ch)?;
                    excludes.push((body_pair_signature(x.body1, x.body2), x));
                }
                tag => self
                    .ctx
                    .warn(at(ch), format!("unknown element <{tag}> in <contact>, ignored")),
            }
        }
        Ok(())
    }

    /// `<pair>`: its geoms (required, by name), then its own attributes over its class (`class`, else "main")
    /// over MuJoCo's pair defaults (`mjs_defaultPair`) — as in MuJoCo 4.0.1, never the geoms' parameters;
    /// `friction` takes 1 to 5 numbers, the others keep their defaults. The geoms are swapped when geom1's body
    /// comes after geom2's (`mjCPair::Compile`). Refused: unknown or missing geoms, a condim other than 1, 3, 4,
    /// 6, negative friction, margin or gap, duplicate names; a pair of geoms of one body warns.
    fn pair(&mut self, n: Node<'a>) -> Result<ContactPair, MjcfError> {
        check_attrs(self.ctx, n, "pair");
        let e = Elem::new(n, "pair", self.class_of(n, None)?);
        let name = self.unique("pair", e.own("name"))?;
        let index = &self.index.geoms;
        let (a1, g1) = self.named(n, "geom1", "geom", |s| index.get(s).copied())?;
        let (a2, g2) = self.named(n, "geom2", "geom", |s| index.get(s).copied())?;
        let (b1, b2) = (self.geoms[g1].body, self.geoms[g2].body);
        if b1 == b2 {
            let msg = if g1 == g2 {
                format!(
                    "the pair makes geom '{}' collide with itself: its contact cannot move anything (MuJoCo accepts it)",
                    a1.value
                )
            } else {
                format!(
                    "geoms '{}' and '{}' are both on body '{}': their contact cannot move anything (MuJoCo accepts it)",
                    a1.value, a2.value, self.bodies[b1].name
                )
            };
            self.ctx.warn(at(n), msg);
        }
        let (geom1, geom2) = if b1 > b2 { (g2, g1) } else { (g1, g2) };
        let friction: Filled<'a, 5> = self.filled(&e, "friction", PAIR_FRICTION, 1)?;
        self.nonneg_filled(&friction, "friction")?;
        Ok(ContactPair {
            name,
            geom1,
            geom2,
            condim: self.condim(&e)?.unwrap_or_default(),
            friction: friction.v,
            solref: self.solref_attr(&e, "solref", SOLREF)?,
            solreffriction: self.solref_attr(&e, "solreffriction", [0.0, 0.0])?,
            solimp: self.solimp_attr(&e, "solimp", SOLIMP)?,
            margin_m: self.distance(&e, "margin")?,
            gap_m: self.distance(&e, "gap")?,
        })
    }

    /// `<exclude>`: two bodies by name (required), stored in id order (`mjCBodyPair::Compile`). Refused: unknown
    /// or missing bodies, duplicate names; a body excluded from itself warns (MuJoCo accepts it; a body never
    /// collides with itself).
    fn exclude(&mut self, n: Node<'a>) -> Result<ContactExclude, MjcfError> {
        check_attrs(self.ctx, n, "exclude");
        let name = self.unique("exclude", n.attribute_node("name").map(|x| AttrVal::of(n, x)))?;
        let index = &self.index.bodies;
        let (a1, b1) = self.named(n, "body1", "body", |s| index.get(s).copied())?;
        let (_, b2) = self.named(n, "body2", "body", |s| index.get(s).copied())?;
        if b1 == b2 {
            self.ctx.warn(
                at(n),
                format!(
                    "excludes body '{}' from contacts with itself, which never happen (MuJoCo accepts it)",
                    a1.value
                ),
            );
        }
        Ok(ContactExclude {
            name,
            body1: b1.min(b2),
            body2: b1.max(b2),
        })
    }
}
