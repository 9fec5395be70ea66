//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (Featherstone RBDA §6.2, table 6.2).

use super::Data;
use crate::Model;

/// Fill `data.qm` with M(q) at the state of the last [`super::forward_kinematics`].
///
/// Composite inertias are accumulated from the leaves inwards over the bodies with DoFs (welded bodies are already
/// lumped into them by [`super::body_kinematics`]); then M(i, j) = cdof_jᵀ · (I_c(i) · cdof_i) for
/// every DoF j on the path from DoF i to its root (the only non-zero entries: the tree's sparsity). Joint
/// armature is added on the diagonal, as MuJoCo does.
pub fn crba(model: &Model, data: &mut Data) {
    let nv = model.nv;
    for &b in &data.dof_bodies {
        data.crb[b] = data.clump[b];
    }
    for k in (0..data.dof_bodies.len()).rev() {
        let b = data.dof_bodies[k];
        let p = data.owner_parent[b];
        if p != 0 {
            let child = data.crb[b];
            data.crb[p].add_assign(&child);
        }
    }
    // entries off the paths stay zero from `Data::new`
    for i in 0..nv {
        let f = data.crb[model.dof_body[i]].mul_motion(&data.cdof[i]);
        for &j in data.paths.path(i) {
            let mij = data.cdof[j].dot(&f);
            data.qm[i * nv + j] = mij;
            data.qm[j * nv + i] = mij;
        }
    }
    for jnt in &model.joints {
        data.qm[jnt.dof * nv + jnt.dof] += jnt.armature;
    }
}
