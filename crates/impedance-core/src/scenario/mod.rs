//! Scenario files: one experiment as editable TOML (serde). A scenario names the model, the duration and output
//! sample interval, and per arm (`[arms.<name>]`, any name) which joints it is — a `joints` list, or found from
//! its end-effector `site` by walking to the root — its initial posture (`initial_q`, or a model `keyframe`) and the
//! list of controller terms with their gains and virtual trajectories. The report's experiments are presets in
//! `assets/scenarios/`.
//!
//! The arm's joints are driven by torques through the actuators on them: a servo there (a `position` or
//! `general` actuator with a bias) is turned into a torque motor with the servo's force range while the scenario
//! runs ([`crate::model::Actuator::as_torque_motor`]); the model's other actuators (a gripper's servo) keep
//! working, at the controls of the scenario's `keyframe` (or 0).
//!
//! This module only reads and checks the file (everything that does not need the model); the runner resolves
//! names against the model and builds the controllers.

pub mod playground;
mod raw;

use std::collections::BTreeMap;
use std::path::Path;

/// The embedded default model: Impedance Lab's Baxter MJCF.
pub const BAXTER_XML: &str = include_str!("../../../../assets/baxter/baxter.xml");

/// The presets, embedded so the binary (and the browser build) carries them: (file name, text).
pub const PRESETS: &[(&str, &str)] = &[
    ("fig2.toml", include_str!("../../../../assets/scenarios/fig2.toml")),
    ("fig3.toml", include_str!("../../../../assets/scenarios/fig3.toml")),
    ("fig4.toml", include_str!("../../../../assets/scenarios/fig4.toml")),
    ("fig6.toml", include_str!("../../../../assets/scenarios/fig6.toml")),
    (
        "fig6_swapped.toml",
        include_str!("../../../../assets/scenarios/fig6_swapped.toml"),
    ),
    (
        "fig7_osc.toml",
        include_str!("../../../../assets/scenarios/fig7_osc.toml"),
    ),
    (
        "fig7_impedance.toml",
        include_str!("../../../../assets/scenarios/fig7_impedance.toml"),
    ),
    (
        "fig7_impedance_swapped.toml",
        include_str!("../../../../assets/scenarios/fig7_impedance_swapped.toml"),
    ),
    ("fig8.toml", include_str!("../../../../assets/scenarios/fig8.toml")),
    (
        "fig8_task_only.toml",
        include_str!("../../../../assets/scenarios/fig8_task_only.toml"),
    ),
    (
        "fig8_null_space.toml",
        include_str!("../../../../assets/scenarios/fig8_null_space.toml"),
    ),
];

/// Presets on the built-in Menagerie robots (their models are fetched by the program, not embedded): (file
/// name, text).
pub const ROBOT_PRESETS: &[(&str, &str)] = &[
    (
        "panda_playground.toml",
        include_str!("../../../../assets/scenarios/panda_playground.toml"),
    ),
    (
        "panda_circle.toml",
        include_str!("../../../../assets/scenarios/panda_circle.toml"),
    ),
    (
        "panda_singularity.toml",
        include_str!("../../../../assets/scenarios/panda_singularity.toml"),
    ),
    (
        "panda_singularity_impedance.toml",
        include_str!("../../../../assets/scenarios/panda_singularity_impedance.toml"),
    ),
    (
        "iiwa14_playground.toml",
        include_str!("../../../../assets/scenarios/iiwa14_playground.toml"),
    ),
    (
        "iiwa14_circle.toml",
        include_str!("../../../../assets/scenarios/iiwa14_circle.toml"),
    ),
    (
        "iiwa14_singularity.toml",
        include_str!("../../../../assets/scenarios/iiwa14_singularity.toml"),
    ),
    (
        "iiwa14_singularity_impedance.toml",
        include_str!("../../../../assets/scenarios/iiwa14_singularity_impedance.toml"),
    ),
    (
        "xarm7_playground.toml",
        include_str!("../../../../assets/scenarios/xarm7_playground.toml"),
    ),
    (
        "xarm7_circle.toml",
        include_str!("../../../../assets/scenarios/xarm7_circle.toml"),
    ),
    (
        "xarm7_singularity.toml",
        include_str!("../../../../assets/scenarios/xarm7_singularity.toml"),
    ),
    (
        "xarm7_singularity_impedance.toml",
        include_str!("../../../../assets/scenarios/xarm7_singularity_impedance.toml"),
    ),
    (
        "gen3_playground.toml",
        include_str!("../../../../assets/scenarios/gen3_playground.toml"),
    ),
    (
        "gen3_circle.toml",
        include_str!("../../../../assets/scenarios/gen3_circle.toml"),
    ),
    (
        "gen3_singularity.toml",
        include_str!("../../../../assets/scenarios/gen3_singularity.toml"),
    ),
    (
        "gen3_singularity_impedance.toml",
        include_str!("../../../../assets/scenarios/gen3_singularity_impedance.toml"),
    ),
    (
        "aloha_playground.toml",
        include_str!("../../../../assets/scenarios/aloha_playground.toml"),
    ),
    (
        "aloha_circle.toml",
        include_str!("../../../../assets/scenarios/aloha_circle.toml"),
    ),
    (
        "aloha_singularity.toml",
        include_str!("../../../../assets/scenarios/aloha_singularity.toml"),
    ),
    (
        "aloha_singularity_impedance.toml",
        include_str!("../../../../assets/scenarios/aloha_singularity_impedance.toml"),
    ),
];

/// A scenario file as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    pub name: String,
    pub description: String,
    /// `"baxter"` for the embedded model, else an MJCF path relative to the scenario file.
    pub model: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Output sample interval (s), a whole number of timesteps; every step when absent.
    pub sample_interval: Option<f64>,
    /// A model keyframe to start from (its qpos, and ctrl for the actuators the arms do not drive); else qpos0 and
    /// zero controls. Each arm's own initial posture is then set over it.
    pub keyframe: Option<String>,
    /// The integrator's timestep (s) instead of the model's: a torque-driven arm whose servos no longer damp it
    /// implicitly may need a shorter one than the model was tuned for.
    pub timestep: Option<f64>,
    /// Contacts the simulation keeps per step instead of the model's default
    /// ([`crate::collision::driver::contact_capacity`]); 1 to [`crate::collision::driver::MAX_CONTACT_CAPACITY`],
    /// and within the engine's dense-array limit for the model. A step that finds more stops the run, reported.
    pub contact_capacity: Option<usize>,
    /// Per arm, in name order.
    pub arms: BTreeMap<String, ArmSpec>,
}

/// One arm: which joints, where it starts and what controls it.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmSpec {
    /// The arm's joints, root first; absent: the hinge and slide joints that move the end effector.
    pub joints: Option<Vec<String>>,
    pub end_effector: EndEffector,
    pub initial: InitialPosture,
    pub terms: Vec<TermSpec>,
}

/// The point the task-space terms control.
#[derive(Debug, Clone, PartialEq)]
pub enum EndEffector {
    /// A site of the model (`site`; default `<arm>_ee`).
    Site(String),
    /// A point fixed in a body (`body`, `point` in the body's frame, m, default its origin), for models without
    /// a site there: the runner adds a site `<arm>_ee` at it.
    Body { body: String, point: [f64; 3] },
}

/// Where an arm's joints start (at rest).
#[derive(Debug, Clone, PartialEq)]
pub enum InitialPosture {
    /// The joint positions (rad, m), one per joint of the arm.
    Q(Vec<f64>),
    /// The arm's joints as in the model's keyframe of this name.
    Keyframe(String),
    /// As the scenario's keyframe sets them, else the model's qpos0.
    Model,
}

impl ArmSpec {
    /// The number of joints when the file says it (a `joints` list or an `initial_q`), for checks before the
    /// model is loaded.
    pub fn stated_joint_count(&self) -> Option<usize> {
        match (&self.joints, &self.initial) {
            (Some(j), _) => Some(j.len()),
            (None, InitialPosture::Q(q)) => Some(q.len()),
            _ => None,
        }
    }
}

/// A stiffness or damping: `k` (k·I), `[k1, k2, …]` (diagonal) or a full matrix `[[…], …]` (rows).
#[derive(Debug, Clone, PartialEq)]
pub enum Gain {
    Scalar(f64),
    Diagonal(Vec<f64>),
    Full(Vec<Vec<f64>>),
}

/// One controller term (Eq. 2, 3, 4 or 8) with its gains and target.
#[derive(Debug, Clone, PartialEq)]
pub enum TermSpec {
    /// Joint-space impedance (Eq. 2).
    Joint {
        stiffness: Gain,
        damping: Gain,
        target: JointTarget,
        /// `null_space = true`: the torque goes through Khatib's dynamically consistent null-space projector of
        /// the arm's task terms ([`crate::control::null_space`]), so it no longer disturbs the task.
        null_space: bool,
        enabled: bool,
    },
    /// Task-space position impedance (Eq. 3).
    Position {
        stiffness: Gain,
        damping: Gain,
        target: PointTarget,
        enabled: bool,
    },
    /// Task-space orientation impedance (Eq. 4), scalar gains.
    Orientation {
        stiffness: f64,
        damping: f64,
        target: OrientationTarget,
        enabled: bool,
    },
    /// Gravity compensation g(q) on the arm's joints (for models with gravity).
    Gravity { enabled: bool },
    /// Operational space control (Eq. 8), position part.
    Osc {
        stiffness: Gain,
        damping: Gain,
        target: PointTarget,
        /// λ of the optional damped inverse Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹; absent = the exact inverse (the report's).
        damped_lambda: Option<f64>,
        enabled: bool,
    },
}

/// Virtual joint trajectory q0(t) of the arm's joints.
#[derive(Debug, Clone, PartialEq)]
pub enum JointTarget {
    /// Hold the initial posture.
    Initial,
    Constant {
        q: Vec<f64>,
    },
    /// Minimum jerk (Eq. 6) from `start` (default: the initial posture) to `end`.
    MinJerk {
        start: Option<Vec<f64>>,
        end: Vec<f64>,
        t0: f64,
        duration: f64,
    },
}

/// Virtual end-effector trajectory p0(t) (world frame, m).
#[derive(Debug, Clone, PartialEq)]
pub enum PointTarget {
    /// Hold the end-effector point of the initial posture.
    Initial,
    Constant {
        p: [f64; 3],
    },
    /// Minimum jerk (Eq. 6) from `start` (default: the initial point) to `end`, or to start + `end_offset`.
    MinJerk {
        start: Option<[f64; 3]>,
        end: Option<[f64; 3]>,
        end_offset: Option<[f64; 3]>,
        t0: f64,
        duration: f64,
    },
    /// Eq. 7 in the YZ plane about `center` = (rx, ry, rz).
    Circle {
        center: [f64; 3],
        radius: f64,
        omega: f64,
        phase: f64,
    },
    /// Vertices visited in order and back to the first, one minimum-jerk edge each.
    Polygon {
        vertices: Vec<[f64; 3]>,
        t0: f64,
        edge_duration: f64,
        hold: f64,
    },
}

/// Desired end-effector orientation R_d.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum OrientationTarget {
    /// The end-effector orientation at the initial posture.
    #[default]
    Initial,
    /// A rotation matrix, rows.
    Constant { rotation: [[f64; 3]; 3] },
}

/// What is wrong with a scenario file: the file, the field (a dotted path such as `arms.right.terms[0].stiffness`)
/// and what was found.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// Missing, not a regular file, larger than [`crate::files::FileKind::Scenario`]'s limit, not UTF-8.
    #[error("{error}")]
    Io {
        file: String,
        error: crate::files::FileError,
    },
    #[error("{file}: {message}")]
    Parse { file: String, message: String },
    #[error("{file}: {field}: {message}")]
    Invalid {
        file: String,
        field: String,
        message: String,
    },
}

impl Scenario {
    /// Read and check a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario, ScenarioError> {
        let file = path.display().to_string();
        let text = crate::files::read_text_capped(path, crate::files::FileKind::Scenario).map_err(|error| {
            ScenarioError::Io {
                file: file.clone(),
                error,
            }
        })?;
        Scenario::from_toml(&text, &file)
    }

    /// Parse and check scenario text; `file` names it in errors. A TOML or type error names its line, column
    /// and the field's path (`arms.right.terms[0].stiffness`).
    pub fn from_toml(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
        let parse = |message: String| ScenarioError::Parse {
            file: file.to_string(),
            message,
        };
        let invalid = |(field, message): FieldError| ScenarioError::Invalid {
            file: file.to_string(),
            field,
            message,
        };
        let de = toml::de::Deserializer::parse(text).map_err(|e| parse(toml_message(text, &e, "")))?;
        let raw: raw::RawScenario = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = e.path().to_string();
            parse(toml_message(text, e.inner(), if path == "." { "" } else { &path }))
        })?;
        let scenario = raw.into_scenario().map_err(invalid)?;
        scenario.check(file)?;
        Ok(scenario)
    }

    /// One of the embedded presets by file name (`fig3.toml`) or name (`fig3`).
    pub fn preset(name: &str) -> Option<Scenario> {
        let wanted = name.strip_suffix(".toml").unwrap_or(name);
        PRESETS
            .iter()
            .chain(ROBOT_PRESETS)
            .find(|(file, _)| file.strip_suffix(".toml") == Some(wanted))
            .and_then(|(file, text)| Scenario::from_toml(text, file).ok())
    }

    /// Checks that need no model: positive duration and sample interval, arm names, vector lengths where the
    /// file states the arm's joint count, finite numbers, gain shapes, trajectory parameters. The runner checks
    /// the rest with the model's joint counts ([`TermSpec::check`]).
    fn check(&self, file: &str) -> Result<(), ScenarioError> {
        let bad = |field: String, message: String| ScenarioError::Invalid {
            file: file.to_string(),
            field,
            message,
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return Err(bad(
                "duration".into(),
                format!("must be a positive number of seconds, got {}", fmt_num(self.duration)),
            ));
        }
        if let Some(dt) = self.sample_interval
            && !(dt.is_finite() && dt > 0.0)
        {
            return Err(bad(
                "sample_interval".into(),
                format!("must be positive, got {}", fmt_num(dt)),
            ));
        }
        if let Some(h) = self.timestep
            && !(h.is_finite() && h > 0.0 && h <= 0.1)
        {
            return Err(bad(
                "timestep".into(),
                format!("must be a positive number of seconds up to 0.1, got {}", fmt_num(h)),
            ));
        }
        if let Some(c) = self.contact_capacity
            && !(1..=crate::collision::driver::MAX_CONTACT_CAPACITY).contains(&c)
        {
            return Err(bad(
                "contact_capacity".into(),
                format!(
                    "must be 1 to {} contacts, got {c}",
                    crate::collision::driver::MAX_CONTACT_CAPACITY
                ),
            ));
        }
        if self.name.trim().is_empty() {
            return Err(bad("name".into(), "must not be empty".into()));
        }
        if self.name.chars().count() > limits::MAX_NAME_CHARS {
            return Err(bad(
                "name".into(),
                format!("is longer than {} characters", limits::MAX_NAME_CHARS),
            ));
        }
        if self.arms.is_empty() {
            return Err(bad(
                "arms".into(),
                "no arm is given (expected at least one [arms.<name>] table)".into(),
            ));
        }
        if self.arms.len() > limits::MAX_ARMS {
            return Err(bad(
                "arms".into(),
                format!(
                    "{} arms is more than a scenario may have ({})",
                    self.arms.len(),
                    limits::MAX_ARMS
                ),
            ));
        }
        for (arm, spec) in &self.arms {
            let at = format!("arms.{arm}");
            check_arm_name(arm).map_err(|m| bad(at.clone(), m))?;
            if let Some(joints) = &spec.joints
                && (joints.is_empty() || joints.len() > crate::control::MAX_ARM_JOINTS)
            {
                return Err(bad(
                    format!("{at}.joints"),
                    format!(
                        "needs 1 to {} joint names, got {}",
                        crate::control::MAX_ARM_JOINTS,
                        joints.len()
                    ),
                ));
            }
            let n = spec.stated_joint_count();
            if let (InitialPosture::Q(q), Some(n)) = (&spec.initial, n) {
                check_vector(q, n, &format!("{at}.initial_q")).map_err(|(f, m)| bad(f, m))?;
            }
            if let InitialPosture::Q(q) = &spec.initial {
                for (i, &x) in q.iter().enumerate() {
                    check_bounded(x, limits::MAX_INITIAL_Q, &format!("{at}.initial_q[{i}]"))
                        .map_err(|(f, m)| bad(f, m))?;
                }
            }
            if let EndEffector::Body { point, .. } = &spec.end_effector {
                for (i, &x) in point.iter().enumerate() {
                    check_bounded(x, limits::MAX_POINT_M, &format!("{at}.point[{i}]")).map_err(|(f, m)| bad(f, m))?;
                }
            }
            if spec.terms.len() > limits::MAX_TERMS_PER_ARM {
                return Err(bad(
                    format!("{at}.terms"),
                    format!(
                        "{} terms is more than an arm may have ({})",
                        spec.terms.len(),
                        limits::MAX_TERMS_PER_ARM
                    ),
                ));
            }
            for (i, term) in spec.terms.iter().enumerate() {
                term.check(&format!("{at}.terms[{i}]"), n).map_err(|(f, m)| bad(f, m))?;
            }
        }
        Ok(())
    }
}

use raw::FieldError;

/// `line:column: field: message` of a TOML error, without toml's multi-line excerpt.
fn toml_message(text: &str, e: &toml::de::Error, path: &str) -> String {
    let mut out = String::new();
    if let Some(span) = e.span() {
        let before = &text[..span.start.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        out.push_str(&format!("line {line}, column {column}: "));
    }
    if !path.is_empty() {
        out.push_str(path);
        out.push_str(": ");
    }
    out.push_str(e.message().trim_end());
    out
}

/// A number as people read it in a message: [`crate::numbers::fmt_num`] (plain in a usual range, `0.001`, `250`;
/// scientific beyond it, `1e300` rather than 301 digits).
pub use crate::numbers::fmt_num;

/// A count (of steps, frames) as people read it: every digit while that is readable, else `1.000e300`.
pub fn fmt_count(x: f64) -> String {
    if x.is_finite() && x.abs() < 1e15 {
        format!("{}", x.round())
    } else {
        format!("{x:.3e}")
    }
}

/// An arm's name becomes part of column names and URLs: 1 to 64 ASCII letters, digits, `_` or `-`.
fn check_arm_name(name: &str) -> Result<(), String> {
    let ok = !name.is_empty()
        && name.len() <= limits::MAX_ARM_NAME_CHARS
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "an arm's name must be 1 to {} ASCII letters, digits, `_` or `-`",
            limits::MAX_ARM_NAME_CHARS
        ))
    }
}

/// Limits on what a scenario file may ask for (beyond them the file is refused, naming the field).
pub mod limits {
    /// Arms per scenario.
    pub const MAX_ARMS: usize = 16;
    /// Longest arm name (characters).
    pub const MAX_ARM_NAME_CHARS: usize = 64;
    /// Longest scenario name (characters).
    pub const MAX_NAME_CHARS: usize = 200;
    /// Terms per arm.
    pub const MAX_TERMS_PER_ARM: usize = 16;
    /// Vertices of a polygon target.
    pub const MAX_POLYGON_VERTICES: usize = 1000;
    /// Largest |value| of an `initial_q` entry (rad for a hinge, m for a slide): 1000 rad is 159 turns, 1000 m
    /// past any arm; a larger start is a typo (or degrees where radians were meant, beyond a few turns) and
    /// would put the arm somewhere no joint range allows. Within it, a value outside a limited joint's range
    /// only warns ([`crate::simulation::Simulation::warnings`]).
    pub const MAX_INITIAL_Q: f64 = 1e3;
    /// Largest `damped_lambda` of an osc term. Λ = (J M⁻¹ Jᵀ + λ² I)⁻¹ adds λ² (1/kg) to the arm's inverse
    /// task-space inertia, which is of order 1/(a few kg) for an arm: λ = 1000 adds 10⁶ 1/kg, already making Λ a
    /// millionth of a kilogram (the task force vanishes); beyond it λ² only drives Λ to 0 (at 1e200, λ² = ∞
    /// and every torque is exactly 0).
    pub const MAX_DAMPED_LAMBDA: f64 = 1e3;
    /// Largest |coordinate| (m) of a body end effector's `point`, in the body's frame: a kilometre is past any
    /// robot.
    pub const MAX_POINT_M: f64 = 1e3;
}

/// A number that must be finite and at most `max` in magnitude (a value past the stated bound is refused).
fn check_bounded(x: f64, max: f64, field: &str) -> Result<(), FieldError> {
    check_finite(x, field)?;
    if x.abs() > max {
        return Err((
            field.to_string(),
            format!("must be at most {} in magnitude, got {}", fmt_num(max), fmt_num(x)),
        ));
    }
    Ok(())
}

fn check_finite(x: f64, field: &str) -> Result<(), FieldError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err((
            field.to_string(),
            format!("must be a finite number, got {}", fmt_num(x)),
        ))
    }
}

fn check_positive(x: f64, field: &str) -> Result<(), FieldError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err((field.to_string(), format!("must be positive, got {}", fmt_num(x))))
    }
}

fn check_vector(v: &[f64], n: usize, field: &str) -> Result<(), FieldError> {
    if v.len() != n {
        return Err((field.to_string(), format!("needs {n} values, got {}", v.len())));
    }
    for (i, x) in v.iter().enumerate() {
        check_finite(*x, &format!("{field}[{i}]"))?;
    }
    Ok(())
}

impl Gain {
    /// The n×n matrix this gain stands for, checked symmetric positive definite ([`crate::control::check_spd`]); a
    /// term is switched off with `enabled = false`, not with a zero gain.
    pub fn matrix(&self, n: usize, field: &str) -> Result<nalgebra::DMatrix<f64>, FieldError> {
        let m = match self {
            Gain::Scalar(k) => {
                check_finite(*k, field)?;
                nalgebra::DMatrix::identity(n, n) * *k
            }
            Gain::Diagonal(d) => {
                check_vector(d, n, field)?;
                nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(d))
            }
            Gain::Full(rows) => {
                if rows.len() != n {
                    return Err((field.to_string(), format!("needs {n} rows, got {}", rows.len())));
                }
                for (i, row) in rows.iter().enumerate() {
                    check_vector(row, n, &format!("{field}[{i}]"))?;
                }
                nalgebra::DMatrix::from_fn(n, n, |i, j| rows[i][j])
            }
        };
        crate::control::check_spd(field, &m).map_err(|e| {
            // the control error starts with the field name already
            let message = e.to_string();
            let message = message
                .strip_prefix(&format!("{field}: "))
                .unwrap_or(&message)
                .to_string();
            (field.to_string(), message)
        })?;
        Ok(m)
    }
}

impl TermSpec {
    pub fn kind_name(&self) -> &'static str {
        match self {
            TermSpec::Joint { .. } => "joint",
            TermSpec::Position { .. } => "position",
            TermSpec::Orientation { .. } => "orientation",
            TermSpec::Osc { .. } => "osc",
            TermSpec::Gravity { .. } => "gravity",
        }
    }

    /// The term's checks; those of joint-space sizes only when `n`, the arm's joint count, is known.
    pub fn check(&self, at: &str, n: Option<usize>) -> Result<(), FieldError> {
        match self {
            TermSpec::Joint {
                stiffness,
                damping,
                target,
                ..
            } => {
                if let Some(n) = n {
                    stiffness.matrix(n, &format!("{at}.stiffness"))?;
                    damping.matrix(n, &format!("{at}.damping"))?;
                }
                target.check(&format!("{at}.target"), n)
            }
            TermSpec::Gravity { .. } => Ok(()),
            TermSpec::Position {
                stiffness,
                damping,
                target,
                ..
            } => {
                stiffness.matrix(3, &format!("{at}.stiffness"))?;
                damping.matrix(3, &format!("{at}.damping"))?;
                target.check(&format!("{at}.target"))
            }
            TermSpec::Osc {
                stiffness,
                damping,
                target,
                damped_lambda,
                ..
            } => {
                stiffness.matrix(3, &format!("{at}.stiffness"))?;
                damping.matrix(3, &format!("{at}.damping"))?;
                if let Some(l) = damped_lambda {
                    let field = format!("{at}.damped_lambda");
                    check_positive(*l, &field)?;
                    if *l > limits::MAX_DAMPED_LAMBDA {
                        return Err((
                            field,
                            format!(
                                "must be at most {} (λ² is added to the arm's inverse task inertia J M⁻¹ Jᵀ, \
                                 1/kg; a larger λ makes the task force vanish), got {}",
                                fmt_num(limits::MAX_DAMPED_LAMBDA),
                                fmt_num(*l)
                            ),
                        ));
                    }
                }
                target.check(&format!("{at}.target"))
            }
            TermSpec::Orientation {
                stiffness,
                damping,
                target,
                ..
            } => {
                for (x, name) in [(stiffness, "stiffness"), (damping, "damping")] {
                    if !(x.is_finite() && *x >= 0.0) {
                        return Err((
                            format!("{at}.{name}"),
                            format!("must be a non-negative number, got {}", fmt_num(*x)),
                        ));
                    }
                }
                if let OrientationTarget::Constant { rotation } = target {
                    let r = nalgebra::Matrix3::from_fn(|i, j| rotation[i][j]);
                    let err = (r.transpose() * r - nalgebra::Matrix3::identity()).amax();
                    if !(err < 1e-6 && r.determinant() > 0.0) {
                        return Err((
                            format!("{at}.target.rotation"),
                            "must be a rotation matrix (RᵀR = I, det 1)".into(),
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

impl JointTarget {
    fn check(&self, at: &str, n: Option<usize>) -> Result<(), FieldError> {
        let vector = |v: &[f64], field: &str| match n {
            Some(n) => check_vector(v, n, field),
            None => v
                .iter()
                .enumerate()
                .try_for_each(|(i, x)| check_finite(*x, &format!("{field}[{i}]"))),
        };
        match self {
            JointTarget::Initial => Ok(()),
            JointTarget::Constant { q } => vector(q, &format!("{at}.q")),
            JointTarget::MinJerk {
                start,
                end,
                t0,
                duration,
            } => {
                if let Some(s) = start {
                    vector(s, &format!("{at}.start"))?;
                }
                vector(end, &format!("{at}.end"))?;
                check_finite(*t0, &format!("{at}.t0"))?;
                check_positive(*duration, &format!("{at}.duration"))
            }
        }
    }
}

impl PointTarget {
    fn check(&self, at: &str) -> Result<(), FieldError> {
        match self {
            PointTarget::Initial => Ok(()),
            PointTarget::Constant { p } => check_vector(p, 3, &format!("{at}.p")),
            PointTarget::MinJerk {
                start,
                end,
                end_offset,
                t0,
                duration,
            } => {
                if let Some(s) = start {
                    check_vector(s, 3, &format!("{at}.start"))?;
                }
                match (end, end_offset) {
                    (Some(e), None) => check_vector(e, 3, &format!("{at}.end"))?,
                    (None, Some(o)) => check_vector(o, 3, &format!("{at}.end_offset"))?,
                    _ => return Err((format!("{at}.end"), "give exactly one of `end` and `end_offset`".into())),
                }
                check_finite(*t0, &format!("{at}.t0"))?;
                check_positive(*duration, &format!("{at}.duration"))
            }
            PointTarget::Circle {
                center,
                radius,
                omega,
                phase,
            } => {
                check_vector(center, 3, &format!("{at}.center"))?;
                if !(radius.is_finite() && *radius >= 0.0) {
                    return Err((
                        format!("{at}.radius"),
                        format!("must be a non-negative length, got {}", fmt_num(*radius)),
                    ));
                }
                check_finite(*omega, &format!("{at}.omega"))?;
                check_finite(*phase, &format!("{at}.phase"))
            }
            PointTarget::Polygon {
                vertices,
                t0,
                edge_duration,
                hold,
            } => {
                if vertices.len() > limits::MAX_POLYGON_VERTICES {
                    return Err((
                        format!("{at}.vertices"),
                        format!(
                            "{} vertices is more than a polygon may have ({})",
                            vertices.len(),
                            limits::MAX_POLYGON_VERTICES
                        ),
                    ));
                }
                if vertices.len() < 2 {
                    return Err((
                        format!("{at}.vertices"),
                        format!("needs at least 2 vertices, got {}", vertices.len()),
                    ));
                }
                for (i, v) in vertices.iter().enumerate() {
                    check_vector(v, 3, &format!("{at}.vertices[{i}]"))?;
                }
                check_finite(*t0, &format!("{at}.t0"))?;
                check_positive(*edge_duration, &format!("{at}.edge_duration"))?;
                if !(hold.is_finite() && *hold >= 0.0) {
                    return Err((
                        format!("{at}.hold"),
                        format!("must be a non-negative duration, got {}", fmt_num(*hold)),
                    ));
                }
                Ok(())
            }
        }
    }
}
