//! The report's controllers, one term per file, superimposed per arm (Eq. 5):
//!
//! - [`joint`]: joint-space impedance (Eq. 2),
//! - [`position`]: position task-space impedance (Eq. 3),
//! - [`orientation`]: orientation task-space impedance (Eq. 4),
//! - [`osc`]: operational space control, position part (Eq. 8),
//! - gravity compensation: g(q) on the arm's joints ([`crate::dynamics::gravity_forces`]), as torque-controlled
//!   arms run (franka_ros, KUKA FRI), for models with gravity.
//!
//! An arm ([`Arm`]) is any chain of hinge and slide joints of the model with an end-effector site; each of its
//! joints is driven through an actuator on it (a servo there is turned into a torque motor by the scenario runner,
//! see [`Arm::servos`]). Per-term values are held in a [`PerTerm`], indexed by [`TermKind`].
//!
//! Each term takes its targets as plain values for the current instant (the scenario runner samples the virtual
//! trajectories); [`ArmController`] computes the enabled terms of one arm after `step1` into preallocated buffers
//! and adds their sum to the actuator controls. Terms and gains are plain fields, changed between steps freely;
//! [`ArmController::validate`] checks the gains of the enabled terms.

pub mod joint;
pub mod null_space;
pub mod orientation;
pub mod osc;
pub mod position;

pub use joint::joint_impedance;
pub use null_space::{JointProjection, TaskRows, project_null_space};
pub use orientation::{axis_angle, orientation_error, orientation_impedance};
pub use osc::{OscGains, OscInverse, det_lambda_inv, operational_space};
pub use position::position_impedance;

use crate::Model;
use crate::dynamics::spatial::Force;
use crate::dynamics::{Data, gravity_forces, jacobian_site, site_jacdot_qdot};
use crate::model::{BiasKind, GainKind, JointKind};
use nalgebra::{DMatrix, Matrix3, Vector3};

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    #[error("arm `{arm}`: the model has no joint `{joint}`")]
    MissingJoint { arm: String, joint: String },
    #[error("arm `{arm}`: no actuator drives joint `{joint}`")]
    MissingMotor { arm: String, joint: String },
    #[error("arm `{arm}`: joint `{joint}` is a {kind} joint; an arm's joints are hinges and slides")]
    NotScalarJoint {
        arm: String,
        joint: String,
        kind: &'static str,
    },
    #[error("arm `{arm}`: no hinge or slide joint moves site `{site}`")]
    NoJoints { arm: String, site: String },
    #[error("arm `{arm}`: {count} joints is more than an arm may have ({max})")]
    TooManyJoints { arm: String, count: usize, max: usize },
    #[error("arm `{arm}`: joint `{joint}` is listed twice")]
    DuplicateJoint { arm: String, joint: String },
    #[error("arm `{arm}`: the model has no site `{site}`")]
    MissingSite { arm: String, site: String },
    #[error("arm `{arm}`: site `{site}` is on body `{body}`, which the arm's joints do not move ({chain})")]
    SiteNotOnArm {
        arm: String,
        site: String,
        body: String,
        /// Which chain the site belongs to instead, in words.
        chain: String,
    },
    #[error("{field}: is {rows}×{cols}, expected {n}×{n}")]
    WrongShape {
        field: String,
        rows: usize,
        cols: usize,
        n: usize,
    },
    #[error("{field}: entry ({i}, {j}) is {value}, not finite")]
    NonFinite {
        field: String,
        i: usize,
        j: usize,
        value: f64,
    },
    #[error("{field}: not symmetric, ({i}, {j}) = {a} but ({j}, {i}) = {b}")]
    NotSymmetric {
        field: String,
        i: usize,
        j: usize,
        a: f64,
        b: f64,
    },
    #[error("{field}: not positive definite (smallest eigenvalue {min_eigenvalue})")]
    NotPositiveDefinite { field: String, min_eigenvalue: f64 },
    #[error("{field} = {value}: must be {requirement}")]
    BadScalar {
        field: String,
        value: f64,
        requirement: &'static str,
    },
}

/// A symmetric positive definite gain matrix: finite entries, symmetric to 1e-9 relative to its largest entry,
/// and a Cholesky factor exists. Errors name `name` and the offending entry or eigenvalue.
pub fn check_spd(name: &str, m: &DMatrix<f64>) -> Result<(), ControlError> {
    let (rows, cols) = m.shape();
    if rows != cols {
        return Err(ControlError::WrongShape {
            field: name.into(),
            rows,
            cols,
            n: rows,
        });
    }
    for i in 0..rows {
        for j in 0..cols {
            if !m[(i, j)].is_finite() {
                return Err(ControlError::NonFinite {
                    field: name.into(),
                    i,
                    j,
                    value: m[(i, j)],
                });
            }
        }
    }
    let scale = m.amax();
    for i in 0..rows {
        for j in i + 1..cols {
            let (a, b) = (m[(i, j)], m[(j, i)]);
            if (a - b).abs() > 1e-9 * scale {
                return Err(ControlError::NotSymmetric {
                    field: name.into(),
                    i,
                    j,
                    a,
                    b,
                });
            }
        }
    }
    if m.clone().cholesky().is_none() {
        let sym = (m + m.transpose()) * 0.5;
        return Err(ControlError::NotPositiveDefinite {
            field: name.into(),
            min_eigenvalue: sym.symmetric_eigenvalues().min(),
        });
    }
    Ok(())
}

/// [`check_spd`] of a 3×3 matrix.
pub fn check_spd3(name: &str, m: &Matrix3<f64>) -> Result<(), ControlError> {
    check_spd(name, &DMatrix::from_iterator(3, 3, m.iter().copied()))
}

fn check_shape(name: &str, m: &DMatrix<f64>, n: usize) -> Result<(), ControlError> {
    if m.shape() != (n, n) {
        return Err(ControlError::WrongShape {
            field: name.into(),
            rows: m.nrows(),
            cols: m.ncols(),
            n,
        });
    }
    Ok(())
}

fn check_scalar(name: &str, value: f64, positive: bool) -> Result<(), ControlError> {
    let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
    if ok {
        Ok(())
    } else {
        Err(ControlError::BadScalar {
            field: name.into(),
            value,
            requirement: if positive { "finite and > 0" } else { "finite and ≥ 0" },
        })
    }
}

/// The most joints one arm may have (an input limit; Menagerie's arms have 6 or 7).
pub const MAX_ARM_JOINTS: usize = 32;

/// One arm: a chain of hinge and slide joints (root first), their DoFs and qpos addresses, the actuator driving
/// each, and its end-effector site.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    pub name: String,
    /// The arm's joints (indices into the model's joints), root first.
    pub joints: Vec<usize>,
    pub dofs: Vec<usize>,
    /// qpos address of each joint (equal to the DoF for hinge/slide-only models).
    pub qpos: Vec<usize>,
    pub actuators: Vec<usize>,
    /// Gear of each actuator: ctrl = τ / gear.
    pub gears: Vec<f64>,
    pub site: usize,
}

impl Arm {
    /// The arm of the named joints (root first), the first actuator driving each, and site `site`, which one of
    /// the joints must move.
    pub fn from_joints(model: &Model, name: &str, joints: &[String], site: &str) -> Result<Arm, ControlError> {
        let mut ids = Vec::with_capacity(joints.len());
        for joint in joints {
            let id = model.joint_id(joint).ok_or_else(|| ControlError::MissingJoint {
                arm: name.into(),
                joint: joint.clone(),
            })?;
            if ids.contains(&id) {
                return Err(ControlError::DuplicateJoint {
                    arm: name.into(),
                    joint: joint.clone(),
                });
            }
            ids.push(id);
        }
        let arm = Arm::of_joint_ids(model, name, &ids, site)?;
        check_site_on_chain(model, name, &arm, site)?;
        Ok(arm)
    }

    /// The arm that moves site `site`: the hinge and slide joints on the path from the site's body to the world
    /// (or to a free joint, a floating base), root first. A ball joint on the path is refused.
    pub fn from_site(model: &Model, name: &str, site: &str) -> Result<Arm, ControlError> {
        let s = model.site_id(site).ok_or_else(|| ControlError::MissingSite {
            arm: name.into(),
            site: site.into(),
        })?;
        let mut ids = Vec::new();
        let mut b = model.sites[s].body;
        'walk: while b != 0 {
            for j in model.bodies[b].joints.clone().rev() {
                match model.joints[j].kind {
                    JointKind::Hinge | JointKind::Slide => ids.push(j),
                    JointKind::Free => break 'walk,
                    JointKind::Ball => {
                        return Err(ControlError::NotScalarJoint {
                            arm: name.into(),
                            joint: model.joints[j].name.clone(),
                            kind: "ball",
                        });
                    }
                }
            }
            b = model.bodies[b].parent;
        }
        if ids.is_empty() {
            return Err(ControlError::NoJoints {
                arm: name.into(),
                site: site.into(),
            });
        }
        ids.reverse();
        Arm::of_joint_ids(model, name, &ids, site)
    }

    fn of_joint_ids(model: &Model, name: &str, ids: &[usize], site: &str) -> Result<Arm, ControlError> {
        if ids.len() > MAX_ARM_JOINTS {
            return Err(ControlError::TooManyJoints {
                arm: name.into(),
                count: ids.len(),
                max: MAX_ARM_JOINTS,
            });
        }
        let n = ids.len();
        let mut arm = Arm {
            name: name.into(),
            joints: Vec::with_capacity(n),
            dofs: Vec::with_capacity(n),
            qpos: Vec::with_capacity(n),
            actuators: Vec::with_capacity(n),
            gears: Vec::with_capacity(n),
            site: 0,
        };
        for &id in ids {
            let joint = &model.joints[id];
            if !matches!(joint.kind, JointKind::Hinge | JointKind::Slide) {
                return Err(ControlError::NotScalarJoint {
                    arm: name.into(),
                    joint: joint.name.clone(),
                    kind: joint.kind.name(),
                });
            }
            let act = model
                .actuators
                .iter()
                .position(|a| a.joint() == Some(id))
                .ok_or_else(|| ControlError::MissingMotor {
                    arm: name.into(),
                    joint: joint.name.clone(),
                })?;
            arm.joints.push(id);
            arm.dofs.push(joint.dof);
            arm.qpos.push(joint.qpos_adr);
            arm.actuators.push(act);
            arm.gears.push(model.actuators[act].gear);
        }
        arm.site = model.site_id(site).ok_or_else(|| ControlError::MissingSite {
            arm: name.into(),
            site: site.into(),
        })?;
        Ok(arm)
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.dofs.len()
    }

    /// The arm's actuators that are not plain torque motors (gain fixed, no bias): servos, which the scenario
    /// runner turns into torque motors ([`crate::model::Actuator::as_torque_motor`]) while the arm's controller
    /// drives their joints.
    pub fn servos(&self, model: &Model) -> Vec<usize> {
        self.actuators
            .iter()
            .copied()
            .filter(|&a| {
                let act = &model.actuators[a];
                !(act.gain == GainKind::Fixed && (act.bias == BiasKind::None || act.biasprm.iter().all(|&b| b == 0.0)))
            })
            .collect()
    }
}

fn check_site_on_chain(model: &Model, prefix: &str, arm: &Arm, site: &str) -> Result<(), ControlError> {
    let Some(&last) = arm.joints.last() else {
        return Err(ControlError::NoJoints {
            arm: prefix.into(),
            site: site.into(),
        });
    };
    let last_body = model.joints[last].body;
    let site_body = model.sites[arm.site].body;
    let mut b = site_body;
    let mut moving = Vec::new();
    loop {
        if b == last_body {
            return Ok(());
        }
        if b == 0 {
            break;
        }
        moving.extend(
            model.bodies[b]
                .joints
                .clone()
                .rev()
                .map(|j| model.joints[j].name.as_str()),
        );
        b = model.bodies[b].parent;
    }
    moving.reverse();
    let chain = match moving.as_slice() {
        [] => "no joint moves it".to_string(),
        [only] => format!("only joint `{only}` moves it"),
        [first, .., last] => format!("it belongs to the chain of joints `{first}` … `{last}`"),
    };
    Err(ControlError::SiteNotOnArm {
        arm: prefix.into(),
        site: site.into(),
        body: model.bodies[site_body].name.clone(),
        chain,
    })
}

/// Arm names a scenario may use (for naming the other arm in messages).
/// The superimposed terms (Eq. 5), and gravity compensation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TermKind {
    Joint,
    Position,
    Orientation,
    OperationalSpace,
    Gravity,
}

impl TermKind {
    pub const ALL: [TermKind; 5] = [
        TermKind::Joint,
        TermKind::Position,
        TermKind::Orientation,
        TermKind::OperationalSpace,
        TermKind::Gravity,
    ];

    pub fn name(self) -> &'static str {
        match self {
            TermKind::Joint => "joint",
            TermKind::Position => "position",
            TermKind::Orientation => "orientation",
            TermKind::OperationalSpace => "osc",
            TermKind::Gravity => "gravity",
        }
    }

    /// The term of a name ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<TermKind> {
        TermKind::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// One value per term kind (a switch, a torque vector, a setting), indexed by [`TermKind`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct PerTerm<T> {
    pub joint: T,
    pub position: T,
    pub orientation: T,
    pub osc: T,
    pub gravity: T,
}

impl<T> PerTerm<T> {
    /// Each term's value from `f(term)`.
    pub fn from_fn(mut f: impl FnMut(TermKind) -> T) -> Self {
        PerTerm {
            joint: f(TermKind::Joint),
            position: f(TermKind::Position),
            orientation: f(TermKind::Orientation),
            osc: f(TermKind::OperationalSpace),
            gravity: f(TermKind::Gravity),
        }
    }

    /// (term, value) in [`TermKind::ALL`]'s order.
    pub fn iter(&self) -> impl Iterator<Item = (TermKind, &T)> {
        TermKind::ALL.into_iter().map(move |t| (t, &self[t]))
    }
}

impl<T> std::ops::Index<TermKind> for PerTerm<T> {
    type Output = T;
    fn index(&self, term: TermKind) -> &T {
        match term {
            TermKind::Joint => &self.joint,
            TermKind::Position => &self.position,
            TermKind::Orientation => &self.orientation,
            TermKind::OperationalSpace => &self.osc,
            TermKind::Gravity => &self.gravity,
        }
    }
}

impl<T> std::ops::IndexMut<TermKind> for PerTerm<T> {
    fn index_mut(&mut self, term: TermKind) -> &mut T {
        match term {
            TermKind::Joint => &mut self.joint,
            TermKind::Position => &mut self.position,
            TermKind::Orientation => &mut self.orientation,
            TermKind::OperationalSpace => &mut self.osc,
            TermKind::Gravity => &mut self.gravity,
        }
    }
}

/// A task-space target at one instant: position, velocity, acceleration (world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTarget {
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub a: Vector3<f64>,
}

/// Every term's target at the current instant, as the scenario runner samples it: q₀, q̇₀ on the arm's joints (in
/// [`Arm::joints`] order), p₀, ṗ₀, p̈₀ of the site, R_d (world).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets<'a> {
    pub q0: &'a [f64],
    pub qd0: &'a [f64],
    pub p0: Vector3<f64>,
    pub v0: Vector3<f64>,
    pub a0: Vector3<f64>,
    pub r_d: Matrix3<f64>,
}

impl<'a> Targets<'a> {
    /// The targets as the runner samples them: q₀, q̇₀ of the joint trajectory, a sampled point p₀(t), R_d.
    pub fn new(q0: &'a [f64], qd0: &'a [f64], p0: &crate::trajectory::PointSample, r_d: Matrix3<f64>) -> Self {
        Targets {
            q0,
            qd0,
            p0: p0.p,
            v0: p0.v,
            a0: p0.a,
            r_d,
        }
    }

    pub fn point(&self) -> PointTarget {
        PointTarget {
            p: self.p0,
            v: self.v0,
            a: self.a0,
        }
    }
}

/// What the task-space terms read of the end-effector site at the current state (after `step1`).
#[derive(Debug, Clone, Copy)]
pub struct SiteState<'a> {
    /// Position, velocity ṗ = J_p q̇ (all DoFs), orientation R_c, angular velocity ω = J_ω q̇.
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub r: Matrix3<f64>,
    pub omega: Vector3<f64>,
    /// J̇q̇ of the position (zero unless asked for).
    pub jdot_qdot: Vector3<f64>,
    /// The site's 3×nv row-major position and angular Jacobians.
    pub jacp: &'a [f64],
    pub jacr: &'a [f64],
    /// The arm's DoFs: the columns the torques go to.
    pub dofs: &'a [usize],
}

impl<'a> SiteState<'a> {
    /// Fill `jacp`, `jacr` (3·nv each) for `site` and read its state; J̇q̇ only when `with_jdot_qdot`.
    pub fn compute(
        model: &Model,
        data: &Data,
        site: usize,
        dofs: &'a [usize],
        with_jdot_qdot: bool,
        jacp: &'a mut [f64],
        jacr: &'a mut [f64],
    ) -> SiteState<'a> {
        jacobian_site(model, data, site, jacp, jacr);
        let (jacp, jacr) = (&*jacp, &*jacr);
        SiteState {
            p: data.site_xpos[site],
            v: j_times(jacp, &data.qvel),
            r: data.site_xmat[site],
            omega: j_times(jacr, &data.qvel),
            jdot_qdot: if with_jdot_qdot {
                site_jacdot_qdot(model, data, site).0
            } else {
                Vector3::zeros()
            },
            jacp,
            jacr,
            dofs,
        }
    }
}

/// J x of a 3×nv row-major J and x of length nv.
pub fn j_times(jac: &[f64], x: &[f64]) -> Vector3<f64> {
    let nv = x.len();
    Vector3::from_fn(|r, _| jac[r * nv..(r + 1) * nv].iter().zip(x).map(|(a, b)| a * b).sum())
}

/// τ_k = (Jᵀ f) at `dofs[k]`: the transpose of a 3×nv row-major J, restricted to the columns `dofs`.
pub fn jt_times(jac: &[f64], dofs: &[usize], f: &Vector3<f64>, tau: &mut [f64]) {
    let nv = jac.len() / 3;
    for (t, &d) in tau.iter_mut().zip(dofs) {
        *t = jac[d] * f[0] + jac[nv + d] * f[1] + jac[2 * nv + d] * f[2];
    }
}

/// Joint gains (n×n): K_q, B_q.
#[derive(Debug, Clone, PartialEq)]
pub struct JointGains {
    pub stiffness: DMatrix<f64>,
    pub damping: DMatrix<f64>,
}

/// Position gains (3×3): K_p, B_p.
#[derive(Debug, Clone, PartialEq)]
pub struct PositionGains {
    pub stiffness: Matrix3<f64>,
    pub damping: Matrix3<f64>,
}

/// Orientation gains: k_θ, b_θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationGains {
    pub stiffness: f64,
    pub damping: f64,
}

/// The gains of every term of one arm.
#[derive(Debug, Clone, PartialEq)]
pub struct Gains {
    pub joint: JointGains,
    pub position: PositionGains,
    pub orientation: OrientationGains,
    pub osc: OscGains,
}

impl Gains {
    /// All zero (n arm joints), OSC exact.
    pub fn zero(n: usize) -> Self {
        Self {
            joint: JointGains {
                stiffness: DMatrix::zeros(n, n),
                damping: DMatrix::zeros(n, n),
            },
            position: PositionGains {
                stiffness: Matrix3::zeros(),
                damping: Matrix3::zeros(),
            },
            orientation: OrientationGains {
                stiffness: 0.0,
                damping: 0.0,
            },
            osc: OscGains::zero(),
        }
    }
}

/// What the controller saw at the last [`ArmController::compute`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics {
    /// Site position, velocity ṗ, orientation R_c.
    pub p: Vector3<f64>,
    pub v: Vector3<f64>,
    pub r_c: Matrix3<f64>,
    /// Angle of R_cᵀ R_d and ‖R_cᵀ R_d − I‖ (Frobenius).
    pub theta: f64,
    pub ori_err: f64,
    /// det(J M⁻¹ Jᵀ) of the site's position Jacobian.
    pub det_lambda_inv: f64,
}

/// One arm's superimposed controller (Eq. 5): τ = Σ of the enabled terms, on the arm's motors.
#[derive(Debug, Clone)]
pub struct ArmController {
    pub arm: Arm,
    /// Which terms are on.
    pub enabled: PerTerm<bool>,
    pub gains: Gains,
    /// Whether the joint term goes through the task's null-space projector (off: the report's Eq. 5).
    pub joint_projection: JointProjection,
    /// Each term's torque on the arm's joints (n each; zero when disabled; the joint term after its projection).
    pub tau_terms: PerTerm<Vec<f64>>,
    /// Their sum.
    pub tau: Vec<f64>,
    pub diagnostics: Diagnostics,
    q: Vec<f64>,
    qd: Vec<f64>,
    jacp: Vec<f64>,
    jacr: Vec<f64>,
    scratch: Vec<f64>,
    /// g(q) over all DoFs and one spatial force per body, for the gravity term.
    gravity_nv: Vec<f64>,
    gravity_frc: Vec<Force>,
    null_space: null_space::NullSpaceScratch,
}

impl ArmController {
    /// All terms off, zero gains, buffers sized for `nv` DoFs.
    pub fn new(arm: Arm, model: &Model) -> Self {
        let (n, nv) = (arm.n(), model.nv);
        Self {
            arm,
            enabled: PerTerm::default(),
            gains: Gains::zero(n),
            joint_projection: JointProjection::Full,
            tau_terms: PerTerm::from_fn(|_| vec![0.0; n]),
            tau: vec![0.0; n],
            diagnostics: Diagnostics {
                p: Vector3::zeros(),
                v: Vector3::zeros(),
                r_c: Matrix3::identity(),
                theta: 0.0,
                ori_err: 0.0,
                det_lambda_inv: 0.0,
            },
            q: vec![0.0; n],
            qd: vec![0.0; n],
            jacp: vec![0.0; 3 * nv],
            jacr: vec![0.0; 3 * nv],
            scratch: vec![0.0; 3 * nv],
            gravity_nv: vec![0.0; nv],
            gravity_frc: vec![Force::ZERO; model.bodies.len()],
            null_space: null_space::NullSpaceScratch::new(nv),
        }
    }

    pub fn is_enabled(&self, term: TermKind) -> bool {
        self.enabled[term]
    }

    pub fn set_enabled(&mut self, term: TermKind, on: bool) {
        self.enabled[term] = on;
    }

    /// The task rows the null-space projector keeps free of the joint term: translation when the position or the
    /// OSC term is on, rotation when the orientation term is.
    pub fn task_rows(&self) -> TaskRows {
        TaskRows {
            translation: self.enabled[TermKind::Position] || self.enabled[TermKind::OperationalSpace],
            rotation: self.enabled[TermKind::Orientation],
        }
    }

    pub fn term(&self, term: TermKind) -> &[f64] {
        &self.tau_terms[term]
    }

    /// Check the gains of the enabled terms: matrices of the right size, symmetric positive definite; k_θ > 0,
    /// b_θ ≥ 0; a damped OSC λ > 0. Errors name the field, e.g. `right.joint.stiffness`.
    pub fn validate(&self) -> Result<(), ControlError> {
        let name = |s: &str| format!("{}.{s}", self.arm.name);
        let g = &self.gains;
        if self.is_enabled(TermKind::Joint) {
            for (field, m) in [
                ("joint.stiffness", &g.joint.stiffness),
                ("joint.damping", &g.joint.damping),
            ] {
                check_shape(&name(field), m, self.arm.n())?;
                check_spd(&name(field), m)?;
            }
        }
        if self.is_enabled(TermKind::Position) {
            check_spd3(&name("position.stiffness"), &g.position.stiffness)?;
            check_spd3(&name("position.damping"), &g.position.damping)?;
        }
        if self.is_enabled(TermKind::Orientation) {
            check_scalar(&name("orientation.stiffness"), g.orientation.stiffness, true)?;
            check_scalar(&name("orientation.damping"), g.orientation.damping, false)?;
        }
        if self.is_enabled(TermKind::OperationalSpace) {
            check_spd3(&name("osc.stiffness"), &g.osc.stiffness)?;
            check_spd3(&name("osc.damping"), &g.osc.damping)?;
            if let OscInverse::Damped { lambda } = g.osc.inverse {
                check_scalar(&name("osc.inverse.lambda"), lambda, true)?;
            }
        }
        Ok(())
    }

    /// After `step1`: the diagnostics, every enabled term's torque and their sum; no allocation.
    pub fn compute(&mut self, model: &Model, data: &Data, targets: &Targets) {
        let n = self.arm.n();
        debug_assert!(targets.q0.len() == n && targets.qd0.len() == n);
        for k in 0..n {
            self.q[k] = data.qpos[self.arm.qpos[k]];
            self.qd[k] = data.qvel[self.arm.dofs[k]];
        }
        let with_osc = self.enabled[TermKind::OperationalSpace];
        let site = SiteState::compute(
            model,
            data,
            self.arm.site,
            &self.arm.dofs,
            with_osc,
            &mut self.jacp,
            &mut self.jacr,
        );
        let (theta, _) = orientation::orientation_error_axis(&site.r, &targets.r_d);
        self.diagnostics = Diagnostics {
            p: site.p,
            v: site.v,
            r_c: site.r,
            theta,
            ori_err: orientation_error(&site.r, &targets.r_d),
            det_lambda_inv: det_lambda_inv(data, site.jacp, &mut self.scratch),
        };
        let g = &self.gains;
        let point = targets.point();
        for term in TermKind::ALL {
            let tau = &mut self.tau_terms[term];
            if !self.enabled[term] {
                tau.fill(0.0);
                continue;
            }
            match term {
                TermKind::Joint => joint_impedance(
                    &g.joint.stiffness,
                    &g.joint.damping,
                    targets.q0,
                    &self.q,
                    targets.qd0,
                    &self.qd,
                    tau,
                ),
                TermKind::Position => {
                    position_impedance(&g.position.stiffness, &g.position.damping, &point, &site, tau);
                }
                TermKind::Orientation => {
                    orientation_impedance(g.orientation.stiffness, g.orientation.damping, &targets.r_d, &site, tau);
                }
                TermKind::OperationalSpace => {
                    operational_space(data, &site, &g.osc, &point, &mut self.scratch, tau);
                }
                TermKind::Gravity => gravity_compensation(
                    model,
                    data,
                    &self.arm.dofs,
                    &mut self.gravity_frc,
                    &mut self.gravity_nv,
                    tau,
                ),
            }
        }
        if self.joint_projection.is_null_space() && self.enabled[TermKind::Joint] {
            let rows = self.task_rows();
            project_null_space(
                data,
                &self.jacp,
                &self.jacr,
                rows,
                &self.arm.dofs,
                &mut self.null_space,
                &mut self.tau_terms[TermKind::Joint],
            );
        }
        for k in 0..n {
            self.tau[k] = self.tau_terms.iter().map(|(_, t)| t[k]).sum();
        }
    }

    /// Add this arm's torques into the actuator controls: `ctrl[actuators[k]] += τ_k / gear_k`.
    pub fn apply(&self, ctrl: &mut [f64]) {
        for ((&a, &g), t) in self.arm.actuators.iter().zip(&self.arm.gears).zip(&self.tau) {
            ctrl[a] += t / g;
        }
    }
}

/// Gravity compensation on the arm's joints: τ = g(q) restricted to the arm's DoFs, less what the model's own
/// gravity compensation (`gravcomp` bodies, `qfrc_gravcomp`) already supplies there, so that together they cancel
/// gravity exactly on the arm (what torque-controlled arms do in their firmware).
pub fn gravity_compensation(
    model: &Model,
    data: &Data,
    dofs: &[usize],
    scratch: &mut [Force],
    g_nv: &mut [f64],
    tau: &mut [f64],
) {
    gravity_forces(model, data, scratch, g_nv);
    for (t, &d) in tau.iter_mut().zip(dofs) {
        *t = g_nv[d] - data.qfrc_gravcomp[d];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn term_names() {
        let names: Vec<&str> = TermKind::ALL.iter().map(|t| t.name()).collect();
        assert_eq!(names, ["joint", "position", "orientation", "osc", "gravity"]);
        assert!(TermKind::ALL.iter().all(|&t| TermKind::from_name(t.name()) == Some(t)));
        // PerTerm indexes each kind's own slot
        let p = PerTerm::from_fn(|t| t.name());
        assert!(TermKind::ALL.iter().all(|&t| p[t] == t.name()));
        assert_eq!(p.iter().map(|(t, _)| t).collect::<Vec<_>>(), TermKind::ALL);
    }

    #[test]
    fn check_spd_tolerates_rounding_but_not_asymmetry() {
        let mut m = DMatrix::from_diagonal_element(3, 3, 100.0);
        m[(0, 1)] = 1.0;
        m[(1, 0)] = 1.0 + 1e-9;
        check_spd("k", &m).expect("asymmetry 1e-11 relative");
        m[(1, 0)] = 1.0 + 1e-6;
        assert!(matches!(check_spd("k", &m), Err(ControlError::NotSymmetric { .. })));
        let e = check_spd("k", &DMatrix::zeros(2, 3)).unwrap_err();
        assert_eq!(e.to_string(), "k: is 2×3, expected 2×2");
        let e = check_spd3(
            "x.position.damping",
            &Matrix3::from_diagonal(&Vector3::new(1.0, -3.0, 2.0)),
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.position.damping: not positive definite (smallest eigenvalue -3)"
        );
        let e = check_spd3("x.position.damping", &Matrix3::from_diagonal_element(f64::INFINITY)).unwrap_err();
        assert_eq!(e.to_string(), "x.position.damping: entry (0, 0) is inf, not finite");
    }

    #[test]
    fn scalar_gains() {
        assert!(check_scalar("k", 1.0, true).is_ok() && check_scalar("b", 0.0, false).is_ok());
        assert!(check_scalar("k", 0.0, true).is_err() && check_scalar("b", f64::NAN, false).is_err());
        assert_eq!(
            check_scalar("right.orientation.stiffness", -2.0, true)
                .unwrap_err()
                .to_string(),
            "right.orientation.stiffness = -2: must be finite and > 0"
        );
    }
}
