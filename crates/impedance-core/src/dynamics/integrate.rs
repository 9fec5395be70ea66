//! Time integration (MuJoCo's `mj_Euler`, `mj_RungeKutta`).

use super::Data;
use super::factor::{factor_ltdl, factor_ltdl_in_place, solve_ltdl};
use super::forward::forward_skip_sensors;
use crate::Model;
use crate::model::JointKind;
use nalgebra::Vector3;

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
///
/// Tendon dampers and tendon actuators add c Jᵀ J within M's pattern
/// ([`super::actuation::add_tendon_damping_derivative`]). A standalone free body (no children) keeps M in the
/// global factor and gets its own 6×6 solve with the gyroscopic derivative ([`free_body_acceleration`]), as
/// MuJoCo 4's `mj_implicitSkip` with `mjd_freeMhat`. Fluid drag adds its symmetric Jᵀ C J per body
/// ([`super::fluid::fluid_damping_derivative`], MuJoCo `mjd_passive_vel`), within M's pattern as well.
pub fn implicit_fast(model: &Model, data: &mut Data) {
    let h = model.opt.timestep_s;
    let mut diag = std::mem::take(&mut data.scratch[1]);
    super::actuation::damping_derivative(model, data, &mut diag);
    data.qh.copy_from_slice(&data.qm);
    for (i, d) in diag.iter().enumerate() {
        data.qh[data.paths.row(i).start] += h * d;
    }
    let mut qh = std::mem::take(&mut data.qh);
    super::actuation::add_tendon_damping_derivative(model, data, h, &mut qh);
    super::fluid::fluid_damping_derivative(model, data, None, |i, n, _, c| {
        qh[data.paths.row(i).start + n] += h * c;
    });
    data.qh = qh;
    for &j in &data.standalone_free {
        for i in model.joints[j].dofs() {
            let row = data.paths.row(i);
            data.qh[row.clone()].copy_from_slice(&data.qm[row]);
        }
    }
    factor_ltdl_in_place(&data.paths, &mut data.qh);
    for i in 0..model.nv {
        data.scratch[0][i] = data.qfrc_smooth[i] + data.qfrc_constraint[i];
    }
    solve_ltdl(&data.paths, &data.qh, &mut data.scratch[0]);
    for k in 0..data.standalone_free.len() {
        let j = data.standalone_free[k];
        if let Some(acc) = free_body_acceleration(model, data, j, &diag, h) {
            let d = model.joints[j].dof;
            data.scratch[0][d..d + 6].copy_from_slice(acc.as_slice());
        }
    }
    data.scratch[1] = diag;
    for (v, a) in data.qvel.iter_mut().zip(&data.scratch[0]) {
        *v += h * a;
    }
    integrate_pos(model, &mut data.qpos, &data.qvel, h);
    data.time += h;
}

/// The implicitfast acceleration of the standalone free body of joint `j` (MuJoCo `mjd_freeMhat`): the solution of
/// A q̈ = qfrc_smooth + qfrc_constraint on its six DoFs with A = M + h · diag(`neg_deriv`) + h · B, B =
/// ∂qfrc_bias/∂q̇ ([`free_body_bias_derivative`]), plus the body's fluid damping; `None` when A is singular (the
/// global solve's value stays).
fn free_body_acceleration(
    model: &Model,
    data: &Data,
    j: usize,
    neg_deriv: &[f64],
    h: f64,
) -> Option<nalgebra::Vector6<f64>> {
    let d = model.joints[j].dof;
    let mut a = nalgebra::Matrix6::zeros();
    for k in 0..6 {
        // DoF d + k's path is d + k, d + k − 1, …, d
        let row = &data.qm[data.paths.row(d + k)];
        for (n, m) in row.iter().enumerate().take(k + 1) {
            a[(k, k - n)] = *m;
            a[(k - n, k)] = *m;
        }
        a[(k, k)] += h * neg_deriv[d + k];
    }
    a += free_body_bias_derivative(model, data, j) * h;
    super::fluid::fluid_damping_derivative(model, data, Some(model.joints[j].body), |r, _, c, v| {
        a[(r - d, c - d)] += h * v;
        if r != c {
            a[(c - d, r - d)] += h * v;
        }
    });
    let rhs = nalgebra::Vector6::from_fn(|k, _| data.qfrc_smooth[d + k] + data.qfrc_constraint[d + k]);
    a.lu().solve(&rhs)
}

/// B = ∂qfrc_bias/∂q̇ of a standalone free body in its joint's coordinates (world linear velocity of the body
/// origin, body-frame angular velocity ω_b; MuJoCo `mjd_freeBias_vel`). With ω = R ω_b, s the centre of mass
/// from the origin and I the inertia about the centre (world axes), the bias is f = m ω × (ω × s) on the
/// translations and Rᵀ (s × f + ω × I ω) on the rotations; it does not depend on the linear velocity, so
/// B = [[0, ∂f/∂ω R], [0, Rᵀ (⌊s⌋× ∂f/∂ω + ⌊ω⌋× I − ⌊I ω⌋×) R]] with ∂f/∂ω = m (ω sᵀ + (ω·s) 1 − 2 s ωᵀ).
pub fn free_body_bias_derivative(model: &Model, data: &Data, j: usize) -> nalgebra::Matrix6<f64> {
    use super::spatial::skew;
    let (b, d) = (model.joints[j].body, model.joints[j].dof);
    let r = data.xmat[b];
    let mass = model.bodies[b].inertial.mass_kg;
    let s = data.xipos[b] - data.xpos[b];
    let inertia = r * data.local.body_inertia[b] * r.transpose();
    let w = r * Vector3::new(data.qvel[d + 3], data.qvel[d + 4], data.qvel[d + 5]);
    let df = (w * s.transpose() + nalgebra::Matrix3::identity() * w.dot(&s) - s * w.transpose() * 2.0) * mass;
    let dn = skew(&s) * df + skew(&w) * inertia - skew(&(inertia * w));
    let mut out = nalgebra::Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(df * r));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(r.transpose() * dn * r));
    out
}

/// q ← q ⊕ h q̇ (MuJoCo's `mj_integratePos`): hinges and slides add, a ball joint's quaternion turns by the
/// rotation h ω (ω in the body's frame), a free joint adds h v to its position and turns its quaternion so.
pub fn integrate_pos(model: &Model, qpos: &mut [f64], qvel: &[f64], h: f64) {
    for jnt in &model.joints {
        let (a, d) = (jnt.qpos_adr, jnt.dof);
        match jnt.kind {
            JointKind::Hinge | JointKind::Slide => qpos[a] += h * qvel[d],
            JointKind::Ball => quat_integrate(&mut qpos[a..a + 4], &qvel[d..d + 3], h),
            JointKind::Free => {
                for i in 0..3 {
                    qpos[a + i] += h * qvel[d + i];
                }
                quat_integrate(&mut qpos[a + 3..a + 7], &qvel[d + 3..d + 6], h);
            }
        }
    }
}

/// `q ← q ⊗ exp(h ω / 2)`, normalised: the unit quaternion q turned by the rotation vector h ω in its own frame
/// (MuJoCo's `mju_quatIntegrate`).
fn quat_integrate(q: &mut [f64], omega: &[f64], h: f64) {
    let norm = (omega[0] * omega[0] + omega[1] * omega[1] + omega[2] * omega[2]).sqrt();
    let half = 0.5 * h * norm;
    let (s, c) = half.sin_cos();
    let r = if norm < 1e-15 {
        [1.0, 0.0, 0.0, 0.0]
    } else {
        [c, s * omega[0] / norm, s * omega[1] / norm, s * omega[2] / norm]
    };
    let p = super::spatial::mul_quat(&[q[0], q[1], q[2], q[3]], &r);
    q.copy_from_slice(&p);
    super::kinematics::normalize4(q);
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
/// the forward dynamics already computed at the start of the step. Orientations of ball and free joints are
/// integrated as MuJoCo 4 does, Runge-Kutta-Munthe-Kaas: a stage's orientation is q₀ ⊗ exp(h Σ a ω̃) and the
/// rates ω̃ summed are the stages' angular velocities mapped through dexp⁻¹ ([`rkmk_rates`]), which keeps the
/// tableau's fourth order on the rotations (`engine_forward.c` `mj_RungeKutta`, `rkCorrectVel`).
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
        // the stage's position rate: its velocity, with ball and free rotations mapped to rotation-vector rates
        s.k_qvel[stage].copy_from_slice(&data.qvel);
        rkmk_rates(model, &mut s.k_qvel[stage], &data.scratch[0], h);
        forward_skip_sensors(model, data);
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

/// Map the rotational velocities of ball and free joints in `vel` to the rates of the rotation vector
/// r = h · `dq` that a Runge-Kutta stage's orientation q₀ ⊗ exp(r) was built from: ṙ = dexp⁻¹₋ᵣ(ω)
/// (MuJoCo's `rkCorrectVel` with `mju_derivExpmap`). Hinge, slide and translational DoFs are unchanged.
fn rkmk_rates(model: &Model, vel: &mut [f64], dq: &[f64], h: f64) {
    for jnt in &model.joints {
        let a = match jnt.kind {
            JointKind::Ball => jnt.dof,
            JointKind::Free => jnt.dof + 3,
            JointKind::Hinge | JointKind::Slide => continue,
        };
        let rot = Vector3::new(dq[a], dq[a + 1], dq[a + 2]) * h;
        let w = Vector3::new(vel[a], vel[a + 1], vel[a + 2]);
        let rate = dexp_inv(rot, w);
        vel[a..a + 3].copy_from_slice(rate.as_slice());
    }
}

/// dexp⁻¹₋ᵣ(ω) = ω + ½ r × ω + c(|r|²) r × (r × ω): the rate of the rotation vector r of q = q₀ ⊗ exp(r) when
/// the body turns with angular velocity ω in its own frame; r is first wrapped to an angle in (−π, π]
/// (MuJoCo's `mju_derivExpmap`).
fn dexp_inv(mut r: Vector3<f64>, w: Vector3<f64>) -> Vector3<f64> {
    use std::f64::consts::PI;
    let mut xx = r.norm_squared();
    if xx > PI * PI {
        let x = xx.sqrt();
        r *= (x - 2.0 * PI * (x / (2.0 * PI) + 0.5).floor()) / x;
        xx = r.norm_squared();
    }
    let rxw = r.cross(&w);
    w + rxw * 0.5 + r.cross(&rxw) * bortz_coefficient(xx)
}

/// c(x²) = (1 − (x/2) cot(x/2)) / x², the coefficient of the second-order term of dexp⁻¹ (Bortz's equation):
/// its Taylor series Σ (−1)ⁿ⁺¹ B₂ₙ x²ⁿ⁻² / (2n)! (Bernoulli numbers) below x = 1/2, where the closed form
/// cancels, the closed form above.
fn bortz_coefficient(xx: f64) -> f64 {
    if xx < 0.25 {
        // 1/12, 1/720, 1/30240, 1/1209600, 1/47900160, 691/1307674368000, 7/523069747200
        const C: [f64; 7] = [
            1.0 / 12.0,
            1.0 / 720.0,
            1.0 / 30240.0,
            1.0 / 1209600.0,
            1.0 / 47900160.0,
            691.0 / 1307674368000.0,
            7.0 / 523069747200.0,
        ];
        C.iter().rev().fold(0.0, |acc, c| c + xx * acc)
    } else {
        let x = xx.sqrt();
        (1.0 - 0.5 * x / (0.5 * x).tan()) / xx
    }
}

#[cfg(test)]
mod tests {
    //! The RKMK rate map: Bortz's coefficient is continuous where the series hands over to the closed form, and
    //! dexp⁻¹ leaves a rate along the rotation axis unchanged.
    use super::*;

    #[test]
    fn bortz_coefficient_is_smooth_across_the_switch() {
        let closed = |xx: f64| {
            let x = f64::sqrt(xx);
            (1.0 - 0.5 * x / (0.5 * x).tan()) / xx
        };
        for xx in [0.2499, 0.25, 0.2501, 0.1, 0.01] {
            assert!((bortz_coefficient(xx) - closed(xx)).abs() < 1e-14, "{xx}");
        }
        assert_eq!(bortz_coefficient(0.0), 1.0 / 12.0);
    }

    #[test]
    fn free_body_bias_derivative_is_the_derivative_of_the_bias() {
        // the bias of a free body is quadratic in q̇, so a central difference with any step is exact
        let xml = r#"<mujoco><option gravity="0 0 -9.81"/><worldbody>
            <body pos="0.3 0.1 1" quat="0.8 0.2 0.5 0.1"><freejoint/>
              <geom type="box" size="0.2 0.1 0.05" pos="0.05 -0.02 0.03" mass="1.3"/></body>
            </worldbody></mujoco>"#;
        let model = crate::mjcf::load_str(xml, "free.xml", std::path::Path::new("."), &Default::default())
            .expect("loads")
            .model;
        let mut data = Data::new(&model);
        data.qvel.copy_from_slice(&[0.3, -0.2, 0.5, 1.1, -0.7, 2.3]);
        crate::dynamics::forward(&model, &mut data);
        let b = free_body_bias_derivative(&model, &data, 0);
        let bias_at = |qvel: &[f64]| {
            let mut d = data.clone();
            d.qvel.copy_from_slice(qvel);
            crate::dynamics::forward(&model, &mut d);
            d.qfrc_bias.clone()
        };
        let scale = b.amax();
        for k in 0..6 {
            let (mut plus, mut minus) = (data.qvel.clone(), data.qvel.clone());
            plus[k] += 1.0;
            minus[k] -= 1.0;
            let (bp, bm) = (bias_at(&plus), bias_at(&minus));
            for r in 0..6 {
                let fd = (bp[r] - bm[r]) / 2.0;
                assert!(
                    (b[(r, k)] - fd).abs() <= 1e-12 * scale,
                    "B[{r},{k}] {} vs {fd}",
                    b[(r, k)]
                );
            }
        }
    }

    #[test]
    fn dexp_inv_keeps_the_axial_rate() {
        let r = Vector3::new(0.3, -0.2, 0.1);
        let w = r * 2.5;
        assert!((dexp_inv(r, w) - w).norm() < 1e-15);
        // a rotation vector beyond π is wrapped: r and r − 2π r/|r| give the same map
        let big = r.normalize() * 4.0;
        let wrapped = r.normalize() * (4.0 - 2.0 * std::f64::consts::PI);
        let v = Vector3::new(0.1, 0.5, -0.7);
        assert!((dexp_inv(big, v) - dexp_inv(wrapped, v)).norm() < 1e-14);
    }
}
