//! Tendons (MuJoCo `engine_core_smooth.c` `mj_tendon`, `engine_passive.c` `mj_passive`): a fixed tendon's
//! length is L = Σ coef_j q_j, its moment arms ∂L/∂q̇ are the constant coefs on the joints' DoFs; a spatial
//! tendon through sites s₀ … s_n (no wrapping) has L = Σ |p_{i+1} − p_i| and moment arms
//! Σ u_iᵀ (J(s_{i+1}) − J(s_i)), u_i the unit vector from p_i to p_{i+1}. Its velocity is L̇ = J q̇; its
//! spring-damper pulls with f = k·(deadband violation) − b·L̇ through Jᵀ f.

use super::Data;
use crate::Model;

/// Length of fixed tendon `t` at `qpos` (MuJoCo `mj_tendon`, fixed tendon: Σ coef·qpos; 0 for a spatial tendon,
/// whose length needs the kinematics: [`tendon_kinematics`]).
pub fn tendon_length(model: &Model, t: usize, qpos: &[f64]) -> f64 {
    model.tendons[t]
        .joints
        .iter()
        .map(|tj| tj.coef * qpos[model.joints[tj.joint].qpos_adr])
        .sum()
}

/// Position stage: `ten_length` and the dense moment-arm rows `ten_moment` (ntendon × nv, MuJoCo's `ten_J`).
/// A fixed tendon's moment arms are its coefs; they are rewritten each step (cheap) so that the rows stay
/// what MuJoCo's `ten_J` holds even if a caller scribbles on them.
pub fn tendon_kinematics(model: &Model, data: &mut Data) {
    let nv = model.nv;
    for (t, tendon) in model.tendons.iter().enumerate() {
        if !tendon.sites.is_empty() {
            spatial_tendon(model, data, t);
            continue;
        }
        let row = &mut data.ten_moment[t * nv..(t + 1) * nv];
        row.fill(0.0);
        for tj in &tendon.joints {
            row[model.joints[tj.joint].dof] += tj.coef;
        }
        data.ten_length[t] = tendon_length(model, t, &data.qpos);
    }
}

/// A spatial tendon's length and moment arms from its sites' world positions and Jacobians (MuJoCo `mj_tendon`,
/// site-to-site segments). A segment of zero length adds to neither (MuJoCo skips its direction below mjMINVAL).
fn spatial_tendon(model: &Model, data: &mut Data, t: usize) {
    let nv = model.nv;
    let [mut ja, mut jb, mut jr] = std::mem::take(&mut data.tendon_jac);
    let sites = &model.tendons[t].sites;
    let mut length = 0.0;
    data.ten_moment[t * nv..(t + 1) * nv].fill(0.0);
    for w in sites.windows(2) {
        let (pa, pb) = (data.site_xpos[w[0]], data.site_xpos[w[1]]);
        let d = pb - pa;
        let len = d.norm();
        length += len;
        if len < 1e-15 {
            continue;
        }
        let u = d / len;
        super::jacobian_site(model, data, w[0], &mut ja, &mut jr);
        super::jacobian_site(model, data, w[1], &mut jb, &mut jr);
        let row = &mut data.ten_moment[t * nv..(t + 1) * nv];
        for (i, r) in row.iter_mut().enumerate() {
            for k in 0..3 {
                *r += u[k] * (jb[k * nv + i] - ja[k * nv + i]);
            }
        }
    }
    data.ten_length[t] = length;
    data.tendon_jac = [ja, jb, jr];
}

/// Velocity stage: `ten_velocity` = J q̇ (MuJoCo `mj_fwdVelocity`: ten_velocity = ten_J · qvel).
pub fn tendon_velocities(model: &Model, data: &mut Data) {
    let nv = model.nv;
    for t in 0..model.tendons.len() {
        let row = &data.ten_moment[t * nv..(t + 1) * nv];
        data.ten_velocity[t] = row.iter().zip(&data.qvel).map(|(j, v)| j * v).sum();
    }
}

/// The scalar tendon force of the spring-damper (MuJoCo `mj_passive`, tendon part): the spring pulls back to
/// the deadband `[lower, upper]` = `springlength`, f = k (upper − L) above it, k (lower − L) below it, 0 inside;
/// the damper adds −b L̇.
pub fn tendon_passive_force(stiffness: f64, damping: f64, springlength: (f64, f64), length: f64, velocity: f64) -> f64 {
    let (lower, upper) = springlength;
    let spring = if length > upper {
        stiffness * (upper - length)
    } else if length < lower {
        stiffness * (lower - length)
    } else {
        0.0
    };
    spring - damping * velocity
}

/// Add every tendon's passive force to `qfrc_passive` through its moment arms (after the joint part).
pub fn tendon_passive_forces(model: &Model, data: &mut Data) {
    let nv = model.nv;
    for (t, tendon) in model.tendons.iter().enumerate() {
        if tendon.stiffness == 0.0 && tendon.damping == 0.0 {
            continue;
        }
        let f = tendon_passive_force(
            tendon.stiffness,
            tendon.damping,
            tendon.springlength,
            data.ten_length[t],
            data.ten_velocity[t],
        );
        let row = &data.ten_moment[t * nv..(t + 1) * nv];
        for (q, j) in data.qfrc_passive.iter_mut().zip(row) {
            *q += j * f;
        }
    }
}
