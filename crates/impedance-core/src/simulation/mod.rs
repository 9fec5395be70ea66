//! A scenario running: the model, the engine, and per arm a controller (the superposition of its terms, Eq. 5) fed
//! by the sampled virtual trajectories. Each step runs in MuJoCo's split order: `step1` (kinematics, M, bias at
//! time t) → targets at t → every term's torque → controls → `step2` (integrate), and a diverging run is caught
//! after the step that went bad.
//!
//! [`record`] turns steps into the rows of `trajectory.csv`; [`summary`] accumulates `summary.json`.

pub mod probe;
pub mod record;
pub mod summary;

pub use record::{ArmId, Axis, Column, MissingColumn, Recorder, SensorId};
pub use summary::{Summary, SummaryBuilder};

use crate::control::{Arm, ArmController, ControlError, JointProjection, OscInverse, Targets, TermKind};
use crate::dynamics::{Engine, InstabilityCause};
use crate::mjcf::{LoadOptions, MjcfError, load_file, load_str};
use crate::scenario::{
    ArmSpec, BAXTER_XML, EndEffector, InitialPosture, JointTarget, OrientationTarget, PointTarget, Scenario,
    ScenarioError, TermSpec, fmt_count, fmt_num,
};
use crate::sim::Simulator;
use crate::trajectory::{JointTrajectory, PointSample, PointTrajectory, Polygon, TrajectoryError};
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error("{file}: model: {source}")]
    Model {
        file: String,
        #[source]
        source: Box<MjcfError>,
    },
    #[error("{file}: {field}: {source}")]
    Control {
        file: String,
        field: String,
        #[source]
        source: Box<ControlError>,
    },
    #[error("{file}: {field}: {source}")]
    Trajectory {
        file: String,
        field: String,
        #[source]
        source: TrajectoryError,
    },
    #[error("{file}: {field}: {message}")]
    Invalid {
        file: String,
        field: String,
        message: String,
    },
}

/// Bounds on one headless run, checked by [`Simulation::plan`] before it starts: a scenario that asks for more is
/// refused with the limit and how to raise it (the command line's `--max-steps`, `--max-values`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunLimits {
    /// Steps of one run (20 million: 20,000 s at Baxter's 1 ms, about a minute of computing).
    pub max_steps: u64,
    /// Recorded values, rows × columns (100 million: a `trajectory.csv` of about 2 GB).
    pub max_recorded_values: u64,
}

impl Default for RunLimits {
    fn default() -> RunLimits {
        RunLimits {
            max_steps: 20_000_000,
            max_recorded_values: 100_000_000,
        }
    }
}

/// The size of a planned run ([`Simulation::plan`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunPlan {
    pub steps: u64,
    /// Rows at most (the grid plus the final state).
    pub rows: u64,
    pub columns: u64,
}

/// Where recorded rows go: memory ([`Recorder`]) or a file as they come (the headless output).
pub trait RowSink {
    type Error;
    /// One row, values in the columns of the [`Recorder`] that made it.
    fn push_row(&mut self, row: &[f64]) -> Result<(), Self::Error>;
}

impl RowSink for Recorder {
    type Error = std::convert::Infallible;
    fn push_row(&mut self, row: &[f64]) -> Result<(), Self::Error> {
        self.push_values(row);
        Ok(())
    }
}

/// Why a run stopped early: when, what the engine saw, and which term pushed hardest at that moment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Divergence {
    pub time_s: f64,
    /// The engine's account: the first joint whose acceleration went bad (NaN, infinite or beyond 1e10).
    pub message: String,
    /// `<arm>.<term>` with the largest |τ| at the last control, and that torque.
    pub term: String,
    pub term_max_abs_torque_nm: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}; largest torque from the {} term ({:.3e} N·m)",
            self.message, self.term, self.term_max_abs_torque_nm
        )
    }
}

/// A spring-damper pulling a point of a body towards a world target (the app's Ctrl+drag, as in MuJoCo
/// `simulate`): f = k (target − anchor) − b v_anchor, applied as generalised forces Jᵀ f through the point's
/// Jacobian (`qfrc_applied`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    pub body: usize,
    /// The pulled point in the body's frame.
    pub anchor_body_m: Vector3<f64>,
    pub target_world_m: Vector3<f64>,
    pub stiffness_n_per_m: f64,
    pub damping_n_s_per_m: f64,
}

impl Perturbation {
    /// The anchor in the world at the current kinematics.
    pub fn anchor_world(&self, data: &crate::dynamics::Data) -> Vector3<f64> {
        data.xpos[self.body] + data.xmat[self.body] * self.anchor_body_m
    }
}

/// How an [`ExternalWrench`]'s magnitude goes in time: the scale s(t) of its force and torque.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrenchProfile {
    /// s = 1 always.
    Constant,
    /// s = 0 before `start_s`, 1 from then on.
    Step { start_s: f64 },
    /// s = sin(2π f (t − start_s)) from `start_s` (0 before): a slow sine for a quasi-static sweep.
    Sine { start_s: f64, frequency_hz: f64 },
}

impl WrenchProfile {
    /// s(t) (see the variants).
    pub fn scale(&self, t_s: f64) -> f64 {
        match *self {
            WrenchProfile::Constant => 1.0,
            WrenchProfile::Step { start_s } => {
                if t_s >= start_s {
                    1.0
                } else {
                    0.0
                }
            }
            WrenchProfile::Sine { start_s, frequency_hz } => {
                if t_s >= start_s {
                    (std::f64::consts::TAU * frequency_hz * (t_s - start_s)).sin()
                } else {
                    0.0
                }
            }
        }
    }
}

/// A known external force and torque at a site (the impedance probe's push, [`probe`]): at time t the world
/// force s(t) F and torque s(t) τ act at the site point, applied like a [`Perturbation`] as generalised forces
/// `qfrc_applied` += J_pᵀ s F + J_ωᵀ s τ through the site's Jacobians at the kinematics of `step1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExternalWrench {
    pub site: usize,
    pub force_world_n: Vector3<f64>,
    pub torque_world_n_m: Vector3<f64>,
    pub profile: WrenchProfile,
}

/// One arm's controller and its sampled targets.
#[derive(Debug, Clone)]
pub struct ArmRun {
    pub controller: ArmController,
    /// The terms this scenario configures, in the file's order (enabled or not).
    pub terms: Vec<TermKind>,
    pub joint_target: JointTrajectory,
    pub point_target: PointTrajectory,
    pub r_d: Matrix3<f64>,
    /// Targets at the current step.
    pub q0: Vec<f64>,
    pub qd0: Vec<f64>,
    qdd0: Vec<f64>,
    pub p0: PointSample,
    /// A held task-space target (the app's dragged p0): when set, every step uses it as p0 instead of sampling
    /// `point_target`; `None` resumes the trajectory at the current time.
    pub point_override: Option<PointSample>,
}

impl ArmRun {
    pub fn name(&self) -> &str {
        &self.controller.arm.name
    }
    pub fn has(&self, term: TermKind) -> bool {
        self.terms.contains(&term)
    }
    /// Whether a task-space position target is in use (position impedance or operational space control).
    pub fn has_point_target(&self) -> bool {
        self.has(TermKind::Position) || self.has(TermKind::OperationalSpace)
    }
}

/// Something about a scenario that the run accepts but its author should know (an `initial_q` outside a limited
/// joint's range, which the joint limit then pushes back): the file, the field and what is wrong, shown as
/// `file: field: message` (the command line prints each before the run).
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationWarning {
    pub file: String,
    pub field: String,
    pub message: String,
}

impl std::fmt::Display for SimulationWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: warning: {}: {}", self.file, self.field, self.message)
    }
}

/// The warnings about an arm's `initial_q` (arm `at`, its `joints`, the values `q`): one per value outside its
/// limited joint's range [lower, upper], naming the arm, the joint and the field `{at}.initial_q[k]`.
fn initial_q_warnings(
    model: &crate::Model,
    file: &str,
    at: &str,
    joints: &[usize],
    q: &[f64],
) -> Vec<SimulationWarning> {
    let mut out = Vec::new();
    for (k, (&j, &x)) in joints.iter().zip(q).enumerate() {
        let joint = &model.joints[j];
        if let Some((lo, hi)) = joint.range
            && !(lo..=hi).contains(&x)
        {
            out.push(SimulationWarning {
                file: file.to_string(),
                field: format!("{at}.initial_q[{k}]"),
                message: format!(
                    "joint `{}` starts at {}, outside its range [{}, {}] (its limit pushes it back from the first \
                     step)",
                    joint.name,
                    crate::scenario::fmt_num(x),
                    crate::scenario::fmt_num(lo),
                    crate::scenario::fmt_num(hi)
                ),
            });
        }
    }
    out
}

/// A running scenario.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// What the scenario's checks accepted with a warning, in file order (empty for most scenarios).
    pub warnings: Vec<SimulationWarning>,
    pub scenario: Scenario,
    /// Where the scenario came from, for messages.
    pub file: String,
    pub engine: Engine,
    pub arms: Vec<ArmRun>,
    ctrl: Vec<f64>,
    /// Set once the run has diverged; further steps do nothing.
    pub divergence: Option<Divergence>,
    /// A user's pull on a link, applied at every step while set.
    pub perturbation: Option<Perturbation>,
    /// A known force and torque at a site (the impedance probe), applied at every step while set, on top of
    /// any perturbation.
    pub external_wrench: Option<ExternalWrench>,
    /// Whether `qfrc_applied` holds a perturbation's force (cleared once, when it ends).
    perturbing: bool,
    /// Scratch point Jacobians (3×nv, translation and rotation) for the perturbation, so a drag allocates nothing
    /// per step.
    perturb_jac: (Vec<f64>, Vec<f64>),
    /// The model's actuators that the arms turned from servos into torque motors (their joints are driven by
    /// the arms' controllers), for a second backend to do the same.
    pub motorized: Vec<usize>,
    /// The controls of the actuators no arm drives (a gripper's servo): the scenario keyframe's, else 0.
    ctrl_base: Vec<f64>,
}

/// The engine's model for a scenario: the embedded Baxter, or an MJCF file relative to the scenario's directory
/// (as loaded, before [`Simulation::with_model`] sets the arms up on it).
pub fn load_model(scenario: &Scenario, file: &str, base_dir: &Path) -> Result<crate::Model, SimulationError> {
    let loaded = if scenario.model == "baxter" {
        load_str(
            BAXTER_XML,
            "assets/baxter/baxter.xml",
            Path::new("assets/baxter"),
            &LoadOptions::default(),
        )
    } else {
        let path = base_dir.join(&scenario.model);
        if !path.exists() && !scenario.model.contains(['/', '.']) {
            return Err(SimulationError::Invalid {
                file: file.to_string(),
                field: "model".into(),
                message: format!(
                    "`{}` is neither `baxter` nor an MJCF file; a built-in robot (panda, iiwa14, xarm7, gen3, aloha) \
                     is loaded by the impedance-lab program, which fetches it",
                    scenario.model
                ),
            });
        }
        load_file(&path, &LoadOptions::default())
    };
    loaded.map(|l| l.model).map_err(|e| SimulationError::Model {
        file: file.to_string(),
        source: Box::new(e),
    })
}

impl Simulation {
    /// Build a scenario: load its model, resolve each arm's joints, site and actuators, place the arms at their
    /// initial postures (at rest), and set up every term. `file` names the scenario in messages; `base_dir`
    /// resolves a model path.
    pub fn new(scenario: Scenario, file: &str, base_dir: &Path) -> Result<Simulation, SimulationError> {
        let model = load_model(&scenario, file, base_dir)?;
        Simulation::with_model(scenario, file, model)
    }

    /// [`Self::new`] on a model already loaded (a built-in robot the caller fetched, a model the app holds).
    pub fn with_model(scenario: Scenario, file: &str, mut model: crate::Model) -> Result<Simulation, SimulationError> {
        if let Some(h) = scenario.timestep {
            model.opt.timestep_s = h;
        }
        check_timing(&scenario, file, model.opt.timestep_s)?;
        let invalid = |field: String, message: String| SimulationError::Invalid {
            file: file.to_string(),
            field,
            message,
        };
        if let Some(c) = scenario.contact_capacity {
            model.opt.contact.capacity = Some(c);
            // the contact rows are dense: the capacity must fit the engine's per-array limit for this model
            if let Err(message) = crate::model::check_dense_sizes(&model) {
                return Err(invalid("contact_capacity".into(), format!("{c} contacts: {message}")));
            }
        }
        // the start: the scenario's keyframe (qpos, ctrl) or qpos0 and zero controls, at rest
        let keyframe = |model: &crate::Model, name: &str, field: String| {
            model.keyframe_id(name).ok_or_else(|| {
                let known: Vec<&str> = model.keyframes.iter().map(|k| k.name.as_str()).collect();
                invalid(
                    field,
                    format!(
                        "the model has no keyframe `{name}` (it has {})",
                        if known.is_empty() {
                            "none".to_string()
                        } else {
                            format!("`{}`", known.join("`, `"))
                        }
                    ),
                )
            })
        };
        let (mut qpos, mut ctrl_base) = match &scenario.keyframe {
            Some(k) => {
                let key = &model.keyframes[keyframe(&model, k, "keyframe".into())?];
                (key.qpos.clone(), key.ctrl.clone())
            }
            None => (model.qpos0(), vec![0.0; model.nu()]),
        };
        let mut arms_built: Vec<Arm> = Vec::new();
        let mut warnings = Vec::new();
        let sites_before = model.sites.len();
        for (name, spec) in &scenario.arms {
            let at = format!("arms.{name}");
            let arm = resolve_arm(&mut model, file, name, spec, &at)?;
            for earlier in &arms_built {
                if let Some(j) = arm.joints.iter().find(|j| earlier.joints.contains(j)) {
                    return Err(invalid(
                        at,
                        format!(
                            "joint `{}` belongs to arm `{}` already (arms may not share joints)",
                            model.joints[*j].name, earlier.name
                        ),
                    ));
                }
            }
            let n = arm.n();
            for (i, term) in spec.terms.iter().enumerate() {
                term.check(&format!("{at}.terms[{i}]"), Some(n))
                    .map_err(|(field, message)| invalid(field, message))?;
            }
            match &spec.initial {
                InitialPosture::Q(q) => {
                    if q.len() != n {
                        return Err(invalid(
                            format!("{at}.initial_q"),
                            format!("needs {n} values (one per joint of the arm), got {}", q.len()),
                        ));
                    }
                    // finite and within limits::MAX_INITIAL_Q already (Scenario::check)
                    warnings.extend(initial_q_warnings(&model, file, &at, &arm.joints, q));
                    for (k, &adr) in arm.qpos.iter().enumerate() {
                        qpos[adr] = q[k];
                    }
                }
                InitialPosture::Keyframe(k) => {
                    let key = &model.keyframes[keyframe(&model, k, format!("{at}.keyframe"))?];
                    for &adr in &arm.qpos {
                        qpos[adr] = key.qpos[adr];
                    }
                }
                InitialPosture::Model => {}
            }
            arms_built.push(arm);
        }
        if model.sites.len() != sites_before {
            // an arm's end-effector site was added: the tree constants include every site's frame
            model.finish();
        }
        // the arms' servos become torque motors; their controls come from the controllers
        let mut motorized = Vec::new();
        for arm in &arms_built {
            for a in arm.servos(&model) {
                model.actuators[a] = model.actuators[a].as_torque_motor();
                motorized.push(a);
            }
            for &a in &arm.actuators {
                ctrl_base[a] = 0.0;
            }
        }
        let mut engine = Engine::new(model);
        let nv = engine.model.nv;
        engine.set_state(0.0, &qpos, &vec![0.0; nv]);
        let mut arms = Vec::new();
        for ((name, spec), arm) in scenario.arms.iter().zip(arms_built) {
            arms.push(build_arm(&engine, file, name, spec, arm)?);
        }
        let ctrl = ctrl_base.clone();
        let mut sim = Simulation {
            warnings,
            scenario,
            file: file.to_string(),
            engine,
            arms,
            ctrl,
            divergence: None,
            perturbation: None,
            external_wrench: None,
            perturbing: false,
            perturb_jac: (vec![0.0; 3 * nv], vec![0.0; 3 * nv]),
            motorized,
            ctrl_base,
        };
        sim.sample_targets();
        Ok(sim)
    }

    /// A preset by name (`fig3`), on the embedded model.
    pub fn preset(name: &str) -> Option<Simulation> {
        let scenario = Scenario::preset(name)?;
        let file = format!("assets/scenarios/{}.toml", scenario.name);
        Simulation::new(scenario, &file, Path::new(".")).ok()
    }

    pub fn time(&self) -> f64 {
        self.engine.time()
    }

    /// Number of steps the scenario's duration takes.
    pub fn total_steps(&self) -> usize {
        (self.scenario.duration / self.engine.model.opt.timestep_s).round() as usize
    }

    fn sample_targets(&mut self) {
        let t = self.engine.time();
        for arm in &mut self.arms {
            arm.joint_target.sample(t, &mut arm.q0, &mut arm.qd0, &mut arm.qdd0);
            arm.p0 = arm.point_override.unwrap_or_else(|| arm.point_target.sample(t));
        }
    }

    /// First half of a step: `step1` at time t, sample the targets at t, compute every term and set the controls.
    /// After it, the state, the targets and each term's torque all refer to time t (what a recorder writes).
    pub fn control(&mut self) {
        self.engine.step1();
        self.sample_targets();
        self.ctrl.copy_from_slice(&self.ctrl_base);
        let (model, data) = (&self.engine.model, &self.engine.data);
        for arm in &mut self.arms {
            let targets = Targets::new(&arm.q0, &arm.qd0, &arm.p0, arm.r_d);
            arm.controller.compute(model, data, &targets);
            arm.controller.apply(&mut self.ctrl);
        }
        self.engine.set_ctrl(&self.ctrl);
        self.apply_perturbation();
    }

    /// `qfrc_applied` = Jᵀ f of the perturbation plus J_pᵀ F + J_ωᵀ τ of the external wrench, at the kinematics
    /// of `step1`; zeroed when both end, otherwise left alone (no allocation without either).
    fn apply_perturbation(&mut self) {
        let (model, data) = (&self.engine.model, &mut self.engine.data);
        if self.perturbation.is_none() && self.external_wrench.is_none() {
            if self.perturbing {
                data.qfrc_applied.fill(0.0);
                self.perturbing = false;
            }
            return;
        }
        self.perturbing = true;
        data.qfrc_applied.fill(0.0);
        let nv = model.nv;
        let (jacp, jacr) = (&mut self.perturb_jac.0, &mut self.perturb_jac.1);
        if let Some(pert) = self.perturbation {
            let anchor = pert.anchor_world(data);
            crate::dynamics::jacobian_point(model, data, pert.body, &anchor, jacp, jacr);
            let v = crate::control::j_times(jacp, &data.qvel);
            let f = pert.stiffness_n_per_m * (pert.target_world_m - anchor) - pert.damping_n_s_per_m * v;
            if f.iter().all(|x| x.is_finite()) {
                add_jt_times(jacp, &f, &mut data.qfrc_applied);
            }
        }
        if let Some(w) = self.external_wrench {
            let s = w.profile.scale(data.time);
            let (f, tau) = (w.force_world_n * s, w.torque_world_n_m * s);
            if f.iter().chain(tau.iter()).all(|x| x.is_finite()) {
                crate::dynamics::jacobian_site(model, data, w.site, jacp, jacr);
                add_jt_times(jacp, &f, &mut data.qfrc_applied);
                add_jt_times(jacr, &tau, &mut data.qfrc_applied);
            }
        }
        debug_assert_eq!(data.qfrc_applied.len(), nv);
    }

    /// Second half: integrate; a NaN, infinite or > 1e10 acceleration marks the run diverged.
    pub fn integrate(&mut self) {
        self.engine.step2();
        if self.divergence.is_none()
            && let Some(bad) = self.engine.data.instability
        {
            let (term, torque) = self.strongest_term();
            let model = &self.engine.model;
            let message = match bad.cause {
                InstabilityCause::Acceleration { dof, qacc, bad_ctrl } => {
                    let joint = model
                        .joints
                        .iter()
                        .find(|j| j.dofs().contains(&dof))
                        .map_or("?", |j| j.name.as_str());
                    let mut message = format!("acceleration of {joint} is {qacc:e} rad/s²");
                    if let Some(a) = bad_ctrl {
                        message.push_str(&format!(" (the control of {} is not finite)", model.actuators[a].name));
                    }
                    message
                }
                InstabilityCause::ContactCapacity { found, capacity } => format!(
                    "{found} contacts at once, more than the contact capacity of {capacity} (set contact_capacity \
                     in the scenario)"
                ),
            };
            self.divergence = Some(Divergence {
                time_s: bad.time,
                message,
                term,
                term_max_abs_torque_nm: torque,
            });
        }
    }

    /// One whole step. Does nothing once the run has diverged.
    pub fn step(&mut self) {
        if self.divergence.is_none() {
            self.control();
            self.integrate();
        }
    }

    /// Output rows every `every` steps: `--every N` when given, else the scenario's sample interval, else 1.
    pub fn record_every(&self, every: Option<usize>) -> usize {
        let h = self.engine.model.opt.timestep_s;
        every
            .or(self.scenario.sample_interval.map(|dt| (dt / h).round() as usize))
            .unwrap_or(1)
            .max(1)
    }

    /// Run the whole scenario (or until it diverges) in memory: [`Self::run_with`] into a [`Recorder`]. For
    /// runs of bounded size (tests, the presets); a long headless run streams its rows instead.
    pub fn run(&mut self, every: usize, progress: impl FnMut(usize)) -> (Recorder, Summary) {
        let layout = Recorder::new(self);
        let mut recorder = layout.clone();
        let summary = match self.run_with(every, &layout, &mut recorder, progress) {
            Ok(summary) => summary,
            Err(never) => match never {},
        };
        (recorder, summary)
    }

    /// Run the whole scenario (or until it diverges), handing `sink` a row (in `layout`'s columns) every `every`
    /// steps and always the final state, and accumulating the summary over every step; `progress` hears the
    /// number of steps done now and then. A sink error stops the run and is returned.
    pub fn run_with<S: RowSink>(
        &mut self,
        every: usize,
        layout: &Recorder,
        sink: &mut S,
        mut progress: impl FnMut(usize),
    ) -> Result<Summary, S::Error> {
        let mut summary = SummaryBuilder::new(self);
        let mut row = Vec::with_capacity(layout.columns.len());
        let mut emit = |sim: &Simulation, sink: &mut S| {
            row.clear();
            layout.row_into(sim, &mut row);
            sink.push_row(&row)
        };
        let every = every.max(1);
        let total = self.total_steps();
        for s in 0..total {
            self.control();
            summary.observe(self);
            if s % every == 0 {
                emit(self, sink)?;
            }
            self.integrate();
            if self.divergence.is_some() {
                break;
            }
            if s % 1000 == 999 {
                progress(s + 1);
            }
        }
        if self.divergence.is_none() {
            // the final state, with the controls it would get: always the last row, on the sampling grid or not
            self.control();
            emit(self, sink)?;
        }
        progress(total);
        Ok(summary.finish(self))
    }

    /// What a headless run of this scenario recording every `every` steps will take, checked against `limits`
    /// before anything runs: the step count and the number of recorded values (rows × columns).
    pub fn plan(&self, every: usize, limits: &RunLimits) -> Result<RunPlan, SimulationError> {
        let h = self.engine.model.opt.timestep_s;
        let steps = (self.scenario.duration / h).round();
        let limit = |field: &str, message: String| SimulationError::Invalid {
            file: self.file.clone(),
            field: field.to_string(),
            message,
        };
        if steps.is_nan() || steps > limits.max_steps as f64 {
            return Err(limit(
                "duration",
                format!(
                    "{} s at the model's timestep of {} s is {} steps, more than the limit of {} steps per run \
                     (--max-steps raises it)",
                    fmt_num(self.scenario.duration),
                    fmt_num(h),
                    fmt_count(steps),
                    limits.max_steps
                ),
            ));
        }
        let steps = steps as u64;
        let every = every.max(1) as u64;
        let rows = steps / every + 2;
        let columns = Recorder::new(self).columns.len() as u64;
        let values = rows.saturating_mul(columns);
        if values > limits.max_recorded_values {
            return Err(limit(
                "sample_interval",
                format!(
                    "a row every {every} step(s) over {steps} steps is {rows} rows × {columns} columns = {values} \
                     values, more than the limit of {} recorded values (record fewer rows with sample_interval or \
                     --every, or raise the limit with --max-values)",
                    limits.max_recorded_values
                ),
            ));
        }
        Ok(RunPlan { steps, rows, columns })
    }

    /// The `<arm>.<term>` whose torque is largest in magnitude at the last control (NaN counts as largest).
    fn strongest_term(&self) -> (String, f64) {
        let mut best = (String::from("none"), 0.0f64);
        for arm in &self.arms {
            for &kind in &arm.terms {
                let m = arm
                    .controller
                    .term(kind)
                    .iter()
                    .fold(0.0f64, |m, t| if t.is_nan() { f64::NAN } else { m.max(t.abs()) });
                if m.is_nan() || m > best.1 || best.0 == "none" {
                    best = (format!("{}.{}", arm.name(), kind.name()), m);
                    if m.is_nan() {
                        return best;
                    }
                }
            }
        }
        best
    }
}

/// The scenario's times against the model's timestep: a run of at least one step, and a sample interval that is
/// a whole number of steps (not silently rounded).
fn check_timing(scenario: &Scenario, file: &str, h: f64) -> Result<(), SimulationError> {
    let invalid = |field: &str, message: String| SimulationError::Invalid {
        file: file.to_string(),
        field: field.to_string(),
        message,
    };
    if scenario.duration < h * (1.0 - 1e-9) {
        return Err(invalid(
            "duration",
            format!(
                "{} s is shorter than one timestep of the model ({} s)",
                fmt_num(scenario.duration),
                fmt_num(h)
            ),
        ));
    }
    if let Some(dt) = scenario.sample_interval {
        let k = (dt / h).round();
        if k < 1.0 || (dt - k * h).abs() > 1e-9 * dt.max(h) {
            let below = (dt / h).floor().max(1.0) * h;
            return Err(invalid(
                "sample_interval",
                format!(
                    "{} s is not a whole number of the model's timesteps ({} s); e.g. {} s or {} s",
                    fmt_num(dt),
                    fmt_num(h),
                    fmt_num(below),
                    fmt_num(below + h)
                ),
            ));
        }
    }
    Ok(())
}

/// out += Jᵀ f for a 3×nv row-major J (generalised forces of a world force or torque).
fn add_jt_times(jac: &[f64], f: &Vector3<f64>, out: &mut [f64]) {
    let nv = out.len();
    for (i, q) in out.iter_mut().enumerate() {
        *q += jac[i] * f[0] + jac[nv + i] * f[1] + jac[2 * nv + i] * f[2];
    }
}

fn matrix3(m: &nalgebra::DMatrix<f64>) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(i, j)])
}

/// Configure one arm's controller and targets from its scenario entry (state already at the initial posture).
fn build_arm(
    engine: &Engine,
    file: &str,
    name: &str,
    spec: &crate::scenario::ArmSpec,
    arm: Arm,
) -> Result<ArmRun, SimulationError> {
    let invalid = |field: String, message: String| SimulationError::Invalid {
        file: file.to_string(),
        field,
        message,
    };
    let data = &engine.data;
    let (p_start, r_start) = (data.site_xpos[arm.site], data.site_xmat[arm.site]);
    let n = arm.n();
    let initial_q: Vec<f64> = arm.qpos.iter().map(|&a| data.qpos[a]).collect();
    let mut controller = ArmController::new(arm, &engine.model);
    let mut terms = Vec::new();
    let mut joint_target = JointTrajectory::Constant { q: initial_q.clone() };
    let mut point_target: Option<(PointTarget, PointTrajectory)> = None;
    let mut r_d = r_start;
    let gain = |g: &crate::scenario::Gain, n: usize, field: String| {
        g.matrix(n, &field).map_err(|(field, message)| invalid(field, message))
    };
    for (i, term) in spec.terms.iter().enumerate() {
        let at = format!("arms.{name}.terms[{i}]");
        let (kind, enabled) = match term {
            TermSpec::Joint {
                stiffness,
                damping,
                target,
                null_space,
                enabled,
            } => {
                if *null_space {
                    controller.joint_projection = JointProjection::NullSpace;
                }
                controller.gains.joint.stiffness = gain(stiffness, n, format!("{at}.stiffness"))?;
                controller.gains.joint.damping = gain(damping, n, format!("{at}.damping"))?;
                joint_target = joint_trajectory(target, &initial_q);
                joint_target.validate().map_err(|source| SimulationError::Trajectory {
                    file: file.to_string(),
                    field: format!("{at}.target"),
                    source,
                })?;
                (TermKind::Joint, *enabled)
            }
            TermSpec::Position {
                stiffness,
                damping,
                target,
                enabled,
            }
            | TermSpec::Osc {
                stiffness,
                damping,
                target,
                enabled,
                ..
            } => {
                let kind = if matches!(term, TermSpec::Position { .. }) {
                    let gains = &mut controller.gains.position;
                    gains.stiffness = matrix3(&gain(stiffness, 3, format!("{at}.stiffness"))?);
                    gains.damping = matrix3(&gain(damping, 3, format!("{at}.damping"))?);
                    TermKind::Position
                } else {
                    let gains = &mut controller.gains.osc;
                    gains.stiffness = matrix3(&gain(stiffness, 3, format!("{at}.stiffness"))?);
                    gains.damping = matrix3(&gain(damping, 3, format!("{at}.damping"))?);
                    if let TermSpec::Osc {
                        damped_lambda: Some(lambda),
                        ..
                    } = term
                    {
                        gains.inverse = OscInverse::Damped { lambda: *lambda };
                    }
                    TermKind::OperationalSpace
                };
                let trajectory = point_trajectory(target, &p_start);
                trajectory.validate().map_err(|source| SimulationError::Trajectory {
                    file: file.to_string(),
                    field: format!("{at}.target"),
                    source,
                })?;
                if let Some((earlier, _)) = &point_target
                    && earlier != target
                {
                    return Err(invalid(
                        format!("{at}.target"),
                        "an arm has one task-space target: the position and operational space terms must share it"
                            .into(),
                    ));
                }
                point_target = Some((target.clone(), trajectory));
                (kind, *enabled)
            }
            TermSpec::Orientation {
                stiffness,
                damping,
                target,
                enabled,
            } => {
                controller.gains.orientation.stiffness = *stiffness;
                controller.gains.orientation.damping = *damping;
                if let OrientationTarget::Constant { rotation } = target {
                    r_d = Matrix3::from_fn(|i, j| rotation[i][j]);
                }
                (TermKind::Orientation, *enabled)
            }
            TermSpec::Gravity { enabled } => (TermKind::Gravity, *enabled),
        };
        if terms.contains(&kind) {
            return Err(invalid(at, format!("a second `{}` term for this arm", kind.name())));
        }
        terms.push(kind);
        controller.set_enabled(kind, enabled);
    }
    controller.validate().map_err(|source| SimulationError::Control {
        file: file.to_string(),
        field: format!("arms.{name}"),
        source: Box::new(source),
    })?;
    let point_target = point_target
        .map(|(_, t)| t)
        .unwrap_or(PointTrajectory::Constant { p: p_start });
    Ok(ArmRun {
        controller,
        terms,
        joint_target,
        point_target,
        r_d,
        q0: vec![0.0; n],
        qd0: vec![0.0; n],
        qdd0: vec![0.0; n],
        p0: PointSample::at_rest(p_start),
        point_override: None,
    })
}

/// The arm a scenario entry names: its `joints` with its end effector, or the chain that moves the end effector.
/// A body end effector becomes a site `<arm>_ee` of the model first.
fn resolve_arm(
    model: &mut crate::Model,
    file: &str,
    name: &str,
    spec: &ArmSpec,
    at: &str,
) -> Result<Arm, SimulationError> {
    let site = match &spec.end_effector {
        EndEffector::Site(site) => site.clone(),
        EndEffector::Body { body, point } => {
            let invalid = |field: &str, message: String| SimulationError::Invalid {
                file: file.to_string(),
                field: format!("{at}.{field}"),
                message,
            };
            let b = model
                .body_id(body)
                .ok_or_else(|| invalid("body", format!("the model has no body `{body}`")))?;
            let site = format!("{name}_ee");
            if model.site_id(&site).is_some() {
                return Err(invalid(
                    "body",
                    format!("the model has a site `{site}` already: name it with `site` instead"),
                ));
            }
            model.sites.push(crate::model::Site::point(
                site.clone(),
                b,
                Vector3::from(*point),
                nalgebra::UnitQuaternion::identity(),
            ));
            site
        }
    };
    let arm = match &spec.joints {
        Some(joints) => Arm::from_joints(model, name, joints, &site),
        None => Arm::from_site(model, name, &site),
    };
    arm.map_err(|source| SimulationError::Control {
        file: file.to_string(),
        field: at.to_string(),
        source: Box::new(source),
    })
}

fn joint_trajectory(target: &JointTarget, initial: &[f64]) -> JointTrajectory {
    match target {
        JointTarget::Initial => JointTrajectory::Constant { q: initial.to_vec() },
        JointTarget::Constant { q } => JointTrajectory::Constant { q: q.clone() },
        JointTarget::MinJerk {
            start,
            end,
            t0,
            duration,
        } => JointTrajectory::MinJerk {
            start: start.clone().unwrap_or_else(|| initial.to_vec()),
            end: end.clone(),
            t0: *t0,
            duration: *duration,
        },
    }
}

fn point_trajectory(target: &PointTarget, initial: &Vector3<f64>) -> PointTrajectory {
    let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
    match target {
        PointTarget::Initial => PointTrajectory::Constant { p: *initial },
        PointTarget::Constant { p } => PointTrajectory::Constant { p: v(p) },
        PointTarget::MinJerk {
            start,
            end,
            end_offset,
            t0,
            duration,
        } => {
            let start = start.as_ref().map(v).unwrap_or(*initial);
            let end = match (end, end_offset) {
                (Some(e), _) => v(e),
                (None, Some(o)) => start + v(o),
                (None, None) => start,
            };
            PointTrajectory::MinJerk {
                start,
                end,
                t0: *t0,
                duration: *duration,
            }
        }
        PointTarget::Circle {
            center,
            radius,
            omega,
            phase,
        } => PointTrajectory::Circle {
            center: v(center),
            radius: *radius,
            omega: *omega,
            phase: *phase,
        },
        PointTarget::Polygon {
            vertices,
            t0,
            edge_duration,
            hold,
        } => PointTrajectory::Polygon(Polygon {
            vertices: vertices.iter().map(v).collect(),
            t0: *t0,
            edge_duration: *edge_duration,
            hold: *hold,
        }),
    }
}
