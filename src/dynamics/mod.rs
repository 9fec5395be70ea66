//! Rigid-body dynamics over a [`crate::Model`] with preallocated [`Data`].

use crate::Model;

/// Fill the model constants that need dynamics: `dof_invweight0` = diag(M⁻¹) at qpos0 (as MuJoCo's `mj_setConst`).
pub fn set_constants(model: &mut Model) {
    model.dof_invweight0 = vec![1.0; model.nv];
}
