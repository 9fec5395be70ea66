//! Recursive Newton-Euler Algorithm: inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (Featherstone RBDA §5.3,
//! table 5.1, in ground coordinates), and the bias forces MuJoCo calls `qfrc_bias` = RNEA(q, q̇, 0).

use super::Data;
use super::spatial::{Force, Motion};
use crate::Model;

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
            let d = model.joints[j].dof;
            let qd = data.qvel[d];
            let cdof_dot = v.cross_motion(&data.cdof[d]);
            data.cdof_dot[d] = cdof_dot;
            v = v.add(&data.cdof[d].scale(qd));
            a = a.add(&cdof_dot.scale(qd));
        }
        data.cvel[b] = v;
        data.cacc_vp[b] = a;
        let mut a_total = a.add(&gravity);
        if let Some(qacc) = qacc {
            // the imposed accelerations of the chain up to this body: Σ cdof q̈ over its DoFs and its ancestors'
            let mut imposed = data.rnea_acc[p];
            for j in body.joints.clone() {
                let d = model.joints[j].dof;
                imposed = imposed.add(&data.cdof[d].scale(qacc[d]));
            }
            data.rnea_acc[b] = imposed;
            a_total = a_total.add(&imposed);
        }
        let inertia = &data.cinert[b];
        let momentum = inertia.mul_motion(&v);
        let mut f = inertia.mul_motion(&a_total);
        f.add_assign(&v.cross_force(&momentum));
        data.rnea_frc[b] = f;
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
            tau[jnt.dof] += jnt.armature * qacc[jnt.dof];
        }
    }
}

/// Bias forces `qfrc_bias` = C(q, q̇) q̇ + g(q): RNEA with q̈ = 0.
pub fn bias_forces(model: &Model, data: &mut Data) {
    let mut tau = std::mem::take(&mut data.qfrc_bias);
    rnea(model, data, None, &mut tau);
    data.qfrc_bias = tau;
}

/// Passive joint forces `qfrc_passive`: springs −k (q − q_spring) and dampers −b q̇.
pub fn passive_forces(model: &Model, data: &mut Data) {
    for jnt in &model.joints {
        let (q, qd) = (data.qpos[jnt.qpos_adr], data.qvel[jnt.dof]);
        data.qfrc_passive[jnt.dof] = -jnt.stiffness * (q - jnt.springref) - jnt.damping * qd;
    }
}
