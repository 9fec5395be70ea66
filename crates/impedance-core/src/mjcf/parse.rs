//! Reading attributes: located values (own or inherited from a default class), numbers, keywords and the
//! diagnostics context that turns byte offsets into file:line:column.

use super::defaults::ClassDef;
use super::error::{Location, MjcfError, Warning};

pub(crate) type Node<'a> = roxmltree::Node<'a, 'a>;

/// Where a node starts, as a position that names its document too: the memory address of its first byte in the
/// document's text. Every document of a model (the main file and its includes) stays alive, unmoved, for the
/// whole compile, so [`Ctx::line_col`] maps the address back to the file and line:column.
pub(crate) fn at(node: Node<'_>) -> usize {
    node.document().input_text().as_ptr() as usize + node.range().start
}

/// [`at`] for an attribute of `node`.
pub(crate) fn at_attr(node: Node<'_>, attr: roxmltree::Attribute<'_, '_>) -> usize {
    node.document().input_text().as_ptr() as usize + attr.range().start
}

/// Source context: the model's documents (main file first, then its includes) with their file names, the
/// `<include>` elements resolved to the document they name, and the warnings collected so far.
pub(crate) struct Ctx<'a> {
    pub docs: &'a [super::source::Parsed<'a>],
    /// Address ([`at`]) of each `<include>` element → index into `docs` of the file it includes.
    pub includes: std::collections::HashMap<usize, usize>,
    pub warnings: Vec<Warning>,
}

impl<'a> Ctx<'a> {
    /// The document holding position `pos` (see [`at`]) and the byte offset in its text.
    fn doc_at(&self, pos: usize) -> Option<(&'a super::source::Parsed<'a>, usize)> {
        self.docs.iter().find_map(|d| {
            let start = d.doc.input_text().as_ptr() as usize;
            let len = d.doc.input_text().len();
            (pos >= start && pos < start + len.max(1)).then(|| (d, pos - start))
        })
    }
    /// File name, line and column of position `pos` (see [`at`]).
    pub fn file_line_col(&self, pos: usize) -> (String, u32, u32) {
        match self.doc_at(pos) {
            Some((d, byte)) => {
                let p = d.doc.text_pos_at(byte);
                (d.name.clone(), p.row, p.col)
            }
            None => (self.docs.first().map(|d| d.name.clone()).unwrap_or_default(), 0, 0),
        }
    }
    /// The element children of `node`, each `<include>` replaced by the children of the included file's root
    /// element (recursively), as MuJoCo's parser does.
    pub fn elements(&self, node: Node<'a>) -> Vec<Node<'a>> {
        let mut out = Vec::new();
        self.push_elements(node, &mut out);
        out
    }
    fn push_elements(&self, node: Node<'a>, out: &mut Vec<Node<'a>>) {
        for ch in node.children().filter(|n| n.is_element()) {
            if ch.tag_name().name() == "include"
                && let Some(&i) = self.includes.get(&at(ch))
                && let Some(d) = self.docs.get(i)
            {
                // Depth and cycles were bounded when the files were read.
                self.push_elements(d.doc.root_element(), out);
            } else {
                out.push(ch);
            }
        }
    }
    pub fn warn(&mut self, pos: usize, message: impl Into<String>) {
        let (file, line, column) = self.file_line_col(pos);
        self.warnings.push(Warning {
            file,
            line,
            column,
            message: message.into(),
        });
    }
    /// The location of `element` (and `attribute`) at `pos`.
    pub fn locate(&self, pos: usize, element: &str, attribute: Option<&str>) -> Location {
        let (file, line, column) = self.file_line_col(pos);
        Location {
            file,
            line,
            column,
            element: element.to_string(),
            attribute: attribute.map(str::to_string),
        }
    }
    pub fn invalid(
        &self,
        byte: usize,
        element: &str,
        attribute: Option<&str>,
        message: impl Into<String>,
    ) -> MjcfError {
        MjcfError::Invalid {
            at: self.locate(byte, element, attribute),
            message: message.into(),
        }
    }
    pub fn unsupported(
        &self,
        byte: usize,
        element: &str,
        attribute: Option<&str>,
        message: impl Into<String>,
    ) -> MjcfError {
        MjcfError::Unsupported {
            at: self.locate(byte, element, attribute),
            message: message.into(),
        }
    }
    /// Error about an element as a whole (position of its start tag).
    pub fn invalid_node(&self, node: Node<'a>, message: impl Into<String>) -> MjcfError {
        self.invalid(at(node), node.tag_name().name(), None, message)
    }
    pub fn unsupported_node(&self, node: Node<'a>, message: impl Into<String>) -> MjcfError {
        self.unsupported(at(node), node.tag_name().name(), None, message)
    }

    /// Error about an attribute value.
    pub fn bad(&self, a: &AttrVal<'a>, message: impl Into<String>) -> MjcfError {
        let mut m: String = message.into();
        if let Some(c) = a.class {
            m.push_str(&format!(" (inherited from default class '{c}')"));
        }
        self.invalid(a.pos, a.element, Some(a.name), m)
    }

    /// Parse whitespace-separated finite numbers, between `min` and `max` of them.
    pub fn floats(&self, a: &AttrVal<'a>, min: usize, max: usize) -> Result<Vec<f64>, MjcfError> {
        let mut out = Vec::new();
        for tok in a.value.split_ascii_whitespace() {
            let v: f64 = tok
                .parse()
                .map_err(|_| self.bad(a, format!("'{tok}' is not a number")))?;
            if !v.is_finite() {
                return Err(self.bad(a, format!("'{tok}' is not a finite number")));
            }
            out.push(v);
            if out.len() > max {
                break;
            }
        }
        if out.len() < min || out.len() > max {
            let expect = if min == max {
                format!("{min}")
            } else {
                format!("{min} to {max}")
            };
            return Err(self.bad(a, format!("expected {expect} numbers, got '{}'", a.value.trim())));
        }
        Ok(out)
    }
    pub fn float(&self, a: &AttrVal<'a>) -> Result<f64, MjcfError> {
        Ok(self.floats(a, 1, 1)?[0])
    }
    pub fn vec3(&self, a: &AttrVal<'a>) -> Result<[f64; 3], MjcfError> {
        let v = self.floats(a, 3, 3)?;
        Ok([v[0], v[1], v[2]])
    }
    pub fn int(&self, a: &AttrVal<'a>) -> Result<i32, MjcfError> {
        a.value
            .trim()
            .parse::<i32>()
            .map_err(|_| self.bad(a, format!("'{}' is not an integer", a.value.trim())))
    }
    pub fn boolean(&self, a: &AttrVal<'a>) -> Result<bool, MjcfError> {
        match a.value.trim() {
            "true" => Ok(true),
            "false" => Ok(false),
            v => Err(self.bad(a, format!("'{v}' is not 'true' or 'false'"))),
        }
    }
    /// `true` / `false` / `auto` (→ `None`).
    pub fn tristate(&self, a: &AttrVal<'a>) -> Result<Option<bool>, MjcfError> {
        match a.value.trim() {
            "true" => Ok(Some(true)),
            "false" => Ok(Some(false)),
            "auto" => Ok(None),
            v => Err(self.bad(a, format!("'{v}' is not 'true', 'false' or 'auto'"))),
        }
    }
    /// One of `choices`; returns its index.
    pub fn keyword(&self, a: &AttrVal<'a>, choices: &[&str]) -> Result<usize, MjcfError> {
        let v = a.value.trim();
        choices
            .iter()
            .position(|c| *c == v)
            .ok_or_else(|| self.bad(a, format!("'{v}' is not one of {}", choices.join(", "))))
    }
}

/// An attribute value with where it was written (possibly in a default class).
#[derive(Debug, Clone, Copy)]
pub(crate) struct AttrVal<'a> {
    pub name: &'a str,
    pub value: &'a str,
    /// Position of the attribute in the sources (see [`at`]).
    pub pos: usize,
    /// Tag of the element it was written on.
    pub element: &'a str,
    /// Default class it came from, when inherited.
    pub class: Option<&'a str>,
}

impl<'a> AttrVal<'a> {
    pub fn of(node: Node<'a>, attr: roxmltree::Attribute<'a, 'a>) -> Self {
        AttrVal {
            name: attr.name(),
            value: attr.value(),
            pos: at_attr(node, attr),
            element: node.tag_name().name(),
            class: None,
        }
    }
}

/// An element with the default class that applies to it.
#[derive(Clone, Copy)]
pub(crate) struct Elem<'a, 'c> {
    pub node: Node<'a>,
    pub kind: &'static str,
    pub class: Option<&'c ClassDef<'a>>,
}

impl<'a, 'c> Elem<'a, 'c> {
    pub fn new(node: Node<'a>, kind: &'static str, class: Option<&'c ClassDef<'a>>) -> Self {
        Elem { node, kind, class }
    }
    /// The element's own attribute, else the one inherited from its class.
    pub fn get(&self, name: &str) -> Option<AttrVal<'a>> {
        if let Some(a) = self.own(name) {
            return Some(a);
        }
        self.class.and_then(|c| c.get(self.kind, name))
    }
    pub fn own(&self, name: &str) -> Option<AttrVal<'a>> {
        self.node.attribute_node(name).map(|a| AttrVal::of(self.node, a))
    }
}

/// Attributes an element kind implements; those it deliberately ignores without a word (visual or contact
/// parameters of an engine without rendering state or contacts); anything else gets a warning.
pub(crate) struct AttrSpec {
    pub implemented: &'static [&'static str],
    pub silent: &'static [&'static str],
}

/// Attributes every actuator element reads (transmissions other than `joint` are refused where they are read).
const ACTUATOR_COMMON: [&str; 17] = [
    "name",
    "class",
    "joint",
    "jointinparent",
    "tendon",
    "site",
    "refsite",
    "body",
    "cranksite",
    "slidersite",
    "gear",
    "ctrlrange",
    "ctrllimited",
    "forcelimited",
    "forcerange",
    "damping",
    "armature",
];
/// Actuator attributes without effect on a joint-driven actuator without internal dynamics.
const ACTUATOR_SILENT: [&str; 5] = ["group", "user", "lengthrange", "input", "cranklength"];

/// Sensor attributes without effect here (`user` data) or refused where they are read (sampling history).
const SENSOR_SILENT: [&str; 5] = ["user", "nsample", "interp", "delay", "interval"];

const ORIENT: [&str; 5] = ["quat", "euler", "axisangle", "xyaxes", "zaxis"];

pub(crate) fn spec(kind: &str) -> Option<AttrSpec> {
    let s = match kind {
        // sensors (mjcf/compile/sensors.rs): the sampling history attributes are refused where they are read
        "sensor_site" => AttrSpec {
            implemented: &["name", "site", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_frame" => AttrSpec {
            implemented: &["name", "objtype", "objname", "reftype", "refname", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_joint" => AttrSpec {
            implemented: &["name", "joint", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_actuator" => AttrSpec {
            implemented: &["name", "actuator", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_tendon" => AttrSpec {
            implemented: &["name", "tendon", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_body" => AttrSpec {
            implemented: &["name", "body", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "sensor_clock" => AttrSpec {
            implemented: &["name", "noise", "cutoff"],
            silent: &SENSOR_SILENT,
        },
        "joint" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "type",
                "pos",
                "axis",
                "range",
                "limited",
                "damping",
                "armature",
                "stiffness",
                "springref",
                "ref",
                "solreflimit",
                "solimplimit",
                "frictionloss",
                "solreffriction",
                "solimpfriction",
                "actuatorfrcrange",
                "actuatorfrclimited",
                "actuatorgravcomp",
            ],
            silent: &["group", "user"],
        },
        "tendon" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "range",
                "limited",
                "solreflimit",
                "solimplimit",
                "stiffness",
                "damping",
                "springlength",
                "frictionloss",
                "solreffriction",
                "solimpfriction",
                "margin",
                "armature",
            ],
            silent: &["group", "user", "rgba", "width", "material"],
        },
        "tendon_joint" => AttrSpec {
            implemented: &["joint", "coef"],
            silent: &[],
        },
        "equality" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "active",
                "solref",
                "solimp",
                "body1",
                "body2",
                "site1",
                "site2",
                "anchor",
                "relpose",
                "torquescale",
                "joint1",
                "joint2",
                "tendon1",
                "tendon2",
                "polycoef",
            ],
            silent: &[],
        },
        "geom" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "type",
                "size",
                "fromto",
                "pos",
                "quat",
                "euler",
                "axisangle",
                "xyaxes",
                "zaxis",
                "rgba",
                "material",
                "group",
                "contype",
                "conaffinity",
                "mesh",
                "mass",
                "density",
                "fitscale",
                "condim",
                "friction",
                "solmix",
                "solref",
                "solimp",
                "margin",
                "gap",
                "priority",
            ],
            silent: &["user", "fluidshape", "fluidcoef"],
        },
        "pair" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "geom1",
                "geom2",
                "condim",
                "friction",
                "solref",
                "solreffriction",
                "solimp",
                "margin",
                "gap",
            ],
            silent: &[],
        },
        "exclude" => AttrSpec {
            implemented: &["name", "body1", "body2"],
            silent: &[],
        },
        "site" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "pos",
                "quat",
                "euler",
                "axisangle",
                "xyaxes",
                "zaxis",
                "fromto",
                "type",
                "size",
            ],
            silent: &["rgba", "group", "material", "user"],
        },
        "mesh" => AttrSpec {
            implemented: &["name", "class", "file", "scale", "refpos", "refquat", "inertia"],
            silent: &["content_type", "smoothnormal", "maxhullvert"],
        },
        "material" => AttrSpec {
            implemented: &["name", "class", "rgba", "specular", "shininess", "texture"],
            silent: &[
                "texrepeat",
                "texuniform",
                "emission",
                "reflectance",
                "metallic",
                "roughness",
            ],
        },
        "motor" => AttrSpec {
            implemented: &ACTUATOR_COMMON,
            silent: &ACTUATOR_SILENT,
        },
        "general" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "joint",
                "jointinparent",
                "tendon",
                "site",
                "refsite",
                "body",
                "cranksite",
                "slidersite",
                "gear",
                "ctrlrange",
                "ctrllimited",
                "forcelimited",
                "forcerange",
                "damping",
                "armature",
                "gaintype",
                "biastype",
                "dyntype",
                "gainprm",
                "biasprm",
                "inheritrange",
            ],
            silent: &[
                "group",
                "user",
                "lengthrange",
                "input",
                "cranklength",
                "actlimited",
                "actrange",
                "actearly",
                "actdim",
                "dynprm",
            ],
        },
        "position" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "joint",
                "jointinparent",
                "tendon",
                "site",
                "refsite",
                "body",
                "cranksite",
                "slidersite",
                "gear",
                "ctrlrange",
                "ctrllimited",
                "forcelimited",
                "forcerange",
                "damping",
                "armature",
                "kp",
                "kv",
                "dampratio",
                "timeconst",
                "inheritrange",
            ],
            silent: &ACTUATOR_SILENT,
        },
        "velocity" => AttrSpec {
            implemented: &[
                "name",
                "class",
                "joint",
                "jointinparent",
                "tendon",
                "site",
                "refsite",
                "body",
                "cranksite",
                "slidersite",
                "gear",
                "ctrlrange",
                "ctrllimited",
                "forcelimited",
                "forcerange",
                "damping",
                "armature",
                "kv",
            ],
            silent: &ACTUATOR_SILENT,
        },
        "body" => AttrSpec {
            implemented: &[
                "name",
                "pos",
                "quat",
                "euler",
                "axisangle",
                "xyaxes",
                "zaxis",
                "childclass",
                "gravcomp",
            ],
            silent: &["user"],
        },
        "frame" => AttrSpec {
            implemented: &[
                "name",
                "pos",
                "quat",
                "euler",
                "axisangle",
                "xyaxes",
                "zaxis",
                "childclass",
            ],
            silent: &[],
        },
        "inertial" => AttrSpec {
            implemented: &[
                "pos",
                "quat",
                "euler",
                "axisangle",
                "xyaxes",
                "zaxis",
                "mass",
                "diaginertia",
                "fullinertia",
            ],
            silent: &[],
        },
        _ => return None,
    };
    Some(s)
}

/// Warn about every attribute of `node` that `kind` neither implements nor deliberately ignores.
pub(crate) fn check_attrs(ctx: &mut Ctx<'_>, node: Node<'_>, kind: &str) {
    let Some(s) = spec(kind) else { return };
    for a in node.attributes() {
        let n = a.name();
        if !s.implemented.contains(&n) && !s.silent.contains(&n) {
            ctx.warn(
                at_attr(node, a),
                format!(
                    "<{}> attribute '{n}' is not supported by this engine, ignored",
                    node.tag_name().name()
                ),
            );
        }
    }
}

/// The orientation attribute names, in MuJoCo's order.
pub(crate) fn orient_names() -> &'static [&'static str; 5] {
    &ORIENT
}
