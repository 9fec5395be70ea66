//! Default classes (`<default>`): nested classes inherit their parent's attributes; an element takes its own
//! attribute, else the one of its class (`class`, else the nearest `childclass` of its ancestors, else "main").

use super::error::MjcfError;
use super::parse::{AttrVal, Ctx, Node, at, at_attr, check_attrs};
use std::collections::HashMap;
use std::rc::Rc;

/// Deepest nesting of `<default>` or `<body>` accepted (protects the recursive descent).
pub(crate) const MAX_DEPTH: usize = 200;

/// Actuator shortcut elements: in MuJoCo they all write one actuator default.
pub(crate) const ACTUATOR_TAGS: [&str; 10] = [
    "motor",
    "general",
    "position",
    "velocity",
    "intvelocity",
    "damper",
    "cylinder",
    "muscle",
    "adhesion",
    "plugin",
];

/// One value written for an attribute in a class (or a class it inherits from), with the values written before
/// it that it does not entirely cover: a persistent list, newest first, shared between a class and the classes
/// nested in it (cloning a class is O(attributes)). Values along it have strictly fewer numbers than the ones
/// before them (a value with as many numbers as an earlier one replaces it entirely, see [`ClassDef::layers`]).
#[derive(Debug)]
pub(crate) struct Layer<'a> {
    pub value: AttrVal<'a>,
    /// Whitespace-separated tokens in `value`.
    pub count: usize,
    pub earlier: Option<Rc<Layer<'a>>>,
}

/// The merged attributes of one class: (element kind, attribute) → value.
#[derive(Debug, Clone, Default)]
pub(crate) struct ClassDef<'a> {
    pub name: &'a str,
    attrs: HashMap<(&'static str, &'a str), AttrVal<'a>>,
    /// Every value written for (kind, attribute) along the class's chain that still shows through, newest first:
    /// MuJoCo's XML reader writes a vector attribute's numbers over the class's values, so a class's
    /// `friction="0.2"` over its parent's `friction="0.7 0.8 0.9"` gives 0.2 0.8 0.9 (`xml_native_reader.cc`,
    /// `ReadAttr` into the inherited default; measured on MuJoCo 4.0.1).
    layers: HashMap<(&'static str, &'a str), Rc<Layer<'a>>>,
    /// The class this one is nested in (`None` for a top-level class).
    pub parent: Option<&'a str>,
    /// This class's own actuator elements, in document order: as in MuJoCo, each one edits the class's single
    /// actuator default, which starts as the parent's (see `compile::ActSpec`).
    pub actuator_nodes: Vec<Node<'a>>,
}

impl<'a> ClassDef<'a> {
    pub fn get(&self, kind: &'static str, name: &str) -> Option<AttrVal<'a>> {
        self.attrs.get(&(kind, name)).copied()
    }

    /// The values written for (kind, attribute) along the class's chain that show through a vector of `n`
    /// numbers, oldest first: the newest one, then each earlier one while the later ones have fewer than `n`
    /// numbers (at most `n` + 1 values, whatever the nesting).
    pub fn layers(&self, kind: &'static str, name: &str, n: usize) -> Vec<AttrVal<'a>> {
        let mut out = Vec::new();
        let mut at = self.layers.get(&(kind, name));
        while let Some(l) = at {
            out.push(l.value);
            if l.count >= n {
                break;
            }
            at = l.earlier.as_ref();
        }
        out.reverse();
        out
    }

    /// Record `v` as the newest value of (kind, attribute): the earlier values with no more numbers than it are
    /// hidden by it and dropped, so the list's counts strictly decrease towards the newest.
    fn write(&mut self, kind: &'static str, v: AttrVal<'a>) {
        let count = v.value.split_ascii_whitespace().count();
        let mut earlier = self.layers.get(&(kind, v.name)).cloned();
        while let Some(l) = earlier.clone()
            && l.count <= count
        {
            earlier = l.earlier.clone();
        }
        self.layers.insert(
            (kind, v.name),
            Rc::new(Layer {
                value: v,
                count,
                earlier,
            }),
        );
        self.attrs.insert((kind, v.name), v);
    }
}

#[derive(Debug, Default)]
pub(crate) struct Defaults<'a> {
    classes: HashMap<&'a str, ClassDef<'a>>,
}

impl<'a> Defaults<'a> {
    pub fn main(&self) -> Option<&ClassDef<'a>> {
        self.classes.get("main")
    }
    /// Names of all classes.
    pub fn names(&self) -> impl Iterator<Item = &'a str> + '_ {
        self.classes.keys().copied()
    }
    /// The class called `name`.
    pub fn by_name(&self, name: &str) -> Option<&ClassDef<'a>> {
        self.classes.get(name)
    }
    /// The class named by attribute `a` (`class` or `childclass`), or an error naming it.
    pub fn class(&self, ctx: &Ctx<'a>, a: &AttrVal<'a>) -> Result<&ClassDef<'a>, MjcfError> {
        self.classes
            .get(a.value)
            .ok_or_else(|| ctx.bad(a, format!("unknown default class '{}'", a.value)))
    }

    /// Read all top-level `<default>` elements.
    pub fn build(ctx: &mut Ctx<'a>, tops: &[Node<'a>]) -> Result<Self, MjcfError> {
        let mut d = Defaults::default();
        for &top in tops {
            let name = top.attribute("class").unwrap_or("main");
            d.add(ctx, top, None, name, 0)?;
        }
        if !d.classes.contains_key("main") {
            d.classes.insert(
                "main",
                ClassDef {
                    name: "main",
                    ..Default::default()
                },
            );
        }
        Ok(d)
    }

    fn add(
        &mut self,
        ctx: &mut Ctx<'a>,
        node: Node<'a>,
        parent: Option<&ClassDef<'a>>,
        name: &'a str,
        depth: usize,
    ) -> Result<(), MjcfError> {
        if depth > MAX_DEPTH {
            return Err(ctx.invalid_node(node, format!("default classes nested deeper than {MAX_DEPTH}")));
        }
        // As MuJoCo: a second top-level <default> (e.g. one in an included file) adds to the "main" class.
        let merging = parent.is_none() && name == "main" && self.classes.contains_key("main");
        if self.classes.contains_key(name) && !merging {
            let at = node.attribute_node("class").map_or(at(node), |a| at_attr(node, a));
            return Err(ctx.invalid(
                at,
                "default",
                Some("class"),
                format!("duplicate default class '{name}'"),
            ));
        }
        for a in node.attributes() {
            if a.name() != "class" {
                ctx.warn(
                    at_attr(node, a),
                    format!("<default> attribute '{}' is unknown, ignored", a.name()),
                );
            }
        }
        let mut def = if merging {
            self.classes.get("main").cloned().unwrap_or_default()
        } else {
            parent.cloned().unwrap_or_default()
        };
        def.name = name;
        def.parent = parent.map(|p| p.name);
        def.actuator_nodes.clear();
        let mut nested = Vec::new();
        for child in ctx.elements(node) {
            let tag = child.tag_name().name();
            match tag {
                "default" => nested.push(child),
                "joint" | "geom" | "site" | "mesh" | "material" | "tendon" | "equality" | "pair" => {
                    let kind: &'static str = match tag {
                        "joint" => "joint",
                        "geom" => "geom",
                        "site" => "site",
                        "mesh" => "mesh",
                        "tendon" => "tendon",
                        "equality" => "equality",
                        "pair" => "pair",
                        _ => "material",
                    };
                    check_attrs(ctx, child, kind);
                    for a in child.attributes() {
                        // A pair's geoms are named by the pair itself (MuJoCo's schema has no geom1/geom2 in
                        // a default `<pair>`).
                        let per_element = kind == "pair" && matches!(a.name(), "geom1" | "geom2");
                        if a.name() == "name" || a.name() == "class" || per_element {
                            ctx.warn(
                                at_attr(child, a),
                                format!("attribute '{}' has no meaning in a default class, ignored", a.name()),
                            );
                            continue;
                        }
                        let mut v = AttrVal::of(child, a);
                        v.class = Some(name);
                        def.write(kind, v);
                    }
                }
                t if ACTUATOR_TAGS.contains(&t) => {
                    check_attrs(ctx, child, t);
                    def.actuator_nodes.push(child);
                }
                // Rendering-only or belonging to features that are rejected where they are used.
                "camera" | "light" | "texture" => {}
                _ => ctx.warn(at(child), format!("unknown element <{tag}> in <default>, ignored")),
            }
        }
        for child in nested {
            let Some(cname) = child.attribute("class") else {
                return Err(ctx.invalid_node(child, "a nested <default> needs a 'class' attribute"));
            };
            self.add(ctx, child, Some(&def), cname, depth + 1)?;
        }
        if self.classes.contains_key(name) && !merging {
            return Err(ctx.invalid_node(node, format!("duplicate default class '{name}'")));
        }
        self.classes.insert(name, def);
        Ok(())
    }
}
