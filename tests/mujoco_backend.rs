//! The MuJoCo backend loads the Baxter MJCF with the shared meshes, reports MuJoCo's own numbers through the
//! `Simulator` interface unchanged, and turns load failures into `MujocoError`s instead of panics.
#![cfg(feature = "mujoco")]

use impedance_lab::mujoco::{MujocoError, MujocoSim};
use impedance_lab::sim::Simulator;
use std::path::{Path, PathBuf};

const XML: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/baxter/baxter.xml");
const MESHES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/baxter/meshes");

const RIGHT_ARM: [&str; 7] = [
    "right_s0", "right_s1", "right_e0", "right_e1", "right_w0", "right_w1", "right_w2",
];

fn baxter() -> MujocoSim {
    MujocoSim::load(Path::new(XML), Some(Path::new(MESHES))).expect("Baxter loads in MuJoCo")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("impedance-lab-mujoco-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn loads_baxter_with_expected_sizes() {
    let sim = baxter();
    assert!(
        impedance_lab::mujoco::version_string().starts_with("4.0"),
        "{}",
        impedance_lab::mujoco::version_string()
    );
    assert_eq!(sim.nq(), 19);
    assert_eq!(sim.nv(), 19);
    assert_eq!(sim.nu(), 14);
    assert_eq!(sim.njnt(), 19);
    assert_eq!(sim.timestep(), 0.001);
    assert_eq!(sim.time(), 0.0);
    assert!(sim.body_id("right_gripper_base").is_some());
    assert!(sim.site_id("right_ee").is_some() && sim.site_id("left_ee").is_some());
    assert_eq!(sim.body_id("no_such_body"), None);
    assert_eq!(sim.actuator_id("motor_right_s0"), Some(0));
    assert_eq!(sim.actuator_id("motor_left_w2"), Some(13));
    assert_eq!(sim.actuator_name(5).as_deref(), Some("motor_right_w1"));
    let w1 = sim.joint(sim.joint_id("right_w1").unwrap());
    #[allow(clippy::approx_constant)] // the literal range written in baxter.xml
    let w1_range = (-1.5708, 2.094);
    assert_eq!(w1.range, Some(w1_range));
    assert_eq!(sim.joint_qpos_adr("right_w1"), Some(w1.qpos_adr));
    assert_eq!(sim.joint_dof_adr("right_w1"), Some(w1.dof_adr));
    assert_eq!(sim.ncon(), 0, "contacts are disabled by flag");
}

#[test]
fn load_failures_are_errors() {
    let missing = MujocoSim::load(Path::new("/nonexistent/baxter.xml"), None);
    assert!(
        matches!(missing, Err(MujocoError::Load { .. })),
        "missing file must be an error"
    );

    let dir = temp_dir("bad");
    let bad = dir.join("malformed.xml");
    std::fs::write(&bad, "<mujoco><worldbody><body name='a'></worldbody></mujoco>").unwrap();
    let err = MujocoSim::load(&bad, None)
        .err()
        .expect("malformed XML must be an error");
    assert!(matches!(err, MujocoError::Load { .. }));
    let text = err.to_string();
    println!("malformed XML: {text}");
    assert!(
        text.contains("malformed.xml") && text.len() > "MuJoCo cannot load ".len() + 20,
        "{text}"
    );

    // Without the mesh override the meshes are looked for next to the XML and are missing.
    let no_meshes = MujocoSim::load(Path::new(XML), Some(&dir));
    assert!(matches!(no_meshes, Err(MujocoError::Load { .. })));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn set_state_reads_back_and_recomputes() {
    let mut sim = baxter();
    let qpos: Vec<f64> = (0..sim.nq()).map(|i| 0.01 * i as f64).collect();
    let qvel: Vec<f64> = (0..sim.nv()).map(|i| -0.02 * i as f64).collect();
    let before = sim.site_pose(sim.site_id("right_ee").unwrap());
    sim.set_state(1.25, &qpos, &qvel);
    assert_eq!(sim.time(), 1.25);
    assert_eq!(sim.qpos(), &qpos[..]);
    assert_eq!(sim.qvel(), &qvel[..]);
    let after = sim.site_pose(sim.site_id("right_ee").unwrap());
    assert_ne!(before.0, after.0, "set_state must run forward kinematics");
    sim.set_ctrl(&[0.5; 14]);
    assert_eq!(sim.ctrl(), &[0.5; 14]);
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_bias_vanishes_at_rest() {
    let mut sim = baxter();
    let nv = sim.nv();
    let mut rng = fastrand::Rng::with_seed(7);
    for _ in 0..20 {
        let qpos: Vec<f64> = sim
            .joints()
            .iter()
            .map(|j| {
                let (lo, hi) = j.range.unwrap_or((-1.0, 1.0));
                lo + (hi - lo) * rng.f64()
            })
            .collect();
        sim.set_state(0.0, &qpos, &vec![0.0; nv]);
        let mut m = vec![0.0; nv * nv];
        sim.mass_matrix(&mut m);
        let scale = m.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
        for i in 0..nv {
            for j in 0..nv {
                assert!(
                    (m[i * nv + j] - m[j * nv + i]).abs() <= 1e-12 * scale,
                    "M not symmetric at ({i},{j})"
                );
            }
        }
        // Cholesky succeeds with positive pivots.
        let mut l = m.clone();
        for k in 0..nv {
            let mut d = l[k * nv + k];
            for p in 0..k {
                d -= l[k * nv + p] * l[k * nv + p];
            }
            assert!(d > 0.0, "M not positive definite (pivot {k} = {d})");
            let d = d.sqrt();
            l[k * nv + k] = d;
            for i in k + 1..nv {
                let mut s = l[i * nv + k];
                for p in 0..k {
                    s -= l[i * nv + p] * l[k * nv + p];
                }
                l[i * nv + k] = s / d;
            }
        }
        // gravity is 0 in this model: with zero velocity there are no bias or passive forces.
        assert!(sim.bias().iter().all(|&b| b.abs() < 1e-12), "{:?}", sim.bias());
        assert!(sim.passive().iter().all(|&b| b.abs() < 1e-12), "{:?}", sim.passive());
    }
}

#[test]
fn right_ee_at_fig3_start_posture() {
    let mut sim = baxter();
    let q_right = [-0.511, 0.538, 1.561, 1.609, -0.009, 0.590, -0.017];
    let mut qpos = vec![0.0; sim.nq()];
    for (name, q) in RIGHT_ARM.iter().zip(q_right) {
        qpos[sim.joint_qpos_adr(name).unwrap()] = q;
    }
    sim.set_state(0.0, &qpos, &vec![0.0; sim.nv()]);
    let site = sim.site_id("right_ee").unwrap();
    let (p, r) = sim.site_pose(site);
    let target = [0.75, -0.30, 0.30];
    let dist = p.iter().zip(target).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    println!("right_ee at Fig. 3 start: {p:?} ({:.2} mm from {target:?})", dist * 1e3);
    assert!(dist < 0.006, "right_ee at {p:?}, {dist} m from {target:?}");
    // The rotation is orthonormal.
    for i in 0..3 {
        for j in 0..3 {
            let dot: f64 = (0..3).map(|k| r[3 * i + k] * r[3 * j + k]).sum();
            assert!((dot - f64::from(u8::from(i == j))).abs() < 1e-12);
        }
    }
    // Its Jacobian is finite and has zero columns for the left arm and head.
    let nv = sim.nv();
    let (mut jacp, mut jacr) = (vec![0.0; 3 * nv], vec![0.0; 3 * nv]);
    sim.site_jacobian(site, &mut jacp, &mut jacr);
    let left_s0 = sim.joint_dof_adr("left_s0").unwrap();
    assert!((0..3).all(|r| jacp[r * nv + left_s0] == 0.0 && jacr[r * nv + left_s0] == 0.0));
    assert!(jacp.iter().any(|&x| x != 0.0));
}

/// MuJoCo's behaviour our engine must match: a constant +2 N·m on right_w1 drives it into its upper limit
/// (2.094 rad), which a soft limit constraint holds with a small transient overshoot.
#[test]
fn constant_torque_pushes_right_w1_into_its_limit_and_the_limit_holds() {
    let mut sim = baxter();
    let a = sim.joint_qpos_adr("right_w1").unwrap();
    let act = sim.actuator_id("motor_right_w1").unwrap();
    let (lo, hi) = sim.joint(sim.joint_id("right_w1").unwrap()).range.unwrap();
    let mut ctrl = vec![0.0; sim.nu()];
    ctrl[act] = 2.0;
    let steps = (2.0 / sim.timestep()).round() as usize;
    let mut q_max = f64::NEG_INFINITY;
    let mut hit_at = None;
    for k in 0..steps {
        sim.step1();
        sim.set_ctrl(&ctrl);
        sim.step2();
        let q = sim.qpos()[a];
        q_max = q_max.max(q);
        if hit_at.is_none() && q >= hi {
            hit_at = Some(k);
        }
        assert!(q > lo - 1e-9, "right_w1 went below its lower limit");
    }
    let q_end = sim.qpos()[a];
    println!(
        "right_w1: reached the upper limit {hi} at step {hit_at:?}, max {q_max:.5} (overshoot {:.4} rad), end \
         {q_end:.5}, nefc {}",
        q_max - hi,
        sim.nefc()
    );
    assert!(hit_at.is_some(), "right_w1 never reached its limit");
    assert!(q_max - hi < 0.1, "transient overshoot {} rad", q_max - hi);
    assert!((q_end - hi).abs() < 0.01, "held at {q_end}, limit {hi}");
    assert!(sim.nefc() >= 1, "the limit constraint is active");
    let dof = sim.joint_dof_adr("right_w1").unwrap();
    assert!(
        sim.qfrc_constraint()[dof] < -1.0,
        "the limit pushes back: {:?}",
        sim.qfrc_constraint()[dof]
    );
}
