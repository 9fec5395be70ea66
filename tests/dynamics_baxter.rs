//! On the Baxter model, without MuJoCo: M(q) is symmetric positive definite, equals RNEA column by column and
//! decouples the two arms; site Jacobians equal finite differences of forward kinematics; free motion conserves
//! kinetic energy to the integrator's order; a joint pushed into its limit is held there by the soft constraint.

use impedance_lab::dynamics::{self, Data, Engine, InstabilityCause};
use impedance_lab::mjcf::{LoadOptions, load_file};
use impedance_lab::model::{Integrator, Model};
use impedance_lab::sim::Simulator;
use std::path::Path;

fn baxter() -> Model {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/baxter/baxter.xml");
    load_file(&path, &LoadOptions::default())
        .expect("Baxter model loads")
        .model
}

/// A random state: q uniform within each joint's range, q̇ uniform in [−2, 2].
fn random_state(model: &Model, rng: &mut fastrand::Rng) -> Data {
    let mut data = Data::new(model);
    for j in &model.joints {
        let (lo, hi) = j.range.unwrap_or((-3.0, 3.0));
        data.qpos[j.qpos_adr] = lo + (hi - lo) * rng.f64();
        data.qvel[j.dof] = 4.0 * rng.f64() - 2.0;
    }
    dynamics::forward(model, &mut data);
    data
}

fn arm_dofs(model: &Model, arm: &str, finger_prefix: &str) -> Vec<usize> {
    model
        .joints
        .iter()
        .filter(|j| j.name.starts_with(arm) || j.name.starts_with(finger_prefix))
        .map(|j| j.dof)
        .collect()
}

#[test]
fn mass_matrix_is_spd_equals_rnea_and_decouples_the_arms() {
    let model = baxter();
    let nv = model.nv;
    let mut rng = fastrand::Rng::with_seed(2);
    let (right, left) = (
        arm_dofs(&model, "right_", "r_gripper"),
        arm_dofs(&model, "left_", "l_gripper"),
    );
    assert_eq!((right.len(), left.len()), (9, 9));
    for _ in 0..50 {
        let mut data = random_state(&model, &mut rng);
        data.qvel.fill(0.0);
        let (mut tau0, mut tau) = (vec![0.0; nv], vec![0.0; nv]);
        let mut qm = vec![0.0; nv * nv];
        data.mass_matrix(&mut qm);
        dynamics::rnea(&model, &mut data, Some(&vec![0.0; nv]), &mut tau0);
        let scale = qm.iter().fold(0.0_f64, |a, b| a.max(b.abs()));
        for j in 0..nv {
            let mut e = vec![0.0; nv];
            e[j] = 1.0;
            dynamics::rnea(&model, &mut data, Some(&e), &mut tau);
            for i in 0..nv {
                let m_ij = qm[i * nv + j];
                assert!((tau[i] - tau0[i] - m_ij).abs() <= 1e-12 * scale, "M({i},{j})");
                assert_eq!(m_ij, qm[j * nv + i], "M symmetric");
                // accelerating one arm needs no torque on the other (checked through RNEA, not M's pattern)
                if right.contains(&i) && left.contains(&j) || left.contains(&i) && right.contains(&j) {
                    assert!((tau[i] - tau0[i]).abs() <= 1e-14 * scale, "arms couple: {i}, {j}");
                }
            }
        }
        let m = nalgebra::DMatrix::from_row_slice(nv, nv, &qm);
        let eig = m.symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "M not positive definite: min eigenvalue {}", eig.min());
    }
}

#[test]
fn site_jacobians_equal_finite_differences_of_fk() {
    let model = baxter();
    let nv = model.nv;
    let mut rng = fastrand::Rng::with_seed(5);
    let eps = 1e-6;
    for site in ["right_ee", "left_ee"] {
        let s = model.site_id(site).expect("site");
        for _ in 0..10 {
            let data = random_state(&model, &mut rng);
            let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
            dynamics::jacobian_site(&model, &data, s, &mut jacp, &mut jacr);
            for j in 0..nv {
                let (mut plus, mut minus) = (data.clone(), data.clone());
                plus.qpos[j] += eps;
                minus.qpos[j] -= eps;
                dynamics::forward_kinematics(&model, &mut plus);
                dynamics::forward_kinematics(&model, &mut minus);
                let dp = (plus.site_xpos[s] - minus.site_xpos[s]) / (2.0 * eps);
                let dr = plus.site_xmat[s] * minus.site_xmat[s].transpose();
                let w = nalgebra::Vector3::new(
                    dr[(2, 1)] - dr[(1, 2)],
                    dr[(0, 2)] - dr[(2, 0)],
                    dr[(1, 0)] - dr[(0, 1)],
                ) / (4.0 * eps);
                for r in 0..3 {
                    // central differences: truncation error ~ eps² · |third derivative| ≈ 1e-12, rounding ~1e-10
                    assert!((jacp[r * nv + j] - dp[r]).abs() < 1e-8, "{site} jacp[{r},{j}]");
                    assert!((jacr[r * nv + j] - w[r]).abs() < 1e-8, "{site} jacr[{r},{j}]");
                }
            }
        }
    }
}

#[test]
fn free_motion_conserves_kinetic_energy() {
    for (integrator, h, tol) in [(Integrator::Euler, 1e-3, 2e-2), (Integrator::Rk4, 1e-3, 1e-8)] {
        let mut model = baxter();
        model.opt.limit_enabled = false;
        model.opt.integrator = integrator;
        model.opt.timestep_s = h;
        let mut rng = fastrand::Rng::with_seed(9);
        let mut data = random_state(&model, &mut rng);
        for v in data.qvel.iter_mut() {
            *v *= 0.25;
        }
        dynamics::forward(&model, &mut data);
        let e0 = data.kinetic_energy();
        let mut worst: f64 = 0.0;
        for _ in 0..1000 {
            dynamics::step(&model, &mut data);
            dynamics::forward(&model, &mut data);
            worst = worst.max((data.kinetic_energy() - e0).abs() / e0);
        }
        assert!(worst < tol, "{integrator:?}: relative energy drift {worst} over 1 s");
    }
}

#[test]
fn end_effector_sits_at_the_circle_centre_at_the_fig3_posture() {
    let model = baxter();
    let mut engine = Engine::new(model.clone());
    let mut q = model.qpos0();
    let right = [-0.511, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017];
    for (k, j) in ["s0", "s1", "e0", "e1", "w0", "w1", "w2"].iter().enumerate() {
        q[model.joints[model.joint_id(&format!("right_{j}")).expect("joint")].qpos_adr] = right[k];
    }
    engine.set_state(0.0, &q, &vec![0.0; model.nv]);
    let (p, _) = engine.site_pose(model.site_id("right_ee").expect("right_ee"));
    let err = ((p[0] - 0.75).powi(2) + (p[1] + 0.30).powi(2) + (p[2] - 0.30).powi(2)).sqrt();
    // the caption's posture is rounded to 1 mrad; MuJoCo puts the point 5.5 mm from the centre too
    assert!(err < 6e-3, "right_ee at {p:?}, {err} m from the circle centre");
}

#[test]
fn a_joint_pushed_into_its_limit_is_held_there() {
    let model = baxter();
    let mut engine = Engine::new(model.clone());
    let w1 = model.joint_id("right_w1").expect("right_w1");
    let (_, hi) = model.joints[w1].range.expect("limited");
    let act = model
        .actuators
        .iter()
        .position(|a| a.joint() == Some(w1))
        .expect("motor on right_w1");
    let mut ctrl = vec![0.0; model.nu()];
    ctrl[act] = 2.0;
    let mut max_q = f64::MIN;
    for _ in 0..2000 {
        engine.step1();
        engine.set_ctrl(&ctrl);
        engine.step2();
        max_q = max_q.max(engine.qpos()[model.joints[w1].qpos_adr]);
    }
    let q = engine.qpos()[model.joints[w1].qpos_adr];
    // soft constraint: a small steady penetration, never a run-through
    assert!(max_q > hi, "never reached the limit: max q {max_q}");
    // MuJoCo overshoots by 0.064 rad here (the default solref 0.02 s is soft against 2 N·m on a light wrist)
    assert!(max_q < hi + 0.1, "ran through the limit: max q {max_q}");
    assert!((q - hi).abs() < 0.01, "not resting at the limit: q {q}, limit {hi}");
}

#[test]
fn a_diverging_run_is_detected_with_time_and_dof() {
    let model = baxter();
    let mut engine = Engine::new(model.clone());
    let mut ctrl = vec![0.0; model.nu()];
    let act = model.actuator_id("motor_right_e1").expect("motor");
    for _ in 0..10 {
        engine.step();
    }
    assert_eq!(engine.data.instability, None);
    ctrl[act] = f64::NAN;
    engine.set_ctrl(&ctrl);
    engine.step();
    let bad = engine.data.instability.expect("NaN torque must be reported");
    let InstabilityCause::Acceleration { bad_ctrl, .. } = bad.cause else {
        panic!("{bad}")
    };
    assert_eq!(bad_ctrl, Some(act));
    assert!((bad.time - 0.010).abs() < 1e-12, "time {}", bad.time);
    assert!(bad.to_string().contains("t = 0.0100 s"), "{bad}");
    // a huge but finite torque is caught by the 1e10 threshold
    ctrl[act] = 0.0;
    engine.set_ctrl(&ctrl);
    engine.set_state(0.0, &model.qpos0(), &vec![0.0; model.nv]);
    assert_eq!(engine.data.instability, None);
    ctrl[act] = 1e12;
    engine.set_ctrl(&ctrl);
    engine.step();
    let bad = engine.data.instability.expect("1e12 N·m must be reported");
    let InstabilityCause::Acceleration { qacc, bad_ctrl, .. } = bad.cause else {
        panic!("{bad}")
    };
    assert!(qacc.abs() > 1e10);
    assert_eq!(bad_ctrl, None);
}
