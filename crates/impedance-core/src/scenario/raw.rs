//! The scenario file as serde reads it, before it becomes the typed [`Scenario`](super::Scenario).
//!
//! Why a separate, flat form: serde's internally tagged and untagged enums (`kind = "polygon"`, a gain that is a
//! number or a list) buffer their input, which loses the TOML position and the field, so an error inside a term
//! was reported as "data did not match any variant of untagged enum Gain" at the term's table. Here every term
//! and target is one struct with every field optional: TOML errors keep their line, column and field path, and
//! [`RawTerm::into_term`] checks which fields the `kind` takes, naming the field that is missing or foreign.

use super::{
    ArmSpec, EndEffector, Gain, InitialPosture, JointTarget, OrientationTarget, PointTarget, Scenario, TermSpec,
};
use serde::Deserialize;
use std::collections::BTreeMap;

/// `(field path, message)` of a check that failed.
pub(super) type FieldError = (String, String);

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawScenario {
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default = "default_model")]
    model: String,
    duration: f64,
    #[serde(default)]
    sample_interval: Option<f64>,
    #[serde(default)]
    keyframe: Option<String>,
    #[serde(default)]
    timestep: Option<f64>,
    #[serde(default)]
    contact_capacity: Option<usize>,
    arms: BTreeMap<String, RawArm>,
}

fn default_model() -> String {
    "baxter".into()
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawArm {
    #[serde(default)]
    joints: Option<Vec<String>>,
    #[serde(default)]
    initial_q: Option<Vec<f64>>,
    #[serde(default)]
    keyframe: Option<String>,
    #[serde(default)]
    site: Option<String>,
    #[serde(default)]
    body: Option<String>,
    #[serde(default)]
    point: Option<Vec<f64>>,
    #[serde(default)]
    terms: Vec<RawTerm>,
}

/// Every field any term kind has; [`RawTerm::into_term`] checks which ones `kind` takes.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTerm {
    kind: RawTermKind,
    stiffness: Option<Gain>,
    damping: Option<Gain>,
    target: Option<RawTarget>,
    damped_lambda: Option<f64>,
    null_space: Option<bool>,
    enabled: Option<bool>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum RawTermKind {
    Joint,
    Position,
    Orientation,
    Osc,
    Gravity,
}

/// Every field any target kind has (joint, point and orientation targets alike).
#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct RawTarget {
    kind: Option<String>,
    q: Option<Vec<f64>>,
    p: Option<Vec<f64>>,
    start: Option<Vec<f64>>,
    end: Option<Vec<f64>>,
    end_offset: Option<Vec<f64>>,
    t0: Option<f64>,
    duration: Option<f64>,
    center: Option<Vec<f64>>,
    radius: Option<f64>,
    omega: Option<f64>,
    phase: Option<f64>,
    vertices: Option<Vec<Vec<f64>>>,
    edge_duration: Option<f64>,
    hold: Option<f64>,
    rotation: Option<Vec<Vec<f64>>>,
}

impl RawScenario {
    /// The typed scenario; shapes of vectors and which fields each kind takes are checked here, values (finite,
    /// positive, SPD) by [`Scenario::check`](super::Scenario).
    pub(super) fn into_scenario(self) -> Result<Scenario, FieldError> {
        let mut arms = BTreeMap::new();
        for (name, arm) in self.arms {
            let at = format!("arms.{name}");
            let mut terms = Vec::with_capacity(arm.terms.len());
            for (i, term) in arm.terms.into_iter().enumerate() {
                terms.push(term.into_term(&format!("{at}.terms[{i}]"))?);
            }
            let initial = match (arm.initial_q, arm.keyframe) {
                (Some(q), None) => InitialPosture::Q(q),
                (None, Some(k)) => InitialPosture::Keyframe(k),
                (None, None) => InitialPosture::Model,
                (Some(_), Some(_)) => {
                    return Err((
                        format!("{at}.keyframe"),
                        "give `initial_q` or `keyframe`, not both".into(),
                    ));
                }
            };
            let end_effector = match (arm.site, arm.body) {
                (Some(_), Some(_)) => {
                    return Err((format!("{at}.body"), "give `site` or `body`, not both".into()));
                }
                (None, Some(body)) => {
                    let point = match arm.point {
                        Some(p) => fixed::<3>(p, &format!("{at}.point"))?,
                        None => [0.0; 3],
                    };
                    EndEffector::Body { body, point }
                }
                (Some(site), None) => {
                    if arm.point.is_some() {
                        return Err((
                            format!("{at}.point"),
                            "`point` goes with `body`, not with `site`".into(),
                        ));
                    }
                    EndEffector::Site(site)
                }
                (None, None) => {
                    if arm.point.is_some() {
                        return Err((format!("{at}.point"), "`point` goes with `body`".into()));
                    }
                    EndEffector::Site(format!("{name}_ee"))
                }
            };
            arms.insert(
                name,
                ArmSpec {
                    joints: arm.joints,
                    end_effector,
                    initial,
                    terms,
                },
            );
        }
        Ok(Scenario {
            name: self.name,
            description: self.description,
            model: self.model,
            duration: self.duration,
            sample_interval: self.sample_interval,
            keyframe: self.keyframe,
            timestep: self.timestep,
            contact_capacity: self.contact_capacity,
            arms,
        })
    }
}

fn required<T>(v: Option<T>, at: &str, field: &str, kind: &str) -> Result<T, FieldError> {
    v.ok_or_else(|| (format!("{at}.{field}"), format!("missing: a {kind} needs `{field}`")))
}

fn foreign<T>(v: &Option<T>, at: &str, field: &str, kind: &str, takes: &str) -> Result<(), FieldError> {
    match v {
        Some(_) => Err((
            format!("{at}.{field}"),
            format!("not a field of a {kind} (it takes {takes})"),
        )),
        None => Ok(()),
    }
}

/// A vector of exactly `n` numbers (`[f64; N]` fields).
fn fixed<const N: usize>(v: Vec<f64>, field: &str) -> Result<[f64; N], FieldError> {
    let len = v.len();
    v.try_into()
        .map_err(|_| (field.to_string(), format!("needs {N} values, got {len}")))
}

impl RawTerm {
    fn into_term(self, at: &str) -> Result<TermSpec, FieldError> {
        let enabled = self.enabled.unwrap_or(true);
        let (kind, takes) = match self.kind {
            RawTermKind::Gravity => {
                // no gains and no target: every other field is foreign
                let (kind, takes) = ("gravity term", "enabled");
                foreign(&self.stiffness, at, "stiffness", kind, takes)?;
                foreign(&self.damping, at, "damping", kind, takes)?;
                foreign(&self.target, at, "target", kind, takes)?;
                foreign(&self.damped_lambda, at, "damped_lambda", kind, takes)?;
                foreign(&self.null_space, at, "null_space", kind, takes)?;
                return Ok(TermSpec::Gravity { enabled });
            }
            RawTermKind::Joint => ("joint term", "stiffness, damping, target, null_space, enabled"),
            RawTermKind::Position => ("position term", "stiffness, damping, target, enabled"),
            RawTermKind::Orientation => ("orientation term", "stiffness, damping, target, enabled"),
            RawTermKind::Osc => ("osc term", "stiffness, damping, target, damped_lambda, enabled"),
        };
        if !matches!(self.kind, RawTermKind::Osc) {
            foreign(&self.damped_lambda, at, "damped_lambda", kind, takes)?;
        }
        if !matches!(self.kind, RawTermKind::Joint) {
            foreign(&self.null_space, at, "null_space", kind, takes)?;
        }
        let stiffness = required(self.stiffness, at, "stiffness", kind)?;
        let damping = required(self.damping, at, "damping", kind)?;
        let target_at = format!("{at}.target");
        Ok(match self.kind {
            RawTermKind::Joint => TermSpec::Joint {
                stiffness,
                damping,
                target: required(self.target, at, "target", kind)?.into_joint(&target_at)?,
                null_space: self.null_space.unwrap_or(false),
                enabled,
            },
            RawTermKind::Position => TermSpec::Position {
                stiffness,
                damping,
                target: required(self.target, at, "target", kind)?.into_point(&target_at)?,
                enabled,
            },
            RawTermKind::Osc => TermSpec::Osc {
                stiffness,
                damping,
                target: required(self.target, at, "target", kind)?.into_point(&target_at)?,
                damped_lambda: self.damped_lambda,
                enabled,
            },
            RawTermKind::Gravity => TermSpec::Gravity { enabled },
            RawTermKind::Orientation => {
                let scalar = |g: Gain, field: &str| match g {
                    Gain::Scalar(k) => Ok(k),
                    _ => Err((
                        format!("{at}.{field}"),
                        "an orientation term takes one number (k·I)".to_string(),
                    )),
                };
                TermSpec::Orientation {
                    stiffness: scalar(stiffness, "stiffness")?,
                    damping: scalar(damping, "damping")?,
                    target: self.target.unwrap_or_default().into_orientation(&target_at)?,
                    enabled,
                }
            }
        })
    }
}

/// The fields a target of each kind takes, for [`RawTarget::only`].
const JOINT_TARGETS: &str = "`initial`, `constant` or `min_jerk`";
const POINT_TARGETS: &str = "`initial`, `constant`, `min_jerk`, `circle` or `polygon`";
const ORIENTATION_TARGETS: &str = "`initial` or `constant`";

impl RawTarget {
    /// The fields that are set, by name.
    fn set_fields(&self) -> Vec<&'static str> {
        let mut names = Vec::new();
        let mut add = |set: bool, name: &'static str| {
            if set {
                names.push(name);
            }
        };
        add(self.q.is_some(), "q");
        add(self.p.is_some(), "p");
        add(self.start.is_some(), "start");
        add(self.end.is_some(), "end");
        add(self.end_offset.is_some(), "end_offset");
        add(self.t0.is_some(), "t0");
        add(self.duration.is_some(), "duration");
        add(self.center.is_some(), "center");
        add(self.radius.is_some(), "radius");
        add(self.omega.is_some(), "omega");
        add(self.phase.is_some(), "phase");
        add(self.vertices.is_some(), "vertices");
        add(self.edge_duration.is_some(), "edge_duration");
        add(self.hold.is_some(), "hold");
        add(self.rotation.is_some(), "rotation");
        names
    }

    /// Refuse any field that a target of `kind` does not take.
    fn only(&self, at: &str, kind: &str, takes: &[&str]) -> Result<(), FieldError> {
        match self.set_fields().into_iter().find(|f| !takes.contains(f)) {
            Some(f) => Err((
                format!("{at}.{f}"),
                format!(
                    "not a field of a `{kind}` target (it takes {})",
                    if takes.is_empty() {
                        "no fields".to_string()
                    } else {
                        takes.join(", ")
                    }
                ),
            )),
            None => Ok(()),
        }
    }

    fn kind(&self, at: &str, choices: &str) -> Result<String, FieldError> {
        self.kind
            .clone()
            .ok_or_else(|| (format!("{at}.kind"), format!("missing: the target's kind ({choices})")))
    }

    fn into_joint(self, at: &str) -> Result<JointTarget, FieldError> {
        let kind = self.kind(at, JOINT_TARGETS)?;
        let req = |v, f| required(v, at, f, &format!("`{kind}` target"));
        Ok(match kind.as_str() {
            "initial" => {
                self.only(at, &kind, &[])?;
                JointTarget::Initial
            }
            "constant" => {
                self.only(at, &kind, &["q"])?;
                JointTarget::Constant { q: req(self.q, "q")? }
            }
            "min_jerk" => {
                self.only(at, &kind, &["start", "end", "t0", "duration"])?;
                JointTarget::MinJerk {
                    start: self.start,
                    end: req(self.end, "end")?,
                    t0: required(self.t0, at, "t0", "`min_jerk` target")?,
                    duration: required(self.duration, at, "duration", "`min_jerk` target")?,
                }
            }
            other => return Err(unknown_kind(at, other, JOINT_TARGETS)),
        })
    }

    fn into_point(self, at: &str) -> Result<PointTarget, FieldError> {
        let kind = self.kind(at, POINT_TARGETS)?;
        let what = format!("`{kind}` target");
        let num = |v: Option<f64>, f: &str| required(v, at, f, &what);
        let vec3 = |v: Option<Vec<f64>>, f: &str| fixed::<3>(required(v, at, f, &what)?, &format!("{at}.{f}"));
        let opt3 = |v: Option<Vec<f64>>, f: &str| v.map(|v| fixed::<3>(v, &format!("{at}.{f}"))).transpose();
        Ok(match kind.as_str() {
            "initial" => {
                self.only(at, &kind, &[])?;
                PointTarget::Initial
            }
            "constant" => {
                self.only(at, &kind, &["p"])?;
                PointTarget::Constant { p: vec3(self.p, "p")? }
            }
            "min_jerk" => {
                self.only(at, &kind, &["start", "end", "end_offset", "t0", "duration"])?;
                PointTarget::MinJerk {
                    start: opt3(self.start, "start")?,
                    end: opt3(self.end, "end")?,
                    end_offset: opt3(self.end_offset, "end_offset")?,
                    t0: num(self.t0, "t0")?,
                    duration: num(self.duration, "duration")?,
                }
            }
            "circle" => {
                self.only(at, &kind, &["center", "radius", "omega", "phase"])?;
                PointTarget::Circle {
                    center: vec3(self.center, "center")?,
                    radius: num(self.radius, "radius")?,
                    omega: num(self.omega, "omega")?,
                    phase: self.phase.unwrap_or(0.0),
                }
            }
            "polygon" => {
                self.only(at, &kind, &["vertices", "t0", "edge_duration", "hold"])?;
                let vertices = required(self.vertices, at, "vertices", &what)?
                    .into_iter()
                    .enumerate()
                    .map(|(i, v)| fixed::<3>(v, &format!("{at}.vertices[{i}]")))
                    .collect::<Result<Vec<_>, _>>()?;
                PointTarget::Polygon {
                    vertices,
                    t0: num(self.t0, "t0")?,
                    edge_duration: num(self.edge_duration, "edge_duration")?,
                    hold: self.hold.unwrap_or(0.0),
                }
            }
            other => return Err(unknown_kind(at, other, POINT_TARGETS)),
        })
    }

    fn into_orientation(self, at: &str) -> Result<OrientationTarget, FieldError> {
        let kind = self.kind.clone().unwrap_or_else(|| "initial".into());
        Ok(match kind.as_str() {
            "initial" => {
                self.only(at, &kind, &[])?;
                OrientationTarget::Initial
            }
            "constant" => {
                self.only(at, &kind, &["rotation"])?;
                let rows = required(self.rotation, at, "rotation", "`constant` target")?;
                let n = rows.len();
                let rows: [Vec<f64>; 3] = rows
                    .try_into()
                    .map_err(|_| (format!("{at}.rotation"), format!("needs 3 rows, got {n}")))?;
                let [a, b, c] = rows;
                OrientationTarget::Constant {
                    rotation: [
                        fixed::<3>(a, &format!("{at}.rotation[0]"))?,
                        fixed::<3>(b, &format!("{at}.rotation[1]"))?,
                        fixed::<3>(c, &format!("{at}.rotation[2]"))?,
                    ],
                }
            }
            other => return Err(unknown_kind(at, other, ORIENTATION_TARGETS)),
        })
    }
}

fn unknown_kind(at: &str, kind: &str, choices: &str) -> FieldError {
    (
        format!("{at}.kind"),
        format!("unknown target kind `{}` (expected {choices})", kind.escape_debug()),
    )
}

/// A gain is a number (k·I), a list of numbers (the diagonal) or a list of rows (a full matrix). Deserialized by
/// hand, not as an untagged enum, so a wrong type is reported at the field with what was expected.
impl<'de> Deserialize<'de> for Gain {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Gain, D::Error> {
        struct GainVisitor;
        const EXPECTED: &str = "a number (k·I), a list of numbers (the diagonal) or a list of rows (a full matrix)";
        impl<'de> serde::de::Visitor<'de> for GainVisitor {
            type Value = Gain;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str(EXPECTED)
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Gain, E> {
                Ok(Gain::Scalar(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Gain, A::Error> {
                let mut numbers = Vec::new();
                let mut rows = Vec::new();
                while let Some(entry) = seq.next_element::<NumberOrRow>()? {
                    match entry {
                        NumberOrRow::Number(x) => numbers.push(x),
                        NumberOrRow::Row(r) => rows.push(r),
                    }
                    if !numbers.is_empty() && !rows.is_empty() {
                        return Err(serde::de::Error::custom(format!(
                            "mixes numbers and rows; expected {EXPECTED}"
                        )));
                    }
                }
                Ok(if rows.is_empty() {
                    Gain::Diagonal(numbers)
                } else {
                    Gain::Full(rows)
                })
            }
        }
        d.deserialize_any(GainVisitor)
    }
}

/// One entry of a gain list: a number (diagonal) or a row (full matrix).
enum NumberOrRow {
    Number(f64),
    Row(Vec<f64>),
}

impl<'de> Deserialize<'de> for NumberOrRow {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<NumberOrRow, D::Error> {
        struct EntryVisitor;
        impl<'de> serde::de::Visitor<'de> for EntryVisitor {
            type Value = NumberOrRow;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or a row (a list of numbers)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<NumberOrRow, E> {
                Ok(NumberOrRow::Number(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<NumberOrRow, E> {
                Ok(NumberOrRow::Number(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<NumberOrRow, E> {
                Ok(NumberOrRow::Number(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<NumberOrRow, A::Error> {
                let mut row = Vec::new();
                while let Some(x) = seq.next_element::<f64>()? {
                    row.push(x);
                }
                Ok(NumberOrRow::Row(row))
            }
        }
        d.deserialize_any(EntryVisitor)
    }
}
