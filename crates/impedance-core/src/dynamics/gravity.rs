//! Generalised gravity forces g(q): the gravity part of `qfrc_bias`, the inverse dynamics at q̇ = 0, q̈ = 0
//! (Featherstone, *Rigid Body Dynamics Algorithms*, §5.3 with a = −g as the world's acceleration), for a
//! controller that compensates gravity exactly (`control::TermKind::Gravity`).

use super::Data;
use super::spatial::{Force, Motion};
use crate::Model;

/// g(q) at the current kinematics (`cinert`, `cdof` of `step1`) into `out` (nv): each moving body's spatial
/// gravity force I_b a_g with a_g = (0, −gravity), summed over its subtree and projected on each DoF,
/// g_i = cdof_iᵀ f_body(i). `scratch` holds one force per body. Zero when the model has no gravity.
pub fn gravity_forces(model: &Model, data: &Data, scratch: &mut [Force], out: &mut [f64]) {
    let a_gravity = Motion::new(nalgebra::Vector3::zeros(), -model.opt.gravity_m_per_s2);
    for &b in &data.dof_bodies {
        scratch[b] = data.cinert[b].mul_motion(&a_gravity);
    }
    for &b in data.dof_bodies.iter().rev() {
        let p = data.owner_parent[b];
        if p != 0 {
            let child = scratch[b];
            scratch[p].add_assign(&child);
        }
    }
    for (i, g) in out.iter_mut().enumerate().take(model.nv) {
        *g = data.cdof[i].dot(&scratch[model.dof_body[i]]);
    }
}
