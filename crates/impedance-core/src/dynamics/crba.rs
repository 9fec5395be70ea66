//! Composite Rigid Body Algorithm: the joint-space mass matrix M(q) (Featherstone RBDA §6.2, table 6.2).

use super::Data;
use crate::Model;

/// Fill `data.qm` with M(q) at the state of the last [`super::forward_kinematics`], packed along the DoF paths
/// (row i holds M(i, `path(i)[m]`); [`Data::mass_matrix`] expands it).
///
/// Composite inertias are accumulated from the leaves inwards over the bodies with DoFs (welded bodies are already
/// lumped into them by [`super::body_kinematics`]); then M(i, j) = cdof_jᵀ · (I_c(i) · cdof_i) for
/// every DoF j on the path from DoF i to its root (the only non-zero entries: the tree's sparsity). Joint
/// armature is added on the diagonal, as MuJoCo does.
pub fn crba(model: &Model, data: &mut Data) {
    for &b in &data.dof_bodies {
        data.crb[b] = data.cinert[b];
    }
    for k in (0..data.dof_bodies.len()).rev() {
        let b = data.dof_bodies[k];
        let p = data.owner_parent[b];
        if p != 0 {
            let child = data.crb[b];
            data.crb[p].add_assign(&child);
        }
    }
    for i in 0..model.nv {
        let f = data.crb[model.dof_body[i]].mul_motion(&data.cdof[i]);
        let row = &mut data.qm[data.paths.row(i)];
        for (m, &j) in row.iter_mut().zip(data.paths.path(i)) {
            *m = data.cdof[j].dot(&f);
        }
    }
    for jnt in &model.joints {
        for d in jnt.dofs() {
            data.qm[data.paths.row(d).start] += jnt.armature;
        }
    }
}
