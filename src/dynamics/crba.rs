//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (Featherstone RBDA §6.2, table 6.2).

use super::Data;
use crate::Model;

/// Fill `data.qm` with M(q) at the state of the last [`super::forward_kinematics`].
///
/// Composite inertias are accumulated from the leaves inwards; then M(i, j) = cdof_jᵀ · (I_c(i) · cdof_i) for
/// every DoF j on the path from DoF i to its root (the only non-zero entries: the tree's sparsity). Joint
/// armature is added on the diagonal, as MuJoCo does.
pub fn crba(model: &Model, data: &mut Data) {
    let nv = model.nv;
    for &b in &data.moving {
        data.crb[b] = data.cinert[b];
    }
    for k in (0..data.moving.len()).rev() {
        let b = data.moving[k];
        let p = model.bodies[b].parent;
        if data.body_last_dof[p].is_some() {
            let child = data.crb[b];
            data.crb[p].add_assign(&child);
        }
    }
    data.qm.fill(0.0);
    for i in 0..nv {
        let f = data.crb[model.dof_body[i]].mul_motion(&data.cdof[i]);
        let mut j = Some(i);
        while let Some(jj) = j {
            let mij = data.cdof[jj].dot(&f);
            data.qm[i * nv + jj] = mij;
            data.qm[jj * nv + i] = mij;
            j = model.dof_parent[jj];
        }
    }
    for jnt in &model.joints {
        data.qm[jnt.dof * nv + jnt.dof] += jnt.armature;
    }
}
