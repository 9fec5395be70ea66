//! Recursive Newton-Euler Algorithm: inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (Featherstone RBDA §5.3,
//! table 5.1, in ground coordinates), and the bias forces MuJoCo calls `qfrc_bias` = RNEA(q, q̇, 0).

use super::Data;
use super::spatial::{Force, Motion};
use crate::Model;
use crate::model::{Joint, JointKind};

/// Inverse dynamics at the current kinematics and `data.qvel`: writes M q̈ + C q̇ + g into `tau` (length nv),
/// joint armature included (MuJoCo's `mj_rne` leaves it out; its M has it, and so does ours).
///
/// Visits only bodies with DoFs, each carrying the bodies welded to it (`cinert`). Also stores, as by-products of
/// the velocity pass, their spatial velocity (`cvel`), each DoF's `cdof_dot` and their velocity-product
/// acceleration without gravity (`cacc_vp`); a welded body moves as its `owner`.
pub fn rnea(model: &Model, data: &mut Data, qacc: Option<&[f64]>, tau: &mut [f64]) {
    // outward pass: velocities and accelerations; gravity enters as an upward acceleration of the world
    let gravity = Motion::new(nalgebra::Vector3::zeros(), -model.opt.gravity_m_per_s2);
    data.cvel[0] = Motion::ZERO;
    data.cacc_vp[0] = Motion::ZERO;
    data.rnea_acc[0] = Motion::ZERO;
    for k in 0..data.dof_bodies.len() {
        let b = data.dof_bodies[k];
        let body = &model.bodies[b];
        let p = data.owner_parent[b];
        let mut v = data.cvel[p];
        let mut a = data.cacc_vp[p];
        for j in body.joints.clone() {
            velocity_of_joint(
                &model.joints[j],
                &data.qvel,
                &data.cdof,
                &mut data.cdof_dot,
                &mut v,
                &mut a,
            );
        }
        data.cvel[b] = v;
        data.cacc_vp[b] = a;
        let mut a_total = a.add(&gravity);
        if let Some(qacc) = qacc {
            // the imposed accelerations of the chain up to this body: Σ cdof q̈ over its DoFs and its ancestors'
            let mut imposed = data.rnea_acc[p];
            for j in body.joints.clone() {
                for d in model.joints[j].dofs() {
                    imposed = imposed.add(&data.cdof[d].scale(qacc[d]));
                }
            }
            data.rnea_acc[b] = imposed;
            a_total = a_total.add(&imposed);
        }
        data.rnea_frc[b] = body_force(&data.cinert[b], &v, &a_total);
    }
    // inward pass: accumulate subtree forces, project on each DoF
    for k in (0..data.dof_bodies.len()).rev() {
        let b = data.dof_bodies[k];
        let p = data.owner_parent[b];
        if p != 0 {
            let child: Force = data.rnea_frc[b];
            data.rnea_frc[p].add_assign(&child);
        }
    }
    for (i, t) in tau.iter_mut().enumerate().take(model.nv) {
        *t = data.cdof[i].dot(&data.rnea_frc[model.dof_body[i]]);
    }
    // rotor inertia of the joints (armature), which M carries on its diagonal
    if let Some(qacc) = qacc {
        for jnt in &model.joints {
            for d in jnt.dofs() {
                tau[d] += jnt.armature * qacc[d];
            }
        }
    }
}

/// Net force on a body of spatial inertia `inertia` moving with velocity `v` and acceleration `a` (gravity
/// included): f = I a + v ×* (I v) (RBDA eq. 5.9; MuJoCo `mj_rne`'s `cfrc_body`). A body at rest skips the
/// velocity product and one with no acceleration either carries no force: those terms are exactly zero, so a
/// robot holding still (with gravity off, as Baxter's model) costs only the test.
#[inline]
fn body_force(inertia: &super::spatial::Inertia, v: &Motion, a: &Motion) -> Force {
    if *v == Motion::ZERO {
        if *a == Motion::ZERO {
            return Force::ZERO;
        }
        return inertia.mul_motion(a);
    }
    let momentum = inertia.mul_motion(v);
    let mut f = inertia.mul_motion(a);
    f.add_assign(&v.cross_force(&momentum));
    f
}

/// One joint's part of the velocity pass: each DoF's `cdof_dot` = v ×ₘ cdof, then v += Σ cdof q̇ and the
/// velocity-product acceleration a += Σ cdof_dot q̇ (MuJoCo `mj_comVel`). A ball joint's three `cdof_dot` use the
/// velocity before its own rotation, a free joint's translations have none (their axes are the world's) and its
/// rotations use the velocity after the translation, as MuJoCo computes them.
#[inline]
fn velocity_of_joint(
    jnt: &Joint,
    qvel: &[f64],
    cdof: &[Motion],
    cdof_dot: &mut [Motion],
    v: &mut Motion,
    a: &mut Motion,
) {
    let d = jnt.dof;
    let rot = match jnt.kind {
        JointKind::Hinge | JointKind::Slide => {
            let (qd, cdof) = (qvel[d], cdof[d]);
            // at rest (v = 0, q̇ = 0) every term below is zero
            if qd == 0.0 && *v == Motion::ZERO {
                cdof_dot[d] = Motion::ZERO;
                return;
            }
            let dot = v.cross_motion(&cdof);
            cdof_dot[d] = dot;
            *v = v.add(&cdof.scale(qd));
            *a = a.add(&dot.scale(qd));
            return;
        }
        JointKind::Ball => d,
        JointKind::Free => {
            for k in d..d + 3 {
                cdof_dot[k] = Motion::ZERO;
                *v = v.add(&cdof[k].scale(qvel[k]));
            }
            d + 3
        }
    };
    for k in rot..rot + 3 {
        cdof_dot[k] = v.cross_motion(&cdof[k]);
    }
    for k in rot..rot + 3 {
        *v = v.add(&cdof[k].scale(qvel[k]));
        *a = a.add(&cdof_dot[k].scale(qvel[k]));
    }
}

/// Bias forces `qfrc_bias` = C(q, q̇) q̇ + g(q): RNEA with q̈ = 0.
pub fn bias_forces(model: &Model, data: &mut Data) {
    let mut tau = std::mem::take(&mut data.qfrc_bias);
    rnea(model, data, None, &mut tau);
    data.qfrc_bias = tau;
}

/// Passive joint forces `qfrc_passive`: springs −k (q − q_spring) and dampers −b q̇ (MuJoCo `engine_passive.c`
/// `mj_springdamper`). A ball joint's spring pulls its quaternion towards `qpos_spring` with the torque
/// −k · subQuat(q, q_spring) (the rotation vector from the reference to q, in the body's frame); a free joint's
/// translational spring pulls its position, its rotational spring as a ball's.
pub fn passive_forces(model: &Model, data: &mut Data) {
    for jnt in &model.joints {
        let (a, d) = (jnt.qpos_adr, jnt.dof);
        let k = jnt.stiffness;
        match jnt.kind {
            JointKind::Hinge | JointKind::Slide => {
                data.qfrc_passive[d] = -k * (data.qpos[a] - jnt.springref);
            }
            JointKind::Ball | JointKind::Free => {
                let (qa, da) = if jnt.kind == JointKind::Free {
                    let body = &model.bodies[jnt.body];
                    for i in 0..3 {
                        data.qfrc_passive[d + i] = -k * (data.qpos[a + i] - body.pos_parent[i]);
                    }
                    (a + 3, d + 3)
                } else {
                    (a, d)
                };
                let reference = match jnt.kind {
                    JointKind::Free => *model.bodies[jnt.body].quat_parent.quaternion(),
                    _ => nalgebra::Quaternion::identity(),
                };
                let q = &data.qpos[qa..qa + 4];
                let rot = sub_quat(
                    &[q[0], q[1], q[2], q[3]],
                    &[reference.w, reference.i, reference.j, reference.k],
                );
                for (f, r) in data.qfrc_passive[da..da + 3].iter_mut().zip(rot) {
                    *f = -k * r;
                }
            }
        }
        for i in jnt.dofs() {
            data.qfrc_passive[i] -= jnt.damping * data.qvel[i];
        }
    }
}

/// The rotation vector (axis × angle, angle in (−π, π]) that turns `qb` into `qa` in `qb`'s frame:
/// log(qb⁻¹ qa) (MuJoCo's `mju_subQuat`, via `mju_quat2Vel` with dt = 1).
pub fn sub_quat(qa: &[f64; 4], qb: &[f64; 4]) -> [f64; 3] {
    // qb⁻¹ = conjugate of a unit quaternion
    let dif = super::spatial::mul_quat(&[qb[0], -qb[1], -qb[2], -qb[3]], qa);
    quat_to_vel(&dif, 1.0)
}

/// Angular velocity that rotates by the unit quaternion `q` in time `dt` (MuJoCo's `mju_quat2Vel`): the axis of
/// q times its angle (wrapped into (−π, π]) over dt.
pub fn quat_to_vel(q: &[f64; 4], dt: f64) -> [f64; 3] {
    let axis = [q[1], q[2], q[3]];
    let sin_half = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    if sin_half < 1e-15 {
        return [0.0; 3];
    }
    let mut angle = 2.0 * sin_half.atan2(q[0]);
    if angle > std::f64::consts::PI {
        angle -= 2.0 * std::f64::consts::PI;
    }
    let s = angle / dt / sin_half;
    [axis[0] * s, axis[1] * s, axis[2] * s]
}
