//! Time integration (MuJoCo's `mj_Euler`, `mj_RungeKutta`).

use super::Data;
use super::factor::{factor_ltdl, solve_ltdl};
use super::forward::forward;
use crate::Model;

/// Semi-implicit Euler: q̇ ← q̇ + h q̈, q ← q + h q̇ (the new velocity). When joints have damping, the q̈ used is
/// recomputed with the damping implicit, (M + h B) q̈ = qfrc_smooth + qfrc_constraint, factored into its own
/// buffer `qh` as MuJoCo does (`data.qacc` and the factor of M stay as the forward dynamics left them).
pub fn euler(model: &Model, data: &mut Data) {
    let h = model.opt.timestep_s;
    let qacc = if data.has_damping {
        for (s, b) in data.scratch[1].iter_mut().zip(&data.dof_damping) {
            *s = h * b;
        }
        factor_ltdl(&data.paths, &data.qm, Some(&data.scratch[1]), &mut data.qh);
        for i in 0..model.nv {
            data.scratch[0][i] = data.qfrc_smooth[i] + data.qfrc_constraint[i];
        }
        solve_ltdl(&data.paths, &data.qh, &mut data.scratch[0]);
        &data.scratch[0]
    } else {
        &data.qacc
    };
    for (v, a) in data.qvel.iter_mut().zip(qacc) {
        *v += h * a;
    }
    integrate_pos(model, &mut data.qpos, &data.qvel, h);
    data.time += h;
}

/// MuJoCo's `implicitfast` (`mj_implicit` in `engine_forward.c`, docs "Numerical integration"): the velocity
/// update implicit in the velocity derivative D = ∂(qfrc_passive + qfrc_actuator)/∂q̇ without the Coriolis
/// terms, (M − h D) q̈ = qfrc_smooth + qfrc_constraint, then q̇ ← q̇ + h q̈, q ← q + h q̇. With joint
/// transmissions D is diagonal ([`super::actuation::damping_derivative`]), so M − h D is factored along the tree
/// into `qh` like Euler's damped matrix; `data.qacc` keeps the explicit acceleration, as in MuJoCo.
pub fn implicit_fast(model: &Model, data: &mut Data) {
    let h = model.opt.timestep_s;
    let mut diag = std::mem::take(&mut data.scratch[1]);
    super::actuation::damping_derivative(model, data, &mut diag);
    for s in diag.iter_mut() {
        *s *= h;
    }
    factor_ltdl(&data.paths, &data.qm, Some(&diag), &mut data.qh);
    data.scratch[1] = diag;
    for i in 0..model.nv {
        data.scratch[0][i] = data.qfrc_smooth[i] + data.qfrc_constraint[i];
    }
    solve_ltdl(&data.paths, &data.qh, &mut data.scratch[0]);
    for (v, a) in data.qvel.iter_mut().zip(&data.scratch[0]) {
        *v += h * a;
    }
    integrate_pos(model, &mut data.qpos, &data.qvel, h);
    data.time += h;
}

/// q ← q + h q̇ for hinge and slide joints.
fn integrate_pos(model: &Model, qpos: &mut [f64], qvel: &[f64], h: f64) {
    for jnt in &model.joints {
        qpos[jnt.qpos_adr] += h * qvel[jnt.dof];
    }
}

/// Buffers of the Runge-Kutta stages.
#[derive(Debug, Clone)]
pub struct Rk4Scratch {
    qpos0: Vec<f64>,
    qvel0: Vec<f64>,
    k_qvel: [Vec<f64>; 4],
    k_qacc: [Vec<f64>; 4],
}

impl Rk4Scratch {
    pub fn new(nq: usize, nv: usize) -> Self {
        let z = || vec![0.0; nv];
        Self {
            qpos0: vec![0.0; nq],
            qvel0: z(),
            k_qvel: [z(), z(), z(), z()],
            k_qacc: [z(), z(), z(), z()],
        }
    }
}

/// Classic 4th-order Runge-Kutta on (q, q̇) with the controls held; the first stage reuses the accelerations of
/// the forward dynamics already computed at the start of the step.
pub fn rk4(model: &Model, data: &mut Data) {
    const A: [[f64; 3]; 3] = [[0.5, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0]];
    const B: [f64; 4] = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
    const C: [f64; 3] = [0.5, 0.5, 1.0];
    let h = model.opt.timestep_s;
    let t0 = data.time;
    let mut s = std::mem::replace(&mut data.rk4, Rk4Scratch::new(0, 0));
    s.qpos0.copy_from_slice(&data.qpos);
    s.qvel0.copy_from_slice(&data.qvel);
    s.k_qvel[0].copy_from_slice(&data.qvel);
    s.k_qacc[0].copy_from_slice(&data.qacc);
    for stage in 1..4 {
        for i in 0..model.nv {
            let (mut dv, mut dq) = (0.0, 0.0);
            for (j, a) in A[stage - 1].iter().enumerate().take(stage) {
                dv += a * s.k_qacc[j][i];
                dq += a * s.k_qvel[j][i];
            }
            data.qvel[i] = s.qvel0[i] + h * dv;
            data.scratch[0][i] = dq;
        }
        data.qpos.copy_from_slice(&s.qpos0);
        integrate_pos(model, &mut data.qpos, &data.scratch[0], h);
        data.time = t0 + C[stage - 1] * h;
        forward(model, data);
        s.k_qvel[stage].copy_from_slice(&data.qvel);
        s.k_qacc[stage].copy_from_slice(&data.qacc);
    }
    for i in 0..model.nv {
        let (mut dv, mut dq) = (0.0, 0.0);
        for (k, b) in B.iter().enumerate() {
            dv += b * s.k_qacc[k][i];
            dq += b * s.k_qvel[k][i];
        }
        data.qvel[i] = s.qvel0[i] + h * dv;
        data.qacc[i] = dv;
        data.scratch[0][i] = dq;
    }
    data.qpos.copy_from_slice(&s.qpos0);
    integrate_pos(model, &mut data.qpos, &data.scratch[0], h);
    data.time = t0 + h;
    data.rk4 = s;
}
