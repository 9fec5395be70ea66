//! Default classes (`<default>`): nested classes inherit their parent's attributes; an element takes its own
//! attribute, else the one of its class (`class`, else the nearest `childclass` of its ancestors, else "main").

use super::error::MjcfError;
use super::parse::{AttrVal, Ctx, Node, at, at_attr, check_attrs};
use std::collections::HashMap;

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

/// The merged attributes of one class: (element kind, attribute) → value.
#[derive(Debug, Clone, Default)]
pub(crate) struct ClassDef<'a> {
    pub name: &'a str,
    attrs: HashMap<(&'static str, &'a str), AttrVal<'a>>,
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
                "joint" | "geom" | "site" | "mesh" | "material" | "tendon" | "equality" => {
                    let kind: &'static str = match tag {
                        "joint" => "joint",
                        "geom" => "geom",
                        "site" => "site",
                        "mesh" => "mesh",
                        "tendon" => "tendon",
                        "equality" => "equality",
                        _ => "material",
                    };
                    check_attrs(ctx, child, kind);
                    for a in child.attributes() {
                        if a.name() == "name" || a.name() == "class" {
                            ctx.warn(
                                at_attr(child, a),
                                format!("attribute '{}' has no meaning in a default class, ignored", a.name()),
                            );
                            continue;
                        }
                        let mut v = AttrVal::of(child, a);
                        v.class = Some(name);
                        def.attrs.insert((kind, a.name()), v);
                    }
                }
                t if ACTUATOR_TAGS.contains(&t) => {
                    check_attrs(ctx, child, t);
                    def.actuator_nodes.push(child);
                }
                // Rendering-only or belonging to features that are rejected where they are used.
                "camera" | "light" | "pair" | "texture" => {}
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
