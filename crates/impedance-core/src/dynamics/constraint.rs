//! MuJoCo's soft constraints (MuJoCo documentation, "Computation → Constraint model" and "Solver parameters";
//! `engine_core_constraint.c`): equality rows (`connect`, `weld`, `joint`, `tendon`), friction-loss rows (one per
//! DoF and per tendon with `frictionloss` > 0), joint-limit rows and tendon-limit rows, in MuJoCo's order
//! (`mj_instantiateEquality`, `mj_instantiateFriction`, `mj_instantiateLimit`). Each row has a
//! Jacobian row J_r (dense over the nv DoFs), a residual `pos` (< 0 inside a violated limit) and velocity
//! `vel` = J_r q̇, and its own `solref`/`solimp` (MuJoCo's defaults `solref = (0.02, 1)`,
//! `solimp = (0.9, 0.95, 0.001, 0.5, 2)`, margin 0).
//!
//! The rows' forces are the solver's ([`super::solver`]); contact rows are built in [`super::contact`].

use super::Data;
use super::jacobian::jacobian_point;
use super::spatial::mul_quat;
use crate::Model;
use crate::model::{EqualityKind, JointKind};

/// MuJoCo's `mjMINVAL`, `mjMINIMP`, `mjMAXIMP`.
pub(super) const MIN_VAL: f64 = 1e-15;
const MIN_IMP: f64 = 0.0001;
const MAX_IMP: f64 = 0.9999;

/// Default constraint solver reference: time constant (s) and damping ratio.
pub const SOLREF: [f64; 2] = [0.02, 1.0];
/// Default constraint impedance: d0, d_width, width, midpoint, power.
pub const SOLIMP: [f64; 5] = [0.9, 0.95, 0.001, 0.5, 2.0];

/// What a constraint row belongs to (MuJoCo's `efc_type` with `efc_id`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// A row of equality constraint `i` (bilateral).
    Equality(usize),
    /// A side of joint `i`'s range (unilateral).
    JointLimit(usize),
    /// A side of tendon `i`'s range (unilateral).
    TendonLimit(usize),
    /// The friction loss of DoF `i` (force in [−F, F]).
    DofFriction(usize),
    /// The friction loss of tendon `i` (force in [−F, F]).
    TendonFriction(usize),
    /// A row of contact `i` of [`crate::collision::driver::Collisions::contacts`] (force ≥ 0; see
    /// [`super::contact`]).
    Contact(usize),
}

/// Where a row's force sits in the active-set solve: off its bounds (solved for) or held at one of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Bound {
    Free,
    Lower,
    Upper,
}

/// Constraint rows of the current state (MuJoCo's `efc_*` arrays), preallocated for every equality's rows and
/// every limited joint's and tendon's two sides.
#[derive(Debug, Clone)]
pub struct ConstraintRows {
    /// Number of rows in use.
    pub n: usize,
    pub kind: Vec<RowKind>,
    /// For joint-limit rows: the joint, its DoF and +1 for a lower limit, −1 for an upper one (the row's
    /// Jacobian is `sign · e_dof`); `usize::MAX`, `usize::MAX`, 0 on other rows.
    pub joint: Vec<usize>,
    pub dof: Vec<usize>,
    pub sign: Vec<f64>,
    /// Dense Jacobian rows, nv each (MuJoCo's `efc_J`).
    pub jac: Vec<f64>,
    /// Residual (negative inside a violated limit) and its rate J q̇.
    pub pos: Vec<f64>,
    pub vel: Vec<f64>,
    /// Impedance, regulariser R and reference acceleration of each row.
    pub imp: Vec<f64>,
    pub r: Vec<f64>,
    pub aref: Vec<f64>,
    /// Constraint force of each row (MuJoCo's `efc_force`; ≥ 0 on limit rows, within ±`frictionloss` on
    /// friction rows).
    pub force: Vec<f64>,
    /// Bounds of each row's force: (−∞, ∞) on equality rows, [0, ∞) on limit rows, [−F, F] on friction rows.
    pub lower: Vec<f64>,
    pub upper: Vec<f64>,
    /// Rows of an elliptic contact (the primal solver's cone), with the contact's regularised-cone μ and its
    /// five friction coefficients ([`super::newton`]); false, 0 and zeros on other rows.
    pub elliptic: Vec<bool>,
    pub mu: Vec<f64>,
    pub friction: Vec<[f64; 5]>,
    /// False when the active-set solve stopped at its iteration cap (only possible through round-off on a
    /// nearly singular problem); the forces are then the last feasible iterate's.
    pub converged: bool,
    // solver scratch: half-solves L⁻ᵀ Jᵀ of each row (nv each)
    pub(super) half: Vec<f64>,
    // the DoFs first..last + 1 outside which a row's half-solve is zero
    pub(super) span: Vec<(usize, usize)>,
    pub(super) a_plus_r: Vec<f64>,
    pub(super) chol: Vec<f64>,
    pub(super) rhs: Vec<f64>,
    pub(super) bound: Vec<Bound>,
    pub(super) idx: Vec<usize>,
    pub(super) step: Vec<f64>,
    // Jacobian scratch (3 × nv each)
    pub(super) jacp: [Vec<f64>; 2],
    pub(super) jacr: [Vec<f64>; 2],
}

/// Number of rows of an equality constraint (MuJoCo: connect 3, weld 6, joint and tendon 1).
pub fn equality_rows(kind: &EqualityKind) -> usize {
    match kind {
        EqualityKind::Connect { .. } | EqualityKind::ConnectSites { .. } => 3,
        EqualityKind::Weld { .. } | EqualityKind::WeldSites { .. } => 6,
        EqualityKind::Joint { .. } | EqualityKind::Tendon { .. } => 1,
    }
}

impl ConstraintRows {
    /// Most rows a state of `model` can have: two per limited joint and tendon, each equality's rows, one per DoF
    /// of a joint with friction loss and one per tendon with friction loss, and each contact's (the dense row
    /// storage is sized by it: rows × nv Jacobians; the dual solver's rows × rows matrices by
    /// [`Self::base_capacity`], since only steps without contacts use it).
    pub fn capacity(model: &Model) -> usize {
        Self::base_capacity(model)
            + crate::collision::driver::contact_capacity(model) * crate::collision::driver::rows_per_contact(model)
    }

    /// The rows of everything but contacts: two per limited joint and tendon, each equality's rows, the
    /// friction-loss rows.
    pub fn base_capacity(model: &Model) -> usize {
        2 * model.joints.iter().filter(|j| j.range.is_some()).count()
            + 2 * model.tendons.iter().filter(|t| t.range.is_some()).count()
            + model.equalities.iter().map(|e| equality_rows(&e.kind)).sum::<usize>()
            + model
                .joints
                .iter()
                .filter(|j| j.frictionloss > 0.0)
                .map(|j| j.kind.nv())
                .sum::<usize>()
            + model.tendons.iter().filter(|t| t.frictionloss > 0.0).count()
    }

    pub fn new(model: &Model) -> Self {
        let cap = Self::capacity(model);
        // the dual solver's dense rows × rows scratch: only steps without contacts use it
        let dual = Self::base_capacity(model);
        let nv = model.nv;
        Self {
            n: 0,
            kind: vec![RowKind::JointLimit(0); cap],
            joint: vec![0; cap],
            dof: vec![0; cap],
            sign: vec![0.0; cap],
            jac: vec![0.0; cap * nv],
            pos: vec![0.0; cap],
            vel: vec![0.0; cap],
            imp: vec![0.0; cap],
            r: vec![0.0; cap],
            aref: vec![0.0; cap],
            force: vec![0.0; cap],
            lower: vec![0.0; cap],
            upper: vec![0.0; cap],
            elliptic: vec![false; cap],
            mu: vec![0.0; cap],
            friction: vec![[0.0; 5]; cap],
            converged: true,
            half: vec![0.0; dual * nv],
            span: vec![(0, 0); dual],
            a_plus_r: vec![0.0; dual * dual],
            chol: vec![0.0; dual * dual],
            rhs: vec![0.0; dual],
            bound: vec![Bound::Free; dual],
            idx: vec![0; dual],
            step: vec![0.0; dual],
            jacp: [vec![0.0; 3 * nv], vec![0.0; 3 * nv]],
            jacr: [vec![0.0; 3 * nv], vec![0.0; 3 * nv]],
        }
    }

    /// Most rows the dual solver's scratch holds ([`Self::base_capacity`]).
    pub fn dual_capacity(&self) -> usize {
        self.rhs.len()
    }

    /// No rows and no storage (allocates nothing): a placeholder while the rows are borrowed out of [`Data`].
    pub(super) fn empty() -> Self {
        Self {
            n: 0,
            kind: Vec::new(),
            joint: Vec::new(),
            dof: Vec::new(),
            sign: Vec::new(),
            jac: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            imp: Vec::new(),
            r: Vec::new(),
            aref: Vec::new(),
            force: Vec::new(),
            lower: Vec::new(),
            upper: Vec::new(),
            elliptic: Vec::new(),
            mu: Vec::new(),
            friction: Vec::new(),
            converged: true,
            half: Vec::new(),
            span: Vec::new(),
            a_plus_r: Vec::new(),
            chol: Vec::new(),
            rhs: Vec::new(),
            bound: Vec::new(),
            idx: Vec::new(),
            step: Vec::new(),
            jacp: [Vec::new(), Vec::new()],
            jacr: [Vec::new(), Vec::new()],
        }
    }

    /// Jacobian row `r` (nv).
    pub fn jac_row(&self, r: usize) -> &[f64] {
        let nv = self.jac.len() / self.kind.len().max(1);
        &self.jac[r * nv..(r + 1) * nv]
    }

    /// Whether row `r` is an equality row (force of either sign, always in the cost).
    pub fn bilateral(&self, r: usize) -> bool {
        matches!(self.kind[r], RowKind::Equality(_))
    }

    /// Start a row: record its kind, residual and force bounds, return its index (its Jacobian row zeroed).
    pub(super) fn push(&mut self, nv: usize, kind: RowKind, pos: f64) -> usize {
        let k = self.n;
        self.kind[k] = kind;
        (self.lower[k], self.upper[k]) = match kind {
            RowKind::Equality(_) => (f64::NEG_INFINITY, f64::INFINITY),
            RowKind::JointLimit(_) | RowKind::TendonLimit(_) | RowKind::Contact(_) => (0.0, f64::INFINITY),
            // set by the caller
            RowKind::DofFriction(_) | RowKind::TendonFriction(_) => (0.0, 0.0),
        };
        self.elliptic[k] = false;
        self.joint[k] = usize::MAX;
        self.dof[k] = usize::MAX;
        self.sign[k] = 0.0;
        self.pos[k] = pos;
        self.jac[k * nv..(k + 1) * nv].fill(0.0);
        self.n += 1;
        k
    }
}

/// The impedance d(r) of a row at distance `pos` (MuJoCo's sigmoid of `solimp`): d0 + y(|pos|/width)(dw − d0).
pub fn impedance(pos: f64, solimp: &[f64; 5]) -> f64 {
    let d0 = solimp[0].clamp(MIN_IMP, MAX_IMP);
    let dw = solimp[1].clamp(MIN_IMP, MAX_IMP);
    let (width, mid, power) = (solimp[2], solimp[3], solimp[4]);
    if d0 == dw || width <= MIN_VAL {
        return 0.5 * (d0 + dw);
    }
    let x = (pos.abs() / width).min(1.0);
    if x >= 1.0 {
        return dw;
    }
    let y = if power == 1.0 {
        x
    } else if x <= mid {
        x.powf(power) / mid.powf(power - 1.0)
    } else {
        1.0 - (1.0 - x).powf(power) / (1.0 - mid).powf(power - 1.0)
    };
    d0 + y * (dw - d0)
}

/// `solimp` as MuJoCo's `getsolparam` enforces it: d0, d_width and midpoint in [mjMINIMP, mjMAXIMP], width ≥ 0,
/// power ≥ 1.
pub fn clamp_solimp(solimp: &[f64; 5]) -> [f64; 5] {
    [
        solimp[0].clamp(MIN_IMP, MAX_IMP),
        solimp[1].clamp(MIN_IMP, MAX_IMP),
        solimp[2].max(0.0),
        solimp[3].clamp(MIN_IMP, MAX_IMP),
        solimp[4].max(1.0),
    ]
}

/// Stiffness K and damping B of a row's reference acceleration a_ref = −B·vel − K·imp·pos (MuJoCo
/// `mj_makeImpedance`): standard `solref` (timeconst τ > 0, dampratio ζ > 0, τ raised to 2h by `refsafe`)
/// gives K = 1/(d_w² τ² ζ²), B = 2/(d_w τ); direct `solref` (both ≤ 0) gives K = −solref₀/d_w², B = −solref₁/d_w;
/// a mixed-sign `solref` is replaced by the default, as MuJoCo does.
pub fn reference_gains(solref: &[f64; 2], dmax: f64, timestep_s: f64) -> (f64, f64) {
    let mut r = *solref;
    if (r[0] > 0.0) ^ (r[1] > 0.0) {
        r = SOLREF;
    }
    if r[0] > 0.0 {
        r[0] = r[0].max(2.0 * timestep_s);
    }
    let k = if r[0] > 0.0 {
        1.0 / (dmax * dmax * r[0] * r[0] * r[1] * r[1]).max(MIN_VAL)
    } else {
        -r[0] / (dmax * dmax).max(MIN_VAL)
    };
    let b = if r[1] > 0.0 {
        2.0 / (dmax * r[0]).max(MIN_VAL)
    } else {
        -r[1] / dmax.max(MIN_VAL)
    };
    (k, b)
}

fn quat_of(q: &nalgebra::UnitQuaternion<f64>) -> [f64; 4] {
    let q = q.quaternion();
    [q.w, q.i, q.j, q.k]
}

/// A body's world orientation as MuJoCo's `mj_kinematics` composes `xquat`: the parent's, times the body's
/// local quaternion, times each hinge's axis-angle quaternion of (q − q₀) and each ball joint's quaternion (a
/// free joint's quaternion replaces it), normalised at each body. (The sign
/// of a quaternion matters to the weld residual, so it is built the way MuJoCo builds it, not from `xmat`.)
pub fn body_xquat(model: &Model, qpos: &[f64], b: usize) -> [f64; 4] {
    if b == 0 {
        return [1.0, 0.0, 0.0, 0.0];
    }
    let body = &model.bodies[b];
    let mut q = mul_quat(&body_xquat(model, qpos, body.parent), &quat_of(&body.quat_parent));
    for j in body.joints.clone() {
        let jnt = &model.joints[j];
        let a = jnt.qpos_adr;
        match jnt.kind {
            JointKind::Hinge => {
                let half = 0.5 * (qpos[a] - jnt.qpos_ref);
                let (s, c) = half.sin_cos();
                let ax = &jnt.axis_body;
                q = mul_quat(&q, &[c, ax.x * s, ax.y * s, ax.z * s]);
            }
            JointKind::Slide => {}
            JointKind::Ball => q = mul_quat(&q, &[qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]]),
            // the free joint sets the orientation in the world outright
            JointKind::Free => q = [qpos[a + 3], qpos[a + 4], qpos[a + 5], qpos[a + 6]],
        }
    }
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    if n > MIN_VAL {
        [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

/// Position stage: the rows of the active equality constraints (MuJoCo `mj_instantiateEquality`), then one row
/// per violated side of each limited joint and tendon (`mj_instantiateLimit`, `dist < margin`, margin 0).
pub fn instantiate_constraints(model: &Model, data: &mut Data) {
    data.efc.n = 0;
    if !model.equalities.is_empty() {
        // the Jacobians read `data` while the rows are written: borrow the rows out (the placeholder allocates
        // nothing)
        let mut rows = std::mem::replace(&mut data.efc, ConstraintRows::empty());
        instantiate_equality(model, data, &mut rows);
        data.efc = rows;
    }
    let rows = &mut data.efc;
    let nv = model.nv;
    if model.opt.frictionloss_enabled {
        instantiate_friction(model, &data.ten_moment, rows);
    }
    if model.opt.limit_enabled {
        for (j, jnt) in model.joints.iter().enumerate() {
            let Some((lo, hi)) = jnt.range else { continue };
            if jnt.kind == JointKind::Ball {
                ball_limit(j, jnt, hi, &data.qpos, nv, rows);
                continue;
            }
            let q = data.qpos[jnt.qpos_adr];
            for (sign, dist) in [(1.0, q - lo), (-1.0, hi - q)] {
                if dist < 0.0 {
                    let k = rows.push(nv, RowKind::JointLimit(j), dist);
                    rows.joint[k] = j;
                    rows.dof[k] = jnt.dof;
                    rows.sign[k] = sign;
                    rows.jac[k * nv + jnt.dof] = sign;
                }
            }
        }
        for (t, tendon) in model.tendons.iter().enumerate() {
            let Some((lo, hi)) = tendon.range else { continue };
            let len = data.ten_length[t];
            for (sign, dist) in [(1.0, len - lo), (-1.0, hi - len)] {
                if dist < 0.0 {
                    let k = rows.push(nv, RowKind::TendonLimit(t), dist);
                    let moment = &data.ten_moment[t * nv..(t + 1) * nv];
                    for (jr, m) in rows.jac[k * nv..(k + 1) * nv].iter_mut().zip(moment) {
                        *jr = sign * m;
                    }
                }
            }
        }
    }
}

/// The friction-loss rows (MuJoCo `mj_instantiateFriction`): one per DoF with `frictionloss` F > 0 (Jacobian
/// e_dof; every DoF of a ball or free joint gets the joint's F), then one per tendon with F > 0 (Jacobian the
/// tendon's moment row), residual 0, force bounds [−F, F].
fn instantiate_friction(model: &Model, ten_moment: &[f64], rows: &mut ConstraintRows) {
    let nv = model.nv;
    for (j, jnt) in model.joints.iter().enumerate().filter(|(_, j)| j.frictionloss > 0.0) {
        for dof in jnt.dofs() {
            let k = rows.push(nv, RowKind::DofFriction(dof), 0.0);
            rows.joint[k] = j;
            rows.dof[k] = dof;
            rows.sign[k] = 1.0;
            rows.jac[k * nv + dof] = 1.0;
            (rows.lower[k], rows.upper[k]) = (-jnt.frictionloss, jnt.frictionloss);
        }
    }
    for (t, tendon) in model.tendons.iter().enumerate() {
        if tendon.frictionloss > 0.0 {
            let k = rows.push(nv, RowKind::TendonFriction(t), 0.0);
            rows.jac[k * nv..(k + 1) * nv].copy_from_slice(&ten_moment[t * nv..(t + 1) * nv]);
            (rows.lower[k], rows.upper[k]) = (-tendon.frictionloss, tendon.frictionloss);
        }
    }
}

/// A ball joint's limit (MuJoCo `mj_instantiateLimit`): with the joint's rotation written as angle θ ≥ 0 about
/// the unit axis a (`mju_quat2Vel`), one row when θ exceeds the largest range value, distance max − θ, Jacobian
/// −a on the joint's three DoFs (the rate of θ is a · ω).
fn ball_limit(j: usize, jnt: &crate::model::Joint, max_angle: f64, qpos: &[f64], nv: usize, rows: &mut ConstraintRows) {
    let a = jnt.qpos_adr;
    let q = [qpos[a], qpos[a + 1], qpos[a + 2], qpos[a + 3]];
    let rot = super::rnea::quat_to_vel(&q, 1.0);
    let angle = (rot[0] * rot[0] + rot[1] * rot[1] + rot[2] * rot[2]).sqrt();
    let dist = max_angle - angle;
    if dist < 0.0 {
        // angle > max_angle ≥ 0, so the axis is defined
        let k = rows.push(nv, RowKind::JointLimit(j), dist);
        rows.joint[k] = j;
        for (i, r) in rot.iter().enumerate() {
            rows.jac[k * nv + jnt.dof + i] = -r / angle;
        }
    }
}

/// The equality rows (MuJoCo `mj_instantiateEquality`): residuals and Jacobians, body 1 minus body 2.
/// - connect: r = p₁ − p₂ of the two anchors in the world, J = J_p(body1, p₁) − J_p(body2, p₂);
/// - weld: the same translation, then r_rot = torquescale · vec(q̄₂ ⊗ q₁ ⊗ relquat) with its Jacobian
///   ½ torquescale · vec(q̄₂ ⊗ (0, ω-column) ⊗ q₁ ⊗ relquat) per DoF column of J_r(body1) − J_r(body2);
/// - joint / tendon: r = x₁ − x₁₀ − polycoef₀ − Σ_{k≥1} polycoef_k (x₂ − x₂₀)^k, J = J₁ − (dpoly/dx₂) J₂.
///
/// A row set whose Jacobian is all zero (two bodies that nothing moves) is skipped, as MuJoCo does.
fn instantiate_equality(model: &Model, data: &Data, rows: &mut ConstraintRows) {
    let nv = model.nv;
    for (e, eq) in model.equalities.iter().enumerate() {
        if !eq.active {
            continue;
        }
        let first = rows.n;
        match &eq.kind {
            EqualityKind::Connect { .. }
            | EqualityKind::ConnectSites { .. }
            | EqualityKind::Weld { .. }
            | EqualityKind::WeldSites { .. } => {
                let Some((b1, b2, p1, p2)) = equality_anchors(model, data, &eq.kind) else {
                    continue;
                };
                let weld = weld_frames(model, data, &eq.kind);
                let [jp1, jp2] = &mut rows.jacp;
                let [jr1, jr2] = &mut rows.jacr;
                jacobian_point(model, data, b1, &p1, jp1, jr1);
                jacobian_point(model, data, b2, &p2, jp2, jr2);
                let d = p1 - p2;
                for a in 0..3 {
                    let k = rows.push(nv, RowKind::Equality(e), d[a]);
                    for i in 0..nv {
                        rows.jac[k * nv + i] = rows.jacp[0][a * nv + i] - rows.jacp[1][a * nv + i];
                    }
                }
                if let Some((q1, q2, ts)) = weld {
                    let q2_conj = [q2[0], -q2[1], -q2[2], -q2[3]];
                    let err = mul_quat(&q2_conj, &q1);
                    let base = rows.n;
                    for a in 0..3 {
                        rows.push(nv, RowKind::Equality(e), ts * err[a + 1]);
                    }
                    for i in 0..nv {
                        let w = [
                            0.0,
                            rows.jacr[0][i] - rows.jacr[1][i],
                            rows.jacr[0][nv + i] - rows.jacr[1][nv + i],
                            rows.jacr[0][2 * nv + i] - rows.jacr[1][2 * nv + i],
                        ];
                        let col = mul_quat(&mul_quat(&q2_conj, &w), &q1);
                        for a in 0..3 {
                            rows.jac[(base + a) * nv + i] = 0.5 * ts * col[a + 1];
                        }
                    }
                }
            }
            EqualityKind::Joint {
                joint1,
                joint2,
                polycoef,
            } => {
                let j1 = &model.joints[*joint1];
                let x1 = data.qpos[j1.qpos_adr] - j1.qpos_ref;
                let (x2, dof2) = match joint2 {
                    Some(j2) => {
                        let j2 = &model.joints[*j2];
                        (Some(data.qpos[j2.qpos_adr] - j2.qpos_ref), j2.dof)
                    }
                    None => (None, 0),
                };
                let (res, deriv) = polynomial_residual(x1, x2, polycoef);
                let k = rows.push(nv, RowKind::Equality(e), res);
                rows.jac[k * nv + j1.dof] += 1.0;
                if x2.is_some() {
                    rows.jac[k * nv + dof2] -= deriv;
                }
            }
            EqualityKind::Tendon {
                tendon1,
                tendon2,
                polycoef,
            } => {
                let x1 = data.ten_length[*tendon1] - model.tendons[*tendon1].length0;
                let x2 = tendon2.map(|t| data.ten_length[t] - model.tendons[t].length0);
                let (res, deriv) = polynomial_residual(x1, x2, polycoef);
                let k = rows.push(nv, RowKind::Equality(e), res);
                for i in 0..nv {
                    let mut v = data.ten_moment[*tendon1 * nv + i];
                    if let Some(t2) = tendon2 {
                        v -= deriv * data.ten_moment[t2 * nv + i];
                    }
                    rows.jac[k * nv + i] = v;
                }
            }
        }
        if rows.jac[first * nv..rows.n * nv].iter().all(|&x| x == 0.0) {
            rows.n = first;
        }
    }
}

/// The residual x₁ − c₀ − Σ_{k=1..4} c_k x₂^k of a joint or tendon equality and its derivative in x₂ (both
/// coordinates relative to qpos0); with no second object, x₁ − c₀ and derivative 0.
pub fn polynomial_residual(x1: f64, x2: Option<f64>, c: &[f64; 5]) -> (f64, f64) {
    match x2 {
        Some(d) => (
            x1 - c[0] - (c[1] * d + c[2] * d * d + c[3] * d * d * d + c[4] * d * d * d * d),
            c[1] + 2.0 * c[2] * d + 3.0 * c[3] * d * d + 4.0 * c[4] * d * d * d,
        ),
        None => (x1 - c[0], 0.0),
    }
}

/// A connect's or weld's two bodies and anchor points in the world (body or site form); `None` for the other
/// equalities.
fn equality_anchors(
    model: &Model,
    data: &Data,
    kind: &EqualityKind,
) -> Option<(usize, usize, nalgebra::Vector3<f64>, nalgebra::Vector3<f64>)> {
    match kind {
        EqualityKind::Connect {
            body1,
            body2,
            anchor1,
            anchor2,
        }
        | EqualityKind::Weld {
            body1,
            body2,
            anchor1,
            anchor2,
            ..
        } => Some((
            *body1,
            *body2,
            data.xpos[*body1] + data.xmat[*body1] * anchor1,
            data.xpos[*body2] + data.xmat[*body2] * anchor2,
        )),
        EqualityKind::ConnectSites { site1, site2 } | EqualityKind::WeldSites { site1, site2, .. } => Some((
            model.sites[*site1].body,
            model.sites[*site2].body,
            data.site_xpos[*site1],
            data.site_xpos[*site2],
        )),
        EqualityKind::Joint { .. } | EqualityKind::Tendon { .. } => None,
    }
}

/// A weld's two frame orientations in the world, q₁ (body 1's ⊗ relquat, or site 1's) and q₂, built as MuJoCo
/// builds them ([`body_xquat`]), and its torquescale; `None` for the other equalities.
pub(crate) fn weld_frames(model: &Model, data: &Data, kind: &EqualityKind) -> Option<([f64; 4], [f64; 4], f64)> {
    match kind {
        EqualityKind::Weld {
            body1,
            body2,
            relquat,
            torquescale,
            ..
        } => Some((
            mul_quat(&body_xquat(model, &data.qpos, *body1), relquat),
            body_xquat(model, &data.qpos, *body2),
            *torquescale,
        )),
        EqualityKind::WeldSites {
            site1,
            site2,
            torquescale,
        } => {
            let (s1, s2) = (&model.sites[*site1], &model.sites[*site2]);
            Some((
                mul_quat(&body_xquat(model, &data.qpos, s1.body), &quat_of(&s1.quat_body)),
                mul_quat(&body_xquat(model, &data.qpos, s2.body), &quat_of(&s2.quat_body)),
                *torquescale,
            ))
        }
        _ => None,
    }
}

/// The velocity-product term J̇ q̇ of a connect's or weld's rows (MuJoCo 4.0.1 subtracts it from their
/// reference acceleration, so the rows constrain the true acceleration of the residual, J q̈ + J̇ q̇; joint,
/// tendon and limit rows get none). Translation: the difference of the two anchors' classical accelerations at
/// q̈ = 0, a_O + α × p + ω × ṗ. Rotation: the time derivative of ½ ts · vec(q̄₂ ⊗ W ⊗ q₁), W = (0, ω₁ − ω₂), at
/// q̈ = 0: ½ ts · vec(½ q̄₂ (0, −ω₂) W q₁ + q̄₂ (0, α₁ − α₂) q₁ + ½ q̄₂ W (0, ω₁) q₁). Needs the velocity pass of
/// the bias forces (`cvel`, `cacc_vp`).
pub fn equality_jdot_qdot(model: &Model, data: &Data, e: usize) -> [f64; 6] {
    let eq = &model.equalities[e];
    let Some((b1, b2, p1, p2)) = equality_anchors(model, data, &eq.kind) else {
        return [0.0; 6];
    };
    let motion = |b: usize| {
        let o = data.owner[b];
        if data.body_last_dof[b].is_none() {
            (super::spatial::Motion::ZERO, super::spatial::Motion::ZERO)
        } else {
            (data.cvel[o], data.cacc_vp[o])
        }
    };
    let ((v1, a1), (v2, a2)) = (motion(b1), motion(b2));
    let point_acc = |v: &super::spatial::Motion, a: &super::spatial::Motion, p: &nalgebra::Vector3<f64>| {
        a.point_velocity(p) + v.ang.cross(&v.point_velocity(p))
    };
    let lin = point_acc(&v1, &a1, &p1) - point_acc(&v2, &a2, &p2);
    let mut out = [lin.x, lin.y, lin.z, 0.0, 0.0, 0.0];
    let Some((q1, q2, ts)) = weld_frames(model, data, &eq.kind) else {
        return out;
    };
    let q2c = [q2[0], -q2[1], -q2[2], -q2[3]];
    let pure = |v: nalgebra::Vector3<f64>| [0.0, v.x, v.y, v.z];
    let w = pure(v1.ang - v2.ang);
    let t1 = mul_quat(&mul_quat(&mul_quat(&q2c, &pure(-v2.ang)), &w), &q1);
    let t2 = mul_quat(&mul_quat(&q2c, &pure(a1.ang - a2.ang)), &q1);
    let t3 = mul_quat(&mul_quat(&mul_quat(&q2c, &w), &pure(v1.ang)), &q1);
    for a in 0..3 {
        out[3 + a] = 0.5 * ts * (0.5 * t1[a + 1] + t2[a + 1] + 0.5 * t3[a + 1]);
    }
    out
}

/// The approximate inverse inertia of a row that scales its regulariser (MuJoCo `mj_diagApprox`): equality
/// connect rows body_invweight0ᵗʳᵃⁿˢ(b₁) + (b₂), weld rows the same with the rotational weights on rows 3–5,
/// joint rows dof_invweight0 of both joints, tendon rows tendon_invweight0 of both tendons, joint-limit rows
/// the joint's dof_invweight0, tendon-limit rows the tendon's tendon_invweight0.
fn diag_approx(model: &Model, kind: RowKind, row_in_eq: usize) -> f64 {
    match kind {
        // contacts have their own regulariser (super::contact::reference_contact)
        RowKind::Contact(_) => 0.0,
        RowKind::JointLimit(j) => model.dof_invweight0[model.joints[j].dof],
        RowKind::TendonLimit(t) | RowKind::TendonFriction(t) => model.tendons[t].invweight0,
        RowKind::DofFriction(d) => model.dof_invweight0[d],
        RowKind::Equality(e) => {
            let rot = usize::from(row_in_eq > 2);
            let bodies = |b1: usize, b2: usize| model.body_invweight0[b1][rot] + model.body_invweight0[b2][rot];
            match &model.equalities[e].kind {
                EqualityKind::Connect { body1, body2, .. } | EqualityKind::Weld { body1, body2, .. } => {
                    bodies(*body1, *body2)
                }
                EqualityKind::ConnectSites { site1, site2 } | EqualityKind::WeldSites { site1, site2, .. } => {
                    bodies(model.sites[*site1].body, model.sites[*site2].body)
                }
                EqualityKind::Joint { joint1, joint2, .. } => {
                    model.dof_invweight0[model.joints[*joint1].dof]
                        + joint2.map_or(0.0, |j| model.dof_invweight0[model.joints[j].dof])
                }
                EqualityKind::Tendon { tendon1, tendon2, .. } => {
                    model.tendons[*tendon1].invweight0 + tendon2.map_or(0.0, |t| model.tendons[t].invweight0)
                }
            }
        }
    }
}

/// Velocity stage: row velocities J q̇, impedance (of |r| over a connect's or weld's rows, as MuJoCo's
/// `getposdim`), regulariser R = max(mjMINVAL, (1 − d)/d · diagApprox) and reference acceleration
/// a_ref = −B·vel − K·d·pos (MuJoCo's `mj_makeImpedance`, `mj_referenceConstraint`), minus J̇ q̇ on connect and
/// weld rows ([`equality_jdot_qdot`]).
pub fn reference_constraints(model: &Model, data: &mut Data) {
    let nv = model.nv;
    let mut r = 0;
    while r < data.efc.n {
        let rows = &data.efc;
        let kind = rows.kind[r];
        if let RowKind::Contact(c) = kind {
            r += super::contact::reference_contact(model, data, r, c);
            continue;
        }
        let (solref, solimp, dim) = match kind {
            RowKind::Contact(_) => unreachable!("handled above"),
            RowKind::JointLimit(j) => (model.joints[j].solref_limit, model.joints[j].solimp_limit, 1),
            RowKind::TendonLimit(t) => (model.tendons[t].solref_limit, model.tendons[t].solimp_limit, 1),
            RowKind::DofFriction(_) => {
                let jnt = &model.joints[rows.joint[r]];
                (jnt.solref_friction, jnt.solimp_friction, 1)
            }
            RowKind::TendonFriction(t) => (model.tendons[t].solref_friction, model.tendons[t].solimp_friction, 1),
            RowKind::Equality(e) => {
                let eq = &model.equalities[e];
                (eq.solref, eq.solimp, equality_rows(&eq.kind))
            }
        };
        let solimp = clamp_solimp(&solimp);
        let pos = if dim == 1 {
            rows.pos[r]
        } else {
            rows.pos[r..r + dim].iter().map(|p| p * p).sum::<f64>().sqrt()
        };
        let imp = impedance(pos, &solimp);
        let (k, b) = reference_gains(&solref, solimp[1], model.opt.timestep_s);
        let jdot = match kind {
            RowKind::Equality(e) if dim > 1 => equality_jdot_qdot(model, data, e),
            _ => [0.0; 6],
        };
        let rows = &mut data.efc;
        for (i, jd) in jdot.iter().enumerate().take(dim) {
            let row = r + i;
            rows.vel[row] = rows.jac[row * nv..(row + 1) * nv]
                .iter()
                .zip(&data.qvel)
                .map(|(j, v)| j * v)
                .sum();
            rows.imp[row] = imp;
            rows.r[row] = ((1.0 - imp) * diag_approx(model, kind, i) / imp).max(MIN_VAL);
            rows.aref[row] = -b * rows.vel[row] - k * imp * rows.pos[row] - jd;
        }
        r += dim;
    }
}

#[cfg(test)]
mod tests {
    //! The limit forces solve MuJoCo's convex problem: f ≥ 0; on rows with force, f = −D (J q̈ − a_ref); on rows
    //! without, J q̈ − a_ref ≥ 0; and M (q̈ − q̈₀) = Jᵀ f.
    use super::*;
    use crate::dynamics::{forward, testmodel::tree_model};

    #[test]
    fn limit_forces_satisfy_the_optimality_conditions() {
        let model = tree_model();
        let nv = model.nv;
        let mut rng = fastrand::Rng::with_seed(4);
        let mut rows_seen = 0;
        for _ in 0..200 {
            let mut data = Data::new(&model);
            for i in 0..nv {
                // ranges are ±1: push about a quarter of the joints past a limit
                data.qpos[i] = (rng.f64() * 2.0 - 1.0) * 1.3;
                data.qvel[i] = rng.f64() * 4.0 - 2.0;
                data.qfrc_applied[i] = rng.f64() * 20.0 - 10.0;
            }
            forward(&model, &mut data);
            let rows = &data.efc;
            rows_seen += rows.n;
            let mut m = vec![0.0; nv * nv];
            data.mass_matrix(&mut m);
            for r in 0..rows.n {
                let f = rows.force[r];
                let jar = rows.sign[r] * data.qacc[rows.dof[r]] - rows.aref[r];
                assert!(f >= 0.0, "negative force {f}");
                if f > 0.0 {
                    assert!(
                        (f + jar / rows.r[r]).abs() <= 1e-9 * f.max(1.0),
                        "active row: f {f}, −D·jar {}",
                        -jar / rows.r[r]
                    );
                } else {
                    assert!(jar >= -1e-9, "inactive row with J q̈ − a_ref = {jar}");
                }
            }
            for i in 0..nv {
                let lhs: f64 = (0..nv)
                    .map(|j| m[i * nv + j] * (data.qacc[j] - data.qacc_smooth[j]))
                    .sum();
                assert!((lhs - data.qfrc_constraint[i]).abs() < 1e-9, "M(q̈ − q̈₀) ≠ Jᵀf at {i}");
            }
        }
        assert!(rows_seen > 200, "the test should exercise many rows, saw {rows_seen}");
    }

    #[test]
    fn friction_and_limit_forces_satisfy_the_optimality_conditions() {
        // friction loss on every joint (so the rows mix box and sign bounds), limits as above
        let mut model = tree_model();
        for (i, j) in model.joints.iter_mut().enumerate() {
            j.frictionloss = 0.5 + i as f64;
        }
        let nv = model.nv;
        let mut rng = fastrand::Rng::with_seed(7);
        let (mut interior, mut saturated) = (0, 0);
        for _ in 0..300 {
            let mut data = Data::new(&model);
            for i in 0..nv {
                data.qpos[i] = (rng.f64() * 2.0 - 1.0) * 1.3;
                data.qvel[i] = (rng.f64() * 2.0 - 1.0) * 0.05_f64.powf(rng.f64() * 3.0);
                data.qfrc_applied[i] = (rng.f64() * 2.0 - 1.0) * 10.0_f64.powf(rng.f64() * 2.0 - 1.0);
            }
            forward(&model, &mut data);
            let rows = &data.efc;
            assert!(rows.converged);
            for r in 0..rows.n {
                let f = rows.force[r];
                let jar: f64 = rows.jac_row(r).iter().zip(&data.qacc).map(|(j, a)| j * a).sum::<f64>() - rows.aref[r];
                let tol = 1e-9 * f.abs().max(1.0);
                match rows.kind[r] {
                    RowKind::DofFriction(_) => {
                        let fl = rows.upper[r];
                        assert!(f.abs() <= fl * (1.0 + 1e-15), "|f| {f} above the friction loss {fl}");
                        if f.abs() < fl * (1.0 - 1e-12) {
                            interior += 1;
                            assert!(
                                (f + jar / rows.r[r]).abs() <= tol,
                                "interior friction row: f {f}, jar {jar}"
                            );
                        } else {
                            saturated += 1;
                            // saturated: the unclipped force −D·jar lies beyond the bound
                            assert!(
                                -jar / rows.r[r] * f.signum() >= fl - tol,
                                "saturated row: f {f}, jar {jar}"
                            );
                        }
                    }
                    _ => {
                        assert!(f >= 0.0);
                        if f > 0.0 {
                            assert!((f + jar / rows.r[r]).abs() <= tol);
                        } else {
                            assert!(jar >= -1e-9);
                        }
                    }
                }
            }
        }
        assert!(
            interior > 50 && saturated > 50,
            "both friction regimes exercised: {interior}, {saturated}"
        );
    }

    #[test]
    fn impedance_follows_the_solimp_sigmoid() {
        // at the surface d0, past the width dwidth, at the midpoint half-way, monotone in between
        assert!((impedance(0.0, &SOLIMP) - 0.9).abs() < 1e-15);
        assert!((impedance(-0.002, &SOLIMP) - 0.95).abs() < 1e-15);
        assert!((impedance(-0.0005, &SOLIMP) - 0.925).abs() < 1e-15);
        let mut last = 0.0;
        for k in 0..=100 {
            let d = impedance(-0.001 * k as f64 / 100.0, &SOLIMP);
            assert!(d >= last);
            last = d;
        }
    }
}
