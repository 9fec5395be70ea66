//! Rigid-body dynamics of a kinematic tree of hinge and slide joints over a [`crate::Model`] with preallocated
//! [`Data`]: one algorithm per file, textbook names.
//!
//! - [`forward_kinematics`] (kinematics.rs): body/geom/site poses, motion subspaces, spatial inertias.
//! - [`jacobian_site`], [`jacobian_body`], [`site_jacdot_qdot`] (jacobian.rs).
//! - [`crba`] (crba.rs): mass matrix. [`rnea`] (rnea.rs): inverse dynamics and bias forces.
//! - [`factor_ltdl`] / [`solve_ltdl`] (factor.rs): sparse factorisation along the tree.
//! - [`actuation`] (actuation.rs): actuator lengths, velocities and forces (motor, servo gain/bias), their
//!   generalised forces with the joint force ranges, gravity compensation, and the actuator velocity derivative.
//! - tendon.rs: fixed tendons (lengths, moment arms, spring-dampers).
//! - sensor.rs: MuJoCo's sensors after each stage, `mj_contactForce`, `mj_rnePostConstraint` (`cfrc_ext`).
//! - constraint.rs: MuJoCo's soft equality, joint-limit and tendon-limit constraints. integrate.rs: Euler,
//!   implicitfast and RK4. forward.rs: the staged step.

pub mod actuation;
mod constraint;
pub mod contact;
mod crba;
mod data;
mod factor;
mod fluid;
mod forward;
mod gravity;
mod integrate;
mod jacobian;
mod kinematics;
pub mod newton;
mod rnea;
pub mod sensor;
mod solver;
pub mod spatial;
mod tendon;

pub use constraint::{
    ConstraintRows, RowKind, SOLIMP, SOLREF, body_xquat, clamp_solimp, equality_rows, impedance, polynomial_residual,
    reference_gains,
};
pub use crba::crba;
pub use data::Data;
pub use factor::{
    factor_ltdl, finish_solve_ltdl, half_solve_ltdl, half_solve_ltdl_upto, half_solve_unit, half_solve3_ltdl_upto,
    pivot, solve_ltdl,
};
pub use fluid::fluid_forces;
pub use forward::{
    Instability, InstabilityCause, MAX_QACC, forward, fwd_acceleration, fwd_actuation, fwd_constraint, fwd_position,
    fwd_velocity, step, step1, step2,
};
pub use gravity::gravity_forces;
pub use integrate::{euler, implicit_fast, rk4};
pub use jacobian::{jacobian_body, jacobian_point, jacobian_site, site_jacdot_qdot};
pub(crate) use kinematics::static_kinematics;
pub use kinematics::{body_kinematics, forward_kinematics, geom_kinematics, site_kinematics};
pub use rnea::{bias_forces, passive_forces, rnea};
pub use tendon::{tendon_kinematics, tendon_length, tendon_passive_force, tendon_passive_forces, tendon_velocities};

use crate::Model;
use crate::model::JointKind;
use crate::sim::Simulator;

/// Fill the model constants that need dynamics (MuJoCo's `mj_setConst`, at qpos0): `dof_invweight0` =
/// diag(M⁻¹), the scale of each joint row's regulariser; `body_invweight0` = the mean translational and rotational
/// diagonal of J M⁻¹ Jᵀ for each body's centre-of-mass Jacobian J (6 × nv; 0 for bodies welded to the world);
/// each tendon's `length0` and `invweight0` = J M⁻¹ Jᵀ of its moment-arm row. The last part of
/// [`Model::finish`], which computes the tree constants it needs first.
pub fn set_constants(model: &mut Model) {
    let nv = model.nv;
    model.dof_invweight0 = vec![1.0; nv];
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data);
    tendon_kinematics(model, &mut data);
    crba(model, &mut data);
    factor_ltdl(&data.paths, &data.qm, None, &mut data.qld);
    // y = L⁻ᵀ b is non-zero only on the path of b's last DoF: each quadratic form walks that path, never nv
    let mut y = vec![0.0; nv];
    for i in 0..nv {
        model.dof_invweight0[i] = inverse_diagonal(&data.paths, &data.qld, i, &mut y);
    }
    // MuJoCo averages over a ball joint's DoFs, and over a free joint's translations and its rotations
    // (`engine_setconst.c` `set0`)
    for jnt in &model.joints {
        // first DoF of each group of three
        let groups: &[usize] = match jnt.kind {
            JointKind::Hinge | JointKind::Slide => &[],
            JointKind::Ball => &[0],
            JointKind::Free => &[0, 3],
        };
        for g in groups {
            let dofs = jnt.dof + g..jnt.dof + g + 3;
            let mean = model.dof_invweight0[dofs.clone()].iter().sum::<f64>() / 3.0;
            model.dof_invweight0[dofs].fill(mean);
        }
    }
    let nb = model.bodies.len();
    let sliders_only = simple_slider_bodies(model);
    for j in &model.joints {
        if sliders_only[j.body] {
            model.dof_invweight0[j.dof] = 1.0 / model.bodies[j.body].inertial.mass_kg.max(1e-15);
        }
    }
    model.body_invweight0 = vec![[0.0; 2]; nb];
    for (b, &slider) in sliders_only.iter().enumerate().skip(1) {
        let Some(last) = data.body_last_dof[b] else {
            continue;
        };
        if slider {
            model.body_invweight0[b] = [1.0 / model.bodies[b].inertial.mass_kg.max(1e-15), 0.0];
            continue;
        }
        model.body_invweight0[b] = body_invweight(&data, last, &data.xipos[b], &mut y);
    }
    // a spatial tendon's default spring length: its length at qpos_spring (MuJoCo `setSpring`)
    if model.tendons.iter().any(|t| t.springlength.0.is_nan()) {
        let mut spring = data.clone();
        spring.qpos.copy_from_slice(&model.qpos_spring());
        forward_kinematics(model, &mut spring);
        tendon_kinematics(model, &mut spring);
        for (t, tendon) in model.tendons.iter_mut().enumerate() {
            if tendon.springlength.0.is_nan() {
                tendon.springlength = (spring.ten_length[t], spring.ten_length[t]);
            }
        }
    }
    for t in 0..model.tendons.len() {
        // vᵀ M⁻¹ v = Σₖ yₖ² / D(k) with y = L⁻ᵀ v (a moment row is dense: the whole half-solve)
        y.copy_from_slice(data.tendon_moment(t));
        half_solve_ltdl(&data.paths, &data.qld, &mut y);
        let w = (0..nv)
            .map(|k| y[k] * y[k] / pivot(&data.paths, &data.qld, k))
            .sum::<f64>();
        let tendon = &mut model.tendons[t];
        tendon.length0 = data.ten_length[t];
        tendon.invweight0 = w;
    }
}

/// (M⁻¹)(i, i) = Σ_{k ∈ path(i)} yₖ² / D(k) with y = L⁻ᵀ eᵢ ([`half_solve_unit`], non-zero only on DoF i's path):
/// O(depth²) per DoF instead of a full solve (O(nM)) per DoF. `y` is zero on entry and left zero.
fn inverse_diagonal(paths: &data::DofPaths, ld: &[f64], i: usize, y: &mut [f64]) -> f64 {
    half_solve_unit(paths, ld, i, 1.0, y);
    crate::model::work::tick(paths.path(i).len());
    take_quadratic(paths, ld, i, y)
}

/// Σ_{k ∈ path(dof)} yₖ² / D(k), zeroing y along the path (the quadratic form bᵀ M⁻¹ b of a right-hand side b
/// supported on `dof`'s path, once y = L⁻ᵀ b is computed there).
fn take_quadratic(paths: &data::DofPaths, ld: &[f64], dof: usize, y: &mut [f64]) -> f64 {
    let mut sum = 0.0;
    for &k in paths.path(dof) {
        sum += y[k] * y[k] / pivot(paths, ld, k);
        y[k] = 0.0;
    }
    sum
}

/// y = L⁻ᵀ y in place for a right-hand side supported on `dof`'s path (zero elsewhere): the path walked from
/// `dof` towards the root, each entry pushing its factor row into its ancestors (which come later on the same
/// path). O(depth²), where [`half_solve_ltdl`] visits all nv rows.
fn half_solve_path(paths: &data::DofPaths, ld: &[f64], dof: usize, y: &mut [f64]) {
    for &n in paths.path(dof) {
        let yn = y[n];
        if yn != 0.0 {
            for (l, &j) in ld[paths.row(n)].iter().zip(paths.path(n)).skip(1) {
                y[j] -= l * yn;
            }
        }
        crate::model::work::tick(paths.path(n).len());
    }
}

/// MuJoCo's `body_invweight0` of a body whose chain ends at DoF `last`: the mean translational and rotational
/// diagonal of J M⁻¹ Jᵀ for the Jacobian J (6 × nv) of the world point `com` (its centre of mass) — each of J's
/// rows is non-zero only on `last`'s path, so each row's quadratic form is one path half-solve
/// ([`half_solve_path`]) and the sum [`take_quadratic`]: O(depth²), no nv-long Jacobian.
fn body_invweight(data: &Data, last: usize, com: &nalgebra::Vector3<f64>, y: &mut [f64]) -> [f64; 2] {
    let (paths, ld) = (&data.paths, &data.qld);
    let mut w = [0.0; 2];
    for r in 0..3 {
        for (angular, wk) in [(false, 0), (true, 1)] {
            for &i in paths.path(last) {
                let c = &data.cdof[i];
                y[i] = if angular { c.ang[r] } else { c.point_velocity(com)[r] };
            }
            half_solve_path(paths, ld, last, y);
            w[wk] += take_quadratic(paths, ld, last, y) / 3.0;
        }
    }
    w
}

/// MuJoCo's `body_simple == 2` (compiler, `mjCModel::CopyTree`): a body with slide joints only, its inertial
/// frame its own frame, no children, hanging from the world or from a fixed child of the world, every joint at
/// the body origin along one coordinate axis. For those MuJoCo's `mj_setConst` takes `dof_invweight0` =
/// `body_invweight0`ᵗʳᵃⁿˢ = 1/mass (armature left out) and `body_invweight0`ʳᵒᵗ = 0, which the regularisers of
/// their constraint rows then use.
pub fn simple_slider_bodies(model: &Model) -> Vec<bool> {
    const EPS: f64 = 1e-14;
    let nb = model.bodies.len();
    let mut simple = vec![false; nb];
    let null_vec = |v: &nalgebra::Vector3<f64>| v.iter().all(|x| x.abs() < EPS);
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let q = body.inertial.principal_quat_body.quaternion();
        let same_frame = null_vec(&body.inertial.com_body) && (q.w.abs() - 1.0).abs() < EPS && null_vec(&q.imag());
        let p = body.parent;
        let root_ok = p == 0 || (model.bodies[p].parent == 0 && model.bodies[p].joints.is_empty());
        simple[b] = same_frame && root_ok;
    }
    for b in 1..nb {
        let p = model.bodies[b].parent;
        if p > 0 {
            simple[p] = false;
        }
    }
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let joints = &model.joints[body.joints.clone()];
        let aligned = |a: &nalgebra::Vector3<f64>| a.iter().filter(|x| x.abs() > EPS).count() == 1;
        simple[b] = simple[b]
            && !joints.is_empty()
            && joints
                .iter()
                .all(|j| j.kind == JointKind::Slide && null_vec(&j.pos_body) && aligned(&j.axis_body));
    }
    simple
}

/// Our engine behind the [`Simulator`] interface: a model and its data.
#[derive(Debug, Clone)]
pub struct Engine {
    pub model: Model,
    pub data: Data,
}

impl Engine {
    /// A simulation at qpos0, at rest, with position and velocity stages computed.
    pub fn new(model: Model) -> Self {
        let data = Data::new(&model);
        let mut engine = Self { model, data };
        forward(&engine.model, &mut engine.data);
        engine
    }
}

fn pose(p: &nalgebra::Vector3<f64>, r: &nalgebra::Matrix3<f64>) -> ([f64; 3], [f64; 9]) {
    let mut m = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            m[3 * i + j] = r[(i, j)];
        }
    }
    ([p.x, p.y, p.z], m)
}

impl Simulator for Engine {
    fn nq(&self) -> usize {
        self.model.nq
    }
    fn nv(&self) -> usize {
        self.model.nv
    }
    fn nu(&self) -> usize {
        self.model.nu()
    }
    fn time(&self) -> f64 {
        self.data.time
    }
    fn qpos(&self) -> &[f64] {
        &self.data.qpos
    }
    fn qvel(&self) -> &[f64] {
        &self.data.qvel
    }
    fn set_state(&mut self, time: f64, qpos: &[f64], qvel: &[f64]) {
        self.data.clear_instability();
        self.data.time = time;
        self.data.qpos.copy_from_slice(qpos);
        self.data.qvel.copy_from_slice(qvel);
        forward(&self.model, &mut self.data);
    }
    fn set_ctrl(&mut self, ctrl: &[f64]) {
        self.data.ctrl.copy_from_slice(ctrl);
    }
    fn step1(&mut self) {
        step1(&self.model, &mut self.data);
    }
    fn step2(&mut self) {
        step2(&self.model, &mut self.data);
    }
    fn body_pose(&self, body: usize) -> ([f64; 3], [f64; 9]) {
        pose(&self.data.xpos[body], &self.data.xmat[body])
    }
    fn site_pose(&self, site: usize) -> ([f64; 3], [f64; 9]) {
        pose(&self.data.site_xpos[site], &self.data.site_xmat[site])
    }
    fn site_jacobian(&self, site: usize, jacp: &mut [f64], jacr: &mut [f64]) {
        jacobian_site(&self.model, &self.data, site, jacp, jacr);
    }
    fn mass_matrix(&self, out: &mut [f64]) {
        self.data.mass_matrix(out);
    }
    fn bias(&self) -> &[f64] {
        &self.data.qfrc_bias
    }
    fn passive(&self) -> &[f64] {
        &self.data.qfrc_passive
    }
    fn qacc(&self) -> &[f64] {
        &self.data.qacc
    }
}

#[cfg(test)]
pub(crate) mod testmodel;

#[cfg(test)]
mod tests {
    //! Engine invariants on a hand-built tree: M symmetric positive definite and equal to RNEA column by
    //! column, Jacobians equal finite differences of FK, J̇q̇ equals the finite difference of J along q̇.
    use super::*;

    fn state(model: &Model, seed: u64) -> Data {
        let mut rng = fastrand::Rng::with_seed(seed);
        let mut data = Data::new(model);
        for q in data.qpos.iter_mut() {
            *q = rng.f64() * 2.0 - 1.0;
        }
        for v in data.qvel.iter_mut() {
            *v = rng.f64() * 4.0 - 2.0;
        }
        forward(model, &mut data);
        data
    }

    #[test]
    fn mass_matrix_equals_rnea_columns_and_is_spd() {
        let model = testmodel::tree_model();
        let nv = model.nv;
        for seed in 0..20 {
            let mut data = state(&model, seed);
            data.qvel.fill(0.0);
            let mut qm = vec![0.0; nv * nv];
            data.mass_matrix(&mut qm);
            let mut tau0 = vec![0.0; nv];
            let mut tau = vec![0.0; nv];
            rnea(&model, &mut data, Some(&vec![0.0; nv]), &mut tau0);
            for j in 0..nv {
                let mut e = vec![0.0; nv];
                e[j] = 1.0;
                rnea(&model, &mut data, Some(&e), &mut tau);
                for i in 0..nv {
                    let col = tau[i] - tau0[i];
                    assert!(
                        (col - qm[i * nv + j]).abs() < 1e-12,
                        "M({i},{j}) {} vs {col}",
                        qm[i * nv + j]
                    );
                    assert!((qm[i * nv + j] - qm[j * nv + i]).abs() < 1e-15);
                }
            }
            let m = nalgebra::DMatrix::from_row_slice(nv, nv, &qm);
            assert!(m.cholesky().is_some(), "M not positive definite at seed {seed}");
        }
    }

    #[test]
    fn sparse_factor_solves_like_dense() {
        let model = testmodel::tree_model();
        let nv = model.nv;
        let data = state(&model, 7);
        let mut qm = vec![0.0; nv * nv];
        data.mass_matrix(&mut qm);
        let m = nalgebra::DMatrix::from_row_slice(nv, nv, &qm);
        let b = nalgebra::DVector::from_fn(nv, |i, _| (i as f64 * 0.7).sin());
        let dense = m.clone().lu().solve(&b).expect("M invertible");
        let mut x = b.as_slice().to_vec();
        solve_ltdl(&data.paths, &data.qld, &mut x);
        for i in 0..nv {
            assert!(
                (x[i] - dense[i]).abs() < 1e-10 * dense.amax(),
                "{i}: {} vs {}",
                x[i],
                dense[i]
            );
        }
    }

    #[test]
    fn site_jacobian_equals_finite_differences() {
        let model = testmodel::tree_model();
        let nv = model.nv;
        let eps = 1e-6;
        for seed in 0..10 {
            let data = state(&model, seed);
            let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
            jacobian_site(&model, &data, 0, &mut jacp, &mut jacr);
            for j in 0..nv {
                let mut plus = data.clone();
                let mut minus = data.clone();
                plus.qpos[j] += eps;
                minus.qpos[j] -= eps;
                forward_kinematics(&model, &mut plus);
                forward_kinematics(&model, &mut minus);
                let dp = (plus.site_xpos[0] - minus.site_xpos[0]) / (2.0 * eps);
                // angular: R⁺ R⁻ᵀ ≈ I + [ω]× 2ε
                let dr = plus.site_xmat[0] * minus.site_xmat[0].transpose();
                let w = nalgebra::Vector3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * eps);
                for r in 0..3 {
                    assert!((jacp[r * nv + j] - dp[r]).abs() < 1e-8, "jacp[{r},{j}]");
                    assert!((jacr[r * nv + j] - w[r]).abs() < 1e-8, "jacr[{r},{j}]");
                }
            }
        }
    }

    #[test]
    fn jacdot_qdot_equals_finite_difference_of_jacobian() {
        let model = testmodel::tree_model();
        let nv = model.nv;
        let eps = 1e-6;
        let data = state(&model, 3);
        let (lin, ang) = site_jacdot_qdot(&model, &data, 0);
        let jac_at = |sign: f64| {
            let mut d = data.clone();
            for i in 0..nv {
                d.qpos[i] += sign * eps * d.qvel[i];
            }
            forward_kinematics(&model, &mut d);
            let (mut jp, mut jr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
            jacobian_site(&model, &d, 0, &mut jp, &mut jr);
            (jp, jr)
        };
        let ((jp1, jr1), (jp0, jr0)) = (jac_at(1.0), jac_at(-1.0));
        for r in 0..3 {
            let (mut fd_lin, mut fd_ang) = (0.0, 0.0);
            for i in 0..nv {
                fd_lin += (jp1[r * nv + i] - jp0[r * nv + i]) / (2.0 * eps) * data.qvel[i];
                fd_ang += (jr1[r * nv + i] - jr0[r * nv + i]) / (2.0 * eps) * data.qvel[i];
            }
            assert!((lin[r] - fd_lin).abs() < 1e-6, "lin {r}: {} vs {fd_lin}", lin[r]);
            assert!((ang[r] - fd_ang).abs() < 1e-6, "ang {r}: {} vs {fd_ang}", ang[r]);
        }
    }

    /// Largest |E(t) − E(0)| / E(0) of a free motion (no gravity, torque, limits) over 0.5 s at timestep h.
    fn energy_drift(integrator: crate::model::Integrator, h: f64) -> f64 {
        let mut model = testmodel::tree_model();
        model.opt.gravity_m_per_s2.fill(0.0);
        model.opt.limit_enabled = false;
        model.opt.integrator = integrator;
        model.opt.timestep_s = h;
        let mut data = state(&model, 11);
        let e0 = data.kinetic_energy();
        let mut worst: f64 = 0.0;
        let steps = (0.5 / h).round() as usize;
        for _ in 0..steps {
            step(&model, &mut data);
            forward(&model, &mut data);
            worst = worst.max((data.kinetic_energy() - e0).abs() / e0);
        }
        worst
    }

    #[test]
    fn kinetic_energy_is_conserved_to_the_integrators_order() {
        use crate::model::Integrator::{Euler, Rk4};
        // semi-implicit Euler: first order, drift halves with the timestep
        let (e1, e2) = (energy_drift(Euler, 1e-3), energy_drift(Euler, 5e-4));
        assert!(e1 < 5e-2, "Euler drift {e1}");
        assert!((e1 / e2 - 2.0).abs() < 0.5, "Euler order: {e1} / {e2}");
        // RK4: fourth order, drift falls ~16× per halving
        let (r1, r2) = (energy_drift(Rk4, 4e-3), energy_drift(Rk4, 2e-3));
        assert!(r1 < 1e-6, "RK4 drift {r1}");
        assert!(r1 / r2 > 10.0, "RK4 order: {r1} / {r2}");
    }
}
