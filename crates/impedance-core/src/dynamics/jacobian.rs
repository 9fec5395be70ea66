//! World-frame Jacobians of points on bodies (MuJoCo's `mj_jac`, `mj_jacSite`, `mj_jacBody`) and the
//! velocity-product term J̇q̇ of a site (needed by operational space control).

use super::Data;
use crate::Model;
use nalgebra::Vector3;

/// Jacobian of the world point `point` rigidly attached to `body`: `jacp` (3×nv row-major) maps q̇ to the
/// point's linear velocity, `jacr` (3×nv) to the body's angular velocity. Column i = (ω_i × p + v_O,i, ω_i)
/// for each DoF i on the body's path to the root, zero elsewhere.
pub fn jacobian_point(
    model: &Model,
    data: &Data,
    body: usize,
    point: &Vector3<f64>,
    jacp: &mut [f64],
    jacr: &mut [f64],
) {
    let nv = model.nv;
    crate::model::work::tick(6 * nv);
    jacp[..3 * nv].fill(0.0);
    jacr[..3 * nv].fill(0.0);
    let Some(last) = data.body_last_dof[body] else { return };
    for &i in data.paths.path(last) {
        let c = &data.cdof[i];
        let lin = c.point_velocity(point);
        for r in 0..3 {
            jacp[r * nv + i] = lin[r];
            jacr[r * nv + i] = c.ang[r];
        }
    }
}

/// Site Jacobian (`mj_jacSite`).
pub fn jacobian_site(model: &Model, data: &Data, site: usize, jacp: &mut [f64], jacr: &mut [f64]) {
    jacobian_point(model, data, model.sites[site].body, &data.site_xpos[site], jacp, jacr);
}

/// Body-frame-origin Jacobian (`mj_jacBody`).
pub fn jacobian_body(model: &Model, data: &Data, body: usize, jacp: &mut [f64], jacr: &mut [f64]) {
    jacobian_point(model, data, body, &data.xpos[body], jacp, jacr);
}

/// J̇q̇ of a site: its classical linear and angular acceleration when q̈ = 0, p̈ = a_O + α × p + ω × ṗ
/// (needs [`super::rnea`]'s velocity pass at the current state, i.e. after `step1`).
pub fn site_jacdot_qdot(model: &Model, data: &Data, site: usize) -> (Vector3<f64>, Vector3<f64>) {
    let b = data.owner[model.sites[site].body];
    let p = &data.site_xpos[site];
    let (v, a) = (&data.cvel[b], &data.cacc_vp[b]);
    let p_dot = v.point_velocity(p);
    (a.point_velocity(p) + v.ang.cross(&p_dot), a.ang)
}
