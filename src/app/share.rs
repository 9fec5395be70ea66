//! The shareable view: the scenario, the term switches and the gains as a URL fragment, e.g.
//! `scenario=fig3&right.joint.k=300&right.position.b=40&left.osc.on=0`. The browser shell reads it at start and on
//! every change of `location.hash`, and writes it back when the user changes something, so a link reproduces the
//! view. Nothing here touches the browser: the parsing and the encoding are plain functions of strings, tested
//! natively.
//!
//! Keys (`<arm>` is an arm's name, `<term>` one of `joint`, `position`, `orientation`, `osc`):
//! - `robot=<robot>`: a built-in robot (`panda`, `aloha`, …; [`crate::robots::RobotId::from_name`]); absent, the
//!   robot is the named scenario's (so Baxter's fragments, which never name one, stay as they were), else the
//!   current one. A robot that is not at hand yet is asked of the app's provider and the rest of the fragment
//!   applies once it has arrived; without `scenario=` it opens the robot's default scenario;
//! - `scenario=<preset>`: a preset name (`fig3`, `panda_playground`); a different one loads it;
//! - `<arm>.<term>.k`, `<arm>.<term>.b`: stiffness / damping, one number (s·I) or, for the matrix terms, one
//!   number per axis separated by commas (a diagonal); within the sliders' ranges and accepted by the controller's
//!   validation (SPD), else refused;
//! - `<arm>.<term>.on`: `1` / `0` (also `true` / `false`, `on` / `off`);
//! - `<arm>.joint.null_space`: `1` / `0`, the joint term through the task's null-space projector or not;
//! - `ellipsoids=<kind>,<kind>…`: the end-effector ellipsoids the view draws (`stiffness`, `damping`,
//!   `commanded_stiffness`, `commanded_damping`, `manipulability`, `inertia`; [`EllipsoidKind::name`]);
//! - `formulas=1`: the formula panel shown;
//! - `probe=<arm>`: the impedance probe pushing that arm's hand ([`super::probe`]), with what differs from its
//!   defaults: `probe.kind=push|twist`, `probe.profile=step|constant|sine`, `probe.force_n=<N>` (0 … 200),
//!   `probe.torque_n_m=<N·m>` (0 … 20), `probe.direction=<x>,<y>,<z>` (world frame, normalised; not zero),
//!   `probe.frequency_hz=<Hz>` (the sine's, 0.05 … 5). A probe already pushing that arm is retuned (it keeps its
//!   unloaded reference), else one starts when the fragment is applied; a fragment without `probe=` ends it.
//!
//! A fragment describes the whole state: what it does not mention is the scenario's own value. Unknown keys, bad
//! numbers and refused values are collected as problems (shown in the UI), never panics; the rest still applies.
//! [`ImpedanceLabApp::fragment`] writes only what differs from the loaded scenario, so the preset's own link is
//! `scenario=<name>`.

use super::ImpedanceLabApp;
use super::controls::{
    JOINT_DAMPING_RANGE, JOINT_STIFFNESS_RANGE, ORIENTATION_DAMPING_RANGE, ORIENTATION_STIFFNESS_RANGE,
    TASK_DAMPING_RANGE, TASK_STIFFNESS_RANGE, is_scalar,
};
use super::probe::{
    MAX_PROBE_FORCE_N, MAX_PROBE_TORQUE_N_M, PROBE_FREQUENCY_HZ, ProbeKind, ProbeProfile, ProbeSettings,
};
use super::{AfterLoad, robots};
use crate::analysis::{EllipsoidKind, PerEllipsoid};
use crate::control::{Gains, JointProjection, TermKind};
use crate::robots::RobotId;
use crate::simulation::ArmId;
use nalgebra::{DMatrix, Matrix3, Vector3};
use std::ops::RangeInclusive;

/// Stiffness or damping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GainKind {
    Stiffness,
    Damping,
}

/// One `key=value` of a fragment, understood.
#[derive(Debug, Clone, PartialEq)]
pub enum Setting {
    Robot(RobotId),
    Scenario(String),
    /// Gain values: one (s·I) or one per axis (a diagonal).
    Gain {
        arm: String,
        term: TermKind,
        kind: GainKind,
        values: Vec<f64>,
    },
    Enabled {
        arm: String,
        term: TermKind,
        on: bool,
    },
    /// The joint term's null-space projection on or off.
    NullSpace {
        arm: String,
        on: bool,
    },
    /// The ellipsoids the view draws.
    Ellipsoids(Vec<EllipsoidKind>),
    /// The formula panel shown or not.
    Formulas(bool),
    /// The impedance probe's arm or one of its settings.
    Probe(ProbeSetting),
}

/// One `probe…` key of a fragment (module docs).
#[derive(Debug, Clone, PartialEq)]
pub enum ProbeSetting {
    /// `probe=<arm>`: the probe pushes this arm.
    Arm(String),
    Kind(ProbeKind),
    Profile(ProbeProfile),
    ForceN(f64),
    TorqueNM(f64),
    /// A unit vector (world frame).
    Direction(Vector3<f64>),
    FrequencyHz(f64),
}

/// A number within `range`, or the problem with it.
fn number_in(key: &str, value: &str, range: RangeInclusive<f64>, unit: &str) -> Result<f64, String> {
    match value.parse::<f64>() {
        Ok(v) if range.contains(&v) => Ok(v),
        Ok(v) => Err(format!(
            "`{key}` = {v} is outside {} … {} {unit}",
            range.start(),
            range.end()
        )),
        Err(_) => Err(format!("`{key}`: `{value}` is not a number")),
    }
}

/// A `probe` or `probe.<field>` key: `None` for any other key, else the setting or the problem with it.
fn parse_probe(key: &str, value: &str) -> Option<Result<ProbeSetting, String>> {
    let field = if key == "probe" {
        ""
    } else {
        key.strip_prefix("probe.").filter(|f| !f.contains('.'))?
    };
    Some(match field {
        "" if value.is_empty() => Err("probe: no arm named (`probe=<arm>`)".into()),
        "" => Ok(ProbeSetting::Arm(value.to_string())),
        "kind" => ProbeKind::from_name(value)
            .map(ProbeSetting::Kind)
            .ok_or_else(|| format!("`{key}`: `{value}` is not push or twist")),
        "profile" => ProbeProfile::from_name(value)
            .map(ProbeSetting::Profile)
            .ok_or_else(|| format!("`{key}`: `{value}` is not step, constant or sine")),
        "force_n" => number_in(key, value, 0.0..=MAX_PROBE_FORCE_N, "N").map(ProbeSetting::ForceN),
        "torque_n_m" => number_in(key, value, 0.0..=MAX_PROBE_TORQUE_N_M, "N·m").map(ProbeSetting::TorqueNM),
        "frequency_hz" => number_in(key, value, PROBE_FREQUENCY_HZ, "Hz").map(ProbeSetting::FrequencyHz),
        "direction" => {
            let v: Result<Vec<f64>, _> = value.split(',').map(|c| c.trim().parse::<f64>()).collect();
            match v.as_deref() {
                Ok(&[x, y, z]) => {
                    let d = Vector3::new(x, y, z);
                    let n = d.norm();
                    if n.is_finite() && n > 1e-9 {
                        Ok(ProbeSetting::Direction(d / n))
                    } else {
                        Err(format!("`{key}`: `{value}` is not a direction (zero or not finite)"))
                    }
                }
                _ => Err(format!("`{key}`: `{value}` is not three comma-separated numbers")),
            }
        }
        _ => Err(format!(
            "unknown key `{key}` (probe fields: kind, profile, force_n, torque_n_m, direction, frequency_hz)"
        )),
    })
}

/// The probe's settings: the defaults overlaid with the fragment's (the last of each wins); `None` when the
/// fragment names none.
fn probe_settings_of(settings: &[Setting]) -> Option<ProbeSettings> {
    let mut out = ProbeSettings::default();
    let mut any = false;
    for s in settings {
        let Setting::Probe(p) = s else { continue };
        any = true;
        match p {
            ProbeSetting::Arm(_) => {}
            ProbeSetting::Kind(k) => out.kind = *k,
            ProbeSetting::Profile(p) => out.profile = *p,
            ProbeSetting::ForceN(f) => out.magnitude_n = *f,
            ProbeSetting::TorqueNM(t) => out.torque_n_m = *t,
            ProbeSetting::Direction(d) => out.direction_world = *d,
            ProbeSetting::FrequencyHz(f) => out.frequency_hz = *f,
        }
    }
    any.then_some(out)
}

/// The `probe…` pairs of a running probe on `arm`: its arm, then what differs from the defaults.
fn probe_pairs(arm: &str, settings: &ProbeSettings) -> Vec<String> {
    let d = ProbeSettings::default();
    let mut pairs = vec![format!("probe={arm}")];
    if settings.kind != d.kind {
        pairs.push(format!("probe.kind={}", settings.kind.verb()));
    }
    if settings.profile != d.profile {
        pairs.push(format!("probe.profile={}", settings.profile.label()));
    }
    // (only the magnitude the kind applies)
    match settings.kind {
        ProbeKind::Push if settings.magnitude_n != d.magnitude_n => {
            pairs.push(format!("probe.force_n={}", short(settings.magnitude_n)));
        }
        ProbeKind::Twist if settings.torque_n_m != d.torque_n_m => {
            pairs.push(format!("probe.torque_n_m={}", short(settings.torque_n_m)));
        }
        _ => {}
    }
    if settings.direction_world != d.direction_world {
        let c: Vec<String> = settings.direction_world.iter().map(|&v| short(v)).collect();
        pairs.push(format!("probe.direction={}", c.join(",")));
    }
    if settings.profile == ProbeProfile::Sine && settings.frequency_hz != d.frequency_hz {
        pairs.push(format!("probe.frequency_hz={}", short(settings.frequency_hz)));
    }
    pairs
}

/// `1` / `0` (also `true` / `false`, `on` / `off`).
fn switch_value(value: &str) -> Option<bool> {
    match value {
        "1" | "true" | "on" => Some(true),
        "0" | "false" | "off" => Some(false),
        _ => None,
    }
}

fn term_by_name(name: &str) -> Option<TermKind> {
    TermKind::from_name(name)
}

/// Splits a fragment (with or without the leading `#`) into settings and the problems of the pairs that could
/// not be understood. Percent-escapes are not decoded: every valid key and value is plain ASCII.
pub fn parse_fragment(fragment: &str) -> (Vec<Setting>, Vec<String>) {
    let mut settings = Vec::new();
    let mut problems = Vec::new();
    for pair in fragment.trim_start_matches('#').split('&').filter(|p| !p.is_empty()) {
        let (key, value) = pair.split_once('=').unwrap_or((pair, ""));
        let (key, value) = (key.trim(), value.trim());
        if key == "robot" {
            match RobotId::from_name(value) {
                Some(r) => settings.push(Setting::Robot(r)),
                None => {
                    let known: Vec<&str> = RobotId::ALL.iter().map(|r| r.name()).collect();
                    problems.push(format!("robot `{value}`: no such robot ({})", known.join(", ")));
                }
            }
            continue;
        }
        if key == "ellipsoids" {
            let mut kinds = Vec::new();
            for name in value.split(',').map(str::trim).filter(|n| !n.is_empty()) {
                match EllipsoidKind::from_name(name) {
                    Some(k) if !kinds.contains(&k) => kinds.push(k),
                    Some(_) => {}
                    None => {
                        let known: Vec<&str> = EllipsoidKind::ALL.iter().map(|k| k.name()).collect();
                        problems.push(format!("ellipsoids: `{name}` is not one ({})", known.join(", ")));
                    }
                }
            }
            settings.push(Setting::Ellipsoids(kinds));
            continue;
        }
        if let Some(probe) = parse_probe(key, value) {
            match probe {
                Ok(p) => settings.push(Setting::Probe(p)),
                Err(e) => problems.push(e),
            }
            continue;
        }
        if key == "formulas" {
            match switch_value(value) {
                Some(on) => settings.push(Setting::Formulas(on)),
                None => problems.push(format!("formulas: `{value}` is not 1 or 0")),
            }
            continue;
        }
        if key == "scenario" {
            if value.is_empty() {
                problems.push("scenario: empty name".into());
            } else {
                settings.push(Setting::Scenario(value.to_string()));
            }
            continue;
        }
        let parts: Vec<&str> = key.split('.').collect();
        let [arm, term, field] = parts[..] else {
            problems.push(format!("unknown key `{key}`"));
            continue;
        };
        let Some(term) = term_by_name(term) else {
            problems.push(format!(
                "`{key}`: unknown term `{term}` (joint, position, orientation, osc, gravity)"
            ));
            continue;
        };
        let arm = arm.to_string();
        match field {
            "k" | "b" => {
                let kind = if field == "k" {
                    GainKind::Stiffness
                } else {
                    GainKind::Damping
                };
                let values: Result<Vec<f64>, _> = value.split(',').map(|v| v.trim().parse::<f64>()).collect();
                match values {
                    Ok(values) if values.iter().all(|v| v.is_finite()) => settings.push(Setting::Gain {
                        arm,
                        term,
                        kind,
                        values,
                    }),
                    _ => problems.push(format!(
                        "`{key}`: `{value}` is not a number (or comma-separated numbers)"
                    )),
                }
            }
            "on" | "null_space" => {
                let Some(on) = switch_value(value) else {
                    problems.push(format!("`{key}`: `{value}` is not 1 or 0"));
                    continue;
                };
                if field == "on" {
                    settings.push(Setting::Enabled { arm, term, on });
                } else if term == TermKind::Joint {
                    settings.push(Setting::NullSpace { arm, on });
                } else {
                    problems.push(format!("`{key}`: only the joint term has a null-space projection"));
                }
            }
            _ => problems.push(format!("unknown key `{key}` (fields: k, b, on, null_space)")),
        }
    }
    (settings, problems)
}

/// The slider range of a gain (the same ranges the side panel allows).
/// The slider range of a gain (the same ranges the side panel allows); `None` for the gravity term, which has
/// no gains.
pub fn gain_range(term: TermKind, kind: GainKind) -> Option<RangeInclusive<f64>> {
    Some(match (term, kind) {
        (TermKind::Joint, GainKind::Stiffness) => JOINT_STIFFNESS_RANGE,
        (TermKind::Joint, GainKind::Damping) => JOINT_DAMPING_RANGE,
        (TermKind::Position | TermKind::OperationalSpace, GainKind::Stiffness) => TASK_STIFFNESS_RANGE,
        (TermKind::Position | TermKind::OperationalSpace, GainKind::Damping) => TASK_DAMPING_RANGE,
        (TermKind::Orientation, GainKind::Stiffness) => ORIENTATION_STIFFNESS_RANGE,
        (TermKind::Orientation, GainKind::Damping) => ORIENTATION_DAMPING_RANGE,
        (TermKind::Gravity, _) => return None,
    })
}

/// A term's gain as a matrix (1×1 for the orientation term's scalar); `None` for the gravity term.
fn matrix_of(gains: &Gains, term: TermKind, kind: GainKind) -> Option<DMatrix<f64>> {
    let d3 = |m: &Matrix3<f64>| DMatrix::from_fn(3, 3, |i, j| m[(i, j)]);
    let s = kind == GainKind::Stiffness;
    Some(match term {
        TermKind::Gravity => return None,
        TermKind::Joint => {
            if s {
                gains.joint.stiffness.clone()
            } else {
                gains.joint.damping.clone()
            }
        }
        TermKind::Position => d3(if s {
            &gains.position.stiffness
        } else {
            &gains.position.damping
        }),
        TermKind::OperationalSpace => d3(if s { &gains.osc.stiffness } else { &gains.osc.damping }),
        TermKind::Orientation => DMatrix::from_element(
            1,
            1,
            if s {
                gains.orientation.stiffness
            } else {
                gains.orientation.damping
            },
        ),
    })
}

fn set_matrix(gains: &mut Gains, term: TermKind, kind: GainKind, m: &DMatrix<f64>) {
    let m3 = || Matrix3::from_fn(|i, j| m[(i, j)]);
    let s = kind == GainKind::Stiffness;
    match (term, s) {
        (TermKind::Joint, true) => gains.joint.stiffness = m.clone(),
        (TermKind::Joint, false) => gains.joint.damping = m.clone(),
        (TermKind::Position, true) => gains.position.stiffness = m3(),
        (TermKind::Position, false) => gains.position.damping = m3(),
        (TermKind::OperationalSpace, true) => gains.osc.stiffness = m3(),
        (TermKind::OperationalSpace, false) => gains.osc.damping = m3(),
        (TermKind::Orientation, true) => gains.orientation.stiffness = m[(0, 0)],
        (TermKind::Orientation, false) => gains.orientation.damping = m[(0, 0)],
        (TermKind::Gravity, _) => {}
    }
}

/// A number with 4 significant digits, without trailing zeros (`300`, `12.35`, `0.0125`).
fn short(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let digits = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn key(arm: &str, term: TermKind, field: &str) -> String {
    format!("{arm}.{}.{field}", term.name())
}

impl ImpedanceLabApp {
    /// The fragment (without `#`) of the current view: the scenario, then each switch and gain that differs from
    /// the loaded scenario's.
    /// While a robot the fragment named is loading, the fragment itself (so the shell does not overwrite it).
    pub fn fragment(&self) -> String {
        if let Some(super::PendingRobot {
            then: AfterLoad::Fragment(f),
            ..
        }) = &self.pending_robot
        {
            return f.trim_start_matches('#').to_string();
        }
        let run = &self.runs[0];
        let mut pairs = Vec::new();
        if let Some(robot) = self.robot().filter(|r| *r != RobotId::Baxter) {
            pairs.push(format!("robot={robot}"));
        }
        pairs.push(format!("scenario={}", run.sim.scenario.name));
        for (arm, initial) in run.sim.arms.iter().zip(&run.initial.arms) {
            let name = arm.name();
            for &term in &arm.terms {
                let on = arm.controller.is_enabled(term);
                if on != initial.controller.is_enabled(term) {
                    pairs.push(format!("{}={}", key(name, term, "on"), u8::from(on)));
                }
                let projected = arm.controller.joint_projection.is_null_space();
                if term == TermKind::Joint && projected != initial.controller.joint_projection.is_null_space() {
                    pairs.push(format!("{}={}", key(name, term, "null_space"), u8::from(projected)));
                }
                for (kind, field) in [(GainKind::Stiffness, "k"), (GainKind::Damping, "b")] {
                    let Some(m) = matrix_of(&arm.controller.gains, term, kind) else {
                        continue;
                    };
                    if Some(&m) == matrix_of(&initial.controller.gains, term, kind).as_ref() {
                        continue;
                    }
                    let text = if is_scalar(&m) {
                        short(m[(0, 0)])
                    } else {
                        (0..m.nrows()).map(|i| short(m[(i, i)])).collect::<Vec<_>>().join(",")
                    };
                    pairs.push(format!("{}={text}", key(name, term, field)));
                }
            }
        }
        let shown = super::ellipsoids::shown_kinds(&self.ellipsoids);
        if !shown.is_empty() {
            let names: Vec<&str> = shown.iter().map(|k| k.name()).collect();
            pairs.push(format!("ellipsoids={}", names.join(",")));
        }
        if self.show_formulas {
            pairs.push("formulas=1".into());
        }
        if let Some(probe) = &run.probe
            && let Some(arm) = run.sim.arms.get(probe.arm.0)
        {
            pairs.extend(probe_pairs(arm.name(), &probe.settings));
        }
        pairs.join("&")
    }

    /// Applies a fragment: loads its scenario when it names another one, then sets every switch and gain to the
    /// scenario's own value unless the fragment gives one. Returns the problems (unknown keys, bad or refused
    /// values); what is valid applies regardless.
    ///
    /// A robot that is not at hand is asked for first: then this returns at once (with the problems so far and a
    /// note that it is loading) and applies the fragment again on delivery ([`AfterLoad::Fragment`]).
    pub fn apply_fragment(&mut self, fragment: &str) -> Vec<String> {
        let (settings, mut problems) = parse_fragment(fragment);
        let named_robot = settings.iter().find_map(|s| match s {
            Setting::Robot(r) => Some(*r),
            _ => None,
        });
        let mut scenario = settings.iter().find_map(|s| match s {
            Setting::Scenario(name) => Some(name.clone()),
            _ => None,
        });
        let scenario_robot = match &scenario {
            Some(name) => match crate::scenario::Scenario::preset(name) {
                Some(s) => robots::robot_of(&s),
                None => {
                    problems.push(format!("scenario `{name}`: no such preset"));
                    scenario = None;
                    None
                }
            },
            None => None,
        };
        if let (Some(r), Some(s), Some(name)) = (named_robot, scenario_robot, &scenario)
            && r != s
        {
            problems.push(format!("scenario `{name}` is {s}'s, not {r}'s"));
            scenario = None;
        }
        let robot = named_robot.or(scenario_robot).or(self.robot());
        if let Some(robot) = robot
            && robot != RobotId::Baxter
            && self.loaded_robot(robot).is_none()
        {
            // (this fragment supersedes an earlier request)
            self.pending_robot = None;
            self.ask_provider(robot);
            // a provider that answers at once: its answer is taken here, so this call applies the whole fragment
            for (r, result) in self.robot_inbox.take() {
                match result {
                    Ok(loaded) => self.store_robot(loaded),
                    Err(e) if r == robot => {
                        problems.push(format!("{} not loaded: {e}", robots::display_name(r)));
                        return problems;
                    }
                    Err(e) => self.message = Some(format!("{} not loaded: {e}", robots::display_name(r))),
                }
            }
            if self.loaded_robot(robot).is_none() {
                self.pending_robot = Some(super::PendingRobot {
                    robot,
                    then: AfterLoad::Fragment(fragment.to_string()),
                });
                problems.push(format!("loading {}…", robots::display_name(robot)));
                return problems;
            }
        }
        let wanted = match (&scenario, robot) {
            (Some(name), _) => Some(name.clone()),
            (None, Some(r)) if Some(r) != self.robot() => robots::default_scenario(r).or_else(|| {
                problems.push(format!("{r}: no preset scenario yet"));
                None
            }),
            _ => None,
        };
        if let Some(name) = wanted
            && name != self.runs[0].sim.scenario.name
        {
            match self.preset_simulation(&name) {
                Ok(Some(sim)) => self.load(sim),
                Ok(None) => problems.push(format!("scenario `{name}`: its robot is not loaded")),
                Err(e) => problems.push(e),
            }
        }
        // the view's switches: what the fragment does not name is off
        let ellipsoids = settings.iter().rev().find_map(|s| match s {
            Setting::Ellipsoids(kinds) => Some(kinds.clone()),
            _ => None,
        });
        let kinds = ellipsoids.unwrap_or_default();
        self.ellipsoids = PerEllipsoid::from_fn(|k| kinds.contains(&k));
        self.show_formulas = settings.iter().rev().any(|s| matches!(s, Setting::Formulas(true)));
        let run = &mut self.runs[0];
        for (i, arm) in run.sim.arms.iter_mut().enumerate() {
            let initial = &run.initial.arms[i].controller;
            let name = arm.name().to_string();
            let mut trial = arm.controller.clone();
            trial.gains = initial.gains.clone();
            trial.joint_projection = initial.joint_projection;
            for &term in &arm.terms {
                trial.set_enabled(term, initial.is_enabled(term));
            }
            for s in &settings {
                match s {
                    Setting::Enabled { arm: a, term, on } if *a == name => {
                        if arm.terms.contains(term) {
                            trial.set_enabled(*term, *on);
                        } else {
                            problems.push(format!("`{}`: the scenario has no such term", key(a, *term, "on")));
                        }
                    }
                    Setting::NullSpace { arm: a, on } if *a == name => {
                        if arm.terms.contains(&TermKind::Joint) {
                            trial.joint_projection = if *on {
                                JointProjection::NullSpace
                            } else {
                                JointProjection::Full
                            };
                        } else {
                            problems.push(format!(
                                "`{}`: the scenario has no joint term",
                                key(a, TermKind::Joint, "null_space")
                            ));
                        }
                    }
                    Setting::Gain {
                        arm: a,
                        term,
                        kind,
                        values,
                    } if *a == name => {
                        let field = if *kind == GainKind::Stiffness { "k" } else { "b" };
                        let k = key(a, *term, field);
                        let (Some(current), Some(range)) =
                            (matrix_of(&trial.gains, *term, *kind), gain_range(*term, *kind))
                        else {
                            problems.push(format!("`{k}`: the {} term has no gains", term.name()));
                            continue;
                        };
                        let n = current.nrows();
                        if !arm.terms.contains(term) {
                            problems.push(format!("`{k}`: the scenario has no {} term on this arm", term.name()));
                        } else if values.len() != 1 && values.len() != n {
                            problems.push(format!("`{k}`: expected 1 or {n} values, got {}", values.len()));
                        } else if let Some(v) = values.iter().find(|v| !range.contains(v)) {
                            problems.push(format!("`{k}` = {v} is outside {} … {}", range.start(), range.end()));
                        } else {
                            let m = if values.len() == 1 {
                                DMatrix::identity(n, n) * values[0]
                            } else {
                                DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(values))
                            };
                            let mut candidate = trial.clone();
                            set_matrix(&mut candidate.gains, *term, *kind, &m);
                            match candidate.validate() {
                                Ok(()) => {
                                    trial = candidate;
                                    if !is_scalar(&m)
                                        && let Some(ui) = self.arm_ui.get_mut(i)
                                    {
                                        ui.per_axis[*term] = true;
                                    }
                                }
                                Err(e) => problems.push(format!("`{k}` refused: {e}")),
                            }
                        }
                    }
                    _ => {}
                }
            }
            match trial.validate() {
                Ok(()) => arm.controller = trial,
                Err(e) => problems.push(format!("{name} arm: refused: {e}")),
            }
        }
        self.apply_probe_settings(&settings, &mut problems);
        let run = &self.runs[0];
        for s in &settings {
            let a = match s {
                Setting::Gain { arm, .. } | Setting::Enabled { arm, .. } | Setting::NullSpace { arm, .. } => arm,
                Setting::Scenario(_)
                | Setting::Robot(_)
                | Setting::Ellipsoids(_)
                | Setting::Formulas(_)
                | Setting::Probe(_) => continue,
            };
            if !run.sim.arms.iter().any(|arm| arm.name() == a) {
                problems.push(format!("no arm `{a}` in this scenario"));
            }
        }
        problems.dedup();
        problems
    }

    /// The fragment's probe (module docs): its settings become the panel's, and the probe pushes the named arm
    /// (retuned when it already does, else started now) or, with no arm named, stops.
    fn apply_probe_settings(&mut self, settings: &[Setting], problems: &mut Vec<String>) {
        if let Some(probe) = probe_settings_of(settings) {
            self.probe_settings = probe;
        }
        let probe = self.probe_settings;
        let arm_name = settings.iter().rev().find_map(|s| match s {
            Setting::Probe(ProbeSetting::Arm(a)) => Some(a.as_str()),
            _ => None,
        });
        let arm = arm_name.and_then(|name| {
            let found = self.runs[0].sim.arms.iter().position(|a| a.name() == name).map(ArmId);
            if found.is_none() {
                problems.push(format!("probe: no arm `{name}` in this scenario"));
            }
            found
        });
        // the same probe again (the shell re-reading its own link) is left as it runs
        let unchanged = self.runs[0]
            .probe
            .as_ref()
            .is_some_and(|p| Some(p.arm) == arm && p.settings == probe);
        if !unchanged {
            self.set_probe(arm, probe);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_keys_and_reports_bad_ones() {
        let (s, p) = parse_fragment(
            "#scenario=fig3&right.joint.k=300&left.position.b=1,2,3&left.osc.on=0&x=1&a.b.c=2&right.joint.k=abc&right.joint.b=NaN",
        );
        assert_eq!(s.len(), 4);
        assert_eq!(s[0], Setting::Scenario("fig3".into()));
        assert_eq!(
            s[1],
            Setting::Gain {
                arm: "right".into(),
                term: TermKind::Joint,
                kind: GainKind::Stiffness,
                values: vec![300.0]
            }
        );
        assert_eq!(p.len(), 4, "{p:?}");
    }

    #[test]
    fn parses_the_views_switches() {
        let (s, p) = parse_fragment("ellipsoids=inertia,stiffness,inertia,mass&formulas=1&formulas=maybe");
        assert_eq!(
            s,
            [
                Setting::Ellipsoids(vec![EllipsoidKind::Inertia, EllipsoidKind::Stiffness]),
                Setting::Formulas(true)
            ]
        );
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(
            p[0].contains("`mass` is not one") && p[0].contains("manipulability"),
            "{p:?}"
        );
        assert_eq!(parse_fragment("ellipsoids=").0, [Setting::Ellipsoids(vec![])]);
    }

    #[test]
    fn parses_the_probe_and_writes_only_what_differs() {
        let (s, p) = parse_fragment("probe=right&probe.direction=0,0,2&probe.frequency_hz=9&probe.profile=sine&probe");
        assert_eq!(
            s,
            [
                Setting::Probe(ProbeSetting::Arm("right".into())),
                Setting::Probe(ProbeSetting::Direction(Vector3::new(0.0, 0.0, 1.0))),
                Setting::Probe(ProbeSetting::Profile(ProbeProfile::Sine)),
            ]
        );
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(
            p[0].contains("9 is outside 0.05 … 5 Hz") && p[1].contains("no arm named"),
            "{p:?}"
        );
        // an arm called `probe` keeps its three-part keys
        assert!(matches!(
            parse_fragment("probe.joint.k=10").0[..],
            [Setting::Gain { .. }]
        ));
        assert_eq!(probe_pairs("right", &ProbeSettings::default()), ["probe=right"]);
        let sine = ProbeSettings {
            profile: ProbeProfile::Sine,
            frequency_hz: 1.5,
            magnitude_n: 12.5,
            ..ProbeSettings::default()
        };
        assert_eq!(
            probe_pairs("a", &sine).join("&"),
            "probe=a&probe.profile=sine&probe.force_n=12.5&probe.frequency_hz=1.5"
        );
        assert_eq!(
            probe_settings_of(&parse_fragment(&probe_pairs("a", &sine).join("&")).0),
            Some(sine)
        );
    }

    #[test]
    fn short_numbers_keep_four_digits() {
        assert_eq!(short(300.0), "300");
        assert_eq!(short(12.3456), "12.35");
        assert_eq!(short(0.012345), "0.01235");
        assert_eq!(short(12345.6), "12346");
    }
}
